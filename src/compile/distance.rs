//! The distance closure builder.

use super::balls::fuse_balls;
use super::inline::{Child, inline_leaf};
use super::repeat::Repeated;
use super::rigid::rigid;
use super::union::{PruneBound, closure_pair, nearest_first};
use crate::lanes::{Real, V3};
use crate::sdf::{
    Blend, Leaf, Node, Primitive, Sdf, WarpRing, bend_point, box_distance, repeat_point, scaled_primitive, smooth_max,
    smooth_min, twist_correct, twist_point, warp_correct,
};
use glam::DVec3;

/// A compiled distance function over lane type `T`.
pub type Eval<T> = Box<dyn Fn(&V3<T>) -> T + Send + Sync>;

/// Largest coordinate magnitude evaluated: points beyond are clamped onto this box first, so that
/// squares cannot overflow f32 even under nested scaling (such points are far past any `max_dist`).
pub const MAX_COORD: f64 = 1e12;

/// Compiles a (preferably [simplified](crate::sdf::simplify)) tree into a closure over `T`.
/// Finite points always give finite distances: coordinates are clamped to ±`MAX_COORD` (1e12).
pub fn compile<T: Real>(s: &Sdf) -> Eval<T> {
    let f = node::<T>(s);
    let lim = T::splat(MAX_COORD);
    Box::new(move |p| {
        // Constant first: the `a < b ? a : b` rule passes a NaN coordinate through.
        let c = |v: T| lim.min((-lim).max(v));
        f(&V3::new(c(p.x), c(p.y), c(p.z)))
    })
}

/// Compiles `s` without [`compile`]'s clamp, for callers whose every point lies within
/// ±[`MAX_COORD`] (the march's, the cones' and the normals' points lie within `max_dist` ≤ 1e9 of
/// the eye): there the clamp changes no coordinate, so the values are [`compile`]'s bit for bit,
/// for a closure call and six comparisons less an evaluation (3-4 % of Part 6's frame).
pub(crate) fn compile_unclamped<T: Real>(s: &Sdf) -> Eval<T> {
    node::<T>(s)
}

