//! Reading a user's input file with a size cap: the one check every CSV input shares (measured
//! profiles, duty cycles, speed profiles).

use crate::error::{Error, Result};
use std::io::Read;
use std::path::Path;

/// The file's text, read only when `path` names a regular file of at most `max_bytes` (and
/// never more than that many bytes, should it grow meanwhile); errors name `key` and the path,
/// and say why (empty path, missing, not a regular file, too large, not UTF-8).
pub fn read_capped(key: &str, path: &Path, max_bytes: u64) -> Result<String> {
    let bad = |why: String| {
        Error::invalid(
            key,
            format!("\"{}\"", path.display()),
            format!("a readable CSV file of at most {max_bytes} bytes ({why})"),
        )
    };
    if path.as_os_str().is_empty() {
        return Err(bad("the path is empty".into()));
    }
    let meta = std::fs::metadata(path).map_err(|e| bad(e.to_string()))?;
    if !meta.is_file() {
        return Err(bad("not a regular file".into()));
    }
    if meta.len() > max_bytes {
        return Err(bad(format!("it has {} bytes", meta.len())));
    }
    let f = std::fs::File::open(path).map_err(|e| bad(e.to_string()))?;
    let mut bytes = Vec::new();
    f.take(max_bytes + 1)
        .read_to_end(&mut bytes)
        .map_err(|e| bad(e.to_string()))?;
    if bytes.len() as u64 > max_bytes {
        return Err(bad("it grew while being read".into()));
    }
    String::from_utf8(bytes).map_err(|_| bad("not UTF-8 text".into()))
}
