//! `reproduce`, beyond the study (issue 8 §6): wear as geometry. The study lets wear act only
//! through a 1.26 % loss of mesh stiffness; here the worn profiles are profile deviations, and
//! the loaded tooth contact analysis ([`crate::contact`]) gives the static transmission error
//! (STE) they excite, for two calibrations of the wear coefficient:
//!
//! - **stiffness**: the study's Table 3, a 1.26 % reduction of the mean mesh stiffness at 1e7
//!   cycles ([`crate::wear::calibrate`]; the default coefficient, used by Tables 2-3, the eight
//!   cases and the wear bifurcation diagrams);
//! - **depth**: the magnitude of the study's Table 2, its largest depth (70.1 um, driving tip)
//!   as our largest depth after 1e6 cycles ([`crate::wear::calibrate_depth`]). The mean of
//!   Table 2 (about 40 um) as our mean depth would need a coefficient that wears the driven
//!   root through before 1e7 cycles, since Archard wear is zero at the pitch point where the
//!   study lists 18 um.
//!
//! This section is one function ([`beyond_the_study`]) with its own Markdown
//! ([`beyond_markdown`]), so the pair-wise dynamics can be added beside the STE.

use crate::config::Config;
use crate::contact::{ContactAnalysis, MeshContact};
use crate::error::Result;
use crate::gear::{backlash, GearPair};
use crate::io::csv::{Cell, CsvTable};
use crate::plot::Plot;
use crate::wear::depth::{implications, run_to_severity, Implication};
use crate::wear::{calibrate, calibrate_depth, severity, tooth_wear, DepthMeasure, STUDY_TABLE3};
use rayon::prelude::*;
use serde::Serialize;
use std::fmt::Write as _;
use std::path::Path;

/// The study's Table 3 calibration target: 1.26 % at 1e7 cycles.
pub const STIFFNESS_TARGET: (f64, f64) = (1.26, 1e7);
/// The depth calibration target: Table 2's largest depth (um) after its 1e6 cycles.
pub const DEPTH_TARGET: (f64, f64) = (70.1, 1e6);

/// The reference length and what it implies for the load.
#[derive(Debug, Clone, Serialize)]
pub struct ReferenceLength {
    /// Total backlash along the line of action, um.
    pub backlash_um: f64,
    /// Where it comes from.
    pub backlash_source: String,
    /// `l = (backlash / 2) / b`, um.
    pub reference_length_um: f64,
    /// The model's half backlash `b`.
    pub backlash_nondimensional: f64,
    /// Unworn mean mesh stiffness `K_m`, N/m.
    pub mean_stiffness_n_per_m: f64,
    /// Normal force `T / r_b1`, N.
    pub normal_force_n: f64,
    /// `F_m = F / (K_m l)` that the configured torque implies with this `l`.
    pub implied_load: f64,
    /// Torque on the driving gear that gives each of the study's loads (0.04, 0.08) with this
    /// `l`, N m.
    pub torque_for_study_loads_nm: [f64; 2],
}

/// The STE of one wear state.
#[derive(Debug, Clone, Serialize)]
pub struct SteState {
    /// Cycles.
    pub cycles: f64,
    /// Largest wear depth `[driving, driven]`, um.
    pub max_wear_depth_um: [f64; 2],
    /// Reduction of the mean mesh stiffness, %.
    pub stiffness_reduction_percent: f64,
    /// STE peak-to-peak, um.
    pub ste_peak_to_peak_um: f64,
    /// Mean STE, um.
    pub ste_mean_um: f64,
    /// First five mesh harmonics of the STE, um.
    pub ste_harmonics_um: Vec<f64>,
    /// Kinematic (unloaded) TE peak-to-peak, um.
    pub kinematic_te_peak_to_peak_um: f64,
    /// Largest share of the load on one pair.
    pub max_pair_share: f64,
    /// Fraction of the period with a single loaded pair.
    pub one_pair_loaded_fraction: f64,
    /// Fraction with three loaded pairs.
    pub three_pair_loaded_fraction: f64,
}

