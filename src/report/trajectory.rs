//! One trajectory's files: its CSV files and four plots (time history, phase portrait with the
//! Poincaré points, Poincaré map, log spectrum) and its summary JSON, for `gearwear simulate`
//! and the eight cases of `gearwear reproduce` (the run itself is [`crate::simulation`]).

use crate::analysis::{self, Regime, TrajectoryAnalysis};
use crate::backend::{EnsembleSolution, TrajectoryStatus};
use crate::dynamics::model::{consts_in, with_model, Model, SVec};
use crate::dynamics::phase::{node_rows, phase_at};
use crate::dynamics::rk4::{rk4_step, StepSizes};
use crate::dynamics::{forcing_nodes, EnsembleProblem};
use crate::error::Result;
use crate::io::csv::{Cell, CsvTable};
use crate::plot::Plot;
use crate::simulation::{Convergence, Simulation};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Re-integrate `periods` mesh periods from Poincaré point `start` (a whole state at phase 0)
/// with the shared f64 RK4 step, recording `(tau, x, x')` at every `every`-th step (tau counted
/// from the start point). In f64 this retraces the backend's own trajectory step for step.
pub fn continuation(
    problem: &EnsembleProblem,
    i: usize,
    start: &[f64],
    periods: u32,
    every: u32,
) -> Vec<[f64; 3]> {
    with_model!(problem.model, M => continuation_of::<M>(problem, i, start, periods, every))
}

fn continuation_of<M: Model>(
    problem: &EnsembleProblem,
    i: usize,
    start: &[f64],
    periods: u32,
    every: u32,
) -> Vec<[f64; 3]> {
    let p = &problem.trajectories[i];
    let s = problem.settings.steps_per_period;
    let forcing = forcing_nodes(s, problem.psi_rad);
    let rows = node_rows::<f64>(&problem.tables[p.stiffness_index as usize], &forcing);
    let phase = |node: usize| phase_at::<M>(&rows, node);
    let c = consts_in::<M, f64>(p);
    let hs = StepSizes::<f64>::new(p.omega, s);
    let h = p.mesh_period_tau() / s as f64;
    let every = every.max(1) as usize;
    let mut y = M::State::<f64>::splat(0.0);
    for (k, v) in start.iter().enumerate().take(M::State::<f64>::LEN) {
        y[k] = *v;
    }
    let mut d = y;
    let mut out = vec![[0.0, y[0], y[1]]];
    for n in 0..(periods as usize * s as usize) {
        let j = n % s as usize;
        let ph = [phase(2 * j), phase(2 * j + 1), phase(2 * j + 2)];
        rk4_step::<M, f64, false>(&mut y, &mut d, &c, &hs, &ph);
        if !(y[0].is_finite() && y[1].is_finite()) {
            break;
        }
        if (n + 1) % every == 0 {
            out.push([(n + 1) as f64 * h, y[0], y[1]]);
        }
    }
    out
}

/// Periods shown in the time-history and phase-portrait plots (the last ones recorded).
pub const PLOT_PERIODS: u32 = 60;

/// The files [`write_trajectory`] writes, relative to its directory, with `prefix`.
pub fn file_names(prefix: &str) -> [String; 8] {
    [
        format!("{prefix}time_history.csv"),
        format!("{prefix}phase_portrait.csv"),
        format!("{prefix}poincare.csv"),
        format!("{prefix}spectrum.csv"),
        format!("{prefix}time_history.svg"),
        format!("{prefix}phase_portrait.svg"),
        format!("{prefix}poincare_map.svg"),
        format!("{prefix}spectrum.svg"),
    ]
}

