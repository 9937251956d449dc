//! The study's eight dynamic cases (two loads x four wear states), each with its files, the
//! `2S` rerun, the other stiffness representation and the initial-state grid.

use super::*;

/// The study's eight cases (two loads x four wear states), each with its files, the `2S`
/// rerun, the other stiffness representation and the initial-state grid.
pub(super) fn eight_cases(
    config: &Config,
    options: &ReproduceOptions,
    worn_states: &[(f64, NormalisedStiffness)],
) -> Result<Vec<CaseResult>> {
    let out = &options.out_dir;
    let d = &config.dynamics;
    let harmonics = d.harmonics;
    // The eight cases.
    let case_specs: Vec<(f64, usize)> = STUDY_LOADS
        .iter()
        .flat_map(|&l| (0..worn_states.len()).map(move |k| (l, k)))
        .collect();
    #[allow(clippy::type_complexity)]
    let sims: Vec<Result<(f64, usize, crate::simulation::Simulation, String)>> = case_specs
        .par_iter()
        .map(|&(load, k)| {
            let (n, ns) = &worn_states[k];
            let stiffness = crate::dynamics::curve::curve_of(ns, *n, d.stiffness, harmonics)?;
            let spec = SimulationSpec {
                params: TrajectoryParams { load, ..d.params() },
                psi_rad: d.psi_rad,
                settings: crate::dynamics::recording_settings(
                    d.steps_per_period,
                    d.periods,
                    d.transient,
                ),
                stiffness,
            };
            let sim = crate::simulation::simulate(&spec, options.check_convergence)?;
            let other = match d.stiffness {
                StiffnessRepresentation::Fourier => StiffnessRepresentation::Exact,
                StiffnessRepresentation::Exact => StiffnessRepresentation::Fourier,
            };
            let other_spec = SimulationSpec {
                stiffness: crate::dynamics::curve::curve_of(ns, *n, other, harmonics)?,
                ..spec
            };
            let other_label = crate::simulation::simulate(&other_spec, false)?
                .analysis
                .classification
                .label();
            Ok((load, k, sim, other_label))
        })
        .collect();
    let mut cases = Vec::new();
    let attractors = initial_state_check(config, &case_specs, worn_states)?;
    for (ci, r) in sims.into_iter().enumerate() {
        let (load, k, sim, other_label) = r?;
        let (n, ns) = &worn_states[k];
        let name = format!(
            "{}_N{}",
            if load >= 0.06 { "heavy" } else { "light" },
            cycles_name(*n)
        );
        let dir = out.join("cases").join(&name);
        let title = format!("F_m = {load}, N = {} cycles", cycles_name(*n));
        let files = sim.write(&dir, "", &title)?;
        let c = sim.analysis.classification.clone();
        let (words, matches) = study_words(load, *n);
        cases.push(CaseResult {
            name: name.clone(),
            load,
            cycles: *n,
            stiffness_reduction_percent: ns.reduction_percent,
            class: c.label(),
            agrees: matches(&c),
            classification: c,
            floquet_moduli: sim.analysis.floquet.as_ref().map(|f| f.moduli.clone()),
            class_doubled: sim.convergence.as_ref().map(|v| v.class_doubled.clone()),
            lyapunov_per_period_doubled: sim
                .convergence
                .as_ref()
                .and_then(|v| v.lyapunov_per_period_doubled),
            unchanged_at_2s: sim.convergence.as_ref().map(|v| v.unchanged),
            study: words.into(),
            files: files
                .iter()
                .filter_map(|f| f.strip_prefix(out).ok())
                .map(|f| f.display().to_string())
                .collect(),
            class_other_stiffness: other_label,
            attractors_from_initial_states: attractors[ci].clone(),
        });
    }

    Ok(cases)
}

/// For each case, the labels reached from an `IC_GRID` x `IC_GRID` grid of initial states
/// `(x0, v0)` in `[-1, 1]^2` (one ensemble for all cases), with counts, most frequent first.
pub(super) fn initial_state_check(
    config: &Config,
    cases: &[(f64, usize)],
    worn: &[(f64, NormalisedStiffness)],
) -> Result<Vec<Vec<(String, usize)>>> {
    let d = &config.dynamics;
    let s = d.steps_per_period;
    let stiffness = worn
        .iter()
        .map(|(n, ns)| crate::dynamics::curve::curve_of(ns, *n, d.stiffness, d.harmonics)?.nodes(s))
        .collect::<Result<Vec<_>>>()?;
    let g = IC_GRID;
    let at = |i: usize| -1.0 + 2.0 * i as f64 / (g - 1) as f64;
    let mut trajs = Vec::new();
    for &(load, k) in cases {
        for i in 0..g * g {
            trajs.push(TrajectoryParams {
                load,
                x0: at(i % g),
                v0: at(i / g),
                stiffness_index: k as u32,
                ..d.params()
            });
        }
    }
    let prob = EnsembleProblem {
        model: ModelKind::Study,
        settings: crate::dynamics::recording_settings(s, d.periods, d.transient),
        psi_rad: d.psi_rad,
        tables: stiffness.into_iter().map(PhaseTable::from).collect(),
        trajectories: trajs,
        initial_states: None,
    };
    let sol = CpuBackend::new().solve(&prob, &|_| {})?;
    let labels: Vec<String> = (0..prob.len())
        .into_par_iter()
        .map(|i| classify(&sol, i, &prob).label())
        .collect();
    Ok(labels
        .chunks(g * g)
        .map(|chunk| {
            let mut counts: Vec<(String, usize)> = Vec::new();
            for l in chunk {
                match counts.iter_mut().find(|c| &c.0 == l) {
                    Some(c) => c.1 += 1,
                    None => counts.push((l.clone(), 1)),
                }
            }
            counts.sort_by(|a, b| b.1.cmp(&a.1).then(a.0.cmp(&b.0)));
            counts
        })
        .collect())
}
