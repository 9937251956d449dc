//! The lubricated contact along the path of contact with the loaded contact's own load
//! sharing (the LTCA of [`crate::contact`]): speeds, Hertz contact, film, lambda, friction,
//! power loss, flash temperature and subsurface stress at every position, and the summary.
//!
//! **Discretisation.** Every grid position `s_g = g p_b / M` of one pair's path is evaluated
//! with the load that pair carries there. Period means (the gear loss factor, the power loss)
//! are `(1/M) sum_g`: the mean over the `M` mesh phases of the sum over the pairs in contact,
//! exact for the sampled load and first order in `1/M` where the load jumps (pairs entering
//! and leaving). A user checks the convergence by doubling `--samples`; a test does.

use super::film::{composite_roughness_m, film, Film, LineContact};
use super::friction;
use super::oil::Oil;
use super::stress::{max_stress, MaxStress};
use crate::config::lubricant::{roughness_m, FrictionLaw, STEEL_DENSITY_KG_PER_M3};
use crate::config::lubricant::{
    STEEL_SPECIFIC_HEAT_J_PER_KG_K, STEEL_THERMAL_CONDUCTIVITY_W_PER_M_K,
};
use crate::config::Config;
use crate::contact::{ContactAnalysis, MeshContact};
use crate::error::{Error, Result};
use crate::gear::GearPair;
use serde::Serialize;

/// The lubrication data of one configuration, resolved to SI at the oil temperature.
#[derive(Debug, Clone)]
pub struct Lubrication {
    /// The oil.
    pub oil: Oil,
    /// Oil (inlet) temperature, degC.
    pub oil_temperature_c: f64,
    /// Bulk temperature of the teeth, degC.
    pub bulk_temperature_c: f64,
    /// Inlet dynamic viscosity, Pa s.
    pub viscosity_pa_s: f64,
    /// Pressure-viscosity coefficient, 1/Pa.
    pub pressure_viscosity_per_pa: f64,
    /// Temperature-viscosity coefficient, 1/K.
    pub temperature_viscosity_per_k: f64,
    /// Hamrock's reduced modulus `E' = E / (1 - nu^2)` (one material), Pa.
    pub reduced_modulus_pa: f64,
    /// Ra of `[driving, driven]`, m.
    pub ra_m: [f64; 2],
    /// Composite roughness `sqrt(Rq1^2 + Rq2^2)`, m.
    pub composite_roughness_m: f64,
    /// Thermal contact coefficients `B_i = sqrt(k_i rho_i c_i)`, W s^0.5 / (m^2 K).
    pub thermal_coefficient: [f64; 2],
    /// Friction law and its constants.
    pub friction: FrictionLaw,
    /// `constant`: the coefficient; `mixed`: (boundary, full film).
    friction_values: (f64, f64),
    /// Scuffing temperature, degC.
    pub scuffing_temperature_c: Option<f64>,
}

impl Lubrication {
    /// From `config`; `None` without `[lubricant]`. (The configuration has been validated.)
    pub fn from_config(config: &Config) -> Result<Option<Lubrication>> {
        let Some(l) = &config.lubricant else {
            return Ok(None);
        };
        let oil = Oil::from_config(l)?;
        let t = l.oil_temperature_c;
        let m = &config.material;
        let nu = m.poisson_ratio;
        let (r1, r2) = (
            roughness_m(&config.gear.driving),
            roughness_m(&config.gear.driven),
        );
        let sigma = composite_roughness_m(r1.1, r2.1);
        if sigma.is_nan() || sigma <= 0.0 {
            return Err(Error::invalid(
                "gear.driving.roughness_ra_um",
                0,
                "(0, 10] um for either gear (lambda = h_min / roughness)",
            ));
        }
        let pick = |v: Option<[f64; 2]>, d: f64| v.unwrap_or([d, d]);
        let k = pick(
            m.thermal_conductivity_w_per_m_k,
            STEEL_THERMAL_CONDUCTIVITY_W_PER_M_K,
        );
        let rho = pick(m.density_kg_per_m3, STEEL_DENSITY_KG_PER_M3);
        let c = pick(m.specific_heat_j_per_kg_k, STEEL_SPECIFIC_HEAT_J_PER_KG_K);
        Ok(Some(Lubrication {
            viscosity_pa_s: oil.dynamic_viscosity_pa_s(t),
            pressure_viscosity_per_pa: oil.pressure_viscosity_per_pa(t),
            temperature_viscosity_per_k: oil.temperature_viscosity_per_k(t),
            oil,
            oil_temperature_c: t,
            bulk_temperature_c: l.bulk_temperature_c.unwrap_or(t),
            reduced_modulus_pa: m.youngs_modulus_gpa * 1e9 / (1.0 - nu * nu),
            ra_m: [r1.0, r2.0],
            composite_roughness_m: sigma,
            thermal_coefficient: [0, 1].map(|i| (k[i] * rho[i] * c[i]).sqrt()),
            friction: l.friction,
            friction_values: match l.friction {
                FrictionLaw::Constant => (l.friction_coefficient.unwrap_or(0.0), 0.0),
                _ => (
                    l.boundary_friction.unwrap_or(0.10),
                    l.full_film_friction.unwrap_or(0.03),
                ),
            },
            scuffing_temperature_c: l.scuffing_temperature_c,
        }))
    }

