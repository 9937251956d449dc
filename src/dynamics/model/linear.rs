//! The linear mesh oscillator: the study's model (physics.md §5) with the backlash removed,
//!
//! `x'' + 2 xi x' + kbar(tau) x = F_m + f_h w_h^2 cos(w_h tau + psi)`,
//!
//! a forced Hill equation (the mesh never separates). It is the reference for the linear
//! limits of the nonlinear models (a large mean load keeps the study's model out of its
//! dead zone, where both are this equation shifted by `b`) and for parametric resonance: with a
//! constant `kbar` its steady state is the forced linear oscillator's, `x = F_m / kbar + A cos`,
//! `A = f_h w_h^2 / sqrt((kbar - w_h^2)^2 + (2 xi w_h)^2)` (Den Hartog, *Mechanical
//! Vibrations*, §2.3), and its Floquet multipliers have modulus `exp(-xi T)`.
//!
//! It is also the worked example of the model interface: this file, its WGSL part
//! `shaders/models/linear.wgsl` and one registry line in `dynamics::model` are all it took
//! (docs/architecture.md, "Adding a model"); `tests/suite/model_interface.rs` runs it on the CPU and
//! the GPU and through the commands.
//!
//! # Arithmetic, in order (what the WGSL part mirrors)
//! `g = madd(f_h w_h^2, cos, F_m)`, `x' = v`, `v' = madd(-kbar, x, madd(nc2, v, g))` with
//! `nc2 = -(2 xi)`; tangent `dx' = dv`, `dv' = madd(-kbar, dx, nc2 * dv)`.

use super::Model;
use crate::dynamics::params::TrajectoryParams;
use crate::dynamics::arith::Arith;

/// The linear mesh oscillator (a zero-sized marker; see the module docs).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LinearModel;

/// Index of `-(2 xi)` in the constants.
pub const NEG_TWO_XI: usize = 0;
/// Index of `F_m`.
pub const LOAD: usize = 1;
/// Index of `f_h w_h^2`.
pub const FH_W2: usize = 2;

impl Model for LinearModel {
    const KIND: super::ModelKind = super::ModelKind::Linear;
    const NAME: &'static str = "linear";
    const SUMMARY: &'static str = "the study's mesh oscillator without backlash (linear, time-varying: the reference)";
    const TABLE_CHANNELS: &'static [&'static str] = &["kbar"];
    const CONST_NAMES: &'static [&'static str] = &["neg_two_xi", "load", "fh_w2"];
    const STATE_NAMES: &'static [&'static str] = &["x", "v"];
    const WGSL: &'static str = include_str!("../../../shaders/models/linear.wgsl");

    type Lean = Self;
    type State<T: Copy> = [T; 2];
    type Consts<T: Copy> = [T; 3];
    type Phase<T: Copy> = [T; 2];
    type Aux<T: Copy> = ();

    fn consts(p: &TrajectoryParams) -> [f64; 3] {
        [-(2.0 * p.damping), p.load, p.fh * p.omega * p.omega]
    }

    fn initial_state(p: &TrajectoryParams) -> [f64; 2] {
        [p.x0, p.v0]
    }

    #[inline(always)]
    fn rhs<R: Arith>(c: &[R; 3], ph: &[R; 2], y: &[R; 2]) -> ([R; 2], ()) {
        let g = R::madd(c[FH_W2], ph[1], c[LOAD]);
        let a = R::madd(-ph[0], y[0], R::madd(c[NEG_TWO_XI], y[1], g));
        ([y[1], a], ())
    }

    /// The spring force `kbar x`, on the drive side when `x > 0` and the back side when `x < 0`.
    #[inline(always)]
    fn contact_forces<R: Arith>(_c: &[R; 3], ph: &[R; 2], y: &[R; 2]) -> [R; 2] {
        [
            ph[0] * y[0].max_sel(R::zero()),
            ph[0] * y[0].min_sel(R::zero()),
        ]
    }

    #[inline(always)]
    fn tangent<R: Arith>(c: &[R; 3], ph: &[R; 2], _aux: &(), d: &[R; 2]) -> [R; 2] {
        [d[1], R::madd(-ph[0], d[0], c[NEG_TWO_XI] * d[1])]
    }
}
