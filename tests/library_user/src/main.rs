//! Renders a scene built with octomarch's Rust API and saves it as a PNG: what a crate that
//! depends on octomarch with `default-features = false` can do.

use octomarch::{Camera, Material, RenderOptions, Scene, cube, cylinder, dvec3, plane, render, sphere};
use std::f64::consts::FRAC_PI_2;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let out = std::env::args().nth(1).unwrap_or_else(|| "library_user.png".into());
    let c = cylinder(0.55, 1.0)?;
    let cross = c.union(&c.rotate_x(FRAC_PI_2)?).union(&c.rotate_z(FRAC_PI_2)?);
    let nut = cube(0.9)?.intersect(&sphere(1.2)?).difference(&cross);
    let floor = plane(dvec3(0.0, 1.0, 0.0), -1.0)?;
    let mut scene = Scene::new(nut.material(Material::normal_phong(1.0, 10.0)?).union(&floor));
    scene.camera = Camera::look_at(dvec3(6.0, 3.5, 6.0), dvec3(0.0, 0.0, 0.0), 30.0);
    scene.lighting.shadows = Some(8.0);
    let frame = render(&scene, &RenderOptions::new(320, 180));
    if frame.stats.hits == 0 || frame.stats.nan_pixels > 0 {
        return Err(format!("unexpected frame: {} hits, {} NaN pixels", frame.stats.hits, frame.stats.nan_pixels).into());
    }
    frame.save_png(std::path::Path::new(&out))?;
    println!("{out}: {} of {} pixels hit", frame.stats.hits, frame.stats.rays);
    Ok(())
}
