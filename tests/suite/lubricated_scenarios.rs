//! Scenario ensembles with sampled lubrication and speed (`wear::scenarios` with `[wear] law =
//! "lambda"`): each scenario's wear follows its own oil film, bit for bit the single-pair loop
//! configured with its values; hotter oil wears more; a sampled speed scales omega; the
//! refusals name the input.

use gearwear::backend::CpuBackend;
use gearwear::config::{Config, WearLawName};
use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
use gearwear::ensemble::sample::Sample;
use gearwear::lubrication::LubricantConfig;
use gearwear::wear::dynamic::{block_settings, run_loop, ForceSource, LoopSpec, WearLoop};
use gearwear::wear::scenarios::{self, ScenarioSpec};

/// The study's pair with a mineral VG 220 oil at 60 degC and the lambda law; the law's table
/// spans lambda 0.01 to 100 so that every node is in its log-linear part (a thinner film
/// always means a larger coefficient).
fn lubricated() -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = 64;
    c.lubricant = Some(LubricantConfig {
        oil: Some("mineral-vg220".into()),
        oil_temperature_c: 60.0,
        ..LubricantConfig::default()
    });
    c.wear.law = WearLawName::Lambda;
    c.wear.wear_coefficient_m2_per_n = 5e-17;
    c.wear.lambda_table = Some(vec![[0.01, 5e-17], [100.0, 5e-19]]);
    c.validate().unwrap();
    c
}

fn spec(scenarios: usize, samples: &[&str]) -> ScenarioSpec {
    ScenarioSpec {
        scenarios,
        seed: 11,
        samples: samples.iter().map(|s| Sample::parse(s).unwrap()).collect(),
        cycles: 1e7,
        blocks: 3,
        params: TrajectoryParams {
            load: 0.08,
            ..TrajectoryParams::study_light_load()
        },
        psi_rad: 0.0,
        settings: IntegrationSettings {
            steps_per_period: 64,
            periods: 100,
            transient: 60,
            ..IntegrationSettings::default()
        },
        series_periods: 20,
        dynamic_factor_threshold: 2.0,
    }
}

/// The single-pair loop of config `c` with the trajectory parameters `p` (what `wear
/// --dynamic` runs).
fn single(c: &Config, sp: &ScenarioSpec, p: &TrajectoryParams) -> [Vec<f64>; 2] {
    let lp = WearLoop::new(c).unwrap();
    let one = run_loop(
        &lp,
        &LoopSpec {
            cycles: sp.cycles,
            blocks: sp.blocks,
            source: ForceSource::Dynamic,
            exact_every: 0,
        },
        p,
        sp.psi_rad,
        &block_settings(&sp.settings, sp.series_periods),
        c.wear.wear_coefficient_m2_per_n,
        &CpuBackend::new(),
    )
    .unwrap();
    [one.state.driving_depth_m, one.state.driven_depth_m]
}

/// (1) Each scenario of an ensemble with a sampled oil temperature ends with the profiles of
/// the single-pair loop whose `[lubricant] oil_temperature_c` is that scenario's, to the bit
/// (the same law built from the same numbers, the same arithmetic); (2) hotter oil, thinner
/// film, more wear: the wear grows strictly with the temperature; the inputs are columns of
/// `trajectories.csv`.
#[test]
fn sampled_oil_temperature_equals_single_pair_runs_and_hotter_wears_more() {
    let c = lubricated();
    let sp = spec(5, &["oil_temperature_c=uniform:40:100"]);
    let dir = tempfile::tempdir().unwrap();
    scenarios::run(&c, &sp, &CpuBackend::new(), dir.path(), None)
        .unwrap()
        .unwrap();
    let st = scenarios::load_state(dir.path()).unwrap().unwrap();
    let mut by_temperature = Vec::new();
    for i in 0..sp.scenarios {
        let t = st.scenarios[i].oil_temperature_c.unwrap();
        assert!((40.0..=100.0).contains(&t), "{t}");
        let mut ci = c.clone();
        ci.lubricant.as_mut().unwrap().oil_temperature_c = t;
        let [a, b] = single(&ci, &sp, &st.scenarios[i].params);
        assert_eq!(a, st.states[i].driving_depth_m, "scenario {i} at {t} degC");
        assert_eq!(b, st.states[i].driven_depth_m, "scenario {i} at {t} degC");
        let total: f64 = a.iter().chain(&b).sum();
        by_temperature.push((t, total));
    }
    by_temperature.sort_by(|x, y| x.0.total_cmp(&y.0));
    for w in by_temperature.windows(2) {
        assert!(
            w[1].1 > w[0].1,
            "more wear at {} than at {} degC: {w:?}",
            w[0].0,
            w[1].0
        );
    }
    // The hottest against the coldest: a clear effect, not rounding (the coefficient spans two
    // decades over lambda 0.01..100; 40 -> 100 degC thins a VG 220 film about 4x).
    let (lo, hi) = (by_temperature[0], by_temperature[by_temperature.len() - 1]);
    assert!(hi.1 > 1.1 * lo.1, "{lo:?} {hi:?}");
    let csv = std::fs::read_to_string(dir.path().join("trajectories.csv")).unwrap();
    let header: Vec<&str> = csv.lines().next().unwrap().split(',').collect();
    assert_eq!(header.last(), Some(&"oil_temperature_c"), "{header:?}");
    let row: Vec<&str> = csv.lines().nth(1).unwrap().split(',').collect();
    let t0: f64 = row.last().unwrap().parse().unwrap();
    assert_eq!(t0, st.scenarios[0].oil_temperature_c.unwrap());
}

