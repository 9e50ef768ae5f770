//! `octomarch animate`: shards as parallel processes cover a range exactly once, a rerun resumes,
//! the scheduler's variables name the shard, and bad input exits 2 without writing a frame.

mod common;

use common::ScratchDir;
use std::path::Path;
use std::process::{Command, Output};

fn animate(args: &[&str], env: &[(&str, &str)]) -> Command {
    let mut c = Command::new(env!("CARGO_BIN_EXE_octomarch"));
    c.arg("animate").args(args);
    for (k, v) in env {
        c.env(k, v);
    }
    c
}

fn fresh_dir(name: &str) -> ScratchDir {
    ScratchDir::new(&format!("animate-{name}"))
}

fn files(dir: &Path) -> Vec<String> {
    let mut v: Vec<String> = std::fs::read_dir(dir)
        .map(|r| r.filter_map(|e| e.ok()).map(|e| e.file_name().to_string_lossy().into_owned()).collect())
        .unwrap_or_default();
    v.sort();
    v
}

/// Waits until `dir` holds `n` finished frames (a minute at most).
fn wait_for_frames(dir: &Path, n: usize) {
    let started = std::time::Instant::now();
    while files(dir).iter().filter(|f| f.starts_with("frame_")).count() < n {
        assert!(started.elapsed().as_secs() < 60, "no {n} frames after a minute");
        std::thread::sleep(std::time::Duration::from_millis(10));
    }
}

fn summary(out: &Output) -> serde_json::Value {
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    serde_json::from_slice(&out.stdout).expect("one JSON object")
}

#[test]
fn three_parallel_shards_render_every_frame_once_and_a_rerun_resumes() {
    let dir = fresh_dir("shards");
    let d = dir.to_string_lossy().into_owned();
    let common = ["part6", "--frames", "0..12", "--fps", "24", "--size", "48x27", "-o", &d, "--json"];
    let children: Vec<_> = (0..3)
        .map(|k| {
            let shard = format!("{k}/3");
            let mut args = common.to_vec();
            args.extend(["--shard", &shard]);
            animate(&args, &[]).stdout(std::process::Stdio::piped()).spawn().expect("spawn a shard")
        })
        .collect();
    let mut rendered = 0;
    for c in children {
        let v = summary(&c.wait_with_output().expect("shard ran"));
        assert_eq!(v["skipped"], 0);
        rendered += v["rendered"].as_u64().unwrap();
    }
    assert_eq!(rendered, 12, "the shards rendered {rendered} frames, not 12");
    let want: Vec<String> = (0..12).map(|i| format!("frame_{i:05}.png")).collect();
    assert_eq!(files(&dir), want, "every frame once, and no temporary file left");
    // Frames differ over time (part 6 moves).
    assert_ne!(std::fs::read(dir.join(&want[0])).unwrap(), std::fs::read(dir.join(&want[11])).unwrap());
    // A rerun finds them all and renders nothing; a lost frame is rendered again.
    std::fs::remove_file(dir.join(&want[5])).unwrap();
    std::fs::write(dir.join(&want[7]), b"half a file").unwrap();
    let v = summary(&animate(&common, &[]).output().unwrap());
    assert_eq!((v["rendered"].as_u64(), v["skipped"].as_u64()), (Some(2), Some(10)), "{v}");
    assert_eq!(files(&dir), want);
}

#[test]
fn slurm_and_kubernetes_variables_name_the_shard() {
    let dir = fresh_dir("sched");
    let d = dir.to_string_lossy().into_owned();
    let args = ["part1", "--frames", "0..7", "--size", "16x9", "-o", &d, "--json", "--shard"];
    let slurm = [("SLURM_ARRAY_TASK_ID", "1"), ("SLURM_ARRAY_TASK_COUNT", "3")];
    let v = summary(&animate(&[&args[..], &["slurm"]].concat(), &slurm).output().unwrap());
    assert_eq!(v["shard"], serde_json::json!([1, 3]));
    let k8s = [("JOB_COMPLETION_INDEX", "0")];
    let v = summary(&animate(&[&args[..], &["k8s/3"]].concat(), &k8s).output().unwrap());
    assert_eq!(v["shard"], serde_json::json!([0, 3]));
    // Shard 1 of 3 took frames 1 and 4, shard 0 took 0, 3 and 6.
    let want: Vec<String> = [0, 1, 3, 4, 6].iter().map(|i| format!("frame_{i:05}.png")).collect();
    assert_eq!(files(&dir), want);
}

