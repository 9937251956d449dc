//! Potential-energy mesh stiffness of the gear pair over one mesh period (physics.md §2-3).
//!
//! A pair enters contact at line-of-action position `s = 0` and leaves at `s = g = eps p_b`.
//! Over one mesh period (one base pitch of travel) the pairs in contact sit at `s = Y p_b + j p_b`
//! for the integers `j` with `s < g`: three pairs for `Y < eps - 2` and two for the rest in an
//! HCR pair, one or two in an ordinary pair. The curve is sampled at `M` positions per base
//! pitch, so the samples of all pairs lie on one grid `s_i = i p_b / M`.

pub mod iso;
pub mod normalised;
pub mod quadrature;
pub mod tooth;

pub use normalised::NormalisedStiffness;
pub use tooth::{pair_stiffness, pair_stiffness_total, PairStiffness, ToothCompliance, ToothWear};

use crate::config::Config;
use crate::error::Result;
use crate::gear::GearPair;
use rayon::prelude::*;

/// Contact positions of one pair over its whole path of contact, on the grid `i p_b / M`.
#[derive(Debug, Clone)]
pub struct ContactGrid {
    /// `M`, positions per base pitch (samples per mesh period).
    pub samples_per_period: usize,
    /// Grid spacing `p_b / M`, m.
    pub spacing_m: f64,
    /// Positions `s_i = i p_b / M < g`, m.
    pub positions_m: Vec<f64>,
}

impl ContactGrid {
    /// The grid for `pair` with `m` samples per period.
    pub fn new(pair: &GearPair, m: usize) -> Self {
        let ds = pair.base_pitch_m / m as f64;
        let mut n = (pair.contact_length_m / ds).ceil() as usize;
        while n > 0 && (n - 1) as f64 * ds >= pair.contact_length_m {
            n -= 1;
        }
        ContactGrid {
            samples_per_period: m,
            spacing_m: ds,
            positions_m: (0..n).map(|i| i as f64 * ds).collect(),
        }
    }

    /// Indices of the grid positions of all pairs in contact at sample `i` of the period.
    pub fn pairs_at(&self, i: usize) -> impl Iterator<Item = usize> + '_ {
        let m = self.samples_per_period;
        (0..)
            .map(move |j| i + j * m)
            .take_while(|&k| k < self.positions_m.len())
    }
}

/// The mesh stiffness over one period and the single-pair curve it is built from.
#[derive(Debug, Clone)]
pub struct MeshCurve {
    /// The grid.
    pub grid: ContactGrid,
    /// Pair stiffness at each grid position, N/m.
    pub pair_n_per_m: Vec<f64>,
    /// Mesh stiffness at `Y = i / M`, N/m.
    pub mesh_n_per_m: Vec<f64>,
    /// Pairs in contact at `Y = i / M`.
    pub pairs: Vec<usize>,
}

impl MeshCurve {
    /// Mean over the period, N/m.
    pub fn mean_n_per_m(&self) -> f64 {
        self.mesh_n_per_m.iter().sum::<f64>() / self.mesh_n_per_m.len() as f64
    }

    /// Fraction of the period with three (or, generally, the maximum number of) pairs.
    pub fn max_pairs_fraction(&self) -> f64 {
        let mx = self.pairs.iter().copied().max().unwrap_or(0);
        self.pairs.iter().filter(|&&p| p == mx).count() as f64 / self.pairs.len() as f64
    }

    /// Fraction of the period with exactly `n` pairs in contact.
    pub fn pairs_fraction(&self, n: usize) -> f64 {
        self.pairs.iter().filter(|&&p| p == n).count() as f64 / self.pairs.len() as f64
    }

    /// Load share of the pair at grid position `k` (static equal-deflection sharing: the load
    /// divides in proportion to the stiffnesses of the pairs in contact at that instant).
    pub fn load_share(&self, k: usize) -> f64 {
        let i = k % self.grid.samples_per_period;
        self.pair_n_per_m[k] / self.mesh_n_per_m[i]
    }
}

/// Mesh stiffness curve of `pair`, optionally with worn profiles `[driving, driven]`.
pub fn mesh_curve(
    pair: &GearPair,
    samples_per_period: usize,
    panels: usize,
    wear: Option<[&ToothWear; 2]>,
) -> MeshCurve {
    let grid = ContactGrid::new(pair, samples_per_period);
    let pair_k: Vec<f64> = grid
        .positions_m
        .par_iter()
        .map(|&s| pair_stiffness_total(pair, s, wear, panels))
        .collect();
    let m = samples_per_period;
    let mut mesh = vec![0.0; m];
    let mut pairs = vec![0usize; m];
    for (i, (k, p)) in mesh.iter_mut().zip(pairs.iter_mut()).enumerate() {
        for j in grid.pairs_at(i) {
            *k += pair_k[j];
            *p += 1;
        }
    }
    MeshCurve {
        grid,
        pair_n_per_m: pair_k,
        mesh_n_per_m: mesh,
        pairs,
    }
}

/// The unworn normalised mesh stiffness of the configured pair (`kbar` mean 1).
pub fn unworn(config: &Config) -> Result<NormalisedStiffness> {
    let pair = GearPair::new(config)?;
    let curve = mesh_curve(
        &pair,
        config.stiffness.samples_per_period,
        config.stiffness.quadrature_panels,
        None,
    );
    NormalisedStiffness::from_samples(&curve.mesh_n_per_m, curve.mean_n_per_m())
}
