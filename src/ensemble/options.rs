//! The inputs of one ensemble as a user gives them — sweeps, samples, fixed values, counts, the
//! stiffness source and the model; each optional, the configuration's `[dynamics]` otherwise —
//! checked, naming the user's own spelling of the field, and turned into the
//! [`EnsembleSpec`] and the wear model the runner needs. `gearwear ensemble` (fields are flags,
//! `--load`) and the Python package (keyword arguments, `load`) both go through here.

use crate::backend::select::{select_backend, BackendKind};
use crate::backend::Backend;
use crate::config::param::Param;
use crate::dynamics::nodes::STEPS_PER_PERIOD_RANGE;
use crate::dynamics::{IntegrationSettings, ModelKind, Precision};
use crate::ensemble::inputs::{backend_family, PairwiseWear, ResolvedConfig};
use crate::ensemble::runner::{analysis_classifier, Runner};
use crate::ensemble::sample::Sample;
use crate::ensemble::spec::{EnsembleSpec, StiffnessSource};
use crate::ensemble::sweep::Sweep;
use crate::ensemble::wear_states::{FixedStiffness, WearModel};
use crate::error::{Error, Result};
use crate::fourier::FourierSeries;
use crate::simulation::inputs::FieldName;

/// One ensemble's inputs; `None` takes the configuration's value.
#[derive(Debug, Clone, Default)]
pub struct EnsembleOptions {
    /// Grid axes `NAME=LO:HI:N` (the first varying slowest).
    pub sweep: Vec<String>,
    /// Monte Carlo distributions `NAME=lognormal:MEDIAN:SIGMA` (and `normal`, `uniform`).
    pub sample: Vec<String>,
    /// Monte Carlo draws per grid point (required with `sample`, at most 1 without).
    pub trajectories: Option<u64>,
    /// Seed of the counter-based generator.
    pub seed: u64,
    /// Mean load `F_m`.
    pub load: Option<f64>,
    /// Damping ratio `xi`.
    pub damping: Option<f64>,
    /// Excitation amplitude factor `f_h`.
    pub fh: Option<f64>,
    /// Mesh frequency ratio `w_h`.
    pub omega: Option<f64>,
    /// Half backlash `b`.
    pub backlash: Option<f64>,
    /// Initial displacement `x(0)`.
    pub x0: Option<f64>,
    /// Initial velocity `x'(0)`.
    pub v0: Option<f64>,
    /// Excitation phase `psi`, rad.
    pub psi: Option<f64>,
    /// Wear cycles `N`.
    pub wear_cycles: Option<f64>,
    /// Archard wear coefficient `k_w`, m^2/N.
    pub wear_coefficient: Option<f64>,
    /// Mesh periods integrated, transient included (`>= 1`).
    pub periods: Option<i64>,
    /// Mesh periods discarded as transient (`< periods`; default half of a given `periods`).
    pub transient: Option<i64>,
    /// RK4 steps per mesh period `S`.
    pub steps_per_period: Option<i64>,
    /// One Fourier stiffness for every trajectory instead of the configured gear pair.
    pub stiffness: Option<FourierSeries>,
    /// The dynamic model (`[dynamics] model` otherwise).
    pub model: Option<ModelKind>,
    /// `f32` or `f64` (the backend's default otherwise: f32 on a GPU, f64 on the CPU).
    pub precision: Option<Precision>,
}

/// The series sampling per period for `S` steps: the largest divisor of `S` not above `max`
/// (16 by default), so that any accepted steps per period works (as in `simulate`).
pub fn series_sampling(steps_per_period: u32, max: u32) -> u32 {
    (1..=max.max(1))
        .rev()
        .find(|d| steps_per_period % d == 0)
        .unwrap_or(1)
}

fn count(name: FieldName, key: &str, v: Option<i64>, lo: i64) -> Result<Option<u32>> {
    match v {
        None => Ok(None),
        Some(n) if (lo..=u32::MAX as i64).contains(&n) => Ok(Some(n as u32)),
        Some(n) => Err(Error::invalid(
            name(key),
            n,
            format!("a whole number in [{lo}, {}]", u32::MAX),
        )),
    }
}

impl EnsembleOptions {
    /// The model: the given one, else `[dynamics] model`.
    pub fn model_kind(&self, r: &ResolvedConfig) -> ModelKind {
        self.model.unwrap_or(r.dynamics.model)
    }

    /// Parameters given as fixed values.
    fn fixed_values(&self) -> [(Param, Option<f64>); 9] {
        [
            (Param::Load, self.load),
            (Param::Damping, self.damping),
            (Param::Fh, self.fh),
            (Param::Omega, self.omega),
            (Param::Backlash, self.backlash),
            (Param::X0, self.x0),
            (Param::V0, self.v0),
            (Param::WearCycles, self.wear_cycles),
            (Param::WearCoefficient, self.wear_coefficient),
        ]
    }

