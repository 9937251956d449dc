//! The planar torsional–lateral model with sliding friction (issue 23, part 2;
//! `dynamics::model::planar`, derivation in docs/models.md, "The planar model"):
//!
//! * **`mu = 0` is the multi-DOF model bit for bit** in its ten coordinates (every friction
//!   product is `+-0`), and the cross coordinates `x_1`, `x_2` stay exactly 0.
//! * **Rigid bearings, no shafts: the friction model bit for bit** in `x, x'` (the bodies add an
//!   exact 0); finite, very stiff bearings approach it as `F_m / kappa` (the multi-DOF model's
//!   limit, `tests/suite/mdof.rs`).
//! * **The friction force reverses at the pitch point** (the force history of the pair that
//!   crosses it, read from the integrated series) and a single pair's cross force against a
//!   hand calculation, through to the driving gear's cross acceleration.
//! * **CPU = GPU**: f32 bit for bit, f64 to 1e-9 on the periodic trajectories.
//! * **Modes**: the `x_1`, `x_2` modes are in the linearisation and the Campbell table; the
//!   natural frequencies against an independent eigen-analysis built here from the masses and
//!   stiffnesses the model reports, to 1e-9 relative.

use crate::gpu_support;

use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::GpuOptions;
use gearwear::backend::{Backend, EnsembleSolution, TrajectoryStatus};
use gearwear::config::Config;
use gearwear::contact::FRICTION_SIGN_BAND;
use gearwear::dynamics::curve::StiffnessCurve;
use gearwear::dynamics::lumped::{system_for, MdofConfig, ModesReport};
use gearwear::dynamics::model::planar::{friction_forces, param, st, PlanarModel};
use gearwear::dynamics::model::{consts_in, Model};
use gearwear::dynamics::params::MODEL_PARAMS;
use gearwear::dynamics::phase::{node_rows, phase_at};
use gearwear::dynamics::{forcing_nodes, EnsembleProblem, ModelKind, Precision, TrajectoryParams};
use gpu_support::*;

/// The default configuration with `[mdof]` = `m` and friction coefficient `mu`.
fn config(m: MdofConfig, mu: f64) -> Config {
    let mut c = Config {
        mdof: m,
        ..Config::default()
    };
    c.dynamics.friction_coefficient = mu;
    c
}

/// Bearings at the default 5e8 N/m with a clearance, plus motor and load shafts (the
/// multi-DOF test's 6-DOF configuration), cross bearings softer than the along-line ones.
fn six_dof() -> MdofConfig {
    MdofConfig {
        motor_inertia_kg_m2: Some(2e-3),
        load_inertia_kg_m2: Some(5e-3),
        shaft_stiffness_n_m_per_rad: [2e4, 3e4],
        bearing_clearance_um: [5.0, 0.0],
        cross_bearing_stiffness_n_per_m: Some([2e8, 3e8]),
        ..MdofConfig::default()
    }
}

/// `n` trajectories of `model` (loads over [0.02, 0.10], two wear states of the synthetic
/// pair, its tables with the model's channels) with the model parameters `mp`.
fn sweep(
    model: ModelKind,
    mp: [f64; MODEL_PARAMS],
    precision: Precision,
    n: usize,
    periods: u32,
    transient: u32,
) -> EnsembleProblem {
    let tables = vec![
        pair_table_for(model, 128, 0.0, false),
        pair_table_for(model, 128, 0.2, false),
    ];
    let trajectories = (0..n)
        .map(|i| TrajectoryParams {
            load: 0.02 + 0.08 * (i / 2) as f64 / (n / 2 - 1).max(1) as f64,
            stiffness_index: (i % 2) as u32,
            model_params: mp,
            ..TrajectoryParams::study_light_load()
        })
        .collect();
    EnsembleProblem {
        model,
        settings: settings(precision, periods, transient, 32),
        psi_rad: 0.0,
        tables,
        trajectories,
        initial_states: None,
    }
}

