//! Whole frames of the article's six parts at 640×360: scalar (one ray at a time) against SIMD
//! (4×2 packets), each on one thread so the ratio is the SIMD speed-up, and the GPU backend's
//! frame (read back) where an adapter exists; throughput in rays.

use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use octomarch::{Backend, Frame, Prepared, RenderOptions, f32x8, load_scene, shared_gpu, thread_pool};
use std::time::Duration;

const PARTS: [(&str, f64); 6] =
    [("part1", 10.0), ("part2", 7.45), ("part3", 0.0), ("part4", 0.0), ("part5", 17.0), ("part6", 3.44)];

fn frames(c: &mut Criterion) {
    let (w, h) = (640, 360);
    let pool = thread_pool(1).expect("a thread");
    let opts = RenderOptions::new(w, h);
    let mut gpu = match shared_gpu() {
        Ok(g) => Some(g),
        Err(e) => {
            eprintln!("GPU rows skipped: {e}");
            None
        }
    };
    let gpu_opts = opts.with_backend(Backend::Gpu);
    let mut group = c.benchmark_group("frame_640x360_1thread");
    group.throughput(Throughput::Elements(w as u64 * h as u64));
    group.sample_size(10).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(2));
    for (name, t) in PARTS {
        let scene = load_scene(name, t).expect("built-in scene");
        let mut frame = Frame::new(w, h);
        let scalar = Prepared::<f32>::new(&scene);
        let simd = Prepared::<f32x8>::new(&scene);
        group.bench_function(BenchmarkId::new("scalar", name), |b| {
            b.iter(|| pool.install(|| scalar.render_into(&opts, &mut frame)))
        });
        group.bench_function(BenchmarkId::new("simd", name), |b| {
            b.iter(|| pool.install(|| simd.render_into(&opts, &mut frame)))
        });
        if let Some(gpu) = gpu.as_mut() {
            // Compiled before timing: the pipeline is kept between frames.
            if let Err(e) = gpu.render_into(&scene, &gpu_opts, &mut frame) {
                eprintln!("GPU row for {name} skipped: {e}");
                continue;
            }
            group.bench_function(BenchmarkId::new("gpu", name), |b| {
                b.iter(|| gpu.render_into(&scene, &gpu_opts, &mut frame).map(|t| t.total_ms))
            });
        }
    }
    group.finish();
}

criterion_group!(benches, frames);
criterion_main!(benches);