    /// The line contact of `pair` at line-of-action position `s_m` under `load_n` (N).
    pub fn line_contact(&self, pair: &GearPair, s_m: f64, load_n: f64) -> LineContact {
        let (rho1, rho2) = pair.rolls_at(s_m);
        let (u1, u2) = (
            pair.driving_speed_rad_s() * rho1,
            pair.driven_speed_rad_s * rho2,
        );
        let ur = 0.5 * (u1 + u2);
        LineContact {
            reduced_radius_m: rho1 * rho2 / (rho1 + rho2),
            entrainment_m_s: ur,
            slide_to_roll: (u1 - u2).abs() / ur,
            load_n_per_m: load_n / pair.face_width_m,
            reduced_modulus_pa: self.reduced_modulus_pa,
            viscosity_pa_s: self.viscosity_pa_s,
            pressure_viscosity_per_pa: self.pressure_viscosity_per_pa,
            temperature_viscosity_per_k: self.temperature_viscosity_per_k,
            oil_conductivity_w_per_m_k: self.oil.thermal_conductivity_w_per_m_k,
        }
    }

    /// Specific film thickness `lambda = h_min / sigma` at `s_m` under `load_n` (> 0).
    pub fn lambda_at(&self, pair: &GearPair, s_m: f64, load_n: f64) -> f64 {
        film(&self.line_contact(pair, s_m, load_n)).minimum_m / self.composite_roughness_m
    }

    /// The mean friction coefficients of the mesh `(Schlenk, ISO/TR 13989-1)` at the pitch
    /// point of `pair` (nominal load: the configured torque).
    pub fn mean_friction(&self, pair: &GearPair) -> (f64, f64) {
        let (rho1, rho2) = pair.rolls_at(pair.pitch_point_position_m());
        let v_sum = 2.0 * pair.driving_speed_rad_s() * rho1;
        let rho_c_mm = rho1 * rho2 / (rho1 + rho2) * 1e3;
        let eta_mpa_s = self.viscosity_pa_s * 1e3;
        let ra_um = 0.5 * (self.ra_m[0] + self.ra_m[1]) * 1e6;
        let b_mm = pair.face_width_m * 1e3;
        let xl = self.oil.lubricant_factor;
        let fbt = pair.normal_force_n / b_mm;
        let ft = pair.normal_force_n * pair.driving.base_radius_m / pair.driving.pitch_radius_m;
        let d1_mm = 2e3 * pair.driving.pitch_radius_m.min(pair.driven.pitch_radius_m);
        (
            friction::schlenk(fbt, v_sum, rho_c_mm, eta_mpa_s, ra_um, xl),
            friction::iso_tr_13989(ft / b_mm, v_sum, rho_c_mm, eta_mpa_s, ra_um, d1_mm, xl),
        )
    }

