//! Basins of attraction (`gearwear::basins`): a constructed bistable oscillator whose basins
//! are known by symmetry, cyclic-shift invariance of the matching on an integrated period-8
//! orbit, the study's coexisting period-8 / period-6 attractors, global continuation, and bad
//! input.

use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::Backend;
use gearwear::basins::catalogue::{signature, Catalogue, Matching, Signature};
use gearwear::basins::continuation::continue_basins;
use gearwear::basins::{basin_map, Axis, BasinGrid, BasinSpec};
use gearwear::dynamics::model::{Model, PairwiseModel};
use gearwear::dynamics::{
    EnsembleProblem, IntegrationSettings, ModelKind, PhaseTable, Precision, TrajectoryParams,
};

/// A symmetric double well built from the pair-wise mesh force with constant channels, no
/// backlash and no forcing: slot 0 (stiffness 1 from x = 0) and the back flank (stiffness 1
/// below x = 0) give `F = x` near 0, slot 1 (stiffness -2 from x = 1) turns the slope to -1,
/// slot 2 (stiffness 2 from x = 3) back to +1:
/// `F(x) = x (x <= 1), 2 - x (1..3), x - 4 (x >= 3)`. With `F_m = 0` the equilibria are 0 and
/// 4 (stable) and the saddle 2, and `F(2 + y) = -F(2 - y)` for every `y`: the flow is
/// symmetric under `(x, v) -> (4 - x, -v)`, so on a grid symmetric about `(2, 0)` each well's
/// basin is the mirror image of the other's and both fractions are exactly 1/2.
fn double_well(steps: u32) -> PhaseTable {
    PhaseTable::from_fn(steps, PairwiseModel::TABLE_CHANNELS, |_| {
        vec![1.0, 1.0, 0.0, -2.0, 1.0, 2.0, 3.0, 0.0, 0.0, 0.0]
    })
    .unwrap()
}

fn well_params(load: f64) -> TrajectoryParams {
    TrajectoryParams {
        load,
        damping: 0.1,
        fh: 0.0,
        omega: 1.0,
        backlash: 0.0,
        ..TrajectoryParams::default()
    }
}

fn settings(
    periods: u32,
    transient: u32,
    points: u32,
    precision: Precision,
) -> IntegrationSettings {
    IntegrationSettings {
        steps_per_period: 128,
        periods,
        transient,
        poincare_points: points,
        series_samples_per_period: 0,
        series_periods: 0,
        lyapunov: false,
        precision,
        ..IntegrationSettings::default()
    }
}

fn well_spec(n: usize, load: f64) -> BasinSpec {
    BasinSpec {
        model: ModelKind::Pairwise,
        table: double_well(128),
        psi_rad: 0.0,
        base: well_params(load),
        grid: BasinGrid {
            x0: Axis {
                lo: 0.0,
                hi: 4.0,
                n,
            },
            v0: Axis {
                lo: -2.0,
                hi: 2.0,
                n,
            },
        },
        settings: settings(120, 80, 40, Precision::F64),
        matching: Matching::default_for(Precision::F64),
        batch: 1000,
    }
}

