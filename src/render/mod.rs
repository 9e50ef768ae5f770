//! Rendering: a scene compiled for one lane type, bands of rows spread over the cores with rayon,
//! blocks that cannot see the scene filled, 8×4- or 4×4-pixel packets (single pixels for the scalar
//! backend) marched on the tree pruned per tile, and shaded.

mod band;
mod cull;
mod frame;
mod packet;
mod prepared;
mod tiling;

pub use frame::{ColorOrder, Frame, Outputs, Phase, Stats, View};
pub use prepared::Prepared;
#[cfg(feature = "gpu")]
pub(crate) use prepared::{depth_range, grey_by_depth};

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
    /// The scene as a WGSL compute shader through wgpu (the `gpu` feature; see
    /// [`Gpu`](crate::Gpu)): the same march and shading in f32, one pixel an invocation.
    Gpu,
}

impl Backend {
    /// The CLI name.
    pub fn name(self) -> &'static str {
        match self {
            Backend::Scalar => "scalar",
            Backend::Simd => "simd",
            Backend::Reference => "reference",
            Backend::Gpu => "gpu",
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
    /// The byte order of the colour pixels ([`ColorOrder::Bgra`] for a window's buffer).
    pub order: ColorOrder,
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
            order: ColorOrder::Rgba,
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
    /// The same options with the colour pixels in another byte order.
    pub fn with_order(self, order: ColorOrder) -> Self {
        RenderOptions { order, ..self }
    }
}

/// Largest accepted image side, and pixel count (a 16k × 16k frame).
pub const MAX_SIDE: u32 = 16384;
/// Largest accepted pixel count.
pub const MAX_PIXELS: u64 = 16384 * 16384;

/// Renders `scene` on the current rayon pool (use `pool.install` to choose the thread count).
///
/// # Panics
///
/// With [`Backend::Gpu`] where the GPU backend cannot render (see [`try_render`]).
pub fn render(scene: &Scene, opts: &RenderOptions) -> Frame {
    let mut frame = Frame::new(opts.width, opts.height);
    render_into(scene, opts, &mut frame);
    frame
}

/// Renders into an existing frame (resized if needed), so a window loop allocates nothing.
///
/// # Panics
///
/// With [`Backend::Gpu`] where the GPU backend cannot render (see [`try_render_into`]).
pub fn render_into(scene: &Scene, opts: &RenderOptions, frame: &mut Frame) {
    if let Err(e) = try_render_into(scene, opts, frame) {
        panic!("{e}");
    }
}

/// Renders `scene`; only [`Backend::Gpu`] can fail (no adapter, a build without the `gpu`
/// feature, a shader the driver refused).
pub fn try_render(scene: &Scene, opts: &RenderOptions) -> Result<Frame, BackendError> {
    let mut frame = Frame::new(opts.width, opts.height);
    try_render_into(scene, opts, &mut frame)?;
    Ok(frame)
}

/// [`try_render`] into an existing frame.
pub fn try_render_into(scene: &Scene, opts: &RenderOptions, frame: &mut Frame) -> Result<(), BackendError> {
    let start = Instant::now();
    match opts.backend {
        Backend::Scalar => Prepared::<f32>::new(scene).render_into(opts, frame),
        Backend::Simd => Prepared::<SimdLanes>::new(scene).render_into(opts, frame),
        Backend::Reference => *frame = crate::quality::render_reference(scene, opts),
        Backend::Gpu => gpu_frame(scene, opts, frame)?,
    }
    frame.stats.ms = start.elapsed().as_secs_f64() * 1e3;
    Ok(())
}

#[cfg(feature = "gpu")]
fn gpu_frame(scene: &Scene, opts: &RenderOptions, frame: &mut Frame) -> Result<(), BackendError> {
    let mut gpu = crate::gpu::shared_gpu().map_err(|e| BackendError(e.0))?;
    gpu.render_into(scene, opts, frame).map(|_| ()).map_err(|e| BackendError(e.0))
}

#[cfg(not(feature = "gpu"))]
fn gpu_frame(_: &Scene, _: &RenderOptions, _: &mut Frame) -> Result<(), BackendError> {
    Err(BackendError("this build has no GPU backend (build with the `gpu` feature)".into()))
}

/// Why a backend could not render (only the GPU backend can fail).
#[derive(Clone, Debug, PartialEq)]
pub struct BackendError(pub String);

impl fmt::Display for BackendError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for BackendError {}

/// A rayon pool with `threads` workers (0 = one per core).
pub fn thread_pool(threads: usize) -> Result<rayon::ThreadPool, rayon::ThreadPoolBuildError> {
    rayon::ThreadPoolBuilder::new().num_threads(threads).build()
}