/// One calibration of the wear coefficient and the STE it gives over the wear states.
#[derive(Debug, Clone, Serialize)]
pub struct CalibrationSte {
    /// `stiffness` or `depth`.
    pub name: String,
    /// The target, in words.
    pub target: String,
    /// The wear coefficient, m^2/N.
    pub wear_coefficient_m2_per_n: f64,
    /// What it implies at 1e6 and 1e7 cycles.
    pub implied: Vec<Implication>,
    /// The STE at 0, 2e6, 6e6, 1e7 cycles (states that wear a tooth through are left out).
    pub states: Vec<SteState>,
    /// Why states are missing, if any.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
}

/// The section's numbers (`summary.json` key `beyond_the_study`).
#[derive(Debug, Clone, Serialize)]
pub struct BeyondStudy {
    /// The explicit reference length.
    pub reference_length: ReferenceLength,
    /// Torque of the contact analysis, N m.
    pub torque_nm: f64,
    /// Mesh positions per period.
    pub samples: usize,
    /// Both calibrations.
    pub calibrations: Vec<CalibrationSte>,
    /// Which calibration each existing result uses.
    pub calibration_of_results: Vec<String>,
    /// Calibrations that could not be reached, with the reason.
    #[serde(skip_serializing_if = "Vec::is_empty")]
    pub failed_calibrations: Vec<String>,
    /// Plain statements of what changes against the stiffness-only model.
    pub statements: Vec<String>,
    /// Files written (relative to the output directory).
    pub files: Vec<String>,
}

fn state_of(cycles: f64, mc: &MeshContact, a: &ContactAnalysis, reduction: f64) -> SteState {
    let wmax = |i: usize| {
        mc.deviations[i]
            .wear
            .as_ref()
            .map_or(0.0, |w| w.max_depth_m() * 1e6)
    };
    SteState {
        cycles,
        max_wear_depth_um: [wmax(0), wmax(1)],
        stiffness_reduction_percent: reduction,
        ste_peak_to_peak_um: a.ste_peak_to_peak_m() * 1e6,
        ste_mean_um: a.ste_mean_m() * 1e6,
        ste_harmonics_um: a.ste_harmonics_m.iter().map(|h| h * 1e6).collect(),
        kinematic_te_peak_to_peak_um: a.kinematic_te_peak_to_peak_m() * 1e6,
        max_pair_share: a.max_pair_share(),
        one_pair_loaded_fraction: a.loaded_fraction(1),
        three_pair_loaded_fraction: a.loaded_fraction(3),
    }
}

/// The STE over the wear states of one coefficient (exact-path wear runs, in parallel).
fn ste_states(config: &Config, k_w: f64) -> Result<(Vec<SteState>, Vec<String>)> {
    let c = Config {
        wear: crate::config::WearConfig {
            wear_coefficient_m2_per_n: k_w,
            ..config.wear.clone()
        },
        ..config.clone()
    };
    let m = config.stiffness.samples_per_period;
    let results: Vec<Result<std::result::Result<SteState, String>>> = STUDY_TABLE3
        .par_iter()
        .map(|&(n, _)| {
            let run = match run_to_severity(&c, severity(k_w, n)) {
                Ok(r) => r,
                Err(e) => return Ok(Err(format!("{n:e} cycles: {e}"))),
            };
            let w = tooth_wear(run.pair(), run.state());
            let wr = (n > 0.0).then_some([&w[0], &w[1]]);
            let mc = MeshContact::new(&c, wr, m)?;
            let a = mc.analyse(mc.pair.normal_force_n)?;
            let red = if n > 0.0 {
                run.reduction_percent()
            } else {
                0.0
            };
            Ok(Ok(state_of(n, &mc, &a, red)))
        })
        .collect();
    let mut states = Vec::new();
    let mut notes = Vec::new();
    for r in results {
        match r? {
            Ok(s) => states.push(s),
            Err(n) => notes.push(n),
        }
    }
    Ok((states, notes))
}

