//! Times GPU frames of a scene, the first (which compiles the pipeline) and the next ones.
use octomarch::{Backend, Frame, RenderOptions, load_scene, shared_gpu};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("part6", |s| s.as_str());
    let (w, h): (u32, u32) = match args.get(2) {
        Some(s) => {
            let (a, b) = s.split_once("x").ok_or("WxH")?;
            (a.parse()?, b.parse()?)
        }
        None => (320, 180),
    };
    let scene = load_scene(name, 0.0)?;
    let mut gpu = shared_gpu()?;
    let mut frame = Frame::default();
    for i in 0..4 {
        let start = std::time::Instant::now();
        let t = gpu.render_into(&scene, &RenderOptions::new(w, h).with_backend(Backend::Gpu), &mut frame)?;
        println!(
            "{name} frame {i}: {:.1} ms all, {:.1} ms timed, compiled {}",
            start.elapsed().as_secs_f64() * 1e3,
            t.total_ms,
            t.compiled
        );
    }
    Ok(())
}
