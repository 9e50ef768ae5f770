//! Shader code generated from the same simplified, camera-relative tree the CPU compiles: WGSL
//! for the GPU backend (numbers in a parameter buffer, so a tree that keeps its shape keeps its
//! pipeline), and exported WGSL or a Shadertoy GLSL image shader (numbers written in place).

mod glsl;
mod numbers;
mod scene;
mod tree;

pub use scene::MAX_SHADER_NODES;

use crate::render::View;
use crate::scene::Scene;
use crate::sdf::Sdf;
use scene::{FRAME, PRELUDE, SIZE_SLOTS, Target, scene_code};

const ENTRY: &str = include_str!("entry.wgsl");

/// A compute shader for a scene: its source, whose text is the scene's structural key (numbers
/// are not in it), and the parameter buffer it reads.
#[derive(Clone, Debug, PartialEq)]
pub struct ComputeShader {
    /// The WGSL source.
    pub source: String,
    /// The parameter buffer `P` (a uniform array of `vec4`s); a frame's first slots are its width,
    /// its height and a zero.
    pub params: Vec<f32>,
}

/// A scene that shader code cannot be generated for.
#[derive(Clone, Debug, PartialEq)]
pub struct ShaderError(pub String);

impl std::fmt::Display for ShaderError {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(&self.0)
    }
}

impl std::error::Error for ShaderError {}

/// The compute shader rendering `scene` in `view` at `width` × `height`.
pub fn compute_shader(scene: &Scene, view: View, width: u32, height: u32) -> Result<ComputeShader, ShaderError> {
    let generated = scene_code(scene, view, Target::Buffer).map_err(ShaderError)?;
    let mut params = generated.numbers.values;
    params[..SIZE_SLOTS].copy_from_slice(&[width as f32, height as f32, 0.0]);
    params.resize(params.len().div_ceil(4) * 4, 0.0);
    let source = format!(
        "@group(0) @binding(0) var<uniform> P: array<vec4<f32>, {}>;\n\nfn frame_size() -> vec2<u32> {{\n    return vec2(u32(P[0].x), u32(P[0].y));\n}}\n\n{PRELUDE}\n{}\n{FRAME}\n{ENTRY}",
        params.len() / 4,
        generated.code
    );
    Ok(ComputeShader { source, params })
}

/// A compute shader evaluating `tree` (as given: simplify it first, as the renderer does) at
/// points: binding 1 holds them as `x, y, z` triples, binding 2 receives the distances. The GPU
/// evaluator test checks it against the f64 oracle on every node kind.
pub fn eval_shader(tree: &Sdf) -> Result<ComputeShader, ShaderError> {
    let mut numbers = numbers::Numbers::buffer();
    let mut code = tree::TreeCode::new(&mut numbers);
    code.distance(tree);
    let functions = code.into_code();
    // An empty buffer cannot be bound: at least one vec4.
    let mut params = numbers.values;
    params.resize(params.len().div_ceil(4).max(1) * 4, 0.0);
    let source = format!(
        "@group(0) @binding(0) var<uniform> P: array<vec4<f32>, {}>;\n\n{PRELUDE}\n{functions}\n{EVAL_ENTRY}",
        params.len() / 4
    );
    Ok(ComputeShader { source, params })
}

const EVAL_ENTRY: &str = "\
@group(0) @binding(1) var<storage, read> points: array<f32>;
@group(0) @binding(2) var<storage, read_write> distances: array<f32>;

@compute @workgroup_size(64)
fn main(@builtin(global_invocation_id) id: vec3<u32>) {
    let i: u32 = id.x;
    if (i >= arrayLength(&distances)) {
        return;
    }
    distances[i] = sdf(vec3(points[3u * i], points[3u * i + 1u], points[3u * i + 2u]));
}
";

/// A standalone WGSL compute shader for `scene` at `width` × `height`, numbers in place: binding 1
/// receives RGBA8 pixels (one `u32` each, rows top first), 2 depth, 3 steps.
pub fn export_wgsl(scene: &Scene, width: u32, height: u32, note: &str) -> Result<String, ShaderError> {
    let generated = scene_code(scene, View::Color, Target::Wgsl).map_err(ShaderError)?;
    Ok(format!(
        "{}\nfn frame_size() -> vec2<u32> {{\n    return vec2({width}u, {height}u);\n}}\n\n{PRELUDE}\n{}\n{FRAME}\n{ENTRY}",
        comment(note, "//"),
        generated.code
    ))
}

/// A Shadertoy image shader for `scene` (`mainImage`, `iResolution`, `iFrame`), numbers in place: the
/// translation to GLSL of the same WGSL the GPU backend runs.
pub fn export_glsl(scene: &Scene, note: &str) -> Result<String, ShaderError> {
    let generated = scene_code(scene, View::Color, Target::Glsl).map_err(ShaderError)?;
    let body = glsl::to_glsl(&format!("{PRELUDE}\n{}\n{FRAME}", generated.code));
    Ok(format!(
        "{}\n{}\n{body}\nvoid mainImage(out vec4 fragColor, in vec2 fragCoord) {{\n    // Shadertoy's rows count from the bottom, octomarch's from the top.\n    Pixel px = render_pixel(fragCoord.x - 0.5, iResolution.y - fragCoord.y - 0.5, iResolution.xy);\n    fragColor = vec4(px.rgb, 1.0);\n}}\n",
        comment(note, "//"),
        glsl::GLSL_HELPERS
    ))
}

fn comment(note: &str, mark: &str) -> String {
    note.lines().map(|l| format!("{mark} {l}\n")).collect()
}
