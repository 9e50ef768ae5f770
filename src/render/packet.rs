//! One packet of a marched tile: normals and colour computed packet-wide for the
//! lanes that hit, then the pixels stored with the frame's counters.

use super::band::{BandOut, PhaseClock, packet_shape};
use super::frame::{heat, to_byte};
use super::{ColorOrder, Phase, Prepared, Stats, View};
use crate::compile::{Eval, TileTree, Variant};
use crate::lanes::{MAX_LANES, Real, V3, set_lanes};
use crate::march::{BatchPacket, MarchParams};
use crate::shade::{
    NearTree, ShadowRays, ambient_occlusion, facing, near_exact_limit, near_reach_limit, normal, penumbra_reference,
    shade_material, soft_shadow_near,
};
use glam::{DMat3, DVec3};
use std::sync::Arc;

/// What every packet of a band shares, made once per band.
#[derive(Clone, Copy)]
pub(crate) struct PacketCtx<'a, T: Real> {
    p: &'a Prepared<T>,
    /// The frame's march constants (each tile's marcher starts from them).
    pub params: &'a MarchParams<T>,
    pub view: View,
    /// The eye in the tree's frame, in lanes.
    pub origin: V3<T>,
    /// The tree's axes by rows (world = axes·local), where they are turned: what turns a normal
    /// back to the world's axes for what shows it (`None`: the world's axes).
    to_world: Option<[[T; 3]; 3]>,
    /// Whether the packet needs normals (its materials or the view).
    normals: bool,
    background: V3<T>,
    /// The byte order of the colour pixels.
    order: ColorOrder,
    /// The background's pixel in that order (a little-endian word).
    pub background_pixel: u32,
    /// The current tile's shadow and occlusion trees (`None`: the full tree for each).
    pub effects: Option<&'a EffectTrees<T>>,
}

impl<'a, T: Real> PacketCtx<'a, T> {
    /// The shared state of the packets of `p` seen from `origin`, shown in `view` with pixels
    /// in `order`.
    pub fn new(
        p: &'a Prepared<T>,
        origin: V3<T>,
        params: &'a MarchParams<T>,
        (view, order): (View, ColorOrder),
    ) -> Self {
        // With fog, rays that miss show the fog's colour (the colour far surfaces fade into).
        let fog = p.lighting.fog.filter(|_| view == View::Color);
        let background = fog.map_or(p.scene.background, |f| f.colour);
        PacketCtx {
            p,
            params,
            view,
            origin,
            to_world: (p.axes != DMat3::IDENTITY).then(|| V3::rows_of_transpose(&p.axes.transpose())),
            normals: (p.needs_normals && view == View::Color) || matches!(view, View::Normals | View::Shadows),
            background: V3::splat(background),
            order,
            background_pixel: order.pixel(background.to_array().map(to_byte)),
            effects: None,
        }
    }
    /// Whether the packets need normals (their materials or the view).
    pub fn needs_normals(&self) -> bool {
        self.normals
    }
    /// The normal `n` (in the tree's frame) in the world's axes.
    #[inline]
    fn world_normal(&self, n: V3<T>) -> V3<T> {
        self.to_world.as_ref().map_or(n, |rows| n.mat_mul(rows))
    }
    /// The same context shading with `effects` (a tile's shadow and occlusion trees).
    pub fn with_effects<'b>(&self, effects: Option<&'b EffectTrees<T>>) -> PacketCtx<'b, T>
    where
        'a: 'b,
    {
        PacketCtx { effects, ..*self }
    }
}

/// A marched packet: the rays' directions and outcomes.
pub(crate) struct Marched<T: Real> {
    /// The rays' directions and outcome, as the tile marcher left them.
    pub rays: BatchPacket<T>,
    /// Lanes inside the image, as bits.
    pub valid: u32,
}

