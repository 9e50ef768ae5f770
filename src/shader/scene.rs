//! A scene as shader code: its tree (see `tree.rs`), then its settings, lights and materials as
//! constants and accessor functions in front of `frame.wgsl`. What changes the code is structure
//! (the tree's shape, which settings are on, how many lights and materials, the view); what
//! changes each frame (camera, numbers of the tree, lights, colours) is numbers.

use super::numbers::{Numbers, literal};
use super::tree::TreeCode;
use crate::march::{
    AIM_PAST, AIM_RATE, CAP_HIT_FACTOR, CONVERGED, EARLY_PROBE, FINE_SLOPE, FINE_STEP, LOOKS_PER_PROBE_REACH,
    MORE_LOOKS, NARROW, OMEGA_MARGIN, OMEGA_MAX, PROBE, PROBE_MAX, StepCap, TIGHT_STRETCH,
};
use crate::render::View;
use crate::scene::Scene;
use crate::sdf::{Material, Sdf, relocate, simplify};
use crate::shade::{GRAZING_NORMAL, NormalMode};
use glam::DVec3;
use std::fmt::Write;

/// The prelude of formulas, then the frame's march and shading.
pub(crate) const PRELUDE: &str = include_str!("prelude.wgsl");
pub(crate) const FRAME: &str = include_str!("frame.wgsl");

/// Parameter-buffer slots ahead of the rest: the frame's width and height, and a zero that loops
/// start from (see `loop_start` in `frame.wgsl`).
pub(crate) const SIZE_SLOTS: usize = 3;

/// Where the numbers go, and what `loop_start()` reads: a zero the shader compiler cannot see.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub(crate) enum Target {
    /// The GPU backend: numbers in the buffer, the zero in its slot 2.
    Buffer,
    /// Exported WGSL: numbers in place (and the zero a literal: its loops may be unrolled).
    Wgsl,
    /// Exported GLSL for Shadertoy: numbers in place, the zero `min(iFrame, 0)`.
    Glsl,
}

/// Generated code for a scene and the numbers it reads.
pub(crate) struct SceneCode {
    /// Constants, accessors, lights, materials and the tree's functions.
    pub code: String,
    /// The parameter buffer (empty when numbers are written in place).
    pub numbers: Numbers,
}

/// Largest tree the shader generator takes: each node is a function, and shader compilers inline
/// them all.
pub const MAX_SHADER_NODES: usize = 20_000;

/// The code of `scene` seen in `view`, for `target`.
pub(crate) fn scene_code(scene: &Scene, view: View, target: Target) -> Result<SceneCode, String> {
    let mut numbers = if target == Target::Buffer { Numbers::buffer() } else { Numbers::inline() };
    let zero = match target {
        Target::Buffer => {
            for _ in 0..SIZE_SLOTS {
                numbers.num(0.0);
            }
            "u32(P[0].z)"
        }
        Target::Wgsl => "0u",
        Target::Glsl => "u32(min(iFrame, 0))",
    };
    let origin = scene.camera.eye;
    let tree = relocate(&simplify(&scene.sdf), -origin);
    if tree.node_count() > MAX_SHADER_NODES {
        return Err(format!(
            "the tree has {} nodes after simplification; the shader generator takes at most {MAX_SHADER_NODES}",
            tree.node_count()
        ));
    }
    let mut tree_code = TreeCode::new(&mut numbers);
    tree_code.distance(&tree);
    let materials = tree_code.material_lookup(&tree, &scene.default_material);
    let tree_functions = tree_code.into_code();
    let needs_normals = materials.iter().any(|m| m.needs_normal());
    let mut code = format!("fn loop_start() -> u32 {{\n    return {zero};\n}}\n\n");
    code.push_str(&settings(scene, view, &tree, needs_normals, &mut numbers));
    code.push_str(&material_table(&materials, &mut numbers));
    code.push_str(&tree_functions);
    Ok(SceneCode { code, numbers })
}

