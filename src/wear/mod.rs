//! Archard wear of both tooth profiles by single-point observation (physics.md §4), the worn
//! mesh stiffness, calibration of the wear coefficient, and a fast table over wear severity.
//!
//! A point of gear `i` at roll distance `rho_i` meets the mating flank once per revolution, at
//! line-of-action position `s`. During that pass the Hertzian strip of half width `a` crosses it
//! in the time `2a / u_i` (`u_i = omega_i rho_i` its rolling speed) while the surfaces slide at
//! `|u1 - u2|`, so the sliding distance is `s_i = 2 a |u1 - u2| / u_i`; with the mean pressure
//! `p = w / (2a)` (`w = F_pair / L`), Archard's law gives the depth per pass
//! `dh_i = k_w p s_i = k_w w |u1 - u2| / u_i`: the half width cancels. The pair's load
//! `F_pair` is its share of the normal force `T1 / r_b1` by the stiffnesses of the pairs in
//! contact at that instant (equal deflection). `|u1 - u2| = (omega1 + omega2) |s - s_pitch|`
//! vanishes at the pitch point: no wear there.
//!
//! **Cycles.** `N` counts load cycles of a driven-gear tooth (driven-gear revolutions, the
//! speed the study gives); a driving-gear tooth meets `N z2 / z1` passes in the same time.
//!
//! **Severity.** Every depth increment is `k_w dN` times a function of the current profile, so
//! the whole wear history, and the worn stiffness, depends on `k_w` and `N` only through the
//! product `k_w N` (m^2/N), for a given number of profile updates `K`; the speed does not
//! enter (the slide-to-roll ratio is geometric). [`severity`] is that product.

use crate::config::Config;
use crate::error::{check_non_negative, Error, Result};
use crate::gear::GearPair;
use crate::stiffness::{
    mesh_curve, pair_stiffness_total, MeshCurve, NormalisedStiffness, ToothWear,
};
use serde::Serialize;

pub mod adaptive_history;
pub mod control;
pub mod depth;
pub mod duty_cycle;
pub mod duty_cycle_csv;
pub mod dynamic;
pub mod law;
pub mod scenarios;
pub mod study;

pub use crate::contact::point::{contact_point, ContactPoint};
pub use depth::{calibrate_depth, depth_at_severity, DepthCalibration, DepthMeasure};
pub use study::{study_tables, StudyTables, Table2, Table2Row, Table3Row};

/// Wear severity `k_w N` (m^2/N): the single number the wear state depends on.
pub fn severity(wear_coefficient_m2_per_n: f64, cycles: f64) -> f64 {
    wear_coefficient_m2_per_n * cycles
}

/// Wear depth of both profiles on the points of the path of contact.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct WearState {
    /// Line-of-action positions of the nodes, ascending, m (the stiffness grid, the pitch point
    /// and the end of contact).
    pub positions_m: Vec<f64>,
    /// Depth on the driving gear at the point it touches at each position, m.
    pub driving_depth_m: Vec<f64>,
    /// Depth on the driven gear at the point it touches at each position, m.
    pub driven_depth_m: Vec<f64>,
    /// Severity `k_w N` reached, m^2/N.
    pub severity_m2_per_n: f64,
}

/// Where each extra node (not on the stiffness grid) sits.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Node {
    Grid(usize),
    Extra(f64),
}

/// One wear run on a gear pair: the profiles, advanced in severity with profile updates.
#[derive(Debug, Clone)]
pub struct WearRun {
    pair: GearPair,
    samples_per_period: usize,
    panels: usize,
    nodes: Vec<Node>,
    state: WearState,
    curve: MeshCurve,
    reference_mean_n_per_m: f64,
    worn_through: Option<String>,
    /// The `lambda` wear law (`None`: Archard, the constant `k_w`).
    law: Option<law::LambdaLaw>,
}

