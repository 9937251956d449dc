//! Drawing a [`Plot`] with plotters (the `plot` cargo feature).

use super::{tick_label, ticks, Layout, LegendPlace, Marker, PixelRect, Plot, Style};
use crate::error::{Error, Result};
use plotters::coord::ranged1d::{DefaultFormatting, KeyPointHint, Ranged};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// A linear axis whose grid lines and labels sit at given tick values (ours, [`ticks`]:
/// multiples of the step, so zero is exactly 0) instead of plotters' own.
#[derive(Clone)]
struct Axis {
    lo: f64,
    hi: f64,
    ticks: Vec<f64>,
}

impl Ranged for Axis {
    type FormatOption = DefaultFormatting;
    type ValueType = f64;

    fn map(&self, value: &f64, limit: (i32, i32)) -> i32 {
        RangedCoordf64::from(self.lo..self.hi).map(value, limit)
    }

    fn key_points<Hint: KeyPointHint>(&self, _hint: Hint) -> Vec<f64> {
        self.ticks.clone()
    }

    fn range(&self) -> std::ops::Range<f64> {
        self.lo..self.hi
    }
}

/// Ticks per axis at most.
const MAX_TICKS: usize = 8;
/// Legend text size (px), row height, swatch width, padding inside the box and gap to the axes.
const LEGEND_FONT_PX: u32 = 14;
const LEGEND_ROW_PX: i32 = 18;
const LEGEND_SWATCH_PX: i32 = 18;
const LEGEND_PAD_PX: i32 = 6;
const LEGEND_INSET_PX: i32 = 6;

/// Render `plot` to an SVG string.
pub(super) fn render(plot: &Plot) -> Result<String> {
    Ok(render_with_layout(plot)?.0)
}

/// The layout `render` draws.
pub(super) fn layout(plot: &Plot) -> Result<Layout> {
    Ok(render_with_layout(plot)?.1)
}

fn render_with_layout(plot: &Plot) -> Result<(String, Layout)> {
    crate::plot::raster::ensure_fonts()?;
    let mut out = String::new();
    let layout;
    {
        let root = SVGBackend::with_string(&mut out, plot.size).into_drawing_area();
        layout = plot
            .draw(&root)
            .map_err(|e| Error::Numerical(format!("plot: {e}")))?;
        root.present()
            .map_err(|e| Error::Numerical(format!("plot: {e}")))?;
    }
    Ok((out, layout))
}

/// Render `plot` to PNG bytes (plotters' bitmap backend, [`crate::plot::raster`]).
pub(super) fn render_png(plot: &Plot) -> Result<Vec<u8>> {
    crate::plot::raster::render_png(plot.size, |root| plot.draw(root).map(|_| ()))
}

type Chart<'a, DB> = ChartContext<'a, DB, Cartesian2d<Axis, Axis>>;
/// A chart with its x and y ticks.
type Built<'a, DB> = (Chart<'a, DB>, Vec<f64>, Vec<f64>);
type DrawResult<T, DB> =
    std::result::Result<T, DrawingAreaErrorKind<<DB as DrawingBackend>::ErrorType>>;

impl Plot {
    /// The axes in drawing units: the data ranges, with log10 of `y` on a log axis.
    fn axes(&self) -> ((f64, f64), (f64, f64)) {
        let ((x0, x1), (y0, y1)) = self.ranges();
        if self.log_y {
            ((x0, x1), (y0.log10(), y1.log10()))
        } else {
            ((x0, x1), (y0, y1))
        }
    }

