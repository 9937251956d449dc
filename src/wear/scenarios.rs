//! Ensembles of dynamic wear scenarios: the dynamic wear loop ([`super::dynamic`]) for many
//! trajectories in lockstep, one ensemble solve per block on the chosen backend with one phase
//! table per trajectory (each trajectory's own worn profiles).
//!
//! Sampled inputs (`--sample NAME=DIST`, [`crate::ensemble::sample`], drawn with the
//! counter-based Philox streams of [`crate::ensemble::rng`], so scenario `i` is the same
//! whatever the run's size): `wear_coefficient` (m^2/N; a lognormal, since wear coefficients
//! scatter over an order of magnitude), `torque_nm` (the pair load scales as the torque: `F_m`
//! and the wear's normal force both), `omega` (`w_h`), `tip_relief_um` (added to each pair's
//! separation through the relief channels; needs the tip relief start diameters), `x0`, `v0`
//! (the first block's initial state), `damping`, `fh`, `backlash`, `load`.
//!
//! **Lubrication and speed.** With `[wear] law = "lambda"` and `[lubricant]` a scenario may
//! also sample `oil_temperature_c` (degC), `roughness_ra_um` (Ra of both flanks, um; each
//! flank's Rq keeps its configured ratio to Ra) and `viscosity_grade` (discrete, `choice:` of
//! the built-in ISO VG grades of the configured base oil); `driven_speed_rpm` also without
//! it. Such a scenario is the single-pair loop of [`Scenario::config`]: its own pair and
//! `lambda` law ([`ScenarioTerms`], taken by [`WearLoop::apply_with`]); the others take the
//! loop's, so a run that samples none of these computes what it did before, bit for bit. A
//! sampled speed changes the film's entrainment speed and the mesh frequency ratio, `omega =
//! w_h x speed / [operating] driven_speed_rpm` (the natural frequency does not depend on the
//! speed), so it is refused together with a sampled `omega`. A draw outside its configuration's
//! range is an error naming the scenario ([`ScenarioSpec::scenario`]).
//!
//! **Checkpoints.** After every block its records are written once, atomically, to
//! `blocks/bNNNNN.json`, and then the ensemble state (depths, dynamic start states, the blocks
//! done) to `checkpoint.json` in the output directory (compact JSON); a run that finds a
//! checkpoint of the same specification resumes after its last finished block. Every block is
//! a deterministic function of the states it starts from (the CPU backend's bits do not depend
//! on threads or batch sizes; JSON keeps f64 exactly), so a resumed run equals the
//! uninterrupted one bit for bit.
//!
//! **Shards.** [`run_shard`] runs shard `I/N` ([`Shard::range`], the rule of `gearwear
//! ensemble`): the scenario ids of its range, each the same as in the unsharded run (its
//! Philox stream is its id's; the CPU backend's bits do not depend on the ensemble's size). Its
//! checkpoint carries the shard, the specification and an [`identity`] hash of the
//! configuration, backend family and gearwear version; [`merge`] checks them and writes the
//! files the unsharded run writes, byte for byte.

use super::dynamic::{
    block_settings, check_blocks, check_params, class_label, BlockReport, LoopState, WearLoop,
};
use crate::backend::Backend;
use crate::config::param::Param;
use crate::config::Config;
use crate::dynamics::model::pairwise::TIP_RELIEF_UM;
use crate::dynamics::{EnsembleProblem, IntegrationSettings, ModelKind, TrajectoryParams};
use crate::ensemble::output::wilson_95;
use crate::ensemble::sample::Sample;
use crate::ensemble::shard::Shard;
use crate::error::{Error, Result};
use crate::io::csv::{Cell, CsvTable};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};
use std::path::{Path, PathBuf};

pub mod adaptive;
pub mod files;
pub mod spectrum;

/// Format tag of the checkpoint file.
/// `-4`: a scenario may carry its sampled oil temperature, roughness, viscosity grade and
/// speed (an older gearwear would resume such a checkpoint without them).
pub const CHECKPOINT_FORMAT: &str = "gearwear-dynamic-wear-checkpoint-4";

/// The class of a scenario whose tooth has worn through (it stops there).
pub const WORN_THROUGH: &str = "worn-through";

/// Most scenarios of one run.
pub const MAX_SCENARIOS: usize = 1 << 20;

/// The checkpoint's file name in the output directory.
pub const CHECKPOINT: &str = "checkpoint.json";

/// The folder of the finished blocks' records (`bNNNNN.json`, one per block, written once).
pub const BLOCKS: &str = "blocks";

/// The files a scenario run (or a merge of its shards) writes into its output directory.
pub const FILES: [&str; 3] = [CHECKPOINT, "trajectories.csv", "summary.json"];

/// The located transitions of an adaptive run ([`adaptive`]), one row per scenario and
/// transition.
pub const TRANSITIONS_CSV: &str = "transitions.csv";

/// The files an adaptive scenario run (or a merge of its shards) writes into its directory.
pub const ADAPTIVE_FILES: [&str; 4] = [
    CHECKPOINT,
    "trajectories.csv",
    TRANSITIONS_CSV,
    "summary.json",
];

/// Write `value` as pretty JSON, atomically (the summary of a run).
fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<()> {
    crate::io::write_json_atomic(path, value)
}

/// What a scenario ensemble runs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ScenarioSpec {
    /// Scenarios.
    pub scenarios: usize,
    /// Seed of the random streams.
    pub seed: u64,
    /// Sampled inputs.
    pub samples: Vec<Sample>,
    /// Cycles of the run.
    pub cycles: f64,
    /// Blocks `K`.
    pub blocks: usize,
    /// The base trajectory parameters (those not sampled).
    pub params: TrajectoryParams,
    /// Excitation phase, rad.
    pub psi_rad: f64,
    /// Integration settings of each block (the recording is set by [`block_settings`]).
    pub settings: IntegrationSettings,
    /// Recorded periods the forces are averaged over.
    pub series_periods: u32,
    /// The dynamic-factor threshold of the exceedance probability.
    pub dynamic_factor_threshold: f64,
}

