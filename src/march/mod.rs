//! Sphere tracing. One masked marcher serves every lane type: with `f32` and the article's
//! settings it is the article's loop exactly (one ray); with a packet type (`f32x8`, `f32x16`, a
//! `Pair` of them) it marches a packet and retires lanes by mask; with `f64` and tight settings it
//! is the reference.

mod batch;
mod cone;
mod settings;
mod state;
mod stream;
mod tile;

pub use batch::{BATCH, BatchPacket, RayBatch};
pub use cone::{Cone, cone_starts};
pub use settings::{EpsilonMode, MarchSettings, SettingsError, StepCap};
pub use stream::march_stream;
pub use tile::{Strategy, TileCost, TileMarcher};

use state::LaneState;
pub use state::{
    AIM_PAST, AIM_RATE, CAP_HIT_FACTOR, CONVERGED, EARLY_PROBE, FINE_SLOPE, FINE_STEP, GRAZING_CHECK,
    LOOKS_PER_PROBE_REACH, MORE_LOOKS, NARROW, OMEGA_MARGIN, OMEGA_MAX, PROBE, PROBE_MAX, TIGHT_STRETCH,
};

use crate::compile::Eval;
use crate::lanes::{Real, V3};

/// Per-frame constants of the march, already in the lane type.
#[derive(Clone, Copy, Debug)]
pub struct MarchParams<T> {
    /// Absolute part of the hit threshold.
    pub eps_abs: T,
    /// Part of the hit threshold that grows with distance (pixel mode): ε(t) = eps_abs + eps_rel·t.
    pub eps_rel: T,
    /// Floor of ε(t) relative to t: a few ulps of the lane type, below which an absolute ε cannot
    /// be resolved (it would underflow into rounding noise far from the camera).
    pub eps_floor: T,
    /// Angle of one pixel: the footprint a best candidate at the step cap must lie within.
    pub pixel_angle: T,
    /// Over-relaxation factor (1 = plain sphere tracing).
    pub omega: f64,
    /// Step cap.
    pub max_steps: u32,
    /// What a lane still marching at the cap becomes.
    pub step_cap: StepCap,
    /// Hits are crossings ([`MarchSettings::refine`]), each placed one sphere step on, onto the
    /// surface. Off: the article's `d < ε`.
    pub refine: bool,
    /// Bisection iterations on the sign change after a hit (the reference's; 0 = none).
    pub bisect: u32,
    /// Hand the packet's last lanes back once no more than this many are still marching (0 =
    /// never): eight-wide steps for one or two lanes waste the rest, and the renderer finishes
    /// such lanes one at a time instead. They come back marked pending in the march result.
    pub handoff: u32,
    /// Every this many steps a ray still marching is checked for a surface it grazes ahead (0 =
    /// never; see [`GRAZING_CHECK`]), counted from the ray's first step.
    pub grazing_check: u32,
    /// Steps read the slope of the distance along the ray: over-relaxed steps are sized by it
    /// ([`OMEGA_MARGIN`]) and probes aim at the surface it predicts ([`AIM_PAST`]). On by
    /// default; the renderer turns it off for trees with twists or bends (a warp's bound curves
    /// along the ray, and its slope predicts nothing) and for the reference.
    pub slopes: bool,
    /// With [`slopes`](Self::slopes), the first look into a probe's gap goes where the ratio of
    /// the gap's ends' distances puts the dip, not kept to the gap's middle half (see
    /// [`TIGHT_STRETCH`]). The renderer turns it off where a non-uniform scale or an ellipsoid
    /// makes the bound loose.
    pub aim_dips: bool,
    /// Steps the rays took before this march (a ray handed on from a packet): where the grazing
    /// checks' count starts.
    pub steps_before: u32,
    /// A ray stream refills its idle lanes once this many are idle (1: as soon as one is), or
    /// once its queue is empty. Refilling costs scalar work, gathering rays and resetting lane
    /// state, that a small tree's evaluation does not outweigh (see [`refill_wait`]).
    pub refill_wait: u32,
}

/// Tree size (nodes evaluated a step) at which a ray stream refills a lane as soon as it idles;
/// smaller trees wait for `REFILL_NODES / nodes` idle lanes, up to four. Measured on the 2-core
/// test machine, one thread: Part 6 (15.6 nodes a step) 5 % faster waiting for 4 (2: 2 %, 6: the
/// same as 4) though it takes 3 % more evaluations; the showcase (17 nodes) the same either way;
/// union400 (604 nodes) 8 % slower waiting for 4.
pub const REFILL_NODES: f64 = 64.0;

/// The idle lanes a ray stream waits for before refilling them, for a tree evaluating `nodes`
/// nodes a step (see [`REFILL_NODES`]).
#[inline]
pub fn refill_wait(nodes: f64) -> u32 {
    (REFILL_NODES / nodes.max(1.0)).round().clamp(1.0, 4.0) as u32
}

