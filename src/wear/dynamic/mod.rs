//! Wear and dynamics as one loop (`gearwear wear --dynamic`): Archard wear driven by the mesh
//! force of the pair-wise dynamic model, in `K` blocks of `dN` cycles.
//!
//! In each block the current worn profiles give the pair stiffnesses ([`WornStiffness`], the
//! fast path) and the pair deviations ([`PairPhase`]); the pair-wise model
//! ([`crate::dynamics::model::pairwise`]) is integrated from the previous block's final state
//! (the first from the configured initial state) through its transient; from the recorded
//! series of `x` (one sample per RK4 step, so at every tabulated node) the model's own
//! [`Model::contact_forces`] gives each pair's force: slot `j`'s force is the drive-side force
//! of the phase with every other slot's stiffness set to 0. Averaged over the recorded periods
//! (so period-`n` and chaotic motion are averaged over their cycles), it is the mean force of
//! the pair at every line-of-action position `s = (k / S + j) p_b`, one pair's path of contact
//! from `s = 0` to the exit `g`. Archard's law then takes the quasi-static module's form
//! ([`super::per_pass_depth`]: the Hertz half width cancels, the sliding distance comes from
//! the surface speeds) with the pair load `F = (f / F_m) F_n`: the dynamic force relative to
//! the mean load `F_m`, times the configured normal force `F_n = T / r_b1` (so the dynamic
//! model's `F_m` stands for the configured torque; when `F_m = F_n / (K_m l)` this is
//! `f K_m l`). The wear increment of the block is `k_w dN` times that rate (explicit Euler in
//! cycles, as [`super::WearRun::step`]).
//!
//! At a wear node between two recorded positions the force is linear in `s` between them (the
//! dynamic force of a pair is continuous along its path: `x` is continuous, and the pair's own
//! stiffness and separation are); beyond the last recorded position (next to the exit) it is
//! the last one. With `S` a multiple of the stiffness grid's `M` every grid node is recorded.
//!
//! **Wear law.** With `[wear] law = "lambda"` the rate at each node is scaled by `k(lambda) /
//! k_w` ([`crate::wear::law`]), lambda from that node's load in the block (dynamic: the mean
//! pair force; quasi-static and contact: their shares), recomputed every block; Archard
//! (the default) is unchanged bit for bit.
//!
//! **Quasi-static special case.** [`ForceSource::QuasiStatic`] replaces the dynamics by the
//! quasi-static load sharing of `gearwear wear` (the pairs in contact share the normal force in
//! proportion to their stiffnesses, [`crate::stiffness::MeshCurve::load_share`]); the loop then
//! is [`super::run_history`] with `K` updates, up to the fast stiffness path's rounding.

pub mod adaptive;
pub mod duty;
pub mod stiffness;

pub use stiffness::{WornStiffness, FAST_STIFFNESS_RELATIVE_BOUND};

use super::{per_pass_depth, tooth_wear, worn_through, WearRun, WearState};
use crate::analysis::classify::classify;
use crate::analysis::Regime;
use crate::backend::{Backend, EnsembleSolution, TrajectoryStatus};
use crate::config::Config;
use crate::contact::{MeshContact, PairPhase, UnitTipRelief};
use crate::dynamics::curve::StiffnessCurve;
use crate::dynamics::model::pairwise::{k_slot, SLOTS};
use crate::dynamics::model::{consts_in, Model, PairwiseModel};
use crate::dynamics::phase::{node_rows, phase_at};
use crate::dynamics::{
    forcing_nodes, EnsembleProblem, IntegrationSettings, ModelKind, PhaseTable, TrajectoryParams,
};
use crate::error::{Error, Result};
use crate::gear::GearPair;
use crate::stiffness::{mesh_curve, pair_stiffness_total, ToothWear};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Most blocks a loop may have.
pub const MAX_BLOCKS: usize = 10_000;

/// Where the pair forces of a block come from.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ForceSource {
    /// The pair-wise dynamic model's mesh force, averaged over the recorded periods.
    Dynamic,
    /// The quasi-static load sharing of `gearwear wear` (no dynamics): the pairs in contact
    /// share the load by their stiffnesses, the wear's separation is not seen.
    QuasiStatic,
    /// The static loaded tooth contact ([`MeshContact::analyse`]): the pairs share the load by
    /// stiffness and separation (wear and relief), the `w_h -> 0` limit of the dynamics.
    Contact,
}

/// What one loop runs.
#[derive(Debug, Clone)]
pub struct LoopSpec {
    /// Cycles of the whole run (driven-gear load cycles).
    pub cycles: f64,
    /// Blocks `K` (each `cycles / K` long).
    pub blocks: usize,
    /// Where the forces come from.
    pub source: ForceSource,
    /// Compare the fast stiffness with the exact one at a few positions every this many
    /// blocks (0: never).
    pub exact_every: usize,
}

/// Check a loop's cycles and blocks; `block_cycles` (the `--block-cycles` flag) is the
/// alternative to giving `K`. Returns `K`.
pub fn check_blocks(
    cycles: f64,
    blocks: Option<usize>,
    block_cycles: Option<f64>,
) -> Result<usize> {
    super::check_cycles("--cycles", cycles)?;
    if cycles <= 0.0 {
        return Err(Error::invalid(
            "--cycles",
            cycles,
            "> 0 cycles for --dynamic",
        ));
    }
    let k = match (blocks, block_cycles) {
        (Some(_), Some(_)) => {
            return Err(Error::invalid(
                "--block-cycles",
                block_cycles.unwrap_or(0.0),
                "not together with --blocks",
            ))
        }
        (Some(k), None) => k,
        (None, Some(dn)) => {
            if !(dn.is_finite() && dn > 0.0) {
                return Err(Error::invalid("--block-cycles", dn, "> 0 cycles"));
            }
            if dn > cycles {
                return Err(Error::invalid(
                    "--block-cycles",
                    dn,
                    format!("<= --cycles ({cycles:e}): a block no longer than the run"),
                ));
            }
            let k = (cycles / dn).round();
            if (k * dn - cycles).abs() > 1e-9 * cycles {
                return Err(Error::invalid(
                    "--block-cycles",
                    dn,
                    format!("a divisor of --cycles ({cycles:e}): a whole number of blocks"),
                ));
            }
            k as usize
        }
        (None, None) => 50,
    };
    if !(1..=MAX_BLOCKS).contains(&k) {
        return Err(Error::invalid(
            "--blocks",
            k,
            format!("integer in [1, {MAX_BLOCKS}]"),
        ));
    }
    Ok(k)
}

