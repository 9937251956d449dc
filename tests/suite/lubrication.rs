//! The lubricated contact (src/lubrication): the oil's viscosity relation, the film formulas
//! and the thermal factor against hand calculations, the subsurface stresses against an
//! independent Flamant integration and Johnson's values, lambda's trends, the gear loss factor
//! against Ohlendorf's closed form, the error cases, and that without `[lubricant]` nothing
//! changes.

use gearwear::config::Config;
use gearwear::contact::MeshContact;
use gearwear::lubrication::film::{film, thermal_factor, LineContact};
use gearwear::lubrication::stress::{equivalent, max_stress, stresses};
use gearwear::lubrication::{analyse, ohlendorf_loss_factor, Oil, Tribology};

/// The FZG type C pair of the worked example (examples/tribology/fzg_c.toml).
const FZG_C: &str = include_str!("../../examples/tribology/fzg_c.toml");

/// The study's pair with a mineral VG 220 oil at `t_c` degC, driven at `rpm`.
fn study_lubricated(t_c: f64, rpm: f64) -> Config {
    Config::from_toml_str(&format!(
        "[operating]\ndriven_speed_rpm = {rpm:?}\n[lubricant]\noil = \"mineral-vg220\"\n\
         oil_temperature_c = {t_c:?}\n"
    ))
    .unwrap()
}

fn tribology(c: &Config, samples: usize) -> Tribology {
    let mc = MeshContact::new(c, None, samples).unwrap();
    let a = mc.analyse(mc.pair.normal_force_n).unwrap();
    analyse(c, &mc, &a).unwrap()
}

#[test]
fn walther_relation_passes_through_its_two_points_and_gives_beta() {
    let c = study_lubricated(70.0, 600.0);
    let oil = Oil::from_config(c.lubricant.as_ref().unwrap()).unwrap();
    // The fit's own points, to rounding.
    assert!((oil.kinematic_viscosity_mm2_s(40.0) - 220.0).abs() < 1e-9);
    assert!((oil.kinematic_viscosity_mm2_s(100.0) - 19.0).abs() < 1e-11);
    // Hand calculation (A, B from the two points, then 10^10^(A - B log10 343.15) - 0.7).
    assert!((oil.kinematic_viscosity_mm2_s(70.0) - 51.70184339281691).abs() < 1e-9);
    // beta = -d ln(eta)/dT against a central difference (step 1e-3 K: error ~1e-7 relative).
    let h = 1e-3;
    let fd = -(oil.dynamic_viscosity_pa_s(70.0 + h).ln()
        - oil.dynamic_viscosity_pa_s(70.0 - h).ln())
        / (2.0 * h);
    let beta = oil.temperature_viscosity_per_k(70.0);
    assert!((beta / fd - 1.0).abs() < 1e-6, "{beta} vs {fd}");
    // ISO/TR 15144-1 alpha for a VG 220 mineral oil: about 20 1/GPa at 70 degC (measured
    // values of mineral gear oils are 15 to 25 1/GPa),
    // and it falls with temperature.
    let a70 = oil.pressure_viscosity_per_pa(70.0) * 1e9;
    assert!((15.0..25.0).contains(&a70), "{a70}");
    assert!(oil.pressure_viscosity_per_pa(100.0) < oil.pressure_viscosity_per_pa(70.0));
}

/// One line contact: R = 10 mm, u_r = 5 m/s, w = 200 N/mm, E' = 226.37 GPa, eta = 50 mPa s,
/// alpha = 20 1/GPa, beta = 0.03 1/K, k = 0.13 W/(m K), SRR = 0.4.
fn one_contact() -> LineContact {
    LineContact {
        reduced_radius_m: 0.01,
        entrainment_m_s: 5.0,
        slide_to_roll: 0.4,
        load_n_per_m: 2e5,
        reduced_modulus_pa: 2.2637e11,
        viscosity_pa_s: 0.05,
        pressure_viscosity_per_pa: 2e-8,
        temperature_viscosity_per_k: 0.03,
        oil_conductivity_w_per_m_k: 0.13,
    }
}

