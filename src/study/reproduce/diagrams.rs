//! The bifurcation diagrams of the study: the Poincaré `x` against wear cycles (both loads) and
//! against `w_h` (unworn pair, both loads; the zoomed window and the equivalent shift of wear).

use super::*;

/// Bifurcation against wear, both loads: one ensemble, one trajectory per (load, cycles).
pub(super) fn wear_bifurcations(
    config: &Config,
    options: &ReproduceOptions,
    table: &WearStiffnessTable,
    backend: &dyn Backend,
) -> Result<Vec<Bifurcation>> {
    let out = &options.out_dir;
    let d = &config.dynamics;
    let harmonics = d.harmonics;
    let k_w = config.wear.wear_coefficient_m2_per_n;
    let max_cycles = STUDY_TABLE3[STUDY_TABLE3.len() - 1].0;
    let s = d.steps_per_period;
    let nw = options.wear_values.max(2);
    let wear_cycles: Vec<f64> = (0..nw)
        .map(|j| max_cycles * j as f64 / (nw - 1) as f64)
        .collect();
    let mut stiffness = Vec::with_capacity(nw);
    for &n in &wear_cycles {
        let ns = table.at(wear::severity(k_w, n))?;
        stiffness.push(crate::dynamics::curve::curve_of(&ns, n, d.stiffness, harmonics)?.nodes(s)?);
    }
    let settings = bifurcation_settings(options, s);
    let base = d.params();
    let mut trajs = Vec::new();
    for &load in &STUDY_LOADS {
        for j in 0..nw {
            trajs.push(TrajectoryParams {
                load,
                stiffness_index: j as u32,
                ..base
            });
        }
    }

    let prob = EnsembleProblem {
        model: ModelKind::Study,
        settings: settings.clone(),
        psi_rad: d.psi_rad,
        tables: stiffness.into_iter().map(PhaseTable::from).collect(),
        trajectories: trajs,
        initial_states: None,
    };
    let sol = backend.solve(&prob, &|_| {})?;
    let mut bif_wear = Vec::new();
    for (li, &load) in STUDY_LOADS.iter().enumerate() {
        let idx: Vec<usize> = (li * nw..(li + 1) * nw).collect();
        bif_wear.push(bifurcation(
            out,
            "wear_cycles",
            load,
            &idx,
            &wear_cycles,
            &prob,
            &sol,
            1e-6,
            "wear cycles N (1e6)",
        )?);
    }

    Ok(bif_wear)
}

/// Bifurcation against `w_h`, unworn, both loads, and the zoom near the study's `w_h = 1`
/// with the frequency shift that the largest wear amounts to.
pub(super) fn omega_bifurcations(
    config: &Config,
    options: &ReproduceOptions,
    worn_states: &[(f64, NormalisedStiffness)],
    backend: &dyn Backend,
) -> Result<(Vec<Bifurcation>, EquivalentShift)> {
    let out = &options.out_dir;
    let d = &config.dynamics;
    let harmonics = d.harmonics;
    let s = d.steps_per_period;
    let settings = bifurcation_settings(options, s);
    let base = d.params();
    let no = options.omega_values.max(2);
    let (w0, w1) = options.omega_range;
    let omegas: Vec<f64> = (0..no)
        .map(|j| w0 + (w1 - w0) * j as f64 / (no - 1) as f64)
        .collect();
    let unworn_nodes: StiffnessNodes =
        crate::dynamics::curve::curve_of(&worn_states[0].1, 0.0, d.stiffness, harmonics)?
            .nodes(s)?;
    let mut trajs = Vec::new();
    for &load in &STUDY_LOADS {
        for &w in &omegas {
            trajs.push(TrajectoryParams {
                load,
                omega: w,
                ..base
            });
        }
    }
    let prob_w = EnsembleProblem {
        model: ModelKind::Study,
        settings,
        psi_rad: d.psi_rad,
        tables: vec![unworn_nodes.into()],
        trajectories: trajs,
        initial_states: None,
    };
    let sol_w = backend.solve(&prob_w, &|_| {})?;
    let mut bif_omega = Vec::new();
    for (li, &load) in STUDY_LOADS.iter().enumerate() {
        let idx: Vec<usize> = (li * no..(li + 1) * no).collect();
        bif_omega.push(bifurcation(
            out,
            "omega",
            load,
            &idx,
            &omegas,
            &prob_w,
            &sol_w,
            1.0,
            "mesh frequency ratio w_h (-)",
        )?);
    }

    // Zoom on w_h near the study's 1, light load: a stiffness mean reduced to (1 - r) is the
    // unworn system at w_h / sqrt(1 - r) (rescaling time by sqrt(1 - r); load and damping
    // change by the same small factors), so the wear sweep's effect is a shift of about r / 2.
    let nz = options.omega_values.max(2);
    let (z0, z1) = OMEGA_ZOOM;
    let zoom: Vec<f64> = (0..nz)
        .map(|j| z0 + (z1 - z0) * j as f64 / (nz - 1) as f64)
        .collect();
    let prob_z = EnsembleProblem {
        trajectories: zoom
            .iter()
            .map(|&w| TrajectoryParams {
                load: STUDY_LOADS[0],
                omega: w,
                ..base
            })
            .collect(),
        ..prob_w
    };
    let sol_z = backend.solve(&prob_z, &|_| {})?;
    let idx: Vec<usize> = (0..nz).collect();
    let mut zb = bifurcation(
        out,
        "omega_zoom",
        STUDY_LOADS[0],
        &idx,
        &zoom,
        &prob_z,
        &sol_z,
        1.0,
        "mesh frequency ratio w_h (-)",
    )?;
    zb.parameter = "omega".into();
    let r_max = worn_states
        .last()
        .map_or(0.0, |w| w.1.reduction_percent / 100.0);
    let w_equiv = d.omega / (1.0 - r_max).sqrt();
    let in_window: Vec<&BifurcationPoint> = zb
        .points
        .iter()
        .filter(|p| {
            p.value >= d.omega.min(w_equiv) - 1e-12 && p.value <= d.omega.max(w_equiv) + 1e-12
        })
        .collect();
    let equivalent = EquivalentShift {
        max_reduction_percent: 100.0 * r_max,
        omega_equivalent: w_equiv,
        classes_in_window: {
            let mut v: Vec<String> = in_window.iter().map(|p| p.class.clone()).collect();
            v.dedup();
            v
        },
        values_in_window: in_window.len(),
    };
    bif_omega.push(zb);
    Ok((bif_omega, equivalent))
}

/// Settings of every bifurcation trajectory: `bifurcation_periods` with
/// `bifurcation_transient`, all recorded periods as Poincaré points, no series (the diagrams
/// need the section only), Lyapunov on, f64.
pub(super) fn bifurcation_settings(options: &ReproduceOptions, s: u32) -> IntegrationSettings {
    let rec = options
        .bifurcation_periods
        .saturating_sub(options.bifurcation_transient);
    IntegrationSettings {
        steps_per_period: s,
        periods: options.bifurcation_periods,
        transient: options.bifurcation_transient,
        poincare_points: rec,
        series_samples_per_period: 0,
        series_periods: 0,
        ..IntegrationSettings::default()
    }
}
