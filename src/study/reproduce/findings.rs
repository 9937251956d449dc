//! What `report.md` says: the findings of each part (wear, the eight cases, the diagrams), the
//! verdict against the study's narrative, and their wording helpers.

use super::*;

pub(super) fn findings(
    t1: &Table1,
    t2: &Table2,
    t3: &[Table3Row],
    cases: &[CaseResult],
    bw: &[Bifurcation],
    bo: &[Bifurcation],
    eq: &EquivalentShift,
) -> Vec<String> {
    let mut f = wear_findings(t1, t2, t3);
    f.extend(case_findings(cases));
    f.extend(bifurcation_findings(t3, bw, bo, eq));
    f
}

/// What the geometry and the wear tables show against the study.
pub(super) fn wear_findings(t1: &Table1, t2: &Table2, t3: &[Table3Row]) -> Vec<String> {
    let mut f = Vec::new();
    f.push(format!(
        "Geometry agrees: contact ratio {:.3} (study {:.2}), so two or three pairs share the load.",
        t1.contact_ratio, t1.contact_ratio_study
    ));
    let t2max = t2
        .rows
        .iter()
        .flat_map(|r| [r.driving_um, r.driven_um])
        .flatten()
        .fold(0.0, f64::max);
    let ratio = if t2max > 0.0 {
        70.1 / t2max
    } else {
        f64::INFINITY
    };
    let calibrated = t3
        .iter()
        .find(|r| r.cycles == 1e7)
        .is_some_and(|r| r.difference_points.abs() < 0.05);
    let ratios: Vec<f64> = t2
        .rows
        .iter()
        .flat_map(|r| {
            [
                r.driving_um.map(|v| r.study_driving_um / v),
                r.driven_um.map(|v| r.study_driven_um / v),
            ]
        })
        .flatten()
        .filter(|v| v.is_finite())
        .collect();
    let (rlo, rhi) = ratios
        .iter()
        .fold((f64::INFINITY, 0.0_f64), |(a, b), &v| (a.min(v), b.max(v)));
    // The angle of the largest study/ours factor.
    let rhi_at = t2
        .rows
        .iter()
        .find(|r| {
            [
                r.driving_um.map(|v| r.study_driving_um / v),
                r.driven_um.map(|v| r.study_driven_um / v),
            ]
            .contains(&Some(rhi))
        })
        .map_or(f64::NAN, |r| r.pressure_angle_rad);
    let pitch = t2.pitch_pressure_angle_rad[0];
    let row_at = |angle: f64| {
        t2.rows.iter().min_by(|a, b| {
            (a.pressure_angle_rad - angle)
                .abs()
                .total_cmp(&(b.pressure_angle_rad - angle).abs())
        })
    };
    let study_min = t2
        .rows
        .iter()
        .min_by(|a, b| a.study_driving_um.total_cmp(&b.study_driving_um));
    let pitch_rows = match (row_at(pitch), study_min) {
        (Some(p), Some(m)) => format!(
            " The study puts its minimum, {:.1} / {:.1} µm (driving / driven), at {:.2} rad and \
             calls that the pitch point; this pair's pitch point is at {pitch:.3} rad, where the \
             nearest row ({:.2} rad) lists {:.1} / {:.1} µm.",
            m.study_driving_um,
            m.study_driven_um,
            m.pressure_angle_rad,
            p.pressure_angle_rad,
            p.study_driving_um,
            p.study_driven_um
        ),
        _ => String::new(),
    };
    let study_max = t2
        .rows
        .iter()
        .flat_map(|r| [r.study_driving_um, r.study_driven_um])
        .fold(0.0, f64::max);
    f.push(format!(
        "Table 2 (wear depth after 1e6 cycles) matches the study in its largest depth, not in \
         shape: ours reaches {t2max:.1} µm at the tabulated angles (largest anywhere: driving \
         {:.1}, driven {:.1} µm) against the study's largest, {study_max:.1} µm; at the \
         tabulated angles the study's depths are {rlo:.1} to {rhi:.1} times ours, the largest \
         factor at {rhi_at:.2} rad. Our wear is exactly zero at the pitch point \
         ({pitch:.3} rad, pure rolling) and grows toward both ends of each flank, fastest \
         toward the root of the flank (low pressure angle on the driving gear); the study's \
         profile is nearly symmetric about its minimum.{pitch_rows}{}",
        t2.max_depth_um[0],
        t2.max_depth_um[1],
        if ratio > 3.0 && calibrated {
            " With the wear coefficient calibrated to the study's own Table 3, its Table 2 \
             depths are not reproduced: the two tables are not consistent with one coefficient."
        } else {
            ""
        }
    ));
    let worst3 = t3
        .iter()
        .filter(|r| r.study_percent > 0.0)
        .map(|r| (r.difference_points / r.study_percent).abs())
        .fold(0.0, f64::max);
    f.push(format!(
        "Table 3: {} (largest relative difference {:.0} %){}.",
        t3.iter()
            .filter(|r| r.cycles > 0.0)
            .map(|r| format!("{:.3} % at {} cycles (study {:.2} %)", r.percent, cycles_name(r.cycles), r.study_percent))
            .collect::<Vec<_>>()
            .join(", "),
        100.0 * worst3,
        if calibrated {
            "; 1e7 cycles is the calibration target, 2e6 and 6e6 are predictions"
        } else {
            "; the configured wear coefficient is not calibrated to the study's 1.26 % at 1e7 cycles"
        }
    ));
    f
}

