//! One evaluator suite, instantiated for every lane type (scalar f32, SIMD f32x8, f32x16 and pairs
//! of them), each checked against the f64 oracle on every node kind, at random points and at
//! special values.

mod common;

use common::{Rng, catalogue};
use octomarch::{DVec3, Eval, Pair, Real, V3, compile, f32x8, f32x16, simplify};

const POINTS: usize = 10_000;

/// Evaluates a compiled closure at single points, lane 0 for scalars, one lane of eight otherwise
/// (the other lanes hold unrelated points, so cross-lane leaks would show).
fn eval_at<T: Real>(f: &Eval<T>, pts: &[DVec3]) -> Vec<f64> {
    let mut out = Vec::with_capacity(pts.len());
    for chunk in pts.chunks(T::LANES) {
        let v = V3::<T>::from_lanes(|i| chunk[i % chunk.len()]);
        let d = f(&v);
        out.extend((0..chunk.len()).map(|i| d.lane(i)));
    }
    out
}

fn suite<T: Real>(backend: &str) {
    let mut rng = Rng::new(7);
    let pts: Vec<DVec3> = (0..POINTS).map(|_| rng.point(3.0)).collect();
    for (name, sdf) in catalogue() {
        let tree = simplify(&sdf);
        let reference = eval_at::<f64>(&compile::<f64>(&tree), &pts);
        let got = eval_at::<T>(&compile::<T>(&tree), &pts);
        let unsimplified = eval_at::<f64>(&compile::<f64>(&sdf), &pts);
        for i in 0..POINTS {
            let (r, g) = (reference[i], got[i]);
            // f32 carries ~7 digits; warps use approximate sin/cos in the SIMD path.
            let tol = 2e-5 * (1.0 + r.abs()) * if matches!(name, "twist" | "bend") { 10.0 } else { 1.0 };
            assert!((r - g).abs() <= tol, "{backend} {name} at {:?}: got {g}, f64 oracle {r}", pts[i]);
            assert!((r - unsimplified[i]).abs() <= 1e-9 * (1.0 + r.abs()), "simplify changed {name} at {:?}", pts[i]);
        }
    }
}

#[test]
fn scalar_matches_f64_oracle() {
    suite::<f32>("scalar");
}

#[test]
fn simd_matches_f64_oracle() {
    suite::<f32x8>("simd");
}

#[test]
fn simd16_matches_f64_oracle() {
    suite::<f32x16>("simd16");
}

#[test]
fn paired_packets_match_f64_oracle() {
    suite::<Pair<f32x8>>("pair of f32x8");
    suite::<Pair<f32x16>>("pair of f32x16");
}

const SPECIALS: [f64; 9] = [0.0, -0.0, 1e30, -1e30, 1e-40, -1e-40, f64::NAN, f64::INFINITY, f64::NEG_INFINITY];

/// Special values in one lane never panic, and never disturb the other lanes.
#[test]
fn special_values_stay_in_their_lane() {
    let mut rng = Rng::new(11);
    for (name, sdf) in catalogue() {
        let tree = simplify(&sdf);
        let scalar = compile::<f32>(&tree);
        let simd = compile::<f32x8>(&tree);
        for (k, &s) in SPECIALS.iter().enumerate() {
            let normal: Vec<DVec3> = (0..8).map(|_| rng.point(2.0)).collect();
            let special = DVec3::new(s, SPECIALS[(k + 3) % 9], 0.5);
            let lanes: Vec<DVec3> = (0..8).map(|i| if i == 3 { special } else { normal[i] }).collect();
            let d = simd(&V3::from_lanes(|i| lanes[i]));
            let scalar_special = scalar(&V3::from_lanes(|_| special));
            for (i, &p) in lanes.iter().enumerate() {
                let got = d.lane(i);
                if i == 3 {
                    // A non-finite input may come out NaN or infinite depending on which children a
                    // union skipped (a packet skips a child only where every lane can, so the
                    // scalar closure may skip one the packet evaluates); a finite answer must agree.
                    let want = scalar_special as f64;
                    let input_finite = special.is_finite();
                    let agree = (!got.is_finite() && (!want.is_finite() || !input_finite))
                        || (got - want).abs() <= 1e-3 * (1.0 + want.abs());
                    assert!(agree, "{name} at {special:?}: simd {got}, scalar {want}");
                } else {
                    let want = scalar(&V3::from_lanes(|_| p)) as f64;
                    let tol = 2e-5 * (1.0 + want.abs()) * if matches!(name, "twist" | "bend") { 10.0 } else { 1.0 };
                    assert!((got - want).abs() <= tol, "{name}: special lane disturbed lane {i}: {got} vs {want}");
                }
            }
        }
    }
}

/// Finite points far from the origin give finite (or +inf, overflowed) distances, never NaN.
#[test]
fn far_points_give_no_nan() {
    for (name, sdf) in catalogue() {
        let f = compile::<f32>(&simplify(&sdf));
        for p in [DVec3::splat(1e30), DVec3::new(-1e30, 0.0, 1e30), DVec3::new(1e18, -3.0, 2.0), DVec3::splat(1e-40)] {
            let d = f(&V3::from_lanes(|_| p));
            assert!(!d.is_nan(), "{name} at {p:?} gave NaN");
        }
    }
}
