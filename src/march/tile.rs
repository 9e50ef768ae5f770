//! The one interface between the renderer and the marchers. The renderer fills a [`RayBatch`]
//! with a tile's rays (directions and intervals; a ray whose interval is empty is not marched); a
//! [`TileMarcher`] marches them with its [`Strategy`], finishes the rays its packets hand back on
//! the one-lane f32 closure, and bisects the hits (for the reference); the outcome
//! is the batch's `t`, `steps`, `hit` and `exhausted`, whatever the strategy.

use super::{MarchParams, MarchResult, RayBatch, bisect_hits, march, march_stream};
use crate::compile::Eval;
use crate::lanes::{MAX_LANES, Real, V3, set_lanes};
use glam::DVec3;

/// How a tile's rays share the lanes.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Strategy {
    /// Packet by packet, each marched until its last lane stops (or hands it back).
    Packets,
    /// One stream: idle lanes take the next rays of the tile as their own stop (pays where an
    /// evaluation costs more than the scalar work of refilling a lane: large trees).
    Stream,
}

/// What marching a tile cost.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct TileCost {
    /// Points at which the distance was evaluated (every lane of a packet evaluation counted).
    pub evals: u64,
    /// Lane slots of marching steps: over them, the steps taken are the lane utilisation.
    pub lane_slots: u64,
}

impl TileCost {
    fn packet(&mut self, lanes: usize, evals: u32) {
        self.evals += evals as u64 * lanes as u64;
        self.lane_slots += evals as u64 * lanes as u64;
    }
}

/// Marches tiles of rays from `origin` through `dist` (see the module comment).
pub struct TileMarcher<'a, T: Real> {
    /// Distance in the lane type.
    pub dist: &'a Eval<T>,
    /// The same tree for one f32 lane: packets hand their last lanes to it (`None`: never).
    pub single: Option<&'a Eval<f32>>,
    /// The rays' origin (camera-relative).
    pub origin: DVec3,
    /// The march's constants.
    pub params: &'a MarchParams<T>,
    /// How rays share the lanes.
    pub strategy: Strategy,
}

