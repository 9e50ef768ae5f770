//! Camera-relative evaluation: the tree of `s.translate(v)` with the translation pushed down to
//! the leaves and fused with their own offsets, in f64, at compile time.
//!
//! Rendering evaluates the scene around the camera (v = −eye): a point near the camera is a small
//! number, and an object 1e5 units from the origin but near the camera keeps f32's precision,
//! because the large offsets cancel in f64 before anything is rounded to the lane type.

use super::{Node, Primitive, Sdf};
use glam::{DMat3, DVec3};

/// The shape moved by `v`, with the move folded into the tree.
pub fn relocate(s: &Sdf, v: DVec3) -> Sdf {
    if v == DVec3::ZERO {
        return s.clone();
    }
    let node = match s.node() {
        Node::Union(c) => Node::Union(c.iter().map(|c| relocate(c, v)).collect()),
        Node::Intersect(c) => Node::Intersect(c.iter().map(|c| relocate(c, v)).collect()),
        Node::Difference(a, b) => Node::Difference(relocate(a, v), relocate(b, v)),
        Node::Smooth { blend, a, b, k } => Node::Smooth { blend: *blend, a: relocate(a, v), b: relocate(b, v), k: *k },
        Node::Material { child, material } => Node::Material { child: relocate(child, v), material: material.clone() },
        Node::Round { child, r } => Node::Round { child: relocate(child, v), r: *r },
        Node::Shell { child, thickness } => Node::Shell { child: relocate(child, v), thickness: *thickness },
        // world = rot·local + offset, then + v.
        Node::Rigid { child, rot, offset } => Node::Rigid { child: child.clone(), rot: *rot, offset: *offset + v },
        // f((p − v) / s)·s: the child moves by v / s.
        Node::Scale { child, s } => Node::Scale { child: relocate(child, v / *s), s: *s },
        Node::ScaleXyz { child, s } => Node::ScaleXyz { child: relocate(child, v / *s), s: *s },
        Node::Primitive(Primitive::Plane { normal, offset }) => {
            Node::Primitive(Primitive::Plane { normal: *normal, offset: offset + normal.dot(v) })
        }
        // Leaves and operations defined about the origin (repeat, mirror, twist, bend) move whole.
        _ => Node::Rigid { child: s.clone(), rot: DMat3::IDENTITY, offset: v },
    };
    Sdf::new(node)
}

/// The tree in the axes of the rotation its root turns it by, and that rotation: where `s`
/// (below its materials) is a rigid motion `rot`, `offset` that turns, the returned tree at `u`
/// is `s` at `rot·u`; otherwise `s` itself and the identity. Rays turned by `rotᵀ` then march a
/// tree that turns no point, where `s` turns every point it is evaluated at (the article's Part
/// 6 turns its whole scene: a 3×3 product and a closure call every evaluation).
pub fn unturn(s: &Sdf) -> (Sdf, DMat3) {
    match s.node() {
        Node::Material { child, material } => {
            let (child, rot) = unturn(child);
            (Sdf::new(Node::Material { child, material: material.clone() }), rot)
        }
        // s(p) = child(rotᵀ·(p − offset)), so s(rot·u) = child(u − rotᵀ·offset).
        Node::Rigid { child, rot, offset } if *rot != DMat3::IDENTITY => {
            (relocate(child, rot.transpose() * *offset), *rot)
        }
        _ => (s.clone(), DMat3::IDENTITY),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::V3;
    use crate::sdf::{box3, cylinder, sphere};
    use crate::{Material, compile};

    /// A scene turned as a whole, moved and given a material: the unturned tree at `u` is the
    /// tree at `rot·u`, and a tree that does not turn comes back as it is.
    #[test]
    fn an_unturned_tree_is_the_tree_at_turned_points() {
        let v = DVec3::new;
        let nut = box3(v(0.9, 0.9, 0.9)).expect("valid").difference(&cylinder(0.5, 1.0).expect("valid"));
        let ball = sphere(0.3).and_then(|s| s.translate(v(1.4, 0.0, 0.0))).expect("valid");
        let turned = Sdf::union_all(&[nut, ball])
            .expect("non-empty")
            .rotate(v(0.3, 1.0, 0.2), 1.1)
            .and_then(|s| s.translate(v(0.5, -2.0, 3.0)))
            .expect("valid")
            .material(Material::article());
        let tree = relocate(&crate::simplify(&turned), v(-8.0, -5.0, -7.0));
        let (unturned, rot) = unturn(&tree);
        assert_ne!(rot, DMat3::IDENTITY);
        assert!(matches!(unturned.node(), Node::Material { .. }));
        let (f, g) = (compile::<f64>(&tree), compile::<f64>(&unturned));
        for i in 0..500 {
            let a = i as f64 * 0.731;
            let u = v(3.0 * a.sin(), (i % 13) as f64 * 0.4 - 2.6, 2.0 * (1.3 * a).cos()) + v(-8.0, 3.0, -4.0);
            let (d, e) = (f(&V3::splat(rot * u)), g(&V3::splat(u)));
            assert!((d - e).abs() < 1e-12, "at {u}: {d} against {e}");
        }
        let still = box3(v(1.0, 1.0, 1.0)).and_then(|b| b.translate(v(1.0, 0.0, 0.0))).expect("valid");
        let (same, rot) = unturn(&still);
        assert_eq!((same, rot), (still, DMat3::IDENTITY));
    }
}
