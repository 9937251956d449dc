//! Geometry of a profile-shifted spur gear pair (physics.md §1): working pressure angle and
//! centre distance for zero backlash, tip shortening, radii, active profiles, contact ratio,
//! and the design checks a designer expects (undercut, pointed tip, involute interference,
//! contact ratio below 1). SI units inside (m, rad).
//!
//! Sources: ISO 21771 / Niemann & Winter, Maschinenelemente II, ch. 21 (involute geometry,
//! `inv a = tan a - a`, tip shortening `k m`); Litvin & Fuentes, Gear Geometry (2004), ch. 10.

pub mod backlash;
pub mod tooth_form;
pub mod validity;

use crate::config::Config;
use crate::error::{Error, Result};
use serde::Serialize;

/// Involute function `inv(a) = tan(a) - a`.
pub fn involute(a: f64) -> f64 {
    a.tan() - a
}

/// Inverse of the involute function by Newton's method, for `inv` in `[0, inv(1.4)]`.
pub fn inverse_involute(inv: f64) -> Result<f64> {
    if !(inv.is_finite() && inv >= 0.0) {
        return Err(Error::Numerical(format!(
            "inverse involute of {inv}: no angle in [0, pi/2)"
        )));
    }
    // Start from the series inversion a ~ (3 inv)^(1/3), good for small angles.
    let mut a = (3.0 * inv).cbrt().min(1.3);
    for _ in 0..60 {
        let f = involute(a) - inv;
        let df = a.tan().powi(2); // d/da (tan a - a) = tan^2 a
        if df == 0.0 {
            break;
        }
        let step = f / df;
        a = (a - step).clamp(1e-12, 1.55);
        if step.abs() < 1e-15 {
            return Ok(a);
        }
    }
    if (involute(a) - inv).abs() < 1e-13 {
        Ok(a)
    } else {
        Err(Error::Numerical(format!(
            "inverse involute of {inv} did not converge"
        )))
    }
}

/// One gear of the pair, SI units.
#[derive(Debug, Clone, Serialize)]
pub struct Gear {
    /// Tooth count.
    pub teeth: u32,
    /// Profile shift coefficient.
    pub profile_shift: f64,
    /// Addendum coefficient `ha*`.
    pub addendum_coefficient: f64,
    /// Dedendum coefficient `hf*`.
    pub dedendum_coefficient: f64,
    /// Reference pitch radius `m z / 2`, m.
    pub pitch_radius_m: f64,
    /// Base radius `r_b = m z cos(alpha0) / 2`, m.
    pub base_radius_m: f64,
    /// Tip radius after tip shortening, m.
    pub tip_radius_m: f64,
    /// Root radius `m (z/2 - hf* + x)`, m.
    pub root_radius_m: f64,
    /// Bore (rim inner) radius, m.
    pub bore_radius_m: f64,
    /// Working pitch radius `r_b / cos(alpha_w)`, m.
    pub working_pitch_radius_m: f64,
    /// Half tooth angle on the base circle
    /// `alpha2 = pi/(2z) + inv(alpha0) + 2 x tan(alpha0) / z`, rad.
    pub half_tooth_angle_base_rad: f64,
    /// Roll distance `rho = r_b tan(alpha_r)` at the start of the active profile (lowest
    /// contact point), m.
    pub active_start_roll_m: f64,
    /// Roll distance at the tip (end of the active profile), m.
    pub active_end_roll_m: f64,
    /// Tooth thickness on the tip circle, m.
    pub tip_thickness_m: f64,
    /// Smallest profile shift without undercut by the classic rack criterion
    /// `ha* - z sin^2(alpha0) / 2`.
    pub undercut_limit_shift: f64,
    /// Roll distance of the undercut boundary: the involute is intact above it (0 when the
    /// involute is intact down to the base circle), m.
    pub undercut_roll_m: f64,
}

impl Gear {
    /// Profile pressure angle at roll distance `rho`: `atan(rho / r_b)`, rad.
    pub fn pressure_angle_at_roll(&self, rho_m: f64) -> f64 {
        (rho_m / self.base_radius_m).atan()
    }

    /// Radius at roll distance `rho`: `sqrt(r_b^2 + rho^2)`, m.
    pub fn radius_at_roll(&self, rho_m: f64) -> f64 {
        self.base_radius_m.hypot(rho_m)
    }

