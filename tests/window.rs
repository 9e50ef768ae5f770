//! The window under a real X server: a headless run's screenshot equals `render`, the pixels on
//! the screen are the rendered ones, and live reload picks up edits but keeps the last good scene
//! on a broken one. Needs `Xvfb` (or a `DISPLAY`; reading the screen back needs `Xvfb` and `xwd`);
//! without them these tests print a notice and pass.

mod common;

use common::ScratchDir;
use std::io::{BufRead, BufReader};
use std::process::{Child, Command, Stdio};
use std::time::Duration;

/// An X server for the test: the ambient `DISPLAY`, or an `Xvfb` started for it.
struct Display {
    name: String,
    server: Option<Child>,
}

impl Drop for Display {
    fn drop(&mut self) {
        if let Some(s) = &mut self.server {
            // SIGTERM lets Xvfb remove its lock and socket (SIGKILL would leave them stale).
            let _ = Command::new("kill").arg(s.id().to_string()).status();
            let _ = s.wait();
        }
    }
}

fn display(test: &str) -> Option<Display> {
    if let Ok(d) = std::env::var("DISPLAY")
        && !d.is_empty()
    {
        return Some(Display { name: d, server: None });
    }
    own_xvfb(test, &[])
}

/// An `Xvfb` of 1280×1024 started for the test (no window manager: windows sit where they ask),
/// with `extra` arguments.
fn own_xvfb(test: &str, extra: &[&str]) -> Option<Display> {
    // -displayfd: Xvfb picks a free display itself and prints its number once it accepts clients.
    let spawned = Command::new("Xvfb")
        .args(["-displayfd", "1", "-screen", "0", "1280x1024x24", "-nolisten", "tcp"])
        .args(extra)
        .stdout(Stdio::piped())
        .stderr(Stdio::null())
        .spawn();
    let Ok(mut child) = spawned else {
        eprintln!("NOTICE: window test '{test}' skipped: no DISPLAY and no Xvfb (apt-get install xvfb)");
        return None;
    };
    let mut line = String::new();
    let read = child.stdout.take().map(|out| BufReader::new(out).read_line(&mut line));
    match (read, line.trim().parse::<u32>()) {
        (Some(Ok(_)), Ok(n)) => Some(Display { name: format!(":{n}"), server: Some(child) }),
        _ => {
            let _ = child.kill();
            let _ = child.wait();
            panic!("Xvfb is installed but did not start (window test '{test}')");
        }
    }
}

fn tempdir(name: &str) -> ScratchDir {
    ScratchDir::new(&format!("window-{name}"))
}

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_octomarch"))
}

#[test]
fn headless_window_frame_equals_render() {
    let Some(disp) = display("screenshot") else { return };
    let d = tempdir("shot");
    let out = bin()
        .args([
            "window",
            "part4",
            "--size",
            "640x360",
            "--time",
            "1.5",
            "--pause",
            "--frames",
            "10",
            "--screenshot",
            "s.png",
            "--json",
        ])
        .env("DISPLAY", &disp.name)
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(out.status.success(), "window failed: {}", String::from_utf8_lossy(&out.stderr));
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!(v["frames"], 10);
    assert!(v["fps_median"].as_f64().unwrap() > 0.0);
    let p5 = v["fps_p5"].as_f64().unwrap();
    assert!(p5 > 0.0 && p5 <= v["fps_median"].as_f64().unwrap(), "fps_p5 {p5} is not a lower rate than the median");
    assert_eq!(v["screenshot"], "s.png");
    let r = bin()
        .args(["render", "part4", "--size", "640x360", "--time", "1.5", "-o", "r.png"])
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(r.status.success());
    let (a, b) = (image::open(d.join("s.png")).unwrap().to_rgba8(), image::open(d.join("r.png")).unwrap().to_rgba8());
    assert_eq!(a.dimensions(), b.dimensions());
    let db = common::psnr(a.as_raw(), b.as_raw());
    assert!(db >= 40.0, "window frame vs render: PSNR {db:.1} dB");
}

