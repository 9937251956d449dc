//! The TOML configuration: every field optional, the study's Table 1 as the default.
//!
//! Sections: `[gear]` (with `[gear.driving]` and `[gear.driven]`), `[material]`, `[operating]`,
//! `[stiffness]`, `[wear]` and `[dynamics]`. Unknown keys are rejected. User units at this edge
//! (mm, GPa, rpm, N m); the physics converts to SI. The format is described in `docs/config.md`;
//! `gearwear config` prints the full default with a comment per field, and that text parses back
//! to [`Config::default`].

pub mod dynamics;
pub mod lubricant;
pub mod mdof;
pub mod param;

use crate::error::{check_positive, check_range, Error, Result};
use dynamics::DynamicsConfig;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The whole configuration.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct Config {
    /// Gear pair geometry (study, Table 1).
    pub gear: GearPairConfig,
    /// Material of both gears.
    pub material: MaterialConfig,
    /// Operating point: torque and speed.
    pub operating: OperatingConfig,
    /// Numerical resolution of the mesh-stiffness computation.
    pub stiffness: StiffnessConfig,
    /// Archard wear model.
    pub wear: WearConfig,
    /// Nondimensional dynamics and integration settings.
    pub dynamics: DynamicsConfig,
    /// Bearings, shafts and extra inertias of the multi-degree-of-freedom model (`--model mdof`).
    pub mdof: mdof::MdofConfig,
    /// `[lubricant]`: the oil and its temperature (`gearwear tribology`, the `lambda` wear law);
    /// absent: no lubrication model, every other result unchanged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lubricant: Option<lubricant::LubricantConfig>,
    /// `[duty_cycle]`: variable loading as bins of torque and speed (`gearwear wear`'s
    /// quasi-static run, [`crate::wear::duty_cycle`]); absent: the constant `[operating]` load,
    /// every result unchanged.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub duty_cycle: Option<DutyCycleConfig>,
}

/// `[duty_cycle]`: a load spectrum of bins `[[duty_cycle.bin]]` and how they are run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DutyCycleConfig {
    /// `mixed` (the bins interleaved finely: every wear step advances every bin by its share)
    /// or `sequence` (the bins one after another in the given order).
    #[serde(default)]
    pub mode: DutyCycleMode,
    /// `sequence`: how many times the whole sequence is run over the wear run (>= 1; `mixed`
    /// takes only 1).
    #[serde(default = "one_u64")]
    pub repeat: u64,
    /// The bins, in order (or none, with `csv`).
    #[serde(default)]
    pub bin: Vec<DutyBinConfig>,
    /// A CSV file instead of `[[duty_cycle.bin]]` (relative to the configuration file): a ready
    /// table of bins (`torque_nm, driven_speed_rpm, share` or `cycles`, optional
    /// `oil_temperature_c`) or a time series (`time_s, torque_nm, driven_speed_rpm`) binned
    /// by time at level on `torque_edges_nm` (and `speed_edges_rpm`)
    /// ([`crate::wear::duty_cycle_csv`]).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub csv: Option<std::path::PathBuf>,
    /// Time series: the torque bins' edges, N m, ascending (at least two).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub torque_edges_nm: Option<Vec<f64>>,
    /// Time series: the speed bins' edges, rpm, ascending (default: one bin over all speeds).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub speed_edges_rpm: Option<Vec<f64>>,
    /// Time series: the longest time step accepted, s (default 10 x the median step); a longer
    /// one is a gap in the record.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub max_time_step_s: Option<f64>,
}

fn one_u64() -> u64 {
    1
}

impl Default for DutyCycleConfig {
    fn default() -> Self {
        DutyCycleConfig {
            mode: DutyCycleMode::Mixed,
            repeat: 1,
            bin: Vec::new(),
            csv: None,
            torque_edges_nm: None,
            speed_edges_rpm: None,
            max_time_step_s: None,
        }
    }
}

/// `[duty_cycle] mode`.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum DutyCycleMode {
    /// Bins interleaved finely (the default).
    #[default]
    Mixed,
    /// Bins in the given order, the sequence repeated `repeat` times.
    Sequence,
}

