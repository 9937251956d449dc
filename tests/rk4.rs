//! The scalar reference RK4 step (`gearwear::dynamics::rk4`): order of accuracy, long-run
//! phase stability, the backlash kink's effect on the order, f32 against f64.
//!
//! Reference solution: with zero backlash and constant stiffness `kappa` the model is the
//! linear oscillator `x'' + 2 xi x' + kappa x = F + A cos(w tau + psi)`, `A = f_h w^2`, whose
//! steady state is `x = F / kappa + Re(A e^{i(w tau + psi)} / (kappa - w^2 + 2 i xi w))`
//! (any vibrations text, e.g. Thomson & Dahl, *Theory of Vibration*, §3.1).

use gearwear::dynamics::rk4::{self, forcing_table, NodeTable, Real, State, StepParams};
use gearwear::dynamics::{StiffnessNodes, TrajectoryParams};

/// Complex division helper: (a + ib) / (c + id).
fn cdiv(a: f64, b: f64, c: f64, d: f64) -> (f64, f64) {
    let den = c * c + d * d;
    ((a * c + b * d) / den, (b * c - a * d) / den)
}

/// Analytic steady state (x, v) of the linear oscillator at `tau`.
fn linear_steady_state(p: &TrajectoryParams, kappa: f64, psi: f64, tau: f64) -> (f64, f64) {
    let w = p.omega;
    let amp = p.fh * w * w;
    let (re, im) = cdiv(amp, 0.0, kappa - w * w, 2.0 * p.damping * w);
    let ph = w * tau + psi;
    let (c, s) = (ph.cos(), ph.sin());
    // (re + i im) e^{i ph}
    let zr = re * c - im * s;
    let zi = re * s + im * c;
    (p.load / kappa + zr, -w * zi)
}

fn linear_params() -> TrajectoryParams {
    TrajectoryParams {
        load: 0.04,
        damping: 0.05,
        fh: 0.1,
        omega: 0.8,
        backlash: 0.0,
        ..TrajectoryParams::default()
    }
}

/// Integrate `periods` mesh periods from `(x0, v0)` with the scalar step; return the state.
fn run<R: Real>(
    p: &TrajectoryParams,
    nodes: &StiffnessNodes,
    psi: f64,
    periods: usize,
    x0: f64,
    v0: f64,
    tangent: bool,
) -> State<R> {
    let s = nodes.steps_per_period;
    let table = NodeTable::<R>::from_nodes(nodes);
    let c = forcing_table::<R>(s, psi);
    let sp = StepParams::<R>::from_trajectory(p, s);
    let mut st = State::new(R::from_f64(x0), R::from_f64(v0));
    for _ in 0..periods {
        for j in 0..s as usize {
            let k = table.step_nodes(j);
            let cc = [c[2 * j], c[2 * j + 1], c[2 * j + 2]];
            if tangent {
                rk4::step_tangent(&mut st, &sp, k, cc);
            } else {
                rk4::step(&mut st, &sp, k, cc);
            }
        }
    }
    st
}

#[test]
fn order_four_on_the_linear_oscillator() {
    // Start off the steady state so the free (homogeneous) solution is exercised too; compare
    // against the analytic solution after 4 periods (x(tau) = steady + decaying free part,
    // computed here by integrating at a much finer S and checked against the steady-state
    // formula below in `strobe_point_stays_put`). Simpler: start ON the steady state: the
    // exact solution is then the steady state itself at every time.
    let p = linear_params();
    let kappa = 1.3;
    let psi = 0.3;
    let t = p.mesh_period_tau();
    let (x0, v0) = linear_steady_state(&p, kappa, psi, 0.0);
    let (xe, ve) = linear_steady_state(&p, kappa, psi, 4.0 * t);
    let mut errs = Vec::new();
    for s in [16u32, 32, 64, 128, 256] {
        let nodes = StiffnessNodes::constant(s, kappa).unwrap();
        let st = run::<f64>(&p, &nodes, psi, 4, x0, v0, false);
        let e = ((st.x - xe).powi(2) + (st.v - ve).powi(2)).sqrt();
        errs.push(e);
    }
    let ratios: Vec<f64> = errs.windows(2).map(|w| w[0] / w[1]).collect();
    eprintln!("errors {errs:?}\nratios {ratios:?}");
    for r in &ratios[..3] {
        assert!((13.0..19.0).contains(r), "ratio {r} not ~16 (order 4)");
    }
    assert!(errs[4] < 1e-8, "error at S = 256: {}", errs[4]);
}
