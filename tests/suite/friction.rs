//! The pair-wise model with sliding friction (issue 23, part 1; `dynamics::model::friction`,
//! derivation in docs/models.md, "The pair-wise model with sliding friction"):
//!
//! * **`mu = 0` is the pair-wise model bit for bit**: `k_j = madd(kbar_j, +-0, kbar_j)` is
//!   `kbar_j` exactly, so the friction model performs the pair-wise model's operations; the
//!   Poincaré points, series, statistics, final states and Lyapunov sums are equal on the CPU
//!   (blocked and scalar, f64 and f32, with and without per-trajectory relief) and on the GPU
//!   in f32 (lavapipe).
//! * **The friction force reverses at the pitch point**: along a mesh period of a trajectory of
//!   the study pair (the force history read from the integrated series with the model's
//!   `friction_moments`), the pair that crosses the pitch point changes the sign of its
//!   friction moment there, within the regularisation band, at the phase the geometry gives
//!   (`r_b1 tan(alpha_w)` on the line of action).
//! * **A single pair's moments against a hand calculation** (numbers below), and the mesh
//!   coordinate's friction term against the moments through the gear inertias.
//! * **CPU = GPU**: f32 bit for bit with friction (as `tests/suite/summary.rs` for every model).

use crate::gpu_support;

use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::GpuOptions;
use gearwear::backend::{Backend, EnsembleSolution, TrajectoryStatus};
use gearwear::config::Config;
use gearwear::contact::{PairPhase, FRICTION_SIGN_BAND};
use gearwear::dynamics::curve::StiffnessCurve;
use gearwear::dynamics::model::friction::{friction_moments, param, FrictionModel};
use gearwear::dynamics::model::pairwise::TIP_RELIEF_UM;
use gearwear::dynamics::model::{consts_in, Model};
use gearwear::dynamics::phase::{node_rows, phase_at};
use gearwear::dynamics::{forcing_nodes, EnsembleProblem, ModelKind, Precision};
use gpu_support::*;

/// `n` trajectories of `model` over loads in [0.02, 0.10] on the synthetic pair's tables (two
/// wear states), from the pair-wise model's 120 periods of `tests/suite/summary.rs`; `mu` the
/// friction model's coefficient (its other parameters the default configuration's), `relief`
/// whether the trajectories carry their own tip relief.
fn problem(
    model: ModelKind,
    precision: Precision,
    n: usize,
    mu: f64,
    relief: bool,
) -> EnsembleProblem {
    let mut s = settings(precision, 120, 80, 40);
    s.series_periods = 40;
    let mut p = EnsembleProblem {
        model,
        tables: vec![
            pair_table_for(model, 128, 0.0, true),
            pair_table_for(model, 128, 0.2, true),
        ],
        ..load_sweep(n, s, vec![stiffness(128, 0.0), stiffness(128, 0.0)])
    };
    let mut setup = model.setup(&Config::default()).unwrap().model_params;
    if model == ModelKind::Friction {
        setup[param::MU] = mu;
    }
    for (i, t) in p.trajectories.iter_mut().enumerate() {
        t.model_params = setup;
        if relief {
            t.model_params[TIP_RELIEF_UM] = 0.05 * (i % 3) as f64;
        }
    }
    p
}

/// Everything bit for bit (states, series, statistics, Lyapunov sums).
fn assert_same(a: &EnsembleSolution, b: &EnsembleSolution, what: &str) {
    assert_eq!(a.status, b.status, "{what}");
    assert_eq!(a.poincare, b.poincare, "{what}: Poincaré points");
    assert_eq!(a.series, b.series, "{what}: series");
    assert_eq!(a.stats, b.stats, "{what}: statistics");
    assert_eq!(a.final_state, b.final_state, "{what}: final states");
    assert_eq!(a.lyapunov_log_sum, b.lyapunov_log_sum, "{what}: Lyapunov");
}

#[test]
fn mu_zero_is_the_pairwise_model_bit_for_bit_on_the_cpu() {
    for precision in [Precision::F64, Precision::F32] {
        for relief in [true, false] {
            let f = problem(ModelKind::Friction, precision, 24, 0.0, relief);
            let p = problem(ModelKind::Pairwise, precision, 24, 0.0, relief);
            for (name, backend) in [
                ("blocked", CpuBackend::new()),
                ("scalar", CpuBackend::scalar()),
            ] {
                let a = backend.solve(&f, &|_| {}).unwrap();
                let b = backend.solve(&p, &|_| {}).unwrap();
                assert_same(&a, &b, &format!("{name} {precision} relief {relief}"));
            }
        }
    }
    // And friction changes them (the test above is not vacuous).
    let f = problem(ModelKind::Friction, Precision::F64, 24, 0.05, true);
    let p = problem(ModelKind::Pairwise, Precision::F64, 24, 0.0, true);
    let a = CpuBackend::new().solve(&f, &|_| {}).unwrap();
    let b = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    assert_ne!(a.final_state, b.final_state);
}

