//! Surface normals as the normalised gradient of the distance function.

use crate::compile::Eval;
use crate::lanes::{Real, V3};
use crate::march::SettingsError;

/// How normals are estimated from the gradient.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum NormalMode {
    /// Central differences, 6 evaluations (the article's).
    Central,
    /// Tetrahedral differences, 4 evaluations.
    Tetra,
}

/// How shading takes a hit's normal: the stencil and its step.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct NormalSettings {
    /// The stencil.
    pub mode: NormalMode,
    /// Finite-difference step, in scene units.
    pub epsilon: f64,
}

impl NormalSettings {
    /// The article's `estimateNormal`: central differences with a step of 1e-4.
    pub const ARTICLE: NormalSettings = NormalSettings { mode: NormalMode::Central, epsilon: 1e-4 };

    /// Checks the step; the message names the scene language's key.
    pub fn validate(&self) -> Result<(), SettingsError> {
        if !(self.epsilon.is_finite() && self.epsilon > 0.0 && self.epsilon <= 1.0) {
            return Err(SettingsError {
                field: "normal_epsilon",
                value: self.epsilon,
                expected: "a positive number up to 1",
            });
        }
        Ok(())
    }
}

impl Default for NormalSettings {
    /// octomarch's default: the tetrahedral stencil (4 evaluations, the same picture within the
    /// Pareto sweep's noise), step 1e-4.
    fn default() -> Self {
        NormalSettings { mode: NormalMode::Tetra, epsilon: 1e-4 }
    }
}

/// The unit normal at `p`: central differences (6 evaluations, the article's `estimateNormal`)
/// or the tetrahedral stencil (4). A zero gradient gives the zero vector, never NaN. Returns the
/// evaluations it took.
#[inline]
pub fn normal<T: Real>(f: &Eval<T>, p: V3<T>, s: &NormalSettings) -> (V3<T>, u32) {
    let hh = T::splat(s.epsilon);
    let z = T::zero();
    match s.mode {
        NormalMode::Central => {
            let d = |o: V3<T>| f(&(p + o)) - f(&(p - o));
            let g = V3::new(d(V3::new(hh, z, z)), d(V3::new(z, hh, z)), d(V3::new(z, z, hh)));
            (g.normalize_or_zero(), 6)
        }
        NormalMode::Tetra => {
            let k = |x: f64, y: f64, zz: f64| V3::new(T::splat(x), T::splat(y), T::splat(zz));
            let (k0, k1, k2, k3) = (k(1.0, -1.0, -1.0), k(-1.0, -1.0, 1.0), k(-1.0, 1.0, -1.0), k(1.0, 1.0, 1.0));
            let s = |k: V3<T>| k * f(&(p + k * hh));
            ((s(k0) + s(k1) + s(k2) + s(k3)).normalize_or_zero(), 4)
        }
    }
}

/// A crossing's normal whose gradient faces along the ray by less than this cosine is a grazing
/// hit's, tilted past the tangent by rounding (a ray at the horizon of a planet 10⁴ across, where
/// the distance is at f32's resolution: its gradient faced along the ray by 5e-5); [`facing`]
/// reflects it across the plane normal to the ray, which keeps it nearly as it is, rather than
/// turning it around, which shaded such horizon pixels from below.
pub const GRAZING_NORMAL: f64 = 0.01;

/// The normal of a crossing (a refined hit, where the ray enters the solid) whose gradient is
/// `n`, along the unit ray direction `dir`: facing the ray. A gradient facing along it is the
/// far face's of a sheet thinner than the stencil and is turned around, or, by less than
/// [`GRAZING_NORMAL`], a grazing hit's tilted by rounding, and is reflected.
#[inline]
pub fn facing<T: Real>(n: V3<T>, dir: V3<T>) -> V3<T> {
    let along = n.dot(dir);
    let turned = V3::select(along.lt(T::splat(GRAZING_NORMAL)), n - dir * (along + along), -n);
    V3::select(along.gt(T::zero()), turned, n)
}

#[cfg(test)]
mod tests {
    use super::*;
    use glam::DVec3;

    /// `facing` for one f64 lane.
    fn faced(n: DVec3, dir: DVec3) -> DVec3 {
        facing(V3::<f64>::splat(n), V3::<f64>::splat(dir)).lane(0)
    }

    #[test]
    fn crossings_normals_face_the_ray() {
        let dir = DVec3::new(0.0, 0.0, -1.0);
        // Already facing the ray: kept.
        let n = DVec3::new(0.6, 0.0, 0.8);
        assert_eq!(faced(n, dir), n);
        // A far face's gradient: turned around.
        let far = DVec3::new(0.6, 0.0, -0.8);
        assert_eq!(faced(far, dir), -far);
        // A grazing hit's gradient, tilted past the tangent by rounding: reflected, so it keeps
        // its direction (up) and faces the ray by as little as it faced along it.
        let grazing = DVec3::new(0.0, 1.0, -5e-5).normalize();
        let r = faced(grazing, dir);
        assert!(r.y > 0.999 && r.dot(dir) < 0.0 && (r.dot(dir) + grazing.dot(dir)).abs() < 1e-12, "{r}");
        assert!((r.length() - 1.0).abs() < 1e-12);
    }
}
