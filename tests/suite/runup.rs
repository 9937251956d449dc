//! `gearwear runup` (issue 22): a model integrated while the mesh frequency ramps.
//!
//! * A constant-speed "ramp" is the ordinary integrator's run bit for bit (the phase deviation
//!   from the reference frequency is exactly 0, so every node, constant and channel is the
//!   same f64 and the same RK4 step runs): final state, envelope, largest force and
//!   contact-loss count equal, mean and RMS within 1e-12 (their sums are ordered differently).
//! * The phase of a linear ramp is `w0 tau + a tau^2 / 2` (closed form, 1e-12 relative even
//!   at node 10^8), and a profile of 101 knots on the same line gives the same phase.
//! * A slow ramp's envelope converges to the stationary branch of `response` (heavy load,
//!   one periodic-1 branch between w_h 0.75 and 1), the error about halving with the rate.
//! * Light load (F_m = 0.04): the up sweep of `response` jumps to the upper branch at
//!   w_h ~ 0.955; a ramp passes that jump later the faster it is (delayed bifurcation); a
//!   coast-down falls below the stationary down sweep's jump (0.83 -> 0.82).
//! * Linear interpolation of a table: the error at the midpoints is the analytic one for a
//!   cosine (1e-12), and a ramp on a tabulated series agrees with the series itself.
//! * Bad profiles, CSV rows and windows are refused naming the field, row and column.

use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::Backend;
use gearwear::config::Config;
use gearwear::dynamics::curve::StiffnessCurve;
use gearwear::dynamics::{
    EnsembleProblem, IntegrationSettings, ModelKind, PhaseTable, StiffnessRepresentation,
    TrajectoryParams,
};
use gearwear::response::runup::{
    node_phase_rad, runup, PhaseCurve, RampWindow, RunupRun, RunupSpec,
};
use gearwear::response::runup_profile::SpeedProfile;
use gearwear::response::{response, Direction, ResponseSpec, SweptParam};
use std::f64::consts::TAU;
use std::sync::Arc;

const S: u32 = 64;

fn study_curve() -> StiffnessCurve {
    let c = Config::default();
    gearwear::dynamics::curve::study_stiffness(&c, 0.0, StiffnessRepresentation::Fourier, 10)
        .unwrap()
        .0
}

fn exact_of(curve: &StiffnessCurve) -> PhaseCurve {
    let c = curve.clone();
    PhaseCurve::Exact(Arc::new(move |y| vec![c.eval(y)]))
}

fn params(load: f64) -> TrajectoryParams {
    TrajectoryParams {
        load,
        ..Config::default().dynamics.params()
    }
}

fn spec(curve: PhaseCurve, load: f64, profile: SpeedProfile) -> RunupSpec {
    RunupSpec {
        model: ModelKind::Study,
        curve,
        params: params(load),
        psi_rad: 0.0,
        steps_per_period: S,
        profile,
        settle_periods: 0,
        window_periods: 4,
        hop_periods: 2,
        divergence_bound: 1e6,
        initial_state: None,
    }
}

/// The ordinary integrator (CPU scalar reference, f64) over `periods` at `w`, its series
/// window the last `window` periods at every step.
fn simulate(
    model: ModelKind,
    table: PhaseTable,
    p: TrajectoryParams,
    periods: u32,
    window: u32,
) -> gearwear::backend::EnsembleSolution {
    let settings = IntegrationSettings {
        steps_per_period: S,
        periods,
        transient: periods - window,
        poincare_points: 1,
        series_samples_per_period: S,
        series_periods: window,
        keep_series: false,
        lyapunov: false,
        precision: gearwear::dynamics::Precision::F64,
        divergence_bound: 1e6,
    };
    let problem = EnsembleProblem::single_of(model, settings, 0.0, table, p);
    CpuBackend::scalar().solve(&problem, &|_| {}).unwrap()
}

