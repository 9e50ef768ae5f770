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
        if self.n == DVec3::ZERO {
            return self.d < 0.0;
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
    /// A box holding every point of `b` inside the frustum (conservative: each plane in turn
    /// cuts the box to the slab it leaves); `b` itself where it is unbounded.
    pub fn clip(&self, b: &Aabb) -> Aabb {
        let mut b = *b;
        if !b.is_finite() {
            return b;
        }
        for p in self.planes.iter().filter(|p| p.n != DVec3::ZERO) {
            // The most each axis can add to n·q over the box.
            let most = (p.n * b.min).max(p.n * b.max);
            let all = p.d + most.x + most.y + most.z;
            for a in 0..3 {
                // n·q + d ≥ 0 needs n_a·q_a ≥ −(d + the most the other axes can add).
                let rest = all - most[a];
                let n = p.n[a];
                if n > 0.0 {
                    b.min[a] = b.min[a].max(-rest / n);
                } else if n < 0.0 {
                    b.max[a] = b.max[a].min(-rest / n);
                } else if rest < 0.0 {
                    return Aabb::EMPTY;
                }
            }
        }
        b
    }
    /// In the coordinates of a child placed by `p = rot·q + offset`.
    #[inline]
    pub fn into_rigid(self, rot: &DMat3, offset: DVec3) -> Frustum {
        Frustum { planes: self.planes.map(|p| p.into_rigid(rot, offset)) }
    }
    /// In the coordinates of a child scaled by `s`.
    #[inline]
    pub fn into_scaled(self, s: f64) -> Frustum {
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
    fn clipping_a_box_keeps_every_point_inside_the_frustum() {
        // A wedge from the origin looking down +z: |x| ≤ z/4 and |y| ≤ z/8, up to z = 10.
        let side = |n: DVec3| Plane { n: n.normalize(), d: 0.0 };
        let f = Frustum {
            planes: [
                side(DVec3::new(4.0, 0.0, 1.0)),
                side(DVec3::new(-4.0, 0.0, 1.0)),
                side(DVec3::new(0.0, 8.0, 1.0)),
                side(DVec3::new(0.0, -8.0, 1.0)),
                Plane { n: DVec3::NEG_Z, d: 10.0 },
                Plane::EVERYWHERE,
            ],
        };
        let b = Aabb::centered(DVec3::splat(3.0)).transformed(&DMat3::IDENTITY, DVec3::new(0.0, 0.0, 5.0));
        let c = f.clip(&b);
        // The wedge between z = 2 and 8 reaches |x| ≤ 2, |y| ≤ 1: the box shrinks to about that.
        assert!(c.max.x <= 2.0 + 1e-9 && c.min.x >= -2.0 - 1e-9 && c.max.y <= 1.0 + 1e-9, "{c:?}");
        assert!(c.min.z >= 2.0 - 1e-9 && c.max.z <= 8.0 + 1e-9, "{c:?}");
        // Every grid point of the box inside the wedge is inside the clipped box.
        let inside = |q: DVec3| f.planes.iter().all(|p| p.n.dot(q) + p.d >= 0.0);
        for i in 0..=20 {
            for j in 0..=20 {
                for k in 0..=20 {
                    let q = b.min + (b.max - b.min) * DVec3::new(i as f64, j as f64, k as f64) / 20.0;
                    if inside(q) {
                        assert!(q.cmpge(c.min - 1e-9).all() && q.cmple(c.max + 1e-9).all(), "{q} outside {c:?}");
                    }
                }
            }
        }
        assert!(
            f.clip(&Aabb::centered(DVec3::ONE).transformed(&DMat3::IDENTITY, DVec3::new(0.0, 0.0, -5.0))).is_empty()
        );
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
