//! The real-time window (minifb): continuous SIMD rendering on every core, an orbit camera, live
//! reload of the scene file, views, render scale, a HUD in the title and an optional overlay, and
//! a headless mode (`frames`, `screenshot`) for tests and benchmarks.

mod orbit;
mod overlay;
// Xlib and shared memory are C interfaces: each unsafe block says why it holds.
#[allow(unsafe_code)]
mod shm;

pub use orbit::Orbit;

use crate::lanes::SimdLanes;
use crate::render::{Backend, ColorOrder, Frame, Prepared, RenderOptions, View};
use crate::scene::{Scene, SceneScript, ScriptError, load_script};
use minifb::{Key, KeyRepeat, MouseButton, MouseMode, ScaleMode, Window, WindowOptions};
use overlay::Overlay;
use shm::ShmImage;
use std::path::PathBuf;
use std::time::{Duration, Instant, SystemTime};

/// What to show and for how long.
#[derive(Clone, Debug)]
pub struct WindowConfig {
    /// Scene file or built-in name.
    pub scene: String,
    /// Window size.
    pub width: u32,
    /// Window size.
    pub height: u32,
    /// Start time.
    pub time: f64,
    /// Start with time frozen.
    pub pause: bool,
    /// Adapt the render scale to hold this frame rate.
    pub target_fps: Option<f64>,
    /// Exit after this many rendered frames (every frame is rendered in this mode).
    pub frames: Option<u64>,
    /// Write the last rendered frame here on exit.
    pub screenshot: Option<PathBuf>,
    /// Cap on the presentation rate (None: as fast as it renders).
    pub max_fps: Option<f64>,
    /// Start with the on-screen overlay shown (Tab toggles it).
    pub overlay: bool,
    /// The backend it starts with (keys 1–4 switch).
    pub backend: Backend,
}

/// What a window session did.
#[derive(Clone, Debug, Default)]
pub struct WindowReport {
    /// Frames rendered.
    pub frames: u64,
    /// Median frames per second over rendered frames (wall time between presents).
    pub fps_median: f64,
    /// The rate the slowest 5 % of frames fall below (one over the 95th percentile of the wall
    /// time between presents): what the window holds, not just its typical rate.
    pub fps_p5: f64,
    /// Median render time per frame, ms.
    pub ms_median: f64,
    /// Where the last frame was written.
    pub screenshot: Option<String>,
    /// Successful reloads of the scene file.
    pub reloads: u64,
    /// Reloads that failed (the last good scene was kept).
    pub reload_errors: u64,
    /// Whether frames went to the screen through the X server's shared memory (MIT-SHM) rather
    /// than down the connection (minifb's `XPutImage`).
    pub shared_memory: bool,
}

/// Why the window could not run.
#[derive(Debug)]
pub enum WindowError {
    /// No X11 display could be opened.
    NoDisplay(String),
    /// The scene did not load at start.
    Script(ScriptError),
    /// Writing the screenshot failed.
    Io(String),
    /// The backend asked for at start cannot render here (no GPU adapter).
    Backend(String),
}

impl std::fmt::Display for WindowError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            WindowError::NoDisplay(e) => {
                write!(f, "no display: cannot open a window ({e}); use `octomarch render` instead")
            }
            WindowError::Script(e) => write!(f, "{e}"),
            WindowError::Io(e) => write!(f, "{e}"),
            WindowError::Backend(e) => write!(f, "--backend gpu: {e}"),
        }
    }
}

impl From<ScriptError> for WindowError {
    fn from(e: ScriptError) -> Self {
        WindowError::Script(e)
    }
}

/// Whether an X11 display is reachable (what `octomarch` with no arguments checks first).
pub fn display_available() -> bool {
    std::env::var_os("DISPLAY").is_some_and(|d| !d.is_empty())
}

/// The key list `H` prints.
pub const WINDOW_KEYS: &str = "drag: orbit | wheel or +/-: zoom | WASD/QE: move | space: pause | R: reset camera | 1/2/3: scalar/simd/gpu | V: view | [ ]: render scale | P: screenshot | Tab: overlay | H: help | Esc: quit";

const VIEWS: [View; 5] = [View::Color, View::Normals, View::Depth, View::Steps, View::Shadows];

