//! The scene language: every vocabulary item, and the errors of bad scripts.

use octomarch::{
    DVec3, EpsilonMode, Material, NormalMode, Scene, ScriptLimits, V3, compile, dvec3, run_script, simplify,
};

fn scene(src: &str) -> Scene {
    run_script(src, "test.rhai", 0.0, ScriptLimits::default()).unwrap_or_else(|e| panic!("{src}: {e}"))
}

fn dist(src: &str, p: DVec3) -> f64 {
    let s = scene(src);
    compile::<f64>(&simplify(&s.sdf))(&V3::new(p.x, p.y, p.z))
}

fn err(src: &str) -> String {
    run_script(src, "bad.rhai", 0.0, ScriptLimits::default()).map(|_| ()).expect_err(src).to_string()
}

fn close(a: f64, b: f64) {
    assert!((a - b).abs() < 1e-9, "{a} != {b}");
}

#[test]
fn primitives() {
    let o = DVec3::ZERO;
    close(dist("sphere(2)", o), -2.0);
    close(dist("box(1, 2, 3)", dvec3(0.0, 3.0, 0.0)), 1.0);
    close(dist("box(vec3(1, 2, 3))", dvec3(0.0, 0.0, 4.0)), 1.0);
    close(dist("cube(1.5)", dvec3(2.5, 0.0, 0.0)), 1.0);
    close(dist("round_box(vec3(1, 1, 1), 0.25)", dvec3(2.0, 0.0, 0.0)), 1.0);
    close(dist("cylinder(0.5, 2)", dvec3(0.0, 3.0, 0.0)), 1.0);
    close(dist("capsule(vec3(0, 0, 0), vec3(0, 2, 0), 0.5)", dvec3(0.0, 4.0, 0.0)), 1.5);
    close(dist("torus(2, 0.5)", dvec3(2.0, 1.5, 0.0)), 1.0);
    close(dist("plane(vec3(0, 1, 0), -1)", o), 1.0);
    close(dist("octahedron(1)", dvec3(2.0, 0.0, 0.0)), 1.0);
    close(dist("ellipsoid(vec3(1, 2, 3))", dvec3(2.0, 0.0, 0.0)), 1.0);
    close(dist("cone(0.5, 1)", dvec3(0.0, 2.0, 0.0)), 1.0);
}

#[test]
fn csg_functions_methods_and_operators_agree() {
    let p = dvec3(0.5, 0.2, 0.1);
    let a = "sphere(1)";
    let b = "box(0.6, 0.6, 0.6).translate(0.8, 0, 0)";
    for (f, m, op) in [("union", "union", "|"), ("intersect", "intersect", "&"), ("difference", "difference", "-")] {
        let v = dist(&format!("{f}({a}, {b})"), p);
        close(dist(&format!("{a}.{m}({b})"), p), v);
        close(dist(&format!("{a} {op} {b}"), p), v);
    }
    for f in ["smooth_union", "smooth_intersect", "smooth_difference"] {
        close(dist(&format!("{f}({a}, {b}, 0.3)"), p), dist(&format!("{a}.{f}({b}, 0.3)"), p));
    }
    assert!(dist("smooth_union(sphere(1), sphere(1).translate(1.5, 0, 0), 0.5)", dvec3(0.75, 0.66, 0.0)) < 0.0);
}

