//! Adaptive block length with error control, and located regime transitions: the wear loop
//! as an ODE solver in cycles (`dD/dN = k_w R(D)`, `R` the depth rate of the profile `D`, one
//! force evaluation per dynamic solve).
//!
//! **The pair.** Explicit Euler / Heun (Hairer, Nørsett & Wanner, *Solving ODEs I*, §II.4,
//! the embedded pair of order 1(2)): `k1 = R(D_n)` (the solve at the accepted profile, which
//! also gives its class), the Euler predictor `D_E = D_n + h k_w k1`, `k2 = R(D_E)` (one more
//! dynamic solve, from the dynamic state the first one ended in), the Heun corrector
//! `D_H = D_n + h k_w (k1 + k2) / 2`. The rate is linear in the load shares (Archard), so the
//! corrector is the update with the mean shares. The local error estimate is
//! `|D_H - D_E|` (max norm over both flanks' nodes) = the Euler step's error to leading order;
//! the Heun solution is kept (local extrapolation, second order). Why this pair and not step
//! doubling: two solves per step instead of three, the predictor's solve doubles as the
//! corrector's force evaluation, and its dynamic state carries into the next step; a
//! higher-order pair needs more solves of a rate that is only piecewise smooth (a regime
//! change is a kink in `R`), where the extra order does not pay.
//!
//! **Tolerance.** A step is accepted when `|D_H - D_E| <= tol max(max D_H, delta)`, `tol` the
//! `--wear-tol` (relative to the current largest depth) and `delta` the absolute floor, the
//! static mesh deflection (`F_m l` of the dynamics; `F_n / K_m0` without dynamics). A wear
//! increment comparable to `delta` changes which pairs carry the load (a worn pair unloads
//! once its wear exceeds the deflection): the run-in overshoot of an explicit block. Such a
//! step has `k2` far from `k1` and is rejected.
//!
//! **Controller.** `h_new = h min(GROWTH_LIMIT, max(SHRINK_LIMIT, SAFETY (1 / r)^(1/2)))`,
//! `r` the error over the tolerance (exponent 1/2: the estimate is `O(h^2)`); a rejected step
//! retries with the same rule (its `k1` kept). The first step adds
//! `FIRST_STEP_DEFLECTION_FRACTION delta` of depth at the unworn rate.
//!
//! **Transitions.** When the class label (`periodic-n`, `chaotic`, ...) of two accepted
//! profiles differs, the step is bisected in cycles on its dense output (the Heun step's
//! quadratic: `D(n + t) = D_n + t k_w (k1 + t / (2h) (k2 - k1))`, exact at both ends), each
//! midpoint one dynamic solve from the lower end's dynamic state, until the bracket is at
//! most `max(resolution cycles_high, RESOLUTION_FLOOR_OF_RUN N)`. A further change inside the
//! same step (the upper end of the first bracket differs from the accepted end) is located
//! the same way. The step's transition in the list is from the class of the accepted profile
//! at its start to that at its end, from the first switch's lower bracket end to the last
//! switch's upper one (`step_transition`): a midpoint's class met on the way (solved from
//! the lower end's dynamic state while the attractor changes, often `quasi-periodic` or
//! `unresolved`) is not a class of an accepted profile and is not listed. Consecutive
//! switches back and forth between two classes (A -> B -> A ...) over accepted steps are one
//! multistable band: its first and last switch.

use super::{
    check_params, class_label, BlockReport, Evaluation, ForceSource, LoopState, WearLoop,
    FAST_STIFFNESS_RELATIVE_BOUND, MAX_BLOCKS,
};
use crate::backend::Backend;
use crate::dynamics::{IntegrationSettings, TrajectoryParams};
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

pub use crate::wear::control::CONVERGED_RELATIVE;
use crate::wear::control::{error_ratio, first_step_cycles, step_factor};
pub use crate::wear::control::{
    StepStats, DEFAULT_WEAR_TOL, FIRST_STEP_DEFLECTION_FRACTION, GROWTH_LIMIT, MIN_STEP_OF_RUN,
    SAFETY, SHRINK_LIMIT,
};
/// Default `--regime-resolution`: a transition's bracket relative to its cycles.
pub const DEFAULT_REGIME_RESOLUTION: f64 = 0.02;
/// The absolute floor of the transition bracket, as a fraction of the run's cycles (10^2
/// cycles of a 10^7-cycle run: the wear of so few cycles is below 1e-5 of the run's).
pub const RESOLUTION_FLOOR_OF_RUN: f64 = 1e-5;
/// Most located transitions inside one step.
const MAX_TRANSITIONS_PER_STEP: usize = 6;