#[test]
fn film_formulas_match_a_hand_calculation() {
    // Hand calculation (Python, the formulas of physics.md §8 written out):
    // U = 1.10439e-10, G = 4527.4, W = 8.83509e-5; h_min = 2.65 R U^0.7 G^0.54 W^-0.13 =
    // 900.703 nm; h_c = 1.95 R (UG)^(8/11) W^(-1/11) = 1191.22 nm; L = beta eta u^2 / k =
    // 0.288462, phi_T = 1 / (1 + 0.1 (1 + 14.8 * 0.4^0.83) L^0.64) = 0.736743.
    let c = one_contact();
    let phi = thermal_factor(&c);
    assert!((phi - 0.7367430236657065).abs() < 1e-12, "{phi}");
    let f = film(&c);
    assert!((f.minimum_m / phi - 9.007030058889422e-07).abs() < 1e-18);
    assert!((f.central_m / phi - 1.191224462058131e-06).abs() < 1e-18);
    assert_eq!(f.thermal_factor, phi);
}

/// `(sigma_x, sigma_z, tau_xz) / p0` by integrating Flamant's line-load solutions (Johnson,
/// *Contact Mechanics*, eqs. 2.15 and 2.19) over `p = sqrt(1 - xi^2)`, `q = mu p`: an
/// implementation independent of McEwen's closed form (midpoint rule in xi = -cos t).
fn flamant(x: f64, z: f64, mu: f64) -> (f64, f64, f64) {
    let n = 20_000;
    let (mut sx, mut sz, mut t) = (0.0, 0.0, 0.0);
    let k = -2.0 / std::f64::consts::PI;
    for i in 0..n {
        let th = (i as f64 + 0.5) * std::f64::consts::PI / n as f64;
        let xi = -th.cos();
        let w = th.sin() * th.sin() * std::f64::consts::PI / n as f64;
        let (p, q) = (w, mu * w);
        let d = x - xi;
        let r4 = (d * d + z * z).powi(2);
        sx += k * (p * d * d * z + q * d * d * d) / r4;
        sz += k * (p * z * z * z + q * d * z * z) / r4;
        t += k * (p * d * z * z + q * d * d * z) / r4;
    }
    (sx, sz, t)
}

#[test]
fn subsurface_stresses_match_flamant_integration_and_johnson() {
    for &(x, z, mu) in &[
        (0.3, 0.5, 0.2),
        (-0.7, 0.2, 0.1),
        (1.3, 0.4, 0.3),
        (0.0, 0.78, 0.0),
    ] {
        let (a, b) = (stresses(x, z, mu), flamant(x, z, mu));
        for (u, v) in [(a.0, b.0), (a.1, b.1), (a.2, b.2)] {
            assert!((u - v).abs() < 1e-6, "({x}, {z}, {mu}): {a:?} vs {b:?}");
        }
    }
    // Johnson §4.2 / Fig. 4.5, frictionless: largest principal shear 0.300 p0 at z = 0.786 a;
    // von Mises (nu = 0.3, plane strain) 0.557 p0 at 0.70 a (the classic line-contact values).
    let m = max_stress(0.0, 0.3);
    assert!((m.shear - 0.3003).abs() < 1e-3, "{m:?}");
    assert!((m.shear_depth - 0.786).abs() < 5e-3, "{m:?}");
    assert!((m.von_mises - 0.557).abs() < 2e-3, "{m:?}");
    assert!((m.von_mises_depth - 0.70).abs() < 1e-2, "{m:?}");
    // Friction raises the maximum and moves it up (Johnson Fig. 7.?: mu = 0.2).
    let f = max_stress(0.2, 0.3);
    assert!(
        f.von_mises > m.von_mises && f.von_mises_depth < m.von_mises_depth,
        "{f:?}"
    );
    assert!(equivalent(0.0, 0.786, 0.0, 0.3).1 <= m.shear * (1.0 + 1e-6));
}

