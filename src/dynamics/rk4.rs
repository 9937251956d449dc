//! The scalar reference RK4 step: THE definition of one integration step of
//! `x'' + 2 xi x' + kbar(tau) f(x) = F_m + f_h w_h^2 cos(w_h tau + psi)` (physics.md §5),
//! with the tangent equation `d'' + 2 xi d' + kbar(tau) f'(x) d = 0` beside it for the largest
//! Lyapunov exponent.
//!
//! Every backend reproduces this function operation for operation: the blocked CPU path
//! (`crate::backend::cpu`) equals it bit for bit, and the WGSL shader mirrors it.
//!
//! # Arithmetic, in order (what a mirror must do)
//! `madd(a, b, c)` means `a * b + c`:
//! * in **f32** it is a plain multiply, rounded, then a plain add, rounded (WGSL: `a * b + c`,
//!   *not* `fma`), because that is what the shader writes;
//! * in **f64** it is the fused multiply-add with a single rounding (`f64::mul_add`, WGSL `fma`).
//!   A fused multiply-add is correctly rounded, so it gives the same bits on every machine
//!   (hardware FMA or the C library's `fma`); the vectorised CPU path uses the hardware
//!   instruction and still equals this reference exactly.
//!
//! With `H = h / 2`, `nc2 = -(2 xi)`, per node `g = madd(fh_w2, cos_node, load)` and
//! `f(x) = x - clamp(x, -b, b)`, where `clamp` is `min(max(x, -b), b)`:
//!
//! ```text
//! a(x, v, g, k) = madd(-k, f(x), madd(nc2, v, g))
//! a1 = a(x,  v,  g0, k0)
//! x2 = madd(H, v,  x);   v2 = madd(H, a1, v);   a2 = a(x2, v2, g1, k1)
//! x3 = madd(H, v2, x);   v3 = madd(H, a2, v);   a3 = a(x3, v3, g1, k1)
//! x4 = madd(h, v3, x);   v4 = madd(h, a3, v);   a4 = a(x4, v4, g2, k2)
//! x' = madd(h/6, ((v2 + v3) + (v2 + v3)) + v + v4, x)
//! v' = madd(h/6, ((a2 + a3) + (a2 + a3)) + a1 + a4, v)
//! ```
//! (sums left to right; `(s + s) + t` equals `2 * s + t` and `fma(2, s, t)` exactly, since
//! doubling is exact).
//!
//! The tangent `(dx, dv)` takes the same stages with the stage slope
//! `s(x) = 1 if |x| > b else 0` (computed as `f(x) != 0`, identical for every non-NaN `x`):
//! `da(x, dx, dv, k) = madd(-(k s(x)), dx, nc2 * dv)` where `k s(x)` is `k` or `0` (a select,
//! no multiply), and `dx2 = madd(H, dv, dx)`, `dv2 = madd(H, da1, dv)`, ... exactly as above.
//!
//! The constants `h`, `h/2`, `h/6`, `-(2 xi)`, `f_h w_h^2` are computed once in f64 and rounded
//! to the working precision ([`StepParams::from_trajectory`]); the shader receives them
//! precomputed the same way.

pub use super::arith::{dead_zone, dead_zone_edges, dead_zone_slope, Arith, Real};
use super::model::{Model, SVec, StudyModel};
use super::nodes::{forcing_nodes, StiffnessNodes};
use super::params::TrajectoryParams;
use std::fmt::Debug;

/// State of one trajectory: displacement `x`, velocity `v = x'` (dimensionless), and the
/// tangent vector `(dx, dv)` of the linearised flow (used only by [`step_tangent`]).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct State<R> {
    /// Displacement `x`, in units of the reference length.
    pub x: R,
    /// Velocity `x'`, per unit nondimensional time.
    pub v: R,
    /// Tangent displacement component.
    pub dx: R,
    /// Tangent velocity component.
    pub dv: R,
}

impl<R: Real> State<R> {
    /// State `(x, v)` with the tangent at `(1, 0)` (the Lyapunov start vector).
    pub fn new(x: R, v: R) -> Self {
        State {
            x,
            v,
            dx: R::ONE,
            dv: R::ZERO,
        }
    }
}

