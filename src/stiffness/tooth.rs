//! Potential-energy compliance of one tooth under a load on its involute (physics.md §2).
//!
//! The tooth is a cantilever on the base circle (plus, when the root circle lies below the base
//! circle, a slab of constant half thickness `r_b sin(alpha2)` from the root to the base
//! circle) on an elastic foundation (Sainsot, Velex & Duverger 2004). Bending, shear and axial
//! compliances are written in terms of the half thickness `h(alpha)`, so a worn profile (wear
//! depth at each radius) reduces `h` in the integrals. Sources: Yang & Lin (1987); Tian (2004);
//! Chaari, Fakhfakh & Haddar (2009); Liang, Zuo & Pandey (2014).
//!
//! Coordinates: the tooth centre line is the `y` axis; the involute point with parameter
//! `alpha` (the angle of its base-circle tangent point from the centre line, running from
//! `alpha2` at the base circle down to `-alpha1` at the contact point) is
//! `x = h(alpha) = r_b [sin a + (alpha2 - a) cos a]`, `y = r_b [cos a - (alpha2 - a) sin a]`,
//! so `dy = r_b (alpha2 - a) cos a da` and its roll distance is `rho = r_b (alpha2 - a)`.

use super::quadrature::integrate;
pub use crate::gear::tooth_form::{involute_upper_limit, root_half_angle};
use crate::gear::{Gear, GearPair};
use serde::Serialize;

/// Wear depth along one gear's profile, as a function of the roll distance
/// `rho = r_b tan(alpha_r)` (a one-to-one measure of radius on the involute).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ToothWear {
    /// Roll distances of the nodes, ascending, m.
    pub roll_m: Vec<f64>,
    /// Wear depth (normal to the profile) at the nodes, m.
    pub depth_m: Vec<f64>,
    /// Roll distance of the start of the active profile: below it the profile never touches
    /// the mating gear and is not worn, m.
    pub start_roll_m: f64,
    /// Roll distances where the depth has a kink or a step (start of the active profile, pitch
    /// point); the quadrature splits its panels there.
    pub breaks_roll_m: Vec<f64>,
}

impl ToothWear {
    /// Wear depth at roll distance `rho`: 0 below the active profile, linear between nodes,
    /// the end value beyond the last node (up to the tip).
    pub fn depth_at(&self, rho_m: f64) -> f64 {
        let n = self.roll_m.len();
        if n == 0 || rho_m < self.start_roll_m {
            return 0.0;
        }
        if rho_m <= self.roll_m[0] {
            return self.depth_m[0];
        }
        if rho_m >= self.roll_m[n - 1] {
            return self.depth_m[n - 1];
        }
        // The nodes are nearly uniform in roll (the stiffness grid plus a few extra points):
        // guess the interval from the uniform spacing and walk to it.
        let (r_first, r_last) = (self.roll_m[0], self.roll_m[n - 1]);
        let guess = ((rho_m - r_first) / (r_last - r_first) * (n - 1) as f64) as usize;
        let mut j = guess.clamp(1, n - 1);
        while j > 1 && self.roll_m[j - 1] > rho_m {
            j -= 1;
        }
        while j < n - 1 && self.roll_m[j] <= rho_m {
            j += 1;
        }
        let (r0, r1) = (self.roll_m[j - 1], self.roll_m[j]);
        let t = if r1 > r0 {
            (rho_m - r0) / (r1 - r0)
        } else {
            0.0
        };
        self.depth_m[j - 1] + t * (self.depth_m[j] - self.depth_m[j - 1])
    }

    /// Largest depth, m.
    pub fn max_depth_m(&self) -> f64 {
        self.depth_m.iter().copied().fold(0.0, f64::max)
    }
}

