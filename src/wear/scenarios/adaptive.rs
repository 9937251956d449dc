//! Scenario ensembles with the adaptive block length ([`crate::wear::dynamic::adaptive`]) in
//! lockstep: every round is one ensemble solve of one force evaluation for each scenario
//! still running, but every scenario has its own step, error estimate, controller and
//! transition location, so a fast-wearing scenario does not set the step of a slow one.
//!
//! **The machine.** Each scenario runs the single-pair controller's loop as a state machine
//! ([`Machine`]) that asks for one evaluation per round: the unworn profile (`First`), the
//! Euler predictor of its current step (`Predict`; a rejection asks again with a shorter
//! step), the accepted Heun profile (`Accept`, the next step's `k1`), and the midpoints of a
//! transition's bisection (`Locate`). The arithmetic is the single-pair loop's, in the same
//! order, so a one-scenario ensemble on the CPU backend reproduces
//! [`crate::wear::dynamic::adaptive::run_adaptive`] bit for bit (tests/suite/adaptive_scenarios.rs).
//!
//! **Files.** After every round the profiles accepted in it (`{scenario, report}` in scenario
//! order) are written once to `blocks/bNNNNN.json` (`N` the round), then the machines to
//! `checkpoint.json` (format [`ADAPTIVE_CHECKPOINT_FORMAT`]), sealed with SHA-256 as the
//! uniform run's ([`super::files`]). A scenario's `r`-th evaluation is in
//! round `r` whatever else runs, so a shard's round files are the unsharded run's rows of its
//! scenarios, and a merge concatenates them per round.
//!
//! **The grid.** The probabilities are reported at [`grid`]'s cycles: 0, then 20 points per
//! decade from 10^-3 of the run to its end. At grid cycles `c` a scenario has the flags of its
//! last accepted profile at or before `c` (the profile the dynamics of the step containing `c`
//! was solved at) and its class, unless a transition located inside that step ends at or
//! before `c` (then the class that transition leads to); its depths, STE and stiffness
//! reduction are linear in cycles between the accepted profiles around `c`.

use super::{
    backend_family, block_path, check_shard, clear_blocks, same_dir, statistics, write_compact,
    BlockStatistics, Scenario, ScenarioSpec, BLOCKS, CHECKPOINT, TRANSITIONS_CSV, WORN_THROUGH,
};
use crate::backend::Backend;
use crate::config::Config;
use crate::dynamics::{EnsembleProblem, IntegrationSettings, ModelKind, TrajectoryParams};
use crate::ensemble::shard::Shard;
use crate::error::{Error, Result};
use crate::io::csv::{Cell, CsvTable};
use crate::wear::control::{error_ratio, first_step_cycles, step_factor, SHRINK_LIMIT};
use crate::wear::dynamic::adaptive::{
    deflection_floor_m, max_depth_m, max_diff_m, merge_bands, step_transition, AdaptiveSpec,
    StepStats, Transition, MIN_STEP_OF_RUN, RESOLUTION_FLOOR_OF_RUN,
};
use crate::wear::dynamic::{
    block_settings, class_label, BlockReport, ForceSource, LoopState, WearLoop, WearTerms,
    MAX_BLOCKS,
};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// Format tag of the adaptive run's checkpoint (and of its round files).
pub const ADAPTIVE_CHECKPOINT_FORMAT: &str = super::files::ADAPTIVE_FORMAT;

/// The checkpoint's largest share of a run's time: it is rewritten after a round once the
/// rounds since the last write took `1 / CHECKPOINT_SHARE` times that write (every round
/// while it is small; its size is every scenario's state, tens of MB for a thousand), and
/// always after the last round and a stop. A killed run resumes from the last one written:
/// the rounds after it are rerun and rewrite their round files byte for byte.
const CHECKPOINT_SHARE: f64 = 0.05;

/// Most located transitions inside one step (the single-pair loop's bound).
const MAX_TRANSITIONS_PER_STEP: usize = 6;

/// Decades of the grid below the run's end.
pub const GRID_DECADES: u32 = 3;
/// Grid points per decade.
pub const GRID_PER_DECADE: u32 = 20;

/// What an adaptive scenario ensemble runs: the uniform run's specification without the
/// blocks, and the controller's settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveScenarioSpec {
    /// Scenarios.
    pub scenarios: usize,
    /// Seed of the random streams.
    pub seed: u64,
    /// Sampled inputs.
    pub samples: Vec<crate::ensemble::sample::Sample>,
    /// Cycles of the run.
    pub cycles: f64,
    /// The base trajectory parameters (those not sampled).
    pub params: TrajectoryParams,
    /// Excitation phase, rad.
    pub psi_rad: f64,
    /// Integration settings of each evaluation (the recording set by [`block_settings`]).
    pub settings: IntegrationSettings,
    /// Recorded periods the forces are averaged over.
    pub series_periods: u32,
    /// The dynamic-factor threshold of the exceedance probability.
    pub dynamic_factor_threshold: f64,
    /// `--wear-tol`.
    pub wear_tol: f64,
    /// `--regime-resolution`.
    pub regime_resolution: f64,
}

impl AdaptiveScenarioSpec {
    /// The adaptive form of `base` (its blocks unused) with the controller `a` (checked).
    pub fn of(base: &ScenarioSpec, a: AdaptiveSpec) -> Result<AdaptiveScenarioSpec> {
        AdaptiveSpec::new(a.wear_tol, a.regime_resolution)?;
        Ok(AdaptiveScenarioSpec {
            scenarios: base.scenarios,
            seed: base.seed,
            samples: base.samples.clone(),
            cycles: base.cycles,
            params: base.params,
            psi_rad: base.psi_rad,
            settings: base.settings.clone(),
            series_periods: base.series_periods,
            dynamic_factor_threshold: base.dynamic_factor_threshold,
            wear_tol: a.wear_tol,
            regime_resolution: a.regime_resolution,
        })
    }

    /// The uniform specification with one block (for its checks and its scenario draws).
    pub fn base(&self) -> ScenarioSpec {
        ScenarioSpec {
            scenarios: self.scenarios,
            seed: self.seed,
            samples: self.samples.clone(),
            cycles: self.cycles,
            blocks: 1,
            params: self.params,
            psi_rad: self.psi_rad,
            settings: self.settings.clone(),
            series_periods: self.series_periods,
            dynamic_factor_threshold: self.dynamic_factor_threshold,
        }
    }

