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

criterion_group!(benches, bench);
criterion_main!(benches);
