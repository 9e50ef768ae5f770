//! One march suite, run against every strategy and lane type: a tile's rays marched by the
//! [`TileMarcher`] packet by packet and as a stream, in f32, f32x8, f32x16, `Pair<f32x8>` and
//! `Pair<f32x16>`, must give every ray the outcome the one-lane f32 marcher gives it (hit or miss,
//! exhaustion, the hit point), keep the step cap, keep their masks consistent and never produce
//! NaN. The scenes are every node kind of the catalogue, seen through a camera, under the
//! article's settings and under octomarch's defaults.

mod common;

use common::catalogue;
use octomarch::{
    BATCH, Camera, DVec3, MarchParams, MarchSettings, Pair, RayBatch, Real, Sdf, StepCap, Strategy, TileMarcher, V3,
    compile, f32x8, f32x16, simplify,
};

/// Outcome of one ray: hit, exhausted, steps, t.
type Outcome = (bool, bool, u32, f64);

const W: usize = 64;
const H: usize = BATCH / W;

/// The tile of `W × H` rays through the middle of a 160×90 view of `tree` from `eye`, marched with
/// lane type `T` and `strategy`.
fn march_tile<T: Real>(
    tree: &Sdf,
    eye: DVec3,
    (s, slopes): (&MarchSettings, bool),
    strategy: Strategy,
) -> Vec<Outcome> {
    let dist = compile::<T>(tree);
    let single = compile::<f32>(tree);
    let rays = Camera::look_at(eye, DVec3::ZERO, 40.0).rays(160, 90);
    let params = MarchParams { slopes, ..MarchParams::<T>::new(s, rays.pixel_angle) };
    let mut b = RayBatch::<T>::default();
    let (pw, ph) = match T::LANES {
        32 => (8, 4),
        16 => (4, 4),
        8 => (4, 2),
        _ => (1, 1),
    };
    // Packets row by row; lane i of a packet is pixel (i % pw, i / pw) of its footprint.
    let mut order = Vec::new();
    for py in (0..H).step_by(ph) {
        for px in (0..W).step_by(pw) {
            let base = order.len();
            let pixel = |i: usize| (48 + px + i % pw, 41 + py + i / pw);
            let dir = V3::<T>::from_lanes(|i| {
                let (x, y) = pixel(i);
                rays.dir(x as f64, y as f64)
            });
            b.start(base, &dir, T::splat(s.min_dist), T::splat(s.max_dist), T::LANE_BITS);
            order.extend((0..T::LANES).map(pixel));
        }
    }
    let marcher = TileMarcher { dist: &dist, single: Some(&single), origin: eye, params: &params, strategy };
    marcher.march(&mut b, order.len());
    let mut out = vec![(false, false, 0, 0.0); W * H];
    for (r, &(x, y)) in order.iter().enumerate() {
        let flag = |v: T::Elem| v.into() > 0.5;
        out[(y - 41) * W + x - 48] = (flag(b.hit[r]), flag(b.exhausted[r]), b.steps[r].into() as u32, b.t[r].into());
    }
    out
}

fn check_invariants(name: &str, how: &str, s: &MarchSettings, rays: &[Outcome]) {
    for (i, &(hit, exhausted, steps, t)) in rays.iter().enumerate() {
        assert!(!t.is_nan(), "{name} {how} ray {i}: NaN t");
        assert!(steps <= s.max_steps, "{name} {how} ray {i}: {steps} steps past the cap {}", s.max_steps);
        if exhausted {
            assert_eq!(steps, s.max_steps, "{name} {how} ray {i}: exhausted before the cap");
        }
        if s.step_cap == StepCap::Miss {
            assert!(!(hit && exhausted), "{name} {how} ray {i}: a miss-at-cap ray both hit and exhausted");
        }
        if !hit && !exhausted {
            assert!(t >= s.max_dist * (1.0 - 1e-6), "{name} {how} ray {i}: stopped at {t} without a hit");
        }
    }
}

