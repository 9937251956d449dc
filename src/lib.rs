//! # gearwear
//!
//! How surface wear changes the dynamics of a high-contact-ratio (contact ratio > 2) spur gear
//! pair, and where it turns chaotic.
//!
//! ## The pipeline
//!
//! ```text
//! config::Config (TOML; the study's Table 1 by default)
//!   → gear::GearPair            geometry: working pressure angle, radii, contact ratio
//!   → stiffness                 potential-energy mesh stiffness over one mesh period, N/m
//!   → wear                      Archard wear of both profiles over cycles, worn stiffness,
//!                               the wear-severity table
//!   → fourier                   the truncated Fourier series the integrators consume
//!   → dynamics                  the nondimensional problem, RK4 node tables
//!   → backend                   CPU reference path or WGSL/wgpu GPU → EnsembleSolution
//!   → analysis                  Poincaré section, spectrum, Lyapunov exponent, 0-1 test,
//!                               Floquet multipliers, the class of each trajectory
//!   → report                    CSV, JSON, SVG; one trajectory, the study's reproduction
//! ensemble                      sweeps and Monte Carlo samples, shards, checkpoints, merge
//! ```
//!
//! Modules: [`config`], [`gear`], [`stiffness`], [`wear`], [`fourier`], [`dynamics`],
//! [`backend`] (its result is a [`backend::EnsembleSolution`]), [`analysis`], [`report`],
//! [`ensemble`]; [`version`] lists the output format versions.
//!
//! ## Example: the study's pair, heavy load, unworn
//!
//! Geometry, then the mesh stiffness, then one trajectory on the CPU backend (f64), classified:
//!
//! ```
//! use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
//! use gearwear::dynamics::curve::StiffnessCurve;
//! use gearwear::simulation::{simulate, SimulationSpec};
//!
//! let config = gearwear::config::Config::default(); // the study's Table 1
//! let geometry = gearwear::gear::GearPair::new(&config)?.report();
//! assert!((geometry.contact_ratio - 2.233).abs() < 1e-3); // study: 2.23
//! let kbar = gearwear::stiffness::unworn(&config)?; // normalised mesh stiffness, mean 1
//! let spec = SimulationSpec {
//!     params: TrajectoryParams { load: 0.08, ..TrajectoryParams::study_light_load() },
//!     psi_rad: 0.0,
//!     settings: IntegrationSettings { periods: 600, transient: 300, ..Default::default() },
//!     stiffness: StiffnessCurve::from_fourier("unworn", kbar.fourier(10)),
//! };
//! let sim = simulate(&spec, false)?; // RK4, S = 128 steps per mesh period
//! assert_eq!(sim.analysis.classification.label(), "periodic-1"); // study: periodic
//! # Ok::<(), gearwear::Error>(())
//! ```
//!
//! The `gearwear` binary (crate `gearwear-cli`) wraps these calls, one subcommand per stage
//! (`gearwear --help`); the Python package (crate `gearwear-py`) hands them to numpy.
//!
//! ## Cargo features
//! * `gpu` (default): the WGSL/wgpu backend, [`backend::gpu`]. Without it, asking for the GPU
//!   backend is an [`Error::Gpu`] that says it is not compiled in; `auto` is the CPU path.
//! * `plot` (default): SVG plots through plotters ([`plot`]). Without it, writing a plot
//!   is an error that says plotting is not compiled in.

#![warn(missing_docs)]

pub mod analysis;
pub mod backend;
pub mod basins;
pub mod config;
pub mod contact;
pub mod dynamics;
pub mod ensemble;
pub mod error;
pub mod fourier;
pub mod gear;
pub mod io;
pub mod lubrication;
pub mod plot;
pub mod profile;
pub mod report;
pub mod response;
pub mod simulation;
pub mod stiffness;
pub mod study;
pub mod version;
pub mod wear;

pub use error::{Error, Result};
