//! # octomarch
//!
//! Signed-distance-function scenes rendered by sphere tracing on the CPU, in SIMD packets of rays.
//! Every item lives at the crate root; this page walks the data path, stage by stage, with an
//! example that runs (as a doc test) for each.
//!
//! ## 1. The scene
//!
//! An [`Sdf`] is an immutable tree of primitives ([`sphere`], [`cube`], [`torus`], …), CSG
//! ([`Sdf::union`], [`Sdf::smooth_union`], …), rigid transforms, scales and domain warps. Every
//! builder checks its numbers and returns an [`SdfError`] for NaN, negative or zero sizes. A
//! [`Scene`] adds the [`Camera`], [`Lighting`], background and [`MarchSettings`]; with the
//! `script` feature, `load_scene` and `run_script` build one from the Rhai scene language.
//!
//! ```
//! use octomarch::{Camera, Material, Scene, cube, dvec3, sphere};
//!
//! # fn main() -> Result<(), octomarch::SdfError> {
//! let nut = cube(1.0)?.intersect(&sphere(1.2)?).rotate_y(0.5)?;
//! let mut scene = Scene::new(nut.material(Material::phong(0.2, dvec3(0.8, 0.3, 0.2), 0.5, 16.0)?));
//! scene.camera = Camera::look_at(dvec3(4.0, 3.0, 5.0), dvec3(0.0, 0.0, 0.0), 45.0);
//! scene.lighting.shadows = Some(16.0);
//! assert!(sphere(-1.0).is_err(), "a negative radius is refused");
//! # Ok(()) }
//! ```
//!
//! ## 2. Compiling
//!
//! [`simplify`] folds the tree (transforms into one matrix, constant blends into plain CSG), then
//! [`compile`] turns it into one closure over a lane type: [`f32`], [`f64`] (the reference), or a
//! SIMD vector ([`f32x8`], [`f32x16`], a [`Pair`] of them; [`SimdLanes`] is the renderer's). All
//! of them come from the same formulas, written once over the [`Real`] trait.
//!
//! ```
//! use octomarch::{V3, Vec3x8, compile, dvec3, f32x8, simplify, sphere, torus};
//!
//! # fn main() -> Result<(), octomarch::SdfError> {
//! let tree = simplify(&torus(1.0, 0.3)?.smooth_union(&sphere(0.5)?, 0.2)?);
//! let one = compile::<f64>(&tree);
//! let eight = compile::<f32x8>(&tree);
//! let points = Vec3x8::from_lanes(|i| dvec3(i as f64 * 0.3, 0.1, 0.0));
//! let d = eight(&points).to_array();
//! for i in 0..8 {
//!     let exact = one(&V3::splat(points.lane(i)));
//!     assert!((d[i] as f64 - exact).abs() < 1e-5);
//! }
//! # Ok(()) }
//! ```
//!
//! ## 3. Packets of rays
//!
//! The renderer generates a tile's rays ([`Camera::rays`], [`RayGen`]) into a [`RayBatch`]
//! (structure of arrays); a [`TileMarcher`] sphere-traces them, packet by packet with masked early
//! termination or as a stream, and writes each ray's outcome back into the batch: where it
//! stopped, its steps, and whether it hit or reached the step cap. Library users who march their
//! own rays use the same pieces.
//!
//! ```
//! use octomarch::{Camera, MarchParams, MarchSettings, RayBatch, Strategy, TileMarcher, V3, Real};
//! use octomarch::{compile, dvec3, f32x8, simplify, sphere};
//!
//! # fn main() -> Result<(), octomarch::SdfError> {
//! let tree = simplify(&sphere(1.0)?);
//! let dist = compile::<f32x8>(&tree);
//! let eye = dvec3(0.0, 0.0, 4.0);
//! let rays = Camera::look_at(eye, dvec3(0.0, 0.0, 0.0), 40.0).rays(64, 64);
//! let settings = MarchSettings::default();
//! let params = MarchParams::<f32x8>::new(&settings, rays.pixel_angle);
//! // One packet: eight pixels of the middle row, marched from the eye.
//! let mut batch = RayBatch::<f32x8>::default();
//! let dir = V3::<f32x8>::from_lanes(|i| rays.dir(28.0 + i as f64, 32.0));
//! batch.start(0, &dir, f32x8::splat(0.0), f32x8::splat(100.0), f32x8::LANE_BITS);
//! let marcher = TileMarcher { dist: &dist, single: None, origin: eye, params: &params, strategy: Strategy::Packets };
//! marcher.march(&mut batch, 8);
//! for i in 0..8 {
//!     assert_eq!(batch.hit[i], 1.0, "lane {i} hits the sphere");
//!     assert!((batch.t[i] - 3.0).abs() < 0.01, "about 3 units from the eye");
//! }
//! # Ok(()) }
//! ```
//!
//! ## 4. Rendering
//!
//! [`render`] spreads bands of rows over the cores (rayon), fills the 8×8 blocks that cannot see
//! the scene with the background, marches each 64×8 tile's packets on the tree pruned for that
//! tile, shades the hits (normals from the gradient, Phong, soft shadows, occlusion, fog) and
//! writes a [`Frame`]: RGBA (or BGRA, [`ColorOrder`], for a window), plus depth and steps when
//! [`Outputs`] asks, and [`Stats`]. A [`Prepared`] scene keeps its compiled trees between frames
//! (the window's loop).
//!
//! ```
//! use octomarch::{Outputs, RenderOptions, Scene, View, render, sphere};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let scene = Scene::new(sphere(1.0)?);
//! let frame = render(&scene, &RenderOptions::new(160, 90).with_outputs(Outputs::ALL));
//! assert!(frame.stats.hits > 0 && frame.stats.nan_pixels == 0);
//! assert_eq!(frame.depth.len(), 160 * 90);
//! let normals = render(&scene, &RenderOptions::new(160, 90).with_view(View::Normals));
//! let mut png = std::io::Cursor::new(Vec::new());
//! normals.write_png(&mut png)?;
//! # Ok(()) }
//! ```
//!
//! ## 5. Accuracy
//!
//! [`render_reference`] renders the same scene in f64 with a thousandth-of-a-pixel hit threshold,
//! bisected hits and a large step cap, and says where even it is unsure; [`compare`] measures a
//! frame against it ([`ErrorReport`]: hit mismatch, PSNR, depth error), [`error_image`] shows
//! where they differ, and [`sweep`] measures run time against error over a grid of settings.
//!
//! ```
//! use octomarch::{Outputs, RenderOptions, Scene, compare, cube, render, render_reference, sphere};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let scene = Scene::new(cube(1.0)?.difference(&sphere(1.3)?));
//! let opts = RenderOptions::new(96, 54).with_outputs(Outputs::ALL);
//! let e = compare(&render(&scene, &opts), &render_reference(&scene, &opts));
//! assert!(e.hit_mismatch < 0.001 && e.psnr_db > 40.0, "{e:?}");
//! # Ok(()) }
//! ```
//!
//! ## 6. Shaders
//!
//! The same simplified tree becomes WGSL: [`compute_shader`] gives the GPU backend's compute
//! shader, whose source holds the tree's structure and whose parameter buffer holds its numbers
//! (so a scene that moves but keeps its shape keeps its pipeline); with the `gpu` feature,
//! [`Backend::Gpu`] and [`Gpu`] run it through wgpu. [`export_glsl`] writes a Shadertoy image
//! shader and [`export_wgsl`] a standalone compute shader, numbers in place.
//!
//! ```
//! use octomarch::{Scene, View, compute_shader, export_glsl, sphere};
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let small = Scene::new(sphere(1.0)?);
//! let large = Scene::new(sphere(2.0)?);
//! let (a, b) = (compute_shader(&small, View::Color, 64, 36)?, compute_shader(&large, View::Color, 64, 36)?);
//! assert_eq!(a.source, b.source, "one structure, one pipeline");
//! assert_ne!(a.params, b.params, "the numbers differ");
//! assert!(export_glsl(&small, "a sphere")?.contains("void mainImage("));
//! # Ok(()) }
//! ```
//!
//! ## Features
//!
//! The core needs no optional feature; `script` (the Rhai scene language and the built-in
//! scenes), `window`, `plot`, `serde`, `cli` (the binary) and `fuzzing` (the `octomarch::fuzzing` module)
//! add the rest (see the README).
//!
//! Build with `-C target-cpu=native` (see the README): `wide` picks its SIMD instructions at
//! compile time, and without AVX an `f32x8` runs as two SSE halves (and without AVX-512 the SIMD
//! backend uses `f32x8`).

