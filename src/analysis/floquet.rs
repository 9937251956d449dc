//! Floquet multipliers of a detected period-`n` orbit.
//!
//! From a Poincaré point `(x, v)` of the orbit (state at a multiple of the mesh period, phase
//! 0), integrate the state and the 2x2 variational equation
//! `Phi' = [[0, 1], [-kbar(tau) f'(x), -2 xi]] Phi`, `Phi(0) = I`, over `n` mesh periods with
//! the same fixed-step RK4 as the backends (`S` steps per period, the tangent evaluated with
//! `f'(x)` at each stage's `x`). The multipliers are the eigenvalues of the monodromy matrix
//! `Phi(n T)` (nalgebra). A stable orbit has both inside the unit circle; one leaving through
//! -1 is a period doubling, a complex pair leaving through the circle a torus (physics.md §5).
//! Liouville's formula gives `det Phi(nT) = exp(-2 xi n T)` exactly for the flow, a check on
//! the integration that is reported as `det_error`.

use crate::dynamics::{forcing_nodes, EnsembleProblem};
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
    let s = problem.settings.steps_per_period as usize;
    let forcing = forcing_nodes(problem.settings.steps_per_period, problem.psi_rad);
    let h = params.mesh_period_tau() / s as f64;
    let mut state = start;
    // Columns of Phi: tangents started at (1, 0) and (0, 1).
    let mut t = [[1.0, 0.0], [0.0, 1.0]];
    for n in 0..period as usize * s {
        let j = n % s;
        let (k0, k1, k2) = (
            nodes.kbar[2 * j],
            nodes.kbar[2 * j + 1],
            nodes.kbar[(2 * j + 2) % (2 * s)],
        );
        let (f0, f1, f2) = (
            forcing[2 * j],
            forcing[2 * j + 1],
            forcing[(2 * j + 2) % (2 * s)],
        );
        variational_step(&mut state, &mut t, h, params, [k0, k1, k2], [f0, f1, f2]);
        if !(state[0].is_finite() && state[1].is_finite()) {
            return Err(Error::Numerical(
                "Floquet: the orbit diverged during the monodromy integration".into(),
            ));
        }
    }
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

/// Right-hand side of the state: `(v, F_m + fh w^2 cos(.) - 2 xi v - kbar f(x))`.
#[inline]
fn rhs(x: f64, v: f64, kbar: f64, cosf: f64, p: &crate::dynamics::TrajectoryParams) -> (f64, f64) {
    let fx = x - x.clamp(-p.backlash, p.backlash);
    let a = p.load + p.fh * p.omega * p.omega * cosf - 2.0 * p.damping * v - kbar * fx;
    (v, a)
}

/// One RK4 step of the state and of both tangent columns, with nodes
/// `[start, middle, end]` of the step for stiffness and forcing.
fn variational_step(
    state: &mut [f64; 2],
    t: &mut [[f64; 2]; 2],
    h: f64,
    p: &crate::dynamics::TrajectoryParams,
    k: [f64; 3],
    f: [f64; 3],
) {
    let b = p.backlash;
    let xi2 = 2.0 * p.damping;
    let slope = |x: f64| if x.abs() > b { 1.0 } else { 0.0 };
    let [x, v] = *state;
    // Stage 1
    let (a1x, a1v) = rhs(x, v, k[0], f[0], p);
    let g1 = k[0] * slope(x);
    // Stage 2
    let x2 = x + 0.5 * h * a1x;
    let v2 = v + 0.5 * h * a1v;
    let (a2x, a2v) = rhs(x2, v2, k[1], f[1], p);
    let g2 = k[1] * slope(x2);
    // Stage 3
    let x3 = x + 0.5 * h * a2x;
    let v3 = v + 0.5 * h * a2v;
    let (a3x, a3v) = rhs(x3, v3, k[1], f[1], p);
    let g3 = k[1] * slope(x3);
    // Stage 4
    let x4 = x + h * a3x;
    let v4 = v + h * a3v;
    let (a4x, a4v) = rhs(x4, v4, k[2], f[2], p);
    let g4 = k[2] * slope(x4);
    state[0] = x + h / 6.0 * (a1x + 2.0 * a2x + 2.0 * a3x + a4x);
    state[1] = v + h / 6.0 * (a1v + 2.0 * a2v + 2.0 * a3v + a4v);
    for col in t.iter_mut() {
        let [dx, dv] = *col;
        let d1x = dv;
        let d1v = -g1 * dx - xi2 * dv;
        let dx2 = dx + 0.5 * h * d1x;
        let dv2 = dv + 0.5 * h * d1v;
        let d2x = dv2;
        let d2v = -g2 * dx2 - xi2 * dv2;
        let dx3 = dx + 0.5 * h * d2x;
        let dv3 = dv + 0.5 * h * d2v;
        let d3x = dv3;
        let d3v = -g3 * dx3 - xi2 * dv3;
        let dx4 = dx + h * d3x;
        let dv4 = dv + h * d3v;
        let d4x = dv4;
        let d4v = -g4 * dx4 - xi2 * dv4;
        col[0] = dx + h / 6.0 * (d1x + 2.0 * d2x + 2.0 * d3x + d4x);
        col[1] = dv + h / 6.0 * (d1v + 2.0 * d2v + 2.0 * d3v + d4v);
    }
}
