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
//!
//! Interval pruning goes further where a [`Ball`] holding every point the tile evaluates is
//! known. Each child of an intersection or a smooth blend that has a probe (its 1-Lipschitz
//! distance in f64) is evaluated once at the ball's centre: over the ball it lies within ±radius
//! of that value. An intersection child whose interval lies below another's cannot be the
//! maximum anywhere in the ball; a smooth blend whose two intervals are at least `k` apart is
//! exactly one of its children there (the polynomial blend is `min` or `max` once its inputs
//! differ by `k`). These drops change no value inside the ball, so they are also made inside
//! smooth blends, where the box drops above are not (a blend reads its children's values even
//! where they exceed the slack).

use super::{Aabb, Blend, Frustum, Node, Sdf, bounds};
use glam::{DMat3, DVec3};
use std::sync::Arc;

/// Prunable children tracked: children past this are always kept.
pub const MAX_PRUNABLE: u32 = 128;

/// A subtree's distance in f64 at one point: what interval pruning evaluates.
#[derive(Clone)]
pub struct Probe(pub Arc<dyn Fn(DVec3) -> f64 + Send + Sync>);

impl std::fmt::Debug for Probe {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("Probe")
    }
}

/// A ball holding every point at which a tile's tree is evaluated.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Ball {
    /// Centre.
    pub centre: DVec3,
    /// Radius.
    pub radius: f64,
}

impl Ball {
    /// The ball around `b`; `None` where `b` is empty or unbounded.
    pub fn around(b: &Aabb) -> Option<Ball> {
        (b.is_finite() && !b.is_empty()).then(|| Ball { centre: b.center(), radius: b.half_extents().length() })
    }
    /// In the coordinates `q` of a child placed by `p = rot·q + offset`.
    #[inline]
    fn into_rigid(self, rot: &DMat3, offset: DVec3) -> Ball {
        Ball { centre: rot.transpose() * (self.centre - offset), radius: self.radius }
    }
    /// In the coordinates `q = p / s` of a child scaled by `s > 0`.
    #[inline]
    fn into_scaled(self, s: f64) -> Ball {
        Ball { centre: self.centre / s, radius: self.radius / s }
    }
}

/// The prunable structure of a tree, with each node's level-`slack` box, built once per tree.
#[derive(Clone, Debug)]
pub struct CullTree {
    root: CullNode,
    slack: f64,
}

#[derive(Clone, Debug)]
enum CullNode {
    /// A subtree pruning does not look into: only its box is known.
    Opaque(Aabb),
    /// Children with the bit that drops them (`None`: past [`MAX_PRUNABLE`]).
    Union(Aabb, Vec<(Option<u32>, CullNode)>),
    /// Children with their probe and the bit that drops them (probed children only).
    Intersect(Aabb, Vec<(Option<u32>, Option<Probe>, CullNode)>),
    Smooth(Aabb, Box<SmoothCull>),
    Difference(Aabb, Box<CullNode>, Box<CullNode>, Option<u32>),
    Rigid(Aabb, DMat3, DVec3, Box<CullNode>),
    Scale(Aabb, f64, Box<CullNode>),
    Material(Box<CullNode>),
}

/// A smooth blend: its children, their probes, and the bits that keep only one of them.
#[derive(Clone, Debug)]
struct SmoothCull {
    blend: Blend,
    k: f64,
    a: CullNode,
    b: CullNode,
    probes: Option<(Probe, Probe)>,
    only_a: Option<u32>,
    only_b: Option<u32>,
}

/// Set bits: children to drop.
pub type Dropped = u128;

/// Makes the probe of a subtree.
pub type ProbeMaker<'a> = &'a dyn Fn(&Sdf) -> Probe;