impl<T: Real> MarchParams<T> {
    /// From settings and the angle one pixel subtends.
    pub fn new(s: &MarchSettings, pixel_angle: f64) -> Self {
        let (abs, rel) = s.epsilon_terms(pixel_angle);
        MarchParams {
            eps_abs: T::splat(abs),
            eps_rel: T::splat(rel),
            eps_floor: T::splat(8.0 * T::EPSILON),
            pixel_angle: T::splat(pixel_angle),
            omega: s.omega,
            max_steps: s.max_steps,
            step_cap: s.step_cap,
            refine: s.refine,
            bisect: 0,
            handoff: 0,
            grazing_check: s.grazing_check(),
            slopes: true,
            aim_dips: true,
            steps_before: 0,
            refill_wait: 1,
        }
    }
    /// The hit threshold at distance `t`.
    #[inline]
    pub fn epsilon(&self, t: T) -> T {
        (self.eps_abs + self.eps_rel * t).max(self.eps_floor * t)
    }
}

/// What a march found, lane by lane.
#[derive(Clone, Copy, Debug)]
pub struct MarchResult<T: Real> {
    /// Distance along the ray where the lane stopped.
    pub t: T,
    /// Lanes that hit a surface.
    pub hit: T::Mask,
    /// Steps taken by each lane.
    pub steps: T,
    /// Lanes still marching when the step cap was reached.
    pub exhausted: T::Mask,
    /// SDF evaluations of the whole packet (each evaluates `T::LANES` points).
    pub evals: u32,
    /// Lanes handed back still marching (see [`MarchParams::handoff`]); their `t` is the last
    /// point known safe, their `steps` the steps taken so far.
    pub pending: T::Mask,
}

/// Marches rays `origin + t·dir` for `t` in `[t0, t1)`, lanes in `active` only, all lanes of
/// the packet together until the last one stops (see `LaneState::step` for one step). With
/// [`MarchParams::refine`] the probes and looks decide the hits and each hit is already one
/// sphere step on, onto the surface; with [`MarchParams::bisect`] the hits are then bisected
/// onto it (see [`bisect_hits`]).
///
/// At the cap, [`StepCap::Best`] keeps the point of smallest `d/t` seen if it lies within
/// [`CAP_HIT_FACTOR`] hit thresholds of the surface, or closes a grazing ray on the surface ahead.
#[inline]
pub fn march<T: Real>(
    f: &Eval<T>,
    origin: &V3<T>,
    dir: &V3<T>,
    t0: T,
    t1: T,
    active: T::Mask,
    m: &MarchParams<T>,
) -> MarchResult<T> {
    let mut s = LaneState::new(t0, t1, active, m);
    let mut evals = 0u32;
    for steps in 1..=m.max_steps {
        if !T::any(s.active) {
            break;
        }
        s.step(f(&(*origin + *dir * s.t)), m);
        evals += 1;
        if m.grazing_check > 0 && (steps + m.steps_before).is_multiple_of(m.grazing_check) {
            evals += s.check_grazing(f, (origin, dir), m);
        }
        // Only while steps remain: a lane has taken at most `steps` steps, so it can go on.
        if m.handoff > 0
            && steps >= 4
            && steps < m.max_steps
            && T::bitmask(s.active).count_ones() <= m.handoff
            && T::any(s.active)
            && s.can_hand_off(m)
        {
            let t = s.safe_t();
            let (hit, steps, pending) = (s.hit, s.steps, s.active);
            let res = MarchResult { t, hit, steps, exhausted: T::mask_splat(false), evals, pending };
            return bisected(f, origin, dir, res, m);
        }
    }
    let capped = s.active;
    evals += s.retire_capped(f, (origin, dir), capped, m);
    let res = MarchResult {
        t: s.t,
        hit: s.hit,
        steps: s.steps,
        exhausted: s.exhausted,
        evals,
        pending: T::mask_splat(false),
    };
    bisected(f, origin, dir, res, m)
}

/// `res` with its hits bisected where the settings ask for it ([`bisect_hits`]).
#[inline]
fn bisected<T: Real>(
    f: &Eval<T>,
    origin: &V3<T>,
    dir: &V3<T>,
    mut res: MarchResult<T>,
    m: &MarchParams<T>,
) -> MarchResult<T> {
    if m.bisect > 0 && T::any(res.hit) {
        res.evals += bisect_hits(f, origin, dir, &mut res.t, res.hit, m);
    }
    res
}

/// The reference's last word on its hits: looks a few ε(t) either side of each hit for the sign
/// change and bisects it `m.bisect` times; a hit with no sign change there stays where it is.
#[inline]
pub(crate) fn bisect_hits<T: Real>(
    f: &Eval<T>,
    origin: &V3<T>,
    dir: &V3<T>,
    t: &mut T,
    hit: T::Mask,
    m: &MarchParams<T>,
) -> u32 {
    let eps = m.epsilon(*t).max(T::splat(1e-12));
    let (mut lo, mut hi) = (*t - eps * T::splat(4.0), *t + eps * T::splat(4.0));
    let f_lo = f(&(*origin + *dir * lo));
    let f_hi = f(&(*origin + *dir * hi));
    let mut evals = 2;
    let bracket = hit & f_lo.gt(T::zero()) & f_hi.le(T::zero());
    if T::any(bracket) {
        for _ in 0..m.bisect {
            let mid = (lo + hi) * T::splat(0.5);
            let inside = f(&(*origin + *dir * mid)).le(T::zero());
            evals += 1;
            hi = T::select(inside, mid, hi);
            lo = T::select(inside, lo, mid);
        }
        *t = T::select(bracket, (lo + hi) * T::splat(0.5), *t);
    }
    evals
}
