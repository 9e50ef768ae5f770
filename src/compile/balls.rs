//! Unions of spheres of one radius, fused: `min |q − cᵢ| − r` is `√(min |q − cᵢ|²) − r`, one
//! square root and one closure call for the whole group instead of one each. The square root is
//! correctly rounded and monotonic and the subtraction of one `r` is monotonic, so the fused form
//! gives the very bits the spheres one by one give; only the cost changes (six balls of the
//! article's Part 6, 16 lanes: 35 ns an evaluation as six closures, 16 fused).

use crate::lanes::{Real, V3};
use crate::sdf::{Node, Primitive, Sdf};
use glam::DVec3;

/// The centre and radius of a sphere that compiles to the plain form `|q − c| − r`: a sphere
/// primitive, moved (its rotation is moot) and given materials, but not one large next to its
/// distance from the origin, which compiles to a cancellation-free form of its own.
fn ball(s: &Sdf) -> Option<(DVec3, f64)> {
    match s.node() {
        Node::Material { child, .. } => ball(child),
        Node::Primitive(Primitive::Sphere { r }) => Some((DVec3::ZERO, *r)),
        Node::Rigid { child, offset, .. } => match child.node() {
            Node::Primitive(Primitive::Sphere { r }) if *r < 0.5 * offset.length() => Some((*offset, *r)),
            _ => None,
        },
        _ => None,
    }
}

/// The union's children split into fused groups (two or more spheres of one radius) and the
/// rest, in their order.
pub(super) fn fuse_balls<T: Real>(children: &[Sdf]) -> (Vec<Balls<T>>, Vec<&Sdf>) {
    let mut groups: Vec<(u64, Vec<DVec3>)> = Vec::new();
    for (c, r) in children.iter().filter_map(ball) {
        match groups.iter_mut().find(|(bits, _)| *bits == r.to_bits()) {
            Some((_, centres)) => centres.push(c),
            None => groups.push((r.to_bits(), vec![c])),
        }
    }
    groups.retain(|(_, centres)| centres.len() >= 2);
    let fused = |s: &Sdf| ball(s).is_some_and(|(_, r)| groups.iter().any(|(bits, _)| *bits == r.to_bits()));
    let rest = children.iter().filter(|s| !fused(s)).collect();
    let balls = groups
        .into_iter()
        .map(|(bits, centres)| Balls {
            centres: centres.into_iter().map(V3::splat).collect(),
            r: T::splat(f64::from_bits(bits)),
        })
        .collect();
    (balls, rest)
}

/// Spheres of radius `r` at `centres`, evaluated in the union's closure.
pub(super) struct Balls<T: Real> {
    centres: Vec<V3<T>>,
    r: T,
}

impl<T: Real> Balls<T> {
    /// The distance to the nearest of the spheres at `p`.
    #[inline(always)]
    pub fn eval(&self, p: &V3<T>) -> T {
        let mut nearest = T::splat(f64::INFINITY);
        for c in &self.centres {
            let q = *p - *c;
            nearest = nearest.min(q.dot(q));
        }
        nearest.sqrt() - self.r
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::compile;
    use crate::compile::same_bits::{assert_union_is_minimum, for_every_lane_type};
    use crate::sdf::{box3, sphere};

    /// Equal spheres fused, the odd one and the box left alone.
    fn scene() -> Vec<Sdf> {
        let ball = |r: f64, c: [f64; 3]| sphere(r).and_then(|s| s.translate(DVec3::from(c))).expect("valid");
        vec![
            ball(0.3, [1.0, 0.0, 0.0]),
            box3(DVec3::new(0.5, 0.2, 0.4)).expect("valid"),
            ball(0.3, [-1.0, 0.2, 0.0]),
            ball(0.45, [0.0, 1.2, 0.3]),
            sphere(0.3).expect("valid"),
            ball(0.3, [0.0, 0.0, -0.9]),
        ]
    }

    #[test]
    fn equal_spheres_are_grouped_the_rest_kept_in_order() {
        let children = scene();
        let (groups, rest) = fuse_balls::<f32>(&children);
        assert_eq!(groups.len(), 1);
        assert_eq!(rest.len(), 2);
        assert!(std::ptr::eq(rest[0], &children[1]) && std::ptr::eq(rest[1], &children[3]));
    }

    /// The fused union gives the bits the spheres one by one give, in every lane type.
    fn same_bits<T: Real>() {
        let children = scene();
        let union = compile::<T>(&Sdf::union_all(&children).expect("non-empty"));
        let points = (0..2000).map(|i| {
            let a = i as f64 * 0.618;
            DVec3::new(2.0 * a.sin(), (i % 17) as f64 * 0.2 - 1.6, 1.5 * (1.7 * a).cos())
        });
        assert_union_is_minimum(&union, &children, points, "fused union");
    }

    #[test]
    fn fused_spheres_give_the_same_bits() {
        for_every_lane_type!(same_bits);
    }
}
