//! The wear–dynamics loop over a duty cycle (`gearwear wear --dynamic` with `[duty_cycle]`,
//! issue 22; physics.md §10): every wear step solves the dynamics of every bin at the current
//! profile, the bins as one ensemble in lockstep (one phase table: the profile is the same),
//! each at its own mean load and mesh frequency, and advances the profile by the share-weighted
//! sum of the bins' dynamic wear increments.
//!
//! **A bin's dynamics.** `F_m` stands for the torque and `w_h` is proportional to the speed
//! (the natural frequency does not depend on it), as for a sampled torque or speed of the
//! scenario ensembles ([`crate::wear::scenarios`]): `F_m,i = F_m T_i / T` and
//! `w_h,i = w_h n_i / n`, with `T`, `n` the `[operating]` torque and driven speed and `F_m`,
//! `w_h` the run's (`--load`, `--omega`, default `[dynamics]`). Its wear takes its own pair
//! (normal force `T_i / r_b1`, its speeds) and its own `lambda` law (its speed and oil
//! temperature), [`crate::wear::duty_cycle::bin_config`]. Each bin carries its own dynamic
//! state from step to step. Its STE is that of the profile under its own normal force.
//!
//! **Modes.** `mixed`: the weights are the shares (every step advances every bin by its
//! share). `sequence`: within each segment of the sequence (bin `i` for its cycles, the
//! sequence `repeat` times) the weight of that bin is 1 and the others 0; the step lands on
//! every segment end. In both modes every bin is solved at every profile (the per-bin class,
//! period, dynamic factor and contact loss are those of the current profile at that bin's
//! load), a bin of weight 0 adds nothing.
//!
//! **Control.** The Euler / Heun pair of [`super::adaptive`]: the predictor is the
//! share-weighted Euler increment of every bin from its `k1`, the corrector the weighted
//! increment of its mean `(k1 + k2) / 2`; the estimate is their max-norm difference (the
//! combined increment), the floor `sum w_i F_m,i l` (the cycle-weighted mean deflection). A
//! bin whose class differs between two accepted profiles has its transition located by the
//! same bisection on the step's dense output (each midpoint a solve of that bin alone, from
//! its state at the lower end). One bin of share 1 at the `[operating]` load is
//! [`super::adaptive::run_adaptive`] bit for bit; a bin of share 0 changes no profile.

use super::adaptive::{
    is_worn_through, label, max_depth_m, max_diff_m, merge_bands, relative_difference, sequence,
    step_transition, AdaptiveSpec, Bracket, Transition, RESOLUTION_FLOOR_OF_RUN,
};
use super::{
    check_params, class_label, BlockReport, Evaluation, LoopState, PairProfiles, WearLoop,
    WearTerms, Worn, MAX_BLOCKS,
};
use crate::backend::Backend;
use crate::config::{Config, DutyCycleMode};
use crate::dynamics::{EnsembleProblem, IntegrationSettings, ModelKind, TrajectoryParams};
use crate::error::{Error, Result};
use crate::gear::GearPair;
use crate::wear::control::{
    error_ratio, first_step_cycles, step_factor, StepStats, MIN_STEP_OF_RUN, SHRINK_LIMIT,
};
use crate::wear::law::LambdaLaw;
use serde::Serialize;

mod uniform;

/// One bin of a dynamic duty cycle: its load, the dynamics it gives and its wear terms.
#[derive(Debug, Clone)]
pub struct DutyBin {
    /// Torque on the driving gear, N m.
    pub torque_nm: f64,
    /// Driven-gear speed, rpm.
    pub driven_speed_rpm: f64,
    /// Oil temperature, degC (absent: the configured one).
    pub oil_temperature_c: Option<f64>,
    /// Share of the run's load cycles.
    pub share: f64,
    /// Its trajectory parameters (`load` = `F_m T_i / T`, `omega` = `w_h n_i / n`).
    pub params: TrajectoryParams,
    pair: GearPair,
    law: Option<LambdaLaw>,
}

impl DutyBin {
    /// Its wear terms (its pair and `lambda` law).
    pub fn terms(&self) -> WearTerms<'_> {
        WearTerms {
            pair: &self.pair,
            law: self.law.as_ref(),
        }
    }

    /// Its normal force `T_i / r_b1`, N.
    pub fn normal_force_n(&self) -> f64 {
        self.pair.normal_force_n
    }
}