#[test]
fn headless_window_on_the_gpu_backend_equals_render() {
    let Some(disp) = display("gpu") else { return };
    let d = tempdir("gpu");
    let args = ["part6", "--size", "320x180", "--time", "3.44"];
    let r = bin().arg("render").args(args).args(["--backend", "gpu", "-o", "r.png"]).current_dir(&d).output().unwrap();
    if r.status.code() == Some(2) {
        eprintln!("skipped: {}", String::from_utf8_lossy(&r.stderr).lines().last().unwrap_or(""));
        return;
    }
    let out = bin()
        .arg("window")
        .args(args)
        .args(["--backend", "gpu", "--pause", "--frames", "3", "--screenshot", "s.png"])
        .env("DISPLAY", &disp.name)
        .current_dir(&d)
        .output()
        .unwrap();
    assert!(out.status.success(), "window failed: {}", String::from_utf8_lossy(&out.stderr));
    let (a, b) = (image::open(d.join("s.png")).unwrap().to_rgba8(), image::open(d.join("r.png")).unwrap().to_rgba8());
    assert_eq!(a.dimensions(), b.dimensions());
    let db = common::psnr(a.as_raw(), b.as_raw());
    assert!(db >= 40.0, "the window's GPU frame vs render --backend gpu: PSNR {db:.1} dB");
}

/// The screen of `disp` as 0RGB words, with its width and height: `xwd -root`'s dump of a
/// 24-bit TrueColor screen (a big-endian header of 25 words, the colour map, then the pixels in
/// the header's byte order). `None` where `xwd` is missing.
fn screen(disp: &Display) -> Option<(Vec<u32>, usize, usize)> {
    let out = Command::new("xwd").args(["-root", "-silent", "-display", &disp.name]).output().ok()?;
    assert!(out.status.success(), "xwd failed: {}", String::from_utf8_lossy(&out.stderr));
    let d = out.stdout;
    let field = |k: usize| u32::from_be_bytes([d[4 * k], d[4 * k + 1], d[4 * k + 2], d[4 * k + 3]]) as usize;
    let (header, width, height, lsb_first, bits, row) =
        (field(0), field(4), field(5), field(7) == 0, field(11), field(12));
    assert_eq!((bits, field(14), field(15), field(16)), (32, 0xff0000, 0xff00, 0xff), "a 24-bit TrueColor screen");
    let pixels = &d[header + 12 * field(19)..];
    let word = |i: usize| {
        let b = [pixels[i], pixels[i + 1], pixels[i + 2], pixels[i + 3]];
        (if lsb_first { u32::from_le_bytes(b) } else { u32::from_be_bytes(b) }) & 0xff_ffff
    };
    Some(((0..width * height).map(|i| word(i / width * row + i % width * 4)).collect(), width, height))
}

/// How close the window that `args` opens (on `disp`, `w`×`h`, centred on its screen) comes
/// to showing `expected` (RGBA at the window's size) in its rows `rows`: the best PSNR seen while
/// polling the screen until it reaches 40 dB or half a minute has passed, and the window's 0RGB
/// words in that poll.
fn screen_against(
    disp: &Display,
    args: &[&str],
    (w, h): (usize, usize),
    rows: std::ops::Range<usize>,
    expected: &[u8],
) -> (f64, Vec<u32>) {
    let mut child =
        bin().args(args).env("DISPLAY", &disp.name).stdout(Stdio::null()).stderr(Stdio::null()).spawn().unwrap();
    // The window is centred (minifb places it so); poll until its first frame is up.
    let (mut best, mut best_words) = (0.0f64, Vec::new());
    let wanted = &expected[4 * w * rows.start..4 * w * rows.end];
    for _ in 0..120 {
        std::thread::sleep(Duration::from_millis(250));
        let Some((words, sw, sh)) = screen(disp) else { break };
        let (x0, y0) = ((sw - w) / 2, (sh - h) / 2);
        let window: Vec<u32> = (0..w * h).map(|i| words[(y0 + i / w) * sw + x0 + i % w]).collect();
        let shown: Vec<u8> = window[w * rows.start..w * rows.end]
            .iter()
            .flat_map(|v| [(v >> 16) as u8, (v >> 8) as u8, *v as u8, 255])
            .collect();
        let db = common::psnr(&shown, wanted);
        if db > best || best_words.is_empty() {
            (best, best_words) = (db.max(best), window);
        }
        if best >= 40.0 {
            break;
        }
    }
    let _ = child.kill();
    let _ = child.wait();
    (best, best_words)
}

