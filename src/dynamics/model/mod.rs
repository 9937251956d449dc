//! Dynamic models: what the one RK4 stepper ([`crate::dynamics::rk4::rk4_step`]) integrates.
//!
//! A model is one definition, written once over the [`Arith`] arithmetic so that the same code
//! runs on scalars (the reference), on packs of SIMD lanes (the blocked CPU path) and, mirrored
//! operation for operation, in its WGSL part (`shaders/models/*.wgsl`):
//!
//! * its state dimension `N` (the [`Model::State`] array `[T; N]`, the headline coordinate pair
//!   first: the mesh deflection `x` and its rate `v`);
//! * its per-trajectory step constants ([`Model::Consts`], derived once in f64 from the
//!   [`TrajectoryParams`] and rounded once to the working precision);
//! * the phase channels it reads at each RK4 node ([`Model::TABLE_CHANNELS`]: per phase table,
//!   e.g. `kbar` or the per-pair stiffness and deviation; the forcing cosine is always the
//!   last channel of a node, [`Model::Phase`]);
//! * its right-hand side [`Model::rhs`] and tangent (Jacobian-vector product) [`Model::tangent`].
//!
//! * what it takes from the configuration ([`Model::INPUTS`]: one mesh stiffness or per-pair
//!   tables, lumped bearing parameters or not) and how its parameters are built from it
//!   ([`Model::setup`]).
//!
//! Everything else (the stepper, the per-period recording driver, Floquet, the CPU and GPU
//! backends, the analysis, the commands) takes a model as a type parameter or asks
//! [`ModelKind`]'s methods, which reach the model through the one dispatch point
//! `with_model!`. Adding a model adds one file here, one WGSL part and one registry line
//! (`models!` in [`crate::config::dynamics`]); `tests/suite/model_interface.rs` checks that the toy [`LinearModel`] added this way
//! runs on the CPU and the GPU.

/// Generates the module declarations from the registry ([`crate::config::dynamics`]'s
/// `models!`, which also declares [`ModelKind`]).
macro_rules! declare_model_modules {
    (() $($v:ident : $m:ident :: $t:ident),* $(,)?) => {
        $(pub mod $m; pub use $m::$t;)*
    };
}
pub(crate) use crate::config::dynamics::models;
models!(declare_model_modules!());
pub use crate::config::dynamics::ModelKind;

/// The dispatch arms of `with_model!`, generated from the registry.
macro_rules! with_model_arms {
    (($kind:expr, $M:ident, $body:expr) $($v:ident : $m:ident :: $t:ident),* $(,)?) => {
        match $kind {
            $(crate::dynamics::model::ModelKind::$v => {
                #[allow(dead_code)]
                type $M = crate::dynamics::model::$t;
                $body
            })*
        }
    };
}
pub(crate) use with_model_arms;

/// The single dispatch point from a run-time [`ModelKind`] to the static [`Model`] type:
/// `with_model!(kind, M => expr)` evaluates `expr` with the type alias `M` naming the model.
/// Every generic function over models is reached through it; nothing else matches on the
/// models.
macro_rules! with_model {
    ($kind:expr, $M:ident => $body:expr) => {
        crate::dynamics::model::models!(crate::dynamics::model::with_model_arms!($kind, $M, $body))
    };
}
pub(crate) use with_model;

use super::arith::Arith;
use super::params::TrajectoryParams;
use crate::config::Config;
use crate::error::{Error, Result};
use std::ops::{Index, IndexMut};

/// A fixed-length vector of `T` (`[T; N]`): the state, the constants and the node values of a
/// model. The length is a constant of the implementation, so loops over it unroll.
pub trait SVec<T>: Copy + Index<usize, Output = T> + IndexMut<usize> {
    /// Number of components.
    const LEN: usize;
    /// Every component `v`.
    fn splat(v: T) -> Self;
}

impl<T: Copy, const N: usize> SVec<T> for [T; N] {
    const LEN: usize = N;
    #[inline(always)]
    fn splat(v: T) -> Self {
        [v; N]
    }
}

/// Which stiffness tables a model integrates (what it accepts from the configuration).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StiffnessInput {
    /// One mesh stiffness `kbar(tau)`: the gear pair's curve (Fourier series or exact), or a
    /// user's Fourier file (`--stiffness FILE`).
    Mesh,
    /// Each tooth pair's stiffness and profile deviation from the gear geometry (the pair-wise
    /// tables of `crate::dynamics::curve::pairwise_stiffness`); a Fourier file cannot give them.
    PerPair,
}

