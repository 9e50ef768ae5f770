//! One band of rows, tile by tile: tiles and 8×8 blocks whose frustum cannot reach the scene
//! are filled with the background; the rest get the tree pruned for their tile, the cone
//! pre-pass, then their packets generated and clipped to that tree's bounds, marched — each packet
//! on its own, or the whole tile as one ray stream ([`Prepared::stream`]) — and handed to
//! [`packet`](super::packet) for shading.

use super::cull::FramePlanes;
use super::packet::{EffectTrees, Marched, NearTrees, PacketCtx, near_tree_reaches, shade_packet};
use super::prepared::EffectsCull;
use super::tiling::{BLOCK, MAX_CONES, TILE_W, cone_cell, cone_index, tile_cones};
use super::{ColorOrder, Phase, Prepared, Stats, View};
use crate::camera::{LaneRays, RayGen};
use crate::compile::{Eval, TileTree, Variants};
use crate::lanes::{Real, V3};
use crate::march::{MarchParams, MarchSettings, RayBatch, Strategy, TileMarcher, cone_starts, refill_wait};
use crate::sdf::{Aabb, Ball, RayClip};
use crate::shade::AO_REACH;
use glam::DVec3;
use std::sync::{Mutex, PoisonError};
use std::time::Instant;

/// The box holding the first `reach` of every ray from a point of `starts` towards `light`: a
/// point `t` along the ray from `s` is `s + (light − s)·σ` with `σ = t/|light − s|`, at most
/// `σ_max = reach / (the box's distance to the light)`, so it lies between the box and the box
/// moved `σ_max` of the way to the light. (Grown by 10⁻³ for the rounding of the rays' points.)
fn first_stretch(starts: &Aabb, light: DVec3, reach: f64) -> Aabb {
    let (nearest, _) = starts.distance_range(light);
    let sigma = if nearest > reach { reach / nearest } else { 1.0 };
    let moved =
        Aabb { min: starts.min * (1.0 - sigma) + light * sigma, max: starts.max * (1.0 - sigma) + light * sigma };
    starts.union(&moved).expand(1e-3)
}

/// Packet footprint in pixels for a lane type: 8×4 for 32 lanes, 4×4 for sixteen, 4×2 for
/// eight, 1×1 for one (a packet always lies inside one 8×8 block).
#[inline]
pub(crate) fn packet_shape<T: Real>() -> (usize, usize) {
    match T::LANES {
        32 => (8, 4),
        16 => (4, 4),
        8 => (4, 2),
        n => (n, 1),
    }
}

/// One band's slices of the frame's buffers, and where the band lies.
pub(crate) struct BandOut<'a> {
    /// First row of the band in the frame.
    pub y0: usize,
    /// Rows in the band (the last band of a frame may be short).
    pub rows: usize,
    /// Frame width.
    pub width: usize,
    /// Colour, 4 bytes a pixel.
    pub rgba: &'a mut [u8],
    /// Depth (∞ where nothing was hit), when asked for.
    pub depth: Option<&'a mut [f32]>,
    /// Marching steps, when asked for.
    pub steps: Option<&'a mut [u16]>,
}

impl BandOut<'_> {
    /// The lanes of the packet at `corner` (column in the frame, row in the band) that lie
    /// inside the image, as bits.
    #[inline]
    pub fn inside<T: Real>(&self, (px, py): (usize, usize)) -> u32 {
        let (pw, ph) = packet_shape::<T>();
        if px + pw <= self.width && py + ph <= self.rows {
            return T::LANE_BITS;
        }
        (0..T::LANES).filter(|&i| px + i % pw < self.width && py + i / pw < self.rows).fold(0, |a, i| a | 1 << i)
    }

    /// Fills columns `x0..x1` of every row with the background (`pixel`, a little-endian word in
    /// the frame's byte order), infinite depth and no steps.
    pub fn fill(&mut self, (x0, x1): (usize, usize), pixel: u32) {
        let x1 = x1.min(self.width);
        if x0 >= x1 {
            return;
        }
        // Pixel by pixel in a loop the compiler turns into wide stores: as fast as the buffer
        // fill `bench` measures, where a memcpy of a tile-wide piece a call cost 4 % of Part 6's
        // 1080p frame (perf).
        let px = pixel.to_le_bytes();
        for row in 0..self.rows {
            let (a, b) = (row * self.width + x0, row * self.width + x1);
            for dst in self.rgba[a * 4..b * 4].chunks_exact_mut(4) {
                dst.copy_from_slice(&px);
            }
            if let Some(depth) = self.depth.as_deref_mut() {
                depth[a..b].fill(f32::INFINITY);
            }
            if let Some(steps) = self.steps.as_deref_mut() {
                steps[a..b].fill(0);
            }
        }
    }
}