/// The bins of `config`'s (resolved) duty cycle for the run's parameters `base` (see the module
/// documentation). An error names the bin when its `F_m` or `w_h` leaves the model's range.
pub fn duty_bins(config: &Config, base: &TrajectoryParams) -> Result<Vec<DutyBin>> {
    let duty = config
        .duty_cycle
        .as_ref()
        .ok_or_else(|| Error::invalid("duty_cycle", "absent", "a [duty_cycle] section"))?;
    crate::config::Section::validate(duty, "duty_cycle")?;
    let shares = duty.shares();
    let op = &config.operating;
    duty.bin
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let c = crate::wear::duty_cycle::bin_config(config, b, i)?;
            let params = TrajectoryParams {
                load: base.load * (b.torque_nm / op.torque_nm),
                omega: base.omega * (b.driven_speed_rpm / op.driven_speed_rpm),
                ..*base
            };
            params.validate(1).map_err(|e| match e {
                Error::InvalidInput {
                    field,
                    value,
                    allowed,
                } => Error::InvalidInput {
                    field: format!(
                        "duty_cycle.bin[{}] ({} = F_m T_i / T or w_h n_i / n)",
                        i + 1,
                        field
                    ),
                    value,
                    allowed,
                },
                other => other,
            })?;
            Ok(DutyBin {
                torque_nm: b.torque_nm,
                driven_speed_rpm: b.driven_speed_rpm,
                oil_temperature_c: b.oil_temperature_c,
                share: shares[i],
                params,
                pair: GearPair::new(&c)?,
                law: LambdaLaw::from_config(&c)?,
            })
        })
        .collect()
}

/// The weights of the bins over the run: `(end cycles, weights)` per segment, ascending (one
/// segment of the shares for `mixed`; one bin at weight 1 per segment for `sequence`).
pub fn segments(mode: DutyCycleMode, repeat: u64, shares: &[f64], cycles: f64) -> Vec<Segment> {
    match mode {
        DutyCycleMode::Mixed => vec![Segment {
            end_cycles: cycles,
            weights: shares.to_vec(),
        }],
        DutyCycleMode::Sequence => {
            crate::wear::duty_cycle::sequence_segments(shares, repeat, cycles)
                .into_iter()
                .map(|(end, bin)| {
                    let mut weights = vec![0.0; shares.len()];
                    weights[bin] = 1.0;
                    Segment {
                        end_cycles: end,
                        weights,
                    }
                })
                .collect()
        }
    }
}

/// A stretch of the run with fixed bin weights.
#[derive(Debug, Clone, PartialEq)]
pub struct Segment {
    /// Where it ends, cycles.
    pub end_cycles: f64,
    /// Each bin's weight in the wear increment.
    pub weights: Vec<f64>,
}

impl WearLoop {
    /// The dynamic evaluations of one profile (`worn` at `state`) for several loads in one
    /// ensemble solve: `loads[j]` is a trajectory's parameters (its `x0`, `v0` the start) and
    /// the normal force its STE is analysed under, N. With one load at the loop's own normal
    /// force this is [`WearLoop::evaluate`] with the dynamic source, bit for bit.
    pub fn evaluate_loads(
        &self,
        worn: &Worn,
        state: &LoopState,
        loads: &[(TrajectoryParams, f64)],
        psi_rad: f64,
        settings: &IntegrationSettings,
        backend: &dyn Backend,
    ) -> Result<Vec<Evaluation>> {
        let mut contacts: Vec<(u64, crate::contact::ContactAnalysis)> = Vec::new();
        for &(_, f) in loads {
            if !contacts.iter().any(|c| c.0 == f.to_bits()) {
                contacts.push((f.to_bits(), self.contact(worn, f)?));
            }
        }
        let problem = EnsembleProblem {
            model: ModelKind::Pairwise,
            settings: settings.clone(),
            psi_rad,
            tables: vec![self.table(worn, settings.steps_per_period)?],
            trajectories: loads
                .iter()
                .map(|(p, _)| TrajectoryParams {
                    stiffness_index: 0,
                    ..*p
                })
                .collect(),
            initial_states: None,
        };
        problem.validate()?;
        let sol = backend.solve(&problem, &|_| {})?;
        loads
            .iter()
            .enumerate()
            .map(|(j, (p, f))| {
                let contact = &contacts
                    .iter()
                    .find(|c| c.0 == f.to_bits())
                    .expect("a contact per force")
                    .1;
                let mut report = self.static_report(worn, state, contact);
                let forces = self.forces(&problem, &sol, j)?;
                report.take_dynamics(&forces);
                Ok(Evaluation {
                    shares: self.dynamic_shares(&forces, p.load),
                    report,
                    final_state: Some(forces.final_state),
                })
            })
            .collect()
    }
}

/// What one dynamic duty-cycle loop reports.
#[derive(Debug, Clone, Serialize)]
pub struct DutyRun {
    /// Per bin, its figures at every accepted profile (the unworn first, the final last).
    pub records: Vec<Vec<BlockReport>>,
    /// Per bin, its transitions between accepted profiles: one per accepted step whose class
    /// changes, from the class at its start to that at its end (the classes of the records on
    /// either side), bracketed by the bisection (`adaptive::step_transition`); bands
    /// merged.
    pub transitions: Vec<Vec<Transition>>,
    /// Per bin, every switch the bisection located, the midpoints' own classes included
    /// (unmerged; for the cycle grid).
    #[serde(skip)]
    pub located: Vec<Vec<Transition>>,
    /// The final profile.
    pub state: LoopState,
    /// Each bin's final dynamic state `[x, v]`.
    pub final_states: Vec<[f64; 2]>,
    /// The controller's counts (an evaluation is one ensemble solve of the bins).
    pub stats: StepStats,
    /// The tolerance's floor `sum w_i F_m,i l`, m.
    pub deflection_floor_m: f64,
    /// Each bin's share of the wear (its part of the summed Heun increments over both flanks).
    pub wear_shares: Vec<f64>,
    /// Largest measured fast-stiffness error.
    pub fast_stiffness_max_relative_error: f64,
}

