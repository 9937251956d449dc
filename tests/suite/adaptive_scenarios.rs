//! Adaptive scenario ensembles in lockstep (`wear::scenarios::adaptive`): scenario by scenario
//! the lockstep machines give the bits of the single-pair adaptive loop (`run_adaptive`: the
//! same arithmetic in the same order, and the CPU backend's bits do not depend on the
//! ensemble), a run stopped after some rounds resumes to the uninterrupted files byte for
//! byte, shards merged equal the unsharded run byte for byte, the grid's interpolation, and
//! bad input named.

use gearwear::backend::CpuBackend;
use gearwear::config::Config;
use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
use gearwear::ensemble::sample::Sample;
use gearwear::ensemble::shard::Shard;
use gearwear::wear::dynamic::adaptive::{run_adaptive, AdaptiveSpec, Transition};
use gearwear::wear::dynamic::{block_settings, BlockReport, ForceSource, WearLoop};
use gearwear::wear::scenarios::adaptive::{self, at_cycles, grid, AdaptiveScenarioSpec};
use gearwear::wear::scenarios::ScenarioSpec;
use std::path::Path;

fn config() -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    c
}

/// Three sampled scenarios over 3e5 cycles of run-in at the light study load (where the
/// single-pair runs meet their regime changes), at a coarse tolerance to keep it short.
fn spec(scenarios: usize) -> AdaptiveScenarioSpec {
    let base = ScenarioSpec {
        scenarios,
        seed: 7,
        samples: vec![
            Sample::parse("wear_coefficient=lognormal:5e-17:0.5").unwrap(),
            Sample::parse("omega=uniform:0.95:1.05").unwrap(),
        ],
        cycles: 3e5,
        blocks: 1,
        params: TrajectoryParams {
            load: 0.04,
            ..TrajectoryParams::study_light_load()
        },
        psi_rad: 0.0,
        settings: IntegrationSettings {
            steps_per_period: 64,
            periods: 120,
            transient: 80,
            ..IntegrationSettings::default()
        },
        series_periods: 20,
        dynamic_factor_threshold: 2.0,
    };
    AdaptiveScenarioSpec::of(&base, AdaptiveSpec::new(0.05, 0.05).unwrap()).unwrap()
}

/// Every file under `d` (the lock file left out) with its bytes, sorted by path.
fn snapshot(d: &Path) -> Vec<(String, Vec<u8>)> {
    let mut v = Vec::new();
    let mut stack = vec![d.to_path_buf()];
    while let Some(p) = stack.pop() {
        for e in std::fs::read_dir(&p).unwrap() {
            let e = e.unwrap().path();
            if e.is_dir() {
                stack.push(e);
            } else {
                let rel = e.strip_prefix(d).unwrap().to_string_lossy().into_owned();
                // The lock and the record of the directory's own files
                // (`io::outdir`) are bookkeeping, not results.
                if rel != ".gearwear.lock" && rel != ".gearwear-outputs.json" {
                    v.push((rel, std::fs::read(&e).unwrap()));
                }
            }
        }
    }
    v.sort();
    v
}

