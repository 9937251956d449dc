//! `gearwear basins`: basins of attraction over a grid of initial states `x0 x v0` for one
//! parameter set, the catalogue of attractors with their basin fractions (Wilson 95 %
//! intervals), the basin image as a PNG, and with `--continue` the fractions continued
//! against the wear cycles or the load.

use gearwear::backend::select::{select_backend, BackendKind};
use gearwear::basins::catalogue::{Matching, DIVERGED};
use gearwear::basins::continuation::{continue_basins, Continuation};
use gearwear::basins::{basin_map, Axis, BasinGrid, BasinMap, BasinSpec, DEFAULT_BATCH};
use gearwear::config::param::Param;
use gearwear::config::Config;
use gearwear::dynamics::{ModelKind, PhaseTable, Precision, TrajectoryParams};
use gearwear::error::Error;
use gearwear::plot::raster::{category_color, CategoryRaster, LegendEntry};
use gearwear::plot::Plot;
use std::path::{Path, PathBuf};

/// Flags of `gearwear basins`.
#[derive(Debug, clap::Args)]
pub struct Args {
    /// Initial displacements x(0) of the grid, LO:HI:N (N in [2, 4096]).
    #[arg(long, default_value = "-1:1:100", allow_hyphen_values = true)]
    pub x0: String,
    /// Initial velocities x'(0) of the grid, LO:HI:N (N in [2, 4096]).
    #[arg(long, default_value = "-1:1:100", allow_hyphen_values = true)]
    pub v0: String,
    /// Dynamic model (default `[dynamics] model`). For a model with more coordinates (`mdof`)
    /// the grid is over the mesh deflection and its velocity.
    #[arg(long, value_parser = super::model_parser())]
    pub model: Option<ModelKind>,
    /// Mean load F_m (default `dynamics.load`).
    #[arg(long, allow_negative_numbers = true)]
    pub load: Option<f64>,
    /// Mesh frequency ratio w_h (default `dynamics.omega`).
    #[arg(long, allow_negative_numbers = true)]
    pub omega: Option<f64>,
    /// Wear cycles of the pair (default 0, unworn).
    #[arg(long, allow_negative_numbers = true)]
    pub wear_cycles: Option<f64>,
    /// Continue the basin fractions against a parameter, NAME=LO:HI:N with NAME
    /// `wear_cycles` or `load` (N >= 2 values; one basin map at each).
    #[arg(long, value_name = "NAME=LO:HI:N")]
    pub r#continue: Option<String>,
    /// Mesh periods integrated per trajectory (T), transient included.
    #[arg(long, default_value_t = 400)]
    pub periods: u32,
    /// Of those, periods settling before the section is recorded.
    #[arg(long, default_value_t = 300)]
    pub transient: u32,
    /// Poincaré points recorded per trajectory (the last ones; 3 n are needed for period n).
    #[arg(long, default_value_t = 96)]
    pub points: u32,
    /// Relative tolerance of period detection and orbit identity (default 10x the
    /// classifier's return tolerance: 1e-5 in f64, 1e-3 in f32).
    #[arg(long)]
    pub tolerance: Option<f64>,
    /// Relative distance within which an unclosed section counts as converging to a
    /// catalogued orbit.
    #[arg(long, default_value_t = 1e-2)]
    pub proximity: f64,
    /// Aperiodic attractors: statistics (mean + std per component) within this fraction of
    /// the section's extent are the same attractor.
    #[arg(long, default_value_t = 0.25)]
    pub aperiodic_tolerance: f64,
    /// Continuation: attractors of neighbouring values within this Hausdorff distance (state
    /// units, max norm) are the same attractor.
    #[arg(long, default_value_t = 0.1)]
    pub continuation_threshold: f64,
    /// Integrate the tangent for the Lyapunov exponent (used to classify aperiodic
    /// attractors; without it the 0-1 test decides alone).
    #[arg(long)]
    pub lyapunov: bool,
    /// Trajectories per backend solve.
    #[arg(long, default_value_t = DEFAULT_BATCH)]
    pub batch: usize,
    /// Where to integrate: cpu, gpu or auto.
    #[arg(long, default_value = "cpu")]
    pub backend: String,
    /// Arithmetic precision (f64 default; f32 on a GPU without SHADER_F64).
    #[arg(long, default_value = "f64")]
    pub precision: Precision,
    /// Also write every trajectory's label to `labels.u16` in --out (little-endian u16, 0 =
    /// diverged, row-major: v0 rows from the lowest, x0 columns; one grid per value).
    #[arg(long)]
    pub labels: bool,
    /// Print JSON.
    #[arg(long)]
    pub json: bool,
    /// Write `basins.json` and the basin image `basins.png` (with --continue one image per
    /// value, `basins_K.png`, and `basin_fractions.svg`) into DIR.
    #[arg(long, value_name = "DIR")]
    pub out: Option<PathBuf>,
    /// Replace gearwear's files in an existing --out directory.
    #[arg(long)]
    pub force: bool,
}

