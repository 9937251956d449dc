//! The torsional–lateral multi-degree-of-freedom model (issue 11) against its limits and
//! across backends.
//!
//! * Rigid bearings and no shafts: the `x` equation performs the pair-wise model's operations
//!   and adds an exact 0 (`mu_i = 0`, every shaft coefficient 0; see `dynamics::model::mdof`),
//!   so the headline coordinate, the series and the Lyapunov sums equal the pair-wise model's
//!   **bit for bit** (a stronger form of "to round-off in f64"), in f64 and f32, on every CPU
//!   path and on the GPU in f32. A finite but very stiff bearing converges to it as `F_m/kappa`.
//! * The undamped linearisation at the mean mesh stiffness: the eigenvalues of the model's own
//!   Jacobian (its `tangent`) are the natural frequencies of the nalgebra eigen-analysis of the
//!   physical `M`, `K` matrices (`LumpedSystem::modes`), to 1e-9 relative.
//! * Energy: undamped, constant stiffness, no forcing: the energy of the relative coordinates
//!   is conserved to the RK4 truncation error (drift falls as `h^4`).
//! * CPU and GPU: f32 bit for bit on lavapipe, f64 within 1e-9 on every periodic trajectory,
//!   >= 99 % the same class.

use crate::gpu_support;

use gearwear::analysis::classify;
use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::GpuOptions;
use gearwear::backend::{Backend, EnsembleSolution, TrajectoryStatus};
use gearwear::config::Config;
use gearwear::dynamics::lumped::{LumpedSystem, MdofConfig};
use gearwear::dynamics::model::mdof::{param, s};
use gearwear::dynamics::model::{MdofModel, Model};
use gearwear::dynamics::{
    EnsembleProblem, IntegrationSettings, ModelKind, Precision, TrajectoryParams,
};
use gpu_support::*;

/// The study pair's lumped system for `mdof` (default bearings unless given).
fn study_system(m: MdofConfig) -> LumpedSystem {
    let config = Config {
        mdof: m,
        ..Config::default()
    };
    LumpedSystem::from_config(&config).unwrap()
}

/// Bearings at the default 5e8 N/m plus motor and load shafts (the 6-DOF configuration).
fn six_dof() -> MdofConfig {
    MdofConfig {
        motor_inertia_kg_m2: Some(2e-3),
        load_inertia_kg_m2: Some(5e-3),
        shaft_stiffness_n_m_per_rad: [2e4, 3e4],
        bearing_clearance_um: [5.0, 0.0],
        ..MdofConfig::default()
    }
}