#[test]
fn transforms_and_domain_operations() {
    close(dist("sphere(1).translate(3, 0, 0)", dvec3(3.0, 0.0, 0.0)), -1.0);
    close(dist("sphere(1).translate(vec3(0, 3, 0))", dvec3(0.0, 3.0, 0.0)), -1.0);
    // rotate_y(a) turns the shape by a about +Y (glam's from_rotation_y): +X goes to −Z.
    let bar = "box(2, 0.1, 0.1)";
    close(dist(&format!("{bar}.rotate_y(PI / 2)"), dvec3(0.0, 0.0, -1.9)), -0.1);
    close(dist(&format!("{bar}.rotate_z(PI / 2)"), dvec3(0.0, 1.9, 0.0)), -0.1);
    close(dist("box(0.1, 2, 0.1).rotate_x(PI / 2)", dvec3(0.0, 0.0, 1.9)), -0.1);
    close(dist(&format!("{bar}.rotate(vec3(0, 1, 0), PI / 2)"), dvec3(0.0, 0.0, -1.9)), -0.1);
    close(dist("sphere(1).scale(2)", dvec3(3.0, 0.0, 0.0)), 1.0);
    assert!(dist("sphere(1).scale(2, 1, 1)", dvec3(1.9, 0.0, 0.0)) < 0.0);
    assert!(dist("sphere(1).scale(vec3(2, 1, 1))", dvec3(0.0, 1.1, 0.0)) > 0.0);
    close(dist("sphere(0.2).repeat(1, 0, 0)", dvec3(3.0, 0.0, 0.0)), -0.2);
    close(dist("sphere(0.2).repeat(vec3(1, 1, 1))", dvec3(-2.0, 5.0, 1.0)), -0.2);
    close(dist("sphere(0.2).repeat(2)", dvec3(4.0, 2.0, -2.0)), -0.2);
    close(dist("sphere(0.5).translate(1, 0, 0).mirror_x()", dvec3(-1.0, 0.0, 0.0)), -0.5);
    close(dist("sphere(1).round(0.5)", DVec3::ZERO), -1.5);
    close(dist("sphere(1).shell(0.1)", DVec3::ZERO), 0.9);
    close(dist("box(1, 1, 1).twist(0.0)", dvec3(2.0, 0.0, 0.0)), 1.0);
    assert!(dist("box(0.5, 2, 0.1).twist(1)", dvec3(0.0, 1.5, 0.0)) < 0.0);
    assert!(dist("box(2, 0.1, 0.5).bend(0.5)", dvec3(0.0, 0.0, 0.0)) < 0.0);
}

#[test]
fn materials_and_scene_settings() {
    let s = scene(
        r#"scene(sphere(1).material(unlit(vec3(1, 0, 0))) | cube(0.5).material(phong(0.1, vec3(0.5, 0.5, 0.5), 1, 8)))
            .camera(vec3(0, 0, 5), vec3(0, 0, 0), 40)
            .camera(vec3(0, 1, 5), vec3(0, 0, 0), vec3(0, 1, 0), 30)
            .ambient(0.25).light(vec3(1, 2, 3), 0.5).light(vec3(-1, 2, 3), vec3(0.1, 0.2, 0.3))
            .background(vec3(0.1, 0.2, 0.3)).shadows(8).ao(0.5).material(normal_phong(vec3(1, 1, 1), 10))
            .march(#{ max_steps: 100, epsilon: 0.5, epsilon_mode: "pixel", min_dist: 0.1, max_dist: 50,
                      omega: 1.2, normals: "tetra", normal_epsilon: 0.001 })"#,
    );
    assert_eq!(s.camera.eye, dvec3(0.0, 1.0, 5.0));
    assert_eq!(s.camera.fov_y, 30.0);
    assert_eq!(s.lighting.ambient, DVec3::splat(0.25));
    assert_eq!(s.lighting.lights.len(), 2, "explicit lights replace the defaults");
    assert_eq!(s.lighting.lights[1].intensity, dvec3(0.1, 0.2, 0.3));
    assert_eq!(s.background, dvec3(0.1, 0.2, 0.3));
    assert_eq!((s.lighting.shadows, s.lighting.ao), (Some(8.0), Some(0.5)));
    assert_eq!(s.default_material, Material::NormalPhong { ks: DVec3::ONE, shininess: 10.0 });
    let m = s.march;
    assert_eq!((m.max_steps, m.epsilon, m.epsilon_mode), (100, 0.5, EpsilonMode::Pixel));
    assert_eq!(
        (m.min_dist, m.max_dist, m.omega, s.normals.mode, s.normals.epsilon),
        (0.1, 50.0, 1.2, NormalMode::Tetra, 0.001)
    );
}

#[test]
fn time_pi_and_bare_sdf_results() {
    let s = run_script("sphere(1).translate(t, 0, 0)", "t.rhai", 2.5, ScriptLimits::default()).unwrap();
    let f = compile::<f64>(&s.sdf);
    assert!((f(&V3::new(2.5, 0.0, 0.0)) + 1.0).abs() < 1e-12);
    assert!((dist("sphere(PI)", DVec3::ZERO) + std::f64::consts::PI).abs() < 1e-12);
    // A bare Sdf gets the default camera, which frames it.
    let bare = scene("cube(1)");
    assert!((bare.camera.target - DVec3::ZERO).length() < 1e-9 && bare.camera.eye.length() > 2.0);
    // Loops and functions work (a 400-node union built in a loop).
    let many = scene("let u = sphere(0.1); for i in 0..400 { u = u | sphere(0.1).translate(i * 0.3, 0, 0); } u");
    assert_eq!(simplify(&many.sdf).children().len(), 401);
}

