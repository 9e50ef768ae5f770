//! Domain operations: repetition, mirroring, rounding, shells, twist and bend.
//!
//! Twist and bend are not isometries; their correction is a *local* Lipschitz bound (see
//! [`warp_correct`]) instead of a global constant, so they stay safe at any radius.

use super::bounds::Aabb;
use super::error::{finite, invalid, non_negative, non_negative3, positive};
use super::primitives::box_distance;
use super::{Node, Primitive, Sdf, SdfError};
use crate::lanes::{Real, V3};
use glam::DVec3;

impl Sdf {
    /// Repeats the shape forever with period `p` per axis (0 leaves that axis alone). The shape
    /// must fit inside one cell on every repeated axis, so no cell's copy overlaps a neighbour.
    pub fn repeat(&self, period: impl Into<DVec3>) -> Result<Sdf, SdfError> {
        let period = non_negative3("repeat", "period", period.into())?;
        if period == DVec3::ZERO {
            return Ok(self.clone());
        }
        let b = self.bounds();
        for axis in 0..3 {
            let p = period[axis];
            if p > 0.0 && !(b.min[axis] >= -0.5 * p && b.max[axis] <= 0.5 * p) {
                return Err(invalid(
                    "repeat",
                    ["period.x", "period.y", "period.z"][axis],
                    p,
                    "at least twice the shape's extent from the origin on that axis",
                ));
            }
        }
        Ok(Sdf::new(Node::Repeat { child: self.clone(), period }))
    }
    /// Mirrors across the YZ plane: the shape's +X half is reflected onto −X.
    pub fn mirror_x(&self) -> Sdf {
        self.mirror([true, false, false])
    }
    /// Mirrors across the XZ plane.
    pub fn mirror_y(&self) -> Sdf {
        self.mirror([false, true, false])
    }
    /// Mirrors across the XY plane.
    pub fn mirror_z(&self) -> Sdf {
        self.mirror([false, false, true])
    }
    /// Mirrors across the chosen coordinate planes.
    pub fn mirror(&self, axes: [bool; 3]) -> Sdf {
        Sdf::new(Node::Mirror { child: self.clone(), axes })
    }
    /// Grows the shape by `r`, rounding its edges.
    pub fn round(&self, r: f64) -> Result<Sdf, SdfError> {
        Ok(Sdf::new(Node::Round { child: self.clone(), r: non_negative("round", "radius", r)? }))
    }
    /// Hollows the shape into a shell of half thickness `th` around its surface.
    pub fn shell(&self, th: f64) -> Result<Sdf, SdfError> {
        Ok(Sdf::new(Node::Shell { child: self.clone(), thickness: positive("shell", "thickness", th)? }))
    }
    /// Twists the shape about +Y by `k` radians per unit of height.
    pub fn twist(&self, k: f64) -> Result<Sdf, SdfError> {
        Ok(Sdf::new(Node::Twist { child: self.clone(), k: finite("twist", "rate", k)? }))
    }
    /// Bends the shape in the XY plane by `k` radians per unit along X.
    pub fn bend(&self, k: f64) -> Result<Sdf, SdfError> {
        Ok(Sdf::new(Node::Bend { child: self.clone(), k: finite("bend", "rate", k)? }))
    }
}

/// A non-uniform scale of a sphere, an ellipsoid or a box (perhaps translated first, as a tree
/// moved around the camera has it), as that primitive with scaled sizes and the offset it then
/// needs: exact for the box, and for the others the ellipsoid's bound, much tighter near a
/// squashed sphere's rim than the min-factor bound of a scaled child (the same surface either way).
pub(crate) fn scaled_primitive(child: &Sdf, s: DVec3) -> Option<(Primitive, DVec3)> {
    let (leaf, offset) = match child.node() {
        Node::Rigid { child, rot, offset } if *rot == glam::DMat3::IDENTITY => (child, *offset),
        _ => (child, DVec3::ZERO),
    };
    let prim = match leaf.node() {
        Node::Primitive(Primitive::Sphere { r }) => Primitive::Ellipsoid { radii: s * *r },
        Node::Primitive(Primitive::Ellipsoid { radii }) => Primitive::Ellipsoid { radii: s * *radii },
        Node::Primitive(Primitive::Box { half }) => Primitive::Box { half: s * *half },
        _ => return None,
    };
    // p/s − o lies in the child where p − s·o lies in the scaled primitive.
    Some((prim, s * offset))
}