    /// The y ticks in drawing units: whole decades on a log axis (1, 2, 5 per decade when
    /// fewer than two decades lie inside), else [`ticks`].
    fn y_ticks(&self, lo: f64, hi: f64) -> Vec<f64> {
        if !self.log_y {
            return ticks(lo, hi, MAX_TICKS);
        }
        let decades: Vec<f64> = ticks(lo, hi, MAX_TICKS)
            .into_iter()
            .filter(|v| v.fract() == 0.0)
            .collect();
        if decades.len() >= 2 {
            return decades;
        }
        // 1-2-5 ticks within a few decades only: a non-finite or very wide log range (a
        // diverged trajectory's spectrum) keeps the decade ticks, never a tick per decade of
        // an unbounded range.
        if !(lo.is_finite() && hi.is_finite()) || hi - lo > MAX_TICKS as f64 {
            return decades;
        }
        let (k0, k1) = (lo.floor() as i32, hi.ceil() as i32);
        (k0..=k1)
            .flat_map(|k| [1.0f64, 2.0, 5.0].map(|m| (m * 10f64.powi(k)).log10()))
            .filter(|v| (lo..=hi).contains(v))
            .collect()
    }

    fn build_chart<'a, DB: DrawingBackend>(
        &self,
        area: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> DrawResult<Built<'a, DB>, DB> {
        let ((x0, x1), (y0, y1)) = self.axes();
        let (xt, yt) = (ticks(x0, x1, MAX_TICKS), self.y_ticks(y0, y1));
        let chart = ChartBuilder::on(area)
            .margin(12)
            .x_label_area_size(45)
            .y_label_area_size(80)
            .build_cartesian_2d(
                Axis {
                    lo: x0,
                    hi: x1,
                    ticks: xt.clone(),
                },
                Axis {
                    lo: y0,
                    hi: y1,
                    ticks: yt.clone(),
                },
            )?;
        Ok((chart, xt, yt))
    }

    /// Draw the plot; the legend goes into the first corner of the plotting area whose box
    /// covers no drawn data (upper right, upper left, lower right, lower left), else to the
    /// right of the plotting area, which then narrows to make room.
    pub(super) fn draw<DB: DrawingBackend>(
        &self,
        root: &DrawingArea<DB, plotters::coord::Shift>,
    ) -> std::result::Result<Layout, DrawingAreaErrorKind<DB::ErrorType>> {
        root.fill(&WHITE)?;
        let body = root.titled(&self.title, ("sans-serif", 20))?;
        let labels: Vec<&super::Series> =
            self.series.iter().filter(|s| !s.label.is_empty()).collect();
        let font: TextStyle = ("sans-serif", LEGEND_FONT_PX).into();
        let mut text_w = 0;
        for s in &labels {
            text_w = text_w.max(root.estimate_text_size(&s.label, &font)?.0 as i32);
        }
        let legend_size = (
            2 * LEGEND_PAD_PX + LEGEND_SWATCH_PX + LEGEND_PAD_PX + text_w,
            2 * LEGEND_PAD_PX + LEGEND_ROW_PX * labels.len() as i32,
        );
        let (mut chart, mut xt, mut yt) = self.build_chart(&body)?;
        let mut place = None;
        if !labels.is_empty() {
            let area = plot_area(&chart);
            let obstacles = self.obstacles(&chart);
            place = corners(&area, legend_size)
                .into_iter()
                .find(|(r, _)| !obstacles.iter().any(|o| o.intersects(r)));
            if place.is_none() {
                let (w, _) = body.dim_in_pixel();
                let keep = (w as i32 - legend_size.0 - 2 * LEGEND_INSET_PX).max(w as i32 / 2);
                let (left, _) = body.split_horizontally(keep);
                (chart, xt, yt) = self.build_chart(&left)?;
                let a = plot_area(&chart);
                let left_px = body.get_base_pixel().0 + keep + LEGEND_INSET_PX;
                let rect = PixelRect {
                    left: left_px,
                    top: a.top,
                    right: left_px + legend_size.0,
                    bottom: a.top + legend_size.1,
                };
                place = Some((rect, LegendPlace::Outside));
            }
        }
        let fmt_y = |v: &f64| {
            if self.log_y {
                format!("{:.1e}", 10f64.powf(*v))
            } else {
                tick_label(*v)
            }
        };
        chart
            .configure_mesh()
            .x_desc(&self.x_label)
            .y_desc(&self.y_label)
            .x_label_formatter(&|v| tick_label(*v))
            .y_label_formatter(&fmt_y)
            .draw()?;
        self.draw_series(&mut chart)?;
        if let Some((rect, _)) = place {
            draw_legend(root, &labels, rect, &font)?;
        }
        let yt = if self.log_y {
            yt.iter().map(|v| 10f64.powf(*v)).collect()
        } else {
            yt
        };
        Ok(Layout {
            area: plot_area(&chart),
            ranges: self.ranges(),
            ticks: (xt, yt),
            legend: place,
        })
    }

    /// The points of a series in drawing units (log10 of `y` on a log axis), non-finite ones
    /// (and non-positive ones on a log axis) left out.
    fn drawn_points(&self, s: &super::Series) -> Vec<(f64, f64)> {
        let log_y = self.log_y;
        s.points
            .iter()
            .copied()
            .filter(|(x, y)| x.is_finite() && y.is_finite() && (!log_y || *y > 0.0))
            .map(|(x, y)| (x, if log_y { y.log10() } else { y }))
            .collect()
    }

    /// A cell's corners in drawing units, clipped to the axes (a regime map's first row at
    /// 0 cycles is drawn from the axis at 0, not below it).
    fn cell(&self, x: f64, y: f64, dx: f64, dy: f64) -> Option<[(f64, f64); 2]> {
        let ((x0, x1), (y0, y1)) = self.axes();
        let (mut lo, mut hi) = (y - dy / 2.0, y + dy / 2.0);
        if self.log_y {
            let (l, h) = (self.ranges().1 .0, self.ranges().1 .1);
            lo = lo.max(l).log10();
            hi = hi.min(h).log10();
        }
        let r = [
            ((x - dx / 2.0).max(x0), lo.max(y0)),
            ((x + dx / 2.0).min(x1), hi.min(y1)),
        ];
        (r[0].0 < r[1].0 && r[0].1 < r[1].1).then_some(r)
    }

    /// Pixel boxes of everything the series draw: each dot or marker, each cell, and every
    /// line segment sampled at least every 2 px.
    fn obstacles<DB: DrawingBackend>(&self, chart: &Chart<'_, DB>) -> Vec<PixelRect> {
        let mut out = Vec::new();
        let px = |x: i32, y: i32, r: i32| PixelRect {
            left: x - r,
            top: y - r,
            right: x + r + 1,
            bottom: y + r + 1,
        };
        for s in &self.series {
            let pts = self.drawn_points(s);
            let c: Vec<(i32, i32)> = pts.iter().map(|p| chart.backend_coord(p)).collect();
            match s.style {
                Style::Line => {
                    for w in c.windows(2) {
                        let (dx, dy) = ((w[1].0 - w[0].0) as f64, (w[1].1 - w[0].1) as f64);
                        let n = (dx.abs().max(dy.abs()) / 2.0).ceil().max(1.0) as i32;
                        for k in 0..=n {
                            let t = k as f64 / n as f64;
                            let (x, y) = (w[0].0 as f64 + t * dx, w[0].1 as f64 + t * dy);
                            out.push(px(x.round() as i32, y.round() as i32, 1));
                        }
                    }
                    if let [only] = c[..] {
                        out.push(px(only.0, only.1, 1));
                    }
                }
                Style::Points(r) => out.extend(c.iter().map(|&(x, y)| px(x, y, r as i32))),
                Style::Marker(_, r) => out.extend(c.iter().map(|&(x, y)| px(x, y, r as i32 + 1))),
                Style::Cells(dx, dy) => {
                    for &(x, y) in &s.points {
                        if let Some([a, b]) = self.cell(x, y, dx, dy) {
                            let (a, b) = (chart.backend_coord(&a), chart.backend_coord(&b));
                            out.push(PixelRect {
                                left: a.0.min(b.0),
                                top: a.1.min(b.1),
                                right: a.0.max(b.0) + 1,
                                bottom: a.1.max(b.1) + 1,
                            });
                        }
                    }
                }
            }
        }
        out
    }

    fn draw_series<DB: DrawingBackend>(
        &self,
        chart: &mut Chart<'_, DB>,
    ) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
        for s in &self.series {
            let pts = self.drawn_points(s);
            let c = RGBColor(s.color.0, s.color.1, s.color.2);
            match s.style {
                Style::Line => {
                    chart.draw_series(LineSeries::new(pts, c.stroke_width(1)))?;
                }
                Style::Points(r) => {
                    // Points that land on the same pixel draw the same disc: each is drawn once
                    // (the picture is the same; a dense diagram has a few points per pixel).
                    let coords: Vec<(i32, i32)> =
                        pts.iter().map(|p| chart.backend_coord(p)).collect();
                    let keep = first_of_each_pixel(&coords);
                    chart.draw_series(
                        pts.into_iter()
                            .zip(keep)
                            .filter(|(_, k)| *k)
                            .map(|(p, _)| Circle::new(p, r, c.filled())),
                    )?;
                }
                Style::Marker(m, r) => {
                    let style = c.stroke_width(2);
                    let r = r as i32;
                    chart.draw_series(
                        pts.into_iter()
                            .map(|p| EmptyElement::at(p) + marker_path(m, r, style)),
                    )?;
                }
                Style::Cells(dx, dy) => {
                    let cells: Vec<[(f64, f64); 2]> = s
                        .points
                        .iter()
                        .filter(|(x, y)| x.is_finite() && y.is_finite())
                        .filter_map(|&(x, y)| self.cell(x, y, dx, dy))
                        .collect();
                    chart.draw_series(cells.into_iter().map(|r| Rectangle::new(r, c.filled())))?;
                }
            }
        }
        Ok(())
    }
}