/// The adaptive loop's settings.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct AdaptiveSpec {
    /// `--wear-tol`: local error per step relative to the largest depth, in (0, 1).
    pub wear_tol: f64,
    /// `--regime-resolution`: transition bracket relative to its cycles, > 0.
    pub regime_resolution: f64,
    /// Force the first step's cycles (tests; `None`: from the deflection floor).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub first_step_cycles: Option<f64>,
}

impl Default for AdaptiveSpec {
    fn default() -> Self {
        AdaptiveSpec {
            wear_tol: DEFAULT_WEAR_TOL,
            regime_resolution: DEFAULT_REGIME_RESOLUTION,
            first_step_cycles: None,
        }
    }
}

impl AdaptiveSpec {
    /// Checked settings: `wear_tol` in (0, 1), `regime_resolution` in (0, 1).
    pub fn new(wear_tol: f64, regime_resolution: f64) -> Result<AdaptiveSpec> {
        if !(wear_tol.is_finite() && wear_tol > 0.0 && wear_tol < 1.0) {
            return Err(Error::invalid(
                "--wear-tol",
                wear_tol,
                "(0, 1) (relative to the largest depth)",
            ));
        }
        if !(regime_resolution.is_finite() && regime_resolution > 0.0 && regime_resolution < 1.0) {
            return Err(Error::invalid(
                "--regime-resolution",
                regime_resolution,
                "(0, 1) (relative to the transition's cycles)",
            ));
        }
        Ok(AdaptiveSpec {
            wear_tol,
            regime_resolution,
            first_step_cycles: None,
        })
    }
}

/// One located change of the class between accepted profiles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Transition {
    /// Class before (`periodic-8`, `chaotic`, ...).
    pub from: String,
    /// Class after.
    pub to: String,
    /// Largest cycles known to have the class `from` (first switch of a band).
    pub cycles_low: f64,
    /// Smallest cycles known to have the class `to` (last switch of a band).
    pub cycles_high: f64,
    /// True for a band of switches back and forth between two classes.
    pub multistable: bool,
    /// Switches in the band (1 for a single transition).
    pub switches: usize,
}

/// What one adaptive loop reports.
#[derive(Debug, Clone, Serialize)]
pub struct AdaptiveRun {
    /// Per accepted profile (the unworn first, the final last).
    pub blocks: Vec<BlockReport>,
    /// The final state.
    pub state: LoopState,
    /// Located transitions (bands merged).
    pub transitions: Vec<Transition>,
    /// The controller's counts.
    pub stats: StepStats,
    /// The deflection floor `delta`, m.
    pub deflection_floor_m: f64,
    /// Largest measured fast-stiffness error.
    pub fast_stiffness_max_relative_error: f64,
}

/// The deflection floor `delta` (m): `F_m l` with dynamics (`l` the configured reference
/// length), the static mesh deflection `F_n / K_m0` without.
pub fn deflection_floor_m(lp: &WearLoop, source: ForceSource, params: &TrajectoryParams) -> f64 {
    let static_m = lp.pair().normal_force_n / lp.unworn_mean_n_per_m;
    match source {
        ForceSource::Dynamic => crate::gear::backlash::reference_length_m(lp.config())
            .map(|l| params.load * l)
            .unwrap_or(static_m),
        _ => static_m,
    }
}

/// What every evaluation of one run shares.
struct Ctx<'a> {
    lp: &'a WearLoop,
    source: ForceSource,
    params: &'a TrajectoryParams,
    psi_rad: f64,
    settings: &'a IntegrationSettings,
    backend: &'a dyn Backend,
    kw: f64,
    cycles: f64,
    spec: AdaptiveSpec,
    exact_every: usize,
}