/// Where a wear node sits.
#[derive(Debug, Clone)]
enum Node {
    /// Grid position `k` of the stiffness grid.
    Grid(usize),
    /// Off the grid (the pitch point, the exit): its own index in the fast-stiffness positions
    /// and those of the other pairs in contact with it.
    Extra { own: usize, others: Vec<usize> },
}

/// The fixed part of a dynamic wear loop for one configuration: the pair, the wear nodes, the
/// fast stiffness, the unworn tables. Shared by every trajectory of an ensemble whose
/// scenarios differ only in what [`TrajectoryParams`], the wear coefficient and the relief
/// amount carry.
#[derive(Debug, Clone)]
pub struct WearLoop {
    config: Config,
    pair: GearPair,
    m: usize,
    nodes: Vec<Node>,
    positions_m: Vec<f64>,
    n_grid: usize,
    exit_index: usize,
    fast: WornStiffness,
    unworn_n_per_m: Vec<f64>,
    unworn_fast_n_per_m: Vec<f64>,
    unworn_mean_n_per_m: f64,
    relief: Option<UnitTipRelief>,
    /// The `lambda` wear law (`None`: Archard, the constant `k_w`).
    law: Option<crate::wear::law::LambdaLaw>,
}

/// What a wear update takes from the trajectory besides its shares: the pair (whose speeds
/// give the sliding and the film's entrainment) and the wear law (`None`: Archard). A scenario
/// with sampled lubrication or speed has its own ([`crate::wear::scenarios`]); every other
/// trajectory takes the loop's ([`WearLoop::terms`]).
#[derive(Debug, Clone, Copy)]
pub struct WearTerms<'a> {
    /// The gear pair (the loop's, or one at the scenario's speed).
    pub pair: &'a GearPair,
    /// The `lambda` law (`None`: Archard).
    pub law: Option<&'a crate::wear::law::LambdaLaw>,
}

/// One trajectory's wear state between blocks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LoopState {
    /// Cycles reached.
    pub cycles: f64,
    /// Depth on the driving gear at each node, m.
    pub driving_depth_m: Vec<f64>,
    /// Depth on the driven gear at each node, m.
    pub driven_depth_m: Vec<f64>,
    /// The dynamic state `[x, v]` the next block starts from (at mesh phase 0).
    pub start: [f64; 2],
    /// Where a scenario ensemble found a tooth worn through (cycles): the scenario stops
    /// there (a single loop stops with an error instead).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub worn_through_at: Option<f64>,
}

/// The worn pair at one state: what the dynamics and the figures need.
#[derive(Debug, Clone)]
pub struct Worn {
    /// The profiles `[driving, driven]`.
    pub wear: [ToothWear; 2],
    /// Pair stiffness at every fast-stiffness position (grid, then the extra nodes' ones), N/m.
    pub pair_n_per_m: Vec<f64>,
    /// Mesh stiffness at `Y = i / M`, N/m.
    pub mesh_n_per_m: Vec<f64>,
    /// No depth anywhere (the stiffness is the unworn quadrature's).
    pub unworn: bool,
}

/// Figures of one block (the dynamics of the profile at `cycles`, and that profile).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BlockReport {
    /// Cycles at which the profile stands (the block's start; the last entry is the end).
    pub cycles: f64,
    /// Peak-to-peak loaded static transmission error of the worn pair under `F_n`, um.
    pub ste_peak_to_peak_um: f64,
    /// Reduction of the mean mesh stiffness from the unworn one, %.
    pub stiffness_reduction_percent: f64,
    /// Class: `periodic`, `quasi-periodic`, `chaotic`, `unresolved` (the classifier's
    /// regimes), or `quasi-static` where the block has no dynamics.
    pub class: String,
    /// Period in mesh periods when periodic (absent otherwise).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub period: Option<u32>,
    /// Largest Lyapunov exponent per mesh period (absent without dynamics).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub lyapunov_per_period: Option<f64>,
    /// Largest drive-side mesh force over `F_m` (1 quasi-static).
    pub dynamic_factor: f64,
    /// Fraction of the recorded samples with no pair loaded on either side.
    pub contact_loss_fraction: f64,
    /// Fraction of the recorded samples with back-side contact.
    pub back_contact_fraction: f64,
    /// Largest wear depth on either flank, um.
    pub max_wear_depth_um: f64,
}

/// The dynamics of one block: the per-pair mean forces along the path and the statistics.
#[derive(Debug, Clone)]
pub struct BlockForces {
    /// Mean force of one pair at the recorded positions `m p_b / S` along its path (`m p_b /
    /// S < g`), in units of `K_m l` (the model's), over the recorded periods.
    pub path_force: Vec<f64>,
    /// Steps per period `S` (the path spacing is `p_b / S`).
    pub steps_per_period: u32,
    /// Class, period, Lyapunov exponent.
    pub class: Option<Regime>,
    /// Period.
    pub period: Option<u32>,
    /// Lyapunov exponent per period.
    pub lyapunov_per_period: Option<f64>,
    /// Largest drive force over `F_m`.
    pub dynamic_factor: f64,
    /// Fraction of samples without contact.
    pub contact_loss_fraction: f64,
    /// Fraction of samples with back contact.
    pub back_contact_fraction: f64,
    /// The final state `[x, v]`.
    pub final_state: [f64; 2],
}