/// Scenario by scenario the lockstep run equals `run_adaptive` with the same sampled inputs,
/// bit for bit: final depths, every accepted profile's record, the located transitions and
/// the controller's counts.
#[test]
fn lockstep_equals_single_pair_adaptive_runs() {
    let c = config();
    let sp = spec(3);
    let cpu = CpuBackend::new();
    let dir = tempfile::tempdir().unwrap();
    let r = adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, dir.path(), None)
        .unwrap()
        .unwrap();
    let st = adaptive::read_state(dir.path()).unwrap().unwrap();
    let lp = WearLoop::new(&c).unwrap();
    let settings = block_settings(&sp.settings, sp.series_periods);
    let base = sp.base();
    let a = AdaptiveSpec::new(sp.wear_tol, sp.regime_resolution).unwrap();
    let mut transitions = 0;
    for i in 0..sp.scenarios {
        let s = base.scenario(&c, i).unwrap();
        assert_eq!(s.force_scale, 1.0);
        let one = run_adaptive(
            &lp,
            sp.cycles,
            ForceSource::Dynamic,
            a,
            0,
            &s.params,
            sp.psi_rad,
            &settings,
            s.wear_coefficient_m2_per_n,
            &cpu,
        )
        .unwrap();
        assert_eq!(one.state, st.machines[i].state, "scenario {i}");
        assert_eq!(one.blocks, st.records[i], "scenario {i}");
        assert_eq!(one.transitions, r.scenarios[i].transitions, "scenario {i}");
        let (x, y) = (&one.stats, &r.scenarios[i].stats);
        assert_eq!(
            (
                x.accepted,
                x.rejected,
                x.evaluations,
                x.bisection_evaluations
            ),
            (
                y.accepted,
                y.rejected,
                y.evaluations,
                y.bisection_evaluations
            ),
            "scenario {i}"
        );
        assert_eq!(x.step_cycles_range, y.step_cycles_range);
        transitions += one.transitions.len();
    }
    // The case exercises the location (run-in regime changes) and the scenarios differ.
    assert!(transitions > 0, "no transition located");
    assert_ne!(st.records[0].len(), 0);
    assert_ne!(st.machines[0].state, st.machines[1].state);
    // Rounds: at least the slowest scenario's evaluations (one per round), no more.
    let most = r
        .scenarios
        .iter()
        .map(|s| s.stats.evaluations)
        .max()
        .unwrap();
    assert_eq!(r.rounds, most);
    // The grid: 0, 20 points per decade over three decades, the end.
    assert_eq!(r.blocks.len(), 62);
    assert_eq!(r.blocks[0].cycles, 0.0);
    assert_eq!(r.blocks[61].cycles, sp.cycles);
}

/// A run stopped after some rounds (as a killed run leaves its checkpoint), resumed, and
/// stopped and resumed again, ends with the uninterrupted run's files, byte for byte; a
/// checkpoint of another specification is refused.
#[test]
fn resume_equals_the_uninterrupted_run() {
    let c = config();
    let sp = spec(3);
    let cpu = CpuBackend::new();
    let whole = tempfile::tempdir().unwrap();
    let parts = tempfile::tempdir().unwrap();
    adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, whole.path(), None)
        .unwrap()
        .unwrap();
    for k in [3, 7] {
        let r = adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, parts.path(), Some(k)).unwrap();
        assert!(r.is_none());
        assert!(!parts.path().join("summary.json").exists());
    }
    assert_eq!(
        adaptive::read_state(parts.path())
            .unwrap()
            .unwrap()
            .rounds_done,
        10
    );
    let b = adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, parts.path(), None)
        .unwrap()
        .unwrap();
    assert_eq!(b.resumed_rounds, 10);
    // summary.json records the resumed rounds; every other file is the same.
    let strip = |v: Vec<(String, Vec<u8>)>| -> Vec<(String, Vec<u8>)> {
        v.into_iter().filter(|(n, _)| n != "summary.json").collect()
    };
    assert_eq!(strip(snapshot(whole.path())), strip(snapshot(parts.path())));
    let mut other = sp.clone();
    other.seed = 8;
    let e = adaptive::run_shard(&c, &other, Shard::WHOLE, &cpu, parts.path(), None).unwrap_err();
    assert!(e.to_string().contains("another run"), "{e}");
}