impl CullTree {
    /// The structure of `s` with boxes holding every point where a node is below `slack`.
    #[cfg(test)]
    pub fn new(s: &Sdf, slack: f64) -> CullTree {
        Self::with_probes(s, slack, None)
    }
    /// The same, with probes made by `probe` for interval pruning.
    pub fn with_probes(s: &Sdf, slack: f64, probe: Option<ProbeMaker<'_>>) -> CullTree {
        let mut next = 0;
        let root = build(s, slack, &mut Probes { make: probe, budget: PROBE_BUDGET }, &mut next);
        CullTree { root, slack }
    }
    /// The slack the boxes were built for.
    pub fn slack(&self) -> f64 {
        self.slack
    }
    /// The children that cannot matter inside `f`, or `None` when nothing of the tree can
    /// (the frustum sees only background).
    #[cfg(test)]
    pub fn dropped(&self, f: &Frustum) -> Option<Dropped> {
        self.dropped_in(f, None)
    }
    /// The same, with interval pruning over `ball` where it is given: `ball` must hold every
    /// point at which the pruned tree will be evaluated.
    pub fn dropped_in(&self, f: &Frustum, ball: Option<Ball>) -> Option<Dropped> {
        let mut dropped = 0;
        visit(&self.root, f, ball, Mode::Boxes, &mut dropped).then_some(dropped)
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
            | CullNode::Smooth(b, _)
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

/// Most nodes of all probed subtrees together: a probe compiles its subtree again, and nested
/// blends (a chain built in a loop) would otherwise compile it once per level.
const PROBE_BUDGET: usize = 4096;

/// What may still be probed while a tree is built.
struct Probes<'a> {
    make: Option<ProbeMaker<'a>>,
    /// Nodes left to probe.
    budget: usize,
}

impl Probes<'_> {
    /// Probes of `children`, all or none: while a drop bit is free at `next`, the budget holds
    /// them and every one is 1-Lipschitz (only those lie within ±radius of their centre value).
    fn of<const N: usize>(&mut self, children: [&Sdf; N], next: u32) -> Option<[Probe; N]> {
        let make = self.make?;
        let nodes: usize = children.iter().map(|c| c.node_count()).sum();
        if next >= MAX_PRUNABLE || nodes > self.budget {
            return None;
        }
        self.budget -= nodes;
        children.iter().all(|c| c.lipschitz() <= 1.0).then(|| children.map(make))
    }
}

fn build(s: &Sdf, slack: f64, probes: &mut Probes<'_>, next: &mut u32) -> CullNode {
    let aabb = bounds::level(s, slack);
    match s.node() {
        Node::Union(c) => CullNode::Union(aabb, c.iter().map(|c| (bit(next), build(c, slack, probes, next))).collect()),
        Node::Intersect(c) => CullNode::Intersect(
            aabb,
            c.iter()
                .map(|c| {
                    let p = probes.of([c], *next).map(|[p]| p);
                    (p.as_ref().and_then(|_| bit(next)), p, build(c, slack, probes, next))
                })
                .collect(),
        ),
        Node::Smooth { blend, a, b, k } => {
            let probes_ab = probes.of([a, b], *next).map(|[pa, pb]| (pa, pb));
            let only_a = probes_ab.as_ref().and_then(|_| bit(next));
            // max(a, −b) is −b alone where b is far inside: not a node; only `a` is kept alone.
            let only_b = probes_ab.as_ref().filter(|_| *blend != Blend::Difference).and_then(|_| bit(next));
            let (a, b) = (build(a, slack, probes, next), build(b, slack, probes, next));
            CullNode::Smooth(
                aabb,
                Box::new(SmoothCull { blend: *blend, k: *k, a, b, probes: probes_ab, only_a, only_b }),
            )
        }
        Node::Difference(a, b) => {
            // Where b ≥ slack, max(a, −b) equals a wherever either is near zero: b can go.
            let (a, b) = (build(a, slack, probes, next), build(b, slack, probes, next));
            CullNode::Difference(aabb, Box::new(a), Box::new(b), bit(next))
        }
        Node::Rigid { child, rot, offset } => {
            CullNode::Rigid(aabb, *rot, *offset, Box::new(build(child, slack, probes, next)))
        }
        Node::Scale { child, s: k } => CullNode::Scale(aabb, *k, Box::new(build(child, slack / k, probes, next))),
        Node::Material { child, .. } => CullNode::Material(Box::new(build(child, slack, probes, next))),
        _ => CullNode::Opaque(aabb),
    }
}

/// What a visit may drop.
#[derive(Clone, Copy, PartialEq, Eq)]
enum Mode {
    /// Children that cannot matter in the frustum (equal where the value is below the slack),
    /// and what intervals decide.
    Boxes,
    /// Only what intervals decide (exact everywhere in the ball): below a smooth blend.
    Exact,
}

