//! What the evaluator's exactness tests share: a bit-for-bit comparison of two lane values (and
//! of a union with the minimum of its children), and a generic test run for every lane type the
//! closures are built for.

use super::{Eval, compile};
use crate::lanes::{Real, V3};
use crate::sdf::Sdf;
use glam::DVec3;

/// Asserts that `got` equals `want` bit for bit in every lane (`what` at `p` names a failure).
pub(super) fn assert_same_bits<T: Real>(got: T, want: T, what: &str, p: DVec3) {
    for l in 0..T::LANES {
        assert_eq!(got.lane(l).to_bits(), want.lane(l).to_bits(), "{what} at {p}");
    }
}

/// Asserts that `union` gives, at each of `points`, the bits of the minimum of the `children`'s
/// own closures (`what` names a failure).
pub(super) fn assert_union_is_minimum<T: Real>(
    union: &Eval<T>,
    children: &[Sdf],
    points: impl IntoIterator<Item = DVec3>,
    what: &str,
) {
    let own: Vec<Eval<T>> = children.iter().map(compile::<T>).collect();
    for p in points {
        let v = V3::<T>::splat(p);
        let want = own.iter().map(|f| f(&v)).reduce(|a, b| a.min(b)).expect("non-empty");
        assert_same_bits(union(&v), want, what, p);
    }
}

/// Runs a test generic over the lane type for f32, f64, `f32x8` and `Pair<f32x8>`.
macro_rules! for_every_lane_type {
    ($test:ident) => {{
        use crate::lanes::{Pair, f32x8};
        $test::<f32>();
        $test::<f64>();
        $test::<f32x8>();
        $test::<Pair<f32x8>>();
    }};
}
pub(super) use for_every_lane_type;