/// What every evaluation of one duty-cycle run shares.
pub struct DutyLoop<'a> {
    /// The loop (geometry, fast stiffness) of the configuration.
    pub lp: &'a WearLoop,
    /// The bins.
    pub bins: &'a [DutyBin],
    /// The weights over the run ([`segments`]).
    pub segments: Vec<Segment>,
    /// Excitation phase, rad.
    pub psi_rad: f64,
    /// Each solve's settings ([`super::block_settings`]).
    pub settings: &'a IntegrationSettings,
    /// The backend of the ensemble solves.
    pub backend: &'a dyn Backend,
    /// `k_w`, m^2/N.
    pub kw: f64,
    /// The run's cycles.
    pub cycles: f64,
    /// Tolerance and regime resolution.
    pub spec: AdaptiveSpec,
    /// Check the fast stiffness every this many accepted steps (0: never).
    pub exact_every: usize,
}

/// The per-bin values of one profile.
type Evals = Vec<Evaluation>;

impl DutyLoop<'_> {
    /// The evaluations at `profile` of the bins `which` (each from its own start), one solve.
    fn eval(
        &self,
        profile: &LoopState,
        which: &[(usize, [f64; 2])],
        stats: &mut StepStats,
    ) -> Result<Evals> {
        let worn = self.lp.worn(profile)?;
        stats.evaluations += 1;
        let loads: Vec<(TrajectoryParams, f64)> = which
            .iter()
            .map(|&(i, s)| {
                let b = &self.bins[i];
                let p = TrajectoryParams {
                    x0: s[0],
                    v0: s[1],
                    ..b.params
                };
                (p, b.normal_force_n())
            })
            .collect();
        self.lp.evaluate_loads(
            &worn,
            profile,
            &loads,
            self.psi_rad,
            self.settings,
            self.backend,
        )
    }

    /// Every bin's evaluation at `profile` from `starts`.
    fn eval_all(
        &self,
        profile: &LoopState,
        starts: &[[f64; 2]],
        stats: &mut StepStats,
    ) -> Result<Evals> {
        let which: Vec<(usize, [f64; 2])> = starts.iter().copied().enumerate().collect();
        self.eval(profile, &which, stats)
    }

    /// `profile` advanced by `h` cycles: bin `i` adds `w_i h` cycles at its shares `shares[i]`.
    fn advance(&self, profile: &LoopState, shares: &[Vec<f64>], w: &[f64], h: f64) -> LoopState {
        let mut s = profile.clone();
        for ((b, sh), &wi) in self.bins.iter().zip(shares).zip(w) {
            if wi > 0.0 {
                self.lp
                    .apply_with(&mut s, sh, self.kw, wi * h, 1.0, b.terms());
            }
        }
        s.cycles = profile.cycles + h;
        s
    }

    /// The dense output of the step `(profile, k1, k2, h)` at `t` in `[0, h]`.
    fn dense(&self, profile: &LoopState, k: [&Evals; 2], w: &[f64], h: f64, t: f64) -> LoopState {
        let c = t / (2.0 * h);
        let shares: Vec<Vec<f64>> = k[0]
            .iter()
            .zip(k[1])
            .map(|(a, b)| {
                a.shares
                    .iter()
                    .zip(&b.shares)
                    .map(|(x, y)| x + c * (y - x))
                    .collect()
            })
            .collect();
        self.advance(profile, &shares, w, t)
    }

    /// The floor `sum share_i F_m,i l` (m), or the static deflection without a reference length.
    fn floor_m(&self) -> f64 {
        let mut load = 0.0;
        for b in self.bins {
            load += b.share * b.params.load;
        }
        let p = TrajectoryParams {
            load,
            ..self.bins[0].params
        };
        super::adaptive::deflection_floor_m(self.lp, super::ForceSource::Dynamic, &p)
    }
}

fn shares_of(ev: &Evals) -> Vec<Vec<f64>> {
    ev.iter().map(|e| e.shares.clone()).collect()
}

fn finals(ev: &Evals, starts: &[[f64; 2]]) -> Vec<[f64; 2]> {
    ev.iter()
        .zip(starts)
        .map(|(e, s)| e.final_state.unwrap_or(*s))
        .collect()
}

/// The state of a running loop between steps.
struct Stepping {
    profile: LoopState,
    starts: Vec<[f64; 2]>,
    ev: Evals,
    seg: usize,
    h: f64,
}

/// One accepted step's pieces.
struct Step {
    profile: LoopState,
    k2: Evals,
    mean: Vec<Vec<f64>>,
    starts1: Vec<[f64; 2]>,
    starts2: Vec<[f64; 2]>,
    err: f64,
    ratio: f64,
    cut: bool,
}