/// What a model takes from the configuration besides the `[dynamics]` section.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct ModelInputs {
    /// The stiffness tables it integrates.
    pub stiffness: StiffnessInput,
    /// Whether it reads the lumped bearing and shaft parameters of the `[mdof]` section (the
    /// others see rigid bearings and no shafts).
    pub lumped: bool,
    /// Whether the gear bodies also move across the line of action on the bearings (the
    /// planar model: its linearisation, `gearwear modes`, has the `x_1`, `x_2` modes).
    pub cross: bool,
}

impl ModelInputs {
    /// One mesh stiffness, no lumped parameters (the study's model).
    pub const MESH: ModelInputs = ModelInputs {
        stiffness: StiffnessInput::Mesh,
        lumped: false,
        cross: false,
    };
}

/// The model-specific part of a trajectory built from the configuration ([`Model::setup`]).
#[derive(Debug, Clone, PartialEq)]
pub struct ModelSetup {
    /// `TrajectoryParams::model_params` of every trajectory (zeros for models without any).
    pub model_params: [f64; super::params::MODEL_PARAMS],
    /// A short description of the configured parameters for run headers (empty when none).
    pub label: String,
}

impl ModelSetup {
    /// No model parameters.
    pub fn none() -> Self {
        ModelSetup {
            model_params: [0.0; super::params::MODEL_PARAMS],
            label: String::new(),
        }
    }
}

/// A computation generic over the model type, run for a run-time [`ModelKind`] by
/// [`ModelKind::visit`]: the public form of the dispatch point `with_model!` (for code
/// outside the crate: tests, benches, the front ends).
pub trait ModelVisitor {
    /// What the computation returns.
    type Output;
    /// The computation for model `M`.
    fn visit<M: Model>(self) -> Self::Output;
}

impl ModelKind {
    /// Run `v` with this model's type.
    pub fn visit<V: ModelVisitor>(self, v: V) -> V::Output {
        with_model!(self, M => v.visit::<M>())
    }

    /// Whether this is the default (the study's model); for `skip_serializing_if`.
    pub fn is_default(&self) -> bool {
        *self == ModelKind::default()
    }

    /// The name used on the command line, in files and in the run id.
    pub fn name(self) -> &'static str {
        with_model!(self, M => M::NAME)
    }

    /// The models' names, comma-separated with a final "or" (for help texts and errors).
    pub fn names_list() -> String {
        let names: Vec<&str> = Self::ALL.iter().map(|m| m.name()).collect();
        match names.split_last() {
            Some((last, rest)) if !rest.is_empty() => format!("{} or {last}", rest.join(", ")),
            _ => names.join(""),
        }
    }

    /// State dimension `N`.
    pub fn dim(self) -> usize {
        with_model!(self, M => <M as Model>::State::<f64>::LEN)
    }

    /// The model's initial state of a trajectory (`x0`, `v0` and the model's rest state), as
    /// a vector of [`Self::dim`] values.
    pub fn initial_state(self, p: &TrajectoryParams) -> Vec<f64> {
        fn of<M: Model>(p: &TrajectoryParams) -> Vec<f64> {
            let y = M::initial_state(p);
            (0..M::State::<f64>::LEN).map(|k| y[k]).collect()
        }
        with_model!(self, M => of::<M>(p))
    }

    /// [`Model::SUMMARY`] of this model.
    pub fn summary(self) -> &'static str {
        with_model!(self, M => M::SUMMARY)
    }

    /// Names of the state components, in state order (`x`, `v` first for every model).
    pub fn state_names(self) -> &'static [&'static str] {
        with_model!(self, M => M::STATE_NAMES)
    }

    /// [`Model::fastest_rate`] of this model.
    pub fn fastest_rate(self, p: &TrajectoryParams, kbar_max: f64) -> f64 {
        with_model!(self, M => M::fastest_rate(p, kbar_max))
    }

    /// Names of the per-table phase channels (without the forcing channel).
    pub fn table_channels(self) -> &'static [&'static str] {
        with_model!(self, M => M::TABLE_CHANNELS)
    }

    /// [`Model::INPUTS`] of this model.
    pub fn inputs(self) -> ModelInputs {
        with_model!(self, M => M::INPUTS)
    }

    /// Whether the model integrates per-pair tables (not one mesh stiffness).
    pub fn per_pair(self) -> bool {
        self.inputs().stiffness == StiffnessInput::PerPair
    }

    /// [`Model::setup`] of this model.
    pub fn setup(self, config: &Config) -> Result<ModelSetup> {
        with_model!(self, M => M::setup(config))
    }

    /// [`Model::SWEEPABLE`] of this model.
    pub fn sweepable(self) -> &'static [&'static str] {
        with_model!(self, M => M::SWEEPABLE)
    }

    /// [`Model::STIFF_MODE_HINT`] of this model.
    pub fn stiff_mode_hint(self) -> &'static str {
        with_model!(self, M => M::STIFF_MODE_HINT)
    }

    /// The one refusal of a user's Fourier file (`stiffness_field`) by a model that integrates
    /// per-pair tables; `Ok` for the models that take one mesh stiffness. `model_field` names
    /// the option that selects the model (`--model`, `model`).
    pub fn accept_fourier_file(self, stiffness_field: &str, model_field: &str) -> Result<()> {
        if !self.per_pair() {
            return Ok(());
        }
        let mesh: Vec<&str> = Self::ALL
            .iter()
            .filter(|m| !m.per_pair())
            .map(|m| m.name())
            .collect();
        Err(Error::invalid(
            stiffness_field,
            "a Fourier series",
            format!(
                "none with the {self} model: one mesh stiffness cannot give each pair's \
                 stiffness and deviation from the gear geometry; use {model_field} {}",
                mesh.join(" or ")
            ),
        ))
    }
}