/// Compliances (1/stiffness, m/N) of one tooth for a unit load at one contact point.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Default)]
pub struct ToothCompliance {
    /// Bending (involute part plus slab), m/N.
    pub bending: f64,
    /// Shear, m/N.
    pub shear: f64,
    /// Axial compression, m/N.
    pub axial: f64,
    /// Fillet-foundation (Sainsot 2004), m/N.
    pub fillet: f64,
}

impl ToothCompliance {
    /// Sum of the four, m/N.
    pub fn total(&self) -> f64 {
        self.bending + self.shear + self.axial + self.fillet
    }
}

/// The slab between root and base circle (root below base): its compliances in closed form.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct SlabCompliance {
    /// Bending, m/N.
    pub bending: f64,
    /// Shear, m/N.
    pub shear: f64,
    /// Axial, m/N.
    pub axial: f64,
}

/// Sainsot's coefficients `[A, B, C, D, E, F]` for `L*`, `M*`, `P*`, `Q*` (physics.md §2;
/// Sainsot, Velex & Duverger 2004, Table 1).
pub const SAINSOT: [[f64; 6]; 4] = [
    [-5.574e-5, -1.9986e-3, -2.3015e-4, 4.7702e-3, 0.0271, 6.8045],
    [60.111e-5, 28.100e-3, -83.431e-4, -9.9256e-3, 0.1624, 0.9086],
    [-50.952e-5, 185.50e-3, 0.0538e-4, 53.300e-3, 0.2895, 0.9236],
    [
        -6.2042e-5, 9.0889e-3, -4.0964e-4, 7.8297e-3, -0.1472, 0.6904,
    ],
];

/// Sainsot's polynomial `X* = A/theta^2 + B h^2 + C h/theta + D/theta + E h + F`.
pub fn sainsot_coefficient(c: &[f64; 6], theta_f: f64, h_f: f64) -> f64 {
    c[0] / (theta_f * theta_f)
        + c[1] * h_f * h_f
        + c[2] * h_f / theta_f
        + c[3] / theta_f
        + c[4] * h_f
        + c[5]
}

/// Material and width constants the integrals need.
#[derive(Debug, Clone, Copy)]
pub struct Elastic {
    /// Young's modulus, Pa.
    pub e_pa: f64,
    /// Poisson's ratio.
    pub nu: f64,
    /// Face width, m.
    pub width_m: f64,
}

impl Elastic {
    /// From the pair.
    pub fn of(pair: &GearPair) -> Self {
        Elastic {
            e_pa: pair.youngs_modulus_pa,
            nu: pair.poisson_ratio,
            width_m: pair.face_width_m,
        }
    }
}

/// Hertzian contact stiffness (linear, Yang & Lin 1987): `k_h = pi E L / (4 (1 - nu^2))`, N/m.
pub fn hertz_stiffness(el: Elastic) -> f64 {
    std::f64::consts::PI * el.e_pa * el.width_m / (4.0 * (1.0 - el.nu * el.nu))
}

/// Closed-form compliances of the slab between root and base circle for a load at angle
/// `alpha1` whose moment arm about a section at height `y` is `(y_c - y) cos(a1) - h_c sin(a1)`.
/// Bending: `[u_lo^3 - u_hi^3] / (2 E L h_s^3 cos a1)`, shear
/// `1.2 (1 + nu) cos^2 a1 (y_hi - y_lo) / (E L h_s)`, axial `sin^2 a1 (y_hi - y_lo) / (2 E L h_s)`,
/// with `h_s = r_b sin(alpha2)`, `y_hi = r_b cos(alpha2)`, `y_lo = r_f cos(alpha3)`. For the
/// unworn tooth this is physics.md's `1/k_b1`, `1/k_s1`, `1/k_a1`.
pub fn slab_compliance(g: &Gear, el: Elastic, alpha1: f64, y_c: f64, h_c: f64) -> SlabCompliance {
    if !g.root_below_base() {
        return SlabCompliance::default();
    }
    let rb = g.base_radius_m;
    let a2 = g.half_tooth_angle_base_rad;
    let a3 = root_half_angle(g);
    let hs = rb * a2.sin();
    let y_hi = rb * a2.cos();
    let y_lo = g.root_radius_m * a3.cos();
    let (s1, c1) = alpha1.sin_cos();
    let u = |y: f64| (y_c - y) * c1 - h_c * s1;
    let (e, l, nu) = (el.e_pa, el.width_m, el.nu);
    SlabCompliance {
        bending: (u(y_lo).powi(3) - u(y_hi).powi(3)) / (2.0 * e * l * hs.powi(3) * c1),
        shear: 1.2 * (1.0 + nu) * c1 * c1 * (y_hi - y_lo) / (e * l * hs),
        axial: s1 * s1 * (y_hi - y_lo) / (2.0 * e * l * hs),
    }
}

