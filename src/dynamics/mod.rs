//! The nondimensional gear dynamics: parameters, stiffness node tables, the problem type, the
//! scalar RK4 reference step and the physical-to-nondimensional conversion.

pub mod arith;
pub mod config;
pub mod curve;
pub mod lumped;
pub mod model;
pub mod nodes;
pub mod nondim;
pub mod params;
pub mod phase;
pub mod problem;
pub mod rk4;

pub use config::{DynamicsConfig, StiffnessRepresentation};
pub use model::{Model, ModelKind};
pub use nodes::{forcing_nodes, StiffnessNodes};
pub use params::TrajectoryParams;
pub use phase::PhaseTable;
pub use problem::{recording_settings, EnsembleProblem, IntegrationSettings, Precision};
