//! The distance closure builder.

use crate::lanes::{Real, V3};
use crate::sdf::{
    Blend, Node, Primitive, Sdf, bend_point, box_distance, eval_primitive, repeat_point, smooth_max, smooth_min,
    twist_point, warp_correct,
};
use glam::DVec3;

/// A compiled distance function over lane type `T`.
pub type Eval<T> = Box<dyn Fn(&V3<T>) -> T + Send + Sync>;

/// Compiles a (preferably [simplified](crate::sdf::simplify)) tree into a closure over `T`.
pub fn compile<T: Real>(s: &Sdf) -> Eval<T> {
    match s.node() {
        Node::Primitive(p) => primitive(p),
        Node::Union(c) => super::union::union(c).unwrap_or_else(|| nary::<T, true>(c)),
        Node::Intersect(c) => nary::<T, false>(c),
        Node::Difference(a, b) => {
            let (a, b) = (compile::<T>(a), compile::<T>(b));
            Box::new(move |p| a(p).max(-b(p)))
        }
        Node::Smooth { blend, a, b, k } => {
            let (fa, fb) = (compile::<T>(a), compile::<T>(b));
            let (k, inv_k) = (T::splat(*k), T::splat(1.0 / *k));
            match blend {
                Blend::Union => Box::new(move |p| smooth_min(fa(p), fb(p), k, inv_k)),
                Blend::Intersect => Box::new(move |p| smooth_max(fa(p), fb(p), k, inv_k)),
                Blend::Difference => Box::new(move |p| smooth_max(fa(p), -fb(p), k, inv_k)),
            }
        }
        Node::Rigid { child, offset, .. } if matches!(child.node(), Node::Primitive(Primitive::Sphere { .. })) => {
            sphere_at::<T>(child, *offset)
        }
        Node::Rigid { child, rot, offset } => {
            let f = compile::<T>(child);
            let off = V3::<T>::splat(*offset);
            if *rot == glam::DMat3::IDENTITY {
                return Box::new(move |p| f(&(*p - off)));
            }
            // local = rotᵀ·(p − offset): the rows of rotᵀ are the columns of rot.
            let rows = [rot.x_axis, rot.y_axis, rot.z_axis].map(|c| [T::splat(c.x), T::splat(c.y), T::splat(c.z)]);
            Box::new(move |p| f(&(*p - off).mat_mul(&rows)))
        }
        Node::Scale { child, s } => {
            let f = compile::<T>(child);
            let (s, inv) = (T::splat(*s), T::splat(1.0 / *s));
            Box::new(move |p| f(&(*p * inv)) * s)
        }
        Node::ScaleXyz { child, s } => {
            let f = compile::<T>(child);
            let inv = V3::<T>::splat(DVec3::ONE / *s);
            let m = T::splat(s.min_element());
            Box::new(move |p| f(&p.mul_elem(inv)) * m)
        }
        Node::Repeat { child, period } => repeat(child, *period),
        Node::Mirror { child, axes } => {
            let f = compile::<T>(child);
            let [ax, ay, az] = *axes;
            Box::new(move |p| {
                let m = |v: T, on: bool| if on { v.abs() } else { v };
                f(&V3::new(m(p.x, ax), m(p.y, ay), m(p.z, az)))
            })
        }
        Node::Round { child, r } => {
            let (f, r) = (compile::<T>(child), T::splat(*r));
            Box::new(move |p| f(p) - r)
        }
        Node::Shell { child, thickness } => {
            let (f, th) = (compile::<T>(child), T::splat(*thickness));
            Box::new(move |p| f(p).abs() - th)
        }
        Node::Twist { child, k } => {
            let (f, k) = (compile::<T>(child), *k);
            Box::new(move |p| {
                let (q, rho) = twist_point(*p, k);
                warp_correct(f(&q), rho, k)
            })
        }
        Node::Bend { child, k } => {
            let (f, k) = (compile::<T>(child), *k);
            Box::new(move |p| {
                let (q, rho) = bend_point(*p, k);
                warp_correct(f(&q), rho, k)
            })
        }
        Node::Material { child, .. } => compile(child),
    }
}

fn primitive<T: Real>(p: &Primitive) -> Eval<T> {
    match *p {
        // The hottest leaves get closures with their constants pre-rounded.
        Primitive::Sphere { r } => {
            let r = T::splat(r);
            Box::new(move |p| p.length() - r)
        }
        Primitive::Box { half } => {
            let h = V3::<T>::splat(half);
            Box::new(move |p| box_distance(*p, h))
        }
        _ => {
            let p = p.clone();
            Box::new(move |q| eval_primitive(&p, *q))
        }
    }
}

/// `min` (union) or `max` (intersection) over the children; a const parameter rather than a
/// function pointer, so the operation inlines.
/// A sphere centred at `c` (camera-relative). When the sphere is large next to its distance from
/// the camera (a planet under it), `|q − c| − r` would cancel two large numbers; the form
/// `(|q|² − 2 q·c + (|c|² − r²)) / (|q − c| + r)` keeps the cancellation in f64, at compile time.
fn sphere_at<T: Real>(sphere: &Sdf, c: DVec3) -> Eval<T> {
    let Node::Primitive(Primitive::Sphere { r }) = *sphere.node() else { return compile(sphere) };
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

fn nary<T: Real, const UNION: bool>(children: &[Sdf]) -> Eval<T> {
    let op = |a: T, b: T| if UNION { a.min(b) } else { a.max(b) };
    let mut fs: Vec<Eval<T>> = children.iter().map(compile::<T>).collect();
    if fs.len() == 2 {
        let (b, a) = (fs.pop().expect("two children"), fs.pop().expect("two children"));
        return Box::new(move |p| op(a(p), b(p)));
    }
    Box::new(move |p| {
        let mut d = fs[0](p);
        for f in &fs[1..] {
            d = op(d, f(p));
        }
        d
    })
}

/// Repetition: the copy in the point's own cell, guarded by the bounding boxes of the copies in the
/// neighbouring cells on the near side. The child fits inside its cell (checked when the node was
/// built), so every other copy lies beyond one of those boxes and the minimum never overestimates.
fn repeat<T: Real>(child: &Sdf, period: DVec3) -> Eval<T> {
    let f = compile::<T>(child);
    let b = child.bounds();
    let (c, h) = (V3::<T>::splat(b.center()), V3::<T>::splat(b.half_extents()));
    let axes: Vec<(usize, T)> = (0..3).filter(|&a| period[a] > 0.0).map(|a| (a, T::splat(period[a]))).collect();
    Box::new(move |p| {
        let q = repeat_point(*p, period);
        let mut d = f(&q);
        for &(a, per) in &axes {
            let qa = q.get(a);
            let n = q.with(a, qa - per * qa.sign_nonzero());
            d = d.min(box_distance(n - c, h));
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
            let rows = [rot.x_axis, rot.y_axis, rot.z_axis].map(|c| [T::splat(c.x), T::splat(c.y), T::splat(c.z)]);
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
