//! The lumped torsional–lateral system of the multi-degree-of-freedom model
//! ([`crate::dynamics::model::mdof`]): the `[mdof]` configuration section (bearings, shafts,
//! extra inertias), the physical masses, inertias and stiffnesses, the nondimensional model
//! parameters, and the linearised mass and stiffness matrices with their natural frequencies
//! and mode shapes (`gearwear modes`).
//!
//! The gear bodies are those of [`crate::dynamics::nondim`] (steel annuli from the bore to the
//! pitch circle): masses `m_i = rho pi w (r_o^2 - r_i^2)`, inertias as `nondim` computes them.
//! Time and length scales are the study model's: `omega_n = sqrt(K_m / m_e)`, `l` the
//! configured reference length (`gear::backlash::reference_length_m`).

use super::model::mdof::param;
use super::nondim::{
    from_gear_pair, InertiaModel, NondimOptions, ReferenceLength, STEEL_DENSITY_KG_PER_M3,
};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::gear::{backlash, GearPair};
use nalgebra::{DMatrix, SymmetricEigen};
use serde::{Deserialize, Serialize};

/// Default bearing stiffness along the line of action, N/m, both gears: 5e8 N/m, a plausible
/// radial stiffness of a rolling-element bearing for shafts of this pair's size — Guo & Parker,
/// *Mechanism and Machine Theory* 51 (2012) 32–45, compute radial stiffnesses of ball and
/// roller bearings of order 1e8–1e9 N/m (and Kahraman & Singh's geared-rotor studies place the
/// bearing stiffness at the order of the mesh stiffness). Not a property of the study's rig,
/// which the study does not describe: an assumption, stated wherever it is used.
pub const DEFAULT_BEARING_STIFFNESS_N_PER_M: f64 = 5e8;

/// Default bearing damping ratio `zeta_b` (`c_b = 2 zeta_b sqrt(k_b m_gear)`): 0.02, an
/// assumption of the order reported for rolling-element bearings (a few percent).
pub const DEFAULT_BEARING_DAMPING_RATIO: f64 = 0.02;

/// Default shaft damping ratio `zeta_s` (`c_s = 2 zeta_s sqrt(k_s I_eq)`,
/// `I_eq = I_a I_b / (I_a + I_b)`): 0.01, an assumption (steel shafts are lightly damped).
pub const DEFAULT_SHAFT_DAMPING_RATIO: f64 = 0.01;

/// `[mdof]`: the bearings, shafts and extra inertias of the multi-degree-of-freedom model
/// (`--model mdof`). Pairs are `[driving, driven]` (for the shafts `[motor side, load side]`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct MdofConfig {
    /// Bearing stiffness along the line of action, N/m, `[driving, driven]` (> 0; `inf` for a
    /// rigid bearing, which removes that gear's translation; in JSON the string `"inf"`).
    /// Default 5e8 N/m ([`DEFAULT_BEARING_STIFFNESS_N_PER_M`]).
    #[serde(with = "maybe_infinite")]
    pub bearing_stiffness_n_per_m: [f64; 2],
    /// Bearing damping ratio `zeta_b` (>= 0), `c_b = 2 zeta_b sqrt(k_b m_gear)`. Default 0.02.
    #[serde(deserialize_with = "exact_pair::deserialize")]
    pub bearing_damping_ratio: [f64; 2],
    /// Radial bearing clearance along the line of action, um (>= 0; the bearing force is
    /// `k_b (y - clamp(y, -c, c))`, Kahraman & Singh 1991). Default 0.
    #[serde(deserialize_with = "exact_pair::deserialize")]
    pub bearing_clearance_um: [f64; 2],
    /// Motor inertia joined to the driving gear by a torsional shaft, kg m^2 (> 0; absent: the
    /// torque acts on the gear, no shaft). Default absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor_inertia_kg_m2: Option<f64>,
    /// Load inertia joined to the driven gear by a torsional shaft, kg m^2 (> 0; absent: no
    /// shaft). Default absent.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load_inertia_kg_m2: Option<f64>,
    /// Torsional shaft stiffness, N m/rad, `[motor-driving, driven-load]` (> 0 where the
    /// inertia is given; 0 where it is absent). Default 0.
    #[serde(deserialize_with = "exact_pair::deserialize")]
    pub shaft_stiffness_n_m_per_rad: [f64; 2],
    /// Shaft damping ratio `zeta_s` (>= 0). Default 0.01.
    #[serde(deserialize_with = "exact_pair::deserialize")]
    pub shaft_damping_ratio: [f64; 2],
    /// Bearing stiffness across the line of action, N/m (the planar model, `--model planar`;
    /// as `bearing_stiffness_n_per_m`). Absent: the along-line values (isotropic bearings).
    #[serde(skip_serializing_if = "Option::is_none", with = "maybe_infinite_opt")]
    pub cross_bearing_stiffness_n_per_m: Option<[f64; 2]>,
    /// Bearing damping ratio across the line of action (>= 0). Absent: the along-line ones.
    #[serde(skip_serializing_if = "Option::is_none", with = "exact_pair_opt")]
    pub cross_bearing_damping_ratio: Option<[f64; 2]>,
}

