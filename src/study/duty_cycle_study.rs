//! `reproduce`, beyond the study: the study's pair under a two-level load spectrum (issue 22).
//! The light and heavy load of the study (the `[operating]` torque `T`, `F_m` of `[dynamics]`,
//! and `2T`, twice that `F_m`, both at the `[operating]` speed) as a `mixed` duty cycle of
//! [`LIGHT_SHARE`] / `1 - LIGHT_SHARE` of the load cycles, run through the wear–dynamics loop
//! over a duty cycle ([`crate::wear::dynamic::duty`]) with the depth-calibrated coefficient,
//! beside each load alone (a one-bin duty cycle: the constant-load loop bit for bit).

use crate::backend::Backend;
use crate::config::{Config, DutyBinConfig, DutyCycleConfig, DutyCycleMode};
use crate::dynamics::IntegrationSettings;
use crate::error::Result;
use crate::wear::dynamic::adaptive::{AdaptiveSpec, DEFAULT_REGIME_RESOLUTION, DEFAULT_WEAR_TOL};
use crate::wear::dynamic::duty::{self, DutyDynamicResult};
use crate::wear::dynamic::DynamicWearSpec;
use serde::Serialize;

/// Cycles of the section's runs.
pub const CYCLES: f64 = 1e7;
/// The light load's share of the load cycles (the heavy load has the rest).
pub const LIGHT_SHARE: f64 = 0.7;

/// One bin of one run.
#[derive(Debug, Clone, Serialize)]
pub struct SpectrumBin {
    /// Torque, N m.
    pub torque_nm: f64,
    /// Mean load `F_m`.
    pub load: f64,
    /// Share of the load cycles.
    pub share: f64,
    /// Class unworn and at the end.
    pub class: [String; 2],
    /// Dynamic factor unworn and at the end.
    pub dynamic_factor: [f64; 2],
    /// Contact-loss fraction at the end.
    pub contact_loss_fraction: f64,
    /// Located transitions.
    pub transitions: usize,
    /// Share of the run's wear.
    pub wear_share: f64,
}

/// One run: the spectrum, or one load alone.
#[derive(Debug, Clone, Serialize)]
pub struct SpectrumRun {
    /// `spectrum`, `light alone`, `heavy alone`.
    pub name: String,
    /// Its bins.
    pub bins: Vec<SpectrumBin>,
    /// Largest depth of both flanks at the end, um.
    pub max_depth_um: f64,
    /// Accepted steps.
    pub steps: usize,
    /// The controller's verdict.
    pub verdict: String,
}

/// The section's numbers (`summary.json` key `duty_cycle`).
#[derive(Debug, Clone, Serialize)]
pub struct DutyCycleStudy {
    /// The wear coefficient (depth calibration), m^2/N.
    pub wear_coefficient_m2_per_n: f64,
    /// Driven-gear speed of both loads, rpm.
    pub driven_speed_rpm: f64,
    /// The spectrum, the light load alone, the heavy load alone.
    pub runs: Vec<SpectrumRun>,
    /// The spectrum's largest depth over the share-weighted largest depths of the loads alone,
    /// minus 1 (0 where the loads' wear added without interaction and in the same place).
    pub interaction_relative: f64,
}

fn spec(config: &Config) -> Result<DynamicWearSpec> {
    let d = &config.dynamics;
    Ok(DynamicWearSpec {
        cycles: CYCLES,
        blocks: 1,
        exact_every: 10,
        params: d.params(),
        psi_rad: d.psi_rad,
        settings: IntegrationSettings {
            steps_per_period: d.steps_per_period,
            periods: d.periods,
            transient: d.transient,
            ..IntegrationSettings::default()
        },
        series_periods: 240,
        check_convergence: false,
        adaptive: Some(AdaptiveSpec::new(
            DEFAULT_WEAR_TOL,
            DEFAULT_REGIME_RESOLUTION,
        )?),
    })
}

fn summarise(name: &str, r: &DutyDynamicResult) -> SpectrumRun {
    let bins = r
        .bins
        .iter()
        .map(|b| {
            let (first, last) = (&b.steps[0], b.steps.last().expect("a final profile"));
            SpectrumBin {
                torque_nm: b.torque_nm,
                load: b.load,
                share: b.share,
                class: [
                    crate::wear::dynamic::class_label(&first.class, first.period),
                    b.final_class.clone(),
                ],
                dynamic_factor: [first.dynamic_factor, last.dynamic_factor],
                contact_loss_fraction: last.contact_loss_fraction,
                transitions: b.transitions.len(),
                wear_share: b.wear_share,
            }
        })
        .collect();
    SpectrumRun {
        name: name.into(),
        bins,
        max_depth_um: r.bins[0].steps.last().map_or(0.0, |s| s.max_wear_depth_um),
        steps: r.adaptive.as_ref().map_or(0, |a| a.stats.accepted),
        verdict: r
            .adaptive
            .as_ref()
            .map_or_else(String::new, |a| a.verdict.clone()),
    }
}