impl WearLoop {
    /// Set up for `config` (pair, stiffness grid `M`, quadrature panels, modifications).
    pub fn new(config: &Config) -> Result<WearLoop> {
        let run = WearRun::new(config)?;
        let pair = run.pair().clone();
        let m = config.stiffness.samples_per_period;
        let panels = config.stiffness.quadrature_panels;
        let grid = &run.curve().grid;
        let n_grid = grid.positions_m.len();
        let ds = grid.spacing_m;
        let positions_m = run.state().positions_m.clone();
        let (pb, g) = (pair.base_pitch_m, pair.contact_length_m);
        let mut fast_pos: Vec<f64> = grid.positions_m.clone();
        let mut nodes = Vec::with_capacity(positions_m.len());
        let mut exit_index = usize::MAX;
        for &s in &positions_m {
            let k = (s / ds).round();
            if k >= 0.0
                && (k as usize) < n_grid
                && (s - grid.positions_m[k as usize]).abs() < 1e-9 * ds
            {
                nodes.push(Node::Grid(k as usize));
                continue;
            }
            // The neighbours exactly as `WearRun::rates` takes them.
            let own = fast_pos.len();
            if s == g {
                exit_index = own;
            }
            fast_pos.push(s);
            let mut others = Vec::new();
            for j in 1..=pair.max_pairs() + 1 {
                for sign in [-1.0, 1.0] {
                    let so = s + sign * j as f64 * pb;
                    if so >= 0.0 && so < g {
                        others.push(fast_pos.len());
                        fast_pos.push(so);
                    }
                }
            }
            nodes.push(Node::Extra { own, others });
        }
        if exit_index == usize::MAX {
            return Err(Error::Inconsistent(
                "dynamic wear: the exit of contact is not a wear node".into(),
            ));
        }
        let template = tooth_wear(&pair, run.state());
        let fast = WornStiffness::new(&pair, [&template[0], &template[1]], &fast_pos, panels);
        let unworn = mesh_curve(&pair, m, panels, None);
        let mut unworn_n_per_m = unworn.pair_n_per_m.clone();
        unworn_n_per_m.push(pair_stiffness_total(&pair, g, None, panels));
        // The unworn pair takes what `WearRun` takes: on the grid the unworn quadrature (no
        // wear breaks), off it the worn one at zero depth; the same bits at the start.
        let zero = [
            vec![0.0; template[0].roll_m.len()],
            vec![0.0; template[1].roll_m.len()],
        ];
        let mut unworn_fast_n_per_m = fast.eval([&zero[0], &zero[1]]);
        unworn_fast_n_per_m[..n_grid].copy_from_slice(&unworn.pair_n_per_m);
        Ok(WearLoop {
            config: config.clone(),
            pair,
            m,
            nodes,
            positions_m,
            n_grid,
            exit_index,
            fast,
            unworn_n_per_m,
            unworn_fast_n_per_m,
            unworn_mean_n_per_m: unworn.mean_n_per_m(),
            relief: UnitTipRelief::build(config)?,
            law: crate::wear::law::LambdaLaw::from_config(config)?,
        })
    }

    /// The gear pair.
    pub fn pair(&self) -> &GearPair {
        &self.pair
    }

    /// The configured `lambda` wear law (`None`: Archard, or no wear to scale).
    pub fn law(&self) -> Option<&crate::wear::law::LambdaLaw> {
        self.law.as_ref()
    }

    /// The configuration.
    pub fn config(&self) -> &Config {
        &self.config
    }

    /// The separation per um of tip relief (`None` without tip relief start diameters).
    pub fn relief_channels(&self) -> Option<&UnitTipRelief> {
        self.relief.as_ref()
    }

    /// The fast stiffness.
    pub fn fast(&self) -> &WornStiffness {
        &self.fast
    }

    /// Line-of-action positions of the wear nodes, m.
    pub fn positions_m(&self) -> &[f64] {
        &self.positions_m
    }

    /// The unworn start state of a trajectory beginning at `[x0, v0]`.
    pub fn start(&self, start: [f64; 2]) -> LoopState {
        let n = self.positions_m.len();
        LoopState {
            cycles: 0.0,
            driving_depth_m: vec![0.0; n],
            driven_depth_m: vec![0.0; n],
            start,
            worn_through_at: None,
        }
    }

    /// `state` as a [`WearState`] at severity `severity_m2_per_n`.
    pub fn wear_state(&self, state: &LoopState, severity_m2_per_n: f64) -> WearState {
        WearState {
            positions_m: self.positions_m.clone(),
            driving_depth_m: state.driving_depth_m.clone(),
            driven_depth_m: state.driven_depth_m.clone(),
            severity_m2_per_n,
        }
    }

    /// The worn pair at `state` (fast stiffness); an error once a tooth is worn through.
    pub fn worn(&self, state: &LoopState) -> Result<Worn> {
        self.worn_many(&[state]).pop().expect("one state")
    }

    /// [`WearLoop::worn`] of every state, bit for bit, with one [`WornStiffness::eval_many`]
    /// for the worn ones (a scenario round's states share its passes over the positions).
    pub fn worn_many(&self, states: &[&LoopState]) -> Vec<Result<Worn>> {
        let profiles: Vec<Result<([ToothWear; 2], bool)>> = states
            .par_iter()
            .map(|state| {
                let ws = self.wear_state(state, 0.0);
                if let Some(msg) = worn_through(&self.pair, &ws) {
                    return Err(Error::Numerical(format!(
                        "{} (at {:e} cycles of the dynamic wear loop)",
                        msg.split("; reduce").next().unwrap_or(&msg),
                        state.cycles
                    )));
                }
                let unworn = ws
                    .driving_depth_m
                    .iter()
                    .chain(&ws.driven_depth_m)
                    .all(|&d| d == 0.0);
                Ok((tooth_wear(&self.pair, &ws), unworn))
            })
            .collect();
        let depths: Vec<[&[f64]; 2]> = profiles
            .iter()
            .filter_map(|p| p.as_ref().ok())
            .filter(|(_, unworn)| !unworn)
            .map(|(w, _)| [w[0].depth_m.as_slice(), w[1].depth_m.as_slice()])
            .collect();
        let mut fast = self.fast.eval_many(&depths).into_iter();
        profiles
            .into_iter()
            .map(|p| {
                let (wear, unworn) = p?;
                let k = if unworn {
                    self.unworn_fast_n_per_m.clone()
                } else {
                    fast.next().expect("one fast evaluation per worn profile")
                };
                let mut mesh = vec![0.0; self.m];
                for (i, km) in mesh.iter_mut().enumerate() {
                    let mut j = i;
                    while j < self.n_grid {
                        *km += k[j];
                        j += self.m;
                    }
                }
                Ok(Worn {
                    wear,
                    pair_n_per_m: k,
                    mesh_n_per_m: mesh,
                    unworn,
                })
            })
            .collect()
    }