fn assert_same_run(run: &RunupRun, sol: &gearwear::backend::EnsembleSolution, window: u32) {
    assert_eq!(
        run.final_state, sol.final_state[0],
        "final state bit for bit"
    );
    let last: &RampWindow = run.windows.last().unwrap();
    let sum = sol.summary_of(0).unwrap();
    assert_eq!(last.first_period, (run.steps / S as u64) - window as u64);
    assert_eq!(last.samples as usize, sum.samples);
    assert_eq!(last.samples, (window * S) as u64);
    assert_eq!(last.x_min, sum.min);
    assert_eq!(last.x_max, sum.max);
    assert_eq!(last.dynamic_factor, sum.force_max / 0.08);
    assert_eq!(last.contact_loss_fraction, sum.contact_loss_fraction);
    assert_eq!(last.back_contact_fraction, sum.back_contact_fraction);
    assert!(
        (last.mean - sum.mean).abs() < 1e-12,
        "{} {}",
        last.mean,
        sum.mean
    );
    assert!(
        (last.rms - sum.rms).abs() < 1e-12,
        "{} {}",
        last.rms,
        sum.rms
    );
}

#[test]
fn a_constant_speed_ramp_is_simulate_bit_for_bit_study_and_pairwise() {
    let (w, periods, window) = (0.93, 120, 4);
    let profile = SpeedProfile::linear(w, w, periods as f64 * TAU / w).unwrap();
    // Study model, Fourier series evaluated exactly at the nodes.
    let curve = study_curve();
    let p = TrajectoryParams {
        omega: w,
        ..params(0.08)
    };
    let run = runup(&spec(exact_of(&curve), 0.08, profile.clone())).unwrap();
    assert_eq!(run.steps, (periods * S) as u64);
    let sol = simulate(
        ModelKind::Study,
        curve.table(S).unwrap(),
        p,
        periods,
        window,
    );
    assert_same_run(&run, &sol, window);
    // Pair-wise model, its table at 4 x the nodes, interpolated (exactly at the nodes).
    let c = Config::default();
    let pw = gearwear::dynamics::curve::pairwise_stiffness(&c, 0.0)
        .unwrap()
        .0;
    let mut sp = spec(PhaseCurve::Table(pw.table(4 * S).unwrap()), 0.08, profile);
    sp.model = ModelKind::Pairwise;
    let run = runup(&sp).unwrap();
    let sol = simulate(
        ModelKind::Pairwise,
        pw.table(S).unwrap(),
        p,
        periods,
        window,
    );
    assert_same_run(&run, &sol, window);
}

#[test]
fn the_phase_of_a_linear_ramp_is_its_closed_form() {
    let (w0, w1, t) = (0.6, 1.4, 5.0e5);
    let a = (w1 - w0) / t;
    let lin = SpeedProfile::linear(w0, w1, t).unwrap();
    let knots: Vec<f64> = (0..=100).map(|k| t * k as f64 / 100.0).collect();
    let table =
        SpeedProfile::new(knots.clone(), knots.iter().map(|&x| w0 + a * x).collect()).unwrap();
    for k in 0..=1000 {
        let tau = t * k as f64 / 1000.0;
        let exact = w0 * tau + 0.5 * a * tau * tau;
        for p in [&lin, &table] {
            let got = p.phase_rad(tau);
            assert!(
                (got - exact).abs() <= 1e-12 * exact.max(1.0),
                "{tau}: {got} {exact}"
            );
        }
    }
    // The integrator's node phases (u_k 2 pi / 2S, from the deviation D = phi - w_ref tau)
    // against the closed form, out to node 10^8 (tau = 10^8 h / 2 ~ 3.5e6, past the ramp:
    // its last segment extended).
    let h = TAU / w1 / S as f64;
    for k in [0u64, 1, 7, 1000, 123_457, 10_000_000, 100_000_000] {
        let tau = k as f64 * 0.5 * h;
        let exact = w0 * tau + 0.5 * a * tau * tau;
        let got = node_phase_rad(&lin, S, k);
        assert!(
            (got - exact).abs() <= 1e-12 * exact.max(1.0),
            "node {k}: {got} {exact}"
        );
    }
    // Windows of one period, one per period: the ramp's whole periods are floor(phi(T) / 2 pi)
    // (the last, partial one dropped).
    let short = SpeedProfile::linear(0.9, 1.1, 200.0 * TAU).unwrap();
    let mut sp = spec(exact_of(&study_curve()), 0.08, short.clone());
    (sp.window_periods, sp.hop_periods) = (1, 1);
    let run = runup(&sp).unwrap();
    let whole = (short.phase_rad(short.duration_tau()) / TAU).floor() as usize;
    assert!(
        run.windows.len() == whole || run.windows.len() + 1 == whole,
        "{} {whole}",
        run.windows.len()
    );
    assert_eq!(whole, 200);
}