impl Ctx<'_> {
    /// The evaluation at `state` (the dynamics from `state.start`).
    fn eval(&self, state: &LoopState, stats: &mut StepStats) -> Result<Evaluation> {
        let worn = self.lp.worn(state)?;
        stats.evaluations += 1;
        self.lp.evaluate(
            &worn,
            state,
            self.source,
            self.params,
            self.psi_rad,
            self.settings,
            self.backend,
        )
    }

    /// `state` advanced by `h` cycles with the shares `shares`; the dynamic start `start`.
    fn advance(&self, state: &LoopState, shares: &[f64], h: f64, start: [f64; 2]) -> LoopState {
        let mut s = state.clone();
        s.start = start;
        self.lp.apply(&mut s, shares, self.kw, h, 1.0);
        s
    }

    /// The dense output of the step `(state, k1, k2, h)` at `t` in `[0, h]`.
    fn dense(
        &self,
        state: &LoopState,
        k: [&[f64]; 2],
        h: f64,
        t: f64,
        start: [f64; 2],
    ) -> LoopState {
        let c = t / (2.0 * h);
        let shares: Vec<f64> = k[0]
            .iter()
            .zip(k[1])
            .map(|(a, b)| a + c * (b - a))
            .collect();
        self.advance(state, &shares, t, start)
    }
}

pub(crate) fn label(e: &Evaluation) -> String {
    class_label(&e.report.class, e.report.period)
}

/// Largest depth of either profile, m.
pub(crate) fn max_depth_m(s: &LoopState) -> f64 {
    crate::wear::control::max_depth_of([&s.driving_depth_m, &s.driven_depth_m])
}

/// Largest pointwise depth difference of two states' profiles, m.
pub(crate) fn max_diff_m(a: &LoopState, b: &LoopState) -> f64 {
    crate::wear::control::max_diff_of(
        [&a.driving_depth_m, &a.driven_depth_m],
        [&b.driving_depth_m, &b.driven_depth_m],
    )
}

/// Largest relative difference of two final profiles (max norm over the larger's largest
/// depth).
pub fn relative_difference(a: &LoopState, b: &LoopState) -> f64 {
    let scale = max_depth_m(a).max(max_depth_m(b));
    if scale > 0.0 {
        max_diff_m(a, b) / scale
    } else {
        0.0
    }
}

/// One trajectory's adaptive loop over `cycles` from the unworn pair and `params`'s initial
/// state; `kw` is `k_w` (m^2/N). `exact_every` checks the fast stiffness every that many
/// accepted steps (0: never).
#[allow(clippy::too_many_arguments)]
pub fn run_adaptive(
    lp: &WearLoop,
    cycles: f64,
    source: ForceSource,
    spec: AdaptiveSpec,
    exact_every: usize,
    params: &TrajectoryParams,
    psi_rad: f64,
    settings: &IntegrationSettings,
    kw: f64,
    backend: &dyn Backend,
) -> Result<AdaptiveRun> {
    check_params(params, settings)?;
    super::check_blocks(cycles, Some(1), None)?;
    AdaptiveSpec::new(spec.wear_tol, spec.regime_resolution)?;
    let ctx = Ctx {
        lp,
        source,
        params,
        psi_rad,
        settings,
        backend,
        kw,
        cycles,
        spec,
        exact_every,
    };
    ctx.run()
}

