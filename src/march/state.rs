//! The per-lane state of sphere tracing and the one step every marcher takes: the packet marcher
//! ([`march`](super::march)) and the ray stream ([`march_stream`](super::march_stream)) both
//! drive this, so a ray's arithmetic does not depend on which marcher or lane carried it.

use super::{MarchParams, StepCap};
use crate::compile::Eval;
use crate::lanes::{Real, V3};

/// How far from the surface, in hit thresholds ε(t), the best candidate of a ray at the step cap
/// may lie and still count as a hit. A ray that grazes a surface for hundreds of steps ends within
/// a few ε of it; one that merely crawled (warps, extreme scales) ends far from any surface, and
/// must not become a hit.
pub const CAP_HIT_FACTOR: f64 = 16.0;

/// With refinement on, a ray that comes within ε(t) of a surface is not stopped there: it probes
/// this many ε(t) past its safe step, and is a hit only where the probe lands inside (the ray
/// crosses the surface; refinement then puts the hit on it). A ray that only passes close by a
/// thin sheet or a grazed rim, and leaves it, is not a hit, whatever its distance bound says; and
/// a ray that crawls along a loose bound within ε of nothing advances at least this much a step.
pub const PROBE: f64 = 0.25;

/// Each further probe in a row reaches twice as far, up to this many ε(t): a ray that runs along
/// a surface within ε of it (at a silhouette) is past it in a few probes instead of crawling.
pub const PROBE_MAX: f64 = 4.0;

/// With [`MarchParams::slopes`] and ω > 1, an over-relaxed step is sized by the rate `c` at
/// which the distance fell over the ray's last step (1: the ray meets the surface head on, 0:
/// it runs alongside): ω = `OMEGA_MARGIN`·2/(1 + c), from 1 up to [`OMEGA_MAX`]. Towards a plane
/// met at rate `c`, 2/(1 + c) is the longest step whose unbounding sphere still overlaps the
/// last one, which is what the overlap test that undoes an overshoot asks: a fixed ω = 1.2
/// overshoots every ray that meets a surface at c > 0.83 and closes in on the rest more slowly
/// than it could. On Part 6 a margin of 0.95 took 1 % more evaluations and none (1.0) 4 % more:
/// the rate changes from step to step, and every overshoot is an evaluation undone.
pub const OMEGA_MARGIN: f64 = 0.98;

/// See [`OMEGA_MARGIN`]: the largest over-relaxation a slope gives (a ray running alongside a
/// surface, whose distance hardly falls).
pub const OMEGA_MAX: f64 = 1.9;

/// With [`MarchParams::slopes`] and refinement, a probe aims this many ε(t) past the surface that
/// the last step's closing rate `c` predicts (`d/c` ahead), but no shorter than its reach and
/// no further than [`PROBE_MAX`] ε(t) past its safe step: a probe of `d + PROBE·ε` from a ray
/// that closes in at `c` = 0.5 lands short of the surface whenever `d > ε/4`, and every probe
/// that stays outside costs a look and a probe more (Part 6 with the defaults took 5.5 steps a
/// hit after its first point within ε, 1.6 of them looks and fine steps).
pub const AIM_PAST: f64 = 0.25;

/// See [`AIM_PAST`]: below this closing rate the ray runs alongside the surface and the rate
/// predicts no crossing; the probe keeps its reach.
pub const AIM_RATE: f64 = 0.05;

/// With [`MarchParams::slopes`] and refinement, a ray probes from as far as this many ε(t) from
/// the surface, not only from within ε(t), wherever the last step's closing rate puts the
/// surface within a probe's longest reach ([`PROBE_MAX`], [`AIM_PAST`] past it included). Each
/// step of the approach divides the distance by about 6 on Part 6 (rays meet its faces at
/// c ≈ 0.75), so the last one or two steps before the ray came within ε were spent where a probe
/// already lands inside: probing from 16 ε took 6 % fewer evaluations on Part 6 at 1080p and 7 %
/// on Part 1 (64 ε: 0.4 % fewer still, the reach being what limits it). A probe that lands outside
/// is looked behind as any other.
pub const EARLY_PROBE: f64 = 16.0;

/// With refinement on, a look into a probe's gap that misses this close to a surface (in hit
/// thresholds ε(t)) may have landed beside a narrow dip, and looks on (see [`MORE_LOOKS`]). It is
/// not a hit by itself, under any bound: a hit is a crossing. Under warps and strong non-uniform
/// scales the bound can be hundreds of times below the distance (a ray passing a rim a pixel away
/// reads a bound below ε/8), and even a tight bound dips below ε/8 without a surface where two
/// surfaces of a CSG nearly meet (a 5 cm sphere minus one 2.9e-6 larger, empty, reads 1.45e-6).
pub const CONVERGED: f64 = 0.125;

/// With refinement on, a probe's gap gets one look where a dip would lie; a look that misses within
/// [`CONVERGED`] thresholds of a surface may have landed beside a narrow dip (a filament the ray
/// grazes) and looks on into what is left of the gap. A ray holds at most this many further looks:
/// enough to find the dip, few enough that rays crawling along loose bounds, which leave gaps
/// every few probes, do not spend their steps on them.
pub const MORE_LOOKS: f64 = 6.0;

