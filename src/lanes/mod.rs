//! The lane types every formula is written over: `f32` (one ray), `f64` (the reference),
//! `wide::f32x8` and `f32x16` (packets of eight and sixteen rays) and [`Pair`]s of them, plus the
//! structure-of-arrays vector [`V3`].
//!
//! This is the only module that touches `wide`: everything else sees the [`Real`] trait, so the
//! scalar oracle, the f64 reference and the SIMD path run the same source and cannot drift apart.

use std::fmt::Debug;
use std::ops::{Add, BitAnd, BitOr, Div, Mul, Neg, Not, Sub};

mod pair;

pub use pair::Pair;
pub use wide::{f32x8, f32x16};

/// The set bits of a lane mask's [`bitmask`](Real::bitmask), lowest first: visits only the lanes
/// that are set (a loop over every lane testing bits costs a branch per lane, every step).
#[inline]
pub fn set_lanes(mut bits: u32) -> impl Iterator<Item = usize> {
    std::iter::from_fn(move || {
        (bits != 0).then(|| {
            let i = bits.trailing_zeros() as usize;
            bits &= bits - 1;
            i
        })
    })
}

/// Most lanes any lane type has: the size of per-lane scratch arrays (masks are `u32` bits).
pub const MAX_LANES: usize = 32;

/// The lane type of the SIMD backend, chosen here once: two registers' worth per call (see
/// [`Pair`]), so 32 lanes where AVX-512 gives sixteen to a register.
#[cfg(target_feature = "avx512f")]
pub type SimdLanes = Pair<f32x16>;
/// The lane type of the SIMD backend, chosen here once: two registers' worth per call (see
/// [`Pair`]), so 16 lanes where a register holds eight.
#[cfg(not(target_feature = "avx512f"))]
pub type SimdLanes = Pair<f32x8>;