#[test]
fn mu_zero_is_the_pairwise_model_and_friction_the_cpus_bit_for_bit_on_the_gpu() {
    let g = gpu(GpuOptions::default());
    let f0 = problem(ModelKind::Friction, Precision::F32, 64, 0.0, true);
    let a = g.solve(&f0, &|_| {}).unwrap();
    let b = g
        .solve(
            &problem(ModelKind::Pairwise, Precision::F32, 64, 0.0, true),
            &|_| {},
        )
        .unwrap();
    assert_same(&a, &b, "gpu f32: friction mu = 0 vs pair-wise");
    // With friction, the GPU's f32 numbers are the CPU's (the WGSL part mirrors the Rust
    // model operation for operation): states, series and statistics bit for bit. The Lyapunov
    // sums are not (the GPU's f32 `log` is not the CPU's `ln` to the last bit): the exponents
    // per period within 1e-5, the pair-wise model's own f32 GPU/CPU difference on the same
    // problem being 4.5e-6 (measured beside it here; friction's 1.7e-6).
    let f = problem(ModelKind::Friction, Precision::F32, 64, 0.1, true);
    let gs = g.solve(&f, &|_| {}).unwrap();
    let cs = CpuBackend::new().solve(&f, &|_| {}).unwrap();
    assert_eq!(gs.status, cs.status);
    assert_eq!(
        gs.poincare, cs.poincare,
        "friction f32: gpu vs cpu Poincaré points"
    );
    assert_eq!(gs.series, cs.series, "friction f32: gpu vs cpu series");
    assert_eq!(gs.stats, cs.stats, "friction f32: gpu vs cpu statistics");
    assert_eq!(
        gs.final_state, cs.final_state,
        "friction f32: gpu vs cpu final states"
    );
    let pw = problem(ModelKind::Pairwise, Precision::F32, 64, 0.0, true);
    let (gp, cp) = (
        g.solve(&pw, &|_| {}).unwrap(),
        CpuBackend::new().solve(&pw, &|_| {}).unwrap(),
    );
    let worst = |a: &EnsembleSolution, b: &EnsembleSolution| {
        (0..a.status.len())
            .map(|i| (a.lyapunov_per_period(i).unwrap() - b.lyapunov_per_period(i).unwrap()).abs())
            .fold(0.0, f64::max)
    };
    let (wf, wp) = (worst(&gs, &cs), worst(&gp, &cp));
    println!("Lyapunov exponent per period, gpu vs cpu f32: friction {wf:e}, pair-wise {wp:e}");
    assert!(wf < 1e-5, "friction: {wf:e}");
    assert!(wp < 1e-5, "pair-wise: {wp:e}");
}

/// The study pair's friction tables at `S = 128` (the default configuration, unworn).
fn study_tables(config: &Config) -> (PairPhase, gearwear::dynamics::PhaseTable) {
    let m = config.stiffness.samples_per_period;
    let phase = PairPhase::build(config, None, m).unwrap();
    let table = StiffnessCurve::pairwise("study pair", phase.clone(), None)
        .unwrap()
        .with_model(ModelKind::Friction)
        .unwrap()
        .table(128)
        .unwrap();
    (phase, table)
}

