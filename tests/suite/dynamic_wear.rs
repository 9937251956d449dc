//! The dynamic wear loop (`wear::dynamic`): the fast worn stiffness within its stated bound
//! of the exact potential-energy stiffness, the quasi-static special case against
//! `gearwear wear`'s history, zero wear where no pair is loaded and at the pitch point,
//! convergence in the block length, and bad input.

use gearwear::backend::CpuBackend;
use gearwear::config::{Config, CALIBRATED_WEAR_COEFFICIENT_M2_PER_N};
use gearwear::dynamics::{IntegrationSettings, TrajectoryParams};
use gearwear::error::Error;
use gearwear::stiffness::pair_stiffness_total;
use gearwear::wear::dynamic::{
    self, block_settings, check_blocks, run_loop, ForceSource, LoopSpec, WearLoop,
    FAST_STIFFNESS_RELATIVE_BOUND,
};
use gearwear::wear::{run_history, tooth_wear};

/// A smaller stiffness grid than the default 512 keeps the tests quick; the loop's logic does
/// not depend on `M`.
fn config(m: usize) -> Config {
    let mut c = Config::default();
    c.stiffness.samples_per_period = m;
    c
}

fn settings(s: u32, periods: u32, transient: u32) -> IntegrationSettings {
    IntegrationSettings {
        steps_per_period: s,
        periods,
        transient,
        ..IntegrationSettings::default()
    }
}

/// The fast stiffness against `pair_stiffness_total` at every position, for the unworn pair,
/// the study pair after 1e7 cycles at the stiffness calibration (hundreds of um at the driven
/// root) and a profile worn to 80 % of the tip half thickness: within the stated relative
/// bound everywhere.
#[test]
fn fast_stiffness_within_its_bound() {
    let c = config(64);
    let lp = WearLoop::new(&c).unwrap();
    let pair = lp.pair().clone();
    let panels = c.stiffness.quadrature_panels;
    // States: unworn; the quasi-static wear after 1e7 cycles; a deep synthetic profile.
    let hist = run_history(&c, 1e7, 20, &[]).unwrap();
    let worn = hist.snapshots.last().unwrap().state.clone();
    let mut deep = worn.clone();
    let mx = deep
        .driving_depth_m
        .iter()
        .chain(&deep.driven_depth_m)
        .copied()
        .fold(0.0, f64::max);
    // Scale so that the deepest node removes 80 % of the local half thickness at the tip
    // (about 0.9 mm there for this pair): a severe but not worn-through state.
    let scale = 0.5e-3 / mx;
    for d in deep
        .driving_depth_m
        .iter_mut()
        .chain(deep.driven_depth_m.iter_mut())
    {
        *d *= scale;
    }
    let mut worst: f64 = 0.0;
    for st in [None, Some(&worn), Some(&deep)] {
        let state = st.cloned().unwrap_or_else(|| {
            let mut s = worn.clone();
            s.driving_depth_m.iter_mut().for_each(|d| *d = 0.0);
            s.driven_depth_m.iter_mut().for_each(|d| *d = 0.0);
            s
        });
        let w = tooth_wear(&pair, &state);
        let fast = lp.fast().eval([&w[0].depth_m, &w[1].depth_m]);
        for (k, &s) in lp.fast().positions_m().iter().enumerate() {
            let exact = pair_stiffness_total(&pair, s, Some([&w[0], &w[1]]), panels);
            let rel = ((fast[k] - exact) / exact).abs();
            worst = worst.max(rel);
            assert!(
                rel <= FAST_STIFFNESS_RELATIVE_BOUND,
                "position {k} (s = {s}): fast {} exact {exact} (relative {rel:e})",
                fast[k]
            );
        }
    }
    println!("fast stiffness: worst relative difference {worst:e}");
    // The deep profile changes the stiffness by far more than the bound: the test sees wear.
    let w = tooth_wear(&pair, &deep);
    let k_deep = lp.fast().eval([&w[0].depth_m, &w[1].depth_m]);
    let k0 = lp.fast().eval([
        &vec![0.0; w[0].depth_m.len()],
        &vec![0.0; w[1].depth_m.len()],
    ]);
    let change = k_deep
        .iter()
        .zip(&k0)
        .map(|(a, b)| ((a - b) / b).abs())
        .fold(0.0, f64::max);
    assert!(
        change > 1e-2,
        "the deep profile changes the stiffness by {change}"
    );
}

