//! The Rhai scene language: a thin binding over the builder API, with limits that make
//! untrusted scripts safe, and errors that carry `FILE:LINE:COL`.

use super::Scene;
use super::SettingValue;
use super::vocabulary::suggestion;
use crate::camera::Camera;
use crate::sdf::{self, Material, Sdf, SdfError};
use crate::shade::{Fog, Light};
use glam::DVec3;
use rhai::{Array, Dynamic, Engine, EvalAltResult, Map, Position, Scope};
use std::cell::RefCell;
use std::fmt;
use std::path::Path;
use std::rc::Rc;

/// Caps on what a script may do.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ScriptLimits {
    /// Rhai operations (stops infinite loops).
    pub max_operations: u64,
    /// Function call depth.
    pub max_call_levels: usize,
    /// Expression nesting depth.
    pub max_expr_depth: usize,
    /// String length.
    pub max_string: usize,
    /// Array length.
    pub max_array: usize,
    /// SDF nodes in any tree the script builds (shared subtrees counted each time used).
    pub max_nodes: usize,
    /// SDF tree depth.
    pub max_tree_depth: usize,
    /// Script size in bytes.
    pub max_source: usize,
}

impl Default for ScriptLimits {
    fn default() -> Self {
        ScriptLimits {
            max_operations: 20_000_000,
            max_call_levels: 48,
            max_expr_depth: 96,
            max_string: 1 << 16,
            max_array: 1 << 18,
            max_nodes: 250_000,
            max_tree_depth: 1_000,
            max_source: 1 << 20,
        }
    }
}

/// A script failed: where and why.
#[derive(Clone, Debug, PartialEq)]
pub struct ScriptError {
    /// File name (or built-in scene name) as given.
    pub file: String,
    /// 1-based line, if known.
    pub line: Option<usize>,
    /// 1-based column, if known.
    pub col: Option<usize>,
    /// One-line message.
    pub message: String,
}

/// Escapes control characters, so a message quoting the script (Rhai's "Unexpected '\n'") or
/// an odd file name stays on one line. Found by the `scene_script` fuzzer.
fn one_line(s: &str) -> String {
    s.chars().flat_map(|c| if c.is_control() { c.escape_default().collect::<Vec<_>>() } else { vec![c] }).collect()
}

impl fmt::Display for ScriptError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        let (file, message) = (one_line(&self.file), one_line(&self.message));
        match (self.line, self.col) {
            (Some(l), Some(c)) => write!(f, "{file}:{l}:{c}: {message}"),
            (Some(l), None) => write!(f, "{file}:{l}: {message}"),
            _ => write!(f, "{file}: {message}"),
        }
    }
}

impl std::error::Error for ScriptError {}

type Rr<T> = Result<T, Box<EvalAltResult>>;

fn fail<T>(msg: impl Into<String>) -> Rr<T> {
    Err(Box::new(EvalAltResult::ErrorRuntime(Dynamic::from(msg.into()), Position::NONE)))
}

fn sdf_err<T>(e: SdfError) -> Rr<T> {
    fail(e.to_string())
}

/// A number argument: integer or float.
fn num(d: &Dynamic, what: &str) -> Rr<f64> {
    if let Some(f) = d.clone().try_cast::<f64>() {
        Ok(f)
    } else if let Some(i) = d.clone().try_cast::<i64>() {
        Ok(i as f64)
    } else {
        fail(format!("{what}: expected a number, got {}", d.type_name()))
    }
}

/// A vector argument; a number `s` is accepted as (s, s, s) where `splat` allows.
fn vec_arg(d: &Dynamic, what: &str, splat: bool) -> Rr<DVec3> {
    if let Some(v) = d.clone().try_cast::<DVec3>() {
        return Ok(v);
    }
    if splat && let Ok(s) = num(d, what) {
        return Ok(DVec3::splat(s));
    }
    fail(format!("{what}: expected a vec3{}, got {}", if splat { " or a number" } else { "" }, d.type_name()))
}

