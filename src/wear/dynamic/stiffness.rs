//! The fast worn pair stiffness of the dynamic wear loop.
//!
//! The potential-energy pair stiffness of a worn profile ([`crate::stiffness::pair_stiffness`])
//! integrates, for every contact position and both teeth, bending, shear and axial energy over
//! the tooth with the half thickness reduced by the local wear depth. In a wear loop the
//! contact positions, the wear nodes (their roll distances) and the kinks of the depth (the
//! quadrature's breaks) stay the same from block to block; only the depths change. So every
//! quantity of the integrals that does not depend on the depth — the quadrature abscissae and
//! weights, the unworn half thickness, the moment arm, the Jacobian, the node interval and
//! fraction of the depth interpolation, the fillet-foundation term — is computed once
//! ([`WornStiffness::new`]), and an evaluation ([`WornStiffness::eval`]) is a few multiply-adds
//! and one division per quadrature point. It is the exact path's integral, with the same
//! abscissae, weights and operations per point, summed in the same order; only the products
//! that do not depend on the depth are formed once, so the results differ from the exact path
//! by rounding alone.
//!
//! **Stated bound** ([`FAST_STIFFNESS_RELATIVE_BOUND`]): `|k_fast - k_exact| <= 1e-11 k_exact`
//! at every position, for any depth profile on the nodes (tested on the unworn pair, on the
//! study pair after 1e7 cycles at the depth calibration, and on a profile worn to 80 % of the
//! tip half thickness; the measured worst is printed by the test and the loop checks it at run
//! time every `exact_every` blocks). No linearisation is involved, so the bound does not
//! degrade with the wear depth (a first-order sensitivity kernel in the thickness change would
//! grow as `(depth / thickness)^2`, 1/h^3 in the bending energy).

use crate::gear::{Gear, GearPair};
use crate::stiffness::quadrature::rule;
use crate::stiffness::tooth::{
    hertz_stiffness, involute_upper_limit, slab_compliance, tooth_compliance, Elastic,
};
use crate::stiffness::ToothWear;
use rayon::prelude::*;

/// The relative error bound of [`WornStiffness::eval`] against the exact
/// [`crate::stiffness::pair_stiffness_total`] (rounding of the reordered products only).
pub const FAST_STIFFNESS_RELATIVE_BOUND: f64 = 1e-11;

/// Linear interpolation of the depth between two nodes: `d[lo] + t (d[hi] - d[lo])`, or 0
/// where `lo == NONE` (below the start of the active profile).
#[derive(Debug, Clone, Copy)]
struct Interp {
    lo: u32,
    hi: u32,
    t: f64,
}

const NONE: u32 = u32::MAX;

impl Interp {
    /// The interval and fraction [`ToothWear::depth_at`] uses at `rho`.
    fn at(wear: &ToothWear, rho: f64) -> Interp {
        let r = &wear.roll_m;
        let n = r.len();
        if n == 0 || rho < wear.start_roll_m {
            return Interp {
                lo: NONE,
                hi: NONE,
                t: 0.0,
            };
        }
        if rho <= r[0] {
            return Interp {
                lo: 0,
                hi: 0,
                t: 0.0,
            };
        }
        if rho >= r[n - 1] {
            return Interp {
                lo: (n - 1) as u32,
                hi: (n - 1) as u32,
                t: 0.0,
            };
        }
        let j = r.partition_point(|&x| x <= rho).clamp(1, n - 1);
        let (r0, r1) = (r[j - 1], r[j]);
        let t = if r1 > r0 { (rho - r0) / (r1 - r0) } else { 0.0 };
        Interp {
            lo: (j - 1) as u32,
            hi: j as u32,
            t,
        }
    }

    #[inline(always)]
    fn depth(self, d: &[f64]) -> f64 {
        if self.lo == NONE {
            return 0.0;
        }
        let (a, b) = (d[self.lo as usize], d[self.hi as usize]);
        if self.t == 0.0 {
            a
        } else {
            a + self.t * (b - a)
        }
    }
}

/// One quadrature point of one tooth integral, with what does not depend on the depth.
#[derive(Debug, Clone, Copy)]
struct Point {
    /// Quadrature weight.
    w: f64,
    /// Jacobian `r_b (alpha2 - a) cos a`.
    jac: f64,
    /// Unworn half thickness `r_b (sin a + (alpha2 - a) cos a)`.
    h0: f64,
    /// `cos a` (the depth reduces the half thickness by `depth / cos a`).
    cos: f64,
    /// `(y_c - y) cos(alpha1)`: the moment arm less its `h_c sin(alpha1)` part.
    arm: f64,
    /// The depth there.
    depth: Interp,
}

/// One tooth at one contact position.
#[derive(Debug, Clone)]
struct ToothAt {
    points: Vec<Point>,
    alpha1: f64,
    sin1: f64,
    y_c: f64,
    h0_c: f64,
    cos_c: f64,
    depth_c: Interp,
    shear_k: f64,
    axial_k: f64,
    bend_k: f64,
    fillet: f64,
}

/// The worn pair stiffness at fixed contact positions for any depths on fixed wear nodes
/// (see the module docs).
#[derive(Debug, Clone)]
pub struct WornStiffness {
    pair: GearPair,
    el: Elastic,
    hertz: f64,
    positions_m: Vec<f64>,
    nodes: [usize; 2],
    teeth: Vec<[ToothAt; 2]>,
}

