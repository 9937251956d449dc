//! `[lubricant]`, the thermal keys of `[material]`, the roughness keys of `[gear.<name>]` and
//! the `lambda` wear law's keys of `[wear]`: their types, checks and commented TOML.

use crate::config::{toml_float, Config, GearConfig, MaterialConfig, WearConfig, WearLawName};
use crate::error::{check_positive, check_range, Error, Result};
use serde::{Deserialize, Serialize};

/// Highest oil temperature accepted, degC (mineral and PAO gear oils oxidise fast above it,
/// and the ASTM D341 fit is extrapolated beyond 100 degC).
pub const MAX_OIL_TEMPERATURE_C: f64 = 200.0;

/// Base oil of a lubricant: what sets the defaults of the friction's lubricant factor, the
/// pressure-viscosity correlation, the pour point, the density and the conductivity.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum BaseOil {
    /// Mineral (paraffinic) oil.
    Mineral,
    /// Polyalphaolefin (synthetic).
    Pao,
}

impl BaseOil {
    /// The TOML name.
    pub fn name(&self) -> &'static str {
        match self {
            BaseOil::Mineral => "mineral",
            BaseOil::Pao => "pao",
        }
    }
}

/// How the friction coefficient along the path is found.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "kebab-case")]
pub enum FrictionLaw {
    /// Schlenk's mean value (ISO/TR 14179-2), the same everywhere on the path.
    #[default]
    Schlenk,
    /// The mean value of ISO/TR 13989-1 (ISO/TS 6336-20's flash-temperature method).
    IsoTr13989,
    /// A local mixed-lubrication value from the local lambda
    /// ([`crate::lubrication::friction::mixed_friction`]).
    Mixed,
    /// The user's `friction_coefficient`.
    Constant,
}

impl FrictionLaw {
    /// The TOML name.
    pub fn name(&self) -> &'static str {
        match self {
            FrictionLaw::Schlenk => "schlenk",
            FrictionLaw::IsoTr13989 => "iso-tr-13989",
            FrictionLaw::Mixed => "mixed",
            FrictionLaw::Constant => "constant",
        }
    }
}

/// `[lubricant]`: the oil, its temperature and the friction law. The oil is one of (first
/// given wins): `nu40_mm2_s` with `nu100_mm2_s`; `viscosity_grade` (a mineral oil of the
/// built-in table, or a PAO with `base = "pao"`); `oil`, a built-in name
/// ([`BUILT_IN_OILS`]).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct LubricantConfig {
    /// A built-in oil by name (`mineral-vg100`, `mineral-vg150`, `mineral-vg220`,
    /// `mineral-vg320`, `pao-vg150`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oil: Option<String>,
    /// ISO 3448 viscosity grade (VG) of a built-in oil of `base`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub viscosity_grade: Option<u32>,
    /// Base oil, `mineral` or `pao` (default: the built-in oil's, else mineral).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub base: Option<BaseOil>,
    /// Kinematic viscosity at 40 degC, mm^2/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nu40_mm2_s: Option<f64>,
    /// Kinematic viscosity at 100 degC, mm^2/s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub nu100_mm2_s: Option<f64>,
    /// Density at 15 degC, kg/m^3 (default: the built-in oil's, else 880 mineral, 850 PAO).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub density_15c_kg_per_m3: Option<f64>,
    /// Pressure-viscosity coefficient alpha at the oil temperature, 1/GPa (default: the
    /// correlation of [`crate::lubrication::oil::Oil::pressure_viscosity_per_pa`]).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pressure_viscosity_per_gpa: Option<f64>,
    /// Thermal conductivity of the oil, W/(m K) (default 0.13 mineral, 0.15 PAO).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub thermal_conductivity_w_per_m_k: Option<f64>,
    /// Pour point, degC: the lowest oil temperature accepted (default -9 mineral, -45 PAO).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub pour_point_c: Option<f64>,
    /// Oil (inlet) temperature, degC; the viscosity of the film is taken at it.
    pub oil_temperature_c: f64,
    /// Bulk temperature of the teeth, degC, to which the flash temperature adds (default:
    /// the oil temperature).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub bulk_temperature_c: Option<f64>,
    /// Scuffing temperature of the oil, degC (optional; compared with the contact
    /// temperature).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scuffing_temperature_c: Option<f64>,
    /// Lubricant factor X_L of the friction correlations (default 1.0 mineral, 0.8 PAO, after
    /// ISO/TR 14179-2).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lubricant_factor: Option<f64>,
    /// Friction law: `schlenk` (default), `iso-tr-13989`, `mixed` or `constant`.
    pub friction: FrictionLaw,
    /// The coefficient of the `constant` law.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub friction_coefficient: Option<f64>,
    /// `mixed` law: boundary friction at lambda <= 1 (default 0.10).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub boundary_friction: Option<f64>,
    /// `mixed` law: full-film (EHL traction) friction at lambda >= 3 (default 0.03).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub full_film_friction: Option<f64>,
}

