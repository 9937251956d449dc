//! `gearwear runup --ramps FILE`: an ensemble of ramps in one command (issue 22). Each row of
//! the CSV file is one ramp: its fields replace the command's (`label` and any of `from_rpm`,
//! `to_rpm`, `over_s`, `over_periods`, `load`, `wear_cycles`; an empty field keeps the
//! command's value), so rates, loads and wear states vary from ramp to ramp. Every ramp is
//! checked before any runs (an error names the row and the ramp), the ramps then run in
//! parallel on the CPU (each one [`super::runup_inputs::Prepared::run`]: its directions on
//! threads of their own, its stationary response beside it), and the files are one set per
//! ramp (`LABEL.runup.csv`, `.json`, `.svg`, those of [`super::runup_inputs::write()`]) plus
//! the combined table `ramps.csv` (one row per ramp and direction) and `ramps.json`.

use super::runup_inputs::{prepare, Prepared, RunupInputs, RunupResult};
use crate::config::Config;
use crate::error::{Error, Result};
use crate::io::csv::{Cell, CsvTable};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

/// Columns a ramps file may have (`label` and the numbers a row replaces).
pub const COLUMNS: [&str; 7] = [
    "label",
    "from_rpm",
    "to_rpm",
    "over_s",
    "over_periods",
    "load",
    "wear_cycles",
];
/// Most ramps of one file.
pub const MAX_RAMPS: usize = 256;
/// Largest ramps file, bytes.
pub const MAX_FILE_BYTES: u64 = 1 << 20;

/// One row of a ramps file: what it replaces (absent: the command's value).
#[derive(Debug, Clone, PartialEq, Default, Serialize)]
pub struct RampRow {
    /// Its label (default `rampN`, `N` the row from 1): letters, digits, `_`, `-`.
    pub label: String,
    /// Driven speed at one end, rpm.
    pub from_rpm: Option<f64>,
    /// At the other end, rpm.
    pub to_rpm: Option<f64>,
    /// Duration, s (clears the command's `over_periods`).
    pub over_s: Option<f64>,
    /// Duration in mesh periods (clears the command's `over_s`).
    pub over_periods: Option<f64>,
    /// Mean load F_m.
    pub load: Option<f64>,
    /// Wear cycles of the stiffness state.
    pub wear_cycles: Option<f64>,
}

impl RampRow {
    /// `base` with this row's values.
    pub fn inputs(&self, base: &RunupInputs) -> RunupInputs {
        let mut a = base.clone();
        a.from_rpm = self.from_rpm.or(a.from_rpm);
        a.to_rpm = self.to_rpm.or(a.to_rpm);
        if self.over_s.is_some() {
            (a.over_s, a.over_periods) = (self.over_s, None);
        }
        if self.over_periods.is_some() {
            (a.over_s, a.over_periods) = (None, self.over_periods);
        }
        a.load = self.load.or(a.load);
        a.wear_cycles = self.wear_cycles.unwrap_or(a.wear_cycles);
        a
    }
}

/// Parse a ramps file's text (`name` in errors): a header of [`COLUMNS`] (any, `label`
/// optional), one ramp per row, `#` comments.
pub fn parse_ramps_csv(text: &str, name: &str) -> Result<Vec<RampRow>> {
    let perr = |message: String| Error::Parse {
        path: name.into(),
        message,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = rdr.headers().map_err(|e| perr(e.to_string()))?.clone();
    for h in header.iter() {
        if !COLUMNS.contains(&h) {
            return Err(perr(format!(
                "unknown column `{h}` (a ramps file has columns among {})",
                COLUMNS.join(", ")
            )));
        }
    }
    let mut rows: Vec<RampRow> = Vec::new();
    for (r, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| perr(format!("row {}: {e}", r + 1)))?;
        let mut row = RampRow {
            label: format!("ramp{}", r + 1),
            ..RampRow::default()
        };
        for (h, v) in header.iter().zip(rec.iter()) {
            if v.is_empty() {
                continue;
            }
            if h == "label" {
                row.label = v.to_string();
                continue;
            }
            let x = v
                .parse::<f64>()
                .ok()
                .filter(|x| x.is_finite())
                .ok_or_else(|| {
                    Error::invalid(
                        format!("{name} row {}, {h}", r + 1),
                        format!("`{v}`"),
                        "a finite number (or empty: the command's value)",
                    )
                })?;
            let slot = match h {
                "from_rpm" => &mut row.from_rpm,
                "to_rpm" => &mut row.to_rpm,
                "over_s" => &mut row.over_s,
                "over_periods" => &mut row.over_periods,
                "load" => &mut row.load,
                _ => &mut row.wear_cycles,
            };
            *slot = Some(x);
        }
        check_row(&row, &rows, name, r + 1)?;
        rows.push(row);
    }
    if rows.is_empty() || rows.len() > MAX_RAMPS {
        return Err(perr(format!(
            "{} ramp(s); a ramps file has 1 to {MAX_RAMPS}",
            rows.len()
        )));
    }
    Ok(rows)
}

