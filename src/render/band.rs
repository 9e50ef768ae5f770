//! One band of rows, tile by tile: the cone pre-pass, then the tile's packets generated and
//! clipped to the scene bounds, marched — each packet on its own, or the whole tile as one ray
//! stream ([`Prepared::stream`]) — and handed to [`packet`](super::packet) for shading.

use super::packet::{Marched, PacketCtx, shade_packet};
use super::{Prepared, Stats, View};
use crate::camera::{LaneRays, RayGen};
use crate::lanes::{Real, V3};
use crate::march::{CONES, MarchParams, MarchResult, RayBatch, TILE_W, cone_index, cone_starts, march, march_stream};
use crate::sdf::RayClip;
use glam::DVec3;

/// Packet footprint in pixels for a lane type: 4×2 for eight lanes, 1×1 for one.
#[inline]
pub(crate) fn packet_shape<T: Real>() -> (usize, usize) {
    match T::LANES {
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
    /// Depth (∞ where nothing was hit).
    pub depth: &'a mut [f32],
    /// Marching steps.
    pub steps: &'a mut [u16],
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
}

/// What the tiles of a band share.
struct BandCtx<'a, T: Real> {
    p: &'a Prepared<T>,
    packets: PacketCtx<'a, T>,
    /// The camera-relative eye.
    origin: DVec3,
    /// Settings for rays handed to the f32 closure.
    single: MarchParams<f32>,
    /// The camera's and the bounds' constants in the lane type, converted once per band.
    dirs: LaneRays<T>,
    clip: Option<RayClip<T>>,
}

impl<T: Real> BandCtx<'_, T> {
    /// The rays of the packet at `(px, py)` of `tile`: directions, and each lane's interval
    /// clipped to the scene bounds and to `[min_dist, max_dist)`, starting no earlier than where
    /// its cone stopped. Lanes whose interval is empty never march.
    #[inline(always)]
    fn packet_rays(&self, tile: &Tile, cones: &[f64; CONES], (px, py): (usize, usize), y0: usize) -> (V3<T>, T, T) {
        let m = &self.p.scene.march;
        let cone_start = T::splat(cones[cone_index(px - tile.x0, py)]);
        let dir = self.dirs.dirs((px as f64, (y0 + py) as f64));
        let (b0, b1) = match &self.clip {
            Some(clip) => clip.interval(&dir),
            None => (T::zero(), T::splat(f64::INFINITY)),
        };
        (dir, b0.max(T::splat(m.min_dist)).max(cone_start), b1.min(T::splat(m.max_dist)))
    }
}

/// Renders one band (see the module comment).
pub(crate) fn render_band<T: Real>(
    p: &Prepared<T>,
    rays: &RayGen,
    params: &MarchParams<T>,
    view: View,
    mut out: BandOut<'_>,
) -> Stats {
    let mut stats = Stats::default();
    let march_s = &p.scene.march;
    // Camera-relative: positions are offsets from the point the tree was compiled around.
    let origin = rays.eye - p.origin;
    let mut single = MarchParams::<f32>::new(march_s, rays.pixel_angle);
    single.bisect = params.bisect;
    let pw = packet_shape::<T>().0;
    let band = BandCtx {
        p,
        packets: PacketCtx::new(p, V3::splat(origin), params, view),
        origin,
        single,
        dirs: rays.lanes(T::from_lanes(|i| (i % pw) as f64), T::from_lanes(|i| (i / pw) as f64)),
        clip: march_s.bounds.then(|| p.bounds.clip_from(origin)),
    };
    // On the stack, made once per band and only when streaming.
    let mut batch: Option<RayBatch<T>> = None;
    for tx in (0..out.width).step_by(TILE_W) {
        let cones = if march_s.cone {
            let (starts, evals) =
                cone_starts(&p.dist, rays, origin, (tx, out.y0), (march_s.min_dist, march_s.max_dist));
            stats.sdf_evals += evals as u64 * T::LANES as u64;
            starts
        } else {
            [march_s.min_dist; CONES]
        };
        let tile = Tile { x0: tx, x1: (tx + TILE_W).min(out.width) };
        if p.stream {
            let batch = batch.get_or_insert_with(RayBatch::default);
            stream_tile(&band, &tile, &cones, batch, &mut out, &mut stats);
        } else {
            packet_tile(&band, &tile, &cones, &mut out, &mut stats);
        }
    }
    stats
}