/// The stationary response (up sweep) of the study model at `load` over `values`.
fn stationary(load: f64, values: Vec<f64>, s: u32) -> Vec<(f64, f64, f64)> {
    let curve = study_curve();
    let mut settings = gearwear::dynamics::recording_settings(s, 200, 120);
    settings.series_samples_per_period = s;
    settings.series_periods = settings.recorded_periods();
    let spec = ResponseSpec {
        model: ModelKind::Study,
        tables: vec![curve.table(s).unwrap()],
        psi_rad: 0.0,
        param: SweptParam::Omega,
        values,
        chains: vec![params(load)],
        settings,
    };
    let r = response(&spec, &CpuBackend::new()).unwrap();
    r.steps
        .iter()
        .filter(|s| s.direction == Direction::Up)
        .map(|s| (s.value, s.peak_to_peak, s.rms))
        .collect()
}

/// Branch value `q` (1: peak-to-peak, 2: RMS) at `w`, linear between the sweep's values.
fn interp(branch: &[(f64, f64, f64)], w: f64, q: usize) -> f64 {
    let i = branch
        .partition_point(|p| p.0 <= w)
        .clamp(1, branch.len() - 1);
    let (a, b) = (branch[i - 1], branch[i]);
    let (ya, yb) = if q == 1 { (a.1, b.1) } else { (a.2, b.2) };
    ya + (yb - ya) * (w - a.0) / (b.0 - a.0)
}

fn ramp(load: f64, w0: f64, w1: f64, periods: f64, settle: u32, s: u32) -> RunupRun {
    let t = 2.0 * periods * TAU / (w0 + w1);
    let mut sp = spec(
        exact_of(&study_curve()),
        load,
        SpeedProfile::linear(w0, w1, t).unwrap(),
    );
    sp.settle_periods = settle;
    sp.steps_per_period = s;
    runup(&sp).unwrap()
}

#[test]
fn a_slower_ramp_converges_to_the_stationary_branch() {
    // S = 256 here: the peak between samples is then underestimated by at most
    // 1 - cos(pi / 256) = 7.5e-5 of the amplitude, on the ramp and the stationary sweep alike.
    let s = 256;
    let branch = stationary(0.08, (0..=26).map(|k| 0.74 + 0.01 * k as f64).collect(), s);
    let mut errs = Vec::new();
    for periods in [250.0, 500.0, 1000.0] {
        let run = ramp(0.08, 0.75, 1.0, periods, 200, s);
        let inside = || {
            run.windows
                .iter()
                .filter(|w| w.omega >= 0.78 && w.omega <= 0.97)
        };
        let err = |q: usize| {
            inside()
                .map(|w| {
                    let v = if q == 1 { w.peak_to_peak() } else { w.rms };
                    (v - interp(&branch, w.omega, q)).abs()
                })
                .fold(0.0, f64::max)
        };
        let (e_pp, e_rms) = (err(1), err(2));
        eprintln!("ramp over {periods} periods: largest error p-p {e_pp:.3e}, RMS {e_rms:.3e}");
        errs.push((e_pp, e_rms));
    }
    // Measured: p-p 2.07e-3, 1.04e-3, 5.2e-4 (the lag behind the branch and the window's
    // spread, both proportional to the rate: first order); RMS 1.0e-4 .. 5e-5 (down to the
    // linear interpolation of the branch between its values 0.01 apart).
    for k in 1..errs.len() {
        let ratio = errs[k - 1].0 / errs[k].0;
        assert!(ratio > 1.8 && ratio < 2.2, "p-p errors {errs:?}");
    }
    assert!(errs[2].0 < 1e-3, "{errs:?}");
    assert!(errs.iter().all(|e| e.1 < 2e-4), "{errs:?}");
}

