//! From the physical gear pair to the nondimensional model of physics.md §5.
//!
//! The single-degree-of-freedom torsional model of a gear pair (Kahraman & Singh, *J. Sound
//! Vib.* 142 (1990) 49–75; the study's eq. for the dynamic transmission error) is
//!
//! `m_e e'' + c e' + K(t) f(e) = F + m_e e_h omega_h^2 cos(omega_h t + psi)`
//!
//! with `e` the dynamic transmission error along the line of action, the equivalent mass
//! `m_e = I1 I2 / (I1 r_b2^2 + I2 r_b1^2)`, the normal force `F = T1 / r_b1` and a static
//! transmission error `e_h cos(omega_h t)`. With `tau = omega_n t`, `omega_n = sqrt(K_m / m_e)`
//! and `x = e / l` for a reference length `l`:
//!
//! `x'' + 2 xi x' + kbar(tau) f(x) = F_m + f_h w_h^2 cos(w_h tau + psi)`,
//! `xi = c / (2 sqrt(K_m m_e))`, `w_h = omega_h / omega_n`, `F_m = F / (K_m l)`,
//! `f_h = e_h / l`, `b = b_phys / l`.
//!
//! Assumptions stated where they are made: gear bodies as steel (7850 kg/m^3 unless given)
//! annuli from the bore to the pitch circle (the teeth fill about half of the ring between the
//! root and tip circles, whose middle is near the pitch circle) or as solid discs of the pitch
//! radius; shafts, bearings and the rest of the drive train are not included.

use crate::error::{check_non_negative, check_positive, Error, Result};
use crate::gear::GearPair;
use serde::{Deserialize, Serialize};

/// Density of steel, kg/m^3, used when the configuration gives none.
pub const STEEL_DENSITY_KG_PER_M3: f64 = 7850.0;

/// How a gear body's mass moment of inertia is modelled.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum InertiaModel {
    /// Annulus from the bore radius to the pitch radius (the default).
    #[default]
    Ring,
    /// Solid disc of the pitch radius (no bore).
    Disc,
}

impl std::str::FromStr for InertiaModel {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        match s {
            "ring" => Ok(InertiaModel::Ring),
            "disc" => Ok(InertiaModel::Disc),
            _ => Err(Error::invalid("inertia", s, "ring or disc")),
        }
    }
}

impl std::fmt::Display for InertiaModel {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(match self {
            InertiaModel::Ring => "ring",
            InertiaModel::Disc => "disc",
        })
    }
}

/// Polar mass moment of inertia of an annulus (a disc when `inner_radius_m = 0`) of uniform
/// density: `I = (pi / 2) rho w (r_o^4 - r_i^4)`, kg m^2.
pub fn annulus_inertia_kg_m2(
    density_kg_per_m3: f64,
    width_m: f64,
    inner_radius_m: f64,
    outer_radius_m: f64,
) -> Result<f64> {
    check_positive("density_kg_per_m3", density_kg_per_m3)?;
    check_positive("width_m", width_m)?;
    check_non_negative("inner_radius_m", inner_radius_m)?;
    check_positive("outer_radius_m", outer_radius_m)?;
    if inner_radius_m >= outer_radius_m {
        return Err(Error::invalid(
            "inner_radius_m",
            inner_radius_m,
            format!("< outer radius ({outer_radius_m} m)"),
        ));
    }
    Ok(0.5
        * std::f64::consts::PI
        * density_kg_per_m3
        * width_m
        * (outer_radius_m.powi(4) - inner_radius_m.powi(4)))
}

/// Equivalent mass of the pair on the line of action,
/// `m_e = I1 I2 / (I1 r_b2^2 + I2 r_b1^2)`, kg (Kahraman & Singh 1990).
pub fn equivalent_mass_kg(inertia_kg_m2: [f64; 2], base_radius_m: [f64; 2]) -> Result<f64> {
    for (name, v) in [
        ("inertia_driving_kg_m2", inertia_kg_m2[0]),
        ("inertia_driven_kg_m2", inertia_kg_m2[1]),
        ("base_radius_driving_m", base_radius_m[0]),
        ("base_radius_driven_m", base_radius_m[1]),
    ] {
        check_positive(name, v)?;
    }
    let [i1, i2] = inertia_kg_m2;
    let [r1, r2] = base_radius_m;
    Ok(i1 * i2 / (i1 * r2 * r2 + i2 * r1 * r1))
}

