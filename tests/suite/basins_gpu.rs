//! CPU and GPU give the same basin labels (issue 10: at least 99 % on a 10^4 grid), on the
//! study's light-load case whose period-8 and period-6 basins are intertwined (a fractal
//! boundary, the hardest case for agreement). Runs on lavapipe (`WGPU_BACKEND=vulkan`); fails
//! loudly when there is no adapter, never skips.

use crate::gpu_support;

use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::GpuOptions;
use gearwear::backend::Backend;
use gearwear::basins::catalogue::Matching;
use gearwear::basins::continuation::match_attractors;
use gearwear::basins::{basin_map, Axis, BasinGrid, BasinMap, BasinSpec};
use gearwear::dynamics::{IntegrationSettings, ModelKind, Precision, TrajectoryParams};
use gpu_support::{gpu, gpu_f64};

fn spec(precision: Precision) -> BasinSpec {
    let config = gearwear::config::Config::default();
    let d = &config.dynamics;
    let table = gearwear::dynamics::curve::study_stiffness(&config, 0.0, d.stiffness, d.harmonics)
        .unwrap()
        .0
        .table(128)
        .unwrap();
    BasinSpec {
        model: ModelKind::Study,
        table,
        psi_rad: 0.0,
        base: TrajectoryParams::study_light_load(),
        grid: BasinGrid {
            x0: Axis {
                lo: -1.0,
                hi: 1.0,
                n: 100,
            },
            v0: Axis {
                lo: -1.0,
                hi: 1.0,
                n: 100,
            },
        },
        settings: IntegrationSettings {
            steps_per_period: 128,
            periods: 400,
            transient: 300,
            poincare_points: 96,
            series_samples_per_period: 0,
            series_periods: 0,
            lyapunov: false,
            precision,
            ..IntegrationSettings::default()
        },
        matching: Matching::default_for(precision),
        batch: 1 << 14,
    }
}

/// The fraction of grid points whose attractors correspond (attractors of the two maps paired
/// by the continuation's Hausdorff matching within 1e-2).
fn agreement(a: &BasinMap, b: &BasinMap) -> f64 {
    let pair = match_attractors(&a.attractors, &b.attractors, 2, 1e-2);
    let same = a
        .labels
        .iter()
        .zip(&b.labels)
        .filter(|(&la, &lb)| match (la, lb) {
            (0, 0) => true,
            (0, _) | (_, 0) => false,
            (la, lb) => pair[lb as usize - 1] == Some(la as usize - 1),
        })
        .count();
    same as f64 / a.labels.len() as f64
}

fn run(backend: &dyn Backend, precision: Precision) -> BasinMap {
    let t = std::time::Instant::now();
    let m = basin_map(&spec(precision), backend, &|_, _| {}).unwrap();
    eprintln!(
        "{} ({precision}): {} attractors, {:?} in {:.2} s (solve {:.2} s, matching {:.3} s)",
        backend.name(),
        m.attractors.len(),
        m.attractors
            .iter()
            .map(|a| (a.period, a.count))
            .collect::<Vec<_>>(),
        t.elapsed().as_secs_f64(),
        m.solve_seconds,
        m.match_seconds
    );
    m
}

#[test]
fn cpu_and_gpu_f32_give_the_same_basin_labels() {
    let cpu = run(&CpuBackend::new(), Precision::F32);
    let gpu = run(&gpu(GpuOptions::default()), Precision::F32);
    let mut periods: Vec<u32> = cpu.attractors.iter().filter_map(|a| a.period).collect();
    periods.sort();
    assert_eq!(periods, vec![6, 8]);
    let agree = agreement(&cpu, &gpu);
    eprintln!("f32 CPU vs GPU: {:.4} of 10^4 labels agree", agree);
    assert!(agree >= 0.99, "{agree}");
}

#[test]
fn cpu_and_gpu_f64_give_the_same_basin_labels() {
    let cpu = run(&CpuBackend::new(), Precision::F64);
    let gpu = run(&gpu_f64(GpuOptions::default()), Precision::F64);
    let agree = agreement(&cpu, &gpu);
    eprintln!("f64 CPU vs GPU: {:.4} of 10^4 labels agree", agree);
    assert!(agree >= 0.99, "{agree}");
}