/// One scenario's sampled inputs.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Scenario {
    /// Its trajectory parameters (the first block's initial state in `x0`, `v0`; the tip
    /// relief in `model_params`).
    pub params: TrajectoryParams,
    /// Its wear coefficient, m^2/N.
    pub wear_coefficient_m2_per_n: f64,
    /// Its torque over the configured one (scales the wear's normal force, and so the film's
    /// load in the lambda law).
    pub force_scale: f64,
    /// Its oil temperature, degC (sampled `oil_temperature_c`; absent: the configured one).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oil_temperature_c: Option<f64>,
    /// Its flank roughness Ra of both gears, um (sampled `roughness_ra_um`; absent: the
    /// configured ones).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub roughness_ra_um: Option<f64>,
    /// Its ISO viscosity grade (sampled `viscosity_grade`; absent: the configured oil).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub viscosity_grade: Option<u32>,
    /// Its driven gear speed, rpm (sampled `driven_speed_rpm`; absent: the configured one;
    /// `params.omega` is scaled with it).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub driven_speed_rpm: Option<f64>,
}

impl Scenario {
    /// Whether it has a lubrication or speed input of its own (then it has its own
    /// [`ScenarioTerms`]).
    pub fn has_own_terms(&self) -> bool {
        self.oil_temperature_c.is_some()
            || self.roughness_ra_um.is_some()
            || self.viscosity_grade.is_some()
            || self.driven_speed_rpm.is_some()
    }

    /// The configuration of this scenario alone: `config` with its oil temperature, roughness,
    /// viscosity grade and speed (a single-pair `wear --dynamic` run of it, with its
    /// [`Scenario::params`], is the scenario). `roughness_ra_um` sets Ra of both flanks; each
    /// flank's Rq keeps its configured ratio Rq/Ra (so `sqrt(pi / 2) Ra` where Rq is not
    /// given), so the composite roughness `sqrt(Rq1^2 + Rq2^2)` scales with it. A
    /// `viscosity_grade` replaces the oil by the built-in one of that grade and the configured
    /// base oil.
    pub fn config(&self, config: &Config) -> Result<Config> {
        let mut c = config.clone();
        if let Some(ra) = self.roughness_ra_um {
            for g in [&mut c.gear.driving, &mut c.gear.driven] {
                let (ra0, rq0) = crate::config::lubricant::roughness_m(g);
                g.roughness_rq_um = g.roughness_rq_um.map(|_| ra * (rq0 / ra0));
                g.roughness_ra_um = Some(ra);
            }
        }
        if let Some(rpm) = self.driven_speed_rpm {
            c.operating.driven_speed_rpm = rpm;
        }
        if let Some(l) = c.lubricant.as_mut() {
            if let Some(vg) = self.viscosity_grade {
                l.base = Some(crate::lubrication::Oil::from_config(l)?.base);
                l.viscosity_grade = Some(vg);
                l.oil = None;
            }
            if let Some(t) = self.oil_temperature_c {
                l.oil_temperature_c = t;
            }
        }
        Ok(c)
    }
}

/// A scenario's own pair and wear law (built from [`Scenario::config`]) when it samples
/// lubrication or speed: what its wear updates take instead of the loop's.
#[derive(Debug, Clone)]
pub struct ScenarioTerms {
    /// The pair at its speed (the loop's when the speed is not sampled).
    pub pair: crate::gear::GearPair,
    /// Its `lambda` law (`None`: Archard).
    pub law: Option<crate::wear::law::LambdaLaw>,
}

impl ScenarioTerms {
    /// The terms of scenario `sc` (`None`: it takes the loop's, [`WearLoop::terms`]).
    pub fn of(config: &Config, lp: &WearLoop, sc: &Scenario) -> Result<Option<ScenarioTerms>> {
        if !sc.has_own_terms() {
            return Ok(None);
        }
        let c = sc.config(config)?;
        let pair = if sc.driven_speed_rpm.is_some() {
            crate::gear::GearPair::new(&c)?
        } else {
            lp.pair().clone()
        };
        Ok(Some(ScenarioTerms {
            pair,
            law: crate::wear::law::LambdaLaw::from_config(&c)?,
        }))
    }

    /// As [`super::dynamic::WearTerms`].
    pub fn terms(&self) -> super::dynamic::WearTerms<'_> {
        super::dynamic::WearTerms {
            pair: &self.pair,
            law: self.law.as_ref(),
        }
    }
}

/// The wear terms of every scenario of `scen` ([`ScenarioTerms::of`]).
pub fn scenario_terms(
    config: &Config,
    lp: &WearLoop,
    scen: &[Scenario],
) -> Result<Vec<Option<ScenarioTerms>>> {
    scen.iter()
        .map(|s| ScenarioTerms::of(config, lp, s))
        .collect()
}

/// The ensemble's state after a number of finished blocks (what a checkpoint holds).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EnsembleState {
    /// Format tag.
    pub format: String,
    /// The specification it belongs to.
    pub spec: ScenarioSpec,
    /// [`identity`] of the configuration, backend family and gearwear version.
    #[serde(default)]
    pub identity: String,
    /// The shard it covers (absent: the whole run).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// The sampled inputs of its scenarios (ids `shard.range(spec.scenarios)`, in order).
    #[serde(default)]
    pub scenarios: Vec<Scenario>,
    /// Blocks finished (their records are in `records`, on disk in [`BLOCKS`]).
    pub blocks_done: usize,
    /// Each scenario's wear and dynamic state (of the shard's ids, in order).
    pub states: Vec<LoopState>,
    /// `records[b][j]`: the shard's `j`-th scenario at block `b` (the profile at its start).
    /// Not in `checkpoint.json`: each block's records are a file of their own ([`load_state`]).
    #[serde(skip)]
    pub records: Vec<Vec<BlockReport>>,
    /// SHA-256 of each finished block's file ([`files`]).
    #[serde(default)]
    pub block_sha256: Vec<String>,
    /// SHA-256 of this state's JSON without this field ([`files::seal`]).
    #[serde(default, skip_serializing_if = "String::is_empty")]
    pub sha256: String,
}

/// Probabilities and percentiles of one block over the scenarios.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BlockStatistics {
    /// Cycles.
    pub cycles: f64,
    /// Fraction of non-periodic scenarios (quasi-periodic, chaotic or unresolved), of all.
    pub non_periodic: f64,
    /// Its 95 % Wilson interval.
    pub non_periodic_ci: [f64; 2],
    /// Fraction with contact loss (some recorded sample without a loaded pair).
    pub contact_loss: f64,
    /// Its 95 % Wilson interval.
    pub contact_loss_ci: [f64; 2],
    /// Fraction with a dynamic factor above the threshold.
    pub dynamic_factor_exceeded: f64,
    /// Its 95 % Wilson interval.
    pub dynamic_factor_exceeded_ci: [f64; 2],
    /// Fraction of scenarios with a tooth worn through by then (they stop; of all).
    pub worn_through: f64,
    /// Its 95 % Wilson interval.
    pub worn_through_ci: [f64; 2],
    /// 5th, 50th and 95th percentiles of the STE peak-to-peak, um (of the scenarios not worn
    /// through; 0 when none is left).
    pub ste_peak_to_peak_um_percentiles: [f64; 3],
    /// 5th, 50th and 95th percentiles of the largest wear depth, um.
    pub max_wear_depth_um_percentiles: [f64; 3],
}