/// The planar model's parameters for `m` and `mu`.
fn planar_params(m: MdofConfig, mu: f64) -> [f64; MODEL_PARAMS] {
    ModelKind::Planar
        .setup(&config(m, mu))
        .unwrap()
        .model_params
}

/// Bits of the first `k` components of every Poincaré point and final state, the series,
/// the statistics and the Lyapunov sums.
fn bits(s: &EnsembleSolution, k: usize) -> Vec<Vec<u64>> {
    let b = |v: &mut dyn Iterator<Item = f64>| v.map(f64::to_bits).collect::<Vec<u64>>();
    vec![
        b(&mut s.poincare.chunks(s.dim).flat_map(|c| c[..k].to_vec())),
        b(&mut s.final_state.iter().flat_map(|c| c[..k].to_vec())),
        b(&mut s.series.iter().copied()),
        b(&mut s.stats.iter().copied()),
        b(&mut s.lyapunov_log_sum.iter().copied()),
    ]
}

#[test]
fn mu_zero_is_the_mdof_model_bit_for_bit_and_the_cross_motion_stays_zero() {
    let planar = planar_params(six_dof(), 0.0);
    let mdof = ModelKind::Mdof
        .setup(&config(six_dof(), 0.0))
        .unwrap()
        .model_params;
    assert_eq!(planar[param::MDOF..param::MDOF + 16], mdof[..16]);
    assert!(planar[param::MUX1] > 0.0 && planar[param::KAPPAX2] > 0.0);
    let cross_zero = |s: &EnsembleSolution, what: &str| {
        assert_eq!(s.dim, 14);
        let all = s
            .poincare
            .chunks(14)
            .chain(s.final_state.iter().map(|v| &v[..]));
        for c in all {
            assert!(c[10..].iter().all(|v| *v == 0.0), "{what}: {:?}", &c[10..]);
        }
    };
    for precision in [Precision::F64, Precision::F32] {
        let p = sweep(ModelKind::Planar, planar, precision, 64, 120, 60);
        let m = sweep(ModelKind::Mdof, mdof, precision, 64, 120, 60);
        for be in [CpuBackend::new(), CpuBackend::scalar()] {
            let a = be.solve(&p, &|_| {}).unwrap();
            let b = be.solve(&m, &|_| {}).unwrap();
            assert_eq!(a.status, b.status);
            let what = format!("{precision} {}", be.name());
            assert_eq!(bits(&a, 10), bits(&b, 10), "{what}");
            cross_zero(&a, &what);
        }
    }
    let p = sweep(ModelKind::Planar, planar, Precision::F32, 64, 120, 60);
    let m = sweep(ModelKind::Mdof, mdof, Precision::F32, 64, 120, 60);
    let g = gpu(GpuOptions::default());
    let (a, b) = (g.solve(&p, &|_| {}).unwrap(), g.solve(&m, &|_| {}).unwrap());
    assert_eq!(bits(&a, 10), bits(&b, 10), "GPU f32");
    cross_zero(&a, "GPU f32");
    // And friction moves the bodies across the line of action (the test is not vacuous).
    let f = sweep(
        ModelKind::Planar,
        planar_params(six_dof(), 0.05),
        Precision::F64,
        8,
        60,
        20,
    );
    let s = CpuBackend::new().solve(&f, &|_| {}).unwrap();
    assert!(s
        .final_state
        .iter()
        .all(|v| v[st::X1] != 0.0 && v[st::X2] != 0.0));
}