/// A lane type: arithmetic, comparisons that produce a mask, and branch-free selection.
///
/// `min`/`max` follow the x86 `minps`/`maxps` rule (`a < b ? a : b`) on every lane type, so all
/// backends treat NaN the same way.
pub trait Real:
    Copy
    + Debug
    + Send
    + Sync
    + 'static
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// The result of a comparison: `bool` for scalars, an all-ones/all-zeros lane mask for packets.
    type Mask: Copy + Debug + BitAnd<Output = Self::Mask> + BitOr<Output = Self::Mask> + Not<Output = Self::Mask>;
    /// One lane's value: what arrays of per-ray data hold (`f32`, or `f64` for the reference).
    type Elem: Copy + Debug + Default + Send + Sync + Into<f64> + From<f32>;
    /// Number of lanes.
    const LANES: usize;
    /// Machine epsilon of one lane (the spacing of numbers near 1).
    const EPSILON: f64;
    /// Every lane as a [`bitmask`](Self::bitmask): bits `0..LANES` set.
    const LANE_BITS: u32 = ((1u64 << Self::LANES) - 1) as u32;

    /// Every lane set to `v` (constants are stored as f64 and rounded once, here).
    fn splat(v: f64) -> Self;
    /// Lane `i` as f64.
    fn lane(self, i: usize) -> f64;
    /// Builds a value from per-lane f64 values.
    fn from_lanes(f: impl FnMut(usize) -> f64) -> Self;
    /// The lanes as f32, in one go (slots past `LANES` are zero): how results leave a packet.
    fn to_f32_lanes(self) -> [f32; MAX_LANES];
    /// The lanes, whole numbers in `0..2^24`, as u32 in one go (slots past `LANES` are zero):
    /// how packed colours leave a packet, one vector conversion rather than a saturating cast
    /// a lane.
    fn to_u32_lanes(self) -> [u32; MAX_LANES];
    /// Reads `LANES` consecutive lane values (a vector load for a packet).
    fn read_lanes(src: &[Self::Elem]) -> Self;
    /// Writes the `LANES` lane values to the front of `out` (a vector store for a packet).
    fn write_lanes(self, out: &mut [Self::Elem]);
    /// Square root.
    fn sqrt(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// `self < o ? self : o`.
    fn min(self, o: Self) -> Self;
    /// `self > o ? self : o`.
    fn max(self, o: Self) -> Self;
    /// Largest integer not above.
    fn floor(self) -> Self;
    /// Sine and cosine.
    fn sin_cos(self) -> (Self, Self);
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// e to the power.
    fn exp(self) -> Self;
    /// Lane-wise `self < o`.
    fn lt(self, o: Self) -> Self::Mask;
    /// Lane-wise `self <= o`.
    fn le(self, o: Self) -> Self::Mask;
    /// Lane-wise `self > o`.
    fn gt(self, o: Self) -> Self::Mask;
    /// Lane-wise `self >= o`.
    fn ge(self, o: Self) -> Self::Mask;
    /// Lane-wise "is NaN".
    fn is_nan(self) -> Self::Mask;
    /// `m ? a : b`, lane by lane.
    fn select(m: Self::Mask, a: Self, b: Self) -> Self;
    /// Whether any lane of the mask is set.
    fn any(m: Self::Mask) -> bool;
    /// Whether mask lane `i` is set.
    fn mask_lane(m: Self::Mask, i: usize) -> bool;
    /// The mask as bits, lane `i` in bit `i`.
    fn bitmask(m: Self::Mask) -> u32;
    /// A mask with every lane set to `v`.
    fn mask_splat(v: bool) -> Self::Mask;
    /// The mask whose lane `i` is bit `i` of `bits` (the inverse of [`bitmask`](Self::bitmask)).
    #[inline]
    fn mask_from_bits(bits: u32) -> Self::Mask {
        if bits & Self::LANE_BITS == Self::LANE_BITS {
            return Self::mask_splat(true);
        }
        Self::from_lanes(|i| (bits >> i & 1) as f64).gt(Self::splat(0.5))
    }

    /// Zero in every lane.
    #[inline]
    fn zero() -> Self {
        Self::splat(0.0)
    }
    /// One in every lane.
    #[inline]
    fn one() -> Self {
        Self::splat(1.0)
    }
    /// Clamps to `[lo, hi]`.
    #[inline]
    fn clamp(self, lo: Self, hi: Self) -> Self {
        self.max(lo).min(hi)
    }
    /// Clamps to ±1e30 so that later differences of huge distances stay finite; NaN passes through
    /// (the constant is the first operand, so the `a < b ? a : b` rule returns the NaN).
    #[inline]
    fn clamp_huge(self) -> Self {
        Self::splat(1e30).min(Self::splat(-1e30).max(self))
    }
    /// −1 where negative, +1 elsewhere (the sign GLSL's `sign` gives away from zero).
    #[inline]
    fn sign_nonzero(self) -> Self {
        Self::select(self.lt(Self::zero()), -Self::one(), Self::one())
    }
    /// Nearest integer (halves away from zero are fine for domain repetition).
    #[inline]
    fn round(self) -> Self {
        (self + Self::splat(0.5)).floor()
    }
    /// Linear blend `a + (b − a)·t`.
    #[inline]
    fn mix(a: Self, b: Self, t: Self) -> Self {
        a + (b - a) * t
    }
    /// `self^e` for `self ≥ 0` (0 gives 0).
    #[inline]
    fn powf(self, e: Self) -> Self {
        Self::select(self.gt(Self::zero()), (self.ln() * e).exp(), Self::zero())
    }
    /// `self^n` by repeated squaring: a handful of multiplications instead of `ln` and `exp`.
    #[inline]
    fn powi(self, mut n: u32) -> Self {
        let (mut base, mut acc) = (self, Self::one());
        while n > 0 {
            if n & 1 == 1 {
                acc = acc * base;
            }
            base = base * base;
            n >>= 1;
        }
        acc
    }
}

