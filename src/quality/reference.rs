//! The ground-truth frame: the same tree and shading evaluated in f64, ε a thousandth of a pixel,
//! a large step cap, hits bisected onto the surface, normals from a tiny f64 stencil. Rays that
//! reach the cap march on, from the start, with three times the steps; those still marching
//! then are reported as unresolved.

use crate::march::{EpsilonMode, MarchSettings, StepCap};
use crate::render::{Frame, Outputs, Prepared, RenderOptions};
use crate::scene::{Scene, Settings};
use crate::shade::{NormalMode, NormalSettings};

/// The reference's first step cap: rays that reach it march again with [`REFERENCE_MAX_STEPS`].
pub const REFERENCE_FIRST_STEPS: u32 = 20_000;
/// The reference's final step cap: its rays that reach it are reported as unresolved.
pub const REFERENCE_MAX_STEPS: u32 = 60_000;

/// Reference settings for a scene's own settings (its distance range is kept): central normals
/// with a step of 1e-6, marching as the module comment says.
pub fn reference_settings(s: &MarchSettings) -> Settings {
    let normals = NormalSettings { mode: NormalMode::Central, epsilon: 1e-6 };
    let march = MarchSettings {
        max_steps: REFERENCE_FIRST_STEPS,
        epsilon: 1e-3,
        epsilon_mode: EpsilonMode::Pixel,
        min_dist: s.min_dist,
        max_dist: s.max_dist,
        omega: 1.0,
        step_cap: StepCap::Best,
        refine: true,
        cone: false,
        bounds: true,
    };
    Settings { march, normals }
}

/// Renders the reference frame of `scene` (deterministic; parallel on the current pool). Where
/// rays reach [`REFERENCE_FIRST_STEPS`], the frame is marched again with [`REFERENCE_MAX_STEPS`]
/// and those pixels are taken from the second pass (the others cost no second pass of their
/// own: the first pass's results stand).
pub fn render_reference(scene: &Scene, opts: &RenderOptions) -> Frame {
    let start = std::time::Instant::now();
    let mut frame = reference_pass(scene, opts, REFERENCE_FIRST_STEPS);
    let unsure = |f: &Frame, i: usize, cap: u32| f.steps.get(i).is_some_and(|&s| s as u32 >= cap);
    let n = frame.depth.len();
    let again: Vec<usize> = (0..n).filter(|&i| unsure(&frame, i, REFERENCE_FIRST_STEPS)).collect();
    if !again.is_empty() {
        let longer = reference_pass(scene, opts, REFERENCE_MAX_STEPS);
        let mut exhausted = 0;
        for i in again {
            frame.rgba[4 * i..4 * i + 4].copy_from_slice(&longer.rgba[4 * i..4 * i + 4]);
            frame.depth[i] = longer.depth[i];
            frame.steps[i] = longer.steps[i];
            exhausted += unsure(&longer, i, REFERENCE_MAX_STEPS) as u64;
        }
        frame.stats.exhausted = exhausted;
    }
    frame.stats.ms = start.elapsed().as_secs_f64() * 1e3;
    frame
}

/// One reference render of `scene` with `max_steps`.
fn reference_pass(scene: &Scene, opts: &RenderOptions, max_steps: u32) -> Frame {
    let mut s = scene.clone();
    let mut settings = reference_settings(&scene.march);
    settings.march.max_steps = max_steps;
    s.set_settings(settings);
    let mut p = Prepared::<f64>::new(&s);
    p.bisect = 48;
    // Soft shadows as the minimum over the continuous ray: what the fast estimate approximates.
    p.dense_shadows = true;
    // Every ray marched on the full tree: the reference shares no culling with the fast path.
    p.cull = false;
    let mut frame = Frame::new(opts.width, opts.height);
    p.render_into(&opts.with_outputs(Outputs::ALL), &mut frame);
    frame
}