impl Default for MdofConfig {
    fn default() -> Self {
        MdofConfig {
            bearing_stiffness_n_per_m: [DEFAULT_BEARING_STIFFNESS_N_PER_M; 2],
            bearing_damping_ratio: [DEFAULT_BEARING_DAMPING_RATIO; 2],
            bearing_clearance_um: [0.0; 2],
            motor_inertia_kg_m2: None,
            load_inertia_kg_m2: None,
            shaft_stiffness_n_m_per_rad: [0.0; 2],
            shaft_damping_ratio: [DEFAULT_SHAFT_DAMPING_RATIO; 2],
            cross_bearing_stiffness_n_per_m: None,
            cross_bearing_damping_ratio: None,
        }
    }
}

const SIDE: [&str; 2] = ["driving", "driven"];

/// Range of a finite bearing stiffness, N/m. Far below and far above any rolling bearing
/// (1e8–1e9 N/m, Guo & Parker 2012); above the top the bearing is rigid to 1e-4 in the Poincaré
/// points (docs/models.md: the distance to rigid falls as `F_m / kappa`, 1.1e-4 at 1e12 N/m),
/// and `inf` says so exactly.
pub const MIN_BEARING_N_PER_M: f64 = 1e3;
/// See [`MIN_BEARING_N_PER_M`].
pub const MAX_BEARING_N_PER_M: f64 = 1e13;
/// Range of a motor or load inertia, kg m^2 (a gear of this pair is of order 1e-3).
pub const MIN_INERTIA_KG_M2: f64 = 1e-6;
/// See [`MIN_INERTIA_KG_M2`].
pub const MAX_INERTIA_KG_M2: f64 = 1e6;
/// Largest shaft stiffness, N m/rad.
pub const MAX_SHAFT_N_M_PER_RAD: f64 = 1e10;

/// Largest ratio of the fastest to the slowest natural frequency of the linearised system:
/// the symmetric eigen-solver resolves eigenvalues to about `eps * lambda_max`, so a ratio of
/// 1e4 (1e8 in eigenvalue) keeps the slowest to 1e-8, and the integrator's step, set by the
/// mesh period, does not have to follow a mode 1e4 times faster than the slowest.
pub const MAX_MODE_RATIO: f64 = 1e4;

/// Serde for a pair of stiffnesses that may be infinite (a rigid bearing): a number, or the
/// string `"inf"` where JSON has no infinity (TOML's `inf` parses as a number), so no output file
/// holds a `null`.
mod maybe_infinite {
    use serde::{Deserialize, Deserializer, Serialize, Serializer};

    #[derive(Serialize, Deserialize)]
    #[serde(untagged)]
    enum V {
        Num(f64),
        Text(String),
    }

    pub fn serialize<S: Serializer>(v: &[f64; 2], s: S) -> Result<S::Ok, S::Error> {
        v.map(|x| {
            if x == f64::INFINITY {
                V::Text("inf".into())
            } else {
                V::Num(x)
            }
        })
        .serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        let v = Vec::<V>::deserialize(d)?;
        if v.len() != 2 {
            return Err(serde::de::Error::custom(format!(
                "bearing_stiffness_n_per_m: {} values given, expected 2 ([driving, driven])",
                v.len()
            )));
        }
        let f = |v: &V| match v {
            V::Num(x) => Ok(*x),
            V::Text(t) if t == "inf" => Ok(f64::INFINITY),
            V::Text(t) => Err(serde::de::Error::custom(format!(
                "bearing_stiffness_n_per_m: `{t}` is neither a number nor \"inf\""
            ))),
        };
        Ok([f(&v[0])?, f(&v[1])?])
    }
}

/// [`maybe_infinite`] for an optional pair (written only when given).
mod maybe_infinite_opt {
    use serde::{Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &Option<[f64; 2]>, s: S) -> Result<S::Ok, S::Error> {
        match v {
            Some(v) => super::maybe_infinite::serialize(v, s),
            None => s.serialize_none(),
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
        super::maybe_infinite::deserialize(d).map(Some)
    }
}

/// [`exact_pair`] for an optional pair (written only when given).
mod exact_pair_opt {
    use serde::{Deserializer, Serialize, Serializer};

