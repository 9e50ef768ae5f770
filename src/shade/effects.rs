//! Soft shadows and ambient occlusion (Inigo Quilez's formulations), masked per lane.

use crate::compile::Eval;
use crate::lanes::{Real, V3};

/// Visibility in [0, 1] of the light at distance `max_t` along `l` from `p`, with penumbra
/// hardness `k`: the smallest `k·d/t` seen while marching towards the light.
#[inline]
pub fn soft_shadow<T: Real>(f: &Eval<T>, p: V3<T>, l: V3<T>, max_t: T, k: f64, active: T::Mask) -> (T, u32) {
    let k = T::splat(k);
    let mut res = T::one();
    let mut t = T::splat(1e-3);
    let mut active = active;
    let mut evals = 0;
    for _ in 0..64 {
        if !T::any(active) {
            break;
        }
        let d = f(&(p + l * t));
        evals += 1;
        res = T::select(active, res.min(k * d / t), res);
        t = t + d.clamp(T::splat(1e-3), T::splat(0.5));
        active = active & res.gt(T::splat(1e-3)) & t.lt(max_t);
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
