//! SDF evaluations per second for every node kind, scalar f32 against packets of eight.

#[path = "../tests/common/mod.rs"]
mod common;

use common::{Rng, catalogue};
use criterion::{BenchmarkId, Criterion, Throughput, criterion_group, criterion_main};
use octomarch::{V3, Vec3x8, compile, f32x8, simplify};
use std::hint::black_box;
use std::time::Duration;

const POINTS: usize = 4096;

fn eval(c: &mut Criterion) {
    let mut rng = Rng::new(1);
    let pts: Vec<_> = (0..POINTS).map(|_| rng.point(2.0)).collect();
    let scalar_pts: Vec<V3<f32>> = pts.iter().map(|p| V3::from_lanes(|_| *p)).collect();
    let packets: Vec<Vec3x8> = pts.chunks(8).map(|c| V3::from_lanes(|i| c[i])).collect();
    let mut group = c.benchmark_group("eval");
    group.throughput(Throughput::Elements(POINTS as u64));
    group.sample_size(20).warm_up_time(Duration::from_millis(200)).measurement_time(Duration::from_millis(600));
    for (name, sdf) in catalogue() {
        let tree = simplify(&sdf);
        let f = compile::<f32>(&tree);
        let g = compile::<f32x8>(&tree);
        group.bench_function(BenchmarkId::new("scalar", name), |b| {
            b.iter(|| scalar_pts.iter().map(|p| f(black_box(p))).sum::<f32>())
        });
        group.bench_function(BenchmarkId::new("simd", name), |b| {
            b.iter(|| packets.iter().map(|p| g(black_box(p))).fold(f32x8::splat(0.0), |a, d| a + d))
        });
    }
    group.finish();
}

criterion_group!(benches, eval);
criterion_main!(benches);
