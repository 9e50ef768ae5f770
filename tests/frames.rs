//! Whole frames: the SIMD backend against the scalar backend (the oracle) and against the f64
//! reference renderer, for all six of the article's parts at the times its embeds show.

mod common;

use common::{hit_mismatch, psnr};
use octomarch::{Backend, ColorOrder, Frame, Outputs, Prepared, RenderOptions, View, load_scene, render};

const PARTS: [(&str, f64); 6] =
    [("part1", 10.0), ("part2", 7.45), ("part3", 0.0), ("part4", 0.0), ("part5", 17.0), ("part6", 3.44)];

fn frame(scene: &str, t: f64, backend: Backend) -> Frame {
    let scene = load_scene(scene, t).expect("built-in scene loads");
    render(&scene, &RenderOptions::new(640, 360).with_backend(backend).with_outputs(Outputs::ALL))
}

#[test]
fn simd_frames_match_scalar_frames() {
    for (name, t) in PARTS {
        let (scalar, simd) = (frame(name, t, Backend::Scalar), frame(name, t, Backend::Simd));
        let (mismatch, db) = (hit_mismatch(&scalar, &simd), psnr(&scalar.rgba, &simd.rgba));
        eprintln!("{name}: hit mismatch {:.4} %, PSNR {db:.1} dB", mismatch * 100.0);
        assert!(mismatch <= 0.001, "{name}: hit masks differ on {:.3} % of pixels", mismatch * 100.0);
        assert!(db >= 45.0, "{name}: PSNR {db:.1} dB < 45");
        assert!(simd.stats.hits > 1000, "{name}: the shape should be in view");
        assert_eq!(simd.stats.nan_pixels, 0);
    }
}

#[test]
fn simd_frames_match_the_f64_renderer() {
    for (name, t) in PARTS {
        let scene = load_scene(name, t).unwrap();
        let opts = RenderOptions::new(640, 360).with_outputs(Outputs::ALL);
        let mut reference = Frame::new(640, 360);
        Prepared::<f64>::new(&scene).render_into(&opts, &mut reference);
        let simd = frame(name, t, Backend::Simd);
        let (mismatch, db) = (hit_mismatch(&reference, &simd), psnr(&reference.rgba, &simd.rgba));
        eprintln!("{name}: vs f64 hit mismatch {:.4} %, PSNR {db:.1} dB", mismatch * 100.0);
        assert!(mismatch <= 0.001 && db >= 45.0, "{name}: {:.3} % mismatch, {db:.1} dB", mismatch * 100.0);
    }
}

/// The article's pictures, checked by what they must show: Part 1 is pure red on black, the
/// sphere's silhouette has the radius the camera implies, and Part 6's nut is centred.
#[test]
fn article_pictures_have_the_right_geometry() {
    let p1 = frame("part1", 10.0, Backend::Simd);
    let colours: std::collections::BTreeSet<[u8; 4]> = p1.rgba.chunks(4).map(|c| [c[0], c[1], c[2], c[3]]).collect();
    assert_eq!(colours, [[0, 0, 0, 255], [255, 0, 0, 255]].into_iter().collect());
    // Unit sphere at distance 5 under the article's true 23.4° vertical FOV: the silhouette's
    // angular radius is asin(1/5), i.e. tan(asin(0.2)) / tan(11.7°) of the half height.
    let half = 180.0;
    let expect = (0.2f64.asin().tan() / (octomarch::article_fov_y().to_radians() / 2.0).tan()) * half;
    let row = 180 * 640;
    let hits = (0..640).filter(|&x| p1.is_hit(row + x)).count() as f64;
    assert!((hits / 2.0 - expect).abs() < 1.5, "silhouette radius {} px, expected {expect:.1}", hits / 2.0);
    let p6 = frame("part6", 3.44, Backend::Simd);
    let (mut sx, mut n) = (0.0, 0.0);
    for i in 0..p6.depth.len() {
        if p6.is_hit(i) {
            sx += (i % 640) as f64;
            n += 1.0;
        }
    }
    assert!((sx / n - 320.0).abs() < 20.0, "part6 centroid x = {}", sx / n);
}