    /// The friction coefficient at a position with specific film thickness `lambda`, given
    /// the mesh means `(schlenk, iso)`.
    pub fn local_friction(&self, lambda: f64, means: (f64, f64)) -> f64 {
        match self.friction {
            FrictionLaw::Schlenk => means.0,
            FrictionLaw::IsoTr13989 => means.1,
            FrictionLaw::Constant => self.friction_values.0,
            FrictionLaw::Mixed => {
                friction::mixed_friction(lambda, self.friction_values.0, self.friction_values.1)
            }
        }
    }

    /// Normalised largest subsurface stresses for every friction coefficient the law gives:
    /// one value for a constant coefficient, else a table over the mixed range (21 values,
    /// linear interpolation; the maxima are smooth in mu).
    fn stress_table(&self, means: (f64, f64), nu: f64) -> Vec<(f64, MaxStress)> {
        if self.friction != FrictionLaw::Mixed {
            let mu = self.local_friction(1.0, means);
            return vec![(mu, max_stress(mu, nu))];
        }
        let (a, b) = self.friction_values;
        let (lo, hi) = (a.min(b), a.max(b));
        (0..21)
            .map(|i| {
                let mu = lo + (hi - lo) * i as f64 / 20.0;
                (mu, max_stress(mu, nu))
            })
            .collect()
    }
}

/// Linear interpolation in a `(mu, MaxStress)` table (one row: constant).
fn stress_at(table: &[(f64, MaxStress)], mu: f64) -> MaxStress {
    if table.len() == 1 || table[0].0 == table[table.len() - 1].0 {
        return table[0].1;
    }
    let (lo, hi) = (table[0].0, table[table.len() - 1].0);
    let f = ((mu - lo) / (hi - lo)).clamp(0.0, 1.0) * (table.len() - 1) as f64;
    let i = (f.floor() as usize).min(table.len() - 2);
    let t = f - i as f64;
    let (a, b) = (table[i].1, table[i + 1].1);
    let l = |x: f64, y: f64| x + t * (y - x);
    MaxStress {
        von_mises: l(a.von_mises, b.von_mises),
        von_mises_depth: l(a.von_mises_depth, b.von_mises_depth),
        shear: l(a.shear, b.shear),
        shear_depth: l(a.shear_depth, b.shear_depth),
    }
}

/// One loaded position of a pair's path of contact (user units).
#[derive(Debug, Clone, Serialize)]
pub struct TribologyPoint {
    /// Line-of-action position from the start of contact, mm.
    pub position_mm: f64,
    /// Diameter of the contact point on the driving gear, mm.
    pub driving_diameter_mm: f64,
    /// Diameter of the contact point on the driven gear, mm.
    pub driven_diameter_mm: f64,
    /// Load of the pair (LTCA), N.
    pub load_n: f64,
    /// Its share of the normal force.
    pub load_share: f64,
    /// Entrainment (rolling) speed `(u1 + u2) / 2`, m/s.
    pub rolling_speed_m_s: f64,
    /// Sliding speed `u1 - u2` (negative before the pitch point), m/s.
    pub sliding_speed_m_s: f64,
    /// Slide-to-roll ratio `(u1 - u2) / u_r`.
    pub slide_to_roll: f64,
    /// Specific sliding of the driving flank `(u1 - u2) / u1`.
    pub specific_sliding_driving: f64,
    /// Specific sliding of the driven flank `(u2 - u1) / u2`.
    pub specific_sliding_driven: f64,
    /// Hertz half width, um.
    pub hertz_half_width_um: f64,
    /// Maximum Hertz pressure, MPa.
    pub max_pressure_mpa: f64,
    /// Central film thickness (Ertel-Grubin, thermal), nm.
    pub central_film_nm: f64,
    /// Minimum film thickness (Dowson-Higginson, thermal), nm.
    pub min_film_nm: f64,
    /// Inlet-shear-heating factor.
    pub thermal_factor: f64,
    /// Specific film thickness `h_min / sqrt(Rq1^2 + Rq2^2)`.
    pub lambda: f64,
    /// Friction coefficient.
    pub friction_coefficient: f64,
    /// Local power loss `mu w |u1 - u2|` per face width, W/mm.
    pub power_loss_w_per_mm: f64,
    /// Share of the frictional heat into the driving flank, `B1 sqrt(u1) / sum`.
    pub heat_partition_driving: f64,
    /// Blok flash temperature, K.
    pub flash_temperature_k: f64,
    /// Contact temperature (bulk + flash), degC.
    pub contact_temperature_c: f64,
    /// Largest subsurface von Mises stress, MPa.
    pub max_von_mises_mpa: f64,
    /// Its depth, um.
    pub von_mises_depth_um: f64,
    /// Largest principal shear stress, MPa.
    pub max_shear_mpa: f64,
    /// Its depth, um.
    pub shear_depth_um: f64,
}

