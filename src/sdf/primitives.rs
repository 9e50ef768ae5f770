//! Primitive shapes: builders that validate, and one generic distance formula each.

use super::error::{finite, finite3, invalid, non_negative, positive, positive3};
use super::{Node, Primitive, Sdf, SdfError};
use crate::lanes::{Real, V3};
use glam::DVec3;

fn prim(p: Primitive) -> Sdf {
    Sdf::new(Node::Primitive(p))
}

/// Sphere of radius `r` centred at the origin.
pub fn sphere(r: f64) -> Result<Sdf, SdfError> {
    Ok(prim(Primitive::Sphere { r: positive("sphere", "radius", r)? }))
}

/// Axis-aligned box with half extents `half`.
pub fn box3(half: impl Into<DVec3>) -> Result<Sdf, SdfError> {
    Ok(prim(Primitive::Box { half: positive3("box", "half extents", half.into())? }))
}

/// Cube with half size `h`.
pub fn cube(h: f64) -> Result<Sdf, SdfError> {
    let h = positive("cube", "half size", h)?;
    Ok(prim(Primitive::Box { half: DVec3::splat(h) }))
}

/// Box with half extents `half` and edges rounded by `r` (the outer size stays `half`).
pub fn round_box(half: impl Into<DVec3>, r: f64) -> Result<Sdf, SdfError> {
    let half = positive3("round_box", "half extents", half.into())?;
    let r = non_negative("round_box", "radius", r)?;
    if r > half.min_element() {
        return Err(invalid("round_box", "radius", r, "at most the smallest half extent"));
    }
    Ok(prim(Primitive::RoundBox { half, r }))
}

/// Capped cylinder standing along +Y with radius `r` and half height `half_h`.
pub fn cylinder(r: f64, half_h: f64) -> Result<Sdf, SdfError> {
    Ok(prim(Primitive::Cylinder {
        r: positive("cylinder", "radius", r)?,
        half_h: positive("cylinder", "half height", half_h)?,
    }))
}

/// Capsule: the segment `a`–`b` swept by a ball of radius `r`.
pub fn capsule(a: impl Into<DVec3>, b: impl Into<DVec3>, r: f64) -> Result<Sdf, SdfError> {
    Ok(prim(Primitive::Capsule {
        a: finite3("capsule", "a", a.into())?,
        b: finite3("capsule", "b", b.into())?,
        r: positive("capsule", "radius", r)?,
    }))
}

/// Torus lying in the XZ plane: ring radius `major`, tube radius `minor`.
pub fn torus(major: f64, minor: f64) -> Result<Sdf, SdfError> {
    Ok(prim(Primitive::Torus {
        major: positive("torus", "major radius", major)?,
        minor: positive("torus", "minor radius", minor)?,
    }))
}

/// Half-space below the plane `dot(p, n̂) = offset` (`normal` is normalised here).
pub fn plane(normal: impl Into<DVec3>, offset: f64) -> Result<Sdf, SdfError> {
    let n = finite3("plane", "normal", normal.into())?;
    let len = n.length();
    if len.is_nan() || len <= 1e-12 {
        return Err(invalid("plane", "normal", n.to_array(), "a non-zero vector"));
    }
    Ok(prim(Primitive::Plane { normal: n / len, offset: finite("plane", "offset", offset)? }))
}

/// Regular octahedron `|x| + |y| + |z| <= s`.
pub fn octahedron(s: f64) -> Result<Sdf, SdfError> {
    Ok(prim(Primitive::Octahedron { s: positive("octahedron", "size", s)? }))
}

/// Ellipsoid with semi-axes `radii`.
pub fn ellipsoid(radii: impl Into<DVec3>) -> Result<Sdf, SdfError> {
    Ok(prim(Primitive::Ellipsoid { radii: positive3("ellipsoid", "radii", radii.into())? }))
}

/// Capped cone: apex at (0, h, 0), base disc on y = 0, `angle` the half angle at the apex (radians).
pub fn cone(angle: f64, h: f64) -> Result<Sdf, SdfError> {
    let angle = positive("cone", "angle", angle)?;
    if angle >= std::f64::consts::FRAC_PI_2 {
        return Err(invalid("cone", "angle", angle, "a half angle below pi/2"));
    }
    Ok(prim(Primitive::Cone { angle, height: positive("cone", "height", h)? }))
}

/// Exact distance to a box of half extents `b` (the article's `cubeSDF`, generalised).
#[inline]
pub(crate) fn box_distance<T: Real>(p: V3<T>, b: V3<T>) -> T {
    let q = p.abs() - b;
    q.max_s(T::zero()).length() + q.max_elem().min(T::zero())
}