/// Compute the section and write its CSV and SVG into `out`.
pub fn beyond_the_study(config: &Config, out: &Path) -> Result<BeyondStudy> {
    let pair = GearPair::new(config)?;
    let km = crate::stiffness::unworn(config)?.reference_mean_n_per_m;
    let l = backlash::reference_length_m(config)?;
    let f = pair.normal_force_n;
    let rb1 = pair.driving.base_radius_m;
    let reference = ReferenceLength {
        backlash_um: backlash::backlash_m(config, &pair) * 1e6,
        backlash_source: backlash::backlash_source(config).into(),
        reference_length_um: l * 1e6,
        backlash_nondimensional: config.dynamics.backlash,
        mean_stiffness_n_per_m: km,
        normal_force_n: f,
        implied_load: backlash::implied_load(f, km, l),
        torque_for_study_loads_nm: [0.04 * km * l * rb1, 0.08 * km * l * rb1],
    };
    // A calibration that cannot be reached (a pair that wears through first) is reported,
    // not fatal: the rest of `reproduce` does not depend on it.
    let (cal_k, cal_d) = rayon::join(
        || calibrate(config, STIFFNESS_TARGET.0, STIFFNESS_TARGET.1),
        || calibrate_depth(config, DEPTH_TARGET.0, DEPTH_TARGET.1, DepthMeasure::Max),
    );
    let k_stiffness = cal_k.as_ref().ok().map(|c| c.wear_coefficient_m2_per_n);
    let cals = [
        (
            "stiffness",
            format!(
                "{} % reduction of the mean mesh stiffness at {:e} cycles (the study's Table 3)",
                STIFFNESS_TARGET.0, STIFFNESS_TARGET.1
            ),
            cal_k.map(|c| c.wear_coefficient_m2_per_n),
        ),
        (
            "depth",
            format!(
                "largest wear depth {} µm at {:e} cycles (the largest value of the study's Table 2)",
                DEPTH_TARGET.0, DEPTH_TARGET.1
            ),
            cal_d.map(|c| c.wear_coefficient_m2_per_n),
        ),
    ];
    let mut failed_calibrations = Vec::new();
    let mut ok = Vec::new();
    for (name, target, k) in cals {
        match k {
            Ok(k) => ok.push((name, target, k)),
            Err(e) => failed_calibrations.push(format!("{name} calibration ({target}): {e}")),
        }
    }
    let calibrations: Vec<CalibrationSte> = ok
        .par_iter()
        .map(|(name, target, k_w)| {
            let c = Config {
                wear: crate::config::WearConfig {
                    wear_coefficient_m2_per_n: *k_w,
                    ..config.wear.clone()
                },
                ..config.clone()
            };
            let (states, notes) = ste_states(config, *k_w)?;
            Ok(CalibrationSte {
                name: name.to_string(),
                target: target.clone(),
                wear_coefficient_m2_per_n: *k_w,
                implied: implications(&c, &[1e6, 1e7]),
                states,
                notes,
            })
        })
        .collect::<Result<_>>()?;
    let files = write_files(out, &calibrations)?;
    let k_cfg = config.wear.wear_coefficient_m2_per_n;
    let same = k_stiffness.is_some_and(|k| (k_cfg / k - 1.0).abs() < 1e-5);
    let calibration_of_results = vec![
        format!(
            "Tables 2 and 3, the eight dynamic cases and the wear bifurcation diagrams use the \
             configured wear coefficient k_w = {k_cfg:.4e} m²/N{}.",
            if same {
                ", which is the stiffness calibration (1.26 % at 1e7 cycles)"
            } else {
                " (not the stiffness calibration of this section)"
            }
        ),
        "This section's STE uses each calibration in turn, with the wear depth as a profile \
         deviation and the worn thickness in the pair stiffness."
            .into(),
    ];
    let statements = statements(&reference, &calibrations, pair.working_pressure_angle_rad);
    Ok(BeyondStudy {
        reference_length: reference,
        torque_nm: config.operating.torque_nm,
        samples: config.stiffness.samples_per_period,
        calibrations,
        calibration_of_results,
        failed_calibrations,
        statements,
        files,
    })
}

