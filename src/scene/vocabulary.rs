//! The scene language's words as a user writes them: each function and method with its forms
//! (signatures with parameter names), what it is called on, and the fix-it text errors give. The
//! language reference (`docs/scene-language.md`) lists every form; a test checks it against this
//! table and this table against what the engine registers.

/// What a word is called on.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Receiver {
    /// A free function (`sphere(1.0)`).
    None,
    /// A method of an `Sdf` (`shape.translate(…)`).
    Sdf,
    /// A method of a `Scene` (`scene(shape).camera(…)`).
    Scene,
    /// A function or method of `vec3` values.
    Vec3,
}

/// One word: its name, what it is called on, and its forms.
#[derive(Clone, Copy, Debug)]
pub struct Word {
    /// The name as registered.
    pub name: &'static str,
    /// What it is called on.
    pub receiver: Receiver,
    /// Its forms as written in a script (parameter names, not types).
    pub forms: &'static [&'static str],
}

const fn w(name: &'static str, receiver: Receiver, forms: &'static [&'static str]) -> Word {
    Word { name, receiver, forms }
}

use Receiver::{None as Free, Scene, Sdf, Vec3};

/// Every word of the language (operators aside).
pub const WORDS: &[Word] = &[
    w("vec3", Vec3, &["vec3(x, y, z)"]),
    w("length", Vec3, &["length(v)"]),
    w("normalize", Vec3, &["normalize(v)"]),
    w("dot", Vec3, &["dot(a, b)"]),
    w("cross", Vec3, &["cross(a, b)"]),
    w("to_string", Vec3, &["to_string(v)"]),
    w("to_debug", Vec3, &["to_debug(v)"]),
    w("x", Vec3, &["v.x"]),
    w("y", Vec3, &["v.y"]),
    w("z", Vec3, &["v.z"]),
    w("sphere", Free, &["sphere(r)"]),
    w("box", Free, &["box(hx, hy, hz)", "box(half)"]),
    w("cube", Free, &["cube(h)"]),
    w("round_box", Free, &["round_box(half, r)"]),
    w("cylinder", Free, &["cylinder(r, half_h)"]),
    w("capsule", Free, &["capsule(a, b, r)"]),
    w("torus", Free, &["torus(major, minor)"]),
    w("plane", Free, &["plane(normal, offset)"]),
    w("octahedron", Free, &["octahedron(s)"]),
    w("ellipsoid", Free, &["ellipsoid(radii)"]),
    w("cone", Free, &["cone(half_angle, h)"]),
    w("union", Sdf, &["a.union(b)", "union(a, b)", "a | b", "union([shapes])"]),
    w("intersect", Sdf, &["a.intersect(b)", "intersect(a, b)", "a & b", "intersect([shapes])"]),
    w("difference", Sdf, &["a.difference(b)", "difference(a, b)", "a - b"]),
    w("smooth_union", Sdf, &["a.smooth_union(b, k)", "smooth_union([shapes], k)"]),
    w("smooth_intersect", Sdf, &["a.smooth_intersect(b, k)", "smooth_intersect([shapes], k)"]),
    w("smooth_difference", Sdf, &["a.smooth_difference(b, k)"]),
    w("translate", Sdf, &["s.translate(x, y, z)", "s.translate(offset)"]),
    w("rotate_x", Sdf, &["s.rotate_x(angle)"]),
    w("rotate_y", Sdf, &["s.rotate_y(angle)"]),
    w("rotate_z", Sdf, &["s.rotate_z(angle)"]),
    w("rotate", Sdf, &["s.rotate(axis, angle)"]),
    w("scale", Sdf, &["s.scale(factor)", "s.scale(sx, sy, sz)", "s.scale(factors)"]),
    w("repeat", Sdf, &["s.repeat(px, py, pz)", "s.repeat(period)"]),
    w("mirror_x", Sdf, &["s.mirror_x()"]),
    w("mirror_y", Sdf, &["s.mirror_y()"]),
    w("mirror_z", Sdf, &["s.mirror_z()"]),
    w("round", Sdf, &["s.round(r)"]),
    w("shell", Sdf, &["s.shell(thickness)"]),
    w("twist", Sdf, &["s.twist(k)"]),
    w("bend", Sdf, &["s.bend(k)"]),
    w("material", Sdf, &["s.material(m)", "scene.material(m)"]),
    w("unlit", Free, &["unlit(colour)"]),
    w("phong", Free, &["phong(ka, kd, ks, shininess)"]),
    w("normal_phong", Free, &["normal_phong(ks, shininess)"]),
    w("scene", Free, &["scene(shape)"]),
    w("camera", Scene, &["scene.camera(eye, target, fov_y)", "scene.camera(eye, target, up, fov_y)"]),
    w("ambient", Scene, &["scene.ambient(intensity)"]),
    w("light", Scene, &["scene.light(position, intensity)"]),
    w("background", Scene, &["scene.background(colour)"]),
    w("fog", Scene, &["scene.fog(colour, density)"]),
    w("shadows", Scene, &["scene.shadows(k)"]),
    w("ao", Scene, &["scene.ao(strength)"]),
    w("march", Scene, &["scene.march(#{ settings })"]),
];

/// The word named `name`.
pub fn word(name: &str) -> Option<&'static Word> {
    WORDS.iter().find(|w| w.name == name)
}