/// The result of a scenario ensemble.
#[derive(Debug, Clone, Serialize)]
pub struct ScenarioResult {
    /// Per block (the `K + 1` profile states), over the scenarios.
    pub blocks: Vec<BlockStatistics>,
    /// The specification.
    pub spec: ScenarioSpec,
    /// The shard the statistics are over (absent: the whole run, also a merged one).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// Blocks taken from a checkpoint (0: a fresh run, and a merge of shards).
    pub resumed_blocks: usize,
}

/// The hash (SHA-256, hex) of what decides a run's results besides its [`ScenarioSpec`]: the
/// configuration, the backend family (`cpu`, `gpu`) and the gearwear version. A resume and a
/// merge refuse checkpoints whose identity differs.
pub fn identity(config: &Config, backend_family: &str) -> Result<String> {
    #[derive(Serialize)]
    struct Identity<'a> {
        format: &'a str,
        gearwear_version: &'a str,
        config: &'a Config,
        backend_family: &'a str,
    }
    let bytes = serde_json::to_vec(&Identity {
        format: CHECKPOINT_FORMAT,
        gearwear_version: env!("CARGO_PKG_VERSION"),
        config,
        backend_family,
    })
    .map_err(|e| Error::Numerical(format!("scenario identity: cannot serialise ({e})")))?;
    Ok(format!("{:x}", Sha256::digest(&bytes)))
}

/// The family of a backend, `gpu` or `cpu` (the GPU's f64 bits differ from the CPU's, so
/// shards and resumes must not mix them).
pub fn backend_family(backend: &dyn Backend) -> &'static str {
    if backend.name().starts_with("gpu") {
        "gpu"
    } else {
        "cpu"
    }
}

/// Whether `dir` holds a scenario run's output (its checkpoint, and no ensemble manifest).
pub fn is_scenario_output(dir: &Path) -> bool {
    dir.join(CHECKPOINT).is_file() && !dir.join(crate::ensemble::checkpoint::MANIFEST).exists()
}

/// Parameters a scenario may sample.
const SAMPLED: [Param; 14] = [
    Param::OilTemperatureC,
    Param::RoughnessRaUm,
    Param::ViscosityGrade,
    Param::DrivenSpeedRpm,
    Param::WearCoefficient,
    Param::TorqueNm,
    Param::Omega,
    Param::TipReliefUm,
    Param::X0,
    Param::V0,
    Param::Damping,
    Param::Fh,
    Param::Backlash,
    Param::Load,
];

impl ScenarioSpec {
    /// Check the specification (names the flags).
    pub fn validate(&self, lp: &WearLoop) -> Result<()> {
        if !(1..=MAX_SCENARIOS).contains(&self.scenarios) {
            return Err(Error::invalid(
                "--scenarios",
                self.scenarios,
                format!("integer in [1, {MAX_SCENARIOS}]"),
            ));
        }
        check_blocks(self.cycles, Some(self.blocks), None)?;
        check_params(
            &self.params,
            &block_settings(&self.settings, self.series_periods),
        )?;
        if !(self.dynamic_factor_threshold.is_finite() && self.dynamic_factor_threshold > 0.0) {
            return Err(Error::invalid(
                "--dynamic-factor-threshold",
                self.dynamic_factor_threshold,
                "> 0",
            ));
        }
        for (k, s) in self.samples.iter().enumerate() {
            if !SAMPLED.contains(&s.param) {
                return Err(Error::invalid(
                    "--sample",
                    s.param.name(),
                    "one of wear_coefficient, torque_nm, omega, tip_relief_um, x0, v0, damping, \
                     fh, backlash, load, oil_temperature_c, roughness_ra_um, viscosity_grade, \
                     driven_speed_rpm",
                ));
            }
            if self.samples[..k].iter().any(|o| o.param == s.param) {
                return Err(Error::invalid(
                    "--sample",
                    s.param.name(),
                    "each parameter once",
                ));
            }
            if s.param == Param::TipReliefUm && lp.relief_channels().is_none() {
                return Err(Error::invalid(
                    "--sample",
                    "tip_relief_um",
                    "only with gear.driving/driven.modification.tip_relief_start_diameter_mm set",
                ));
            }
            if s.param == Param::TorqueNm && self.samples.iter().any(|o| o.param == Param::Load) {
                return Err(Error::invalid(
                    "--sample",
                    "torque_nm",
                    "not together with load",
                ));
            }
            self.validate_lubrication(lp, s)?;
        }
        Ok(())
    }

    /// The checks of a sampled lubrication or speed input `s` against the loop's
    /// configuration.
    fn validate_lubrication(&self, lp: &WearLoop, s: &Sample) -> Result<()> {
        let lubricated = matches!(
            s.param,
            Param::OilTemperatureC | Param::RoughnessRaUm | Param::ViscosityGrade
        );
        if lubricated && lp.law().is_none() {
            return Err(Error::invalid(
                "--sample",
                s.param.name(),
                "only with [wear] law = \"lambda\", a [lubricant] section and a wear \
                 coefficient > 0 (the Archard law's wear does not depend on the oil film, so \
                 the draws would change nothing)",
            ));
        }
        if s.param == Param::DrivenSpeedRpm && self.samples.iter().any(|o| o.param == Param::Omega)
        {
            return Err(Error::invalid(
                "--sample",
                "driven_speed_rpm",
                "not together with omega (the speed sets each scenario's omega = w_h x speed / \
                 [operating] driven_speed_rpm)",
            ));
        }
        if s.param != Param::ViscosityGrade {
            return Ok(());
        }
        let l = lp.config().lubricant.as_ref().ok_or_else(|| {
            Error::invalid("--sample", "viscosity_grade", "a [lubricant] section")
        })?;
        if l.nu40_mm2_s.is_some() || l.nu100_mm2_s.is_some() {
            return Err(Error::invalid(
                "--sample",
                "viscosity_grade",
                "a [lubricant] that names its oil by viscosity_grade or oil, not by nu40_mm2_s \
                 and nu100_mm2_s (those would override the drawn grade)",
            ));
        }
        let base = crate::lubrication::Oil::from_config(l)?.base;
        let crate::ensemble::sample::Distribution::Choice { values } = &s.dist else {
            return Err(Error::invalid(
                "--sample viscosity_grade",
                s.to_string(),
                "choice:VG1:VG2:... (discrete)",
            ));
        };
        for &vg in values {
            let mut one = l.clone();
            (one.base, one.viscosity_grade, one.oil) = (Some(base), Some(vg as u32), None);
            if vg.fract() != 0.0 || crate::lubrication::Oil::from_config(&one).is_err() {
                let known: Vec<String> = crate::lubrication::BUILT_IN_OILS
                    .iter()
                    .filter(|o| o.1 == base)
                    .map(|o| crate::error::fmt_num(o.2))
                    .collect();
                return Err(Error::invalid(
                    "--sample viscosity_grade choice",
                    crate::error::fmt_num(vg),
                    format!(
                        "a grade the built-in table has for a {} oil: {}",
                        base.name(),
                        known.join(", ")
                    ),
                ));
            }
        }
        Ok(())
    }

