//! Tree simplification before compiling: fuse consecutive rigid motions, scales and twists, drop
//! identity operations, flatten unions and intersections, keep the innermost material only, and
//! push warps and non-uniform scales down to the shapes they act on.
//!
//! A warp or a non-uniform scale of a union (or an intersection, a difference, a material) is the
//! union of the warped or scaled children, exactly: each one's correction is an increasing, odd
//! function of its child's value, so it commutes with `min`, `max` and negation. Pushed down,
//! each child gets its own bound: a ring about the warp's axis around that child alone instead of
//! around all of them, and the exact box or ellipsoid bound for a scaled box or sphere instead of
//! the min-factor one. Far from its own child a warped child then steps like the ring does, where
//! under the whole union its steps had shrunk with the radius of the farthest child.

use super::{Node, Sdf};
use glam::{DMat3, DVec3};

/// Returns an equivalent tree with fewer nodes: the same surfaces, the distances identical up to
/// rounding except under pushed-down warps and scales, where they are as large or larger (each
/// child's own bound, still never above the true distance).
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
        Node::Scale { child, s } => Some(uniform_scale(simplify(child), *s)),
        Node::ScaleXyz { child, s } => Some(scale_xyz(simplify(child), *s)),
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
        Node::Twist { child, k } => Some(twist(simplify(child), *k)),
        Node::Bend { child, k } => Some(bend(simplify(child), *k)),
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

/// Pushes `wrap` (a warp or a scale, which commutes with `min`, `max`, negation and materials)
/// down through unions, intersections, differences and materials, applying `leaf` to the rest.
fn push_down(child: Sdf, wrap: &dyn Fn(Sdf) -> Sdf, leaf: &dyn Fn(Sdf) -> Sdf) -> Sdf {
    let each = |c: &[Sdf]| c.iter().map(|c| wrap(c.clone())).collect::<Vec<_>>();
    let pushed = match child.node() {
        Node::Union(c) => Sdf::union_all(&each(c)),
        Node::Intersect(c) => Sdf::intersect_all(&each(c)),
        Node::Difference(a, b) => Some(wrap(a.clone()).difference(&wrap(b.clone()))),
        Node::Material { child: inner, material } => Some(wrap(inner.clone()).material(material.clone())),
        _ => None,
    };
    pushed.unwrap_or_else(|| leaf(child))
}

/// A twist of a simplified child: twists about the same axis add up (`R(−k₁y)·R(−k₂y)` is
/// `R(−(k₁ + k₂)y)`, and one shear of (k₁ + k₂)ρ bounds it far better than the product of two).
fn twist(child: Sdf, k: f64) -> Sdf {
    if k == 0.0 {
        return child;
    }
    push_down(child, &|c| twist(c, k), &|c| match c.node() {
        Node::Twist { child: inner, k: k2 } => twist(inner.clone(), k + k2),
        _ => Sdf::new(Node::Twist { child: c, k }),
    })
}

/// A bend of a simplified child (two bends do not fuse: the inner one's angle follows the outer
/// one's rotated x).
fn bend(child: Sdf, k: f64) -> Sdf {
    if k == 0.0 {
        return child;
    }
    push_down(child, &|c| bend(c, k), &|c| Sdf::new(Node::Bend { child: c, k }))
}

/// A non-uniform scale of a simplified child: scales multiply, and a scale by one factor on every
/// axis is a uniform one.
fn scale_xyz(child: Sdf, s: DVec3) -> Sdf {
    if s.x == s.y && s.y == s.z {
        return uniform_scale(child, s.x);
    }
    push_down(child, &|c| scale_xyz(c, s), &|c| match c.node() {
        Node::ScaleXyz { child: inner, s: s2 } => scale_xyz(inner.clone(), s * *s2),
        Node::Scale { child: inner, s: s2 } => scale_xyz(inner.clone(), s * *s2),
        _ => Sdf::new(Node::ScaleXyz { child: c, s }),
    })
}

/// A uniform scale of a simplified child: scales multiply, a scale by 1 disappears.
fn uniform_scale(child: Sdf, s: f64) -> Sdf {
    match child.node() {
        _ if s == 1.0 => child,
        Node::Scale { child: inner, s: s2 } => uniform_scale(inner.clone(), s * s2),
        _ => Sdf::new(Node::Scale { child, s }),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::compile;
    use crate::sdf::{box3, sphere, torus};

    fn off_axis() -> (Sdf, Sdf) {
        let a = sphere(0.3).unwrap().translate(DVec3::new(2.0, 0.5, 0.0)).unwrap();
        let b = box3(DVec3::new(0.2, 0.4, 0.1)).unwrap().translate(DVec3::new(-0.5, 0.0, 1.5)).unwrap();
        (a, b)
    }

    #[test]
    fn warps_and_scales_reach_the_shapes_they_act_on() {
        let (a, b) = off_axis();
        let twisted = simplify(&a.union(&b).twist(0.7).unwrap().twist(0.5).unwrap());
        let Node::Union(children) = twisted.node() else { panic!("a twist of a union stays a twist: {twisted:?}") };
        for c in children {
            // Two twists about one axis are one twist by their sum.
            assert!(matches!(c.node(), Node::Twist { k, .. } if (*k - 1.2).abs() < 1e-12), "{c:?}");
        }
        let bent = simplify(&a.difference(&b).bend(0.4).unwrap());
        let Node::Difference(x, y) = bent.node() else { panic!("{bent:?}") };
        assert!(matches!((x.node(), y.node()), (Node::Bend { .. }, Node::Bend { .. })));
        let s = DVec3::new(1.0, 0.05, 2.0);
        let scaled = simplify(&sphere(1.0).unwrap().union(&torus(1.0, 0.2).unwrap()).scale_xyz(s).unwrap());
        let Node::Union(children) = scaled.node() else { panic!("{scaled:?}") };
        assert!(children.iter().all(|c| matches!(c.node(), Node::ScaleXyz { .. })));
        let twice = simplify(&sphere(1.0).unwrap().scale_xyz(s).unwrap().scale_xyz(s).unwrap());
        assert!(matches!(twice.node(), Node::ScaleXyz { s: got, .. } if *got == s * s), "{twice:?}");
    }

    #[test]
    fn pushed_down_trees_keep_the_surfaces_and_bound_them_at_least_as_tightly() {
        let (a, b) = off_axis();
        let trees = [
            a.union(&b).twist(0.9).unwrap().twist(-0.4).unwrap(),
            a.intersect(&b.union(&a)).bend(0.6).unwrap(),
            a.difference(&b).scale_xyz(DVec3::new(0.5, 2.0, 0.1)).unwrap(),
        ];
        let mut x = 0x2545_F491_4F6C_DD1Du64;
        let mut next = || {
            x ^= x << 13;
            x ^= x >> 7;
            x ^= x << 17;
            (x >> 11) as f64 / (1u64 << 53) as f64 * 8.0 - 4.0
        };
        for tree in trees {
            let (before, after) = (compile::<f64>(&tree), compile::<f64>(&simplify(&tree)));
            for _ in 0..4000 {
                let p = crate::lanes::V3::new(next(), next(), next());
                let (d0, d1) = (before(&p), after(&p));
                if d0.abs() > 1e-9 {
                    assert_eq!(d0 > 0.0, d1 > 0.0, "inside and outside swapped at {p:?}: {d0} then {d1}");
                    assert!(d1.abs() >= d0.abs() * (1.0 - 1e-9), "looser after simplifying at {p:?}: {d0} then {d1}");
                }
            }
        }
    }
}
