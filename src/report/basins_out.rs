//! The outputs of `gearwear basins` ([`crate::basins::command`]): `basins.json` (the
//! attractor catalogue with its basin fractions and Wilson intervals, the grid, parameters and
//! settings), the basin images (PNG, one colour per attractor, grey for diverged), the fractions
//! continued (SVG), `labels.u16` (every initial state's attractor), and the text summary.

#[cfg(feature = "plot")]
use crate::basins::catalogue::DIVERGED;
use crate::basins::command::{BasinsResult, BasinsRun};
use crate::basins::continuation::Continuation;
use crate::basins::BasinMap;
use crate::error::Result;
#[cfg(feature = "plot")]
use crate::plot::raster::{category_color, CategoryRaster, LegendEntry};
use crate::plot::Plot;
use std::fmt::Write as _;
use std::path::Path;

impl BasinsRun {
    /// The JSON of `basins.json` and `--json` (`labels`: the `labels_file` entry is there).
    pub fn json(&self, labels: bool) -> serde_json::Value {
        match &self.result {
            BasinsResult::Single(map) => single_json(map, self, labels),
            BasinsResult::Continued(_, c) => continuation_json(c, self, labels),
        }
    }

    /// Write every output into `dir` (`labels`: `labels.u16` too); returns the line that says
    /// what was written.
    pub fn write(&self, dir: &Path, labels: bool) -> Result<String> {
        crate::io::write_json_atomic(&dir.join("basins.json"), &self.json(labels))?;
        let extra = if labels { ", labels.u16" } else { "" };
        match &self.result {
            BasinsResult::Single(map) => {
                save_basin_png(map, None, &title(self, None), &dir.join("basins.png"))?;
                if labels {
                    write_labels(&dir.join("labels.u16"), &[map])?;
                }
                Ok(format!(
                    "wrote basins.json, basins.png{extra} to {}",
                    dir.display()
                ))
            }
            BasinsResult::Continued(which, c) => {
                for (k, m) in c.maps.iter().enumerate() {
                    let t = title(self, Some((which.name(), c.values[k])));
                    save_basin_png(m, Some(&c.ids[k]), &t, &dir.join(format!("basins_{k}.png")))?;
                }
                fractions_plot(c)?.save_svg(&dir.join("basin_fractions.svg"))?;
                if labels {
                    let maps: Vec<&BasinMap> = c.maps.iter().collect();
                    write_labels(&dir.join("labels.u16"), &maps)?;
                }
                Ok(format!(
                    "wrote basins.json, basin_fractions.svg, basins_0..{}.png{extra} to {}",
                    c.maps.len() - 1,
                    dir.display()
                ))
            }
        }
    }

    /// The text summary `gearwear basins` prints: the catalogue of each map.
    pub fn text(&self) -> String {
        let mut out = String::new();
        match &self.result {
            BasinsResult::Single(map) => map_text(map, self, &mut out),
            BasinsResult::Continued(which, c) => {
                for (k, m) in c.maps.iter().enumerate() {
                    let _ = writeln!(out, "{} = {}:", which.name(), c.values[k]);
                    for (a, f) in m.attractors.iter().zip(&m.fractions) {
                        let _ = writeln!(
                            out,
                            "  attractor {} ({}): {:.4} [{:.4}, {:.4}]",
                            c.ids[k][a.id as usize - 1],
                            class_label(a),
                            f.fraction,
                            f.low,
                            f.high
                        );
                    }
                    if m.diverged.count > 0 {
                        let _ = writeln!(out, "  diverged: {:.4}", m.diverged.fraction);
                    }
                }
            }
        }
        out
    }
}

fn class_label(a: &crate::basins::catalogue::Attractor) -> String {
    match a.period {
        Some(n) => format!("periodic-{n}"),
        None => a.class.to_string(),
    }
}

fn title(run: &BasinsRun, at: Option<(&str, f64)>) -> String {
    let p = &run.spec.base;
    let wear = |n: f64| {
        if n == 0.0 {
            "unworn".to_string()
        } else {
            format!("{n:.3e} wear cycles")
        }
    };
    let (load, n) = match at {
        Some(("load", v)) => (v, run.cycles),
        Some((_, v)) => (p.load, v),
        None => (p.load, run.cycles),
    };
    format!(
        "Basins of attraction: {} model, w_h = {}, F_m = {load}, {}",
        run.model,
        p.omega,
        wear(n)
    )
}