/// What the eight cases show against the study.
pub(super) fn case_findings(cases: &[CaseResult]) -> Vec<String> {
    let mut f = Vec::new();
    let light: Vec<&CaseResult> = cases.iter().filter(|c| c.load < 0.06).collect();
    let heavy: Vec<&CaseResult> = cases.iter().filter(|c| c.load >= 0.06).collect();
    let seq = |v: &[&CaseResult]| {
        v.iter()
            .map(|c| c.class.clone())
            .collect::<Vec<_>>()
            .join(" -> ")
    };
    let heavy_ok = heavy.iter().all(|c| c.agrees);
    f.push(format!(
        "Heavy load (F_m = 0.08): {} over N = 0, 2e6, 6e6, 1e7 — {} the study's 'predominantly \
         periodic regardless of wear'.",
        seq(&heavy),
        if heavy_ok {
            "agrees with"
        } else {
            "does not fully agree with"
        }
    ));
    f.push(format!(
        "Light load (F_m = 0.04): {} over N = 0, 2e6, 6e6, 1e7; the study reports quasi-periodic \
         -> chaotic -> near-periodic -> chaotic. {}.",
        seq(&light),
        light_agreement(&light)
    ));
    for c in &light {
        if !c.agrees {
            f.push(format!(
                "{}: we find {} (lambda = {} per period, 0-1 K = {}, {}), the study says {}.",
                c.name,
                c.class,
                opt(c.classification.lyapunov_per_period, 4),
                opt(c.classification.zero_one_k, 3),
                match (&c.class_doubled, c.unchanged_at_2s) {
                    (Some(d), Some(true)) => format!("unchanged at 2S: {d}"),
                    (Some(d), Some(false)) => format!("at 2S: {d}"),
                    _ => "no 2S check".into(),
                },
                c.study
            ));
        }
    }
    let multi: Vec<String> = cases
        .iter()
        .filter(|c| c.attractors_from_initial_states.len() > 1)
        .map(|c| {
            format!(
                "{} ({})",
                c.name,
                c.attractors_from_initial_states
                    .iter()
                    .map(|(l, n)| format!("{l} x{n}"))
                    .collect::<Vec<_>>()
                    .join(", ")
            )
        })
        .collect();
    f.push(if multi.is_empty() {
        format!(
            "Every case reaches the same attractor from all {} initial states of a grid over \
             x0, v0 in [-1, 1]: no coexisting attractors were found.",
            IC_GRID * IC_GRID
        )
    } else {
        format!(
            "Coexisting attractors (grid of {} initial states, x0, v0 in [-1, 1]): {}. The \
             cases above start from the configured state; the regime of a worn pair then also \
             depends on where it starts.",
            IC_GRID * IC_GRID,
            multi.join("; ")
        )
    });
    let repr_changed: Vec<String> = cases
        .iter()
        .filter(|c| c.class_other_stiffness != c.class)
        .map(|c| format!("{} ({} -> {})", c.name, c.class, c.class_other_stiffness))
        .collect();
    f.push(if repr_changed.is_empty() {
        "The other stiffness representation (exact curve vs truncated Fourier series) gives the \
         same label in all eight cases."
            .to_string()
    } else {
        format!(
            "The stiffness representation matters in: {} (exact curve vs truncated Fourier series).",
            repr_changed.join(", ")
        )
    });
    let changed_2s: Vec<String> = cases
        .iter()
        .filter(|c| c.unchanged_at_2s == Some(false))
        .map(|c| {
            format!(
                "{} ({} -> {})",
                c.name,
                c.class,
                c.class_doubled.clone().unwrap_or_default()
            )
        })
        .collect();
    if cases.iter().any(|c| c.unchanged_at_2s.is_some()) {
        f.push(if changed_2s.is_empty() {
            "Doubling the RK4 steps per period (S -> 2S) changes no class or period.".to_string()
        } else {
            format!("Step-size sensitive (S -> 2S): {}.", changed_2s.join(", "))
        });
    }
    f
}

