//! The CPU backend (`gearwear::backend::cpu`): the blocked fast path against the scalar
//! reference (bit for bit), the recording semantics, Lyapunov exponents of a linear case,
//! f32 against f64, divergence handling, determinism and independence from order, threads and
//! batching, and input validation.

use gearwear::backend::cpu::{CpuBackend, SimdLevel};
use gearwear::backend::{Backend, EnsembleSolution, TrajectoryStatus};
use gearwear::dynamics::rk4::{self, forcing_table, NodeTable, State, StepParams};
use gearwear::dynamics::{
    EnsembleProblem, IntegrationSettings, Precision, StiffnessNodes, TrajectoryParams,
};
use gearwear::Error;
use std::sync::atomic::{AtomicU64, Ordering};

/// A smooth high-contact-ratio-like stiffness with mean `mean` (first harmonics of a
/// three-pair / two-pair alternation).
fn hcr(s: u32, mean: f64) -> StiffnessNodes {
    StiffnessNodes::from_fn(s, |y| {
        let t = std::f64::consts::TAU * y;
        mean * (1.0 + 0.12 * t.cos() + 0.05 * (2.0 * t).sin() - 0.03 * (3.0 * t).cos())
    })
    .unwrap()
}

fn settings(precision: Precision, lyapunov: bool) -> IntegrationSettings {
    IntegrationSettings {
        steps_per_period: 64,
        periods: 120,
        transient: 60,
        poincare_points: 40,
        series_samples_per_period: 8,
        series_periods: 20,
        lyapunov,
        precision,
        divergence_bound: 1e6,
        keep_series: true,
    }
}

/// An ensemble that exercises both the uniform and the mixed-stiffness blocks and a partial
/// last block: 150 trajectories over 3 stiffness states, loads, damping, omega, backlash, fh
/// and initial states all varied.
fn mixed_problem(precision: Precision, lyapunov: bool) -> EnsembleProblem {
    let set = settings(precision, lyapunov);
    let s = set.steps_per_period;
    let n = 150;
    let trajectories = (0..n)
        .map(|i| {
            let u = i as f64 / n as f64;
            TrajectoryParams {
                load: 0.02 + 0.08 * u,
                damping: 0.03 + 0.04 * ((i * 7) % 11) as f64 / 11.0,
                fh: 0.1,
                omega: 0.9 + 0.2 * ((i * 3) % 5) as f64 / 5.0,
                backlash: 0.5 - 0.2 * ((i * 5) % 3) as f64 / 3.0,
                x0: 0.3 * u,
                v0: -0.1 * u,
                // States 0, 1, 2 in an interleaved pattern, so blocks mix them.
                stiffness_index: ((i * 13) % 7 % 3) as u32,
                _pad: 0,
                model_params: [0.0; gearwear::dynamics::params::MODEL_PARAMS],
            }
        })
        .collect();
    EnsembleProblem {
        settings: set,
        psi_rad: 0.4,
        model: gearwear::dynamics::ModelKind::Study,
        tables: vec![hcr(s, 1.0).into(), hcr(s, 0.93).into(), hcr(s, 0.85).into()],
        trajectories,
        initial_states: None,
    }
}

fn solve(be: &CpuBackend, p: &EnsembleProblem) -> EnsembleSolution {
    be.solve(p, &|_| {}).expect("valid problem")
}

/// Bitwise equality of two solutions (f64 `==` would let -0 equal +0 and fail on NaN).
fn assert_bitwise(a: &EnsembleSolution, b: &EnsembleSolution, what: &str) {
    let bits = |v: &[f64]| v.iter().map(|x| x.to_bits()).collect::<Vec<_>>();
    assert_eq!(a.len, b.len, "{what}: len");
    assert_eq!(a.status, b.status, "{what}: status");
    assert_eq!(bits(&a.poincare), bits(&b.poincare), "{what}: poincare");
    assert_eq!(bits(&a.series), bits(&b.series), "{what}: series");
    assert_eq!(
        bits(&a.lyapunov_log_sum),
        bits(&b.lyapunov_log_sum),
        "{what}: lyapunov"
    );
    assert_eq!(
        a.lyapunov_periods, b.lyapunov_periods,
        "{what}: lyapunov periods"
    );
    let bits = |s: &Vec<f64>| s.iter().map(|v| v.to_bits()).collect::<Vec<u64>>();
    let fa: Vec<Vec<u64>> = a.final_state.iter().map(bits).collect();
    let fb: Vec<Vec<u64>> = b.final_state.iter().map(bits).collect();
    assert_eq!(fa, fb, "{what}: final state");
}

