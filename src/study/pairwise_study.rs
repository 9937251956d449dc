//! `reproduce`, beyond the study: the study's eight dynamic cases and its wear bifurcation rerun
//! with the pair-wise contact model (issue 8 §6), where wear is a profile deviation of each
//! tooth pair (the contact points recede, pairs share the load unequally, the mesh gains a
//! static transmission error) instead of only a loss of mean stiffness.
//!
//! Both wear calibrations of the STE section ([`crate::study::beyond`]) are used: the study's
//! stiffness calibration (1.26 % at 10^7 cycles, which implies wear depths of a large part of a
//! tooth) and the depth calibration (the magnitude of the study's Table 2). Each case is run with
//! both models at the same wear state, so the difference is the model, not the wear.

use super::bifurcation::{bifurcation, Bifurcation};
use crate::backend::Backend;
use crate::config::Config;
use crate::contact::PairPhase;
use crate::dynamics::{EnsembleProblem, ModelKind, PhaseTable, TrajectoryParams};
use crate::error::Result;
use crate::simulation::SimulationSpec;
use crate::wear::{severity, tooth_wear, STUDY_TABLE3};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

use super::STUDY_LOADS as LOADS;

/// One case with both models at one wear state.
#[derive(Debug, Clone, Serialize)]
pub struct PairwiseCase {
    /// Calibration of the wear coefficient (`stiffness` or `depth`).
    pub calibration: String,
    /// Mean load `F_m`.
    pub load: f64,
    /// Wear cycles.
    pub cycles: f64,
    /// Largest wear depth of either flank, um.
    pub max_wear_depth_um: f64,
    /// Reduction of the mean mesh stiffness, %.
    pub stiffness_reduction_percent: f64,
    /// Class with the pair-wise model.
    pub pairwise_class: String,
    /// Largest Lyapunov exponent per period with the pair-wise model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pairwise_lyapunov_per_period: Option<f64>,
    /// Class with the study's stiffness-only model at the same wear state.
    pub study_class: String,
    /// Largest Lyapunov exponent per period with the study model.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub study_lyapunov_per_period: Option<f64>,
    /// Peak-to-peak Poincaré displacement of the pair-wise orbit minus the study model's
    /// (how much wider the pair-wise response is, in units of `l`).
    pub poincare_spread_difference: f64,
}

/// The section's numbers (`summary.json` key `pairwise_dynamics`).
#[derive(Debug, Clone, Serialize)]
pub struct PairwiseDynamics {
    /// `(name, wear coefficient m^2/N)` of each calibration used.
    pub calibrations: Vec<(String, f64)>,
    /// The cases: both loads, the four wear states, both calibrations.
    pub cases: Vec<PairwiseCase>,
    /// Wear bifurcation with the pair-wise model (depth calibration), both loads.
    pub bifurcation_wear: Vec<Bifurcation>,
    /// Wear states left out (a wear state that wears a tooth through has no contact data).
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// Plain statements of what changes against the stiffness-only model.
    pub statements: Vec<String>,
}

/// Peak-to-peak of the Poincaré `x` values.
fn spread(points: &[[f64; 2]]) -> f64 {
    let (lo, hi) = points
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), p| {
            (lo.min(p[0]), hi.max(p[0]))
        });
    if points.is_empty() {
        0.0
    } else {
        hi - lo
    }
}

/// One calibration's config.
fn with_kw(config: &Config, k_w: f64) -> Config {
    Config {
        wear: crate::config::WearConfig {
            wear_coefficient_m2_per_n: k_w,
            ..config.wear.clone()
        },
        ..config.clone()
    }
}

/// One wear state of one calibration, shared by both loads and both models.
pub(crate) struct WearPoint {
    pub(crate) cycles: f64,
    /// Worn profiles (`None` unworn).
    pub(crate) wear: Option<[crate::stiffness::ToothWear; 2]>,
    /// The worn normalised stiffness (the study model's input).
    pub(crate) stiffness: crate::stiffness::NormalisedStiffness,
}

