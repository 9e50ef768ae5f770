//! Conservative axis-aligned bounds: the box that holds every point where the function is below a
//! level. Level 0 is the shape's interior; smooth blends ask their children for a level above 0.

use super::{Blend, Node, Primitive, Sdf};
use crate::lanes::{Real, V3};
use glam::{DMat3, DVec3};

/// An axis-aligned box; components may be infinite (an unbounded shape), `min > max` means empty.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Aabb {
    /// Lower corner.
    pub min: DVec3,
    /// Upper corner.
    pub max: DVec3,
}

impl Aabb {
    /// The whole space.
    pub const EVERYTHING: Aabb = Aabb { min: DVec3::NEG_INFINITY, max: DVec3::INFINITY };
    /// No point at all.
    pub const EMPTY: Aabb = Aabb { min: DVec3::INFINITY, max: DVec3::NEG_INFINITY };

    /// A box centred at the origin with half extents `h`.
    pub fn centered(h: DVec3) -> Aabb {
        Aabb { min: -h, max: h }
    }
    /// Whether every component is finite.
    pub fn is_finite(&self) -> bool {
        self.min.is_finite() && self.max.is_finite()
    }
    /// Whether the box holds no point.
    pub fn is_empty(&self) -> bool {
        self.min.cmpgt(self.max).any()
    }
    /// The smallest box holding both.
    pub fn union(&self, o: &Aabb) -> Aabb {
        Aabb { min: self.min.min(o.min), max: self.max.max(o.max) }
    }
    /// The overlap of both.
    pub fn intersect(&self, o: &Aabb) -> Aabb {
        Aabb { min: self.min.max(o.min), max: self.max.min(o.max) }
    }
    /// Grown by `r` on every side.
    pub fn expand(&self, r: f64) -> Aabb {
        Aabb { min: self.min - DVec3::splat(r), max: self.max + DVec3::splat(r) }
    }
    /// Centre (finite boxes).
    pub fn center(&self) -> DVec3 {
        (self.min + self.max) * 0.5
    }
    /// Half extents (finite boxes).
    pub fn half_extents(&self) -> DVec3 {
        (self.max - self.min) * 0.5
    }
    /// The nearest and the farthest distance from `o` to a point of the box (0 for the nearest
    /// when `o` is inside; ∞ for the farthest when the box is unbounded).
    pub fn distance_range(&self, o: DVec3) -> (f64, f64) {
        let near = (self.min - o).max(o - self.max).max(DVec3::ZERO).length();
        let far = (o - self.min).abs().max((self.max - o).abs()).length();
        (near, if far.is_nan() { f64::INFINITY } else { far })
    }
    /// The box holding this box moved by `rot` then `offset`.
    pub fn transformed(&self, rot: &DMat3, offset: DVec3) -> Aabb {
        if !self.is_finite() {
            return if *rot == DMat3::IDENTITY {
                Aabb { min: self.min + offset, max: self.max + offset }
            } else {
                Aabb::EVERYTHING
            };
        }
        // Arvo's method: each output extent is the sum of |R| times the input extents.
        let c = *rot * self.center() + offset;
        let h = self.half_extents();
        let abs = DMat3::from_cols(rot.x_axis.abs(), rot.y_axis.abs(), rot.z_axis.abs());
        let e = abs * h;
        Aabb { min: c - e, max: c + e }
    }
    /// Entry and exit distances of rays `o + t·d` lane by lane (slab test in the lane type); a lane
    /// misses where entry ≥ exit. Tiny direction components are nudged so no 0·∞ appears.
    #[inline]
    pub fn ray_interval_lanes<T: Real>(&self, o: DVec3, d: &V3<T>) -> (T, T) {
        self.clip_from::<T>(o).interval(d)
    }
    /// Where rays `o + t·d` (an origin per lane) leave the box, for rays that start inside it or
    /// never enter it (≤ 0 then); ∞ on a lane whose ray runs along an unbounded axis only.
    #[inline]
    pub fn exit_lanes<T: Real>(&self, o: &V3<T>, d: &V3<T>) -> T {
        let mut exit = T::splat(f64::INFINITY);
        let tiny = T::splat(1e-20);
        for a in 0..3 {
            if self.min[a] == f64::NEG_INFINITY && self.max[a] == f64::INFINITY {
                continue;
            }
            let da = d.get(a);
            let inv = T::one() / T::select(da.abs().lt(tiny), tiny, da);
            let (ta, tb) = ((T::splat(self.min[a]) - o.get(a)) * inv, (T::splat(self.max[a]) - o.get(a)) * inv);
            exit = exit.min(ta.max(tb));
        }
        exit
    }
    /// The box's slabs relative to `o`, in lane type `T`: for clipping many rays from one origin.
    #[inline]
    pub fn clip_from<T: Real>(&self, o: DVec3) -> RayClip<T> {
        let slab = |a: usize| {
            let bounded = self.min[a] != f64::NEG_INFINITY || self.max[a] != f64::INFINITY;
            bounded.then(|| (T::splat(self.min[a] - o[a]), T::splat(self.max[a] - o[a])))
        };
        RayClip { slabs: [slab(0), slab(1), slab(2)] }
    }
}

/// An [`Aabb`] relative to a ray origin, in a lane type (see [`Aabb::clip_from`]).
#[derive(Clone, Copy, Debug)]
pub struct RayClip<T: Real> {
    /// Per axis, the slab's near and far planes relative to the origin (`None`: unbounded).
    slabs: [Option<(T, T)>; 3],
}

