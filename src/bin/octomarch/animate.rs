//! `octomarch animate`: a frame range rendered into numbered PNGs, split deterministically into
//! shards (`--shard K/N`, or the scheduler's own variables), each file written whole under a
//! temporary name and renamed, frames already there skipped, Ctrl-C honoured between frames.

use crate::Failure;
use crate::args::{AnimateArgs, GifArgs, parse_size};
use crate::render_cmd::write_png;
use octomarch::RenderOptions;
use serde_json::json;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

/// Most frames one range may hold.
const MAX_FRAMES: u64 = 1_000_000;

/// The frames `start..end` (half-open, as Rust writes ranges).
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct FrameRange {
    start: u64,
    end: u64,
}

impl FrameRange {
    /// Parses `A..B`.
    pub fn parse(s: &str) -> Result<FrameRange, Failure> {
        let bad = || Failure::input(format!("--frames: expected A..B such as 0..120 (B not included), got '{s}'"));
        let (a, b) = s.split_once("..").ok_or_else(bad)?;
        let (start, end): (u64, u64) = (a.trim().parse().map_err(|_| bad())?, b.trim().parse().map_err(|_| bad())?);
        if end <= start {
            return Err(Failure::input(format!("--frames: the range {start}..{end} is empty or reversed")));
        }
        if end - start > MAX_FRAMES {
            return Err(Failure::input(format!("--frames: at most {MAX_FRAMES} frames, got {}", end - start)));
        }
        Ok(FrameRange { start, end })
    }
}

/// Which of `count` shards this process is: it takes every `count`-th frame from the `index`-th.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct Shard {
    index: u64,
    count: u64,
}

impl Shard {
    /// Parses `K/N`, `slurm` (`SLURM_ARRAY_TASK_ID` less `SLURM_ARRAY_TASK_MIN`, over
    /// `SLURM_ARRAY_TASK_COUNT`) or `k8s/N` (`JOB_COMPLETION_INDEX` over N), reading the
    /// variables through `var`.
    pub fn parse(s: &str, var: impl Fn(&str) -> Option<String>) -> Result<Shard, Failure> {
        let env = |name: &str| -> Result<u64, Failure> {
            let v = var(name).ok_or_else(|| Failure::input(format!("--shard {s}: {name} is not set")))?;
            v.trim().parse().map_err(|_| Failure::input(format!("--shard {s}: {name} is '{v}', not a number")))
        };
        let (index, count) = if s == "slurm" {
            let min = if var("SLURM_ARRAY_TASK_MIN").is_some() { env("SLURM_ARRAY_TASK_MIN")? } else { 0 };
            let id = env("SLURM_ARRAY_TASK_ID")?;
            let index = id.checked_sub(min).ok_or_else(|| {
                Failure::input(format!("--shard slurm: SLURM_ARRAY_TASK_ID {id} is below SLURM_ARRAY_TASK_MIN {min}"))
            })?;
            (index, env("SLURM_ARRAY_TASK_COUNT")?)
        } else if let Some(n) = s.strip_prefix("k8s/") {
            let n = n.parse().map_err(|_| Failure::input(format!("--shard {s}: expected k8s/N with N a number")))?;
            (env("JOB_COMPLETION_INDEX")?, n)
        } else {
            let bad = || Failure::input(format!("--shard: expected K/N (such as 0/4), slurm or k8s/N, got '{s}'"));
            let (k, n) = s.split_once('/').ok_or_else(bad)?;
            (k.trim().parse().map_err(|_| bad())?, n.trim().parse().map_err(|_| bad())?)
        };
        if count == 0 || index >= count {
            return Err(Failure::input(format!(
                "--shard {s}: shard {index} of {count} does not exist (K must be below N)"
            )));
        }
        Ok(Shard { index, count })
    }

    /// The frames of `range` this shard renders.
    pub fn frames(&self, range: FrameRange) -> impl Iterator<Item = u64> + use<> {
        (range.start + self.index..range.end).step_by(self.count as usize)
    }
}

/// The file frame `i` goes to.
fn frame_path(dir: &Path, i: u64) -> PathBuf {
    dir.join(format!("frame_{i:05}.png"))
}

/// Sorts frame files by frame number: past 99 999 the names grow a digit and no longer sort as
/// text.
fn sort_frames(frames: &mut [PathBuf]) {
    let number = |p: &PathBuf| -> u64 {
        let name = p.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default();
        name.trim_start_matches("frame_").trim_end_matches(".png").parse().unwrap_or(u64::MAX)
    };
    frames.sort_by_key(number);
}

/// Whether `path` holds a finished frame of this size: frames are renamed into place only once
/// written, so a file under a frame's name whose header reads back is complete.
fn is_complete(path: &Path, (w, h): (u32, u32)) -> bool {
    image::image_dimensions(path).is_ok_and(|d| d == (w, h))
}

