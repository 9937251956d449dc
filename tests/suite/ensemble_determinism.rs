//! Determinism on the CPU path: the same inputs and seed give byte-identical results across
//! reruns, batch sizes and shard counts (merged), in f64 and f32; Monte Carlo draws depend on
//! (seed, id) only.

use crate::ensemble_common;
use ensemble_common::*;
use gearwear::backend::cpu::CpuBackend;
use gearwear::config::param::Param;
use gearwear::dynamics::{DynamicsConfig, ModelKind, Precision};
use gearwear::ensemble::checkpoint::DirMode;
use gearwear::ensemble::merge::merge;
use gearwear::ensemble::runner::{analysis_classifier, run, RunOptions, Runner};
use gearwear::ensemble::sample::Sample;
use gearwear::ensemble::shard::Shard;
use gearwear::ensemble::spec::{EnsembleSpec, StiffnessSource};
use gearwear::ensemble::sweep::Sweep;
use gearwear::ensemble::wear_states::FixedStiffness;
use gearwear::fourier::FourierSeries;
use std::path::Path;

fn series() -> FourierSeries {
    FourierSeries {
        harmonics: 2,
        a0: 1.0,
        cos: vec![0.1, 0.02],
        sin: vec![0.05, 0.0],
        rms_error: 0.0,
        max_error: 0.0,
        mean_n_per_m: None,
    }
}

fn spec(precision: Precision, seed: u64) -> EnsembleSpec {
    let d = DynamicsConfig {
        periods: 60,
        transient: 30,
        steps_per_period: 32,
        ..DynamicsConfig::default()
    };
    let p = d.params();
    EnsembleSpec {
        load_per_torque_nm: 0.0,
        fixed: [
            p.load, 0.0, 0.0, p.omega, p.damping, p.backlash, p.fh, p.x0, p.v0, 0.0, 0.0, 0.0,
        ],
        psi_rad: 0.0,
        sweeps: vec![
            Sweep::parse("load=0.02:0.1:6").unwrap(),
            Sweep::parse("omega=0.8:1.2:4").unwrap(),
        ],
        samples: vec![
            Sample::parse("backlash=uniform:0.3:0.6").unwrap(),
            Sample::parse("x0=normal:0:0.2").unwrap(),
        ],
        replicates: 3,
        seed,
        settings: d.settings(precision),
        stiffness: StiffnessSource::File {
            series: series(),
            model: ModelKind::Study,
        },
    }
}

fn run_into(spec: &EnsembleSpec, out: &Path, batch: u64, shard: Shard) {
    let backend = CpuBackend::new();
    let model = FixedStiffness { series: series() };
    let r = Runner {
        spec,
        config: "{}".into(),
        backend: &backend,
        backend_family: "cpu".into(),
        model: &model,
        classify: &analysis_classifier,
    };
    let o = RunOptions {
        out: out.to_path_buf(),
        mode: DirMode::Fresh,
        batch_size: Some(batch),
        shard,
        progress: false,
        max_batches: None,
    };
    let rep = run(&r, &o).unwrap();
    assert!(rep.summary.is_some());
}

fn check(precision: Precision) {
    let t = tmp();
    let s = spec(precision, 11);
    assert_eq!(s.total(), 72);
    let d = |n: &str| t.path().join(n);
    run_into(&s, &d("a"), 72, Shard::WHOLE);
    run_into(&s, &d("rerun"), 72, Shard::WHOLE);
    run_into(&s, &d("b1"), 1, Shard::WHOLE);
    run_into(&s, &d("b5"), 5, Shard::WHOLE);
    assert_same_result(&d("a"), &d("rerun"));
    assert_same_result(&d("a"), &d("b1"));
    assert_same_result(&d("a"), &d("b5"));
    for n in [2u64, 5, 72] {
        let dirs: Vec<_> = (0..n)
            .map(|i| {
                let p = d(&format!("n{n}_s{i}"));
                run_into(&s, &p, 3 + i % 4, Shard { index: i, count: n });
                p
            })
            .collect();
        let m = d(&format!("merged{n}"));
        merge(&dirs, &m, DirMode::Fresh).unwrap();
        assert_same_result(&d("a"), &m);
    }
    assert_no_non_finite(&d("a"));
    // The varied values in the file are exactly the spec's values of each id.
    let csv = std::fs::read_to_string(d("a").join("trajectories.csv")).unwrap();
    let mut lines = csv.lines();
    assert_eq!(
        lines.next().unwrap(),
        "id,load,omega,backlash,x0,class,period,lyapunov_per_period,dominant_frequency_ratio"
    );
    for (k, line) in lines.enumerate() {
        let f: Vec<&str> = line.split(',').collect();
        assert_eq!(f[0].parse::<u64>().unwrap(), k as u64);
        let v = s.values(k as u64).unwrap();
        assert_eq!(f[3].parse::<f64>().unwrap(), v[Param::Backlash.index()]);
        assert_eq!(f[4].parse::<f64>().unwrap(), v[Param::X0.index()]);
    }
}

#[test]
fn f64_reruns_batch_sizes_and_shard_counts_agree() {
    check(Precision::F64);
}

#[test]
fn f32_reruns_batch_sizes_and_shard_counts_agree() {
    check(Precision::F32);
}