    /// Check the specification (names the flags).
    pub fn validate(&self, lp: &WearLoop) -> Result<()> {
        AdaptiveSpec::new(self.wear_tol, self.regime_resolution)?;
        self.base().validate(lp)
    }
}

/// One force evaluation as a machine keeps it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Eval {
    /// Load share at every wear node.
    pub shares: Vec<f64>,
    /// The figures of the profile.
    pub report: BlockReport,
    /// The dynamic state the solve ended in.
    pub final_state: [f64; 2],
}

/// What a machine waits for.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Phase {
    /// The evaluation of the unworn profile.
    First,
    /// The evaluation of the Euler predictor of the step `h`.
    Predict,
    /// The evaluation of the accepted Heun profile (`k2`, the predictor's shares; `start2`
    /// its final state).
    Accept {
        /// The predictor's shares.
        k2: Vec<f64>,
        /// The predictor solve's final state.
        start2: [f64; 2],
        /// Error over tolerance.
        ratio: f64,
        /// Local error estimate, m.
        err_m: f64,
        /// The controller's factor for the next step.
        factor: f64,
    },
    /// A bisection midpoint of a transition inside the accepted step.
    Locate(Box<Locating>),
    /// Finished (or worn through).
    Done,
}

/// The state of a transition's bisection (the single-pair `locate`'s variables).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Locating {
    /// The predictor's shares.
    pub k2: Vec<f64>,
    /// The predictor solve's final state.
    pub start2: [f64; 2],
    /// Error over tolerance.
    pub ratio: f64,
    /// Local error estimate, m.
    pub err_m: f64,
    /// The controller's factor.
    pub factor: f64,
    /// The accepted profile's evaluation.
    pub next_eval: Eval,
    /// Bracket ends within the step, cycles from its start.
    pub lo: f64,
    /// Upper end.
    pub hi: f64,
    /// Dynamic state at the lower end.
    pub lo_start: [f64; 2],
    /// Dynamic state at the upper end (once a midpoint was there).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub hi_start: Option<[f64; 2]>,
    /// Class at the lower end.
    pub cur: String,
    /// Class at the upper end.
    pub next: String,
    /// Class at the step's end.
    pub to: String,
    /// Transitions found in this step.
    pub found: Vec<Transition>,
}

/// One scenario's adaptive loop as a state machine (see the module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Machine {
    /// The last accepted state.
    pub state: LoopState,
    /// Its evaluation (`k1` of the current step; `None` before the first and once done).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub eval: Option<Eval>,
    /// The current step, cycles.
    pub h: f64,
    /// What it waits for.
    pub phase: Phase,
    /// Transitions located so far (bands not merged).
    pub raw: Vec<Transition>,
    /// The controller's counts (the step range `[0, 0]` before the first accepted step).
    pub stats: StepStats,
}

/// What every machine of a run shares, with one scenario's wear terms (the loop's, or its
/// own with sampled lubrication or speed: [`super::ScenarioTerms`]).
#[derive(Clone, Copy)]
struct Ctx<'a> {
    lp: &'a WearLoop,
    cycles: f64,
    spec: AdaptiveSpec,
    terms: WearTerms<'a>,
}

fn label(r: &BlockReport) -> String {
    class_label(&r.class, r.period)
}

fn mean(a: &[f64], b: &[f64]) -> Vec<f64> {
    a.iter().zip(b).map(|(x, y)| 0.5 * (x + y)).collect()
}

/// The record of a scenario that stops worn through at `cycles`.
fn worn_record(cycles: f64, state: &LoopState) -> BlockReport {
    BlockReport {
        cycles,
        ste_peak_to_peak_um: 0.0,
        stiffness_reduction_percent: 0.0,
        class: WORN_THROUGH.into(),
        period: None,
        lyapunov_per_period: None,
        dynamic_factor: 0.0,
        contact_loss_fraction: 0.0,
        back_contact_fraction: 0.0,
        max_wear_depth_um: 1e6 * max_depth_m(state),
    }
}

impl Ctx<'_> {
    /// `state` advanced by `h` cycles with `shares`, the dynamic start `start` (the
    /// single-pair `advance`, with the scenario's wear coefficient and force scale).
    fn advance(
        &self,
        sc: &Scenario,
        state: &LoopState,
        shares: &[f64],
        h: f64,
        start: [f64; 2],
    ) -> LoopState {
        let mut s = state.clone();
        s.start = start;
        self.lp.apply_with(
            &mut s,
            shares,
            sc.wear_coefficient_m2_per_n,
            h,
            sc.force_scale,
            self.terms,
        );
        s
    }

    /// The Heun step's dense output at `t` (the single-pair `dense`).
    #[allow(clippy::too_many_arguments)]
    fn dense(
        &self,
        sc: &Scenario,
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
        self.advance(sc, state, &shares, t, start)
    }

    fn h_min(&self) -> f64 {
        MIN_STEP_OF_RUN * self.cycles
    }
}

impl Machine {
    /// A machine at the unworn profile of scenario `sc`.
    pub fn new(lp: &WearLoop, sc: &Scenario) -> Machine {
        Machine {
            state: lp.start([sc.params.x0, sc.params.v0]),
            eval: None,
            h: 0.0,
            phase: Phase::First,
            raw: Vec::new(),
            stats: StepStats::default(),
        }
    }

    /// Whether it has finished.
    pub fn done(&self) -> bool {
        self.phase == Phase::Done
    }

    fn k1(&self) -> &Eval {
        self.eval
            .as_ref()
            .expect("k1 is evaluated after the first round")
    }

    /// The state whose evaluation it waits for (`None` when done).
    fn request(&self, ctx: &Ctx, sc: &Scenario) -> Option<LoopState> {
        match &self.phase {
            Phase::First => Some(self.state.clone()),
            Phase::Predict => {
                let k1 = self.k1();
                Some(ctx.advance(sc, &self.state, &k1.shares, self.h, k1.final_state))
            }
            Phase::Accept { k2, start2, .. } => {
                let m = mean(&self.k1().shares, k2);
                Some(ctx.advance(sc, &self.state, &m, self.h, *start2))
            }
            Phase::Locate(l) => {
                let mid = 0.5 * (l.lo + l.hi);
                let k = [self.k1().shares.as_slice(), l.k2.as_slice()];
                Some(ctx.dense(sc, &self.state, k, self.h, mid, l.lo_start))
            }
            Phase::Done => None,
        }
    }

