//! Resolving a run's inputs: the configuration (and its canonical text for the run id), the
//! wear model of the configured gear pair, a user's stiffness file, and the backend.

use super::wear_states::WearModel;
use crate::backend::select::{select_backend, BackendKind};
use crate::backend::Backend;
use crate::config::Config;
use crate::dynamics::{
    DynamicsConfig, PhaseTable, Precision, StiffnessNodes, StiffnessRepresentation,
};
use crate::error::{Error, Result};
use crate::fourier::FourierSeries;
use crate::stiffness::NormalisedStiffness;
use crate::wear::WearStiffnessTable;
use std::path::Path;

/// The resolved configuration.
pub struct ResolvedConfig {
    /// The whole configuration.
    pub config: Config,
    /// `[dynamics]`.
    pub dynamics: DynamicsConfig,
    /// `[wear] wear_coefficient_m2_per_n`.
    pub wear_coefficient_m2_per_n: f64,
    /// Canonical JSON of the whole configuration (hashed into the run id).
    pub canonical: String,
    /// Wear model of the configured gear pair (when asked for).
    pub model: Option<Box<dyn WearModel>>,
}

/// Load the configuration (`--config`, or the built-in defaults); with `need_gear`, also the
/// wear model of its gear pair (the geometry's design checks run here).
pub fn resolve(path: Option<&Path>, need_gear: bool) -> Result<ResolvedConfig> {
    resolve_config(Config::load(path)?, need_gear)
}

/// [`resolve`] for a configuration already loaded (the Python package's `Config`).
pub fn resolve_config(config: Config, need_gear: bool) -> Result<ResolvedConfig> {
    let canonical = serde_json::to_string(&config)
        .map_err(|e| Error::Numerical(format!("config: cannot serialise: {e}")))?;
    let model: Option<Box<dyn WearModel>> = if need_gear {
        Some(Box::new(GearWear {
            config: config.clone(),
            representation: config.dynamics.stiffness,
            harmonics: config.dynamics.harmonics,
        }))
    } else {
        None
    };
    Ok(ResolvedConfig {
        dynamics: config.dynamics.clone(),
        wear_coefficient_m2_per_n: config.wear.wear_coefficient_m2_per_n,
        canonical,
        model,
        config,
    })
}

/// Levels of the physics fast-path table ([`WearStiffnessTable`]) built for a run: its own
/// interpolation error, measured at build time, is stated in `summary.json`.
pub const TABLE_LEVELS: usize = 33;

/// The configured gear pair worn by Archard's law, through the physics fast path: one
/// [`WearStiffnessTable`] over `[0, max severity]` per run, then each wear state read off it.
#[derive(Debug, Clone)]
pub struct GearWear {
    /// The configuration (gear pair, material, load, wear settings).
    pub config: Config,
    /// Fourier series or the exact curve at the RK4 nodes.
    pub representation: StiffnessRepresentation,
    /// Harmonics of the series.
    pub harmonics: usize,
}

impl GearWear {
    fn nodes(&self, ns: &NormalisedStiffness, steps: u32) -> Result<StiffnessNodes> {
        match self.representation {
            StiffnessRepresentation::Fourier => {
                let f = ns.fourier(self.harmonics);
                StiffnessNodes::from_fn(steps, |y| f.eval(y))
            }
            StiffnessRepresentation::Exact => StiffnessNodes::from_fn(steps, |y| ns.eval_exact(y)),
        }
    }
}

impl WearModel for GearWear {
    fn severity(&self, wear_coefficient_m2_per_n: f64, cycles: f64) -> f64 {
        crate::wear::severity(wear_coefficient_m2_per_n, cycles)
    }

    fn tabulate(&self, severities: &[f64], steps: u32) -> Result<(Vec<PhaseTable>, f64)> {
        let max = severities.iter().copied().fold(0.0, f64::max);
        if max <= 0.0 {
            // Unworn: the exact curve, no table needed.
            let ns = crate::wear::worn_at_severity(&self.config, 0.0)?;
            let n = self.nodes(&ns, steps)?;
            return Ok((vec![n.into(); severities.len()], 0.0));
        }
        let table = WearStiffnessTable::build(&self.config, max, TABLE_LEVELS)?;
        let nodes = severities
            .iter()
            .map(|&s| self.nodes(&table.at(s)?, steps).map(PhaseTable::from))
            .collect::<Result<Vec<_>>>()?;
        Ok((nodes, table.max_error()))
    }

    fn describe(&self) -> String {
        format!(
            "configured gear pair, Archard wear via the severity table ({TABLE_LEVELS} levels), \
             {}",
            match self.representation {
                StiffnessRepresentation::Fourier =>
                    format!("{}-harmonic Fourier series", self.harmonics),
                StiffnessRepresentation::Exact => "exact curve".to_string(),
            }
        )
    }
}

