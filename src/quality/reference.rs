//! The ground-truth frame: the same tree and shading evaluated in f64, ε a thousandth of a pixel,
//! a large step cap, hits bisected onto the surface, normals from a tiny f64 stencil. Rays that
//! reach the cap march on, from the start, with three times the steps; those still marching
//! then are reported as unresolved.

use crate::lanes::{Real, V3};
use crate::march::{EpsilonMode, MarchSettings, StepCap};
use crate::render::{Frame, Outputs, Prepared, RenderOptions};
use crate::scene::{Scene, Settings};
use crate::shade::{NormalMode, NormalSettings};
use glam::DVec3;
use rayon::prelude::*;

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
    frame.reorder(opts.order);
    frame.stats.ms = start.elapsed().as_secs_f64() * 1e3;
    frame
}

/// How far, in pixels, a pixel's ray is turned to find where the reference cannot decide: its own
/// hit threshold, a thousandth of a pixel.
pub const AMBIGUITY_TURN: f64 = 1e-3;

/// Of the pixels `asked`, those whose reference outcome (hit or miss) changes when the pixel's ray
/// is turned by [`AMBIGUITY_TURN`] of a pixel left, right, up or down: a ray that passes a rim
/// closer than that, or crosses a sheet edge-on by less than that, is decided below the
/// reference's own resolution, and its answer there is not ground truth. Four one-ray reference
/// marches a pixel, so callers ask only for pixels where it matters (see
/// [`compare_resolved`](super::compare_resolved)).
///
/// The surface is not moved instead (the tree plus or minus a thousandth of the footprint): in
/// bound units that is not a geometric distance. Under a loose bound it erases sheets far thicker
/// than that, and it erases a thin sheet seen face-on, which every nearby ray crosses; the
/// random-scene fuzz target found both excused that way (a sheet 2e-4 thick under two bends, 17 %
/// of the frame).
pub fn ambiguous_pixels(scene: &Scene, opts: &RenderOptions, reference: &Frame, asked: &[usize]) -> Vec<usize> {
    let rays = scene.camera.rays(opts.width, opts.height);
    let (side, up, _) = scene.camera.basis();
    let turn = (AMBIGUITY_TURN * rays.pixel_angle).tan();
    let width = opts.width as usize;
    let one_ray = one_ray_scene(scene, rays.pixel_angle);
    let flips: Vec<bool> = asked
        .par_iter()
        .map_init(
            || reference_prepared(&one_ray),
            |p, &i| {
                let dir = rays.dir((i % width) as f64, (i / width) as f64);
                let hit = reference.is_hit(i);
                [side, -side, up, -up].iter().any(|&a| reference_ray_hits(p, &one_ray, dir + a * turn) != hit)
            },
        )
        .collect();
    asked.iter().zip(flips).filter(|(_, f)| *f).map(|(&i, _)| i).collect()
}

/// `scene` set up for one-ray reference renders ([`reference_ray_hits`]): the reference's settings
/// at its final step cap (a ray under the first cap ends as it does in the first pass), and a
/// field of view that gives the single pixel the footprint `pixel_angle`, so ε is the frame's.
fn one_ray_scene(scene: &Scene, pixel_angle: f64) -> Scene {
    let mut s = reference_scene(scene, REFERENCE_MAX_STEPS);
    s.camera.fov_y = (2.0 * (0.5 * pixel_angle).atan()).to_degrees();
    s
}

/// Whether the reference's ray from `scene`'s eye along `dir` hits (`p` prepared from `scene`;
/// only its camera is changed).
fn reference_ray_hits(p: &mut Prepared<f64>, scene: &Scene, dir: DVec3) -> bool {
    let mut s = scene.clone();
    s.camera.target = s.camera.eye + dir;
    p.update(&s);
    let mut frame = Frame::new(1, 1);
    p.render_into(&RenderOptions::new(1, 1).with_outputs(Outputs::ALL), &mut frame);
    frame.is_hit(0)
}

/// How far around a hit, in f32 spacings of its distance along the ray, [`confirmed_hits`]
/// looks for the inside.
pub const CONFIRM_SPAN: i32 = 64;

