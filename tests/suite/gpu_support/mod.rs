//! Shared helpers of the GPU tests: the adapter (a hard failure with install instructions when
//! there is none — these tests never skip), the study's model and comparison statistics.
#![allow(dead_code)]

use gearwear::backend::gpu::{GpuBackend, GpuOptions, NO_ADAPTER_HELP};
use gearwear::backend::{EnsembleSolution, TrajectoryStatus};
use gearwear::dynamics::{
    EnsembleProblem, IntegrationSettings, Precision, StiffnessNodes, TrajectoryParams,
};

/// The GPU backend on the best adapter; panics (fails the test) with the install hint when
/// there is none.
pub fn gpu(options: GpuOptions) -> GpuBackend {
    match GpuBackend::new(options, false) {
        Ok(b) => b,
        Err(e) => {
            panic!("GPU tests need a wgpu adapter and found none usable: {e}\n{NO_ADAPTER_HELP}")
        }
    }
}

/// The GPU backend, requiring SHADER_F64 (lavapipe offers it).
pub fn gpu_f64(options: GpuOptions) -> GpuBackend {
    match GpuBackend::new(options, true) {
        Ok(b) => b,
        Err(e) => panic!(
            "GPU f64 tests need an adapter with SHADER_F64 (Mesa lavapipe has it): {e}\n{NO_ADAPTER_HELP}"
        ),
    }
}

/// Stand-in study stiffness: the 10-harmonic Fourier series of a 2/3-pair rectangular
/// alternation (three pairs over 30 % of the mesh period, mean 1), scaled by `1 - reduction`.
pub fn stiffness(steps: u32, reduction: f64) -> StiffnessNodes {
    let frac = 0.3_f64;
    let (lo, hi) = (1.0 - 0.3 * frac, 1.0 + 0.3 * (1.0 - frac));
    let series = |y: f64| {
        let mut k = frac * hi + (1.0 - frac) * lo;
        for n in 1..=10 {
            let nf = n as f64;
            let a = (hi - lo) / (std::f64::consts::PI * nf);
            let w = std::f64::consts::TAU * nf;
            k += a * ((w * frac).sin() * (w * y).cos() + (1.0 - (w * frac).cos()) * (w * y).sin());
        }
        k * (1.0 - reduction)
    };
    StiffnessNodes::from_fn(steps, series).unwrap()
}

/// A load sweep over [0.02, 0.10] of `n` trajectories, trajectory `i` on stiffness state
/// `i % states`.
pub fn load_sweep(
    n: usize,
    settings: IntegrationSettings,
    states: Vec<StiffnessNodes>,
) -> EnsembleProblem {
    let m = states.len();
    let per_state = (n / m).max(2);
    let trajectories = (0..n)
        .map(|i| TrajectoryParams {
            load: 0.02 + 0.08 * (i / m) as f64 / (per_state - 1) as f64,
            stiffness_index: (i % m) as u32,
            ..TrajectoryParams::study_light_load()
        })
        .collect();
    EnsembleProblem {
        settings,
        psi_rad: 0.0,
        model: gearwear::dynamics::ModelKind::Study,
        tables: states.into_iter().map(Into::into).collect(),
        trajectories,
        initial_states: None,
    }
}

/// Settings for the agreement runs (S = 128, 16 series samples per period).
pub fn settings(
    precision: Precision,
    periods: u32,
    transient: u32,
    points: u32,
) -> IntegrationSettings {
    IntegrationSettings {
        steps_per_period: 128,
        periods,
        transient,
        poincare_points: points,
        series_samples_per_period: 16,
        series_periods: points.min(periods - transient),
        lyapunov: true,
        precision,
        divergence_bound: 1e6,
        keep_series: true,
    }
}