    /// The stiffness source and the wear model of the run; `r` is the resolved configuration
    /// (its gear wear model is taken out for the study model).
    pub fn source(
        &self,
        r: &mut ResolvedConfig,
        name: FieldName,
    ) -> Result<(StiffnessSource, Box<dyn WearModel>)> {
        let dyn_model = self.model_kind(r);
        let per_pair = dyn_model.per_pair();
        if self.stiffness.is_some() {
            dyn_model.accept_fourier_file(&name("stiffness"), &name("model"))?;
        }
        Ok(match &self.stiffness {
            None if per_pair => (
                StiffnessSource::per_pair(dyn_model, dyn_model.setup(&r.config)?.model_params),
                Box::new(PairwiseWear {
                    config: r.config.clone(),
                    relief_per_trajectory: self
                        .sweep
                        .iter()
                        .chain(&self.sample)
                        .any(|s| s.trim_start().starts_with("tip_relief_um")),
                    model: dyn_model,
                }),
            ),
            Some(series) => (
                StiffnessSource::File {
                    series: series.clone(),
                    model: dyn_model,
                },
                Box::new(FixedStiffness {
                    series: series.clone(),
                }),
            ),
            None => (
                StiffnessSource::Gear {
                    representation: r.dynamics.stiffness,
                    harmonics: r.dynamics.harmonics,
                    model: dyn_model,
                },
                r.model.take().ok_or_else(|| {
                    Error::Inconsistent("no wear model for the configured gear pair".into())
                })?,
            ),
        })
    }

    /// The spec of the run: every value checked (naming it with `name`), the rest from `r`;
    /// `default_precision` applies when no precision was given.
    pub fn build_spec(
        &self,
        r: &ResolvedConfig,
        stiffness: StiffnessSource,
        default_precision: Precision,
        name: FieldName,
    ) -> Result<EnsembleSpec> {
        let d = &r.dynamics;
        let sweeps = self
            .sweep
            .iter()
            .map(|s| Sweep::parse_as(s, &name("sweep")))
            .collect::<Result<Vec<_>>>()?;
        let samples = self
            .sample
            .iter()
            .map(|s| {
                let s = Sample::parse_as(s, &name("sample"))?;
                s.param.check_ensemble(&name("sample"))?;
                Ok(s)
            })
            .collect::<Result<Vec<_>>>()?;
        let mut fixed = [0.0; Param::ALL.len()];
        fixed[Param::Load.index()] = d.load;
        fixed[Param::Damping.index()] = d.damping;
        fixed[Param::Fh.index()] = d.fh;
        fixed[Param::Omega.index()] = d.omega;
        fixed[Param::Backlash.index()] = d.backlash;
        fixed[Param::X0.index()] = d.x0;
        fixed[Param::V0.index()] = d.v0;
        fixed[Param::WearCycles.index()] = 0.0;
        fixed[Param::WearCoefficient.index()] = r.wear_coefficient_m2_per_n;
        // Not varied, a trajectory carries no relief of its own (the configured relief is in
        // the tables) and the torque is the configured one (informational: the load is
        // [dynamics] load).
        fixed[Param::TipReliefUm.index()] = 0.0;
        fixed[Param::TorqueNm.index()] = r.config.operating.torque_nm;
        // The friction coefficient of a model with friction is the configured one (its
        // `model_params` entry too); 0 (and not written) for the others.
        let mu = Param::FrictionCoefficient;
        if self.model_kind(r).sweepable().contains(&mu.name()) {
            fixed[mu.index()] = r.config.dynamics.friction_coefficient;
        }
        let varied: Vec<Param> = sweeps
            .iter()
            .map(|s| s.param)
            .chain(samples.iter().map(|s| s.param))
            .collect();
        for (p, v) in self.fixed_values() {
            let field = name(p.name());
            if let Some(v) = v {
                if varied.contains(&p) {
                    return Err(Error::invalid(
                        &field,
                        v,
                        format!(
                            "not given together with {}/{} {}",
                            name("sweep"),
                            name("sample"),
                            p.name()
                        ),
                    ));
                }
                fixed[p.index()] = p.check(&field, v)?;
            }
        }
        // A varied torque sets each trajectory's load (F_m = T / (r_b1 K_m l)): a fixed load
        // beside it would be ignored, yet recorded as `fixed.load`.
        if let (Some(v), true) = (self.load, varied.contains(&Param::TorqueNm)) {
            return Err(Error::invalid(
                name("load"),
                v,
                format!(
                    "not given together with {}/{} torque_nm (the torque sets each \
                     trajectory's load; leave out {})",
                    name("sweep"),
                    name("sample"),
                    name("load")
                ),
            ));
        }
        if !samples.is_empty() && self.trajectories.is_none() {
            return Err(Error::invalid(
                name("trajectories"),
                "(missing)",
                format!(
                    "the number of Monte Carlo draws (per grid point), required with {}",
                    name("sample")
                ),
            ));
        }
        if samples.is_empty() && self.trajectories.is_some_and(|n| n > 1) {
            return Err(Error::invalid(
                name("trajectories"),
                self.trajectories.unwrap_or(0),
                format!(
                    "1 without {}: with nothing random, every draw of a grid point would be \
                     the same trajectory",
                    name("sample")
                ),
            ));
        }
        let precision = self.precision.unwrap_or(default_precision);
        let mut dyn_cfg = d.clone();
        if let Some(p) = count(name, "periods", self.periods, 0)? {
            if p == 0 {
                return Err(Error::invalid(name("periods"), p, "a whole number >= 1"));
            }
            dyn_cfg.periods = p;
            if self.transient.is_none() {
                dyn_cfg.transient = p / 2;
            }
        }
        if let Some(t) = count(name, "transient", self.transient, 0)? {
            if t >= dyn_cfg.periods {
                return Err(Error::invalid(
                    name("transient"),
                    t,
                    format!("< the periods integrated ({})", dyn_cfg.periods),
                ));
            }
            dyn_cfg.transient = t;
        }
        if let Some(s) = count(name, "steps_per_period", self.steps_per_period, 0)? {
            let (lo, hi) = STEPS_PER_PERIOD_RANGE;
            if !(lo..=hi).contains(&s) {
                return Err(Error::invalid(
                    name("steps_per_period"),
                    s,
                    format!("integer in [{lo}, {hi}]"),
                ));
            }
            dyn_cfg.steps_per_period = s;
        }
        let mut settings: IntegrationSettings = dyn_cfg.settings(precision);
        settings.series_samples_per_period = series_sampling(
            settings.steps_per_period,
            settings.series_samples_per_period,
        );
        // F_m per N m of driving torque, for a varied torque_nm: F / (K_m l), F = T / r_b1.
        let load_per_torque_nm = if varied.contains(&Param::TorqueNm) {
            let pair = crate::gear::GearPair::new(&r.config)?;
            let km = crate::stiffness::unworn(&r.config)?.reference_mean_n_per_m;
            let l = crate::gear::backlash::reference_length_m(&r.config)?;
            1.0 / (pair.driving.base_radius_m * km * l)
        } else {
            0.0
        };
        let spec = EnsembleSpec {
            fixed,
            load_per_torque_nm,
            psi_rad: self.psi.unwrap_or(d.psi_rad),
            sweeps,
            samples,
            replicates: self.trajectories.unwrap_or(1),
            seed: self.seed,
            settings,
            stiffness,
        };
        spec.validate()?;
        Ok(spec)
    }
}