    /// Take the evaluation of the requested state (`None`: worn through there); returns the
    /// profiles accepted by it (the last one at the run's end lands on its cycles).
    fn take(&mut self, ctx: &Ctx, sc: &Scenario, got: Option<Eval>) -> Result<Vec<BlockReport>> {
        let mut out = Vec::new();
        let phase = std::mem::replace(&mut self.phase, Phase::Done);
        match phase {
            Phase::First => {
                let Some(ev) = got else {
                    self.state.worn_through_at = Some(self.state.cycles);
                    out.push(worn_record(self.state.cycles, &self.state));
                    return Ok(out);
                };
                out.push(ev.report.clone());
                self.h = self.first_step(ctx, sc, &ev);
                self.eval = Some(ev);
                self.prepare(ctx, &mut out);
            }
            Phase::Predict => self.predicted(ctx, sc, got, &mut out),
            Phase::Accept {
                k2,
                start2,
                ratio,
                err_m,
                factor,
            } => {
                let yh = {
                    let m = mean(&self.k1().shares, &k2);
                    ctx.advance(sc, &self.state, &m, self.h, start2)
                };
                let Some(next) = got else {
                    self.state.worn_through_at = Some(yh.cycles);
                    out.push(worn_record(yh.cycles, &yh));
                    return Ok(out);
                };
                let (from, to) = (label(&self.k1().report), label(&next.report));
                let l = Locating {
                    k2,
                    start2,
                    ratio,
                    err_m,
                    factor,
                    next_eval: next,
                    lo: 0.0,
                    hi: self.h,
                    lo_start: self.k1().final_state,
                    hi_start: None,
                    cur: from.clone(),
                    next: to.clone(),
                    to,
                    found: Vec::new(),
                };
                if from == l.to {
                    self.finish_step(ctx, sc, l, &mut out)?;
                } else {
                    self.outer(ctx, sc, l, &mut out)?;
                }
            }
            Phase::Locate(mut l) => {
                let ev = got.ok_or_else(|| {
                    Error::Numerical(format!(
                        "adaptive wear scenarios: a tooth wears through inside an accepted step \
                         (at {:e} cycles)",
                        self.state.cycles
                    ))
                })?;
                self.stats.bisection_evaluations += 1;
                let mid = 0.5 * (l.lo + l.hi);
                if label(&ev.report) == l.cur {
                    l.lo = mid;
                    l.lo_start = ev.final_state;
                } else {
                    l.hi = mid;
                    l.hi_start = Some(ev.final_state);
                    l.next = label(&ev.report);
                }
                self.inner(ctx, sc, *l, &mut out)?;
            }
            Phase::Done => {}
        }
        Ok(out)
    }

    /// The predictor's evaluation: accept (then evaluate the Heun profile) or reject.
    fn predicted(
        &mut self,
        ctx: &Ctx,
        sc: &Scenario,
        got: Option<Eval>,
        out: &mut Vec<BlockReport>,
    ) {
        let h_min = ctx.h_min();
        let Some(ev2) = got else {
            if self.h > h_min {
                self.stats.rejected += 1;
                self.h *= SHRINK_LIMIT;
                self.prepare(ctx, out);
            } else {
                self.state.worn_through_at = Some(self.state.cycles);
                out.push(worn_record(self.state.cycles, &self.state));
            }
            return;
        };
        let k1 = self.k1();
        let ye = ctx.advance(sc, &self.state, &k1.shares, self.h, k1.final_state);
        let m = mean(&k1.shares, &ev2.shares);
        let yh = ctx.advance(sc, &self.state, &m, self.h, ev2.final_state);
        let err = max_diff_m(&yh, &ye);
        let delta = deflection_floor_m(ctx.lp, ForceSource::Dynamic, &sc.params);
        let ratio = error_ratio(err, max_depth_m(&yh), delta, ctx.spec.wear_tol);
        let factor = step_factor(ratio);
        if ratio > 1.0 && self.h > h_min {
            self.stats.rejected += 1;
            self.h = (self.h * factor).max(h_min);
            self.prepare(ctx, out);
            return;
        }
        if ratio > 1.0 {
            self.stats.forced_accepts += 1;
        }
        self.phase = Phase::Accept {
            k2: ev2.shares,
            start2: ev2.final_state,
            ratio,
            err_m: err,
            factor,
        };
    }

    /// The single-pair `locate`'s outer loop from `(l.lo, l.cur)`.
    fn outer(
        &mut self,
        ctx: &Ctx,
        sc: &Scenario,
        mut l: Locating,
        out: &mut Vec<BlockReport>,
    ) -> Result<()> {
        let n0 = self.state.cycles;
        if l.cur == l.to {
            return self.finish_step(ctx, sc, l, out);
        }
        if l.found.len() + 1 >= MAX_TRANSITIONS_PER_STEP {
            l.found.push(single(&l.cur, &l.to, n0 + l.lo, n0 + self.h));
            return self.finish_step(ctx, sc, l, out);
        }
        l.hi = self.h;
        l.hi_start = None;
        l.next = l.to.clone();
        self.inner(ctx, sc, l, out)
    }

    /// The single-pair `locate`'s inner loop: ask for the next midpoint or close the bracket.
    fn inner(
        &mut self,
        ctx: &Ctx,
        sc: &Scenario,
        mut l: Locating,
        out: &mut Vec<BlockReport>,
    ) -> Result<()> {
        let n0 = self.state.cycles;
        let floor = RESOLUTION_FLOOR_OF_RUN * ctx.cycles;
        if l.hi - l.lo > (ctx.spec.regime_resolution * (n0 + l.hi)).max(floor) {
            self.phase = Phase::Locate(Box::new(l));
            return Ok(());
        }
        l.found.push(single(&l.cur, &l.next, n0 + l.lo, n0 + l.hi));
        if l.hi >= self.h {
            return self.finish_step(ctx, sc, l, out);
        }
        l.lo = l.hi;
        l.lo_start = l.hi_start.unwrap_or(l.lo_start);
        l.cur = l.next.clone();
        self.outer(ctx, sc, l, out)
    }

