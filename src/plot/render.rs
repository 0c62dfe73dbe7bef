//! Drawing a [`Chart`] with plotters into an RGB buffer, and writing it as a PNG file
//! atomically (src/io/atomic.rs).

use super::chart::{Chart, log_ticks, palette};
use crate::error::{Error, Result};
use plotters::coord::Shift;
use plotters::coord::combinators::{BindKeyPoints, IntoLogRange};
use plotters::coord::ranged1d::{AsRangedCoord, Ranged, ValueFormatter};
use plotters::prelude::*;
use plotters::style::FontStyle;
use std::path::Path;

/// Family name under which the bundled font is registered with plotters.
const FONT: &str = "surge-sans";
static FONT_BYTES: &[u8] = include_bytes!("../../assets/fonts/DejaVuSans.ttf");

fn err(what: impl std::fmt::Display) -> Error {
    Error::Generation(format!("plot: {what}"))
}

/// Tick label: plain for moderate magnitudes, scientific otherwise.
fn tick(v: f64) -> String {
    let a = v.abs();
    if a == 0.0 {
        "0".into()
    } else if (1e-3..1e4).contains(&a) {
        let s = format!("{v:.4}");
        let s = s.trim_end_matches('0').trim_end_matches('.');
        s.to_string()
    } else {
        format!("{v:.0e}")
    }
}

/// Renders the chart into a `width * height * 3` RGB buffer.
pub fn render_rgb(chart: &Chart) -> Result<Vec<u8>> {
    render_panels_rgb(std::slice::from_ref(chart), 1, chart.size)
}

/// Renders `charts` as panels of one picture of `size` pixels, `cols` panels per row (row by
/// row, each with its own axes, title and legend), into a `width * height * 3` RGB buffer.
pub fn render_panels_rgb(charts: &[Chart], cols: usize, size: (u32, u32)) -> Result<Vec<u8>> {
    plotters::style::register_font(FONT, FontStyle::Normal, FONT_BYTES)
        .map_err(|_| err("the bundled font cannot be read"))?;
    let (w, h) = size;
    let mut buf = vec![255u8; w as usize * h as usize * 3];
    {
        let root = BitMapBackend::with_buffer(&mut buf, (w, h)).into_drawing_area();
        root.fill(&WHITE).map_err(err)?;
        let cols = cols.max(1);
        let rows = charts.len().div_ceil(cols).max(1);
        let areas = root.split_evenly((rows, cols));
        for (chart, area) in charts.iter().zip(&areas) {
            draw_any(chart, area)?;
        }
        root.present().map_err(err)?;
    }
    Ok(buf)
}

/// Draws one chart into `area`, on the scales of its axes.
fn draw_any(chart: &Chart, area: &DrawingArea<BitMapBackend<'_>, Shift>) -> Result<()> {
    let (x0, x1) = chart.range(0);
    let (y0, y1) = chart.range(1);
    // Log axes carry their own ticks (labelled even when narrower than a decade).
    let logr = |lo: f64, hi: f64| {
        let (labels, grid) = log_ticks(lo, hi);
        (lo..hi)
            .log_scale()
            .with_key_points(labels)
            .with_light_points(grid)
    };
    match (chart.x.log, chart.y.log) {
        (false, false) => draw(chart, area, x0..x1, y0..y1),
        (true, false) => draw(chart, area, logr(x0, x1), y0..y1),
        (false, true) => draw(chart, area, x0..x1, logr(y0, y1)),
        (true, true) => draw(chart, area, logr(x0, x1), logr(y0, y1)),
    }
}