impl DutyLoop<'_> {
    /// Run the loop (see the module documentation).
    pub fn run(&self) -> Result<DutyRun> {
        check_params(&self.bins[0].params, self.settings)?;
        let n = self.bins.len();
        let delta = self.floor_m();
        let mut stats = StepStats::new();
        let starts: Vec<[f64; 2]> = self
            .bins
            .iter()
            .map(|b| [b.params.x0, b.params.v0])
            .collect();
        let profile = self.lp.start(starts[0]);
        let ev = self.eval_all(&profile, &starts, &mut stats)?;
        let mut records: Vec<Vec<BlockReport>> =
            ev.iter().map(|e| vec![e.report.clone()]).collect();
        let (mut raw, mut parts) = (vec![Vec::new(); n], vec![0.0; n]);
        let mut per_step: Vec<Vec<Transition>> = vec![Vec::new(); n];
        let mut fast_err: f64 = 0.0;
        let h = self.first_step(&profile, &ev, delta);
        let mut st = Stepping {
            profile,
            starts,
            ev,
            seg: 0,
            h,
        };
        while st.profile.cycles < self.cycles * (1.0 - 1e-12) {
            let Some(step) = self.try_step(&mut st, delta, &mut stats)? else {
                continue;
            };
            let ev_next = self.eval_all(&step.profile, &step.starts2, &mut stats)?;
            if self.exact_every > 0 && (stats.accepted + 1) % self.exact_every == 0 {
                fast_err = fast_err.max(self.fast_check(&step.profile)?);
            }
            let w = &self.segments[st.seg].weights;
            for i in 0..n {
                let (from, to) = (label(&st.ev[i]), label(&ev_next[i]));
                if from != to {
                    let k = [&st.ev, &step.k2];
                    let at = raw[i].len();
                    raw[i].extend(self.locate(
                        i,
                        &st.profile,
                        &step,
                        k,
                        w,
                        st.h,
                        (&from, &to),
                        &mut stats,
                    )?);
                    per_step[i].extend(step_transition(&raw[i][at..]));
                }
                parts[i] += self.part(&st.profile, i, &step.mean[i], w[i] * st.h);
            }
            stats.accept(st.h, step.err, step.ratio);
            if stats.accepted > MAX_BLOCKS {
                return Err(Error::Numerical(format!(
                    "adaptive wear: more than {MAX_BLOCKS} accepted steps at --wear-tol {} \
                     (at {:e} of {:e} cycles); raise --wear-tol",
                    self.spec.wear_tol, step.profile.cycles, self.cycles
                )));
            }
            for (r, e) in records.iter_mut().zip(&ev_next) {
                r.push(e.report.clone());
            }
            st.h = (st.h * step_factor(step.ratio)).max(MIN_STEP_OF_RUN * self.cycles);
            if step.cut && st.seg + 1 < self.segments.len() {
                st.seg += 1;
            }
            (st.profile, st.starts, st.ev) = (step.profile, step.starts2, ev_next);
        }
        Ok(self.finish(st, records, [raw, per_step], parts, stats, delta, fast_err))
    }

    /// One attempted step from `st`: `None` when rejected (`st.h` shrunk), else its pieces.
    fn try_step(
        &self,
        st: &mut Stepping,
        delta: f64,
        stats: &mut StepStats,
    ) -> Result<Option<Step>> {
        let h_min = MIN_STEP_OF_RUN * self.cycles;
        let seg = &self.segments[st.seg];
        let remaining = seg.end_cycles - st.profile.cycles;
        let cut = st.h >= remaining * (1.0 - 1e-9);
        if cut {
            st.h = remaining;
        }
        let (h, w) = (st.h, &seg.weights);
        let starts1 = finals(&st.ev, &st.starts);
        let ye = self.advance(&st.profile, &shares_of(&st.ev), w, h);
        let k2 = match self.eval_all(&ye, &starts1, stats) {
            Ok(e) => e,
            Err(e) if h > h_min && is_worn_through(&e) => {
                stats.rejected += 1;
                st.h *= SHRINK_LIMIT;
                return Ok(None);
            }
            Err(e) => return Err(e),
        };
        let mean: Vec<Vec<f64>> = st
            .ev
            .iter()
            .zip(&k2)
            .map(|(a, b)| {
                a.shares
                    .iter()
                    .zip(&b.shares)
                    .map(|(x, y)| 0.5 * (x + y))
                    .collect()
            })
            .collect();
        let mut yh = self.advance(&st.profile, &mean, w, h);
        let err = max_diff_m(&yh, &ye);
        let ratio = error_ratio(err, max_depth_m(&yh), delta, self.spec.wear_tol);
        if ratio > 1.0 && h > h_min {
            stats.rejected += 1;
            st.h = (h * step_factor(ratio)).max(h_min);
            return Ok(None);
        }
        if ratio > 1.0 {
            stats.forced_accepts += 1;
        }
        if cut {
            yh.cycles = seg.end_cycles;
        }
        let starts2 = finals(&k2, &starts1);
        Ok(Some(Step {
            profile: yh,
            k2,
            mean,
            starts1,
            starts2,
            err,
            ratio,
            cut,
        }))
    }

    /// Bin `i`'s transitions inside the accepted step from `profile` (its class `from` at the
    /// start, `to` at the end), each midpoint a solve of bin `i` alone.
    #[allow(clippy::too_many_arguments)]
    fn locate(
        &self,
        i: usize,
        profile: &LoopState,
        step: &Step,
        k: [&Evals; 2],
        w: &[f64],
        h: f64,
        (from, to): (&str, &str),
        stats: &mut StepStats,
    ) -> Result<Vec<Transition>> {
        let bracket = Bracket {
            n0: profile.cycles,
            h,
            resolution: self.spec.regime_resolution,
            floor: RESOLUTION_FLOOR_OF_RUN * self.cycles,
        };
        bracket.locate(
            step.starts1[i],
            from,
            to,
            stats,
            &mut |t, lo_start, stats| {
                let y = self.dense(profile, k, w, h, t);
                Ok(self.eval(&y, &[(i, lo_start)], stats)?.remove(0))
            },
        )
    }

    /// Bin `i`'s part of a step's wear: the summed depth its increment adds over both flanks.
    fn part(&self, profile: &LoopState, i: usize, shares: &[f64], cycles: f64) -> f64 {
        if cycles <= 0.0 {
            return 0.0;
        }
        let mut z = self.lp.start(profile.start);
        self.lp
            .apply_with(&mut z, shares, self.kw, cycles, 1.0, self.bins[i].terms());
        z.driving_depth_m.iter().chain(&z.driven_depth_m).sum()
    }

    /// The first step: a tenth of the floor at the unworn weighted rate of the first segment.
    fn first_step(&self, profile: &LoopState, ev: &Evals, delta: f64) -> f64 {
        if let Some(h) = self.spec.first_step_cycles {
            return h.clamp(MIN_STEP_OF_RUN * self.cycles, self.cycles);
        }
        let one = self.advance(profile, &shares_of(ev), &self.segments[0].weights, 1.0);
        first_step_cycles(max_depth_m(&one), delta, self.cycles)
    }

    /// The run-time check of the fast stiffness at `profile`.
    fn fast_check(&self, profile: &LoopState) -> Result<f64> {
        super::adaptive::fast_check(self.lp, profile)
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        st: Stepping,
        mut records: Vec<Vec<BlockReport>>,
        [raw, per_step]: [Vec<Vec<Transition>>; 2],
        parts: Vec<f64>,
        stats: StepStats,
        delta: f64,
        fast_err: f64,
    ) -> DutyRun {
        let mut state = st.profile;
        state.cycles = self.cycles;
        for r in &mut records {
            if let Some(last) = r.last_mut() {
                last.cycles = self.cycles;
            }
        }
        let final_states = finals(&st.ev, &st.starts);
        state.start = final_states[0];
        let total: f64 = parts.iter().sum();
        DutyRun {
            records,
            transitions: per_step.into_iter().map(merge_bands).collect(),
            located: raw,
            state,
            final_states,
            stats,
            deflection_floor_m: delta,
            wear_shares: parts
                .iter()
                .map(|p| if total > 0.0 { p / total } else { 0.0 })
                .collect(),
            fast_stiffness_max_relative_error: fast_err,
        }
    }
}

