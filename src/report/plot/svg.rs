//! Drawing a [`Plot`] with plotters (the `plot` cargo feature).

use super::{tick_label, Plot, Style};
use crate::error::{Error, Result};
use plotters::coord::types::RangedCoordf64;
use plotters::prelude::*;

/// Render `plot` to an SVG string.
pub(super) fn render(plot: &Plot) -> Result<String> {
    crate::report::raster::ensure_fonts()?;
    let mut out = String::new();
    {
        let root = SVGBackend::with_string(&mut out, plot.size).into_drawing_area();
        plot.draw(&root)
            .map_err(|e| Error::Numerical(format!("plot: {e}")))?;
        root.present()
            .map_err(|e| Error::Numerical(format!("plot: {e}")))?;
    }
    Ok(out)
}

/// Render `plot` to PNG bytes (plotters' bitmap backend, [`crate::report::raster`]).
pub(super) fn render_png(plot: &Plot) -> Result<Vec<u8>> {
    crate::report::raster::render_png(plot.size, |root| plot.draw(root))
}

impl Plot {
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
                    )?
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
        crate::report::raster::ensure_fonts().unwrap();
        assert!(render(many) == render(base));
    }
}