    /// Scenario `i`'s inputs. A sampled lubrication or speed input outside the range its
    /// configuration accepts is an error naming the scenario, the input, the value and the
    /// range (such draws are not redrawn, [`Param::redraws`]).
    pub fn scenario(&self, config: &Config, i: usize) -> Result<Scenario> {
        let mut p = self.params;
        let mut kw = config.wear.wear_coefficient_m2_per_n;
        let mut scale = 1.0;
        let (mut oil_t, mut ra, mut vg, mut rpm) = (None, None, None, None);
        for s in &self.samples {
            let v = s.draw(self.seed, i as u64)?;
            match s.param {
                Param::WearCoefficient => kw = v,
                Param::TorqueNm => {
                    scale = v / config.operating.torque_nm;
                    p.load = self.params.load * scale;
                }
                Param::Omega => p.omega = v,
                Param::TipReliefUm => p.model_params[TIP_RELIEF_UM] = v,
                Param::X0 => p.x0 = v,
                Param::V0 => p.v0 = v,
                Param::Damping => p.damping = v,
                Param::Fh => p.fh = v,
                Param::Backlash => p.backlash = v,
                Param::Load => p.load = v,
                Param::OilTemperatureC => oil_t = Some(v),
                Param::RoughnessRaUm => ra = Some(v),
                // A `choice` of whole grades (checked by the parser and `validate`).
                Param::ViscosityGrade => vg = Some(v as u32),
                Param::DrivenSpeedRpm => rpm = Some(v),
                Param::WearCycles => {
                    return Err(Error::invalid(
                        "--sample",
                        "wear_cycles",
                        "not a scenario input (the run's cycles are --cycles)",
                    ))
                }
                Param::FrictionCoefficient => {
                    return Err(Error::invalid(
                        "--sample",
                        "friction_coefficient",
                        "not a scenario input (the dynamic wear loop runs the pair-wise model, \
                         without friction)",
                    ))
                }
            }
        }
        let out_of_range = |name: &str, v: f64, range: String| {
            Error::invalid(
                format!("--sample {name} (scenario {i})"),
                crate::error::fmt_num(v),
                range,
            )
        };
        if let Some(v) = ra {
            if !(v > 0.0 && v <= 10.0) {
                return Err(out_of_range(
                    "roughness_ra_um",
                    v,
                    "(0, 10] um (lambda = h_min / roughness)".into(),
                ));
            }
        }
        if let Some(v) = rpm {
            if !(1e-6..=1e6).contains(&v) {
                return Err(out_of_range(
                    "driven_speed_rpm",
                    v,
                    "[1e-6, 1e6] rpm".into(),
                ));
            }
            // The mesh frequency is proportional to the speed, the natural frequency is not.
            p.omega = self.params.omega * (v / config.operating.driven_speed_rpm);
        }
        let sc = Scenario {
            params: p,
            wear_coefficient_m2_per_n: kw,
            force_scale: scale,
            oil_temperature_c: oil_t,
            roughness_ra_um: ra,
            viscosity_grade: vg,
            driven_speed_rpm: rpm,
        };
        if let (Some(t), Some(l)) = (oil_t, sc.config(config)?.lubricant.as_ref()) {
            let pour = crate::lubrication::Oil::from_config(l)?.pour_point_c;
            let max = crate::config::lubricant::MAX_OIL_TEMPERATURE_C;
            if !(t >= pour && t <= max) {
                return Err(out_of_range(
                    "oil_temperature_c",
                    t,
                    format!(
                        "[{} (the oil's pour point), {}] degC",
                        crate::error::fmt_num(pour),
                        crate::error::fmt_num(max)
                    ),
                ));
            }
        }
        Ok(sc)
    }
}

/// Run (or resume, from `dir/checkpoint.json`) a scenario ensemble, writing a checkpoint per
/// block and, at the end, `trajectories.csv` (one row per scenario and block) and
/// `summary.json` into `dir`. `stop_after` ends the run after that many blocks of this call
/// (a test's stand-in for an interruption; `None`: run to the end), returning `None`.
pub fn run(
    config: &Config,
    spec: &ScenarioSpec,
    backend: &dyn Backend,
    dir: &Path,
    stop_after: Option<usize>,
) -> Result<Option<ScenarioResult>> {
    run_shard(config, spec, Shard::WHOLE, backend, dir, stop_after)
}

/// Claim `dir` as a scenario run's `--out` ([`files::claim`]): foreign files
/// refused without `force`, a finished run of this command replaced, an unfinished one only
/// continued with `resume`.
pub fn claim_out(dir: &Path, force: bool, resume: bool) -> Result<crate::io::outdir::OutputDir> {
    files::claim(dir, force, resume, true)
}

/// Check that `shard` can run `spec` (no empty shard).
pub fn check_shard(spec: &ScenarioSpec, shard: Shard) -> Result<()> {
    if shard.count > spec.scenarios as u64 {
        return Err(Error::invalid(
            "--shard",
            shard,
            format!(
                "a shard count N <= --scenarios ({}): every shard runs at least one scenario",
                spec.scenarios
            ),
        ));
    }
    Ok(())
}

