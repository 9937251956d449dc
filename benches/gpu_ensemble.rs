//! GPU ensemble throughput on the workload (`benches/common`, the same problem as the
//! CPU bench): S = 128, the study pair's 10-harmonic stiffness series,
//! 16384 trajectories with loads spread over [0.02, 0.10], 200 mesh periods (100 transient,
//! 100 Poincaré points, no series); f32 and f64, with and without the Lyapunov tangent.
//! Criterion reports elements/s = trajectory-steps/s. The adapter is printed first.
//!
//! `cargo bench --bench gpu_ensemble` runs the default configuration of the adapter.
//! Environment:
//! - `GEARWEAR_BENCH_TRAJECTORIES=N` — ensemble size (a real GPU needs 1e6 or more to fill);
//! - `GEARWEAR_BENCH_SWEEP=1` — also workgroup sizes 32..256 x lanes 1, 2, 4 (f32 and f64,
//!   Lyapunov off), and periods per dispatch 1, 10, 200, to tune a new adapter;
//! - `GEARWEAR_BENCH_CPU=1` — the CPU backend on the same problems (the `--backend auto` rule);
//! - `GEARWEAR_ADAPTER=NAME` — adapter substring (else the best adapter); `WGPU_BACKEND` as usual.

use criterion::{criterion_group, criterion_main, BenchmarkId, Criterion, Throughput};
use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::{GpuBackend, GpuOptions};
use gearwear::backend::Backend;
use gearwear::dynamics::{EnsembleProblem, Precision};

mod common;
use common::{PERIODS, S};

fn trajectories() -> usize {
    std::env::var("GEARWEAR_BENCH_TRAJECTORIES")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(16384)
}

fn flag(name: &str) -> bool {
    std::env::var(name).is_ok_and(|v| v != "0")
}

fn problem(precision: Precision, lyapunov: bool) -> EnsembleProblem {
    common::workload(trajectories(), precision, lyapunov)
}

fn open(options: GpuOptions) -> GpuBackend {
    let options = GpuOptions {
        adapter: std::env::var("GEARWEAR_ADAPTER").ok(),
        ..options
    };
    match GpuBackend::new(options, false) {
        Ok(b) => b,
        Err(e) => panic!("gpu_ensemble bench: {e}"),
    }
}

fn bench(c: &mut Criterion) {
    let default = open(GpuOptions::default());
    eprintln!(
        "gpu_ensemble: adapter {} (lanes {}, workgroup {}), {} trajectories x {PERIODS} periods x S = {S}",
        default.adapter().label(),
        default.lanes(),
        default.options().workgroup_size,
        trajectories()
    );
    let mut g = c.benchmark_group("gpu_ensemble");
    g.sample_size(10);
    g.throughput(Throughput::Elements(
        trajectories() as u64 * PERIODS as u64 * S as u64,
    ));
    let mut precisions = vec![Precision::F32];
    if default.supports_f64() {
        precisions.push(Precision::F64);
    }
    for &precision in &precisions {
        for lyapunov in [false, true] {
            let p = problem(precision, lyapunov);
            let tag = format!("{precision}-{}", if lyapunov { "lyap" } else { "nolyap" });
            g.bench_with_input(BenchmarkId::new("default", &tag), &p, |b, p| {
                b.iter(|| default.solve(p, &|_| {}).expect("solve"))
            });
            if flag("GEARWEAR_BENCH_CPU") {
                let cpu = CpuBackend::new();
                g.bench_with_input(BenchmarkId::new("cpu", &tag), &p, |b, p| {
                    b.iter(|| cpu.solve(p, &|_| {}).expect("solve"))
                });
            }
        }
    }
    // The pair-wise contact model on the same workload.
    for &precision in &precisions {
        let p = common::pairwise_workload(trajectories(), precision, false);
        let tag = format!("{precision}-nolyap");
        g.bench_with_input(BenchmarkId::new("pairwise", &tag), &p, |b, p| {
            b.iter(|| default.solve(p, &|_| {}).expect("solve"))
        });
        let p = common::friction_workload(trajectories(), precision, false);
        g.bench_with_input(BenchmarkId::new("friction", &tag), &p, |b, p| {
            b.iter(|| default.solve(p, &|_| {}).expect("solve"))
        });
        let p = common::mdof_workload(trajectories(), precision, false);
        g.bench_with_input(BenchmarkId::new("mdof", &tag), &p, |b, p| {
            b.iter(|| default.solve(p, &|_| {}).expect("solve"))
        });
    }
    if flag("GEARWEAR_BENCH_SWEEP") {
        for &precision in &precisions {
            let p = problem(precision, false);
            for lanes in [1, 2, 4] {
                for wg in [32, 64, 128, 256] {
                    let b = open(GpuOptions {
                        workgroup_size: wg,
                        lanes: Some(lanes),
                        ..GpuOptions::default()
                    });
                    let id = format!("{precision}-nolyap/wg{wg}-lanes{lanes}");
                    g.bench_with_input(BenchmarkId::new("shape", id), &p, |bch, p| {
                        bch.iter(|| b.solve(p, &|_| {}).expect("solve"))
                    });
                }
            }
            for ppd in [1, 10, PERIODS] {
                let b = open(GpuOptions {
                    periods_per_dispatch: Some(ppd),
                    ..GpuOptions::default()
                });
                let id = format!("{precision}-nolyap/ppd{ppd}");
                g.bench_with_input(BenchmarkId::new("dispatch", id), &p, |bch, p| {
                    bch.iter(|| b.solve(p, &|_| {}).expect("solve"))
                });
            }
        }
    }
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
