//! Distance properties of every node: exact primitives really are distances, every node keeps its
//! declared Lipschitz constant, and no node overestimates (the ball of radius f(p) is empty).

mod common;

use common::{EXACT, Rng, catalogue};
use octomarch::{DVec3, V3, compile, cube, cylinder, dvec3, plane, simplify, sphere, torus};

fn f64_eval(s: &octomarch::Sdf) -> impl Fn(DVec3) -> f64 + use<> {
    let f = compile::<f64>(&simplify(s));
    move |p| f(&V3::new(p.x, p.y, p.z))
}

fn gradient(f: &impl Fn(DVec3) -> f64, p: DVec3) -> DVec3 {
    let h = 1e-6;
    let d = |o: DVec3| (f(p + o) - f(p - o)) / (2.0 * h);
    DVec3::new(d(DVec3::X * h), d(DVec3::Y * h), d(DVec3::Z * h))
}

/// Hand-computed distances (the article's sphere examples among them).
#[test]
fn analytic_values() {
    let s = f64_eval(&sphere(1.0).unwrap());
    assert_eq!(s(dvec3(1.0, 0.0, 0.0)), 0.0);
    assert_eq!(s(dvec3(0.0, 0.0, 0.5)), -0.5);
    assert_eq!(s(dvec3(0.0, 3.0, 0.0)), 2.0);
    let c = f64_eval(&cube(1.0).unwrap());
    assert!((c(dvec3(2.0, 2.0, 2.0)) - 3f64.sqrt()).abs() < 1e-12);
    assert!((c(dvec3(0.0, 0.5, 0.0)) + 0.5).abs() < 1e-12);
    let cy = f64_eval(&cylinder(0.5, 1.0).unwrap());
    assert!((cy(dvec3(1.5, 0.0, 0.0)) - 1.0).abs() < 1e-12);
    assert!((cy(dvec3(0.0, 3.0, 0.0)) - 2.0).abs() < 1e-12);
    let t = f64_eval(&torus(2.0, 0.5).unwrap());
    assert!((t(dvec3(2.0, 0.0, 0.0)) + 0.5).abs() < 1e-12);
    assert!((t(dvec3(0.0, 0.0, 0.0)) - 1.5).abs() < 1e-12);
    let p = f64_eval(&plane(dvec3(0.0, 2.0, 0.0), -1.0).unwrap());
    assert!((p(dvec3(5.0, 1.0, -3.0)) - 2.0).abs() < 1e-12);
    // Uniform scale keeps exactness: a unit sphere scaled by 1.2 is a sphere of radius 1.2.
    let scaled = f64_eval(&sphere(1.0).unwrap().scale(1.2).unwrap());
    assert!((scaled(dvec3(0.0, 3.0, 0.0)) - 1.8).abs() < 1e-12);
    // The article's non-uniform example, x halved: compiled as the ellipsoid (0.5, 1, 1), whose
    // bound is at least the min-factor correction's and never above the true distance. Above the
    // pole the cylinder around the ellipsoid makes it exact (the min-factor bound says 0.5).
    let squashed = f64_eval(&sphere(1.0).unwrap().scale_xyz(dvec3(0.5, 1.0, 1.0)).unwrap());
    assert!((squashed(dvec3(0.0, 2.0, 0.0)) - 1.0).abs() < 1e-12);
    let beside = squashed(dvec3(2.0, 0.0, 0.0));
    assert!((0.75..=1.5).contains(&beside), "{beside}: between the min-factor bound and the true distance");
    // A squashed sphere's rim: 0.01 outside a disc of radius 2 and half thickness 0.001, the
    // min-factor bound says 5e-6; the ellipsoid's bound is within the thickness of the truth.
    let disc = f64_eval(&sphere(1.0).unwrap().scale_xyz(dvec3(2.0, 0.001, 2.0)).unwrap());
    let rim = disc(dvec3(2.01, 0.0, 0.0));
    assert!((0.009..=0.01 + 1e-12).contains(&rim), "{rim}");
}

/// For an exact SDF, stepping from p against the gradient by f(p) lands on the surface. With the
/// 1-Lipschitz check below this proves f(p) is the true distance.
#[test]
fn exact_nodes_project_onto_their_surface() {
    let mut rng = Rng::new(3);
    for (name, sdf) in catalogue().into_iter().filter(|(n, _)| EXACT.contains(n)) {
        assert!(sdf.is_exact(), "{name} should declare itself exact");
        let f = f64_eval(&sdf);
        let mut checked = 0;
        for _ in 0..4000 {
            let p = rng.point(2.5);
            let d = f(p);
            let g = gradient(&f, p);
            // Skip points on the medial axis, where the gradient is not defined.
            if (g.length() - 1.0).abs() > 1e-4 {
                continue;
            }
            let q = p - g * d;
            assert!(f(q).abs() < 1e-5 * (1.0 + d.abs()), "{name}: p={p:?} d={d} but f(p - d∇f) = {}", f(q));
            checked += 1;
        }
        assert!(checked > 2000, "{name}: too few regular points ({checked})");
    }
}

/// |f(p) − f(q)| ≤ L·|p − q| for the node's declared L, at near and far pairs.
#[test]
fn lipschitz_bound_holds_for_every_node() {
    let mut rng = Rng::new(5);
    for (name, sdf) in catalogue() {
        let l = sdf.lipschitz();
        assert!(l <= 1.0, "{name} declares L = {l}");
        let f = f64_eval(&sdf);
        for i in 0..10_000 {
            let p = rng.point(3.0);
            let q = if i % 2 == 0 { rng.in_ball(p, 0.05) } else { rng.point(3.0) };
            let (fp, fq) = (f(p), f(q));
            let bound = l * (p - q).length();
            assert!(
                (fp - fq).abs() <= bound * (1.0 + 1e-9) + 1e-12,
                "{name}: |f({p:?}) - f({q:?})| = {} > {bound}",
                (fp - fq).abs()
            );
        }
    }
}

/// No overestimation: for f(p) = d > 0, no point of the open ball of radius d is inside.
#[test]
fn no_node_overestimates() {
    let mut rng = Rng::new(9);
    for (name, sdf) in catalogue() {
        let f = f64_eval(&sdf);
        let mut tested = 0;
        for _ in 0..3000 {
            let p = rng.point(3.0);
            let d = f(p);
            if d <= 0.0 {
                continue;
            }
            tested += 1;
            for _ in 0..16 {
                let q = rng.in_ball(p, d * 0.999);
                assert!(f(q) > -1e-9, "{name}: f({p:?}) = {d}, but {q:?} inside the ball has f = {}", f(q));
            }
            // Also the ball's surface along the gradient, where violations are likeliest.
            let g = gradient(&f, p).normalize_or_zero();
            assert!(f(p - g * d * 0.999) > -1e-9, "{name}: overestimates along the gradient at {p:?}");
        }
        assert!(tested > 300, "{name}: too few outside points");
    }
}
