//! Stiffness and forcing tabulated at the RK4 half-step nodes of one mesh period.
//!
//! With `S` fixed steps per mesh period, RK4 evaluates the right-hand side at the mesh phases
//! `Y = j / (2S)` for integer `j`: step `n` uses nodes `2n`, `2n + 1`, `2n + 2` (mod `2S`). The
//! phase is the integer step index, so time never accumulates in floating point and the
//! stroboscopic Poincaré section (every `S` steps) is exact.

use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

pub use crate::config::dynamics::STEPS_PER_PERIOD_RANGE;

/// Normalised mesh stiffness `kbar = k / K_m` of one wear state, at the `2S` half-step nodes
/// of one mesh period (node `j` at mesh phase `Y = j / (2S)`, `Y = 0` at the entry of a pair).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StiffnessNodes {
    /// `S`, steps per mesh period.
    pub steps_per_period: u32,
    /// `kbar` at the `2S` nodes.
    pub kbar: Vec<f64>,
}

impl StiffnessNodes {
    /// Tabulate a periodic normalised stiffness `kbar(Y)`, `Y` in `[0, 1)`.
    pub fn from_fn(steps_per_period: u32, kbar: impl Fn(f64) -> f64) -> Result<Self> {
        check_steps(steps_per_period)?;
        let n = 2 * steps_per_period as usize;
        let values: Vec<f64> = (0..n).map(|j| kbar(j as f64 / n as f64)).collect();
        if let Some(bad) = values.iter().find(|v| !v.is_finite() || **v <= 0.0) {
            return Err(Error::invalid(
                "stiffness",
                bad,
                "finite and > 0 at every node",
            ));
        }
        Ok(StiffnessNodes {
            steps_per_period,
            kbar: values,
        })
    }

    /// Constant stiffness `kbar = value` (for tests and linear reference cases).
    pub fn constant(steps_per_period: u32, value: f64) -> Result<Self> {
        Self::from_fn(steps_per_period, |_| value)
    }

    /// Mean of the node values (the constant term of the tabulated curve).
    pub fn mean(&self) -> f64 {
        self.kbar.iter().sum::<f64>() / self.kbar.len() as f64
    }
}

/// `cos(2 pi j / (2S) + psi)` at the `2S` nodes: the phase of the internal excitation, which
/// runs at the mesh frequency, so it is tabulated exactly like the stiffness.
pub fn forcing_nodes(steps_per_period: u32, psi_rad: f64) -> Vec<f64> {
    let n = 2 * steps_per_period as usize;
    (0..n)
        .map(|j| (std::f64::consts::TAU * j as f64 / n as f64 + psi_rad).cos())
        .collect()
}

/// Validate a steps-per-period value.
pub fn check_steps(steps_per_period: u32) -> Result<()> {
    let (lo, hi) = STEPS_PER_PERIOD_RANGE;
    if steps_per_period < lo || steps_per_period > hi {
        return Err(Error::invalid(
            "steps_per_period",
            steps_per_period,
            format!("integer in [{lo}, {hi}]"),
        ));
    }
    Ok(())
}
