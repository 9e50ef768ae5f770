//! The per-lane state of sphere tracing and the one step every marcher takes: the packet marcher
//! ([`march`](super::march)) and the ray stream ([`march_stream`](super::march_stream)) both
//! drive this, so a ray's arithmetic does not depend on which marcher or lane carried it.

use super::{MarchParams, StepCap};
use crate::compile::Eval;
use crate::lanes::{Real, V3};

/// How far from the surface, in hit thresholds ε(t), the best candidate of a ray at the step cap
/// may lie and still count as a hit. A ray that grazes a surface for hundreds of steps ends within
/// a few ε of it; one that merely crawled (warps, extreme scales) ends far from any surface, and
/// must not become a hit.
pub const CAP_HIT_FACTOR: f64 = 16.0;

/// Where each lane's ray stands.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LaneState<T: Real> {
    /// Distance along the ray of the next evaluation.
    pub t: T,
    /// End of the ray's interval: a miss once `t ≥ t1`.
    pub t1: T,
    /// Lanes still marching.
    pub active: T::Mask,
    /// Lanes that found a surface.
    pub hit: T::Mask,
    /// Steps taken.
    pub steps: T,
    /// Lanes retired at the step cap.
    pub exhausted: T::Mask,
    /// Current over-relaxation factor (ω, or 1 after an overshoot).
    w: T,
    /// Distance at the last accepted point, and the step taken from it (ESO's overlap test).
    prev_d: T,
    prev_step: T,
    /// Smallest `d/t` seen and where: the best candidate at the step cap.
    best_err: T,
    best_t: T,
}

impl<T: Real> LaneState<T> {
    /// Rays starting at `t0` in the lanes of `active` that have a non-empty interval.
    #[inline]
    pub fn new(t0: T, t1: T, active: T::Mask, m: &MarchParams<T>) -> Self {
        LaneState {
            t: t0,
            t1,
            active: active & t0.lt(t1),
            hit: T::mask_splat(false),
            steps: T::zero(),
            exhausted: T::mask_splat(false),
            w: T::splat(m.omega),
            prev_d: T::zero(),
            prev_step: T::zero(),
            best_err: T::splat(f64::INFINITY),
            best_t: t0,
        }
    }

    /// Lanes of `fresh` start a new ray: `t0`, `t1` there, everything else as [`new`](Self::new).
    #[inline]
    pub fn restart(&mut self, fresh: T::Mask, t0: T, t1: T, m: &MarchParams<T>) {
        let zero = T::zero();
        self.t = T::select(fresh, t0, self.t);
        self.t1 = T::select(fresh, t1, self.t1);
        self.active = (self.active & !fresh) | (fresh & t0.lt(t1));
        self.hit = self.hit & !fresh;
        self.exhausted = self.exhausted & !fresh;
        self.steps = T::select(fresh, zero, self.steps);
        self.w = T::select(fresh, T::splat(m.omega), self.w);
        self.prev_d = T::select(fresh, zero, self.prev_d);
        self.prev_step = T::select(fresh, zero, self.prev_step);
        self.best_err = T::select(fresh, T::splat(f64::INFINITY), self.best_err);
        self.best_t = T::select(fresh, t0, self.best_t);
    }