impl std::str::FromStr for ModelKind {
    type Err = Error;
    fn from_str(s: &str) -> Result<Self> {
        ModelKind::ALL
            .iter()
            .copied()
            .find(|m| m.name() == s)
            .ok_or_else(|| Error::invalid("model", s, Self::names_list()))
    }
}

impl std::fmt::Display for ModelKind {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

/// One dynamic model (see the module docs). Implementations are zero-sized marker types.
pub trait Model: Copy + Send + Sync + 'static {
    /// The run-time selector of this model.
    const KIND: ModelKind;
    /// Short name (`study`, `pairwise`).
    const NAME: &'static str;
    /// One line on what the model is (the `--model` help lists it beside [`Model::NAME`]).
    const SUMMARY: &'static str;
    /// Names of the channels each phase table carries for this model, in node order. The
    /// forcing cosine follows them as the last channel of every node ([`Model::Phase`]).
    const TABLE_CHANNELS: &'static [&'static str];
    /// Names of the step constants, in [`Model::Consts`] order (the GPU record's field names).
    const CONST_NAMES: &'static [&'static str];
    /// Names of the state components, in [`Model::State`] order (the WGSL state's fields).
    const STATE_NAMES: &'static [&'static str];
    /// The model's WGSL part (`shaders/models/*.wgsl`): its `rhs` and `tangent`, mirroring
    /// [`Model::rhs`] and [`Model::tangent`] operation for operation.
    const WGSL: &'static str;
    /// What the model takes from the configuration (one mesh stiffness or per-pair tables;
    /// lumped parameters or not). Default: one mesh stiffness, nothing else.
    const INPUTS: ModelInputs = ModelInputs::MESH;
    /// Advice appended to the step-count refusal of [`fastest_rate_check`] when a mode is too
    /// fast for the step (e.g. which configured stiffness to soften); empty by default.
    const STIFF_MODE_HINT: &'static str = "";
    /// The model parameters a trajectory may carry its own value of (`--sweep`/`--sample`
    /// names, e.g. the pair-wise model's `tip_relief_um`); the `i`-th name is
    /// `TrajectoryParams::model_params[i]` (where an ensemble puts a varied value); none by
    /// default.
    const SWEEPABLE: &'static [&'static str] = &[];

    /// A cheaper compilation of the same model for problems where [`Model::lean_applies`]
    /// holds (the same bits, fewer operations; `Self` for models without one).
    type Lean: Model;

    /// State vector `[T; N]`; components 0 and 1 are the headline pair `(x, x')`.
    type State<T: Copy>: SVec<T>;
    /// Per-trajectory step constants `[T; K]`.
    type Consts<T: Copy>: SVec<T>;
    /// Channel values at one RK4 node: `TABLE_CHANNELS` then the forcing cosine, `[T; C + 1]`.
    type Phase<T: Copy>: SVec<T>;
    /// What the right-hand side computed at a stage that the tangent reuses (for instance the
    /// dead-zone values whose sign selects the active stiffnesses).
    type Aux<T: Copy>: Copy;

    /// Whether every trajectory of a problem can use [`Model::Lean`] (default: never).
    fn lean_applies(_trajectories: &[TrajectoryParams]) -> bool {
        false
    }

    /// The model's parameters (`TrajectoryParams::model_params`) built from the configuration,
    /// checked, with a label for run headers. Default: none.
    fn setup(_config: &Config) -> Result<ModelSetup> {
        Ok(ModelSetup::none())
    }

    /// The step constants of trajectory `p`, in f64 (rounded once to the working precision by
    /// the caller, component by component).
    fn consts(p: &TrajectoryParams) -> Self::Consts<f64>;

    /// The initial state of trajectory `p`, in f64.
    fn initial_state(p: &TrajectoryParams) -> Self::State<f64>;

    /// The initial tangent (Lyapunov start vector): the unit vector along `x`.
    fn initial_tangent() -> Self::State<f64> {
        let mut d = Self::State::<f64>::splat(0.0);
        d[0] = 1.0;
        d
    }

    /// Right-hand side `y' = f(y, phase)` at one stage, and the stage's [`Model::Aux`].
    fn rhs<R: Arith>(
        c: &Self::Consts<R>,
        ph: &Self::Phase<R>,
        y: &Self::State<R>,
    ) -> (Self::State<R>, Self::Aux<R>);

    /// The nondimensional mesh forces at state `y` and one node's channels: `[drive, back]`,
    /// the drive-side force (`>= 0`, the loaded flanks) and the back-side force (`<= 0`, the
    /// back flanks in contact across the backlash), in units of `K_m l` (so the static force is
    /// `F_m`). Used by the recording (the per-trajectory statistics the integrators accumulate
    /// at the series samples: dynamic factor, contact loss) and by the analysis, never by the
    /// right-hand side. Written over [`Arith`] so the CPU driver evaluates it in the working
    /// precision; the model's WGSL part has the same arithmetic as `contact(c, ph, y)`.
    fn contact_forces<R: Arith>(
        c: &Self::Consts<R>,
        ph: &Self::Phase<R>,
        y: &Self::State<R>,
    ) -> [R; 2];

    /// The largest modulus of the eigenvalues of the model linearised with every contact and
    /// bearing engaged, nondimensional (units of `omega_n`), with `kbar_max` the largest total
    /// mesh stiffness of the trajectory's phase table: what the fixed RK4 step
    /// `h = 2 pi / (w_h S)` must resolve ([`fastest_rate_check`]). Default: the one mesh
    /// oscillator `x'' + 2 xi x' + kbar x`, whose eigenvalues have modulus `sqrt(kbar)` when
    /// underdamped and `xi + sqrt(xi^2 - kbar)` when overdamped.
    fn fastest_rate(p: &TrajectoryParams, kbar_max: f64) -> f64 {
        let (k, xi) = (kbar_max.max(0.0), p.damping.abs());
        if xi * xi > k {
            xi + (xi * xi - k).sqrt()
        } else {
            k.sqrt()
        }
    }

    /// Tangent `d' = J(y) d` at the stage whose right-hand side gave `aux`.
    fn tangent<R: Arith>(
        c: &Self::Consts<R>,
        ph: &Self::Phase<R>,
        aux: &Self::Aux<R>,
        d: &Self::State<R>,
    ) -> Self::State<R>;
}