    /// The largest relative difference between the fast and the exact pair stiffness of `worn`
    /// at `count` positions spread over the path (the run-time check of the stated bound).
    pub fn check_fast(&self, worn: &Worn, count: usize) -> f64 {
        let panels = self.config.stiffness.quadrature_panels;
        let n = self.fast.positions_m().len();
        let stride = (n / count.max(1)).max(1);
        (0..n)
            .step_by(stride)
            .map(|k| {
                let s = self.fast.positions_m()[k];
                let wear =
                    (!worn.unworn || k >= self.n_grid).then_some([&worn.wear[0], &worn.wear[1]]);
                let exact = pair_stiffness_total(&self.pair, s, wear, panels);
                ((worn.pair_n_per_m[k] - exact) / exact).abs()
            })
            .fold(0.0, f64::max)
    }

    /// The pair-wise model's phase table of `worn` at `S` steps per period (the deviations
    /// from the wear and the configured modifications; the per-um relief channels when the
    /// configuration has tip relief start diameters).
    pub fn table(&self, worn: &Worn, steps_per_period: u32) -> Result<PhaseTable> {
        // Unworn, the tables of `PairPhase::build(None)`.
        let k = if worn.unworn {
            self.unworn_n_per_m.clone()
        } else {
            let mut k = worn.pair_n_per_m[..self.n_grid].to_vec();
            k.push(worn.pair_n_per_m[self.exit_index]);
            k
        };
        let phase = PairPhase::from_pair_stiffness(
            &self.config,
            Some([&worn.wear[0], &worn.wear[1]]),
            self.m,
            &self.unworn_n_per_m,
            &k,
        )?;
        StiffnessCurve::pairwise("dynamic wear block", phase, self.relief.clone())?
            .table(steps_per_period)
    }

    /// Reduction of the mean mesh stiffness of `worn`, %.
    pub fn reduction_percent(&self, worn: &Worn) -> f64 {
        let mean = worn.mesh_n_per_m.iter().sum::<f64>() / self.m as f64;
        100.0 * (1.0 - mean / self.unworn_mean_n_per_m)
    }

    /// Peak-to-peak loaded STE of `worn` under the normal force `force_n` (N), m (the contact
    /// analysis of [`MeshContact`] on the fast stiffness).
    pub fn ste_peak_to_peak_m(&self, worn: &Worn, force_n: f64) -> Result<f64> {
        Ok(self.contact(worn, force_n)?.ste_peak_to_peak_m())
    }

    /// The static loaded contact of `worn` under `force_n` (N) on the fast stiffness.
    pub fn contact(&self, worn: &Worn, force_n: f64) -> Result<crate::contact::ContactAnalysis> {
        let deviations = crate::profile::flank_deviations(
            &self.config,
            &self.pair,
            Some([&worn.wear[0], &worn.wear[1]]),
        )?;
        let grid = crate::stiffness::ContactGrid::new(&self.pair, self.m);
        let separation_m = grid
            .positions_m
            .iter()
            .map(|&s| crate::profile::separation_m(&self.pair, &deviations, s))
            .collect();
        let mc = MeshContact {
            pair: self.pair.clone(),
            grid,
            pair_n_per_m: worn.pair_n_per_m[..self.n_grid].to_vec(),
            separation_m,
            deviations,
        };
        mc.analyse(force_n)
    }

    /// The load share at every wear node from a static contact analysis `a` (pair loads on
    /// the grid; off it, linear along the path, the last grid value next to the exit).
    pub fn contact_shares(&self, a: &crate::contact::ContactAnalysis) -> Vec<f64> {
        let path: Vec<f64> = (0..self.n_grid)
            .map(|g| a.pair_load_n[g % self.m][g / self.m] / a.force_n)
            .collect();
        self.along_path(&path, self.pair.base_pitch_m / self.m as f64)
    }

    /// Values given along one pair's path at `m h` (`m = 0, 1, ...`), at the wear nodes:
    /// linear between the given positions, the last value beyond them.
    fn along_path(&self, path: &[f64], h: f64) -> Vec<f64> {
        self.positions_m
            .iter()
            .map(|&s| {
                let mut u = s / h;
                let r = u.round();
                if (u - r).abs() <= 1e-9 {
                    u = r;
                }
                let m0 = u.floor() as usize;
                if m0 + 1 < path.len() {
                    let t = u - m0 as f64;
                    if t == 0.0 {
                        path[m0]
                    } else {
                        path[m0] + t * (path[m0 + 1] - path[m0])
                    }
                } else {
                    path[path.len() - 1]
                }
            })
            .collect()
    }

    /// The quasi-static load share at every wear node (`gearwear wear`'s: stiffness sharing).
    pub fn quasi_static_shares(&self, worn: &Worn) -> Vec<f64> {
        let k = &worn.pair_n_per_m;
        self.nodes
            .iter()
            .map(|n| match n {
                Node::Grid(g) => k[*g] / worn.mesh_n_per_m[g % self.m],
                Node::Extra { own, others } => {
                    let mut total = k[*own];
                    for &o in others {
                        total += k[o];
                    }
                    k[*own] / total
                }
            })
            .collect()
    }

    /// The load share `F / F_n = f / F_m` at every wear node from a block's path force, for
    /// a trajectory with mean load `load` (`F_m`).
    pub fn dynamic_shares(&self, forces: &BlockForces, load: f64) -> Vec<f64> {
        let path: Vec<f64> = forces.path_force.iter().map(|f| f / load).collect();
        self.along_path(
            &path,
            self.pair.base_pitch_m / forces.steps_per_period as f64,
        )
    }

    /// Add the wear of `cycles` cycles at wear coefficient `k_w` (m^2/N) with the load shares
    /// `shares` at the nodes (the rates of [`WearRun::rates`], the update of
    /// [`WearRun::step`]). `force_scale` multiplies the shares (the trajectory's normal force
    /// over the configured one; 1 unless the torque is sampled). With `[wear] law = "lambda"`
    /// each node's rate is scaled by `k(lambda) / k_w` ([`crate::wear::law::LambdaLaw::factor`]),
    /// lambda from the node's load `share force_scale F_n` (the block's dynamic pair load), as
    /// [`WearRun::rates`] does with the quasi-static one; a `wear_coefficient_m2_per_n` other than
    /// the configured `k_w` (a sampled one) scales the whole law.
    pub fn apply(
        &self,
        state: &mut LoopState,
        shares: &[f64],
        wear_coefficient_m2_per_n: f64,
        cycles: f64,
        force_scale: f64,
    ) {
        self.apply_with(
            state,
            shares,
            wear_coefficient_m2_per_n,
            cycles,
            force_scale,
            self.terms(),
        );
    }