/// Further looks a probe earns back per ε(t) of its reach, up to [`MORE_LOOKS`]: a ray that spent
/// its looks on one dip has looks again a few probes on, where a sheet folded back on itself or
/// the next of a stack of sheets is crossed (a budget per ray left those to be stepped over: a
/// sheet 2e-4 thick under two bends, seen face-on, 17 % of the frame missed). Half a look per ε:
/// a quarter left more of those sheets missed (2.4 %), one a look let rays that crawl along loose
/// bounds spend their steps looking (hard seed 1617 1.6 %).
pub const LOOKS_PER_PROBE_REACH: f64 = 1.0 / 2.0;

/// Every this many steps, with [`StepCap::Best`], a ray still marching is checked for a surface it
/// grazes ahead (and closed on it), so that grazed floors and horizons cost about what they cost
/// under a cap of this many steps while rays that crawl along loose bounds get the whole cap.
pub const GRAZING_CHECK: u32 = 512;

/// With refinement on, a ray whose looks into a gap gave up closer than this many hit thresholds
/// ε(t) to a surface has found a narrow dip it could not resolve: it probes on from the shortest
/// reach, [`PROBE`]; a probe of the reach it had built up (up to [`PROBE_MAX`]) would pass the
/// dip's far side.
pub const NARROW: f64 = 1.0 / 32.0;

/// With refinement on, a ray whose looks into a gap gave up where the gap's far end reads less
/// than [`CONVERGED`] thresholds, the distance falling towards it by at least [`FINE_SLOPE`] of
/// the gap's length, has closed in on a sheet from one side that may lie on the other (a sheet
/// 1e-6 thick under bends and twists, crossed along 0.02–0.08 ε(t), its distance along the ray an
/// uneven V: no rule on three points tells the side). It marches the gap again, from its safe
/// end to a little past its far end, sphere tracing with steps of at least this many ε(t) and no
/// probes: a bound's steps never pass a surface, so they close in on the first one, and the
/// floor steps into any sheet crossed along more than this.
pub const FINE_STEP: f64 = 1.0 / 64.0;

/// See [`FINE_STEP`]: a gap whose ends read nearly the same distance is a surface grazed along
/// (a floor looked along, a rim under a loose bound), which a fine march would crawl through at
/// ε/8 a step (hard random scenes spent their whole step cap so); 0.05 cost `disc_needle` 31 %
/// more evaluations, 0.1 about 20 %, with the same fuzz findings fixed.
pub const FINE_SLOPE: f64 = 0.1;

/// A tree whose non-uniform scales and ellipsoids stretch no axis more than this against another
/// ([`Sdf::stretch`](crate::Sdf::stretch)) has a bound tight enough that the ratio of a gap's
/// ends' distances says where the dip lies: the gap's first look goes there, unclamped
/// ([`MarchParams::aim_dips`]). Kept to the gap's middle half, the look landed beside a cap 1e-6
/// thick seen face-on (fuzz finding 18: the ratio put the dip at 0.94 of the gap, the look went to
/// 0.75); under `stress/disc_needle`'s 1000:1 scales the ratio misleads and the clamped looks do
/// better.
pub const TIGHT_STRETCH: f64 = 2.0;

/// Where each lane's ray stands.
#[derive(Clone, Copy, Debug)]
pub(crate) struct LaneState<T: Real> {
    /// Distance along the ray of the next evaluation.
    pub t: T,
    /// End of the ray's interval: a miss once `t ≥ t1`.
    pub t1: T,
    /// Lanes still marching.
    pub active: T::Mask,
    /// Lanes that found a surface.
    pub hit: T::Mask,
    /// Steps taken.
    pub steps: T,
    /// Lanes retired at the step cap.
    pub exhausted: T::Mask,
    /// Current over-relaxation factor (ω, or 1 after an overshoot).
    w: T,
    /// Distance at the last accepted point, and the step taken from it (ESO's overlap test;
    /// 0 after a probe or an undone step).
    prev_d: T,
    prev_step: T,
    /// The step taken from the last accepted point, probe or not (the cap's extrapolation).
    last_step: T,
    /// The point of smallest `d/t` seen, its distance and where: the best candidate at the
    /// step cap.
    best_d: T,
    best_t: T,
    /// Lanes whose current point is a probe (see [`PROBE`]), and the safe point it was taken from.
    probing: T::Mask,
    probe_from: T,
    /// The distance where the probe was taken from.
    probe_d: T,
    /// How far the next probe reaches past the safe step, in ε(t).
    reach: T,
    /// Lanes whose current point is a look into a probe's gap; the probe it returns to and the
    /// distance there.
    looking: T::Mask,
    look_from: T,
    look_d: T,
    /// Lanes marching a narrow dip finely (see [`FINE_STEP`]), up to `look_from`.
    fine: T::Mask,
    /// Further looks the ray may still take (see [`MORE_LOOKS`]).
    looks_left: T,
}

