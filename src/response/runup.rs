//! Run-up and coast-down through resonances (issue 22, `gearwear runup`): a model integrated
//! while its mesh frequency ramps, `w_h = w_h(tau)` ([`SpeedProfile`]), so that the passage
//! through the resonances and their jumps can be set beside the stationary branches of
//! [`super::response`] (the quasi-stationary limit of a slow ramp; Markert & Seidler, Int. J.
//! Mech. Sci. 43 (2001) 1011–1029, physics.md §10).
//!
//! **Equation.** The model's own right-hand side ([`Model::rhs`] through the one RK4 step
//! [`rk4_step`]) with the phase channels and the forcing at the phase `phi(tau) = integral
//! w_h`: `x'' + 2 xi x' + k(phi) f(x) = F_m + f_h w_h(tau)^2 cos(phi + psi)`. The forcing
//! takes the instantaneous `w_h` (the brief's form; the exact second derivative of a
//! transmission-error excitation `e cos(phi)` also has `-phi'' sin(phi)`, relative size
//! `|dw_h/dtau| / w_h^2`, which this form leaves out). The model's step constants are those of
//! the reference `w_ref` (the profile's largest `w_h`); the forcing channel carries
//! `(w_h / w_ref)^2 cos(phi + psi)`, so that `f_h w_ref^2` times it is `f_h w_h^2 cos`.
//!
//! **Step.** A fixed step in `tau`, `h = 2 pi / (w_ref S)`: `S` steps per mesh period at the
//! fastest speed, more at slower ones, and the stability check of
//! [`fastest_rate_check`] at that `h`. Node `k` (RK4 evaluates nodes `2j`, `2j + 1`, `2j + 2`
//! in step `j`) is at `tau_k = k h / 2`; its phase in node units (`2S` per mesh period at
//! `w_ref`) is `u_k = k + D(tau_k) 2S / (2 pi)` with `D = phi - w_ref tau` in closed form
//! ([`SpeedProfile::phase_deviation_rad`]): time and phase are never accumulated. At a
//! constant `w_ref`, `D = 0` exactly and every node is the ordinary integrator's node: the
//! run is `simulate`'s bit for bit.
//!
//! **Stiffness at any phase** ([`PhaseCurve`]): a Fourier series is evaluated exactly at
//! `Y = u / 2S`; a tabulated curve (the exact potential-energy curve, the pair-wise tables) is
//! tabulated at `ov` times the nodes and interpolated linearly; its error is measured by
//! [`interpolation_error`] against the table at twice the resolution.
//!
//! **Record.** Every step's start state (`x`, and the mesh forces of
//! [`Model::contact_forces`] there) is a sample of its mesh period (`floor(u / 2S)`); after
//! `settle_periods` at the start speed, each window of `window_periods` whole mesh periods,
//! one every `hop_periods`, gives the envelope (largest and smallest `x`), mean and RMS of
//! `x`, the dynamic factor (largest drive-side force over `F_m`), the contact-loss and
//! back-contact fractions, at the speed of its middle ([`RampWindow`]). Jumps between branches
//! are steps of the envelope ([`find_jumps`]).
//!
//! **Step check** (`--check-convergence`, [`runup_checked`]): the same ramp at `2S`, its
//! envelope window by window and its jumps' speeds against the run's, with the stated
//! tolerances [`CONVERGENCE_ENVELOPE_TOL`] and [`CONVERGENCE_JUMP_TOL`]; beyond them the run is
//! reported as not converged (`simulate --check-convergence`'s rule: a flagged field, not an
//! error).

use super::runup_profile::SpeedProfile;
use crate::dynamics::model::{consts_in, fastest_rate_check, Model, ModelKind, SVec};
use crate::dynamics::nodes::check_steps;
use crate::dynamics::phase::PhaseTable;
use crate::dynamics::rk4::{rk4_step, StepSizes};
use crate::dynamics::TrajectoryParams;
use crate::error::{Error, Result};
use serde::Serialize;
use std::collections::VecDeque;
use std::f64::consts::TAU;
use std::sync::Arc;

/// The channels of a model at a mesh phase `Y` in `[0, 1)`.
pub type ChannelFn = Arc<dyn Fn(f64) -> Vec<f64> + Send + Sync>;

/// How the phase channels are evaluated at a phase between the nodes.
#[derive(Clone)]
pub enum PhaseCurve {
    /// Exactly, from the representation (a truncated Fourier series): `f(Y)`.
    Exact(ChannelFn),
    /// From a table at a multiple `ov` of the run's `2S` nodes, linearly interpolated.
    Table(PhaseTable),
}