/// The scene source: watched for changes when it is a file.
struct Source {
    name: String,
    path: Option<PathBuf>,
    modified: Option<SystemTime>,
    checked: Instant,
    script: SceneScript,
}

impl Source {
    fn open(name: &str) -> Result<Source, ScriptError> {
        let path = crate::scene::builtin_source(name).is_none().then(|| PathBuf::from(name));
        let modified = path.as_ref().and_then(|p| std::fs::metadata(p).and_then(|m| m.modified()).ok());
        Ok(Source { name: name.to_string(), path, modified, checked: Instant::now(), script: load_script(name)? })
    }
    /// A new script if the file changed since the last look (checked at most every 100 ms).
    fn poll(&mut self) -> Option<Result<(), ScriptError>> {
        let path = self.path.as_ref()?;
        if self.checked.elapsed() < Duration::from_millis(100) {
            return None;
        }
        self.checked = Instant::now();
        let m = std::fs::metadata(path).and_then(|m| m.modified()).ok();
        if m == self.modified {
            return None;
        }
        self.modified = m;
        Some(load_script(&self.name).map(|s| self.script = s))
    }
}

struct Viewer {
    backend: Backend,
    view: usize,
    scale: f64,
    overlay: bool,
    paused: bool,
    t: f64,
    orbit: Orbit,
    error: Option<String>,
    notice: Option<String>,
}

/// Opens the window and runs until Esc, the window closing, or `frames` frames.
///
/// Frames render on a second thread, started once, while the main thread presents the previous
/// one: the window system's copy overlaps the rendering instead of following it (what is shown
/// is one frame behind the input). Frames are rendered in the window's own byte order (BGRA) and
/// presented as they are, minifb scaling them to the window: no conversion pass between render
/// and screen. The compiled scene and two frames (one rendering, one on screen) travel between
/// the threads by value through two one-slot channels, so a frame allocates nothing.
pub fn run_window(cfg: &WindowConfig) -> Result<WindowReport, WindowError> {
    std::thread::scope(|sc| {
        let (jobs, to_render) = std::sync::mpsc::sync_channel::<(RenderState, Job)>(1);
        let (to_main, done) = std::sync::mpsc::sync_channel::<(RenderState, f64)>(1);
        sc.spawn(move || {
            for (mut state, job) in to_render {
                let ms = state.render(&job);
                if to_main.send((state, ms)).is_err() {
                    break;
                }
            }
        });
        run_loop(cfg, &jobs, &done)
    })
}

/// What the render thread needs, handed to it for each frame and back.
struct RenderState {
    simd: Prepared<SimdLanes>,
    scalar: Option<Prepared<f32>>,
    scene: Scene,
    frame: Frame,
}

/// One frame to render.
struct Job {
    backend: Backend,
    camera: crate::camera::Camera,
    opts: RenderOptions,
}

impl RenderState {
    /// Renders the job into the frame; returns the milliseconds taken.
    fn render(&mut self, job: &Job) -> f64 {
        let start = Instant::now();
        match job.backend {
            Backend::Scalar => {
                let p = self.scalar.get_or_insert_with(|| Prepared::new(&self.scene));
                p.scene.camera = job.camera;
                p.render_into(&job.opts, &mut self.frame);
            }
            Backend::Simd => {
                self.simd.scene.camera = job.camera;
                self.simd.render_into(&job.opts, &mut self.frame);
            }
            Backend::Reference | Backend::Gpu => {
                let mut s = self.scene.clone();
                s.camera = job.camera;
                let opts = RenderOptions { backend: job.backend, ..job.opts };
                // Key 3 opened the GPU before choosing it; a shader the driver refuses is the
                // one failure left, said once per frame on the terminal.
                if let Err(e) = crate::render::try_render_into(&s, &opts, &mut self.frame) {
                    eprintln!("octomarch: {e}");
                }
            }
        }
        start.elapsed().as_secs_f64() * 1e3
    }
}

/// How often the title takes the HUD's lines afresh.
const TITLE_PERIOD: Duration = Duration::from_millis(250);

