//! A bifurcation diagram from an ensemble run: the Poincaré points of each parameter value
//! with its regime, the counts and label changes, and its SVG. Shared by `reproduce` and
//! the sections beyond the study (pair-wise, multi-DOF), which draw their diagrams with it.

use crate::analysis::{classify, Classification, Regime};
use crate::backend::EnsembleSolution;
use crate::dynamics::EnsembleProblem;
use crate::error::Result;
use crate::io::csv::{Cell, CsvTable};
use crate::plot::{Plot, Series, Style};
use rayon::prelude::*;
use serde::Serialize;
use std::path::Path;

/// One point of a bifurcation diagram.
#[derive(Debug, Clone, Serialize)]
pub struct BifurcationPoint {
    /// The swept value (cycles or `w_h`).
    pub value: f64,
    /// Mean load.
    pub load: f64,
    /// Label.
    pub class: String,
    /// Regime.
    pub regime: Regime,
    /// Period when periodic.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub period: Option<u32>,
    /// Lyapunov exponent per period.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub lyapunov_per_period: Option<f64>,
    /// 0-1 K.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub zero_one_k: Option<f64>,
}

/// A bifurcation diagram's numbers.
#[derive(Debug, Clone, Serialize)]
pub struct Bifurcation {
    /// `wear_cycles` or `omega`.
    pub parameter: String,
    /// Mean load.
    pub load: f64,
    /// Every value with its class.
    pub points: Vec<BifurcationPoint>,
    /// Trajectories per regime, in [`Regime::ALL`] order.
    pub counts: Vec<(Regime, usize)>,
    /// Times the label (regime and period) changes between neighbouring values.
    pub label_changes: usize,
    /// Largest Lyapunov exponent per period found.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub max_lyapunov_per_period: Option<f64>,
    /// The SVG file.
    pub plot: String,
}

/// Colour of a regime in every diagram.
pub fn regime_color(r: Regime) -> (u8, u8, u8) {
    match r {
        Regime::Periodic => (0, 114, 178),
        Regime::QuasiPeriodic => (0, 158, 115),
        Regime::Chaotic => (213, 94, 0),
        Regime::Unresolved => (204, 121, 167),
        Regime::Diverged => (0, 0, 0),
    }
}

/// Points drawn per parameter value in a bifurcation diagram (the last ones recorded).
pub const BIFURCATION_POINTS_DRAWN: usize = 100;

#[allow(clippy::too_many_arguments)]
pub(crate) fn bifurcation(
    out: &Path,
    parameter: &str,
    load: f64,
    idx: &[usize],
    values: &[f64],
    prob: &EnsembleProblem,
    sol: &EnsembleSolution,
    axis_scale: f64,
    x_label: &str,
) -> Result<Bifurcation> {
    let classes: Vec<Classification> = idx.par_iter().map(|&i| classify(sol, i, prob)).collect();
    let mut pts_by: Vec<Vec<(f64, f64)>> = vec![Vec::new(); Regime::ALL.len()];
    let mut points = Vec::new();
    let mut csv = CsvTable::new(&[
        parameter,
        "load",
        "class",
        "period",
        "lyapunov_per_period",
        "zero_one_k",
        "point",
        "poincare_x",
        "poincare_v",
    ]);
    for (j, (&i, c)) in idx.iter().zip(&classes).enumerate() {
        let ri = Regime::ALL.iter().position(|r| *r == c.regime).unwrap_or(0);
        let pts: Vec<[f64; 2]> = if c.regime == Regime::Diverged {
            Vec::new()
        } else {
            sol.poincare_of(i).collect()
        };
        let from = pts.len().saturating_sub(BIFURCATION_POINTS_DRAWN);
        for (k, q) in pts[from..].iter().enumerate() {
            pts_by[ri].push((values[j] * axis_scale, q[0]));
            csv.push(vec![
                Cell::Num(values[j]),
                Cell::Num(load),
                Cell::Text(c.label()),
                c.period
                    .map_or(Cell::Text(String::new()), |p| Cell::Int(p as i64)),
                c.lyapunov_per_period
                    .map_or(Cell::Text(String::new()), Cell::Num),
                c.zero_one_k.map_or(Cell::Text(String::new()), Cell::Num),
                Cell::Int(k as i64),
                Cell::Num(q[0]),
                Cell::Num(q[1]),
            ]);
        }
        points.push(BifurcationPoint {
            value: values[j],
            load,
            class: c.label(),
            regime: c.regime,
            period: c.period,
            lyapunov_per_period: c.lyapunov_per_period,
            zero_one_k: c.zero_one_k,
        });
    }
    let tag = if load >= 0.06 { "heavy" } else { "light" };
    let stem = format!("bifurcation_{parameter}_{tag}");
    csv.write(&out.join(format!("{stem}.csv")))?;
    let counts: Vec<(Regime, usize)> = Regime::ALL
        .iter()
        .map(|r| (*r, classes.iter().filter(|c| c.regime == *r).count()))
        .collect();
    let label_changes = classes
        .windows(2)
        .filter(|w| w[0].label() != w[1].label())
        .count();
    let max_lyapunov_per_period = classes
        .iter()
        .filter_map(|c| c.lyapunov_per_period)
        .fold(None, |m: Option<f64>, l| Some(m.map_or(l, |m| m.max(l))));
    let mut plot = Plot::new(
        &format!(
            "Bifurcation diagram, F_m = {load}: Poincaré x against {}",
            if parameter.starts_with("omega") {
                "w_h (unworn)"
            } else {
                "wear cycles"
            }
        ),
        x_label,
        "Poincaré displacement x (-)",
    );
    for (ri, r) in Regime::ALL.iter().enumerate() {
        let n = counts[ri].1;
        if n == 0 {
            continue;
        }
        plot.series.push(Series {
            label: format!("{r} ({n})"),
            points: std::mem::take(&mut pts_by[ri]),
            style: Style::Points(1),
            color: regime_color(*r),
        });
    }
    let file = format!("{stem}.svg");
    plot.save_svg(&out.join(&file))?;
    Ok(Bifurcation {
        parameter: parameter.into(),
        load,
        points,
        counts,
        label_changes,
        max_lyapunov_per_period,
        plot: file,
    })
}
