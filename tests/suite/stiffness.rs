//! Potential-energy mesh stiffness: quadrature convergence, the slab closed forms, symmetry,
//! pair counts and the ISO 6336 magnitude check (physics.md §2-3).

use gearwear::config::Config;
use gearwear::gear::GearPair;
use gearwear::stiffness::tooth::{
    slab_compliance, slab_compliance_direct, tooth_compliance, Elastic,
};
use gearwear::stiffness::{
    iso, mesh_curve, pair_stiffness, pair_stiffness_total, unworn, ToothWear,
};

fn study() -> (Config, GearPair) {
    let c = Config::default();
    let p = GearPair::new(&c).unwrap();
    (c, p)
}

#[test]
fn quadrature_converges() {
    // The tooth integrals are smooth on the involute: the 8-point composite rule converges
    // fast (slowest where a thin tip carries the load, 1/h^3). With 4 panels (the default)
    // the pair stiffness is within 1e-6 of 32 panels, with 8 within 1e-9.
    let (_, p) = study();
    for s in [
        0.0,
        0.3 * p.contact_length_m,
        p.pitch_point_position_m(),
        0.999 * p.contact_length_m,
    ] {
        let reference = pair_stiffness_total(&p, s, None, 32);
        let mut prev_err = f64::MAX;
        for panels in [1usize, 2, 4, 8] {
            let err = ((pair_stiffness_total(&p, s, None, panels) - reference) / reference).abs();
            assert!(
                err <= prev_err.max(1e-15),
                "not converging at s = {s}: {panels} {err}"
            );
            prev_err = err;
        }
        let err4 = ((pair_stiffness_total(&p, s, None, 4) - reference) / reference).abs();
        assert!(err4 < 1e-6, "s = {s}: {err4}");
        let err8 = ((pair_stiffness_total(&p, s, None, 8) - reference) / reference).abs();
        assert!(err8 < 1e-9, "s = {s}: {err8}");
    }
}

#[test]
fn worn_quadrature_converges() {
    // With a worn profile (kinks at the pitch point, a step at the start of the active profile)
    // the panels split at those points; 4 panels agree with 32 to 1e-6.
    let (c, p) = study();
    let mut run = gearwear::wear::WearRun::new(&c).unwrap();
    run.advance_to(5.6e-9, 5.6e-10);
    let w = run.tooth_wear();
    for s in [0.1e-3, 0.4 * p.contact_length_m, 0.95 * p.contact_length_m] {
        let a = pair_stiffness_total(&p, s, Some([&w[0], &w[1]]), 4);
        let b = pair_stiffness_total(&p, s, Some([&w[0], &w[1]]), 32);
        assert!(((a - b) / b).abs() < 1e-6, "{s}: {a} {b}");
    }
}