impl std::fmt::Debug for PhaseCurve {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            PhaseCurve::Exact(_) => f.write_str("PhaseCurve::Exact"),
            PhaseCurve::Table(t) => write!(f, "PhaseCurve::Table({} nodes)", t.nodes()),
        }
    }
}

/// Most RK4 steps of one ramp.
pub const MAX_STEPS: u64 = 1_000_000_000;
/// Most windows of one ramp.
pub const MAX_WINDOWS: u64 = 1_000_000;

/// One run-up or coast-down.
#[derive(Debug, Clone)]
pub struct RunupSpec {
    /// The model (any registered model).
    pub model: ModelKind,
    /// Its phase channels.
    pub curve: PhaseCurve,
    /// The trajectory's parameters (`omega` is the profile's; `stiffness_index` unused).
    pub params: TrajectoryParams,
    /// Forcing phase `psi`, rad.
    pub psi_rad: f64,
    /// `S`: steps per mesh period at the profile's largest `w_h`.
    pub steps_per_period: u32,
    /// The ramp (the settling at its first speed is put before it).
    pub profile: SpeedProfile,
    /// Mesh periods at the start speed before the ramp, not recorded.
    pub settle_periods: u32,
    /// Mesh periods of one window.
    pub window_periods: u32,
    /// Mesh periods from one window's start to the next's.
    pub hop_periods: u32,
    /// `|x|` or `|x'|` above this is divergence (an error).
    pub divergence_bound: f64,
    /// The start state (`dim` values); `None`: the model's `initial_state(params)`.
    pub initial_state: Option<Vec<f64>>,
}

/// The statistics of one window of the ramp.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RampWindow {
    /// Its first mesh period, counted from the start of the ramp (after the settling).
    pub first_period: u64,
    /// `tau` from the start of the ramp at its first and last sample.
    pub tau_range: [f64; 2],
    /// `tau` from the start of the ramp at its middle.
    pub tau: f64,
    /// `w_h` there.
    pub omega: f64,
    /// Smallest `x` (the lower envelope).
    pub x_min: f64,
    /// Largest `x` (the upper envelope).
    pub x_max: f64,
    /// Mean of `x`.
    pub mean: f64,
    /// RMS of `x` about its mean.
    pub rms: f64,
    /// Largest drive-side mesh force over `F_m` (0 when `F_m <= 0`).
    pub dynamic_factor: f64,
    /// Fraction of the samples with no flank loaded.
    pub contact_loss_fraction: f64,
    /// Fraction of the samples with the back flanks in contact.
    pub back_contact_fraction: f64,
    /// Samples (RK4 steps) in the window.
    pub samples: u64,
}

impl RampWindow {
    /// The envelope's width `x_max - x_min`.
    pub fn peak_to_peak(&self) -> f64 {
        self.x_max - self.x_min
    }
}

/// A jump of the envelope between branches.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct RampJump {
    /// `tau` from the start of the ramp where the envelope passed the middle of the step.
    pub tau: f64,
    /// `w_h` there.
    pub omega: f64,
    /// Peak-to-peak of the window before the step.
    pub peak_to_peak_before: f64,
    /// Of the window after it.
    pub peak_to_peak_after: f64,
}

/// What one ramp gives.
#[derive(Debug, Clone, Serialize)]
pub struct RunupRun {
    /// The windows, in time order.
    pub windows: Vec<RampWindow>,
    /// The envelope's jumps, in time order.
    pub jumps: Vec<RampJump>,
    /// The state at the end (`dim` values).
    pub final_state: Vec<f64>,
    /// RK4 steps taken (settling included).
    pub steps: u64,
    /// The step `h`, nondimensional.
    pub step_tau: f64,
    /// `w_ref`, the largest `w_h` (the step's `S` steps per period are at it).
    pub omega_ref: f64,
    /// Steps per mesh period at the smallest `w_h` (`S w_ref / w_min`).
    pub slowest_steps_per_period: f64,
    /// The step check against the same ramp at `2S` ([`runup_checked`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub convergence: Option<RunupConvergence>,
}

/// `--check-convergence`: the envelope of the `2S` rerun within this fraction of its largest
/// peak-to-peak, window by window (the windows next to a jump left out: a jump is compared by
/// its speed) ...
pub const CONVERGENCE_ENVELOPE_TOL: f64 = 0.02;
/// ... the same number of jumps, each within this fraction of its `w_h`, or within the speed
/// the ramp passes in two hops where that is larger (the windows place a jump no finer).
pub const CONVERGENCE_JUMP_TOL: f64 = 1e-3;