    /// The loop's own [`WearTerms`]: its pair and its configured law.
    pub fn terms(&self) -> WearTerms<'_> {
        WearTerms {
            pair: &self.pair,
            law: self.law.as_ref(),
        }
    }

    /// [`WearLoop::apply`] with a trajectory's own pair (speeds) and wear law `terms` (a
    /// scenario's sampled lubrication); with [`WearLoop::terms`] it is `apply`, bit for bit.
    pub fn apply_with(
        &self,
        state: &mut LoopState,
        shares: &[f64],
        wear_coefficient_m2_per_n: f64,
        cycles: f64,
        force_scale: f64,
        terms: WearTerms<'_>,
    ) {
        let d_severity = wear_coefficient_m2_per_n * cycles;
        state.cycles += cycles;
        if d_severity <= 0.0 {
            return;
        }
        let p = terms.pair;
        let ratio = p.driven.teeth as f64 / p.driving.teeth as f64;
        for (k, (&s, &share)) in self.positions_m.iter().zip(shares).enumerate() {
            let (mut a, mut b) = per_pass_depth(p, s, share * force_scale);
            if let Some(law) = terms.law {
                let f = law.factor(p, s, share * force_scale);
                (a, b) = (a * f, b * f);
            }
            state.driving_depth_m[k] += d_severity * (a * ratio);
            state.driven_depth_m[k] += d_severity * b;
        }
    }

    /// The forces and statistics of trajectory `i` of a solved block problem.
    pub fn forces(
        &self,
        problem: &EnsembleProblem,
        solution: &EnsembleSolution,
        i: usize,
    ) -> Result<BlockForces> {
        let c = classify(solution, i, problem);
        if solution.status[i] == TrajectoryStatus::Diverged || c.regime == Regime::Diverged {
            return Err(Error::Numerical(format!(
                "dynamic wear: trajectory {i} diverged ({})",
                c.reason
            )));
        }
        let t = &problem.trajectories[i];
        let set = &problem.settings;
        let s = set.steps_per_period as usize;
        let ssp = set.series_samples_per_period as usize;
        if ssp != s {
            return Err(Error::Inconsistent(format!(
                "dynamic wear: the series has {ssp} samples per period, not one per step ({s})"
            )));
        }
        let cos = forcing_nodes(set.steps_per_period, problem.psi_rad);
        let rows = node_rows::<f64>(&problem.tables[t.stiffness_index as usize], &cos);
        let cst = consts_in::<PairwiseModel, f64>(t);
        let series = solution.series_of(i);
        let SeriesSums {
            sum,
            max_drive,
            lost,
            back,
        } = series_sums(&rows, &cst, series, s);
        let periods = (series.len() / s).max(1) as f64;
        let g = self.pair.contact_length_m;
        let step = self.pair.base_pitch_m / s as f64;
        let mut path_force = Vec::new();
        for j in 0..SLOTS {
            for (k, f) in sum.iter().enumerate() {
                if ((j * s + k) as f64) * step < g {
                    path_force.push(f[j] / periods);
                }
            }
        }
        let n = series.len().max(1) as f64;
        let fin = &solution.final_state[i];
        let out = BlockForces {
            path_force,
            steps_per_period: set.steps_per_period,
            class: Some(c.regime),
            period: c.period,
            lyapunov_per_period: c.lyapunov_per_period,
            dynamic_factor: if t.load > 0.0 {
                max_drive / t.load
            } else {
                0.0
            },
            contact_loss_fraction: lost as f64 / n,
            back_contact_fraction: back as f64 / n,
            final_state: [fin[0], fin[1]],
        };
        if !(out.path_force.iter().all(|f| f.is_finite()) && out.dynamic_factor.is_finite()) {
            return Err(Error::Numerical(format!(
                "dynamic wear: non-finite mesh forces (trajectory {i})"
            )));
        }
        Ok(out)
    }
}

/// What [`WearLoop::forces`] sums over a recorded series.
struct SeriesSums {
    /// Per step of the period, each pair's drive force summed over the periods.
    sum: Vec<[f64; SLOTS]>,
    /// Largest mesh drive force.
    max_drive: f64,
    /// Samples without contact.
    lost: usize,
    /// Samples with back contact.
    back: usize,
}

