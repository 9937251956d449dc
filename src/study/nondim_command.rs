//! `gearwear nondim` as one library call: physical gear-pair data (the configuration, with the
//! flags' overrides) to the model's nondimensional parameters (physics.md §5; Kahraman & Singh
//! 1990), its JSON and its text.

use crate::config::Config;
use crate::dynamics::nondim::{
    from_gear_pair, InertiaModel, NondimOptions, NondimReport, ReferenceLength,
    STEEL_DENSITY_KG_PER_M3,
};
use crate::error::{check_non_negative, check_positive, check_range, Error, Result};
use crate::gear::{backlash, GearPair};
use std::fmt::Write as _;

/// The largest length a flag accepts, um: far beyond any gear (a 10 mm backlash), so that every
/// derived figure stays finite.
const MAX_LENGTH_UM: f64 = 1e4;

/// The inputs of `gearwear nondim`, as its flags give them (`None`: the configuration's).
#[derive(Debug, Clone)]
pub struct NondimInputs {
    /// `--backlash-um` along the line of action.
    pub backlash_um: Option<f64>,
    /// `--damping`, the damping ratio.
    pub damping: f64,
    /// `--reference-length-um` (default: the configuration's, or half of `--backlash-um`).
    pub reference_length_um: Option<f64>,
    /// `--error-amplitude-um` of the transmission error (gives `f_h`).
    pub error_amplitude_um: Option<f64>,
    /// `--torque-nm` on the driving gear.
    pub torque_nm: Option<f64>,
    /// `--driven-speed-rpm`.
    pub driven_speed_rpm: Option<f64>,
    /// `--density-kg-m3` of the gear bodies.
    pub density_kg_m3: f64,
    /// `--inertia`, the body model.
    pub inertia: InertiaModel,
    /// `--mean-stiffness-n-per-m` (default: the potential-energy method, unworn).
    pub mean_stiffness_n_per_m: Option<f64>,
}

/// The result: the nondimensional report and what its text names beside it.
#[derive(Debug, Clone)]
pub struct NondimRun {
    /// The inputs.
    pub inputs: NondimInputs,
    /// The configuration with the torque and speed overrides.
    pub config: Config,
    /// The report.
    pub report: NondimReport,
    /// Where `K_m` came from.
    pub k_source: &'static str,
    /// The backlash used, m.
    pub backlash_m: f64,
    /// The configuration's backlash, m.
    pub configured_backlash_m: f64,
    /// The configuration's reference length, m.
    pub configured_l_m: f64,
}

fn not_finite(at: &str) -> Error {
    Error::Numerical(format!(
        "nondim: `{at}` is not finite; check the inputs' magnitudes"
    ))
}

fn json_err(e: serde_json::Error) -> Error {
    Error::Numerical(format!("nondim JSON: {e}"))
}

/// The keys left out of the JSON when not computed (gearwear's JSON holds no `null`).
fn drop_absent(v: &mut serde_json::Value, keys: &[&str]) {
    match v {
        serde_json::Value::Object(m) => {
            m.retain(|k, x| !(x.is_null() && keys.contains(&k.as_str())));
            m.values_mut().for_each(|x| drop_absent(x, keys));
        }
        serde_json::Value::Array(a) => a.iter_mut().for_each(|x| drop_absent(x, keys)),
        _ => {}
    }
}

impl NondimInputs {
    /// Check every flag's range, naming it and its units.
    pub fn check(&self) -> Result<()> {
        if let Some(b) = self.backlash_um {
            check_non_negative("--backlash-um", b)?;
            check_range("--backlash-um", b, 0.0, MAX_LENGTH_UM)?;
        }
        check_range("--damping", self.damping, 0.0, 10.0)?;
        check_range("--density-kg-m3", self.density_kg_m3, 1.0, 1e5)?;
        if let Some(l) = self.reference_length_um {
            check_positive("--reference-length-um", l)?;
            check_range("--reference-length-um", l, 1e-6, MAX_LENGTH_UM)?;
        }
        if let Some(e) = self.error_amplitude_um {
            check_non_negative("--error-amplitude-um", e)?;
            check_range("--error-amplitude-um", e, 0.0, MAX_LENGTH_UM)?;
        }
        if let Some(k) = self.mean_stiffness_n_per_m {
            check_positive("--mean-stiffness-n-per-m", k)?;
            check_range("--mean-stiffness-n-per-m", k, 1.0, 1e12)?;
        }
        if let Some(t) = self.torque_nm {
            check_range("--torque-nm", t, 1e-6, 1e7)?;
        }
        if let Some(n) = self.driven_speed_rpm {
            check_range("--driven-speed-rpm", n, 1e-6, 1e6)?;
        }
        if self.reference_length_um.is_none() && self.backlash_um == Some(0.0) {
            return Err(Error::invalid(
                "--backlash-um",
                0,
                "> 0, or give a --reference-length-um with it (the default l is half the backlash)",
            ));
        }
        Ok(())
    }