/// `[[duty_cycle.bin]]`: one load level. Either `share` (of the run's load cycles) or `cycles`
/// (per pass of the sequence), the same in every bin.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct DutyBinConfig {
    /// Torque on the driving gear, N m.
    pub torque_nm: f64,
    /// Speed of the driven gear, rpm.
    pub driven_speed_rpm: f64,
    /// Share of the run's load cycles (driven-gear revolutions) in [0, 1]; the bins' shares
    /// sum to 1 within 1e-9.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub share: Option<f64>,
    /// Load cycles (driven-gear revolutions) of this bin per pass of the duty cycle, >= 0.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub cycles: Option<f64>,
    /// Oil temperature of this bin, degC (needs `[lubricant]`; default its
    /// `oil_temperature_c`).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub oil_temperature_c: Option<f64>,
}

/// How far the bins' shares may miss 1.
pub const DUTY_SHARE_SUM_TOL: f64 = 1e-9;
/// Most segments (bins times repeats) of a `sequence` duty cycle.
pub const MAX_DUTY_SEGMENTS: u64 = 100_000;

impl DutyCycleConfig {
    /// Each bin's share of the load cycles (from `share`, or `cycles` over their sum).
    pub fn shares(&self) -> Vec<f64> {
        let total: f64 = self.bin.iter().filter_map(|b| b.cycles).sum();
        self.bin
            .iter()
            .map(|b| b.share.unwrap_or_else(|| b.cycles.unwrap_or(0.0) / total))
            .collect()
    }

    /// The run's total load cycles the bins fix (`repeat` times the sum of their `cycles`);
    /// `None` when they give shares.
    pub fn total_cycles(&self) -> Option<f64> {
        if self.bin.first().is_some_and(|b| b.cycles.is_some()) {
            Some(self.repeat as f64 * self.bin.iter().filter_map(|b| b.cycles).sum::<f64>())
        } else {
            None
        }
    }
}

impl Section for DutyCycleConfig {
    fn validate(&self, at: &str) -> Result<()> {
        if let Some(p) = &self.csv {
            if !self.bin.is_empty() {
                return Err(Error::invalid(
                    format!("{at}.csv"),
                    format!("\"{}\"", p.display()),
                    "absent with [[duty_cycle.bin]] (the bins come from one or the other)",
                ));
            }
            for (k, e, lo) in [
                ("torque_edges_nm", &self.torque_edges_nm, 0.0),
                ("speed_edges_rpm", &self.speed_edges_rpm, 0.0),
            ] {
                if let Some(e) = e {
                    let ok = e.len() >= 2
                        && e.iter().all(|v| v.is_finite() && *v >= lo)
                        && e.windows(2).all(|w| w[1] > w[0]);
                    if !ok {
                        return Err(Error::invalid(
                            format!("{at}.{k}"),
                            format!("{e:?}"),
                            "at least two finite edges >= 0, strictly ascending",
                        ));
                    }
                }
            }
            if let Some(m) = self.max_time_step_s {
                check_positive(&format!("{at}.max_time_step_s"), m)?;
            }
            // The bins are checked once the file is read.
            return Ok(());
        }
        for (k, set) in [
            ("torque_edges_nm", self.torque_edges_nm.is_some()),
            ("speed_edges_rpm", self.speed_edges_rpm.is_some()),
            ("max_time_step_s", self.max_time_step_s.is_some()),
        ] {
            if set {
                return Err(Error::invalid(
                    format!("{at}.{k}"),
                    "set",
                    "only with duty_cycle.csv (a time series to bin)",
                ));
            }
        }
        if self.bin.is_empty() {
            return Err(Error::invalid(
                format!("{at}.bin"),
                "none",
                "at least one [[duty_cycle.bin]], or duty_cycle.csv",
            ));
        }
        if self.repeat == 0 || self.repeat > MAX_DUTY_SEGMENTS {
            return Err(Error::invalid(
                format!("{at}.repeat"),
                self.repeat,
                format!("integer in [1, {MAX_DUTY_SEGMENTS}]"),
            ));
        }
        if self.mode == DutyCycleMode::Mixed && self.repeat != 1 {
            return Err(Error::invalid(
                format!("{at}.repeat"),
                self.repeat,
                "1 with mode = \"mixed\" (repeat applies to mode = \"sequence\")",
            ));
        }
        if self.mode == DutyCycleMode::Sequence
            && self.repeat * self.bin.len() as u64 > MAX_DUTY_SEGMENTS
        {
            return Err(Error::invalid(
                format!("{at}.repeat"),
                self.repeat,
                format!("at most {MAX_DUTY_SEGMENTS} bins x repeat in all"),
            ));
        }
        let by_cycles = self.bin[0].cycles.is_some();
        for (i, b) in self.bin.iter().enumerate() {
            let f = |k: &str| format!("{at}.bin[{}].{k}", i + 1);
            check_range(&f("torque_nm"), b.torque_nm, 1e-6, 1e7)?;
            check_range(&f("driven_speed_rpm"), b.driven_speed_rpm, 1e-6, 1e6)?;
            match (b.share, b.cycles) {
                (Some(_), Some(_)) | (None, None) => {
                    return Err(Error::invalid(
                        f("share"),
                        format!("share = {:?}, cycles = {:?}", b.share, b.cycles),
                        "exactly one of share and cycles",
                    ))
                }
                (Some(s), None) => {
                    if by_cycles {
                        return Err(Error::invalid(
                            f("share"),
                            s,
                            "cycles, as in bin[1] (every bin gives share, or every bin cycles)",
                        ));
                    }
                    check_range(&f("share"), s, 0.0, 1.0)?;
                }
                (None, Some(n)) => {
                    if !by_cycles {
                        return Err(Error::invalid(
                            f("cycles"),
                            n,
                            "share, as in bin[1] (every bin gives share, or every bin cycles)",
                        ));
                    }
                    check_range(&f("cycles"), n, 0.0, 1e13)?;
                }
            }
        }
        if by_cycles {
            let total: f64 = self.bin.iter().filter_map(|b| b.cycles).sum();
            if total <= 0.0 || self.repeat as f64 * total > 1e13 {
                return Err(Error::invalid(
                    format!("{at}.bin[*].cycles"),
                    format!("{total:e} in all (x repeat {})", self.repeat),
                    "a total > 0 and at most 1e13 cycles",
                ));
            }
        } else {
            let sum: f64 = self.bin.iter().filter_map(|b| b.share).sum();
            if (sum - 1.0).abs() > DUTY_SHARE_SUM_TOL {
                return Err(Error::invalid(
                    format!("{at}.bin[*].share"),
                    format!("{sum:?} in all"),
                    format!("shares summing to 1 within {DUTY_SHARE_SUM_TOL:e}"),
                ));
            }
        }
        Ok(())
    }
}

