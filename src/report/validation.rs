//! The figures of a validation run, after the seed tool's validation figures, and the
//! report that holds them.
//!
//! - [`la_time_figure`]: measured and predicted LA(t) at chosen microphones of one flyover
//!   (seed Fig. 14);
//! - [`sel_maps_figure`]: measured, predicted and difference SEL over the microphone array
//!   (seed Figs. 15-17; the array is sparse, so each microphone is one coloured disc, not
//!   an interpolated surface);
//! - [`cell_map_figure`]: mean error over cells of two variables ("where it fails");
//! - [`curves_figure`]: residual curves (mean error ± one standard error per bin) of one
//!   variable, one series per effect list (before/after side by side);
//! - [`bars_figure`]: one value per named group (per band, per flight type).
//!
//! [`write_validation_report`] draws them all from a [`Summary`] and its [`LooResult`] and
//! writes `report.html` ([`super::html`]). Inputs are plain numbers; the caller computes
//! them.

use crate::report::ReportError;
use crate::report::html::{HtmlFigure, HtmlTable, write_html};
use crate::report::style::{
    FIGURE_SIZE_PX, FONT_FAMILY, HIGHLIGHT_COLOR, SECONDARY_COLOR, SERIES_COLOR, draw_legend,
    padded_range, register_fonts,
};
use crate::validation::attribution::CurvePoint;
use crate::validation::diagnosis::Diagnosis;
use crate::validation::loo::LooResult;
use crate::validation::residuals::Grain;
use crate::validation::summary::{Cell, GrainStatistics, GroupStatistics, InSample, Summary};
use plotters::prelude::*;
use std::path::{Path, PathBuf};

fn fail(file: &Path) -> impl Fn(String) -> ReportError + '_ {
    move |message| ReportError {
        file: file.to_path_buf(),
        message,
    }
}

macro_rules! tryd {
    ($e:expr, $f:expr) => {
        $e.map_err(|e| $f(e.to_string()))?
    };
}

/// One microphone's LA(t): `(reception time s, measured dB, predicted dB)`.
#[derive(Debug, Clone, PartialEq)]
pub struct LaSeries {
    /// Microphone id.
    pub microphone: String,
    /// The frames.
    pub frames: Vec<(f64, f64, f64)>,
}

/// A diverging blue-white-red colour for `v` in `[-span, span]`.
fn diverging(v: f64, span: f64) -> RGBColor {
    let x = if span > 0.0 {
        (v / span).clamp(-1.0, 1.0)
    } else {
        0.0
    };
    let mix = |a: u8, b: u8, t: f64| (a as f64 + (b as f64 - a as f64) * t).round() as u8;
    if x < 0.0 {
        let t = -x;
        RGBColor(mix(255, 33, t), mix(255, 102, t), mix(255, 172, t))
    } else {
        RGBColor(mix(255, 178, x), mix(255, 24, x), mix(255, 43, x))
    }
}

/// A sequential colour (viridis) for `v` in `[lo, hi]`.
fn sequential(v: f64, lo: f64, hi: f64) -> RGBColor {
    use plotters::style::colors::colormaps::{ColorMap, ViridisRGB};
    let t = if hi > lo {
        ((v - lo) / (hi - lo)).clamp(0.0, 1.0)
    } else {
        0.5
    };
    ViridisRGB.get_color(t as f32)
}

/// Draws LA(t) measured (blue) and predicted (red) at up to four microphones, one panel
/// each (seed Fig. 14).
pub fn la_time_figure(file: &Path, title: &str, series: &[LaSeries]) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, FIGURE_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let root = tryd!(root.titled(title, (FONT_FAMILY, 26)), f);
    let n = series.len().clamp(1, 4);
    let panels = root.split_evenly((n.div_ceil(2), if n == 1 { 1 } else { 2 }));
    for (panel, s) in panels.iter().zip(series.iter().take(4)) {
        let (t0, t1) = padded_range(s.frames.iter().map(|p| p.0));
        let (l0, l1) = padded_range(s.frames.iter().flat_map(|p| [p.1, p.2]));
        let mut chart = chart_with_mesh(
            panel,
            [
                &format!("microphone {}", s.microphone),
                "reception time (s)",
                "LA (dB)",
            ],
            (t0, t1),
            (l0, l1),
            &PANEL_CHART,
            &f,
        )?;
        let measured = s.frames.iter().map(|p| (p.0, p.1));
        tryd!(
            chart
                .draw_series(LineSeries::new(measured, SERIES_COLOR.stroke_width(2)))
                .map(|a| a
                    .label("measured")
                    .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], SERIES_COLOR))),
            f
        );
        let predicted = s.frames.iter().map(|p| (p.0, p.2));
        tryd!(
            chart
                .draw_series(LineSeries::new(predicted, HIGHLIGHT_COLOR.stroke_width(2)))
                .map(|a| a
                    .label("predicted")
                    .legend(|(x, y)| PathElement::new([(x, y), (x + 20, y)], HIGHLIGHT_COLOR))),
            f
        );
        tryd!(draw_legend(&mut chart, 14, None), f);
    }
    tryd!(root.present(), f);
    Ok(())
}