    /// Check every input (errors name the flag and its units), then compute; a figure that is
    /// not finite (an extreme input) is an error.
    pub fn run(&self, mut config: Config) -> Result<NondimRun> {
        self.check()?;
        if let Some(t) = self.torque_nm {
            config.operating.torque_nm = t;
        }
        if let Some(n) = self.driven_speed_rpm {
            config.operating.driven_speed_rpm = n;
        }
        let pair = GearPair::new(&config)?;
        let (k_m, k_source) = match self.mean_stiffness_n_per_m {
            Some(k) => (k, "given"),
            None => (
                crate::stiffness::unworn(&config)?.reference_mean_n_per_m,
                "potential-energy method, unworn",
            ),
        };
        let um = 1e-6;
        // The reference length gearwear's models use for this configuration (explicit since the
        // contact model: deviations are divided by it).
        let configured_backlash_m = backlash::backlash_m(&config, &pair);
        let configured_l_m = backlash::reference_length_m(&config)?;
        let backlash_m = self.backlash_um.map_or(configured_backlash_m, |b| b * um);
        let options = NondimOptions {
            backlash_m,
            damping_ratio: self.damping,
            reference: match (self.reference_length_um, self.backlash_um) {
                (Some(l), _) => ReferenceLength::Metres(l * um),
                (None, Some(_)) => ReferenceLength::HalfBacklash,
                (None, None) => ReferenceLength::Metres(configured_l_m),
            },
            error_amplitude_m: self.error_amplitude_um.map(|e| e * um),
            density_kg_per_m3: self.density_kg_m3,
            inertia: self.inertia,
        };
        let r = from_gear_pair(&pair, k_m, &options)?;
        let run = NondimRun {
            inputs: self.clone(),
            config,
            report: r,
            k_source,
            backlash_m,
            configured_backlash_m,
            configured_l_m,
        };
        run.json()?;
        Ok(run)
    }
}

impl NondimRun {
    /// The JSON of `--json`: the report without the values not computed (no
    /// `--error-amplitude-um`: no `f_h`) and the configuration's backlash and reference length.
    pub fn json(&self) -> Result<serde_json::Value> {
        let r = &self.report;
        let config = &self.config;
        // JSON from gearwear never holds `null`: the values not computed (no
        // --error-amplitude-um: no f_h) are left out, and any other null (a non-finite figure)
        // is an error rather than a silent gap.
        let mut v = serde_json::to_value(r).map_err(json_err)?;
        drop_absent(&mut v, &["error_amplitude_m", "fh"]);
        if let Some(o) = v.as_object_mut() {
            o.insert(
                "configured_backlash_m".into(),
                serde_json::json!(self.configured_backlash_m),
            );
            o.insert(
                "configured_backlash_source".into(),
                serde_json::json!(backlash::backlash_source(config)),
            );
            o.insert(
                "configured_reference_length_m".into(),
                serde_json::json!(self.configured_l_m),
            );
        }
        if let Some(at) = crate::io::atomic::find_null(&v, String::new()) {
            return Err(not_finite(&at));
        }
        Ok(v)
    }