#[test]
fn rigid_bearings_are_the_friction_model_and_stiff_ones_approach_it() {
    let rigid = MdofConfig {
        cross_bearing_stiffness_n_per_m: Some([f64::INFINITY; 2]),
        ..MdofConfig::rigid()
    };
    let mu = 0.05;
    let friction = ModelKind::Friction
        .setup(&config(rigid.clone(), mu))
        .unwrap()
        .model_params;
    let planar = planar_params(rigid, mu);
    assert_eq!(planar[param::MUX1], 0.0);
    for precision in [Precision::F64, Precision::F32] {
        let a = CpuBackend::new()
            .solve(
                &sweep(ModelKind::Friction, friction, precision, 64, 120, 60),
                &|_| {},
            )
            .unwrap();
        let b = CpuBackend::new()
            .solve(
                &sweep(ModelKind::Planar, planar, precision, 64, 120, 60),
                &|_| {},
            )
            .unwrap();
        assert_eq!(a.status, b.status);
        assert_eq!(bits(&a, 2), bits(&b, 2), "{precision}");
        assert!(b
            .poincare
            .chunks(14)
            .all(|c| c[2..].iter().all(|v| *v == 0.0)));
    }
    // Finite bearings (along and across) at 1e11 and 1e12 N/m: as for the multi-DOF model the
    // bearing deflections scale as F_m / kappa (kappa = k_b / K_m, about 1e3 and 1e4 here), so
    // the periodic Poincaré points of x move by O(1/kappa): below 1e-2 at 1e11 N/m and at
    // least 5x less a decade stiffer (the multi-DOF test's bound; the cross motion feeds
    // nothing back, so it adds no term of its own).
    let reference = CpuBackend::new()
        .solve(
            &sweep(ModelKind::Friction, friction, Precision::F64, 64, 400, 300),
            &|_| {},
        )
        .unwrap();
    let ids = periodic_ids(&reference, 1e-12);
    assert!(ids.len() > 20, "{} periodic", ids.len());
    let mut diffs = vec![];
    for k in [1e11, 1e12] {
        let m = MdofConfig {
            bearing_stiffness_n_per_m: [k; 2],
            bearing_damping_ratio: [0.05; 2],
            ..MdofConfig::default()
        };
        let p = sweep(
            ModelKind::Planar,
            planar_params(m, mu),
            Precision::F64,
            64,
            400,
            300,
        );
        let b = CpuBackend::new().solve(&p, &|_| {}).unwrap();
        let mut d: Vec<f64> = ids
            .iter()
            .map(|&i| max_poincare_diff(&reference, &b, &[i]))
            .collect();
        d.sort_by(f64::total_cmp);
        diffs.push(d[d.len() / 2]);
    }
    println!(
        "planar vs friction, median Poincaré difference at 1e11, 1e12 N/m: {:.3e}, {:.3e}",
        diffs[0], diffs[1]
    );
    assert!(diffs[0] < 1e-2, "{diffs:?}");
    assert!(diffs[1] < diffs[0] / 5.0, "{diffs:?}");
}

/// The study pair's planar tables at `S = 128` (the default configuration, unworn).
fn study_table(config: &Config) -> gearwear::dynamics::PhaseTable {
    let phase =
        gearwear::contact::PairPhase::build(config, None, config.stiffness.samples_per_period)
            .unwrap();
    StiffnessCurve::pairwise("study pair", phase, None)
        .unwrap()
        .with_model(ModelKind::Planar)
        .unwrap()
        .table(128)
        .unwrap()
}

