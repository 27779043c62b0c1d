//! The figures of the `fly` job, after the seed tool:
//!
//! - [`trajectory_figure`]: altitude (and ground speed) against the horizontal distance to
//!   the end point, with the control points (seed Fig. 7);
//! - [`emission_parameters_figure`]: `α_TPP`, `C_T`, `μ` against time (seed Fig. 10);
//!   [`emission_series_figure`] draws several histories (the optimiser's before and after);
//! - [`vrs_figure`]: the vortex-ring-state diagram, air-relative speed in the H1-H2 plane
//!   against descent speed along H3, with the forbidden region and the procedure's path
//!   (seed Fig. 9).
//!
//! Inputs are plain numbers; the caller computes them.

use crate::report::style::{
    FIGURE_SIZE_PX, FONT_FAMILY, HIGHLIGHT_COLOR, SECONDARY_COLOR, SERIES_COLOR, draw_legend,
    padded_range, register_fonts,
};
use crate::report::{ReportError, fail};
use plotters::prelude::*;
use std::path::Path;

/// One sample of the trajectory figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathPoint {
    /// Horizontal distance along the ground track to the end point, m (negative before it).
    pub distance_m: f64,
    /// Height, m.
    pub z_m: f64,
    /// Ground speed, m/s.
    pub speed_m_s: f64,
}

/// One sample of the emission-parameter figure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyPoint {
    /// Time, s.
    pub t_s: f64,
    /// `α_TPP`, degrees.
    pub alpha_tpp_deg: f64,
    /// `C_T`.
    pub thrust_coefficient: f64,
    /// `μ`.
    pub advance_ratio: f64,
}

/// One sample of the VRS diagram.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct VrsPoint {
    /// Air-relative speed in the H1-H2 plane, m/s.
    pub horizontal_m_s: f64,
    /// Air-relative descent speed along H3, m/s.
    pub descent_m_s: f64,
    /// True when this instant is inside the forbidden region.
    pub violating: bool,
}

/// Draws the trajectory figure into `file` (PNG): altitude on top, ground speed below, both
/// against the distance to the end point; control points as red dots (at the distance of
/// the path point nearest to them horizontally).
pub fn trajectory_figure(
    file: &Path,
    title: &str,
    path: &[PathPoint],
    control_points: &[PathPoint],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, FIGURE_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let (upper, lower) = root.split_vertically(FIGURE_SIZE_PX.1 * 3 / 5);
    let x = padded_range(path.iter().chain(control_points).map(|p| p.distance_m));
    let z = padded_range(
        path.iter()
            .chain(control_points)
            .map(|p| p.z_m)
            .chain([0.0]),
    );
    let mut chart = tryd!(
        ChartBuilder::on(&upper)
            .caption(title, (FONT_FAMILY, 26))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x.0..x.1, z.0..z.1),
        f
    );
    tryd!(
        chart
            .configure_mesh()
            .x_desc("horizontal distance to end point (m)")
            .y_desc("altitude (m)")
            .label_style((FONT_FAMILY, 16))
            .draw(),
        f
    );
    tryd!(
        chart.draw_series(LineSeries::new(
            path.iter().map(|p| (p.distance_m, p.z_m)),
            SERIES_COLOR.stroke_width(3),
        )),
        f
    )
    .label("trajectory")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], SERIES_COLOR.stroke_width(3)));
    tryd!(
        chart.draw_series(control_points.iter().map(|p| Circle::new(
            (p.distance_m, p.z_m),
            6,
            HIGHLIGHT_COLOR.filled()
        )),),
        f
    )
    .label("control points")
    .legend(|(x, y)| Circle::new((x + 10, y), 6, HIGHLIGHT_COLOR.filled()));
    tryd!(draw_legend(&mut chart, 16, None), f);
    let v = padded_range(
        path.iter()
            .chain(control_points)
            .map(|p| p.speed_m_s)
            .chain([0.0]),
    );
    let mut speed = tryd!(
        ChartBuilder::on(&lower)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(70)
            .build_cartesian_2d(x.0..x.1, v.0..v.1),
        f
    );
    tryd!(
        speed
            .configure_mesh()
            .x_desc("horizontal distance to end point (m)")
            .y_desc("ground speed (m/s)")
            .label_style((FONT_FAMILY, 16))
            .draw(),
        f
    );
    tryd!(
        speed.draw_series(LineSeries::new(
            path.iter().map(|p| (p.distance_m, p.speed_m_s)),
            SECONDARY_COLOR.stroke_width(3),
        )),
        f
    );
    tryd!(
        speed.draw_series(control_points.iter().map(|p| Circle::new(
            (p.distance_m, p.speed_m_s),
            6,
            HIGHLIGHT_COLOR.filled()
        )),),
        f
    );
    tryd!(root.present(), f);
    Ok(())
}

/// Draws `α_TPP`, `C_T` and `μ` against time, one panel each, into `file` (PNG).
pub fn emission_parameters_figure(
    file: &Path,
    title: &str,
    keys: &[KeyPoint],
) -> Result<(), ReportError> {
    emission_series_figure(
        file,
        title,
        &[KeySeries {
            label: None,
            keys,
            muted: false,
        }],
    )
}

/// One history of [`emission_series_figure`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeySeries<'a> {
    /// Legend label (`None`: no legend).
    pub label: Option<&'a str>,
    /// The samples.
    pub keys: &'a [KeyPoint],
    /// Drawn thin and grey (a reference, e.g. the procedure before optimisation).
    pub muted: bool,
}

