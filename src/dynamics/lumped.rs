//! The lumped torsional–lateral system of the multi-degree-of-freedom model
//! ([`crate::dynamics::model::mdof`]) built from the `[mdof]` configuration section
//! ([`crate::config::mdof`]: bearings, shafts, extra inertias): the physical masses, inertias and stiffnesses, the nondimensional model
//! parameters, and the linearised mass and stiffness matrices with their natural frequencies
//! and mode shapes (`gearwear modes`).
//!
//! The gear bodies are those of [`crate::dynamics::nondim`] (steel annuli from the bore to the
//! pitch circle): masses `m_i = rho pi w (r_o^2 - r_i^2)`, inertias as `nondim` computes them.
//! Time and length scales are the study model's: `omega_n = sqrt(K_m / m_e)`, `l` the
//! configured reference length (`gear::backlash::reference_length_m`).

use super::nondim::{
    from_gear_pair, InertiaModel, NondimOptions, ReferenceLength, STEEL_DENSITY_KG_PER_M3,
};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::gear::{backlash, GearPair};
use nalgebra::{DMatrix, SymmetricEigen};
use serde::Serialize;

pub use crate::config::mdof::{
    MdofConfig, DEFAULT_BEARING_DAMPING_RATIO, DEFAULT_BEARING_STIFFNESS_N_PER_M,
    DEFAULT_SHAFT_DAMPING_RATIO, MAX_BEARING_N_PER_M, MAX_INERTIA_KG_M2, MAX_SHAFT_N_M_PER_RAD,
    MIN_BEARING_N_PER_M, MIN_INERTIA_KG_M2,
};

/// Largest ratio of the fastest to the slowest natural frequency of the linearised system:
/// the symmetric eigen-solver resolves eigenvalues to about `eps * lambda_max`, so a ratio of
/// 1e4 (1e8 in eigenvalue) keeps the slowest to 1e-8, and the integrator's step, set by the
/// mesh period, does not have to follow a mode 1e4 times faster than the slowest.
pub const MAX_MODE_RATIO: f64 = 1e4;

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