#[test]
fn slab_closed_forms_match_direct_integration() {
    let (_, p) = study();
    let el = Elastic::of(&p);
    for g in [&p.driving, &p.driven] {
        assert!(g.root_below_base());
        for alpha1 in [-0.05, 0.0, 0.1, 0.3, 0.45] {
            let (y_c, h_c) = (g.base_radius_m * 1.08, 1.1e-3);
            let a = slab_compliance(g, el, alpha1, y_c, h_c);
            let b = slab_compliance_direct(g, el, alpha1, y_c, h_c, 16);
            for (x, y) in [
                (a.bending, b.bending),
                (a.shear, b.shear),
                (a.axial, b.axial),
            ] {
                assert!((x - y).abs() <= 1e-12 * y.abs().max(1e-30), "{x} {y}");
            }
        }
    }
    // Unworn: the closed form is physics.md's 1/k_b1 in terms of alpha1, alpha2, alpha3.
    let g = &p.driving;
    let rb = g.base_radius_m;
    let a2 = g.half_tooth_angle_base_rad;
    let a3 = (rb * a2.sin() / g.root_radius_m).asin();
    let alpha1: f64 = 0.2;
    let a_c = -alpha1;
    let y_c = rb * (a_c.cos() - (a2 - a_c) * a_c.sin());
    let h_c = rb * (a_c.sin() + (a2 - a_c) * a_c.cos());
    let s = slab_compliance(g, el, alpha1, y_c, h_c);
    let (e, l) = (el.e_pa, el.width_m);
    let q = g.root_radius_m / rb;
    let kb1 = ((1.0 - q * alpha1.cos() * a3.cos()).powi(3)
        - (1.0 - alpha1.cos() * a2.cos()).powi(3))
        / (2.0 * e * l * alpha1.cos() * a2.sin().powi(3));
    assert!((s.bending - kb1).abs() < 1e-12 * kb1);
    let ks1 = 1.2 * 1.3 * alpha1.cos().powi(2) * (a2.cos() - q * a3.cos()) / (e * l * a2.sin());
    assert!((s.shear - ks1).abs() < 1e-12 * ks1);
    let ka1 = alpha1.sin().powi(2) * (a2.cos() - q * a3.cos()) / (2.0 * e * l * a2.sin());
    assert!((s.axial - ka1).abs() < 1e-12 * ka1);
}

#[test]
fn root_above_base_circle_has_no_slab_and_finite_stiffness() {
    // A gear with a large positive shift has its root above the base circle: the involute
    // integral runs to alpha5 where it meets the root circle.
    let c = Config::from_toml_str(
        "[gear.driving]\nteeth = 60\nprofile_shift = 0.5\naddendum_coefficient = 1.0\n\
         dedendum_coefficient = 1.25\nbore_radius_mm = 40.0\n\
         [gear.driven]\naddendum_coefficient = 1.0\ndedendum_coefficient = 1.25\n",
    )
    .unwrap();
    let p = GearPair::new(&c).unwrap();
    assert!(!p.driving.root_below_base());
    let g = &p.driving;
    let a5 = gearwear::stiffness::tooth::involute_upper_limit(g);
    let t = g.half_tooth_angle_base_rad - a5;
    assert!((g.base_radius_m * (1.0 + t * t).sqrt() - g.root_radius_m).abs() < 1e-12);
    let el = Elastic::of(&p);
    let s = slab_compliance(g, el, 0.2, 0.05, 0.001);
    assert_eq!((s.bending, s.shear, s.axial), (0.0, 0.0, 0.0));
    let k = pair_stiffness(&p, p.pitch_point_position_m(), None, 4);
    assert!(k.total_n_per_m.is_finite() && k.total_n_per_m > 1e7);
    let mid = tooth_compliance(
        g,
        el,
        g.base_radius_m * p.working_pressure_angle_rad.tan(),
        None,
        4,
    );
    assert!(mid.total() > 0.0);
}

#[test]
fn identical_gears_are_symmetric_about_the_pitch_point() {
    let c = Config::from_toml_str(
        "[gear.driving]\nteeth = 28\nprofile_shift = 0.0\nbore_radius_mm = 20.0\n\
         [gear.driven]\nteeth = 28\nprofile_shift = 0.0\nbore_radius_mm = 20.0\n",
    )
    .unwrap();
    let p = GearPair::new(&c).unwrap();
    let sp = p.pitch_point_position_m();
    assert!((sp - p.contact_length_m / 2.0).abs() < 1e-12);
    for d in [0.0, 1e-3, 3.3e-3, 0.49 * p.contact_length_m] {
        let a = pair_stiffness_total(&p, sp - d, None, 4);
        let b = pair_stiffness_total(&p, sp + d, None, 4);
        assert!(((a - b) / a).abs() < 1e-12, "{d}: {a} {b}");
    }
}

/// The study pair's mesh stiffness curve at 512 samples and 4 panels, computed once for the
/// tests that read it.
fn study_curve() -> &'static gearwear::stiffness::MeshCurve {
    static CURVE: std::sync::OnceLock<gearwear::stiffness::MeshCurve> = std::sync::OnceLock::new();
    CURVE.get_or_init(|| mesh_curve(&study().1, 512, 4, None))
}

