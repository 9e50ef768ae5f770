//! Sphere tracing. One masked marcher serves every lane type: with `f32` it is the article's loop
//! exactly (one ray), with `f32x8` it marches a 4×2 packet and retires lanes by mask.

mod settings;

pub use settings::{EpsilonMode, MarchSettings, NormalMode, SettingsError};

use crate::compile::Eval;
use crate::lanes::{Real, V3};

/// Per-frame constants of the march, already in the lane type.
#[derive(Clone, Copy, Debug)]
pub struct MarchParams<T> {
    /// Absolute part of the hit threshold.
    pub eps_abs: T,
    /// Part of the hit threshold that grows with distance (pixel mode): ε(t) = eps_abs + eps_rel·t.
    pub eps_rel: T,
    /// Over-relaxation factor (1 = plain sphere tracing).
    pub omega: f64,
    /// Step cap.
    pub max_steps: u32,
}

impl<T: Real> MarchParams<T> {
    /// From settings and the angle one pixel subtends.
    pub fn new(s: &MarchSettings, pixel_angle: f64) -> Self {
        let (abs, rel) = s.epsilon_terms(pixel_angle);
        MarchParams { eps_abs: T::splat(abs), eps_rel: T::splat(rel), omega: s.omega, max_steps: s.max_steps }
    }
}

/// What a march found, lane by lane.
#[derive(Clone, Copy, Debug)]
pub struct MarchResult<T: Real> {
    /// Distance along the ray where the lane stopped.
    pub t: T,
    /// Lanes that hit a surface.
    pub hit: T::Mask,
    /// Steps taken by each lane.
    pub steps: T,
    /// Lanes still marching when the step cap was reached (counted as misses, as in the article).
    pub exhausted: T::Mask,
    /// SDF evaluations of the whole packet (each evaluates `T::LANES` points).
    pub evals: u32,
}

/// Marches rays `origin + t·dir` for `t` in `[t0, t1)`, lanes in `active` only.
///
/// Per lane, every step: evaluate d; a hit if `d < ε(t)`; otherwise advance by `ω·d`; a miss once
/// `t ≥ t1`. With ω > 1 (Enhanced Sphere Tracing, Keinert et al. 2014) a step that overshot — the
/// unbounding spheres of two consecutive points no longer overlap — is undone back to the last safe
/// point and that lane continues with ω = 1.
#[inline]
pub fn march<T: Real>(
    f: &Eval<T>,
    origin: &V3<T>,
    dir: &V3<T>,
    t0: T,
    t1: T,
    active: T::Mask,
    m: &MarchParams<T>,
) -> MarchResult<T> {
    let (zero, one) = (T::zero(), T::one());
    let mut t = t0;
    let mut active = active & t0.lt(t1);
    let mut hit = T::mask_splat(false);
    let mut steps = zero;
    let mut evals = 0u32;
    let relax = m.omega > 1.0;
    let mut w = T::splat(m.omega);
    let mut prev_d = zero;
    let mut prev_step = zero;
    for _ in 0..m.max_steps {
        if !T::any(active) {
            break;
        }
        let d = f(&(*origin + *dir * t));
        evals += 1;
        steps = steps + T::select(active, one, zero);
        let mut ok = active;
        if relax {
            let fail = active & (d.abs() + prev_d.abs()).lt(prev_step);
            // Back to the last point known safe; the next step evaluates there.
            t = T::select(fail, t - prev_step + prev_d, t);
            w = T::select(fail, one, w);
            prev_step = T::select(fail, zero, prev_step);
            ok = active & !fail;
        }
        let h = ok & d.lt(m.eps_abs + m.eps_rel * t);
        hit = hit | h;
        active = active & !h;
        ok = ok & !h;
        let step = w * d;
        prev_d = T::select(ok, d, prev_d);
        prev_step = T::select(ok, step, prev_step);
        t = T::select(ok, t + step, t);
        active = active & !(ok & t.ge(t1));
    }
    MarchResult { t, hit, steps, exhausted: active, evals }
}