macro_rules! scalar_real {
    ($t:ty) => {
        impl Real for $t {
            type Mask = bool;
            type Elem = $t;
            const LANES: usize = 1;
            const EPSILON: f64 = <$t>::EPSILON as f64;
            #[inline]
            fn splat(v: f64) -> Self {
                v as $t
            }
            #[inline]
            fn lane(self, _i: usize) -> f64 {
                self as f64
            }
            #[inline]
            fn from_lanes(mut f: impl FnMut(usize) -> f64) -> Self {
                f(0) as $t
            }
            #[inline]
            fn to_f32_lanes(self) -> [f32; MAX_LANES] {
                let mut a = [0.0; MAX_LANES];
                a[0] = self as f32;
                a
            }
            #[inline]
            fn to_u32_lanes(self) -> [u32; MAX_LANES] {
                let mut a = [0; MAX_LANES];
                a[0] = self as u32;
                a
            }
            #[inline]
            fn read_lanes(src: &[$t]) -> Self {
                src[0]
            }
            #[inline]
            fn write_lanes(self, out: &mut [$t]) {
                out[0] = self;
            }
            #[inline]
            fn sqrt(self) -> Self {
                <$t>::sqrt(self)
            }
            #[inline]
            fn abs(self) -> Self {
                <$t>::abs(self)
            }
            #[inline]
            fn min(self, o: Self) -> Self {
                if self < o { self } else { o }
            }
            #[inline]
            fn max(self, o: Self) -> Self {
                if self > o { self } else { o }
            }
            #[inline]
            fn floor(self) -> Self {
                <$t>::floor(self)
            }
            #[inline]
            fn sin_cos(self) -> (Self, Self) {
                <$t>::sin_cos(self)
            }
            #[inline]
            fn ln(self) -> Self {
                <$t>::ln(self)
            }
            #[inline]
            fn exp(self) -> Self {
                <$t>::exp(self)
            }
            #[inline]
            fn lt(self, o: Self) -> bool {
                self < o
            }
            #[inline]
            fn le(self, o: Self) -> bool {
                self <= o
            }
            #[inline]
            fn gt(self, o: Self) -> bool {
                self > o
            }
            #[inline]
            fn ge(self, o: Self) -> bool {
                self >= o
            }
            #[inline]
            fn is_nan(self) -> bool {
                <$t>::is_nan(self)
            }
            #[inline]
            fn select(m: bool, a: Self, b: Self) -> Self {
                if m { a } else { b }
            }
            #[inline]
            fn any(m: bool) -> bool {
                m
            }
            #[inline]
            fn mask_lane(m: bool, _i: usize) -> bool {
                m
            }
            #[inline]
            fn mask_splat(v: bool) -> bool {
                v
            }
            #[inline]
            fn bitmask(m: bool) -> u32 {
                m as u32
            }
        }
    };
}

scalar_real!(f32);
scalar_real!(f64);