#[test]
fn a_fast_ramp_jumps_later_than_a_slow_one_and_the_stationary_sweep() {
    let branch = stationary(0.04, (0..=22).map(|k| 0.80 + 0.01 * k as f64).collect(), S);
    // The stationary up sweep's jump: the largest rise of its peak-to-peak above w_h 0.85
    // (measured: 0.545 at 0.95 -> 0.875 at 0.96).
    let k = (6..branch.len())
        .max_by(|&a, &b| {
            let d = |i: usize| branch[i].1 - branch[i - 1].1;
            d(a).total_cmp(&d(b))
        })
        .unwrap();
    let (w_before, w_after) = (branch[k - 1].0, branch[k].0);
    assert!(
        (w_before - 0.95).abs() < 1e-9 && branch[k].1 - branch[k - 1].1 > 0.25,
        "{branch:?}"
    );
    let mut jumps = Vec::new();
    for periods in [4000.0, 1000.0, 250.0] {
        let run = ramp(0.04, 0.80, 1.02, periods, 300, S);
        let j = run
            .jumps
            .iter()
            .find(|j| j.peak_to_peak_after > j.peak_to_peak_before);
        let j = j.unwrap_or_else(|| panic!("no rise over {periods} periods: {:?}", run.jumps));
        assert!(j.peak_to_peak_after - j.peak_to_peak_before > 0.25, "{j:?}");
        jumps.push(j.omega);
    }
    // Measured: 0.9586 (4000 periods), 0.9606 (1000), 0.9668 (250): the slowest inside the
    // stationary interval (0.95, 0.96], each faster ramp later.
    eprintln!("jump speeds {jumps:?}, stationary between {w_before} and {w_after}");
    assert!(jumps[0] > w_before && jumps[0] <= w_after, "{jumps:?}");
    assert!(jumps[0] < jumps[1] && jumps[1] < jumps[2], "{jumps:?}");
    assert!(jumps[2] - jumps[0] > 0.005, "{jumps:?}");
}

#[test]
fn linear_interpolation_error_is_the_analytic_one_for_a_cosine() {
    // kbar(Y) = 1 + a cos(2 pi Y) on n nodes: the chord between nodes Y_i, Y_i+1 at the
    // midpoint is 1 + a cos(2 pi Y_mid) cos(pi / n), so the error there is
    // a cos(2 pi Y_mid) (cos(pi / n) - 1), Y_mid = (i + 1/2) / n: largest
    // a (1 - cos(pi / n)) cos(pi / n) (the midpoint nearest Y = 0), mean
    // a (1 - cos(pi / n)) mean_i |cos(2 pi Y_mid)|.
    let a = 0.3;
    let f = move |y: f64| vec![1.0 + a * (TAU * y).cos()];
    let coarse = PhaseTable::from_fn(32, &["kbar"], f).unwrap();
    let fine = PhaseTable::from_fn(64, &["kbar"], f).unwrap();
    let e = gearwear::response::runup::interpolation_error(&coarse, &fine).unwrap();
    let n = 64.0;
    let c = (std::f64::consts::PI / n).cos();
    let max = a * (1.0 - c) * c;
    assert!((e.max_abs - max).abs() < 1e-12, "{e:?} {max}");
    assert!((e.max_abs_mesh_stiffness - max).abs() < 1e-12, "{e:?}");
    let mean_cos = (0..64)
        .map(|i| (TAU * (i as f64 + 0.5) / n).cos().abs())
        .sum::<f64>()
        / n;
    let mean = a * (1.0 - c) * mean_cos;
    assert!((e.mean_abs - mean).abs() < 1e-12, "{e:?} {mean}");
    // A ramp on the tabulated series (8 x the nodes, interpolated) against the series
    // evaluated exactly at every phase: the envelopes agree to 1e-5 (measured 1.2e-6).
    let curve = study_curve();
    let profile = SpeedProfile::linear(0.8, 1.0, 300.0 * TAU / 0.9).unwrap();
    let exact = runup(&spec(exact_of(&curve), 0.08, profile.clone())).unwrap();
    let table = runup(&spec(
        PhaseCurve::Table(curve.table(8 * S).unwrap()),
        0.08,
        profile,
    ))
    .unwrap();
    assert_eq!(exact.windows.len(), table.windows.len());
    let d = exact
        .windows
        .iter()
        .zip(&table.windows)
        .map(|(x, y)| (x.peak_to_peak() - y.peak_to_peak()).abs())
        .fold(0.0, f64::max);
    eprintln!("largest p-p difference, table against exact: {d:.3e}");
    assert!(d < 1e-5, "{d}");
}