/// A run killed after round files past its last checkpoint (the checkpoint is not rewritten
/// every round): the resume starts from the checkpoint, reruns the later rounds and replaces
/// their files (one of them damaged here), ending with the uninterrupted run's files.
#[test]
fn resume_reruns_the_rounds_after_the_last_checkpoint() {
    let c = config();
    let sp = spec(3);
    let cpu = CpuBackend::new();
    let whole = tempfile::tempdir().unwrap();
    let parts = tempfile::tempdir().unwrap();
    adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, whole.path(), None)
        .unwrap()
        .unwrap();
    assert!(
        adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, parts.path(), Some(3))
            .unwrap()
            .is_none()
    );
    let ck = parts.path().join("checkpoint.json");
    let at_three = std::fs::read(&ck).unwrap();
    assert!(
        adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, parts.path(), Some(4))
            .unwrap()
            .is_none()
    );
    std::fs::write(&ck, at_three).unwrap();
    std::fs::write(parts.path().join("blocks").join("b00005.json"), b"{}").unwrap();
    let r = adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, parts.path(), None)
        .unwrap()
        .unwrap();
    assert_eq!(r.resumed_rounds, 3);
    let strip = |v: Vec<(String, Vec<u8>)>| -> Vec<(String, Vec<u8>)> {
        v.into_iter().filter(|(n, _)| n != "summary.json").collect()
    };
    assert_eq!(strip(snapshot(whole.path())), strip(snapshot(parts.path())));
}

/// Shards 0/2 and 1/2 merged equal the unsharded run's files byte for byte (round files,
/// checkpoint, trajectories, transitions, summary).
#[test]
fn shards_merged_equal_the_unsharded_run() {
    let c = config();
    let sp = spec(3);
    let cpu = CpuBackend::new();
    let whole = tempfile::tempdir().unwrap();
    adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, whole.path(), None)
        .unwrap()
        .unwrap();
    let root = tempfile::tempdir().unwrap();
    let mut dirs = Vec::new();
    for i in [1, 0] {
        let d = root.path().join(format!("s{i}"));
        let sh = Shard::new(i, 2, "--shard").unwrap();
        adaptive::run_shard(&c, &sp, sh, &cpu, &d, None)
            .unwrap()
            .unwrap();
        dirs.push(d);
    }
    let out = root.path().join("merged");
    let m = adaptive::merge(&dirs, &out, false).unwrap();
    assert_eq!(m.resumed_rounds, 0);
    assert_eq!(snapshot(whole.path()), snapshot(&out));
    // A shard missing is refused; so is a shard of another seed, naming --seed.
    let e = adaptive::merge(&dirs[..1], &root.path().join("m2"), false).unwrap_err();
    assert!(e.to_string().contains("missing shard 0/2"), "{e}");
    let mut other = sp.clone();
    other.seed = 8;
    let d8 = root.path().join("seed8");
    let sh = Shard::new(0, 2, "--shard").unwrap();
    adaptive::run_shard(&c, &other, sh, &cpu, &d8, None)
        .unwrap()
        .unwrap();
    let e = adaptive::merge(&[dirs[0].clone(), d8], &root.path().join("m3"), false).unwrap_err();
    assert!(e.to_string().contains("the seeds (--seed) differ"), "{e}");
}

fn rec(cycles: f64, class: &str, depth_um: f64) -> BlockReport {
    BlockReport {
        cycles,
        ste_peak_to_peak_um: 2.0 * depth_um,
        stiffness_reduction_percent: 0.0,
        class: class.into(),
        period: Some(2),
        lyapunov_per_period: None,
        dynamic_factor: 1.0,
        contact_loss_fraction: 0.0,
        back_contact_fraction: 0.0,
        max_wear_depth_um: depth_um,
    }
}

