//! One trajectory, end to end: build the problem from a stiffness curve and parameters, solve
//! it on the CPU in f64, analyse it, optionally rerun at `2S` to make step-size sensitivity
//! visible, and write its CSV files and four plots (time history, phase portrait with the
//! Poincaré points, Poincaré map, log spectrum). `gearwear simulate` and the eight cases of
//! `gearwear reproduce` both go through here.

use crate::analysis::{self, Regime, TrajectoryAnalysis};
use crate::backend::cpu::CpuBackend;
use crate::backend::{Backend, EnsembleSolution, TrajectoryStatus};
use crate::config::Config;
use crate::contact::{PairPhase, UnitTipRelief};
use crate::dynamics::model::{consts_in, with_model, Model, SVec};
use crate::dynamics::phase::{node_rows, phase_at};
use crate::dynamics::rk4::{rk4_step, StepSizes};
use crate::dynamics::StiffnessRepresentation;
use crate::dynamics::{forcing_nodes, ModelKind, PhaseTable};
use crate::dynamics::{EnsembleProblem, IntegrationSettings, StiffnessNodes, TrajectoryParams};
use crate::error::{Error, Result};
use crate::fourier::FourierSeries;
use crate::io::csv::{Cell, CsvTable};
use crate::report::plot::Plot;
use crate::stiffness::NormalisedStiffness;
use serde::Serialize;
use std::path::{Path, PathBuf};
use std::sync::Arc;

/// The phase inputs of a model over one mesh period, from any source (the gear physics at a
/// wear state, a truncated Fourier series, a user's file, the per-pair contact data), that can
/// be tabulated at any `S`: for the study model the normalised mesh stiffness `kbar(Y)`, for
/// the pair-wise model the back-side stiffness and each pair slot's stiffness and deviation
/// (the channels of [`crate::dynamics::ModelKind::table_channels`]).
#[derive(Clone)]
pub struct StiffnessCurve {
    /// Where it came from, in words (`study pair, 2e6 cycles, 10 harmonics`).
    pub label: String,
    /// The model whose channels this curve gives.
    pub model: ModelKind,
    /// The channels `channels` computes, in order: a superset of the model's
    /// (`ModelKind::table_channels`); [`StiffnessCurve::table`] picks the model's by name.
    provides: &'static [&'static str],
    channels: Arc<dyn Fn(f64) -> Vec<f64> + Send + Sync>,
    kbar: Arc<dyn Fn(f64) -> f64 + Send + Sync>,
}

impl std::fmt::Debug for StiffnessCurve {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StiffnessCurve")
            .field("label", &self.label)
            .finish()
    }
}

impl StiffnessCurve {
    /// A study-model curve from a function `kbar(Y)` of the mesh phase `Y` in `[0, 1)`.
    pub fn from_fn(
        label: impl Into<String>,
        kbar: impl Fn(f64) -> f64 + Send + Sync + 'static,
    ) -> Self {
        let kbar: Arc<dyn Fn(f64) -> f64 + Send + Sync> = Arc::new(kbar);
        let k2 = kbar.clone();
        StiffnessCurve {
            label: label.into(),
            model: ModelKind::Study,
            provides: &["kbar"],
            channels: Arc::new(move |y| vec![k2(y)]),
            kbar,
        }
    }

