//! `[duty_cycle] csv`: a duty cycle read from a file, either a ready table of bins or a
//! measured torque–speed time series binned by time at level (the load duration
//! distribution of ISO 6336-6:2019 Annex A: the time spent in each torque class).
//!
//! **Table**: columns `torque_nm, driven_speed_rpm` and `share` or `cycles` (as the
//! `[[duty_cycle.bin]]` keys; optional `oil_temperature_c`), one bin per row, in order.
//!
//! **Time series**: columns `time_s, torque_nm, driven_speed_rpm`, time strictly increasing,
//! every field a number (an empty field is a gap), no step longer than `max_time_step_s`
//! (default 10 x the median step: a longer one is a gap in the record). Each row's torque and
//! speed hold until the next row's time (zero-order hold); the last row only ends the record.
//! Every interval falls in the torque class `[e_j, e_{j+1})` of `torque_edges_nm` (the last
//! class closed at its top edge) and, with `speed_edges_rpm`, in a speed class of the same
//! form (without: one speed class over all speeds); a sample outside the edges is an error.
//!
//! The counting is of time, the wear's of load cycles: a class's load cycles (driven-gear
//! revolutions) are `sum dt n / 60`, so where the speed varies a share of time and a share of
//! cycles differ. The bins produced carry the **share of load cycles**
//! (`cycles_class / cycles_record`), the class's cycle-weighted mean torque
//! (`sum T dt n / sum dt n`: at a fixed profile Archard's wear, linear in the torque, is the
//! record's exactly) and its mean speed over time (`sum dt n / sum dt`: the class's cycles are
//! its time at that speed). Classes without cycles are left out; the bins are in ascending
//! torque, then speed. A sample with speed 0 (standstill) adds time but no cycles.

use crate::config::{Config, DutyBinConfig, DutyCycleConfig};
use crate::error::{Error, Result};
use serde::Serialize;

/// Largest duty-cycle file read, bytes.
pub const MAX_FILE_BYTES: u64 = 256 << 20;

/// One class of a binned time series.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct LevelClass {
    /// Torque class `[lo, hi)`, N m.
    pub torque_range_nm: [f64; 2],
    /// Speed class `[lo, hi)`, rpm (`None`, omitted: one class over all speeds, no
    /// `speed_edges_rpm`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub speed_range_rpm: Option<[f64; 2]>,
    /// Time at this level, s.
    pub time_s: f64,
    /// Load cycles (driven-gear revolutions) at this level.
    pub cycles: f64,
    /// Cycle-weighted mean torque, N m.
    pub torque_nm: f64,
    /// Mean speed over the class's time, rpm.
    pub driven_speed_rpm: f64,
}

/// The class index of `v` on ascending `edges` (`[e_j, e_{j+1})`, the last closed).
fn class_of(v: f64, edges: &[f64]) -> Option<usize> {
    let n = edges.len();
    if !(v >= edges[0] && v <= edges[n - 1]) {
        return None;
    }
    Some((edges.partition_point(|&e| e <= v)).clamp(1, n - 1) - 1)
}