/// Compiles one node (children recursively), without the root's clamp.
pub(crate) fn node<T: Real>(s: &Sdf) -> Eval<T> {
    match s.node() {
        Node::Primitive(p) => primitive(p),
        Node::Union(c) => super::union::union(c).unwrap_or_else(|| nary::<T, true>(c)),
        Node::Intersect(c) => nary::<T, false>(c),
        Node::Difference(a, b) => {
            let (a, b) = (Child::<T>::of(a), Child::<T>::of(b));
            Box::new(move |p| a.eval(p).max(-b.eval(p)))
        }
        Node::Smooth { blend, a, b, k } => {
            let (fa, fb) = (Child::<T>::of(a), Child::<T>::of(b));
            let (k, inv_k) = (T::splat(*k), T::splat(1.0 / *k));
            match blend {
                Blend::Union => Box::new(move |p| smooth_min(fa.eval(p), fb.eval(p), k, inv_k)),
                Blend::Intersect => Box::new(move |p| smooth_max(fa.eval(p), fb.eval(p), k, inv_k)),
                Blend::Difference => Box::new(move |p| smooth_max(fa.eval(p), -fb.eval(p), k, inv_k)),
            }
        }
        Node::Rigid { child, offset, .. } if matches!(child.node(), Node::Primitive(Primitive::Sphere { .. })) => {
            sphere_at::<T>(child, *offset)
        }
        Node::Rigid { child, rot, offset } => match child.node() {
            // A moved primitive is one closure: the motion inlined into the leaf's.
            Node::Primitive(Primitive::Box { half }) => {
                let h = V3::<T>::splat(*half);
                rigid(move |q: &V3<T>| box_distance(*q, h), rot, *offset)
            }
            Node::Primitive(p) => {
                let leaf = Leaf::<T>::new(p);
                rigid(move |q: &V3<T>| leaf.eval(*q), rot, *offset)
            }
            _ => rigid(node::<T>(child), rot, *offset),
        },
        Node::Scale { child, s } => {
            let f = node::<T>(child);
            let (s, inv) = (T::splat(*s), T::splat(1.0 / *s));
            Box::new(move |p| f(&(*p * inv)) * s)
        }
        Node::ScaleXyz { child, s } if let Some((prim, offset)) = scaled_primitive(child, *s) => {
            let f = primitive::<T>(&prim);
            if offset == DVec3::ZERO {
                return f;
            }
            let off = V3::<T>::splat(offset);
            Box::new(move |p| f(&(*p - off)))
        }
        Node::ScaleXyz { child, s } => {
            let f = node::<T>(child);
            let inv = V3::<T>::splat(DVec3::ONE / *s);
            let m = T::splat(s.min_element());
            Box::new(move |p| f(&p.mul_elem(inv)) * m)
        }
        Node::Repeat { child, period } => {
            let r = Repeated::<T>::new(child, *period, None);
            Box::new(move |p| r.eval(p))
        }
        Node::Mirror { child, axes } => {
            let f = node::<T>(child);
            let [ax, ay, az] = *axes;
            Box::new(move |p| {
                let m = |v: T, on: bool| if on { v.abs() } else { v };
                f(&V3::new(m(p.x, ax), m(p.y, ay), m(p.z, az)))
            })
        }
        Node::Round { child, r } => {
            let (f, r) = (node::<T>(child), T::splat(*r));
            Box::new(move |p| f(p) - r)
        }
        Node::Shell { child, thickness } => {
            let (f, th) = (node::<T>(child), T::splat(*thickness));
            Box::new(move |p| f(p).abs() - th)
        }
        Node::Twist { child, k } => warp(
            child,
            *k,
            WarpRing::of(child, (0, 2), 1),
            |p: &V3<T>, k| {
                let (q, rho) = twist_point(*p, k);
                (q, rho, p.y)
            },
            twist_correct::<T>,
        ),
        Node::Bend { child, k } => warp(
            child,
            *k,
            WarpRing::of(child, (0, 1), 2),
            |p: &V3<T>, k| {
                let (q, rho) = bend_point(*p, k);
                (q, rho, p.z)
            },
            warp_correct::<T>,
        ),
        Node::Material { child, .. } => node(child),
    }
}

/// A warp of `child` by `k`: `to_child` maps a point into the child (with its radius ρ from the
/// warp's axis and its height along it), `correct` turns the child's distance into a safe one,
/// and where the child has a ring the result is raised to the distance to it.
fn warp<T: Real>(
    child: &Sdf,
    k: f64,
    ring: Option<WarpRing>,
    to_child: impl Fn(&V3<T>, f64) -> (V3<T>, T, T) + Send + Sync + 'static,
    correct: impl Fn(T, T, f64) -> T + Send + Sync + 'static,
) -> Eval<T> {
    let f = node::<T>(child);
    match ring {
        Some(ring) => Box::new(move |p| {
            let (q, rho, h) = to_child(p, k);
            correct(f(&q), rho, k).max(ring.distance(p, rho, h))
        }),
        None => Box::new(move |p| {
            let (q, rho, _) = to_child(p, k);
            correct(f(&q), rho, k)
        }),
    }
}

fn primitive<T: Real>(p: &Primitive) -> Eval<T> {
    match *p {
        // The hottest leaves get closures of their own (no match on the kind per call).
        Primitive::Sphere { r } => {
            let r = T::splat(r);
            Box::new(move |p| p.length() - r)
        }
        Primitive::Box { half } => {
            let h = V3::<T>::splat(half);
            Box::new(move |p| box_distance(*p, h))
        }
        _ => {
            let leaf = Leaf::<T>::new(p);
            Box::new(move |q| leaf.eval(*q))
        }
    }
}

