//! The cone pre-pass: one cone per block of pixels is marched first (as many cones per packet
//! evaluation as there are lanes), and every ray of the block starts where its cone stopped.
//!
//! Why it is safe: a ray at angle ≤ θ from the cone's axis is, at parameter s, within 2·s·sin(θ/2)
//! of the axis point at s. If f(axis(s)) = d, every point of every ray with parameter in
//! [s, s + d − 2·s·sin(θ/2)] lies inside the ball of radius d around axis(s), which holds no
//! surface. So the cone may advance by d − 2·s·sin(θ/2) and the rays may start where it stops.

use crate::compile::Eval;
use crate::lanes::{Real, V3};
use crate::sdf::Aabb;
use glam::DVec3;

/// A cone of rays from the eye: its unit axis and `spread = 2·sin(θ/2)`, θ the largest angle
/// between the axis and a ray of the cone.
#[derive(Clone, Copy, Debug)]
pub struct Cone {
    /// Unit direction of the axis.
    pub axis: DVec3,
    /// `2·sin(θ/2)`.
    pub spread: f64,
}

/// Safe start distances for `cones` from `origin` (camera-relative), written to `starts` (one
/// per cone, none past `max_dist`); returns the number of packet evaluations spent. Where the
/// rays are clipped to `bounds` (whose points lie between `min_dist` and `max_dist` from the
/// eye), each cone starts where its axis enters the box grown by the cone's width at
/// `max_dist`, and one whose axis misses that box does not march: before it, and all along
/// such a cone, every ray of the cone lies outside `bounds`.
pub fn cone_starts<T: Real>(
    f: &Eval<T>,
    origin: DVec3,
    cones: &[Cone],
    bounds: Option<&Aabb>,
    (min_dist, max_dist): (f64, f64),
    starts: &mut [f64],
) -> u32 {
    let mut evals = 0;
    // Two packets of cones at a time, step by step: their evaluations are independent chains,
    // which the core overlaps (one packet's steps wait on each other).
    let mut chunks = cones.chunks(T::LANES).zip(starts.chunks_mut(T::LANES));
    let clip = bounds.map(|b| (b, origin));
    while let Some((a, starts_a)) = chunks.next() {
        let mut a = ConePacket::<T>::new(a, (min_dist, max_dist), clip);
        let mut b = chunks.next().map(|(b, starts_b)| (ConePacket::<T>::new(b, (min_dist, max_dist), clip), starts_b));
        let (o, end) = (V3::<T>::splat(origin), T::splat(max_dist));
        for _ in 0..48 {
            let live_b = match &mut b {
                Some((b, _)) if T::any(b.active) => {
                    let d = f(&(o + b.dir * b.s));
                    evals += 1;
                    b.advance(d, end)
                }
                _ => false,
            };
            let live_a = T::any(a.active) && {
                let d = f(&(o + a.dir * a.s));
                evals += 1;
                a.advance(d, end)
            };
            if !live_a && !live_b {
                break;
            }
        }
        a.write(starts_a, max_dist);
        if let Some((b, starts_b)) = b {
            b.write(starts_b, max_dist);
        }
    }
    evals
}

/// One packet of cones being marched.
struct ConePacket<T: Real> {
    dir: V3<T>,
    /// Each cone's spread.
    k: T,
    s: T,
    active: T::Mask,
}

impl<T: Real> ConePacket<T> {
    /// The cones of `chunk` from `min_dist`, or from where each enters `bounds` grown by its
    /// width at `max_dist` (see [`cone_starts`]).
    fn new(chunk: &[Cone], (min_dist, max_dist): (f64, f64), clip: Option<(&Aabb, DVec3)>) -> Self {
        let lane = |i: usize| &chunk[i.min(chunk.len() - 1)];
        let (dir, k) = (V3::<T>::from_lanes(|i| lane(i).axis), T::from_lanes(|i| lane(i).spread));
        let (mut s, mut active) = (T::splat(min_dist), T::mask_splat(true));
        if let Some((b, origin)) = clip.filter(|_| max_dist.is_finite()) {
            let widest = chunk.iter().map(|c| c.spread).fold(0.0, f64::max);
            // Grown by a further 10⁻⁵ of the range for the f32 rounding of the entry.
            let grown = b.expand((widest + 1e-5) * max_dist);
            let (enter, leave) = grown.clip_from::<T>(origin).interval(&dir);
            active = enter.lt(leave) & enter.lt(T::splat(max_dist));
            s = T::select(active, s.max(enter), T::splat(max_dist));
        }
        ConePacket { dir, k, s, active }
    }
    /// One step with distance `d`; whether a cone still marches.
    #[inline(always)]
    fn advance(&mut self, d: T, end: T) -> bool {
        let advance = d - self.k * self.s;
        // Stop once the cone's own width eats most of the step: the rays take over there.
        self.active = self.active & advance.gt(d * T::splat(0.25));
        self.s = T::select(self.active, self.s + advance, self.s);
        self.active = self.active & self.s.lt(end);
        T::any(self.active)
    }
    fn write(&self, starts: &mut [f64], max_dist: f64) {
        for (i, start) in starts.iter_mut().enumerate() {
            *start = self.s.lane(i).min(max_dist);
        }
    }
}