#[test]
fn bad_scripts_give_located_one_line_errors() {
    for (src, want) in [
        ("sphere(-1.0)", "bad.rhai:1:1: sphere: radius must be a positive finite number, got -1.0"),
        ("sphere(0.0/0.0)", "bad.rhai:1:1: sphere: radius must be"),
        (
            "let a = 1;\nsphere(1.0).scale(0.0)",
            "bad.rhai:2:13: scale: factor must be a positive finite number, got 0.0",
        ),
        ("sphere(1.0", "bad.rhai:1:"),
        ("loop { }", "operation limit"),
        ("fn f(x) { f(x + 1) } f(0)", "bad.rhai:1:"),
        ("42", "must end with a Scene or an Sdf"),
        ("sphere(\"big\")", "sphere: expected a number"),
        ("scene(sphere(1)).march(#{ foo: 1 })", "unknown setting 'foo'"),
        ("scene(sphere(1)).march(#{ omega: 3 })", "march: omega must be"),
        ("scene(sphere(1)).camera(vec3(0,0,0), vec3(0,0,0), 40)", "eye and target must differ"),
        ("let a = sphere(1); for i in 0..30 { a = a | a; } a", "scene too large"),
        ("cube(1).repeat(1, 0, 0)", "repeat: period.x must be"),
        ("box(1, 2)", "bad.rhai:1:1:"),
        ("##\n\u{f6}", "bad.rhai:1:1: Unexpected '\\n'"),
    ] {
        let e = err(src);
        assert!(e.contains(want), "{src:?}: got {e:?}, wanted {want:?}");
        assert!(!e.contains('\n'), "{src:?}: error is not one line: {e:?}");
    }
}

#[test]
fn unions_and_intersections_of_arrays() {
    let p = dvec3(3.0, 0.0, 0.0);
    let chained = "sphere(1) | sphere(0.5).translate(3, 0, 0) | box(1, 1, 1).translate(-3, 0, 0)";
    let arrayed = "union([sphere(1), sphere(0.5).translate(3, 0, 0), box(1, 1, 1).translate(-3, 0, 0)])";
    close(dist(arrayed, p), dist(chained, p));
    close(dist("intersect([sphere(2), box(1, 1, 1), cube(1.5)])", p), dist("sphere(2) & box(1, 1, 1) & cube(1.5)", p));
    // One flat node, whatever the number of shapes: the depth does not grow with the loop.
    let s = scene("let a = []; for i in 0..2000 { a.push(sphere(0.1).translate(i, 0, 0)); } union(a)");
    assert!(s.sdf.depth() <= 3, "depth {}", s.sdf.depth());
    // Smooth blends of arrays reduce pairwise: depth log₂ n.
    let s = scene("let a = []; for i in 0..1024 { a.push(sphere(0.6).translate(i, 0, 0)); } smooth_union(a, 0.2)");
    assert!(s.sdf.depth() <= 13, "depth {}", s.sdf.depth());
    let q = dvec3(0.75, 0.8, 0.0);
    let two = "[sphere(1), sphere(1).translate(1.5, 0, 0)]";
    close(
        dist(&format!("smooth_union({two}, 0.5)"), q),
        dist("sphere(1).smooth_union(sphere(1).translate(1.5, 0, 0), 0.5)", q),
    );
    assert!(dist(&format!("smooth_union({two}, 0.5)"), q) < 0.0 && dist(&format!("union({two})"), q) > 0.0);
    assert!(dist("smooth_intersect([sphere(1), sphere(1).translate(1.5, 0, 0)], 0.5)", dvec3(0.75, 0.0, 0.0)) < 0.0);
    // Bad arrays: one located line each.
    for (src, says) in [
        ("union([])", "non-empty array"),
        ("union([sphere(1), 3])", "element 1 of the array is i64"),
        ("intersect([sphere(1), \"x\"])", "element 1"),
        ("smooth_union([], 0.1)", "non-empty array"),
        ("smooth_union([sphere(1), sphere(2)], -1)", "smooth_union"),
    ] {
        let e = err(src);
        assert!(e.contains(says), "{src}: {e}");
        assert!(!e.contains('\n'), "{src}: more than one line: {e}");
    }
}

