//! The oil: viscosity at temperature (ASTM D341, Walther), density, the pressure-viscosity
//! and temperature-viscosity coefficients, and the built-in table of common gear oils.

pub use super::config::BaseOil;
use super::config::LubricantConfig;
use crate::error::{check_range, Error, Result};
use serde::Serialize;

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

/// Thermal expansion coefficient of the density, 1/K (`rho(T) = rho15 [1 - a (T - 15)]`; a
/// typical value for mineral and PAO gear oils, ASTM D1250's tables give 6e-4 to 7e-4).
pub const DENSITY_EXPANSION_PER_K: f64 = 6.4e-4;

/// Kelvin at 0 degC.
const KELVIN: f64 = 273.15;

/// A resolved oil.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Oil {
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
    /// Walther constants `A`, `B` of `log10 log10(nu + 0.7) = A - B log10 T[K]`.
    walther: (f64, f64),
}

impl Oil {
    /// Resolve `[lubricant]` (see [`LubricantConfig`] for the order). Errors name the key.
    pub fn from_config(l: &LubricantConfig) -> Result<Oil> {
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
        let y = |nu: f64| (nu + 0.7).log10().log10();
        let (t40, t100) = ((40.0 + KELVIN).log10(), (100.0 + KELVIN).log10());
        let b = (y(nu40) - y(nu100)) / (t100 - t40);
        Ok(Oil {
            name,
            base,
            nu40_mm2_s: nu40,
            nu100_mm2_s: nu100,
            density_15c_kg_per_m3: rho,
            pressure_viscosity_user_per_pa: alpha,
            thermal_conductivity_w_per_m_k: k,
            pour_point_c: pour,
            lubricant_factor: l.lubricant_factor.unwrap_or(xl_def),
            walther: (y(nu40) + b * t40, b),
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

    /// Kinematic viscosity at `t_c` (degC), mm^2/s: ASTM D341 (Walther),
    /// `log10 log10(nu + 0.7) = A - B log10 T[K]` through nu40 and nu100.
    pub fn kinematic_viscosity_mm2_s(&self, t_c: f64) -> f64 {
        let (a, b) = self.walther;
        10f64.powf(10f64.powf(a - b * (t_c + KELVIN).log10())) - 0.7
    }

    /// Density at `t_c`, kg/m^3: `rho15 [1 - a (T - 15)]`, `a` = [`DENSITY_EXPANSION_PER_K`].
    pub fn density_kg_per_m3(&self, t_c: f64) -> f64 {
        self.density_15c_kg_per_m3 * (1.0 - DENSITY_EXPANSION_PER_K * (t_c - 15.0))
    }

    /// Dynamic viscosity at `t_c`, Pa s (`nu rho`).
    pub fn dynamic_viscosity_pa_s(&self, t_c: f64) -> f64 {
        self.kinematic_viscosity_mm2_s(t_c) * 1e-6 * self.density_kg_per_m3(t_c)
    }

    /// Temperature-viscosity coefficient `beta = -d ln(eta) / dT` at `t_c`, 1/K: from the
    /// Walther relation, `-d ln(nu)/dT = (nu + 0.7) ln(nu + 0.7) B / (nu T)`, plus the
    /// density's `a / (1 - a (T - 15))`.
    pub fn temperature_viscosity_per_k(&self, t_c: f64) -> f64 {
        let nu = self.kinematic_viscosity_mm2_s(t_c);
        let z = nu + 0.7;
        let a = DENSITY_EXPANSION_PER_K;
        z * z.ln() * self.walther.1 / (nu * (t_c + KELVIN)) + a / (1.0 - a * (t_c - 15.0))
    }

    /// Pressure-viscosity coefficient alpha at `t_c`, 1/Pa: the user's value, else the
    /// mineral-oil correlation of ISO/TR 15144-1:2014 (also ISO/TS 6336-22),
    /// `alpha_38 = 2.657e-8 eta_38^0.1348` (1/Pa, eta_38 the dynamic viscosity at 38 degC, here
    /// in Pa s: that gives 18 to 23 1/GPa for ISO VG 46 to 320 mineral oils, the measured
    /// range), `alpha(T) = alpha_38 (1 + 516 / T[K]) / (1 + 516 / 311)`. For a PAO the
    /// correlation is scaled by 0.75 (an assumption: PAOs have a lower alpha than mineral oils
    /// of the same viscosity, Gold et al., J. Synth. Lubr. 18 (2001); give the oil's value).
    pub fn pressure_viscosity_per_pa(&self, t_c: f64) -> f64 {
        if let Some(a) = self.pressure_viscosity_user_per_pa {
            return a;
        }
        let a38 = 2.657e-8 * self.dynamic_viscosity_pa_s(38.0).powf(0.1348);
        let scale = match self.base {
            BaseOil::Mineral => 1.0,
            BaseOil::Pao => 0.75,
        };
        scale * a38 * (1.0 + 516.0 / (t_c + KELVIN)) / (1.0 + 516.0 / 311.0)
    }
}

fn built_in_names() -> String {
    BUILT_IN_OILS
        .iter()
        .map(|o| o.0)
        .collect::<Vec<_>>()
        .join(", ")
}
