//! The planar torsional–lateral model with sliding friction (issue 23, part 2; derivation in
//! docs/models.md, "The planar model"): the multi-DOF model of [`super::mdof`] whose gear
//! bodies also move across the line of action on their bearings, driven there by the friction
//! forces of [`super::friction`] (He, Gunda & Singh, *J. Sound Vib.* 301 (2007) 927–949, the
//! off-line-of-action direction of their 6-DOF model, in the study's nondimensional form).
//!
//! # Coordinates
//! Those of the multi-DOF model (`x`, `y_1`, `y_2`, `p_1`, `p_2`, relative coordinates without
//! the drive train's rigid rotation) and `x_1`, `x_2`, the displacements of the gear centres
//! across the line of action over `l`, positive along `e_x`, the direction from the driving
//! gear's centre towards the line of action (its base tangent point `T_1`).
//!
//! # Forces
//! Pair `j` carries the normal force `K_m l n_j`, `n_j = kbar_j p_j` (the pair-wise
//! penetration `p_j`), along the line of action, and the friction force `mu K_m l n_j sg_j`
//! across it: `+` on the driving gear along `e_x`, `-` on the driven gear (`sg_j` the
//! regularised sign of the sliding velocity, table channel `fsign_j`, the one of the friction
//! model's arms). At the contact point `r_b1 e_x + rho_1(s_j) e_y` from `O_1` its moment is the
//! friction model's `-M_1j` on the driving gear and `+M_2j` on the driven one, so the
//! rotations are the friction model's. With `t_i = sum_j a_ij n_j` (the signed arms
//! `a_ij = sg_j X_ij`) and `t_s = sum_j sg_j n_j`:
//!
//! ```text
//! x''   = a_f + rho_1 s_1 + rho_2 s_2 + y_1'' - y_2''   (a_f: the friction model's x'')
//! y_i'' as the multi-DOF model's with the normal force w = (g - a_f) - mu (rho_1 t_1 + rho_2 t_2)
//! p_i'' = -(rho_m|L + rho_i) s_i + rho_i (w + mu t_i - F_m)
//! x_1'' = mu_x1 ( mu t_s - gamma_x1 x_1' - kappa_x1 x_1)
//! x_2'' = mu_x2 (-mu t_s - gamma_x2 x_2' - kappa_x2 x_2)
//! ```
//!
//! with `mu_xi = m_e / m_i` (0 for a rigid cross bearing), `kappa_xi = k_xi / K_m`,
//! `gamma_xi = c_xi / sqrt(K_m m_e)`. The cross bearings are linear (the radial clearance of
//! `[mdof]` acts along the line of action only). The normal force does not depend on `x_i` (the
//! line of action is normal to it) and the arms are the nominal ones (their change with `x_i`
//! is of second order), so the cross motion feeds nothing back: friction drives it one way.
//!
//! # Parameters ([`TrajectoryParams::model_params`], see [`param`])
//! `[mu, <the multi-DOF model's 16>, mu_x1, mu_x2, kappa_x1, kappa_x2, gamma_x1, gamma_x2,
//! lambda_max]`: the friction coefficient first (the sweepable one, `SWEEPABLE[0]`), then the
//! multi-DOF model's parameters in its order ([`mdof_params`] takes them out).
//!
//! # Arithmetic, in order (mirrored by `shaders/models/planar.wgsl`)
//! The constants are the friction model's nine (relief 0), the multi-DOF model's twenty after
//! its mesh constants, then the cross ones. `a_f` by the friction model's operations
//! ([`super::friction`]); `n_j = kbar_j p_j`, `t_1 = madd(a1_2, n_2, madd(a1_1, n_1, a1_0 n_0))`
//! (so `t_2`, `t_s`); `w = (g - a_f) - madd(mu rho_1, t_1, (mu rho_2) t_2)`,
//! `w_i = madd(mu, t_i, w)`; the multi-DOF model's body operations ([`super::mdof`]) with
//! `a_0 = a_f`, `w` and `w_i`; `x_1'' = madd(-mu_x1 kappa_x1, x_1, madd(-mu_x1 gamma_x1, x_1',
//! (mu mu_x1) t_s))`, `x_2''` with `-(mu mu_x2)`. With `mu = 0` every friction product is
//! `+-0`, so every multi-DOF coordinate is the multi-DOF model's **bit for bit** and `x_i`
//! stays 0; with rigid bearings and no shafts `x, x'` are the friction model's bit for bit.
//! Tangent: the friction model's `da_f`, `dn_j = sel(p_j, kbar_j dx)`, the same combinations.

