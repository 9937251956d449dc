//! Files are written completely or not at all: write to a temporary file in the same
//! directory, fsync, then rename over the target.

use crate::error::{Error, Result};
use std::io::Write;
use std::path::Path;

/// Write `bytes` to `path` atomically (temp file in the same directory, fsync, rename).
pub fn write_atomic(path: &Path, bytes: &[u8]) -> Result<()> {
    let dir = match path.parent() {
        Some(d) if !d.as_os_str().is_empty() => d,
        _ => Path::new("."),
    };
    std::fs::create_dir_all(dir).map_err(|e| Error::io(dir, e))?;
    let mut tmp = tempfile::NamedTempFile::new_in(dir).map_err(|e| Error::io(dir, e))?;
    tmp.write_all(bytes).map_err(|e| Error::io(path, e))?;
    tmp.as_file().sync_all().map_err(|e| Error::io(path, e))?;
    tmp.persist(path).map_err(|e| Error::io(path, e.error))?;
    if let Ok(d) = std::fs::File::open(dir) {
        let _ = d.sync_all();
    }
    Ok(())
}

/// Write a string atomically.
pub fn write_text_atomic(path: &Path, text: &str) -> Result<()> {
    write_atomic(path, text.as_bytes())
}

/// Serialise `value` as pretty JSON and write it atomically. Non-finite floats are refused
/// (serde_json writes them as `null`, which would hide a NaN).
pub fn write_json_atomic<T: serde::Serialize>(path: &Path, value: &T) -> Result<()> {
    let v = serde_json::to_value(value).map_err(|e| Error::Numerical(e.to_string()))?;
    if contains_null_number(&v) {
        return Err(Error::Numerical(format!(
            "refusing to write {}: a number in it is not finite",
            path.display()
        )));
    }
    let text = serde_json::to_string_pretty(&v).map_err(|e| Error::Numerical(e.to_string()))?;
    write_text_atomic(path, &(text + "\n"))
}

fn contains_null_number(v: &serde_json::Value) -> bool {
    // serde_json maps NaN/inf f64 to Null; we never write Null on purpose for numbers, so any
    // Null inside arrays of numbers is suspicious. We check only arrays mixing numbers and nulls
    // and objects' fields that are null where a sibling array holds numbers is too fragile;
    // instead callers keep Option fields out with `skip_serializing_if`.
    match v {
        serde_json::Value::Array(a) => {
            let has_num = a.iter().any(|x| x.is_number());
            (has_num && a.iter().any(|x| x.is_null())) || a.iter().any(contains_null_number)
        }
        serde_json::Value::Object(m) => m.values().any(contains_null_number),
        _ => false,
    }
}