/// A hundred thousand spheres built in a loop: one union, marched through its bounding-volume
/// hierarchy (and not pruned per tile: the tree is far past the size where that pays).
#[test]
fn a_hundred_thousand_spheres_built_in_a_loop_render() {
    let src = "let a = [];
        for i in 0..100000 { a.push(sphere(0.02).translate((i % 400) * 0.05 - 10.0, 0.0, (i / 400) * 0.05 - 6.25)); }
        scene(union(a)).camera(vec3(0.0, 4.0, 9.0), vec3(0.0, 0.0, 0.0), 45.0)";
    let s = scene(src);
    assert_eq!(s.sdf.node_count(), 200_001);
    let frame = octomarch::render(&s, &octomarch::RenderOptions::new(96, 54));
    let hits = frame.stats.hits as f64 / (96.0 * 54.0);
    assert!(hits > 0.2 && hits < 0.9, "hit fraction {hits}");
    assert_eq!(frame.stats.nan_pixels, 0);
}

/// Chains built with `s = s | x` (and `&`) in a loop are flattened as they grow: 20 000
/// operands stay far within the depth limit (the issue's 1 500 once failed with "scene too
/// deep") and render the same picture as `union(array)` of the same spheres.
#[test]
fn loop_built_chains_of_unions_and_intersections_stay_shallow() {
    let spheres = "sphere(0.04).translate((i % 200) * 0.1 - 10.0, 0.0, (i / 200) * 0.1 - 5.0)";
    let chain = scene(&format!(
        "let s = sphere(0.04); for i in 1..20000 {{ s = s | {spheres}; }}
         scene(s).camera(vec3(0.0, 4.0, 9.0), vec3(0.0, 0.0, 0.0), 45.0)"
    ));
    let array = scene(&format!(
        "let a = [sphere(0.04)]; for i in 1..20000 {{ a.push({spheres}); }}
         scene(union(a)).camera(vec3(0.0, 4.0, 9.0), vec3(0.0, 0.0, 0.0), 45.0)"
    ));
    assert!(chain.sdf.depth() <= 131, "a chain of 20 000 unions is {} deep", chain.sdf.depth());
    let flat = |s: &octomarch::Scene| octomarch::simplify(&s.sdf).node_count();
    assert_eq!(flat(&chain), flat(&array));
    let opts = octomarch::RenderOptions::new(64, 36);
    assert_eq!(octomarch::render(&chain, &opts).rgba, octomarch::render(&array, &opts).rgba);
    // Intersections too: 5 000 half-spaces that all contain the origin.
    let cut = scene(
        "let s = sphere(2.0); for i in 0..5000 { s = s & plane(vec3(0.0, 1.0, 0.0), 1.0 + i * 1e-4); }
         scene(s)",
    );
    assert!(cut.sdf.depth() <= 131, "a chain of 5 000 intersections is {} deep", cut.sdf.depth());
}

/// The language reference lists every word the engine registers, each with all its forms, and
/// lists nothing the engine lacks; the README links to it.
#[test]
fn the_language_reference_matches_the_engine() {
    use octomarch::{WORDS, registered_words};
    let doc =
        std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/docs/scene-language.md")).expect("reference");
    // Property getters are registered as `get$x`.
    let registered: Vec<String> =
        registered_words().into_iter().map(|n| n.trim_start_matches("get$").to_string()).collect();
    for name in &registered {
        assert!(WORDS.iter().any(|w| w.name == name), "`{name}` is registered but not in the vocabulary");
    }
    for w in WORDS {
        assert!(registered.iter().any(|n| n == w.name), "`{}` is in the vocabulary but not registered", w.name);
        for form in w.forms {
            let in_table = format!("`{}`", form.replace('|', "\\|"));
            assert!(
                doc.contains(&in_table) || doc.contains(&format!("`{form}`")),
                "docs/scene-language.md lacks {in_table}"
            );
        }
    }
    let readme = std::fs::read_to_string(concat!(env!("CARGO_MANIFEST_DIR"), "/README.md")).expect("README");
    assert!(readme.contains("docs/scene-language.md"), "the README does not link the language reference");
}
