//! Arguments shared by the subcommands, and their validation.

use crate::Failure;
use clap::{Args, Parser, Subcommand};

fn long_version() -> &'static str {
    Box::leak(format!("{} (simd: {})", env!("CARGO_PKG_VERSION"), octomarch::simd_level()).into_boxed_str())
}

/// Signed-distance-function scenes, sphere-traced on the CPU in SIMD packets of rays.
#[derive(Parser, Debug)]
#[command(name = "octomarch", version, long_version = long_version())]
pub struct Cli {
    #[command(subcommand)]
    pub command: Option<Command>,
}

#[derive(Subcommand, Debug)]
pub enum Command {
    /// Render a scene to a PNG.
    Render(RenderArgs),
    /// Time the backends on a scene, alternating them frame by frame.
    Bench(BenchArgs),
    /// Open a real-time window (needs an X11 display; Xvfb works for headless runs).
    Window(WindowArgs),
    /// Compare the SIMD render with the f64 reference renderer.
    Error(ErrorArgs),
    /// Sweep march settings: run time against error, with the Pareto front.
    Pareto(ParetoArgs),
    /// Sampling checks on every node: NaN, Lipschitz ratio, overestimation.
    Check(CheckArgs),
    /// Render a frame range into DIR/frame_NNNNN.png, in shards for a cluster, resuming.
    Animate(AnimateArgs),
    /// Assemble the frames `animate` wrote into an animated GIF, for sharing.
    Gif(GifArgs),
    /// Write the scene as a Shadertoy GLSL image shader (--glsl) or a WGSL compute shader (--wgsl).
    Export(ExportArgs),
    /// List the built-in scenes.
    Scenes,
}

/// Scene, size and time: what every rendering command takes.
#[derive(Args, Debug, Clone)]
pub struct SceneArgs {
    /// A `.rhai` file or a built-in scene name (see `octomarch scenes`).
    #[arg(default_value = "part6")]
    pub scene: String,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "640x360", allow_hyphen_values = true)]
    pub size: String,
    /// Scene time in seconds (the script's `t`).
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub time: f64,
}

#[derive(Args, Debug)]
pub struct RenderArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Output PNG.
    #[arg(short, long, default_value = "out.png")]
    pub output: String,
    /// scalar, simd or reference (the f64 ground truth, slow).
    #[arg(long, default_value = "simd")]
    pub backend: String,
    /// Worker threads (0 = one per core).
    #[arg(long, default_value_t = 0, allow_negative_numbers = true, value_parser = parse_threads)]
    pub threads: usize,
    /// color, depth, steps, normals, shadows, or error (against the f64 reference).
    #[arg(long, default_value = "color")]
    pub view: String,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
#[command(group(clap::ArgGroup::new("language").required(true).args(["glsl", "wgsl"])))]
pub struct ExportArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// A Shadertoy image shader (mainImage, iResolution).
    #[arg(long)]
    pub glsl: bool,
    /// A WGSL compute shader for a frame of --size.
    #[arg(long)]
    pub wgsl: bool,
    /// Output file (default: standard output).
    #[arg(short, long)]
    pub output: Option<String>,
}

#[derive(Args, Debug)]
pub struct AnimateArgs {
    /// A `.rhai` file or a built-in scene name (see `octomarch scenes`).
    #[arg(default_value = "part6")]
    pub scene: String,
    /// Frames A..B (B not included); frame i is the scene at t = i / fps.
    #[arg(long, default_value = "0..60", allow_hyphen_values = true)]
    pub frames: String,
    /// Frames per second of scene time.
    #[arg(long, default_value_t = 30.0, allow_negative_numbers = true)]
    pub fps: f64,
    /// Directory the frames go to (created if missing).
    #[arg(short, long)]
    pub output: String,
    /// Image size, WIDTHxHEIGHT.
    #[arg(long, default_value = "640x360", allow_hyphen_values = true)]
    pub size: String,
    /// This process's part: K/N (every N-th frame from the K-th), slurm (from
    /// SLURM_ARRAY_TASK_ID, _MIN and _COUNT) or k8s/N (from JOB_COMPLETION_INDEX).
    #[arg(long, default_value = "0/1", allow_hyphen_values = true)]
    pub shard: String,
    /// Print one JSON summary on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct GifArgs {
    /// The directory holding frame_NNNNN.png files.
    pub dir: String,
    /// The GIF to write.
    #[arg(short, long)]
    pub output: String,
    /// Frames per second of the GIF (GIF delays are in hundredths of a second).
    #[arg(long, default_value_t = 24.0, allow_negative_numbers = true)]
    pub fps: f64,
}