/// Bin a time series `(time s, torque N m, driven speed rpm)` (checked: see the module
/// documentation; `name` names the source in errors, rows counted from 1 after the header).
pub fn bin_time_series(
    samples: &[[f64; 3]],
    torque_edges_nm: &[f64],
    speed_edges_rpm: Option<&[f64]>,
    max_time_step_s: Option<f64>,
    name: &str,
) -> Result<Vec<LevelClass>> {
    if samples.len() < 2 {
        return Err(Error::invalid(
            name,
            format!("{} rows", samples.len()),
            "a time series of at least two rows",
        ));
    }
    let at = |k: usize, col: &str| format!("{name} row {}, {col}", k + 1);
    for (k, s) in samples.iter().enumerate() {
        if s[1] < 0.0 {
            return Err(Error::invalid(
                at(k, "torque_nm"),
                s[1],
                ">= 0 (a reversed torque loads the other flank: not modelled)",
            ));
        }
        if s[2] < 0.0 {
            return Err(Error::invalid(at(k, "driven_speed_rpm"), s[2], ">= 0"));
        }
        if k > 0 && s[0] <= samples[k - 1][0] {
            return Err(Error::invalid(
                at(k, "time_s"),
                s[0],
                format!(
                    "> {} (the previous row): strictly increasing",
                    samples[k - 1][0]
                ),
            ));
        }
    }
    let mut steps: Vec<f64> = samples.windows(2).map(|w| w[1][0] - w[0][0]).collect();
    let max_step = match max_time_step_s {
        Some(m) => m,
        None => {
            steps.sort_by(|a, b| a.total_cmp(b));
            10.0 * steps[steps.len() / 2]
        }
    };
    let speed_all = [0.0, f64::INFINITY];
    let speed_edges = speed_edges_rpm.unwrap_or(&speed_all);
    let (nt, ns) = (torque_edges_nm.len() - 1, speed_edges.len() - 1);
    // Per class: time, cycles, sum T dt n, sum dt n.
    let mut acc = vec![[0.0f64; 3]; nt * ns];
    for k in 0..samples.len() - 1 {
        let [t, torque, rpm] = samples[k];
        let dt = samples[k + 1][0] - t;
        if dt > max_step {
            return Err(Error::invalid(
                at(k + 1, "time_s"),
                samples[k + 1][0],
                format!(
                    "a step of at most {max_step} s after {t} s (a longer one is a gap in the \
                     record; set duty_cycle.max_time_step_s to accept it)"
                ),
            ));
        }
        let i = class_of(torque, torque_edges_nm).ok_or_else(|| {
            Error::invalid(
                at(k, "torque_nm"),
                torque,
                format!("within duty_cycle.torque_edges_nm {torque_edges_nm:?}"),
            )
        })?;
        let j = class_of(rpm, speed_edges).ok_or_else(|| {
            Error::invalid(
                at(k, "driven_speed_rpm"),
                rpm,
                format!("within duty_cycle.speed_edges_rpm {speed_edges:?}"),
            )
        })?;
        let a = &mut acc[i * ns + j];
        let dn = dt * rpm / 60.0;
        a[0] += dt;
        a[1] += dn;
        a[2] += torque * dn;
    }
    let mut out = Vec::new();
    for i in 0..nt {
        for j in 0..ns {
            let [time, cycles, tn] = acc[i * ns + j];
            if cycles > 0.0 {
                out.push(LevelClass {
                    torque_range_nm: [torque_edges_nm[i], torque_edges_nm[i + 1]],
                    speed_range_rpm: speed_edges_rpm.map(|_| [speed_edges[j], speed_edges[j + 1]]),
                    time_s: time,
                    cycles,
                    torque_nm: tn / cycles,
                    driven_speed_rpm: 60.0 * cycles / time,
                });
            }
        }
    }
    if out.is_empty() {
        return Err(Error::invalid(
            name,
            "no load cycles",
            "a time series with a speed > 0 somewhere",
        ));
    }
    Ok(out)
}

/// The bins of classes: the share of load cycles each.
pub fn classes_to_bins(classes: &[LevelClass]) -> Vec<DutyBinConfig> {
    let total: f64 = classes.iter().map(|c| c.cycles).sum();
    classes
        .iter()
        .map(|c| DutyBinConfig {
            torque_nm: c.torque_nm,
            driven_speed_rpm: c.driven_speed_rpm,
            share: Some(c.cycles / total),
            cycles: None,
            oil_temperature_c: None,
        })
        .collect()
}