/// The study's four wear states (0, 2e6, 6e6, 1e7 cycles) of `config`, on one wear history.
pub(crate) fn wear_points(config: &Config) -> Result<Vec<WearPoint>> {
    let cycles: Vec<f64> = STUDY_TABLE3.iter().map(|c| c.0).collect();
    let max = cycles.iter().copied().fold(0.0, f64::max);
    let hist = crate::wear::run_history(config, max, config.wear.steps, &cycles)?;
    let pair = crate::gear::GearPair::new(config)?;
    Ok(hist
        .snapshots
        .into_iter()
        .map(|s| WearPoint {
            cycles: s.cycles,
            wear: (s.cycles > 0.0).then(|| tooth_wear(&pair, &s.state)),
            stiffness: s.stiffness,
        })
        .collect())
}

/// Both models at one wear state and load.
fn case(config: &Config, calibration: &str, load: f64, w: &WearPoint) -> Result<PairwiseCase> {
    let d = &config.dynamics;
    let settings = crate::dynamics::recording_settings(d.steps_per_period, d.periods, d.transient);
    let params = TrajectoryParams { load, ..d.params() };
    let phase = PairPhase::build(
        config,
        w.wear.as_ref().map(|w| [&w[0], &w[1]]),
        config.stiffness.samples_per_period,
    )?;
    let pw_curve = crate::dynamics::curve::StiffnessCurve::pairwise(
        format!(
            "pair-wise, {calibration} calibration, {:e} cycles",
            w.cycles
        ),
        phase,
        None,
    )?;
    let depth_um = w
        .wear
        .as_ref()
        .map_or(0.0, |w| 1e6 * w[0].max_depth_m().max(w[1].max_depth_m()));
    let study_curve =
        crate::dynamics::curve::curve_of(&w.stiffness, w.cycles, d.stiffness, d.harmonics)?;
    let run = |stiffness| {
        crate::simulation::simulate(
            &SimulationSpec {
                params,
                psi_rad: d.psi_rad,
                settings: settings.clone(),
                stiffness,
            },
            false,
        )
    };
    let pw = run(pw_curve)?;
    let st = run(study_curve)?;
    let (pc, sc) = (&pw.analysis.classification, &st.analysis.classification);
    Ok(PairwiseCase {
        calibration: calibration.into(),
        load,
        cycles: w.cycles,
        max_wear_depth_um: depth_um,
        stiffness_reduction_percent: if w.cycles > 0.0 {
            w.stiffness.reduction_percent
        } else {
            0.0
        },
        pairwise_class: pc.label(),
        pairwise_lyapunov_per_period: pc.lyapunov_per_period,
        study_class: sc.label(),
        study_lyapunov_per_period: sc.lyapunov_per_period,
        poincare_spread_difference: spread(&pw.analysis.poincare) - spread(&st.analysis.poincare),
    })
}

/// Phase tables by wear cycles, and notes on the states left out.
type WearTables = (Vec<(f64, PhaseTable)>, Vec<String>);

/// The pair-wise phase tables along one wear history at `cycles` (sorted), for `S` steps; a
/// state whose contact data cannot be built (a tooth worn through) is left out with a note.
fn wear_tables(config: &Config, cycles: &[f64], steps: u32) -> Result<WearTables> {
    let k_w = config.wear.wear_coefficient_m2_per_n;
    let severities: Vec<f64> = cycles.iter().map(|&n| severity(k_w, n)).collect();
    let profiles = crate::wear::depth::profiles_along(config, &severities)?;
    let states: Vec<(f64, _)> = cycles.iter().copied().zip(profiles).collect();
    let m = config.stiffness.samples_per_period;
    let built: Vec<(f64, Result<PhaseTable>)> = states
        .par_iter()
        .map(|(n, w)| {
            let t = PairPhase::build(config, w.as_ref().map(|w| [&w[0], &w[1]]), m)
                .and_then(|p| crate::dynamics::curve::StiffnessCurve::pairwise("", p, None))
                .and_then(|c| c.table(steps));
            (*n, t)
        })
        .collect();
    let mut ok = Vec::new();
    let mut notes = Vec::new();
    for (n, t) in built {
        match t {
            Ok(t) => ok.push((n, t)),
            Err(e) => notes.push(format!("{n:e} cycles left out: {e}")),
        }
    }
    Ok((ok, notes))
}