/// A sphere centred at `c` (camera-relative). When the sphere is large next to its distance from
/// the camera (a planet under it), `|q − c| − r` would cancel two large numbers; the form
/// `(|q|² − 2 q·c + (|c|² − r²)) / (|q − c| + r)` keeps the cancellation in f64, at compile time.
fn sphere_at<T: Real>(sphere: &Sdf, c: DVec3) -> Eval<T> {
    let Node::Primitive(Primitive::Sphere { r }) = *sphere.node() else { return node(sphere) };
    let cc = V3::<T>::splat(c);
    let rr = T::splat(r);
    if r < 0.5 * c.length() {
        return Box::new(move |q| (*q - cc).length() - rr);
    }
    let k = T::splat(c.length_squared() - r * r);
    let two_c = V3::<T>::splat(2.0 * c);
    // Components are held within ±1e15 so |q|² cannot overflow f32 (∞/∞ would be NaN).
    let lim = T::splat(1e15);
    Box::new(move |q| {
        let q = V3::new(lim.min((-lim).max(q.x)), lim.min((-lim).max(q.y)), lim.min((-lim).max(q.z)));
        (q.dot(q - two_c) + k) / ((q - cc).length() + rr)
    })
}

/// `min` (union) or `max` (intersection) over the children; a const parameter rather than a
/// function pointer, so the operation inlines. A union's spheres of one radius are fused first.
fn nary<T: Real, const UNION: bool>(children: &[Sdf]) -> Eval<T> {
    let op = |a: T, b: T| if UNION { a.min(b) } else { a.max(b) };
    let (balls, rest) = if UNION { fuse_balls::<T>(children) } else { (Vec::new(), children.iter().collect()) };
    // Primitive children are evaluated in this closure, the others through their own; a
    // union's repetitions last, each under the minimum so far (see `Repeated::eval_below`).
    let (mut leaves, mut fs, mut repeats) = (Vec::new(), Vec::new(), Vec::new());
    let mut fs_bounds = Vec::new();
    for c in rest {
        match inline_leaf::<T>(c) {
            Some(leaf) => leaves.push(leaf),
            None if UNION => match Repeated::of(c) {
                Some(r) => repeats.push(r),
                None => {
                    fs_bounds.push(PruneBound::of(c));
                    fs.push(node::<T>(c));
                }
            },
            None => fs.push(node::<T>(c)),
        }
    }
    // A union of repetitions alone evaluates the first as it is.
    if balls.len() + leaves.len() + fs.len() == 0
        && let Some(r) = repeats.pop()
    {
        fs_bounds.push(None);
        fs.push(Box::new(move |p| r.eval(p)));
    }
    let (inline, closures) = (balls.len() + leaves.len(), fs.len() + repeats.len());
    // One child that is a closure: the node is that closure (op with ±∞ leaves it as is).
    if inline == 0 && fs.len() == 1 && repeats.is_empty() {
        return fs.pop().expect("one child");
    }
    // A union of two closures (what per-tile pruning leaves of a scene's objects): the nearer
    // box first, the other only where its box does not rule it out. Where one child is inline
    // the test stays out (Part 6's balls and nut: the nut's test cost its frame 10 %).
    if UNION
        && inline == 0
        && fs.len() == 2
        && repeats.is_empty()
        && fs_bounds.iter().any(Option::is_some)
        && let (Some(g), Some(f), Some(gb), Some(fb)) = (fs.pop(), fs.pop(), fs_bounds.pop(), fs_bounds.pop())
    {
        return closure_pair((f, fb), (g, gb));
    }
    // One or two children: no loop (a loop over closures kept the result in memory: Part 4's
    // intersection of a box and a scaled sphere took 33 ns an evaluation so, 22 without).
    if (1..=2).contains(&(inline + closures)) {
        let mut kids = balls
            .into_iter()
            .map(Child::Balls)
            .chain(leaves.into_iter().map(Child::Leaf))
            .chain(fs.into_iter().map(Child::Closure));
        let a = kids.next().expect("a child");
        return match (kids.next(), repeats.pop()) {
            (Some(b), _) => Box::new(move |p| op(a.eval(p), b.eval(p))),
            (None, Some(r)) => Box::new(move |p| {
                let d = a.eval(p);
                d.min(r.eval_below(p, d))
            }),
            (None, None) => Box::new(move |p| a.eval(p)),
        };
    }
    // A union of three or more evaluates its closures with a prune box after the others, each
    // only where its box does not rule it out on every lane.
    let (fs, boxed): (Vec<_>, Vec<_>) = if UNION {
        let (plain, boxed): (Vec<_>, Vec<_>) = fs.into_iter().zip(fs_bounds).partition(|(_, b)| b.is_none());
        (plain.into_iter().map(|(f, _)| f).collect(), boxed.into_iter().filter_map(|(f, b)| Some((f, b?))).collect())
    } else {
        (fs, Vec::new())
    };
    // ±∞ is what op leaves any distance as.
    let start = T::splat(if UNION { f64::INFINITY } else { f64::NEG_INFINITY });
    Box::new(move |p| {
        let mut d = start;
        for group in &balls {
            d = op(d, group.eval(p));
        }
        for leaf in &leaves {
            d = op(d, leaf.eval(p));
        }
        for f in &fs {
            d = op(d, f(p));
        }
        if !boxed.is_empty() {
            d = nearest_first(&boxed, p, d);
        }
        for r in &repeats {
            d = d.min(r.eval_below(p, d));
        }
        d
    })
}

