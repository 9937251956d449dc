//! `[mdof]`: the bearings, shafts and extra inertias of the multi-degree-of-freedom models, as
//! data with their ranges. The lumped system built from them is `crate::dynamics::lumped`.

use crate::error::{Error, Result};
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