/// An animated scene whose tree does not change (Part 4's lights move) is not recompiled, and the
/// updated renderer draws exactly what a fresh one does.
#[test]
fn moving_lights_do_not_recompile() {
    let (a, b) = (load_scene("part4", 0.0).unwrap(), load_scene("part4", 1.0).unwrap());
    let opts = RenderOptions::new(160, 90).with_outputs(Outputs::ALL);
    let mut p = Prepared::<octomarch::f32x8>::new(&a);
    assert!(!p.update(&b), "same tree: no recompile");
    let (mut updated, mut fresh) = (Frame::new(160, 90), Frame::new(160, 90));
    p.render_into(&opts, &mut updated);
    Prepared::<octomarch::f32x8>::new(&b).render_into(&opts, &mut fresh);
    assert_eq!(updated.rgba, fresh.rgba);
    let c = load_scene("part5", 1.0).unwrap();
    assert!(p.update(&c), "a different tree recompiles");
}

/// A scene turned as a whole (Part 6 turns about +Y) is compiled in its own axes, its rays turned
/// instead of its points: it renders what the same tree compiled in the world's axes renders —
/// colour (coloured by the world's normals), normals and depth — at the SIMD and the f64 lane
/// types. (The world's axes are forced by a second, unseen shape at the root: a union does not
/// turn.)
#[test]
fn a_scene_turned_as_a_whole_renders_as_in_the_worlds_axes() {
    let turned = load_scene("part6", 3.44).expect("built-in scene loads");
    let mut world = turned.clone();
    let unseen = octomarch::sphere(0.01).and_then(|s| s.translate(octomarch::dvec3(50.0, 50.0, 50.0)));
    world.sdf = turned.sdf.union(&unseen.expect("valid"));
    let opts = RenderOptions::new(320, 180).with_outputs(Outputs::ALL);
    for view in [View::Color, View::Normals] {
        let opts = opts.with_view(view);
        let (a, b) = (Prepared::<octomarch::f32x8>::new(&turned), Prepared::<octomarch::f32x8>::new(&world));
        assert_ne!(a.axes, octomarch::DMat3::IDENTITY, "Part 6 is compiled in its own axes");
        assert_eq!(b.axes, octomarch::DMat3::IDENTITY, "a union is compiled in the world's axes");
        let (mut fa, mut fb) = (Frame::new(320, 180), Frame::new(320, 180));
        a.render_into(&opts, &mut fa);
        b.render_into(&opts, &mut fb);
        let (mismatch, db) = (hit_mismatch(&fa, &fb), psnr(&fa.rgba, &fb.rgba));
        let depth = fa.depth.iter().zip(&fb.depth).filter(|(x, y)| x.is_finite() && y.is_finite());
        let worst = depth.map(|(x, y)| ((x - y) / y).abs()).fold(0.0, f32::max);
        eprintln!("{view:?}: hit mismatch {:.4} %, {db:.1} dB, depth within {worst:.1e}", mismatch * 100.0);
        assert!(fa.stats.hits > 1000, "the nut should be in view");
        assert!(mismatch <= 0.001 && db >= 45.0, "{view:?}: {:.3} % mismatch, {db:.1} dB", mismatch * 100.0);
        assert!(worst < 1e-3, "{view:?}: depths differ by {worst:.1e}");
        let (mut ra, mut rb) = (Frame::new(320, 180), Frame::new(320, 180));
        Prepared::<f64>::new(&turned).render_into(&opts, &mut ra);
        Prepared::<f64>::new(&world).render_into(&opts, &mut rb);
        let db = psnr(&ra.rgba, &rb.rgba);
        assert!(hit_mismatch(&ra, &rb) <= 0.001 && db >= 60.0, "{view:?} in f64: {db:.1} dB");
    }
}

