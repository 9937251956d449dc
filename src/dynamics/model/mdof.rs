//! The torsional–lateral multi-degree-of-freedom model (issue 11): the pair-wise mesh force of
//! [`super::pairwise`] between two gear bodies that rotate, translate along the line of action on
//! their bearings (stiffness `k_b1`, `k_b2`, damping `c_b1`, `c_b2`, an optional radial
//! clearance as Kahraman & Singh, *J. Sound Vib.* 144 (1991) 469–506, model it), and optionally
//! are joined by torsional shafts to a motor and a load inertia (the 6-DOF configuration).
//!
//! # Coordinates (physical, then nondimensional)
//! `theta_m, theta_1, theta_2, theta_L` rotations of motor, driving gear, driven gear, load;
//! `y_1, y_2` translations of the gear centres along the line of action, positive in the
//! direction the driving gear pushes the driven one. The mesh deflection is
//! `delta = r_b1 theta_1 - r_b2 theta_2 + y_1 - y_2`, the mesh force `W = c_m x' + K(t) f(.)`.
//! The torsional system is semi-definite (the free rotation of the drive train), so, as Kahraman
//! & Singh do, the rigid-body rotation is eliminated and the state holds relative coordinates
//! only, which keeps it bounded (Poincaré sections and classification need that):
//!
//! * `x = (delta - e(t)) / l`, the mesh deflection less the static transmission error, the
//!   headline coordinate (the study model's `x`);
//! * `y_i / l`, the bearing displacements;
//! * `p_1 = r_b1 (theta_m - theta_1) / l - p_1s`, `p_2 = r_b2 (theta_2 - theta_L) / l - p_2s`,
//!   the shaft twists at the base circles less their static values (`sigma_i p_is = F_m`).
//!
//! Time `tau = omega_n t`, `omega_n = sqrt(K_m / m_e)`, and the reference length `l` are the
//! study model's. With `w = 2 xi x' + sum_j kbar_j max(0, x - b - ebar_j) + kbar_back min(0, x + b)`
//! (the pair-wise mesh force over `K_m l`), `s_i = sigma_i p_i + gamma_si p_i'` (the shaft force
//! beyond the static one over `K_m l`) and `g_i(y) = y - clamp(y, -c_i, c_i)`:
//!
//! ```text
//! y_1'' = mu_1 (-w - gamma_1 y_1' - kappa_1 g_1(y_1))
//! y_2'' = mu_2 ( w - gamma_2 y_2' - kappa_2 g_2(y_2))
//! p_1'' = -(rho_m + rho_1) s_1 + rho_1 (w - F_m)
//! p_2'' = -(rho_2 + rho_L) s_2 + rho_2 (w - F_m)
//! x''   = F_m + f_h w_h^2 cos(w_h tau + psi) - w + rho_1 s_1 + rho_2 s_2 + y_1'' - y_2''
//! ```
//!
//! with `mu_i = m_e / m_i`, `kappa_i = k_bi / K_m`, `gamma_i = c_bi / sqrt(K_m m_e)`,
//! `c_i = clearance_i / l`, `rho_i = m_e r_bi^2 / I_i` (`rho_1 + rho_2 = 1`),
//! `rho_m = m_e r_b1^2 / I_m`, `rho_L = m_e r_b2^2 / I_L`, `sigma_i = k_si / (r_bi^2 K_m)`,
//! `gamma_si = c_si / (r_bi^2 sqrt(K_m m_e))`. A rigid bearing is `mu_i = 0` (no `y_i` motion),
//! an absent shaft has every shaft coefficient 0 (the torque is applied at the gear), so with
//! rigid bearings and no shafts the `x` equation is the pair-wise model's (see below).
//!
//! # Parameters ([`TrajectoryParams::model_params`], see [`param`])
//! `[mu_1, mu_2, kappa_1, kappa_2, gamma_1, gamma_2, c_1, c_2, rho_1, rho_2, rho_m, rho_L,
//! sigma_1, sigma_2, gamma_s1, gamma_s2]`; shaft `i` exists when its `rho_m` / `rho_L` is > 0.
//! [`crate::dynamics::lumped`] computes them from the configuration.
//!
//! # Arithmetic, in order (mirrored by `shaders/models/mdof.wgsl`)
//! `a_0` is the pair-wise model's `v'` computed by exactly its operations; then `w = g - a_0`,
//! `a_y1 = madd(-mu_1 kappa_1, g_1, madd(-mu_1 gamma_1, y_1', -mu_1 * w))`,
//! `a_y2 = madd(-mu_2 kappa_2, g_2, madd(-mu_2 gamma_2, y_2', mu_2 * w))`,
//! `s_i = madd(sigma_i, p_i, gamma_si * p_i')`,
//! `a_pi = madd(-(rho_m + rho_i), s_i, madd(rho_i, w, -(rho_i F_m)))` (`-(rho_i F_m)` a step
//! constant: a run-time `w - F_m` after `w = (t + F_m) - a_0` is a pattern lavapipe's shader
//! compiler evaluates differently, which broke f32 CPU = GPU),
//! `x'' = a_0 + madd(rho_1, s_1, madd(rho_2, s_2, a_y1 - a_y2))`. With rigid bearings and no
//! shafts the bracket is exactly 0, so `x, x'` are the pair-wise model's **bit for bit**.
//! Tangent: `da_0` as the pair-wise tangent, `dw = -da_0`, `dg_i = dy_i if g_i != 0 else 0`,
//! and the same combinations.

