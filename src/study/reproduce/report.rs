//! The files of `reproduce`: the CSV tables of every number and `report.md`.

use super::findings::verdict;
use super::*;

pub(super) fn write_tables(out: &Path, s: &ReproduceSummary) -> Result<()> {
    let mut t = CsvTable::new(&["parameter", "driving", "driven"]);
    for r in &s.table1.rows {
        t.push(vec![
            r.parameter.clone().into(),
            r.driving.clone().into(),
            r.driven.clone().into(),
        ]);
    }
    t.push(vec![
        "Contact ratio (ours)".into(),
        Cell::Num(s.table1.contact_ratio),
        "".into(),
    ]);
    t.push(vec![
        "Contact ratio (study)".into(),
        Cell::Num(s.table1.contact_ratio_study),
        "".into(),
    ]);
    t.write(&out.join("table1.csv"))?;
    let mut t = CsvTable::new(&[
        "pressure_angle_rad",
        "study_driving_um",
        "driving_um",
        "study_driven_um",
        "driven_um",
    ]);
    let o = |v: Option<f64>| v.map_or(Cell::Text(String::new()), Cell::Num);
    for r in &s.table2.rows {
        t.push(vec![
            Cell::Num(r.pressure_angle_rad),
            Cell::Num(r.study_driving_um),
            o(r.driving_um),
            Cell::Num(r.study_driven_um),
            o(r.driven_um),
        ]);
    }
    t.write(&out.join("table2.csv"))?;
    let mut t = CsvTable::new(&["cycles", "study_percent", "percent", "difference_points"]);
    for r in &s.table3 {
        t.push_nums(&[r.cycles, r.study_percent, r.percent, r.difference_points]);
    }
    t.write(&out.join("table3.csv"))?;
    let mut t = CsvTable::new(&[
        "case",
        "load",
        "cycles",
        "stiffness_reduction_percent",
        "class",
        "period",
        "lyapunov_per_period",
        "lyapunov_per_tau",
        "zero_one_k",
        "dominant_frequency_ratio",
        "class_at_2s",
        "study",
        "agrees",
    ]);
    for c in &s.cases {
        let k = &c.classification;
        t.push(vec![
            c.name.clone().into(),
            Cell::Num(c.load),
            Cell::Num(c.cycles),
            Cell::Num(c.stiffness_reduction_percent),
            c.class.clone().into(),
            k.period
                .map_or(Cell::Text(String::new()), |p| Cell::Int(p as i64)),
            o(k.lyapunov_per_period),
            o(k.lyapunov_per_tau),
            o(k.zero_one_k),
            o(k.dominant_frequency_ratio),
            c.class_doubled.clone().unwrap_or_default().into(),
            c.study.clone().into(),
            (if c.agrees { "yes" } else { "no" }).into(),
        ]);
    }
    t.write(&out.join("cases.csv"))
}