/// (3) A sampled speed sets omega = w_h x speed / the configured speed (the mesh frequency is
/// proportional to the speed, the natural frequency is not), and the scenario equals the
/// single-pair loop at that speed and omega, to the bit.
#[test]
fn sampled_speed_scales_omega_and_equals_single_pair_runs() {
    let c = lubricated();
    let sp = spec(2, &["driven_speed_rpm=uniform:300:900"]);
    let lp = WearLoop::new(&c).unwrap();
    sp.validate(&lp).unwrap();
    for i in 0..8 {
        let s = sp.scenario(&c, i).unwrap();
        let rpm = s.driven_speed_rpm.unwrap();
        assert!((300.0..=900.0).contains(&rpm));
        let want = sp.params.omega * rpm / c.operating.driven_speed_rpm;
        assert!(
            (s.params.omega - want).abs() <= 1e-15 * want,
            "{} {want}",
            s.params.omega
        );
    }
    let dir = tempfile::tempdir().unwrap();
    scenarios::run(&c, &sp, &CpuBackend::new(), dir.path(), None)
        .unwrap()
        .unwrap();
    let st = scenarios::load_state(dir.path()).unwrap().unwrap();
    for i in 0..sp.scenarios {
        let sc = &st.scenarios[i];
        let mut ci = c.clone();
        ci.operating.driven_speed_rpm = sc.driven_speed_rpm.unwrap();
        let [a, b] = single(&ci, &sp, &sc.params);
        assert_eq!(a, st.states[i].driving_depth_m, "scenario {i}");
        assert_eq!(b, st.states[i].driven_depth_m, "scenario {i}");
    }
}

/// (5) `viscosity_grade` is drawn from its `choice:` list only, every grade about equally often;
/// the scenario's oil is the built-in one of that grade.
#[test]
fn viscosity_grade_draws_only_the_listed_grades() {
    let c = lubricated();
    let sp = spec(400, &["viscosity_grade=choice:100:150:220:320"]);
    sp.validate(&WearLoop::new(&c).unwrap()).unwrap();
    let mut counts = [0usize; 4];
    for i in 0..sp.scenarios {
        let s = sp.scenario(&c, i).unwrap();
        let vg = s.viscosity_grade.unwrap();
        let k = [100, 150, 220, 320].iter().position(|&g| g == vg).unwrap();
        counts[k] += 1;
        if i < 4 {
            let l = s.config(&c).unwrap().lubricant.unwrap();
            let oil = gearwear::lubrication::Oil::from_config(&l).unwrap();
            assert_eq!(oil.name, format!("mineral-vg{vg}"));
        }
    }
    // 100 expected per grade, binomial sd sqrt(400 x 0.25 x 0.75) = 8.7: within 4 sd.
    for n in counts {
        assert!((65..=135).contains(&n), "{counts:?}");
    }
}

fn refused(c: &Config, samples: &[&str]) -> String {
    let sp = spec(4, samples);
    let lp = WearLoop::new(c).unwrap();
    match sp.validate(&lp) {
        Err(e) => e.to_string(),
        Ok(()) => (0..4)
            .map(|i| sp.scenario(c, i))
            .find_map(|r| r.err())
            .expect("refused")
            .to_string(),
    }
}