    /// The accepted step's bookkeeping (the single-pair loop's end of a step): the Heun
    /// profile becomes the state, its evaluation `k1`, the step the controller's.
    fn finish_step(
        &mut self,
        ctx: &Ctx,
        sc: &Scenario,
        l: Locating,
        out: &mut Vec<BlockReport>,
    ) -> Result<()> {
        let h = self.h;
        let yh = {
            let m = mean(&self.k1().shares, &l.k2);
            ctx.advance(sc, &self.state, &m, h, l.start2)
        };
        self.raw.extend(l.found);
        let st = &mut self.stats;
        if st.accepted == 0 {
            st.step_cycles_range = [h, h];
        }
        st.accept(h, l.err_m, l.ratio);
        if st.accepted > MAX_BLOCKS {
            return Err(Error::Numerical(format!(
                "adaptive wear scenarios: more than {MAX_BLOCKS} accepted steps at --wear-tol {} \
                 (at {:e} of {:e} cycles); raise --wear-tol",
                ctx.spec.wear_tol, yh.cycles, ctx.cycles
            )));
        }
        self.state = yh;
        out.push(l.next_eval.report.clone());
        self.eval = Some(l.next_eval);
        self.h = (h * l.factor).max(ctx.h_min());
        self.prepare(ctx, out);
        Ok(())
    }

    /// The next step (`h` cut to the cycles left) or the run's end.
    fn prepare(&mut self, ctx: &Ctx, out: &mut [BlockReport]) {
        if self.state.cycles < ctx.cycles * (1.0 - 1e-12) {
            let remaining = ctx.cycles - self.state.cycles;
            if self.h >= remaining * (1.0 - 1e-9) {
                self.h = remaining;
            }
            self.phase = Phase::Predict;
            return;
        }
        self.state.cycles = ctx.cycles;
        if let Some(last) = out.last_mut() {
            last.cycles = ctx.cycles;
        }
        self.state.start = self.k1().final_state;
        // A finished machine keeps its state only: the checkpoint, rewritten every round,
        // shrinks as scenarios finish (the tail of rounds runs few of them).
        self.eval = None;
        self.phase = Phase::Done;
    }

    /// The first step: `FIRST_STEP_DEFLECTION_FRACTION delta` of depth at the unworn rate, or
    /// the spec's.
    fn first_step(&self, ctx: &Ctx, sc: &Scenario, ev: &Eval) -> f64 {
        let n = ctx.cycles;
        if let Some(h) = ctx.spec.first_step_cycles {
            return h.clamp(MIN_STEP_OF_RUN * n, n);
        }
        let one = ctx.advance(sc, &self.state, &ev.shares, 1.0, self.state.start);
        let delta = deflection_floor_m(ctx.lp, ForceSource::Dynamic, &sc.params);
        first_step_cycles(max_depth_m(&one), delta, n)
    }
}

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

/// The evaluations of one round: every request `(scenario slot, state)` in one ensemble
/// solve, each trajectory from its state's dynamic start (`None`: worn through there).
fn evaluate_round(
    lp: &WearLoop,
    spec: &AdaptiveScenarioSpec,
    settings: &IntegrationSettings,
    scen: &[Scenario],
    reqs: &[(usize, LoopState)],
    backend: &dyn Backend,
) -> Result<Vec<Option<Eval>>> {
    let force_n = lp.pair().normal_force_n;
    let states: Vec<&LoopState> = reqs.iter().map(|(_, s)| s).collect();
    let prepared: Vec<_> = lp
        .worn_many(&states)
        .into_par_iter()
        .map(|worn| {
            let worn = match worn {
                Ok(w) => w,
                Err(Error::Numerical(_)) => return Ok(None),
                Err(e) => return Err(e),
            };
            let table = lp.table(&worn, settings.steps_per_period)?;
            let ste = lp.contact(&worn, force_n)?.ste_peak_to_peak_m();
            Ok(Some((lp.reduction_percent(&worn), table, ste)))
        })
        .collect::<Result<_>>()?;
    let active: Vec<usize> = (0..reqs.len()).filter(|&j| prepared[j].is_some()).collect();
    let mut slot = vec![usize::MAX; reqs.len()];
    for (k, &j) in active.iter().enumerate() {
        slot[j] = k;
    }
    let figures: Vec<Option<(f64, f64)>> = prepared
        .iter()
        .map(|p| p.as_ref().map(|p| (p.0, p.2)))
        .collect();
    let tables: Vec<_> = prepared.into_iter().flatten().map(|p| p.1).collect();
    let trajectories = active
        .iter()
        .enumerate()
        .map(|(k, &j)| {
            let (i, s) = &reqs[j];
            TrajectoryParams {
                x0: s.start[0],
                v0: s.start[1],
                stiffness_index: k as u32,
                ..scen[*i].params
            }
        })
        .collect();
    let problem = EnsembleProblem {
        model: ModelKind::Pairwise,
        settings: settings.clone(),
        psi_rad: spec.psi_rad,
        tables,
        trajectories,
        initial_states: None,
    };
    let sol = if active.is_empty() {
        None
    } else {
        problem.validate()?;
        Some(backend.solve(&problem, &|_| {})?)
    };
    reqs.par_iter()
        .enumerate()
        .map(|(j, (i, s))| {
            let (Some((reduction, ste)), Some(sol)) = (figures[j], sol.as_ref()) else {
                return Ok(None);
            };
            let f = lp.forces(&problem, sol, slot[j])?;
            let report = BlockReport {
                cycles: s.cycles,
                ste_peak_to_peak_um: 1e6 * ste,
                stiffness_reduction_percent: reduction,
                class: f
                    .class
                    .map_or(crate::wear::dynamic::QUASI_STATIC.into(), |c| c.to_string()),
                period: f.period,
                lyapunov_per_period: f.lyapunov_per_period,
                dynamic_factor: f.dynamic_factor,
                contact_loss_fraction: f.contact_loss_fraction,
                back_contact_fraction: f.back_contact_fraction,
                max_wear_depth_um: 1e6 * max_depth_m(s),
            };
            Ok(Some(Eval {
                shares: lp.dynamic_shares(&f, scen[*i].params.load),
                report,
                final_state: f.final_state,
            }))
        })
        .collect()
}

