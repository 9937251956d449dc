//! The parsed description of an ensemble run: fixed values, sweeps, samples, seed, integration
//! settings and the stiffness source. Everything that decides the results is here, so the run id
//! ([`super::run_id`]) is a hash of it.
//!
//! ## Trajectory ids
//! The grid is the cartesian product of the sweeps in the order given, the **first `--sweep`
//! varying slowest** (row-major, like nested loops with the last sweep innermost). Each grid
//! point holds `replicates` Monte Carlo draws (`--trajectories`, 1 without it). Trajectory
//! `id = grid_index * replicates + replicate`, so ids `0 .. total` enumerate the ensemble and a
//! trajectory's values are a function of its id (and the seed) alone.

use super::param::{Param, ParamValues};
use super::sample::Sample;
use super::sweep::Sweep;
use crate::dynamics::{IntegrationSettings, ModelKind, StiffnessRepresentation};
use crate::error::{Error, Result};
use crate::fourier::FourierSeries;
use serde::{Deserialize, Serialize};

/// Largest ensemble one run may describe.
pub const MAX_TRAJECTORIES: u64 = 10_000_000_000;

/// Where the trajectories' stiffness comes from.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum StiffnessSource {
    /// The configured gear pair, worn by Archard's law: each trajectory's wear severity is mapped
    /// onto a table of wear states ([`super::wear_states`]).
    Gear {
        /// Fourier series or exact curve at the nodes.
        representation: StiffnessRepresentation,
        /// Harmonics of the series.
        harmonics: usize,
        /// The model fed this one mesh stiffness (a model whose inputs are
        /// [`crate::dynamics::model::StiffnessInput::Mesh`]; absent from the identity for the
        /// study's model, so its run ids are unchanged).
        #[serde(default, skip_serializing_if = "ModelKind::is_default")]
        model: ModelKind,
    },
    /// The configured gear pair with the pair-wise contact model (`--model pairwise`): each
    /// wear state's per-pair stiffness and deviation (wear and the configured relief as
    /// geometry), exact at every distinct wear state.
    Pairwise,
    /// The configured gear pair with the multi-degree-of-freedom model (`--model mdof`): the
    /// pair-wise tables as for [`StiffnessSource::Pairwise`], and the bearing and shaft
    /// parameters every trajectory shares (`crate::dynamics::model::mdof::param`, from the
    /// `[mdof]` section; part of the run's identity).
    Mdof {
        /// The nondimensional model parameters of every trajectory.
        #[serde(with = "crate::dynamics::params::model_params_serde")]
        model_params: [f64; crate::dynamics::params::MODEL_PARAMS],
    },
    /// The configured gear pair with any other model of per-pair inputs (`--model friction`):
    /// the per-pair tables as for [`StiffnessSource::Pairwise`] with the model's channels, and
    /// the model's parameters every trajectory shares ([`crate::dynamics::model::Model::setup`];
    /// part of the run's identity). The pair-wise and multi-DOF models keep their own variants
    /// (their run ids predate this one).
    PerPair {
        /// The model.
        model: ModelKind,
        /// The model parameters of every trajectory (before any varied one).
        #[serde(with = "crate::dynamics::params::model_params_serde")]
        model_params: [f64; crate::dynamics::params::MODEL_PARAMS],
    },
    /// A user-supplied Fourier file (`--stiffness FILE`): one stiffness for every trajectory.
    File {
        /// The series read from the file (its content, not its path, identifies the run).
        series: FourierSeries,
        /// The model fed the series (as for [`StiffnessSource::Gear`]).
        #[serde(default, skip_serializing_if = "ModelKind::is_default")]
        model: ModelKind,
    },
}

impl StiffnessSource {
    /// The source of a model with per-pair inputs and configured parameters `model_params`:
    /// [`StiffnessSource::Mdof`] for the multi-DOF model, [`StiffnessSource::Pairwise`] for a
    /// model without parameters whose tables are the pair-wise model's (the pair-wise model:
    /// the run ids of both predate the generic variant; the comparisons keep them), else [`StiffnessSource::PerPair`].
    pub fn per_pair(
        model: ModelKind,
        model_params: [f64; crate::dynamics::params::MODEL_PARAMS],
    ) -> Self {
        if model == ModelKind::Mdof {
            StiffnessSource::Mdof { model_params }
        } else if model == ModelKind::Pairwise {
            StiffnessSource::Pairwise
        } else {
            StiffnessSource::PerPair {
                model,
                model_params,
            }
        }
    }
}

