//! Soft shadows: the penumbra model and its fast estimate, masked per lane.
//!
//! The model: the light's visibility from `p` is `clamp(min k·f(p + l·t)/t, 0, 1)` over the
//! whole ray `t ∈ [10⁻³, max_t]` towards the light, with `k` the penumbra hardness (Inigo
//! Quilez's soft shadows). [`soft_shadow`] estimates it from sphere-tracing samples;
//! [`penumbra_reference`](super::penumbra_reference) computes it over the continuous ray to a
//! stated tolerance.

use crate::compile::Eval;
use crate::lanes::{Real, V3};

/// Most samples a shadow ray takes: enough for a ray leaving a floor at a grazing angle, whose
/// steps grow only by that angle's sine each, to reach an occluder 40 units away.
const SHADOW_SAMPLES: f64 = 256.0;
/// Longest step between two shadow samples near the start.
const SHADOW_STEP: f64 = 0.5;
/// Further out the longest step grows with the distance (a fifth of it): penumbrae widen as
/// `t/k`, so far samples may lie further apart.
const SHADOW_STEP_GROWTH: f64 = 0.2;
/// Where shadow rays start along the light direction.
pub(super) const SHADOW_START: f64 = 1e-3;
/// A previous-sample distance that calls for no look (before the first sample, after skips).
const NO_PREVIOUS: f64 = 1e6;

/// The longest step a shadow sample at `t` may take.
#[inline]
fn longest_step<T: Real>(t: T) -> T {
    T::splat(SHADOW_STEP).max(t * T::splat(SHADOW_STEP_GROWTH))
}

/// Where the tree may dip lowest between the sample at `t` (distance `d`) and the one `s` before
/// it (distance `previous`): it is 1-Lipschitz, so at least `d` and `previous` less the distance
/// to each sample, a bound lowest where those two meet, `y` back from `t` (returned, in `[0, s]`),
/// at `(d + previous − s)/2`; also returned, the lanes where that lies strictly between them.
#[inline(always)]
fn lowest_point<T: Real>(d: T, previous: T, s: T) -> (T, T::Mask) {
    let (zero, half) = (T::zero(), T::splat(0.5));
    let y = ((s + d - previous) * half).clamp(zero, s);
    (y, y.gt(zero) & y.lt(s))
}

/// The penumbra term `k·bound/(t − y)` at the [`lowest_point`] `y`.
#[inline(always)]
fn dip_at<T: Real>(k: T, d: T, previous: T, s: T, t: T, y: T) -> T {
    k * (d - y).max(previous - (s - y)).max(T::zero()) / (t - y)
}

/// Shadow rays, one a lane, towards a light: what [`soft_shadow`] estimates and
/// [`penumbra_reference`](super::penumbra_reference) computes for the reference.
#[derive(Clone, Copy, Debug)]
pub struct ShadowRays<T: Real> {
    /// Where the rays start (just off the surface).
    pub start: V3<T>,
    /// Unit directions towards the light.
    pub dir: V3<T>,
    /// How far each ray goes: to its light, or to where nothing can darken it any more.
    pub max_t: T,
    /// Penumbra hardness (the scene's `.shadows(k)`).
    pub k: f64,
    /// The lanes that march (the others keep visibility 1).
    pub active: T::Mask,
    /// Whether the tree is 1-Lipschitz, which the open-space skips and the reference's step
    /// bound rely on.
    pub lipschitz: bool,
}

