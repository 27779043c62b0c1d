//! Footprint maps: a metric (SEL, LAmax) over the carpet as a heat map (PNG), with the
//! ground track of the procedure and the microphones, and a colour bar.
//!
//! Inputs are plain numbers; the `footprint` job computes them.

use crate::report::ReportError;
use crate::report::style::{FONT_FAMILY, HIGHLIGHT_COLOR, draw_legend, register_fonts};
use plotters::prelude::*;
use plotters::style::colors::colormaps::ViridisRGB;
use std::path::Path;

/// A map to draw.
#[derive(Debug, Clone, PartialEq)]
pub struct FootprintMap<'a> {
    /// Title.
    pub title: &'a str,
    /// Colour-bar label, e.g. `SEL (dB(A))`.
    pub label: &'a str,
    /// Column x coordinates, m (increasing).
    pub x_m: &'a [f64],
    /// Row y coordinates, m (increasing).
    pub y_m: &'a [f64],
    /// Values row-major (y outer), NaN = no data.
    pub values: &'a [f64],
    /// Ground track (x, y), m.
    pub track: &'a [(f64, f64)],
    /// Microphones (x, y), m.
    pub microphones: &'a [(f64, f64)],
    /// How values map to colours.
    pub scale: MapScale,
}

/// How a map's values map to colours.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum MapScale {
    /// Levels: viridis over the top 40 dB (quieter cells saturate at the bottom).
    Levels,
    /// Differences: blue (negative) through white to red (positive), symmetric about 0.
    Difference,
}

/// The colour of `v` on a blue-white-red scale symmetric in `[-half, half]`.
fn diverging(v: f64, half: f64) -> RGBColor {
    let t = (v / half).clamp(-1.0, 1.0);
    let mix = |a: u8, b: u8, w: f64| (a as f64 + (b as f64 - a as f64) * w).round() as u8;
    let (blue, red, white) = (
        (33u8, 102u8, 172u8),
        (178u8, 24u8, 43u8),
        (247u8, 247u8, 247u8),
    );
    let (end, w) = if t < 0.0 { (blue, -t) } else { (red, t) };
    RGBColor(
        mix(white.0, end.0, w),
        mix(white.1, end.1, w),
        mix(white.2, end.2, w),
    )
}

/// Cell edges of increasing centres (midpoints, half a spacing beyond the ends).
fn edges(c: &[f64]) -> Vec<f64> {
    let n = c.len();
    if n == 1 {
        return vec![c[0] - 0.5, c[0] + 0.5];
    }
    let mut e = Vec::with_capacity(n + 1);
    e.push(c[0] - 0.5 * (c[1] - c[0]));
    for w in c.windows(2) {
        e.push(0.5 * (w[0] + w[1]));
    }
    e.push(c[n - 1] + 0.5 * (c[n - 1] - c[n - 2]));
    e
}

/// Draws `map` into `file` (PNG, 1400 × 900 px).
pub fn footprint_map(file: &Path, map: &FootprintMap) -> Result<(), ReportError> {
    register_fonts();
    let fail = |m: String| ReportError {
        file: file.to_path_buf(),
        message: m,
    };
    let (nx, ny) = (map.x_m.len(), map.y_m.len());
    if nx == 0 || ny == 0 || map.values.len() != nx * ny {
        return Err(fail(format!(
            "{} values for a {nx} × {ny} grid",
            map.values.len()
        )));
    }
    let xe = edges(map.x_m);
    let ye = edges(map.y_m);
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in map.values.iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        (lo, hi) = (0.0, 1.0);
    }
    let (lo, span) = match map.scale {
        // The top 40 dB of the footprint (quieter cells saturate at the bottom).
        MapScale::Levels => {
            let lo = lo.max(hi - 40.0);
            (lo, (hi - lo).max(1e-6))
        }
        MapScale::Difference => {
            let half = lo.abs().max(hi.abs()).max(1.0);
            (-half, 2.0 * half)
        }
    };
    let color = |v: f64| match map.scale {
        MapScale::Levels => ViridisRGB::get_color_normalized(v.clamp(lo, lo + span), lo, lo + span),
        MapScale::Difference => diverging(v, 0.5 * span),
    };
    let root = BitMapBackend::new(file, (1400, 900)).into_drawing_area();
    root.fill(&WHITE).map_err(|e| fail(e.to_string()))?;
    let (main, bar) = root.split_horizontally(1220);
    let mut chart = ChartBuilder::on(&main)
        .caption(map.title, (FONT_FAMILY, 26))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(75)
        .build_cartesian_2d(xe[0]..xe[nx], ye[0]..ye[ny])
        .map_err(|e| fail(e.to_string()))?;
    chart
        .configure_mesh()
        .disable_mesh()
        .x_desc("x east (m)")
        .y_desc("y north (m)")
        .label_style((FONT_FAMILY, 16))
        .draw()
        .map_err(|e| fail(e.to_string()))?;
    let cells = (0..ny).flat_map(|j| (0..nx).map(move |i| (i, j)));
    chart
        .draw_series(cells.filter_map(|(i, j)| {
            let v = map.values[j * nx + i];
            if !v.is_finite() {
                return None;
            }
            let c = color(v);
            Some(Rectangle::new(
                [(xe[i], ye[j]), (xe[i + 1], ye[j + 1])],
                c.filled(),
            ))
        }))
        .map_err(|e| fail(e.to_string()))?;
    let inside = |&(x, y): &(f64, f64)| x >= xe[0] && x <= xe[nx] && y >= ye[0] && y <= ye[ny];
    chart
        .draw_series(LineSeries::new(
            map.track.iter().copied().filter(inside),
            WHITE.stroke_width(3),
        ))
        .map_err(|e| fail(e.to_string()))?
        .label("ground track (white)")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BLACK.stroke_width(3)));
    if !map.microphones.is_empty() {
        chart
            .draw_series(
                map.microphones
                    .iter()
                    .copied()
                    .filter(inside)
                    .map(|p| TriangleMarker::new(p, 7, HIGHLIGHT_COLOR.filled())),
            )
            .map_err(|e| fail(e.to_string()))?
            .label("microphones")
            .legend(|(x, y)| TriangleMarker::new((x + 10, y), 7, HIGHLIGHT_COLOR.filled()));
    }
    draw_legend(&mut chart, 16, Some(SeriesLabelPosition::UpperLeft))
        .map_err(|e| fail(e.to_string()))?;
    // Colour bar.
    let mut cb = ChartBuilder::on(&bar)
        .margin_top(60)
        .margin_bottom(60)
        .margin_right(10)
        .y_label_area_size(60)
        .caption(map.label, (FONT_FAMILY, 16))
        .build_cartesian_2d(0.0..1.0, lo..lo + span)
        .map_err(|e| fail(e.to_string()))?;
    cb.configure_mesh()
        .disable_mesh()
        .disable_x_axis()
        .label_style((FONT_FAMILY, 14))
        .draw()
        .map_err(|e| fail(e.to_string()))?;
    let steps = 100;
    cb.draw_series((0..steps).map(|k| {
        let a = lo + span * k as f64 / steps as f64;
        let b = lo + span * (k + 1) as f64 / steps as f64;
        Rectangle::new([(0.0, a), (1.0, b)], color(0.5 * (a + b)).filled())
    }))
    .map_err(|e| fail(e.to_string()))?;
    root.present().map_err(|e| fail(e.to_string()))?;
    Ok(())
}
