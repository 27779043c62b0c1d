//! The figures of `hemiprint inspect --plots DIR`, after the seed tool:
//!
//! - [`key_coverage_figure`]: every stored key (α_TPP, C_T, μ) in a 3-D view and in the
//!   (μ, α_TPP) and (μ, C_T) projections (seed Figs. 4 and 5);
//! - [`directivity_coverage_figure`]: the directions of one hemisphere in the directivity
//!   plane `(θ3 cos φ3, θ3 sin φ3)`, coloured by the sample's OASPL at 1 m;
//! - [`support_figure`]: the support map (`--support`) in flight-condition space;
//! - [`doc32_conditions_figure`] and [`doc32_hemisphere_figure`]: a Doc 32 database's flight
//!   conditions, and one of its hemispheres on the (φ, θ) grid.
//!
//! Inputs are plain numbers; the caller computes them.

use crate::report::style::{FONT_FAMILY, SERIES_COLOR, padded_range, register_fonts};
use crate::report::{ReportError, fail};
use crate::validation::SupportMap;

/// Size of the directivity figure: square, so that θ3 rings are circles.
const DIRECTIVITY_SIZE_PX: (u32, u32) = (900, 980);
use plotters::prelude::*;
use std::path::Path;

/// Draws the key coverage: a 3-D scatter of (α_TPP [deg], C_T, μ) and its two projections.
pub fn key_coverage_figure(file: &Path, title: &str, keys: &[[f64; 3]]) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, (1500, 600)).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let root = tryd!(root.titled(title, (FONT_FAMILY, 24)), f);
    let panels = root.split_evenly((1, 3));
    let alpha = padded_range(keys.iter().map(|k| k[0]));
    let ct = padded_range(keys.iter().map(|k| k[1]));
    let mu = padded_range(keys.iter().map(|k| k[2]));
    {
        let mut chart = tryd!(
            ChartBuilder::on(&panels[0]).margin(20).build_cartesian_3d(
                alpha.0..alpha.1,
                mu.0..mu.1,
                ct.0..ct.1
            ),
            f
        );
        chart.with_projection(|mut p| {
            p.pitch = 0.5;
            p.yaw = 0.6;
            p.scale = 0.8;
            p.into_matrix()
        });
        tryd!(
            chart
                .configure_axes()
                .label_style((FONT_FAMILY, 12))
                .max_light_lines(3)
                .draw(),
            f
        );
        tryd!(
            chart.draw_series(keys.iter().map(|k| Circle::new(
                (k[0], k[2], k[1]),
                2,
                SERIES_COLOR.filled()
            ))),
            f
        );
    }
    // (x key index, x label, x range, y key index, y label, y range)
    type Projection<'a> = (usize, &'a str, (f64, f64), usize, &'a str, (f64, f64));
    let projections: [Projection; 2] = [
        (2, "mu", mu, 0, "alpha_TPP (deg)", alpha),
        (2, "mu", mu, 1, "C_T", ct),
    ];
    for (panel, (xi, xname, xr, yi, yname, yr)) in panels[1..].iter().zip(projections) {
        let mut chart = tryd!(
            ChartBuilder::on(panel)
                .margin(15)
                .x_label_area_size(40)
                .y_label_area_size(70)
                .build_cartesian_2d(xr.0..xr.1, yr.0..yr.1),
            f
        );
        tryd!(
            chart
                .configure_mesh()
                .x_desc(xname)
                .y_desc(yname)
                .label_style((FONT_FAMILY, 14))
                .draw(),
            f
        );
        tryd!(
            chart.draw_series(keys.iter().map(|k| Circle::new(
                (k[xi], k[yi]),
                2,
                SERIES_COLOR.filled()
            ))),
            f
        );
    }
    tryd!(root.present(), f);
    Ok(())
}

/// One direction of a hemisphere for [`directivity_coverage_figure`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct DirectionPoint {
    /// θ3, degrees.
    pub theta3_deg: f64,
    /// φ3, degrees.
    pub phi3_deg: f64,
    /// Overall level at 1 m, dB (NaN: no band with data).
    pub oaspl_db: f64,
}

