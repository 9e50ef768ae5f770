//! Which parts of a tree can matter inside a frustum: per-tile pruning.
//!
//! For a tile of pixels, a union child whose level-`slack` box lies outside the tile's frustum is
//! at least `slack` everywhere the tile's rays go; so is the subtrahend of a difference. Dropping
//! such children changes no sign inside the frustum, and wherever a ray can stop (distance below
//! ε ≤ slack) or a normal is taken (within the normal offset, also in the slack) the pruned value
//! equals the full one. Steps stay safe: the pruned function is still 1-Lipschitz, its zero set
//! agrees with the full one inside the frustum, and every step a tile's ray takes stays inside it.
//! The renderer marches each tile with the tree pruned for it. Shadow rays and occlusion samples
//! leave the frustum: they use the tree pruned, at a larger slack, to the box they can reach.

use super::{Aabb, Frustum, Node, Sdf, bounds};
use glam::{DMat3, DVec3};

/// Prunable children tracked: children past this are always kept.
pub const MAX_PRUNABLE: u32 = 128;

/// The prunable structure of a tree, with each node's level-`slack` box, built once per tree.
#[derive(Clone, Debug)]
pub struct CullTree {
    root: CullNode,
    slack: f64,
    /// Prunable children found (some may be past [`MAX_PRUNABLE`]).
    pub prunable: u32,
}

#[derive(Clone, Debug)]
enum CullNode {
    /// A subtree pruning does not look into: only its box is known.
    Opaque(Aabb),
    /// Children with the bit that drops them (`None`: past [`MAX_PRUNABLE`]).
    Union(Aabb, Vec<(Option<u32>, CullNode)>),
    Intersect(Aabb, Vec<CullNode>),
    Difference(Aabb, Box<CullNode>, Box<CullNode>, Option<u32>),
    Rigid(Aabb, DMat3, DVec3, Box<CullNode>),
    Scale(Aabb, f64, Box<CullNode>),
    Material(Box<CullNode>),
}

/// Set bits: children to drop.
pub type Dropped = u128;

impl CullTree {
    /// The structure of `s` with boxes holding every point where a node is below `slack`.
    pub fn new(s: &Sdf, slack: f64) -> CullTree {
        let mut next = 0;
        let root = build(s, slack, &mut next);
        CullTree { root, slack, prunable: next }
    }
    /// The slack the boxes were built for.
    pub fn slack(&self) -> f64 {
        self.slack
    }
    /// The children that cannot matter inside `f`, or `None` when nothing of the tree can
    /// (the frustum sees only background).
    pub fn dropped(&self, f: &Frustum) -> Option<Dropped> {
        let mut dropped = 0;
        visit(&self.root, f, &mut dropped).then_some(dropped)
    }
    /// Whether anything of the tree can be seen inside `f`: the root's box alone.
    pub fn visible(&self, f: &Frustum) -> bool {
        !f.excludes(self.root.aabb())
    }
    /// `s` (the tree this was built from) without the children in `dropped`.
    pub fn prune(&self, s: &Sdf, dropped: Dropped) -> Sdf {
        rebuild(s, &self.root, dropped).unwrap_or_else(|| s.clone())
    }
}

impl CullNode {
    fn aabb(&self) -> &Aabb {
        match self {
            CullNode::Opaque(b)
            | CullNode::Union(b, _)
            | CullNode::Intersect(b, _)
            | CullNode::Difference(b, ..)
            | CullNode::Rigid(b, ..)
            | CullNode::Scale(b, ..) => b,
            CullNode::Material(c) => c.aabb(),
        }
    }
}

fn bit(next: &mut u32) -> Option<u32> {
    let b = (*next < MAX_PRUNABLE).then_some(*next);
    *next = next.saturating_add(1);
    b
}

fn build(s: &Sdf, slack: f64, next: &mut u32) -> CullNode {
    let aabb = bounds::level(s, slack);
    match s.node() {
        Node::Union(c) => CullNode::Union(aabb, c.iter().map(|c| (bit(next), build(c, slack, next))).collect()),
        Node::Intersect(c) => CullNode::Intersect(aabb, c.iter().map(|c| build(c, slack, next)).collect()),
        Node::Difference(a, b) => {
            // Where b ≥ slack, max(a, −b) equals a wherever either is near zero: b can go.
            let (a, b) = (build(a, slack, next), build(b, slack, next));
            CullNode::Difference(aabb, Box::new(a), Box::new(b), bit(next))
        }
        Node::Rigid { child, rot, offset } => CullNode::Rigid(aabb, *rot, *offset, Box::new(build(child, slack, next))),
        Node::Scale { child, s: k } => CullNode::Scale(aabb, *k, Box::new(build(child, slack / k, next))),
        Node::Material { child, .. } => CullNode::Material(Box::new(build(child, slack, next))),
        _ => CullNode::Opaque(aabb),
    }
}

