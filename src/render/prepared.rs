//! A scene compiled for one lane type: closures, material table, bounds, lighting.

use super::band::{BandCtx, BandOut, BatchPool, Scratch, render_band};
use super::cull::FramePlanes;
use super::{Frame, Outputs, RenderOptions, Stats, View};
use crate::camera::RayGen;
use crate::compile::{
    Eval, MAX_COORD, MaterialEval, MaterialTable, Variants, compile, compile_materials, compile_unclamped,
};
use crate::lanes::Real;
use crate::march::{CAP_HIT_FACTOR, MarchParams, StepCap, TIGHT_STRETCH};
use crate::scene::Scene;
use crate::sdf::{Aabb, Sdf, relocate, simplify, unturn};
use crate::shade::{Lighting, NEAR_SLACK};
use glam::{DMat3, DVec3};
use rayon::prelude::*;
use std::sync::{Arc, Mutex, PoisonError};

/// Rows per band, the unit of work rayon distributes: one row of tiles (a multiple of the
/// packet height). Eight rows make 45 bands at 360 lines, enough for two threads to end
/// within a small fraction of a band of each other.
pub(crate) const BAND_ROWS: usize = super::tiling::TILE_H;

/// A scene compiled for lane type `T` (`f32`: scalar, `f32x8`: SIMD, `f64`: reference).
pub struct Prepared<T: Real> {
    /// The scene it was compiled from (a cheap clone: the tree is shared).
    pub scene: Scene,
    /// Distance.
    pub dist: Eval<T>,
    /// The same without the clamp of coordinates to ±1e12, for points known to lie inside (what
    /// the march, the cones and the normals evaluate while the eye is within 5e11 of `origin`):
    /// the same values there, for less work.
    pub march_dist: Eval<T>,
    /// Material lookup, when the scene has more than one material.
    pub materials: Option<MaterialEval<T>>,
    /// Materials by id.
    pub table: MaterialTable,
    /// Where surfaces can be, in the tree's frame: rays outside it are not marched.
    pub bounds: Aabb,
    /// Whether any material or view needs normals.
    pub needs_normals: bool,
    /// World point the tree was compiled around (the camera's eye at compile time): every
    /// position below — rays, hits, lights, bounds — is relative to it, in the axes `axes`.
    pub origin: DVec3,
    /// The axes the tree was compiled in, as the columns of a rotation (world = origin +
    /// axes·local): the rotation that turns the whole scene, where one does (the tree then turns
    /// no point; the rays are turned instead, once per frame), else the identity.
    pub axes: DMat3,
    /// The scene's lighting with light positions in the tree's frame (`origin`, `axes`).
    pub lighting: Lighting,
    /// Bisection iterations on each hit (the reference renderer's; 0 otherwise).
    pub bisect: u32,
    /// Whether shadows take the penumbra model over the continuous ray
    /// ([`penumbra_reference`](crate::shade::penumbra_reference), the reference renderer's)
    /// rather than the fast estimate.
    pub dense_shadows: bool,
    /// The same tree for one f32 lane, for packets that hand their last lanes back (SIMD only).
    pub single: Option<Eval<f32>>,
    /// Whether tiles are marched as ray streams (lanes refilled as rays stop) rather than packet
    /// by packet: chosen when the tree is large enough that a packet evaluation costs more than
    /// the scalar work of refilling lanes (see `STREAM_MIN_NODES`).
    pub stream: bool,
    /// Whether tiles and blocks that cannot see the scene are filled without rays, and tiles
    /// march the tree pruned for them (off for the reference, which marches everything).
    pub cull: bool,
    /// Nodes of the compiled tree.
    pub nodes: usize,
    /// Whether the tree is 1-Lipschitz (see [`Sdf::lipschitz`]): shadow rays then step over
    /// open-space samples whose outcome that bound already decides.
    pub lipschitz: bool,
    /// Whether steps read the slope of the distance along the ray ([`MarchParams::slopes`]) where
    /// the tree a tile marches has no twist or bend (off for the reference).
    pub slopes: bool,
    /// Whether the tree twists or bends space ([`Sdf::has_warp`]).
    pub warped: bool,
    /// Whether a non-uniform scale or an ellipsoid makes its bound loose ([`Sdf::stretch`] past
    /// [`TIGHT_STRETCH`]).
    pub stretched: bool,
    /// The compiled tree (simplified, in the frame `origin`, `axes`).
    tree: Sdf,
    /// Pruned variants of the tree for the last frame's slack, and the frame's block planes.
    culling: Mutex<(Option<Arc<Variants<T>>>, FramePlanes)>,
    /// The workers' tile batches, kept from frame to frame.
    batches: BatchPool<T>,
    /// Pruning and clipping of shadow and occlusion rays, when the scene has either and finite
    /// bounds.
    pub effects_cull: Option<EffectsCull<T>>,
}