    pub fn serialize<S: Serializer>(v: &Option<[f64; 2]>, s: S) -> Result<S::Ok, S::Error> {
        v.serialize(s)
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<Option<[f64; 2]>, D::Error> {
        super::exact_pair::deserialize(d).map(Some)
    }
}

/// Serde for a `[driving, driven]` pair of numbers that refuses any other length (serde's
/// fixed-size arrays read the first two elements of a longer TOML array and ignore the rest).
mod exact_pair {
    use serde::{Deserialize, Deserializer};

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<[f64; 2], D::Error> {
        let v = Vec::<f64>::deserialize(d)?;
        match v[..] {
            [a, b] => Ok([a, b]),
            _ => Err(serde::de::Error::custom(format!(
                "{} values given, expected 2 ([driving, driven])",
                v.len()
            ))),
        }
    }
}

impl MdofConfig {
    /// A configuration with rigid bearings and no shafts (the pair-wise model's limit).
    pub fn rigid() -> Self {
        MdofConfig {
            bearing_stiffness_n_per_m: [f64::INFINITY; 2],
            ..Self::default()
        }
    }

    /// The bearing stiffness across the line of action, N/m: the override, else the along-line
    /// value (isotropic bearings).
    pub fn cross_stiffness(&self) -> [f64; 2] {
        self.cross_bearing_stiffness_n_per_m
            .unwrap_or(self.bearing_stiffness_n_per_m)
    }

    /// The bearing damping ratio across the line of action: the override, else the along-line one.
    pub fn cross_damping_ratio(&self) -> [f64; 2] {
        self.cross_bearing_damping_ratio
            .unwrap_or(self.bearing_damping_ratio)
    }

