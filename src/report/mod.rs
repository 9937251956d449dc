//! Reports people can look at: SVG plots and PNG rasters, trajectory and response outputs, and
//! the studies (reproduce and its sections); their files are written through [`crate::io`].

pub mod classify_points;
pub mod duty_dynamic_out;
pub mod plot;
#[cfg(feature = "plot")]
pub mod raster;
pub mod response_out;
pub mod runup_ensemble;
pub mod runup_inputs;
pub mod runup_out;
pub mod simulate_inputs;
pub mod trajectory;
