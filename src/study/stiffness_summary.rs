//! The mesh stiffness of the configured pair, optionally worn, summarised: the curve over one
//! mesh period, its extremes and pair fractions, the ISO 6336 comparison, the pair at the pitch
//! point and the Fourier fit. `gearwear stiffness --json` prints a [`StiffnessSummary`] and the
//! Python package's `stiffness()` returns the same numbers; both call [`report`].

use crate::config::Config;
use crate::error::{Error, Result};
use crate::fourier::FourierSeries;
use crate::gear::GearPair;
use crate::simulation::inputs::FieldName;
use crate::stiffness::{iso, pair_stiffness, MeshCurve, PairStiffness, ToothWear};
use crate::wear::WearRun;
use serde::Serialize;

/// One sample of the mesh stiffness.
#[derive(Debug, Clone, Serialize)]
pub struct Sample {
    /// Mesh phase `Y` in `[0, 1)`, mesh periods.
    pub phase: f64,
    /// Mesh stiffness, N/m.
    pub k_n_per_m: f64,
    /// Tooth pairs in contact.
    pub pairs: usize,
}

/// The stiffness components of one tooth pair, N/m (`[driving, driven]` for the per-tooth ones).
#[derive(Debug, Clone, Serialize)]
pub struct Components {
    /// The pair's total stiffness, N/m.
    pub total: f64,
    /// Hertzian contact, N/m.
    pub hertz: f64,
    /// Bending, N/m.
    pub bending: [f64; 2],
    /// Shear, N/m.
    pub shear: [f64; 2],
    /// Axial compression, N/m.
    pub axial: [f64; 2],
    /// Fillet foundation, N/m.
    pub fillet: [f64; 2],
}

impl From<PairStiffness> for Components {
    fn from(p: PairStiffness) -> Self {
        Components {
            total: p.total_n_per_m,
            hertz: p.hertz,
            bending: p.bending,
            shear: p.shear,
            axial: p.axial,
            fillet: p.fillet,
        }
    }
}

/// The JSON of `gearwear stiffness --json` (its keys are a documented output).
#[derive(Debug, Clone, Serialize)]
pub struct StiffnessSummary {
    /// Wear cycles of the driven gear (0: unworn).
    pub wear_cycles: f64,
    /// Archard wear coefficient used, m^2/N.
    pub wear_coefficient_m2_per_n: f64,
    /// Contact ratio of the pair.
    pub contact_ratio: f64,
    /// Mean mesh stiffness, N/m.
    pub mean_n_per_m: f64,
    /// Smallest mesh stiffness over the period, N/m.
    pub min_n_per_m: f64,
    /// Largest mesh stiffness over the period, N/m.
    pub max_n_per_m: f64,
    /// Mean mesh stiffness of the unworn pair `K_m0`, N/m (the normalisation).
    pub reference_mean_n_per_m: f64,
    /// Reduction of the mean by wear, percent of `K_m0`.
    pub reduction_percent: f64,
    /// Fraction of the period with three pairs in contact.
    pub three_pair_fraction: f64,
    /// Fraction with two pairs.
    pub two_pair_fraction: f64,
    /// Fraction with one pair.
    pub one_pair_fraction: f64,
    /// ISO 6336-1 mesh stiffness `c_gamma_alpha b`, N/m.
    pub iso6336_mesh_n_per_m: f64,
    /// ISO 6336-1 single stiffness `c'`, N/(mm um).
    pub iso6336_single_n_per_mm_um: f64,
    /// The components of one pair at the pitch point, N/m.
    pub pair_at_pitch_n_per_m: Components,
    /// The curve, `samples_per_period` samples.
    pub samples: Vec<Sample>,
    /// Fourier fit of `k / K_m0`.
    pub fourier: FourierSeries,
}

/// A computed stiffness: the summary and what the CLI's files and plots also need.
#[derive(Debug, Clone)]
pub struct StiffnessReport {
    /// The summary.
    pub summary: StiffnessSummary,
    /// The gear pair.
    pub pair: GearPair,
    /// The (worn) mesh curve.
    pub curve: MeshCurve,
    /// Both teeth's wear profiles, when worn.
    pub wear: Option<[ToothWear; 2]>,
    /// Quadrature panels used.
    pub panels: usize,
}