/// The same slab compliances by direct Gauss-Legendre integration over `y` (for tests).
pub fn slab_compliance_direct(
    g: &Gear,
    el: Elastic,
    alpha1: f64,
    y_c: f64,
    h_c: f64,
    panels: usize,
) -> SlabCompliance {
    if !g.root_below_base() {
        return SlabCompliance::default();
    }
    let rb = g.base_radius_m;
    let a2 = g.half_tooth_angle_base_rad;
    let a3 = root_half_angle(g);
    let hs = rb * a2.sin();
    let (s1, c1) = alpha1.sin_cos();
    let (e, l, nu) = (el.e_pa, el.width_m, el.nu);
    let inertia = 2.0 * hs.powi(3) * l / 3.0;
    let area = 2.0 * hs * l;
    let shear_modulus = e / (2.0 * (1.0 + nu));
    let r = integrate(
        g.root_radius_m * a3.cos(),
        rb * a2.cos(),
        &[],
        panels,
        |y| {
            let m = (y_c - y) * c1 - h_c * s1;
            [
                m * m / (e * inertia),
                1.2 * c1 * c1 / (shear_modulus * area),
                s1 * s1 / (e * area),
            ]
        },
    );
    SlabCompliance {
        bending: r[0],
        shear: r[1],
        axial: r[2],
    }
}

/// Compliances of gear `g`'s tooth loaded at roll distance `rho_c` (m) of its involute, with an
/// optional worn profile. A normal wear depth `w` reduces the half thickness measured
/// perpendicular to the centre line by `w / cos(alpha)` (the profile normal makes the angle
/// `alpha` with that direction).
pub fn tooth_compliance(
    g: &Gear,
    el: Elastic,
    rho_c: f64,
    wear: Option<&ToothWear>,
    panels: usize,
) -> ToothCompliance {
    let rb = g.base_radius_m;
    let a2 = g.half_tooth_angle_base_rad;
    let alpha1 = rho_c / rb - a2;
    let (s1, c1) = alpha1.sin_cos();
    let (e, l, nu) = (el.e_pa, el.width_m, el.nu);
    let depth = |rho: f64| wear.map_or(0.0, |w| w.depth_at(rho));
    let half = |a: f64, rho: f64| {
        let (s, c) = a.sin_cos();
        rb * (s + (a2 - a) * c) - depth(rho) / c
    };
    let y_of = |a: f64| {
        let (s, c) = a.sin_cos();
        rb * (c - (a2 - a) * s)
    };
    let a_c = -alpha1;
    let y_c = y_of(a_c);
    let h_c = half(a_c, rho_c).max(1e-9);
    let upper = involute_upper_limit(g);
    let breaks: Vec<f64> = wear
        .map(|w| {
            w.breaks_roll_m
                .iter()
                .chain(std::iter::once(&w.start_roll_m))
                .map(|&r| a2 - r / rb)
                .collect()
        })
        .unwrap_or_default();
    let shear_k = 1.2 * (1.0 + nu) * c1 * c1 / (e * l);
    let axial_k = s1 * s1 / (2.0 * e * l);
    let r = integrate(a_c, upper, &breaks, panels, |a| {
        let (s, c) = a.sin_cos();
        let t = a2 - a;
        let h = (rb * (s + t * c) - depth(rb * t) / c).max(1e-9);
        let y = rb * (c - t * s);
        let jac = rb * t * c;
        let u = (y_c - y) * c1 - h_c * s1;
        [
            3.0 * u * u / (2.0 * e * l * h * h * h) * jac,
            shear_k / h * jac,
            axial_k / h * jac,
        ]
    });
    let slab = slab_compliance(g, el, alpha1, y_c, h_c);
    // Fillet foundation, Sainsot et al. (2004).
    let theta_f = root_half_angle(g);
    let h_f = g.root_radius_m / g.bore_radius_m;
    let u_f = rb / c1 - g.root_radius_m * theta_f.cos();
    let s_f = 2.0 * g.root_radius_m * theta_f;
    let lf = sainsot_coefficient(&SAINSOT[0], theta_f, h_f);
    let mf = sainsot_coefficient(&SAINSOT[1], theta_f, h_f);
    let pf = sainsot_coefficient(&SAINSOT[2], theta_f, h_f);
    let qf = sainsot_coefficient(&SAINSOT[3], theta_f, h_f);
    let ratio = u_f / s_f;
    let tan1 = s1 / c1;
    let fillet =
        c1 * c1 / (e * l) * (lf * ratio * ratio + mf * ratio + pf * (1.0 + qf * tan1 * tan1));
    ToothCompliance {
        bending: r[0] + slab.bending,
        shear: r[1] + slab.shear,
        axial: r[2] + slab.axial,
        fillet,
    }
}