/// Attributes wall time to phases, when asked to: each [`lap`](Self::lap) charges the time since
/// the previous one to a phase.
pub(crate) struct PhaseClock {
    last: Option<Instant>,
}

impl PhaseClock {
    /// A clock that reads the time only when `on`.
    pub fn new(on: bool) -> Self {
        PhaseClock { last: on.then(Instant::now) }
    }
    /// Charges the time since the last lap to `phase`.
    #[inline]
    pub fn lap(&mut self, stats: &mut Stats, phase: Phase) {
        if let Some(last) = self.last {
            let now = Instant::now();
            stats.phase_ms[phase as usize] += (now - last).as_secs_f64() * 1e3;
            self.last = Some(now);
        }
    }
}

/// What the tiles of a band share.
pub(crate) struct BandCtx<'a, T: Real> {
    pub p: &'a Prepared<T>,
    pub rays: &'a RayGen,
    pub params: &'a MarchParams<T>,
    pub view: View,
    /// The byte order of the colour pixels.
    pub order: ColorOrder,
    /// Frustum planes of the frame's blocks, and the tree's pruned variants (`None`: no culling).
    pub cull: Option<(&'a FramePlanes, &'a Variants<T>)>,
    /// The full tree as the frame's march evaluates it (without the clamp where its points lie
    /// inside the clamp's box, see [`Prepared::march_dist`]).
    pub full: &'a Eval<T>,
    /// Whether to time phases.
    pub phases: bool,
}

/// The tree one tile marches, borrowed from the prepared scene or a pruned variant, and the
/// box its rays and cones are clipped to.
struct Tree<'a, T: Real> {
    dist: &'a Eval<T>,
    single: Option<&'a Eval<f32>>,
    nodes: u64,
    /// Twists or bends space: its rays' steps do not read the distance's slope.
    warped: bool,
    /// Stretched by a non-uniform scale or an ellipsoid: its rays' looks do not aim at dips.
    stretched: bool,
    /// The box the rays are clipped to (`None`: not clipped), and the same relative to the eye.
    clip_box: Option<Aabb>,
    clip: Option<RayClip<T>>,
    /// The distances from the eye between which the cones march.
    cone_range: (f64, f64),
}

/// What a band's tiles share once the band starts.
struct Band<'a, T: Real> {
    p: &'a Prepared<T>,
    packets: PacketCtx<'a, T>,
    /// The eye in the tree's frame.
    origin: DVec3,
    /// The camera's constants in the lane type, converted once per band.
    dirs: LaneRays<T>,
    /// How far hit points may lie off the surface (the frame's culling slack).
    slack: f64,
    /// Where a packet is wider than a cone cell: its lanes in the left cell.
    left_cell: T::Mask,
    /// The frame's pruned variants of the tree (`None`: no culling).
    variants: Option<&'a Variants<T>>,
}

