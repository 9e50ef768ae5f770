//! The GPU backend (the `gpu` feature): its generated WGSL evaluator against the f64 oracle on
//! every node kind, and its frames against the SIMD backend's for every built-in scene. Where no
//! adapter exists (no Vulkan driver) each test says so and passes; CI installs Mesa's lavapipe.

mod common;

use common::{Rng, catalogue, hit_mismatch, psnr};
use octomarch::{
    BUILTIN_SCENES, Backend, DVec3, Gpu, Outputs, RenderOptions, V3, View, compile, load_scene, render, shared_gpu,
    simplify,
};
use std::sync::MutexGuard;

const POINTS: usize = 10_000;

fn gpu() -> Option<MutexGuard<'static, Gpu>> {
    match shared_gpu() {
        Ok(g) => {
            eprintln!("GPU adapter: {}", g.adapter());
            Some(g)
        }
        Err(e) => {
            eprintln!("skipped: {e}");
            None
        }
    }
}

/// The time a scene's frames are compared at: the article's embeds for the parts, 0 elsewhere.
fn time_of(name: &str) -> f64 {
    match name {
        "part1" => 10.0,
        "part2" => 7.45,
        "part5" => 17.0,
        "part6" => 3.44,
        _ => 0.0,
    }
}

#[test]
fn gpu_evaluator_matches_f64_oracle() {
    let Some(mut gpu) = gpu() else { return };
    let mut rng = Rng::new(7);
    let pts: Vec<DVec3> = (0..POINTS).map(|_| rng.point(3.0)).collect();
    let pts32: Vec<[f32; 3]> = pts.iter().map(|p| p.as_vec3().to_array()).collect();
    for (name, sdf) in catalogue() {
        let tree = simplify(&sdf);
        let oracle = compile::<f64>(&tree);
        let got = gpu.evaluate(&tree, &pts32).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert_eq!(got.len(), POINTS);
        let mut worst = 0.0f64;
        for (p, &g) in pts.iter().zip(&got) {
            // The point as the GPU saw it (rounded to f32), so only the formulas' rounding counts.
            let r = oracle(&V3::splat(p.as_vec3().as_dvec3()));
            // f32 carries ~7 digits: a few roundings of each formula. (WGSL lets a driver's sin
            // and cos be far less precise than lavapipe's; the warps would need more there.)
            let tol = 2e-6 * (1.0 + r.abs());
            let err = (r - g as f64).abs();
            assert!(err <= tol, "{name} at {p:?}: GPU {g}, f64 oracle {r} (tolerance {tol:e})");
            worst = worst.max(err / (1.0 + r.abs()));
        }
        eprintln!("{name}: worst relative error {worst:.2e} over {POINTS} points");
    }
}

#[test]
fn gpu_frames_match_simd_frames() {
    let Some(mut gpu) = gpu() else { return };
    for (name, _, _) in BUILTIN_SCENES {
        let scene = load_scene(name, time_of(name)).expect("built-in scene loads");
        let opts = RenderOptions::new(320, 180).with_outputs(Outputs::ALL);
        let simd = render(&scene, &opts);
        let mut frame = octomarch::Frame::default();
        let times = gpu.render_into(&scene, &opts.with_backend(Backend::Gpu), &mut frame).expect("GPU frame");
        let (mismatch, db) = (hit_mismatch(&simd, &frame), psnr(&simd.rgba, &frame.rgba));
        eprintln!(
            "{name}: hit mismatch {:.4} %, PSNR {db:.1} dB, {:.1} ms ({:.1} ms without read-back)",
            mismatch * 100.0,
            times.total_ms,
            times.dispatch_ms
        );
        assert!(mismatch <= 0.002, "{name}: hit masks differ on {:.3} % of pixels", mismatch * 100.0);
        assert!(db >= 40.0, "{name}: PSNR {db:.1} dB < 40");
    }
}

/// A small scene with every shading effect: shadows, occlusion, fog, two materials.
const EFFECTS: &str = r#"
let ball = sphere(0.6).translate(vec3(0.0, 0.6, 0.0)).material(phong(0.2, vec3(0.8, 0.3, 0.2), 0.5, 16.0));
let floor = plane(vec3(0.0, 1.0, 0.0), 0.0).material(phong(0.2, vec3(0.6, 0.6, 0.6), 0.1, 4.0));
let post = box(vec3(0.15, 0.5, 0.15)).twist(2.0).translate(vec3(-1.0, 0.5, -0.3));
scene(ball | floor | post)
  .camera(vec3(2.5, 2.0, 3.0), vec3(0.0, 0.4, 0.0), 40.0)
  .light(vec3(3.0, 4.0, 2.0), 0.7)
  .light(vec3(-2.0, 3.0, 3.0), 0.4)
  .shadows(12.0)
  .ao(1.0)
  .fog(vec3(0.5, 0.6, 0.7), 0.02)