#[test]
fn seed_changes_the_draws_and_nothing_else() {
    let (a, b) = (spec(Precision::F64, 1), spec(Precision::F64, 2));
    for id in 0..72 {
        let (va, vb) = (a.values(id).unwrap(), b.values(id).unwrap());
        assert_ne!(va[Param::Backlash.index()], vb[Param::Backlash.index()]);
        assert_eq!(va[Param::Load.index()], vb[Param::Load.index()]);
        assert_eq!(va[Param::Omega.index()], vb[Param::Omega.index()]);
    }
}

/// The CPU backend presented as one that leaves the host idle (so the runner pipelines),
/// failing on its `fail_at`-th solve (counting from 1; 0: never).
struct Pipelined {
    inner: CpuBackend,
    calls: std::sync::atomic::AtomicU32,
    fail_at: u32,
}

impl gearwear::backend::Backend for Pipelined {
    fn name(&self) -> String {
        self.inner.name()
    }

    fn solve(
        &self,
        problem: &gearwear::dynamics::EnsembleProblem,
        progress: gearwear::backend::Progress,
    ) -> gearwear::error::Result<gearwear::backend::EnsembleSolution> {
        let n = 1 + self.calls.fetch_add(1, std::sync::atomic::Ordering::SeqCst);
        if n == self.fail_at {
            return Err(gearwear::error::Error::Gpu("device lost (injected)".into()));
        }
        self.inner.solve(problem, progress)
    }

    fn leaves_host_idle(&self) -> bool {
        true
    }
}

#[test]
fn pipelined_runs_equal_sequential_ones_and_stop_and_resume_cleanly() {
    // With a backend that leaves the host idle the runner pipelines (batch k written while
    // batch k + 1 solves); with the CPU backend behind it the results must equal, byte for
    // byte, the sequential runs of the plain CPU backend, for a 2-D sweep with Monte Carlo
    // draws and for a 1-D sweep (with the Poincaré files and the bifurcation diagram).
    let piped = |fail_at| Pipelined {
        inner: CpuBackend::new(),
        calls: 0.into(),
        fail_at,
    };
    assert!(gearwear::ensemble::runner::pipelines(&piped(0)));
    assert!(!gearwear::ensemble::runner::pipelines(&CpuBackend::new()));
    let mut one_d = spec(Precision::F64, 3);
    one_d.sweeps = vec![Sweep::parse("load=0.02:0.1:23").unwrap()];
    one_d.samples.clear();
    one_d.replicates = 1;
    for s in [spec(Precision::F64, 5), one_d] {
        let t = tmp();
        let d = |n: &str| t.path().join(n);
        let go = |backend: &dyn gearwear::backend::Backend,
                  out: &Path,
                  batch: u64,
                  mode: DirMode,
                  max_batches: Option<u64>,
                  stop_after: Option<u64>| {
            let model = FixedStiffness { series: series() };
            let r = Runner {
                spec: &s,
                config: "{}".into(),
                backend,
                backend_family: "cpu".into(),
                model: &model,
                classify: &analysis_classifier,
            };
            let o = RunOptions {
                out: out.to_path_buf(),
                mode,
                batch_size: Some(batch),
                shard: Shard::WHOLE,
                progress: false,
                max_batches,
            };
            gearwear::ensemble::runner::run_with(&r, &o, &|done, _| match stop_after {
                Some(k) if done >= k => Err(gearwear::error::Error::Inconsistent(
                    "interrupted (test)".into(),
                )),
                _ => Ok(()),
            })
        };
        let (cpu, pipe) = (CpuBackend::new(), piped(0));
        let all = s.total();
        go(&cpu, &d("one"), all, DirMode::Fresh, None, None).unwrap();
        go(&cpu, &d("seq5"), 5, DirMode::Fresh, None, None).unwrap();
        assert_same_result(&d("one"), &d("seq5"));
        let rep = go(&pipe, &d("p5"), 5, DirMode::Fresh, None, None).unwrap();
        assert_eq!(rep.batches_computed, all.div_ceil(5));
        assert_same_result(&d("one"), &d("p5"));
        let completed = |out: &Path| {
            gearwear::ensemble::checkpoint::Manifest::load(out)
                .unwrap()
                .completed
                .len() as u64
        };
        // Stopped by --max-batches after 3 batches, then resumed.
        let rep = go(&pipe, &d("max"), 5, DirMode::Fresh, Some(3), None).unwrap();
        assert!(rep.summary.is_none());
        assert_eq!((rep.batches_computed, completed(&d("max"))), (3, 3));
        go(&pipe, &d("max"), 5, DirMode::Resume, None, None).unwrap();
        assert_same_result(&d("one"), &d("max"));
        // Interrupted after the second batch (Ctrl-C in Python): that batch is recorded, the
        // one solving beside it is not; the resumed run is the same.
        let e = go(&pipe, &d("int"), 5, DirMode::Fresh, None, Some(2)).unwrap_err();
        assert!(e.to_string().contains("interrupted"), "{e}");
        assert_eq!(completed(&d("int")), 2);
        go(&pipe, &d("int"), 5, DirMode::Resume, None, None).unwrap();
        assert_same_result(&d("one"), &d("int"));
        // The fourth solve fails: the third batch, written beside it, is still recorded.
        let e = go(&piped(4), &d("fail"), 5, DirMode::Fresh, None, None).unwrap_err();
        assert!(e.to_string().contains("device lost"), "{e}");
        assert_eq!(completed(&d("fail")), 3);
        go(&cpu, &d("fail"), 5, DirMode::Resume, None, None).unwrap();
        assert_same_result(&d("one"), &d("fail"));
    }
}
