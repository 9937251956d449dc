//! Output files of an ensemble: `trajectories.csv`, `summary.json`, `bifurcation.csv`,
//! `wear_bins.csv` and the SVG plots, all assembled by streaming over the finished batch files
//! (never holding the ensemble in memory) and written atomically.
//!
//! `summary.json` is deterministic except for its `timing` object (wall time, throughput,
//! backend and adapter names, memory): two runs of the same inputs — whole, sharded and merged,
//! resumed, any batch size — give byte-identical files once `timing` is removed, and identical
//! `trajectories.csv`, `bifurcation.csv`, `wear_bins.csv` and plots.

use super::param::Param;
use super::sample::Sample;
use super::shard::Shard;
use super::spec::EnsembleSpec;
use super::sweep::Sweep;
use super::wear_states::WearStatesInfo;
use crate::dynamics::{IntegrationSettings, Precision};
use crate::error::{Error, Result};
use crate::io::csv::format_num;
use crate::plot::Plot;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::io::{BufRead, BufReader};
use std::path::{Path, PathBuf};

/// Format tag of `summary.json`.
pub const SUMMARY_FORMAT: &str = crate::version::ENSEMBLE_SUMMARY_FORMAT;

/// Most Poincaré points per trajectory kept for the bifurcation diagram.
pub const BIFURCATION_POINTS: usize = 64;
/// Most points drawn in the bifurcation diagram (the CSV has all).
pub const MAX_PLOT_POINTS: usize = 200_000;
/// Above this many points the bifurcation diagram is a PNG raster (`bifurcation.png`), not an
/// SVG: an SVG of 2·10^5 dots is about 19 MB, the PNG a few hundred kB.
pub const SVG_MAX_POINTS: usize = 10_000;
/// Most cells drawn in `regime_map.svg`.
pub const MAX_MAP_CELLS: u64 = 262_144;
/// Wear-cycle bins when wear cycles vary continuously.
pub const WEAR_BINS: usize = 20;
/// Distinct swept wear-cycle values up to which each gets its own bin.
pub const MAX_EXACT_WEAR_BINS: u64 = 64;

/// The class of a trajectory, as written in `trajectories.csv` and counted in `summary.json`:
/// the analysis classifier's own [`crate::analysis::Regime`] (one vocabulary).
pub use crate::analysis::Regime as Class;

/// What the classifier says about one trajectory (the columns of `trajectories.csv`).
#[derive(Debug, Clone, PartialEq)]
pub struct Outcome {
    /// Class.
    pub class: Class,
    /// Period in mesh periods, for periodic trajectories.
    pub period: Option<u32>,
    /// Largest Lyapunov exponent per mesh period.
    pub lyapunov_per_period: Option<f64>,
    /// Dominant response frequency over the mesh frequency.
    pub dominant_frequency_ratio: Option<f64>,
}

impl Outcome {
    /// A diverged trajectory: nothing else is known.
    pub fn diverged() -> Outcome {
        Outcome {
            class: Class::Diverged,
            period: None,
            lyapunov_per_period: None,
            dominant_frequency_ratio: None,
        }
    }
}

/// The header of `trajectories.csv` for `spec`.
pub fn header(spec: &EnsembleSpec) -> String {
    let mut cols = vec!["id".to_string()];
    cols.extend(spec.varied().iter().map(|p| p.column().to_string()));
    cols.extend(
        [
            "class",
            "period",
            "lyapunov_per_period",
            "dominant_frequency_ratio",
        ]
        .map(String::from),
    );
    cols.join(",") + "\n"
}

fn opt_num(v: Option<f64>) -> String {
    match v {
        Some(x) if x.is_finite() => format_num(x),
        _ => String::new(),
    }
}

/// One row of `trajectories.csv` (with its newline). Non-finite numbers become empty cells.
pub fn format_row(
    spec: &EnsembleSpec,
    id: u64,
    values: &super::param::ParamValues,
    o: &Outcome,
) -> String {
    let mut s = id.to_string();
    for p in spec.varied() {
        s.push(',');
        s.push_str(&format_num(values[p.index()]));
    }
    s.push(',');
    s.push_str(o.class.name());
    s.push(',');
    if let Some(p) = o.period {
        s.push_str(&p.to_string());
    }
    s.push(',');
    s.push_str(&opt_num(o.lyapunov_per_period));
    s.push(',');
    s.push_str(&opt_num(o.dominant_frequency_ratio));
    s.push('\n');
    s
}

