//! The command line: JSON fields other tools read, exit codes, and that bad input writes nothing.

mod common;

use common::ScratchDir;
use std::process::{Command, Output};

fn octomarch(args: &[&str], dir: &std::path::Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_octomarch")).args(args).current_dir(dir).output().expect("binary runs")
}

fn tempdir(name: &str) -> ScratchDir {
    ScratchDir::new(&format!("cli-{name}"))
}

fn json(out: &Output) -> serde_json::Value {
    let text = String::from_utf8_lossy(&out.stdout);
    assert_eq!(text.trim().lines().count(), 1, "exactly one JSON line on stdout: {text}");
    serde_json::from_str(text.trim()).unwrap_or_else(|e| panic!("bad JSON {text}: {e}"))
}

#[test]
fn render_json_has_the_documented_fields() {
    let d = tempdir("render");
    let out = octomarch(&["render", "part6", "--time", "3.44", "--size", "160x90", "-o", "p6.png", "--json"], &d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out);
    for f in [
        "width",
        "height",
        "time",
        "backend",
        "threads",
        "ms",
        "rays",
        "hits",
        "steps",
        "steps_per_ray",
        "sdf_evals",
        "lane_utilization",
        "nan_pixels",
        "output",
    ] {
        assert!(v.get(f).is_some(), "render --json lacks {f}: {v}");
    }
    assert_eq!(v["rays"], 160 * 90);
    assert_eq!(v["nan_pixels"], 0);
    assert!(v["hits"].as_u64().unwrap() > 100);
    let img = image::open(d.join("p6.png")).unwrap();
    assert_eq!((img.width(), img.height()), (160, 90));
    for view in ["depth", "steps", "normals"] {
        let out = octomarch(
            &["render", "part3", "--size", "64x36", "--view", view, "--backend", "scalar", "-o", "v.png"],
            &d,
        );
        assert!(out.status.success(), "--view {view}");
    }
}

#[test]
fn bench_json_reports_backends_and_ratios() {
    let d = tempdir("bench");
    let out = octomarch(&["bench", "part4", "--size", "96x54", "--frames", "2", "--json"], &d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out);
    for f in ["width", "height", "frames", "results", "simd_speedup", "thread_scaling", "frame_vs_fill"] {
        assert!(v[f].is_number() || v[f].is_array(), "bench --json lacks {f}: {v}");
    }
    let results = v["results"].as_array().unwrap();
    let names: Vec<&str> = results.iter().map(|r| r["backend"].as_str().unwrap()).collect();
    // The GPU row is there when an adapter is (CI installs lavapipe), skipped with a notice if not.
    let cpu: Vec<&str> = names.iter().copied().filter(|&n| n != "gpu").collect();
    assert_eq!(cpu, ["scalar", "simd", "simd", "fill"]);
    if let Some(g) = results.iter().find(|r| r["backend"] == "gpu") {
        for f in ["ms_median", "ms_median_without_readback", "adapter"] {
            assert!(g.get(f).is_some_and(|v| !v.is_null()), "the GPU row lacks {f}: {g}");
        }
        assert!(v["gpu_vs_simd"].as_f64().is_some_and(|r| r > 0.0), "{v}");
        assert!(v["gpu_adapter"].is_string(), "{v}");
    } else {
        assert!(String::from_utf8_lossy(&out.stderr).contains("GPU skipped"), "the skip is said");
    }
    for r in results {
        for f in ["backend", "threads", "ms_median", "ms_min", "ms_max"] {
            assert!(r.get(f).is_some(), "bench result lacks {f}");
        }
    }
    // Every renderer reports where its time went, phase by phase, and what it evaluated.
    for r in &results[..3] {
        let p = &r["profile"];
        for phase in ["setup", "cone", "march", "normals", "shading", "stores"] {
            assert!(p["phases_ms"][phase].as_f64().is_some_and(|ms| ms >= 0.0), "no {phase} time: {p}");
        }
        assert!(p["evals_per_pixel"].as_f64().is_some_and(|e| e > 0.0), "{p}");
        assert!(p["nodes_per_step"].as_f64().is_some_and(|n| n > 0.0), "{p}");
    }
}

