//! Scenario ensembles over a duty cycle (`wear --dynamic --scenarios N` with `[duty_cycle]`,
//! issue 22): every scenario is the wear–dynamics loop over its own sampled spectrum
//! ([`crate::wear::dynamic::duty`]), the probabilities of each bin's regime against cycles
//! as the constant-load ensembles report them ([`super::adaptive::grid`],
//! [`super::adaptive::at_cycles`], [`super::statistics`]).
//!
//! **Sampled inputs** (`--sample NAME=DIST`, drawn from the counter-based Philox streams of
//! [`crate::ensemble::rng`], so scenario `i` is the same whatever the run's size):
//! - `duty_torque_scale`: one factor `a` per scenario on every bin's torque (`T_i a`): the
//!   measured collective's level is uncertain as a whole (a calibration, an application
//!   factor), its shape is kept;
//! - `duty_speed_scale`: one factor `b` per scenario on every bin's speed (`n_i b`);
//! - `duty_share_scale`: one factor `c_i` per scenario **and bin**, the shares renormalised:
//!   `s_i' = s_i c_i / sum_k s_k c_k`. With a lognormal `c_i` this is the logistic-normal
//!   composition (Aitchison, *The Statistical Analysis of Compositional Data*, 1986, ch. 6):
//!   its median composition is the configured spectrum, a zero share stays zero, and a sigma
//!   of 0 is the configured spectrum exactly. A Dirichlet would need a concentration
//!   parameter with no zero-spread limit and gamma draws the streams do not have. Equal
//!   factors in every bin (a zero spread) leave the shares as configured, bit for bit;
//! - `wear_coefficient`: as in the constant-load ensembles (the same stream, so scenario `i`
//!   has the same `k_w` there).
//!
//! A scale is `lognormal:MEDIAN:SIGMA` or `uniform:LO:HI` (a factor must be > 0: a normal has
//! mass below 0), within [`SCALE_RANGE`]. A scaled bin is checked as a configured one
//! (`duty_cycle.bin[i]`, its `F_m`, `w_h` in the model's range); the error names the
//! scenario and its draws.
//!
//! **Running.** The scenarios are independent loops (each its own profile and bins), run in
//! parallel on the CPU, each one ensemble solve of its bins per evaluation on the backend
//! given. A scenario with no sampled input is the unsampled duty-cycle run bit for bit
//! (tests/suite/spectrum_scenarios.rs). There is no checkpoint: a killed run is rerun.

use super::adaptive::{at_cycles, grid, INTERPOLATION};
use super::{statistics, BlockStatistics};
use crate::backend::Backend;
use crate::config::{Config, DutyCycleMode};
use crate::ensemble::rng::Stream;
use crate::ensemble::sample::{Distribution, Sample};
use crate::error::{Error, Result};
use crate::io::csv::{Cell, CsvTable};
use crate::wear::dynamic::adaptive::{max_depth_m, AdaptiveSpec, Transition};
use crate::wear::dynamic::duty::{duty_bins, segments, DutyLoop, DutyRun};
use crate::wear::dynamic::{block_settings, check_params, class_label, DynamicWearSpec, WearLoop};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

/// `--sample` name of the torque factor.
pub const TORQUE_SCALE: &str = "duty_torque_scale";
/// `--sample` name of the speed factor.
pub const SPEED_SCALE: &str = "duty_speed_scale";
/// `--sample` name of the per-bin share factors.
pub const SHARE_SCALE: &str = "duty_share_scale";
/// The range of a scale factor's distribution (its `uniform` ends, its lognormal median).
pub const SCALE_RANGE: (f64, f64) = (1e-3, 1e3);
/// Largest lognormal sigma of a scale factor.
pub const MAX_SCALE_SIGMA: f64 = 3.0;
/// Most bins a `duty_share_scale` samples (one stream per bin).
pub const MAX_SHARE_BINS: usize = 4096;
/// The format tag of `summary.json`.
pub const FORMAT: &str = "gearwear-spectrum-scenarios-1";
/// The files a run writes into its `--out`.
pub const FILES: [&str; 5] = [
    "summary.json",
    "scenarios.csv",
    "trajectories.csv",
    "transitions.csv",
    "probabilities.csv",
];

