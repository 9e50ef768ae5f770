//! The ray stream: a batch of rays marched through the lanes of one packet, idle lanes taking the
//! next rays of the queue once a few of them (or one, for a large tree) have stopped.
//!
//! Why: a 4×2 packet marches until its slowest lane stops while the others idle, and near
//! silhouettes one grazing ray can keep seven lanes idle for dozens of steps. Here lanes idle
//! only briefly, or once the queue is empty. Each ray's arithmetic is the packet marcher's (both
//! drive [`LaneState`]), so the outcome of a ray does not depend on the lane or the neighbours it
//! was marched with. Refilling lanes costs scalar work, so the stream pays only where a packet
//! evaluation is expensive (see the renderer's choice), and refills lanes together where it is
//! not expensive enough to refill each at once ([`MarchParams::refill_wait`]).

use super::{LaneState, MarchParams, RayBatch};
use crate::compile::Eval;
use crate::lanes::{MAX_LANES, Real, V3, set_lanes};
use glam::DVec3;

/// What a stream cost, and the rays it handed back unfinished.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StreamStats {
    /// Packet evaluations (each evaluates `T::LANES` points).
    pub evals: u32,
    /// Rays handed back still marching (see [`MarchParams::handoff`]): their `t` is the last
    /// point known safe and their `steps` the steps taken so far; `hit` and `exhausted` are 0.
    pub pending: [u16; MAX_LANES],
    /// How many of `pending` are set.
    pub pending_count: usize,
}

/// Marches the queued rays of `batch` from `origin` and writes their outcomes into it (the
/// [`TileMarcher`](super::TileMarcher)'s stream strategy queues them).
///
/// Idle lanes take new rays before an evaluation once [`MarchParams::refill_wait`] of them are
/// idle, while the queue lasts. Once it is empty and
/// no more than [`MarchParams::handoff`] lanes are still marching, those rays are handed back in
/// [`StreamStats::pending`]. Bisection (the reference's) is left to the caller: it needs only the
/// hit points.
pub fn march_stream<T: Real>(f: &Eval<T>, origin: &V3<T>, batch: &mut RayBatch<T>, m: &MarchParams<T>) -> StreamStats {
    let max_steps = T::splat(m.max_steps as f64);
    let mut stats = StreamStats::default();
    let mut slot = [0usize; MAX_LANES];
    let mut held = 0u32;
    let mut next = 0;
    let mut s = LaneState::new(T::zero(), T::zero(), T::mask_splat(false), m);
    let mut dir = V3::<T>::splat(DVec3::ZERO);
    let mut iterations = 0u32;
    // The refills' gathered inputs: made once, not zeroed for every refill (a lane that takes
    // no ray keeps what it had, and `fresh` leaves it out).
    let mut g = [[T::Elem::default(); MAX_LANES]; 5];
    loop {
        let idle = T::LANE_BITS & !T::bitmask(s.active);
        // Refilled together once enough lanes idle (MarchParams::refill_wait), or stored at once
        // when no ray is left to refill them with.
        let due = idle.count_ones() >= m.refill_wait.min(T::LANES as u32) || next >= batch.queued;
        if idle != 0 && due {
            store(batch, &slot, idle & held, &s);
            held &= !idle;
            if next < batch.queued {
                let got = refill(batch, &mut slot, idle, &mut next, &mut g);
                held |= got;
                let fresh = T::mask_from_bits(got);
                let d = V3::new(T::read_lanes(&g[0]), T::read_lanes(&g[1]), T::read_lanes(&g[2]));
                dir = V3::select(fresh, d, dir);
                s.restart(fresh, T::read_lanes(&g[3]), T::read_lanes(&g[4]), m);
            }
        }
        if !T::any(s.active) {
            break;
        }
        if next >= batch.queued && T::bitmask(s.active).count_ones() <= m.handoff && s.can_hand_off(m) {
            // The queue is empty and one or two lanes are left: eight-wide steps for them would
            // waste the rest, so they go back to the caller from their last safe point.
            let live = T::bitmask(s.active);
            s.t = s.safe_t();
            store(batch, &slot, live, &s);
            for i in set_lanes(live) {
                stats.pending[stats.pending_count] = slot[i] as u16;
                stats.pending_count += 1;
            }
            return stats;
        }
        s.step(f(&(*origin + dir * s.t)), m);
        stats.evals += 1;
        // No lane has taken more steps than the loop has (one a step at most): until the loop
        // has taken as many as a grazing check's period or the cap, no lane needs the tests.
        iterations += 1;
        if m.grazing_check > 0 && iterations.saturating_add(m.steps_before) >= m.grazing_check {
            stats.evals += s.check_grazing(f, (origin, &dir), m);
        }
        if iterations >= m.max_steps {
            let capped = s.active & s.steps.ge(max_steps);
            if T::any(capped) {
                stats.evals += s.retire_capped(f, (origin, &dir), capped, m);
            }
        }
    }
    stats
}

/// Writes the outcome of the lanes in `lanes` to their rays.
#[inline]
fn store<T: Real>(b: &mut RayBatch<T>, slot: &[usize; MAX_LANES], lanes: u32, s: &LaneState<T>) {
    if lanes == 0 {
        return;
    }
    let (mut t, mut steps) = ([T::Elem::default(); MAX_LANES], [T::Elem::default(); MAX_LANES]);
    s.t.write_lanes(&mut t);
    s.steps.write_lanes(&mut steps);
    let (hit, exhausted) = (T::bitmask(s.hit), T::bitmask(s.exhausted));
    let flag = |bits: u32, i: usize| T::Elem::from((bits >> i & 1) as f32);
    for i in set_lanes(lanes) {
        let r = slot[i];
        b.t[r] = t[i];
        b.steps[r] = steps[i];
        b.hit[r] = flag(hit, i);
        b.exhausted[r] = flag(exhausted, i);
    }
}

/// Gives the next queued rays to the lanes of `idle`: their inputs gathered lane by lane into
/// `g` (direction x, y, z, t0, t1); returns the lanes that got one, as bits.
#[inline]
fn refill<T: Real>(
    b: &RayBatch<T>,
    slot: &mut [usize; MAX_LANES],
    idle: u32,
    next: &mut usize,
    g: &mut [[T::Elem; MAX_LANES]; 5],
) -> u32 {
    let mut got = 0;
    for i in set_lanes(idle) {
        if *next >= b.queued {
            break;
        }
        let r = b.queue[*next] as usize;
        *next += 1;
        slot[i] = r;
        got |= 1 << i;
        g[0][i] = b.dir[0][r];
        g[1][i] = b.dir[1][r];
        g[2][i] = b.dir[2][r];
        g[3][i] = b.t[r];
        g[4][i] = b.t1[r];
    }
    got
}
