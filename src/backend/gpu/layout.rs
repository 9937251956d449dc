//! The GPU buffer layouts, from one source: the Rust model's field lists
//! ([`Model::STATE_NAMES`], [`Model::CONST_NAMES`], [`Model::TABLE_CHANNELS`]) and the driver's
//! record lists below. From them this module generates both the WGSL declarations (structs, the
//! component-wise state helpers, the node loads) and the host packers, so the two cannot drift.
//!
//! With `L` trajectories per invocation every per-trajectory record is lane-interleaved: field
//! `r` of slot `g L + l` sits at scalar index `(g R + r) L + l`, `R` the record length; in the
//! shader a field is one `V` (a `vecL<T>`, or `T` for `L = 1`).

use crate::dynamics::model::{consts_in, Model};
use crate::dynamics::rk4::StepSizes;
use crate::dynamics::{forcing_nodes, EnsembleProblem, TrajectoryParams};
use std::fmt::Write as _;

/// A shader scalar: `f32` or `f64`.
pub trait Scalar: bytemuck::Pod {
    /// Bytes per value.
    const SIZE: usize;
    /// Round an f64 to this type (round to nearest).
    fn from_f64(v: f64) -> Self;
    /// Widen to f64 (exact).
    fn to_f64(self) -> f64;
}

impl Scalar for f32 {
    const SIZE: usize = 4;
    fn from_f64(v: f64) -> Self {
        v as f32
    }
    fn to_f64(self) -> f64 {
        self as f64
    }
}

impl Scalar for f64 {
    const SIZE: usize = 8;
    fn from_f64(v: f64) -> Self {
        v
    }
    fn to_f64(self) -> f64 {
        self
    }
}

/// The step sizes leading every `Trajectory` record (the model's constants and initial state
/// follow).
pub const STEP_FIELDS: [&str; 3] = ["h", "half_h", "sixth_h"];

/// The `u32` fields of the `Dispatch` uniform, in order (its `T` fields follow).
pub const DISPATCH_U32: [&str; 12] = [
    "period_begin",   // first global period of this dispatch
    "period_end",     // one past the last
    "transient",      // periods before Lyapunov sums start
    "poincare_first", // periods - poincare_points
    "poincare_points",
    "series_first",  // periods - series_periods
    "series_ssp",    // samples per period (0: no series)
    "series_stride", // S / ssp steps between samples (S when no series)
    "steps",         // S
    "groups",        // invocations with work (ceil(trajectories / LANES))
    "series_len",    // ssp * series_periods when the series is kept, else 0
    "init",          // 1 on the first dispatch of a batch: start from the initial state
];

/// The fields of the `Stats` record inside `DevState`: the raw per-trajectory statistics, in
/// the order of [`crate::backend::stat`].
pub const STAT_NAMES: [&str; crate::backend::STATS] = [
    "x_ref",
    "x_min",
    "x_max",
    "sum",
    "sum_sq",
    "force_max",
    "loss",
    "back",
];

/// The `T` fields of the `Dispatch` uniform, in order.
pub const DISPATCH_T: [&str; 4] = [
    "bound",          // divergence bound on every state component
    "tangent_tiny",   // a tangent with every |d_i| below this is rescaled ...
    "tangent_big",    // ... by this power of two (rk4::tangent_scale_limits) ...
    "tangent_ln_big", // ... and ln of it leaves the period's ln n once per rescaling
];

/// Bytes of the `Dispatch` uniform for scalars of `t_size` bytes (rounded up to 16, the
/// uniform struct alignment).
pub fn dispatch_bytes(t_size: usize) -> usize {
    (4 * DISPATCH_U32.len() + t_size * DISPATCH_T.len()).next_multiple_of(16)
}

/// The layout of one model's shader and buffers.
#[derive(Debug, Clone, PartialEq)]
pub struct Layout {
    /// State components (`S`).
    pub state: &'static [&'static str],
    /// Step constants (`Consts`).
    pub consts: &'static [&'static str],
    /// Phase channels of a node (`Phase`): the table channels, then `cos`.
    pub phase: Vec<&'static str>,
    /// The model's initial tangent.
    pub initial_tangent: Vec<f64>,
}

impl Layout {
    /// The layout of model `M`.
    pub fn of<M: Model>() -> Self {
        let mut phase = M::TABLE_CHANNELS.to_vec();
        phase.push("cos");
        let d0 = M::initial_tangent();
        Layout {
            state: M::STATE_NAMES,
            consts: M::CONST_NAMES,
            phase,
            initial_tangent: (0..M::STATE_NAMES.len()).map(|k| d0[k]).collect(),
        }
    }

    /// State dimension.
    pub fn dim(&self) -> usize {
        self.state.len()
    }

