//! How the `[dynamics]` section ([`crate::config::dynamics`], plain data) becomes the
//! trajectory parameters and integration settings of the integrators.

use super::params::TrajectoryParams;
use super::problem::{IntegrationSettings, Precision};
pub use crate::config::dynamics::{DynamicsConfig, StiffnessRepresentation};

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