    /// The per-pair curve from the per-pair contact data (the pair-wise model's, fed to any
    /// model with per-pair inputs by [`StiffnessCurve::with_model`]): back-side stiffness, then
    /// `(kbar_j, ebar_j)` for the three slots (slots the pair does not use are 0), then the
    /// separation per um of tip relief `rbar_j` of each slot (0 without `relief`), then the
    /// signed friction arms `farm1_j`, `farm2_j` ([`PairPhase::friction_arms`]) and the signs
    /// `fsign_j` ([`PairPhase::friction_sign`]): the channels of [`PER_PAIR_CHANNELS`].
    pub fn pairwise(
        label: impl Into<String>,
        phase: PairPhase,
        relief: Option<UnitTipRelief>,
    ) -> Result<Self> {
        use crate::dynamics::model::pairwise::SLOTS;
        if phase.slots() > SLOTS {
            return Err(Error::invalid(
                "contact ratio",
                format!("{} pairs in contact", phase.slots()),
                format!("at most {SLOTS} pairs for the pair-wise model"),
            ));
        }
        let phase = Arc::new(phase);
        let p2 = phase.clone();
        Ok(StiffnessCurve {
            label: label.into(),
            model: ModelKind::Pairwise,
            provides: PER_PAIR_CHANNELS,
            channels: Arc::new(move |y| {
                let mut v = vec![phase.back_kbar(y)];
                for j in 0..SLOTS {
                    let (k, e) = if j < phase.slots() {
                        phase.eval(j, y)
                    } else {
                        (0.0, 0.0)
                    };
                    v.push(k);
                    v.push(e);
                }
                for j in 0..SLOTS {
                    v.push(match &relief {
                        Some(r) if j < phase.slots() => r.eval(j, y),
                        _ => 0.0,
                    });
                }
                let arms: Vec<(f64, f64)> = (0..SLOTS).map(|j| phase.friction_arms(j, y)).collect();
                v.extend(arms.iter().map(|a| a.0));
                v.extend(arms.iter().map(|a| a.1));
                v.extend((0..SLOTS).map(|j| phase.friction_sign(j, y)));
                v
            }),
            kbar: Arc::new(move |y| (0..p2.slots()).map(|j| p2.eval(j, y).0).sum()),
        })
    }

    /// The same curve fed to another model whose table channels it provides (the per-pair
    /// curve for the friction and multi-DOF models, a mesh curve for the linear one).
    pub fn with_model(mut self, model: ModelKind) -> Result<Self> {
        if let Some(missing) = model
            .table_channels()
            .iter()
            .find(|c| !self.provides.contains(c))
        {
            return Err(Error::invalid(
                "model",
                model,
                format!(
                    "a model with the channels of {} (the {model} model reads {missing})",
                    self.model
                ),
            ));
        }
        self.model = model;
        Ok(self)
    }

    /// The model's phase table at `S` steps per period: the model's channels, by name, of
    /// those the curve provides.
    pub fn table(&self, steps_per_period: u32) -> Result<PhaseTable> {
        let want = self.model.table_channels();
        let pick: Vec<usize> = want
            .iter()
            .map(|c| self.provides.iter().position(|p| p == c))
            .collect::<Option<_>>()
            .ok_or_else(|| {
                Error::Inconsistent(format!(
                    "stiffness curve: the {} model's channels {want:?} are not all in {:?}",
                    self.model, self.provides
                ))
            })?;
        let all = &*self.channels;
        if pick.iter().enumerate().all(|(i, &p)| i == p) && pick.len() == self.provides.len() {
            return PhaseTable::from_fn(steps_per_period, want, all);
        }
        PhaseTable::from_fn(steps_per_period, want, |y| {
            let v = all(y);
            pick.iter().map(|&p| v[p]).collect()
        })
    }

    /// A truncated Fourier series (the study's representation and the `--stiffness` file format).
    pub fn from_fourier(label: impl Into<String>, series: FourierSeries) -> Self {
        Self::from_fn(label, move |y| series.eval(y))
    }

    /// The drive-side mesh stiffness `kbar` at mesh phase `y` (for the pair-wise model the sum
    /// over the slots in contact).
    pub fn eval(&self, y: f64) -> f64 {
        (self.kbar)(y)
    }

    /// Tabulate at the `2S` RK4 nodes.
    pub fn nodes(&self, steps_per_period: u32) -> Result<StiffnessNodes> {
        StiffnessNodes::from_fn(steps_per_period, |y| self.eval(y))
    }
}

/// The channels the per-pair curve ([`StiffnessCurve::pairwise`]) provides: every per-pair
/// model's, by name (the pair-wise and multi-DOF models read the first ten, the friction
/// model the first sixteen, the planar model all: `fsign_j` is the regularised sign of slot
/// `j`'s sliding velocity, [`PairPhase::friction_sign`]).
pub const PER_PAIR_CHANNELS: &[&str] = &[
    "kbar_back",
    "kbar_0",
    "ebar_0",
    "kbar_1",
    "ebar_1",
    "kbar_2",
    "ebar_2",
    "rbar_0",
    "rbar_1",
    "rbar_2",
    "farm1_0",
    "farm1_1",
    "farm1_2",
    "farm2_0",
    "farm2_1",
    "farm2_2",
    "fsign_0",
    "fsign_1",
    "fsign_2",
];

