//! `gearwear basins` as one library call: the user's inputs (flags on the command line) checked,
//! naming the flag, then the basin map of one parameter set or the maps continued against the
//! wear cycles or the load ([`BasinsInputs::run`]). The files, JSON and text of the result are
//! `crate::report::basins_out`; the command only parses, calls and prints.

use super::catalogue::Matching;
use super::continuation::{continue_basins, Continuation};
use super::{basin_map, Axis, BasinGrid, BasinMap, BasinSpec};
use crate::backend::select::{select_backend, BackendKind};
use crate::config::param::Param;
use crate::config::Config;
use crate::dynamics::{IntegrationSettings, ModelKind, PhaseTable, Precision, TrajectoryParams};
use crate::error::{Error, Result};

/// The parameter a basin continuation steps (`--continue NAME=LO:HI:N`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Continued {
    /// The wear cycles `N` (each value a worn stiffness).
    WearCycles,
    /// The mean load `F_m`.
    Load,
}

impl Continued {
    /// The name in files and titles.
    pub fn name(self) -> &'static str {
        match self {
            Continued::WearCycles => "wear_cycles",
            Continued::Load => "load",
        }
    }
}

/// Parse `NAME=LO:HI:N` (NAME `wear_cycles` or `load`, `LO < HI`, `2 <= N <= 1000`, both ends
/// in the parameter's domain) into the parameter and its `N` evenly spaced values, `HI` exact.
pub fn parse_continue(text: &str) -> Result<(Continued, Vec<f64>)> {
    let (name, rest) = text.split_once('=').ok_or_else(|| {
        Error::invalid(
            "--continue",
            format!("`{text}`"),
            "NAME=LO:HI:N with NAME wear_cycles or load",
        )
    })?;
    let (which, param) = match name.trim() {
        "wear_cycles" | "wear" => (Continued::WearCycles, Param::WearCycles),
        "load" => (Continued::Load, Param::Load),
        other => {
            return Err(Error::invalid(
                "--continue",
                format!("`{other}`"),
                "wear_cycles or load (the parameter the basin fractions are continued against)",
            ))
        }
    };
    let parts: Vec<&str> = rest.split(':').collect();
    let bad = |why: String| {
        Error::invalid(
            "--continue",
            format!("`{text}`"),
            format!("NAME=LO:HI:N with LO < HI and N an integer >= 2 ({why})"),
        )
    };
    if parts.len() != 3 {
        return Err(bad(format!("{} `:`-separated fields", parts.len())));
    }
    let num = |s: &str, what: &str| -> Result<f64> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| bad(format!("{what} `{s}` is not a number")))?;
        param.check(&format!("--continue {} {what}", param.name()), v)
    };
    let lo = num(parts[0], "LO")?;
    let hi = num(parts[1], "HI")?;
    let n: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| bad(format!("N `{}` is not a whole number", parts[2])))?;
    if n < 2 {
        return Err(Error::invalid(
            "--continue N",
            n,
            "an integer >= 2 (a continuation of one value is a single map: drop --continue)",
        ));
    }
    if n > 1000 {
        return Err(Error::invalid("--continue N", n, "an integer in [2, 1000]"));
    }
    if lo >= hi {
        return Err(bad(format!("LO {lo} >= HI {hi}")));
    }
    let values = (0..n)
        .map(|k| {
            if k + 1 == n {
                hi
            } else {
                lo + (hi - lo) * (k as f64 / (n - 1) as f64)
            }
        })
        .collect();
    Ok((which, values))
}

/// The inputs of one `gearwear basins` run, as the flags give them (`None`: the configuration's
/// `[dynamics]` value).
#[derive(Debug, Clone)]
pub struct BasinsInputs {
    /// `--x0 LO:HI:N`, the initial displacements.
    pub x0: String,
    /// `--v0 LO:HI:N`, the initial velocities.
    pub v0: String,
    /// `--model`.
    pub model: Option<ModelKind>,
    /// `--load`.
    pub load: Option<f64>,
    /// `--omega`.
    pub omega: Option<f64>,
    /// `--wear-cycles` (0: unworn).
    pub wear_cycles: Option<f64>,
    /// `--continue NAME=LO:HI:N`, parsed ([`parse_continue`]).
    pub continued: Option<(Continued, Vec<f64>)>,
    /// `--periods`, integrated per trajectory (>= 1).
    pub periods: u32,
    /// `--transient`, discarded.
    pub transient: u32,
    /// `--points`, Poincaré points recorded per trajectory.
    pub points: u32,
    /// `--tolerance` of the attractor matching (default: the precision's).
    pub tolerance: Option<f64>,
    /// `--proximity`.
    pub proximity: f64,
    /// `--aperiodic-tolerance`.
    pub aperiodic_tolerance: f64,
    /// `--continuation-threshold`.
    pub continuation_threshold: f64,
    /// `--lyapunov`.
    pub lyapunov: bool,
    /// `--batch`, trajectories per backend call.
    pub batch: usize,
    /// `--backend` (`cpu`, `gpu` or `auto`).
    pub backend: String,
    /// `--precision`.
    pub precision: Precision,
}

/// The result of a run: the map of one parameter set, or the maps continued.
#[derive(Debug, Clone)]
pub enum BasinsResult {
    /// One map.
    Single(BasinMap),
    /// The maps continued against `Continued`.
    Continued(Continued, Continuation),
}

