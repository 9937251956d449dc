//! The GPU backend's contract beyond the numbers: divergence handling, results independent of
//! how the work is split (batches, dispatches, workgroups, lanes), progress reports, a lost
//! device as an error value.

use crate::gpu_support;

use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::GpuOptions;
use gearwear::backend::{Backend, TrajectoryStatus};
use gearwear::dynamics::{EnsembleProblem, Precision, TrajectoryParams};
use gearwear::Error;
use gpu_support::*;
use std::sync::atomic::{AtomicU64, Ordering};

/// 257 trajectories (not a multiple of any lane or workgroup count) on three wear states, every
/// fifth one undamped and driven hard at resonance so it grows past the divergence bound.
fn mixed_problem(precision: Precision) -> EnsembleProblem {
    let mut p = load_sweep(
        257,
        settings(precision, 120, 60, 16),
        vec![
            stiffness(128, 0.0),
            stiffness(128, 0.07),
            stiffness(128, 0.14),
        ],
    );
    p.settings.divergence_bound = 50.0;
    for (i, t) in p.trajectories.iter_mut().enumerate() {
        if i % 5 == 2 {
            *t = TrajectoryParams {
                damping: 0.0,
                fh: 5.0,
                backlash: 0.0,
                stiffness_index: t.stiffness_index,
                ..TrajectoryParams::study_light_load()
            };
        }
    }
    p
}

#[test]
fn diverging_trajectories_are_marked_zeroed_and_leave_the_others_alone() {
    for precision in [Precision::F32, Precision::F64] {
        let p = mixed_problem(precision);
        let g = gpu_f64(GpuOptions::default()).solve(&p, &|_| {}).unwrap();
        let c = CpuBackend::new().solve(&p, &|_| {}).unwrap();
        assert_eq!(g.status, c.status, "{precision}");
        let diverged: Vec<usize> = (0..p.len())
            .filter(|&i| g.status[i] == TrajectoryStatus::Diverged)
            .collect();
        assert_eq!(
            diverged,
            (2..p.len()).step_by(5).collect::<Vec<_>>(),
            "{precision}"
        );
        for &i in &diverged {
            assert!(g.poincare_of(i).all(|q| q == [0.0, 0.0]));
            assert!(g.series_of(i).iter().all(|&x| x == 0.0));
            assert_eq!(g.final_state[i], [0.0, 0.0]);
            assert_eq!(g.lyapunov_log_sum[i], 0.0);
        }
        assert!(g.poincare.iter().chain(&g.series).all(|v| v.is_finite()));
        // The others are exactly what they are without the diverging neighbours.
        let mut calm = p.clone();
        calm.trajectories = (0..p.len())
            .filter(|i| i % 5 != 2)
            .map(|i| p.trajectories[i])
            .collect();
        let gc = gpu_f64(GpuOptions::default())
            .solve(&calm, &|_| {})
            .unwrap();
        for (k, i) in (0..p.len()).filter(|i| i % 5 != 2).enumerate() {
            assert!(
                g.poincare_of(i).eq(gc.poincare_of(k)),
                "{precision} trajectory {i}"
            );
            assert_eq!(g.final_state[i], gc.final_state[k]);
        }
    }
}

#[test]
fn results_do_not_depend_on_batches_dispatches_workgroups_or_lanes() {
    for precision in [Precision::F32, Precision::F64] {
        let p = mixed_problem(precision);
        let reference = gpu_f64(GpuOptions::default()).solve(&p, &|_| {}).unwrap();
        let splits = [
            (Some(100), Some(7), 32, Some(1)),
            (Some(64), Some(1), 256, Some(2)),
            (Some(33), None, 128, Some(4)),
            (None, Some(120), 64, Some(1)),
        ];
        for (max_batch, ppd, wg, lanes) in splits {
            let options = GpuOptions {
                max_batch,
                periods_per_dispatch: ppd,
                workgroup_size: wg,
                lanes,
                ..GpuOptions::default()
            };
            let s = gpu_f64(options.clone()).solve(&p, &|_| {}).unwrap();
            assert_eq!(s, reference, "{precision} {options:?}");
        }
    }
}

#[test]
fn progress_counts_trajectory_periods_up_to_the_total() {
    let p = mixed_problem(Precision::F32);
    let seen = AtomicU64::new(0);
    let calls = AtomicU64::new(0);
    let options = GpuOptions {
        max_batch: Some(100),
        periods_per_dispatch: Some(10),
        ..GpuOptions::default()
    };
    gpu(options)
        .solve(&p, &|done| {
            let before = seen.swap(done, Ordering::SeqCst);
            assert!(done > before, "progress must increase: {before} -> {done}");
            calls.fetch_add(1, Ordering::SeqCst);
        })
        .unwrap();
    assert_eq!(seen.load(Ordering::SeqCst), 257 * 120);
    // Three batches of twelve dispatches each.
    assert_eq!(calls.load(Ordering::SeqCst), 36);
}

#[test]
fn a_lost_device_is_an_error_not_a_panic_or_a_hang() {
    let p = mixed_problem(Precision::F32);
    let backend = gpu(GpuOptions::default());
    backend.solve(&p, &|_| {}).unwrap();
    backend.destroy_device();
    match backend.solve(&p, &|_| {}) {
        Err(Error::Gpu(m)) => assert!(
            m.contains("lost") || m.contains("destroyed") || m.contains("invalid"),
            "{m}"
        ),
        other => panic!("expected Error::Gpu, got {other:?}"),
    }
}