/// The adaptive ensemble's state after a number of rounds (what its checkpoint holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AdaptiveEnsembleState {
    /// Format tag ([`ADAPTIVE_CHECKPOINT_FORMAT`]).
    pub format: String,
    /// The specification.
    pub spec: AdaptiveScenarioSpec,
    /// [`super::identity`] of the configuration, backend family and gearwear version.
    pub identity: String,
    /// The shard it covers (absent: the whole run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// The sampled inputs of its scenarios (in id order).
    pub scenarios: Vec<Scenario>,
    /// Rounds finished (their accepted profiles in [`BLOCKS`]`/bNNNNN.json`).
    pub rounds_done: usize,
    /// Scenarios finished, of `scenarios_total`.
    pub scenarios_done: usize,
    /// The shard's scenarios.
    pub scenarios_total: usize,
    /// Each scenario's machine.
    pub machines: Vec<Machine>,
    /// `records[j]`: scenario `j`'s accepted profiles (from the round files; not in the
    /// checkpoint).
    #[serde(skip)]
    pub records: Vec<Vec<BlockReport>>,
    /// SHA-256 of each round's file.
    pub block_sha256: Vec<String>,
    /// SHA-256 of this state's JSON without this field.
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub sha256: String,
}

/// One accepted profile in a round file.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct RoundRecord {
    scenario: u64,
    report: BlockReport,
}

#[derive(Serialize, Deserialize)]
struct RoundFile {
    format: String,
    identity: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shard: Option<Shard>,
    block: usize,
    records: Vec<RoundRecord>,
}

impl AdaptiveEnsembleState {
    fn first_id(&self) -> u64 {
        self.shard
            .map_or(0, |s| s.range(self.spec.scenarios as u64).start)
    }

    fn finished(&self) -> bool {
        self.scenarios_done == self.scenarios_total
    }
}

/// Per scenario in the summary: the controller's counts and the located transitions.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ScenarioSteps {
    /// Scenario id.
    pub scenario: u64,
    /// The controller's counts.
    pub stats: StepStats,
    /// Located transitions (bands merged).
    pub transitions: Vec<Transition>,
    /// Where a tooth wore through, cycles.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub worn_through_at: Option<f64>,
}

/// The result of an adaptive scenario ensemble.
#[derive(Debug, Clone, Serialize)]
pub struct AdaptiveScenarioResult {
    /// The statistics at the grid's cycles ([`grid`]).
    pub blocks: Vec<BlockStatistics>,
    /// How the grid's values come from the accepted steps.
    pub interpolation: String,
    /// The specification.
    pub spec: AdaptiveScenarioSpec,
    /// The shard (absent: the whole run, also a merged one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// Rounds (ensemble solves) of the run.
    pub rounds: usize,
    /// Rounds taken from a checkpoint.
    pub resumed_rounds: usize,
    /// Per scenario.
    pub scenarios: Vec<ScenarioSteps>,
}

/// The interpolation rule in words (in the summary).
pub const INTERPOLATION: &str = "flags (contact loss, dynamic factor) of the last accepted \
profile at or before the grid cycles, its class unless a transition located inside the step \
ends at or before them (then that transition's class); depths, STE and stiffness reduction \
linear in cycles between the accepted profiles";

/// The common cycle grid of a run of `cycles`: 0, then `GRID_PER_DECADE` points per decade from
/// `10^-GRID_DECADES cycles` to `cycles` (the last exact).
pub fn grid(cycles: f64) -> Vec<f64> {
    let n = GRID_DECADES * GRID_PER_DECADE;
    let mut g = vec![0.0];
    for j in 0..n {
        let e = -(GRID_DECADES as f64) + j as f64 / GRID_PER_DECADE as f64;
        g.push(cycles * 10f64.powf(e));
    }
    g.push(cycles);
    g
}

/// Scenario `r`'s record at grid cycles `c` (see the module documentation); `r` holds its
/// accepted profiles in ascending cycles, the first at 0, and `located` its transitions in
/// order (unmerged): inside a step, the class is the `to` of the last transition located
/// there whose bracket ends at or before `c` (a regime shorter than a step is seen).
pub fn at_cycles(r: &[BlockReport], located: &[Transition], c: f64) -> BlockReport {
    let i = r.partition_point(|b| b.cycles <= c).max(1) - 1;
    let mut out = r[i].clone();
    out.cycles = c;
    if out.class == WORN_THROUGH {
        return out;
    }
    if let Some(t) = located
        .iter()
        .rev()
        .find(|t| t.cycles_high > r[i].cycles && t.cycles_high <= c)
    {
        let (class, period) = match t.to.strip_prefix("periodic-").map(str::parse::<u32>) {
            Some(Ok(n)) => ("periodic".to_string(), Some(n)),
            _ => (t.to.clone(), None),
        };
        out.class = class;
        out.period = period;
    }
    if let Some(b) = r
        .get(i + 1)
        .filter(|b| b.class != WORN_THROUGH && b.cycles > r[i].cycles)
    {
        let t = ((c - r[i].cycles) / (b.cycles - r[i].cycles)).clamp(0.0, 1.0);
        let lin = |x: f64, y: f64| x + t * (y - x);
        out.max_wear_depth_um = lin(r[i].max_wear_depth_um, b.max_wear_depth_um);
        out.ste_peak_to_peak_um = lin(r[i].ste_peak_to_peak_um, b.ste_peak_to_peak_um);
        out.stiffness_reduction_percent = lin(
            r[i].stiffness_reduction_percent,
            b.stiffness_reduction_percent,
        );
    }
    out
}