#![warn(missing_docs)]
// One module needs `unsafe` (the window's shared-memory present: Xlib and System V shared
// memory); it says so where it is declared, and nothing else may.
#![deny(unsafe_code)]

mod camera;
mod compile;
#[cfg(feature = "fuzzing")]
pub mod fuzzing;
#[cfg(feature = "gpu")]
mod gpu;
mod lanes;
mod march;
mod quality;
mod render;
mod scene;
mod sdf;
mod shade;
mod shader;
#[cfg(feature = "window")]
mod window;

// The API, one path per item, in the order of the data path.

// 1. The scene: a tree of shapes built in Rust or by a script, with camera, lights and settings.
pub use camera::{Camera, article_fov_y};
#[cfg(feature = "script")]
pub use scene::{
    BUILTIN_SCENES, Receiver, SceneScript, ScriptError, ScriptLimits, WORDS, Word, builtin_source, load_scene,
    load_script, registered_words, run_script, scene_source, suggestion,
};
pub use scene::{Scene, SettingValue, Settings, article_lights};
pub use sdf::{
    Aabb, Blend, MAX_PARAM, Material, Node, Primitive, Rgb, Sdf, SdfError, box3, capsule, cone, cube, cylinder,
    ellipsoid, octahedron, plane, round_box, simplify, sphere, torus,
};
pub use shade::{Fog, Light, Lighting, NormalMode, NormalSettings};