/// Length of a 2-vector.
#[inline]
fn len2<T: Real>(x: T, y: T) -> T {
    (x * x + y * y).sqrt()
}

/// A primitive with its per-evaluation constants computed once, in the lane type: what compiled
/// closures evaluate. All distance formulas are here, generic over the lane type.
#[derive(Clone, Copy, Debug)]
pub(crate) enum Leaf<T> {
    Sphere {
        r: T,
    },
    Box {
        half: V3<T>,
    },
    /// `inner` = half extents less the rounding radius.
    RoundBox {
        inner: V3<T>,
        r: T,
    },
    Cylinder {
        r: T,
        half_h: T,
    },
    /// `inv` = 1 / |b − a|² (0 for a point).
    Capsule {
        a: V3<T>,
        ba: V3<T>,
        inv: T,
        r: T,
    },
    Torus {
        major: T,
        minor: T,
    },
    Plane {
        normal: V3<T>,
        offset: T,
    },
    Octahedron {
        s: T,
    },
    /// `inv` = 1 / radii, `scale` = the smallest radius; `flat` and `long` the capped cylinders
    /// around it along its shortest and its longest axis.
    Ellipsoid {
        inv: V3<T>,
        scale: T,
        flat: Around<T>,
        long: Around<T>,
    },
    /// The capped cone's corner `q = (h·tan θ, −h)`, with 1 / |q|² and 1 / q.x.
    Cone {
        height: T,
        qx: T,
        qy: T,
        inv_qq: T,
        inv_qx: T,
    },
}

impl<T: Real> Leaf<T> {
    /// The constants of `prim` in lane type `T`.
    pub fn new(prim: &Primitive) -> Self {
        let c = T::splat;
        match *prim {
            Primitive::Sphere { r } => Leaf::Sphere { r: c(r) },
            Primitive::Box { half } => Leaf::Box { half: V3::splat(half) },
            Primitive::RoundBox { half, r } => Leaf::RoundBox { inner: V3::splat(half - DVec3::splat(r)), r: c(r) },
            Primitive::Cylinder { r, half_h } => Leaf::Cylinder { r: c(r), half_h: c(half_h) },
            Primitive::Capsule { a, b, r } => {
                let ba = b - a;
                let inv = if ba.length_squared() > 0.0 { 1.0 / ba.length_squared() } else { 0.0 };
                Leaf::Capsule { a: V3::splat(a), ba: V3::splat(ba), inv: c(inv), r: c(r) }
            }
            Primitive::Torus { major, minor } => Leaf::Torus { major: c(major), minor: c(minor) },
            Primitive::Plane { normal, offset } => Leaf::Plane { normal: V3::splat(normal), offset: c(offset) },
            Primitive::Octahedron { s } => Leaf::Octahedron { s: c(s) },
            Primitive::Ellipsoid { radii } => Leaf::Ellipsoid {
                inv: V3::splat(DVec3::ONE / radii),
                scale: c(radii.min_element()),
                flat: Around::new(radii, radii.min_position()),
                long: Around::new(radii, radii.max_position()),
            },
            Primitive::Cone { angle, height } => {
                let (qx, qy) = (height * angle.tan(), -height);
                let inv_qq = 1.0 / (qx * qx + qy * qy);
                Leaf::Cone { height: c(height), qx: c(qx), qy: c(qy), inv_qq: c(inv_qq), inv_qx: c(1.0 / qx) }
            }
        }
    }

