//! Runs the random-scene differential over a range of seeds and prints each scene's hit mismatch,
//! the README's table row for the range (and the same counts with the pixels the reference cannot
//! decide or missed counted as errors), and the fast path's steps per ray:
//! `cargo run --release --example differential_sweep -- FIRST..END [hard]`.

use octomarch::fuzzing::differential::{Mix, SIZE, arbitrary_scene, seed_bytes};
use octomarch::{Outputs, RenderOptions, compare, compare_resolved, render, render_reference};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let range = args.first().ok_or("usage: differential_sweep FIRST..END [hard]")?;
    let (first, end) = range.split_once("..").ok_or("the seed range is FIRST..END")?;
    let (first, end): (u64, u64) = (first.parse()?, end.parse()?);
    let mix = if args.iter().any(|a| a == "hard") { Mix::Hard } else { Mix::Plain };
    let opts = RenderOptions::new(SIZE.0, SIZE.1).with_outputs(Outputs::ALL);
    let (mut scenes, mut over_01, mut over_1, mut worst) = (0, 0, 0, (0.0f64, 0u64));
    let (mut steps, mut rays, mut with_ambiguous) = (0u64, 0u64, (0, 0));
    for seed in first..end {
        let data = seed_bytes(seed);
        let Ok(scene) = arbitrary_scene(&mut arbitrary::Unstructured::new(&data), mix) else { continue };
        let fast = render(&scene, &opts);
        let reference = render_reference(&scene, &opts);
        let e = compare_resolved(&scene, &opts, &fast, &reference);
        let raw = compare(&fast, &reference).hit_mismatch_resolved;
        with_ambiguous = (with_ambiguous.0 + (raw > 0.001) as u32, with_ambiguous.1 + (raw > 0.01) as u32);
        let per_ray = fast.steps.iter().map(|&s| s as u64).sum::<u64>() as f64 / fast.steps.len() as f64;
        (steps, rays) = (steps + fast.steps.iter().map(|&s| s as u64).sum::<u64>(), rays + fast.steps.len() as u64);
        let m = e.hit_mismatch_resolved;
        (scenes, over_01, over_1) = (scenes + 1, over_01 + (m > 0.001) as u32, over_1 + (m > 0.01) as u32);
        if m > worst.0 {
            worst = (m, seed);
        }
        if m > 0.001 {
            println!(
                "seed {seed}: {:.3} % ({} reference-unresolved, {} ambiguous, {} missed, {} finer than f32), {per_ray:.1} steps/ray",
                m * 100.0,
                e.reference_exhausted,
                e.reference_ambiguous,
                e.reference_missed,
                e.reference_below_f32
            );
        } else if raw > 0.001 {
            println!(
                "seed {seed}: {:.3} % counting the {} ambiguous pixels, the {} the reference missed and the {} finer than f32",
                raw * 100.0,
                e.reference_ambiguous,
                e.reference_missed,
                e.reference_below_f32
            );
        }
    }
    println!(
        "{mix:?} {first}..{end}: {scenes} scenes, {over_01} over 0.1 %, {over_1} over 1 %, worst {:.3} % (seed {}), {:.1} steps/ray; counting ambiguous and reference-missed pixels, {} and {}",
        worst.0 * 100.0,
        worst.1,
        steps as f64 / rays.max(1) as f64,
        with_ambiguous.0,
        with_ambiguous.1
    );
    Ok(())
}
