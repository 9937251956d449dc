//! Loaded tooth contact analysis (LTCA) and the per-pair phase data of the pair-wise dynamic
//! model (physics.md §9).
//!
//! - [`mod@solve`]: the exact piecewise-linear solution of one mesh position,
//!   `sum_j k_j max(0, delta - e_j) = F`.
//! - [`ltca`]: the quasi-static analysis over one mesh period (`gearwear contact`): loaded and
//!   kinematic transmission error, load sharing, effective stiffness, Hertz pressure, harmonics.
//! - [`phase`]: [`PairPhase`], each pair's stiffness and separation over the mesh period,
//!   nondimensional, for the dynamics.

pub mod ltca;
pub mod phase;
pub mod point;
pub mod solve;

pub use ltca::{harmonics, ContactAnalysis, MeshContact, PressurePoint, HARMONICS};
pub use phase::{PairPhase, UnitTipRelief, FRICTION_SIGN_BAND};
pub use solve::{solve, Solution};