/// The basin image: colour of global id (or local id) per attractor, grey for diverged.
/// Write the basin image of `map` to `path` as PNG.
#[cfg(feature = "plot")]
fn save_basin_png(map: &BasinMap, global: Option<&[u32]>, title: &str, path: &Path) -> Result<()> {
    raster(map, global, title)?.save_png(path)
}

/// Without the `plot` feature there is no PNG renderer: an error that says so.
#[cfg(not(feature = "plot"))]
fn save_basin_png(_: &BasinMap, _: Option<&[u32]>, _: &str, _: &Path) -> Result<()> {
    Err(crate::error::Error::Numerical(
        "PNG basin images are not compiled into this build (it was built without the `plot` \
         cargo feature); rebuild gearwear with its default features"
            .into(),
    ))
}

#[cfg(feature = "plot")]
fn raster(map: &BasinMap, global: Option<&[u32]>, title: &str) -> Result<CategoryRaster> {
    let gid = |a: usize| global.map_or(a as u32 + 1, |g| g[a]);
    let mut colors = vec![(200, 200, 200)];
    let mut legend = Vec::new();
    for (k, (a, f)) in map.attractors.iter().zip(&map.fractions).enumerate() {
        let c = category_color(gid(k) as usize - 1);
        colors.push(c);
        legend.push(LegendEntry {
            color: c,
            text: format!(
                "{}: {}, {:.1} % [{:.1}, {:.1}]",
                gid(k),
                class_label(a),
                100.0 * f.fraction,
                100.0 * f.low,
                100.0 * f.high
            ),
        });
    }
    if map.diverged.count > 0 {
        legend.push(LegendEntry {
            color: colors[DIVERGED as usize],
            text: format!("diverged, {:.1} %", 100.0 * map.diverged.fraction),
        });
    }
    Ok(CategoryRaster {
        title: title.into(),
        x_label: "initial displacement x0 (-)".into(),
        y_label: "initial velocity x0' (-)".into(),
        x_centres: (map.grid.x0.lo, map.grid.x0.hi),
        y_centres: (map.grid.v0.lo, map.grid.v0.hi),
        nx: map.grid.x0.n,
        ny: map.grid.v0.n,
        labels: map.labels.clone(),
        colors,
        legend,
    })
}

fn fractions_plot(c: &Continuation) -> Result<Plot> {
    let x_label = match c.parameter.as_str() {
        "load" => "mean load F_m (-)",
        _ => "wear cycles N (cycles)",
    };
    let mut plot = Plot::new(
        "Basin fractions continued (global attractor ids)",
        x_label,
        "basin fraction (-)",
    );
    for g in 1..=c.global_count {
        let f = c.fractions_of(g);
        // The class where the attractor first appears.
        let label = c
            .maps
            .iter()
            .zip(&c.ids)
            .find_map(|(m, ids)| {
                ids.iter()
                    .position(|&x| x == g)
                    .map(|a| class_label(&m.attractors[a]))
            })
            .unwrap_or_default();
        let pts: Vec<(f64, f64)> = c.values.iter().copied().zip(f).collect();
        plot = plot.line(&format!("{g}: {label}"), pts);
        #[cfg(feature = "plot")]
        if let Some(s) = plot.series.last_mut() {
            s.color = category_color(g as usize - 1);
        }
    }
    plot.y_range = Some((0.0, 1.0));
    Ok(plot)
}

fn write_labels(path: &Path, maps: &[&BasinMap]) -> Result<()> {
    let mut bytes = Vec::with_capacity(maps.iter().map(|m| 2 * m.labels.len()).sum());
    for m in maps {
        for l in &m.labels {
            bytes.extend_from_slice(&l.to_le_bytes());
        }
    }
    crate::io::write_atomic(path, &bytes)?;
    Ok(())
}

fn attractor_json(map: &BasinMap, k: usize, global: Option<u32>) -> serde_json::Value {
    let a = &map.attractors[k];
    let f = &map.fractions[k];
    let (x0, v0) = map.grid.state(a.first_index);
    let mut v = serde_json::json!({
        "id": global.unwrap_or(a.id as u32),
        "class": a.class.to_string(),
        "fraction": f.fraction,
        "fraction_ci95": [f.low, f.high],
        "count": f.count,
        "points": a.points,
        "first_initial_state": [x0, v0],
    });
    // Only for a periodic attractor: gearwear's JSON holds no `null` (README), so an aperiodic
    // one has no `period` key, and its map is written.
    if let Some(n) = a.period {
        v["period"] = serde_json::json!(n);
    }
    if global.is_some() {
        v["label"] = serde_json::json!(a.id);
    }
    v
}

