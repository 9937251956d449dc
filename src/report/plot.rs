//! SVG plots with labelled, unit-carrying axes, written atomically. A small builder over
//! plotters so that every analysis can end in a picture with a few lines.

use crate::error::Result;
use std::path::Path;

// The drawing through plotters; without the `plot` feature a stand-in whose every plot is an
// error that says so.
#[cfg(feature = "plot")]
#[path = "plot/svg.rs"]
mod svg;
#[cfg(not(feature = "plot"))]
#[path = "plot/no_svg.rs"]
mod svg;

/// How a series is drawn.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Style {
    /// Connected line.
    Line,
    /// Dots of the given radius in pixels.
    Points(u32),
    /// Filled cells of the given width and height in data units, centred on each point
    /// (regime maps over a 2-D grid).
    Cells(f64, f64),
}

/// One named series of `(x, y)` points.
#[derive(Debug, Clone)]
pub struct Series {
    /// Legend label (empty: no legend entry).
    pub label: String,
    /// Points; non-finite ones are skipped.
    pub points: Vec<(f64, f64)>,
    /// Drawing style.
    pub style: Style,
    /// Colour as RGB.
    pub color: (u8, u8, u8),
}

/// Colours for successive series (colour-blind-friendly Okabe–Ito palette).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (230, 159, 0),
    (86, 180, 233),
    (0, 0, 0),
    (240, 228, 66),
];

/// A 2-D plot: title, axis labels with units, series, optional log-scale y.
#[derive(Debug, Clone)]
pub struct Plot {
    /// Title above the plot.
    pub title: String,
    /// X axis label, with unit (`mesh phase Y (-)`).
    pub x_label: String,
    /// Y axis label, with unit (`k (N/m)`).
    pub y_label: String,
    /// The series.
    pub series: Vec<Series>,
    /// Logarithmic y axis (non-positive values skipped).
    pub log_y: bool,
    /// Size in pixels.
    pub size: (u32, u32),
    /// Fixed x range; derived from the data when `None`.
    pub x_range: Option<(f64, f64)>,
    /// Fixed y range; derived from the data when `None`.
    pub y_range: Option<(f64, f64)>,
}

impl Plot {
    /// A new, empty plot.
    pub fn new(title: &str, x_label: &str, y_label: &str) -> Self {
        Plot {
            title: title.into(),
            x_label: x_label.into(),
            y_label: y_label.into(),
            series: Vec::new(),
            log_y: false,
            size: (900, 560),
            x_range: None,
            y_range: None,
        }
    }

    /// Add a line series (colour from the palette in order).
    pub fn line(mut self, label: &str, points: Vec<(f64, f64)>) -> Self {
        let color = PALETTE[self.series.len() % PALETTE.len()];
        self.series.push(Series {
            label: label.into(),
            points,
            style: Style::Line,
            color,
        });
        self
    }

    /// Add a point series with dots of radius `r` px.
    pub fn points(mut self, label: &str, points: Vec<(f64, f64)>, r: u32) -> Self {
        let color = PALETTE[self.series.len() % PALETTE.len()];
        self.series.push(Series {
            label: label.into(),
            points,
            style: Style::Points(r),
            color,
        });
        self
    }

    /// Add a series of filled cells of size `dx` x `dy` (data units) centred on the points.
    pub fn cells(mut self, label: &str, points: Vec<(f64, f64)>, dx: f64, dy: f64) -> Self {
        let color = PALETTE[self.series.len() % PALETTE.len()];
        self.series.push(Series {
            label: label.into(),
            points,
            style: Style::Cells(dx, dy),
            color,
        });
        self
    }

    /// Use a logarithmic y axis.
    pub fn log_y(mut self) -> Self {
        self.log_y = true;
        self
    }

    fn finite_points(&self) -> impl Iterator<Item = (f64, f64)> + '_ {
        let log_y = self.log_y;
        self.series
            .iter()
            .flat_map(|s| s.points.iter().copied())
            .filter(move |(x, y)| x.is_finite() && y.is_finite() && (!log_y || *y > 0.0))
    }

    /// The axis ranges drawn, `((x_lo, x_hi), (y_lo, y_hi))` in data units: the given ranges,
    /// else the finite points' extent padded by 5 % (a factor 1.5 on a log axis).
    pub fn ranges(&self) -> ((f64, f64), (f64, f64)) {
        let (mut x0, mut x1, mut y0, mut y1) = (f64::MAX, f64::MIN, f64::MAX, f64::MIN);
        for (x, y) in self.finite_points() {
            x0 = x0.min(x);
            x1 = x1.max(x);
            y0 = y0.min(y);
            y1 = y1.max(y);
        }
        if x0 > x1 {
            (x0, x1, y0, y1) = (0.0, 1.0, 0.0, 1.0);
        }
        let pad = |a: f64, b: f64, log: bool| {
            if log {
                let (a, b) = if a == b { (a / 2.0, b * 2.0) } else { (a, b) };
                (a / 1.5, b * 1.5)
            } else {
                let d = if b > a {
                    (b - a) * 0.05
                } else {
                    a.abs().max(1.0) * 0.05
                };
                (a - d, b + d)
            }
        };
        let xr = self.x_range.unwrap_or_else(|| pad(x0, x1, false));
        let yr = self.y_range.unwrap_or_else(|| pad(y0, y1, self.log_y));
        (xr, yr)
    }

    /// Render to an SVG string (an error naming the `plot` cargo feature in a build without it).
    pub fn to_svg(&self) -> Result<String> {
        svg::render(self)
    }

    /// Render and write atomically to `path` (an `.svg` file).
    pub fn save_svg(&self, path: &Path) -> Result<()> {
        super::write_text_atomic(path, &self.to_svg()?)
    }

    /// Render to PNG bytes (for plots too dense for a small SVG: many thousands of points; an
    /// error naming the `plot` cargo feature in a build without it).
    pub fn to_png(&self) -> Result<Vec<u8>> {
        svg::render_png(self)
    }

    /// Render and write atomically to `path` (a `.png` file).
    pub fn save_png(&self, path: &Path) -> Result<()> {
        super::write_atomic(path, &self.to_png()?)
    }
}

/// A compact tick label: `0`, `0.25`, `1.5e6`, `2e-4` (no `1000000.0`).
pub fn tick_label(v: f64) -> String {
    if v == 0.0 || !v.is_finite() {
        return "0".into();
    }
    let a = v.abs();
    if !(1e-3..1e5).contains(&a) {
        let s = format!("{v:.2e}");
        // 1.50e6 -> 1.5e6, 2.00e-4 -> 2e-4
        match s.split_once('e') {
            Some((m, e)) => {
                let m = m.trim_end_matches('0').trim_end_matches('.');
                format!("{m}e{e}")
            }
            None => s,
        }
    } else {
        let s = format!("{v:.4}");
        s.trim_end_matches('0').trim_end_matches('.').to_string()
    }
}
