//! The per-trajectory statistics reduced inside the integrators (issue 10, "reduction on the
//! device"): `x` mean / RMS / extremes, the largest drive-side mesh force, the contact-loss and
//! back-contact fractions, accumulated at the series samples by the CPU driver and by the WGSL
//! driver with the same operations (`backend::stat`).
//!
//! * Against the host: the same statistics computed here from the returned series (two-pass
//!   mean and RMS, the model's `contact_forces` at each sample's node) agree to 1e-12 relative
//!   (mean, RMS) and exactly (extremes, largest force, counts) in f64, for every registered
//!   model (`ModelKind::ALL`: the study, pair-wise with relief, friction, multi-DOF and linear
//!   models).
//! * Compact runs (`keep_series = false`) return no series and the same statistics, bit for bit.
//! * CPU and GPU: f32 bit for bit on lavapipe; f64 within 1e-9 relative on the mean and RMS of
//!   the periodic trajectories (lavapipe's f64 `fma` is unfused, so chaotic ones part ways).

use crate::gpu_support;

use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::GpuOptions;
use gearwear::backend::{Backend, EnsembleSolution, Summary, TrajectoryStatus};
use gearwear::config::Config;
use gearwear::dynamics::model::pairwise::TIP_RELIEF_UM;
use gearwear::dynamics::model::{consts_in, Model, ModelVisitor, SVec};
use gearwear::dynamics::phase::{node_rows, phase_at};
use gearwear::dynamics::{forcing_nodes, EnsembleProblem, ModelKind, Precision};
use gpu_support::*;

/// `n` trajectories of `model` with loads over [0.02, 0.10] (two tables; relief on the
/// pair-wise model), 16 series samples per period over the last 40 of 120 periods.
fn problem(model: ModelKind, precision: Precision, n: usize) -> EnsembleProblem {
    long_problem(model, precision, n, 120)
}

/// [`problem`] over `periods` periods, the last 40 recorded.
fn long_problem(model: ModelKind, precision: Precision, n: usize, periods: u32) -> EnsembleProblem {
    let mut s = settings(precision, periods, periods - 40, 40);
    s.series_periods = 40;
    let mut p = if model.per_pair() {
        EnsembleProblem {
            model,
            tables: vec![
                pair_table_for(model, 128, 0.0, true),
                pair_table_for(model, 128, 0.2, true),
            ],
            ..load_sweep(n, s, vec![stiffness(128, 0.0), stiffness(128, 0.0)])
        }
    } else {
        EnsembleProblem {
            model,
            ..load_sweep(n, s, vec![stiffness(128, 0.0), stiffness(128, 0.05)])
        }
    };
    // Every model's configured parameters (the lumped system's for mdof), and a relief per
    // trajectory where the model carries one.
    let setup = model.setup(&Config::default()).unwrap().model_params;
    for (i, t) in p.trajectories.iter_mut().enumerate() {
        t.model_params = setup;
        if model.sweepable().contains(&"tip_relief_um") {
            t.model_params[TIP_RELIEF_UM] = 0.05 * (i % 3) as f64;
        }
    }
    p
}

/// The statistics of trajectory `i` recomputed on the host from its series: two-pass mean
/// and RMS, extremes, and the forces of `M::contact_forces` at every sample's node.
fn host_summary<M: Model>(p: &EnsembleProblem, sol: &EnsembleSolution, i: usize) -> Summary {
    let t = &p.trajectories[i];
    let s = &p.settings;
    let series = sol.series_of(i);
    let n = series.len();
    let rows = node_rows::<f64>(
        &p.tables[t.stiffness_index as usize],
        &forcing_nodes(s.steps_per_period, p.psi_rad),
    );
    let c = consts_in::<M, f64>(t);
    let ssp = s.series_samples_per_period as usize;
    let stride = s.steps_per_period as usize / ssp;
    let forces: Vec<[f64; 2]> = series
        .iter()
        .enumerate()
        .map(|(k, &x)| {
            let mut y = M::State::<f64>::splat(0.0);
            y[0] = x;
            M::contact_forces(&c, &phase_at::<M>(&rows, 2 * (k % ssp) * stride), &y)
        })
        .collect();
    let mean = series.iter().sum::<f64>() / n as f64;
    let var = series.iter().map(|x| (x - mean) * (x - mean)).sum::<f64>() / n as f64;
    Summary {
        samples: n,
        mean,
        rms: var.sqrt(),
        min: series.iter().copied().fold(f64::INFINITY, f64::min),
        max: series.iter().copied().fold(f64::NEG_INFINITY, f64::max),
        force_max: forces.iter().map(|f| f[0]).fold(0.0, f64::max),
        contact_loss_fraction: forces.iter().filter(|f| f[0] == 0.0 && f[1] == 0.0).count() as f64
            / n as f64,
        back_contact_fraction: forces.iter().filter(|f| f[1] < 0.0).count() as f64 / n as f64,
    }
}