    /// Reject bad values, naming the `mdof.*` key, the value and the allowed range.
    pub fn validate(&self) -> Result<()> {
        for (i, side) in SIDE.iter().enumerate() {
            let key = |k: &str| format!("mdof.{k}[{i}] ({side})");
            let k = self.bearing_stiffness_n_per_m[i];
            let stiffness = |name: &str, k: f64| {
                if k == f64::INFINITY || (MIN_BEARING_N_PER_M..=MAX_BEARING_N_PER_M).contains(&k) {
                    return Ok(());
                }
                Err(Error::invalid(
                    key(name),
                    crate::error::fmt_num(k),
                    format!(
                        "[{MIN_BEARING_N_PER_M:e}, {MAX_BEARING_N_PER_M:e}] N/m, or inf for a \
                         rigid bearing (a stiffer one is rigid to the integrator's and the \
                         eigen-solver's precision)"
                    ),
                ))
            };
            stiffness("bearing_stiffness_n_per_m", k)?;
            stiffness("cross_bearing_stiffness_n_per_m", self.cross_stiffness()[i])?;
            for (name, z) in [
                ("bearing_damping_ratio", self.bearing_damping_ratio[i]),
                ("cross_bearing_damping_ratio", self.cross_damping_ratio()[i]),
            ] {
                if !(z.is_finite() && (0.0..=10.0).contains(&z)) {
                    return Err(Error::invalid(key(name), z, "[0, 10]"));
                }
            }
            let c = self.bearing_clearance_um[i];
            if !(c.is_finite() && (0.0..=10_000.0).contains(&c)) {
                return Err(Error::invalid(
                    key("bearing_clearance_um"),
                    c,
                    "[0, 10000] um",
                ));
            }
            if c > 0.0 && k.is_infinite() {
                return Err(Error::invalid(
                    key("bearing_clearance_um"),
                    c,
                    "0 for a rigid bearing (a clearance needs a finite bearing_stiffness_n_per_m)",
                ));
            }
            let (inertia_key, inertia) = if i == 0 {
                ("mdof.motor_inertia_kg_m2", self.motor_inertia_kg_m2)
            } else {
                ("mdof.load_inertia_kg_m2", self.load_inertia_kg_m2)
            };
            let ks = self.shaft_stiffness_n_m_per_rad[i];
            let zs = self.shaft_damping_ratio[i];
            if !(zs.is_finite() && (0.0..=10.0).contains(&zs)) {
                return Err(Error::invalid(key("shaft_damping_ratio"), zs, "[0, 10]"));
            }
            match inertia {
                Some(j) => {
                    if !(MIN_INERTIA_KG_M2..=MAX_INERTIA_KG_M2).contains(&j) {
                        return Err(Error::invalid(
                            inertia_key,
                            crate::error::fmt_num(j),
                            format!(
                                "[{MIN_INERTIA_KG_M2:e}, {MAX_INERTIA_KG_M2:e}] kg m^2 (omit \
                                 the key for no shaft)"
                            ),
                        ));
                    }
                    if !(ks.is_finite() && ks > 0.0 && ks <= MAX_SHAFT_N_M_PER_RAD) {
                        return Err(Error::invalid(
                            key("shaft_stiffness_n_m_per_rad"),
                            crate::error::fmt_num(ks),
                            format!(
                                "(0, {MAX_SHAFT_N_M_PER_RAD:e}] N m/rad when {inertia_key} is \
                                 given"
                            ),
                        ));
                    }
                }
                None if ks != 0.0 => {
                    return Err(Error::invalid(
                        key("shaft_stiffness_n_m_per_rad"),
                        ks,
                        format!("0 without {inertia_key} (a shaft needs the inertia at its end)"),
                    ));
                }
                None => {}
            }
        }
        Ok(())
    }
}

/// Mass of a uniform annulus, `m = rho pi w (r_o^2 - r_i^2)`, kg.
pub fn annulus_mass_kg(density_kg_per_m3: f64, width_m: f64, radii_m: [f64; 2]) -> f64 {
    density_kg_per_m3 * std::f64::consts::PI * width_m * (radii_m[1].powi(2) - radii_m[0].powi(2))
}

/// The physical lumped system: what `gearwear modes` prints and what the model's
/// nondimensional parameters come from. Pairs are `[driving, driven]`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LumpedSystem {
    /// Mean (unworn) mesh stiffness `K_m`, N/m.
    pub mesh_stiffness_mean_n_per_m: f64,
    /// Equivalent mass `m_e = I1 I2 / (I1 r_b2^2 + I2 r_b1^2)`, kg.
    pub equivalent_mass_kg: f64,
    /// Gear body masses, kg.
    pub masses_kg: [f64; 2],
    /// Gear body inertias, kg m^2.
    pub inertias_kg_m2: [f64; 2],
    /// Base radii, m.
    pub base_radius_m: [f64; 2],
    /// Bearing stiffness, N/m (`inf`: rigid).
    pub bearing_stiffness_n_per_m: [f64; 2],
    /// Bearing damping, N s/m.
    pub bearing_damping_n_s_per_m: [f64; 2],
    /// Bearing clearance, m.
    pub bearing_clearance_m: [f64; 2],
    /// Motor and load inertias, kg m^2 (`None`: no shaft on that side).
    pub end_inertias_kg_m2: [Option<f64>; 2],
    /// Shaft stiffness, N m/rad (0: no shaft).
    pub shaft_stiffness_n_m_per_rad: [f64; 2],
    /// Shaft damping, N m s/rad.
    pub shaft_damping_n_m_s_per_rad: [f64; 2],
    /// Reference length `l`, m.
    pub reference_length_m: f64,
    /// `omega_n = sqrt(K_m / m_e)`, rad/s.
    pub omega_n_rad_s: f64,
    /// Mesh frequency at the configured speed, rad/s.
    pub mesh_frequency_rad_s: f64,
    /// Driven-gear teeth (mesh frequency = teeth x driven speed).
    pub driven_teeth: u32,
    /// Bearing stiffness across the line of action, N/m (`inf`: rigid; the planar model).
    pub cross_bearing_stiffness_n_per_m: [f64; 2],
    /// Bearing damping across the line of action, N s/m.
    pub cross_bearing_damping_n_s_per_m: [f64; 2],
    /// Whether the gear bodies move across the line of action too (`x_1`, `x_2` in
    /// [`LumpedSystem::mass_stiffness`]): the models whose [`ModelInputs::cross`] says so
    /// (set by [`system_for`]).
    ///
    /// [`ModelInputs::cross`]: crate::dynamics::model::ModelInputs::cross
    pub planar: bool,
}

impl LumpedSystem {
    /// The system of `config` (gear pair, `[mdof]`, the unworn mean mesh stiffness `K_m`,
    /// N/m, from [`crate::stiffness::unworn`]).
    pub fn new(config: &Config, mesh_stiffness_mean_n_per_m: f64) -> Result<Self> {
        let m = &config.mdof;
        m.validate()?;
        let pair = GearPair::new(config)?;
        let l = backlash::reference_length_m(config)?;
        let options = NondimOptions {
            backlash_m: backlash::backlash_m(config, &pair),
            damping_ratio: config.dynamics.damping,
            reference: ReferenceLength::Metres(l),
            error_amplitude_m: None,
            density_kg_per_m3: STEEL_DENSITY_KG_PER_M3,
            inertia: InertiaModel::Ring,
        };
        let r = from_gear_pair(&pair, mesh_stiffness_mean_n_per_m, &options)?;
        let masses_kg = [0, 1].map(|i| {
            annulus_mass_kg(
                STEEL_DENSITY_KG_PER_M3,
                pair.face_width_m,
                r.body_radii_m[i],
            )
        });
        let ends = [m.motor_inertia_kg_m2, m.load_inertia_kg_m2];
        let kb = m.bearing_stiffness_n_per_m;
        // c_b = 2 zeta_b sqrt(k_b m_gear), 0 for a rigid bearing.
        let damping = |k: [f64; 2], z: [f64; 2]| {
            [0, 1].map(|i| {
                if k[i].is_finite() {
                    2.0 * z[i] * (k[i] * masses_kg[i]).sqrt()
                } else {
                    0.0
                }
            })
        };
        let bearing_damping_n_s_per_m = damping(kb, m.bearing_damping_ratio);
        let shaft_damping_n_m_s_per_rad = [0, 1].map(|i| match ends[i] {
            Some(j) => {
                let gi = r.inertia_kg_m2[i];
                let ieq = j * gi / (j + gi);
                2.0 * m.shaft_damping_ratio[i] * (m.shaft_stiffness_n_m_per_rad[i] * ieq).sqrt()
            }
            None => 0.0,
        });
        let sys = LumpedSystem {
            mesh_stiffness_mean_n_per_m,
            equivalent_mass_kg: r.system.equivalent_mass_kg,
            masses_kg,
            inertias_kg_m2: r.inertia_kg_m2,
            base_radius_m: r.base_radius_m,
            bearing_stiffness_n_per_m: kb,
            bearing_damping_n_s_per_m,
            bearing_clearance_m: m.bearing_clearance_um.map(|c| c * 1e-6),
            end_inertias_kg_m2: ends,
            shaft_stiffness_n_m_per_rad: m.shaft_stiffness_n_m_per_rad,
            shaft_damping_n_m_s_per_rad,
            reference_length_m: l,
            omega_n_rad_s: r.nondimensional.omega_n_rad_s,
            mesh_frequency_rad_s: r.nondimensional.omega_h_rad_s,
            driven_teeth: pair.driven.teeth,
            cross_bearing_stiffness_n_per_m: m.cross_stiffness(),
            cross_bearing_damping_n_s_per_m: damping(m.cross_stiffness(), m.cross_damping_ratio()),
            planar: false,
        };
        sys.check_conditioning()?;
        Ok(sys)
    }

