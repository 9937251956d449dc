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

use crate::analysis::{classify, Classification, Regime};
use crate::backend::cpu::CpuBackend;
use crate::backend::{Backend, EnsembleSolution};
use crate::config::Config;
use crate::dynamics::{
    EnsembleProblem, IntegrationSettings, StiffnessNodes, StiffnessRepresentation, TrajectoryParams,
};
use crate::dynamics::{ModelKind, PhaseTable};
use crate::error::{Error, Result};
use crate::gear::GearPair;
use crate::io::csv::{Cell, CsvTable};
use crate::io::{write_json_atomic, write_text_atomic};
use crate::report::plot::{Plot, Series, Style};
use crate::report::trajectory::{self, SimulationSpec};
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
/// The study's two loads (light, heavy).
pub const STUDY_LOADS: [f64; 2] = [0.04, 0.08];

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

/// One point of a bifurcation diagram.
#[derive(Debug, Clone, Serialize)]
pub struct BifurcationPoint {
    /// The swept value (cycles or `w_h`).
    pub value: f64,
    /// Mean load.
    pub load: f64,
    /// Label.
    pub class: String,
    /// Regime.
    pub regime: Regime,
    /// Period when periodic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period: Option<u32>,
    /// Lyapunov exponent per period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_per_period: Option<f64>,
    /// 0-1 K.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zero_one_k: Option<f64>,
}

/// A bifurcation diagram's numbers.
#[derive(Debug, Clone, Serialize)]
pub struct Bifurcation {
    /// `wear_cycles` or `omega`.
    pub parameter: String,
    /// Mean load.
    pub load: f64,
    /// Every value with its class.
    pub points: Vec<BifurcationPoint>,
    /// Trajectories per regime, in [`Regime::ALL`] order.
    pub counts: Vec<(Regime, usize)>,
    /// Times the label (regime and period) changes between neighbouring values.
    pub label_changes: usize,
    /// Largest Lyapunov exponent per period found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_lyapunov_per_period: Option<f64>,
    /// The SVG file.
    pub plot: String,
}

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

