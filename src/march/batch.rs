//! A tile's rays as a structure of arrays: what the renderer hands the marchers (directions and
//! intervals) and what they hand back (where each ray stopped, its steps, hit and exhausted).

use super::MarchResult;
use crate::lanes::{Real, V3};
use crate::sdf::Aabb;
use glam::DVec3;

/// Most rays in one batch (the renderer's tile, 64×8 pixels, is one batch).
pub const BATCH: usize = 512;

/// Rays to march, structure of arrays: inputs filled by the caller, outcomes written back.
#[derive(Clone, Debug)]
pub struct RayBatch<T: Real> {
    /// Unit directions, one array per axis.
    pub dir: [[T::Elem; BATCH]; 3],
    /// Where each ray starts; after the march, where it stopped.
    pub t: [T::Elem; BATCH],
    /// End of each ray's interval: a miss once it is reached (a ray with `t ≥ t1` is not marched).
    pub t1: [T::Elem; BATCH],
    /// Steps each ray took (outcome).
    pub steps: [T::Elem; BATCH],
    /// 1 where the ray hit a surface, 0 elsewhere (outcome).
    pub hit: [T::Elem; BATCH],
    /// 1 where the ray was still marching at the step cap (outcome).
    pub exhausted: [T::Elem; BATCH],
    /// The stream's queue: indices of the rays to march, in order.
    pub queue: [u16; BATCH],
    /// Length of the queue.
    pub queued: usize,
}

impl<T: Real> Default for RayBatch<T> {
    fn default() -> Self {
        let z = [T::Elem::default(); BATCH];
        RayBatch { dir: [z; 3], t: z, t1: z, steps: z, hit: z, exhausted: z, queue: [0; BATCH], queued: 0 }
    }
}

/// One packet of a batch, read back.
#[derive(Clone, Copy, Debug)]
pub struct BatchPacket<T: Real> {
    /// Ray directions.
    pub dir: V3<T>,
    /// Where each ray stopped.
    pub t: T,
    /// Lanes that hit.
    pub hit: T::Mask,
    /// Steps per lane.
    pub steps: T,
    /// Lanes that ran out of steps.
    pub exhausted: T::Mask,
}

impl<T: Real> RayBatch<T> {
    /// Sets the packet at `base` to rays `dir` over `[t0, t1)`, lanes outside `open` (bits) given
    /// an empty interval; outcomes cleared.
    #[inline]
    pub fn start(&mut self, base: usize, dir: &V3<T>, t0: T, t1: T, open: u32) {
        let none = T::mask_splat(false);
        let cleared = MarchResult { t: t0, hit: none, steps: T::zero(), exhausted: none, evals: 0, pending: none };
        self.put(base, dir, &cleared);
        T::select(T::mask_from_bits(open), t1, t0).write_lanes(&mut self.t1[base..]);
    }
    /// Writes a marched packet's directions and outcome at index `base`.
    #[inline]
    pub(crate) fn put(&mut self, base: usize, dir: &V3<T>, r: &MarchResult<T>) {
        let flag = |m: T::Mask| T::select(m, T::one(), T::zero());
        dir.x.write_lanes(&mut self.dir[0][base..]);
        dir.y.write_lanes(&mut self.dir[1][base..]);
        dir.z.write_lanes(&mut self.dir[2][base..]);
        r.t.write_lanes(&mut self.t[base..]);
        r.steps.write_lanes(&mut self.steps[base..]);
        flag(r.hit).write_lanes(&mut self.hit[base..]);
        flag(r.exhausted).write_lanes(&mut self.exhausted[base..]);
    }
    /// The packet whose rays start at index `base`.
    #[inline]
    pub(crate) fn packet(&self, base: usize) -> BatchPacket<T> {
        let lanes = |a: &[T::Elem]| T::read_lanes(&a[base..]);
        let half = T::splat(0.5);
        BatchPacket {
            dir: V3::new(lanes(&self.dir[0]), lanes(&self.dir[1]), lanes(&self.dir[2])),
            t: lanes(&self.t),
            hit: lanes(&self.hit).gt(half),
            steps: lanes(&self.steps),
            exhausted: lanes(&self.exhausted).gt(half),
        }
    }
    /// The end of each ray's interval in the packet at `base`.
    #[inline]
    pub fn t1_lanes(&self, base: usize) -> T {
        T::read_lanes(&self.t1[base..])
    }
    /// The box holding the hit points of the first `n` rays (a multiple of the lane count), seen
    /// from `origin` (empty if none): the points as the lane type computes them, packet-wide.
    pub(crate) fn hit_box(&self, n: usize, origin: DVec3) -> Aabb {
        let o = V3::<T>::splat(origin);
        let (far, near) = (V3::<T>::splat(DVec3::INFINITY), V3::<T>::splat(DVec3::NEG_INFINITY));
        let (mut lo, mut hi) = (far, near);
        for base in (0..n).step_by(T::LANES) {
            let p = self.packet(base);
            if T::any(p.hit) {
                let at = o + p.dir * p.t;
                lo = V3::select(p.hit, lo.min(at), lo);
                hi = V3::select(p.hit, hi.max(at), hi);
            }
        }
        let reduce = |v: T, pick: fn(f64, f64) -> f64, none: f64| (0..T::LANES).map(|i| v.lane(i)).fold(none, pick);
        let (inf, ninf) = (f64::INFINITY, f64::NEG_INFINITY);
        Aabb {
            min: DVec3::new(reduce(lo.x, f64::min, inf), reduce(lo.y, f64::min, inf), reduce(lo.z, f64::min, inf)),
            max: DVec3::new(reduce(hi.x, f64::max, ninf), reduce(hi.y, f64::max, ninf), reduce(hi.z, f64::max, ninf)),
        }
    }
}