/// One microphone of the SEL maps: position and measured and predicted SEL.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct SelPoint {
    /// East, m.
    pub x_m: f64,
    /// North, m.
    pub y_m: f64,
    /// Measured SEL, dB.
    pub measured_db: f64,
    /// Predicted SEL, dB.
    pub predicted_db: f64,
}

/// Draws three maps over the array: measured SEL, predicted SEL (same colour scale) and
/// their difference predicted − measured (diverging scale, ±max |difference|) (seed Figs.
/// 15-17). The colour range is written in each panel's caption.
pub fn sel_maps_figure(file: &Path, title: &str, points: &[SelPoint]) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, (1500, 560)).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let root = tryd!(root.titled(title, (FONT_FAMILY, 24)), f);
    let panels = root.split_evenly((1, 3));
    let (x0, x1) = padded_range(points.iter().map(|p| p.x_m));
    let (y0, y1) = padded_range(points.iter().map(|p| p.y_m));
    let levels = points.iter().flat_map(|p| [p.measured_db, p.predicted_db]);
    let lo = levels
        .clone()
        .filter(|v| v.is_finite())
        .fold(f64::INFINITY, f64::min);
    let hi = levels
        .filter(|v| v.is_finite())
        .fold(f64::NEG_INFINITY, f64::max);
    let span = points
        .iter()
        .map(|p| (p.predicted_db - p.measured_db).abs())
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max);
    for (k, panel) in panels.iter().enumerate() {
        let caption = match k {
            0 => format!("measured SEL ({lo:.1} .. {hi:.1} dB)"),
            1 => format!("predicted SEL ({lo:.1} .. {hi:.1} dB)"),
            _ => format!("predicted - measured (±{span:.1} dB)"),
        };
        let mut chart = chart_with_mesh(
            panel,
            [&caption, "x east (m)", "y north (m)"],
            (x0, x1),
            (y0, y1),
            &ChartSizes {
                caption: 18,
                labels: 13,
                ..PANEL_CHART
            },
            &f,
        )?;
        tryd!(
            chart.draw_series(points.iter().filter_map(|p| {
                let v = match k {
                    0 => p.measured_db,
                    1 => p.predicted_db,
                    _ => p.predicted_db - p.measured_db,
                };
                if !v.is_finite() {
                    return None;
                }
                let color = if k < 2 {
                    sequential(v, lo, hi)
                } else {
                    diverging(v, span)
                };
                Some(Circle::new((p.x_m, p.y_m), 9, color.filled()))
            })),
            f
        );
        tryd!(
            chart.draw_series(points.iter().map(|p| Circle::new(
                (p.x_m, p.y_m),
                9,
                BLACK.stroke_width(1)
            ))),
            f
        );
    }
    tryd!(root.present(), f);
    Ok(())
}

/// Draws the mean error over cells of two variables: each cell a rectangle of the
/// diverging colour of its mean (±max |mean|), its centre at the cell centre; `nx`, `ny`
/// give the cell size as the variables' ranges over the cell counts.
pub fn cell_map_figure(
    file: &Path,
    title: &str,
    x_label: &str,
    y_label: &str,
    cells: &[Cell],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, (900, 700)).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let span = cells.iter().map(|c| c.mean_db.abs()).fold(0.0f64, f64::max);
    let (x0, x1) = padded_range(cells.iter().map(|c| c.x));
    let (y0, y1) = padded_range(cells.iter().map(|c| c.y));
    let step = |v: Vec<f64>| {
        let mut v = v;
        v.sort_by(f64::total_cmp);
        v.dedup();
        v.windows(2)
            .map(|w| w[1] - w[0])
            .filter(|d| *d > 1e-12)
            .fold(f64::INFINITY, f64::min)
    };
    let dx = step(cells.iter().map(|c| c.x).collect());
    let dy = step(cells.iter().map(|c| c.y).collect());
    let dx = if dx.is_finite() { dx } else { (x1 - x0) / 12.0 };
    let dy = if dy.is_finite() { dy } else { (y1 - y0) / 12.0 };
    let mut chart = chart_with_mesh(
        &root,
        [
            &format!("{title} (colour ±{span:.1} dB, red = over-predicted)"),
            x_label,
            y_label,
        ],
        (x0 - dx / 2.0, x1 + dx / 2.0),
        (y0 - dy / 2.0, y1 + dy / 2.0),
        &ChartSizes {
            y_label_area: 70,
            ..SINGLE_CHART
        },
        &f,
    )?;
    tryd!(
        chart.draw_series(cells.iter().map(|c| {
            Rectangle::new(
                [
                    (c.x - dx / 2.0, c.y - dy / 2.0),
                    (c.x + dx / 2.0, c.y + dy / 2.0),
                ],
                diverging(c.mean_db, span).filled(),
            )
        })),
        f
    );
    tryd!(root.present(), f);
    Ok(())
}

/// A bin's standard error, dB (0 where it has none: a single flyover).
fn standard_error_db(p: &CurvePoint) -> f64 {
    if p.stderr_db.is_finite() {
        p.stderr_db
    } else {
        0.0
    }
}

/// Font and label-area sizes of a chart, px.
struct ChartSizes {
    caption: u32,
    x_label_area: u32,
    y_label_area: u32,
    labels: u32,
}

/// The sizes of a chart that is one panel of several.
const PANEL_CHART: ChartSizes = ChartSizes {
    caption: 20,
    x_label_area: 40,
    y_label_area: 55,
    labels: 14,
};