/// What shadow and occlusion rays may skip.
///
/// Soft shadows take the smallest `k·d/t` along the ray, with steps clamped to `max(0.5, t/5)`:
/// wherever the tree is at least `slack = max(0.5, (longest ray + 0.5)/k)`, a point does not
/// lower that minimum below 1 (the visibility is clamped to 1), and within `5·slack` of the
/// start it does not change a step either. So a shadow ray may stop where it leaves the box
/// holding every point below the slack, and may march a tree without the children that are
/// above the slack in the box between the tile's hit points and the light. (Further out, where
/// steps may be longer than the slack, the pruned tree can move later samples, as a neighbouring
/// ray's would be; it never puts a shadow where the model has none.)
///
/// Occlusion samples lie within [`AO_REACH`](crate::shade::AO_REACH) of a hit point along its normal, where the tree is
/// within `AO_REACH` plus the hit's own offset of zero (the tree is 1-Lipschitz): below a slack
/// of [`AO_SLACK`] or more, where the pruned tree equals the full one. So they may use the tree
/// pruned to the box of the tile's hit points grown by `AO_REACH`.
///
/// Near their start, shadow rays may march trees pruned for the smaller [`NEAR_SLACK`] to the
/// box their first stretch crosses (see [`soft_shadow_near`](crate::shade::soft_shadow_near)).
pub struct EffectsCull<T: Real> {
    /// The tree pruned per tile (and light), for `slack`.
    pub variants: Arc<Variants<T>>,
    /// The box outside which the tree is at least the slack.
    pub reach: Aabb,
    /// The tree pruned per tile and light for the first stretch of its shadow rays, at
    /// [`NEAR_SLACK`] (`None`: no shadows).
    pub near: Option<Arc<Variants<T>>>,
}

/// The least slack for occlusion samples: above [`AO_REACH`](crate::shade::AO_REACH) by more than a hit's offset from
/// the surface.
pub(crate) const AO_SLACK: f64 = 0.25;

impl<T: Real> EffectsCull<T> {
    /// For `tree` (in its frame) lit by `lighting` (light positions in that frame too);
    /// `None` without shadows and occlusion, or without finite bounds.
    fn new(tree: &Sdf, lighting: &Lighting, previous: Option<&EffectsCull<T>>) -> Option<Self> {
        let mut span = tree.bounds();
        let slack = match lighting.shadows {
            Some(k) => {
                for l in &lighting.lights {
                    span = span.union(&Aabb { min: l.pos, max: l.pos });
                }
                if k.is_nan() || k <= 0.0 {
                    return None;
                }
                let longest = (span.max - span.min).length() + 0.5;
                // Rounded up to a quarter octave, so that moving lights rarely change it (and the
                // compiled variants) while the reach box stays within 19 % of the needed slack.
                2f64.powf((4.0 * ((longest / k).max(0.5) * 1.001).log2()).ceil() / 4.0)
            }
            None if lighting.ao.is_some() => AO_SLACK,
            None => return None,
        };
        if !span.is_finite() {
            return None;
        }
        let same = previous.filter(|p| p.variants.slack() == slack);
        let variants = same.map_or_else(|| Arc::new(Variants::new(tree, slack, true)), |p| p.variants.clone());
        let reach = same.map_or_else(|| tree.bounds_at(slack), |p| p.reach);
        let near = lighting.shadows.map(|_| match previous.and_then(|p| p.near.as_ref()) {
            Some(n) => n.clone(),
            None if slack == NEAR_SLACK => variants.clone(),
            None => Arc::new(Variants::new(tree, NEAR_SLACK, true)),
        });
        Some(EffectsCull { variants, reach, near })
    }
}