/// The continued parameter.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Continued {
    WearCycles,
    Load,
}

/// Parse `NAME=LO:HI:N` of `--continue`.
fn parse_continue(text: &str) -> anyhow::Result<(Continued, Vec<f64>)> {
    let (name, rest) = text.split_once('=').ok_or_else(|| {
        Error::invalid(
            "--continue",
            format!("`{text}`"),
            "NAME=LO:HI:N with NAME wear_cycles or load",
        )
    })?;
    let (which, param) = match name.trim() {
        "wear_cycles" | "wear" => (Continued::WearCycles, Param::WearCycles),
        "load" => (Continued::Load, Param::Load),
        other => {
            return Err(Error::invalid(
                "--continue",
                format!("`{other}`"),
                "wear_cycles or load (the parameter the basin fractions are continued against)",
            )
            .into())
        }
    };
    let parts: Vec<&str> = rest.split(':').collect();
    let bad = |why: String| {
        Error::invalid(
            "--continue",
            format!("`{text}`"),
            format!("NAME=LO:HI:N with LO < HI and N an integer >= 2 ({why})"),
        )
    };
    if parts.len() != 3 {
        return Err(bad(format!("{} `:`-separated fields", parts.len())).into());
    }
    let num = |s: &str, what: &str| -> anyhow::Result<f64> {
        let v: f64 = s
            .trim()
            .parse()
            .map_err(|_| bad(format!("{what} `{s}` is not a number")))?;
        Ok(param.check(&format!("--continue {} {what}", param.name()), v)?)
    };
    let lo = num(parts[0], "LO")?;
    let hi = num(parts[1], "HI")?;
    let n: usize = parts[2]
        .trim()
        .parse()
        .map_err(|_| bad(format!("N `{}` is not a whole number", parts[2])))?;
    if n < 2 {
        return Err(Error::invalid(
            "--continue N",
            n,
            "an integer >= 2 (a continuation of one value is a single map: drop --continue)",
        )
        .into());
    }
    if n > 1000 {
        return Err(Error::invalid("--continue N", n, "an integer in [2, 1000]").into());
    }
    if lo >= hi {
        return Err(bad(format!("LO {lo} >= HI {hi}")).into());
    }
    let values = (0..n)
        .map(|k| {
            if k + 1 == n {
                hi
            } else {
                lo + (hi - lo) * (k as f64 / (n - 1) as f64)
            }
        })
        .collect();
    Ok((which, values))
}

/// Everything but the wear state and the load, fixed for a run.
struct Setup<'a> {
    config: &'a Config,
    model: ModelKind,
    base: TrajectoryParams,
    grid: BasinGrid,
    settings: gearwear::dynamics::IntegrationSettings,
    matching: Matching,
    batch: usize,
}

