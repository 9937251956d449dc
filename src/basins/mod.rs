//! Basins of attraction (issue 10): a grid of initial states `x0 x v0` for one parameter set,
//! integrated on a backend in batches, each trajectory's recorded Poincaré section matched
//! into a [`catalogue::Catalogue`] of attractors; each attractor's basin fraction (basin
//! stability, Menck et al. 2013) with its Wilson score interval; and the fractions continued
//! against a parameter ([`continuation`], Attractors.jl's global continuation).
//!
//! Only the section is recorded (`poincare_points` whole-state points per trajectory, no
//! series, no Lyapunov sums unless asked), so a batch of 65 536 trajectories of the
//! two-component models holds 128 points in 134 MB and a map of 10^6 trajectories streams
//! through in batches. The host work per trajectory is the period test and the matching
//! against the few attractors found; it runs under rayon against the catalogue as it stood at
//! the batch's start, and the few trajectories that matched nothing are then added in grid
//! order, so the labels do not depend on the thread count or the batch size.
//!
//! For the multi-degree-of-freedom model the grid is over the mesh deflection `x` and its
//! velocity; the other coordinates start where [`crate::dynamics::model::Model`]'s
//! `initial_state` puts them (bearings at their static deflection, shafts untwisted).

pub mod catalogue;
pub mod command;
pub mod continuation;

use crate::analysis::{classify, Regime};
use crate::backend::{Backend, TrajectoryStatus};
use crate::dynamics::TrajectoryParams;
use crate::dynamics::{EnsembleProblem, IntegrationSettings, ModelKind, PhaseTable};
use crate::error::{Error, Result};
use catalogue::{signature, Catalogue, Matching, Signature, DIVERGED};
use rayon::prelude::*;
use serde::Serialize;

/// Most values along one axis of the grid.
pub const MAX_SIDE: usize = 4096;

/// The default number of trajectories per backend solve.
pub const DEFAULT_BATCH: usize = 65_536;

/// Most bytes of recorded section one batch may hold (the batch is cut to fit).
pub const MAX_BATCH_BYTES: usize = 256 << 20;

/// `n` evenly spaced values from `lo` to `hi` inclusive (cell centres of the map).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Axis {
    /// First value.
    pub lo: f64,
    /// Last value.
    pub hi: f64,
    /// Number of values, at least 2.
    pub n: usize,
}

impl Axis {
    /// Parse `LO:HI:N`; `flag` names the flag in errors.
    pub fn parse(flag: &str, text: &str) -> Result<Axis> {
        let bad = |why: String| {
            Error::invalid(
                flag,
                format!("`{text}`"),
                format!("LO:HI:N with LO < HI finite and N an integer in [2, {MAX_SIDE}] ({why})"),
            )
        };
        let parts: Vec<&str> = text.split(':').collect();
        if parts.len() != 3 {
            return Err(bad(format!("{} `:`-separated fields", parts.len())));
        }
        let num = |s: &str, what: &str| -> Result<f64> {
            s.trim()
                .parse::<f64>()
                .map_err(|_| bad(format!("{what} `{s}` is not a number")))
        };
        let lo = num(parts[0], "LO")?;
        let hi = num(parts[1], "HI")?;
        let n: usize = parts[2]
            .trim()
            .parse()
            .map_err(|_| bad(format!("N `{}` is not a whole number", parts[2])))?;
        let a = Axis { lo, hi, n };
        a.validate(flag)?;
        Ok(a)
    }

    /// Check the axis; `flag` names it.
    pub fn validate(&self, flag: &str) -> Result<()> {
        if self.n == 0 {
            return Err(Error::invalid(
                format!("{flag} N"),
                0,
                format!("an integer in [2, {MAX_SIDE}] (the grid is empty)"),
            ));
        }
        if self.n < 2 || self.n > MAX_SIDE {
            return Err(Error::invalid(
                format!("{flag} N"),
                self.n,
                format!("an integer in [2, {MAX_SIDE}] (a basin map needs two values a side)"),
            ));
        }
        if !(self.lo.is_finite() && self.hi.is_finite() && self.lo < self.hi) {
            return Err(Error::invalid(
                flag,
                format!("{}:{}", self.lo, self.hi),
                "LO < HI, both finite",
            ));
        }
        Ok(())
    }

