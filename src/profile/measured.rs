//! A measured profile deviation, as a profile measuring machine reports it: a CSV file with a
//! header row and two columns,
//!
//! - `diameter_mm` (the diameter of the measured point) **or** `roll_angle_deg` (the roll angle
//!   `xi = rho / r_b` in degrees, ISO 21771's "Wälzwinkel"), strictly increasing, and
//! - `deviation_um`, the deviation from the involute normal to the profile with ISO 1328-1's
//!   sign: **positive = plus material** (towards the mating flank), so a tip relief reads
//!   negative.
//!
//! Lines starting with `#` are comments. The points must lie on the involute's range (base
//! circle to tip circle) and cover the whole active profile (its start to the tip, within
//! 1 um of diameter); between points the deviation is linear in roll distance.

use crate::error::{Error, Result};
use crate::gear::Gear;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Tolerance on the coverage of the active profile, in diameter, mm.
pub const COVERAGE_TOLERANCE_MM: f64 = 1e-3;

/// Largest measured-profile file read, bytes (a profile machine's export of a few thousand
/// points is tens of kB; the cap keeps a wrong path such as `/dev/zero` from filling memory).
pub const MAX_FILE_BYTES: u64 = 16 << 20;

/// Longest piece of a file's content quoted in an error (a wrong path must not echo a line of
/// someone's file: only short fields of a CSV line of the expected shape are quoted).
const MAX_QUOTED_CHARS: usize = 24;

/// A measured deviation of one flank, on roll-distance nodes.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct MeasuredProfile {
    /// The file it was read from.
    pub path: PathBuf,
    /// Roll distances of the points, ascending, m.
    pub roll_m: Vec<f64>,
    /// Material removed from the involute at each point (= minus the ISO 1328 deviation), m.
    pub removed_m: Vec<f64>,
}

impl MeasuredProfile {
    /// Read and check the file for `gear` (its base, tip and active-profile radii).
    pub fn read(path: &Path, gear: &Gear) -> Result<MeasuredProfile> {
        Self::read_as("measured_profile_csv", path, gear)
    }

    /// [`MeasuredProfile::read`] for the configuration key `key`, which the errors about the
    /// file itself name (empty path, missing, not a regular file, over [`MAX_FILE_BYTES`]).
    pub fn read_as(key: &str, path: &Path, gear: &Gear) -> Result<MeasuredProfile> {
        let text = crate::io::read::read_capped(key, path, MAX_FILE_BYTES)?;
        Self::parse(&text, path, gear)
    }

    /// Parse the CSV text (see the module documentation); `path` names the file in errors.
    pub fn parse(text: &str, path: &Path, gear: &Gear) -> Result<MeasuredProfile> {
        let name = path.display().to_string();
        let perr = |line: u64, message: String| Error::Parse {
            path: path.to_path_buf(),
            message: format!("line {line}: {message}"),
        };
        let mut rdr = csv::ReaderBuilder::new()
            .comment(Some(b'#'))
            .trim(csv::Trim::All)
            .from_reader(text.as_bytes());
        let header = rdr.headers().map_err(|e| perr(1, e.to_string()))?.clone();
        let cols: Vec<&str> = header.iter().collect();
        let (xi, yi) =
            columns(&cols).map_err(|why| perr(header.position().map_or(1, |p| p.line()), why))?;
        let by_diameter = cols[xi] == "diameter_mm";
        let rb = gear.base_radius_m;
        let d_base = 2e3 * rb;
        let d_tip = 2e3 * gear.tip_radius_m;
        let d_start = 2e3 * gear.radius_at_roll(gear.active_start_roll_m);
        let xi_tip = (gear.active_end_roll_m / rb).to_degrees();
        let mut roll = Vec::new();
        let mut removed = Vec::new();
        let mut last_x = f64::NEG_INFINITY;
        let mut last_line = 1;
        for rec in rdr.records() {
            let rec = rec.map_err(|e| perr(e.position().map_or(0, |p| p.line()), e.to_string()))?;
            let line = rec.position().map_or(0, |p| p.line());
            last_line = line;
            let field = |i: usize| -> Result<f64> {
                let s = rec.get(i).unwrap_or("");
                let v: f64 = s.parse().map_err(|_| {
                    perr(
                        line,
                        format!("`{}` = {} is not a number", cols[i], quoted(s)),
                    )
                })?;
                if !v.is_finite() {
                    return Err(Error::invalid(
                        format!("{name} line {line}, {}", cols[i]),
                        s,
                        "a finite number",
                    ));
                }
                Ok(v)
            };
            let x = field(xi)?;
            let y = field(yi)?;
            // The point's roll distance and diameter; it must lie on the involute, from the
            // base circle to the tip circle (within the coverage tolerance above the tip).
            let rho = if by_diameter {
                let r = 0.5e-3 * x;
                (r * r - rb * rb).max(0.0).sqrt()
            } else {
                rb * x.to_radians()
            };
            let d = 2e3 * gear.radius_at_roll(rho);
            let below = if by_diameter { x < d_base } else { x < 0.0 };
            if below || d > d_tip + COVERAGE_TOLERANCE_MM {
                let range = if by_diameter {
                    format!("[{d_base:.4}, {d_tip:.4}] mm (base circle to tip circle)")
                } else {
                    format!("[0, {xi_tip:.4}] deg (base circle to tip circle)")
                };
                return Err(Error::invalid(
                    format!("{name} line {line}, {}", cols[xi]),
                    short_num(x),
                    range,
                ));
            }
            if x <= last_x {
                return Err(Error::invalid(
                    format!("{name} line {line}, {}", cols[xi]),
                    short_num(x),
                    format!(
                        "> {} (the previous row): strictly increasing",
                        short_num(last_x)
                    ),
                ));
            }
            if y.abs() > 1000.0 {
                return Err(Error::invalid(
                    format!("{name} line {line}, deviation_um"),
                    short_num(y),
                    "[-1000, 1000] um",
                ));
            }
            last_x = x;
            roll.push(rho.min(gear.active_end_roll_m));
            removed.push(-y * 1e-6);
        }
        if roll.len() < 2 {
            return Err(perr(
                last_line,
                format!("{} data rows; at least 2 are needed", roll.len()),
            ));
        }
        // Coverage of the active profile, in diameter.
        let d_of = |rho: f64| 2e3 * gear.radius_at_roll(rho);
        let (d_first, d_last) = (d_of(roll[0]), d_of(roll[roll.len() - 1]));
        if d_first > d_start + COVERAGE_TOLERANCE_MM || d_last < d_tip - COVERAGE_TOLERANCE_MM {
            return Err(Error::invalid(
                format!("{name}: measured range (diameter, mm)"),
                format!("[{d_first:.4}, {d_last:.4}]"),
                format!(
                    "a range covering the active profile [{d_start:.4}, {d_tip:.4}] mm (within \
                     {COVERAGE_TOLERANCE_MM} mm)"
                ),
            ));
        }
        Ok(MeasuredProfile {
            path: path.to_path_buf(),
            roll_m: roll,
            removed_m: removed,
        })
    }

