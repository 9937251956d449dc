//! The check of every lubrication key of a configuration: apart from `config.rs` (the types)
//! because it resolves the oil (`oil.rs`, which reads those types), so that neither of the two
//! needs the other both ways.

use super::config::{validate_material, validate_wear_law, FrictionLaw, MAX_OIL_TEMPERATURE_C};
use super::oil::Oil;
use crate::config::{Config, WearLawName};
use crate::error::{check_range, Error, Result};

/// Check the lubrication keys of the whole configuration (called by
/// [`crate::config::Config::validate`]): ranges always; the oil, a positive roughness and the
/// temperature range when `[lubricant]` is there; `[lubricant]` when `[wear] law = "lambda"`.
pub fn validate_config(c: &Config) -> Result<()> {
    for (name, gc) in [("driving", &c.gear.driving), ("driven", &c.gear.driven)] {
        for (key, v) in [
            ("roughness_ra_um", gc.roughness_ra_um),
            ("roughness_rq_um", gc.roughness_rq_um),
        ] {
            if let Some(v) = v {
                let field = format!("gear.{name}.{key}");
                check_range(&field, v, 0.0, 10.0)?;
                if v == 0.0 && (c.lubricant.is_some() || c.wear.law == WearLawName::Lambda) {
                    return Err(Error::invalid(
                        field,
                        v,
                        "(0, 10] um with [lubricant] (lambda = h_min / roughness)",
                    ));
                }
            }
        }
    }
    validate_material(&c.material)?;
    validate_wear_law(&c.wear, c.lubricant.is_some())?;
    if let Some(l) = &c.lubricant {
        let oil = Oil::from_config(l)?;
        check_range(
            "lubricant.oil_temperature_c",
            l.oil_temperature_c,
            oil.pour_point_c,
            MAX_OIL_TEMPERATURE_C,
        )
        .map_err(|_| {
            Error::invalid(
                "lubricant.oil_temperature_c",
                l.oil_temperature_c,
                format!(
                    "[{} (the pour point), {MAX_OIL_TEMPERATURE_C}] degC",
                    oil.pour_point_c
                ),
            )
        })?;
        let opt = |k: &str, v: Option<f64>, lo: f64, hi: f64| -> Result<()> {
            if let Some(v) = v {
                check_range(&format!("lubricant.{k}"), v, lo, hi)?;
            }
            Ok(())
        };
        opt("bulk_temperature_c", l.bulk_temperature_c, -60.0, 400.0)?;
        opt(
            "scuffing_temperature_c",
            l.scuffing_temperature_c,
            0.0,
            1000.0,
        )?;
        opt("lubricant_factor", l.lubricant_factor, 0.1, 5.0)?;
        opt("friction_coefficient", l.friction_coefficient, 0.0, 1.0)?;
        opt("boundary_friction", l.boundary_friction, 0.0, 1.0)?;
        opt("full_film_friction", l.full_film_friction, 0.0, 1.0)?;
        if l.friction == FrictionLaw::Constant && l.friction_coefficient.is_none() {
            return Err(Error::invalid(
                "lubricant.friction_coefficient",
                "missing",
                "a coefficient in [0, 1] (required with friction = \"constant\")",
            ));
        }
    }
    Ok(())
}