/// A parsed row.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// Trajectory id.
    pub id: u64,
    /// The varied parameters' values, in [`EnsembleSpec::varied`] order.
    pub varied: Vec<f64>,
    /// Class.
    pub class: Class,
    /// Period.
    pub period: Option<u32>,
}

/// Parse a row written by [`format_row`]; `where_` names the file for errors.
pub fn parse_row(line: &str, n_varied: usize, where_: &Path) -> Result<Row> {
    let bad = |why: &str| Error::Parse {
        path: where_.to_path_buf(),
        message: format!("{why} in row `{line}`"),
    };
    let f: Vec<&str> = line.split(',').collect();
    if f.len() != n_varied + 5 {
        return Err(bad(&format!(
            "{} fields, expected {}",
            f.len(),
            n_varied + 5
        )));
    }
    let id = f[0].parse().map_err(|_| bad("bad id"))?;
    let varied = f[1..=n_varied]
        .iter()
        .map(|s| s.parse::<f64>().map_err(|_| bad("bad parameter value")))
        .collect::<Result<Vec<_>>>()?;
    let class = Class::parse(f[n_varied + 1]).ok_or_else(|| bad("unknown class"))?;
    let p = f[n_varied + 2];
    let period = if p.is_empty() {
        None
    } else {
        Some(p.parse().map_err(|_| bad("bad period"))?)
    };
    Ok(Row {
        id,
        varied,
        class,
        period,
    })
}

pub use crate::io::atomic::AtomicWriter;

/// Counts of one group of trajectories.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Counts {
    /// Trajectories in the group.
    pub trajectories: u64,
    /// By class, every class listed.
    pub counts_by_class: BTreeMap<Class, u64>,
    /// Periodic trajectories by period (mesh periods).
    pub counts_by_period: BTreeMap<u32, u64>,
    /// Fraction quasi-periodic or chaotic (0 for an empty group).
    pub non_periodic_fraction: f64,
}

impl Counts {
    fn new() -> Counts {
        Counts {
            counts_by_class: Class::ALL.into_iter().map(|c| (c, 0)).collect(),
            ..Counts::default()
        }
    }

    fn add(&mut self, class: Class, period: Option<u32>) {
        self.trajectories += 1;
        *self.counts_by_class.entry(class).or_default() += 1;
        if class == Class::Periodic {
            if let Some(p) = period {
                *self.counts_by_period.entry(p).or_default() += 1;
            }
        }
    }

    fn close(&mut self) {
        let np: u64 = self
            .counts_by_class
            .iter()
            .filter(|(c, _)| c.is_non_periodic())
            .map(|(_, n)| n)
            .sum();
        self.non_periodic_fraction = if self.trajectories > 0 {
            np as f64 / self.trajectories as f64
        } else {
            0.0
        };
    }
}

/// One wear-cycle bin of the summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WearBin {
    /// Lower edge, cycles (inclusive).
    pub wear_cycles_lo: f64,
    /// Upper edge, cycles (inclusive for the last bin, else exclusive).
    pub wear_cycles_hi: f64,
    /// Counts in the bin.
    #[serde(flatten)]
    pub counts: Counts,
}

/// Wall time, throughput and where it ran: the part of `summary.json` that differs between
/// runs of the same inputs.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Timing {
    /// Wall-clock seconds of the command (the sum over shards after a merge).
    pub wall_time_s: f64,
    /// Seconds spent integrating and classifying (over all sessions of a resumed run; the sum
    /// over shards after a merge).
    pub compute_time_s: f64,
    /// `trajectories x periods x S`.
    pub trajectory_steps: u64,
    /// `trajectory_steps / compute_time_s`: end-to-end throughput including classification.
    pub trajectory_steps_per_s: f64,
    /// Backends (with adapters) that computed the batches.
    pub backends: Vec<String>,
    /// Trajectories per batch.
    pub batch_size: u64,
    /// Estimated host bytes per trajectory of a batch in flight (results + parameters + row).
    pub host_bytes_per_trajectory_in_batch: u64,
    /// Peak resident memory of the process, bytes (Linux `VmHWM`; absent elsewhere).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub peak_rss_bytes: Option<u64>,
    /// Host names the computing sessions ran on (after a merge: every shard's, in order).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hosts: Vec<String>,
    /// Per shard, after a merge.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub shards: Vec<ShardTiming>,
}

