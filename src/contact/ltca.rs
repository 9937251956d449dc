//! Loaded tooth contact analysis over one mesh period (physics.md §9).
//!
//! At mesh phase `Y = i / M` the pairs in contact sit at line-of-action positions
//! `s = (Y + j) p_b < g`, `j = 0, 1, ...` (slot `j`; the stiffness grid of
//! [`crate::stiffness::ContactGrid`]). Pair `j` has its potential-energy stiffness `k_j` (worn
//! thickness included) and its initial separation `e_j`, the sum of both flanks' deviations at
//! its contact point ([`crate::profile::separation_m`]). Each position is solved exactly by
//! [`super::solve()`]: the loaded static transmission error (STE) is the approach `delta`, the
//! unloaded (kinematic) transmission error is `min_j e_j`, each pair carries
//! `k_j max(0, delta - e_j)`, and the effective mesh stiffness is the sum of the loaded pairs'
//! `k_j`. Unmodified and unworn, `delta = F / K(Y)` exactly.
//!
//! The Hertz pressure of each loaded pair is the maximum pressure `p_0 = 2 w / (pi a)` of a
//! line contact of the two involute curvature radii ([`super::point::contact_point`]; the wear
//! does not change the curvature radii there).

use super::solve::{solve, MAX_PAIRS};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::gear::GearPair;
use crate::profile::{flank_deviations, separation_m, FlankDeviation};
use crate::stiffness::{mesh_curve, ContactGrid, ToothWear};
use rustfft::{num_complex::Complex, FftPlanner};
use serde::Serialize;

/// Number of mesh harmonics of the STE reported.
pub const HARMONICS: usize = 5;

/// The pair data of one configuration and wear state on the contact grid: what a contact
/// analysis needs besides the load. Building it is the expensive part (the potential-energy
/// stiffness at every grid position); [`MeshContact::analyse`] is cheap.
#[derive(Debug, Clone)]
pub struct MeshContact {
    /// The gear pair.
    pub pair: GearPair,
    /// The grid of contact positions (`M` per base pitch).
    pub grid: ContactGrid,
    /// Pair stiffness at each grid position, N/m.
    pub pair_n_per_m: Vec<f64>,
    /// Initial separation at each grid position, m.
    pub separation_m: Vec<f64>,
    /// The flank deviations `[driving, driven]` used.
    pub deviations: [FlankDeviation; 2],
}

impl MeshContact {
    /// Build for `config` (geometry, modifications, measured profiles) with optional wear
    /// profiles `[driving, driven]` and `samples_per_period` positions per mesh period
    /// (`--samples`, 16..=16384).
    pub fn new(
        config: &Config,
        wear: Option<[&ToothWear; 2]>,
        samples_per_period: usize,
    ) -> Result<MeshContact> {
        if !(16..=16384).contains(&samples_per_period) {
            return Err(Error::invalid(
                "--samples",
                samples_per_period,
                "integer in [16, 16384]",
            ));
        }
        let pair = GearPair::new(config)?;
        if pair.max_pairs() > MAX_PAIRS {
            return Err(Error::invalid(
                "contact ratio",
                pair.contact_ratio,
                format!("< {MAX_PAIRS} for the contact analysis"),
            ));
        }
        let deviations = flank_deviations(config, &pair, wear)?;
        let curve = mesh_curve(
            &pair,
            samples_per_period,
            config.stiffness.quadrature_panels,
            wear,
        );
        let separation: Vec<f64> = curve
            .grid
            .positions_m
            .iter()
            .map(|&s| separation_m(&pair, &deviations, s))
            .collect();
        Ok(MeshContact {
            pair,
            grid: curve.grid,
            pair_n_per_m: curve.pair_n_per_m,
            separation_m: separation,
            deviations,
        })
    }

    /// Samples per mesh period `M`.
    pub fn samples(&self) -> usize {
        self.grid.samples_per_period
    }

    /// Solve every position of the mesh period under the normal force `force_n` (N).
    pub fn analyse(&self, force_n: f64) -> Result<ContactAnalysis> {
        let m = self.samples();
        let mut ste = Vec::with_capacity(m);
        let mut kte = Vec::with_capacity(m);
        let mut loaded = Vec::with_capacity(m);
        let mut stiff = Vec::with_capacity(m);
        let mut loads = Vec::with_capacity(m);
        let mut k = [0.0; MAX_PAIRS];
        let mut e = [0.0; MAX_PAIRS];
        for i in 0..m {
            let mut n = 0;
            for g in self.grid.pairs_at(i) {
                k[n] = self.pair_n_per_m[g];
                e[n] = self.separation_m[g];
                n += 1;
            }
            let sol = solve(&k[..n], &e[..n], force_n)?;
            ste.push(sol.approach_m);
            kte.push(e[..n].iter().copied().fold(f64::INFINITY, f64::min));
            loaded.push(sol.loaded);
            stiff.push(sol.stiffness_n_per_m);
            loads.push((0..n).map(|j| sol.load_n(k[j], e[j])).collect::<Vec<f64>>());
        }
        let harmonics_m = harmonics(&ste, HARMONICS);
        Ok(ContactAnalysis {
            force_n,
            ste_m: ste,
            kinematic_te_m: kte,
            loaded_pairs: loaded,
            effective_stiffness_n_per_m: stiff,
            pair_load_n: loads,
            ste_harmonics_m: harmonics_m,
        })
    }

