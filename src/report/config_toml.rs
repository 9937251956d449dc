//! The configuration as commented TOML (what `gearwear config` prints): every field with its
//! value and a comment, examples and the backlash rule computed from the configured pair. It
//! lives with the writers, not in `config/` (plain data), because it reads the geometry and the
//! lubrication's own keys.

use crate::config::dynamics::StiffnessRepresentation;
use crate::config::mdof::MdofConfig;
use crate::config::{
    toml_float, Config, DutyCycleConfig, GearConfig, ModificationConfig, MAX_TEETH, MIN_TEETH,
};
use serde::Serialize;

impl Config {
    /// The configuration as commented TOML: every field with its value and a comment (what
    /// `gearwear config` prints). Parses back to `self`.
    pub fn to_commented_toml(&self) -> String {
        let g = &self.gear;
        let d = &self.dynamics;
        let num = |v: f64| toml_float(v);
        // Example start diameters for the commented-out relief fields: 75 % (tip) and 25 %
        // (root) of the active profile's roll length of the configured pair.
        let pair = crate::gear::GearPair::new(self).ok();
        let examples = |name: &str| -> [String; 2] {
            pair.as_ref()
                .map(|p| {
                    let g = if name == "driving" {
                        &p.driving
                    } else {
                        &p.driven
                    };
                    let (a, b) = (g.active_start_roll_m, g.active_end_roll_m);
                    let d = |f: f64| format!("{:.3}", 2e3 * g.radius_at_roll(a + f * (b - a)));
                    [d(0.75), d(0.25)]
                })
                .unwrap_or_else(|| ["100.0".into(), "90.0".into()])
        };
        let gear_block = |name: &str, gc: &GearConfig, what: &str| {
            format!(
                "[gear.{name}]\n\
                 # {what}\n\
                 # Number of teeth (integer, {MIN_TEETH}..{MAX_TEETH}).\n\
                 teeth = {}\n\
                 # Profile shift coefficient x (in modules, -1.5..1.5).\n\
                 profile_shift = {}\n\
                 # Addendum coefficient ha* (HCR teeth: > 1; study 1.35).\n\
                 addendum_coefficient = {}\n\
                 # Dedendum coefficient hf* (study: not given; ha* + 0.25 clearance).\n\
                 dedendum_coefficient = {}\n\
                 # Bore (shaft) radius, mm: inner rim radius for Sainsot's fillet foundation.\n\
                 bore_radius_mm = {}\n{}\n{}",
                gc.teeth,
                num(gc.profile_shift),
                num(gc.addendum_coefficient),
                num(gc.dedendum_coefficient),
                num(gc.bore_radius_mm),
                crate::lubrication::gear_extra_toml(gc),
                modification_block(name, &gc.modification, examples(name)),
            )
        };
        let stiffness_repr = match d.stiffness {
            StiffnessRepresentation::Fourier => "fourier",
            StiffnessRepresentation::Exact => "exact",
        };
        let mut s = String::new();
        s.push_str(
            "# gearwear configuration. Every field is optional; the defaults are the study's\n\
             # Table 1 (Dynamic Analysis of High Contact Ratio Spur Gears Considering Surface Wear).\n\n",
        );
        s.push_str(&format!(
            "[gear]\n\
             # Module, mm.\n\
             module_mm = {}\n\
             # Standard (cutter) pressure angle, degrees (10..35).\n\
             pressure_angle_deg = {}\n\
             # Face width, mm.\n\
             face_width_mm = {}\n\n",
            num(g.module_mm),
            num(g.pressure_angle_deg),
            num(g.face_width_mm)
        ));
        s.push_str(&gear_block("driving", &g.driving, "The driving gear."));
        s.push_str(&gear_block("driven", &g.driven, "The driven gear."));
        s.push_str(&format!(
            "[material]\n\
             # Young's modulus, GPa (both gears).\n\
             youngs_modulus_gpa = {}\n\
             # Poisson's ratio, (0, 0.5).\n\
             poisson_ratio = {}\n{}\n",
            num(self.material.youngs_modulus_gpa),
            num(self.material.poisson_ratio),
            crate::lubrication::material_extra_toml(&self.material)
        ));
        s.push_str(&format!(
            "[operating]\n\
             # Torque on the driving gear, N m.\n\
             torque_nm = {}\n\
             # Speed of the driven gear, rpm.\n\
             driven_speed_rpm = {}\n\
             # Total backlash along the line of action, um (> 0). With [dynamics] backlash b it\n\
             # fixes the reference length l = (backlash / 2) / b of the nondimensional model.\n\
             {}\n\n",
            num(self.operating.torque_nm),
            num(self.operating.driven_speed_rpm),
            match self.operating.backlash_um {
                Some(b) => format!("backlash_um = {}", num(b)),
                None => {
                    let rule = crate::gear::GearPair::new(self)
                        .map(|p| {
                            format!(
                                "{:.2} um for this pair",
                                crate::gear::backlash::minimum_backlash_m(&p) * 1e6
                            )
                        })
                        .unwrap_or_else(|_| "for the configured pair".into());
                    format!(
                        "# Absent: the minimum backlash of ISO/TR 10064-2 (AGMA 2002-B88),\n\
                         # (2/3)(0.06 + 0.0005 a_w + 0.03 m) mm = {rule}.\n\
                         # backlash_um = 135.5"
                    )
                }
            }
        ));
        s.push_str(&format!(
            "[stiffness]\n\
             # Mesh-stiffness samples per mesh period (contact positions per base pitch), 16..16384.\n\
             samples_per_period = {}\n\
             # Gauss-Legendre panels (8 nodes each) per segment of the tooth integrals, 1..64.\n\
             quadrature_panels = {}\n\n",
            self.stiffness.samples_per_period, self.stiffness.quadrature_panels
        ));
        s.push_str(&format!(
            "[wear]\n\
             # Archard wear coefficient k_w, m^2/N (default: calibrated to the study's 1.26 %\n\
             # stiffness reduction at 1e7 cycles).\n\
             wear_coefficient_m2_per_n = {}\n\
             # Profile updates over a wear run (profile, load sharing and stiffness recomputed\n\
             # every N/steps cycles).\n\
             steps = {}\n\
             # Cycles of a wear run when the command line gives none (driven-gear revolutions).\n\
             cycles = {}\n{}\n",
            num(self.wear.wear_coefficient_m2_per_n),
            self.wear.steps,
            num(self.wear.cycles),
            crate::lubrication::wear_extra_toml(&self.wear)
        ));
        s.push_str(&format!(
            "[dynamics]\n\
             # Mean load F_m (nondimensional; study: 0.04 light, 0.08 heavy).\n\
             load = {}\n\
             # Damping ratio xi.\n\
             damping = {}\n\
             # Excitation amplitude factor f_h.\n\
             fh = {}\n\
             # Mesh frequency ratio w_h = omega_h / omega_n.\n\
             omega = {}\n\
             # Half backlash b (in units of the reference length).\n\
             backlash = {}\n\
             # Excitation phase psi, rad.\n\
             psi_rad = {}\n\
             # Initial displacement x(0).\n\
             x0 = {}\n\
             # Initial velocity x'(0).\n\
             v0 = {}\n\
             # Fixed RK4 steps per mesh period S.\n\
             steps_per_period = {}\n\
             # Mesh periods integrated, transient included.\n\
             periods = {}\n\
             # Mesh periods discarded as transient.\n\
             transient = {}\n\
             # Stiffness the integrators use: \"fourier\" (truncated series) or \"exact\" (tabulated).\n\
             stiffness = \"{}\"\n\
             # Harmonics of the Fourier series when stiffness = \"fourier\".\n\
             harmonics = {}\n\
             # Dynamic model: \"study\" (one mesh stiffness, the study's model), \"pairwise\"\n\
             # (each tooth pair with its own stiffness and profile deviation: wear and relief),\n\
             # \"friction\" (the pair-wise model with each pair's sliding friction),\n\
             # \"mdof\" (the pair-wise mesh between bodies on bearings and shafts: [mdof]) or\n\
             # \"linear\" (the study's oscillator without backlash: the linear reference).\n\
             model = \"{}\"\n\
             # Friction coefficient mu of every tooth pair's sliding friction, in [0, 1]\n\
             # (the friction model; 0.05 is a typical mixed-EHL value).\n\
             friction_coefficient = {}\n",
            num(d.load),
            num(d.damping),
            num(d.fh),
            num(d.omega),
            num(d.backlash),
            num(d.psi_rad),
            num(d.x0),
            num(d.v0),
            d.steps_per_period,
            d.periods,
            d.transient,
            stiffness_repr,
            d.harmonics,
            d.model,
            num(d.friction_coefficient)
        ));
        s.push_str(&mdof_block(&self.mdof));
        s.push_str(&crate::lubrication::commented_toml(self));
        if let Some(d) = &self.duty_cycle {
            s.push_str(&duty_cycle_block(d));
        }
        s
    }
}

