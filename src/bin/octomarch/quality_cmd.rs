//! `octomarch error` and `octomarch pareto`: accuracy against the f64 reference.

use crate::Failure;
use crate::args::{CheckArgs, ErrorArgs, ParetoArgs, check_time, parse_size, pool};
use crate::load_scene;
use crate::render_cmd::write_png;
use octomarch::{
    Outputs, RenderOptions, SettingValue, Settings, compare_resolved, error_image, plot_pareto, render,
    render_reference, settings_grid, shadow_psnr, sweep,
};
use serde_json::json;
use std::time::Instant;

/// PSNR for JSON: identical frames (infinite PSNR) report 999.
fn db(v: f64) -> f64 {
    if v.is_finite() { v } else { 999.0 }
}

pub fn error(a: ErrorArgs) -> Result<(), Failure> {
    let (w, h) = parse_size(&a.scene.size)?;
    let t = check_time(a.scene.time)?;
    let scene = load_scene(&a.scene.scene, t)?;
    let all = pool(0)?;
    let opts = RenderOptions::new(w, h).with_outputs(Outputs::ALL);
    // The SIMD time is the median of three renders after a warm-up.
    let (frame, ms) = all.install(|| {
        let mut f = render(&scene, &opts);
        let mut times: Vec<f64> = (0..3)
            .map(|_| {
                let s = Instant::now();
                f = render(&scene, &opts);
                s.elapsed().as_secs_f64() * 1e3
            })
            .collect();
        times.sort_by(f64::total_cmp);
        (f, times[1])
    });
    let spin = crate::progress::spinner(&format!("f64 reference of {} at {w}x{h}", a.scene.scene), a.json);
    let reference = all.install(|| render_reference(&scene, &opts));
    // Soft shadows on their own, against the penumbra over the continuous ray.
    let shadows = all.install(|| shadow_psnr(&scene, &opts));
    spin.finish_and_clear();
    let e = all.install(|| compare_resolved(&scene, &opts, &frame, &reference));
    if let Some(out) = &a.output {
        let mut img = frame.clone();
        img.rgba = error_image(&frame, &reference);
        write_png(&img, out)?;
    }
    if a.json {
        let v = json!({
            "scene": a.scene.scene, "width": w, "height": h, "time": t,
            "hit_mismatch": e.hit_mismatch, "depth_rel_rmse": e.depth_rel_rmse, "psnr_db": db(e.psnr_db),
            "max_abs_err": e.max_abs_err, "ms": ms, "reference_ms": reference.stats.ms,
            "steps_per_ray": frame.stats.steps_per_ray(), "nan_pixels": frame.stats.nan_pixels,
            "reference_exhausted": e.reference_exhausted, "reference_ambiguous": e.reference_ambiguous,
            "reference_missed": e.reference_missed, "reference_below_f32": e.reference_below_f32,
            "hit_mismatch_resolved": e.hit_mismatch_resolved,
            "shadow_psnr_db": shadows.map(db),
        });
        println!("{v}");
    }
    let shadow_note = shadows.map_or(String::new(), |s| format!(", shadows {s:.1} dB"));
    eprintln!(
        "{} at t={t}: hit mismatch {:.4} % ({} pixels the reference left unresolved, {} it cannot decide, {} it missed, {} finer than f32), depth rel. RMSE {:.2e}, PSNR {:.1} dB{shadow_note}, max error {:.3}; {ms:.1} ms (reference {:.0} ms)",
        a.scene.scene,
        e.hit_mismatch * 100.0,
        e.reference_exhausted,
        e.reference_ambiguous,
        e.reference_missed,
        e.reference_below_f32,
        e.depth_rel_rmse,
        e.psnr_db,
        e.max_abs_err,
        reference.stats.ms
    );
    Ok(())
}

