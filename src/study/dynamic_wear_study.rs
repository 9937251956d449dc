//! `reproduce`, beyond the study: wear and dynamics as one loop ([`crate::wear::dynamic`]).
//! For the study's pair at both loads, the wear after 10^7 cycles with the depth-calibrated
//! coefficient, three ways under the same adaptive block-length controller (the default
//! `--wear-tol`): quasi-static (`gearwear wear`'s load sharing), static contact (the wear as
//! separation, no dynamics) and dynamic (the pair-wise model's mesh force); the profiles, the
//! STE, the regime and its located transitions; and the dynamic loop at a quarter of the
//! tolerance, to show how far it is converged.

use crate::backend::Backend;
use crate::config::Config;
use crate::dynamics::IntegrationSettings;
use crate::error::Result;
use crate::plot::Plot;
use crate::wear::dynamic::{self, class_label, BlockReport, DynamicWearResult, DynamicWearSpec};
use serde::Serialize;
use std::path::Path;

use super::STUDY_LOADS;

/// Cycles of the section's runs.
pub const CYCLES: f64 = 1e7;
/// The tolerance of the section's runs (the default; the check runs at a quarter).
pub const WEAR_TOL: f64 = crate::wear::dynamic::adaptive::DEFAULT_WEAR_TOL;

/// One load's comparison.
#[derive(Debug, Clone, Serialize)]
pub struct DynamicWearCase {
    /// Mean load `F_m`.
    pub load: f64,
    /// Largest depth after the run, um: quasi-static, static contact, dynamic.
    pub max_depth_um: [f64; 3],
    /// Mean depth over both flanks' nodes after the run, um (same order).
    pub mean_depth_um: [f64; 3],
    /// STE peak-to-peak of the final profile, um (same order).
    pub ste_peak_to_peak_um: [f64; 3],
    /// Class of the unworn pair and of the final dynamic profile.
    pub class: [String; 2],
    /// Dynamic factor unworn and at the end.
    pub dynamic_factor: [f64; 2],
    /// Contact-loss fraction unworn and at the end.
    pub contact_loss_fraction: [f64; 2],
    /// Distinct classes met over the blocks.
    pub classes_met: Vec<String>,
    /// Relative difference of the final dynamic profiles at the tolerance and a quarter of it.
    pub convergence_relative_difference: f64,
    /// The located transitions of the dynamic loop.
    pub transitions: Vec<crate::wear::dynamic::adaptive::Transition>,
    /// Accepted blocks of the dynamic loop.
    pub blocks: usize,
    /// The verdict ("converged to X %" or why not).
    pub verdict: String,
    /// The whole result (blocks, profiles, convergence).
    pub result: DynamicWearResult,
}

/// The section's numbers (`summary.json` key `dynamic_wear`).
#[derive(Debug, Clone, Serialize)]
pub struct DynamicWearStudy {
    /// The wear coefficient (depth calibration), m^2/N.
    pub wear_coefficient_m2_per_n: f64,
    /// Both loads.
    pub cases: Vec<DynamicWearCase>,
    /// The profile plot.
    pub plot: String,
}

fn mean_depth(p: &crate::wear::dynamic::PairProfiles) -> f64 {
    let all: Vec<f64> = p
        .driving
        .depth_um
        .iter()
        .chain(&p.driven.depth_um)
        .copied()
        .collect();
    all.iter().sum::<f64>() / all.len().max(1) as f64
}

/// Run the section with coefficient `wear_coefficient_m2_per_n` (the depth calibration) and
/// the `[dynamics]` settings; writes `dynamic_wear_profiles.svg` into `out`.
pub fn dynamic_wear_study(
    config: &Config,
    wear_coefficient_m2_per_n: f64,
    backend: &dyn Backend,
    out: &Path,
) -> Result<DynamicWearStudy> {
    let mut cfg = config.clone();
    cfg.wear.wear_coefficient_m2_per_n = wear_coefficient_m2_per_n;
    let d = &config.dynamics;
    let mut cases = Vec::new();
    let mut plot = Plot::new(
        "Wear after 1e7 cycles: quasi-static, static contact and dynamic load (driven gear)",
        "roll angle of the involute (rad)",
        "wear depth (µm)",
    );
    for &load in &STUDY_LOADS {
        let spec = DynamicWearSpec {
            cycles: CYCLES,
            blocks: 1,
            exact_every: 10,
            params: crate::dynamics::TrajectoryParams { load, ..d.params() },
            psi_rad: d.psi_rad,
            settings: IntegrationSettings {
                steps_per_period: d.steps_per_period,
                periods: d.periods,
                transient: d.transient,
                ..IntegrationSettings::default()
            },
            series_periods: 240,
            check_convergence: true,
            adaptive: Some(crate::wear::dynamic::adaptive::AdaptiveSpec::new(
                WEAR_TOL,
                crate::wear::dynamic::adaptive::DEFAULT_REGIME_RESOLUTION,
            )?),
        };
        let r = dynamic::run(&cfg, &spec, backend)?;
        let last = |b: &[BlockReport]| b.last().cloned().expect("K + 1 blocks");
        let (q, s, dy) = (
            last(&r.quasi_static_blocks),
            last(&r.static_contact_blocks),
            last(&r.blocks),
        );
        let first = &r.blocks[0];
        let ad = r.adaptive.clone();
        let ad = ad.as_ref();
        let mut met: Vec<String> = Vec::new();
        for b in &r.blocks {
            let l = class_label(&b.class, b.period);
            if !met.contains(&l) {
                met.push(l);
            }
        }
        for (name, p) in [
            ("quasi-static", &r.profiles.quasi_static),
            ("static contact", &r.profiles.static_contact),
            ("dynamic", &r.profiles.dynamic),
        ] {
            plot = plot.line(
                &format!("F_m = {load}, {name}"),
                p.driven
                    .roll_angle_rad
                    .iter()
                    .copied()
                    .zip(p.driven.depth_um.iter().copied())
                    .collect(),
            );
        }
        cases.push(DynamicWearCase {
            load,
            max_depth_um: [
                q.max_wear_depth_um,
                s.max_wear_depth_um,
                dy.max_wear_depth_um,
            ],
            mean_depth_um: [
                mean_depth(&r.profiles.quasi_static),
                mean_depth(&r.profiles.static_contact),
                mean_depth(&r.profiles.dynamic),
            ],
            ste_peak_to_peak_um: [
                q.ste_peak_to_peak_um,
                s.ste_peak_to_peak_um,
                dy.ste_peak_to_peak_um,
            ],
            class: [
                class_label(&first.class, first.period),
                class_label(&dy.class, dy.period),
            ],
            dynamic_factor: [first.dynamic_factor, dy.dynamic_factor],
            contact_loss_fraction: [first.contact_loss_fraction, dy.contact_loss_fraction],
            classes_met: met,
            convergence_relative_difference: ad
                .and_then(|a| a.check.as_ref())
                .map_or(0.0, |c| c.profile_relative_difference),
            transitions: ad.map_or(Vec::new(), |a| a.transitions.clone()),
            blocks: r.parameters.blocks,
            verdict: ad.map_or(String::new(), |a| a.verdict.clone()),
            result: r,
        });
    }
    let name = "dynamic_wear_profiles.svg";
    plot.save_svg(&out.join(name))?;
    Ok(DynamicWearStudy {
        wear_coefficient_m2_per_n,
        cases,
        plot: name.into(),
    })
}

