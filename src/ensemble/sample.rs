//! `--sample NAME=DIST`: Monte Carlo distributions of a parameter.
//!
//! `lognormal:MEDIAN:SIGMA` (`exp(ln MEDIAN + SIGMA z)`), `normal:MEAN:SD`, `uniform:LO:HI`.
//! Draws outside the parameter's domain ([`Param::domain`], e.g. a negative backlash from a
//! normal) are redrawn from the next block of the same stream, so the sample follows the
//! distribution truncated to the domain; a distribution with almost no mass in the domain is an
//! error rather than an endless loop.

use super::param::Param;
use super::rng::Stream;
use crate::error::{Error, Result};
use serde::{Deserialize, Serialize};

/// Redraws allowed before a sample is declared impossible.
pub const MAX_REDRAWS: u32 = 64;

/// A probability distribution of one parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "lowercase")]
pub enum Distribution {
    /// Log-normal with median `median` (> 0) and log-standard deviation `sigma` (>= 0).
    Lognormal {
        /// Median, in the parameter's unit.
        median: f64,
        /// Standard deviation of `ln(value)`.
        sigma: f64,
    },
    /// Normal with mean `mean` and standard deviation `sd` (>= 0).
    Normal {
        /// Mean.
        mean: f64,
        /// Standard deviation.
        sd: f64,
    },
    /// Uniform on `[lo, hi]`, `lo <= hi`.
    Uniform {
        /// Lower end.
        lo: f64,
        /// Upper end.
        hi: f64,
    },
}

/// One sampled parameter.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Sample {
    /// The parameter.
    pub param: Param,
    /// Its distribution.
    pub dist: Distribution,
}

impl Sample {
    /// Parse `NAME=lognormal:MEDIAN:SIGMA`, `NAME=normal:MEAN:SD` or `NAME=uniform:LO:HI`.
    pub fn parse(text: &str) -> Result<Sample> {
        Self::parse_as(text, "--sample")
    }

    /// [`Sample::parse`], naming the input `field` in errors (`--sample` on the command line, `sample`
    /// in Python).
    pub fn parse_as(text: &str, field: &str) -> Result<Sample> {
        let bad = |why: &str| {
            Error::invalid(
                field,
                format!("`{text}`"),
                format!(
                    "NAME=lognormal:MEDIAN:SIGMA, NAME=normal:MEAN:SD or NAME=uniform:LO:HI ({why})"
                ),
            )
        };
        let (name, rest) = text.split_once('=').ok_or_else(|| bad("missing `=`"))?;
        let param = Param::parse(name, field)?;
        let parts: Vec<&str> = rest.split(':').collect();
        if parts.len() != 3 {
            return Err(bad(&format!(
                "expected DIST:A:B, found {} `:`-separated fields",
                parts.len()
            )));
        }
        let num = |s: &str, what: &str| -> Result<f64> {
            let v: f64 = s
                .trim()
                .parse()
                .map_err(|_| bad(&format!("{what} `{s}` is not a number")))?;
            if !v.is_finite() {
                return Err(Error::invalid(
                    format!("--sample {} {what}", param.name()),
                    v,
                    "finite",
                ));
            }
            Ok(v)
        };
        let field_of = |what: &str| format!("--sample {} {what}", param.name());
        let (lo, hi) = param.domain();
        let dist = match parts[0].trim() {
            "lognormal" => {
                let median = num(parts[1], "MEDIAN")?;
                let sigma = num(parts[2], "SIGMA")?;
                if median <= 0.0 || median > hi {
                    return Err(Error::invalid(
                        field_of("MEDIAN"),
                        median,
                        format!("> 0 and <= {hi}"),
                    ));
                }
                if !(0.0..=10.0).contains(&sigma) {
                    return Err(Error::invalid(field_of("SIGMA"), sigma, "[0, 10]"));
                }
                Distribution::Lognormal { median, sigma }
            }
            "normal" => {
                let mean = num(parts[1], "MEAN")?;
                let sd = num(parts[2], "SD")?;
                param.check(&field_of("MEAN"), mean)?;
                if sd < 0.0 || sd > hi - lo {
                    return Err(Error::invalid(
                        field_of("SD"),
                        sd,
                        format!("[0, {}]", hi - lo),
                    ));
                }
                Distribution::Normal { mean, sd }
            }
            "uniform" => {
                let a = param.check(&field_of("LO"), num(parts[1], "LO")?)?;
                let b = param.check(&field_of("HI"), num(parts[2], "HI")?)?;
                if a > b {
                    return Err(Error::invalid(field_of("HI"), b, format!(">= LO ({a})")));
                }
                Distribution::Uniform { lo: a, hi: b }
            }
            other => return Err(bad(&format!("unknown distribution `{other}`"))),
        };
        Ok(Sample { param, dist })
    }

