//! The oil: viscosity at temperature (ASTM D341, Walther), density, the pressure-viscosity
//! and temperature-viscosity coefficients, and the built-in table of common gear oils.

use crate::config::lubricant::LubricantConfig;
pub use crate::config::lubricant::{BaseOil, OilData, BUILT_IN_OILS, ISO_VG_GRADES};
use crate::error::Result;
use serde::Serialize;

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
    /// Resolve `[lubricant]` (see [`LubricantConfig`] for the order): the oil's data
    /// ([`OilData::from_config`], which checks every key and names it) and its Walther
    /// constants.
    pub fn from_config(l: &LubricantConfig) -> Result<Oil> {
        Ok(Self::from_data(OilData::from_config(l)?))
    }

    /// The oil of resolved data: the Walther constants from its two viscosities.
    pub fn from_data(d: OilData) -> Oil {
        let y = |nu: f64| (nu + 0.7).log10().log10();
        let (t40, t100) = ((40.0 + KELVIN).log10(), (100.0 + KELVIN).log10());
        let b = (y(d.nu40_mm2_s) - y(d.nu100_mm2_s)) / (t100 - t40);
        Oil {
            name: d.name,
            base: d.base,
            nu40_mm2_s: d.nu40_mm2_s,
            nu100_mm2_s: d.nu100_mm2_s,
            density_15c_kg_per_m3: d.density_15c_kg_per_m3,
            pressure_viscosity_user_per_pa: d.pressure_viscosity_user_per_pa,
            thermal_conductivity_w_per_m_k: d.thermal_conductivity_w_per_m_k,
            pour_point_c: d.pour_point_c,
            lubricant_factor: d.lubricant_factor,
            walther: (y(d.nu40_mm2_s) + b * t40, b),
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