#[test]
fn every_strategy_and_lane_type_gives_each_ray_the_one_lane_outcome() {
    let article = MarchSettings {
        max_steps: 255,
        epsilon: 1e-4,
        epsilon_mode: octomarch::EpsilonMode::Absolute,
        omega: 1.0,
        step_cap: StepCap::Miss,
        refine: false,
        max_dist: 20.0,
        ..MarchSettings::default()
    };
    let defaults = MarchSettings { max_dist: 20.0, ..MarchSettings::default() };
    let eye = DVec3::new(2.5, 1.5, 4.0);
    let (mut rays, mut differ) = (0usize, 0usize);
    for (name, sdf) in catalogue() {
        let tree = simplify(&sdf);
        // Steps that read the distance's slope (the default) and steps that do not (trees with
        // warps, the reference).
        let configs = [("article", &article, true), ("defaults", &defaults, true), ("no slopes", &defaults, false)];
        for (settings_name, s, slopes) in configs {
            let m = (s, slopes);
            let oracle = march_tile::<f32>(&tree, eye, m, Strategy::Packets);
            check_invariants(name, settings_name, s, &oracle);
            let runs = [
                ("f32 stream", march_tile::<f32>(&tree, eye, m, Strategy::Stream)),
                ("f32x8 packets", march_tile::<f32x8>(&tree, eye, m, Strategy::Packets)),
                ("f32x8 stream", march_tile::<f32x8>(&tree, eye, m, Strategy::Stream)),
                ("f32x16 packets", march_tile::<f32x16>(&tree, eye, m, Strategy::Packets)),
                ("f32x16 stream", march_tile::<f32x16>(&tree, eye, m, Strategy::Stream)),
                // The SIMD backend's lane type without AVX-512.
                ("Pair<f32x8> packets", march_tile::<Pair<f32x8>>(&tree, eye, m, Strategy::Packets)),
                ("Pair<f32x8> stream", march_tile::<Pair<f32x8>>(&tree, eye, m, Strategy::Stream)),
                ("Pair<f32x16> packets", march_tile::<Pair<f32x16>>(&tree, eye, m, Strategy::Packets)),
                ("Pair<f32x16> stream", march_tile::<Pair<f32x16>>(&tree, eye, m, Strategy::Stream)),
            ];
            for (how, got) in &runs {
                let how = format!("{settings_name} {how}");
                check_invariants(name, &how, s, got);
                for (i, (a, b)) in oracle.iter().zip(got).enumerate() {
                    rays += 1;
                    // The same arithmetic per ray, so the same hit, exhaustion and hit point. A
                    // packet's last lane resumes on the f32 closure from its last safe point with
                    // a fresh over-relaxation, so its step count (and where a miss ends, past
                    // max_dist) may differ; one lane never hands back, so f32 runs agree exactly.
                    // Only warps' sin/cos differ between f32 and `wide`, in the last bits.
                    let near = |x: f64, y: f64| (x - y).abs() <= 1e-4 * (1.0 + x.abs());
                    let same = a.0 == b.0
                        && a.1 == b.1
                        && (!a.0 || near(a.3, b.3))
                        && (!how.contains("f32 ") || (a.2 == b.2 && a.3 == b.3));
                    if !same {
                        differ += 1;
                        assert!(
                            matches!(name, "twist" | "bend"),
                            "{name} {how} ray {i}: {b:?}, one-lane f32 marcher {a:?}"
                        );
                    }
                }
            }
        }
    }
    eprintln!("{rays} rays compared, {differ} differ (warps only)");
    assert!(differ * 1000 <= rays, "{differ} of {rays} rays differ");
}

/// Steps that read the distance's slope (sized over-relaxation, aimed probes) reach the same hits
/// as steps that do not, in fewer steps: rays at every angle onto a sphere and a box from a
/// distance of about 10 units, under the defaults.
#[test]
fn slopes_take_fewer_steps_to_the_same_hits() {
    fn pixel_angle() -> f64 {
        1e-3
    }
    fn march<T: Real>(tree: &Sdf, slopes: bool) -> Vec<Outcome> {
        let (dist, single) = (compile::<T>(tree), compile::<f32>(tree));
        let s = MarchSettings { max_dist: 30.0, ..MarchSettings::default() };
        let params = MarchParams { slopes, ..MarchParams::<T>::new(&s, pixel_angle()) };
        let eye = DVec3::new(3.0, 4.0, 9.0);
        let rays = 16 * T::LANES;
        let mut b = RayBatch::<T>::default();
        for base in (0..rays).step_by(T::LANES) {
            // A fan of rays across the shape, from its centre out past its rim.
            let dir = V3::<T>::from_lanes(|i| {
                let k = (base + i) as f64 / rays as f64;
                (DVec3::new(1.3 * k, 0.4 * k, 0.0) - eye).normalize()
            });
            b.start(base, &dir, T::splat(0.0), T::splat(s.max_dist), T::LANE_BITS);
        }
        let marcher = TileMarcher {
            dist: &dist,
            single: Some(&single),
            origin: eye,
            params: &params,
            strategy: Strategy::Stream,
        };
        marcher.march(&mut b, rays);
        let flag = |v: T::Elem| v.into() > 0.5;
        (0..rays).map(|r| (flag(b.hit[r]), flag(b.exhausted[r]), b.steps[r].into() as u32, b.t[r].into())).collect()
    }
    let sphere = octomarch::sphere(1.0).expect("a sphere");
    let boxed = octomarch::cube(0.9).expect("a box");
    for (name, sdf) in [("sphere", sphere.clone()), ("box", boxed.clone()), ("box ∩ sphere", boxed.intersect(&sphere))]
    {
        let tree = simplify(&sdf);
        for (how, plain, sloped) in [
            ("f32", march::<f32>(&tree, false), march::<f32>(&tree, true)),
            ("f32x8", march::<f32x8>(&tree, false), march::<f32x8>(&tree, true)),
        ] {
            let steps = |rays: &[Outcome]| rays.iter().map(|r| r.2 as u64).sum::<u64>();
            for (i, (a, b)) in plain.iter().zip(&sloped).enumerate() {
                assert_eq!(a.0, b.0, "{name} {how} ray {i}: hit {} without slopes, {} with", a.0, b.0);
                // A hit lies at most PROBE_MAX hit thresholds before the crossing its probe
                // found (ε(t) = 0.003 of the pixel angle here), with slopes or without.
                let eps = MarchSettings::default().epsilon * pixel_angle() * a.3;
                let near = (a.3 - b.3).abs() <= octomarch::PROBE_MAX * eps;
                assert!(!a.0 || near, "{name} {how} ray {i}: hit at {} and {}", a.3, b.3);
            }
            assert!(plain.iter().any(|r| r.0) && plain.iter().any(|r| !r.0), "{name}: the fan misses the rim");
            let (a, b) = (steps(&plain), steps(&sloped));
            assert!(b * 10 < a * 9, "{name} {how}: {b} steps with slopes, {a} without");
        }
    }
}

