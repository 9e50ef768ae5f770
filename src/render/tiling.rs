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

/// Index of the block holding pixel `(dx, dy)` of a tile (offsets from its top-left pixel).
#[inline]
pub(crate) fn block_index(dx: usize, dy: usize) -> usize {
    (dy / BLOCK) * TILE_BLOCKS + dx / BLOCK
}

/// The cones of the blocks of the tile whose top-left pixel is (`x0`, `y0`), in the order of
/// [`block_index`]: each block's centre ray, and how far its corner rays stray from it.
pub(crate) fn block_cones(rays: &RayGen, (x0, y0): (usize, usize)) -> [Cone; TILE_BLOCKS] {
    let last = (BLOCK - 1) as f64;
    std::array::from_fn(|k| {
        let (sx, sy) = ((x0 + k * BLOCK) as f64, y0 as f64);
        let axis = rays.dir(sx + last * 0.5, sy + last * 0.5);
        // 2·sin(θ/2) = |u − a| for the corner rays u (the farthest from the axis).
        let spread = [(0.0, 0.0), (last, 0.0), (0.0, last), (last, last)]
            .iter()
            .map(|&(dx, dy)| (rays.dir(sx + dx, sy + dy) - axis).length())
            .fold(0.0, f64::max)
            * 1.001;
        Cone { axis, spread }
    })
}