impl Ctx<'_> {
    /// The stepping loop (see the module documentation). Over 80 lines: one controller loop
    /// whose state (step, estimate, rejection, carried dynamic state) splitting would scatter.
    fn run(&self) -> Result<AdaptiveRun> {
        let delta = deflection_floor_m(self.lp, self.source, self.params);
        let mut stats = StepStats::new();
        let mut fast_err: f64 = 0.0;
        let mut state = self.lp.start([self.params.x0, self.params.v0]);
        let mut ev = self.eval(&state, &mut stats)?;
        let mut blocks = vec![ev.report.clone()];
        let mut raw = Vec::new();
        let mut h = self.first_step(&state, &ev.shares, delta);
        let h_min = MIN_STEP_OF_RUN * self.cycles;
        while state.cycles < self.cycles * (1.0 - 1e-12) {
            let remaining = self.cycles - state.cycles;
            if h >= remaining * (1.0 - 1e-9) {
                h = remaining;
            }
            let start1 = ev.final_state.unwrap_or(state.start);
            let ye = self.advance(&state, &ev.shares, h, start1);
            let ev2 = match self.eval(&ye, &mut stats) {
                Ok(e) => e,
                Err(e) if h > h_min && is_worn_through(&e) => {
                    stats.rejected += 1;
                    h *= SHRINK_LIMIT;
                    continue;
                }
                Err(e) => return Err(e),
            };
            let mean: Vec<f64> = ev
                .shares
                .iter()
                .zip(&ev2.shares)
                .map(|(a, b)| 0.5 * (a + b))
                .collect();
            let yh = self.advance(&state, &mean, h, ev2.final_state.unwrap_or(start1));
            let err = max_diff_m(&yh, &ye);
            let ratio = error_ratio(err, max_depth_m(&yh), delta, self.spec.wear_tol);
            let factor = step_factor(ratio);
            if ratio > 1.0 && h > h_min {
                stats.rejected += 1;
                h = (h * factor).max(h_min);
                continue;
            }
            if ratio > 1.0 {
                stats.forced_accepts += 1;
            }
            let ev_next = self.eval(&yh, &mut stats)?;
            if self.exact_every > 0 && (stats.accepted + 1) % self.exact_every == 0 {
                fast_err = fast_err.max(self.fast_check(&yh)?);
            }
            let (from, to) = (label(&ev), label(&ev_next));
            if from != to {
                let k = [ev.shares.as_slice(), ev2.shares.as_slice()];
                let located = self.locate(&state, start1, k, h, &from, &to, &mut stats)?;
                raw.extend(step_transition(&located));
            }
            stats.accept(h, err, ratio);
            if stats.accepted > MAX_BLOCKS {
                return Err(Error::Numerical(format!(
                    "adaptive wear: more than {MAX_BLOCKS} accepted steps at --wear-tol {} \
                     (at {:e} of {:e} cycles); raise --wear-tol",
                    self.spec.wear_tol, yh.cycles, self.cycles
                )));
            }
            state = yh;
            ev = ev_next;
            blocks.push(ev.report.clone());
            h = (h * factor).max(h_min);
        }
        state.cycles = self.cycles;
        if let Some(last) = blocks.last_mut() {
            last.cycles = self.cycles;
        }
        if let Some(f) = ev.final_state {
            state.start = f;
        }
        Ok(AdaptiveRun {
            blocks,
            state,
            transitions: merge_bands(raw),
            stats,
            deflection_floor_m: delta,
            fast_stiffness_max_relative_error: fast_err,
        })
    }

    /// The first step: `FIRST_STEP_DEFLECTION_FRACTION delta` of depth at the unworn rate
    /// (at most the run), or the spec's.
    fn first_step(&self, state: &LoopState, shares: &[f64], delta: f64) -> f64 {
        if let Some(h) = self.spec.first_step_cycles {
            return h.clamp(MIN_STEP_OF_RUN * self.cycles, self.cycles);
        }
        let one = self.advance(state, shares, 1.0, state.start);
        first_step_cycles(max_depth_m(&one), delta, self.cycles)
    }

    /// The run-time check of the fast stiffness at `state`.
    fn fast_check(&self, state: &LoopState) -> Result<f64> {
        fast_check(self.lp, state)
    }

    /// The transitions inside the accepted step `(state, k, h)` from class `from` at its
    /// start to `to` at its end, each bracketed by bisection on the dense output.
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &self,
        state: &LoopState,
        start: [f64; 2],
        k: [&[f64]; 2],
        h: f64,
        from: &str,
        to: &str,
        stats: &mut StepStats,
    ) -> Result<Vec<Transition>> {
        let bracket = Bracket {
            n0: state.cycles,
            h,
            resolution: self.spec.regime_resolution,
            floor: RESOLUTION_FLOOR_OF_RUN * self.cycles,
        };
        bracket.locate(start, from, to, stats, &mut |t, lo_start, stats| {
            let y = self.dense(state, k, h, t, lo_start);
            self.eval(&y, stats)
        })
    }
}

/// One solve of a step's dense output at `t` cycles into it, from the dynamic state given.
pub(crate) type BisectionEval<'a> =
    dyn FnMut(f64, [f64; 2], &mut StepStats) -> Result<Evaluation> + 'a;

/// One accepted step's bisection setting: it starts at `n0` cycles and is `h` long; brackets
/// end at `max(resolution cycles_high, floor)` cycles.
pub(crate) struct Bracket {
    pub n0: f64,
    pub h: f64,
    pub resolution: f64,
    pub floor: f64,
}

