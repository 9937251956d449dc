//! `gearwear reproduce`: the study reproduced end to end, in one command with no config.
//!
//! 1. Table 1 (the gear pair) and the contact ratio, from the configuration and the geometry.
//! 2. Table 2 (wear depth against profile pressure angle after 1e6 cycles, both gears) and
//!    Table 3 (mesh-stiffness reduction against cycles) beside the study's numbers.
//! 3. The eight dynamic cases (`F_m` = 0.04 and 0.08 at N = 0, 2e6, 6e6, 1e7), each classified
//!    with its evidence, rerun at `2S`, and drawn (time history, phase portrait, Poincaré map,
//!    spectrum).
//! 4. Bifurcation diagrams of the Poincaré `x` against wear cycles (both loads) and against
//!    `w_h` (unworn pair, both loads), each an ensemble on the CPU backend, one trajectory per
//!    parameter value, every trajectory classified.
//! 5. `report.md`, saying where our results agree with the study's narrative and where not,
//!    and `summary.json` with every number.

mod cases;
mod diagrams;
mod findings;
mod report;
mod sections;
mod tables;

use cases::eight_cases;
use diagrams::{bifurcation_settings, omega_bifurcations, wear_bifurcations};
use findings::findings;
use report::{report_markdown, write_tables};
use sections::{dynamic_wear_stage, lubricated_plots};
use tables::table1;

use crate::analysis::{classify, Classification, Regime};
use crate::backend::cpu::CpuBackend;
use crate::backend::Backend;
use crate::config::Config;
use crate::dynamics::{
    EnsembleProblem, IntegrationSettings, StiffnessNodes, StiffnessRepresentation, TrajectoryParams,
};
use crate::dynamics::{ModelKind, PhaseTable};
use crate::error::{Error, Result};
use crate::gear::GearPair;
use crate::io::csv::{Cell, CsvTable};
use crate::io::{write_json_atomic, write_text_atomic};
use crate::plot::Plot;
use crate::simulation::SimulationSpec;
use crate::stiffness::NormalisedStiffness;
use crate::wear::{self, WearStiffnessTable};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The study's contact ratio (text after Table 1).
pub const STUDY_CONTACT_RATIO: f64 = 2.23;
/// The study's Tables 2 and 3 (kept with the wear model that is compared with them).
pub use crate::wear::{STUDY_TABLE2, STUDY_TABLE2_CYCLES as TABLE2_CYCLES, STUDY_TABLE3};
/// Levels of the wear-severity table behind the wear diagrams.
pub const WEAR_TABLE_LEVELS: usize = 41;
/// The `w_h` window of the zoomed frequency diagram (light load): wide enough to hold the
/// frequency shift equivalent to the study's largest stiffness reduction many times over.
pub const OMEGA_ZOOM: (f64, f64) = (0.95, 1.10);
/// Initial states per side of the (x0, v0) grid of the coexisting-attractor check.
pub const IC_GRID: usize = 6;

pub use super::STUDY_LOADS;

/// What `reproduce` runs; the defaults are the documented study reproduction.
#[derive(Debug, Clone)]
pub struct ReproduceOptions {
    /// Output directory.
    pub out_dir: PathBuf,
    /// Wear-cycle values of the wear bifurcation diagrams (0 to 1e7).
    pub wear_values: usize,
    /// `w_h` values of the frequency bifurcation diagrams.
    pub omega_values: usize,
    /// `w_h` range of the frequency diagrams.
    pub omega_range: (f64, f64),
    /// Periods of each bifurcation trajectory (transient included).
    pub bifurcation_periods: u32,
    /// Transient periods of each bifurcation trajectory.
    pub bifurcation_transient: u32,
    /// Rerun every case at `2S`.
    pub check_convergence: bool,
}

impl Default for ReproduceOptions {
    fn default() -> Self {
        ReproduceOptions {
            out_dir: PathBuf::from("out/reproduce"),
            wear_values: 301,
            omega_values: 301,
            omega_range: (0.2, 2.0),
            bifurcation_periods: 1000,
            bifurcation_transient: 600,
            check_convergence: true,
        }
    }
}