/// The study pair's normalised stiffness after `cycles` wear cycles (0: unworn) from the gear
/// physics ([`crate::stiffness::unworn`], [`crate::wear::worn`]; worn curves are normalised
/// by the unworn `K_m`), as the truncated Fourier series of `harmonics` terms or the exact
/// curve. Returns the curve and the physics' normalised stiffness (for its reduction).
pub fn study_stiffness(
    config: &Config,
    cycles: f64,
    representation: StiffnessRepresentation,
    harmonics: usize,
) -> Result<(StiffnessCurve, NormalisedStiffness)> {
    crate::error::check_range("--wear-cycles", cycles, 0.0, 1e12)?;
    let ns = if cycles > 0.0 {
        crate::wear::worn(config, cycles)?
    } else {
        crate::stiffness::unworn(config)?
    };
    Ok((curve_of(&ns, cycles, representation, harmonics)?, ns))
}

/// The stiffness curve `model` integrates for `config` after `cycles` wear cycles, from what
/// the model takes ([`crate::dynamics::model::Model::INPUTS`]): one mesh stiffness (the
/// [`study_stiffness`] curve in the configured representation) or the per-pair tables
/// ([`pairwise_stiffness`]), fed to `model`. The one place the commands turn a model and a
/// wear state into tables.
pub fn model_stiffness(config: &Config, model: ModelKind, cycles: f64) -> Result<StiffnessCurve> {
    use crate::dynamics::model::StiffnessInput;
    let d = &config.dynamics;
    let curve = match model.inputs().stiffness {
        StiffnessInput::Mesh => study_stiffness(config, cycles, d.stiffness, d.harmonics)?.0,
        StiffnessInput::PerPair => pairwise_stiffness(config, cycles)?.0,
    };
    curve.with_model(model)
}

/// The pair-wise model's curve of the configured pair after `cycles` wear cycles (0: unworn):
/// the per-pair stiffness and deviations (wear, the configured modifications and measured
/// profiles) of [`PairPhase::build`] at the configured samples per period, and the mean
/// stiffness reduction of that wear state (percent).
pub fn pairwise_stiffness(config: &Config, cycles: f64) -> Result<(StiffnessCurve, f64)> {
    crate::error::check_range("--wear-cycles", cycles, 0.0, 1e12)?;
    let m = config.stiffness.samples_per_period;
    let (phase, reduction, wear) = if cycles > 0.0 {
        let sev = crate::wear::severity(config.wear.wear_coefficient_m2_per_n, cycles);
        let run = crate::wear::depth::run_to_severity(config, sev)?;
        let w = crate::wear::tooth_wear(run.pair(), run.state());
        let phase = PairPhase::build(config, Some([&w[0], &w[1]]), m)?;
        let max_um = 1e6 * w[0].max_depth_m().max(w[1].max_depth_m());
        (
            phase,
            run.reduction_percent(),
            format!("{cycles:.3e} cycles (max wear depth {max_um:.2} µm)"),
        )
    } else {
        (
            PairPhase::build(config, None, m)?,
            0.0,
            "unworn".to_string(),
        )
    };
    let label = format!(
        "study pair, {wear}, pair-wise contact model (l = {:.2} µm)",
        1e6 * phase.reference_length_m()
    );
    let relief = UnitTipRelief::build(config)?;
    Ok((StiffnessCurve::pairwise(label, phase, relief)?, reduction))
}

/// The curve the integrators see for a physics stiffness `ns` (labelled with `cycles`).
pub fn curve_of(
    ns: &NormalisedStiffness,
    cycles: f64,
    representation: StiffnessRepresentation,
    harmonics: usize,
) -> Result<StiffnessCurve> {
    let wear = if cycles > 0.0 {
        format!(
            "{cycles:.3e} cycles, stiffness reduction {:.3} %",
            ns.reduction_percent
        )
    } else {
        "unworn".to_string()
    };
    Ok(match representation {
        StiffnessRepresentation::Fourier => {
            if harmonics == 0 || harmonics > 1000 {
                return Err(Error::invalid(
                    "harmonics",
                    harmonics,
                    "integer in [1, 1000]",
                ));
            }
            let f = ns.fourier(harmonics);
            StiffnessCurve::from_fourier(
                format!(
                    "study pair, {wear}, Fourier series with {} harmonics",
                    f.harmonics
                ),
                f,
            )
        }
        StiffnessRepresentation::Exact => {
            let ns = ns.clone();
            StiffnessCurve::from_fn(
                format!("study pair, {wear}, exact potential-energy curve"),
                move |y| ns.eval_exact(y),
            )
        }
    })
}