/// Write the CSV files and the four plots of trajectory `i` into `dir`, names starting with
/// `prefix`; `title` heads every plot. A diverged trajectory gets header-only CSV files and
/// plots that say so: never a NaN. Returns the paths written.
pub fn write_trajectory(
    dir: &Path,
    prefix: &str,
    title: &str,
    problem: &EnsembleProblem,
    solution: &EnsembleSolution,
    i: usize,
    analysis: &TrajectoryAnalysis,
) -> Result<Vec<PathBuf>> {
    let names = file_names(prefix);
    let path = |k: usize| dir.join(&names[k]);
    let diverged = solution.status[i] == TrajectoryStatus::Diverged
        || analysis.classification.regime == Regime::Diverged;
    let settings = &problem.settings;
    let t_mesh = problem.trajectories[i].mesh_period_tau();
    let label = analysis.classification.label();
    let head = format!("{title} — {label}");

    // Time history: the recorded series (decimated to ssp samples per period).
    let mut th = CsvTable::new(&["tau", "mesh_periods", "x"]);
    let ssp = settings.series_samples_per_period as usize;
    let first_series_period = (settings.periods - settings.series_periods) as usize;
    let mut th_pts = Vec::new();
    if !diverged && ssp > 0 {
        for (m, &x) in solution.series_of(i).iter().enumerate() {
            let t = first_series_period as f64 + m as f64 / ssp as f64;
            th.push(vec![Cell::Num(t * t_mesh), Cell::Num(t), Cell::Num(x)]);
            if m >= solution
                .series_len
                .saturating_sub(PLOT_PERIODS as usize * ssp)
            {
                th_pts.push((t, x));
            }
        }
    }
    th.write(&path(0))?;

    // Phase portrait: re-integrated from the Poincaré point PLOT_PERIODS before the end.
    let mut pp = CsvTable::new(&["tau", "x", "v"]);
    let mut pp_pts = Vec::new();
    let k = analysis.poincare.len();
    let back = (PLOT_PERIODS as usize).min(k.saturating_sub(1));
    if !diverged && k > 0 {
        let start: Vec<f64> = solution
            .section_of(i)
            .nth(k - 1 - back)
            .map(<[f64]>::to_vec)
            .unwrap_or_default();
        let t0 = (settings.periods as usize - back) as f64 * t_mesh;
        let every = (settings.steps_per_period / 64).max(1);
        for [tau, x, v] in continuation(problem, i, &start, back as u32, every) {
            pp.push(vec![Cell::Num(t0 + tau), Cell::Num(x), Cell::Num(v)]);
            pp_pts.push((x, v));
        }
    }
    pp.write(&path(1))?;

    let mut pc = CsvTable::new(&["index", "mesh_period", "x", "v"]);
    let first_point_period = settings.periods as usize - k;
    for (j, q) in analysis.poincare.iter().enumerate() {
        pc.push(vec![
            Cell::Int(j as i64),
            Cell::Int((first_point_period + j + 1) as i64),
            Cell::Num(q[0]),
            Cell::Num(q[1]),
        ]);
    }
    pc.write(&path(2))?;

    let mut sp = CsvTable::new(&["frequency_ratio", "amplitude"]);
    let mut sp_pts = Vec::new();
    if let Some(s) = &analysis.spectrum {
        for (&f, &a) in s.frequency_ratio.iter().zip(&s.amplitude) {
            sp.push(vec![Cell::Num(f), Cell::Num(a)]);
            if f > 0.0 && f <= SPECTRUM_PLOT_MAX_RATIO {
                sp_pts.push((f, a));
            }
        }
    }
    sp.write(&path(3))?;

    let none = if diverged { " (diverged: no data)" } else { "" };
    Plot::new(
        &format!("{head}: time history{none}"),
        "time t (mesh periods)",
        "displacement x (-)",
    )
    .line("", th_pts)
    .save_svg(&path(4))?;

    let poincare_pts: Vec<(f64, f64)> = analysis.poincare.iter().map(|q| (q[0], q[1])).collect();
    Plot::new(
        &format!("{head}: phase portrait{none}"),
        "displacement x (-)",
        "velocity dx/dtau (-)",
    )
    .line(&format!("trajectory, last {back} periods"), pp_pts)
    .points("Poincaré points", poincare_pts.clone(), 3)
    .save_svg(&path(5))?;

    Plot::new(
        &format!("{head}: Poincaré map ({} points){none}", poincare_pts.len()),
        "displacement x at tau = pT (-)",
        "velocity dx/dtau at tau = pT (-)",
    )
    .points("", poincare_pts, 2)
    .save_svg(&path(6))?;

    let mut spec_plot = Plot::new(
        &format!("{head}: amplitude spectrum{none}"),
        "frequency / w_h (-)",
        "amplitude of x (-)",
    );
    let top = sp_pts.iter().map(|p| p.1).fold(0.0_f64, f64::max);
    if top > 0.0 {
        // Eight decades below the strongest line; weaker bins are drawn at the floor so the
        // lines of a periodic orbit stand on it instead of joining each other.
        let floor = top * SPECTRUM_PLOT_DECADES_FLOOR;
        spec_plot.y_range = Some((floor, top * 3.0));
        for p in sp_pts.iter_mut() {
            p.1 = p.1.max(floor);
        }
    }
    spec_plot.x_range = Some((0.0, SPECTRUM_PLOT_MAX_RATIO));
    spec_plot.line("", sp_pts).log_y().save_svg(&path(7))?;

    Ok((0..8).map(path).collect())
}