/// Sets the bits of the probed children of an intersection whose interval over `ball` lies
/// below another's.
fn drop_below(children: &[(Option<u32>, Option<Probe>, CullNode)], ball: Ball, dropped: &mut Dropped) {
    // Each probe is read once. The values of the children that may go wait for the floor on the
    // stack, by bit (each holds one of `Dropped`'s bits): this runs for every tile of every
    // frame, and a frame allocates nothing.
    let mut values = [0.0; Dropped::BITS as usize];
    let (mut candidates, mut floor): (Dropped, _) = (0, f64::NEG_INFINITY);
    for (bit, p, _) in children {
        let Some(v) = p.as_ref().map(|p| (p.0)(ball.centre)).filter(|v| v.is_finite()) else { continue };
        floor = floor.max(v - ball.radius);
        if let Some(b) = *bit {
            values[b as usize] = v;
            candidates |= 1 << b;
        }
    }
    while candidates != 0 {
        let b = candidates.trailing_zeros();
        candidates &= candidates - 1;
        if values[b as usize] + ball.radius < floor {
            *dropped |= 1 << b;
        }
    }
}

/// Sets the bit that keeps one child of a smooth blend where their intervals over `ball` are at
/// least `k` apart.
fn drop_blend(s: &SmoothCull, ball: Ball, dropped: &mut Dropped) {
    let Some((pa, pb)) = &s.probes else { return };
    let (a, b) = ((pa.0)(ball.centre), (pb.0)(ball.centre));
    let gap = s.k + 2.0 * ball.radius;
    // NaN compares false: nothing is dropped.
    let (only_a, only_b) = match s.blend {
        Blend::Union => (b - a >= gap, a - b >= gap),
        Blend::Intersect => (a - b >= gap, b - a >= gap),
        Blend::Difference => (a + b >= gap, false),
    };
    let bit = if only_a {
        s.only_a
    } else if only_b {
        s.only_b
    } else {
        None
    };
    if let Some(b) = bit {
        *dropped |= 1 << b;
    }
}