#[test]
fn the_cross_force_of_a_pair_reverses_at_the_pitch_point() {
    let config = config(MdofConfig::default(), 0.05);
    let pair = gearwear::gear::GearPair::new(&config).unwrap();
    // One trajectory in permanent contact (as the friction model's test), every RK4 step
    // recorded over the last two periods.
    let steps = 128;
    let mut s = settings(Precision::F64, 60, 40, 2);
    s.series_samples_per_period = steps;
    s.series_periods = 2;
    let mut t = TrajectoryParams::study_light_load();
    t.load = 0.4;
    t.fh = 0.02;
    t.omega = 0.35;
    t.model_params = ModelKind::Planar.setup(&config).unwrap().model_params;
    assert_eq!(t.model_params[param::MU], 0.05);
    let p = EnsembleProblem {
        model: ModelKind::Planar,
        settings: s,
        psi_rad: 0.0,
        tables: vec![study_table(&config)],
        trajectories: vec![t],
        initial_states: None,
    };
    let sol = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    assert_eq!(sol.status[0], TrajectoryStatus::Finished);
    let rows = node_rows::<f64>(&p.tables[0], &forcing_nodes(steps, p.psi_rad));
    let c = consts_in::<PlanarModel, f64>(&p.trajectories[0]);
    // The force history: each slot's cross force at every recorded step (node 2k); it depends
    // on the state through x alone.
    let history: Vec<(f64, [f64; 3])> = sol
        .series_of(0)
        .iter()
        .take(steps as usize)
        .enumerate()
        .map(|(k, &x)| {
            let ph = phase_at::<PlanarModel>(&rows, 2 * k);
            let mut y = [0.0; 14];
            y[0] = x;
            (k as f64 / steps as f64, friction_forces::<f64>(&c, &ph, &y))
        })
        .collect();
    // The pitch point from the geometry, rho_1 = r_b1 tan(alpha_w) (as the friction test).
    let rho1p = pair.driving.base_radius_m * pair.working_pressure_angle_rad.tan();
    let sp = rho1p - pair.driving.active_start_roll_m;
    let j = (sp / pair.base_pitch_m).floor() as usize;
    let yp = sp / pair.base_pitch_m - j as f64;
    let dzeta =
        pair.base_pitch_m * (1.0 / pair.driving.base_radius_m + 1.0 / pair.driven.base_radius_m);
    let band = 3.0 * FRICTION_SIGN_BAND / dzeta;
    let mut seen = [0, 0];
    for (y, f) in &history {
        assert!(f[j] != 0.0, "slot {j} in contact at y = {y}");
        if *y < yp - band {
            assert!(f[j] < 0.0, "approach y = {y}: {}", f[j]);
            seen[0] += 1;
        } else if *y > yp + band {
            assert!(f[j] > 0.0, "recess y = {y}: {}", f[j]);
            seen[1] += 1;
        }
    }
    assert!(seen[0] > 0 && seen[1] > 0, "{seen:?}");
    let changes: Vec<f64> = history
        .windows(2)
        .filter(|w| w[0].1[j].signum() != w[1].1[j].signum())
        .map(|w| 0.5 * (w[0].0 + w[1].0))
        .collect();
    assert_eq!(changes.len(), 1, "{changes:?}");
    assert!(
        (changes[0] - yp).abs() <= 0.5 / steps as f64,
        "{changes:?} vs {yp}"
    );
    // The bodies move across the line of action, driven by equal and opposite forces: at the
    // end of the run (node 0) each body's bearing-plus-inertia force
    // `x_i'' / mu_xi + gamma_xi x_i' + kappa_xi x_i` is the pairs' friction force, `+` on the
    // driving gear and `-` on the driven one (over `K_m l`), to rounding.
    let end: [f64; 14] = sol.final_state[0].clone().try_into().unwrap();
    assert!(end[st::X1] != 0.0 && end[st::X2] != 0.0, "{:?}", &end[10..]);
    let ph = phase_at::<PlanarModel>(&rows, 0);
    let (dy, _) = PlanarModel::rhs(&c, &ph, &end);
    let mp = &p.trajectories[0].model_params;
    let body = |i: usize| {
        let (x, v, a) =
            [(st::X1, st::VX1), (st::X2, st::VX2)].map(|(x, v)| (end[x], end[v], dy[v]))[i];
        a / mp[param::MUX1 + i] + mp[param::GAMMAX1 + i] * v + mp[param::KAPPAX1 + i] * x
    };
    let total: f64 = friction_forces::<f64>(&c, &ph, &end).iter().sum();
    println!(
        "cross forces at the end: {} / {} (friction {total})",
        body(0),
        body(1)
    );
    assert!(
        (body(0) - total).abs() < 1e-9 * total.abs(),
        "{} vs {total}",
        body(0)
    );
    assert!(
        (body(1) + total).abs() < 1e-9 * total.abs(),
        "{} vs {total}",
        body(1)
    );
}

