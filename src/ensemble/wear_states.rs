//! Wear states: each trajectory's wear (`wear_cycles` N, `wear_coefficient` k_w) is reduced to a
//! wear severity (the physics core's `wear::severity`), and the ensemble's severities are mapped
//! onto a small set of stiffness node tables built once from the physics fast path — never by
//! recomputing the stiffness integrals per trajectory.
//!
//! - At most [`MAX_STATES`] distinct severities (sweeps, fixed wear): one exact state each, no
//!   quantisation error.
//! - More (Monte Carlo over wear): [`MAX_STATES`] states evenly spaced over `[0, max severity]`,
//!   each trajectory taking the nearest one. The quantisation error stated in `summary.json` is
//!   half the largest node-wise difference of `kbar` between neighbouring states: the most any
//!   trajectory's stiffness can differ from the state it was given (the stiffness is monotone in
//!   severity between neighbouring states to the table's accuracy).
//!
//! The severity scan runs over every id of the run (not only a shard's), so all shards build the
//! same states.

use super::param::Param;
use super::spec::EnsembleSpec;
use crate::dynamics::{PhaseTable, StiffnessNodes};
use crate::error::{Error, Result};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Most stiffness states one run uses.
pub const MAX_STATES: usize = 1024;

/// How wear turns into stiffness: the physics fast path (or a fixed user stiffness).
pub trait WearModel: Sync {
    /// Wear severity of a trajectory (the physics core's `wear::severity(k_w, N)`).
    fn severity(&self, wear_coefficient_m2_per_n: f64, cycles: f64) -> f64;

    /// Phase tables at `S = steps` for each severity of the sorted list `severities`, and the
    /// fast path's own error bound (in table units) over that range.
    fn tabulate(&self, severities: &[f64], steps: u32) -> Result<(Vec<PhaseTable>, f64)>;

    /// One line saying what the model is (for the summary).
    fn describe(&self) -> String;
}

/// What the summary says about the wear states.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WearStatesInfo {
    /// The model (physics fast path, or a fixed stiffness file).
    pub model: String,
    /// Number of stiffness states.
    pub states: usize,
    /// True when every trajectory got the stiffness of its exact severity.
    pub exact: bool,
    /// Largest severity in the run.
    pub max_severity: f64,
    /// Largest possible `kbar` error from mapping a severity to its state (0 when exact).
    pub quantisation_error_kbar: f64,
    /// Error bound of the fast-path table itself against the full computation, in `kbar`.
    pub table_error_kbar: f64,
}

/// The states and the severity → state map.
#[derive(Debug, Clone)]
pub struct WearStates {
    /// Phase tables, indexed by `TrajectoryParams::stiffness_index`.
    pub tables: Vec<PhaseTable>,
    /// What the summary says.
    pub info: WearStatesInfo,
    map: StateMap,
}

#[derive(Debug, Clone)]
enum StateMap {
    /// Sorted distinct severities.
    Exact(Vec<f64>),
    /// Evenly spaced over `[0, max]`.
    Uniform { max: f64, levels: usize },
}

/// The wear inputs of trajectory `id`: `(k_w, N)`; only the wear parameters are evaluated.
fn wear_of(spec: &EnsembleSpec, id: u64) -> Result<(f64, f64)> {
    let mut kw = spec.fixed[Param::WearCoefficient.index()];
    let mut n = spec.fixed[Param::WearCycles.index()];
    let coords = spec.grid_coords(id);
    for (s, k) in spec.sweeps.iter().zip(coords) {
        match s.param {
            Param::WearCoefficient => kw = s.value(k),
            Param::WearCycles => n = s.value(k),
            _ => {}
        }
    }
    for s in &spec.samples {
        match s.param {
            Param::WearCoefficient => kw = s.draw(spec.seed, id)?,
            Param::WearCycles => n = s.draw(spec.seed, id)?,
            _ => {}
        }
    }
    Ok((kw, n))
}

fn check_severity(sev: f64, id: u64) -> Result<f64> {
    if sev.is_finite() && sev >= 0.0 {
        Ok(sev)
    } else {
        Err(Error::Numerical(format!(
            "wear severity of trajectory {id} is {sev} (expected finite and >= 0)"
        )))
    }
}