impl Default for LubricantConfig {
    fn default() -> Self {
        LubricantConfig {
            oil: None,
            viscosity_grade: None,
            base: None,
            nu40_mm2_s: None,
            nu100_mm2_s: None,
            density_15c_kg_per_m3: None,
            pressure_viscosity_per_gpa: None,
            thermal_conductivity_w_per_m_k: None,
            pour_point_c: None,
            oil_temperature_c: 70.0,
            bulk_temperature_c: None,
            scuffing_temperature_c: None,
            lubricant_factor: None,
            friction: FrictionLaw::Schlenk,
            friction_coefficient: None,
            boundary_friction: None,
            full_film_friction: None,
        }
    }
}

/// Default flank roughness Ra, um (ground gears: 0.3 to 0.8 um).
pub const DEFAULT_ROUGHNESS_RA_UM: f64 = 0.5;
/// Steel: thermal conductivity, W/(m K).
pub const STEEL_THERMAL_CONDUCTIVITY_W_PER_M_K: f64 = 45.0;
/// Steel: density, kg/m^3.
pub const STEEL_DENSITY_KG_PER_M3: f64 = 7850.0;
/// Steel: specific heat, J/(kg K).
pub const STEEL_SPECIFIC_HEAT_J_PER_KG_K: f64 = 460.0;

/// Ra and Rq of one gear's flank, m (Rq absent: `sqrt(pi / 2) Ra`, exact for a Gaussian
/// height distribution).
pub fn roughness_m(gc: &GearConfig) -> (f64, f64) {
    let ra = gc.roughness_ra_um.unwrap_or(DEFAULT_ROUGHNESS_RA_UM) * 1e-6;
    let rq = gc
        .roughness_rq_um
        .map_or(ra * (std::f64::consts::PI / 2.0).sqrt(), |r| r * 1e-6);
    (ra, rq)
}

fn validate_material(m: &MaterialConfig) -> Result<()> {
    for (key, v, hi) in [
        (
            "thermal_conductivity_w_per_m_k",
            m.thermal_conductivity_w_per_m_k,
            1000.0,
        ),
        ("density_kg_per_m3", m.density_kg_per_m3, 30_000.0),
        (
            "specific_heat_j_per_kg_k",
            m.specific_heat_j_per_kg_k,
            10_000.0,
        ),
    ] {
        if let Some(pair) = v {
            for (i, x) in pair.iter().enumerate() {
                let field = format!("material.{key}[{i}]");
                check_positive(&field, *x)?;
                check_range(&field, *x, 0.0, hi)?;
            }
        }
    }
    Ok(())
}

fn validate_wear_law(w: &WearConfig, lubricated: bool) -> Result<()> {
    if w.law == WearLawName::Lambda && !lubricated {
        return Err(Error::invalid(
            "wear.law",
            "\"lambda\"",
            "\"archard\", or \"lambda\" with a [lubricant] section (lambda needs the oil)",
        ));
    }
    let (l1, l2) = (
        w.boundary_lambda.unwrap_or(1.0),
        w.full_film_lambda.unwrap_or(3.0),
    );
    check_positive("wear.boundary_lambda", l1)?;
    if !(l2 >= l1 && l2.is_finite()) {
        return Err(Error::invalid(
            "wear.full_film_lambda",
            crate::error::fmt_num(l2),
            format!(">= wear.boundary_lambda ({}) and finite", fmt(l1)),
        ));
    }
    if let Some(k) = w.full_film_wear_coefficient_m2_per_n {
        check_range(
            "wear.full_film_wear_coefficient_m2_per_n",
            k,
            f64::MIN_POSITIVE,
            1e-10,
        )?;
    }
    if let Some(t) = &w.lambda_table {
        if t.is_empty() {
            return Err(Error::invalid(
                "wear.lambda_table",
                "[]",
                "one or more rows [lambda, k_m2_per_n]",
            ));
        }
        for (i, r) in t.iter().enumerate() {
            check_positive(&format!("wear.lambda_table[{i}][0] (lambda)"), r[0])?;
            check_range(
                &format!("wear.lambda_table[{i}][1] (k, m^2/N)"),
                r[1],
                f64::MIN_POSITIVE,
                1e-10,
            )?;
            if i > 0 && r[0] <= t[i - 1][0] {
                return Err(Error::invalid(
                    format!("wear.lambda_table[{i}][0] (lambda)"),
                    r[0],
                    format!("> the previous row's lambda ({})", t[i - 1][0]),
                ));
            }
        }
    }
    Ok(())
}

