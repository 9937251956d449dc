//! `[dynamics]`: the study's nondimensional parameters, the integration settings and the
//! model, as data. The registry of the models (`models!`) lives here because the configuration
//! names the models it accepts; the dynamics layer expands the same list into the model modules
//! and the one dispatch point (`crate::dynamics::model`). How the section becomes trajectory
//! parameters and integration settings is `crate::dynamics::config`.

use serde::{Deserialize, Serialize};

/// The registry: every model, one line each (`Variant: module::Type`, the module under
/// `src/dynamics/model/`), in documentation order. It is the one place the program names its
/// models: [`ModelKind`] and its list `ModelKind::ALL` here, and the module declarations and
/// the single dispatch point `with_model!` in `crate::dynamics::model`, are generated from it.
/// Adding a model adds its file under `src/dynamics/model/`, its WGSL part under
/// `shaders/models/` and one line below (docs/architecture.md, "Adding a model").
macro_rules! models {
    ($($cb:ident)::+ ! $args:tt) => {
        $($cb)::+ ! { $args
            Study: study::StudyModel,
            Pairwise: pairwise::PairwiseModel,
            Friction: friction::FrictionModel,
            Mdof: mdof::MdofModel,
            Planar: planar::PlanarModel,
            Linear: linear::LinearModel,
        }
    };
}
pub(crate) use models;

/// Generates [`ModelKind`] from the registry.
macro_rules! declare_model_kind {
    (() $($v:ident : $m:ident :: $t:ident),* $(,)?) => {
        /// Which model a problem integrates: the run-time selector of a model type
        /// (`crate::dynamics::Model`), one variant per registered model (its `NAME` in files
        /// and on the command line).
        #[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, Serialize, Deserialize)]
        #[serde(rename_all = "lowercase")]
        pub enum ModelKind {
            $(
                #[doc = concat!("`", stringify!($t), "` (module `dynamics::model::", stringify!($m), "`).")]
                $v,
            )*
        }

        impl ModelKind {
            /// Every model, in documentation order (the registry's).
            pub const ALL: &'static [ModelKind] = &[$(ModelKind::$v),*];
        }
    };
}
models!(declare_model_kind!());

impl Default for ModelKind {
    /// The study's model.
    fn default() -> Self {
        ModelKind::Study
    }
}

/// The friction coefficient `[dynamics] friction_coefficient` defaults to: 0.05, a typical
/// mixed-EHL value for a spur pair (issue 23).
pub const DEFAULT_FRICTION_COEFFICIENT: f64 = 0.05;

/// Smallest and largest allowed steps per mesh period.
pub const STEPS_PER_PERIOD_RANGE: (u32, u32) = (8, 65536);

/// How the integrators see the mesh stiffness.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize, Default)]
#[serde(rename_all = "lowercase")]
pub enum StiffnessRepresentation {
    /// The truncated Fourier series with `harmonics` terms (the study's choice).
    #[default]
    Fourier,
    /// The exact potential-energy curve, tabulated at the RK4 nodes.
    Exact,
}

/// `[dynamics]`: nondimensional model parameters (physics.md §5) and integration settings.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct DynamicsConfig {
    /// Mean load `F_m` (study: 0.04 light, 0.08 heavy).
    pub load: f64,
    /// Damping ratio `xi` (study: 0.05).
    pub damping: f64,
    /// Excitation amplitude factor `f_h` (study: 0.1).
    pub fh: f64,
    /// Mesh frequency ratio `w_h = omega_h / omega_n` (study: 1).
    pub omega: f64,
    /// Half backlash `b`, in units of the reference length (study: 0.5).
    pub backlash: f64,
    /// Excitation phase `psi`, rad (study: not given; 0).
    pub psi_rad: f64,
    /// Initial displacement `x(0)`.
    pub x0: f64,
    /// Initial velocity `x'(0)`.
    pub v0: f64,
    /// Fixed RK4 steps per mesh period `S`.
    pub steps_per_period: u32,
    /// Mesh periods integrated, transient included.
    pub periods: u32,
    /// Mesh periods discarded as transient.
    pub transient: u32,
    /// Stiffness the integrators use: `fourier` (truncated series) or `exact` (tabulated curve).
    pub stiffness: StiffnessRepresentation,
    /// Harmonics of the Fourier series when `stiffness = "fourier"`.
    pub harmonics: usize,
    /// The dynamic model: `study` (one mesh stiffness on the backlash dead zone, the study's
    /// model) or `pairwise` (each tooth pair with its own stiffness and profile deviation:
    /// wear and relief as geometry; see `docs/physics.md`).
    pub model: ModelKind,
    /// The friction coefficient `mu` of the sliding friction of every tooth pair, for the
    /// `friction` model (`[0, 1]`; default 0.05, a typical mixed-EHL value; the other models
    /// ignore it). Written out only when not the default, so the configurations of the runs
    /// before it read and hash as they did.
    #[serde(skip_serializing_if = "is_default_friction")]
    pub friction_coefficient: f64,
}

fn is_default_friction(mu: &f64) -> bool {
    *mu == DEFAULT_FRICTION_COEFFICIENT
}

impl Default for DynamicsConfig {
    /// The study's light-load case, unworn (`F_m = 0.04`, `xi = 0.05`, `f_h = 0.1`, `w_h = 1`,
    /// `b = 0.5`, at rest), integrated with the `simulate` defaults (`S = 128`, 1000 periods of
    /// which 500 transient): the same numbers as `TrajectoryParams::study_light_load` and
    /// `IntegrationSettings::default`, which a test holds equal.
    fn default() -> Self {
        DynamicsConfig {
            load: 0.04,
            damping: 0.05,
            fh: 0.1,
            omega: 1.0,
            backlash: 0.5,
            psi_rad: 0.0,
            x0: 0.0,
            v0: 0.0,
            steps_per_period: 128,
            periods: 1000,
            transient: 500,
            stiffness: StiffnessRepresentation::Fourier,
            harmonics: 10,
            model: ModelKind::Study,
            friction_coefficient: DEFAULT_FRICTION_COEFFICIENT,
        }
    }
}
