//! The simplified, camera-relative tree as WGSL: one function per node (shared subtrees once),
//! calling the formulas of `prelude.wgsl`, with every number of the tree read from the parameter
//! buffer (or written in place, for export). So the code depends only on the tree's shape: an
//! animated scene whose shape stays the same keeps its code and only uploads numbers.

use super::numbers::Numbers;
use crate::sdf::{Blend, Material, Node, Primitive, Sdf, WarpRing, scaled_primitive};
use glam::{DMat3, DVec3};
use std::collections::HashMap;
use std::fmt::Write;
use std::sync::Arc;

/// Coordinates are clamped to this box first, as the CPU's compiled tree does (`MAX_COORD`).
const MAX_COORD: f64 = 1e12;

/// Generated functions for one tree: the distance (`sdf`) and, with several materials, the
/// lookup (`material_id`).
pub(crate) struct TreeCode<'n> {
    /// The functions, in an order where each is defined before it is called (GLSL needs that).
    pub code: String,
    numbers: &'n mut Numbers,
    names: HashMap<*const Node, String>,
    materials: Vec<Material>,
    count: usize,
}

impl<'n> TreeCode<'n> {
    pub fn new(numbers: &'n mut Numbers) -> Self {
        TreeCode { code: String::new(), numbers, names: HashMap::new(), materials: Vec::new(), count: 0 }
    }

    /// `fn sdf(p)`: the tree's distance with the root's coordinate clamp.
    pub fn distance(&mut self, tree: &Sdf) {
        let root = self.node(tree);
        let lim = self.numbers.num(MAX_COORD);
        let _ = write!(
            self.code,
            "fn sdf(p: vec3<f32>) -> f32 {{\n    return {root}(clamp(p, vec3(-{lim}), vec3({lim})));\n}}\n\n"
        );
    }

    /// `fn material_id(p) -> f32`: which material's surface is nearest (the CPU's
    /// `compile_materials`), and the table of materials it indexes; a tree with one material
    /// gets a constant 0.
    pub fn material_lookup(&mut self, tree: &Sdf, default: &Material) -> Vec<Material> {
        self.materials = vec![default.clone()];
        let mut used = Vec::new();
        let root = self.lookup(tree, 0, &mut used);
        used.sort_unstable();
        used.dedup();
        if let [only] = used[..] {
            self.materials.swap(0, only);
            self.materials.truncate(1);
        }
        let body = if self.materials.len() > 1 {
            let lim = self.numbers.num(MAX_COORD);
            format!("{root}(clamp(p, vec3(-{lim}), vec3({lim}))).y")
        } else {
            "0.0".to_string()
        };
        let _ = write!(self.code, "fn material_id(p: vec3<f32>) -> f32 {{\n    return {body};\n}}\n\n");
        std::mem::take(&mut self.materials)
    }

    /// The functions generated so far.
    pub fn into_code(self) -> String {
        self.code
    }

    fn fresh(&mut self, prefix: &str) -> String {
        self.count += 1;
        format!("{prefix}{}", self.count)
    }

    fn func(&mut self, name: &str, body: &str) {
        let _ = write!(self.code, "fn {name}(p: vec3<f32>) -> f32 {{\n{body}}}\n\n");
    }

    /// The function computing `s`'s distance (generated once per shared node).
    fn node(&mut self, s: &Sdf) -> String {
        let key = Arc::as_ptr(s.shared());
        if let Some(name) = self.names.get(&key) {
            return name.clone();
        }
        let body = self.body(s);
        let name = self.fresh("d");
        self.func(&name, &body);
        self.names.insert(key, name.clone());
        name
    }