/// Visibility in [0, 1] of the light along each of `rays` (from `start` along `dir` up to
/// `max_t`, penumbra hardness `k`): the smallest `k·d/t` over a march towards the light (steps
/// of `d` clamped to `[10⁻³, max(0.5, t/5)]`, at most 256 samples), with the dips between
/// samples looked at.
///
/// Sampling only the sphere-tracing points misses the dips of `k·d/t` between them (deepest
/// at kinks and thin shapes), which shows as feather-like streaks and contour bands across
/// penumbrae. Wherever the lowest the tree can be between two samples (where the 1-Lipschitz
/// bounds from both meet) could put the term below the current result, the tree is also
/// evaluated there, and that true value counts. (Aaltonen's closest-approach estimate is not
/// used: it is where the surface could be, not where it is, so it darkens every penumbra; and
/// it is not a bound, so the dips at kinks escape it.) A lane's look takes the packet's next evaluation in place of its next
/// sample, so the lanes that need none march on meanwhile.
///
/// Samples in open space are skipped without being evaluated where their outcome is already
/// known. After a sample with distance `d`, the tree is at least `d − s` at `s` further (it is
/// 1-Lipschitz). Where that bound is at least the longest step, and `k·bound/t` is at or above
/// the current result, the sample there could neither lower the result, nor call for a look
/// before it, nor step less than the longest step. Such a sample is stepped over (counted, not
/// evaluated) when the one after it is skippable too: the last sample before the ray nears a
/// surface is always evaluated, so the look after it has its true previous distance. The
/// result is the one every sample evaluated gives; only the evaluations are saved. This needs
/// the tree to be 1-Lipschitz: `lipschitz` says it is (otherwise every sample is evaluated).
#[inline]
pub fn soft_shadow<T: Real>(f: &Eval<T>, rays: &ShadowRays<T>) -> (T, u32) {
    soft_shadow_near(&[], f, rays)
}

/// A tree a packet's shadow rays may march instead of the full one while every ray it samples
/// is within `reach` of its start: smaller, since it only has to hold the box those first
/// stretches of the rays cross.
#[derive(Clone, Copy)]
pub struct NearTree<'a, T: Real> {
    /// Equal to the scene's tree wherever that is below [`NEAR_SLACK`] within the first `reach`
    /// of the packet's rays, and at least [`NEAR_SLACK`] wherever the scene's tree is.
    pub dist: &'a Eval<T>,
    /// How far along its rays the tree holds; at most [`near_reach_limit`].
    pub reach: f64,
}

/// The slack of near trees: the longest step near the start. Where the scene's tree is at
/// least this, a sample near the start steps by the longest step whatever its value.
pub const NEAR_SLACK: f64 = SHADOW_STEP;

/// How far along a shadow ray of hardness `k` a near tree may hold: while a distance of
/// [`NEAR_SLACK`] puts `k·d/t` at 1 or above (`t ≤ k·NEAR_SLACK`), a sample the near tree puts at
/// [`NEAR_SLACK`] or above (the scene's tree is too) cannot lower the visibility, so the model's
/// visibility (the minimum over the continuous ray) is the scene tree's. Within
/// [`near_exact_limit`] the samples are the scene tree's too; past it a sample whose distance is
/// between the slack and the longest step may step further than the scene tree's would, as the
/// light's own pruned tree may past five of its slacks.
#[inline]
pub fn near_reach_limit(k: f64) -> f64 {
    k * NEAR_SLACK
}

/// How far a near tree leaves every sample where the scene's tree puts it: also while steps are
/// capped at [`NEAR_SLACK`] (`t ≤ 5·NEAR_SLACK`), so that a sample at or above the slack steps the
/// longest step whatever its value. Within it the visibility is the scene tree's bit for bit.
#[inline]
pub fn near_exact_limit(k: f64) -> f64 {
    near_reach_limit(k).min(NEAR_SLACK / SHADOW_STEP_GROWTH)
}