/// Stream words of the scale factors (above every [`Param::stream_word`]; a bin adds its index).
const TORQUE_WORD: u32 = 0x4454_0000;
const SPEED_WORD: u32 = 0x4453_0000;
const SHARE_WORD: u32 = 0x4452_0000;

/// What a spectrum ensemble samples.
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct SpectrumSampling {
    /// `duty_torque_scale`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub torque_scale: Option<Distribution>,
    /// `duty_speed_scale`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_scale: Option<Distribution>,
    /// `duty_share_scale`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub share_scale: Option<Distribution>,
    /// `wear_coefficient`, m^2/N.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub wear_coefficient: Option<Sample>,
}

impl SpectrumSampling {
    /// Parse the `NAME=DIST` texts; `field` names them in errors (`--sample`, or the Python
    /// keyword).
    pub fn parse(texts: &[String], field: &str) -> Result<SpectrumSampling> {
        let mut s = SpectrumSampling::default();
        for t in texts {
            let (name, rest) = t.split_once('=').ok_or_else(|| {
                Error::invalid(field, format!("`{t}`"), "NAME=DIST (missing `=`)")
            })?;
            let slot = match name.trim() {
                TORQUE_SCALE => &mut s.torque_scale,
                SPEED_SCALE => &mut s.speed_scale,
                SHARE_SCALE => &mut s.share_scale,
                "wear_coefficient" => {
                    if s.wear_coefficient.is_some() {
                        return Err(repeated(field, name));
                    }
                    s.wear_coefficient = Some(Sample::parse_as(t, field)?);
                    continue;
                }
                other => {
                    return Err(Error::invalid(
                        field,
                        format!("`{other}`"),
                        format!(
                            "with a [duty_cycle]: one of {TORQUE_SCALE}, {SPEED_SCALE}, \
                             {SHARE_SCALE}, wear_coefficient"
                        ),
                    ))
                }
            };
            if slot.is_some() {
                return Err(repeated(field, name));
            }
            *slot = Some(parse_scale(name.trim(), rest, field)?);
        }
        Ok(s)
    }

    /// The texts of the samples, as given (for the summary).
    pub fn texts(&self) -> Vec<String> {
        let mut v = Vec::new();
        for (n, d) in [
            (TORQUE_SCALE, &self.torque_scale),
            (SPEED_SCALE, &self.speed_scale),
            (SHARE_SCALE, &self.share_scale),
        ] {
            match d {
                Some(Distribution::Lognormal { median, sigma }) => {
                    v.push(format!("{n}=lognormal:{median}:{sigma}"))
                }
                Some(Distribution::Uniform { lo, hi }) => v.push(format!("{n}=uniform:{lo}:{hi}")),
                _ => {}
            }
        }
        if let Some(k) = &self.wear_coefficient {
            v.push(k.to_string());
        }
        v
    }
}

fn repeated(field: &str, name: &str) -> Error {
    Error::invalid(
        field,
        format!("`{name}` twice"),
        "each sampled name at most once",
    )
}

/// A scale's distribution from `DIST` (`lognormal:MEDIAN:SIGMA` or `uniform:LO:HI`).
fn parse_scale(name: &str, rest: &str, field: &str) -> Result<Distribution> {
    let (lo, hi) = SCALE_RANGE;
    let what = format!("{field} {name}");
    let parts: Vec<&str> = rest.split(':').map(str::trim).collect();
    let shape = format!(
        "lognormal:MEDIAN:SIGMA (MEDIAN in [{lo}, {hi}], SIGMA in [0, {MAX_SCALE_SIGMA}]) or \
         uniform:LO:HI ({lo} <= LO <= HI <= {hi}); a scale factor is > 0, so no normal"
    );
    if parts.len() != 3 {
        return Err(Error::invalid(what, format!("`{rest}`"), shape));
    }
    let num = |s: &str| s.parse::<f64>().ok().filter(|v| v.is_finite());
    let (Some(a), Some(b)) = (num(parts[1]), num(parts[2])) else {
        return Err(Error::invalid(what, format!("`{rest}`"), shape));
    };
    let ok = |v: f64| (lo..=hi).contains(&v);
    match parts[0] {
        "lognormal" if ok(a) && (0.0..=MAX_SCALE_SIGMA).contains(&b) => {
            Ok(Distribution::Lognormal {
                median: a,
                sigma: b,
            })
        }
        "uniform" if ok(a) && ok(b) && a <= b => Ok(Distribution::Uniform { lo: a, hi: b }),
        _ => Err(Error::invalid(what, format!("`{rest}`"), shape)),
    }
}