impl WearRun {
    /// Start an unworn run for the configured pair.
    pub fn new(config: &Config) -> Result<WearRun> {
        let pair = GearPair::new(config)?;
        let m = config.stiffness.samples_per_period;
        let panels = config.stiffness.quadrature_panels;
        let curve = mesh_curve(&pair, m, panels, None);
        let mut nodes: Vec<Node> = (0..curve.grid.positions_m.len()).map(Node::Grid).collect();
        let sp = pair.pitch_point_position_m();
        let pos = |n: &Node| match n {
            Node::Grid(k) => curve.grid.positions_m[*k],
            Node::Extra(s) => *s,
        };
        let ds = curve.grid.spacing_m;
        if !curve
            .grid
            .positions_m
            .iter()
            .any(|&s| (s - sp).abs() < 1e-9 * ds)
        {
            nodes.push(Node::Extra(sp));
        }
        nodes.push(Node::Extra(pair.contact_length_m));
        nodes.sort_by(|a, b| pos(a).total_cmp(&pos(b)));
        let positions: Vec<f64> = nodes.iter().map(pos).collect();
        let n = positions.len();
        let reference = curve.mean_n_per_m();
        Ok(WearRun {
            pair,
            samples_per_period: m,
            panels,
            nodes,
            state: WearState {
                positions_m: positions,
                driving_depth_m: vec![0.0; n],
                driven_depth_m: vec![0.0; n],
                severity_m2_per_n: 0.0,
            },
            curve,
            reference_mean_n_per_m: reference,
            worn_through: None,
            law: law::LambdaLaw::from_config(config)?,
        })
    }

    /// The gear pair.
    pub fn pair(&self) -> &GearPair {
        &self.pair
    }

    /// The current wear state.
    pub fn state(&self) -> &WearState {
        &self.state
    }

    /// The mesh curve of the current wear state.
    pub fn curve(&self) -> &MeshCurve {
        &self.curve
    }

    /// Unworn mean mesh stiffness `K_m0`, N/m.
    pub fn reference_mean_n_per_m(&self) -> f64 {
        self.reference_mean_n_per_m
    }

    /// The profiles of the current state as [`ToothWear`] `[driving, driven]`.
    pub fn tooth_wear(&self) -> [ToothWear; 2] {
        tooth_wear(&self.pair, &self.state)
    }

    /// Depth rates per unit severity (`d depth / d(k_w N)`, dimensionless m per m^2/N x N/m)
    /// at every node for the current profile: `[driving, driven]`.
    pub fn rates(&self) -> (Vec<f64>, Vec<f64>) {
        self.rates_for(&self.load_shares(), &self.pair, self.law.as_ref())
    }

    /// The load share of the pair at every node for the current profile (equal deflection of
    /// the pairs in contact: geometric, independent of the load and the speed).
    pub fn load_shares(&self) -> Vec<f64> {
        let p = &self.pair;
        let wear = self.tooth_wear();
        let w = [&wear[0], &wear[1]];
        let pb = p.base_pitch_m;
        let g = p.contact_length_m;
        self.nodes
            .iter()
            .map(|node| match *node {
                Node::Grid(k) => self.curve.load_share(k),
                Node::Extra(sx) => {
                    let own = pair_stiffness_total(p, sx, Some(w), self.panels);
                    let mut total = own;
                    for j in 1..=p.max_pairs() + 1 {
                        for sign in [-1.0, 1.0] {
                            let so = sx + sign * j as f64 * pb;
                            if so >= 0.0 && so < g {
                                total += pair_stiffness_total(p, so, Some(w), self.panels);
                            }
                        }
                    }
                    own / total
                }
            })
            .collect()
    }

    /// The depth rates per unit severity (as [`WearRun::rates`]) at the node load shares
    /// `shares` ([`WearRun::load_shares`]) for another load level of the same gears: `pair`
    /// gives the normal force and the speeds, `law` the wear law (`None`: Archard). A duty
    /// cycle's bins ([`duty_cycle`]) take the run's shares with their own pair and law.
    pub fn rates_for(
        &self,
        shares: &[f64],
        pair: &GearPair,
        law: Option<&law::LambdaLaw>,
    ) -> (Vec<f64>, Vec<f64>) {
        let p = pair;
        let mut r1 = Vec::with_capacity(self.nodes.len());
        let mut r2 = Vec::with_capacity(self.nodes.len());
        for (&share, &s) in shares.iter().zip(&self.state.positions_m) {
            let (mut a, mut b) = per_pass_depth(p, s, share);
            if let Some(law) = law {
                // The local wear coefficient: k(lambda) / k_w at this node (wear::law).
                let f = law.factor(p, s, share);
                (a, b) = (a * f, b * f);
            }
            r1.push(a * p.driven.teeth as f64 / p.driving.teeth as f64);
            r2.push(b);
        }
        (r1, r2)
    }

