//! CPU ensemble throughput on the workload: S = 128, a 10-harmonic stiffness series,
//! 16384 trajectories with loads spread over [0.02, 0.10], 200 mesh periods; f64 and f32, with
//! and without the Lyapunov tangent, blocked (per instruction set) and scalar.
//! Criterion reports elements/s = trajectory-steps/s.
//!
//! `cargo bench --bench cpu_ensemble -- --measurement-time 5` (filter with a name substring).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use gearwear::backend::cpu::{CpuBackend, SimdLevel};
use gearwear::backend::Backend;
use gearwear::dynamics::{
    EnsembleProblem, IntegrationSettings, Precision, StiffnessNodes, TrajectoryParams,
};
use gearwear::fourier::FourierSeries;

const S: u32 = 128;
const TRAJECTORIES: usize = 16384;
const PERIODS: u32 = 200;

/// A high-contact-ratio-like stiffness: three pairs in contact over 30 % of the mesh period,
/// two over the rest, a 30 % jump between them, mean 1; its first 10 Fourier harmonics
/// (a rectangular wave of duty 0.3 and amplitude 0.3: `cos_i = A sin(2 pi i d) / (pi i)`,
/// `sin_i = A (1 - cos(2 pi i d)) / (pi i)`).
fn hcr_series() -> FourierSeries {
    let (amp, duty) = (0.3_f64, 0.3_f64);
    let h = 10;
    let arg = |i: usize| std::f64::consts::TAU * i as f64 * duty;
    let den = |i: usize| std::f64::consts::PI * i as f64;
    FourierSeries {
        harmonics: h,
        a0: 1.0,
        cos: (1..=h).map(|i| amp * arg(i).sin() / den(i)).collect(),
        sin: (1..=h)
            .map(|i| amp * (1.0 - arg(i).cos()) / den(i))
            .collect(),
        rms_error: 0.0,
        max_error: 0.0,
        mean_n_per_m: None,
    }
}

fn problem(precision: Precision, lyapunov: bool) -> EnsembleProblem {
    let series = hcr_series();
    let nodes = StiffnessNodes::from_fn(S, |y| series.eval(y)).expect("positive stiffness");
    let trajectories = (0..TRAJECTORIES)
        .map(|i| TrajectoryParams {
            load: 0.02 + 0.08 * i as f64 / (TRAJECTORIES - 1) as f64,
            ..TrajectoryParams::study_light_load()
        })
        .collect();
    EnsembleProblem {
        settings: IntegrationSettings {
            steps_per_period: S,
            periods: PERIODS,
            transient: 100,
            poincare_points: 100,
            series_samples_per_period: 0,
            series_periods: 0,
            lyapunov,
            precision,
            divergence_bound: 1e6,
        },
        psi_rad: 0.0,
        stiffness: vec![nodes],
        trajectories,
    }
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("cpu_ensemble");
    g.sample_size(10);
    g.throughput(Throughput::Elements(
        TRAJECTORIES as u64 * PERIODS as u64 * S as u64,
    ));
    let mut backends = vec![];
    for level in [SimdLevel::Avx512, SimdLevel::Avx2, SimdLevel::Generic] {
        if level.is_supported() {
            backends.push((
                format!("blocked-{}", level.name()),
                CpuBackend::new().with_simd(level),
            ));
        }
    }
    backends.push(("scalar".to_string(), CpuBackend::scalar()));
    for precision in [Precision::F64, Precision::F32] {
        for lyapunov in [false, true] {
            let p = problem(precision, lyapunov);
            for (name, be) in &backends {
                let id = BenchmarkId::new(
                    format!("{name}/{precision}"),
                    if lyapunov { "lyapunov" } else { "plain" },
                );
                g.bench_function(id, |b| {
                    b.iter(|| be.solve(&p, &|_| {}).expect("valid problem"))
                });
            }
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