    /// Whether the root circle lies below the base circle (then a slab of constant half
    /// thickness `r_b sin(alpha2)` joins the involute to the root).
    pub fn root_below_base(&self) -> bool {
        self.root_radius_m <= self.base_radius_m
    }
}

/// A gear pair at its zero-backlash working centre distance.
#[derive(Debug, Clone, Serialize)]
pub struct GearPair {
    /// Module, m.
    pub module_m: f64,
    /// Standard pressure angle `alpha0`, rad.
    pub pressure_angle_rad: f64,
    /// Face width `L`, m.
    pub face_width_m: f64,
    /// Young's modulus, Pa.
    pub youngs_modulus_pa: f64,
    /// Poisson's ratio.
    pub poisson_ratio: f64,
    /// Working pressure angle `alpha_w`, rad.
    pub working_pressure_angle_rad: f64,
    /// Standard centre distance `m (z1 + z2) / 2`, m.
    pub standard_center_distance_m: f64,
    /// Working centre distance `a_w = a cos(alpha0) / cos(alpha_w)`, m.
    pub center_distance_m: f64,
    /// Tip shortening coefficient `dy = (x1 + x2) - (a_w - a) / m`.
    pub tip_shortening: f64,
    /// Base pitch `pi m cos(alpha0)`, m.
    pub base_pitch_m: f64,
    /// Length of the path of contact `g = eps p_b`, m.
    pub contact_length_m: f64,
    /// Transverse contact ratio `eps`.
    pub contact_ratio: f64,
    /// `a_w sin(alpha_w)`: the distance between the tangent points of the line of action, m.
    pub line_of_action_m: f64,
    /// The driving gear.
    pub driving: Gear,
    /// The driven gear.
    pub driven: Gear,
    /// Normal force on the line of action from the driving torque `T / r_b1`, N.
    pub normal_force_n: f64,
    /// Driven gear speed, rad/s.
    pub driven_speed_rad_s: f64,
}

impl GearPair {
    /// Compute the pair from a (validated) configuration and run the design checks.
    pub fn new(config: &Config) -> Result<GearPair> {
        config.validate()?;
        let gc = &config.gear;
        let m = gc.module_mm * 1e-3;
        let a0 = gc.pressure_angle_deg.to_radians();
        let z1 = gc.driving.teeth as f64;
        let z2 = gc.driven.teeth as f64;
        let (x1, x2) = (gc.driving.profile_shift, gc.driven.profile_shift);
        let inv_w = involute(a0) + 2.0 * a0.tan() * (x1 + x2) / (z1 + z2);
        if inv_w <= 0.0 {
            return Err(Error::Design(format!(
                "profile shifts x1 + x2 = {} are so negative that no working pressure angle exists \
                 (inv(alpha_w) = {inv_w:.3e} <= 0)",
                x1 + x2
            )));
        }
        let aw = inverse_involute(inv_w)?;
        let a_std = m * (z1 + z2) / 2.0;
        let a_w = a_std * a0.cos() / aw.cos();
        let dy = (x1 + x2) - (a_w - a_std) / m;
        let make = |gg: &crate::config::GearConfig, z: f64| -> Gear {
            let x = gg.profile_shift;
            let rp = m * z / 2.0;
            let rb = rp * a0.cos();
            let ra = m * (z / 2.0 + gg.addendum_coefficient + x - dy);
            let rf = m * (z / 2.0 - gg.dedendum_coefficient + x);
            let alpha2 = std::f64::consts::PI / (2.0 * z) + involute(a0) + 2.0 * x * a0.tan() / z;
            let tip_angle = (rb / ra).clamp(-1.0, 1.0).acos();
            let tip_thickness = 2.0 * ra * (alpha2 - involute(tip_angle));
            let limit = gg.addendum_coefficient - z * a0.sin().powi(2) / 2.0;
            Gear {
                teeth: z as u32,
                profile_shift: x,
                addendum_coefficient: gg.addendum_coefficient,
                dedendum_coefficient: gg.dedendum_coefficient,
                pitch_radius_m: rp,
                base_radius_m: rb,
                tip_radius_m: ra,
                root_radius_m: rf,
                bore_radius_m: gg.bore_radius_mm * 1e-3,
                working_pitch_radius_m: rb / aw.cos(),
                half_tooth_angle_base_rad: alpha2,
                active_start_roll_m: 0.0,
                active_end_roll_m: (ra * ra - rb * rb).max(0.0).sqrt(),
                tip_thickness_m: tip_thickness,
                undercut_limit_shift: limit,
                undercut_roll_m: undercut_roll(z, rb, a0, gg.addendum_coefficient, x, m),
            }
        };
        let mut g1 = make(&gc.driving, z1);
        let mut g2 = make(&gc.driven, z2);
        let loa = a_w * aw.sin();
        g1.active_start_roll_m = loa - g2.active_end_roll_m;
        g2.active_start_roll_m = loa - g1.active_end_roll_m;
        let pb = std::f64::consts::PI * m * a0.cos();
        let g_len = g1.active_end_roll_m + g2.active_end_roll_m - loa;
        let eps = g_len / pb;
        let pair = GearPair {
            module_m: m,
            pressure_angle_rad: a0,
            face_width_m: gc.face_width_mm * 1e-3,
            youngs_modulus_pa: config.material.youngs_modulus_gpa * 1e9,
            poisson_ratio: config.material.poisson_ratio,
            working_pressure_angle_rad: aw,
            standard_center_distance_m: a_std,
            center_distance_m: a_w,
            tip_shortening: dy,
            base_pitch_m: pb,
            contact_length_m: g_len,
            contact_ratio: eps,
            line_of_action_m: loa,
            normal_force_n: config.operating.torque_nm / g1.base_radius_m,
            driven_speed_rad_s: config.operating.driven_speed_rpm * std::f64::consts::TAU / 60.0,
            driving: g1,
            driven: g2,
        };
        pair.check_design()?;
        validity::check(&pair)?;
        Ok(pair)
    }

