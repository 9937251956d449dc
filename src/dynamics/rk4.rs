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

use super::nodes::{forcing_nodes, StiffnessNodes};
use super::params::TrajectoryParams;
use std::fmt::Debug;
use std::ops::{Add, Div, Mul, Neg, Sub};

/// What one RK4 step computes in: a scalar ([`Real`]: f32, f64) or a pack of lanes of one
/// (the blocked CPU path), every operation lane-wise, so a pack computes exactly what the
/// scalar computes on each lane.
pub trait Arith:
    Copy + Add<Output = Self> + Sub<Output = Self> + Mul<Output = Self> + Neg<Output = Self>
{
    /// `a * b + c`: fused in f64, two roundings in f32 (see the module docs).
    fn madd(a: Self, b: Self, c: Self) -> Self;
    /// `if self > o { self } else { o }` (x86 `maxpd` semantics; WGSL `max` for non-NaN).
    fn max_sel(self, o: Self) -> Self;
    /// `if self < o { self } else { o }` (x86 `minpd` semantics; WGSL `min` for non-NaN).
    fn min_sel(self, o: Self) -> Self;
    /// `if self != 0 { a } else { 0 }` (a select, no multiply).
    fn nonzero_select(self, a: Self) -> Self;
    /// The constant 2.
    fn two() -> Self;
}

/// Every [`Real`] is an [`Arith`] with the scalar semantics documented there.
impl<T: Real> Arith for T {
    #[inline(always)]
    fn madd(a: Self, b: Self, c: Self) -> Self {
        Real::madd(a, b, c)
    }
    #[inline(always)]
    fn max_sel(self, o: Self) -> Self {
        if self > o {
            self
        } else {
            o
        }
    }
    #[inline(always)]
    fn min_sel(self, o: Self) -> Self {
        if self < o {
            self
        } else {
            o
        }
    }
    #[inline(always)]
    fn nonzero_select(self, a: Self) -> Self {
        if self != T::ZERO {
            a
        } else {
            T::ZERO
        }
    }
    #[inline(always)]
    fn two() -> Self {
        T::TWO
    }
}

/// The floating-point types the integrators run in (f32 and f64).
pub trait Real:
    Copy
    + Send
    + Sync
    + 'static
    + Debug
    + PartialOrd
    + PartialEq
    + Add<Output = Self>
    + Sub<Output = Self>
    + Mul<Output = Self>
    + Div<Output = Self>
    + Neg<Output = Self>
{
    /// 0.
    const ZERO: Self;
    /// 1.
    const ONE: Self;
    /// 2.
    const TWO: Self;
    /// True when [`Real::madd`] is fused (a single rounding).
    const FUSED: bool;
    /// Round an f64 to this type (nearest).
    fn from_f64(v: f64) -> Self;
    /// Widen to f64 (exact).
    fn to_f64(self) -> f64;
    /// `a * b + c`: fused in f64, two roundings in f32 (see the module docs).
    fn madd(a: Self, b: Self, c: Self) -> Self;
    /// Square root (correctly rounded).
    fn sqrt(self) -> Self;
    /// Natural logarithm.
    fn ln(self) -> Self;
    /// Absolute value.
    fn abs(self) -> Self;
    /// True unless NaN or infinite.
    fn is_finite(self) -> bool;
}