/// With the forces of `gearwear wear`'s quasi-static load sharing the loop reproduces
/// `run_history` with `K` updates: the same rates and the same explicit update, so the depths
/// differ only through the fast stiffness's rounding (relative 1e-11 per update, here
/// amplified by at most the depth's sensitivity to the load share over 10 updates): 1e-9 of
/// the largest depth.
#[test]
fn quasi_static_special_case_reproduces_gearwear_wear() {
    let c = config(64);
    let lp = WearLoop::new(&c).unwrap();
    let cycles = 1e7;
    let k = 10;
    let s = block_settings(&settings(64, 20, 10), 10);
    let r = run_loop(
        &lp,
        &LoopSpec {
            cycles,
            blocks: k,
            source: ForceSource::QuasiStatic,
            exact_every: 5,
        },
        &TrajectoryParams::study_light_load(),
        0.0,
        &s,
        c.wear.wear_coefficient_m2_per_n,
        &CpuBackend::new(),
    )
    .unwrap();
    let hist = run_history(&c, cycles, k, &[]).unwrap();
    let want = &hist.snapshots.last().unwrap().state;
    assert_eq!(want.positions_m, lp.positions_m());
    let mx = want
        .driving_depth_m
        .iter()
        .chain(&want.driven_depth_m)
        .copied()
        .fold(0.0, f64::max);
    assert!(mx > 100e-6, "the reference wears ({mx} m)");
    let diff = r
        .state
        .driving_depth_m
        .iter()
        .zip(&want.driving_depth_m)
        .chain(r.state.driven_depth_m.iter().zip(&want.driven_depth_m))
        .map(|(a, b)| (a - b).abs())
        .fold(0.0, f64::max);
    println!("quasi-static loop vs run_history: {diff:e} m of {mx:e} m");
    assert!(
        diff <= 1e-12 * mx,
        "difference {diff:e} m, largest depth {mx:e} m"
    );
    // The reported stiffness loss follows `gearwear wear`'s history.
    for (b, (n, pct)) in r.blocks.iter().zip(hist.reduction_history.iter()) {
        assert!((b.cycles - n).abs() <= 1e-6 * cycles);
        assert!(
            (b.stiffness_reduction_percent - pct).abs() <= 1e-8,
            "at {n:e} cycles: {} vs {pct} %",
            b.stiffness_reduction_percent
        );
    }
}

/// The dynamic loop: no wear at the pitch point (no sliding); no wear where the recorded pair
/// force is zero (a 150 um tip relief on both gears unloads the pairs near both ends of the
/// path at this load, in the dynamics and in the static contact alike); the worn depth
/// elsewhere is positive.
#[test]
fn no_wear_where_unloaded_or_at_the_pitch_point() {
    let mut c = config(64);
    for (g, d) in [(&mut c.gear.driving, 104.0), (&mut c.gear.driven, 82.0)] {
        g.modification.tip_relief_um = 150.0;
        g.modification.tip_relief_start_diameter_mm = Some(d);
    }
    let lp = WearLoop::new(&c).unwrap();
    let s = block_settings(&settings(64, 200, 150), 50);
    let params = TrajectoryParams::study_light_load();
    let r = run_loop(
        &lp,
        &LoopSpec {
            cycles: 1e6,
            blocks: 2,
            source: ForceSource::Dynamic,
            exact_every: 0,
        },
        &params,
        0.0,
        &s,
        CALIBRATED_WEAR_COEFFICIENT_M2_PER_N,
        &CpuBackend::new(),
    )
    .unwrap();
    let pair = lp.pair();
    let sp = pair.pitch_point_position_m();
    let pos = lp.positions_m();
    let ip = pos
        .iter()
        .position(|&s| (s - sp).abs() < 1e-12)
        .expect("pitch node");
    assert_eq!(r.state.driving_depth_m[ip], 0.0);
    assert_eq!(r.state.driven_depth_m[ip], 0.0);
    // The first block's forces: where the pair force is 0, the depth is 0.
    let worn = lp.worn(&lp.start([params.x0, params.v0])).unwrap();
    let table = lp.table(&worn, s.steps_per_period).unwrap();
    let problem = gearwear::dynamics::EnsembleProblem::single_of(
        gearwear::dynamics::ModelKind::Pairwise,
        s.clone(),
        0.0,
        table,
        params,
    );
    let sol = gearwear::backend::Backend::solve(&CpuBackend::new(), &problem, &|_| {}).unwrap();
    let f = lp.forces(&problem, &sol, 0).unwrap();
    let shares = lp.dynamic_shares(&f, params.load);
    let unloaded: Vec<usize> = (0..pos.len()).filter(|&k| shares[k] == 0.0).collect();
    assert!(
        unloaded.len() >= 4,
        "the relief unloads some nodes ({} of {})",
        unloaded.len(),
        pos.len()
    );
    let mut one = lp.start([params.x0, params.v0]);
    lp.apply(
        &mut one,
        &shares,
        CALIBRATED_WEAR_COEFFICIENT_M2_PER_N,
        5e5,
        1.0,
    );
    for &k in &unloaded {
        assert_eq!(one.driving_depth_m[k], 0.0, "node {k}");
        assert_eq!(one.driven_depth_m[k], 0.0, "node {k}");
    }
    let loaded = (0..pos.len())
        .filter(|&k| shares[k] > 0.0 && k != ip)
        .count();
    assert!(loaded > 10);
    assert!((0..pos.len())
        .filter(|&k| shares[k] > 0.0 && k != ip)
        .all(|k| one.driving_depth_m[k] > 0.0 && one.driven_depth_m[k] > 0.0));
}