/// One draw of a scale from `stream` (its block 0; no redraws: the range is a support).
fn draw_scale(d: &Distribution, stream: &Stream) -> f64 {
    match *d {
        Distribution::Lognormal { median, sigma: 0.0 } => median,
        Distribution::Lognormal { median, sigma } => {
            (median.ln() + sigma * stream.standard_normal(0)).exp()
        }
        Distribution::Uniform { lo, hi } => {
            let u = stream.uniform_pair(0)[0];
            (lo + (hi - lo) * u).clamp(lo, hi)
        }
        // Not parsed for a scale.
        _ => 1.0,
    }
}

/// One scenario's sampled spectrum.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpectrumScenario {
    /// Its id.
    pub scenario: u64,
    /// Its factor on every bin's torque (1 unsampled).
    pub torque_scale: f64,
    /// Its factor on every bin's speed (1 unsampled).
    pub speed_scale: f64,
    /// Its factor on each bin's share before the renormalisation (1 unsampled).
    pub share_scales: Vec<f64>,
    /// Its shares of the load cycles.
    pub shares: Vec<f64>,
    /// Its wear coefficient, m^2/N.
    pub wear_coefficient_m2_per_n: f64,
}

impl SpectrumScenario {
    /// Scenario `id` of `config`'s (resolved) duty cycle under `seed`.
    pub fn draw(
        config: &Config,
        sampling: &SpectrumSampling,
        seed: u64,
        id: u64,
    ) -> Result<SpectrumScenario> {
        let duty = config
            .duty_cycle
            .as_ref()
            .ok_or_else(|| Error::invalid("duty_cycle", "absent", "a [duty_cycle] section"))?;
        let base = duty.shares();
        let scale = |d: &Option<Distribution>, word: u32| {
            d.as_ref()
                .map_or(1.0, |d| draw_scale(d, &Stream::new(seed, id, word)))
        };
        if sampling.share_scale.is_some() && base.len() > MAX_SHARE_BINS {
            return Err(Error::invalid(
                format!("--sample {SHARE_SCALE}"),
                format!("{} bins", base.len()),
                format!("a duty cycle of at most {MAX_SHARE_BINS} bins"),
            ));
        }
        let share_scales: Vec<f64> = (0..base.len())
            .map(|j| scale(&sampling.share_scale, SHARE_WORD + j as u32))
            .collect();
        let shares = if share_scales.iter().all(|&c| c == share_scales[0]) {
            base
        } else {
            let total: f64 = base.iter().zip(&share_scales).map(|(s, c)| s * c).sum();
            base.iter()
                .zip(&share_scales)
                .map(|(s, c)| s * c / total)
                .collect()
        };
        let kw = match &sampling.wear_coefficient {
            Some(k) => k.draw(seed, id)?,
            None => config.wear.wear_coefficient_m2_per_n,
        };
        Ok(SpectrumScenario {
            scenario: id,
            torque_scale: scale(&sampling.torque_scale, TORQUE_WORD),
            speed_scale: scale(&sampling.speed_scale, SPEED_WORD),
            share_scales,
            shares,
            wear_coefficient_m2_per_n: kw,
        })
    }

    /// `config` with this scenario's spectrum (torques, speeds and shares; a spectrum given
    /// by `cycles` becomes shares, the run's length is the caller's).
    pub fn config(&self, config: &Config) -> Config {
        let mut c = config.clone();
        if let Some(d) = c.duty_cycle.as_mut() {
            let sampled_shares = self.share_scales.iter().any(|&s| s != self.share_scales[0]);
            for (b, &s) in d.bin.iter_mut().zip(&self.shares) {
                b.torque_nm *= self.torque_scale;
                b.driven_speed_rpm *= self.speed_scale;
                if sampled_shares {
                    (b.share, b.cycles) = (Some(s), None);
                }
            }
        }
        c
    }

    /// What it draws, in words (for its errors).
    fn described(&self) -> String {
        format!(
            "scenario {} ({TORQUE_SCALE} = {}, {SPEED_SCALE} = {}, shares {:?})",
            self.scenario, self.torque_scale, self.speed_scale, self.shares
        )
    }
}

