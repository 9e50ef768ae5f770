//! What an animated tree costs a frame beyond its render: a scene whose tree changes with `t`
//! (Part 6's balls orbit) is evaluated at the next time, taken by [`Prepared::update`] (which
//! compiles the new tree) and rendered, and the same tree is then rendered again; the two
//! frames alternate for each time, and each round prints the medians.
//!
//! `cargo run --release --example animated_frame -- [SCENE] [WxH] [TIME] [STEP] [FRAMES] [ROUNDS]`
//! (defaults: part6 1920x1080 3.44 0.002 40 3; every core).

use octomarch::{Frame, Prepared, RenderOptions, SceneScript, SimdLanes, load_script, thread_pool};
use std::time::Instant;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("part6", String::as_str).to_string();
    let size = args.get(1).map_or("1920x1080", String::as_str);
    let t0: f64 = args.get(2).map_or(Ok(3.44), |s| s.parse())?;
    let step: f64 = args.get(3).map_or(Ok(0.002), |s| s.parse())?;
    let frames: usize = args.get(4).map_or(Ok(40), |s| s.parse())?;
    let rounds: usize = args.get(5).map_or(Ok(3), |s| s.parse())?;
    let (w, h) = size.split_once('x').ok_or("size is WxH")?;
    let (w, h): (u32, u32) = (w.parse()?, h.parse()?);
    let pool = thread_pool(0)?;
    // The script holds its engine, which stays on the thread that made it.
    pool.install(move || -> Result<(), String> {
        let script: SceneScript = load_script(&name).map_err(|e| e.to_string())?;
        let mut prepared = Prepared::<SimdLanes>::new(&script.eval(t0).map_err(|e| e.to_string())?);
        let (opts, mut frame) = (RenderOptions::new(w, h), Frame::new(w, h));
        let ms = |since: Instant| since.elapsed().as_secs_f64() * 1e3;
        for round in 0..rounds {
            let [mut eval, mut update, mut after, mut again] = [(); 4].map(|_| Vec::with_capacity(frames));
            for k in 0..frames {
                let t = t0 + ((round * frames + k + 1) as f64) * step;
                let start = Instant::now();
                let scene = script.eval(t).map_err(|e| e.to_string())?;
                eval.push(ms(start));
                let start = Instant::now();
                let recompiled = prepared.update(&scene);
                update.push(ms(start));
                let start = Instant::now();
                prepared.render_into(&opts, &mut frame);
                after.push(ms(start));
                let start = Instant::now();
                prepared.render_into(&opts, &mut frame);
                again.push(ms(start));
                if k == 0 && round == 0 && !recompiled {
                    println!("{name}: the tree does not change with t (only lights or camera move)");
                }
            }
            let [eval, update, after, again] = [eval, update, after, again].map(median);
            println!(
                "{name} {w}x{h} round {round}: script {eval:.3} ms, update {update:.3} ms, frame after it \
                 {after:.2} ms, the same tree again {again:.2} ms ({:.3}x), {} pruned variants",
                after / again,
                prepared.variants_compiled()
            );
        }
        Ok(())
    })?;
    Ok(())
}

/// The median of `v`.
fn median(mut v: Vec<f64>) -> f64 {
    v.sort_by(f64::total_cmp);
    v.get(v.len() / 2).copied().unwrap_or(f64::NAN)
}