#[test]
fn bad_options_and_problems_are_errors() {
    // Refused for the option itself, before any adapter is opened: the error names the option,
    // its value and the allowed set, so a missing adapter cannot pass for this refusal.
    let refused =
        |options: GpuOptions| match gearwear::backend::gpu::GpuBackend::new(options, false) {
            Err(Error::InvalidInput {
                field,
                value,
                allowed,
            }) => (field, value, allowed),
            Err(other) => panic!("expected Error::InvalidInput, got {other:?}"),
            Ok(_) => panic!("accepted"),
        };
    let (field, value, allowed) = refused(GpuOptions {
        workgroup_size: 100,
        ..GpuOptions::default()
    });
    assert_eq!((field.as_str(), value.as_str()), ("workgroup_size", "100"));
    assert!(allowed.starts_with("one of ["), "{allowed}");
    let (field, value, allowed) = refused(GpuOptions {
        lanes: Some(3),
        ..GpuOptions::default()
    });
    assert_eq!((field.as_str(), value.as_str()), ("lanes", "3"));
    assert!(allowed.starts_with("one of ["), "{allowed}");
    // A trajectory pointing past the stiffness tables, refused by name on the adapter.
    let mut p = mixed_problem(Precision::F32);
    p.trajectories[3].stiffness_index = 9;
    match gpu(GpuOptions::default()).solve(&p, &|_| {}) {
        Err(Error::InvalidInput { field, value, .. }) => {
            assert!(field.ends_with("stiffness_index"), "{field}");
            assert_eq!(value, "9");
        }
        other => panic!("expected Error::InvalidInput, got {other:?}"),
    }
    let empty = EnsembleProblem {
        trajectories: vec![],
        ..mixed_problem(Precision::F32)
    };
    let s = gpu(GpuOptions::default()).solve(&empty, &|_| {}).unwrap();
    assert_eq!(s.len, 0);
}

/// llvmpipe stops every shader loop after 65535 iterations in all; 1000 periods of S = 128
/// asked for in one dispatch must still integrate every step (regression: it once returned
/// wrong orbits silently).
#[test]
fn long_runs_are_dispatched_within_the_software_loop_limit() {
    let mut p = mixed_problem(Precision::F32);
    p.trajectories.truncate(8);
    p.settings.periods = 1000;
    p.settings.transient = 500;
    p.settings.divergence_bound = 1e6;
    let options = GpuOptions {
        periods_per_dispatch: Some(1000),
        ..GpuOptions::default()
    };
    let g = gpu(options).solve(&p, &|_| {}).unwrap();
    let c = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    assert_eq!(g.poincare, c.poincare);
    assert_eq!(g.final_state, c.final_state);
    assert_eq!(g.status, c.status);
}

#[test]
fn a_period_longer_than_the_software_loop_limit_is_refused_there() {
    let steps = 32768;
    let mut p = EnsembleProblem::single(
        settings(Precision::F32, 2, 0, 1),
        0.0,
        stiffness(steps, 0.0),
        TrajectoryParams::study_heavy_load(),
    );
    p.settings.steps_per_period = steps;
    p.settings.series_periods = 0;
    let backend = gpu(GpuOptions::default());
    let r = backend.solve(&p, &|_| {});
    if backend.adapter().hardware {
        r.unwrap();
    } else {
        match r {
            Err(Error::InvalidInput { field, .. }) => assert_eq!(field, "steps_per_period"),
            other => panic!("expected a steps_per_period error, got {other:?}"),
        }
    }
}

#[test]
fn a_strongly_damped_tangent_is_rescaled_not_lost() {
    // The CPU path's case (tests/suite/cpu_backend.rs): overdamped linear oscillator, xi = 1.25,
    // kbar = 1, b = 0, w_h = 0.02, S = 512. The slow mode decays by e^-157 per period, beyond
    // f32's normal range; the shader rescales the tangent by a power of two after every 8th
    // step like `rk4::tangent_rescale`, so the trajectory finishes and its exponent per unit
    // tau is RK4's amplification ln P(-0.5 h) / h, P(z) = 1 + z + z^2/2 + z^3/6 + z^4/24.
    use gearwear::dynamics::{IntegrationSettings, StiffnessNodes};
    let s = 512u32;
    let h = std::f64::consts::TAU / 0.02 / s as f64;
    let z = -0.5 * h;
    let expected = (1.0 + z + z * z / 2.0 + z.powi(3) / 6.0 + z.powi(4) / 24.0).ln() / h;
    for (precision, tol) in [(Precision::F32, 1e-5), (Precision::F64, 1e-10)] {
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
        let g = gpu_f64(GpuOptions::default()).solve(&p, &|_| {}).unwrap();
        assert_eq!(g.status[0], TrajectoryStatus::Finished, "{precision}");
        let per_tau = g.lyapunov_per_period(0).unwrap() / params.mesh_period_tau();
        assert!(
            (per_tau - expected).abs() < tol,
            "{precision}: lambda {per_tau} vs {expected}"
        );
    }
}
