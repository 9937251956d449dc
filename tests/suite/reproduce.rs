//! `gearwear reproduce` end to end with coarse bifurcation diagrams (the physics, the eight
//! cases and every file are the same as the full run; only the diagrams have fewer values).

use gearwear::config::Config;
use gearwear::study::reproduce::{reproduce, ReproduceOptions};

#[test]
fn reproduce_writes_report_summary_and_the_eight_cases() {
    let dir = tempfile::tempdir().unwrap();
    let options = ReproduceOptions {
        out_dir: dir.path().to_path_buf(),
        wear_values: 11,
        omega_values: 11,
        bifurcation_periods: 700,
        bifurcation_transient: 500,
        ..ReproduceOptions::default()
    };
    let s = reproduce(&Config::default(), &options).unwrap();
    // Geometry: the study's contact ratio 2.23 (physics.md: 2.233).
    assert!((s.table1.contact_ratio - 2.233).abs() < 1e-3);
    assert_eq!(s.table2.rows.len(), 8);
    assert_eq!(s.table3.len(), 4);
    assert_eq!(s.cases.len(), 8);
    let names: Vec<&str> = s.cases.iter().map(|c| c.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "light_N0",
            "light_N2e6",
            "light_N6e6",
            "light_N1e7",
            "heavy_N0",
            "heavy_N2e6",
            "heavy_N6e6",
            "heavy_N1e7"
        ]
    );
    // The study's heavy-load narrative: periodic at every wear state, here period 1.
    for c in s.cases.iter().filter(|c| c.load == 0.08) {
        assert_eq!(
            c.class, "periodic-1",
            "{}: {}",
            c.name, c.classification.reason
        );
        assert!(c.agrees);
        assert_eq!(c.unchanged_at_2s, Some(true));
    }
    for c in &s.cases {
        for f in [
            "time_history.svg",
            "phase_portrait.svg",
            "poincare_map.svg",
            "spectrum.svg",
            "summary.json",
        ] {
            assert!(dir.path().join("cases").join(&c.name).join(f).is_file());
        }
    }
    // Beyond the study: both models at every wear state of both calibrations; unworn they are
    // the same physics (the pair-wise model on the exact per-pair curves, the study model on
    // its Fourier series) and must give the same class.
    let pw = &s.pairwise_dynamics;
    assert_eq!(pw.cases.len(), 16, "{:?}", pw.notes);
    for c in pw.cases.iter().filter(|c| c.cycles == 0.0) {
        assert_eq!(c.pairwise_class, c.study_class, "F_m = {}", c.load);
    }
    assert_eq!(pw.bifurcation_wear.len(), 2);
    for b in &pw.bifurcation_wear {
        assert!(dir.path().join(&b.plot).is_file());
    }
    // And with the bearings (multi-DOF model, issue 11): the eight cases beside the single-DOF
    // pair-wise model, the natural frequencies (three with the default bearings and no shafts),
    // the frequency sweeps of both models at both loads.
    let md = &s.mdof_dynamics;
    assert_eq!(md.cases.len(), 8);
    assert_eq!(md.natural_frequency_ratios.len(), 3);
    assert!(md
        .natural_frequency_ratios
        .iter()
        .all(|r| *r > 0.1 && *r < 3.0));
    assert_eq!(md.sweep_mdof.len(), 2);
    assert_eq!(md.sweep_pairwise.len(), 2);
    for b in md.sweep_mdof.iter().chain(&md.sweep_pairwise) {
        assert!(dir.path().join(&b.plot).is_file());
    }
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    for needle in [
        "Table 1",
        "Table 2",
        "Table 3",
        "eight dynamic cases",
        "Bifurcation",
        "light_N2e6",
    ] {
        assert!(report.contains(needle), "report.md lacks `{needle}`");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(dir.path().join("summary.json")).unwrap())
            .unwrap();
    assert_eq!(json["format"], gearwear::version::REPRODUCE_SUMMARY_FORMAT);
    assert_eq!(json["cases"].as_array().unwrap().len(), 8);
    assert!(json["findings"].as_array().unwrap().len() >= 5);
    for f in [
        "bifurcation_wear_cycles_light.svg",
        "bifurcation_wear_cycles_heavy.svg",
        "bifurcation_omega_light.svg",
        "bifurcation_omega_heavy.svg",
        "bifurcation_omega_zoom_light.svg",
        "table1.csv",
        "table2.csv",
        "table3.csv",
        "cases.csv",
        "ste_wear.csv",
        "ste_wear.svg",
    ] {
        let text = std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(!text.contains("NaN"), "{f}");
    }
    // Beyond the study: the STE against wear for both calibrations (physics.md §10).
    let b = &s.beyond_the_study;
    // By hand, ISO/TR 10064-2's minimum normal backlash at a_w = 91.498 mm, m = 3.25 mm:
    // (2/3) (0.06 + 0.0005 * 91.498 + 0.03 * 3.25) mm = 135.499 um, which with b = 0.5 is the
    // reference length.
    assert!((b.reference_length.reference_length_um - 135.50).abs() < 0.01);
    assert_eq!(b.calibrations.len(), 2);
    let k = &b.calibrations[0];
    assert_eq!(k.name, "stiffness");
    // The stiffness calibration is the default coefficient (stored to 7 digits).
    assert!((k.wear_coefficient_m2_per_n / 5.636551e-16 - 1.0).abs() < 1e-5);
    assert_eq!(k.states.len(), 4);
    // Unworn: about 1 um of STE; worn to 1e7 cycles: two orders of magnitude more.
    assert!(k.states[0].ste_peak_to_peak_um > 0.5 && k.states[0].ste_peak_to_peak_um < 1.5);
    assert!(k.states[3].ste_peak_to_peak_um > 100.0 * k.states[0].ste_peak_to_peak_um);
    let d = &b.calibrations[1];
    assert_eq!(d.name, "depth");
    // Not a number of this program: the depth calibration's target is the study's Table 2
    // (published), whose largest depth after 1e6 cycles is 70.1 um (driving gear, 0.45 rad);
    // the calibrated coefficient must reproduce it.
    let at_1e6 = d.implied[0].max_depth_um.unwrap();
    assert!((at_1e6[0].max(at_1e6[1]) - 70.1).abs() < 1e-4);
    let report = std::fs::read_to_string(dir.path().join("report.md")).unwrap();
    assert!(report.contains("## Beyond the study: wear as geometry"));
    // Beyond the study: the lubricated contact (issue 21). lambda falls with the oil
    // temperature (the viscosity falls); the lambda law never wears more on average than
    // Archard (k(lambda) <= k_w) and wears more the hotter the oil; where lambda <= lambda_1
    // on the whole path (here 100 degC: the section's own numbers say so) it is Archard's,
    // profile and dynamics bit for bit.
    let l = &s.lubricated;
    assert_eq!(l.temperatures.len(), 3);
    for w in l.temperatures.windows(2) {
        assert!(w[1].min_lambda < w[0].min_lambda && w[1].mean_lambda < w[0].mean_lambda);
    }
    let names: Vec<&str> = l.profiles.iter().map(|p| p.name.as_str()).collect();
    assert_eq!(
        names,
        [
            "unworn",
            "archard",
            "lambda 40 degC",
            "lambda 70 degC",
            "lambda 100 degC"
        ]
    );
    let mean = |p: &gearwear::study::lubricated_study::LubricatedProfile| {
        p.mean_depth_um[0] + p.mean_depth_um[1]
    };
    let arch = &l.profiles[1];
    for w in l.profiles[2..].windows(2) {
        assert!(mean(&w[0]) < mean(&w[1]), "{} vs {}", w[0].name, w[1].name);
    }
    assert!(mean(&l.profiles[4]) <= mean(arch));
    assert!(l.temperatures[2].max_lambda <= l.boundary_lambda);
    assert_eq!(l.profiles[4].profiles, arch.profiles);
    assert_eq!(l.profiles[4].dynamics, arch.dynamics);
    for p in &l.profiles {
        assert_eq!(p.dynamics.len(), 2, "{}", p.name);
    }
    assert!(report.contains("## Beyond the study: the lubricated contact"));
    for f in &l.plots {
        let text = std::fs::read_to_string(dir.path().join(f)).unwrap();
        assert!(!text.contains("NaN"), "{f}");
    }
    assert_eq!(l.plots.len(), 3);
    // Beyond the study: the two-level load spectrum (issue 22). The light load alone is the
    // dynamic wear section's light-load loop bit for bit (a one-bin duty cycle is the
    // constant-load loop); the spectrum has both loads' bins and shares of wear summing to 1.
    let dc = &s.duty_cycle;
    assert_eq!(dc.runs.len(), 3);
    let light = s
        .dynamic_wear
        .cases
        .iter()
        .find(|c| c.load == 0.04)
        .unwrap();
    assert_eq!(dc.runs[1].max_depth_um, light.max_depth_um[2]);
    assert_eq!(dc.runs[1].bins[0].class[1], light.class[1]);
    let sp = &dc.runs[0];
    assert_eq!(sp.bins.len(), 2);
    assert_eq!((sp.bins[0].load, sp.bins[1].load), (0.04, 0.08));
    let w: f64 = sp.bins.iter().map(|b| b.wear_share).sum();
    assert!((w - 1.0).abs() < 1e-12, "{w}");
    assert!(dc.interaction_relative.is_finite());
    assert!(report.contains("## Beyond the study: the pair under a two-level load spectrum"));
}
