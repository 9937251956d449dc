//! The files of `gearwear wear --dynamic` over a duty cycle ([`crate::wear::dynamic::duty`]):
//! per bin and accepted step its figures (`duty_cycle_steps.csv`), the bins' located
//! transitions (`duty_cycle_transitions.csv`), the final profiles (`profiles.csv`), the summary
//! (`dynamic_wear.json`) and the regime map bin x cycles (`regime_map.svg`, `regime_map.png`).

use crate::error::Result;
use crate::io::csv::{Cell, CsvTable};
use crate::plot::Plot;
use crate::wear::dynamic::class_label;
use crate::wear::dynamic::duty::DutyDynamicResult;
use crate::wear::scenarios::adaptive::{at_cycles, grid};
use std::path::Path;

/// Each bin's class on the common cycle grid of the scenario ensembles (20 points per decade
/// over the last three decades of the run; the class of the last accepted profile, or of a
/// transition located inside its step, [`at_cycles`]): `(cycles, per bin class label)`.
pub fn classes_on_grid(r: &DutyDynamicResult) -> Vec<(f64, Vec<String>)> {
    grid(r.cycles)
        .into_iter()
        .filter(|&c| c > 0.0)
        .map(|c| {
            let labels = r
                .run
                .records
                .iter()
                .zip(&r.run.located)
                .map(|(rec, loc)| {
                    let b = at_cycles(rec, loc, c);
                    class_label(&b.class, b.period)
                })
                .collect();
            (c, labels)
        })
        .collect()
}

/// The regime map: a cell per bin (y: bin number) and grid cycles (x: log10 of the cycles),
/// coloured by the bin's class there, one legend entry per class.
pub fn regime_map(r: &DutyDynamicResult) -> Plot {
    let on_grid = classes_on_grid(r);
    let mut names: Vec<String> = Vec::new();
    for (_, ls) in &on_grid {
        for l in ls {
            if !names.contains(l) {
                names.push(l.clone());
            }
        }
    }
    let mut p = Plot::new(
        "Regime map of the duty cycle: each bin's class at the worn profile",
        "log10 of the load cycles (-)",
        "bin (-)",
    );
    let dx = 1.0 / crate::wear::scenarios::adaptive::GRID_PER_DECADE as f64;
    for name in &names {
        let pts: Vec<(f64, f64)> = on_grid
            .iter()
            .flat_map(|(c, ls)| {
                ls.iter()
                    .enumerate()
                    .filter(|(_, l)| *l == name)
                    .map(move |(i, _)| (c.log10(), (i + 1) as f64))
            })
            .collect();
        p = p.cells(name, pts, dx, 1.0);
    }
    let (lo, hi) = (
        on_grid.first().map_or(0.0, |g| g.0.log10()),
        on_grid.last().map_or(1.0, |g| g.0.log10()),
    );
    p.x_range = Some((lo - dx / 2.0, hi + dx / 2.0));
    p.y_range = Some((0.5, r.bins.len() as f64 + 0.5));
    p
}

/// Write the run's files into `dir` (created).
pub fn write(dir: &Path, r: &DutyDynamicResult) -> Result<()> {
    std::fs::create_dir_all(dir).map_err(|e| crate::error::Error::io(dir, e))?;
    let mut t = CsvTable::new(&[
        "bin",
        "torque_nm",
        "driven_speed_rpm",
        "step",
        "cycles",
        "class",
        "lyapunov_per_period",
        "dynamic_factor",
        "contact_loss_fraction",
        "back_contact_fraction",
        "ste_peak_to_peak_um",
        "stiffness_reduction_percent",
        "max_wear_depth_um",
    ]);
    for (i, b) in r.bins.iter().enumerate() {
        for (k, s) in b.steps.iter().enumerate() {
            t.push(vec![
                Cell::Int(i as i64 + 1),
                Cell::Num(b.torque_nm),
                Cell::Num(b.driven_speed_rpm),
                Cell::Int(k as i64),
                Cell::Num(s.cycles),
                Cell::from(class_label(&s.class, s.period).as_str()),
                s.lyapunov_per_period.map_or(Cell::from(""), Cell::Num),
                Cell::Num(s.dynamic_factor),
                Cell::Num(s.contact_loss_fraction),
                Cell::Num(s.back_contact_fraction),
                Cell::Num(s.ste_peak_to_peak_um),
                Cell::Num(s.stiffness_reduction_percent),
                Cell::Num(s.max_wear_depth_um),
            ]);
        }
    }
    t.write(&dir.join("duty_cycle_steps.csv"))?;
    let mut t = CsvTable::new(&[
        "bin",
        "from",
        "to",
        "cycles_low",
        "cycles_high",
        "multistable",
        "switches",
    ]);
    for (i, b) in r.bins.iter().enumerate() {
        for x in &b.transitions {
            t.push(vec![
                Cell::Int(i as i64 + 1),
                Cell::from(x.from.as_str()),
                Cell::from(x.to.as_str()),
                Cell::Num(x.cycles_low),
                Cell::Num(x.cycles_high),
                Cell::from(if x.multistable { "true" } else { "false" }),
                Cell::Int(x.switches as i64),
            ]);
        }
    }
    t.write(&dir.join("duty_cycle_transitions.csv"))?;
    let mut t = CsvTable::new(&["gear", "roll_angle_rad", "depth_um"]);
    for (gear, g) in [
        ("driving", &r.profiles.driving),
        ("driven", &r.profiles.driven),
    ] {
        for (a, d) in g.roll_angle_rad.iter().zip(&g.depth_um) {
            t.push(vec![Cell::from(gear), Cell::Num(*a), Cell::Num(*d)]);
        }
    }
    t.write(&dir.join("profiles.csv"))?;
    let map = regime_map(r);
    map.save_svg(&dir.join("regime_map.svg"))?;
    map.save_png(&dir.join("regime_map.png"))?;
    crate::io::write_json_atomic(&dir.join("dynamic_wear.json"), r)
}
