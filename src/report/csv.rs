//! CSV tables with named, unit-carrying columns. Non-finite numbers are refused so that no NaN
//! reaches an output file.

use crate::error::{Error, Result};
use std::path::Path;

/// A cell of a CSV row.
#[derive(Debug, Clone, PartialEq)]
pub enum Cell {
    /// A number; must be finite.
    Num(f64),
    /// An integer.
    Int(i64),
    /// Text.
    Text(String),
}

impl From<f64> for Cell {
    fn from(v: f64) -> Self {
        Cell::Num(v)
    }
}
impl From<i64> for Cell {
    fn from(v: i64) -> Self {
        Cell::Int(v)
    }
}
impl From<usize> for Cell {
    fn from(v: usize) -> Self {
        Cell::Int(v as i64)
    }
}
impl From<u32> for Cell {
    fn from(v: u32) -> Self {
        Cell::Int(v as i64)
    }
}
impl From<&str> for Cell {
    fn from(v: &str) -> Self {
        Cell::Text(v.to_string())
    }
}
impl From<String> for Cell {
    fn from(v: String) -> Self {
        Cell::Text(v)
    }
}

/// A table: a header of column names (with units, `k_n_per_m`) and rows of cells.
#[derive(Debug, Clone, Default)]
pub struct CsvTable {
    /// Column names.
    pub header: Vec<String>,
    /// Rows, each as long as the header.
    pub rows: Vec<Vec<Cell>>,
}

impl CsvTable {
    /// An empty table with these column names.
    pub fn new<S: AsRef<str>>(header: &[S]) -> Self {
        CsvTable {
            header: header.iter().map(|s| s.as_ref().to_string()).collect(),
            rows: Vec::new(),
        }
    }

    /// Append a row (its length must match the header).
    pub fn push(&mut self, row: Vec<Cell>) {
        debug_assert_eq!(row.len(), self.header.len());
        self.rows.push(row);
    }

    /// Append a row of numbers.
    pub fn push_nums(&mut self, row: &[f64]) {
        self.push(row.iter().map(|&v| Cell::Num(v)).collect());
    }

    /// Render to bytes; errors if a number is not finite or a row has the wrong length.
    pub fn to_bytes(&self) -> Result<Vec<u8>> {
        let mut w = ::csv::Writer::from_writer(Vec::new());
        w.write_record(&self.header)
            .map_err(|e| Error::Numerical(e.to_string()))?;
        for (r, row) in self.rows.iter().enumerate() {
            if row.len() != self.header.len() {
                return Err(Error::Inconsistent(format!(
                    "CSV row {r} has {} cells, header has {}",
                    row.len(),
                    self.header.len()
                )));
            }
            let mut rec = Vec::with_capacity(row.len());
            for (c, cell) in row.iter().enumerate() {
                rec.push(match cell {
                    Cell::Num(v) if v.is_finite() => format_num(*v),
                    Cell::Num(v) => {
                        return Err(Error::Numerical(format!(
                            "non-finite value {v} in column `{}`, row {r}",
                            self.header[c]
                        )))
                    }
                    Cell::Int(i) => i.to_string(),
                    Cell::Text(s) => s.clone(),
                });
            }
            w.write_record(&rec)
                .map_err(|e| Error::Numerical(e.to_string()))?;
        }
        w.into_inner().map_err(|e| Error::Numerical(e.to_string()))
    }

    /// Write atomically to `path`.
    pub fn write(&self, path: &Path) -> Result<()> {
        super::write_atomic(path, &self.to_bytes()?)
    }
}

/// Shortest round-trip representation of a finite float.
pub fn format_num(v: f64) -> String {
    let mut s = String::new();
    push_num(&mut s, v);
    s
}

/// Append [`format_num`]`(v)` to `out` without an intermediate string (the hot path of the
/// ensemble's Poincaré files: a million numbers per batch at the defaults).
pub fn push_num(out: &mut String, v: f64) {
    use std::fmt::Write as _;
    let start = out.len();
    let _ = write!(out, "{v}");
    if out.len() - start > 24 {
        out.truncate(start);
        let _ = write!(out, "{v:e}");
    }
}