// 2. Compiling: the simplified tree as closures over a lane type.
pub use compile::{Eval, PacketSdf, RefSdf, ScalarSdf, compile};
pub use lanes::{MAX_LANES, Pair, Real, SimdLanes, V3, Vec3x8, f32x8, f32x16, simd_level};

// 3. Packets of rays: generation and sphere tracing.
pub use camera::{LaneRays, RayGen};
pub use march::{
    AIM_PAST, AIM_RATE, BATCH, CAP_HIT_FACTOR, CONVERGED, EARLY_PROBE, EpsilonMode, FINE_SLOPE, FINE_STEP,
    GRAZING_CHECK, LOOKS_PER_PROBE_REACH, MORE_LOOKS, MarchParams, MarchSettings, NARROW, OMEGA_MARGIN, OMEGA_MAX,
    PROBE, PROBE_MAX, REFILL_NODES, RayBatch, SettingsError, StepCap, Strategy, TIGHT_STRETCH, TileCost, TileMarcher,
    refill_wait,
};
pub use shade::{
    AO_REACH, GRAZING_NORMAL, NEAR_SLACK, NearTree, PENUMBRA_TOLERANCE, ShadowRays, ambient_occlusion, facing,
    near_exact_limit, near_reach_limit, penumbra_reference, soft_shadow, soft_shadow_near,
};

// 4. Rendering: tiles over the cores, shading, the frame and its statistics.
pub use render::{
    Backend, BackendError, ColorOrder, Frame, MAX_PIXELS, MAX_SIDE, Outputs, Phase, Prepared, RenderOptions, Stats,
    View, render, render_into, thread_pool, try_render, try_render_into,
};
// The GPU backend and exported shaders: the same tree as WGSL (and GLSL for Shadertoy).
#[cfg(feature = "gpu")]
pub use gpu::{Gpu, GpuError, GpuTimes, shared_gpu};
pub use shader::{ComputeShader, MAX_SHADER_NODES, ShaderError, compute_shader, eval_shader, export_glsl, export_wgsl};
#[cfg(feature = "window")]
pub use window::{Orbit, WINDOW_KEYS, WindowConfig, WindowError, WindowReport, display_available, run_window};

// 5. Accuracy: the f64 reference, error metrics, the settings sweep.
#[cfg(feature = "plot")]
pub use quality::plot_pareto;
pub use quality::{
    AMBIGUITY_TURN, CONFIRM_SPAN, CheckReport, ErrorReport, NodeFindings, ParetoPoint, REFERENCE_FIRST_STEPS,
    REFERENCE_MAX_STEPS, ambiguous_pixels, below_f32, check, compare, compare_resolved, confirmed_hits, error_image,
    pareto_front, reference_settings, render_reference, settings_grid, shadow_psnr, sweep,
};

/// Re-exported so library users build vectors with the same type the API takes.
pub use glam::{DMat3, DVec3, dvec3};