macro_rules! wide_real {
    ($t:ident, $n:literal) => {
        impl Real for $t {
            type Mask = $t;
            type Elem = f32;
            const LANES: usize = $n;
            const EPSILON: f64 = f32::EPSILON as f64;
            #[inline]
            fn splat(v: f64) -> Self {
                $t::splat(v as f32)
            }
            #[inline]
            fn lane(self, i: usize) -> f64 {
                self.as_array()[i] as f64
            }
            #[inline]
            fn from_lanes(mut f: impl FnMut(usize) -> f64) -> Self {
                // `From`, not `new`: wide 1.8 deprecates `new` (renamed `from_array`, which 1.7 lacks).
                $t::from(std::array::from_fn(|i| f(i) as f32))
            }
            #[inline]
            fn to_f32_lanes(self) -> [f32; MAX_LANES] {
                let mut a = [0.0; MAX_LANES];
                a[..$n].copy_from_slice(&self.to_array());
                a
            }
            #[inline]
            fn to_u32_lanes(self) -> [u32; MAX_LANES] {
                // Truncation is exact on whole numbers; the cast of each i32 is a bit copy.
                let whole = self.fast_trunc_int().to_array();
                let mut a = [0; MAX_LANES];
                for (dst, v) in a.iter_mut().zip(whole) {
                    *dst = v as u32;
                }
                a
            }
            #[inline]
            fn read_lanes(src: &[f32]) -> Self {
                let mut a = [0.0; $n];
                a.copy_from_slice(&src[..$n]);
                $t::from(a)
            }
            #[inline]
            fn write_lanes(self, out: &mut [f32]) {
                out[..$n].copy_from_slice(&self.to_array());
            }
            #[inline]
            fn sqrt(self) -> Self {
                $t::sqrt(self)
            }
            #[inline]
            fn abs(self) -> Self {
                $t::abs(self)
            }
            #[inline]
            fn min(self, o: Self) -> Self {
                self.fast_min(o)
            }
            #[inline]
            fn max(self, o: Self) -> Self {
                self.fast_max(o)
            }
            #[inline]
            fn floor(self) -> Self {
                $t::floor(self)
            }
            #[inline]
            fn sin_cos(self) -> (Self, Self) {
                $t::sin_cos(self)
            }
            #[inline]
            fn ln(self) -> Self {
                $t::ln(self)
            }
            #[inline]
            fn exp(self) -> Self {
                $t::exp(self)
            }
            #[inline]
            fn lt(self, o: Self) -> Self {
                self.simd_lt(o)
            }
            #[inline]
            fn le(self, o: Self) -> Self {
                self.simd_le(o)
            }
            #[inline]
            fn gt(self, o: Self) -> Self {
                self.simd_gt(o)
            }
            #[inline]
            fn ge(self, o: Self) -> Self {
                self.simd_ge(o)
            }
            #[inline]
            fn is_nan(self) -> Self {
                $t::is_nan(self)
            }
            #[inline]
            fn select(m: Self, a: Self, b: Self) -> Self {
                m.select(a, b)
            }
            #[inline]
            fn any(m: Self) -> bool {
                m.any()
            }
            #[inline]
            fn mask_lane(m: Self, i: usize) -> bool {
                m.to_bitmask() & (1 << i) != 0
            }
            #[inline]
            fn bitmask(m: Self) -> u32 {
                m.to_bitmask()
            }
            #[inline]
            fn mask_splat(v: bool) -> Self {
                if v { $t::splat(0.0).simd_eq($t::splat(0.0)) } else { $t::splat(0.0) }
            }
        }
    };
}

wide_real!(f32x8, 8);
wide_real!(f32x16, 16);

/// The SIMD instruction set `f32x8` was compiled for (what the CLI reports).
pub fn simd_level() -> &'static str {
    if cfg!(target_feature = "avx512f") {
        "avx512 (32-lane packets: two f32x16 a call)"
    } else if cfg!(target_feature = "avx2") && cfg!(target_feature = "fma") {
        "avx2+fma (16-lane packets: two f32x8 a call)"
    } else if cfg!(target_feature = "avx") {
        "avx (16-lane packets: two f32x8 a call)"
    } else if cfg!(target_arch = "x86_64") {
        "sse2 (f32x8 as two halves, two a call: build with -C target-cpu=native)"
    } else if cfg!(target_arch = "aarch64") {
        "neon (f32x8 as two halves, two a call)"
    } else {
        "scalar fallback"
    }
}

/// A 3-vector of lanes, structure-of-arrays: `V3<f32x8>` holds eight points.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct V3<T> {
    /// x lanes.
    pub x: T,
    /// y lanes.
    pub y: T,
    /// z lanes.
    pub z: T,
}

/// Eight points at once.
pub type Vec3x8 = V3<f32x8>;

