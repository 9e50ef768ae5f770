//! `octomarch render`, and the no-argument default.

use crate::Failure;
use crate::args::{RenderArgs, SceneArgs, check_time, parse_size, pool};
use crate::load_scene;
use octomarch::{Backend, Frame, Outputs, RenderOptions, View};
use serde_json::json;
use std::path::Path;

/// Parses `--backend`.
pub fn parse_backend(s: &str) -> Result<Backend, Failure> {
    match s {
        "scalar" => Ok(Backend::Scalar),
        "simd" => Ok(Backend::Simd),
        "reference" => Ok(Backend::Reference),
        "gpu" => Ok(Backend::Gpu),
        o => Err(Failure::input(format!("--backend: expected scalar, simd, gpu or reference, got '{o}'"))),
    }
}

/// Writes a PNG (see [`write_file`]).
pub fn write_png(frame: &Frame, path: &str) -> Result<(), Failure> {
    let target = Path::new(path);
    // PNG bytes under another format's name would mislead every viewer that trusts the name.
    if let Some(ext) = target.extension().map(|e| e.to_string_lossy().to_lowercase())
        && ext != "png"
        && (!target.exists() || target.is_file())
    {
        return Err(Failure::input(format!(
            "-o: octomarch writes PNG images; '{path}' names a .{ext} file (use .png)"
        )));
    }
    let mut bytes = Vec::new();
    frame
        .write_png(&mut std::io::Cursor::new(&mut bytes))
        .map_err(|e| Failure::runtime(format!("cannot encode PNG: {e}")))?;
    write_file(&bytes, path)
}

/// Writes `bytes` through a temporary file beside the target and a rename, so a failure never
/// clobbers what was there. An existing target that is not a regular file (a pipe,
/// `/dev/stdout`) is written in place.
pub fn write_file(bytes: &[u8], path: &str) -> Result<(), Failure> {
    let target = Path::new(path);
    if path.is_empty() || target.is_dir() {
        return Err(Failure::input(format!("-o: '{path}' is not a file path")));
    }
    if target.exists() && !target.is_file() {
        return std::fs::write(target, bytes).map_err(|e| Failure::runtime(format!("cannot write {path}: {e}")));
    }
    let dir = target.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(Failure::input(format!("-o: directory '{}' does not exist", dir.display())));
    }
    let name = target.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
    let tmp = dir.join(format!(".{name}.{}.tmp", std::process::id()));
    std::fs::write(&tmp, bytes).and_then(|_| std::fs::rename(&tmp, target)).map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        Failure::runtime(format!("cannot write {path}: {e}"))
    })
}

pub fn run(a: RenderArgs) -> Result<(), Failure> {
    let (w, h) = parse_size(&a.scene.size)?;
    let t = check_time(a.scene.time)?;
    let backend = parse_backend(&a.backend)?;
    let error_view = a.view == "error";
    let view = if error_view { Some(View::Color) } else { View::parse(&a.view) }.ok_or_else(|| {
        Failure::input(format!("--view: expected color, depth, steps, normals, shadows or error, got '{}'", a.view))
    })?;
    let pool = pool(a.threads)?;
    let scene = load_scene(&a.scene.scene, t)?;
    // The error view compares hit masks, which needs depth.
    let outputs = if error_view { Outputs::ALL } else { Outputs::COLOR };
    let opts = RenderOptions::new(w, h).with_backend(backend).with_view(view).with_outputs(outputs);
    let mut frame = pool
        .install(|| octomarch::try_render(&scene, &opts))
        .map_err(|e| Failure::input(format!("--backend {backend}: {e}")))?;
    if error_view {
        let reference = pool.install(|| octomarch::render_reference(&scene, &opts));
        let e = octomarch::compare(&frame, &reference);
        eprintln!(
            "error view: hit mismatch {:.4} %, PSNR {:.1} dB (grey: colour error x8, red: missed surface, blue: phantom surface)",
            e.hit_mismatch * 100.0,
            e.psnr_db
        );
        frame.rgba = octomarch::error_image(&frame, &reference);
    }
    write_png(&frame, &a.output)?;
    let s = &frame.stats;
    if a.json {
        let v = json!({
            "scene": a.scene.scene, "width": w, "height": h, "time": t, "backend": backend.name(),
            "threads": pool.current_num_threads(), "ms": s.ms, "rays": s.rays, "hits": s.hits,
            "steps": s.steps, "steps_per_ray": s.steps_per_ray(), "sdf_evals": s.sdf_evals,
            "lane_utilization": s.lane_utilization(), "nan_pixels": s.nan_pixels, "exhausted": s.exhausted,
            "output": a.output, "simd": octomarch::simd_level(),
            "depth_range": s.depth_range.map(|(near, far)| [near, far]),
        });
        println!("{v}");
    }
    eprintln!(
        "rendered {} at t={t} ({w}x{h}, {backend}, {} threads) in {:.1} ms: {:.1} steps/ray -> {}",
        a.scene.scene,
        pool.current_num_threads(),
        s.ms,
        s.steps_per_ray(),
        a.output
    );
    Ok(())
}

/// `octomarch` with no arguments: the window on the default scene, or with no display the default
/// scene rendered to `octomarch.png`.
pub fn default_run() -> Result<(), Failure> {
    if octomarch::display_available() {
        match crate::window_cmd::open_default() {
            Err(f) if f.code == 2 && f.message.starts_with("no display") => {
                eprintln!("octomarch: {}", f.message);
            }
            other => return other,
        }
    } else {
        eprintln!("octomarch: no display (DISPLAY is not set), so no window");
    }
    let args = RenderArgs {
        scene: SceneArgs { scene: "part6".into(), size: "1280x720".into(), time: 3.44 },
        output: "octomarch.png".into(),
        backend: "simd".into(),
        threads: 0,
        view: "color".into(),
        json: false,
    };
    eprintln!("octomarch: rendering the default scene (part6 at t = 3.44) to octomarch.png");
    run(args)
}