pub(super) fn report_markdown(config: &Config, s: &ReproduceSummary) -> String {
    let d = &config.dynamics;
    let mut m = String::new();
    let _ = writeln!(m, "# gearwear reproduce: dynamic analysis of a high-contact-ratio spur gear pair with surface wear\n");
    let _ = writeln!(
        m,
        "gearwear {} · wall time {:.1} s · ensembles on {} · f64\n",
        s.version, s.wall_time_s, s.backend
    );
    let _ = writeln!(m, "Model (physics.md §5): `x'' + 2 xi x' + kbar(tau) f(x) = F_m + f_h w_h^2 cos(w_h tau + psi)`, \
        xi = {}, f_h = {}, w_h = {}, b = {}, psi = {} rad, x(0) = {}, x'(0) = {}; RK4 with S = {} steps per mesh period, \
        {} periods of which {} transient; stiffness: {:?} with {} harmonics, normalised by the unworn mean.\n",
        d.damping, d.fh, d.omega, d.backlash, d.psi_rad, d.x0, d.v0, d.steps_per_period, d.periods, d.transient, d.stiffness, d.harmonics);
    let _ = writeln!(m, "## Verdict\n");
    let _ = writeln!(m, "{}\n", verdict(s));
    let _ = writeln!(m, "## Findings\n");
    for f in &s.findings {
        let _ = writeln!(m, "- {f}");
    }
    let _ = writeln!(m, "\n## Table 1: the gear pair\n");
    let _ = writeln!(
        m,
        "| Parameter | Driving gear | Driven gear |\n|---|---|---|"
    );
    for r in &s.table1.rows {
        let _ = writeln!(m, "| {} | {} | {} |", r.parameter, r.driving, r.driven);
    }
    let _ = writeln!(
        m,
        "\nContact ratio: **{:.3}** (study: {:.2}). Working pressure angle {:.3} deg, centre distance {:.3} mm.\n",
        s.table1.contact_ratio,
        s.table1.contact_ratio_study,
        s.table1.working_pressure_angle_deg,
        s.table1.center_distance_mm
    );
    let t2 = &s.table2;
    let _ = writeln!(m, "## Table 2: wear depth after {:.0e} cycles\n", t2.cycles);
    let _ = writeln!(m, "Wear coefficient {:.3e} m²/N (calibrated to Table 3). Active profile: driving gear {:.3}–{:.3} rad, driven gear {:.3}–{:.3} rad; pitch point at {:.3} / {:.3} rad (no sliding, no wear). \"–\": outside the active profile.\n",
        t2.wear_coefficient_m2_per_n, t2.driving_active_range_rad[0], t2.driving_active_range_rad[1], t2.driven_active_range_rad[0], t2.driven_active_range_rad[1], t2.pitch_pressure_angle_rad[0], t2.pitch_pressure_angle_rad[1]);
    let _ = writeln!(m, "| Pressure angle (rad) | Study driving (µm) | Ours driving (µm) | Study driven (µm) | Ours driven (µm) |\n|---|---|---|---|---|");
    for r in &t2.rows {
        let _ = writeln!(
            m,
            "| {:.2} | {:.1} | {} | {:.1} | {} |",
            r.pressure_angle_rad,
            r.study_driving_um,
            opt(r.driving_um, 4),
            r.study_driven_um,
            opt(r.driven_um, 4)
        );
    }
    let _ = writeln!(m, "\n## Table 3: reduction of the mean mesh stiffness\n");
    let _ = writeln!(
        m,
        "| Cycles | Study (%) | Ours (%) | Difference (points) |\n|---|---|---|---|"
    );
    for r in &s.table3 {
        let _ = writeln!(
            m,
            "| {:.0e} | {:.2} | {:.3} | {:+.3} |",
            r.cycles, r.study_percent, r.percent, r.difference_points
        );
    }
    let _ = writeln!(m, "\n## The eight dynamic cases\n");
    let _ = writeln!(m, "| Case | F_m | N | Stiffness reduction (%) | Class | λ per period | λ per τ | 0-1 K | Dominant f / w_h | Floquet moduli | Class at 2S | Other stiffness | From {} initial states | Study | Agrees |\n|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|", IC_GRID * IC_GRID);
    for c in &s.cases {
        let k = &c.classification;
        let _ = writeln!(
            m,
            "| [{}](cases/{}/) | {} | {} | {:.3} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} | {} |",
            c.name,
            c.name,
            c.load,
            cycles_name(c.cycles),
            c.stiffness_reduction_percent,
            c.class,
            opt(k.lyapunov_per_period, 4),
            opt(k.lyapunov_per_tau, 5),
            opt(k.zero_one_k, 3),
            opt(k.dominant_frequency_ratio, 4),
            c.floquet_moduli.as_ref().map_or("–".into(), |f| {
                f.iter()
                    .map(|m| format!("{m:.4}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            }),
            c.class_doubled.clone().unwrap_or_else(|| "–".into()),
            c.class_other_stiffness,
            c.attractors_from_initial_states
                .iter()
                .map(|(l, n)| format!("{l} x{n}"))
                .collect::<Vec<_>>()
                .join(", "),
            c.study,
            if c.agrees { "yes" } else { "**no**" }
        );
    }
    let _ = writeln!(m, "\nEvidence per case (the classifier's one line):\n");
    for c in &s.cases {
        let _ = writeln!(m, "- **{}**: {}", c.name, c.classification.reason);
    }
    let _ = writeln!(m, "\nEach case directory holds `time_history.svg`, `phase_portrait.svg`, `poincare_map.svg`, `spectrum.svg`, their CSV files and `summary.json`.\n");
    let _ = writeln!(m, "## Bifurcation diagrams\n");
    for b in s.bifurcation_wear.iter().chain(&s.bifurcation_omega) {
        let counts: Vec<String> = b
            .counts
            .iter()
            .filter(|c| c.1 > 0)
            .map(|c| format!("{} {}", c.1, c.0))
            .collect();
        let _ = writeln!(
            m,
            "- [{}]({}): F_m = {}, {} values of {}; {}; {} label changes; largest λ {} per period.",
            b.plot,
            b.plot,
            b.load,
            b.points.len(),
            b.parameter,
            counts.join(", "),
            b.label_changes,
            opt(b.max_lyapunov_per_period, 4)
        );
    }
    let _ = writeln!(m, "\nWear diagrams use the physics' wear-severity table (interpolation error at most {:.2e} in kbar). \
        Every trajectory starts from the same initial state; where attractors coexist, a diagram shows the one reached from it.\n", s.wear_table_max_error);
    m.push_str(&crate::study::beyond::beyond_markdown(&s.beyond_the_study));
    m.push_str(&crate::study::pairwise_study::markdown(
        &s.pairwise_dynamics,
    ));
    m.push_str(&crate::study::mdof_study::markdown(&s.mdof_dynamics));
    m.push_str(&crate::study::dynamic_wear_study::markdown(&s.dynamic_wear));
    m.push_str(&crate::study::duty_cycle_study::markdown(&s.duty_cycle));
    m.push_str(&crate::study::lubricated_study::markdown(&s.lubricated));
    let _ = writeln!(m, "## How the classes are decided\n");
    let _ = writeln!(m, "A trajectory is **periodic(n)** when its Poincaré section repeats with period n (relative tolerance 1e-6) and its largest Lyapunov exponent is not positive; \
        **quasi-periodic** when no period ≤ 64 is found, the exponent is zero within ±max(0.005, 5/N) per period and the 0-1 test gives K ≤ 0.5; \
        **chaotic** when the exponent is positive beyond that band and K > 0.5; otherwise **unresolved** (the evidence disagrees or the run is too short). \
        The 0-1 test (Gottwald & Melbourne) runs on the Poincaré x sequence with band means removed. See `src/analysis/classify.rs`.");
    m
}
