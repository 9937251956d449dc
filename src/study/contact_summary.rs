//! The summary of a loaded tooth contact analysis — static and kinematic transmission error,
//! load per pair, effective stiffness, Hertz pressure — that `gearwear contact --json` prints
//! and the Python package's `contact()` returns, and the wear states it is computed at.

use crate::config::Config;
use crate::contact::{ContactAnalysis, MeshContact, PressurePoint};
use crate::error::{Error, Result};
use crate::gear::backlash;
use crate::simulation::inputs::FieldName;
use crate::stiffness::ToothWear;
use crate::wear::{run_history, tooth_wear};
use serde::Serialize;

/// A `gearwear contact` run: the analyses of each wear state computed (the requested one, and
/// for the plots a few on the way to it), which of them was requested, and its summary.
pub struct ContactRun {
    /// `(wear cycles, mesh, analysis)` of every state computed, in cycle order.
    pub analyses: Vec<(f64, MeshContact, ContactAnalysis)>,
    /// The index of the requested state in `analyses`.
    pub pick: usize,
    /// The requested state's summary.
    pub summary: ContactSummary,
}

/// `gearwear contact` and Python's `contact()`: the user's inputs checked in order (`torque_nm`
/// in [1e-6, 1e7] N m, the range of `operating.torque_nm`; `wear_cycles`; `samples` in
/// [16, 16384]; `None` takes the configuration's), naming each as the user spells it (`name`),
/// then the analysis at the requested wear state; with `with_states` also at 0, 1/4, 1/2 of it
/// (or the study's Table 3 states when unworn), for the plots of the wear's effect.
pub fn run_for(
    mut config: Config,
    torque_nm: Option<f64>,
    wear_cycles: f64,
    samples: Option<i64>,
    with_states: bool,
    name: FieldName,
) -> Result<ContactRun> {
    if let Some(t) = torque_nm {
        crate::error::check_range(&name("torque_nm"), t, 1e-6, 1e7)?;
        config.operating.torque_nm = t;
    }
    let n = crate::wear::check_cycles(&name("wear_cycles"), wear_cycles)?;
    let m = samples.unwrap_or(config.stiffness.samples_per_period as i64);
    if !(16..=16384).contains(&m) {
        return Err(Error::invalid(name("samples"), m, "integer in [16, 16384]"));
    }
    let states: Vec<f64> = match (with_states, n > 0.0) {
        (false, _) => vec![n],
        (true, true) => vec![0.0, 0.25 * n, 0.5 * n, n],
        (true, false) => crate::wear::STUDY_TABLE3.iter().map(|r| r.0).collect(),
    };
    let worn = wear_states(&config, &states)?;
    let pick = states.iter().position(|&c| c == n).unwrap_or(0);
    let analyses = states
        .iter()
        .zip(&worn)
        .map(|(&c, w)| -> Result<_> {
            let wr = w.as_ref().map(|w| [&w[0], &w[1]]);
            let mc = MeshContact::new(&config, wr, m as usize)?;
            let a = mc.analyse(mc.pair.normal_force_n)?;
            Ok((c, mc, a))
        })
        .collect::<Result<Vec<_>>>()?;
    let (_, mc, a) = &analyses[pick];
    let summary = summary(mc, a, &config, n)?;
    Ok(ContactRun {
        analyses,
        pick,
        summary,
    })
}

/// A point of the Hertz pressure along the path of contact (user units).
#[derive(Debug, Clone, Serialize)]
pub struct Pressure {
    /// Position on the line of action from the start of contact, mm.
    pub position_mm: f64,
    /// Diameter of the contact point on the driving gear, mm.
    pub driving_diameter_mm: f64,
    /// Diameter of the contact point on the driven gear, mm.
    pub driven_diameter_mm: f64,
    /// Load at that point, N.
    pub load_n: f64,
    /// Largest Hertz pressure there, MPa.
    pub max_pressure_mpa: f64,
}

impl From<&PressurePoint> for Pressure {
    fn from(p: &PressurePoint) -> Self {
        Pressure {
            position_mm: p.position_m * 1e3,
            driving_diameter_mm: p.driving_diameter_m * 1e3,
            driven_diameter_mm: p.driven_diameter_m * 1e3,
            load_n: p.load_n,
            max_pressure_mpa: p.max_pressure_pa * 1e-6,
        }
    }
}