/// The RK4 step check of a ramp: the same ramp at twice the steps per period (the same
/// stiffness evaluation, the same windows in mesh periods), compared window by window.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct RunupConvergence {
    /// `S` of the run.
    pub steps_per_period: u32,
    /// `2S` of the check.
    pub steps_per_period_doubled: u32,
    /// Windows compared (those of both runs at the same first mesh period, less those within
    /// `2 ceil(window / hop)` windows of a jump of either run).
    pub windows_compared: usize,
    /// Largest difference of the envelope (`x_max` or `x_min`) of a compared window.
    pub envelope_max_difference: f64,
    /// That over the largest peak-to-peak of the `2S` run's windows.
    pub envelope_relative_difference: f64,
    /// [`CONVERGENCE_ENVELOPE_TOL`].
    pub envelope_tolerance: f64,
    /// Jumps of the run.
    pub jumps: usize,
    /// Jumps of the `2S` run.
    pub jumps_doubled: usize,
    /// Largest difference of a jump's `w_h` (the `k`-th against the `k`-th; absent when the
    /// counts differ).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub jump_max_omega_difference: Option<f64>,
    /// The tolerance on it: the larger of [`CONVERGENCE_JUMP_TOL`] times the largest jump's
    /// `w_h` and the largest change of `w_h` over two hops.
    pub jump_omega_tolerance: f64,
    /// True when the envelope and the jumps are within their tolerances.
    pub converged: bool,
    /// The verdict in words.
    pub verdict: String,
}

/// [`runup`], and with `check_convergence` the same ramp at `2S` compared with it
/// ([`check_convergence`]) in `convergence`.
pub fn runup_checked(spec: &RunupSpec, check_convergence: bool) -> Result<RunupRun> {
    let mut run = runup(spec)?;
    if check_convergence {
        run.convergence = Some(self::check_convergence(spec, &run)?);
    }
    Ok(run)
}

/// Rerun `spec` at twice its steps per period and compare with its `run` ([`compare_runs`]).
/// A tabulated curve is interpolated the same at `2S` (its nodes must be a multiple of `4S`:
/// an even `--table-oversample`), so the difference is the step's alone.
pub fn check_convergence(spec: &RunupSpec, run: &RunupRun) -> Result<RunupConvergence> {
    let s = spec.steps_per_period;
    let s2 = s.checked_mul(2).ok_or_else(|| {
        Error::invalid(
            "steps_per_period",
            s,
            "small enough to double (--check-convergence)",
        )
    })?;
    if let PhaseCurve::Table(t) = &spec.curve {
        let n = 4 * s as usize;
        if t.nodes() % n != 0 {
            return Err(Error::invalid(
                "--table-oversample",
                format!(
                    "{} (a table of {} nodes)",
                    t.nodes() / (2 * s as usize),
                    t.nodes()
                ),
                format!(
                    "an even number with --check-convergence (the 2S = {s2} rerun interpolates \
                     the same table, whose nodes must be a multiple of its 4S = {n})"
                ),
            ));
        }
    }
    let fine = runup(&RunupSpec {
        steps_per_period: s2,
        ..spec.clone()
    })?;
    Ok(compare_runs(spec, run, &fine))
}

