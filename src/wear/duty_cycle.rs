//! Quasi-static wear over a duty cycle (`[duty_cycle]`, physics.md §10): a load spectrum of
//! bins, each a torque, a driven-gear speed, optionally an oil temperature, and a share of the
//! run's **load cycles** (driven-gear revolutions, the cycles the wear counts; not of time).
//!
//! At a fixed profile the wear is additive over the bins: the load shares of the worn mesh
//! curve are geometric (equal deflection of the pairs in contact, independent of the load), so
//! each bin's depth rate per cycle is [`WearRun::rates_for`] with its own pair (normal force
//! `T / r_b1`, its speeds) and its own `lambda` law (its speed and oil temperature give the
//! film); Archard's rate per cycle is linear in the force and does not depend on the speed.
//!
//! * `mixed`: the bins interleaved finely. The rate is the share-weighted sum of the bins'
//!   rates, and the run is [`super::adaptive_history`]'s adaptive Euler / Heun integration of
//!   that one rate. A single bin of share 1 is the constant-load run bit for bit; a bin of
//!   share 0 adds an exact zero.
//! * `sequence`: bin 1 for its cycles, then bin 2, ..., the sequence repeated `repeat` times
//!   (each pass `cycles / repeat`). The rate jumps at every bin boundary, so the step control
//!   lands on each boundary as on a report point. Within a pass it differs from `mixed`: it
//!   has the wear of the bins run so far (after bin 1 of a 50/50 spectrum, only bin 1's).
//!   At the end of a pass, under Archard, the two agree: each bin's rate is its torque times
//!   one function of the profile, so the wear depends only on `integral T dN`. Under the
//!   `lambda` law the bins' rates differ in shape along the path (the film follows each
//!   bin's load and speed) and the order leaves a (small) difference at the end.
//!
//! The step control is the constant-load run's, its tolerance floor the static mesh deflection
//! of the cycle-weighted mean normal force `sum share_i F_i / K_m0`.
//!
//! Each bin's share of the wear is its part of the summed depth increments of both flanks'
//! nodes (the Heun mean of its rates over each step).
//!
//! The bins may come from a file ([`super::duty_cycle_csv`]: a table, or a time series binned
//! by time at level).
//!
//! The dynamic loop over a duty cycle is `wear::dynamic::duty` (every bin's dynamics in one
//! ensemble per step); `gearwear runup` ramps one speed (`response::runup`). Not yet: the duty
//! cycle in scenario ensembles.

use super::adaptive_history::{run_adaptive_with, Rated};
use super::law::LambdaLaw;
use super::{check_cycles, WearHistory, WearRun};
use crate::config::{Config, DutyBinConfig, DutyCycleConfig, DutyCycleMode};
use crate::error::{Error, Result};
use crate::gear::GearPair;
use serde::Serialize;

/// The configuration of one bin: `config` at the bin's torque, speed and oil temperature,
/// without the duty cycle. `i` is the bin's index from 0 (for the error's key).
pub fn bin_config(config: &Config, bin: &DutyBinConfig, i: usize) -> Result<Config> {
    let mut c = config.clone();
    c.duty_cycle = None;
    c.operating.torque_nm = bin.torque_nm;
    c.operating.driven_speed_rpm = bin.driven_speed_rpm;
    if let (Some(t), Some(l)) = (bin.oil_temperature_c, c.lubricant.as_mut()) {
        l.oil_temperature_c = t;
        crate::lubrication::validate_config(&c).map_err(|e| match e {
            Error::InvalidInput { value, allowed, .. } => Error::InvalidInput {
                field: format!("duty_cycle.bin[{}].oil_temperature_c", i + 1),
                value,
                allowed,
            },
            other => other,
        })?;
    }
    Ok(c)
}

/// What a bin's wear rate takes: its pair and its wear law (`None`: Archard).
#[derive(Debug, Clone)]
struct BinTerms {
    pair: GearPair,
    law: Option<LambdaLaw>,
}