/// Draws one hemisphere's directions in the directivity plane, coloured by OASPL at 1 m,
/// with rings every 30° of θ3 (H1, the nose, to the right; H2, starboard, up).
pub fn directivity_coverage_figure(
    file: &Path,
    title: &str,
    points: &[DirectionPoint],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, DIRECTIVITY_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let mut chart = tryd!(
        ChartBuilder::on(&root)
            .caption(title, (FONT_FAMILY, 22))
            .margin(20)
            .margin_bottom(45)
            .x_label_area_size(60)
            .y_label_area_size(60)
            .build_cartesian_2d(-100.0..100.0f64, -100.0..100.0f64),
        f
    );
    tryd!(
        chart
            .configure_mesh()
            .x_desc("theta3 cos phi3 (deg), towards the nose")
            .y_desc("theta3 sin phi3 (deg), towards starboard")
            .label_style((FONT_FAMILY, 14))
            .draw(),
        f
    );
    for ring in [30.0, 60.0, 90.0] {
        tryd!(
            chart.draw_series(LineSeries::new(
                (0..=180).map(|k| {
                    let a = (k as f64 * 2.0).to_radians();
                    (ring * a.cos(), ring * a.sin())
                }),
                BLACK.mix(0.3),
            )),
            f
        );
    }
    let (lo, hi) = padded_range(points.iter().map(|p| p.oaspl_db));
    tryd!(
        chart.draw_series(points.iter().map(|p| {
            let (s, c) = p.phi3_deg.to_radians().sin_cos();
            let x = if p.oaspl_db.is_finite() {
                ((p.oaspl_db - lo) / (hi - lo)).clamp(0.0, 1.0)
            } else {
                0.0
            };
            let color = ViridisRGB::get_color(x);
            Circle::new((p.theta3_deg * c, p.theta3_deg * s), 7, color.filled())
        })),
        f
    );
    tryd!(
        root.draw(&Text::new(
            format!("colour: OASPL at 1 m, {lo:.1} (dark) to {hi:.1} dB (light)"),
            (30, DIRECTIVITY_SIZE_PX.1 as i32 - 22),
            (FONT_FAMILY, 16),
        )),
        f
    );
    tryd!(root.present(), f);
    Ok(())
}

/// One flyover of [`support_figure`].
#[derive(Debug, Clone, PartialEq)]
pub struct SupportPoint {
    /// Flyover id (drawn beside the thin ones).
    pub id: String,
    /// Mean airspeed, m/s.
    pub airspeed_m_s: f64,
    /// Mean flight-path angle, degrees.
    pub flight_path_angle_deg: f64,
    /// Held-out SEL-proxy rms, dB.
    pub sel_rms_db: f64,
    /// Listed in the plan.
    pub thin: bool,
}

/// Draws the support map in flight-condition space: each flyover at its (airspeed,
/// flight-path angle), coloured by its held-out SEL-proxy rms (0 dark to the largest
/// light), the thin ones labelled, and the suggested in-between flights as crosses.
pub fn support_figure(
    file: &Path,
    title: &str,
    flights: &[SupportPoint],
    suggested: &[(f64, f64)],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, (1100, 800)).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let root = tryd!(root.titled(title, (FONT_FAMILY, 22)), f);
    let xs = flights
        .iter()
        .map(|p| p.airspeed_m_s)
        .chain(suggested.iter().map(|s| s.0));
    let ys = flights
        .iter()
        .map(|p| p.flight_path_angle_deg)
        .chain(suggested.iter().map(|s| s.1));
    let (x0, x1) = padded_range(xs);
    let (y0, y1) = padded_range(ys);
    let mut chart = tryd!(
        ChartBuilder::on(&root)
            .margin(20)
            .margin_bottom(45)
            .x_label_area_size(45)
            .y_label_area_size(60)
            .build_cartesian_2d(x0..x1, y0..y1),
        f
    );
    tryd!(
        chart
            .configure_mesh()
            .x_desc("airspeed (m/s)")
            .y_desc("flight-path angle (deg)")
            .label_style((FONT_FAMILY, 15))
            .draw(),
        f
    );
    let top = flights
        .iter()
        .map(|p| p.sel_rms_db)
        .filter(|v| v.is_finite())
        .fold(0.0f64, f64::max)
        .max(0.1);
    tryd!(
        chart.draw_series(flights.iter().map(|p| {
            let x = if p.sel_rms_db.is_finite() {
                (p.sel_rms_db / top).clamp(0.0, 1.0)
            } else {
                0.0
            };
            Circle::new(
                (p.airspeed_m_s, p.flight_path_angle_deg),
                if p.thin { 9 } else { 6 },
                ViridisRGB::get_color(x).filled(),
            )
        })),
        f
    );
    tryd!(
        chart.draw_series(flights.iter().filter(|p| p.thin).map(|p| {
            Text::new(
                format!("{} {:.1} dB", p.id, p.sel_rms_db),
                (p.airspeed_m_s, p.flight_path_angle_deg),
                (FONT_FAMILY, 14),
            )
        })),
        f
    );
    tryd!(
        chart.draw_series(suggested.iter().map(|&(v, g)| Cross::new(
            (v, g),
            7,
            BLACK.stroke_width(2)
        ))),
        f
    );
    tryd!(
        root.draw(&Text::new(
            format!(
                "colour: held-out SEL-proxy rms, 0 (dark) to {top:.2} dB (light); large: thin, \
                 to repeat; crosses: suggested flights between a thin flyover and its nearest"
            ),
            (30, 735),
            (FONT_FAMILY, 14),
        )),
        f
    );
    tryd!(root.present(), f);
    Ok(())
}