#[test]
fn lambda_falls_with_oil_temperature_and_rises_with_speed() {
    let mut last = f64::INFINITY;
    for t in [40.0, 70.0, 100.0] {
        let r = tribology(&study_lubricated(t, 600.0), 128);
        assert!(r.min_lambda < last, "{t}: {}", r.min_lambda);
        last = r.min_lambda;
    }
    let mut last = 0.0;
    for rpm in [300.0, 600.0, 1200.0] {
        let r = tribology(&study_lubricated(70.0, rpm), 128);
        assert!(r.min_lambda > last, "{rpm}: {}", r.min_lambda);
        last = r.min_lambda;
    }
}

#[test]
fn gear_loss_factor_matches_ohlendorf_on_the_fzg_c_pair() {
    let c = Config::from_toml_str(FZG_C).unwrap();
    let r = tribology(&c, 2048);
    let mc = MeshContact::new(&c, None, 2048).unwrap();
    assert!(r.ohlendorf_applies && mc.pair.contact_ratio < 2.0);
    let closed = ohlendorf_loss_factor(&mc.pair);
    // The same integral with Ohlendorf's load model (all of it in single, half in double
    // contact) reproduces the closed form to the rule's discretisation error (1/M).
    let (pb, g) = (mc.pair.base_pitch_m, mc.pair.contact_length_m);
    let sp = mc.pair.pitch_point_position_m();
    let (w1, w2) = (mc.pair.driving_speed_rad_s(), mc.pair.driven_speed_rad_s);
    let vtb = w1 * mc.pair.driving.base_radius_m;
    let hv_half: f64 = mc
        .grid
        .positions_m
        .iter()
        .map(|&s| {
            let double = s < g - pb || s >= pb;
            let share = if double { 0.5 } else { 1.0 };
            share * (w1 + w2) * (s - sp).abs() / vtb
        })
        .sum::<f64>()
        / 2048.0;
    assert!(
        (hv_half / closed - 1.0).abs() < 2e-3,
        "{hv_half} vs {closed}"
    );
    // With the LTCA's load sharing (stiffness-weighted in double contact) H_V differs from
    // the closed form by a few per cent: stated tolerance 5 %.
    assert!(
        (r.gear_loss_factor / closed - 1.0).abs() < 0.05,
        "{} vs {closed}",
        r.gear_loss_factor
    );
    // With a constant friction the mesh loss is mu H_V P_in exactly.
    let mu = r.friction_schlenk;
    let p = mu * r.gear_loss_factor * r.input_power_w;
    assert!((r.mesh_power_loss_w / p - 1.0).abs() < 1e-12);
    // Converged: M = 512 and M = 2048 agree to 0.5 %.
    let coarse = tribology(&c, 512);
    assert!((coarse.gear_loss_factor / r.gear_loss_factor - 1.0).abs() < 5e-3);
}

#[test]
fn without_lubricant_nothing_changes() {
    let plain = Config::default();
    let lub = study_lubricated(70.0, 600.0);
    assert!(plain.lubricant.is_none());
    // The printed configuration of the default is the same text as before this section
    // existed (no lubrication key appears), and parses back.
    let text = plain.to_commented_toml();
    assert!(!text.contains("lubricant") && !text.contains("roughness") && !text.contains("law"));
    assert_eq!(Config::from_toml_str(&text).unwrap(), plain);
    assert_eq!(
        Config::from_toml_str(&lub.to_commented_toml()).unwrap(),
        lub
    );
    // Contact and Archard wear do not see the oil: bit for bit.
    let a = MeshContact::new(&plain, None, 128).unwrap();
    let b = MeshContact::new(&lub, None, 128).unwrap();
    assert_eq!(
        a.analyse(a.pair.normal_force_n).unwrap(),
        b.analyse(b.pair.normal_force_n).unwrap()
    );
    let wear = |c: &Config| gearwear::wear::run_history(c, 1e7, 5, &[]).unwrap();
    let (wa, wb) = (wear(&plain), wear(&lub));
    assert_eq!(wa.snapshots[0].state, wb.snapshots[0].state);
    assert_eq!(wa.reduction_history, wb.reduction_history);
}

fn err(toml: &str) -> String {
    Config::from_toml_str(toml).unwrap_err().to_string()
}