#[test]
fn symmetric_double_well_has_two_mirror_basins_of_one_half() {
    let n = 80;
    let spec = well_spec(n, 0.0);
    let map = basin_map(&spec, &CpuBackend::new(), &|_, _| {}).unwrap();
    assert_eq!(map.attractors.len(), 2, "{:?}", map.attractors);
    assert_eq!(map.diverged.count, 0);
    // The two equilibria, each a period-1 orbit, to 1e-9.
    let mut eq: Vec<f64> = map.attractors.iter().map(|a| a.points[0][0]).collect();
    eq.sort_by(f64::total_cmp);
    for a in &map.attractors {
        assert_eq!(a.period, Some(1));
        assert!(a.points[0][1].abs() < 1e-9, "{:?}", a.points);
    }
    assert!(eq[0].abs() < 1e-9 && (eq[1] - 4.0).abs() < 1e-9, "{eq:?}");
    // Mirror symmetry of the labels: (ix, iv) and (n-1-ix, n-1-iv) lie in different basins.
    let mirrored = (0..n * n)
        .filter(|&k| {
            let (ix, iv) = (k % n, k / n);
            map.labels[k] != map.labels[(n - 1 - iv) * n + (n - 1 - ix)]
        })
        .count();
    assert!(
        mirrored as f64 >= 0.999 * (n * n) as f64,
        "{mirrored} of {} mirror pairs in different basins",
        n * n
    );
    // Both fractions 1/2 (up to the few mirror pairs a last-digit difference splits), and the
    // Wilson interval covers it.
    for f in &map.fractions {
        assert!((f.fraction - 0.5).abs() <= 0.001, "{f:?}");
        assert!(f.low < 0.5 && f.high > 0.5, "{f:?}");
        // Half-width of the 95 % interval at p = 1/2: 1.96 sqrt(1/4n) for large n.
        let half = 1.959_964 * (0.25 / (n * n) as f64).sqrt();
        assert!(
            ((f.high - f.low) / 2.0 - half).abs() < 1e-4 * half + 1e-5,
            "{f:?}"
        );
    }
    // The basins are not trivial halves: the spiral arms reach across x = 2.
    let left_of_saddle_in_right_well = (0..n * n)
        .filter(|&k| spec.grid.state(k).0 < 2.0)
        .filter(|&k| {
            let a = map.attractor(map.labels[k]).unwrap();
            a.points[0][0] > 2.0
        })
        .count();
    assert!(
        left_of_saddle_in_right_well > n * n / 20,
        "{left_of_saddle_in_right_well}"
    );
}

#[test]
fn labels_do_not_depend_on_the_batch_size() {
    let mut spec = well_spec(40, 0.0);
    let a = basin_map(&spec, &CpuBackend::new(), &|_, _| {}).unwrap();
    spec.batch = 37;
    let b = basin_map(&spec, &CpuBackend::new(), &|_, _| {}).unwrap();
    assert_eq!(a.labels, b.labels);
    assert_eq!(a.attractors, b.attractors);
}

#[test]
fn continuation_against_the_load_keeps_the_ids_and_tilts_the_fractions() {
    let values = [0.0, 0.03, 0.06];
    let c = continue_basins(
        "load",
        &values,
        &|v| Ok(well_spec(40, v)),
        &CpuBackend::new(),
        0.1,
        &|_, _, _| {},
    )
    .unwrap();
    assert_eq!(c.global_count, 2, "{:?}", c.ids);
    // The right well (equilibrium 4 + F_m) is global id 1 or 2; its basin grows with the load
    // (F_m pushes every trajectory towards larger x), the left one shrinks.
    let right = (1..=2)
        .find(|&g| {
            let (m, ids) = (&c.maps[0], &c.ids[0]);
            let a = ids.iter().position(|&x| x == g).unwrap();
            m.attractors[a].points[0][0] > 2.0
        })
        .unwrap();
    let f = c.fractions_of(right);
    assert!((f[0] - 0.5).abs() < 0.01, "{f:?}");
    assert!(f[0] < f[1] && f[1] < f[2], "{f:?}");
    let left = c.fractions_of(3 - right);
    for k in 0..3 {
        assert!((f[k] + left[k] - 1.0).abs() < 1e-12);
        // The continued equilibria moved with the load: x = F_m and x = 4 + F_m.
        let m = &c.maps[k];
        for (a, &g) in m.attractors.iter().zip(&c.ids[k]) {
            let want = if g == right { 4.0 } else { 0.0 } + values[k];
            assert!((a.points[0][0] - want).abs() < 1e-9, "{g}: {:?}", a.points);
        }
    }
}

/// The study's light-load case (unworn, 10-harmonic stand-in of the study stiffness is not
/// needed: the configured stiffness of the study pair).
fn study_light_table(steps: u32) -> PhaseTable {
    let config = gearwear::config::Config::default();
    let d = &config.dynamics;
    gearwear::dynamics::curve::study_stiffness(&config, 0.0, d.stiffness, d.harmonics)
        .unwrap()
        .0
        .table(steps)
        .unwrap()
}

