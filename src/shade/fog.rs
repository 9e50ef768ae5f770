//! Distance fog: surfaces fade into the fog's colour with distance, so a scene need not end in
//! the hard edge where `max_dist` cuts it.

use crate::lanes::{Real, V3};
use glam::DVec3;

/// Exponential distance fog.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Fog {
    /// What far surfaces fade into, and what rays that miss show.
    pub colour: DVec3,
    /// Extinction per unit of distance: a surface at distance `t` keeps `exp(−density·t)` of its
    /// own colour.
    pub density: f64,
}

impl Fog {
    /// `colour` seen through the fog at distance `t` (lanes of `hit`; the others are misses and
    /// show the fog's colour).
    #[inline]
    pub fn apply<T: Real>(&self, colour: V3<T>, t: T, hit: T::Mask) -> V3<T> {
        let keep = (-(t * T::splat(self.density))).exp();
        let fog = V3::<T>::splat(self.colour);
        let seen = fog + (colour - fog) * keep;
        V3::select(hit, seen, fog)
    }
}