/// The classes each bin meets, in order.
fn bin_sequences(r: &DutyRun) -> Vec<Vec<String>> {
    r.records
        .iter()
        .zip(&r.transitions)
        .map(|(rec, ts)| sequence(&class_label(&rec[0].class, rec[0].period), ts))
        .collect()
}

/// The check of a duty-cycle run against the same run at a quarter of its tolerance.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DutyToleranceCheck {
    /// The check run's tolerance.
    pub wear_tol: f64,
    /// Its accepted steps.
    pub accepted_steps: usize,
    /// Largest difference of the final profiles, um.
    pub profile_max_difference_um: f64,
    /// That over the largest depth.
    pub profile_relative_difference: f64,
    /// True when every bin meets the same sequence of classes in both runs.
    pub regimes_match: bool,
}

/// Compare `run` with `fine` (its quarter-tolerance rerun).
pub fn compare(run: &DutyRun, fine: &DutyRun, fine_tol: f64) -> DutyToleranceCheck {
    let same_counts = run
        .transitions
        .iter()
        .zip(&fine.transitions)
        .all(|(a, b)| a.len() == b.len());
    DutyToleranceCheck {
        wear_tol: fine_tol,
        accepted_steps: fine.stats.accepted,
        profile_max_difference_um: 1e6 * max_diff_m(&run.state, &fine.state),
        profile_relative_difference: relative_difference(&run.state, &fine.state),
        regimes_match: same_counts && bin_sequences(run) == bin_sequences(fine),
    }
}

/// The profiles of a run as roll angle and depth per gear.
pub fn profiles(lp: &WearLoop, r: &DutyRun) -> PairProfiles {
    lp.profiles(&r.state)
}