/// Whether the screen can be read (`xwd`), with a notice where it cannot.
fn can_read_screen(test: &str) -> bool {
    let found = Command::new("xwd").arg("-help").output().is_ok();
    if !found {
        eprintln!("NOTICE: window test '{test}' skipped: no xwd to read the screen (apt-get install x11-apps)");
    }
    found
}

/// What the window puts on the screen is the rendered frame, colours in their places: the window
/// renders in the screen's byte order and hands its frames to the X server as they are.
#[test]
fn the_screen_shows_the_rendered_pixels() {
    if !can_read_screen("screen") {
        return;
    }
    let Some(disp) = own_xvfb("screen", &[]) else { return };
    let scene = octomarch::load_scene("part4", 1.5).unwrap();
    let rendered = octomarch::render(&scene, &octomarch::RenderOptions::new(640, 360));
    let args = ["window", "part4", "--size", "640x360", "--time", "1.5", "--pause"];
    let (db, _) = screen_against(&disp, &args, (640, 360), 0..360, &rendered.rgba);
    assert!(db >= 40.0, "the screen against the rendered frame: PSNR {db:.1} dB (red and blue swapped: 26 dB)");
}

/// A frame rendered below the window's size fills the window, each pixel repeated (nearest
/// neighbour): a frame rate out of reach (the showcase at 1000 fps) takes the render scale to its
/// floor, a fifth of each side.
#[test]
fn a_frame_rendered_smaller_fills_the_window() {
    if !can_read_screen("scaled") {
        return;
    }
    let Some(disp) = own_xvfb("scaled", &[]) else { return };
    let ((w, h), (fw, fh)) = ((640, 360), (128, 72));
    let scene = octomarch::load_scene("showcase", 1.5).unwrap();
    let small = octomarch::render(&scene, &octomarch::RenderOptions::new(fw as u32, fh as u32));
    let expected: Vec<u8> = (0..w * h)
        .flat_map(|i: usize| {
            let (sx, sy) = ((i % w) * fw / w, (i / w) * fh / h);
            small.rgba[4 * (sy * fw + sx)..][..4].to_vec()
        })
        .collect();
    let args = ["window", "showcase", "--size", "640x360", "--time", "1.5", "--pause", "--target-fps", "1000"];
    let (db, _) = screen_against(&disp, &args, (w, h), 0..h, &expected);
    assert!(db >= 40.0, "the screen against the small frame upscaled: PSNR {db:.1} dB");
}

/// With the overlay on, the frame is shown through a copy drawn over: below the overlay's
/// backdrop the screen is the rendered frame, and the overlay's white text is in its corner.
#[test]
fn the_overlay_is_drawn_over_the_rendered_frame() {
    if !can_read_screen("overlay") {
        return;
    }
    let Some(disp) = own_xvfb("overlay", &[]) else { return };
    let (w, h) = (640, 360);
    let scene = octomarch::load_scene("part4", 1.5).unwrap();
    let rendered = octomarch::render(&scene, &octomarch::RenderOptions::new(w as u32, h as u32));
    let args = ["window", "part4", "--size", "640x360", "--time", "1.5", "--pause", "--overlay"];
    // The HUD's few lines of 10 pixels (at this size) end well above the middle.
    let (db, window) = screen_against(&disp, &args, (w, h), h / 2..h, &rendered.rgba);
    assert!(db >= 40.0, "the screen below the overlay against the rendered frame: PSNR {db:.1} dB");
    let text = (0..60).flat_map(|y| (0..w).map(move |x| y * w + x)).filter(|&i| window[i] == 0xff_ffff).count();
    assert!(text >= 50, "the overlay's text: {text} white pixels in the top 60 rows");
}

/// The window's JSON for a short paused run of Part 4 at 640×360 on `disp`, and its stderr.
fn short_run(disp: &Display) -> (serde_json::Value, String) {
    let args = ["window", "part4", "--size", "640x360", "--time", "1.5", "--pause", "--frames", "3", "--json"];
    let out = bin().args(args).env("DISPLAY", &disp.name).output().unwrap();
    assert!(out.status.success(), "window failed: {}", String::from_utf8_lossy(&out.stderr));
    (serde_json::from_slice(&out.stdout).expect("one JSON object"), String::from_utf8_lossy(&out.stderr).into_owned())
}

