//! The model interface (issue 19): a model is one file, one WGSL part and one registry line.
//! `dynamics::model::linear` (the study's mesh oscillator without backlash) was added that way;
//! these tests run it through the generic machinery on the CPU and the GPU, and check it
//! against two independent references:
//!
//! * **The study's model with `b = 0`**: the dead zone `f(x) = x - clamp(x, -0, 0)` is `x`
//!   exactly, so the study's right-hand side performs the linear model's operations and the two
//!   agree **bit for bit** (Poincaré points, series, statistics, Lyapunov sums) on the CPU in
//!   f64 and f32 and on the GPU in f32 (lavapipe), with the time-varying stiffness.
//! * **The forced linear oscillator** (Den Hartog, *Mechanical Vibrations*, §2.3): with a
//!   constant `kbar = 1` the steady state is `x = F_m + A cos(w tau + psi - phi)`,
//!   `A = f_h w^2 / sqrt((1 - w^2)^2 + (2 xi w)^2)`, `tan phi = 2 xi w / (1 - w^2)`; every
//!   Poincaré point equals `x(0)` of it. RK4's discrete steady state differs from it by
//!   `O((|lambda| h)^4)`, `(|lambda| h)^4 / 120 = 4.8e-8` at the longest step (`w = 0.5`,
//!   `S = 256`); measured 5.6e-8 of `A` on the CPU and the GPU in f64; the tolerance is 2e-7.
//! * **Floquet**: with constant `kbar` the multipliers are `exp(lambda T)`, `lambda = -xi ±
//!   i sqrt(1 - xi^2)`, modulus `exp(-xi T)` (`T = 2 pi / w`), to 1e-6 relative: RK4's local
//!   error `(|lambda| h)^5 / 120` per step over the `S = 256` steps of the longest period
//!   (`w = 0.5`, `|lambda| h = 0.049`) bounds it by 6e-7 (measured 1.3e-7).
//!
//! The registry's lists follow the new line: `ModelKind::ALL`, the names in errors and in every
//! command's `--help` (the CLI tests), the model's inputs.

use crate::gpu_support;

use gearwear::analysis::floquet::floquet_multipliers;
use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::GpuOptions;
use gearwear::backend::{Backend, EnsembleSolution};
use gearwear::dynamics::model::{LinearModel, Model, ModelVisitor, StiffnessInput};
use gearwear::dynamics::{
    EnsembleProblem, ModelKind, PhaseTable, Precision, StiffnessNodes, TrajectoryParams,
};
use gpu_support::*;
use std::f64::consts::{PI, TAU};

#[test]
fn the_registry_lists_every_model_once() {
    let names: Vec<&str> = ModelKind::ALL.iter().map(|m| m.name()).collect();
    assert_eq!(
        names,
        ["study", "pairwise", "friction", "mdof", "planar", "linear"]
    );
    for &m in ModelKind::ALL {
        assert_eq!(m.name().parse::<ModelKind>().unwrap(), m);
        assert_eq!(m.to_string(), m.name());
        assert!(!m.summary().is_empty(), "{m}");
        assert_eq!(m.dim(), m.state_names().len(), "{m}");
    }
    let err = "bogus".parse::<ModelKind>().unwrap_err().to_string();
    assert!(
        err.contains("study, pairwise, friction, mdof, planar or linear"),
        "the refusal lists every model: {err}"
    );
    // What the new model takes, declared in its file.
    assert_eq!(ModelKind::Linear.inputs().stiffness, StiffnessInput::Mesh);
    assert!(!ModelKind::Linear.inputs().lumped);
    assert!(ModelKind::Linear.sweepable().is_empty());
    assert!(ModelKind::Linear
        .accept_fourier_file("--stiffness", "--model")
        .is_ok());
    let refusal = ModelKind::Pairwise
        .accept_fourier_file("--stiffness", "--model")
        .unwrap_err()
        .to_string();
    assert!(
        refusal.contains("--stiffness") && refusal.contains("use --model study or linear"),
        "{refusal}"
    );
}