impl Bracket {
    /// The transitions inside the step from class `from` at its start (the dynamics from
    /// `start`) to `to` at its end. `eval(t, lo_start, stats)` is one solve of the dense output
    /// at `t` in `[0, h]` from the dynamic state `lo_start` (the lower end's).
    pub(crate) fn locate(
        &self,
        start: [f64; 2],
        from: &str,
        to: &str,
        stats: &mut StepStats,
        eval: &mut BisectionEval<'_>,
    ) -> Result<Vec<Transition>> {
        let (n0, h) = (self.n0, self.h);
        let mut out = Vec::new();
        let (mut lo, mut lo_start, mut cur) = (0.0, start, from.to_string());
        while cur != to {
            if out.len() + 1 >= MAX_TRANSITIONS_PER_STEP {
                out.push(Transition::single(&cur, to, n0 + lo, n0 + h));
                break;
            }
            let (mut hi, mut hi_start, mut next) = (h, None, to.to_string());
            while hi - lo > (self.resolution * (n0 + hi)).max(self.floor) {
                let mid = 0.5 * (lo + hi);
                let e = eval(mid, lo_start, stats)?;
                stats.bisection_evaluations += 1;
                let fin = e.final_state.unwrap_or(lo_start);
                if label(&e) == cur {
                    lo = mid;
                    lo_start = fin;
                } else {
                    hi = mid;
                    hi_start = Some(fin);
                    next = label(&e);
                }
            }
            out.push(Transition::single(&cur, &next, n0 + lo, n0 + hi));
            if hi >= h {
                break;
            }
            lo = hi;
            lo_start = hi_start.unwrap_or(lo_start);
            cur = next;
        }
        Ok(out)
    }
}

/// The run-time check of the fast stiffness at `state` against the exact one at 24 positions:
/// the largest relative error, an error beyond [`FAST_STIFFNESS_RELATIVE_BOUND`].
pub(crate) fn fast_check(lp: &WearLoop, state: &LoopState) -> Result<f64> {
    let worn = lp.worn(state)?;
    let e = lp.check_fast(&worn, 24);
    if e > FAST_STIFFNESS_RELATIVE_BOUND {
        return Err(Error::Numerical(format!(
            "dynamic wear: the fast stiffness differs from the exact one by {e:e} \
             (relative) at {:e} cycles, beyond its bound {FAST_STIFFNESS_RELATIVE_BOUND:e}",
            state.cycles
        )));
    }
    Ok(e)
}

pub(crate) fn is_worn_through(e: &Error) -> bool {
    matches!(e, Error::Numerical(m) if m.contains("worn the"))
}

impl Transition {
    fn single(from: &str, to: &str, lo: f64, hi: f64) -> Transition {
        Transition {
            from: from.into(),
            to: to.into(),
            cycles_low: lo,
            cycles_high: hi,
            multistable: false,
            switches: 1,
        }
    }
}

/// One accepted step's located switches (from [`Bracket::locate`], in order) as the step's one
/// transition: from the class of the accepted profile at its start (the first switch's `from`)
/// to that at its end (the last switch's `to`), bracketed by the first switch's `cycles_low`
/// and the last one's `cycles_high`. The classes the bisection met in between (a midpoint's
/// class, solved from the lower end's dynamic state, on the way through the change) stay in
/// the located list the regime map reads; the transition list is that of the accepted
/// profiles, so its labels are the classes of the steps on either side. `None`: no switch.
pub(crate) fn step_transition(located: &[Transition]) -> Option<Transition> {
    let (first, last) = (located.first()?, located.last()?);
    Some(Transition::single(
        &first.from,
        &last.to,
        first.cycles_low,
        last.cycles_high,
    ))
}

/// Consecutive switches back and forth between the same two classes merged into one band
/// (from the first switch's `from` and `cycles_low` to the last switch's `to` and
/// `cycles_high`).
pub fn merge_bands(raw: Vec<Transition>) -> Vec<Transition> {
    let mut out: Vec<Transition> = Vec::new();
    let mut prev: Option<Transition> = None;
    for t in raw {
        if let Some(p) = prev.as_ref() {
            let last = out
                .last_mut()
                .expect("a previous transition is in the output");
            if t.from == p.to && t.to == p.from {
                last.to = t.to.clone();
                last.cycles_high = t.cycles_high;
                last.multistable = true;
                last.switches += 1;
                prev = Some(t);
                continue;
            }
        }
        out.push(t.clone());
        prev = Some(t);
    }
    out
}

