//! Soft shadows skip the samples whose outcome is already known; these tests check that the
//! visibility is bit for bit the one the plain loop gives (every sample evaluated), on every node
//! kind, for one lane and for packets, and that the skipping does save evaluations. Near trees
//! (smaller trees for the first stretch of the rays) must change no visibility either.

mod common;

use common::{Rng, catalogue};
use octomarch::{
    DVec3, Eval, NEAR_SLACK, NearTree, PENUMBRA_TOLERANCE, Real, Sdf, ShadowRays, SimdLanes, V3, compile,
    near_exact_limit, near_reach_limit, penumbra_reference, simplify, soft_shadow, soft_shadow_near, sphere,
};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};

/// The soft shadow with every sample evaluated, masked per lane, written out again as the
/// oracle: Inigo Quilez's `min k·d/t` over steps of `d` clamped to `[10⁻³, max(0.5, t/5)]`, at
/// most 256 samples, plus a look between two samples wherever the lowest the tree can be there
/// could put the term below the result. `soft_shadow` must give it bit for bit.
fn plain_shadow<T: Real>(f: &Eval<T>, p: V3<T>, l: V3<T>, max_t: T, k: f64, active: T::Mask) -> (T, u32) {
    let k = T::splat(k);
    let (zero, half) = (T::zero(), T::splat(0.5));
    let (mut res, mut t, mut active, mut evals) = (T::one(), T::splat(1e-3), active, 0);
    let (mut previous, mut s) = (T::splat(1e6), T::one());
    for _ in 0..256 {
        if !T::any(active) {
            break;
        }
        let d = f(&(p + l * t));
        evals += 1;
        let mut sample = k * d / t;
        // The 1-Lipschitz bounds from both samples meet `y` back from `t`.
        let y = ((s + d - previous) * half).clamp(zero, s);
        let dip = k * (d - y).max(previous - (s - y)).max(zero) / (t - y);
        let look = active & dip.lt(res.min(sample)) & y.gt(zero) & y.lt(s);
        if T::any(look) {
            sample = T::select(look, sample.min(k * f(&(p + l * (t - y))) / (t - y)), sample);
            evals += 1;
        }
        res = T::select(active, res.min(sample), res);
        let step = d.clamp(T::splat(1e-3), T::splat(0.5).max(t * T::splat(0.2)));
        (previous, s) = (d, step);
        t = t + step;
        active = active & res.gt(T::splat(1e-3)) & t.lt(max_t);
    }
    (res.clamp(T::zero(), T::one()), evals)
}

/// Random rays through and around every catalogue shape: start points out to 4 units, lights
/// up to 12 units away, penumbra hardness from soft to hard.
fn rays(rng: &mut Rng, n: usize) -> Vec<(DVec3, DVec3, f32, f32)> {
    (0..n)
        .map(|_| {
            let p = rng.point(4.0);
            let l = rng.point(1.0).normalize_or(DVec3::Y);
            let max_t = rng.range(0.5, 12.0) as f32;
            let k = [2.0, 8.0, 16.0, 64.0][(rng.next_u64() % 4) as usize];
            (p, l, max_t, k)
        })
        .collect()
}

#[test]
fn skipped_samples_change_no_visibility_in_one_lane() {
    let mut rng = Rng::new(11);
    let (mut plain_evals, mut evals) = (0u64, 0u64);
    for (name, sdf) in catalogue() {
        let tree = simplify(&sdf);
        let f = compile::<f32>(&tree);
        for (p, l, max_t, k) in rays(&mut rng, 400) {
            let start = V3::new(p.x as f32, p.y as f32, p.z as f32);
            let dir = V3::new(l.x as f32, l.y as f32, l.z as f32);
            let (want, e0) = plain_shadow(&f, start, dir, max_t, k as f64, true);
            let rays = ShadowRays { start, dir, max_t, k: k as f64, active: true, lipschitz: tree.lipschitz() <= 1.0 };
            let (got, e1) = soft_shadow(&f, &rays);
            assert_eq!(got.to_bits(), want.to_bits(), "{name}: p {p}, l {l}, max_t {max_t}, k {k}: {got} != {want}");
            assert!(e1 <= e0, "{name}: the skipping evaluated more ({e1} > {e0})");
            plain_evals += e0 as u64;
            evals += e1 as u64;
        }
    }
    // Not vacuous: open space is crossed with fewer evaluations.
    assert!(evals * 10 < plain_evals * 9, "skipping saved too little: {evals} of {plain_evals} evaluations");
}