/// The visitor reaches the static type of every registered model.
#[test]
fn the_dispatch_point_reaches_every_model_type() {
    struct Name;
    impl ModelVisitor for Name {
        type Output = (&'static str, usize);
        fn visit<M: Model>(self) -> Self::Output {
            (M::NAME, M::CONST_NAMES.len())
        }
    }
    for &m in ModelKind::ALL {
        assert_eq!(m.visit(Name).0, m.name());
    }
    assert_eq!(ModelKind::Linear.visit(Name), ("linear", 3));
}

/// `n` trajectories over loads in [0.02, 0.10] and `w_h` in [0.6, 1.4] of `model`, on the
/// stand-in time-varying stiffness, with backlash `b`, from `x(0) = 0.1`: at `x = 0` exactly the
/// study's tangent takes the dead zone's kink as out of contact (slope 0) where the linear
/// model's slope is `kbar`, so a start on the kink would part their Lyapunov sums (not their
/// states); off it the two perform the same operations.
fn sweep(model: ModelKind, precision: Precision, b: f64, n: usize) -> EnsembleProblem {
    let s = settings(precision, 120, 80, 40);
    let mut p = load_sweep(n, s, vec![stiffness(128, 0.0), stiffness(128, 0.05)]);
    p.model = model;
    for (i, t) in p.trajectories.iter_mut().enumerate() {
        t.backlash = b;
        t.x0 = 0.1;
        t.omega = 0.6 + 0.8 * i as f64 / (n - 1) as f64;
    }
    p
}

/// The states, series and statistics bit for bit; the Lyapunov sums too when both come from
/// one backend (`lyapunov_bits`), else the exponents per period within 1e-6 (as
/// `tests/suite/gpu_agreement.rs`: the GPU's f32 `log` is not the CPU's `ln` to the last bit).
fn assert_same(a: &EnsembleSolution, b: &EnsembleSolution, lyapunov_bits: bool, what: &str) {
    assert_eq!(a.status, b.status, "{what}");
    assert_eq!(a.poincare, b.poincare, "{what}: Poincaré points");
    assert_eq!(a.series, b.series, "{what}: series");
    assert_eq!(a.stats, b.stats, "{what}: statistics");
    assert_eq!(a.final_state, b.final_state, "{what}: final states");
    if lyapunov_bits {
        assert_eq!(a.lyapunov_log_sum, b.lyapunov_log_sum, "{what}: Lyapunov");
    } else {
        let periods = a.lyapunov_periods.max(1) as f64;
        for (x, y) in a.lyapunov_log_sum.iter().zip(&b.lyapunov_log_sum) {
            assert!(
                (x - y).abs() / periods < 1e-6,
                "{what}: Lyapunov {x} vs {y}"
            );
        }
    }
}

#[test]
fn linear_model_is_the_study_model_without_backlash_bit_for_bit_on_the_cpu() {
    for precision in [Precision::F64, Precision::F32] {
        let lin = sweep(ModelKind::Linear, precision, 0.0, 24);
        let study = sweep(ModelKind::Study, precision, 0.0, 24);
        for (name, backend) in [
            ("blocked", CpuBackend::new()),
            ("scalar", CpuBackend::scalar()),
        ] {
            let a = backend.solve(&lin, &|_| {}).unwrap();
            let b = backend.solve(&study, &|_| {}).unwrap();
            assert_same(&a, &b, true, &format!("{name} {precision}"));
        }
    }
}

#[test]
fn linear_model_is_the_study_model_without_backlash_bit_for_bit_on_the_gpu() {
    let g = gpu(GpuOptions::default());
    let lin = sweep(ModelKind::Linear, Precision::F32, 0.0, 64);
    let a = g.solve(&lin, &|_| {}).unwrap();
    let b = g
        .solve(&sweep(ModelKind::Study, Precision::F32, 0.0, 64), &|_| {})
        .unwrap();
    assert_same(&a, &b, true, "gpu f32: linear vs study b = 0");
    // and the CPU's f32 numbers (the WGSL part mirrors the Rust model operation for operation).
    let c = CpuBackend::new().solve(&lin, &|_| {}).unwrap();
    assert_same(&a, &c, false, "linear f32: gpu vs cpu");
}

/// The forced oscillator at constant `kbar = 1`, `n` frequencies in [0.5, 1.5], S = 256.
fn constant_stiffness(precision: Precision, n: usize) -> EnsembleProblem {
    let mut s = settings(precision, 260, 200, 8);
    s.steps_per_period = 256;
    s.series_samples_per_period = 16;
    let trajectories = (0..n)
        .map(|i| TrajectoryParams {
            load: 0.06,
            omega: 0.5 + i as f64 / (n - 1) as f64,
            ..TrajectoryParams::study_light_load()
        })
        .collect();
    EnsembleProblem {
        model: ModelKind::Linear,
        settings: s,
        psi_rad: 0.3,
        tables: vec![PhaseTable::from(
            StiffnessNodes::constant(256, 1.0).unwrap(),
        )],
        trajectories,
        initial_states: None,
    }
}

/// Largest error of the Poincaré points against the closed-form steady state, over `A`.
fn closed_form_error(p: &EnsembleProblem, sol: &EnsembleSolution) -> f64 {
    let mut worst = 0.0_f64;
    for (i, t) in p.trajectories.iter().enumerate() {
        let (w, xi) = (t.omega, t.damping);
        let a = t.fh * w * w / ((1.0 - w * w).powi(2) + (2.0 * xi * w).powi(2)).sqrt();
        let phi = (2.0 * xi * w).atan2(1.0 - w * w);
        let x = t.load + a * (p.psi_rad - phi).cos();
        let v = -a * w * (p.psi_rad - phi).sin();
        for k in 0..sol.poincare_points {
            let y = &sol.poincare[(i * sol.poincare_points + k) * sol.dim..][..2];
            worst = worst
                .max((y[0] - x).abs() / a)
                .max((y[1] - v).abs() / (a * w));
        }
    }
    worst
}

#[test]
fn linear_model_matches_the_forced_oscillator_on_cpu_and_gpu() {
    let p = constant_stiffness(Precision::F64, 11);
    let cpu = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    let e_cpu = closed_form_error(&p, &cpu);
    let gpu = gpu_f64(GpuOptions::default()).solve(&p, &|_| {}).unwrap();
    let e_gpu = closed_form_error(&p, &gpu);
    println!("closed-form error / A: cpu {e_cpu:.3e}, gpu f64 {e_gpu:.3e}");
    assert!(e_cpu < 2e-7, "cpu: {e_cpu:e}");
    assert!(e_gpu < 2e-7, "gpu f64: {e_gpu:e}");
}

#[test]
fn linear_model_floquet_multipliers_are_exp_lambda_t() {
    let p = constant_stiffness(Precision::F64, 3);
    let sol = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    for (i, t) in p.trajectories.iter().enumerate() {
        let start = &sol.poincare[(i * sol.poincare_points) * sol.dim..][..2];
        let f = floquet_multipliers(&p, i, start, 1).unwrap();
        let period = TAU / t.omega;
        let (xi, wd) = (t.damping, (1.0 - t.damping * t.damping).sqrt());
        let modulus = (-xi * period).exp();
        for m in &f.moduli {
            assert!(
                (m - modulus).abs() < 1e-6 * modulus,
                "w {}: {m} vs {modulus}",
                t.omega
            );
        }
        // The argument: wd T reduced to (-pi, pi].
        let arg = f.multipliers[0][1].atan2(f.multipliers[0][0]).abs();
        let expect = ((wd * period + PI).rem_euclid(TAU) - PI).abs();
        assert!(
            (arg - expect).abs() < 1e-6,
            "w {}: {arg} vs {expect}",
            t.omega
        );
    }
    assert_eq!(LinearModel::NAME, "linear");
}