fn write_files(out: &Path, cals: &[CalibrationSte]) -> Result<Vec<String>> {
    let mut t = CsvTable::new(&[
        "calibration",
        "wear_coefficient_m2_per_n",
        "cycles",
        "max_wear_depth_driving_um",
        "max_wear_depth_driven_um",
        "stiffness_reduction_percent",
        "ste_peak_to_peak_um",
        "ste_mean_um",
        "ste_h1_um",
        "ste_h2_um",
        "ste_h3_um",
        "ste_h4_um",
        "ste_h5_um",
        "kinematic_te_peak_to_peak_um",
        "max_pair_share",
    ]);
    for c in cals {
        for s in &c.states {
            let mut row = vec![
                Cell::from(c.name.as_str()),
                Cell::Num(c.wear_coefficient_m2_per_n),
                Cell::Num(s.cycles),
                Cell::Num(s.max_wear_depth_um[0]),
                Cell::Num(s.max_wear_depth_um[1]),
                Cell::Num(s.stiffness_reduction_percent),
                Cell::Num(s.ste_peak_to_peak_um),
                Cell::Num(s.ste_mean_um),
            ];
            row.extend(s.ste_harmonics_um.iter().map(|&h| Cell::Num(h)));
            row.push(Cell::Num(s.kinematic_te_peak_to_peak_um));
            row.push(Cell::Num(s.max_pair_share));
            t.push(row);
        }
    }
    t.write(&out.join("ste_wear.csv"))?;
    let mut plot = Plot::new(
        "Static transmission error against wear (loaded tooth contact)",
        "wear cycles N",
        "STE (µm)",
    );
    for c in cals {
        let pts = |f: &dyn Fn(&SteState) -> f64| -> Vec<(f64, f64)> {
            c.states.iter().map(|s| (s.cycles, f(s))).collect()
        };
        plot = plot
            .line(
                &format!("peak-to-peak, {} calibration", c.name),
                pts(&|s| s.ste_peak_to_peak_um),
            )
            .line(
                &format!("1st mesh harmonic, {} calibration", c.name),
                pts(&|s| s.ste_harmonics_um[0]),
            );
    }
    plot.save_svg(&out.join("ste_wear.svg"))?;
    Ok(vec!["ste_wear.csv".into(), "ste_wear.svg".into()])
}

/// `pitch_rad`: the pressure angle at the pitch point (the working pressure angle).
fn statements(r: &ReferenceLength, cals: &[CalibrationSte], pitch_rad: f64) -> Vec<String> {
    let mut v = Vec::new();
    v.push(format!(
        "The reference length is explicit: a total backlash of {:.2} µm ({}) with the study's \
         b = {} gives l = {:.2} µm. With it the configured torque is F_m = F / (K_m l) = {:.4}; \
         the study's F_m = 0.04 and 0.08 would need {:.1} and {:.1} N m on the driving gear.",
        r.backlash_um,
        r.backlash_source,
        r.backlash_nondimensional,
        r.reference_length_um,
        r.implied_load,
        r.torque_for_study_loads_nm[0],
        r.torque_for_study_loads_nm[1]
    ));
    let first = |c: &CalibrationSte| c.states.first().map(|s| s.ste_peak_to_peak_um);
    let last = |c: &CalibrationSte| c.states.last().cloned();
    let by_name = |n: &str| cals.iter().find(|c| c.name == n);
    if let Some(c) = by_name("stiffness") {
        if let (Some(p0), Some(sl)) = (first(c), last(c)) {
            v.push(format!(
                "Unworn, the loaded STE varies by {p0:.3} µm over a mesh period. Worn as the \
                 study's Table 3 demands ({} calibration), it varies by {:.1} µm at {:.0e} \
                 cycles ({:.0}x), with a first mesh harmonic of {:.1} µm; the load then rests \
                 on a single pair for {:.0} % of the period (largest share {:.2}), while the \
                 stiffness-only model sees a {:.2} % change of kbar.",
                c.name,
                sl.ste_peak_to_peak_um,
                sl.cycles,
                sl.ste_peak_to_peak_um / p0,
                sl.ste_harmonics_um[0],
                100.0 * sl.one_pair_loaded_fraction,
                sl.max_pair_share,
                sl.stiffness_reduction_percent
            ));
        }
    }
    if let (Some(a), Some(b)) = (by_name("stiffness"), by_name("depth")) {
        let ratio = b.wear_coefficient_m2_per_n / a.wear_coefficient_m2_per_n;
        let near = crate::wear::STUDY_TABLE2
            .iter()
            .copied()
            .min_by(|x, y| (x.0 - pitch_rad).abs().total_cmp(&(y.0 - pitch_rad).abs()))
            .unwrap_or((f64::NAN, f64::NAN, f64::NAN));
        let root_1e6 = a
            .implied
            .first()
            .and_then(|i| i.max_depth_um)
            .map_or("(worn through)".to_string(), |d| format!("{:.0}", d[1]));
        v.push(format!(
            "The depth calibration (Table 2's largest depth at 1e6 cycles) gives k_w = {:.3e} \
             m²/N, {:.2}x the stiffness calibration's {:.3e}: the two \
             calibrations agree in magnitude, because Archard wear concentrates at the driven \
             root, where the stiffness calibration already gives {} µm after 1e6 cycles. What \
             the study's Table 2 cannot be is a profile of this model: next to the pitch point \
             ({pitch_rad:.3} rad) it lists {:.1} / {:.1} µm (driving / driven, at {:.2} rad), \
             where the sliding, and so Archard wear, vanishes.",
            b.wear_coefficient_m2_per_n,
            ratio,
            a.wear_coefficient_m2_per_n,
            root_1e6,
            near.1,
            near.2,
            near.0,
        ));
        if let Some(i) = a.implied.get(1).and_then(|i| i.max_depth_um) {
            v.push(format!(
                "Either calibration implies a wear depth that no gear survives after 1e7 cycles \
                 ({:.0} µm at the driven root with the stiffness calibration): the study's \
                 wear states are far beyond a service limit, and their excitation through the \
                 STE (tens to hundreds of µm) dwarfs the change of mesh stiffness.",
                i[1]
            ));
        }
    }
    v
}