/// A user's normalised stiffness: a Fourier JSON file (`{harmonics, a0, cos, sin, ...}`, the
/// format `gearwear stiffness --json` writes under `fourier`), read by
/// [`FourierSeries::read`], which checks its shape and values.
pub fn file_stiffness(path: &Path) -> Result<StiffnessCurve> {
    let f = FourierSeries::read(path)?;
    Ok(StiffnessCurve::from_fourier(
        format!(
            "Fourier file {} ({} harmonics)",
            path.display(),
            f.harmonics
        ),
        f,
    ))
}

/// What to simulate: one trajectory's parameters, the integration settings, the stiffness.
#[derive(Debug, Clone)]
pub struct SimulationSpec {
    /// Model parameters (`stiffness_index` is ignored).
    pub params: TrajectoryParams,
    /// Phase `psi` of the internal excitation, rad.
    pub psi_rad: f64,
    /// Integration settings (precision f64 for `simulate`).
    pub settings: IntegrationSettings,
    /// The stiffness.
    pub stiffness: StiffnessCurve,
}

/// Step-size sensitivity: the same trajectory rerun with twice the steps per period.
#[derive(Debug, Clone, Serialize)]
pub struct Convergence {
    /// `S` of the main run.
    pub steps_per_period: u32,
    /// `2S`.
    pub steps_per_period_doubled: u32,
    /// Label (`periodic-1`, `chaotic`, ...) at `S`.
    pub class: String,
    /// Label at `2S`.
    pub class_doubled: String,
    /// Lyapunov exponent per period at `2S`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_per_period_doubled: Option<f64>,
    /// Dominant frequency at `2S`, in units of `w_h`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dominant_frequency_ratio_doubled: Option<f64>,
    /// Largest difference between the last Poincaré points of the two runs (max norm), when
    /// both are periodic with the same period: the step error of the orbit itself.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub poincare_difference: Option<f64>,
    /// True when regime and period agree.
    pub unchanged: bool,
}

/// A solved, analysed trajectory.
#[derive(Debug, Clone)]
pub struct Simulation {
    /// What was run.
    pub spec: SimulationSpec,
    /// The problem as solved (one trajectory).
    pub problem: EnsembleProblem,
    /// The backend's result.
    pub solution: EnsembleSolution,
    /// Its analysis.
    pub analysis: TrajectoryAnalysis,
    /// The `2S` rerun, when asked for.
    pub convergence: Option<Convergence>,
}

/// Build the one-trajectory problem of `spec` at `S = steps_per_period`.
pub fn problem_at(spec: &SimulationSpec, steps_per_period: u32) -> Result<EnsembleProblem> {
    let settings = IntegrationSettings {
        steps_per_period,
        ..spec.settings.clone()
    };
    let table = spec.stiffness.table(steps_per_period)?;
    let problem = EnsembleProblem::single_of(
        spec.stiffness.model,
        settings,
        spec.psi_rad,
        table,
        spec.params,
    );
    problem.validate()?;
    Ok(problem)
}

/// Solve and analyse `spec` on the CPU; with `check_convergence`, rerun at `2S` and compare.
pub fn simulate(spec: &SimulationSpec, check_convergence: bool) -> Result<Simulation> {
    simulate_on(spec, check_convergence, &CpuBackend::new())
}

