//! Footprint outputs as text: the footprint CSV, ESRI ASCII grids, GeoJSON iso-contours.
//!
//! - **CSV** (`footprint.csv`): one row per receiver: id, x, y, metrics, coverage flags.
//! - **ESRI ASCII grid** (`.asc`): the standard six-line header (`ncols`, `nrows`,
//!   `xllcenter`, `yllcenter`, `cellsize`, `NODATA_value`) then rows from north to south, as
//!   GIS software reads it. Needs a grid carpet with equal x and y spacing; otherwise
//!   `xllcorner`/`yllcorner` with `dx`/`dy` (the GDAL extension) are written.
//! - **Time histories** (`time_histories.csv`, on request): one row per (carpet point,
//!   emission instant): id, reception time, LA at that time; a point's rows in increasing
//!   reception time.
//! - **Spectra** (`spectra_at_lamax.csv`, on request): one row per carpet point: id, x, y,
//!   reception time and level of LAmax, then the received band levels (unweighted, dB) at
//!   that instant, one column per band named as in FORMAT.md `levels.csv` (`L` and the nominal label).
//! - **GeoJSON** (`sel_contours.geojson`): a FeatureCollection of MultiPolygons, one per
//!   SEL threshold (every 5 dB), property `level_db`, from the `contour` crate (marching
//!   squares, linear smoothing) with origin and step set so that coordinates are metres in
//!   the carpet's frame (x east, y north).
//!
//! ```
//! use hemiprint::footprint::{esri_ascii_grid, GridGeometry};
//! let g = GridGeometry { x_min_m: 0.0, y_min_m: 0.0, dx_m: 10.0, dy_m: 10.0, nx: 2, ny: 2 };
//! let text = esri_ascii_grid(&g, &[1.0, 2.0, 3.0, f64::NAN]);
//! assert!(text.starts_with("ncols 2\nnrows 2\n"));
//! assert!(text.ends_with("3.00 -9999\n1.00 2.00\n"));
//! ```

use super::metrics::ReceiverMetrics;
use serde_json::json;
use std::fmt::Write;

/// Value written for missing cells.
pub const NODATA: f64 = -9999.0;

/// A regular grid: lower-left cell centre, spacing, size (row-major, y outer, from south).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GridGeometry {
    /// x of the first column, m.
    pub x_min_m: f64,
    /// y of the first (southmost) row, m.
    pub y_min_m: f64,
    /// Column spacing, m (0 for one column).
    pub dx_m: f64,
    /// Row spacing, m (0 for one row).
    pub dy_m: f64,
    /// Columns.
    pub nx: usize,
    /// Rows.
    pub ny: usize,
}

/// A metric column of the footprint.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Metric {
    /// SEL, dB(A).
    Sel,
    /// LAmax, dB(A).
    Lamax,
    /// SEL over the 10 dB-down period.
    Sel10,
    /// OASPL max.
    OasplMax,
    /// EPNL.
    Epnl,
}

impl Metric {
    /// All metrics in output order.
    pub const ALL: [Metric; 5] = [
        Metric::Sel,
        Metric::Lamax,
        Metric::Sel10,
        Metric::OasplMax,
        Metric::Epnl,
    ];

    /// Short name (CSV column, file stem).
    pub fn name(self) -> &'static str {
        match self {
            Metric::Sel => "sel_db",
            Metric::Lamax => "lamax_db",
            Metric::Sel10 => "sel_10db_down_db",
            Metric::OasplMax => "oaspl_max_db",
            Metric::Epnl => "epnl_db",
        }
    }

    /// The metric's value.
    pub fn of(self, m: &ReceiverMetrics) -> f64 {
        match self {
            Metric::Sel => m.sel_db,
            Metric::Lamax => m.lamax_db,
            Metric::Sel10 => m.sel_10db_down_db,
            Metric::OasplMax => m.oaspl_max_db,
            Metric::Epnl => m.epnl_db,
        }
    }
}

fn num(x: f64, digits: usize) -> String {
    if x.is_finite() {
        format!("{x:.digits$}")
    } else {
        String::new()
    }
}

/// The footprint CSV (module documentation); receivers as `(id, x, y)`.
pub fn footprint_csv(receivers: &[(String, f64, f64)], metrics: &[ReceiverMetrics]) -> String {
    let mut s = String::from("id,x_m,y_m");
    for m in Metric::ALL {
        s.push(',');
        s.push_str(m.name());
    }
    s.push_str(",t_lamax_s,outside_hull_fraction,outside_direction_fraction,max_key_distance,max_direction_distance_deg\n");
    for ((id, x, y), m) in receivers.iter().zip(metrics) {
        let _ = write!(s, "{id},{x:.3},{y:.3}");
        for metric in Metric::ALL {
            let _ = write!(s, ",{}", num(metric.of(m), 2));
        }
        let _ = writeln!(
            s,
            ",{},{:.4},{:.4},{},{}",
            num(m.t_lamax_s, 2),
            m.outside_hull_fraction,
            m.outside_direction_fraction,
            num(m.max_key_distance, 4),
            num(m.max_direction_distance_deg, 2)
        );
    }
    s
}

/// The time-history CSV (module documentation): for each receiver `(id, x, y)` its
/// reception times `times_s` and levels `la_db` (equal lengths; an empty level is NaN).
pub fn time_histories_csv(
    receivers: &[(String, f64, f64)],
    histories: &[(&[f64], &[f64])],
) -> String {
    let mut s = String::from("id,t_reception_s,la_db\n");
    for ((id, _, _), (t, la)) in receivers.iter().zip(histories) {
        for (t, l) in t.iter().zip(la.iter()) {
            let _ = writeln!(s, "{id},{t:.3},{}", num(*l, 2));
        }
    }
    s
}