/// One shard's figures in a merged summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ShardTiming {
    /// Shard index.
    pub index: u64,
    /// Its directory.
    pub dir: String,
    /// Wall-clock seconds of its sessions, summed (from its manifest).
    pub wall_time_s: f64,
    /// Its compute time, seconds.
    pub compute_time_s: f64,
    /// Its backends.
    pub backends: Vec<String>,
    /// The hosts it ran on.
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub hosts: Vec<String>,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Format tag.
    pub format: String,
    /// Run id.
    pub run_id: String,
    /// gearwear version.
    pub gearwear_version: String,
    /// Present for one shard of a sharded run.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub shard: Option<Shard>,
    /// Trajectories in these files.
    pub trajectories: u64,
    /// Trajectories of the whole run.
    pub total_trajectories: u64,
    /// Varied parameters (CSV column names), in column order.
    pub varied: Vec<String>,
    /// Values of the parameters that do not vary (and `psi_rad`).
    pub fixed: BTreeMap<String, f64>,
    /// The sweeps (first slowest).
    pub sweeps: Vec<Sweep>,
    /// The Monte Carlo samples.
    pub samples: Vec<Sample>,
    /// Draws per grid point.
    pub replicates: u64,
    /// Seed.
    pub seed: u64,
    /// Integration settings.
    pub settings: IntegrationSettings,
    /// Precision.
    pub precision: Precision,
    /// `cpu` or `gpu`.
    pub backend_family: String,
    /// Wear states and their errors.
    pub wear_states: WearStatesInfo,
    /// Counts over every trajectory.
    pub overall: Counts,
    /// Counts per wear-cycle bin (one bin when wear cycles are fixed).
    pub wear_cycle_bins: Vec<WearBin>,
    /// Files written besides this one.
    pub files: Vec<String>,
    /// Notes (plots skipped and why).
    #[serde(default, skip_serializing_if = "Vec::is_empty")]
    pub notes: Vec<String>,
    /// The non-deterministic part.
    pub timing: Timing,
}

/// What [`finalize`] needs.
pub struct FinalInputs<'a> {
    /// The ensemble.
    pub spec: &'a EnsembleSpec,
    /// Run id.
    pub run_id: &'a str,
    /// Wear states.
    pub wear: &'a WearStatesInfo,
    /// `cpu` / `gpu`.
    pub backend_family: &'a str,
    /// The shard, `None` for a whole run (or a merge).
    pub shard: Option<Shard>,
    /// Batch row files, in id order.
    pub rows: Vec<PathBuf>,
    /// Batch Poincaré files (1-D sweeps), in id order.
    pub poincare: Vec<PathBuf>,
    /// Timing to record.
    pub timing: Timing,
}

fn lines(path: &Path) -> Result<impl Iterator<Item = Result<String>>> {
    let f = std::fs::File::open(path).map_err(|e| Error::io(path, e))?;
    let p = path.to_path_buf();
    Ok(BufReader::with_capacity(1 << 16, f)
        .lines()
        .map(move |l| l.map_err(|e| Error::io(&p, e))))
}

/// Wilson score interval (95 %, z = 1.96) of a binomial proportion `k / n` (Wilson, JASA 22,
/// 1927): well behaved at 0 and 1 and for small `n`, unlike the normal approximation.
pub fn wilson_95(k: u64, n: u64) -> (f64, f64) {
    if n == 0 {
        return (0.0, 1.0);
    }
    let (z, n, p) = (1.96f64, n as f64, k as f64 / n as f64);
    let d = 1.0 + z * z / n;
    let c = (p + z * z / (2.0 * n)) / d;
    let h = z / d * (p * (1.0 - p) / n + z * z / (4.0 * n * n)).sqrt();
    ((c - h).max(0.0), (c + h).min(1.0))
}

/// Regime-map category of a trajectory: periodic 1..4, periodic 5+, then the other classes.
fn category(class: Class, period: Option<u32>) -> usize {
    match (class, period) {
        (Class::Periodic, Some(p @ 1..=4)) => p as usize - 1,
        (Class::Periodic, _) => 4,
        (Class::QuasiPeriodic, _) => 5,
        (Class::Chaotic, _) => 6,
        (Class::Unresolved, _) => 7,
        (Class::Diverged, _) => 8,
    }
}

const CATEGORY_NAMES: [&str; 9] = [
    "period 1",
    "period 2",
    "period 3",
    "period 4",
    "period 5+",
    "quasi-periodic",
    "chaotic",
    "unresolved",
    "diverged",
];
const CATEGORY_COLORS: [(u8, u8, u8); 9] = [
    (0, 114, 178),
    (86, 180, 233),
    (0, 158, 115),
    (153, 204, 153),
    (120, 120, 200),
    (230, 159, 0),
    (213, 94, 0),
    (180, 180, 180),
    (0, 0, 0),
];