/// Run the section with coefficient `wear_coefficient_m2_per_n` on `backend`.
pub fn duty_cycle_study(
    config: &Config,
    wear_coefficient_m2_per_n: f64,
    backend: &dyn Backend,
) -> Result<DutyCycleStudy> {
    let (t, n) = (
        config.operating.torque_nm,
        config.operating.driven_speed_rpm,
    );
    let bin = |torque_nm: f64, share: f64| DutyBinConfig {
        torque_nm,
        driven_speed_rpm: n,
        share: Some(share),
        cycles: None,
        oil_temperature_c: None,
    };
    let spec = spec(config)?;
    let a = spec.adaptive.expect("adaptive");
    let run = |name: &str, bins: Vec<DutyBinConfig>| -> Result<SpectrumRun> {
        let mut c = config.clone();
        c.wear.wear_coefficient_m2_per_n = wear_coefficient_m2_per_n;
        c.duty_cycle = Some(DutyCycleConfig {
            mode: DutyCycleMode::Mixed,
            bin: bins,
            ..DutyCycleConfig::default()
        });
        Ok(summarise(name, &duty::run(&c, &spec, a, false, backend)?))
    };
    let runs = vec![
        run(
            "spectrum",
            vec![bin(t, LIGHT_SHARE), bin(2.0 * t, 1.0 - LIGHT_SHARE)],
        )?,
        run("light alone", vec![bin(t, 1.0)])?,
        run("heavy alone", vec![bin(2.0 * t, 1.0)])?,
    ];
    let linear = LIGHT_SHARE * runs[1].max_depth_um + (1.0 - LIGHT_SHARE) * runs[2].max_depth_um;
    Ok(DutyCycleStudy {
        wear_coefficient_m2_per_n,
        driven_speed_rpm: n,
        interaction_relative: if linear > 0.0 {
            runs[0].max_depth_um / linear - 1.0
        } else {
            0.0
        },
        runs,
    })
}

/// The report's section.
pub fn markdown(s: &DutyCycleStudy) -> String {
    let mut m = format!(
        "\n## Beyond the study: the pair under a two-level load spectrum\n\n\
         The study's light and heavy load (the `[operating]` torque and twice it, `F_m` 0.04 \
         and 0.08 with the default `[dynamics]`, both at {} rpm) as a `mixed` duty cycle of \
         {:.0} % / {:.0} % of the {CYCLES:e} load cycles, through `gearwear wear --dynamic` over \
         the duty cycle (every step solves both loads at the worn profile; docs/duty_cycle.md), \
         with the depth-calibrated coefficient ({:.4e} m^2/N), against each load alone.\n\n\
         | run | bin torque (N m) | F_m | share | class unworn → final | dynamic factor unworn → final | contact loss final | transitions | share of wear | largest depth (µm) | steps |\n\
         |---|---|---|---|---|---|---|---|---|---|---|\n",
        s.driven_speed_rpm,
        100.0 * LIGHT_SHARE,
        100.0 * (1.0 - LIGHT_SHARE),
        s.wear_coefficient_m2_per_n
    );
    for r in &s.runs {
        for b in &r.bins {
            m.push_str(&format!(
                "| {} | {:.1} | {} | {:.2} | {} → {} | {:.2} → {:.2} | {:.3} | {} | {:.3} | {:.1} | {} |\n",
                r.name,
                b.torque_nm,
                b.load,
                b.share,
                b.class[0],
                b.class[1],
                b.dynamic_factor[0],
                b.dynamic_factor[1],
                b.contact_loss_fraction,
                b.transitions,
                b.wear_share,
                r.max_depth_um,
                r.steps
            ));
        }
    }
    let (sp, light, heavy) = (&s.runs[0], &s.runs[1], &s.runs[2]);
    m.push_str(&format!(
        "\nUnder the spectrum the largest depth is {:.1} µm, against {:.1} µm for the \
         share-weighted depths of the loads alone ({:.1} µm light, {:.1} µm heavy): {:+.1} %, \
         the interaction of the loads through the shared worn profile (each load's dynamics on \
         the profile both wear). The light load ends {} in the spectrum and {} alone; the heavy \
         load {} and {}. Verdicts: {}.\n\n",
        sp.max_depth_um,
        LIGHT_SHARE * light.max_depth_um + (1.0 - LIGHT_SHARE) * heavy.max_depth_um,
        light.max_depth_um,
        heavy.max_depth_um,
        100.0 * s.interaction_relative,
        sp.bins[0].class[1],
        light.bins[0].class[1],
        sp.bins[1].class[1],
        heavy.bins[0].class[1],
        s.runs
            .iter()
            .map(|r| format!("{}: {}", r.name, r.verdict))
            .collect::<Vec<_>>()
            .join("; ")
    ));
    m
}