/// Largest |a - b| over the Poincaré points of trajectories `ids`.
pub fn max_poincare_diff(a: &EnsembleSolution, b: &EnsembleSolution, ids: &[usize]) -> f64 {
    let mut m = 0.0_f64;
    for &i in ids {
        for (p, q) in a.poincare_of(i).zip(b.poincare_of(i)) {
            m = m.max((p[0] - q[0]).abs()).max((p[1] - q[1]).abs());
        }
    }
    m
}

/// Finished trajectories whose recorded Poincaré points repeat with a period <= 8 within `tol`.
pub fn periodic_ids(sol: &EnsembleSolution, tol: f64) -> Vec<usize> {
    (0..sol.len)
        .filter(|&i| {
            if sol.status[i] != TrajectoryStatus::Finished {
                return false;
            }
            let pts: Vec<[f64; 2]> = sol.poincare_of(i).collect();
            (1..=8).any(|per| {
                pts.len() > 2 * per
                    && (per..pts.len()).all(|k| {
                        (pts[k][0] - pts[k - per][0]).abs() < tol
                            && (pts[k][1] - pts[k - per][1]).abs() < tol
                    })
            })
        })
        .collect()
}

/// f64 with an unfused multiply-add (`a * b + c`, two roundings): the arithmetic of an adapter
/// whose f64 `fma` is not fused (lavapipe), for a bit-for-bit reference.
#[derive(Clone, Copy, Debug, PartialEq, PartialOrd)]
pub struct Unfused(pub f64);

impl std::ops::Add for Unfused {
    type Output = Unfused;
    fn add(self, o: Unfused) -> Unfused {
        Unfused(self.0 + o.0)
    }
}
impl std::ops::Sub for Unfused {
    type Output = Unfused;
    fn sub(self, o: Unfused) -> Unfused {
        Unfused(self.0 - o.0)
    }
}
impl std::ops::Mul for Unfused {
    type Output = Unfused;
    fn mul(self, o: Unfused) -> Unfused {
        Unfused(self.0 * o.0)
    }
}
impl std::ops::Div for Unfused {
    type Output = Unfused;
    fn div(self, o: Unfused) -> Unfused {
        Unfused(self.0 / o.0)
    }
}
impl std::ops::Neg for Unfused {
    type Output = Unfused;
    fn neg(self) -> Unfused {
        Unfused(-self.0)
    }
}
impl gearwear::dynamics::rk4::Real for Unfused {
    const ZERO: Self = Unfused(0.0);
    const ONE: Self = Unfused(1.0);
    const TWO: Self = Unfused(2.0);
    const FUSED: bool = false;
    fn from_f64(v: f64) -> Self {
        Unfused(v)
    }
    fn to_f64(self) -> f64 {
        self.0
    }
    fn madd(a: Self, b: Self, c: Self) -> Self {
        Unfused(a.0 * b.0 + c.0)
    }
    fn sqrt(self) -> Self {
        Unfused(self.0.sqrt())
    }
    fn ln(self) -> Self {
        Unfused(self.0.ln())
    }
    fn abs(self) -> Self {
        Unfused(self.0.abs())
    }
    fn is_finite(self) -> bool {
        self.0.is_finite()
    }
}

/// Poincaré points and final state of trajectory `i` of `problem`, integrated with the
/// reference step `rk4::step_tangent` in arithmetic `R` (the recording semantics of
/// `gearwear::backend::cpu`; the tangent is carried so the state arithmetic matches a Lyapunov run).
pub fn reference_poincare<R: gearwear::dynamics::rk4::Real>(
    problem: &EnsembleProblem,
    i: usize,
) -> (Vec<[f64; 2]>, [f64; 2]) {
    use gearwear::dynamics::rk4::{self, forcing_table, NodeTable, State, StepParams};
    let s = &problem.settings;
    let t = &problem.trajectories[i];
    let table = NodeTable::<R>::from_table(&problem.tables[t.stiffness_index as usize]);
    let c = forcing_table::<R>(s.steps_per_period, problem.psi_rad);
    let p = StepParams::<R>::from_trajectory(t, s.steps_per_period);
    let mut st = State::new(R::from_f64(t.x0), R::from_f64(t.v0));
    let mut points = Vec::new();
    for period in 0..s.periods {
        for j in 0..s.steps_per_period as usize {
            let cc = [c[2 * j], c[2 * j + 1], c[2 * j + 2]];
            rk4::step_tangent(&mut st, &p, table.step_nodes(j), cc);
        }
        let n = rk4::tangent_norm(st.dx, st.dv);
        st.dx = st.dx / n;
        st.dv = st.dv / n;
        if period >= s.periods - s.poincare_points {
            points.push([st.x.to_f64(), st.v.to_f64()]);
        }
    }
    (points, [st.x.to_f64(), st.v.to_f64()])
}