fn levels() -> Vec<SimdLevel> {
    [SimdLevel::Avx512, SimdLevel::Avx2, SimdLevel::Generic]
        .into_iter()
        .filter(|l| l.is_supported())
        .collect()
}

#[test]
fn blocked_equals_scalar_bit_for_bit() {
    for precision in [Precision::F64, Precision::F32] {
        for lyapunov in [false, true] {
            let p = mixed_problem(precision, lyapunov);
            let reference = solve(&CpuBackend::scalar(), &p);
            assert!(reference
                .status
                .iter()
                .all(|s| *s == TrajectoryStatus::Finished));
            for level in levels() {
                let fast = solve(&CpuBackend::new().with_simd(level), &p);
                assert_bitwise(
                    &reference,
                    &fast,
                    &format!("{precision} lyapunov={lyapunov} {}", level.name()),
                );
            }
        }
    }
}

#[test]
fn recording_follows_the_semantics() {
    // One trajectory, checked against a hand-written loop over the scalar step.
    let mut set = settings(Precision::F64, true);
    set.periods = 30;
    set.transient = 10;
    set.poincare_points = 5;
    set.series_periods = 4;
    set.series_samples_per_period = 4;
    let s = set.steps_per_period;
    let params = TrajectoryParams {
        x0: 0.2,
        v0: 0.1,
        ..TrajectoryParams::study_light_load()
    };
    let p = EnsembleProblem::single(set.clone(), 0.7, hcr(s, 1.0), params);
    let sol = solve(&CpuBackend::new(), &p);

    let table = NodeTable::<f64>::from_nodes(&hcr(s, 1.0));
    let c = forcing_table::<f64>(s, 0.7);
    let sp = StepParams::<f64>::from_trajectory(&params, s);
    let mut st = State::new(0.2, 0.1);
    let (mut poincare, mut series, mut log_sum) = (vec![], vec![], 0.0);
    for period in 0..30 {
        for j in 0..s as usize {
            if period >= 26 && j % 16 == 0 {
                series.push(st.x);
            }
            rk4::step_tangent(
                &mut st,
                &sp,
                table.step_nodes(j),
                [c[2 * j], c[2 * j + 1], c[2 * j + 2]],
            );
        }
        let n = rk4::tangent_norm(st.dx, st.dv);
        st.dx /= n;
        st.dv /= n;
        if period >= 10 {
            log_sum += n.ln();
        }
        if period >= 25 {
            poincare.extend([st.x, st.v]);
        }
    }
    assert_eq!(sol.poincare, poincare);
    assert_eq!(sol.series, series);
    assert_eq!(sol.lyapunov_log_sum, vec![log_sum]);
    assert_eq!(sol.lyapunov_periods, 20);
    assert_eq!(sol.final_state, vec![[st.x, st.v]]);
    assert_eq!(sol.poincare_of(0).count(), 5);
    // The first sample of a period is x at the start of that period = the previous
    // period's Poincaré x (periods 26..29 vs Poincaré points of periods 25..28).
    for (q, pt) in sol.poincare_of(0).take(4).enumerate() {
        assert_eq!(sol.series_of(0)[q * 4], pt[0]);
    }
}

#[test]
fn lyapunov_of_the_linear_damped_oscillator_is_minus_xi() {
    // b = 0 and constant stiffness: the tangent equation is the damped oscillator itself,
    // whose solutions decay like exp(-xi tau); the largest exponent per unit tau is -xi.
    // 20000 periods make the bounded oscillation of the norm (relative size ~ xi) negligible
    // (< 1e-6 after division by the run length).
    for (xi, kappa) in [(0.05, 1.0), (0.02, 1.4)] {
        let set = IntegrationSettings {
            steps_per_period: 64,
            periods: 20_000,
            transient: 1000,
            poincare_points: 1,
            series_samples_per_period: 0,
            series_periods: 0,
            lyapunov: true,
            precision: Precision::F64,
            divergence_bound: 1e6,
            keep_series: true,
        };
        let params = TrajectoryParams {
            damping: xi,
            backlash: 0.0,
            ..TrajectoryParams::study_light_load()
        };
        let p = EnsembleProblem::single(
            set,
            0.0,
            StiffnessNodes::constant(64, kappa).unwrap(),
            params,
        );
        let sol = solve(&CpuBackend::new(), &p);
        let per_tau = sol.lyapunov_per_period(0).unwrap() / params.mesh_period_tau();
        assert!(
            (per_tau + xi).abs() < 1e-6,
            "xi = {xi}: lambda = {per_tau}, error {:e}",
            per_tau + xi
        );
    }
}