/// One bin of the result.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct DutyBinReport {
    /// Torque on the driving gear, N m.
    pub torque_nm: f64,
    /// Driven-gear speed, rpm.
    pub driven_speed_rpm: f64,
    /// Oil temperature, degC (`None`, omitted: `[lubricant]`'s, or no lubricant).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub oil_temperature_c: Option<f64>,
    /// Share of the run's load cycles.
    pub share: f64,
    /// Load cycles (driven-gear revolutions) run at this bin in all.
    pub cycles: f64,
    /// Share of the wear: its part of the summed depth increments of both flanks' nodes.
    pub wear_share: f64,
}

/// A quasi-static wear run over a duty cycle.
#[derive(Debug, Clone, Serialize)]
pub struct DutyCycleWear {
    /// `mixed` or `sequence`.
    pub mode: DutyCycleMode,
    /// Passes of the sequence (1 for `mixed`).
    pub repeat: u64,
    /// Total load cycles of the run.
    pub cycles: f64,
    /// The bins, in the configured order.
    pub bins: Vec<DutyBinReport>,
    /// The classes of a binned time series (`[duty_cycle] csv` with `time_s`), ascending in
    /// torque then speed, one per bin.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub classes: Option<Vec<super::duty_cycle_csv::LevelClass>>,
    /// The run (snapshots at the report points, the step control).
    pub history: WearHistory,
}

/// The run's total cycles: the bins' own (`repeat` times the sum of their `cycles`) when they
/// give cycles, else `cycles` (the command line's) or `[wear] cycles`. A `cycles` that
/// disagrees with the bins' own is an error.
pub fn total_cycles(config: &Config, duty: &DutyCycleConfig, cycles: Option<f64>) -> Result<f64> {
    match (duty.total_cycles(), cycles) {
        (Some(own), Some(n)) if (n - own).abs() > 1e-12 * own => Err(Error::invalid(
            "--cycles",
            n,
            format!("{own:e} (the [[duty_cycle.bin]] cycles x repeat), or leave --cycles out"),
        )),
        (Some(own), _) => check_cycles("duty_cycle.bin[*].cycles", own),
        (None, Some(n)) => check_cycles("--cycles", n),
        (None, None) => check_cycles("wear.cycles", config.wear.cycles),
    }
}

/// The `sequence` segments over `cycles`: `(end cycles, bin index)`, ascending, zero-length
/// bins left out, the last ending on `cycles` exactly.
pub(crate) fn sequence_segments(shares: &[f64], repeat: u64, cycles: f64) -> Vec<(f64, usize)> {
    let pass = cycles / repeat as f64;
    let mut out: Vec<(f64, usize)> = Vec::new();
    for r in 0..repeat {
        let mut cum = 0.0;
        for (i, &s) in shares.iter().enumerate() {
            cum += s;
            // Clamped: `repeat x (cycles / repeat)` may pass `cycles` by a rounding.
            let end = ((r as f64 + cum.min(1.0)) * pass).min(cycles);
            let after = match out.last() {
                Some(l) => end > l.0,
                None => true,
            };
            if s > 0.0 && after {
                out.push((end, i));
            }
        }
    }
    match out.last_mut() {
        Some(l) => l.0 = cycles,
        None => out.push((cycles, 0)),
    }
    out
}

