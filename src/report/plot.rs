//! SVG plots with labelled, unit-carrying axes, written atomically. A small builder over
//! plotters so that every analysis can end in a picture with a few lines.

use crate::error::{Error, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;
use std::path::Path;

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

    fn ranges(&self) -> ((f64, f64), (f64, f64)) {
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

    /// Render to an SVG string.
    pub fn to_svg(&self) -> Result<String> {
        super::raster::ensure_fonts()?;
        let mut out = String::new();
        {
            let root = SVGBackend::with_string(&mut out, self.size).into_drawing_area();
            self.draw(&root)
                .map_err(|e| Error::Numerical(format!("plot: {e}")))?;
            root.present()
                .map_err(|e| Error::Numerical(format!("plot: {e}")))?;
        }
        Ok(out)
    }

    /// Render and write atomically to `path` (an `.svg` file).
    pub fn save_svg(&self, path: &Path) -> Result<()> {
        super::write_text_atomic(path, &self.to_svg()?)
    }

    /// Render to PNG bytes (for plots too dense for a small SVG: many thousands of points).
    pub fn to_png(&self) -> Result<Vec<u8>> {
        super::raster::render_png(self.size, |root| self.draw(root))
    }

    /// Render and write atomically to `path` (a `.png` file).
    pub fn save_png(&self, path: &Path) -> Result<()> {
        super::write_atomic(path, &self.to_png()?)
    }

    fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let ((x0, x1), (y0, y1)) = self.ranges();
        let mut builder = ChartBuilder::on(root);
        builder
            .caption(&self.title, ("sans-serif", 20))
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80);
        if self.log_y {
            let mut chart = builder.build_cartesian_2d(x0..x1, (y0..y1).log_scale())?;
            chart
                .configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .x_label_formatter(&|v| tick_label(*v))
                .y_label_formatter(&|v| format!("{v:.1e}"))
                .draw()?;
            self.draw_series(&mut chart)
        } else {
            let mut chart = builder.build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .x_label_formatter(&|v| tick_label(*v))
                .y_label_formatter(&|v| tick_label(*v))
                .draw()?;
            self.draw_series(&mut chart)
        }
    }

    fn draw_series<'a, DB, Y>(
        &self,
        chart: &mut ChartContext<'a, DB, Cartesian2d<RangedCoordf64, Y>>,
    ) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>>
    where
        DB: DrawingBackend + 'a,
        Y: Ranged<ValueType = f64>,
    {
        let log_y = self.log_y;
        for s in &self.series {
            let pts: Vec<(f64, f64)> = s
                .points
                .iter()
                .copied()
                .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log_y || *y > 0.0))
                .collect();
            let c = RGBColor(s.color.0, s.color.1, s.color.2);
            let anno = match s.style {
                Style::Line => chart.draw_series(LineSeries::new(pts, c.stroke_width(1)))?,
                Style::Points(r) => {
                    chart.draw_series(pts.into_iter().map(|p| Circle::new(p, r, c.filled())))?
                }
                Style::Cells(dx, dy) => chart.draw_series(pts.into_iter().map(|(x, y)| {
                    Rectangle::new(
                        [(x - dx / 2.0, y - dy / 2.0), (x + dx / 2.0, y + dy / 2.0)],
                        c.filled(),
                    )
                }))?,
            };
            if !s.label.is_empty() {
                anno.label(s.label.clone()).legend(move |(x, y)| {
                    Rectangle::new([(x, y - 4), (x + 14, y + 4)], c.filled())
                });
            }
        }
        if self.series.iter().any(|s| !s.label.is_empty()) {
            chart
                .configure_series_labels()
                .background_style(WHITE.mix(0.85))
                .border_style(BLACK)
                .draw()?;
        }
        Ok(())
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
