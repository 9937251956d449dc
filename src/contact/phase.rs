//! Per-pair stiffness and deviation over one mesh period: the phase data of the pair-wise
//! dynamic model (physics.md §9), where the mesh force is a sum over the pairs in contact,
//! each with its own stiffness and initial separation.

use crate::config::Config;
use crate::error::{Error, Result};
use crate::gear::backlash::reference_length_m;
use crate::gear::GearPair;
use crate::profile::{flank_deviations, separation_m};
use crate::stiffness::{mesh_curve, pair_stiffness_total, ToothWear};

/// Per-pair stiffness and deviation over one mesh period, for the pair-wise dynamic model.
///
/// One pair's path of contact, from its entry (`s = 0`) to its exit (`s = g = eps p_b`), is
/// tabulated on the stiffness grid `s_i = i p_b / M` plus a node at the exit `g`: the pair
/// stiffness normalised by the unworn mean mesh stiffness `K_m` (of the same `M`), and the
/// initial separation (the sum of both flanks' deviations: wear and modifications, m) divided
/// by the reference length `l` ([`reference_length_m`]). Slot `j` at mesh phase `y` is the pair
/// at `s = (y + j) p_b`. Between nodes the values are **linear in `s` within the pair's
/// contact interval**; outside it (`s >= g`) the slot is out of contact and gives `(0, 0)`, so
/// the jump where a pair leaves is kept exactly rather than smeared over a sample interval.
/// At the grid phases `y = i / M` the sum over slots is exactly the sampled mesh stiffness of
/// [`crate::stiffness::mesh_curve`].
#[derive(Debug, Clone)]
pub struct PairPhase {
    slots: usize,
    samples_per_period: usize,
    /// Grid nodes (`n_grid`) on the path; the exit node follows at index `n_grid`.
    n_grid: usize,
    /// Exit `g` in grid units (`g / (p_b / M)`).
    exit_t: f64,
    kbar: Vec<f64>,
    ebar: Vec<f64>,
    back_kbar: Vec<f64>,
    reference_length_m: f64,
    reference_mean_n_per_m: f64,
    /// The path's geometry for the friction arms: the driving gear's roll length at the start
    /// of contact, `T1T2`, the base radii, the base pitch (m).
    arms: FrictionGeometry,
}

/// The regularisation band `eps` of the friction force's sign, `sg = tanh(zeta / eps)` with
/// `zeta = u_s / (Omega_1 r_b1)` the nominal sliding velocity over the base-circle speed: the
/// sign is smooth through the pitch point over slide speeds of about 1 % of the base-circle
/// speed (docs/models.md, "The pair-wise model with sliding friction").
pub const FRICTION_SIGN_BAND: f64 = 0.01;

/// What [`PairPhase::friction_arms`] needs of the gear pair.
#[derive(Debug, Clone, Copy)]
struct FrictionGeometry {
    start_roll_m: f64,
    line_of_action_m: f64,
    base_radius_m: [f64; 2],
    base_pitch_m: f64,
}

impl PairPhase {
    /// Build from a config (geometry, modifications, measured profiles), optional wear profiles
    /// [driving, driven], and M samples per period.
    pub fn build(
        config: &Config,
        wear: Option<[&ToothWear; 2]>,
        samples_per_period: usize,
    ) -> Result<PairPhase> {
        if !(16..=16384).contains(&samples_per_period) {
            return Err(Error::invalid(
                "samples_per_period",
                samples_per_period,
                "integer in [16, 16384]",
            ));
        }
        let pair = GearPair::new(config)?;
        let panels = config.stiffness.quadrature_panels;
        let unworn = mesh_curve(&pair, samples_per_period, panels, None);
        let g = pair.contact_length_m;
        let mut back = unworn.pair_n_per_m.clone();
        back.push(pair_stiffness_total(&pair, g, None, panels));
        let worn = match wear {
            None => back.clone(),
            Some(w) => {
                let mut k = mesh_curve(&pair, samples_per_period, panels, Some(w)).pair_n_per_m;
                k.push(pair_stiffness_total(&pair, g, Some(w), panels));
                k
            }
        };
        Self::from_pair_stiffness(config, wear, samples_per_period, &back, &worn)
    }

