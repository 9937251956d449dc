//! The benchmark workload shared by the CPU and GPU ensemble benches (issues 3 and 4), so both
//! measure the same problem: S = 128, the study pair's unworn 10-harmonic stiffness series,
//! `n` trajectories with loads spread over [0.02, 0.10], 200 mesh periods (100 transient,
//! 100 Poincaré points, no series).

use gearwear::config::Config;
use gearwear::dynamics::{
    EnsembleProblem, IntegrationSettings, Precision, StiffnessNodes, TrajectoryParams,
};

/// RK4 steps per mesh period.
pub const S: u32 = 128;
/// Mesh periods integrated.
pub const PERIODS: u32 = 200;

/// The workload with `n` trajectories.
pub fn workload(n: usize, precision: Precision, lyapunov: bool) -> EnsembleProblem {
    let series = gearwear::stiffness::unworn(&Config::default())
        .expect("the default pair is valid")
        .fourier(10);
    let nodes = StiffnessNodes::from_fn(S, |y| series.eval(y)).expect("positive stiffness");
    let trajectories = (0..n)
        .map(|i| TrajectoryParams {
            load: 0.02 + 0.08 * i as f64 / (n.max(2) - 1) as f64,
            ..TrajectoryParams::study_light_load()
        })
        .collect();
    EnsembleProblem {
        settings: IntegrationSettings {
            steps_per_period: S,
            periods: PERIODS,
            transient: 100,
            poincare_points: 100,
            series_samples_per_period: 0,
            series_periods: 0,
            lyapunov,
            precision,
            divergence_bound: 1e6,
            keep_series: true,
        },
        psi_rad: 0.0,
        model: gearwear::dynamics::ModelKind::Study,
        tables: vec![nodes.into()],
        trajectories,
        initial_states: None,
    }
}

/// The same workload on the pair-wise contact model (issue 8 §4): the study pair after 10^6
/// wear cycles (default wear coefficient), each tooth pair with its own stiffness and wear
/// deviation (`gearwear::dynamics::curve::pairwise_stiffness`).
pub fn pairwise_workload(n: usize, precision: Precision, lyapunov: bool) -> EnsembleProblem {
    let (curve, _) = gearwear::dynamics::curve::pairwise_stiffness(&Config::default(), 1e6)
        .expect("the default pair is valid");
    EnsembleProblem {
        model: gearwear::dynamics::ModelKind::Pairwise,
        tables: vec![curve.table(S).expect("finite tables")],
        ..workload(n, precision, lyapunov)
    }
}

/// The same workload on the friction model (issue 23): the per-pair tables of
/// [`pairwise_workload`] with the friction arms, `mu = 0.05` (the default).
pub fn friction_workload(n: usize, precision: Precision, lyapunov: bool) -> EnsembleProblem {
    let model = gearwear::dynamics::ModelKind::Friction;
    let config = Config::default();
    let (curve, _) = gearwear::dynamics::curve::pairwise_stiffness(&config, 1e6)
        .expect("the default pair is valid");
    let mp = model.setup(&config).expect("valid").model_params;
    let mut p = EnsembleProblem {
        model,
        tables: vec![curve
            .with_model(model)
            .expect("per-pair channels")
            .table(S)
            .expect("finite tables")],
        ..workload(n, precision, lyapunov)
    };
    for t in &mut p.trajectories {
        t.model_params = mp;
    }
    p
}

/// The same workload on the multi-degree-of-freedom model (issue 11): the pair-wise tables of
/// [`pairwise_workload`] between gear bodies on the default 5e8 N/m bearings with motor and
/// load shafts (the 6-DOF configuration, state dimension 10).
pub fn mdof_workload(n: usize, precision: Precision, lyapunov: bool) -> EnsembleProblem {
    let config = Config {
        mdof: gearwear::dynamics::lumped::MdofConfig {
            motor_inertia_kg_m2: Some(2e-3),
            load_inertia_kg_m2: Some(5e-3),
            shaft_stiffness_n_m_per_rad: [2e4, 3e4],
            ..Default::default()
        },
        ..Config::default()
    };
    let mp = gearwear::dynamics::lumped::LumpedSystem::from_config(&config)
        .expect("the default pair is valid")
        .model_params();
    let mut p = pairwise_workload(n, precision, lyapunov);
    p.model = gearwear::dynamics::ModelKind::Mdof;
    for t in &mut p.trajectories {
        t.model_params = mp;
    }
    p
}
