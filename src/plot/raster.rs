//! PNG rasters for dense pictures (issue 10): basin images with one colour per attractor, and
//! plots with too many points for a small SVG (a bifurcation diagram of 2·10^5 points is 19 MB
//! as SVG and a few hundred kB as PNG). Line plots stay SVG ([`super`]).
//!
//! Text is drawn with DejaVu Sans compiled into the binary (the `dejavu` crate), registered
//! with plotters' `ab_glyph` font backend once per process, so a PNG looks the same on every
//! machine and no system font is needed. The image is rendered into memory and encoded as PNG
//! (the `png` crate) so that it is written atomically like every other output file.

use crate::error::{Error, Result};
use plotters::prelude::*;
use std::path::Path;

/// The font family every plot asks for.
pub const FONT_FAMILY: &str = "sans-serif";

/// Register the compiled-in font with plotters (idempotent; every drawing path calls it).
pub fn ensure_fonts() -> Result<()> {
    static DONE: std::sync::OnceLock<std::result::Result<(), String>> = std::sync::OnceLock::new();
    DONE.get_or_init(|| {
        plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, dejavu::sans::regular())
            .map_err(|_| "the compiled-in DejaVu Sans font cannot be read".to_string())?;
        plotters::style::register_font(FONT_FAMILY, FontStyle::Bold, dejavu::sans::bold())
            .map_err(|_| "the compiled-in DejaVu Sans Bold font cannot be read".to_string())
    })
    .clone()
    .map_err(Error::Numerical)
}

/// The image as palette indices when it has at most 256 colours (plots do: white, the axes'
/// and text's greys, a few series colours): the colours in order of first appearance and one
/// index byte per pixel. `None` for more colours.
fn palette_of(rgb: &[u8]) -> Option<(Vec<[u8; 3]>, Vec<u8>)> {
    let mut colors: Vec<[u8; 3]> = Vec::new();
    let mut index: std::collections::HashMap<[u8; 3], u8> = std::collections::HashMap::new();
    let mut out = Vec::with_capacity(rgb.len() / 3);
    let mut last: Option<([u8; 3], u8)> = None;
    for px in rgb.chunks_exact(3) {
        let c = [px[0], px[1], px[2]];
        // Most pixels repeat their left neighbour (the white background, filled cells).
        let i = match last {
            Some((l, i)) if l == c => i,
            _ => {
                let i = match index.get(&c) {
                    Some(&i) => i,
                    None => {
                        let i = u8::try_from(colors.len()).ok()?;
                        colors.push(c);
                        index.insert(c, i);
                        i
                    }
                };
                last = Some((c, i));
                i
            }
        };
        out.push(i);
    }
    Some((colors, out))
}

/// Encode an RGB buffer (`3 w h` bytes, rows top to bottom) as PNG: an indexed-colour PNG
/// (one byte per pixel) when the image has at most 256 colours, else 8-bit RGB.
pub fn encode_png(rgb: &[u8], size: (u32, u32)) -> Result<Vec<u8>> {
    let (w, h) = size;
    if rgb.len() != 3 * w as usize * h as usize {
        return Err(Error::Numerical(format!(
            "png: {} bytes for a {w} x {h} RGB image",
            rgb.len()
        )));
    }
    let png_err = |e: png::EncodingError| Error::Numerical(format!("png: {e}"));
    let mut out = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut out, w, h);
        enc.set_depth(png::BitDepth::Eight);
        // The default level: fast deflate makes a dense diagram about four times larger.
        enc.set_compression(png::Compression::Default);
        // A palette image has a third of the bytes to deflate (and a smaller file); the PNG
        // specification recommends no filtering for palette images.
        let indexed = palette_of(rgb);
        match &indexed {
            Some((colors, _)) => {
                enc.set_color(png::ColorType::Indexed);
                enc.set_palette(colors.iter().flatten().copied().collect::<Vec<u8>>());
                enc.set_filter(png::FilterType::NoFilter);
            }
            None => enc.set_color(png::ColorType::Rgb),
        }
        let mut wr = enc.write_header().map_err(png_err)?;
        match &indexed {
            Some((_, pixels)) => wr.write_image_data(pixels).map_err(png_err)?,
            None => wr.write_image_data(rgb).map_err(png_err)?,
        }
        wr.finish().map_err(png_err)?;
    }
    Ok(out)
}