/// One row of Table 1.
#[derive(Debug, Clone, Serialize)]
pub struct Table1Row {
    /// Parameter, with unit.
    pub parameter: String,
    /// Driving gear (or the common value).
    pub driving: String,
    /// Driven gear (empty when common).
    pub driven: String,
}

/// Table 1 and the derived geometry.
#[derive(Debug, Clone, Serialize)]
pub struct Table1 {
    /// The rows, as in the study.
    pub rows: Vec<Table1Row>,
    /// Our contact ratio.
    pub contact_ratio: f64,
    /// The study's.
    pub contact_ratio_study: f64,
    /// Working pressure angle, degrees.
    pub working_pressure_angle_deg: f64,
    /// Working centre distance, mm.
    pub center_distance_mm: f64,
}

pub use crate::wear::study::{Table2, Table2Row, Table3Row};

/// One of the eight dynamic cases.
#[derive(Debug, Clone, Serialize)]
pub struct CaseResult {
    /// Directory name (`light_N2e6`).
    pub name: String,
    /// Mean load `F_m`.
    pub load: f64,
    /// Wear cycles.
    pub cycles: f64,
    /// Mesh-stiffness reduction of this wear state, %.
    pub stiffness_reduction_percent: f64,
    /// Our label (`periodic-1`, `chaotic`, ...).
    pub class: String,
    /// Our classification with its evidence.
    pub classification: Classification,
    /// Floquet multiplier moduli when periodic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floquet_moduli: Option<Vec<f64>>,
    /// Label at `2S`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub class_doubled: Option<String>,
    /// Lyapunov exponent per period at `2S`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_per_period_doubled: Option<f64>,
    /// Whether regime and period are the same at `2S`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub unchanged_at_2s: Option<bool>,
    /// The study's words for this case.
    pub study: String,
    /// Whether our regime matches the study's.
    pub agrees: bool,
    /// Files written for this case (relative to the output directory).
    pub files: Vec<String>,
    /// Label of the same case with the other stiffness representation (exact curve when the
    /// run used the Fourier series, and the reverse).
    pub class_other_stiffness: String,
    /// Labels reached from a grid of initial states (x0, v0 in [-1, 1], `IC_GRID` per side),
    /// with counts: more than one label means coexisting attractors.
    pub attractors_from_initial_states: Vec<(String, usize)>,
}

pub(crate) use super::bifurcation::bifurcation;
pub use super::bifurcation::regime_color;
pub use super::bifurcation::{Bifurcation, BifurcationPoint, BIFURCATION_POINTS_DRAWN};

/// A stiffness mean reduced to `1 - r` gives, after rescaling time by `sqrt(1 - r)`, the
/// unworn equation at `w_h / sqrt(1 - r)` (with load and damping changed by the same small
/// factor): the largest wear of the study moves the system this far along the `w_h` axis.
#[derive(Debug, Clone, Serialize)]
pub struct EquivalentShift {
    /// The largest stiffness reduction of the eight cases, %.
    pub max_reduction_percent: f64,
    /// `w_h / sqrt(1 - r)`.
    pub omega_equivalent: f64,
    /// Distinct labels of the zoomed light-load sweep between `w_h` and the equivalent value.
    pub classes_in_window: Vec<String>,
    /// Sweep values in that window.
    pub values_in_window: usize,
}

