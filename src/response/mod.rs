//! Frequency-response curves with up and down sweeps (issue 10): a parameter (`w_h` by default,
//! also the load or the damping) is stepped up and then down, every chain carrying its state
//! from one value to the next, so the branches of a softening or hardening resonance, their
//! jumps and the hysteresis band between them appear (Kahraman & Singh 1990: backlash gives
//! jumps between coexisting steady states when the sweep direction changes).
//!
//! Many chains (the other axes: loads, wear or relief states) run side by side: at each value
//! of the sweep one ensemble solve on the backend advances every chain by `periods` mesh
//! periods from the state it ended the previous value in. Each value's record (after its
//! `transient` periods) gives the RMS (about the mean) and peak-to-peak of the dynamic
//! transmission error `x`, the dynamic factor (largest drive-side mesh force over the static
//! force `F_m`), the fractions of the record with no pair loaded (contact loss) and with the back
//! flanks in contact, and the class and period.
//!
//! The statistics are reduced inside the integrator (CPU driver and WGSL driver alike,
//! `backend::stat`) at the series samples of `x` (`series_samples_per_period` samples per mesh
//! period, at RK4 nodes, where the phase channels are tabulated exactly), so no series is
//! stored or read back (`keep_series = false`): the peak of
//! a smooth response between samples is underestimated by at most `1 - cos(pi / ssp)`
//! (0.12 % at 64 samples per period, the default).

pub mod inputs;
pub mod runup;
pub mod runup_profile;

use crate::analysis::{classify, Regime};
use crate::backend::{Backend, EnsembleSolution, TrajectoryStatus};
use crate::dynamics::TrajectoryParams;
use crate::dynamics::{EnsembleProblem, IntegrationSettings, ModelKind, PhaseTable};
use crate::error::{Error, Result};
use serde::Serialize;

/// The parameter a response sweep steps.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum SweptParam {
    /// Mesh frequency ratio `w_h`.
    Omega,
    /// Mean load `F_m`.
    Load,
    /// Damping ratio `xi`.
    Damping,
}

impl SweptParam {
    /// The name on the command line and in the JSON (`omega`, `load`, `damping`).
    pub fn name(self) -> &'static str {
        match self {
            SweptParam::Omega => "omega",
            SweptParam::Load => "load",
            SweptParam::Damping => "damping",
        }
    }

    /// Parse a name.
    pub fn parse(s: &str) -> Result<Self> {
        match s.trim() {
            "omega" => Ok(SweptParam::Omega),
            "load" => Ok(SweptParam::Load),
            "damping" => Ok(SweptParam::Damping),
            other => Err(Error::invalid(
                "--sweep",
                format!("`{other}`"),
                "omega, load or damping (the parameter a response sweep steps)",
            )),
        }
    }

    fn set(self, p: &mut TrajectoryParams, v: f64) {
        match self {
            SweptParam::Omega => p.omega = v,
            SweptParam::Load => p.load = v,
            SweptParam::Damping => p.damping = v,
        }
    }
}

/// Direction of a sweep.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "lowercase")]
pub enum Direction {
    /// Increasing values.
    Up,
    /// Decreasing values.
    Down,
}

/// What to sweep.
#[derive(Debug, Clone)]
pub struct ResponseSpec {
    /// The model.
    pub model: ModelKind,
    /// The phase tables the chains use.
    pub tables: Vec<PhaseTable>,
    /// Forcing phase `psi`, rad.
    pub psi_rad: f64,
    /// The stepped parameter.
    pub param: SweptParam,
    /// Its values, strictly increasing (the up sweep; the down sweep runs them backwards).
    pub values: Vec<f64>,
    /// One entry per chain: its fixed parameters, table and initial state (the swept field is
    /// overwritten at each value).
    pub chains: Vec<TrajectoryParams>,
    /// Integration at each value: `periods` mesh periods (from the carried state), of which
    /// `transient` settle before anything is recorded.
    pub settings: IntegrationSettings,
}

