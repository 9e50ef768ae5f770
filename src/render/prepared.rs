//! A scene compiled for one lane type: closures, material table, bounds, lighting.

use super::band::{BandOut, render_band};
use super::{Frame, RenderOptions, Stats};
use crate::compile::{Eval, MaterialEval, MaterialTable, compile, compile_materials};
use crate::lanes::Real;
use crate::march::MarchParams;
use crate::scene::Scene;
use crate::sdf::{Aabb, relocate, simplify};
use crate::shade::Lighting;
use glam::DVec3;
use rayon::prelude::*;

/// Rows per band, the unit of work rayon distributes: one row of tiles (a multiple of the
/// packet height). Eight rows make 45 bands at 360 lines, enough for two threads to end
/// within a small fraction of a band of each other.
pub(crate) const BAND_ROWS: usize = crate::march::TILE_H;

/// A scene compiled for lane type `T` (`f32`: scalar, `f32x8`: SIMD, `f64`: reference).
pub struct Prepared<T: Real> {
    /// The scene it was compiled from (a cheap clone: the tree is shared).
    pub scene: Scene,
    /// Distance.
    pub dist: Eval<T>,
    /// Material lookup, when the scene has more than one material.
    pub materials: Option<MaterialEval<T>>,
    /// Materials by id.
    pub table: MaterialTable,
    /// Where surfaces can be: rays outside it are not marched.
    pub bounds: Aabb,
    /// Whether any material or view needs normals.
    pub needs_normals: bool,
    /// World point the tree was compiled around (the camera's eye at compile time): every
    /// position below — rays, hits, lights, bounds — is relative to it.
    pub origin: DVec3,
    /// The scene's lighting with light positions relative to `origin`.
    pub lighting: Lighting,
    /// Bisection iterations on each hit (the reference renderer's; 0 otherwise).
    pub bisect: u32,
    /// The same tree for one f32 lane, for packets that hand their last lanes back (SIMD only).
    pub single: Option<Eval<f32>>,
    /// Whether tiles are marched as ray streams (lanes refilled as rays stop) rather than packet
    /// by packet: chosen when the tree is large enough that a packet evaluation costs more than
    /// the scalar work of refilling lanes (see [`STREAM_MIN_NODES`]).
    pub stream: bool,
}

/// Smallest tree (nodes after simplification) marched as ray streams. Measured on the 2-core
/// test machine: part 6 (26 nodes) 7 % faster streamed, the showcase 4 %; parts 2 and 4 (1 and 3
/// nodes) 5–9 % slower, their evaluation being cheaper than a refill.
pub const STREAM_MIN_NODES: usize = 12;

impl<T: Real> Prepared<T> {
    /// Simplifies and compiles `scene`'s tree for `T`.
    pub fn new(scene: &Scene) -> Self {
        let origin = scene.camera.eye;
        let tree = relocate(&simplify(&scene.sdf), -origin);
        let mut lighting = scene.lighting.clone();
        for l in &mut lighting.lights {
            l.pos -= origin;
        }
        let mut table = MaterialTable::default();
        let materials = compile_materials::<T>(&tree, &scene.default_material, &mut table);
        let needs_normals = table.materials.iter().any(|m| m.needs_normal());
        // Hits are accepted up to ε(t) outside the surface: widen the box by the largest ε.
        let (abs, rel) = scene.march.epsilon_terms(std::f64::consts::PI);
        let slack = abs + rel * scene.march.max_dist + 1e-6;
        Prepared {
            scene: scene.clone(),
            dist: compile::<T>(&tree),
            materials,
            table,
            bounds: tree.bounds().expand(slack),
            needs_normals,
            origin,
            lighting,
            bisect: 0,
            single: (T::LANES > 1).then(|| compile::<f32>(&tree)),
            stream: T::LANES > 1 && tree.node_count() >= STREAM_MIN_NODES,
        }
    }

    /// Takes `scene` with as little work as possible: when its tree, materials and march
    /// settings are those compiled here (an animated scene whose lights or camera move), only
    /// lighting, camera and background are replaced; otherwise everything is compiled again.
    /// Returns whether it recompiled.
    pub fn update(&mut self, scene: &Scene) -> bool {
        let same = scene.march == self.scene.march
            && scene.default_material == self.scene.default_material
            && (std::sync::Arc::ptr_eq(scene.sdf.shared(), self.scene.sdf.shared())
                || format!("{:?}", scene.sdf) == format!("{:?}", self.scene.sdf));
        if !same {
            *self = Prepared { bisect: self.bisect, ..Prepared::new(scene) };
            return true;
        }
        let mut lighting = scene.lighting.clone();
        for l in &mut lighting.lights {
            l.pos -= self.origin;
        }
        self.lighting = lighting;
        self.scene.camera = scene.camera;
        self.scene.background = scene.background;
        self.scene.lighting = scene.lighting.clone();
        false
    }

    /// Renders into `frame` (resized to the options' size) on the current rayon pool.
    pub fn render_into(&self, opts: &RenderOptions, frame: &mut Frame) {
        let (w, h) = (opts.width as usize, opts.height as usize);
        frame.resize(opts.width, opts.height);
        let rays = self.scene.camera.rays(opts.width, opts.height);
        let mut params = MarchParams::<T>::new(&self.scene.march, rays.pixel_angle);
        params.bisect = self.bisect;
        // A packet with one lane left hands it back: one f32 step costs less than an eight-wide one.
        params.handoff = if self.single.is_some() { 1 } else { 0 };
        let stats = frame
            .rgba
            .par_chunks_mut(w * 4 * BAND_ROWS)
            .zip(frame.depth.par_chunks_mut(w * BAND_ROWS))
            .zip(frame.steps.par_chunks_mut(w * BAND_ROWS))
            .enumerate()
            .map(|(band, ((rgba, depth), steps))| {
                let y0 = band * BAND_ROWS;
                let out = BandOut { y0, rows: BAND_ROWS.min(h - y0), width: w, rgba, depth, steps };
                render_band(self, &rays, &params, opts.view, out)
            })
            .reduce(Stats::default, |mut a, b| {
                a.add(&b);
                a
            });
        frame.stats = stats;
    }
}