/// A compiled map from a point to the point a node evaluates its child at.
pub(crate) type PointMap<T> = Box<dyn Fn(&V3<T>) -> V3<T> + Send + Sync>;

/// For a node with one child, the point at which it evaluates that child.
pub(crate) fn point_map<T: Real>(s: &Sdf) -> PointMap<T> {
    match s.node() {
        Node::Rigid { rot, offset, .. } => {
            let off = V3::<T>::splat(*offset);
            let rows = V3::<T>::rows_of_transpose(rot);
            Box::new(move |p| (*p - off).mat_mul(&rows))
        }
        Node::Scale { s, .. } => {
            let inv = T::splat(1.0 / *s);
            Box::new(move |p| *p * inv)
        }
        Node::ScaleXyz { s, .. } => {
            let inv = V3::<T>::splat(DVec3::ONE / *s);
            Box::new(move |p| p.mul_elem(inv))
        }
        Node::Repeat { period, .. } => {
            let period = *period;
            Box::new(move |p| repeat_point(*p, period))
        }
        Node::Mirror { axes, .. } => {
            let [ax, ay, az] = *axes;
            Box::new(move |p| {
                let m = |v: T, on: bool| if on { v.abs() } else { v };
                V3::new(m(p.x, ax), m(p.y, ay), m(p.z, az))
            })
        }
        Node::Twist { k, .. } => {
            let k = *k;
            Box::new(move |p| twist_point(*p, k).0)
        }
        Node::Bend { k, .. } => {
            let k = *k;
            Box::new(move |p| bend_point(*p, k).0)
        }
        _ => Box::new(|p| *p),
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::compile::same_bits::{assert_same_bits, for_every_lane_type};
    use crate::sdf::{box3, simplify, sphere, torus};

    /// Inside the clamp's box (the march's points, up to 1e9 from an eye up to 5e11 out) the
    /// closure without the clamp gives the clamped one's bits.
    fn unclamped_is_clamped_inside<T: Real>() {
        let v = DVec3::new;
        let blend = sphere(1.0).and_then(|s| s.smooth_union(&box3(v(0.5, 2.0, 0.5))?, 0.3)).expect("valid");
        let twisted = torus(1.0, 0.2).and_then(|t| t.twist(0.7)).and_then(|t| t.rotate_x(0.4)).expect("valid");
        for tree in [blend, twisted].map(|s| simplify(&s)) {
            let (clamped, unclamped) = (compile::<T>(&tree), compile_unclamped::<T>(&tree));
            for i in 0..400 {
                let a = i as f64 * 0.377;
                let scale = [1.0, 10.0, 1e4, 1e9, 4e11][i % 5];
                let p = v(a.sin(), (1.3 * a).cos(), (0.7 * a).sin() - 0.2) * scale;
                assert_same_bits(unclamped(&V3::splat(p)), clamped(&V3::splat(p)), "unclamped", p);
            }
        }
    }

    #[test]
    fn the_unclamped_closure_is_the_clamped_one_inside_the_box() {
        for_every_lane_type!(unclamped_is_clamped_inside);
    }
}
