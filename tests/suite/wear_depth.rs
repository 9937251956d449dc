//! The wear coefficient calibrated to a depth, what a coefficient implies, and the study's
//! Tables 2/3 computed once for `wear` and `reproduce`.

use gearwear::config::Config;
use gearwear::wear::depth::{implications, mean_depths_m, run_to_severity, state_depth_m};
use gearwear::wear::{
    calibrate_depth, depth_at_severity, study_tables, worn, DepthMeasure, STUDY_TABLE3,
};

fn quick() -> Config {
    let mut c = Config::default();
    c.wear.steps = 10;
    c.stiffness.samples_per_period = 128;
    c
}

#[test]
fn calibrate_depth_reproduces_its_target() {
    let c = quick();
    for (target_um, n, measure) in [
        (70.1, 1e6, DepthMeasure::Max),
        (20.0, 1e6, DepthMeasure::Mean),
        (5.0, 3e5, DepthMeasure::Max),
    ] {
        let cal = calibrate_depth(&c, target_um, n, measure).unwrap();
        assert!(
            (cal.depth_um / target_um - 1.0).abs() < 1e-7,
            "{measure}: {}",
            cal.depth_um
        );
        // Rerun independently with the coefficient found.
        let sev = cal.wear_coefficient_m2_per_n * n;
        let d = depth_at_severity(&c, sev, measure).unwrap();
        assert!((d * 1e6 / target_um - 1.0).abs() < 1e-7, "{measure}: {d}");
        assert!(cal.iterations <= 20, "{} runs", cal.iterations);
    }
}

#[test]
fn depth_measures_by_hand_and_bad_input() {
    let c = quick();
    let run = run_to_severity(&c, 5e-10).unwrap();
    let st = run.state();
    let max = st
        .driving_depth_m
        .iter()
        .chain(&st.driven_depth_m)
        .copied()
        .fold(0.0, f64::max);
    assert_eq!(state_depth_m(st, DepthMeasure::Max), max);
    // The mean of both flanks' trapezoidal means over the path of contact.
    let g = st.positions_m[st.positions_m.len() - 1] - st.positions_m[0];
    let trap = |d: &[f64]| -> f64 {
        (1..d.len())
            .map(|i| 0.5 * (d[i] + d[i - 1]) * (st.positions_m[i] - st.positions_m[i - 1]))
            .sum::<f64>()
            / g
    };
    let m = mean_depths_m(st);
    assert!((m[0] - trap(&st.driving_depth_m)).abs() < 1e-18);
    assert!((state_depth_m(st, DepthMeasure::Mean) - 0.5 * (m[0] + m[1])).abs() < 1e-18);
    for (um, n) in [
        (0.0, 1e6),
        (-1.0, 1e6),
        (f64::NAN, 1e6),
        (10.0, 0.0),
        (10.0, -1.0),
    ] {
        assert!(calibrate_depth(&c, um, n, DepthMeasure::Max).is_err());
    }
    // A depth that wears a tooth through first is a clear error.
    let e = calibrate_depth(&c, 4000.0, 1e6, DepthMeasure::Max)
        .unwrap_err()
        .to_string();
    assert!(e.contains("wears through"), "{e}");
}

#[test]
fn implications_of_the_stiffness_calibration() {
    let c = quick();
    let v = implications(&c, &[1e7]);
    let i = &v[0];
    // The study's calibration: 1.26 % at 1e7 cycles, and hundreds of um at the driven root.
    assert!((i.reduction_percent.unwrap() - 1.26).abs() < 0.02);
    assert!(i.max_depth_um.unwrap()[1] > 500.0);
    // Four times the coefficient wears the driven root through before 1e7 cycles.
    let mut c3 = c.clone();
    c3.wear.wear_coefficient_m2_per_n *= 4.0;
    let v = implications(&c3, &[1e7]);
    assert!(v[0].reduction_percent.is_none());
    assert!(v[0].note.as_deref().unwrap_or("").contains("worn"));
}

#[test]
fn study_tables_use_the_exact_path() {
    let c = quick();
    let t = study_tables(&c).unwrap();
    assert_eq!(t.table3.len(), STUDY_TABLE3.len());
    for (row, (n, ns)) in t.table3.iter().zip(&t.states) {
        assert_eq!(row.cycles, *n);
        if *n > 0.0 {
            let w = worn(&c, *n).unwrap();
            assert_eq!(w.reduction_percent, row.percent);
            assert_eq!(&w, ns);
        }
        assert!((row.difference_points - (row.percent - row.study_percent)).abs() < 1e-15);
    }
    assert_eq!(t.table2.rows.len(), 8);
    // Zero wear at the pitch point's neighbourhood is far below the study's 18 um there.
    let near_pitch = t
        .table2
        .rows
        .iter()
        .find(|r| (r.pressure_angle_rad - 0.30).abs() < 1e-12)
        .unwrap();
    assert!(near_pitch.driving_um.unwrap() < 5.0);
}