/// The report's section.
pub fn markdown(s: &DynamicWearStudy) -> String {
    let mut m = format!(
        "\n## Beyond the study: wear and dynamics as one loop\n\n\
         The wear after {CYCLES:e} cycles with the depth-calibrated coefficient ({:.4e} m^2/N), \
         in adaptive blocks (`--wear-tol` {WEAR_TOL}, transitions located to 2 %), three ways: quasi-static (`gearwear wear`: the pairs share the load \
         by stiffness, the wear's separation unseen), static contact (the wear as separation, \
         no dynamics) and dynamic (`gearwear wear --dynamic`: each pair's mean force from the \
         pair-wise model, averaged over the recorded periods). Profiles: [{}]({}).\n\n\
         | F_m | max depth q-s / contact / dynamic (µm) | mean depth (µm) | STE p-p final (µm) | class unworn → final | classes met | dynamic factor unworn → final | blocks | tol vs tol/4 |\n\
         |---|---|---|---|---|---|---|---|---|\n",
        s.wear_coefficient_m2_per_n, s.plot, s.plot
    );
    for c in &s.cases {
        m.push_str(&format!(
            "| {} | {:.1} / {:.1} / {:.1} | {:.1} / {:.1} / {:.1} | {:.1} / {:.1} / {:.1} | {} → {} | {} | {:.2} → {:.2} | {} | {:.2} % |\n",
            c.load,
            c.max_depth_um[0],
            c.max_depth_um[1],
            c.max_depth_um[2],
            c.mean_depth_um[0],
            c.mean_depth_um[1],
            c.mean_depth_um[2],
            c.ste_peak_to_peak_um[0],
            c.ste_peak_to_peak_um[1],
            c.ste_peak_to_peak_um[2],
            c.class[0],
            c.class[1],
            c.classes_met.join(", "),
            c.dynamic_factor[0],
            c.dynamic_factor[1],
            c.blocks,
            100.0 * c.convergence_relative_difference
        ));
    }
    m.push('\n');
    for c in &s.cases {
        let [q, st, dy] = c.max_depth_um;
        let changes = (dy - st).abs() > 0.1 * st.max(1e-9);
        m.push_str(&format!(
            "- F_m = {}: the dynamics {} the wear: largest depth {dy:.1} µm against {st:.1} µm \
             with the static contact at the same load ({:+.0} %), and {q:.1} µm with \
             `gearwear wear`'s stiffness sharing, which lets a worn pair keep its load. The \
             wear {} the dynamics: {} unworn, {} at the end (classes met: {}), dynamic factor \
             {:.2} → {:.2}, STE peak-to-peak {:.1} µm at the end. A quarter of the tolerance \
             changes the final profile by {:.2} % of its largest depth ({}).{}\n",
            c.load,
            if changes { "changes" } else { "hardly changes" },
            100.0 * (dy - st) / st.max(1e-9),
            if c.classes_met.len() > 1 || c.class[0] != c.class[1] {
                "changes"
            } else {
                "does not change the class of"
            },
            c.class[0],
            c.class[1],
            c.classes_met.join(", "),
            c.dynamic_factor[0],
            c.dynamic_factor[1],
            c.ste_peak_to_peak_um[2],
            100.0 * c.convergence_relative_difference,
            c.verdict,
            transitions_text(&c.transitions)
        ));
    }
    m.push('\n');
    m
}

/// The located transitions in words, with their brackets.
fn transitions_text(ts: &[crate::wear::dynamic::adaptive::Transition]) -> String {
    if ts.is_empty() {
        return " No regime transition over the run.".into();
    }
    let parts: Vec<String> = ts
        .iter()
        .map(|t| {
            format!(
                "{} → {} between {:.4e} and {:.4e} cycles{}",
                t.from,
                t.to,
                t.cycles_low,
                t.cycles_high,
                if t.multistable {
                    format!(" (a multistable band: {} switches)", t.switches)
                } else {
                    String::new()
                }
            )
        })
        .collect();
    format!(" Transitions located: {}.", parts.join("; "))
}