    fn body(&mut self, s: &Sdf) -> String {
        let ret = |e: String| format!("    return {e};\n");
        match s.node() {
            Node::Primitive(p) => ret(self.primitive(p, "p")),
            Node::Union(c) | Node::Intersect(c) => {
                let op = if matches!(s.node(), Node::Union(_)) { "min" } else { "max" };
                let names: Vec<String> = c.iter().map(|c| self.node(c)).collect();
                let mut b = format!("    var d: f32 = {}(p);\n", names[0]);
                for n in &names[1..] {
                    let _ = writeln!(b, "    d = {op}(d, {n}(p));");
                }
                b + "    return d;\n"
            }
            Node::Difference(a, b) => {
                let (a, b) = (self.node(a), self.node(b));
                ret(format!("max({a}(p), -{b}(p))"))
            }
            Node::Smooth { blend, a, b, k } => {
                let (a, b) = (self.node(a), self.node(b));
                let (k, inv) = (self.numbers.num(*k), self.numbers.num(1.0 / *k));
                ret(match blend {
                    Blend::Union => format!("smooth_min({a}(p), {b}(p), {k}, {inv})"),
                    Blend::Intersect => format!("smooth_max({a}(p), {b}(p), {k}, {inv})"),
                    Blend::Difference => format!("smooth_max({a}(p), -{b}(p), {k}, {inv})"),
                })
            }
            Node::Rigid { child, offset, .. } if let Node::Primitive(Primitive::Sphere { r }) = *child.node() => {
                // The CPU's `sphere_at`: a sphere is the same under any rotation, and a planet under
                // the camera keeps its cancellation in f64 (k = |c|² − r²). Which form applies
                // depends on the numbers, so the GPU's code holds both and a number chooses.
                let c = self.numbers.vec3(*offset);
                let rr = self.numbers.num(r);
                let far = r >= 0.5 * offset.length();
                let k = self.numbers.num(offset.length_squared() - r * r);
                if self.numbers.is_inline() {
                    return ret(if far {
                        format!("sphere_far(p, {c}, {rr}, {k})")
                    } else {
                        format!("length(p - {c}) - {rr}")
                    });
                }
                let pick = self.numbers.num(if far { 1.0 } else { 0.0 });
                ret(format!("select(length(p - {c}) - {rr}, sphere_far(p, {c}, {rr}, {k}), {pick} > 0.5)"))
            }
            Node::Rigid { child, rot, offset } => {
                let f = self.node(child);
                ret(format!("{f}({})", self.rigid_map(rot, *offset)))
            }
            Node::Scale { child, s } => {
                let f = self.node(child);
                let (s, inv) = (self.numbers.num(*s), self.numbers.num(1.0 / *s));
                ret(format!("{f}(p * {inv}) * {s}"))
            }
            Node::ScaleXyz { child, s } if let Some((prim, offset)) = scaled_primitive(child, *s) => {
                let at = if offset == DVec3::ZERO {
                    "p".to_string()
                } else {
                    format!("(p - {})", self.numbers.vec3(offset))
                };
                ret(self.primitive(&prim, &at))
            }
            Node::ScaleXyz { child, s } => {
                let f = self.node(child);
                let inv = self.numbers.vec3(DVec3::ONE / *s);
                let m = self.numbers.num(s.min_element());
                ret(format!("{f}(p * {inv}) * {m}"))
            }
            Node::Repeat { child, period } => self.repeat(child, *period),
            Node::Mirror { child, axes } => {
                let f = self.node(child);
                ret(format!("{f}({})", mirror_map(*axes)))
            }
            Node::Round { child, r } => {
                let (f, r) = (self.node(child), self.numbers.num(*r));
                ret(format!("{f}(p) - {r}"))
            }
            Node::Shell { child, thickness } => {
                let (f, th) = (self.node(child), self.numbers.num(*thickness));
                ret(format!("abs({f}(p)) - {th}"))
            }
            Node::Twist { child, k } => {
                let ring = WarpRing::of(child, (0, 2), 1);
                self.warp(child, *k, ring, "twist_point", "length(p.xz)", "p.y", "twist_correct")
            }
            Node::Bend { child, k } => {
                let ring = WarpRing::of(child, (0, 1), 2);
                self.warp(child, *k, ring, "bend_point", "length(p.xy)", "p.z", "warp_correct")
            }
            Node::Material { child, .. } => {
                let f = self.node(child);
                ret(format!("{f}(p)"))
            }
        }
    }

    /// A twist or bend: the child at the warped point, corrected, raised to its ring.
    #[allow(clippy::too_many_arguments)]
    fn warp(
        &mut self,
        child: &Sdf,
        k: f64,
        ring: Option<WarpRing>,
        map: &str,
        rho: &str,
        height: &str,
        correct: &str,
    ) -> String {
        let f = self.node(child);
        let k = self.numbers.num(k);
        let mut b = format!("    let rho: f32 = {rho};\n    let d: f32 = {correct}({f}({map}(p, {k})), rho, {k});\n");
        match ring {
            Some(r) => {
                let c = self.numbers.vec2(r.centre);
                let h = self.numbers.vec2(r.half);
                let sh = self.numbers.vec2(r.shell);
                let _ = writeln!(b, "    return max(d, warp_ring(p, rho, {height}, {c}, {h}, {sh}));");
            }
            None => b.push_str("    return d;\n"),
        }
        b
    }