/// A tile's columns, `x0..x1`.
struct Tile {
    x0: usize,
    x1: usize,
}

impl Tile {
    /// Top-left pixels (column in the frame, row in the band) of the tile's packets for lane type
    /// `T`, row by row.
    fn packets<T: Real>(&self, rows: usize) -> impl Iterator<Item = (usize, usize)> + use<T> {
        let (x0, x1, (pw, ph)) = (self.x0, self.x1, packet_shape::<T>());
        (0..rows).step_by(ph).flat_map(move |py| (x0..x1).step_by(pw).map(move |px| (px, py)))
    }
}

/// The tile packet by packet, each marched until its last lane stops (or hands it back).
fn packet_tile<T: Real>(
    band: &BandCtx<'_, T>,
    tile: &Tile,
    cones: &[f64; CONES],
    out: &mut BandOut<'_>,
    stats: &mut Stats,
) {
    let (p, ctx) = (band.p, &band.packets);
    for corner in tile.packets::<T>(out.rows) {
        let (dir, t0, t1) = band.packet_rays(tile, cones, corner, out.y0);
        let valid = out.inside::<T>(corner);
        let active = t0.lt(t1) & T::mask_from_bits(valid);
        let mut res = if T::any(active) {
            march(&p.dist, &ctx.origin, &dir, t0, t1, active, ctx.params)
        } else {
            MarchResult::nothing(t0)
        };
        if T::any(res.pending) {
            finish_lanes(p, &mut res, band.origin, &dir, t1, &band.single, stats);
        }
        stats.sdf_evals += res.evals as u64 * T::LANES as u64;
        stats.lane_slots += res.evals as u64 * T::LANES as u64;
        let (t, hit, steps, exhausted) = (res.t, res.hit, res.steps, res.exhausted);
        shade_packet(ctx, Marched { dir, t, hit, steps, exhausted, valid, refine: false }, corner, out, stats);
    }
}

/// The tile as one ray stream: every ray generated packet-wide into `b`, the open ones marched
/// with lane refill, the hand-backs finished one by one, then the packets shaded.
fn stream_tile<T: Real>(
    band: &BandCtx<'_, T>,
    tile: &Tile,
    cones: &[f64; CONES],
    b: &mut RayBatch<T>,
    out: &mut BandOut<'_>,
    stats: &mut Stats,
) {
    let (p, ctx) = (band.p, &band.packets);
    b.queued = 0;
    for (k, corner) in tile.packets::<T>(out.rows).enumerate() {
        let base = k * T::LANES;
        let (dir, t0, t1) = band.packet_rays(tile, cones, corner, out.y0);
        dir.x.write_lanes(&mut b.dir[0][base..]);
        dir.y.write_lanes(&mut b.dir[1][base..]);
        dir.z.write_lanes(&mut b.dir[2][base..]);
        t0.write_lanes(&mut b.t[base..]);
        t1.write_lanes(&mut b.t1[base..]);
        T::zero().write_lanes(&mut b.steps[base..]);
        T::zero().write_lanes(&mut b.hit[base..]);
        T::zero().write_lanes(&mut b.exhausted[base..]);
        let open = T::bitmask(t0.lt(t1)) & out.inside::<T>(corner);
        for i in (0..T::LANES).filter(|&i| open >> i & 1 == 1) {
            b.queue[b.queued] = (base + i) as u16;
            b.queued += 1;
        }
    }
    let st = march_stream(&p.dist, &ctx.origin, b, ctx.params);
    stats.sdf_evals += st.evals as u64 * T::LANES as u64;
    stats.lane_slots += st.evals as u64 * T::LANES as u64;
    for &r in &st.pending[..st.pending_count] {
        finish_ray(p, b, r as usize, band.origin, &band.single, stats);
    }
    for (k, corner) in tile.packets::<T>(out.rows).enumerate() {
        let m = Marched::from_batch(b, k * T::LANES, out.inside::<T>(corner));
        shade_packet(ctx, m, corner, out, stats);
    }
}