#[test]
fn skipped_samples_change_no_visibility_in_packets() {
    let mut rng = Rng::new(12);
    let lanes = SimdLanes::LANES;
    let (mut plain_evals, mut evals) = (0u64, 0u64);
    for (name, sdf) in catalogue() {
        let tree = simplify(&sdf);
        let wide = compile::<SimdLanes>(&tree);
        // One hardness a packet (it is the scene's); rays, ends and masks per lane.
        for chunk in rays(&mut rng, 8 * lanes).chunks(lanes) {
            let k = chunk[0].3;
            let active = SimdLanes::mask_from_bits((0..lanes).filter(|i| i % 7 != 3).fold(0, |a, i| a | 1 << i));
            let start = V3::<SimdLanes>::from_lanes(|i| chunk[i].0);
            let dir = V3::<SimdLanes>::from_lanes(|i| chunk[i].1);
            let max_t = SimdLanes::from_lanes(|i| chunk[i].2 as f64);
            let rays = ShadowRays { start, dir, max_t, k: k as f64, active, lipschitz: tree.lipschitz() <= 1.0 };
            let (got, e1) = soft_shadow(&wide, &rays);
            let (want, e0) = plain_shadow(&wide, start, dir, max_t, k as f64, active);
            // A packet may look between samples in a round where the plain loop's lanes do not
            // (its lanes skip apart), so only the totals are compared.
            (plain_evals, evals) = (plain_evals + e0 as u64, evals + e1 as u64);
            for (i, &(p, l, ..)) in chunk.iter().enumerate() {
                let (got, want) = (got.lane(i) as f32, want.lane(i) as f32);
                assert_eq!(got.to_bits(), want.to_bits(), "{name}, lane {i}: p {p}, l {l}, k {k}: {got} != {want}");
            }
        }
    }
    assert!(evals < plain_evals, "packets: skipping saved nothing ({evals} of {plain_evals} evaluations)");
}

/// Where the near-tree test's rays start: within this radius of the origin.
const NEAR_STARTS: f64 = 2.0;

/// `tree` counting its evaluations in `count`.
fn counted<T: Real>(tree: &Sdf, count: &Arc<AtomicU64>) -> Eval<T> {
    let (f, count) = (compile::<T>(tree), count.clone());
    Box::new(move |p| {
        count.fetch_add(1, Ordering::Relaxed);
        f(p)
    })
}

/// The near-tree tests' two balls and their centres: one of radius 0.3 just past the region of
/// a tree reaching `inner` (NEAR_SLACK and a margin beyond it), one of radius 1 just past that of
/// a tree reaching `outer`.
fn near_balls(inner: f64, outer: f64) -> ((DVec3, Sdf), (DVec3, Sdf)) {
    let ball = |r: f64, c: DVec3| (c, sphere(r).unwrap().translate(c).unwrap());
    (
        ball(0.3, DVec3::new(0.0, NEAR_STARTS + inner + NEAR_SLACK + 0.3 + 0.2, 0.0)),
        ball(1.0, DVec3::new(0.0, 0.0, NEAR_STARTS + outer + NEAR_SLACK + 1.0 + 0.5)),
    )
}

/// The near-tree tests' trees: the scene (`shape`, an inner ball and an outer one), the first
/// near tree (`shape` alone) and the second (`shape` and the inner ball), each counting its
/// evaluations in its counter.
struct NearScene {
    scene: Eval<SimdLanes>,
    first: Eval<SimdLanes>,
    second: Eval<SimdLanes>,
    lipschitz: bool,
}

impl NearScene {
    fn new(shape: &Sdf, (inner, outer): (&Sdf, &Sdf), counts: [&Arc<AtomicU64>; 3]) -> Self {
        let scene = simplify(&Sdf::union_all(&[shape.clone(), inner.clone(), outer.clone()]).unwrap());
        NearScene {
            first: counted(&simplify(shape), counts[0]),
            second: counted(&simplify(&shape.union(inner)), counts[1]),
            scene: counted(&scene, counts[2]),
            lipschitz: scene.lipschitz() <= 1.0,
        }
    }
}

/// A packet of shadow rays for the near-tree tests: starts within [`NEAR_STARTS`] of the origin,
/// a third of the rays aimed near each of the two balls at `towards` (so that rays pass them),
/// the rest anywhere, ends from 1 to 12 units.
fn near_rays(
    rng: &mut Rng,
    towards: (DVec3, DVec3),
    k: f64,
    active: <SimdLanes as Real>::Mask,
    lipschitz: bool,
) -> ShadowRays<SimdLanes> {
    let lanes = SimdLanes::LANES;
    let starts: Vec<DVec3> = (0..lanes).map(|_| rng.in_ball(DVec3::ZERO, NEAR_STARTS)).collect();
    let dirs: Vec<DVec3> = (0..lanes)
        .map(|i| match i % 3 {
            0 => (towards.1 + rng.point(1.0)).normalize(),
            1 => (towards.0 + rng.point(0.5)).normalize(),
            _ => rng.point(1.0).normalize_or(DVec3::X),
        })
        .collect();
    ShadowRays {
        start: V3::from_lanes(|i| starts[i]),
        dir: V3::from_lanes(|i| dirs[i]),
        max_t: SimdLanes::from_lanes(|_| rng.range(1.0, 12.0)),
        k,
        active,
        lipschitz,
    }
}

