//! `octomarch bench`: scalar on one thread, SIMD on one thread, SIMD on every core and a plain
//! fill of the colour buffer, alternated frame by frame so that machine noise hits all alike;
//! then one profiled frame of each renderer for its time by phase.

use crate::Failure;
use crate::args::{BenchArgs, check_time, parse_size, pool};
use crate::load_scene;
use octomarch::{Frame, Phase, Prepared, RenderOptions, SimdLanes, Stats};
use serde_json::{Value, json};
use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

fn median(v: &mut [f64]) -> f64 {
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 { v[n / 2] } else { 0.5 * (v[n / 2 - 1] + v[n / 2]) }
}

/// What `bench` times unless `--backends` says otherwise.
const DEFAULT_BACKENDS: &str = "scalar,simd1,simd,gpu,fill";

/// One timed configuration.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Config {
    Scalar,
    Simd1,
    Simd,
    Gpu,
    Fill,
}

impl Config {
    fn parse(list: &str) -> Result<Vec<Config>, Failure> {
        let mut out = Vec::new();
        for name in list.split(',').map(str::trim).filter(|s| !s.is_empty()) {
            let c = match name {
                "scalar" => Config::Scalar,
                "simd1" => Config::Simd1,
                "simd" => Config::Simd,
                "gpu" => Config::Gpu,
                "fill" => Config::Fill,
                _ => {
                    return Err(Failure::input(format!(
                        "--backends: expected scalar, simd1, simd, gpu or fill (comma-separated), got '{name}'"
                    )));
                }
            };
            if !out.contains(&c) {
                out.push(c);
            }
        }
        if out.is_empty() {
            return Err(Failure::input("--backends: name at least one of scalar, simd1, simd, gpu, fill"));
        }
        Ok(out)
    }
    fn name(self) -> &'static str {
        match self {
            Config::Scalar => "scalar",
            Config::Simd1 | Config::Simd => "simd",
            Config::Gpu => "gpu",
            Config::Fill => "fill",
        }
    }
}

/// Phase times of one profiled frame (thread-milliseconds) and the counters that explain them.
fn profile(stats: &Stats, ms: f64) -> Value {
    let phases: serde_json::Map<String, Value> =
        Phase::ALL.iter().map(|&p| (p.name().to_string(), json!(stats.phase_ms[p as usize]))).collect();
    json!({
        "phases_ms": phases, "profiled_frame_ms": ms,
        "evals_per_pixel": stats.evals_per_pixel(), "nodes_per_step": stats.nodes_per_step(),
        "steps_per_ray": stats.steps_per_ray(), "lane_utilization": stats.lane_utilization(),
        "culled_fraction": stats.culled as f64 / stats.rays.max(1) as f64,
        "hit_fraction": stats.hits as f64 / stats.rays.max(1) as f64,
    })
}