/// An ensemble ready to run, set up the one way both front ends use
/// ([`EnsembleOptions::prepare`]): its spec, its backend and the wear model.
pub struct Prepared {
    /// The spec, every value checked.
    pub spec: EnsembleSpec,
    /// Where the batches are integrated.
    pub backend: Box<dyn Backend + Send + Sync>,
    /// `cpu` or `gpu` (hashed into the run id).
    pub family: String,
    /// Set when `auto` fell back to the CPU.
    pub warning: Option<String>,
    /// The resolved configuration as canonical JSON (hashed into the run id).
    pub canonical: String,
    /// Wear → stiffness.
    pub wear_model: Box<dyn WearModel>,
}

impl EnsembleOptions {
    /// Check every input, then open the backend and build the spec: the inputs first, so a bad
    /// value fails before any adapter is opened; without a precision a GPU integrates in f32
    /// and the CPU in f64 (its reference precision). `name` spells a field as the user wrote it.
    pub fn prepare(
        &self,
        mut r: ResolvedConfig,
        backend: BackendKind,
        adapter: Option<&str>,
        name: FieldName,
    ) -> Result<Prepared> {
        let (source, wear_model) = self.source(&mut r, name)?;
        self.build_spec(&r, source.clone(), Precision::F64, name)?;
        let (backend, warning) =
            select_backend(backend, adapter, self.precision.unwrap_or(Precision::F32))?;
        let family = backend_family(backend.as_ref());
        let default_precision = if family == "gpu" {
            Precision::F32
        } else {
            Precision::F64
        };
        let spec = self.build_spec(&r, source, default_precision, name)?;
        Ok(Prepared {
            spec,
            backend,
            family,
            warning,
            canonical: r.canonical,
            wear_model,
        })
    }
}

impl Prepared {
    /// The runner of this ensemble, classifying with the analysis' rules.
    pub fn runner(&self) -> Runner<'_> {
        Runner {
            spec: &self.spec,
            config: self.canonical.clone(),
            backend: self.backend.as_ref(),
            backend_family: self.family.clone(),
            model: self.wear_model.as_ref(),
            classify: &analysis_classifier,
        }
    }
}
