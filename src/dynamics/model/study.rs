//! The study's single-degree-of-freedom model (physics.md §5):
//!
//! `x'' + 2 xi x' + kbar(tau) f(x) = F_m + f_h w_h^2 cos(w_h tau + psi)`,
//! `f(x) = x - clamp(x, -b, b)`,
//!
//! with the tangent `d'' + 2 xi d' + kbar(tau) f'(x) d = 0`, `f'(x) = 1` outside the backlash.
//! Displacements in units of the reference length `l`, time in units of `1 / omega_n`.
//!
//! # Arithmetic, in order (what the WGSL part `shaders/models/study.wgsl` mirrors)
//! With `g = madd(f_h w_h^2, cos, F_m)`, `nc2 = -(2 xi)` and `f` as [`crate::dynamics::arith::dead_zone`]:
//! `x' = v`, `v' = madd(-kbar, f(x), madd(nc2, v, g))`; tangent
//! `dx' = dv`, `dv' = madd(-(kbar if f(x) != 0 else 0), dx, nc2 * dv)`.

use super::Model;
use crate::dynamics::params::TrajectoryParams;
use crate::dynamics::arith::{dead_zone_edges, Arith};

/// The study's model (a zero-sized marker; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct StudyModel;

/// Index of `-(2 xi)` in the constants.
pub const NEG_TWO_XI: usize = 0;
/// Index of `F_m`.
pub const LOAD: usize = 1;
/// Index of `f_h w_h^2`.
pub const FH_W2: usize = 2;
/// Index of `b`.
pub const BACKLASH: usize = 3;
/// Index of `-b`.
pub const NEG_BACKLASH: usize = 4;

/// The step constants shared by the study and the pair-wise model, in f64:
/// `[-(2 xi), F_m, f_h w_h^2, b, -b]` (`f_h w_h^2` computed as `(f_h w_h) w_h`).
pub fn mesh_consts(p: &TrajectoryParams) -> [f64; 5] {
    [
        -(2.0 * p.damping),
        p.load,
        p.fh * p.omega * p.omega,
        p.backlash,
        -p.backlash,
    ]
}

impl Model for StudyModel {
    const KIND: super::ModelKind = super::ModelKind::Study;
    const NAME: &'static str = "study";
    const SUMMARY: &'static str = "one mesh stiffness on the backlash dead zone (the study's model)";
    const TABLE_CHANNELS: &'static [&'static str] = &["kbar"];
    const CONST_NAMES: &'static [&'static str] =
        &["neg_two_xi", "load", "fh_w2", "backlash", "neg_backlash"];
    const STATE_NAMES: &'static [&'static str] = &["x", "v"];
    const WGSL: &'static str = include_str!("../../../shaders/models/study.wgsl");

    type Lean = Self;
    type State<T: Copy> = [T; 2];
    type Consts<T: Copy> = [T; 5];
    type Phase<T: Copy> = [T; 2];
    type Aux<T: Copy> = T;

    fn consts(p: &TrajectoryParams) -> [f64; 5] {
        mesh_consts(p)
    }

    fn initial_state(p: &TrajectoryParams) -> [f64; 2] {
        [p.x0, p.v0]
    }

    #[inline(always)]
    fn rhs<R: Arith>(c: &[R; 5], ph: &[R; 2], y: &[R; 2]) -> ([R; 2], R) {
        let g = R::madd(c[FH_W2], ph[1], c[LOAD]);
        let f = dead_zone_edges(y[0], c[NEG_BACKLASH], c[BACKLASH]);
        let a = R::madd(-ph[0], f, R::madd(c[NEG_TWO_XI], y[1], g));
        ([y[1], a], f)
    }

    #[inline(always)]
    fn contact_forces<R: Arith>(c: &[R; 5], ph: &[R; 2], y: &[R; 2]) -> [R; 2] {
        let x = y[0];
        [
            ph[0] * (x + c[NEG_BACKLASH]).max_sel(R::zero()),
            ph[0] * (x + c[BACKLASH]).min_sel(R::zero()),
        ]
    }

    #[inline(always)]
    fn tangent<R: Arith>(c: &[R; 5], ph: &[R; 2], f: &R, d: &[R; 2]) -> [R; 2] {
        let ks = f.nonzero_select(ph[0]);
        [d[1], R::madd(-ks, d[0], c[NEG_TWO_XI] * d[1])]
    }
}