/// The packet `m` whose top-left pixel is `corner`, its normals taken with `dist` (the tile's
/// tree, or that tree pruned to the tile's hit points); shadows and occlusion leave the tile's
/// frustum and use the trees of `ctx.effects`, pruned to the boxes they reach.
#[inline]
pub(crate) fn shade_packet<T: Real>(
    ctx: &PacketCtx<'_, T>,
    dist: &Eval<T>,
    m: Marched<T>,
    corner: (usize, usize),
    out: &mut BandOut<'_>,
    stats: &mut Stats,
    clock: &mut PhaseClock,
) {
    let (p, view) = (ctx.p, ctx.view);
    let march_s = &p.scene.march;
    let half = T::splat(0.5);
    let BatchPacket { dir, t, hit, steps: lane_steps, exhausted } = m.rays;
    let valid = m.valid;
    let hits = T::bitmask(hit) & valid;
    stats.hits += hits.count_ones() as u64;
    stats.exhausted += (T::bitmask(exhausted) & valid).count_ones() as u64;
    // Rays that were not marched took no steps, so the packet's sum is the valid lanes' sum.
    let steps = lane_steps.to_f32_lanes();
    stats.steps += steps[..T::LANES].iter().sum::<f32>() as i32 as u64;
    let mut shown = ctx.background;
    if hits != 0 {
        let pos = ctx.origin + dir * t;
        let mut nrm = V3::<T>::splat(DVec3::ZERO);
        if ctx.normals {
            let (n, e) = normal(dist, pos, &p.scene.normals);
            // With refinement a hit is where the ray enters the solid, so the surface's normal
            // there never faces away; where the gradient does (a crossing at the rim of a sheet
            // thinner than the stencil, whose gradient is the far face's) it is turned around.
            // The article's hits (`d < ε`, outside) keep the gradient: beside a silhouette it
            // does face away, and the article shades it so.
            nrm = if ctx.params.refine { facing(n, dir) } else { n };
            stats.sdf_evals += e as u64 * T::LANES as u64;
            clock.lap(stats, Phase::Normals);
        }
        shown = match view {
            View::Color => {
                let c = V3::select(hit, shade(ctx, (pos, dir), nrm, hit, stats), shown);
                match p.lighting.fog {
                    Some(fog) => fog.apply(c, t, hit),
                    None => c,
                }
            }
            View::Normals => V3::select(hit, (ctx.world_normal(nrm) + V3::splat(DVec3::ONE)) * half, shown),
            View::Shadows => {
                let v = shadow_term(ctx, pos, nrm, hit, stats);
                V3::select(hit, V3::new(v, v, v), shown)
            }
            // Greyed once the whole frame is marched: the ramp spans the frame's own depths.
            View::Depth => shown,
            View::Steps => shown,
        };
        let nan = shown.x.is_nan() | shown.y.is_nan() | shown.z.is_nan();
        stats.nan_pixels += (T::bitmask(nan) & valid).count_ones() as u64;
        shown = V3::select(nan, ctx.background, shown);
        clock.lap(stats, Phase::Shading);
    }
    if view == View::Steps {
        shown = heat(lane_steps * T::splat(1.0 / march_s.max_steps as f64));
    }
    let rgba = if hits == 0 && view != View::Steps {
        // Nothing hit: the background's pixel, without lane arithmetic.
        [ctx.background_pixel; MAX_LANES]
    } else {
        // The colour bytes packed into one number per lane, first + 256·second + 65536·third:
        // exact in f32 (below 2^24).
        let byte = |c: T| (c.clamp(T::zero(), T::one()) * T::splat(255.0) + half).floor();
        let (first, third) = match ctx.order {
            ColorOrder::Rgba => (shown.x, shown.z),
            ColorOrder::Bgra => (shown.z, shown.x),
        };
        let packed = byte(first) + byte(shown.y) * T::splat(256.0) + byte(third) * T::splat(65536.0);
        packed.to_u32_lanes().map(|v| v | 0xff00_0000)
    };
    store_rows::<T, u8, 4>(out.rgba, valid, corner, out.width, |i| rgba[i].to_le_bytes());
    if let Some(depth) = out.depth.as_deref_mut() {
        let d = T::select(hit, t, T::splat(f64::INFINITY)).to_f32_lanes();
        store_rows::<T, f32, 1>(depth, valid, corner, out.width, |i| [d[i]]);
    }
    if let Some(out_steps) = out.steps.as_deref_mut() {
        store_rows::<T, u16, 1>(out_steps, valid, corner, out.width, |i| [steps[i].min(u16::MAX as f32) as u16]);
    }
    clock.lap(stats, Phase::Stores);
}

/// Stores the packet at `corner` into a buffer of `N` elements a pixel: whole packet rows as one
/// slice copy each; lane by lane only for packets cut by the image's edge.
#[inline(always)]
fn store_rows<T: Real, E: Copy, const N: usize>(
    buf: &mut [E],
    valid: u32,
    corner: (usize, usize),
    width: usize,
    lane: impl Fn(usize) -> [E; N],
) {
    let (pw, ph) = packet_shape::<T>();
    if valid == T::LANE_BITS {
        for row in 0..ph {
            let first = ((corner.1 + row) * width + corner.0) * N;
            for (col, dst) in buf[first..first + pw * N].chunks_exact_mut(N).enumerate() {
                dst.copy_from_slice(&lane(row * pw + col));
            }
        }
    } else {
        for i in set_lanes(valid) {
            let first = ((corner.1 + i / pw) * width + corner.0 + i % pw) * N;
            buf[first..first + N].copy_from_slice(&lane(i));
        }
    }
}

