//! The parameters an ensemble may vary, with their names, CSV columns and allowed domains.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// A parameter that `--sweep` and `--sample` may vary (and `--load` etc. may fix).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Param {
    /// Mean load `F_m` (dimensionless).
    Load,
    /// Wear cycles `N` of the pinion (cycles).
    WearCycles,
    /// Archard wear coefficient `k_w`, m²/N.
    WearCoefficient,
    /// Mesh frequency ratio `w_h` (dimensionless).
    Omega,
    /// Damping ratio `xi` (dimensionless).
    Damping,
    /// Half backlash `b` (dimensionless).
    Backlash,
    /// Excitation amplitude factor `f_h` (dimensionless).
    Fh,
    /// Initial displacement `x(0)` (dimensionless).
    X0,
    /// Initial velocity `x'(0)` (dimensionless).
    V0,
    /// Tip relief `C_a` of both gears, um, carried by each trajectory of the pair-wise model
    /// (start diameters and shape from `[gear.*.modification]`).
    TipReliefUm,
    /// Torque on the driving gear, N m: sets the mean load `F_m = T / (r_b1 K_m l)`.
    TorqueNm,
    /// Oil (inlet) temperature, degC (`[lubricant] oil_temperature_c`). A scenario input of
    /// `wear --dynamic --scenarios` only (not in [`Param::ALL`]).
    OilTemperatureC,
    /// Flank roughness Ra of both gears, um (`[gear.*] roughness_ra_um`; Rq follows). A
    /// scenario input only.
    RoughnessRaUm,
    /// ISO 3448 viscosity grade of the oil (`[lubricant] viscosity_grade`; discrete, drawn
    /// with `choice:`). A scenario input only.
    ViscosityGrade,
    /// Speed of the driven gear, rpm (`[operating] driven_speed_rpm`). A scenario input only.
    DrivenSpeedRpm,
    /// Friction coefficient `mu` of every tooth pair's sliding friction, carried by each
    /// trajectory of the friction model (`[dynamics] friction_coefficient` otherwise). Last in
    /// the enum (after the scenario inputs) so that every older parameter keeps its random
    /// stream word ([`Param::stream_word`]).
    FrictionCoefficient,
}

impl Param {
    /// Every parameter, in the fixed order used for random streams and value arrays.
    pub const ALL: [Param; 12] = [
        Param::Load,
        Param::WearCycles,
        Param::WearCoefficient,
        Param::Omega,
        Param::Damping,
        Param::Backlash,
        Param::Fh,
        Param::X0,
        Param::V0,
        Param::TipReliefUm,
        Param::TorqueNm,
        Param::FrictionCoefficient,
    ];

    /// The parameters only some models carry per trajectory (a model lists those it carries in
    /// its `Model::SWEEPABLE`, which names `TrajectoryParams::model_params[i]` by its `i`-th
    /// entry).
    pub const MODEL_CARRIED: [Param; 2] = [Param::TipReliefUm, Param::FrictionCoefficient];

    /// The scenario-only inputs of `wear --dynamic --scenarios` (the lubrication and the
    /// speed), after [`Param::ALL`] in index order. `gearwear ensemble` refuses them.
    pub const SCENARIO_ONLY: [Param; 4] = [
        Param::OilTemperatureC,
        Param::RoughnessRaUm,
        Param::ViscosityGrade,
        Param::DrivenSpeedRpm,
    ];

    /// Whether `gearwear ensemble` may vary it (it is in [`Param::ALL`], so it has a slot in
    /// [`ParamValues`]).
    pub fn in_ensemble(self) -> bool {
        self.index() < Param::ALL.len()
    }

    /// Refuse a parameter `gearwear ensemble` cannot vary; `field` names the input.
    pub fn check_ensemble(self, field: &str) -> Result<Param> {
        if self.in_ensemble() {
            return Ok(self);
        }
        Err(Error::invalid(
            field,
            self.name(),
            format!(
                "one of {} ({} are inputs of `gearwear wear --dynamic --scenarios`: an \
                 ensemble trajectory has no lubricated contact, and its speed is --omega)",
                Param::ALL.map(|p| p.name()).join(", "),
                Param::SCENARIO_ONLY.map(|p| p.name()).join(", ")
            ),
        ))
    }

    /// Whether a draw outside [`Param::domain`] is redrawn (truncating the distribution).
    /// The scenario-only physical inputs are not: their draw is kept and checked against the
    /// configuration's range for that scenario, an error naming the scenario when outside.
    pub fn redraws(self) -> bool {
        self.in_ensemble()
    }

    /// Position in [`Param::ALL`] (the scenario inputs follow, in [`Param::SCENARIO_ONLY`]
    /// order).
    pub fn index(self) -> usize {
        match self {
            Param::FrictionCoefficient => 11,
            p if (p as usize) < 11 => p as usize,
            p => p as usize + 1,
        }
    }

    /// The parameter word of its random stream: its place in the enum, so that a parameter
    /// added later (at the end) leaves every other's draws as they were.
    pub fn stream_word(self) -> u32 {
        self as u32
    }