/// The two ways of marching a tile — packet by packet, and the ray stream that refills lanes as
/// rays stop — give the same picture on every built-in scene, at a size whose last band, tile and
/// packets are partial: a ray's arithmetic does not depend on the lane or neighbours it had.
#[test]
fn ray_stream_matches_packet_marching() {
    let (w, h) = (173, 61);
    let opts = RenderOptions::new(w, h).with_outputs(Outputs::ALL);
    for &(name, _, _) in octomarch::BUILTIN_SCENES {
        let scene = load_scene(name, 1.3).expect("built-in scene loads");
        let mut p = Prepared::<octomarch::f32x8>::new(&scene);
        let (mut streamed, mut packets) = (Frame::new(w, h), Frame::new(w, h));
        p.stream = true;
        p.render_into(&opts, &mut streamed);
        p.stream = false;
        p.render_into(&opts, &mut packets);
        let (mismatch, db) = (hit_mismatch(&packets, &streamed), psnr(&packets.rgba, &streamed.rgba));
        eprintln!("{name}: stream vs packets: hit mismatch {:.4} %, PSNR {db:.1} dB", mismatch * 100.0);
        assert_eq!(streamed.stats.rays, packets.stats.rays, "{name}: rays");
        // The rays handed to the f32 closure at the end of a march differ between the two (which
        // rays, and from which safe point), and the f32 closure and `wide` round some operations
        // differently, so a distance may differ in its last bits. Where that flips a hit probe
        // (inside or not, see `octomarch::PROBE`) the ray stops a fraction of ε further on or
        // passes a rim: measured here, one pixel of stress/union400 (49.4 dB), every other scene
        // 75 dB or more with equal hit masks.
        assert!(mismatch <= 0.0005 && db >= 45.0, "{name}: {:.3} % mismatch, {db:.1} dB", mismatch * 100.0);
        // A stream waits for a few idle lanes before refilling them (`MarchParams::refill_wait`,
        // four for trees this small): on a frame of a few short rays (stress/tiny_far_sphere) that
        // filled 7 % more slots than packets (3 % while culling kept more rays live), everywhere
        // else 3-49 % fewer.
        let slots = streamed.stats.lane_slots as f64 / packets.stats.lane_slots as f64;
        assert!(slots <= 1.1, "{name}: the stream fills {slots:.3} times the lanes packets fill");
    }
}

/// Culling and per-tile pruning (a tile's rays and cones clipped to its pruned tree's bounds
/// included) change no pixel that matters: every built-in scene rendered with and without them
/// gives the same hit mask and the same picture (to rounding), at a size whose
/// last band, tile and block are partial, and from a camera moved off the one compiled for.
#[test]
fn culling_and_pruning_change_nothing() {
    let (w, h) = (173, 61);
    let opts = RenderOptions::new(w, h).with_outputs(Outputs::ALL);
    for &(name, _, _) in octomarch::BUILTIN_SCENES {
        let scene = load_scene(name, 1.3).expect("built-in scene loads");
        let mut moved = scene.clone();
        moved.camera.eye += octomarch::dvec3(0.3, -0.2, 0.1);
        for (how, s) in [("own camera", &scene), ("moved camera", &moved)] {
            let mut p = Prepared::<octomarch::f32x8>::new(&scene);
            p.update(s);
            let (mut culled, mut full) = (Frame::new(w, h), Frame::new(w, h));
            p.render_into(&opts, &mut culled);
            p.cull = false;
            p.render_into(&opts, &mut full);
            let (mismatch, db) = (hit_mismatch(&full, &culled), psnr(&full.rgba, &culled.rgba));
            eprintln!(
                "{name} ({how}): culled {} of {} pixels, {:.2} nodes a step against {:.2}; mismatch {:.4} %, {db:.1} dB",
                culled.stats.culled,
                w * h,
                culled.stats.nodes_per_step(),
                full.stats.nodes_per_step(),
                mismatch * 100.0
            );
            assert_eq!(culled.stats.rays, full.stats.rays, "{name}: every pixel counted");
            assert_eq!(culled.stats.hits, full.stats.hits, "{name} ({how}): hits");
            assert!(mismatch == 0.0 && db >= 60.0, "{name} ({how}): {:.3} % mismatch, {db:.1} dB", mismatch * 100.0);
            assert!(culled.stats.node_evals <= full.stats.node_evals, "{name}: pruning evaluates more nodes");
        }
    }
}