/// The section: the cases for each calibration, the pair-wise wear bifurcation (depth
/// calibration, `wear_values` states over `[0, 10^7]` cycles, `settings` as the study
/// diagrams), files into `out`.
pub fn pairwise_dynamics(
    config: &Config,
    calibrations: &[(String, f64)],
    wear_values: usize,
    settings: &crate::dynamics::IntegrationSettings,
    backend: &dyn Backend,
    out: &Path,
) -> Result<PairwiseDynamics> {
    let configs: Vec<(&str, Config)> = calibrations
        .iter()
        .map(|(name, k_w)| (name.as_str(), with_kw(config, *k_w)))
        .collect();
    let points: Vec<Vec<WearPoint>> = configs
        .par_iter()
        .map(|(_, c)| wear_points(c))
        .collect::<Result<_>>()?;
    let specs: Vec<(usize, f64, usize)> = (0..configs.len())
        .flat_map(|ci| {
            let n = points[ci].len();
            LOADS
                .iter()
                .flat_map(move |&l| (0..n).map(move |k| (ci, l, k)))
        })
        .collect();
    let results: Vec<(String, Result<PairwiseCase>)> = specs
        .par_iter()
        .map(|&(ci, load, k)| {
            let (name, c) = &configs[ci];
            let w = &points[ci][k];
            (
                format!("{name} calibration, F_m = {load}, {:e} cycles", w.cycles),
                case(c, name, load, w),
            )
        })
        .collect();
    let mut cases = Vec::new();
    let mut notes = Vec::new();
    for (what, r) in results {
        match r {
            Ok(c) => cases.push(c),
            Err(e) => notes.push(format!("{what} left out: {e}")),
        }
    }

    // Wear bifurcation with the pair-wise model, depth calibration (the last one given).
    let mut bifurcation_wear = Vec::new();
    if let Some((name, k_w)) = calibrations.last() {
        let c = with_kw(config, *k_w);
        let nw = wear_values.max(2);
        let max_cycles = STUDY_TABLE3[STUDY_TABLE3.len() - 1].0;
        let cycles: Vec<f64> = (0..nw)
            .map(|j| max_cycles * j as f64 / (nw - 1) as f64)
            .collect();
        let (tables, mut n2) = wear_tables(&c, &cycles, settings.steps_per_period)?;
        notes.append(&mut n2);
        let values: Vec<f64> = tables.iter().map(|t| t.0).collect();
        let base = c.dynamics.params();
        let trajectories = LOADS
            .iter()
            .flat_map(|&load| {
                (0..tables.len()).map(move |j| TrajectoryParams {
                    load,
                    stiffness_index: j as u32,
                    ..base
                })
            })
            .collect();
        let prob = EnsembleProblem {
            model: ModelKind::Pairwise,
            settings: settings.clone(),
            psi_rad: c.dynamics.psi_rad,
            tables: tables.into_iter().map(|t| t.1).collect(),
            trajectories,
            initial_states: None,
        };
        if !prob.tables.is_empty() {
            let sol = backend.solve(&prob, &|_| {})?;
            let k = values.len();
            for (li, &load) in LOADS.iter().enumerate() {
                let idx: Vec<usize> = (li * k..(li + 1) * k).collect();
                let mut b = bifurcation(
                    out,
                    &format!("wear_cycles_pairwise_{name}"),
                    load,
                    &idx,
                    &values,
                    &prob,
                    &sol,
                    1e-6,
                    "wear cycles N (1e6)",
                )?;
                b.parameter = "wear_cycles".into();
                bifurcation_wear.push(b);
            }
        }
    }
    let statements = statements(&cases, &bifurcation_wear);
    Ok(PairwiseDynamics {
        calibrations: calibrations.to_vec(),
        cases,
        bifurcation_wear,
        notes,
        statements,
    })
}