    /// The `k`-th value; exact at both ends.
    pub fn value(&self, k: usize) -> f64 {
        if k == 0 {
            self.lo
        } else if k + 1 == self.n {
            self.hi
        } else {
            self.lo + (self.hi - self.lo) * (k as f64 / (self.n - 1) as f64)
        }
    }
}

/// The grid of initial states: `x0` along columns, `v0` along rows; trajectory
/// `k = iv * x0.n + ix` starts at `(x0.value(ix), v0.value(iv))`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct BasinGrid {
    /// Initial displacements `x(0)` (dimensionless, over `l`).
    pub x0: Axis,
    /// Initial velocities `x'(0)` (dimensionless, over `l omega_n`).
    pub v0: Axis,
}

impl BasinGrid {
    /// Number of trajectories.
    pub fn len(&self) -> usize {
        self.x0.n * self.v0.n
    }

    /// Never true for a valid grid (at least 2 x 2).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The initial state of trajectory `k`.
    pub fn state(&self, k: usize) -> (f64, f64) {
        (self.x0.value(k % self.x0.n), self.v0.value(k / self.x0.n))
    }

    /// Check both axes and the initial-state domain of [`crate::config::param::Param`].
    pub fn validate(&self) -> Result<()> {
        use crate::config::param::Param;
        self.x0.validate("--x0")?;
        self.v0.validate("--v0")?;
        for (p, flag, a) in [(Param::X0, "--x0", self.x0), (Param::V0, "--v0", self.v0)] {
            p.check(&format!("{flag} LO"), a.lo)?;
            p.check(&format!("{flag} HI"), a.hi)?;
        }
        Ok(())
    }
}

/// One basin map to compute.
#[derive(Debug, Clone)]
pub struct BasinSpec {
    /// The model.
    pub model: ModelKind,
    /// The phase table of the parameter set (wear / relief state).
    pub table: PhaseTable,
    /// Forcing phase `psi`, rad.
    pub psi_rad: f64,
    /// The parameters every trajectory shares (`x0`, `v0` set from the grid, table 0).
    pub base: TrajectoryParams,
    /// The initial states.
    pub grid: BasinGrid,
    /// Integration and recording (`poincare_points` of section per trajectory; series off).
    pub settings: IntegrationSettings,
    /// Matching tolerances.
    pub matching: Matching,
    /// Trajectories per backend solve (cut to [`MAX_BATCH_BYTES`] of section).
    pub batch: usize,
}

impl BasinSpec {
    /// Check the grid, the settings and the tolerances, naming the flags.
    pub fn validate(&self) -> Result<()> {
        self.grid.validate()?;
        let s = &self.settings;
        if s.periods == 0 {
            return Err(Error::invalid(
                "--periods",
                0,
                ">= 1 (mesh periods integrated; T = 0 records nothing)",
            ));
        }
        if s.transient >= s.periods {
            return Err(Error::invalid(
                "--transient",
                s.transient,
                format!("< --periods ({})", s.periods),
            ));
        }
        let rec = s.recorded_periods();
        if s.poincare_points < 12 || s.poincare_points > rec {
            return Err(Error::invalid(
                "--points",
                s.poincare_points,
                format!(
                    "in [12, --periods - --transient = {rec}] (section points recorded per \
                     trajectory; a period-n orbit needs 3 n of them)"
                ),
            ));
        }
        for (flag, v) in [
            ("--tolerance", self.matching.tolerance),
            ("--proximity", self.matching.proximity),
            ("--aperiodic-tolerance", self.matching.aperiodic),
        ] {
            if !(v.is_finite() && v > 0.0 && v < 1.0) {
                return Err(Error::invalid(flag, v, "in (0, 1) (relative)"));
            }
        }
        if self.matching.proximity < self.matching.tolerance {
            return Err(Error::invalid(
                "--proximity",
                self.matching.proximity,
                format!(">= --tolerance ({})", self.matching.tolerance),
            ));
        }
        if self.batch == 0 {
            return Err(Error::invalid("--batch", 0, ">= 1"));
        }
        Ok(())
    }

    /// The trajectories of grid indices `range`.
    fn trajectories(&self, range: std::ops::Range<usize>) -> Vec<TrajectoryParams> {
        range
            .map(|k| {
                let (x0, v0) = self.grid.state(k);
                TrajectoryParams {
                    x0,
                    v0,
                    stiffness_index: 0,
                    ..self.base
                }
            })
            .collect()
    }