/// (4) The refusals: lubrication inputs without the lambda law; speed with omega; draws out
/// of the configuration's range (naming the scenario); grades that are not ISO 3448 or not
/// in the built-in table; a non-`choice` grade; an oil given by its viscosities.
#[test]
fn refusals_name_the_input() {
    let archard = {
        let mut c = Config::default();
        c.stiffness.samples_per_period = 64;
        c
    };
    for s in [
        "oil_temperature_c=uniform:40:80",
        "roughness_ra_um=uniform:0.2:0.6",
        "viscosity_grade=choice:150:220",
    ] {
        let e = refused(&archard, &[s]);
        let name = s.split('=').next().unwrap();
        assert!(e.contains(name) && e.contains("law = \"lambda\""), "{e}");
    }
    let c = lubricated();
    let e = refused(
        &c,
        &["omega=uniform:1:2", "driven_speed_rpm=uniform:300:900"],
    );
    assert!(e.contains("driven_speed_rpm") && e.contains("omega"), "{e}");
    // Below the mineral oil's pour point (-9 degC).
    let e = refused(&c, &["oil_temperature_c=uniform:-50:-40"]);
    assert!(
        e.contains("oil_temperature_c (scenario 0)")
            && e.contains("pour point")
            && e.contains("-4"),
        "{e}"
    );
    // A normal's tail is not truncated: the first scenario outside is named.
    let e = refused(&c, &["oil_temperature_c=normal:190:40"]);
    assert!(
        e.contains("oil_temperature_c (scenario") && e.contains("200"),
        "{e}"
    );
    let e = refused(&c, &["roughness_ra_um=uniform:0:0"]);
    assert!(
        e.contains("roughness_ra_um (scenario 0)`: 0 ") && e.contains("(0, 10]"),
        "{e}"
    );
    let e = refused(&c, &["driven_speed_rpm=uniform:0:0"]);
    assert!(
        e.contains("driven_speed_rpm (scenario 0)") && e.contains("[1e-6, 1e6]"),
        "{e}"
    );
    // ISO 3448 knows 460, the built-in mineral table does not.
    let e = refused(&c, &["viscosity_grade=choice:220:460"]);
    assert!(
        e.contains("viscosity_grade") && e.contains("460") && e.contains("built-in"),
        "{e}"
    );
    for (text, needle) in [
        ("viscosity_grade=uniform:100:320", "discrete"),
        ("viscosity_grade=choice:100:200", "ISO 3448"),
        ("viscosity_grade=choice:", "1 to 64 values"),
    ] {
        let e = Sample::parse(text).unwrap_err().to_string();
        assert!(
            e.contains("viscosity_grade") && e.contains(needle),
            "{text}: {e}"
        );
    }
    let mut user_oil = c.clone();
    let l = user_oil.lubricant.as_mut().unwrap();
    (l.oil, l.nu40_mm2_s, l.nu100_mm2_s) = (None, Some(200.0), Some(18.0));
    let e = refused(&user_oil, &["viscosity_grade=choice:150:220"]);
    assert!(
        e.contains("viscosity_grade") && e.contains("nu40_mm2_s"),
        "{e}"
    );
    // The parameter table's widest oil temperature is the lubricant's upper limit.
    assert_eq!(
        gearwear::config::param::Param::OilTemperatureC.domain().1,
        gearwear::lubrication::config::MAX_OIL_TEMPERATURE_C
    );
    // `gearwear ensemble` has no lubricated contact: its sweeps refuse the scenario inputs.
    let e = gearwear::ensemble::sweep::Sweep::parse("oil_temperature_c=40:80:3")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("oil_temperature_c") && e.contains("--scenarios"),
        "{e}"
    );
}

/// Every file under `d` but the bookkeeping (the lock, the record of the directory's own
/// files), with its bytes, sorted by path.
fn snapshot(d: &std::path::Path) -> Vec<(String, Vec<u8>)> {
    let mut v = Vec::new();
    let mut stack = vec![d.to_path_buf()];
    while let Some(p) = stack.pop() {
        for e in std::fs::read_dir(&p).unwrap() {
            let e = e.unwrap().path();
            if e.is_dir() {
                stack.push(e);
            } else {
                let rel = e.strip_prefix(d).unwrap().to_string_lossy().into_owned();
                if rel != ".gearwear.lock" && rel != ".gearwear-outputs.json" {
                    v.push((rel, std::fs::read(&e).unwrap()));
                }
            }
        }
    }
    v.sort();
    v
}