/// Largest |a - b| over the Poincaré points of trajectory `i`, with `a`'s points shifted by
/// the smallest number of periods `s` in `0..=8` that brings them within `tol` (else the
/// best-fitting shift), and that shift. A subharmonic
/// (period-n) orbit reached through a different transient is the same orbit entered at another
/// phase: its points are the same, shifted by whole periods.
pub fn orbit_diff(a: &EnsembleSolution, b: &EnsembleSolution, i: usize, tol: f64) -> (f64, usize) {
    let pa: Vec<[f64; 2]> = a.poincare_of(i).collect();
    let pb: Vec<[f64; 2]> = b.poincare_of(i).collect();
    (0..=8usize.min(pa.len() / 2))
        .map(|s| {
            let d = (0..pa.len() - s)
                .map(|k| {
                    (pa[k + s][0] - pb[k][0])
                        .abs()
                        .max((pa[k + s][1] - pb[k][1]).abs())
                })
                .fold(0.0, f64::max);
            (d, s)
        })
        .fold((f64::INFINITY, 0), |m, x| {
            if m.0 <= tol || m.0 <= x.0 {
                m
            } else {
                x
            }
        })
}

/// Wear cycles of the study's four wear states.
pub const STUDY_CYCLES: [f64; 4] = [0.0, 2e6, 6e6, 1e7];

/// The study's normalised mesh stiffness (Table 1 gear pair, `Config::default()`) after
/// `STUDY_CYCLES` of Archard wear, as the 10-harmonic Fourier series the study integrates,
/// tabulated at `steps` per period; computed once per test binary.
pub fn study_stiffness(steps: u32) -> Vec<StiffnessNodes> {
    use std::sync::OnceLock;
    static SERIES: OnceLock<Vec<gearwear::fourier::FourierSeries>> = OnceLock::new();
    let series = SERIES.get_or_init(|| {
        let config = gearwear::config::Config::default();
        STUDY_CYCLES
            .iter()
            .map(|&n| {
                gearwear::wear::worn(&config, n)
                    .expect("the study's worn stiffness")
                    .fourier(10)
            })
            .collect()
    });
    series
        .iter()
        .map(|f| StiffnessNodes::from_fn(steps, |y| f.eval(y)).expect("positive stiffness"))
        .collect()
}

/// Contact ratio of the synthetic HCR pair (the study pair's is 2.23).
pub const EPS: f64 = 2.23;

/// Stiffness of one tooth pair at roll position `s` (base pitches from the start of contact):
/// a parabola, stiffest mid-contact, zero outside `[0, EPS)`; scaled so the mesh mean is ~1.
pub fn pair_k(s: f64) -> f64 {
    if !(0.0..EPS).contains(&s) {
        return 0.0;
    }
    let u = s / EPS;
    (0.7 + 1.2 * u * (1.0 - u)) / (EPS * 0.9)
}

/// A tip-and-root-relief-like separation at roll position `s`: `a` at both ends of contact,
/// zero over the middle 60 %, quadratic in between.
pub fn pair_e(s: f64, a: f64) -> f64 {
    let u = (s / EPS).clamp(0.0, 1.0);
    let edge = ((0.2 - u).max(0.0)).max(u - 0.8) / 0.2;
    a * (edge * edge)
}