/// A marker's outline around the origin, `r` px from its centre to its corners.
fn marker_path(m: Marker, r: i32, style: ShapeStyle) -> PathElement<(i32, i32)> {
    let pts = match m {
        Marker::Triangle => vec![(0, -r), (r, r * 3 / 4), (-r, r * 3 / 4), (0, -r)],
        Marker::Square => vec![(-r, -r), (r, -r), (r, r), (-r, r), (-r, -r)],
        Marker::Cross => vec![(-r, -r), (r, r), (0, 0), (r, -r), (-r, r)],
    };
    PathElement::new(pts, style)
}

/// The plotting area of a chart in image pixels.
fn plot_area<DB: DrawingBackend>(chart: &Chart<'_, DB>) -> PixelRect {
    let (x, y) = chart.plotting_area().get_pixel_range();
    PixelRect {
        left: x.start,
        top: y.start,
        right: x.end,
        bottom: y.end,
    }
}

/// The four inner corners a legend of `size` px may take, in the order tried.
fn corners(a: &PixelRect, size: (i32, i32)) -> Vec<(PixelRect, LegendPlace)> {
    let (w, h) = size;
    let i = LEGEND_INSET_PX;
    let rect = |left: i32, top: i32| PixelRect {
        left,
        top,
        right: left + w,
        bottom: top + h,
    };
    let (l, r, t, b) = (a.left + i, a.right - i - w, a.top + i, a.bottom - i - h);
    if r < l || b < t {
        return Vec::new();
    }
    vec![
        (rect(r, t), LegendPlace::UpperRight),
        (rect(l, t), LegendPlace::UpperLeft),
        (rect(r, b), LegendPlace::LowerRight),
        (rect(l, b), LegendPlace::LowerLeft),
    ]
}