/// Most lights whose shadow rays get a tree pruned per tile; lights past it march the full tree.
pub(crate) const MAX_SHADOW_LIGHTS: usize = 8;

/// What a tile's shadow rays march towards each light (the tree pruned to the box between the
/// tile's hit points and the light) and what its occlusion samples evaluate (the tree pruned to
/// the hit points' box grown by the samples' reach); [`TileTree::Empty`]: nothing there can
/// darken them.
pub(crate) struct EffectTrees<T: Real> {
    pub per_light: [TileTree<T>; MAX_SHADOW_LIGHTS],
    /// Per light, the trees for the first stretches of its shadow rays (see [`NearTrees`]).
    pub near: [NearTrees<T>; MAX_SHADOW_LIGHTS],
    pub occlusion: TileTree<T>,
}

impl<T: Real> EffectTrees<T> {
    /// Every shadow ray and occlusion sample uses the full tree.
    pub fn full() -> Self {
        EffectTrees {
            per_light: std::array::from_fn(|_| TileTree::Full),
            near: std::array::from_fn(|_| NearTrees::default()),
            occlusion: TileTree::Full,
        }
    }
}

/// Reaches of the near trees a tile's shadow rays may march, the last two as far as they may
/// go (see [`near_tree_reaches`]): a third of a packet's samples lie within the first eighth of a
/// unit (the steps from the surface grow geometrically), three quarters within two units.
const FIRST_REACHES: [f64; 2] = [0.125, 0.5];

/// Near trees a light may have for a tile.
pub(crate) const NEAR_TREES: usize = FIRST_REACHES.len() + 2;

/// The near trees' reaches for hardness `k`: [`FIRST_REACHES`], then as far as the samples stay
/// the scene tree's ([`near_exact_limit`]), then as far as the model does ([`near_reach_limit`]).
/// On the showcase (k = 12: 2.5 and 6 units, 640×360) the last takes a shadow sample from 25.3
/// nodes to 23.3, every picture compared identical.
pub(crate) fn near_tree_reaches(k: f64) -> [f64; NEAR_TREES] {
    let (exact, model) = (near_exact_limit(k), near_reach_limit(k));
    [FIRST_REACHES[0].min(exact), FIRST_REACHES[1].min(exact), exact, model]
}

/// The near trees of one light for a tile, by increasing reach: each has fewer nodes than the
/// next (and than the light's tree), the others are left out.
pub(crate) struct NearTrees<T: Real> {
    trees: [Option<(Arc<Variant<T>>, f64)>; NEAR_TREES],
}

impl<T: Real> Default for NearTrees<T> {
    fn default() -> Self {
        NearTrees { trees: std::array::from_fn(|_| None) }
    }
}

impl<T: Real> NearTrees<T> {
    /// From `(tree, reach)` by increasing reach, keeping those with fewer nodes than every tree
    /// after them, `far` (the light's tree, of `far_nodes` nodes) last.
    pub fn new(candidates: [(TileTree<T>, f64); NEAR_TREES], far_nodes: usize) -> Self {
        let mut trees: [Option<(Arc<Variant<T>>, f64)>; NEAR_TREES] = std::array::from_fn(|_| None);
        let mut fewest = far_nodes;
        for (slot, (tree, reach)) in trees.iter_mut().zip(candidates).rev() {
            if let TileTree::Pruned(v) = tree
                && v.nodes < fewest
            {
                fewest = v.nodes;
                *slot = Some((v, reach));
            }
        }
        NearTrees { trees }
    }
    /// The trees as [`NearTree`]s, in `out`; returns how many.
    fn as_near<'a>(&'a self, out: &mut [NearTree<'a, T>; NEAR_TREES]) -> usize {
        let mut n = 0;
        for (v, reach) in self.trees.iter().flatten() {
            out[n] = NearTree { dist: &v.dist, reach: *reach };
            n += 1;
        }
        n
    }
}

/// The closure a tile tree stands for (`None`: empty), `full` for the whole tree.
#[inline]
fn tree_eval<'a, T: Real>(tree: &'a TileTree<T>, full: &'a Eval<T>) -> Option<&'a Eval<T>> {
    match tree {
        TileTree::Empty => None,
        TileTree::Full => Some(full),
        TileTree::Pruned(v) => Some(&v.dist),
    }
}