/// [`simulate`] on any backend (the problem and the analysis are the same; the GPU gives its
/// own precision's bits).
pub fn simulate_on(
    spec: &SimulationSpec,
    check_convergence: bool,
    backend: &dyn Backend,
) -> Result<Simulation> {
    let problem = problem_at(spec, spec.settings.steps_per_period)?;
    let solution = backend.solve(&problem, &|_| {})?;
    let analysis = analysis::analyse(&solution, 0, &problem);
    let convergence = if check_convergence {
        let s2 = spec
            .settings
            .steps_per_period
            .checked_mul(2)
            .ok_or_else(|| {
                Error::invalid(
                    "steps_per_period",
                    spec.settings.steps_per_period,
                    "small enough to double",
                )
            })?;
        let p2 = problem_at(spec, s2)?;
        let sol2 = backend.solve(&p2, &|_| {})?;
        let a2 = analysis::analyse(&sol2, 0, &p2);
        let c1 = &analysis.classification;
        let c2 = &a2.classification;
        let unchanged = c1.regime == c2.regime && c1.period == c2.period;
        let poincare_difference = match (
            c1.regime,
            c2.regime,
            analysis.poincare.last(),
            a2.poincare.last(),
        ) {
            (Regime::Periodic, Regime::Periodic, Some(a), Some(b)) if c1.period == c2.period => {
                // The same orbit may be recorded at a different point of its n-cycle: take the
                // nearest of the last n points.
                let n = c2.period.unwrap_or(1) as usize;
                let k = a2.poincare.len();
                a2.poincare[k.saturating_sub(n)..]
                    .iter()
                    .map(|q| (a[0] - q[0]).abs().max((a[1] - q[1]).abs()))
                    .fold(None, |m: Option<f64>, d| Some(m.map_or(d, |m| m.min(d))))
                    .or(Some((a[0] - b[0]).abs().max((a[1] - b[1]).abs())))
            }
            _ => None,
        };
        Some(Convergence {
            steps_per_period: spec.settings.steps_per_period,
            steps_per_period_doubled: s2,
            class: c1.label(),
            class_doubled: c2.label(),
            lyapunov_per_period_doubled: c2.lyapunov_per_period,
            dominant_frequency_ratio_doubled: c2.dominant_frequency_ratio,
            poincare_difference,
            unchanged,
        })
    } else {
        None
    };
    Ok(Simulation {
        spec: spec.clone(),
        problem,
        solution,
        analysis,
        convergence,
    })
}

/// Re-integrate `periods` mesh periods from Poincaré point `start` (a whole state at phase 0)
/// with the shared f64 RK4 step, recording `(tau, x, x')` at every `every`-th step (tau counted
/// from the start point). In f64 this retraces the backend's own trajectory step for step.
pub fn continuation(
    problem: &EnsembleProblem,
    i: usize,
    start: &[f64],
    periods: u32,
    every: u32,
) -> Vec<[f64; 3]> {
    with_model!(problem.model, M => continuation_of::<M>(problem, i, start, periods, every))
}

fn continuation_of<M: Model>(
    problem: &EnsembleProblem,
    i: usize,
    start: &[f64],
    periods: u32,
    every: u32,
) -> Vec<[f64; 3]> {
    let p = &problem.trajectories[i];
    let s = problem.settings.steps_per_period;
    let forcing = forcing_nodes(s, problem.psi_rad);
    let rows = node_rows::<f64>(&problem.tables[p.stiffness_index as usize], &forcing);
    let phase = |node: usize| phase_at::<M>(&rows, node);
    let c = consts_in::<M, f64>(p);
    let hs = StepSizes::<f64>::new(p.omega, s);
    let h = p.mesh_period_tau() / s as f64;
    let every = every.max(1) as usize;
    let mut y = M::State::<f64>::splat(0.0);
    for (k, v) in start.iter().enumerate().take(M::State::<f64>::LEN) {
        y[k] = *v;
    }
    let mut d = y;
    let mut out = vec![[0.0, y[0], y[1]]];
    for n in 0..(periods as usize * s as usize) {
        let j = n % s as usize;
        let ph = [phase(2 * j), phase(2 * j + 1), phase(2 * j + 2)];
        rk4_step::<M, f64, false>(&mut y, &mut d, &c, &hs, &ph);
        if !(y[0].is_finite() && y[1].is_finite()) {
            break;
        }
        if (n + 1) % every == 0 {
            out.push([(n + 1) as f64 * h, y[0], y[1]]);
        }
    }
    out
}

/// Periods shown in the time-history and phase-portrait plots (the last ones recorded).
pub const PLOT_PERIODS: u32 = 60;