/// Signed friction arms of the synthetic pair at roll position `s` (the `farm1_j`, `farm2_j`
/// channels): arms `X_1 = 0.2 + 0.5 u`, `X_2 = 0.7 - 0.5 u` over the path `u = s / EPS`, the
/// pitch point at `u = 1/2`, signed by `tanh((X_1 - X_2) / 0.01)` as the gear geometry's.
pub fn pair_arms(s: f64) -> (f64, f64) {
    if pair_k(s) == 0.0 {
        return (0.0, 0.0);
    }
    let u = s / EPS;
    let (x1, x2) = (0.2 + 0.5 * u, 0.7 - 0.5 * u);
    let sg = pair_sign(s);
    (sg * x1, sg * x2)
}

/// The sliding sign of the synthetic pair at roll position `s` (the `fsign_j` channels): the
/// factor of [`pair_arms`], 0 out of contact.
pub fn pair_sign(s: f64) -> f64 {
    if pair_k(s) == 0.0 {
        return 0.0;
    }
    let u = s / EPS;
    (((0.2 + 0.5 * u) - (0.7 - 0.5 * u)) / 0.01).tanh()
}

/// The synthetic pair's table with the channels of `model` (a per-pair model), picked by name
/// from the pair-wise channels of [`pair_table`] and the friction arms of [`pair_arms`].
pub fn pair_table_for(
    model: gearwear::dynamics::ModelKind,
    steps: u32,
    a: f64,
    per_um: bool,
) -> gearwear::dynamics::PhaseTable {
    let pw = pair_table(steps, a, per_um);
    let slots = gearwear::dynamics::model::pairwise::SLOTS;
    let n = pw.values.len() / pw.channels.len();
    let want = model.table_channels();
    gearwear::dynamics::PhaseTable::from_fn(steps, want, |y| {
        let node = ((y * (n as f64)).round() as usize).min(n - 1);
        want.iter()
            .map(|c| {
                if let Some(k) = pw.channels.iter().position(|p| p == c) {
                    pw.values[node * pw.channels.len() + k]
                } else {
                    let j: usize = c[c.len() - 1..].parse().unwrap();
                    assert!(j < slots, "{c}");
                    let arms = pair_arms(y + j as f64);
                    if c.starts_with("farm1_") {
                        arms.0
                    } else if c.starts_with("fsign_") {
                        pair_sign(y + j as f64)
                    } else {
                        assert!(c.starts_with("farm2_"), "unknown channel {c}");
                        arms.1
                    }
                }
            })
            .collect()
    })
    .unwrap()
}

/// The pair-wise table of the synthetic pair with relief amount `a` (nondimensional); with
/// `per_um`, the separation per unit of relief in the `rbar_j` channels, else zeros there.
pub fn pair_table(steps: u32, a: f64, per_um: bool) -> gearwear::dynamics::PhaseTable {
    gearwear::dynamics::PhaseTable::from_fn(steps, <gearwear::dynamics::model::PairwiseModel as gearwear::dynamics::model::Model>::TABLE_CHANNELS, |y| {
        let back: f64 = (0..gearwear::dynamics::model::pairwise::SLOTS).map(|j| pair_k(y + j as f64)).sum();
        let mut v = vec![back];
        for j in 0..gearwear::dynamics::model::pairwise::SLOTS {
            let s = y + j as f64;
            let k = pair_k(s);
            v.push(k);
            v.push(if k > 0.0 { pair_e(s, a) } else { 0.0 });
        }
        // The separation per unit of relief (the `rbar_j` channels).
        for j in 0..gearwear::dynamics::model::pairwise::SLOTS {
            let s = y + j as f64;
            v.push(if per_um && pair_k(s) > 0.0 {
                pair_e(s, 1.0)
            } else {
                0.0
            });
        }
        v
    })
    .unwrap()
}