    /// Advance the severity by `d_severity` (m^2/N) in one profile update (explicit: the rates
    /// of the current profile, then the stiffness of the new one).
    pub fn step(&mut self, d_severity: f64) {
        if d_severity <= 0.0 {
            return;
        }
        let rates = self.rates();
        self.apply_rates(d_severity, &rates);
    }

    /// Advance the severity by `d_severity` (m^2/N) at the given depth rates `(driving,
    /// driven)` per unit severity (those of [`WearRun::rates`], or a combination of them: the
    /// adaptive run's Heun step), then recompute the stiffness of the new profile.
    pub fn apply_rates(&mut self, d_severity: f64, rates: &(Vec<f64>, Vec<f64>)) {
        if d_severity <= 0.0 {
            return;
        }
        let (r1, r2) = rates;
        for (d, r) in self.state.driving_depth_m.iter_mut().zip(r1) {
            *d += d_severity * r;
        }
        for (d, r) in self.state.driven_depth_m.iter_mut().zip(r2) {
            *d += d_severity * r;
        }
        self.state.severity_m2_per_n += d_severity;
        if self.worn_through.is_none() {
            self.worn_through = self.find_worn_through();
        }
        let wear = self.tooth_wear();
        self.curve = mesh_curve(
            &self.pair,
            self.samples_per_period,
            self.panels,
            Some([&wear[0], &wear[1]]),
        );
    }

    /// The first node (if any) where the wear has consumed the whole half thickness of a
    /// tooth, described for an error message.
    fn find_worn_through(&self) -> Option<String> {
        worn_through(&self.pair, &self.state)
    }

    /// Advance to severity `target` in steps of at most `max_step` (m^2/N).
    pub fn advance_to(&mut self, target: f64, max_step: f64) {
        let remaining = target - self.state.severity_m2_per_n;
        if remaining <= 0.0 {
            return;
        }
        let n = (remaining / max_step * (1.0 - 1e-12)).ceil().max(1.0) as usize;
        let h = remaining / n as f64;
        for _ in 0..n {
            self.step(h);
        }
        self.state.severity_m2_per_n = target;
    }

    /// The normalised stiffness of the current state (normalised by the unworn mean); an
    /// error once the wear has worn a tooth through (the model no longer applies).
    pub fn normalised(&self) -> Result<NormalisedStiffness> {
        if let Some(m) = &self.worn_through {
            return Err(Error::Numerical(m.clone()));
        }
        NormalisedStiffness::from_samples(&self.curve.mesh_n_per_m, self.reference_mean_n_per_m)
    }

    /// Reduction of the mean mesh stiffness, percent.
    pub fn reduction_percent(&self) -> f64 {
        100.0 * (1.0 - self.curve.mean_n_per_m() / self.reference_mean_n_per_m)
    }
}

/// The first node (if any) of `state` where the wear has consumed the whole half thickness of
/// a tooth of `pair`, described for an error message (the wear model no longer applies there).
pub fn worn_through(pair: &GearPair, state: &WearState) -> Option<String> {
    let p = pair;
    for (name, gear, depths, first) in [
        ("driving", &p.driving, &state.driving_depth_m, true),
        ("driven", &p.driven, &state.driven_depth_m, false),
    ] {
        let rb = gear.base_radius_m;
        let a2 = gear.half_tooth_angle_base_rad;
        for (&s, &d) in state.positions_m.iter().zip(depths) {
            let (r1, r2) = p.rolls_at(s);
            let rho = if first { r1 } else { r2 };
            let a = a2 - rho / rb;
            let h0 = rb * (a.sin() + (a2 - a) * a.cos());
            if d / a.cos() >= h0 {
                return Some(format!(
                    "the wear ({:.3} mm deep) has worn the {name} tooth through at radius \
                     {:.3} mm (half thickness {:.3} mm) by severity k_w N = {:.4e} m^2/N; \
                     reduce the cycles or the wear coefficient",
                    d * 1e3,
                    gear.radius_at_roll(rho) * 1e3,
                    h0 * 1e3,
                    state.severity_m2_per_n
                ));
            }
        }
    }
    None
}

