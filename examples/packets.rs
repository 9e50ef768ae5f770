//! Evaluate a compiled tree on packets of eight points directly, for library users who march their
//! own rays: here, a tiny sphere tracer over one 4×2 packet, then a comparison with the scalar path.
//!
//! `cargo run --release --example packets`

use octomarch::{PacketSdf, ScalarSdf, V3, Vec3x8, compile, dvec3, f32x8, simplify, sphere, torus};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let shape = simplify(&torus(1.0, 0.3)?.rotate_x(0.4)?.smooth_union(&sphere(0.5)?, 0.3)?);
    let packet: PacketSdf = compile::<f32x8>(&shape);
    let scalar: ScalarSdf = compile::<f32>(&shape);

    // Eight rays from z = 4 towards the origin, spread along x.
    let origin = V3::splat(dvec3(0.0, 0.0, 4.0));
    let dir = Vec3x8::from_lanes(|i| dvec3(-0.35 + 0.1 * i as f64, 0.0, -1.0).normalize());
    let mut t = f32x8::splat(0.0);
    let mut active = f32x8::splat(1.0).simd_gt(f32x8::splat(0.0));
    for _ in 0..128 {
        let d = packet(&(origin + dir * t));
        // Lanes retire by mask: a hit freezes that lane's t, the others keep marching.
        let hit = d.simd_lt(f32x8::splat(1e-4));
        active = active & !hit & t.simd_lt(f32x8::splat(10.0));
        t = active.select(t + d, t);
        if !active.any() {
            break;
        }
    }
    for (i, ti) in t.to_array().iter().enumerate() {
        let p = origin.lane(0) + dir.lane(i) * *ti as f64;
        let check = scalar(&V3::new(p.x as f32, p.y as f32, p.z as f32));
        if *ti >= 10.0 {
            println!("lane {i}: miss");
        } else {
            println!("lane {i}: hit at t = {ti:.4}, scalar distance there = {check:+.2e}");
        }
    }
    Ok(())
}
