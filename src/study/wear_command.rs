//! `gearwear wear` (the quasi-static run) as one library call: the wear coefficient after an
//! optional calibration, the wear history over the cycles (adaptive steps, `--steps` uniform
//! ones, or a duty cycle), the profiles and stiffness reductions at the reported cycle counts,
//! the study's Tables 2 and 3 beside ours, and what the coefficient implies
//! ([`WearInputs::run`]). The files and the text are `crate::report::wear_out`.

use crate::config::Config;
use crate::error::{Error, Result};
use crate::gear::GearPair;
use crate::wear::adaptive_history::{run_history_adaptive, QuasiStaticControl};
use crate::wear::depth::{implications, Implication};
use crate::wear::duty_cycle::{equivalent_torque, run_duty_cycle, DutyBinReport, EquivalentTorque};
use crate::wear::duty_cycle_csv::LevelClass;
use crate::wear::{
    calibrate, calibrate_depth, run_history, study_tables, tooth_wear, DepthCalibration,
    DepthMeasure, Table2, Table3Row, WearHistory, STUDY_TABLE2_CYCLES, STUDY_TABLE3,
};
use serde::Serialize;

/// The inputs of the quasi-static `gearwear wear` run, as its flags give them.
#[derive(Debug, Clone)]
pub struct WearInputs {
    /// `--steps K`: uniform profile updates instead of the adaptive step.
    pub steps: Option<usize>,
    /// `--wear-tol` of the adaptive step (default `wear::control::DEFAULT_WEAR_TOL`).
    pub wear_tol: Option<f64>,
    /// `--check-convergence`: rerun at a quarter of the tolerance and compare.
    pub check_convergence: bool,
    /// `--report-at` (default: the study's Table 3 cycle counts up to the run's).
    pub report_at: Option<Vec<f64>>,
    /// `--calibrate-reduction PCT` (with `--at`).
    pub calibrate_reduction: Option<f64>,
    /// `--calibrate-depth UM` (with `--at`).
    pub calibrate_depth: Option<f64>,
    /// `--depth-measure` of the depth calibration.
    pub depth_measure: DepthMeasure,
    /// `--at N`, the calibration's cycle count.
    pub at: Option<f64>,
    /// `--equivalent-torque` (with a duty cycle).
    pub equivalent_torque: bool,
}

/// One point of a (decimated) wear profile.
#[derive(Debug, Serialize)]
pub struct ProfilePoint {
    /// Profile pressure angle, rad.
    pub pressure_angle_rad: f64,
    /// Radius of the point, mm.
    pub radius_mm: f64,
    /// Wear depth, um.
    pub depth_um: f64,
}

/// Both profiles at one reported cycle count (about 200 points each, the pitch point kept).
#[derive(Debug, Serialize)]
pub struct Profile {
    /// Driven-gear load cycles.
    pub cycles: f64,
    /// The driving gear's profile.
    pub driving: Vec<ProfilePoint>,
    /// The driven gear's profile.
    pub driven: Vec<ProfilePoint>,
    /// Largest depth on the driving flank, um.
    pub driving_max_um: f64,
    /// Largest depth on the driven flank, um.
    pub driven_max_um: f64,
    /// Depth at the driving tooth's tip, um.
    pub driving_tip_um: f64,
    /// Depth at the driven tooth's tip, um.
    pub driven_tip_um: f64,
    /// Depth at the driving tooth's start of active profile, um.
    pub driving_root_um: f64,
    /// Depth at the driven tooth's start of active profile, um.
    pub driven_root_um: f64,
}

/// The reduction of the mean mesh stiffness at a cycle count.
#[derive(Debug, Serialize)]
pub struct Reduction {
    /// Driven-gear load cycles.
    pub cycles: f64,
    /// Reduction of the mean mesh stiffness, percent of the unworn.
    pub percent: f64,
}

