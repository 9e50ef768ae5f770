//! Unions of many shapes: a bounding-volume hierarchy over the children's prune boxes. A subtree
//! is skipped when, on every lane, κ·dist(p, box) is at least the running minimum (and p is
//! outside the box), which cannot change the result: the union stays exact, only cheaper. The
//! same test ([`PruneBound`]) skips the boxed closures of smaller unions (nearest box first, and
//! [`closure_pair`] for two) and the copies of a repetition.

use super::distance::{Eval, node};
use crate::lanes::{Real, V3};
use crate::sdf::{PruneBox, Sdf, box_distance, prune_box};

/// A child's prune box in the lane type: where κ·dist(p, box) is at least the running minimum
/// on every lane (and p is outside the box), the child cannot lower it.
pub(super) struct PruneBound<T: Real> {
    c: V3<T>,
    h: V3<T>,
    kappa: T,
}

/// Whether a child whose lower bound is `lb` (0 inside its box) may be below `d` on some lane.
#[inline(always)]
pub(super) fn may_be_below<T: Real>(lb: T, d: T) -> bool {
    T::any(lb.lt(d) | lb.le(T::zero()))
}

impl<T: Real> PruneBound<T> {
    /// The prune box of `s`, where it has one.
    pub fn of(s: &Sdf) -> Option<Self> {
        prune_box(s).map(|b| PruneBound::new(&b))
    }

    /// `b` in the lane type.
    fn new(b: &PruneBox) -> Self {
        PruneBound { c: V3::splat(b.aabb.center()), h: V3::splat(b.aabb.half_extents()), kappa: T::splat(b.kappa) }
    }

    /// The child's lower bound at `p` outside the box (0 inside).
    #[inline(always)]
    pub fn lower(&self, p: &V3<T>) -> T {
        self.kappa * box_distance(*p - self.c, self.h).max(T::zero())
    }

    /// Whether the child may be below `d` at `p` on some lane.
    #[inline(always)]
    pub fn may_lower(&self, p: &V3<T>, d: T) -> bool {
        may_be_below(self.lower(p), d)
    }

    /// `c`, `h`, κ: the box's centre and half extents, and the factor.
    #[inline(always)]
    pub fn parts(&self) -> (&V3<T>, &V3<T>, T) {
        (&self.c, &self.h, self.kappa)
    }
}

/// The union of two closures, at least one with a prune box: the one without first (it gives
/// the other its ceiling), else the nearer box on the first lane; the second only where its box
/// does not rule it out on every lane.
pub(super) fn closure_pair<T: Real>(
    a: (Eval<T>, Option<PruneBound<T>>),
    b: (Eval<T>, Option<PruneBound<T>>),
) -> Eval<T> {
    match (a, b) {
        ((f, None), (g, Some(bound))) | ((g, Some(bound)), (f, None)) => Box::new(move |p| {
            let d = f(p);
            if bound.may_lower(p, d) { d.min(g(p)) } else { d }
        }),
        ((f, Some(fb)), (g, Some(gb))) => Box::new(move |p| {
            let (lf, lg) = (fb.lower(p), gb.lower(p));
            let (first, second, l2) = if lf.lane(0) <= lg.lane(0) { (&f, &g, lg) } else { (&g, &f, lf) };
            let d = first(p);
            if may_be_below(l2, d) { d.min(second(p)) } else { d }
        }),
        ((f, None), (g, None)) => Box::new(move |p| f(p).min(g(p))),
    }
}

/// Most boxed closures a small union orders by distance; further ones follow in their order.
pub(super) const ORDERED: usize = 8;

/// Writes the lower bounds at `p` of the first [`ORDERED`] of `items` (their boxes by `bound`)
/// into `lbs`, and their order by the first lane's (nearest first) into `order`; returns how many.
#[inline(always)]
pub(super) fn nearest_order<T: Real, X>(
    items: &[X],
    bound: impl Fn(&X) -> &PruneBound<T>,
    p: &V3<T>,
    lbs: &mut [T; ORDERED],
    order: &mut [usize; ORDERED],
) -> usize {
    let n = items.len().min(ORDERED);
    let mut keys = [0.0; ORDERED];
    for (i, item) in items[..n].iter().enumerate() {
        lbs[i] = bound(item).lower(p);
        // Insertion by the first lane's bound, read out of the lanes once.
        keys[i] = lbs[i].lane(0);
        let mut j = i;
        while j > 0 && keys[order[j - 1]] > keys[i] {
            order[j] = order[j - 1];
            j -= 1;
        }
        order[j] = i;
    }
    n
}