/// A row's label (a file name part, unique) and durations (not both).
fn check_row(row: &RampRow, earlier: &[RampRow], name: &str, r: usize) -> Result<()> {
    let l = &row.label;
    let safe = !l.is_empty()
        && l.len() <= 64
        && l.chars()
            .all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-');
    if !safe {
        return Err(Error::invalid(
            format!("{name} row {r}, label"),
            format!("`{l}`"),
            "1 to 64 letters, digits, `_` or `-` (it names the ramp's files)",
        ));
    }
    if earlier.iter().any(|e| &e.label == l) {
        return Err(Error::invalid(
            format!("{name} row {r}, label"),
            format!("`{l}`"),
            "a label no other row has",
        ));
    }
    if row.over_s.is_some() && row.over_periods.is_some() {
        return Err(Error::invalid(
            format!("{name} row {r}, over_periods"),
            crate::error::fmt_num(row.over_periods.unwrap_or(0.0)),
            "empty where over_s is given (one duration per ramp)",
        ));
    }
    Ok(())
}

/// Read and parse a ramps file ([`parse_ramps_csv`]), at most [`MAX_FILE_BYTES`].
pub fn read_ramps(path: &Path) -> Result<Vec<RampRow>> {
    let name = path.display().to_string();
    let len = std::fs::metadata(path)
        .map_err(|e| Error::io(path, e))?
        .len();
    if len > MAX_FILE_BYTES {
        return Err(Error::invalid(
            "--ramps",
            format!("{name} ({len} bytes)"),
            format!("a file of at most {MAX_FILE_BYTES} bytes"),
        ));
    }
    let text = std::fs::read_to_string(path).map_err(|e| Error::io(path, e))?;
    parse_ramps_csv(&text, &name)
}

/// One row of the combined table: a ramp in one direction.
#[derive(Debug, Clone, Serialize)]
pub struct RampSummary {
    /// The ramp's label.
    pub label: String,
    /// `up` or `down`.
    pub direction: String,
    /// Its inputs as run (the command's with the row's values).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub from_rpm: Option<f64>,
    /// At the other end, rpm.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub to_rpm: Option<f64>,
    /// Duration, s.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub over_s: Option<f64>,
    /// Duration, mesh periods.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub over_periods: Option<f64>,
    /// Mean load F_m (absent: `dynamics.load`).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub load: Option<f64>,
    /// Wear cycles of the stiffness state.
    pub wear_cycles: f64,
    /// The envelope's jumps (driven speed, rpm, in time order).
    pub jump_speeds_rpm: Vec<f64>,
    /// Largest dynamic factor over the windows.
    pub max_dynamic_factor: f64,
    /// Largest peak-to-peak of `x` over the windows.
    pub max_peak_to_peak: f64,
    /// Largest contact-loss fraction over the windows.
    pub max_contact_loss_fraction: f64,
}

/// What an ensemble of ramps gives.
pub struct RampEnsemble {
    /// Per ramp its label and result.
    pub ramps: Vec<(String, RunupResult)>,
    /// The combined table.
    pub summary: Vec<RampSummary>,
}

impl RampEnsemble {
    /// The JSON (`ramps.json`, `--json`): the combined table and each ramp's summary.
    pub fn json(&self) -> serde_json::Value {
        serde_json::json!({
            "summary": self.summary,
            "ramps": self
                .ramps
                .iter()
                .map(|(l, r)| serde_json::json!({"label": l, "runup": r.json}))
                .collect::<Vec<_>>(),
        })
    }

    /// The combined table as text.
    pub fn text(&self) -> String {
        let mut s = String::from(
            "Ensemble of ramps (gearwear runup --ramps)\n    label             direction  \
             load     wear cycles  jumps (rpm)                 max DF   max p-p   max loss\n",
        );
        for r in &self.summary {
            let jumps: Vec<String> = r
                .jump_speeds_rpm
                .iter()
                .map(|v| format!("{v:.1}"))
                .collect();
            s.push_str(&format!(
                "    {:<16}  {:<9}  {:<7}  {:<11.4e}  {:<26}  {:<7.3}  {:<8.4}  {:.3}\n",
                r.label,
                r.direction,
                r.load.map_or("config".to_string(), |v| format!("{v}")),
                r.wear_cycles,
                if jumps.is_empty() {
                    "none".to_string()
                } else {
                    jumps.join(", ")
                },
                r.max_dynamic_factor,
                r.max_peak_to_peak,
                r.max_contact_loss_fraction
            ));
        }
        s
    }
}

/// Check every ramp of `rows` (each `base` with the row's values) before any runs.
pub fn prepare_all(
    config: &Config,
    base: &RunupInputs,
    rows: &[RampRow],
) -> Result<Vec<(RampRow, Prepared)>> {
    rows.iter()
        .map(|row| {
            let p = prepare(config, &row.inputs(base)).map_err(|e| in_ramp(&row.label, e))?;
            Ok((row.clone(), p))
        })
        .collect()
}