/// What a step's probes and looks found, lane by lane ([`LaneState::resolve_gap`]).
#[derive(Clone, Copy)]
struct GapEnds<T: Real> {
    /// Lanes that stood at a look.
    looked: T::Mask,
    /// Looks that found the surface, and those that did not.
    look_hit: T::Mask,
    look_miss: T::Mask,
    /// Probes that landed inside: crossings.
    crossed: T::Mask,
    /// Probes that stayed outside and leave a gap to look into.
    gap: T::Mask,
    /// Looks that look on into the rest of their gap.
    look_on: T::Mask,
    /// Lanes marching a narrow dip finely at this point, and those that start to.
    fine: T::Mask,
    fine_from: T::Mask,
    /// The step to the next look, where one is taken.
    to_gap: T,
}

impl<T: Real> GapEnds<T> {
    /// No lane at a probe or a look.
    #[inline(always)]
    fn none() -> Self {
        let no = T::mask_splat(false);
        GapEnds {
            looked: no,
            look_hit: no,
            look_miss: no,
            crossed: no,
            gap: no,
            look_on: no,
            fine: no,
            fine_from: no,
            to_gap: T::zero(),
        }
    }
}

/// Where a probe aims ([`LaneState::aim`]).
#[derive(Clone, Copy)]
struct Aim<T: Real> {
    /// The probe's step: `d` plus its reach, or where the slope puts the surface ([`AIM_PAST`]).
    step: T,
    /// Lanes that probe from here although further than ε(t) ([`EARLY_PROBE`]).
    early: T::Mask,
}

/// How far a ray's distance fell over its last step, and that step ([`LaneState::closing`]):
/// their ratio is the closing rate `c` (1 for a ray meeting a plane head on, 0 alongside it),
/// kept as a fraction so that each rule that needs the rate divides once, independently of the
/// others (the rate's own division, and one after it for ω and one for the aim, cost Part 6
/// stalls on the divider every step).
#[derive(Clone, Copy)]
struct Closing<T: Real> {
    fell: T,
    step: T,
}

impl<T: Real> Closing<T> {
    /// ω = [`OMEGA_MARGIN`]·2/(1 + c), `c` clamped to [0, 1], ω to [1, [`OMEGA_MAX`]].
    #[inline(always)]
    fn omega(self) -> T {
        let (zero, one) = (T::zero(), T::one());
        let w = T::splat(2.0 * OMEGA_MARGIN) * self.step / (self.step + self.fell.max(zero).min(self.step));
        w.max(one).min(T::splat(OMEGA_MAX))
    }
}

/// The over-relaxation of a ray's first step: with [`MarchParams::slopes`] none (1), since no
/// slope is known yet to size it; a fixed ω = 1.2 from the cone's start overshot on 55 % of Part
/// 6's hits, each an evaluation undone (2.5 % of its evaluations, 3.4 % of Part 1's).
#[inline]
fn first_omega<T: Real>(m: &MarchParams<T>) -> f64 {
    if m.slopes { 1.0 } else { m.omega }
}

impl<T: Real> LaneState<T> {
    /// Rays starting at `t0` in the lanes of `active` that have a non-empty interval.
    #[inline]
    pub fn new(t0: T, t1: T, active: T::Mask, m: &MarchParams<T>) -> Self {
        LaneState {
            t: t0,
            t1,
            active: active & t0.lt(t1),
            hit: T::mask_splat(false),
            steps: T::zero(),
            exhausted: T::mask_splat(false),
            w: T::splat(first_omega(m)),
            prev_d: T::zero(),
            prev_step: T::zero(),
            last_step: T::zero(),
            best_d: T::splat(f64::INFINITY),
            best_t: t0,
            probing: T::mask_splat(false),
            probe_from: t0,
            probe_d: T::zero(),
            reach: T::splat(PROBE),
            looking: T::mask_splat(false),
            look_from: t0,
            look_d: T::zero(),
            fine: T::mask_splat(false),
            looks_left: T::splat(MORE_LOOKS),
        }
    }

