//! The penumbra model over the continuous ray, for the reference renderer: what
//! [`soft_shadow`](super::soft_shadow) estimates from samples, computed to a stated tolerance.

use super::shadow::{SHADOW_START, ShadowRays};
use crate::compile::Eval;
use crate::lanes::{Real, V3};

/// How far [`penumbra_reference`] may lie above the model's true minimum, in visibility: half of
/// one grey level of an 8-bit picture.
pub const PENUMBRA_TOLERANCE: f64 = 2e-3;
/// Most evaluations one reference shadow ray takes.
const PENUMBRA_SAMPLES: u32 = 1 << 20;
/// Subdivisions of one step at most (a step then splits into pieces 2⁻²⁴ of its length).
const PENUMBRA_DEPTH: u32 = 24;

/// Visibility within [`PENUMBRA_TOLERANCE`] of `clamp(min k·f(start + dir·t)/t, 0, 1)` over
/// `t ∈ [10⁻³, max_t]` for each of `rays`, per active lane (1 elsewhere), and the evaluations
/// taken by the lane that took most. The tree is taken to be 1-Lipschitz; `lipschitz` false
/// (repetitions of bounds, which may jump at cell walls) takes a bound of 2 as a margin.
///
/// Between two samples at `a` and `b` the tree is at least `(f(a) + f(b) − L·(b − a))/2` (the
/// two Lipschitz cones meet there), so `k·f/t` is at least `k` times that over `b`. The ray
/// steps by the largest `h` that keeps the one-sample bound `k(f − L·h)/(t + h)` at or above
/// the current minimum less the tolerance, but at least `f/32` (near a flat minimum that bound
/// allows only tiny steps); wherever the two-sample bound of a step then falls below the
/// minimum less the tolerance, the step is halved, recursively, until it does not. So no dip
/// between samples escapes by more than the tolerance, kinks included. A ray stops once its
/// visibility is within the tolerance of 0, at `max_t`, or after 2²⁰ evaluations.
pub fn penumbra_reference<T: Real>(f: &Eval<T>, rays: &ShadowRays<T>) -> (T, u32) {
    let &ShadowRays { start: p, dir: l, max_t, k, active, lipschitz } = rays;
    let bits = T::bitmask(active);
    let mut most = 0;
    let res = T::from_lanes(|i| {
        if bits >> i & 1 == 0 {
            return 1.0;
        }
        let (start, dir) = (p.lane(i), l.lane(i));
        let mut ray = Ray {
            at: |t: f64| f(&V3::splat(start + dir * t)).lane(0),
            k,
            slope: if lipschitz { 1.0 } else { 2.0 },
            res: 1.0,
            evals: 0,
        };
        ray.march(max_t.lane(i));
        most = most.max(ray.evals);
        ray.res.clamp(0.0, 1.0)
    });
    (res, most)
}

/// One reference shadow ray: the distance along it, and the minimum found so far.
struct Ray<F: Fn(f64) -> f64> {
    at: F,
    k: f64,
    /// The Lipschitz bound taken.
    slope: f64,
    /// The smallest `k·f/t` sampled.
    res: f64,
    evals: u32,
}

impl<F: Fn(f64) -> f64> Ray<F> {
    /// The distance at `t`, counted and taken into the minimum.
    fn sample(&mut self, t: f64) -> f64 {
        let d = (self.at)(t);
        self.evals += 1;
        self.res = self.res.min(self.k * d / t);
        d
    }

    /// Whether the ray is done: visibility within the tolerance of 0, or out of evaluations.
    fn done(&self) -> bool {
        self.res <= PENUMBRA_TOLERANCE || self.res.is_nan() || self.evals >= PENUMBRA_SAMPLES
    }

    fn march(&mut self, max_t: f64) {
        let mut t = SHADOW_START;
        let mut d = self.sample(t);
        while t < max_t && !self.done() {
            let target = self.res - PENUMBRA_TOLERANCE;
            let h = ((self.k * d - target * t) / (self.k * self.slope + target)).max(d / 32.0);
            let next = (t + h.max(1e-9 * (1.0 + t))).min(max_t);
            let dn = self.sample(next);
            self.refine(t, d, next, dn, 0);
            (t, d) = (next, dn);
        }
    }

    /// Halves `[a, b]` (distances `da`, `db`) until the two-sample bound of every piece stays
    /// within the tolerance of the minimum.
    fn refine(&mut self, a: f64, da: f64, b: f64, db: f64, depth: u32) {
        let lowest = (da + db - self.slope * (b - a)) * 0.5;
        if self.k * lowest / b >= self.res - PENUMBRA_TOLERANCE || depth >= PENUMBRA_DEPTH || self.done() {
            return;
        }
        let m = 0.5 * (a + b);
        let dm = self.sample(m);
        self.refine(a, da, m, dm, depth + 1);
        self.refine(m, dm, b, db, depth + 1);
    }
}
