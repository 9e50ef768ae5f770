//! The cone pre-pass: one cone per block of pixels is marched first (as many cones per packet
//! evaluation as there are lanes), and every ray of the block starts where its cone stopped.
//!
//! Why it is safe: a ray at angle ≤ θ from the cone's axis is, at parameter s, within 2·s·sin(θ/2)
//! of the axis point at s. If f(axis(s)) = d, every point of every ray with parameter in
//! [s, s + d − 2·s·sin(θ/2)] lies inside the ball of radius d around axis(s), which holds no
//! surface. So the cone may advance by d − 2·s·sin(θ/2) and the rays may start where it stops.

use crate::compile::Eval;
use crate::lanes::{Real, V3};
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
/// per cone, none past `max_dist`); returns the number of packet evaluations spent.
pub fn cone_starts<T: Real>(
    f: &Eval<T>,
    origin: DVec3,
    cones: &[Cone],
    (min_dist, max_dist): (f64, f64),
    starts: &mut [f64],
) -> u32 {
    let mut evals = 0;
    for (chunk, starts) in cones.chunks(T::LANES).zip(starts.chunks_mut(T::LANES)) {
        let lane = |i: usize| &chunk[i.min(chunk.len() - 1)];
        let o = V3::<T>::splat(origin);
        let dir = V3::<T>::from_lanes(|i| lane(i).axis);
        let k = T::from_lanes(|i| lane(i).spread);
        let (mut s, end) = (T::splat(min_dist), T::splat(max_dist));
        let mut active = T::mask_splat(true);
        for _ in 0..48 {
            let d = f(&(o + dir * s));
            evals += 1;
            let advance = d - k * s;
            // Stop once the cone's own width eats most of the step: the rays take over there.
            active = active & advance.gt(d * T::splat(0.25));
            s = T::select(active, s + advance, s);
            active = active & s.lt(end);
            if !T::any(active) {
                break;
            }
        }
        for (i, start) in starts.iter_mut().enumerate() {
            *start = s.lane(i).min(max_dist);
        }
    }
    evals
}