fn rel(a: f64, b: f64) -> f64 {
    (a - b).abs() / b.abs().max(1e-300)
}

/// [`check_against_host`] as a visitor: `expect_loss` unless the model has no backlash.
struct AgainstHost;

impl ModelVisitor for AgainstHost {
    type Output = ();
    fn visit<M: Model>(self) {
        check_against_host::<M>(M::KIND, M::KIND != ModelKind::Linear)
    }
}

/// The integrator's statistics of `model` against the host's; `expect_loss`: some trajectory
/// must lose contact (every model with backlash at the light loads; the linear oscillator
/// never separates).
fn check_against_host<M: Model>(model: ModelKind, expect_loss: bool) {
    let p = problem(model, Precision::F64, 64);
    let sol = CpuBackend::new().solve(&p, &|_| {}).unwrap();
    let (mut lossy, mut backs) = (0, 0);
    for i in 0..p.len() {
        assert_eq!(sol.status[i], TrajectoryStatus::Finished, "{model} {i}");
        let d = sol.summary_of(i).unwrap();
        let h = host_summary::<M>(&p, &sol, i);
        assert_eq!(d.samples, h.samples);
        assert!(rel(d.mean, h.mean) < 1e-12, "{model} {i}: {d:?} vs {h:?}");
        assert!(rel(d.rms, h.rms) < 1e-12, "{model} {i}: {d:?} vs {h:?}");
        assert_eq!(
            (d.min, d.max, d.force_max),
            (h.min, h.max, h.force_max),
            "{model} {i}"
        );
        assert_eq!(
            d.contact_loss_fraction, h.contact_loss_fraction,
            "{model} {i}"
        );
        assert_eq!(
            d.back_contact_fraction, h.back_contact_fraction,
            "{model} {i}"
        );
        lossy += (d.contact_loss_fraction > 0.0) as usize;
        backs += (d.back_contact_fraction > 0.0) as usize;
    }
    // The light loads lose contact (the study's light-load case does): the counts are exercised.
    assert_eq!(
        lossy > 0,
        expect_loss,
        "{model}: {lossy} trajectories lose contact"
    );
    println!(
        "{model}: {lossy} with contact loss, {backs} with back contact of {}",
        p.len()
    );
}

#[test]
fn integrator_statistics_equal_the_hosts_from_the_series() {
    for &model in ModelKind::ALL {
        model.visit(AgainstHost);
    }
}

#[test]
fn compact_runs_return_the_same_statistics_without_the_series() {
    for &model in ModelKind::ALL {
        for precision in [Precision::F64, Precision::F32] {
            let full = problem(model, precision, 40);
            let mut compact = full.clone();
            compact.settings.keep_series = false;
            let a = CpuBackend::new().solve(&full, &|_| {}).unwrap();
            let b = CpuBackend::new().solve(&compact, &|_| {}).unwrap();
            assert!(b.series.is_empty() && b.series_len == 0);
            assert_eq!(a.stats, b.stats, "{model} {precision}");
            assert_eq!(a.poincare, b.poincare, "{model} {precision}");
            let s = CpuBackend::scalar().solve(&compact, &|_| {}).unwrap();
            assert_eq!(s.stats, b.stats, "{model} {precision}: scalar path");
        }
    }
}

#[test]
fn gpu_statistics_are_the_cpus() {
    let g = gpu(GpuOptions::default());
    for &model in ModelKind::ALL {
        let mut p = problem(model, Precision::F32, 256);
        p.settings.keep_series = false;
        let c = CpuBackend::new().solve(&p, &|_| {}).unwrap();
        let d = g.solve(&p, &|_| {}).unwrap();
        assert_eq!(c.status, d.status, "{model}");
        assert!(d.series.is_empty());
        assert_eq!(c.stats, d.stats, "{model}: f32 bit for bit");
    }
    let gd = gpu_f64(GpuOptions::default());
    for &model in ModelKind::ALL {
        let p = long_problem(model, Precision::F64, 128, 600);
        let c = CpuBackend::new().solve(&p, &|_| {}).unwrap();
        let d = gd.solve(&p, &|_| {}).unwrap();
        let ids = periodic_ids(&c, 1e-12);
        assert!(ids.len() >= 16, "{model}: {} periodic", ids.len());
        for &i in &ids {
            let (a, b) = (c.summary_of(i).unwrap(), d.summary_of(i).unwrap());
            assert!(rel(a.mean, b.mean) < 1e-9, "{model} {i}: {a:?} vs {b:?}");
            assert!(rel(a.rms, b.rms) < 1e-9, "{model} {i}: {a:?} vs {b:?}");
        }
    }
}