/// Compare `run` (at `spec`'s `S`) with `fine` (the same ramp at `2S`): see
/// [`RunupConvergence`].
pub fn compare_runs(spec: &RunupSpec, run: &RunupRun, fine: &RunupRun) -> RunupConvergence {
    let r = (spec.window_periods as usize).div_ceil(spec.hop_periods.max(1) as usize);
    let near = |ws: &[RampWindow], tau: f64| {
        ws.partition_point(|w| w.tau < tau)
            .min(ws.len().saturating_sub(1))
    };
    let excluded: Vec<usize> = run
        .jumps
        .iter()
        .chain(&fine.jumps)
        .map(|j| near(&run.windows, j.tau))
        .collect();
    let (mut compared, mut diff) = (0, 0.0_f64);
    for (i, w) in run.windows.iter().enumerate() {
        if excluded.iter().any(|&k| i.abs_diff(k) <= 2 * r) {
            continue;
        }
        let k = fine
            .windows
            .partition_point(|f| f.first_period < w.first_period);
        let Some(f) = fine
            .windows
            .get(k)
            .filter(|f| f.first_period == w.first_period)
        else {
            continue;
        };
        compared += 1;
        diff = diff
            .max((w.x_max - f.x_max).abs())
            .max((w.x_min - f.x_min).abs());
    }
    let scale = fine
        .windows
        .iter()
        .map(RampWindow::peak_to_peak)
        .fold(0.0, f64::max);
    let rel = if scale > 0.0 { diff / scale } else { 0.0 };
    let hop_omega = run
        .windows
        .windows(2)
        .map(|p| (p[1].omega - p[0].omega).abs())
        .fold(0.0, f64::max);
    let jump_omega = run
        .jumps
        .iter()
        .chain(&fine.jumps)
        .map(|j| j.omega)
        .fold(0.0, f64::max);
    let jump_tol = (CONVERGENCE_JUMP_TOL * jump_omega).max(2.0 * hop_omega);
    let jump_diff = (run.jumps.len() == fine.jumps.len()).then(|| {
        run.jumps
            .iter()
            .zip(&fine.jumps)
            .map(|(a, b)| (a.omega - b.omega).abs())
            .fold(0.0, f64::max)
    });
    let env_ok = rel <= CONVERGENCE_ENVELOPE_TOL;
    let jumps_ok = jump_diff.is_some_and(|d| d <= jump_tol);
    let s = spec.steps_per_period;
    let mut why = format!(
        "at 2S = {} steps per period the envelope differs by {} % of its largest peak-to-peak \
         (tolerance {} %, {} windows compared)",
        2 * s,
        crate::io::text::sig(100.0 * rel, 3),
        crate::io::text::sig(100.0 * CONVERGENCE_ENVELOPE_TOL, 3),
        compared
    );
    match jump_diff {
        Some(d) => why.push_str(&format!(
            ", the jumps ({}) by at most {} in w_h (tolerance {})",
            run.jumps.len(),
            crate::io::text::sig(d, 3),
            crate::io::text::sig(jump_tol, 3)
        )),
        None => why.push_str(&format!(
            ", and it has {} jumps against the run's {}",
            fine.jumps.len(),
            run.jumps.len()
        )),
    }
    let converged = env_ok && jumps_ok;
    let verdict = if converged {
        format!("converged in the step: {why}")
    } else {
        format!(
            "NOT converged in the step: {why}; raise [dynamics] steps_per_period (now {s}) and \
             check again (a difference that stays as S grows is the motion's own sensitivity, \
             an irregular branch, not the step's)"
        )
    };
    RunupConvergence {
        steps_per_period: s,
        steps_per_period_doubled: 2 * s,
        windows_compared: compared,
        envelope_max_difference: diff,
        envelope_relative_difference: rel,
        envelope_tolerance: CONVERGENCE_ENVELOPE_TOL,
        jumps: run.jumps.len(),
        jumps_doubled: fine.jumps.len(),
        jump_max_omega_difference: jump_diff,
        jump_omega_tolerance: jump_tol,
        converged,
        verdict,
    }
}

impl RunupSpec {
    /// Check everything, naming the field.
    pub fn validate(&self) -> Result<()> {
        check_steps(self.steps_per_period)?;
        for (name, v) in [
            ("--window-periods", self.window_periods),
            ("--hop-periods", self.hop_periods),
        ] {
            if v == 0 {
                return Err(Error::invalid(name, v, "an integer >= 1 (mesh periods)"));
            }
        }
        if self.hop_periods > self.window_periods {
            return Err(Error::invalid(
                "--hop-periods",
                self.hop_periods,
                format!("<= --window-periods ({})", self.window_periods),
            ));
        }
        let (lo, hi) = self.profile.omega_range();
        for w in [lo, hi] {
            TrajectoryParams {
                omega: w,
                ..self.params
            }
            .validate(1)?;
        }
        let p_ref = TrajectoryParams {
            omega: hi,
            stiffness_index: 0,
            ..self.params
        };
        let kbar_max = self.check_curve()?;
        fastest_rate_check(self.model, self.steps_per_period, &[kbar_max], &[p_ref])?;
        let steps = self.total_steps();
        if steps > MAX_STEPS as f64 {
            return Err(Error::invalid(
                "--over",
                format!("{steps:.3e} RK4 steps"),
                format!(
                    "a ramp of at most {MAX_STEPS:e} steps (shorter, or fewer steps per period)"
                ),
            ));
        }
        let windows = self.total_periods() / self.hop_periods as f64;
        if windows > MAX_WINDOWS as f64 {
            return Err(Error::invalid(
                "--hop-periods",
                self.hop_periods,
                format!("at most {MAX_WINDOWS} windows ({windows:.3e} asked: a longer hop)"),
            ));
        }
        if let Some(y) = &self.initial_state {
            if y.len() != self.model.dim() || y.iter().any(|v| !v.is_finite()) {
                return Err(Error::invalid(
                    "initial state",
                    format!("{y:?}"),
                    format!("{} finite values", self.model.dim()),
                ));
            }
        }
        Ok(())
    }

    /// The settling as a nondimensional time at the start speed.
    fn settle_tau(&self) -> f64 {
        TAU * self.settle_periods as f64 / self.profile.omega[0]
    }

    /// Mesh periods of the whole run, settling included.
    fn total_periods(&self) -> f64 {
        let ramp = self.profile.phase_rad(self.profile.duration_tau()) / TAU;
        ramp + self.settle_periods as f64
    }

