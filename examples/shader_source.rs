//! Prints the GPU backend's WGSL for a scene at a time (numbers as buffer slots): to see which
//! structure a scene's shader has.
fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().collect();
    let name = args.get(1).map_or("part6", |s| s.as_str());
    let t: f64 = args.get(2).map_or(Ok(0.0), |s| s.parse())?;
    let scene = octomarch::load_scene(name, t)?;
    let shader = octomarch::compute_shader(&scene, octomarch::View::Color, 64, 36)?;
    print!("{}", shader.source);
    Ok(())
}