    /// Distance at `p`.
    #[inline(always)]
    pub fn eval(&self, p: V3<T>) -> T {
        match *self {
            Leaf::Sphere { r } => p.length() - r,
            Leaf::Box { half } => box_distance(p, half),
            Leaf::RoundBox { inner, r } => box_distance(p, inner) - r,
            Leaf::Cylinder { r, half_h } => capped_cylinder(p.y, len2(p.x, p.z), r, half_h),
            Leaf::Capsule { a, ba, inv, r } => {
                let pa = p - a;
                let h = (pa.dot(ba) * inv).clamp(T::zero(), T::one());
                (pa - ba * h).length() - r
            }
            Leaf::Torus { major, minor } => len2(len2(p.x, p.z) - major, p.y) - minor,
            Leaf::Plane { normal, offset } => p.dot(normal) - offset,
            Leaf::Octahedron { s } => octahedron_distance(p, s),
            // |p / r| − 1 has Lipschitz constant 1 / min(r): scaling by min(r) makes it a safe bound,
            // but one that is min(r)/max(r) of the distance near the rim of a flat or thin
            // ellipsoid. Each cylinder around it is a shape holding it, so its exact distance is
            // also a bound (outside, no larger than the ellipsoid's; inside, negative and no
            // nearer zero); the largest of the three is one too, still 1-Lipschitz, and within the
            // smallest radius of the true distance near a disc's rim or a needle's side.
            Leaf::Ellipsoid { inv, scale, flat, long } => {
                // The min-factor bound last: a NaN coordinate gives NaN, as the bound alone did.
                flat.distance(p).max(long.distance(p)).max((p.mul_elem(inv).length() - T::one()) * scale)
            }
            Leaf::Cone { height, qx, qy, inv_qq, inv_qx } => {
                // Inigo Quilez's exact capped cone, apex moved from the origin to (0, h, 0).
                let wx = len2(p.x, p.z);
                let wy = p.y - height;
                let ta = ((wx * qx + wy * qy) * inv_qq).clamp(T::zero(), T::one());
                let (ax, ay) = (wx - qx * ta, wy - qy * ta);
                let tb = (wx * inv_qx).clamp(T::zero(), T::one());
                let (bx, by) = (wx - qx * tb, wy - qy);
                let d = (ax * ax + ay * ay).min(bx * bx + by * by);
                // k = sign(q.y) = −1.
                let s = (-(wx * qy - wy * qx)).max(-(wy - qy));
                d.sqrt() * s.sign_nonzero()
            }
        }
    }
}

/// A capped cylinder around an ellipsoid, along one of its axes: radius the larger of the other
/// two radii, half height the radius along the axis.
#[derive(Clone, Copy, Debug)]
pub(crate) struct Around<T> {
    axis: usize,
    r: T,
    half_h: T,
}

impl<T: Real> Around<T> {
    fn new(radii: DVec3, axis: usize) -> Self {
        let r = (0..3).filter(|&a| a != axis).map(|a| radii[a]).fold(0.0, f64::max);
        Around { axis, r: T::splat(r), half_h: T::splat(radii[axis]) }
    }
    /// Exact distance to the cylinder.
    #[inline(always)]
    fn distance(&self, p: V3<T>) -> T {
        let (along, across) = match self.axis {
            0 => (p.x, len2(p.y, p.z)),
            1 => (p.y, len2(p.x, p.z)),
            _ => (p.z, len2(p.x, p.y)),
        };
        capped_cylinder(along, across, self.r, self.half_h)
    }
}

/// Exact distance to a capped cylinder of radius `r` and half height `half_h`, from a point
/// `along` its axis and `across` it.
#[inline(always)]
fn capped_cylinder<T: Real>(along: T, across: T, r: T, half_h: T) -> T {
    let dx = across - r;
    let dy = along.abs() - half_h;
    let zero = T::zero();
    // The outside part's square root only where some lane lies beyond both the side and a cap:
    // elsewhere one of the two is 0 and the length is the other, which √(x²) gives exactly (for
    // x ≥ 2⁻⁶³ in f32; below it, within x). Square roots bound the evaluation of Part 6's nut
    // (five to eight a point): 0.97x its frame at 720p, the showcase's studs (lanes on both
    // sides of the test) unchanged at 1.003x. The same skip in the box cost both (1.015x, 1.04x).
    let (ox, oy) = (dx.max(zero), dy.max(zero));
    let outside = if T::any(dx.gt(zero) & dy.gt(zero)) { len2(ox, oy) } else { ox + oy };
    dx.max(dy).min(zero) + outside
}

/// Inigo Quilez's exact octahedron, branch-free: the three "which face region" cases become masks.
#[inline]
fn octahedron_distance<T: Real>(p: V3<T>, s: T) -> T {
    let p = p.abs();
    let m = p.x + p.y + p.z - s;
    let three = T::splat(3.0);
    let cx = (three * p.x).lt(m);
    let cy = (three * p.y).lt(m);
    let cz = (three * p.z).lt(m);
    // q = p.xyz | p.yzx | p.zxy, first case that holds.
    let q = V3::select(cx, p, V3::select(cy, V3::new(p.y, p.z, p.x), V3::new(p.z, p.x, p.y)));
    let k = (T::splat(0.5) * (q.z - q.y + s)).clamp(T::zero(), s);
    let edge = V3::new(q.x, q.y - s + k, q.z - k).length();
    T::select(cx | cy | cz, edge, m * T::splat(0.577_350_269_189_625_8))
}
