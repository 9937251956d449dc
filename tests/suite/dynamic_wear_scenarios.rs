//! Ensembles of dynamic wear scenarios (`wear::scenarios`): lockstep blocks equal the
//! single-trajectory loop scenario by scenario, a run stopped after a block resumes from its
//! checkpoint to the uninterrupted result bit for bit, the statistics, and bad input.

use gearwear::backend::CpuBackend;
use gearwear::config::Config;
use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
use gearwear::ensemble::sample::Sample;
use gearwear::wear::dynamic::{block_settings, run_loop, ForceSource, LoopSpec, WearLoop};
use gearwear::wear::scenarios::{self, EnsembleState, ScenarioSpec};

fn config() -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    c
}

fn spec(scenarios: usize) -> ScenarioSpec {
    ScenarioSpec {
        scenarios,
        seed: 7,
        samples: vec![
            Sample::parse("wear_coefficient=lognormal:5e-17:1.0").unwrap(),
            Sample::parse("omega=uniform:0.9:1.1").unwrap(),
            Sample::parse("x0=normal:0.5:0.2").unwrap(),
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
            periods: 120,
            transient: 80,
            ..IntegrationSettings::default()
        },
        series_periods: 20,
        dynamic_factor_threshold: 2.0,
    }
}

fn states(dir: &std::path::Path) -> EnsembleState {
    scenarios::load_state(dir).unwrap().unwrap()
}

/// Scenario by scenario, the lockstep ensemble (one solve per block for all) gives the bits of
/// the single-trajectory loop with the same sampled inputs.
#[test]
fn lockstep_equals_single_trajectory_loops() {
    let c = config();
    let sp = spec(6);
    let dir = tempfile::tempdir().unwrap();
    let cpu = CpuBackend::new();
    let r = scenarios::run(&c, &sp, &cpu, dir.path(), None)
        .unwrap()
        .unwrap();
    assert_eq!(r.blocks.len(), 5);
    let st = states(dir.path());
    let lp = WearLoop::new(&c).unwrap();
    let settings = block_settings(&sp.settings, sp.series_periods);
    for i in 0..sp.scenarios {
        let s = sp.scenario(&c, i).unwrap();
        let one = run_loop(
            &lp,
            &LoopSpec {
                cycles: sp.cycles,
                blocks: sp.blocks,
                source: ForceSource::Dynamic,
                exact_every: 0,
            },
            &s.params,
            sp.psi_rad,
            &settings,
            s.wear_coefficient_m2_per_n,
            &cpu,
        )
        .unwrap();
        assert_eq!(
            one.state.driving_depth_m, st.states[i].driving_depth_m,
            "scenario {i}"
        );
        assert_eq!(
            one.state.driven_depth_m, st.states[i].driven_depth_m,
            "scenario {i}"
        );
        let classes: Vec<&str> = one.blocks.iter().map(|b| b.class.as_str()).collect();
        let ens: Vec<&str> = st.records.iter().map(|b| b[i].class.as_str()).collect();
        assert_eq!(classes, ens);
    }
    // Different scenarios really differ (the samples act).
    assert_ne!(st.states[0].driving_depth_m, st.states[1].driving_depth_m);
}

/// A run stopped after two blocks (as a killed run leaves its checkpoint) resumes to the
/// uninterrupted run's files, byte for byte.
#[test]
fn resume_equals_the_uninterrupted_run() {
    let c = config();
    let sp = spec(8);
    let cpu = CpuBackend::new();
    let whole = tempfile::tempdir().unwrap();
    let parts = tempfile::tempdir().unwrap();
    let a = scenarios::run(&c, &sp, &cpu, whole.path(), None)
        .unwrap()
        .unwrap();
    assert!(scenarios::run(&c, &sp, &cpu, parts.path(), Some(2))
        .unwrap()
        .is_none());
    assert_eq!(states(parts.path()).blocks_done, 2);
    assert!(!parts.path().join("trajectories.csv").exists());
    let b = scenarios::run(&c, &sp, &cpu, parts.path(), None)
        .unwrap()
        .unwrap();
    assert_eq!(b.resumed_blocks, 2);
    assert_eq!(a.blocks, b.blocks);
    let read = |d: &std::path::Path| std::fs::read(d.join("trajectories.csv")).unwrap();
    assert_eq!(read(whole.path()), read(parts.path()));
    assert_eq!(states(whole.path()), states(parts.path()));
    // trajectories.csv: a header and one row per scenario and block.
    let text = String::from_utf8(read(whole.path())).unwrap();
    assert_eq!(text.lines().count(), 1 + 8 * 5);
    // A checkpoint of another specification is refused.
    let mut other = sp.clone();
    other.seed = 8;
    let e = scenarios::run(&c, &other, &cpu, parts.path(), None).unwrap_err();
    assert!(e.to_string().contains("another run"), "{e}");
}

/// Wilson's 95 % score interval worked out here as the roots of its defining quadratic
/// `(p_hat - p)^2 = z^2 p (1 - p) / n` (Wilson 1927), independently of the library's closed form.
fn wilson_by_hand(k: usize, n: usize) -> [f64; 2] {
    let (z2, n, ph) = (1.96f64 * 1.96, n as f64, k as f64 / n as f64);
    // (1 + z^2/n) p^2 - (2 p_hat + z^2/n) p + p_hat^2 = 0
    let (a, b, c) = (1.0 + z2 / n, -(2.0 * ph + z2 / n), ph * ph);
    let r = (b * b - 4.0 * a * c).sqrt();
    [(-b - r) / (2.0 * a), (-b + r) / (2.0 * a)]
}