#[test]
fn matching_is_invariant_to_the_cyclic_shift_of_an_integrated_period_8_orbit() {
    let p = TrajectoryParams::study_light_load();
    let problem = EnsembleProblem {
        model: ModelKind::Study,
        settings: settings(500, 300, 200, Precision::F64),
        psi_rad: 0.0,
        tables: vec![study_light_table(128)],
        trajectories: vec![p],
        initial_states: None,
    };
    let sol = CpuBackend::new().solve(&problem, &|_| {}).unwrap();
    let sec: Vec<f64> = sol.section_of(0).flatten().copied().collect();
    let m = Matching::default_for(Precision::F64);
    let mut cat = Catalogue::new(2);
    let s0 = signature(&sec[..2 * 160], 2, false, &m);
    let Signature::Periodic { period, .. } = s0 else {
        panic!("not periodic: {s0:?}")
    };
    assert_eq!(
        period, 8,
        "the study's light-load orbit (README: periodic-8)"
    );
    let id = cat
        .insert(s0, 0, gearwear::analysis::Regime::Periodic)
        .unwrap();
    // The same orbit entered at each of its 8 phases (the record started k periods later).
    for k in 1..8 {
        let s = signature(&sec[2 * k..2 * (160 + k)], 2, false, &m);
        assert!(matches!(s, Signature::Periodic { period: 8, .. }));
        assert_eq!(cat.find(&s, &m), Some(id), "shift {k}");
    }
    // A copy displaced by 100 times the tolerance is another attractor.
    let moved: Vec<f64> = sec[..2 * 160].iter().map(|v| v + 1e-3).collect();
    assert_eq!(cat.find(&signature(&moved, 2, false, &m), &m), None);
}

/// The study's light-load basin map on a 30 x 30 grid of `[-1, 1]^2`, computed once for the
/// tests that read it.
fn study_light_map() -> &'static gearwear::basins::BasinMap {
    static MAP: std::sync::OnceLock<gearwear::basins::BasinMap> = std::sync::OnceLock::new();
    MAP.get_or_init(|| {
        let spec = BasinSpec {
            model: ModelKind::Study,
            table: study_light_table(128),
            psi_rad: 0.0,
            base: TrajectoryParams::study_light_load(),
            grid: BasinGrid {
                x0: Axis {
                    lo: -1.0,
                    hi: 1.0,
                    n: 30,
                },
                v0: Axis {
                    lo: -1.0,
                    hi: 1.0,
                    n: 30,
                },
            },
            settings: settings(400, 300, 96, Precision::F64),
            matching: Matching::default_for(Precision::F64),
            batch: 4096,
        };
        basin_map(&spec, &CpuBackend::new(), &|_, _| {}).unwrap()
    })
}

/// The study's light load has two coexisting attractors, of periods 8 and 6, and each is a
/// true invariant orbit of the dynamics: started exactly on its first catalogued point, a fresh
/// trajectory (not the map's) visits the catalogued points in turn, one per period, to the
/// catalogue's matching tolerance, and every grid point is labelled with one of them.
#[test]
fn study_light_load_has_coexisting_period_8_and_period_6_basins() {
    let map = study_light_map();
    let mut periods: Vec<u32> = map.attractors.iter().filter_map(|a| a.period).collect();
    periods.sort();
    assert_eq!(periods, vec![6, 8], "{:?}", map.attractors);
    let total: u64 = map.attractors.iter().map(|a| a.count).sum();
    assert_eq!(total + map.diverged.count, 900);
    let tol = Matching::default_for(Precision::F64).tolerance;
    for a in &map.attractors {
        let n = a.period.unwrap() as usize;
        assert_eq!(a.points.len(), n);
        let problem = EnsembleProblem {
            model: ModelKind::Study,
            settings: settings(n as u32, 0, n as u32, Precision::F64),
            psi_rad: 0.0,
            tables: vec![study_light_table(128)],
            trajectories: vec![TrajectoryParams::study_light_load()],
            initial_states: Some(a.points[0].clone()),
        };
        let sol = CpuBackend::new().solve(&problem, &|_| {}).unwrap();
        let scale = a
            .points
            .iter()
            .flatten()
            .fold(0.0f64, |m, v| m.max(v.abs()));
        for (j, p) in sol.section_of(0).enumerate() {
            let want = &a.points[(j + 1) % n];
            let d = p
                .iter()
                .zip(want)
                .fold(0.0f64, |m, (x, y)| m.max((x - y).abs()));
            assert!(
                d <= tol * scale,
                "period {n}, point {j}: {d:e} off the catalogued orbit"
            );
        }
    }
}