impl<T: Real> Band<'_, T> {
    /// The pruning of shadow and occlusion rays, where this band's packets shade with them.
    fn effects_cull(&self) -> Option<&EffectsCull<T>> {
        let p = self.p;
        p.effects_cull.as_ref().filter(|_| p.cull && matches!(self.packets.view, View::Color | View::Shadows))
    }

    /// The box of the hit points of the first `rays` rays of `b`, where culling is on and a
    /// normal tree or effect trees will use it (`None`: no hit, or nothing uses it).
    fn hit_box(&self, b: &RayBatch<T>, rays: usize) -> Option<Aabb> {
        if self.variants.is_none() || !(self.effects_cull().is_some() || self.packets.needs_normals()) {
            return None;
        }
        Some(b.hit_box(rays, self.origin)).filter(|h| !h.is_empty())
    }

    /// The tree the normals of a tile's hits are taken with: the tree pruned to the hit points'
    /// box grown by the frame's slack (it holds every offset point of the normal's stencil, and
    /// those lie below the slack, so what was dropped never decides their values: the normals
    /// are the tile tree's, bit for bit, with fewer nodes evaluated). `None`: the tile's own tree.
    fn normal_tree(&self, hits: Option<&Aabb>) -> Option<TileTree<T>> {
        let (variants, hits) = (self.variants?, hits?);
        if !self.packets.needs_normals() {
            return None;
        }
        match variants.for_box(&hits.expand(self.slack)) {
            tree @ TileTree::Pruned(_) => Some(tree),
            _ => None,
        }
    }

    /// The trees the shadow rays (light by light) and the occlusion samples of the tile whose
    /// hit points lie in `hits` use; `None` where the scene has neither, nothing is culled or
    /// nothing was hit.
    fn effect_trees(&self, hits: Option<&Aabb>) -> Option<EffectTrees<T>> {
        let p = self.p;
        let cull = self.effects_cull()?;
        let hits = hits?;
        let mut trees = EffectTrees::full();
        // Hit points lie within the frame's slack of a surface (see `EffectsCull`).
        if p.lighting.ao.is_some() && AO_REACH + 2.0 * self.slack < cull.variants.slack() {
            let reach = hits.expand(AO_REACH + self.slack);
            trees.occlusion = cull.variants.for_box(&reach);
        }
        if let Some(k) = p.lighting.shadows {
            // Shadow rays start 2e-3 off the (refined) hit points and end at their light.
            let starts = hits.expand(2e-3 + self.slack);
            let reaches = near_tree_reaches(k);
            let lights = trees.per_light.iter_mut().zip(&mut trees.near).zip(&p.lighting.lights);
            for ((tree, near), light) in lights {
                let region = starts.union(&Aabb { min: light.pos, max: light.pos });
                *tree = cull.variants.for_box(&region);
                let far_nodes = match &*tree {
                    TileTree::Empty => continue,
                    TileTree::Full => p.nodes,
                    TileTree::Pruned(v) => v.nodes,
                };
                if let Some(near_variants) = &cull.near {
                    let candidates =
                        reaches.map(|reach| (near_variants.for_box(&first_stretch(&starts, light.pos, reach)), reach));
                    *near = NearTrees::new(candidates, far_nodes);
                }
            }
        }
        Some(trees)
    }

    /// The rays of the packet at `(px, py)` of `tile`: directions, and each lane's interval
    /// clipped to the tile tree's bounds and to `[min_dist, max_dist)`, starting no earlier than where
    /// its cone stopped. Lanes whose interval is empty never march.
    #[inline(always)]
    fn packet_rays(&self, tree: &Tree<'_, T>, tile: &Tile, (px, py): (usize, usize), y0: usize) -> (V3<T>, T, T) {
        let m = &self.p.scene.march;
        let cell = cone_cell::<T>();
        let k = cone_index(cell, px - tile.x0, py);
        let cone_start = if packet_shape::<T>().0 > cell.0 {
            T::select(self.left_cell, T::splat(tile.cones[k]), T::splat(tile.cones[k + 1]))
        } else {
            T::splat(tile.cones[k])
        };
        let dir = self.dirs.dirs((px as f64, (y0 + py) as f64));
        let (b0, b1) = match &tree.clip {
            Some(clip) => clip.interval(&dir),
            None => (T::zero(), T::splat(f64::INFINITY)),
        };
        (dir, b0.max(T::splat(m.min_dist)).max(cone_start), b1.min(T::splat(m.max_dist)))
    }
}

/// A tile's columns `x0..x1`, the blocks of it that can see the scene, and its cone starts.
struct Tile {
    x0: usize,
    x1: usize,
    /// Bit `k`: block `k` (8 pixels wide, from `x0`) can see the scene.
    live: u32,
    cones: [f64; MAX_CONES],
}

impl Tile {
    /// Top-left pixels (column in the frame, row in the band) of the tile's packets in live
    /// blocks for lane type `T`, row by row.
    fn packets<T: Real>(&self, rows: usize) -> impl Iterator<Item = (usize, usize)> + use<T> {
        let (x0, x1, live, (pw, ph)) = (self.x0, self.x1, self.live, packet_shape::<T>());
        (0..rows).step_by(ph).flat_map(move |py| {
            (x0..x1).step_by(pw).filter(move |px| live >> ((px - x0) / BLOCK) & 1 == 1).map(move |px| (px, py))
        })
    }
}

/// Tile batches kept between frames ([`Scratch`] takes them and gives them back).
pub(crate) type BatchPool<T> = Mutex<Vec<Box<RayBatch<T>>>>;

/// What a worker's bands reuse: the tile's rays and outcomes (15 KB of them with 16 lanes),
/// taken from the pool on the first tile that has rays and given back when the worker is done,
/// so a band neither zeroes one nor a frame allocates one.
pub(crate) struct Scratch<'a, T: Real> {
    pool: &'a BatchPool<T>,
    batch: Option<Box<RayBatch<T>>>,
}

impl<'a, T: Real> Scratch<'a, T> {
    /// Scratch drawing on `pool`.
    pub fn new(pool: &'a BatchPool<T>) -> Self {
        Scratch { pool, batch: None }
    }