fn common_json(run: &BasinsRun, labels: bool, maps: usize) -> serde_json::Value {
    let s = &run.spec;
    let p = &s.base;
    let g = &s.grid;
    let mut v = serde_json::json!({
        "format": crate::version::BASINS_FORMAT,
        "model": run.model.to_string(),
        "backend": run.backend,
        "grid": {
            "x0": {"lo": g.x0.lo, "hi": g.x0.hi, "n": g.x0.n},
            "v0": {"lo": g.v0.lo, "hi": g.v0.hi, "n": g.v0.n},
            "order": "row-major: trajectory k = iv * x0.n + ix starts at (x0[ix], v0[iv])",
        },
        "parameters": {
            "load": p.load, "damping": p.damping, "fh": p.fh, "omega": p.omega,
            "backlash": p.backlash, "wear_cycles": run.cycles, "psi_rad": s.psi_rad,
        },
        "settings": {
            "periods": s.settings.periods,
            "transient": s.settings.transient,
            "poincare_points": s.settings.poincare_points,
            "steps_per_period": s.settings.steps_per_period,
            "precision": s.settings.precision.to_string(),
            "lyapunov": s.settings.lyapunov,
        },
        "matching": s.matching,
    });
    if labels {
        v["labels_file"] = serde_json::json!({
            "name": "labels.u16",
            "layout": "little-endian u16 per trajectory in grid order, one grid per value; 0 = diverged, else the map's label (attractors[].label with --continue, else attractors[].id)",
            "grids": maps,
        });
    }
    v
}

fn single_json(map: &BasinMap, run: &BasinsRun, labels: bool) -> serde_json::Value {
    let mut v = common_json(run, labels, 1);
    v["attractors"] = (0..map.attractors.len())
        .map(|k| attractor_json(map, k, None))
        .collect();
    v["diverged"] = serde_json::to_value(map.diverged).unwrap_or_default();
    v["solve_seconds"] = serde_json::json!(map.solve_seconds);
    v["match_seconds"] = serde_json::json!(map.match_seconds);
    v
}

fn continuation_json(c: &Continuation, run: &BasinsRun, labels: bool) -> serde_json::Value {
    let mut v = common_json(run, labels, c.maps.len());
    v["parameter"] = serde_json::json!(c.parameter);
    v["values"] = serde_json::json!(c.values);
    v["continuation_threshold"] = serde_json::json!(c.threshold);
    v["steps"] = c
        .maps
        .iter()
        .enumerate()
        .map(|(k, m)| {
            serde_json::json!({
                "value": c.values[k],
                "attractors": (0..m.attractors.len())
                    .map(|a| attractor_json(m, a, Some(c.ids[k][a])))
                    .collect::<Vec<_>>(),
                "diverged": m.diverged,
                "solve_seconds": m.solve_seconds,
                "match_seconds": m.match_seconds,
            })
        })
        .collect();
    v["fractions"] = (1..=c.global_count)
        .map(|g| serde_json::json!({"id": g, "fraction": c.fractions_of(g)}))
        .collect();
    v
}

fn map_text(map: &BasinMap, run: &BasinsRun, out: &mut String) {
    let n = map.grid.len();
    let _ = writeln!(
        out,
        "{} x {} = {n} initial states ({} model, backend {}): {} attractor(s)",
        map.grid.x0.n,
        map.grid.v0.n,
        run.model,
        run.backend,
        map.attractors.len()
    );
    for (a, f) in map.attractors.iter().zip(&map.fractions) {
        let p = match (&a.features, a.points.first()) {
            (Some(f), _) => format!(
                ", section mean x = {:+.5}, x' = {:+.5}, extent {:.4}",
                f.mean[0], f.mean[1], f.extent
            ),
            (None, Some(p)) => format!(" at x = {:+.5}, x' = {:+.5}", p[0], p[1]),
            (None, None) => String::new(),
        };
        let _ = writeln!(
            out,
            "  {}: {}{p}, basin fraction {:.4} (95 % [{:.4}, {:.4}])",
            a.id,
            class_label(a),
            f.fraction,
            f.low,
            f.high
        );
    }
    if map.diverged.count > 0 {
        let _ = writeln!(out, "  diverged: {:.4}", map.diverged.fraction);
    }
    let _ = writeln!(
        out,
        "integration {:.2} s, matching {:.2} s ({:.2} us per trajectory)",
        map.solve_seconds,
        map.match_seconds,
        1e6 * map.match_seconds / n as f64
    );
}
