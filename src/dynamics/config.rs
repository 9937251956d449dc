//! The `[dynamics]` section of the configuration: the study's nondimensional parameters and the
//! integration settings, all optional with the study's light-load case as default.

use super::params::TrajectoryParams;
use super::problem::{IntegrationSettings, Precision};
use serde::{Deserialize, Serialize};

/// How the integrators see the mesh stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum StiffnessRepresentation {
    /// The truncated Fourier series with `harmonics` terms (the study's choice).
    #[default]
    Fourier,
    /// The exact potential-energy curve, tabulated at the RK4 nodes.
    Exact,
}

/// `[dynamics]`: nondimensional model parameters (physics.md §5) and integration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DynamicsConfig {
    /// Mean load `F_m` (study: 0.04 light, 0.08 heavy).
    pub load: f64,
    /// Damping ratio `xi` (study: 0.05).
    pub damping: f64,
    /// Excitation amplitude factor `f_h` (study: 0.1).
    pub fh: f64,
    /// Mesh frequency ratio `w_h = omega_h / omega_n` (study: 1).
    pub omega: f64,
    /// Half backlash `b`, in units of the reference length (study: 0.5).
    pub backlash: f64,
    /// Excitation phase `psi`, rad (study: not given; 0).
    pub psi_rad: f64,
    /// Initial displacement `x(0)`.
    pub x0: f64,
    /// Initial velocity `x'(0)`.
    pub v0: f64,
    /// Fixed RK4 steps per mesh period `S`.
    pub steps_per_period: u32,
    /// Mesh periods integrated, transient included.
    pub periods: u32,
    /// Mesh periods discarded as transient.
    pub transient: u32,
    /// Stiffness the integrators use: `fourier` (truncated series) or `exact` (tabulated curve).
    pub stiffness: StiffnessRepresentation,
    /// Harmonics of the Fourier series when `stiffness = "fourier"`.
    pub harmonics: usize,
    /// The dynamic model: `study` (one mesh stiffness on the backlash dead zone, the study's
    /// model) or `pairwise` (each tooth pair with its own stiffness and profile deviation:
    /// wear and relief as geometry; see `docs/physics.md`).
    pub model: super::ModelKind,
    /// The friction coefficient `mu` of the sliding friction of every tooth pair, for the
    /// `friction` model (`[0, 1]`; default 0.05, a typical mixed-EHL value; the other models
    /// ignore it). Written out only when not the default, so the configurations of the runs
    /// before it read and hash as they did.
    #[serde(skip_serializing_if = "is_default_friction")]
    pub friction_coefficient: f64,
}

fn is_default_friction(mu: &f64) -> bool {
    *mu == super::model::friction::DEFAULT_MU
}

impl Default for DynamicsConfig {
    fn default() -> Self {
        let p = TrajectoryParams::study_light_load();
        let s = IntegrationSettings::default();
        DynamicsConfig {
            load: p.load,
            damping: p.damping,
            fh: p.fh,
            omega: p.omega,
            backlash: p.backlash,
            psi_rad: 0.0,
            x0: p.x0,
            v0: p.v0,
            steps_per_period: s.steps_per_period,
            periods: s.periods,
            transient: s.transient,
            stiffness: StiffnessRepresentation::Fourier,
            harmonics: 10,
            model: super::ModelKind::Study,
            friction_coefficient: super::model::friction::DEFAULT_MU,
        }
    }
}

impl DynamicsConfig {
    /// The trajectory parameters this section describes (stiffness state 0).
    pub fn params(&self) -> TrajectoryParams {
        TrajectoryParams {
            load: self.load,
            damping: self.damping,
            fh: self.fh,
            omega: self.omega,
            backlash: self.backlash,
            x0: self.x0,
            v0: self.v0,
            stiffness_index: 0,
            _pad: 0,
            model_params: [0.0; crate::dynamics::params::MODEL_PARAMS],
        }
    }

    /// Integration settings from this section, other fields at their defaults.
    pub fn settings(&self, precision: Precision) -> IntegrationSettings {
        let d = IntegrationSettings::default();
        let rec = self.periods.saturating_sub(self.transient);
        IntegrationSettings {
            steps_per_period: self.steps_per_period,
            periods: self.periods,
            transient: self.transient,
            poincare_points: d.poincare_points.min(rec),
            series_periods: d.series_periods.min(rec),
            precision,
            ..d
        }
    }
}
