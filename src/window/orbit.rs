//! The viewer's camera: it follows the scene's own (animated) camera until the user takes over,
//! then orbits a target point.

use crate::camera::Camera;
use glam::DVec3;

/// An orbit camera: a target, a distance and two angles.
#[derive(Clone, Copy, Debug)]
pub struct Orbit {
    /// Point orbited.
    pub target: DVec3,
    /// Angle about +Y, radians.
    pub yaw: f64,
    /// Elevation, radians, within ±89°.
    pub pitch: f64,
    /// Distance from the target.
    pub dist: f64,
    /// Vertical field of view, degrees.
    pub fov_y: f64,
    /// Whether the scene's camera is used as is (until the first drag, zoom or move).
    pub follow_scene: bool,
}

const PITCH_LIMIT: f64 = 1.55;

impl Orbit {
    /// The orbit that reproduces `c`.
    pub fn from_camera(c: &Camera) -> Orbit {
        let d = c.eye - c.target;
        let dist = d.length().max(1e-6);
        Orbit {
            target: c.target,
            yaw: d.x.atan2(d.z),
            pitch: (d.y / dist).clamp(-1.0, 1.0).asin().clamp(-PITCH_LIMIT, PITCH_LIMIT),
            dist,
            fov_y: c.fov_y,
            follow_scene: true,
        }
    }
    /// Eye position.
    pub fn eye(&self) -> DVec3 {
        let (sy, cy) = self.yaw.sin_cos();
        let (sp, cp) = self.pitch.sin_cos();
        self.target + DVec3::new(cp * sy, sp, cp * cy) * self.dist
    }
    /// The camera to render with.
    pub fn camera(&self, scene: &Camera) -> Camera {
        if self.follow_scene {
            *scene
        } else {
            Camera { eye: self.eye(), target: self.target, up: DVec3::Y, fov_y: self.fov_y }
        }
    }
    /// Turns by a mouse drag of (dx, dy) pixels.
    pub fn drag(&mut self, dx: f64, dy: f64) {
        self.follow_scene = false;
        self.yaw -= dx * 0.008;
        self.pitch = (self.pitch + dy * 0.008).clamp(-PITCH_LIMIT, PITCH_LIMIT);
    }
    /// Zooms: factor < 1 moves closer.
    pub fn zoom(&mut self, factor: f64) {
        self.follow_scene = false;
        self.dist = (self.dist * factor).clamp(1e-3, 1e6);
    }
    /// Moves eye and target together: `forward` along the view (flattened), `right`, `up`.
    pub fn walk(&mut self, forward: f64, right: f64, up: f64) {
        self.follow_scene = false;
        let f = (self.target - self.eye()).with_y(0.0).normalize_or(DVec3::NEG_Z);
        let r = f.cross(DVec3::Y).normalize_or(DVec3::X);
        self.target += (f * forward + r * right + DVec3::Y * up) * self.dist;
    }
}