/// The sizes of a chart alone in its figure.
const SINGLE_CHART: ChartSizes = ChartSizes {
    caption: 20,
    x_label_area: 45,
    y_label_area: 60,
    labels: 14,
};

/// A chart on `root`: `[caption, x label, y label]`, the axis ranges, the mesh.
fn chart_with_mesh<'a, 'b>(
    root: &'a DrawingArea<BitMapBackend<'b>, plotters::coord::Shift>,
    [title, x_label, y_label]: [&str; 3],
    (x0, x1): (f64, f64),
    (y0, y1): (f64, f64),
    sizes: &ChartSizes,
    f: &impl Fn(String) -> ReportError,
) -> Result<
    ChartContext<
        'a,
        BitMapBackend<'b>,
        Cartesian2d<plotters::coord::types::RangedCoordf64, plotters::coord::types::RangedCoordf64>,
    >,
    ReportError,
> {
    let mut chart = tryd!(
        ChartBuilder::on(root)
            .caption(title, (FONT_FAMILY, sizes.caption))
            .margin(10)
            .x_label_area_size(sizes.x_label_area)
            .y_label_area_size(sizes.y_label_area)
            .build_cartesian_2d(x0..x1, y0..y1),
        f
    );
    tryd!(
        chart
            .configure_mesh()
            .x_desc(x_label)
            .y_desc(y_label)
            .label_style((FONT_FAMILY, sizes.labels))
            .draw(),
        f
    );
    Ok(chart)
}

/// Draws residual curves of one variable: for each `(series name, points)` the mean error
/// per bin with ± one standard error bars, against the bin mean (continuous) or the
/// category index (categorical; labels on the axis are indices, names in the report's
/// table). The undefined bin is left out.
pub fn curves_figure(
    file: &Path,
    title: &str,
    x_label: &str,
    series: &[(String, Vec<CurvePoint>)],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, (900, 600)).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let defined = |p: &&CurvePoint| p.x.is_finite() && p.mean_db.is_finite();
    let (x0, x1) = padded_range(
        series
            .iter()
            .flat_map(|s| s.1.iter().filter(defined).map(|p| p.x)),
    );
    let (y0, y1) = padded_range(series.iter().flat_map(|s| {
        s.1.iter().filter(defined).flat_map(|p| {
            let e = standard_error_db(p);
            [p.mean_db - e, p.mean_db + e, 0.0]
        })
    }));
    let mut chart = chart_with_mesh(
        &root,
        [title, x_label, "mean error, predicted - measured (dB)"],
        (x0, x1),
        (y0, y1),
        &SINGLE_CHART,
        &f,
    )?;
    let colors = [SERIES_COLOR, HIGHLIGHT_COLOR, SECONDARY_COLOR];
    for (k, (name, points)) in series.iter().enumerate() {
        let color = colors[k % colors.len()];
        let pts: Vec<&CurvePoint> = points.iter().filter(defined).collect();
        tryd!(
            chart
                .draw_series(LineSeries::new(
                    pts.iter().map(|p| (p.x, p.mean_db)),
                    color.stroke_width(2)
                ))
                .map(|a| a
                    .label(name.as_str())
                    .legend(move |(x, y)| PathElement::new([(x, y), (x + 20, y)], color))),
            f
        );
        tryd!(
            chart.draw_series(pts.iter().map(|p| {
                let e = standard_error_db(p);
                PathElement::new(
                    [(p.x, p.mean_db - e), (p.x, p.mean_db + e)],
                    color.stroke_width(2),
                )
            })),
            f
        );
    }
    tryd!(draw_legend(&mut chart, 14, None), f);
    tryd!(root.present(), f);
    Ok(())
}

/// Draws binned points with their standard errors and sample counts (a residual curve as
/// the bins it is made of, not a line through them).
pub fn binned_points_figure(
    file: &Path,
    title: &str,
    x_label: &str,
    points: &[CurvePoint],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, (900, 600)).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let pts: Vec<&CurvePoint> = points
        .iter()
        .filter(|p| p.x.is_finite() && p.mean_db.is_finite())
        .collect();
    let err = standard_error_db;
    let (x0, x1) = padded_range(pts.iter().map(|p| p.x));
    let (y0, y1) = padded_range(
        pts.iter()
            .flat_map(|p| [p.mean_db - 2.0 * err(p), p.mean_db + 2.0 * err(p), 0.0]),
    );
    let mut chart = chart_with_mesh(
        &root,
        [
            title,
            x_label,
            "partial residual, predicted - measured (dB)",
        ],
        (x0, x1),
        (y0, y1),
        &SINGLE_CHART,
        &f,
    )?;
    tryd!(
        chart.draw_series(std::iter::once(PathElement::new(
            [(x0, 0.0), (x1, 0.0)],
            BLACK.mix(0.4).stroke_width(1)
        ))),
        f
    );
    // 95 % band (two standard errors over flyovers), then the points and their counts.
    tryd!(
        chart.draw_series(pts.iter().map(|p| {
            PathElement::new(
                [
                    (p.x, p.mean_db - 2.0 * err(p)),
                    (p.x, p.mean_db + 2.0 * err(p)),
                ],
                SERIES_COLOR.mix(0.35).stroke_width(6),
            )
        })),
        f
    );
    tryd!(
        chart.draw_series(pts.iter().map(|p| Circle::new(
            (p.x, p.mean_db),
            5,
            SERIES_COLOR.filled()
        ))),
        f
    );
    tryd!(
        chart.draw_series(pts.iter().map(|p| {
            Text::new(
                format!("n={}", p.count),
                (p.x, p.mean_db + 2.0 * err(p)),
                (FONT_FAMILY, 12),
            )
        })),
        f
    );
    tryd!(root.present(), f);
    Ok(())
}