pub fn pareto(a: ParetoArgs) -> Result<(), Failure> {
    let (w, h) = parse_size(&a.scene.size)?;
    let t = check_time(a.scene.time)?;
    if a.repeats == 0 || a.repeats > 100 {
        return Err(Failure::input(format!("--repeats: expected 1..=100, got {}", a.repeats)));
    }
    let scene = load_scene(&a.scene.scene, t)?;
    let dir = std::path::Path::new(&a.output);
    std::fs::create_dir_all(dir).map_err(|e| Failure::input(format!("-o: cannot create {}: {e}", dir.display())))?;
    let all = pool(0)?;
    let opts = RenderOptions::new(w, h);
    let grid = settings_grid(&scene.settings());
    let bar = crate::progress::bar(grid.len() as u64, &format!("pareto {}", a.scene.scene), a.json);
    let (points, reference_ms) = all.install(|| {
        sweep(&scene, &opts, &grid, a.repeats, |done, total| {
            bar.set_length(total as u64);
            bar.set_position(done as u64);
        })
    });
    bar.finish_and_clear();
    eprintln!("pareto {}: {} settings swept", a.scene.scene, grid.len());
    let article = Settings::ARTICLE.with_range_of(&scene.march);
    let default = Settings::default().with_range_of(&scene.march);
    let mut csv = String::from(
        "epsilon_mode,epsilon,omega,max_steps,normals,step_cap,refine,bounds,cone,ms,steps_per_ray,psnr_db,hit_mismatch,depth_rel_rmse,max_abs_err,on_front,is_article,is_default\n",
    );
    for p in &points {
        let s = settings_json(&p.settings);
        csv += &format!(
            "{},{},{},{},{},{},{},{},{},{:.4},{:.3},{:.3},{:.6},{:.3e},{:.4},{},{},{}\n",
            s["epsilon_mode"].as_str().unwrap_or(""),
            p.settings.march.epsilon,
            p.settings.march.omega,
            p.settings.march.max_steps,
            s["normals"].as_str().unwrap_or(""),
            s["step_cap"].as_str().unwrap_or(""),
            p.settings.march.refine,
            p.settings.march.bounds,
            p.settings.march.cone,
            p.ms,
            p.steps_per_ray,
            db(p.error.psnr_db),
            p.error.hit_mismatch,
            p.error.depth_rel_rmse,
            p.error.max_abs_err,
            p.on_front,
            p.settings == article,
            p.settings == default
        );
    }
    let write = |name: &str, bytes: &[u8]| {
        std::fs::write(dir.join(name), bytes).map_err(|e| Failure::runtime(format!("cannot write {name}: {e}")))
    };
    write("pareto.csv", csv.as_bytes())?;
    let title = format!("octomarch pareto: {} at t={t}, {w}x{h}, {} settings", a.scene.scene, points.len());
    plot_pareto(&points, &article, &default, &title, &dir.join("pareto.png"))
        .map_err(|e| Failure::runtime(format!("cannot write pareto.png: {e}")))?;
    let mut front: Vec<_> = points.iter().filter(|p| p.on_front).collect();
    front.sort_by(|a, b| a.ms.total_cmp(&b.ms));
    eprintln!("front ({} of {} settings; reference {reference_ms:.0} ms):", front.len(), points.len());
    for p in &front {
        eprintln!(
            "  {:7.2} ms  {:6.1} dB  {:7.4} % mismatch  {}",
            p.ms,
            p.error.psnr_db,
            p.error.hit_mismatch * 100.0,
            settings_json(&p.settings)
        );
    }
    for (name, s) in [("article", &article), ("default", &default)] {
        if let Some(p) = points.iter().find(|p| p.settings == *s) {
            eprintln!(
                "  {name}: {:.2} ms, {:.1} dB, {:.4} % mismatch",
                p.ms,
                p.error.psnr_db,
                p.error.hit_mismatch * 100.0
            );
        }
    }
    if a.json {
        let row = |p: &octomarch::ParetoPoint| {
            json!({"settings": settings_json(&p.settings), "ms": p.ms, "psnr_db": db(p.error.psnr_db),
                   "hit_mismatch": p.error.hit_mismatch, "depth_rel_rmse": p.error.depth_rel_rmse,
                   "steps_per_ray": p.steps_per_ray})
        };
        let v = json!({
            "scene": a.scene.scene, "width": w, "height": h, "time": t, "reference_ms": reference_ms,
            "points": points.iter().map(row).collect::<Vec<_>>(),
            "front": front.iter().map(|p| row(p)).collect::<Vec<_>>(),
            "csv": dir.join("pareto.csv").display().to_string(), "plot": dir.join("pareto.png").display().to_string(),
        });
        println!("{v}");
    }
    Ok(())
}

pub fn check(a: CheckArgs) -> Result<(), Failure> {
    let t = check_time(a.time)?;
    if a.samples == 0 || a.samples > 10_000_000 {
        return Err(Failure::input(format!("--samples: expected 1..=10000000, got {}", a.samples)));
    }
    let scene = load_scene(&a.scene, t)?;
    let r = octomarch::check(&scene.sdf, a.samples, 4096);
    if a.json {
        let v = json!({
            "scene": a.scene, "samples": r.samples, "nan": r.nan, "max_lipschitz": r.max_lipschitz,
            "overestimations": r.overestimations, "worst": r.worst, "nodes": r.nodes,
            "declared_lipschitz": scene.sdf.lipschitz(),
        });
        println!("{v}");
    }
    eprintln!(
        "{}: {} nodes, {} samples: {} NaN, {} overestimations, largest Lipschitz ratio {:.4} (declared {})",
        a.scene,
        r.nodes,
        r.samples,
        r.nan,
        r.overestimations,
        r.max_lipschitz,
        scene.sdf.lipschitz()
    );
    if let Some(w) = &r.worst {
        eprintln!(
            "  worst node: {} (ratio {:.4}, {} overestimations, {} NaN)",
            w.path, w.max_lipschitz, w.overestimations, w.nan
        );
    }
    if r.nan > 0 || r.overestimations > 0 {
        return Err(Failure::runtime(format!("{}: {} NaN, {} overestimations", a.scene, r.nan, r.overestimations)));
    }
    Ok(())
}

/// Settings as a JSON object with the scene language's keys (the distance range left out: the
/// sweep keeps the scene's).
fn settings_json(s: &Settings) -> serde_json::Value {
    let mut m = serde_json::Map::new();
    for key in Settings::KEYS.iter().filter(|k| !matches!(**k, "min_dist" | "max_dist")) {
        let v = match s.get(key) {
            Some(SettingValue::Number(n)) if *key == "max_steps" => json!(n as u32),
            Some(SettingValue::Number(n)) => json!(n),
            Some(SettingValue::Text(t)) => json!(t),
            Some(SettingValue::Flag(b)) => json!(b),
            None => continue,
        };
        m.insert(key.to_string(), v);
    }
    serde_json::Value::Object(m)
}