    /// Lanes of `fresh` start a new ray: `t0`, `t1` there, everything else as [`new`](Self::new).
    #[inline]
    pub fn restart(&mut self, fresh: T::Mask, t0: T, t1: T, m: &MarchParams<T>) {
        let zero = T::zero();
        self.t = T::select(fresh, t0, self.t);
        self.t1 = T::select(fresh, t1, self.t1);
        self.active = (self.active & !fresh) | (fresh & t0.lt(t1));
        self.hit = self.hit & !fresh;
        self.exhausted = self.exhausted & !fresh;
        self.steps = T::select(fresh, zero, self.steps);
        self.prev_d = T::select(fresh, zero, self.prev_d);
        self.prev_step = T::select(fresh, zero, self.prev_step);
        self.last_step = T::select(fresh, zero, self.last_step);
        // The rest is state only some rules touch: where a rule is off its fields keep the
        // values `new` gave them, whatever the lane's earlier rays did.
        if m.omega > 1.0 {
            self.w = T::select(fresh, T::splat(first_omega(m)), self.w);
        }
        if m.step_cap == StepCap::Best {
            self.best_d = T::select(fresh, T::splat(f64::INFINITY), self.best_d);
            self.best_t = T::select(fresh, t0, self.best_t);
        }
        if m.refine {
            self.probing = self.probing & !fresh;
            self.probe_from = T::select(fresh, t0, self.probe_from);
            self.reach = T::select(fresh, T::splat(PROBE), self.reach);
            self.probe_d = T::select(fresh, zero, self.probe_d);
            self.looking = self.looking & !fresh;
            self.fine = self.fine & !fresh;
            self.look_from = T::select(fresh, t0, self.look_from);
            self.look_d = T::select(fresh, zero, self.look_d);
            self.looks_left = T::select(fresh, T::splat(MORE_LOOKS), self.looks_left);
        }
    }

    /// One step of every active lane, `d` being the distance at its current point. Without
    /// refinement (the article's rule) a hit if `d < ε(t)`; with it, a hit only where the ray is
    /// inside the solid: a probe past a point within ε(t) that lands inside (a crossing, see
    /// [`PROBE`]), a look that does, or an ordinary point that does. Otherwise advance by `ω·d`,
    /// a miss once `t ≥ t1`. With ω > 1 (Enhanced Sphere Tracing, Keinert et al. 2014) a step
    /// that overshot — the unbounding spheres of two consecutive points no longer overlap — is
    /// undone back to the last safe point and that lane continues with ω = 1. A refined hit's
    /// `t` is one sphere step on from the point whose distance decided it, on the surface.
    // Always inlined: called out of line (LLVM's choice once the look's share made it larger)
    // the lane state goes through memory every step; Part 6 at 1080p measured 0.79-0.90x.
    #[inline(always)]
    pub fn step(&mut self, d: T, m: &MarchParams<T>) {
        let (zero, one) = (T::zero(), T::one());
        let active = self.active;
        self.steps = self.steps + T::select(active, one, zero);
        let mut ok = active;
        if m.omega > 1.0 {
            let fail = active & (d.abs() + self.prev_d.abs()).lt(self.prev_step);
            // Back to the last point known safe; the next step evaluates there.
            self.t = T::select(fail, self.t - self.prev_step + self.prev_d, self.t);
            self.w = T::select(fail, one, self.w);
            self.prev_step = T::select(fail, zero, self.prev_step);
            ok = active & !fail;
        }
        // How far the last step closed in (meaningful where `prev_step > 0`: after the overshoot
        // test, which clears `prev_step` where it undoes a step).
        let closing = if m.slopes { self.closing(d) } else { Closing { fell: zero, step: one } };
        if m.omega > 1.0 && m.slopes {
            // The step from here, sized by how fast the last one closed in (OMEGA_MARGIN); after
            // an overshoot the one step from the safe point is not over-relaxed.
            self.w = T::select(ok & self.prev_step.gt(zero), closing.omega(), self.w);
        }
        if m.step_cap == StepCap::Best {
            // d/t below the best's, multiplied out: a division every step stalled on the divider.
            let tiny = T::splat(1e-30);
            let better = ok & (d * self.best_t.max(tiny)).lt(self.best_d * self.t.max(tiny));
            self.best_d = T::select(better, d, self.best_d);
            self.best_t = T::select(better, self.t, self.best_t);
        }
        let eps = m.epsilon(self.t);
        let (h, step, aside) = if m.refine {
            // Inside, and only inside: a distance of exactly 0 is not inside either (a surface
            // the distance only touches, a shape minus itself, reads 0 only where rounding lands
            // on it, which happens in f32 and hardly in f64); a point on a real surface probes
            // on and crosses.
            let near = d.lt(eps * T::splat(CONVERGED));
            let close = ok & d.lt(zero);
            // Many steps no lane stands at a probe or a look: those take the ordinary rules
            // alone, with the probe and look masks known false (the selects fold away). Of the
            // rest, most have probes but no look and no fine march (Part 6 at 1080p: 53 % of its
            // packet steps have a lane at a probe, look or fine march; most of those only probes):
            // those take the probes' rules with the look's masks known false.
            if T::any(ok & (self.looking | self.fine)) {
                let ends = self.resolve_gap::<true>(d, ok, close, near, eps, m);
                self.refined_step((d, closing), (ok, close), eps, ends, m)
            } else if T::any(ok & self.probing) {
                let ends = self.resolve_gap::<false>(d, ok, close, near, eps, m);
                self.refined_step((d, closing), (ok, close), eps, ends, m)
            } else if T::any(ok & !d.ge(eps * T::splat(EARLY_PROBE))) {
                self.refined_step((d, closing), (ok, close), eps, GapEnds::none(), m)
            } else {
                // No lane within EARLY_PROBE thresholds of a surface (16 % of Part 6's steps; a
                // NaN counts as within): none probes or is inside, so each takes its ordinary
                // step, and the rules above would leave every lane probing, looking and fine
                // marching nothing, with the shortest reach.
                let no = T::mask_splat(false);
                (self.probing, self.looking, self.fine) = (no, no, no);
                self.reach = T::splat(PROBE);
                (no, self.relaxed_step(d, m), no)
            }
        } else {
            (ok & d.lt(eps), self.relaxed_step(d, m), T::mask_splat(false))
        };
        self.hit = self.hit | h;
        ok = ok & !h;
        self.prev_d = T::select(ok, d, self.prev_d);
        // Probes and looks are not over-relaxed steps: the overlap test must not undo them.
        self.prev_step = T::select(ok, T::select(aside, zero, step), self.prev_step);
        self.last_step = T::select(ok & step.gt(zero), step, self.last_step);
        self.t = T::select(ok, self.t + step, self.t);
        self.active = active & !h & !(ok & self.t.ge(self.t1));
    }

