//! The lubricated contact (physics.md §8): the oil (ASTM D341 viscosity, density, pressure-
//! and temperature-viscosity coefficients, a built-in table of gear oils), the EHL film of a
//! line contact with the inlet thermal reduction, the specific film thickness lambda, mesh
//! friction, the gear loss factor and mesh power loss, Blok's flash temperature and the
//! subsurface stresses, along the path of contact with the LTCA's load sharing.
//!
//! Layer: above [`crate::contact`], below [`crate::wear`]; it uses only the configuration,
//! the geometry and the contact analysis. Without `[lubricant]` nothing here runs and no other
//! result changes.
//!
//! - [`config`]: `[lubricant]` and the lubrication keys of `[material]`, `[gear.<name>]`,
//!   `[wear]`.
//! - [`oil`]: the oil's properties at temperature.
//! - [`film`]: film thickness formulas and lambda.
//! - [`friction`]: mean (Schlenk, ISO/TR 13989-1) and local mixed friction.
//! - [`stress`]: subsurface stresses under a Hertz line contact with friction.
//! - [`path`]: everything along the path of contact ([`analyse`] builds the whole result).

/// The `[lubricant]` types, the built-in oils' data and their checks (configuration data).
pub use crate::config::lubricant as config;
pub mod film;
pub mod friction;
pub mod oil;
pub mod path;
pub mod stress;

pub use crate::config::lubricant::validate_config;
pub use config::BaseOil;
pub use config::{
    commented_toml, gear_extra_toml, material_extra_toml, wear_extra_toml, FrictionLaw,
    LubricantConfig, DEFAULT_ROUGHNESS_RA_UM, STEEL_THERMAL_CONDUCTIVITY_W_PER_M_K,
};
pub use oil::{Oil, BUILT_IN_OILS};

pub use path::{analyse, ohlendorf_loss_factor, Lubrication, Tribology, TribologyPoint};
