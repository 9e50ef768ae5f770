//! # octomarch
//!
//! Signed-distance-function scenes rendered by sphere tracing on the CPU, in SIMD packets of rays.
//!
//! The data path: a [`Scene`] (from the Rust builder API or a Rhai script) holds an [`Sdf`] tree;
//! the tree is [simplified](sdf::simplify) and [compiled](compile::compile) into closures over a
//! lane type ([`f32`], [`f64`], [`f32x8`], [`f32x16`] or a [`Pair`] of them); the
//! [renderer](mod@render) spreads bands of rows over the cores, fills the 8×8 blocks that cannot see
//! the scene with the background, marches each 64×8 tile's packets ([`SimdLanes`]: 8×4 pixels as
//! `Pair<f32x16>` with AVX-512, 4×4 as `Pair<f32x8>` elsewhere) with masked early termination on
//! the tree pruned for that tile, shades the hits and writes a [`Frame`].
//!
//! ```
//! use octomarch::{Scene, RenderOptions, render, sphere, cube};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let shape = cube(1.0)?.intersect(&sphere(1.2)?).rotate_y(0.5)?;
//! let frame = render(&Scene::new(shape), &RenderOptions::new(160, 90));
//! assert!(frame.stats.hits > 0);
//! # Ok(()) }
//! ```
//!
//! The core needs no optional feature; `script` (the Rhai scene language and the built-in
//! scenes), `window`, `plot`, `serde`, `cli` (the binary) and `fuzzing` add the rest (see the
//! README).
//!
//! Build with `-C target-cpu=native` (see the README): `wide` picks its SIMD instructions at
//! compile time, and without AVX an `f32x8` runs as two SSE halves (and without AVX-512 the SIMD
//! backend uses `f32x8`).

#![warn(missing_docs)]

mod camera;
pub mod compile;
#[cfg(feature = "fuzzing")]
pub mod fuzzing;
mod lanes;
pub mod march;
pub mod quality;
pub mod render;
pub mod scene;
pub mod sdf;
pub mod shade;
#[cfg(feature = "window")]
pub mod window;

pub use camera::{Camera, LaneRays, RayGen, article_fov_y};
pub use lanes::{MAX_LANES, Pair, Real, SimdLanes, V3, Vec3x8, f32x8, f32x16, simd_level};
pub use render::{Backend, Frame, Outputs, Phase, RenderOptions, Stats, View, render, render_into};
pub use scene::Scene;
#[cfg(feature = "script")]
pub use scene::{ScriptError, load_scene, run_script};
pub use sdf::{
    Material, Sdf, SdfError, box3, capsule, cone, cube, cylinder, ellipsoid, octahedron, plane, round_box, sphere,
    torus,
};

/// Re-exported so library users build vectors with the same type the API takes.
pub use glam::{DVec3, dvec3};
