//! Soft shadows and ambient occlusion (Inigo Quilez's formulations), masked per lane.

use crate::compile::Eval;
use crate::lanes::{Real, V3};

/// Most samples a shadow ray takes.
const SHADOW_SAMPLES: f64 = 64.0;
/// Longest step between two shadow samples.
const SHADOW_STEP: f64 = 0.5;

/// Visibility in [0, 1] of the light at distance `max_t` along `l` from `p`, with penumbra
/// hardness `k`: the smallest `k·d/t` seen while marching towards the light (steps of `d`
/// clamped to `[1e-3, 0.5]`, at most 64 samples).
///
/// Samples in open space are skipped without being evaluated where their outcome is already
/// known. After a sample with distance `d`, the tree is at least `d − s` at `s` further (it is
/// 1-Lipschitz). Where that bound is at least the longest step, and `k·bound/t` is at least
/// the current result, the sample there could neither lower the result nor step less than the
/// longest step: the ray steps on as the evaluated sample would have made it, counting it. The
/// result is the one every sample evaluated gives; only the evaluations are saved. This needs
/// the tree to be 1-Lipschitz: `lipschitz` says it is (otherwise every sample is evaluated).
#[inline]
pub fn soft_shadow<T: Real>(
    f: &Eval<T>,
    p: V3<T>,
    l: V3<T>,
    max_t: T,
    k: f64,
    active: T::Mask,
    lipschitz: bool,
) -> (T, u32) {
    let k = T::splat(k);
    let (longest, cap) = (T::splat(SHADOW_STEP), T::splat(SHADOW_SAMPLES));
    let (zero, one) = (T::zero(), T::one());
    let mut res = T::one();
    let mut t = T::splat(1e-3);
    let mut taken = T::zero();
    let mut active = active;
    let mut evals = 0;
    // A sample at `t` whose distance is known to be at least `bound` changes nothing.
    let skippable = |bound: T, t: T, res: T| bound.ge(longest) & (k * bound).ge(res * t * T::splat(1.001));
    while T::any(active) {
        let d = f(&(p + l * t));
        evals += 1;
        res = T::select(active, res.min(k * d / t), res);
        let step = d.clamp(T::splat(1e-3), longest);
        t = t + step;
        taken = taken + T::select(active, one, zero);
        active = active & res.gt(T::splat(1e-3)) & t.lt(max_t) & taken.lt(cap);
        // A margin keeps f32 rounding of the samples from ever deciding a skip.
        let mut bound = d - step - T::splat(1e-4) * (one + t);
        let mut skip = if lipschitz { active & skippable(bound, t, res) } else { T::mask_splat(false) };
        while T::any(skip) {
            t = T::select(skip, t + longest, t);
            taken = taken + T::select(skip, one, zero);
            bound = bound - longest;
            active = active & !(skip & (t.ge(max_t) | taken.ge(cap)));
            skip = skip & active & skippable(bound, t, res);
        }
    }
    (res.clamp(T::zero(), T::one()), evals)
}

/// How far along the normal the last occlusion sample lies.
pub const AO_REACH: f64 = 0.13;

/// Ambient occlusion in [0, 1] from five samples along the normal (out to [`AO_REACH`]), scaled
/// by `strength`.
#[inline]
pub fn ambient_occlusion<T: Real>(f: &Eval<T>, p: V3<T>, n: V3<T>, strength: f64) -> (T, u32) {
    let mut occ = T::zero();
    let mut sca = 1.0;
    for i in 0..5 {
        let h = 0.01 + (AO_REACH - 0.01) * i as f64 / 4.0;
        let d = f(&(p + n * T::splat(h)));
        occ = occ + (T::splat(h) - d) * T::splat(sca);
        sca *= 0.95;
    }
    ((T::one() - T::splat(3.0 * strength) * occ).clamp(T::zero(), T::one()), 5)
}