/// `n` pair-wise trajectories (loads over [0.02, 0.10], two relief amounts) as `model` with
/// the model parameters `mp`.
fn sweep(
    model: ModelKind,
    mp: [f64; gearwear::dynamics::params::MODEL_PARAMS],
    precision: Precision,
    n: usize,
    periods: u32,
    transient: u32,
) -> EnsembleProblem {
    let tables = vec![pair_table(128, 0.0, false), pair_table(128, 0.2, false)];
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

fn headline_bits(s: &EnsembleSolution) -> (Vec<u64>, Vec<u64>, Vec<u64>) {
    let mut p = vec![];
    for i in 0..s.len {
        for c in s.poincare_of(i) {
            p.push(c[0].to_bits());
            p.push(c[1].to_bits());
        }
    }
    (
        p,
        s.series.iter().map(|v| v.to_bits()).collect(),
        s.lyapunov_log_sum.iter().map(|v| v.to_bits()).collect(),
    )
}

#[test]
fn rigid_bearings_without_shafts_are_the_pairwise_model_bit_for_bit() {
    let rigid = study_system(MdofConfig::rigid()).model_params();
    assert!(rigid[param::MU1] == 0.0 && rigid[param::MU2] == 0.0);
    for precision in [Precision::F64, Precision::F32] {
        let pw = sweep(
            ModelKind::Pairwise,
            [0.0; gearwear::dynamics::params::MODEL_PARAMS],
            precision,
            200,
            120,
            60,
        );
        let md = sweep(ModelKind::Mdof, rigid, precision, 200, 120, 60);
        let a = CpuBackend::new().solve(&pw, &|_| {}).unwrap();
        for be in [CpuBackend::new(), CpuBackend::scalar()] {
            let b = be.solve(&md, &|_| {}).unwrap();
            assert_eq!(b.dim, 10);
            assert_eq!(a.status, b.status);
            assert_eq!(
                headline_bits(&a),
                headline_bits(&b),
                "{precision} {}",
                be.name()
            );
            // The bearing and shaft coordinates never move.
            assert!(b
                .poincare
                .chunks(10)
                .all(|c| c[2..].iter().all(|v| *v == 0.0)));
        }
    }
    let pw = sweep(
        ModelKind::Pairwise,
        [0.0; gearwear::dynamics::params::MODEL_PARAMS],
        Precision::F32,
        256,
        120,
        60,
    );
    let md = sweep(ModelKind::Mdof, rigid, Precision::F32, 256, 120, 60);
    let a = CpuBackend::new().solve(&pw, &|_| {}).unwrap();
    let g = gpu(GpuOptions::default()).solve(&md, &|_| {}).unwrap();
    assert_eq!(
        headline_bits(&a).0,
        headline_bits(&g).0,
        "GPU f32 mdof vs CPU pair-wise"
    );
    assert_eq!(a.series, g.series);
}

#[test]
fn a_very_stiff_bearing_approaches_the_rigid_one() {
    // kappa = k_b / K_m; the bearing deflections scale as F_m / kappa, so the periodic
    // Poincaré points move by O(1/kappa) (checked: factor ~10 per decade of stiffness).
    let rigid = sweep(
        ModelKind::Mdof,
        study_system(MdofConfig::rigid()).model_params(),
        Precision::F64,
        64,
        400,
        300,
    );
    let a = CpuBackend::new().solve(&rigid, &|_| {}).unwrap();
    let ids = periodic_ids(&a, 1e-12);
    assert!(ids.len() > 20, "{} periodic", ids.len());
    let mut diffs = vec![];
    for k in [1e11, 1e12] {
        let m = MdofConfig {
            bearing_stiffness_n_per_m: [k; 2],
            bearing_damping_ratio: [0.05; 2],
            ..MdofConfig::default()
        };
        let stiff = sweep(
            ModelKind::Mdof,
            study_system(m).model_params(),
            Precision::F64,
            64,
            400,
            300,
        );
        let b = CpuBackend::new().solve(&stiff, &|_| {}).unwrap();
        let mut d: Vec<f64> = ids
            .iter()
            .map(|&i| max_poincare_diff(&a, &b, &[i]))
            .collect();
        d.sort_by(f64::total_cmp);
        diffs.push(d[d.len() / 2]);
    }
    println!(
        "median Poincaré difference to rigid at 1e11, 1e12 N/m: {:.3e}, {:.3e}",
        diffs[0], diffs[1]
    );
    assert!(diffs[0] < 1e-2, "{diffs:?}");
    assert!(diffs[1] < diffs[0] / 5.0, "{diffs:?}");
}

/// The model's undamped linearisation about a state in drive-side contact with the mean
/// stiffness in slot 0: `q'' = -K_r q` for `q = (x, y1, y2, p1, p2)`, from the model's tangent.
fn model_stiffness(mp: [f64; gearwear::dynamics::params::MODEL_PARAMS]) -> nalgebra::DMatrix<f64> {
    let mut mp = mp;
    for i in [
        param::GAMMA1,
        param::GAMMA2,
        param::GAMMA_S1,
        param::GAMMA_S2,
    ] {
        mp[i] = 0.0;
    }
    let t = TrajectoryParams {
        damping: 0.0,
        model_params: mp,
        ..TrajectoryParams::study_light_load()
    };
    let c = MdofModel::consts(&t);
    let ph = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let mut y = MdofModel::initial_state(&t);
    y[s::X] = 0.6; // in drive-side contact (b = 0.5)
    y[s::Y1] -= 1.0; // outside any bearing clearance
    y[s::Y2] += 1.0;
    let (_, aux) = MdofModel::rhs(&c, &ph, &y);
    let pos = [s::X, s::Y1, s::Y2, s::P1, s::P2];
    let mut k = nalgebra::DMatrix::zeros(5, 5);
    for (j, &pj) in pos.iter().enumerate() {
        let mut d = [0.0; 10];
        d[pj] = 1.0;
        let dd = MdofModel::tangent(&c, &ph, &aux, &d);
        for (i, &pi) in pos.iter().enumerate() {
            k[(i, j)] = -dd[pi + 1];
        }
    }
    k
}

fn model_frequencies(sys: &LumpedSystem) -> Vec<f64> {
    let k = model_stiffness(sys.model_params());
    let mut w: Vec<f64> = k
        .complex_eigenvalues()
        .iter()
        .map(|z| {
            assert!(z.im.abs() < 1e-9 * z.re.abs().max(1.0), "{z}");
            z.re
        })
        .filter(|&l| l > 1e-12)
        .map(|l| l.sqrt() * sys.omega_n_rad_s)
        .collect();
    w.sort_by(f64::total_cmp);
    w
}

#[test]
fn linearised_model_has_the_natural_frequencies_of_the_mass_and_stiffness_matrices() {
    for (name, m, n) in [
        ("rigid", MdofConfig::rigid(), 1),
        ("bearings", MdofConfig::default(), 3),
        ("6-DOF", six_dof(), 5),
    ] {
        let sys = study_system(m);
        let (names, freqs, shapes) = sys.modes();
        let from_model = model_frequencies(&sys);
        println!(
            "{name}: {names:?} -> {:.2?} Hz",
            freqs
                .iter()
                .map(|w| w / std::f64::consts::TAU)
                .collect::<Vec<_>>()
        );
        assert_eq!(freqs.len(), n, "{name}");
        assert_eq!(from_model.len(), n, "{name}");
        assert_eq!(shapes.len(), n);
        for (a, b) in freqs.iter().zip(&from_model) {
            assert!((a - b).abs() < 1e-9 * a, "{name}: {a} vs {b}");
        }
    }
    // Rigid bearings, no shafts: the single-DOF omega_n exactly.
    let sys = study_system(MdofConfig::rigid());
    let (_, f, _) = sys.modes();
    assert!((f[0] - sys.omega_n_rad_s).abs() < 1e-9 * sys.omega_n_rad_s);
}

/// Energy of the undamped, unforced system without shafts in the model's coordinates
/// (`u = x - y1 + y2` the torsional relative coordinate, all over `K_m l^2`), for unit
/// constant mesh stiffness on both flanks.
fn energy(t: &TrajectoryParams, y: &[f64; 10]) -> f64 {
    let mp = &t.model_params;
    let b = t.backlash;
    let dz = |v: f64, c: f64| v - v.clamp(-c, c);
    let u = y[s::X] - y[s::Y1] + y[s::Y2];
    let du = y[s::V] - y[s::VY1] + y[s::VY2];
    let mesh = 0.5 * (y[s::X] - b).max(0.0).powi(2) + 0.5 * (y[s::X] + b).min(0.0).powi(2);
    let bearing =
        |i: usize, yi: f64| 0.5 * mp[param::KAPPA1 + i] * dz(yi, mp[param::CLEAR1 + i]).powi(2);
    0.5 * du * du
        + 0.5 * y[s::VY1].powi(2) / mp[param::MU1]
        + 0.5 * y[s::VY2].powi(2) / mp[param::MU2]
        + mesh
        + bearing(0, y[s::Y1])
        + bearing(1, y[s::Y2])
        - t.load * u
}

/// Largest relative energy drift over 50 mesh periods at `steps` RK4 steps per period.
fn energy_drift(t: &TrajectoryParams, steps: u32, v0: f64, edges: bool) -> f64 {
    use gearwear::dynamics::rk4::{rk4_step, StepSizes};
    let c = MdofModel::consts(t);
    let ph = [1.0, 1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0];
    let hs = StepSizes::<f64>::new(t.omega, steps);
    let mut y = MdofModel::initial_state(t);
    y[s::V] = v0; // 0.4: a large oscillation that leaves contact; 0.02: a small one
    y[s::VY1] = v0 / 2.0;
    let mut d = y;
    let e0 = energy(t, &y);
    let mut worst = 0.0_f64;
    let mut left_contact = false;
    for _ in 0..50 * steps {
        rk4_step::<MdofModel, f64, false>(&mut y, &mut d, &c, &hs, &[ph, ph, ph]);
        left_contact |= y[s::X] < 0.5;
        worst = worst.max((energy(t, &y) - e0).abs() / e0.abs());
    }
    assert_eq!(left_contact, edges, "crossing the backlash edge");
    worst
}

#[test]
fn undamped_constant_stiffness_model_conserves_energy() {
    let mut mp = study_system(MdofConfig {
        bearing_clearance_um: [2.0, 1.0],
        ..MdofConfig::default()
    })
    .model_params();
    mp[param::GAMMA1] = 0.0;
    mp[param::GAMMA2] = 0.0;
    let t = TrajectoryParams {
        damping: 0.0,
        fh: 0.0,
        load: 0.1,
        x0: 0.6,
        model_params: mp,
        ..TrajectoryParams::study_light_load()
    };
    let d1 = energy_drift(&t, 512, 0.4, true);
    let d2 = energy_drift(&t, 1024, 0.4, true);
    println!("relative energy drift over 50 periods with contact loss and clearances: S = 512 {d1:.2e}, S = 1024 {d2:.2e}");
    // The backlash and clearance edges are kinks of the force (a jump of its slope) that land
    // inside steps: there RK4 is third order, so the drift falls ~8x per halving of h (at
    // least 6x is asked, order >= 2.6), from a small level.
    assert!(d1 < 2e-4, "{d1:e}");
    assert!(d2 < d1 / 6.0, "{d1:e} -> {d2:e}");
    // Without edges (small motion in contact, no clearance) the flow is smooth and linear:
    // fourth order, and the drift is at the level of the truncation error.
    let mut smooth = t;
    smooth.model_params[param::CLEAR1] = 0.0;
    smooth.model_params[param::CLEAR2] = 0.0;
    let s1 = energy_drift(&smooth, 512, 0.02, false);
    let s2 = energy_drift(&smooth, 1024, 0.02, false);
    println!("smooth: S = 512 {s1:.2e}, S = 1024 {s2:.2e}");
    assert!(s1 < 1e-9, "{s1:e}");
    assert!(s2 < s1 / 12.0 || s2 < 1e-13, "{s1:e} -> {s2:e}");
}

#[test]
fn blocked_equals_scalar_for_the_mdof_model() {
    let mp = study_system(six_dof()).model_params();
    for precision in [Precision::F64, Precision::F32] {
        let p = sweep(ModelKind::Mdof, mp, precision, 300, 80, 40);
        let a = CpuBackend::new().solve(&p, &|_| {}).unwrap();
        let b = CpuBackend::scalar().solve(&p, &|_| {}).unwrap();
        assert_eq!(a.poincare, b.poincare, "{precision}");
        assert_eq!(a.series, b.series, "{precision}");
        assert_eq!(a.lyapunov_log_sum, b.lyapunov_log_sum, "{precision}");
    }
}

#[test]
fn gpu_agrees_with_cpu_for_the_mdof_model() {
    let mp = study_system(six_dof()).model_params();
    let p = sweep(ModelKind::Mdof, mp, Precision::F32, 4096, 300, 200);
    let c = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    let g = gpu(GpuOptions::default()).solve(&p, &|_| {}).unwrap();
    assert_eq!(c.status, g.status);
    if let Some(k) = (0..c.poincare.len()).find(|&k| c.poincare[k] != g.poincare[k]) {
        let w = c.poincare_points * c.dim;
        let (i, r) = (k / w, k % w);
        panic!(
            "f32 Poincaré points differ first at trajectory {i}, point {}, component {}: {} vs {}",
            r / c.dim,
            r % c.dim,
            c.poincare[k],
            g.poincare[k]
        );
    }
    assert_eq!(c.series, g.series, "f32 series bit for bit");
    let same = (0..p.len())
        .filter(|&i| classify(&c, i, &p).regime == classify(&g, i, &p).regime)
        .count();
    println!("mdof f32: {same} of {} same class", p.len());
    assert!(same * 100 >= 99 * p.len(), "{same} of {}", p.len());

    // f64: the shaft modes (458 and 892 Hz, w_h 0.09 and 0.17) decay over hundreds of mesh
    // periods at 1 % damping; with 20 % shaft and 5 % bearing damping the transient is over
    // in 500 periods and the periodic trajectories can be compared to 1e-9.
    let mp = study_system(MdofConfig {
        shaft_damping_ratio: [0.2; 2],
        bearing_damping_ratio: [0.05; 2],
        ..six_dof()
    })
    .model_params();
    let p = sweep(ModelKind::Mdof, mp, Precision::F64, 1024, 600, 500);
    let c = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    let g = gpu_f64(GpuOptions::default()).solve(&p, &|_| {}).unwrap();
    assert!(g.status.iter().all(|s| *s == TrajectoryStatus::Finished));
    let ids = periodic_ids(&c, 1e-12);
    assert!(ids.len() > 100, "{} periodic", ids.len());
    let close = ids
        .iter()
        .filter(|&&i| max_poincare_diff(&c, &g, &[i]) < 1e-9)
        .count();
    let same = (0..p.len())
        .filter(|&i| classify(&c, i, &p).regime == classify(&g, i, &p).regime)
        .count();
    println!(
        "mdof f64: {close} of {} periodic within 1e-9, {same} of {} same class",
        ids.len(),
        p.len()
    );
    assert!(same * 100 >= 99 * p.len(), "{same} of {}", p.len());
    // The header's claim, for all of them: with the shaft and bearing modes damped out no
    // periodic trajectory switches attractor here (measured: 809 of 809 within 1e-9).
    assert_eq!(
        close,
        ids.len(),
        "{close} of {} periodic within 1e-9",
        ids.len()
    );
}

#[test]
fn bad_mdof_input_is_rejected_naming_the_field() {
    let err = |m: MdofConfig| m.validate().unwrap_err().to_string();
    let e = err(MdofConfig {
        motor_inertia_kg_m2: Some(0.0),
        shaft_stiffness_n_m_per_rad: [1e4, 0.0],
        ..MdofConfig::default()
    });
    assert!(e.contains("mdof.motor_inertia_kg_m2"), "{e}");
    let e = err(MdofConfig {
        load_inertia_kg_m2: Some(-1.0),
        shaft_stiffness_n_m_per_rad: [0.0, 1e4],
        ..MdofConfig::default()
    });
    assert!(e.contains("mdof.load_inertia_kg_m2"), "{e}");
    let e = err(MdofConfig {
        bearing_stiffness_n_per_m: [5e8, -1.0],
        ..MdofConfig::default()
    });
    assert!(e.contains("mdof.bearing_stiffness_n_per_m[1]"), "{e}");
    let e = err(MdofConfig {
        bearing_stiffness_n_per_m: [f64::INFINITY, 5e8],
        bearing_clearance_um: [3.0, 0.0],
        ..MdofConfig::default()
    });
    assert!(e.contains("mdof.bearing_clearance_um[0]"), "{e}");
    let e = err(MdofConfig {
        motor_inertia_kg_m2: Some(1e-3),
        shaft_stiffness_n_m_per_rad: [-5.0, 0.0],
        ..MdofConfig::default()
    });
    assert!(e.contains("mdof.shaft_stiffness_n_m_per_rad[0]"), "{e}");
    let e = err(MdofConfig {
        shaft_stiffness_n_m_per_rad: [0.0, 1e4],
        ..MdofConfig::default()
    });
    assert!(e.contains("mdof.shaft_stiffness_n_m_per_rad[1]"), "{e}");
    // From the file: the key and the value.
    let toml = "[mdof]\nmotor_inertia_kg_m2 = 0.0\n";
    let c: Config = toml::from_str(toml).unwrap();
    let e = c.validate().unwrap_err().to_string();
    assert!(e.contains("mdof.motor_inertia_kg_m2"), "{e}");
}

#[test]
fn mdof_section_round_trips_without_nulls() {
    // TOML `inf` is a rigid bearing; JSON (manifests, summaries) carries it as "inf", and
    // absent inertias are omitted, so no output file holds a null.
    let c: Config = toml::from_str(
        "[mdof]\nbearing_stiffness_n_per_m = [inf, 3e8]\nload_inertia_kg_m2 = 0.01\n\
         shaft_stiffness_n_m_per_rad = [0.0, 1e4]\n",
    )
    .unwrap();
    c.validate().unwrap();
    assert_eq!(c.mdof.bearing_stiffness_n_per_m, [f64::INFINITY, 3e8]);
    let json = serde_json::to_string(&c).unwrap();
    assert!(!json.contains("null"), "{json}");
    assert!(json.contains("\"inf\""), "{json}");
    let back: Config = serde_json::from_str(&json).unwrap();
    assert_eq!(back, c);
    let d = serde_json::to_string(&Config::default()).unwrap();
    assert!(!d.contains("null"), "{d}");
    // The commented default configuration parses back.
    let text = Config::default().to_commented_toml();
    let again: Config = toml::from_str(&text).unwrap();
    assert_eq!(again, Config::default());
}

/// `problem` with `periods` mesh periods, none discarded, its last `points` sections kept.
fn resettled(problem: &EnsembleProblem, periods: u32, points: u32) -> EnsembleProblem {
    let mut p = problem.clone();
    p.settings.periods = periods;
    p.settings.transient = periods - points;
    p.settings.poincare_points = points;
    p.settings.series_periods = 0;
    p.settings.series_samples_per_period = 0;
    p.settings.lyapunov = false;
    p
}

#[test]
fn a_chain_of_solves_carrying_the_whole_state_is_one_long_solve_bit_for_bit() {
    // The phase tables and the forcing are tabulated per mesh period and time is never
    // accumulated, so restarting at a period boundary from the final state repeats the long
    // run's arithmetic exactly: the 10-dimensional state (bearings, shafts) carries over.
    let mp = study_system(six_dof()).model_params();
    for precision in [Precision::F64, Precision::F32] {
        let base = sweep(ModelKind::Mdof, mp, precision, 96, 2, 1);
        let long = resettled(&base, 60, 30);
        let first = resettled(&base, 30, 1);
        let cpu = CpuBackend::new();
        let l = cpu.solve(&long, &|_| {}).unwrap();
        let a = cpu.solve(&first, &|_| {}).unwrap();
        let mut second = resettled(&base, 30, 30);
        second.initial_states = Some(a.final_state.concat());
        // The bearings and shafts have moved: the given state is not the model's rest state.
        assert!(a
            .final_state
            .iter()
            .any(|y| y[2..].iter().any(|v| *v != 0.0)));
        let b = cpu.solve(&second, &|_| {}).unwrap();
        assert_eq!(l.poincare, b.poincare, "{precision}: chained vs long");
        assert_eq!(l.final_state, b.final_state, "{precision}");
        let s = CpuBackend::scalar().solve(&second, &|_| {}).unwrap();
        assert_eq!(s.poincare, b.poincare, "{precision}: scalar path");
        if precision == Precision::F32 {
            let g = gpu(GpuOptions::default()).solve(&second, &|_| {}).unwrap();
            assert_eq!(g.poincare, b.poincare, "GPU f32 honours the given states");
        }
    }
}

#[test]
fn given_initial_states_are_checked_naming_the_component() {
    let mp = study_system(six_dof()).model_params();
    let mut p = resettled(&sweep(ModelKind::Mdof, mp, Precision::F64, 4, 2, 1), 4, 2);
    p.initial_states = Some(vec![0.0; 4 * 2]);
    let e = p.validate().unwrap_err().to_string();
    assert!(
        e.contains("initial_states") && e.contains("40 values"),
        "{e}"
    );
    let mut y = vec![0.0; 40];
    y[13] = f64::NAN;
    p.initial_states = Some(y);
    let e = p.validate().unwrap_err().to_string();
    assert!(e.contains("initial_states[1]."), "{e}");
    assert!(CpuBackend::new().solve(&p, &|_| {}).is_err());
}

#[test]
fn response_chains_of_the_mdof_model_carry_its_whole_state() {
    use gearwear::response::{response, ResponseSpec, SweptParam};
    let spec = |model, mp| ResponseSpec {
        model,
        tables: vec![pair_table(128, 0.1, false)],
        psi_rad: 0.0,
        param: SweptParam::Omega,
        values: vec![0.8, 0.9, 1.0, 1.1],
        chains: vec![TrajectoryParams {
            model_params: mp,
            load: 0.08,
            ..TrajectoryParams::study_light_load()
        }],
        settings: {
            let mut s = settings(Precision::F64, 60, 30, 30);
            s.series_samples_per_period = 32;
            s.series_periods = 30;
            s
        },
    };
    let cpu = CpuBackend::new();
    let rigid = study_system(MdofConfig::rigid()).model_params();
    let pw = response(
        &spec(
            ModelKind::Pairwise,
            [0.0; gearwear::dynamics::params::MODEL_PARAMS],
        ),
        &cpu,
    )
    .unwrap();
    let md = response(&spec(ModelKind::Mdof, rigid), &cpu).unwrap();
    assert_eq!(pw.steps.len(), 8);
    for (a, b) in pw.steps.iter().zip(&md.steps) {
        assert_eq!((a.rms, a.peak_to_peak), (b.rms, b.peak_to_peak));
        assert_eq!(a.class, b.class);
    }
    // On bearings the response differs (the mesh deflection sees the bearings' compliance).
    let soft = study_system(six_dof()).model_params();
    let md = response(&spec(ModelKind::Mdof, soft), &cpu).unwrap();
    assert!(pw.steps.iter().zip(&md.steps).any(|(a, b)| a.rms != b.rms));
    assert!(md.steps.iter().all(|s| s.rms.is_finite() && s.rms > 0.0));
    // How much it should differ, from the rigid limit: with elastic bearings alone (no
    // clearance, no shafts) the difference from the rigid pair comes from the bearings'
    // compliance in series with the mesh, so it vanishes as the bearings stiffen, to first
    // order in the compliance ratio k_mesh / k_bearing: ten times stiffer bearings leave about
    // a tenth of the difference (measured: 0.92 at 5e8 N/m, where the series compliance moves
    // the resonance into the sweep, and 0.12 at 5e9 N/m; asserted: at most a third, not zero).
    let worst = |k_bearing: f64| {
        let mp = study_system(MdofConfig {
            bearing_stiffness_n_per_m: [k_bearing; 2],
            ..MdofConfig::default()
        })
        .model_params();
        let md = response(&spec(ModelKind::Mdof, mp), &cpu).unwrap();
        pw.steps
            .iter()
            .zip(&md.steps)
            .map(|(a, b)| ((b.rms - a.rms) / a.rms).abs())
            .fold(0.0f64, f64::max)
    };
    let (d1, d10) = (worst(5e8), worst(5e9));
    println!("largest relative RMS difference: {d1:.3e} at 5e8 N/m, {d10:.3e} at 5e9 N/m");
    assert!(d1 > 0.0 && d10 > 0.0 && d10 < d1 / 3.0, "{d1:e} {d10:e}");
}

/// The full first-order Jacobian of the model from its own `tangent`, in drive-side contact
/// with the total mesh stiffness `k` in slot 0, bearings outside their clearance.
fn model_jacobian(t: &TrajectoryParams, k: f64) -> nalgebra::SMatrix<f64, 10, 10> {
    let c = MdofModel::consts(t);
    let ph = [k, k, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0];
    let mut y = MdofModel::initial_state(t);
    y[s::X] = 0.6;
    y[s::Y1] -= 1.0;
    y[s::Y2] += 1.0;
    let (_, aux) = MdofModel::rhs(&c, &ph, &y);
    let mut j = nalgebra::SMatrix::<f64, 10, 10>::zeros();
    for col in 0..10 {
        let mut d = [0.0; 10];
        d[col] = 1.0;
        let dd = MdofModel::tangent(&c, &ph, &aux, &d);
        for row in 0..10 {
            j[(row, col)] = dd[row];
        }
    }
    j
}

/// `Model::fastest_rate` (what the RK4 step must resolve, `fastest_rate_check`) is the largest
/// eigenvalue modulus of the model's own Jacobian (its `tangent`), damping included, to 1e-9;
/// undamped at the mean stiffness it is the fastest natural frequency of the physical `M`, `K`
/// eigen-analysis (`LumpedSystem::modes`) over `omega_n`.
#[test]
fn the_fastest_rate_is_the_largest_eigenvalue_of_the_models_jacobian() {
    let stiff = MdofConfig {
        bearing_stiffness_n_per_m: [1e13, 2e12],
        ..six_dof()
    };
    for (name, m) in [
        ("rigid", MdofConfig::rigid()),
        ("bearings", MdofConfig::default()),
        ("6-DOF", six_dof()),
        ("stiff 6-DOF", stiff),
    ] {
        let sys = study_system(m);
        for (damping, k) in [(0.0, 1.0), (0.05, 1.7), (3.0, 1.3)] {
            let t = TrajectoryParams {
                damping,
                model_params: sys.model_params(),
                ..TrajectoryParams::study_light_load()
            };
            let want = model_jacobian(&t, k)
                .complex_eigenvalues()
                .iter()
                .map(|z| z.norm())
                .fold(0.0, f64::max);
            let got = MdofModel::fastest_rate(&t, k);
            assert!(
                (got - want).abs() < 1e-9 * want,
                "{name} xi {damping}: {got} vs {want}"
            );
        }
        let mut undamped = sys.model_params();
        for i in [
            param::GAMMA1,
            param::GAMMA2,
            param::GAMMA_S1,
            param::GAMMA_S2,
        ] {
            undamped[i] = 0.0;
        }
        let t = TrajectoryParams {
            damping: 0.0,
            model_params: undamped,
            ..TrajectoryParams::study_light_load()
        };
        let (_, w, _) = sys.modes();
        let want = w.last().unwrap() / sys.omega_n_rad_s;
        let got = MdofModel::fastest_rate(&t, 1.0);
        assert!((got - want).abs() < 1e-9 * want, "{name}: {got} vs {want}");
    }
}

/// A bearing the fixed step cannot follow is refused up front (issue 24 item 6: a 1e13 N/m
/// bearing at S = 128 came back "diverged" with no hint), naming `steps_per_period`, the
/// smallest stable S and the mode; that S is accepted and one less refused; the stable run
/// stays bounded.
#[test]
fn a_mode_the_rk4_step_cannot_resolve_is_refused_naming_the_steps_needed() {
    let m = MdofConfig {
        bearing_stiffness_n_per_m: [1e13; 2],
        ..MdofConfig::default()
    };
    let mp = study_system(m).model_params();
    let t = TrajectoryParams {
        model_params: mp,
        ..TrajectoryParams::study_light_load()
    };
    let problem = |s: u32| EnsembleProblem {
        model: ModelKind::Mdof,
        settings: IntegrationSettings {
            steps_per_period: s,
            series_samples_per_period: 1,
            ..settings(Precision::F64, 60, 40, 16)
        },
        psi_rad: 0.0,
        tables: vec![pair_table(s, 0.0, false)],
        trajectories: vec![t],
        initial_states: None,
    };
    let e = problem(128).validate().unwrap_err().to_string();
    println!("{e}");
    assert!(e.contains("`steps_per_period`: 128"), "{e}");
    let need: u32 = e
        .split("at least ")
        .nth(1)
        .and_then(|r| r.split(' ').next())
        .and_then(|n| n.parse().ok())
        .unwrap_or_else(|| panic!("no step count in: {e}"));
    // The bound: |lambda| h <= 2.7 with h = 2 pi / (w_h S).
    let rate = MdofModel::fastest_rate(&t, pair_table(128, 0.0, false).max_mesh_stiffness());
    let expect = (rate * std::f64::consts::TAU / 2.7).ceil() as u32;
    assert_eq!(need, expect);
    assert!(e.contains("make it rigid with inf"), "{e}");
    assert!(problem(need - 1).validate().is_err());
    let ok = problem(need);
    ok.validate().unwrap();
    let sol = CpuBackend::new().solve(&ok, &|_| {}).unwrap();
    assert_eq!(
        sol.status[0],
        TrajectoryStatus::Finished,
        "the stable step stays bounded"
    );
}
