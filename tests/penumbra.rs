//! Soft shadows against the penumbra model over the continuous ray: the reference computes it
//! to its stated tolerance, the fast estimate never puts a shadow where the model has none, and
//! the shadow term of whole frames stays within 40 dB of the reference's.

mod common;

use common::{Rng, catalogue};
use octomarch::{
    DVec3, PENUMBRA_TOLERANCE, RenderOptions, ShadowRays, V3, compile, load_scene, penumbra_reference, shadow_psnr,
    simplify, soft_shadow,
};

/// The model's minimum by brute force: `k·f/t` every 10⁻⁴ along the ray (an upper bound of
/// the true minimum, close to it).
fn brute_force(f: &dyn Fn(DVec3) -> f64, p: DVec3, l: DVec3, max_t: f64, k: f64) -> f64 {
    let mut m = 1.0f64;
    let mut t = 1e-3;
    while t < max_t && m > 0.0 {
        m = m.min(k * f(p + l * t) / t);
        t += 1e-4;
    }
    m.clamp(0.0, 1.0)
}

#[test]
fn the_reference_and_the_estimate_bracket_the_model_on_every_node_kind() {
    let mut rng = Rng::new(21);
    let (mut rays, mut darker_than_model) = (0, 0);
    for (name, sdf) in catalogue() {
        let tree = simplify(&sdf);
        let (exact, fast) = (compile::<f64>(&tree), compile::<f32>(&tree));
        let lipschitz = tree.lipschitz() <= 1.0;
        let eval = |q: DVec3| exact(&V3::new(q.x, q.y, q.z));
        for _ in 0..12 {
            // Start outside the shape, on random rays that pass near it.
            let p = rng.point(3.0);
            if eval(p) < 0.01 {
                continue;
            }
            let l = (rng.point(0.7) - p).normalize_or(DVec3::Y);
            let (max_t, k) = (rng.range(1.0, 6.0), [2.0, 8.0, 16.0][(rng.next_u64() % 3) as usize]);
            let want = brute_force(&eval, p, l, max_t, k);
            let exact_rays = ShadowRays {
                start: V3::new(p.x, p.y, p.z),
                dir: V3::new(l.x, l.y, l.z),
                max_t,
                k,
                active: true,
                lipschitz,
            };
            let (reference, _) = penumbra_reference(&exact, &exact_rays);
            assert!(
                reference <= want + PENUMBRA_TOLERANCE + 1e-9,
                "{name}: the reference {reference} is above the model's minimum {want} by more than the tolerance (p {p}, l {l}, k {k})"
            );
            let v = |d: DVec3| V3::new(d.x as f32, d.y as f32, d.z as f32);
            let fast_rays = ShadowRays { start: v(p), dir: v(l), max_t: max_t as f32, k, active: true, lipschitz };
            let (estimate, _) = soft_shadow(&fast, &fast_rays);
            // Every sample the estimate takes is a true value of the model (f32 rounding aside).
            if (estimate as f64) < reference - PENUMBRA_TOLERANCE - 1e-3 {
                darker_than_model += 1;
            }
            rays += 1;
        }
    }
    assert!(rays > 100, "too few rays checked: {rays}");
    assert_eq!(darker_than_model, 0, "estimates darker than the model on {darker_than_model} of {rays} rays");
}

#[test]
fn shadow_terms_match_the_dense_penumbra() {
    // The showcase, the snowman, and pillars held out of the choice of the estimator's constants.
    let opts = RenderOptions::new(160, 90);
    for name in ["showcase", "scenes/snowman.rhai", "tests/scenes/penumbra_pillars.rhai"] {
        let scene = load_scene(name, 0.0).expect("built-in and test scenes load");
        let db = shadow_psnr(&scene, &opts).expect("the scene has soft shadows");
        assert!(db >= 40.0, "{name}: shadow term {db:.1} dB from the dense penumbra (want ≥ 40)");
    }
}