/// `[gear]`: the pair's common data and the two gears. A field missing from
/// `[gear.driving]` or `[gear.driven]` takes the study's value for *that* gear.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(from = "GearPairRaw")]
pub struct GearPairConfig {
    /// Module, mm (study: 3.25).
    pub module_mm: f64,
    /// Standard (cutter) pressure angle, degrees (study: 20).
    pub pressure_angle_deg: f64,
    /// Face width, mm (study: 20).
    pub face_width_mm: f64,
    /// The driving gear (study: 32 teeth, x = -0.19).
    pub driving: GearConfig,
    /// The driven gear (study: 25 teeth, x = -0.14).
    pub driven: GearConfig,
}

/// `[gear]` as written, every field optional.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
struct GearPairRaw {
    module_mm: Option<f64>,
    pressure_angle_deg: Option<f64>,
    face_width_mm: Option<f64>,
    driving: GearRaw,
    driven: GearRaw,
}

/// `[gear.driving]` / `[gear.driven]` as written.
#[derive(Debug, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
struct GearRaw {
    teeth: Option<i64>,
    profile_shift: Option<f64>,
    addendum_coefficient: Option<f64>,
    dedendum_coefficient: Option<f64>,
    bore_radius_mm: Option<f64>,
    modification: Option<ModificationConfig>,
    roughness_ra_um: Option<f64>,
    roughness_rq_um: Option<f64>,
}

impl GearRaw {
    fn over(self, d: GearConfig) -> GearConfig {
        GearConfig {
            teeth: self.teeth.unwrap_or(d.teeth),
            profile_shift: self.profile_shift.unwrap_or(d.profile_shift),
            addendum_coefficient: self.addendum_coefficient.unwrap_or(d.addendum_coefficient),
            dedendum_coefficient: self.dedendum_coefficient.unwrap_or(d.dedendum_coefficient),
            bore_radius_mm: self.bore_radius_mm.unwrap_or(d.bore_radius_mm),
            modification: self.modification.unwrap_or(d.modification),
            roughness_ra_um: self.roughness_ra_um.or(d.roughness_ra_um),
            roughness_rq_um: self.roughness_rq_um.or(d.roughness_rq_um),
        }
    }
}

