//! Shared helpers of the GPU tests: the adapter (a hard failure with install instructions when
//! there is none — these tests never skip), the study's model and comparison statistics.
#![allow(dead_code)]

use gearwear::backend::gpu::{GpuBackend, GpuOptions, NO_ADAPTER_HELP};
use gearwear::backend::{EnsembleSolution, TrajectoryStatus};
use gearwear::dynamics::{
    EnsembleProblem, IntegrationSettings, Precision, StiffnessNodes, TrajectoryParams,
};

/// The GPU backend on the best adapter; panics (fails the test) with the install hint when
/// there is none.
pub fn gpu(options: GpuOptions) -> GpuBackend {
    match GpuBackend::new(options, false) {
        Ok(b) => b,
        Err(e) => {
            panic!("GPU tests need a wgpu adapter and found none usable: {e}\n{NO_ADAPTER_HELP}")
        }
    }
}

/// The GPU backend, requiring SHADER_F64 (lavapipe offers it).
pub fn gpu_f64(options: GpuOptions) -> GpuBackend {
    match GpuBackend::new(options, true) {
        Ok(b) => b,
        Err(e) => panic!(
            "GPU f64 tests need an adapter with SHADER_F64 (Mesa lavapipe has it): {e}\n{NO_ADAPTER_HELP}"
        ),
    }
}

/// Stand-in study stiffness: the 10-harmonic Fourier series of a 2/3-pair rectangular
/// alternation (three pairs over 30 % of the mesh period, mean 1), scaled by `1 - reduction`.
pub fn stiffness(steps: u32, reduction: f64) -> StiffnessNodes {
    let frac = 0.3_f64;
    let (lo, hi) = (1.0 - 0.3 * frac, 1.0 + 0.3 * (1.0 - frac));
    let series = |y: f64| {
        let mut k = frac * hi + (1.0 - frac) * lo;
        for n in 1..=10 {
            let nf = n as f64;
            let a = (hi - lo) / (std::f64::consts::PI * nf);
            let w = std::f64::consts::TAU * nf;
            k += a * ((w * frac).sin() * (w * y).cos() + (1.0 - (w * frac).cos()) * (w * y).sin());
        }
        k * (1.0 - reduction)
    };
    StiffnessNodes::from_fn(steps, series).unwrap()
}

/// A load sweep over [0.02, 0.10] of `n` trajectories, trajectory `i` on stiffness state
/// `i % states`.
pub fn load_sweep(
    n: usize,
    settings: IntegrationSettings,
    states: Vec<StiffnessNodes>,
) -> EnsembleProblem {
    let m = states.len();
    let per_state = (n / m).max(2);
    let trajectories = (0..n)
        .map(|i| TrajectoryParams {
            load: 0.02 + 0.08 * (i / m) as f64 / (per_state - 1) as f64,
            stiffness_index: (i % m) as u32,
            ..TrajectoryParams::study_light_load()
        })
        .collect();
    EnsembleProblem {
        settings,
        psi_rad: 0.0,
        stiffness: states,
        trajectories,
    }
}

/// Settings for the agreement runs (S = 128, 16 series samples per period).
pub fn settings(
    precision: Precision,
    periods: u32,
    transient: u32,
    points: u32,
) -> IntegrationSettings {
    IntegrationSettings {
        steps_per_period: 128,
        periods,
        transient,
        poincare_points: points,
        series_samples_per_period: 16,
        series_periods: points.min(periods - transient),
        lyapunov: true,
        precision,
        divergence_bound: 1e6,
    }
}

/// Largest |a - b| over the Poincaré points of trajectories `ids`.
pub fn max_poincare_diff(a: &EnsembleSolution, b: &EnsembleSolution, ids: &[usize]) -> f64 {
    let mut m = 0.0_f64;
    for &i in ids {
        for (p, q) in a.poincare_of(i).zip(b.poincare_of(i)) {
            m = m.max((p[0] - q[0]).abs()).max((p[1] - q[1]).abs());
        }
    }
    m
}

/// Finished trajectories whose recorded Poincaré points repeat with a period <= 8 within `tol`.
pub fn periodic_ids(sol: &EnsembleSolution, tol: f64) -> Vec<usize> {
    (0..sol.len)
        .filter(|&i| {
            if sol.status[i] != TrajectoryStatus::Finished {
                return false;
            }
            let pts: Vec<[f64; 2]> = sol.poincare_of(i).collect();
            (1..=8).any(|per| {
                pts.len() > 2 * per
                    && (per..pts.len()).all(|k| {
                        (pts[k][0] - pts[k - per][0]).abs() < tol
                            && (pts[k][1] - pts[k - per][1]).abs() < tol
                    })
            })
        })
        .collect()
}
