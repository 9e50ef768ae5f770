//! `octomarch window`.

use crate::Failure;
use crate::args::{WindowArgs, check_time, parse_size};
use octomarch::{WindowConfig, WindowError, run_window};
use serde_json::json;

fn positive(name: &str, v: Option<f64>) -> Result<Option<f64>, Failure> {
    match v {
        Some(f) if !(f.is_finite() && f > 0.0 && f <= 1000.0) => {
            Err(Failure::input(format!("--{name}: expected a number in (0, 1000], got {f}")))
        }
        _ => Ok(v),
    }
}

pub fn run(a: WindowArgs) -> Result<(), Failure> {
    let (width, height) = parse_size(&a.size)?;
    if a.frames == Some(0) {
        return Err(Failure::input("--frames: expected at least 1"));
    }
    let cfg = WindowConfig {
        scene: a.scene,
        width,
        height,
        time: check_time(a.time)?,
        pause: a.pause,
        target_fps: positive("target-fps", a.target_fps)?,
        frames: a.frames,
        screenshot: a.screenshot.map(Into::into),
        max_fps: positive("max-fps", a.max_fps)?,
        overlay: a.overlay,
        backend: crate::render_cmd::parse_backend(&a.backend)?,
    };
    let report = run_window(&cfg).map_err(|e| match e {
        WindowError::Io(m) => Failure::runtime(m),
        other => Failure::input(other.to_string()),
    })?;
    if a.json {
        let v = json!({
            "frames": report.frames, "fps_median": report.fps_median, "fps_p5": report.fps_p5, "ms_median": report.ms_median,
            "screenshot": report.screenshot, "reloads": report.reloads, "reload_errors": report.reload_errors,
            "shared_memory": report.shared_memory, "width": width, "height": height, "simd": octomarch::simd_level(),
        });
        println!("{v}");
    }
    eprintln!(
        "window: {} frames, median {:.1} fps (slowest 5 % below {:.1}), {:.1} ms per render",
        report.frames, report.fps_median, report.fps_p5, report.ms_median
    );
    Ok(())
}

/// The no-argument form's window: part6, 1280×720, time running.
pub fn open_default() -> Result<(), Failure> {
    run(WindowArgs {
        scene: "part6".into(),
        size: "1280x720".into(),
        time: 0.0,
        pause: false,
        target_fps: None,
        max_fps: Some(60.0),
        frames: None,
        screenshot: None,
        overlay: false,
        json: false,
        backend: "simd".into(),
    })
}
