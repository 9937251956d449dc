//! The Hertz line contact of one tooth pair at a point of the path: load, half width, mean
//! pressure and sliding (physics.md §4). The wear law (`crate::wear`) and the loaded tooth
//! contact (`super::ltca`) both read it.

use crate::gear::GearPair;
use serde::Serialize;

/// Contact conditions of a pair at line-of-action position `s` carrying the fraction `share`
/// of the normal force (Hertz line contact of two cylinders of the involute curvature radii).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct ContactPoint {
    /// Load on the pair, N.
    pub load_n: f64,
    /// Hertz half width `a = sqrt(8 w R (1 - nu^2) / (pi E))`, m (`w = F / L`,
    /// `1/R = 1/rho1 + 1/rho2`).
    pub half_width_m: f64,
    /// Mean contact pressure `p = w / (2a)`, Pa.
    pub mean_pressure_pa: f64,
    /// Sliding speed `|u1 - u2|`, m/s.
    pub sliding_speed_m_s: f64,
    /// Sliding distance of a driving-gear point per pass `2 a |u1 - u2| / u1`, m.
    pub driving_sliding_m: f64,
    /// Sliding distance of a driven-gear point per pass `2 a |u1 - u2| / u2`, m.
    pub driven_sliding_m: f64,
}

/// The Hertz contact and sliding at `s` with load share `share` (physics.md §4). The wear per
/// pass `k_w p s_i` equals [`crate::wear::per_pass_depth`] times `k_w`: the half width cancels.
pub fn contact_point(pair: &GearPair, s_m: f64, share: f64) -> ContactPoint {
    let load = share * pair.normal_force_n;
    let w = load / pair.face_width_m;
    let (rho1, rho2) = pair.rolls_at(s_m);
    let r_eff = rho1 * rho2 / (rho1 + rho2);
    let (e, nu) = (pair.youngs_modulus_pa, pair.poisson_ratio);
    let a = (8.0 * w * r_eff * (1.0 - nu * nu) / (std::f64::consts::PI * e)).sqrt();
    let omega2 = pair.driven_speed_rad_s;
    let omega1 = pair.driving_speed_rad_s();
    let sliding = (omega1 + omega2) * (s_m - pair.pitch_point_position_m()).abs();
    ContactPoint {
        load_n: load,
        half_width_m: a,
        mean_pressure_pa: if a > 0.0 { w / (2.0 * a) } else { 0.0 },
        sliding_speed_m_s: sliding,
        driving_sliding_m: 2.0 * a * sliding / (omega1 * rho1),
        driven_sliding_m: 2.0 * a * sliding / (omega2 * rho2),
    }
}
