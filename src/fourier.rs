//! Fourier series of the normalised mesh stiffness over one mesh period: the coefficients the
//! integrators consume, and the file format a user brings stiffness from FEA or another tool in.
//!
//! `k(Y) / K_m = a0 + sum_{i=1..H} (cos_i cos(2 pi i Y) + sin_i sin(2 pi i Y))`, `Y` in `[0, 1)`
//! from the entry of a pair. `a0 = 1` when the curve is normalised by its own mean; a worn curve
//! normalised by the unworn `K_m` has `a0 = 1 - reduction`.

use serde::{Deserialize, Serialize};

/// Truncated Fourier series of `k(Y) / K_m`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct FourierSeries {
    /// Number of harmonics `H`.
    pub harmonics: usize,
    /// Constant term (mean of `k / K_m`); 1 when omitted in a file.
    #[serde(default = "one")]
    pub a0: f64,
    /// `cos_i`, `i = 1..H`.
    pub cos: Vec<f64>,
    /// `sin_i`, `i = 1..H`.
    pub sin: Vec<f64>,
    /// RMS error of the series against the exact curve it was fitted to (0 if unknown).
    #[serde(default)]
    pub rms_error: f64,
    /// Largest absolute error against the exact curve (0 if unknown).
    #[serde(default)]
    pub max_error: f64,
    /// The reference mean stiffness `K_m` in N/m, when known.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub mean_n_per_m: Option<f64>,
}

fn one() -> f64 {
    1.0
}

impl FourierSeries {
    /// Value of `k(Y) / K_m` at mesh phase `y` (any real; the series is 1-periodic).
    pub fn eval(&self, y: f64) -> f64 {
        let y = y - y.floor();
        let mut sum = self.a0;
        for i in 0..self.harmonics {
            let arg = std::f64::consts::TAU * (i + 1) as f64 * y;
            sum += self.cos[i] * arg.cos() + self.sin[i] * arg.sin();
        }
        sum
    }
}