#[test]
fn bad_lubrication_input_names_field_value_and_range() {
    let e = err("[lubricant]\nnu40_mm2_s = -5.0\nnu100_mm2_s = 10.0\n");
    assert!(
        e.contains("lubricant.nu40_mm2_s") && e.contains("-5") && e.contains("[2, 10000]"),
        "{e}"
    );
    let e = err("[lubricant]\nviscosity_grade = 200\n");
    assert!(
        e.contains("lubricant.viscosity_grade") && e.contains("200") && e.contains("ISO 3448"),
        "{e}"
    );
    let e = err("[lubricant]\nviscosity_grade = 460\n");
    assert!(e.contains("built-in") && e.contains("nu40_mm2_s"), "{e}");
    let e = err("[lubricant]\noil = \"castor\"\n");
    assert!(
        e.contains("lubricant.oil") && e.contains("mineral-vg220"),
        "{e}"
    );
    let e = err("[lubricant]\noil = \"mineral-vg220\"\noil_temperature_c = 250.0\n");
    assert!(
        e.contains("oil_temperature_c") && e.contains("250") && e.contains("200"),
        "{e}"
    );
    let e = err("[lubricant]\noil = \"mineral-vg220\"\noil_temperature_c = -20.0\n");
    assert!(e.contains("pour point") && e.contains("-9"), "{e}");
    let e = err("[gear.driving]\nroughness_ra_um = 0.0\n[lubricant]\noil = \"pao-vg150\"\n");
    assert!(
        e.contains("gear.driving.roughness_ra_um") && e.contains("(0, 10]"),
        "{e}"
    );
    let e = err("[wear]\nlaw = \"lambda\"\n");
    assert!(e.contains("wear.law") && e.contains("[lubricant]"), "{e}");
    let e = err("[lubricant]\noil = \"mineral-vg220\"\nnu100_mm2_s = 10.0\n");
    assert!(
        e.contains("lubricant.nu40_mm2_s") && e.contains("missing"),
        "{e}"
    );
    let e = err("[lubricant]\noil = \"mineral-vg220\"\nfriction = \"constant\"\n");
    assert!(e.contains("friction_coefficient"), "{e}");
}

#[test]
fn lambda_law_with_infinite_transition_equals_archard() {
    // lambda_1 = lambda_2 = 1e300: every lambda is below lambda_1, so k = k_boundary = k_w
    // and the rate factor k / k_w is exactly 1: the same wear, bit for bit.
    let archard = study_lubricated(70.0, 600.0);
    let mut lam = archard.clone();
    lam.wear.law = gearwear::config::WearLawName::Lambda;
    lam.wear.boundary_lambda = Some(1e300);
    lam.wear.full_film_lambda = Some(1e300);
    lam.validate().unwrap();
    let wear = |c: &Config| gearwear::wear::run_history(c, 1e7, 5, &[]).unwrap();
    let (a, b) = (wear(&archard), wear(&lam));
    assert_eq!(a.snapshots[0].state, b.snapshots[0].state);
    // The study's pair at 70 degC has lambda < 1 everywhere (0.13 to 0.29): the default law
    // (lambda_1 = 1, lambda_2 = 3, k_full_film = k_w / 100) is Archard there. Smooth flanks
    // (Ra 0.1 um), 3000 rpm and a VG 320 at 40 degC lift lambda above 1: the law wears less
    // (k(lambda) <= k_w by construction).
    let fast = Config::from_toml_str(
        "[gear.driving]\nroughness_ra_um = 0.1\n[gear.driven]\nroughness_ra_um = 0.1\n\
         [operating]\ndriven_speed_rpm = 3000.0\n[lubricant]\noil = \"mineral-vg320\"\n\
         oil_temperature_c = 40.0\n",
    )
    .unwrap();
    let mut fast_lam = fast.clone();
    fast_lam.wear.law = gearwear::config::WearLawName::Lambda;
    let (fa, fl) = (wear(&fast), wear(&fast_lam));
    let (sa, sd) = (&fa.snapshots[0].state, &fl.snapshots[0].state);
    let max = |v: &[f64]| v.iter().fold(0.0f64, |m, x| m.max(*x));
    let (da, dl) = (max(&sa.driven_depth_m), max(&sd.driven_depth_m));
    assert!(dl < 0.9 * da, "{dl} vs {da}");
    lam.wear.boundary_lambda = None;
    lam.wear.full_film_lambda = None;
    let law = gearwear::wear::law::LambdaLaw::from_config(&lam)
        .unwrap()
        .unwrap();
    // Log-linear between (1, k_w) and (3, k_w / 100): at sqrt(3), k = k_w / 10.
    let kw = lam.wear.wear_coefficient_m2_per_n;
    assert!((law.coefficient_m2_per_n(3f64.sqrt()) / (kw / 10.0) - 1.0).abs() < 1e-12);
    assert_eq!(law.coefficient_m2_per_n(0.5), kw);
    assert!((law.coefficient_m2_per_n(5.0) / (kw / 100.0) - 1.0).abs() < 1e-12);
}