/// A regression pin, not a physics check: the period-8 basin fraction on this 30 x 30 grid.
/// Measured on the 300 x 300 grid of the same window: period-8 0.670, period-6 0.330 (Wilson
/// 95 % half-width 0.003); on 30 x 30 the fraction scatters by about 0.03. The physics of the
/// fractions is checked in `symmetric_double_well_has_two_mirror_basins_of_one_half` (basins
/// known by symmetry) and the attractors above.
#[test]
fn regression_study_light_load_period_8_fraction() {
    let map = study_light_map();
    let p8 = map
        .attractors
        .iter()
        .position(|a| a.period == Some(8))
        .unwrap();
    assert!(
        (map.fractions[p8].fraction - 0.67).abs() < 0.06,
        "{:?}",
        map.fractions
    );
}

#[test]
fn bad_input_names_the_flag() {
    let mut spec = well_spec(10, 0.0);
    spec.grid.x0.n = 0;
    let e = basin_map(&spec, &CpuBackend::new(), &|_, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("--x0") && e.contains("empty"), "{e}");
    let mut spec = well_spec(10, 0.0);
    spec.settings.periods = 0;
    let e = basin_map(&spec, &CpuBackend::new(), &|_, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("--periods"), "{e}");
    let mut spec = well_spec(10, 0.0);
    spec.settings.poincare_points = 500;
    let e = basin_map(&spec, &CpuBackend::new(), &|_, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("--points"), "{e}");
    let e = continue_basins(
        "load",
        &[0.04],
        &|v| Ok(well_spec(10, v)),
        &CpuBackend::new(),
        0.1,
        &|_, _, _| {},
    )
    .unwrap_err()
    .to_string();
    assert!(e.contains("--continue") && e.contains("at least 2"), "{e}");
    let mut spec = well_spec(10, 0.0);
    spec.matching.tolerance = 0.0;
    let e = basin_map(&spec, &CpuBackend::new(), &|_, _| {})
        .unwrap_err()
        .to_string();
    assert!(e.contains("--tolerance"), "{e}");
}

/// The multi-DOF model on rigid bearings without shafts is the pair-wise model bit for bit in
/// `(x, x')` with the other eight coordinates exactly 0 (tests/suite/mdof.rs), so its basin map over
/// the mesh deflection and its velocity — matched on the whole 10-component state — has the
/// pair-wise model's labels exactly.
#[test]
fn rigid_multi_dof_basins_are_the_pairwise_basins() {
    use gearwear::dynamics::lumped::{LumpedSystem, MdofConfig};
    let config = gearwear::config::Config {
        mdof: MdofConfig::rigid(),
        ..gearwear::config::Config::default()
    };
    let curve = gearwear::dynamics::curve::pairwise_stiffness(&config, 0.0)
        .unwrap()
        .0;
    let grid = BasinGrid {
        x0: Axis {
            lo: -1.0,
            hi: 1.0,
            n: 24,
        },
        v0: Axis {
            lo: -1.0,
            hi: 1.0,
            n: 24,
        },
    };
    let spec = |model: ModelKind, mp: [f64; gearwear::dynamics::params::MODEL_PARAMS]| BasinSpec {
        model,
        table: curve.clone().with_model(model).unwrap().table(128).unwrap(),
        psi_rad: 0.0,
        base: TrajectoryParams {
            model_params: mp,
            ..TrajectoryParams::study_light_load()
        },
        grid,
        settings: settings(400, 300, 96, Precision::F64),
        matching: Matching::default_for(Precision::F64),
        batch: 4096,
    };
    let rigid = LumpedSystem::from_config(&config).unwrap().model_params();
    let pw = basin_map(
        &spec(
            ModelKind::Pairwise,
            [0.0; gearwear::dynamics::params::MODEL_PARAMS],
        ),
        &CpuBackend::new(),
        &|_, _| {},
    )
    .unwrap();
    let md = basin_map(
        &spec(ModelKind::Mdof, rigid),
        &CpuBackend::new(),
        &|_, _| {},
    )
    .unwrap();
    assert!(pw.attractors.len() >= 2, "{:?}", pw.attractors);
    assert_eq!(pw.labels, md.labels);
    for (a, b) in pw.attractors.iter().zip(&md.attractors) {
        assert_eq!(a.period, b.period);
        for (p, q) in a.points.iter().zip(&b.points) {
            assert_eq!(q.len(), 10);
            assert_eq!(&q[..2], &p[..]);
            assert!(q[2..].iter().all(|&c| c == 0.0), "{q:?}");
        }
    }
}