    /// RK4 steps of the whole run.
    fn total_steps(&self) -> f64 {
        let (_, hi) = self.profile.omega_range();
        let h = TAU / hi / self.steps_per_period as f64;
        (self.profile.duration_tau() + self.settle_tau()) / h
    }

    /// Check the curve against the model and return its largest mesh stiffness.
    fn check_curve(&self) -> Result<f64> {
        let want = self.model.table_channels();
        let n = 2 * self.steps_per_period as usize;
        match &self.curve {
            PhaseCurve::Exact(f) => {
                let t = PhaseTable::from_fn(self.steps_per_period, want, |y| f(y))?;
                Ok(t.max_mesh_stiffness())
            }
            PhaseCurve::Table(t) => {
                t.check(0, t.steps_per_period, want)?;
                if t.nodes() % n != 0 {
                    return Err(Error::invalid(
                        "stiffness table",
                        format!("{} nodes", t.nodes()),
                        format!("a multiple of the run's 2S = {n} nodes"),
                    ));
                }
                Ok(t.max_mesh_stiffness())
            }
        }
    }
}

/// Integrate one ramp of `spec` on the CPU in f64.
pub fn runup(spec: &RunupSpec) -> Result<RunupRun> {
    spec.validate()?;
    crate::dynamics::model::with_model!(spec.model, M => run::<M>(spec))
}

/// Where node `k` is: its time, its phase in node units (unwrapped and in `[0, 2S)`) and `w_h`.
#[derive(Debug, Clone, Copy)]
struct Node {
    tau: f64,
    unwrapped: f64,
    wrapped: f64,
    omega: f64,
}

/// The phase of every node (the module docs' `u_k = k + D(tau_k) 2S / (2 pi)`).
struct Clock {
    profile: SpeedProfile,
    knots: Vec<f64>,
    w_ref: f64,
    half_h: f64,
    n: u64,
}

impl Clock {
    /// The clock of `profile` with the step sizes `hs` at its largest `w_h`, `w_ref`, and
    /// `2S` nodes per mesh period there.
    fn new(profile: &SpeedProfile, w_ref: f64, hs: &StepSizes<f64>, steps_per_period: u32) -> Self {
        Clock {
            knots: profile.deviation_knots(w_ref),
            profile: profile.clone(),
            w_ref,
            half_h: hs.h_half,
            n: 2 * steps_per_period as u64,
        }
    }

    fn node(&self, k: u64) -> Node {
        let tau = k as f64 * self.half_h;
        let n = self.n as f64;
        let dev = self
            .profile
            .phase_deviation_rad(&self.knots, tau, self.w_ref);
        let d = dev * (n / TAU);
        let j = (k % self.n) as f64 + d;
        let wrapped = if d == 0.0 { j } else { j.rem_euclid(n) };
        Node {
            tau,
            unwrapped: k as f64 + d,
            wrapped,
            omega: self.profile.omega_at(tau),
        }
    }
}

/// The phase the integrator gives node `k` of `profile` (settling included) with `S` steps
/// per mesh period at its largest `w_h`, rad: `u_k 2 pi / 2S` (the module docs).
pub fn node_phase_rad(profile: &SpeedProfile, steps_per_period: u32, k: u64) -> f64 {
    let (_, w_ref) = profile.omega_range();
    let hs = StepSizes::<f64>::new(w_ref, steps_per_period);
    let clock = Clock::new(profile, w_ref, &hs, steps_per_period);
    let n = clock.n;
    clock.node(k).unwrapped * TAU / n as f64
}

/// Node `node`'s channels of `curve` and the scaled forcing into `ph`.
fn fill<M: Model>(
    curve: &PhaseCurve,
    node: &Node,
    n: usize,
    w_ref: f64,
    psi_rad: f64,
    ph: &mut M::Phase<f64>,
) {
    let c = M::TABLE_CHANNELS.len();
    match curve {
        PhaseCurve::Exact(f) => {
            for (i, v) in f(node.wrapped / n as f64).into_iter().take(c).enumerate() {
                ph[i] = v;
            }
        }
        PhaseCurve::Table(t) => {
            let (tn, w) = (t.nodes(), t.width());
            let p = node.wrapped * (tn / n) as f64;
            let i = p.floor();
            let f = p - i;
            let i0 = (i as usize) % tn;
            let i1 = (i0 + 1) % tn;
            for ch in 0..c {
                let a = t.values[i0 * w + ch];
                let b = t.values[i1 * w + ch];
                ph[ch] = a + f * (b - a);
            }
        }
    }
    let r = node.omega / w_ref;
    ph[c] = r * r * (TAU * node.wrapped / n as f64 + psi_rad).cos();
}