/// The window's loop (see [`run`]): `jobs` hands frames to the render thread, `done` brings them
/// back.
fn run_loop(
    cfg: &WindowConfig,
    jobs: &std::sync::mpsc::SyncSender<(RenderState, Job)>,
    done: &std::sync::mpsc::Receiver<(RenderState, f64)>,
) -> Result<WindowReport, WindowError> {
    let gone = || WindowError::Io("the render thread stopped".to_string());
    if cfg.backend == Backend::Gpu {
        gpu_available().map_err(WindowError::Backend)?;
    }
    let mut source = Source::open(&cfg.scene)?;
    let mut scene = source.script.eval(cfg.time)?;
    show_warnings(&scene, &cfg.scene);
    let mut animated = source.script.is_animated(cfg.time);
    let (mut ww, mut wh) = (cfg.width as usize, cfg.height as usize);
    // minifb copies a buffer into its image row by row where the buffer is shown centred, but
    // through its nearest-neighbour scaler, a pixel at a time, where it stretches (even at one to
    // one: 4.2 against 1.1 ms for a 1080p frame). The loop hands it frames at the window's size,
    // upscaling its own where the render scale is below 1 (`canvas_size`).
    let opts = WindowOptions { resize: true, scale_mode: ScaleMode::Center, ..WindowOptions::default() };
    let mut window = Window::new("octomarch", ww, wh, opts).map_err(|e| WindowError::NoDisplay(e.to_string()))?;
    // minifb sleeps in each update to keep 4 ms between them (250 fps) unless told otherwise: the
    // loop paces itself (`--max-fps`, and a sleep while nothing changes), so the frame rate it
    // reports is the renderer's.
    window.set_target_fps(0);
    // Declared after the window, so dropped before it: it uses the window's X connection.
    let mut shm = shared_image(&window, (ww, wh));
    let mut v = Viewer {
        backend: cfg.backend,
        view: 0,
        scale: 1.0,
        overlay: cfg.overlay,
        paused: cfg.pause,
        t: cfg.time,
        orbit: Orbit::from_camera(&scene.camera),
        error: None,
        notice: None,
    };
    let mut simd = Prepared::<SimdLanes>::new(&scene);
    let mut scalar: Option<Prepared<f32>> = None;
    // `frame` is rendered into while `shown`, the last one rendered, is on screen.
    let (mut frame, mut shown) = (Frame::default(), Frame::default());
    // Where the frame is not shown as it stands (the overlay is on): a copy of it at the window's
    // size (`canvas`), drawn over.
    let (mut buffer, mut canvas) = (Vec::new(), None::<(usize, usize)>);
    let mut report = WindowReport::default();
    let (mut render_ms, mut frame_gaps) = (Vec::new(), Vec::new());
    let (mut dirty, mut last, mut last_present) = (true, Instant::now(), None::<Instant>);
    let mut mouse: Option<(f32, f32)> = None;
    // The title shows the HUD's lines of `last_title`'s time; `title_stale`: newer ones wait.
    let (mut hud, mut last_title, mut title_stale) = (Hud::default(), None::<Instant>, false);
    let mut shots = 0;
    // Whether `buffer` holds a frame not yet presented.
    let mut pending = false;
    eprintln!("octomarch window: {} ({}), H for keys", cfg.scene, if animated { "animated" } else { "static" });
    while window.is_open() && !window.is_key_down(Key::Escape) {
        let now = Instant::now();
        let dt = (now - last).as_secs_f64().min(0.25);
        last = now;
        dirty |= handle_keys(&mut window, &mut v, dt, &scene, &mut shots, &shown);
        // Mouse: drag orbits, wheel zooms.
        let pos = window.get_mouse_pos(MouseMode::Pass);
        if window.get_mouse_down(MouseButton::Left) {
            if let (Some((x0, y0)), Some((x1, y1))) = (mouse, pos)
                && (x0 != x1 || y0 != y1)
            {
                v.orbit.drag((x1 - x0) as f64, (y1 - y0) as f64);
                dirty = true;
            }
            mouse = pos;
        } else {
            mouse = None;
        }
        if let Some((_, dy)) = window.get_scroll_wheel()
            && dy != 0.0
        {
            v.orbit.zoom(0.9f64.powf(dy as f64));
            dirty = true;
        }
        // Live reload: a broken edit keeps the last good scene on screen.
        let mut rebuild = false;
        if let Some(result) = source.poll() {
            match result.and_then(|()| source.script.eval(v.t)) {
                Ok(s) => {
                    show_warnings(&s, &cfg.scene);
                    scene = s;
                    animated = source.script.is_animated(v.t);
                    v.error = None;
                    rebuild = true;
                    report.reloads += 1;
                    eprintln!("reloaded {}", cfg.scene);
                }
                Err(e) => {
                    eprintln!("reload failed, keeping the last good scene: error: {e}");
                    v.error = Some(e.to_string());
                    report.reload_errors += 1;
                    dirty = true;
                }
            }
        }
        if !v.paused {
            v.t += dt;
            if animated {
                match source.script.eval(v.t) {
                    Ok(s) => {
                        scene = s;
                        rebuild = true;
                    }
                    Err(e) => v.error = Some(e.to_string()),
                }
            }
        }
        if rebuild {
            // Moving lights or camera only: keep the compiled tree (and the scalar one).
            if simd.update(&scene) {
                scalar = None;
            } else if let Some(p) = scalar.as_mut() {
                p.update(&scene);
            }
            dirty = true;
        }
        let (nw, nh) = window.get_size();
        if (nw, nh) != (ww, wh) && nw > 0 && nh > 0 {
            (ww, wh) = (nw, nh);
            // The old segment is given back before the new one is made.
            drop(shm.take());
            shm = shared_image(&window, (ww, wh));
            // The frame waiting to be shown was rendered for the old size.
            pending = false;
            dirty = true;
        }
        if !(dirty || cfg.frames.is_some()) {
            // Nothing changed: show the last frame, keep the window responsive and the CPU idle.
            if title_stale {
                window.set_title(&hud.title);
                title_stale = false;
            }
            if pending {
                present(&mut window, shm.as_mut(), &shown, canvas.map(|(w, h)| (&buffer[..], w, h)))?;
                pending = false;
            } else {
                window.update();
            }
            std::thread::sleep(Duration::from_millis(15));
            continue;
        }
        let (rw, rh) = (((ww as f64 * v.scale).round() as u32).max(1), ((wh as f64 * v.scale).round() as u32).max(1));
        let ropts =
            RenderOptions::new(rw, rh).with_backend(v.backend).with_view(VIEWS[v.view]).with_order(ColorOrder::Bgra);
        let camera = v.orbit.camera(&scene.camera);
        let start = Instant::now();
        // This frame renders on the render thread while the last one is presented.
        let job = Job { backend: v.backend, camera, opts: ropts };
        jobs.send((RenderState { simd, scalar, scene, frame }, job)).map_err(|_| gone())?;
        let presented =
            pending.then(|| present(&mut window, shm.as_mut(), &shown, canvas.map(|(w, h)| (&buffer[..], w, h))));
        let (state, ms) = done.recv().map_err(|_| gone())?;
        RenderState { simd, scalar, scene, frame } = state;
        // The new frame goes on screen; the one shown until now is the next to render into.
        std::mem::swap(&mut frame, &mut shown);
        if let Some(shown) = presented {
            shown?;
            if let Some(p) = last_present {
                frame_gaps.push(p.elapsed().as_secs_f64());
            }
            last_present = Some(Instant::now());
        }
        shown.stats.ms = ms;
        render_ms.push(ms);
        hud.write(&cfg.scene, &v, &shown, frame_gaps.last().copied());
        // The overlay's text is drawn at the window's size (crisp at any render scale) over a
        // copy: the frame itself stays as rendered, for screenshots.
        canvas = canvas_size(&shown, v.overlay, (ww, wh));
        if canvas.is_some() {
            buffer.resize(ww * wh, 0);
            upscale(&shown, &mut buffer, ww, wh);
        }
        if v.overlay {
            draw_overlay(&mut buffer, ww, wh, hud.shown(), &v);
        }
        // minifb copies the title into a C string: four times a second is as often as it can
        // be read, and leaves the frames without an allocation (an idle loop shows the last).
        title_stale = true;
        if last_title.is_none_or(|t| t.elapsed() >= TITLE_PERIOD) {
            window.set_title(&hud.title);
            (last_title, title_stale) = (Some(Instant::now()), false);
        }
        pending = true;
        report.frames += 1;
        dirty = false;
        if let Some(target) = cfg.target_fps {
            // Hold the frame rate by rendering fewer pixels (scale is linear in each side).
            let budget = 1000.0 / target;
            v.scale = (v.scale * (budget / ms).sqrt().clamp(0.85, 1.08)).clamp(0.2, 1.0);
            dirty = true;
        }
        if cfg.frames.is_some_and(|n| report.frames >= n) {
            break;
        }
        if let Some(max) = cfg.max_fps {
            let gap = Duration::from_secs_f64(1.0 / max);
            let spent = start.elapsed();
            if spent < gap {
                std::thread::sleep(gap - spent);
            }
        }
    }
    if pending && window.is_open() {
        present(&mut window, shm.as_mut(), &shown, canvas.map(|(w, h)| (&buffer[..], w, h)))?;
    }
    report.shared_memory = shm.is_some();
    report.ms_median = median(&mut render_ms);
    let gap = median(&mut frame_gaps);
    let slow_gap = percentile(&mut frame_gaps, 0.95);
    report.fps_p5 = if slow_gap > 0.0 { 1.0 / slow_gap } else { 0.0 };
    report.fps_median = if gap > 0.0 {
        1.0 / gap
    } else if report.ms_median > 0.0 {
        1000.0 / report.ms_median
    } else {
        0.0
    };
    if let Some(path) = &cfg.screenshot {
        shown.save_png(path).map_err(|e| WindowError::Io(format!("cannot write {}: {e}", path.display())))?;
        report.screenshot = Some(path.display().to_string());
    }
    Ok(report)
}