/// Removes the temporary frame files that killed runs left in `dir`: those whose writer (the
/// process id in their name) is gone. Other shards' live temporaries are left alone. (Only where
/// `/proc` tells which processes live; elsewhere nothing is removed.)
fn remove_stale_temporaries(dir: &Path) {
    if !Path::new("/proc/self").exists() {
        return;
    }
    let Ok(entries) = std::fs::read_dir(dir) else { return };
    for e in entries.filter_map(Result::ok) {
        let name = e.file_name().to_string_lossy().into_owned();
        // `write_png`'s temporaries: `.frame_00042.png.PID.tmp`.
        let Some(pid) =
            name.strip_prefix(".frame_").and_then(|r| r.strip_suffix(".tmp")).and_then(|r| r.rsplit('.').next())
        else {
            continue;
        };
        if pid.parse::<u32>().is_ok() && !Path::new("/proc").join(pid).exists() {
            let _ = std::fs::remove_file(e.path());
        }
    }
}

pub fn run(a: AnimateArgs) -> Result<(), Failure> {
    let (w, h) = parse_size(&a.size)?;
    let range = FrameRange::parse(&a.frames)?;
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 10_000.0) {
        return Err(Failure::input(format!("--fps: expected a number in (0, 10000], got {}", a.fps)));
    }
    let shard = Shard::parse(&a.shard, |v| std::env::var(v).ok())?;
    let dir = Path::new(&a.output);
    std::fs::create_dir_all(dir)
        .map_err(|e| Failure::input(format!("-o: cannot create directory '{}': {e}", dir.display())))?;
    let probe = dir.join(format!(".octomarch-write-test.{}", std::process::id()));
    std::fs::write(&probe, b"")
        .and_then(|()| std::fs::remove_file(&probe))
        .map_err(|e| Failure::input(format!("-o: cannot write into '{}': {e}", dir.display())))?;
    remove_stale_temporaries(dir);
    let script = octomarch::load_script(&a.scene)?;
    let stop = Arc::new(AtomicBool::new(false));
    {
        let stop = stop.clone();
        // Without a handler (another one is installed) Ctrl-C simply ends the process: the frame
        // being written is only a temporary file, so nothing is lost either way.
        let _ = ctrlc::set_handler(move || stop.store(true, Ordering::SeqCst));
    }
    let opts = RenderOptions::new(w, h);
    let todo = shard.frames(range).count() as u64;
    let bar = crate::progress::bar(todo, &format!("animate {}", a.scene), a.json);
    let lines = !a.json && !crate::progress::shown(a.json);
    let (mut rendered, mut skipped, mut ms) = (0u64, 0u64, Vec::new());
    let mut interrupted = None;
    for i in shard.frames(range) {
        if stop.load(Ordering::SeqCst) {
            interrupted = Some(i);
            break;
        }
        let path = frame_path(dir, i);
        if is_complete(&path, (w, h)) {
            skipped += 1;
            bar.inc(1);
            continue;
        }
        let start = Instant::now();
        let scene = script.eval(i as f64 / a.fps)?;
        if rendered == 0 {
            for w in &scene.warnings {
                eprintln!("warning: {}: {w}", a.scene);
            }
        }
        let frame = octomarch::render(&scene, &opts);
        write_png(&frame, &path.to_string_lossy())?;
        ms.push(start.elapsed().as_secs_f64() * 1e3);
        rendered += 1;
        bar.inc(1);
        if lines {
            eprintln!("frame {i} ({:.0} ms) -> {}", ms[ms.len() - 1], path.display());
        }
    }
    bar.finish_and_clear();
    ms.sort_by(f64::total_cmp);
    let median = ms.get(ms.len() / 2).copied();
    if a.json {
        let v = json!({
            "scene": a.scene, "frames": [range.start, range.end], "fps": a.fps, "shard": [shard.index, shard.count],
            "rendered": rendered, "skipped": skipped, "ms_per_frame": median, "output": a.output,
            "interrupted_at": interrupted,
        });
        println!("{v}");
    }
    eprintln!(
        "animate: shard {}/{}: {rendered} rendered, {skipped} already there{}",
        shard.index,
        shard.count,
        median.map_or(String::new(), |m| format!(", {m:.0} ms per frame"))
    );
    if let Some(i) = interrupted {
        return Err(Failure {
            code: 130,
            message: format!("interrupted before frame {i}; run the same command again to resume"),
        });
    }
    Ok(())
}