#[test]
fn bad_input_exits_2_with_one_line_and_no_frame() {
    let dir = fresh_dir("bad");
    let d = dir.to_string_lossy().into_owned();
    for bad in [
        &["--frames", "5..5"][..],
        &["--frames", "9..3"],
        &["--frames", "0..99999999"],
        &["--fps", "0"],
        &["--fps", "-1"],
        &["--shard", "3/3"],
        &["--shard", "one/two"],
        &["--shard", "slurm"],
    ] {
        let out = animate(&[&["part1", "-o", &d, "--size", "16x9"][..], bad].concat(), &[])
            .env_remove("SLURM_ARRAY_TASK_ID")
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{bad:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{bad:?}: {err}");
        assert!(files(&dir).iter().all(|f| !f.starts_with("frame_")), "{bad:?} wrote a frame");
    }
    let out = animate(&["part1", "-o", "/proc/no/such/dir", "--size", "16x9"], &[]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

/// Ctrl-C (SIGINT) stops after the frame being rendered: a clear message, exit 130, only whole
/// frames on disk, and a rerun resumes from there.
#[test]
fn an_interrupt_stops_between_frames() {
    let dir = fresh_dir("sigint");
    let d = dir.to_string_lossy().into_owned();
    let args = ["part6", "--frames", "0..100000", "--size", "64x36", "-o", &d];
    let child = animate(&args, &[]).stderr(std::process::Stdio::piped()).spawn().expect("spawn");
    // Wait for the first frames, then interrupt.
    wait_for_frames(&dir, 3);
    let status = Command::new("kill").args(["-INT", &child.id().to_string()]).status().expect("kill");
    assert!(status.success());
    let out = child.wait_with_output().expect("animate ran");
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(130), "{err}");
    // stderr is a pipe here, not a terminal: plain lines, no progress bar.
    assert!(!err.contains('\u{1b}') && !err.contains('\r'), "a progress bar was drawn into a pipe: {err:?}");
    assert!(err.lines().any(|l| l.starts_with("frame ")), "no per-frame lines: {err}");
    assert!(err.contains("interrupted before frame") && err.contains("again to resume"), "{err}");
    let frames = files(&dir);
    assert!(frames.iter().all(|f| f.starts_with("frame_") && f.ends_with(".png")), "left behind: {frames:?}");
    assert!(frames.len() < 100000);
}

/// SIGKILL mid-frame: what is left under frame names decodes, and a rerun renders only what is
/// missing (its `skipped` counts the frames already there) and clears the killed run's
/// temporary file.
#[test]
fn a_killed_run_leaves_only_whole_frames_and_resumes() {
    let dir = fresh_dir("sigkill");
    let d = dir.to_string_lossy().into_owned();
    let mut child = animate(&["part6", "--frames", "0..100000", "--size", "96x54", "-o", &d], &[])
        .stderr(std::process::Stdio::null())
        .spawn()
        .expect("spawn");
    wait_for_frames(&dir, 5);
    child.kill().expect("SIGKILL");
    child.wait().expect("reaped");
    let done: Vec<String> = files(&dir).into_iter().filter(|f| f.starts_with("frame_")).collect();
    for f in &done {
        assert!(image::open(dir.join(f)).is_ok(), "{f} does not decode");
    }
    // A temporary file as a killed writer leaves it: a partial PNG under a dead process's id.
    std::fs::write(dir.join(".frame_99999.png.4000000.tmp"), b"\x89PNG partial").unwrap();
    let end = done.len() + 3;
    let frames = format!("0..{end}");
    let v = summary(
        &animate(&["part6", "--frames", &frames, "--size", "96x54", "-o", &d, "--json"], &[]).output().unwrap(),
    );
    let already = done.iter().filter(|f| f[6..11].parse::<usize>().is_ok_and(|i| i < end)).count() as u64;
    assert_eq!(v["skipped"].as_u64(), Some(already), "{v}");
    assert_eq!(v["rendered"].as_u64(), Some(end as u64 - already), "{v}");
    let left = files(&dir);
    assert!(left.iter().all(|f| f.starts_with("frame_")), "left behind: {left:?}");
    for f in &left {
        assert!(image::open(dir.join(f)).is_ok(), "{f} does not decode");
    }
}

/// `octomarch gif` assembles the frames into one animated GIF with every frame in order; bad
/// input exits 2 and writes nothing.
#[test]
fn frames_become_an_animated_gif() {
    use image::AnimationDecoder;
    let dir = fresh_dir("gif");
    let d = dir.to_string_lossy().into_owned();
    summary(&animate(&["part6", "--frames", "0..6", "--size", "48x27", "-o", &d, "--json"], &[]).output().unwrap());
    let gif = dir.join("clip.gif");
    let run = |args: &[&str]| Command::new(env!("CARGO_BIN_EXE_octomarch")).arg("gif").args(args).output().unwrap();
    let out = run(&[&d, "-o", &gif.to_string_lossy(), "--fps", "12"]);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let decoder =
        image::codecs::gif::GifDecoder::new(std::io::BufReader::new(std::fs::File::open(&gif).unwrap())).unwrap();
    let frames = decoder.into_frames().collect_frames().expect("the GIF decodes");
    assert_eq!(frames.len(), 6);
    assert_eq!(frames[0].buffer().dimensions(), (48, 27));
    // GIF delays are whole hundredths of a second: 1/12 s is stored as 80 ms.
    let (n, dd) = frames[0].delay().numer_denom_ms();
    assert!((75.0..=90.0).contains(&(n as f64 / dd as f64)), "delay {n}/{dd} ms");
    for bad in [
        vec![d.clone(), "-o".into(), dir.join("x.png").to_string_lossy().into_owned()],
        vec![
            dir.join("none").to_string_lossy().into_owned(),
            "-o".into(),
            dir.join("y.gif").to_string_lossy().into_owned(),
        ],
        vec![d.clone(), "-o".into(), dir.join("z.gif").to_string_lossy().into_owned(), "--fps".into(), "0".into()],
    ] {
        let args: Vec<&str> = bad.iter().map(String::as_str).collect();
        let out = run(&args);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        assert_eq!(String::from_utf8_lossy(&out.stderr).trim_end().lines().count(), 1);
    }
    assert!(!dir.join("z.gif").exists() && !dir.join("y.gif").exists());
}