fn mat_arg(d: &Dynamic) -> Rr<Material> {
    d.clone()
        .try_cast::<Material>()
        .map_or_else(|| fail(format!("material: expected a material, got {}", d.type_name())), Ok)
}

fn sdf_arg(d: &Dynamic, what: &str) -> Rr<Sdf> {
    d.clone().try_cast::<Sdf>().map_or_else(|| fail(format!("{what}: expected an Sdf, got {}", d.type_name())), Ok)
}

/// The elements of `parts`, every one an Sdf, at least one.
fn sdfs(parts: &Array, what: &str) -> Rr<Vec<Sdf>> {
    if parts.is_empty() {
        return fail(format!("{what}: expected a non-empty array of Sdf, got an empty array"));
    }
    parts
        .iter()
        .enumerate()
        .map(|(i, d)| {
            d.clone().try_cast::<Sdf>().map_or_else(
                || fail(format!("{what}: element {i} of the array is {}, expected an Sdf", d.type_name())),
                Ok,
            )
        })
        .collect()
}

/// `combine` over the Sdf elements of `parts` (see [`sdfs`]).
fn all_of(parts: &Array, what: &str, combine: impl Fn(&[Sdf]) -> Option<Sdf>) -> Rr<Sdf> {
    let v = sdfs(parts, what)?;
    combine(&v).map_or_else(|| fail(format!("{what}: expected a non-empty array of Sdf")), Ok)
}

/// Reduces `v` (non-empty) by `op` on neighbours, level by level: a balanced tree.
fn pairwise(mut v: Vec<Sdf>, op: impl Fn(Sdf, Sdf) -> Result<Sdf, SdfError>) -> Result<Sdf, SdfError> {
    while v.len() > 1 {
        let mut next = Vec::with_capacity(v.len().div_ceil(2));
        let mut it = v.into_iter();
        while let Some(a) = it.next() {
            next.push(match it.next() {
                Some(b) => op(a, b)?,
                None => a,
            });
        }
        v = next;
    }
    Ok(v.pop().expect("pairwise: a non-empty vector"))
}

/// Where registered functions leave their warnings during one evaluation.
type Warnings = Rc<RefCell<Vec<String>>>;

/// Warns (once per evaluation) where a colour has a component above 1: colours are 0–1.
fn check_colour(w: &Warnings, what: &str, c: DVec3) {
    if c.max_element() > 1.0 {
        let msg = format!("{what}: {} has a component above 1 (colours are 0–1; 255 is not white)", show(c));
        let mut w = w.borrow_mut();
        if !w.contains(&msg) {
            w.push(msg);
        }
    }
}

/// Builds the engine with the whole vocabulary registered and the limits set, and the sink its
/// functions leave warnings in.
fn engine(limits: ScriptLimits) -> (Engine, Warnings) {
    let warnings = Warnings::default();
    let mut e = Engine::new();
    e.set_max_operations(limits.max_operations);
    e.set_max_call_levels(limits.max_call_levels);
    e.set_max_expr_depths(limits.max_expr_depth, limits.max_expr_depth);
    e.set_max_string_size(limits.max_string);
    e.set_max_array_size(limits.max_array);
    e.set_max_map_size(limits.max_array);
    e.set_max_variables(10_000);
    e.set_max_functions(1_000);
    e.on_print(|s| eprintln!("{s}"));
    e.on_debug(|s, _, pos| eprintln!("{pos:?}: {s}"));
    e.register_type_with_name::<DVec3>("Vec3");
    e.register_type_with_name::<Sdf>("Sdf");
    e.register_type_with_name::<Scene>("Scene");
    e.register_type_with_name::<Material>("Material");
    register_vectors(&mut e);
    register_shapes(&mut e, limits, &warnings);
    register_scene(&mut e, &warnings);
    (e, warnings)
}