    /// One step of every active lane, `d` being the distance at its current point: a hit if
    /// `d < ε(t)`; otherwise advance by `ω·d`, a miss once `t ≥ t1`. With ω > 1 (Enhanced Sphere
    /// Tracing, Keinert et al. 2014) a step that overshot — the unbounding spheres of two
    /// consecutive points no longer overlap — is undone back to the last safe point and that lane
    /// continues with ω = 1.
    #[inline]
    pub fn step(&mut self, d: T, m: &MarchParams<T>) {
        let (zero, one) = (T::zero(), T::one());
        let active = self.active;
        self.steps = self.steps + T::select(active, one, zero);
        let mut ok = active;
        if m.omega > 1.0 {
            let fail = active & (d.abs() + self.prev_d.abs()).lt(self.prev_step);
            // Back to the last point known safe; the next step evaluates there.
            self.t = T::select(fail, self.t - self.prev_step + self.prev_d, self.t);
            self.w = T::select(fail, one, self.w);
            self.prev_step = T::select(fail, zero, self.prev_step);
            ok = active & !fail;
        }
        if m.step_cap == StepCap::Best {
            let err = d / self.t.max(T::splat(1e-30));
            let better = ok & err.lt(self.best_err);
            self.best_err = T::select(better, err, self.best_err);
            self.best_t = T::select(better, self.t, self.best_t);
        }
        let h = ok & d.lt(m.epsilon(self.t));
        self.hit = self.hit | h;
        ok = ok & !h;
        let step = self.w * d;
        self.prev_d = T::select(ok, d, self.prev_d);
        self.prev_step = T::select(ok, step, self.prev_step);
        self.t = T::select(ok, self.t + step, self.t);
        self.active = active & !h & !(ok & self.t.ge(self.t1));
    }

    /// Retires the lanes of `capped` (still marching at the step cap) and returns the packet
    /// evaluations spent. With [`StepCap::Best`] the best candidate becomes a hit only if it is
    /// one, within [`CAP_HIT_FACTOR`] hit thresholds of the surface. A ray that grazes a surface
    /// closes in on it geometrically, too slowly for any cap; so where the last two distances,
    /// extrapolated linearly, reach zero before the ray's end, the point just past that root is
    /// evaluated, and if it is inside, the sign change is bisected onto the surface: a hit (a sign
    /// change along the ray is a surface the ray really crosses). Every other capped ray is a miss.
    #[inline]
    pub fn retire_capped(&mut self, f: &Eval<T>, ray: (&V3<T>, &V3<T>), capped: T::Mask, m: &MarchParams<T>) -> u32 {
        self.active = self.active & !capped;
        self.exhausted = self.exhausted | capped;
        if m.step_cap != StepCap::Best {
            return 0;
        }
        let d = self.best_err * self.best_t.max(T::splat(1e-30));
        let near = capped & d.lt(T::splat(CAP_HIT_FACTOR) * m.epsilon(self.best_t));
        let last_t = self.t;
        self.t = T::select(near, self.best_t, self.t);
        self.hit = self.hit | near;
        let grazing = capped & !near & self.prev_step.gt(T::zero());
        if !T::any(grazing) {
            return 0;
        }
        let (origin, dir) = ray;
        let at = |t: T| f(&(*origin + *dir * t));
        let d_last = at(last_t);
        let slope = (self.prev_d - d_last) / self.prev_step;
        let root = last_t + d_last / slope.max(T::splat(1e-30));
        let beyond = root + (root - last_t) * T::splat(0.25) + m.epsilon(root);
        let tried = grazing & slope.gt(T::zero()) & d_last.gt(T::zero()) & beyond.lt(self.t1);
        if !T::any(tried) {
            return 1;
        }
        let bracket = tried & at(beyond).lt(T::zero());
        let mut evals = 2;
        if T::any(bracket) {
            let (mut lo, mut hi) = (last_t, beyond);
            for _ in 0..32 {
                let mid = (lo + hi) * T::splat(0.5);
                let inside = at(mid).lt(T::zero());
                evals += 1;
                hi = T::select(inside, mid, hi);
                lo = T::select(inside, lo, mid);
                if !T::any(bracket & (hi - lo).gt(m.epsilon(lo))) {
                    break;
                }
            }
            self.t = T::select(bracket, lo, self.t);
            self.hit = self.hit | bracket;
        }
        evals
    }

    /// The last point known safe for the active lanes (after an over-relaxed step `t` may lie
    /// beyond it): where a lane handed to another marcher resumes.
    #[inline]
    pub fn safe_t(&self) -> T {
        T::select(self.active & self.prev_step.gt(T::zero()), self.t - self.prev_step + self.prev_d, self.t)
    }
}
