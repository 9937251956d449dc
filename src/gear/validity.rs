//! Where the stiffness formulas hold, checked for every design gearwear accepts
//! ([`crate::gear::GearPair::new`] calls [`check`]), with the range in the error.
//!
//! The potential-energy integrals (bending, shear, axial, Hertz) hold for any realisable tooth;
//! the one regression in the model is Sainsot, Velex & Duverger's (2004) fillet-foundation term,
//! fitted to finite-element results of ordinary gear bodies as polynomials in the rim ratio
//! `h_f = r_f / r_bore` and the tooth's half angle on the root circle `theta_f`. Evaluated far
//! outside its data it is nonsense: a bore of 1e-3 mm (`h_f` = 46 000) gave a mean mesh stiffness
//! of 5e-5 N/m, 1 mm gave 1.2e7 N/m, 1000 teeth (`theta_f` = 0.0025) 1.4e8 N/m where ISO 6336-1
//! says 7e8, because its `h_f^2` and `1/theta_f^2` terms take over.
//!
//! - **Rim ratio** `h_f` in [[`RIM_RATIO_RANGE`]] = [1.4, 4]: the span over which the formula has
//!   been compared with finite elements in the material available to us (`h_f` = 1.4, 2, 4:
//!   within 9 % of the FE tooth-plus-body compliance). The bore is the rim's inner boundary,
//!   held rigidly (Sainsot's ring on a rigid shaft): within the range more material between bore
//!   and root (a larger `h_f`) is more compliant, monotonically (tested).
//! - **Root half angle** `theta_f >= ` [`MIN_ROOT_HALF_ANGLE_RAD`] = 0.01 rad: below it the mean
//!   mesh stiffness stops approaching the rack limit and rises again with the tooth count (the
//!   regression's `A / theta_f^2` terms dominate); at the study's tooth form that is about 250
//!   teeth.
//!
//! Over every design accepted (tooth counts 8..1000 that pass the design checks, shifts,
//! addenda, bores in range) the mean mesh stiffness lies within [`ISO_BAND`] of ISO 6336-1's
//! `c_gamma_alpha b` ([`crate::stiffness::iso::iso6336`]), and within the narrower
//! [`ISO_BAND_STANDARD_RACK`] where ISO's formula itself applies; the property tests in
//! `tests/suite/stiffness_validity.rs` assert both.

use crate::error::{fmt_num, Error, Result};
use crate::gear::{Gear, GearPair};

/// Accepted rim ratio `h_f = r_f / r_bore` of Sainsot's fillet-foundation regression.
pub const RIM_RATIO_RANGE: (f64, f64) = (1.4, 4.0);

/// Smallest accepted half angle of a tooth on the root circle, rad.
pub const MIN_ROOT_HALF_ANGLE_RAD: f64 = 0.01;

/// The band, as a ratio to ISO 6336-1's `c_gamma_alpha b`, that the mean mesh stiffness of every
/// accepted design lies in. ISO method B fits solid gears of the standard basic rack; tall,
/// slender teeth (long addenda, deep dedenda, strong negative shifts) come out much softer in the
/// energy method, stubby teeth of contact ratio near 1 stiffer than ISO's `0.75 eps + 0.25`
/// averaging. Measured over 9172 accepted random designs (tooth counts 8..1000, shifts ±1.5,
/// addenda 0.5..2, clearances 0..0.5, rim ratios 1.4..4): 0.189 to 1.545.
///
/// What the band is and is not: it is an envelope of this program's own results (the measured
/// range widened by about 20 % below and 10 % above), not a bound from an independent source —
/// ISO states no accuracy for its formula outside its domain, and no published comparison
/// covers these designs. It is kept as a regression envelope (a change of the model that moves
/// any accepted design out of the measured range fails `tests/suite/stiffness_validity.rs`) and as a
/// magnitude guard against the failure it was set for: the regression evaluated outside its
/// data gave ratios of about 1e-13 and 0.02 (bores of 1e-3 and 1 mm), far outside any band of
/// physical designs. It cannot catch a factor-5 error (the 1000-tooth case, 0.2 of ISO, lies
/// inside it): that one is refused by [`MIN_ROOT_HALF_ANGLE_RAD`]. The model's physics is checked
/// elsewhere against independent sources (the slab closed forms, the symmetry about the pitch
/// point, quadrature convergence and ISO worked out by hand for the study pair, in
/// `tests/suite/stiffness.rs`).
pub const ISO_BAND: (f64, f64) = (0.15, 1.7);

/// The band within ISO 6336-1's own domain (standard basic rack `ha* = 1`, `hf* = 1.25`,
/// `x1 >= x2`, `-0.5 <= x1 + x2 <= 2`): measured 0.309 to 0.992 over 3089 accepted designs (the
/// study's HCR pair, outside that domain: 0.51). Like [`ISO_BAND`], a measured envelope of this
/// program (widened by about 10 % below and 6 % above), not an independent bound.
pub const ISO_BAND_STANDARD_RACK: (f64, f64) = (0.28, 1.05);

/// Check both gears of `pair` against the formulas' ranges; the error names the config key
/// (`gear.driving.bore_radius_mm`, `gear.driven.teeth`), the value and the accepted range.
pub fn check(pair: &GearPair) -> Result<()> {
    for (name, g) in [("driving", &pair.driving), ("driven", &pair.driven)] {
        check_gear(name, g)?;
    }
    Ok(())
}

fn check_gear(name: &str, g: &Gear) -> Result<()> {
    let (lo, hi) = RIM_RATIO_RANGE;
    let rf_mm = g.root_radius_m * 1e3;
    let bore_mm = g.bore_radius_m * 1e3;
    let h = g.root_radius_m / g.bore_radius_m;
    if !(h.is_finite() && (lo..=hi).contains(&h)) {
        return Err(Error::invalid(
            format!("gear.{name}.bore_radius_mm"),
            fmt_num(bore_mm),
            format!(
                "[{:.3}, {:.3}] mm for this gear: the rim ratio r_f / r_bore (root radius r_f = \
                 {rf_mm:.3} mm) must lie in [{lo}, {hi}], the range of Sainsot's \
                 fillet-foundation regression; here it is {}",
                rf_mm / hi,
                rf_mm / lo,
                fmt_num((h * 1e3).round() / 1e3)
            ),
        ));
    }
    let theta = super::tooth_form::root_half_angle(g);
    if !(theta.is_finite() && theta >= MIN_ROOT_HALF_ANGLE_RAD) {
        // theta_f falls about as 1/z: the largest tooth count of this tooth form.
        let z_max = (g.teeth as f64 * theta / MIN_ROOT_HALF_ANGLE_RAD).floor();
        return Err(Error::invalid(
            format!("gear.{name}.teeth"),
            g.teeth,
            format!(
                "at most about {z_max} with this tooth form: the tooth's half angle on the root \
                 circle is {theta:.4} rad, below {MIN_ROOT_HALF_ANGLE_RAD} rad, where Sainsot's \
                 fillet-foundation regression no longer holds"
            ),
        ));
    }
    Ok(())
}