impl<T: Real> TileMarcher<'_, T> {
    /// Marches the first `rays` rays of `b` (a multiple of the lane count) and writes their outcome.
    pub fn march(&self, b: &mut RayBatch<T>, rays: usize) -> TileCost {
        // A packet with one lane left hands it back: one f32 step costs less than a wide one.
        let mut params = *self.params;
        params.handoff = if self.single.is_some() && T::LANES > 1 { 1 } else { 0 };
        match self.strategy {
            Strategy::Packets => self.packets(b, rays, &params),
            Strategy::Stream if T::LANES > 1 => self.stream(b, rays, &params),
            Strategy::Stream => self.packets(b, rays, &params),
        }
    }

    fn packets(&self, b: &mut RayBatch<T>, rays: usize, m: &MarchParams<T>) -> TileCost {
        let mut cost = TileCost::default();
        let origin = V3::splat(self.origin);
        for base in (0..rays).step_by(T::LANES) {
            let p = b.packet(base);
            let t1 = b.t1_lanes(base);
            let active = p.t.lt(t1);
            if !T::any(active) {
                continue;
            }
            let mut res = march(self.dist, &origin, &p.dir, p.t, t1, active, m);
            cost.packet(T::LANES, res.evals);
            if T::any(res.pending) {
                self.finish_lanes(&mut res, &p.dir, t1, &mut cost);
            }
            b.put(base, &p.dir, &res);
        }
        cost
    }

    fn stream(&self, b: &mut RayBatch<T>, rays: usize, m: &MarchParams<T>) -> TileCost {
        let mut cost = TileCost::default();
        b.queued = 0;
        for r in 0..rays {
            if b.t[r].into() < b.t1[r].into() {
                b.queue[b.queued] = r as u16;
                b.queued += 1;
            }
        }
        let origin = V3::splat(self.origin);
        let st = march_stream(self.dist, &origin, b, m);
        cost.packet(T::LANES, st.evals);
        for &r in &st.pending[..st.pending_count] {
            self.finish_ray(b, r as usize, &mut cost);
        }
        // The stream leaves bisection (the reference's) to the end: the hits, packet-wide.
        if m.bisect > 0 {
            for base in (0..rays).step_by(T::LANES) {
                let mut p = b.packet(base);
                if T::any(p.hit) {
                    let evals = bisect_hits(self.dist, &origin, &p.dir, &mut p.t, p.hit, m);
                    cost.evals += evals as u64 * T::LANES as u64;
                    p.t.write_lanes(&mut b.t[base..]);
                }
            }
        }
        cost
    }

    /// The settings of a ray handed to the f32 closure: the same march, in f32.
    fn single_params(&self) -> MarchParams<f32> {
        let m = self.params;
        MarchParams {
            eps_abs: m.eps_abs.lane(0) as f32,
            eps_rel: m.eps_rel.lane(0) as f32,
            eps_floor: 8.0 * f32::EPSILON,
            pixel_angle: m.pixel_angle.lane(0) as f32,
            omega: m.omega,
            max_steps: m.max_steps,
            step_cap: m.step_cap,
            refine: m.refine,
            bisect: m.bisect,
            handoff: 0,
            grazing_check: m.grazing_check,
            slopes: m.slopes,
            aim_dips: m.aim_dips,
            steps_before: 0,
            refill_wait: 1,
        }
    }

    /// Marches one handed-back ray on with the f32 closure from `t.0` to `t.1`, with the steps it
    /// has left after `taken`, by the packet's rules; its hit is bisected here if `bisect_hit`
    /// (and the packet bisects), else by the caller.
    fn finish_one(
        &self,
        dir: DVec3,
        (t0, t1): (f64, f64),
        taken: f64,
        bisect_hit: bool,
        cost: &mut TileCost,
    ) -> Option<MarchResult<f32>> {
        let single = self.single?;
        let base = self.single_params();
        let m = MarchParams {
            max_steps: base.max_steps.saturating_sub(taken as u32).max(1),
            // Grazing checks count from the ray's first step, whoever took them.
            steps_before: taken as u32,
            bisect: if bisect_hit { base.bisect } else { 0 },
            ..base
        };
        let d = V3::new(dir.x as f32, dir.y as f32, dir.z as f32);
        let (origin, t0, t1) = (V3::<f32>::splat(self.origin), t0 as f32, t1 as f32);
        let res = march(single, &origin, &d, t0, t1, true, &m);
        cost.packet(1, res.evals);
        Some(res)
    }

    /// Finishes ray `r` handed back by the stream (its bisection follows with its packet's).
    fn finish_ray(&self, b: &mut RayBatch<T>, r: usize, cost: &mut TileCost) {
        let dir = DVec3::new(b.dir[0][r].into(), b.dir[1][r].into(), b.dir[2][r].into());
        let (t, taken) = (b.t[r].into(), b.steps[r].into());
        let Some(res) = self.finish_one(dir, (t, b.t1[r].into()), taken, false, cost) else { return };
        b.t[r] = T::Elem::from(res.t);
        b.steps[r] = T::Elem::from((taken + res.steps as f64) as f32);
        b.hit[r] = T::Elem::from(res.hit as u8 as f32);
        b.exhausted[r] = T::Elem::from(res.exhausted as u8 as f32);
    }

    /// Finishes the lanes a packet handed back, one at a time, and merges them into its result.
    fn finish_lanes(&self, res: &mut MarchResult<T>, dir: &V3<T>, t1: T, cost: &mut TileCost) {
        let mut t: [f64; MAX_LANES] = std::array::from_fn(|i| if i < T::LANES { res.t.lane(i) } else { 0.0 });
        let mut steps: [f64; MAX_LANES] = std::array::from_fn(|i| if i < T::LANES { res.steps.lane(i) } else { 0.0 });
        let (mut hit, mut exhausted) = (T::bitmask(res.hit), T::bitmask(res.exhausted));
        let pending = T::bitmask(res.pending);
        for i in set_lanes(pending) {
            let Some(r) = self.finish_one(dir.lane(i), (t[i], t1.lane(i)), steps[i], true, cost) else { return };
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
}