/// The sums of the recorded series `series` (`s` samples a period) of a trajectory with the
/// constants `cst` on the node rows `rows`, compiled with FMA where the CPU has it: the
/// model's fused multiply-adds are then the instruction instead of a library call, with the
/// same single rounding, so the sums are bit for bit the same.
fn series_sums(
    rows: &[f64],
    cst: &<PairwiseModel as Model>::Consts<f64>,
    series: &[f64],
    s: usize,
) -> SeriesSums {
    #[cfg(target_arch = "x86_64")]
    {
        if std::arch::is_x86_feature_detected!("fma") {
            // SAFETY: the CPU supports FMA (checked just above).
            return unsafe { series_sums_fma(rows, cst, series, s) };
        }
    }
    series_sums_body(rows, cst, series, s)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
unsafe fn series_sums_fma(
    rows: &[f64],
    cst: &<PairwiseModel as Model>::Consts<f64>,
    series: &[f64],
    s: usize,
) -> SeriesSums {
    series_sums_body(rows, cst, series, s)
}

#[inline(always)]
fn series_sums_body(
    rows: &[f64],
    cst: &<PairwiseModel as Model>::Consts<f64>,
    series: &[f64],
    s: usize,
) -> SeriesSums {
    let mut sum = vec![[0.0f64; SLOTS]; s];
    let (mut max_drive, mut lost, mut back) = (0.0f64, 0usize, 0usize);
    for (q, &x) in series.iter().enumerate() {
        let k = q % s;
        let ph = phase_at::<PairwiseModel>(rows, 2 * k);
        let y = [x, 0.0];
        let [drive, bk] = PairwiseModel::contact_forces(cst, &ph, &y);
        max_drive = max_drive.max(drive);
        if drive == 0.0 && bk == 0.0 {
            lost += 1;
        }
        if bk < 0.0 {
            back += 1;
        }
        for (j, acc) in sum[k].iter_mut().enumerate() {
            let mut one = ph;
            for o in (0..SLOTS).filter(|&o| o != j) {
                one[k_slot(o)] = 0.0;
            }
            *acc += PairwiseModel::contact_forces(cst, &one, &y)[0];
        }
    }
    SeriesSums {
        sum,
        max_drive,
        lost,
        back,
    }
}

/// The recording a block needs: the settings' `S`, periods and transient, a series of one
/// sample per step over the last `min(recorded, series_periods)` periods, every recorded
/// period a Poincaré point (up to 4096).
pub fn block_settings(settings: &IntegrationSettings, series_periods: u32) -> IntegrationSettings {
    let rec = settings.recorded_periods();
    IntegrationSettings {
        poincare_points: rec.min(4096),
        series_samples_per_period: settings.steps_per_period,
        series_periods: rec.min(series_periods),
        ..settings.clone()
    }
}

/// Check the dynamic parameters a loop needs beyond the problem's own checks.
pub fn check_params(params: &TrajectoryParams, settings: &IntegrationSettings) -> Result<()> {
    if !(params.load.is_finite() && params.load > 0.0) {
        return Err(Error::invalid(
            "--load",
            params.load,
            "> 0 (the wear needs a mean load)",
        ));
    }
    settings.validate()?;
    if settings.recorded_periods() == 0 {
        return Err(Error::invalid(
            "--transient",
            settings.transient,
            "< --periods (a recorded period)",
        ));
    }
    Ok(())
}

/// Everything one trajectory's loop reports.
#[derive(Debug, Clone, Serialize)]
pub struct LoopResult {
    /// Per block, the profile at its start, and the end state last (`K + 1` entries).
    pub blocks: Vec<BlockReport>,
    /// The final state.
    pub state: LoopState,
    /// Largest relative difference of the fast from the exact stiffness found by the
    /// run-time checks (0 when none ran).
    pub fast_stiffness_max_relative_error: f64,
}

/// One trajectory through `spec.blocks` blocks on `backend` (the dynamic source) from the
/// unworn pair and `params`'s initial state. `wear_coefficient_m2_per_n` is `k_w`.
pub fn run_loop(
    lp: &WearLoop,
    spec: &LoopSpec,
    params: &TrajectoryParams,
    psi_rad: f64,
    settings: &IntegrationSettings,
    wear_coefficient_m2_per_n: f64,
    backend: &dyn Backend,
) -> Result<LoopResult> {
    check_params(params, settings)?;
    let k = check_blocks(spec.cycles, Some(spec.blocks), None)?;
    let dn = spec.cycles / k as f64;
    let mut state = lp.start([params.x0, params.v0]);
    let mut blocks = Vec::with_capacity(k + 1);
    let mut fast_err: f64 = 0.0;
    for b in 0..=k {
        let worn = lp.worn(&state)?;
        if spec.exact_every > 0 && b % spec.exact_every == 0 {
            fast_err = fast_err.max(lp.check_fast(&worn, 24));
            if fast_err > FAST_STIFFNESS_RELATIVE_BOUND {
                return Err(Error::Numerical(format!(
                    "dynamic wear: the fast stiffness differs from the exact one by {fast_err:e} \
                     (relative) at block {b}, beyond its bound {FAST_STIFFNESS_RELATIVE_BOUND:e}"
                )));
            }
        }
        let ev = lp.evaluate(
            &worn,
            &state,
            spec.source,
            params,
            psi_rad,
            settings,
            backend,
        )?;
        let shares = ev.shares;
        if let Some(f) = ev.final_state {
            state.start = f;
        }
        let report = ev.report;
        blocks.push(report);
        if b < k {
            lp.apply(&mut state, &shares, wear_coefficient_m2_per_n, dn, 1.0);
            state.cycles = (b + 1) as f64 * dn;
        }
    }
    // The last block lands on the run's cycles exactly.
    state.cycles = spec.cycles;
    if let Some(last) = blocks.last_mut() {
        last.cycles = spec.cycles;
    }
    Ok(LoopResult {
        blocks,
        state,
        fast_stiffness_max_relative_error: fast_err,
    })
}

/// One evaluation of the wear rate at a profile: the load shares at the wear nodes, the
/// figures of that profile, and (dynamic source) the dynamic state the solve ended in.
#[derive(Debug, Clone)]
pub struct Evaluation {
    /// Load share `F / F_n` at every wear node.
    pub shares: Vec<f64>,
    /// The figures of the profile.
    pub report: BlockReport,
    /// The final dynamic state `[x, v]` (`None` without dynamics).
    pub final_state: Option<[f64; 2]>,
}

impl WearLoop {
    /// The wear rate and figures of `state`'s profile (`worn`, from [`WearLoop::worn`]) with
    /// forces from `source`; the dynamics start from `state.start`.
    #[allow(clippy::too_many_arguments)]
    pub fn evaluate(
        &self,
        worn: &Worn,
        state: &LoopState,
        source: ForceSource,
        params: &TrajectoryParams,
        psi_rad: f64,
        settings: &IntegrationSettings,
        backend: &dyn Backend,
    ) -> Result<Evaluation> {
        let lp = self;
        let mut final_state = None;
        let contact = lp.contact(worn, lp.pair.normal_force_n)?;
        let mut report = lp.static_report(worn, state, &contact);
        let shares = match source {
            ForceSource::QuasiStatic => lp.quasi_static_shares(worn),
            ForceSource::Contact => lp.contact_shares(&contact),
            ForceSource::Dynamic => {
                let table = lp.table(worn, settings.steps_per_period)?;
                let p = TrajectoryParams {
                    x0: state.start[0],
                    v0: state.start[1],
                    ..*params
                };
                let problem = EnsembleProblem::single_of(
                    ModelKind::Pairwise,
                    settings.clone(),
                    psi_rad,
                    table,
                    p,
                );
                problem.validate()?;
                let sol = backend.solve(&problem, &|_| {})?;
                let f = lp.forces(&problem, &sol, 0)?;
                report.take_dynamics(&f);
                final_state = Some(f.final_state);
                lp.dynamic_shares(&f, params.load)
            }
        };
        Ok(Evaluation {
            shares,
            report,
            final_state,
        })
    }
}

impl WearLoop {
    /// The figures of `state`'s profile (`worn`) without dynamics: its STE from the static
    /// contact `contact` (under the normal force it was analysed at), its stiffness loss and
    /// largest depth; the class `quasi-static`, dynamic factor 1.
    pub fn static_report(
        &self,
        worn: &Worn,
        state: &LoopState,
        contact: &crate::contact::ContactAnalysis,
    ) -> BlockReport {
        let max_um = 1e6
            * state
                .driving_depth_m
                .iter()
                .chain(&state.driven_depth_m)
                .copied()
                .fold(0.0, f64::max);
        BlockReport {
            cycles: state.cycles,
            ste_peak_to_peak_um: 1e6 * contact.ste_peak_to_peak_m(),
            stiffness_reduction_percent: self.reduction_percent(worn),
            class: QUASI_STATIC.into(),
            period: None,
            lyapunov_per_period: None,
            dynamic_factor: 1.0,
            contact_loss_fraction: 0.0,
            back_contact_fraction: 0.0,
            max_wear_depth_um: max_um,
        }
    }
}

impl BlockReport {
    /// Take the dynamic figures of a solved block `f` (class, period, Lyapunov exponent,
    /// dynamic factor, contact-loss and back-contact fractions).
    pub fn take_dynamics(&mut self, f: &BlockForces) {
        self.class = f.class.map_or(QUASI_STATIC.into(), |c| c.to_string());
        self.period = f.period;
        self.lyapunov_per_period = f.lyapunov_per_period;
        self.dynamic_factor = f.dynamic_factor;
        self.contact_loss_fraction = f.contact_loss_fraction;
        self.back_contact_fraction = f.back_contact_fraction;
    }
}

/// One gear's profile in the outputs: roll angle and depth at the nodes.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GearProfile {
    /// Roll angle of the involute `rho / r_b` at each node, rad (ascending from the root).
    pub roll_angle_rad: Vec<f64>,
    /// Wear depth there, um.
    pub depth_um: Vec<f64>,
}