/// A single pair: slot 0 of the study pair at mesh phase 1/2 carrying `F = 1000 N` with
/// `mu = 0.05`, before the pitch point (the friction test's hand calculation: the sliding
/// `zeta = -0.26602`, `sg = tanh(zeta / 0.01) = -1` to 1e-20). Cross force on the driving gear:
/// `mu F sg = -50 N` (on the driven gear +50 N); with the bodies at rest across the line of
/// action its acceleration is `-50 N / m_1`.
#[test]
fn a_single_pairs_cross_force_matches_the_hand_calculation() {
    let config = config(MdofConfig::default(), 0.05);
    let table = study_table(&config);
    let sys = system_for(&config, ModelKind::Planar).unwrap();
    let (km, l) = (sys.mesh_stiffness_mean_n_per_m, sys.reference_length_m);
    let mut t = TrajectoryParams::study_light_load();
    t.model_params = ModelKind::Planar.setup(&config).unwrap().model_params;
    let c = consts_in::<PlanarModel, f64>(&t);
    let rows = node_rows::<f64>(&table, &forcing_nodes(128, 0.0));
    let mut ph = phase_at::<PlanarModel>(&rows, 128);
    for ch in [3, 5] {
        ph[ch] = 0.0; // kbar_1, kbar_2
    }
    ph[1] = 1.0;
    let force = 1000.0;
    let mut y = PlanarModel::initial_state(&t);
    y[0] = t.backlash + ph[2] + force / (km * l);
    let f = friction_forces::<f64>(&c, &ph, &y);
    let f0 = f[0] * km * l;
    println!("cross force of the pair on the driving gear: {f0:.9} N");
    assert!((f0 - (-50.0)).abs() < 1e-9 * 50.0, "{f0}");
    assert_eq!([f[1], f[2]], [0.0, 0.0]);
    // m_1 x_1'' in newtons: x_1'' over l omega_n^2 = l K_m / m_e.
    let (dy, _) = PlanarModel::rhs(&c, &ph, &y);
    let a1 = dy[st::VX1] * l * km / sys.equivalent_mass_kg * sys.masses_kg[0];
    let a2 = dy[st::VX2] * l * km / sys.equivalent_mass_kg * sys.masses_kg[1];
    println!("m_1 x_1'' = {a1:.9} N, m_2 x_2'' = {a2:.9} N");
    assert!((a1 - (-50.0)).abs() < 1e-9 * 50.0, "{a1}");
    assert!((a2 - 50.0).abs() < 1e-9 * 50.0, "{a2}");
}

#[test]
fn the_gpu_is_the_cpu_bit_for_bit_in_f32_and_to_1e9_in_f64() {
    let mp = planar_params(six_dof(), 0.1);
    let p = sweep(ModelKind::Planar, mp, Precision::F32, 256, 120, 60);
    let c = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    let g = gpu(GpuOptions::default()).solve(&p, &|_| {}).unwrap();
    assert_eq!(c.status, g.status);
    assert_eq!(
        c.poincare, g.poincare,
        "f32 Poincaré points (every coordinate)"
    );
    assert_eq!(c.series, g.series, "f32 series");
    assert_eq!(c.stats, g.stats, "f32 statistics");
    assert_eq!(c.final_state, g.final_state, "f32 final states");
    // f64: with 20 % shaft and 5 % bearing damping (as the multi-DOF test) the transient is
    // over in 500 periods; every periodic trajectory within 1e-9 (the f64 GPU's own rounding
    // of the same operations, as the multi-DOF model's).
    let mp = planar_params(
        MdofConfig {
            shaft_damping_ratio: [0.2; 2],
            bearing_damping_ratio: [0.05; 2],
            ..six_dof()
        },
        0.05,
    );
    let p = sweep(ModelKind::Planar, mp, Precision::F64, 256, 600, 500);
    let c = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    let g = gpu_f64(GpuOptions::default()).solve(&p, &|_| {}).unwrap();
    assert!(g.status.iter().all(|s| *s == TrajectoryStatus::Finished));
    let ids = periodic_ids(&c, 1e-12);
    assert!(ids.len() > 20, "{} periodic", ids.len());
    let close = ids
        .iter()
        .filter(|&&i| max_poincare_diff(&c, &g, &[i]) < 1e-9)
        .count();
    println!("planar f64: {close} of {} periodic within 1e-9", ids.len());
    assert_eq!(close, ids.len());
}