/// Draws one bar per named group, for each `(series name, values)` side by side (mean
/// error per band, rms per flight type, before/after).
pub fn bars_figure(
    file: &Path,
    title: &str,
    y_label: &str,
    groups: &[String],
    series: &[(String, Vec<f64>)],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, (1000, 600)).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let n = groups.len().max(1);
    let (y0, y1) = padded_range(
        series
            .iter()
            .flat_map(|s| s.1.iter().copied())
            .chain(std::iter::once(0.0)),
    );
    let mut chart = tryd!(
        ChartBuilder::on(&root)
            .caption(title, (FONT_FAMILY, 20))
            .margin(10)
            .x_label_area_size(60)
            .y_label_area_size(60)
            .build_cartesian_2d(0.0..n as f64, y0..y1),
        f
    );
    let names = groups.to_vec();
    tryd!(
        chart
            .configure_mesh()
            .disable_x_mesh()
            .x_labels(n.min(30))
            .x_label_formatter(&|x| {
                let i = x.floor() as usize;
                names.get(i).cloned().unwrap_or_default()
            })
            .y_desc(y_label)
            .label_style((FONT_FAMILY, 13))
            .draw(),
        f
    );
    let colors = [SERIES_COLOR, HIGHLIGHT_COLOR, SECONDARY_COLOR];
    let k_count = series.len().max(1) as f64;
    for (k, (name, values)) in series.iter().enumerate() {
        let color = colors[k % colors.len()];
        let width = 0.8 / k_count;
        tryd!(
            chart
                .draw_series(
                    values
                        .iter()
                        .enumerate()
                        .filter(|(_, v)| v.is_finite())
                        .map(|(i, &v)| {
                            let a = i as f64 + 0.1 + k as f64 * width;
                            Rectangle::new([(a, 0.0), (a + width, v)], color.filled())
                        })
                )
                .map(
                    |a| a.label(name.as_str()).legend(move |(x, y)| Rectangle::new(
                        [(x, y - 5), (x + 15, y + 5)],
                        color.filled()
                    ))
                ),
            f
        );
    }
    if series.len() > 1 {
        tryd!(draw_legend(&mut chart, 14, None), f);
    }
    tryd!(root.present(), f);
    Ok(())
}

/// The flyover shown in the LA(t) figure: the validated flyover with the most LA frames
/// (first in flyover order on ties), and its up to four microphones with the highest
/// measured LAmax.
fn la_series(result: &LooResult) -> Option<(String, Vec<LaSeries>)> {
    let t = &result.table;
    let mut frames = vec![0usize; t.flyovers.len()];
    for s in t.grain(Grain::La) {
        frames[s.flyover as usize] += 1;
    }
    let (best, &count) = frames
        .iter()
        .enumerate()
        .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(&a.0)))?;
    if count == 0 {
        return None;
    }
    la_series_of(result, best)
}

/// The flyovers with the largest SEL rms error, worst first (at most `n`).
fn worst_flyovers(result: &LooResult, n: usize) -> Vec<(usize, f64)> {
    let t = &result.table;
    let mut sq = vec![(0.0, 0usize); t.flyovers.len()];
    for s in t.grain(Grain::Sel) {
        let e = s.error_db();
        if e.is_finite() {
            sq[s.flyover as usize].0 += e * e;
            sq[s.flyover as usize].1 += 1;
        }
    }
    let mut out: Vec<(usize, f64)> = sq
        .iter()
        .enumerate()
        .filter(|(_, (_, c))| *c > 0)
        .map(|(f, (s, c))| (f, (s / *c as f64).sqrt()))
        .collect();
    out.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    out.truncate(n);
    out
}

/// LA(t) of flyover `best` at its four loudest microphones.
fn la_series_of(result: &LooResult, best: usize) -> Option<(String, Vec<LaSeries>)> {
    let t = &result.table;
    let mut peaks: Vec<(u16, f64)> = t
        .grain(Grain::Lamax)
        .filter(|s| s.flyover as usize == best)
        .map(|s| (s.mic, s.measured()))
        .collect();
    peaks.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    let series = peaks
        .iter()
        .take(4)
        .map(|&(mic, _)| {
            let mut frames: Vec<(f64, f64, f64)> = t
                .grain(Grain::La)
                .filter(|s| s.flyover as usize == best && s.mic == mic)
                .map(|s| (t.reception_s(s), s.measured(), s.predicted()))
                .collect();
            frames.sort_by(|a, b| a.0.total_cmp(&b.0));
            LaSeries {
                microphone: t.microphones[mic as usize].id.clone(),
                frames,
            }
        })
        .collect();
    Some((t.flyovers[best].id.clone(), series))
}