    fn batch(&mut self) -> &mut RayBatch<T> {
        let pool = self.pool;
        self.batch.get_or_insert_with(|| pool.lock().unwrap_or_else(PoisonError::into_inner).pop().unwrap_or_default())
    }
}

impl<T: Real> Drop for Scratch<'_, T> {
    fn drop(&mut self) {
        if let Some(b) = self.batch.take() {
            self.pool.lock().unwrap_or_else(PoisonError::into_inner).push(b);
        }
    }
}

/// Renders one band (see the module comment), reusing `scratch`.
pub(crate) fn render_band<T: Real>(ctx: &BandCtx<'_, T>, mut out: BandOut<'_>, scratch: &mut Scratch<'_, T>) -> Stats {
    let mut stats = Stats::default();
    let mut clock = PhaseClock::new(ctx.phases);
    let (p, rays) = (ctx.p, ctx.rays);
    let march_s = &p.scene.march;
    // The rays are in the tree's frame: positions are offsets from the point the tree was
    // compiled around, in its axes.
    let origin = rays.eye;
    let pw = packet_shape::<T>().0;
    let band = Band {
        p,
        packets: PacketCtx::new(p, V3::splat(origin), ctx.params, (ctx.view, ctx.order)),
        origin,
        dirs: rays.lanes(T::from_lanes(|i| (i % pw) as f64), T::from_lanes(|i| (i / pw) as f64)),
        slack: ctx.cull.map_or(0.0, |(planes, _)| planes.slack()),
        left_cell: T::mask_from_bits((0..T::LANES).filter(|i| i % pw < cone_cell::<T>().0).fold(0, |a, i| a | 1 << i)),
        variants: ctx.cull.map(|(_, v)| v),
    };
    let background = band.packets.background_pixel;
    stats.rays += (out.width * out.rows) as u64;
    let by = out.y0 / BLOCK;
    // Rays are clipped to the scene bounds: then a tile evaluates its tree only where its frustum
    // crosses them.
    let clip_box = march_s.bounds.then_some(&p.bounds);
    // Columns of dead blocks not yet filled: runs of them are filled at once.
    let mut dead = (0, 0);
    for tx in (0..out.width).step_by(TILE_W) {
        let mut tile = Tile { x0: tx, x1: (tx + TILE_W).min(out.width), live: 0, cones: [march_s.min_dist; MAX_CONES] };
        let blocks = tile.x1.div_ceil(BLOCK) - tx / BLOCK;
        let (live, tree) = cull_tile(ctx.cull, clip_box, (tx / BLOCK, blocks), by);
        tile.live = live;
        // Dead blocks: the background, with no ray made.
        clock.lap(&mut stats, Phase::Setup);
        for k in 0..blocks {
            let (x0, x1) = (tx + k * BLOCK, (tx + (k + 1) * BLOCK).min(out.width));
            if tile.live >> k & 1 == 1 {
                out.fill(dead, background);
                dead = (x1, x1);
            } else {
                stats.culled += (x1 - x0) as u64 * out.rows as u64;
                dead.1 = x1;
            }
        }
        clock.lap(&mut stats, Phase::Stores);
        if tile.live == 0 {
            continue;
        }
        let (dist, single, nodes, warped, stretched, kept) = match &tree {
            TileTree::Pruned(v) => (&v.dist, v.single.as_ref(), v.nodes, v.warped, v.stretched, Some(v.bounds)),
            _ => (ctx.full, p.single.as_ref(), p.nodes, p.warped, p.stretched, None),
        };
        // A pruned tile sees only its tree's surfaces (what was dropped lies outside its
        // frustum): its rays and cones are clipped to that tree's bounds.
        let clip_box = clip_box.map(|b| kept.map_or(*b, |k| k.expand(march_s.bounds_slack()).intersect(b)));
        let tree = Tree {
            dist,
            single,
            nodes: nodes as u64,
            warped,
            stretched,
            clip_box,
            clip: clip_box.map(|b| b.clip_from(origin)),
            cone_range: clip_box.map_or((march_s.min_dist, march_s.max_dist), |b| cone_range(&b, origin, march_s)),
        };
        if march_s.cone {
            let (cones, n) = tile_cones(rays, (tx, out.y0), cone_cell::<T>());
            let (bounds, range) = (tree.clip_box.as_ref(), tree.cone_range);
            let evals = cone_starts(tree.dist, origin, &cones[..n], bounds, range, &mut tile.cones);
            stats.sdf_evals += evals as u64 * T::LANES as u64;
        }
        clock.lap(&mut stats, Phase::Cone);
        let batch = scratch.batch();
        march_tile(&band, &tree, &tile, batch, &mut out, &mut stats, &mut clock);
    }
    out.fill(dead, background);
    clock.lap(&mut stats, Phase::Stores);
    stats
}