/// Run (or resume from `dir/checkpoint.json`) shard `shard` of an adaptive scenario ensemble,
/// writing a round file per round, the checkpoint after rounds as `CHECKPOINT_SHARE` says
/// and, at the end, `trajectories.csv` (one row per scenario and accepted profile),
/// `transitions.csv` and `summary.json`.
/// `stop_after` ends the run after that many rounds of this call (tests), returning `None`.
pub fn run_shard(
    config: &Config,
    spec: &AdaptiveScenarioSpec,
    shard: Shard,
    backend: &dyn Backend,
    dir: &Path,
    stop_after: Option<usize>,
) -> Result<Option<AdaptiveScenarioResult>> {
    let lp = WearLoop::new(config)?;
    spec.validate(&lp)?;
    let base = spec.base();
    check_shard(&base, shard)?;
    let settings = block_settings(&spec.settings, spec.series_periods);
    let ids = shard.range(spec.scenarios as u64);
    let scen: Vec<Scenario> = ids
        .clone()
        .map(|i| base.scenario(config, i as usize))
        .collect::<Result<_>>()?;
    for s in &scen {
        s.params.validate(1)?;
    }
    let terms = super::scenario_terms(config, &lp, &scen)?;
    let ident = super::identity(config, backend_family(backend))?;
    let tag = (!shard.is_whole()).then_some(shard);
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let ck = dir.join(CHECKPOINT);
    let mut st = match read_state(dir)? {
        Some(s) => {
            if s.spec != *spec || s.identity != ident {
                return Err(Error::Inconsistent(format!(
                    "{} belongs to another run (a different specification, configuration or \
                     backend family); use another --out",
                    ck.display()
                )));
            }
            if s.shard != tag {
                return Err(Error::Inconsistent(format!(
                    "{} holds shard {} but this run is shard {shard}; use that shard's --out",
                    ck.display(),
                    s.shard.unwrap_or(Shard::WHOLE),
                )));
            }
            if s.scenarios != scen || s.machines.len() != scen.len() {
                return Err(Error::Inconsistent(format!(
                    "{}: its scenarios do not match the specification's; use another --out",
                    ck.display()
                )));
            }
            // A kill mid-write leaves a temporary: gone before the run goes on.
            use crate::io::outdir::{is_temp, remove_matching};
            remove_matching(dir, &is_temp)?;
            remove_matching(&dir.join(BLOCKS), &is_temp)?;
            s
        }
        None => {
            clear_blocks(dir)?;
            AdaptiveEnsembleState {
                format: ADAPTIVE_CHECKPOINT_FORMAT.into(),
                spec: spec.clone(),
                identity: ident,
                shard: tag,
                scenarios: scen.clone(),
                rounds_done: 0,
                scenarios_done: 0,
                scenarios_total: scen.len(),
                machines: scen.iter().map(|s| Machine::new(&lp, s)).collect(),
                records: vec![Vec::new(); scen.len()],
                block_sha256: Vec::new(),
                sha256: String::new(),
            }
        }
    };
    let ctx = Ctx {
        lp: &lp,
        cycles: spec.cycles,
        spec: AdaptiveSpec {
            wear_tol: spec.wear_tol,
            regime_resolution: spec.regime_resolution,
            first_step_cycles: None,
        },
        terms: lp.terms(),
    };
    // Scenario `j`'s context: its own wear terms where it has them.
    let ctx_of = |j: usize| Ctx {
        terms: terms[j]
            .as_ref()
            .map_or(lp.terms(), super::ScenarioTerms::terms),
        ..ctx
    };
    let resumed = st.rounds_done;
    let first = st.first_id();
    let mut done_here = 0;
    // When the last checkpoint was written and how long that took, s.
    let mut last_write: Option<(Instant, f64)> = None;
    while !st.finished() {
        if stop_after.is_some_and(|n| done_here >= n) {
            return Ok(None);
        }
        let reqs: Vec<(usize, LoopState)> = st
            .machines
            .iter()
            .enumerate()
            .filter_map(|(j, m)| m.request(&ctx_of(j), &scen[j]).map(|s| (j, s)))
            .collect();
        let evals = evaluate_round(&lp, spec, &settings, &scen, &reqs, backend)?;
        let mut round = Vec::new();
        for ((j, _), got) in reqs.iter().zip(evals) {
            let m = &mut st.machines[*j];
            m.stats.evaluations += 1;
            let accepted = m.take(&ctx_of(*j), &scen[*j], got)?;
            round.extend(accepted.iter().map(|r| RoundRecord {
                scenario: first + *j as u64,
                report: r.clone(),
            }));
            st.records[*j].extend(accepted);
        }
        st.scenarios_done = st.machines.iter().filter(|m| m.done()).count();
        let r = st.rounds_done;
        let sha = save_round(dir, &st, r, round)?;
        st.block_sha256.truncate(r);
        st.block_sha256.push(sha);
        st.rounds_done += 1;
        done_here += 1;
        let due = st.finished()
            || stop_after.is_some_and(|n| done_here >= n)
            || last_write.map_or(true, |(at, took): (Instant, f64)| {
                at.elapsed().as_secs_f64() * CHECKPOINT_SHARE >= took
            });
        if due {
            let t0 = Instant::now();
            write_state(&ck, &mut st)?;
            last_write = Some((Instant::now(), t0.elapsed().as_secs_f64()));
        }
    }
    finish(dir, &st, resumed).map(Some)
}

fn save_round(
    dir: &Path,
    st: &AdaptiveEnsembleState,
    r: usize,
    records: Vec<RoundRecord>,
) -> Result<String> {
    let blocks = dir.join(BLOCKS);
    std::fs::create_dir_all(&blocks).map_err(|e| Error::io(&blocks, e))?;
    write_compact(
        &block_path(dir, r),
        &RoundFile {
            format: ADAPTIVE_CHECKPOINT_FORMAT.into(),
            identity: st.identity.clone(),
            shard: st.shard,
            block: r,
            records,
        },
    )
}

/// The state's JSON without its seal (struct order, serialised once: the checkpoint of a
/// large ensemble is rewritten every round) and the seal, its SHA-256. No `null` is written
/// (a non-finite number would be one).
fn sealed_bytes(st: &AdaptiveEnsembleState) -> Result<(Vec<u8>, String)> {
    debug_assert!(st.sha256.is_empty());
    let bytes = serde_json::to_vec(st).map_err(|e| Error::Numerical(e.to_string()))?;
    if bytes.windows(4).any(|w| w == b"null") {
        return Err(Error::Numerical(
            "refusing to write an adaptive scenario checkpoint with a null (a non-finite number)"
                .into(),
        ));
    }
    let sha = crate::ensemble::checkpoint::sha256_hex(&bytes);
    Ok((bytes, sha))
}