/// The adaptive lockstep ensemble (the default of `--scenarios`) with sampled oil
/// temperature, roughness and speed: each scenario is the single-pair adaptive loop of its own
/// configuration, bit for bit; its two shards merged are the unsharded run byte for byte.
#[test]
fn adaptive_lubricated_scenarios_equal_single_pair_runs_and_merge() {
    use gearwear::ensemble::shard::Shard;
    use gearwear::wear::dynamic::adaptive::{run_adaptive, AdaptiveSpec};
    use gearwear::wear::scenarios::adaptive::{self, AdaptiveScenarioSpec};
    let c = lubricated();
    let mut base = spec(
        3,
        &[
            "oil_temperature_c=uniform:40:100",
            "roughness_ra_um=lognormal:0.4:0.3",
            "driven_speed_rpm=uniform:400:800",
        ],
    );
    base.cycles = 3e5;
    base.params.load = 0.04;
    let sp = AdaptiveScenarioSpec::of(&base, AdaptiveSpec::new(0.05, 0.05).unwrap()).unwrap();
    let cpu = CpuBackend::new();
    let whole = tempfile::tempdir().unwrap();
    adaptive::run_shard(&c, &sp, Shard::WHOLE, &cpu, whole.path(), None)
        .unwrap()
        .unwrap();
    let st = adaptive::read_state(whole.path()).unwrap().unwrap();
    let a = AdaptiveSpec::new(sp.wear_tol, sp.regime_resolution).unwrap();
    for i in 0..sp.scenarios {
        let s = &st.scenarios[i];
        let mut ci = c.clone();
        ci.lubricant.as_mut().unwrap().oil_temperature_c = s.oil_temperature_c.unwrap();
        ci.gear.driving.roughness_ra_um = s.roughness_ra_um;
        ci.gear.driven.roughness_ra_um = s.roughness_ra_um;
        ci.operating.driven_speed_rpm = s.driven_speed_rpm.unwrap();
        let one = run_adaptive(
            &WearLoop::new(&ci).unwrap(),
            sp.cycles,
            ForceSource::Dynamic,
            a,
            0,
            &s.params,
            sp.psi_rad,
            &block_settings(&sp.settings, sp.series_periods),
            s.wear_coefficient_m2_per_n,
            &cpu,
        )
        .unwrap();
        assert_eq!(one.state, st.machines[i].state, "scenario {i}");
        assert_eq!(one.blocks, st.records[i], "scenario {i}");
    }
    assert_ne!(st.machines[0].state, st.machines[1].state);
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
    adaptive::merge(&dirs, &out, false).unwrap();
    assert_eq!(snapshot(whole.path()), snapshot(&out));
    let csv = std::fs::read_to_string(out.join("trajectories.csv")).unwrap();
    assert!(
        csv.lines()
            .next()
            .unwrap()
            .ends_with(",oil_temperature_c,roughness_ra_um,driven_speed_rpm"),
        "{}",
        csv.lines().next().unwrap()
    );
}

/// Uniform blocks: a lubricated run stopped after a block resumes to the uninterrupted files,
/// and its shards merge to them, byte for byte.
#[test]
fn uniform_lubricated_resume_and_merge_are_byte_identical() {
    use gearwear::ensemble::shard::Shard;
    let c = lubricated();
    let sp = spec(
        3,
        &[
            "viscosity_grade=choice:150:220:320",
            "oil_temperature_c=normal:70:5",
        ],
    );
    let cpu = CpuBackend::new();
    let whole = tempfile::tempdir().unwrap();
    scenarios::run(&c, &sp, &cpu, whole.path(), None)
        .unwrap()
        .unwrap();
    let parts = tempfile::tempdir().unwrap();
    assert!(scenarios::run(&c, &sp, &cpu, parts.path(), Some(1))
        .unwrap()
        .is_none());
    scenarios::run(&c, &sp, &cpu, parts.path(), None)
        .unwrap()
        .unwrap();
    // Every file but summary.json, which records the blocks taken from the checkpoint.
    let results = |d: &std::path::Path| {
        let mut v = snapshot(d);
        v.retain(|f| f.0 != "summary.json");
        v
    };
    let (a, b) = (results(whole.path()), results(parts.path()));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(x == y, "{} differs after the resume", x.0);
    }
    let root = tempfile::tempdir().unwrap();
    let mut dirs = Vec::new();
    for i in [0, 1] {
        let d = root.path().join(format!("s{i}"));
        let sh = Shard::new(i, 2, "--shard").unwrap();
        scenarios::run_shard(&c, &sp, sh, &cpu, &d, None)
            .unwrap()
            .unwrap();
        dirs.push(d);
    }
    let out = root.path().join("merged");
    scenarios::merge(&dirs, &out, false).unwrap();
    let (a, b) = (snapshot(whole.path()), snapshot(&out));
    assert_eq!(a.len(), b.len());
    for (x, y) in a.iter().zip(&b) {
        assert!(x == y, "{} differs after the merge", x.0);
    }
}

