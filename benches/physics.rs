//! Criterion benches of the physics core: the unworn stiffness curve (called by every
//! `simulate`), one worn curve, the calibrated wear run to 1e7 cycles, and the severity table.

use criterion::{criterion_group, criterion_main, Criterion};
use gearwear::config::Config;
use gearwear::gear::GearPair;
use gearwear::stiffness::{mesh_curve, unworn};
use gearwear::wear::{severity, worn, WearRun, WearStiffnessTable};
use std::hint::black_box;

fn stiffness(c: &mut Criterion) {
    let config = Config::default();
    c.bench_function(
        "stiffness: unworn curve, 512 samples (stiffness::unworn)",
        |b| b.iter(|| black_box(unworn(black_box(&config)).unwrap())),
    );
    let pair = GearPair::new(&config).unwrap();
    let mut run = WearRun::new(&config).unwrap();
    let s = severity(config.wear.wear_coefficient_m2_per_n, 1e7);
    run.advance_to(s, s / 10.0);
    let w = run.tooth_wear();
    c.bench_function("stiffness: worn curve at 1e7 cycles, 512 samples", |b| {
        b.iter(|| black_box(mesh_curve(&pair, 512, 4, Some([&w[0], &w[1]]))))
    });
}

fn wear(c: &mut Criterion) {
    let config = Config::default();
    let mut g = c.benchmark_group("wear");
    g.sample_size(10);
    g.bench_function(
        "calibrated wear run to 1e7 cycles, 50 updates (wear::worn)",
        |b| b.iter(|| black_box(worn(&config, 1e7).unwrap())),
    );
    let s = severity(config.wear.wear_coefficient_m2_per_n, 1e7);
    g.bench_function("severity table, 64 levels up to 1e7 cycles", |b| {
        b.iter(|| black_box(WearStiffnessTable::build(&config, s, 64).unwrap()))
    });
    g.finish();
}

criterion_group!(benches, stiffness, wear);
criterion_main!(benches);
