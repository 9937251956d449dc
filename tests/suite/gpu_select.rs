//! `--backend cpu|gpu|auto` and `--adapter` on this machine (lavapipe only: `auto` must take
//! the CPU path, which the benchmarks measured faster than the software adapter).

use gearwear::backend::gpu::list_adapters;
use gearwear::backend::select::{select_backend, BackendKind};
use gearwear::dynamics::TrajectoryParams;
use gearwear::dynamics::{EnsembleProblem, IntegrationSettings, Precision, StiffnessNodes};
use gearwear::Error;

fn adapters_or_fail() {
    assert!(
        !list_adapters().is_empty(),
        "GPU tests need a wgpu adapter: {}",
        gearwear::backend::gpu::NO_ADAPTER_HELP
    );
}

fn small_problem(precision: Precision) -> EnsembleProblem {
    let settings = IntegrationSettings {
        periods: 40,
        transient: 20,
        poincare_points: 8,
        series_periods: 8,
        precision,
        ..IntegrationSettings::default()
    };
    EnsembleProblem::single(
        settings,
        0.0,
        StiffnessNodes::from_fn(128, |y| 1.0 + 0.1 * (std::f64::consts::TAU * y).cos()).unwrap(),
        TrajectoryParams::study_heavy_load(),
    )
}

#[test]
fn gpu_takes_the_adapter_and_solves_like_the_cpu() {
    adapters_or_fail();
    for precision in [Precision::F32, Precision::F64] {
        let (gpu, warning) = select_backend(BackendKind::Gpu, None, precision).unwrap();
        assert!(warning.is_none());
        assert!(gpu.name().starts_with("gpu: "), "{}", gpu.name());
        let (cpu, _) = select_backend(BackendKind::Cpu, None, precision).unwrap();
        let p = small_problem(precision);
        let g = gpu.solve(&p, &|_| {}).unwrap();
        let c = cpu.solve(&p, &|_| {}).unwrap();
        for (a, b) in g.poincare.iter().zip(&c.poincare) {
            assert!((a - b).abs() < 1e-9, "{precision}: {a} vs {b}");
        }
    }
}

#[test]
fn auto_follows_the_documented_rule() {
    adapters_or_fail();
    let hardware = list_adapters().iter().any(|a| a.hardware);
    let (b, warning) = select_backend(BackendKind::Auto, None, Precision::F32).unwrap();
    assert!(warning.is_none(), "{warning:?}");
    if hardware {
        assert!(b.name().starts_with("gpu: "), "{}", b.name());
    } else {
        assert!(b.name().starts_with("cpu"), "{}", b.name());
    }
    // An explicit adapter is honoured by auto, software or not.
    let name = list_adapters()[0].name.clone();
    let (b, _) = select_backend(BackendKind::Auto, Some(&name), Precision::F32).unwrap();
    assert!(b.name().contains(&name), "{}", b.name());
}

#[test]
fn an_unknown_adapter_is_an_error_for_gpu_and_a_warning_for_auto() {
    adapters_or_fail();
    match select_backend(
        BackendKind::Gpu,
        Some("no-such-adapter-xyz"),
        Precision::F32,
    ) {
        Err(Error::InvalidInput { field, allowed, .. }) => {
            assert_eq!(field, "--adapter");
            assert!(allowed.contains(&list_adapters()[0].name), "{allowed}");
        }
        Err(e) => panic!("expected an --adapter error, got {e}"),
        Ok((b, _)) => panic!("expected an --adapter error, got {}", b.name()),
    }
    let (b, warning) = select_backend(
        BackendKind::Auto,
        Some("no-such-adapter-xyz"),
        Precision::F32,
    )
    .unwrap();
    assert!(b.name().starts_with("cpu"));
    assert!(warning.unwrap().contains("no-such-adapter-xyz"));
}