/// Depth and step buffers are written only when asked for, and the colour is the same either way.
#[test]
fn depth_and_steps_only_on_demand() {
    let scene = load_scene("part6", 3.44).unwrap();
    let colour = render(&scene, &RenderOptions::new(96, 54));
    let all = render(&scene, &RenderOptions::new(96, 54).with_outputs(Outputs::ALL));
    assert!(colour.depth.is_empty() && colour.steps.is_empty());
    assert_eq!((all.depth.len(), all.steps.len()), (96 * 54, 96 * 54));
    assert_eq!(colour.rgba, all.rgba);
    assert_eq!(all.depth.iter().filter(|d| d.is_finite()).count() as u64, all.stats.hits);
}

/// A frame asked for in BGRA (a window's order) is the RGBA frame with red and blue swapped, on
/// every CPU backend and view, culled background blocks and the fog's colour included; its PNG
/// is the RGBA frame's, and comparisons read its channels in its own order.
#[test]
fn bgra_frames_are_rgba_frames_with_red_and_blue_swapped() {
    let fogged = "scene(sphere(1.0).material(phong(0.2, vec3(0.9, 0.3, 0.1), 0.5, 8.0)))
        .camera(vec3(0, 0, 6), vec3(0, 0, 0), 60.0).fog(vec3(0.2, 0.4, 0.9), 0.1)";
    let scenes = [
        load_scene("part6", 3.44).unwrap(),
        octomarch::run_script(fogged, "fog.rhai", 0.0, Default::default()).unwrap(),
    ];
    for scene in &scenes {
        for backend in [Backend::Simd, Backend::Scalar, Backend::Reference] {
            for view in [View::Color, View::Normals, View::Depth, View::Steps, View::Shadows] {
                let opts = RenderOptions::new(96, 54).with_backend(backend).with_view(view).with_outputs(Outputs::ALL);
                let rgba = render(scene, &opts);
                let mut bgra = render(scene, &opts.with_order(ColorOrder::Bgra));
                assert_eq!((rgba.order, bgra.order), (ColorOrder::Rgba, ColorOrder::Bgra));
                let swapped: Vec<u8> = rgba.rgba.chunks_exact(4).flat_map(|p| [p[2], p[1], p[0], p[3]]).collect();
                assert!(bgra.rgba == swapped, "{backend} {view:?}: the BGRA frame is not the RGBA one swapped");
                // Grey views of a black background cannot tell the orders apart; the others can.
                let coloured = !matches!(view, View::Depth | View::Shadows);
                assert!(!coloured || rgba.rgba.chunks_exact(4).any(|p| p[0] != p[2]), "{view:?}: not coloured");
                assert_eq!(octomarch::compare(&bgra, &rgba).psnr_db, f64::INFINITY, "{backend} {view:?}");
                let (mut a, mut b) = (std::io::Cursor::new(Vec::new()), std::io::Cursor::new(Vec::new()));
                rgba.write_png(&mut a).unwrap();
                bgra.write_png(&mut b).unwrap();
                assert!(a.get_ref() == b.get_ref(), "{backend} {view:?}: PNGs differ");
                bgra.reorder(ColorOrder::Rgba);
                assert!(bgra.rgba == rgba.rgba && bgra.order == ColorOrder::Rgba);
            }
        }
    }
}

