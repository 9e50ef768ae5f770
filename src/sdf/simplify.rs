//! Tree simplification before compiling: fuse consecutive rigid motions and scales, drop identity
//! operations, flatten unions and intersections, keep the innermost material only.

use super::{Node, Sdf};
use glam::{DMat3, DVec3};

/// Returns an equivalent tree with fewer nodes (the distances are identical up to rounding).
pub fn simplify(s: &Sdf) -> Sdf {
    let out = match s.node() {
        Node::Primitive(_) => return s.clone(),
        Node::Union(c) => Sdf::union_all(&c.iter().map(simplify).collect::<Vec<_>>()),
        Node::Intersect(c) => Sdf::intersect_all(&c.iter().map(simplify).collect::<Vec<_>>()),
        Node::Difference(a, b) => {
            // (a − b) − c is a − (b ∪ c): one max instead of two.
            let (a, b) = (simplify(a), simplify(b));
            Some(match a.node() {
                Node::Difference(a0, b0) => {
                    a0.difference(&Sdf::union_all(&[b0.clone(), b]).unwrap_or_else(|| a.clone()))
                }
                _ => a.difference(&b),
            })
        }
        Node::Smooth { blend, a, b, k } => {
            Some(Sdf::new(Node::Smooth { blend: *blend, a: simplify(a), b: simplify(b), k: *k }))
        }
        Node::Rigid { child, rot, offset } => Some(rigid(simplify(child), *rot, *offset)),
        Node::Scale { child, s } => {
            let child = simplify(child);
            Some(match child.node() {
                _ if *s == 1.0 => child,
                Node::Scale { child: inner, s: s2 } => Sdf::new(Node::Scale { child: inner.clone(), s: s * s2 }),
                _ => Sdf::new(Node::Scale { child, s: *s }),
            })
        }
        Node::ScaleXyz { child, s } => Some(Sdf::new(Node::ScaleXyz { child: simplify(child), s: *s })),
        Node::Repeat { child, period } => Some(Sdf::new(Node::Repeat { child: simplify(child), period: *period })),
        Node::Mirror { child, axes } => {
            Some(if axes.iter().any(|&a| a) { simplify(child).mirror(*axes) } else { simplify(child) })
        }
        Node::Round { child, r } => {
            Some(if *r == 0.0 { simplify(child) } else { Sdf::new(Node::Round { child: simplify(child), r: *r }) })
        }
        Node::Shell { child, thickness } => {
            Some(Sdf::new(Node::Shell { child: simplify(child), thickness: *thickness }))
        }
        Node::Twist { child, k } => {
            Some(if *k == 0.0 { simplify(child) } else { Sdf::new(Node::Twist { child: simplify(child), k: *k }) })
        }
        Node::Bend { child, k } => {
            Some(if *k == 0.0 { simplify(child) } else { Sdf::new(Node::Bend { child: simplify(child), k: *k }) })
        }
        Node::Material { child, material } => {
            let child = simplify(child);
            Some(match child.node() {
                Node::Material { .. } => child,
                _ => child.material(material.clone()),
            })
        }
    };
    out.unwrap_or_else(|| s.clone())
}

/// `Rigid(Rigid(c, r1, o1), r2, o2)` is `Rigid(c, r2·r1, r2·o1 + o2)`; the identity disappears.
fn rigid(child: Sdf, rot: DMat3, offset: DVec3) -> Sdf {
    let (child, rot, offset) = match child.node() {
        Node::Rigid { child: inner, rot: r1, offset: o1 } => (inner.clone(), rot * *r1, rot * *o1 + offset),
        _ => (child, rot, offset),
    };
    if rot.abs_diff_eq(DMat3::IDENTITY, 1e-15) && offset == DVec3::ZERO {
        child
    } else {
        Sdf::new(Node::Rigid { child, rot, offset })
    }
}
