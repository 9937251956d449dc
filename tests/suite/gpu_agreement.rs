//! GPU f64 against the CPU f64 reference on lavapipe (or any adapter): the same problem, the
//! same recording semantics, the same numbers (the f32 sweep and the class agreement are in
//! `gpu_study.rs`).
//!
//! Tolerances (issue 4): Poincaré points of periodic trajectories within 1e-4 in f32 and
//! within 1e-9 in f64. The f32 shader mirrors `rk4` operation for operation, so on lavapipe
//! the f32 results come out bit-identical; the test asserts the tolerance and prints
//! the measured figures. In f64 the CPU fuses its multiply-adds (`f64::mul_add`) while
//! lavapipe evaluates WGSL's f64 `fma` as a multiply and an add, so the two differ by about an
//! ulp per step. The f64 test first shows that this is the only difference: every trajectory
//! of the GPU run equals, bit for bit, the reference step run in one of the two arithmetics
//! (fused: the CPU backend; unfused: [`gpu_support::Unfused`]). On a stable periodic orbit
//! the ulp differences decay; but where a chaotic transient ends on one of several coexisting
//! attractors, rounding decides which one, and f64 itself cannot say which is right. Those
//! trajectories (the GPU and CPU orbits are different orbits, both periodic), and subharmonic
//! orbits entered at another phase, are counted and must stay rare (1 %); every other
//! periodic trajectory is held to 1e-9.

use crate::gpu_support;

use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::GpuOptions;
use gearwear::backend::{Backend, TrajectoryStatus};
use gearwear::dynamics::Precision;
use gpu_support::*;

/// The study's model: 256 loads over [0.02, 0.10] at each of the four wear states
/// (N = 0, 2e6, 6e6, 1e7 cycles), `n` trajectories in all.
fn sweep(
    precision: Precision,
    n: usize,
    periods: u32,
    transient: u32,
) -> gearwear::dynamics::EnsembleProblem {
    load_sweep(
        n,
        settings(precision, periods, transient, 32),
        study_stiffness(128),
    )
}

#[test]
fn f64_sweep_matches_cpu_f64_on_periodic_trajectories() {
    let problem = sweep(Precision::F64, 1024, 400, 300);
    let gpu = gpu_f64(GpuOptions::default());
    let g = gpu.solve(&problem, &|_| {}).unwrap();
    let c = CpuBackend::new().solve(&problem, &|_| {}).unwrap();
    assert_eq!(g.status, c.status);
    assert!(g.status.iter().all(|s| *s == TrajectoryStatus::Finished));

    // The adapter's f64 arithmetic is one of the two models, for every trajectory.
    let fused = g.final_state[0] == c.final_state[0];
    use rayon::prelude::*;
    (0..problem.len()).into_par_iter().for_each(|i| {
        let (points, last) = if fused {
            (
                c.poincare_of(i).collect(),
                [c.final_state[i][0], c.final_state[i][1]],
            )
        } else {
            reference_poincare::<Unfused>(&problem, i)
        };
        assert_eq!(
            g.final_state[i],
            last.to_vec(),
            "trajectory {i} (fused model: {fused})"
        );
        assert!(g.poincare_of(i).eq(points.into_iter()), "trajectory {i}");
    });

    // Periodic: the recorded points repeat to 1e-12, i.e. the orbit has converged.
    let periodic = periodic_ids(&c, 1e-12);
    assert!(periodic.len() > problem.len() / 4);
    let mut worst = 0.0_f64;
    let mut worst_lyapunov = 0.0_f64;
    let mut lyapunov_far = Vec::new();
    let mut shifted = Vec::new();
    let mut other_attractor = Vec::new();
    for &i in &periodic {
        let (d, shift) = orbit_diff(&g, &c, i, 1e-9);
        if d > 1e-6 {
            // Not the same orbit at any phase: rounding (fused or not) sent the transient to a
            // coexisting attractor. The GPU's run is the unfused reference bit for bit (checked
            // above), so this is the arithmetic, not the shader.
            other_attractor.push(i);
            continue;
        }
        worst = worst.max(d);
        if shift == 0 {
            let (a, b) = (
                g.lyapunov_per_period(i).unwrap(),
                c.lyapunov_per_period(i).unwrap(),
            );
            let diff = (a - b).abs();
            worst_lyapunov = worst_lyapunov.max(diff);
            if diff > 1e-6 {
                lyapunov_far.push(i);
            }
        } else {
            shifted.push(i);
        }
    }
    eprintln!(
        "{}: f64 model {}, {} periodic of {}, max Poincaré difference {worst:e}, max Lyapunov \
         difference {worst_lyapunov:e} per period ({} reached their subharmonic orbit at \
         another phase: {shifted:?}; {} ended on a coexisting attractor: {other_attractor:?})",
        gpu.name(),
        if fused { "fused" } else { "unfused" },
        periodic.len(),
        problem.len(),
        shifted.len(),
        other_attractor.len(),
    );
    assert!(worst <= 1e-9, "f64 Poincaré difference {worst:e} > 1e-9");
    // The exponent is a finite-time mean of ln(norm) over the recorded periods. Where the
    // orbit's Floquet multipliers are a complex pair, the per-period growth depends on the
    // tangent's direction, which enters the recorded window as the transient left it; fused and
    // unfused rounding (CPU vs lavapipe) give transients that differ, so that mean can differ
    // by O(1/N) even though the orbit agrees to 1e-14. Almost every periodic trajectory must
    // agree to 1e-6 per period; none may differ by the classifier's zero band (1e-2).
    eprintln!("Lyapunov differences above 1e-6 per period: {lyapunov_far:?}");
    assert!(
        lyapunov_far.len() * 100 <= periodic.len(),
        "{} of {} periodic trajectories differ in Lyapunov exponent by more than 1e-6",
        lyapunov_far.len(),
        periodic.len()
    );
    assert!(
        worst_lyapunov < 1e-2,
        "Lyapunov difference {worst_lyapunov:e} per period reaches the classifier's zero band"
    );
    assert!(
        (shifted.len() + other_attractor.len()) * 100 <= periodic.len(),
        "phase shifts and attractor switches must stay rare"
    );
}