#[test]
fn the_friction_force_of_a_pair_reverses_at_the_pitch_point() {
    let config = Config::default();
    let pair = gearwear::gear::GearPair::new(&config).unwrap();
    let (phase, table) = study_tables(&config);
    // One trajectory in permanent contact (a heavy mean load, a small forcing), every RK4 step
    // recorded over the last two periods.
    let steps = 128;
    let mut s = settings(Precision::F64, 60, 40, 2);
    s.series_samples_per_period = steps;
    s.series_periods = 2;
    let mut t = gearwear::dynamics::TrajectoryParams::study_light_load();
    t.load = 0.4;
    t.fh = 0.02;
    t.omega = 0.35;
    t.model_params = ModelKind::Friction.setup(&config).unwrap().model_params;
    assert_eq!(t.model_params[param::MU], 0.05, "the default coefficient");
    let p = EnsembleProblem {
        model: ModelKind::Friction,
        settings: s,
        psi_rad: 0.0,
        tables: vec![table],
        trajectories: vec![t],
        initial_states: None,
    };
    let sol = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    assert_eq!(sol.status[0], TrajectoryStatus::Finished);
    let rows = node_rows::<f64>(&p.tables[0], &forcing_nodes(steps, p.psi_rad));
    let c = consts_in::<FrictionModel, f64>(&p.trajectories[0]);
    // The force history: slot j's friction moments at every recorded step (node 2k).
    let history: Vec<(f64, [[f64; 2]; 3])> = sol
        .series_of(0)
        .iter()
        .take(steps as usize)
        .enumerate()
        .map(|(k, &x)| {
            let ph = phase_at::<FrictionModel>(&rows, 2 * k);
            (
                k as f64 / steps as f64,
                friction_moments::<f64, true>(&c, &ph, &[x, 0.0]),
            )
        })
        .collect();
    // The pitch point from the geometry: rho_1 = r_b1 tan(alpha_w) (physics.md §8: u_s = 0
    // where rho_1 / r_b1 = rho_2 / r_b2); slot j passes it at y = s_p / p_b - j.
    let rho1p = pair.driving.base_radius_m * pair.working_pressure_angle_rad.tan();
    let sp = rho1p - pair.driving.active_start_roll_m;
    let j = (sp / pair.base_pitch_m).floor() as usize;
    let yp = sp / pair.base_pitch_m - j as f64;
    assert!((phase.pitch_phase(j).unwrap() - yp).abs() < 1e-12);
    println!(
        "pitch point: slot {j} at mesh phase {yp:.5} (s_p = {:.4} mm)",
        sp * 1e3
    );
    // Outside the band |zeta| < 3 eps (|sg| > 0.995; zeta changes by p_b (1/r_b1 + 1/r_b2) per
    // period) the moment about the driving gear has the sign of the sliding velocity:
    // negative before the pitch point (the driving flank slides backwards), positive after;
    // the moment about the driven gear has the same sign (both arms are positive).
    let dzeta =
        pair.base_pitch_m * (1.0 / pair.driving.base_radius_m + 1.0 / pair.driven.base_radius_m);
    let band = 3.0 * FRICTION_SIGN_BAND / dzeta;
    let mut seen = [0, 0];
    for (y, m) in &history {
        let [m1, m2] = m[j];
        assert!(m1 != 0.0, "slot {j} in contact at y = {y}");
        assert_eq!(m1.signum(), m2.signum(), "y = {y}");
        if *y < yp - band {
            assert!(m1 < 0.0, "approach y = {y}: {m1}");
            seen[0] += 1;
        } else if *y > yp + band {
            assert!(m1 > 0.0, "recess y = {y}: {m1}");
            seen[1] += 1;
        }
    }
    assert!(seen[0] > 0 && seen[1] > 0, "{seen:?}");
    // The sign changes once, between the two recorded steps around y_p.
    let changes: Vec<f64> = history
        .windows(2)
        .filter(|w| w[0].1[j][0].signum() != w[1].1[j][0].signum())
        .map(|w| 0.5 * (w[0].0 + w[1].0))
        .collect();
    assert_eq!(changes.len(), 1, "{changes:?}");
    assert!(
        (changes[0] - yp).abs() <= 0.5 / steps as f64,
        "sign change at {} vs pitch point {yp}",
        changes[0]
    );
    // The pairs wholly before (slot 0) and after (the last slot, while in contact) the pitch
    // point keep their sign all period.
    for (y, m) in &history {
        assert!(m[0][0] < 0.0, "slot 0 at y = {y}");
        if m[2][0] != 0.0 {
            assert!(m[2][0] > 0.0, "slot 2 at y = {y}");
        }
    }
}

