//! Error values shared by every layer. Bad input is an error that names the field, the value and
//! the allowed range; nothing in gearwear panics on user input.

use std::path::PathBuf;

/// Every failure gearwear reports.
#[derive(Debug, thiserror::Error)]
pub enum Error {
    /// A user-supplied value is outside its allowed range (or not finite).
    #[error("invalid value for `{field}`: {value} (allowed: {allowed})")]
    InvalidInput {
        /// Dotted name of the field as the user wrote it (`gear.driving.teeth`, `--load`).
        field: String,
        /// The offending value, as text.
        value: String,
        /// The allowed range or set, in words (`> 0`, `(0, 0.5)`, `integer >= 7`).
        allowed: String,
    },
    /// The gear design is not realisable (undercut, pointed tip, interference, contact ratio < 1).
    #[error("gear design check failed: {0}")]
    Design(String),
    /// A file could not be parsed.
    #[error("cannot parse {path}: {message}")]
    Parse {
        /// The file.
        path: PathBuf,
        /// What is wrong, with line/column where known.
        message: String,
    },
    /// Input/output failure on a path.
    #[error("{path}: {cause}")]
    Io {
        /// The path involved.
        path: PathBuf,
        /// The underlying error (kept out of the `source()` chain: the message already says it,
        /// and `{:#}` would print it twice).
        cause: std::io::Error,
    },
    /// GPU adapter, device or shader failure.
    #[error("GPU: {0}")]
    Gpu(String),
    /// A numerical procedure did not converge or produced a non-finite value.
    #[error("numerical failure: {0}")]
    Numerical(String),
    /// Output shards or checkpoints that do not belong together.
    #[error("inconsistent run data: {0}")]
    Inconsistent(String),
}

/// Result alias used across the library.
pub type Result<T> = std::result::Result<T, Error>;

impl Error {
    /// Build an [`Error::InvalidInput`].
    pub fn invalid(
        field: impl Into<String>,
        value: impl std::fmt::Display,
        allowed: impl Into<String>,
    ) -> Self {
        Error::InvalidInput {
            field: field.into(),
            value: value.to_string(),
            allowed: allowed.into(),
        }
    }

    /// Wrap an I/O error with the path it concerns.
    pub fn io(path: impl Into<PathBuf>, cause: std::io::Error) -> Self {
        Error::Io {
            path: path.into(),
            cause,
        }
    }
}

/// A number for a message: as Rust prints it when that is short (`0.04`, `1000`), else in
/// exponent form (`1e300`, `-1e-16`), never 300 digits.
pub fn fmt_num(v: f64) -> String {
    let s = format!("{v}");
    if s.len() > 10 {
        format!("{v:e}")
    } else {
        s
    }
}

/// Check that `value` is finite and lies in `[lo, hi]`; the error names `field` and the range.
pub fn check_range(field: &str, value: f64, lo: f64, hi: f64) -> Result<f64> {
    if value.is_finite() && value >= lo && value <= hi {
        Ok(value)
    } else {
        Err(Error::invalid(
            field,
            fmt_num(value),
            format!("[{}, {}]", fmt_num(lo), fmt_num(hi)),
        ))
    }
}

/// Check that `value` is finite and strictly positive.
pub fn check_positive(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value > 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(field, fmt_num(value), "> 0 and finite"))
    }
}

/// Check that `value` is finite and not negative.
pub fn check_non_negative(field: &str, value: f64) -> Result<f64> {
    if value.is_finite() && value >= 0.0 {
        Ok(value)
    } else {
        Err(Error::invalid(field, fmt_num(value), ">= 0 and finite"))
    }
}

/// `text` with every command-line flag spelled as the Python keyword argument the wrapper
/// renames it to (`--wear-tol` -> `wear_tol`; a placeholder after it joins with `=`:
/// `--profile FILE` -> `profile=FILE`), for messages the Python package passes on from
/// library checks made under the flags' names. A `--` inside a word or before no lowercase
/// letter (`-->`, `a--b`) is left as it is.
pub fn keyword_spelling(text: &str) -> String {
    let b = text.as_bytes();
    let mut out = String::with_capacity(text.len());
    let mut i = 0;
    while i < b.len() {
        let flag = b[i..].starts_with(b"--")
            && (i == 0
                || !(b[i - 1].is_ascii_alphanumeric() || b[i - 1] == b'-' || b[i - 1] == b'_'))
            && b.get(i + 2).is_some_and(|c| c.is_ascii_lowercase());
        if !flag {
            let ch = text[i..].chars().next().expect("inside the text");
            out.push(ch);
            i += ch.len_utf8();
            continue;
        }
        let len = b[i + 2..]
            .iter()
            .take_while(|c| c.is_ascii_lowercase() || c.is_ascii_digit() || **c == b'-')
            .count();
        let name = text[i + 2..i + 2 + len].trim_end_matches('-');
        out.push_str(&name.replace('-', "_"));
        i += 2 + name.len();
        // A placeholder (`FILE`, `N`, `DIR`) right after the flag is its value.
        if let Some(p) = text[i..].strip_prefix(' ') {
            let k = p
                .bytes()
                .take_while(|c| c.is_ascii_uppercase() || *c == b'_')
                .count();
            let ends = p[k..]
                .chars()
                .next()
                .map_or(true, |c| !c.is_ascii_alphanumeric());
            if k > 0 && ends {
                out.push('=');
                out.push_str(&p[..k]);
                i += 1 + k;
            }
        }
    }
    out
}

/// `e` with its flags spelled as Python keywords ([`keyword_spelling`]): the field, the value,
/// the allowed range and the text of a numerical or consistency failure.
pub fn with_keyword_spelling(e: Error) -> Error {
    let k = keyword_spelling;
    match e {
        Error::InvalidInput {
            field,
            value,
            allowed,
        } => Error::InvalidInput {
            field: k(&field),
            value: k(&value),
            allowed: k(&allowed),
        },
        Error::Numerical(m) => Error::Numerical(k(&m)),
        Error::Inconsistent(m) => Error::Inconsistent(k(&m)),
        other => other,
    }
}