/// The `[duty_cycle]` block of [`Config::to_commented_toml`] (present only when configured).
fn duty_cycle_block(d: &DutyCycleConfig) -> String {
    #[derive(Serialize)]
    struct Wrap<'a> {
        duty_cycle: &'a DutyCycleConfig,
    }
    let body = toml::to_string(&Wrap { duty_cycle: d }).unwrap_or_default();
    format!(
        "\n# Variable loading of `gearwear wear` (docs/duty_cycle.md): bins of torque, speed and\n\
         # share of the load cycles, mode \"mixed\" or \"sequence\".\n{body}"
    )
}

/// The `[mdof]` block of [`Config::to_commented_toml`]; absent inertias are printed commented
/// out.
fn mdof_block(m: &MdofConfig) -> String {
    let pair = |v: [f64; 2]| format!("[{}, {}]", toml_float(v[0]), toml_float(v[1]));
    let opt = |key: &str, v: Option<f64>| match v {
        Some(j) => format!("{key} = {}\n", toml_float(j)),
        None => format!("# {key} = 0.002\n"),
    };
    format!(
        "\n[mdof]\n\
         # Multi-degree-of-freedom model (--model mdof); pairs are [driving, driven].\n\
         # Bearing stiffness along the line of action, N/m (> 0; inf = rigid). Default 5e8:\n\
         # rolling-element bearings are 1e8-1e9 N/m (Guo & Parker 2012), an assumption.\n\
         bearing_stiffness_n_per_m = {}\n\
         # Bearing damping ratio, c_b = 2 zeta sqrt(k_b m_gear).\n\
         bearing_damping_ratio = {}\n\
         # Radial bearing clearance along the line of action, um (0 with a rigid bearing).\n\
         bearing_clearance_um = {}\n\
         # Motor / load inertia on a torsional shaft to the driving / driven gear, kg m^2 (> 0;\n\
         # absent = no shaft, the torque acts on the gear).\n\
         {}{}\
         # Shaft stiffness [motor side, load side], N m/rad (> 0 with the inertia, else 0).\n\
         shaft_stiffness_n_m_per_rad = {}\n\
         # Shaft damping ratio, c_s = 2 zeta sqrt(k_s I_a I_b / (I_a + I_b)).\n\
         shaft_damping_ratio = {}\n",
        pair(m.bearing_stiffness_n_per_m),
        pair(m.bearing_damping_ratio),
        pair(m.bearing_clearance_um),
        opt("motor_inertia_kg_m2", m.motor_inertia_kg_m2),
        opt("load_inertia_kg_m2", m.load_inertia_kg_m2),
        pair(m.shaft_stiffness_n_m_per_rad),
        pair(m.shaft_damping_ratio),
    )
}