impl Setup<'_> {
    /// The phase table of the model after `cycles` wear cycles.
    fn table(&self, cycles: f64) -> anyhow::Result<PhaseTable> {
        let s = self.settings.steps_per_period;
        let curve = gearwear::dynamics::curve::model_stiffness(self.config, self.model, cycles)?;
        Ok(curve.table(s)?)
    }

    fn spec(&self, cycles: f64, load: f64) -> anyhow::Result<BasinSpec> {
        let base = TrajectoryParams { load, ..self.base };
        base.validate(1)?;
        Ok(BasinSpec {
            model: self.model,
            table: self.table(cycles)?,
            psi_rad: self.config.dynamics.psi_rad,
            base,
            grid: self.grid,
            settings: self.settings.clone(),
            matching: self.matching,
            batch: self.batch,
        })
    }
}

/// Run `gearwear basins`.
pub fn run(args: Args, g: &super::Global) -> anyhow::Result<()> {
    let continued = args.r#continue.as_deref().map(parse_continue).transpose()?;
    let mut files: Vec<String> = vec!["basins.json".into(), "labels.u16".into()];
    match &continued {
        None => files.push("basins.png".into()),
        Some((_, values)) => {
            files.push("basin_fractions.svg".into());
            files.extend((0..values.len()).map(|k| format!("basins_{k}.png")));
        }
    }
    let _lock = match &args.out {
        Some(d) => {
            let names: Vec<&str> = files.iter().map(|s| s.as_str()).collect();
            Some(gearwear::io::outdir::OutputDir::for_files(
                d, "basins", args.force, &names,
            )?)
        }
        None => None,
    };
    if args.labels && args.out.is_none() {
        return Err(Error::invalid(
            "--labels",
            "without --out",
            "with --out DIR (labels.u16 is written there)",
        )
        .into());
    }
    let config = Config::load(g.config.as_deref())?;
    let d = &config.dynamics;
    let grid = BasinGrid {
        x0: Axis::parse("--x0", &args.x0)?,
        v0: Axis::parse("--v0", &args.v0)?,
    };
    grid.validate()?;
    let model = args.model.unwrap_or(d.model);
    let mut base = d.params();
    if let Some(l) = args.load {
        base.load = Param::Load.check("--load", l)?;
    }
    if let Some(w) = args.omega {
        base.omega = Param::Omega.check("--omega", w)?;
    }
    let cycles = match args.wear_cycles {
        Some(n) => Param::WearCycles.check("--wear-cycles", n)?,
        None => 0.0,
    };
    base.model_params = model.setup(&config)?.model_params;
    if args.periods == 0 {
        return Err(Error::invalid(
            "--periods",
            0,
            ">= 1 (mesh periods integrated; T = 0 records nothing)",
        )
        .into());
    }
    let mut settings =
        gearwear::dynamics::recording_settings(d.steps_per_period, args.periods, args.transient);
    settings.poincare_points = args.points;
    settings.series_samples_per_period = 0;
    settings.series_periods = 0;
    settings.lyapunov = args.lyapunov;
    settings.precision = args.precision;
    let mut matching = Matching::default_for(args.precision);
    if let Some(t) = args.tolerance {
        matching.tolerance = t;
    }
    matching.proximity = args.proximity;
    matching.aperiodic = args.aperiodic_tolerance;
    let setup = Setup {
        config: &config,
        model,
        base,
        grid,
        settings,
        matching,
        batch: args.batch,
    };
    // Check everything before a backend is opened.
    let first = setup.spec(
        match &continued {
            Some((Continued::WearCycles, v)) => v[0],
            _ => cycles,
        },
        match &continued {
            Some((Continued::Load, v)) => v[0],
            _ => base.load,
        },
    )?;
    first.validate()?;
    let kind: BackendKind = args.backend.parse()?;
    let (backend, warning) = select_backend(kind, None, args.precision)?;
    if let Some(w) = warning {
        eprintln!("warning: {w}");
    }
    let meta = Meta {
        model,
        backend: backend.name(),
        spec: &first,
        cycles,
    };
    match continued {
        None => {
            let quiet = args.json;
            let map = basin_map(&first, backend.as_ref(), &|done, total| {
                if !quiet && total > first.batch_len() {
                    eprintln!("basins: {done} of {total} initial states");
                }
            })?;
            let json = single_json(&map, &meta, args.labels);
            if let Some(dir) = &args.out {
                gearwear::io::write_json_atomic(&dir.join("basins.json"), &json)?;
                raster(&map, &meta, None, &title(&meta, None))?
                    .save_png(&dir.join("basins.png"))?;
                if args.labels {
                    write_labels(&dir.join("labels.u16"), &[&map])?;
                }
                if !args.json {
                    eprintln!(
                        "wrote basins.json, basins.png{} to {}",
                        if args.labels { ", labels.u16" } else { "" },
                        dir.display()
                    );
                }
            }
            if args.json {
                println!("{}", serde_json::to_string_pretty(&json)?);
                return Ok(());
            }
            print_map(&map, &meta);
        }
        Some((which, values)) => {
            let name = match which {
                Continued::WearCycles => "wear_cycles",
                Continued::Load => "load",
            };
            let c = continue_basins(
                name,
                &values,
                &|v| {
                    let (n, l) = match which {
                        Continued::WearCycles => (v, base.load),
                        Continued::Load => (cycles, v),
                    };
                    setup.spec(n, l).map_err(|e| match e.downcast::<Error>() {
                        Ok(e) => e,
                        Err(e) => Error::Numerical(e.to_string()),
                    })
                },
                backend.as_ref(),
                args.continuation_threshold,
                &|k, done, total| {
                    if !args.json && done == total {
                        eprintln!("basins: value {} of {} done", k + 1, values.len());
                    }
                },
            )?;
            let json = continuation_json(&c, &meta, args.labels);
            if let Some(dir) = &args.out {
                gearwear::io::write_json_atomic(&dir.join("basins.json"), &json)?;
                for (k, m) in c.maps.iter().enumerate() {
                    let t = title(&meta, Some((name, c.values[k])));
                    raster(m, &meta, Some(&c.ids[k]), &t)?
                        .save_png(&dir.join(format!("basins_{k}.png")))?;
                }
                fractions_plot(&c)?.save_svg(&dir.join("basin_fractions.svg"))?;
                if args.labels {
                    let maps: Vec<&BasinMap> = c.maps.iter().collect();
                    write_labels(&dir.join("labels.u16"), &maps)?;
                }
                if !args.json {
                    eprintln!(
                        "wrote basins.json, basin_fractions.svg, basins_0..{}.png{} to {}",
                        c.maps.len() - 1,
                        if args.labels { ", labels.u16" } else { "" },
                        dir.display()
                    );
                }
            }
            if args.json {
                println!("{}", serde_json::to_string_pretty(&json)?);
                return Ok(());
            }
            for (k, m) in c.maps.iter().enumerate() {
                println!("{name} = {}:", c.values[k]);
                for (a, f) in m.attractors.iter().zip(&m.fractions) {
                    println!(
                        "  attractor {} ({}): {:.4} [{:.4}, {:.4}]",
                        c.ids[k][a.id as usize - 1],
                        class_label(a),
                        f.fraction,
                        f.low,
                        f.high
                    );
                }
                if m.diverged.count > 0 {
                    println!("  diverged: {:.4}", m.diverged.fraction);
                }
            }
        }
    }
    Ok(())
}