/// What the bifurcation diagrams show.
pub(super) fn bifurcation_findings(
    t3: &[Table3Row],
    bw: &[Bifurcation],
    bo: &[Bifurcation],
    eq: &EquivalentShift,
) -> Vec<String> {
    let mut f = Vec::new();
    let red = t3.last().map_or(0.0, |r| r.percent);
    for b in bw {
        let chaotic = b
            .counts
            .iter()
            .find(|c| c.0 == Regime::Chaotic)
            .map_or(0, |c| c.1);
        let labels: Vec<String> = {
            let mut v: Vec<String> = b.points.iter().map(|p| p.class.clone()).collect();
            v.dedup();
            v
        };
        let top = b
            .points
            .iter()
            .filter(|p| p.lyapunov_per_period.is_some())
            .max_by(|x, y| {
                x.lyapunov_per_period
                    .unwrap_or(f64::NEG_INFINITY)
                    .total_cmp(&y.lyapunov_per_period.unwrap_or(f64::NEG_INFINITY))
            });
        f.push(format!(
            "Wear sweep, F_m = {}: {} values from 0 to 1e7 cycles (the stiffness mean falls by \
             {:.2} % in all): {} along the sweep, {} label changes, {} chaotic; the largest \
             exponent is {} per period{}.",
            b.load,
            b.points.len(),
            red,
            labels.join(" -> "),
            b.label_changes,
            chaotic,
            opt(b.max_lyapunov_per_period, 4),
            top.map_or(String::new(), |p| format!(
                " at N = {:.3e} cycles (closest to a bifurcation; unworn {})",
                p.value,
                opt(b.points.first().and_then(|q| q.lyapunov_per_period), 4)
            ))
        ));
    }
    f.push(format!(
        "Why wear changes so little here: reducing the stiffness mean by r is, after rescaling \
         time, the unworn pair at w_h / sqrt(1 - r). The largest reduction ({:.3} %) moves w_h = 1 \
         only to {:.5}; across that window the zoomed light-load sweep finds {} ({} sweep values \
         inside it). Wear of this size can change the regime only where the system already sits \
         at a bifurcation, and then an equally small change of load, damping or speed would do \
         the same.",
        eq.max_reduction_percent,
        eq.omega_equivalent,
        if eq.classes_in_window.is_empty() {
            "no sweep value".to_string()
        } else {
            eq.classes_in_window.join(", ")
        },
        eq.values_in_window
    ));
    for b in bo {
        let chaotic = b
            .counts
            .iter()
            .find(|c| c.0 == Regime::Chaotic)
            .map_or(0, |c| c.1);
        let (lo, hi) = (
            b.points.first().map_or(0.0, |p| p.value),
            b.points.last().map_or(0.0, |p| p.value),
        );
        f.push(format!(
            "Frequency sweep (unworn), F_m = {}, w_h {lo}-{hi}: {} of {} values chaotic, {} label \
             changes; largest exponent {} per period.",
            b.load,
            chaotic,
            b.points.len(),
            b.label_changes,
            opt(b.max_lyapunov_per_period, 4)
        ));
    }
    f
}