/// [`run`] for shard `shard` of the ensemble: the scenario ids `shard.range(spec.scenarios)`,
/// each computing what the unsharded run computes for it. Its `trajectories.csv` holds its ids'
/// rows, its `summary.json` the statistics over its scenarios; [`merge`] combines the shards.
pub fn run_shard(
    config: &Config,
    spec: &ScenarioSpec,
    shard: Shard,
    backend: &dyn Backend,
    dir: &Path,
    stop_after: Option<usize>,
) -> Result<Option<ScenarioResult>> {
    let lp = WearLoop::new(config)?;
    spec.validate(&lp)?;
    check_shard(spec, shard)?;
    let settings = block_settings(&spec.settings, spec.series_periods);
    let ids = shard.range(spec.scenarios as u64);
    let scen: Vec<Scenario> = ids
        .clone()
        .map(|i| spec.scenario(config, i as usize))
        .collect::<Result<_>>()?;
    for s in &scen {
        s.params.validate(1)?;
    }
    let terms = scenario_terms(config, &lp, &scen)?;
    let ident = identity(config, backend_family(backend))?;
    let tag = (!shard.is_whole()).then_some(shard);
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let ck = dir.join(CHECKPOINT);
    let mut st = match read_checkpoint(dir)? {
        Some(mut s) => {
            if s.spec != *spec || s.identity != ident {
                return Err(Error::Inconsistent(format!(
                    "{} belongs to another run (a different specification, configuration or \
                     backend family); use another --out",
                    ck.display()
                )));
            }
            if s.shard != tag {
                return Err(Error::Inconsistent(format!(
                    "{} holds shard {} but this run is shard {shard}; use that shard's --out",
                    ck.display(),
                    s.shard.unwrap_or(Shard::WHOLE),
                )));
            }
            if s.scenarios != scen || s.states.len() != scen.len() {
                return Err(Error::Inconsistent(format!(
                    "{}: its scenarios do not match the specification's; use another --out",
                    ck.display()
                )));
            }
            load_blocks(dir, &mut s)?;
            files::verify(dir, &s)?;
            s
        }
        None => {
            clear_blocks(dir)?;
            EnsembleState {
                format: CHECKPOINT_FORMAT.into(),
                spec: spec.clone(),
                identity: ident,
                shard: tag,
                scenarios: scen.clone(),
                blocks_done: 0,
                states: scen
                    .iter()
                    .map(|s| lp.start([s.params.x0, s.params.v0]))
                    .collect(),
                records: Vec::new(),
                block_sha256: Vec::new(),
                sha256: String::new(),
            }
        }
    };
    let resumed = st.blocks_done;
    let k = spec.blocks;
    let dn = spec.cycles / k as f64;
    let mut done_here = 0;
    while st.blocks_done <= k {
        if stop_after.is_some_and(|n| done_here >= n) {
            return Ok(None);
        }
        let b = st.blocks_done;
        let records = block(
            &lp,
            spec,
            &settings,
            (&scen, &terms),
            &mut st.states,
            backend,
            b,
            dn,
        )?;
        let sha = save_block(dir, &st, b, &records)?;
        st.records.push(records);
        st.block_sha256.truncate(b);
        st.block_sha256.push(sha);
        st.blocks_done += 1;
        done_here += 1;
        write_sealed(&ck, &mut st)?;
    }
    finish(dir, &st, resumed)
}

/// One finished block's records on disk (`blocks/bNNNNN.json`; written by [`save_block`]).
#[derive(Deserialize)]
struct BlockFile {
    format: String,
    identity: String,
    #[serde(default, skip_serializing_if = "Option::is_none")]
    shard: Option<Shard>,
    block: usize,
    records: Vec<BlockReport>,
}

fn block_path(dir: &Path, b: usize) -> PathBuf {
    dir.join(BLOCKS).join(format!("b{b:05}.json"))
}

pub(crate) fn is_block_file(name: &str) -> bool {
    name.len() == "b00000.json".len()
        && name.starts_with('b')
        && name.ends_with(".json")
        && name[1..6].bytes().all(|c| c.is_ascii_digit())
}

/// Remove the block files (and gearwear's temporaries) of an earlier run: a fresh start owns
/// none; other files stay.
fn clear_blocks(dir: &Path) -> Result<()> {
    use crate::io::outdir::{is_temp, remove_matching};
    remove_matching(&dir.join(BLOCKS), &|n| is_block_file(n) || is_temp(n))
}

/// Serialise `value` as compact JSON (exact f64s; no `null`) and write it atomically; returns
/// the SHA-256 of the bytes written.
fn write_compact<T: Serialize>(path: &Path, value: &T) -> Result<String> {
    let v = serde_json::to_value(value).map_err(|e| Error::Numerical(e.to_string()))?;
    if let Some(at) = crate::io::atomic::find_null(&v, String::new()) {
        return Err(Error::Numerical(format!(
            "refusing to write {}: `{at}` is null",
            path.display()
        )));
    }
    let bytes = serde_json::to_vec(&v).map_err(|e| Error::Numerical(e.to_string()))?;
    crate::io::atomic::write_atomic(path, &bytes)?;
    Ok(crate::ensemble::checkpoint::sha256_hex(&bytes))
}

/// Seal the state ([`files::seal`]) and write it as the checkpoint.
fn write_sealed(path: &Path, st: &mut EnsembleState) -> Result<()> {
    st.sha256 = files::seal(st)?;
    write_compact(path, st).map(|_| ())
}

/// Write block `b`'s records (before the checkpoint that counts it); returns the file's
/// SHA-256.
fn save_block(dir: &Path, st: &EnsembleState, b: usize, records: &[BlockReport]) -> Result<String> {
    let blocks = dir.join(BLOCKS);
    std::fs::create_dir_all(&blocks).map_err(|e| Error::io(&blocks, e))?;
    #[derive(Serialize)]
    struct Out<'a> {
        format: &'a str,
        identity: &'a str,
        #[serde(skip_serializing_if = "Option::is_none")]
        shard: Option<Shard>,
        block: usize,
        records: &'a [BlockReport],
    }
    write_compact(
        &block_path(dir, b),
        &Out {
            format: CHECKPOINT_FORMAT,
            identity: &st.identity,
            shard: st.shard,
            block: b,
            records,
        },
    )
}

/// The state a run left in `dir`: its `checkpoint.json` with the records of its finished blocks
/// (`blocks/`), checked against each other; `None` when there is no checkpoint. (Their
/// SHA-256s are checked by [`files::verify`].)
pub fn load_state(dir: &Path) -> Result<Option<EnsembleState>> {
    let Some(mut s) = read_checkpoint(dir)? else {
        return Ok(None);
    };
    load_blocks(dir, &mut s)?;
    Ok(Some(s))
}