/// Samples of one mesh period.
#[derive(Debug, Clone, Copy)]
struct PeriodStats {
    samples: u64,
    x_min: f64,
    x_max: f64,
    sum: f64,
    sum_sq: f64,
    force_max: f64,
    loss: u64,
    back: u64,
    tau_first: f64,
    tau_last: f64,
}

impl PeriodStats {
    fn new(tau: f64) -> Self {
        PeriodStats {
            samples: 0,
            x_min: f64::INFINITY,
            x_max: f64::NEG_INFINITY,
            sum: 0.0,
            sum_sq: 0.0,
            force_max: 0.0,
            loss: 0,
            back: 0,
            tau_first: tau,
            tau_last: tau,
        }
    }
}

/// The periods and windows of a run: samples go to their period; a finished period past the
/// settling joins the last `window` periods, and every `hop`-th one closes a window.
struct Recorder {
    settle: u64,
    window: usize,
    hop: u64,
    load: f64,
    tau0: f64,
    x_ref: Option<f64>,
    period: Option<(u64, PeriodStats)>,
    ring: VecDeque<PeriodStats>,
    windows: Vec<RampWindow>,
}

impl Recorder {
    fn sample(&mut self, period: u64, tau: f64, x: f64, f: [f64; 2], profile: &SpeedProfile) {
        if period < self.settle {
            return;
        }
        match &self.period {
            Some((p, _)) if *p == period => {}
            _ => {
                self.finish(profile);
                self.period = Some((period, PeriodStats::new(tau)));
            }
        }
        let x_ref = *self.x_ref.get_or_insert(x);
        let (_, s) = self.period.as_mut().expect("a period is open");
        let d = x - x_ref;
        s.samples += 1;
        s.x_min = s.x_min.min(x);
        s.x_max = s.x_max.max(x);
        s.sum += d;
        s.sum_sq = d.mul_add(d, s.sum_sq);
        s.force_max = s.force_max.max(f[0]);
        s.loss += u64::from(f[0] == 0.0 && f[1] == 0.0);
        s.back += u64::from(f[1] < 0.0);
        s.tau_last = tau;
    }

    /// Close the open period (the last, partial one of a run is dropped by not calling this).
    fn finish(&mut self, profile: &SpeedProfile) {
        let Some((p, s)) = self.period.take() else {
            return;
        };
        self.ring.push_back(s);
        if self.ring.len() > self.window {
            self.ring.pop_front();
        }
        let done = p + 1 - self.settle;
        if self.ring.len() == self.window && (done - self.window as u64) % self.hop == 0 {
            let w = self.window_of(done - self.window as u64, profile);
            self.windows.push(w);
        }
    }

    fn window_of(&self, first_period: u64, profile: &SpeedProfile) -> RampWindow {
        let r = &self.ring;
        let n: u64 = r.iter().map(|s| s.samples).sum();
        let nf = n as f64;
        let m = r.iter().map(|s| s.sum).sum::<f64>() / nf;
        let sq = r.iter().map(|s| s.sum_sq).sum::<f64>() / nf;
        let t0 = r.front().expect("a full window").tau_first;
        let t1 = r.back().expect("a full window").tau_last;
        let tau = 0.5 * (t0 + t1);
        let force_max = r.iter().map(|s| s.force_max).fold(0.0, f64::max);
        RampWindow {
            first_period,
            tau_range: [t0 - self.tau0, t1 - self.tau0],
            tau: tau - self.tau0,
            omega: profile.omega_at(tau),
            x_min: r.iter().map(|s| s.x_min).fold(f64::INFINITY, f64::min),
            x_max: r.iter().map(|s| s.x_max).fold(f64::NEG_INFINITY, f64::max),
            mean: self.x_ref.unwrap_or(0.0) + m,
            rms: (sq - m * m).max(0.0).sqrt(),
            dynamic_factor: if self.load > 0.0 {
                force_max / self.load
            } else {
                0.0
            },
            contact_loss_fraction: r.iter().map(|s| s.loss).sum::<u64>() as f64 / nf,
            back_contact_fraction: r.iter().map(|s| s.back).sum::<u64>() as f64 / nf,
            samples: n,
        }
    }
}