/// The oil at its temperature (user units).
#[derive(Debug, Clone, Serialize)]
pub struct OilState {
    /// Built-in name or `user`.
    pub name: String,
    /// `mineral` or `pao`.
    pub base: &'static str,
    /// nu40, mm^2/s.
    pub nu40_mm2_s: f64,
    /// nu100, mm^2/s.
    pub nu100_mm2_s: f64,
    /// Oil temperature, degC.
    pub oil_temperature_c: f64,
    /// Bulk temperature, degC.
    pub bulk_temperature_c: f64,
    /// Kinematic viscosity at the oil temperature, mm^2/s.
    pub kinematic_viscosity_mm2_s: f64,
    /// Dynamic viscosity at the oil temperature, mPa s.
    pub dynamic_viscosity_mpa_s: f64,
    /// Density at the oil temperature, kg/m^3.
    pub density_kg_per_m3: f64,
    /// Pressure-viscosity coefficient, 1/GPa.
    pub pressure_viscosity_per_gpa: f64,
    /// Temperature-viscosity coefficient, 1/K.
    pub temperature_viscosity_per_k: f64,
}

/// The lubricated contact over one mesh period: what `gearwear tribology` prints.
#[derive(Debug, Clone, Serialize)]
pub struct Tribology {
    /// The oil.
    pub oil: OilState,
    /// Composite roughness `sqrt(Rq1^2 + Rq2^2)`, um.
    pub composite_roughness_um: f64,
    /// Friction law used along the path.
    pub friction_law: &'static str,
    /// Schlenk's mean friction coefficient (ISO/TR 14179-2).
    pub friction_schlenk: f64,
    /// The mean friction coefficient of ISO/TR 13989-1.
    pub friction_iso_tr_13989: f64,
    /// Torque on the driving gear, N m.
    pub torque_nm: f64,
    /// Driving gear speed, rpm.
    pub driving_speed_rpm: f64,
    /// Input power `T1 omega1`, W.
    pub input_power_w: f64,
    /// Mesh positions per mesh period.
    pub samples: usize,
    /// The loaded positions of one pair's path of contact.
    pub path: Vec<TribologyPoint>,
    /// Smallest lambda on the path.
    pub min_lambda: f64,
    /// Where, mm from the start of contact.
    pub min_lambda_position_mm: f64,
    /// Mean lambda over the loaded path (positions equally weighted).
    pub mean_lambda: f64,
    /// Smallest minimum film thickness, nm.
    pub min_film_nm: f64,
    /// Gear loss factor `H_V`, integrated with the LTCA load sharing.
    pub gear_loss_factor: f64,
    /// Ohlendorf's closed form of `H_V` (half split in double contact, eps < 2).
    pub gear_loss_factor_ohlendorf: f64,
    /// Whether Ohlendorf's form applies (transverse contact ratio < 2).
    pub ohlendorf_applies: bool,
    /// Mean mesh power loss over a mesh period, W.
    pub mesh_power_loss_w: f64,
    /// Mesh efficiency `1 - P_loss / P_in`.
    pub mesh_efficiency: f64,
    /// Largest flash temperature, K.
    pub max_flash_temperature_k: f64,
    /// Largest contact temperature, degC.
    pub max_contact_temperature_c: f64,
    /// Where, mm from the start of contact.
    pub max_contact_temperature_position_mm: f64,
    /// Scuffing temperature of the oil, degC (if given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scuffing_temperature_c: Option<f64>,
    /// Scuffing temperature minus the largest contact temperature, K (if given).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub scuffing_margin_k: Option<f64>,
    /// Largest subsurface von Mises stress on the path, MPa.
    pub max_von_mises_mpa: f64,
    /// Its depth, um.
    pub max_von_mises_depth_um: f64,
    /// Largest subsurface principal shear stress on the path, MPa.
    pub max_shear_mpa: f64,
    /// Its depth, um.
    pub max_shear_depth_um: f64,
}