/// `octomarch gif`: the frames in a directory, in frame order, as one looping animated GIF
/// (each frame quantised to its own 256-colour palette), written through a temporary file.
pub fn gif(a: GifArgs) -> Result<(), Failure> {
    use image::codecs::gif::{GifEncoder, Repeat};
    use image::{Delay, Frame};
    if !(a.fps.is_finite() && a.fps > 0.0 && a.fps <= 100.0) {
        return Err(Failure::input(format!(
            "--fps: expected a number in (0, 100] (GIF delays are 1/100 s), got {}",
            a.fps
        )));
    }
    let out = Path::new(&a.output);
    if out.extension().is_none_or(|e| !e.eq_ignore_ascii_case("gif")) {
        return Err(Failure::input(format!("-o: '{}' does not end in .gif", a.output)));
    }
    let dir = Path::new(&a.dir);
    let entries =
        std::fs::read_dir(dir).map_err(|e| Failure::input(format!("cannot read directory '{}': {e}", a.dir)))?;
    let mut frames: Vec<PathBuf> = entries
        .filter_map(Result::ok)
        .map(|e| e.path())
        .filter(|p| {
            p.file_name().and_then(|n| n.to_str()).is_some_and(|n| n.starts_with("frame_") && n.ends_with(".png"))
        })
        .collect();
    sort_frames(&mut frames);
    if frames.is_empty() {
        return Err(Failure::input(format!("'{}' holds no frame_NNNNN.png files (see `octomarch animate`)", a.dir)));
    }
    let parent = out.parent().filter(|p| !p.as_os_str().is_empty()).unwrap_or(Path::new("."));
    let tmp = parent.join(format!(
        ".{}.{}.tmp",
        out.file_name().map(|n| n.to_string_lossy()).unwrap_or_default(),
        std::process::id()
    ));
    let write = || -> Result<(), Failure> {
        let cannot_write = |e: &dyn std::fmt::Display| Failure::runtime(format!("cannot write {}: {e}", a.output));
        let file = std::fs::File::create(&tmp).map_err(|e| cannot_write(&e))?;
        let mut enc = GifEncoder::new_with_speed(std::io::BufWriter::new(file), 10);
        enc.set_repeat(Repeat::Infinite).map_err(|e| cannot_write(&e))?;
        let delay = Delay::from_numer_denom_ms(1000, (a.fps.round() as u32).max(1));
        let mut size = None;
        for p in &frames {
            let img =
                image::open(p).map_err(|e| Failure::input(format!("cannot read {}: {e}", p.display())))?.to_rgba8();
            let first = *size.get_or_insert(img.dimensions());
            if first != img.dimensions() {
                let (w, h) = img.dimensions();
                return Err(Failure::input(format!(
                    "{} is {w}x{h}, the first frame {}x{}",
                    p.display(),
                    first.0,
                    first.1
                )));
            }
            enc.encode_frame(Frame::from_parts(img, 0, 0, delay)).map_err(|e| cannot_write(&e))?;
        }
        drop(enc);
        std::fs::rename(&tmp, out).map_err(|e| cannot_write(&e))
    };
    if let Err(e) = write() {
        let _ = std::fs::remove_file(&tmp);
        return Err(e);
    }
    eprintln!("gif: {} frames at {} fps -> {}", frames.len(), a.fps, a.output);
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn shards_cover_a_range_exactly_once() {
        let range = FrameRange::parse("3..50").unwrap();
        let mut seen = vec![0; 50];
        for k in 0..7 {
            for i in Shard::parse(&format!("{k}/7"), |_| None).unwrap().frames(range) {
                seen[i as usize] += 1;
            }
        }
        assert!(seen[..3].iter().all(|&n| n == 0) && seen[3..].iter().all(|&n| n == 1), "{seen:?}");
    }

    #[test]
    fn schedulers_variables_name_the_shard() {
        let slurm = |name: &str| match name {
            "SLURM_ARRAY_TASK_ID" => Some("5".to_string()),
            "SLURM_ARRAY_TASK_MIN" => Some("4".to_string()),
            "SLURM_ARRAY_TASK_COUNT" => Some("3".to_string()),
            _ => None,
        };
        assert_eq!(Shard::parse("slurm", slurm).unwrap(), Shard { index: 1, count: 3 });
        let k8s = |name: &str| (name == "JOB_COMPLETION_INDEX").then(|| "2".to_string());
        assert_eq!(Shard::parse("k8s/4", k8s).unwrap(), Shard { index: 2, count: 4 });
        assert!(Shard::parse("slurm", |_| None).is_err());
        assert!(Shard::parse("k8s/2", |_| Some("2".to_string())).is_err());
    }

    #[test]
    fn frames_sort_by_number_past_five_digits() {
        let dir = Path::new("d");
        let mut v: Vec<PathBuf> = [100_000, 99_999, 7, 100_001].iter().map(|&i| frame_path(dir, i)).collect();
        sort_frames(&mut v);
        let names: Vec<String> = v.iter().map(|p| p.file_name().unwrap().to_string_lossy().into_owned()).collect();
        assert_eq!(names, ["frame_00007.png", "frame_99999.png", "frame_100000.png", "frame_100001.png"]);
    }

    #[test]
    fn bad_ranges_and_shards_are_refused() {
        for s in ["5..5", "9..3", "a..b", "3", "0..9999999"] {
            assert!(FrameRange::parse(s).is_err(), "{s}");
        }
        for s in ["3/3", "0/0", "x", "1/", "-1/2"] {
            assert!(Shard::parse(s, |_| None).is_err(), "{s}");
        }
    }
}