    /// The text `gearwear nondim` prints.
    pub fn text(&self) -> String {
        let r = &self.report;
        let um = 1e-6;
        let mut t = String::new();
        let s = &r.system;
        let n = &r.nondimensional;
        let _ = writeln!(
            t,
            "Physical to nondimensional (physics.md §5; Kahraman & Singh 1990)"
        );
        let _ = writeln!(t, "Inputs");
        let _ = writeln!(
            t,
            "  torque on driving gear        {:.3} N m   driven speed {:.1} rpm",
            self.config.operating.torque_nm, r.driven_speed_rpm
        );
        let _ = writeln!(
            t,
            "  backlash (line of action)     {:.3} µm (half: {:.3} µm)",
            self.backlash_m / um,
            s.half_backlash_m / um
        );
        let _ = writeln!(t, "  damping ratio xi              {}", self.inputs.damping);
        let _ = writeln!(
            t,
            "  bodies                        {} model, density {} kg/m^3{}",
            self.inputs.inertia,
            self.inputs.density_kg_m3,
            if self.inputs.density_kg_m3 == STEEL_DENSITY_KG_PER_M3 {
                " (steel, assumed: the configuration gives no density)"
            } else {
                ""
            }
        );
        let mm = |v: f64| v * 1e3;
        for (name, i) in [("driving", 0), ("driven", 1)] {
            let _ = writeln!(
                t,
                "  {name:<8} radii {:.3}..{:.3} mm  I = {:.4e} kg m^2  r_b = {:.3} mm",
                mm(r.body_radii_m[i][0]),
                mm(r.body_radii_m[i][1]),
                r.inertia_kg_m2[i],
                mm(r.base_radius_m[i])
            );
        }
        let _ = writeln!(t, "Lumped system on the line of action");
        let _ = writeln!(
            t,
            "  K_m  mean mesh stiffness      {:.4e} N/m ({})",
            s.mean_stiffness_n_per_m, self.k_source
        );
        let _ = writeln!(
            t,
            "  m_e  equivalent mass          {:.5} kg  (I1 I2 / (I1 r_b2^2 + I2 r_b1^2))",
            s.equivalent_mass_kg
        );
        let _ = writeln!(
            t,
            "  F    normal force             {:.3} N  (T / r_b1)",
            s.normal_force_n
        );
        let _ = writeln!(
            t,
            "  omega_n = sqrt(K_m / m_e)     {:.2} rad/s ({:.2} Hz)",
            n.omega_n_rad_s,
            n.omega_n_rad_s / std::f64::consts::TAU
        );
        let _ = writeln!(
            t,
            "  omega_h = z2 Omega2           {:.2} rad/s ({:.2} Hz)",
            n.omega_h_rad_s, r.mesh_frequency_hz
        );
        let _ = writeln!(
            t,
            "  c = 2 xi sqrt(K_m m_e)        {:.4} N s/m",
            n.damping_n_s_per_m
        );
        let _ = writeln!(
            t,
            "  static deflection F / K_m     {:.4} µm",
            n.static_deflection_m / um
        );
        let _ = writeln!(t, "Nondimensional (tau = omega_n t, x = e / l)");
        let _ = writeln!(
            t,
            "  l    reference length         {:.4} µm",
            n.reference_length_m / um
        );
        let _ = writeln!(
            t,
            "       of the configuration     {:.4} µm (= (backlash / 2) / b with {:.3} µm of backlash, \
             {}, and b = {})",
            self.configured_l_m / um,
            self.configured_backlash_m / um,
            backlash::backlash_source(&self.config),
            self.config.dynamics.backlash
        );
        let _ = writeln!(t, "  w_h  = omega_h / omega_n      {:.6}", n.w_h);
        let _ = writeln!(t, "  F_m  = F / (K_m l)            {:.6}", n.load);
        let _ = writeln!(t, "  b    = b_phys / l             {:.6}", n.backlash);
        let _ = writeln!(t, "  xi                            {:.6}", n.damping);
        let _ = match n.fh {
            Some(fh) => writeln!(t, "  f_h  = e_h / l                {fh:.6}"),
            None => writeln!(t, "  f_h  not computed (give --error-amplitude-um)"),
        };
        let _ = writeln!(t, "  1 unit of tau                 {:.4e} s", n.time_unit_s);
        let _ = writeln!(
            t,
            "  w_h = 1 at a driven speed of  {:.1} rpm",
            r.driven_speed_for_unit_w_h_rpm
        );
        t
    }
}
