//! Two packets as one lane type: every operation runs on both halves, so one call of a compiled
//! closure evaluates twice the points and the halves' independent instructions interleave (a
//! distance evaluation is a chain of dependent operations; two chains keep the core busier).
//!
//! Measured on the 2-core AVX-512 test machine, bench alternating the builds: `Pair<f32x16>`
//! against `f32x16` 1.42–1.57× faster on the showcase at 1280×720 and 1.11–1.33× on Part 6; in an
//! AVX2 build `Pair<f32x8>` against `f32x8` 1.31× (Part 6, 1080p) and 1.34× (showcase). Four
//! halves (`Pair<Pair<f32x8>>` in AVX2) measured 0.97–1.05×: two is where it pays.

use super::{MAX_LANES, Real};
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

/// Two values of lane type `T`: `2 × T::LANES` lanes, the first half in lanes `0..T::LANES`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Pair<T>(pub T, pub T);

macro_rules! pair_op {
    ($trait:ident, $f:ident) => {
        impl<T: $trait<Output = T>> $trait for Pair<T> {
            type Output = Self;
            #[inline(always)]
            fn $f(self, o: Self) -> Self {
                Pair(self.0.$f(o.0), self.1.$f(o.1))
            }
        }
    };
}
pair_op!(Add, add);
pair_op!(Sub, sub);
pair_op!(Mul, mul);
pair_op!(Div, div);
pair_op!(BitAnd, bitand);
pair_op!(BitOr, bitor);

impl<T: Neg<Output = T>> Neg for Pair<T> {
    type Output = Self;
    #[inline(always)]
    fn neg(self) -> Self {
        Pair(-self.0, -self.1)
    }
}

impl<T: Not<Output = T>> Not for Pair<T> {
    type Output = Self;
    #[inline(always)]
    fn not(self) -> Self {
        Pair(!self.0, !self.1)
    }
}

/// A method of `Real` applied to both halves (of `self`, and of `o` where it takes one).
macro_rules! halves {
    ($f:ident -> $out:ty) => {
        #[inline(always)]
        fn $f(self) -> $out {
            Pair(T::$f(self.0), T::$f(self.1))
        }
    };
    ($f:ident(o) -> $out:ty) => {
        #[inline(always)]
        fn $f(self, o: Self) -> $out {
            Pair(T::$f(self.0, o.0), T::$f(self.1, o.1))
        }
    };
}

impl<T: Real<Elem = f32>> Real for Pair<T> {
    type Mask = Pair<T::Mask>;
    type Elem = f32;
    const LANES: usize = 2 * T::LANES;
    const EPSILON: f64 = T::EPSILON;

    #[inline(always)]
    fn splat(v: f64) -> Self {
        let h = T::splat(v);
        Pair(h, h)
    }
    #[inline(always)]
    fn lane(self, i: usize) -> f64 {
        if i < T::LANES { self.0.lane(i) } else { self.1.lane(i - T::LANES) }
    }
    #[inline(always)]
    fn from_lanes(mut f: impl FnMut(usize) -> f64) -> Self {
        let lo = T::from_lanes(&mut f);
        Pair(lo, T::from_lanes(|i| f(i + T::LANES)))
    }
    #[inline(always)]
    fn to_f32_lanes(self) -> [f32; MAX_LANES] {
        let (mut lo, hi) = (self.0.to_f32_lanes(), self.1.to_f32_lanes());
        lo[T::LANES..Self::LANES].copy_from_slice(&hi[..T::LANES]);
        lo
    }
    #[inline(always)]
    fn to_u32_lanes(self) -> [u32; MAX_LANES] {
        let (mut lo, hi) = (self.0.to_u32_lanes(), self.1.to_u32_lanes());
        lo[T::LANES..Self::LANES].copy_from_slice(&hi[..T::LANES]);
        lo
    }
    #[inline(always)]
    fn read_lanes(src: &[f32]) -> Self {
        Pair(T::read_lanes(src), T::read_lanes(&src[T::LANES..]))
    }
    #[inline(always)]
    fn write_lanes(self, out: &mut [f32]) {
        self.0.write_lanes(out);
        self.1.write_lanes(&mut out[T::LANES..]);
    }
    halves!(sqrt -> Self);
    halves!(abs -> Self);
    halves!(floor -> Self);
    halves!(ln -> Self);
    halves!(exp -> Self);
    halves!(is_nan -> Self::Mask);
    halves!(min(o) -> Self);
    halves!(max(o) -> Self);
    halves!(lt(o) -> Self::Mask);
    halves!(le(o) -> Self::Mask);
    halves!(gt(o) -> Self::Mask);
    halves!(ge(o) -> Self::Mask);
    #[inline(always)]
    fn sin_cos(self) -> (Self, Self) {
        let ((s0, c0), (s1, c1)) = (self.0.sin_cos(), self.1.sin_cos());
        (Pair(s0, s1), Pair(c0, c1))
    }
    #[inline(always)]
    fn select(m: Self::Mask, a: Self, b: Self) -> Self {
        Pair(T::select(m.0, a.0, b.0), T::select(m.1, a.1, b.1))
    }
    #[inline(always)]
    fn any(m: Self::Mask) -> bool {
        T::any(m.0 | m.1)
    }
    #[inline(always)]
    fn mask_lane(m: Self::Mask, i: usize) -> bool {
        if i < T::LANES { T::mask_lane(m.0, i) } else { T::mask_lane(m.1, i - T::LANES) }
    }
    #[inline(always)]
    fn bitmask(m: Self::Mask) -> u32 {
        T::bitmask(m.0) | T::bitmask(m.1) << T::LANES
    }
    #[inline(always)]
    fn mask_splat(v: bool) -> Self::Mask {
        let h = T::mask_splat(v);
        Pair(h, h)
    }
}