/// How trajectories are binned by wear cycles.
enum Binning {
    Fixed(f64),
    Values(Vec<f64>),
    Even { lo: f64, hi: f64 },
}

impl Binning {
    fn edges(&self) -> Vec<(f64, f64)> {
        match self {
            Binning::Fixed(v) => vec![(*v, *v)],
            Binning::Values(v) => v.iter().map(|x| (*x, *x)).collect(),
            Binning::Even { lo, hi } => (0..WEAR_BINS)
                .map(|i| {
                    let a = lo + (hi - lo) * i as f64 / WEAR_BINS as f64;
                    let b = if i + 1 == WEAR_BINS {
                        *hi
                    } else {
                        lo + (hi - lo) * (i + 1) as f64 / WEAR_BINS as f64
                    };
                    (a, b)
                })
                .collect(),
        }
    }

    fn bin(&self, x: f64) -> usize {
        match self {
            Binning::Fixed(_) => 0,
            Binning::Values(v) => v
                .binary_search_by(|p| p.total_cmp(&x))
                .unwrap_or_else(|i| i.min(v.len() - 1)),
            Binning::Even { lo, hi } => {
                if hi > lo {
                    (((x - lo) / (hi - lo) * WEAR_BINS as f64).floor() as usize).min(WEAR_BINS - 1)
                } else {
                    0
                }
            }
        }
    }
}

/// Assemble every output file in `out` from the batch files: `trajectories.csv` (and the
/// counts), the wear-cycle bins (`wear_bins.csv`, the Monte Carlo plot), the bifurcation diagram
/// (1-D sweeps), the regime map (2-D sweeps), then `summary.json`.
pub fn finalize(out: &Path, inp: &FinalInputs) -> Result<Summary> {
    let spec = inp.spec;
    let varied = spec.varied();
    let mut notes = Vec::new();
    let mut files = vec!["trajectories.csv".to_string()];
    let mut map = RegimeMap::new(spec, &mut notes);
    let pass = write_trajectories(out, inp, map.as_mut())?;
    let wear_cycle_bins = wear_cycle_bins(inp, &pass)?;
    if pass.wear_col.is_some() {
        write_wear_outputs(out, spec, &wear_cycle_bins, &mut files)?;
    }
    if spec.sweeps.len() == 1 && !inp.poincare.is_empty() {
        write_bifurcation(out, spec, &inp.poincare, &mut files)?;
    }
    if let Some(m) = &map {
        m.save(out, spec)?;
        files.push("regime_map.svg".into());
    }
    if spec.sweeps.len() > 2 {
        notes.push("no plot for a sweep over more than 2 parameters (see trajectories.csv)".into());
    }
    let diverged = pass
        .overall
        .counts_by_class
        .get(&Class::Diverged)
        .copied()
        .unwrap_or(0);
    if diverged > 0 && diverged == pass.overall.trajectories {
        notes.push(format!(
            "every trajectory diverged (|x| or |x'| above the divergence bound {}): the motion \
             left the model's range (a load or forcing amplitude far from the gears'), or the \
             RK4 step of {} per mesh period does not resolve the model's fastest mode well \
             enough; try a smaller --fh or --load, or more --steps-per-period",
            crate::error::fmt_num(spec.settings.divergence_bound),
            spec.settings.steps_per_period
        ));
    }
    let mut fixed = BTreeMap::new();
    for p in Param::ALL {
        // The friction coefficient only for a model with friction (the summaries of the
        // others are what they were before it).
        let carried =
            p != Param::FrictionCoefficient || spec.model().sweepable().contains(&p.name());
        if !varied.contains(&p) && carried {
            fixed.insert(p.column().to_string(), spec.fixed[p.index()]);
        }
    }
    fixed.insert("psi_rad".into(), spec.psi_rad);
    let summary = Summary {
        format: SUMMARY_FORMAT.into(),
        run_id: inp.run_id.into(),
        gearwear_version: env!("CARGO_PKG_VERSION").into(),
        shard: inp.shard,
        trajectories: pass.overall.trajectories,
        total_trajectories: spec.total(),
        varied: varied.iter().map(|p| p.column().to_string()).collect(),
        fixed,
        sweeps: spec.sweeps.clone(),
        samples: spec.samples.clone(),
        replicates: spec.replicates,
        seed: spec.seed,
        settings: spec.settings.clone(),
        precision: spec.settings.precision,
        backend_family: inp.backend_family.into(),
        wear_states: inp.wear.clone(),
        overall: pass.overall,
        wear_cycle_bins,
        files,
        notes,
        timing: inp.timing.clone(),
    };
    crate::io::write_json_atomic(&out.join("summary.json"), &summary)?;
    Ok(summary)
}