use super::pairwise::{engaged_stiffness, mesh_accel, mesh_forces};
use super::study::{mesh_consts, NEG_TWO_XI};
use super::Model;
use crate::dynamics::params::TrajectoryParams;
use crate::dynamics::arith::{dead_zone_edges, Arith};

/// Indices of the model's entries in [`TrajectoryParams::model_params`].
pub mod param {
    /// `mu_1 = m_e / m_1` (0: rigid driving-gear bearing).
    pub const MU1: usize = 0;
    /// `mu_2 = m_e / m_2` (0: rigid driven-gear bearing).
    pub const MU2: usize = 1;
    /// `kappa_1 = k_b1 / K_m`.
    pub const KAPPA1: usize = 2;
    /// `kappa_2 = k_b2 / K_m`.
    pub const KAPPA2: usize = 3;
    /// `gamma_1 = c_b1 / sqrt(K_m m_e)`.
    pub const GAMMA1: usize = 4;
    /// `gamma_2 = c_b2 / sqrt(K_m m_e)`.
    pub const GAMMA2: usize = 5;
    /// `c_1 = clearance_1 / l`.
    pub const CLEAR1: usize = 6;
    /// `c_2 = clearance_2 / l`.
    pub const CLEAR2: usize = 7;
    /// `rho_1 = m_e r_b1^2 / I_1`.
    pub const RHO1: usize = 8;
    /// `rho_2 = m_e r_b2^2 / I_2`.
    pub const RHO2: usize = 9;
    /// `rho_m = m_e r_b1^2 / I_m` (0: no motor shaft).
    pub const RHO_M: usize = 10;
    /// `rho_L = m_e r_b2^2 / I_L` (0: no load shaft).
    pub const RHO_L: usize = 11;
    /// `sigma_1 = k_s1 / (r_b1^2 K_m)`.
    pub const SIGMA1: usize = 12;
    /// `sigma_2 = k_s2 / (r_b2^2 K_m)`.
    pub const SIGMA2: usize = 13;
    /// `gamma_s1 = c_s1 / (r_b1^2 sqrt(K_m m_e))`.
    pub const GAMMA_S1: usize = 14;
    /// `gamma_s2 = c_s2 / (r_b2^2 sqrt(K_m m_e))`.
    pub const GAMMA_S2: usize = 15;
}

impl crate::dynamics::lumped::LumpedSystem {
    /// The model's nondimensional parameters ([`param`]; this model's file says how the lumped system becomes its
    /// parameters, so the lumped system itself does not name them) for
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
}

