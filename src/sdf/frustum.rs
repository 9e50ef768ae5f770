//! Half-spaces and the convex regions they bound: a tile's frustum, tested against boxes and
//! carried into a node's local coordinates, so culling and pruning can ask "can anything inside
//! this box be seen from these pixels?".

use super::Aabb;
use glam::{DMat3, DVec3};

/// The half-space `n·p + d ≥ 0` (`n` unit length).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Plane {
    /// Inward unit normal.
    pub n: DVec3,
    /// Offset.
    pub d: f64,
}

impl Plane {
    /// The whole space (a slot of a [`Frustum`] that bounds nothing).
    pub const EVERYWHERE: Plane = Plane { n: DVec3::ZERO, d: 1.0 };

    /// The plane through `apex` that contains directions `a` and `b`, oriented so that
    /// `apex + inside` is inside.
    pub fn through(apex: DVec3, a: DVec3, b: DVec3, inside: DVec3) -> Plane {
        let mut n = a.cross(b).normalize_or_zero();
        if n.dot(inside) < 0.0 {
            n = -n;
        }
        Plane { n, d: -n.dot(apex) }
    }
    /// Grown outwards by `r`.
    #[inline]
    pub fn grown(self, r: f64) -> Plane {
        Plane { n: self.n, d: self.d + r }
    }
    /// The same half-space in the coordinates `q` of a child placed by `p = rot·q + offset`.
    #[inline]
    pub fn into_rigid(self, rot: &DMat3, offset: DVec3) -> Plane {
        Plane { n: rot.transpose() * self.n, d: self.d + self.n.dot(offset) }
    }
    /// The same half-space in the coordinates `q = p / s` of a child scaled by `s > 0`.
    #[inline]
    pub fn into_scaled(self, s: f64) -> Plane {
        Plane { n: self.n, d: self.d / s }
    }
    /// Whether every point of `b` lies strictly outside (an empty box always does).
    #[inline]
    pub fn excludes(&self, b: &Aabb) -> bool {
        if b.is_empty() {
            return true;
        }
        // The corner farthest along n: on an unbounded axis with n ≠ 0 it is at +∞.
        let mut far = self.d;
        for a in 0..3 {
            let n = self.n[a];
            if n != 0.0 {
                far += n * if n > 0.0 { b.max[a] } else { b.min[a] };
            }
        }
        far < 0.0
    }
}

/// The intersection of a few half-spaces: a tile's view frustum (four sides through the eye and
/// the far plane at the largest marching distance), or a box that shadow rays stay in.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Frustum {
    /// Its bounding half-spaces (unused slots are [`Plane::EVERYWHERE`]).
    pub planes: [Plane; 6],
}

impl Frustum {
    /// The box `b` as six half-spaces.
    pub fn from_box(b: &Aabb) -> Frustum {
        let side = |n: DVec3, d: f64| Plane { n, d };
        Frustum {
            planes: [
                side(DVec3::X, -b.min.x),
                side(DVec3::NEG_X, b.max.x),
                side(DVec3::Y, -b.min.y),
                side(DVec3::NEG_Y, b.max.y),
                side(DVec3::Z, -b.min.z),
                side(DVec3::NEG_Z, b.max.z),
            ],
        }
    }
    /// Whether `b` lies outside (conservative: a box near an edge may be kept though it misses).
    #[inline]
    pub fn excludes(&self, b: &Aabb) -> bool {
        self.planes.iter().any(|p| p.excludes(b))
    }
    /// In the coordinates of a child placed by `p = rot·q + offset`.
    #[inline]
    pub fn into_rigid(&self, rot: &DMat3, offset: DVec3) -> Frustum {
        Frustum { planes: self.planes.map(|p| p.into_rigid(rot, offset)) }
    }
    /// In the coordinates of a child scaled by `s`.
    #[inline]
    pub fn into_scaled(&self, s: f64) -> Frustum {
        Frustum { planes: self.planes.map(|p| p.into_scaled(s)) }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::lanes::V3;

    #[test]
    fn a_plane_keeps_what_crosses_it_and_moves_with_its_child() {
        // x ≥ 1.
        let p = Plane { n: DVec3::X, d: -1.0 };
        let unit = Aabb::centered(DVec3::splat(0.5));
        assert!(p.excludes(&unit));
        assert!(!p.grown(0.6).excludes(&unit));
        assert!(!p.excludes(&Aabb::EVERYTHING));
        // The child moved by +2 in x lies inside the half-space.
        assert!(!p.into_rigid(&DMat3::IDENTITY, DVec3::new(2.0, 0.0, 0.0)).excludes(&unit));
        // Rotated a half turn about z, the child's +x is the world's −x.
        let half_turn = DMat3::from_rotation_z(std::f64::consts::PI);
        let local = p.into_rigid(&half_turn, DVec3::ZERO);
        assert!(local.excludes(&Aabb { min: DVec3::new(1.5, -0.1, -0.1), max: DVec3::new(2.0, 0.1, 0.1) }));
        assert!(!local.excludes(&Aabb { min: DVec3::new(-2.0, -0.1, -0.1), max: DVec3::new(-1.5, 0.1, 0.1) }));
        // Scaled by 4: x ≥ 1 is q.x ≥ 0.25.
        assert!(!p.into_scaled(4.0).excludes(&unit));
    }

    #[test]
    fn a_box_as_planes_excludes_exactly_the_boxes_it_misses() {
        let region = Frustum::from_box(&Aabb { min: DVec3::new(0.0, 0.0, 0.0), max: DVec3::new(2.0, 1.0, 1.0) });
        let at = |x: f64| Aabb { min: DVec3::new(x, 0.2, 0.2), max: DVec3::new(x + 0.5, 0.8, 0.8) };
        assert!(!region.excludes(&at(1.8)), "overlaps the region's end");
        assert!(region.excludes(&at(2.1)), "lies past it");
        assert!(region.excludes(&at(-0.6)), "lies before it");
    }

    #[test]
    fn rays_leave_a_box_where_its_slabs_say() {
        let b = Aabb::centered(DVec3::ONE);
        let o = V3::<f64>::splat(DVec3::new(0.5, 0.0, 0.0));
        let exit = |d: DVec3| b.exit_lanes(&o, &V3::splat(d.normalize()));
        assert!((exit(DVec3::X) - 0.5).abs() < 1e-12);
        assert!((exit(DVec3::NEG_X) - 1.5).abs() < 1e-12);
        assert!((exit(DVec3::new(1.0, 1.0, 0.0)) - 0.5 * 2f64.sqrt()).abs() < 1e-12);
        assert_eq!(Aabb::EVERYTHING.exit_lanes(&o, &V3::splat(DVec3::Y)), f64::INFINITY);
    }
}