/// What a spectrum ensemble runs besides the loop's [`DynamicWearSpec`] and [`AdaptiveSpec`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpectrumScenarioSpec {
    /// Scenarios.
    pub scenarios: usize,
    /// Seed of the random streams.
    pub seed: u64,
    /// What is sampled.
    pub sampling: SpectrumSampling,
    /// The dynamic-factor threshold of the exceedance probability.
    pub dynamic_factor_threshold: f64,
}

/// One bin's probabilities against cycles.
#[derive(Debug, Clone, Serialize)]
pub struct SpectrumBinStatistics {
    /// Its configured torque, N m.
    pub torque_nm: f64,
    /// Its configured speed, rpm.
    pub driven_speed_rpm: f64,
    /// Its configured share.
    pub share: f64,
    /// At the grid's cycles ([`grid`]), over the scenarios.
    pub grid: Vec<BlockStatistics>,
}

/// One scenario's outcome.
#[derive(Debug, Clone, Serialize)]
pub struct SpectrumScenarioOutcome {
    /// Its draws.
    pub sampled: SpectrumScenario,
    /// Accepted, rejected steps and evaluations.
    pub stats: crate::wear::control::StepStats,
    /// Each bin's class at the end.
    pub final_classes: Vec<String>,
    /// Each bin's located transitions (bands merged).
    pub transitions: Vec<Vec<Transition>>,
    /// Its largest depth at the end, um.
    pub largest_depth_um: f64,
}

/// What a spectrum ensemble reports.
#[derive(Debug, Clone, Serialize)]
pub struct SpectrumScenarioResult {
    /// [`FORMAT`].
    pub format: String,
    /// The specification.
    pub spec: SpectrumScenarioSpec,
    /// The samples in words.
    pub samples: Vec<String>,
    /// `mixed` or `sequence`.
    pub mode: DutyCycleMode,
    /// Passes of a sequence.
    pub repeat: u64,
    /// The run's cycles.
    pub cycles: f64,
    /// Per bin, the probabilities against cycles.
    pub bins: Vec<SpectrumBinStatistics>,
    /// How the grid's values come from the accepted steps.
    pub interpolation: String,
    /// Per scenario.
    pub scenarios: Vec<SpectrumScenarioOutcome>,
    /// Each scenario's loop (per bin records and transitions).
    #[serde(skip)]
    pub runs: Vec<DutyRun>,
}

/// Draw every scenario (an error names the first one whose spectrum is refused).
pub fn draw_all(
    config: &Config,
    spec: &DynamicWearSpec,
    ss: &SpectrumScenarioSpec,
) -> Result<Vec<SpectrumScenario>> {
    if !(1..=super::MAX_SCENARIOS).contains(&ss.scenarios) {
        return Err(Error::invalid(
            "--scenarios",
            ss.scenarios,
            format!("integer in [1, {}]", super::MAX_SCENARIOS),
        ));
    }
    if !(ss.dynamic_factor_threshold.is_finite() && ss.dynamic_factor_threshold > 0.0) {
        return Err(Error::invalid(
            "--dynamic-factor-threshold",
            ss.dynamic_factor_threshold,
            "> 0",
        ));
    }
    (0..ss.scenarios as u64)
        .map(|id| {
            let sc = SpectrumScenario::draw(config, &ss.sampling, ss.seed, id)?;
            duty_bins(&sc.config(config), &spec.params).map_err(|e| named(&sc, e))?;
            Ok(sc)
        })
        .collect()
}

/// `e` with the scenario that met it named.
fn named(sc: &SpectrumScenario, e: Error) -> Error {
    match e {
        Error::InvalidInput {
            field,
            value,
            allowed,
        } => Error::InvalidInput {
            field: format!("{}: {field}", sc.described()),
            value,
            allowed,
        },
        Error::Numerical(m) => Error::Numerical(format!("{}: {m}", sc.described())),
        other => other,
    }
}