/// A complete ensemble description.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleSpec {
    /// Value of every parameter not varied (indexed by [`Param::index`]).
    #[serde(with = "fixed_values")]
    pub fixed: ParamValues,
    /// Excitation phase `psi`, rad (shared).
    pub psi_rad: f64,
    /// Grid axes, first slowest.
    pub sweeps: Vec<Sweep>,
    /// Monte Carlo distributions.
    pub samples: Vec<Sample>,
    /// Monte Carlo draws per grid point (>= 1).
    pub replicates: u64,
    /// Seed of the counter-based generator.
    pub seed: u64,
    /// Integration settings (shared).
    pub settings: IntegrationSettings,
    /// Stiffness source.
    pub stiffness: StiffnessSource,
    /// `F_m` per N m of driving torque, `1 / (r_b1 K_m l)` of the configured pair (how a varied
    /// `torque_nm` sets the load; 0 when not known).
    #[serde(default)]
    pub load_per_torque_nm: f64,
}

impl EnsembleSpec {
    /// The dynamic model the stiffness source feeds.
    pub fn model(&self) -> ModelKind {
        match self.stiffness {
            StiffnessSource::Pairwise => ModelKind::Pairwise,
            StiffnessSource::Mdof { .. } => ModelKind::Mdof,
            StiffnessSource::Gear { model, .. }
            | StiffnessSource::File { model, .. }
            | StiffnessSource::PerPair { model, .. } => model,
        }
    }

    /// The model-specific parameters every trajectory carries (0 but for the multi-DOF model
    /// and the models of [`StiffnessSource::PerPair`]).
    pub fn model_params(&self) -> [f64; crate::dynamics::params::MODEL_PARAMS] {
        match self.stiffness {
            StiffnessSource::Mdof { model_params }
            | StiffnessSource::PerPair { model_params, .. } => model_params,
            _ => [0.0; crate::dynamics::params::MODEL_PARAMS],
        }
    }

    /// Number of grid points (1 without sweeps).
    pub fn grid_points(&self) -> u64 {
        self.sweeps.iter().map(|s| s.n).product()
    }

    /// Number of trajectories.
    pub fn total(&self) -> u64 {
        self.grid_points() * self.replicates
    }

    /// The varied parameters in output-column order: sweeps first, then samples, as given.
    pub fn varied(&self) -> Vec<Param> {
        self.sweeps
            .iter()
            .map(|s| s.param)
            .chain(self.samples.iter().map(|s| s.param))
            .collect()
    }

    /// Whether `p` varies across the ensemble.
    pub fn varies(&self, p: Param) -> bool {
        self.varied().contains(&p)
    }

    /// Index along each sweep of trajectory `id`'s grid point.
    pub fn grid_coords(&self, id: u64) -> Vec<u64> {
        let mut g = id / self.replicates;
        let mut out = vec![0; self.sweeps.len()];
        for (j, s) in self.sweeps.iter().enumerate().rev() {
            out[j] = g % s.n;
            g /= s.n;
        }
        out
    }

    /// Every parameter's value for trajectory `id`.
    pub fn values(&self, id: u64) -> Result<ParamValues> {
        let mut v = self.fixed;
        // (A scenario-only parameter has no slot: refused, not indexed.)
        for (s, k) in self.sweeps.iter().zip(self.grid_coords(id)) {
            v[s.param.check_ensemble("--sweep")?.index()] = s.value(k);
        }
        for s in &self.samples {
            v[s.param.check_ensemble("--sample")?.index()] = s.draw(self.seed, id)?;
        }
        Ok(v)
    }