/// `dir`'s checkpoint without its blocks' records (`None`: there is none).
fn read_checkpoint(dir: &Path) -> Result<Option<EnsembleState>> {
    let ck = dir.join(CHECKPOINT);
    let bytes = match std::fs::read(&ck) {
        Ok(b) => b,
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => return Ok(None),
        Err(e) => return Err(Error::io(&ck, e)),
    };
    parse_checkpoint(&ck, &bytes).map(Some)
}

/// Read the records of the blocks `s` counts as finished from `dir/blocks`.
fn load_blocks(dir: &Path, s: &mut EnsembleState) -> Result<()> {
    let ck = dir.join(CHECKPOINT);
    for b in 0..s.blocks_done {
        let p = block_path(dir, b);
        let bytes = std::fs::read(&p).map_err(|e| {
            Error::Inconsistent(format!(
                "{} counts {} finished blocks but {} is unreadable ({e}); rerun into an empty \
                 --out",
                ck.display(),
                s.blocks_done,
                p.display()
            ))
        })?;
        let f: BlockFile = serde_json::from_slice(&bytes)
            .ok()
            .filter(|f: &BlockFile| {
                f.format == s.format
                    && f.identity == s.identity
                    && f.shard == s.shard
                    && f.block == b
                    && f.records.len() == s.states.len()
            })
            .ok_or_else(|| {
                Error::Inconsistent(format!(
                    "{} is not block {b} of the run in {} (another run's, or edited); rerun into \
                 an empty --out",
                    p.display(),
                    ck.display()
                ))
            })?;
        s.records.push(f.records);
    }
    Ok(())
}

/// Read a checkpoint's bytes (`path` names it in errors), checking its format tag.
fn parse_checkpoint(path: &Path, bytes: &[u8]) -> Result<EnsembleState> {
    let s: EnsembleState = serde_json::from_slice(bytes).map_err(|e| {
        Error::Inconsistent(format!(
            "{}: not a dynamic wear checkpoint ({e})",
            path.display()
        ))
    })?;
    if s.format != CHECKPOINT_FORMAT {
        return Err(Error::Inconsistent(format!(
            "{} has format `{}`, this gearwear reads `{CHECKPOINT_FORMAT}`",
            path.display(),
            s.format
        )));
    }
    Ok(s)
}

/// The result files of a finished state: `trajectories.csv` and `summary.json`.
fn finish(dir: &Path, st: &EnsembleState, resumed: usize) -> Result<Option<ScenarioResult>> {
    let result = ScenarioResult {
        blocks: st
            .records
            .iter()
            .map(|r| statistics(r, st.spec.dynamic_factor_threshold))
            .collect(),
        spec: st.spec.clone(),
        shard: st.shard,
        resumed_blocks: resumed,
    };
    let first = st
        .shard
        .map_or(0, |s| s.range(st.spec.scenarios as u64).start);
    write_trajectories(
        &dir.join("trajectories.csv"),
        first as usize,
        &st.scenarios,
        &st.records,
    )?;
    crate::io::write_json_atomic(&dir.join("summary.json"), &result)?;
    Ok(Some(result))
}

/// The first field in which two specifications differ (for a merge's refusal).
fn spec_difference(a: &ScenarioSpec, b: &ScenarioSpec) -> &'static str {
    if a.seed != b.seed {
        "the seeds (--seed)"
    } else if a.scenarios != b.scenarios {
        "the scenario counts (--scenarios)"
    } else if a.blocks != b.blocks {
        "the block counts (--blocks)"
    } else if a.cycles != b.cycles {
        "the cycles (--cycles)"
    } else if a.samples != b.samples {
        "the sampled inputs (--sample)"
    } else {
        "the specifications (parameters, settings or threshold)"
    }
}

/// Merge the output directories `dirs` of the shards of one scenario ensemble (every shard
/// once, any order) into `out` (claimed as `--out`: new or empty, or with `force` gearwear's
/// files there replaced): the `checkpoint.json`, `trajectories.csv` (rows in scenario-id
/// order) and `summary.json` (statistics recomputed over all scenarios) of the unsharded run,
/// byte for byte. Refused, naming the directories: shards of different specifications
/// (seeds, blocks, ...) or identities (configuration, backend family, gearwear version), shard
/// counts that disagree, a shard given twice, a missing shard, an unfinished shard.
pub fn merge(dirs: &[PathBuf], out: &Path, force: bool) -> Result<ScenarioResult> {
    if dirs.is_empty() {
        return Err(Error::invalid(
            "merge DIR...",
            "(none)",
            "at least one shard directory",
        ));
    }
    for d in dirs {
        if same_dir(d, out) {
            return Err(Error::invalid(
                "--out",
                out.display(),
                "a directory other than the shard directories",
            ));
        }
    }
    let mut shards: Vec<(EnsembleState, &PathBuf)> = Vec::new();
    for d in dirs {
        let s = load_state(d)?.ok_or_else(|| {
            Error::Inconsistent(format!(
                "{} is not a dynamic wear scenario output (no {CHECKPOINT}); give the --out \
                 directories of `gearwear wear --dynamic --scenarios N --shard I/N`",
                d.display()
            ))
        })?;
        shards.push((s, d));
    }
    let count = |s: &EnsembleState| s.shard.unwrap_or(Shard::WHOLE);
    let (first, first_dir) = (&shards[0].0, shards[0].1);
    for (s, d) in &shards[1..] {
        if s.spec != first.spec {
            return Err(Error::Inconsistent(format!(
                "{} and {} are shards of different runs: {} differ",
                d.display(),
                first_dir.display(),
                spec_difference(&s.spec, &first.spec)
            )));
        }
        if s.identity != first.identity {
            return Err(Error::Inconsistent(format!(
                "{} and {} are shards of different runs: the configuration, backend family or \
                 gearwear version differ",
                d.display(),
                first_dir.display()
            )));
        }
        if count(s).count != count(first).count {
            return Err(Error::Inconsistent(format!(
                "{} is shard {} but {} is shard {}: the shard counts differ",
                d.display(),
                count(s),
                first_dir.display(),
                count(first)
            )));
        }
    }
    let listed: Vec<_> = shards
        .iter()
        .map(|(s, d)| (count(s), d.as_path()))
        .collect();
    let n = crate::ensemble::shard::check_complete(&listed, "")?.len();
    let spec = first.spec.clone();
    for (s, d) in &shards {
        if s.blocks_done < spec.blocks + 1 {
            return Err(Error::Inconsistent(format!(
                "shard {} in {} is unfinished ({} of {} blocks); rerun it with --resume",
                count(s),
                d.display(),
                s.blocks_done,
                spec.blocks + 1
            )));
        }
        let len = count(s).range(spec.scenarios as u64).count();
        if s.states.len() != len
            || s.scenarios.len() != len
            || s.records.len() != spec.blocks + 1
            || s.records.iter().any(|r| r.len() != len)
        {
            return Err(Error::Inconsistent(format!(
                "{}: its checkpoint does not hold the {len} scenarios of shard {}; rerun that \
                 shard into an empty --out",
                d.display(),
                count(s)
            )));
        }
    }
    for (s, d) in &shards {
        files::verify(d, s)?;
    }
    // A merge's --out stays new-or-empty (or --force): a merged result is not rerun in place.
    let _lock = crate::io::outdir::OutputDir::for_files(out, "merge", force, &FILES)?;
    let identity = first.identity.clone();
    let mut order: Vec<Option<EnsembleState>> = vec![None; n];
    for (s, _) in shards {
        let i = count(&s).index as usize;
        order[i] = Some(s);
    }
    let mut merged = EnsembleState {
        format: CHECKPOINT_FORMAT.into(),
        spec,
        identity,
        shard: None,
        scenarios: Vec::new(),
        blocks_done: 0,
        states: Vec::new(),
        records: Vec::new(),
        block_sha256: Vec::new(),
        sha256: String::new(),
    };
    merged.blocks_done = merged.spec.blocks + 1;
    merged.records = vec![Vec::new(); merged.blocks_done];
    for s in order.into_iter().flatten() {
        merged.scenarios.extend(s.scenarios);
        merged.states.extend(s.states);
        for (m, r) in merged.records.iter_mut().zip(s.records) {
            m.extend(r);
        }
    }
    clear_blocks(out)?;
    for (b, r) in merged.records.iter().enumerate() {
        let sha = save_block(out, &merged, b, r)?;
        merged.block_sha256.push(sha);
    }
    write_sealed(&out.join(CHECKPOINT), &mut merged)?;
    Ok(finish(out, &merged, 0)?.expect("finish returns a result"))
}

