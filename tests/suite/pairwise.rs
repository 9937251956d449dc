//! The pair-wise contact model (issue 8 §4) against the study model and across backends.
//!
//! * With the whole mesh stiffness in one pair slot and no deviations the pair-wise force is,
//!   operation for operation, the study model's (`madd(-kbar, x - b, g)` on the drive side,
//!   `madd(-kbar, x + b, g)` on the back side, exact zeros elsewhere), so the two models must
//!   agree bit for bit, on every CPU path and on the GPU in f32.
//! * With the stiffness split over three slots (as the tooth pairs share it) and no
//!   deviations the force is the same sum in another order: f64 Poincaré points of periodic
//!   trajectories within 1e-9.
//! * A constant deviation `e` on every pair moves the drive-side edge of the dead zone from
//!   `b` to `b + e`: the study model with half backlash `b + e/2` in the coordinate
//!   `z = x - e/2` (within 1e-9 in f64 on periodic trajectories).
//! * CPU and GPU on the same pair-wise problem with deviations: f32 bit for bit on lavapipe,
//!   f64 within 1e-9 on every periodic trajectory that stays on its attractor (>= 93 %; the
//!   others switch to a coexisting periodic or chaotic attractor), the same class for >= 99 %
//!   of 4096.

use crate::gpu_support;

use gearwear::analysis::{classify, Regime};
use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::GpuOptions;
use gearwear::backend::{Backend, EnsembleSolution, TrajectoryStatus};
use gearwear::dynamics::model::{Model, PairwiseModel};
use gearwear::dynamics::{EnsembleProblem, ModelKind, PhaseTable, Precision, TrajectoryParams};
use gpu_support::*;

/// A pair-wise table that puts a whole study stiffness into slot 0 (no deviations).
fn slot0_table(study: &PhaseTable) -> PhaseTable {
    let k = study.channel("kbar").unwrap();
    let n = k.len();
    PhaseTable::from_fn(study.steps_per_period, PairwiseModel::TABLE_CHANNELS, |y| {
        let kk = k[(y * n as f64).round() as usize % n];
        vec![kk, kk, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0]
    })
    .unwrap()
}

/// A pair-wise table splitting the study stiffness over three slots (shares 0.5, 0.3, 0.2).
fn split_table(study: &PhaseTable) -> PhaseTable {
    let k = study.channel("kbar").unwrap();
    let n = k.len();
    PhaseTable::from_fn(study.steps_per_period, PairwiseModel::TABLE_CHANNELS, |y| {
        let kk = k[(y * n as f64).round() as usize % n];
        vec![
            kk,
            0.5 * kk,
            0.0,
            0.3 * kk,
            0.0,
            0.2 * kk,
            0.0,
            0.0,
            0.0,
            0.0,
        ]
    })
    .unwrap()
}

fn as_model(p: &EnsembleProblem, model: ModelKind, tables: Vec<PhaseTable>) -> EnsembleProblem {
    EnsembleProblem {
        model,
        tables,
        ..p.clone()
    }
}

/// How many of the trajectories `ids` have all their Poincaré points within `tol` in `a` and
/// `b`, and the largest difference among those. Where a transient ends on one of several
/// coexisting attractors, a last-digit difference can decide which (both orbits are then
/// periodic and correct to their rounding): such switches are counted; each caller states the
/// share it allows (1 % for the split stiffness, 7 % against the GPU's unfused f64).
fn within(a: &EnsembleSolution, b: &EnsembleSolution, ids: &[usize], tol: f64) -> (usize, f64) {
    let mut close = 0;
    let mut worst = 0.0_f64;
    for &i in ids {
        let d = max_poincare_diff(a, b, &[i]);
        if d < tol {
            close += 1;
            worst = worst.max(d);
        }
    }
    (close, worst)
}