/// What the first pass over the rows found.
struct FirstPass {
    /// Counts over every trajectory.
    overall: Counts,
    /// Column of the wear cycles among the varied parameters, if they vary.
    wear_col: Option<usize>,
    /// Smallest and largest wear-cycle value seen.
    wear_range: (f64, f64),
}

/// Pass 1: stream the batch rows into `trajectories.csv` (checking the ids ascend), counting
/// them, the wear-cycle range and the regime map's cells.
fn write_trajectories(
    out: &Path,
    inp: &FinalInputs,
    mut map: Option<&mut RegimeMap>,
) -> Result<FirstPass> {
    let spec = inp.spec;
    let varied = spec.varied();
    let nv = varied.len();
    let wear_col = varied.iter().position(|p| *p == Param::WearCycles);
    let mut w = AtomicWriter::create(&out.join("trajectories.csv"))?;
    w.write(header(spec).as_bytes())?;
    let mut overall = Counts::new();
    let (mut wmin, mut wmax) = (f64::INFINITY, f64::NEG_INFINITY);
    let mut next_id: Option<u64> = None;
    for path in &inp.rows {
        for line in lines(path)? {
            let line = line?;
            let row = parse_row(&line, nv, path)?;
            if let Some(n) = next_id {
                if row.id <= n {
                    return Err(Error::Inconsistent(format!(
                        "{}: id {} follows id {n}: batch files out of order or duplicated",
                        path.display(),
                        row.id
                    )));
                }
            }
            next_id = Some(row.id);
            overall.add(row.class, row.period);
            if let Some(c) = wear_col {
                wmin = wmin.min(row.varied[c]);
                wmax = wmax.max(row.varied[c]);
            }
            if let Some(m) = map.as_deref_mut() {
                m.add(spec, &row);
            }
            w.write(line.as_bytes())?;
            w.write(b"\n")?;
        }
    }
    w.finish()?;
    overall.close();
    Ok(FirstPass {
        overall,
        wear_col,
        wear_range: (wmin, wmax),
    })
}

/// Pass 2: the wear-cycle bins (one per swept value up to [`MAX_EXACT_WEAR_BINS`], else
/// [`WEAR_BINS`] even bins over the observed range; one bin when wear is fixed).
fn wear_cycle_bins(inp: &FinalInputs, pass: &FirstPass) -> Result<Vec<WearBin>> {
    let spec = inp.spec;
    let nv = spec.varied().len();
    let (wmin, wmax) = pass.wear_range;
    let binning = match (
        pass.wear_col,
        spec.sweeps.iter().find(|s| s.param == Param::WearCycles),
    ) {
        (None, _) => Binning::Fixed(spec.fixed[Param::WearCycles.index()]),
        (Some(_), Some(s)) if s.n <= MAX_EXACT_WEAR_BINS => {
            Binning::Values((0..s.n).map(|k| s.value(k)).collect())
        }
        (Some(_), _) if wmin <= wmax => Binning::Even { lo: wmin, hi: wmax },
        (Some(_), _) => Binning::Even { lo: 0.0, hi: 0.0 },
    };
    let edges = binning.edges();
    let mut bins: Vec<Counts> = edges.iter().map(|_| Counts::new()).collect();
    match pass.wear_col {
        None => bins[0] = pass.overall.clone(),
        Some(c) => {
            for path in &inp.rows {
                for line in lines(path)? {
                    let row = parse_row(&line?, nv, path)?;
                    bins[binning.bin(row.varied[c])].add(row.class, row.period);
                }
            }
            for b in &mut bins {
                b.close();
            }
        }
    }
    Ok(edges
        .iter()
        .zip(bins)
        .map(|(&(lo, hi), counts)| WearBin {
            wear_cycles_lo: lo,
            wear_cycles_hi: hi,
            counts,
        })
        .collect())
}

/// Quasi-periodic plus chaotic trajectories of a bin, with the Wilson interval of their fraction.
fn non_periodic_ci(b: &WearBin) -> (f64, f64) {
    let c = &b.counts.counts_by_class;
    wilson_95(
        c[&Class::QuasiPeriodic] + c[&Class::Chaotic],
        b.counts.trajectories,
    )
}

