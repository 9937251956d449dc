//! The pair-wise contact model: the study's single-degree-of-freedom equation with the mesh
//! force summed over the tooth pairs in contact, each with its own stiffness and profile
//! deviation (issue 8 §4; the load-distribution idea of Kuang & Lin 2001 and Bajpai, Kahraman &
//! Anderson 2003, in the study's nondimensional form):
//!
//! `x'' + 2 xi x' + F_mesh(x, tau) = F_m + f_h w_h^2 cos(w_h tau + psi)`,
//! `F_mesh = sum_j kbar_j(tau) max(0, x - b - ebar_j(tau)) + kbar_back(tau) min(0, x + b)`.
//!
//! `kbar_j` is the stiffness of the pair in slot `j` (the pair at line-of-action position
//! `(Y + j) p_b` from the start of contact; 0 while out of contact) over the unworn mean mesh
//! stiffness, `ebar_j` its initial separation (wear plus relief of both flanks at its contact
//! point) over the reference length `l`. The back flanks carry no load under unidirectional
//! torque, so they are unworn and unmodified: `kbar_back` is the unworn mesh stiffness. With
//! every `ebar_j = 0` this is the study's model with `kbar = sum_j kbar_j` on the drive side.
//!
//! A trajectory may carry its own tip relief (`TrajectoryParams::model_params[0]`, um, both
//! gears, [`TIP_RELIEF_UM`]): the relief is linear in its amount for a fixed start diameter and
//! shape, so each slot's separation is `ebar_j + a rbar_j`, with `rbar_j` the separation per um
//! of tip relief (a table channel). Ensembles sample relief amounts without one table per
//! amount; `a = 0` leaves `ebar_j` exactly.
//!
//! # Arithmetic, in order (mirrored by `shaders/models/pairwise.wgsl`)
//! `g = madd(f_h w_h^2, cos, F_m)`, `acc = madd(nc2, v, g)`, `u = x + (-b)`; for `j = 0, 1, 2`:
//! `e_j = madd(a, rbar_j, ebar_j)`, `p_j = max(u - e_j, 0)`, `acc = madd(-kbar_j, p_j, acc)`;
//! then `q = min(x + b, 0)`,
//! `v' = madd(-kbar_back, q, acc)`. Tangent: `ks = sel(p_0, k_0) + sel(p_1, k_1) + sel(p_2, k_2)
//! + sel(q, k_back)` (`sel(f, k) = k if f != 0 else 0`), `dv' = madd(-ks, dx, nc2 * dv)`.

use super::study::{mesh_consts, BACKLASH, FH_W2, LOAD, NEG_BACKLASH, NEG_TWO_XI};
use super::Model;
use crate::dynamics::params::TrajectoryParams;
use crate::dynamics::arith::Arith;

/// Pair slots of the model: enough for every spur pair with contact ratio below 3.
pub const SLOTS: usize = 3;

/// Channel of the back-side stiffness in a node.
pub const K_BACK: usize = 0;

/// Channel of slot `j`'s stiffness.
pub const fn k_slot(j: usize) -> usize {
    1 + 2 * j
}

/// Channel of slot `j`'s deviation.
pub const fn e_slot(j: usize) -> usize {
    2 + 2 * j
}

/// Channel of slot `j`'s separation per um of tip relief (both gears).
pub const fn r_slot(j: usize) -> usize {
    1 + 2 * SLOTS + j
}

/// Channel of the forcing cosine.
pub const COS: usize = 1 + 3 * SLOTS;

/// Index in `TrajectoryParams::model_params` of the trajectory's own tip relief, um (both
/// gears; added to the table's deviations through the `rbar_j` channels).
pub const TIP_RELIEF_UM: usize = 0;

/// Index of the tip relief amount in the constants.
const RELIEF_C: usize = 5;

/// The pair-wise model (a zero-sized marker; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct Pairwise<const RELIEF: bool>;

/// The pair-wise model as problems name it (each trajectory may carry its own tip relief).
pub type PairwiseModel = Pairwise<true>;

/// The same model compiled without the per-trajectory relief term, for problems whose
/// trajectories carry none (`model_params[TIP_RELIEF_UM] = 0` everywhere): the separation is
/// then `ebar_j` itself, which is what `madd(0, rbar_j, ebar_j)` gives, so both compute the
/// same bits; this one skips three multiply-adds and three channel loads per stage.
pub type PairwiseNoRelief = Pairwise<false>;

/// The channels the per-pair curve (`crate::dynamics::curve::StiffnessCurve::pairwise`, which
/// fills them in this order) provides. Each per-pair model's channels are a prefix: the
/// pair-wise and multi-DOF models read the first ten, the friction model the first sixteen,
/// the planar model all (`fsign_j` is the regularised sign of slot `j`'s sliding velocity,
/// `crate::contact::PairPhase::friction_sign`).
pub const PER_PAIR_CHANNELS: &[&str] = &[
    "kbar_back",
    "kbar_0",
    "ebar_0",
    "kbar_1",
    "ebar_1",
    "kbar_2",
    "ebar_2",
    "rbar_0",
    "rbar_1",
    "rbar_2",
    "farm1_0",
    "farm1_1",
    "farm1_2",
    "farm2_0",
    "farm2_1",
    "farm2_2",
    "fsign_0",
    "fsign_1",
    "fsign_2",
];