    /// Scalars in one `Trajectory` record: step sizes, constants, initial state.
    pub fn trajectory_fields(&self) -> usize {
        STEP_FIELDS.len() + self.consts.len() + self.state.len()
    }

    /// Scalars in one `DevState` record: state, tangent, log sum, status, the raw statistics
    /// ([`STAT_NAMES`]).
    pub fn state_fields(&self) -> usize {
        2 * self.state.len() + 2 + STAT_NAMES.len()
    }

    /// `vec4` records per RK4 step in the `nodes` buffer: the channels at nodes `2m + 1` and
    /// `2m + 2`, padded to a multiple of 4 scalars.
    pub fn step_vec4(&self) -> usize {
        (2 * self.phase.len()).div_ceil(4)
    }

    /// The WGSL declarations of this layout for `lanes` trajectories per invocation.
    pub fn wgsl(&self, lanes: u32) -> String {
        let mut w = String::new();
        let _ = writeln!(w, "const DIM: u32 = {}u;", self.dim());
        let _ = writeln!(w, "const STEP_VEC4: u32 = {}u;", self.step_vec4());
        let fields = |names: &[&str]| {
            names
                .iter()
                .map(|n| format!("    {n}: V,\n"))
                .collect::<String>()
        };
        let _ = writeln!(w, "struct S {{\n{}}}", fields(self.state));
        let _ = writeln!(w, "struct Consts {{\n{}}}", fields(self.consts));
        let _ = writeln!(w, "struct Phase {{\n{}}}", fields(&self.phase));
        let _ = writeln!(
            w,
            "struct StepPhase {{\n    mid: Phase,\n    end: Phase,\n}}"
        );
        let _ = writeln!(
            w,
            "struct Trajectory {{\n{}    c: Consts,\n    y0: S,\n}}",
            fields(&STEP_FIELDS)
        );
        let _ = writeln!(w, "struct Stats {{\n{}}}", fields(&STAT_NAMES));
        let _ = writeln!(
            w,
            "struct DevState {{\n    y: S,\n    d: S,\n    log_sum: V,\n    status: V,\n    st: Stats,\n}}"
        );
        let mut disp = String::new();
        for f in DISPATCH_U32 {
            let _ = writeln!(disp, "    {f}: u32,");
        }
        for f in DISPATCH_T {
            let _ = writeln!(disp, "    {f}: T,");
        }
        let _ = writeln!(w, "struct Dispatch {{\n{disp}}}");

        // Component-wise helpers of the state.
        let each = |f: &dyn Fn(&str) -> String| {
            self.state
                .iter()
                .map(|n| f(n))
                .collect::<Vec<_>>()
                .join(", ")
        };
        let _ = writeln!(
            w,
            "fn s_axpy(a: V, k: S, y: S) -> S {{ return S({}); }}",
            each(&|n| format!("madd(a, k.{n}, y.{n})"))
        );
        let _ = writeln!(
            w,
            "fn s_combine(h6: V, k1: S, k2: S, k3: S, k4: S, y: S) -> S {{ return S({}); }}",
            each(&|n| format!("madd(h6, twice_plus(k2.{n} + k3.{n}, k1.{n}) + k4.{n}, y.{n})"))
        );
        let _ = writeln!(
            w,
            "fn s_scale(d: S, a: V) -> S {{ return S({}); }}",
            each(&|n| format!("d.{n} * a"))
        );
        let _ = writeln!(
            w,
            "fn s_div(d: S, a: V) -> S {{ return S({}); }}",
            each(&|n| format!("d.{n} / a"))
        );
        let _ = writeln!(
            w,
            "fn s_select(f: S, t: S, c: VB) -> S {{ return S({}); }}",
            each(&|n| format!("select(f.{n}, t.{n}, c)"))
        );
        // Norm: sqrt(madd(d0, d0, madd(d1, d1, ... d_{N-1} * d_{N-1}))), as the CPU driver.
        let n = self.dim();
        let last = self.state[n - 1];
        let mut norm = format!("d.{last} * d.{last}");
        for c in self.state[..n - 1].iter().rev() {
            norm = format!("madd(d.{c}, d.{c}, {norm})");
        }
        let _ = writeln!(w, "fn s_norm(d: S) -> V {{ return sqrt({norm}); }}");
        let mut mx = format!("abs(d.{})", self.state[0]);
        for c in &self.state[1..] {
            mx = format!("max({mx}, abs(d.{c}))");
        }
        let _ = writeln!(w, "fn s_max_abs(d: S) -> V {{ return {mx}; }}");
        let bad = self
            .state
            .iter()
            .map(|c| format!("non_finite(y.{c}) | !(abs(y.{c}) <= b)"))
            .collect::<Vec<_>>()
            .join(" | ");
        let _ = writeln!(w, "fn s_bad(y: S, b: V) -> VB {{ return {bad}; }}");
        let stores = self
            .state
            .iter()
            .enumerate()
            .map(|(i, c)| format!("poincare[k + {i}u] = y.{c};"))
            .collect::<Vec<_>>()
            .join(" ");
        let _ = writeln!(w, "fn s_store(k: u32, y: S) {{ {stores} }}");
        let unit = self
            .initial_tangent
            .iter()
            .map(|v| format!("V({v:?})"))
            .collect::<Vec<_>>()
            .join(", ");
        let _ = writeln!(w, "fn s_unit() -> S {{ return S({unit}); }}");
        let _ = writeln!(w, "fn s_head(y: S) -> V {{ return y.{}; }}", self.state[0]);

        // Node loads: one address for the workgroup, or one per lane.
        let _ = writeln!(
            w,
            "{}",
            self.load_fn("load_shared", "uni: u32", lanes, true)
        );
        let _ = writeln!(w, "{}", self.load_fn("load_lane", "base: VU", lanes, false));
        w
    }