/// The `[gear.<name>.modification]` block of [`Config::to_commented_toml`]; optional fields
/// that are absent are printed commented out.
fn modification_block(name: &str, m: &ModificationConfig, examples: [String; 2]) -> String {
    let num = toml_float;
    let opt = |key: &str, v: Option<f64>, example: &str| match v {
        Some(d) => format!("{key} = {}\n", num(d)),
        None => format!("# {key} = {example}\n"),
    };
    let file = match &m.measured_profile_csv {
        Some(p) => format!(
            "measured_profile_csv = {}\n",
            toml::Value::String(p.display().to_string())
        ),
        None => "# measured_profile_csv = \"profile.csv\"\n".to_string(),
    };
    format!(
        "[gear.{name}.modification]\n\
         # Profile modification of this gear's loaded flank (ISO 21771), normal to the profile.\n\
         # Tip relief C_a at the tip circle, um (0: none).\n\
         tip_relief_um = {}\n\
         # Diameter where the tip relief starts, mm (required with a tip relief; on the active\n\
         # profile, below the tip circle).\n\
         {}\
         # Root relief C_f at the start of the active profile, um (0: none).\n\
         root_relief_um = {}\n\
         # Diameter where the root relief starts, mm (required with a root relief; on the active\n\
         # profile, above its start).\n\
         {}\
         # Shape of both reliefs in roll length: \"linear\" or \"parabolic\".\n\
         shape = \"{}\"\n\
         # Measured profile deviation (CSV: diameter_mm or roll_angle_deg, and deviation_um, plus\n\
         # material positive as ISO 1328 plots it); relative to this file.\n\
         {}\n",
        num(m.tip_relief_um),
        opt(
            "tip_relief_start_diameter_mm",
            m.tip_relief_start_diameter_mm,
            &examples[0]
        ),
        num(m.root_relief_um),
        opt(
            "root_relief_start_diameter_mm",
            m.root_relief_start_diameter_mm,
            &examples[1]
        ),
        m.shape.name(),
        file
    )
}
