//! Basin fractions continued against a parameter (wear cycles or the load): a basin map at
//! each value, and the attractors of one value matched to those of the previous one, so that
//! an attractor keeps one global id along the parameter while it exists (Attractors.jl's
//! global continuation, Datseris, Rossi & Wagemakers 2023, with matching by distance).
//!
//! The distance between two attractors is the Hausdorff distance (max norm over the whole
//! state) between their representative section points: 0 for the same orbit met at another
//! phase, small for an orbit that moved a little with the parameter, and defined between
//! orbits of different periods and chaotic sets alike (a period doubling keeps the id when the
//! new orbit lies within the threshold of the old one). Between two aperiodic attractors it is
//! the difference of their section statistics instead ([`attractor_distance`]). Pairs are matched greedily from the
//! smallest distance up, each attractor at most once, and only below the threshold; an
//! attractor without a partner gets a new id.

use super::{basin_map, BasinMap, BasinProgress, BasinSpec};
use crate::backend::Backend;
use crate::error::{Error, Result};
use serde::Serialize;

/// Hausdorff distance (max norm) between two sets of `dim`-component points (flat).
pub fn hausdorff(a: &[f64], b: &[f64], dim: usize) -> f64 {
    let directed = |p: &[f64], q: &[f64]| {
        p.chunks_exact(dim)
            .map(|x| {
                q.chunks_exact(dim)
                    .map(|y| {
                        x.iter()
                            .zip(y)
                            .map(|(u, v)| (u - v).abs())
                            .fold(0.0, f64::max)
                    })
                    .fold(f64::INFINITY, f64::min)
            })
            .fold(0.0, f64::max)
    };
    directed(a, b).max(directed(b, a))
}

/// The distance between two attractors (state units): between two aperiodic ones the
/// difference of their section statistics, `max_c (|dmean_c| + |dstd_c|)` (the Hausdorff
/// distance of two samples of a chaotic set is small whenever one sample lies inside the
/// other's cloud, even for a small set inside a large one; their statistics tell them apart);
/// otherwise the [`hausdorff`] distance of the representative points.
pub fn attractor_distance(
    a: &super::catalogue::Attractor,
    b: &super::catalogue::Attractor,
    dim: usize,
) -> f64 {
    match (&a.features, &b.features) {
        (Some(f), Some(g)) => (0..dim)
            .map(|c| (f.mean[c] - g.mean[c]).abs() + (f.std[c] - g.std[c]).abs())
            .fold(0.0, f64::max),
        _ => hausdorff(a.flat_points(), b.flat_points(), dim),
    }
}

/// For each attractor of `next`, the index in `prev` it continues, or `None` (a new one):
/// greedy by increasing [`attractor_distance`], one partner each, distance `<= threshold`.
pub fn match_attractors(
    prev: &[super::catalogue::Attractor],
    next: &[super::catalogue::Attractor],
    dim: usize,
    threshold: f64,
) -> Vec<Option<usize>> {
    let mut pairs = Vec::new();
    for (j, b) in next.iter().enumerate() {
        for (i, a) in prev.iter().enumerate() {
            let d = attractor_distance(a, b, dim);
            if d <= threshold {
                pairs.push((d, i, j));
            }
        }
    }
    pairs.sort_by(|x, y| x.0.total_cmp(&y.0).then(x.1.cmp(&y.1)).then(x.2.cmp(&y.2)));
    let mut out = vec![None; next.len()];
    let mut used = vec![false; prev.len()];
    for (_, i, j) in pairs {
        if out[j].is_none() && !used[i] {
            out[j] = Some(i);
            used[i] = true;
        }
    }
    out
}

/// Basin maps along a parameter, with global ids.
#[derive(Debug, Clone, Serialize)]
pub struct Continuation {
    /// The parameter's name (`wear_cycles`, `load`).
    pub parameter: String,
    /// Its values, in order.
    pub values: Vec<f64>,
    /// The map at each value.
    pub maps: Vec<BasinMap>,
    /// `ids[k][a]`: the global id (1-based) of attractor `a` of map `k`.
    pub ids: Vec<Vec<u32>>,
    /// Number of global ids.
    pub global_count: u32,
    /// The matching threshold (state units, max norm).
    pub threshold: f64,
}

impl Continuation {
    /// The basin fraction of global id `g` at each value (0 where it does not exist).
    pub fn fractions_of(&self, g: u32) -> Vec<f64> {
        self.maps
            .iter()
            .zip(&self.ids)
            .map(|(m, ids)| {
                ids.iter()
                    .position(|&x| x == g)
                    .map_or(0.0, |a| m.fractions[a].fraction)
            })
            .collect()
    }
}

/// A basin map at each of `values` (the spec of each from `spec_at`), continued.
pub fn continue_basins(
    parameter: &str,
    values: &[f64],
    spec_at: &dyn Fn(f64) -> Result<BasinSpec>,
    backend: &dyn Backend,
    threshold: f64,
    progress: &(dyn Fn(usize, usize, usize) + Sync),
) -> Result<Continuation> {
    if values.len() < 2 {
        return Err(Error::invalid(
            "--continue",
            format!("{} value(s)", values.len()),
            "at least 2 values (a continuation needs a sweep)",
        ));
    }
    if let Some(w) = values
        .windows(2)
        .find(|w| w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater))
    {
        return Err(Error::invalid(
            "--continue",
            format!("{} then {}", w[0], w[1]),
            "strictly increasing values",
        ));
    }
    if !(threshold.is_finite() && threshold > 0.0) {
        return Err(Error::invalid(
            "--continuation-threshold",
            threshold,
            "> 0 and finite (state units)",
        ));
    }
    let mut maps: Vec<BasinMap> = Vec::new();
    let mut ids: Vec<Vec<u32>> = Vec::new();
    let mut next_id = 1u32;
    for (k, &v) in values.iter().enumerate() {
        let spec = spec_at(v)?;
        let dim = spec.model.dim();
        let p: BasinProgress = &|d, t| progress(k, d, t);
        let map = basin_map(&spec, backend, p)?;
        let these = match maps.last() {
            None => (0..map.attractors.len())
                .map(|_| {
                    next_id += 1;
                    next_id - 1
                })
                .collect(),
            Some(prev) => {
                let m = match_attractors(&prev.attractors, &map.attractors, dim, threshold);
                let prev_ids = ids.last().cloned().unwrap_or_default();
                m.into_iter()
                    .map(|o| match o {
                        Some(i) => prev_ids[i],
                        None => {
                            next_id += 1;
                            next_id - 1
                        }
                    })
                    .collect()
            }
        };
        ids.push(these);
        maps.push(map);
    }
    Ok(Continuation {
        parameter: parameter.into(),
        values: values.to_vec(),
        maps,
        ids,
        global_count: next_id - 1,
        threshold,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hausdorff_of_shifted_and_moved_sets() {
        let a = [0.0, 0.0, 1.0, 0.0];
        let b = [1.0, 0.0, 0.0, 0.0];
        assert_eq!(hausdorff(&a, &b, 2), 0.0);
        let c = [0.0, 0.1, 1.0, 0.0];
        assert!((hausdorff(&a, &c, 2) - 0.1).abs() < 1e-15);
        let d = [0.0, 0.0];
        assert_eq!(hausdorff(&a, &d, 2), 1.0);
    }
}