fn register_vectors(e: &mut Engine) {
    e.register_fn("vec3", |x: Dynamic, y: Dynamic, z: Dynamic| -> Rr<DVec3> {
        Ok(DVec3::new(num(&x, "vec3")?, num(&y, "vec3")?, num(&z, "vec3")?))
    });
    e.register_get("x", |v: &mut DVec3| v.x);
    e.register_get("y", |v: &mut DVec3| v.y);
    e.register_get("z", |v: &mut DVec3| v.z);
    e.register_fn("+", |a: DVec3, b: DVec3| a + b);
    e.register_fn("-", |a: DVec3, b: DVec3| a - b);
    e.register_fn("-", |a: DVec3| -a);
    e.register_fn("*", |a: DVec3, s: Dynamic| -> Rr<DVec3> { Ok(a * num(&s, "*")?) });
    e.register_fn("*", |s: f64, a: DVec3| a * s);
    e.register_fn("*", |s: i64, a: DVec3| a * s as f64);
    e.register_fn("/", |a: DVec3, s: Dynamic| -> Rr<DVec3> { Ok(a / num(&s, "/")?) });
    e.register_fn("length", |a: DVec3| a.length());
    e.register_fn("normalize", |a: DVec3| a.normalize_or_zero());
    e.register_fn("dot", |a: DVec3, b: DVec3| a.dot(b));
    e.register_fn("cross", |a: DVec3, b: DVec3| a.cross(b));
    e.register_fn("to_string", |a: &mut DVec3| show(*a));
    e.register_fn("to_debug", |a: &mut DVec3| show(*a));
}