    /// Refuse a system whose natural frequencies span more than [`MAX_MODE_RATIO`] (values in
    /// range that combine badly: a tiny inertia on a stiff shaft), naming the `[mdof]` keys.
    fn check_conditioning(&self) -> Result<()> {
        // All eigenvalues of M^-1/2 K M^-1/2 but the smallest (the rigid rotation of the drive
        // train): a physical one lost in rounding reads as (near) zero and fails the span.
        let (_, m, k) = self.mass_stiffness();
        let mih = DMatrix::from_diagonal(&m.map_diagonal(|v| 1.0 / v.sqrt()));
        let a = &mih * &k * &mih;
        let mut lam: Vec<f64> = SymmetricEigen::new((&a + a.transpose()) * 0.5)
            .eigenvalues
            .iter()
            .copied()
            .collect();
        lam.sort_by(f64::total_cmp);
        let f: Vec<f64> = lam.iter().skip(1).map(|l| l.max(0.0).sqrt()).collect();
        if let (Some(lo), Some(hi)) = (f.first(), f.last()) {
            let span = hi / lo;
            if span.is_nan() || span > MAX_MODE_RATIO {
                return Err(Error::invalid(
                    "mdof (bearing_stiffness_n_per_m, *_inertia_kg_m2, shaft_stiffness_n_m_per_rad)",
                    format!(
                        "natural frequencies from {} to {} Hz",
                        crate::error::fmt_num(lo / std::f64::consts::TAU),
                        crate::error::fmt_num(hi / std::f64::consts::TAU)
                    ),
                    format!(
                        "a span of at most {MAX_MODE_RATIO:e} (make the stiffest bearing rigid \
                         with inf, or bring the inertias and stiffnesses closer to the gears')"
                    ),
                ));
            }
        }
        Ok(())
    }

    /// The system of `config` with its unworn mean mesh stiffness from the gear physics.
    pub fn from_config(config: &Config) -> Result<Self> {
        let km = crate::stiffness::unworn(config)?.reference_mean_n_per_m;
        Self::new(config, km)
    }