/// The files [`write_trajectory`] writes, relative to its directory, with `prefix`.
pub fn file_names(prefix: &str) -> [String; 8] {
    [
        format!("{prefix}time_history.csv"),
        format!("{prefix}phase_portrait.csv"),
        format!("{prefix}poincare.csv"),
        format!("{prefix}spectrum.csv"),
        format!("{prefix}time_history.svg"),
        format!("{prefix}phase_portrait.svg"),
        format!("{prefix}poincare_map.svg"),
        format!("{prefix}spectrum.svg"),
    ]
}

/// Write the CSV files and the four plots of trajectory `i` into `dir`, names starting with
/// `prefix`; `title` heads every plot. A diverged trajectory gets header-only CSV files and
/// plots that say so: never a NaN. Returns the paths written.
pub fn write_trajectory(
    dir: &Path,
    prefix: &str,
    title: &str,
    problem: &EnsembleProblem,
    solution: &EnsembleSolution,
    i: usize,
    analysis: &TrajectoryAnalysis,
) -> Result<Vec<PathBuf>> {
    let names = file_names(prefix);
    let path = |k: usize| dir.join(&names[k]);
    let diverged = solution.status[i] == TrajectoryStatus::Diverged
        || analysis.classification.regime == Regime::Diverged;
    let settings = &problem.settings;
    let t_mesh = problem.trajectories[i].mesh_period_tau();
    let label = analysis.classification.label();
    let head = format!("{title} — {label}");

    // Time history: the recorded series (decimated to ssp samples per period).
    let mut th = CsvTable::new(&["tau", "mesh_periods", "x"]);
    let ssp = settings.series_samples_per_period as usize;
    let first_series_period = (settings.periods - settings.series_periods) as usize;
    let mut th_pts = Vec::new();
    if !diverged && ssp > 0 {
        for (m, &x) in solution.series_of(i).iter().enumerate() {
            let t = first_series_period as f64 + m as f64 / ssp as f64;
            th.push(vec![Cell::Num(t * t_mesh), Cell::Num(t), Cell::Num(x)]);
            if m >= solution
                .series_len
                .saturating_sub(PLOT_PERIODS as usize * ssp)
            {
                th_pts.push((t, x));
            }
        }
    }
    th.write(&path(0))?;

    // Phase portrait: re-integrated from the Poincaré point PLOT_PERIODS before the end.
    let mut pp = CsvTable::new(&["tau", "x", "v"]);
    let mut pp_pts = Vec::new();
    let k = analysis.poincare.len();
    let back = (PLOT_PERIODS as usize).min(k.saturating_sub(1));
    if !diverged && k > 0 {
        let start: Vec<f64> = solution
            .section_of(i)
            .nth(k - 1 - back)
            .map(<[f64]>::to_vec)
            .unwrap_or_default();
        let t0 = (settings.periods as usize - back) as f64 * t_mesh;
        let every = (settings.steps_per_period / 64).max(1);
        for [tau, x, v] in continuation(problem, i, &start, back as u32, every) {
            pp.push(vec![Cell::Num(t0 + tau), Cell::Num(x), Cell::Num(v)]);
            pp_pts.push((x, v));
        }
    }
    pp.write(&path(1))?;

    let mut pc = CsvTable::new(&["index", "mesh_period", "x", "v"]);
    let first_point_period = settings.periods as usize - k;
    for (j, q) in analysis.poincare.iter().enumerate() {
        pc.push(vec![
            Cell::Int(j as i64),
            Cell::Int((first_point_period + j + 1) as i64),
            Cell::Num(q[0]),
            Cell::Num(q[1]),
        ]);
    }
    pc.write(&path(2))?;

    let mut sp = CsvTable::new(&["frequency_ratio", "amplitude"]);
    let mut sp_pts = Vec::new();
    if let Some(s) = &analysis.spectrum {
        for (&f, &a) in s.frequency_ratio.iter().zip(&s.amplitude) {
            sp.push(vec![Cell::Num(f), Cell::Num(a)]);
            if f > 0.0 && f <= SPECTRUM_PLOT_MAX_RATIO {
                sp_pts.push((f, a));
            }
        }
    }
    sp.write(&path(3))?;

    let none = if diverged { " (diverged: no data)" } else { "" };
    Plot::new(
        &format!("{head}: time history{none}"),
        "time t (mesh periods)",
        "displacement x (-)",
    )
    .line("", th_pts)
    .save_svg(&path(4))?;

    let poincare_pts: Vec<(f64, f64)> = analysis.poincare.iter().map(|q| (q[0], q[1])).collect();
    Plot::new(
        &format!("{head}: phase portrait{none}"),
        "displacement x (-)",
        "velocity dx/dtau (-)",
    )
    .line(&format!("trajectory, last {back} periods"), pp_pts)
    .points("Poincaré points", poincare_pts.clone(), 3)
    .save_svg(&path(5))?;

    Plot::new(
        &format!("{head}: Poincaré map ({} points){none}", poincare_pts.len()),
        "displacement x at tau = pT (-)",
        "velocity dx/dtau at tau = pT (-)",
    )
    .points("", poincare_pts, 2)
    .save_svg(&path(6))?;

    let mut spec_plot = Plot::new(
        &format!("{head}: amplitude spectrum{none}"),
        "frequency / w_h (-)",
        "amplitude of x (-)",
    );
    let top = sp_pts.iter().map(|p| p.1).fold(0.0_f64, f64::max);
    if top > 0.0 {
        // Eight decades below the strongest line; weaker bins are drawn at the floor so the
        // lines of a periodic orbit stand on it instead of joining each other.
        let floor = top * SPECTRUM_PLOT_DECADES_FLOOR;
        spec_plot.y_range = Some((floor, top * 3.0));
        for p in sp_pts.iter_mut() {
            p.1 = p.1.max(floor);
        }
    }
    spec_plot.x_range = Some((0.0, SPECTRUM_PLOT_MAX_RATIO));
    spec_plot.line("", sp_pts).log_y().save_svg(&path(7))?;

    Ok((0..8).map(path).collect())
}