/// Constants and accessors for the march, camera, lighting and view.
fn settings(scene: &Scene, view: View, tree: &Sdf, needs_normals: bool, n: &mut Numbers) -> String {
    let m = &scene.march;
    let l = &scene.lighting;
    let mut s = String::new();
    let fog = l.fog.filter(|_| view == View::Color);
    let needs_normals = matches!(view, View::Normals | View::Shadows) || (view == View::Color && needs_normals);
    let consts: [(&str, &str, String); 14] = [
        ("OVER_RELAX", "bool", (m.omega > 1.0).to_string()),
        ("SLOPES", "bool", (!tree.has_warp()).to_string()),
        ("AIM_DIPS", "bool", (!tree.has_warp() && tree.stretch() <= TIGHT_STRETCH).to_string()),
        ("CAP_BEST", "bool", (m.step_cap == StepCap::Best).to_string()),
        ("REFINE", "bool", m.refine.to_string()),
        ("GRAZING_CHECK", "u32", format!("{}u", m.grazing_check())),
        ("NORMALS_TETRA", "bool", (scene.normals.mode == NormalMode::Tetra).to_string()),
        ("NEEDS_NORMALS", "bool", needs_normals.to_string()),
        ("SHADOWS", "bool", l.shadows.is_some().to_string()),
        ("AO", "bool", l.ao.is_some().to_string()),
        ("FOG", "bool", fog.is_some().to_string()),
        ("CLIP", "bool", m.bounds.to_string()),
        ("VIEW", "u32", format!("{}u", view_index(view))),
        ("N_LIGHTS", "u32", format!("{}u", l.lights.len())),
    ];
    for (name, ty, value) in consts {
        let _ = writeln!(s, "const {name}: {ty} = {value};");
    }
    // The march's rules, the CPU's own numbers (the f32 floor of ε is `MarchParams::eps_floor`).
    let rules = [
        ("PROBE", PROBE),
        ("PROBE_MAX", PROBE_MAX),
        ("OMEGA_MARGIN", OMEGA_MARGIN),
        ("OMEGA_MAX", OMEGA_MAX),
        ("AIM_PAST", AIM_PAST),
        ("AIM_RATE", AIM_RATE),
        ("EARLY_PROBE", EARLY_PROBE),
        ("GRAZING_NORMAL", GRAZING_NORMAL),
        ("CONVERGED", CONVERGED),
        ("MORE_LOOKS", MORE_LOOKS),
        ("LOOKS_PER_PROBE_REACH", LOOKS_PER_PROBE_REACH),
        ("NARROW", NARROW),
        ("FINE_STEP", FINE_STEP),
        ("FINE_SLOPE", FINE_SLOPE),
        ("CAP_HIT_FACTOR", CAP_HIT_FACTOR),
        ("EPS_FLOOR", 8.0 * f32::EPSILON as f64),
    ];
    for (name, value) in rules {
        let _ = writeln!(s, "const {name}: f32 = {};", literal(value as f32));
    }
    s.push('\n');
    let (side, up, forward) = scene.camera.basis();
    // ε in scene units, and ε per radian of pixel angle (the shader knows the frame's).
    let (eps_abs, eps_per_pixel) = m.epsilon_terms(1.0);
    // Hits are accepted up to ε(t) outside the surface: the CPU widens the clip box as much.
    let slack = m.bounds_slack();
    let clip = tree.bounds().expand(slack);
    let background = fog.map_or(scene.background, |f| f.colour);
    let scalars: [(&str, f64); 11] = [
        ("eps_abs", eps_abs),
        ("eps_per_pixel", eps_per_pixel),
        ("min_dist", m.min_dist),
        ("max_dist", m.max_dist),
        ("omega", m.omega),
        ("max_steps", m.max_steps as f64),
        ("tan_half_fov", (scene.camera.fov_y.to_radians() * 0.5).tan()),
        ("normal_eps", scene.normals.epsilon),
        ("shadow_k", l.shadows.unwrap_or(1.0)),
        ("ao_strength", l.ao.unwrap_or(0.0)),
        ("fog_density", fog.map_or(0.0, |f| f.density)),
    ];
    for (name, value) in scalars {
        let _ = writeln!(s, "fn c_{name}() -> f32 {{\n    return {};\n}}", n.num(value));
    }
    let vectors: [(&str, DVec3); 8] = [
        ("cam_side", side),
        ("cam_up", up),
        ("cam_forward", forward),
        ("clip_min", clip.min),
        ("clip_max", clip.max),
        ("background", background),
        ("ambient", l.ambient),
        ("fog_colour", fog.map_or(DVec3::ZERO, |f| f.colour)),
    ];
    for (name, v) in vectors {
        let _ = writeln!(s, "fn c_{name}() -> vec3<f32> {{\n    return {};\n}}", n.vec3(v));
    }
    s.push('\n');
    let origin = scene.camera.eye;
    let mut pos = String::from("fn light_pos(i: u32) -> vec3<f32> {\n");
    let mut intensity = String::from("fn light_intensity(i: u32) -> vec3<f32> {\n");
    for (i, light) in l.lights.iter().enumerate() {
        let _ = writeln!(pos, "    if (i == {i}u) {{\n        return {};\n    }}", n.vec3(light.pos - origin));
        let _ = writeln!(intensity, "    if (i == {i}u) {{\n        return {};\n    }}", n.vec3(light.intensity));
    }
    s.push_str(&pos);
    s.push_str("    return vec3(0.0);\n}\n");
    s.push_str(&intensity);
    s.push_str("    return vec3(0.0);\n}\n\n");
    s
}

/// The `fn material(id)` table.
pub(crate) fn material_table(materials: &[Material], n: &mut Numbers) -> String {
    let mut s = String::from("fn material(id: u32) -> Mat {\n");
    let zero = DVec3::ZERO;
    for (i, m) in materials.iter().enumerate() {
        let (kind, ka, kd, ks, shininess) = match m {
            Material::Unlit(c) => (0, *c, zero, zero, 1.0),
            Material::Phong { ka, kd, ks, shininess } => (1, *ka, *kd, *ks, *shininess),
            Material::NormalPhong { ks, shininess } => (2, zero, zero, *ks, *shininess),
        };
        let fields = format!("{kind}u, {}, {}, {}, {}", n.vec3(ka), n.vec3(kd), n.vec3(ks), n.num(shininess));
        if i + 1 == materials.len() {
            let _ = writeln!(s, "    return Mat({fields});");
        } else {
            let _ = writeln!(s, "    if (id == {i}u) {{\n        return Mat({fields});\n    }}");
        }
    }
    s + "}\n\n"
}

fn view_index(view: View) -> u32 {
    match view {
        View::Color => 0,
        View::Normals => 1,
        View::Shadows => 2,
        View::Depth => 3,
        View::Steps => 4,
    }
}