/// `wear_bins.csv` and, for Monte Carlo runs, `non_periodic_vs_wear.svg`.
fn write_wear_outputs(
    out: &Path,
    spec: &EnsembleSpec,
    bins: &[WearBin],
    files: &mut Vec<String>,
) -> Result<()> {
    let mut t = String::from(
        "wear_cycles_lo,wear_cycles_hi,trajectories,periodic,quasi_periodic,chaotic,unresolved,diverged,non_periodic_fraction,non_periodic_ci95_lo,non_periodic_ci95_hi\n",
    );
    for b in bins {
        let c = &b.counts.counts_by_class;
        let (lo, hi) = non_periodic_ci(b);
        t.push_str(&format!(
            "{},{},{},{},{},{},{},{},{},{},{}\n",
            format_num(b.wear_cycles_lo),
            format_num(b.wear_cycles_hi),
            b.counts.trajectories,
            c[&Class::Periodic],
            c[&Class::QuasiPeriodic],
            c[&Class::Chaotic],
            c[&Class::Unresolved],
            c[&Class::Diverged],
            format_num(b.counts.non_periodic_fraction),
            format_num(lo),
            format_num(hi)
        ));
    }
    crate::io::write_text_atomic(&out.join("wear_bins.csv"), &t)?;
    files.push("wear_bins.csv".into());
    if spec.samples.is_empty() && spec.replicates <= 1 {
        return Ok(());
    }
    let filled: Vec<&WearBin> = bins.iter().filter(|b| b.counts.trajectories > 0).collect();
    let mid = |b: &WearBin| 0.5 * (b.wear_cycles_lo + b.wear_cycles_hi);
    let pts: Vec<(f64, f64)> = filled
        .iter()
        .map(|b| (mid(b), b.counts.non_periodic_fraction))
        .collect();
    let ci: Vec<(f64, f64)> = filled.iter().map(|b| non_periodic_ci(b)).collect();
    let lower: Vec<(f64, f64)> = filled.iter().zip(&ci).map(|(b, c)| (mid(b), c.0)).collect();
    let upper: Vec<(f64, f64)> = filled.iter().zip(&ci).map(|(b, c)| (mid(b), c.1)).collect();
    let mut p = Plot::new(
        "Probability of non-periodic motion (quasi-periodic or chaotic)",
        Param::WearCycles.label(),
        "fraction of trajectories (-)",
    )
    .line("", pts.clone())
    .points("per wear-cycle bin", pts, 4)
    .line("95 % interval (Wilson)", lower)
    .line("", upper);
    let n = p.series.len();
    let grey = (150, 150, 150);
    p.series[n - 2].color = grey;
    p.series[n - 1].color = grey;
    p.y_range = Some((0.0, 1.0));
    p.save_svg(&out.join("non_periodic_vs_wear.svg"))?;
    files.push("non_periodic_vs_wear.svg".into());
    Ok(())
}

