//! Archard wear by single-point observation (physics.md §4): zero at the pitch point, growing
//! toward tip and root, the two gears' ratio, severity scaling, the calibration and the
//! study's Table 3, and the fast severity table.

use gearwear::config::{Config, CALIBRATED_WEAR_COEFFICIENT_M2_PER_N};
use gearwear::gear::GearPair;
use gearwear::wear::{
    calibrate, per_pass_depth, reduction_at_severity, run_history, severity, worn, WearRun,
    WearStiffnessTable,
};

/// The severity of the study's 1e7 cycles at the calibrated coefficient.
fn sev_1e7() -> f64 {
    severity(CALIBRATED_WEAR_COEFFICIENT_M2_PER_N, 1e7)
}

#[test]
fn wear_is_zero_at_the_pitch_point_and_grows_toward_tip_and_root() {
    let c = Config::default();
    let mut run = WearRun::new(&c).unwrap();
    run.advance_to(0.1 * sev_1e7(), 0.1 * sev_1e7() / 5.0);
    let p = run.pair().clone();
    let sp = p.pitch_point_position_m();
    let st = run.state();
    let kp = st
        .positions_m
        .iter()
        .position(|&s| s == sp)
        .expect("the pitch point is a node");
    assert_eq!(st.driving_depth_m[kp], 0.0);
    assert_eq!(st.driven_depth_m[kp], 0.0);
    assert_eq!(per_pass_depth(&p, sp, 0.5), (0.0, 0.0));
    // Away from the pitch point the depth grows toward the tip and the root of each gear
    // within each zone of constant pair count (the load steps where the count changes, so a
    // tip entering the three-pair zone wears less than the two-pair zone before it).
    let n = st.positions_m.len();
    let count = |s: f64| {
        (-3i32..=3)
            .filter(|j| {
                let x = s + *j as f64 * p.base_pitch_m;
                (0.0..p.contact_length_m).contains(&x)
            })
            .count()
    };
    let mut checked = 0;
    for d in [&st.driving_depth_m, &st.driven_depth_m] {
        for (k, v) in d.iter().enumerate() {
            if k != kp {
                assert!(*v > 0.0, "{k}");
            }
        }
        for k in 0..n - 1 {
            let (s0, s1) = (st.positions_m[k], st.positions_m[k + 1]);
            // Only in the two-pair zones: in the three-pair zones the load share of a pair
            // near its tip falls faster than its sliding grows.
            if count(s0) != 2 || count(s1) != 2 || s1 == p.contact_length_m {
                continue;
            }
            if s1 <= sp {
                assert!(d[k] > d[k + 1], "root side, node {k}");
            } else if s0 >= sp {
                assert!(d[k + 1] > d[k], "tip side, node {k}");
            }
            checked += 1;
        }
    }
    assert!(checked > 1500, "{checked}");
    // The Archard factor per unit load |u1 - u2| / u_i itself grows monotonically from the
    // pitch point to both ends of the path of contact, on both gears.
    let unit = |s: f64| per_pass_depth(&p, s, 1.0);
    for k in 0..n - 1 {
        let (s0, s1) = (st.positions_m[k], st.positions_m[k + 1]);
        let (a, b) = (unit(s0), unit(s1));
        if s1 <= sp {
            assert!(a.0 > b.0 && a.1 > b.1);
        } else if s0 >= sp {
            assert!(b.0 > a.0 && b.1 > a.1);
        }
    }
    // Worst on the driven gear's root (largest specific sliding), at the end of contact.
    let w = run.tooth_wear();
    assert_eq!(w[1].max_depth_m(), st.driven_depth_m[n - 1]);
    assert_eq!(w[0].max_depth_m(), st.driving_depth_m[0]);
}