/// The lubricated contact of `mc` loaded as `a` (the LTCA at the configured torque) for
/// `config`, which must have `[lubricant]`.
pub fn analyse(config: &Config, mc: &MeshContact, a: &ContactAnalysis) -> Result<Tribology> {
    let lub = Lubrication::from_config(config)?.ok_or_else(|| {
        Error::invalid(
            "lubricant",
            "missing",
            "a [lubricant] section in the configuration (docs/config.md)",
        )
    })?;
    let pair = &mc.pair;
    let means = lub.mean_friction(pair);
    let table = lub.stress_table(means, pair.poisson_ratio);
    let pressure = mc.pressure_along_path(a);
    let path: Vec<TribologyPoint> = pressure
        .iter()
        .filter(|p| p.load_n > 0.0)
        .map(|p| point(&lub, pair, p, a.force_n, means, &table))
        .collect();
    if path.is_empty() {
        return Err(Error::Numerical("no loaded position on the path".into()));
    }
    let omega1 = pair.driving_speed_rad_s();
    let p_in = config.operating.torque_nm * omega1;
    let m = mc.samples() as f64;
    let v_tb = omega1 * pair.driving.base_radius_m;
    let (mut hv, mut loss) = (0.0, 0.0);
    for p in &path {
        let us = p.sliding_speed_m_s.abs();
        hv += p.load_n / a.force_n * us / v_tb;
        loss += p.friction_coefficient * p.load_n * us;
    }
    let (hv, loss) = (hv / m, loss / m);
    let by = |f: fn(&TribologyPoint) -> f64| {
        path.iter()
            .fold(&path[0], |b, p| if f(p) > f(b) { p } else { b })
    };
    let min_l = by(|p| -p.lambda);
    let hot = by(|p| p.contact_temperature_c);
    let vm = by(|p| p.max_von_mises_mpa);
    let sh = by(|p| p.max_shear_mpa);
    let t_max = hot.contact_temperature_c;
    let out = Tribology {
        oil: oil_state(&lub),
        composite_roughness_um: lub.composite_roughness_m * 1e6,
        friction_law: lub.friction.name(),
        friction_schlenk: means.0,
        friction_iso_tr_13989: means.1,
        torque_nm: config.operating.torque_nm,
        driving_speed_rpm: omega1 * 30.0 / std::f64::consts::PI,
        input_power_w: p_in,
        samples: mc.samples(),
        min_lambda: min_l.lambda,
        min_lambda_position_mm: min_l.position_mm,
        mean_lambda: path.iter().map(|p| p.lambda).sum::<f64>() / path.len() as f64,
        min_film_nm: path.iter().fold(f64::INFINITY, |x, p| x.min(p.min_film_nm)),
        gear_loss_factor: hv,
        gear_loss_factor_ohlendorf: ohlendorf_loss_factor(pair),
        ohlendorf_applies: pair.contact_ratio < 2.0,
        mesh_power_loss_w: loss,
        mesh_efficiency: 1.0 - loss / p_in,
        max_flash_temperature_k: path.iter().fold(0.0, |x, p| x.max(p.flash_temperature_k)),
        max_contact_temperature_c: t_max,
        max_contact_temperature_position_mm: hot.position_mm,
        scuffing_temperature_c: lub.scuffing_temperature_c,
        scuffing_margin_k: lub.scuffing_temperature_c.map(|s| s - t_max),
        max_von_mises_mpa: vm.max_von_mises_mpa,
        max_von_mises_depth_um: vm.von_mises_depth_um,
        max_shear_mpa: sh.max_shear_mpa,
        max_shear_depth_um: sh.shear_depth_um,
        path,
    };
    Ok(out)
}