#[test]
fn a_coast_down_jumps_later_than_the_stationary_down_sweep() {
    // Light load, 1.02 -> 0.80 over 1000 periods: the stationary down sweep falls between
    // 0.83 and 0.82 (docs/runup.md); the ramp's envelope falls below 0.82 (measured 0.813).
    let t = 2.0 * 1000.0 * TAU / 1.82;
    let mut sp = spec(
        exact_of(&study_curve()),
        0.04,
        SpeedProfile::linear(0.80, 1.02, t).unwrap().reversed(),
    );
    sp.settle_periods = 300;
    let run = runup(&sp).unwrap();
    let fall = run
        .jumps
        .iter()
        .rfind(|j| j.peak_to_peak_after < j.peak_to_peak_before - 0.25)
        .unwrap_or_else(|| panic!("{:?}", run.jumps));
    eprintln!("coast-down falls at {}", fall.omega);
    assert!(fall.omega < 0.82 && fall.omega > 0.80, "{fall:?}");
}

#[test]
fn bad_profiles_and_windows_are_refused_naming_the_field() {
    use gearwear::response::runup_profile::parse_profile_csv;
    let msg = |e: gearwear::Error| e.to_string();
    let e = msg(SpeedProfile::new(vec![0.0, 1.0, 1.0], vec![1.0, 1.0, 1.0]).unwrap_err());
    assert!(e.contains("time[2]") && e.contains("> time[1]"), "{e}");
    let e = msg(SpeedProfile::new(vec![0.0, 1.0], vec![1.0, f64::NAN]).unwrap_err());
    assert!(e.contains("w_h[1]") && e.contains("NaN"), "{e}");
    let e = msg(SpeedProfile::linear(0.9, 1.0, 0.0).unwrap_err());
    assert!(e.contains("duration") && e.contains("> 0"), "{e}");
    let e = msg(parse_profile_csv("time_s,driven_speed_rpm\n0,100\n1,-5\n", "p.csv").unwrap_err());
    assert!(
        e.contains("p.csv row 2, driven_speed_rpm") && e.contains("-5"),
        "{e}"
    );
    let e = msg(parse_profile_csv("time_s,driven_speed_rpm\n0,100\n0,200\n", "p.csv").unwrap_err());
    assert!(
        e.contains("row 2, time_s") && e.contains("strictly increasing"),
        "{e}"
    );
    let e =
        msg(parse_profile_csv("time_s,driven_speed_rpm\n0,100\ninf,200\n", "p.csv").unwrap_err());
    assert!(e.contains("row 2, time_s") && e.contains("finite"), "{e}");
    let ok = parse_profile_csv(
        "# a comment\ntime_s,driven_speed_rpm,torque_nm\n0,100,5\n1.5,200,6\n",
        "p.csv",
    )
    .unwrap();
    assert_eq!(ok, vec![[0.0, 100.0], [1.5, 200.0]]);
    let mut sp = spec(
        exact_of(&study_curve()),
        0.08,
        SpeedProfile::linear(0.9, 1.0, 100.0).unwrap(),
    );
    sp.window_periods = 0;
    assert!(msg(runup(&sp).unwrap_err()).contains("--window-periods"));
    (sp.window_periods, sp.hop_periods) = (4, 5);
    assert!(msg(runup(&sp).unwrap_err()).contains("--hop-periods"));
    sp.hop_periods = 2;
    // The study's one-channel curve given to a per-pair model is refused (its channels).
    sp.model = ModelKind::Mdof;
    assert!(runup(&sp).is_err());
    // A pair-wise table given to the study model is refused, not misread.
    sp.model = ModelKind::Study;
    let pw = gearwear::dynamics::curve::pairwise_stiffness(&Config::default(), 0.0)
        .unwrap()
        .0;
    sp.curve = PhaseCurve::Table(pw.table(S).unwrap());
    assert!(runup(&sp).is_err());
}