    /// Check consistency: no parameter varied twice, sizes in range, fixed values in domain,
    /// settings valid, a stiffness file only with constant wear.
    pub fn validate(&self) -> Result<()> {
        self.settings.validate()?;
        if !self.psi_rad.is_finite() {
            return Err(Error::invalid("--psi", self.psi_rad, "finite"));
        }
        for s in &self.sweeps {
            s.param.check_ensemble("--sweep")?;
        }
        for s in &self.samples {
            s.param.check_ensemble("--sample")?;
        }
        for p in Param::ALL {
            p.check(&p.flag(), self.fixed[p.index()])?;
        }
        let varied = self.varied();
        for (i, p) in varied.iter().enumerate() {
            if varied[..i].contains(p) {
                return Err(Error::invalid(
                    "--sweep/--sample",
                    p.name(),
                    "each parameter varied by at most one --sweep or --sample",
                ));
            }
        }
        if self.replicates == 0 {
            return Err(Error::invalid("--trajectories", 0, ">= 1"));
        }
        let total = self
            .sweeps
            .iter()
            .try_fold(self.replicates, |acc, s| acc.checked_mul(s.n))
            .filter(|t| *t <= MAX_TRAJECTORIES);
        if total.is_none() {
            return Err(Error::invalid(
                "ensemble size (grid points x --trajectories)",
                format!("{} x {}", self.grid_points_saturating(), self.replicates),
                format!("<= {MAX_TRAJECTORIES}"),
            ));
        }
        if self.varies(Param::TorqueNm) && self.varies(Param::Load) {
            return Err(Error::invalid(
                "--sweep/--sample torque_nm",
                "with load varied too",
                "one of load and torque_nm (the torque sets the load)",
            ));
        }
        if self.varies(Param::TorqueNm)
            && !(self.load_per_torque_nm.is_finite() && self.load_per_torque_nm > 0.0)
        {
            return Err(Error::invalid(
                "torque_nm",
                "varied",
                "a configured gear pair (the load per N m comes from its stiffness and backlash)",
            ));
        }
        // The parameters only some models carry per trajectory (their `Model::SWEEPABLE`).
        for p in self
            .varied()
            .into_iter()
            .filter(|p| Param::MODEL_CARRIED.contains(p))
        {
            let model = self.model();
            if !model.sweepable().contains(&p.name()) {
                let takers: Vec<&str> = ModelKind::ALL
                    .iter()
                    .filter(|m| m.sweepable().contains(&p.name()))
                    .map(|m| m.name())
                    .collect();
                return Err(Error::invalid(
                    format!("--sweep/--sample {}", p.name()),
                    format!("with --model {model}"),
                    format!(
                        "--model {} (the {model} model has no per-trajectory {}: {})",
                        takers.join(" or "),
                        p.name(),
                        if p == Param::TipReliefUm {
                            "one mesh stiffness and no profile deviations; relief acts through \
                             each pair's separation"
                        } else {
                            "it has no sliding friction"
                        }
                    ),
                ));
            }
        }
        if let StiffnessSource::File { .. } = self.stiffness {
            for p in [Param::WearCycles, Param::WearCoefficient] {
                if self.varies(p) {
                    return Err(Error::invalid(
                        format!("--sweep/--sample {}", p.name()),
                        "with --stiffness FILE",
                        "no wear variation: a stiffness file is one fixed stiffness; \
                         leave out --stiffness to wear the configured gear pair",
                    ));
                }
            }
            if self.fixed[Param::WearCycles.index()] != 0.0 {
                return Err(Error::invalid(
                    "--wear-cycles",
                    self.fixed[Param::WearCycles.index()],
                    "0 with --stiffness FILE (the file is the stiffness)",
                ));
            }
        }
        Ok(())
    }

    fn grid_points_saturating(&self) -> u64 {
        self.sweeps.iter().fold(1u64, |a, s| a.saturating_mul(s.n))
    }