fn oil_state(l: &Lubrication) -> OilState {
    let t = l.oil_temperature_c;
    OilState {
        name: l.oil.name.clone(),
        base: l.oil.base.name(),
        nu40_mm2_s: l.oil.nu40_mm2_s,
        nu100_mm2_s: l.oil.nu100_mm2_s,
        oil_temperature_c: t,
        bulk_temperature_c: l.bulk_temperature_c,
        kinematic_viscosity_mm2_s: l.oil.kinematic_viscosity_mm2_s(t),
        dynamic_viscosity_mpa_s: l.viscosity_pa_s * 1e3,
        density_kg_per_m3: l.oil.density_kg_per_m3(t),
        pressure_viscosity_per_gpa: l.pressure_viscosity_per_pa * 1e9,
        temperature_viscosity_per_k: l.temperature_viscosity_per_k,
    }
}

/// One loaded position: speeds, film, friction, power loss, flash temperature (Blok 1937:
/// `dT = 1.11 mu w |u1 - u2| / [(B1 sqrt(u1) + B2 sqrt(u2)) sqrt(a)]`), subsurface stress.
fn point(
    lub: &Lubrication,
    pair: &GearPair,
    p: &crate::contact::PressurePoint,
    force_n: f64,
    means: (f64, f64),
    table: &[(f64, MaxStress)],
) -> TribologyPoint {
    let s = p.position_m;
    let (rho1, rho2) = pair.rolls_at(s);
    let (u1, u2) = (
        pair.driving_speed_rad_s() * rho1,
        pair.driven_speed_rad_s * rho2,
    );
    let c = lub.line_contact(pair, s, p.load_n);
    let f: Film = film(&c);
    let lambda = f.minimum_m / lub.composite_roughness_m;
    let mu = lub.local_friction(lambda, means);
    let us = u1 - u2;
    let a = p.hertz_half_width_m;
    let [b1, b2] = lub.thermal_coefficient;
    let (q1, q2) = (b1 * u1.sqrt(), b2 * u2.sqrt());
    let flash = 1.11 * mu * c.load_n_per_m * us.abs() / ((q1 + q2) * a.sqrt());
    let st = stress_at(table, mu);
    let p0 = p.max_pressure_pa;
    TribologyPoint {
        position_mm: s * 1e3,
        driving_diameter_mm: p.driving_diameter_m * 1e3,
        driven_diameter_mm: p.driven_diameter_m * 1e3,
        load_n: p.load_n,
        load_share: p.load_n / force_n,
        rolling_speed_m_s: c.entrainment_m_s,
        sliding_speed_m_s: us,
        slide_to_roll: us / c.entrainment_m_s,
        specific_sliding_driving: us / u1,
        specific_sliding_driven: -us / u2,
        hertz_half_width_um: a * 1e6,
        max_pressure_mpa: p0 * 1e-6,
        central_film_nm: f.central_m * 1e9,
        min_film_nm: f.minimum_m * 1e9,
        thermal_factor: f.thermal_factor,
        lambda,
        friction_coefficient: mu,
        power_loss_w_per_mm: mu * c.load_n_per_m * us.abs() * 1e-3,
        heat_partition_driving: q1 / (q1 + q2),
        flash_temperature_k: flash,
        contact_temperature_c: lub.bulk_temperature_c + flash,
        max_von_mises_mpa: st.von_mises * p0 * 1e-6,
        von_mises_depth_um: st.von_mises_depth * a * 1e6,
        max_shear_mpa: st.shear * p0 * 1e-6,
        shear_depth_um: st.shear_depth * a * 1e6,
    }
}

/// Ohlendorf's gear loss factor (ISO/TR 14179-2; Ohlendorf 1958) for a spur pair:
/// `H_V = pi (u + 1) / (z1 u) (1 - eps + eps1^2 + eps2^2)`, `u = z2 / z1`, `eps1`, `eps2` the
/// recess and approach contact ratios. It assumes the whole load in single contact and half
/// in double contact, so it holds for `eps < 2` only (not for HCR pairs).
pub fn ohlendorf_loss_factor(pair: &GearPair) -> f64 {
    let (z1, z2) = (pair.driving.teeth as f64, pair.driven.teeth as f64);
    let u = z2 / z1;
    let sp = pair.pitch_point_position_m();
    let e2 = sp / pair.base_pitch_m;
    let e1 = (pair.contact_length_m - sp) / pair.base_pitch_m;
    std::f64::consts::PI * (u + 1.0) / (z1 * u) * (1.0 - pair.contact_ratio + e1 * e1 + e2 * e2)
}
