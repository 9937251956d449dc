//! The speed profile of a run-up or coast-down ([`super::runup`]): the mesh frequency ratio
//! `w_h(tau)` piecewise linear in the nondimensional time `tau = omega_n t`, its phase integral
//! in closed form, the conversion from driven-gear speeds (rpm) and seconds, and the CSV
//! import of a measured speed profile (`time_s, driven_speed_rpm`).
//!
//! **Phase.** The mesh phase is the integral of the mesh frequency (physics.md §10),
//! `phi(tau) = integral_0^tau w_h(s) ds`: on the segment `[tau_k, tau_k+1]` with slope
//! `a_k = (w_k+1 - w_k) / (tau_k+1 - tau_k)`, `phi = phi_k + w_k s + a_k s^2 / 2`,
//! `s = tau - tau_k`, the knots' `phi_k` summed once in f64. The integrator reads the phase as
//! the deviation from a reference frequency, `D(tau) = phi(tau) - w_ref tau` (the same closed
//! form with `w_k - w_ref`), so that at a constant speed `w_ref` the deviation is exactly 0.
//!
//! **Speed.** As everywhere in gearwear (the scenario sampling of `driven_speed_rpm`,
//! [`crate::wear::scenarios`]), the mesh frequency ratio is proportional to the driven speed
//! and the natural frequency does not depend on it: `w_h = omega x n / n_cfg`, with `omega`
//! the configured `[dynamics] omega` at the configured `[operating] driven_speed_rpm` `n_cfg`.
//! The same pair fixes the natural frequency the seconds are converted with:
//! `omega_n = z_2 (2 pi n_cfg / 60) / omega` rad/s (`z_2` the driven gear's teeth), so that
//! `tau = omega_n t`.

use crate::config::Config;
use crate::error::{Error, Result};
use serde::Serialize;

/// Largest speed-profile file read, bytes.
pub const MAX_PROFILE_BYTES: u64 = 64 << 20;

/// Allowed driven speeds, rpm (the range of a sampled `driven_speed_rpm`).
pub const SPEED_RANGE_RPM: (f64, f64) = (1e-6, 1e6);

/// `w_h(tau)` piecewise linear through knots `(tau_k, w_k)`, `tau_0 = 0`, strictly increasing.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SpeedProfile {
    /// Knot times, nondimensional (`tau = omega_n t`).
    pub tau: Vec<f64>,
    /// Mesh frequency ratio `w_h` at the knots.
    pub omega: Vec<f64>,
    /// `phi(tau_k)`, rad (closed form, summed in f64).
    #[serde(skip)]
    phase_rad: Vec<f64>,
}

impl SpeedProfile {
    /// The profile through `(tau_k, w_k)`: at least two knots, `tau_0 = 0`, times strictly
    /// increasing and finite, every `w_k` finite and `> 0`.
    pub fn new(tau: Vec<f64>, omega: Vec<f64>) -> Result<Self> {
        if tau.len() != omega.len() || tau.len() < 2 {
            return Err(Error::invalid(
                "speed profile",
                format!("{} times and {} speeds", tau.len(), omega.len()),
                "at least two (time, speed) points",
            ));
        }
        if tau[0] != 0.0 {
            return Err(Error::invalid("speed profile time[0]", tau[0], "0"));
        }
        for k in 1..tau.len() {
            if !(tau[k].is_finite() && tau[k] > tau[k - 1]) {
                return Err(Error::invalid(
                    format!("speed profile time[{k}]"),
                    tau[k],
                    format!("finite and > time[{}] ({})", k - 1, tau[k - 1]),
                ));
            }
        }
        if let Some((k, w)) = omega
            .iter()
            .enumerate()
            .find(|(_, w)| !(w.is_finite() && **w > 0.0))
        {
            return Err(Error::invalid(
                format!("speed profile w_h[{k}]"),
                w,
                "finite and > 0",
            ));
        }
        let mut phase_rad = vec![0.0; tau.len()];
        for k in 1..tau.len() {
            let s = tau[k] - tau[k - 1];
            phase_rad[k] = phase_rad[k - 1] + 0.5 * (omega[k - 1] + omega[k]) * s;
        }
        Ok(SpeedProfile {
            tau,
            omega,
            phase_rad,
        })
    }

    /// The linear ramp from `w_from` to `w_to` over `duration_tau`.
    pub fn linear(w_from: f64, w_to: f64, duration_tau: f64) -> Result<Self> {
        if !(duration_tau.is_finite() && duration_tau > 0.0) {
            return Err(Error::invalid(
                "ramp duration (tau)",
                duration_tau,
                "finite and > 0",
            ));
        }
        Self::new(vec![0.0, duration_tau], vec![w_from, w_to])
    }