/// The run of model `M` (the module docs' scheme).
fn run<M: Model>(spec: &RunupSpec) -> Result<RunupRun> {
    let profile = spec.profile.with_settling(spec.settle_tau())?;
    let (w_min, w_ref) = profile.omega_range();
    let s = spec.steps_per_period;
    let p_ref = TrajectoryParams {
        omega: w_ref,
        ..spec.params
    };
    let c = consts_in::<M, f64>(&p_ref);
    let hs = StepSizes::<f64>::new(w_ref, s);
    let clock = Clock::new(&profile, w_ref, &hs, s);
    let n = clock.n;
    let mut y = start_state::<M>(spec, &p_ref);
    let mut d = M::State::<f64>::splat(0.0);
    let mut rec = Recorder {
        settle: spec.settle_periods as u64,
        window: spec.window_periods as usize,
        hop: spec.hop_periods as u64,
        load: spec.params.load,
        tau0: spec.settle_tau(),
        x_ref: None,
        period: None,
        ring: VecDeque::new(),
        windows: Vec::new(),
    };
    // The steps that end by the profile's end (a relative 1e-12 over it for the rounding of
    // `T / h`, so that a ramp of P whole periods at a constant speed takes P S steps).
    let steps = (profile.duration_tau() / hs.h * (1.0 + 1e-12)).floor() as u64;
    let eval = |k: u64, ph: &mut M::Phase<f64>| {
        let node = clock.node(k);
        fill::<M>(&spec.curve, &node, n as usize, w_ref, spec.psi_rad, ph);
        node
    };
    let mut ph = [M::Phase::<f64>::splat(0.0); 3];
    let mut start = eval(0, &mut ph[2]);
    for j in 0..steps {
        ph[0] = ph[2];
        eval(2 * j + 1, &mut ph[1]);
        let end = eval(2 * j + 2, &mut ph[2]);
        let period = (start.unwrapped / n as f64).floor().max(0.0) as u64;
        let f = M::contact_forces(&c, &ph[0], &y);
        rec.sample(period, start.tau, y[0], f, &profile);
        rk4_step::<M, f64, false>(&mut y, &mut d, &c, &hs, &ph);
        check_bounded::<M>(&y, spec.divergence_bound, &end)?;
        start = end;
    }
    // The last period counts if the run reached the next one's first node.
    if (start.unwrapped / n as f64).floor() as u64 > rec.period.map_or(u64::MAX, |p| p.0) {
        rec.finish(&profile);
    }
    let jumps = find_jumps(&rec.windows, spec.window_periods, spec.hop_periods);
    Ok(RunupRun {
        windows: rec.windows,
        jumps,
        final_state: (0..M::State::<f64>::LEN).map(|i| y[i]).collect(),
        steps,
        step_tau: hs.h,
        omega_ref: w_ref,
        slowest_steps_per_period: s as f64 * w_ref / w_min,
        convergence: None,
    })
}

/// The start state: the given one or the model's.
fn start_state<M: Model>(spec: &RunupSpec, p: &TrajectoryParams) -> M::State<f64> {
    let mut y = M::initial_state(p);
    if let Some(v) = &spec.initial_state {
        for (i, x) in v.iter().enumerate().take(M::State::<f64>::LEN) {
            y[i] = *x;
        }
    }
    y
}

/// Divergence is an error naming where it happened.
fn check_bounded<M: Model>(y: &M::State<f64>, bound: f64, at: &Node) -> Result<()> {
    for i in 0..M::State::<f64>::LEN {
        if !(y[i].is_finite() && y[i].abs() <= bound) {
            return Err(Error::Numerical(format!(
                "runup: the {} model's {} left the divergence bound {bound} at tau = {} (w_h = \
                 {})",
                M::NAME,
                M::STATE_NAMES[i],
                crate::io::text::sig(at.tau, 6),
                crate::io::text::sig(at.omega, 6)
            )));
        }
    }
    Ok(())
}

/// A step of the envelope is a jump when it is at least this fraction of the run's envelope
/// range ...
pub const JUMP_FRACTION_OF_RANGE: f64 = 0.5;
/// ... and at least this fraction of the larger of the two envelopes.
pub const JUMP_FRACTION_OF_LEVEL: f64 = 0.1;