/// Wear depth per unit `k_w` of one pass of each gear's point through line-of-action position
/// `s` when the pair carries the fraction `share` of the normal force:
/// `(w |u1 - u2| / u1, w |u1 - u2| / u2)` with `w = share F / L` (m^2/N x ... = m per m^2/N).
/// Their ratio is `u2 / u1`, the inverse ratio of the surface (rolling) speeds.
pub fn per_pass_depth(pair: &GearPair, s_m: f64, share: f64) -> (f64, f64) {
    let w = share * pair.normal_force_n / pair.face_width_m;
    let omega2 = pair.driven_speed_rad_s;
    let omega1 = pair.driving_speed_rad_s();
    let (rho1, rho2) = pair.rolls_at(s_m);
    let sliding = (omega1 + omega2) * (s_m - pair.pitch_point_position_m()).abs();
    let u1 = omega1 * rho1;
    let u2 = omega2 * rho2;
    (w * sliding / u1, w * sliding / u2)
}

/// The state's profiles as [`ToothWear`] `[driving, driven]`.
pub fn tooth_wear(pair: &GearPair, state: &WearState) -> [ToothWear; 2] {
    let sp = pair.pitch_point_position_m();
    // Kinks and steps of the depth: the pitch point (sliding changes sign) and the positions
    // where the number of pairs in contact, and so the load, jumps (s = j p_b, g - j p_b).
    // The piecewise-linear depth has its kinks at the nodes next to those positions.
    let mut marks = vec![sp];
    let (pb, g) = (pair.base_pitch_m, pair.contact_length_m);
    let pos = &state.positions_m;
    for j in 1..=pair.max_pairs() {
        for s in [j as f64 * pb, g - j as f64 * pb] {
            if s > 0.0 && s < g {
                let k = pos.partition_point(|&x| x < s);
                for kk in [k.saturating_sub(1), k, k + 1] {
                    if kk < pos.len() {
                        marks.push(pos[kk]);
                    }
                }
            }
        }
    }
    let b1: Vec<f64> = marks.iter().map(|&s| pair.rolls_at(s).0).collect();
    let b2: Vec<f64> = marks.iter().map(|&s| pair.rolls_at(s).1).collect();
    let r1: Vec<f64> = state
        .positions_m
        .iter()
        .map(|&s| pair.rolls_at(s).0)
        .collect();
    let mut r2: Vec<f64> = state
        .positions_m
        .iter()
        .map(|&s| pair.rolls_at(s).1)
        .collect();
    let mut d2 = state.driven_depth_m.clone();
    r2.reverse();
    d2.reverse();
    [
        ToothWear {
            roll_m: r1,
            depth_m: state.driving_depth_m.clone(),
            start_roll_m: pair.driving.active_start_roll_m,
            breaks_roll_m: b1,
        },
        ToothWear {
            roll_m: r2,
            depth_m: d2,
            start_roll_m: pair.driven.active_start_roll_m,
            breaks_roll_m: b2,
        },
    ]
}

/// Check a cycle count.
pub fn check_cycles(field: &str, cycles: f64) -> Result<f64> {
    check_non_negative(field, cycles)?;
    if cycles > 1e13 {
        return Err(Error::invalid(field, cycles, "[0, 1e13]"));
    }
    Ok(cycles)
}

