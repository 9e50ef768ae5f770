//! The random-scene differential: generated trees (every node kind, parameters within the
//! builders' ranges) and cameras, rendered by the fast path and by the f64 reference at a small
//! size and compared. `tests/differential.rs` runs a fixed set of seeds; the `differential`
//! fuzz target explores further and shrinks a failure to a minimal scene.

use super::{arbitrary_tree, float, vec};
use crate::quality::{ErrorReport, compare_resolved, render_reference};
use crate::render::{Outputs, RenderOptions, render};
use crate::scene::Scene;
use crate::sdf::{self, simplify};
use crate::{Camera, Material};
use arbitrary::{Result, Unstructured};
use glam::DVec3;

/// Which random scenes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Mix {
    /// A random tree seen from a random direction.
    Plain,
    /// Harder: a floor just under the eye and looked along, nested twists and bends, thin shells,
    /// nested scales down to 0.01 on one axis.
    Hard,
}

/// A deterministic byte stream for `seed` (xorshift64*), so a failing seed reproduces.
pub fn seed_bytes(seed: u64) -> Vec<u8> {
    let mut x = seed.wrapping_mul(0x9E37_79B9_7F4A_7C15) | 1;
    (0..4096)
        .map(|_| {
            x ^= x >> 12;
            x ^= x << 25;
            x ^= x >> 27;
            (x.wrapping_mul(0x2545_F491_4F6C_DD1D) >> 56) as u8
        })
        .collect()
}

/// Size the differential renders at.
pub const SIZE: (u32, u32) = (96, 54);

/// A random scene of `mix` from the byte stream `u`.
pub fn arbitrary_scene(u: &mut Unstructured, mix: Mix) -> Result<Scene> {
    let mut tree = arbitrary_tree(u)?;
    let err = |_| arbitrary::Error::IncorrectFormat;
    if mix == Mix::Hard {
        for _ in 0..u.int_in_range(1u8..=3)? {
            tree = match u.int_in_range(0u8..=3)? {
                0 => tree.twist(float(u, -2.0, 2.0)?).map_err(err)?,
                1 => tree.bend(float(u, -1.5, 1.5)?).map_err(err)?,
                2 => tree.shell(float(u, 0.002, 0.01)?).map_err(err)?,
                _ => {
                    let mut s = vec(u, 0.5, 2.0)?;
                    s[u.int_in_range(0usize..=2)?] = float(u, 0.01, 0.1)?;
                    tree.scale_xyz(s).map_err(err)?
                }
            };
        }
    }
    let b = simplify(&tree).bounds();
    let (centre, radius) = if b.is_finite() && !b.is_empty() {
        (b.center(), b.half_extents().length().clamp(0.5, 6.0))
    } else {
        (DVec3::ZERO, 2.0)
    };
    let dir = vec(u, -1.0, 1.0)?.normalize_or(DVec3::new(0.3, 0.5, 1.0).normalize());
    let mut eye = centre + dir * radius * float(u, 1.8, 3.5)?;
    let mut target = centre;
    if mix == Mix::Hard && u.arbitrary::<bool>()? {
        // A floor just under the eye, looked along.
        let below = float(u, 0.01, 1.5)?;
        let floor = sdf::plane(DVec3::Y, eye.y - below).map_err(err)?;
        tree = tree.union(&floor);
        target = DVec3::new(centre.x, eye.y - below * float(u, 0.0, 1.0)?, centre.z);
        if (target - eye).length() < 1e-3 {
            target = eye + DVec3::new(0.0, 0.0, -1.0);
        }
    }
    if (eye - target).length() < 1e-6 {
        eye = target + DVec3::new(0.0, 0.0, 3.0);
    }
    let fov = float(u, 20.0, 70.0)?;
    let material = Material::phong(0.2, DVec3::new(0.7, 0.5, 0.3), 0.4, 16.0).map_err(err)?;
    let mut scene = Scene::new(tree.material(material));
    scene.camera = Camera::look_at(eye, target, fov);
    Ok(scene)
}

/// The fast path (default settings, SIMD) against the f64 reference, at [`SIZE`], pixels the
/// reference cannot decide not counted ([`compare_resolved`]).
pub fn differential(scene: &Scene) -> ErrorReport {
    let opts = RenderOptions::new(SIZE.0, SIZE.1).with_outputs(Outputs::ALL);
    compare_resolved(scene, &opts, &render(scene, &opts), &render_reference(scene, &opts))
}

/// The fuzzed property: a plain random scene's fast picture agrees with the reference on all
/// but 0.1 % of the pixels the reference resolved.
pub fn differential_property(data: &[u8]) {
    let mut u = Unstructured::new(data);
    let Ok(scene) = arbitrary_scene(&mut u, Mix::Plain) else { return };
    let e = differential(&scene);
    assert!(
        e.hit_mismatch_resolved <= 0.001,
        "hit mismatch {:.3} % (reference unresolved on {} pixels, ambiguous on {}, missed {}, finer than f32 {}) for {:?} seen from {:?}",
        e.hit_mismatch_resolved * 100.0,
        e.reference_exhausted,
        e.reference_ambiguous,
        e.reference_missed,
        e.reference_below_f32,
        scene.sdf,
        scene.camera
    );
}
