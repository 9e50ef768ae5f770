//! Repetition, and evaluating it under a ceiling: a union that already holds a smaller distance
//! than a copy can reach skips that copy, its own cell's included.

use super::inline::Child;
use super::union::{PruneBound, may_be_below};
use crate::lanes::{Real, V3};
use crate::sdf::{Node, Sdf, repeat_point};
use glam::{DMat3, DVec3};

/// A repeated child, moved by `offset` (a repetition under a translation, as `.repeat(…)
/// .translate(…)` builds it, is one of these).
///
/// Exact: the child fits inside its cell (checked when the node was built), so for every point
/// of the child the nearest copy lies in the point's own cell or in the neighbouring cell on the
/// near side, axis by axis. The minimum over those 2^k cells (k repeated axes) is the minimum
/// over all copies: continuous, 1-Lipschitz, and exact where the child is.
///
/// A copy is evaluated only where it could be nearer than the copies so far (and the ceiling) on
/// some lane: outside its prune box the child is at least κ times the distance to the box (the
/// union hierarchy's test), and where that is at least the minimum so far on every lane, the copy
/// cannot lower it. The minimum is the one every copy gives.
pub(super) struct Repeated<T: Real> {
    /// The child, inline where it is a primitive (one call fewer a copy).
    child: Child<T>,
    period: DVec3,
    /// The repeated axes and their periods.
    axes: Vec<(usize, T)>,
    /// The child's prune box, where it has one.
    prune: Option<PruneBound<T>>,
    /// Where the repetition's origin lies (`None`: at the parent's).
    offset: Option<V3<T>>,
}

impl<T: Real> Repeated<T> {
    /// `s` as a repetition, where it is one, moved or not (not turned).
    pub fn of(s: &Sdf) -> Option<Self> {
        let (repeat, offset) = match s.node() {
            Node::Rigid { child, rot, offset } if *rot == DMat3::IDENTITY => (child, Some(*offset)),
            _ => (s, None),
        };
        let Node::Repeat { child, period } = repeat.node() else { return None };
        Some(Repeated::new(child, *period, offset))
    }

    /// `child` repeated with `period` (0: not along that axis), its origin at `offset`.
    pub fn new(child: &Sdf, period: DVec3, offset: Option<DVec3>) -> Self {
        let axes = (0..3).filter(|&a| period[a] > 0.0).map(|a| (a, T::splat(period[a]))).collect();
        let prune = PruneBound::of(child);
        Repeated { child: Child::of(child), period, axes, prune, offset: offset.map(V3::splat) }
    }

    /// The distance at `p`.
    #[inline(always)]
    pub fn eval(&self, p: &V3<T>) -> T {
        let q = self.cell_point(p);
        let d = self.child.eval(&q);
        self.neighbours(&q, d)
    }

    /// The distance at `p` where some lane's is below `ceiling`; where every lane's is at
    /// least that, any value at least `ceiling` (so `ceiling.min(…)` is the true minimum).
    #[inline(always)]
    pub fn eval_below(&self, p: &V3<T>, ceiling: T) -> T {
        let q = self.cell_point(p);
        let d = if self.may_lower(&q, ceiling) { self.child.eval(&q).min(ceiling) } else { ceiling };
        self.neighbours(&q, d)
    }

    /// `p` in its cell's frame.
    #[inline(always)]
    fn cell_point(&self, p: &V3<T>) -> V3<T> {
        let p = match &self.offset {
            Some(off) => *p - *off,
            None => *p,
        };
        repeat_point(p, self.period)
    }

    /// Whether the copy the cell point `q` sees may be below `d` on some lane.
    #[inline(always)]
    fn may_lower(&self, q: &V3<T>, d: T) -> bool {
        self.prune.as_ref().is_none_or(|b| b.may_lower(q, d))
    }