/// `bifurcation.csv` (every kept Poincaré point) and the diagram of at most
/// [`MAX_PLOT_POINTS`] of them: `bifurcation.svg` up to [`SVG_MAX_POINTS`] points,
/// `bifurcation.png` above (a stale diagram of the other format is removed).
fn write_bifurcation(
    out: &Path,
    spec: &EnsembleSpec,
    poincare: &[PathBuf],
    files: &mut Vec<String>,
) -> Result<()> {
    let s = &spec.sweeps[0];
    let total_pts = spec.total().saturating_mul(BIFURCATION_POINTS as u64);
    let stride = (total_pts / MAX_PLOT_POINTS as u64).max(1);
    let bad = |path: &Path, message: String| Error::Parse {
        path: path.to_path_buf(),
        message,
    };
    // One batch file's lines: each line's id, its sweep value and its values as written.
    let fields = |path: &Path, line: &str| -> Result<(u64, f64)> {
        let id: u64 = line
            .split(',')
            .next()
            .and_then(|t| t.parse().ok())
            .ok_or_else(|| bad(path, format!("bad id in `{line}`")))?;
        Ok((id, s.value(spec.grid_coords(id)[0])))
    };
    // Pass 1: the plotted points (every `stride`-th value), so that the diagram can be drawn
    // while pass 2 writes the CSV.
    let mut pts = Vec::new();
    for path in poincare {
        let text: Vec<String> = lines(path)?.collect::<Result<_>>()?;
        let kept: Vec<Vec<(f64, f64)>> = text
            .par_iter()
            .map(|line| -> Result<Vec<(f64, f64)>> {
                let (id, xval) = fields(path, line)?;
                let mut kept = Vec::new();
                for (k, t) in line.split(',').skip(1).enumerate() {
                    if (id * BIFURCATION_POINTS as u64 + k as u64) % stride == 0 {
                        let y: f64 = t
                            .parse()
                            .map_err(|_| bad(path, format!("bad value `{t}`")))?;
                        kept.push((xval, y));
                    }
                }
                Ok(kept)
            })
            .collect::<Result<_>>()?;
        pts.extend(kept.into_iter().flatten());
    }
    // Pass 2: `bifurcation.csv`, beside the diagram's rendering (one core draws while the
    // others format).
    let write_csv = || -> Result<()> {
        let mut w = AtomicWriter::create(&out.join("bifurcation.csv"))?;
        w.write(format!("id,{},poincare_x\n", s.param.column()).as_bytes())?;
        for path in poincare {
            let text: Vec<String> = lines(path)?.collect::<Result<_>>()?;
            // `id,x,` once per line; each value is copied as its batch file wrote it (files
            // this run wrote, or checked against their SHA-256 on resume and merge).
            let rows: Vec<String> = text
                .par_iter()
                .map(|line| -> Result<String> {
                    let (id, xval) = fields(path, line)?;
                    let prefix = format!("{id},{},", format_num(xval));
                    let mut rows = String::with_capacity(line.len() * (prefix.len() + 24) / 8);
                    for t in line.split(',').skip(1) {
                        rows.push_str(&prefix);
                        rows.push_str(t);
                        rows.push('\n');
                    }
                    Ok(rows)
                })
                .collect::<Result<_>>()?;
            for r in rows {
                w.write(r.as_bytes())?;
            }
        }
        w.finish()
    };
    let dense = pts.len() > SVG_MAX_POINTS;
    let plot = Plot::new(
        &format!("Bifurcation diagram: Poincare x against {}", s.param.name()),
        s.param.label(),
        "Poincare section x (-)",
    )
    .points("", pts, 1);
    let (name, stale) = if dense {
        ("bifurcation.png", "bifurcation.svg")
    } else {
        ("bifurcation.svg", "bifurcation.png")
    };
    let draw = || {
        if dense {
            plot.save_png(&out.join(name))
        } else {
            plot.save_svg(&out.join(name))
        }
    };
    let (csv, diagram) = rayon::join(write_csv, draw);
    csv?;
    diagram?;
    files.push("bifurcation.csv".into());
    match std::fs::remove_file(out.join(stale)) {
        Err(e) if e.kind() != std::io::ErrorKind::NotFound => {
            return Err(Error::io(out.join(stale), e));
        }
        _ => {}
    }
    files.push(name.into());
    Ok(())
}

/// Category counts per cell of a 2-D sweep's grid (`regime_map.svg`).
struct RegimeMap {
    n1: u64,
    cells: Vec<[u32; 9]>,
}

impl RegimeMap {
    /// A map for a 2-D sweep of at most [`MAX_MAP_CELLS`] cells (else a note and none).
    fn new(spec: &EnsembleSpec, notes: &mut Vec<String>) -> Option<RegimeMap> {
        if spec.sweeps.len() != 2 {
            return None;
        }
        let (a, b) = (spec.sweeps[0].n, spec.sweeps[1].n);
        if a * b > MAX_MAP_CELLS {
            notes.push(format!(
                "regime_map.svg not drawn: {a} x {b} cells exceed {MAX_MAP_CELLS} (see trajectories.csv)"
            ));
            return None;
        }
        Some(RegimeMap {
            n1: b,
            cells: vec![[0; 9]; (a * b) as usize],
        })
    }

    fn add(&mut self, spec: &EnsembleSpec, row: &Row) {
        let g = spec.grid_coords(row.id);
        self.cells[(g[0] * self.n1 + g[1]) as usize][category(row.class, row.period)] += 1;
    }