/// A chain of smooth blends as deep as a script may build (each level a closure frame holding a
/// few packets) compiles and renders on every backend without overflowing a worker's stack, and
/// the SIMD frame agrees with the scalar one.
#[test]
fn the_deepest_scripted_tree_renders() {
    use octomarch::{Camera, DVec3, Scene, sphere};
    let mut s = sphere(0.3).expect("valid");
    for i in 1..990 {
        let ball = sphere(0.3).expect("valid").translate(DVec3::new(0.01 * i as f64, 0.05 * (i % 7) as f64, 0.0));
        s = s.smooth_union(&ball.expect("valid"), 0.2).expect("valid");
    }
    assert!(s.depth() >= 990);
    let mut scene = Scene::new(s);
    scene.camera = Camera::look_at(DVec3::new(5.0, 1.0, 12.0), DVec3::new(5.0, 0.15, 0.0), 60.0);
    let opts = RenderOptions::new(96, 54).with_outputs(Outputs::ALL);
    let simd = render(&scene, &opts);
    let scalar = render(&scene, &opts.with_backend(Backend::Scalar));
    assert!(simd.stats.hits > 100, "the chain is in view: {} hits", simd.stats.hits);
    assert!(hit_mismatch(&simd, &scalar) <= 0.001);
}

/// Fog: rays that miss show the fog's colour, far surfaces come nearer to it than near ones, and
/// the scalar and f64 renderers fog the same way.
#[test]
fn fog_fades_far_surfaces_into_its_colour() {
    let src = "scene(plane(vec3(0, 1, 0), 0.0).material(phong(0.2, vec3(0.6, 0.6, 0.55), 0.2, 8.0)))
        .camera(vec3(0, 1.2, 4), vec3(0, 0.4, 0), 50.0).light(vec3(3, 5, 4), 0.8)
        .march(#{ max_dist: 40.0 })";
    let fogged = format!("{src}.fog(vec3(0.7, 0.75, 0.8), 0.15)");
    let s = octomarch::run_script(&fogged, "fog.rhai", 0.0, Default::default()).expect("fog script");
    assert!(s.lighting.fog.is_some());
    let opts = RenderOptions::new(96, 54).with_outputs(Outputs::ALL);
    let (with, without) = (render(&s, &opts), {
        let plain = octomarch::run_script(src, "plain.rhai", 0.0, Default::default()).expect("script");
        render(&plain, &opts)
    });
    let fog = [179u8, 191, 204];
    let px = |f: &Frame, x: usize, y: usize| {
        let i = 4 * (y * 96 + x);
        [f.rgba[i], f.rgba[i + 1], f.rgba[i + 2]]
    };
    assert_eq!(px(&with, 48, 0), fog, "a miss shows the fog colour");
    let off = |c: [u8; 3]| c.iter().zip(fog).map(|(&a, b)| (a as i32 - b as i32).abs()).sum::<i32>();
    // Rows just below the horizon are far, the bottom row near.
    let (far, near) = ((0..54).find(|&y| with.is_hit(y * 96 + 48)).expect("the floor is seen"), 53);
    assert!(off(px(&with, 48, far)) < off(px(&with, 48, near)), "the far floor is not nearer the fog colour");
    assert!(off(px(&with, 48, near)) < off(px(&without, 48, near)), "fog left the near floor unchanged");
    // The reference applies the same fog.
    let reference = octomarch::render_reference(&s, &opts);
    assert!(psnr(&with.rgba, &reference.rgba) > 45.0);
    // Density 0 is no fog; a negative one is an error.
    let none = octomarch::run_script(&format!("{src}.fog(0.5, 0)"), "f.rhai", 0.0, Default::default()).expect("script");
    assert!(none.lighting.fog.is_none());
    assert!(octomarch::run_script(&format!("{src}.fog(0.5, -1)"), "f.rhai", 0.0, Default::default()).is_err());
}