use super::friction::c as fc;
use super::friction::{a1_slot, a2_slot, friction_accel, friction_accel_tangent, FrictionModel};
use super::mdof::{body_rhs, body_tangent, s, MdofModel};
use super::pairwise::{k_slot, mesh_forces, SLOTS};
use super::Model;
use crate::dynamics::params::{TrajectoryParams, MODEL_PARAMS};
use crate::dynamics::arith::Arith;

/// Indices of the model's entries in [`TrajectoryParams::model_params`].
pub mod param {
    /// The friction coefficient `mu`.
    pub const MU: usize = 0;
    /// Where the multi-DOF model's parameters start ([`super::super::mdof::param`] + this).
    pub const MDOF: usize = 1;
    /// `mu_x1 = m_e / m_1` (0: rigid cross bearing of the driving gear).
    pub const MUX1: usize = 17;
    /// `mu_x2 = m_e / m_2` (0: rigid cross bearing of the driven gear).
    pub const MUX2: usize = 18;
    /// `kappa_x1 = k_x1 / K_m`.
    pub const KAPPAX1: usize = 19;
    /// `kappa_x2 = k_x2 / K_m`.
    pub const KAPPAX2: usize = 20;
    /// `gamma_x1 = c_x1 / sqrt(K_m m_e)`.
    pub const GAMMAX1: usize = 21;
    /// `gamma_x2 = c_x2 / sqrt(K_m m_e)`.
    pub const GAMMAX2: usize = 22;
    /// The friction model's bound of `|lambda_j|` (its `LAMBDA_MAX`), for the RK4 step check.
    pub const LAMBDA_MAX: usize = 23;
}

/// Constant indices: the friction model's nine, the multi-DOF model's from 9 (its index `i >= 5`
/// at `i + 4`: [`MDOF_C`] is where its constants' slice starts), then the cross ones.
mod c {
    pub const MDOF_C: usize = 4;
    pub const MMX1: usize = 29;
    pub const NMGX1: usize = 30;
    pub const NMKX1: usize = 31;
    pub const NMMX2: usize = 32;
    pub const NMGX2: usize = 33;
    pub const NMKX2: usize = 34;
    pub const LEN: usize = 35;
}
use c::MDOF_C;

/// State components after the multi-DOF model's ten.
pub mod st {
    /// Driving-gear displacement across the line of action, `x_1 / l`.
    pub const X1: usize = 10;
    /// Its rate.
    pub const VX1: usize = 11;
    /// Driven-gear displacement across the line of action, `x_2 / l`.
    pub const X2: usize = 12;
    /// Its rate.
    pub const VX2: usize = 13;
}

/// Channel of slot `j`'s regularised sliding sign `fsign_j`.
pub const fn sg_slot(j: usize) -> usize {
    1 + 5 * SLOTS + j
}

/// Channel of the forcing cosine.
pub const COS: usize = 1 + 6 * SLOTS;

/// The planar model (a zero-sized marker; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PlanarModel;

/// Trajectory `p` as the multi-DOF model sees it: its `model_params` the multi-DOF model's
/// (this model's entries from [`param::MDOF`] on), the rest unchanged.
pub fn mdof_params(p: &TrajectoryParams) -> TrajectoryParams {
    let mut q = *p;
    q.model_params = [0.0; MODEL_PARAMS];
    q.model_params[..16].copy_from_slice(&p.model_params[param::MDOF..param::MDOF + 16]);
    q
}