/// The report's opening paragraph: where we agree with the study's narrative, where not, why.
pub(super) fn verdict(s: &ReproduceSummary) -> String {
    let light: Vec<&CaseResult> = s.cases.iter().filter(|c| c.load < 0.06).collect();
    let heavy: Vec<&CaseResult> = s.cases.iter().filter(|c| c.load >= 0.06).collect();
    let heavy_ok = heavy.iter().all(|c| c.agrees);
    let light_ok = light.iter().filter(|c| c.agrees).count();
    let light_labels: Vec<String> = light.iter().map(|c| c.class.clone()).collect();
    let lams: Vec<String> = light
        .iter()
        .map(|c| opt(c.classification.lyapunov_per_period, 3))
        .collect();
    let robust = light
        .iter()
        .all(|c| c.unchanged_at_2s != Some(false) && c.class_other_stiffness == c.class);
    let chaos_nearby = s
        .bifurcation_omega
        .iter()
        .filter(|b| b.load < 0.06)
        .flat_map(|b| &b.points)
        .filter(|p| p.regime == Regime::Chaotic)
        .map(|p| p.value)
        .filter(|w| *w > 1.0)
        .fold(f64::INFINITY, f64::min);
    let eq = &s.equivalent_frequency_shift;
    let wear_chaos = s
        .bifurcation_wear
        .iter()
        .filter(|b| b.load < 0.06)
        .flat_map(|b| &b.points)
        .any(|p| p.regime == Regime::Chaotic);
    let mut v = format!(
        "**Heavy load: {}.** {} at every wear state, as the study says. ",
        if heavy_ok { "agrees" } else { "partly agrees" },
        heavy
            .iter()
            .map(|c| c.class.clone())
            .collect::<Vec<_>>()
            .join(", ")
    );
    let _ = write!(
        v,
        "**Light load: {}** ({}). The study reports quasi-periodic, chaotic, \
         near-periodic, chaotic at N = 0, 2e6, 6e6, 1e7 cycles; we find {} with largest \
         Lyapunov exponents {} per period{}. ",
        if light_ok == 4 {
            "agrees"
        } else {
            "does not agree"
        },
        light_agreement(&light),
        light_labels.join(", "),
        lams.join(", "),
        if robust {
            ", the same at 2S steps per period and with the exact stiffness curve instead of \
             its Fourier series"
        } else {
            ""
        }
    );
    if let Some(b) = coexisting(&light) {
        let _ = write!(v, "{b} ");
    }
    let _ = write!(
        v,
        "Why: wear changes the mesh stiffness by only {:.2} % at 1e7 cycles, which is the \
         unworn system moved from w_h = 1 to {:.4}; ",
        eq.max_reduction_percent, eq.omega_equivalent
    );
    if chaos_nearby.is_finite() {
        let _ = write!(
            v,
            "this model does turn chaotic at light load, first at w_h = {:.4} in the zoomed \
             sweep, {}. ",
            chaos_nearby,
            if chaos_nearby > eq.omega_equivalent {
                "but the wear of the study does not move it that far"
            } else if wear_chaos {
                "within that shift, and the wear sweep finds chaos too"
            } else {
                "within that shift, yet the worn pair itself (load and damping rescale too, and \
                 the curve changes shape) stays regular in the wear sweep"
            }
        );
    } else {
        let _ = write!(v, "no chaos was found near w_h = 1 at light load. ");
    }
    let _ = write!(
        v,
        "Chaos from a ~1 % stiffness change needs a system already at a bifurcation; the study's \
         alternating sequence (chaos, then near-periodic, then chaos again) would need exactly \
         such tuning twice. The study's own description of the unworn light-load case \
         (discrete Poincaré points, a dominant line at 0.2 w_h) is that of a period-5 orbit \
         rather than a quasi-periodic one."
    );
    v
}