/// The JSON of `gearwear wear` (`wear.json`, `--json`).
#[derive(Debug, Serialize)]
pub struct WearOutput {
    /// The wear coefficient used, m^2/N.
    pub wear_coefficient_m2_per_n: f64,
    /// The stiffness calibration, with `--calibrate-reduction`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub calibration: Option<crate::wear::Calibration>,
    /// The depth calibration, with `--calibrate-depth`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub depth_calibration: Option<DepthCalibration>,
    /// What the coefficient used implies at 1e6, 1e7 (and the calibration's) cycles.
    pub implied: Vec<Implication>,
    /// What the default coefficient (the stiffness calibration of the study's pair, 1.26 % at
    /// 1e7 cycles) implies for the configured pair.
    pub stiffness_calibration_implies: Vec<Implication>,
    /// Driven-gear load cycles of the run.
    pub cycles: f64,
    /// Profile updates (the accepted steps of an adaptive run).
    pub steps: usize,
    /// The adaptive step's control and verdict (absent with --steps).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control: Option<QuasiStaticControl>,
    /// Pressure angle of the pitch point, rad (no sliding, no wear there).
    pub pitch_point_pressure_angle_rad: f64,
    /// The profiles at the reported cycle counts and the last.
    pub profiles: Vec<Profile>,
    /// The stiffness reduction at 0, the reported cycle counts and the last.
    pub stiffness_reduction: Vec<Reduction>,
    /// The stiffness reduction at every profile update.
    pub stiffness_reduction_history: Vec<Reduction>,
    /// The study's Table 3 beside ours.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub study_table3: Option<Vec<Table3Row>>,
    /// The cycle count of the study's Table 2.
    pub study_table2_cycles: f64,
    /// The study's Table 2 beside ours.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub study_table2: Option<Table2>,
    /// The stiffness reduction the study's Table 2 profiles give in this stiffness model, %.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub study_table2_implied_reduction_percent: Option<f64>,
    /// Why the study's tables are missing (the coefficient wears a tooth through by 1e7).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub study_tables_note: Option<String>,
    /// The `[duty_cycle]` run's spectrum (absent: the constant `[operating]` load).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duty_cycle: Option<DutyCycleOut>,
}

/// `duty_cycle` of the JSON: the mode and each bin's load, cycles and share of the wear.
#[derive(Debug, Serialize)]
pub struct DutyCycleOut {
    /// `mixed` or `sequence`.
    pub mode: crate::config::DutyCycleMode,
    /// Repetitions of a sequence.
    pub repeat: u64,
    /// Each bin's load, cycles and share of the wear.
    pub bins: Vec<DutyBinReport>,
    /// The time-at-level classes of an imported time series.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub classes: Option<Vec<LevelClass>>,
    /// With --equivalent-torque.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub equivalent_torque: Option<EquivalentTorque>,
}

/// A finished quasi-static wear run: its JSON output and what the files are written from.
#[derive(Debug)]
pub struct WearRun {
    /// The JSON of `wear.json` and `--json`.
    pub output: WearOutput,
    /// The configuration the run used (the coefficient after calibration).
    pub config: Config,
    /// The gear pair.
    pub pair: GearPair,
    /// The whole history.
    pub history: WearHistory,
    /// `--at`, for the text.
    pub at: Option<f64>,
}