    /// The name used in `--sweep NAME=...` and `--sample NAME=...`.
    pub fn name(self) -> &'static str {
        match self {
            Param::Load => "load",
            Param::WearCycles => "wear_cycles",
            Param::WearCoefficient => "wear_coefficient",
            Param::Omega => "omega",
            Param::Damping => "damping",
            Param::Backlash => "backlash",
            Param::Fh => "fh",
            Param::X0 => "x0",
            Param::V0 => "v0",
            Param::TipReliefUm => "tip_relief_um",
            Param::TorqueNm => "torque_nm",
            Param::OilTemperatureC => "oil_temperature_c",
            Param::RoughnessRaUm => "roughness_ra_um",
            Param::ViscosityGrade => "viscosity_grade",
            Param::DrivenSpeedRpm => "driven_speed_rpm",
            Param::FrictionCoefficient => "friction_coefficient",
        }
    }

    /// The command-line flag that fixes it (`--wear-cycles`): its name with dashes.
    pub fn flag(self) -> String {
        format!("--{}", self.name().replace('_', "-"))
    }

    /// The column name in `trajectories.csv` (with the unit where there is one).
    pub fn column(self) -> &'static str {
        match self {
            Param::WearCoefficient => "wear_coefficient_m2_per_n",
            p => p.name(),
        }
    }

    /// Axis label with unit, for plots.
    pub fn label(self) -> &'static str {
        match self {
            Param::Load => "mean load F_m (-)",
            Param::WearCycles => "wear cycles N (cycles)",
            Param::WearCoefficient => "wear coefficient k_w (m^2/N)",
            Param::Omega => "mesh frequency ratio w_h (-)",
            Param::Damping => "damping ratio xi (-)",
            Param::Backlash => "half backlash b (-)",
            Param::Fh => "excitation factor f_h (-)",
            Param::X0 => "initial displacement x0 (-)",
            Param::V0 => "initial velocity v0 (-)",
            Param::TipReliefUm => "tip relief C_a, both gears (µm)",
            Param::TorqueNm => "torque on the driving gear T (N m)",
            Param::OilTemperatureC => "oil temperature (degC)",
            Param::RoughnessRaUm => "flank roughness Ra, both gears (µm)",
            Param::ViscosityGrade => "ISO viscosity grade VG (mm^2/s at 40 degC)",
            Param::DrivenSpeedRpm => "driven gear speed (rpm)",
            Param::FrictionCoefficient => "friction coefficient mu (-)",
        }
    }

    /// Look a parameter up by its name (or its CSV column name).
    pub fn parse(name: &str, what: &str) -> Result<Param> {
        let n = name.trim();
        Param::ALL
            .iter()
            .chain(&Param::SCENARIO_ONLY)
            .copied()
            .find(|p| p.name() == n || p.column() == n)
            .ok_or_else(|| {
                Error::invalid(
                    what,
                    format!("`{name}`"),
                    format!(
                        "one of {}, or (scenario inputs) {}",
                        Param::ALL.map(|p| p.name()).join(", "),
                        Param::SCENARIO_ONLY.map(|p| p.name()).join(", ")
                    ),
                )
            })
    }

    /// The closed domain `[lo, hi]` a value of this parameter must lie in. This is the one table:
    /// `TrajectoryParams::validate`, the `[dynamics]` section of the config, the command-line
    /// flags and the ensemble's sweeps and samples all check against it. `[0, 1e12]` cycles and
    /// `[0, 1e-9]` m²/N for wear (Archard coefficients of lubricated steel are 1e-18..1e-13).
    pub fn domain(self) -> (f64, f64) {
        match self {
            Param::Load | Param::Fh => (-10.0, 10.0),
            Param::Damping => (0.0, 10.0),
            Param::Omega => (1e-3, 100.0),
            Param::Backlash => (0.0, 1e3),
            Param::X0 | Param::V0 => (-1e3, 1e3),
            Param::WearCycles => (0.0, 1e12),
            Param::WearCoefficient => (0.0, 1e-9),
            Param::TipReliefUm => (0.0, 1000.0),
            Param::TorqueNm => (0.0, 1e7),
            // `dynamics::model::friction::MU_RANGE`, written out: this table is below the
            // dynamics layer.
            Param::FrictionCoefficient => (0.0, 1.0),
            // The widest ranges any configuration accepts (the lowest pour point allowed to
            // `MAX_OIL_TEMPERATURE_C`; `[gear.*] roughness_ra_um`; the ISO 3448 grades;
            // `[operating] driven_speed_rpm`); each scenario is checked against its own.
            Param::OilTemperatureC => (-80.0, super::lubricant::MAX_OIL_TEMPERATURE_C),
            Param::RoughnessRaUm => (0.0, 10.0),
            Param::ViscosityGrade => (2.0, 3200.0),
            Param::DrivenSpeedRpm => (0.0, 1e6),
        }
    }

    /// Check that `value` is finite and in [`Param::domain`]; `field` names where it came from.
    pub fn check(self, field: &str, value: f64) -> Result<f64> {
        let (lo, hi) = self.domain();
        if value.is_finite() && value >= lo && value <= hi {
            Ok(value)
        } else {
            Err(Error::invalid(
                field,
                crate::error::fmt_num(value),
                format!(
                    "finite, in [{}, {}] for {}",
                    crate::error::fmt_num(lo),
                    crate::error::fmt_num(hi),
                    self.name()
                ),
            ))
        }
    }
}

impl std::fmt::Display for Param {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One value per [`Param`], indexed by [`Param::index`].
pub type ParamValues = [f64; 12];
