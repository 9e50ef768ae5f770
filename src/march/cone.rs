//! The cone pre-pass: one cone per 8×8-pixel sub-tile is marched first (eight cones per packet
//! evaluation), and every ray of the sub-tile starts where its cone stopped.
//!
//! Why it is safe: a ray at angle ≤ θ from the cone's axis is, at parameter s, within 2·s·sin(θ/2)
//! of the axis point at s. If f(axis(s)) = d, every point of every ray with parameter in
//! [s, s + d − 2·s·sin(θ/2)] lies inside the ball of radius d around axis(s), which holds no
//! surface. So the cone may advance by d − 2·s·sin(θ/2) and the rays may start where it stops.

use crate::camera::RayGen;
use crate::compile::Eval;
use crate::lanes::{Real, V3};
use glam::DVec3;

/// Side of a cone's sub-tile, pixels.
pub const CONE_TILE: usize = 8;
/// Cones per batch: one packet evaluation marches them all.
pub const CONES: usize = 8;
/// Sub-tiles across a tile; a tile is `CONE_COLS × (CONES / CONE_COLS)` sub-tiles, 64×8 pixels.
pub const CONE_COLS: usize = 8;
/// A tile's width in pixels.
pub const TILE_W: usize = CONE_COLS * CONE_TILE;
/// A tile's height in pixels.
pub const TILE_H: usize = CONES / CONE_COLS * CONE_TILE;

/// Index into [`cone_starts`]' result of the sub-tile holding pixel `(dx, dy)` of a tile.
#[inline]
pub fn cone_index(dx: usize, dy: usize) -> usize {
    (dy / CONE_TILE) * CONE_COLS + dx / CONE_TILE
}

/// Safe start distances for the sub-tiles of the tile whose top-left pixel is (`x0`, `y0`), in
/// the order of [`cone_index`]; `origin` is the camera-relative eye. Returns the
/// starts and the number of packet evaluations spent.
pub fn cone_starts<T: Real>(
    f: &Eval<T>,
    rays: &RayGen,
    origin: DVec3,
    (x0, y0): (usize, usize),
    (min_dist, max_dist): (f64, f64),
) -> ([f64; CONES], u32) {
    let mut axes = [DVec3::ZERO; CONES];
    let mut spread = [0.0; CONES];
    for (k, (axis, spread)) in axes.iter_mut().zip(spread.iter_mut()).enumerate() {
        let (sx, sy) = ((x0 + (k % CONE_COLS) * CONE_TILE) as f64, (y0 + (k / CONE_COLS) * CONE_TILE) as f64);
        let last = (CONE_TILE - 1) as f64;
        *axis = rays.dir(sx + last * 0.5, sy + last * 0.5);
        // 2·sin(θ/2) = |u − a| for the corner rays u (the farthest from the axis).
        *spread = [(0.0, 0.0), (last, 0.0), (0.0, last), (last, last)]
            .iter()
            .map(|&(dx, dy)| (rays.dir(sx + dx, sy + dy) - *axis).length())
            .fold(0.0, f64::max)
            * 1.001;
    }
    let mut starts = [min_dist; CONES];
    let mut evals = 0;
    for chunk in (0..CONES).step_by(T::LANES) {
        let lane = |i: usize| (chunk + i).min(CONES - 1);
        let o = V3::<T>::splat(origin);
        let dir = V3::<T>::from_lanes(|i| axes[lane(i)]);
        let k = T::from_lanes(|i| spread[lane(i)]);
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
        for i in 0..T::LANES.min(CONES - chunk) {
            starts[chunk + i] = s.lane(i).min(max_dist);
        }
    }
    (starts, evals)
}
