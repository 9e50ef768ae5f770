//! The fuzzed properties, each a function of raw bytes that panics on a violation. The `fuzz/`
//! targets call them with libFuzzer's inputs; `tests/fuzz_properties.rs` calls them with
//! proptest's, so `cargo test` checks the same properties deterministically.

use super::{arbitrary_invalid, arbitrary_tree, float, vec};
use crate::Camera;
use crate::compile::compile;
use crate::lanes::{Real, V3, Vec3x8, f32x8};
use crate::march::{EpsilonMode, StepCap};
use crate::render::{Backend, Frame, Outputs, Prepared, RenderOptions, render};
use crate::scene::{Scene, ScriptLimits, run_script};
use crate::sdf::simplify;
use crate::shade::NormalMode;
use arbitrary::Unstructured;
use glam::DVec3;

/// Tolerance of the geometric checks in f64.
pub const TOL: f64 = 1e-9;

/// An arbitrary valid tree at arbitrary finite points gives finite distances (f32 and f64), and
/// builders accept exactly the valid parameters.
pub fn eval_finite(data: &[u8]) {
    let mut u = Unstructured::new(data);
    if let Ok((rejected, invalid)) = arbitrary_invalid(&mut u) {
        assert_eq!(rejected, invalid, "a builder accepted an invalid parameter or rejected a valid one");
    }
    let Ok(tree) = arbitrary_tree(&mut u) else { return };
    let tree = simplify(&tree);
    let (f32_eval, f64_eval) = (compile::<f32>(&tree), compile::<f64>(&tree));
    for _ in 0..16 {
        let Ok(p) = u.arbitrary::<[f32; 3]>() else { break };
        if !p.iter().all(|c| c.is_finite()) {
            continue;
        }
        let d32 = f32_eval(&V3::new(p[0], p[1], p[2]));
        let d64 = f64_eval(&V3::new(p[0] as f64, p[1] as f64, p[2] as f64));
        assert!(d32.is_finite(), "f32 distance {d32} at {p:?} for {tree:?}");
        assert!(d64.is_finite(), "f64 distance {d64} at {p:?} for {tree:?}");
    }
}

/// For d = f(p) > 0 no sampled point of the ball of radius d is inside, and |f(p) − f(q)| ≤
/// L·|p − q| for the declared L.
pub fn no_overestimate(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(tree) = arbitrary_tree(&mut u) else { return };
    let l = tree.lipschitz();
    let f = compile::<f64>(&simplify(&tree));
    let eval = |p: DVec3| f(&V3::new(p.x, p.y, p.z));
    for _ in 0..8 {
        let Ok(p) = vec(&mut u, -4.0, 4.0) else { break };
        let d = eval(p);
        for _ in 0..8 {
            let (Ok(dir), Ok(frac)) = (vec(&mut u, -1.0, 1.0), float(&mut u, 0.0, 0.999)) else { break };
            let dir = dir.normalize_or(DVec3::X);
            if d > 0.0 {
                let q = p + dir * (d * frac);
                let fq = eval(q);
                assert!(fq > -TOL * (1.0 + d), "overestimate: f({p:?}) = {d}, f({q:?}) = {fq}, tree {tree:?}");
            }
            if !l.is_finite() {
                continue;
            }
            let q = p + dir * float(&mut u, 0.0, 2.0).unwrap_or(0.5);
            let (fq, dist) = (eval(q), (q - p).length());
            assert!(
                (d - fq).abs() <= l * dist * (1.0 + TOL) + TOL,
                "Lipschitz {l} broken: |{d} - {fq}| > {dist}, p {p:?} q {q:?}, tree {tree:?}"
            );
        }
    }
}

/// The packet closure equals the scalar closure lane by lane; NaN and infinite lanes never
/// disturb the other lanes.
pub fn simd_matches_scalar(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(tree) = arbitrary_tree(&mut u) else { return };
    let tree = simplify(&tree);
    let (scalar, packet) = (compile::<f32>(&tree), compile::<f32x8>(&tree));
    let specials = [f64::NAN, f64::INFINITY, f64::NEG_INFINITY, 1e30, -1e30, 0.0];
    let mut lanes = [DVec3::ZERO; 8];
    let mut special = [false; 8];
    for i in 0..8 {
        lanes[i] = vec(&mut u, -4.0, 4.0).unwrap_or(DVec3::ZERO);
        if u.ratio(1u8, 6u8).unwrap_or(false) {
            lanes[i].x = specials[u.int_in_range(0..=5usize).unwrap_or(0)];
            special[i] = true;
        }
    }
    let d = packet(&Vec3x8::from_lanes(|i| lanes[i]));
    for i in (0..8).filter(|&i| !special[i]) {
        let p = lanes[i];
        let want = scalar(&V3::new(p.x as f32, p.y as f32, p.z as f32)) as f64;
        let got = d.lane(i);
        // SIMD sin/cos are approximations; everything else is the same f32 arithmetic.
        assert!(
            (got - want).abs() <= 1e-4 * (1.0 + want.abs()),
            "lane {i} at {p:?}: simd {got}, scalar {want}, tree {tree:?}"
        );
    }
}