#[test]
fn strongly_damped_tangent_does_not_underflow() {
    // Overdamped linear case: xi = 1.25, kappa = 1, b = 0, so mu = -0.5 and -2.0 (real).
    // At w_h = 0.02 (T = 314) the slow mode decays by e^(-0.5 T) = e^-157 per period, below
    // f32's smallest normal number (e^-87); the in-period rescaling keeps the tangent
    // representable. After the first period the tangent lies on the slow eigenvector (the fast
    // mode is 0.42^512 times smaller), so each period multiplies it by exactly P(h mu)^S with
    // P(z) = 1 + z + z^2/2 + z^3/6 + z^4/24 the RK4 amplification, and the exponent per unit
    // tau is ln P(-0.5 h) / h (about -0.5, RK4's error at h = 0.61).
    let s = 512u32;
    let h = std::f64::consts::TAU / 0.02 / s as f64;
    let z = -0.5 * h;
    let p_z = 1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0;
    let expected = p_z.ln() / h;
    for precision in [Precision::F32, Precision::F64] {
        let set = IntegrationSettings {
            steps_per_period: s,
            periods: 40,
            transient: 5,
            poincare_points: 5,
            series_samples_per_period: 0,
            series_periods: 0,
            lyapunov: true,
            precision,
            divergence_bound: 1e6,
            keep_series: true,
        };
        let params = TrajectoryParams {
            damping: 1.25,
            omega: 0.02,
            backlash: 0.0,
            ..TrajectoryParams::study_light_load()
        };
        let p =
            EnsembleProblem::single(set, 0.0, StiffnessNodes::constant(s, 1.0).unwrap(), params);
        for be in [CpuBackend::new(), CpuBackend::scalar()] {
            let sol = solve(&be, &p);
            assert_eq!(sol.status[0], TrajectoryStatus::Finished, "{precision}");
            let per_tau = sol.lyapunov_per_period(0).unwrap() / params.mesh_period_tau();
            let tol = if precision == Precision::F64 {
                1e-10
            } else {
                1e-5
            };
            assert!(
                (per_tau - expected).abs() < tol,
                "{precision}: lambda {per_tau} vs {expected}"
            );
        }
    }
}

#[test]
fn f32_agrees_with_f64_on_periodic_cases() {
    // Three cases that settle on a period-1 orbit with this stiffness (checked below in f64):
    // the study's heavy load, a large load, and the light load with strong damping. The f32
    // Poincaré points match f64 to 1e-4 and the Lyapunov exponents to 1e-3.
    let mut set = settings(Precision::F64, true);
    set.periods = 600;
    set.transient = 500;
    set.poincare_points = 50;
    let cases = [
        TrajectoryParams::study_heavy_load(),
        TrajectoryParams {
            load: 0.3,
            ..TrajectoryParams::study_light_load()
        },
        TrajectoryParams {
            damping: 0.2,
            ..TrajectoryParams::study_light_load()
        },
    ];
    for params in cases {
        let p64 = EnsembleProblem::single(set.clone(), 0.0, hcr(64, 1.0), params);
        let mut p32 = p64.clone();
        p32.settings.precision = Precision::F32;
        let a = solve(&CpuBackend::new(), &p64);
        let b = solve(&CpuBackend::new(), &p32);
        let pts: Vec<[f64; 2]> = a.poincare_of(0).collect();
        // Period 1 in f64: the recorded points coincide.
        let spread = pts
            .iter()
            .map(|q| (q[0] - pts[0][0]).abs().max((q[1] - pts[0][1]).abs()))
            .fold(0.0, f64::max);
        assert!(spread < 1e-9, "f64 orbit not period 1: spread {spread:e}");
        for (q64, q32) in a.poincare_of(0).zip(b.poincare_of(0)) {
            assert!(
                (q64[0] - q32[0]).abs() < 1e-4 && (q64[1] - q32[1]).abs() < 1e-4,
                "f64 {q64:?} vs f32 {q32:?}"
            );
        }
        let (l64, l32) = (
            a.lyapunov_per_period(0).unwrap(),
            b.lyapunov_per_period(0).unwrap(),
        );
        assert!(
            l64 < 0.0 && (l64 - l32).abs() < 1e-3,
            "lyapunov {l64} vs {l32}"
        );
    }
}