/// `roughness_ra_um` sets Ra of both flanks and each flank's Rq keeps its configured ratio
/// (here driving Rq/Ra = 1.6 given, driven `sqrt(pi/2)` by default), so the composite
/// roughness is `Ra sqrt(1.6^2 + pi/2)` (to 1e-15 relative); a rougher flank has a thinner
/// lambda and wears more (monotone over the scenarios).
#[test]
fn sampled_roughness_sets_ra_of_both_flanks_and_rougher_wears_more() {
    let mut c = lubricated();
    c.gear.driving.roughness_ra_um = Some(0.5);
    c.gear.driving.roughness_rq_um = Some(0.8);
    c.validate().unwrap();
    let sp = spec(4, &["roughness_ra_um=uniform:0.2:1.0"]);
    for i in 0..4 {
        let s = sp.scenario(&c, i).unwrap();
        let ra = s.roughness_ra_um.unwrap();
        let ci = s.config(&c).unwrap();
        assert_eq!(ci.gear.driving.roughness_ra_um, Some(ra));
        assert_eq!(ci.gear.driven.roughness_ra_um, Some(ra));
        assert_eq!(ci.gear.driven.roughness_rq_um, None);
        let l = gearwear::lubrication::Lubrication::from_config(&ci)
            .unwrap()
            .unwrap();
        let want = 1e-6 * ra * (1.6f64.powi(2) + std::f64::consts::FRAC_PI_2).sqrt();
        assert!(
            (l.composite_roughness_m / want - 1.0).abs() < 1e-15,
            "{} {want}",
            l.composite_roughness_m
        );
    }
    let dir = tempfile::tempdir().unwrap();
    scenarios::run(&c, &sp, &CpuBackend::new(), dir.path(), None)
        .unwrap()
        .unwrap();
    let st = scenarios::load_state(dir.path()).unwrap().unwrap();
    let mut w: Vec<(f64, f64)> = (0..sp.scenarios)
        .map(|i| {
            let d = &st.states[i];
            (
                st.scenarios[i].roughness_ra_um.unwrap(),
                d.driving_depth_m.iter().chain(&d.driven_depth_m).sum(),
            )
        })
        .collect();
    w.sort_by(|x, y| x.0.total_cmp(&y.0));
    for p in w.windows(2) {
        assert!(p[1].1 > p[0].1, "{w:?}");
    }
}

/// A sampled torque reaches the lambda law too (its load `share x force_scale x F_n` thins the
/// film): each scenario ends with the profiles of the single-pair loop configured with that
/// torque and run with the scenario's own dynamics (its scaled `load`), to 1e-12 of the largest
/// depth (the same arithmetic but for the normal force's rounding: `F_n(T0) T / T0` against
/// `F_n(T)`). The same runs under Archard's law differ from the lambda law's, so the law is
/// seen (the coefficient spans two decades over the table's lambda range).
#[test]
fn sampled_torque_feeds_the_lambda_law() {
    let c = lubricated();
    let sp = spec(3, &["torque_nm=uniform:30:90"]);
    let dir = tempfile::tempdir().unwrap();
    scenarios::run(&c, &sp, &CpuBackend::new(), dir.path(), None)
        .unwrap()
        .unwrap();
    let st = scenarios::load_state(dir.path()).unwrap().unwrap();
    for i in 0..sp.scenarios {
        let sc = &st.scenarios[i];
        let torque_nm = c.operating.torque_nm * sc.force_scale;
        assert!((30.0..=90.0).contains(&torque_nm), "{torque_nm}");
        let mut ci = c.clone();
        ci.operating.torque_nm = torque_nm;
        let [a, b] = single(&ci, &sp, &sc.params);
        let got: Vec<f64> = st.states[i]
            .driving_depth_m
            .iter()
            .chain(&st.states[i].driven_depth_m)
            .copied()
            .collect();
        let want: Vec<f64> = a.iter().chain(&b).copied().collect();
        let scale = want.iter().copied().fold(0.0, f64::max);
        let diff = got
            .iter()
            .zip(&want)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            diff <= 1e-12 * scale,
            "scenario {i} at {torque_nm} N m: {diff:e} of {scale:e}"
        );
        let mut archard = ci.clone();
        archard.wear.law = WearLawName::Archard;
        let [aa, ab] = single(&archard, &sp, &sc.params);
        let other: f64 = aa.iter().chain(&ab).copied().fold(0.0, f64::max);
        assert!(
            (other - scale).abs() > 1e-3 * scale,
            "{other:e} vs {scale:e}"
        );
    }
}
