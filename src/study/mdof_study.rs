//! `reproduce`, beyond the study: the eight cases and the frequency sweep with the
//! torsional–lateral multi-degree-of-freedom model (`mdof`, issue 11) at the configured bearings
//! (`[mdof]`: 5e8 N/m by default, the order of magnitude of rolling-element bearing stiffness in
//! Guo & Parker 2012), beside the single-degree-of-freedom pair-wise model on the same mesh:
//! the difference is the bearings (and shafts), not the mesh.

use super::bifurcation::{bifurcation, Bifurcation};
use super::pairwise_study::{wear_points, WearPoint};
use crate::backend::Backend;
use crate::config::Config;
use crate::contact::PairPhase;
use crate::dynamics::lumped::LumpedSystem;
use crate::dynamics::{EnsembleProblem, IntegrationSettings, ModelKind, TrajectoryParams};
use crate::error::Result;
use crate::simulation::SimulationSpec;
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

use super::STUDY_LOADS as LOADS;

/// One case with both models.
#[derive(Debug, Clone, Serialize)]
pub struct MdofCase {
    /// Mean load `F_m`.
    pub load: f64,
    /// Wear cycles (the configured wear coefficient).
    pub cycles: f64,
    /// Class with the multi-degree-of-freedom model.
    pub mdof_class: String,
    /// Its largest Lyapunov exponent per period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub mdof_lyapunov_per_period: Option<f64>,
    /// Class with the single-degree-of-freedom pair-wise model.
    pub pairwise_class: String,
    /// Its largest Lyapunov exponent per period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pairwise_lyapunov_per_period: Option<f64>,
}

/// The section's numbers (`summary.json` key `mdof_dynamics`).
#[derive(Debug, Clone, Serialize)]
pub struct MdofStudy {
    /// Bearing stiffness `[driving, driven]`, N/m.
    pub bearing_stiffness_n_per_m: [f64; 2],
    /// Natural frequencies of the undamped linearised system at the mean mesh stiffness, Hz.
    pub natural_frequencies_hz: Vec<f64>,
    /// The same as `w_h` ratios (`omega / omega_n`).
    pub natural_frequency_ratios: Vec<f64>,
    /// The eight cases with both models.
    pub cases: Vec<MdofCase>,
    /// Frequency sweeps (unworn), multi-DOF model, both loads.
    pub sweep_mdof: Vec<Bifurcation>,
    /// The same sweeps with the single-DOF pair-wise model.
    pub sweep_pairwise: Vec<Bifurcation>,
    /// What the bearings change, in words.
    pub statements: Vec<String>,
}