/// Write the checkpoint: the unsealed JSON with the seal appended as its last field.
fn write_state(path: &Path, st: &mut AdaptiveEnsembleState) -> Result<()> {
    st.sha256.clear();
    let (mut bytes, sha) = sealed_bytes(st)?;
    bytes.pop();
    bytes.extend_from_slice(format!(",\"sha256\":\"{sha}\"}}").as_bytes());
    crate::io::atomic::write_atomic(path, &bytes)?;
    st.sha256 = sha;
    Ok(())
}

/// Whether `dir` holds an adaptive scenario run's checkpoint.
pub fn is_adaptive_output(dir: &Path) -> bool {
    #[derive(Deserialize)]
    struct Head {
        format: String,
    }
    std::fs::read(dir.join(CHECKPOINT))
        .ok()
        .and_then(|b| serde_json::from_slice::<Head>(&b).ok())
        .is_some_and(|h| h.format == ADAPTIVE_CHECKPOINT_FORMAT)
}

/// The state a run left in `dir` with its accepted profiles, verified against its seals
/// (`None`: no checkpoint).
pub fn read_state(dir: &Path) -> Result<Option<AdaptiveEnsembleState>> {
    let ck = dir.join(CHECKPOINT);
    let bytes = match std::fs::read(&ck) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Error::io(&ck, e)),
    };
    let mut s: AdaptiveEnsembleState = serde_json::from_slice(&bytes)
        .ok()
        .filter(|s: &AdaptiveEnsembleState| s.format == ADAPTIVE_CHECKPOINT_FORMAT)
        .ok_or_else(|| {
            Error::Inconsistent(format!(
                "{}: not an adaptive dynamic wear checkpoint (format `{ADAPTIVE_CHECKPOINT_FORMAT}`); \
                 use another --out",
                ck.display()
            ))
        })?;
    let want = std::mem::take(&mut s.sha256);
    let sealed = !want.is_empty() && sealed_bytes(&s)?.1 == want;
    s.sha256 = want;
    super::files::verify_parts(dir, sealed, &s.block_sha256, s.rounds_done)?;
    if s.machines.len() != s.scenarios.len() || s.scenarios_total != s.scenarios.len() {
        return Err(Error::Inconsistent(format!(
            "{}: its machines do not match its scenarios; rerun it with --force",
            ck.display()
        )));
    }
    let first = s.first_id();
    s.records = vec![Vec::new(); s.scenarios.len()];
    for r in 0..s.rounds_done {
        let p = block_path(dir, r);
        let f: RoundFile = std::fs::read(&p)
            .ok()
            .and_then(|b| serde_json::from_slice(&b).ok())
            .filter(|f: &RoundFile| {
                f.format == s.format
                    && f.identity == s.identity
                    && f.shard == s.shard
                    && f.block == r
            })
            .ok_or_else(|| {
                Error::Inconsistent(format!(
                    "{} is not round {r} of the run in {}; rerun it with --force",
                    p.display(),
                    ck.display()
                ))
            })?;
        for rec in f.records {
            let j = rec
                .scenario
                .checked_sub(first)
                .map(|j| j as usize)
                .filter(|&j| j < s.records.len())
                .ok_or_else(|| {
                    Error::Inconsistent(format!(
                        "{} names scenario {} outside the run's; rerun it with --force",
                        p.display(),
                        rec.scenario
                    ))
                })?;
            s.records[j].push(rec.report);
        }
    }
    Ok(Some(s))
}

/// A scenario's transition list from its accepted profiles `records` and every switch the
/// bisections located (`raw`, in order): one transition per accepted step with switches, from
/// its first switch's class to its last one's, bracketed by their ends
/// ([`step_transition`], as the single-pair loop lists them). A bisection midpoint's own class,
/// met on the way through a change, is not a class of an accepted profile, so it is not listed
/// (merging the raw switches across steps had made bands such as `unresolved -> unresolved`
/// out of a P8 -> P4 -> P2 run-in); the class at any cycles still reads `raw` ([`at_cycles`]).
fn step_transitions(records: &[BlockReport], raw: &[Transition]) -> Vec<Transition> {
    records
        .windows(2)
        .filter_map(|w| {
            let (a, b) = (w[0].cycles, w[1].cycles);
            let inside: Vec<Transition> = raw
                .iter()
                .filter(|t| t.cycles_high > a && t.cycles_high <= b)
                .cloned()
                .collect();
            step_transition(&inside)
        })
        .collect()
}

/// The result files of a finished state.
fn finish(
    dir: &Path,
    st: &AdaptiveEnsembleState,
    resumed: usize,
) -> Result<AdaptiveScenarioResult> {
    let first = st.first_id();
    let blocks = grid(st.spec.cycles)
        .into_iter()
        .map(|c| {
            let at: Vec<BlockReport> = st
                .records
                .iter()
                .zip(&st.machines)
                .map(|(r, m)| at_cycles(r, &m.raw, c))
                .collect();
            let mut s = statistics(&at, st.spec.dynamic_factor_threshold);
            s.cycles = c;
            s
        })
        .collect();
    let scenarios = st
        .machines
        .iter()
        .enumerate()
        .map(|(j, m)| ScenarioSteps {
            scenario: first + j as u64,
            stats: m.stats.clone(),
            transitions: merge_bands(step_transitions(&st.records[j], &m.raw)),
            worn_through_at: m.state.worn_through_at,
        })
        .collect::<Vec<_>>();
    let result = AdaptiveScenarioResult {
        blocks,
        interpolation: INTERPOLATION.into(),
        spec: st.spec.clone(),
        shard: st.shard,
        rounds: st.rounds_done,
        resumed_rounds: resumed,
        scenarios,
    };
    write_trajectories(&dir.join("trajectories.csv"), first, st)?;
    write_transitions(&dir.join(TRANSITIONS_CSV), &result.scenarios)?;
    super::write_json(&dir.join("summary.json"), &result)?;
    Ok(result)
}

/// `trajectories.csv`: one row per scenario and accepted profile (`step` 0 the unworn one).
fn write_trajectories(path: &Path, first: u64, st: &AdaptiveEnsembleState) -> Result<()> {
    let mut t = CsvTable::new(&super::trajectory_columns("step", &st.scenarios));
    for (j, (s, recs)) in st.scenarios.iter().zip(&st.records).enumerate() {
        for (b, r) in recs.iter().enumerate() {
            t.push(super::trajectory_row(
                first + j as u64,
                b,
                s,
                r,
                &st.scenarios,
            ));
        }
    }
    t.write(path)
}