/// The Poincaré points of trajectory `i` of a pair-wise problem, integrated by the shared RK4
/// step in the unfused f64 arithmetic of `gpu_support::Unfused` (the state does not depend on
/// the tangent, so the tangent is not carried).
fn unfused_poincare(p: &EnsembleProblem, i: usize) -> Vec<[f64; 2]> {
    use gearwear::dynamics::model::consts_in;
    use gearwear::dynamics::phase::node_rows;
    use gearwear::dynamics::rk4::{rk4_step, Real, StepSizes};
    type R = Unfused;
    let t = &p.trajectories[i];
    let s = p.settings.steps_per_period as usize;
    let cos = gearwear::dynamics::forcing_nodes(p.settings.steps_per_period, p.psi_rad);
    let rows = node_rows::<R>(&p.tables[t.stiffness_index as usize], &cos);
    let w = 1 + PairwiseModel::TABLE_CHANNELS.len();
    let phase = |n: usize| -> [R; 11] { std::array::from_fn(|c| rows[n * w + c]) };
    let c = consts_in::<PairwiseModel, R>(t);
    let hs = StepSizes::<R>::new(t.omega, p.settings.steps_per_period);
    let mut y = [R::from_f64(t.x0), R::from_f64(t.v0)];
    let mut d = y;
    let periods = p.settings.periods as usize;
    let first = periods - p.settings.poincare_points as usize;
    let mut out = vec![];
    for period in 0..periods {
        for j in 0..s {
            let ph = [phase(2 * j), phase(2 * j + 1), phase(2 * j + 2)];
            rk4_step::<PairwiseModel, R, false>(&mut y, &mut d, &c, &hs, &ph);
        }
        if period >= first {
            out.push([y[0].to_f64(), y[1].to_f64()]);
        }
    }
    out
}

fn bits(s: &EnsembleSolution) -> (Vec<u64>, Vec<u64>, Vec<u64>) {
    (
        s.poincare.iter().map(|v| v.to_bits()).collect(),
        s.series.iter().map(|v| v.to_bits()).collect(),
        s.lyapunov_log_sum.iter().map(|v| v.to_bits()).collect(),
    )
}

/// A mixed-wear study sweep of `n` trajectories.
fn study_sweep(precision: Precision, n: usize, periods: u32, transient: u32) -> EnsembleProblem {
    load_sweep(
        n,
        settings(precision, periods, transient, 32),
        vec![stiffness(128, 0.0), stiffness(128, 0.02)],
    )
}

#[test]
fn whole_stiffness_in_one_slot_is_the_study_model_bit_for_bit() {
    for precision in [Precision::F64, Precision::F32] {
        let study = study_sweep(precision, 200, 120, 60);
        let pw = as_model(
            &study,
            ModelKind::Pairwise,
            study.tables.iter().map(slot0_table).collect(),
        );
        let a = CpuBackend::new().solve(&study, &|_| {}).unwrap();
        for be in [CpuBackend::new(), CpuBackend::scalar()] {
            let b = be.solve(&pw, &|_| {}).unwrap();
            assert_eq!(a.status, b.status);
            assert_eq!(bits(&a), bits(&b), "{precision} {}", be.name());
        }
    }
    // And on the GPU in f32.
    let study = study_sweep(Precision::F32, 256, 120, 60);
    let pw = as_model(
        &study,
        ModelKind::Pairwise,
        study.tables.iter().map(slot0_table).collect(),
    );
    let a = CpuBackend::new().solve(&study, &|_| {}).unwrap();
    let g = gpu(GpuOptions::default()).solve(&pw, &|_| {}).unwrap();
    assert_eq!(a.poincare, g.poincare, "GPU f32 pair-wise vs CPU f32 study");
    assert_eq!(a.series, g.series);
}

#[test]
fn stiffness_split_over_slots_agrees_with_the_study_model() {
    let study = study_sweep(Precision::F64, 256, 600, 400);
    let pw = as_model(
        &study,
        ModelKind::Pairwise,
        study.tables.iter().map(split_table).collect(),
    );
    let a = CpuBackend::new().solve(&study, &|_| {}).unwrap();
    let b = CpuBackend::new().solve(&pw, &|_| {}).unwrap();
    let ids = periodic_ids(&a, 1e-12);
    assert!(ids.len() > 100, "{} periodic", ids.len());
    let (close, worst) = within(&a, &b, &ids, 1e-9);
    println!(
        "split slots vs study: {close} of {} periodic within 1e-9 (worst of those {worst:.2e})",
        ids.len()
    );
    assert!(close * 100 >= 99 * ids.len(), "{close} of {}", ids.len());
}