/// A regression pin, not a physics check: the mean mesh stiffness this model gave for the
/// study pair when it was last reviewed, to 1e-5. It catches any change of the number; the
/// physics of it is checked beside it: the pair counts against the contact ratio and ISO 6336-1
/// worked out by hand (below), the slab closed forms, the symmetry about the pitch point and the
/// quadrature's convergence (above).
#[test]
fn regression_study_mean_mesh_stiffness() {
    let km = study_curve().mean_n_per_m();
    assert!((km / 2.94823e8 - 1.0).abs() < 1e-5, "{km}");
}

#[test]
fn study_mesh_stiffness_pairs_and_iso_magnitude() {
    let (c, p) = study();
    let curve = study_curve();
    // Three pairs for eps - 2 of the period (to one sample), two for the rest.
    let three = curve.pairs_fraction(3);
    assert!(
        (three - (p.contact_ratio - 2.0)).abs() <= 1.0 / 512.0,
        "{three}"
    );
    assert!((curve.pairs_fraction(2) + three - 1.0).abs() < 1e-12);
    let km = curve.mean_n_per_m();
    // ISO 6336-1 method B worked out here (C1..C9 typed in as physics.md §3 lists them from the
    // standard, not taken from the library): q' = C1 + C2/z1 + C3/z2 + C4 x1 +
    // C5 x1/z1 + C6 x2 + C7 x2/z2 + C8 x1^2 + C9 x2^2, c' = 1/q', c_gamma_alpha =
    // c' (0.75 eps + 0.25), times the face width.
    let (z1, z2) = (p.driving.teeth as f64, p.driven.teeth as f64);
    let (x1, x2) = (p.driving.profile_shift, p.driven.profile_shift);
    let q = 0.04723 + 0.15551 / z1 + 0.25791 / z2
        - 0.00635 * x1
        - 0.11654 * x1 / z1
        - 0.00193 * x2
        - 0.24188 * x2 / z2
        + 0.00529 * x1 * x1
        + 0.00182 * x2 * x2;
    let single_by_hand = 1.0 / q;
    let mesh_by_hand_n_per_m =
        single_by_hand * (0.75 * p.contact_ratio + 0.25) * p.face_width_m * 1e3 * 1e6;
    let iso = iso::iso6336(&p);
    assert!((iso.single_n_per_mm_um / single_by_hand - 1.0).abs() < 1e-12);
    assert!((iso.mesh_n_per_m / mesh_by_hand_n_per_m - 1.0).abs() < 1e-12);
    // ISO's single stiffness for this pair: about 15 N/(mm um).
    assert!((iso.single_n_per_mm_um - 15.12).abs() < 0.01);
    // The energy method and ISO differ (physics.md §3: ISO includes empirical corrections;
    // expect the same order). For this HCR pair the claim is a factor of about 2 (ISO the
    // stiffer), held to 2 +- 10 %: the energy method's mean lies in [1/2.2, 1/1.8] of ISO's.
    let ratio = km / iso.mesh_n_per_m;
    assert!(ratio > 1.0 / 2.2 && ratio < 1.0 / 1.8, "{ratio}");
    // The three-pair zone is stiffer than the two-pair zone.
    let (mut k3, mut k2) = (f64::MAX, f64::MIN);
    for (k, n) in curve.mesh_n_per_m.iter().zip(&curve.pairs) {
        if *n == 3 {
            k3 = k3.min(*k);
        } else {
            k2 = k2.max(*k);
        }
    }
    assert!(k3 > k2);
    // The normalised curve has mean 1 and no reduction.
    let n = unworn(&c).unwrap();
    assert!((n.mean() - 1.0).abs() < 1e-12);
    assert_eq!(n.reduction_percent, 0.0);
    assert_eq!(n.kbar_samples.len(), 512);
    // eval_exact interpolates the samples and is 1-periodic.
    assert_eq!(n.eval_exact(0.0), n.kbar_samples[0]);
    assert!((n.eval_exact(3.0 + 5.0 / 512.0) - n.kbar_samples[5]).abs() < 1e-12);
    let mid = 0.5 * (n.kbar_samples[7] + n.kbar_samples[8]);
    assert!((n.eval_exact(7.5 / 512.0) - mid).abs() < 1e-12);
    assert!((n.eval_exact(-0.25) - n.eval_exact(0.75)).abs() < 1e-12);
}