/// Step-constant indices (after the five shared mesh constants).
pub(crate) mod c {
    pub const NMU1: usize = 5;
    pub const NMG1: usize = 6;
    pub const NMK1: usize = 7;
    pub const CL1: usize = 8;
    pub const NCL1: usize = 9;
    pub const MU2: usize = 10;
    pub const NMG2: usize = 11;
    pub const NMK2: usize = 12;
    pub const CL2: usize = 13;
    pub const NCL2: usize = 14;
    pub const RHO1: usize = 15;
    pub const SIG1: usize = 16;
    pub const GS1: usize = 17;
    pub const NA1: usize = 18;
    pub const RHO2: usize = 19;
    pub const SIG2: usize = 20;
    pub const GS2: usize = 21;
    pub const NA2: usize = 22;
    pub const NRL1: usize = 23;
    pub const NRL2: usize = 24;
    pub const LEN: usize = 25;
}

/// State components, in order.
pub mod s {
    /// Mesh deflection `x` and its rate.
    pub const X: usize = 0;
    /// `x'`.
    pub const V: usize = 1;
    /// Driving-gear bearing displacement `y_1 / l`.
    pub const Y1: usize = 2;
    /// Its rate.
    pub const VY1: usize = 3;
    /// Driven-gear bearing displacement `y_2 / l`.
    pub const Y2: usize = 4;
    /// Its rate.
    pub const VY2: usize = 5;
    /// Motor-shaft twist beyond the static one, `p_1`.
    pub const P1: usize = 6;
    /// Its rate.
    pub const VP1: usize = 7;
    /// Load-shaft twist beyond the static one, `p_2`.
    pub const P2: usize = 8;
    /// Its rate.
    pub const VP2: usize = 9;
}

/// The multi-degree-of-freedom model (a zero-sized marker; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct MdofModel;

/// True when trajectory parameters `mp` give bearing `i` (0, 1) a degree of freedom.
pub fn has_bearing(mp: &[f64], i: usize) -> bool {
    mp[param::MU1 + i] > 0.0
}

/// True when trajectory parameters `mp` give shaft `i` (0: motor, 1: load).
pub fn has_shaft(mp: &[f64], i: usize) -> bool {
    mp[param::RHO_M + i] > 0.0
}

impl MdofModel {
    /// The static equilibrium of the bearings at mean load `F_m` (the initial `y_1`, `y_2`):
    /// `kappa_i g_i(y_i) = -+F_m`, 0 for a rigid bearing.
    pub fn static_bearings(p: &TrajectoryParams) -> [f64; 2] {
        let mp = &p.model_params;
        let y = |i: usize, sign: f64| {
            if !has_bearing(mp, i) {
                return 0.0;
            }
            let k = mp[param::KAPPA1 + i];
            let c = mp[param::CLEAR1 + i];
            let d = p.load / k;
            sign * (d + c * d.signum())
        };
        [y(0, -1.0), y(1, 1.0)]
    }
}

