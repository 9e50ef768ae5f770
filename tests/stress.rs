//! The numerical stress suite (`scenes/stress/*.rhai`): every scene renders with no NaN pixel and
//! no panic, within an error bound against the f64 reference that each case states.

mod common;

use octomarch::{Outputs, RenderOptions, compare, load_scene, render, render_reference};

/// (scene, largest hit mismatch, smallest PSNR in dB, why the bound is what it is)
const CASES: &[(&str, f64, f64, &str)] = &[
    ("far_from_origin", 0.0005, 50.0, "camera-relative evaluation keeps f32 precision 1e5 units out"),
    ("grazing_floor", 0.0005, 70.0, "horizon rays at the step cap close in on the floor by secant and bisection"),
    ("inside_solid", 0.0, 60.0, "every ray starts inside and hits at t = 0"),
    ("planet", 0.0005, 50.0, "the horizon row again, converged the same way"),
    ("stretched", 0.0005, 55.0, "the 1000:1 bound is loose but safe"),
    ("thin_shell", 0.0005, 42.0, "the rim is 1/1000 thick"),
    ("tiny_blends", 0.0005, 48.0, "k = 1e-6 blends behave like plain CSG"),
    ("tiny_far_sphere", 0.0005, 60.0, "a few pixels across"),
    ("twist_bend", 0.0005, 50.0, "local Lipschitz correction of the warps, raised to the distance to their rings"),
    ("union400", 0.0005, 48.0, "the hierarchy skips far children exactly"),
    // The min-factor bound of a 1000:1 scale is below ε within ~1000 ε of the disc's rim (a ring
    // of phantom pixels, 1.36 %, before scaled spheres became ellipsoids with cylinder bounds).
    ("disc_needle", 0.0005, 55.0, "scaled spheres are ellipsoids, bounded within their thickness at the rim"),
];

/// Issue regression: nested twists and a bend under smooth blends, default settings. Background
/// rays used to crawl to the step cap and come back as hits (82.6 % mismatch, 11.9 dB, 424 steps
/// a ray); with the far-field bound of warps and the cap's hit rule they cost a few steps.
#[test]
fn warped_blends_neither_crawl_nor_turn_capped_rays_into_hits() {
    let opts = RenderOptions::new(320, 180).with_outputs(Outputs::ALL);
    let path = format!("{}/tests/scenes/capped_warps.rhai", env!("CARGO_MANIFEST_DIR"));
    let scene = load_scene(&path, 0.0).unwrap();
    let frame = render(&scene, &opts);
    let e = compare(&frame, &render_reference(&scene, &opts));
    let steps = frame.stats.steps_per_ray();
    eprintln!("capped_warps: mismatch {:.4} %, {:.1} dB, {steps:.1} steps a ray", e.hit_mismatch * 100.0, e.psnr_db);
    assert!(e.hit_mismatch <= 0.001, "hit mismatch {:.4} %", e.hit_mismatch * 100.0);
    assert!(e.psnr_db >= 40.0, "PSNR {:.1} dB", e.psnr_db);
    assert!(steps <= 64.0, "{steps:.1} steps a ray");
}

#[test]
fn every_stress_scene_renders_cleanly_within_its_bound() {
    let opts = RenderOptions::new(320, 180).with_outputs(Outputs::ALL);
    for &(name, max_mismatch, min_psnr, why) in CASES {
        let path = format!("{}/scenes/stress/{name}.rhai", env!("CARGO_MANIFEST_DIR"));
        let scene = load_scene(&path, 0.0).unwrap_or_else(|e| panic!("{name}: {e}"));
        let frame = render(&scene, &opts);
        let reference = render_reference(&scene, &opts);
        let e = compare(&frame, &reference);
        eprintln!("{name}: mismatch {:.4} %, PSNR {:.1} dB ({why})", e.hit_mismatch * 100.0, e.psnr_db);
        assert_eq!(frame.stats.nan_pixels, 0, "{name}: NaN pixels");
        assert_eq!(reference.stats.nan_pixels, 0, "{name}: NaN pixels in the reference");
        assert!(frame.stats.hits > 0, "{name}: nothing in view");
        assert!(
            e.hit_mismatch <= max_mismatch,
            "{name}: mismatch {:.4} % > {:.4} %",
            e.hit_mismatch * 100.0,
            max_mismatch * 100.0
        );
        assert!(e.psnr_db >= min_psnr, "{name}: PSNR {:.1} dB < {min_psnr}", e.psnr_db);
    }
}

/// A camera inside a solid sees it at depth 0, from the fast path and the reference alike: the
/// hit is where the rays start, not the solid's surface behind the camera (session 13's step
/// back from inside put it there, at depth −3).
#[test]
fn a_camera_inside_a_solid_sees_it_at_depth_zero() {
    let path = format!("{}/scenes/stress/inside_solid.rhai", env!("CARGO_MANIFEST_DIR"));
    let scene = load_scene(&path, 0.0).unwrap();
    let opts = RenderOptions::new(64, 36).with_outputs(Outputs::ALL);
    for (how, frame) in [("fast path", render(&scene, &opts)), ("reference", render_reference(&scene, &opts))] {
        assert_eq!(frame.stats.hits, 64 * 36, "{how}: every ray hits");
        let (lo, hi) =
            frame.depth.iter().fold((f32::INFINITY, f32::NEG_INFINITY), |(lo, hi), &d| (lo.min(d), hi.max(d)));
        assert!(lo == 0.0 && hi == 0.0, "{how}: depths from {lo} to {hi}");
    }
}

/// The same nut and camera at the origin and 1e5 units away give the same picture.
#[test]
fn far_scene_looks_like_the_same_scene_at_the_origin() {
    let path = format!("{}/scenes/stress/far_from_origin.rhai", env!("CARGO_MANIFEST_DIR"));
    let far_src = std::fs::read_to_string(&path).unwrap();
    let near_src = far_src.replace("vec3(100000.0, 0.0, 100000.0)", "vec3(0.0, 0.0, 0.0)");
    assert_ne!(far_src, near_src);
    let limits = octomarch::ScriptLimits::default();
    let far = octomarch::run_script(&far_src, "far", 0.0, limits).unwrap();
    let near = octomarch::run_script(&near_src, "near", 0.0, limits).unwrap();
    let opts = RenderOptions::new(320, 180).with_outputs(Outputs::ALL);
    let (a, b) = (render(&far, &opts), render(&near, &opts));
    let db = common::psnr(&a.rgba, &b.rgba);
    assert!(db >= 40.0, "far vs near: {db:.1} dB");
    assert!(common::hit_mismatch(&a, &b) <= 0.001);
}