    /// The CPU's exact repetition: the point's own cell and the near neighbour on each axis.
    fn repeat(&mut self, child: &Sdf, period: DVec3) -> String {
        let f = self.node(child);
        let axes: Vec<usize> = (0..3).filter(|&a| period[a] > 0.0).collect();
        let xyz = ["x", "y", "z"];
        let mut b = String::from("    var q: vec3<f32> = p;\n");
        let mut per = Vec::new();
        for &a in &axes {
            let n = self.numbers.num(period[a]);
            let _ = writeln!(b, "    q.{} = repeat_axis(p.{}, {n});", xyz[a], xyz[a]);
            per.push(n);
        }
        b.push_str("    var d: f32 = ");
        let _ = writeln!(b, "{f}(q);");
        for combo in 1..(1usize << axes.len()) {
            b.push_str("    {\n        var n: vec3<f32> = q;\n");
            for (bit, &a) in axes.iter().enumerate() {
                if combo & (1 << bit) != 0 {
                    let c = xyz[a];
                    let _ = writeln!(b, "        n.{c} = q.{c} - {} * sign_nonzero(q.{c});", per[bit]);
                }
            }
            let _ = writeln!(b, "        d = min(d, {f}(n));\n    }}");
        }
        b + "    return d;\n"
    }

    fn rigid_map(&mut self, rot: &DMat3, offset: DVec3) -> String {
        let off = self.numbers.vec3(offset);
        // Exported code drops an identity rotation; the GPU's keeps it, so that an animated
        // rotation passing through zero does not change the code (and recompile the pipeline).
        if *rot == DMat3::IDENTITY && self.numbers.is_inline() {
            return format!("p - {off}");
        }
        // local = rotᵀ·(p − offset): the dot products with rot's columns.
        let (x, y, z) = (self.numbers.vec3(rot.x_axis), self.numbers.vec3(rot.y_axis), self.numbers.vec3(rot.z_axis));
        format!("vec3(dot({x}, p - {off}), dot({y}, p - {off}), dot({z}, p - {off}))")
    }

    /// A primitive's distance at the point expression `at`.
    fn primitive(&mut self, prim: &Primitive, at: &str) -> String {
        let n = &mut *self.numbers;
        match *prim {
            Primitive::Sphere { r } => format!("length({at}) - {}", n.num(r)),
            Primitive::Box { half } => format!("sd_box({at}, {})", n.vec3(half)),
            Primitive::RoundBox { half, r } => {
                format!("sd_box({at}, {}) - {}", n.vec3(half - DVec3::splat(r)), n.num(r))
            }
            Primitive::Cylinder { r, half_h } => {
                format!("sd_capped_cylinder(({at}).y, length(({at}).xz), {}, {})", n.num(r), n.num(half_h))
            }
            Primitive::Capsule { a, b, r } => {
                let ba = b - a;
                let inv = if ba.length_squared() > 0.0 { 1.0 / ba.length_squared() } else { 0.0 };
                format!("sd_capsule({at}, {}, {}, {}, {})", n.vec3(a), n.vec3(ba), n.num(inv), n.num(r))
            }
            Primitive::Torus { major, minor } => format!("sd_torus({at}, {}, {})", n.num(major), n.num(minor)),
            Primitive::Plane { normal, offset } => format!("dot({at}, {}) - {}", n.vec3(normal), n.num(offset)),
            Primitive::Octahedron { s } => format!("sd_octahedron({at}, {})", n.num(s)),
            Primitive::Ellipsoid { radii } => {
                // Leaf::Ellipsoid: the two cylinders around it, then the min-factor bound.
                let around = |n: &mut Numbers, axis: usize| {
                    let r = (0..3).filter(|&a| a != axis).map(|a| radii[a]).fold(0.0, f64::max);
                    let (along, across) = [("x", "yz"), ("y", "xz"), ("z", "xy")][axis];
                    format!(
                        "sd_capped_cylinder(({at}).{along}, length(({at}).{across}), {}, {})",
                        n.num(r),
                        n.num(radii[axis])
                    )
                };
                let flat = around(n, radii.min_position());
                let long = around(n, radii.max_position());
                let inv = n.vec3(DVec3::ONE / radii);
                let scale = n.num(radii.min_element());
                format!("max(max({flat}, {long}), (length(({at}) * {inv}) - 1.0) * {scale})")
            }
            Primitive::Cone { angle, height } => {
                let (qx, qy) = (height * angle.tan(), -height);
                let inv_qq = 1.0 / (qx * qx + qy * qy);
                format!(
                    "sd_cone({at}, {}, {}, {}, {}, {})",
                    n.num(height),
                    n.num(qx),
                    n.num(qy),
                    n.num(inv_qq),
                    n.num(1.0 / qx)
                )
            }
        }
    }

