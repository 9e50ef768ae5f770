//! Prune boxes: for a node, a box B and a factor κ ≤ 1 with f(p) ≥ κ·dist(p, B) wherever p lies
//! outside B. A union can then skip a child whose κ·dist(p, B) is already at least the running
//! minimum: the result is bit-for-bit the same as evaluating it, only cheaper.

use super::domain::WarpRing;
use super::{Aabb, Blend, Node, Primitive, Sdf};
use glam::DVec3;

/// A prune box and its factor.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PruneBox {
    /// The box.
    pub aabb: Aabb,
    /// f ≥ κ·dist(p, box) outside the box.
    pub kappa: f64,
}

impl PruneBox {
    fn grown(self, r: f64) -> PruneBox {
        PruneBox { aabb: self.aabb.expand(r / self.kappa), kappa: self.kappa }
    }
    fn volume(&self) -> f64 {
        let e = self.aabb.max - self.aabb.min;
        e.x * e.y * e.z
    }
}

/// The prune box of `s`, if it has a finite one.
pub fn prune_box(s: &Sdf) -> Option<PruneBox> {
    let b = match s.node() {
        Node::Primitive(Primitive::Plane { .. }) => return None,
        Node::Primitive(Primitive::Ellipsoid { radii }) => {
            // (|p/r| − 1)·r_min ≥ (r_min/r_max)·(|p| − r_max) ≥ (r_min/r_max)·dist(p, cube(r_max)).
            let (lo, hi) = (radii.min_element(), radii.max_element());
            PruneBox { aabb: Aabb::centered(DVec3::splat(hi)), kappa: lo / hi }
        }
        // Exact distances are at least the distance to the shape's bounding box.
        Node::Primitive(_) => PruneBox { aabb: s.bounds(), kappa: 1.0 },
        Node::Union(c) => {
            let boxes: Option<Vec<PruneBox>> = c.iter().map(prune_box).collect();
            let boxes = boxes?;
            let kappa = boxes.iter().map(|b| b.kappa).fold(1.0, f64::min);
            let aabb = boxes.iter().map(|b| b.aabb).reduce(|a, b| a.union(&b))?;
            PruneBox { aabb, kappa }
        }
        // max(a, b, …) ≥ each child: any child's box will do; take the smallest.
        Node::Intersect(c) => c.iter().filter_map(prune_box).min_by(|a, b| a.volume().total_cmp(&b.volume()))?,
        Node::Difference(a, _) => prune_box(a)?,
        Node::Smooth { blend, a, b, k } => match blend {
            // The polynomial smooth minimum lies at most k/4 below min(a, b).
            Blend::Union => {
                let (pa, pb) = (prune_box(a)?, prune_box(b)?);
                PruneBox { aabb: pa.aabb.union(&pb.aabb), kappa: pa.kappa.min(pb.kappa) }.grown(k * 0.25)
            }
            Blend::Intersect => {
                [prune_box(a), prune_box(b)].into_iter().flatten().min_by(|x, y| x.volume().total_cmp(&y.volume()))?
            }
            Blend::Difference => prune_box(a)?,
        },
        Node::Rigid { child, rot, offset } => {
            let b = prune_box(child)?;
            PruneBox { aabb: b.aabb.transformed(rot, *offset), kappa: b.kappa }
        }
        Node::Scale { child, s } => {
            let b = prune_box(child)?;
            PruneBox { aabb: Aabb { min: b.aabb.min * *s, max: b.aabb.max * *s }, kappa: b.kappa }
        }
        Node::ScaleXyz { child, s } => {
            // f(p/s)·min(s) ≥ κ·min(s)·dist(p/s, B) ≥ κ·(min(s)/max(s))·dist(p, s·B).
            let b = prune_box(child)?;
            let aabb = Aabb { min: b.aabb.min * *s, max: b.aabb.max * *s };
            PruneBox { aabb, kappa: b.kappa * s.min_element() / s.max_element() }
        }
        Node::Mirror { child, axes } => {
            let mut b = prune_box(child)?;
            for (a, &on) in axes.iter().enumerate() {
                if on {
                    let m = b.aabb.min[a].abs().max(b.aabb.max[a].abs());
                    b.aabb.min[a] = -m;
                    b.aabb.max[a] = m;
                }
            }
            b
        }
        Node::Round { child, r } => prune_box(child)?.grown(*r),
        Node::Shell { child, thickness } => prune_box(child)?.grown(*thickness),
        Node::Material { child, .. } => prune_box(child)?,
        Node::Twist { child, .. } => warp_box(WarpRing::of(child, (0, 2), 1)?, (0, 2), 1)?,
        Node::Bend { child, .. } => warp_box(WarpRing::of(child, (0, 1), 2)?, (0, 1), 2)?,
        Node::Repeat { .. } => return None,
    };
    (b.aabb.is_finite() && !b.aabb.is_empty() && b.kappa > 0.0).then_some(b)
}