/// [`soft_shadow`] marching the first of `near` (ordered by reach) that holds every point the
/// packet evaluates next, and `f` past them: the same visibility where every reach is within
/// [`near_exact_limit`] (the model's past it, see [`near_reach_limit`]), with fewer nodes
/// evaluated.
///
/// Why the result stays the one `f` gives: a near tree's sample below [`NEAR_SLACK`] is the
/// scene's; one at or above it lowers nothing and steps the longest step, as the scene's does.
/// Its value is taken as at most [`NEAR_SLACK`] for the dips between it and the next sample
/// (which may lie past its reach, where only the scene's tree bounds the ray), and a skip after
/// it lands within its reach (where the near tree's lower bound is the scene's).
#[inline]
pub fn soft_shadow_near<T: Real>(near: &[NearTree<'_, T>], f: &Eval<T>, rays: &ShadowRays<T>) -> (T, u32) {
    let &ShadowRays { start: p, dir: l, max_t, k, active, lipschitz } = rays;
    let k = T::splat(k);
    let cap = T::splat(SHADOW_SAMPLES);
    let (zero, one) = (T::zero(), T::one());
    let mut res = T::one();
    let mut t = T::splat(SHADOW_START);
    let (mut previous, mut s) = (T::splat(NO_PREVIOUS), one);
    let mut taken = T::zero();
    // Lanes still sampling the ray, and lanes whose next evaluation is a look at `between`.
    let (mut marching, mut looking, mut between) = (active, T::mask_splat(false), one);
    let mut evals = 0;
    // A sample at `t` whose distance is known to be at least `bound` changes nothing ...
    let skippable = |bound: T, t: T, res: T| bound.ge(longest_step(t)) & (k * bound).ge(res * t * T::splat(1.001));
    // ... and so does the one after it.
    let skippable_pair = |bound: T, t: T, res: T| {
        let longest = longest_step(t);
        skippable(bound, t, res) & skippable(bound - longest, t + longest, res)
    };
    // The near tree marched now (`near.len()`: `f`); lanes only move outwards, so it only grows.
    let mut tree = 0;
    while T::any(marching | looking) {
        let at = T::select(looking, between, t);
        let live = marching | looking;
        while tree < near.len() && T::any(live & at.gt(T::splat(near[tree].reach))) {
            tree += 1;
        }
        let (d, known, reach) = match near.get(tree) {
            Some(n) => {
                let d = (n.dist)(&(p + l * at));
                (d, d.min(T::splat(NEAR_SLACK)), T::splat(n.reach))
            }
            None => {
                let d = f(&(p + l * at));
                (d, d, T::splat(f64::INFINITY))
            }
        };
        evals += 1;
        if T::any(looking) {
            res = T::select(looking, res.min(k * d / between), res);
        }
        let sampled = marching & !looking;
        let sample = res.min(k * d / t);
        // Only lanes whose lowest point lies strictly between the samples may look there; where
        // none does, the bound at that point (its division) is not needed.
        let (y, cand) = lowest_point(d, previous, s);
        let cand = sampled & cand;
        looking = if T::any(cand) { cand & dip_at(k, d, previous, s, t, y).lt(sample) } else { T::mask_splat(false) };
        between = T::select(looking, t - y, between);
        res = T::select(sampled, sample, res);
        let step = d.clamp(T::splat(1e-3), longest_step(t));
        previous = T::select(sampled, known, previous);
        s = T::select(sampled, step, s);
        t = T::select(sampled, t + step, t);
        taken = taken + T::select(sampled, one, zero);
        marching = marching & res.gt(T::splat(1e-3)) & t.lt(max_t) & taken.lt(cap);
        if !lipschitz {
            continue;
        }
        // A margin keeps f32 rounding of the samples from ever deciding a skip. (A lane that
        // looks next may skip with the result before its look: a higher result skips less.)
        let mut bound = d - step - T::splat(1e-4) * (one + t);
        // Both samples a skip looks at lie within the tree's reach.
        let within = |t: T| (t + longest_step(t)).le(reach);
        // A skip needs the bound to reach the longest step: where no lane's does, none skips.
        let may_skip = sampled & marching & bound.ge(longest_step(t));
        if !T::any(may_skip) {
            continue;
        }
        let mut skip = may_skip & skippable_pair(bound, t, res) & within(t);
        while T::any(skip) {
            let longest = longest_step(t);
            t = T::select(skip, t + longest, t);
            taken = taken + T::select(skip, one, zero);
            previous = T::select(skip, T::splat(NO_PREVIOUS), previous);
            bound = bound - longest;
            marching = marching & !(skip & (t.ge(max_t) | taken.ge(cap)));
            skip = skip & marching & skippable_pair(bound, t, res) & within(t);
        }
    }
    (res.clamp(T::zero(), T::one()), evals)
}