fn register_shapes(e: &mut Engine, limits: ScriptLimits, warnings: &Warnings) {
    let guard = move |s: Sdf| -> Rr<Sdf> {
        if s.node_count() > limits.max_nodes {
            return fail(format!("scene too large: more than {} SDF nodes", limits.max_nodes));
        }
        if s.depth() > limits.max_tree_depth {
            return fail(format!("scene too deep: SDF tree deeper than {}", limits.max_tree_depth));
        }
        Ok(s)
    };
    let lift = move |r: Result<Sdf, SdfError>| -> Rr<Sdf> { r.map_or_else(sdf_err, guard) };

    e.register_fn("sphere", move |r: Dynamic| lift(sdf::sphere(num(&r, "sphere")?)));
    e.register_fn("box", move |v: Dynamic| lift(sdf::box3(vec_arg(&v, "box", true)?)));
    e.register_fn("box", move |x: Dynamic, y: Dynamic, z: Dynamic| {
        lift(sdf::box3(DVec3::new(num(&x, "box")?, num(&y, "box")?, num(&z, "box")?)))
    });
    e.register_fn("cube", move |h: Dynamic| lift(sdf::cube(num(&h, "cube")?)));
    e.register_fn("round_box", move |v: Dynamic, r: Dynamic| {
        lift(sdf::round_box(vec_arg(&v, "round_box", true)?, num(&r, "round_box")?))
    });
    e.register_fn("cylinder", move |r: Dynamic, h: Dynamic| {
        lift(sdf::cylinder(num(&r, "cylinder")?, num(&h, "cylinder")?))
    });
    e.register_fn("capsule", move |a: Dynamic, b: Dynamic, r: Dynamic| {
        lift(sdf::capsule(vec_arg(&a, "capsule", false)?, vec_arg(&b, "capsule", false)?, num(&r, "capsule")?))
    });
    e.register_fn("torus", move |a: Dynamic, b: Dynamic| lift(sdf::torus(num(&a, "torus")?, num(&b, "torus")?)));
    e.register_fn("plane", move |n: Dynamic, o: Dynamic| {
        lift(sdf::plane(vec_arg(&n, "plane", false)?, num(&o, "plane")?))
    });
    e.register_fn("octahedron", move |s: Dynamic| lift(sdf::octahedron(num(&s, "octahedron")?)));
    e.register_fn("ellipsoid", move |v: Dynamic| lift(sdf::ellipsoid(vec_arg(&v, "ellipsoid", true)?)));
    e.register_fn("cone", move |a: Dynamic, h: Dynamic| lift(sdf::cone(num(&a, "cone")?, num(&h, "cone")?)));

    // Unions and intersections of arrays, for scenes built in loops: one flat node, not a chain
    // one level deeper per shape. Smooth blends of arrays reduce pairwise (depth log₂ n).
    e.register_fn("union", move |parts: Array| guard(all_of(&parts, "union", Sdf::union_all)?));
    e.register_fn("intersect", move |parts: Array| guard(all_of(&parts, "intersect", Sdf::intersect_all)?));
    e.register_fn("smooth_union", move |parts: Array, k: Dynamic| {
        let k = num(&k, "smooth_union")?;
        lift(pairwise(sdfs(&parts, "smooth_union")?, |a, b| a.smooth_union(&b, k)))
    });
    e.register_fn("smooth_intersect", move |parts: Array, k: Dynamic| {
        let k = num(&k, "smooth_intersect")?;
        lift(pairwise(sdfs(&parts, "smooth_intersect")?, |a, b| a.smooth_intersect(&b, k)))
    });

    // CSG: functions, methods and operators all go through the same three closures.
    for name in ["union", "|"] {
        e.register_fn(name, move |a: Sdf, b: Dynamic| guard(a.union(&sdf_arg(&b, "union")?)));
    }
    for name in ["intersect", "&"] {
        e.register_fn(name, move |a: Sdf, b: Dynamic| guard(a.intersect(&sdf_arg(&b, "intersect")?)));
    }
    for name in ["difference", "-"] {
        e.register_fn(name, move |a: Sdf, b: Dynamic| guard(a.difference(&sdf_arg(&b, "difference")?)));
    }
    e.register_fn("smooth_union", move |a: Sdf, b: Dynamic, k: Dynamic| {
        lift(a.smooth_union(&sdf_arg(&b, "smooth_union")?, num(&k, "smooth_union")?))
    });
    e.register_fn("smooth_intersect", move |a: Sdf, b: Dynamic, k: Dynamic| {
        lift(a.smooth_intersect(&sdf_arg(&b, "smooth_intersect")?, num(&k, "smooth_intersect")?))
    });
    e.register_fn("smooth_difference", move |a: Sdf, b: Dynamic, k: Dynamic| {
        lift(a.smooth_difference(&sdf_arg(&b, "smooth_difference")?, num(&k, "smooth_difference")?))
    });

    // Transforms and domain operations.
    e.register_fn("translate", move |a: Sdf, v: Dynamic| lift(a.translate(vec_arg(&v, "translate", false)?)));
    e.register_fn("translate", move |a: Sdf, x: Dynamic, y: Dynamic, z: Dynamic| {
        lift(a.translate(DVec3::new(num(&x, "translate")?, num(&y, "translate")?, num(&z, "translate")?)))
    });
    e.register_fn("rotate_x", move |a: Sdf, r: Dynamic| lift(a.rotate_x(num(&r, "rotate_x")?)));
    e.register_fn("rotate_y", move |a: Sdf, r: Dynamic| lift(a.rotate_y(num(&r, "rotate_y")?)));
    e.register_fn("rotate_z", move |a: Sdf, r: Dynamic| lift(a.rotate_z(num(&r, "rotate_z")?)));
    e.register_fn("rotate", move |a: Sdf, axis: Dynamic, r: Dynamic| {
        lift(a.rotate(vec_arg(&axis, "rotate", false)?, num(&r, "rotate")?))
    });
    e.register_fn("scale", move |a: Sdf, s: Dynamic| match s.clone().try_cast::<DVec3>() {
        Some(v) => lift(a.scale_xyz(v)),
        None => lift(a.scale(num(&s, "scale")?)),
    });
    e.register_fn("scale", move |a: Sdf, x: Dynamic, y: Dynamic, z: Dynamic| {
        lift(a.scale_xyz(DVec3::new(num(&x, "scale")?, num(&y, "scale")?, num(&z, "scale")?)))
    });
    e.register_fn("repeat", move |a: Sdf, v: Dynamic| lift(a.repeat(vec_arg(&v, "repeat", true)?)));
    e.register_fn("repeat", move |a: Sdf, x: Dynamic, y: Dynamic, z: Dynamic| {
        lift(a.repeat(DVec3::new(num(&x, "repeat")?, num(&y, "repeat")?, num(&z, "repeat")?)))
    });
    e.register_fn("mirror_x", move |a: Sdf| guard(a.mirror_x()));
    e.register_fn("mirror_y", move |a: Sdf| guard(a.mirror_y()));
    e.register_fn("mirror_z", move |a: Sdf| guard(a.mirror_z()));
    e.register_fn("round", move |a: Sdf, r: Dynamic| lift(a.round(num(&r, "round")?)));
    e.register_fn("shell", move |a: Sdf, t: Dynamic| lift(a.shell(num(&t, "shell")?)));
    e.register_fn("twist", move |a: Sdf, k: Dynamic| lift(a.twist(num(&k, "twist")?)));
    e.register_fn("bend", move |a: Sdf, k: Dynamic| lift(a.bend(num(&k, "bend")?)));
    e.register_fn("material", move |a: Sdf, m: Dynamic| guard(a.material(mat_arg(&m)?)));

    // Materials.
    let w = warnings.clone();
    e.register_fn("unlit", move |c: Dynamic| -> Rr<Material> {
        let c = vec_arg(&c, "unlit", true)?;
        check_colour(&w, "unlit", c);
        Material::unlit(c).or_else(sdf_err)
    });
    let w = warnings.clone();
    e.register_fn("phong", move |ka: Dynamic, kd: Dynamic, ks: Dynamic, sh: Dynamic| -> Rr<Material> {
        let (ka, kd, ks) = (vec_arg(&ka, "phong", true)?, vec_arg(&kd, "phong", true)?, vec_arg(&ks, "phong", true)?);
        for (name, c) in [("phong: ka", ka), ("phong: kd", kd), ("phong: ks", ks)] {
            check_colour(&w, name, c);
        }
        Material::phong(ka, kd, ks, num(&sh, "phong")?).or_else(sdf_err)
    });
    e.register_fn("normal_phong", |ks: Dynamic, sh: Dynamic| -> Rr<Material> {
        Material::normal_phong(vec_arg(&ks, "normal_phong", true)?, num(&sh, "normal_phong")?).or_else(sdf_err)
    });
}

