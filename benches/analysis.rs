//! Cost of `analysis::classify` per trajectory (what the ensemble runner pays for every one of
//! up to 1e6 trajectories), on three kinds of recorded trajectories of the gear model with the
//! `simulate`/`ensemble` default recording (500 Poincaré points, 16 x 256 series samples).

use criterion::{criterion_group, criterion_main, Criterion};
use gearwear::analysis::classify;
use gearwear::backend::{cpu::CpuBackend, Backend};
use gearwear::dynamics::{EnsembleProblem, IntegrationSettings, StiffnessNodes, TrajectoryParams};
use std::f64::consts::TAU;

fn problem(load: f64, fh: f64, omega: f64) -> EnsembleProblem {
    let settings = IntegrationSettings {
        periods: 1000,
        transient: 500,
        poincare_points: 500,
        series_periods: 256,
        ..IntegrationSettings::default()
    };
    let k = StiffnessNodes::from_fn(128, |y| 1.0 + 0.2 * (TAU * y).cos()).unwrap();
    let p = TrajectoryParams {
        load,
        fh,
        omega,
        ..TrajectoryParams::study_light_load()
    };
    EnsembleProblem::single(settings, 0.0, k, p)
}

fn bench(c: &mut Criterion) {
    let cases = [
        ("periodic-1", problem(0.08, 0.1, 0.5)),
        ("chaotic", problem(0.05, 0.2, 1.0)),
        ("band-chaotic", problem(0.02, 0.5, 1.1)),
    ];
    let mut g = c.benchmark_group("classify");
    for (name, prob) in &cases {
        let sol = CpuBackend::new().solve(prob, &|_| {}).unwrap();
        let label = classify(&sol, 0, prob).label();
        g.bench_function(format!("{name} ({label})"), |b| {
            b.iter(|| classify(std::hint::black_box(&sol), 0, prob))
        });
    }
    g.finish();
}

/// Host work per trajectory of an ensemble batch at the `gearwear ensemble` defaults (1000
/// periods, 500 transient, 256 Poincaré points, a 16 x 256 series, Lyapunov on, f64): the
/// runner's classification of 512 solved trajectories of the study's unworn pair (loads over
/// [0.02, 0.10]: periodic, quasi-periodic and chaotic ones), on all cores. Throughput is in
/// trajectories per second; host work per trajectory = cores / throughput.
fn host_work(c: &mut Criterion) {
    use gearwear::dynamics::DynamicsConfig;
    use gearwear::ensemble::runner::{analysis_classifier, classify_batch};
    let settings = DynamicsConfig::default().settings(gearwear::dynamics::Precision::F64);
    let series = gearwear::stiffness::unworn(&gearwear::config::Config::default())
        .unwrap()
        .fourier(10);
    let k = StiffnessNodes::from_fn(settings.steps_per_period, |y| series.eval(y)).unwrap();
    let n = 512;
    let mut prob = EnsembleProblem::single(settings, 0.0, k, TrajectoryParams::study_light_load());
    prob.trajectories = (0..n)
        .map(|i| TrajectoryParams {
            load: 0.02 + 0.08 * i as f64 / (n - 1) as f64,
            ..TrajectoryParams::study_light_load()
        })
        .collect();
    let sol = CpuBackend::new().solve(&prob, &|_| {}).unwrap();
    let mut g = c.benchmark_group("host_work");
    g.sample_size(10);
    g.throughput(criterion::Throughput::Elements(n as u64));
    g.bench_function("classify_batch_512_ensemble_defaults", |b| {
        b.iter(|| classify_batch(std::hint::black_box(&sol), &prob, &analysis_classifier))
    });
    g.finish();
}

criterion_group!(benches, bench, host_work);
criterion_main!(benches);