/// Render with `draw` onto a white `size` bitmap and return the PNG bytes.
pub fn render_png<F>(size: (u32, u32), draw: F) -> Result<Vec<u8>>
where
    F: FnOnce(
        &DrawingArea<BitMapBackend<'_>, plotters::coord::Shift>,
    ) -> std::result::Result<
        (),
        DrawingAreaErrorKind<<BitMapBackend<'static> as DrawingBackend>::ErrorType>,
    >,
{
    ensure_fonts()?;
    let mut buf = vec![255u8; 3 * size.0 as usize * size.1 as usize];
    {
        let root = BitMapBackend::with_buffer(&mut buf, size).into_drawing_area();
        draw(&root).map_err(|e| Error::Numerical(format!("plot: {e}")))?;
        root.present()
            .map_err(|e| Error::Numerical(format!("plot: {e}")))?;
    }
    encode_png(&buf, size)
}

/// One legend entry of a raster: its colour and text.
#[derive(Debug, Clone, PartialEq)]
pub struct LegendEntry {
    /// RGB colour of the cells with this label.
    pub color: (u8, u8, u8),
    /// Text (`1: periodic-8, 62.1 %`).
    pub text: String,
}

/// A categorical image over a regular 2-D grid: cell `(ix, iy)` has label
/// `labels[iy * nx + ix]`, `iy = 0` at the bottom (the lowest `y`), drawn in
/// `colors[label]`. Grid values are cell centres, so the axes run half a cell beyond them.
#[derive(Debug, Clone)]
pub struct CategoryRaster {
    /// Title above the image.
    pub title: String,
    /// X axis label, with unit.
    pub x_label: String,
    /// Y axis label, with unit.
    pub y_label: String,
    /// Centres of the first and last column (`x`).
    pub x_centres: (f64, f64),
    /// Centres of the first and last row (`y`).
    pub y_centres: (f64, f64),
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
    /// One label per cell, row-major from the bottom row.
    pub labels: Vec<u16>,
    /// Colour of each label (indexed by label).
    pub colors: Vec<(u8, u8, u8)>,
    /// Legend entries shown beside the image (at most [`MAX_LEGEND`]; the rest summarised).
    pub legend: Vec<LegendEntry>,
}

/// Legend entries shown; further ones are counted in one line.
pub const MAX_LEGEND: usize = 24;

/// Width of the legend column, px.
const LEGEND_W: u32 = 300;

impl CategoryRaster {
    /// Check sizes and labels.
    fn check(&self) -> Result<()> {
        if self.nx < 2 || self.ny < 2 || self.labels.len() != self.nx * self.ny {
            return Err(Error::Numerical(format!(
                "raster: {} labels for a {} x {} grid (at least 2 x 2)",
                self.labels.len(),
                self.nx,
                self.ny
            )));
        }
        if let Some(l) = self
            .labels
            .iter()
            .find(|&&l| l as usize >= self.colors.len())
        {
            return Err(Error::Numerical(format!(
                "raster: label {l} has no colour ({} colours)",
                self.colors.len()
            )));
        }
        Ok(())
    }