/// A vector as the script writes it: `vec3(x, y, z)`.
fn show(v: DVec3) -> String {
    format!("vec3({}, {}, {})", v.x, v.y, v.z)
}

fn finite_vec(v: DVec3, what: &str) -> Rr<DVec3> {
    if v.is_finite() && v.abs().max_element() <= sdf::MAX_PARAM {
        Ok(v)
    } else {
        fail(format!("{what}: expected a finite vector, got {}", show(v)))
    }
}

fn non_negative(v: f64, what: &str) -> Rr<f64> {
    if v.is_finite() && v >= 0.0 {
        Ok(v)
    } else {
        fail(format!("{what}: expected a non-negative finite number, got {v}"))
    }
}

fn register_scene(e: &mut Engine, warnings: &Warnings) {
    e.register_fn("scene", |s: Dynamic| -> Rr<Scene> { Ok(Scene::new(sdf_arg(&s, "scene")?)) });
    fn camera(mut s: Scene, eye: DVec3, target: DVec3, up: DVec3, fov: f64) -> Rr<Scene> {
        let (eye, target, up) =
            (finite_vec(eye, "camera eye")?, finite_vec(target, "camera target")?, finite_vec(up, "camera up")?);
        if !(fov > 0.0 && fov < 180.0) {
            return fail(format!("camera: fov_y must be in (0, 180) degrees, got {fov}"));
        }
        if (target - eye).length() < 1e-9 {
            return fail("camera: eye and target must differ");
        }
        if up.length() < 1e-12 {
            return fail("camera: up must be a non-zero vector");
        }
        s.camera = Camera { eye, target, up, fov_y: fov };
        Ok(s)
    }
    let narrow = |w: &Warnings, fov: f64| {
        if fov < 5.0 {
            w.borrow_mut().push(format!(
                "camera: fov_y {fov}° is below 5° (it is in degrees; {fov} radians would be {:.1}°)",
                fov.to_degrees()
            ));
        }
        fov
    };
    let w = warnings.clone();
    e.register_fn("camera", move |s: Scene, eye: Dynamic, target: Dynamic, fov: Dynamic| {
        let fov = narrow(&w, num(&fov, "camera")?);
        camera(s, vec_arg(&eye, "camera", false)?, vec_arg(&target, "camera", false)?, DVec3::Y, fov)
    });
    let w = warnings.clone();
    e.register_fn("camera", move |s: Scene, eye: Dynamic, target: Dynamic, up: Dynamic, fov: Dynamic| {
        let fov = narrow(&w, num(&fov, "camera")?);
        camera(
            s,
            vec_arg(&eye, "camera", false)?,
            vec_arg(&target, "camera", false)?,
            vec_arg(&up, "camera", false)?,
            fov,
        )
    });
    e.register_fn("ambient", |mut s: Scene, i: Dynamic| -> Rr<Scene> {
        let v = vec_arg(&i, "ambient", true)?;
        if !(v.is_finite() && v.min_element() >= 0.0) {
            return fail(format!("ambient: expected non-negative finite intensity, got {}", show(v)));
        }
        s.lighting.ambient = v;
        Ok(s)
    });
    e.register_fn("light", |mut s: Scene, pos: Dynamic, i: Dynamic| -> Rr<Scene> {
        let pos = finite_vec(vec_arg(&pos, "light", false)?, "light position")?;
        let intensity = vec_arg(&i, "light", true)?;
        if !(intensity.is_finite() && intensity.min_element() >= 0.0) {
            return fail(format!("light: expected non-negative finite intensity, got {}", show(intensity)));
        }
        // The first explicit light replaces the default pair.
        if !s.lights_set {
            s.lighting.lights.clear();
            s.lights_set = true;
        }
        if s.lighting.lights.len() >= 64 {
            return fail("light: at most 64 lights");
        }
        s.lighting.lights.push(Light { pos, intensity });
        Ok(s)
    });
    let w = warnings.clone();
    e.register_fn("background", move |mut s: Scene, c: Dynamic| -> Rr<Scene> {
        let c = vec_arg(&c, "background", true)?;
        check_colour(&w, "background", c);
        if !(c.is_finite() && c.min_element() >= 0.0) {
            return fail(format!("background: expected a non-negative colour, got {}", show(c)));
        }
        s.background = c;
        Ok(s)
    });
    let w = warnings.clone();
    e.register_fn("fog", move |mut s: Scene, c: Dynamic, d: Dynamic| -> Rr<Scene> {
        let c = vec_arg(&c, "fog", true)?;
        if !(c.is_finite() && c.min_element() >= 0.0) {
            return fail(format!("fog: expected a non-negative colour, got {}", show(c)));
        }
        check_colour(&w, "fog", c);
        let density = non_negative(num(&d, "fog")?, "fog: density")?;
        s.lighting.fog = (density > 0.0).then_some(Fog { colour: c, density });
        Ok(s)
    });
    e.register_fn("shadows", |mut s: Scene, k: Dynamic| -> Rr<Scene> {
        let k = non_negative(num(&k, "shadows")?, "shadows")?;
        s.lighting.shadows = (k > 0.0).then_some(k);
        Ok(s)
    });
    e.register_fn("ao", |mut s: Scene, a: Dynamic| -> Rr<Scene> {
        let a = non_negative(num(&a, "ao")?, "ao")?;
        s.lighting.ao = (a > 0.0).then_some(a);
        Ok(s)
    });
    e.register_fn("material", |mut s: Scene, m: Dynamic| -> Rr<Scene> {
        s.default_material = mat_arg(&m)?;
        Ok(s)
    });
    e.register_fn("march", |mut s: Scene, m: Map| -> Rr<Scene> {
        apply_march(&mut s, &m)?;
        Ok(s)
    });
}