/// The worn normalised stiffness after `cycles` at the configured wear coefficient (the exact
/// path: `config.wear.steps` profile updates, every `cycles / steps`).
pub fn worn(config: &Config, cycles: f64) -> Result<NormalisedStiffness> {
    check_cycles("cycles", cycles)?;
    worn_at_severity(
        config,
        severity(config.wear.wear_coefficient_m2_per_n, cycles),
    )
}

/// The worn normalised stiffness at severity `k_w N` with `config.wear.steps` updates.
pub fn worn_at_severity(config: &Config, severity_m2_per_n: f64) -> Result<NormalisedStiffness> {
    let mut run = WearRun::new(config)?;
    if severity_m2_per_n > 0.0 {
        let k = config.wear.steps.max(1);
        run.advance_to(severity_m2_per_n, severity_m2_per_n / k as f64);
    }
    run.normalised()
}

/// Reduction of the mean mesh stiffness (percent) at severity `k_w N`, `config.wear.steps`
/// updates.
pub fn reduction_at_severity(config: &Config, severity_m2_per_n: f64) -> Result<f64> {
    Ok(worn_at_severity(config, severity_m2_per_n)?.reduction_percent)
}

/// Result of a calibration.
#[derive(Debug, Clone, Copy, Serialize)]
pub struct Calibration {
    /// The wear coefficient found, m^2/N.
    pub wear_coefficient_m2_per_n: f64,
    /// The severity `k_w N` it gives at the target cycles, m^2/N.
    pub severity_m2_per_n: f64,
    /// The reduction reached, percent.
    pub reduction_percent: f64,
    /// Wear runs used.
    pub iterations: usize,
}

/// Find the wear coefficient that reduces the mean mesh stiffness by `target_percent` after
/// `cycles` (secant iteration on the severity, safeguarded by bisection; relative tolerance
/// 1e-7 on the reduction).
pub fn calibrate(config: &Config, target_percent: f64, cycles: f64) -> Result<Calibration> {
    if !(target_percent.is_finite() && target_percent > 0.0 && target_percent < 50.0) {
        return Err(Error::invalid(
            "--calibrate-reduction",
            target_percent,
            "(0, 50) percent",
        ));
    }
    check_cycles("--at", cycles)?;
    if cycles <= 0.0 {
        return Err(Error::invalid("--at", cycles, "> 0 cycles"));
    }
    let (s, value, iterations) = find_severity(
        |s| reduction_at_severity(config, s),
        target_percent,
        crate::config::CALIBRATED_WEAR_COEFFICIENT_M2_PER_N * cycles,
        "reduction",
        "%",
    )?;
    Ok(Calibration {
        wear_coefficient_m2_per_n: s / cycles,
        severity_m2_per_n: s,
        reduction_percent: value,
        iterations,
    })
}

/// Find the severity `s > 0` where the increasing function `f(s)` (with `f(0) = 0`) reaches
/// `target > 0`: expand a bracket from `s_init`, then an Illinois-safeguarded secant (regula
/// falsi) to a relative tolerance of 1e-7 on the value. Returns `(s, f(s), evaluations)`.
/// `what` and `unit` name the quantity in errors.
pub fn find_severity(
    f: impl Fn(f64) -> Result<f64>,
    target: f64,
    s_init: f64,
    what: &str,
    unit: &str,
) -> Result<(f64, f64, usize)> {
    let mut s_a = 0.0;
    let mut f_a = -target;
    let mut s_b = s_init;
    let mut f_b = f(s_b)? - target;
    let mut iterations = 1;
    let mut grow = 0;
    while f_b < 0.0 {
        s_a = s_b;
        f_a = f_b;
        s_b *= (target / (target + f_b)).clamp(1.5, 16.0);
        f_b = f(s_b)? - target;
        iterations += 1;
        grow += 1;
        if grow > 60 {
            return Err(Error::Numerical(format!(
                "calibration: a {what} of {target} {unit} is not reached (severity {s_b:.3e})"
            )));
        }
    }
    // Now f_a < 0 <= f_b. Illinois-safeguarded secant (regula falsi).
    let mut side = 0i32;
    for _ in 0..100 {
        let s = s_b - f_b * (s_b - s_a) / (f_b - f_a);
        let s = if s > s_a.min(s_b) && s < s_a.max(s_b) {
            s
        } else {
            0.5 * (s_a + s_b)
        };
        let fs = f(s)? - target;
        iterations += 1;
        if fs.abs() <= 1e-7 * target {
            return Ok((s, fs + target, iterations));
        }
        if fs < 0.0 {
            s_a = s;
            f_a = fs;
            if side == -1 {
                f_b *= 0.5;
            }
            side = -1;
        } else {
            s_b = s;
            f_b = fs;
            if side == 1 {
                f_a *= 0.5;
            }
            side = 1;
        }
    }
    Err(Error::Numerical(
        "calibration did not converge in 100 iterations".into(),
    ))
}