impl From<GearPairRaw> for GearPairConfig {
    fn from(r: GearPairRaw) -> Self {
        let d = GearPairConfig::default();
        GearPairConfig {
            module_mm: r.module_mm.unwrap_or(d.module_mm),
            pressure_angle_deg: r.pressure_angle_deg.unwrap_or(d.pressure_angle_deg),
            face_width_mm: r.face_width_mm.unwrap_or(d.face_width_mm),
            driving: r.driving.over(d.driving),
            driven: r.driven.over(d.driven),
        }
    }
}

/// `[gear.driving]` / `[gear.driven]`: one gear.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct GearConfig {
    /// Number of teeth.
    pub teeth: i64,
    /// Profile shift coefficient `x` (dimensionless, in modules).
    pub profile_shift: f64,
    /// Addendum coefficient `ha*` (study: 1.35, the HCR long addendum).
    pub addendum_coefficient: f64,
    /// Dedendum coefficient `hf*` (study: not given; `ha* + 0.25`, the standard clearance).
    pub dedendum_coefficient: f64,
    /// Bore (shaft) radius, mm: the inner radius of the rim in Sainsot's fillet-foundation
    /// formula (study: not given; about half the root radius).
    pub bore_radius_mm: f64,
    /// `[gear.<name>.modification]`: profile modifications (tip and root relief) and an optional
    /// measured profile of this gear's driving flank (default: none, the pure involute).
    pub modification: ModificationConfig,
    /// Flank roughness Ra (arithmetic mean), um, for the lubricated contact (absent: 0.5 um,
    /// [`crate::lubrication::DEFAULT_ROUGHNESS_RA_UM`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roughness_ra_um: Option<f64>,
    /// Flank roughness Rq (root mean square), um (absent: `sqrt(pi / 2) Ra`, the Gaussian
    /// surface's ratio).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub roughness_rq_um: Option<f64>,
}

/// Shape of a relief between its start diameter and the tip (root) circle, in roll length
/// (ISO 21771: profile modifications are specified along the roll length `L_y`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum ReliefShape {
    /// Linear in roll length (ISO 21771 "linear tip relief").
    #[default]
    Linear,
    /// Quadratic in roll length, tangent to the involute at the start (ISO 21771 "arc-like"
    /// relief, here as a parabola).
    Parabolic,
}

impl ReliefShape {
    /// The TOML name (`linear`, `parabolic`).
    pub fn name(&self) -> &'static str {
        match self {
            ReliefShape::Linear => "linear",
            ReliefShape::Parabolic => "parabolic",
        }
    }
}

/// `[gear.driving.modification]` / `[gear.driven.modification]`: the deviation of the flank
/// from the involute that the designer puts there (physics.md §8). Every field is optional; the
/// default is no modification. Amounts are normal to the profile (along the line of action).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize, Default)]
#[serde(deny_unknown_fields, default)]
pub struct ModificationConfig {
    /// Tip relief `C_a` at the tip circle, um (0: none).
    pub tip_relief_um: f64,
    /// Diameter where the tip relief starts (zero relief there), mm; required when
    /// `tip_relief_um > 0`; within the active profile `[d_start, d_tip)`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub tip_relief_start_diameter_mm: Option<f64>,
    /// Root relief `C_f` at the start of the active profile, um (0: none).
    pub root_relief_um: f64,
    /// Diameter where the root relief starts (zero relief there), mm; required when
    /// `root_relief_um > 0`; within the active profile `(d_start, d_tip]`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub root_relief_start_diameter_mm: Option<f64>,
    /// Shape of both reliefs in roll length: `linear` or `parabolic`.
    pub shape: ReliefShape,
    /// Measured profile deviation, a CSV file (`diameter_mm` or `roll_angle_deg`, and
    /// `deviation_um`; docs/config.md). A relative path is taken relative to the
    /// configuration file.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub measured_profile_csv: Option<std::path::PathBuf>,
}

impl ModificationConfig {
    /// Whether this is the pure involute (no relief, no measured profile).
    pub fn is_none(&self) -> bool {
        self.tip_relief_um == 0.0
            && self.root_relief_um == 0.0
            && self.measured_profile_csv.is_none()
    }
}

