//! The inputs of one `simulate` run as a user gives them — each optional, the configuration's
//! `[dynamics]` section otherwise — checked, naming the user's own spelling of the field, and
//! resolved into a [`SimulationSpec`]. `gearwear simulate` (fields are flags, `--load`) and the
//! Python package (fields are keyword arguments, `load`) both go through here, so that both
//! accept and refuse exactly the same values with the same messages.

use crate::config::param::Param;
use crate::config::Config;
use crate::dynamics::curve::StiffnessCurve;
use crate::dynamics::nodes::STEPS_PER_PERIOD_RANGE;
use crate::dynamics::{ModelKind, TrajectoryParams};
use crate::error::{check_range, Error, Result};
use crate::fourier::FourierSeries;
use crate::simulation::SimulationSpec;

/// Where a [`SimulateInputs`] takes its normalised mesh stiffness from.
#[derive(Debug, Clone, Default)]
pub enum StiffnessInput {
    /// The configured gear pair's physics (worn by `wear_cycles`).
    #[default]
    Gear,
    /// A user's Fourier series (a `fourier.json` file or the same object), with a label that
    /// says where it came from (`Fourier file k.json (2 harmonics)`).
    Fourier {
        /// The series, `kbar(Y) = a0 + sum a_h cos(2 pi h Y) + b_h sin(2 pi h Y)`.
        series: FourierSeries,
        /// Where it came from, in words.
        label: String,
    },
}

impl StiffnessInput {
    /// A Fourier file (`fourier.json` of `gearwear stiffness --out`), labelled as
    /// [`crate::dynamics::curve::file_stiffness`] labels it.
    pub fn from_file(path: &std::path::Path) -> Result<Self> {
        let series = FourierSeries::read(path)?;
        Ok(StiffnessInput::Fourier {
            label: format!(
                "Fourier file {} ({} harmonics)",
                path.display(),
                series.harmonics
            ),
            series,
        })
    }
}

/// One trajectory's inputs; `None` takes the configuration's `[dynamics]` value. Counts are
/// `i64` so that a negative value is refused with its range rather than wrapped.
#[derive(Debug, Clone, Default)]
pub struct SimulateInputs {
    /// Mean load `F_m` (dimensionless).
    pub load: Option<f64>,
    /// Wear cycles `N` of the driven gear (0: unworn).
    pub wear_cycles: Option<f64>,
    /// Mesh frequency ratio `w_h = omega_h / omega_n`.
    pub omega: Option<f64>,
    /// Damping ratio `xi`.
    pub damping: Option<f64>,
    /// Half backlash `b` (dimensionless).
    pub backlash: Option<f64>,
    /// Excitation amplitude factor `f_h`.
    pub fh: Option<f64>,
    /// Excitation phase `psi`, rad.
    pub psi: Option<f64>,
    /// Initial displacement `x(0)`.
    pub x0: Option<f64>,
    /// Initial velocity `x'(0)`.
    pub v0: Option<f64>,
    /// Mesh periods integrated, transient included.
    pub periods: Option<i64>,
    /// Mesh periods discarded as transient.
    pub transient: Option<i64>,
    /// RK4 steps per mesh period `S`.
    pub steps_per_period: Option<i64>,
    /// Fourier harmonics of the gear stiffness.
    pub harmonics: Option<usize>,
    /// The stiffness source.
    pub stiffness: StiffnessInput,
    /// The dynamic model (`[dynamics] model` otherwise).
    pub model: Option<ModelKind>,
}

/// The user's spelling of a field named by its snake-case key (`steps_per_period`): the CLI
/// gives `--steps-per-period`, Python gives `steps_per_period`.
pub type FieldName<'a> = &'a dyn Fn(&str) -> String;

/// The CLI's spelling of a field: `--` and the key with dashes (`--steps-per-period`).
pub fn flag_name(key: &str) -> String {
    format!("--{}", key.replace('_', "-"))
}

fn count(name: FieldName, key: &str, v: Option<i64>, default: u32) -> Result<u32> {
    match v {
        None => Ok(default),
        Some(n) if (0..=u32::MAX as i64).contains(&n) => Ok(n as u32),
        Some(n) => Err(Error::invalid(
            name(key),
            n,
            format!("integer in [0, {}]", u32::MAX),
        )),
    }
}