/// Which length the displacement is measured in.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum ReferenceLength {
    /// `l = b_phys` (half the backlash), so that `b = 1` (Kahraman & Singh's convention).
    HalfBacklash,
    /// A given length in metres (e.g. 1 um).
    Metres(f64),
}

/// The lumped physical system on the line of action.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PhysicalSystem {
    /// Mean mesh stiffness `K_m`, N/m.
    pub mean_stiffness_n_per_m: f64,
    /// Equivalent mass `m_e`, kg.
    pub equivalent_mass_kg: f64,
    /// Normal force on the line of action `F`, N.
    pub normal_force_n: f64,
    /// Mesh frequency `omega_h`, rad/s.
    pub mesh_frequency_rad_s: f64,
    /// Half backlash `b_phys` along the line of action, m.
    pub half_backlash_m: f64,
    /// Damping ratio `xi`.
    pub damping_ratio: f64,
    /// Amplitude `e_h` of the static transmission error, m (`None`: not given).
    pub error_amplitude_m: Option<f64>,
}

/// The nondimensional parameters and the scales that connect them to the physical system.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Nondimensional {
    /// Natural frequency `omega_n = sqrt(K_m / m_e)`, rad/s.
    pub omega_n_rad_s: f64,
    /// Mesh frequency `omega_h`, rad/s.
    pub omega_h_rad_s: f64,
    /// `w_h = omega_h / omega_n`.
    pub w_h: f64,
    /// Reference length `l`, m.
    pub reference_length_m: f64,
    /// Mean load `F_m = F / (K_m l)`.
    pub load: f64,
    /// Half backlash `b = b_phys / l`.
    pub backlash: f64,
    /// Damping ratio `xi` (unchanged).
    pub damping: f64,
    /// Viscous mesh damping `c = 2 xi sqrt(K_m m_e)`, N s/m.
    pub damping_n_s_per_m: f64,
    /// `f_h = e_h / l` (`None` when no error amplitude was given).
    pub fh: Option<f64>,
    /// Static deflection `F / K_m`, m.
    pub static_deflection_m: f64,
    /// One unit of nondimensional time `1 / omega_n`, s.
    pub time_unit_s: f64,
}

/// Convert the physical system to the nondimensional parameters.
pub fn nondimensionalise(
    sys: &PhysicalSystem,
    reference: ReferenceLength,
) -> Result<Nondimensional> {
    let k = check_positive("mean_stiffness_n_per_m", sys.mean_stiffness_n_per_m)?;
    let m = check_positive("equivalent_mass_kg", sys.equivalent_mass_kg)?;
    let f = crate::error::check_range("normal_force_n", sys.normal_force_n, -1e9, 1e9)?;
    let wh = check_positive("mesh_frequency_rad_s", sys.mesh_frequency_rad_s)?;
    let bp = check_non_negative("half_backlash_m", sys.half_backlash_m)?;
    let xi = check_non_negative("damping_ratio", sys.damping_ratio)?;
    let l = match reference {
        ReferenceLength::HalfBacklash => {
            if bp == 0.0 {
                return Err(Error::invalid(
                    "reference_length",
                    "half-backlash",
                    "a given length when the backlash is 0",
                ));
            }
            bp
        }
        ReferenceLength::Metres(l) => check_positive("reference_length_m", l)?,
    };
    let fh = match sys.error_amplitude_m {
        None => None,
        Some(e) => Some(check_non_negative("error_amplitude_m", e)? / l),
    };
    let omega_n = (k / m).sqrt();
    Ok(Nondimensional {
        omega_n_rad_s: omega_n,
        omega_h_rad_s: wh,
        w_h: wh / omega_n,
        reference_length_m: l,
        load: f / (k * l),
        backlash: bp / l,
        damping: xi,
        damping_n_s_per_m: 2.0 * xi * (k * m).sqrt(),
        fh,
        static_deflection_m: f / k,
        time_unit_s: 1.0 / omega_n,
    })
}