/// Trajectory `p` as the friction model sees it: the friction coefficient, the inertia shares
/// and the arm bound at the friction model's indices, no per-trajectory relief.
pub fn friction_params(p: &TrajectoryParams) -> TrajectoryParams {
    use super::friction::param as f;
    use super::mdof::param as m;
    let mp = &p.model_params;
    let mut q = *p;
    q.model_params = [0.0; MODEL_PARAMS];
    q.model_params[f::MU] = mp[param::MU];
    q.model_params[f::RHO1] = mp[param::MDOF + m::RHO1];
    q.model_params[f::RHO2] = mp[param::MDOF + m::RHO2];
    q.model_params[f::LAMBDA_MAX] = mp[param::LAMBDA_MAX];
    q
}

impl Model for PlanarModel {
    const KIND: super::ModelKind = super::ModelKind::Planar;
    const NAME: &'static str = "planar";
    const SUMMARY: &'static str = "the multi-DOF model with sliding friction, the gear bodies moving along and across the line of action";
    const TABLE_CHANNELS: &'static [&'static str] = super::pairwise::PER_PAIR_CHANNELS;
    const CONST_NAMES: &'static [&'static str] = &[
        "neg_two_xi",
        "load",
        "fh_w2",
        "backlash",
        "neg_backlash",
        "tip_relief_um",
        "mu_rho1",
        "mu_rho2",
        "mu",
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
        "mmx1",
        "nmgx1",
        "nmkx1",
        "nmmx2",
        "nmgx2",
        "nmkx2",
    ];
    const STATE_NAMES: &'static [&'static str] = &[
        "x", "v", "y1", "vy1", "y2", "vy2", "p1", "vp1", "p2", "vp2", "x1", "vx1", "x2", "vx2",
    ];
    const WGSL: &'static str = include_str!("../../../shaders/models/planar.wgsl");

    const INPUTS: super::ModelInputs = super::ModelInputs {
        stiffness: super::StiffnessInput::PerPair,
        lumped: true,
        cross: true,
    };
    const STIFF_MODE_HINT: &'static str = MdofModel::STIFF_MODE_HINT;
    const SWEEPABLE: &'static [&'static str] = &["friction_coefficient"];
    type Lean = Self;
    type State<T: Copy> = [T; 14];
    type Consts<T: Copy> = [T; 35];
    type Phase<T: Copy> = [T; 20];
    type Aux<T: Copy> = [T; 6];

    /// The friction model's `mu` and arm bound, the `[mdof]` section's multi-DOF parameters
    /// and its bearings across the line of action (`LumpedSystem::cross_*`).
    fn setup(config: &crate::config::Config) -> crate::error::Result<super::ModelSetup> {
        let friction = FrictionModel::setup(config)?.model_params;
        let mdof = MdofModel::setup(config)?;
        let sys = crate::dynamics::lumped::LumpedSystem::from_config(config)?;
        let (me, km) = (sys.equivalent_mass_kg, sys.mesh_stiffness_mean_n_per_m);
        let mut mp = [0.0; MODEL_PARAMS];
        mp[param::MU] = friction[super::friction::param::MU];
        mp[param::MDOF..param::MDOF + 16].copy_from_slice(&mdof.model_params[..16]);
        for i in 0..2 {
            let k = sys.cross_bearing_stiffness_n_per_m[i];
            if k.is_finite() {
                mp[param::MUX1 + i] = me / sys.masses_kg[i];
                mp[param::KAPPAX1 + i] = k / km;
                mp[param::GAMMAX1 + i] = sys.cross_bearing_damping_n_s_per_m[i] / (km * me).sqrt();
            }
        }
        mp[param::LAMBDA_MAX] = friction[super::friction::param::LAMBDA_MAX];
        Ok(super::ModelSetup {
            model_params: mp,
            label: format!(
                "planar model, sliding friction mu = {}, cross bearings {:.3e} / {:.3e} N/m; {}",
                mp[param::MU],
                sys.cross_bearing_stiffness_n_per_m[0],
                sys.cross_bearing_stiffness_n_per_m[1],
                mdof.label
            ),
        })
    }

    /// The larger of the multi-DOF model's rate at the friction model's largest stiffness
    /// `kbar_max (1 + mu lambda_max)` and the cross bearings' oscillators
    /// `x_i'' + mu_xi gamma_xi x_i' + mu_xi kappa_xi x_i` (the cross motion feeds nothing back,
    /// so the linearisation is block-triangular and its eigenvalues are the blocks').
    fn fastest_rate(p: &TrajectoryParams, kbar_max: f64) -> f64 {
        let mp = &p.model_params;
        let k = kbar_max * (1.0 + mp[param::MU].abs() * mp[param::LAMBDA_MAX].abs());
        let mut rate = MdofModel::fastest_rate(&mdof_params(p), k);
        for i in 0..2 {
            let m = mp[param::MUX1 + i];
            let (k, z) = (m * mp[param::KAPPAX1 + i], 0.5 * m * mp[param::GAMMAX1 + i]);
            let r = if z * z > k {
                z + (z * z - k).sqrt()
            } else {
                k.sqrt()
            };
            rate = rate.max(r);
        }
        rate
    }

    fn consts(p: &TrajectoryParams) -> [f64; 35] {
        let mp = &p.model_params;
        let mut k = [0.0; c::LEN];
        k[..9].copy_from_slice(&FrictionModel::consts(&friction_params(p)));
        k[MDOF_C + 5..MDOF_C + 25].copy_from_slice(&MdofModel::consts(&mdof_params(p))[5..]);
        let mu = mp[param::MU];
        let [m1, m2] = [mp[param::MUX1], mp[param::MUX2]];
        k[c::MMX1] = mu * m1;
        k[c::NMGX1] = -(m1 * mp[param::GAMMAX1]);
        k[c::NMKX1] = -(m1 * mp[param::KAPPAX1]);
        k[c::NMMX2] = -(mu * m2);
        k[c::NMGX2] = -(m2 * mp[param::GAMMAX2]);
        k[c::NMKX2] = -(m2 * mp[param::KAPPAX2]);
        k
    }

    /// The multi-DOF model's (static bearings along the line of action), at rest across it.
    fn initial_state(p: &TrajectoryParams) -> [f64; 14] {
        let mut y = [0.0; 14];
        y[..10].copy_from_slice(&MdofModel::initial_state(&mdof_params(p)));
        y
    }

    #[inline(always)]
    fn rhs<R: Arith>(k: &[R; 35], ph: &[R; 20], y: &[R; 14]) -> ([R; 14], [R; 6]) {
        let (g, af, mesh) = friction_accel::<R, false>(k, ph, y[s::X], y[s::V], ph[COS]);
        let [t1, t2, ts] = arm_sums(ph, &mesh);
        let w = (g - af) - R::madd(k[fc::MU_RHO1], t1, k[fc::MU_RHO2] * t2);
        let w_rot = [R::madd(k[fc::MU], t1, w), R::madd(k[fc::MU], t2, w)];
        let (body, dead) = body_rhs(&k[MDOF_C..], af, w, w_rot, y);
        let ax1 = R::madd(
            k[c::NMKX1],
            y[st::X1],
            R::madd(k[c::NMGX1], y[st::VX1], k[c::MMX1] * ts),
        );
        let ax2 = R::madd(
            k[c::NMKX2],
            y[st::X2],
            R::madd(k[c::NMGX2], y[st::VX2], k[c::NMMX2] * ts),
        );
        let mut out = [R::zero(); 14];
        out[..10].copy_from_slice(&body);
        out[st::X1] = y[st::VX1];
        out[st::VX1] = ax1;
        out[st::X2] = y[st::VX2];
        out[st::VX2] = ax2;
        let aux = [mesh[0], mesh[1], mesh[2], mesh[3], dead[0], dead[1]];
        (out, aux)
    }

    /// The normal mesh forces (the pair-wise model's `mesh_forces`): friction acts across the
    /// line of action and adds nothing to them.
    #[inline(always)]
    fn contact_forces<R: Arith>(k: &[R; 35], ph: &[R; 20], y: &[R; 14]) -> [R; 2] {
        mesh_forces::<R, false>(k, R::zero(), ph, y[s::X])
    }

    #[inline(always)]
    fn tangent<R: Arith>(k: &[R; 35], ph: &[R; 20], aux: &[R; 6], d: &[R; 14]) -> [R; 14] {
        let mesh = [aux[0], aux[1], aux[2], aux[3]];
        let daf = friction_accel_tangent(k, ph, &mesh, d[s::X], d[s::V]);
        let dn = [0, 1, 2].map(|j| mesh[j].nonzero_select(ph[k_slot(j)] * d[s::X]));
        let [dt1, dt2, dts] = weighted_sums(ph, &dn);
        let dw = -daf - R::madd(k[fc::MU_RHO1], dt1, k[fc::MU_RHO2] * dt2);
        let dw_rot = [R::madd(k[fc::MU], dt1, dw), R::madd(k[fc::MU], dt2, dw)];
        let body = body_tangent(&k[MDOF_C..], daf, dw, dw_rot, [aux[4], aux[5]], d);
        let dax1 = R::madd(
            k[c::NMKX1],
            d[st::X1],
            R::madd(k[c::NMGX1], d[st::VX1], k[c::MMX1] * dts),
        );
        let dax2 = R::madd(
            k[c::NMKX2],
            d[st::X2],
            R::madd(k[c::NMGX2], d[st::VX2], k[c::NMMX2] * dts),
        );
        let mut out = [R::zero(); 14];
        out[..10].copy_from_slice(&body);
        out[st::X1] = d[st::VX1];
        out[st::VX1] = dax1;
        out[st::X2] = d[st::VX2];
        out[st::VX2] = dax2;
        out
    }
}