/// `[material]`: both gears are of the same steel.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MaterialConfig {
    /// Young's modulus, GPa (study: 206).
    pub youngs_modulus_gpa: f64,
    /// Poisson's ratio (study: 0.3).
    pub poisson_ratio: f64,
    /// Thermal conductivity `[driving, driven]`, W/(m K), for the flash temperature (absent:
    /// steel, [`crate::lubrication::STEEL_THERMAL_CONDUCTIVITY_W_PER_M_K`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thermal_conductivity_w_per_m_k: Option<[f64; 2]>,
    /// Density `[driving, driven]`, kg/m^3 (absent: steel, 7850).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_kg_per_m3: Option<[f64; 2]>,
    /// Specific heat `[driving, driven]`, J/(kg K) (absent: steel, 460).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub specific_heat_j_per_kg_k: Option<[f64; 2]>,
}

/// `[operating]`: the load and speed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct OperatingConfig {
    /// Torque on the driving gear, N m (study: 50; the study does not say on which gear).
    pub torque_nm: f64,
    /// Speed of the driven gear, rpm (study: 600).
    pub driven_speed_rpm: f64,
    /// Total backlash along the line of action, um (`None`: the minimum backlash of ISO/TR
    /// 10064-2 / AGMA 2002-B88 for the pair, [`crate::gear::backlash::minimum_backlash_m`];
    /// 135.5 um for the study's pair). With the `[dynamics] backlash` `b` it fixes the
    /// reference length `l = (backlash / 2) / b` ([`crate::gear::backlash::reference_length_m`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub backlash_um: Option<f64>,
}

/// `[stiffness]`: resolution of the mesh-stiffness computation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct StiffnessConfig {
    /// Samples of the mesh stiffness per mesh period (contact positions per base pitch).
    pub samples_per_period: usize,
    /// Gauss-Legendre panels (8 nodes each) per segment of the tooth-profile integrals.
    pub quadrature_panels: usize,
}

/// `[wear]`: Archard's law by single-point observation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct WearConfig {
    /// Archard dimensional wear coefficient `k_w`, m^2/N (wear depth = k_w x pressure x sliding
    /// distance). Default: calibrated to the study's 1.26 % stiffness reduction at 1e7 cycles.
    pub wear_coefficient_m2_per_n: f64,
    /// Profile updates `K` over a wear run: the profile, load sharing and stiffness are
    /// recomputed every `N / K` cycles.
    pub steps: usize,
    /// Cycles of a wear run when the command line gives none (load cycles of a driven-gear tooth,
    /// i.e. revolutions of the driven gear).
    pub cycles: f64,
    /// The local wear coefficient's law: `archard` (constant `k_w`, the default) or `lambda`
    /// (`k(lambda)` from the local specific film thickness, [`crate::wear::law`]; needs
    /// `[lubricant]`).
    #[serde(skip_serializing_if = "WearLawName::is_archard")]
    pub law: WearLawName,
    /// `lambda` law: lambda_1, at and below which `k = k_w` (boundary; default 1.0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub boundary_lambda: Option<f64>,
    /// `lambda` law: lambda_2, at and above which `k = k_full_film` (default 3.0).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub full_film_lambda: Option<f64>,
    /// `lambda` law: the full-film wear coefficient, m^2/N (default `k_w / 100`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub full_film_wear_coefficient_m2_per_n: Option<f64>,
    /// `lambda` law: a user table `[[lambda, k_m2_per_n], ...]` (lambda ascending, k > 0),
    /// log-linear between its rows and constant beyond them; replaces the three keys above.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lambda_table: Option<Vec<[f64; 2]>>,
}

/// `[wear] law`: how the local wear coefficient is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum WearLawName {
    /// Archard with the constant `wear_coefficient_m2_per_n` (the study's model).
    #[default]
    Archard,
    /// `k(lambda)`: boundary to full film with the local specific film thickness.
    Lambda,
}

impl WearLawName {
    /// Whether this is the default `archard` (not written out).
    pub fn is_archard(&self) -> bool {
        *self == WearLawName::Archard
    }
}

/// The wear coefficient calibrated to the study's 1.26 % reduction of the mean mesh stiffness
/// at 1e7 cycles with all other defaults (`gearwear wear --calibrate-reduction 1.26 --at 1e7`);
/// a test recalibrates and checks it.
pub const CALIBRATED_WEAR_COEFFICIENT_M2_PER_N: f64 = 5.636_551e-16;

