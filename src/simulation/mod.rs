//! One trajectory, solved and analysed: build the problem from a stiffness curve and
//! parameters, solve it (the CPU in f64 unless a backend is given), analyse it, and optionally
//! rerun at `2S` to make step-size sensitivity visible. `gearwear simulate`, the Python
//! package and the eight cases of `gearwear reproduce` go through here; its files are written
//! by `report::trajectory`.

pub mod inputs;

use crate::analysis::{self, Regime, TrajectoryAnalysis};
use crate::backend::cpu::CpuBackend;
use crate::backend::{Backend, EnsembleSolution};
use crate::dynamics::curve::StiffnessCurve;
use crate::dynamics::{EnsembleProblem, IntegrationSettings, TrajectoryParams};
use crate::error::{Error, Result};
use serde::Serialize;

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