/// A finished `gearwear basins` run and what every output names beside the maps.
#[derive(Debug, Clone)]
pub struct BasinsRun {
    /// The model integrated.
    pub model: ModelKind,
    /// The backend's name.
    pub backend: String,
    /// The spec of the first map (the parameters, the grid, the settings).
    pub spec: BasinSpec,
    /// The wear cycles of the run (of the first map when the load is continued).
    pub cycles: f64,
    /// The maps.
    pub result: BasinsResult,
}

/// Everything but the wear state and the load, fixed for a run.
struct Setup<'a> {
    config: &'a Config,
    model: ModelKind,
    base: TrajectoryParams,
    grid: BasinGrid,
    settings: IntegrationSettings,
    matching: Matching,
    batch: usize,
}

impl Setup<'_> {
    /// The phase table of the model after `cycles` wear cycles.
    fn table(&self, cycles: f64) -> Result<PhaseTable> {
        let s = self.settings.steps_per_period;
        crate::dynamics::curve::model_stiffness(self.config, self.model, cycles)?.table(s)
    }

    fn spec(&self, cycles: f64, load: f64) -> Result<BasinSpec> {
        let base = TrajectoryParams { load, ..self.base };
        base.validate(1)?;
        Ok(BasinSpec {
            model: self.model,
            table: self.table(cycles)?,
            psi_rad: self.config.dynamics.psi_rad,
            base,
            grid: self.grid,
            settings: self.settings.clone(),
            matching: self.matching,
            batch: self.batch,
        })
    }
}

impl BasinsInputs {
    /// The files a run with `--out` may write (the output directory is claimed for them
    /// first; `labels.u16` only with `--labels`, claimed always so that a stale one is known).
    pub fn output_files(&self) -> Vec<String> {
        let mut files: Vec<String> = vec!["basins.json".into(), "labels.u16".into()];
        match &self.continued {
            None => files.push("basins.png".into()),
            Some((_, values)) => {
                files.push("basin_fractions.svg".into());
                files.extend((0..values.len()).map(|k| format!("basins_{k}.png")));
            }
        }
        files
    }

    /// Everything fixed for the run, every flag checked.
    fn setup<'a>(&self, config: &'a Config) -> Result<(Setup<'a>, f64)> {
        let d = &config.dynamics;
        let grid = BasinGrid {
            x0: Axis::parse("--x0", &self.x0)?,
            v0: Axis::parse("--v0", &self.v0)?,
        };
        grid.validate()?;
        let model = self.model.unwrap_or(d.model);
        let mut base = d.params();
        if let Some(l) = self.load {
            base.load = Param::Load.check("--load", l)?;
        }
        if let Some(w) = self.omega {
            base.omega = Param::Omega.check("--omega", w)?;
        }
        let cycles = match self.wear_cycles {
            Some(n) => Param::WearCycles.check("--wear-cycles", n)?,
            None => 0.0,
        };
        base.model_params = model.setup(config)?.model_params;
        if self.periods == 0 {
            return Err(Error::invalid(
                "--periods",
                0,
                ">= 1 (mesh periods integrated; T = 0 records nothing)",
            ));
        }
        let mut settings =
            crate::dynamics::recording_settings(d.steps_per_period, self.periods, self.transient);
        settings.poincare_points = self.points;
        settings.series_samples_per_period = 0;
        settings.series_periods = 0;
        settings.lyapunov = self.lyapunov;
        settings.precision = self.precision;
        let mut matching = Matching::default_for(self.precision);
        if let Some(t) = self.tolerance {
            matching.tolerance = t;
        }
        matching.proximity = self.proximity;
        matching.aperiodic = self.aperiodic_tolerance;
        let setup = Setup {
            config,
            model,
            base,
            grid,
            settings,
            matching,
            batch: self.batch,
        };
        Ok((setup, cycles))
    }

    /// Run: every input checked before a backend is opened; `warn` hears a backend fallback,
    /// `progress` the progress lines (initial states of a large map, values of a continuation).
    pub fn run(
        &self,
        config: &Config,
        warn: &dyn Fn(&str),
        progress: &(dyn Fn(&str) + Sync),
    ) -> Result<BasinsRun> {
        let (setup, cycles) = self.setup(config)?;
        let base = setup.base;
        let first = setup.spec(
            match &self.continued {
                Some((Continued::WearCycles, v)) => v[0],
                _ => cycles,
            },
            match &self.continued {
                Some((Continued::Load, v)) => v[0],
                _ => base.load,
            },
        )?;
        first.validate()?;
        let kind: BackendKind = self.backend.parse()?;
        let (backend, warning) = select_backend(kind, None, self.precision)?;
        if let Some(w) = warning {
            warn(&w);
        }
        let result = match &self.continued {
            None => BasinsResult::Single(basin_map(&first, backend.as_ref(), &|done, total| {
                if total > first.batch_len() {
                    progress(&format!("basins: {done} of {total} initial states"));
                }
            })?),
            Some((which, values)) => {
                let which = *which;
                let c = continue_basins(
                    which.name(),
                    values,
                    &|v| match which {
                        Continued::WearCycles => setup.spec(v, base.load),
                        Continued::Load => setup.spec(cycles, v),
                    },
                    backend.as_ref(),
                    self.continuation_threshold,
                    &|k, done, total| {
                        if done == total {
                            progress(&format!("basins: value {} of {} done", k + 1, values.len()));
                        }
                    },
                )?;
                BasinsResult::Continued(which, c)
            }
        };
        Ok(BasinsRun {
            model: setup.model,
            backend: backend.name(),
            spec: first,
            cycles,
            result,
        })
    }
}