/// The per-trajectory constants of one RK4 step, already rounded to the working precision.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepParams<R> {
    /// Step `h = T / S = 2 pi / (w_h S)`.
    pub h: R,
    /// `h / 2`.
    pub h_half: R,
    /// `h / 6`.
    pub h_sixth: R,
    /// `-(2 xi)`, the damping coefficient with its sign.
    pub neg_two_xi: R,
    /// Mean load `F_m`.
    pub load: R,
    /// Excitation amplitude `f_h w_h^2`.
    pub fh_w2: R,
    /// Half backlash `b >= 0`.
    pub backlash: R,
    /// `-b` (exact), the lower edge of the dead zone.
    pub neg_backlash: R,
}

impl<R: Real> StepParams<R> {
    /// Derive the step constants of a trajectory at `S` steps per mesh period: every value is
    /// computed in f64 and rounded once to `R` (`h = (2 pi / w_h) / S`, `h/2 = 0.5 h`,
    /// `h/6 = h / 6`, `-(2 xi)`, `f_h w_h^2 = (f_h w_h) w_h`).
    pub fn from_trajectory(p: &TrajectoryParams, steps_per_period: u32) -> Self {
        let h = std::f64::consts::TAU / p.omega / steps_per_period as f64;
        StepParams {
            h: R::from_f64(h),
            h_half: R::from_f64(0.5 * h),
            h_sixth: R::from_f64(h / 6.0),
            neg_two_xi: R::from_f64(-(2.0 * p.damping)),
            load: R::from_f64(p.load),
            fh_w2: R::from_f64(p.fh * p.omega * p.omega),
            backlash: R::from_f64(p.backlash),
            neg_backlash: -R::from_f64(p.backlash),
        }
    }
}

/// Node tables of one wear state in the working precision, with node `2S` (= node 0) appended,
/// so step `j` of a period reads entries `2j, 2j + 1, 2j + 2` without a wrap.
#[derive(Debug, Clone, PartialEq)]
pub struct NodeTable<R> {
    /// `S`.
    pub steps_per_period: u32,
    /// `kbar` at nodes `0..=2S`, rounded once from the f64 table.
    pub kbar: Vec<R>,
}

impl<R: Real> NodeTable<R> {
    /// Convert an f64 stiffness table (once) and append the wrap node.
    pub fn from_nodes(nodes: &StiffnessNodes) -> Self {
        let mut kbar: Vec<R> = nodes.kbar.iter().map(|&k| R::from_f64(k)).collect();
        kbar.push(kbar[0]);
        NodeTable {
            steps_per_period: nodes.steps_per_period,
            kbar,
        }
    }

    /// The `kbar` channel of a study-model phase table (converted once, wrap node appended).
    /// A table without a `kbar` channel gives an empty table.
    pub fn from_table(table: &super::phase::PhaseTable) -> Self {
        let mut kbar: Vec<R> = table
            .channel("kbar")
            .unwrap_or_default()
            .into_iter()
            .map(R::from_f64)
            .collect();
        if let Some(&k0) = kbar.first() {
            kbar.push(k0);
        }
        NodeTable {
            steps_per_period: table.steps_per_period,
            kbar,
        }
    }

    /// `kbar` at the three nodes of step `j` (`0 <= j < S`).
    #[inline(always)]
    pub fn step_nodes(&self, j: usize) -> [R; 3] {
        [self.kbar[2 * j], self.kbar[2 * j + 1], self.kbar[2 * j + 2]]
    }
}

/// The forcing `cos(2 pi j / (2S) + psi)` at nodes `0..=2S` in the working precision
/// (computed in f64 by [`forcing_nodes`], rounded once, wrap node appended).
pub fn forcing_table<R: Real>(steps_per_period: u32, psi_rad: f64) -> Vec<R> {
    let mut c: Vec<R> = forcing_nodes(steps_per_period, psi_rad)
        .into_iter()
        .map(R::from_f64)
        .collect();
    c.push(c[0]);
    c
}

/// The step sizes of a trajectory in the working precision: `h = T / S`, `h / 2`, `h / 6`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSizes<R> {
    /// Step `h = T / S = 2 pi / (w_h S)`.
    pub h: R,
    /// `h / 2`.
    pub h_half: R,
    /// `h / 6`.
    pub h_sixth: R,
}

impl<R: Real> StepSizes<R> {
    /// The step sizes of a trajectory at mesh frequency `omega` with `S` steps per mesh period:
    /// each computed in f64 (`h = (2 pi / w_h) / S`, `0.5 h`, `h / 6`) and rounded once to `R`.
    pub fn new(omega: f64, steps_per_period: u32) -> Self {
        let h = std::f64::consts::TAU / omega / steps_per_period as f64;
        StepSizes {
            h: R::from_f64(h),
            h_half: R::from_f64(0.5 * h),
            h_sixth: R::from_f64(h / 6.0),
        }
    }
}