impl WornStiffness {
    /// Precompute for `pair` at the line-of-action `positions_m` (m from the start of contact)
    /// with the wear nodes, start of the active profile and breaks of `template` `[driving,
    /// driven]` (its depths are not used) and `panels` quadrature panels.
    pub fn new(
        pair: &GearPair,
        template: [&ToothWear; 2],
        positions_m: &[f64],
        panels: usize,
    ) -> WornStiffness {
        let el = Elastic::of(pair);
        let teeth = positions_m
            .par_iter()
            .map(|&s| {
                let (r1, r2) = pair.rolls_at(s);
                [
                    tooth_at(&pair.driving, el, r1, template[0], panels),
                    tooth_at(&pair.driven, el, r2, template[1], panels),
                ]
            })
            .collect();
        WornStiffness {
            pair: pair.clone(),
            el,
            hertz: hertz_stiffness(el),
            positions_m: positions_m.to_vec(),
            nodes: [template[0].roll_m.len(), template[1].roll_m.len()],
            teeth,
        }
    }

    /// The contact positions, m.
    pub fn positions_m(&self) -> &[f64] {
        &self.positions_m
    }

    /// Quadrature points per evaluation (both teeth, every position): the work of one
    /// [`WornStiffness::eval`].
    pub fn points(&self) -> usize {
        self.teeth
            .iter()
            .map(|t| t[0].points.len() + t[1].points.len())
            .sum()
    }

    /// The pair stiffness (N/m) at every position for the depths (m) on the template's nodes,
    /// `[driving, driven]` in the template's order ([`ToothWear::depth_m`]). Panics if a depth
    /// array does not have one value per node (a programming error).
    pub fn eval(&self, depth_m: [&[f64]; 2]) -> Vec<f64> {
        assert!(
            depth_m[0].len() == self.nodes[0] && depth_m[1].len() == self.nodes[1],
            "WornStiffness::eval: {} and {} depths for {:?} nodes",
            depth_m[0].len(),
            depth_m[1].len(),
            self.nodes
        );
        self.teeth
            .par_iter()
            .map(|t| {
                let c1 = self.compliance(&self.pair.driving, &t[0], depth_m[0]);
                let c2 = self.compliance(&self.pair.driven, &t[1], depth_m[1]);
                1.0 / (1.0 / self.hertz + c1 + c2)
            })
            .collect()
    }

    /// The same for one position `k` only (for spot checks).
    pub fn eval_at(&self, k: usize, depth_m: [&[f64]; 2]) -> f64 {
        let t = &self.teeth[k];
        let c1 = self.compliance(&self.pair.driving, &t[0], depth_m[0]);
        let c2 = self.compliance(&self.pair.driven, &t[1], depth_m[1]);
        1.0 / (1.0 / self.hertz + c1 + c2)
    }

    /// The tooth's total compliance (m/N): the terms of [`tooth_compliance`] in its order.
    fn compliance(&self, g: &Gear, t: &ToothAt, d: &[f64]) -> f64 {
        let h_c = (t.h0_c - t.depth_c.depth(d) / t.cos_c).max(1e-9);
        let um = h_c * t.sin1;
        let (mut b, mut s, mut a) = (0.0, 0.0, 0.0);
        for p in &t.points {
            let h = (p.h0 - p.depth.depth(d) / p.cos).max(1e-9);
            let u = p.arm - um;
            b += p.w * (3.0 * u * u / (t.bend_k * h * h * h) * p.jac);
            s += p.w * (t.shear_k / h * p.jac);
            a += p.w * (t.axial_k / h * p.jac);
        }
        let slab = slab_compliance(g, self.el, t.alpha1, t.y_c, h_c);
        (b + slab.bending) + (s + slab.shear) + (a + slab.axial) + t.fillet
    }
}

/// Precompute one tooth at contact roll `rho_c` (the set-up of [`tooth_compliance`]).
fn tooth_at(g: &Gear, el: Elastic, rho_c: f64, wear: &ToothWear, panels: usize) -> ToothAt {
    let rb = g.base_radius_m;
    let a2 = g.half_tooth_angle_base_rad;
    let alpha1 = rho_c / rb - a2;
    let (s1, c1) = alpha1.sin_cos();
    let (e, l, nu) = (el.e_pa, el.width_m, el.nu);
    let y_of = |a: f64| {
        let (s, c) = a.sin_cos();
        rb * (c - (a2 - a) * s)
    };
    let a_c = -alpha1;
    let y_c = y_of(a_c);
    let (sc, cc) = a_c.sin_cos();
    let h0_c = rb * (sc + (a2 - a_c) * cc);
    let upper = involute_upper_limit(g);
    let breaks: Vec<f64> = wear
        .breaks_roll_m
        .iter()
        .chain(std::iter::once(&wear.start_roll_m))
        .map(|&r| a2 - r / rb)
        .collect();
    let points = rule(a_c, upper, &breaks, panels)
        .into_iter()
        .map(|(a, w)| {
            let (s, c) = a.sin_cos();
            let t = a2 - a;
            let y = rb * (c - t * s);
            Point {
                w,
                jac: rb * t * c,
                h0: rb * (s + t * c),
                cos: c,
                arm: (y_c - y) * c1,
                depth: Interp::at(wear, rb * t),
            }
        })
        .collect();
    let unworn = tooth_compliance(g, el, rho_c, None, panels);
    ToothAt {
        points,
        alpha1,
        sin1: s1,
        y_c,
        h0_c,
        cos_c: cc,
        depth_c: Interp::at(wear, rho_c),
        shear_k: 1.2 * (1.0 + nu) * c1 * c1 / (e * l),
        axial_k: s1 * s1 / (2.0 * e * l),
        bend_k: 2.0 * e * l,
        fillet: unworn.fillet,
    }
}
