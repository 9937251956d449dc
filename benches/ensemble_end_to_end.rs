//! End-to-end ensemble throughput on the CPU path: `ensemble::runner::run` with batching,
//! classification of every trajectory (rayon), batch files, manifest and the final outputs —
//! what `gearwear ensemble --backend cpu` does, minus process start and the wear table.
//!
//! Workloads (see `e2e`): the CPU issue's benchmark model (S = 128, a 10-harmonic stiffness,
//! loads over [0.02, 0.10]) with 1024 trajectories and 200 periods (100 transient), f64; and
//! 2048 trajectories at the `gearwear ensemble` defaults (1000 periods), end to end beside the
//! kernel alone (issue 10: end to end at least 80 % of the kernel with Lyapunov on; the
//! `end_to_end_ratio` bench measures that ratio with the two interleaved, which this machine's
//! drift between criterion groups does not allow).
//! Throughput = trajectories x periods x 128 trajectory-steps / time per iteration.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gearwear::dynamics::DynamicsConfig;

mod e2e;

fn bench(c: &mut Criterion) {
    let short = DynamicsConfig {
        periods: 200,
        transient: 100,
        steps_per_period: 128,
        ..DynamicsConfig::default()
    };
    compare(c, "1024x200xS128", short, 1024, false);
    // The `gearwear ensemble` defaults (1000 periods, 500 transient, 256 Poincaré points, a
    // 16 x 256 series, Lyapunov on): end to end beside the kernel alone on the same problem.
    compare(
        c,
        "2048x1000xS128_defaults",
        DynamicsConfig::default(),
        2048,
        true,
    );
}

/// `run` end to end on `n` trajectories with `d`; with `kernel`, also the backend's solve of
/// the same batch alone (its problem as the runner builds it).
fn compare(c: &mut Criterion, label: &str, d: DynamicsConfig, n: u64, kernel: bool) {
    let w = e2e::Workload::new(d, n);
    let mut g = c.benchmark_group("ensemble_end_to_end");
    g.sample_size(10);
    g.throughput(Throughput::Elements(w.steps()));
    if kernel {
        g.bench_function(format!("cpu_f64_{label}_kernel_only"), |b| {
            b.iter(|| w.kernel())
        });
    }
    g.bench_function(format!("cpu_f64_{label}_with_classification"), |b| {
        b.iter(|| w.end_to_end())
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