/// `gearwear stiffness` and Python's `stiffness()`: the user's inputs checked in order
/// (`wear_cycles`, `samples` in [16, 16384], `harmonics` in [1, samples/2 - 1]; `None` takes the
/// configuration's), naming each as the user spells it (`name`), then [`report`].
pub fn report_for(
    mut config: Config,
    wear_cycles: f64,
    samples: Option<i64>,
    harmonics: Option<i64>,
    name: FieldName,
) -> Result<StiffnessReport> {
    crate::wear::check_cycles(&name("wear_cycles"), wear_cycles)?;
    if let Some(m) = samples {
        if !(16..=16384).contains(&m) {
            return Err(Error::invalid(name("samples"), m, "integer in [16, 16384]"));
        }
        config.stiffness.samples_per_period = m as usize;
    }
    let m = config.stiffness.samples_per_period;
    let h = match harmonics {
        Some(h) => usize::try_from(h).map_err(|_| {
            Error::invalid(
                name("harmonics"),
                h,
                format!(
                    "integer in [1, samples/2 - 1 = {}]",
                    (m / 2).saturating_sub(1)
                ),
            )
        })?,
        None => config.dynamics.harmonics,
    };
    check_harmonics(&name("harmonics"), h, m)?;
    report(&config, wear_cycles, h)
}

/// Check a harmonics count `h` for a curve of `samples` per period: `1 <= h < samples / 2`;
/// `field` is the user's name for it (`--harmonics`, `harmonics`).
pub fn check_harmonics(field: &str, harmonics: usize, samples: usize) -> Result<()> {
    if harmonics == 0 || harmonics >= samples / 2 {
        return Err(Error::invalid(
            field,
            harmonics,
            format!(
                "integer in [1, samples/2 - 1 = {}]",
                (samples / 2).saturating_sub(1)
            ),
        ));
    }
    Ok(())
}

/// The mesh stiffness of `config`'s pair after `wear_cycles` (checked by the caller, e.g. with
/// [`crate::wear::check_cycles`]) at the configured wear coefficient, with a Fourier fit of
/// `harmonics` (checked with [`check_harmonics`]).
pub fn report(config: &Config, wear_cycles: f64, harmonics: usize) -> Result<StiffnessReport> {
    let m = config.stiffness.samples_per_period;
    let pair = GearPair::new(config)?;
    let panels = config.stiffness.quadrature_panels;
    let kw = config.wear.wear_coefficient_m2_per_n;
    let mut run = WearRun::new(config)?;
    if wear_cycles > 0.0 {
        let sev = kw * wear_cycles;
        run.advance_to(sev, sev / config.wear.steps.max(1) as f64);
    }
    let worn = wear_cycles > 0.0 && kw > 0.0;
    let wear = worn.then(|| run.tooth_wear());
    let wear_ref: Option<[&ToothWear; 2]> = wear.as_ref().map(|w| [&w[0], &w[1]]);
    let curve = run.curve().clone();
    let norm = run.normalised()?;
    let fourier = norm.fourier(harmonics);
    let (mn, mx) = curve
        .mesh_n_per_m
        .iter()
        .fold((f64::MAX, f64::MIN), |(a, b), &v| (a.min(v), b.max(v)));
    let iso = iso::iso6336(&pair);
    let pitch = pair_stiffness(&pair, pair.pitch_point_position_m(), wear_ref, panels);
    let summary = StiffnessSummary {
        wear_cycles,
        wear_coefficient_m2_per_n: kw,
        contact_ratio: pair.contact_ratio,
        mean_n_per_m: curve.mean_n_per_m(),
        min_n_per_m: mn,
        max_n_per_m: mx,
        reference_mean_n_per_m: norm.reference_mean_n_per_m,
        reduction_percent: norm.reduction_percent,
        three_pair_fraction: curve.pairs_fraction(3),
        two_pair_fraction: curve.pairs_fraction(2),
        one_pair_fraction: curve.pairs_fraction(1),
        iso6336_mesh_n_per_m: iso.mesh_n_per_m,
        iso6336_single_n_per_mm_um: iso.single_n_per_mm_um,
        pair_at_pitch_n_per_m: pitch.into(),
        samples: curve
            .mesh_n_per_m
            .iter()
            .zip(&curve.pairs)
            .enumerate()
            .map(|(i, (&k, &p))| Sample {
                phase: i as f64 / m as f64,
                k_n_per_m: k,
                pairs: p,
            })
            .collect(),
        fourier,
    };
    Ok(StiffnessReport {
        summary,
        pair,
        curve,
        wear,
        panels,
    })
}