/// The point in the repeated cell: `p − period·round(p / period)` on repeated axes.
#[inline]
pub(crate) fn repeat_point<T: Real>(p: V3<T>, period: DVec3) -> V3<T> {
    let axis = |v: T, per: f64| {
        if per > 0.0 { v - T::splat(per) * (v * T::splat(1.0 / per)).round() } else { v }
    };
    V3::new(axis(p.x, period.x), axis(p.y, period.y), axis(p.z, period.z))
}

/// Twist's inverse map and the radius its distortion grows with: `(R_y(−k·y)·p, |p.xz|)`.
#[inline]
pub(crate) fn twist_point<T: Real>(p: V3<T>, k: f64) -> (V3<T>, T) {
    let (s, c) = (p.y * T::splat(k)).sin_cos();
    let q = V3::new(c * p.x - s * p.z, p.y, s * p.x + c * p.z);
    (q, (p.x * p.x + p.z * p.z).sqrt())
}

/// Bend's inverse map and its distortion radius: `(R_z(−k·x)·p, |p.xy|)`.
#[inline]
pub(crate) fn bend_point<T: Real>(p: V3<T>, k: f64) -> (V3<T>, T) {
    let (s, c) = (p.x * T::splat(k)).sin_cos();
    let q = V3::new(c * p.x + s * p.y, c * p.y - s * p.x, p.z);
    (q, (p.x * p.x + p.y * p.y).sqrt())
}

/// Safe distance after a bend, whose Jacobian norm at radius ρ is at most `1 + |k|·ρ`.
///
/// Within a ball of radius δ around p the radius is at most ρ + δ, so the warped function changes
/// by at most δ·(1 + |k|(ρ + δ)). The largest δ with that change ≤ |f| solves
/// |k|δ² + (1 + |k|ρ)δ − |f| = 0; the form `2f / (a + √(a² + 4|k||f|))` is its stable root (it
/// needs no division by k) and is itself 1-Lipschitz (moving p by h moves |f| by at most
/// h·(1 + |k|ρ) and ρ by at most h, and the root's implicit derivative turns that into h).
#[inline]
pub(crate) fn warp_correct<T: Real>(f: T, rho: T, k: f64) -> T {
    let (f, rho) = (f.clamp_huge(), rho.clamp_huge());
    let k = T::splat(k.abs());
    let a = T::one() + k * rho;
    let two = T::splat(2.0);
    two * f / (a + (a * a + T::splat(4.0) * k * f.abs()).sqrt())
}

/// Safe distance after a twist: its Jacobian, in the cylindrical frame at radius ρ, is a shear by
/// `s = |k|·ρ`, whose norm is `σ(s) = (s + √(s² + 4)) / 2` (at most `1 + s`, and near 1 + s/2 for
/// small s), so the steps are up to 1.25 times the bend's bound at every nesting level.
///
/// Within a ball of radius δ the shear is at most `|k|(ρ + δ)`, and since σ² − sσ − 1 = 0 the
/// largest safe δ (δ·σ(|k|(ρ + δ)) = |f|) solves (1 + |k||f|)δ² + |k|ρ|f|δ − f² = 0, whose stable
/// root is `2f / (|k|ρ + √(k²ρ² + 4|k||f| + 4))`; 1-Lipschitz by the same argument as the bend's.
#[inline]
pub(crate) fn twist_correct<T: Real>(f: T, rho: T, k: f64) -> T {
    let (f, rho) = (f.clamp_huge(), rho.clamp_huge());
    let k = T::splat(k.abs());
    let s = k * rho;
    let four = T::splat(4.0);
    T::splat(2.0) * f / (s + (s * s + four * k * f.abs() + four).sqrt())
}

/// The region a warped shape stays in, as a rectangle of the half-plane (ρ, h) about the warp's
/// axis: twist and bend rotate points about an axis (Y, Z), so they keep the distance ρ to it and
/// the height h along it, and the warped shape lies in the solid of revolution of its child's box.
/// The distance to that solid (this rectangle's, in the half-plane) is a 1-Lipschitz lower bound
/// of the warped shape's distance, tighter than its bounding box: a child off the axis gives a
/// ring, not a column. `None` where the child's box bounds neither ρ nor h.
///
/// Both warps also keep the distance r to the origin (they rotate about axes through it), and so
/// do mirrors: the ring is intersected with the spherical shell [r_min, r_max] of the child,
/// carried exactly through nested warps, where the box of a warp of a warp has grown each time.
#[derive(Clone, Copy, Debug, PartialEq)]
pub(crate) struct WarpRing {
    /// The rectangle's centre, (ρ, h).
    pub centre: (f64, f64),
    /// Its half extents (1e30 on an unbounded side: no point reaches it).
    pub half: (f64, f64),
    /// The shell's middle radius and half thickness (0 and 1e30 when unbounded).
    pub shell: (f64, f64),
}