/// A short uniform `wear --dynamic` run of `c` (4 blocks over 1e7 cycles, light load).
fn dynamic_wear(c: &Config) -> gearwear::wear::dynamic::DynamicWearResult {
    use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
    let spec = gearwear::wear::dynamic::DynamicWearSpec {
        cycles: 1e7,
        blocks: 4,
        exact_every: 0,
        params: TrajectoryParams::study_light_load(),
        psi_rad: 0.0,
        settings: IntegrationSettings {
            steps_per_period: 64,
            periods: 120,
            transient: 80,
            ..IntegrationSettings::default()
        },
        series_periods: 40,
        check_convergence: false,
        adaptive: None,
    };
    gearwear::wear::dynamic::run(c, &spec, &gearwear::backend::CpuBackend::new()).unwrap()
}

/// Smooth flanks (Ra 0.1 um), 3000 rpm and a mineral VG 320 at `t_c`: lambda above 1 on
/// much of the path (the case of `lambda_law_with_infinite_transition_equals_archard`).
fn fast_lubricated(t_c: f64, law: &str) -> Config {
    Config::from_toml_str(&format!(
        "[gear.driving]\nroughness_ra_um = 0.1\n[gear.driven]\nroughness_ra_um = 0.1\n\
         [operating]\ndriven_speed_rpm = 3000.0\n[lubricant]\noil = \"mineral-vg320\"\n\
         oil_temperature_c = {t_c:?}\n[wear]\nlaw = \"{law}\"\n"
    ))
    .unwrap()
}

#[test]
fn dynamic_wear_lambda_law_with_infinite_transition_equals_archard() {
    // wear --dynamic: lambda_1 = lambda_2 = 1e300 puts every node at k = k_w, factor exactly
    // 1, so every block (dynamic, quasi-static, static contact) is Archard's bit for bit.
    let archard = fast_lubricated(40.0, "archard");
    let mut lam = fast_lubricated(40.0, "lambda");
    lam.wear.boundary_lambda = Some(1e300);
    lam.wear.full_film_lambda = Some(1e300);
    lam.validate().unwrap();
    let (a, b) = (dynamic_wear(&archard), dynamic_wear(&lam));
    assert_eq!(a.profiles, b.profiles);
    assert_eq!(a.blocks, b.blocks);
}