#[test]
fn constant_deviation_is_the_study_model_shifted() {
    let e = 0.3;
    let study = study_sweep(Precision::F64, 128, 600, 400);
    let pw_tables: Vec<PhaseTable> = study
        .tables
        .iter()
        .map(|t| {
            let k = t.channel("kbar").unwrap();
            let n = k.len();
            PhaseTable::from_fn(t.steps_per_period, PairwiseModel::TABLE_CHANNELS, |y| {
                let kk = k[(y * n as f64).round() as usize % n];
                vec![kk, 0.6 * kk, e, 0.4 * kk, e, 0.0, e, 0.0, 0.0, 0.0]
            })
            .unwrap()
        })
        .collect();
    // Pair-wise in x with backlash b; study in z = x - e/2 with b' = b + e/2.
    let mut pw = as_model(&study, ModelKind::Pairwise, pw_tables);
    let mut shifted = study.clone();
    for (p, q) in pw
        .trajectories
        .iter_mut()
        .zip(shifted.trajectories.iter_mut())
    {
        p.x0 = 0.1;
        q.x0 = 0.1 - e / 2.0;
        q.backlash = p.backlash + e / 2.0;
    }
    let a = CpuBackend::new().solve(&shifted, &|_| {}).unwrap();
    let b = CpuBackend::new().solve(&pw, &|_| {}).unwrap();
    let ids = periodic_ids(&a, 1e-12);
    assert!(ids.len() > 50, "{} periodic", ids.len());
    let mut worst = 0.0_f64;
    for &i in &ids {
        for (z, x) in a.poincare_of(i).zip(b.poincare_of(i)) {
            worst = worst
                .max((x[0] - e / 2.0 - z[0]).abs())
                .max((x[1] - z[1]).abs());
        }
    }
    println!(
        "constant deviation {e}: {} periodic, worst {worst:.2e}",
        ids.len()
    );
    assert!(worst < 1e-9, "worst {worst:e}");
}

/// 4096 pair-wise trajectories: loads over [0.02, 0.10], two relief amounts.
fn pairwise_sweep(precision: Precision, periods: u32, transient: u32) -> EnsembleProblem {
    let tables = vec![pair_table(128, 0.0, true), pair_table(128, 0.2, true)];
    let n = 4096;
    let trajectories = (0..n)
        .map(|i| TrajectoryParams {
            load: 0.02 + 0.08 * (i / 2) as f64 / (n / 2 - 1) as f64,
            stiffness_index: (i % 2) as u32,
            ..TrajectoryParams::study_light_load()
        })
        .collect();
    EnsembleProblem {
        model: ModelKind::Pairwise,
        settings: settings(precision, periods, transient, 32),
        psi_rad: 0.0,
        tables,
        trajectories,
        initial_states: None,
    }
}

#[test]
fn a_trajectorys_own_relief_equals_the_tabulated_relief() {
    // Relief `a` in the table's deviations, or the same amount carried by the trajectory
    // (`model_params[TIP_RELIEF_UM]`) on a table without it: in f64 the separation is
    // `fma(a, rbar, 0) = round(a rbar)`, the very value the table holds, so bit for bit.
    use gearwear::dynamics::model::pairwise::TIP_RELIEF_UM;
    let a = 0.2;
    let mut with_table = pairwise_sweep(Precision::F64, 80, 40);
    with_table.trajectories.truncate(256);
    with_table.tables = vec![pair_table(128, a, true)];
    for t in with_table.trajectories.iter_mut() {
        t.stiffness_index = 0;
    }
    let mut own = with_table.clone();
    own.tables = vec![pair_table(128, 0.0, true)];
    for t in own.trajectories.iter_mut() {
        t.model_params[TIP_RELIEF_UM] = a;
    }
    let x = CpuBackend::new().solve(&with_table, &|_| {}).unwrap();
    let y = CpuBackend::new().solve(&own, &|_| {}).unwrap();
    assert_eq!(bits(&x), bits(&y));
    // And the GPU carries it the same way (f32: bit for bit with the CPU f32).
    let mut own32 = own.clone();
    own32.settings.precision = Precision::F32;
    let c = CpuBackend::new().solve(&own32, &|_| {}).unwrap();
    let g = gpu(GpuOptions::default()).solve(&own32, &|_| {}).unwrap();
    assert_eq!(c.poincare, g.poincare);
}

