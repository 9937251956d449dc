//! The dynamic wear scenario loop on the GPU (lavapipe: `WGPU_BACKEND=vulkan`) against the
//! CPU: in f32 the whole loop gives the CPU's profiles bit for bit (the pair-wise model's f32
//! GPU series and final states equal the CPU's, and everything else is the same host code;
//! only the Lyapunov sums differ in the last digits); in f64 (lavapipe's
//! f64 multiply-add is not fused, the CPU's is) the same classes and the final profiles within
//! 1e-6 of the largest depth on a smooth case (measured 1.9e-15) (periodic-1 orbits, whose Poincaré points agree
//! to about 1e-10 between the two arithmetics, docs/models.md). Never skips: no adapter fails.

use crate::gpu_support;

use gearwear::backend::gpu::GpuOptions;
use gearwear::backend::{Backend, CpuBackend};
use gearwear::config::{Config, CALIBRATED_WEAR_COEFFICIENT_M2_PER_N};
use gearwear::dynamics::{IntegrationSettings, Precision, TrajectoryParams};
use gearwear::ensemble::sample::Sample;
use gearwear::wear::scenarios::{self, EnsembleState, ScenarioSpec};

fn spec(precision: Precision) -> ScenarioSpec {
    ScenarioSpec {
        scenarios: 16,
        seed: 11,
        samples: vec![
            Sample::parse(&format!(
                "wear_coefficient=lognormal:{}:0.5",
                CALIBRATED_WEAR_COEFFICIENT_M2_PER_N / 100.0
            ))
            .unwrap(),
            Sample::parse("omega=uniform:0.95:1.05").unwrap(),
        ],
        cycles: 1e7,
        blocks: 4,
        params: TrajectoryParams {
            load: 0.08,
            ..TrajectoryParams::study_light_load()
        },
        psi_rad: 0.0,
        settings: IntegrationSettings {
            steps_per_period: 64,
            periods: 200,
            transient: 150,
            precision,
            ..IntegrationSettings::default()
        },
        series_periods: 20,
        dynamic_factor_threshold: 2.0,
    }
}

fn run(backend: &dyn Backend, precision: Precision) -> EnsembleState {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    let dir = tempfile::tempdir().unwrap();
    scenarios::run(&c, &spec(precision), backend, dir.path(), None)
        .unwrap()
        .unwrap();
    let st = scenarios::load_state(dir.path()).unwrap().unwrap();
    assert_eq!(
        st.records.len(),
        st.spec.blocks + 1,
        "every block's records"
    );
    st
}

#[test]
fn f32_gpu_loop_equals_the_cpu_bit_for_bit() {
    let gpu = gpu_support::gpu(GpuOptions::default());
    let a = run(&CpuBackend::new(), Precision::F32);
    let b = run(&gpu, Precision::F32);
    // The depths and start states: the same bits (the forces come from the series and the
    // final states, which the f32 GPU path gives bit for bit).
    assert_eq!(a.states, b.states);
    // Every figure but the Lyapunov exponent (its f32 sums are accumulated in another order
    // on the GPU): the same; the exponent within 1e-4 per period.
    for (ra, rb) in a.records.iter().zip(&b.records) {
        for (p, q) in ra.iter().zip(rb) {
            let mut q2 = q.clone();
            q2.lyapunov_per_period = p.lyapunov_per_period;
            assert_eq!(*p, q2);
            let (lp, lq) = (
                p.lyapunov_per_period.unwrap(),
                q.lyapunov_per_period.unwrap(),
            );
            assert!((lp - lq).abs() < 1e-4, "{lp} {lq}");
        }
    }
}

#[test]
fn f64_gpu_loop_agrees_with_the_cpu() {
    let gpu = gpu_support::gpu_f64(GpuOptions::default());
    let a = run(&CpuBackend::new(), Precision::F64);
    let b = run(&gpu, Precision::F64);
    let mut worst: f64 = 0.0;
    for (i, (x, y)) in a.states.iter().zip(&b.states).enumerate() {
        let mx = x
            .driving_depth_m
            .iter()
            .chain(&x.driven_depth_m)
            .copied()
            .fold(0.0, f64::max);
        let d = x
            .driving_depth_m
            .iter()
            .zip(&y.driving_depth_m)
            .chain(x.driven_depth_m.iter().zip(&y.driven_depth_m))
            .map(|(p, q)| (p - q).abs())
            .fold(0.0, f64::max);
        worst = worst.max(d / mx);
        assert!(d <= 1e-6 * mx, "scenario {i}: {d:e} m of {mx:e} m");
    }
    for (ra, rb) in a.records.iter().zip(&b.records) {
        for (p, q) in ra.iter().zip(rb) {
            assert_eq!((&p.class, p.period), (&q.class, q.period));
            assert_eq!(p.class, "periodic");
        }
    }
    println!("f64 GPU vs CPU: worst relative profile difference {worst:e}");
}

/// The adaptive lockstep (`wear::scenarios::adaptive`) on the GPU in f32: every scenario's
/// steps, profiles and records equal the CPU's bit for bit (the controller reads only the
/// depths and the forces, which the f32 GPU path gives bit for bit; the Lyapunov exponent
/// within 1e-4 per period as above), so the rounds are the same too.
#[test]
fn f32_gpu_adaptive_lockstep_equals_the_cpu_bit_for_bit() {
    use gearwear::ensemble::shard::Shard;
    use gearwear::wear::dynamic::adaptive::AdaptiveSpec;
    use gearwear::wear::scenarios::adaptive::{self, AdaptiveScenarioSpec};
    let gpu = gpu_support::gpu(GpuOptions::default());
    let sp = AdaptiveScenarioSpec::of(
        &spec(Precision::F32),
        AdaptiveSpec::new(0.05, 0.02).unwrap(),
    )
    .unwrap();
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    let go = |b: &dyn Backend| {
        let dir = tempfile::tempdir().unwrap();
        adaptive::run_shard(&c, &sp, Shard::WHOLE, b, dir.path(), None)
            .unwrap()
            .unwrap();
        adaptive::read_state(dir.path()).unwrap().unwrap()
    };
    let a = go(&CpuBackend::new());
    let b = go(&gpu);
    assert_eq!(a.rounds_done, b.rounds_done);
    assert!(a.machines.iter().all(|m| m.stats.accepted >= 2));
    for (i, (x, y)) in a.machines.iter().zip(&b.machines).enumerate() {
        assert_eq!(x.state, y.state, "scenario {i}");
        assert_eq!(x.stats.accepted, y.stats.accepted, "scenario {i}");
    }
    for (ra, rb) in a.records.iter().zip(&b.records) {
        assert_eq!(ra.len(), rb.len());
        for (p, q) in ra.iter().zip(rb) {
            let mut q2 = q.clone();
            q2.lyapunov_per_period = p.lyapunov_per_period;
            assert_eq!(*p, q2);
            let (lp, lq) = (
                p.lyapunov_per_period.unwrap(),
                q.lyapunov_per_period.unwrap(),
            );
            assert!((lp - lq).abs() < 1e-4, "{lp} {lq}");
        }
    }
}