/// Run `config`'s duty cycle with the adaptive step (`wear_tol`, report points `report_at`,
/// `check`: the quarter-tolerance rerun; as [`super::adaptive_history::run_history_adaptive`]).
/// `cycles`: see [`total_cycles`]. An error when the configuration has no `[duty_cycle]`.
pub fn run_duty_cycle(
    config: &Config,
    cycles: Option<f64>,
    report_at: &[f64],
    wear_tol: f64,
    check: bool,
) -> Result<DutyCycleWear> {
    let (resolved, classes) = super::duty_cycle_csv::resolve(config)?;
    let config = &resolved;
    let duty = config
        .duty_cycle
        .as_ref()
        .ok_or_else(|| Error::invalid("duty_cycle", "absent", "a [duty_cycle] section"))?;
    crate::config::Section::validate(duty, "duty_cycle")?;
    let n = total_cycles(config, duty, cycles)?;
    let shares = duty.shares();
    let terms: Vec<BinTerms> = duty
        .bin
        .iter()
        .enumerate()
        .map(|(i, b)| {
            let c = bin_config(config, b, i)?;
            Ok(BinTerms {
                pair: GearPair::new(&c)?,
                law: LambdaLaw::from_config(&c)?,
            })
        })
        .collect::<Result<_>>()?;
    // The tolerance's floor takes the cycle-weighted mean normal force (0 + 1 x F for one bin:
    // the constant-load run's floor exactly).
    let mut floor_force_n = 0.0;
    for (t, &w) in terms.iter().zip(&shares) {
        floor_force_n += w * t.pair.normal_force_n;
    }
    let floor = Some(floor_force_n);
    let nodes_sum = |r: &(Vec<f64>, Vec<f64>)| r.0.iter().chain(&r.1).sum::<f64>();
    let (history, parts) = match duty.mode {
        DutyCycleMode::Mixed => {
            let rate = |run: &WearRun, _: usize| {
                let shares_at = run.load_shares();
                let m = shares_at.len();
                let mut sum = (vec![0.0; m], vec![0.0; m]);
                let mut parts = Vec::with_capacity(terms.len());
                for (t, &w) in terms.iter().zip(&shares) {
                    let r = run.rates_for(&shares_at, &t.pair, t.law.as_ref());
                    for (acc, x) in sum.0.iter_mut().zip(&r.0) {
                        *acc += w * x;
                    }
                    for (acc, x) in sum.1.iter_mut().zip(&r.1) {
                        *acc += w * x;
                    }
                    parts.push(w * nodes_sum(&r));
                }
                Rated { rates: sum, parts }
            };
            run_adaptive_with(config, n, report_at, wear_tol, check, floor, &[], &rate)?
        }
        DutyCycleMode::Sequence => {
            let segs = sequence_segments(&shares, duty.repeat, n);
            let ends: Vec<f64> = segs.iter().map(|s| s.0).collect();
            let rate = |run: &WearRun, k: usize| {
                let bin = segs[k.min(segs.len() - 1)].1;
                let t = &terms[bin];
                let r = run.rates_for(&run.load_shares(), &t.pair, t.law.as_ref());
                let mut parts = vec![0.0; terms.len()];
                parts[bin] = nodes_sum(&r);
                Rated { rates: r, parts }
            };
            run_adaptive_with(config, n, report_at, wear_tol, check, floor, &ends, &rate)?
        }
    };
    let total: f64 = parts.iter().sum();
    let bins = duty
        .bin
        .iter()
        .zip(&shares)
        .enumerate()
        .map(|(i, (b, &s))| DutyBinReport {
            torque_nm: b.torque_nm,
            driven_speed_rpm: b.driven_speed_rpm,
            oil_temperature_c: b.oil_temperature_c,
            share: s,
            cycles: s * n,
            wear_share: if total > 0.0 {
                parts.get(i).copied().unwrap_or(0.0) / total
            } else {
                0.0
            },
        })
        .collect();
    Ok(DutyCycleWear {
        mode: duty.mode,
        repeat: duty.repeat,
        cycles: n,
        bins,
        classes,
        history,
    })
}

/// The spectrum's equivalent single torque: the constant torque at the `[operating]` speed
/// and oil temperature that gives the same largest depth (of both flanks, over the nodes) at
/// the end of the same number of cycles, under the same adaptive step control.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EquivalentTorque {
    /// The equivalent torque, N m.
    pub torque_nm: f64,
    /// The measure matched.
    pub measure: String,
    /// The duty cycle's largest depth at the end, um (the target).
    pub largest_depth_um: f64,
    /// The constant run's largest depth at `torque_nm` over the target, minus 1.
    pub relative_mismatch: f64,
    /// The cycle-weighted mean torque `sum share_i T_i`, N m (the search's start; under
    /// Archard the answer: the wear depends only on `integral T dN`).
    pub mean_torque_nm: f64,
    /// The speed of the constant run, rpm (`[operating] driven_speed_rpm`).
    pub driven_speed_rpm: f64,
    /// Constant-load runs taken.
    pub evaluations: usize,
}