/// What every output names beside the map.
struct Meta<'a> {
    model: ModelKind,
    backend: String,
    spec: &'a BasinSpec,
    cycles: f64,
}

fn class_label(a: &gearwear::basins::catalogue::Attractor) -> String {
    match a.period {
        Some(n) => format!("periodic-{n}"),
        None => a.class.to_string(),
    }
}

fn title(meta: &Meta, at: Option<(&str, f64)>) -> String {
    let p = &meta.spec.base;
    let wear = |n: f64| {
        if n == 0.0 {
            "unworn".to_string()
        } else {
            format!("{n:.3e} wear cycles")
        }
    };
    let (load, n) = match at {
        Some(("load", v)) => (v, meta.cycles),
        Some((_, v)) => (p.load, v),
        None => (p.load, meta.cycles),
    };
    format!(
        "Basins of attraction: {} model, w_h = {}, F_m = {load}, {}",
        meta.model,
        p.omega,
        wear(n)
    )
}

/// The basin image: colour of global id (or local id) per attractor, grey for diverged.
fn raster(
    map: &BasinMap,
    meta: &Meta,
    global: Option<&[u32]>,
    title: &str,
) -> anyhow::Result<CategoryRaster> {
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
    let _ = meta;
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

fn fractions_plot(c: &Continuation) -> anyhow::Result<Plot> {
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
        if let Some(s) = plot.series.last_mut() {
            s.color = category_color(g as usize - 1);
        }
    }
    plot.y_range = Some((0.0, 1.0));
    Ok(plot)
}