/// One bin of the result.
#[derive(Debug, Clone, Serialize)]
pub struct DutyDynamicBin {
    /// Torque on the driving gear, N m.
    pub torque_nm: f64,
    /// Driven-gear speed, rpm.
    pub driven_speed_rpm: f64,
    /// Oil temperature, degC (absent: the configured one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oil_temperature_c: Option<f64>,
    /// Share of the run's load cycles.
    pub share: f64,
    /// Load cycles run at this bin in all.
    pub cycles: f64,
    /// Its mean load `F_m T_i / T`.
    pub load: f64,
    /// Its mesh frequency ratio `w_h n_i / n`.
    pub omega: f64,
    /// Its normal force `T_i / r_b1`, N.
    pub normal_force_n: f64,
    /// Its share of the wear.
    pub wear_share: f64,
    /// Its class at the final profile (`periodic-1`, `chaotic`, ...).
    pub final_class: String,
    /// Its dynamic factor at the final profile.
    pub final_dynamic_factor: f64,
    /// Its contact-loss fraction at the final profile.
    pub final_contact_loss_fraction: f64,
    /// Its located transitions.
    pub transitions: Vec<Transition>,
    /// Its figures at every accepted profile.
    pub steps: Vec<BlockReport>,
}

/// The dynamics at the spectrum's equivalent single torque, beside the spectrum's.
#[derive(Debug, Clone, Serialize)]
pub struct EquivalentDynamics {
    /// The quasi-static search ([`crate::wear::duty_cycle::equivalent_torque`]).
    pub equivalent: crate::wear::duty_cycle::EquivalentTorque,
    /// The constant-load dynamic loop at that torque (one bin of share 1 at the `[operating]`
    /// speed): its figures at every accepted profile.
    pub steps: Vec<BlockReport>,
    /// Its mean load.
    pub load: f64,
    /// Its class at the end.
    pub final_class: String,
    /// Its dynamic factor at the end.
    pub final_dynamic_factor: f64,
    /// Its contact-loss fraction at the end.
    pub final_contact_loss_fraction: f64,
    /// Its largest depth at the end, um.
    pub largest_depth_um: f64,
    /// The spectrum's dynamic largest depth at the end, um.
    pub spectrum_largest_depth_um: f64,
    /// Its located transitions.
    pub transitions: Vec<Transition>,
    /// How far the two differ, in words.
    pub statement: String,
}

/// What `gearwear wear --dynamic` over a duty cycle reports.
#[derive(Debug, Clone, Serialize)]
pub struct DutyDynamicResult {
    /// `mixed` or `sequence`.
    pub mode: DutyCycleMode,
    /// Passes of the sequence (1 for `mixed`).
    pub repeat: u64,
    /// The run's cycles.
    pub cycles: f64,
    /// `k_w`, m^2/N.
    pub wear_coefficient_m2_per_n: f64,
    /// The bins and their results.
    pub bins: Vec<DutyDynamicBin>,
    /// The final profiles.
    pub profiles: PairProfiles,
    /// The controller's figures (absent with uniform blocks).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adaptive: Option<DutyAdaptive>,
    /// The uniform blocks `K` of a `--blocks` run (absent: the adaptive step).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub uniform_blocks: Option<usize>,
    /// The run's parameters (`load`, `omega`: those of the `[operating]` load).
    pub parameters: super::DynamicParameters,
    /// With `--equivalent-torque`: the dynamics at the equivalent single torque.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub equivalent: Option<EquivalentDynamics>,
    /// The run itself (per bin records and transitions; in `bins` in the JSON).
    #[serde(skip)]
    pub run: DutyRun,
}

/// The controller's figures of a duty-cycle run.
#[derive(Debug, Clone, Serialize)]
pub struct DutyAdaptive {
    /// `--wear-tol`.
    pub wear_tol: f64,
    /// `--regime-resolution`.
    pub regime_resolution: f64,
    /// The tolerance's floor `sum share_i F_m,i l`, um.
    pub deflection_floor_um: f64,
    /// The counts (an evaluation is one ensemble solve of the bins).
    pub stats: StepStats,
    /// The quarter-tolerance check.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub check: Option<DutyToleranceCheck>,
    /// The verdict.
    pub converged: bool,
    /// The error it rests on, % of the largest depth.
    pub converged_percent: f64,
    /// In words.
    pub verdict: String,
}

/// The dynamic loop over `bins` with the `mode`'s segments for `spec` (one run).
#[allow(clippy::too_many_arguments)]
pub fn run_bins(
    lp: &WearLoop,
    bins: &[DutyBin],
    mode: DutyCycleMode,
    repeat: u64,
    spec: &super::DynamicWearSpec,
    a: AdaptiveSpec,
    settings: &IntegrationSettings,
    backend: &dyn Backend,
) -> Result<DutyRun> {
    super::check_blocks(spec.cycles, Some(1), None)?;
    AdaptiveSpec::new(a.wear_tol, a.regime_resolution)?;
    let shares: Vec<f64> = bins.iter().map(|b| b.share).collect();
    DutyLoop {
        lp,
        bins,
        segments: segments(mode, repeat, &shares, spec.cycles),
        psi_rad: spec.psi_rad,
        settings,
        backend,
        kw: lp.config().wear.wear_coefficient_m2_per_n,
        cycles: spec.cycles,
        spec: a,
        exact_every: spec.exact_every,
    }
    .run()
}

