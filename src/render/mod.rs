//! Rendering: a scene compiled for one lane type, bands of rows spread over the cores with rayon,
//! blocks that cannot see the scene filled, 8×4- or 4×4-pixel packets (single pixels for the scalar
//! backend) marched on the tree pruned per tile, and shaded.

mod band;
mod cull;
mod frame;
mod packet;
mod prepared;
mod tiling;

pub use frame::{Frame, Outputs, Phase, Stats, View};
pub use prepared::Prepared;

use crate::lanes::SimdLanes;
use crate::scene::Scene;
use std::fmt;
use std::time::Instant;

/// Which evaluator renders.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Backend {
    /// One ray at a time in f32: the baseline and the oracle.
    Scalar,
    /// Packets of rays: [`SimdLanes`] (32 lanes with AVX-512, sixteen
    /// elsewhere: two registers a call).
    Simd,
    /// The f64 reference renderer ([`render_reference`](crate::quality::render_reference)): the
    /// ground truth the others are measured against, slow.
    Reference,
}

impl Backend {
    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Scalar => "scalar",
            Backend::Simd => "simd",
            Backend::Reference => "reference",
        }
    }
}

impl fmt::Display for Backend {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(self.name())
    }
}

/// What to render.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RenderOptions {
    /// Width in pixels.
    pub width: u32,
    /// Height in pixels.
    pub height: u32,
    /// Evaluator.
    pub backend: Backend,
    /// What the colour buffer shows.
    pub view: View,
    /// Which buffers besides colour are written (depth and step counts cost stores per pixel).
    pub outputs: Outputs,
    /// Whether to time the phases of the render into [`Stats::phase_ms`] (costs a clock read per
    /// phase per tile and per shaded packet: for profiling runs, not for timed frames).
    pub phases: bool,
}

impl RenderOptions {
    /// Colour view with the SIMD backend, colour buffer only.
    pub fn new(width: u32, height: u32) -> Self {
        RenderOptions {
            width,
            height,
            backend: Backend::Simd,
            view: View::Color,
            outputs: Outputs::COLOR,
            phases: false,
        }
    }
    /// The same options with another backend.
    pub fn with_backend(self, backend: Backend) -> Self {
        RenderOptions { backend, ..self }
    }
    /// The same options with another view.
    pub fn with_view(self, view: View) -> Self {
        RenderOptions { view, ..self }
    }
    /// The same options writing the depth and step buffers too.
    pub fn with_outputs(self, outputs: Outputs) -> Self {
        RenderOptions { outputs, ..self }
    }
}

/// Largest accepted image side, and pixel count (a 16k × 16k frame).
pub const MAX_SIDE: u32 = 16384;
/// Largest accepted pixel count.
pub const MAX_PIXELS: u64 = 16384 * 16384;

/// Renders `scene` on the current rayon pool (use `pool.install` to choose the thread count).
pub fn render(scene: &Scene, opts: &RenderOptions) -> Frame {
    let mut frame = Frame::new(opts.width, opts.height);
    render_into(scene, opts, &mut frame);
    frame
}

/// Renders into an existing frame (resized if needed), so a window loop allocates nothing.
pub fn render_into(scene: &Scene, opts: &RenderOptions, frame: &mut Frame) {
    let start = Instant::now();
    match opts.backend {
        Backend::Scalar => Prepared::<f32>::new(scene).render_into(opts, frame),
        Backend::Simd => Prepared::<SimdLanes>::new(scene).render_into(opts, frame),
        Backend::Reference => *frame = crate::quality::render_reference(scene, opts),
    }
    frame.stats.ms = start.elapsed().as_secs_f64() * 1e3;
}

/// A rayon pool with `threads` workers (0 = one per core).
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, rayon::ThreadPoolBuildError> {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build()
}