/// Convergence in the block length on a smooth case: the study's heavy load (F_m = 0.08,
/// periodic-1 throughout) with a hundredth of the stiffness-calibrated wear coefficient, so the
/// depth per block (at most 1.2 um at K = 4) stays below the static deflection (F_m l = 10.8
/// um) and the load sharing changes little per block. The final profiles at K = 8 and 2K = 16
/// blocks differ by less than 1.5 % of the largest depth, and the difference halves from the
/// K = 4 / 8 one (explicit Euler in cycles is first order; measured 2.3 % and 1.1 %).
/// (At the full coefficient the wear of one block is tens of um, far beyond the deflection,
/// and the loop is far from converged at these K: that is what the `convergence` output is
/// for.)
#[test]
fn block_length_convergence_on_a_smooth_case() {
    let mut c = config(64);
    c.wear.wear_coefficient_m2_per_n = CALIBRATED_WEAR_COEFFICIENT_M2_PER_N / 100.0;
    let params = TrajectoryParams {
        load: 0.08,
        ..TrajectoryParams::study_light_load()
    };
    let spec = |k: usize| dynamic::DynamicWearSpec {
        cycles: 1e7,
        blocks: k,
        exact_every: 0,
        params,
        psi_rad: 0.0,
        settings: settings(64, 120, 80),
        series_periods: 40,
        check_convergence: true,
        adaptive: None,
    };
    let cpu = CpuBackend::new();
    let r8 = dynamic::run(&c, &spec(8), &cpu).unwrap();
    let r4 = dynamic::run(&c, &spec(4), &cpu).unwrap();
    let c8 = r8.convergence.unwrap();
    let c4 = r4.convergence.unwrap();
    println!(
        "K=4/8: {:.4} um ({:.4}); K=8/16: {:.4} um ({:.4}); classes {} / {}",
        c4.profile_max_difference_um,
        c4.profile_relative_difference,
        c8.profile_max_difference_um,
        c8.profile_relative_difference,
        c8.at_k.class,
        c8.at_2k.class
    );
    assert!(
        r8.blocks.iter().all(|b| b.period == Some(1)),
        "{:?}",
        r8.blocks
    );
    assert!(c8.class_unchanged);
    assert!(c8.profile_relative_difference < 0.015);
    assert!(c8.profile_max_difference_um < 0.6 * c4.profile_max_difference_um);
    assert!(c8.at_k.max_wear_depth_um > 4.0);
    // The final figures at K and 2K agree closely too.
    let (a, b) = (&c8.at_k, &c8.at_2k);
    assert!(
        (a.stiffness_reduction_percent - b.stiffness_reduction_percent).abs()
            < 0.02 * b.stiffness_reduction_percent.abs().max(1e-3)
    );
    assert!((a.dynamic_factor - b.dynamic_factor).abs() < 0.02 * b.dynamic_factor);
}

/// Bad input names the flag, the value and the range.
#[test]
fn bad_input_errors() {
    let msg = |e: Error| e.to_string();
    let e = msg(check_blocks(1e7, Some(0), None).unwrap_err());
    assert!(e.contains("--blocks") && e.contains("[1, 10000]"), "{e}");
    let e = msg(check_blocks(1e7, None, Some(2e7)).unwrap_err());
    assert!(
        e.contains("--block-cycles") && e.contains("no longer than the run"),
        "{e}"
    );
    let e = msg(check_blocks(1e7, None, Some(3e6)).unwrap_err());
    assert!(e.contains("--block-cycles") && e.contains("divisor"), "{e}");
    let e = msg(check_blocks(0.0, Some(5), None).unwrap_err());
    assert!(e.contains("--cycles"), "{e}");
    let e = msg(check_blocks(-1.0, Some(5), None).unwrap_err());
    assert!(e.contains("--cycles"), "{e}");
    assert_eq!(check_blocks(1e7, None, Some(2e5)).unwrap(), 50);
    let c = config(64);
    let spec = dynamic::DynamicWearSpec {
        cycles: 1e7,
        blocks: 4,
        exact_every: 0,
        params: TrajectoryParams {
            load: 0.0,
            ..TrajectoryParams::study_light_load()
        },
        psi_rad: 0.0,
        settings: settings(64, 40, 20),
        series_periods: 20,
        check_convergence: false,
        adaptive: None,
    };
    let e = msg(dynamic::run(&c, &spec, &CpuBackend::new()).unwrap_err());
    assert!(e.contains("--load"), "{e}");
}