/// The minimum of `d` and the `boxed` closures at `p`, visited nearest box first (on the first
/// lane), each only where its box does not rule it out on every lane: a near child lowers the
/// minimum that the farther ones are then tested against.
#[inline(always)]
pub(super) fn nearest_first<T: Real>(boxed: &[(Eval<T>, PruneBound<T>)], p: &V3<T>, mut d: T) -> T {
    let (mut lbs, mut order) = ([T::zero(); ORDERED], [0usize; ORDERED]);
    let n = nearest_order(boxed, |(_, b)| b, p, &mut lbs, &mut order);
    for &i in &order[..n] {
        if may_be_below(lbs[i], d) {
            d = d.min((boxed[i].0)(p));
        }
    }
    for (f, bound) in &boxed[n..] {
        if bound.may_lower(p, d) {
            d = d.min(f(p));
        }
    }
    d
}

/// Below this many boxed children a flat loop is cheaper than the hierarchy.
const MIN_CHILDREN: usize = 12;
/// Children per leaf.
const LEAF: usize = 3;

struct Bvh<T: Real> {
    /// The box of every child below.
    bound: PruneBound<T>,
    kind: Kind<T>,
}

enum Kind<T: Real> {
    Leaf(Vec<Eval<T>>),
    Split(Box<Bvh<T>>, Box<Bvh<T>>),
}

impl<T: Real> Bvh<T> {
    fn build(mut items: Vec<(PruneBox, Eval<T>)>) -> Bvh<T> {
        let aabb = items.iter().map(|(b, _)| b.aabb).reduce(|a, b| a.union(&b)).expect("non-empty");
        let kappa = items.iter().map(|(b, _)| b.kappa).fold(1.0, f64::min);
        let kind = if items.len() <= LEAF {
            Kind::Leaf(items.into_iter().map(|(_, f)| f).collect())
        } else {
            // Split at the median centre along the axis where the centres spread most.
            let centres: Vec<_> = items.iter().map(|(b, _)| b.aabb.center()).collect();
            let lo = centres.iter().copied().reduce(|a, b| a.min(b)).expect("non-empty");
            let hi = centres.iter().copied().reduce(|a, b| a.max(b)).expect("non-empty");
            let spread = hi - lo;
            let axis = if spread.x >= spread.y && spread.x >= spread.z {
                0
            } else if spread.y >= spread.z {
                1
            } else {
                2
            };
            items.sort_by(|(a, _), (b, _)| a.aabb.center()[axis].total_cmp(&b.aabb.center()[axis]));
            let right = items.split_off(items.len() / 2);
            Kind::Split(Box::new(Bvh::build(items)), Box::new(Bvh::build(right)))
        };
        Bvh { bound: PruneBound::new(&PruneBox { aabb, kappa }), kind }
    }

    fn visit(&self, p: &V3<T>, lb: T, d: &mut T) {
        if !may_be_below(lb, *d) {
            return;
        }
        match &self.kind {
            Kind::Leaf(fs) => {
                for f in fs {
                    *d = d.min(f(p));
                }
            }
            Kind::Split(a, b) => {
                let (la, lbb) = (a.bound.lower(p), b.bound.lower(p));
                // Nearer subtree first, judged on the first lane: it lowers d for the other.
                if la.lane(0) <= lbb.lane(0) {
                    a.visit(p, la, d);
                    b.visit(p, lbb, d);
                } else {
                    b.visit(p, lbb, d);
                    a.visit(p, la, d);
                }
            }
        }
    }
}

