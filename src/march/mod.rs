//! Sphere tracing. One masked marcher serves every lane type: with `f32` and the article's
//! settings it is the article's loop exactly (one ray); with `f32x8` it marches a 4×2 packet and
//! retires lanes by mask; with `f64` and tight settings it is the reference.

mod cone;
mod settings;

pub use cone::{CONE_TILE, CONES, cone_starts};
pub use settings::{EpsilonMode, MarchSettings, NormalMode, SettingsError, StepCap};

use crate::compile::Eval;
use crate::lanes::{Real, V3};

/// Per-frame constants of the march, already in the lane type.
#[derive(Clone, Copy, Debug)]
pub struct MarchParams<T> {
    /// Absolute part of the hit threshold.
    pub eps_abs: T,
    /// Part of the hit threshold that grows with distance (pixel mode): ε(t) = eps_abs + eps_rel·t.
    pub eps_rel: T,
    /// Floor of ε(t) relative to t: a few ulps of the lane type, below which an absolute ε cannot
    /// be resolved (it would underflow into rounding noise far from the camera).
    pub eps_floor: T,
    /// Angle of one pixel: the footprint a best candidate at the step cap must lie within.
    pub pixel_angle: T,
    /// Over-relaxation factor (1 = plain sphere tracing).
    pub omega: f64,
    /// Step cap.
    pub max_steps: u32,
    /// What a lane still marching at the cap becomes.
    pub step_cap: StepCap,
    /// One more sphere-tracing step after a hit.
    pub refine: bool,
    /// Bisection iterations on the sign change after a hit (the reference's; 0 = none).
    pub bisect: u32,
    /// Hand the packet's last lanes back once no more than this many are still marching (0 =
    /// never): eight-wide steps for one or two lanes waste the rest, and the renderer finishes
    /// such lanes one at a time instead. They come back in [`MarchResult::pending`].
    pub handoff: u32,
}

impl<T: Real> MarchParams<T> {
    /// From settings and the angle one pixel subtends.
    pub fn new(s: &MarchSettings, pixel_angle: f64) -> Self {
        let (abs, rel) = s.epsilon_terms(pixel_angle);
        MarchParams {
            eps_abs: T::splat(abs),
            eps_rel: T::splat(rel),
            eps_floor: T::splat(8.0 * T::EPSILON),
            pixel_angle: T::splat(pixel_angle),
            omega: s.omega,
            max_steps: s.max_steps,
            step_cap: s.step_cap,
            refine: s.refine,
            bisect: 0,
            handoff: 0,
        }
    }
    /// The hit threshold at distance `t`.
    #[inline]
    pub fn epsilon(&self, t: T) -> T {
        (self.eps_abs + self.eps_rel * t).max(self.eps_floor * t)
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
    /// Lanes still marching when the step cap was reached.
    pub exhausted: T::Mask,
    /// SDF evaluations of the whole packet (each evaluates `T::LANES` points).
    pub evals: u32,
    /// Lanes handed back still marching (see [`MarchParams::handoff`]); their `t` is the last
    /// point known safe, their `steps` the steps taken so far.
    pub pending: T::Mask,
}

/// Marches rays `origin + t·dir` for `t` in `[t0, t1)`, lanes in `active` only.
///
/// Per lane, every step: evaluate d; a hit if `d < ε(t)`; otherwise advance by `ω·d`; a miss once
/// `t ≥ t1`. With ω > 1 (Enhanced Sphere Tracing, Keinert et al. 2014) a step that overshot — the
/// unbounding spheres of two consecutive points no longer overlap — is undone back to the last safe
/// point and that lane continues with ω = 1. At the cap, [`StepCap::Best`] keeps the point of
/// smallest `d/t` seen if it lies within a pixel's footprint of the surface.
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
    let best = m.step_cap == StepCap::Best;
    let mut w = T::splat(m.omega);
    let mut prev_d = zero;
    let mut prev_step = zero;
    let (mut best_err, mut best_t) = (T::splat(f64::INFINITY), t0);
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
        if best {
            let err = d / t.max(T::splat(1e-30));
            let better = ok & err.lt(best_err);
            best_err = T::select(better, err, best_err);
            best_t = T::select(better, t, best_t);
        }
        let h = ok & d.lt(m.epsilon(t));
        hit = hit | h;
        active = active & !h;
        ok = ok & !h;
        let step = w * d;
        prev_d = T::select(ok, d, prev_d);
        prev_step = T::select(ok, step, prev_step);
        t = T::select(ok, t + step, t);
        active = active & !(ok & t.ge(t1));
        // Only while steps remain: a lane has taken at most `evals` steps, so it can go on.
        if m.handoff > 0
            && evals >= 4
            && evals < m.max_steps
            && T::bitmask(active).count_ones() <= m.handoff
            && T::any(active)
        {
            // Back to the last safe point (after an over-relaxed step it may lie beyond it).
            t = T::select(active & prev_step.gt(zero), t - prev_step + prev_d, t);
            if (m.refine || m.bisect > 0) && T::any(hit) {
                evals += refine_hits(f, origin, dir, &mut t, hit, m);
            }
            return MarchResult { t, hit, steps, exhausted: T::mask_splat(false), evals, pending: active };
        }
    }
    let exhausted = active;
    if best && T::any(exhausted) {
        let near = exhausted & best_err.lt(m.pixel_angle);
        t = T::select(near, best_t, t);
        hit = hit | near;
    }
    if (m.refine || m.bisect > 0) && T::any(hit) {
        evals += refine_hits(f, origin, dir, &mut t, hit, m);
    }
    MarchResult { t, hit, steps, exhausted, evals, pending: T::mask_splat(false) }
}

/// Moves hit points onto the surface: one more sphere step, then (reference) bisection between the
/// hit point and a point just beyond it where the sign has changed.
#[inline]
fn refine_hits<T: Real>(f: &Eval<T>, origin: &V3<T>, dir: &V3<T>, t: &mut T, hit: T::Mask, m: &MarchParams<T>) -> u32 {
    let mut evals = 0;
    let d = f(&(*origin + *dir * *t));
    evals += 1;
    let mut tt = T::select(hit & d.gt(T::zero()), *t + d, *t);
    if m.bisect > 0 {
        // Look a few ε ahead for the inside; where it is found, bisect the bracket.
        let eps = m.epsilon(tt).max(T::splat(1e-12));
        let (mut lo, mut hi) = (tt - eps * T::splat(4.0), tt + eps * T::splat(4.0));
        let f_lo = f(&(*origin + *dir * lo));
        let f_hi = f(&(*origin + *dir * hi));
        evals += 2;
        let bracket = hit & f_lo.gt(T::zero()) & f_hi.le(T::zero());
        if T::any(bracket) {
            for _ in 0..m.bisect {
                let mid = (lo + hi) * T::splat(0.5);
                let inside = f(&(*origin + *dir * mid)).le(T::zero());
                evals += 1;
                hi = T::select(inside, mid, hi);
                lo = T::select(inside, lo, mid);
            }
            tt = T::select(bracket, (lo + hi) * T::splat(0.5), tt);
        }
    }
    *t = tt;
    evals
}