/// `gearwear wear --dynamic` over `config`'s duty cycle (resolved: [`crate::wear::
/// duty_cycle_csv::resolve`]) with the adaptive controller; `spec.params` are the
/// `[operating]` load's (module documentation). `equivalent`: also the dynamics at the
/// spectrum's equivalent single torque.
pub fn run(
    config: &Config,
    spec: &super::DynamicWearSpec,
    a: AdaptiveSpec,
    equivalent: bool,
    backend: &dyn Backend,
) -> Result<DutyDynamicResult> {
    let settings = super::block_settings(&spec.settings, spec.series_periods);
    check_params(&spec.params, &settings)?;
    let duty = config
        .duty_cycle
        .clone()
        .ok_or_else(|| Error::invalid("duty_cycle", "absent", "a [duty_cycle] section"))?;
    let bins = duty_bins(config, &spec.params)?;
    let mut plain = config.clone();
    plain.duty_cycle = None;
    let lp = WearLoop::new(&plain)?;
    let one = |a: AdaptiveSpec| {
        run_bins(
            &lp,
            &bins,
            duty.mode,
            duty.repeat,
            spec,
            a,
            &settings,
            backend,
        )
    };
    let run = one(a)?;
    let check = if spec.check_convergence {
        let fine_tol = 0.25 * a.wear_tol;
        let fine = one(AdaptiveSpec {
            wear_tol: fine_tol,
            ..a
        })?;
        Some(compare(&run, &fine, fine_tol))
    } else {
        None
    };
    let (converged, converged_percent, verdict) = crate::wear::control::verdict(
        run.stats.forced_accepts,
        run.stats.max_error_ratio,
        a.wear_tol,
        check
            .as_ref()
            .map(|c| (c.profile_relative_difference, c.regimes_match)),
        "step",
    );
    let eq = if equivalent {
        Some(equivalent_dynamics(
            config, &lp, &run, spec, a, &settings, backend,
        )?)
    } else {
        None
    };
    let kw = config.wear.wear_coefficient_m2_per_n;
    Ok(DutyDynamicResult {
        mode: duty.mode,
        repeat: duty.repeat,
        cycles: spec.cycles,
        wear_coefficient_m2_per_n: kw,
        bins: bin_results(&bins, &run, spec.cycles),
        profiles: lp.profiles(&run.state),
        adaptive: Some(DutyAdaptive {
            wear_tol: a.wear_tol,
            regime_resolution: a.regime_resolution,
            deflection_floor_um: 1e6 * run.deflection_floor_m,
            stats: run.stats.clone(),
            check,
            converged,
            converged_percent,
            verdict,
        }),
        uniform_blocks: None,
        parameters: parameters(config, &lp, spec, &settings, &run),
        equivalent: eq,
        run,
    })
}

/// `gearwear wear --dynamic` over `config`'s duty cycle as `spec` asks: the adaptive step
/// ([`run`]) or, with `spec.adaptive` absent, uniform blocks ([`run_uniform`], where
/// `equivalent` is refused).
pub fn run_spec(
    config: &Config,
    spec: &super::DynamicWearSpec,
    equivalent: bool,
    backend: &dyn Backend,
) -> Result<DutyDynamicResult> {
    match spec.adaptive {
        Some(a) => run(config, spec, a, equivalent, backend),
        None if equivalent => Err(Error::invalid(
            "--equivalent-torque",
            "with --blocks",
            "without --blocks (the equivalent torque's dynamics take the adaptive step)",
        )),
        None => run_uniform(config, spec, backend),
    }
}

/// `gearwear wear --dynamic --blocks K` over `config`'s duty cycle: `spec.blocks` uniform
/// blocks (the `duty::uniform` module's documentation); `spec.params` are the `[operating]` load's. Its
/// convergence check (`--check-convergence`) and the equivalent torque are the adaptive run's
/// only.
pub fn run_uniform(
    config: &Config,
    spec: &super::DynamicWearSpec,
    backend: &dyn Backend,
) -> Result<DutyDynamicResult> {
    if spec.check_convergence {
        return Err(Error::invalid(
            "--check-convergence",
            "with --blocks over a [duty_cycle]",
            "without --blocks (the adaptive step's quarter-tolerance check), or without \
             --check-convergence",
        ));
    }
    let settings = super::block_settings(&spec.settings, spec.series_periods);
    check_params(&spec.params, &settings)?;
    let k = super::check_blocks(spec.cycles, Some(spec.blocks), None)?;
    let duty = config
        .duty_cycle
        .clone()
        .ok_or_else(|| Error::invalid("duty_cycle", "absent", "a [duty_cycle] section"))?;
    let bins = duty_bins(config, &spec.params)?;
    let mut plain = config.clone();
    plain.duty_cycle = None;
    let lp = WearLoop::new(&plain)?;
    let shares: Vec<f64> = bins.iter().map(|b| b.share).collect();
    let run = DutyLoop {
        lp: &lp,
        bins: &bins,
        segments: segments(duty.mode, duty.repeat, &shares, spec.cycles),
        psi_rad: spec.psi_rad,
        settings: &settings,
        backend,
        kw: config.wear.wear_coefficient_m2_per_n,
        cycles: spec.cycles,
        // Not read by the uniform blocks (no error control, no bisection).
        spec: AdaptiveSpec::new(
            super::adaptive::DEFAULT_WEAR_TOL,
            super::adaptive::DEFAULT_REGIME_RESOLUTION,
        )?,
        exact_every: spec.exact_every,
    }
    .run_uniform(k)?;
    Ok(DutyDynamicResult {
        mode: duty.mode,
        repeat: duty.repeat,
        cycles: spec.cycles,
        wear_coefficient_m2_per_n: config.wear.wear_coefficient_m2_per_n,
        bins: bin_results(&bins, &run, spec.cycles),
        profiles: lp.profiles(&run.state),
        adaptive: None,
        uniform_blocks: Some(k),
        parameters: parameters(config, &lp, spec, &settings, &run),
        equivalent: None,
        run,
    })
}