    /// The contact conditions along the path of contact of one pair (every grid position,
    /// with the load that pair carries there in `analysis`).
    pub fn pressure_along_path(&self, analysis: &ContactAnalysis) -> Vec<PressurePoint> {
        let m = self.samples();
        let f = analysis.force_n;
        self.grid
            .positions_m
            .iter()
            .enumerate()
            .map(|(g, &s)| {
                let load = analysis.pair_load_n[g % m][g / m];
                let c = super::point::contact_point(&self.pair, s, load / f);
                let (r1, r2) = self.pair.rolls_at(s);
                PressurePoint {
                    position_m: s,
                    driving_diameter_m: 2.0 * self.pair.driving.radius_at_roll(r1),
                    driven_diameter_m: 2.0 * self.pair.driven.radius_at_roll(r2),
                    load_n: load,
                    hertz_half_width_m: c.half_width_m,
                    max_pressure_pa: 4.0 / std::f64::consts::PI * c.mean_pressure_pa,
                }
            })
            .collect()
    }
}

/// Amplitudes of the first `n` mesh harmonics of one period of samples (`2 |X_h| / M`, in the
/// samples' unit; rustfft).
pub fn harmonics(samples: &[f64], n: usize) -> Vec<f64> {
    let m = samples.len();
    if m == 0 {
        return vec![0.0; n];
    }
    let mut buf: Vec<Complex<f64>> = samples.iter().map(|&v| Complex::new(v, 0.0)).collect();
    FftPlanner::new().plan_fft_forward(m).process(&mut buf);
    (1..=n)
        .map(|h| {
            if h < m.div_ceil(2) {
                2.0 * buf[h].norm() / m as f64
            } else {
                0.0
            }
        })
        .collect()
}

/// One grid position of a pair's path of contact, loaded.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct PressurePoint {
    /// Line-of-action position from the start of contact, m.
    pub position_m: f64,
    /// Diameter of the driving gear's contact point, m.
    pub driving_diameter_m: f64,
    /// Diameter of the driven gear's contact point, m.
    pub driven_diameter_m: f64,
    /// Load of the pair there, N.
    pub load_n: f64,
    /// Hertz half width, m (0 unloaded).
    pub hertz_half_width_m: f64,
    /// Maximum Hertz pressure `p_0 = (4 / pi) w / (2 a)`, Pa (0 unloaded).
    pub max_pressure_pa: f64,
}

/// The loaded contact over one mesh period: position `i` is mesh phase `i / M`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ContactAnalysis {
    /// Normal force, N.
    pub force_n: f64,
    /// Loaded static transmission error `delta` along the line of action, m.
    pub ste_m: Vec<f64>,
    /// Unloaded (kinematic) transmission error `min_j e_j`, m.
    pub kinematic_te_m: Vec<f64>,
    /// Pairs carrying load.
    pub loaded_pairs: Vec<usize>,
    /// Effective mesh stiffness `dF / d delta`, N/m.
    pub effective_stiffness_n_per_m: Vec<f64>,
    /// Load of each pair in contact (slot order: the pair at `(Y + j) p_b`), N.
    pub pair_load_n: Vec<Vec<f64>>,
    /// Amplitudes of the STE's first [`HARMONICS`] mesh harmonics, m.
    pub ste_harmonics_m: Vec<f64>,
}

impl ContactAnalysis {
    /// Peak-to-peak of a series.
    fn ptp(v: &[f64]) -> f64 {
        let (lo, hi) = v
            .iter()
            .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &x| {
                (a.min(x), b.max(x))
            });
        hi - lo
    }

    /// Peak-to-peak STE, m.
    pub fn ste_peak_to_peak_m(&self) -> f64 {
        Self::ptp(&self.ste_m)
    }

    /// Mean STE, m.
    pub fn ste_mean_m(&self) -> f64 {
        self.ste_m.iter().sum::<f64>() / self.ste_m.len() as f64
    }

    /// Peak-to-peak kinematic TE, m.
    pub fn kinematic_te_peak_to_peak_m(&self) -> f64 {
        Self::ptp(&self.kinematic_te_m)
    }

    /// Largest share `load / F` of any pair at any position (at most 1: a single loaded pair's
    /// `k (delta - e)` can exceed `F` by rounding).
    pub fn max_pair_share(&self) -> f64 {
        (self
            .pair_load_n
            .iter()
            .flatten()
            .fold(0.0, |a: f64, &l| a.max(l))
            / self.force_n)
            .min(1.0)
    }

    /// Fraction of the positions with exactly `n` loaded pairs.
    pub fn loaded_fraction(&self, n: usize) -> f64 {
        self.loaded_pairs.iter().filter(|&&p| p == n).count() as f64
            / self.loaded_pairs.len() as f64
    }
}