#[test]
fn dynamic_wear_lambda_law_scales_each_node_by_its_dynamic_lambda() {
    use gearwear::wear::dynamic::WearLoop;
    // One block's increment: the lambda loop's depth at every node is the Archard loop's times
    // k(lambda) / k_w at that node's load (share F_n, the block's pair load), to rounding.
    let archard = fast_lubricated(40.0, "archard");
    let lam = fast_lubricated(40.0, "lambda");
    let (la, ll) = (
        WearLoop::new(&archard).unwrap(),
        WearLoop::new(&lam).unwrap(),
    );
    let law = gearwear::wear::law::LambdaLaw::from_config(&lam)
        .unwrap()
        .unwrap();
    let worn = la.worn(&la.start([0.0, 0.0])).unwrap();
    // Shares of a dynamic block would do as well; the quasi-static ones load every node.
    let shares: Vec<f64> = la
        .quasi_static_shares(&worn)
        .iter()
        .map(|s| 1.3 * s)
        .collect();
    let kw = archard.wear.wear_coefficient_m2_per_n;
    let (mut sa, mut sl) = (la.start([0.0, 0.0]), ll.start([0.0, 0.0]));
    la.apply(&mut sa, &shares, kw, 1e6, 1.0);
    ll.apply(&mut sl, &shares, kw, 1e6, 1.0);
    let mut reduced = 0;
    for (k, &s) in la.positions_m().iter().enumerate() {
        let f = law.factor(la.pair(), s, shares[k]);
        assert!((0.0..=1.0).contains(&f), "{f}");
        for (x, y) in [
            (sa.driving_depth_m[k], sl.driving_depth_m[k]),
            (sa.driven_depth_m[k], sl.driven_depth_m[k]),
        ] {
            assert!(
                (y - f * x).abs() <= 1e-12 * x.abs(),
                "node {k}: {y} vs {f} x {x}"
            );
        }
        if f < 0.99 && sa.driven_depth_m[k] > 0.0 {
            reduced += 1;
        }
    }
    assert!(reduced > 0, "no node above lambda_1");
}

#[test]
fn dynamic_wear_lambda_law_wears_less_and_less_with_a_colder_oil() {
    // The physically expected direction: k(lambda) <= k_w, so the lambda law wears at most
    // what Archard wears; a colder (more viscous) oil makes a thicker film, a larger lambda,
    // less wear. The dynamic loop, largest depth on either flank.
    let depth = |c: &Config| {
        let r = dynamic_wear(c);
        let p = &r.profiles.dynamic;
        p.driving
            .depth_um
            .iter()
            .chain(&p.driven.depth_um)
            .fold(0.0f64, |m, d| m.max(*d))
    };
    let arch = depth(&fast_lubricated(40.0, "archard"));
    let cold = depth(&fast_lubricated(40.0, "lambda"));
    let hot = depth(&fast_lubricated(100.0, "lambda"));
    println!("largest depth: archard {arch:.2} um, lambda 40 degC {cold:.2}, 100 degC {hot:.2}");
    assert!(cold < 0.9 * arch, "{cold} vs {arch}");
    assert!(cold < hot && hot <= arch, "{cold} < {hot} <= {arch}");
}

#[test]
fn pressure_viscosity_correlation_takes_the_dynamic_viscosity_in_pa_s() {
    // ISO/TR 15144-1's alpha_38 = 2.657e-8 eta_38^0.1348 (1/Pa) with eta_38 the dynamic
    // viscosity at 38 degC in Pa s (N s/m^2). By hand for the built-in VG 220 mineral oil:
    // Walther through (40 degC, 220) and (100 degC, 19) mm^2/s gives nu_38 = 247.737 mm^2/s,
    // rho_38 = 890 (1 - 6.4e-4 x 23) = 876.90 kg/m^3, eta_38 = 0.217240 Pa s, alpha_38 =
    // 21.628 1/GPa. Read in mPa s the same formula would give 54.9 1/GPa, far outside the
    // 15 to 25 1/GPa measured for mineral gear oils: Pa s is the consistent unit.
    let c = study_lubricated(70.0, 600.0);
    let oil = Oil::from_config(c.lubricant.as_ref().unwrap()).unwrap();
    assert!((oil.kinematic_viscosity_mm2_s(38.0) - 247.7370538570957).abs() < 1e-9);
    assert!((oil.dynamic_viscosity_pa_s(38.0) - 0.21724042433764415).abs() < 1e-12);
    // alpha(38 degC) carries the temperature factor (1 + 516/311.15) / (1 + 516/311).
    let t_factor = (1.0 + 516.0 / 311.15) / (1.0 + 516.0 / 311.0);
    let a38 = oil.pressure_viscosity_per_pa(38.0) / t_factor * 1e9;
    assert!((a38 - 21.62774064684798).abs() < 1e-9, "{a38}");
}