/// Everything `reproduce` found.
#[derive(Debug, Clone, Serialize)]
pub struct ReproduceSummary {
    /// Format tag of this file, [`crate::version::REPRODUCE_SUMMARY_FORMAT`].
    pub format: String,
    /// gearwear version.
    pub version: String,
    /// Wall time of the whole reproduction, s.
    pub wall_time_s: f64,
    /// Backend of the ensembles.
    pub backend: String,
    /// Table 1.
    pub table1: Table1,
    /// Table 2.
    pub table2: Table2,
    /// Table 3.
    pub table3: Vec<Table3Row>,
    /// The eight cases.
    pub cases: Vec<CaseResult>,
    /// Wear bifurcation diagrams (light, heavy).
    pub bifurcation_wear: Vec<Bifurcation>,
    /// Frequency bifurcation diagrams (light, heavy), unworn.
    pub bifurcation_omega: Vec<Bifurcation>,
    /// Maximum interpolation error of the wear-severity table used by the wear diagrams, in kbar.
    pub wear_table_max_error: f64,
    /// The largest wear as an equivalent shift of `w_h`, and the classes found across it.
    pub equivalent_frequency_shift: EquivalentShift,
    /// Plain-language findings, as in report.md.
    pub findings: Vec<String>,
    /// Beyond the study: wear as geometry (the STE against wear for two calibrations).
    pub beyond_the_study: crate::study::beyond::BeyondStudy,
    /// Beyond the study: the cases and the wear bifurcation with the pair-wise model.
    pub pairwise_dynamics: crate::study::pairwise_study::PairwiseDynamics,
    /// Beyond the study: the cases and the frequency sweep with the multi-DOF model.
    pub mdof_dynamics: crate::study::mdof_study::MdofStudy,
    /// Beyond the study: wear and dynamics as one loop (quasi-static, static-contact and
    /// dynamic wear after 1e7 cycles at both loads).
    pub dynamic_wear: crate::study::dynamic_wear_study::DynamicWearStudy,
    /// Beyond the study: the light and heavy load as a two-level duty cycle through the
    /// wear–dynamics loop, against each load alone.
    pub duty_cycle: crate::study::duty_cycle_study::DutyCycleStudy,
    /// Beyond the study: the lubricated contact (lambda along the path, wear under the
    /// Archard and the lambda law, STE and regime, at three oil temperatures).
    pub lubricated: crate::study::lubricated_study::LubricatedStudy,
    /// Wall time of each stage, s.
    pub stage_times_s: Vec<(String, f64)>,
}

fn num(v: f64, digits: usize) -> String {
    format!("{v:.digits$}")
}

fn opt(v: Option<f64>, digits: usize) -> String {
    v.map_or("–".to_string(), |v| format!("{v:.digits$}"))
}

fn cycles_name(n: f64) -> String {
    if n == 0.0 {
        "0".into()
    } else {
        let e = n.log10().floor() as i32;
        let m = n / 10f64.powi(e);
        if (m - m.round()).abs() < 1e-9 {
            format!("{}e{e}", m.round() as i64)
        } else {
            format!("{m}e{e}")
        }
    }
}

fn study_words(load: f64, cycles: f64) -> (&'static str, fn(&Classification) -> bool) {
    let heavy = load >= 0.06;
    if heavy {
        return ("periodic", |c| c.regime == Regime::Periodic);
    }
    if cycles == 0.0 {
        return (
            "quasi-periodic (discrete Poincaré points, dominant peak at 0.2 w_h: '5x quasi-periodic')",
            |c| {
                c.regime == Regime::QuasiPeriodic
                    || (c.regime == Regime::Periodic && c.period == Some(5))
            },
        );
    }
    if cycles == 6e6 {
        return ("near-periodic", |c| {
            matches!(c.regime, Regime::Periodic | Regime::QuasiPeriodic)
        });
    }
    ("chaotic", |c| c.regime == Regime::Chaotic)
}

/// Run the reproduction with `config` (the study's pair by default) and write everything into
/// `options.out_dir`.
pub fn reproduce(config: &Config, options: &ReproduceOptions) -> Result<ReproduceSummary> {
    reproduce_on(config, options, &CpuBackend::new())
}

