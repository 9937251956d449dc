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

use crate::dynamics::rk4::{forcing_table, step_tangent, NodeTable, State, StepParams};
use crate::dynamics::EnsembleProblem;
use crate::error::{Error, Result};
use nalgebra::Matrix2;
use serde::Serialize;

/// Floquet multipliers and the monodromy matrix of one periodic orbit.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FloquetResult {
    /// Period of the orbit in mesh periods.
    pub period: u32,
    /// The two multipliers as `[re, im]`, largest modulus first.
    pub multipliers: [[f64; 2]; 2],
    /// Their moduli, largest first.
    pub moduli: [f64; 2],
    /// Monodromy matrix, row-major `[[m00, m01], [m10, m11]]`.
    pub monodromy: [[f64; 2]; 2],
    /// Relative difference of `det(monodromy)` from Liouville's `exp(-2 xi n T)`.
    pub det_error: f64,
    /// Largest return distance `|state(nT) - start|` of the integrated orbit (max norm): how
    /// closely the starting point lies on the periodic orbit.
    pub closure_error: f64,
    /// True when both multipliers are inside the unit circle.
    pub stable: bool,
}

/// Multipliers of the period-`period` orbit of trajectory `i` through the Poincaré point
/// `start = [x, v]`, integrated in f64 with the problem's `S`, stiffness and forcing.
pub fn floquet_multipliers(
    problem: &EnsembleProblem,
    i: usize,
    start: [f64; 2],
    period: u32,
) -> Result<FloquetResult> {
    let params = problem
        .trajectories
        .get(i)
        .ok_or_else(|| Error::invalid("trajectory", i, "an index of the problem"))?;
    if period == 0 {
        return Err(Error::invalid("period", period, ">= 1"));
    }
    if !(start[0].is_finite() && start[1].is_finite()) {
        return Err(Error::Numerical(
            "Floquet: the starting point is not finite".into(),
        ));
    }
    let nodes = problem
        .stiffness
        .get(params.stiffness_index as usize)
        .ok_or_else(|| Error::invalid("stiffness_index", params.stiffness_index, "valid"))?;
    let steps = problem.settings.steps_per_period;
    let table = NodeTable::<f64>::from_nodes(nodes);
    let forcing = forcing_table::<f64>(steps, problem.psi_rad);
    let sp = StepParams::<f64>::from_trajectory(params, steps);
    // Columns of Phi: tangents started at (1, 0) and (0, 1), each carried by the shared RK4
    // step beside an identical copy of the state (the state arithmetic does not depend on the
    // tangent, so both copies stay bit-identical).
    let mut a = State::new(start[0], start[1]);
    let mut b = State {
        dx: 0.0,
        dv: 1.0,
        ..a
    };
    let s = steps as usize;
    for n in 0..period as usize * s {
        let j = n % s;
        let k = table.step_nodes(j);
        let c = [forcing[2 * j], forcing[2 * j + 1], forcing[2 * j + 2]];
        step_tangent(&mut a, &sp, k, c);
        step_tangent(&mut b, &sp, k, c);
        if !(a.x.is_finite() && a.v.is_finite()) || a.x.abs().max(a.v.abs()) > 1e12 {
            return Err(Error::Numerical(
                "Floquet: the orbit diverged during the monodromy integration".into(),
            ));
        }
    }
    let state = [a.x, a.v];
    let t = [[a.dx, a.dv], [b.dx, b.dv]];
    let m = Matrix2::new(t[0][0], t[1][0], t[0][1], t[1][1]);
    let ev = m.complex_eigenvalues();
    let mut mult = [[ev[0].re, ev[0].im], [ev[1].re, ev[1].im]];
    let mut moduli = [ev[0].norm(), ev[1].norm()];
    if moduli[1] > moduli[0] {
        mult.swap(0, 1);
        moduli.swap(0, 1);
    }
    let liouville = (-2.0 * params.damping * params.mesh_period_tau() * period as f64).exp();
    let det = m.determinant();
    let det_error = ((det - liouville) / liouville).abs();
    let closure_error = (state[0] - start[0]).abs().max((state[1] - start[1]).abs());
    if mult.iter().flatten().any(|v| !v.is_finite()) {
        return Err(Error::Numerical(
            "Floquet: monodromy matrix is not finite".into(),
        ));
    }
    Ok(FloquetResult {
        period,
        multipliers: mult,
        moduli,
        monodromy: [[m[(0, 0)], m[(0, 1)]], [m[(1, 0)], m[(1, 1)]]],
        det_error,
        closure_error,
        stable: moduli[0] < 1.0,
    })
}