fn fmt(v: f64) -> String {
    crate::error::fmt_num(v)
}

/// The roughness lines of a `[gear.<name>]` block of the commented TOML (only the keys set).
pub fn gear_extra_toml(gc: &GearConfig) -> String {
    let mut s = String::new();
    if let Some(v) = gc.roughness_ra_um {
        s.push_str(&format!(
            "# Flank roughness Ra, um (lubricated contact).\nroughness_ra_um = {}\n",
            toml_float(v)
        ));
    }
    if let Some(v) = gc.roughness_rq_um {
        s.push_str(&format!(
            "# Flank roughness Rq, um.\nroughness_rq_um = {}\n",
            toml_float(v)
        ));
    }
    s
}

/// The thermal lines of the `[material]` block of the commented TOML (only the keys set).
pub fn material_extra_toml(m: &MaterialConfig) -> String {
    let mut s = String::new();
    for (key, v) in [
        (
            "thermal_conductivity_w_per_m_k",
            m.thermal_conductivity_w_per_m_k,
        ),
        ("density_kg_per_m3", m.density_kg_per_m3),
        ("specific_heat_j_per_kg_k", m.specific_heat_j_per_kg_k),
    ] {
        if let Some([a, b]) = v {
            s.push_str(&format!(
                "# [driving, driven], for the flash temperature.\n{key} = [{}, {}]\n",
                toml_float(a),
                toml_float(b)
            ));
        }
    }
    s
}

/// The wear-law lines of the `[wear]` block of the commented TOML (only when not the
/// default Archard law or keys are set).
pub fn wear_extra_toml(w: &WearConfig) -> String {
    let mut s = String::new();
    if w.law == WearLawName::Lambda {
        s.push_str(
            "# Local wear coefficient from the local lambda (archard | lambda).\nlaw = \"lambda\"\n",
        );
    }
    for (key, v) in [
        ("boundary_lambda", w.boundary_lambda),
        ("full_film_lambda", w.full_film_lambda),
        (
            "full_film_wear_coefficient_m2_per_n",
            w.full_film_wear_coefficient_m2_per_n,
        ),
    ] {
        if let Some(v) = v {
            s.push_str(&format!("{key} = {}\n", toml_float(v)));
        }
    }
    if let Some(t) = &w.lambda_table {
        let rows: Vec<String> = t
            .iter()
            .map(|r| format!("[{}, {}]", toml_float(r[0]), toml_float(r[1])))
            .collect();
        s.push_str(&format!("lambda_table = [{}]\n", rows.join(", ")));
    }
    s
}

/// The `[lubricant]` block of the commented TOML (empty without `[lubricant]`).
pub fn commented_toml(c: &Config) -> String {
    match &c.lubricant {
        None => String::new(),
        Some(l) => {
            let body = toml::to_string(l).unwrap_or_default();
            format!("\n[lubricant]\n# The oil of the lubricated contact (docs/config.md).\n{body}")
        }
    }
}

// The built-in oils (data; `crate::lubrication::oil` computes with them).

/// One built-in oil: name, base, nu40 and nu100 (mm^2/s), density at 15 degC (kg/m^3).
/// Typical values of the grade (mineral: viscosity index about 95; PAO: about 145), not one
/// product's data sheet: give `nu40_mm2_s`, `nu100_mm2_s` for a real oil.
pub const BUILT_IN_OILS: [(&str, BaseOil, f64, f64, f64); 5] = [
    ("mineral-vg100", BaseOil::Mineral, 100.0, 11.1, 880.0),
    ("mineral-vg150", BaseOil::Mineral, 150.0, 14.5, 885.0),
    ("mineral-vg220", BaseOil::Mineral, 220.0, 19.0, 890.0),
    ("mineral-vg320", BaseOil::Mineral, 320.0, 24.0, 895.0),
    ("pao-vg150", BaseOil::Pao, 150.0, 19.5, 850.0),
];