    /// One raw draw from block `block` of `stream` (before the domain check).
    fn raw(&self, stream: &Stream, block: u32) -> f64 {
        match self.dist {
            Distribution::Lognormal { median, sigma } => {
                (median.ln() + sigma * stream.standard_normal(block)).exp()
            }
            Distribution::Normal { mean, sd } => mean + sd * stream.standard_normal(block),
            Distribution::Uniform { lo, hi } => {
                let u = stream.uniform_pair(block)[0];
                (lo + (hi - lo) * u).clamp(lo, hi)
            }
        }
    }

    /// The value of trajectory `id` under `seed`: a function of `(seed, id, parameter)` only.
    pub fn draw(&self, seed: u64, id: u64) -> Result<f64> {
        let stream = Stream::new(seed, id, self.param.index() as u32);
        let (lo, hi) = self.param.domain();
        for block in 0..MAX_REDRAWS {
            let v = self.raw(&stream, block);
            if v.is_finite() && v >= lo && v <= hi {
                return Ok(v);
            }
        }
        Err(Error::invalid(
            format!("--sample {}", self.param.name()),
            format!("{:?}", self.dist),
            format!(
                "a distribution with appreciable probability inside [{lo}, {hi}] \
                 ({MAX_REDRAWS} draws for trajectory {id} all fell outside)"
            ),
        ))
    }
}

impl std::fmt::Display for Sample {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        let name = self.param.name();
        match self.dist {
            Distribution::Lognormal { median, sigma } => {
                write!(f, "{name}=lognormal:{median}:{sigma}")
            }
            Distribution::Normal { mean, sd } => write!(f, "{name}=normal:{mean}:{sd}"),
            Distribution::Uniform { lo, hi } => write!(f, "{name}=uniform:{lo}:{hi}"),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_each_distribution() {
        let s = Sample::parse("wear_coefficient=lognormal:1e-16:0.5").unwrap();
        assert_eq!(s.param, Param::WearCoefficient);
        assert_eq!(
            s.dist,
            Distribution::Lognormal {
                median: 1e-16,
                sigma: 0.5
            }
        );
        assert!(Sample::parse("load=normal:0.06:0.01").is_ok());
        assert!(Sample::parse("backlash=uniform:0.4:0.6").is_ok());
    }

    #[test]
    fn lognormal_median_and_uniform_range() {
        // Median of 20001 log-normal draws within 2 % of the stated median (standard error of
        // the sample median = 1.2533 sigma median / sqrt(n) = 0.44 % here).
        let s = Sample::parse("wear_coefficient=lognormal:2e-16:0.5").unwrap();
        let mut v: Vec<f64> = (0..20001).map(|i| s.draw(3, i).unwrap()).collect();
        v.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert!((v[10000] / 2e-16 - 1.0).abs() < 0.02, "median {}", v[10000]);
        let u = Sample::parse("backlash=uniform:0.4:0.6").unwrap();
        for i in 0..1000 {
            let x = u.draw(1, i).unwrap();
            assert!((0.4..=0.6).contains(&x));
        }
    }

    #[test]
    fn normal_is_truncated_to_the_domain() {
        let s = Sample::parse("backlash=normal:0.05:0.1").unwrap();
        for i in 0..2000 {
            assert!(s.draw(9, i).unwrap() >= 0.0);
        }
        let impossible = Sample::parse("damping=normal:0:10").unwrap();
        // Mass in [0, 10] is about a third, so this still works ...
        assert!(impossible.draw(1, 1).is_ok());
        // ... but a point mass outside the domain is an error, not a hang.
        let s = Sample {
            param: Param::Damping,
            dist: Distribution::Normal {
                mean: -5.0,
                sd: 0.0,
            },
        };
        assert!(s.draw(1, 1).unwrap_err().to_string().contains("damping"));
    }

    #[test]
    fn errors_name_the_problem() {
        for (text, needle) in [
            ("load", "missing `=`"),
            ("load=normal:1", "DIST:A:B"),
            ("load=beta:1:2", "unknown distribution `beta`"),
            ("load=normal:x:1", "MEAN `x`"),
            ("load=normal:0.1:-1", "SD"),
            ("wear_coefficient=lognormal:0:1", "MEDIAN"),
            ("load=uniform:0.2:0.1", ">= LO"),
            ("load=uniform:0:inf", "finite"),
            ("nope=uniform:0:1", "one of load"),
        ] {
            let e = Sample::parse(text).unwrap_err().to_string();
            assert!(e.contains(needle), "{text}: {e}");
        }
    }
}