/// Frames reach a local X server through shared memory (MIT-SHM); a server without it gets them
/// down the connection (minifb's own present), the same pixels on the screen.
#[test]
fn frames_go_through_shared_memory_where_the_server_has_it() {
    if !can_read_screen("shm") {
        return;
    }
    let Some(disp) = own_xvfb("shm", &[]) else { return };
    let (v, _) = short_run(&disp);
    assert_eq!(v["shared_memory"], true, "Xvfb has MIT-SHM: {v}");
    drop(disp);
    let Some(disp) = own_xvfb("no shm", &["-extension", "MIT-SHM"]) else { return };
    let (v, stderr) = short_run(&disp);
    assert_eq!(v["shared_memory"], false, "{v}");
    assert!(stderr.contains("presenting without shared memory"), "no notice: {stderr}");
    let scene = octomarch::load_scene("part4", 1.5).unwrap();
    let rendered = octomarch::render(&scene, &octomarch::RenderOptions::new(640, 360));
    let args = ["window", "part4", "--size", "640x360", "--time", "1.5", "--pause"];
    let (db, _) = screen_against(&disp, &args, (640, 360), 0..360, &rendered.rgba);
    assert!(db >= 40.0, "the screen without MIT-SHM against the rendered frame: PSNR {db:.1} dB");
}

#[test]
fn window_without_display_exits_2() {
    let out = bin().args(["window", "part1", "--frames", "1"]).env("DISPLAY", "").output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&out.stderr).contains("error: no display"));
}

#[test]
fn live_reload_picks_up_edits_and_survives_broken_ones() {
    let Some(disp) = display("reload") else { return };
    let d = tempdir("reload");
    let scene = d.join("live.rhai");
    let red = "scene(sphere(1).material(unlit(vec3(1, 0, 0)))).camera(vec3(0, 0, 5), vec3(0, 0, 0), 40)";
    let green = "scene(cube(0.8).material(unlit(vec3(0, 1, 0)))).camera(vec3(0, 0, 5), vec3(0, 0, 0), 40)";
    std::fs::write(&scene, red).unwrap();
    let mut child = bin()
        .args([
            "window",
            "live.rhai",
            "--size",
            "64x48",
            "--pause",
            "--frames",
            "1000",
            "--max-fps",
            "100",
            "--screenshot",
            "last.png",
            "--json",
        ])
        .env("DISPLAY", &disp.name)
        .current_dir(&d)
        .stdout(Stdio::piped())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let mut lines = BufReader::new(child.stderr.take().unwrap()).lines();
    let mut wait_for = |what: &str| {
        for line in lines.by_ref() {
            let line = line.unwrap();
            if line.contains(what) {
                return line;
            }
        }
        panic!("window ended before printing {what:?}");
    };
    wait_for("octomarch window");
    // Modification times can be coarse: make sure each edit lands in a later tick.
    std::thread::sleep(Duration::from_millis(1100));
    std::fs::write(&scene, green).unwrap();
    wait_for("reloaded");
    std::thread::sleep(Duration::from_millis(1100));
    std::fs::write(&scene, "scene(sphere(1.0) |").unwrap();
    let failed = wait_for("reload failed");
    assert!(failed.contains("live.rhai:"), "the error names the file and line: {failed}");
    // The window runs on (1000 frames at most 100 per second) and then writes its last frame.
    let rest: Vec<String> = lines.map_while(Result::ok).collect();
    let out = child.wait_with_output().unwrap();
    assert!(!rest.iter().any(|l| l.contains("reloaded")), "no reload after the broken edit: {rest:?}");
    assert!(out.status.success());
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).expect("one JSON object");
    assert_eq!((v["reloads"].as_u64(), v["reload_errors"].as_u64()), (Some(1), Some(1)), "{v}");
    let img = image::open(d.join("last.png")).unwrap().to_rgba8();
    let centre = img.get_pixel(32, 24);
    assert_eq!(&centre.0[..3], &[0, 255, 0], "after the broken edit the last good (green) scene is still shown");
}
