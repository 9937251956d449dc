//! The arithmetic every model and the RK4 step are written over: a scalar ([`Real`]: f32, f64)
//! or a pack of SIMD lanes ([`Arith`]), and the backlash (dead-zone) function the models share.
//! Apart from the stepper (`super::rk4`) so that the models and the stepper, which use each
//! other's types, both stand on it.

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
    /// The constant 0.
    fn zero() -> Self;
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
    #[inline(always)]
    fn zero() -> Self {
        T::ZERO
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
pub fn dead_zone_edges<R: Arith>(x: R, nb: R, b: R) -> R {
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