/// The ISO 3448 viscosity grades (nu40 midpoints, mm^2/s).
pub const ISO_VG_GRADES: [u32; 20] = [
    2, 3, 5, 7, 10, 15, 22, 32, 46, 68, 100, 150, 220, 320, 460, 680, 1000, 1500, 2200, 3200,
];

/// The data of the configured oil, resolved from `[lubricant]` and the built-in table and
/// checked: what `crate::lubrication::Oil` computes its viscosity law from.
#[derive(Debug, Clone, PartialEq)]
pub struct OilData {
    /// Name (the built-in name, or `user`).
    pub name: String,
    /// Base oil.
    pub base: BaseOil,
    /// Kinematic viscosity at 40 degC, mm^2/s.
    pub nu40_mm2_s: f64,
    /// Kinematic viscosity at 100 degC, mm^2/s.
    pub nu100_mm2_s: f64,
    /// Density at 15 degC, kg/m^3.
    pub density_15c_kg_per_m3: f64,
    /// User pressure-viscosity coefficient, 1/Pa (`None`: the correlation).
    pub pressure_viscosity_user_per_pa: Option<f64>,
    /// Thermal conductivity, W/(m K).
    pub thermal_conductivity_w_per_m_k: f64,
    /// Pour point, degC.
    pub pour_point_c: f64,
    /// Lubricant factor X_L of the friction correlations.
    pub lubricant_factor: f64,
}

impl OilData {
    /// Resolve `[lubricant]` (see [`LubricantConfig`] for the order). Errors name the key.
    pub fn from_config(l: &LubricantConfig) -> Result<OilData> {
        let (name, base, nu40, nu100, rho) = Self::pick(l)?;
        let base = l.base.unwrap_or(base);
        check_range("lubricant.nu40_mm2_s", nu40, 2.0, 10_000.0)?;
        check_range("lubricant.nu100_mm2_s", nu100, 1.0, 2_000.0)?;
        if nu100 >= nu40 {
            return Err(Error::invalid(
                "lubricant.nu100_mm2_s",
                nu100,
                format!("< nu40_mm2_s ({nu40}): the viscosity falls with temperature"),
            ));
        }
        let rho = l.density_15c_kg_per_m3.unwrap_or(rho);
        check_range("lubricant.density_15c_kg_per_m3", rho, 500.0, 2000.0)?;
        let alpha = match l.pressure_viscosity_per_gpa {
            Some(a) => {
                Some(check_range("lubricant.pressure_viscosity_per_gpa", a, 1.0, 60.0)? * 1e-9)
            }
            None => None,
        };
        let (k_def, pour_def, xl_def) = match base {
            BaseOil::Mineral => (0.13, -9.0, 1.0),
            BaseOil::Pao => (0.15, -45.0, 0.8),
        };
        let k = l.thermal_conductivity_w_per_m_k.unwrap_or(k_def);
        check_range("lubricant.thermal_conductivity_w_per_m_k", k, 0.01, 1.0)?;
        let pour = l.pour_point_c.unwrap_or(pour_def);
        check_range("lubricant.pour_point_c", pour, -80.0, 60.0)?;
        Ok(OilData {
            name,
            base,
            nu40_mm2_s: nu40,
            nu100_mm2_s: nu100,
            density_15c_kg_per_m3: rho,
            pressure_viscosity_user_per_pa: alpha,
            thermal_conductivity_w_per_m_k: k,
            pour_point_c: pour,
            lubricant_factor: l.lubricant_factor.unwrap_or(xl_def),
        })
    }

