//! SVG plots with labelled, unit-carrying axes, written atomically. A small builder over
//! plotters so that every analysis can end in a picture with a few lines.

use crate::error::Result;
use std::path::Path;

// The drawing through plotters; without the `plot` feature a stand-in whose every plot is an
// error that says so.
#[cfg(feature = "plot")]
mod svg;
#[cfg(not(feature = "plot"))]
#[path = "no_svg.rs"]
mod svg;

/// PNG rasters (basin images, dense pictures).
#[cfg(feature = "plot")]
pub mod raster;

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
    /// Open markers of the given shape and size (half width) in pixels: points that must
    /// stand out from the curves (jumps), in a shape no curve uses.
    Marker(Marker, u32),
}

/// Marker shapes of [`Style::Marker`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Marker {
    /// An open upward triangle.
    Triangle,
    /// A diagonal cross.
    Cross,
    /// An open square.
    Square,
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

/// Colours for successive series: the Okabe–Ito colours that stand out on white (blue,
/// vermillion, bluish green, reddish purple) and four of Paul Tol's (indigo, wine, olive, then
/// black); each has a contrast ratio of at least 3:1 against white (WCAG 2.1's minimum for
/// graphics; Okabe–Ito's yellow, orange and sky blue are below it and left out).
pub const PALETTE: [(u8, u8, u8); 8] = [
    (0, 114, 178),
    (213, 94, 0),
    (0, 158, 115),
    (204, 121, 167),
    (51, 34, 136),
    (136, 34, 85),
    (153, 153, 51),
    (0, 0, 0),
];

/// The contrast ratio of a colour against white, `1.05 / (L + 0.05)` with `L` the relative
/// luminance of sRGB (WCAG 2.1, "contrast ratio" and "relative luminance").
pub fn contrast_on_white(c: (u8, u8, u8)) -> f64 {
    let lin = |v: u8| {
        let v = v as f64 / 255.0;
        if v <= 0.03928 {
            v / 12.92
        } else {
            ((v + 0.055) / 1.055).powf(2.4)
        }
    };
    let l = 0.2126 * lin(c.0) + 0.7152 * lin(c.1) + 0.0722 * lin(c.2);
    1.05 / (l + 0.05)
}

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

    /// Add a series of open markers of shape `m` in colour `color` (8 px wide).
    pub fn markers(
        mut self,
        label: &str,
        points: Vec<(f64, f64)>,
        m: Marker,
        color: (u8, u8, u8),
    ) -> Self {
        self.series.push(Series {
            label: label.into(),
            points,
            style: Style::Marker(m, 5),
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
        crate::io::write_text_atomic(path, &self.to_svg()?)
    }

    /// Render to PNG bytes (for plots too dense for a small SVG: many thousands of points; an
    /// error naming the `plot` cargo feature in a build without it).
    pub fn to_png(&self) -> Result<Vec<u8>> {
        svg::render_png(self)
    }

    /// Render and write atomically to `path` (a `.png` file).
    pub fn save_png(&self, path: &Path) -> Result<()> {
        crate::io::write_atomic(path, &self.to_png()?)
    }

    /// Where the rendered plot puts its plotting area, ticks and legend (in pixels of the
    /// `size` image), for checking a layout without reading the SVG.
    pub fn layout(&self) -> Result<Layout> {
        svg::layout(self)
    }
}

/// A pixel rectangle `[left, right) x [top, bottom)` of the image.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct PixelRect {
    /// Left edge.
    pub left: i32,
    /// Top edge.
    pub top: i32,
    /// Right edge (exclusive).
    pub right: i32,
    /// Bottom edge (exclusive).
    pub bottom: i32,
}

impl PixelRect {
    /// Whether the two rectangles share a pixel.
    pub fn intersects(&self, o: &PixelRect) -> bool {
        self.left < o.right && o.left < self.right && self.top < o.bottom && o.top < self.bottom
    }

    /// Whether the pixel `(x, y)` lies inside.
    pub fn contains(&self, x: i32, y: i32) -> bool {
        (self.left..self.right).contains(&x) && (self.top..self.bottom).contains(&y)
    }
}

/// Where a legend sits.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum LegendPlace {
    /// Inside the plotting area, in the upper right corner.
    UpperRight,
    /// Upper left.
    UpperLeft,
    /// Lower right.
    LowerRight,
    /// Lower left.
    LowerLeft,
    /// Right of the plotting area (no corner inside it was free of data).
    Outside,
}

/// The layout of a rendered plot.
#[derive(Debug, Clone)]
pub struct Layout {
    /// The plotting area (inside the axes).
    pub area: PixelRect,
    /// The axis ranges drawn, as [`Plot::ranges`].
    pub ranges: ((f64, f64), (f64, f64)),
    /// The x and y tick values.
    pub ticks: (Vec<f64>, Vec<f64>),
    /// The legend's box and place, when any series has a label.
    pub legend: Option<(PixelRect, LegendPlace)>,
}

impl Layout {
    /// The pixel of the data point `(x, y)` (a linear map of [`Layout::ranges`] onto
    /// [`Layout::area`]; log10 of `y` on a log axis).
    pub fn pixel(&self, x: f64, y: f64, log_y: bool) -> (f64, f64) {
        let ((x0, x1), (y0, y1)) = self.ranges;
        let (y, y0, y1) = if log_y {
            (y.log10(), y0.log10(), y1.log10())
        } else {
            (y, y0, y1)
        };
        let a = &self.area;
        let px = a.left as f64 + (x - x0) / (x1 - x0) * (a.right - 1 - a.left) as f64;
        let py = a.top as f64 + (y1 - y) / (y1 - y0) * (a.bottom - 1 - a.top) as f64;
        (px, py)
    }
}

/// Tick values for the axis `[lo, hi]`: the multiples `k * step` inside it, `step` one of 1, 2,
/// 2.5, 5 times a power of ten chosen for at most `max_count` ticks (at least 2 where the
/// range allows). Each value is computed as an integer times the step and rounded to the
/// step's decimals, so a tick at zero is exactly 0 (not `-5.55e-17`).
pub fn ticks(lo: f64, hi: f64, max_count: usize) -> Vec<f64> {
    let (lo, hi) = (lo.min(hi), lo.max(hi));
    if !(lo.is_finite() && hi.is_finite()) || hi <= lo {
        return if lo.is_finite() { vec![lo] } else { Vec::new() };
    }
    let max_count = max_count.max(2);
    let raw = (hi - lo) / (max_count - 1) as f64;
    let mag = 10f64.powf(raw.log10().floor());
    let step = [1.0, 2.0, 2.5, 5.0, 10.0]
        .iter()
        .map(|m| m * mag)
        .find(|s| (((hi - lo) / s).floor() as usize) < max_count)
        .unwrap_or(10.0 * mag);
    let decimals = (-(step.log10().floor()) as i32 + 1).clamp(0, 300);
    let scale = 10f64.powi(decimals);
    let (k0, k1) = ((lo / step).ceil() as i64, (hi / step).floor() as i64);
    (k0..=k1)
        .map(|k| {
            let v = k as f64 * step;
            if k == 0 {
                0.0
            } else if decimals < 17 {
                (v * scale).round() / scale
            } else {
                v
            }
        })
        .collect()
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
