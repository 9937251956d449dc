//! The studies: `reproduce` (the study's pipeline end to end, its tables and figures, and where
//! our physics disagrees with it) and its sections beyond the study (the pair-wise and
//! multi-DOF models, the wear–dynamics loop, the lubricated contact). They compose the physics
//! below them and write through [`crate::report`] and [`crate::io`]; nothing below imports them.

pub mod beyond;
pub mod bifurcation;
pub mod contact_summary;
pub mod duty_cycle_study;
pub mod dynamic_wear_study;
pub mod lubricated_study;
pub mod mdof_study;
pub mod nondim_command;
pub mod pairwise_study;
pub mod reproduce;
pub mod stiffness_summary;
pub mod wear_command;

/// The study's two loads (light, heavy): the dimensionless mean load `F_m` of its cases.
pub const STUDY_LOADS: [f64; 2] = [0.04, 0.08];