fn table1(config: &Config, pair: &GearPair) -> Table1 {
    let g = &config.gear;
    let row = |p: &str, a: String, b: String| Table1Row {
        parameter: p.into(),
        driving: a,
        driven: b,
    };
    let rows = vec![
        row(
            "Number of teeth z",
            g.driving.teeth.to_string(),
            g.driven.teeth.to_string(),
        ),
        row("Module m (mm)", num(g.module_mm, 2), num(g.module_mm, 2)),
        row(
            "Pressure angle alpha0 (deg)",
            num(g.pressure_angle_deg, 1),
            num(g.pressure_angle_deg, 1),
        ),
        row(
            "Addendum coefficient",
            num(g.driving.addendum_coefficient, 2),
            num(g.driven.addendum_coefficient, 2),
        ),
        row(
            "Profile shift coefficient",
            num(g.driving.profile_shift, 2),
            num(g.driven.profile_shift, 2),
        ),
        row(
            "Young's modulus E (GPa)",
            num(config.material.youngs_modulus_gpa, 0),
            String::new(),
        ),
        row(
            "Poisson's ratio",
            num(config.material.poisson_ratio, 2),
            String::new(),
        ),
        row("Face width L (mm)", num(g.face_width_mm, 1), String::new()),
        row(
            "Driven gear speed (rpm)",
            num(config.operating.driven_speed_rpm, 0),
            String::new(),
        ),
        row(
            "Torque (N m)",
            num(config.operating.torque_nm, 1),
            String::new(),
        ),
    ];
    Table1 {
        rows,
        contact_ratio: pair.contact_ratio,
        contact_ratio_study: STUDY_CONTACT_RATIO,
        working_pressure_angle_deg: pair.working_pressure_angle_rad.to_degrees(),
        center_distance_mm: pair.center_distance_m * 1e3,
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

/// The plots of the lubricated section: lambda along the path at each oil temperature with
/// the law's lambda_1 and lambda_2, and each flank's wear under both laws. Returns the files.
fn lubricated_plots(
    s: &crate::study::lubricated_study::LubricatedStudy,
    out: &Path,
) -> Result<Vec<String>> {
    let mut plot = Plot::new(
        &format!(
            "Specific film thickness along the path: {}, Ra = {} µm, {} rpm (driven)",
            s.oil, s.roughness_ra_um, s.driven_speed_rpm
        ),
        "line-of-action position from the start of contact (mm)",
        "lambda = h_min / sigma (-)",
    );
    let mut g_mm: f64 = 0.0;
    for t in &s.temperatures {
        g_mm = g_mm.max(t.path_length_mm);
        plot = plot.line(
            &format!("{} degC", t.oil_temperature_c),
            t.lambda_along_path.iter().map(|p| (p[0], p[1])).collect(),
        );
    }
    for (name, l) in [
        ("boundary below", s.boundary_lambda),
        ("full film above", s.full_film_lambda),
    ] {
        plot = plot.line(&format!("lambda = {l} ({name})"), vec![(0.0, l), (g_mm, l)]);
    }
    let mut files = vec!["lubricated_lambda.svg".to_string()];
    plot.save_svg(&out.join(&files[0]))?;
    let arch = s.profiles.iter().find(|p| p.name == "archard");
    for gear in ["driving", "driven"] {
        let mut plot = Plot::new(
            &format!(
                "Wear of the {gear} flank after {:e} cycles: Archard and the lambda law ({}, Ra = {} µm)",
                s.cycles, s.oil, s.roughness_ra_um
            ),
            "roll angle of the involute (rad)",
            "wear depth (µm)",
        );
        for p in s.profiles.iter().filter(|p| p.name != "unworn") {
            let Some(pp) = &p.profiles else { continue };
            let g = if gear == "driving" {
                &pp.driving
            } else {
                &pp.driven
            };
            // A lambda profile equal to Archard's (boundary everywhere) hides under it.
            let same = p.name != "archard" && arch.is_some_and(|a| a.profiles == p.profiles);
            plot = plot.line(
                &format!("{}{}", p.name, if same { " (= archard)" } else { "" }),
                g.roll_angle_rad
                    .iter()
                    .copied()
                    .zip(g.depth_um.iter().copied())
                    .collect(),
            );
        }
        let name = format!("lubricated_wear_{gear}.svg");
        plot.save_svg(&out.join(&name))?;
        files.push(name);
    }
    Ok(files)
}

/// The dynamic wear loop at both loads with the depth calibration's coefficient (the
/// `depth` entry of `calibrations`), on the CPU reference path in f64 like the eight cases.
fn dynamic_wear_stage(
    config: &Config,
    calibrations: &[(String, f64)],
    out: &Path,
) -> Result<crate::study::dynamic_wear_study::DynamicWearStudy> {
    let k_w = calibrations
        .iter()
        .find(|c| c.0 == "depth")
        .map(|c| c.1)
        .ok_or_else(|| Error::Inconsistent("reproduce: no depth calibration".into()))?;
    crate::study::dynamic_wear_study::dynamic_wear_study(config, k_w, &CpuBackend::new(), out)
}

/// The study's eight cases (two loads x four wear states), each with its files, the `2S`
/// rerun, the other stiffness representation and the initial-state grid.
fn eight_cases(
    config: &Config,
    options: &ReproduceOptions,
    worn_states: &[(f64, NormalisedStiffness)],
) -> Result<Vec<CaseResult>> {
    let out = &options.out_dir;
    let d = &config.dynamics;
    let harmonics = d.harmonics;
    // The eight cases.
    let case_specs: Vec<(f64, usize)> = STUDY_LOADS
        .iter()
        .flat_map(|&l| (0..worn_states.len()).map(move |k| (l, k)))
        .collect();
    #[allow(clippy::type_complexity)]
    let sims: Vec<Result<(f64, usize, trajectory::Simulation, String)>> = case_specs
        .par_iter()
        .map(|&(load, k)| {
            let (n, ns) = &worn_states[k];
            let stiffness = trajectory::curve_of(ns, *n, d.stiffness, harmonics)?;
            let spec = SimulationSpec {
                params: TrajectoryParams { load, ..d.params() },
                psi_rad: d.psi_rad,
                settings: trajectory::recording_settings(
                    d.steps_per_period,
                    d.periods,
                    d.transient,
                ),
                stiffness,
            };
            let sim = trajectory::simulate(&spec, options.check_convergence)?;
            let other = match d.stiffness {
                StiffnessRepresentation::Fourier => StiffnessRepresentation::Exact,
                StiffnessRepresentation::Exact => StiffnessRepresentation::Fourier,
            };
            let other_spec = SimulationSpec {
                stiffness: trajectory::curve_of(ns, *n, other, harmonics)?,
                ..spec
            };
            let other_label = trajectory::simulate(&other_spec, false)?
                .analysis
                .classification
                .label();
            Ok((load, k, sim, other_label))
        })
        .collect();
    let mut cases = Vec::new();
    let attractors = initial_state_check(config, &case_specs, worn_states)?;
    for (ci, r) in sims.into_iter().enumerate() {
        let (load, k, sim, other_label) = r?;
        let (n, ns) = &worn_states[k];
        let name = format!(
            "{}_N{}",
            if load >= 0.06 { "heavy" } else { "light" },
            cycles_name(*n)
        );
        let dir = out.join("cases").join(&name);
        let title = format!("F_m = {load}, N = {} cycles", cycles_name(*n));
        let files = sim.write(&dir, "", &title)?;
        let c = sim.analysis.classification.clone();
        let (words, matches) = study_words(load, *n);
        cases.push(CaseResult {
            name: name.clone(),
            load,
            cycles: *n,
            stiffness_reduction_percent: ns.reduction_percent,
            class: c.label(),
            agrees: matches(&c),
            classification: c,
            floquet_moduli: sim.analysis.floquet.as_ref().map(|f| f.moduli.clone()),
            class_doubled: sim.convergence.as_ref().map(|v| v.class_doubled.clone()),
            lyapunov_per_period_doubled: sim
                .convergence
                .as_ref()
                .and_then(|v| v.lyapunov_per_period_doubled),
            unchanged_at_2s: sim.convergence.as_ref().map(|v| v.unchanged),
            study: words.into(),
            files: files
                .iter()
                .filter_map(|f| f.strip_prefix(out).ok())
                .map(|f| f.display().to_string())
                .collect(),
            class_other_stiffness: other_label,
            attractors_from_initial_states: attractors[ci].clone(),
        });
    }

    Ok(cases)
}

/// Bifurcation against wear, both loads: one ensemble, one trajectory per (load, cycles).
fn wear_bifurcations(
    config: &Config,
    options: &ReproduceOptions,
    table: &WearStiffnessTable,
    backend: &dyn Backend,
) -> Result<Vec<Bifurcation>> {
    let out = &options.out_dir;
    let d = &config.dynamics;
    let harmonics = d.harmonics;
    let k_w = config.wear.wear_coefficient_m2_per_n;
    let max_cycles = STUDY_TABLE3[STUDY_TABLE3.len() - 1].0;
    let s = d.steps_per_period;
    let nw = options.wear_values.max(2);
    let wear_cycles: Vec<f64> = (0..nw)
        .map(|j| max_cycles * j as f64 / (nw - 1) as f64)
        .collect();
    let mut stiffness = Vec::with_capacity(nw);
    for &n in &wear_cycles {
        let ns = table.at(wear::severity(k_w, n))?;
        stiffness.push(trajectory::curve_of(&ns, n, d.stiffness, harmonics)?.nodes(s)?);
    }
    let settings = bifurcation_settings(options, s);
    let base = d.params();
    let mut trajs = Vec::new();
    for &load in &STUDY_LOADS {
        for j in 0..nw {
            trajs.push(TrajectoryParams {
                load,
                stiffness_index: j as u32,
                ..base
            });
        }
    }

    let prob = EnsembleProblem {
        model: ModelKind::Study,
        settings: settings.clone(),
        psi_rad: d.psi_rad,
        tables: stiffness.into_iter().map(PhaseTable::from).collect(),
        trajectories: trajs,
        initial_states: None,
    };
    let sol = backend.solve(&prob, &|_| {})?;
    let mut bif_wear = Vec::new();
    for (li, &load) in STUDY_LOADS.iter().enumerate() {
        let idx: Vec<usize> = (li * nw..(li + 1) * nw).collect();
        bif_wear.push(bifurcation(
            out,
            "wear_cycles",
            load,
            &idx,
            &wear_cycles,
            &prob,
            &sol,
            1e-6,
            "wear cycles N (1e6)",
        )?);
    }

    Ok(bif_wear)
}

/// Bifurcation against `w_h`, unworn, both loads, and the zoom near the study's `w_h = 1`
/// with the frequency shift that the largest wear amounts to.
fn omega_bifurcations(
    config: &Config,
    options: &ReproduceOptions,
    worn_states: &[(f64, NormalisedStiffness)],
    backend: &dyn Backend,
) -> Result<(Vec<Bifurcation>, EquivalentShift)> {
    let out = &options.out_dir;
    let d = &config.dynamics;
    let harmonics = d.harmonics;
    let s = d.steps_per_period;
    let settings = bifurcation_settings(options, s);
    let base = d.params();
    let no = options.omega_values.max(2);
    let (w0, w1) = options.omega_range;
    let omegas: Vec<f64> = (0..no)
        .map(|j| w0 + (w1 - w0) * j as f64 / (no - 1) as f64)
        .collect();
    let unworn_nodes: StiffnessNodes =
        trajectory::curve_of(&worn_states[0].1, 0.0, d.stiffness, harmonics)?.nodes(s)?;
    let mut trajs = Vec::new();
    for &load in &STUDY_LOADS {
        for &w in &omegas {
            trajs.push(TrajectoryParams {
                load,
                omega: w,
                ..base
            });
        }
    }
    let prob_w = EnsembleProblem {
        model: ModelKind::Study,
        settings,
        psi_rad: d.psi_rad,
        tables: vec![unworn_nodes.into()],
        trajectories: trajs,
        initial_states: None,
    };
    let sol_w = backend.solve(&prob_w, &|_| {})?;
    let mut bif_omega = Vec::new();
    for (li, &load) in STUDY_LOADS.iter().enumerate() {
        let idx: Vec<usize> = (li * no..(li + 1) * no).collect();
        bif_omega.push(bifurcation(
            out,
            "omega",
            load,
            &idx,
            &omegas,
            &prob_w,
            &sol_w,
            1.0,
            "mesh frequency ratio w_h (-)",
        )?);
    }

    // Zoom on w_h near the study's 1, light load: a stiffness mean reduced to (1 - r) is the
    // unworn system at w_h / sqrt(1 - r) (rescaling time by sqrt(1 - r); load and damping
    // change by the same small factors), so the wear sweep's effect is a shift of about r / 2.
    let nz = options.omega_values.max(2);
    let (z0, z1) = OMEGA_ZOOM;
    let zoom: Vec<f64> = (0..nz)
        .map(|j| z0 + (z1 - z0) * j as f64 / (nz - 1) as f64)
        .collect();
    let prob_z = EnsembleProblem {
        trajectories: zoom
            .iter()
            .map(|&w| TrajectoryParams {
                load: STUDY_LOADS[0],
                omega: w,
                ..base
            })
            .collect(),
        ..prob_w
    };
    let sol_z = backend.solve(&prob_z, &|_| {})?;
    let idx: Vec<usize> = (0..nz).collect();
    let mut zb = bifurcation(
        out,
        "omega_zoom",
        STUDY_LOADS[0],
        &idx,
        &zoom,
        &prob_z,
        &sol_z,
        1.0,
        "mesh frequency ratio w_h (-)",
    )?;
    zb.parameter = "omega".into();
    let r_max = worn_states
        .last()
        .map_or(0.0, |w| w.1.reduction_percent / 100.0);
    let w_equiv = d.omega / (1.0 - r_max).sqrt();
    let in_window: Vec<&BifurcationPoint> = zb
        .points
        .iter()
        .filter(|p| {
            p.value >= d.omega.min(w_equiv) - 1e-12 && p.value <= d.omega.max(w_equiv) + 1e-12
        })
        .collect();
    let equivalent = EquivalentShift {
        max_reduction_percent: 100.0 * r_max,
        omega_equivalent: w_equiv,
        classes_in_window: {
            let mut v: Vec<String> = in_window.iter().map(|p| p.class.clone()).collect();
            v.dedup();
            v
        },
        values_in_window: in_window.len(),
    };
    bif_omega.push(zb);
    Ok((bif_omega, equivalent))
}

/// For each case, the labels reached from an `IC_GRID` x `IC_GRID` grid of initial states
/// `(x0, v0)` in `[-1, 1]^2` (one ensemble for all cases), with counts, most frequent first.
fn initial_state_check(
    config: &Config,
    cases: &[(f64, usize)],
    worn: &[(f64, NormalisedStiffness)],
) -> Result<Vec<Vec<(String, usize)>>> {
    let d = &config.dynamics;
    let s = d.steps_per_period;
    let stiffness = worn
        .iter()
        .map(|(n, ns)| trajectory::curve_of(ns, *n, d.stiffness, d.harmonics)?.nodes(s))
        .collect::<Result<Vec<_>>>()?;
    let g = IC_GRID;
    let at = |i: usize| -1.0 + 2.0 * i as f64 / (g - 1) as f64;
    let mut trajs = Vec::new();
    for &(load, k) in cases {
        for i in 0..g * g {
            trajs.push(TrajectoryParams {
                load,
                x0: at(i % g),
                v0: at(i / g),
                stiffness_index: k as u32,
                ..d.params()
            });
        }
    }
    let prob = EnsembleProblem {
        model: ModelKind::Study,
        settings: trajectory::recording_settings(s, d.periods, d.transient),
        psi_rad: d.psi_rad,
        tables: stiffness.into_iter().map(PhaseTable::from).collect(),
        trajectories: trajs,
        initial_states: None,
    };
    let sol = CpuBackend::new().solve(&prob, &|_| {})?;
    let labels: Vec<String> = (0..prob.len())
        .into_par_iter()
        .map(|i| classify(&sol, i, &prob).label())
        .collect();
    Ok(labels
        .chunks(g * g)
        .map(|chunk| {
            let mut counts: Vec<(String, usize)> = Vec::new();
            for l in chunk {
                match counts.iter_mut().find(|c| &c.0 == l) {
                    Some(c) => c.1 += 1,
                    None => counts.push((l.clone(), 1)),
                }
            }
            counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
            counts
        })
        .collect())
}

/// Settings of every bifurcation trajectory: `bifurcation_periods` with
/// `bifurcation_transient`, all recorded periods as Poincaré points, no series (the diagrams
/// need the section only), Lyapunov on, f64.
fn bifurcation_settings(options: &ReproduceOptions, s: u32) -> IntegrationSettings {
    let rec = options
        .bifurcation_periods
        .saturating_sub(options.bifurcation_transient);
    IntegrationSettings {
        steps_per_period: s,
        periods: options.bifurcation_periods,
        transient: options.bifurcation_transient,
        poincare_points: rec,
        series_samples_per_period: 0,
        series_periods: 0,
        ..IntegrationSettings::default()
    }
}

/// Colour of a regime in every diagram.
pub fn regime_color(r: Regime) -> (u8, u8, u8) {
    match r {
        Regime::Periodic => (0, 114, 178),
        Regime::QuasiPeriodic => (0, 158, 115),
        Regime::Chaotic => (213, 94, 0),
        Regime::Unresolved => (204, 121, 167),
        Regime::Diverged => (0, 0, 0),
    }
}

/// Points drawn per parameter value in a bifurcation diagram (the last ones recorded).
pub const BIFURCATION_POINTS_DRAWN: usize = 100;

#[allow(clippy::too_many_arguments)]
pub(crate) fn bifurcation(
    out: &Path,
    parameter: &str,
    load: f64,
    idx: &[usize],
    values: &[f64],
    prob: &EnsembleProblem,
    sol: &EnsembleSolution,
    axis_scale: f64,
    x_label: &str,
) -> Result<Bifurcation> {
    let classes: Vec<Classification> = idx.par_iter().map(|&i| classify(sol, i, prob)).collect();
    let mut pts_by: Vec<Vec<(f64, f64)>> = vec![Vec::new(); Regime::ALL.len()];
    let mut points = Vec::new();
    let mut csv = CsvTable::new(&[
        parameter,
        "load",
        "class",
        "period",
        "lyapunov_per_period",
        "zero_one_k",
        "point",
        "poincare_x",
        "poincare_v",
    ]);
    for (j, (&i, c)) in idx.iter().zip(&classes).enumerate() {
        let ri = Regime::ALL.iter().position(|r| *r == c.regime).unwrap_or(0);
        let pts: Vec<[f64; 2]> = if c.regime == Regime::Diverged {
            Vec::new()
        } else {
            sol.poincare_of(i).collect()
        };
        let from = pts.len().saturating_sub(BIFURCATION_POINTS_DRAWN);
        for (k, q) in pts[from..].iter().enumerate() {
            pts_by[ri].push((values[j] * axis_scale, q[0]));
            csv.push(vec![
                Cell::Num(values[j]),
                Cell::Num(load),
                Cell::Text(c.label()),
                c.period
                    .map_or(Cell::Text(String::new()), |p| Cell::Int(p as i64)),
                c.lyapunov_per_period
                    .map_or(Cell::Text(String::new()), Cell::Num),
                c.zero_one_k.map_or(Cell::Text(String::new()), Cell::Num),
                Cell::Int(k as i64),
                Cell::Num(q[0]),
                Cell::Num(q[1]),
            ]);
        }
        points.push(BifurcationPoint {
            value: values[j],
            load,
            class: c.label(),
            regime: c.regime,
            period: c.period,
            lyapunov_per_period: c.lyapunov_per_period,
            zero_one_k: c.zero_one_k,
        });
    }
    let tag = if load >= 0.06 { "heavy" } else { "light" };
    let stem = format!("bifurcation_{parameter}_{tag}");
    csv.write(&out.join(format!("{stem}.csv")))?;
    let counts: Vec<(Regime, usize)> = Regime::ALL
        .iter()
        .map(|r| (*r, classes.iter().filter(|c| c.regime == *r).count()))
        .collect();
    let label_changes = classes
        .windows(2)
        .filter(|w| w[0].label() != w[1].label())
        .count();
    let max_lyapunov_per_period = classes
        .iter()
        .filter_map(|c| c.lyapunov_per_period)
        .fold(None, |m: Option<f64>, l| Some(m.map_or(l, |m| m.max(l))));
    let mut plot = Plot::new(
        &format!(
            "Bifurcation diagram, F_m = {load}: Poincaré x against {}",
            if parameter.starts_with("omega") {
                "w_h (unworn)"
            } else {
                "wear cycles"
            }
        ),
        x_label,
        "Poincaré displacement x (-)",
    );
    for (ri, r) in Regime::ALL.iter().enumerate() {
        let n = counts[ri].1;
        if n == 0 {
            continue;
        }
        plot.series.push(Series {
            label: format!("{r} ({n})"),
            points: std::mem::take(&mut pts_by[ri]),
            style: Style::Points(1),
            color: regime_color(*r),
        });
    }
    let file = format!("{stem}.svg");
    plot.save_svg(&out.join(&file))?;
    Ok(Bifurcation {
        parameter: parameter.into(),
        load,
        points,
        counts,
        label_changes,
        max_lyapunov_per_period,
        plot: file,
    })
}

fn write_tables(out: &Path, s: &ReproduceSummary) -> Result<()> {
    let mut t = CsvTable::new(&["parameter", "driving", "driven"]);
    for r in &s.table1.rows {
        t.push(vec![
            r.parameter.clone().into(),
            r.driving.clone().into(),
            r.driven.clone().into(),
        ]);
    }
    t.push(vec![
        "Contact ratio (ours)".into(),
        Cell::Num(s.table1.contact_ratio),
        "".into(),
    ]);
    t.push(vec![
        "Contact ratio (study)".into(),
        Cell::Num(s.table1.contact_ratio_study),
        "".into(),
    ]);
    t.write(&out.join("table1.csv"))?;
    let mut t = CsvTable::new(&[
        "pressure_angle_rad",
        "study_driving_um",
        "driving_um",
        "study_driven_um",
        "driven_um",
    ]);
    let o = |v: Option<f64>| v.map_or(Cell::Text(String::new()), Cell::Num);
    for r in &s.table2.rows {
        t.push(vec![
            Cell::Num(r.pressure_angle_rad),
            Cell::Num(r.study_driving_um),
            o(r.driving_um),
            Cell::Num(r.study_driven_um),
            o(r.driven_um),
        ]);
    }
    t.write(&out.join("table2.csv"))?;
    let mut t = CsvTable::new(&["cycles", "study_percent", "percent", "difference_points"]);
    for r in &s.table3 {
        t.push_nums(&[r.cycles, r.study_percent, r.percent, r.difference_points]);
    }
    t.write(&out.join("table3.csv"))?;
    let mut t = CsvTable::new(&[
        "case",
        "load",
        "cycles",
        "stiffness_reduction_percent",
        "class",
        "period",
        "lyapunov_per_period",
        "lyapunov_per_tau",
        "zero_one_k",
        "dominant_frequency_ratio",
        "class_at_2s",
        "study",
        "agrees",
    ]);
    for c in &s.cases {
        let k = &c.classification;
        t.push(vec![
            c.name.clone().into(),
            Cell::Num(c.load),
            Cell::Num(c.cycles),
            Cell::Num(c.stiffness_reduction_percent),
            c.class.clone().into(),
            k.period
                .map_or(Cell::Text(String::new()), |p| Cell::Int(p as i64)),
            o(k.lyapunov_per_period),
            o(k.lyapunov_per_tau),
            o(k.zero_one_k),
            o(k.dominant_frequency_ratio),
            c.class_doubled.clone().unwrap_or_default().into(),
            c.study.clone().into(),
            (if c.agrees { "yes" } else { "no" }).into(),
        ]);
    }
    t.write(&out.join("cases.csv"))
}

fn findings(
    t1: &Table1,
    t2: &Table2,
    t3: &[Table3Row],
    cases: &[CaseResult],
    bw: &[Bifurcation],
    bo: &[Bifurcation],
    eq: &EquivalentShift,
) -> Vec<String> {
    let mut f = wear_findings(t1, t2, t3);
    f.extend(case_findings(cases));
    f.extend(bifurcation_findings(t3, bw, bo, eq));
    f
}

/// What the geometry and the wear tables show against the study.
fn wear_findings(t1: &Table1, t2: &Table2, t3: &[Table3Row]) -> Vec<String> {
    let mut f = Vec::new();
    f.push(format!(
        "Geometry agrees: contact ratio {:.3} (study {:.2}), so two or three pairs share the load.",
        t1.contact_ratio, t1.contact_ratio_study
    ));
    let t2max = t2
        .rows
        .iter()
        .flat_map(|r| [r.driving_um, r.driven_um])
        .flatten()
        .fold(0.0, f64::max);
    let ratio = if t2max > 0.0 {
        70.1 / t2max
    } else {
        f64::INFINITY
    };
    let calibrated = t3
        .iter()
        .find(|r| r.cycles == 1e7)
        .is_some_and(|r| r.difference_points.abs() < 0.05);
    let ratios: Vec<f64> = t2
        .rows
        .iter()
        .flat_map(|r| {
            [
                r.driving_um.map(|v| r.study_driving_um / v),
                r.driven_um.map(|v| r.study_driven_um / v),
            ]
        })
        .flatten()
        .filter(|v| v.is_finite())
        .collect();
    let (rlo, rhi) = ratios
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
    // The angle of the largest study/ours factor.
    let rhi_at = t2
        .rows
        .iter()
        .find(|r| {
            [
                r.driving_um.map(|v| r.study_driving_um / v),
                r.driven_um.map(|v| r.study_driven_um / v),
            ]
            .contains(&Some(rhi))
        })
        .map_or(f64::NAN, |r| r.pressure_angle_rad);
    let pitch = t2.pitch_pressure_angle_rad[0];
    let row_at = |angle: f64| {
        t2.rows.iter().min_by(|a, b| {
            (a.pressure_angle_rad - angle)
                .abs()
                .total_cmp(&(b.pressure_angle_rad - angle).abs())
        })
    };
    let study_min = t2
        .rows
        .iter()
        .min_by(|a, b| a.study_driving_um.total_cmp(&b.study_driving_um));
    let pitch_rows = match (row_at(pitch), study_min) {
        (Some(p), Some(m)) => format!(
            " The study puts its minimum, {:.1} / {:.1} µm (driving / driven), at {:.2} rad and \
             calls that the pitch point; this pair's pitch point is at {pitch:.3} rad, where the \
             nearest row ({:.2} rad) lists {:.1} / {:.1} µm.",
            m.study_driving_um,
            m.study_driven_um,
            m.pressure_angle_rad,
            p.pressure_angle_rad,
            p.study_driving_um,
            p.study_driven_um
        ),
        _ => String::new(),
    };
    let study_max = t2
        .rows
        .iter()
        .flat_map(|r| [r.study_driving_um, r.study_driven_um])
        .fold(0.0, f64::max);
    f.push(format!(
        "Table 2 (wear depth after 1e6 cycles) matches the study in its largest depth, not in \
         shape: ours reaches {t2max:.1} µm at the tabulated angles (largest anywhere: driving \
         {:.1}, driven {:.1} µm) against the study's largest, {study_max:.1} µm; at the \
         tabulated angles the study's depths are {rlo:.1} to {rhi:.1} times ours, the largest \
         factor at {rhi_at:.2} rad. Our wear is exactly zero at the pitch point \
         ({pitch:.3} rad, pure rolling) and grows toward both ends of each flank, fastest \
         toward the root of the flank (low pressure angle on the driving gear); the study's \
         profile is nearly symmetric about its minimum.{pitch_rows}{}",
        t2.max_depth_um[0],
        t2.max_depth_um[1],
        if ratio > 3.0 && calibrated {
            " With the wear coefficient calibrated to the study's own Table 3, its Table 2 \
             depths are not reproduced: the two tables are not consistent with one coefficient."
        } else {
            ""
        }
    ));
    let worst3 = t3
        .iter()
        .filter(|r| r.study_percent > 0.0)
        .map(|r| (r.difference_points / r.study_percent).abs())
        .fold(0.0, f64::max);
    f.push(format!(
        "Table 3: {} (largest relative difference {:.0} %){}.",
        t3.iter()
            .filter(|r| r.cycles > 0.0)
            .map(|r| format!("{:.3} % at {} cycles (study {:.2} %)", r.percent, cycles_name(r.cycles), r.study_percent))
            .collect::<Vec<_>>()
            .join(", "),
        100.0 * worst3,
        if calibrated {
            "; 1e7 cycles is the calibration target, 2e6 and 6e6 are predictions"
        } else {
            "; the configured wear coefficient is not calibrated to the study's 1.26 % at 1e7 cycles"
        }
    ));
    f
}

/// What the eight cases show against the study.
fn case_findings(cases: &[CaseResult]) -> Vec<String> {
    let mut f = Vec::new();
    let light: Vec<&CaseResult> = cases.iter().filter(|c| c.load < 0.06).collect();
    let heavy: Vec<&CaseResult> = cases.iter().filter(|c| c.load >= 0.06).collect();
    let seq = |v: &[&CaseResult]| {
        v.iter()
            .map(|c| c.class.clone())
            .collect::<Vec<_>>()
            .join(" -> ")
    };
    let heavy_ok = heavy.iter().all(|c| c.agrees);
    f.push(format!(
        "Heavy load (F_m = 0.08): {} over N = 0, 2e6, 6e6, 1e7 — {} the study's 'predominantly \
         periodic regardless of wear'.",
        seq(&heavy),
        if heavy_ok {
            "agrees with"
        } else {
            "does not fully agree with"
        }
    ));
    f.push(format!(
        "Light load (F_m = 0.04): {} over N = 0, 2e6, 6e6, 1e7; the study reports quasi-periodic \
         -> chaotic -> near-periodic -> chaotic. {}.",
        seq(&light),
        light_agreement(&light)
    ));
    for c in &light {
        if !c.agrees {
            f.push(format!(
                "{}: we find {} (lambda = {} per period, 0-1 K = {}, {}), the study says {}.",
                c.name,
                c.class,
                opt(c.classification.lyapunov_per_period, 4),
                opt(c.classification.zero_one_k, 3),
                match (&c.class_doubled, c.unchanged_at_2s) {
                    (Some(d), Some(true)) => format!("unchanged at 2S: {d}"),
                    (Some(d), Some(false)) => format!("at 2S: {d}"),
                    _ => "no 2S check".into(),
                },
                c.study
            ));
        }
    }
    let multi: Vec<String> = cases
        .iter()
        .filter(|c| c.attractors_from_initial_states.len() > 1)
        .map(|c| {
            format!(
                "{} ({})",
                c.name,
                c.attractors_from_initial_states
                    .iter()
                    .map(|(l, n)| format!("{l} x{n}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    f.push(if multi.is_empty() {
        format!(
            "Every case reaches the same attractor from all {} initial states of a grid over \
             x0, v0 in [-1, 1]: no coexisting attractors were found.",
            IC_GRID * IC_GRID
        )
    } else {
        format!(
            "Coexisting attractors (grid of {} initial states, x0, v0 in [-1, 1]): {}. The \
             cases above start from the configured state; the regime of a worn pair then also \
             depends on where it starts.",
            IC_GRID * IC_GRID,
            multi.join("; ")
        )
    });
    let repr_changed: Vec<String> = cases
        .iter()
        .filter(|c| c.class_other_stiffness != c.class)
        .map(|c| format!("{} ({} -> {})", c.name, c.class, c.class_other_stiffness))
        .collect();
    f.push(if repr_changed.is_empty() {
        "The other stiffness representation (exact curve vs truncated Fourier series) gives the \
         same label in all eight cases."
            .to_string()
    } else {
        format!(
            "The stiffness representation matters in: {} (exact curve vs truncated Fourier series).",
            repr_changed.join(", ")
        )
    });
    let changed_2s: Vec<String> = cases
        .iter()
        .filter(|c| c.unchanged_at_2s == Some(false))
        .map(|c| {
            format!(
                "{} ({} -> {})",
                c.name,
                c.class,
                c.class_doubled.clone().unwrap_or_default()
            )
        })
        .collect();
    if cases.iter().any(|c| c.unchanged_at_2s.is_some()) {
        f.push(if changed_2s.is_empty() {
            "Doubling the RK4 steps per period (S -> 2S) changes no class or period.".to_string()
        } else {
            format!("Step-size sensitive (S -> 2S): {}.", changed_2s.join(", "))
        });
    }
    f
}

/// What the bifurcation diagrams show.
fn bifurcation_findings(
    t3: &[Table3Row],
    bw: &[Bifurcation],
    bo: &[Bifurcation],
    eq: &EquivalentShift,
) -> Vec<String> {
    let mut f = Vec::new();
    let red = t3.last().map_or(0.0, |r| r.percent);
    for b in bw {
        let chaotic = b
            .counts
            .iter()
            .find(|c| c.0 == Regime::Chaotic)
            .map_or(0, |c| c.1);
        let labels: Vec<String> = {
            let mut v: Vec<String> = b.points.iter().map(|p| p.class.clone()).collect();
            v.dedup();
            v
        };
        let top = b
            .points
            .iter()
            .filter(|p| p.lyapunov_per_period.is_some())
            .max_by(|x, y| {
                x.lyapunov_per_period
                    .unwrap_or(f64::NEG_INFINITY)
                    .total_cmp(&y.lyapunov_per_period.unwrap_or(f64::NEG_INFINITY))
            });
        f.push(format!(
            "Wear sweep, F_m = {}: {} values from 0 to 1e7 cycles (the stiffness mean falls by \
             {:.2} % in all): {} along the sweep, {} label changes, {} chaotic; the largest \
             exponent is {} per period{}.",
            b.load,
            b.points.len(),
            red,
            labels.join(" -> "),
            b.label_changes,
            chaotic,
            opt(b.max_lyapunov_per_period, 4),
            top.map_or(String::new(), |p| format!(
                " at N = {:.3e} cycles (closest to a bifurcation; unworn {})",
                p.value,
                opt(b.points.first().and_then(|q| q.lyapunov_per_period), 4)
            ))
        ));
    }
    f.push(format!(
        "Why wear changes so little here: reducing the stiffness mean by r is, after rescaling \
         time, the unworn pair at w_h / sqrt(1 - r). The largest reduction ({:.3} %) moves w_h = 1 \
         only to {:.5}; across that window the zoomed light-load sweep finds {} ({} sweep values \
         inside it). Wear of this size can change the regime only where the system already sits \
         at a bifurcation, and then an equally small change of load, damping or speed would do \
         the same.",
        eq.max_reduction_percent,
        eq.omega_equivalent,
        if eq.classes_in_window.is_empty() {
            "no sweep value".to_string()
        } else {
            eq.classes_in_window.join(", ")
        },
        eq.values_in_window
    ));
    for b in bo {
        let chaotic = b
            .counts
            .iter()
            .find(|c| c.0 == Regime::Chaotic)
            .map_or(0, |c| c.1);
        let (lo, hi) = (
            b.points.first().map_or(0.0, |p| p.value),
            b.points.last().map_or(0.0, |p| p.value),
        );
        f.push(format!(
            "Frequency sweep (unworn), F_m = {}, w_h {lo}-{hi}: {} of {} values chaotic, {} label \
             changes; largest exponent {} per period.",
            b.load,
            chaotic,
            b.points.len(),
            b.label_changes,
            opt(b.max_lyapunov_per_period, 4)
        ));
    }
    f
}

/// The report's opening paragraph: where we agree with the study's narrative, where not, why.
fn verdict(s: &ReproduceSummary) -> String {
    let light: Vec<&CaseResult> = s.cases.iter().filter(|c| c.load < 0.06).collect();
    let heavy: Vec<&CaseResult> = s.cases.iter().filter(|c| c.load >= 0.06).collect();
    let heavy_ok = heavy.iter().all(|c| c.agrees);
    let light_ok = light.iter().filter(|c| c.agrees).count();
    let light_labels: Vec<String> = light.iter().map(|c| c.class.clone()).collect();
    let lams: Vec<String> = light
        .iter()
        .map(|c| opt(c.classification.lyapunov_per_period, 3))
        .collect();
    let robust = light
        .iter()
        .all(|c| c.unchanged_at_2s != Some(false) && c.class_other_stiffness == c.class);
    let chaos_nearby = s
        .bifurcation_omega
        .iter()
        .filter(|b| b.load < 0.06)
        .flat_map(|b| &b.points)
        .filter(|p| p.regime == Regime::Chaotic)
        .map(|p| p.value)
        .filter(|w| *w > 1.0)
        .fold(f64::INFINITY, f64::min);
    let eq = &s.equivalent_frequency_shift;
    let wear_chaos = s
        .bifurcation_wear
        .iter()
        .filter(|b| b.load < 0.06)
        .flat_map(|b| &b.points)
        .any(|p| p.regime == Regime::Chaotic);
    let mut v = format!(
        "**Heavy load: {}.** {} at every wear state, as the study says. ",
        if heavy_ok { "agrees" } else { "partly agrees" },
        heavy
            .iter()
            .map(|c| c.class.clone())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = write!(
        v,
        "**Light load: {}** ({}). The study reports quasi-periodic, chaotic, \
         near-periodic, chaotic at N = 0, 2e6, 6e6, 1e7 cycles; we find {} with largest \
         Lyapunov exponents {} per period{}. ",
        if light_ok == 4 {
            "agrees"
        } else {
            "does not agree"
        },
        light_agreement(&light),
        light_labels.join(", "),
        lams.join(", "),
        if robust {
            ", the same at 2S steps per period and with the exact stiffness curve instead of \
             its Fourier series"
        } else {
            ""
        }
    );
    if let Some(b) = coexisting(&light) {
        let _ = write!(v, "{b} ");
    }
    let _ = write!(
        v,
        "Why: wear changes the mesh stiffness by only {:.2} % at 1e7 cycles, which is the \
         unworn system moved from w_h = 1 to {:.4}; ",
        eq.max_reduction_percent, eq.omega_equivalent
    );
    if chaos_nearby.is_finite() {
        let _ = write!(
            v,
            "this model does turn chaotic at light load, first at w_h = {:.4} in the zoomed \
             sweep, {}. ",
            chaos_nearby,
            if chaos_nearby > eq.omega_equivalent {
                "but the wear of the study does not move it that far"
            } else if wear_chaos {
                "within that shift, and the wear sweep finds chaos too"
            } else {
                "within that shift, yet the worn pair itself (load and damping rescale too, and \
                 the curve changes shape) stays regular in the wear sweep"
            }
        );
    } else {
        let _ = write!(v, "no chaos was found near w_h = 1 at light load. ");
    }
    let _ = write!(
        v,
        "Chaos from a ~1 % stiffness change needs a system already at a bifurcation; the study's \
         alternating sequence (chaos, then near-periodic, then chaos again) would need exactly \
         such tuning twice. The study's own description of the unworn light-load case \
         (discrete Poincaré points, a dominant line at 0.2 w_h) is that of a period-5 orbit \
         rather than a quasi-periodic one."
    );
    v
}

/// How many light-load cases disagree and why the agreeing ones count: `3 of 4 cases
/// disagree; light_N6e6 agrees: the study's near-periodic, our periodic-8`.
fn light_agreement(light: &[&CaseResult]) -> String {
    let n = light.len();
    let bad = light.iter().filter(|c| !c.agrees).count();
    let good: Vec<String> = light
        .iter()
        .filter(|c| c.agrees)
        .map(|c| {
            let study = c.study.split(" (").next().unwrap_or(&c.study);
            if study == "near-periodic" && c.class.starts_with("periodic") {
                format!(
                    "{} counts as agreeing only because a periodic orbit (our {}) is read as the \
                     study's near-periodic",
                    c.name, c.class
                )
            } else {
                format!("{} agrees: the study's {study}, our {}", c.name, c.class)
            }
        })
        .collect();
    if good.is_empty() {
        format!("all {n} cases disagree")
    } else if bad == 0 {
        format!("all {n} cases agree")
    } else {
        format!("{bad} of {n} cases disagree; {}", good.join("; "))
    }
}

/// The attractors that coexist with the one each case reaches, with their share of the grid
/// of initial states: `A coexisting periodic-6 attractor is reached from 13-16 of the 36
/// initial states (36-44 %) ...`; `None` when every case has one attractor.
fn coexisting(cases: &[&CaseResult]) -> Option<String> {
    let total = IC_GRID * IC_GRID;
    let mut other: Vec<(String, Vec<usize>)> = Vec::new();
    for c in cases {
        for (label, k) in &c.attractors_from_initial_states {
            if *label == c.class {
                continue;
            }
            match other.iter_mut().find(|o| &o.0 == label) {
                Some(o) => o.1.push(*k),
                None => other.push((label.clone(), vec![*k])),
            }
        }
    }
    if other.is_empty() {
        return None;
    }
    let parts: Vec<String> = other
        .iter()
        .map(|(label, ks)| {
            let (lo, hi) = (
                ks.iter().copied().min().unwrap_or(0),
                ks.iter().copied().max().unwrap_or(0),
            );
            let pct = |k: usize| 100.0 * k as f64 / total as f64;
            let range = |a: String, b: String| if a == b { a } else { format!("{a}-{b}") };
            format!(
                "a coexisting {label} attractor is reached from {} of the {total} initial \
                 states (x0, v0 in [-1, 1]; {} %) {}",
                range(lo.to_string(), hi.to_string()),
                range(format!("{:.0}", pct(lo)), format!("{:.0}", pct(hi))),
                if ks.len() == cases.len() {
                    format!("at all {} wear states", cases.len())
                } else {
                    format!("in {} of the {} cases", ks.len(), cases.len())
                }
            )
        })
        .collect();
    let s = parts.join("; ");
    Some(format!(
        "Beside the orbits found from the configured initial state, {s}: the light-load pair \
         is bistable, and which orbit a run shows depends on where it starts."
    ))
}

fn report_markdown(config: &Config, s: &ReproduceSummary) -> String {
    let d = &config.dynamics;
    let mut m = String::new();
    let _ = writeln!(m, "# gearwear reproduce: dynamic analysis of a high-contact-ratio spur gear pair with surface wear\n");
    let _ = writeln!(
        m,
        "gearwear {} · wall time {:.1} s · ensembles on {} · f64\n",
        s.version, s.wall_time_s, s.backend
    );
    let _ = writeln!(m, "Model (physics.md §5): `x'' + 2 xi x' + kbar(tau) f(x) = F_m + f_h w_h^2 cos(w_h tau + psi)`, \
        xi = {}, f_h = {}, w_h = {}, b = {}, psi = {} rad, x(0) = {}, x'(0) = {}; RK4 with S = {} steps per mesh period, \
        {} periods of which {} transient; stiffness: {:?} with {} harmonics, normalised by the unworn mean.\n",
        d.damping, d.fh, d.omega, d.backlash, d.psi_rad, d.x0, d.v0, d.steps_per_period, d.periods, d.transient, d.stiffness, d.harmonics);
    let _ = writeln!(m, "## Verdict\n");
    let _ = writeln!(m, "{}\n", verdict(s));
    let _ = writeln!(m, "## Findings\n");
    for f in &s.findings {
        let _ = writeln!(m, "- {f}");
    }
    let _ = writeln!(m, "\n## Table 1: the gear pair\n");
    let _ = writeln!(
        m,
        "| Parameter | Driving gear | Driven gear |\n|---|---|---|"
    );
    for r in &s.table1.rows {
        let _ = writeln!(m, "| {} | {} | {} |", r.parameter, r.driving, r.driven);
    }
    let _ = writeln!(
        m,
        "\nContact ratio: **{:.3}** (study: {:.2}). Working pressure angle {:.3} deg, centre distance {:.3} mm.\n",
        s.table1.contact_ratio,
        s.table1.contact_ratio_study,
        s.table1.working_pressure_angle_deg,
        s.table1.center_distance_mm
    );
    let t2 = &s.table2;
    let _ = writeln!(m, "## Table 2: wear depth after {:.0e} cycles\n", t2.cycles);
    let _ = writeln!(m, "Wear coefficient {:.3e} m²/N (calibrated to Table 3). Active profile: driving gear {:.3}–{:.3} rad, driven gear {:.3}–{:.3} rad; pitch point at {:.3} / {:.3} rad (no sliding, no wear). \"–\": outside the active profile.\n",
        t2.wear_coefficient_m2_per_n, t2.driving_active_range_rad[0], t2.driving_active_range_rad[1], t2.driven_active_range_rad[0], t2.driven_active_range_rad[1], t2.pitch_pressure_angle_rad[0], t2.pitch_pressure_angle_rad[1]);
    let _ = writeln!(m, "| Pressure angle (rad) | Study driving (µm) | Ours driving (µm) | Study driven (µm) | Ours driven (µm) |\n|---|---|---|---|---|");
    for r in &t2.rows {
        let _ = writeln!(
            m,
            "| {:.2} | {:.1} | {} | {:.1} | {} |",
            r.pressure_angle_rad,
            r.study_driving_um,
            opt(r.driving_um, 4),
            r.study_driven_um,
            opt(r.driven_um, 4)
        );
    }
    let _ = writeln!(m, "\n## Table 3: reduction of the mean mesh stiffness\n");
    let _ = writeln!(
        m,
        "| Cycles | Study (%) | Ours (%) | Difference (points) |\n|---|---|---|---|"
    );
    for r in &s.table3 {
        let _ = writeln!(
            m,
            "| {:.0e} | {:.2} | {:.3} | {:+.3} |",
            r.cycles, r.study_percent, r.percent, r.difference_points
        );
    }
    let _ = writeln!(m, "\n## The eight dynamic cases\n");
    let _ = writeln!(m, "| Case | F_m | N | Stiffness reduction (%) | Class | λ per period | λ per τ | 0-1 K | Dominant f / w_h | Floquet moduli | Class at 2S | Other stiffness | From {} initial states | Study | Agrees |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|", IC_GRID * IC_GRID);
    for c in &s.cases {
        let k = &c.classification;
        let _ = writeln!(
            m,
            "| [{}](cases/{}/) | {} | {} | {:.3} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.name,
            c.name,
            c.load,
            cycles_name(c.cycles),
            c.stiffness_reduction_percent,
            c.class,
            opt(k.lyapunov_per_period, 4),
            opt(k.lyapunov_per_tau, 5),
            opt(k.zero_one_k, 3),
            opt(k.dominant_frequency_ratio, 4),
            c.floquet_moduli.as_ref().map_or("–".into(), |f| {
                f.iter()
                    .map(|m| format!("{m:.4}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }),
            c.class_doubled.clone().unwrap_or_else(|| "–".into()),
            c.class_other_stiffness,
            c.attractors_from_initial_states
                .iter()
                .map(|(l, n)| format!("{l} x{n}"))
                .collect::<Vec<_>>()
                .join(", "),
            c.study,
            if c.agrees { "yes" } else { "**no**" }
        );
    }
    let _ = writeln!(m, "\nEvidence per case (the classifier's one line):\n");
    for c in &s.cases {
        let _ = writeln!(m, "- **{}**: {}", c.name, c.classification.reason);
    }
    let _ = writeln!(m, "\nEach case directory holds `time_history.svg`, `phase_portrait.svg`, `poincare_map.svg`, `spectrum.svg`, their CSV files and `summary.json`.\n");
    let _ = writeln!(m, "## Bifurcation diagrams\n");
    for b in s.bifurcation_wear.iter().chain(&s.bifurcation_omega) {
        let counts: Vec<String> = b
            .counts
            .iter()
            .filter(|c| c.1 > 0)
            .map(|c| format!("{} {}", c.1, c.0))
            .collect();
        let _ = writeln!(
            m,
            "- [{}]({}): F_m = {}, {} values of {}; {}; {} label changes; largest λ {} per period.",
            b.plot,
            b.plot,
            b.load,
            b.points.len(),
            b.parameter,
            counts.join(", "),
            b.label_changes,
            opt(b.max_lyapunov_per_period, 4)
        );
    }
    let _ = writeln!(m, "\nWear diagrams use the physics' wear-severity table (interpolation error at most {:.2e} in kbar). \
        Every trajectory starts from the same initial state; where attractors coexist, a diagram shows the one reached from it.\n", s.wear_table_max_error);
    m.push_str(&crate::study::beyond::beyond_markdown(&s.beyond_the_study));
    m.push_str(&crate::study::pairwise_study::markdown(
        &s.pairwise_dynamics,
    ));
    m.push_str(&crate::study::mdof_study::markdown(&s.mdof_dynamics));
    m.push_str(&crate::study::dynamic_wear_study::markdown(&s.dynamic_wear));
    m.push_str(&crate::study::duty_cycle_study::markdown(&s.duty_cycle));
    m.push_str(&crate::study::lubricated_study::markdown(&s.lubricated));
    let _ = writeln!(m, "## How the classes are decided\n");
    let _ = writeln!(m, "A trajectory is **periodic(n)** when its Poincaré section repeats with period n (relative tolerance 1e-6) and its largest Lyapunov exponent is not positive; \
        **quasi-periodic** when no period ≤ 64 is found, the exponent is zero within ±max(0.005, 5/N) per period and the 0-1 test gives K ≤ 0.5; \
        **chaotic** when the exponent is positive beyond that band and K > 0.5; otherwise **unresolved** (the evidence disagrees or the run is too short). \
        The 0-1 test (Gottwald & Melbourne) runs on the Poincaré x sequence with band means removed. See `src/analysis/classify.rs`.");
    m
}