#[test]
fn wear_ratio_is_the_inverse_ratio_of_surface_speeds() {
    let p = GearPair::new(&Config::default()).unwrap();
    let w1 = p.driving_speed_rad_s();
    let w2 = p.driven_speed_rad_s;
    for s in [
        0.0,
        1e-3,
        0.3 * p.contact_length_m,
        0.8 * p.contact_length_m,
        p.contact_length_m,
    ] {
        let (h1, h2) = per_pass_depth(&p, s, 0.4);
        let (r1, r2) = p.rolls_at(s);
        let (u1, u2) = (w1 * r1, w2 * r2);
        assert!((h1 / h2 - u2 / u1).abs() < 1e-12 * (u2 / u1), "{s}");
        // Archard per pass: k_w w |u1 - u2| / u_i with w = F share / L.
        let w = 0.4 * p.normal_force_n / p.face_width_m;
        assert!((h1 - w * (u1 - u2).abs() / u1).abs() <= 1e-9 * h1.max(1e-30));
    }
    // In the run, a driving tooth sees z2/z1 of the driven tooth's passes.
    let c = Config::default();
    let run = WearRun::new(&c).unwrap();
    let (r1, r2) = run.rates();
    let st = run.state();
    for k in [3usize, 100, 400] {
        // (grid nodes before the pitch point, where node and grid indices coincide)
        let s = st.positions_m[k];
        let (h1, h2) = per_pass_depth(&p, s, run.curve().load_share(k));
        let z = p.driven.teeth as f64 / p.driving.teeth as f64;
        assert!((r1[k] - z * h1).abs() < 1e-12 * r1[k]);
        assert!((r2[k] - h2).abs() < 1e-12 * r2[k]);
    }
}

#[test]
fn worn_state_depends_only_on_the_severity() {
    let mut c1 = Config::default();
    c1.wear.wear_coefficient_m2_per_n = 2.0 * CALIBRATED_WEAR_COEFFICIENT_M2_PER_N;
    c1.wear.steps = 10;
    let mut c2 = c1.clone();
    c2.wear.wear_coefficient_m2_per_n = CALIBRATED_WEAR_COEFFICIENT_M2_PER_N;
    c2.operating.driven_speed_rpm = 3000.0; // speed does not enter the wear per cycle
    let a = worn(&c1, 2.5e6).unwrap();
    let b = worn(&c2, 5e6).unwrap();
    for (x, y) in a.kbar_samples.iter().zip(&b.kbar_samples) {
        assert!((x - y).abs() < 1e-12);
    }
    assert!(a.reduction_percent > 0.0);
    // Unworn at zero cycles or zero coefficient.
    assert_eq!(worn(&c1, 0.0).unwrap().reduction_percent, 0.0);
    assert!(worn(&c1, -1.0).is_err());
    assert!(worn(&c1, f64::NAN).is_err());
}

/// The stiffness loss at 2e6 and 6e6 cycles of the default configuration, %.
fn predictions_2e6_6e6() -> [f64; 2] {
    static R: std::sync::OnceLock<[f64; 2]> = std::sync::OnceLock::new();
    *R.get_or_init(|| {
        let c = Config::default();
        [0.2, 0.6].map(|f| reduction_at_severity(&c, f * sev_1e7()).unwrap())
    })
}

#[test]
fn calibration_reproduces_the_default_and_predicts_table3() {
    // The default coefficient was found by this calibration (1.26 % at 1e7 cycles, the study's
    // Table 3); recalibrating must give it back to 1e-5 (it is stored to 7 digits).
    let c = Config::default();
    let cal = calibrate(&c, 1.26, 1e7).unwrap();
    let rel = cal.wear_coefficient_m2_per_n / CALIBRATED_WEAR_COEFFICIENT_M2_PER_N - 1.0;
    assert!(
        rel.abs() < 1e-5,
        "recalibrated {:e}",
        cal.wear_coefficient_m2_per_n
    );
    assert!((cal.reduction_percent - 1.26).abs() < 1e-6);
    // Predictions at 2e6 and 6e6 cycles against the study's published Table 3, 0.23 % and
    // 0.72 % (issue 2 asks for 15 %). The program's own values are pinned in
    // `regression_wear_predictions_at_2e6_and_6e6_cycles`.
    // (At the stored coefficient's severity, which equals the recalibrated one to 1e-5 as
    // asserted above; computed once for this test and the regression pin.)
    let [r2, r6] = predictions_2e6_6e6();
    assert!((r2 / 0.23 - 1.0).abs() < 0.15, "{r2}");
    assert!((r6 / 0.72 - 1.0).abs() < 0.15, "{r6}");
    // Profile updates barely matter (the load sharing changes little): 5 vs 50 updates.
    let mut c5 = c.clone();
    c5.wear.steps = 5;
    let r5 = reduction_at_severity(&c5, cal.severity_m2_per_n).unwrap();
    assert!((r5 - 1.26).abs() < 2e-3, "{r5}");
    assert!(calibrate(&c, -1.0, 1e7).is_err());
    assert!(calibrate(&c, 1.26, 0.0).is_err());
}