/// Finishes ray `r`, handed back by the stream (refinement follows with its packet).
fn finish_ray<T: Real>(
    p: &Prepared<T>,
    b: &mut RayBatch<T>,
    r: usize,
    origin: DVec3,
    params: &MarchParams<f32>,
    stats: &mut Stats,
) {
    let dir = DVec3::new(b.dir[0][r].into(), b.dir[1][r].into(), b.dir[2][r].into());
    let params = MarchParams { refine: false, bisect: 0, ..*params };
    let (t, taken) = (b.t[r].into(), b.steps[r].into());
    let Some(res) = finish_one(p, origin, dir, (t, b.t1[r].into()), taken, &params, stats) else { return };
    b.t[r] = T::Elem::from(res.t);
    b.steps[r] = T::Elem::from((taken + res.steps as f64) as f32);
    b.hit[r] = T::Elem::from(res.hit as u8 as f32);
    b.exhausted[r] = T::Elem::from(res.exhausted as u8 as f32);
}

/// Marches one handed-back ray on with the f32 closure from `t.0` to `t.1`, with the steps it has
/// left after `taken`; `None` when there is no f32 closure (no lane type hands rays back then).
fn finish_one<T: Real>(
    p: &Prepared<T>,
    origin: DVec3,
    dir: DVec3,
    (t0, t1): (f64, f64),
    taken: f64,
    params: &MarchParams<f32>,
    stats: &mut Stats,
) -> Option<MarchResult<f32>> {
    let single = p.single.as_ref()?;
    let m = MarchParams { max_steps: params.max_steps.saturating_sub(taken as u32).max(1), ..*params };
    let d = V3::new(dir.x as f32, dir.y as f32, dir.z as f32);
    let res = march(single, &V3::<f32>::splat(origin), &d, t0 as f32, t1 as f32, true, &m);
    stats.sdf_evals += res.evals as u64;
    stats.lane_slots += res.evals as u64;
    Some(res)
}

/// Finishes the lanes a packet handed back, one at a time (see [`finish_one`]), and merges the
/// outcome into the packet's result.
fn finish_lanes<T: Real>(
    p: &Prepared<T>,
    res: &mut MarchResult<T>,
    origin: DVec3,
    dir: &V3<T>,
    t1: T,
    params: &MarchParams<f32>,
    stats: &mut Stats,
) {
    let mut t: [f64; 8] = std::array::from_fn(|i| if i < T::LANES { res.t.lane(i) } else { 0.0 });
    let mut steps: [f64; 8] = std::array::from_fn(|i| if i < T::LANES { res.steps.lane(i) } else { 0.0 });
    let (mut hit, mut exhausted) = (T::bitmask(res.hit), T::bitmask(res.exhausted));
    let pending = T::bitmask(res.pending);
    for i in (0..T::LANES).filter(|&i| pending >> i & 1 == 1) {
        let Some(r) = finish_one(p, origin, dir.lane(i), (t[i], t1.lane(i)), steps[i], params, stats) else { return };
        t[i] = r.t as f64;
        steps[i] += r.steps as f64;
        hit |= (r.hit as u32) << i;
        exhausted |= (r.exhausted as u32) << i;
    }
    res.t = T::from_lanes(|i| t[i]);
    res.steps = T::from_lanes(|i| steps[i]);
    res.hit = T::mask_from_bits(hit);
    res.exhausted = T::mask_from_bits(exhausted);
    res.pending = T::mask_from_bits(0);
}