/// Fast path for Monte Carlo: normalised stiffness tabulated over wear severity `k_w N` and
/// interpolated linearly (sample by sample) between levels.
///
/// Built from one wear run from 0 to `max_severity` with snapshots at `2 (levels - 1) + 1`
/// equally spaced severities; the even snapshots are the table, the odd ones (midpoints)
/// measure the interpolation error. The profile-update step is at most
/// `max_severity / config.wear.steps`, no coarser than the exact path ([`worn`]) at the largest
/// severity. [`WearStiffnessTable::max_error`] is the largest `|kbar|` difference found between
/// the table and (a) the midpoint snapshots and (b) the exact path at the largest severity, so
/// it covers both the interpolation and the different update steps.
#[derive(Debug, Clone, Serialize)]
pub struct WearStiffnessTable {
    severities_m2_per_n: Vec<f64>,
    states: Vec<NormalisedStiffness>,
    max_error: f64,
    max_severity: f64,
}

impl WearStiffnessTable {
    /// Build the table with `levels >= 2` levels on `[0, max_severity]` (m^2/N).
    pub fn build(config: &Config, max_severity: f64, levels: usize) -> Result<Self> {
        check_non_negative("max_severity", max_severity)?;
        if max_severity <= 0.0 {
            return Err(Error::invalid("max_severity", max_severity, "> 0 m^2/N"));
        }
        if !(2..=4096).contains(&levels) {
            return Err(Error::invalid("levels", levels, "integer in [2, 4096]"));
        }
        let half = 2 * (levels - 1);
        let exact_step = max_severity / config.wear.steps.max(1) as f64;
        let sub = ((max_severity / half as f64) / exact_step).ceil().max(1.0) as usize;
        let h = max_severity / (half * sub) as f64;
        let mut run = WearRun::new(config)?;
        let mut snaps = vec![run.normalised()?];
        for _ in 1..=half {
            for _ in 0..sub {
                run.step(h);
            }
            snaps.push(run.normalised()?);
        }
        let severities: Vec<f64> = (0..levels)
            .map(|i| max_severity * i as f64 / (levels - 1) as f64)
            .collect();
        let states: Vec<NormalisedStiffness> = snaps.iter().step_by(2).cloned().collect();
        let mut table = WearStiffnessTable {
            severities_m2_per_n: severities,
            states,
            max_error: 0.0,
            max_severity,
        };
        let mut err: f64 = 0.0;
        for (j, mid) in snaps.iter().enumerate().skip(1).step_by(2) {
            let s = max_severity * j as f64 / half as f64;
            let t = table.at(s)?;
            err = err.max(max_abs_diff(&t.kbar_samples, &mid.kbar_samples));
        }
        let exact = worn_at_severity(config, max_severity)?;
        err = err.max(max_abs_diff(
            &table.states[levels - 1].kbar_samples,
            &exact.kbar_samples,
        ));
        table.max_error = err;
        Ok(table)
    }