/// Whether `n` can matter inside `f`; sets the bits of the children below it that cannot (in
/// [`Mode::Exact`], only of those intervals over `ball` decide, and the result means nothing).
fn visit(n: &CullNode, f: &Frustum, ball: Option<Ball>, mode: Mode, dropped: &mut Dropped) -> bool {
    if f.excludes(n.aabb()) {
        return false;
    }
    let boxes = mode == Mode::Boxes;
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
                if visit(c, f, ball, mode, dropped) {
                    any = true;
                } else if boxes {
                    drop(dropped, *b);
                }
            }
            // A child past the tracked bits is kept, so the union stays non-empty.
            any || children.iter().any(|(b, _)| b.is_none())
        }
        CullNode::Intersect(_, children) => {
            // Every child is visited (for what lies below it); one that cannot matter makes the
            // intersection unable to.
            let seen = children.iter().fold(true, |all, (_, _, c)| visit(c, f, ball, mode, dropped) && all);
            if let Some(ball) = ball {
                drop_below(children, ball, dropped);
            }
            seen
        }
        CullNode::Smooth(_, s) => {
            visit(&s.a, f, ball, Mode::Exact, dropped);
            visit(&s.b, f, ball, Mode::Exact, dropped);
            if let Some(ball) = ball {
                drop_blend(s, ball, dropped);
            }
            true
        }
        CullNode::Difference(_, a, b, bit) => {
            if !visit(a, f, ball, mode, dropped) {
                return false;
            }
            if !visit(b, f, ball, mode, dropped) && boxes {
                drop(dropped, *bit);
            }
            true
        }
        CullNode::Rigid(_, rot, offset, c) => {
            visit(c, &f.into_rigid(rot, *offset), ball.map(|b| b.into_rigid(rot, *offset)), mode, dropped)
        }
        CullNode::Scale(_, s, c) => visit(c, &f.into_scaled(*s), ball.map(|b| b.into_scaled(*s)), mode, dropped),
        CullNode::Material(c) => visit(c, f, ball, mode, dropped),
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
            let kept: Option<Vec<Sdf>> = c
                .iter()
                .zip(kids)
                .filter(|(_, (b, _, _))| !gone(b))
                .map(|(c, (_, _, k))| rebuild(c, k, dropped))
                .collect();
            let mut kept = kept?;
            match kept.len() {
                0 => return None,
                1 => kept.pop()?,
                _ => Sdf::new(Node::Intersect(kept)),
            }
        }
        (Node::Smooth { blend, a, b, k }, CullNode::Smooth(_, sc)) => {
            // Below a blend nothing is dropped by boxes, so a child never vanishes; keep it whole
            // should it.
            let keep = |s: &Sdf, n: &CullNode| rebuild(s, n, dropped).unwrap_or_else(|| s.clone());
            if gone(&sc.only_a) {
                keep(a, &sc.a)
            } else if gone(&sc.only_b) {
                keep(b, &sc.b)
            } else {
                Sdf::new(Node::Smooth { blend: *blend, a: keep(a, &sc.a), b: keep(b, &sc.b), k: *k })
            }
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

    /// `tree` pruned by intervals over `ball` (with the whole space as frustum), checked equal to
    /// the full tree at points spread over the ball; returns the pruned tree.
    fn pruned_in(tree: &Sdf, ball: Ball) -> Sdf {
        let probe = |s: &Sdf| {
            let f = crate::compile::compile::<f64>(s);
            Probe(Arc::new(move |p| f(&crate::lanes::V3::splat(p))))
        };
        let cull = CullTree::with_probes(tree, 0.01, Some(&probe));
        let pruned = cull.prune(tree, cull.dropped_in(&right_of(-1e9), Some(ball)).expect("visible"));
        let (full, cut) = (crate::compile::compile::<f64>(tree), crate::compile::compile::<f64>(&pruned));
        for i in 0..2000 {
            // Points of a spiral filling the ball.
            let u = (i as f64 + 0.5) / 2000.0;
            let (th, ph) = (i as f64 * 2.399963, (1.0 - 2.0 * u).acos());
            let r = ball.radius * u.cbrt();
            let q = ball.centre + r * DVec3::new(ph.sin() * th.cos(), ph.sin() * th.sin(), ph.cos());
            let (a, b) = (full(&crate::lanes::V3::splat(q)), cut(&crate::lanes::V3::splat(q)));
            assert!((a - b).abs() <= 1e-12 * (1.0 + a.abs()), "at {q}: full {a}, pruned {b}");
        }
        pruned
    }

    #[test]
    fn intervals_drop_an_intersection_child_that_never_decides() {
        // Near the cube's face centre the sphere (radius 1.2) is well below the cube (0.9).
        let tree = crate::sdf::cube(0.9).unwrap().intersect(&sphere(1.2).unwrap());
        let near_face = Ball { centre: DVec3::new(0.0, 0.0, 0.9), radius: 0.1 };
        assert_eq!(pruned_in(&tree, near_face).kind(), "box");
        // Near a corner only the sphere does; where the sphere cuts the face, both.
        let corner = Ball { centre: DVec3::splat(0.8), radius: 0.1 };
        assert_eq!(pruned_in(&tree, corner).kind(), "sphere");
        let rim = Ball { centre: DVec3::new(0.9, 0.6, 0.3), radius: 0.1 };
        assert_eq!(pruned_in(&tree, rim).kind(), "intersect");
    }

    #[test]
    fn intervals_reduce_a_smooth_blend_to_the_child_it_equals() {
        let a = sphere(0.5).unwrap();
        let b = sphere(0.5).unwrap().translate(DVec3::new(4.0, 0.0, 0.0)).unwrap();
        let blend = a.smooth_union(&b, 0.3).unwrap();
        let near_a = Ball { centre: DVec3::new(-0.2, 0.0, 0.6), radius: 0.5 };
        assert_eq!(pruned_in(&blend, near_a).kind(), "sphere");
        let near_b = Ball { centre: DVec3::new(4.2, 0.0, 0.6), radius: 0.5 };
        assert_eq!(pruned_in(&blend, near_b).kind(), "transform");
        // Halfway, within k of both: the blend stays.
        let between = Ball { centre: DVec3::new(2.0, 0.0, 0.0), radius: 0.2 };
        assert_eq!(pruned_in(&blend, between).kind(), "smooth_union");
        // A smooth difference keeps its minuend where the subtrahend is far.
        let carved = a.smooth_difference(&b, 0.3).unwrap();
        assert_eq!(pruned_in(&carved, near_a).kind(), "sphere");
    }

    #[test]
    fn below_a_blend_boxes_drop_nothing() {
        // The union's far child lies outside the frustum, but the blend reads the union's value.
        let far = sphere(0.2).unwrap().translate(DVec3::new(-5.0, 0.0, 0.0)).unwrap();
        let near = sphere(1.0).unwrap().translate(DVec3::new(0.5, 0.0, 0.0)).unwrap();
        let blend = crate::sdf::simplify(&near.union(&far)).smooth_union(&sphere(0.5).unwrap(), 0.5).unwrap();
        let cull = CullTree::new(&blend, 0.01);
        assert_eq!(cull.dropped(&right_of(0.0)), Some(0));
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
