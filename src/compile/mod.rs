//! Tree → closures. One generic builder serves every lane type: [`ScalarSdf`] (f32, one point),
//! [`PacketSdf`] (eight points in `f32x8`) and [`RefSdf`] (f64, the reference), so the three
//! cannot disagree about a formula. Constants are rounded to the lane type once, at build time.

mod balls;
mod distance;
mod inline;
mod material;
mod repeat;
mod rigid;
#[cfg(test)]
mod same_bits;
mod union;
mod variants;

pub use distance::{Eval, compile};
pub(crate) use distance::{MAX_COORD, compile_unclamped};
pub use material::{MaterialEval, MaterialTable, compile_materials};
pub use variants::{TileTree, Variant, Variants};

use crate::lanes::f32x8;

/// Distance on one f32 point.
pub type ScalarSdf = Eval<f32>;
/// Distance on eight points at once.
pub type PacketSdf = Eval<f32x8>;
/// Distance in f64 (ground truth for accuracy work).
pub type RefSdf = Eval<f64>;