    /// The probes and looks of this step (lanes of `ok` standing at one): which found the
    /// surface, which leave a gap to look into and where, which look on. Updates the probe's and
    /// the look's ends and the looks left. Without `LOOKS` no lane of `ok` stands at a look or
    /// marches finely (the caller knows), and the masks that says are constants.
    #[inline(always)]
    fn resolve_gap<const LOOKS: bool>(
        &mut self,
        d: T,
        ok: T::Mask,
        close: T::Mask,
        near: T::Mask,
        eps: T,
        m: &MarchParams<T>,
    ) -> GapEnds<T> {
        let (zero, no) = (T::zero(), T::mask_splat(false));
        let probed = ok & self.probing;
        let looked = if LOOKS { ok & self.looking } else { no };
        // A look that finds the surface is a hit there.
        let look_hit = looked & close;
        let look_miss = looked & !close;
        // A probe inside the surface: a crossing, the hit is where it was taken from.
        let crossed = probed & close;
        // A probe outside whose unbounding sphere and its origin's leave a gap: something may lie
        // between (a sheet thinner than the probe's reach, a surface the distance only touches,
        // the dip of a grazed filament), so the next point is where a dip would lie.
        let span = self.t - self.probe_from;
        let before_open = (self.probe_d + d).lt(span);
        let gap = probed & !crossed & before_open;
        // Most steps no lane stands at a look, and few leave a gap: what only those need is
        // left out then (two divisions among it).
        let (look_on, fine_from) =
            if LOOKS && T::any(looked) { self.look_again(d, look_miss, before_open, near, eps) } else { (no, no) };
        let fine = if LOOKS { ok & self.fine } else { no };
        self.looks_left = T::select(look_on | fine_from, self.looks_left - T::one(), self.looks_left);
        let to_gap = if T::any(gap | look_on | fine_from) { self.dip(d, gap, fine_from, m) - self.t } else { zero };
        GapEnds { looked, look_hit, look_miss, crossed, gap, look_on, fine, fine_from, to_gap }
    }

    /// The looks of this step that look on (`look_miss` lanes within [`CONVERGED`] of a surface
    /// with looks left) and those that start a fine march instead; updates the gap's ends.
    /// `before_open`: whether the part of the gap before the look is still open.
    #[inline(always)]
    fn look_again(
        &mut self,
        d: T,
        look_miss: T::Mask,
        before_open: T::Mask,
        near: T::Mask,
        eps: T,
    ) -> (T::Mask, T::Mask) {
        // A look that misses within ε/8 of a surface may have landed beside a dip: while the ray
        // has looks left, it looks on into one part of the gap, the other being given up: the
        // part whose far end reads the smaller distance (where the distance falls, towards the
        // dip), if that part is still open, else the other if it is. Looking on after the look
        // makes it the safe point. Otherwise the ray goes back to the probe and marches on.
        let more = look_miss & self.looks_left.ge(T::one()) & near;
        let after_open = (d + self.look_d).lt(self.look_from - self.t);
        let towards_after = after_open & self.look_d.lt(self.probe_d);
        let before = more & before_open & !towards_after;
        let after = more & !before & after_open;
        self.look_from = T::select(before, self.t, self.look_from);
        self.look_d = T::select(before, d, self.look_d);
        self.probe_from = T::select(after, self.t, self.probe_from);
        self.probe_d = T::select(after, d, self.probe_d);
        let look_on = before | after;
        // Looks that give up where the gap's far end reads less than ε/8, the distance falling
        // towards it, have closed in on it from one side while the sheet may lie on the other:
        // the ray marches the gap finely (FINE_STEP) from its safe end, one sphere step on from
        // there, to a little past its far end (where the line through the gap's two ends, by now
        // both on the near face's slope, reaches zero, a quarter on), for the price of a look.
        let (lo, d_lo, hi, d_hi) = (self.probe_from, self.probe_d, self.look_from, self.look_d);
        let run = (d_hi * (hi - lo) / (d_lo - d_hi).max(T::splat(1e-30)) * T::splat(1.25)).max(d_hi);
        let falls = (d_lo - d_hi).gt((hi - lo) * T::splat(FINE_SLOPE));
        let narrow = d_hi.lt(eps * T::splat(CONVERGED)) & falls;
        let fine_from = look_miss & !look_on & narrow & self.looks_left.ge(T::one());
        self.look_from = T::select(fine_from, hi + run, self.look_from);
        (look_on, fine_from)
    }