/// The diagnosis as tables: support (in-sample beside leave-one-out, by region, what to
/// fly), then the joint ranking of the physical variables.
fn diagnosis_tables(d: &Diagnosis, in_sample: Option<&InSample>) -> Vec<HtmlTable> {
    let mut out = Vec::new();
    if let Some(i) = in_sample {
        out.push(HtmlTable::new(
            "Support: in-sample (each flyover's own hemispheres in the database) beside \
             leave-one-out",
            &[
                "grain",
                "rms leave-one-out dB",
                "rms in-sample dB",
                "mean leave-one-out",
                "mean in-sample",
            ],
            i.overall
                .iter()
                .chain(&i.sel_per_flight_type)
                .map(|r| {
                    vec![
                        r.group.clone(),
                        format!("{:.2}", r.leave_one_out.rms_db),
                        format!("{:.2}", r.in_sample.rms_db),
                        format!("{:+.2}", r.leave_one_out.mean_db),
                        format!("{:+.2}", r.in_sample.mean_db),
                    ]
                })
                .collect(),
        ));
    }
    let (keys, directions) = match &d.support.in_sample {
        Some(i) => (&i.key_regions, &i.direction_regions),
        None => (&d.support.key_regions, &d.support.direction_regions),
    };
    for (what, regions) in [("key", keys), ("direction", directions)] {
        out.push(HtmlTable::new(
            format!("Support by {what} region: {}", d.support.sentence),
            &[
                "region",
                "support rms dB",
                "mean error dB",
                "share",
                "samples",
                "flyovers",
                "what to fly",
            ],
            regions
                .iter()
                .map(|r| {
                    vec![
                        r.label.clone(),
                        format!("{:.2}", r.rms_db),
                        format!("{:+.2}", r.mean_db),
                        format!("{:.0} %", 100.0 * r.share),
                        r.samples.to_string(),
                        r.flyovers.to_string(),
                        r.advice.clone(),
                    ]
                })
                .collect(),
        ));
    }
    out.push(HtmlTable::new(
        format!("Diagnosis beyond support: {}", d.statistic),
        &[
            "rank",
            "variable [collinear proxies]",
            "explained rms dB",
            "p",
            "p (Holm)",
            "significant",
            "effects",
            "flyovers carrying it",
        ],
        d.ranking
            .iter()
            .enumerate()
            .map(|(k, u)| {
                vec![
                    (k + 1).to_string(),
                    u.name.clone(),
                    format!("{:.2}", u.explained_rms_db),
                    format!("{:.4}", u.p_value),
                    format!("{:.4}", u.p_adjusted),
                    if u.significant { "yes" } else { "no" }.into(),
                    u.note.clone(),
                    u.flyover_gains
                        .iter()
                        .take(3)
                        .map(|g| g.0.clone())
                        .collect::<Vec<_>>()
                        .join(", "),
                ]
            })
            .collect(),
    ));
    if let Some(b) = &d.between_flights {
        out.push(HtmlTable::new(
            "A change between flights at one class of microphones: the SEL error's contrast \
             between ground classes (departures from each microphone's three nearest), its \
             standard deviation over flights against random groups of the same microphones \
             (999 permutations of the ground labels)",
            &[
                "classes (microphones)",
                "flights",
                "contrast sd dB",
                "random groups dB",
                "excess dB",
                "p",
                "significant",
            ],
            vec![vec![
                b.classes
                    .iter()
                    .map(|(l, n)| format!("{l} ({n})"))
                    .collect::<Vec<_>>()
                    .join(", "),
                b.flights.to_string(),
                format!("{:.2}", b.contrast_sd_db),
                format!("{:.2}", b.random_contrast_sd_db),
                format!("{:.2}", b.excess_db),
                format!("{:.3}", b.p_value),
                if b.significant { "yes" } else { "no" }.into(),
            ]],
        ));
    }
    out
}

/// Mean measured and predicted SEL per microphone over the validated flyovers.
fn sel_points(result: &LooResult) -> Vec<SelPoint> {
    let t = &result.table;
    let n = t.microphones.len();
    let mut sum = vec![(0.0, 0.0, 0usize); n];
    for s in t.grain(Grain::Sel) {
        let e = &mut sum[s.mic as usize];
        e.0 += s.measured();
        e.1 += s.predicted();
        e.2 += 1;
    }
    t.microphones
        .iter()
        .zip(sum)
        .filter(|(_, s)| s.2 > 0)
        .map(|(m, s)| SelPoint {
            x_m: m.x_m,
            y_m: m.y_m,
            measured_db: s.0 / s.2 as f64,
            predicted_db: s.1 / s.2 as f64,
        })
        .collect()
}

fn stats_table(title: &str, rows: &[GroupStatistics]) -> HtmlTable {
    HtmlTable::new(
        title,
        &["group", "count", "mean dB", "rms dB", "p95 |e| dB"],
        rows.iter()
            .map(|r| {
                vec![
                    r.group.clone(),
                    r.count.to_string(),
                    format!("{:.2}", r.mean_db),
                    format!("{:.2}", r.rms_db),
                    format!("{:.2}", r.p95_abs_db),
                ]
            })
            .collect(),
    )
}

/// How many top variables get a residual-curve figure.
pub const TOP_CURVES: usize = 5;

/// Diagnosis units drawn with their partial-residual curves.
pub const TOP_DIAGNOSIS_CURVES: usize = 3;