    /// The same profile run backwards in time: `w(T - tau)` (a run-up becomes its coast-down).
    pub fn reversed(&self) -> Self {
        let end = self.duration_tau();
        let tau = self.tau.iter().rev().map(|t| end - t).collect();
        let omega = self.omega.iter().rev().copied().collect();
        Self::new(tau, omega).expect("the reverse of a valid profile is valid")
    }

    /// The profile with a constant segment of `settle_tau` at its first speed before it
    /// (the settling at the start speed; `settle_tau = 0` leaves it unchanged).
    pub fn with_settling(&self, settle_tau: f64) -> Result<Self> {
        if settle_tau == 0.0 {
            return Ok(self.clone());
        }
        let mut tau = vec![0.0];
        tau.extend(self.tau.iter().map(|t| t + settle_tau));
        let mut omega = vec![self.omega[0]];
        omega.extend_from_slice(&self.omega);
        Self::new(tau, omega)
    }

    /// Duration `tau_end`.
    pub fn duration_tau(&self) -> f64 {
        *self.tau.last().expect("at least two knots")
    }

    /// Smallest and largest `w_h` (at knots: the profile is linear between them).
    pub fn omega_range(&self) -> (f64, f64) {
        self.omega
            .iter()
            .fold((f64::INFINITY, 0.0_f64), |(lo, hi), &w| {
                (lo.min(w), hi.max(w))
            })
    }

    /// The segment holding `tau` (the last one past the end) and `s = tau - tau_k`.
    fn segment(&self, tau: f64) -> (usize, f64) {
        let k = self
            .tau
            .partition_point(|&t| t <= tau)
            .clamp(1, self.tau.len() - 1)
            - 1;
        (k, tau - self.tau[k])
    }

    /// Slope `a_k` of segment `k`.
    fn slope(&self, k: usize) -> f64 {
        (self.omega[k + 1] - self.omega[k]) / (self.tau[k + 1] - self.tau[k])
    }

    /// `w_h(tau)` (linear between the knots, the last segment extended past the end).
    pub fn omega_at(&self, tau: f64) -> f64 {
        let (k, s) = self.segment(tau);
        self.omega[k] + self.slope(k) * s
    }

    /// The mesh phase `phi(tau) = integral_0^tau w_h`, rad, in closed form.
    pub fn phase_rad(&self, tau: f64) -> f64 {
        let (k, s) = self.segment(tau);
        self.phase_rad[k] + s * (self.omega[k] + 0.5 * self.slope(k) * s)
    }

    /// `D(tau_k)` at every knot for the reference `w_ref`: the sum over the segments before
    /// knot `k` of `((w_j-1 + w_j) / 2 - w_ref) (tau_j - tau_j-1)`, in f64 (what
    /// [`Self::phase_deviation_rad`] reads).
    pub fn deviation_knots(&self, w_ref: f64) -> Vec<f64> {
        let mut d = vec![0.0; self.tau.len()];
        for j in 1..self.tau.len() {
            let s = self.tau[j] - self.tau[j - 1];
            d[j] = d[j - 1] + (0.5 * (self.omega[j - 1] + self.omega[j]) - w_ref) * s;
        }
        d
    }

    /// `D(tau) = phi(tau) - w_ref tau`, rad, in closed form without the cancellation of the
    /// difference: `D_k + (w_k - w_ref) s + a_k s^2 / 2` with `D_k` of
    /// [`Self::deviation_knots`]`(w_ref)`. Exactly 0 where the profile is constant at `w_ref`
    /// from the start.
    pub fn phase_deviation_rad(&self, knots: &[f64], tau: f64, w_ref: f64) -> f64 {
        let (k, s) = self.segment(tau);
        let a = self.slope(k);
        knots[k] + (self.omega[k] - w_ref) * s + 0.5 * a * s * s
    }
}

/// The conversion between driven speeds and seconds and the nondimensional `w_h` and `tau`
/// (the module docs: `w_h = omega n / n_cfg`, `tau = omega_n t`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct SpeedScale {
    /// `w_h` per rpm of the driven gear (`omega / n_cfg`).
    pub omega_per_rpm: f64,
    /// Natural frequency `omega_n`, rad/s.
    pub natural_frequency_rad_s: f64,
}

impl SpeedScale {
    /// The scale of `config`: `[dynamics] omega` at `[operating] driven_speed_rpm`, and the
    /// driven gear's teeth.
    pub fn from_config(config: &Config) -> Result<Self> {
        let n_cfg = config.operating.driven_speed_rpm;
        let w_cfg = config.dynamics.omega;
        let z2 = config.gear.driven.teeth as f64;
        if !(n_cfg.is_finite() && n_cfg > 0.0) {
            return Err(Error::invalid(
                "operating.driven_speed_rpm",
                n_cfg,
                "> 0 (the speed at which [dynamics] omega holds)",
            ));
        }
        if !(w_cfg.is_finite() && w_cfg > 0.0 && z2 > 0.0) {
            return Err(Error::invalid("dynamics.omega", w_cfg, "> 0"));
        }
        let omega_h_rad_s = z2 * n_cfg * std::f64::consts::TAU / 60.0;
        Ok(SpeedScale {
            omega_per_rpm: w_cfg / n_cfg,
            natural_frequency_rad_s: omega_h_rad_s / w_cfg,
        })
    }