/// The last ray of a tile, marched on alone after the others stopped (the packet's and the
/// stream's hand-back to the one-lane marcher), keeps the march's rules: a ray that passes a
/// sphere's rim half a hit threshold away is a miss under refinement, as it is marched alone (a
/// stream's handed-back ray once fell back to the `d < ε` test there: a phantom hit).
fn grazing_last_ray<T: Real>(strategy: Strategy) -> Vec<(bool, f64)> {
    let tree = simplify(&octomarch::sphere(1.0).expect("a sphere"));
    let (dist, single) = (compile::<T>(&tree), compile::<f32>(&tree));
    // Without over-relaxation: the grazing ray's first step, 4.8 units, would overshoot and end
    // its over-relaxation, and such a ray is not handed back.
    let s = MarchSettings { max_dist: 20.0, omega: 1.0, ..MarchSettings::default() };
    let pixel_angle = 1e-3;
    let params = MarchParams::<T>::new(&s, pixel_angle);
    let eye = DVec3::new(0.0, 0.0, 5.0);
    // Passing the sphere half of ε(t) from its rim, about 4.9 units out: the ray's distance to the
    // centre, 5·sin θ, is 1 + that.
    let miss_by = 0.5 * s.epsilon * pixel_angle * 4.9;
    let sin = (1.0 + miss_by) / 5.0;
    let grazing = DVec3::new(0.0, sin, -(1.0 - sin * sin).sqrt());
    let rays = 2 * T::LANES;
    let mut b = RayBatch::<T>::default();
    for base in (0..rays).step_by(T::LANES) {
        let dir = V3::<T>::from_lanes(|i| if base + i == rays - 1 { grazing } else { DVec3::NEG_Z });
        b.start(base, &dir, T::splat(0.0), T::splat(s.max_dist), T::LANE_BITS);
    }
    let marcher = TileMarcher { dist: &dist, single: Some(&single), origin: eye, params: &params, strategy };
    marcher.march(&mut b, rays);
    (0..rays).map(|r| (b.hit[r].into() > 0.5, b.t[r].into())).collect()
}

#[test]
fn a_ray_marched_on_alone_keeps_the_crossing_rule() {
    let runs = [
        ("f32 packets", grazing_last_ray::<f32>(Strategy::Packets)),
        ("f32x8 packets", grazing_last_ray::<f32x8>(Strategy::Packets)),
        ("f32x8 stream", grazing_last_ray::<f32x8>(Strategy::Stream)),
        ("f32x16 packets", grazing_last_ray::<f32x16>(Strategy::Packets)),
        ("f32x16 stream", grazing_last_ray::<f32x16>(Strategy::Stream)),
        ("Pair<f32x16> stream", grazing_last_ray::<Pair<f32x16>>(Strategy::Stream)),
    ];
    for (how, rays) in runs {
        let (last, others) = rays.split_last().expect("rays");
        assert!(
            others.iter().all(|&(hit, t)| hit && (t - 4.0).abs() < 1e-3),
            "{how}: the rays at the centre hit: {others:?}"
        );
        assert!(!last.0, "{how}: the ray passing the rim half a threshold away hit at {}", last.1);
    }
}