impl<T: Real> V3<T> {
    /// From components.
    #[inline]
    pub fn new(x: T, y: T, z: T) -> Self {
        Self { x, y, z }
    }
    /// Every lane holds the same constant vector.
    #[inline]
    pub fn splat(v: glam::DVec3) -> Self {
        Self::new(T::splat(v.x), T::splat(v.y), T::splat(v.z))
    }
    /// Lane `i` as an f64 vector.
    #[inline]
    pub fn lane(&self, i: usize) -> glam::DVec3 {
        glam::DVec3::new(self.x.lane(i), self.y.lane(i), self.z.lane(i))
    }
    /// Builds a vector from per-lane f64 vectors.
    #[inline]
    pub fn from_lanes(mut f: impl FnMut(usize) -> glam::DVec3) -> Self {
        let v: [glam::DVec3; MAX_LANES] = std::array::from_fn(|i| if i < T::LANES { f(i) } else { glam::DVec3::ZERO });
        Self::new(T::from_lanes(|i| v[i].x), T::from_lanes(|i| v[i].y), T::from_lanes(|i| v[i].z))
    }
    /// Component `a` (0 = x, 1 = y, 2 = z).
    #[inline]
    pub fn get(&self, a: usize) -> T {
        match a {
            0 => self.x,
            1 => self.y,
            _ => self.z,
        }
    }
    /// A copy with component `a` replaced by `v`.
    #[inline]
    pub fn with(mut self, a: usize, v: T) -> Self {
        match a {
            0 => self.x = v,
            1 => self.y = v,
            _ => self.z = v,
        }
        self
    }
    /// Dot product.
    #[inline]
    pub fn dot(self, o: Self) -> T {
        self.x * o.x + self.y * o.y + self.z * o.z
    }
    /// Cross product.
    #[inline]
    pub fn cross(self, o: Self) -> Self {
        Self::new(self.y * o.z - self.z * o.y, self.z * o.x - self.x * o.z, self.x * o.y - self.y * o.x)
    }
    /// Euclidean length.
    #[inline]
    pub fn length(self) -> T {
        self.dot(self).sqrt()
    }
    /// Unit vector; the zero vector stays zero instead of becoming NaN.
    #[inline]
    pub fn normalize_or_zero(self) -> Self {
        let len2 = self.dot(self);
        let inv = T::select(len2.gt(T::zero()), T::one() / len2.sqrt(), T::zero());
        self * inv
    }
    /// Lane-wise absolute value.
    #[inline]
    pub fn abs(self) -> Self {
        Self::new(self.x.abs(), self.y.abs(), self.z.abs())
    }
    /// Component-wise maximum with a scalar.
    #[inline]
    pub fn max_s(self, s: T) -> Self {
        Self::new(self.x.max(s), self.y.max(s), self.z.max(s))
    }
    /// Component-wise minimum.
    #[inline]
    pub fn min(self, o: Self) -> Self {
        Self::new(self.x.min(o.x), self.y.min(o.y), self.z.min(o.z))
    }
    /// Component-wise maximum.
    #[inline]
    pub fn max(self, o: Self) -> Self {
        Self::new(self.x.max(o.x), self.y.max(o.y), self.z.max(o.z))
    }
    /// Largest component.
    #[inline]
    pub fn max_elem(self) -> T {
        self.x.max(self.y.max(self.z))
    }
    /// Component-wise product.
    #[inline]
    pub fn mul_elem(self, o: Self) -> Self {
        Self::new(self.x * o.x, self.y * o.y, self.z * o.z)
    }
    /// `m ? a : b`, lane by lane.
    #[inline]
    pub fn select(m: T::Mask, a: Self, b: Self) -> Self {
        Self::new(T::select(m, a.x, b.x), T::select(m, a.y, b.y), T::select(m, a.z, b.z))
    }
    /// The rows [`mat_mul`](Self::mat_mul) takes for `mᵀ` (the columns of `m`, in the lane type):
    /// `v.mat_mul(&V3::rows_of_transpose(m))` is `mᵀ·v`, a rotation's inverse.
    #[inline]
    pub fn rows_of_transpose(m: &glam::DMat3) -> [[T; 3]; 3] {
        [m.x_axis, m.y_axis, m.z_axis].map(|c| [T::splat(c.x), T::splat(c.y), T::splat(c.z)])
    }
    /// `self` times a 3×3 matrix given by rows (`rows[i]·self` is component `i`).
    #[inline]
    pub fn mat_mul(self, rows: &[[T; 3]; 3]) -> Self {
        let r = |row: &[T; 3]| row[0] * self.x + row[1] * self.y + row[2] * self.z;
        Self::new(r(&rows[0]), r(&rows[1]), r(&rows[2]))
    }
}