/// Shows `frame` in the window, or `canvas` (0RGB words and their size) where the frame is shown
/// through one ([`canvas_size`]): through `shm` where there is one of that size.
fn present(
    window: &mut Window,
    shm: Option<&mut ShmImage>,
    frame: &Frame,
    canvas: Option<(&[u32], usize, usize)>,
) -> Result<(), WindowError> {
    // The loop draws a canvas wherever the frame's own words cannot be shown: the empty slice
    // is never reached.
    let (words, w, h) =
        canvas.unwrap_or_else(|| (bgra_words(frame).unwrap_or(&[]), frame.width as usize, frame.height as usize));
    match shm.filter(|s| s.size() == (w, h)) {
        Some(shm) => {
            shm.present(words);
            // Events only: the frame is on its way.
            window.update();
            Ok(())
        }
        None => {
            window.update_with_buffer(words, w, h).map_err(|e| WindowError::Io(format!("window update failed: {e}")))
        }
    }
}

/// A shared-memory image for a window of `size`, or `None` (said once on stderr) where the X
/// server or the system cannot give one: the window then presents through minifb.
fn shared_image(window: &Window, (w, h): (usize, usize)) -> Option<ShmImage> {
    match ShmImage::new(window, w, h) {
        Ok(shm) => Some(shm),
        Err(e) => {
            eprintln!("window: presenting without shared memory ({e})");
            None
        }
    }
}

