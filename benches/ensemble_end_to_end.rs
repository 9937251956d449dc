//! End-to-end ensemble throughput on the CPU path: `ensemble::runner::run` with batching,
//! classification of every trajectory (rayon), batch files, manifest and the final outputs —
//! what `gearwear ensemble --backend cpu` does, minus process start and the wear table.
//!
//! Workloads: the CPU issue's benchmark model (S = 128, a 10-harmonic stiffness, loads over
//! [0.02, 0.10]) with 1024 trajectories and 200 periods (100 transient), f64; and 2048
//! trajectories at the `gearwear ensemble` defaults (1000 periods), end to end beside the
//! kernel alone (issue 10: end to end at least 80 % of the kernel with Lyapunov on).
//! Throughput = trajectories x periods x 128 trajectory-steps / time per iteration.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gearwear::backend::cpu::CpuBackend;
use gearwear::dynamics::{DynamicsConfig, Precision};
use gearwear::ensemble::checkpoint::DirMode;
use gearwear::ensemble::runner::{analysis_classifier, run, RunOptions, Runner};
use gearwear::ensemble::shard::Shard;
use gearwear::ensemble::spec::{EnsembleSpec, StiffnessSource};
use gearwear::ensemble::sweep::Sweep;
use gearwear::ensemble::wear_states::FixedStiffness;
use gearwear::fourier::FourierSeries;

fn series() -> FourierSeries {
    // A 2/3-pair alternation (three pairs over 23 % of the period) truncated to 10 harmonics.
    let frac: f64 = 0.233;
    let (lo, hi) = (1.0 - 0.3 * frac, 1.0 + 0.3 * (1.0 - frac));
    let (mut cos, mut sin) = (Vec::new(), Vec::new());
    for n in 1..=10 {
        let nf = n as f64;
        let a = (hi - lo) / (std::f64::consts::PI * nf);
        let w = std::f64::consts::TAU * nf;
        cos.push(a * (w * frac).sin());
        sin.push(a * (1.0 - (w * frac).cos()));
    }
    FourierSeries {
        harmonics: 10,
        a0: 1.0,
        cos,
        sin,
        rms_error: 0.0,
        max_error: 0.0,
        mean_n_per_m: None,
    }
}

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
    let p = d.params();
    let spec = EnsembleSpec {
        load_per_torque_nm: 0.0,
        fixed: [
            p.load, 0.0, 0.0, p.omega, p.damping, p.backlash, p.fh, p.x0, p.v0, 0.0, 0.0,
        ],
        psi_rad: 0.0,
        sweeps: vec![Sweep::parse(&format!("load=0.02:0.10:{n}")).unwrap()],
        samples: vec![],
        replicates: 1,
        seed: 0,
        settings: d.settings(Precision::F64),
        stiffness: StiffnessSource::File { series: series() },
    };
    let backend = CpuBackend::new();
    let model = FixedStiffness { series: series() };
    let runner = Runner {
        spec: &spec,
        config: "{}".into(),
        backend: &backend,
        backend_family: "cpu".into(),
        model: &model,
        classify: &analysis_classifier,
    };
    let mut g = c.benchmark_group("ensemble_end_to_end");
    g.sample_size(10);
    g.throughput(Throughput::Elements(
        spec.total() * spec.steps_per_trajectory(),
    ));
    if kernel {
        let problem = gearwear::dynamics::EnsembleProblem {
            model: gearwear::dynamics::ModelKind::Study,
            settings: spec.settings.clone(),
            psi_rad: 0.0,
            tables: vec![gearwear::dynamics::StiffnessNodes::from_fn(
                spec.settings.steps_per_period,
                |y| series().eval(y),
            )
            .unwrap()
            .into()],
            trajectories: (0..n)
                .map(|i| gearwear::dynamics::TrajectoryParams {
                    load: 0.02 + 0.08 * i as f64 / (n - 1) as f64,
                    ..p
                })
                .collect(),
            initial_states: None,
        };
        g.bench_function(format!("cpu_f64_{label}_kernel_only"), |b| {
            b.iter(|| {
                use gearwear::backend::Backend;
                backend.solve(&problem, &|_| {}).unwrap()
            })
        });
    }
    g.bench_function(format!("cpu_f64_{label}_with_classification"), |b| {
        b.iter(|| {
            let dir = tempfile::tempdir().unwrap();
            let o = RunOptions {
                out: dir.path().join("o"),
                mode: DirMode::Fresh,
                batch_size: None,
                shard: Shard::WHOLE,
                progress: false,
                max_batches: None,
            };
            run(&runner, &o).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
