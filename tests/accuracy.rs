//! Accuracy against the f64 reference renderer: the article's six parts under octomarch's
//! default settings, and the reference itself being what it claims.

mod common;

use octomarch::{Outputs, RenderOptions, Settings, compare, load_scene, render, render_reference};

const PARTS: [(&str, f64); 6] =
    [("part1", 10.0), ("part2", 7.45), ("part3", 0.0), ("part4", 0.0), ("part5", 17.0), ("part6", 3.44)];

#[test]
fn six_parts_with_default_settings_match_the_reference() {
    let opts = RenderOptions::new(640, 360).with_outputs(Outputs::ALL);
    for (name, t) in PARTS {
        let mut scene = load_scene(name, t).unwrap();
        scene.set_settings(Settings::default().with_range_of(&scene.march));
        let reference = render_reference(&scene, &opts);
        let frame = render(&scene, &opts);
        let e = compare(&frame, &reference);
        eprintln!(
            "{name}: mismatch {:.4} %, PSNR {:.1} dB, depth rel RMSE {:.2e}",
            e.hit_mismatch * 100.0,
            e.psnr_db,
            e.depth_rel_rmse
        );
        assert!(e.hit_mismatch <= 0.001, "{name}: hit mismatch {:.4} %", e.hit_mismatch * 100.0);
        assert!(e.psnr_db >= 45.0, "{name}: PSNR {:.1} dB", e.psnr_db);
        assert_eq!(frame.stats.nan_pixels, 0);
    }
}

#[test]
fn the_article_settings_match_the_reference_too() {
    let opts = RenderOptions::new(320, 180).with_outputs(Outputs::ALL);
    for (name, t) in PARTS {
        let scene = load_scene(name, t).unwrap();
        let e = compare(&render(&scene, &opts), &render_reference(&scene, &opts));
        assert!(e.hit_mismatch <= 0.002 && e.psnr_db >= 40.0, "{name}: {e:?}");
    }
}

/// The reference is deterministic and its hits sit on the surface (bisection).
#[test]
fn reference_is_deterministic_and_on_the_surface() {
    let scene = load_scene("part4", 0.0).unwrap();
    let opts = RenderOptions::new(160, 90).with_outputs(Outputs::ALL);
    let (a, b) = (render_reference(&scene, &opts), render_reference(&scene, &opts));
    assert_eq!(a.rgba, b.rgba);
    assert_eq!(a.depth, b.depth);
    let f = octomarch::compile::<f64>(&scene.sdf);
    let rays = scene.camera.rays(160, 90);
    let mut off = Vec::new();
    for y in 0..90 {
        for x in 0..160 {
            let i = y * 160 + x;
            if a.is_hit(i) {
                let t = a.depth[i] as f64;
                let p = rays.eye + rays.dir(x as f64, y as f64) * t;
                off.push(f(&octomarch::V3::new(p.x, p.y, p.z)).abs() / t);
            }
        }
    }
    assert!(off.len() > 500);
    off.sort_by(f64::total_cmp);
    // Bisected hits sit on the surface up to the f32 rounding of the stored depth; grazing rays
    // kept as best candidates lie within a pixel's footprint (the angle one pixel subtends).
    let median = off[off.len() / 2];
    let p99 = off[off.len() * 99 / 100];
    assert!(median < 1e-6, "median distance/t {median}");
    assert!(p99 < 1e-4 && off[off.len() - 1] < rays.pixel_angle, "p99 {p99}, max {}", off[off.len() - 1]);
}