/// The size of the canvas `frame` is shown through in a window of size `window`, if it needs one:
/// where the overlay is drawn over it, where it is smaller than the window (a render scale below
/// 1: minifb centres what it is given) or where its words are not minifb's.
fn canvas_size(frame: &Frame, overlay: bool, window: (usize, usize)) -> Option<(usize, usize)> {
    let at_size = (frame.width as usize, frame.height as usize) == window;
    (overlay || !at_size || bgra_words(frame).is_none()).then_some(window)
}

/// A BGRA frame's pixels as minifb's 0RGB words, as they lie in its buffer (minifb ignores the
/// alpha byte); `None` for another order, or a buffer not aligned to words (every common
/// allocator aligns it).
fn bgra_words(frame: &Frame) -> Option<&[u32]> {
    (frame.order == ColorOrder::Bgra).then(|| bytemuck::try_cast_slice(&frame.rgba).ok()).flatten()
}

/// minifb's 0RGB word of colour bytes `[r, g, b]`.
#[inline]
fn xrgb([r, g, b]: [u8; 3]) -> u32 {
    (r as u32) << 16 | (g as u32) << 8 | b as u32
}

/// Prints a freshly loaded scene's warnings (once per load, not per animated frame).
fn show_warnings(scene: &Scene, name: &str) {
    for w in &scene.warnings {
        eprintln!("warning: {name}: {w}");
    }
}

fn median(v: &mut [f64]) -> f64 {
    percentile(v, 0.5)
}