/// Run the ensemble (see the module documentation) on `backend`.
pub fn run(
    config: &Config,
    spec: &DynamicWearSpec,
    a: AdaptiveSpec,
    ss: &SpectrumScenarioSpec,
    backend: &dyn Backend,
) -> Result<SpectrumScenarioResult> {
    let settings = block_settings(&spec.settings, spec.series_periods);
    check_params(&spec.params, &settings)?;
    AdaptiveSpec::new(a.wear_tol, a.regime_resolution)?;
    super::super::dynamic::check_blocks(spec.cycles, Some(1), None)?;
    let duty = config
        .duty_cycle
        .clone()
        .ok_or_else(|| Error::invalid("duty_cycle", "absent", "a [duty_cycle] section"))?;
    let drawn = draw_all(config, spec, ss)?;
    let mut plain = config.clone();
    plain.duty_cycle = None;
    let lp = WearLoop::new(&plain)?;
    let runs: Vec<DutyRun> = drawn
        .par_iter()
        .map(|sc| {
            let bins = duty_bins(&sc.config(config), &spec.params)?;
            let shares: Vec<f64> = bins.iter().map(|b| b.share).collect();
            DutyLoop {
                lp: &lp,
                bins: &bins,
                segments: segments(duty.mode, duty.repeat, &shares, spec.cycles),
                psi_rad: spec.psi_rad,
                settings: &settings,
                backend,
                kw: sc.wear_coefficient_m2_per_n,
                cycles: spec.cycles,
                spec: a,
                exact_every: spec.exact_every,
            }
            .run()
            .map_err(|e| named(sc, e))
        })
        .collect::<Result<_>>()?;
    let shares = duty.shares();
    let bins = duty
        .bin
        .iter()
        .enumerate()
        .map(|(i, b)| SpectrumBinStatistics {
            torque_nm: b.torque_nm,
            driven_speed_rpm: b.driven_speed_rpm,
            share: shares[i],
            grid: bin_grid(&runs, i, spec.cycles, ss.dynamic_factor_threshold),
        })
        .collect();
    let scenarios = drawn
        .into_iter()
        .zip(&runs)
        .map(|(sampled, r)| SpectrumScenarioOutcome {
            sampled,
            stats: r.stats.clone(),
            final_classes: r
                .records
                .iter()
                .map(|rec| {
                    let l = rec.last().expect("the unworn profile's record");
                    class_label(&l.class, l.period)
                })
                .collect(),
            transitions: r.transitions.clone(),
            largest_depth_um: 1e6 * max_depth_m(&r.state),
        })
        .collect();
    Ok(SpectrumScenarioResult {
        format: FORMAT.into(),
        spec: ss.clone(),
        samples: ss.sampling.texts(),
        mode: duty.mode,
        repeat: duty.repeat,
        cycles: spec.cycles,
        bins,
        interpolation: INTERPOLATION.into(),
        scenarios,
        runs,
    })
}

/// Bin `i`'s statistics over the scenarios at every grid point.
fn bin_grid(runs: &[DutyRun], i: usize, cycles: f64, threshold: f64) -> Vec<BlockStatistics> {
    grid(cycles)
        .into_iter()
        .map(|c| {
            let at: Vec<_> = runs
                .iter()
                .map(|r| at_cycles(&r.records[i], &r.located[i], c))
                .collect();
            let mut s = statistics(&at, threshold);
            s.cycles = c;
            s
        })
        .collect()
}

/// Check everything (`spec.adaptive` must be set), claim `out` (`force`: replace what is there), run on `backend` and write
/// the files ([`FILES`]); what `gearwear wear --dynamic --scenarios` runs with a duty cycle.
pub fn run_to_dir(
    config: &Config,
    spec: &DynamicWearSpec,
    ss: &SpectrumScenarioSpec,
    backend: &dyn Backend,
    out: &Path,
    force: bool,
) -> Result<SpectrumScenarioResult> {
    let a = spec.adaptive.ok_or_else(|| {
        Error::invalid(
            "--blocks",
            spec.blocks,
            "absent with --scenarios over a [duty_cycle] (a spectrum ensemble takes the \
             adaptive step)",
        )
    })?;
    // Every draw is checked before --out is claimed (a refused run leaves nothing there).
    draw_all(config, spec, ss)?;
    let _dir =
        crate::io::outdir::OutputDir::for_files(out, "wear-spectrum-scenarios", force, &FILES)?;
    let r = run(config, spec, a, ss, backend)?;
    write(out, &r)?;
    Ok(r)
}