    /// The design checks, each a clear [`Error::Design`].
    fn check_design(&self) -> Result<()> {
        for (name, g) in [("driving", &self.driving), ("driven", &self.driven)] {
            if g.tip_thickness_m <= 0.0 {
                return Err(Error::Design(format!(
                    "{name} gear: pointed tooth (tip thickness {:.3} mm <= 0); reduce the \
                     addendum coefficient or the profile shift",
                    g.tip_thickness_m * 1e3
                )));
            }
            if g.root_radius_m <= g.bore_radius_m {
                return Err(Error::Design(format!(
                    "{name} gear: bore radius {:.3} mm is not below the root radius {:.3} mm",
                    g.bore_radius_m * 1e3,
                    g.root_radius_m * 1e3
                )));
            }
            if g.undercut_roll_m > 0.0 && g.active_start_roll_m < g.undercut_roll_m {
                return Err(Error::Design(format!(
                    "{name} gear: undercut reaches the active profile (profile shift {} below \
                     the limit {:.4}; undercut up to roll distance {:.3} mm, active profile \
                     starts at {:.3} mm)",
                    g.profile_shift,
                    g.undercut_limit_shift,
                    g.undercut_roll_m * 1e3,
                    g.active_start_roll_m * 1e3
                )));
            }
            if g.active_start_roll_m <= 0.0 {
                return Err(Error::Design(format!(
                    "{name} gear: involute interference: the mating tip reaches below the base \
                     circle (start of active profile at roll distance {:.3} mm <= 0)",
                    g.active_start_roll_m * 1e3
                )));
            }
            let rf_limit = self.center_distance_m - other(self, name).tip_radius_m;
            if g.root_radius_m > rf_limit + 1e-12 {
                return Err(Error::Design(format!(
                    "{name} gear: no tip clearance: the mating tip radius reaches the root \
                     circle ({:.3} mm > {:.3} mm)",
                    (self.center_distance_m - g.root_radius_m) * 1e3,
                    other(self, name).tip_radius_m * 1e3
                )));
            }
        }
        if self.contact_ratio < 1.0 {
            return Err(Error::Design(format!(
                "contact ratio {:.4} < 1: the pair cannot transmit motion continuously",
                self.contact_ratio
            )));
        }
        Ok(())
    }

    /// Roll distances of the driving and driven contact points at line-of-action position `s`
    /// (m from the start of contact: the driving gear's lowest active point, the driven tip).
    pub fn rolls_at(&self, s_m: f64) -> (f64, f64) {
        let r1 = self.driving.active_start_roll_m + s_m;
        (r1, self.line_of_action_m - r1)
    }

    /// Line-of-action position of the pitch point, m from the start of contact.
    pub fn pitch_point_position_m(&self) -> f64 {
        self.driving.base_radius_m * self.working_pressure_angle_rad.tan()
            - self.driving.active_start_roll_m
    }