    /// The lookup of `s` inside material `current`: a function returning (distance, id), the
    /// shader twin of `compile::material::build`.
    fn lookup(&mut self, s: &Sdf, current: usize, used: &mut Vec<usize>) -> String {
        let name = self.fresh("m");
        let body = match s.node() {
            Node::Material { child, material } => {
                let id = match self.materials.iter().position(|m| m == material) {
                    Some(i) => i,
                    None => {
                        self.materials.push(material.clone());
                        self.materials.len() - 1
                    }
                };
                format!("    return {}(p);\n", self.lookup(child, id, used))
            }
            Node::Primitive(_) => {
                used.push(current);
                let f = self.node(s);
                format!("    return vec2({f}(p), {current}.0);\n")
            }
            Node::Rigid { child, rot, offset } => {
                let inner = self.lookup(child, current, used);
                format!("    return {inner}({});\n", self.rigid_map(rot, *offset))
            }
            Node::Mirror { child, axes } => {
                let inner = self.lookup(child, current, used);
                format!("    return {inner}({});\n", mirror_map(*axes))
            }
            Node::Scale { child, s: k } => {
                let inner = self.lookup(child, current, used);
                let (k, inv) = (self.numbers.num(*k), self.numbers.num(1.0 / *k));
                format!("    let m: vec2<f32> = {inner}(p * {inv});\n    return vec2(m.x * {k}, m.y);\n")
            }
            Node::Union(c) | Node::Intersect(c) => {
                let cmp = if matches!(s.node(), Node::Union(_)) { "<" } else { ">" };
                let fs: Vec<String> = c.iter().map(|c| self.lookup(c, current, used)).collect();
                let mut b = format!("    var m: vec2<f32> = {}(p);\n", fs[0]);
                for f in &fs[1..] {
                    let _ =
                        writeln!(b, "    let m{0}: vec2<f32> = {f}(p);\n    if (m{0}.x {cmp} m.x) {{ m = m{0}; }}", f);
                }
                b + "    return m;\n"
            }
            Node::Difference(a, b) => {
                let (fa, fb) = (self.lookup(a, current, used), self.lookup(b, current, used));
                format!(
                    "    let a: vec2<f32> = {fa}(p);\n    let b: vec2<f32> = {fb}(p);\n    if (-b.x > a.x) {{ return vec2(-b.x, b.y); }}\n    return a;\n"
                )
            }
            Node::Smooth { blend, a, b, k } => {
                let (fa, fb) = (self.lookup(a, current, used), self.lookup(b, current, used));
                let (k, inv) = (self.numbers.num(*k), self.numbers.num(1.0 / *k));
                let (d, pick) = match blend {
                    Blend::Union => (format!("smooth_min(a.x, b.x, {k}, {inv})"), "b.x < a.x"),
                    Blend::Intersect => (format!("smooth_max(a.x, b.x, {k}, {inv})"), "b.x > a.x"),
                    Blend::Difference => (format!("smooth_max(a.x, -b.x, {k}, {inv})"), "-b.x > a.x"),
                };
                format!(
                    "    let a: vec2<f32> = {fa}(p);\n    let b: vec2<f32> = {fb}(p);\n    return vec2({d}, select(a.y, b.y, {pick}));\n"
                )
            }
            // Every other node maps space around one child: the distance is the node's own, the
            // id the child's at the point the node maps `p` to.
            _ => {
                let dist = self.node(s);
                let child = s.children()[0].clone();
                let inner = self.lookup(&child, current, used);
                let map = self.point_map(s);
                format!("    return vec2({dist}(p), {inner}({map}).y);\n")
            }
        };
        let _ = write!(self.code, "fn {name}(p: vec3<f32>) -> vec2<f32> {{\n{body}}}\n\n");
        name
    }

    /// For a node with one child, the point at which it evaluates that child.
    fn point_map(&mut self, s: &Sdf) -> String {
        match s.node() {
            Node::Rigid { rot, offset, .. } => self.rigid_map(rot, *offset),
            Node::Scale { s, .. } => format!("p * {}", self.numbers.num(1.0 / *s)),
            Node::ScaleXyz { s, .. } => format!("p * {}", self.numbers.vec3(DVec3::ONE / *s)),
            Node::Repeat { period, .. } => {
                let axis = |n: &mut Numbers, a: usize, c: &str| {
                    if period[a] > 0.0 { format!("repeat_axis(p.{c}, {})", n.num(period[a])) } else { format!("p.{c}") }
                };
                let (x, y, z) = (axis(self.numbers, 0, "x"), axis(self.numbers, 1, "y"), axis(self.numbers, 2, "z"));
                format!("vec3({x}, {y}, {z})")
            }
            Node::Mirror { axes, .. } => mirror_map(*axes),
            Node::Twist { k, .. } => format!("twist_point(p, {})", self.numbers.num(*k)),
            Node::Bend { k, .. } => format!("bend_point(p, {})", self.numbers.num(*k)),
            _ => "p".to_string(),
        }
    }
}

fn mirror_map(axes: [bool; 3]) -> String {
    let c = |on: bool, a: &str| if on { format!("abs(p.{a})") } else { format!("p.{a}") };
    format!("vec3({}, {}, {})", c(axes[0], "x"), c(axes[1], "y"), c(axes[2], "z"))
}
