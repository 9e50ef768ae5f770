//! Ambient occlusion (Inigo Quilez's five samples along the normal), masked per lane.

use crate::compile::Eval;
use crate::lanes::{Real, V3};

/// How far along the normal the last occlusion sample lies.
pub const AO_REACH: f64 = 0.13;

/// Ambient occlusion in [0, 1] from five samples along the normal (out to [`AO_REACH`]), scaled
/// by `strength`.
#[inline]
pub fn ambient_occlusion<T: Real>(f: &Eval<T>, p: V3<T>, n: V3<T>, strength: f64) -> (T, u32) {
    let mut occ = T::zero();
    let mut sca = 1.0;
    for i in 0..5 {
        let h = 0.01 + (AO_REACH - 0.01) * i as f64 / 4.0;
        let d = f(&(p + n * T::splat(h)));
        occ = occ + (T::splat(h) - d) * T::splat(sca);
        sca *= 0.95;
    }
    ((T::one() - T::splat(3.0 * strength) * occ).clamp(T::zero(), T::one()), 5)
}