impl Real for f32 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const TWO: Self = 2.0;
    const FUSED: bool = false;
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self as f64
    }
    #[inline(always)]
    fn madd(a: Self, b: Self, c: Self) -> Self {
        a * b + c
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f32::sqrt(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        f32::ln(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f32::abs(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
}

impl Real for f64 {
    const ZERO: Self = 0.0;
    const ONE: Self = 1.0;
    const TWO: Self = 2.0;
    const FUSED: bool = true;
    #[inline(always)]
    fn from_f64(v: f64) -> Self {
        v
    }
    #[inline(always)]
    fn to_f64(self) -> f64 {
        self
    }
    #[inline(always)]
    fn madd(a: Self, b: Self, c: Self) -> Self {
        a.mul_add(b, c)
    }
    #[inline(always)]
    fn sqrt(self) -> Self {
        f64::sqrt(self)
    }
    #[inline(always)]
    fn ln(self) -> Self {
        f64::ln(self)
    }
    #[inline(always)]
    fn abs(self) -> Self {
        f64::abs(self)
    }
    #[inline(always)]
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
}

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

/// The backlash (dead-zone) function `f(x) = x - clamp(x, -b, b)`, branch-free.
///
/// `clamp` is written as `min(max(x, -b), b)` with the select semantics of the x86 `maxpd` /
/// `minpd` instructions (`max(x, y) = if x > y { x } else { y }`), so the scalar and the
/// vectorised code compile to the same operations. For `|x| <= b` the result is exactly +0.
#[inline(always)]
pub fn dead_zone<R: Arith>(x: R, b: R) -> R {
    dead_zone_edges(x, -b, b)
}

/// [`dead_zone`] with the edges given: `x - min(max(x, nb), b)`, `nb = -b`.
#[inline(always)]
fn dead_zone_edges<R: Arith>(x: R, nb: R, b: R) -> R {
    x - x.max_sel(nb).min_sel(b)
}

/// `f'(x)`: 1 outside the backlash (`|x| > b`), 0 inside; computed as `f(x) != 0`, which is
/// the same for every non-NaN `x` (`x - c == 0` exactly iff `x == c`).
#[inline(always)]
pub fn dead_zone_slope<R: Real>(x: R, b: R) -> R {
    if dead_zone(x, b) != R::ZERO {
        R::ONE
    } else {
        R::ZERO
    }
}

/// Right-hand side `x'' = g - 2 xi v - kbar f(x)` at one stage, `g = F_m + f_h w_h^2 cos`.
/// Returns `(a, f(x))`.
#[inline(always)]
fn accel<R: Arith>(x: R, v: R, g: R, k: R, nc2: R, nb: R, b: R) -> (R, R) {
    let f = dead_zone_edges(x, nb, b);
    (R::madd(-k, f, R::madd(nc2, v, g)), f)
}

/// Tangent right-hand side at one stage: `dv' = -2 xi dv - kbar f'(x) dx`.
#[inline(always)]
fn tangent_accel<R: Arith>(f: R, dx: R, dv: R, k: R, nc2: R) -> R {
    let ks = f.nonzero_select(k);
    R::madd(-ks, dx, nc2 * dv)
}

/// `2 s + t`, computed as `(s + s) + t`: doubling is exact, so this equals both the unfused
/// `2 * s + t` and the fused `fma(2, s, t)` bit for bit, and it runs on the adder.
#[inline(always)]
fn twice_plus<R: Arith>(s: R, t: R) -> R {
    (s + s) + t
}

#[inline(always)]
fn step_impl<R: Arith, const TANGENT: bool>(
    s: &mut State<R>,
    p: &StepParams<R>,
    k: [R; 3],
    c: [R; 3],
) {
    let (h, hh, h6, nc2) = (p.h, p.h_half, p.h_sixth, p.neg_two_xi);
    let (nb, b) = (p.neg_backlash, p.backlash);
    let g0 = R::madd(p.fh_w2, c[0], p.load);
    let g1 = R::madd(p.fh_w2, c[1], p.load);
    let g2 = R::madd(p.fh_w2, c[2], p.load);
    let (x, v) = (s.x, s.v);

    let (a1, f1) = accel(x, v, g0, k[0], nc2, nb, b);
    let x2 = R::madd(hh, v, x);
    let v2 = R::madd(hh, a1, v);
    let (a2, f2) = accel(x2, v2, g1, k[1], nc2, nb, b);
    let x3 = R::madd(hh, v2, x);
    let v3 = R::madd(hh, a2, v);
    let (a3, f3) = accel(x3, v3, g1, k[1], nc2, nb, b);
    let x4 = R::madd(h, v3, x);
    let v4 = R::madd(h, a3, v);
    let (a4, f4) = accel(x4, v4, g2, k[2], nc2, nb, b);
    let sx = twice_plus(v2 + v3, v) + v4;
    let sv = twice_plus(a2 + a3, a1) + a4;
    s.x = R::madd(h6, sx, x);
    s.v = R::madd(h6, sv, v);

    if TANGENT {
        let (dx, dv) = (s.dx, s.dv);
        let da1 = tangent_accel(f1, dx, dv, k[0], nc2);
        let dx2 = R::madd(hh, dv, dx);
        let dv2 = R::madd(hh, da1, dv);
        let da2 = tangent_accel(f2, dx2, dv2, k[1], nc2);
        let dx3 = R::madd(hh, dv2, dx);
        let dv3 = R::madd(hh, da2, dv);
        let da3 = tangent_accel(f3, dx3, dv3, k[1], nc2);
        let dx4 = R::madd(h, dv3, dx);
        let dv4 = R::madd(h, da3, dv);
        let da4 = tangent_accel(f4, dx4, dv4, k[2], nc2);
        let sdx = twice_plus(dv2 + dv3, dv) + dv4;
        let sdv = twice_plus(da2 + da3, da1) + da4;
        s.dx = R::madd(h6, sdx, dx);
        s.dv = R::madd(h6, sdv, dv);
    }
}

/// One RK4 step of the state `(x, v)`; the tangent is left untouched. `R` is f32, f64 or a
/// pack of lanes (the blocked path), in which case the constants are splatted or per lane.
/// `k` and `c` are `kbar` and the forcing cosine at nodes `2j, 2j + 1, 2j + 2` of step `j`.
#[inline(always)]
pub fn step<R: Arith>(state: &mut State<R>, p: &StepParams<R>, k: [R; 3], c: [R; 3]) {
    step_impl::<R, false>(state, p, k, c)
}

/// One RK4 step of the state and of the tangent `(dx, dv)` beside it (same stages; the
/// state's arithmetic is identical to [`step`]).
#[inline(always)]
pub fn step_tangent<R: Arith>(state: &mut State<R>, p: &StepParams<R>, k: [R; 3], c: [R; 3]) {
    step_impl::<R, true>(state, p, k, c)
}

/// Euclidean norm of the tangent, `sqrt(madd(dx, dx, dv * dv))` (the per-period
/// renormalisation of the Lyapunov computation divides `dx` and `dv` by it).
#[inline(always)]
pub fn tangent_norm<R: Real>(dx: R, dv: R) -> R {
    R::madd(dx, dx, dv * dv).sqrt()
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