/// The spectra CSV (module documentation): for each receiver `(id, x, y)` its metrics
/// (`t_lamax_s`, `lamax_db`) and its received band levels at LAmax on `bands`.
pub fn spectra_csv(
    receivers: &[(String, f64, f64)],
    bands: &crate::acoustics::bands::BandGrid,
    metrics: &[ReceiverMetrics],
    spectra_db: &[&[f64]],
) -> String {
    let mut s = String::from("id,x_m,y_m,t_lamax_s,lamax_db");
    for b in bands.bands() {
        s.push(',');
        s.push_str(&b.column_name());
    }
    s.push('\n');
    for (((id, x, y), m), spectrum) in receivers.iter().zip(metrics).zip(spectra_db) {
        let _ = write!(
            s,
            "{id},{x:.3},{y:.3},{},{}",
            num(m.t_lamax_s, 3),
            num(m.lamax_db, 2)
        );
        for &l in spectrum.iter() {
            let _ = write!(s, ",{}", num(l, 2));
        }
        s.push('\n');
    }
    s
}

/// An ESRI ASCII grid of `values` (row-major from the south, as the carpet) (module
/// documentation); NaN cells are [`NODATA`].
pub fn esri_ascii_grid(g: &GridGeometry, values: &[f64]) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "ncols {}", g.nx);
    let _ = writeln!(s, "nrows {}", g.ny);
    let square = g.nx < 2 || g.ny < 2 || (g.dx_m - g.dy_m).abs() <= 1e-9 * g.dx_m.abs();
    if square {
        let cell = if g.nx >= 2 { g.dx_m } else { g.dy_m.max(1.0) };
        let _ = writeln!(s, "xllcenter {}", g.x_min_m);
        let _ = writeln!(s, "yllcenter {}", g.y_min_m);
        let _ = writeln!(s, "cellsize {cell}");
    } else {
        let _ = writeln!(s, "xllcorner {}", g.x_min_m - 0.5 * g.dx_m);
        let _ = writeln!(s, "yllcorner {}", g.y_min_m - 0.5 * g.dy_m);
        let _ = writeln!(s, "dx {}", g.dx_m);
        let _ = writeln!(s, "dy {}", g.dy_m);
    }
    let _ = writeln!(s, "NODATA_value {NODATA}");
    for j in (0..g.ny).rev() {
        let row: Vec<String> = (0..g.nx)
            .map(|i| {
                let v = values.get(j * g.nx + i).copied().unwrap_or(f64::NAN);
                if v.is_finite() {
                    format!("{v:.2}")
                } else {
                    format!("{NODATA}")
                }
            })
            .collect();
        s.push_str(&row.join(" "));
        s.push('\n');
    }
    s
}

/// Thresholds every `step_db` dB covering the finite values (multiples of the step).
pub fn contour_thresholds_db(values: &[f64], step_db: f64) -> Vec<f64> {
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for &v in values.iter().filter(|v| v.is_finite()) {
        lo = lo.min(v);
        hi = hi.max(v);
    }
    if !lo.is_finite() || step_db.is_nan() || step_db <= 0.0 {
        return Vec::new();
    }
    let first = (lo / step_db).ceil() as i64;
    let last = (hi / step_db).floor() as i64;
    (first..=last).map(|k| k as f64 * step_db).collect()
}

/// GeoJSON iso-contours of `values` on grid `g` every `step_db` dB (module documentation):
/// a FeatureCollection, one MultiPolygon feature per threshold with properties `metric` and
/// `level_db`, coordinates in metres. `None` if the grid has fewer than 2 × 2 points.
pub fn geojson_contours(
    g: &GridGeometry,
    values: &[f64],
    step_db: f64,
    metric: &str,
) -> Option<serde_json::Value> {
    if g.nx < 2 || g.ny < 2 || values.len() != g.nx * g.ny {
        return None;
    }
    // The crate samples value (i, j) at pixel centre (i + 0.5, j + 0.5): shift the origin
    // by half a step so that value (i, j) lands on its receiver.
    let builder = contour::ContourBuilder::new(g.nx, g.ny, true)
        .x_origin(g.x_min_m - 0.5 * g.dx_m)
        .y_origin(g.y_min_m - 0.5 * g.dy_m)
        .x_step(g.dx_m)
        .y_step(g.dy_m);
    let clean: Vec<f64> = values
        .iter()
        .map(|&v| if v.is_finite() { v } else { -1e9 })
        .collect();
    let thresholds = contour_thresholds_db(values, step_db);
    let contours = builder.contours(&clean, &thresholds).ok()?;
    let features: Vec<serde_json::Value> = contours
        .iter()
        .map(|c| {
            let polygons: Vec<serde_json::Value> = c
                .geometry()
                .0
                .iter()
                .map(|p| {
                    let mut rings = vec![ring(&p.exterior().0)];
                    rings.extend(p.interiors().iter().map(|r| ring(&r.0)));
                    serde_json::Value::Array(rings)
                })
                .collect();
            json!({
                "type": "Feature",
                "properties": { "metric": metric, "level_db": c.threshold() },
                "geometry": { "type": "MultiPolygon", "coordinates": polygons },
            })
        })
        .collect();
    Some(json!({ "type": "FeatureCollection", "features": features }))
}

fn ring<C: Copy + Into<[f64; 2]>>(coords: &[C]) -> serde_json::Value {
    serde_json::Value::Array(
        coords
            .iter()
            .map(|&c| {
                let [x, y] = c.into();
                json!([(x * 1000.0).round() / 1000.0, (y * 1000.0).round() / 1000.0])
            })
            .collect(),
    )
}