/// The union of `children`, with a hierarchy when enough of them have prune boxes.
pub(super) fn union<T: Real>(children: &[Sdf]) -> Option<Eval<T>> {
    let boxes: Vec<Option<PruneBox>> = children.iter().map(prune_box).collect();
    if boxes.iter().filter(|b| b.is_some()).count() < MIN_CHILDREN {
        return None;
    }
    let mut always = Vec::new();
    let mut items = Vec::new();
    for (c, b) in children.iter().zip(boxes) {
        match b {
            Some(b) => items.push((b, node::<T>(c))),
            None => always.push(node::<T>(c)),
        }
    }
    let bvh = Bvh::build(items);
    Some(Box::new(move |p| {
        let mut d = T::splat(f64::INFINITY);
        for f in &always {
            d = d.min(f(p));
        }
        bvh.visit(p, bvh.bound.lower(p), &mut d);
        d
    }))
}

#[cfg(test)]
mod tests {
    use crate::compile::compile;
    use crate::compile::same_bits::{assert_union_is_minimum, for_every_lane_type};
    use crate::lanes::Real;
    use crate::sdf::{Sdf, box3, plane, simplify, sphere, torus};
    use glam::DVec3;

    /// A small union of closures, some with a prune box (skipped where it rules them out), some
    /// without (a plane's), and an inline leaf, and unions of two of the closures: the bits of the minimum of their own
    /// closures, at points near each and far from all.
    fn skipped_closures_change_nothing<T: Real>() {
        let v = DVec3::new;
        let blob = sphere(0.4).and_then(|a| a.smooth_union(&sphere(0.3)?.translate(v(0.4, 0.1, 0.0))?, 0.2));
        let carved = box3(v(0.3, 0.3, 0.3)).map(|b| b.difference(&sphere(0.35).expect("valid")));
        let twisted = box3(v(0.2, 0.5, 0.2)).and_then(|b| b.twist(1.3)).and_then(|b| b.translate(v(-0.8, 0.0, 0.3)));
        let ground = plane(DVec3::Y, 0.9).map(|g| g.union(&torus(0.5, 0.1).expect("valid")));
        let ball = sphere(0.2).and_then(|s| s.translate(v(0.0, 0.0, -1.0)));
        // Far below the others, unbounded (no prune box) and not a union (which would flatten):
        // where it is the nearest, a boxed closure beside it can be ruled out.
        let low = plane(DVec3::Y, -2.0).and_then(|g| g.smooth_union(&torus(0.5, 0.1)?, 0.1));
        let children: Vec<Sdf> = [
            blob.and_then(|b| b.translate(v(1.0, 0.0, 0.0))),
            carved.and_then(|c| c.translate(v(0.0, 0.8, 0.0))),
            twisted,
            ground,
            ball,
            low,
        ]
        .into_iter()
        .map(|c| simplify(&c.expect("valid")))
        .collect();
        // The whole union (its loop), and pairs of closures: both boxed, one boxed, neither.
        let sets =
            [vec![0, 1, 2, 3, 4], vec![0, 1], vec![1, 0], vec![3, 0], vec![1, 3], vec![5, 0], vec![2, 5], vec![3, 3]];
        for set in sets {
            let picked: Vec<Sdf> = set.iter().map(|&i| children[i].clone()).collect();
            let union = compile::<T>(&simplify(&Sdf::union_all(&picked).expect("non-empty")));
            // A spiral around the children, and a grid through them and below.
            let spiral = (0..3000).map(|i| {
                let (a, r) = (i as f64 * 0.618, 0.2 + (i % 29) as f64 * 0.1);
                DVec3::new(r * a.sin(), (i % 13) as f64 * 0.2 - 1.2, r * (1.7 * a).cos())
            });
            let grid = (0..4000).map(|i| {
                DVec3::new((i % 50) as f64 * 0.1 - 2.0, (i / 50 % 40) as f64 * 0.1 - 2.5, 0.3 * (i / 2000) as f64)
            });
            assert_union_is_minimum(&union, &picked, spiral.chain(grid), "union");
        }
    }

    #[test]
    fn a_small_union_skips_only_closures_that_cannot_be_nearer() {
        for_every_lane_type!(skipped_closures_change_nothing);
    }
}