/// [`reproduce`] with the ensembles (the bifurcation diagrams) on `backend`; the eight cases
/// are single f64 trajectories on the CPU reference path.
pub fn reproduce_on(
    config: &Config,
    options: &ReproduceOptions,
    backend: &dyn Backend,
) -> Result<ReproduceSummary> {
    let started = Instant::now();
    let out = &options.out_dir;
    std::fs::create_dir_all(out).map_err(|e| Error::io(out, e))?;
    let pair = GearPair::new(config)?;
    let d = &config.dynamics;

    let mut stages: Vec<(String, f64)> = Vec::new();
    let mut lap = Instant::now();
    let mut stage = |name: &str, stages: &mut Vec<(String, f64)>| {
        stages.push((name.to_string(), lap.elapsed().as_secs_f64()));
        lap = Instant::now();
    };
    // Tables.
    let t1 = table1(config, &pair);
    // The wear computations are independent: Table 2's run to 1e6 cycles, the exact runs to
    // 2e6, 6e6 and 1e7 cycles (the same path as `simulate --wear-cycles`), and the
    // wear-severity table of the wear diagrams; run them side by side.
    let k_w = config.wear.wear_coefficient_m2_per_n;
    let max_cycles = STUDY_TABLE3[STUDY_TABLE3.len() - 1].0;
    let (tables, table) = rayon::join(
        || wear::study_tables(config),
        || WearStiffnessTable::build(config, wear::severity(k_w, max_cycles), WEAR_TABLE_LEVELS),
    );
    let (tables, table) = (tables?, table?);
    stage("wear runs (Table 2, Table 3, severity table)", &mut stages);
    let wear::StudyTables {
        table2: t2,
        table3: t3,
        states: worn_states,
        ..
    } = tables;

    let cases = eight_cases(config, options, &worn_states)?;
    stage(
        "eight cases (2S reruns, other stiffness, initial-state grid, files)",
        &mut stages,
    );
    let bif_wear = wear_bifurcations(config, options, &table, backend)?;
    stage(
        "wear bifurcation ensemble, classification and files",
        &mut stages,
    );
    let (bif_omega, equivalent) = omega_bifurcations(config, options, &worn_states, backend)?;
    stage("frequency bifurcation", &mut stages);
    let s = d.steps_per_period;
    let findings = findings(&t1, &t2, &t3, &cases, &bif_wear, &bif_omega, &equivalent);
    let beyond = crate::study::beyond::beyond_the_study(config, out)?;
    stage("beyond the study: STE against wear", &mut stages);
    let calibrations: Vec<(String, f64)> = beyond
        .calibrations
        .iter()
        .map(|c| (c.name.clone(), c.wear_coefficient_m2_per_n))
        .collect();
    let pairwise = crate::study::pairwise_study::pairwise_dynamics(
        config,
        &calibrations,
        options.wear_values / 5 + 1,
        &bifurcation_settings(options, s),
        backend,
        out,
    )?;
    stage("beyond the study: pair-wise dynamics", &mut stages);
    let no = (options.omega_values / 5 + 1).max(2);
    let (w0, w1) = options.omega_range;
    let omegas: Vec<f64> = (0..no)
        .map(|j| w0 + (w1 - w0) * j as f64 / (no - 1) as f64)
        .collect();
    let mdof = crate::study::mdof_study::mdof_study(
        config,
        &omegas,
        &bifurcation_settings(options, s),
        backend,
        out,
    )?;
    stage("beyond the study: multi-DOF dynamics", &mut stages);
    let dynamic_wear = dynamic_wear_stage(config, &calibrations, out)?;
    stage("beyond the study: dynamic wear loop", &mut stages);
    let duty_cycle = crate::study::duty_cycle_study::duty_cycle_study(
        config,
        dynamic_wear.wear_coefficient_m2_per_n,
        &CpuBackend::new(),
    )?;
    stage("beyond the study: two-level load spectrum", &mut stages);
    let mut lubricated = crate::study::lubricated_study::lubricated_study(config, &STUDY_LOADS)?;
    lubricated.plots = lubricated_plots(&lubricated, out)?;
    stage("beyond the study: lubricated contact", &mut stages);
    let mut summary = ReproduceSummary {
        format: crate::version::REPRODUCE_SUMMARY_FORMAT.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        wall_time_s: 0.0,
        backend: backend.name(),
        table1: t1,
        table2: t2,
        table3: t3,
        cases,
        bifurcation_wear: bif_wear,
        bifurcation_omega: bif_omega,
        wear_table_max_error: table.max_error(),
        equivalent_frequency_shift: equivalent,
        findings,
        beyond_the_study: beyond,
        pairwise_dynamics: pairwise,
        mdof_dynamics: mdof,
        dynamic_wear,
        duty_cycle,
        lubricated,
        stage_times_s: stages,
    };
    write_tables(out, &summary)?;
    summary.wall_time_s = started.elapsed().as_secs_f64();
    write_text_atomic(&out.join("report.md"), &report_markdown(config, &summary))?;
    write_json_atomic(&out.join("summary.json"), &summary)?;
    Ok(summary)
}