    /// The model's nondimensional parameters ([`param`]) for
    /// [`crate::dynamics::TrajectoryParams::model_params`].
    pub fn model_params(&self) -> [f64; crate::dynamics::params::MODEL_PARAMS] {
        let me = self.equivalent_mass_kg;
        let km = self.mesh_stiffness_mean_n_per_m;
        let z = (km * me).sqrt();
        let mut p = [0.0; crate::dynamics::params::MODEL_PARAMS];
        for i in 0..2 {
            let r = self.base_radius_m[i];
            if self.bearing_stiffness_n_per_m[i].is_finite() {
                p[param::MU1 + i] = me / self.masses_kg[i];
                p[param::KAPPA1 + i] = self.bearing_stiffness_n_per_m[i] / km;
                p[param::GAMMA1 + i] = self.bearing_damping_n_s_per_m[i] / z;
                p[param::CLEAR1 + i] = self.bearing_clearance_m[i] / self.reference_length_m;
            }
            p[param::RHO1 + i] = me * r * r / self.inertias_kg_m2[i];
            if let Some(j) = self.end_inertias_kg_m2[i] {
                p[param::RHO_M + i] = me * r * r / j;
                p[param::SIGMA1 + i] = self.shaft_stiffness_n_m_per_rad[i] / (r * r * km);
                p[param::GAMMA_S1 + i] = self.shaft_damping_n_m_s_per_rad[i] / (r * r * z);
            }
        }
        p
    }

    /// The linearised undamped system at the mean mesh stiffness in physical coordinates:
    /// the degree-of-freedom names, the mass matrix `M` and the stiffness matrix `K`
    /// (kg and kg m^2; N/m, N m/rad and N for the couplings). Coordinates: `theta_m` (with a
    /// motor shaft), `theta_1`, `theta_2`, `theta_L` (with a load shaft), `y_1`, `y_2` (with
    /// finite bearings), `x_1`, `x_2` (the planar system's finite cross bearings); bearings with a clearance linearised as loaded (outside the
    /// clearance). The potential is `K_m delta^2 / 2 + sum k_bi y_i^2 / 2 + sum k_si phi_i^2 / 2`,
    /// `delta = r_b1 theta_1 - r_b2 theta_2 + y_1 - y_2`.
    pub fn mass_stiffness(&self) -> (Vec<&'static str>, DMatrix<f64>, DMatrix<f64>) {
        let mut names = Vec::new();
        let mut mass = Vec::new();
        let idx = |names: &Vec<&'static str>, n: &str| names.iter().position(|m| *m == n);
        if let Some(j) = self.end_inertias_kg_m2[0] {
            names.push("theta_m");
            mass.push(j);
        }
        names.push("theta_1");
        mass.push(self.inertias_kg_m2[0]);
        names.push("theta_2");
        mass.push(self.inertias_kg_m2[1]);
        if let Some(j) = self.end_inertias_kg_m2[1] {
            names.push("theta_L");
            mass.push(j);
        }
        for (i, n) in ["y_1", "y_2"].into_iter().enumerate() {
            if self.bearing_stiffness_n_per_m[i].is_finite() {
                names.push(n);
                mass.push(self.masses_kg[i]);
            }
        }
        for (i, n) in ["x_1", "x_2"].into_iter().enumerate() {
            if self.planar && self.cross_bearing_stiffness_n_per_m[i].is_finite() {
                names.push(n);
                mass.push(self.masses_kg[i]);
            }
        }
        let n = names.len();
        let m = DMatrix::from_diagonal(&nalgebra::DVector::from_vec(mass));
        let mut k = DMatrix::zeros(n, n);
        // Mesh: delta = g . q.
        let mut g = nalgebra::DVector::zeros(n);
        g[idx(&names, "theta_1").unwrap()] = self.base_radius_m[0];
        g[idx(&names, "theta_2").unwrap()] = -self.base_radius_m[1];
        if let Some(i) = idx(&names, "y_1") {
            g[i] = 1.0;
        }
        if let Some(i) = idx(&names, "y_2") {
            g[i] = -1.0;
        }
        k += self.mesh_stiffness_mean_n_per_m * &g * g.transpose();
        for (i, nm) in ["y_1", "y_2"].into_iter().enumerate() {
            if let Some(j) = idx(&names, nm) {
                k[(j, j)] += self.bearing_stiffness_n_per_m[i];
            }
        }
        // Across the line of action only the bearings hold the bodies: the normal mesh force
        // does not depend on x_i, and friction (non-conservative, mu F_j sgn(u_s)) is left out
        // of the undamped linearisation, so the x modes are m_i x_i'' + k_xi x_i = 0.
        for (i, nm) in ["x_1", "x_2"].into_iter().enumerate() {
            if let Some(j) = idx(&names, nm) {
                k[(j, j)] += self.cross_bearing_stiffness_n_per_m[i];
            }
        }
        for (i, (a, b)) in [("theta_m", "theta_1"), ("theta_2", "theta_L")]
            .into_iter()
            .enumerate()
        {
            if let (Some(a), Some(b)) = (idx(&names, a), idx(&names, b)) {
                let ks = self.shaft_stiffness_n_m_per_rad[i];
                k[(a, a)] += ks;
                k[(b, b)] += ks;
                k[(a, b)] -= ks;
                k[(b, a)] -= ks;
            }
        }
        (names, m, k)
    }