fn apply_march(s: &mut Scene, m: &Map) -> Rr<()> {
    let mut ms = s.settings();
    for (key, v) in m {
        let value = if let Ok(b) = v.as_bool() {
            SettingValue::Flag(b)
        } else if let Ok(t) = v.clone().into_immutable_string() {
            SettingValue::Text(t.to_string())
        } else {
            SettingValue::Number(num(v, &format!("march: {key}"))?)
        };
        ms.set(key, &value).or_else(|e| fail(format!("march: {e}")))?;
    }
    ms.validate().or_else(|e| fail(format!("march: {e}")))?;
    s.set_settings(ms);
    Ok(())
}

/// A parsed scene script, ready to be evaluated at any time `t` without parsing again.
pub struct SceneScript {
    engine: Engine,
    warnings: Warnings,
    ast: rhai::AST,
    file: String,
}

impl SceneScript {
    /// Parses `source` (named `file` in messages).
    pub fn parse(source: &str, file: &str, limits: ScriptLimits) -> Result<SceneScript, ScriptError> {
        let err = |line: Option<usize>, col: Option<usize>, message: String| ScriptError {
            file: file.to_string(),
            line,
            col,
            message,
        };
        if source.len() > limits.max_source {
            return Err(err(None, None, format!("script larger than {} bytes", limits.max_source)));
        }
        let (engine, warnings) = engine(limits);
        let ast = engine.compile(source).map_err(|e| {
            let pos = e.1;
            err(pos.line(), pos.position(), e.0.to_string())
        })?;
        Ok(SceneScript { engine, warnings, ast, file: file.to_string() })
    }