fn bin_results(bins: &[DutyBin], run: &DutyRun, cycles: f64) -> Vec<DutyDynamicBin> {
    bins.iter()
        .enumerate()
        .map(|(i, b)| {
            let last = run.records[i].last().expect("the unworn profile's record");
            DutyDynamicBin {
                torque_nm: b.torque_nm,
                driven_speed_rpm: b.driven_speed_rpm,
                oil_temperature_c: b.oil_temperature_c,
                share: b.share,
                cycles: b.share * cycles,
                load: b.params.load,
                omega: b.params.omega,
                normal_force_n: b.normal_force_n(),
                wear_share: run.wear_shares[i],
                final_class: class_label(&last.class, last.period),
                final_dynamic_factor: last.dynamic_factor,
                final_contact_loss_fraction: last.contact_loss_fraction,
                transitions: run.transitions[i].clone(),
                steps: run.records[i].clone(),
            }
        })
        .collect()
}

fn parameters(
    config: &Config,
    lp: &WearLoop,
    spec: &super::DynamicWearSpec,
    settings: &IntegrationSettings,
    run: &DutyRun,
) -> super::DynamicParameters {
    super::DynamicParameters::of(
        config,
        lp,
        spec,
        settings,
        run.stats.accepted.max(1),
        run.fast_stiffness_max_relative_error,
    )
}

/// The spectrum's equivalent single torque (quasi-static, [`crate::wear::duty_cycle::
/// equivalent_torque`]: the same largest depth of `gearwear wear`) and the dynamic loop at it
/// (a one-bin duty cycle at the `[operating]` speed), compared with the spectrum's `run`.
#[allow(clippy::too_many_arguments)]
fn equivalent_dynamics(
    config: &Config,
    lp: &WearLoop,
    run: &DutyRun,
    spec: &super::DynamicWearSpec,
    a: AdaptiveSpec,
    settings: &IntegrationSettings,
    backend: &dyn Backend,
) -> Result<EquivalentDynamics> {
    let qs =
        crate::wear::duty_cycle::run_duty_cycle(config, Some(spec.cycles), &[], a.wear_tol, false)?;
    let eq = crate::wear::duty_cycle::equivalent_torque(config, &qs, a.wear_tol)?;
    let mut c = config.clone();
    c.duty_cycle = Some(crate::config::DutyCycleConfig {
        bin: vec![crate::config::DutyBinConfig {
            torque_nm: eq.torque_nm,
            driven_speed_rpm: config.operating.driven_speed_rpm,
            share: Some(1.0),
            cycles: None,
            oil_temperature_c: None,
        }],
        ..Default::default()
    });
    let bins = duty_bins(&c, &spec.params)?;
    let one = run_bins(
        lp,
        &bins,
        DutyCycleMode::Mixed,
        1,
        spec,
        a,
        settings,
        backend,
    )?;
    let last = one.records[0].last().expect("the unworn profile's record");
    let class = class_label(&last.class, last.period);
    let (depth, spectrum) = (1e6 * max_depth_m(&one.state), 1e6 * max_depth_m(&run.state));
    let bins_text: Vec<String> = run
        .records
        .iter()
        .map(|r| {
            let l = r.last().expect("a record");
            format!(
                "{} (DF {:.3})",
                class_label(&l.class, l.period),
                l.dynamic_factor
            )
        })
        .collect();
    let statement = format!(
        "at the equivalent torque {:.4} N m (quasi-static largest depth matched) the dynamic \
         loop ends {class} with dynamic factor {:.3} and contact loss {:.3}; under the spectrum \
         the bins end {}; the dynamic largest depth is {depth:.4} um there against {spectrum:.4} \
         um under the spectrum ({:+.2} %)",
        eq.torque_nm,
        last.dynamic_factor,
        last.contact_loss_fraction,
        bins_text.join(", "),
        if spectrum > 0.0 {
            100.0 * (depth / spectrum - 1.0)
        } else {
            0.0
        }
    );
    Ok(EquivalentDynamics {
        load: bins[0].params.load,
        final_class: class,
        final_dynamic_factor: last.dynamic_factor,
        final_contact_loss_fraction: last.contact_loss_fraction,
        largest_depth_um: depth,
        spectrum_largest_depth_um: spectrum,
        transitions: one.transitions[0].clone(),
        steps: one.records[0].clone(),
        statement,
        equivalent: eq,
    })
}