/// The value a fraction `q` of `v` lies below (0 for none).
fn percentile(v: &mut [f64], q: f64) -> f64 {
    if v.is_empty() {
        return 0.0;
    }
    v.sort_by(f64::total_cmp);
    v[((v.len() as f64 * q) as usize).min(v.len() - 1)]
}

/// Whether the GPU backend can render here (it opens the adapter on first use).
fn gpu_available() -> Result<(), String> {
    #[cfg(feature = "gpu")]
    return crate::gpu::shared_gpu().map(|_| ()).map_err(|e| e.0);
    #[cfg(not(feature = "gpu"))]
    Err("this build has no GPU backend (build with the `gpu` feature)".into())
}

/// Keys; returns whether the picture must be redrawn.
fn handle_keys(window: &mut Window, v: &mut Viewer, dt: f64, scene: &Scene, shots: &mut u32, frame: &Frame) -> bool {
    let mut dirty = false;
    for key in window.get_keys_pressed(KeyRepeat::No) {
        dirty = true;
        match key {
            Key::Space => v.paused = !v.paused,
            Key::R => v.orbit = Orbit::from_camera(&scene.camera),
            Key::Key1 => v.backend = Backend::Scalar,
            Key::Key2 => v.backend = Backend::Simd,
            Key::Key3 => match gpu_available() {
                Ok(()) => v.backend = Backend::Gpu,
                Err(e) => v.notice = Some(e),
            },
            Key::Key4 => v.backend = Backend::Reference,
            Key::V => v.view = (v.view + 1) % VIEWS.len(),
            Key::LeftBracket => v.scale = (v.scale / 1.25).max(0.1),
            Key::RightBracket => v.scale = (v.scale * 1.25).min(1.0),
            Key::Tab => v.overlay = !v.overlay,
            Key::H => eprintln!("{WINDOW_KEYS}"),
            Key::P => {
                *shots += 1;
                let path = format!("octomarch-shot-{shots}.png");
                match frame.save_png(std::path::Path::new(&path)) {
                    Ok(()) => eprintln!("saved {path}"),
                    Err(e) => eprintln!("error: cannot write {path}: {e}"),
                }
                v.notice = Some(format!("saved {path}"));
            }
            _ => dirty = false,
        }
    }
    // Held keys move and zoom smoothly, at a speed relative to the orbit distance.
    let held = |k: Key| if window.is_key_down(k) { 1.0 } else { 0.0 };
    let (fwd, right, up) = (held(Key::W) - held(Key::S), held(Key::D) - held(Key::A), held(Key::E) - held(Key::Q));
    if fwd != 0.0 || right != 0.0 || up != 0.0 {
        v.orbit.walk(fwd * dt * 0.6, right * dt * 0.6, up * dt * 0.6);
        dirty = true;
    }
    let zoom = held(Key::Minus) + held(Key::NumPadMinus) - held(Key::Equal) - held(Key::NumPadPlus);
    if zoom != 0.0 {
        v.orbit.zoom((1.0 + 1.5 * dt).powf(zoom));
        dirty = true;
    }
    dirty
}

/// Copies the frame into the overlay's 0RGB canvas at the window's size (nearest-neighbour when
/// the render scale is below 1), rows spread over the cores.
fn upscale(frame: &Frame, buf: &mut [u32], ww: usize, wh: usize) {
    use rayon::prelude::*;
    let (fw, fh) = (frame.width as usize, frame.height as usize);
    if fw == 0 || fh == 0 {
        return;
    }
    let words = bgra_words(frame);
    buf[..ww * wh].par_chunks_mut(ww).enumerate().for_each(|(y, row)| {
        let sy = (y * fh / wh).min(fh - 1);
        match words {
            // A BGRA frame's pixels already are the canvas's words: rows copied as they are
            // (the overlay on a frame at the window's size), or picked word by word.
            Some(src) if fw == ww => row.copy_from_slice(&src[sy * fw..(sy + 1) * fw]),
            Some(src) => {
                let src = &src[sy * fw..(sy + 1) * fw];
                for (x, d) in row.iter_mut().enumerate() {
                    *d = src[(x * fw / ww).min(fw - 1)];
                }
            }
            None => {
                for (x, d) in row.iter_mut().enumerate() {
                    let sx = (x * fw / ww).min(fw - 1);
                    *d = xrgb(frame.rgb(sy * fw + sx));
                }
            }
        }
    });
}