/// Trees deeper than this render on workers with larger stacks (see [`Prepared::render_into`]).
const DEEP_TREE: usize = 64;
/// Stack a tree level may need on a worker: measured, a 900-deep chain of smooth unions
/// overflowed 2 MiB with 32-lane packets; this leaves a wide margin.
const STACK_PER_LEVEL: usize = 16 << 10;

/// Stack for a thread that compiles or evaluates a tree `depth` levels deep.
fn stack_for(depth: usize) -> usize {
    STACK_PER_LEVEL * depth + (2 << 20)
}

/// Runs `f` where a tree `depth` levels deep has stack for its recursion: on this thread, or for
/// deep trees on a scoped thread with a larger stack (here, if that thread cannot start).
fn with_stack_for<R: Send>(depth: usize, f: impl FnOnce() -> R + Send) -> R {
    let mut f = Some(f);
    if depth > DEEP_TREE {
        let done = std::thread::scope(|s| {
            let run = || f.take().map(|f| f());
            let job = std::thread::Builder::new().stack_size(stack_for(depth)).spawn_scoped(s, run);
            job.ok().map(|j| j.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
        });
        if let Some(Some(r)) = done {
            return r;
        }
    }
    match f.take() {
        Some(f) => f(),
        None => unreachable!("the scoped thread ran `f` and returned its result"),
    }
}

/// Smallest tree (nodes after simplification) marched as ray streams. Measured on the 2-core
/// test machine: part 6 (26 nodes) 7 % faster streamed, the showcase 4 %; parts 2 and 4 (1 and 3
/// nodes) 5–9 % slower, their evaluation being cheaper than a refill.
pub const STREAM_MIN_NODES: usize = 12;

impl<T: Real> Prepared<T> {
    /// Simplifies and compiles `scene`'s tree for `T`.
    pub fn new(scene: &Scene) -> Self {
        // Compiling recurses once per level of the tree, with packets in every frame.
        with_stack_for(scene.sdf.depth(), || Self::compiled(scene))
    }

    fn compiled(scene: &Scene) -> Self {
        let origin = scene.camera.eye;
        let (tree, axes) = unturn(&relocate(&simplify(&scene.sdf), -origin));
        let mut lighting = scene.lighting.clone();
        for l in &mut lighting.lights {
            l.pos = axes.transpose() * (l.pos - origin);
        }
        let mut table = MaterialTable::default();
        let materials = compile_materials::<T>(&tree, &scene.default_material, &mut table);
        let needs_normals = table.materials.iter().any(|m| m.needs_normal());
        // Hits are accepted up to ε(t) outside the surface: widen the box by the largest ε.
        let slack = scene.march.bounds_slack();
        let effects_cull = EffectsCull::new(&tree, &lighting, None);
        Prepared {
            scene: scene.clone(),
            dist: compile::<T>(&tree),
            march_dist: compile_unclamped::<T>(&tree),
            materials,
            table,
            bounds: tree.bounds().expand(slack),
            needs_normals,
            origin,
            axes,
            lighting,
            bisect: 0,
            dense_shadows: false,
            single: (T::LANES > 1).then(|| compile::<f32>(&tree)),
            stream: T::LANES > 1 && tree.node_count() >= STREAM_MIN_NODES,
            cull: true,
            nodes: tree.node_count(),
            lipschitz: tree.lipschitz() <= 1.0,
            slopes: true,
            warped: tree.has_warp(),
            stretched: tree.stretch() > TIGHT_STRETCH,
            effects_cull,
            tree,
            culling: Mutex::new((None, FramePlanes::default())),
            batches: Mutex::new(Vec::new()),
        }
    }

    /// How far outside a surface the march may stop or look (hit threshold at `max_dist`, the
    /// normal's offsets, the step cap's candidates, f32 rounding of ray points), rounded up
    /// to a power of two so that nearby frame sizes share pruned variants. (The cap's term was a
    /// pixel's footprint at `max_dist`, left from when a candidate was a hit within it: 32 times
    /// the slack on Part 6 at 1080p, which kept blocks and children live that cannot matter,
    /// 7 % of its frame.)
    fn slack(&self, pixel_angle: f64) -> f64 {
        let m = &self.scene.march;
        let (abs, rel) = m.epsilon_terms(pixel_angle);
        let far = m.max_dist;
        let eps = (abs + rel * far).max(8.0 * f32::EPSILON as f64 * far);
        // A best candidate at the cap is a hit within CAP_HIT_FACTOR thresholds of a surface;
        // a grazing ray closed on one is bisected onto it.
        let cap = if m.step_cap == StepCap::Best { CAP_HIT_FACTOR * eps } else { 0.0 };
        let raw = eps + 2.0 * self.scene.normals.epsilon + cap + 1e-5 * far + 1e-6;
        2f64.powi(raw.log2().ceil() as i32)
    }

    /// Takes `scene` with as little work as possible: when its tree, materials and march
    /// settings are those compiled here (an animated scene whose lights or camera move), only
    /// lighting, camera and background are replaced; otherwise everything is compiled again.
    /// Returns whether it recompiled.
    pub fn update(&mut self, scene: &Scene) -> bool {
        let same = scene.march == self.scene.march
            && scene.normals == self.scene.normals
            && scene.default_material == self.scene.default_material
            && scene.sdf == self.scene.sdf;
        if !same {
            *self = Prepared { bisect: self.bisect, dense_shadows: self.dense_shadows, ..Prepared::new(scene) };
            return true;
        }
        let mut lighting = scene.lighting.clone();
        for l in &mut lighting.lights {
            l.pos = self.axes.transpose() * (l.pos - self.origin);
        }
        self.effects_cull = EffectsCull::new(&self.tree, &lighting, self.effects_cull.as_ref());
        self.lighting = lighting;
        // Pruned variants stay valid: they depend on the tree, not on the camera.
        self.scene.camera = scene.camera;
        self.scene.background = scene.background;
        self.scene.lighting = scene.lighting.clone();
        false
    }

    /// The camera's rays for a `width` × `height` frame in the tree's frame (`origin`, `axes`).
    pub fn rays(&self, width: u32, height: u32) -> RayGen {
        self.scene.camera.rays(width, height).in_frame(self.origin, self.axes)
    }

    /// Renders into `frame` (resized to the options' size, with the options' buffers) on the
    /// current rayon pool.
    pub fn render_into(&self, opts: &RenderOptions, frame: &mut Frame) {
        let depth = self.tree.depth();
        if depth > DEEP_TREE {
            // Each level of the tree is a closure frame holding a few packets: a chain of a
            // thousand smooth blends overflows a default 2 MiB worker stack. Such trees render
            // on workers with room for them (the pool lives for this frame only).
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(rayon::current_num_threads())
                .stack_size(stack_for(depth))
                .build();
            if let Ok(pool) = pool {
                return pool.install(|| self.render_frame(opts, frame));
            }
        }
        self.render_frame(opts, frame)
    }

    fn render_frame(&self, opts: &RenderOptions, frame: &mut Frame) {
        let (w, h) = (opts.width as usize, opts.height as usize);
        // The depth view's ramp spans the frame's own hits, known once every pixel is marched.
        let outputs = if opts.view == View::Depth { Outputs { depth: true, ..opts.outputs } } else { opts.outputs };
        frame.resize(opts.width, opts.height, outputs);
        frame.order = opts.order;
        let rays = self.rays(opts.width, opts.height);
        let mut params = MarchParams::<T>::new(&self.scene.march, rays.pixel_angle);
        params.bisect = self.bisect;
        // The march's points lie within max_dist (at most 1e9) of the eye: while that keeps them
        // inside the clamp's box, its trees skip the clamp.
        let clamped = rays.eye.length() + self.scene.march.max_dist >= 0.5 * MAX_COORD;
        let mut culling = self.culling.lock().unwrap_or_else(PoisonError::into_inner);
        let (variants, planes) = &mut *culling;
        if self.cull {
            let slack = self.slack(rays.pixel_angle);
            if variants.as_ref().is_none_or(|v| v.slack() != slack || v.clamped() != clamped) {
                *variants = Some(Arc::new(Variants::new(&self.tree, slack, clamped)));
            }
            let eye = rays.eye;
            planes.refill(&rays, eye, (w, h), self.scene.march.max_dist, slack);
            if let Some(v) = variants.as_ref() {
                planes.mark(|f| v.visible(f));
            }
        }
        let ctx = BandCtx {
            p: self,
            rays: &rays,
            params: &params,
            view: opts.view,
            order: opts.order,
            cull: variants.as_deref().filter(|_| self.cull).map(|v| (&*planes, v)),
            full: if clamped { &self.dist } else { &self.march_dist },
            phases: opts.phases,
        };
        let bands = h.div_ceil(BAND_ROWS);
        let stats = frame
            .rgba
            .par_chunks_mut(w * 4 * BAND_ROWS)
            .zip(optional_bands(&mut frame.depth, w * BAND_ROWS, bands))
            .zip(optional_bands(&mut frame.steps, w * BAND_ROWS, bands))
            .enumerate()
            .map_init(
                || Scratch::new(&self.batches),
                |scratch, (band, ((rgba, depth), steps))| {
                    let y0 = band * BAND_ROWS;
                    render_band(
                        &ctx,
                        BandOut { y0, rows: BAND_ROWS.min(h - y0), width: w, rgba, depth, steps },
                        scratch,
                    )
                },
            )
            .reduce(Stats::default, |mut a, b| {
                a.add(&b);
                a
            });
        frame.stats = stats;
        frame.stats.depth_range = depth_range(&frame.depth);
        if opts.view == View::Depth {
            grey_by_depth(frame);
        }
    }

    /// Pruned tree variants compiled so far (for statistics).
    pub fn variants_compiled(&self) -> usize {
        let culling = self.culling.lock().unwrap_or_else(PoisonError::into_inner);
        culling.0.as_ref().map_or(0, |v| v.compiled())
    }
}

/// `bands` chunks of `buf`, or as many `None`s when the buffer was not asked for (it is empty).
fn optional_bands<E: Send>(
    buf: &mut [E],
    chunk: usize,
    bands: usize,
) -> impl IndexedParallelIterator<Item = Option<&mut [E]>> {
    let present = if buf.is_empty() { 0 } else { bands };
    buf.par_chunks_mut(chunk.max(1)).map(Some).chain((present..bands).into_par_iter().map(|_| None))
}

/// The nearest and farthest finite depth in `depth` (`None` if there is none).
pub(crate) fn depth_range(depth: &[f32]) -> Option<(f32, f32)> {
    let finite = depth.iter().copied().filter(|d| d.is_finite());
    finite.fold(None, |r, d| Some(r.map_or((d, d), |(lo, hi): (f32, f32)| (lo.min(d), hi.max(d)))))
}

/// Greys the hits of `frame` by depth over the frame's own range: the nearest white, the
/// farthest 10 % grey (so it stays apart from a black background); misses keep the background.
pub(crate) fn grey_by_depth(frame: &mut Frame) {
    let Some((lo, hi)) = frame.stats.depth_range else { return };
    let span = (hi - lo).max(f32::MIN_POSITIVE);
    for (px, &d) in frame.rgba.chunks_exact_mut(4).zip(&frame.depth) {
        if d.is_finite() {
            let g = 1.0 - 0.9 * ((d - lo) / span).clamp(0.0, 1.0);
            let byte = (g * 255.0 + 0.5) as u8;
            px[..3].copy_from_slice(&[byte; 3]);
        }
    }
}