    /// Trajectories per solve: `batch`, cut so that one batch's section fits
    /// [`MAX_BATCH_BYTES`].
    pub fn batch_len(&self) -> usize {
        let per = (self.settings.poincare_points as usize * self.model.dim() * 8).max(1);
        self.batch.min((MAX_BATCH_BYTES / per).max(1))
    }
}

/// A fraction `k / n` with its 95 % Wilson score interval (Wilson 1927; it stays inside
/// `[0, 1]` and keeps its coverage for fractions near 0 or 1, where the normal approximation
/// fails — a small basin is exactly that case).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Fraction {
    /// Trajectories counted.
    pub count: u64,
    /// `count / total`.
    pub fraction: f64,
    /// Lower end of the 95 % interval.
    pub low: f64,
    /// Upper end of the 95 % interval.
    pub high: f64,
}

/// `z` of the two-sided 95 % normal quantile.
pub const Z95: f64 = 1.959_963_984_540_054;

impl Fraction {
    /// The fraction `count / total` and its Wilson interval (`total > 0`).
    pub fn wilson(count: u64, total: u64) -> Fraction {
        let n = total.max(1) as f64;
        let p = count as f64 / n;
        let z2 = Z95 * Z95;
        let denom = 1.0 + z2 / n;
        let centre = (p + z2 / (2.0 * n)) / denom;
        let half = Z95 / denom * (p * (1.0 - p) / n + z2 / (4.0 * n * n)).sqrt();
        // At k = 0 (k = n) the lower (upper) end is exactly 0 (1); the formula leaves round-off.
        Fraction {
            count,
            fraction: p,
            low: if count == 0 {
                0.0
            } else {
                (centre - half).max(0.0)
            },
            high: if count >= total {
                1.0
            } else {
                (centre + half).min(1.0)
            },
        }
    }
}

/// A computed basin map.
#[derive(Debug, Clone, Serialize)]
pub struct BasinMap {
    /// The grid.
    pub grid: BasinGrid,
    /// One label per trajectory (grid order): 0 diverged, else the attractor's id.
    #[serde(skip)]
    pub labels: Vec<u16>,
    /// The attractors, in order of discovery (id 1 first).
    pub attractors: Vec<catalogue::Attractor>,
    /// Basin fraction of each attractor (same order).
    pub fractions: Vec<Fraction>,
    /// Fraction of diverged trajectories.
    pub diverged: Fraction,
    /// Wall-clock seconds in the backend's solves.
    pub solve_seconds: f64,
    /// Wall-clock seconds of the host's matching (signatures, catalogue, classification).
    pub match_seconds: f64,
}

impl BasinMap {
    /// The attractor of label `id`.
    pub fn attractor(&self, id: u16) -> Option<&catalogue::Attractor> {
        (id != DIVERGED).then(|| self.attractors.get(id as usize - 1))?
    }
}

/// Progress: trajectories done so far, out of the grid's.
pub type BasinProgress<'a> = &'a (dyn Fn(usize, usize) + Sync);

/// Compute the basin map of `spec` on `backend`.
pub fn basin_map(
    spec: &BasinSpec,
    backend: &dyn Backend,
    progress: BasinProgress,
) -> Result<BasinMap> {
    spec.validate()?;
    let total = spec.grid.len();
    let dim = spec.model.dim();
    let batch = spec.batch_len();
    let mut settings = spec.settings.clone();
    settings.series_samples_per_period = 0;
    settings.series_periods = 0;
    let mut labels = vec![DIVERGED; total];
    let mut cat = Catalogue::new(dim);
    let m = spec.matching;
    let (mut solve_s, mut match_s) = (0.0, 0.0);
    let mut start = 0;
    while start < total {
        let end = (start + batch).min(total);
        let problem = EnsembleProblem {
            model: spec.model,
            settings: settings.clone(),
            psi_rad: spec.psi_rad,
            tables: vec![spec.table.clone()],
            trajectories: spec.trajectories(start..end),
            initial_states: None,
        };
        let t0 = std::time::Instant::now();
        let sol = backend.solve(&problem, &|_| {})?;
        let t1 = std::time::Instant::now();
        solve_s += (t1 - t0).as_secs_f64();
        let batch_labels = match_batch(&sol, &problem, start, &mut cat, &m)?;
        labels[start..end].copy_from_slice(&batch_labels);
        match_s += t1.elapsed().as_secs_f64();
        start = end;
        progress(start, total);
    }
    let mut counts = vec![0u64; cat.attractors.len() + 1];
    for &l in &labels {
        counts[l as usize] += 1;
    }
    for a in cat.attractors.iter_mut() {
        a.count = counts[a.id as usize];
    }
    let t = total as u64;
    Ok(BasinMap {
        grid: spec.grid,
        labels,
        fractions: cat
            .attractors
            .iter()
            .map(|a| Fraction::wilson(a.count, t))
            .collect(),
        attractors: cat.attractors,
        diverged: Fraction::wilson(counts[0], t),
        solve_seconds: solve_s,
        match_seconds: match_s,
    })
}

