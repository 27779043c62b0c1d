//! The shared look of hemiprint's figures, and the embedded font.
//!
//! plotters is built without font-kit (CRATES.md: it needs fontconfig and freetype), so text
//! needs a registered font: [`register_fonts`] registers DejaVu Sans (the `dejavu` crate's
//! embedded TTF) as the `sans-serif` family, once per process.

use plotters::chart::{ChartContext, SeriesLabelPosition};
use plotters::coord::CoordTranslate;
use plotters::drawing::DrawingAreaErrorKind;
use plotters::prelude::{BLACK, DrawingBackend, WHITE};
use plotters::style::{Color, FontStyle, RGBColor};
use std::sync::Once;

/// The font family every figure uses.
pub const FONT_FAMILY: &str = "sans-serif";

/// Figure size for single- and multi-panel plots, pixels.
pub const FIGURE_SIZE_PX: (u32, u32) = (1200, 800);

/// Line colour of the main series.
pub const SERIES_COLOR: RGBColor = RGBColor(31, 119, 180);
/// Colour of control points and violations.
pub const HIGHLIGHT_COLOR: RGBColor = RGBColor(214, 39, 40);
/// Colour of secondary series.
pub const SECONDARY_COLOR: RGBColor = RGBColor(44, 160, 44);

static REGISTER: Once = Once::new();

/// Registers DejaVu Sans (regular, bold, oblique) as [`FONT_FAMILY`]; idempotent. The font
/// files are compiled in, so registration cannot fail at run time on another machine; a
/// failure would only mean a corrupt crate and is ignored (text would then be missing).
pub fn register_fonts() {
    REGISTER.call_once(|| {
        let _ =
            plotters::style::register_font(FONT_FAMILY, FontStyle::Normal, dejavu::sans::regular());
        let _ = plotters::style::register_font(FONT_FAMILY, FontStyle::Bold, dejavu::sans::bold());
        let _ = plotters::style::register_font(
            FONT_FAMILY,
            FontStyle::Oblique,
            dejavu::sans::oblique(),
        );
        let _ =
            plotters::style::register_font(FONT_FAMILY, FontStyle::Italic, dejavu::sans::oblique());
    });
}

/// A plotting range `(lo, hi)` covering `values` with 5 % padding; a degenerate or empty set
/// gets a unit-wide range around its value (or `(0, 1)`).
pub fn padded_range(values: impl IntoIterator<Item = f64>) -> (f64, f64) {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for v in values.into_iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() {
        return (0.0, 1.0);
    }
    let span = hi - lo;
    if span <= 1e-12 * (1.0 + lo.abs().max(hi.abs())) {
        let pad = if lo.abs() > 0.0 { 0.05 * lo.abs() } else { 0.5 };
        return (lo - pad, hi + pad);
    }
    (lo - 0.05 * span, hi + 0.05 * span)
}

/// Draws the series legend of `chart` in the house style: a white box at 80 % opacity with
/// a black border, labels in [`FONT_FAMILY`] at `font_px`; at `position`, or plotters'
/// default place when `None`.
pub fn draw_legend<'a, DB, CT>(
    chart: &mut ChartContext<'a, DB, CT>,
    font_px: u32,
    position: Option<SeriesLabelPosition>,
) -> Result<(), DrawingAreaErrorKind<DB::ErrorType>>
where
    DB: DrawingBackend + 'a,
    CT: CoordTranslate,
{
    let mut labels = chart.configure_series_labels();
    if let Some(p) = position {
        labels.position(p);
    }
    labels
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font((FONT_FAMILY, font_px))
        .draw()
}
