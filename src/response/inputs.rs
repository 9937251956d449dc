//! `gearwear response` as library calls: the user's inputs (the flags) checked, naming the
//! flag ([`ResponseInputs::resolve`]), then the sweeps run on a backend
//! ([`ResolvedResponse::run`]). The files, JSON and text are `crate::report::response_out`.

use super::{response, ResponseResult, ResponseSpec, SweptParam};
use crate::backend::select::{select_backend, BackendKind};
use crate::config::Config;
use crate::dynamics::recording_settings;
use crate::dynamics::{ModelKind, Precision, TrajectoryParams};
use crate::ensemble::sweep::Sweep;
use crate::error::{Error, Result};

/// Periods of `--transient` when it is not given.
pub const DEFAULT_TRANSIENT: u32 = 120;

/// The inputs of one `gearwear response` run, as the flags give them.
#[derive(Debug, Clone)]
pub struct ResponseInputs {
    /// `--sweep NAME=LO:HI:N` (NAME: omega, load or damping).
    pub sweep: String,
    /// `--load`: the chains' mean loads (empty: `dynamics.load`).
    pub loads: Vec<f64>,
    /// `--wear-cycles`: the chains' wear states (empty: unworn).
    pub wear_cycles: Vec<f64>,
    /// `--model` (`None`: `dynamics.model`).
    pub model: Option<ModelKind>,
    /// `--periods` integrated at each value.
    pub periods: u32,
    /// `--transient` (`None`: [`DEFAULT_TRANSIENT`]).
    pub transient: Option<u32>,
    /// `--samples-per-period` of the statistics' series (a divisor of the steps per period).
    pub samples_per_period: u32,
    /// `--precision`.
    pub precision: Precision,
    /// `--backend`: `cpu`, `gpu` or `auto`.
    pub backend: String,
}

/// A checked response run, before a backend is opened.
#[derive(Debug, Clone)]
pub struct ResolvedResponse {
    /// The sweeps.
    pub spec: ResponseSpec,
    /// The chains' loads (each with every wear state).
    pub loads: Vec<f64>,
    /// The chains' wear states.
    pub cycles: Vec<f64>,
    /// Where to run.
    pub backend: BackendKind,
}

/// A finished response run.
#[derive(Debug, Clone)]
pub struct ResponseRun {
    /// What was run.
    pub spec: ResponseSpec,
    /// The curves, jumps and hysteresis.
    pub result: ResponseResult,
    /// The chains' loads (each with every wear state).
    pub loads: Vec<f64>,
    /// The chains' wear states.
    pub cycles: Vec<f64>,
    /// The backend's name.
    pub backend: String,
}

impl ResponseInputs {
    /// Check every input against `config` and build the sweeps' spec.
    pub fn resolve(&self, config: &Config) -> Result<ResolvedResponse> {
        let d = &config.dynamics;
        let sweep = Sweep::parse(&self.sweep)?;
        let param = SweptParam::parse(sweep.param.name())?;
        super::check_size(
            sweep.n,
            self.loads.len().max(1) * self.wear_cycles.len().max(1),
        )?;
        if param == SweptParam::Load && !self.loads.is_empty() {
            return Err(Error::invalid(
                "--load",
                format!("{:?}", self.loads),
                "not given with --sweep load=... (the sweep sets the load of every chain; leave \
             out --load)",
            ));
        }
        let values: Vec<f64> = (0..sweep.n).map(|k| sweep.value(k)).collect();
        let model = self.model.unwrap_or(d.model);
        let loads = if self.loads.is_empty() {
            vec![d.load]
        } else {
            self.loads.clone()
        };
        let cycles = if self.wear_cycles.is_empty() {
            vec![0.0]
        } else {
            self.wear_cycles.clone()
        };
        let s = d.steps_per_period;
        if self.samples_per_period == 0 || s % self.samples_per_period != 0 {
            return Err(Error::invalid(
                "--samples-per-period",
                self.samples_per_period,
                format!("a divisor of the steps per period ({s})"),
            ));
        }
        let transient = self.transient.unwrap_or(DEFAULT_TRANSIENT);
        if self.periods == 0 {
            return Err(Error::invalid("--periods", 0, "an integer >= 1"));
        }
        if transient >= self.periods {
            return Err(match self.transient {
                Some(t) => {
                    Error::invalid("--transient", t, format!("< --periods ({})", self.periods))
                }
                None => Error::invalid(
                    "--periods",
                    self.periods,
                    format!(
                    "> the default --transient ({DEFAULT_TRANSIENT}); pass a --transient below \
                     {} too",
                    self.periods
                ),
                ),
            });
        }
        let mut tables = Vec::new();
        for &n in &cycles {
            // The multi-DOF model reads the pair-wise tables; its chains carry the whole state
            // (gear rotations, bearing translations, shafts) from value to value.
            let curve = crate::dynamics::curve::model_stiffness(config, model, n)?;
            tables.push(curve.table(s)?);
        }
        let model_params = model.setup(config)?.model_params;
        let mut chains = Vec::new();
        for &load in &loads {
            for k in 0..cycles.len() {
                let p = TrajectoryParams {
                    load,
                    stiffness_index: k as u32,
                    model_params,
                    ..d.params()
                };
                p.validate(tables.len())?;
                chains.push(p);
            }
        }
        let mut settings = recording_settings(s, self.periods, transient);
        settings.series_samples_per_period = self.samples_per_period;
        settings.series_periods = settings.recorded_periods();
        settings.precision = self.precision;
        let spec = ResponseSpec {
            model,
            tables,
            psi_rad: d.psi_rad,
            param,
            values,
            chains,
            settings,
        };
        spec.validate()?;
        let backend: BackendKind = self.backend.parse()?;
        Ok(ResolvedResponse {
            spec,
            loads,
            cycles,
            backend,
        })
    }
}

impl ResolvedResponse {
    /// Run on the backend in the spec's precision; `warn` hears a backend fallback.
    pub fn run(self, warn: &dyn Fn(&str)) -> Result<ResponseRun> {
        let (backend, warning) = select_backend(self.backend, None, self.spec.settings.precision)?;
        if let Some(w) = warning {
            warn(&w);
        }
        let result = response(&self.spec, backend.as_ref())?;
        Ok(ResponseRun {
            spec: self.spec,
            result,
            loads: self.loads,
            cycles: self.cycles,
            backend: backend.name(),
        })
    }
}

impl ResponseRun {
    /// Each chain's name in the JSON (`F_m = 0.04, N = 0e0`), loads outer, wear states inner.
    pub fn chain_names(&self) -> Vec<String> {
        let cycles = &self.cycles;
        self.loads
            .iter()
            .flat_map(|l| cycles.iter().map(move |n| format!("F_m = {l}, N = {n:e}")))
            .collect()
    }
}