#[test]
fn blocked_equals_scalar_for_the_pairwise_model() {
    for precision in [Precision::F64, Precision::F32] {
        let mut p = pairwise_sweep(precision, 80, 40);
        p.trajectories.truncate(300);
        let a = CpuBackend::new().solve(&p, &|_| {}).unwrap();
        let b = CpuBackend::scalar().solve(&p, &|_| {}).unwrap();
        assert_eq!(bits(&a), bits(&b), "{precision}");
    }
}

#[test]
fn gpu_agrees_with_cpu_for_the_pairwise_model() {
    // f32: bit for bit, and the same classes.
    let p = pairwise_sweep(Precision::F32, 300, 200);
    let c = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    let g = gpu(GpuOptions::default()).solve(&p, &|_| {}).unwrap();
    assert_eq!(c.status, g.status);
    assert_eq!(c.poincare, g.poincare, "f32 Poincaré points bit for bit");
    assert_eq!(c.series, g.series, "f32 series bit for bit");
    let same = (0..p.len())
        .filter(|&i| classify(&c, i, &p).regime == classify(&g, i, &p).regime)
        .count();
    println!("pair-wise f32: {same} of {} same class", p.len());
    assert!(same * 100 >= 99 * p.len(), "{same} of {}", p.len());

    // f64: within 1e-9 on the periodic trajectories (lavapipe's f64 fma is unfused).
    let mut p = pairwise_sweep(Precision::F64, 400, 300);
    p.trajectories.truncate(1024);
    let c = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    let g = gpu_f64(GpuOptions::default()).solve(&p, &|_| {}).unwrap();
    assert!(g.status.iter().all(|s| *s == TrajectoryStatus::Finished));
    let ids = periodic_ids(&c, 1e-12);
    assert!(ids.len() > 100, "{} periodic", ids.len());
    // The adapter's f64 is the unfused arithmetic: every trajectory equals, bit for bit, the
    // reference step run with an unfused multiply-add.
    for i in (0..p.len()).step_by(7) {
        let r = unfused_poincare(&p, i);
        let gp: Vec<[f64; 2]> = g.poincare_of(i).collect();
        assert_eq!(gp, r, "trajectory {i}: GPU f64 vs the unfused reference");
    }
    let (close, worst) = within(&c, &g, &ids, 1e-9);
    println!(
        "pair-wise f64: {close} of {} periodic within 1e-9 of the fused CPU (worst {worst:.2e})",
        ids.len()
    );
    // The rest ended on another of the coexisting attractors (or entered a subharmonic at
    // another phase), decided by the last-digit difference between fused and unfused
    // arithmetic; relief and contact loss make this synthetic pair strongly multistable. So
    // the claim for all of them: each periodic CPU trajectory is within 1e-9 on the GPU, or the
    // GPU's settled on an attractor too, classified periodic or chaotic (a switch between
    // coexisting attractors, each orbit correct to its rounding; never unresolved or diverged).
    // Measured, deterministic for this problem with the fused CPU on this machine: 10 of 157,
    // 5 the same period-3 or -6 orbit at another phase, 5 a coexisting chaotic attractor; at
    // least 93 % stay on the same attractor.
    for &i in &ids {
        let d = max_poincare_diff(&c, &g, &[i]);
        if d >= 1e-9 {
            let other = classify(&g, i, &p).regime;
            assert!(
                matches!(other, Regime::Periodic | Regime::Chaotic),
                "trajectory {i}: {d:e} apart and {other:?} on the GPU"
            );
        }
    }
    assert!(close * 100 >= 93 * ids.len(), "{close} of {}", ids.len());
}
