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
