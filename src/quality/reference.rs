//! The ground-truth frame: the same tree and shading evaluated in f64, ε a thousandth of a pixel,
//! a large step cap, hits bisected onto the surface, normals from a tiny f64 stencil.

use crate::march::{EpsilonMode, MarchSettings, NormalMode, StepCap};
use crate::render::{Frame, Outputs, Prepared, RenderOptions};
use crate::scene::Scene;

/// The reference's step cap: its rays that reach it are reported as unresolved.
pub const REFERENCE_MAX_STEPS: u32 = 20_000;

/// Reference march settings for a scene's own settings (its distance range is kept).
pub fn reference_settings(s: &MarchSettings) -> MarchSettings {
    MarchSettings {
        max_steps: REFERENCE_MAX_STEPS,
        epsilon: 1e-3,
        epsilon_mode: EpsilonMode::Pixel,
        min_dist: s.min_dist,
        max_dist: s.max_dist,
        omega: 1.0,
        normals: NormalMode::Central,
        normal_epsilon: 1e-6,
        step_cap: StepCap::Best,
        refine: true,
        cone: false,
        bounds: true,
    }
}

/// Renders the reference frame of `scene` (deterministic; parallel on the current pool).
pub fn render_reference(scene: &Scene, opts: &RenderOptions) -> Frame {
    let mut s = scene.clone();
    s.march = reference_settings(&scene.march);
    let mut p = Prepared::<f64>::new(&s);
    p.bisect = 48;
    // Every ray marched on the full tree: the reference shares no culling with the fast path.
    p.cull = false;
    let mut frame = Frame::new(opts.width, opts.height);
    let start = std::time::Instant::now();
    p.render_into(&opts.with_outputs(Outputs::ALL), &mut frame);
    frame.stats.ms = start.elapsed().as_secs_f64() * 1e3;
    frame
}