    /// The minimum of `d` and the neighbouring copies of the cell point `q`.
    #[inline(always)]
    fn neighbours(&self, q: &V3<T>, mut d: T) -> T {
        // Each neighbouring copy is moved along one repeated axis at least: its box is at least
        // as far as its extent along that axis. Where the nearest of those, over the axes, is at
        // least `d` on every lane, no copy can lower it (97 % of the showcase floor's calls),
        // for one test instead of one a copy.
        if let Some((c, h, kappa)) = self.prune.as_ref().map(PruneBound::parts) {
            let gaps = self.axes.iter().map(|&(a, per)| {
                let qa = q.get(a);
                (qa - per * qa.sign_nonzero() - c.get(a)).abs() - h.get(a)
            });
            let nearest = kappa * gaps.fold(T::splat(f64::INFINITY), |m, g| m.min(g));
            if !may_be_below(nearest, d) {
                return d;
            }
        }
        for combo in 1..(1usize << self.axes.len()) {
            let mut n = *q;
            for (bit, &(a, per)) in self.axes.iter().enumerate() {
                if combo & (1 << bit) != 0 {
                    let qa = q.get(a);
                    n = n.with(a, qa - per * qa.sign_nonzero());
                }
            }
            if self.may_lower(&n, d) {
                d = d.min(self.child.eval(&n));
            }
        }
        d
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::compile;
    use crate::compile::distance::node;
    use crate::compile::same_bits::{assert_same_bits, assert_union_is_minimum, for_every_lane_type};
    use crate::sdf::{box3, cylinder, plane};

    /// Test points around the cells of both repetitions, the lane type's.
    fn points() -> impl Iterator<Item = DVec3> {
        (0..3000).map(|i| {
            let a = i as f64 * 0.618;
            DVec3::new(3.0 * a.sin(), (i % 23) as f64 * 0.05 - 0.3, 2.5 * (1.3 * a).cos())
        })
    }

    /// A repetition that skips the copies its bound rules out gives the bits of the minimum over
    /// every copy the child's own closure gives; under a ceiling, the same minimum with it.
    fn skipped_copies_change_nothing<T: Real>() {
        let studs = cylinder(0.08, 0.03).and_then(|c| c.translate(DVec3::new(0.05, 0.0, -0.03)));
        let bar = box3(DVec3::new(0.1, 0.3, 0.2)).and_then(|b| b.rotate_z(0.3));
        for (child, period) in [(studs, DVec3::new(0.5, 0.0, 0.5)), (bar, DVec3::new(0.9, 1.0, 0.5))] {
            let child = child.expect("valid");
            let repeated =
                Repeated::<T>::of(&Sdf::new(Node::Repeat { child: child.clone(), period })).expect("a repetition");
            let own = node::<T>(&child);
            let axes: Vec<usize> = (0..3).filter(|&a| period[a] > 0.0).collect();
            for (i, p) in points().enumerate() {
                let q = repeat_point(V3::<T>::splat(p), period);
                let mut want = own(&q);
                for combo in 1..(1usize << axes.len()) {
                    let mut n = q;
                    for (bit, &a) in axes.iter().enumerate() {
                        if combo & (1 << bit) != 0 {
                            n = n.with(a, q.get(a) - T::splat(period[a]) * q.get(a).sign_nonzero());
                        }
                    }
                    want = want.min(own(&n));
                }
                let v = V3::<T>::splat(p);
                assert_same_bits(repeated.eval(&v), want, "repetition", p);
                // Ceilings below, near and above the distance.
                let ceiling = T::splat([0.01, 0.1, 0.3, 1.0][i % 4]);
                assert_same_bits(ceiling.min(repeated.eval_below(&v, ceiling)), ceiling.min(want), "ceiling", p);
            }
        }
    }

    #[test]
    fn repetition_skips_only_copies_that_cannot_be_nearer() {
        for_every_lane_type!(skipped_copies_change_nothing);
    }

    /// A floor of studs, as a union with its plane (where the union hands the plane's distance
    /// to the studs as their ceiling), moved as `.translate` moves it; with a third child (the
    /// union's loop), and with a second repetition for a ceiling: the bits of the minimum of the
    /// children's own closures.
    fn studded_floor_is_the_minimum<T: Real>() {
        let studs = cylinder(0.08, 0.03)
            .and_then(|c| c.repeat(DVec3::new(0.5, 0.0, 0.5)))
            .and_then(|r| r.translate(DVec3::new(0.1, -0.02, 0.0)))
            .expect("valid");
        let rods = box3(DVec3::new(0.05, 0.4, 0.05)).and_then(|b| b.repeat(DVec3::new(0.7, 0.0, 0.0))).expect("valid");
        let flat = plane(DVec3::Y, 0.0).expect("valid");
        let post = box3(DVec3::new(0.2, 0.6, 0.2)).and_then(|b| b.translate(DVec3::new(0.3, 0.0, 0.4))).expect("valid");
        for children in [vec![flat.clone(), studs.clone()], vec![studs.clone(), flat, post], vec![rods, studs]] {
            let union = compile::<T>(&crate::sdf::simplify(&Sdf::union_all(&children).expect("non-empty")));
            assert_union_is_minimum(&union, &children, points(), "union with repetitions");
        }
    }

    #[test]
    fn a_union_with_a_repetition_is_the_minimum() {
        for_every_lane_type!(studded_floor_is_the_minimum);
    }
}