/// A single pair: slot 0 of the study pair at mesh phase `y = 1/2`, the pair `p_b / 2` from
/// the start of contact, carrying `F = 1000 N` with `mu = 0.05`.
///
/// Hand calculation (physics.md §1 with the study's Table 1: m = 3.25 mm, alpha_0 = 20°,
/// z = 32 / 25, x = -0.19 / -0.14, ha* = 1.35): inv(alpha_w) = inv(20°) + 2 tan(20°)(-0.33)/57
/// gives alpha_w = 17.96168°; a = 92.625 mm, a_w = a cos(20°)/cos(alpha_w) = 91.49839 mm;
/// tip shortening dy = -0.33 - (a_w - a)/m = 0.0166491; r_a2 = m (12.5 + 1.35 - 0.14 - dy) =
/// 44.50339 mm; r_b1 = 48.86402 mm, r_b2 = 38.17501 mm; T1T2 = a_w sin(alpha_w) = 28.21636 mm;
/// the start of contact on the driving flank rho_1 = T1T2 - sqrt(r_a2^2 - r_b2^2) = 5.34235 mm;
/// p_b = pi m cos(20°) = 9.594427 mm. At s = p_b / 2: rho_1 = 10.13957 mm, rho_2 = T1T2 - rho_1
/// = 18.07679 mm, sliding zeta = rho_1/r_b1 - rho_2/r_b2 = -0.26602 (before the pitch point:
/// sg = tanh(zeta / 0.01) = -1 to 1e-20). Moments: M_1 = mu F sg rho_1 = -0.506978 N m about
/// the driving gear, M_2 = mu F sg rho_2 = -0.903840 N m about the driven gear.
#[test]
fn a_single_pairs_friction_moments_match_the_hand_calculation() {
    let config = Config::default();
    let (phase, table) = study_tables(&config);
    let (km, l) = (phase.reference_mean_n_per_m(), phase.reference_length_m());
    let pair = gearwear::gear::GearPair::new(&config).unwrap();
    let (rb1, rb2) = (pair.driving.base_radius_m, pair.driven.base_radius_m);
    let (mu, force) = (0.05, 1000.0);
    let mut t = gearwear::dynamics::TrajectoryParams::study_light_load();
    t.model_params = ModelKind::Friction.setup(&config).unwrap().model_params;
    t.model_params[param::MU] = mu;
    let c = consts_in::<FrictionModel, f64>(&t);
    // Node y = 1/2 (node 128 of 256), only slot 0 loaded: kbar_0 = 1, the others out of
    // contact, and x with p_0 = F / (K_m l).
    let rows = node_rows::<f64>(&table, &forcing_nodes(128, 0.0));
    let mut ph = phase_at::<FrictionModel>(&rows, 128);
    for ch in [3, 5] {
        ph[ch] = 0.0; // kbar_1, kbar_2
    }
    ph[1] = 1.0;
    let x = t.backlash + ph[2] + force / (km * l);
    let m = friction_moments::<f64, true>(&c, &ph, &[x, 0.0]);
    let (m1, m2) = (m[0][0] * km * l * rb1, m[0][1] * km * l * rb2);
    println!("M_1 = {m1:.6} N m, M_2 = {m2:.6} N m");
    assert!((m1 - (-0.506978)).abs() < 2e-6, "M_1 {m1}");
    assert!((m2 - (-0.903840)).abs() < 2e-6, "M_2 {m2}");
    assert_eq!(m[1], [0.0, 0.0]);
    assert_eq!(m[2], [0.0, 0.0]);
    // In the mesh coordinate (docs/models.md): m_e delta'' gains -(r_b1 M_1 / I_1 + r_b2 M_2 /
    // I_2) m_e = -(rho_1 M_1 / r_b1 + rho_2 M_2 / r_b2) with rho_i = m_e r_bi^2 / I_i, the
    // lumped system's inertias (over K_m l: the nondimensional right-hand side).
    let sys = gearwear::dynamics::lumped::system_for(&config, ModelKind::Friction).unwrap();
    let me = sys.equivalent_mass_kg;
    let [i1, i2] = sys.inertias_kg_m2;
    let expect = -(me * rb1 * m1 / i1 + me * rb2 * m2 / i2) / (km * l);
    let y = [x, 0.0];
    let with = FrictionModel::rhs(&c, &ph, &y).0[1];
    let mut c0 = c;
    c0[6] = 0.0;
    c0[7] = 0.0;
    let without = FrictionModel::rhs(&c0, &ph, &y).0[1];
    let got = with - without;
    println!("friction term in x'': {got:.6e} (from the moments {expect:.6e})");
    assert!(
        (got - expect).abs() < 1e-9 * expect.abs(),
        "{got} vs {expect}"
    );
    assert!(
        got > 0.0,
        "before the pitch point friction lowers the restoring force"
    );
}

#[test]
fn the_friction_coefficient_is_checked_and_named() {
    let err = Config::from_toml_str("[dynamics]\nfriction_coefficient = 1.5\n")
        .unwrap_err()
        .to_string();
    assert!(
        err.contains("dynamics.friction_coefficient")
            && err.contains("1.5")
            && err.contains("[0, 1]"),
        "{err}"
    );
    let c = Config::from_toml_str("[dynamics]\nfriction_coefficient = 0.08\n").unwrap();
    let mp = ModelKind::Friction.setup(&c).unwrap().model_params;
    assert_eq!(mp[param::MU], 0.08);
    // rho_1 + rho_2 = 1 (m_e = 1 / (r_b1^2 / I_1 + r_b2^2 / I_2)).
    assert!((mp[param::RHO1] + mp[param::RHO2] - 1.0).abs() < 1e-12);
    assert_eq!(
        ModelKind::Friction.sweepable(),
        ["tip_relief_um", "friction_coefficient"]
    );
}
