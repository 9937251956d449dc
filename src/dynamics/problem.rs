//! The problem a backend solves: what to integrate, for how long, and what to record.
//!
//! One type, [`EnsembleProblem`], serves a single trajectory and ensembles of millions alike
//! (a single trajectory is an ensemble of one). Every backend takes it and returns the same
//! [`crate::backend::EnsembleSolution`], so CPU and GPU results can be compared by one test.

use super::model::ModelKind;
use super::nodes::{check_steps, StiffnessNodes};
use super::params::TrajectoryParams;
use super::phase::PhaseTable;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Floating-point precision of the integration.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum Precision {
    /// 32-bit: the GPU default. The CPU f32 path mirrors the shader's arithmetic.
    #[default]
    F32,
    /// 64-bit: the CPU reference; on the GPU only where the adapter offers `SHADER_F64`.
    F64,
}

impl std::str::FromStr for Precision {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "f32" => Ok(Precision::F32),
            "f64" => Ok(Precision::F64),
            _ => Err(Error::invalid("precision", s, "f32 or f64")),
        }
    }
}

impl std::fmt::Display for Precision {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            Precision::F32 => "f32",
            Precision::F64 => "f64",
        })
    }
}

/// How long to integrate and what to keep. Shared by all trajectories of an ensemble.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IntegrationSettings {
    /// `S`: fixed RK4 steps per mesh period.
    pub steps_per_period: u32,
    /// Total mesh periods integrated, transient included.
    pub periods: u32,
    /// Mesh periods discarded before anything is recorded (Lyapunov sums included).
    pub transient: u32,
    /// How many of the last stroboscopic (Poincaré) points to keep, at most `periods - transient`.
    pub poincare_points: u32,
    /// Samples of `x` per mesh period kept for the spectrum (must divide `S`; 0 = no series).
    pub series_samples_per_period: u32,
    /// Mesh periods of series kept, the last ones of the run (at most `periods - transient`).
    pub series_periods: u32,
    /// Keep the series samples and return them (`EnsembleSolution::series`). With `false` the
    /// samples are still taken over the same window and reduced to the per-trajectory
    /// statistics (`EnsembleSolution::summary_of`) inside the integrator, and nothing else of
    /// the series is stored or read back: the compact run of `response` and `basins`.
    #[serde(default = "keep_series_default")]
    pub keep_series: bool,
    /// Integrate the tangent equation beside the state for the largest Lyapunov exponent.
    pub lyapunov: bool,
    /// Arithmetic precision.
    pub precision: Precision,
    /// A trajectory with `|x|` or `|x'|` above this is marked diverged (dimensionless).
    pub divergence_bound: f64,
}

fn keep_series_default() -> bool {
    true
}

impl Default for IntegrationSettings {
    /// The `simulate` defaults: S = 128, 1000 periods of which 500 transient, 256 Poincaré
    /// points, a 16-samples-per-period series over the last 256 periods, Lyapunov on, f64.
    fn default() -> Self {
        IntegrationSettings {
            steps_per_period: 128,
            periods: 1000,
            transient: 500,
            poincare_points: 256,
            series_samples_per_period: 16,
            series_periods: 256,
            keep_series: true,
            lyapunov: true,
            precision: Precision::F64,
            divergence_bound: 1e6,
        }
    }
}

impl IntegrationSettings {
    /// Mesh periods after the transient.
    pub fn recorded_periods(&self) -> u32 {
        self.periods.saturating_sub(self.transient)
    }

    /// Number of series samples taken per trajectory (the window of the series and of the
    /// per-trajectory statistics), kept or not.
    pub fn window_samples(&self) -> usize {
        self.series_samples_per_period as usize * self.series_periods as usize
    }

    /// Number of series samples kept (stored and returned) per trajectory.
    pub fn series_len(&self) -> usize {
        if self.keep_series {
            self.window_samples()
        } else {
            0
        }
    }

    /// Check every field, naming it in the error.
    pub fn validate(&self) -> Result<()> {
        check_steps(self.steps_per_period)?;
        if self.periods == 0 {
            return Err(Error::invalid("periods", self.periods, ">= 1"));
        }
        if self.transient >= self.periods {
            return Err(Error::invalid(
                "transient",
                self.transient,
                format!("< periods ({})", self.periods),
            ));
        }
        let rec = self.recorded_periods();
        if self.poincare_points > rec {
            return Err(Error::invalid(
                "poincare_points",
                self.poincare_points,
                format!("<= periods - transient ({rec})"),
            ));
        }
        if self.series_periods > rec {
            return Err(Error::invalid(
                "series_periods",
                self.series_periods,
                format!("<= periods - transient ({rec})"),
            ));
        }
        if self.series_samples_per_period > 0
            && self.steps_per_period % self.series_samples_per_period != 0
        {
            return Err(Error::invalid(
                "series_samples_per_period",
                self.series_samples_per_period,
                format!("a divisor of steps_per_period ({})", self.steps_per_period),
            ));
        }
        // The statistics count samples in the working precision: f32 counts exactly to 2^24.
        if self.window_samples() >= 1 << 24 {
            return Err(Error::invalid(
                "series_samples_per_period x series_periods",
                self.window_samples(),
                format!("< {} samples per trajectory", 1u32 << 24),
            ));
        }
        if !(self.divergence_bound.is_finite() && self.divergence_bound > 0.0) {
            return Err(Error::invalid(
                "divergence_bound",
                self.divergence_bound,
                "> 0 and finite",
            ));
        }
        Ok(())
    }
}