/// The distances from `origin` between which cones march inside the box `b`: every point nearer
/// the eye than the box lies outside it, every point farther than its farthest corner too, and
/// the rays are clipped to it.
fn cone_range(b: &Aabb, origin: DVec3, m: &MarchSettings) -> (f64, f64) {
    let (near, far) = b.distance_range(origin);
    (m.min_dist.max(near), m.max_dist.min(far))
}

/// Which of the `blocks` blocks of a tile (block columns from `bx0`, block row `by`) can see the
/// scene, as bits, and the tree to march there ([`TileTree::Empty`]: none can). Where the rays
/// are clipped to `clip`, the tree is also pruned by intervals over the ball holding the
/// frustum's part of it (grown by the slack, for normals' offsets).
fn cull_tile<T: Real>(
    cull: Option<(&FramePlanes, &Variants<T>)>,
    clip: Option<&Aabb>,
    (bx0, blocks): (usize, usize),
    by: usize,
) -> (u32, TileTree<T>) {
    let Some((planes, variants)) = cull else { return ((1 << blocks) - 1, TileTree::Full) };
    // A block's frustum is the tile's but for its two column planes, and planes are tested one
    // at a time: a block whose column, or a tile whose row, cannot see the scene is dead, and
    // so is a tile whose frustum (all its planes together) cannot.
    let live = (0..blocks).filter(|&k| planes.column_sees(bx0 + k)).fold(0, |a, k| a | 1 << k);
    if live == 0 || !planes.row_sees(by) {
        return (0, TileTree::Empty);
    }
    let whole = planes.frustum((bx0, bx0 + blocks), (by, by + 1));
    if !variants.visible(&whole) {
        return (0, TileTree::Empty);
    }
    let ball = clip.and_then(|b| Ball::around(&whole.clip(b))).map(|b| Ball { radius: b.radius + planes.slack(), ..b });
    match variants.for_region(&whole, ball) {
        TileTree::Empty => (0, TileTree::Empty),
        tree => (live, tree),
    }
}

/// The tile's rays generated packet-wide into `b`, marched by the tile marcher (packets or one
/// stream, as the tree's size chose), then shaded packet by packet.
fn march_tile<T: Real>(
    band: &Band<'_, T>,
    tree: &Tree<'_, T>,
    tile: &Tile,
    b: &mut RayBatch<T>,
    out: &mut BandOut<'_>,
    stats: &mut Stats,
    clock: &mut PhaseClock,
) {
    let mut rays = 0;
    for corner in tile.packets::<T>(out.rows) {
        let (dir, t0, t1) = band.packet_rays(tree, tile, corner, out.y0);
        b.start(rays, &dir, t0, t1, out.inside::<T>(corner));
        rays += T::LANES;
    }
    clock.lap(stats, Phase::Setup);
    let strategy = if band.p.stream { Strategy::Stream } else { Strategy::Packets };
    // A tile whose pruned tree dropped the scene's warps reads slopes like any other.
    let params = MarchParams {
        slopes: band.p.slopes && !tree.warped,
        aim_dips: !tree.stretched,
        refill_wait: refill_wait(tree.nodes as f64),
        ..*band.packets.params
    };
    let marcher = TileMarcher { dist: tree.dist, single: tree.single, origin: band.origin, params: &params, strategy };
    let cost = marcher.march(b, rays);
    stats.sdf_evals += cost.evals;
    stats.lane_slots += cost.lane_slots;
    stats.node_evals += cost.lane_slots * tree.nodes;
    clock.lap(stats, Phase::March);
    let hits = band.hit_box(b, rays);
    let normal_tree = band.normal_tree(hits.as_ref());
    // Both trees are exact at the stencil's points: the smaller one is evaluated.
    let normal_dist = match &normal_tree {
        Some(TileTree::Pruned(v)) if (v.nodes as u64) < tree.nodes => &v.dist,
        _ => tree.dist,
    };
    let effects = band.effect_trees(hits.as_ref());
    let ctx = band.packets.with_effects(effects.as_ref());
    clock.lap(stats, Phase::Normals);
    for (k, corner) in tile.packets::<T>(out.rows).enumerate() {
        let m = Marched { rays: b.packet(k * T::LANES), valid: out.inside::<T>(corner) };
        shade_packet(&ctx, normal_dist, m, corner, out, stats, clock);
    }
}