/// The check of a run against the same run at a quarter of its tolerance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ToleranceCheck {
    /// The check run's tolerance (a quarter).
    pub wear_tol: f64,
    /// Its accepted steps.
    pub accepted_steps: usize,
    /// Largest difference of the final dynamic profiles, um.
    pub profile_max_difference_um: f64,
    /// That over the largest depth.
    pub profile_relative_difference: f64,
    /// True when both runs meet the same sequence of classes.
    pub regimes_match: bool,
    /// Largest shift of a transition's onset (`cycles_low`) relative to the check run's
    /// (regimes matching).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub transition_max_relative_shift: Option<f64>,
    /// The check run's transitions.
    pub transitions: Vec<Transition>,
}

/// What the adaptive controller reports beside the blocks.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AdaptiveReport {
    /// `--wear-tol`.
    pub wear_tol: f64,
    /// `--regime-resolution`.
    pub regime_resolution: f64,
    /// The bracket's absolute floor, cycles.
    pub resolution_floor_cycles: f64,
    /// The tolerance's absolute floor `F_m l`, um.
    pub deflection_floor_um: f64,
    /// The dynamic loop's controller counts.
    pub stats: StepStats,
    /// The dynamic loop's located transitions.
    pub transitions: Vec<Transition>,
    /// Accepted steps of the quasi-static and the static-contact loops.
    pub comparison_steps: [usize; 2],
    /// The sum of the accepted local estimates over the final largest depth (an upper
    /// estimate of the global error; see `docs/dynamic_wear.md`).
    pub estimated_relative_error: f64,
    /// The quarter-tolerance check (`--check-convergence`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub check: Option<ToleranceCheck>,
    /// The verdict: with the check, the estimated global error (4/3 of the difference from
    /// the quarter-tolerance run) within 1 % of the largest depth and the same regimes;
    /// without, every step within its tolerance.
    pub converged: bool,
    /// The error the verdict rests on (with the check the estimated global error, else the
    /// largest accepted local error), % of the largest depth.
    pub converged_percent: f64,
    /// The verdict in words ("converged to X %" or why not).
    pub verdict: String,
}

/// The classes met in order (consecutive repeats removed; bands as their ends).
pub(crate) fn sequence(first: &str, ts: &[Transition]) -> Vec<String> {
    let mut v = vec![first.to_string()];
    for t in ts {
        if v.last() != Some(&t.to) {
            v.push(t.to.clone());
        }
    }
    v
}

fn compare(run: &AdaptiveRun, fine: &AdaptiveRun, fine_tol: f64) -> ToleranceCheck {
    let first = |r: &AdaptiveRun| class_label(&r.blocks[0].class, r.blocks[0].period);
    let regimes_match = sequence(&first(run), &run.transitions)
        == sequence(&first(fine), &fine.transitions)
        && run.transitions.len() == fine.transitions.len();
    // The onset (`cycles_low`): of a band its first switch, which a coarser run also meets.
    let shift = regimes_match.then(|| {
        run.transitions
            .iter()
            .zip(&fine.transitions)
            .map(|(a, b)| (a.cycles_low - b.cycles_low).abs() / b.cycles_low.max(f64::MIN_POSITIVE))
            .fold(0.0, f64::max)
    });
    ToleranceCheck {
        wear_tol: fine_tol,
        accepted_steps: fine.stats.accepted,
        profile_max_difference_um: 1e6 * max_diff_m(&run.state, &fine.state),
        profile_relative_difference: relative_difference(&run.state, &fine.state),
        regimes_match,
        transition_max_relative_shift: shift,
        transitions: fine.transitions.clone(),
    }
}

fn verdict(run: &AdaptiveRun, tol: f64, check: Option<&ToleranceCheck>) -> (bool, f64, String) {
    crate::wear::control::verdict(
        run.stats.forced_accepts,
        run.stats.max_error_ratio,
        tol,
        check.map(|c| (c.profile_relative_difference, c.regimes_match)),
        "block",
    )
}