    /// Natural frequencies (rad/s, ascending) and mode shapes (one list per mode, rotations as
    /// line-of-action displacements `r_b theta`, scaled to a largest component of +1) of the undamped linearised system, without the
    /// rigid-body rotation of the drive train (the zero eigenvalue of the semi-definite `K`).
    pub fn modes(&self) -> (Vec<&'static str>, Vec<f64>, Vec<Vec<f64>>) {
        let (names, m, k) = self.mass_stiffness();
        let mi = m.map_diagonal(|v| 1.0 / v.sqrt());
        let mih = DMatrix::from_diagonal(&mi);
        let a = &mih * &k * &mih;
        let a = (&a + a.transpose()) * 0.5;
        let eig = SymmetricEigen::new(a);
        let lmax = eig.eigenvalues.iter().fold(0.0f64, |a, &b| a.max(b.abs()));
        let mut order: Vec<usize> = (0..names.len())
            .filter(|&i| eig.eigenvalues[i] > 1e-9 * lmax)
            .collect();
        order.sort_by(|&a, &b| eig.eigenvalues[a].total_cmp(&eig.eigenvalues[b]));
        let freqs = order.iter().map(|&i| eig.eigenvalues[i].sqrt()).collect();
        let shapes = order
            .iter()
            .map(|&i| {
                let mut v = &mih * eig.eigenvectors.column(i);
                for (j, n) in names.iter().enumerate() {
                    v[j] *= match *n {
                        "theta_m" | "theta_1" => self.base_radius_m[0],
                        "theta_2" | "theta_L" => self.base_radius_m[1],
                        _ => 1.0,
                    };
                }
                let big = v
                    .iter()
                    .fold(0.0f64, |a, &b| if b.abs() > a.abs() { b } else { a });
                v.iter().map(|x| x / big).collect()
            })
            .collect();
        (names, freqs, shapes)
    }
}

/// One crossing of a Campbell diagram: mesh harmonic `harmonic` meets natural frequency
/// `mode` at the driven-gear speed `driven_speed_rpm`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Crossing {
    /// Mode index (0-based, ascending frequency).
    pub mode: usize,
    /// Mesh harmonic `h` (1 = the mesh frequency).
    pub harmonic: u32,
    /// The natural frequency, Hz.
    pub frequency_hz: f64,
    /// Driven-gear speed at which `h z_2 n / 60 = f`, rpm.
    pub driven_speed_rpm: f64,
}

/// What `gearwear modes` reports: the linearised natural frequencies and mode shapes at the
/// mean mesh stiffness, the masses, inertias and stiffnesses used, and the Campbell crossings.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ModesReport {
    /// The model (`study`/`pairwise`: rigid bearings, no shafts; `mdof`: the `[mdof]` section).
    pub model: String,
    /// Degrees of freedom of the mode shapes (`theta_*` as `r_b theta`, m; `y_*`, m).
    pub dofs: Vec<&'static str>,
    /// Natural frequencies, Hz, ascending (the drive train's rigid rotation excluded).
    pub natural_frequencies_hz: Vec<f64>,
    /// The same as ratios to `omega_n = sqrt(K_m / m_e)`: the `w_h` at which the mesh frequency
    /// meets each mode.
    pub w_h_ratios: Vec<f64>,
    /// Mode shapes, one list per mode over `dofs`, largest component +1.
    pub mode_shapes: Vec<Vec<f64>>,
    /// Gear body masses `[driving, driven]`, kg.
    pub masses_kg: [f64; 2],
    /// Inertias, kg m^2 (`motor`, `load` omitted without a shaft).
    pub inertias_kg_m2: Inertias,
    /// Bearing stiffness, N/m (a side omitted: rigid bearing).
    pub bearing_stiffness_n_per_m: Sides,
    /// Shaft stiffness, N m/rad (`driving` = motor side, `driven` = load side; omitted: no shaft).
    pub shaft_stiffness_n_m_per_rad: Sides,
    /// Mean (unworn) mesh stiffness `K_m`, N/m.
    pub mesh_stiffness_mean_n_per_m: f64,
    /// Equivalent mass `m_e`, kg.
    pub equivalent_mass_kg: f64,
    /// `omega_n / 2 pi`, Hz.
    pub omega_n_hz: f64,
    /// Mesh frequency at the configured speed, Hz.
    pub mesh_frequency_hz: f64,
    /// Driven-gear teeth `z_2`.
    pub driven_teeth: u32,
    /// Bearing stiffness across the line of action, N/m (the planar system only; a side
    /// omitted: rigid).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub cross_bearing_stiffness_n_per_m: Option<Sides>,
    /// Speeds at which the first `harmonics` mesh harmonics meet each natural frequency.
    pub campbell: Vec<Crossing>,
}