#[test]
fn render_backend_reference_draws_the_ground_truth() {
    let d = tempdir("reference");
    let fast = octomarch(&["render", "part4", "--size", "64x36", "-o", "fast.png"], &d);
    let truth =
        octomarch(&["render", "part4", "--size", "64x36", "--backend", "reference", "-o", "ref.png", "--json"], &d);
    assert!(fast.status.success() && truth.status.success(), "{}", String::from_utf8_lossy(&truth.stderr));
    assert_eq!(json(&truth)["backend"], "reference");
    let (a, b) = (std::fs::read(d.join("fast.png")).unwrap(), std::fs::read(d.join("ref.png")).unwrap());
    assert!(!a.is_empty() && !b.is_empty());
    let bad = octomarch(&["render", "part4", "--backend", "exact"], &d);
    assert_eq!(bad.status.code(), Some(2));
    assert!(String::from_utf8_lossy(&bad.stderr).contains("scalar, simd, gpu or reference"));
}

#[test]
fn bench_takes_a_list_of_backends() {
    let d = tempdir("bench_list");
    let out = octomarch(&["bench", "part1", "--size", "32x18", "--frames", "1", "--backends", "simd", "--json"], &d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out);
    assert_eq!(v["results"].as_array().unwrap().len(), 1);
    assert!(v["simd_speedup"].is_null(), "no scalar run, no ratio: {v}");
    let bad = octomarch(&["bench", "part1", "--backends", "gpu,cuda"], &d);
    assert_eq!(bad.status.code(), Some(2));
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(err.contains("--backends") && err.lines().count() == 1, "{err}");
}

/// The Vulkan loader with no driver to load: what a machine without a GPU driver looks like.
fn without_gpu(args: &[&str], dir: &std::path::Path) -> Output {
    Command::new(env!("CARGO_BIN_EXE_octomarch"))
        .args(args)
        .current_dir(dir)
        .env("VK_ICD_FILENAMES", "/nonexistent/icd.json")
        .env("VK_DRIVER_FILES", "/nonexistent/icd.json")
        .output()
        .expect("binary runs")
}

#[test]
fn gpu_without_an_adapter_is_one_line_and_exit_2() {
    let d = tempdir("no_gpu");
    for args in [
        &["render", "part4", "--size", "32x18", "--backend", "gpu", "-o", "gpu.png"][..],
        &["bench", "part4", "--size", "32x18", "--frames", "1", "--backends", "simd,gpu"][..],
    ] {
        let out = without_gpu(args, &d);
        assert_eq!(out.status.code(), Some(2), "{args:?}");
        let err = String::from_utf8_lossy(&out.stderr);
        let last = err.lines().last().unwrap_or("");
        assert!(last.contains("no GPU adapter") && last.contains("mesa-vulkan-drivers"), "{args:?}: {err}");
    }
    assert!(!d.join("gpu.png").exists(), "nothing written");
    // Unasked, the GPU row is skipped with a notice and the rest is timed.
    let out = without_gpu(&["bench", "part4", "--size", "32x18", "--frames", "1", "--json"], &d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    assert!(String::from_utf8_lossy(&out.stderr).contains("GPU skipped"));
    assert!(json(&out)["gpu_ms"].is_null());
}

#[test]
fn render_backend_gpu_draws_the_scene_where_an_adapter_exists() {
    let d = tempdir("gpu");
    let out = octomarch(&["render", "part4", "--size", "64x36", "--backend", "gpu", "-o", "gpu.png", "--json"], &d);
    if out.status.code() == Some(2) {
        eprintln!("skipped: {}", String::from_utf8_lossy(&out.stderr).lines().last().unwrap_or(""));
        return;
    }
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out);
    assert_eq!(v["backend"], "gpu");
    assert!(v["hits"].as_u64().is_some_and(|h| h > 100), "{v}");
    assert!(std::fs::metadata(d.join("gpu.png")).is_ok_and(|m| m.len() > 0));
}