/// A regression pin, not a physics check: the stiffness loss this model predicted at 2e6 and
/// 6e6 cycles when it was last reviewed (0.2281 % and 0.7166 %, to 5e-4). The physics beside it
/// is the comparison with the study's published Table 3 (within 15 %, in
/// `calibration_reproduces_the_default_and_predicts_table3`).
#[test]
fn regression_wear_predictions_at_2e6_and_6e6_cycles() {
    let [r2, r6] = predictions_2e6_6e6();
    assert!(
        (r2 - 0.2281).abs() < 5e-4 && (r6 - 0.7166).abs() < 5e-4,
        "{r2} {r6}"
    );
}

#[test]
fn history_reports_at_the_requested_cycles() {
    let mut c = Config::default();
    c.wear.steps = 10;
    let h = run_history(&c, 1e7, 10, &[2e6, 6e6, 2.5e6]).unwrap();
    let cycles: Vec<f64> = h.snapshots.iter().map(|s| s.cycles).collect();
    assert_eq!(cycles, vec![2e6, 2.5e6, 6e6, 1e7]);
    let red: Vec<f64> = h
        .snapshots
        .iter()
        .map(|s| s.stiffness.reduction_percent)
        .collect();
    assert!(red.windows(2).all(|w| w[1] > w[0]));
    assert!((red[3] - 1.26).abs() < 2e-3);
    assert!(run_history(&c, 1e7, 10, &[2e7]).is_err());
    assert!(run_history(&c, 1e7, 0, &[]).is_err());
}

#[test]
fn severity_table_interpolates_within_its_stated_error() {
    let c = Config::default();
    let max = 1.2 * sev_1e7();
    let t = WearStiffnessTable::build(&c, max, 64).unwrap();
    assert_eq!(t.max_severity(), max);
    assert_eq!(t.levels().len(), 64);
    // The stated error is small against the stiffness change it interpolates.
    let full = &t.levels()[63];
    let change = full
        .kbar_samples
        .iter()
        .zip(&t.levels()[0].kbar_samples)
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    assert!(
        t.max_error() < 0.05 * change,
        "{} vs {}",
        t.max_error(),
        change
    );
    assert!(t.max_error() < 1e-3);
    // Against the exact path at two severities between levels.
    for f in [0.37, 0.81] {
        let s = f * max;
        let a = t.at(s).unwrap();
        let b = gearwear::wear::worn_at_severity(&c, s).unwrap();
        let e = a
            .kbar_samples
            .iter()
            .zip(&b.kbar_samples)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            e <= 2.0 * t.max_error() + 1e-9,
            "{f}: {e} vs {}",
            t.max_error()
        );
        assert!((a.reduction_percent - b.reduction_percent).abs() < 0.01);
    }
    assert_eq!(t.at(0.0).unwrap().reduction_percent, 0.0);
    assert!(t.at(-1e-12).is_err());
    assert!(t.at(1.01 * max).is_err());
    assert!(t.at(f64::NAN).is_err());
    assert!(WearStiffnessTable::build(&c, 0.0, 64).is_err());
    assert!(WearStiffnessTable::build(&c, max, 1).is_err());
}

