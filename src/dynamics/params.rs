//! Per-trajectory parameters of the nondimensional single-degree-of-freedom gear model
//! (physics.md §5; the study's normalised equation):
//!
//! `x'' + 2 xi x' + kbar(tau) f(x) = F_m + f_h w_h^2 cos(w_h tau + psi)`,
//! `f(x) = x - clamp(x, -b, b)` (the backlash dead zone).
//!
//! Everything here is dimensionless: displacements in units of the reference length `l`,
//! time in units of `1/omega_n`.

use crate::error::{check_non_negative, check_positive, check_range, Error, Result};
use serde::{Deserialize, Serialize};

/// The parameters that may differ from one trajectory of an ensemble to the next.
///
/// `#[repr(C)]` and `Pod` so that a batch can be uploaded to the GPU as it is; the shader's
/// `Trajectory` struct mirrors this layout field for field.
#[repr(C)]
#[derive(
    Debug, Clone, Copy, PartialEq, Serialize, Deserialize, bytemuck::Pod, bytemuck::Zeroable,
)]
pub struct TrajectoryParams {
    /// Mean load `F_m = F / (K_m l)` (study: 0.04 light, 0.08 heavy).
    pub load: f64,
    /// Damping ratio `xi = c / (2 sqrt(K_m m_e))` (study: 0.05).
    pub damping: f64,
    /// Amplitude factor `f_h` of the internal excitation `f_h w_h^2 cos(w_h tau + psi)` (study: 0.1).
    pub fh: f64,
    /// Mesh frequency `w_h = omega_h / omega_n` (study: 1).
    pub omega: f64,
    /// Half backlash `b` (study: 0.5).
    pub backlash: f64,
    /// Initial displacement `x(0)`.
    pub x0: f64,
    /// Initial velocity `x'(0)`.
    pub v0: f64,
    /// Index of this trajectory's phase table (its stiffness / wear / relief state) in
    /// [`super::EnsembleProblem::tables`].
    pub stiffness_index: u32,
    /// Padding to a multiple of 8 bytes; always 0.
    pub _pad: u32,
    /// Model-specific parameters, their meaning set by the model (its
    /// [`super::model::Model::consts`] reads them); 0 and unused for the study and pair-wise
    /// models. (`MODEL_PARAMS` entries.)
    #[serde(default)]
    pub model_params: [f64; 16],
}

const _: () = assert!(std::mem::size_of::<[f64; MODEL_PARAMS]>() == 128);

/// Number of model-specific parameters a trajectory carries.
pub const MODEL_PARAMS: usize = 16;

impl TrajectoryParams {
    /// The study's light-load case, unworn: `F_m = 0.04`, `xi = 0.05`, `f_h = 0.1`, `w_h = 1`, `b = 0.5`.
    pub fn study_light_load() -> Self {
        TrajectoryParams {
            load: 0.04,
            damping: 0.05,
            fh: 0.1,
            omega: 1.0,
            backlash: 0.5,
            x0: 0.0,
            v0: 0.0,
            stiffness_index: 0,
            _pad: 0,
            model_params: [0.0; MODEL_PARAMS],
        }
    }

    /// The study's heavy-load case (`F_m = 0.08`), otherwise as [`Self::study_light_load`].
    pub fn study_heavy_load() -> Self {
        TrajectoryParams {
            load: 0.08,
            ..Self::study_light_load()
        }
    }

    /// Mesh period in nondimensional time, `T = 2 pi / w_h`.
    pub fn mesh_period_tau(&self) -> f64 {
        std::f64::consts::TAU / self.omega
    }

    /// Reject values outside the model's sensible domain, naming the field.
    pub fn validate(&self, n_stiffness: usize) -> Result<()> {
        // The domains are the one parameter table (`ensemble::param::Param::domain`), shared
        // with the command-line flags, the config and the ensemble's sweeps and samples.
        use crate::config::param::Param;
        check_non_negative("backlash", self.backlash)?;
        check_positive("backlash + 1 (finite)", self.backlash + 1.0)?;
        for (p, v) in [
            (Param::Load, self.load),
            (Param::Damping, self.damping),
            (Param::Fh, self.fh),
            (Param::Omega, self.omega),
            (Param::Backlash, self.backlash),
            (Param::X0, self.x0),
            (Param::V0, self.v0),
        ] {
            let (lo, hi) = p.domain();
            check_range(p.name(), v, lo, hi)?;
        }
        if self.stiffness_index as usize >= n_stiffness {
            return Err(Error::invalid(
                "stiffness_index",
                self.stiffness_index,
                format!("< {n_stiffness} (number of stiffness states)"),
            ));
        }
        Ok(())
    }
}

impl Default for TrajectoryParams {
    fn default() -> Self {
        Self::study_light_load()
    }
}