    /// The normalised stiffness at `severity` (m^2/N), linearly interpolated between levels;
    /// an error outside `[0, max_severity]`.
    pub fn at(&self, severity: f64) -> Result<NormalisedStiffness> {
        if !(severity.is_finite()
            && severity >= 0.0
            && severity <= self.max_severity * (1.0 + 1e-12))
        {
            return Err(Error::invalid(
                "wear severity (k_w N)",
                severity,
                format!("[0, {:e}] m^2/N (the table's range)", self.max_severity),
            ));
        }
        let n = self.states.len();
        let x = (severity / self.max_severity * (n - 1) as f64).clamp(0.0, (n - 1) as f64);
        let i = (x.floor() as usize).min(n - 2);
        let t = x - i as f64;
        let (a, b) = (&self.states[i], &self.states[i + 1]);
        Ok(NormalisedStiffness {
            kbar_samples: a
                .kbar_samples
                .iter()
                .zip(&b.kbar_samples)
                .map(|(u, v)| u + t * (v - u))
                .collect(),
            reference_mean_n_per_m: a.reference_mean_n_per_m,
            reduction_percent: a.reduction_percent
                + t * (b.reduction_percent - a.reduction_percent),
        })
    }

    /// The stated interpolation error: the largest `|kbar|` difference measured at build time
    /// (see the type's documentation).
    pub fn max_error(&self) -> f64 {
        self.max_error
    }

    /// The largest severity the table covers, m^2/N.
    pub fn max_severity(&self) -> f64 {
        self.max_severity
    }

    /// The table's severity levels, m^2/N.
    pub fn severities(&self) -> &[f64] {
        &self.severities_m2_per_n
    }

    /// The stiffness at each level.
    pub fn levels(&self) -> &[NormalisedStiffness] {
        &self.states
    }
}