/// What changes against the stiffness-only model, in words, from the numbers.
fn statements(cases: &[PairwiseCase], bif: &[Bifurcation]) -> Vec<String> {
    let mut s = Vec::new();
    let unworn: Vec<&PairwiseCase> = cases.iter().filter(|c| c.cycles == 0.0).collect();
    let same_unworn = unworn
        .iter()
        .filter(|c| c.pairwise_class == c.study_class)
        .count();
    s.push(format!(
        "Unworn, the two models are the same physics up to the stiffness representation (the \
         pair-wise model uses the exact per-pair curves): {same_unworn} of {} unworn cases have \
         the same class.",
        unworn.len()
    ));
    let worn: Vec<&PairwiseCase> = cases.iter().filter(|c| c.cycles > 0.0).collect();
    let changed = worn
        .iter()
        .filter(|c| c.pairwise_class != c.study_class)
        .count();
    s.push(format!(
        "Worn, the class differs between the models in {changed} of {} cases: in the \
         stiffness-only model wear is a loss of mean stiffness of at most {:.2} %, in the \
         pair-wise model the same wear is a profile deviation of up to {:.0} µm on each pair \
         (the reference length is the backlash), which unloads the worn pairs, concentrates \
         the load on the pairs near the pitch point and adds a transmission-error excitation \
         at the mesh frequency and its harmonics.",
        worn.len(),
        worn.iter()
            .map(|c| c.stiffness_reduction_percent)
            .fold(0.0, f64::max),
        worn.iter().map(|c| c.max_wear_depth_um).fold(0.0, f64::max),
    ));
    for b in bif {
        let non_periodic: usize = b
            .counts
            .iter()
            .filter(|(r, _)| *r != crate::analysis::Regime::Periodic)
            .map(|(_, n)| n)
            .sum();
        s.push(format!(
            "Pair-wise wear bifurcation at F_m = {}: {} of {} wear states non-periodic, {} \
             changes of class along the wear axis.",
            b.load,
            non_periodic,
            b.points.len(),
            b.label_changes
        ));
    }
    s
}

/// The markdown of the section.
pub fn markdown(p: &PairwiseDynamics) -> String {
    let mut m = String::from(
        "\n## Beyond the study: the dynamics with wear as geometry (pair-wise contact model)\n\n\
         Every case rerun with the pair-wise model (`--model pairwise`): each tooth pair with its \
         own stiffness and profile deviation (wear of both flanks at its contact point), the \
         unworn back flank on the other side of the backlash. Beside it, the study's \
         stiffness-only model at the same wear state.\n\n\
         | calibration | F_m | cycles | max depth (µm) | stiffness loss (%) | pair-wise | study model | Δ spread of Poincaré x |\n\
         |---|---|---|---|---|---|---|---|\n",
    );
    for c in &p.cases {
        m.push_str(&format!(
            "| {} | {} | {:e} | {:.1} | {:.3} | {} | {} | {:+.3} |\n",
            c.calibration,
            c.load,
            c.cycles,
            c.max_wear_depth_um,
            c.stiffness_reduction_percent,
            c.pairwise_class,
            c.study_class,
            c.poincare_spread_difference
        ));
    }
    if !p.bifurcation_wear.is_empty() {
        m.push_str("\nPair-wise wear bifurcation diagrams: ");
        let files: Vec<String> = p
            .bifurcation_wear
            .iter()
            .map(|b| format!("[{}]({})", b.plot, b.plot))
            .collect();
        m.push_str(&files.join(", "));
        m.push_str(".\n");
    }
    m.push('\n');
    for s in &p.statements {
        m.push_str(&format!("- {s}\n"));
    }
    for n in &p.notes {
        m.push_str(&format!("- Note: {n}\n"));
    }
    m
}