#[test]
fn near_trees_change_no_visibility() {
    // The scene: a catalogue shape near the origin, a small ball beyond the first trees' region
    // and a big one beyond the last's (each at least NEAR_SLACK from the region it is left out
    // of). The near trees are the scene without what lies outside their region: equal to it
    // wherever it is below NEAR_SLACK there, as the renderer's near trees are.
    let (short, long) = (0.5, near_exact_limit(16.0));
    let ((small_at, small), (big_at, big)) = near_balls(short, long);
    let mut rng = Rng::new(13);
    let lanes = SimdLanes::LANES;
    let (near_calls, far_calls) = (Arc::new(AtomicU64::new(0)), Arc::new(AtomicU64::new(0)));
    // Evaluations of the scene's tree without near trees and with them.
    let (mut alone, mut with_near) = (0, 0);
    for (name, sdf) in catalogue() {
        let trees = NearScene::new(&sdf, (&small, &big), [&near_calls, &near_calls, &far_calls]);
        let (f, lipschitz) = (&trees.scene, trees.lipschitz);
        let near = [NearTree { dist: &trees.first, reach: short }, NearTree { dist: &trees.second, reach: long }];
        for _ in 0..8 {
            // Hardness 16 or more: the second tree's reach holds for every packet.
            let k = [16.0, 64.0][(rng.next_u64() % 2) as usize];
            let active = SimdLanes::mask_from_bits((0..lanes).filter(|i| i % 5 != 2).fold(0, |a, i| a | 1 << i));
            let rays = near_rays(&mut rng, (small_at, big_at), k, active, lipschitz);
            let before = far_calls.load(Ordering::Relaxed);
            let (want, _) = soft_shadow(f, &rays);
            let between = far_calls.load(Ordering::Relaxed);
            let (got, _) = soft_shadow_near(&near, f, &rays);
            alone += between - before;
            with_near += far_calls.load(Ordering::Relaxed) - between;
            for i in 0..lanes {
                let (got, want) = (got.lane(i) as f32, want.lane(i) as f32);
                assert_eq!(got.to_bits(), want.to_bits(), "{name}, lane {i}, k {k}: {got} != {want}");
            }
        }
    }
    // Not vacuous: the near trees took the rays' first stretches, the scene's tree the rest.
    let near = near_calls.load(Ordering::Relaxed);
    assert!(
        near > 0 && with_near > 0 && with_near < alone,
        "the scene's tree: {alone} evaluations alone, {with_near} with the near trees ({near})"
    );
}

#[test]
fn near_trees_past_the_exact_limit_keep_the_model() {
    // As above, with a second near tree reaching as far as the model allows (k = 8: 4 units,
    // past the exact 2.5): a ball between the two regions is in the second tree only, one beyond
    // the second's region in the scene's tree only. Past the exact limit a sample may step
    // further than the scene tree's would, but every value taken is the scene's below the
    // slack and above it elsewhere, so the visibility is never darker than the model's (the
    // reference's, within its tolerance); and it stays within half a grey level of the scene
    // tree's own march (on these rays it is the same on every lane).
    let k = 8.0;
    let (exact, model) = (near_exact_limit(k), near_reach_limit(k));
    assert!(model > exact);
    let ((middle_at, middle), (beyond_at, beyond)) = near_balls(exact, model);
    let mut rng = Rng::new(14);
    let lanes = SimdLanes::LANES;
    let (near_calls, far_calls) = (Arc::new(AtomicU64::new(0)), Arc::new(AtomicU64::new(0)));
    let second_calls = Arc::new(AtomicU64::new(0));
    for (name, sdf) in catalogue().into_iter().step_by(3) {
        let trees = NearScene::new(&sdf, (&middle, &beyond), [&near_calls, &second_calls, &far_calls]);
        let (f, lipschitz) = (&trees.scene, trees.lipschitz);
        let near = [NearTree { dist: &trees.first, reach: exact }, NearTree { dist: &trees.second, reach: model }];
        for _ in 0..2 {
            let rays = near_rays(&mut rng, (middle_at, beyond_at), k, SimdLanes::mask_splat(true), lipschitz);
            let (plain, _) = soft_shadow(f, &rays);
            let (got, _) = soft_shadow_near(&near, f, &rays);
            let (model_v, _) = penumbra_reference(f, &rays);
            for i in 0..lanes {
                let (got, plain, model_v) = (got.lane(i), plain.lane(i), model_v.lane(i));
                assert!(
                    got >= model_v - PENUMBRA_TOLERANCE - 1e-6,
                    "{name}, lane {i}: {got} darker than the model's {model_v}"
                );
                assert!((got - plain).abs() <= PENUMBRA_TOLERANCE, "{name}, lane {i}: {got} against {plain} alone");
            }
        }
    }
    // Not vacuous: the second tree took the stretch past the exact limit.
    let (first, second) = (near_calls.load(Ordering::Relaxed), second_calls.load(Ordering::Relaxed));
    assert!(first > 0 && second > 0, "near trees evaluated {first} and {second} times");
}