/// The jumps of the envelope `E = x_max - x_min` of `windows` (`window` periods long, one every
/// `hop`): with `r = ceil(window / hop)`, windows `k - r` and `k` cover disjoint periods, and
/// `Delta_k = E_k - E_k-r` is the step across period `k hop`. A jump is a `Delta_k` of at least
/// [`JUMP_FRACTION_OF_RANGE`] of the run's range of `E` and [`JUMP_FRACTION_OF_LEVEL`] of
/// `max(E_k, E_k-r)`, the largest `|Delta|` within `2r` windows on either side. It is placed
/// at the first window after `k - r` past the middle `(E_k-r + E_k) / 2`: at that window's
/// last sample for a rise (a window's envelope grows as soon as it holds one large period), at
/// its first for a fall (it shrinks only when it holds none).
pub fn find_jumps(windows: &[RampWindow], window: u32, hop: u32) -> Vec<RampJump> {
    let r = (window as usize).div_ceil(hop.max(1) as usize);
    let e: Vec<f64> = windows.iter().map(RampWindow::peak_to_peak).collect();
    if e.len() <= r {
        return Vec::new();
    }
    let (lo, hi) = e
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &v| {
            (a.min(v), b.max(v))
        });
    let delta = |k: usize| e[k] - e[k - r];
    let mut out = Vec::new();
    for k in r..e.len() {
        let dk = delta(k);
        let big = dk.abs() >= JUMP_FRACTION_OF_RANGE * (hi - lo)
            && dk.abs() >= JUMP_FRACTION_OF_LEVEL * e[k].max(e[k - r])
            && dk != 0.0;
        let peak = (k.saturating_sub(2 * r).max(r)..(k + 2 * r + 1).min(e.len()))
            .all(|i| delta(i).abs() < dk.abs() || (i >= k && delta(i).abs() <= dk.abs()));
        if !(big && peak) {
            continue;
        }
        let mid = 0.5 * (e[k - r] + e[k]);
        let rise = dk > 0.0;
        let i = (k - r + 1..=k)
            .find(|&i| if rise { e[i] >= mid } else { e[i] <= mid })
            .unwrap_or(k);
        let w = &windows[i];
        let tau = if rise { w.tau_range[1] } else { w.tau_range[0] };
        let omega = w.omega + (tau - w.tau) * omega_slope(windows, i);
        out.push(RampJump {
            tau,
            omega,
            peak_to_peak_before: e[k - r],
            peak_to_peak_after: e[k],
        });
    }
    out
}

/// `dw_h / dtau` at window `i` from its neighbours (0 for a single window).
fn omega_slope(windows: &[RampWindow], i: usize) -> f64 {
    let a = &windows[i.saturating_sub(1)];
    let b = &windows[(i + 1).min(windows.len() - 1)];
    if b.tau > a.tau {
        (b.omega - a.omega) / (b.tau - a.tau)
    } else {
        0.0
    }
}

/// The error of linear interpolation of a table, measured against the table at twice its
/// resolution (whose odd nodes are the curve at the midpoints between the coarse nodes).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InterpolationError {
    /// Nodes per mesh period of the interpolated table.
    pub nodes_per_period: usize,
    /// Largest absolute error of any channel at a midpoint.
    pub max_abs: f64,
    /// The channel where it is.
    pub max_channel: String,
    /// Mean absolute error over every channel and midpoint.
    pub mean_abs: f64,
    /// Largest absolute error of the drive-side total mesh stiffness (`kbar`, or the sum of
    /// the `kbar_j`) at a midpoint.
    pub max_abs_mesh_stiffness: f64,
    /// Its mean absolute error.
    pub mean_abs_mesh_stiffness: f64,
}

/// Measure the interpolation error of `coarse` against `fine` (the same channels at twice the
/// nodes: the midpoint values).
pub fn interpolation_error(coarse: &PhaseTable, fine: &PhaseTable) -> Result<InterpolationError> {
    let (n, w) = (coarse.nodes(), coarse.width());
    if fine.nodes() != 2 * n || fine.channels != coarse.channels {
        return Err(Error::Inconsistent(format!(
            "interpolation error: a table of {} nodes against one of {} (twice, the same \
             channels)",
            n,
            fine.nodes()
        )));
    }
    let drive: Vec<usize> = (0..w)
        .filter(|&c| {
            let s = coarse.channels[c].as_str();
            s == "kbar" || (s.starts_with("kbar_") && s != "kbar_back")
        })
        .collect();
    let (mut max_abs, mut max_c, mut sum) = (0.0_f64, 0, 0.0);
    let (mut kmax, mut ksum) = (0.0_f64, 0.0);
    for i in 0..n {
        let (a, b) = (i * w, ((i + 1) % n) * w);
        let mid = (2 * i + 1) * w;
        let mut ke = 0.0;
        for c in 0..w {
            let lerp = 0.5 * (coarse.values[a + c] + coarse.values[b + c]);
            let err = lerp - fine.values[mid + c];
            if err.abs() > max_abs {
                (max_abs, max_c) = (err.abs(), c);
            }
            sum += err.abs();
            if drive.contains(&c) {
                ke += err;
            }
        }
        kmax = kmax.max(ke.abs());
        ksum += ke.abs();
    }
    Ok(InterpolationError {
        nodes_per_period: n,
        max_abs,
        max_channel: coarse.channels[max_c].clone(),
        mean_abs: sum / (n * w) as f64,
        max_abs_mesh_stiffness: kmax,
        mean_abs_mesh_stiffness: ksum / n as f64,
    })
}
