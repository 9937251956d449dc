//! The pair-wise contact model with each pair's sliding friction (issue 23, part 1; physics.md
//! §8, §9; Vaishya & Singh, *J. Sound Vib.* 248 (2001) 671–694; He, Gunda & Singh, *J. Sound
//! Vib.* 301 (2007) 927–949, in the study's nondimensional form; derivation in docs/models.md,
//! "The pair-wise model with sliding friction").
//!
//! Pair `j` at line-of-action position `s_j` carries the normal force `F_j = K_m l kbar_j p_j`
//! (`p_j = max(0, x - b - ebar_j)`, the pair-wise model's penetration) and the friction force
//! `mu F_j sgn(u_s,j)` across the line of action, with the moment arms `rho_1(s_j)` about the
//! driving gear and `rho_2(s_j)` about the driven one (the roll lengths, `rho_1 + rho_2 = T1T2`).
//! In the mesh coordinate `delta = r_b1 theta_1 - r_b2 theta_2` the friction moments add
//! `mu F_j sgn_j (rho_1 X1_j + rho_2 X2_j)` to the pair's restoring force, with the inertia
//! shares `rho_i = m_e r_bi^2 / I_i` (`rho_1 + rho_2 = 1`, as the multi-DOF model's) and the
//! arms over the base radii `X_ij = rho_i(s_j) / r_bi`:
//!
//! `x'' + 2 xi x' + sum_j kbar_j (1 + mu lambda_j(tau)) p_j + kbar_back min(0, x + b)
//!     = F_m + f_h w_h^2 cos(w_h tau + psi)`, `lambda_j = rho_1 a1_j + rho_2 a2_j`,
//!
//! with the signed arms `a_ij = sg_j X_ij` tabulated per slot from the geometry
//! ([`crate::contact::PairPhase::friction_arms`]: the channels `farm1_j`, `farm2_j`). Friction
//! lowers a pair's restoring force before the pitch point (`u_s < 0`: the driving flank slides
//! backwards and its friction pushes the driving gear on) and raises it after.
//!
//! * **Sliding velocity.** The nominal one, `u_s = Omega_1 rho_1 - Omega_2 rho_2`, over the
//!   base-circle speed `Omega_1 r_b1`: `zeta_j = X1_j - X2_j`, a function of the mesh phase only
//!   (so it is tabulated with the geometry, independent of the speed). The single-DOF state has
//!   no absolute rotation speeds (the rigid-body rotation is eliminated), and the vibratory part
//!   of `u_s` matters only within `|delta'| / Omega_1` of the pitch point.
//! * **Sign.** Regularised smoothly, `sg = tanh(zeta / eps)` with
//!   [`crate::contact::FRICTION_SIGN_BAND`] `eps = 0.01` (slide speed 1 % of the base-circle
//!   speed; `|sg| < 0.96` over 9 % of a mesh period around the study pair's pitch point, 11
//!   RK4 steps at `S = 128`): smooth in time, so RK4 keeps its order (a jump tabulated at fixed
//!   nodes would sit at a node, not at the pitch point, and cost RK4 its order in the step that
//!   crosses it), and a traction that rises linearly through pure rolling, as measured EHL
//!   traction curves do below a few per cent slide-to-roll.
//! * **What carries friction.** The elastic pair forces; the mesh damping `2 xi x'` is a mesh
//!   property (not split among the pairs) and the back flanks (a separate line of action,
//!   reached only across the backlash) carry none.
//!
//! # Parameters ([`TrajectoryParams::model_params`], see [`param`])
//! `[tip_relief_um, mu, rho_1, rho_2, lambda_max]`: the pair-wise model's per-trajectory tip
//! relief at the same index, the friction coefficient (`[dynamics] friction_coefficient`, or
//! `--sweep`/`--sample friction_coefficient`), the inertia shares, and a bound of `|lambda_j|`
//! (for the RK4 step check).
//!
//! # Arithmetic, in order (mirrored by `shaders/models/friction.wgsl`)
//! The pair-wise model's with each slot's stiffness replaced: `f_j = madd(mu rho_1, a1_j,
//! (mu rho_2) * a2_j)`, `k_j = madd(kbar_j, f_j, kbar_j)`, `acc = madd(-k_j, p_j, acc)`. With
//! `mu = 0`, `f_j = +-0` and `k_j = kbar_j` exactly, so every operation is the pair-wise
//! model's and the two agree **bit for bit**. Tangent: as the pair-wise model's with `k_j`
//! (the friction term is linear in `p_j`: the exact Jacobian).

