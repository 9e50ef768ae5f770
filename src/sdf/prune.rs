//! Prune boxes: for a node, a box B and a factor κ ≤ 1 with f(p) ≥ κ·dist(p, B) wherever p lies
//! outside B. A union can then skip a child whose κ·dist(p, B) is already at least the running
//! minimum: the result is bit-for-bit the same as evaluating it, only cheaper.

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
        Node::Repeat { .. } | Node::Twist { .. } | Node::Bend { .. } => return None,
    };
    (b.aabb.is_finite() && !b.aabb.is_empty() && b.kappa > 0.0).then_some(b)
}