/// How many light-load cases disagree and why the agreeing ones count: `3 of 4 cases
/// disagree; light_N6e6 agrees: the study's near-periodic, our periodic-8`.
pub(super) fn light_agreement(light: &[&CaseResult]) -> String {
    let n = light.len();
    let bad = light.iter().filter(|c| !c.agrees).count();
    let good: Vec<String> = light
        .iter()
        .filter(|c| c.agrees)
        .map(|c| {
            let study = c.study.split(" (").next().unwrap_or(&c.study);
            if study == "near-periodic" && c.class.starts_with("periodic") {
                format!(
                    "{} counts as agreeing only because a periodic orbit (our {}) is read as the \
                     study's near-periodic",
                    c.name, c.class
                )
            } else {
                format!("{} agrees: the study's {study}, our {}", c.name, c.class)
            }
        })
        .collect();
    if good.is_empty() {
        format!("all {n} cases disagree")
    } else if bad == 0 {
        format!("all {n} cases agree")
    } else {
        format!("{bad} of {n} cases disagree; {}", good.join("; "))
    }
}

/// The attractors that coexist with the one each case reaches, with their share of the grid
/// of initial states: `A coexisting periodic-6 attractor is reached from 13-16 of the 36
/// initial states (36-44 %) ...`; `None` when every case has one attractor.
pub(super) fn coexisting(cases: &[&CaseResult]) -> Option<String> {
    let total = IC_GRID * IC_GRID;
    let mut other: Vec<(String, Vec<usize>)> = Vec::new();
    for c in cases {
        for (label, k) in &c.attractors_from_initial_states {
            if *label == c.class {
                continue;
            }
            match other.iter_mut().find(|o| &o.0 == label) {
                Some(o) => o.1.push(*k),
                None => other.push((label.clone(), vec![*k])),
            }
        }
    }
    if other.is_empty() {
        return None;
    }
    let parts: Vec<String> = other
        .iter()
        .map(|(label, ks)| {
            let (lo, hi) = (
                ks.iter().copied().min().unwrap_or(0),
                ks.iter().copied().max().unwrap_or(0),
            );
            let pct = |k: usize| 100.0 * k as f64 / total as f64;
            let range = |a: String, b: String| if a == b { a } else { format!("{a}-{b}") };
            format!(
                "a coexisting {label} attractor is reached from {} of the {total} initial \
                 states (x0, v0 in [-1, 1]; {} %) {}",
                range(lo.to_string(), hi.to_string()),
                range(format!("{:.0}", pct(lo)), format!("{:.0}", pct(hi))),
                if ks.len() == cases.len() {
                    format!("at all {} wear states", cases.len())
                } else {
                    format!("in {} of the {} cases", ks.len(), cases.len())
                }
            )
        })
        .collect();
    let s = parts.join("; ");
    Some(format!(
        "Beside the orbits found from the configured initial state, {s}: the light-load pair \
         is bistable, and which orbit a run shows depends on where it starts."
    ))
}