impl WearStates {
    /// Scan the run's severities and build its states.
    pub fn build(spec: &EnsembleSpec, model: &dyn WearModel) -> Result<WearStates> {
        let total = spec.total();
        let wear_varies = spec.varies(Param::WearCycles) || spec.varies(Param::WearCoefficient);
        let ids = if wear_varies { total } else { 1.min(total) };
        const CHUNK: u64 = 65_536;
        let chunks: Vec<u64> = (0..ids.div_ceil(CHUNK)).collect();
        // Per chunk: max severity and up to MAX_STATES + 1 distinct values.
        let parts: Vec<(f64, Vec<f64>)> = chunks
            .par_iter()
            .map(|&c| -> Result<(f64, Vec<f64>)> {
                let mut max = 0.0f64;
                let mut set = std::collections::BTreeSet::new();
                for id in c * CHUNK..((c + 1) * CHUNK).min(ids) {
                    let (kw, n) = wear_of(spec, id)?;
                    let sev = check_severity(model.severity(kw, n), id)?;
                    max = max.max(sev);
                    if set.len() <= MAX_STATES {
                        set.insert(sev.to_bits());
                    }
                }
                Ok((max, set.into_iter().map(f64::from_bits).collect()))
            })
            .collect::<Result<_>>()?;
        let max = parts.iter().map(|p| p.0).fold(0.0, f64::max);
        let mut distinct = std::collections::BTreeSet::new();
        for (_, v) in &parts {
            for s in v {
                if distinct.len() <= MAX_STATES {
                    distinct.insert(s.to_bits());
                }
            }
        }
        let steps = spec.settings.steps_per_period;
        let (severities, map) = if distinct.len() <= MAX_STATES {
            let mut v: Vec<f64> = distinct.into_iter().map(f64::from_bits).collect();
            if v.is_empty() {
                v.push(0.0);
            }
            v.sort_by(f64::total_cmp);
            (v.clone(), StateMap::Exact(v))
        } else {
            let levels = MAX_STATES;
            let v: Vec<f64> = (0..levels)
                .map(|i| max * i as f64 / (levels - 1) as f64)
                .collect();
            (v, StateMap::Uniform { max, levels })
        };
        let (nodes, table_error) = model.tabulate(&severities, steps)?;
        if nodes.len() != severities.len() {
            return Err(Error::Inconsistent(format!(
                "wear model returned {} stiffness tables for {} severities",
                nodes.len(),
                severities.len()
            )));
        }
        let quantisation = match map {
            StateMap::Exact(_) => 0.0,
            StateMap::Uniform { .. } => nodes
                .windows(2)
                .map(|w| {
                    w[0].values
                        .iter()
                        .zip(&w[1].values)
                        .map(|(a, b)| (a - b).abs())
                        .fold(0.0, f64::max)
                        / 2.0
                })
                .fold(0.0, f64::max),
        };
        Ok(WearStates {
            info: WearStatesInfo {
                model: model.describe(),
                states: nodes.len(),
                exact: matches!(map, StateMap::Exact(_)),
                max_severity: max,
                quantisation_error_kbar: quantisation,
                table_error_kbar: table_error,
            },
            tables: nodes,
            map,
        })
    }

    /// The state of a trajectory with wear `(k_w, N)`.
    pub fn index_of(&self, model: &dyn WearModel, kw: f64, cycles: f64, id: u64) -> Result<u32> {
        let sev = check_severity(model.severity(kw, cycles), id)?;
        let i = match &self.map {
            StateMap::Exact(v) => {
                v.binary_search_by(|probe| probe.total_cmp(&sev))
                    .map_err(|_| {
                        Error::Inconsistent(format!(
                            "severity {sev} of trajectory {id} was not seen by the wear-state scan"
                        ))
                    })?
            }
            StateMap::Uniform { max, levels } => {
                if *max > 0.0 {
                    ((sev / max * (*levels - 1) as f64).round() as usize).min(levels - 1)
                } else {
                    0
                }
            }
        };
        Ok(i as u32)
    }
}

/// A user-supplied stiffness (`--stiffness FILE`): one state, no wear.
#[derive(Debug, Clone)]
pub struct FixedStiffness {
    /// The series from the file.
    pub series: crate::fourier::FourierSeries,
}

impl WearModel for FixedStiffness {
    fn severity(&self, _kw: f64, _cycles: f64) -> f64 {
        0.0
    }

    fn tabulate(&self, severities: &[f64], steps: u32) -> Result<(Vec<PhaseTable>, f64)> {
        let n = StiffnessNodes::from_fn(steps, |y| self.series.eval(y))?;
        Ok((vec![n.into(); severities.len()], 0.0))
    }