impl Default for GearPairConfig {
    fn default() -> Self {
        GearPairConfig {
            module_mm: 3.25,
            pressure_angle_deg: 20.0,
            face_width_mm: 20.0,
            driving: GearConfig {
                teeth: 32,
                profile_shift: -0.19,
                bore_radius_mm: 23.0,
                ..GearConfig::default()
            },
            driven: GearConfig {
                teeth: 25,
                profile_shift: -0.14,
                bore_radius_mm: 17.5,
                ..GearConfig::default()
            },
        }
    }
}

impl Default for GearConfig {
    fn default() -> Self {
        GearConfig {
            teeth: 32,
            profile_shift: 0.0,
            addendum_coefficient: 1.35,
            dedendum_coefficient: 1.6,
            bore_radius_mm: 23.0,
            modification: ModificationConfig::default(),
            roughness_ra_um: None,
            roughness_rq_um: None,
        }
    }
}

impl Default for MaterialConfig {
    fn default() -> Self {
        MaterialConfig {
            youngs_modulus_gpa: 206.0,
            poisson_ratio: 0.3,
            thermal_conductivity_w_per_m_k: None,
            density_kg_per_m3: None,
            specific_heat_j_per_kg_k: None,
        }
    }
}

impl Default for OperatingConfig {
    fn default() -> Self {
        OperatingConfig {
            torque_nm: 50.0,
            driven_speed_rpm: 600.0,
            backlash_um: None,
        }
    }
}

impl Default for StiffnessConfig {
    fn default() -> Self {
        StiffnessConfig {
            samples_per_period: 512,
            quadrature_panels: 4,
        }
    }
}

impl Default for WearConfig {
    fn default() -> Self {
        WearConfig {
            wear_coefficient_m2_per_n: CALIBRATED_WEAR_COEFFICIENT_M2_PER_N,
            steps: 50,
            cycles: 1.0e7,
            law: WearLawName::Archard,
            boundary_lambda: None,
            full_film_lambda: None,
            full_film_wear_coefficient_m2_per_n: None,
            lambda_table: None,
        }
    }
}

/// Smallest tooth count accepted.
pub const MIN_TEETH: i64 = 8;
/// Largest tooth count accepted.
pub const MAX_TEETH: i64 = 1000;

impl Config {
    /// Load a configuration file; `None` gives the default (the study). Validated.
    pub fn load(path: Option<&Path>) -> Result<Config> {
        match path {
            None => Ok(Config::default()),
            Some(p) => {
                let text = std::fs::read_to_string(p).map_err(|e| Error::io(p, e))?;
                Self::parse(&text, p)
            }
        }
    }

    /// Parse and validate TOML text (missing fields take their defaults).
    pub fn from_toml_str(text: &str) -> Result<Config> {
        Self::parse(text, Path::new("<config>"))
    }

    fn parse(text: &str, path: &Path) -> Result<Config> {
        let mut cfg: Config = toml::from_str(text).map_err(|e| Error::Parse {
            path: path.to_path_buf(),
            message: e.to_string().trim_end().to_string(),
        })?;
        // A measured-profile or duty-cycle file is named relative to the configuration file.
        if let Some(dir) = path.parent() {
            if let Some(f) = cfg.duty_cycle.as_mut().and_then(|d| d.csv.as_mut()) {
                if f.is_relative() && !dir.as_os_str().is_empty() {
                    *f = dir.join(&*f);
                }
            }
            for gc in [&mut cfg.gear.driving, &mut cfg.gear.driven] {
                if let Some(f) = gc.modification.measured_profile_csv.as_mut() {
                    if f.is_relative() && !dir.as_os_str().is_empty() {
                        *f = dir.join(&*f);
                    }
                }
            }
        }
        cfg.validate()?;
        Ok(cfg)
    }

    /// Check every field's range (not the gear design; that is [`crate::gear::GearPair::new`]).
    /// Every section is checked, for every command, and an error names the file's key
    /// (`dynamics.load`). Each section has its own check ([`Section::validate`]), so a new
    /// section adds one line here.
    pub fn validate(&self) -> Result<()> {
        self.gear.validate("gear")?;
        self.material.validate("material")?;
        self.operating.validate("operating")?;
        self.stiffness.validate("stiffness")?;
        self.wear.validate("wear")?;
        self.dynamics.validate("dynamics")?;
        self.mdof.validate()?;
        lubricant::validate_config(self)?;
        if let Some(d) = &self.duty_cycle {
            d.validate("duty_cycle")?;
            for (i, b) in d.bin.iter().enumerate() {
                if b.oil_temperature_c.is_some() && self.lubricant.is_none() {
                    return Err(Error::invalid(
                        format!("duty_cycle.bin[{}].oil_temperature_c", i + 1),
                        b.oil_temperature_c.unwrap_or(f64::NAN),
                        "absent without [lubricant] (an oil temperature needs an oil)",
                    ));
                }
            }
        }
        Ok(())
    }
}