/// Options of the gear-pair conversion (`gearwear nondim`).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NondimOptions {
    /// Total backlash along the line of action, m (the dead zone is `+- backlash / 2`).
    pub backlash_m: f64,
    /// Damping ratio `xi`.
    pub damping_ratio: f64,
    /// Reference length.
    pub reference: ReferenceLength,
    /// Static transmission error amplitude `e_h`, m, if known.
    pub error_amplitude_m: Option<f64>,
    /// Density of both gears, kg/m^3.
    pub density_kg_per_m3: f64,
    /// Body model for the inertias.
    pub inertia: InertiaModel,
}

/// Everything `gearwear nondim` prints: the bodies, the lumped system and the result.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NondimReport {
    /// The options used.
    pub options: NondimOptions,
    /// Inner and outer radius of each body model, m (`[driving, driven]`).
    pub body_radii_m: [[f64; 2]; 2],
    /// Polar moments of inertia `[I1, I2]`, kg m^2.
    pub inertia_kg_m2: [f64; 2],
    /// Base radii `[r_b1, r_b2]`, m.
    pub base_radius_m: [f64; 2],
    /// Driven-gear speed, rpm.
    pub driven_speed_rpm: f64,
    /// Mesh frequency, Hz.
    pub mesh_frequency_hz: f64,
    /// The lumped system on the line of action.
    pub system: PhysicalSystem,
    /// The nondimensional parameters.
    pub nondimensional: Nondimensional,
    /// Driven-gear speed at which `w_h = 1` (primary resonance), rpm.
    pub driven_speed_for_unit_w_h_rpm: f64,
}

/// Convert a gear pair (geometry, speed, torque from [`GearPair`]) with the mean mesh
/// stiffness `K_m` (N/m; from [`crate::stiffness::unworn`]) to the nondimensional model.
pub fn from_gear_pair(
    pair: &GearPair,
    mean_stiffness_n_per_m: f64,
    options: &NondimOptions,
) -> Result<NondimReport> {
    check_non_negative("backlash_m", options.backlash_m)?;
    let radii = |g: &crate::gear::Gear| match options.inertia {
        InertiaModel::Ring => [g.bore_radius_m, g.pitch_radius_m],
        InertiaModel::Disc => [0.0, g.pitch_radius_m],
    };
    let body_radii_m = [radii(&pair.driving), radii(&pair.driven)];
    let inertia = |r: [f64; 2]| {
        annulus_inertia_kg_m2(options.density_kg_per_m3, pair.face_width_m, r[0], r[1])
    };
    let inertia_kg_m2 = [inertia(body_radii_m[0])?, inertia(body_radii_m[1])?];
    let base_radius_m = [pair.driving.base_radius_m, pair.driven.base_radius_m];
    let m_e = equivalent_mass_kg(inertia_kg_m2, base_radius_m)?;
    let z2 = pair.driven.teeth as f64;
    let omega_h = z2 * pair.driven_speed_rad_s;
    let system = PhysicalSystem {
        mean_stiffness_n_per_m,
        equivalent_mass_kg: m_e,
        normal_force_n: pair.normal_force_n,
        mesh_frequency_rad_s: omega_h,
        half_backlash_m: 0.5 * options.backlash_m,
        damping_ratio: options.damping_ratio,
        error_amplitude_m: options.error_amplitude_m,
    };
    let nd = nondimensionalise(&system, options.reference)?;
    let rad_s_to_rpm = 60.0 / std::f64::consts::TAU;
    Ok(NondimReport {
        options: options.clone(),
        body_radii_m,
        inertia_kg_m2,
        base_radius_m,
        driven_speed_rpm: pair.driven_speed_rad_s * rad_s_to_rpm,
        mesh_frequency_hz: omega_h / std::f64::consts::TAU,
        driven_speed_for_unit_w_h_rpm: nd.omega_n_rad_s / z2 * rad_s_to_rpm,
        system,
        nondimensional: nd,
    })
}