    fn describe(&self) -> String {
        format!(
            "fixed stiffness from a Fourier file ({} harmonics, a0 = {})",
            self.series.harmonics, self.series.a0
        )
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::dynamics::{IntegrationSettings, StiffnessRepresentation, TrajectoryParams};
    use crate::ensemble::sample::Sample;
    use crate::ensemble::spec::StiffnessSource;
    use crate::ensemble::sweep::Sweep;

    /// A toy model with a known answer: kbar = 1 - severity (1 + 0.1 cos 2 pi Y), severity = k N.
    struct Linear;
    impl WearModel for Linear {
        fn severity(&self, kw: f64, cycles: f64) -> f64 {
            kw * cycles
        }
        fn tabulate(&self, sev: &[f64], steps: u32) -> Result<(Vec<PhaseTable>, f64)> {
            let v = sev
                .iter()
                .map(|s| {
                    StiffnessNodes::from_fn(steps, |y| {
                        1.0 - s * (1.0 + 0.1 * (std::f64::consts::TAU * y).cos())
                    })
                    .map(PhaseTable::from)
                })
                .collect::<Result<_>>()?;
            Ok((v, 1e-9))
        }
        fn describe(&self) -> String {
            "linear test model".into()
        }
    }

    fn spec() -> EnsembleSpec {
        let p = TrajectoryParams::study_light_load();
        EnsembleSpec {
            load_per_torque_nm: 0.0,
            fixed: [
                p.load, 0.0, 1e-9, p.omega, p.damping, p.backlash, p.fh, 0.0, 0.0, 0.0, 0.0, 0.0,
            ],
            psi_rad: 0.0,
            sweeps: vec![Sweep::parse("wear_cycles=0:1e7:11").unwrap()],
            samples: vec![],
            replicates: 1,
            seed: 1,
            settings: IntegrationSettings {
                steps_per_period: 16,
                ..IntegrationSettings::default()
            },
            stiffness: StiffnessSource::Gear {
                representation: StiffnessRepresentation::Fourier,
                harmonics: 10,
                model: crate::dynamics::ModelKind::Study,
            },
        }
    }

    #[test]
    fn sweeps_get_exact_states() {
        let s = spec();
        let w = WearStates::build(&s, &Linear).unwrap();
        assert_eq!(w.tables.len(), 11);
        assert!(w.info.exact);
        assert_eq!(w.info.quantisation_error_kbar, 0.0);
        assert!((w.info.max_severity - 1e-2).abs() < 1e-15);
        let i = w.index_of(&Linear, 1e-9, 5e6, 5).unwrap();
        assert_eq!(i, 5);
        assert!((w.tables[5].mean_mesh_stiffness() - (1.0 - 5e-3)).abs() < 1e-12);
    }

    #[test]
    fn monte_carlo_is_quantised_with_its_error_stated() {
        let mut s = spec();
        s.sweeps.clear();
        s.samples = vec![Sample::parse("wear_cycles=uniform:0:1e7").unwrap()];
        s.replicates = 5000;
        let w = WearStates::build(&s, &Linear).unwrap();
        assert_eq!(w.tables.len(), MAX_STATES);
        assert!(!w.info.exact);
        // Neighbouring states differ by max_sev/(L-1) * 1.1 at the node where cos = 1.
        let expected = w.info.max_severity / (MAX_STATES - 1) as f64 * 1.1 / 2.0;
        assert!(
            (w.info.quantisation_error_kbar - expected).abs()
                < 1e-12 * expected.max(1e-300) + 1e-15
        );
        // Every trajectory's state is within the stated error of its exact stiffness.
        for id in 0..200 {
            let n = s.values(id).unwrap()[Param::WearCycles.index()];
            let i = w.index_of(&Linear, 1e-9, n, id).unwrap() as usize;
            let exact = Linear.tabulate(&[1e-9 * n], 16).unwrap().0.remove(0);
            let err = exact
                .values
                .iter()
                .zip(&w.tables[i].values)
                .map(|(a, b)| (a - b).abs())
                .fold(0.0, f64::max);
            assert!(
                err <= w.info.quantisation_error_kbar * (1.0 + 1e-9),
                "{err}"
            );
        }
    }

    #[test]
    fn no_wear_variation_is_one_state() {
        let mut s = spec();
        s.sweeps = vec![Sweep::parse("load=0.02:0.1:50").unwrap()];
        let w = WearStates::build(&s, &Linear).unwrap();
        assert_eq!(w.tables.len(), 1);
    }
}
