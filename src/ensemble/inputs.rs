//! Resolving a run's inputs: the configuration (and its canonical text for the run id), the
//! wear model of the configured gear pair, a user's stiffness file, and the backend.

use super::wear_states::WearModel;
use crate::backend::cpu::CpuBackend;
use crate::backend::Backend;
use crate::dynamics::{DynamicsConfig, Precision};
use crate::error::{Error, Result};
use crate::fourier::FourierSeries;
use std::path::Path;

/// The resolved configuration.
pub struct ResolvedConfig {
    /// `[dynamics]`.
    pub dynamics: DynamicsConfig,
    /// `[wear] wear_coefficient_m2_per_n`.
    pub wear_coefficient_m2_per_n: f64,
    /// Canonical JSON of the whole configuration (hashed into the run id).
    pub canonical: String,
    /// Wear model of the configured gear pair (when asked for).
    pub model: Option<Box<dyn WearModel>>,
}

/// Load the configuration (`--config`, or the built-in defaults).
pub fn resolve(path: Option<&Path>, need_gear: bool) -> Result<ResolvedConfig> {
    if let Some(p) = path {
        return Err(Error::invalid(
            "--config",
            p.display(),
            "no file yet: this build has no gear configuration (physics core not merged)",
        ));
    }
    if need_gear {
        return Err(Error::invalid(
            "--stiffness",
            "(missing)",
            "a Fourier file: this build has no gear wear model (physics core not merged)",
        ));
    }
    let dynamics = DynamicsConfig::default();
    let canonical =
        serde_json::to_string(&dynamics).map_err(|e| Error::Numerical(format!("config: {e}")))?;
    Ok(ResolvedConfig {
        dynamics,
        wear_coefficient_m2_per_n: 0.0,
        canonical,
        model: None,
    })
}

/// Read a Fourier stiffness file (JSON: the `fourier` object of `gearwear stiffness --json`).
pub fn read_stiffness_file(path: &Path) -> Result<FourierSeries> {
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    let s: FourierSeries = serde_json::from_str(&text).map_err(|e| Error::Parse {
        path: path.to_path_buf(),
        message: e.to_string(),
    })?;
    let bad = |m: String| Error::Parse {
        path: path.to_path_buf(),
        message: m,
    };
    if s.harmonics > 4096 {
        return Err(bad(format!(
            "harmonics = {} (allowed: <= 4096)",
            s.harmonics
        )));
    }
    if s.cos.len() != s.harmonics || s.sin.len() != s.harmonics {
        return Err(bad(format!(
            "harmonics = {} but cos has {} and sin has {} coefficients",
            s.harmonics,
            s.cos.len(),
            s.sin.len()
        )));
    }
    if !(s.a0.is_finite() && s.a0 > 0.0) {
        return Err(bad(format!("a0 = {} (allowed: finite and > 0)", s.a0)));
    }
    if let Some(v) = s.cos.iter().chain(&s.sin).find(|v| !v.is_finite()) {
        return Err(bad(format!("coefficient {v} is not finite")));
    }
    Ok(s)
}

/// The backend `kind` (`cpu`, `gpu`, `auto`) names, its family for the run id, and a warning
/// when `auto` fell back to the CPU.
#[allow(clippy::type_complexity)]
pub fn select(
    kind: &str,
    adapter: Option<&str>,
    _precision: Precision,
) -> Result<(Box<dyn Backend + Send + Sync>, String, Option<String>)> {
    match kind {
        "cpu" => Ok((Box::new(CpuBackend::new()), "cpu".into(), None)),
        "auto" => Ok((
            Box::new(CpuBackend::new()),
            "cpu".into(),
            Some(format!(
                "no GPU backend in this build{}; running on the CPU",
                adapter
                    .map(|a| format!(" (adapter `{a}` ignored)"))
                    .unwrap_or_default()
            )),
        )),
        other => Err(Error::Gpu(format!(
            "--backend {other}: no GPU backend in this build; use --backend cpu"
        ))),
    }
}