/// Worst flyovers drawn with their LA(t).
pub const WORST_FLYOVERS: usize = 3;

/// Draws every figure of a run into `dir/figures/` and writes `dir/report.html` (figures
/// embedded, so the file opens alone); returns the files written.
pub fn write_validation_report(
    dir: &Path,
    summary: &Summary,
    result: &LooResult,
    versus: Option<&LooResult>,
) -> Result<Vec<PathBuf>, ReportError> {
    let figures_dir = dir.join("figures");
    std::fs::create_dir_all(&figures_dir).map_err(|e| ReportError {
        file: figures_dir.clone(),
        message: e.to_string(),
    })?;
    let mut figures: Vec<HtmlFigure> = Vec::new();
    let mut push = |file: PathBuf, caption: String| figures.push(HtmlFigure { file, caption });

    if let Some(d) = &summary.diagnosis {
        for (k, u) in d.ranking.iter().take(TOP_DIAGNOSIS_CURVES).enumerate() {
            let file = figures_dir.join(format!("diagnosis_{:02}_{}.png", k + 1, u.carrier));
            binned_points_figure(
                &file,
                &format!(
                    "#{} {}: {:.2} dB rms beyond support, p = {:.4} (Holm)",
                    k + 1,
                    u.name,
                    u.explained_rms_db,
                    u.p_adjusted
                ),
                &u.carrier,
                &u.curve,
            )?;
            push(
                file,
                format!(
                    "Diagnosis rank {}: partial residual of {} (the error minus every other \
                     term of the joint model), binned, with two standard errors over \
                     flyovers and the sample count of each bin; {}{}.",
                    k + 1,
                    u.carrier,
                    u.note,
                    if u.significant {
                        "; significant"
                    } else {
                        "; not significant"
                    }
                ),
            );
        }
    }
    for (rank, (flyover, rms)) in worst_flyovers(result, WORST_FLYOVERS)
        .into_iter()
        .enumerate()
    {
        if let Some((flight, series)) = la_series_of(result, flyover) {
            let file = figures_dir.join(format!("worst_{:02}_{flight}.png", rank + 1));
            la_time_figure(
                &file,
                &format!("worst flyover #{}: {flight}, SEL rms {rms:.2} dB", rank + 1),
                &series,
            )?;
            push(
                file,
                format!(
                    "Worst flyover #{} by SEL rms error ({flight}, {}): LA(t) measured and \
                     predicted at its four loudest microphones.",
                    rank + 1,
                    result.table.flyovers[flyover].description
                ),
            );
        }
    }
    if let Some((flight, series)) = la_series(result) {
        let file = figures_dir.join("la_time.png");
        la_time_figure(
            &file,
            &format!("flyover {flight}: LA(t), measured and predicted"),
            &series,
        )?;
        push(
            file,
            format!(
                "Measured and predicted LA(t) of flyover {flight} at its four loudest microphones (cf. seed Fig. 14)."
            ),
        );
    }
    let sel = sel_points(result);
    if !sel.is_empty() {
        let file = figures_dir.join("sel_maps.png");
        sel_maps_figure(
            &file,
            "SEL over the array, mean over the validated flyovers",
            &sel,
        )?;
        push(file, "Measured, predicted and difference SEL over the microphone array, each the mean over the validated flyovers (cf. seed Figs. 15-17).".into());
    }
    let w = &summary.where_it_fails;
    for (name, map, xl, yl) in [
        ("cells_mu_alpha", &w.mu_alpha_tpp, "mu", "alpha_TPP (deg)"),
        ("cells_mu_ct", &w.mu_thrust_coefficient, "mu", "C_T"),
        (
            "cells_theta3_phi3",
            &w.theta3_phi3,
            "theta3 (deg)",
            "phi3 (deg)",
        ),
    ] {
        if map.cells.is_empty() {
            continue;
        }
        let file = figures_dir.join(format!("{name}.png"));
        cell_map_figure(
            &file,
            &format!("mean LA error over ({}, {})", map.x, map.y),
            xl,
            yl,
            &map.cells,
        )?;
        push(
            file,
            format!("Mean LA error over ({}, {}) cells.", map.x, map.y),
        );
    }
    if let Some(band) = summary.statistics.iter().find(|g| g.grain == Grain::Band)
        && !band.per_band.is_empty()
    {
        let file = figures_dir.join("bands.png");
        // In frequency order (the campaign's band grid), not as text.
        let mut per_band = band.per_band.clone();
        let order = |g: &GroupStatistics| {
            result
                .table
                .bands
                .iter()
                .position(|b| *b == g.group)
                .unwrap_or(usize::MAX)
        };
        per_band.sort_by_key(order);
        let band = GrainStatistics {
            per_band,
            ..band.clone()
        };
        let groups: Vec<String> = band.per_band.iter().map(|g| g.group.clone()).collect();
        bars_figure(
            &file,
            "band level error per band",
            "dB",
            &groups,
            &[
                (
                    "mean".into(),
                    band.per_band.iter().map(|g| g.mean_db).collect(),
                ),
                (
                    "rms".into(),
                    band.per_band.iter().map(|g| g.rms_db).collect(),
                ),
            ],
        )?;
        push(
            file,
            "Mean and rms band-level error per band (nominal Hz, in frequency order).".into(),
        );
    }
    if let Some(b) = summary
        .diagnosis
        .as_ref()
        .and_then(|d| d.between_flights.as_ref())
        .filter(|b| !b.per_flight.is_empty() && b.classes.len() >= 2)
    {
        let file = figures_dir.join("between_flights.png");
        let groups: Vec<String> = b.per_flight.iter().map(|c| c.0.clone()).collect();
        bars_figure(
            &file,
            &format!(
                "{} minus {} SEL error, per flight (sd {:.2} dB; random groups {:.2} dB)",
                b.classes[0].0, b.classes[1].0, b.contrast_sd_db, b.random_contrast_sd_db
            ),
            "contrast less its mean, dB",
            &groups,
            &[(
                "contrast".into(),
                b.per_flight.iter().map(|c| c.1).collect(),
            )],
        )?;
        push(
            file,
            format!(
                "A change between flights at one class of microphones: per flight, the mean SEL \
                 error (departures from each microphone's three nearest) at the {} microphones \
                 minus that at the {} ones, less its mean over flights. Random groups of the \
                 same microphones give {:.2} dB sd; p = {:.3}{}.",
                b.classes[0].0,
                b.classes[1].0,
                b.random_contrast_sd_db,
                b.p_value,
                if b.significant { ", significant" } else { "" }
            ),
        );
    }
    if !w.over_time.is_empty() {
        let file = figures_dir.join("over_time.png");
        curves_figure(
            &file,
            "mean LA error over time within flyovers",
            "position within the microphone's frames (0 first, 1 last)",
            &[("LA".into(), w.over_time.clone())],
        )?;
        push(file, "Mean LA error over time within flyovers.".into());
    }
    if !w.key_distance.is_empty() {
        let file = figures_dir.join("key_distance.png");
        curves_figure(
            &file,
            "mean LA error over the key's distance to the nearest hemisphere",
            "distance (normalised key units)",
            &[("LA".into(), w.key_distance.clone())],
        )?;
        push(file, "Database support: mean LA error against the distance of the key to the nearest stored hemisphere (a rise to the right says 'not enough flights here' rather than 'missing physics').".into());
    }
    for (k, a) in summary.attribution.iter().take(TOP_CURVES).enumerate() {
        let file = figures_dir.join(format!("curve_{:02}_{}.png", k + 1, a.variable));
        let mut series = vec![(summary.effects.join(","), a.curve.clone())];
        if let Some(c) = &summary.comparison
            && let Some(v) = c.per_top_variable.iter().find(|v| v.variable == a.variable)
        {
            series[0].0 = format!("before: {}", c.before_label());
            series.push((format!("after: {}", c.after_label()), v.after_curve.clone()));
        }
        curves_figure(
            &file,
            &format!(
                "#{} {}: explained fraction {:.3}",
                k + 1,
                a.variable,
                a.explained_fraction
            ),
            &a.variable,
            &series,
        )?;
        push(
            file,
            format!(
                "Residual curve of {} (rank {}): {}.",
                a.variable,
                k + 1,
                a.note
            ),
        );
    }
    if let Some(c) = &summary.comparison
        && !c.per_flight_type.is_empty()
    {
        let file = figures_dir.join("before_after.png");
        let groups: Vec<String> = c.per_flight_type.iter().map(|r| r.group.clone()).collect();
        bars_figure(
            &file,
            "SEL rms error per flight type, before and after",
            "rms (dB)",
            &groups,
            &[
                (
                    format!("before: {}", c.before_label()),
                    c.per_flight_type.iter().map(|r| r.before.rms_db).collect(),
                ),
                (
                    format!("after: {}", c.after_label()),
                    c.per_flight_type.iter().map(|r| r.after.rms_db).collect(),
                ),
            ],
        )?;
        push(
            file,
            "SEL rms error per flight type with each effect list.".into(),
        );
    }
    if let Some(map) = &summary.support_map {
        let file = figures_dir.join("support.png");
        crate::report::database::support_map_figure(
            &file,
            &format!(
                "{}: support (leave-one-flyover-out at the emission)",
                summary.campaign
            ),
            map,
        )?;
        push(
            file,
            "Support map: each flyover at its airspeed and flight-path angle, coloured by the \
             SEL-proxy error with which the others interpolate its emission when it is held \
             out; the thin ones (labelled) are to be repeated, the crosses are the suggested \
             flights between a thin flyover and its nearest in key space."
                .into(),
        );
    }
    let _ = versus;

    let mut tables = Vec::new();
    if let Some(d) = &summary.diagnosis {
        tables.extend(diagnosis_tables(d, summary.in_sample.as_ref()));
    }
    tables.push(stats_table(
        "Overall, per grain",
        &summary
            .statistics
            .iter()
            .map(|g| GroupStatistics {
                group: g.grain.name().into(),
                ..g.overall.clone()
            })
            .collect::<Vec<_>>(),
    ));
    if let Some(c) = &summary.comparison {
        tables.push(HtmlTable::new(
            format!(
                "Before ({}) / after ({}), {} common flyovers",
                c.before_label(),
                c.after_label(),
                c.common_flyovers
            ),
            &[
                "grain or group",
                "rms before dB",
                "rms after dB",
                "ratio",
                "mean before",
                "mean after",
            ],
            c.overall
                .iter()
                .map(|r| (String::new(), r))
                .chain(c.per_flight_type.iter().map(|r| ("SEL, ".to_string(), r)))
                .chain(
                    c.per_flight_type_lamax
                        .iter()
                        .map(|r| ("LAmax, ".to_string(), r)),
                )
                .map(|(grain, r)| {
                    vec![
                        format!("{grain}{}", r.group),
                        format!("{:.2}", r.before.rms_db),
                        format!("{:.2}", r.after.rms_db),
                        format!("{:.2}", r.rms_ratio),
                        format!("{:.2}", r.before.mean_db),
                        format!("{:.2}", r.after.mean_db),
                    ]
                })
                .chain(c.per_top_variable.iter().map(|v| {
                    vec![
                        format!("explained by {}", v.variable),
                        format!("{:.3}", v.before_fraction),
                        format!("{:.3}", v.after_fraction),
                        String::new(),
                        String::new(),
                        String::new(),
                    ]
                }))
                .collect(),
        ));
    }
    tables.push(HtmlTable::new(
        format!(
            "Attribution ({} grain): {}",
            summary.attribution_grain.name(),
            summary.attribution_statistic
        ),
        &[
            "rank",
            "variable",
            "explained fraction",
            "permutation baseline",
            "significant",
            "effects",
        ],
        summary
            .attribution
            .iter()
            .enumerate()
            .map(|(k, a)| {
                vec![
                    (k + 1).to_string(),
                    a.variable.clone(),
                    format!("{:.4}", a.explained_fraction),
                    format!("{:.4}", a.permutation_fraction),
                    if a.significant { "yes" } else { "no" }.into(),
                    a.note.clone(),
                ]
            })
            .collect(),
    ));
    for g in &summary.statistics {
        tables.push(stats_table(
            &format!("{} per flight type", g.grain.name()),
            &g.per_flight_type,
        ));
        tables.push(stats_table(
            &format!("{} per ground", g.grain.name()),
            &g.per_ground,
        ));
    }
    if let Some(g) = summary.statistics.iter().find(|g| g.grain == Grain::Sel) {
        tables.push(stats_table("SEL per microphone", &g.per_microphone));
        tables.push(stats_table("SEL per flyover", &g.per_flyover));
    }
    tables.push(stats_table(
        "LA: key inside / outside the hull",
        &[w.inside_hull.clone(), w.outside_hull.clone()],
    ));
    if let Some(record) = &summary.key_metric {
        tables.push(HtmlTable::new(
            format!(
                "Key metric {} ({})",
                record.metric,
                if record.selection.is_empty() {
                    "given"
                } else {
                    "chosen by leave-one-flyover-out at the emission"
                }
            ),
            &[
                "candidate",
                "SEL proxy rms dB",
                "LAmax proxy rms dB",
                "pairs",
            ],
            record
                .selection
                .iter()
                .map(|c| {
                    vec![
                        c.metric.to_string(),
                        format!("{:.2}", c.sel_rms_db),
                        format!("{:.2}", c.lamax_rms_db),
                        c.pairs.to_string(),
                    ]
                })
                .collect(),
        ));
    }
    if let Some(record) = &summary.condition_blend {
        tables.push(HtmlTable::new(
            format!(
                "Blend across conditions: {} ({})",
                record.domain,
                if record.selection.is_empty() {
                    "given"
                } else {
                    "chosen by the same cross-validation; the candidates in the other domains"
                }
            ),
            &[
                "candidate",
                "domain",
                "SEL proxy rms dB",
                "LAmax proxy rms dB",
                "pairs",
            ],
            record
                .selection
                .iter()
                .map(|c| {
                    vec![
                        c.metric.to_string(),
                        c.domain.to_string(),
                        format!("{:.2}", c.sel_rms_db),
                        format!("{:.2}", c.lamax_rms_db),
                        c.pairs.to_string(),
                    ]
                })
                .collect(),
        ));
    }
    if let Some(map) = &summary.support_map {
        tables.push(HtmlTable::new(
            format!(
                "Support map: suggested flights (median held-out SEL-proxy rms {:.2} dB; \
                 rules in THEORY.md section 11)",
                map.median_sel_rms_db
            ),
            &["fly", "because"],
            map.plan
                .iter()
                .map(|p| vec![p.fly.clone(), p.because.clone()])
                .collect(),
        ));
    }
    if !summary.skipped.is_empty() {
        tables.push(HtmlTable::new(
            "Flyovers not validated",
            &["flyover", "reason"],
            summary
                .skipped
                .iter()
                .map(|s| vec![s.id.clone(), s.reason.clone()])
                .collect(),
        ));
    }
    let html = dir.join("report.html");
    let title = format!(
        "hemiprint validation: {} ({})",
        summary.campaign,
        summary.effects.join(",")
    );
    let intro = format!(
        "Leave-one-out validation of {} flyovers with the effect list {} (hemiprint {}). Errors are predicted minus measured. {}",
        summary.flyovers_validated,
        summary.effects.join(", "),
        summary.program_version,
        summary
            .diagnosis
            .as_ref()
            .map(|d| format!("Verdict: {}", d.verdict))
            .unwrap_or_default()
    );
    write_html(&html, &title, &intro, &tables, &figures)?;
    let mut files: Vec<PathBuf> = figures.iter().map(|f| f.file.clone()).collect();
    files.push(html);
    Ok(files)
}