pub fn run(a: BenchArgs) -> Result<(), Failure> {
    let (w, h) = parse_size(&a.scene.size)?;
    let t = check_time(a.scene.time)?;
    if a.frames == 0 || a.frames > 10_000 {
        return Err(Failure::input(format!("--frames: expected 1..=10000, got {}", a.frames)));
    }
    let mut configs = Config::parse(a.backends.as_deref().unwrap_or(DEFAULT_BACKENDS))?;
    // The GPU: timed when a device exists; asked for by name without one, an error (exit 2);
    // in the default list, skipped with a notice.
    let mut gpu = None;
    if configs.contains(&Config::Gpu) {
        match octomarch::shared_gpu() {
            Ok(g) => gpu = Some(g),
            Err(e) if a.backends.is_some() => return Err(Failure::input(format!("--backends gpu: {e}"))),
            Err(e) => {
                eprintln!("bench: GPU skipped: {e}");
                configs.retain(|&c| c != Config::Gpu);
            }
        }
    }
    let gpu_opts = RenderOptions::new(w, h).with_backend(octomarch::Backend::Gpu);
    let mut gpu_dispatch: Vec<f64> = Vec::new();
    let gpu_error = std::cell::RefCell::new(None);
    let gpu_adapter = gpu.as_ref().map(|g| g.adapter().to_string());
    let mut scene = load_scene(&a.scene.scene, t)?;
    if a.default_march {
        scene.set_settings(octomarch::Settings::default().with_range_of(&scene.march));
    }
    let one = pool(1)?;
    let all = pool(0)?;
    let opts = RenderOptions::new(w, h);
    let scalar = configs.contains(&Config::Scalar).then(|| Prepared::<f32>::new(&scene));
    let simd = Prepared::<SimdLanes>::new(&scene);
    let mut frame = Frame::new(w, h);
    let mut fill_buf = vec![0u8; w as usize * h as usize * 4];
    let background = scene.background.to_array().map(|v| (v.clamp(0.0, 1.0) * 255.0 + 0.5) as u8);
    // The GPU's threads are the driver's (0 here).
    let threads = |c: Config| match c {
        Config::Simd => all.current_num_threads(),
        Config::Gpu => 0,
        _ => 1,
    };
    let mut render = |c: Config, opts: &RenderOptions, frame: &mut Frame| -> f64 {
        match c {
            Config::Scalar => one.install(|| scalar.as_ref().map(|p| p.render_into(opts, frame))).unwrap_or(()),
            Config::Simd1 => one.install(|| simd.render_into(opts, frame)),
            Config::Simd => all.install(|| simd.render_into(opts, frame)),
            Config::Gpu => {
                // The frame read back is timed; the same frame without the read-back is returned.
                let times = gpu.as_mut().map(|g| g.render_into(&scene, &gpu_opts, frame));
                match times {
                    Some(Ok(t)) => return t.dispatch_ms,
                    Some(Err(e)) => *gpu_error.borrow_mut() = Some(e),
                    None => {}
                }
            }
            Config::Fill => {
                let px = [background[0], background[1], background[2], 255];
                for dst in fill_buf.chunks_exact_mut(4) {
                    dst.copy_from_slice(&px);
                }
                std::hint::black_box(&fill_buf);
            }
        }
        0.0
    };
    let mut times: Vec<Vec<f64>> = vec![Vec::new(); configs.len()];
    // On a VM a vCPU left idle comes back slowly: a multi-threaded frame right after a single-
    // threaded one measured 8–22 ms against 7 ms back to back. A spinning thread keeps the other
    // cores busy while single-threaded frames run (it shares no execution units with them: one
    // thread per core here), so every backend is timed on equally awake cores.
    let keep_awake = AtomicBool::new(false);
    let stop = AtomicBool::new(false);
    let spare = all.current_num_threads().saturating_sub(1);
    std::thread::scope(|scope| {
        for _ in 0..spare {
            scope.spawn(|| {
                while !stop.load(Ordering::Relaxed) {
                    if !keep_awake.load(Ordering::Relaxed) {
                        std::thread::sleep(std::time::Duration::from_micros(200));
                    }
                    // Yield rather than spin: should the scheduler put this thread beside a worker,
                    // the worker keeps the core.
                    std::thread::yield_now();
                }
            });
        }
        // Round 0 warms up; then the configurations alternate, round by round.
        for round in 0..=a.frames {
            for (k, &c) in configs.iter().enumerate() {
                // Each timed frame follows an untimed one of the same configuration (warm caches,
                // and the pool's workers awake).
                keep_awake.store(threads(c) == 1, Ordering::Relaxed);
                render(c, &opts, &mut frame);
                let start = Instant::now();
                let without_readback = render(c, &opts, &mut frame);
                if round > 0 {
                    times[k].push(start.elapsed().as_secs_f64() * 1e3);
                    if c == Config::Gpu {
                        gpu_dispatch.push(without_readback);
                    }
                }
            }
            eprint!("\rbench {}: frame {round}/{}", a.scene.scene, a.frames);
        }
        stop.store(true, Ordering::Relaxed);
    });
    eprintln!();
    if let Some(e) = gpu_error.borrow_mut().take() {
        return Err(Failure::runtime(format!("bench: the GPU frame failed: {e}")));
    }
    let gpu_without_readback = (!gpu_dispatch.is_empty()).then(|| median(&mut gpu_dispatch));
    let mut results = Vec::new();
    let mut medians = vec![0.0; configs.len()];
    let profiled = RenderOptions { phases: true, ..opts };
    for (k, &c) in configs.iter().enumerate() {
        let min = times[k].iter().copied().fold(f64::INFINITY, f64::min);
        let max = times[k].iter().copied().fold(0.0, f64::max);
        medians[k] = median(&mut times[k]);
        let mut r =
            json!({"backend": c.name(), "threads": threads(c), "ms_median": medians[k], "ms_min": min, "ms_max": max});
        eprint!(
            "  {:6} {:2} thread(s): median {:8.2} ms, min {min:8.2}, max {max:8.2}",
            c.name(),
            threads(c),
            medians[k]
        );
        if c == Config::Gpu {
            r["ms_median_without_readback"] = json!(gpu_without_readback);
            r["adapter"] = json!(gpu_adapter);
            eprint!(
                ", {:.2} ms without read-back; {}",
                gpu_without_readback.unwrap_or(0.0),
                gpu_adapter.as_deref().unwrap_or("")
            );
        }
        if c != Config::Fill && c != Config::Gpu {
            let start = Instant::now();
            render(c, &profiled, &mut frame);
            let ms = start.elapsed().as_secs_f64() * 1e3;
            r["profile"] = profile(&frame.stats, ms);
            let s = &frame.stats;
            eprint!(", {:6.2} Mrays/s; phases (thread-ms):", (w as f64 * h as f64) / medians[k] / 1e3);
            for p in Phase::ALL {
                eprint!(" {} {:.2}", p.name(), s.phase_ms[p as usize]);
            }
            eprint!("; {:.2} evals/px, {:.1} nodes/step", s.evals_per_pixel(), s.nodes_per_step());
        }
        eprintln!();
        results.push(r);
    }
    let ms = |c: Config| configs.iter().position(|&x| x == c).map(|k| medians[k]);
    let ratio = |a: Option<f64>, b: Option<f64>| a.zip(b).map(|(a, b)| a / b);
    let simd_speedup = ratio(ms(Config::Scalar), ms(Config::Simd1));
    let thread_scaling = ratio(ms(Config::Simd1), ms(Config::Simd));
    let vs_fill = ratio(ms(Config::Simd), ms(Config::Fill));
    // Above 1: the GPU frame (read back) is that many times faster than the SIMD frame.
    let gpu_vs_simd = ratio(ms(Config::Simd), ms(Config::Gpu));
    for (name, v) in [
        ("simd_speedup", simd_speedup),
        ("thread_scaling", thread_scaling),
        ("frame_vs_fill", vs_fill),
        ("gpu_vs_simd", gpu_vs_simd),
    ] {
        if let Some(v) = v {
            eprint!("  {name} {v:.2}x");
        }
    }
    eprintln!(" ({})", octomarch::simd_level());
    if a.json {
        let v = json!({
            "scene": a.scene.scene, "default_march": a.default_march, "width": w, "height": h, "time": t, "frames": a.frames,
            "results": results, "simd_speedup": simd_speedup, "thread_scaling": thread_scaling,
            "frame_vs_fill": vs_fill, "simd": octomarch::simd_level(),
            "gpu_ms": ms(Config::Gpu), "gpu_ms_without_readback": gpu_without_readback,
            "gpu_vs_simd": gpu_vs_simd, "gpu_adapter": gpu_adapter,
            "steps_per_ray": frame.stats.steps_per_ray(), "variants_compiled": simd.variants_compiled(),
        });
        println!("{v}");
    }
    Ok(())
}
