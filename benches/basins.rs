//! Basin maps (issue 10): the throughput of a whole map (integration and matching) on the
//! study's light-load case, whose period-8 and period-6 basins are intertwined, and the host
//! work per trajectory (the period test and the catalogue matching of `basins::match_batch`).
//! Criterion reports elements/s = trajectories/s.
//!
//! `cargo bench --bench basins`. Environment:
//! - `GEARWEAR_BENCH_BASIN_SIDE=N` — grid side of the map bench (default 64: 4096
//!   trajectories);
//! - `GEARWEAR_BENCH_GPU=1` — also the map on the GPU backend (the best adapter; lavapipe
//!   with `WGPU_BACKEND=vulkan`), f32.

use criterion::{criterion_group, criterion_main, Criterion, Throughput};
use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::Backend;
use gearwear::basins::catalogue::{Catalogue, Matching};
use gearwear::basins::{basin_map, match_batch, Axis, BasinGrid, BasinSpec};
use gearwear::dynamics::{
    EnsembleProblem, IntegrationSettings, ModelKind, Precision, TrajectoryParams,
};

fn side() -> usize {
    std::env::var("GEARWEAR_BENCH_BASIN_SIDE")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(64)
}

/// The `gearwear basins` defaults on the study pair, unworn, light load.
fn spec(n: usize, precision: Precision) -> BasinSpec {
    let config = gearwear::config::Config::default();
    let d = &config.dynamics;
    let table = gearwear::dynamics::curve::study_stiffness(&config, 0.0, d.stiffness, d.harmonics)
        .unwrap()
        .0
        .table(d.steps_per_period)
        .unwrap();
    BasinSpec {
        model: ModelKind::Study,
        table,
        psi_rad: d.psi_rad,
        base: TrajectoryParams::study_light_load(),
        grid: BasinGrid {
            x0: Axis {
                lo: -1.0,
                hi: 1.0,
                n,
            },
            v0: Axis {
                lo: -1.0,
                hi: 1.0,
                n,
            },
        },
        settings: IntegrationSettings {
            steps_per_period: d.steps_per_period,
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
        batch: gearwear::basins::DEFAULT_BATCH,
    }
}

fn bench(c: &mut Criterion) {
    let n = side();
    let mut g = c.benchmark_group("basins");
    g.sample_size(10);
    g.throughput(Throughput::Elements((n * n) as u64));
    for precision in [Precision::F64, Precision::F32] {
        let s = spec(n, precision);
        g.bench_function(format!("map-{n}x{n}-study-light-{precision}/cpu"), |b| {
            b.iter(|| basin_map(&s, &CpuBackend::new(), &|_, _| {}).unwrap())
        });
    }
    if std::env::var("GEARWEAR_BENCH_GPU").is_ok_and(|v| v != "0") {
        let gpu = gearwear::backend::gpu::GpuBackend::new(Default::default(), false)
            .expect("GEARWEAR_BENCH_GPU=1 needs a wgpu adapter");
        eprintln!("GPU adapter: {}", gpu.name());
        let s = spec(n, Precision::F32);
        g.bench_function(format!("map-{n}x{n}-study-light-f32/gpu"), |b| {
            b.iter(|| basin_map(&s, &gpu, &|_, _| {}).unwrap())
        });
    }
    // The host work alone: one solved batch matched into a fresh catalogue each iteration
    // (the first members' insertions included, as in a real map).
    let s = spec(n, Precision::F64);
    let problem = EnsembleProblem {
        model: s.model,
        settings: s.settings.clone(),
        psi_rad: s.psi_rad,
        tables: vec![s.table.clone()],
        trajectories: (0..n * n)
            .map(|k| {
                let (x0, v0) = s.grid.state(k);
                TrajectoryParams { x0, v0, ..s.base }
            })
            .collect(),
        initial_states: None,
    };
    let sol = CpuBackend::new().solve(&problem, &|_| {}).unwrap();
    g.sample_size(20);
    g.bench_function("match-per-trajectory-96-points-f64", |b| {
        b.iter(|| {
            let mut cat = Catalogue::new(2);
            match_batch(&sol, &problem, 0, &mut cat, &s.matching).unwrap()
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
