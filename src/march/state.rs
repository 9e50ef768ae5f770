//! The per-lane state of sphere tracing and the one step every marcher takes: the packet marcher
//! ([`march`](super::march)) and the ray stream ([`march_stream`](super::march_stream)) both
//! drive this, so a ray's arithmetic does not depend on which marcher or lane carried it.

use super::{MarchParams, StepCap};
use crate::lanes::Real;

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

    /// Retires the lanes of `capped` (still marching at the step cap): with [`StepCap::Best`] the
    /// best candidate becomes a hit if it lies within a pixel's footprint of the surface.
    #[inline]
    pub fn retire_capped(&mut self, capped: T::Mask, m: &MarchParams<T>) {
        self.active = self.active & !capped;
        self.exhausted = self.exhausted | capped;
        if m.step_cap == StepCap::Best {
            let near = capped & self.best_err.lt(m.pixel_angle);
            self.t = T::select(near, self.best_t, self.t);
            self.hit = self.hit | near;
        }
    }

    /// The last point known safe for the active lanes (after an over-relaxed step `t` may lie
    /// beyond it): where a lane handed to another marcher resumes.
    #[inline]
    pub fn safe_t(&self) -> T {
        T::select(self.active & self.prev_step.gt(T::zero()), self.t - self.prev_step + self.prev_d, self.t)
    }
}