/// `transitions.csv`: one row per scenario and located transition.
fn write_transitions(path: &Path, s: &[ScenarioSteps]) -> Result<()> {
    let mut t = CsvTable::new(&[
        "scenario",
        "from",
        "to",
        "cycles_low",
        "cycles_high",
        "multistable",
        "switches",
    ]);
    for sc in s {
        for tr in &sc.transitions {
            t.push(vec![
                Cell::Int(sc.scenario as i64),
                Cell::from(tr.from.as_str()),
                Cell::from(tr.to.as_str()),
                Cell::Num(tr.cycles_low),
                Cell::Num(tr.cycles_high),
                Cell::from(if tr.multistable { "true" } else { "false" }),
                Cell::Int(tr.switches as i64),
            ]);
        }
    }
    t.write(path)
}

/// Merge the shard directories of one adaptive run into `out`: the unsharded run's files,
/// byte for byte (round files concatenated per round in scenario order). Refused as the
/// uniform merge refuses (different runs, shard counts, missing or unfinished shards).
pub fn merge(dirs: &[PathBuf], out: &Path, force: bool) -> Result<AdaptiveScenarioResult> {
    for d in dirs {
        if same_dir(d, out) {
            return Err(Error::invalid(
                "--out",
                out.display(),
                "a directory other than the shard directories",
            ));
        }
    }
    let mut shards = Vec::new();
    for d in dirs {
        let s = read_state(d)?.ok_or_else(|| {
            Error::Inconsistent(format!(
                "{} holds no adaptive scenario checkpoint",
                d.display()
            ))
        })?;
        shards.push((s, d));
    }
    let count = |s: &AdaptiveEnsembleState| s.shard.unwrap_or(Shard::WHOLE);
    let (first, first_dir) = (&shards[0].0, shards[0].1);
    for (s, d) in &shards[1..] {
        if s.spec != first.spec || s.identity != first.identity {
            return Err(Error::Inconsistent(format!(
                "{} and {} are shards of different runs: {} differ",
                d.display(),
                first_dir.display(),
                difference(&s.spec, &first.spec)
            )));
        }
        if count(s).count != count(first).count {
            return Err(Error::Inconsistent(format!(
                "{} is shard {} but {} is shard {}: the shard counts differ",
                d.display(),
                count(s),
                first_dir.display(),
                count(first)
            )));
        }
    }
    for (s, d) in &shards {
        if !s.finished() {
            return Err(Error::Inconsistent(format!(
                "shard {} in {} is unfinished ({} of {} scenarios); rerun it with --resume",
                count(s),
                d.display(),
                s.scenarios_done,
                s.scenarios_total
            )));
        }
    }
    let listed: Vec<_> = shards
        .iter()
        .map(|(s, d)| (count(s), d.as_path()))
        .collect();
    let n = crate::ensemble::shard::check_complete(&listed, "")?.len();
    let _lock =
        crate::io::outdir::OutputDir::for_files(out, "merge", force, &super::ADAPTIVE_FILES)?;
    let mut order: Vec<Option<AdaptiveEnsembleState>> = vec![None; n];
    for (s, _) in shards {
        let i = count(&s).index as usize;
        order[i] = Some(s);
    }
    let order: Vec<AdaptiveEnsembleState> = order.into_iter().flatten().collect();
    let rounds = order.iter().map(|s| s.rounds_done).max().unwrap_or(0);
    let mut merged = AdaptiveEnsembleState {
        format: ADAPTIVE_CHECKPOINT_FORMAT.into(),
        spec: order[0].spec.clone(),
        identity: order[0].identity.clone(),
        shard: None,
        scenarios: Vec::new(),
        rounds_done: rounds,
        scenarios_done: 0,
        scenarios_total: 0,
        machines: Vec::new(),
        records: Vec::new(),
        block_sha256: Vec::new(),
        sha256: String::new(),
    };
    let mut per_round: Vec<Vec<RoundRecord>> = vec![Vec::new(); rounds];
    for s in &order {
        for (r, into) in per_round.iter_mut().enumerate().take(s.rounds_done) {
            let f: RoundFile = std::fs::read(block_path(shard_dir(&listed, s), r))
                .ok()
                .and_then(|b| serde_json::from_slice(&b).ok())
                .ok_or_else(|| {
                    Error::Inconsistent(format!("round {r} of shard {} is unreadable", count(s)))
                })?;
            into.extend(f.records);
        }
    }
    for s in order {
        merged.scenarios.extend(s.scenarios);
        merged.machines.extend(s.machines);
        merged.records.extend(s.records);
    }
    merged.scenarios_total = merged.scenarios.len();
    merged.scenarios_done = merged.machines.iter().filter(|m| m.done()).count();
    clear_blocks(out)?;
    for (r, recs) in per_round.into_iter().enumerate() {
        let sha = save_round(out, &merged, r, recs)?;
        merged.block_sha256.push(sha);
    }
    write_state(&out.join(CHECKPOINT), &mut merged)?;
    finish(out, &merged, 0)
}

/// The first field in which two specifications differ (for a merge's refusal).
fn difference(a: &AdaptiveScenarioSpec, b: &AdaptiveScenarioSpec) -> &'static str {
    if a.seed != b.seed {
        "the seeds (--seed)"
    } else if a.scenarios != b.scenarios {
        "the scenario counts (--scenarios)"
    } else if a.cycles != b.cycles {
        "the cycles (--cycles)"
    } else if a.samples != b.samples {
        "the sampled inputs (--sample)"
    } else if a.wear_tol != b.wear_tol || a.regime_resolution != b.regime_resolution {
        "the tolerances (--wear-tol, --regime-resolution)"
    } else if a != b {
        "the specifications (parameters, settings or threshold)"
    } else {
        "the configurations, backend families or gearwear versions"
    }
}

/// The directory of shard state `s` among the listed ones.
fn shard_dir<'a>(listed: &[(Shard, &'a Path)], s: &AdaptiveEnsembleState) -> &'a Path {
    let want = s.shard.unwrap_or(Shard::WHOLE);
    listed
        .iter()
        .find(|(sh, _)| *sh == want)
        .map(|(_, d)| *d)
        .expect("every merged shard is listed")
}
