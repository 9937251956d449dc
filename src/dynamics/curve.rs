//! The stiffness tables a model integrates, from any source: the gear physics at a wear state
//! (one mesh stiffness as a Fourier series or the exact curve, or the per-pair tables of the
//! loaded contact), a user's Fourier file. [`model_stiffness`] is the one place a model and a
//! wear state become tables.

use crate::config::Config;
use crate::contact::{PairPhase, UnitTipRelief};
use crate::dynamics::{ModelKind, PhaseTable, StiffnessNodes, StiffnessRepresentation};
use crate::error::{Error, Result};
use crate::fourier::FourierSeries;
use crate::stiffness::NormalisedStiffness;
use std::path::Path;
use std::sync::Arc;

/// The phase inputs of a model over one mesh period, from any source (the gear physics at a
/// wear state, a truncated Fourier series, a user's file, the per-pair contact data), that can
/// be tabulated at any `S`: for the study model the normalised mesh stiffness `kbar(Y)`, for
/// the pair-wise model the back-side stiffness and each pair slot's stiffness and deviation
/// (the channels of [`crate::dynamics::ModelKind::table_channels`]).
#[derive(Clone)]
pub struct StiffnessCurve {
    /// Where it came from, in words (`study pair, 2e6 cycles, 10 harmonics`).
    pub label: String,
    /// The model whose channels this curve gives.
    pub model: ModelKind,
    /// The channels `channels` computes, in order: a superset of the model's
    /// (`ModelKind::table_channels`); [`StiffnessCurve::table`] picks the model's by name.
    provides: &'static [&'static str],
    channels: Arc<dyn Fn(f64) -> Vec<f64> + Send + Sync>,
    kbar: Arc<dyn Fn(f64) -> f64 + Send + Sync>,
}

impl std::fmt::Debug for StiffnessCurve {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("StiffnessCurve")
            .field("label", &self.label)
            .finish()
    }
}

impl StiffnessCurve {
    /// A study-model curve from a function `kbar(Y)` of the mesh phase `Y` in `[0, 1)`.
    pub fn from_fn(
        label: impl Into<String>,
        kbar: impl Fn(f64) -> f64 + Send + Sync + 'static,
    ) -> Self {
        let kbar: Arc<dyn Fn(f64) -> f64 + Send + Sync> = Arc::new(kbar);
        let k2 = kbar.clone();
        StiffnessCurve {
            label: label.into(),
            model: ModelKind::Study,
            provides: &["kbar"],
            channels: Arc::new(move |y| vec![k2(y)]),
            kbar,
        }
    }

    /// The per-pair curve from the per-pair contact data (the pair-wise model's, fed to any
    /// model with per-pair inputs by [`StiffnessCurve::with_model`]): back-side stiffness, then
    /// `(kbar_j, ebar_j)` for the three slots (slots the pair does not use are 0), then the
    /// separation per um of tip relief `rbar_j` of each slot (0 without `relief`), then the
    /// signed friction arms `farm1_j`, `farm2_j` ([`PairPhase::friction_arms`]) and the signs
    /// `fsign_j` ([`PairPhase::friction_sign`]): the channels of [`PER_PAIR_CHANNELS`].
    pub fn pairwise(
        label: impl Into<String>,
        phase: PairPhase,
        relief: Option<UnitTipRelief>,
    ) -> Result<Self> {
        use crate::dynamics::model::pairwise::SLOTS;
        if phase.slots() > SLOTS {
            return Err(Error::invalid(
                "contact ratio",
                format!("{} pairs in contact", phase.slots()),
                format!("at most {SLOTS} pairs for the pair-wise model"),
            ));
        }
        let phase = Arc::new(phase);
        let p2 = phase.clone();
        Ok(StiffnessCurve {
            label: label.into(),
            model: ModelKind::Pairwise,
            provides: PER_PAIR_CHANNELS,
            channels: Arc::new(move |y| {
                let mut v = vec![phase.back_kbar(y)];
                for j in 0..SLOTS {
                    let (k, e) = if j < phase.slots() {
                        phase.eval(j, y)
                    } else {
                        (0.0, 0.0)
                    };
                    v.push(k);
                    v.push(e);
                }
                for j in 0..SLOTS {
                    v.push(match &relief {
                        Some(r) if j < phase.slots() => r.eval(j, y),
                        _ => 0.0,
                    });
                }
                let arms: Vec<(f64, f64)> = (0..SLOTS).map(|j| phase.friction_arms(j, y)).collect();
                v.extend(arms.iter().map(|a| a.0));
                v.extend(arms.iter().map(|a| a.1));
                v.extend((0..SLOTS).map(|j| phase.friction_sign(j, y)));
                v
            }),
            kbar: Arc::new(move |y| (0..p2.slots()).map(|j| p2.eval(j, y).0).sum()),
        })
    }