/// The undamped linearisation's natural frequencies, from an eigen-analysis built here: the
/// mass matrix `diag(I_m, I_1, I_2, I_L, m_1, m_2, m_1, m_2)` and the stiffness matrix of the
/// potential `K_m delta^2 / 2 + sum k_bi y_i^2 / 2 + sum k_xi x_i^2 / 2 + sum k_si phi_i^2 / 2`
/// with `delta = r_b1 theta_1 - r_b2 theta_2 + y_1 - y_2` (docs/models.md), from the masses,
/// inertias, radii and stiffnesses the lumped system reports; `SymmetricEigen` of
/// `M^-1/2 K M^-1/2`, the drive train's zero mode dropped.
fn independent_frequencies(sys: &gearwear::dynamics::lumped::LumpedSystem) -> Vec<f64> {
    use nalgebra::{DMatrix, DVector, SymmetricEigen};
    let [jm, jl] = [
        sys.end_inertias_kg_m2[0].unwrap(),
        sys.end_inertias_kg_m2[1].unwrap(),
    ];
    let [m1, m2] = sys.masses_kg;
    let [i1, i2] = sys.inertias_kg_m2;
    let mass = DVector::from_vec(vec![jm, i1, i2, jl, m1, m2, m1, m2]);
    let mut k = DMatrix::<f64>::zeros(8, 8);
    // theta_m, theta_1, theta_2, theta_L, y_1, y_2, x_1, x_2.
    let g = [
        0.0,
        sys.base_radius_m[0],
        -sys.base_radius_m[1],
        0.0,
        1.0,
        -1.0,
        0.0,
        0.0,
    ];
    for a in 0..8 {
        for b in 0..8 {
            k[(a, b)] += sys.mesh_stiffness_mean_n_per_m * g[a] * g[b];
        }
    }
    let [ks1, ks2] = sys.shaft_stiffness_n_m_per_rad;
    for (a, b, ks) in [(0, 1, ks1), (2, 3, ks2)] {
        k[(a, a)] += ks;
        k[(b, b)] += ks;
        k[(a, b)] -= ks;
        k[(b, a)] -= ks;
    }
    k[(4, 4)] += sys.bearing_stiffness_n_per_m[0];
    k[(5, 5)] += sys.bearing_stiffness_n_per_m[1];
    k[(6, 6)] += sys.cross_bearing_stiffness_n_per_m[0];
    k[(7, 7)] += sys.cross_bearing_stiffness_n_per_m[1];
    let s = DMatrix::from_fn(8, 8, |a, b| k[(a, b)] / (mass[a] * mass[b]).sqrt());
    let mut lam: Vec<f64> = SymmetricEigen::new(s).eigenvalues.iter().copied().collect();
    lam.sort_by(f64::total_cmp);
    lam[1..].iter().map(|l| l.sqrt()).collect()
}