/// Lowest amplitude drawn in the spectrum plot, relative to the strongest line.
pub const SPECTRUM_PLOT_DECADES_FLOOR: f64 = 1e-8;

/// Highest frequency shown in the spectrum plot, in units of `w_h` (the CSV has all bins).
pub const SPECTRUM_PLOT_MAX_RATIO: f64 = 4.0;

/// The JSON object `simulate --json` prints and `reproduce` embeds for one trajectory.
#[derive(Debug, Clone, Serialize)]
pub struct TrajectorySummary {
    /// Format tag (`crate::version::SIMULATE_SUMMARY_FORMAT`).
    pub format: String,
    /// `periodic`, `quasi-periodic`, `chaotic`, `unresolved` or `diverged`.
    pub class: Regime,
    /// Period in mesh periods when periodic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period: Option<u32>,
    /// Largest Lyapunov exponent per mesh period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_per_period: Option<f64>,
    /// Largest Lyapunov exponent per unit tau.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_per_tau: Option<f64>,
    /// 0-1 test K.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zero_one_k: Option<f64>,
    /// Frequency of the strongest spectral line, in units of `w_h`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dominant_frequency_ratio: Option<f64>,
    /// Floquet multipliers `[re, im]` of the periodic orbit (largest modulus first).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floquet_multipliers: Option<Vec<[f64; 2]>>,
    /// Moduli of the Floquet multipliers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floquet_moduli: Option<Vec<f64>>,
    /// The strongest spectral lines.
    pub peaks: Vec<analysis::Peak>,
    /// The evidence, in one line.
    pub reason: String,
    /// Recorded Poincaré points `[x, v]`, oldest first.
    pub poincare: Vec<[f64; 2]>,
    /// Final state (the whole state; `[x, v]` for the single-degree-of-freedom models; zeros
    /// when diverged).
    pub final_state: Vec<f64>,
    /// The parameters used.
    pub parameters: Parameters,
    /// The `2S` rerun, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub convergence: Option<Convergence>,
}

