//! How a frame is cut up: 8×8-pixel blocks (the unit of culling and of the cone pre-pass), tiles
//! of 8×1 blocks (the unit of per-tile pruning and of one ray batch), bands of one tile row (the
//! unit rayon spreads over the cores).

use crate::camera::RayGen;
use crate::march::{BATCH, Cone};

/// Side of a block, pixels.
pub(crate) const BLOCK: usize = 8;
/// Blocks across a tile.
pub(crate) const TILE_BLOCKS: usize = 8;
/// A tile's width in pixels.
pub(crate) const TILE_W: usize = TILE_BLOCKS * BLOCK;
/// A tile's height in pixels (one block row).
pub(crate) const TILE_H: usize = BLOCK;

// A tile's rays are one batch.
const _: () = assert!(TILE_W * TILE_H <= BATCH);

/// Most cones a tile marches: two rows of sixteen 4×4 cells.
pub(crate) const MAX_CONES: usize = 4 * TILE_BLOCKS;

/// The pixels one cone covers for lane type `T`: a 4×4 cell where a packet has 16 lanes or more
/// (a 4×4 packet then has a cone of its own, an 8×4 one spans two; a narrow cone stops closer to
/// the surfaces: Part 6 at 1080p marched 9 % less time than from 8×8 cones, for twice the cones'
/// time, 2 % faster in all), a whole 8×8 block otherwise.
#[inline]
pub(crate) fn cone_cell<T: crate::lanes::Real>() -> (usize, usize) {
    if T::LANES >= 16 { (BLOCK / 2, BLOCK / 2) } else { (BLOCK, BLOCK) }
}

/// Index of the cone cell (`cell` pixels) holding pixel `(dx, dy)` of a tile (offsets from its
/// top-left pixel), row by row.
#[inline]
pub(crate) fn cone_index((cw, ch): (usize, usize), dx: usize, dy: usize) -> usize {
    (dy / ch) * (TILE_W / cw) + dx / cw
}

/// The cones of the tile whose top-left pixel is (`x0`, `y0`), one per `cell`, in the order of
/// [`cone_index`] (cells past the image's edge included: their rays are just never used): each
/// cell's centre ray, and how far its corner rays stray from it. Returns them and their number.
pub(crate) fn tile_cones(
    rays: &RayGen,
    (x0, y0): (usize, usize),
    (cw, ch): (usize, usize),
) -> ([Cone; MAX_CONES], usize) {
    let per_row = TILE_W / cw;
    let n = per_row * (TILE_H / ch);
    let (lx, ly) = ((cw - 1) as f64, (ch - 1) as f64);
    let mut cones = [Cone { axis: glam::DVec3::Z, spread: 0.0 }; MAX_CONES];
    for (k, cone) in cones[..n].iter_mut().enumerate() {
        let (sx, sy) = ((x0 + (k % per_row) * cw) as f64, (y0 + (k / per_row) * ch) as f64);
        let axis = rays.dir(sx + lx * 0.5, sy + ly * 0.5);
        // 2·sin(θ/2) = |u − a| for the corner rays u (the farthest from the axis).
        let spread = [(0.0, 0.0), (lx, 0.0), (0.0, ly), (lx, ly)]
            .iter()
            .map(|&(dx, dy)| (rays.dir(sx + dx, sy + dy) - axis).length())
            .fold(0.0, f64::max)
            * 1.001;
        *cone = Cone { axis, spread };
    }
    (cones, n)
}