impl Model for MdofModel {
    const KIND: super::ModelKind = super::ModelKind::Mdof;
    const NAME: &'static str = "mdof";
    const SUMMARY: &'static str = "the pair-wise mesh between gear bodies on the bearings and shafts of [mdof]";
    const TABLE_CHANNELS: &'static [&'static str] = super::PairwiseModel::TABLE_CHANNELS;
    const CONST_NAMES: &'static [&'static str] = &[
        "neg_two_xi",
        "load",
        "fh_w2",
        "backlash",
        "neg_backlash",
        "nmu1",
        "nmg1",
        "nmk1",
        "cl1",
        "ncl1",
        "mu2",
        "nmg2",
        "nmk2",
        "cl2",
        "ncl2",
        "rho1",
        "sig1",
        "gs1",
        "na1",
        "rho2",
        "sig2",
        "gs2",
        "na2",
        "nrl1",
        "nrl2",
    ];
    const STATE_NAMES: &'static [&'static str] =
        &["x", "v", "y1", "vy1", "y2", "vy2", "p1", "vp1", "p2", "vp2"];
    const WGSL: &'static str = include_str!("../../../shaders/models/mdof.wgsl");

    const INPUTS: super::ModelInputs = super::ModelInputs {
        stiffness: super::StiffnessInput::PerPair,
        lumped: true,
        cross: false,
    };
    const STIFF_MODE_HINT: &'static str =
        " (a stiff bearing or shaft: make it rigid with inf, or softer)";
    type Lean = Self;

    /// The `[mdof]` section as the nondimensional parameters (`LumpedSystem::model_params`),
    /// labelled with the bearing stiffnesses and the shafts present.
    fn setup(config: &crate::config::Config) -> crate::error::Result<super::ModelSetup> {
        let sys = crate::dynamics::lumped::LumpedSystem::from_config(config)?;
        Ok(super::ModelSetup {
            model_params: sys.model_params(),
            label: format!(
                "multi-DOF model (bearings {:.3e} / {:.3e} N/m, shafts: {})",
                sys.bearing_stiffness_n_per_m[0],
                sys.bearing_stiffness_n_per_m[1],
                match sys.end_inertias_kg_m2 {
                    [None, None] => "none",
                    [Some(_), Some(_)] => "motor and load",
                    [Some(_), None] => "motor",
                    [None, Some(_)] => "load",
                }
            ),
        })
    }
    type State<T: Copy> = [T; 10];
    type Consts<T: Copy> = [T; 25];
    type Phase<T: Copy> = [T; 11];
    type Aux<T: Copy> = [T; 6];

    /// The eigenvalues of `q'' = -A q - C q'` with `q = (x, y_1, y_2, p_1, p_2)`, every pair and
    /// bearing engaged (outside the clearance) and the forcing dropped: the module's equations
    /// with `w = kbar_max x + 2 xi x'` and `s_i = sigma_i p_i + gamma_si p_i'`. A rigid bearing
    /// (`mu_i = 0`) or an absent shaft adds only zero eigenvalues.
    fn fastest_rate(p: &TrajectoryParams, kbar_max: f64) -> f64 {
        use nalgebra::SMatrix;
        let mp = &p.model_params;
        let (k, z) = (kbar_max.max(0.0), 2.0 * p.damping);
        let [mu1, mu2] = [mp[param::MU1], mp[param::MU2]];
        let [ka1, ka2] = [mp[param::KAPPA1], mp[param::KAPPA2]];
        let [g1, g2] = [mp[param::GAMMA1], mp[param::GAMMA2]];
        let [r1, r2] = [mp[param::RHO1], mp[param::RHO2]];
        let [rm, rl] = [mp[param::RHO_M], mp[param::RHO_L]];
        let [s1, s2] = [mp[param::SIGMA1], mp[param::SIGMA2]];
        let [gs1, gs2] = [mp[param::GAMMA_S1], mp[param::GAMMA_S2]];
        // Row r of A (stiffness, mesh coefficient `m`) and of C (damping, `m = 2 xi`).
        let rows = |m: f64, b: [f64; 2], sh: [f64; 2]| {
            [
                [
                    m * (1.0 + mu1 + mu2),
                    mu1 * b[0],
                    -mu2 * b[1],
                    -r1 * sh[0],
                    -r2 * sh[1],
                ],
                [mu1 * m, mu1 * b[0], 0.0, 0.0, 0.0],
                [-mu2 * m, 0.0, mu2 * b[1], 0.0, 0.0],
                [-r1 * m, 0.0, 0.0, (rm + r1) * sh[0], 0.0],
                [-r2 * m, 0.0, 0.0, 0.0, (r2 + rl) * sh[1]],
            ]
        };
        let a = rows(k, [ka1, ka2], [s1, s2]);
        let c = rows(z, [g1, g2], [gs1, gs2]);
        let mut m = SMatrix::<f64, 10, 10>::zeros();
        for r in 0..5 {
            m[(r, r + 5)] = 1.0;
            for col in 0..5 {
                m[(r + 5, col)] = -a[r][col];
                m[(r + 5, col + 5)] = -c[r][col];
            }
        }
        if !m.iter().all(|v| v.is_finite()) {
            return f64::INFINITY;
        }
        m.complex_eigenvalues()
            .iter()
            .map(|l| l.norm())
            .fold(0.0, f64::max)
    }

    fn consts(p: &TrajectoryParams) -> [f64; 25] {
        let mp = &p.model_params;
        let mut k = [0.0; c::LEN];
        k[..5].copy_from_slice(&mesh_consts(p));
        let mu1 = mp[param::MU1];
        let mu2 = mp[param::MU2];
        k[c::NMU1] = -mu1;
        k[c::NMG1] = -(mu1 * mp[param::GAMMA1]);
        k[c::NMK1] = -(mu1 * mp[param::KAPPA1]);
        k[c::CL1] = mp[param::CLEAR1];
        k[c::NCL1] = -mp[param::CLEAR1];
        k[c::MU2] = mu2;
        k[c::NMG2] = -(mu2 * mp[param::GAMMA2]);
        k[c::NMK2] = -(mu2 * mp[param::KAPPA2]);
        k[c::CL2] = mp[param::CLEAR2];
        k[c::NCL2] = -mp[param::CLEAR2];
        if has_shaft(mp, 0) {
            k[c::RHO1] = mp[param::RHO1];
            k[c::SIG1] = mp[param::SIGMA1];
            k[c::GS1] = mp[param::GAMMA_S1];
            k[c::NA1] = -(mp[param::RHO_M] + mp[param::RHO1]);
            k[c::NRL1] = -(mp[param::RHO1] * p.load);
        }
        if has_shaft(mp, 1) {
            k[c::RHO2] = mp[param::RHO2];
            k[c::SIG2] = mp[param::SIGMA2];
            k[c::GS2] = mp[param::GAMMA_S2];
            k[c::NA2] = -(mp[param::RHO_L] + mp[param::RHO2]);
            k[c::NRL2] = -(mp[param::RHO2] * p.load);
        }
        k
    }

    fn initial_state(p: &TrajectoryParams) -> [f64; 10] {
        let [y1, y2] = Self::static_bearings(p);
        let mut y = [0.0; 10];
        y[s::X] = p.x0;
        y[s::V] = p.v0;
        y[s::Y1] = y1;
        y[s::Y2] = y2;
        y
    }

    #[inline(always)]
    fn rhs<R: Arith>(k: &[R; 25], ph: &[R; 11], y: &[R; 10]) -> ([R; 10], [R; 6]) {
        // The pair-wise model's acceleration, operation for operation (no per-trajectory relief).
        let (g, a0, mesh) = mesh_accel::<R, false>(k, R::zero(), ph, y[s::X], y[s::V]);
        let mut aux = [R::zero(); 6];
        aux[..4].copy_from_slice(&mesh);
        // The mesh force and the bodies it moves.
        let w = g - a0;
        let (dy, dead) = body_rhs(k, a0, w, [w, w], y);
        aux[4] = dead[0];
        aux[5] = dead[1];
        (dy, aux)
    }

    #[inline(always)]
    fn contact_forces<R: Arith>(k: &[R; 25], ph: &[R; 11], y: &[R; 10]) -> [R; 2] {
        // The pair-wise mesh force on the mesh deflection x (no per-trajectory relief here).
        mesh_forces::<R, false>(k, R::zero(), ph, y[s::X])
    }

    #[inline(always)]
    fn tangent<R: Arith>(k: &[R; 25], ph: &[R; 11], aux: &[R; 6], d: &[R; 10]) -> [R; 10] {
        let ks = engaged_stiffness(ph, &[aux[0], aux[1], aux[2], aux[3]]);
        let da0 = R::madd(-ks, d[s::X], k[NEG_TWO_XI] * d[s::V]);
        let dw = -da0;
        body_tangent(k, da0, dw, [dw, dw], [aux[4], aux[5]], d)
    }
}