fn same_dir(a: &Path, b: &Path) -> bool {
    match (a.canonicalize(), b.canonicalize()) {
        (Ok(x), Ok(y)) => x == y,
        _ => false,
    }
}

/// One block for every scenario: the worn pairs and their tables, one ensemble solve, the
/// forces and the wear update (not after the last, `b == K`).
#[allow(clippy::too_many_arguments)]
fn block(
    lp: &WearLoop,
    spec: &ScenarioSpec,
    settings: &IntegrationSettings,
    (scen, terms): (&[Scenario], &[Option<ScenarioTerms>]),
    states: &mut [LoopState],
    backend: &dyn Backend,
    b: usize,
    dn: f64,
) -> Result<Vec<BlockReport>> {
    let force_n = lp.pair().normal_force_n;
    let k = spec.blocks;
    let cycles = if b == k { spec.cycles } else { b as f64 * dn };
    // A scenario whose tooth wears through stops there (class `worn-through`); the others go on.
    let prepared: Vec<_> = states
        .par_iter_mut()
        .map(|s| {
            if s.worn_through_at.is_some() {
                return Ok(None);
            }
            let worn = match lp.worn(s) {
                Ok(w) => w,
                Err(Error::Numerical(_)) => {
                    s.worn_through_at = Some(s.cycles);
                    return Ok(None);
                }
                Err(e) => return Err(e),
            };
            let table = lp.table(&worn, settings.steps_per_period)?;
            let ste = lp.ste_peak_to_peak_m(&worn, force_n)?;
            Ok(Some((lp.reduction_percent(&worn), table, ste)))
        })
        .collect::<Result<_>>()?;
    let active: Vec<usize> = (0..states.len())
        .filter(|&i| prepared[i].is_some())
        .collect();
    let mut slot = vec![usize::MAX; states.len()];
    for (j, &i) in active.iter().enumerate() {
        slot[i] = j;
    }
    let figures: Vec<Option<(f64, f64)>> = prepared
        .iter()
        .map(|p| p.as_ref().map(|p| (p.0, p.2)))
        .collect();
    let tables: Vec<_> = prepared.into_iter().flatten().map(|p| p.1).collect();
    let trajectories = active
        .iter()
        .enumerate()
        .map(|(j, &i)| TrajectoryParams {
            x0: states[i].start[0],
            v0: states[i].start[1],
            stiffness_index: j as u32,
            ..scen[i].params
        })
        .collect();
    let problem = EnsembleProblem {
        model: ModelKind::Pairwise,
        settings: settings.clone(),
        psi_rad: spec.psi_rad,
        tables,
        trajectories,
        initial_states: None,
    };
    let sol = if active.is_empty() {
        None
    } else {
        problem.validate()?;
        Some(backend.solve(&problem, &|_| {})?)
    };
    states
        .par_iter_mut()
        .enumerate()
        .map(|(i, s)| {
            let max_um = 1e6
                * s.driving_depth_m
                    .iter()
                    .chain(&s.driven_depth_m)
                    .copied()
                    .fold(0.0, f64::max);
            let (Some((reduction, ste)), Some(sol)) = (figures[i], sol.as_ref()) else {
                return Ok(BlockReport {
                    cycles,
                    ste_peak_to_peak_um: 0.0,
                    stiffness_reduction_percent: 0.0,
                    class: WORN_THROUGH.into(),
                    period: None,
                    lyapunov_per_period: None,
                    dynamic_factor: 0.0,
                    contact_loss_fraction: 0.0,
                    back_contact_fraction: 0.0,
                    max_wear_depth_um: max_um,
                });
            };
            let f = lp.forces(&problem, sol, slot[i])?;
            let report = BlockReport {
                cycles,
                ste_peak_to_peak_um: 1e6 * ste,
                stiffness_reduction_percent: reduction,
                class: f.class.map_or("quasi-static".into(), |c| c.to_string()),
                period: f.period,
                lyapunov_per_period: f.lyapunov_per_period,
                dynamic_factor: f.dynamic_factor,
                contact_loss_fraction: f.contact_loss_fraction,
                back_contact_fraction: f.back_contact_fraction,
                max_wear_depth_um: max_um,
            };
            s.start = f.final_state;
            if b < k {
                let shares = lp.dynamic_shares(&f, scen[i].params.load);
                lp.apply_with(
                    s,
                    &shares,
                    scen[i].wear_coefficient_m2_per_n,
                    dn,
                    scen[i].force_scale,
                    terms[i].as_ref().map_or(lp.terms(), ScenarioTerms::terms),
                );
                s.cycles = (b + 1) as f64 * dn;
            }
            Ok(report)
        })
        .collect()
}