/// The prune box of a warp about `axis` (rotating the plane of `radial`) whose ring is `ring`: a
/// warp's distance is at least its ring's (the compiled warp takes the larger of the two), which
/// is at least the distance to the ring itself, and so to the box whose radial axes reach the
/// ring's outer radius and whose axis spans its height (a box around a disc is nearer every
/// point than the disc). `None` where the ring is unbounded.
fn warp_box(ring: WarpRing, radial: (usize, usize), axis: usize) -> Option<PruneBox> {
    let rho = ring.centre.0 + ring.half.0;
    let (mut min, mut max) = (DVec3::ZERO, DVec3::ZERO);
    for a in [radial.0, radial.1] {
        (min[a], max[a]) = (-rho, rho);
    }
    (min[axis], max[axis]) = (ring.centre.1 - ring.half.1, ring.centre.1 + ring.half.1);
    let aabb = Aabb { min, max };
    // The ring marks an unbounded side with 1e30.
    let bounded = min.abs().max(max.abs()).max_element() < 1e29;
    (bounded && !aabb.is_empty()).then_some(PruneBox { aabb, kappa: 1.0 })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::compile;
    use crate::lanes::V3;
    use crate::sdf::{box3, simplify, torus};

    /// Outside its prune box a warp is at least κ times the distance to the box, at points all
    /// around it (the warps of boxes and a torus, moved off their axis or not).
    #[test]
    fn warps_are_outside_their_prune_box_by_its_distance() {
        let v = DVec3::new;
        let shapes = [
            box3(v(0.35, 0.8, 0.35)).and_then(|b| b.twist(1.4)),
            box3(v(0.3, 0.5, 0.1)).and_then(|b| b.translate(v(0.4, 0.2, 0.0))).and_then(|b| b.twist(-2.0)),
            box3(v(0.9, 0.08, 0.08)).and_then(|b| b.bend(0.6)),
            torus(0.5, 0.1).and_then(|t| t.translate(v(0.0, 0.3, 0.2))).and_then(|t| t.bend(1.1)),
            crate::sdf::sphere(0.4).and_then(|b| b.translate(v(0.3, 0.0, 0.5))).and_then(|b| b.bend(-1.5)),
        ];
        for shape in shapes {
            let shape = simplify(&shape.expect("valid"));
            let b = prune_box(&shape).expect("a warp of a bounded shape has a prune box");
            let f = compile::<f64>(&shape);
            for i in 0..20_000 {
                let a = i as f64 * 0.618_033;
                let r = 0.05 + (i % 37) as f64 * 0.08;
                let p = v(r * (3.1 * a).sin(), (i % 41) as f64 * 0.1 - 2.0, r * (1.7 * a).cos());
                let outside = ((p - b.aabb.center()).abs() - b.aabb.half_extents()).max(DVec3::ZERO).length();
                if outside <= 0.0 {
                    continue;
                }
                let d = f(&V3::<f64>::splat(p));
                assert!(d >= b.kappa * outside - 1e-9, "{p}: distance {d} below the box's {outside}");
            }
        }
    }
}
