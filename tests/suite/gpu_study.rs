//! The study's model on the GPU against the CPU path, judged by what users read: the regime
//! class (crate::analysis::classify, the classifier of `simulate`, `ensemble`, `reproduce`).
//!
//! - The study's eight cases (F_m = 0.04, 0.08 at N = 0, 2e6, 6e6, 1e7 cycles, the `simulate`
//!   defaults) get the same class and period on both backends, in f64 and in f32.
//! - A 4096-trajectory f32 sweep (1024 loads over [0.02, 0.10] x the four wear states): the same
//!   class for at least 99 % of the trajectories (issue 4) and the Poincaré points of the
//!   periodic ones within 1e-4.

use crate::gpu_support;

use gearwear::analysis::{classify, Regime};
use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::GpuOptions;
use gearwear::backend::{Backend, EnsembleSolution};
use gearwear::dynamics::{EnsembleProblem, IntegrationSettings, Precision, TrajectoryParams};
use gpu_support::*;

fn labels(sol: &EnsembleSolution, problem: &EnsembleProblem) -> Vec<String> {
    (0..sol.len)
        .map(|i| classify(sol, i, problem).label())
        .collect()
}

#[test]
fn the_eight_study_cases_get_the_same_class_on_both_backends() {
    let gpu = gpu_f64(GpuOptions::default());
    for precision in [Precision::F64, Precision::F32] {
        let settings = IntegrationSettings {
            precision,
            ..IntegrationSettings::default()
        };
        let mut trajectories = Vec::new();
        for load in [0.04, 0.08] {
            for state in 0..4 {
                trajectories.push(TrajectoryParams {
                    load,
                    stiffness_index: state,
                    ..TrajectoryParams::study_light_load()
                });
            }
        }
        let problem = EnsembleProblem {
            model: gearwear::dynamics::ModelKind::Study,
            tables: study_stiffness(settings.steps_per_period)
                .into_iter()
                .map(Into::into)
                .collect(),
            settings,
            psi_rad: 0.0,
            trajectories,
            initial_states: None,
        };
        let g = gpu.solve(&problem, &|_| {}).unwrap();
        let c = CpuBackend::new().solve(&problem, &|_| {}).unwrap();
        let (lg, lc) = (labels(&g, &problem), labels(&c, &problem));
        for (i, t) in problem.trajectories.iter().enumerate() {
            eprintln!(
                "{precision} F_m = {} N = {:e}: gpu {} / cpu {}",
                t.load, STUDY_CYCLES[t.stiffness_index as usize], lg[i], lc[i]
            );
        }
        assert_eq!(lg, lc, "{precision}: classes differ between GPU and CPU");
        // Heavy load unworn: periodic (the study's narrative and issue 3's test).
        assert!(lg[4].starts_with("periodic"), "{precision}: {}", lg[4]);
    }
}

#[test]
fn study_sweep_of_4096_f32_classes_agree_for_99_percent() {
    let settings = IntegrationSettings {
        periods: 600,
        transient: 300,
        precision: Precision::F32,
        ..IntegrationSettings::default()
    };
    let stiffness = study_stiffness(settings.steps_per_period);
    let problem = load_sweep(4096, settings, stiffness);
    let gpu = gpu(GpuOptions::default());
    let g = gpu.solve(&problem, &|_| {}).unwrap();
    let c = CpuBackend::new().solve(&problem, &|_| {}).unwrap();
    let (lg, lc) = (labels(&g, &problem), labels(&c, &problem));
    let same = lg.iter().zip(&lc).filter(|(a, b)| a == b).count();
    let periodic: Vec<usize> = (0..problem.len())
        .filter(|&i| classify(&c, i, &problem).regime == Regime::Periodic)
        .collect();
    let d = max_poincare_diff(&g, &c, &periodic);
    let identical = (0..problem.len())
        .filter(|&i| g.poincare_of(i).eq(c.poincare_of(i)))
        .count();
    let mut counts = std::collections::BTreeMap::new();
    for l in &lc {
        *counts
            .entry(l.split('-').next().unwrap_or("").to_string())
            .or_insert(0) += 1;
    }
    eprintln!(
        "{}: class agreement {same}/{} = {:.2} %, {} periodic, max Poincaré difference {d:e}, \
         {identical} bit-identical; CPU classes {counts:?}",
        gpu.name(),
        problem.len(),
        100.0 * same as f64 / problem.len() as f64,
        periodic.len()
    );
    assert!(
        same * 100 >= 99 * problem.len(),
        "class agreement {same}/{}",
        problem.len()
    );
    assert!(d <= 1e-4, "f32 Poincaré difference {d:e} > 1e-4");
    assert!(
        periodic.len() > 100,
        "the sweep should hold periodic trajectories"
    );
}