use super::pairwise::{e_slot, k_slot, mesh_forces, r_slot, K_BACK, SLOTS};
use super::study::{mesh_consts, BACKLASH, FH_W2, LOAD, NEG_BACKLASH, NEG_TWO_XI};
use super::Model;
use crate::dynamics::params::TrajectoryParams;
use crate::dynamics::arith::Arith;

/// Indices of the model's entries in [`TrajectoryParams::model_params`].
pub mod param {
    /// The trajectory's own tip relief, um (as the pair-wise model's `TIP_RELIEF_UM`).
    pub const TIP_RELIEF_UM: usize = super::super::pairwise::TIP_RELIEF_UM;
    /// The friction coefficient `mu`.
    pub const MU: usize = 1;
    /// `rho_1 = m_e r_b1^2 / I_1`.
    pub const RHO1: usize = 2;
    /// `rho_2 = m_e r_b2^2 / I_2`.
    pub const RHO2: usize = 3;
    /// A bound of `|lambda_j| = |rho_1 a1_j + rho_2 a2_j|` along the path:
    /// `rho_1 X1_max + rho_2 X2_max` (the arms at the tips).
    pub const LAMBDA_MAX: usize = 4;
}

/// Range of the friction coefficient `mu` (`[dynamics] friction_coefficient`): 0 (none) to 1,
/// beyond any lubricated or dry steel pair.
pub const MU_RANGE: (f64, f64) = (0.0, 1.0);

/// The friction coefficient `[dynamics] friction_coefficient` defaults to: 0.05, a typical
/// mixed-EHL value for a spur pair (issue 23).
pub const DEFAULT_MU: f64 = crate::config::dynamics::DEFAULT_FRICTION_COEFFICIENT;

/// Channel of slot `j`'s signed arm about the driving gear, `sg_j rho_1(s_j) / r_b1`.
pub const fn a1_slot(j: usize) -> usize {
    1 + 3 * SLOTS + j
}

/// Channel of slot `j`'s signed arm about the driven gear, `sg_j rho_2(s_j) / r_b2`.
pub const fn a2_slot(j: usize) -> usize {
    1 + 4 * SLOTS + j
}

/// Channel of the forcing cosine.
pub const COS: usize = 1 + 5 * SLOTS;

/// Constant indices after the pair-wise model's six.
pub(crate) mod c {
    pub const RELIEF: usize = 5;
    pub const MU_RHO1: usize = 6;
    pub const MU_RHO2: usize = 7;
    pub const MU: usize = 8;
}

/// The pair-wise model with sliding friction (a zero-sized marker; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct PairwiseFriction<const RELIEF: bool>;

/// The friction model as problems name it (each trajectory may carry its own tip relief).
pub type FrictionModel = PairwiseFriction<true>;

/// The same model compiled without the per-trajectory relief term (the same bits when no
/// trajectory carries relief, as [`super::pairwise::PairwiseNoRelief`]).
pub type FrictionNoRelief = PairwiseFriction<false>;

