//! `gearwear response`: up and down sweeps carrying the state (issue 10).
//!
//! * With constant stiffness and no backlash the model is the linear oscillator
//!   `x'' + 2 xi x' + x = F_m + f_h w^2 cos(w tau)`, whose steady amplitude is
//!   `A = f_h w^2 / sqrt((1 - w^2)^2 + (2 xi w)^2)`: the RMS about the mean is `A / sqrt(2)` (exact
//!   for whole periods of samples, so 1e-6 covers RK4's error at S = 128), the sampled
//!   peak-to-peak lies in `[2A cos(pi / ssp), 2A]`, and the up and down branches coincide (no
//!   jump, no hysteresis).
//! * The study pair at heavy load (F_m = 0.08) has the backlash's softening jump: the up and
//!   down branches differ between w_h ~ 1.06 and 1.28, with a jump on each.
//! * The GPU gives the CPU's numbers (f32, bit for bit on lavapipe).

use crate::gpu_support;

use gearwear::backend::cpu::CpuBackend;
use gearwear::backend::gpu::GpuOptions;
use gearwear::config::Config;
use gearwear::dynamics::{
    IntegrationSettings, ModelKind, PhaseTable, Precision, StiffnessNodes, TrajectoryParams,
};
use gearwear::response::{response, Direction, ResponseSpec, SweptParam};

fn settings(precision: Precision) -> IntegrationSettings {
    let mut s = gearwear::dynamics::recording_settings(128, 160, 100);
    s.series_samples_per_period = 64;
    s.series_periods = s.recorded_periods();
    s.precision = precision;
    s
}

fn linear_spec(values: Vec<f64>) -> ResponseSpec {
    ResponseSpec {
        model: ModelKind::Study,
        tables: vec![PhaseTable::from(
            StiffnessNodes::constant(128, 1.0).unwrap(),
        )],
        psi_rad: 0.0,
        param: SweptParam::Omega,
        values,
        chains: vec![TrajectoryParams {
            backlash: 0.0,
            load: 0.1,
            ..TrajectoryParams::study_light_load()
        }],
        settings: settings(Precision::F64),
    }
}

#[test]
fn linear_oscillator_matches_the_analytic_response_both_ways() {
    let values: Vec<f64> = (0..15).map(|k| 0.5 + 0.07 * k as f64).collect();
    let spec = linear_spec(values);
    let r = response(&spec, &CpuBackend::new()).unwrap();
    assert_eq!(r.steps.len(), 30);
    let (xi, fh) = (0.05, 0.1);
    for s in &r.steps {
        let w = s.value;
        let a = fh * w * w / ((1.0 - w * w).powi(2) + (2.0 * xi * w).powi(2)).sqrt();
        let rms = a / 2f64.sqrt();
        assert!(
            (s.rms - rms).abs() < 1e-6 * rms,
            "w = {w} {:?}: rms {} vs {rms}",
            s.direction,
            s.rms
        );
        let lo = 2.0 * a * (std::f64::consts::PI / 64.0).cos();
        assert!(
            s.peak_to_peak >= lo * (1.0 - 1e-6) && s.peak_to_peak <= 2.0 * a * (1.0 + 1e-6),
            "w = {w}: p-p {} not in [{lo}, {}]",
            s.peak_to_peak,
            2.0 * a
        );
        assert!((s.mean - 0.1).abs() < 1e-6, "mean {}", s.mean);
        assert_eq!(s.class, "periodic-1");
    }
    assert!(r.jumps.is_empty(), "{:?}", r.jumps);
    assert!(r.hysteresis.is_empty(), "{:?}", r.hysteresis);
}

#[test]
fn heavy_load_backlash_softening_jump_and_hysteresis() {
    let config = Config::default();
    let (curve, _) = gearwear::dynamics::curve::study_stiffness(
        &config,
        0.0,
        config.dynamics.stiffness,
        config.dynamics.harmonics,
    )
    .unwrap();
    let values: Vec<f64> = (0..29).map(|k| 0.9 + 0.02 * k as f64).collect();
    let spec = ResponseSpec {
        model: ModelKind::Study,
        tables: vec![curve.table(128).unwrap()],
        psi_rad: 0.0,
        param: SweptParam::Omega,
        values,
        chains: vec![TrajectoryParams {
            load: 0.08,
            ..config.dynamics.params()
        }],
        settings: settings(Precision::F64),
    };
    let r = response(&spec, &CpuBackend::new()).unwrap();
    let band = r
        .hysteresis
        .iter()
        .max_by(|a, b| a.max_rms_difference.total_cmp(&b.max_rms_difference))
        .expect("a hysteresis band");
    println!("hysteresis {band:?}; jumps {:?}", r.jumps);
    assert!(band.from >= 1.0 && band.to <= 1.35, "{band:?}");
    assert!(band.to - band.from >= 0.1, "{band:?}");
    for d in [Direction::Up, Direction::Down] {
        assert!(
            r.jumps
                .iter()
                .any(|j| j.direction == d && j.quantity == "rms" && j.from >= 1.0 && j.to <= 1.35),
            "no RMS jump on the {d:?} branch: {:?}",
            r.jumps
        );
    }
    // Contact loss (impacts) on the large-amplitude branch, none on the small one.
    let big = r
        .steps
        .iter()
        .filter(|s| s.value > 1.1 && s.value < 1.2)
        .map(|s| s.contact_loss_fraction)
        .fold(0.0, f64::max);
    assert!(big > 0.0, "contact loss on the resonant branch");
}

#[test]
fn gpu_gives_the_cpu_response() {
    let mut spec = linear_spec((0..5).map(|k| 0.8 + 0.1 * k as f64).collect());
    spec.settings.precision = Precision::F32;
    spec.chains[0].backlash = 0.5;
    let c = response(&spec, &CpuBackend::new()).unwrap();
    let g = response(&spec, &gpu_support::gpu(GpuOptions::default())).unwrap();
    for (a, b) in c.steps.iter().zip(&g.steps) {
        assert_eq!(
            a.rms.to_bits(),
            b.rms.to_bits(),
            "{} {:?}",
            a.value,
            a.direction
        );
        assert_eq!(a.peak_to_peak.to_bits(), b.peak_to_peak.to_bits());
        assert_eq!(a.class, b.class);
    }
}

#[test]
fn bad_sweeps_are_refused() {
    let e = response(&linear_spec(vec![1.0]), &CpuBackend::new()).unwrap_err();
    assert!(e.to_string().contains("at least 2 values"), "{e}");
    let e = response(&linear_spec(vec![1.0, 0.9]), &CpuBackend::new()).unwrap_err();
    assert!(e.to_string().contains("strictly increasing"), "{e}");
    let mut s = linear_spec(vec![0.9, 1.0]);
    s.settings.transient = s.settings.periods;
    // Refused for its cause: nothing is recorded when the transient is the whole run; the
    // error names the transient and the periods it must stay below.
    let e = response(&s, &CpuBackend::new()).unwrap_err().to_string();
    let periods = s.settings.periods.to_string();
    assert!(e.contains("transient") && e.contains(&periods), "{e}");
}