/// `e` with the ramp named.
fn in_ramp(label: &str, e: Error) -> Error {
    match e {
        Error::InvalidInput {
            field,
            value,
            allowed,
        } => Error::InvalidInput {
            field: format!("ramp `{label}`: {field}"),
            value,
            allowed,
        },
        Error::Numerical(m) => Error::Numerical(format!("ramp `{label}`: {m}")),
        other => other,
    }
}

/// Run the prepared ramps in parallel (rayon over the ramps).
pub fn run_all(base: &RunupInputs, prepared: Vec<(RampRow, Prepared)>) -> Result<RampEnsemble> {
    let ramps: Vec<(RampRow, RunupResult)> = prepared
        .into_par_iter()
        .map(|(row, p)| {
            let label = row.label.clone();
            p.run().map(|r| (row, r)).map_err(|e| in_ramp(&label, e))
        })
        .collect::<Result<_>>()?;
    let mut summary = Vec::new();
    for (row, res) in &ramps {
        let a = row.inputs(base);
        for (dir, run) in &res.runs {
            let max = |f: &dyn Fn(&crate::response::runup::RampWindow) -> f64| {
                run.windows.iter().map(f).fold(0.0, f64::max)
            };
            summary.push(RampSummary {
                label: row.label.clone(),
                direction: dir.clone(),
                from_rpm: a.from_rpm,
                to_rpm: a.to_rpm,
                over_s: a.over_s,
                over_periods: a.over_periods,
                load: a.load,
                wear_cycles: a.wear_cycles,
                jump_speeds_rpm: run
                    .jumps
                    .iter()
                    .map(|j| res.scale.rpm_of_omega(j.omega))
                    .collect(),
                max_dynamic_factor: max(&|w| w.dynamic_factor),
                max_peak_to_peak: max(&|w| w.peak_to_peak()),
                max_contact_loss_fraction: max(&|w| w.contact_loss_fraction),
            });
        }
    }
    Ok(RampEnsemble {
        ramps: ramps.into_iter().map(|(r, x)| (r.label, x)).collect(),
        summary,
    })
}

/// The files of an ensemble with `labels`: one set per ramp, then the combined table.
pub fn files(labels: &[String]) -> Vec<String> {
    let mut v: Vec<String> = labels
        .iter()
        .flat_map(|l| super::runup_inputs::FILES.map(|f| format!("{l}.{f}")))
        .collect();
    v.extend(["ramps.csv".to_string(), "ramps.json".to_string()]);
    v
}

/// Write the ensemble's [`files`] into `dir` (atomic writes; the caller claims it).
pub fn write(dir: &Path, e: &RampEnsemble) -> Result<()> {
    for (label, r) in &e.ramps {
        super::runup_inputs::write_prefixed(dir, &format!("{label}."), r)?;
    }
    let mut t = CsvTable::new(&[
        "label",
        "direction",
        "from_rpm",
        "to_rpm",
        "over_s",
        "over_periods",
        "load",
        "wear_cycles",
        "jumps",
        "jump_speeds_rpm",
        "max_dynamic_factor",
        "max_peak_to_peak",
        "max_contact_loss_fraction",
    ]);
    let opt = |v: Option<f64>| v.map_or(Cell::Text(String::new()), Cell::Num);
    for s in &e.summary {
        t.push(vec![
            s.label.clone().into(),
            s.direction.clone().into(),
            opt(s.from_rpm),
            opt(s.to_rpm),
            opt(s.over_s),
            opt(s.over_periods),
            opt(s.load),
            s.wear_cycles.into(),
            s.jump_speeds_rpm.len().into(),
            s.jump_speeds_rpm
                .iter()
                .map(|v| crate::io::csv::format_num(*v))
                .collect::<Vec<_>>()
                .join(" ")
                .into(),
            s.max_dynamic_factor.into(),
            s.max_peak_to_peak.into(),
            s.max_contact_loss_fraction.into(),
        ]);
    }
    t.write(&dir.join("ramps.csv"))?;
    crate::io::write_json_atomic(&dir.join("ramps.json"), &e.json())
}

/// `gearwear runup --ramps FILE`: read and check every ramp, claim `out` (`force`), run them
/// and write the files.
pub fn run_file(
    config: &Config,
    base: &RunupInputs,
    ramps: &Path,
    out: Option<&Path>,
    force: bool,
) -> Result<RampEnsemble> {
    let rows = read_ramps(ramps)?;
    let prepared = prepare_all(config, base, &rows)?;
    let labels: Vec<String> = rows.iter().map(|r| r.label.clone()).collect();
    let names = files(&labels);
    let names: Vec<&str> = names.iter().map(String::as_str).collect();
    let _dir = match out {
        Some(d) => Some(crate::io::outdir::OutputDir::for_files(
            d,
            "runup-ramps",
            force,
            &names,
        )?),
        None => None,
    };
    let e = run_all(base, prepared)?;
    if let Some(d) = out {
        write(d, &e)?;
    }
    Ok(e)
}