    /// Runs the script with `t` set and returns its scene.
    pub fn eval(&self, t: f64) -> Result<Scene, ScriptError> {
        let err = |line: Option<usize>, col: Option<usize>, message: String| ScriptError {
            file: self.file.clone(),
            line,
            col,
            message,
        };
        if !t.is_finite() {
            return Err(err(None, None, format!("time must be finite, got {t}")));
        }
        let mut scope = Scope::new();
        scope.push_constant("t", t);
        scope.push_constant("PI", std::f64::consts::PI);
        scope.push_constant("ARTICLE_FOV", crate::camera::article_fov_y());
        self.warnings.borrow_mut().clear();
        let value: Dynamic = self.engine.eval_ast_with_scope(&mut scope, &self.ast).map_err(|e| {
            let (pos, msg) = describe(*e);
            err(pos.line(), pos.position(), msg)
        })?;
        let type_name = value.type_name().to_string();
        let scene = match value.clone().try_cast::<Scene>() {
            Some(s) => Some(s),
            None => value.try_cast::<Sdf>().map(Scene::new),
        };
        if let Some(mut s) = scene {
            s.warnings = self.warnings.borrow_mut().drain(..).collect();
            return Ok(s);
        }
        Err(err(None, None, format!("the script must end with a Scene or an Sdf, but its value is {type_name}")))
    }

