//! Reports people can look at: SVG plots and PNG rasters, trajectory and response outputs, and
//! the studies (reproduce and its sections); their files are written through [`crate::io`].

pub mod basins_out;
pub mod classify_points;
pub mod config_toml;
pub mod contact_out;
pub mod duty_dynamic_out;
pub mod dynamic_wear_out;
pub mod response_out;
pub mod runup_ensemble;
pub mod runup_inputs;
pub mod runup_out;
pub mod stiffness_out;
pub mod trajectory;
pub mod wear_out;