/// The legend box: white, a black border, one row per labelled series (its swatch: a line,
/// a dot, a marker or a filled square, as the series is drawn).
fn draw_legend<DB: DrawingBackend>(
    root: &DrawingArea<DB, plotters::coord::Shift>,
    labels: &[&super::Series],
    rect: PixelRect,
    font: &TextStyle<'_>,
) -> std::result::Result<(), DrawingAreaErrorKind<DB::ErrorType>> {
    let (l, t) = (rect.left, rect.top);
    root.draw(&Rectangle::new(
        [(l, t), (rect.right - 1, rect.bottom - 1)],
        WHITE.filled(),
    ))?;
    root.draw(&Rectangle::new(
        [(l, t), (rect.right - 1, rect.bottom - 1)],
        BLACK.stroke_width(1),
    ))?;
    for (k, s) in labels.iter().enumerate() {
        let c = RGBColor(s.color.0, s.color.1, s.color.2);
        let y = t + LEGEND_PAD_PX + LEGEND_ROW_PX * k as i32 + LEGEND_ROW_PX / 2;
        let x = l + LEGEND_PAD_PX;
        let mid = (x + LEGEND_SWATCH_PX / 2, y);
        match s.style {
            Style::Line => root.draw(&PathElement::new(
                vec![(x, y), (x + LEGEND_SWATCH_PX, y)],
                c.stroke_width(2),
            ))?,
            Style::Points(_) => root.draw(&Circle::new(mid, 4, c.filled()))?,
            Style::Marker(m, r) => {
                root.draw(&(EmptyElement::at(mid) + marker_path(m, r as i32, c.stroke_width(2))))?
            }
            Style::Cells(..) => root.draw(&Rectangle::new(
                [(x + 2, y - 6), (x + LEGEND_SWATCH_PX - 2, y + 6)],
                c.filled(),
            ))?,
        }
        root.draw(&Text::new(
            s.label.clone(),
            (x + LEGEND_SWATCH_PX + LEGEND_PAD_PX, y),
            font.clone().pos(plotters::style::text_anchor::Pos::new(
                plotters::style::text_anchor::HPos::Left,
                plotters::style::text_anchor::VPos::Center,
            )),
        ))?;
    }
    Ok(())
}