/// Edit distance between `a` and `b` (insertions, deletions, substitutions, swaps of neighbours).
fn distance(a: &str, b: &str) -> usize {
    let (a, b): (Vec<char>, Vec<char>) = (a.chars().collect(), b.chars().collect());
    let mut d = vec![vec![0usize; b.len() + 1]; a.len() + 1];
    for (i, row) in d.iter_mut().enumerate() {
        row[0] = i;
    }
    for (j, cell) in d[0].iter_mut().enumerate() {
        *cell = j;
    }
    for i in 1..=a.len() {
        for j in 1..=b.len() {
            let cost = (a[i - 1] != b[j - 1]) as usize;
            d[i][j] = (d[i - 1][j] + 1).min(d[i][j - 1] + 1).min(d[i - 1][j - 1] + cost);
            if i > 1 && j > 1 && a[i - 1] == b[j - 2] && a[i - 2] == b[j - 1] {
                d[i][j] = d[i][j].min(d[i - 2][j - 2] + 1);
            }
        }
    }
    d[a.len()][b.len()]
}

/// The fix-it text for a call of `name` that matched no form: with `types`, the argument types
/// the engine saw (the receiver first for methods).
pub fn suggestion(name: &str, types: &[&str]) -> String {
    let forms = |w: &Word| w.forms.iter().map(|f| format!("`{f}`")).collect::<Vec<_>>().join(", ");
    if let Some(w) = word(name) {
        if w.receiver == Receiver::Scene && types.first() == Some(&"Sdf") {
            return format!(
                "`{name}` is a Scene method: wrap the shape in `scene(…)` first, as in `scene(shape).{}`",
                w.forms[0].trim_start_matches("scene.")
            );
        }
        return format!("no form of `{name}` takes ({}); it is written {}", types.join(", "), forms(w));
    }
    let mut near: Vec<(usize, &Word)> = WORDS.iter().map(|w| (distance(name, w.name), w)).collect();
    near.sort_by_key(|(d, w)| (*d, w.name));
    let limit = (name.chars().count() / 3).max(1);
    let best = near.first().map_or(usize::MAX, |(d, _)| *d);
    let close: Vec<String> =
        near.iter().take_while(|(d, _)| *d <= limit && *d == best).take(3).map(|(_, w)| forms(w)).collect();
    if close.is_empty() {
        format!("`{name}` is not part of the scene language (see docs/scene-language.md)")
    } else {
        format!("did you mean {}?", close.join(" or "))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn edit_distance() {
        assert_eq!(distance("shpere", "sphere"), 1);
        assert_eq!(distance("rotatey", "rotate_y"), 1);
        assert_eq!(distance("sphere", "sphere"), 0);
        assert_eq!(distance("", "box"), 3);
    }
}