impl WearInputs {
    /// Run over `cycles` (checked by the caller with the duty cycle's total), `classes` the
    /// time-at-level classes of an imported duty cycle.
    pub fn run(
        &self,
        mut config: Config,
        cycles: f64,
        classes: Option<Vec<LevelClass>>,
    ) -> Result<WearRun> {
        let inputs = self;
        if let Some(steps) = inputs.steps {
            if !(1..=100_000).contains(&steps) {
                return Err(Error::invalid("--steps", steps, "integer in [1, 100000]"));
            }
            // The calibrations and the study's tables then use the same uniform updates.
            config.wear.steps = steps;
        }
        let wear_tol = inputs
            .wear_tol
            .unwrap_or(crate::wear::control::DEFAULT_WEAR_TOL);
        let pair = GearPair::new(&config)?;
        if inputs.at.is_some()
            && inputs.calibrate_reduction.is_none()
            && inputs.calibrate_depth.is_none()
        {
            return Err(Error::invalid(
                "--at",
                inputs.at.unwrap_or(0.0),
                "only with --calibrate-reduction or --calibrate-depth",
            ));
        }
        let calibration = match (inputs.calibrate_reduction, inputs.at) {
            (Some(pct), Some(at)) => {
                let c = calibrate(&config, pct, at)?;
                config.wear.wear_coefficient_m2_per_n = c.wear_coefficient_m2_per_n;
                Some(c)
            }
            _ => None,
        };
        let depth_calibration = match (inputs.calibrate_depth, inputs.at) {
            (Some(um), Some(at)) => {
                let c = calibrate_depth(&config, um, at, inputs.depth_measure)?;
                config.wear.wear_coefficient_m2_per_n = c.wear_coefficient_m2_per_n;
                Some(c)
            }
            _ => None,
        };
        let report_at: Vec<f64> = match &inputs.report_at {
            Some(v) => v.clone(),
            None => STUDY_TABLE3
                .iter()
                .map(|r| r.0)
                .filter(|&n| n > 0.0 && n <= cycles)
                .collect(),
        };
        let mut duty_cycle = None;
        let hist = match inputs.steps {
            _ if config.duty_cycle.is_some() => {
                let d = run_duty_cycle(
                    &config,
                    Some(cycles),
                    &report_at,
                    wear_tol,
                    inputs.check_convergence,
                )?;
                let equivalent = if inputs.equivalent_torque {
                    Some(equivalent_torque(&config, &d, wear_tol)?)
                } else {
                    None
                };
                duty_cycle = Some(DutyCycleOut {
                    mode: d.mode,
                    repeat: d.repeat,
                    bins: d.bins,
                    classes,
                    equivalent_torque: equivalent,
                });
                d.history
            }
            Some(steps) => run_history(&config, cycles, steps, &report_at)?,
            None => run_history_adaptive(
                &config,
                cycles,
                &report_at,
                wear_tol,
                inputs.check_convergence,
            )?,
        };
        let steps = match &hist.control {
            Some(c) => c.stats.accepted,
            None => hist.reduction_history.len() - 1,
        };
        let profiles: Vec<Profile> = hist
            .snapshots
            .iter()
            .filter(|s| s.cycles == cycles || report_at.contains(&s.cycles))
            .map(|s| profile(&pair, s))
            .collect();
        let mut stiffness_reduction = vec![Reduction {
            cycles: 0.0,
            percent: 0.0,
        }];
        for s in &hist.snapshots {
            if s.cycles > 0.0 && (s.cycles == cycles || report_at.contains(&s.cycles)) {
                stiffness_reduction.push(Reduction {
                    cycles: s.cycles,
                    percent: s.stiffness.reduction_percent,
                });
            }
        }
        // The study's Tables 2 and 3 (one library computation, shared with `reproduce`), and what
        // the coefficient used, and the study's stiffness calibration, imply in depth and stiffness.
        let mut points = vec![STUDY_TABLE2_CYCLES, STUDY_TABLE3[STUDY_TABLE3.len() - 1].0];
        if let Some(at) = inputs.at {
            if !points.contains(&at) {
                points.push(at);
            }
        }
        let study_config = Config {
            wear: crate::config::WearConfig {
                wear_coefficient_m2_per_n: crate::config::CALIBRATED_WEAR_COEFFICIENT_M2_PER_N,
                ..config.wear.clone()
            },
            ..config.clone()
        };
        let ((tables, implied), study_implies) = rayon::join(
            || rayon::join(|| study_tables(&config), || implications(&config, &points)),
            || implications(&study_config, &points[..2]),
        );
        // The comparison needs wear up to 1e7 cycles; a coefficient that wears a tooth through
        // before that leaves it out (with the reason) rather than failing the run.
        let (tables, tables_note) = match tables {
            Ok(t) => (Some(t), None),
            Err(e) => (None, Some(e.to_string())),
        };
        let out = WearOutput {
            wear_coefficient_m2_per_n: config.wear.wear_coefficient_m2_per_n,
            calibration,
            depth_calibration,
            implied,
            stiffness_calibration_implies: study_implies,
            cycles,
            steps,
            control: hist.control.clone(),
            pitch_point_pressure_angle_rad: pair.working_pressure_angle_rad,
            profiles,
            stiffness_reduction,
            stiffness_reduction_history: hist
                .reduction_history
                .iter()
                .map(|&(c, p)| Reduction {
                    cycles: c,
                    percent: p,
                })
                .collect(),
            study_table3: tables.as_ref().map(|t| t.table3.clone()),
            study_table2_cycles: STUDY_TABLE2_CYCLES,
            study_table2: tables.as_ref().map(|t| t.table2.clone()),
            study_table2_implied_reduction_percent: tables
                .as_ref()
                .map(|t| t.table2_implied_reduction_percent),
            study_tables_note: tables_note,
            duty_cycle,
        };
        Ok(WearRun {
            output: out,
            config,
            pair,
            history: hist,
            at: self.at,
        })
    }
}