    /// `w_h` at a driven speed, rpm.
    pub fn omega_of_rpm(&self, rpm: f64) -> f64 {
        self.omega_per_rpm * rpm
    }

    /// The driven speed, rpm, at `w_h`.
    pub fn rpm_of_omega(&self, omega: f64) -> f64 {
        omega / self.omega_per_rpm
    }

    /// `tau` of a time in seconds.
    pub fn tau_of_s(&self, t_s: f64) -> f64 {
        t_s * self.natural_frequency_rad_s
    }

    /// Seconds of a nondimensional time.
    pub fn s_of_tau(&self, tau: f64) -> f64 {
        tau / self.natural_frequency_rad_s
    }

    /// The profile of measured points `(time_s, driven_speed_rpm)` (times from the first).
    pub fn profile(&self, points: &[[f64; 2]]) -> Result<SpeedProfile> {
        let t0 = points.first().map_or(0.0, |p| p[0]);
        SpeedProfile::new(
            points.iter().map(|p| self.tau_of_s(p[0] - t0)).collect(),
            points.iter().map(|p| self.omega_of_rpm(p[1])).collect(),
        )
    }
}

/// Check a driven speed given as `field`, rpm.
pub fn check_speed_rpm(field: &str, rpm: f64) -> Result<()> {
    let (lo, hi) = SPEED_RANGE_RPM;
    if !(rpm >= lo && rpm <= hi) {
        return Err(Error::invalid(
            field,
            crate::error::fmt_num(rpm),
            format!("a driven speed in [{lo:e}, {hi:e}] rpm (0 or negative: no mesh frequency)"),
        ));
    }
    Ok(())
}

/// Parse a speed-profile CSV: columns `time_s` and `driven_speed_rpm` (others ignored, `#`
/// comments), one point per row, every field a finite number (an empty field is a gap), time
/// strictly increasing, speeds in [`SPEED_RANGE_RPM`]. Errors name `name`, the row (from 1,
/// after the header) and the column. Returns `(time_s, driven_speed_rpm)` per row.
pub fn parse_profile_csv(text: &str, name: &str) -> Result<Vec<[f64; 2]>> {
    let perr = |message: String| Error::Parse {
        path: name.into(),
        message,
    };
    let mut rdr = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .trim(csv::Trim::All)
        .from_reader(text.as_bytes());
    let header = rdr.headers().map_err(|e| perr(e.to_string()))?.clone();
    let col = |k: &str| {
        header.iter().position(|c| c == k).ok_or_else(|| {
            perr(format!(
                "no `{k}` column (a speed profile has columns time_s, driven_speed_rpm)"
            ))
        })
    };
    let (ti, ni) = (col("time_s")?, col("driven_speed_rpm")?);
    let mut points: Vec<[f64; 2]> = Vec::new();
    for (r, rec) in rdr.records().enumerate() {
        let rec = rec.map_err(|e| perr(format!("row {}: {e}", r + 1)))?;
        let field = |i: usize, c: &str| -> Result<f64> {
            let s = rec.get(i).unwrap_or("");
            let key = format!("{name} row {}, {c}", r + 1);
            if s.is_empty() {
                return Err(Error::invalid(
                    key,
                    "empty",
                    "a number (an empty field is a gap)",
                ));
            }
            s.parse::<f64>()
                .ok()
                .filter(|v| v.is_finite())
                .ok_or_else(|| Error::invalid(key, format!("`{s}`"), "a finite number"))
        };
        let (t, n) = (field(ti, "time_s")?, field(ni, "driven_speed_rpm")?);
        if let Some(prev) = points.last() {
            if t <= prev[0] {
                return Err(Error::invalid(
                    format!("{name} row {}, time_s", r + 1),
                    crate::error::fmt_num(t),
                    format!(
                        "> the previous row's time_s ({}): time strictly increasing",
                        crate::error::fmt_num(prev[0])
                    ),
                ));
            }
        }
        check_speed_rpm(&format!("{name} row {}, driven_speed_rpm", r + 1), n)?;
        points.push([t, n]);
    }
    if points.len() < 2 {
        return Err(perr(format!(
            "{} data row(s); a speed profile needs at least two",
            points.len()
        )));
    }
    Ok(points)
}

/// Read and parse a speed-profile file ([`parse_profile_csv`]), at most [`MAX_PROFILE_BYTES`].
pub fn read_profile_csv(path: &std::path::Path) -> Result<Vec<[f64; 2]>> {
    let text = crate::io::read::read_capped("--profile", path, MAX_PROFILE_BYTES)?;
    parse_profile_csv(&text, &path.display().to_string())
}
