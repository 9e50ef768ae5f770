//! Renders one scene repeatedly on one thread, for profilers: `perf record` this example.
//!
//! `cargo run --release --example profile_frame -- [SCENE] [WxH] [TIME] [FRAMES]`

use octomarch::{Frame, Prepared, RenderOptions, SimdLanes, load_scene, thread_pool};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let name = args.first().map_or("part6", String::as_str);
    let size = args.get(1).map_or("1920x1080", String::as_str);
    let t: f64 = args.get(2).map_or(Ok(3.44), |s| s.parse())?;
    let frames: usize = args.get(3).map_or(Ok(30), |s| s.parse())?;
    let (w, h) = size.split_once('x').ok_or("size is WxH")?;
    let (w, h): (u32, u32) = (w.parse()?, h.parse()?);
    let scene = load_scene(name, t)?;
    let simd = Prepared::<SimdLanes>::new(&scene);
    let opts = RenderOptions::new(w, h);
    let mut frame = Frame::new(w, h);
    let pool = thread_pool(1)?;
    let start = std::time::Instant::now();
    for _ in 0..frames {
        pool.install(|| simd.render_into(&opts, &mut frame));
    }
    let ms = start.elapsed().as_secs_f64() * 1e3 / frames as f64;
    println!("{name} {w}x{h} t={t}: {ms:.2} ms a frame on one thread ({frames} frames)");
    Ok(())
}