/// Most values of one response sweep (each is integrated twice, up and down, per chain; a
/// basin map's side is capped at 4096 for the same reason).
pub const MAX_VALUES: u64 = 10_000;

/// Most (value, chain) steps of one response: the result holds two records per step.
pub const MAX_STEPS: u64 = 1_000_000;

/// Refuse a sweep of `values` values over `chains` chains that exceeds [`MAX_VALUES`] or
/// [`MAX_STEPS`], before anything is allocated for it.
pub fn check_size(values: u64, chains: usize) -> Result<()> {
    if values > MAX_VALUES {
        return Err(Error::invalid(
            "--sweep N",
            values,
            format!("integer in [2, {MAX_VALUES}] for a response curve"),
        ));
    }
    let steps = values.saturating_mul(chains as u64);
    if steps > MAX_STEPS {
        return Err(Error::invalid(
            "--sweep N x chains (--loads x --wear-cycles)",
            format!("{values} x {chains}"),
            format!("<= {MAX_STEPS} steps"),
        ));
    }
    Ok(())
}

impl ResponseSpec {
    /// Check the sweep and the settings.
    pub fn validate(&self) -> Result<()> {
        check_size(self.values.len() as u64, self.chains.len())?;
        if self.values.len() < 2 {
            return Err(Error::invalid(
                "--sweep",
                format!("{} value(s)", self.values.len()),
                "at least 2 values (a response curve needs a sweep)",
            ));
        }
        if let Some(w) = self
            .values
            .windows(2)
            .find(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
        {
            return Err(Error::invalid(
                "--sweep",
                format!("{} then {}", w[0], w[1]),
                "strictly increasing values",
            ));
        }
        if self.chains.is_empty() {
            return Err(Error::invalid("chains", 0, "at least one"));
        }
        if self.settings.recorded_periods() == 0 || self.settings.series_samples_per_period == 0 {
            return Err(Error::invalid(
                "--periods / --transient",
                format!("{} / {}", self.settings.periods, self.settings.transient),
                "recorded periods (periods - transient >= 1) and a recorded series",
            ));
        }
        Ok(())
    }
}

/// The response of one chain at one value.
#[derive(Debug, Clone, Serialize)]
pub struct ResponseStep {
    /// The swept value.
    pub value: f64,
    /// Sweep direction.
    pub direction: Direction,
    /// Chain index.
    pub chain: usize,
    /// Mean of `x` over the record.
    pub mean: f64,
    /// RMS of `x` about its mean.
    pub rms: f64,
    /// Peak-to-peak of `x`.
    pub peak_to_peak: f64,
    /// Largest drive-side mesh force over the static force `F_m` (0 when `F_m <= 0`).
    pub dynamic_factor: f64,
    /// Fraction of the record with no pair loaded (neither flank side in contact).
    pub contact_loss_fraction: f64,
    /// Fraction of the record with the back flanks in contact.
    pub back_contact_fraction: f64,
    /// Class label (`periodic`, `chaotic`, ...).
    pub class: String,
    /// Period, when periodic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period: Option<u32>,
}

/// A discontinuity of a quantity between neighbouring values of one branch.
#[derive(Debug, Clone, Serialize)]
pub struct Jump {
    /// Sweep direction of the branch.
    pub direction: Direction,
    /// Chain index.
    pub chain: usize,
    /// The value before the jump (in sweep order).
    pub from: f64,
    /// The value after it.
    pub to: f64,
    /// `rms`, `peak_to_peak` or `dynamic_factor`.
    pub quantity: String,
    /// The quantity before and after.
    pub before: f64,
    /// After.
    pub after: f64,
}

/// An interval of the swept parameter where the up and down branches differ.
#[derive(Debug, Clone, Serialize)]
pub struct Hysteresis {
    /// Chain index.
    pub chain: usize,
    /// First value of the interval.
    pub from: f64,
    /// Last value of the interval.
    pub to: f64,
    /// Largest difference of the RMS between the branches in it.
    pub max_rms_difference: f64,
}

/// A whole response computation.
#[derive(Debug, Clone, Serialize)]
pub struct ResponseResult {
    /// The stepped parameter.
    pub parameter: SweptParam,
    /// Every chain's response at every value, up then down.
    pub steps: Vec<ResponseStep>,
    /// Jumps found on each branch.
    pub jumps: Vec<Jump>,
    /// Where the branches differ.
    pub hysteresis: Vec<Hysteresis>,
}

/// A jump: the quantity's change to the next value is more than [`JUMP_FACTOR`] times the
/// larger of its neighbouring changes and more than [`JUMP_MIN_RELATIVE`] of the branch's range.
pub const JUMP_FACTOR: f64 = 4.0;
/// See [`JUMP_FACTOR`].
pub const JUMP_MIN_RELATIVE: f64 = 0.05;
/// Branches differ where their RMS differs by more than this fraction of the larger RMS range.
pub const HYSTERESIS_RELATIVE: f64 = 0.05;

/// Run the up and down sweeps of `spec` on `backend`.
pub fn response(spec: &ResponseSpec, backend: &dyn Backend) -> Result<ResponseResult> {
    spec.validate()?;
    let mut steps = Vec::new();
    for direction in [Direction::Up, Direction::Down] {
        let order: Vec<usize> = match direction {
            Direction::Up => (0..spec.values.len()).collect(),
            Direction::Down => (0..spec.values.len()).rev().collect(),
        };
        // Each chain's whole state (any model dimension), carried from value to value.
        let start: Vec<Vec<f64>> = spec
            .chains
            .iter()
            .map(|c| spec.model.initial_state(c))
            .collect();
        let mut state = start.clone();
        for &k in &order {
            let v = spec.values[k];
            let trajectories: Vec<TrajectoryParams> = spec
                .chains
                .iter()
                .map(|c| {
                    let mut p = *c;
                    spec.param.set(&mut p, v);
                    p
                })
                .collect();
            let problem = EnsembleProblem {
                model: spec.model,
                // Compact: the statistics are reduced in the integrator, no series comes back.
                settings: IntegrationSettings {
                    keep_series: false,
                    ..spec.settings.clone()
                },
                psi_rad: spec.psi_rad,
                tables: spec.tables.clone(),
                trajectories,
                initial_states: Some(state.concat()),
            };
            let sol = backend.solve(&problem, &|_| {})?;
            for (i, carried) in state.iter_mut().enumerate() {
                let st = step_of(&problem, &sol, i, v, direction)?;
                steps.push(ResponseStep { chain: i, ..st });
                *carried = if sol.status[i] == TrajectoryStatus::Diverged {
                    // A diverged chain restarts from its initial state at the next value.
                    start[i].clone()
                } else {
                    sol.final_state[i].clone()
                };
            }
        }
    }
    let jumps = find_jumps(&steps, spec.chains.len());
    let hysteresis = find_hysteresis(&steps, spec.chains.len());
    Ok(ResponseResult {
        parameter: spec.param,
        steps,
        jumps,
        hysteresis,
    })
}

/// The statistics of trajectory `i`.
fn step_of(
    problem: &EnsembleProblem,
    sol: &EnsembleSolution,
    i: usize,
    value: f64,
    direction: Direction,
) -> Result<ResponseStep> {
    let c = classify(sol, i, problem);
    let mut st = ResponseStep {
        value,
        direction,
        chain: i,
        mean: 0.0,
        rms: 0.0,
        peak_to_peak: 0.0,
        dynamic_factor: 0.0,
        contact_loss_fraction: 0.0,
        back_contact_fraction: 0.0,
        class: c.label(),
        period: c.period,
    };
    if c.regime == Regime::Diverged || sol.status[i] == TrajectoryStatus::Diverged {
        return Ok(st);
    }
    // The integrator's reduction over the recorded window (`backend::stat`): nothing of the
    // series is read back.
    let Some(sum) = sol.summary_of(i) else {
        return Err(Error::Inconsistent(format!(
            "response: no statistics for trajectory {i} (no series window)"
        )));
    };
    st.mean = sum.mean;
    st.rms = sum.rms;
    st.peak_to_peak = sum.peak_to_peak();
    let load = problem.trajectories[i].load;
    st.dynamic_factor = if load > 0.0 {
        sum.force_max / load
    } else {
        0.0
    };
    st.contact_loss_fraction = sum.contact_loss_fraction;
    st.back_contact_fraction = sum.back_contact_fraction;
    if !(st.rms.is_finite() && st.peak_to_peak.is_finite() && st.dynamic_factor.is_finite()) {
        return Err(Error::Numerical(format!(
            "response: non-finite statistics at {value} (trajectory {i})"
        )));
    }
    Ok(st)
}

/// The steps of one chain's branch in sweep order.
fn branch(steps: &[ResponseStep], chain: usize, d: Direction) -> Vec<&ResponseStep> {
    steps
        .iter()
        .filter(|s| s.chain == chain && s.direction == d)
        .collect()
}

fn find_jumps(steps: &[ResponseStep], chains: usize) -> Vec<Jump> {
    let mut out = Vec::new();
    for chain in 0..chains {
        for d in [Direction::Up, Direction::Down] {
            let b = branch(steps, chain, d);
            for (name, q) in [
                (
                    "rms",
                    &(|s: &ResponseStep| s.rms) as &dyn Fn(&ResponseStep) -> f64,
                ),
                ("peak_to_peak", &|s: &ResponseStep| s.peak_to_peak),
                ("dynamic_factor", &|s: &ResponseStep| s.dynamic_factor),
            ] {
                let v: Vec<f64> = b.iter().map(|s| q(s)).collect();
                let range = v.iter().copied().fold(f64::NEG_INFINITY, f64::max)
                    - v.iter().copied().fold(f64::INFINITY, f64::min);
                let dv: Vec<f64> = v.windows(2).map(|w| (w[1] - w[0]).abs()).collect();
                for k in 0..dv.len() {
                    let left = if k > 0 { dv[k - 1] } else { 0.0 };
                    let right = dv.get(k + 1).copied().unwrap_or(0.0);
                    if dv[k] > JUMP_FACTOR * left.max(right) && dv[k] > JUMP_MIN_RELATIVE * range {
                        out.push(Jump {
                            direction: d,
                            chain,
                            from: b[k].value,
                            to: b[k + 1].value,
                            quantity: name.into(),
                            before: v[k],
                            after: v[k + 1],
                        });
                    }
                }
            }
        }
    }
    out
}

fn find_hysteresis(steps: &[ResponseStep], chains: usize) -> Vec<Hysteresis> {
    let mut out = Vec::new();
    for chain in 0..chains {
        let up = branch(steps, chain, Direction::Up);
        let mut down = branch(steps, chain, Direction::Down);
        down.reverse();
        let range = |b: &[&ResponseStep]| {
            b.iter().map(|s| s.rms).fold(f64::NEG_INFINITY, f64::max)
                - b.iter().map(|s| s.rms).fold(f64::INFINITY, f64::min)
        };
        let tol = HYSTERESIS_RELATIVE * range(&up).max(range(&down)).max(1e-12);
        let mut open: Option<Hysteresis> = None;
        for (u, d) in up.iter().zip(&down) {
            let diff = (u.rms - d.rms).abs();
            if diff > tol {
                let h = open.get_or_insert(Hysteresis {
                    chain,
                    from: u.value,
                    to: u.value,
                    max_rms_difference: 0.0,
                });
                h.to = u.value;
                h.max_rms_difference = h.max_rms_difference.max(diff);
            } else if let Some(h) = open.take() {
                out.push(h);
            }
        }
        if let Some(h) = open {
            out.push(h);
        }
    }
    out
}
