//! `octomarch bench`: scalar on one thread, SIMD on one thread and SIMD on every core, alternated
//! frame by frame so that machine noise hits all three alike.

use crate::Failure;
use crate::args::{BenchArgs, check_time, parse_size, pool};
use octomarch::render::Prepared;
use octomarch::{Frame, RenderOptions, f32x8, load_scene};
use serde_json::json;
use std::time::Instant;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

pub fn run(a: BenchArgs) -> Result<(), Failure> {
    let (w, h) = parse_size(&a.scene.size)?;
    let t = check_time(a.scene.time)?;
    if a.frames == 0 || a.frames > 10_000 {
        return Err(Failure::input(format!("--frames: expected 1..=10000, got {}", a.frames)));
    }
    let scene = load_scene(&a.scene.scene, t)?;
    let one = pool(1)?;
    let all = pool(0)?;
    let opts = RenderOptions::new(w, h);
    let scalar = Prepared::<f32>::new(&scene);
    let simd = Prepared::<f32x8>::new(&scene);
    let mut frame = Frame::new(w, h);
    let names = [("scalar", 1), ("simd", 1), ("simd", all.current_num_threads())];
    let mut times: [Vec<f64>; 3] = Default::default();
    // On a VM a vCPU left idle comes back slowly: a multi-threaded frame right after a single-
    // threaded one measured 8–22 ms against 7 ms back to back. A spinning thread keeps the other
    // cores busy while single-threaded frames run (it shares no execution units with them: one
    // thread per core here), so every backend is timed on equally awake cores.
    let keep_awake = std::sync::atomic::AtomicBool::new(false);
    let stop = std::sync::atomic::AtomicBool::new(false);
    let spare = all.current_num_threads().saturating_sub(1);
    std::thread::scope(|scope| -> Result<(), Failure> {
        for _ in 0..spare {
            scope.spawn(|| {
                while !stop.load(std::sync::atomic::Ordering::Relaxed) {
                    if !keep_awake.load(std::sync::atomic::Ordering::Relaxed) {
                        std::thread::sleep(std::time::Duration::from_micros(200));
                    }
                    // Yield rather than spin: should the scheduler put this thread beside a worker,
                    // the worker keeps the core.
                    std::thread::yield_now();
                }
            });
        }
        // Round 0 warms up; then the backends alternate, round by round.
        for round in 0..=a.frames {
            for (k, _) in names.iter().enumerate() {
                let mut go = || match k {
                    0 => one.install(|| scalar.render_into(&opts, &mut frame)),
                    1 => one.install(|| simd.render_into(&opts, &mut frame)),
                    _ => all.install(|| simd.render_into(&opts, &mut frame)),
                };
                // Each timed frame follows an untimed one of the same backend (warm caches, and the
                // pool's workers awake).
                keep_awake.store(k < 2, std::sync::atomic::Ordering::Relaxed);
                go();
                let start = Instant::now();
                go();
                let ms = start.elapsed().as_secs_f64() * 1e3;
                if round > 0 {
                    times[k].push(ms);
                }
            }
            eprint!("\rbench {}: frame {round}/{}", a.scene.scene, a.frames);
        }
        stop.store(true, std::sync::atomic::Ordering::Relaxed);
        Ok(())
    })?;
    eprintln!();
    let mut results = Vec::new();
    let mut medians = [0.0; 3];
    for (k, (backend, threads)) in names.iter().enumerate() {
        let min = times[k].iter().copied().fold(f64::INFINITY, f64::min);
        medians[k] = median(&mut times[k]);
        results.push(json!({"backend": backend, "threads": threads, "ms_median": medians[k], "ms_min": min}));
        eprintln!(
            "  {backend:6} {threads:2} thread(s): median {:8.2} ms, min {:8.2} ms, {:7.2} Mrays/s",
            medians[k],
            min,
            (w as f64 * h as f64) / medians[k] / 1e3
        );
    }
    let simd_speedup = medians[0] / medians[1];
    let thread_scaling = medians[1] / medians[2];
    eprintln!("  simd_speedup {simd_speedup:.2}x, thread_scaling {thread_scaling:.2}x ({})", octomarch::simd_level());
    if a.json {
        let v = json!({
            "scene": a.scene.scene, "width": w, "height": h, "time": t, "frames": a.frames,
            "results": results, "simd_speedup": simd_speedup, "thread_scaling": thread_scaling,
            "simd": octomarch::simd_level(), "steps_per_ray": frame.stats.steps_per_ray(),
        });
        println!("{v}");
    }
    Ok(())
}