impl<const RELIEF: bool> Model for PairwiseFriction<RELIEF> {
    const KIND: super::ModelKind = super::ModelKind::Friction;
    const NAME: &'static str = "friction";
    const SUMMARY: &'static str = "the pair-wise model with each pair's sliding friction ([dynamics] friction_coefficient), reversing at the pitch point";
    const TABLE_CHANNELS: &'static [&'static str] =
        super::pairwise::PER_PAIR_CHANNELS.split_at(16).0;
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
    ];
    const STATE_NAMES: &'static [&'static str] = &["x", "v"];
    const WGSL: &'static str = include_str!("../../../shaders/models/friction.wgsl");

    const INPUTS: super::ModelInputs = super::ModelInputs {
        stiffness: super::StiffnessInput::PerPair,
        lumped: false,
        cross: false,
    };
    const SWEEPABLE: &'static [&'static str] = &["tip_relief_um", "friction_coefficient"];
    type Lean = FrictionNoRelief;
    type State<T: Copy> = [T; 2];
    type Consts<T: Copy> = [T; 9];
    type Phase<T: Copy> = [T; 17];
    type Aux<T: Copy> = [T; 4];

    /// The lean compilation applies when no trajectory carries its own tip relief.
    fn lean_applies(trajectories: &[TrajectoryParams]) -> bool {
        trajectories
            .iter()
            .all(|t| t.model_params[param::TIP_RELIEF_UM] == 0.0)
    }

    /// The friction coefficient of `[dynamics]` and the inertia shares and arm bound of the
    /// configured pair (the rigid-bearing lumped system's `rho_i`, as the multi-DOF model's).
    fn setup(config: &crate::config::Config) -> crate::error::Result<super::ModelSetup> {
        let mu = config.dynamics.friction_coefficient;
        crate::error::check_range(
            "dynamics.friction_coefficient",
            mu,
            MU_RANGE.0,
            MU_RANGE.1,
        )?;
        let pair = crate::gear::GearPair::new(config)?;
        let sys = crate::dynamics::lumped::system_for(config, Self::KIND)?;
        let lumped = sys.model_params();
        let (rho1, rho2) = (
            lumped[super::mdof::param::RHO1],
            lumped[super::mdof::param::RHO2],
        );
        let x1 = pair.driving.active_end_roll_m / pair.driving.base_radius_m;
        let x2 = pair.driven.active_end_roll_m / pair.driven.base_radius_m;
        let mut model_params = [0.0; crate::dynamics::params::MODEL_PARAMS];
        model_params[param::MU] = mu;
        model_params[param::RHO1] = rho1;
        model_params[param::RHO2] = rho2;
        model_params[param::LAMBDA_MAX] = rho1 * x1 + rho2 * x2;
        Ok(super::ModelSetup {
            model_params,
            label: format!("sliding friction mu = {mu}"),
        })
    }

    fn consts(p: &TrajectoryParams) -> [f64; 9] {
        let [a, b, cc, d, e] = mesh_consts(p);
        let mp = &p.model_params;
        let mu = mp[param::MU];
        [
            a,
            b,
            cc,
            d,
            e,
            mp[param::TIP_RELIEF_UM],
            mu * mp[param::RHO1],
            mu * mp[param::RHO2],
            mu,
        ]
    }

    fn initial_state(p: &TrajectoryParams) -> [f64; 2] {
        [p.x0, p.v0]
    }

    /// The one-oscillator rate at the largest stiffness friction can give,
    /// `kbar_max (1 + mu lambda_max)`.
    fn fastest_rate(p: &TrajectoryParams, kbar_max: f64) -> f64 {
        let mp = &p.model_params;
        let k = kbar_max * (1.0 + mp[param::MU].abs() * mp[param::LAMBDA_MAX].abs());
        let (k, xi) = (k.max(0.0), p.damping.abs());
        if xi * xi > k {
            xi + (xi * xi - k).sqrt()
        } else {
            k.sqrt()
        }
    }

    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // `j` names the slot's channels too
    fn rhs<R: Arith>(c: &[R; 9], ph: &[R; 17], y: &[R; 2]) -> ([R; 2], [R; 4]) {
        let (_, a, aux) = friction_accel::<R, RELIEF>(c, ph, y[0], y[1], ph[COS]);
        ([y[1], a], aux)
    }

    /// The normal mesh forces (the pair-wise model's `mesh_forces`, whose channels this
    /// model's node starts with: friction acts across the line of action, so it adds nothing
    /// to the normal load).
    #[inline(always)]
    fn contact_forces<R: Arith>(c: &[R; 9], ph: &[R; 17], y: &[R; 2]) -> [R; 2] {
        mesh_forces::<R, RELIEF>(c, c[c::RELIEF], ph, y[0])
    }

    #[inline(always)]
    #[allow(clippy::needless_range_loop)] // `j` names the slot's channels too
    fn tangent<R: Arith>(c: &[R; 9], ph: &[R; 17], aux: &[R; 4], d: &[R; 2]) -> [R; 2] {
        [d[1], friction_accel_tangent(c, ph, aux, d[0], d[1])]
    }
}