/// `gearwear wear --dynamic` with the adaptive controller: the dynamic loop, the quasi-static
/// and static-contact loops under the same controller and tolerance, and with
/// `check_convergence` the dynamic loop at a quarter of the tolerance.
pub fn run(
    config: &crate::config::Config,
    spec: &super::DynamicWearSpec,
    a: AdaptiveSpec,
    backend: &dyn Backend,
) -> Result<super::DynamicWearResult> {
    let settings = super::block_settings(&spec.settings, spec.series_periods);
    check_params(&spec.params, &settings)?;
    let kw = config.wear.wear_coefficient_m2_per_n;
    let lp = WearLoop::new(config)?;
    let one = |source: ForceSource, a: AdaptiveSpec| {
        run_adaptive(
            &lp,
            spec.cycles,
            source,
            a,
            spec.exact_every,
            &spec.params,
            spec.psi_rad,
            &settings,
            kw,
            backend,
        )
    };
    let dynamic = one(ForceSource::Dynamic, a)?;
    let quasi = one(ForceSource::QuasiStatic, a)?;
    let stat = one(ForceSource::Contact, a)?;
    let check = if spec.check_convergence {
        let fine_spec = AdaptiveSpec {
            wear_tol: 0.25 * a.wear_tol,
            ..a
        };
        let fine = one(ForceSource::Dynamic, fine_spec)?;
        Some(compare(&dynamic, &fine, fine_spec.wear_tol))
    } else {
        None
    };
    let (converged, converged_percent, verdict) = verdict(&dynamic, a.wear_tol, check.as_ref());
    let depth = max_depth_m(&dynamic.state);
    let report = AdaptiveReport {
        wear_tol: a.wear_tol,
        regime_resolution: a.regime_resolution,
        resolution_floor_cycles: RESOLUTION_FLOOR_OF_RUN * spec.cycles,
        deflection_floor_um: 1e6 * dynamic.deflection_floor_m,
        stats: dynamic.stats.clone(),
        transitions: dynamic.transitions.clone(),
        comparison_steps: [quasi.stats.accepted, stat.stats.accepted],
        estimated_relative_error: if depth > 0.0 {
            1e-6 * dynamic.stats.error_sum_um / depth
        } else {
            0.0
        },
        check,
        converged,
        converged_percent,
        verdict,
    };
    Ok(super::DynamicWearResult {
        profiles: super::Profiles {
            quasi_static: lp.profiles(&quasi.state),
            dynamic: lp.profiles(&dynamic.state),
            static_contact: lp.profiles(&stat.state),
        },
        convergence: None,
        wear_coefficient_m2_per_n: kw,
        parameters: super::DynamicParameters::of(
            config,
            &lp,
            spec,
            &settings,
            dynamic.stats.accepted.max(1),
            dynamic
                .fast_stiffness_max_relative_error
                .max(quasi.fast_stiffness_max_relative_error),
        ),
        blocks: dynamic.blocks,
        quasi_static_blocks: quasi.blocks,
        static_contact_blocks: stat.blocks,
        adaptive: Some(report),
    })
}

/// One embedded Euler / Heun step and its estimate.
#[derive(Debug, Clone)]
pub struct EmbeddedStep {
    /// The Euler predictor `D_E`.
    pub euler: LoopState,
    /// The Heun corrector `D_H` (the one the loop keeps).
    pub heun: LoopState,
    /// The local error estimate `|D_H - D_E|` (max norm), m.
    pub estimate_m: f64,
}

/// One embedded step of `h` cycles from `state` (both force evaluations done here, the
/// dynamics from `state.start`): what the loop does per step, for tests of the estimator.
#[allow(clippy::too_many_arguments)]
pub fn embedded_step(
    lp: &WearLoop,
    state: &LoopState,
    source: ForceSource,
    params: &TrajectoryParams,
    psi_rad: f64,
    settings: &IntegrationSettings,
    kw: f64,
    h: f64,
    backend: &dyn Backend,
) -> Result<EmbeddedStep> {
    check_params(params, settings)?;
    let ctx = Ctx {
        lp,
        source,
        params,
        psi_rad,
        settings,
        backend,
        kw,
        cycles: h,
        spec: AdaptiveSpec::default(),
        exact_every: 0,
    };
    let mut stats = StepStats::default();
    let ev = ctx.eval(state, &mut stats)?;
    let start1 = ev.final_state.unwrap_or(state.start);
    let euler = ctx.advance(state, &ev.shares, h, start1);
    let ev2 = ctx.eval(&euler, &mut stats)?;
    let mean: Vec<f64> = ev
        .shares
        .iter()
        .zip(&ev2.shares)
        .map(|(a, b)| 0.5 * (a + b))
        .collect();
    let heun = ctx.advance(state, &mean, h, ev2.final_state.unwrap_or(start1));
    Ok(EmbeddedStep {
        estimate_m: max_diff_m(&heun, &euler),
        euler,
        heun,
    })
}