/// Lowest amplitude drawn in the spectrum plot, relative to the strongest line.
pub const SPECTRUM_PLOT_DECADES_FLOOR: f64 = 1e-8;

/// Highest frequency shown in the spectrum plot, in units of `w_h` (the CSV has all bins).
pub const SPECTRUM_PLOT_MAX_RATIO: f64 = 4.0;

/// The JSON object `simulate --json` prints and `reproduce` embeds for one trajectory.
#[derive(Debug, Clone, Serialize)]
pub struct TrajectorySummary {
    /// Format tag (`crate::version::SIMULATE_SUMMARY_FORMAT`).
    pub format: String,
    /// `periodic`, `quasi-periodic`, `chaotic`, `unresolved` or `diverged`.
    pub class: Regime,
    /// Period in mesh periods when periodic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period: Option<u32>,
    /// Largest Lyapunov exponent per mesh period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_per_period: Option<f64>,
    /// Largest Lyapunov exponent per unit tau.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_per_tau: Option<f64>,
    /// 0-1 test K.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zero_one_k: Option<f64>,
    /// Frequency of the strongest spectral line, in units of `w_h`.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub dominant_frequency_ratio: Option<f64>,
    /// Floquet multipliers `[re, im]` of the periodic orbit (largest modulus first).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floquet_multipliers: Option<Vec<[f64; 2]>>,
    /// Moduli of the Floquet multipliers.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub floquet_moduli: Option<Vec<f64>>,
    /// The strongest spectral lines.
    pub peaks: Vec<analysis::Peak>,
    /// The evidence, in one line.
    pub reason: String,
    /// Recorded Poincaré points `[x, v]`, oldest first.
    pub poincare: Vec<[f64; 2]>,
    /// Final state (the whole state; `[x, v]` for the single-degree-of-freedom models; zeros
    /// when diverged).
    pub final_state: Vec<f64>,
    /// The parameters used.
    pub parameters: Parameters,
    /// The `2S` rerun, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub convergence: Option<Convergence>,
}

/// Every parameter of a run, as used.
#[derive(Debug, Clone, Serialize)]
pub struct Parameters {
    /// The dynamic model (`study`, `pairwise` or `mdof`).
    pub model: String,
    /// Mean load `F_m`.
    pub load: f64,
    /// Damping ratio `xi`.
    pub damping: f64,
    /// Excitation amplitude factor `f_h`.
    pub fh: f64,
    /// Mesh frequency ratio `w_h`.
    pub omega: f64,
    /// Half backlash `b`.
    pub backlash: f64,
    /// Excitation phase, rad.
    pub psi_rad: f64,
    /// Initial displacement.
    pub x0: f64,
    /// Initial velocity.
    pub v0: f64,
    /// Mesh periods integrated.
    pub periods: u32,
    /// Transient periods.
    pub transient: u32,
    /// RK4 steps per mesh period.
    pub steps_per_period: u32,
    /// Poincaré points kept.
    pub poincare_points: u32,
    /// Series samples per period.
    pub series_samples_per_period: u32,
    /// Series periods kept.
    pub series_periods: u32,
    /// Precision.
    pub precision: String,
    /// Where the stiffness came from.
    pub stiffness: String,
    /// Mean of the tabulated `kbar` (1 unworn; `1 - reduction` worn).
    pub stiffness_mean: f64,
    /// Mesh period in tau, `2 pi / w_h`.
    pub mesh_period_tau: f64,
}