/// The friction model's acceleration (the module docs' arithmetic, in order), shared with the
/// planar model: `(g, v', aux)` at mesh deflection `x`, rate `v` and forcing cosine `cos`, with
/// `g` the load plus forcing and `aux` the per-pair penetrations and the back-side `q`. `c`
/// holds this model's nine constants first and `ph` its sixteen channels first.
#[inline(always)]
#[allow(clippy::needless_range_loop)] // `j` names the slot's channels too
pub(crate) fn friction_accel<R: Arith, const RELIEF: bool>(
    c: &[R],
    ph: &[R],
    x: R,
    v: R,
    cos: R,
) -> (R, R, [R; 4]) {
    let zero = R::zero();
    let g = R::madd(c[FH_W2], cos, c[LOAD]);
    let mut acc = R::madd(c[NEG_TWO_XI], v, g);
    let u = x + c[NEG_BACKLASH];
    let mut aux = [zero; 4];
    for j in 0..SLOTS {
        let p = (u - separation::<R, RELIEF>(c, ph, j)).max_sel(zero);
        acc = R::madd(-pair_stiffness(c, ph, j), p, acc);
        aux[j] = p;
    }
    let q = (x + c[BACKLASH]).min_sel(zero);
    aux[SLOTS] = q;
    (g, R::madd(-ph[K_BACK], q, acc), aux)
}

/// The tangent of [`friction_accel`] at the stage whose `aux` it gave: `dv'` for the
/// perturbation `(dx, dv)` (the engaged pairs' stiffnesses with their friction).
#[inline(always)]
#[allow(clippy::needless_range_loop)] // `j` names the slot's channels too
pub(crate) fn friction_accel_tangent<R: Arith>(c: &[R], ph: &[R], aux: &[R; 4], dx: R, dv: R) -> R {
    let mut ks = aux[0].nonzero_select(pair_stiffness(c, ph, 0));
    for j in 1..SLOTS {
        ks = ks + aux[j].nonzero_select(pair_stiffness(c, ph, j));
    }
    ks = ks + aux[SLOTS].nonzero_select(ph[K_BACK]);
    R::madd(-ks, dx, c[NEG_TWO_XI] * dv)
}

/// Slot `j`'s separation `ebar_j (+ a rbar_j)`, as the pair-wise model computes it.
#[inline(always)]
fn separation<R: Arith, const RELIEF: bool>(c: &[R], ph: &[R], j: usize) -> R {
    if RELIEF {
        R::madd(c[c::RELIEF], ph[r_slot(j)], ph[e_slot(j)])
    } else {
        ph[e_slot(j)]
    }
}

/// Slot `j`'s stiffness with its friction, `kbar_j (1 + mu lambda_j)` as
/// `madd(kbar_j, madd(mu rho_1, a1_j, (mu rho_2) a2_j), kbar_j)`.
#[inline(always)]
fn pair_stiffness<R: Arith>(c: &[R], ph: &[R], j: usize) -> R {
    let f = R::madd(c[c::MU_RHO1], ph[a1_slot(j)], c[c::MU_RHO2] * ph[a2_slot(j)]);
    R::madd(ph[k_slot(j)], f, ph[k_slot(j)])
}

/// Each slot's friction moments at state `y` and one node's channels, `[about the driving
/// gear, about the driven gear]` over `K_m l r_bi`: `mu kbar_j p_j a1_j` and
/// `mu kbar_j p_j a2_j`, with the sign of the sliding velocity (the arms are positive). The
/// physical moments are `M_1j = mu F_j sgn(u_s,j) rho_1(s_j)`, which enters the driving
/// gear's equation as `I_1 theta_1'' = T_1 - r_b1 W - sum_j M_1j`, and
/// `M_2j = mu F_j sgn(u_s,j) rho_2(s_j)`, in `I_2 theta_2'' = -T_2 + r_b2 W + sum_j M_2j`
/// (docs/models.md). Not used by the right-hand side; for the analysis and the tests.
pub fn friction_moments<R: Arith, const RELIEF: bool>(
    c: &[R; 9],
    ph: &[R; 17],
    y: &[R; 2],
) -> [[R; 2]; SLOTS] {
    let zero = R::zero();
    let u = y[0] + c[NEG_BACKLASH];
    let mut out = [[zero; 2]; SLOTS];
    for (j, m) in out.iter_mut().enumerate() {
        let p = (u - separation::<R, RELIEF>(c, ph, j)).max_sel(zero);
        let f = c[c::MU] * (ph[k_slot(j)] * p);
        *m = [f * ph[a1_slot(j)], f * ph[a2_slot(j)]];
    }
    out
}