/// The range of distances to the origin that the interior of `s` can have: exact through warps
/// and mirrors (which keep it), scaled by scales, from the box elsewhere.
fn origin_range(s: &Sdf) -> (f64, f64) {
    let from_box = |b: Aabb| {
        if b.is_empty() {
            return (0.0, 0.0);
        }
        let near = DVec3::ZERO.clamp(b.min, b.max).length();
        (near, b.min.abs().max(b.max.abs()).length())
    };
    let grown = |(lo, hi): (f64, f64), by: f64| ((lo - by).max(0.0), hi + by);
    match s.node() {
        Node::Twist { child, .. } | Node::Bend { child, .. } | Node::Mirror { child, .. } => origin_range(child),
        Node::Material { child, .. } => origin_range(child),
        Node::Difference(a, _) => origin_range(a),
        Node::Scale { child, s } => {
            let (lo, hi) = origin_range(child);
            (lo * s, hi * s)
        }
        Node::Round { child, r } => grown(origin_range(child), *r),
        Node::Shell { child, thickness } => grown(origin_range(child), *thickness),
        Node::Union(c) => {
            c.iter().map(origin_range).fold((f64::INFINITY, 0.0), |(a, b), (lo, hi)| (a.min(lo), b.max(hi)))
        }
        _ => from_box(s.bounds()),
    }
}

impl WarpRing {
    /// The ring of a warp of `child` about `axis`, whose plane of rotation holds the axes
    /// `radial`.
    pub(crate) fn of(child: &Sdf, radial: (usize, usize), axis: usize) -> Option<WarpRing> {
        let b = child.bounds();
        if b.is_empty() {
            return None;
        }
        let finite = |a: usize| b.min[a].is_finite() && b.max[a].is_finite();
        let rho = (finite(radial.0) && finite(radial.1)).then(|| {
            let near = |a: usize| b.min[a].max(0.0) + (-b.max[a]).max(0.0);
            let far = |a: usize| b.min[a].abs().max(b.max[a].abs());
            let (lo, hi) = (near(radial.0).hypot(near(radial.1)), far(radial.0).hypot(far(radial.1)));
            // A solid column is [−hi, hi]: ρ = 0 is inside it, not on an edge.
            let lo = if lo > 0.0 { lo } else { -hi };
            (0.5 * (lo + hi), 0.5 * (hi - lo))
        });
        let h = finite(axis).then(|| (0.5 * (b.min[axis] + b.max[axis]), 0.5 * (b.max[axis] - b.min[axis])));
        let (lo, hi) = origin_range(child);
        let shell = (hi.is_finite() && lo <= hi).then(|| {
            let lo = if lo > 0.0 { lo } else { -hi };
            (0.5 * (lo + hi), 0.5 * (hi - lo))
        });
        if rho.is_none() && h.is_none() && shell.is_none() {
            return None;
        }
        let (rho, h) = (rho.unwrap_or((0.0, 1e30)), h.unwrap_or((0.0, 1e30)));
        Some(WarpRing { centre: (rho.0, h.0), half: (rho.1, h.1), shell: shell.unwrap_or((0.0, 1e30)) })
    }

    /// The signed distance to the ring, cut to the shell, from a point `p` at radius `rho` from
    /// the axis and height `h` along it: the larger of the two distances, a lower bound of the
    /// distance to their intersection.
    #[inline]
    pub(crate) fn distance<T: Real>(&self, p: &V3<T>, rho: T, h: T) -> T {
        let (cr, ch) = (T::splat(self.centre.0), T::splat(self.centre.1));
        let q = V3::new(rho - cr, h - ch, T::zero());
        let ring = box_distance(q, V3::new(T::splat(self.half.0), T::splat(self.half.1), T::splat(1e30)));
        let r = p.length().clamp_huge();
        ring.max((r - T::splat(self.shell.0)).abs() - T::splat(self.shell.1))
    }
}
