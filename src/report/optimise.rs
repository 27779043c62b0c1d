//! The figures of `hemiprint optimise`: the procedure before and after (plan view, height
//! and ground speed, seed Fig. 7 style), the convergence of the search and the Pareto front.

use crate::report::flight::MUTED_COLOR;
use crate::report::style::{
    FIGURE_SIZE_PX, FONT_FAMILY, HIGHLIGHT_COLOR, SECONDARY_COLOR, SERIES_COLOR, draw_legend,
    padded_range, register_fonts,
};
use crate::report::{ReportError, fail};
use plotters::prelude::*;
use std::path::Path;

/// Colour of the procedure as given.
const BEFORE_COLOR: RGBColor = MUTED_COLOR;

/// One sample of a flown procedure.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlownPoint {
    /// East, m.
    pub x_m: f64,
    /// North, m.
    pub y_m: f64,
    /// Height, m.
    pub z_m: f64,
    /// Ground speed, m/s.
    pub speed_m_s: f64,
    /// Horizontal distance along the track to its end, m (negative before it).
    pub distance_m: f64,
}

/// A flown procedure and its control points.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct FlownProcedure<'a> {
    /// Legend label.
    pub label: &'a str,
    /// The path.
    pub path: &'a [FlownPoint],
    /// The control points (x, y, z, v).
    pub control_points: &'a [[f64; 4]],
}

/// Draws the plan view (with `persons`: populated cells as grey dots scaled by their
/// persons, and `points`: named points), the height and the ground speed of the procedure
/// before and after, into `file` (PNG).
pub fn procedure_comparison_figure(
    file: &Path,
    title: &str,
    before: &FlownProcedure<'_>,
    after: &FlownProcedure<'_>,
    persons: &[(f64, f64, f64)],
    points: &[(f64, f64)],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, (1200, 1200)).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let root = tryd!(root.titled(title, (FONT_FAMILY, 26)), f);
    let (plan, rest) = root.split_vertically(560);
    let (height, speed) = rest.split_vertically(300);
    let both = || before.path.iter().chain(after.path);
    let cps = || before.control_points.iter().chain(after.control_points);
    let x = padded_range(
        both()
            .map(|p| p.x_m)
            .chain(cps().map(|c| c[0]))
            .chain(persons.iter().map(|p| p.0)),
    );
    let y = padded_range(
        both()
            .map(|p| p.y_m)
            .chain(cps().map(|c| c[1]))
            .chain(persons.iter().map(|p| p.1))
            .chain(points.iter().map(|p| p.1)),
    );
    let mut chart = tryd!(
        ChartBuilder::on(&plan)
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(75)
            .build_cartesian_2d(x.0..x.1, y.0..y.1),
        f
    );
    tryd!(
        chart
            .configure_mesh()
            .x_desc("x east (m)")
            .y_desc("y north (m)")
            .label_style((FONT_FAMILY, 15))
            .draw(),
        f
    );
    let most = persons.iter().map(|p| p.2).fold(0.0, f64::max).max(1e-9);
    if !persons.is_empty() {
        tryd!(
            chart.draw_series(persons.iter().map(|&(px, py, n)| {
                let r = (2.0 + 6.0 * (n / most).sqrt()) as i32;
                Circle::new((px, py), r, RGBColor(90, 90, 90).mix(0.6).filled())
            })),
            f
        )
        .label("population (dot area ~ persons)")
        .legend(|(x, y)| Circle::new((x + 10, y), 6, RGBColor(90, 90, 90).filled()));
    }
    if !points.is_empty() {
        tryd!(
            chart.draw_series(points.iter().map(|&p| TriangleMarker::new(
                p,
                8,
                SECONDARY_COLOR.filled()
            ))),
            f
        )
        .label("noise-sensitive points")
        .legend(|(x, y)| TriangleMarker::new((x + 10, y), 8, SECONDARY_COLOR.filled()));
    }
    for (p, color) in [(before, BEFORE_COLOR), (after, SERIES_COLOR)] {
        tryd!(
            chart.draw_series(LineSeries::new(
                p.path.iter().map(|q| (q.x_m, q.y_m)),
                color.stroke_width(3),
            )),
            f
        )
        .label(p.label)
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
        tryd!(
            chart.draw_series(p.control_points.iter().map(|c| Circle::new(
                (c[0], c[1]),
                5,
                color.filled()
            ))),
            f
        );
    }
    tryd!(
        draw_legend(&mut chart, 15, Some(SeriesLabelPosition::LowerLeft)),
        f
    );
    type Getter = fn(&FlownPoint) -> f64;
    let panels: [(&DrawingArea<BitMapBackend<'_>, _>, &str, Getter); 2] = [
        (&height, "height (m)", |p| p.z_m),
        (&speed, "ground speed (m/s)", |p| p.speed_m_s),
    ];
    let d = padded_range(both().map(|p| p.distance_m));
    for (area, label, get) in panels {
        let v = padded_range(both().map(get).chain([0.0]));
        let mut c = tryd!(
            ChartBuilder::on(area)
                .margin(15)
                .x_label_area_size(45)
                .y_label_area_size(75)
                .build_cartesian_2d(d.0..d.1, v.0..v.1),
            f
        );
        tryd!(
            c.configure_mesh()
                .x_desc("horizontal distance to the end point (m)")
                .y_desc(label)
                .label_style((FONT_FAMILY, 15))
                .draw(),
            f
        );
        for (p, color) in [(before, BEFORE_COLOR), (after, SERIES_COLOR)] {
            tryd!(
                c.draw_series(LineSeries::new(
                    p.path.iter().map(|q| (q.distance_m, get(q))),
                    color.stroke_width(3),
                )),
                f
            );
        }
    }
    tryd!(root.present(), f);
    Ok(())
}