fn write_labels(path: &Path, maps: &[&BasinMap]) -> anyhow::Result<()> {
    let mut bytes = Vec::with_capacity(maps.iter().map(|m| 2 * m.labels.len()).sum());
    for m in maps {
        for l in &m.labels {
            bytes.extend_from_slice(&l.to_le_bytes());
        }
    }
    gearwear::io::write_atomic(path, &bytes)?;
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

fn common_json(meta: &Meta, labels: bool, maps: usize) -> serde_json::Value {
    let s = meta.spec;
    let p = &s.base;
    let g = &s.grid;
    let mut v = serde_json::json!({
        "format": gearwear::version::BASINS_FORMAT,
        "model": meta.model.to_string(),
        "backend": meta.backend,
        "grid": {
            "x0": {"lo": g.x0.lo, "hi": g.x0.hi, "n": g.x0.n},
            "v0": {"lo": g.v0.lo, "hi": g.v0.hi, "n": g.v0.n},
            "order": "row-major: trajectory k = iv * x0.n + ix starts at (x0[ix], v0[iv])",
        },
        "parameters": {
            "load": p.load, "damping": p.damping, "fh": p.fh, "omega": p.omega,
            "backlash": p.backlash, "wear_cycles": meta.cycles, "psi_rad": s.psi_rad,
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

fn single_json(map: &BasinMap, meta: &Meta, labels: bool) -> serde_json::Value {
    let mut v = common_json(meta, labels, 1);
    v["attractors"] = (0..map.attractors.len())
        .map(|k| attractor_json(map, k, None))
        .collect();
    v["diverged"] = serde_json::to_value(map.diverged).unwrap_or_default();
    v["solve_seconds"] = serde_json::json!(map.solve_seconds);
    v["match_seconds"] = serde_json::json!(map.match_seconds);
    v
}

fn continuation_json(c: &Continuation, meta: &Meta, labels: bool) -> serde_json::Value {
    let mut v = common_json(meta, labels, c.maps.len());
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

fn print_map(map: &BasinMap, meta: &Meta) {
    let n = map.grid.len();
    println!(
        "{} x {} = {n} initial states ({} model, backend {}): {} attractor(s)",
        map.grid.x0.n,
        map.grid.v0.n,
        meta.model,
        meta.backend,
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
        println!(
            "  {}: {}{p}, basin fraction {:.4} (95 % [{:.4}, {:.4}])",
            a.id,
            class_label(a),
            f.fraction,
            f.low,
            f.high
        );
    }
    if map.diverged.count > 0 {
        println!("  diverged: {:.4}", map.diverged.fraction);
    }
    println!(
        "integration {:.2} s, matching {:.2} s ({:.2} us per trajectory)",
        map.solve_seconds,
        map.match_seconds,
        1e6 * map.match_seconds / n as f64
    );
}