/// Every parameter of a run, as used.
#[derive(Debug, Clone, Serialize)]
pub struct Parameters {
    /// The dynamic model (`study`, `pairwise` or `mdof`).
    pub model: String,
    /// Mean load `F_m`.
    pub load: f64,
    /// Damping ratio `xi`.
    pub damping: f64,
    /// Excitation amplitude factor `f_h`.
    pub fh: f64,
    /// Mesh frequency ratio `w_h`.
    pub omega: f64,
    /// Half backlash `b`.
    pub backlash: f64,
    /// Excitation phase, rad.
    pub psi_rad: f64,
    /// Initial displacement.
    pub x0: f64,
    /// Initial velocity.
    pub v0: f64,
    /// Mesh periods integrated.
    pub periods: u32,
    /// Transient periods.
    pub transient: u32,
    /// RK4 steps per mesh period.
    pub steps_per_period: u32,
    /// Poincaré points kept.
    pub poincare_points: u32,
    /// Series samples per period.
    pub series_samples_per_period: u32,
    /// Series periods kept.
    pub series_periods: u32,
    /// Precision.
    pub precision: String,
    /// Where the stiffness came from.
    pub stiffness: String,
    /// Mean of the tabulated `kbar` (1 unworn; `1 - reduction` worn).
    pub stiffness_mean: f64,
    /// Mesh period in tau, `2 pi / w_h`.
    pub mesh_period_tau: f64,
}

impl Simulation {
    /// The summary object of this run.
    pub fn summary(&self) -> TrajectorySummary {
        let c = &self.analysis.classification;
        let p = &self.spec.params;
        let s = &self.problem.settings;
        TrajectorySummary {
            format: crate::version::SIMULATE_SUMMARY_FORMAT.into(),
            class: c.regime,
            period: c.period,
            lyapunov_per_period: c.lyapunov_per_period,
            lyapunov_per_tau: c.lyapunov_per_tau,
            zero_one_k: c.zero_one_k,
            dominant_frequency_ratio: c.dominant_frequency_ratio,
            floquet_multipliers: self
                .analysis
                .floquet
                .as_ref()
                .map(|f| f.multipliers.clone()),
            floquet_moduli: self.analysis.floquet.as_ref().map(|f| f.moduli.clone()),
            peaks: self.analysis.peaks.clone(),
            reason: c.reason.clone(),
            poincare: self.analysis.poincare.clone(),
            final_state: self.solution.final_state[0].clone(),
            parameters: Parameters {
                model: self.problem.model.to_string(),
                load: p.load,
                damping: p.damping,
                fh: p.fh,
                omega: p.omega,
                backlash: p.backlash,
                psi_rad: self.spec.psi_rad,
                x0: p.x0,
                v0: p.v0,
                periods: s.periods,
                transient: s.transient,
                steps_per_period: s.steps_per_period,
                poincare_points: s.poincare_points,
                series_samples_per_period: s.series_samples_per_period,
                series_periods: s.series_periods,
                precision: s.precision.to_string(),
                stiffness: self.spec.stiffness.label.clone(),
                stiffness_mean: self.problem.tables[0].mean_mesh_stiffness(),
                mesh_period_tau: p.mesh_period_tau(),
            },
            convergence: self.convergence.clone(),
        }
    }

    /// Write CSVs and plots into `dir` (see [`write_trajectory`]) plus `{prefix}summary.json`.
    pub fn write(&self, dir: &Path, prefix: &str, title: &str) -> Result<Vec<PathBuf>> {
        let mut files = write_trajectory(
            dir,
            prefix,
            title,
            &self.problem,
            &self.solution,
            0,
            &self.analysis,
        )?;
        let json = dir.join(format!("{prefix}summary.json"));
        crate::io::write_json_atomic(&json, &self.summary())?;
        files.push(json);
        Ok(files)
    }
}

/// The recording settings `simulate` uses for a run of `periods` with `transient`: every
/// recorded period is a Poincaré point (up to 4096), and the series covers the last 240
/// recorded periods (240 is divisible by every period up to 6 and by 8, 10, 12, 15, 16, so
/// sub-harmonic lines of those orbits fall exactly on FFT bins) at 16 samples per period, or
/// the largest divisor of `S` below 16 when 16 does not divide `S`.
pub fn recording_settings(
    steps_per_period: u32,
    periods: u32,
    transient: u32,
) -> IntegrationSettings {
    let rec = periods.saturating_sub(transient);
    let ssp = (1..=16u32)
        .rev()
        .find(|d| steps_per_period % d == 0)
        .unwrap_or(1);
    IntegrationSettings {
        steps_per_period,
        periods,
        transient,
        poincare_points: rec.min(4096),
        series_samples_per_period: ssp,
        series_periods: rec.min(240),
        ..IntegrationSettings::default()
    }
}