/// The bodies' part of the right-hand side (the module docs' arithmetic after `a_0`), shared
/// with the planar model: the derivative of the first ten state components `y` (this model's
/// state order) and the bearings' dead-zone values `[g_1, g_2]`, for the mesh acceleration
/// `a0` (the rotations' part of `x''`), the normal mesh force `w` the bearings carry and the
/// forces `w_rot = [w_1, w_2]` at the gears' base circles that the shafts see (`w` for this
/// model; the planar model adds each gear's friction moment). `k` holds this model's constants
/// from index 5 on (the mesh constants before them are not read).
#[inline(always)]
pub(crate) fn body_rhs<R: Arith>(k: &[R], a0: R, w: R, w_rot: [R; 2], y: &[R]) -> ([R; 10], [R; 2]) {
    let g1 = dead_zone_edges(y[s::Y1], k[c::NCL1], k[c::CL1]);
    let g2 = dead_zone_edges(y[s::Y2], k[c::NCL2], k[c::CL2]);
    let ay1 = R::madd(
        k[c::NMK1],
        g1,
        R::madd(k[c::NMG1], y[s::VY1], k[c::NMU1] * w),
    );
    let ay2 = R::madd(
        k[c::NMK2],
        g2,
        R::madd(k[c::NMG2], y[s::VY2], k[c::MU2] * w),
    );
    let s1 = R::madd(k[c::SIG1], y[s::P1], k[c::GS1] * y[s::VP1]);
    let s2 = R::madd(k[c::SIG2], y[s::P2], k[c::GS2] * y[s::VP2]);
    let ap1 = R::madd(k[c::NA1], s1, R::madd(k[c::RHO1], w_rot[0], k[c::NRL1]));
    let ap2 = R::madd(k[c::NA2], s2, R::madd(k[c::RHO2], w_rot[1], k[c::NRL2]));
    let ax = a0 + R::madd(k[c::RHO1], s1, R::madd(k[c::RHO2], s2, ay1 - ay2));
    (
        [
            y[s::V],
            ax,
            y[s::VY1],
            ay1,
            y[s::VY2],
            ay2,
            y[s::VP1],
            ap1,
            y[s::VP2],
            ap2,
        ],
        [g1, g2],
    )
}