/// An ensemble (or a batch of one): the model, shared settings, the phase tables (stiffness
/// and deviations of each wear / relief state), and one [`TrajectoryParams`] per trajectory.
/// The forcing phase `psi` is shared.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleProblem {
    /// Which model every trajectory integrates.
    pub model: ModelKind,
    /// Integration length and recording.
    pub settings: IntegrationSettings,
    /// Phase `psi` of the internal excitation, rad.
    pub psi_rad: f64,
    /// The phase tables, tabulated at this problem's `S`, with the model's channels.
    pub tables: Vec<PhaseTable>,
    /// The trajectories; `stiffness_index` points into `tables`.
    pub trajectories: Vec<TrajectoryParams>,
    /// Whole-state initial conditions, `dim` values per trajectory in trajectory order
    /// (nondimensional, the model's [`super::model::Model::STATE_NAMES`] order), for chains
    /// that carry a state from one solve to the next (`response`) and for initial-state grids
    /// of models with more than two states (`basins`). `None`: every trajectory starts from
    /// its model's `initial_state(params)` (`x0`, `v0` and the model's rest state).
    #[serde(default)]
    pub initial_states: Option<Vec<f64>>,
}

impl EnsembleProblem {
    /// A single trajectory of the study model.
    pub fn single(
        settings: IntegrationSettings,
        psi_rad: f64,
        stiffness: StiffnessNodes,
        params: TrajectoryParams,
    ) -> Self {
        Self::single_of(
            ModelKind::Study,
            settings,
            psi_rad,
            stiffness.into(),
            params,
        )
    }

    /// A single trajectory of `model` on one phase table.
    pub fn single_of(
        model: ModelKind,
        settings: IntegrationSettings,
        psi_rad: f64,
        table: PhaseTable,
        params: TrajectoryParams,
    ) -> Self {
        EnsembleProblem {
            model,
            settings,
            psi_rad,
            tables: vec![table],
            trajectories: vec![TrajectoryParams {
                stiffness_index: 0,
                ..params
            }],
            initial_states: None,
        }
    }

    /// The given initial state of trajectory `i` (`dim` values), or `None` when the problem
    /// leaves it to the model (see [`Self::initial_states`]).
    pub fn initial_state_of(&self, i: usize) -> Option<&[f64]> {
        let d = self.dim();
        self.initial_states
            .as_deref()
            .map(|v| &v[i * d..(i + 1) * d])
    }

    /// Number of trajectories.
    pub fn len(&self) -> usize {
        self.trajectories.len()
    }

    /// True when there are no trajectories.
    pub fn is_empty(&self) -> bool {
        self.trajectories.is_empty()
    }

    /// State dimension of the model.
    pub fn dim(&self) -> usize {
        self.model.dim()
    }

    /// Check settings, tables and every trajectory.
    pub fn validate(&self) -> Result<()> {
        self.settings.validate()?;
        if !self.psi_rad.is_finite() {
            return Err(Error::invalid("psi", self.psi_rad, "finite"));
        }
        if self.tables.is_empty() {
            return Err(Error::invalid(
                "stiffness",
                0,
                "at least one stiffness state",
            ));
        }
        let expected = self.model.table_channels();
        for (i, t) in self.tables.iter().enumerate() {
            t.check(i, self.settings.steps_per_period, expected)?;
        }
        for t in &self.trajectories {
            t.validate(self.tables.len())?;
        }
        let kbar_max: Vec<f64> = self.tables.iter().map(|t| t.max_mesh_stiffness()).collect();
        super::model::fastest_rate_check(
            self.model,
            self.settings.steps_per_period,
            &kbar_max,
            &self.trajectories,
        )?;
        if let Some(y0) = &self.initial_states {
            let want = self.len() * self.dim();
            if y0.len() != want {
                return Err(Error::invalid(
                    "initial_states",
                    format!("{} values", y0.len()),
                    format!(
                        "{want} values ({} trajectories x {} states of the {} model)",
                        self.len(),
                        self.dim(),
                        self.model.name()
                    ),
                ));
            }
            let bound = self.settings.divergence_bound;
            if let Some((k, v)) = y0
                .iter()
                .enumerate()
                .find(|(_, v)| !(v.is_finite() && v.abs() < bound))
            {
                return Err(Error::invalid(
                    format!(
                        "initial_states[{}].{}",
                        k / self.dim(),
                        self.model.state_names()[k % self.dim()]
                    ),
                    v,
                    format!("finite and below the divergence bound {bound} in magnitude"),
                ));
            }
        }
        Ok(())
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
