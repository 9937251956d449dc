//! The end-to-end ensemble workload shared by `ensemble_end_to_end` (criterion) and
//! `end_to_end_ratio` (interleaved rounds): a 1-D load sweep over [0.02, 0.10] of the study
//! model with a 2/3-pair 10-harmonic stiffness, run by `ensemble::runner::run` on the CPU
//! backend, and the same batch solved by the backend alone (the runner's problem).
#![allow(dead_code)]

use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::{Backend, EnsembleSolution};
use gearwear::dynamics::{
    DynamicsConfig, EnsembleProblem, ModelKind, Precision, StiffnessNodes, TrajectoryParams,
};
use gearwear::ensemble::checkpoint::DirMode;
use gearwear::ensemble::runner::{analysis_classifier, run, RunOptions, RunReport, Runner};
use gearwear::ensemble::shard::Shard;
use gearwear::ensemble::spec::{EnsembleSpec, StiffnessSource};
use gearwear::ensemble::sweep::Sweep;
use gearwear::ensemble::wear_states::FixedStiffness;
use gearwear::fourier::FourierSeries;

/// A 2/3-pair alternation (three pairs over 23 % of the period) truncated to 10 harmonics.
pub fn series() -> FourierSeries {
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

/// `n` trajectories with `d`'s settings (f64) and loads over [0.02, 0.10].
pub struct Workload {
    /// The ensemble as `gearwear ensemble` describes it.
    pub spec: EnsembleSpec,
    /// The batch problem the runner builds from `spec` (for the kernel alone).
    pub problem: EnsembleProblem,
    backend: CpuBackend,
    model: FixedStiffness,
}

impl Workload {
    /// The workload.
    pub fn new(d: DynamicsConfig, n: u64) -> Workload {
        let p = d.params();
        let spec = EnsembleSpec {
            load_per_torque_nm: 0.0,
            fixed: [
                p.load, 0.0, 0.0, p.omega, p.damping, p.backlash, p.fh, p.x0, p.v0, 0.0, 0.0, 0.0,
            ],
            psi_rad: 0.0,
            sweeps: vec![Sweep::parse(&format!("load=0.02:0.10:{n}")).unwrap()],
            samples: vec![],
            replicates: 1,
            seed: 0,
            settings: d.settings(Precision::F64),
            stiffness: StiffnessSource::File {
                series: series(),
                model: gearwear::dynamics::ModelKind::Study,
            },
        };
        let problem = EnsembleProblem {
            model: ModelKind::Study,
            settings: spec.settings.clone(),
            psi_rad: 0.0,
            tables: vec![
                StiffnessNodes::from_fn(spec.settings.steps_per_period, |y| series().eval(y))
                    .unwrap()
                    .into(),
            ],
            trajectories: (0..n)
                .map(|i| TrajectoryParams {
                    load: 0.02 + 0.08 * i as f64 / (n - 1) as f64,
                    ..p
                })
                .collect(),
            initial_states: None,
        };
        Workload {
            spec,
            problem,
            backend: CpuBackend::new(),
            model: FixedStiffness { series: series() },
        }
    }

    /// Trajectory-steps of one run.
    pub fn steps(&self) -> u64 {
        self.spec.total() * self.spec.steps_per_trajectory()
    }

    /// The backend's solve of the batch alone.
    pub fn kernel(&self) -> EnsembleSolution {
        self.backend.solve(&self.problem, &|_| {}).unwrap()
    }

    /// `gearwear ensemble --backend cpu` into a fresh temporary directory: batches,
    /// classification, batch files, manifest and every final output.
    pub fn end_to_end(&self) -> RunReport {
        let runner = Runner {
            spec: &self.spec,
            config: "{}".into(),
            backend: &self.backend,
            backend_family: "cpu".into(),
            model: &self.model,
            classify: &analysis_classifier,
        };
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
    }
}
