//! The normalised mesh stiffness of one wear state: what the dynamics consumes.

use crate::error::{Error, Result};
use crate::fourier::FourierSeries;
use serde::{Deserialize, Serialize};

/// Normalised mesh stiffness of one wear state: what the dynamics consumes.
///
/// `kbar_samples[i] = k(Y_i) / K_m0` at `Y_i = i / len`, `Y = 0` at the entry of a pair (the
/// driving gear's lowest active point meets the driven tip), `K_m0` the UNWORN mean mesh
/// stiffness, so the worn curve has mean `1 - reduction_percent / 100`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NormalisedStiffness {
    /// `k(Y) / K_m0` at `Y = i / len`, `i = 0..len`.
    pub kbar_samples: Vec<f64>,
    /// `K_m0`, the unworn mean mesh stiffness, N/m.
    pub reference_mean_n_per_m: f64,
    /// `100 (1 - mean(k_worn) / K_m0)`; 0 when unworn.
    pub reduction_percent: f64,
}

impl NormalisedStiffness {
    /// Build from samples of the mesh stiffness in N/m and the unworn mean `K_m0`.
    pub fn from_samples(k_n_per_m: &[f64], reference_mean_n_per_m: f64) -> Result<Self> {
        if k_n_per_m.is_empty() {
            return Err(Error::invalid("stiffness samples", 0, ">= 1 sample"));
        }
        if !(reference_mean_n_per_m.is_finite() && reference_mean_n_per_m > 0.0) {
            return Err(Error::Numerical(format!(
                "reference mean stiffness {reference_mean_n_per_m} is not finite and positive"
            )));
        }
        if let Some(bad) = k_n_per_m.iter().find(|v| !v.is_finite() || **v <= 0.0) {
            return Err(Error::Numerical(format!(
                "mesh stiffness sample {bad} N/m is not finite and positive"
            )));
        }
        let kbar: Vec<f64> = k_n_per_m
            .iter()
            .map(|k| k / reference_mean_n_per_m)
            .collect();
        let mean = kbar.iter().sum::<f64>() / kbar.len() as f64;
        let reduction = 100.0 * (1.0 - mean);
        Ok(NormalisedStiffness {
            kbar_samples: kbar,
            reference_mean_n_per_m,
            reduction_percent: if reduction.abs() < 1e-12 {
                0.0
            } else {
                reduction
            },
        })
    }

    /// Mean of `kbar` (= `1 - reduction_percent / 100`).
    pub fn mean(&self) -> f64 {
        self.kbar_samples.iter().sum::<f64>() / self.kbar_samples.len() as f64
    }

    /// `kbar(y)` by periodic linear interpolation between the samples, for any real `y`.
    pub fn eval_exact(&self, y: f64) -> f64 {
        let n = self.kbar_samples.len();
        if n == 0 || !y.is_finite() {
            return f64::NAN;
        }
        let t = (y - y.floor()) * n as f64;
        let i = (t.floor() as usize).min(n - 1);
        let f = t - i as f64;
        let a = self.kbar_samples[i];
        let b = self.kbar_samples[(i + 1) % n];
        a + f * (b - a)
    }

    /// Fourier fit with `harmonics` terms (rustfft over the samples): `a0` = the mean, errors
    /// against the samples filled, `mean_n_per_m = Some(K_m0)`. `harmonics` is capped at
    /// `len / 2 - 1`.
    pub fn fourier(&self, harmonics: usize) -> FourierSeries {
        let mut f = FourierSeries::fit(&self.kbar_samples, harmonics);
        f.mean_n_per_m = Some(self.reference_mean_n_per_m);
        f
    }

    /// Minimum and maximum of `kbar`.
    pub fn min_max(&self) -> (f64, f64) {
        self.kbar_samples
            .iter()
            .fold((f64::MAX, f64::MIN), |(lo, hi), &v| (lo.min(v), hi.max(v)))
    }
}
