//! The look-at camera (the article's `viewMatrix`) and ray generation for pixels and packets.

use crate::lanes::{Real, V3};
use glam::{DMat3, DVec3};

/// A pinhole camera: `eye` looking at `target`, `up` the approximate up direction, `fov_y` the
/// full vertical field of view in degrees. View space looks down −Z.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Camera {
    /// Eye position.
    pub eye: DVec3,
    /// Point the camera looks at.
    pub target: DVec3,
    /// Up direction (need not be orthogonal to the view direction).
    pub up: DVec3,
    /// Full vertical field of view, degrees.
    pub fov_y: f64,
}

/// The full vertical field of view, in degrees, that the article's `rayDirection(45, …)` really has:
/// it divides by `tan(45°/2)` the full image height, not half of it.
pub fn article_fov_y() -> f64 {
    2.0 * (0.5 * (45f64.to_radians() / 2.0).tan()).atan().to_degrees()
}

impl Camera {
    /// The camera of the article's Parts 3–6 start: eye at (8, 5, 7) looking at the origin.
    pub fn look_at(eye: impl Into<DVec3>, target: impl Into<DVec3>, fov_y: f64) -> Camera {
        Camera { eye: eye.into(), target: target.into(), up: DVec3::Y, fov_y }
    }

    /// The camera basis (side, up, forward) — the article's `s`, `u`, `f`.
    pub fn basis(&self) -> (DVec3, DVec3, DVec3) {
        let f = (self.target - self.eye).normalize_or(DVec3::NEG_Z);
        let mut s = f.cross(self.up);
        if s.length_squared() < 1e-24 {
            // Looking straight along `up`: any perpendicular side vector will do.
            s = f.any_orthogonal_vector();
        }
        let s = s.normalize();
        (s, s.cross(f), f)
    }

    /// Prepared per-frame ray generator for a `width` × `height` image.
    pub fn rays(&self, width: u32, height: u32) -> RayGen {
        let (s, u, f) = self.basis();
        let half = (self.fov_y.to_radians() * 0.5).tan();
        // z of the view-space direction for unit pixel steps: (H/2) / tan(fov/2).
        let z = height as f64 * 0.5 / half;
        RayGen {
            eye: self.eye,
            s,
            u,
            f,
            z,
            cx: width as f64 * 0.5,
            cy: height as f64 * 0.5,
            pixel_angle: 2.0 * half / height as f64,
        }
    }
}

/// Generates primary rays; pixel (x, y) with y = 0 at the top samples its centre.
#[derive(Clone, Copy, Debug)]
pub struct RayGen {
    /// Ray origin.
    pub eye: DVec3,
    s: DVec3,
    u: DVec3,
    f: DVec3,
    z: f64,
    cx: f64,
    cy: f64,
    /// Angle subtended by one pixel at the image centre (radians), for pixel-relative ε.
    pub pixel_angle: f64,
}

impl RayGen {
    /// The same rays as seen from the frame centred on `origin` whose axes are the columns of
    /// the rotation `axes` (world = origin + axes·local): the eye and the camera's basis in it.
    pub fn in_frame(&self, origin: DVec3, axes: DMat3) -> RayGen {
        let to_local = axes.transpose();
        let turn = |v: DVec3| if axes == DMat3::IDENTITY { v } else { to_local * v };
        RayGen { eye: turn(self.eye - origin), s: turn(self.s), u: turn(self.u), f: turn(self.f), ..*self }
    }

    /// Unit direction through the centre of pixel (x, y), in f64.
    pub fn dir(&self, x: f64, y: f64) -> DVec3 {
        let vx = x + 0.5 - self.cx;
        let vy = self.cy - (y + 0.5);
        (self.s * vx + self.u * vy + self.f * self.z).normalize()
    }

    /// Directions of a packet whose first lane is pixel `corner`, lane `i` offset by
    /// (`lane_dx[i]`, `lane_dy[i]`) pixels; computed in the lane type.
    #[inline]
    pub fn packet_dirs<T: Real>(&self, corner: (f64, f64), lane_dx: T, lane_dy: T) -> V3<T> {
        self.lanes::<T>(lane_dx, lane_dy).dirs(corner)
    }

    /// The camera's constants in lane type `T`, for generating many packets.
    #[inline]
    pub fn lanes<T: Real>(&self, lane_dx: T, lane_dy: T) -> LaneRays<T> {
        LaneRays {
            s: V3::splat(self.s),
            u: V3::splat(self.u),
            fz: V3::splat(self.f * self.z),
            lane_x: lane_dx + T::splat(0.5 - self.cx),
            lane_y: T::splat(self.cy - 0.5) - lane_dy,
        }
    }
}

/// A [`RayGen`] with its constants converted to a lane type once (a band's worth of packets).
#[derive(Clone, Copy, Debug)]
pub struct LaneRays<T: Real> {
    s: V3<T>,
    u: V3<T>,
    fz: V3<T>,
    /// Per lane: the pixel offset plus the constant part of the image-plane coordinate.
    lane_x: T,
    lane_y: T,
}

impl<T: Real> LaneRays<T> {
    /// Directions of the packet whose first lane is pixel `corner`.
    #[inline]
    pub fn dirs(&self, corner: (f64, f64)) -> V3<T> {
        let vx = T::splat(corner.0) + self.lane_x;
        let vy = self.lane_y - T::splat(corner.1);
        (self.s * vx + self.u * vy + self.fz).normalize_or_zero()
    }
}