    /// Trajectory-steps of the whole ensemble (for throughput figures).
    pub fn steps_per_trajectory(&self) -> u64 {
        self.settings.periods as u64 * self.settings.steps_per_period as u64
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::TrajectoryParams;

    pub(crate) fn spec() -> EnsembleSpec {
        let p = TrajectoryParams::study_light_load();
        EnsembleSpec {
            load_per_torque_nm: 0.0,
            fixed: [
                p.load, 0.0, 1e-16, p.omega, p.damping, p.backlash, p.fh, 0.0, 0.0, 0.0, 0.0, 0.0,
            ],
            psi_rad: 0.0,
            sweeps: vec![
                Sweep::parse("load=0.02:0.1:3").unwrap(),
                Sweep::parse("omega=0.5:1.5:4").unwrap(),
            ],
            samples: vec![Sample::parse("backlash=uniform:0.4:0.6").unwrap()],
            replicates: 2,
            seed: 42,
            settings: IntegrationSettings::default(),
            stiffness: StiffnessSource::Gear {
                representation: StiffnessRepresentation::Fourier,
                harmonics: 10,
                model: ModelKind::Study,
            },
        }
    }

    #[test]
    fn ids_are_row_major_with_replicates_innermost() {
        let s = spec();
        s.validate().unwrap();
        assert_eq!(s.total(), 24);
        assert_eq!(s.grid_coords(0), vec![0, 0]);
        assert_eq!(s.grid_coords(1), vec![0, 0]);
        assert_eq!(s.grid_coords(2), vec![0, 1]);
        assert_eq!(s.grid_coords(8), vec![1, 0]);
        assert_eq!(s.grid_coords(23), vec![2, 3]);
        let v = s.values(23).unwrap();
        assert_eq!(v[Param::Load.index()], 0.1);
        assert_eq!(v[Param::Omega.index()], 1.5);
        let b = v[Param::Backlash.index()];
        assert!((0.4..=0.6).contains(&b));
        assert_eq!(s.values(23).unwrap(), v);
        assert_ne!(s.values(22).unwrap()[Param::Backlash.index()], b);
        assert_eq!(s.varied(), vec![Param::Load, Param::Omega, Param::Backlash]);
    }

    #[test]
    fn conflicts_are_errors() {
        let mut s = spec();
        s.samples
            .push(Sample::parse("load=normal:0.05:0.01").unwrap());
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("at most one"));
        let mut s = spec();
        s.sweeps = vec![Sweep::parse("load=0:1:100000000").unwrap(); 2];
        s.sweeps[1].param = Param::Omega;
        s.sweeps[1].lo = 1.0;
        s.sweeps[1].hi = 1.0;
        assert!(s
            .validate()
            .unwrap_err()
            .to_string()
            .contains("ensemble size"));
    }

    /// The scenario-only inputs (lubrication, speed) have no slot in an ensemble's values:
    /// refused by `validate` and `values`, naming them, never indexed.
    #[test]
    fn scenario_only_inputs_are_refused() {
        for text in [
            "oil_temperature_c=uniform:40:80",
            "roughness_ra_um=uniform:0.2:0.6",
            "viscosity_grade=choice:150:220",
            "driven_speed_rpm=uniform:300:900",
        ] {
            let mut s = spec();
            s.samples.push(Sample::parse(text).unwrap());
            let name = text.split('=').next().unwrap();
            for e in [s.validate().unwrap_err(), s.values(0).unwrap_err()] {
                let e = e.to_string();
                assert!(e.contains(name) && e.contains("--scenarios"), "{e}");
            }
        }
    }
}

/// Serde for [`EnsembleSpec::fixed`]: the parameters added after the run ids were first
/// computed ([`Param::FrictionCoefficient`]) are written only when not 0, so the spec of every
/// run without them (and its run id, a hash of it) is what it was; a shorter array reads with
/// zeros after it.
mod fixed_values {
    use super::ParamValues;
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    /// The parameters every spec writes (those before [`super::Param::FrictionCoefficient`]).
    const ALWAYS: usize = 11;

    pub fn serialize<S: Serializer>(v: &ParamValues, s: S) -> Result<S::Ok, S::Error> {
        let n = (ALWAYS..v.len())
            .rev()
            .find(|&i| v[i] != 0.0)
            .map_or(ALWAYS, |i| i + 1);
        v[..n].serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<ParamValues, D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        let mut out: ParamValues = [0.0; std::mem::size_of::<ParamValues>() / 8];
        if v.len() < ALWAYS || v.len() > out.len() {
            return Err(serde::de::Error::invalid_length(
                v.len(),
                &"the fixed parameter values",
            ));
        }
        out[..v.len()].copy_from_slice(&v);
        Ok(out)
    }
}