/// Write the run's files into `dir` (each atomically).
pub fn write(dir: &Path, r: &SpectrumScenarioResult) -> Result<()> {
    let nb = r.bins.len();
    let mut head: Vec<String> = ["scenario", "torque_scale", "speed_scale"]
        .map(String::from)
        .to_vec();
    head.push("wear_coefficient_m2_per_n".into());
    head.extend((1..=nb).map(|i| format!("share_bin{i}")));
    head.extend((1..=nb).map(|i| format!("final_class_bin{i}")));
    head.extend(["accepted_steps", "largest_depth_um"].map(String::from));
    let mut t = CsvTable::new(&head);
    for s in &r.scenarios {
        let mut row: Vec<Cell> = vec![
            Cell::Int(s.sampled.scenario as i64),
            s.sampled.torque_scale.into(),
            s.sampled.speed_scale.into(),
            s.sampled.wear_coefficient_m2_per_n.into(),
        ];
        row.extend(s.sampled.shares.iter().map(|&v| Cell::Num(v)));
        row.extend(s.final_classes.iter().map(|c| Cell::Text(c.clone())));
        row.extend([s.stats.accepted.into(), s.largest_depth_um.into()]);
        t.push(row);
    }
    t.write(&dir.join("scenarios.csv"))?;
    write_trajectories(dir, r)?;
    write_transitions(dir, r)?;
    write_probabilities(dir, r)?;
    crate::io::write_json_atomic(&dir.join("summary.json"), r)
}

fn write_trajectories(dir: &Path, r: &SpectrumScenarioResult) -> Result<()> {
    let mut t = CsvTable::new(&[
        "scenario",
        "bin",
        "step",
        "cycles",
        "class",
        "dynamic_factor",
        "contact_loss_fraction",
        "ste_peak_to_peak_um",
        "stiffness_reduction_percent",
        "max_wear_depth_um",
    ]);
    for (s, run) in r.scenarios.iter().zip(&r.runs) {
        for (i, recs) in run.records.iter().enumerate() {
            for (k, b) in recs.iter().enumerate() {
                t.push(vec![
                    Cell::Int(s.sampled.scenario as i64),
                    (i + 1).into(),
                    k.into(),
                    b.cycles.into(),
                    class_label(&b.class, b.period).into(),
                    b.dynamic_factor.into(),
                    b.contact_loss_fraction.into(),
                    b.ste_peak_to_peak_um.into(),
                    b.stiffness_reduction_percent.into(),
                    b.max_wear_depth_um.into(),
                ]);
            }
        }
    }
    t.write(&dir.join("trajectories.csv"))
}

fn write_transitions(dir: &Path, r: &SpectrumScenarioResult) -> Result<()> {
    let mut t = CsvTable::new(&[
        "scenario",
        "bin",
        "from",
        "to",
        "cycles_low",
        "cycles_high",
        "multistable",
        "switches",
    ]);
    for s in &r.scenarios {
        for (i, ts) in s.transitions.iter().enumerate() {
            for x in ts {
                t.push(vec![
                    Cell::Int(s.sampled.scenario as i64),
                    (i + 1).into(),
                    x.from.clone().into(),
                    x.to.clone().into(),
                    x.cycles_low.into(),
                    x.cycles_high.into(),
                    (x.multistable as usize).into(),
                    x.switches.into(),
                ]);
            }
        }
    }
    t.write(&dir.join("transitions.csv"))
}

fn write_probabilities(dir: &Path, r: &SpectrumScenarioResult) -> Result<()> {
    let mut t = CsvTable::new(&[
        "bin",
        "cycles",
        "non_periodic",
        "non_periodic_ci_low",
        "non_periodic_ci_high",
        "contact_loss",
        "contact_loss_ci_low",
        "contact_loss_ci_high",
        "dynamic_factor_exceeded",
        "dynamic_factor_exceeded_ci_low",
        "dynamic_factor_exceeded_ci_high",
        "max_wear_depth_um_p50",
    ]);
    for (i, b) in r.bins.iter().enumerate() {
        for g in &b.grid {
            t.push(vec![
                (i + 1).into(),
                g.cycles.into(),
                g.non_periodic.into(),
                g.non_periodic_ci[0].into(),
                g.non_periodic_ci[1].into(),
                g.contact_loss.into(),
                g.contact_loss_ci[0].into(),
                g.contact_loss_ci[1].into(),
                g.dynamic_factor_exceeded.into(),
                g.dynamic_factor_exceeded_ci[0].into(),
                g.dynamic_factor_exceeded_ci[1].into(),
                g.max_wear_depth_um_percentiles[1].into(),
            ]);
        }
    }
    t.write(&dir.join("probabilities.csv"))
}