/// The q-quantile with linear interpolation between order statistics (Hyndman & Fan's type 7,
/// numpy's default), written here from its definition.
fn quantile_by_hand(mut v: Vec<f64>, q: f64) -> f64 {
    v.sort_by(|a, b| a.partial_cmp(b).unwrap());
    let h = (v.len() - 1) as f64 * q;
    let (lo, hi) = (h.floor() as usize, h.ceil() as usize);
    v[lo] + (h - lo as f64) * (v[hi] - v[lo])
}

/// The probabilities and their Wilson intervals are the counts of the per-scenario records
/// (recomputed here from `checkpoint.json`'s records, with the interval solved by hand), the
/// percentiles those of the recorded depths, and the wear grows.
#[test]
fn statistics_are_consistent() {
    // The hand form against values worked out on paper: 8 of 10 gives [0.4902, 0.9433] (centre
    // 0.7167, half-width 0.2266); 0 of 16 gives [0, z^2 / (16 + z^2)] = [0, 0.1936].
    let w = wilson_by_hand(8, 10);
    assert!(
        (w[0] - 0.4902).abs() < 1e-4 && (w[1] - 0.9433).abs() < 1e-4,
        "{w:?}"
    );
    let w = wilson_by_hand(0, 16);
    assert!(
        w[0].abs() < 1e-15 && (w[1] - 3.8416 / 19.8416).abs() < 1e-12,
        "{w:?}"
    );
    let c = config();
    let sp = spec(16);
    let dir = tempfile::tempdir().unwrap();
    let r = scenarios::run(&c, &sp, &CpuBackend::new(), dir.path(), None)
        .unwrap()
        .unwrap();
    let st = states(dir.path());
    assert_eq!(st.records.len(), r.blocks.len());
    for (b, rows) in r.blocks.iter().zip(&st.records) {
        assert_eq!(rows.len(), 16);
        let count = |f: &dyn Fn(&gearwear::wear::dynamic::BlockReport) -> bool| {
            rows.iter().filter(|x| f(x)).count()
        };
        let kept = |x: &gearwear::wear::dynamic::BlockReport| x.class != scenarios::WORN_THROUGH;
        for (what, p, ci, k) in [
            (
                "non-periodic",
                b.non_periodic,
                b.non_periodic_ci,
                count(&|x| x.class != "periodic" && kept(x)),
            ),
            (
                "contact loss",
                b.contact_loss,
                b.contact_loss_ci,
                count(&|x| x.contact_loss_fraction > 0.0),
            ),
            (
                "dynamic factor",
                b.dynamic_factor_exceeded,
                b.dynamic_factor_exceeded_ci,
                count(&|x| x.dynamic_factor > sp.dynamic_factor_threshold),
            ),
        ] {
            assert_eq!(p, k as f64 / 16.0, "{what}: {k} of 16");
            let w = wilson_by_hand(k, 16);
            assert!(
                (ci[0] - w[0]).abs() < 1e-12 && (ci[1] - w[1]).abs() < 1e-12,
                "{what}: {ci:?} vs {w:?} by hand ({k} of 16)"
            );
            assert!(ci[0] <= p && p <= ci[1], "{p} {ci:?}");
        }
        let depths: Vec<f64> = rows
            .iter()
            .filter(|x| kept(x))
            .map(|x| x.max_wear_depth_um)
            .collect();
        for (got, q) in b
            .max_wear_depth_um_percentiles
            .iter()
            .zip([0.05, 0.5, 0.95])
        {
            let want = quantile_by_hand(depths.clone(), q);
            assert!(
                (got - want).abs() <= 1e-12 * want.abs(),
                "q {q}: {got} vs {want}"
            );
        }
    }
    assert_eq!(r.blocks[0].max_wear_depth_um_percentiles, [0.0; 3]);
    assert!(r.blocks[4].max_wear_depth_um_percentiles[1] > 0.1);
    assert_eq!(r.blocks[4].cycles, 1e7);
}

#[test]
fn bad_input_errors() {
    let e = Sample::parse("wear_coefficient=lognormal:5e-17:-0.5").unwrap_err();
    assert!(e.to_string().contains("SIGMA"), "{e}");
    let c = config();
    let dir = tempfile::tempdir().unwrap();
    let cpu = CpuBackend::new();
    let mut sp = spec(4);
    sp.samples = vec![Sample::parse("wear_cycles=uniform:1:2").unwrap()];
    let e = scenarios::run(&c, &sp, &cpu, dir.path(), None).unwrap_err();
    assert!(e.to_string().contains("--sample"), "{e}");
    let mut sp = spec(4);
    sp.samples = vec![Sample::parse("tip_relief_um=uniform:0:20").unwrap()];
    let e = scenarios::run(&c, &sp, &cpu, dir.path(), None).unwrap_err();
    assert!(
        e.to_string().contains("tip_relief_start_diameter_mm"),
        "{e}"
    );
    let mut sp = spec(0);
    sp.samples.clear();
    let e = scenarios::run(&c, &sp, &cpu, dir.path(), None).unwrap_err();
    assert!(e.to_string().contains("--scenarios"), "{e}");
    let mut sp = spec(2);
    sp.blocks = 0;
    let e = scenarios::run(&c, &sp, &cpu, dir.path(), None).unwrap_err();
    assert!(e.to_string().contains("--blocks"), "{e}");
}
