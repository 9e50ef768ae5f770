//! Run time against error: render a scene under a grid of march settings, time each (median of
//! several SIMD renders on the current pool), measure its error against the reference, and mark
//! the Pareto front (no other setting is faster *and* at least as accurate).

use super::metrics::{ErrorReport, compare};
use super::reference::render_reference;
use crate::lanes::SimdLanes;
use crate::march::{EpsilonMode, MarchSettings, StepCap};
use crate::render::{Frame, Outputs, Prepared, RenderOptions};
use crate::scene::{Scene, Settings};
use crate::shade::{NormalMode, NormalSettings};
use std::time::Instant;

/// One setting's cost and error.
#[derive(Clone, Debug)]
pub struct ParetoPoint {
    /// The march and normal settings.
    pub settings: Settings,
    /// Median SIMD render time, ms.
    pub ms: f64,
    /// Mean steps per ray.
    pub steps_per_ray: f64,
    /// Error against the reference.
    pub error: ErrorReport,
    /// On the Pareto front of (ms ↓, PSNR ↑, hit mismatch ↓).
    pub on_front: bool,
}

/// The sweep: ε on an absolute and a pixel ladder, ω ∈ {1, 1.2, 1.4, 1.6}, three step caps (64,
/// 255 and the default's), both normal stencils, the article's cap rule against
/// best-candidate-plus-refinement, and the skipping: none (the article's loop), bounds, bounds
/// and cone pre-pass. The distance range stays the scene's.
pub fn settings_grid(base: &Settings) -> Vec<Settings> {
    let mut eps: Vec<(EpsilonMode, f64)> = [1e-3, 1e-4, 1e-5].iter().map(|&e| (EpsilonMode::Absolute, e)).collect();
    eps.extend([0.1, 0.03, 0.01, 0.003].iter().map(|&e| (EpsilonMode::Pixel, e)));
    let mut grid = Vec::new();
    for &(epsilon_mode, epsilon) in &eps {
        for omega in [1.0, 1.2, 1.4, 1.6] {
            for max_steps in [64, 255, MarchSettings::default().max_steps] {
                for mode in [NormalMode::Central, NormalMode::Tetra] {
                    for (step_cap, refine) in [(StepCap::Miss, false), (StepCap::Best, true)] {
                        for (bounds, cone) in [(false, false), (true, false), (true, true)] {
                            let march = MarchSettings {
                                max_steps,
                                epsilon,
                                epsilon_mode,
                                omega,
                                step_cap,
                                refine,
                                bounds,
                                cone,
                                ..base.march
                            };
                            grid.push(Settings { march, normals: NormalSettings { mode, ..base.normals } });
                        }
                    }
                }
            }
        }
    }
    grid
}

/// Renders the reference once, then every setting of `grid`; `progress(done, total)` is called
/// after each. Returns the points (front marked) and the reference's render time in ms.
pub fn sweep(
    scene: &Scene,
    opts: &RenderOptions,
    grid: &[Settings],
    repeats: usize,
    mut progress: impl FnMut(usize, usize),
) -> (Vec<ParetoPoint>, f64) {
    let reference = render_reference(scene, opts);
    let mut frame = Frame::new(opts.width, opts.height);
    let mut points = Vec::with_capacity(grid.len());
    for (i, settings) in grid.iter().enumerate() {
        let mut s = scene.clone();
        s.set_settings(*settings);
        let p = Prepared::<SimdLanes>::new(&s);
        let timed = opts.with_outputs(Outputs::COLOR);
        p.render_into(&timed, &mut frame);
        let mut times: Vec<f64> = (0..repeats.max(1))
            .map(|_| {
                let start = Instant::now();
                p.render_into(&timed, &mut frame);
                start.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        times.sort_by(f64::total_cmp);
        p.render_into(&opts.with_outputs(Outputs::ALL), &mut frame);
        points.push(ParetoPoint {
            settings: *settings,
            ms: times[times.len() / 2],
            steps_per_ray: frame.stats.steps_per_ray(),
            error: compare(&frame, &reference),
            on_front: false,
        });
        progress(i + 1, grid.len());
    }
    pareto_front(&mut points);
    (points, reference.stats.ms)
}

/// Marks the points no other point dominates in (ms ↓, PSNR ↑, hit mismatch ↓).
pub fn pareto_front(points: &mut [ParetoPoint]) {
    let key = |p: &ParetoPoint| (p.ms, p.error.psnr_db.min(1e9), p.error.hit_mismatch);
    let keys: Vec<_> = points.iter().map(key).collect();
    for (i, p) in points.iter_mut().enumerate() {
        let (ms, db, mm) = keys[i];
        p.on_front = !keys
            .iter()
            .enumerate()
            .any(|(j, &(m2, d2, h2))| j != i && m2 <= ms && d2 >= db && h2 <= mm && (m2 < ms || d2 > db || h2 < mm));
    }
}