/// One section of the configuration that checks its own fields; `at` is the section's key
/// (`gear`, `dynamics`), so that every error names the file's key (`dynamics.load`).
pub trait Section {
    /// Check every field of the section.
    fn validate(&self, at: &str) -> Result<()>;
}

impl Section for GearPairConfig {
    fn validate(&self, at: &str) -> Result<()> {
        let g = self;
        check_range(&format!("{at}.module_mm"), g.module_mm, 0.05, 100.0)?;
        check_range(
            &format!("{at}.pressure_angle_deg"),
            g.pressure_angle_deg,
            10.0,
            35.0,
        )?;
        check_range(&format!("{at}.face_width_mm"), g.face_width_mm, 0.1, 5000.0)?;
        g.driving.validate(&format!("{at}.driving"))?;
        g.driven.validate(&format!("{at}.driven"))
    }
}

impl Section for GearConfig {
    fn validate(&self, at: &str) -> Result<()> {
        let gc = self;
        let f = |k: &str| format!("{at}.{k}");
        if gc.teeth < MIN_TEETH || gc.teeth > MAX_TEETH {
            return Err(Error::invalid(
                f("teeth"),
                gc.teeth,
                format!("integer in [{MIN_TEETH}, {MAX_TEETH}]"),
            ));
        }
        check_range(&f("profile_shift"), gc.profile_shift, -1.5, 1.5)?;
        check_range(
            &f("addendum_coefficient"),
            gc.addendum_coefficient,
            0.5,
            2.0,
        )?;
        check_range(
            &f("dedendum_coefficient"),
            gc.dedendum_coefficient,
            gc.addendum_coefficient.min(2.5),
            2.5,
        )
        .map_err(|_| {
            Error::invalid(
                f("dedendum_coefficient"),
                gc.dedendum_coefficient,
                format!(
                    "[addendum_coefficient = {}, 2.5] and finite",
                    gc.addendum_coefficient
                ),
            )
        })?;
        // The rim ratio r_f / r_bore is checked against the fillet-foundation formula's range
        // with the geometry (crate::gear::validity), where the root radius is known.
        check_positive(&f("bore_radius_mm"), gc.bore_radius_mm)?;
        let md = &gc.modification;
        let fm = |k: &str| format!("{at}.modification.{k}");
        check_range(&fm("tip_relief_um"), md.tip_relief_um, 0.0, 1000.0)?;
        check_range(&fm("root_relief_um"), md.root_relief_um, 0.0, 1000.0)?;
        for (key, amount, start) in [
            (
                "tip_relief_start_diameter_mm",
                md.tip_relief_um,
                md.tip_relief_start_diameter_mm,
            ),
            (
                "root_relief_start_diameter_mm",
                md.root_relief_um,
                md.root_relief_start_diameter_mm,
            ),
        ] {
            match start {
                Some(d) => {
                    check_positive(&fm(key), d)?;
                }
                None if amount > 0.0 => {
                    return Err(Error::invalid(
                        fm(key),
                        "missing",
                        "a diameter in mm on the active profile (required when the relief \
                         amount is > 0)",
                    ));
                }
                None => {}
            }
        }
        Ok(())
    }
}

impl Section for MaterialConfig {
    fn validate(&self, at: &str) -> Result<()> {
        check_range(
            &format!("{at}.youngs_modulus_gpa"),
            self.youngs_modulus_gpa,
            1.0,
            2000.0,
        )?;
        let nu = self.poisson_ratio;
        if !(nu.is_finite() && nu > 0.0 && nu < 0.5) {
            return Err(Error::invalid(
                format!("{at}.poisson_ratio"),
                nu,
                "(0, 0.5)",
            ));
        }
        Ok(())
    }
}