    /// Driving gear speed, rad/s (`omega_2 z2 / z1`).
    pub fn driving_speed_rad_s(&self) -> f64 {
        self.driven_speed_rad_s * self.driven.teeth as f64 / self.driving.teeth as f64
    }

    /// Maximum number of pairs in contact at once (`ceil(eps)`).
    pub fn max_pairs(&self) -> usize {
        self.contact_ratio.ceil() as usize
    }

    /// The report printed by `gearwear geometry` (user units, keys scripts depend on).
    pub fn report(&self) -> GeometryReport {
        let mm = |v: f64| v * 1e3;
        let both = |f: &dyn Fn(&Gear) -> f64| [f(&self.driving), f(&self.driven)];
        GeometryReport {
            contact_ratio: self.contact_ratio,
            working_pressure_angle_deg: self.working_pressure_angle_rad.to_degrees(),
            center_distance_mm: mm(self.center_distance_m),
            standard_center_distance_mm: mm(self.standard_center_distance_m),
            tip_shortening: self.tip_shortening,
            base_pitch_mm: mm(self.base_pitch_m),
            contact_length_mm: mm(self.contact_length_m),
            pitch_radius_mm: both(&|g| mm(g.pitch_radius_m)),
            working_pitch_radius_mm: both(&|g| mm(g.working_pitch_radius_m)),
            base_radius_mm: both(&|g| mm(g.base_radius_m)),
            tip_radius_mm: both(&|g| mm(g.tip_radius_m)),
            root_radius_mm: both(&|g| mm(g.root_radius_m)),
            active_profile_start_mm: both(&|g| mm(g.radius_at_roll(g.active_start_roll_m))),
            active_profile_end_mm: both(&|g| mm(g.radius_at_roll(g.active_end_roll_m))),
            active_profile_start_rad: both(&|g| g.pressure_angle_at_roll(g.active_start_roll_m)),
            active_profile_end_rad: both(&|g| g.pressure_angle_at_roll(g.active_end_roll_m)),
            pitch_point_pressure_angle_rad: self.working_pressure_angle_rad,
            tip_thickness_mm: both(&|g| mm(g.tip_thickness_m)),
            undercut_limit_shift: both(&|g| g.undercut_limit_shift),
            undercut_roll_mm: both(&|g| mm(g.undercut_roll_m)),
            root_below_base_circle: [
                self.driving.root_below_base(),
                self.driven.root_below_base(),
            ],
            normal_force_n: self.normal_force_n,
        }
    }
}

fn other<'a>(p: &'a GearPair, name: &str) -> &'a Gear {
    if name == "driving" {
        &p.driven
    } else {
        &p.driving
    }
}

