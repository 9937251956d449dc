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
