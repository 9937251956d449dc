//! Floquet multipliers of a detected period-`n` orbit.
//!
//! From a Poincaré point `(x, v)` of the orbit (state at a multiple of the mesh period, phase
//! 0), integrate the state and the 2x2 variational equation
//! `Phi' = [[0, 1], [-kbar(tau) f'(x), -2 xi]] Phi`, `Phi(0) = I`, over `n` mesh periods with
//! the same fixed-step RK4 as the backends (`S` steps per period, the tangent evaluated with
//! `f'(x)` at each stage's `x`: [`crate::dynamics::rk4::step_tangent`]). The multipliers are the eigenvalues of the monodromy matrix
//! `Phi(n T)` (nalgebra). A stable orbit has both inside the unit circle; one leaving through
//! -1 is a period doubling, a complex pair leaving through the circle a torus (physics.md §5).
//! Liouville's formula gives `det Phi(nT) = exp(-2 xi n T)` exactly for the flow, a check on
//! the integration that is reported as `det_error`.

use crate::dynamics::model::{consts_in, with_model, Model, SVec};
use crate::dynamics::phase::{node_rows, phase_at};
use crate::dynamics::rk4::{rk4_step, StepSizes};
use crate::dynamics::{forcing_nodes, EnsembleProblem, TrajectoryParams};
use crate::error::{Error, Result};
use nalgebra::DMatrix;
use serde::Serialize;

/// Floquet multipliers and the monodromy matrix of one periodic orbit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FloquetResult {
    /// Period of the orbit in mesh periods.
    pub period: u32,
    /// The `N` multipliers as `[re, im]`, largest modulus first.
    pub multipliers: Vec<[f64; 2]>,
    /// Their moduli, largest first.
    pub moduli: Vec<f64>,
    /// Monodromy matrix, row-major (`N` rows of `N`).
    pub monodromy: Vec<Vec<f64>>,
    /// Relative difference of `det(monodromy)` from Liouville's `exp(-2 xi n T)` (the trace of
    /// the single-degree-of-freedom models' Jacobian is `-2 xi` everywhere).
    pub det_error: f64,
    /// Largest return distance `|state(nT) - start|` of the integrated orbit (max norm): how
    /// closely the starting point lies on the periodic orbit.
    pub closure_error: f64,
    /// True when every multiplier is inside the unit circle.
    pub stable: bool,
}

/// Multipliers of the period-`period` orbit of trajectory `i` through the Poincaré point
/// `start` (the whole state; `[x, v]` for the single-degree-of-freedom models), integrated in
/// f64 with the problem's model, `S`, phase table and forcing.
pub fn floquet_multipliers(
    problem: &EnsembleProblem,
    i: usize,
    start: &[f64],
    period: u32,
) -> Result<FloquetResult> {
    let params = problem
        .trajectories
        .get(i)
        .ok_or_else(|| Error::invalid("trajectory", i, "an index of the problem"))?;
    if period == 0 {
        return Err(Error::invalid("period", period, ">= 1"));
    }
    if start.len() != problem.dim() || !start.iter().all(|v| v.is_finite()) {
        return Err(Error::Numerical(
            "Floquet: the starting point is not a finite state of the model".into(),
        ));
    }
    let table = problem
        .tables
        .get(params.stiffness_index as usize)
        .ok_or_else(|| Error::invalid("stiffness_index", params.stiffness_index, "valid"))?;
    let forcing = forcing_nodes(problem.settings.steps_per_period, problem.psi_rad);
    let rows = node_rows::<f64>(table, &forcing);
    let (m, end) = with_model!(problem.model, M => {
        monodromy::<M>(problem, params, &rows, start, period)?
    });
    let n = m.nrows();
    let ev = m.complex_eigenvalues();
    let mut mult: Vec<[f64; 2]> = ev.iter().map(|z| [z.re, z.im]).collect();
    mult.sort_by(|a, b| b[0].hypot(b[1]).total_cmp(&a[0].hypot(a[1])));
    let moduli: Vec<f64> = mult.iter().map(|z| z[0].hypot(z[1])).collect();
    let liouville = (-2.0 * params.damping * params.mesh_period_tau() * period as f64).exp();
    let det = m.determinant();
    let det_error = ((det - liouville) / liouville).abs();
    let closure_error = end
        .iter()
        .zip(start)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    if mult.iter().flatten().any(|v| !v.is_finite()) {
        return Err(Error::Numerical(
            "Floquet: monodromy matrix is not finite".into(),
        ));
    }
    Ok(FloquetResult {
        period,
        stable: moduli[0] < 1.0,
        multipliers: mult,
        moduli,
        monodromy: (0..n)
            .map(|r| (0..n).map(|c| m[(r, c)]).collect())
            .collect(),
        det_error,
        closure_error,
    })
}

/// The monodromy matrix `Phi(n T)` of model `M` from `start` and the state at `n T`. Column
/// `k` is the tangent started at the unit vector `e_k`, each carried by the shared RK4 step
/// beside an identical copy of the state (the state arithmetic does not depend on the tangent,
/// so all copies stay bit-identical).
fn monodromy<M: Model>(
    problem: &EnsembleProblem,
    params: &TrajectoryParams,
    rows: &[f64],
    start: &[f64],
    period: u32,
) -> Result<(DMatrix<f64>, Vec<f64>)> {
    let steps = problem.settings.steps_per_period;
    let n = M::State::<f64>::LEN;
    let c = consts_in::<M, f64>(params);
    let hs = StepSizes::<f64>::new(params.omega, steps);
    let mut y0 = M::State::<f64>::splat(0.0);
    for k in 0..n {
        y0[k] = start[k];
    }
    let mut cols: Vec<(M::State<f64>, M::State<f64>)> = (0..n)
        .map(|k| {
            let mut d = M::State::<f64>::splat(0.0);
            d[k] = 1.0;
            (y0, d)
        })
        .collect();
    let phase = |node: usize| phase_at::<M>(rows, node);
    let s = steps as usize;
    for step in 0..period as usize * s {
        let j = step % s;
        let ph = [phase(2 * j), phase(2 * j + 1), phase(2 * j + 2)];
        for (y, d) in cols.iter_mut() {
            rk4_step::<M, f64, true>(y, d, &c, &hs, &ph);
        }
        let y = &cols[0].0;
        if (0..n).any(|k| !y[k].is_finite() || y[k].abs() > 1e12) {
            return Err(Error::Numerical(
                "Floquet: the orbit diverged during the monodromy integration".into(),
            ));
        }
    }
    let m = DMatrix::from_fn(n, n, |r, col| cols[col].1[r]);
    let end = (0..n).map(|k| cols[0].0[k]).collect();
    Ok((m, end))
}