/// For each pixel coordinate, whether it is the first with its value (a bitmap over the
/// coordinates' bounding box; every one is kept when that box is implausibly large).
fn first_of_each_pixel(coords: &[(i32, i32)]) -> Vec<bool> {
    let Some(&(x0, y0)) = coords.first() else {
        return Vec::new();
    };
    let (mut lo, mut hi) = ((x0, y0), (x0, y0));
    for &(x, y) in coords {
        lo = (lo.0.min(x), lo.1.min(y));
        hi = (hi.0.max(x), hi.1.max(y));
    }
    let w = (hi.0 as i64 - lo.0 as i64 + 1) as u64;
    let h = (hi.1 as i64 - lo.1 as i64 + 1) as u64;
    if w.saturating_mul(h) > 1 << 26 {
        return vec![true; coords.len()];
    }
    let mut seen = vec![0u64; (w * h).div_ceil(64) as usize];
    coords
        .iter()
        .map(|&(x, y)| {
            let bit = (y - lo.1) as u64 * w + (x - lo.0) as u64;
            let (word, mask) = ((bit / 64) as usize, 1u64 << (bit % 64));
            let first = seen[word] & mask == 0;
            seen[word] |= mask;
            first
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_point_per_pixel_and_the_same_picture() {
        assert_eq!(
            first_of_each_pixel(&[(3, 4), (3, 4), (-2, 9), (3, 5), (-2, 9), (3, 4)]),
            vec![true, false, true, true, false, false]
        );
        // A plot with each point three times (and near-duplicates a thousandth of a pixel
        // apart) renders to the same pixels as the plot of the distinct points.
        let base: Vec<(f64, f64)> = (0..500)
            .map(|i| (i as f64 / 499.0, (i as f64 * 0.37).sin()))
            .collect();
        let mut many = Vec::new();
        for &(x, y) in &base {
            many.extend([(x, y), (x + 1e-9, y), (x, y - 1e-9)]);
        }
        let render = |pts: Vec<(f64, f64)>| {
            let mut buf = vec![255u8; 3 * 400 * 300];
            let plot = Plot::new("t", "x (-)", "y (-)").points("", pts, 1);
            {
                let root = BitMapBackend::with_buffer(&mut buf, (400, 300)).into_drawing_area();
                plot.draw(&root).unwrap();
                root.present().unwrap();
            }
            buf
        };
        crate::plot::raster::ensure_fonts().unwrap();
        assert!(render(many) == render(base));
    }
}