#[test]
fn divergence_is_contained_and_zeroed() {
    // Trajectory 1 stays finite but exceeds a divergence bound of 0.9 (a load of 2). The
    // others must be exactly as when solved alone. (A trajectory that blows up to inf/NaN
    // through an unstable step is refused before the solve: see the next test; the driver's
    // containment of non-finite values is tested inside `backend::cpu`.)
    for precision in [Precision::F64, Precision::F32] {
        let mut set = settings(precision, true);
        set.steps_per_period = 8;
        set.series_samples_per_period = 2;
        set.divergence_bound = 0.9;
        let good = TrajectoryParams::study_heavy_load();
        let big = TrajectoryParams { load: 2.0, ..good };
        let p = EnsembleProblem {
            settings: set,
            psi_rad: 0.0,
            model: gearwear::dynamics::ModelKind::Study,
            tables: vec![hcr(8, 1.0).into()],
            trajectories: vec![good, big, good],
            initial_states: None,
        };
        for be in [CpuBackend::new(), CpuBackend::scalar()] {
            let sol = solve(&be, &p);
            use TrajectoryStatus::*;
            assert_eq!(sol.status, vec![Finished, Diverged, Finished]);
            assert!(sol.poincare_of(1).all(|q| q == [0.0, 0.0]));
            assert!(sol.series_of(1).iter().all(|x| *x == 0.0));
            assert_eq!(sol.lyapunov_log_sum[1], 0.0);
            assert_eq!(sol.final_state[1], [0.0, 0.0]);
            let all_finite = sol
                .poincare
                .iter()
                .chain(&sol.series)
                .chain(&sol.lyapunov_log_sum);
            assert!(all_finite.into_iter().all(|x| x.is_finite()));
            let alone = solve(
                &be,
                &EnsembleProblem {
                    trajectories: vec![good],
                    ..p.clone()
                },
            );
            assert_eq!(
                sol.poincare_of(0).collect::<Vec<_>>(),
                alone.poincare_of(0).collect::<Vec<_>>()
            );
            assert_eq!(sol.final_state[2], alone.final_state[0]);
            assert_eq!(sol.lyapunov_log_sum[2], alone.lyapunov_log_sum[0]);
        }
    }
}

/// A stiffness of 1e4 (omega = 100 in units of omega_n) at S = 8: `|lambda| h` = 78.5, far
/// outside RK4's stability region (it blew up to inf within a period before the check): refused
/// by every backend before the solve, naming `steps_per_period` and the S that is stable
/// (`ceil(100 * 2 pi / 2.7)` = 233).
#[test]
fn an_unstable_step_is_refused_before_the_solve() {
    let mut set = settings(Precision::F64, true);
    set.steps_per_period = 8;
    set.series_samples_per_period = 2;
    let good = TrajectoryParams::study_heavy_load();
    let p = EnsembleProblem {
        settings: set,
        psi_rad: 0.0,
        model: gearwear::dynamics::ModelKind::Study,
        tables: vec![
            hcr(8, 1.0).into(),
            StiffnessNodes::constant(8, 1e4).unwrap().into(),
        ],
        trajectories: vec![
            good,
            TrajectoryParams {
                stiffness_index: 1,
                ..good
            },
        ],
        initial_states: None,
    };
    for be in [CpuBackend::new(), CpuBackend::scalar()] {
        let e = be.solve(&p, &|_| {}).unwrap_err().to_string();
        assert!(
            e.contains("`steps_per_period`: 8")
                && e.contains("at least 233 ")
                && e.contains("trajectory 1"),
            "{e}"
        );
    }
}