/// Step constants of trajectory `p` rounded once from f64 to `R` (component by component).
#[inline(always)]
pub fn consts_in<M: Model, R: crate::dynamics::arith::Real>(p: &TrajectoryParams) -> M::Consts<R> {
    let c = M::consts(p);
    let mut out = M::Consts::<R>::splat(R::ZERO);
    for i in 0..M::Consts::<R>::LEN {
        out[i] = R::from_f64(c[i]);
    }
    out
}

/// A state of model `M` rounded once from f64 to `R`.
#[inline(always)]
pub fn state_in<M: Model, R: crate::dynamics::arith::Real>(y: &M::State<f64>) -> M::State<R> {
    let mut out = M::State::<R>::splat(R::ZERO);
    for i in 0..M::State::<R>::LEN {
        out[i] = R::from_f64(y[i]);
    }
    out
}

/// The RK4 step's stability bound used by [`fastest_rate_check`]: `|lambda| h <= 2.7`. The
/// classical RK4 stability region reaches 2.785 on the negative real axis and 2.828 on the
/// imaginary axis (Hairer & Wanner, *Solving ODEs II*, §IV.2, Fig. 2.1), and holds the left
/// half-disc of radius 2.7 with a margin.
pub const RK4_STABLE_LAMBDA_H: f64 = 2.7;