/// Whether `n` can matter inside `f`; sets the bits of the children below it that cannot.
fn visit(n: &CullNode, f: &Frustum, dropped: &mut Dropped) -> bool {
    if f.excludes(n.aabb()) {
        return false;
    }
    let drop = |dropped: &mut Dropped, b: Option<u32>| {
        if let Some(b) = b {
            *dropped |= 1 << b;
        }
    };
    match n {
        CullNode::Opaque(_) => true,
        CullNode::Union(_, children) => {
            let mut any = false;
            for (b, c) in children {
                if visit(c, f, dropped) {
                    any = true;
                } else {
                    drop(dropped, *b);
                }
            }
            // A child past the tracked bits is kept, so the union stays non-empty.
            any || children.iter().any(|(b, _)| b.is_none())
        }
        CullNode::Intersect(_, children) => children.iter().all(|c| visit(c, f, dropped)),
        CullNode::Difference(_, a, b, bit) => {
            if !visit(a, f, dropped) {
                return false;
            }
            if !visit(b, f, dropped) {
                drop(dropped, *bit);
            }
            true
        }
        CullNode::Rigid(_, rot, offset, c) => visit(c, &f.into_rigid(rot, *offset), dropped),
        CullNode::Scale(_, s, c) => visit(c, &f.into_scaled(*s), dropped),
        CullNode::Material(c) => visit(c, f, dropped),
    }
}

/// `s` without the dropped children; `None` where nothing of `s` is left.
fn rebuild(s: &Sdf, n: &CullNode, dropped: Dropped) -> Option<Sdf> {
    let gone = |b: &Option<u32>| b.is_some_and(|b| dropped >> b & 1 == 1);
    Some(match (s.node(), n) {
        (Node::Union(c), CullNode::Union(_, kids)) => {
            let kept: Vec<Sdf> = c
                .iter()
                .zip(kids)
                .filter(|(_, (b, _))| !gone(b))
                .filter_map(|(c, (_, k))| rebuild(c, k, dropped))
                .collect();
            match kept.len() {
                0 => return None,
                1 => kept.into_iter().next()?,
                _ => Sdf::new(Node::Union(kept)),
            }
        }
        (Node::Intersect(c), CullNode::Intersect(_, kids)) => {
            let kept: Option<Vec<Sdf>> = c.iter().zip(kids).map(|(c, k)| rebuild(c, k, dropped)).collect();
            Sdf::new(Node::Intersect(kept?))
        }
        (Node::Difference(a, b), CullNode::Difference(_, ka, kb, bit)) => {
            let a = rebuild(a, ka, dropped)?;
            match (gone(bit), rebuild(b, kb, dropped)) {
                (false, Some(b)) => Sdf::new(Node::Difference(a, b)),
                _ => a,
            }
        }
        (Node::Rigid { child, rot, offset }, CullNode::Rigid(_, _, _, k)) => {
            Sdf::new(Node::Rigid { child: rebuild(child, k, dropped)?, rot: *rot, offset: *offset })
        }
        (Node::Scale { child, s: k }, CullNode::Scale(_, _, kc)) => {
            Sdf::new(Node::Scale { child: rebuild(child, kc, dropped)?, s: *k })
        }
        (Node::Material { child, material }, CullNode::Material(k)) => {
            Sdf::new(Node::Material { child: rebuild(child, k, dropped)?, material: material.clone() })
        }
        _ => s.clone(),
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::sdf::{Plane, sphere};

    /// The frustum x ≥ lo (with four more copies of the same plane).
    fn right_of(lo: f64) -> Frustum {
        Frustum { planes: [Plane { n: DVec3::X, d: -lo }; 6] }
    }

    #[test]
    fn union_children_outside_are_dropped_and_the_rest_kept() {
        let a = sphere(1.0).unwrap().translate(DVec3::new(-5.0, 0.0, 0.0)).unwrap();
        let b = sphere(1.0).unwrap().translate(DVec3::new(5.0, 0.0, 0.0)).unwrap();
        let tree = crate::sdf::simplify(&a.union(&b));
        let cull = CullTree::new(&tree, 0.01);
        let dropped = cull.dropped(&right_of(0.0)).expect("b is visible");
        let pruned = cull.prune(&tree, dropped);
        assert_eq!(pruned.node_count(), 2, "only b's sphere and its translation remain: {pruned:?}");
        assert!(cull.dropped(&right_of(10.0)).is_none(), "nothing lies beyond x = 10");
        assert_eq!(cull.dropped(&right_of(-10.0)), Some(0), "everything lies beyond x = -10");
    }

    #[test]
    fn a_subtrahend_outside_is_dropped() {
        let a = sphere(3.0).unwrap();
        let b = sphere(1.0).unwrap().translate(DVec3::new(-2.5, 0.0, 0.0)).unwrap();
        let tree = a.difference(&b);
        let cull = CullTree::new(&tree, 0.01);
        let pruned = cull.prune(&tree, cull.dropped(&right_of(0.0)).expect("a is visible"));
        assert_eq!(pruned.kind(), "sphere");
    }
}