#[test]
fn reruns_order_threads_and_batching_do_not_change_results() {
    let p = mixed_problem(Precision::F64, true);
    let base = solve(&CpuBackend::new(), &p);
    assert_bitwise(&base, &solve(&CpuBackend::new(), &p), "rerun");
    for threads in [1, 3] {
        assert_bitwise(
            &base,
            &solve(&CpuBackend::new().with_threads(threads), &p),
            "threads",
        );
    }
    // Reversed and rotated orders: results come back in the problem's order.
    let n = p.len();
    let perm: Vec<usize> = (0..n).map(|i| (i * 37 + 11) % n).collect();
    let mut q = p.clone();
    q.trajectories = perm.iter().map(|&i| p.trajectories[i]).collect();
    let sq = solve(&CpuBackend::new(), &q);
    for (new, &old) in perm.iter().enumerate() {
        assert_eq!(sq.final_state[new], base.final_state[old]);
        assert_eq!(sq.lyapunov_log_sum[new], base.lyapunov_log_sum[old]);
        assert_eq!(sq.series_of(new), base.series_of(old));
    }
    // Batches of 7 solved separately give the same numbers.
    for (b, chunk) in p.trajectories.chunks(7).enumerate() {
        let part = solve(
            &CpuBackend::new(),
            &EnsembleProblem {
                trajectories: chunk.to_vec(),
                ..p.clone()
            },
        );
        for i in 0..chunk.len() {
            assert_eq!(part.final_state[i], base.final_state[b * 7 + i]);
            assert_eq!(
                part.poincare_of(i).collect::<Vec<_>>(),
                base.poincare_of(b * 7 + i).collect::<Vec<_>>()
            );
        }
    }
}

#[test]
fn progress_reaches_the_total() {
    let p = mixed_problem(Precision::F32, false);
    for be in [CpuBackend::new(), CpuBackend::scalar()] {
        let last = AtomicU64::new(0);
        be.solve(&p, &|n| {
            last.fetch_max(n, Ordering::Relaxed);
        })
        .unwrap();
        assert_eq!(last.load(Ordering::Relaxed), p.len() as u64 * 120);
    }
}

#[test]
fn bad_input_is_an_error_naming_the_field() {
    let base = mixed_problem(Precision::F64, false);
    let field_of = |p: &EnsembleProblem| match CpuBackend::new().solve(p, &|_| {}) {
        Err(Error::InvalidInput { field, .. }) => field,
        other => panic!("expected an invalid-input error, got {other:?}"),
    };
    let mut p = base.clone();
    p.settings.steps_per_period = 0;
    assert_eq!(field_of(&p), "steps_per_period");
    let mut p = base.clone();
    p.settings.transient = p.settings.periods;
    assert_eq!(field_of(&p), "transient");
    let mut p = base.clone();
    p.settings.periods = 0;
    assert_eq!(field_of(&p), "periods");
    let mut p = base.clone();
    p.trajectories[5].load = f64::NAN;
    assert_eq!(field_of(&p), "load");
    let mut p = base.clone();
    p.trajectories[9].damping = -0.01;
    assert_eq!(field_of(&p), "damping");
    let mut p = base.clone();
    p.psi_rad = f64::INFINITY;
    assert_eq!(field_of(&p), "psi");
    let mut p = base.clone();
    p.trajectories[3].stiffness_index = 3;
    assert_eq!(field_of(&p), "stiffness_index");
    assert!(CpuBackend::new().solve(&base, &|_| {}).is_ok());
    assert!(matches!(
        CpuBackend::new().with_threads(0).solve(&base, &|_| {}),
        Err(Error::InvalidInput { field, .. }) if field == "threads"
    ));
}

#[test]
fn empty_ensemble_and_lone_trajectory() {
    let mut p = mixed_problem(Precision::F64, true);
    let one = EnsembleProblem {
        trajectories: vec![p.trajectories[17]],
        ..p.clone()
    };
    p.trajectories.clear();
    let sol = solve(&CpuBackend::new(), &p);
    assert_eq!(sol.len, 0);
    assert!(sol.poincare.is_empty() && sol.status.is_empty());
    // A lone trajectory runs one chunk of the blocked path; it equals the scalar reference.
    assert_bitwise(
        &solve(&CpuBackend::scalar(), &one),
        &solve(&CpuBackend::new(), &one),
        "lone trajectory",
    );
}
