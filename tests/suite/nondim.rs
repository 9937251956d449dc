//! Physical to nondimensional conversion (`gearwear::dynamics::nondim`, `gearwear nondim`).
//! Reference values are worked by hand from the formulas (Kahraman & Singh, J. Sound Vib. 142
//! (1990) 49-75): `omega_n = sqrt(K_m / m_e)`, `m_e = I1 I2 / (I1 r_b2^2 + I2 r_b1^2)`,
//! `F_m = F / (K_m l)`, `w_h = z2 Omega2 / omega_n`.

use approx::assert_relative_eq;
use gearwear::config::Config;
use gearwear::dynamics::nondim::*;
use gearwear::gear::GearPair;
use gearwear::Error;

#[test]
fn inertia_and_equivalent_mass_formulas() {
    // Solid steel disc r = 0.05 m, w = 0.02 m: m = rho pi r^2 w = 1.2331 kg, I = m r^2 / 2.
    let i = annulus_inertia_kg_m2(7850.0, 0.02, 0.0, 0.05).unwrap();
    let m = 7850.0 * std::f64::consts::PI * 0.05f64.powi(2) * 0.02;
    assert_relative_eq!(i, 0.5 * m * 0.05 * 0.05, max_relative = 1e-14);
    // Annulus: I = m (r_o^2 + r_i^2) / 2 with m the annulus mass.
    let ia = annulus_inertia_kg_m2(7850.0, 0.02, 0.02, 0.05).unwrap();
    let ma = 7850.0 * std::f64::consts::PI * (0.05f64.powi(2) - 0.02f64.powi(2)) * 0.02;
    assert_relative_eq!(
        ia,
        0.5 * ma * (0.05f64.powi(2) + 0.02f64.powi(2)),
        max_relative = 1e-14
    );
    // Two equal gears: m_e = I / (2 r_b^2).
    let me = equivalent_mass_kg([i, i], [0.045, 0.045]).unwrap();
    assert_relative_eq!(me, i / (2.0 * 0.045 * 0.045), max_relative = 1e-14);
    // A very heavy driven gear: m_e -> I1 / r_b1^2.
    let me = equivalent_mass_kg([1e-3, 1e6], [0.04, 0.06]).unwrap();
    assert_relative_eq!(me, 1e-3 / 0.04f64.powi(2), max_relative = 1e-8);
}

#[test]
fn nondimensional_parameters_by_hand() {
    let sys = PhysicalSystem {
        mean_stiffness_n_per_m: 4.0e8,
        equivalent_mass_kg: 0.25,
        normal_force_n: 1200.0,
        mesh_frequency_rad_s: 20_000.0,
        half_backlash_m: 30e-6,
        damping_ratio: 0.05,
        error_amplitude_m: Some(3e-6),
    };
    // omega_n = sqrt(4e8 / 0.25) = 40000 rad/s.
    let nd = nondimensionalise(&sys, ReferenceLength::HalfBacklash).unwrap();
    assert_relative_eq!(nd.omega_n_rad_s, 40_000.0, max_relative = 1e-15);
    assert_relative_eq!(nd.w_h, 0.5, max_relative = 1e-15);
    assert_relative_eq!(nd.reference_length_m, 30e-6);
    assert_relative_eq!(nd.backlash, 1.0);
    // F_m = 1200 / (4e8 * 30e-6) = 0.1; f_h = 3 / 30 = 0.1; c = 2 xi sqrt(K m) = 1000 N s/m.
    assert_relative_eq!(nd.load, 0.1, max_relative = 1e-14);
    assert_relative_eq!(nd.fh.unwrap(), 0.1, max_relative = 1e-14);
    assert_relative_eq!(nd.damping_n_s_per_m, 1000.0, max_relative = 1e-14);
    assert_relative_eq!(nd.static_deflection_m, 3e-6, max_relative = 1e-14);
    assert_relative_eq!(nd.time_unit_s, 2.5e-5, max_relative = 1e-14);
    // l = 1 um: everything in um.
    let nd = nondimensionalise(&sys, ReferenceLength::Metres(1e-6)).unwrap();
    assert_relative_eq!(nd.load, 3.0, max_relative = 1e-14);
    assert_relative_eq!(nd.backlash, 30.0, max_relative = 1e-14);
    assert_relative_eq!(nd.fh.unwrap(), 3.0, max_relative = 1e-14);
}