/// The configured gear pair worn by Archard's law, seen by the pair-wise contact model: each
/// wear state's per-pair stiffness and deviation ([`crate::contact::PairPhase`]: wear and the
/// configured modifications as geometry), computed exactly at every distinct severity.
///
/// The wear states lie on one wear history: the profiles are advanced through the sorted
/// severities with at most `max severity / [wear] steps` per update (the path `gearwear wear`
/// takes), and each state's pair data is built from its profiles (in parallel).
#[derive(Debug, Clone)]
pub struct PairwiseWear {
    /// The configuration (gear pair, material, load, wear settings, modifications).
    pub config: Config,
    /// Each trajectory carries its own tip relief (the ensemble varies `tip_relief_um`): the
    /// tables then hold the profiles without the configured tip relief amounts, and the
    /// separation per um of relief (from the configured start diameters and shape).
    pub relief_per_trajectory: bool,
    /// The per-pair model the tables are for (its channels of the per-pair curve).
    pub model: crate::dynamics::ModelKind,
}

impl WearModel for PairwiseWear {
    fn severity(&self, wear_coefficient_m2_per_n: f64, cycles: f64) -> f64 {
        crate::wear::severity(wear_coefficient_m2_per_n, cycles)
    }

    fn tabulate(&self, severities: &[f64], steps: u32) -> Result<(Vec<PhaseTable>, f64)> {
        use rayon::prelude::*;
        let m = self.config.stiffness.samples_per_period;
        let states = crate::wear::depth::profiles_along(&self.config, severities)?;
        let mut base = self.config.clone();
        let relief = crate::contact::UnitTipRelief::build(&self.config)?;
        if self.relief_per_trajectory {
            if relief.is_none() {
                return Err(Error::invalid(
                    "tip_relief_um",
                    "varied",
                    "gear.driving.modification.tip_relief_start_diameter_mm and \
                     gear.driven.modification.tip_relief_start_diameter_mm in the configuration \
                     (where the relief starts)",
                ));
            }
            base.gear.driving.modification.tip_relief_um = 0.0;
            base.gear.driven.modification.tip_relief_um = 0.0;
        }
        let tables = states
            .par_iter()
            .map(|w| {
                let phase =
                    crate::contact::PairPhase::build(&base, w.as_ref().map(|w| [&w[0], &w[1]]), m)?;
                crate::dynamics::curve::StiffnessCurve::pairwise("", phase, relief.clone())?
                    .with_model(self.model)?
                    .table(steps)
            })
            .collect::<Result<Vec<_>>>()?;
        Ok((tables, 0.0))
    }

    fn describe(&self) -> String {
        "configured gear pair, pair-wise contact model: Archard wear and the configured relief as \
         profile deviations, each wear state exact"
            .to_string()
    }
}

/// Read a Fourier stiffness file (JSON: the `fourier` object of `gearwear stiffness --json`);
/// every error names the file.
pub fn read_stiffness_file(path: &Path) -> Result<FourierSeries> {
    FourierSeries::read(path).map_err(|e| match e {
        e @ (Error::Parse { .. } | Error::Io { .. }) => e,
        other => Error::Parse {
            path: path.to_path_buf(),
            message: other.to_string(),
        },
    })
}

/// The backend `kind` (`cpu`, `gpu`, `auto`) names (through
/// [`crate::backend::select::select_backend`]), its family for the run id (`cpu` or `gpu`,
/// from [`Backend::name`]), and a warning when `auto` fell back to the CPU.
#[allow(clippy::type_complexity)]
pub fn select(
    kind: &str,
    adapter: Option<&str>,
    precision: Precision,
) -> Result<(Box<dyn Backend + Send + Sync>, String, Option<String>)> {
    let kind: BackendKind = kind.parse()?;
    let (backend, warning) = select_backend(kind, adapter, precision)?;
    let family = backend_family(backend.as_ref());
    Ok((backend, family, warning))
}

/// `gpu` for a backend whose name starts with `gpu` (`gpu: <adapter>`), else `cpu`.
pub fn backend_family(b: &dyn Backend) -> String {
    if b.name().starts_with("gpu") {
        "gpu".into()
    } else {
        "cpu".into()
    }
}

/// The identity of a GPU backend's adapter for the checkpoint: its name, wgpu backend and
/// driver (`llvmpipe (LLVM 15.0.6, 256 bits) [vulkan] llvmpipe Mesa 22.3.6`). The backend's own
/// name carries the adapter's name and wgpu backend; the driver comes from the adapter list.
pub fn adapter_identity(b: &dyn Backend) -> String {
    let name = b.name();
    let label = name.strip_prefix("gpu: ").unwrap_or(&name).to_string();
    #[cfg(feature = "gpu")]
    let driver = crate::backend::gpu::list_adapters()
        .into_iter()
        .find(|a| a.label() == label)
        .map(|a| a.driver)
        .unwrap_or_default();
    #[cfg(not(feature = "gpu"))]
    let driver = String::new();
    if driver.is_empty() {
        label
    } else {
        format!("{label} driver {driver}")
    }
}
