//! The tooth form on the root circle: where the involute meets it and the angle the tooth
//! subtends there (Sainsot et al., *J. Mech. Des.* 126 (2004) 748; physics.md §2). The
//! potential-energy stiffness (`crate::stiffness::tooth`) integrates up to these limits and the
//! validity check ([`super::validity`]) reads the root thickness from them.

use super::Gear;

/// Upper limit `alpha` of the involute integrals: `alpha2` when the root circle lies below the
/// base circle, else `alpha5 = alpha2 - sqrt((r_f / r_b)^2 - 1)`, where the involute meets the
/// root circle (the involute radius at roll `t` is `r_b sqrt(1 + t^2)`).
pub fn involute_upper_limit(g: &Gear) -> f64 {
    if g.root_below_base() {
        g.half_tooth_angle_base_rad
    } else {
        let q = g.root_radius_m / g.base_radius_m;
        g.half_tooth_angle_base_rad - (q * q - 1.0).sqrt()
    }
}

/// Half angle `theta_f` subtended by the tooth on the root circle (Sainsot's `S_f = 2 r_f
/// theta_f`): `alpha3 = asin(r_b sin(alpha2) / r_f)` for a slab, else the polar angle of the
/// involute where it meets the root circle.
pub fn root_half_angle(g: &Gear) -> f64 {
    let rb = g.base_radius_m;
    let a2 = g.half_tooth_angle_base_rad;
    if g.root_below_base() {
        (rb * a2.sin() / g.root_radius_m).clamp(-1.0, 1.0).asin()
    } else {
        let a5 = involute_upper_limit(g);
        let t = a2 - a5;
        let x = rb * (a5.sin() + t * a5.cos());
        let y = rb * (a5.cos() - t * a5.sin());
        x.atan2(y)
    }
}