    /// Whether the scene changes with `t` (compared at two times), so a viewer knows whether to
    /// re-evaluate it every frame.
    pub fn is_animated(&self, t: f64) -> bool {
        match (self.eval(t), self.eval(t + 0.731)) {
            (Ok(a), Ok(b)) => a != b,
            _ => true,
        }
    }
}

/// The names of the functions and methods the scene language registers (operators excluded),
/// sorted, each once.
pub fn registered_words() -> Vec<String> {
    let mut names: Vec<String> = engine(ScriptLimits::default())
        .0
        .gen_fn_signatures(false)
        .iter()
        .filter_map(|sig| sig.split('(').next().map(str::trim).map(str::to_string))
        .filter(|n| n.chars().next().is_some_and(|c| c.is_alphabetic()))
        .collect();
    names.sort();
    names.dedup();
    names
}

/// Runs `source` (named `file` in messages) at time `t` and returns its scene.
pub fn run_script(source: &str, file: &str, t: f64, limits: ScriptLimits) -> Result<Scene, ScriptError> {
    SceneScript::parse(source, file, limits)?.eval(t)
}

/// The innermost position and a one-line message of a runtime error.
fn describe(mut e: EvalAltResult) -> (Position, String) {
    loop {
        match e {
            EvalAltResult::ErrorInFunctionCall(_, _, inner, pos) => {
                let inner_pos = inner.position();
                if inner_pos.is_none() {
                    let (_, msg) = describe(*inner);
                    return (pos, msg);
                }
                e = *inner;
            }
            EvalAltResult::ErrorRuntime(ref v, pos) => {
                let msg = v.clone().into_string().unwrap_or_else(|_| v.to_string());
                return (pos, msg);
            }
            EvalAltResult::ErrorStackOverflow(pos) => {
                return (pos, "function calls nested too deeply (endless recursion?)".to_string());
            }
            EvalAltResult::ErrorFunctionNotFound(ref sig, pos) => {
                // "NAME (TYPE, TYPE)": the engine's words; the fix comes from the vocabulary.
                let (name, types) = sig.split_once(" (").unwrap_or((sig.as_str(), ")"));
                let types: Vec<&str> =
                    types.trim_end_matches(')').split(',').map(str::trim).filter(|t| !t.is_empty()).collect();
                let shown = types.iter().map(|t| t.rsplit("::").next().unwrap_or(t)).collect::<Vec<_>>();
                return (pos, format!("no function {name}({}): {}", shown.join(", "), suggestion(name, &shown)));
            }
            EvalAltResult::ErrorTooManyOperations(pos) => {
                return (pos, "script exceeded its operation limit (an endless loop?)".to_string());
            }
            _ => {
                let pos = e.position();
                e.clear_position();
                return (pos, e.to_string().lines().next().unwrap_or("script error").to_string());
            }
        }
    }
}

/// Reads a scene's source: a built-in name or a `.rhai` path.
pub fn scene_source(name: &str) -> Result<String, ScriptError> {
    if let Some(src) = super::builtin_source(name) {
        return Ok(src.to_string());
    }
    let path = Path::new(name);
    std::fs::read_to_string(path).map_err(|e| ScriptError {
        file: name.to_string(),
        line: None,
        col: None,
        message: if path.extension().is_none() && !path.exists() {
            format!("no such scene file or built-in scene (see `octomarch scenes`): {e}")
        } else {
            format!("cannot read scene: {e}")
        },
    })
}

/// Parses a scene from a `.rhai` path or a built-in name.
pub fn load_script(name: &str) -> Result<SceneScript, ScriptError> {
    SceneScript::parse(&scene_source(name)?, name, ScriptLimits::default())
}

/// Loads a scene from a `.rhai` path or a built-in name, at time `t`.
pub fn load_scene(name: &str, t: f64) -> Result<Scene, ScriptError> {
    load_script(name)?.eval(t)
}