    /// Where the look into a gap goes (the `gap` lanes' own, the others' after looking on), or
    /// for the lanes of `fine_from` where their fine march starts.
    #[inline(always)]
    fn dip(&self, d: T, gap: T::Mask, fine_from: T::Mask, m: &MarchParams<T>) -> T {
        let zero = T::zero();
        // Where the (part of the) gap between the safe point and its far end is crossed if the
        // distance falls and rises there at one rate: a sheet the ray passes through reads
        // |distance| times the sine of its angle, loose bounds a factor less again, so the dip
        // lies where the gap divides in the ratio of its ends' distances. Kept to its middle
        // half, so that looks on into a part of it close in on the dip instead of crowding at
        // one end, and between the ends' unbounding spheres (what lies inside them is known to
        // be empty).
        let (lo, d_lo) = (self.probe_from, self.probe_d);
        let (hi, d_hi) = (T::select(gap, self.t, self.look_from), T::select(gap, d, self.look_d));
        let sum = d_lo + d_hi;
        let share = T::select(sum.gt(zero), d_lo / sum.max(T::splat(1e-30)), T::splat(0.5));
        // A gap's first look takes the ratio as it is where the bound is tight (aim_dips).
        let kept = share.max(T::splat(0.25)).min(T::splat(0.75));
        let share = if m.slopes && m.aim_dips { T::select(gap, share, kept) } else { kept };
        let dip = (lo + (hi - lo) * share).max(lo + d_lo).min(hi - d_hi);
        T::select(fine_from, lo + d_lo, dip)
    }

    /// The rest of a refined step for the lanes of `ok`, after their probes and looks (`ends`),
    /// the distance being `d` and how far the last step closed in: hits, the next probes, and
    /// the step of every lane. Returns the hits, the steps, and the lanes whose step is a probe
    /// or a look (not an over-relaxed step).
    #[inline(always)]
    fn refined_step(
        &mut self,
        (d, closing): (T, Closing<T>),
        (ok, close): (T::Mask, T::Mask),
        eps: T,
        ends: GapEnds<T>,
        m: &MarchParams<T>,
    ) -> (T::Mask, T, T::Mask) {
        let GapEnds { looked, look_hit, look_miss, crossed, gap, look_on, fine, fine_from, to_gap } = ends;
        // Every other point, a probe that stayed outside included, is an ordinary one.
        let plain = ok & !looked & !crossed & !gap;
        let inside = plain & close;
        let h = look_hit | crossed | inside;
        // The hit goes one sphere step on from where its distance was read (a crossing's from
        // the probe's origin), onto the surface, or back onto it from inside; that distance is
        // at hand, so placing the hit costs no evaluation. A ray that starts inside (a camera in
        // a solid) is hit where it starts: the solid's surface behind that point is not on the
        // ray's interval (stepping back put it behind the camera, at negative depth).
        let started_inside = inside & self.steps.le(T::one());
        let (at, d_at) = (T::select(crossed, self.probe_from, self.t), T::select(crossed, self.probe_d, d));
        self.t = T::select(h, at + T::select(started_inside, T::zero(), d_at), self.t);
        let aim = self.aim(d, eps, closing, m);
        let probe = plain & !inside & !fine & (d.lt(eps) | aim.early);
        let back = self.look_from - self.t;
        let into_gap = gap | look_on;
        self.looking = into_gap;
        self.look_from = T::select(gap, self.t, self.look_from);
        self.look_d = T::select(gap, d, self.look_d);
        self.probing = probe;
        self.probe_from = T::select(probe, self.t, self.probe_from);
        self.probe_d = T::select(probe, d, self.probe_d);
        // Each probe earns back a share of a further look, by its reach: a ray that spent its
        // looks on one dip has some again for the next one a few probes on.
        let earned = (self.looks_left + self.reach * T::splat(LOOKS_PER_PROBE_REACH)).min(T::splat(MORE_LOOKS));
        self.looks_left = T::select(probe, earned, self.looks_left);
        let aside = probe | gap | look_miss | fine;
        // At least two spacings of the lane type at `t`: ε/64 of the f32 floor of ε is less than
        // one, and the step would not move the ray.
        let fine_step = d.max(eps * T::splat(FINE_STEP)).max(self.t * T::splat(2.0 * T::EPSILON));
        let ordinary = T::select(fine, fine_step, self.relaxed_step(d, m));
        let probe_step = aim.step;
        let step =
            T::select(into_gap | fine_from, to_gap, T::select(look_miss, back, T::select(probe, probe_step, ordinary)));
        // A fine march ends at its end (kept in `look_from`) or on a hit.
        self.fine = fine_from | (fine & !inside & (self.t + step).lt(self.look_from));
        let doubled = (self.reach + self.reach).min(T::splat(PROBE_MAX));
        // A ray whose looks gave up on a narrow dip (the gap's far end, where it goes back to,
        // closer than ε/32) probes on from the shortest reach: the dip's far face is likely
        // within a fraction of ε, which longer probes and their looks pass over.
        let given_up = look_miss & !look_on & self.look_d.lt(eps * T::splat(NARROW));
        let kept = (gap | look_miss) & !given_up;
        self.reach = T::select(probe, doubled, T::select(kept, self.reach, T::splat(PROBE)));
        (h, step, aside)
    }