impl<T: Real> RayClip<T> {
    /// Entry and exit distances of rays with directions `d`, lane by lane.
    #[inline]
    pub fn interval(&self, d: &V3<T>) -> (T, T) {
        let (mut t0, mut t1) = (T::zero(), T::splat(f64::INFINITY));
        let tiny = T::splat(1e-20);
        for (a, slab) in self.slabs.iter().enumerate() {
            let Some((lo, hi)) = *slab else { continue };
            let da = d.get(a);
            let inv = T::one() / T::select(da.abs().lt(tiny), tiny, da);
            let (ta, tb) = (lo * inv, hi * inv);
            t0 = t0.max(ta.min(tb));
            t1 = t1.min(ta.max(tb));
        }
        (t0, t1)
    }
}

fn radial(b: &Aabb, a: usize, c: usize) -> f64 {
    let m = |i: usize| b.min[i].abs().max(b.max[i].abs());
    (m(a) * m(a) + m(c) * m(c)).sqrt()
}

/// Bounds of the interior (level 0).
pub(super) fn of(s: &Sdf) -> Aabb {
    level(s, 0.0)
}

/// The box holding every point `p` with `f(p) < l` (for `l ≥ 0`).
pub(super) fn level(s: &Sdf, l: f64) -> Aabb {
    match s.node() {
        Node::Primitive(p) => primitive(p, l),
        Node::Union(c) => c.iter().map(|c| level(c, l)).reduce(|a, b| a.union(&b)).unwrap_or(Aabb::EVERYTHING),
        Node::Intersect(c) => c.iter().map(|c| level(c, l)).reduce(|a, b| a.intersect(&b)).unwrap_or(Aabb::EVERYTHING),
        Node::Difference(a, _) => level(a, l),
        Node::Smooth { blend, a, b, k } => match blend {
            // The polynomial smooth minimum lies at most k/4 below min(a, b).
            Blend::Union => level(a, l + k * 0.25).union(&level(b, l + k * 0.25)),
            Blend::Intersect => level(a, l).intersect(&level(b, l)),
            Blend::Difference => level(a, l),
        },
        Node::Rigid { child, rot, offset } => level(child, l).transformed(rot, *offset),
        Node::Scale { child, s } => {
            let b = level(child, l / s);
            Aabb { min: b.min * *s, max: b.max * *s }
        }
        Node::ScaleXyz { child, s } => {
            let b = level(child, l / s.min_element());
            Aabb { min: b.min * *s, max: b.max * *s }
        }
        Node::Repeat { child, period } => {
            let b = level(child, l);
            let inf =
                |v: DVec3, sign: f64| DVec3::select(period.cmpgt(DVec3::ZERO), DVec3::splat(sign * f64::INFINITY), v);
            Aabb { min: inf(b.min, -1.0), max: inf(b.max, 1.0) }
        }
        Node::Mirror { child, axes } => {
            let mut b = level(child, l);
            for (a, &on) in axes.iter().enumerate() {
                if on {
                    let m = b.max[a].max(0.0);
                    b.min[a] = -m;
                    b.max[a] = m;
                }
            }
            b
        }
        Node::Round { child, r } => level(child, l + r),
        Node::Shell { child, thickness } => level(child, l + thickness),
        Node::Twist { .. } | Node::Bend { .. } if l > 0.0 => {
            // The compiled warp is at least the distance to its ring (`WarpRing`), which lies
            // inside its level-0 box, so it stays below l only within l of that box.
            let b = level(s, 0.0);
            if b.is_empty() { Aabb::EVERYTHING } else { b.expand(l) }
        }
        Node::Twist { child, .. } => {
            let b = level(child, 0.0);
            let r = radial(&b, 0, 2);
            Aabb { min: DVec3::new(-r, b.min.y, -r), max: DVec3::new(r, b.max.y, r) }
        }
        Node::Bend { child, .. } => {
            let b = level(child, 0.0);
            let r = radial(&b, 0, 1);
            Aabb { min: DVec3::new(-r, -r, b.min.z), max: DVec3::new(r, r, b.max.z) }
        }
        Node::Material { child, .. } => level(child, l),
    }
}

fn primitive(p: &Primitive, l: f64) -> Aabb {
    match *p {
        Primitive::Sphere { r } => Aabb::centered(DVec3::splat(r + l)),
        Primitive::Box { half } | Primitive::RoundBox { half, .. } => Aabb::centered(half + l),
        Primitive::Cylinder { r, half_h } => Aabb::centered(DVec3::new(r + l, half_h + l, r + l)),
        Primitive::Capsule { a, b, r } => {
            Aabb { min: a.min(b) - DVec3::splat(r + l), max: a.max(b) + DVec3::splat(r + l) }
        }
        Primitive::Torus { major, minor } => {
            Aabb::centered(DVec3::new(major + minor + l, minor + l, major + minor + l))
        }
        Primitive::Plane { normal, offset } => {
            // Axis-aligned half-spaces keep a finite side; any other plane is unbounded.
            let mut b = Aabb::EVERYTHING;
            for a in 0..3 {
                if normal[a].abs() == 1.0 {
                    let v = normal[a] * (offset + l);
                    if normal[a] > 0.0 { b.max[a] = v } else { b.min[a] = v }
                }
            }
            b
        }
        Primitive::Octahedron { s } => Aabb::centered(DVec3::splat(s + l)),
        Primitive::Ellipsoid { radii } => Aabb::centered(radii * (1.0 + l / radii.min_element())),
        Primitive::Cone { angle, height } => {
            let r = height * angle.tan() + l;
            Aabb { min: DVec3::new(-r, -l, -r), max: DVec3::new(r, height + l, r) }
        }
    }
}