impl SimulateInputs {
    /// Check every given value against its range (naming it with `name`), fill the rest from
    /// `config`, and build the stiffness of the chosen model: the spec `simulate` solves.
    pub fn resolve(&self, config: &Config, name: FieldName) -> Result<SimulationSpec> {
        let d = &config.dynamics;
        let mut params = TrajectoryParams {
            load: self.load.unwrap_or(d.load),
            damping: self.damping.unwrap_or(d.damping),
            fh: self.fh.unwrap_or(d.fh),
            omega: self.omega.unwrap_or(d.omega),
            backlash: self.backlash.unwrap_or(d.backlash),
            x0: self.x0.unwrap_or(d.x0),
            v0: self.v0.unwrap_or(d.v0),
            stiffness_index: 0,
            _pad: 0,
            model_params: [0.0; crate::dynamics::params::MODEL_PARAMS],
        };
        // Each value given is checked against the one parameter table, naming the user's field
        // (values from the config were checked at load, naming their keys).
        for (p, key, v) in [
            (Param::Load, "load", self.load),
            (Param::Damping, "damping", self.damping),
            (Param::Fh, "fh", self.fh),
            (Param::Omega, "omega", self.omega),
            (Param::Backlash, "backlash", self.backlash),
            (Param::X0, "x0", self.x0),
            (Param::V0, "v0", self.v0),
        ] {
            if let Some(v) = v {
                p.check(&name(key), v)?;
            }
        }
        params.validate(1)?;
        let psi = self.psi.unwrap_or(d.psi_rad);
        check_range(&name("psi"), psi, -1e3, 1e3)?;
        let steps = count(
            name,
            "steps_per_period",
            self.steps_per_period,
            d.steps_per_period,
        )?;
        let (lo, hi) = STEPS_PER_PERIOD_RANGE;
        if !(lo..=hi).contains(&steps) {
            return Err(Error::invalid(
                name("steps_per_period"),
                steps,
                format!("integer in [{lo}, {hi}]"),
            ));
        }
        let periods = count(name, "periods", self.periods, d.periods)?;
        let transient = count(name, "transient", self.transient, d.transient)?;
        if periods == 0 {
            return Err(Error::invalid(name("periods"), periods, ">= 1"));
        }
        if transient >= periods {
            return Err(Error::invalid(
                name("transient"),
                transient,
                format!("< {} ({periods})", name("periods")),
            ));
        }
        let harmonics = self.harmonics.unwrap_or(d.harmonics);
        if !(1..=crate::config::MAX_HARMONICS).contains(&harmonics) {
            return Err(Error::invalid(
                name("harmonics"),
                harmonics,
                format!("integer in [1, {}]", crate::config::MAX_HARMONICS),
            ));
        }
        if let Some(c) = self.wear_cycles {
            check_range(&name("wear_cycles"), c, 0.0, 1e12)?;
        }
        let model = self.model.unwrap_or(d.model);
        let per_pair = model.per_pair();
        let setup = model.setup(config)?;
        params.model_params = setup.model_params;
        let model_label = (!setup.label.is_empty()).then(|| format!(", {}", setup.label));
        let stiffness_name = name("stiffness");
        if let StiffnessInput::Fourier { .. } = &self.stiffness {
            model.accept_fourier_file(&stiffness_name, &name("model"))?;
        }
        let mut stiffness = match (&self.stiffness, self.wear_cycles) {
            (StiffnessInput::Gear, cycles) if per_pair => {
                crate::dynamics::curve::pairwise_stiffness(config, cycles.unwrap_or(0.0))?
                    .0
                    .with_model(model)?
            }
            (StiffnessInput::Fourier { .. }, Some(c)) => {
                return Err(Error::invalid(
                    name("wear_cycles"),
                    c,
                    format!(
                        "not given together with {stiffness_name} (a Fourier series has no \
                         wear model)"
                    ),
                ))
            }
            (StiffnessInput::Fourier { series, label }, None) => {
                StiffnessCurve::from_fourier(label.clone(), series.clone()).with_model(model)?
            }
            (StiffnessInput::Gear, cycles) => crate::dynamics::curve::study_stiffness(
                config,
                cycles.unwrap_or(0.0),
                d.stiffness,
                harmonics,
            )?
            .0
            .with_model(model)?,
        };
        if let Some(l) = model_label {
            stiffness.label.push_str(&l);
        }
        Ok(SimulationSpec {
            params,
            psi_rad: psi,
            settings: crate::dynamics::recording_settings(steps, periods, transient),
            stiffness,
        })
    }
}