/// The HUD's lines (the overlay's text, and the title's joined), written again each time into
/// the strings of the last: a frame formats them without allocating once they have grown.
#[derive(Default)]
struct Hud {
    lines: Vec<String>,
    used: usize,
    title: String,
}

impl Hud {
    /// The next line, cleared.
    fn line(&mut self) -> &mut String {
        if self.used == self.lines.len() {
            self.lines.push(String::new());
        }
        self.used += 1;
        let line = &mut self.lines[self.used - 1];
        line.clear();
        line
    }

    /// The lines for `frame`, shown `gap` seconds after the one before.
    fn write(&mut self, name: &str, v: &Viewer, frame: &Frame, gap: Option<f64>) {
        use std::fmt::Write;
        let s = &frame.stats;
        let fps = gap.map_or(1000.0 / s.ms.max(1e-3), |g| 1.0 / g.max(1e-6));
        self.used = 0;
        // Writing into a String cannot fail.
        let _ = write!(self.line(), "octomarch {name}");
        let _ = write!(self.line(), "{fps:.1} fps {:.1} ms {:.1} Mrays/s", s.ms, s.rays as f64 / s.ms.max(1e-3) / 1e3);
        let _ = write!(self.line(), "{:.1} steps/ray", s.steps_per_ray());
        let _ = write!(self.line(), "{} {:?} scale {:.2}", v.backend, VIEWS[v.view], v.scale);
        let _ = write!(self.line(), "t={:.2}{}", v.t, if v.paused { " paused" } else { "" });
        if let Some(e) = &v.error {
            let _ = write!(self.line(), "ERROR (showing last good scene): {e}");
        }
        if let Some(n) = &v.notice {
            self.line().push_str(n);
        }
        self.title.clear();
        for (i, line) in self.lines[..self.used].iter().enumerate() {
            if i > 0 {
                self.title.push_str(" | ");
            }
            self.title.push_str(line);
        }
    }

    /// The lines written last.
    fn shown(&self) -> &[String] {
        &self.lines[..self.used]
    }
}

fn draw_overlay(buf: &mut [u32], ww: usize, wh: usize, lines: &[String], v: &Viewer) {
    let scale = if wh >= 600 { 2 } else { 1 };
    let mut canvas = Overlay { buf, width: ww, height: wh, scale };
    let longest = lines.iter().map(|l| l.chars().count()).max().unwrap_or(0);
    canvas.darken(longest * overlay::ADVANCE * scale + 8, lines.len() * overlay::LINE * scale + 8);
    for (i, line) in lines.iter().enumerate() {
        let colour = if v.error.is_some() && line.starts_with("ERROR") { 0x00ff_6060 } else { 0x00ff_ffff };
        canvas.text(4, 4 + i * overlay::LINE * scale, line, colour);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The HUD's lines are written over the last ones: a line that is gone (the error, once
    /// fixed) is gone from the overlay and the title too.
    #[test]
    fn the_hud_writes_its_lines_over_the_last() {
        let scene = crate::scene::load_scene("part1", 0.0).expect("built-in scene loads");
        let mut v = Viewer {
            backend: Backend::Simd,
            view: 0,
            scale: 1.0,
            overlay: false,
            paused: true,
            t: 1.5,
            orbit: Orbit::from_camera(&scene.camera),
            error: Some("line 3: oops".into()),
            notice: None,
        };
        let (mut hud, frame) = (Hud::default(), Frame::default());
        hud.write("part1", &v, &frame, Some(0.02));
        assert_eq!(hud.shown().len(), 6);
        assert_eq!(hud.shown()[1].split(' ').take(2).collect::<Vec<_>>(), ["50.0", "fps"]);
        assert!(
            hud.title.ends_with(" | t=1.50 paused | ERROR (showing last good scene): line 3: oops"),
            "{}",
            hud.title
        );
        v.error = None;
        hud.write("part1", &v, &frame, Some(0.02));
        assert_eq!(hud.shown().len(), 5);
        assert!(
            hud.title.starts_with("octomarch part1 | 50.0 fps") && hud.title.ends_with(" | t=1.50 paused"),
            "{}",
            hud.title
        );
    }
}