/// The grid's rule, by hand: the class of the last accepted profile at or before the grid
/// cycles unless a transition located inside the step ends before them, the depth linear
/// between the profiles around them (at 250 between 100 (10 um) and 400 (40 um): 25 um), the
/// last profile's values at and beyond it.
#[test]
fn grid_interpolation_by_hand() {
    let r = vec![
        rec(0.0, "periodic", 0.0),
        rec(100.0, "periodic", 10.0),
        rec(400.0, "chaotic", 40.0),
    ];
    let a = at_cycles(&r, &[], 250.0);
    assert_eq!(
        (a.cycles, a.class.as_str(), a.period),
        (250.0, "periodic", Some(2))
    );
    assert!((a.max_wear_depth_um - 25.0).abs() < 1e-12);
    assert!((a.ste_peak_to_peak_um - 50.0).abs() < 1e-12);
    let b = at_cycles(&r, &[], 400.0);
    assert_eq!((b.class.as_str(), b.max_wear_depth_um), ("chaotic", 40.0));
    // Transitions located inside the step (100, 400): periodic-2 -> periodic-4 in
    // [180, 190], periodic-4 -> chaotic in [300, 310].
    let t = |from: &str, to: &str, lo: f64, hi: f64| Transition {
        from: from.into(),
        to: to.into(),
        cycles_low: lo,
        cycles_high: hi,
        multistable: false,
        switches: 1,
    };
    let located = [
        t("periodic-2", "periodic-4", 180.0, 190.0),
        t("periodic-4", "chaotic", 300.0, 310.0),
    ];
    let c = |n: f64| {
        let x = at_cycles(&r, &located, n);
        (x.class, x.period)
    };
    assert_eq!(c(185.0), ("periodic".to_string(), Some(2)));
    assert_eq!(c(250.0), ("periodic".to_string(), Some(4)));
    assert_eq!(c(310.0), ("chaotic".to_string(), None));
    assert_eq!(c(50.0), ("periodic".to_string(), Some(2)));
    let g = grid(1e7);
    assert_eq!(g.len(), 62);
    assert!((g[1] - 1e4).abs() < 1e-6 && (g[21] - 1e5).abs() < 1e-5);
    assert!(g.windows(2).all(|w| w[0] < w[1]));
}

/// Bad controller settings are refused naming the flag, before anything is written.
#[test]
fn bad_input_is_named() {
    let base = spec(2).base();
    for (tol, res, flag) in [
        (0.0, 0.02, "--wear-tol"),
        (1.0, 0.02, "--wear-tol"),
        (f64::NAN, 0.02, "--wear-tol"),
        (0.01, 0.0, "--regime-resolution"),
        (0.01, -1.0, "--regime-resolution"),
    ] {
        let a = AdaptiveSpec {
            wear_tol: tol,
            regime_resolution: res,
            first_step_cycles: None,
        };
        let e = AdaptiveScenarioSpec::of(&base, a).unwrap_err();
        assert!(e.to_string().contains(flag), "{e}");
    }
    let c = config();
    let mut sp = spec(2);
    sp.wear_tol = -0.5;
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let e = adaptive::run_shard(&c, &sp, Shard::WHOLE, &CpuBackend::new(), &out, None).unwrap_err();
    assert!(e.to_string().contains("--wear-tol"), "{e}");
    assert!(!out.exists());
    let mut sp = spec(2);
    sp.scenarios = 0;
    let e = adaptive::run_shard(&c, &sp, Shard::WHOLE, &CpuBackend::new(), &out, None).unwrap_err();
    assert!(e.to_string().contains("--scenarios"), "{e}");
}

/// A resume refuses a checkpoint or a round file edited after the run wrote it (one digit of
/// a number changed), naming the file and its SHA-256, before computing anything.
#[test]
fn edited_files_are_refused() {
    let c = config();
    let sp = spec(2);
    let cpu = CpuBackend::new();
    let edit_digit = |p: &Path| {
        let mut b = std::fs::read(p).unwrap();
        // The last digit of the file that follows a '.' (inside a number).
        let i = (1..b.len())
            .rev()
            .find(|&i| b[i].is_ascii_digit() && b[i - 1] == b'.')
            .unwrap();
        b[i] = if b[i] == b'9' { b'1' } else { b[i] + 1 };
        std::fs::write(p, b).unwrap();
    };
    for file in ["checkpoint.json", "blocks/b00000.json"] {
        let dir = tempfile::tempdir().unwrap();
        assert!(
            adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, dir.path(), Some(4))
                .unwrap()
                .is_none()
        );
        edit_digit(&dir.path().join(file));
        let e = adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, dir.path(), None).unwrap_err();
        let m = e.to_string();
        assert!(
            m.contains("SHA-256") && m.contains(file.rsplit('/').next().unwrap()),
            "{m}"
        );
    }
}