/// Stiffness of one tooth pair and its parts, N/m (each part as a stiffness `1 / compliance`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PairStiffness {
    /// The pair: `1 / (1/k_h + sum of both teeth's compliances)`, N/m.
    pub total_n_per_m: f64,
    /// Hertzian contact `k_h`, N/m.
    pub hertz: f64,
    /// Bending `[driving, driven]`, N/m.
    pub bending: [f64; 2],
    /// Shear `[driving, driven]`, N/m.
    pub shear: [f64; 2],
    /// Axial compression `[driving, driven]`, N/m.
    pub axial: [f64; 2],
    /// Fillet foundation `[driving, driven]`, N/m.
    pub fillet: [f64; 2],
}

/// Stiffness of a tooth pair in contact at line-of-action position `s` (m from the start of
/// contact), optionally with worn profiles `[driving, driven]`.
pub fn pair_stiffness(
    pair: &GearPair,
    s_m: f64,
    wear: Option<[&ToothWear; 2]>,
    panels: usize,
) -> PairStiffness {
    let el = Elastic::of(pair);
    let (r1, r2) = pair.rolls_at(s_m);
    let c1 = tooth_compliance(&pair.driving, el, r1, wear.map(|w| w[0]), panels);
    let c2 = tooth_compliance(&pair.driven, el, r2, wear.map(|w| w[1]), panels);
    let kh = hertz_stiffness(el);
    let total = 1.0 / (1.0 / kh + c1.total() + c2.total());
    PairStiffness {
        total_n_per_m: total,
        hertz: kh,
        bending: [1.0 / c1.bending, 1.0 / c2.bending],
        shear: [1.0 / c1.shear, 1.0 / c2.shear],
        axial: [1.0 / c1.axial, 1.0 / c2.axial],
        fillet: [1.0 / c1.fillet, 1.0 / c2.fillet],
    }
}

/// Only the total pair stiffness, N/m (the `total_n_per_m` of [`pair_stiffness`]).
pub fn pair_stiffness_total(
    pair: &GearPair,
    s_m: f64,
    wear: Option<[&ToothWear; 2]>,
    panels: usize,
) -> f64 {
    pair_stiffness(pair, s_m, wear, panels).total_n_per_m
}
