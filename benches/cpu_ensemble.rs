//! CPU ensemble throughput on the workload: S = 128, the study pair's 10-harmonic
//! stiffness series, 16384 trajectories with loads spread over [0.02, 0.10], 200 mesh periods;
//! f64 and f32, with and without the Lyapunov tangent, blocked (per instruction set) and
//! scalar. Criterion reports elements/s = trajectory-steps/s.
//!
//! The scalar reference runs the first 2048 of the trajectories (it is ~10x slower; the rate
//! per trajectory-step is what is compared). The generic (baseline x86_64) build of the
//! blocked path runs f32 only: without hardware FMA its f64 fused multiply-adds are library
//! calls, ~50x slower.
//!
//! The pair-wise contact model runs the same workload on the best blocked path
//! (`pairwise-blocked-*`, issue 8: at least half the study kernel's rate), and so does the
//! multi-degree-of-freedom model in its 6-DOF configuration (`mdof-blocked-*`, issue 11) and
//! the pair-wise model with sliding friction (`friction-blocked-*`, issue 23: at least half the
//! pair-wise model's rate).
//!
//! `cargo bench --bench cpu_ensemble -- --measurement-time 5` (filter with a name substring).

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use gearwear::backend::cpu::{CpuBackend, SimdLevel};
use gearwear::backend::Backend;
use gearwear::dynamics::{EnsembleProblem, Precision};

mod common;
use common::{PERIODS, S};

const TRAJECTORIES: usize = 16384;

fn problem(precision: Precision, lyapunov: bool) -> EnsembleProblem {
    common::workload(TRAJECTORIES, precision, lyapunov)
}

fn bench(c: &mut Criterion) {
    let mut g = c.benchmark_group("cpu_ensemble");
    g.sample_size(10);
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
            let full = problem(precision, lyapunov);
            let mut part = full.clone();
            part.trajectories.truncate(2048);
            for (name, be) in &backends {
                if name == "blocked-generic" && precision == Precision::F64 {
                    continue;
                }
                let p = if name == "scalar" { &part } else { &full };
                g.throughput(Throughput::Elements(
                    p.len() as u64 * PERIODS as u64 * S as u64,
                ));
                let id = BenchmarkId::new(
                    format!("{name}/{precision}"),
                    if lyapunov { "lyapunov" } else { "plain" },
                );
                g.bench_function(id, |b| {
                    b.iter(|| be.solve(p, &|_| {}).expect("valid problem"))
                });
            }
        }
    }
    // The pair-wise contact model on the same workload (the best blocked path).
    let best = CpuBackend::new();
    for (precision, lyapunov) in [
        (Precision::F64, false),
        (Precision::F64, true),
        (Precision::F32, false),
    ] {
        for (name, p) in [
            (
                "pairwise",
                common::pairwise_workload(TRAJECTORIES, precision, lyapunov),
            ),
            (
                "friction",
                common::friction_workload(TRAJECTORIES, precision, lyapunov),
            ),
            (
                "mdof",
                common::mdof_workload(TRAJECTORIES, precision, lyapunov),
            ),
        ] {
            g.throughput(Throughput::Elements(
                p.len() as u64 * PERIODS as u64 * S as u64,
            ));
            let id = BenchmarkId::new(
                format!("{name}-blocked-{}/{precision}", SimdLevel::detect().name()),
                if lyapunov { "lyapunov" } else { "plain" },
            );
            g.bench_function(id, |b| {
                b.iter(|| best.solve(&p, &|_| {}).expect("valid problem"))
            });
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