#[test]
fn export_writes_shadertoy_glsl_and_wgsl() {
    let d = tempdir("export");
    let out = octomarch(&["export", "part5", "--glsl", "--time", "1.5", "-o", "part5.glsl"], &d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let glsl = std::fs::read_to_string(d.join("part5.glsl")).unwrap();
    assert!(glsl.contains("void mainImage(out vec4 fragColor, in vec2 fragCoord)"));
    assert!(glsl.contains("baked at t = 1.5"), "an animated scene says its numbers are baked: {glsl:.300}");
    let out = octomarch(&["export", "part4", "--wgsl", "--size", "64x36"], &d);
    assert!(out.status.success());
    let wgsl = String::from_utf8_lossy(&out.stdout);
    assert!(wgsl.contains("@compute @workgroup_size(8, 8)") && wgsl.contains("vec2(64u, 36u)"));
    for bad in [&["export", "part4"][..], &["export", "part4", "--glsl", "--wgsl"], &["export", "nope", "--glsl"]] {
        let out = octomarch(bad, &d);
        assert_eq!(out.status.code(), Some(2), "{bad:?}");
        assert_eq!(String::from_utf8_lossy(&out.stderr).lines().count(), 1, "{bad:?}");
    }
}

#[test]
fn scenes_lists_the_builtins() {
    let out = octomarch(&["scenes"], &std::env::temp_dir());
    let text = String::from_utf8_lossy(&out.stdout);
    for n in ["part1", "part2", "part3", "part4", "part5", "part6", "showcase"] {
        assert!(text.contains(n), "scenes lacks {n}");
    }
}

#[test]
fn version_states_the_simd_level() {
    let out = octomarch(&["--version"], &std::env::temp_dir());
    let text = String::from_utf8_lossy(&out.stdout);
    assert!(out.status.success() && text.contains("simd: "), "{text}");
    assert!(text.contains(octomarch::simd_level()));
    let v = json(&octomarch(&["render", "part1", "--size", "8x8", "-o", "/dev/null", "--json"], &std::env::temp_dir()));
    assert_eq!(v["simd"], octomarch::simd_level());
}

/// Bad input: exit 2, one `error:` line with the location, and the existing output untouched.
#[test]
fn bad_input_exits_2_and_writes_nothing() {
    let d = tempdir("bad");
    std::fs::write(d.join("keep.png"), b"precious").unwrap();
    let cases: &[(&str, &str)] = &[
        ("sphere(-1.0)", "bad.rhai:1:1: sphere: radius"),
        ("sphere(0.0/0.0)", "bad.rhai:1:1: sphere: radius"),
        ("sphere(1.0).scale(0.0)", "bad.rhai:1:13: scale: factor"),
        ("sphere(1.0", "bad.rhai:"),
        ("loop { }", "bad.rhai:1:"),
    ];
    for (src, want) in cases {
        std::fs::write(d.join("bad.rhai"), src).unwrap();
        let out = octomarch(&["render", "bad.rhai", "-o", "keep.png", "--size", "32x32"], &d);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{src}: {err}");
        assert_eq!(err.lines().count(), 1, "{src}: one line expected: {err}");
        assert!(err.starts_with("error: ") && err.contains(want), "{src}: {err}");
        assert_eq!(std::fs::read(d.join("keep.png")).unwrap(), b"precious", "{src} clobbered the output");
    }
    for args in [
        &["render", "missing.rhai"][..],
        &["render", "part1", "--size", "0x10"],
        &["render", "part1", "--size", "100000x100000"],
        &["render", "part1", "--size", "big"],
        &["render", "part1", "--time", "NaN"],
        &["render", "part1", "--backend", "quantum"],
        &["render", "part1", "--view", "xray"],
        &["render", "part1", "--threads", "5000"],
        &["render", "part1", "--threads", "-1"],
        &["render", "part1", "--size", "-640x360"],
        &["render", "part1", "--size", "8x8", "-o", "picture.jpg"],
        &["render", "part1", "--size", "8x8", "-o", "/no/such/dir/x.png"],
        &["bench", "part1", "--frames", "0"],
        &["frobnicate"],
    ] {
        let out = octomarch(args, &d);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{args:?}: {err}");
        assert!(err.contains("error"), "{args:?}: {err}");
        assert_eq!(err.trim_end().lines().count(), 1, "{args:?}: one line, got {err}");
        assert!(!err.contains("panicked"), "{args:?} panicked: {err}");
    }
    assert_eq!(std::fs::read(d.join("keep.png")).unwrap(), b"precious");
    // Negative numbers get octomarch's own words, not the parser's tip to write `-- -1`.
    for (args, says) in [
        (&["render", "part1", "--threads", "-1"][..], "whole number of threads"),
        (&["render", "part1", "--size", "-640x360"], "WIDTHxHEIGHT"),
    ] {
        let err = String::from_utf8_lossy(&octomarch(args, &d).stderr).to_string();
        assert!(err.contains(says) && !err.contains("-- -"), "{args:?}: {err}");
    }
}

#[test]
fn error_pareto_and_check_json_fields() {
    let d = tempdir("quality");
    let out = octomarch(&["error", "part4", "--size", "96x54", "--json", "-o", "err.png"], &d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out);
    for f in ["hit_mismatch", "depth_rel_rmse", "psnr_db", "max_abs_err", "ms", "reference_ms"] {
        assert!(v.get(f).is_some(), "error --json lacks {f}: {v}");
    }
    assert!(v["psnr_db"].as_f64().unwrap() > 30.0);
    assert_eq!(v["reference_exhausted"].as_u64(), Some(0), "part 4's reference resolves every pixel: {v}");
    assert!(v["hit_mismatch_resolved"].as_f64().is_some());
    assert!(v["shadow_psnr_db"].is_null(), "part 4 has no shadows: {v}");
    assert!(d.join("err.png").exists());
    // With soft shadows, the shadow term is measured against the dense penumbra on its own.
    let out = octomarch(&["error", "showcase", "--size", "64x36", "--json"], &d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let db = json(&out)["shadow_psnr_db"].as_f64().expect("the showcase has shadows");
    assert!(db > 30.0, "showcase shadow term {db} dB");
    assert!(String::from_utf8_lossy(&out.stderr).contains("shadows"));

    let out = octomarch(&["pareto", "part4", "--size", "32x18", "--repeats", "1", "-o", "par", "--json"], &d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out);
    let points = v["points"].as_array().unwrap();
    let front = v["front"].as_array().unwrap();
    assert!(points.len() > 100 && !front.is_empty() && front.len() < points.len());
    for f in ["settings", "ms", "psnr_db", "hit_mismatch"] {
        assert!(points[0].get(f).is_some(), "pareto point lacks {f}");
    }
    let csv = std::fs::read_to_string(d.join("par/pareto.csv")).unwrap();
    assert_eq!(csv.lines().count(), points.len() + 1);
    assert!(image::open(d.join("par/pareto.png")).is_ok());

    let out = octomarch(&["check", "part6", "--samples", "2000", "--json"], &d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let v = json(&out);
    for f in ["samples", "nan", "max_lipschitz", "overestimations", "worst"] {
        assert!(v.get(f).is_some(), "check --json lacks {f}: {v}");
    }
    assert_eq!((v["nan"].as_u64(), v["overestimations"].as_u64()), (Some(0), Some(0)));
    assert!(v["worst"]["path"].as_str().unwrap().contains("material"));

    let out = octomarch(&["render", "part4", "--size", "48x27", "--view", "error", "-o", "e.png"], &d);
    assert!(out.status.success());
    // The shadows view: grey visibility on hits, the background elsewhere.
    let out = octomarch(&["render", "showcase", "--size", "64x36", "--view", "shadows", "-o", "s.png"], &d);
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let img = image::open(d.join("s.png")).unwrap().to_rgb8();
    let grey = img.pixels().filter(|p| p[0] == p[1] && p[1] == p[2]).count();
    let dark = img.pixels().filter(|p| p[0] == p[1] && p[1] == p[2] && p[0] < 128).count();
    assert!(grey > img.len() / 3 / 3 && dark > 0, "{grey} grey pixels, {dark} in shadow");
}

/// Every built-in scene (the article's parts, the showcase, the stress suite) passes `check`.
#[test]
fn every_builtin_scene_passes_check() {
    let d = tempdir("checkall");
    for (name, _, _) in octomarch::BUILTIN_SCENES {
        let out = octomarch(&["check", name, "--samples", "1500", "--json"], &d);
        let v = json(&out);
        assert!(out.status.success(), "{name}: {v}");
        assert_eq!((v["nan"].as_u64(), v["overestimations"].as_u64()), (Some(0), Some(0)), "{name}");
    }
}

/// Script mistakes a new user makes answer with the fix: the nearest names, the real forms, or
/// what to wrap; values print as the script writes them. One line, exit 2.
#[test]
fn script_mistakes_answer_with_the_fix() {
    let dir = tempdir("mistakes");
    for (src, says) in [
        ("shpere(1.0)", "did you mean `sphere(r)`?"),
        ("sphere(1.0, 2.0)", "it is written `sphere(r)`"),
        ("smooth_union(sphere(1.0), sphere(2.0))", "`a.smooth_union(b, k)`"),
        ("vec3(8.0, 5.0)", "it is written `vec3(x, y, z)`"),
        ("sphere(1.0).rotatey(1.0)", "`s.rotate_y(angle)`"),
        ("sphere(1.0).camera(vec3(8, 5, 7), vec3(0, 0, 0), 40.0)", "wrap the shape in `scene(…)` first"),
        ("scene(sphere(1.0)).light(vec3(0, 1, 0), vec3(-0.5, -0.5, -0.5))", "got vec3(-0.5, -0.5, -0.5)"),
    ] {
        std::fs::write(dir.join("bad.rhai"), src).expect("write script");
        let out = octomarch(&["render", "bad.rhai", "-o", "out.png"], &dir);
        let err = String::from_utf8_lossy(&out.stderr);
        assert_eq!(out.status.code(), Some(2), "{src}: {err}");
        assert!(err.contains(says), "{src}: expected {says:?} in {err:?}");
        assert_eq!(err.trim_end().lines().count(), 1, "{src}: not one line: {err}");
        assert!(!dir.join("out.png").exists());
    }
}

/// What a script may do but probably did not mean warns on stderr and renders anyway.
#[test]
fn narrow_fields_of_view_and_colours_above_one_warn() {
    let dir = tempdir("warnings");
    let src = "scene(sphere(1.0).material(phong(0.2, vec3(255, 0, 0), 0.4, 16.0)))
        .camera(vec3(8, 5, 7), vec3(0, 0, 0), 0.8).background(2.0)";
    std::fs::write(dir.join("odd.rhai"), src).expect("write script");
    let out = octomarch(&["render", "odd.rhai", "-o", "odd.png", "--size", "32x18"], &dir);
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(0), "{err}");
    assert!(dir.join("odd.png").exists());
    for says in
        ["fov_y 0.8° is below 5°", "phong: kd: vec3(255, 0, 0) has a component above 1", "background: vec3(2, 2, 2)"]
    {
        assert!(err.lines().any(|l| l.starts_with("warning: odd.rhai: ") && l.contains(says)), "{says:?} not in {err}");
    }
    // A script without such values warns about nothing.
    let out = octomarch(&["render", "part6", "-o", "p6.png", "--size", "32x18"], &dir);
    assert!(!String::from_utf8_lossy(&out.stderr).contains("warning"), "part6 warned");
}

/// The depth view spans the frame's own hits (stated in the JSON): the nearest hit white, the
/// farthest a dark grey, whatever `max_dist` is.
#[test]
fn depth_view_spans_the_frames_own_depths() {
    let d = tempdir("depth_view");
    let out = octomarch(
        &["render", "part6", "--time", "3.44", "--size", "160x90", "--view", "depth", "-o", "d.png", "--json"],
        &d,
    );
    assert!(out.status.success(), "{}", String::from_utf8_lossy(&out.stderr));
    let range = json(&out)["depth_range"]
        .as_array()
        .expect("depth_range")
        .iter()
        .map(|v| v.as_f64().unwrap())
        .collect::<Vec<_>>();
    assert!(range.len() == 2 && 0.0 < range[0] && range[0] < range[1], "{range:?}");
    let img = image::open(d.join("d.png")).unwrap().to_rgb8();
    let greys: Vec<u8> = img.pixels().map(|p| p[0]).filter(|&g| g > 0).collect();
    assert_eq!(greys.iter().max(), Some(&255), "the nearest hit is not white");
    let darkest = *greys.iter().min().unwrap();
    assert!((20..=32).contains(&darkest), "the farthest hit is grey {darkest}, not about 10 %");
    // A colour render states the range only where it kept depth: not here.
    let out = octomarch(&["render", "part6", "--size", "32x18", "-o", "c.png", "--json"], &d);
    assert!(json(&out)["depth_range"].is_null());
}