/// The JSON of `gearwear contact --json` (the keys scripts depend on first); lengths in um,
/// forces in N, stiffness in N/m, pressure in MPa, angles in urad.
#[derive(Debug, Clone, Serialize)]
pub struct ContactSummary {
    /// Loaded static transmission error at each mesh position, um along the line of action.
    pub ste_um: Vec<f64>,
    /// Peak-to-peak of the loaded STE, um.
    pub ste_peak_to_peak_um: f64,
    /// Mean of the loaded STE, um.
    pub ste_mean_um: f64,
    /// Unloaded (kinematic) transmission error at each position, um.
    pub kinematic_te_um: Vec<f64>,
    /// Peak-to-peak of the kinematic TE, um.
    pub kinematic_te_peak_to_peak_um: f64,
    /// Pairs carrying load at each position.
    pub loaded_pairs: Vec<usize>,
    /// Load of each pair slot at each position, N.
    pub pair_load_n: Vec<Vec<f64>>,
    /// Share of the total load of each pair slot at each position (0 to 1).
    pub pair_share: Vec<Vec<f64>>,
    /// Largest share any one pair carries.
    pub max_pair_share: f64,
    /// Fraction of the mesh period with three loaded pairs.
    pub three_pair_loaded_fraction: f64,
    /// Effective mesh stiffness (load per STE increment) at each position, N/m.
    pub effective_stiffness_n_per_m: Vec<f64>,
    /// Amplitudes of the first mesh harmonics of the STE, um.
    pub ste_harmonics_um: Vec<f64>,
    /// Torque on the driving gear, N m.
    pub torque_nm: f64,
    /// Total normal force on the line of action, N.
    pub normal_force_n: f64,
    /// Mesh positions per mesh period.
    pub samples: usize,
    /// Loaded STE as a rotation of the driving gear, urad.
    pub ste_urad: Vec<f64>,
    /// Peak-to-peak of the STE as a rotation, urad.
    pub ste_peak_to_peak_urad: f64,
    /// Fraction of the period with two loaded pairs.
    pub two_pair_loaded_fraction: f64,
    /// Fraction of the period with one loaded pair.
    pub one_pair_loaded_fraction: f64,
    /// Mean effective mesh stiffness, N/m.
    pub mean_effective_stiffness_n_per_m: f64,
    /// Largest Hertz contact pressure over the period, MPa.
    pub max_contact_pressure_mpa: f64,
    /// Hertz pressure along the path of contact.
    pub contact_pressure: Vec<Pressure>,
    /// Wear cycles of the driven gear (0: unworn).
    pub wear_cycles: f64,
    /// Archard wear coefficient used, m^2/N.
    pub wear_coefficient_m2_per_n: f64,
    /// Largest wear depth of the driving and the driven flank, um.
    pub max_wear_depth_um: [f64; 2],
    /// Circumferential backlash on the line of action, um.
    pub backlash_um: f64,
    /// Reference length l of the nondimensional model, um.
    pub reference_length_um: f64,
}

fn um(v: &[f64]) -> Vec<f64> {
    v.iter().map(|x| x * 1e6).collect()
}

/// The summary of the analysis `a` of `mc` (for `config`, worn `wear_cycles`).
pub fn summary(
    mc: &MeshContact,
    a: &ContactAnalysis,
    config: &Config,
    wear_cycles: f64,
) -> Result<ContactSummary> {
    let rb1 = mc.pair.driving.base_radius_m;
    let pressure = mc.pressure_along_path(a);
    let max_p = pressure
        .iter()
        .fold(0.0, |m: f64, p| m.max(p.max_pressure_pa));
    let wear_max = |i: usize| {
        mc.deviations[i]
            .wear
            .as_ref()
            .map_or(0.0, |w| w.max_depth_m() * 1e6)
    };
    Ok(ContactSummary {
        ste_um: um(&a.ste_m),
        ste_peak_to_peak_um: a.ste_peak_to_peak_m() * 1e6,
        ste_mean_um: a.ste_mean_m() * 1e6,
        kinematic_te_um: um(&a.kinematic_te_m),
        kinematic_te_peak_to_peak_um: a.kinematic_te_peak_to_peak_m() * 1e6,
        loaded_pairs: a.loaded_pairs.clone(),
        pair_load_n: a.pair_load_n.clone(),
        pair_share: a
            .pair_load_n
            .iter()
            .map(|l| l.iter().map(|x| x / a.force_n).collect())
            .collect(),
        max_pair_share: a.max_pair_share(),
        three_pair_loaded_fraction: a.loaded_fraction(3),
        effective_stiffness_n_per_m: a.effective_stiffness_n_per_m.clone(),
        ste_harmonics_um: um(&a.ste_harmonics_m),
        torque_nm: config.operating.torque_nm,
        normal_force_n: a.force_n,
        samples: mc.samples(),
        ste_urad: a.ste_m.iter().map(|d| d / rb1 * 1e6).collect(),
        ste_peak_to_peak_urad: a.ste_peak_to_peak_m() / rb1 * 1e6,
        two_pair_loaded_fraction: a.loaded_fraction(2),
        one_pair_loaded_fraction: a.loaded_fraction(1),
        mean_effective_stiffness_n_per_m: a.effective_stiffness_n_per_m.iter().sum::<f64>()
            / a.effective_stiffness_n_per_m.len() as f64,
        max_contact_pressure_mpa: max_p * 1e-6,
        contact_pressure: pressure.iter().map(Pressure::from).collect(),
        wear_cycles,
        wear_coefficient_m2_per_n: config.wear.wear_coefficient_m2_per_n,
        max_wear_depth_um: [wear_max(0), wear_max(1)],
        backlash_um: backlash::backlash_m(config, &mc.pair) * 1e6,
        reference_length_um: backlash::reference_length_m(config)? * 1e6,
    })
}

/// Wear profiles at each of `cycles` (ascending) in one wear run; `None` for 0 cycles or no wear.
pub fn wear_states(config: &Config, cycles: &[f64]) -> Result<Vec<Option<[ToothWear; 2]>>> {
    let max = cycles.iter().copied().fold(0.0, f64::max);
    if max <= 0.0 || config.wear.wear_coefficient_m2_per_n == 0.0 {
        return Ok(cycles.iter().map(|_| None).collect());
    }
    let pair = crate::gear::GearPair::new(config)?;
    let hist = run_history(config, max, config.wear.steps, cycles)?;
    Ok(cycles
        .iter()
        .map(|&n| {
            if n <= 0.0 {
                return None;
            }
            hist.snapshots
                .iter()
                .find(|s| s.cycles == n)
                .map(|s| tooth_wear(&pair, &s.state))
        })
        .collect())
}