/// Limits for fuzzed scripts: tighter than the CLI's so each run stays short.
pub fn fuzz_limits() -> ScriptLimits {
    ScriptLimits { max_operations: 200_000, max_nodes: 2_000, ..ScriptLimits::default() }
}

/// Arbitrary bytes as a script give a scene within the limits or a one-line located error.
pub fn scene_script(data: &[u8]) {
    let source = String::from_utf8_lossy(data);
    let limits = fuzz_limits();
    match run_script(&source, "fuzz.rhai", 1.0, limits) {
        Ok(scene) => {
            assert!(scene.sdf.node_count() <= limits.max_nodes);
            assert!(scene.settings().validate().is_ok());
        }
        Err(e) => {
            let text = e.to_string();
            assert!(!text.contains('\n'), "multi-line error: {text:?}");
            assert!(text.starts_with("fuzz.rhai"), "error without location: {text:?}");
        }
    }
}

/// Arbitrary cameras, settings and trees give step counts within the cap, no NaN colour or depth.
pub fn march_packet(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(tree) = arbitrary_tree(&mut u) else { return };
    let mut scene = Scene::new(tree);
    let (Ok(eye), Ok(target), Ok(fov)) =
        (vec(&mut u, -10.0, 10.0), vec(&mut u, -10.0, 10.0), float(&mut u, 1.0, 170.0))
    else {
        return;
    };
    if (eye - target).length() < 1e-6 {
        return;
    }
    scene.camera = Camera::look_at(eye, target, fov);
    let m = &mut scene.march;
    m.max_steps = u.int_in_range(1..=600u32).unwrap_or(64);
    m.epsilon_mode = if u.arbitrary().unwrap_or(false) { EpsilonMode::Pixel } else { EpsilonMode::Absolute };
    m.epsilon = float(&mut u, 1e-6, 2.0).unwrap_or(1e-3);
    m.omega = float(&mut u, 1.0, 1.99).unwrap_or(1.0);
    m.step_cap = if u.arbitrary().unwrap_or(false) { StepCap::Best } else { StepCap::Miss };
    m.refine = u.arbitrary().unwrap_or(false);
    m.cone = u.arbitrary().unwrap_or(true);
    m.bounds = u.arbitrary().unwrap_or(true);
    m.max_dist = float(&mut u, 1.0, 500.0).unwrap_or(100.0);
    scene.normals.mode = if u.arbitrary().unwrap_or(false) { NormalMode::Tetra } else { NormalMode::Central };
    scene.lighting.shadows = u.arbitrary::<bool>().unwrap_or(false).then_some(8.0);
    scene.lighting.ao = u.arbitrary::<bool>().unwrap_or(false).then_some(1.0);
    assert!(m.validate().is_ok());
    let max_steps = m.max_steps;
    let check = |frame: &Frame, how: &str| {
        assert_eq!(frame.stats.nan_pixels, 0, "NaN colour ({how})");
        assert!(frame.steps.iter().all(|&s| s as u32 <= max_steps), "steps beyond the cap ({how})");
        assert!(frame.depth.iter().all(|d| !d.is_nan()), "NaN depth ({how})");
    };
    let opts = RenderOptions::new(12, 6).with_backend(Backend::Scalar).with_outputs(Outputs::ALL);
    check(&render(&scene, &opts), "scalar");
    // Both ways of marching a SIMD tile, whichever the tree's size would pick.
    let mut simd = Prepared::<f32x8>::new(&scene);
    for stream in [false, true] {
        simd.stream = stream;
        let mut frame = Frame::new(12, 6);
        simd.render_into(&opts, &mut frame);
        check(&frame, if stream { "simd stream" } else { "simd packets" });
    }
}