/// `y + a k`, component by component, as `madd(a, k, y)`.
#[inline(always)]
fn axpy<R: Arith, S: SVec<R>>(a: R, k: &S, y: &S) -> S {
    let mut out = *y;
    for i in 0..S::LEN {
        out[i] = R::madd(a, k[i], y[i]);
    }
    out
}

/// `y + h6 ((2 (k2 + k3) + k1) + k4)`, component by component (RK4's combination).
#[inline(always)]
fn combine<R: Arith, S: SVec<R>>(h6: R, k: [&S; 4], y: &mut S) {
    for i in 0..S::LEN {
        let s = twice_plus(k[1][i] + k[2][i], k[0][i]) + k[3][i];
        y[i] = R::madd(h6, s, y[i]);
    }
}

/// THE RK4 step of every model: one step of the state `y` of model `M` and, with `TANGENT`,
/// of the tangent `d` beside it (the same stages, `d' = J(y_stage) d`). `ph` holds the phase
/// channels at the step's three nodes `2j, 2j + 1, 2j + 2` (stage 1, stages 2 and 3, stage 4).
///
/// `R` is f32, f64 or a pack of lanes; the operation order is the module docs' (stages
/// `y2 = madd(h/2, k1, y)`, `y3 = madd(h/2, k2, y)`, `y4 = madd(h, k3, y)`,
/// `y' = madd(h/6, ((k2 + k3) + (k2 + k3)) + k1 + k4, y)`), so every backend that mirrors it
/// agrees bit for bit.
#[inline(always)]
pub fn rk4_step<M: Model, R: Arith, const TANGENT: bool>(
    y: &mut M::State<R>,
    d: &mut M::State<R>,
    c: &M::Consts<R>,
    hs: &StepSizes<R>,
    ph: &[M::Phase<R>; 3],
) {
    let (h, hh, h6) = (hs.h, hs.h_half, hs.h_sixth);
    let (k1, a1) = M::rhs(c, &ph[0], y);
    let y2 = axpy(hh, &k1, y);
    let (k2, a2) = M::rhs(c, &ph[1], &y2);
    let y3 = axpy(hh, &k2, y);
    let (k3, a3) = M::rhs(c, &ph[1], &y3);
    let y4 = axpy(h, &k3, y);
    let (k4, a4) = M::rhs(c, &ph[2], &y4);
    combine(h6, [&k1, &k2, &k3, &k4], y);
    if TANGENT {
        let dk1 = M::tangent(c, &ph[0], &a1, d);
        let d2 = axpy(hh, &dk1, d);
        let dk2 = M::tangent(c, &ph[1], &a2, &d2);
        let d3 = axpy(hh, &dk2, d);
        let dk3 = M::tangent(c, &ph[1], &a3, &d3);
        let d4 = axpy(h, &dk3, d);
        let dk4 = M::tangent(c, &ph[2], &a4, &d4);
        combine(h6, [&dk1, &dk2, &dk3, &dk4], d);
    }
}

/// `2 s + t`, computed as `(s + s) + t`: doubling is exact, so this equals both the unfused
/// `2 * s + t` and the fused `fma(2, s, t)` bit for bit, and it runs on the adder.
#[inline(always)]
fn twice_plus<R: Arith>(s: R, t: R) -> R {
    (s + s) + t
}

/// The study model's step on the `(x, v)` / `(dx, dv)` form: [`rk4_step`] of
/// [`StudyModel`] with the constants of `p` and `kbar`, forcing cosine `c` at the step's nodes.
#[inline(always)]
fn study_step<R: Arith, const TANGENT: bool>(
    s: &mut State<R>,
    p: &StepParams<R>,
    k: [R; 3],
    c: [R; 3],
) {
    let consts = [p.neg_two_xi, p.load, p.fh_w2, p.backlash, p.neg_backlash];
    let hs = StepSizes {
        h: p.h,
        h_half: p.h_half,
        h_sixth: p.h_sixth,
    };
    let ph = [[k[0], c[0]], [k[1], c[1]], [k[2], c[2]]];
    let mut y = [s.x, s.v];
    let mut d = [s.dx, s.dv];
    rk4_step::<StudyModel, R, TANGENT>(&mut y, &mut d, &consts, &hs, &ph);
    [s.x, s.v] = y;
    if TANGENT {
        [s.dx, s.dv] = d;
    }
}