/// `|lambda| h` at which the RK4 step resolves a mode to about 0.1 % phase error per step
/// (`(lambda h)^4 / 120`, the leading term of RK4's phase error): the step count the refusal
/// of [`fastest_rate_check`] recommends.
pub const RK4_ACCURATE_LAMBDA_H: f64 = 0.5;

/// Refuse a problem whose fixed RK4 step `h = 2 pi / (w_h S)` cannot integrate a trajectory's
/// fastest mode ([`Model::fastest_rate`] with `kbar_max` its table's largest mesh stiffness)
/// stably: such a run comes back "diverged" (or, just inside the bound, numerically damped),
/// never as physics. The error names `steps_per_period`, the trajectory, the mode's rate
/// relative to the mesh frequency and the step counts that resolve it.
pub fn fastest_rate_check(
    model: ModelKind,
    steps_per_period: u32,
    kbar_max: &[f64],
    trajectories: &[TrajectoryParams],
) -> Result<()> {
    use std::collections::HashMap;
    // Trajectories of one ensemble mostly share their model parameters (a sweep of the
    // frequency or the load): one eigenvalue problem per distinct (model_params, damping,
    // table), the smallest mesh frequency (the longest step) of each checked.
    let mut worst: HashMap<([u64; super::params::MODEL_PARAMS], u64, u32), (usize, f64)> =
        HashMap::new();
    for (i, p) in trajectories.iter().enumerate() {
        let key = (
            p.model_params.map(f64::to_bits),
            p.damping.to_bits(),
            p.stiffness_index,
        );
        let e = worst.entry(key).or_insert((i, p.omega));
        if p.omega < e.1 {
            *e = (i, p.omega);
        }
    }
    let mut failures: Vec<(usize, f64, f64)> = Vec::new();
    for (i, omega) in worst.into_values() {
        let p = &trajectories[i];
        let k = kbar_max
            .get(p.stiffness_index as usize)
            .copied()
            .unwrap_or(1.0);
        let rate = model.fastest_rate(p, k);
        let h = std::f64::consts::TAU / (omega * steps_per_period as f64);
        let lh = rate * h;
        if lh.is_nan() || lh > RK4_STABLE_LAMBDA_H {
            failures.push((i, rate, omega));
        }
    }
    use crate::io::text::sig;
    let Some(&(i, rate, omega)) = failures.iter().min_by_key(|f| f.0) else {
        return Ok(());
    };
    let need = |lh: f64| (rate * std::f64::consts::TAU / (omega * lh)).ceil();
    let (stable, accurate) = (need(RK4_STABLE_LAMBDA_H), need(RK4_ACCURATE_LAMBDA_H));
    let (_, hi) = super::nodes::STEPS_PER_PERIOD_RANGE;
    let remedy = if stable <= hi as f64 {
        format!(
            "at least {} for it to be stable, {} to resolve it (|lambda| h <= \
             {RK4_ACCURATE_LAMBDA_H})",
            stable as u64,
            (accurate.min(hi as f64)) as u64
        )
    } else {
        format!("more than the largest allowed ({hi}): no step count resolves it")
    };
    Err(Error::invalid(
        "steps_per_period",
        steps_per_period,
        format!(
            "{remedy}; trajectory {i} of the {} model has a mode at {} omega_n, {} times its mesh \
             frequency w_h {}, and RK4 is stable only for |lambda| h <= {RK4_STABLE_LAMBDA_H} \
             with h = 2 pi / (w_h S){}",
            model.name(),
            sig(rate, 4),
            sig(rate / omega, 4),
            sig(omega, 4),
            model.stiff_mode_hint()
        ),
    ))
}