#[derive(Args, Debug)]
pub struct BenchArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Frames per backend.
    #[arg(long, default_value_t = 7, allow_negative_numbers = true)]
    pub frames: usize,
    /// Configurations to time, comma-separated: scalar (one thread), simd1 (SIMD, one thread),
    /// simd (SIMD, every core), gpu (the GPU backend, frame read back; skipped with a notice
    /// where no adapter exists unless named), fill (filling the colour buffer: the floor).
    /// [default: scalar,simd1,simd,gpu,fill]
    #[arg(long)]
    pub backends: Option<String>,
    /// March with octomarch's default settings instead of the scene's own (its distance range
    /// kept), as the accuracy tests do.
    #[arg(long)]
    pub default_march: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct ErrorArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Also write the error picture here.
    #[arg(short, long)]
    pub output: Option<String>,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct ParetoArgs {
    #[command(flatten)]
    pub scene: SceneArgs,
    /// Directory for pareto.csv and pareto.png.
    #[arg(short, long, default_value = "pareto")]
    pub output: String,
    /// Timed renders per setting (the median is kept).
    #[arg(long, default_value_t = 3, allow_negative_numbers = true)]
    pub repeats: usize,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct CheckArgs {
    /// A `.rhai` file or a built-in scene name (see `octomarch scenes`).
    #[arg(default_value = "part6")]
    pub scene: String,
    /// Scene time in seconds.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub time: f64,
    /// Points sampled at the root (each other node gets an eighth, at least 64).
    #[arg(long, default_value_t = 20_000, allow_negative_numbers = true)]
    pub samples: usize,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
}

#[derive(Args, Debug)]
pub struct WindowArgs {
    /// A `.rhai` file or a built-in scene name (see `octomarch scenes`).
    #[arg(default_value = "part6")]
    pub scene: String,
    /// Window size, WIDTHxHEIGHT.
    #[arg(long, default_value = "1280x720", allow_hyphen_values = true)]
    pub size: String,
    /// Start time in seconds.
    #[arg(long, default_value_t = 0.0, allow_negative_numbers = true)]
    pub time: f64,
    /// Start with time frozen.
    #[arg(long)]
    pub pause: bool,
    /// Adapt the render scale to hold this frame rate.
    #[arg(long)]
    pub target_fps: Option<f64>,
    /// Cap the presentation rate (frames per second).
    #[arg(long)]
    pub max_fps: Option<f64>,
    /// Exit after N rendered frames (each frame is rendered, even when nothing moves).
    #[arg(long)]
    pub frames: Option<u64>,
    /// Write the last frame to this PNG on exit.
    #[arg(long)]
    pub screenshot: Option<String>,
    /// Start with the on-screen overlay shown (Tab toggles it).
    #[arg(long)]
    pub overlay: bool,
    /// Print one JSON object on stdout.
    #[arg(long)]
    pub json: bool,
    /// The backend to start with: scalar, simd, gpu or reference (keys 1–4 switch).
    #[arg(long, default_value = "simd")]
    pub backend: String,
}

/// Parses `WIDTHxHEIGHT` within the renderer's limits.
pub fn parse_size(s: &str) -> Result<(u32, u32), Failure> {
    let bad = || Failure::input(format!("--size: expected WIDTHxHEIGHT such as 640x360, got '{s}'"));
    let (w, h) = s.split_once(['x', 'X']).ok_or_else(bad)?;
    let (w, h): (u32, u32) = (w.trim().parse().map_err(|_| bad())?, h.trim().parse().map_err(|_| bad())?);
    let max = octomarch::MAX_SIDE;
    if w == 0 || h == 0 || w > max || h > max || w as u64 * h as u64 > octomarch::MAX_PIXELS {
        return Err(Failure::input(format!(
            "--size: {w}x{h} is out of range (each side 1..={max}, at most {} pixels)",
            octomarch::MAX_PIXELS
        )));
    }
    Ok((w, h))
}

/// Checks `--time`.
pub fn check_time(t: f64) -> Result<f64, Failure> {
    if t.is_finite() { Ok(t) } else { Err(Failure::input(format!("--time: expected a finite number, got {t}"))) }
}

/// Parses `--threads`: a whole number, 0 for one thread per core.
fn parse_threads(s: &str) -> Result<usize, String> {
    s.trim().parse::<usize>().map_err(|_| format!("expected a whole number of threads, 0 for one per core, got '{s}'"))
}

/// Checks `--threads` and builds the pool.
pub fn pool(threads: usize) -> Result<rayon::ThreadPool, Failure> {
    if threads > 1024 {
        return Err(Failure::input(format!("--threads: at most 1024, got {threads}")));
    }
    octomarch::thread_pool(threads).map_err(|e| Failure::runtime(format!("cannot start threads: {e}")))
}