impl<const RELIEF: bool> Model for Pairwise<RELIEF> {
    const KIND: super::ModelKind = super::ModelKind::Pairwise;
    const NAME: &'static str = "pairwise";
    const SUMMARY: &'static str = "each tooth pair with its own stiffness and profile deviation (wear and relief as geometry)";
    const TABLE_CHANNELS: &'static [&'static str] = PER_PAIR_CHANNELS.split_at(10).0;
    const CONST_NAMES: &'static [&'static str] = &[
        "neg_two_xi",
        "load",
        "fh_w2",
        "backlash",
        "neg_backlash",
        "tip_relief_um",
    ];
    const STATE_NAMES: &'static [&'static str] = &["x", "v"];
    const WGSL: &'static str = include_str!("../../../shaders/models/pairwise.wgsl");

    const INPUTS: super::ModelInputs = super::ModelInputs {
        stiffness: super::StiffnessInput::PerPair,
        lumped: false,
        cross: false,
    };
    const SWEEPABLE: &'static [&'static str] = &["tip_relief_um"];
    type Lean = PairwiseNoRelief;
    type State<T: Copy> = [T; 2];
    type Consts<T: Copy> = [T; 6];
    type Phase<T: Copy> = [T; 11];
    type Aux<T: Copy> = [T; 4];

    /// The lean compilation applies when no trajectory carries its own tip relief.
    fn lean_applies(trajectories: &[TrajectoryParams]) -> bool {
        trajectories
            .iter()
            .all(|t| t.model_params[TIP_RELIEF_UM] == 0.0)
    }

    fn consts(p: &TrajectoryParams) -> [f64; 6] {
        let [a, b, c, d, e] = mesh_consts(p);
        [a, b, c, d, e, p.model_params[TIP_RELIEF_UM]]
    }

    fn initial_state(p: &TrajectoryParams) -> [f64; 2] {
        [p.x0, p.v0]
    }

    #[inline(always)]
    fn rhs<R: Arith>(c: &[R; 6], ph: &[R; 11], y: &[R; 2]) -> ([R; 2], [R; 4]) {
        let (_, a, aux) = mesh_accel::<R, RELIEF>(c, c[RELIEF_C], ph, y[0], y[1]);
        ([y[1], a], aux)
    }

    #[inline(always)]
    fn contact_forces<R: Arith>(c: &[R; 6], ph: &[R; 11], y: &[R; 2]) -> [R; 2] {
        mesh_forces::<R, RELIEF>(c, c[RELIEF_C], ph, y[0])
    }

    #[inline(always)]
    fn tangent<R: Arith>(c: &[R; 6], ph: &[R; 11], aux: &[R; 4], d: &[R; 2]) -> [R; 2] {
        let ks = engaged_stiffness(ph, aux);
        [d[1], R::madd(-ks, d[0], c[NEG_TWO_XI] * d[1])]
    }
}

/// The pair-wise mesh acceleration (the module docs' arithmetic, in order), shared by every
/// model with this mesh: `(g, v', aux)` at mesh deflection `x` and its rate `v`, with `g` the
/// load plus forcing, `aux` the per-pair penetrations and the back-side `q`. `c` holds the mesh
/// constants in the study model's order (`-(2 xi)`, `F_m`, `f_h w_h^2`, `b`, `-b`); with
/// `RELIEF`, `a` um of tip relief add `a rbar_j` to each separation.
#[inline(always)]
pub(crate) fn mesh_accel<R: Arith, const RELIEF: bool>(
    c: &[R],
    a: R,
    ph: &[R; 11],
    x: R,
    v: R,
) -> (R, R, [R; 4]) {
    let zero = R::zero();
    let g = R::madd(c[FH_W2], ph[COS], c[LOAD]);
    let mut acc = R::madd(c[NEG_TWO_XI], v, g);
    let u = x + c[NEG_BACKLASH];
    let mut aux = [zero; 4];
    for j in 0..SLOTS {
        let e = if RELIEF {
            R::madd(a, ph[r_slot(j)], ph[e_slot(j)])
        } else {
            ph[e_slot(j)]
        };
        let p = (u - e).max_sel(zero);
        acc = R::madd(-ph[k_slot(j)], p, acc);
        aux[j] = p;
    }
    let q = (x + c[BACKLASH]).min_sel(zero);
    aux[SLOTS] = q;
    (g, R::madd(-ph[K_BACK], q, acc), aux)
}

/// The stiffness of the engaged flanks at a stage whose [`mesh_accel`] gave `aux` (the
/// tangent's `kbar f'(x)`).
#[inline(always)]
pub(crate) fn engaged_stiffness<R: Arith>(ph: &[R; 11], aux: &[R; 4]) -> R {
    let mut ks = aux[0].nonzero_select(ph[k_slot(0)]);
    for j in 1..SLOTS {
        ks = ks + aux[j].nonzero_select(ph[k_slot(j)]);
    }
    ks + aux[SLOTS].nonzero_select(ph[K_BACK])
}

/// `[drive, back]` mesh forces at deflection `x` ([`Model::contact_forces`]) for the mesh
/// constants `c` (the study model's order) and, with `RELIEF`, `a` um of tip relief: the
/// penetrations of [`mesh_accel`] (the same operations), `drive = sum_j kbar_j p_j` accumulated
/// as `madd(kbar_j, p_j, drive)` from pair 0, `back = kbar_back min(x + b, 0)`.
#[inline(always)]
pub(crate) fn mesh_forces<R: Arith, const RELIEF: bool>(
    c: &[R],
    a: R,
    ph: &[R],
    x: R,
) -> [R; 2] {
    let zero = R::zero();
    let u = x + c[NEG_BACKLASH];
    let mut drive = zero;
    for j in 0..SLOTS {
        let e = if RELIEF {
            R::madd(a, ph[r_slot(j)], ph[e_slot(j)])
        } else {
            ph[e_slot(j)]
        };
        let p = (u - e).max_sel(zero);
        drive = if j == 0 {
            ph[k_slot(j)] * p
        } else {
            R::madd(ph[k_slot(j)], p, drive)
        };
    }
    [drive, ph[K_BACK] * (x + c[BACKLASH]).min_sel(zero)]
}