    /// `fn name(arg, m: u32) -> StepPhase` reading step `m`'s vec4 records.
    fn load_fn(&self, name: &str, arg: &str, lanes: u32, shared: bool) -> String {
        let k = self.step_vec4();
        let lane_names = ["x", "y", "z", "w"];
        let mut body = String::new();
        let per_lane = !shared && lanes > 1;
        for r in 0..k {
            if per_lane {
                for l in &lane_names[..lanes as usize] {
                    let _ = write!(
                        body,
                        "let r{r}{l} = nodes[base.{l} + m * STEP_VEC4 + {r}u]; "
                    );
                }
            } else {
                let at = if shared { "uni" } else { "base" };
                let _ = write!(body, "let r{r} = nodes[{at} + m * STEP_VEC4 + {r}u]; ");
            }
        }
        let comp = ["x", "y", "z", "w"];
        let value = |v: usize| {
            let (r, c) = (v / 4, comp[v % 4]);
            if per_lane {
                let parts: Vec<String> = lane_names[..lanes as usize]
                    .iter()
                    .map(|l| format!("r{r}{l}.{c}"))
                    .collect();
                format!("V({})", parts.join(", "))
            } else {
                format!("V(r{r}.{c})")
            }
        };
        let c = self.phase.len();
        let phase = |first: usize| {
            let vals: Vec<String> = (0..c).map(|i| value(first + i)).collect();
            format!("Phase({})", vals.join(", "))
        };
        format!(
            "fn {name}({arg}, m: u32) -> StepPhase {{ {body}return StepPhase({}, {}); }}",
            phase(0),
            phase(c)
        )
    }

    /// The per-trajectory values of a `Trajectory` record, in f64 (rounded once to the shader's
    /// type by the packer): step sizes, the model's constants, its initial state (`start`
    /// when the problem gives the whole state, else the model's `initial_state`).
    pub fn trajectory_values<M: Model>(
        p: &TrajectoryParams,
        start: Option<&[f64]>,
        steps_per_period: u32,
    ) -> Vec<f64> {
        let hs = StepSizes::<f64>::new(p.omega, steps_per_period);
        let c = consts_in::<M, f64>(p);
        let y0 = crate::backend::cpu::start_state::<M>(p, start);
        let mut v = vec![hs.h, hs.h_half, hs.h_sixth];
        v.extend((0..M::CONST_NAMES.len()).map(|i| c[i]));
        v.extend((0..M::STATE_NAMES.len()).map(|i| y0[i]));
        v
    }

    /// The node records of every phase table: for step `m`, the channels (then `cos`) at node
    /// `2m + 1`, then at node `2m + 2` (node `2S` being node 0), zero-padded to
    /// [`Layout::step_vec4`] vec4s; table-major (`S` steps per table).
    pub fn pack_nodes<T: Scalar>(&self, problem: &EnsembleProblem) -> Vec<u8> {
        let steps = problem.settings.steps_per_period as usize;
        let cos = forcing_nodes(problem.settings.steps_per_period, problem.psi_rad);
        let n = 2 * steps;
        let per_step = 4 * self.step_vec4();
        let mut out = Vec::with_capacity(problem.tables.len() * steps * per_step * T::SIZE);
        for t in &problem.tables {
            let w = t.width();
            for m in 0..steps {
                let mut row = Vec::with_capacity(per_step);
                for j in [2 * m + 1, (2 * m + 2) % n] {
                    row.extend_from_slice(&t.values[j * w..(j + 1) * w]);
                    row.push(cos[j]);
                }
                row.resize(per_step, 0.0);
                for v in row {
                    out.extend_from_slice(bytemuck::bytes_of(&T::from_f64(v)));
                }
            }
        }
        out
    }
}
