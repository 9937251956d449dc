//! What `gearwear response` prints and plots: a table per chain (both branches side by side,
//! 4 significant digits), the jumps in words, the hysteresis bands that have width, and the
//! plot of both branches with the jumps marked.

use crate::error::Result;
use crate::io::csv::{Cell, CsvTable};
use crate::io::text::{sig, sig_keep, table};
use crate::plot::{Marker, Plot};
use crate::response::inputs::ResponseRun;
use crate::response::{Direction, Jump, ResponseResult, ResponseStep, SweptParam};
use std::fmt::Write as _;
use std::path::Path;

/// Significant digits of the tables.
pub const TABLE_DIGITS: usize = 4;
/// Significant digits of the jump lines (the size of a jump, not the branch's value).
pub const JUMP_DIGITS: usize = 3;

/// The symbol of the swept parameter in text and plots (`w_h`, `F_m`, `xi`).
pub fn symbol(p: SweptParam) -> &'static str {
    match p {
        SweptParam::Omega => "w_h",
        SweptParam::Load => "F_m",
        SweptParam::Damping => "xi",
    }
}

/// A chain's label in text and plots: `F_m = 0.04, N = 2e6 cycles` (`N = 0` unworn).
pub fn chain_label(load: f64, wear_cycles: f64) -> String {
    format!(
        "F_m = {}, N = {}{}",
        sig(load, 6),
        sig(wear_cycles, 6),
        if wear_cycles == 0.0 { "" } else { " cycles" }
    )
}

/// The text `gearwear response` prints: a header line (the sweep, the chains, `model` and
/// `backend` by name), per chain its label, a table over the swept values (RMS,
/// peak-to-peak, dynamic factor, contact-loss fraction and class of the up and the down
/// branch) and the chain's jumps and hysteresis bands.
pub fn response_text(r: &ResponseResult, chains: &[String], model: &str, backend: &str) -> String {
    let sym = symbol(r.parameter);
    let values = r
        .steps
        .iter()
        .filter(|s| s.chain == 0 && s.direction == Direction::Up)
        .count();
    let mut out = format!(
        "{sym} sweep of {values} values, {} chain{}, up and down ({model} model, backend {backend})\n",
        chains.len(),
        if chains.len() == 1 { "" } else { "s" }
    );
    for (c, label) in chains.iter().enumerate() {
        let _ = write!(out, "\nchain {}: {label}\n", c + 1);
        out += &chain_table(r, c, sym);
        for line in jump_lines(&r.jumps, c, sym) {
            let _ = writeln!(out, "{line}");
        }
        out += &band_lines(r, c, sym);
    }
    out
}

/// One chain's table: a row per swept value, the up and the down branch side by side.
fn chain_table(r: &ResponseResult, chain: usize, sym: &str) -> String {
    let of = |d: Direction| -> Vec<&ResponseStep> {
        r.steps
            .iter()
            .filter(|s| s.chain == chain && s.direction == d)
            .collect()
    };
    let (up, down) = (of(Direction::Up), of(Direction::Down));
    let class = |s: &ResponseStep| s.class.clone();
    type Column<'a> = (&'a str, &'a dyn Fn(&ResponseStep) -> String);
    let cols: [Column; 5] = [
        ("RMS", &|s| sig_keep(s.rms, TABLE_DIGITS)),
        ("p-p", &|s| sig_keep(s.peak_to_peak, TABLE_DIGITS)),
        ("dyn. factor", &|s| sig_keep(s.dynamic_factor, TABLE_DIGITS)),
        ("contact loss", &|s| {
            sig_keep(s.contact_loss_fraction, TABLE_DIGITS)
        }),
        ("class", &class),
    ];
    let mut header = vec![sym.to_string()];
    for (name, _) in &cols {
        header.push(format!("{name} up"));
        header.push(format!("{name} down"));
    }
    let rows: Vec<Vec<String>> = up
        .iter()
        .map(|u| {
            let d = down.iter().find(|d| d.value == u.value);
            let mut row = vec![sig(u.value, TABLE_DIGITS)];
            for (_, f) in &cols {
                row.push(f(u));
                row.push(d.map_or("-".into(), |d| f(d)));
            }
            row
        })
        .collect();
    let h: Vec<&str> = header.iter().map(String::as_str).collect();
    table(&h, &rows)
}