/// One RK4 step of the study model's state `(x, v)`; the tangent is left untouched. `R` is
/// f32, f64 or a pack of lanes. `k` and `c` are `kbar` and the forcing cosine at nodes
/// `2j, 2j + 1, 2j + 2` of step `j`. (The study model through [`rk4_step`].)
#[inline(always)]
pub fn step<R: Arith>(state: &mut State<R>, p: &StepParams<R>, k: [R; 3], c: [R; 3]) {
    study_step::<R, false>(state, p, k, c)
}

/// One RK4 step of the study model's state and of the tangent `(dx, dv)` beside it (same
/// stages; the state's arithmetic is identical to [`step`]).
#[inline(always)]
pub fn step_tangent<R: Arith>(state: &mut State<R>, p: &StepParams<R>, k: [R; 3], c: [R; 3]) {
    study_step::<R, true>(state, p, k, c)
}

/// Euclidean norm of the tangent, `sqrt(madd(dx, dx, dv * dv))` (the per-period
/// renormalisation of the Lyapunov computation divides `dx` and `dv` by it).
#[inline(always)]
pub fn tangent_norm<R: Real>(dx: R, dv: R) -> R {
    R::madd(dx, dx, dv * dv).sqrt()
}

/// Steps between checks of the tangent's size ([`tangent_rescale`]): after steps `j` of a
/// period with `j % TANGENT_CHECK_STEPS == TANGENT_CHECK_STEPS - 1`.
pub const TANGENT_CHECK_STEPS: usize = 8;

/// `(tiny, big, ln big)`: a tangent with `max(|dx|, |dv|) < tiny` is multiplied by
/// `big = 1 / tiny`: `2^-60` / `2^60` in f32, `2^-500` / `2^500` in f64 (powers of two, so the
/// scaling is exact and commutes with the linear tangent step bit for bit).
pub fn tangent_scale_limits<R: Real>() -> (R, R, f64) {
    // f32-like types round f64::MIN_POSITIVE to zero.
    let e = if R::from_f64(f64::MIN_POSITIVE) == R::ZERO {
        60
    } else {
        500
    };
    let big = 2f64.powi(e);
    (
        R::from_f64(1.0 / big),
        R::from_f64(big),
        e as f64 * std::f64::consts::LN_2,
    )
}

/// Keep a fast-decaying tangent out of the subnormal range within a period: if
/// `max(|dx|, |dv|) < tiny`, scale both by `big` and count it in `rescales`
/// ([`tangent_scale_limits`]). The period's `ln n` is then `ln(n) - rescales ln(big)`
/// ([`tangent_log_norm`]). Without this, a strongly damped trajectory (`lambda T < -87` in
/// f32) would underflow to a zero tangent and be lost.
#[inline(always)]
pub fn tangent_rescale<R: Real>(dx: &mut R, dv: &mut R, rescales: &mut u32, tiny: R, big: R) {
    let m = {
        let (a, b) = (dx.abs(), dv.abs());
        if a > b {
            a
        } else {
            b
        }
    };
    if m < tiny {
        *dx = *dx * big;
        *dv = *dv * big;
        *rescales += 1;
    }
}

/// `ln` of the true tangent norm at the end of a period: `ln(n)` when the tangent was never
/// rescaled (bit for bit the plain computation), else `ln(n) - rescales ln(big)`.
#[inline(always)]
pub fn tangent_log_norm<R: Real>(n: R, rescales: u32, ln_big: f64) -> R {
    if rescales == 0 {
        n.ln()
    } else {
        n.ln() - R::from_f64(rescales as f64 * ln_big)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn dead_zone_values() {
        assert_eq!(dead_zone(0.3_f64, 0.5), 0.0);
        assert_eq!(dead_zone(0.7_f64, 0.5), 0.7 - 0.5);
        assert_eq!(dead_zone(-0.7_f64, 0.5), -0.7 + 0.5);
        assert_eq!(dead_zone(0.5_f64, 0.5), 0.0);
        assert_eq!(dead_zone_slope(0.5_f64, 0.5), 0.0);
        assert_eq!(dead_zone_slope(0.5000001_f64, 0.5), 1.0);
        assert_eq!(dead_zone_slope(-0.6_f32, 0.5), 1.0);
        assert!(dead_zone(f64::NAN, 0.5).is_nan());
        // b = 0: f(x) = x.
        assert_eq!(dead_zone(-1.25_f64, 0.0), -1.25);
    }
}