impl Section for OperatingConfig {
    fn validate(&self, at: &str) -> Result<()> {
        check_range(&format!("{at}.torque_nm"), self.torque_nm, 1e-6, 1e7)?;
        check_range(
            &format!("{at}.driven_speed_rpm"),
            self.driven_speed_rpm,
            1e-6,
            1e6,
        )?;
        if let Some(b) = self.backlash_um {
            // The lower bound keeps the reference length l = (backlash / 2) / b, and every
            // figure divided by it (F_m, the deviations), finite: a nanometre of backlash is
            // already far below any gear's.
            if !(b.is_finite() && (1e-3..=10_000.0).contains(&b)) {
                return Err(Error::invalid(
                    format!("{at}.backlash_um"),
                    b,
                    "[0.001, 10000] um (a backlash <= 0 leaves no reference length)",
                ));
            }
        }
        Ok(())
    }
}

impl Section for StiffnessConfig {
    fn validate(&self, at: &str) -> Result<()> {
        if !(16..=16384).contains(&self.samples_per_period) {
            return Err(Error::invalid(
                format!("{at}.samples_per_period"),
                self.samples_per_period,
                "integer in [16, 16384]",
            ));
        }
        if !(1..=64).contains(&self.quadrature_panels) {
            return Err(Error::invalid(
                format!("{at}.quadrature_panels"),
                self.quadrature_panels,
                "integer in [1, 64]",
            ));
        }
        Ok(())
    }
}

impl Section for WearConfig {
    fn validate(&self, at: &str) -> Result<()> {
        let k = &format!("{at}.wear_coefficient_m2_per_n");
        crate::error::check_non_negative(k, self.wear_coefficient_m2_per_n)?;
        if self.wear_coefficient_m2_per_n > 1e-10 {
            return Err(Error::invalid(
                k,
                self.wear_coefficient_m2_per_n,
                "[0, 1e-10]",
            ));
        }
        if !(1..=100_000).contains(&self.steps) {
            return Err(Error::invalid(
                format!("{at}.steps"),
                self.steps,
                "integer in [1, 100000]",
            ));
        }
        check_range(&format!("{at}.cycles"), self.cycles, 0.0, 1e13)?;
        Ok(())
    }
}

/// Largest number of Fourier harmonics of the gear stiffness (as `simulate` accepts).
pub const MAX_HARMONICS: usize = 1000;

impl Section for DynamicsConfig {
    fn validate(&self, at: &str) -> Result<()> {
        use crate::config::param::Param;
        let d = self;
        // The model parameters' domains are the one table in `ensemble::param`.
        for (p, v) in [
            (Param::Load, d.load),
            (Param::Damping, d.damping),
            (Param::Fh, d.fh),
            (Param::Omega, d.omega),
            (Param::Backlash, d.backlash),
            (Param::X0, d.x0),
            (Param::V0, d.v0),
            (Param::FrictionCoefficient, d.friction_coefficient),
        ] {
            p.check(&format!("{at}.{}", p.name()), v)?;
        }
        check_range(&format!("{at}.psi_rad"), d.psi_rad, -1e3, 1e3)?;
        let (lo, hi) = dynamics::STEPS_PER_PERIOD_RANGE;
        if !(lo..=hi).contains(&d.steps_per_period) {
            return Err(Error::invalid(
                format!("{at}.steps_per_period"),
                d.steps_per_period,
                format!("integer in [{lo}, {hi}]"),
            ));
        }
        if d.periods == 0 {
            return Err(Error::invalid(format!("{at}.periods"), 0, "integer >= 1"));
        }
        if d.transient >= d.periods {
            return Err(Error::invalid(
                format!("{at}.transient"),
                d.transient,
                format!("< {at}.periods ({})", d.periods),
            ));
        }
        if !(1..=MAX_HARMONICS).contains(&d.harmonics) {
            return Err(Error::invalid(
                format!("{at}.harmonics"),
                d.harmonics,
                format!("integer in [1, {MAX_HARMONICS}]"),
            ));
        }
        Ok(())
    }
}

/// A float as TOML text that reads back to the same value (always with a decimal point or an
/// exponent, so it parses as a float).
pub(crate) fn toml_float(v: f64) -> String {
    // TOML spells the specials `nan`, `inf`, `-inf` (validation refuses them anyway).
    if v.is_nan() {
        return "nan".into();
    }
    if v.is_infinite() {
        return if v > 0.0 { "inf" } else { "-inf" }.into();
    }
    let s = format!("{v:?}");
    if s.contains('.') || s.contains('e') {
        s
    } else {
        format!("{s}.0")
    }
}