/// Both models at one wear state and load.
fn case(config: &Config, sys: &LumpedSystem, load: f64, w: &WearPoint) -> Result<MdofCase> {
    let d = &config.dynamics;
    let settings = crate::dynamics::recording_settings(d.steps_per_period, d.periods, d.transient);
    let phase = PairPhase::build(
        config,
        w.wear.as_ref().map(|w| [&w[0], &w[1]]),
        config.stiffness.samples_per_period,
    )?;
    let pw = crate::dynamics::curve::StiffnessCurve::pairwise(
        format!("{:e} cycles", w.cycles),
        phase,
        None,
    )?;
    let run = |stiffness: crate::dynamics::curve::StiffnessCurve, params: TrajectoryParams| {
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
    let base = TrajectoryParams { load, ..d.params() };
    let single = run(pw.clone(), base)?;
    let multi = run(
        pw.with_model(ModelKind::Mdof)?,
        TrajectoryParams {
            model_params: sys.model_params(),
            ..base
        },
    )?;
    let (m, s) = (
        &multi.analysis.classification,
        &single.analysis.classification,
    );
    Ok(MdofCase {
        load,
        cycles: w.cycles,
        mdof_class: m.label(),
        mdof_lyapunov_per_period: m.lyapunov_per_period,
        pairwise_class: s.label(),
        pairwise_lyapunov_per_period: s.lyapunov_per_period,
    })
}

/// The section: cases at the study's four wear states (the configured wear coefficient), the
/// unworn frequency sweeps over `omegas` (ensembles on `backend` with `settings`), files
/// into `out`.
pub fn mdof_study(
    config: &Config,
    omegas: &[f64],
    settings: &IntegrationSettings,
    backend: &dyn Backend,
    out: &Path,
) -> Result<MdofStudy> {
    let sys = LumpedSystem::from_config(config)?;
    let (_, freqs_rad_s, _) = sys.modes();
    let tau = std::f64::consts::TAU;
    let points = wear_points(config)?;
    let specs: Vec<(f64, usize)> = LOADS
        .iter()
        .flat_map(|&l| (0..points.len()).map(move |k| (l, k)))
        .collect();
    let cases = specs
        .par_iter()
        .map(|&(load, k)| case(config, &sys, load, &points[k]))
        .collect::<Result<Vec<_>>>()?;

    // Frequency sweeps, unworn, both models.
    let phase = PairPhase::build(config, None, config.stiffness.samples_per_period)?;
    let table = crate::dynamics::curve::StiffnessCurve::pairwise("unworn", phase, None)?
        .table(settings.steps_per_period)?;
    let mut sweeps = Vec::new();
    for (model, params) in [
        (ModelKind::Mdof, sys.model_params()),
        (
            ModelKind::Pairwise,
            [0.0; crate::dynamics::params::MODEL_PARAMS],
        ),
    ] {
        let trajectories: Vec<TrajectoryParams> = LOADS
            .iter()
            .flat_map(|&load| {
                omegas.iter().map(move |&omega| TrajectoryParams {
                    load,
                    omega,
                    model_params: params,
                    ..config.dynamics.params()
                })
            })
            .collect();
        let prob = EnsembleProblem {
            model,
            settings: settings.clone(),
            psi_rad: config.dynamics.psi_rad,
            tables: vec![table.clone()],
            trajectories,
            initial_states: None,
        };
        let sol = backend.solve(&prob, &|_| {})?;
        let n = omegas.len();
        let mut per_load = Vec::new();
        for (li, &load) in LOADS.iter().enumerate() {
            let idx: Vec<usize> = (li * n..(li + 1) * n).collect();
            let mut b = bifurcation(
                out,
                &format!("omega_{model}"),
                load,
                &idx,
                omegas,
                &prob,
                &sol,
                1.0,
                "mesh frequency ratio w_h (-)",
            )?;
            b.parameter = "omega".into();
            per_load.push(b);
        }
        sweeps.push(per_load);
    }
    let sweep_pairwise = sweeps.pop().unwrap_or_default();
    let sweep_mdof = sweeps.pop().unwrap_or_default();
    let ratios: Vec<f64> = freqs_rad_s.iter().map(|w| w / sys.omega_n_rad_s).collect();
    let statements = statements(&sys, &ratios, &cases, &sweep_mdof, &sweep_pairwise);
    Ok(MdofStudy {
        bearing_stiffness_n_per_m: sys.bearing_stiffness_n_per_m,
        natural_frequencies_hz: freqs_rad_s.iter().map(|w| w / tau).collect(),
        natural_frequency_ratios: ratios,
        cases,
        sweep_mdof,
        sweep_pairwise,
        statements,
    })
}

fn non_periodic(b: &Bifurcation) -> usize {
    b.counts
        .iter()
        .filter(|(r, _)| *r != crate::analysis::Regime::Periodic)
        .map(|(_, n)| n)
        .sum()
}

fn statements(
    sys: &LumpedSystem,
    ratios: &[f64],
    cases: &[MdofCase],
    mdof: &[Bifurcation],
    single: &[Bifurcation],
) -> Vec<String> {
    let mut s = vec![format!(
        "With bearings of {:.2e} / {:.2e} N/m the linearised system has natural frequencies at \
         w_h = {} (the single-degree-of-freedom model has one, at w_h = 1): the bearings split \
         and move the mesh resonance.",
        sys.bearing_stiffness_n_per_m[0],
        sys.bearing_stiffness_n_per_m[1],
        ratios
            .iter()
            .map(|r| format!("{r:.3}"))
            .collect::<Vec<_>>()
            .join(", ")
    )];
    let changed = cases
        .iter()
        .filter(|c| c.mdof_class != c.pairwise_class)
        .count();
    s.push(format!(
        "Of the eight cases, {changed} change class when the gear bodies move on their bearings \
         (same mesh, same wear, same load)."
    ));
    for (m, p) in mdof.iter().zip(single) {
        s.push(format!(
            "Frequency sweep at F_m = {}: {} of {} values non-periodic with the bearings, {} \
             without.",
            m.load,
            non_periodic(m),
            m.points.len(),
            non_periodic(p)
        ));
    }
    s
}

/// The markdown of the section.
pub fn markdown(m: &MdofStudy) -> String {
    let mut out = String::from(
        "\n## Beyond the study: bearings and shafts (multi-degree-of-freedom model)\n\n\
         The same mesh (the pair-wise contact model) between gear bodies that translate on their \
         bearings (`[mdof]`, `--model mdof`; docs/models.md), beside the single-degree-of-freedom \
         pair-wise model.\n\n\
         | F_m | cycles | multi-DOF | single-DOF (pair-wise) |\n|---|---|---|---|\n",
    );
    for c in &m.cases {
        out.push_str(&format!(
            "| {} | {:e} | {} | {} |\n",
            c.load, c.cycles, c.mdof_class, c.pairwise_class
        ));
    }
    let files: Vec<String> = m
        .sweep_mdof
        .iter()
        .chain(&m.sweep_pairwise)
        .map(|b| format!("[{}]({})", b.plot, b.plot))
        .collect();
    out.push_str(&format!("\nFrequency sweeps: {}.\n\n", files.join(", ")));
    for s in &m.statements {
        out.push_str(&format!("- {s}\n"));
    }
    out.push('\n');
    out
}