/// Of the pixels `asked`, those where `test` hits and the f64 tree is inside (negative) at some
/// point of the pixel's ray within [`CONFIRM_SPAN`] f32 spacings of the hit: a surface the ray
/// really crosses, even where the reference's probes stepped over it (a pocket shorter than their
/// reach, far out under warps). A hit that f32 rounding alone makes is not confirmed.
pub fn confirmed_hits(scene: &Scene, opts: &RenderOptions, test: &Frame, asked: &[usize]) -> Vec<usize> {
    let hits: Vec<usize> = asked.iter().copied().filter(|&i| test.is_hit(i)).collect();
    let inside = inside_near::<f64>(scene, opts, &test.depth, &hits);
    hits.into_iter().zip(inside).filter_map(|(i, inside)| inside.then_some(i)).collect()
}

/// Of the pixels `asked`, those where `reference` hits and `test` does not, and the f32 tree is
/// inside (negative) nowhere on the pixel's ray, evaluated in f32 as the fast path does, within
/// [`CONFIRM_SPAN`] f32 spacings of the reference's hit: a crossing finer than f32 can show (a
/// sheet under warps entered by 1e-8 where f32 rounds the distance by 1e-7), which no march in
/// f32 can find. Such a pixel is decided below the fast path's precision, not by its march.
pub fn below_f32(scene: &Scene, opts: &RenderOptions, test: &Frame, reference: &Frame, asked: &[usize]) -> Vec<usize> {
    let missed: Vec<usize> = asked.iter().copied().filter(|&i| reference.is_hit(i) && !test.is_hit(i)).collect();
    let shows_inside = inside_near::<f32>(scene, opts, &reference.depth, &missed);
    missed.into_iter().zip(shows_inside).filter_map(|(i, inside)| (!inside).then_some(i)).collect()
}

/// For each of `pixels`, whether the tree evaluated in `T` as a frame in `T` evaluates it (from
/// the eye, direction and distance in `T`, in the tree's frame) is inside (negative) at some point of
/// the pixel's ray within [`CONFIRM_SPAN`] f32 spacings of `depth` there.
fn inside_near<T: Real>(scene: &Scene, opts: &RenderOptions, depth: &[f32], pixels: &[usize]) -> Vec<bool> {
    if pixels.is_empty() {
        return Vec::new();
    }
    let p = Prepared::<T>::new(scene);
    let rays = p.rays(opts.width, opts.height);
    let width = opts.width as usize;
    let eye = V3::<T>::splat(rays.eye);
    let inside = |i: usize| {
        let dir = V3::<T>::splat(rays.dir((i % width) as f64, (i / width) as f64));
        let t = T::splat(depth[i] as f64);
        // Whole spacings of an f32: exact in both lane types, so `t` plus one rounds once.
        let spacing = (depth[i].next_up() - depth[i]) as f64;
        (-CONFIRM_SPAN..=CONFIRM_SPAN)
            .any(|k| T::any((p.dist)(&(eye + dir * (t + T::splat(k as f64 * spacing)))).lt(T::zero())))
    };
    pixels.iter().map(|&i| inside(i)).collect()
}

/// One reference render of `scene` with `max_steps`.
fn reference_pass(scene: &Scene, opts: &RenderOptions, max_steps: u32) -> Frame {
    let mut p = reference_prepared(&reference_scene(scene, max_steps));
    // Soft shadows as the minimum over the continuous ray: what the fast estimate approximates.
    p.dense_shadows = true;
    let mut frame = Frame::new(opts.width, opts.height);
    p.render_into(&opts.with_outputs(Outputs::ALL), &mut frame);
    frame
}

/// `scene` with the reference's settings and `max_steps`.
fn reference_scene(scene: &Scene, max_steps: u32) -> Scene {
    let mut s = scene.clone();
    let mut settings = reference_settings(&scene.march);
    settings.march.max_steps = max_steps;
    s.set_settings(settings);
    s
}

/// The reference's compiled tree for a [`reference_scene`]: hits bisected, and every ray marched
/// on the full tree (the reference shares no culling with the fast path).
fn reference_prepared(scene: &Scene) -> Prepared<f64> {
    let mut p = Prepared::<f64>::new(scene);
    p.bisect = 48;
    p.cull = false;
    // The reference's rules stay the plain ones: its outcome does not move with the fast path's.
    p.slopes = false;
    p
}