/// Parse duty-cycle CSV text (a table or a time series, by its header) into bins; `duty`
/// gives the edges; `name` names the source in errors.
pub fn parse(
    text: &str,
    duty: &DutyCycleConfig,
    name: &str,
) -> Result<(Vec<DutyBinConfig>, Option<Vec<LevelClass>>)> {
    let perr = |message: String| Error::Parse {
        path: name.into(),
        message,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = rdr.headers().map_err(|e| perr(e.to_string()))?.clone();
    let cols: Vec<&str> = header.iter().collect();
    let col = |k: &str| cols.iter().position(|c| *c == k);
    let mut rows: Vec<Vec<Option<f64>>> = Vec::new();
    for (r, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| perr(e.to_string()))?;
        let mut row = Vec::with_capacity(cols.len());
        for (i, c) in cols.iter().enumerate() {
            let s = rec.get(i).unwrap_or("");
            if s.is_empty() {
                row.push(None);
                continue;
            }
            let v: f64 = s
                .parse()
                .ok()
                .filter(|v: &f64| v.is_finite())
                .ok_or_else(|| {
                    Error::invalid(format!("{name} row {}, {c}", r + 1), s, "a finite number")
                })?;
            row.push(Some(v));
        }
        rows.push(row);
    }
    let need = |k: &str| {
        col(k).ok_or_else(|| {
            perr(format!(
                "no `{k}` column (a table: torque_nm, driven_speed_rpm, share or cycles; a time \
                 series: time_s, torque_nm, driven_speed_rpm)"
            ))
        })
    };
    let value = |r: usize, i: usize| -> Result<f64> {
        rows[r][i].ok_or_else(|| {
            Error::invalid(
                format!("{name} row {}, {}", r + 1, cols[i]),
                "empty",
                "a number (an empty field is a gap)",
            )
        })
    };
    let (ti, ni) = (need("torque_nm")?, need("driven_speed_rpm")?);
    if let Some(time) = col("time_s") {
        let Some(edges) = &duty.torque_edges_nm else {
            return Err(Error::invalid(
                "duty_cycle.torque_edges_nm",
                "absent",
                "the torque classes' edges, to bin a time series",
            ));
        };
        let samples = (0..rows.len())
            .map(|r| Ok([value(r, time)?, value(r, ti)?, value(r, ni)?]))
            .collect::<Result<Vec<_>>>()?;
        let classes = bin_time_series(
            &samples,
            edges,
            duty.speed_edges_rpm.as_deref(),
            duty.max_time_step_s,
            name,
        )?;
        return Ok((classes_to_bins(&classes), Some(classes)));
    }
    let (si, ci, oi) = (col("share"), col("cycles"), col("oil_temperature_c"));
    if si.is_none() && ci.is_none() {
        return Err(perr("no `share` or `cycles` column".into()));
    }
    let opt = |r: usize, i: Option<usize>| i.and_then(|i| rows[r][i]);
    let bins = (0..rows.len())
        .map(|r| {
            Ok(DutyBinConfig {
                torque_nm: value(r, ti)?,
                driven_speed_rpm: value(r, ni)?,
                share: opt(r, si),
                cycles: opt(r, ci),
                oil_temperature_c: opt(r, oi),
            })
        })
        .collect::<Result<Vec<_>>>()?;
    Ok((bins, None))
}

/// `config` with `[duty_cycle] csv` read into its bins (unchanged without a file), and the
/// classes when the file was a time series.
pub fn resolve(config: &Config) -> Result<(Config, Option<Vec<LevelClass>>)> {
    let Some(path) = config.duty_cycle.as_ref().and_then(|d| d.csv.clone()) else {
        return Ok((config.clone(), None));
    };
    let text = crate::io::read::read_capped("duty_cycle.csv", &path, MAX_FILE_BYTES)?;
    let mut c = config.clone();
    let duty = c.duty_cycle.as_mut().expect("a duty cycle with a csv");
    let (bins, classes) = parse(&text, duty, &path.display().to_string())?;
    duty.bin = bins;
    duty.csv = None;
    duty.torque_edges_nm = None;
    duty.speed_edges_rpm = None;
    duty.max_time_step_s = None;
    if c.lubricant.is_none() {
        if let Some(i) = duty.bin.iter().position(|b| b.oil_temperature_c.is_some()) {
            return Err(Error::invalid(
                format!("duty_cycle.bin[{}].oil_temperature_c", i + 1),
                duty.bin[i].oil_temperature_c.unwrap_or(f64::NAN),
                "absent without [lubricant] (an oil temperature needs an oil)",
            ));
        }
    }
    Ok((c, classes))
}