/// Draws the best objective against evaluations (one line per search) into `file` (PNG);
/// `points` are `(search, evaluations, best objective)`, NaN before the first feasible one.
pub fn convergence_figure(
    file: &Path,
    title: &str,
    y_label: &str,
    points: &[(usize, f64, f64)],
    start_value: f64,
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, FIGURE_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let x = padded_range(points.iter().map(|p| p.1).chain([0.0]));
    let y = padded_range(points.iter().map(|p| p.2).chain([start_value]));
    let mut chart = tryd!(
        ChartBuilder::on(&root)
            .caption(title, (FONT_FAMILY, 24))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(90)
            .build_cartesian_2d(x.0..x.1, y.0..y.1),
        f
    );
    tryd!(
        chart
            .configure_mesh()
            .x_desc("objective evaluations")
            .y_desc(y_label)
            .label_style((FONT_FAMILY, 15))
            .draw(),
        f
    );
    if start_value.is_finite() {
        tryd!(
            chart.draw_series(LineSeries::new(
                [(x.0, start_value), (x.1, start_value)],
                BEFORE_COLOR.stroke_width(2),
            )),
            f
        )
        .label("the procedure as given")
        .legend(|(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], BEFORE_COLOR.stroke_width(2)));
    }
    let runs = points.iter().map(|p| p.0).max().map_or(0, |m| m + 1);
    let palette = [
        SERIES_COLOR,
        HIGHLIGHT_COLOR,
        SECONDARY_COLOR,
        RGBColor(148, 103, 189),
        RGBColor(255, 127, 14),
    ];
    for run in 0..runs {
        let color = palette[run % palette.len()];
        tryd!(
            chart.draw_series(LineSeries::new(
                points
                    .iter()
                    .filter(|p| p.0 == run && p.2.is_finite())
                    .map(|p| (p.1, p.2)),
                color.stroke_width(3),
            )),
            f
        )
        .label(if runs == 1 {
            "best feasible so far".to_string()
        } else {
            format!("search {}", run + 1)
        })
        .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], color.stroke_width(3)));
    }
    tryd!(draw_legend(&mut chart, 15, None), f);
    tryd!(root.present(), f);
    Ok(())
}

/// Draws the Pareto front (first objective against the second), the procedure as given and
/// the chosen optimum into `file` (PNG).
pub fn pareto_figure(
    file: &Path,
    labels: (&str, &str),
    front: &[[f64; 2]],
    start: [f64; 2],
    chosen: [f64; 2],
) -> Result<(), ReportError> {
    register_fonts();
    let f = fail(file);
    let root = BitMapBackend::new(file, FIGURE_SIZE_PX).into_drawing_area();
    tryd!(root.fill(&WHITE), f);
    let x = padded_range(front.iter().map(|p| p[1]).chain([start[1], chosen[1]]));
    let y = padded_range(front.iter().map(|p| p[0]).chain([start[0], chosen[0]]));
    let mut chart = tryd!(
        ChartBuilder::on(&root)
            .caption("Pareto front", (FONT_FAMILY, 24))
            .margin(15)
            .x_label_area_size(45)
            .y_label_area_size(90)
            .build_cartesian_2d(x.0..x.1, y.0..y.1),
        f
    );
    tryd!(
        chart
            .configure_mesh()
            .x_desc(labels.1)
            .y_desc(labels.0)
            .label_style((FONT_FAMILY, 15))
            .draw(),
        f
    );
    tryd!(
        chart.draw_series(LineSeries::new(
            front.iter().map(|p| (p[1], p[0])),
            SERIES_COLOR.stroke_width(2),
        )),
        f
    );
    tryd!(
        chart.draw_series(front.iter().map(|p| Circle::new(
            (p[1], p[0]),
            6,
            SERIES_COLOR.filled()
        ))),
        f
    )
    .label("non-dominated candidates")
    .legend(|(x, y)| Circle::new((x + 10, y), 6, SERIES_COLOR.filled()));
    tryd!(
        chart.draw_series([Circle::new((start[1], start[0]), 8, BEFORE_COLOR.filled())]),
        f
    )
    .label("as given")
    .legend(|(x, y)| Circle::new((x + 10, y), 8, BEFORE_COLOR.filled()));
    tryd!(
        chart.draw_series([TriangleMarker::new(
            (chosen[1], chosen[0]),
            10,
            HIGHLIGHT_COLOR.filled()
        )]),
        f
    )
    .label("optimised.toml")
    .legend(|(x, y)| TriangleMarker::new((x + 10, y), 10, HIGHLIGHT_COLOR.filled()));
    tryd!(draw_legend(&mut chart, 15, None), f);
    tryd!(root.present(), f);
    Ok(())
}