/// The study's Table 2 depths (said to be after 1e6 cycles) put into the stiffness model
/// (computed once for the two tests that read it).
fn table2_reduction_percent() -> f64 {
    static R: std::sync::OnceLock<f64> = std::sync::OnceLock::new();
    *R.get_or_init(|| {
        let c = Config::default();
        let p = GearPair::new(&c).unwrap();
        let t2 = gearwear::wear::study_table2_profiles(&p);
        gearwear::wear::reduction_for_profiles(&c, [&t2[0], &t2[1]]).unwrap()
    })
}

#[test]
fn study_table2_is_inconsistent_with_table3_in_this_model() {
    // The claim, against the study's published numbers: Table 3's losses 0, 0.23, 0.72 and
    // 1.26 % at 0, 2e6, 6e6 and 1e7 cycles have rising slopes (0.115, 0.1225, 0.135 % per 1e6),
    // so at 1e6 cycles the loss is at most 0.23 / 2 = 0.115 %; Table 2's depths give more than
    // four times that in this model. See docs/physics.md.
    let r = table2_reduction_percent();
    assert!(r > 4.0 * 0.23 / 2.0, "{r}");
}

/// A regression pin, not a physics check: the 0.521 % this model gave for Table 2's depths when
/// it was last reviewed, to 0.005; the physics claim is the test above.
#[test]
fn regression_study_table2_reduction() {
    let r = table2_reduction_percent();
    assert!((r - 0.521).abs() < 0.005, "{r}");
}

#[test]
fn wearing_a_tooth_through_is_an_error() {
    // 30 times the study's 1e7-cycle severity removes more than the driven root's 2.8 mm half
    // thickness: the model no longer applies and says so.
    let mut c = Config::default();
    c.wear.steps = 5;
    let e = gearwear::wear::worn_at_severity(&c, 30.0 * sev_1e7()).unwrap_err();
    assert!(
        e.to_string().contains("worn the driven tooth through"),
        "{e}"
    );
}

#[test]
fn hertz_contact_and_archard_per_pass_agree() {
    // k_w p s_i with the Hertz half width equals the closed form k_w w |u1 - u2| / u_i.
    let p = GearPair::new(&Config::default()).unwrap();
    for s in [0.0, 4e-3, 15e-3, p.contact_length_m] {
        let c = gearwear::wear::contact_point(&p, s, 0.45);
        let (h1, h2) = per_pass_depth(&p, s, 0.45);
        assert!((c.mean_pressure_pa * c.driving_sliding_m - h1).abs() <= 1e-12 * h1.max(1e-30));
        assert!((c.mean_pressure_pa * c.driven_sliding_m - h2).abs() <= 1e-12 * h2.max(1e-30));
        // Steel on steel at ~460 N over 20 mm: a half width of some tens of um (19 um at the
        // driven root, R = 1.37 mm; by hand sqrt(8 w R (1 - nu^2) / (pi E))) and a mean
        // pressure of some hundreds of MPa.
        assert!(
            c.half_width_m > 1e-5 && c.half_width_m < 3e-4,
            "{}",
            c.half_width_m
        );
        assert!(
            c.mean_pressure_pa > 1e8 && c.mean_pressure_pa < 2e9,
            "{}",
            c.mean_pressure_pa
        );
    }
}

#[test]
fn hertz_half_width_by_hand_at_the_driven_root() {
    // s = g: rho1 = 26.769 mm, rho2 = 1.448 mm, share 0.45 of 1023.25 N over 20 mm.
    let p = GearPair::new(&Config::default()).unwrap();
    let c = gearwear::wear::contact_point(&p, p.contact_length_m, 0.45);
    let (r1, r2) = p.rolls_at(p.contact_length_m);
    let r = r1 * r2 / (r1 + r2);
    let w = 0.45 * 1023.2478581499154 / 0.02;
    let a = (8.0 * w * r * 0.91 / (std::f64::consts::PI * 206e9)).sqrt();
    assert!((c.half_width_m - a).abs() < 1e-12 * a);
    assert!(
        (c.half_width_m - 18.86e-6).abs() < 0.01e-6,
        "{}",
        c.half_width_m
    );
}