/// Roll distance up to which a rack cutter undercuts the involute of a gear with `z` teeth and
/// profile shift `x`; 0 when there is no undercut.
///
/// The rack's straight flank reaches `ha* m` below its reference line (the rest of the cutter
/// tooth rounds into the root); relative to the rolling line (tangent to the gear's pitch
/// circle) its end point, the corner, lies at depth `d = (ha* - x) m`. The flank generates the
/// involute down to `rho_lim = r sin(a0) - d / sin(a0)`. When `rho_lim < 0` the corner passes
/// inside the base circle and its trochoid (the path of the corner in the gear frame) cuts
/// into the involute; the involute is intact only above the highest radius where the trochoid
/// lies inside the tooth. Found numerically here. The corner stands in for the cutter's tip
/// rounding, an approximation that is exact for a sharp-cornered rack.
pub fn undercut_roll(z: f64, rb: f64, a0: f64, ha: f64, x: f64, m: f64) -> f64 {
    let rp = m * z / 2.0;
    let depth = (ha - x) * m;
    let rho_lim = rp * a0.sin() - depth / a0.sin();
    if rho_lim >= 0.0 {
        return 0.0;
    }
    // Gear frame, origin at the gear centre, y through the pitch point at phi = 0. The gear
    // turns by phi (anticlockwise), the rack translates by -rp phi. The flank passes through
    // the pitch point at phi = 0 with the rack tooth on the +x side; its corner is at
    // (d tan a0, rp - d). In the gear frame the corner is R(-phi) (d tan a0 - rp phi, rp - d).
    let corner = |phi: f64| -> (f64, f64) {
        let u = depth * a0.tan() - rp * phi;
        let v = rp - depth;
        let (s, c) = phi.sin_cos();
        (u * c + v * s, -u * s + v * c)
    };
    // The gear tooth lies on the -x side of the flank: its centre line at polar angle
    // -(pi/(2z) + 2 x tan(a0) / z), its half angle at radius r
    // psi(r) = pi/(2z) + 2 x tan(a0)/z + inv(a0) - inv(a_r).
    let centre = -(std::f64::consts::PI / (2.0 * z) + 2.0 * x * a0.tan() / z);
    let half_angle = |r: f64| -> f64 {
        let ar = (rb / r).clamp(-1.0, 1.0).acos();
        -centre + involute(a0) - involute(ar)
    };
    // Scan the corner path; a point inside the tooth (|angle - centre| < psi(r)) between the
    // base and the pitch circle is undercut material.
    // |corner| is invariant under the rotation: r(phi)^2 = (d tan a0 - rp phi)^2 + (rp - d)^2,
    // so the corner passes radius r at rp phi = d tan a0 -+ sqrt(r^2 - (rp - d)^2).
    let inside = |r: f64| -> bool {
        let q2 = r * r - (rp - depth).powi(2);
        if q2 < 0.0 {
            return false;
        }
        let q = q2.sqrt();
        [-1.0, 1.0].iter().any(|sg| {
            let phi = (depth * a0.tan() + sg * q) / rp;
            let (px, py) = corner(phi);
            (px.atan2(py) - centre).abs() < half_angle(r)
        })
    };
    // The cut is deepest at the base circle: no cut there means no undercut.
    let r0 = rb * (1.0 + 1e-12);
    if !inside(r0) {
        return 0.0;
    }
    let n = 4000;
    let mut lo = r0;
    let mut hi = rp;
    for k in 1..=n {
        let r = r0 + (rp - r0) * k as f64 / n as f64;
        if inside(r) {
            lo = r;
        } else {
            hi = r;
            break;
        }
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if inside(mid) {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    (lo * lo - rb * rb).max(0.0).sqrt()
}

/// What `gearwear geometry` prints. Radii are `[driving, driven]`.
#[derive(Debug, Clone, Serialize)]
pub struct GeometryReport {
    /// Transverse contact ratio.
    pub contact_ratio: f64,
    /// Working pressure angle, degrees.
    pub working_pressure_angle_deg: f64,
    /// Working centre distance, mm.
    pub center_distance_mm: f64,
    /// Standard centre distance `m (z1 + z2) / 2`, mm.
    pub standard_center_distance_mm: f64,
    /// Tip shortening coefficient.
    pub tip_shortening: f64,
    /// Base pitch, mm.
    pub base_pitch_mm: f64,
    /// Length of the path of contact, mm.
    pub contact_length_mm: f64,
    /// Reference pitch radii, mm.
    pub pitch_radius_mm: [f64; 2],
    /// Working pitch radii, mm.
    pub working_pitch_radius_mm: [f64; 2],
    /// Base radii, mm.
    pub base_radius_mm: [f64; 2],
    /// Tip radii (after tip shortening), mm.
    pub tip_radius_mm: [f64; 2],
    /// Root radii, mm.
    pub root_radius_mm: [f64; 2],
    /// Radius of the start of the active profile, mm.
    pub active_profile_start_mm: [f64; 2],
    /// Radius of the end of the active profile (the tip), mm.
    pub active_profile_end_mm: [f64; 2],
    /// Profile pressure angle at the start of the active profile, rad.
    pub active_profile_start_rad: [f64; 2],
    /// Profile pressure angle at the end of the active profile, rad.
    pub active_profile_end_rad: [f64; 2],
    /// Profile pressure angle at the pitch point (= working pressure angle, both gears), rad.
    pub pitch_point_pressure_angle_rad: f64,
    /// Tooth thickness on the tip circle, mm.
    pub tip_thickness_mm: [f64; 2],
    /// Classic undercut limit of the profile shift `ha* - z sin^2(alpha0) / 2`.
    pub undercut_limit_shift: [f64; 2],
    /// Roll distance up to which the involute is undercut (0: none), mm.
    pub undercut_roll_mm: [f64; 2],
    /// Whether the root circle lies below the base circle.
    pub root_below_base_circle: [bool; 2],
    /// Normal force on the line of action `T / r_b1`, N.
    pub normal_force_n: f64,
}