    /// The oil named by `[lubricant]`: (name, base, nu40, nu100, rho15).
    fn pick(l: &LubricantConfig) -> Result<(String, BaseOil, f64, f64, f64)> {
        let base = l.base.unwrap_or(BaseOil::Mineral);
        match (l.nu40_mm2_s, l.nu100_mm2_s) {
            (Some(a), Some(b)) => {
                let rho = if base == BaseOil::Pao { 850.0 } else { 880.0 };
                return Ok(("user".into(), base, a, b, rho));
            }
            (Some(_), None) | (None, Some(_)) => {
                let missing = if l.nu40_mm2_s.is_none() {
                    "nu40_mm2_s"
                } else {
                    "nu100_mm2_s"
                };
                return Err(Error::invalid(
                    format!("lubricant.{missing}"),
                    "missing",
                    "both nu40_mm2_s and nu100_mm2_s (mm^2/s), or a viscosity_grade or oil",
                ));
            }
            (None, None) => {}
        }
        let found = |name: &str| BUILT_IN_OILS.iter().find(|o| o.0 == name);
        if let Some(vg) = l.viscosity_grade {
            if !ISO_VG_GRADES.contains(&vg) {
                return Err(Error::invalid(
                    "lubricant.viscosity_grade",
                    vg,
                    format!("an ISO 3448 grade: {ISO_VG_GRADES:?}"),
                ));
            }
            let name = format!("{}-vg{vg}", base.name());
            return match found(&name) {
                Some(o) => Ok((o.0.into(), o.1, o.2, o.3, o.4)),
                None => Err(Error::invalid(
                    "lubricant.viscosity_grade",
                    vg,
                    format!(
                        "a grade of the built-in {} oils ({}), or give nu40_mm2_s and nu100_mm2_s",
                        base.name(),
                        built_in_names()
                    ),
                )),
            };
        }
        match &l.oil {
            Some(n) => match found(n) {
                Some(o) => Ok((o.0.into(), o.1, o.2, o.3, o.4)),
                None => Err(Error::invalid(
                    "lubricant.oil",
                    format!("\"{n}\""),
                    format!("a built-in oil: {}", built_in_names()),
                )),
            },
            None => Err(Error::invalid(
                "lubricant",
                "no oil",
                "one of: oil (a built-in name), viscosity_grade, or nu40_mm2_s with nu100_mm2_s",
            )),
        }
    }
}

fn built_in_names() -> String {
    BUILT_IN_OILS
        .iter()
        .map(|o| o.0)
        .collect::<Vec<_>>()
        .join(", ")
}

/// Check the lubrication keys of the whole configuration (called by
/// [`crate::config::Config::validate`]): ranges always; the oil, a positive roughness and the
/// temperature range when `[lubricant]` is there; `[lubricant]` when `[wear] law = "lambda"`.
pub fn validate_config(c: &Config) -> Result<()> {
    for (name, gc) in [("driving", &c.gear.driving), ("driven", &c.gear.driven)] {
        for (key, v) in [
            ("roughness_ra_um", gc.roughness_ra_um),
            ("roughness_rq_um", gc.roughness_rq_um),
        ] {
            if let Some(v) = v {
                let field = format!("gear.{name}.{key}");
                check_range(&field, v, 0.0, 10.0)?;
                if v == 0.0 && (c.lubricant.is_some() || c.wear.law == WearLawName::Lambda) {
                    return Err(Error::invalid(
                        field,
                        v,
                        "(0, 10] um with [lubricant] (lambda = h_min / roughness)",
                    ));
                }
            }
        }
    }
    validate_material(&c.material)?;
    validate_wear_law(&c.wear, c.lubricant.is_some())?;
    if let Some(l) = &c.lubricant {
        let oil = OilData::from_config(l)?;
        check_range(
            "lubricant.oil_temperature_c",
            l.oil_temperature_c,
            oil.pour_point_c,
            MAX_OIL_TEMPERATURE_C,
        )
        .map_err(|_| {
            Error::invalid(
                "lubricant.oil_temperature_c",
                l.oil_temperature_c,
                format!(
                    "[{} (the pour point), {MAX_OIL_TEMPERATURE_C}] degC",
                    oil.pour_point_c
                ),
            )
        })?;
        let opt = |k: &str, v: Option<f64>, lo: f64, hi: f64| -> Result<()> {
            if let Some(v) = v {
                check_range(&format!("lubricant.{k}"), v, lo, hi)?;
            }
            Ok(())
        };
        opt("bulk_temperature_c", l.bulk_temperature_c, -60.0, 400.0)?;
        opt(
            "scuffing_temperature_c",
            l.scuffing_temperature_c,
            0.0,
            1000.0,
        )?;
        opt("lubricant_factor", l.lubricant_factor, 0.1, 5.0)?;
        opt("friction_coefficient", l.friction_coefficient, 0.0, 1.0)?;
        opt("boundary_friction", l.boundary_friction, 0.0, 1.0)?;
        opt("full_film_friction", l.full_film_friction, 0.0, 1.0)?;
        if l.friction == FrictionLaw::Constant && l.friction_coefficient.is_none() {
            return Err(Error::invalid(
                "lubricant.friction_coefficient",
                "missing",
                "a coefficient in [0, 1] (required with friction = \"constant\")",
            ));
        }
    }
    Ok(())
}