fn profile(pair: &GearPair, snap: &crate::wear::WearSnapshot) -> Profile {
    let w = tooth_wear(pair, &snap.state);
    let pts = |gear: &crate::gear::Gear, tw: &crate::stiffness::ToothWear| {
        let n = tw.roll_m.len();
        let stride = n.div_ceil(200).max(1);
        let mut idx: Vec<usize> = (0..n).step_by(stride).collect();
        if idx.last() != Some(&(n - 1)) {
            idx.push(n - 1);
        }
        // Keep the pitch point node (zero depth) in the decimated profile.
        if let Some(pp) = tw.breaks_roll_m.first() {
            if let Some(k) = tw.roll_m.iter().position(|r| (r - pp).abs() < 1e-12) {
                if !idx.contains(&k) {
                    idx.push(k);
                    idx.sort_unstable();
                }
            }
        }
        idx.iter()
            .map(|&k| ProfilePoint {
                pressure_angle_rad: gear.pressure_angle_at_roll(tw.roll_m[k]),
                radius_mm: gear.radius_at_roll(tw.roll_m[k]) * 1e3,
                depth_um: tw.depth_m[k] * 1e6,
            })
            .collect::<Vec<_>>()
    };
    let ends = |tw: &crate::stiffness::ToothWear| {
        (
            tw.depth_m.first().copied().unwrap_or(0.0) * 1e6,
            tw.depth_m.last().copied().unwrap_or(0.0) * 1e6,
        )
    };
    let (r1, t1) = ends(&w[0]);
    let (r2, t2) = ends(&w[1]);
    Profile {
        cycles: snap.cycles,
        driving: pts(&pair.driving, &w[0]),
        driven: pts(&pair.driven, &w[1]),
        driving_max_um: w[0].max_depth_m() * 1e6,
        driven_max_um: w[1].max_depth_m() * 1e6,
        driving_tip_um: t1,
        driven_tip_um: t2,
        driving_root_um: r1,
        driven_root_um: r2,
    }
}

impl WearInputs {
    /// The wear coefficient after an optional calibration (`--calibrate-reduction` or
    /// `--calibrate-depth` at `--at`, by the quasi-static run), set in `config`; returns what
    /// was calibrated to, for the text.
    pub fn calibrate(&self, config: &mut Config) -> Result<Option<String>> {
        if self.at.is_some() && self.calibrate_reduction.is_none() && self.calibrate_depth.is_none()
        {
            return Err(Error::invalid(
                "--at",
                self.at.unwrap_or(0.0),
                "only with --calibrate-reduction or --calibrate-depth",
            ));
        }
        Ok(
            match (self.calibrate_reduction, self.calibrate_depth, self.at) {
                (Some(pct), _, Some(at)) => {
                    let c = calibrate(config, pct, at)?;
                    config.wear.wear_coefficient_m2_per_n = c.wear_coefficient_m2_per_n;
                    Some(format!("reduction {pct} % at {at:e} cycles (quasi-static)"))
                }
                (_, Some(um), Some(at)) => {
                    let c = calibrate_depth(config, um, at, self.depth_measure)?;
                    config.wear.wear_coefficient_m2_per_n = c.wear_coefficient_m2_per_n;
                    Some(format!(
                        "{} depth {um} µm at {at:e} cycles (quasi-static)",
                        self.depth_measure
                    ))
                }
                _ => None,
            },
        )
    }
}

/// The inputs of `gearwear wear --dynamic`'s loop, as its flags give them (`None`: the
/// configuration's `[dynamics]` value or the loop's default).
#[derive(Debug, Clone, Default)]
pub struct DynamicInputs {
    /// `--blocks K`: uniform blocks.
    pub blocks: Option<usize>,
    /// `--block-cycles N`: uniform blocks of N cycles.
    pub block_cycles: Option<f64>,
    /// `--load`.
    pub load: Option<f64>,
    /// `--omega`.
    pub omega: Option<f64>,
    /// `--damping`.
    pub damping: Option<f64>,
    /// `--fh`.
    pub fh: Option<f64>,
    /// `--backlash`.
    pub backlash: Option<f64>,
    /// `--x0`.
    pub x0: Option<f64>,
    /// `--v0`.
    pub v0: Option<f64>,
    /// `--periods` per block.
    pub periods: Option<u64>,
    /// `--transient` per block.
    pub transient: Option<u64>,
    /// `--steps-per-period`.
    pub steps_per_period: Option<u64>,
    /// `--series-periods` the forces are averaged over (default 240).
    pub series_periods: Option<u64>,
    /// `--exact-every R`: the exact worn stiffness every R-th block.
    pub exact_every: usize,
    /// `--check-convergence`.
    pub check_convergence: bool,
    /// `--wear-tol` of the adaptive blocks.
    pub wear_tol: Option<f64>,
    /// `--regime-resolution` of the located transitions.
    pub regime_resolution: Option<f64>,
}