/// The chain's jumps, one line per step of a branch where any quantity jumps:
/// `up-sweep jump at w_h 0.95→0.96: RMS 0.186 → 0.259, peak-to-peak 0.7 → 0.9`.
pub fn jump_lines(jumps: &[Jump], chain: usize, sym: &str) -> Vec<String> {
    let mut lines: Vec<(Direction, f64, f64, Vec<String>)> = Vec::new();
    for j in jumps.iter().filter(|j| j.chain == chain) {
        let what = format!(
            "{} {} → {}",
            quantity_name(&j.quantity),
            sig_keep(j.before, JUMP_DIGITS),
            sig_keep(j.after, JUMP_DIGITS)
        );
        match lines
            .iter_mut()
            .find(|l| l.0 == j.direction && l.1 == j.from && l.2 == j.to)
        {
            Some(l) => l.3.push(what),
            None => lines.push((j.direction, j.from, j.to, vec![what])),
        }
    }
    // In sweep order: the up branch by rising value, then the down branch by falling value.
    lines.sort_by(|a, b| {
        let key = |l: &(Direction, f64, f64, Vec<String>)| match l.0 {
            Direction::Up => (0, l.1),
            Direction::Down => (1, -l.1),
        };
        let (ka, kb) = (key(a), key(b));
        ka.0.cmp(&kb.0).then(ka.1.total_cmp(&kb.1))
    });
    lines
        .into_iter()
        .map(|(d, from, to, what)| {
            format!(
                "{}-sweep jump at {sym} {}→{}: {}",
                match d {
                    Direction::Up => "up",
                    Direction::Down => "down",
                },
                sig(from, TABLE_DIGITS),
                sig(to, TABLE_DIGITS),
                what.join(", ")
            )
        })
        .collect()
}

fn quantity_name(q: &str) -> &str {
    match q {
        "rms" => "RMS",
        "peak_to_peak" => "peak-to-peak",
        "dynamic_factor" => "dynamic factor",
        other => other,
    }
}

/// The hysteresis bands with width, one line each; single values where the branches differ
/// in one line; a line saying the branches coincide when there is neither.
fn band_lines(r: &ResponseResult, chain: usize, sym: &str) -> String {
    let mut out = String::new();
    let hs: Vec<_> = r.hysteresis.iter().filter(|h| h.chain == chain).collect();
    for h in hs.iter().filter(|h| h.to != h.from) {
        let _ = writeln!(
            out,
            "hysteresis band {sym} {}–{}: the branches' RMS differ by up to {}",
            sig(h.from.min(h.to), TABLE_DIGITS),
            sig(h.from.max(h.to), TABLE_DIGITS),
            sig_keep(h.max_rms_difference, JUMP_DIGITS)
        );
    }
    let single: Vec<String> = hs
        .iter()
        .filter(|h| h.to == h.from)
        .map(|h| {
            format!(
                "{} (by {})",
                sig(h.from, TABLE_DIGITS),
                sig_keep(h.max_rms_difference, JUMP_DIGITS)
            )
        })
        .collect();
    if !single.is_empty() {
        let _ = writeln!(
            out,
            "the branches' RMS differ at single values: {sym} {}",
            single.join(", ")
        );
    }
    if hs.is_empty() && !r.jumps.iter().any(|j| j.chain == chain) {
        out += "no jumps, no hysteresis: the up and down branches coincide\n";
    }
    out
}

/// `response.svg`: the RMS of both branches of every chain against the swept value, jumps
/// marked by open triangles in black (a marker no curve uses).
pub fn response_plot(r: &ResponseResult, chains: &[String]) -> Plot {
    let sym = symbol(r.parameter);
    let mut plot = Plot::new(
        "Frequency response: up and down sweeps (jumps marked)",
        &format!("{sym} (-)"),
        "RMS of the dynamic transmission error x about its mean (-)",
    );
    for (c, label) in chains.iter().enumerate() {
        for (d, name) in [(Direction::Up, "up"), (Direction::Down, "down")] {
            let pts: Vec<(f64, f64)> = r
                .steps
                .iter()
                .filter(|s| s.chain == c && s.direction == d)
                .map(|s| (s.value, s.rms))
                .collect();
            plot = plot.line(&format!("{label}, {name}"), pts);
        }
    }
    let jumps: Vec<(f64, f64)> = r
        .jumps
        .iter()
        .filter(|j| j.quantity == "rms")
        .flat_map(|j| [(j.from, j.before), (j.to, j.after)])
        .collect();
    if !jumps.is_empty() {
        plot = plot.markers("jumps (RMS)", jumps, Marker::Triangle, (0, 0, 0));
    }
    plot
}