    /// Material removed at roll distance `rho`, m: linear between the points, the end values
    /// beyond them (only within the coverage tolerance on the active profile).
    pub fn at(&self, rho_m: f64) -> f64 {
        let r = &self.roll_m;
        let n = r.len();
        if rho_m <= r[0] {
            return self.removed_m[0];
        }
        if rho_m >= r[n - 1] {
            return self.removed_m[n - 1];
        }
        let j = r.partition_point(|&x| x <= rho_m).clamp(1, n - 1);
        let t = (rho_m - r[j - 1]) / (r[j] - r[j - 1]);
        self.removed_m[j - 1] + t * (self.removed_m[j] - self.removed_m[j - 1])
    }
}

/// The abscissa and deviation columns of a header: exactly one of `diameter_mm` and
/// `roll_angle_deg`, and `deviation_um` once (a duplicate would make the file ambiguous). The
/// error quotes no header content (it may be any file's first line).
fn columns(cols: &[&str]) -> std::result::Result<(usize, usize), String> {
    let count = |name: &str| cols.iter().filter(|c| **c == name).count();
    let expected = "expected a header with the columns `diameter_mm` (or `roll_angle_deg`) and \
                    `deviation_um`";
    let (d, a, y) = (
        count("diameter_mm"),
        count("roll_angle_deg"),
        count("deviation_um"),
    );
    if d + a > 1 || y > 1 {
        return Err(format!(
            "the header names {} more than once: {expected}, each once",
            if y > 1 {
                "`deviation_um`"
            } else if d > 0 && a > 0 {
                "both `diameter_mm` and `roll_angle_deg` (an abscissa)"
            } else {
                "its abscissa column"
            }
        ));
    }
    let xi = cols
        .iter()
        .position(|c| *c == "diameter_mm" || *c == "roll_angle_deg");
    let yi = cols.iter().position(|c| *c == "deviation_um");
    match (xi, yi) {
        (Some(x), Some(y)) => Ok((x, y)),
        _ => Err(format!(
            "{expected} (this header has {} column(s))",
            cols.len()
        )),
    }
}

/// A field of the file for an error: quoted when short, else only its length.
fn quoted(s: &str) -> String {
    if s.chars().count() <= MAX_QUOTED_CHARS && !s.chars().any(char::is_control) {
        format!("{s:?}")
    } else {
        format!("(a field of {} characters)", s.chars().count())
    }
}

/// A number of the file for an error: as Rust prints it (all its digits, as the file may give
/// them) unless that is long (`1e300`), then in exponent form.
fn short_num(v: f64) -> String {
    let s = format!("{v}");
    if s.len() > 24 {
        format!("{v:e}")
    } else {
        s
    }
}