/// The `q`-quantile (0..1) of `v` (sorted in place), linear between order statistics.
fn quantile(v: &mut [f64], q: f64) -> f64 {
    v.sort_by(f64::total_cmp);
    if v.is_empty() {
        return 0.0;
    }
    let x = q * (v.len() - 1) as f64;
    let i = x.floor() as usize;
    let t = x - i as f64;
    if i + 1 < v.len() {
        v[i] + t * (v[i + 1] - v[i])
    } else {
        v[i]
    }
}

/// The statistics of one block over the scenarios.
pub fn statistics(r: &[BlockReport], threshold: f64) -> BlockStatistics {
    let n = r.len() as u64;
    let count = |f: &dyn Fn(&BlockReport) -> bool| r.iter().filter(|b| f(b)).count() as u64;
    let frac = |k: u64| if n > 0 { k as f64 / n as f64 } else { 0.0 };
    let ci = |k: u64| {
        let (a, b) = wilson_95(k, n);
        [a, b]
    };
    let np = count(&|b| b.class != "periodic" && b.class != WORN_THROUGH);
    let wt = count(&|b| b.class == WORN_THROUGH);
    let cl = count(&|b| b.contact_loss_fraction > 0.0);
    let df = count(&|b| b.dynamic_factor > threshold);
    let pct = |f: &dyn Fn(&BlockReport) -> f64| {
        let mut v: Vec<f64> = r
            .iter()
            .filter(|b| b.class != WORN_THROUGH)
            .map(f)
            .collect();
        [0.05, 0.5, 0.95].map(|q| quantile(&mut v, q))
    };
    BlockStatistics {
        cycles: r.first().map_or(0.0, |b| b.cycles),
        non_periodic: frac(np),
        non_periodic_ci: ci(np),
        contact_loss: frac(cl),
        contact_loss_ci: ci(cl),
        dynamic_factor_exceeded: frac(df),
        dynamic_factor_exceeded_ci: ci(df),
        worn_through: frac(wt),
        worn_through_ci: ci(wt),
        ste_peak_to_peak_um_percentiles: pct(&|b| b.ste_peak_to_peak_um),
        max_wear_depth_um_percentiles: pct(&|b| b.max_wear_depth_um),
    }
}

/// `trajectories.csv`: one row per scenario (ids from `first`) and block.
fn write_trajectories(
    path: &Path,
    first: usize,
    scen: &[Scenario],
    records: &[Vec<BlockReport>],
) -> Result<()> {
    let mut t = CsvTable::new(&trajectory_columns("block", scen));
    for (i, s) in scen.iter().enumerate() {
        for (b, r) in records.iter().enumerate() {
            t.push(trajectory_row((first + i) as u64, b, s, &r[i], scen));
        }
    }
    t.write(path)
}

/// The sampled lubrication and speed inputs of the scenarios `scen` (every scenario of a run
/// samples the same), as their column and value: the columns after the fixed ones, only those
/// sampled (a run that samples none keeps the fixed columns alone).
type InputColumn = (&'static str, fn(&Scenario) -> Option<f64>);

/// The [`InputColumn`]s of `scen`.
fn input_columns(scen: &[Scenario]) -> Vec<InputColumn> {
    let all: [InputColumn; 4] = [
        ("oil_temperature_c", |s| s.oil_temperature_c),
        ("roughness_ra_um", |s| s.roughness_ra_um),
        ("viscosity_grade", |s| s.viscosity_grade.map(f64::from)),
        ("driven_speed_rpm", |s| s.driven_speed_rpm),
    ];
    all.into_iter()
        .filter(|c| scen.first().is_some_and(|s| c.1(s).is_some()))
        .collect()
}

/// The columns of a scenario `trajectories.csv`, the second one named `step_column` (`block`
/// for uniform blocks, `step` for the adaptive loop's accepted steps), then the sampled
/// lubrication and speed inputs of `scen` ([`input_columns`]).
pub(crate) fn trajectory_columns<'a>(step_column: &'a str, scen: &[Scenario]) -> Vec<&'a str> {
    let mut c = vec![
        "scenario",
        step_column,
        "cycles",
        "wear_coefficient_m2_per_n",
        "load",
        "omega",
        "tip_relief_um",
        "x0",
        "v0",
        "class",
        "lyapunov_per_period",
        "dynamic_factor",
        "contact_loss_fraction",
        "back_contact_fraction",
        "ste_peak_to_peak_um",
        "stiffness_reduction_percent",
        "max_wear_depth_um",
    ];
    c.extend(input_columns(scen).iter().map(|c| c.0));
    c
}

/// One row of [`trajectory_columns`]: scenario `id`'s record `r` at block or step `step`
/// (`scen` the run's scenarios, for the input columns).
pub(crate) fn trajectory_row(
    id: u64,
    step: usize,
    s: &Scenario,
    r: &BlockReport,
    scen: &[Scenario],
) -> Vec<Cell> {
    let p = &s.params;
    let mut row = vec![
        Cell::Int(id as i64),
        Cell::Int(step as i64),
        Cell::Num(r.cycles),
        Cell::Num(s.wear_coefficient_m2_per_n),
        Cell::Num(p.load),
        Cell::Num(p.omega),
        Cell::Num(p.model_params[TIP_RELIEF_UM]),
        Cell::Num(p.x0),
        Cell::Num(p.v0),
        Cell::from(class_label(&r.class, r.period).as_str()),
        r.lyapunov_per_period.map_or(Cell::from(""), Cell::Num),
        Cell::Num(r.dynamic_factor),
        Cell::Num(r.contact_loss_fraction),
        Cell::Num(r.back_contact_fraction),
        Cell::Num(r.ste_peak_to_peak_um),
        Cell::Num(r.stiffness_reduction_percent),
        Cell::Num(r.max_wear_depth_um),
    ];
    row.extend(
        input_columns(scen)
            .iter()
            .map(|c| c.1(s).map_or(Cell::from(""), Cell::Num)),
    );
    row
}
