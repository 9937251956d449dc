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
    // Start ON the analytic steady state: the exact solution is then the steady state itself
    // at every time; compare after 4 mesh periods. Error ratio per halving of h must be ~16.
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

/// Least-squares slope of log(err) against log(S): the observed order is minus that.
fn observed_order(s: &[u32], err: &[f64]) -> f64 {
    let xs: Vec<f64> = s.iter().map(|&v| (v as f64).ln()).collect();
    let ys: Vec<f64> = err.iter().map(|e| e.ln()).collect();
    let n = xs.len() as f64;
    let (mx, my) = (xs.iter().sum::<f64>() / n, ys.iter().sum::<f64>() / n);
    let sxy: f64 = xs.iter().zip(&ys).map(|(x, y)| (x - mx) * (y - my)).sum();
    let sxx: f64 = xs.iter().map(|x| (x - mx).powi(2)).sum();
    -sxy / sxx
}

#[test]
fn backlash_kink_lowers_the_order() {
    let p = TrajectoryParams::study_light_load();
    let stiff = |s: u32| {
        StiffnessNodes::from_fn(s, |y| 1.0 + 0.12 * (std::f64::consts::TAU * y).cos()).unwrap()
    };
    let periods = 4;
    let reference = run::<f64>(&p, &stiff(1 << 16), 0.0, periods, 0.0, 0.0, false);
    let smooth_ref = run::<f64>(
        &TrajectoryParams { backlash: 0.0, ..p },
        &stiff(1 << 16),
        0.0,
        periods,
        0.0,
        0.0,
        false,
    );
    // Many step counts, not only powers of two, so the fit averages over where the kink
    // crossings fall inside a step (the error is erratic from one S to the next).
    let steps = [64u32, 96, 128, 192, 256, 384, 512, 768, 1024, 1536, 2048];
    let (mut err, mut err_smooth) = (vec![], vec![]);
    for &s in &steps {
        let st = run::<f64>(&p, &stiff(s), 0.0, periods, 0.0, 0.0, false);
        err.push(((st.x - reference.x).powi(2) + (st.v - reference.v).powi(2)).sqrt());
        let sm = run::<f64>(
            &TrajectoryParams { backlash: 0.0, ..p },
            &stiff(s),
            0.0,
            periods,
            0.0,
            0.0,
            false,
        );
        err_smooth.push(((sm.x - smooth_ref.x).powi(2) + (sm.v - smooth_ref.v).powi(2)).sqrt());
    }
    // Smooth errors reach round-off beyond S ~ 512; fit the first 6.
    let (q, q_smooth) = (
        observed_order(&steps, &err),
        observed_order(&steps[..6], &err_smooth[..6]),
    );
    let sci = |v: &[f64]| v.iter().map(|e| format!("{e:.2e}")).collect::<Vec<_>>();
    eprintln!("backlash: errors {:?} order {q:.2}", sci(&err));
    eprintln!(
        "smooth:   errors {:?} order {q_smooth:.2}",
        sci(&err_smooth)
    );
    assert!((3.8..4.2).contains(&q_smooth), "smooth order {q_smooth}");
    // With the dead zone active the order drops to about 2 (f is only C0: RK4's local error
    // in a step that straddles a kink is O(h^2), and a fixed number of kinks per period
    // gives a global O(h^2)).
    assert!((1.5..3.0).contains(&q), "order with backlash {q}");
}

#[test]
fn no_phase_drift_over_a_million_periods() {
    // The phase is the integer step index, never an accumulated time, so the stroboscopic
    // point of a linear forced oscillator is a fixed point of the discrete map and must stay
    // put. (With tau accumulated as tau += h in f64 the phase would wander by ~1e-9 rad per
    // period late in the run.) S = 64; the numerical fixed point is reached from the analytic
    // steady state after 3000 periods (transient decay exp(-xi T 3000) ~ e^-1178), then
    // 1e6 periods are integrated and the point checked every 1e5 periods.
    let p = linear_params();
    let kappa = 1.3;
    let psi = 0.3;
    let s = 64;
    let nodes = StiffnessNodes::constant(s, kappa).unwrap();
    let table = NodeTable::<f64>::from_nodes(&nodes);
    let c = forcing_table::<f64>(s, psi);
    let sp = StepParams::<f64>::from_trajectory(&p, s);
    let (xa, va) = linear_steady_state(&p, kappa, psi, 0.0);
    let mut st = State::new(xa, va);
    let period = |st: &mut State<f64>| {
        for j in 0..s as usize {
            rk4::step(
                st,
                &sp,
                table.step_nodes(j),
                [c[2 * j], c[2 * j + 1], c[2 * j + 2]],
            );
        }
    };
    for _ in 0..3000 {
        period(&mut st);
    }
    let (x0, v0) = (st.x, st.v);
    // The numerical fixed point lies within the RK4 error of the analytic one.
    assert!(
        (x0 - xa).abs() < 1e-6 && (v0 - va).abs() < 1e-6,
        "{x0} {v0} vs {xa} {va}"
    );
    let mut worst: f64 = 0.0;
    for chunk in 0..10 {
        for _ in 0..100_000 {
            period(&mut st);
        }
        let d = (st.x - x0).abs().max((st.v - v0).abs());
        worst = worst.max(d);
        assert!(
            d < 1e-10,
            "drift {d:e} after {} periods",
            (chunk + 1) * 100_000
        );
    }
    eprintln!("largest deviation over 1e6 periods: {worst:e}");
}

#[test]
fn f32_step_tracks_the_f64_step() {
    // Same start, 50 periods of the heavy-load case with backlash (period 1, stable):
    // the f32 path follows f64 to a few f32 ulps per step over a short horizon.
    let p = TrajectoryParams::study_heavy_load();
    let nodes =
        StiffnessNodes::from_fn(64, |y| 1.0 + 0.12 * (std::f64::consts::TAU * y).cos()).unwrap();
    let a = run::<f64>(&p, &nodes, 0.0, 50, 0.1, 0.0, true);
    let b = run::<f32>(&p, &nodes, 0.0, 50, 0.1, 0.0, true);
    assert!((a.x - b.x as f64).abs() < 1e-4, "{} vs {}", a.x, b.x);
    assert!((a.v - b.v as f64).abs() < 1e-4, "{} vs {}", a.v, b.v);
}

#[test]
fn tangent_does_not_change_the_state() {
    let p = TrajectoryParams::study_light_load();
    let nodes =
        StiffnessNodes::from_fn(64, |y| 1.0 + 0.12 * (std::f64::consts::TAU * y).cos()).unwrap();
    let a = run::<f64>(&p, &nodes, 0.2, 20, 0.3, -0.1, true);
    let b = run::<f64>(&p, &nodes, 0.2, 20, 0.3, -0.1, false);
    assert_eq!(
        (a.x.to_bits(), a.v.to_bits()),
        (b.x.to_bits(), b.v.to_bits())
    );
    let a = run::<f32>(&p, &nodes, 0.2, 20, 0.3, -0.1, true);
    let b = run::<f32>(&p, &nodes, 0.2, 20, 0.3, -0.1, false);
    assert_eq!(
        (a.x.to_bits(), a.v.to_bits()),
        (b.x.to_bits(), b.v.to_bits())
    );
}
