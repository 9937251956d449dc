//! `--sample NAME=DIST`: Monte Carlo distributions of a parameter.
//!
//! `lognormal:MEDIAN:SIGMA` (`exp(ln MEDIAN + SIGMA z)`), `normal:MEAN:SD`, `uniform:LO:HI`,
//! and the discrete `choice:V1:V2:...` (one of the listed values, each with probability
//! `1/n`; a value listed twice counts twice). Draws outside the parameter's domain
//! ([`Param::domain`], e.g. a negative backlash from a normal) are redrawn from the next block
//! of the same stream, so the sample follows the distribution truncated to the domain; a
//! distribution with almost no mass in the domain is an error rather than an endless loop. The
//! scenario-only physical inputs ([`Param::SCENARIO_ONLY`]) are not redrawn
//! ([`Param::redraws`]): their scenarios check each draw and name it when out of range.
//!
//! `viscosity_grade` is discrete: only `choice:` of ISO 3448 grades (`choice:150:220:320`).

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
    /// One of `values` (1 to [`MAX_CHOICES`]), each with probability `1 / n`.
    Choice {
        /// The values, in the order given.
        values: Vec<f64>,
    },
}

/// Most values of a `choice:` distribution.
pub const MAX_CHOICES: usize = 64;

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
                    "NAME=lognormal:MEDIAN:SIGMA, NAME=normal:MEAN:SD, NAME=uniform:LO:HI or \
                     NAME=choice:V1:V2:... ({why})"
                ),
            )
        };
        let (name, rest) = text.split_once('=').ok_or_else(|| bad("missing `=`"))?;
        let param = Param::parse(name, field)?;
        let parts: Vec<&str> = rest.split(':').collect();
        let field_of = |what: &str| format!("--sample {} {what}", param.name());
        if param == Param::ViscosityGrade && parts[0].trim() != "choice" {
            return Err(Error::invalid(
                field_of("DIST"),
                format!("`{}`", parts[0].trim()),
                "choice:VG1:VG2:... (the viscosity grade is discrete: ISO 3448 grades, e.g. \
                 choice:150:220:320)",
            ));
        }
        if parts[0].trim() == "choice" {
            return Self::parse_choice(param, &parts[1..], &bad);
        }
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

    /// `choice:V1:V2:...` of `param` (`values` the fields after `choice`): each value finite, in
    /// the domain, and for `viscosity_grade` an ISO 3448 grade.
    fn parse_choice(param: Param, values: &[&str], bad: &dyn Fn(&str) -> Error) -> Result<Sample> {
        if values.is_empty() || values.len() > MAX_CHOICES || values == [""] {
            return Err(bad(&format!(
                "choice needs 1 to {MAX_CHOICES} values, found {}",
                values.len()
            )));
        }
        let field = format!("--sample {} choice", param.name());
        let mut out = Vec::with_capacity(values.len());
        for v in values {
            let x: f64 = v
                .trim()
                .parse()
                .map_err(|_| bad(&format!("choice value `{v}` is not a number")))?;
            param.check(&field, x)?;
            if param == Param::ViscosityGrade
                && !crate::lubrication::oil::ISO_VG_GRADES
                    .iter()
                    .any(|&g| g as f64 == x)
            {
                return Err(Error::invalid(
                    field,
                    crate::error::fmt_num(x),
                    format!(
                        "an ISO 3448 viscosity grade: {:?}",
                        crate::lubrication::oil::ISO_VG_GRADES
                    ),
                ));
            }
            out.push(x);
        }
        Ok(Sample {
            param,
            dist: Distribution::Choice { values: out },
        })
    }

    /// One raw draw from block `block` of `stream` (before the domain check).
    fn raw(&self, stream: &Stream, block: u32) -> f64 {
        match self.dist {
            Distribution::Choice { ref values } => {
                // u in (0, 1): floor(u n) in [0, n - 1]; the min guards the rounding at u n = n.
                let u = stream.uniform_pair(block)[0];
                values[((u * values.len() as f64) as usize).min(values.len() - 1)]
            }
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
        let stream = Stream::new(seed, id, self.param.stream_word());
        let (lo, hi) = self.param.domain();
        if !self.param.redraws() {
            // Kept as drawn: the scenario checks it against its configuration's range.
            return Ok(self.raw(&stream, 0));
        }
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
            Distribution::Choice { ref values } => {
                write!(f, "{name}=choice")?;
                for v in values {
                    write!(f, ":{v}")?;
                }
                Ok(())
            }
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

    /// `choice:` draws only its values, each about `1/n` of the time, and prints back as parsed.
    #[test]
    fn choice_draws_its_values() {
        let s = Sample::parse("torque_nm=choice:40:50:65").unwrap();
        assert_eq!(s.to_string(), "torque_nm=choice:40:50:65");
        let mut n = [0usize; 3];
        for i in 0..3000 {
            let v = s.draw(5, i).unwrap();
            n[[40.0, 50.0, 65.0].iter().position(|&x| x == v).unwrap()] += 1;
        }
        // 1000 expected each, binomial sd sqrt(3000 x 1/3 x 2/3) = 25.8: within 4 sd.
        assert!(n.iter().all(|&k| (897..=1103).contains(&k)), "{n:?}");
        let one = Sample::parse("backlash=choice:0.5").unwrap();
        assert_eq!(one.draw(1, 7).unwrap(), 0.5);
        let e = Sample::parse("backlash=choice:0.5:-1")
            .unwrap_err()
            .to_string();
        assert!(e.contains("backlash choice") && e.contains("-1"), "{e}");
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