    /// The same curve fed to another model whose table channels it provides (the per-pair
    /// curve for the friction and multi-DOF models, a mesh curve for the linear one).
    pub fn with_model(mut self, model: ModelKind) -> Result<Self> {
        if let Some(missing) = model
            .table_channels()
            .iter()
            .find(|c| !self.provides.contains(c))
        {
            return Err(Error::invalid(
                "model",
                model,
                format!(
                    "a model with the channels of {} (the {model} model reads {missing})",
                    self.model
                ),
            ));
        }
        self.model = model;
        Ok(self)
    }

    /// The model's phase table at `S` steps per period: the model's channels, by name, of
    /// those the curve provides.
    pub fn table(&self, steps_per_period: u32) -> Result<PhaseTable> {
        let want = self.model.table_channels();
        let pick: Vec<usize> = want
            .iter()
            .map(|c| self.provides.iter().position(|p| p == c))
            .collect::<Option<_>>()
            .ok_or_else(|| {
                Error::Inconsistent(format!(
                    "stiffness curve: the {} model's channels {want:?} are not all in {:?}",
                    self.model, self.provides
                ))
            })?;
        let all = &*self.channels;
        if pick.iter().enumerate().all(|(i, &p)| i == p) && pick.len() == self.provides.len() {
            return PhaseTable::from_fn(steps_per_period, want, all);
        }
        PhaseTable::from_fn(steps_per_period, want, |y| {
            let v = all(y);
            pick.iter().map(|&p| v[p]).collect()
        })
    }

    /// A truncated Fourier series (the study's representation and the `--stiffness` file format).
    pub fn from_fourier(label: impl Into<String>, series: FourierSeries) -> Self {
        Self::from_fn(label, move |y| series.eval(y))
    }

    /// The drive-side mesh stiffness `kbar` at mesh phase `y` (for the pair-wise model the sum
    /// over the slots in contact).
    pub fn eval(&self, y: f64) -> f64 {
        (self.kbar)(y)
    }

    /// Tabulate at the `2S` RK4 nodes.
    pub fn nodes(&self, steps_per_period: u32) -> Result<StiffnessNodes> {
        StiffnessNodes::from_fn(steps_per_period, |y| self.eval(y))
    }
}

pub use crate::dynamics::model::pairwise::PER_PAIR_CHANNELS;

/// The study pair's normalised stiffness after `cycles` wear cycles (0: unworn) from the gear
/// physics ([`crate::stiffness::unworn`], [`crate::wear::worn`]; worn curves are normalised
/// by the unworn `K_m`), as the truncated Fourier series of `harmonics` terms or the exact
/// curve. Returns the curve and the physics' normalised stiffness (for its reduction).
pub fn study_stiffness(
    config: &Config,
    cycles: f64,
    representation: StiffnessRepresentation,
    harmonics: usize,
) -> Result<(StiffnessCurve, NormalisedStiffness)> {
    crate::error::check_range("--wear-cycles", cycles, 0.0, 1e12)?;
    let ns = if cycles > 0.0 {
        crate::wear::worn(config, cycles)?
    } else {
        crate::stiffness::unworn(config)?
    };
    Ok((curve_of(&ns, cycles, representation, harmonics)?, ns))
}