    /// Render to PNG bytes: the plotting area is about one pixel per cell for grids of 400 to
    /// 1000 cells a side (at least 400 px, at most 1000 px), so no cell is lost.
    pub fn to_png(&self) -> Result<Vec<u8>> {
        self.check()?;
        let side = |n: usize| (n as u32).clamp(400, 1000);
        let (pw, ph) = (side(self.nx), side(self.ny));
        let size = (pw + 110 + 20 + LEGEND_W, ph + 50 + 60 + 20);
        let half = |(a, b): (f64, f64), n: usize| {
            let d = (b - a) / (n - 1) as f64 / 2.0;
            (a - d, b + d)
        };
        let (x0, x1) = half(self.x_centres, self.nx);
        let (y0, y1) = half(self.y_centres, self.ny);
        render_png(size, |root| {
            root.fill(&WHITE)?;
            let body = root.titled(&self.title, (FONT_FAMILY, 20))?;
            let (left, right) = body.split_horizontally(size.0 - LEGEND_W);
            let mut chart = ChartBuilder::on(&left)
                .margin(10)
                .x_label_area_size(50)
                .y_label_area_size(90)
                .build_cartesian_2d(x0..x1, y0..y1)?;
            chart
                .configure_mesh()
                .disable_mesh()
                .x_desc(&self.x_label)
                .y_desc(&self.y_label)
                .x_label_formatter(&|v| tick(*v, x1 - x0))
                .y_label_formatter(&|v| tick(*v, y1 - y0))
                .draw()?;
            let (xr, yr) = chart.plotting_area().get_pixel_range();
            let (wpx, hpx) = ((xr.end - xr.start) as f64, (yr.end - yr.start) as f64);
            for py in yr.clone() {
                let fy = (py - yr.start) as f64 + 0.5;
                // Pixel rows run top to bottom, grid rows bottom to top.
                let iy = (((1.0 - fy / hpx) * self.ny as f64) as usize).min(self.ny - 1);
                for px in xr.clone() {
                    let fx = (px - xr.start) as f64 + 0.5;
                    let ix = ((fx / wpx * self.nx as f64) as usize).min(self.nx - 1);
                    let (r, g, b) = self.colors[self.labels[iy * self.nx + ix] as usize];
                    root.draw_pixel((px, py), &RGBColor(r, g, b))?;
                }
            }
            // The frame over the cells.
            root.draw(&Rectangle::new(
                [(xr.start - 1, yr.start - 1), (xr.end, yr.end)],
                BLACK.stroke_width(1),
            ))?;
            let font = (FONT_FAMILY, 15).into_font();
            for (k, e) in self.legend.iter().take(MAX_LEGEND).enumerate() {
                let y = 40 + 24 * k as i32;
                let c = RGBColor(e.color.0, e.color.1, e.color.2);
                right.draw(&Rectangle::new([(8, y), (26, y + 16)], c.filled()))?;
                right.draw(&Rectangle::new(
                    [(8, y), (26, y + 16)],
                    BLACK.stroke_width(1),
                ))?;
                right.draw(&Text::new(e.text.clone(), (34, y), font.clone()))?;
            }
            if self.legend.len() > MAX_LEGEND {
                let y = 40 + 24 * MAX_LEGEND as i32;
                right.draw(&Text::new(
                    format!("... {} more (see the JSON)", self.legend.len() - MAX_LEGEND),
                    (8, y),
                    font.clone(),
                ))?;
            }
            Ok(())
        })
    }

    /// Render and write atomically to `path` (a `.png` file).
    pub fn save_png(&self, path: &Path) -> Result<()> {
        crate::io::write_atomic(path, &self.to_png()?)
    }
}

/// A tick label that shows round-off zeros (`-2.2e-16` on an axis of width 2) as `0`.
fn tick(v: f64, range: f64) -> String {
    if v.abs() < 1e-9 * range.abs() {
        "0".into()
    } else {
        super::tick_label(v)
    }
}

/// A colour for category `k` (0-based): the Okabe–Ito palette first, then hues spread by the
/// golden angle at two lightness levels (distinct for the first few hundred categories).
pub fn category_color(k: usize) -> (u8, u8, u8) {
    let p = &super::PALETTE;
    // The palette without black (diverged and the frame are dark).
    let base: Vec<(u8, u8, u8)> = p.iter().copied().filter(|c| *c != (0, 0, 0)).collect();
    if k < base.len() {
        return base[k];
    }
    let j = k - base.len();
    let h = (j as f64 * 137.507_764).rem_euclid(360.0);
    let l = if j % 2 == 0 { 0.45 } else { 0.65 };
    hsl(h, 0.65, l)
}