impl<T: Real> Add for V3<T> {
    type Output = Self;
    #[inline]
    fn add(self, o: Self) -> Self {
        Self::new(self.x + o.x, self.y + o.y, self.z + o.z)
    }
}
impl<T: Real> Sub for V3<T> {
    type Output = Self;
    #[inline]
    fn sub(self, o: Self) -> Self {
        Self::new(self.x - o.x, self.y - o.y, self.z - o.z)
    }
}
impl<T: Real> Mul<T> for V3<T> {
    type Output = Self;
    #[inline]
    fn mul(self, s: T) -> Self {
        Self::new(self.x * s, self.y * s, self.z * s)
    }
}
impl<T: Real> Neg for V3<T> {
    type Output = Self;
    #[inline]
    fn neg(self) -> Self {
        Self::new(-self.x, -self.y, -self.z)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Runs the generic function `check` for every lane type.
    macro_rules! on_every_lane_type {
        ($check:ident) => {
            $check::<f32>();
            $check::<f64>();
            $check::<f32x8>();
            $check::<f32x16>();
            $check::<Pair<f32x8>>();
            $check::<Pair<f32x16>>();
        };
    }

    /// `powi` agrees with `powf` where both apply (it replaces it for integer shininess).
    #[test]
    fn integer_powers_match_powf() {
        for x in [0.0f64, 1e-3, 0.3, 0.5, 0.99, 1.0] {
            for n in [1u32, 2, 7, 10, 32, 200] {
                let (a, b) = (Real::powi(x, n), x.powf(n as f64));
                assert!((a - b).abs() <= 1e-12 * b.max(1e-300) + 1e-300, "{x}^{n}: {a} vs {b}");
                let (a, b) = (Real::powi(f32x16::splat(x as f32), n).lane(3), (x as f32).powf(n as f32) as f64);
                assert!((a - b).abs() <= 1e-5 * b + 1e-30, "{x}^{n} in f32x16: {a} vs {b}");
            }
        }
    }

    /// `mask_from_bits` inverts `bitmask` on every lane type, for every pattern of lanes.
    #[test]
    fn masks_round_trip_through_bits() {
        fn check<T: Real>() {
            for bits in 0..=T::LANE_BITS {
                assert_eq!(T::bitmask(T::mask_from_bits(bits)), bits, "{} lanes", T::LANES);
            }
            assert_eq!(T::bitmask(T::mask_splat(true)), T::LANE_BITS);
        }
        on_every_lane_type!(check);
    }

    /// `to_u32_lanes` gives each lane's whole number, in lane order, zeros past the lanes, on
    /// every lane type (colours up to 2^24 − 1 included).
    #[test]
    fn whole_lanes_convert_to_u32_in_order() {
        fn check<T: Real>() {
            let value =
                |i: usize| [0.0, 1.0, 255.0, 65_536.0 * 255.0 + 256.0 * 7.0 + 3.0, 16_777_215.0][i % 5] + i as f64;
            let got = T::from_lanes(|i| value(i).min(16_777_215.0)).to_u32_lanes();
            for (i, &v) in got.iter().enumerate() {
                let want = if i < T::LANES { value(i).min(16_777_215.0) as u32 } else { 0 };
                assert_eq!(v, want, "lane {i} of {}", T::LANES);
            }
        }
        on_every_lane_type!(check);
    }
}
