//! Build a scene with the Rust API, render it with the SIMD backend, save a PNG.
//!
//! `cargo run --release --example quickstart` writes `quickstart.png`.

use octomarch::{Camera, Material, RenderOptions, Scene, cube, cylinder, dvec3, plane, render, sphere};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    // The article's Part 6 nut, built in Rust instead of Rhai.
    let cylinder = cylinder(0.55, 1.0)?;
    let cross = cylinder
        .union(&cylinder.rotate_x(std::f64::consts::FRAC_PI_2)?)
        .union(&cylinder.rotate_z(std::f64::consts::FRAC_PI_2)?);
    let nut = cube(0.9)?.intersect(&sphere(1.2)?).difference(&cross).rotate_y(0.6)?;
    let floor = plane(dvec3(0.0, 1.0, 0.0), -1.3)?.material(Material::phong(0.1, dvec3(0.4, 0.4, 0.45), 0.2, 8.0)?);
    let shape = nut.material(Material::normal_phong(1.0, 10.0)?).union(&floor);

    let mut scene = Scene::new(shape);
    scene.camera = Camera::look_at(dvec3(6.0, 3.5, 6.0), dvec3(0.0, -0.2, 0.0), 30.0);
    scene.lighting.shadows = Some(16.0);
    scene.march.max_dist = 40.0;

    let frame = render(&scene, &RenderOptions::new(800, 450));
    frame.save_png(std::path::Path::new("quickstart.png"))?;
    let s = &frame.stats;
    println!("quickstart.png: {} rays, {} hits, {:.1} steps/ray, {:.1} ms", s.rays, s.hits, s.steps_per_ray(), s.ms);
    Ok(())
}