    /// Build from pair stiffnesses computed elsewhere (the dynamic wear loop's fast worn
    /// stiffness, [`crate::wear::dynamic::WornStiffness`]): `unworn_n_per_m` and
    /// `worn_n_per_m` hold the pair stiffness (N/m) at every grid position `i p_b / M < g`
    /// and, last, at the exit `g`; `wear` gives the deviations. The same tables as
    /// [`PairPhase::build`] when the stiffnesses are the same.
    pub fn from_pair_stiffness(
        config: &Config,
        wear: Option<[&ToothWear; 2]>,
        samples_per_period: usize,
        unworn_n_per_m: &[f64],
        worn_n_per_m: &[f64],
    ) -> Result<PairPhase> {
        if !(16..=16384).contains(&samples_per_period) {
            return Err(Error::invalid(
                "samples_per_period",
                samples_per_period,
                "integer in [16, 16384]",
            ));
        }
        let pair = GearPair::new(config)?;
        let l = reference_length_m(config)?;
        let grid = crate::stiffness::ContactGrid::new(&pair, samples_per_period);
        let n = grid.positions_m.len();
        if unworn_n_per_m.len() != n + 1 || worn_n_per_m.len() != n + 1 {
            return Err(Error::Inconsistent(format!(
                "pair phase data: {} unworn and {} worn stiffnesses for {} grid positions and \
                 the exit",
                unworn_n_per_m.len(),
                worn_n_per_m.len(),
                n
            )));
        }
        let m = samples_per_period;
        let km = (0..m)
            .map(|i| grid.pairs_at(i).map(|j| unworn_n_per_m[j]).sum::<f64>())
            .sum::<f64>()
            / m as f64;
        let g = pair.contact_length_m;
        let back: Vec<f64> = unworn_n_per_m.iter().map(|k| k / km).collect();
        let mut kbar: Vec<f64> = worn_n_per_m.iter().map(|k| k / km).collect();
        let dev = flank_deviations(config, &pair, wear)?;
        let mut ebar: Vec<f64> = grid
            .positions_m
            .iter()
            .chain(std::iter::once(&g))
            .map(|&s| separation_m(&pair, &dev, s) / l)
            .collect();
        if let Some(bad) = kbar.iter().chain(&ebar).find(|v| !v.is_finite()) {
            return Err(Error::Numerical(format!(
                "pair phase data: non-finite value {bad}"
            )));
        }
        kbar.shrink_to_fit();
        ebar.shrink_to_fit();
        Ok(PairPhase {
            slots: pair.max_pairs(),
            samples_per_period,
            n_grid: grid.positions_m.len(),
            exit_t: g / grid.spacing_m,
            kbar,
            ebar,
            back_kbar: back,
            reference_length_m: l,
            reference_mean_n_per_m: km,
            arms: FrictionGeometry {
                start_roll_m: pair.driving.active_start_roll_m,
                line_of_action_m: pair.line_of_action_m,
                base_radius_m: [pair.driving.base_radius_m, pair.driven.base_radius_m],
                base_pitch_m: pair.base_pitch_m,
            },
        })
    }

    /// Number of pair slots (max pairs in contact: 3 for the study pair).
    pub fn slots(&self) -> usize {
        self.slots
    }

    /// Samples per mesh period `M` of the tables.
    pub fn samples_per_period(&self) -> usize {
        self.samples_per_period
    }

    /// The unworn mean mesh stiffness `K_m` the stiffnesses are divided by, N/m.
    pub fn reference_mean_n_per_m(&self) -> f64 {
        self.reference_mean_n_per_m
    }

    /// Grid node and fraction of slot `slot` at phase `y`, or `None` out of contact.
    fn locate(&self, slot: usize, y: f64) -> Option<(usize, f64)> {
        if slot >= self.slots || !y.is_finite() {
            return None;
        }
        let frac = y - y.floor();
        let mut t = (frac + slot as f64) * self.samples_per_period as f64;
        // Snap a phase that is a grid phase up to rounding onto the grid.
        let r = t.round();
        if (t - r).abs() <= 1e-9 {
            t = r;
        }
        if t >= self.exit_t {
            return None;
        }
        let i = (t.floor() as usize).min(self.n_grid - 1);
        let f = if i + 1 < self.n_grid {
            t - i as f64
        } else {
            (t - i as f64) / (self.exit_t - i as f64)
        };
        Some((i, f))
    }

    fn lerp(v: &[f64], i: usize, f: f64) -> f64 {
        if f == 0.0 {
            v[i]
        } else {
            v[i] + f * (v[i + 1] - v[i])
        }
    }

    /// Slot j at mesh phase y in [0,1): the pair at line-of-action position (y + j) p_b from the
    /// start of contact. Returns (kbar_j, ebar_j): pair stiffness divided by the UNWORN mean mesh
    /// stiffness K_m (as the existing worn kbar is normalised), and the initial separation divided by
    /// the reference length l. kbar_j = 0 (and ebar_j = 0) when that slot is out of contact.
    /// (A `y` outside `[0, 1)` is taken modulo 1.)
    pub fn eval(&self, slot: usize, y: f64) -> (f64, f64) {
        match self.locate(slot, y) {
            None => (0.0, 0.0),
            Some((i, f)) => (Self::lerp(&self.kbar, i, f), Self::lerp(&self.ebar, i, f)),
        }
    }

    /// The unworn, unmodified total normalised mesh stiffness at phase y (the back side's):
    /// the sum over the slots of the unworn pair curves, interpolated as [`PairPhase::eval`].
    pub fn back_kbar(&self, y: f64) -> f64 {
        (0..self.slots)
            .filter_map(|j| self.locate(j, y))
            .map(|(i, f)| Self::lerp(&self.back_kbar, i, f))
            .sum()
    }

    /// The reference length l used, m.
    pub fn reference_length_m(&self) -> f64 {
        self.reference_length_m
    }