/// HSL (hue in degrees, saturation and lightness in [0, 1]) to RGB.
fn hsl(h: f64, s: f64, l: f64) -> (u8, u8, u8) {
    let c = (1.0 - (2.0 * l - 1.0).abs()) * s;
    let hp = h / 60.0;
    let x = c * (1.0 - (hp.rem_euclid(2.0) - 1.0).abs());
    let (r, g, b) = match hp as u32 {
        0 => (c, x, 0.0),
        1 => (x, c, 0.0),
        2 => (0.0, c, x),
        3 => (0.0, x, c),
        4 => (x, 0.0, c),
        _ => (c, 0.0, x),
    };
    let m = l - c / 2.0;
    let q = |v: f64| ((v + m) * 255.0).round().clamp(0.0, 255.0) as u8;
    (q(r), q(g), q(b))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn png_round_trip_has_the_cells_colours() {
        let r = CategoryRaster {
            title: "t".into(),
            x_label: "x (-)".into(),
            y_label: "y (-)".into(),
            x_centres: (0.0, 1.0),
            y_centres: (0.0, 1.0),
            nx: 2,
            ny: 2,
            // Bottom row: 0 1, top row: 1 1.
            labels: vec![0, 1, 1, 1],
            colors: vec![(255, 0, 0), (0, 0, 255)],
            legend: vec![LegendEntry {
                color: (255, 0, 0),
                text: "red".into(),
            }],
        };
        let bytes = r.to_png().unwrap();
        let (info, buf) = decode_rgb(&bytes);
        let (w, h) = (info.width as usize, info.height as usize);
        assert_eq!((w, h), (400 + 130 + 300, 400 + 130));
        let px = |x: usize, y: usize| {
            (
                buf[3 * (y * w + x)],
                buf[3 * (y * w + x) + 1],
                buf[3 * (y * w + x) + 2],
            )
        };
        // Count the two cell colours: red covers one quarter of the plotting area.
        let (mut red, mut blue) = (0usize, 0usize);
        for y in 0..h {
            for x in 0..w {
                match px(x, y) {
                    (255, 0, 0) => red += 1,
                    (0, 0, 255) => blue += 1,
                    _ => {}
                }
            }
        }
        assert!(blue > 2 * red && red > 30_000, "red {red}, blue {blue}");
    }

    /// Decode a PNG to 8-bit RGB (palette images expanded).
    fn decode_rgb(bytes: &[u8]) -> (png::OutputInfo, Vec<u8>) {
        let mut dec = png::Decoder::new(std::io::Cursor::new(bytes.to_vec()));
        dec.set_transformations(png::Transformations::EXPAND);
        let mut reader = dec.read_info().unwrap();
        let mut buf = vec![0; reader.output_buffer_size()];
        let info = reader.next_frame(&mut buf).unwrap();
        assert_eq!(info.color_type, png::ColorType::Rgb);
        buf.truncate(info.buffer_size());
        (info, buf)
    }

    /// The colour type stored in a PNG.
    fn stored_color(bytes: &[u8]) -> png::ColorType {
        let reader = png::Decoder::new(std::io::Cursor::new(bytes.to_vec()))
            .read_info()
            .unwrap();
        reader.info().color_type
    }

    #[test]
    fn few_colours_are_stored_as_a_palette_and_many_as_rgb_both_exact() {
        let (w, h) = (37u32, 23u32);
        // 200 colours (a palette) and 37 * 23 = 851 distinct ones (RGB).
        for distinct in [200usize, 851] {
            let rgb: Vec<u8> = (0..(w * h) as usize)
                .flat_map(|p| {
                    let c = p % distinct;
                    [(c % 256) as u8, (c / 256) as u8 * 70, 9]
                })
                .collect();
            let bytes = encode_png(&rgb, (w, h)).unwrap();
            let want = if distinct <= 256 {
                png::ColorType::Indexed
            } else {
                png::ColorType::Rgb
            };
            assert_eq!(stored_color(&bytes), want, "{distinct} colours");
            let (info, back) = decode_rgb(&bytes);
            assert_eq!((info.width, info.height), (w, h));
            assert_eq!(
                back, rgb,
                "{distinct} colours: the pixels round-trip exactly"
            );
        }
    }

    #[test]
    fn colours_are_distinct() {
        let c: Vec<_> = (0..40).map(category_color).collect();
        for i in 0..c.len() {
            for j in 0..i {
                assert_ne!(c[i], c[j], "{i} {j}");
            }
        }
    }

    #[test]
    fn a_wrong_label_count_is_an_error() {
        let r = CategoryRaster {
            title: String::new(),
            x_label: String::new(),
            y_label: String::new(),
            x_centres: (0.0, 1.0),
            y_centres: (0.0, 1.0),
            nx: 2,
            ny: 2,
            labels: vec![0; 3],
            colors: vec![(0, 0, 0)],
            legend: vec![],
        };
        assert!(r.to_png().is_err());
    }
}