/// `[t_1, t_2, t_s]` at a stage whose friction acceleration gave the penetrations `mesh`:
/// the pair normal forces `n_j = kbar_j p_j` weighted by the signed arms and the signs.
#[inline(always)]
fn arm_sums<R: Arith>(ph: &[R; 20], mesh: &[R; 4]) -> [R; 3] {
    let n = [0, 1, 2].map(|j| ph[k_slot(j)] * mesh[j]);
    weighted_sums(ph, &n)
}

/// `sum_j a1_j n_j`, `sum_j a2_j n_j`, `sum_j sg_j n_j` from slot 0 by multiply-adds.
#[inline(always)]
fn weighted_sums<R: Arith>(ph: &[R; 20], n: &[R; 3]) -> [R; 3] {
    let sum = |ch: fn(usize) -> usize| {
        let mut acc = ph[ch(0)] * n[0];
        for j in 1..SLOTS {
            acc = R::madd(ph[ch(j)], n[j], acc);
        }
        acc
    };
    [sum(a1_slot), sum(a2_slot), sum(sg_slot)]
}

/// Each slot's friction force across the line of action on the driving gear at state `y` and
/// one node's channels, over `K_m l`: `mu kbar_j p_j sg_j` (the driven gear carries the
/// opposite). Not used by the right-hand side; for the analysis and the tests.
pub fn friction_forces<R: Arith>(k: &[R; 35], ph: &[R; 20], y: &[R; 14]) -> [R; SLOTS] {
    let (_, _, mesh) = friction_accel::<R, false>(k, ph, y[s::X], y[s::V], ph[COS]);
    [0, 1, 2].map(|j| k[fc::MU] * ((ph[k_slot(j)] * mesh[j]) * ph[sg_slot(j)]))
}