/// The host work of one batch: the label of each of `sol`'s trajectories (grid indices from
/// `first_index`), adding the new attractors to `cat`. Signatures and matching against the
/// catalogue as it stands run under rayon; the trajectories that matched nothing are then
/// matched or added in grid order, so the result does not depend on the thread count.
pub fn match_batch(
    sol: &crate::backend::EnsembleSolution,
    problem: &EnsembleProblem,
    first_index: usize,
    cat: &mut Catalogue,
    m: &Matching,
) -> Result<Vec<u16>> {
    let dim = sol.dim;
    let snapshot: &Catalogue = cat;
    let found: Vec<std::result::Result<u16, Signature>> = (0..sol.len)
        .into_par_iter()
        .map(|i| {
            let sec: Vec<f64> = sol.section_of(i).flatten().copied().collect();
            let sig = signature(&sec, dim, sol.status[i] == TrajectoryStatus::Diverged, m);
            snapshot.find(&sig, m).ok_or(sig)
        })
        .collect();
    let mut labels = Vec::with_capacity(sol.len);
    for (i, f) in found.into_iter().enumerate() {
        let label = match f {
            Ok(l) => l,
            Err(sig) => match cat.find(&sig, m) {
                Some(l) => l,
                None => {
                    let class = match &sig {
                        Signature::Aperiodic(_) => aperiodic_class(sol, i, problem),
                        _ => Regime::Periodic,
                    };
                    cat.insert(sig, first_index + i, class).ok_or_else(|| {
                        Error::Numerical(format!(
                            "basins: more than {} distinct attractors; the matching \
                             tolerances are too tight for this motion (raise \
                             --aperiodic-tolerance or --tolerance)",
                            catalogue::MAX_ATTRACTORS
                        ))
                    })?
                }
            },
        };
        labels.push(label);
    }
    Ok(labels)
}

/// The classifier's regime for a first member of an aperiodic attractor (chaotic,
/// quasi-periodic or unresolved; with Lyapunov off the 0-1 test decides alone).
fn aperiodic_class(
    sol: &crate::backend::EnsembleSolution,
    i: usize,
    problem: &EnsembleProblem,
) -> Regime {
    match classify(sol, i, problem).regime {
        // The classifier's stricter return test found no period either way; a verdict of
        // periodic here would contradict the signature.
        Regime::Periodic | Regime::Diverged => Regime::Unresolved,
        r => r,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_matches_the_formula() {
        // Wilson (1927) for 8 of 10, z = Z95 = 1.95996, by hand: centre
        // (0.8 + z^2/20) / (1 + z^2/10) = 0.7167, half-width
        // z sqrt(0.016 + z^2/400) / (1 + z^2/10) = 0.2266, so [0.4902, 0.9433]; for 0 of 100
        // the interval is [0, (z^2/100) / (1 + z^2/100)] = [0, 0.0370].
        let f = Fraction::wilson(8, 10);
        assert!(
            (f.low - 0.4902).abs() < 1e-3 && (f.high - 0.9433).abs() < 1e-3,
            "{f:?}"
        );
        let z = Fraction::wilson(0, 100);
        assert_eq!(z.low, 0.0);
        assert!((z.high - 0.0370).abs() < 1e-3, "{z:?}");
    }

    #[test]
    fn axis_errors_name_the_flag() {
        let e = Axis::parse("--x0", "-1:1:0").unwrap_err().to_string();
        assert!(e.contains("--x0") && e.contains("empty"), "{e}");
        let e = Axis::parse("--v0", "1:1:10").unwrap_err().to_string();
        assert!(e.contains("--v0"), "{e}");
        let e = Axis::parse("--v0", "a:1:10").unwrap_err().to_string();
        assert!(e.contains("--v0") && e.contains("LO"), "{e}");
        assert_eq!(Axis::parse("--x0", "-1:1:3").unwrap().value(1), 0.0);
    }
}