    /// Slot `j`'s friction arms at mesh phase `y`, signed with the sliding velocity: `(sg
    /// X_1, sg X_2)`, `X_i = rho_i(s) / r_bi` the roll lengths (the moment arms of the friction
    /// force about the gear centres, physics.md §9) over the base radii at `s = (y + j) p_b`,
    /// `sg = tanh(zeta / eps)` the sign of the nominal sliding velocity `zeta = X_1 - X_2`
    /// (`u_s = Omega_1 rho_1 - Omega_2 rho_2` over `Omega_1 r_b1`; negative before the pitch
    /// point) regularised over [`FRICTION_SIGN_BAND`]. `(0, 0)` when the slot is out of contact
    /// (as [`PairPhase::eval`]).
    pub fn friction_arms(&self, slot: usize, y: f64) -> (f64, f64) {
        let (sg, x1, x2) = self.sign_and_arms(slot, y);
        (sg * x1, sg * x2)
    }

    /// Slot `j`'s regularised sign of the sliding velocity `sg = tanh(zeta / eps)` alone (the
    /// factor of [`PairPhase::friction_arms`]; the direction of the friction force across the
    /// line of action, for the planar model), 0 when the slot is out of contact.
    pub fn friction_sign(&self, slot: usize, y: f64) -> f64 {
        self.sign_and_arms(slot, y).0
    }

    /// `(sg, X_1, X_2)` of [`PairPhase::friction_arms`], all 0 out of contact.
    fn sign_and_arms(&self, slot: usize, y: f64) -> (f64, f64, f64) {
        if self.locate(slot, y).is_none() {
            return (0.0, 0.0, 0.0);
        }
        let g = &self.arms;
        let s = (y - y.floor() + slot as f64) * g.base_pitch_m;
        let rho1 = g.start_roll_m + s;
        let (x1, x2) = (
            rho1 / g.base_radius_m[0],
            (g.line_of_action_m - rho1) / g.base_radius_m[1],
        );
        (((x1 - x2) / FRICTION_SIGN_BAND).tanh(), x1, x2)
    }

    /// The mesh phase `y` in `[0, 1)` at which slot `slot` is at the pitch point, if it
    /// reaches it there (`s = (y + slot) p_b` the pitch point's position).
    pub fn pitch_phase(&self, slot: usize) -> Option<f64> {
        let g = &self.arms;
        let rho1p =
            g.line_of_action_m * g.base_radius_m[0] / (g.base_radius_m[0] + g.base_radius_m[1]);
        let y = (rho1p - g.start_roll_m) / g.base_pitch_m - slot as f64;
        (0.0..1.0).contains(&y).then_some(y)
    }
}

/// The separation each pair slot gains per um of tip relief on both gears, over one mesh
/// period: the `rbar_j` channels of the pair-wise model, which let every trajectory carry its
/// own tip relief amount (`TrajectoryParams::model_params`). The relief of a fixed start
/// diameter and shape is linear in its amount (ISO 21771: zero at the start diameter, the
/// amount at the tip circle), so the separation at amount `a` is `ebar_j + a rbar_j` exactly.
#[derive(Debug, Clone)]
pub struct UnitTipRelief {
    pair: GearPair,
    deviations: [crate::profile::FlankDeviation; 2],
    reference_length_m: f64,
    slots: usize,
}

impl UnitTipRelief {
    /// From the configured tip relief start diameters and shape of both gears (their amounts
    /// are replaced by 1 um). `None` when either gear has no tip relief start diameter.
    pub fn build(config: &Config) -> Result<Option<UnitTipRelief>> {
        let (m1, m2) = (
            &config.gear.driving.modification,
            &config.gear.driven.modification,
        );
        if m1.tip_relief_start_diameter_mm.is_none() || m2.tip_relief_start_diameter_mm.is_none() {
            return Ok(None);
        }
        let pair = GearPair::new(config)?;
        let unit = |m: &crate::config::ModificationConfig| crate::config::ModificationConfig {
            tip_relief_um: 1.0,
            root_relief_um: 0.0,
            root_relief_start_diameter_mm: None,
            measured_profile_csv: None,
            ..m.clone()
        };
        let deviations = [
            crate::profile::FlankDeviation::from_config("driving", &pair.driving, &unit(m1))?,
            crate::profile::FlankDeviation::from_config("driven", &pair.driven, &unit(m2))?,
        ];
        Ok(Some(UnitTipRelief {
            slots: pair.max_pairs(),
            reference_length_m: reference_length_m(config)?,
            pair,
            deviations,
        }))
    }

    /// `rbar_j` at mesh phase `y` (the separation per um of tip relief over `l`); 0 when slot
    /// `j` is out of contact.
    pub fn eval(&self, slot: usize, y: f64) -> f64 {
        let y = y.rem_euclid(1.0);
        let s = (y + slot as f64) * self.pair.base_pitch_m;
        if slot >= self.slots || s >= self.pair.contact_length_m {
            return 0.0;
        }
        separation_m(&self.pair, &self.deviations, s) / self.reference_length_m
    }
}