/// The stiffness curve `model` integrates for `config` after `cycles` wear cycles, from what
/// the model takes ([`crate::dynamics::model::Model::INPUTS`]): one mesh stiffness (the
/// [`study_stiffness`] curve in the configured representation) or the per-pair tables
/// ([`pairwise_stiffness`]), fed to `model`. The one place the commands turn a model and a
/// wear state into tables.
pub fn model_stiffness(config: &Config, model: ModelKind, cycles: f64) -> Result<StiffnessCurve> {
    use crate::dynamics::model::StiffnessInput;
    let d = &config.dynamics;
    let curve = match model.inputs().stiffness {
        StiffnessInput::Mesh => study_stiffness(config, cycles, d.stiffness, d.harmonics)?.0,
        StiffnessInput::PerPair => pairwise_stiffness(config, cycles)?.0,
    };
    curve.with_model(model)
}

/// The pair-wise model's curve of the configured pair after `cycles` wear cycles (0: unworn):
/// the per-pair stiffness and deviations (wear, the configured modifications and measured
/// profiles) of [`PairPhase::build`] at the configured samples per period, and the mean
/// stiffness reduction of that wear state (percent).
pub fn pairwise_stiffness(config: &Config, cycles: f64) -> Result<(StiffnessCurve, f64)> {
    crate::error::check_range("--wear-cycles", cycles, 0.0, 1e12)?;
    let m = config.stiffness.samples_per_period;
    let (phase, reduction, wear) = if cycles > 0.0 {
        let sev = crate::wear::severity(config.wear.wear_coefficient_m2_per_n, cycles);
        let run = crate::wear::depth::run_to_severity(config, sev)?;
        let w = crate::wear::tooth_wear(run.pair(), run.state());
        let phase = PairPhase::build(config, Some([&w[0], &w[1]]), m)?;
        let max_um = 1e6 * w[0].max_depth_m().max(w[1].max_depth_m());
        (
            phase,
            run.reduction_percent(),
            format!("{cycles:.3e} cycles (max wear depth {max_um:.2} µm)"),
        )
    } else {
        (
            PairPhase::build(config, None, m)?,
            0.0,
            "unworn".to_string(),
        )
    };
    let label = format!(
        "study pair, {wear}, pair-wise contact model (l = {:.2} µm)",
        1e6 * phase.reference_length_m()
    );
    let relief = UnitTipRelief::build(config)?;
    Ok((StiffnessCurve::pairwise(label, phase, relief)?, reduction))
}

/// The curve the integrators see for a physics stiffness `ns` (labelled with `cycles`).
pub fn curve_of(
    ns: &NormalisedStiffness,
    cycles: f64,
    representation: StiffnessRepresentation,
    harmonics: usize,
) -> Result<StiffnessCurve> {
    let wear = if cycles > 0.0 {
        format!(
            "{cycles:.3e} cycles, stiffness reduction {:.3} %",
            ns.reduction_percent
        )
    } else {
        "unworn".to_string()
    };
    Ok(match representation {
        StiffnessRepresentation::Fourier => {
            if harmonics == 0 || harmonics > 1000 {
                return Err(Error::invalid(
                    "harmonics",
                    harmonics,
                    "integer in [1, 1000]",
                ));
            }
            let f = ns.fourier(harmonics);
            StiffnessCurve::from_fourier(
                format!(
                    "study pair, {wear}, Fourier series with {} harmonics",
                    f.harmonics
                ),
                f,
            )
        }
        StiffnessRepresentation::Exact => {
            let ns = ns.clone();
            StiffnessCurve::from_fn(
                format!("study pair, {wear}, exact potential-energy curve"),
                move |y| ns.eval_exact(y),
            )
        }
    })
}

/// A user's normalised stiffness: a Fourier JSON file (`{harmonics, a0, cos, sin, ...}`, the
/// format `gearwear stiffness --json` writes under `fourier`), read by
/// [`FourierSeries::read`], which checks its shape and values.
pub fn file_stiffness(path: &Path) -> Result<StiffnessCurve> {
    let f = FourierSeries::read(path)?;
    Ok(StiffnessCurve::from_fourier(
        format!(
            "Fourier file {} ({} harmonics)",
            path.display(),
            f.harmonics
        ),
        f,
    ))
}
