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
    /// models. (`MODEL_PARAMS` entries; serialised as [`model_params_serde`] writes them.)
    #[serde(default = "no_model_params", with = "model_params_serde")]
    pub model_params: [f64; 24],
}

const _: () = assert!(std::mem::size_of::<[f64; MODEL_PARAMS]>() == 192);
// The field is written `[f64; 24]`, not `[f64; MODEL_PARAMS]` (rustc 1.95 ICEs on the named
// constant in this derive), and must equal it:
const _: () = assert!(MODEL_PARAMS == 24);

/// Number of model-specific parameters a trajectory carries: 24 since the planar model (the
/// multi-DOF model's 16, the friction coefficient and the cross-direction bearings'; 16 before).
/// Host-side only: the GPU receives each model's step constants, never this array.
pub const MODEL_PARAMS: usize = 24;

/// The entries every serialisation writes: the 16 of the array before it grew, so the files
/// and run ids of the models that use no more are unchanged ([`model_params_serde`]).
pub const MODEL_PARAMS_WRITTEN: usize = 16;

fn no_model_params() -> [f64; MODEL_PARAMS] {
    [0.0; MODEL_PARAMS]
}

/// Serde for `[f64; MODEL_PARAMS]`: writes the first [`MODEL_PARAMS_WRITTEN`] entries and the
/// further ones up to the last non-zero one (a model using at most 16 is written as before the
/// array grew); reads from 16 to [`MODEL_PARAMS`] values, the missing ones 0.
pub mod model_params_serde {
    use super::{MODEL_PARAMS, MODEL_PARAMS_WRITTEN};
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// Serialise `v` as the shortest list of at least [`MODEL_PARAMS_WRITTEN`] entries.
    pub fn serialize<S: Serializer>(v: &[f64; MODEL_PARAMS], s: S) -> Result<S::Ok, S::Error> {
        let n = v
            .iter()
            .rposition(|x| *x != 0.0)
            .map_or(0, |i| i + 1)
            .max(MODEL_PARAMS_WRITTEN);
        v[..n].serialize(s)
    }

    /// Read 16 to [`MODEL_PARAMS`] values, padding with 0.
    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; MODEL_PARAMS], D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        if !(MODEL_PARAMS_WRITTEN..=MODEL_PARAMS).contains(&v.len()) {
            return Err(serde::de::Error::custom(format!(
                "model_params: {} values given, expected {MODEL_PARAMS_WRITTEN} to {MODEL_PARAMS}",
                v.len()
            )));
        }
        let mut out = [0.0; MODEL_PARAMS];
        out[..v.len()].copy_from_slice(&v);
        Ok(out)
    }
}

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