/// Rays that meet a surface face-on with over-relaxation (the defaults' ω = 1.2) end on it: the
/// over-relaxed step lands (ω − 1)·d inside, where the distance falls linearly the overlap test
/// passes with equality, and the hit's refinement steps back onto the surface (it used to stop
/// 0.8 units inside a sphere seen from 4 units).
#[test]
fn a_surface_met_face_on_is_hit_on_it_not_inside() {
    fn depths<T: Real>(strategy: Strategy) -> Vec<f64> {
        let tree = simplify(&octomarch::sphere(1.0).expect("a sphere"));
        let (dist, single) = (compile::<T>(&tree), compile::<f32>(&tree));
        let s = MarchSettings { max_dist: 20.0, ..MarchSettings::default() };
        let params = MarchParams::<T>::new(&s, 1e-3);
        let mut b = RayBatch::<T>::default();
        b.start(0, &V3::<T>::splat(DVec3::NEG_Z), T::splat(0.0), T::splat(s.max_dist), T::LANE_BITS);
        let eye = DVec3::new(0.0, 0.0, 5.0);
        let marcher = TileMarcher { dist: &dist, single: Some(&single), origin: eye, params: &params, strategy };
        marcher.march(&mut b, T::LANES);
        (0..T::LANES).map(|r| if b.hit[r].into() > 0.5 { b.t[r].into() } else { f64::NAN }).collect()
    }
    let runs = [
        ("f32", depths::<f32>(Strategy::Packets)),
        ("f32x8 packets", depths::<f32x8>(Strategy::Packets)),
        ("f32x8 stream", depths::<f32x8>(Strategy::Stream)),
        ("Pair<f32x16> packets", depths::<Pair<f32x16>>(Strategy::Packets)),
    ];
    let eps = MarchSettings::default().epsilon * 1e-3 * 4.0;
    for (how, t) in runs {
        assert!(t.iter().all(|t| (t - 4.0).abs() <= eps), "{how}: hits at {t:?}, the surface at 4");
    }
}

/// A distance that dips close to zero without a surface is no hit, under a tight bound too: a
/// sphere minus one 3e-6 larger is empty, and its distance falls to 1.5e-6 where the two surfaces
/// nearly meet, below an eighth of the hit threshold. Rays through the middle of it and just
/// inside its rim all miss (they were hits "all but converged" before hits were crossings
/// everywhere: the random-scene fuzz target's twelfth finding).
#[test]
fn an_empty_difference_whose_distance_dips_near_zero_is_no_hit() {
    fn hits<T: Real>(strategy: Strategy) -> Vec<bool> {
        let outer = octomarch::sphere(1.0).expect("a sphere");
        let larger = octomarch::sphere(1.000003).expect("a sphere");
        let tree = simplify(&outer.difference(&larger));
        let (dist, single) = (compile::<T>(&tree), compile::<f32>(&tree));
        let s = MarchSettings { max_dist: 20.0, ..MarchSettings::default() };
        let params = MarchParams::<T>::new(&s, 1e-3);
        let eye = DVec3::new(0.0, 0.0, 5.0);
        let rays = 2 * T::LANES;
        let mut b = RayBatch::<T>::default();
        for base in (0..rays).step_by(T::LANES) {
            // From the centre out to just inside the rim, over 0.99 of the radius.
            let dir = V3::<T>::from_lanes(|i| {
                let x = 0.99 * ((base + i) as f64 / (rays - 1) as f64);
                (DVec3::new(x, 0.0, 0.0) - eye).normalize()
            });
            b.start(base, &dir, T::splat(0.0), T::splat(s.max_dist), T::LANE_BITS);
        }
        let marcher = TileMarcher { dist: &dist, single: Some(&single), origin: eye, params: &params, strategy };
        marcher.march(&mut b, rays);
        (0..rays).map(|r| b.hit[r].into() > 0.5).collect()
    }
    let runs = [
        ("f32", hits::<f32>(Strategy::Packets)),
        ("f32x8 packets", hits::<f32x8>(Strategy::Packets)),
        ("f32x8 stream", hits::<f32x8>(Strategy::Stream)),
        ("f32x16 stream", hits::<f32x16>(Strategy::Stream)),
        ("Pair<f32x16> packets", hits::<Pair<f32x16>>(Strategy::Packets)),
    ];
    for (how, hit) in runs {
        assert!(hit.iter().all(|&h| !h), "{how}: rays through an empty shape hit: {hit:?}");
    }
}