impl ResponseRun {
    /// Each chain's label in the plot and the text ([`chain_label`]).
    pub fn labels(&self) -> Vec<String> {
        let cycles = &self.cycles;
        self.loads
            .iter()
            .flat_map(|&l| cycles.iter().map(move |&n| chain_label(l, n)))
            .collect()
    }

    /// The text `gearwear response` prints ([`response_text`]).
    pub fn text(&self) -> String {
        response_text(
            &self.result,
            &self.labels(),
            &self.spec.model.to_string(),
            &self.backend,
        )
    }

    /// The JSON of `response.json` and `--json`: the keys: `steps` (with the swept name as the value's key), `jumps`,
    /// `hysteresis`, the parameters.
    pub fn json(&self) -> Result<serde_json::Value> {
        let (r, spec, model) = (&self.result, &self.spec, self.spec.model);
        let chains = self.chain_names();
        let name = spec.param.name();
        let mut steps = Vec::new();
        for s in &r.steps {
            let mut v = serde_json::to_value(s).map_err(json_err)?;
            if let Some(o) = v.as_object_mut() {
                if let Some(x) = o.remove("value") {
                    o.insert(name.to_string(), x);
                }
            }
            steps.push(v);
        }
        let p = &spec.chains[0];
        Ok(serde_json::json!({
            "format": crate::version::RESPONSE_FORMAT,
            "parameter": name,
            "model": model.to_string(),
            "chains": chains,
            "steps": steps,
            "jumps": serde_json::to_value(&r.jumps).map_err(json_err)?,
            "hysteresis": serde_json::to_value(&r.hysteresis).map_err(json_err)?,
            "periods_per_value": spec.settings.periods,
            "transient_per_value": spec.settings.transient,
            "series_samples_per_period": spec.settings.series_samples_per_period,
            "steps_per_period": spec.settings.steps_per_period,
            "damping": p.damping,
            "fh": p.fh,
            "backlash": p.backlash,
            "omega": p.omega,
        }))
    }

    /// Write `response.csv`, `response.json` and `response.svg` into `dir`.
    pub fn write(&self, dir: &Path) -> Result<()> {
        let (r, json, chains) = (&self.result, self.json()?, self.labels());
        let name = r.parameter.name();
        let mut csv = CsvTable::new(&[
            name,
            "direction",
            "chain",
            "mean",
            "rms",
            "peak_to_peak",
            "dynamic_factor",
            "contact_loss_fraction",
            "back_contact_fraction",
            "class",
            "period",
        ]);
        for s in &r.steps {
            csv.push(vec![
                Cell::Num(s.value),
                Cell::Text(format!("{:?}", s.direction).to_lowercase()),
                Cell::Int(s.chain as i64),
                Cell::Num(s.mean),
                Cell::Num(s.rms),
                Cell::Num(s.peak_to_peak),
                Cell::Num(s.dynamic_factor),
                Cell::Num(s.contact_loss_fraction),
                Cell::Num(s.back_contact_fraction),
                Cell::Text(s.class.clone()),
                s.period
                    .map_or(Cell::Text(String::new()), |p| Cell::Int(p as i64)),
            ]);
        }
        csv.write(&dir.join("response.csv"))?;
        crate::io::write_json_atomic(&dir.join("response.json"), &json)?;
        let plot = response_plot(r, &chains);
        plot.save_svg(&dir.join("response.svg"))?;
        Ok(())
    }
}

fn json_err(e: serde_json::Error) -> crate::error::Error {
    crate::error::Error::Numerical(format!("response JSON: {e}"))
}