#[test]
fn the_modes_include_the_cross_bearings_against_an_independent_eigen_analysis() {
    let config = config(six_dof(), 0.05);
    let sys = system_for(&config, ModelKind::Planar).unwrap();
    let (names, w, shapes) = sys.modes();
    assert_eq!(
        names,
        ["theta_m", "theta_1", "theta_2", "theta_L", "y_1", "y_2", "x_1", "x_2"]
    );
    let want = independent_frequencies(&sys);
    println!(
        "planar modes: {:.2?} Hz",
        w.iter()
            .map(|w| w / std::f64::consts::TAU)
            .collect::<Vec<_>>()
    );
    assert_eq!(w.len(), 7);
    assert_eq!(shapes.len(), 7);
    for (a, b) in w.iter().zip(&want) {
        assert!((a - b).abs() < 1e-9 * b, "{a} vs {b}");
    }
    // The cross modes are the bearings' own oscillators sqrt(k_xi / m_i) (hand formula: the
    // normal mesh force does not depend on x_i), each a pure x_i mode.
    for i in 0..2 {
        let wx = (sys.cross_bearing_stiffness_n_per_m[i] / sys.masses_kg[i]).sqrt();
        let m = w.iter().position(|v| (v - wx).abs() < 1e-9 * wx);
        let m = m.unwrap_or_else(|| panic!("no mode at {wx} rad/s in {w:?}"));
        assert_eq!(shapes[m][6 + i], 1.0);
        assert!(shapes[m]
            .iter()
            .enumerate()
            .all(|(k, v)| k == 6 + i || v.abs() < 1e-9));
    }
    // The multi-DOF model of the same section has the five others, unchanged.
    let (_, wm, _) = system_for(&config, ModelKind::Mdof).unwrap().modes();
    assert_eq!(wm.len(), 5);
    for v in &wm {
        assert!(w.iter().any(|u| (u - v).abs() < 1e-9 * v), "{v}");
    }
    // The Campbell table lists every mode, the cross ones included, and the report names the
    // cross bearings.
    let r = ModesReport::new(&sys, ModelKind::Planar, 3);
    assert_eq!(r.campbell.len(), 7 * 3);
    assert!(r
        .campbell
        .iter()
        .any(|c| (c.frequency_hz * std::f64::consts::TAU
            - (sys.cross_bearing_stiffness_n_per_m[0] / sys.masses_kg[0]).sqrt())
        .abs()
            < 1e-6));
    let cross = r.cross_bearing_stiffness_n_per_m.as_ref().unwrap();
    assert_eq!((cross.driving, cross.driven), (Some(2e8), Some(3e8)));
    assert!(ModesReport::new(
        &system_for(&config, ModelKind::Mdof).unwrap(),
        ModelKind::Mdof,
        3
    )
    .cross_bearing_stiffness_n_per_m
    .is_none());
}

#[test]
fn the_cross_bearings_default_to_the_along_line_ones_and_are_checked_naming_the_field() {
    let sys = system_for(&config(MdofConfig::default(), 0.05), ModelKind::Planar).unwrap();
    assert_eq!(
        sys.cross_bearing_stiffness_n_per_m,
        sys.bearing_stiffness_n_per_m
    );
    assert_eq!(
        sys.cross_bearing_damping_n_s_per_m,
        sys.bearing_damping_n_s_per_m
    );
    let e = Config::from_toml_str("[mdof]\ncross_bearing_stiffness_n_per_m = [5e8, -1.0]\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("mdof.cross_bearing_stiffness_n_per_m[1]") && e.contains("-1"),
        "{e}"
    );
    let e = Config::from_toml_str("[mdof]\ncross_bearing_damping_ratio = [0.02, 11.0]\n")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("mdof.cross_bearing_damping_ratio[1]") && e.contains("[0, 10]"),
        "{e}"
    );
    assert_eq!(ModelKind::Planar.sweepable(), ["friction_coefficient"]);
}

/// `model_params` grew from 16 to 24 entries: a model using at most 16 is written as before
/// (so the files and run ids of the older models are unchanged), the planar model's 24 are
/// written in full, and both read back to the same values.
#[test]
fn model_params_are_written_as_sixteen_entries_for_the_models_that_use_sixteen() {
    let with = |mp: [f64; MODEL_PARAMS]| TrajectoryParams {
        model_params: mp,
        ..TrajectoryParams::study_light_load()
    };
    let mdof = with(
        ModelKind::Mdof
            .setup(&Config::default())
            .unwrap()
            .model_params,
    );
    let planar = with(planar_params(MdofConfig::default(), 0.05));
    for (t, n) in [(mdof, 16), (planar, 24), (with([0.0; MODEL_PARAMS]), 16)] {
        let v = serde_json::to_value(t).unwrap();
        assert_eq!(v["model_params"].as_array().unwrap().len(), n);
        assert_eq!(serde_json::from_value::<TrajectoryParams>(v).unwrap(), t);
    }
}