#[test]
fn study_pair_conversion() {
    // Table 1 pair (defaults) with a given K_m, so the check is independent of the stiffness
    // model: bodies are annuli bore..pitch circle, steel.
    let config = Config::default();
    let pair = GearPair::new(&config).unwrap();
    let opts = NondimOptions {
        backlash_m: 85e-6,
        damping_ratio: 0.05,
        reference: ReferenceLength::HalfBacklash,
        error_amplitude_m: None,
        density_kg_per_m3: STEEL_DENSITY_KG_PER_M3,
        inertia: InertiaModel::Ring,
    };
    let r = from_gear_pair(&pair, 3.0e8, &opts).unwrap();
    // Pitch radii m z / 2 = 52 mm and 40.625 mm; bores 23 and 17.5 mm; width 20 mm.
    let ring =
        |ro: f64, ri: f64| 0.5 * std::f64::consts::PI * 7850.0 * 0.02 * (ro.powi(4) - ri.powi(4));
    assert_relative_eq!(r.inertia_kg_m2[0], ring(0.052, 0.023), max_relative = 1e-12);
    assert_relative_eq!(
        r.inertia_kg_m2[1],
        ring(0.040625, 0.0175),
        max_relative = 1e-12
    );
    let rb = [
        0.052 * 20f64.to_radians().cos(),
        0.040625 * 20f64.to_radians().cos(),
    ];
    let [i1, i2] = r.inertia_kg_m2;
    let me = i1 * i2 / (i1 * rb[1] * rb[1] + i2 * rb[0] * rb[0]);
    assert_relative_eq!(r.system.equivalent_mass_kg, me, max_relative = 1e-9);
    // F = 50 N m / r_b1; omega_h = 25 teeth x 600 rpm.
    assert_relative_eq!(r.system.normal_force_n, 50.0 / rb[0], max_relative = 1e-9);
    assert_relative_eq!(
        r.nondimensional.omega_h_rad_s,
        25.0 * 600.0 * std::f64::consts::TAU / 60.0,
        max_relative = 1e-12
    );
    assert_relative_eq!(r.mesh_frequency_hz, 250.0, max_relative = 1e-12);
    let wn = (3.0e8 / me).sqrt();
    assert_relative_eq!(
        r.nondimensional.w_h,
        r.nondimensional.omega_h_rad_s / wn,
        max_relative = 1e-9
    );
    assert_relative_eq!(
        r.nondimensional.load,
        (50.0 / rb[0]) / (3.0e8 * 42.5e-6),
        max_relative = 1e-9
    );
    // The speed for w_h = 1 gives w_h = 1.
    let ratio = r.driven_speed_for_unit_w_h_rpm / 600.0;
    assert_relative_eq!(r.nondimensional.w_h * ratio, 1.0, max_relative = 1e-12);
    // A solid disc is heavier than the ring: larger m_e, lower omega_n.
    let disc = from_gear_pair(
        &pair,
        3.0e8,
        &NondimOptions {
            inertia: InertiaModel::Disc,
            ..opts.clone()
        },
    )
    .unwrap();
    assert!(disc.system.equivalent_mass_kg > r.system.equivalent_mass_kg);
}

#[test]
fn bad_input_is_an_error() {
    let sys = PhysicalSystem {
        mean_stiffness_n_per_m: 4.0e8,
        equivalent_mass_kg: 0.25,
        normal_force_n: 1200.0,
        mesh_frequency_rad_s: 20_000.0,
        half_backlash_m: 0.0,
        damping_ratio: 0.05,
        error_amplitude_m: None,
    };
    let field = |r: gearwear::Result<Nondimensional>| match r {
        Err(Error::InvalidInput { field, .. }) => field,
        other => panic!("expected invalid input, got {other:?}"),
    };
    // b = 0 cannot be the reference length.
    assert_eq!(
        field(nondimensionalise(&sys, ReferenceLength::HalfBacklash)),
        "reference_length"
    );
    assert_eq!(
        field(nondimensionalise(&sys, ReferenceLength::Metres(0.0))),
        "reference_length_m"
    );
    let neg = PhysicalSystem {
        damping_ratio: -0.1,
        ..sys.clone()
    };
    assert_eq!(
        field(nondimensionalise(&neg, ReferenceLength::Metres(1e-6))),
        "damping_ratio"
    );
    let nan = PhysicalSystem {
        mean_stiffness_n_per_m: f64::NAN,
        ..sys.clone()
    };
    assert_eq!(
        field(nondimensionalise(&nan, ReferenceLength::Metres(1e-6))),
        "mean_stiffness_n_per_m"
    );
    assert!(matches!(
        annulus_inertia_kg_m2(7850.0, 0.02, 0.05, 0.04),
        Err(Error::InvalidInput { .. })
    ));
    assert!("hollow".parse::<InertiaModel>().is_err());
}