/// Largest depth of both flanks at the end of `h`, m.
fn final_largest_depth_m(h: &WearHistory) -> f64 {
    h.snapshots.last().map_or(0.0, |s| {
        s.state
            .driving_depth_m
            .iter()
            .chain(&s.state.driven_depth_m)
            .copied()
            .fold(0.0, f64::max)
    })
}

/// [`EquivalentTorque`] of the run `duty` of `config`'s duty cycle at `wear_tol`: a bracket
/// from the cycle-weighted mean torque (steps of x1.25), then the Illinois-safeguarded secant
/// to 1e-7 of the depth (or a bracket of 1e-10 of the torque, the adaptive run's depth being
/// piecewise smooth in the torque: the mismatch left is reported).
pub fn equivalent_torque(
    config: &Config,
    duty: &DutyCycleWear,
    wear_tol: f64,
) -> Result<EquivalentTorque> {
    let target = final_largest_depth_m(&duty.history);
    let mean: f64 = duty.bins.iter().map(|b| b.share * b.torque_nm).sum();
    let mut evaluations = 0;
    let mut constant = |t: f64| -> Result<f64> {
        if !(1e-6..=1e7).contains(&t) {
            return Err(Error::Numerical(format!(
                "equivalent torque: the search left [1e-6, 1e7] N m (at {t:e} N m)"
            )));
        }
        let mut c = config.clone();
        c.duty_cycle = None;
        c.operating.torque_nm = t;
        evaluations += 1;
        let h =
            super::adaptive_history::run_history_adaptive(&c, duty.cycles, &[], wear_tol, false)?;
        Ok(final_largest_depth_m(&h) - target)
    };
    let done = |t: f64, f: f64, evaluations: usize| EquivalentTorque {
        torque_nm: t,
        measure: "largest depth of both flanks at the end of the run".into(),
        largest_depth_um: 1e6 * target,
        relative_mismatch: if target > 0.0 { f / target } else { 0.0 },
        mean_torque_nm: mean,
        driven_speed_rpm: config.operating.driven_speed_rpm,
        evaluations,
    };
    if target <= 0.0 {
        return Ok(done(0.0, 0.0, 0));
    }
    let (mut a, mut fa) = (mean, constant(mean)?);
    if fa == 0.0 {
        return Ok(done(a, fa, evaluations));
    }
    let grow = if fa < 0.0 { 1.25 } else { 0.8 };
    let (mut b, mut fb) = (a * grow, constant(a * grow)?);
    let mut tries = 0;
    while fa.signum() == fb.signum() && fb != 0.0 {
        (a, fa) = (b, fb);
        b *= grow;
        fb = constant(b)?;
        tries += 1;
        if tries > 60 {
            return Err(Error::Numerical(
                "equivalent torque: no bracket in 60 steps".into(),
            ));
        }
    }
    let mut side = 0i32;
    for _ in 0..100 {
        if fb.abs() <= 1e-7 * target || (b - a).abs() <= 1e-10 * b.abs().max(a.abs()) {
            break;
        }
        let t = b - fb * (b - a) / (fb - fa);
        let t = if t > a.min(b) && t < a.max(b) {
            t
        } else {
            0.5 * (a + b)
        };
        let ft = constant(t)?;
        if ft.signum() == fb.signum() {
            (b, fb) = (t, ft);
            if side == 1 {
                fa *= 0.5;
            }
            side = 1;
        } else {
            (a, fa) = (b, fb);
            (b, fb) = (t, ft);
            side = -1;
        }
    }
    let (t, f) = if fa.abs() < fb.abs() {
        (a, fa)
    } else {
        (b, fb)
    };
    Ok(done(t, f, evaluations))
}
