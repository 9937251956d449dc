//! Cost of the dynamic wear loop's parts for the study pair at the default configuration
//! (`M = 512`, the `[dynamics]` defaults: S = 128, 1000 periods per block, 500 transient, a
//! series over 240 periods): the fast worn stiffness against the exact one (`mesh_curve` with
//! the worn profiles, what the loop would pay without the fast path), and one whole dynamic
//! block (stiffness, tables, the pair-wise integration, the per-pair forces, the wear update).
//! The profile is the quasi-static wear after 2e6 cycles.

use criterion::{criterion_group, criterion_main, Criterion};
use gearwear::backend::{Backend, CpuBackend};
use gearwear::config::Config;
use gearwear::dynamics::{EnsembleProblem, IntegrationSettings, ModelKind, TrajectoryParams};
use gearwear::stiffness::mesh_curve;
use gearwear::wear::dynamic::{block_settings, LoopState, WearLoop};
use gearwear::wear::run_history;

fn bench(c: &mut Criterion) {
    let config = Config::default();
    let lp = WearLoop::new(&config).unwrap();
    let hist = run_history(&config, 2e6, 10, &[]).unwrap();
    let ws = &hist.snapshots.last().unwrap().state;
    let state = LoopState {
        cycles: 2e6,
        driving_depth_m: ws.driving_depth_m.clone(),
        driven_depth_m: ws.driven_depth_m.clone(),
        start: [0.0, 0.0],
        worn_through_at: None,
    };
    let worn = lp.worn(&state).unwrap();
    let w = &worn.wear;
    let mut g = c.benchmark_group("dynamic_wear");
    g.sample_size(20);
    g.bench_function("fast_stiffness", |b| {
        b.iter(|| lp.fast().eval([&w[0].depth_m, &w[1].depth_m]))
    });
    g.bench_function("exact_stiffness", |b| {
        b.iter(|| {
            mesh_curve(
                lp.pair(),
                config.stiffness.samples_per_period,
                config.stiffness.quadrature_panels,
                Some([&w[0], &w[1]]),
            )
        })
    });
    let settings = block_settings(
        &IntegrationSettings {
            steps_per_period: config.dynamics.steps_per_period,
            periods: config.dynamics.periods,
            transient: config.dynamics.transient,
            ..IntegrationSettings::default()
        },
        240,
    );
    let params = TrajectoryParams::study_light_load();
    let cpu = CpuBackend::new();
    g.bench_function("block_step", |b| {
        b.iter(|| {
            let mut st = state.clone();
            let worn = lp.worn(&st).unwrap();
            let table = lp.table(&worn, settings.steps_per_period).unwrap();
            let problem = EnsembleProblem::single_of(
                ModelKind::Pairwise,
                settings.clone(),
                0.0,
                table,
                params,
            );
            let sol = cpu.solve(&problem, &|_| {}).unwrap();
            let f = lp.forces(&problem, &sol, 0).unwrap();
            let shares = lp.dynamic_shares(&f, params.load);
            lp.apply(
                &mut st,
                &shares,
                config.wear.wear_coefficient_m2_per_n,
                2e5,
                1.0,
            );
            st
        })
    });
    g.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