/// [`support_figure`] of a support map: its flyovers, the thin ones those its plan
/// repeats, and its in-between flights.
pub fn support_map_figure(file: &Path, title: &str, map: &SupportMap) -> Result<(), ReportError> {
    let thin: Vec<&str> = map
        .plan
        .iter()
        .filter_map(|p| p.repeats.as_deref())
        .collect();
    let points: Vec<SupportPoint> = map
        .flights
        .iter()
        .map(|f| SupportPoint {
            id: f.id.clone(),
            airspeed_m_s: f.airspeed_m_s,
            flight_path_angle_deg: f.flight_path_angle_deg,
            sel_rms_db: f.sel_rms_db,
            thin: thin.contains(&f.id.as_str()),
        })
        .collect();
    let suggested: Vec<(f64, f64)> = map
        .plan
        .iter()
        .filter_map(|p| p.between.map(|b| (b[0], b[1])))
        .collect();
    support_figure(file, title, &points, &suggested)
}

/// Draws the flight conditions of a Doc 32 database: each hemisphere at its (airspeed, path
/// angle), labelled with its name.
pub fn doc32_conditions_figure(
    file: &Path,
    title: &str,
    conditions: &[(String, f64, f64)],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, (1100, 750)).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let v = padded_range(conditions.iter().map(|c| c.1));
    let g = padded_range(conditions.iter().map(|c| c.2));
    let mut chart = tryd!(
        ChartBuilder::on(&root)
            .caption(title, (FONT_FAMILY, 22))
            .margin(20)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(v.0..v.1, g.0..g.1),
        f
    );
    tryd!(
        chart
            .configure_mesh()
            .x_desc("airspeed V (m/s)")
            .y_desc("path angle gamma (deg)")
            .label_style((FONT_FAMILY, 14))
            .draw(),
        f
    );
    tryd!(
        chart.draw_series(conditions.iter().map(|c| Circle::new(
            (c.1, c.2),
            5,
            SERIES_COLOR.filled()
        ))),
        f
    );
    if conditions.len() <= 40 {
        tryd!(
            chart.draw_series(conditions.iter().map(|c| Text::new(
                c.0.clone(),
                (c.1, c.2),
                (FONT_FAMILY, 12)
            ))),
            f
        );
    }
    tryd!(root.present(), f);
    Ok(())
}

/// Draws one Doc 32 hemisphere: each bin of the (φ, θ) grid coloured by its A-weighted level
/// at the reference distance, missing bins grey (the gap fill takes them from their nearest
/// measured bin).
pub fn doc32_hemisphere_figure(
    file: &Path,
    title: &str,
    azimuth_deg: &[f64],
    polar_deg: &[f64],
    la_db: &[f64],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, (1100, 800)).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let half = |axis: &[f64]| {
        if axis.len() > 1 {
            0.5 * (axis[1] - axis[0])
        } else {
            5.0
        }
    };
    let (ha, hp) = (half(azimuth_deg), half(polar_deg));
    let a_range = (
        azimuth_deg.first().copied().unwrap_or(-90.0) - ha,
        azimuth_deg.last().copied().unwrap_or(90.0) + ha,
    );
    let p_range = (
        polar_deg.first().copied().unwrap_or(0.0) - hp,
        polar_deg.last().copied().unwrap_or(180.0) + hp,
    );
    let mut chart = tryd!(
        ChartBuilder::on(&root)
            .caption(title, (FONT_FAMILY, 22))
            .margin(20)
            .margin_bottom(45)
            .x_label_area_size(50)
            .y_label_area_size(60)
            .build_cartesian_2d(p_range.0..p_range.1, a_range.0..a_range.1),
        f
    );
    tryd!(
        chart
            .configure_mesh()
            .x_desc("polar angle theta (deg): 0 forward, 180 rearward")
            .y_desc("azimuth phi (deg): -90 port, +90 starboard")
            .label_style((FONT_FAMILY, 14))
            .draw(),
        f
    );
    let (lo, hi) = padded_range(la_db.iter().copied().filter(|x| x.is_finite()));
    let np = polar_deg.len();
    tryd!(
        chart.draw_series(azimuth_deg.iter().enumerate().flat_map(|(ia, &a)| {
            polar_deg.iter().enumerate().map(move |(ip, &p)| {
                let l = la_db.get(ia * np + ip).copied().unwrap_or(f64::NAN);
                let color = if l.is_finite() {
                    ViridisRGB::get_color(((l - lo) / (hi - lo)).clamp(0.0, 1.0))
                } else {
                    RGBColor(200, 200, 200)
                };
                Rectangle::new([(p - hp, a - ha), (p + hp, a + ha)], color.filled())
            })
        })),
        f
    );
    tryd!(
        root.draw(&Text::new(
            format!("colour: LA at the reference distance, {lo:.1} (dark) to {hi:.1} dB(A) (light); grey: no data"),
            (30, 778),
            (FONT_FAMILY, 16),
        )),
        f
    );
    tryd!(root.present(), f);
    Ok(())
}