fn max_abs_diff(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

/// One reported point of a wear run.
#[derive(Debug, Clone, Serialize)]
pub struct WearSnapshot {
    /// Cycles (driven-gear load cycles).
    pub cycles: f64,
    /// The profiles.
    pub state: WearState,
    /// The worn normalised stiffness.
    pub stiffness: NormalisedStiffness,
}

/// A wear run over `cycles` with reports.
#[derive(Debug, Clone, Serialize)]
pub struct WearHistory {
    /// Wear coefficient used, m^2/N.
    pub wear_coefficient_m2_per_n: f64,
    /// Snapshots at the requested cycle counts (ascending, the final count included).
    pub snapshots: Vec<WearSnapshot>,
    /// `(cycles, reduction percent)` after every profile update, from 0.
    pub reduction_history: Vec<(f64, f64)>,
    /// The step control of an adaptive run ([`adaptive_history::run_history_adaptive`];
    /// `None`: uniform updates).
    #[serde(skip_serializing_if = "Option::is_none")]
    pub control: Option<adaptive_history::QuasiStaticControl>,
}

/// The report points of a run over `cycles`: `report_at` checked (each in `[0, cycles]`), with
/// `cycles`, ascending, without repeats.
pub(crate) fn report_points(report_at: &[f64], cycles: f64) -> Result<Vec<f64>> {
    let mut points: Vec<f64> = Vec::new();
    for &r in report_at {
        if !(r.is_finite() && r >= 0.0 && r <= cycles) {
            return Err(Error::invalid(
                "--report-at",
                r,
                format!("cycle counts in [0, --cycles = {cycles:e}]"),
            ));
        }
        points.push(r);
    }
    points.push(cycles);
    points.sort_by(|a, b| a.total_cmp(b));
    points.dedup();
    Ok(points)
}

/// Run the wear model to `cycles` with `steps` profile updates (every `cycles / steps`), at
/// the configured wear coefficient, reporting at each of `report_at` (each in `[0, cycles]`;
/// `cycles` itself is always reported). A report point between two updates gets a shorter
/// step to land on it.
pub fn run_history(
    config: &Config,
    cycles: f64,
    steps: usize,
    report_at: &[f64],
) -> Result<WearHistory> {
    check_cycles("--cycles", cycles)?;
    if steps == 0 || steps > 100_000 {
        return Err(Error::invalid("--steps", steps, "integer in [1, 100000]"));
    }
    let points = report_points(report_at, cycles)?;
    let kw = config.wear.wear_coefficient_m2_per_n;
    let mut run = WearRun::new(config)?;
    let dn = cycles / steps as f64;
    let mut history = vec![(0.0, 0.0)];
    let mut snapshots = Vec::new();
    let snap = |r: &WearRun, n: f64| -> Result<WearSnapshot> {
        Ok(WearSnapshot {
            cycles: n,
            state: r.state().clone(),
            stiffness: r.normalised()?,
        })
    };
    // The main path takes exactly `steps` equal updates (the same path as [`worn`]); a report
    // point between two updates is reached by a partial update of a copy, so it does not
    // perturb the main path.
    let mut pi = 0;
    while pi < points.len() && points[pi] <= 0.0 {
        snapshots.push(snap(&run, points[pi])?);
        pi += 1;
    }
    if cycles > 0.0 {
        for step in 1..=steps {
            let n_prev = (step - 1) as f64 * dn;
            let n_next = if step == steps {
                cycles
            } else {
                step as f64 * dn
            };
            while pi < points.len() && points[pi] < n_next * (1.0 - 1e-12) {
                let mut side = run.clone();
                side.step(kw * (points[pi] - n_prev));
                snapshots.push(snap(&side, points[pi])?);
                pi += 1;
            }
            run.step(kw * dn);
            history.push((n_next, run.reduction_percent()));
            while pi < points.len() && points[pi] <= n_next * (1.0 + 1e-12) {
                snapshots.push(snap(&run, points[pi])?);
                pi += 1;
            }
        }
    }
    if kw == 0.0 {
        for h in history.iter_mut() {
            h.1 = 0.0;
        }
    }
    Ok(WearHistory {
        wear_coefficient_m2_per_n: kw,
        snapshots,
        reduction_history: history,
        control: None,
    })
}

/// The study's Table 3: `(cycles, reduction of the total mesh stiffness in percent)`.
pub const STUDY_TABLE3: [(f64, f64); 4] = [(0.0, 0.0), (2e6, 0.23), (6e6, 0.72), (1e7, 1.26)];

/// The cycle count the study's text gives for Table 2 ("after N = 10^6 cycles").
pub const STUDY_TABLE2_CYCLES: f64 = 1e6;

/// The study's Table 2: `(pressure angle rad, driving depth um, driven depth um)`.
pub const STUDY_TABLE2: [(f64, f64, f64); 8] = [
    (0.10, 65.2, 58.7),
    (0.15, 42.1, 38.9),
    (0.20, 25.3, 24.1),
    (0.25, 18.7, 17.5),
    (0.30, 22.4, 21.8),
    (0.35, 35.6, 33.2),
    (0.40, 52.9, 49.4),
    (0.45, 70.1, 66.3),
];

/// Reduction of the mean mesh stiffness (percent) that given worn profiles `[driving,
/// driven]` produce in this model (used to test the study's Table 2 against its Table 3).
pub fn reduction_for_profiles(config: &Config, wear: [&ToothWear; 2]) -> Result<f64> {
    let pair = GearPair::new(config)?;
    let m = config.stiffness.samples_per_period;
    let p = config.stiffness.quadrature_panels;
    let unworn = mesh_curve(&pair, m, p, None).mean_n_per_m();
    let worn = mesh_curve(&pair, m, p, Some(wear)).mean_n_per_m();
    Ok(100.0 * (1.0 - worn / unworn))
}

/// The study's Table 2 as worn profiles of this pair `[driving, driven]`: depth against
/// profile pressure angle, linear between the table's angles and constant beyond its ends
/// (up to the tip; zero below the start of the active profile).
pub fn study_table2_profiles(pair: &GearPair) -> [ToothWear; 2] {
    let make = |g: &crate::gear::Gear, col: usize| ToothWear {
        roll_m: STUDY_TABLE2
            .iter()
            .map(|r| g.base_radius_m * r.0.tan())
            .collect(),
        depth_m: STUDY_TABLE2
            .iter()
            .map(|r| if col == 0 { r.1 } else { r.2 } * 1e-6)
            .collect(),
        start_roll_m: g.active_start_roll_m,
        breaks_roll_m: STUDY_TABLE2
            .iter()
            .map(|r| g.base_radius_m * r.0.tan())
            .collect(),
    };
    [make(&pair.driving, 0), make(&pair.driven, 1)]
}