/// The tangent of [`body_rhs`] (the same combinations) for the perturbations `da0`, `dw`,
/// `dw_rot` of its inputs, the dead-zone values `dead` of the stage and the perturbation `d` of
/// the first ten state components.
#[inline(always)]
pub(crate) fn body_tangent<R: Arith>(
    k: &[R],
    da0: R,
    dw: R,
    dw_rot: [R; 2],
    dead: [R; 2],
    d: &[R],
) -> [R; 10] {
    let dg1 = dead[0].nonzero_select(d[s::Y1]);
    let dg2 = dead[1].nonzero_select(d[s::Y2]);
    let day1 = R::madd(
        k[c::NMK1],
        dg1,
        R::madd(k[c::NMG1], d[s::VY1], k[c::NMU1] * dw),
    );
    let day2 = R::madd(
        k[c::NMK2],
        dg2,
        R::madd(k[c::NMG2], d[s::VY2], k[c::MU2] * dw),
    );
    let ds1 = R::madd(k[c::SIG1], d[s::P1], k[c::GS1] * d[s::VP1]);
    let ds2 = R::madd(k[c::SIG2], d[s::P2], k[c::GS2] * d[s::VP2]);
    let dap1 = R::madd(k[c::NA1], ds1, k[c::RHO1] * dw_rot[0]);
    let dap2 = R::madd(k[c::NA2], ds2, k[c::RHO2] * dw_rot[1]);
    let dax = da0 + R::madd(k[c::RHO1], ds1, R::madd(k[c::RHO2], ds2, day1 - day2));
    [
        d[s::V],
        dax,
        d[s::VY1],
        day1,
        d[s::VY2],
        day2,
        d[s::VP1],
        dap1,
        d[s::VP2],
        dap2,
    ]
}
