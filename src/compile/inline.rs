//! Leaves evaluated inside their parent's closure: the primitive children of a union or an
//! intersection (moved, turned or rotated) are kept as data and evaluated in the parent's loop,
//! one closure call for all of them instead of one (or two, with the motion) each. A closure
//! call costs the 16-lane packets about as much as a small leaf (the point is passed through
//! memory, the distance returned through it): Part 6's tree, compiled, took 1.6× a hand-inlined
//! version of it.

use super::balls::Balls;
use super::distance::{Eval, node};
use super::rigid::quarter_turns;
use crate::lanes::{Real, V3};
use crate::sdf::{Leaf, Node, Primitive, Sdf};

/// Where a leaf sees the parent's point `p`.
enum Place<T: Real> {
    /// At `p` itself.
    Here,
    /// At `p − offset`.
    Moved(V3<T>),
    /// At `p − offset` with its coordinates picked and negated (quarter turns).
    Turned(V3<T>, [usize; 3], V3<T>),
    /// At `rotᵀ·(p − offset)`, `rotᵀ` by rows.
    Rotated(V3<T>, [[T; 3]; 3]),
}

/// A primitive child and where it sees the point: what its closure would compute, as data.
pub(super) struct InlineLeaf<T: Real> {
    place: Place<T>,
    leaf: Leaf<T>,
}

impl<T: Real> InlineLeaf<T> {
    /// The child's distance at the parent's point `p`: the same arithmetic as its own closure.
    #[inline(always)]
    pub fn eval(&self, p: &V3<T>) -> T {
        let q = match &self.place {
            Place::Here => *p,
            Place::Moved(off) => *p - *off,
            Place::Turned(off, axis, sign) => {
                let q = *p - *off;
                V3::new(q.get(axis[0]), q.get(axis[1]), q.get(axis[2])).mul_elem(*sign)
            }
            Place::Rotated(off, rows) => (*p - *off).mat_mul(rows),
        };
        self.leaf.eval(q)
    }
}

/// `s` as an inline leaf, where it is a primitive, moved or not, that compiles to the plain
/// form of its kind (not a sphere large next to its distance from the origin, which has a
/// cancellation-free form of its own).
pub(super) fn inline_leaf<T: Real>(s: &Sdf) -> Option<InlineLeaf<T>> {
    match s.node() {
        Node::Material { child, .. } => inline_leaf(child),
        Node::Primitive(p) => Some(InlineLeaf { place: Place::Here, leaf: Leaf::new(p) }),
        Node::Rigid { child, rot, offset } => {
            let Node::Primitive(p) = child.node() else { return None };
            let off = V3::splat(*offset);
            let place = match p {
                // A sphere's rotation is moot (its closure ignores it).
                Primitive::Sphere { r } if *r < 0.5 * offset.length() => Place::Moved(off),
                Primitive::Sphere { .. } => return None,
                _ if *rot == glam::DMat3::IDENTITY => Place::Moved(off),
                _ => match quarter_turns(rot) {
                    Some((axis, sign)) => Place::Turned(off, axis, V3::splat(sign)),
                    None => Place::Rotated(off, V3::rows_of_transpose(rot)),
                },
            };
            Some(InlineLeaf { place, leaf: Leaf::new(p) })
        }
        _ => None,
    }
}

/// A child of a node with one or two (a difference, a blend, a union or intersection of two):
/// inline where it is a leaf or a fused group of spheres, its own closure otherwise.
pub(super) enum Child<T: Real> {
    Balls(Balls<T>),
    Leaf(InlineLeaf<T>),
    Closure(Eval<T>),
}

impl<T: Real> Child<T> {
    /// `s` compiled as a child.
    pub fn of(s: &Sdf) -> Self {
        match inline_leaf(s) {
            Some(leaf) => Child::Leaf(leaf),
            None => Child::Closure(node(s)),
        }
    }

    /// The child's distance at `p`.
    #[inline(always)]
    pub fn eval(&self, p: &V3<T>) -> T {
        match self {
            Child::Balls(balls) => balls.eval(p),
            Child::Leaf(leaf) => leaf.eval(p),
            Child::Closure(f) => f(p),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::compile;
    use crate::compile::same_bits::{assert_same_bits, for_every_lane_type};
    use crate::sdf::{box3, cylinder, octahedron, plane, simplify, smooth_min, sphere, torus};
    use glam::DVec3;
    use std::f64::consts::FRAC_PI_2;

    /// Primitives in every place: here, moved, turned, rotated; and a sphere too large to inline.
    fn children() -> Vec<Sdf> {
        let v = DVec3::new;
        vec![
            box3(v(0.5, 0.2, 0.4)).and_then(|b| b.translate(v(0.3, -0.2, 0.1))),
            cylinder(0.2, 0.8).and_then(|c| c.rotate_x(FRAC_PI_2)).and_then(|c| c.translate(v(-0.4, 0.0, 0.2))),
            torus(0.6, 0.1).and_then(|t| t.rotate(v(1.0, 2.0, 0.5), 0.7)),
            plane(v(0.0, 1.0, 0.0), -0.9),
            sphere(0.3).and_then(|s| s.translate(v(0.9, 0.4, 0.0))),
            sphere(5.0).and_then(|s| s.translate(v(0.0, -6.0, 0.0))),
            octahedron(0.5),
        ]
        .into_iter()
        // Simplified, as the renderer compiles them: nested motions become one.
        .map(|s| simplify(&s.expect("valid")))
        .collect()
    }

    #[test]
    fn moved_primitives_inline_and_a_large_sphere_does_not() {
        let inlined: Vec<bool> = children().iter().map(|c| inline_leaf::<f32>(c).is_some()).collect();
        assert_eq!(inlined, [true, true, true, true, true, false, true]);
    }

    /// A union, an intersection, a difference and a blend of inline leaves give the bits their
    /// own closures give.
    fn same_bits<T: Real>() {
        let children = children();
        let union = compile::<T>(&Sdf::union_all(&children).expect("non-empty"));
        let inter = compile::<T>(&children[1..].iter().fold(children[0].clone(), |a, b| a.intersect(b)));
        let diff = compile::<T>(&children[0].difference(&children[1]));
        let blend = compile::<T>(&children[2].smooth_union(&children[4], 0.2).expect("valid"));
        let own: Vec<Eval<T>> = children.iter().map(compile::<T>).collect();
        for i in 0..2000 {
            let a = i as f64 * 0.618;
            let p = DVec3::new(2.0 * a.sin(), (i % 17) as f64 * 0.2 - 1.6, 1.5 * (1.7 * a).cos());
            let v = V3::<T>::splat(p);
            let each: Vec<T> = own.iter().map(|f| f(&v)).collect();
            let min = each.iter().copied().reduce(|a, b| a.min(b)).expect("non-empty");
            let max = each.iter().copied().reduce(|a, b| a.max(b)).expect("non-empty");
            let (u, x, d, b) = (union(&v), inter(&v), diff(&v), blend(&v));
            let (k, inv_k) = (T::splat(0.2), T::splat(1.0 / 0.2));
            let (d_own, b_own) = (each[0].max(-each[1]), smooth_min(each[2], each[4], k, inv_k));
            assert_same_bits(u, min, "union", p);
            assert_same_bits(x, max, "intersection", p);
            assert_same_bits(d, d_own, "difference", p);
            assert_same_bits(b, b_own, "blend", p);
        }
    }

    #[test]
    fn inline_leaves_give_the_same_bits() {
        for_every_lane_type!(same_bits);
    }
}