/// Both gears' profiles.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairProfiles {
    /// The driving gear.
    pub driving: GearProfile,
    /// The driven gear.
    pub driven: GearProfile,
}

/// The quasi-static and the dynamic profiles after the run, side by side.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Profiles {
    /// `gearwear wear`'s quasi-static load sharing, the same blocks.
    pub quasi_static: PairProfiles,
    /// The dynamic loop.
    pub dynamic: PairProfiles,
    /// The static loaded contact with the wear as separation (the `w_h -> 0` limit of the
    /// dynamics; it isolates the dynamic effect from the load-sharing model).
    pub static_contact: PairProfiles,
}

impl WearLoop {
    /// The profiles of `state` as roll angle and depth per gear.
    pub fn profiles(&self, state: &LoopState) -> PairProfiles {
        let w = tooth_wear(&self.pair, &self.wear_state(state, 0.0));
        let one = |g: &crate::gear::Gear, t: &ToothWear| GearProfile {
            roll_angle_rad: t.roll_m.iter().map(|r| r / g.base_radius_m).collect(),
            depth_um: t.depth_m.iter().map(|d| d * 1e6).collect(),
        };
        PairProfiles {
            driving: one(&self.pair.driving, &w[0]),
            driven: one(&self.pair.driven, &w[1]),
        }
    }
}

/// The final figures of one run, for the convergence comparison.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FinalFigures {
    /// Blocks.
    pub blocks: usize,
    /// Largest wear depth, um.
    pub max_wear_depth_um: f64,
    /// STE peak-to-peak, um.
    pub ste_peak_to_peak_um: f64,
    /// Mean-stiffness loss, %.
    pub stiffness_reduction_percent: f64,
    /// Class label of the final profile (`periodic-2`, `chaotic`).
    pub class: String,
    /// Dynamic factor of the final profile.
    pub dynamic_factor: f64,
}

impl FinalFigures {
    fn of(blocks: usize, r: &BlockReport) -> FinalFigures {
        FinalFigures {
            blocks,
            max_wear_depth_um: r.max_wear_depth_um,
            ste_peak_to_peak_um: r.ste_peak_to_peak_um,
            stiffness_reduction_percent: r.stiffness_reduction_percent,
            class: class_label(&r.class, r.period),
            dynamic_factor: r.dynamic_factor,
        }
    }
}

/// The class of a block without dynamics.
pub const QUASI_STATIC: &str = "quasi-static";

/// `periodic-n`, `chaotic`, ... or `quasi-static` (no dynamics).
pub fn class_label(class: &str, period: Option<u32>) -> String {
    match period {
        Some(n) if class == "periodic" => format!("periodic-{n}"),
        _ => class.to_string(),
    }
}

/// The result at `K` and at `2K` blocks: convergence in `dN`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct BlockConvergence {
    /// At `K` blocks.
    pub at_k: FinalFigures,
    /// At `2K` blocks.
    pub at_2k: FinalFigures,
    /// Largest depth difference between the two final profiles (both gears, every node), um.
    pub profile_max_difference_um: f64,
    /// That difference over the largest depth at `2K`.
    pub profile_relative_difference: f64,
    /// True when the final classes agree.
    pub class_unchanged: bool,
}

/// The parameters of a `wear --dynamic` run, as used.
#[derive(Debug, Clone, Serialize)]
pub struct DynamicParameters {
    /// Cycles of the run.
    pub cycles: f64,
    /// Blocks `K`.
    pub blocks: usize,
    /// Cycles per block `dN`.
    pub block_cycles: f64,
    /// Mean load `F_m`.
    pub load: f64,
    /// Damping ratio.
    pub damping: f64,
    /// Excitation factor `f_h`.
    pub fh: f64,
    /// Mesh frequency ratio `w_h`.
    pub omega: f64,
    /// Half backlash `b`.
    pub backlash: f64,
    /// Excitation phase, rad.
    pub psi_rad: f64,
    /// Initial state `[x0, v0]` of the first block.
    pub initial_state: [f64; 2],
    /// RK4 steps per mesh period `S`.
    pub steps_per_period: u32,
    /// Periods per block (transient included).
    pub periods: u32,
    /// Transient periods per block.
    pub transient: u32,
    /// Recorded periods the forces are averaged over.
    pub series_periods: u32,
    /// Stiffness grid `M` (positions per base pitch).
    pub samples_per_period: usize,
    /// The configured normal force `F_n = T / r_b1` that `F_m` stands for, N.
    pub normal_force_n: f64,
    /// The fast stiffness's stated relative bound.
    pub fast_stiffness_bound: f64,
    /// Its largest measured relative error in this run.
    pub fast_stiffness_max_relative_error: f64,
    /// Where the forces came from (`dynamic`).
    pub source: ForceSource,
}