/// Shades the hit lanes of a packet: material lookup, occlusion, each light's shadow once (for
/// the lanes it lights), then each material present in the packet.
fn shade<T: Real>(
    ctx: &PacketCtx<'_, T>,
    (pos, dir): (V3<T>, V3<T>),
    n: V3<T>,
    hit: T::Mask,
    stats: &mut Stats,
) -> V3<T> {
    let p = ctx.p;
    let lighting = &p.lighting;
    let lanes = T::LANES as u64;
    let ids = p.materials.as_ref().map(|m| {
        stats.sdf_evals += lanes;
        m(&pos).1
    });
    let full = TileTree::Full;
    let occlusion_tree = ctx.effects.map_or(&full, |e| &e.occlusion);
    let occlusion = match (lighting.ao, tree_eval(occlusion_tree, &p.dist)) {
        (Some(strength), Some(f)) => {
            let (o, e) = ambient_occlusion(f, pos, n, strength);
            stats.sdf_evals += e as u64 * lanes;
            o
        }
        // Nothing within the samples' reach (or no occlusion): fully open.
        _ => T::one(),
    };
    // Visibility of each light, marched once per packet whatever the number of materials in it,
    // and only on the lanes the light reaches (L·N ≥ 0: the others get no light from it anyway).
    let mut seen = [None::<T>; MAX_SHADOW_LIGHTS];
    let mut shadow = |i: usize, l: &V3<T>| -> T {
        if let Some(Some(v)) = seen.get(i) {
            return *v;
        }
        let v = light_visibility(ctx, pos, n, hit, i, l, stats);
        if let Some(slot) = seen.get_mut(i) {
            *slot = Some(v);
        }
        v
    };
    // Lighting is the same in any axes; a normal-coloured material shows the world's.
    let world_n = ctx.world_normal(n);
    let mut colour = V3::<T>::splat(DVec3::ZERO);
    for (id, m) in p.table.materials.iter().enumerate() {
        let mask = match ids {
            Some(ids) => hit & (ids - T::splat(id as f64)).abs().lt(T::splat(0.5)),
            None if id == 0 => hit,
            None => continue,
        };
        if T::any(mask) {
            let c = shade_material(m, lighting, (pos, n, world_n), -dir, occlusion, &mut shadow);
            colour = V3::select(mask, c, colour);
        }
    }
    colour
}

/// Light `i`'s visibility from the hit points `pos` (normals `n`, direction to the light `l`),
/// by a soft-shadow ray on the lanes the light reaches (1 elsewhere and without shadows).
fn light_visibility<T: Real>(
    ctx: &PacketCtx<'_, T>,
    pos: V3<T>,
    n: V3<T>,
    hit: T::Mask,
    i: usize,
    l: &V3<T>,
    stats: &mut Stats,
) -> T {
    let p = ctx.p;
    let lighting = &p.lighting;
    let Some(k) = lighting.shadows else { return T::one() };
    let full = TileTree::Full;
    let tree = ctx.effects.and_then(|s| s.per_light.get(i)).unwrap_or(&full);
    let Some(f) = tree_eval(tree, &p.dist) else { return T::one() };
    let to_light = V3::<T>::splat(lighting.lights[i].pos) - pos;
    let start = pos + n * T::splat(2e-3);
    let mut reach = to_light.length();
    if let Some(cull) = p.effects_cull.as_ref().filter(|_| p.cull) {
        // Past the box where the tree is below the shadow slack nothing darkens the ray; the
        // tile's tree, pruned to the box the rays cross, is below it in a smaller box still.
        reach = reach.min(cull.reach.exit_lanes(&start, l));
        if let TileTree::Pruned(v) = tree {
            reach = reach.min(v.reach.exit_lanes(&start, l));
        }
    }
    let rays =
        ShadowRays { start, dir: *l, max_t: reach, k, active: hit & l.dot(n).ge(T::zero()), lipschitz: p.lipschitz };
    let (v, e) = if p.dense_shadows {
        penumbra_reference(f, &rays)
    } else {
        let mut near = [NearTree { dist: f, reach: 0.0 }; NEAR_TREES];
        let count = ctx.effects.and_then(|s| s.near.get(i)).map_or(0, |n| n.as_near(&mut near));
        soft_shadow_near(&near[..count], f, &rays)
    };
    stats.sdf_evals += e as u64 * T::LANES as u64;
    v
}

/// The shadows view: each hit point's mean visibility over the lights, where a light that does
/// not reach the surface (L·N < 0) counts as hidden.
fn shadow_term<T: Real>(ctx: &PacketCtx<'_, T>, pos: V3<T>, n: V3<T>, hit: T::Mask, stats: &mut Stats) -> T {
    let lights = &ctx.p.lighting.lights;
    let mut sum = T::zero();
    for (i, light) in lights.iter().enumerate() {
        let l = (V3::<T>::splat(light.pos) - pos).normalize_or_zero();
        let v = light_visibility(ctx, pos, n, hit, i, &l, stats);
        sum = sum + T::select(l.dot(n).ge(T::zero()), v, T::zero());
    }
    sum * T::splat(1.0 / lights.len().max(1) as f64)
}