"#;

#[test]
fn gpu_views_and_outputs_match_simd() {
    let Some(mut gpu) = gpu() else { return };
    let scene = octomarch::run_script(EFFECTS, "effects", 0.0, octomarch::ScriptLimits::default())
        .expect("the effects scene runs");
    for view in [View::Color, View::Normals, View::Shadows, View::Depth, View::Steps] {
        let opts = RenderOptions::new(160, 90).with_view(view).with_outputs(Outputs::ALL);
        let simd = render(&scene, &opts);
        let mut frame = octomarch::Frame::default();
        gpu.render_into(&scene, &opts.with_backend(Backend::Gpu), &mut frame).expect("GPU frame");
        assert_eq!(frame.depth.len(), 160 * 90, "{view:?}: depth asked for");
        assert_eq!(frame.steps.len(), 160 * 90, "{view:?}: steps asked for");
        let (mismatch, db) = (hit_mismatch(&simd, &frame), psnr(&simd.rgba, &frame.rgba));
        eprintln!("{view:?}: hit mismatch {:.4} %, PSNR {db:.1} dB", mismatch * 100.0);
        assert!(mismatch <= 0.002, "{view:?}: hit masks differ on {:.3} %", mismatch * 100.0);
        // The steps view counts steps, and the CPU starts rays where their 8x8 block's cone
        // stopped: the counts differ, the picture is alike.
        let floor = if view == View::Steps { 15.0 } else { 40.0 };
        assert!(db >= floor, "{view:?}: PSNR {db:.1} dB < {floor}");
        // Asked for in BGRA (a window's order), the same frame with red and blue swapped.
        let mut bgra = octomarch::Frame::default();
        let opts = opts.with_backend(Backend::Gpu).with_order(octomarch::ColorOrder::Bgra);
        gpu.render_into(&scene, &opts, &mut bgra).expect("GPU frame");
        let swapped: Vec<u8> = frame.rgba.chunks_exact(4).flat_map(|p| [p[2], p[1], p[0], p[3]]).collect();
        assert!(bgra.order == octomarch::ColorOrder::Bgra && bgra.rgba == swapped, "{view:?}: the BGRA frame");
    }
}

#[test]
fn an_animated_scene_keeps_its_pipeline() {
    let Some(mut gpu) = gpu() else { return };
    let opts = RenderOptions::new(64, 36).with_backend(Backend::Gpu);
    let mut frame = octomarch::Frame::default();
    let first = load_scene("part6", 0.5).expect("built-in scene loads");
    gpu.render_into(&first, &opts, &mut frame).expect("GPU frame");
    let before = gpu.pipelines_compiled();
    let pictures: Vec<Vec<u8>> = [1.0, 2.0, 3.0]
        .iter()
        .map(|&t| {
            let scene = load_scene("part6", t).expect("built-in scene loads");
            let times = gpu.render_into(&scene, &opts, &mut frame).expect("GPU frame");
            assert!(!times.compiled, "t = {t}: the tree kept its shape, so its pipeline stays");
            frame.rgba.clone()
        })
        .collect();
    assert_eq!(gpu.pipelines_compiled(), before);
    assert!(pictures[0] != pictures[1] && pictures[1] != pictures[2], "the numbers moved the picture");
}

#[test]
fn exported_glsl_renders_the_same_picture() {
    let Some(mut gpu) = gpu() else { return };
    let (w, h) = (160, 90);
    for (name, _, _) in BUILTIN_SCENES {
        let t = time_of(name);
        let scene = load_scene(name, t).expect("built-in scene loads");
        let glsl = octomarch::export_glsl(&scene, "test export").expect("exports");
        assert!(glsl.contains("void mainImage(out vec4 fragColor, in vec2 fragCoord)"), "{name}: Shadertoy's entry");
        let pixels = gpu.run_shadertoy(&glsl, w, h, t as f32).unwrap_or_else(|e| panic!("{name}: {e}"));
        let cpu = render(&scene, &RenderOptions::new(w, h));
        let db = psnr(&cpu.rgba, &pixels);
        eprintln!("{name}: exported GLSL against render, PSNR {db:.1} dB");
        assert!(db >= 35.0, "{name}: the exported shader's picture is {db:.1} dB from render's");
    }
}

#[test]
fn exported_wgsl_is_valid() {
    let Some(gpu) = gpu() else { return };
    for name in ["part6", "showcase"] {
        let scene = load_scene(name, 3.44).expect("built-in scene loads");
        let wgsl = octomarch::export_wgsl(&scene, 64, 36, "test export").expect("exports");
        assert!(wgsl.starts_with("// test export"), "the note heads the file");
        assert!(!wgsl.contains("P["), "numbers are written in place");
        gpu.check_wgsl(&wgsl).unwrap_or_else(|e| panic!("{name}: {e}"));
    }
}