/// Inertias of the drive train, kg m^2 (JSON without nulls: absent ends are omitted).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Inertias {
    /// Driving gear.
    pub driving: f64,
    /// Driven gear.
    pub driven: f64,
    /// Motor (with a motor shaft).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub motor: Option<f64>,
    /// Load (with a load shaft).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load: Option<f64>,
}

/// A value per side of the mesh (omitted where the element is rigid or absent).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Sides {
    /// Driving side.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub driving: Option<f64>,
    /// Driven side.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub driven: Option<f64>,
}

impl Sides {
    fn of(v: [Option<f64>; 2]) -> Self {
        Sides {
            driving: v[0],
            driven: v[1],
        }
    }
}

impl ModesReport {
    /// The report of `sys` (seen by `model`) with the crossings of `harmonics` mesh harmonics.
    pub fn new(sys: &LumpedSystem, model: super::ModelKind, harmonics: u32) -> Self {
        let (dofs, w, mode_shapes) = sys.modes();
        let tau = std::f64::consts::TAU;
        let f: Vec<f64> = w.iter().map(|w| w / tau).collect();
        let z2 = sys.driven_teeth;
        let campbell = (0..f.len())
            .flat_map(|mode| {
                let f = &f;
                (1..=harmonics).map(move |h| Crossing {
                    mode,
                    harmonic: h,
                    frequency_hz: f[mode],
                    driven_speed_rpm: 60.0 * f[mode] / (h as f64 * z2 as f64),
                })
            })
            .collect();
        let finite = |v: f64| v.is_finite().then_some(v);
        ModesReport {
            model: model.to_string(),
            dofs,
            w_h_ratios: w.iter().map(|w| w / sys.omega_n_rad_s).collect(),
            natural_frequencies_hz: f,
            mode_shapes,
            masses_kg: sys.masses_kg,
            inertias_kg_m2: Inertias {
                driving: sys.inertias_kg_m2[0],
                driven: sys.inertias_kg_m2[1],
                motor: sys.end_inertias_kg_m2[0],
                load: sys.end_inertias_kg_m2[1],
            },
            bearing_stiffness_n_per_m: Sides::of(sys.bearing_stiffness_n_per_m.map(finite)),
            shaft_stiffness_n_m_per_rad: Sides::of(
                [0, 1]
                    .map(|i| sys.end_inertias_kg_m2[i].map(|_| sys.shaft_stiffness_n_m_per_rad[i])),
            ),
            mesh_stiffness_mean_n_per_m: sys.mesh_stiffness_mean_n_per_m,
            equivalent_mass_kg: sys.equivalent_mass_kg,
            omega_n_hz: sys.omega_n_rad_s / tau,
            mesh_frequency_hz: sys.mesh_frequency_rad_s / tau,
            driven_teeth: z2,
            cross_bearing_stiffness_n_per_m: sys
                .planar
                .then(|| Sides::of(sys.cross_bearing_stiffness_n_per_m.map(finite))),
            campbell,
        }
    }
}

/// The lumped system a model sees for `config`: the `[mdof]` section for `mdof` (and across the
/// line of action too for `planar`), rigid
/// bearings and no shafts (the single-degree-of-freedom system) for the others.
pub fn system_for(config: &Config, model: super::ModelKind) -> Result<LumpedSystem> {
    if model.inputs().lumped {
        let mut sys = LumpedSystem::from_config(config)?;
        sys.planar = model.inputs().cross;
        sys.check_conditioning()?;
        Ok(sys)
    } else {
        let c = Config {
            mdof: MdofConfig::rigid(),
            ..config.clone()
        };
        LumpedSystem::from_config(&c)
    }
}