    /// The over-relaxed step `ω·d`, or the safe `d` where `ω·d` would reach the ray's end: a lane
    /// that reaches it stops without another evaluation, so an overshoot past a surface just
    /// before the end would go unchecked (a torus that a step of 1.9·d passed, the scene's box
    /// ending before the point after it: the fuzz target's sixteenth finding).
    #[inline(always)]
    fn relaxed_step(&self, d: T, m: &MarchParams<T>) -> T {
        let relaxed = self.w * d;
        if m.omega > 1.0 { T::select((self.t + relaxed).ge(self.t1), d, relaxed) } else { relaxed }
    }

    /// How far the distance fell over the step to this point (distance `d`), and that step.
    /// Meaningful only where the step is known (`prev_step > 0`: not after a probe, a look or an
    /// undone step).
    #[inline(always)]
    fn closing(&self, d: T) -> Closing<T> {
        Closing { fell: self.prev_d - d, step: self.prev_step.max(T::splat(1e-30)) }
    }

    /// Where a probe from this point (distance `d`) would aim by how fast the last step closed in
    /// ([`AIM_PAST`]), and whether the ray probes from here already ([`EARLY_PROBE`]). Without
    /// [`MarchParams::slopes`] no lane aims: probes reach `d` plus their reach.
    #[inline(always)]
    fn aim(&self, d: T, eps: T, closing: Closing<T>, m: &MarchParams<T>) -> Aim<T> {
        let reach = d + eps * self.reach;
        if !m.slopes {
            return Aim { step: reach, early: T::mask_splat(false) };
        }
        let Closing { fell, step: last } = closing;
        // The rate c = fell/last above AIM_RATE; the surface d/c ahead.
        let slowest = last * T::splat(AIM_RATE);
        let aimed = self.prev_step.gt(T::zero()) & fell.gt(slowest);
        let to_surface = d * last / fell.max(slowest) + eps * T::splat(AIM_PAST);
        let longest = d + eps * T::splat(PROBE_MAX);
        let step = T::select(aimed, to_surface.max(reach).min(longest), reach);
        let early = aimed & d.lt(eps * T::splat(EARLY_PROBE)) & to_surface.le(longest);
        Aim { step, early }
    }

    /// Retires the lanes of `capped` (still marching at the step cap) and returns the packet
    /// evaluations spent. With [`StepCap::Best`] the best candidate becomes a hit only if it is
    /// one, within [`CAP_HIT_FACTOR`] hit thresholds of the surface; the others are closed on a
    /// grazed surface where one lies ahead ([`close_grazing`](Self::close_grazing)). Every other
    /// capped ray is a miss.
    #[inline]
    pub fn retire_capped(&mut self, f: &Eval<T>, ray: (&V3<T>, &V3<T>), capped: T::Mask, m: &MarchParams<T>) -> u32 {
        self.active = self.active & !capped;
        self.exhausted = self.exhausted | capped;
        if m.step_cap != StepCap::Best {
            return 0;
        }
        let d = self.best_d;
        let near = capped & d.lt(T::splat(CAP_HIT_FACTOR) * m.epsilon(self.best_t));
        let last_t = self.t;
        // With refinement the candidate goes one sphere step on, as every refined hit does.
        let at = if m.refine { self.best_t + d } else { self.best_t };
        self.t = T::select(near, at, self.t);
        self.hit = self.hit | near;
        self.close_grazing(f, ray, capped & !near, last_t, m).0
    }

    /// Closes the lanes still marching after each [`MarchParams::grazing_check`] steps (counted
    /// from the ray's first, [`MarchParams::steps_before`] included) on the surface they graze,
    /// where one lies ahead; the others march on. Returns the packet evaluations spent.
    #[inline]
    pub fn check_grazing(&mut self, f: &Eval<T>, ray: (&V3<T>, &V3<T>), m: &MarchParams<T>) -> u32 {
        if m.grazing_check == 0 {
            return 0;
        }
        let (period, taken) = (T::splat(m.grazing_check as f64), self.steps + T::splat(m.steps_before as f64));
        // Most rays stop long before their first check: a comparison decides that, and the
        // division below is taken only where a ray has gone that far (a stream asks every step).
        if !T::any(self.active & taken.ge(period)) {
            return 0;
        }
        let due = self.active & self.steps.gt(T::zero()) & (taken - period * (taken / period).floor()).lt(T::one());
        if !T::any(due) {
            return 0;
        }
        let (evals, closed) = self.close_grazing(f, ray, due, self.t, m);
        self.active = self.active & !closed;
        evals
    }