/// Colour of a muted series.
pub const MUTED_COLOR: RGBColor = RGBColor(127, 127, 127);

/// Draws `α_TPP`, `C_T` and `μ` of every series against time, one panel each, into `file`
/// (PNG); the legend, if any series has a label, in the first panel.
pub fn emission_series_figure(
    file: &Path,
    title: &str,
    series: &[KeySeries<'_>],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, FIGURE_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let root = tryd!(root.titled(title, (FONT_FAMILY, 26)), f);
    let panels = root.split_evenly((3, 1));
    let all = || series.iter().flat_map(|s| s.keys.iter());
    let t = padded_range(all().map(|k| k.t_s));
    type Getter = fn(&KeyPoint) -> f64;
    let quantities: [(&str, Getter, RGBColor); 3] = [
        ("alpha_TPP (deg)", |k| k.alpha_tpp_deg, SERIES_COLOR),
        ("C_T", |k| k.thrust_coefficient, HIGHLIGHT_COLOR),
        ("mu", |k| k.advance_ratio, SECONDARY_COLOR),
    ];
    for (i, (panel, (label, get, color))) in panels.iter().zip(quantities).enumerate() {
        let y = padded_range(all().map(get));
        let mut chart = tryd!(
            ChartBuilder::on(panel)
                .margin(10)
                .x_label_area_size(40)
                .y_label_area_size(90)
                .build_cartesian_2d(t.0..t.1, y.0..y.1),
            f
        );
        tryd!(
            chart
                .configure_mesh()
                .x_desc("time (s)")
                .y_desc(label)
                .label_style((FONT_FAMILY, 15))
                .draw(),
            f
        );
        for s in series {
            let (c, width) = if s.muted {
                (MUTED_COLOR, 2)
            } else {
                (color, 3)
            };
            let drawn = tryd!(
                chart.draw_series(LineSeries::new(
                    s.keys.iter().map(|k| (k.t_s, get(k))),
                    c.stroke_width(width),
                )),
                f
            );
            if let Some(l) = s.label {
                drawn.label(l).legend(move |(x, y)| {
                    PathElement::new(vec![(x, y), (x + 20, y)], c.stroke_width(width))
                });
            }
        }
        if i == 0 && series.iter().any(|s| s.label.is_some()) {
            tryd!(draw_legend(&mut chart, 14, None), f);
        }
    }
    tryd!(root.present(), f);
    Ok(())
}

/// Draws the VRS diagram into `file` (PNG): the forbidden region `horizontal <
/// horizontal_limit_m_s` and `descent > descent_limit_m_s` shaded, the path as a line,
/// violating instants in red, start and end marked.
pub fn vrs_figure(
    file: &Path,
    title: &str,
    path: &[VrsPoint],
    horizontal_limit_m_s: f64,
    descent_limit_m_s: f64,
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, FIGURE_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let xmax = path
        .iter()
        .map(|p| p.horizontal_m_s)
        .fold(2.0 * horizontal_limit_m_s, f64::max)
        * 1.05;
    let (ylo, yhi) = padded_range(
        path.iter()
            .map(|p| p.descent_m_s)
            .chain([-2.0, 2.0 * descent_limit_m_s + 2.0]),
    );
    let mut chart = tryd!(
        ChartBuilder::on(&root)
            .caption(title, (FONT_FAMILY, 26))
            .margin(15)
            .x_label_area_size(50)
            .y_label_area_size(70)
            .build_cartesian_2d(0.0..xmax, ylo..yhi),
        f
    );
    tryd!(
        chart
            .configure_mesh()
            .x_desc("air-relative speed in the H1-H2 plane (m/s)")
            .y_desc("air-relative descent speed along H3 (m/s)")
            .label_style((FONT_FAMILY, 16))
            .draw(),
        f
    );
    tryd!(
        chart.draw_series(std::iter::once(Rectangle::new(
            [(0.0, descent_limit_m_s), (horizontal_limit_m_s, yhi)],
            HIGHLIGHT_COLOR.mix(0.2).filled(),
        ))),
        f
    )
    .label("vortex-ring state (forbidden)")
    .legend(|(x, y)| {
        Rectangle::new(
            [(x, y - 6), (x + 20, y + 6)],
            HIGHLIGHT_COLOR.mix(0.2).filled(),
        )
    });
    tryd!(
        chart.draw_series(LineSeries::new(
            path.iter().map(|p| (p.horizontal_m_s, p.descent_m_s)),
            SERIES_COLOR.stroke_width(3),
        )),
        f
    )
    .label("procedure")
    .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], SERIES_COLOR.stroke_width(3)));
    tryd!(
        chart.draw_series(path.iter().filter(|p| p.violating).map(|p| Circle::new(
            (p.horizontal_m_s, p.descent_m_s),
            4,
            HIGHLIGHT_COLOR.filled()
        )),),
        f
    );
    if let (Some(first), Some(last)) = (path.first(), path.last()) {
        for (p, text) in [(first, "start"), (last, "end")] {
            tryd!(
                chart.draw_series(std::iter::once(
                    EmptyElement::at((p.horizontal_m_s, p.descent_m_s))
                        + Circle::new((0, 0), 6, BLACK.filled())
                        + Text::new(text, (8, -18), (FONT_FAMILY, 16)),
                )),
                f
            );
        }
    }
    tryd!(draw_legend(&mut chart, 16, None), f);
    tryd!(root.present(), f);
    Ok(())
}