fn draw<XR, YR>(
    chart: &Chart,
    root: &DrawingArea<BitMapBackend<'_>, Shift>,
    xr: XR,
    yr: YR,
) -> Result<()>
where
    XR: AsRangedCoord<Value = f64>,
    YR: AsRangedCoord<Value = f64>,
    XR::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
    YR::CoordDescType: Ranged<ValueType = f64> + ValueFormatter<f64>,
{
    // Text and margins scale with the area (a full 800-pixel-high chart: 1; a panel less).
    let (_, ah) = root.dim_in_pixel();
    let sc = (ah as f64 / 800.0).clamp(0.6, 1.0);
    let px = |v: f64| (v * sc).round() as u32;
    let mut cc = ChartBuilder::on(root)
        .caption(&chart.title, (FONT, px(28.0)))
        .margin(px(20.0))
        .x_label_area_size(px(60.0))
        .y_label_area_size(px(90.0))
        .build_cartesian_2d(xr, yr)
        .map_err(err)?;
    let xf = |v: &f64| tick(*v);
    let yf = |v: &f64| tick(*v);
    cc.configure_mesh()
        .x_desc(chart.x.label.as_str())
        .y_desc(chart.y.label.as_str())
        .x_label_formatter(&xf)
        .y_label_formatter(&yf)
        .label_style((FONT, px(18.0)))
        .axis_desc_style((FONT, px(20.0)))
        .light_line_style(RGBColor(235, 235, 235))
        .draw()
        .map_err(err)?;
    for (i, s) in chart.series.iter().enumerate() {
        let (r, g, b) = s.color.unwrap_or_else(|| palette(i));
        let color = RGBColor(r, g, b);
        let pts: Vec<(f64, f64)> = s
            .points
            .iter()
            .copied()
            .filter(|p| p.0.is_finite() && p.1.is_finite())
            .filter(|p| (!chart.x.log || p.0 > 0.0) && (!chart.y.log || p.1 > 0.0))
            .collect();
        let style = ShapeStyle::from(&color).stroke_width(s.width);
        cc.draw_series(LineSeries::new(pts.clone(), style))
            .map_err(err)?
            .label(s.label.as_str())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 24, y)], style));
        if s.markers {
            cc.draw_series(pts.iter().map(|&p| Circle::new(p, 4, color.filled())))
                .map_err(err)?;
        }
    }
    if chart.series.iter().any(|s| !s.label.is_empty()) {
        cc.configure_series_labels()
            .position(SeriesLabelPosition::UpperRight)
            .background_style(WHITE.mix(0.85))
            .border_style(BLACK)
            .label_font((FONT, px(16.0)))
            .draw()
            .map_err(err)?;
    }
    Ok(())
}

/// Renders the chart and writes it as an 8-bit RGB PNG at `path` (atomically).
pub fn write_png(chart: &Chart, path: &Path) -> Result<()> {
    write_png_panels(std::slice::from_ref(chart), 1, chart.size, path)
}

/// Renders `charts` as panels of `panel` pixels each, `cols` per row ([`render_panels_rgb`]),
/// and writes the picture as an 8-bit RGB PNG at `path` (atomically).
pub fn write_png_panels(
    charts: &[Chart],
    cols: usize,
    panel: (u32, u32),
    path: &Path,
) -> Result<()> {
    let cols = cols.clamp(1, charts.len().max(1));
    let rows = charts.len().div_ceil(cols).max(1) as u32;
    let size = (panel.0 * cols as u32, panel.1 * rows);
    let rgb = render_panels_rgb(charts, cols, size)?;
    let (w, h) = size;
    let mut bytes = Vec::new();
    {
        let mut enc = png::Encoder::new(&mut bytes, w, h);
        enc.set_color(png::ColorType::Rgb);
        enc.set_depth(png::BitDepth::Eight);
        let mut wr = enc.write_header().map_err(err)?;
        wr.write_image_data(&rgb).map_err(err)?;
    }
    crate::io::atomic::write_atomic(path, &bytes)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::plot::{Axis, Series};

    #[test]
    fn draws_lines_and_text_on_log_axes() {
        let mut c = Chart::new("test", Axis::log("wall time [s]"), Axis::log("error"));
        c.size = (400, 300);
        c.push(Series::line("a", vec![(1.0, 1.0), (10.0, 0.1), (100.0, 0.01)]).with_markers());
        let rgb = render_rgb(&c).unwrap();
        assert_eq!(rgb.len(), 400 * 300 * 3);
        // The series colour (palette 0) and dark text pixels must both be present.
        let px: Vec<&[u8]> = rgb.chunks(3).collect();
        let (r, g, b) = palette(0);
        assert!(px.iter().any(|p| p == &[r, g, b]), "series drawn");
        let dark = px.iter().filter(|p| p.iter().all(|&v| v < 60)).count();
        assert!(dark > 500, "axes and text drawn ({dark} dark pixels)");
    }

    #[test]
    fn panels_each_draw_their_own_series() {
        // Two panels side by side, one series each in its own colour: each colour must lie
        // in its own half of the picture.
        let mut a = Chart::new("a", Axis::log("x"), Axis::log("y"));
        a.push(Series::line("a", vec![(1.0, 1.0), (10.0, 0.1)]).with_color((200, 0, 0)));
        let mut b = Chart::new("b", Axis::linear("x"), Axis::linear("y"));
        b.push(Series::line("b", vec![(0.0, 0.0), (1.0, 1.0)]).with_color((0, 0, 200)));
        let (w, h) = (800u32, 300u32);
        let rgb = render_panels_rgb(&[a, b], 2, (w, h)).unwrap();
        let cols_of = |c: [u8; 3]| -> Vec<u32> {
            rgb.chunks(3)
                .enumerate()
                .filter(|(_, p)| *p == c)
                .map(|(k, _)| k as u32 % w)
                .collect()
        };
        let (ra, rb) = (cols_of([200, 0, 0]), cols_of([0, 0, 200]));
        assert!(!ra.is_empty() && !rb.is_empty(), "both series drawn");
        assert!(ra.iter().all(|&x| x < w / 2), "panel a stays left");
        assert!(rb.iter().all(|&x| x >= w / 2), "panel b stays right");
    }
}