    /// A ray that grazes a surface closes in on it geometrically, too slowly for any cap; so
    /// where the last two distances of a lane of `lanes` (its next point `last_t`), extrapolated
    /// linearly, reach zero before the ray's end, the point just past that root is evaluated, and
    /// if it is inside, the sign change is bisected onto the surface: a hit (a sign change along
    /// the ray is a surface the ray really crosses). Returns the evaluations and the lanes hit.
    #[inline]
    fn close_grazing(
        &mut self,
        f: &Eval<T>,
        ray: (&V3<T>, &V3<T>),
        lanes: T::Mask,
        last_t: T,
        m: &MarchParams<T>,
    ) -> (u32, T::Mask) {
        let grazing = lanes & self.last_step.gt(T::zero());
        if !T::any(grazing) {
            return (0, T::mask_splat(false));
        }
        let ends = Grazing { lanes: grazing, last_t, prev_d: self.prev_d, last_step: self.last_step, t1: self.t1 };
        let (evals, bracket, t) = bisect_grazing(f, ray, ends, m);
        self.t = T::select(bracket, t, self.t);
        self.hit = self.hit | bracket;
        (evals, bracket)
    }

    /// Whether the active lanes can be handed to another marcher now, which starts them afresh
    /// from [`safe_t`](Self::safe_t): none is in the middle of a run of probes, and none has
    /// state a fresh march would not know that decides its next steps: a dropped
    /// over-relaxation (which decides where a ray that runs along a surface ends) or, with
    /// [`MarchParams::slopes`], the last step that sizes the next.
    #[inline]
    pub fn can_hand_off(&self, m: &MarchParams<T>) -> bool {
        // With slopes, a ray's next step depends on its last one, which a fresh march lacks;
        // after a probe, a look or an undone step there is none, and the fresh march's first
        // step differs only in not being over-relaxed.
        let own_w = if m.slopes { self.prev_step.gt(T::zero()) } else { self.w.lt(T::splat(m.omega)) };
        !T::any(self.active & (self.probing | self.looking | self.fine | own_w))
    }

    /// The last point known safe for the active lanes (after an over-relaxed step `t` may lie
    /// beyond it): where a lane handed to another marcher resumes. Only asked when
    /// [`can_hand_off`](Self::can_hand_off), so no lane stands at a probe or a look.
    #[inline]
    pub fn safe_t(&self) -> T {
        T::select(self.active & self.prev_step.gt(T::zero()), self.t - self.prev_step + self.prev_d, self.t)
    }
}

/// What [`bisect_grazing`] needs of the lanes it closes.
#[derive(Clone, Copy)]
struct Grazing<T: Real> {
    /// The lanes to try.
    lanes: T::Mask,
    /// Their next point, the distance at their last accepted point and the step taken from it.
    last_t: T,
    prev_d: T,
    last_step: T,
    /// Their ends.
    t1: T,
}

/// The extrapolation and bisection of [`LaneState::close_grazing`]: the evaluations, the lanes
/// whose sign change was bracketed, and their hit points. Out of line and given the lane state's
/// values, not the state: the lane state must not escape the march loop, or LLVM keeps all of it
/// in memory and every select of a step becomes a masked store (Part 6 at 1080p measured 1.5x).
#[inline(never)]
fn bisect_grazing<T: Real>(f: &Eval<T>, ray: (&V3<T>, &V3<T>), g: Grazing<T>, m: &MarchParams<T>) -> (u32, T::Mask, T) {
    let none = T::mask_splat(false);
    let (origin, dir) = ray;
    let at = |t: T| f(&(*origin + *dir * t));
    let d_last = at(g.last_t);
    let slope = (g.prev_d - d_last) / g.last_step;
    let root = g.last_t + d_last / slope.max(T::splat(1e-30));
    let beyond = root + (root - g.last_t) * T::splat(0.25) + m.epsilon(root);
    let tried = g.lanes & slope.gt(T::zero()) & d_last.gt(T::zero()) & beyond.lt(g.t1);
    if !T::any(tried) {
        return (1, none, g.last_t);
    }
    let bracket = tried & at(beyond).lt(T::zero());
    let mut evals = 2;
    if !T::any(bracket) {
        return (evals, none, g.last_t);
    }
    let (mut lo, mut hi, mut d_lo) = (g.last_t, beyond, d_last);
    for _ in 0..32 {
        let mid = (lo + hi) * T::splat(0.5);
        let d_mid = at(mid);
        let inside = d_mid.lt(T::zero());
        evals += 1;
        hi = T::select(inside, mid, hi);
        lo = T::select(inside, lo, mid);
        d_lo = T::select(inside, d_lo, d_mid);
        if !T::any(bracket & (hi - lo).gt(m.epsilon(lo))) {
            break;
        }
    }
    // The bracket's outer end, one sphere step on with refinement.
    (evals, bracket, if m.refine { lo + d_lo } else { lo })
}