/// A whole-number flag as `u32`, naming the flag when it does not fit.
fn u32_input(flag: &str, v: Option<u64>, default: u32) -> Result<u32> {
    match v {
        None => Ok(default),
        Some(n) => u32::try_from(n)
            .map_err(|_| Error::invalid(flag, n, format!("integer in [0, {}]", u32::MAX))),
    }
}

impl DynamicInputs {
    /// The loop's spec over `cycles` for `config` (after any calibration): every flag checked,
    /// naming it.
    pub fn spec(
        &self,
        config: &Config,
        cycles: f64,
    ) -> Result<crate::wear::dynamic::DynamicWearSpec> {
        use crate::config::param::Param;
        use crate::dynamics::TrajectoryParams;
        let blocks = crate::wear::dynamic::check_blocks(cycles, self.blocks, self.block_cycles)?;
        let uniform = self.blocks.is_some() || self.block_cycles.is_some();
        let adaptive = if uniform {
            None
        } else {
            Some(crate::wear::dynamic::adaptive::AdaptiveSpec::new(
                self.wear_tol
                    .unwrap_or(crate::wear::dynamic::adaptive::DEFAULT_WEAR_TOL),
                self.regime_resolution
                    .unwrap_or(crate::wear::dynamic::adaptive::DEFAULT_REGIME_RESOLUTION),
            )?)
        };
        let d = &config.dynamics;
        for (p, flag, v) in [
            (Param::Load, "--load", self.load),
            (Param::Damping, "--damping", self.damping),
            (Param::Fh, "--fh", self.fh),
            (Param::Omega, "--omega", self.omega),
            (Param::Backlash, "--backlash", self.backlash),
            (Param::X0, "--x0", self.x0),
            (Param::V0, "--v0", self.v0),
        ] {
            if let Some(v) = v {
                p.check(flag, v)?;
            }
        }
        let params = TrajectoryParams {
            load: self.load.unwrap_or(d.load),
            damping: self.damping.unwrap_or(d.damping),
            fh: self.fh.unwrap_or(d.fh),
            omega: self.omega.unwrap_or(d.omega),
            backlash: self.backlash.unwrap_or(d.backlash),
            x0: self.x0.unwrap_or(d.x0),
            v0: self.v0.unwrap_or(d.v0),
            ..d.params()
        };
        params.validate(1)?;
        let steps = u32_input(
            "--steps-per-period",
            self.steps_per_period,
            d.steps_per_period,
        )?;
        let (lo, hi) = crate::dynamics::nodes::STEPS_PER_PERIOD_RANGE;
        if !(lo..=hi).contains(&steps) {
            return Err(Error::invalid(
                "--steps-per-period",
                steps,
                format!("integer in [{lo}, {hi}]"),
            ));
        }
        let periods = u32_input("--periods", self.periods, d.periods)?;
        let transient = u32_input("--transient", self.transient, d.transient)?;
        if periods == 0 {
            return Err(Error::invalid("--periods", periods, ">= 1"));
        }
        if transient >= periods {
            return Err(Error::invalid(
                "--transient",
                transient,
                format!("< --periods ({periods})"),
            ));
        }
        let series_periods = u32_input("--series-periods", self.series_periods, 240)?;
        if series_periods == 0 {
            return Err(Error::invalid("--series-periods", series_periods, ">= 1"));
        }
        Ok(crate::wear::dynamic::DynamicWearSpec {
            cycles,
            blocks,
            exact_every: self.exact_every,
            params,
            psi_rad: d.psi_rad,
            settings: crate::dynamics::IntegrationSettings {
                steps_per_period: steps,
                periods,
                transient,
                ..crate::dynamics::IntegrationSettings::default()
            },
            series_periods,
            check_convergence: self.check_convergence,
            adaptive,
        })
    }
}