#[test]
fn ordinary_gear_has_one_and_two_pairs() {
    let c = Config::from_toml_str(
        "[gear.driving]\naddendum_coefficient = 1.0\ndedendum_coefficient = 1.25\n\
         [gear.driven]\naddendum_coefficient = 1.0\ndedendum_coefficient = 1.25\n",
    )
    .unwrap();
    let p = GearPair::new(&c).unwrap();
    assert!(p.contact_ratio > 1.0 && p.contact_ratio < 2.0);
    let curve = mesh_curve(&p, 256, 4, None);
    let two = curve.pairs_fraction(2);
    assert!((two - (p.contact_ratio - 1.0)).abs() <= 1.0 / 256.0);
    assert!((curve.pairs_fraction(1) + two - 1.0).abs() < 1e-12);
}

#[test]
fn wear_thins_the_tooth_and_lowers_stiffness() {
    let (_, p) = study();
    let g = &p.driving;
    let el = Elastic::of(&p);
    let rho = g.active_end_roll_m * 0.99;
    let uniform = ToothWear {
        roll_m: vec![g.active_start_roll_m, g.active_end_roll_m],
        depth_m: vec![20e-6, 20e-6],
        start_roll_m: g.active_start_roll_m,
        breaks_roll_m: vec![],
    };
    let a = tooth_compliance(g, el, rho, None, 4);
    let b = tooth_compliance(g, el, rho, Some(&uniform), 4);
    assert!(b.bending > a.bending && b.shear > a.shear && b.axial > a.axial);
    assert_eq!(a.fillet, b.fillet);
    assert!(uniform.depth_at(g.active_start_roll_m * 0.5) == 0.0);
}

#[test]
fn tooth_wear_lookup_is_piecewise_linear_interpolation() {
    // Nearly uniform nodes with a few extra points, as the wear run makes them.
    let mut roll: Vec<f64> = (0..200).map(|i| 1e-3 + i as f64 * 1e-4).collect();
    roll.extend([1.00005e-3 + 50.0 * 1e-4, 1.02e-3 + 120.0 * 1e-4, 3.0e-2]);
    roll.sort_by(|a, b| a.total_cmp(b));
    let depth: Vec<f64> = roll.iter().map(|r| (r * 1e3).sin().abs() * 1e-5).collect();
    let w = ToothWear {
        roll_m: roll.clone(),
        depth_m: depth.clone(),
        start_roll_m: 0.9e-3,
        breaks_roll_m: vec![],
    };
    let brute = |x: f64| -> f64 {
        if x < 0.9e-3 {
            return 0.0;
        }
        if x <= roll[0] {
            return depth[0];
        }
        if x >= *roll.last().unwrap() {
            return *depth.last().unwrap();
        }
        let j = roll.iter().position(|&r| r > x).unwrap();
        let t = (x - roll[j - 1]) / (roll[j] - roll[j - 1]);
        depth[j - 1] + t * (depth[j] - depth[j - 1])
    };
    for k in 0..5000 {
        let x = 0.5e-3 + k as f64 * 7.3e-6;
        assert_eq!(w.depth_at(x), brute(x), "{x}");
    }
    for &x in &roll {
        assert_eq!(w.depth_at(x), brute(x));
    }
}