impl DynamicParameters {
    /// The parameters of `spec`'s run on `lp` as used: `blocks` blocks (accepted steps of the
    /// adaptive loop), the recording `settings` ([`block_settings`]) and the largest measured
    /// fast-stiffness error `fast_err`.
    pub fn of(
        config: &Config,
        lp: &WearLoop,
        spec: &DynamicWearSpec,
        settings: &IntegrationSettings,
        blocks: usize,
        fast_err: f64,
    ) -> DynamicParameters {
        let p = &spec.params;
        DynamicParameters {
            cycles: spec.cycles,
            blocks,
            block_cycles: spec.cycles / blocks as f64,
            load: p.load,
            damping: p.damping,
            fh: p.fh,
            omega: p.omega,
            backlash: p.backlash,
            psi_rad: spec.psi_rad,
            initial_state: [p.x0, p.v0],
            steps_per_period: settings.steps_per_period,
            periods: settings.periods,
            transient: settings.transient,
            series_periods: settings.series_periods,
            samples_per_period: config.stiffness.samples_per_period,
            normal_force_n: lp.pair.normal_force_n,
            fast_stiffness_bound: FAST_STIFFNESS_RELATIVE_BOUND,
            fast_stiffness_max_relative_error: fast_err,
            source: ForceSource::Dynamic,
        }
    }
}

/// What `gearwear wear --dynamic` reports.
#[derive(Debug, Clone, Serialize)]
pub struct DynamicWearResult {
    /// Per block.
    pub blocks: Vec<BlockReport>,
    /// The quasi-static blocks (the same `K`; no dynamics).
    pub quasi_static_blocks: Vec<BlockReport>,
    /// The static-contact blocks (the same `K`; no dynamics).
    pub static_contact_blocks: Vec<BlockReport>,
    /// Profiles after the run.
    pub profiles: Profiles,
    /// `K` against `2K` blocks, when asked for.
    #[serde(skip_serializing_if = "Option::is_none")]
    pub convergence: Option<BlockConvergence>,
    /// `k_w`, m^2/N.
    pub wear_coefficient_m2_per_n: f64,
    /// The parameters.
    pub parameters: DynamicParameters,
    /// The adaptive controller's figures (absent for uniform blocks).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub adaptive: Option<adaptive::AdaptiveReport>,
}

/// What a `wear --dynamic` run needs.
#[derive(Debug, Clone)]
pub struct DynamicWearSpec {
    /// Cycles and blocks (the source is set per run).
    pub cycles: f64,
    /// Blocks `K`.
    pub blocks: usize,
    /// Check the fast stiffness every this many blocks (0: never).
    pub exact_every: usize,
    /// Trajectory parameters of the pair-wise model (`x0`, `v0`: the first block's start).
    pub params: TrajectoryParams,
    /// Excitation phase, rad.
    pub psi_rad: f64,
    /// Integration settings of each block (the recording is set by [`block_settings`]).
    pub settings: IntegrationSettings,
    /// Recorded periods the forces are averaged over (at most the recorded periods).
    pub series_periods: u32,
    /// Also run `2K` blocks (adaptive: the run at a quarter of the tolerance).
    pub check_convergence: bool,
    /// Adaptive block length (`None`: `blocks` uniform blocks, as before).
    pub adaptive: Option<adaptive::AdaptiveSpec>,
}

/// Run `gearwear wear --dynamic`: the dynamic loop, the quasi-static loop with the same blocks,
/// and with `check_convergence` the dynamic loop at `2K` blocks.
pub fn run(
    config: &Config,
    spec: &DynamicWearSpec,
    backend: &dyn Backend,
) -> Result<DynamicWearResult> {
    if let Some(a) = spec.adaptive {
        return adaptive::run(config, spec, a, backend);
    }
    let k = check_blocks(spec.cycles, Some(spec.blocks), None)?;
    let settings = block_settings(&spec.settings, spec.series_periods);
    check_params(&spec.params, &settings)?;
    let kw = config.wear.wear_coefficient_m2_per_n;
    let lp = WearLoop::new(config)?;
    let one = |blocks: usize, source: ForceSource| {
        run_loop(
            &lp,
            &LoopSpec {
                cycles: spec.cycles,
                blocks,
                source,
                exact_every: spec.exact_every,
            },
            &spec.params,
            spec.psi_rad,
            &settings,
            kw,
            backend,
        )
    };
    let dynamic = one(k, ForceSource::Dynamic)?;
    let quasi = one(k, ForceSource::QuasiStatic)?;
    let stat = one(k, ForceSource::Contact)?;
    let convergence = if spec.check_convergence {
        let k2 = k
            .checked_mul(2)
            .filter(|&v| v <= MAX_BLOCKS)
            .ok_or_else(|| {
                Error::invalid(
                    "--blocks",
                    k,
                    format!("<= {} with --check-convergence", MAX_BLOCKS / 2),
                )
            })?;
        let fine = one(k2, ForceSource::Dynamic)?;
        let (a, b) = (&dynamic.state, &fine.state);
        let diff = a
            .driving_depth_m
            .iter()
            .zip(&b.driving_depth_m)
            .chain(a.driven_depth_m.iter().zip(&b.driven_depth_m))
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max)
            * 1e6;
        let at_k = FinalFigures::of(k, dynamic.blocks.last().expect("K + 1 blocks"));
        let at_2k = FinalFigures::of(k2, fine.blocks.last().expect("2K + 1 blocks"));
        Some(BlockConvergence {
            class_unchanged: at_k.class == at_2k.class,
            profile_relative_difference: if at_2k.max_wear_depth_um > 0.0 {
                diff / at_2k.max_wear_depth_um
            } else {
                0.0
            },
            profile_max_difference_um: diff,
            at_k,
            at_2k,
        })
    } else {
        None
    };
    Ok(DynamicWearResult {
        profiles: Profiles {
            quasi_static: lp.profiles(&quasi.state),
            dynamic: lp.profiles(&dynamic.state),
            static_contact: lp.profiles(&stat.state),
        },
        convergence,
        wear_coefficient_m2_per_n: kw,
        parameters: DynamicParameters::of(
            config,
            &lp,
            spec,
            &settings,
            k,
            dynamic
                .fast_stiffness_max_relative_error
                .max(quasi.fast_stiffness_max_relative_error),
        ),
        blocks: dynamic.blocks,
        quasi_static_blocks: quasi.blocks,
        static_contact_blocks: stat.blocks,
        adaptive: None,
    })
}