    /// Draw each cell in its majority category.
    fn save(&self, out: &Path, spec: &EnsembleSpec) -> Result<()> {
        let (s0, s1) = (&spec.sweeps[0], &spec.sweeps[1]);
        let mut cells: Vec<Vec<(f64, f64)>> = vec![Vec::new(); 9];
        for (i, c) in self.cells.iter().enumerate() {
            let total: u32 = c.iter().sum();
            if total == 0 {
                continue;
            }
            let best = (0..9)
                .max_by_key(|&k| (c[k], std::cmp::Reverse(k)))
                .unwrap_or(0);
            let (i0, i1) = (i as u64 / self.n1, i as u64 % self.n1);
            cells[best].push((s0.value(i0), s1.value(i1)));
        }
        // A single-valued axis gets a cell a fifth of its value wide (1 at 0).
        let width = |s: &Sweep| {
            if s.n > 1 {
                s.step().abs()
            } else if s.lo != 0.0 {
                0.2 * s.lo.abs()
            } else {
                1.0
            }
        };
        let (dx, dy) = (width(s0), width(s1));
        let mut p = Plot::new(
            &format!(
                "Regime map{}",
                if spec.replicates > 1 {
                    " (majority of the draws per cell)"
                } else {
                    ""
                }
            ),
            s0.param.label(),
            s1.param.label(),
        );
        for (k, pts) in cells.into_iter().enumerate() {
            if !pts.is_empty() {
                p = p.cells(CATEGORY_NAMES[k], pts, dx, dy);
                if let Some(last) = p.series.last_mut() {
                    last.color = CATEGORY_COLORS[k];
                }
            }
        }
        // Each axis spans the cells, but not below 0 where the swept values are all >= 0
        // (no axis of wear cycles or loads runs to -1.2e6): the first cell is cut at 0.
        let span = |s: &Sweep, d: f64| {
            let (lo, hi) = (s.lo.min(s.hi), s.lo.max(s.hi));
            let bottom = lo - d / 2.0;
            (
                if lo >= 0.0 { bottom.max(0.0) } else { bottom },
                hi + d / 2.0,
            )
        };
        let ((lo0, hi0), (lo1, hi1)) = (span(s0, dx), span(s1, dy));
        p.x_range = Some((lo0, hi0));
        p.y_range = Some((lo1, hi1));
        p.save_svg(&out.join("regime_map.svg"))
    }
}

/// Peak resident set size of this process in bytes (Linux `/proc/self/status` `VmHWM`).
pub fn peak_rss_bytes() -> Option<u64> {
    let s = std::fs::read_to_string("/proc/self/status").ok()?;
    let line = s.lines().find(|l| l.starts_with("VmHWM:"))?;
    let kb: u64 = line.split_whitespace().nth(1)?.parse().ok()?;
    Some(kb * 1024)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wilson_interval_known_values() {
        // Wilson (1927) / Newcombe (1998) table: 81/263 -> (0.2553, 0.3662); 0/10 -> (0, 0.2775).
        let (a, b) = wilson_95(81, 263);
        assert!(
            (a - 0.2553).abs() < 5e-4 && (b - 0.3662).abs() < 5e-4,
            "{a} {b}"
        );
        let (a, b) = wilson_95(0, 10);
        assert!(a == 0.0 && (b - 0.2775).abs() < 5e-4, "{a} {b}");
        assert_eq!(wilson_95(0, 0), (0.0, 1.0));
    }

    #[test]
    fn rows_round_trip() {
        let o = Outcome {
            class: Class::Periodic,
            period: Some(2),
            lyapunov_per_period: Some(-0.1),
            dominant_frequency_ratio: Some(f64::NAN),
        };
        let spec_text = format_row_for_test(&o);
        assert!(spec_text.ends_with(",periodic,2,-0.1,\n"), "{spec_text}");
        let r = parse_row(spec_text.trim_end(), 1, Path::new("t")).unwrap();
        assert_eq!((r.id, r.class, r.period), (7, Class::Periodic, Some(2)));
        assert_eq!(r.varied, vec![0.25]);
    }

    fn format_row_for_test(o: &Outcome) -> String {
        let s = EnsembleSpec {
            fixed: [0.04, 0.0, 0.0, 1.0, 0.05, 0.5, 0.1, 0.0, 0.0, 0.0, 0.0, 0.0],
            load_per_torque_nm: 0.0,
            psi_rad: 0.0,
            sweeps: vec![Sweep::parse("load=0:0.5:3").unwrap()],
            samples: vec![],
            replicates: 1,
            seed: 0,
            settings: IntegrationSettings::default(),
            stiffness: crate::ensemble::spec::StiffnessSource::File {
                series: crate::fourier::FourierSeries {
                    harmonics: 0,
                    a0: 1.0,
                    cos: vec![],
                    sin: vec![],
                    rms_error: 0.0,
                    max_error: 0.0,
                    mean_n_per_m: None,
                },
                model: crate::dynamics::ModelKind::Study,
            },
        };
        let mut v = [0.0; 12];
        v[Param::Load.index()] = 0.25;
        format_row(&s, 7, &v, o)
    }
}