impl Simulation {
    /// The summary object of this run.
    pub fn summary(&self) -> TrajectorySummary {
        let c = &self.analysis.classification;
        let p = &self.spec.params;
        let s = &self.problem.settings;
        TrajectorySummary {
            format: crate::version::SIMULATE_SUMMARY_FORMAT.into(),
            class: c.regime,
            period: c.period,
            lyapunov_per_period: c.lyapunov_per_period,
            lyapunov_per_tau: c.lyapunov_per_tau,
            zero_one_k: c.zero_one_k,
            dominant_frequency_ratio: c.dominant_frequency_ratio,
            floquet_multipliers: self
                .analysis
                .floquet
                .as_ref()
                .map(|f| f.multipliers.clone()),
            floquet_moduli: self.analysis.floquet.as_ref().map(|f| f.moduli.clone()),
            peaks: self.analysis.peaks.clone(),
            reason: c.reason.clone(),
            poincare: self.analysis.poincare.clone(),
            final_state: self.solution.final_state[0].clone(),
            parameters: Parameters {
                model: self.problem.model.to_string(),
                load: p.load,
                damping: p.damping,
                fh: p.fh,
                omega: p.omega,
                backlash: p.backlash,
                psi_rad: self.spec.psi_rad,
                x0: p.x0,
                v0: p.v0,
                periods: s.periods,
                transient: s.transient,
                steps_per_period: s.steps_per_period,
                poincare_points: s.poincare_points,
                series_samples_per_period: s.series_samples_per_period,
                series_periods: s.series_periods,
                precision: s.precision.to_string(),
                stiffness: self.spec.stiffness.label.clone(),
                stiffness_mean: self.problem.tables[0].mean_mesh_stiffness(),
                mesh_period_tau: p.mesh_period_tau(),
            },
            convergence: self.convergence.clone(),
        }
    }

    /// Write CSVs and plots into `dir` (see [`write_trajectory`]) plus `{prefix}summary.json`.
    pub fn write(&self, dir: &Path, prefix: &str, title: &str) -> Result<Vec<PathBuf>> {
        let mut files = write_trajectory(
            dir,
            prefix,
            title,
            &self.problem,
            &self.solution,
            0,
            &self.analysis,
        )?;
        let json = dir.join(format!("{prefix}summary.json"));
        crate::io::write_json_atomic(&json, &self.summary())?;
        files.push(json);
        Ok(files)
    }
}

impl Simulation {
    /// The text `gearwear simulate` prints: the class and its evidence, the Lyapunov exponent,
    /// the 0-1 statistic, the dominant frequency, the Floquet multipliers of a periodic orbit,
    /// the stiffness, and the `2S` comparison when it was run.
    pub fn text(&self) -> String {
        let mut t = String::new();
        let c = &self.analysis.classification;
        let fmt = |v: Option<f64>| v.map_or("-".to_string(), |v| format!("{v:+.5}"));
        let _ = writeln!(t, "class: {}", c.label());
        let _ = writeln!(t, "lyapunov_per_period: {}", fmt(c.lyapunov_per_period));
        let _ = writeln!(t, "lyapunov_per_tau: {}", fmt(c.lyapunov_per_tau));
        let _ = writeln!(t, "zero_one_k: {}", fmt(c.zero_one_k));
        let _ = writeln!(
            t,
            "dominant_frequency_ratio: {}",
            fmt(c.dominant_frequency_ratio)
        );
        if let Some(f) = &self.analysis.floquet {
            let mults: Vec<String> = f
                .multipliers
                .iter()
                .map(|z| format!("{:+.5}{:+.5}i", z[0], z[1]))
                .collect();
            let moduli: Vec<String> = f.moduli.iter().map(|m| format!("{m:.5}")).collect();
            let _ = writeln!(
                t,
                "floquet_multipliers: {} (moduli {})",
                mults.join(", "),
                moduli.join(", ")
            );
        }
        let _ = writeln!(t, "evidence: {}", c.reason);
        let _ = writeln!(t, "stiffness: {}", self.spec.stiffness.label);
        if let Some(cv) = &self.convergence {
            let _ = writeln!(
                t,
                "convergence: S = {} -> {}, 2S = {} -> {} ({}{})",
                cv.steps_per_period,
                cv.class,
                cv.steps_per_period_doubled,
                cv.class_doubled,
                if cv.unchanged { "unchanged" } else { "CHANGED" },
                cv.poincare_difference.map_or(String::new(), |d| format!(
                    ", Poincaré points differ by {d:.2e}"
                ))
            );
        }
        t
    }
}