/// The section of `report.md`.
pub fn beyond_markdown(b: &BeyondStudy) -> String {
    let mut m = String::new();
    let _ = writeln!(m, "## Beyond the study: wear as geometry\n");
    let _ = writeln!(
        m,
        "The study lets wear act only through the mesh stiffness. A worn flank is a profile \
         deviation: the worn pairs' contact points recede along the line of action, the pairs \
         share the load unequally and the mesh acquires a static transmission error (STE). \
         Below, the loaded tooth contact analysis of `gearwear contact` (exact piecewise-linear \
         solution at {} positions per mesh period, T = {} N m) over the study's wear states, \
         for two calibrations of the wear coefficient. Data: [ste_wear.csv](ste_wear.csv), \
         plot: [ste_wear.svg](ste_wear.svg).\n",
        b.samples, b.torque_nm
    );
    for s in &b.statements {
        let _ = writeln!(m, "- {s}");
    }
    let _ = writeln!(m);
    for s in &b.calibration_of_results {
        let _ = writeln!(m, "- {s}");
    }
    for f in &b.failed_calibrations {
        let _ = writeln!(m, "- Not computed: {f}");
    }
    for c in &b.calibrations {
        let _ = writeln!(
            m,
            "\n### {} calibration: {}\n\nk_w = {:.4e} m²/N.",
            c.name, c.target, c.wear_coefficient_m2_per_n
        );
        for i in &c.implied {
            match (&i.max_depth_um, i.reduction_percent) {
                (Some(d), Some(r)) => {
                    let _ = writeln!(
                        m,
                        "At {:.0e} cycles it implies a largest depth of {:.1} / {:.1} µm (driving / driven) and a {:.3} % stiffness reduction.",
                        i.cycles, d[0], d[1], r
                    );
                }
                _ => {
                    let _ = writeln!(
                        m,
                        "At {:.0e} cycles: {}.",
                        i.cycles,
                        i.note.clone().unwrap_or_default()
                    );
                }
            }
        }
        let _ = writeln!(m, "\n| Cycles | Max depth driving / driven (µm) | Stiffness reduction (%) | STE p-p (µm) | STE mean (µm) | Harmonics 1-5 (µm) | Kinematic TE p-p (µm) | Largest pair share | One-pair fraction |\n|---|---|---|---|---|---|---|---|---|");
        for s in &c.states {
            let _ = writeln!(
                m,
                "| {} | {:.1} / {:.1} | {:.3} | {:.3} | {:.3} | {} | {:.3} | {:.3} | {:.3} |",
                if s.cycles == 0.0 {
                    "0".to_string()
                } else {
                    format!("{:.0e}", s.cycles)
                },
                s.max_wear_depth_um[0],
                s.max_wear_depth_um[1],
                s.stiffness_reduction_percent,
                s.ste_peak_to_peak_um,
                s.ste_mean_um,
                s.ste_harmonics_um
                    .iter()
                    .map(|h| format!("{h:.3}"))
                    .collect::<Vec<_>>()
                    .join(", "),
                s.kinematic_te_peak_to_peak_um,
                s.max_pair_share,
                s.one_pair_loaded_fraction
            );
        }
        for n in &c.notes {
            let _ = writeln!(m, "\nLeft out: {n}");
        }
    }
    let _ = writeln!(m);
    m
}
