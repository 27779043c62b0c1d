//! The `[optimise]` table of a procedure file (docs/optimise.md): what may move, within which
//! bounds, under which constraints, towards which objective.
//!
//! ```toml
//! [optimise]
//! budget = 600                     # objective evaluations (--budget overrides)
//! seed = 1                         # (--seed overrides)
//! max_extrapolation_share = 0.25   # of the objective's exposure, keys or directions
//!
//! [[optimise.free]]                # one table per control point that moves
//! point = 2                        # 0-based index; not the first or the last
//! x_m = [-5500.0, -2500.0]         # bounds of each coordinate that moves
//! y_m = [-1500.0, 1500.0]
//! z_m = [150.0, 450.0]
//! v_m_s = [25.0, 45.0]
//!
//! [optimise.objective]
//! quantity = "population"          # area, population, points or flight-time
//! metric = "sel"                   # sel or lamax
//! raster = "village.asc"           # population: an ESRI ASCII grid of persons
//!
//! [optimise.second_objective]      # optional: a Pareto front of the two
//! quantity = "flight-time"
//!
//! [optimise.constraints]           # flyability and comfort are always enforced
//! max_flight_time_s = 240.0
//! final_glide_slope_deg = [4.0, 9.0]
//! final_glide_length_m = 800.0
//! min_height = [{ x_m = -2000.0, y_m = 600.0, radius_m = 500.0, height_m = 200.0 }]
//! max_power_kw = 550.0             # main-rotor power required, at most
//! ```
//!
//! The first and the last control points fix the start and end positions and speeds, and
//! the horizontal positions of the second and the last but one fix the start and end
//! headings (the clamped B-spline leaves its first point towards the second), so none of
//! these may move.

use super::raster::PopulationRaster;
use crate::domain::RasterError;
use crate::flight::procedure::{Carpet, Checker, Procedure, ProcedureError, parse_toml};
use crate::flight::trajectory::ControlPoint;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Default number of objective evaluations.
pub const DEFAULT_BUDGET: usize = 600;

/// Default limit of the share of the objective's exposure that comes from emission keys
/// outside the database's hull or directions outside its hemispheres' coverage.
pub const DEFAULT_MAX_EXTRAPOLATION_SHARE: f64 = 0.25;

/// Default size of the search carpet for an area objective, points.
pub const DEFAULT_SEARCH_POINTS: usize = 800;

/// A problem with the `[optimise]` table.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The procedure itself, or a key of the table, is wrong.
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// The population raster is wrong.
    #[error(transparent)]
    Raster(#[from] RasterError),
    /// The file has no `[optimise]` table.
    #[error("{}: no [optimise] table: say what may move and what to minimise (docs/optimise.md)", file.display())]
    Missing {
        /// The procedure file.
        file: PathBuf,
    },
}

/// A coordinate of a control point.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum Coordinate {
    /// East, m.
    X,
    /// North, m.
    Y,
    /// Height, m.
    Z,
    /// Ground speed, m/s.
    V,
}

impl Coordinate {
    /// This coordinate of `p`.
    pub fn of(self, p: &ControlPoint) -> f64 {
        match self {
            Coordinate::X => p.x_m,
            Coordinate::Y => p.y_m,
            Coordinate::Z => p.z_m,
            Coordinate::V => p.v_m_s,
        }
    }

    /// Sets this coordinate of `p` to `value`.
    pub fn set(self, p: &mut ControlPoint, value: f64) {
        match self {
            Coordinate::X => p.x_m = value,
            Coordinate::Y => p.y_m = value,
            Coordinate::Z => p.z_m = value,
            Coordinate::V => p.v_m_s = value,
        }
    }

    /// The key of the procedure file.
    pub fn key(self) -> &'static str {
        match self {
            Coordinate::X => "x_m",
            Coordinate::Y => "y_m",
            Coordinate::Z => "z_m",
            Coordinate::V => "v_m_s",
        }
    }
}

/// One coordinate the optimiser moves, with its bounds.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FreeCoordinate {
    /// 0-based index of the control point.
    pub point: usize,
    /// Which coordinate.
    pub coordinate: Coordinate,
    /// Lower bound.
    pub lo: f64,
    /// Upper bound.
    pub hi: f64,
}

/// The noise metric of an objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Metric {
    /// Sound exposure level, dB(A).
    Sel,
    /// Maximum A-weighted level, dB(A).
    Lamax,
}

impl Metric {
    /// The name in reports.
    pub fn label(self) -> &'static str {
        match self {
            Metric::Sel => "SEL",
            Metric::Lamax => "LAmax",
        }
    }
}

/// How the levels at named points combine into one objective.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Combine {
    /// `10 lg( (1/N) Σ 10^(L_i/10) )`.
    EnergyMean,
    /// The loudest point.
    Max,
}

/// A named noise-sensitive point.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct NamedPoint {
    /// Its name.
    pub name: String,
    /// East, m.
    pub x_m: f64,
    /// North, m.
    pub y_m: f64,
}

/// What to minimise.
#[derive(Debug, Clone, PartialEq)]
pub enum Objective {
    /// The area of the procedure's grid at or above `threshold_db`, km².
    Area {
        /// SEL or LAmax.
        metric: Metric,
        /// The threshold, dB(A).
        threshold_db: f64,
    },
    /// The persons of a raster exposed at or above `threshold_db`, or without a threshold
    /// the population-weighted exposure `Σ P_i 10^(L_i/10)` (reported as its
    /// population-weighted energy mean level).
    Population {
        /// SEL or LAmax.
        metric: Metric,
        /// The raster.
        raster: PopulationRaster,
        /// Count persons at or above this level, dB(A).
        threshold_db: Option<f64>,
    },
    /// The levels at named points.
    Points {
        /// SEL or LAmax.
        metric: Metric,
        /// The points.
        points: Vec<NamedPoint>,
        /// How they combine.
        combine: Combine,
    },
    /// The flight time, s.
    FlightTime,
}

impl Objective {
    /// A short description for reports, with its unit.
    pub fn describe(&self) -> String {
        match self {
            Objective::Area {
                metric,
                threshold_db,
            } => format!(
                "area at or above {threshold_db} dB(A) {} (km²)",
                metric.label()
            ),
            Objective::Population {
                metric,
                threshold_db: Some(t),
                ..
            } => format!("persons at or above {t} dB(A) {}", metric.label()),
            Objective::Population { metric, .. } => format!(
                "population-weighted {} exposure (person·10^(L/10))",
                metric.label()
            ),
            Objective::Points {
                metric, combine, ..
            } => format!(
                "{} {} at the named points (dB(A))",
                match combine {
                    Combine::EnergyMean => "energy mean",
                    Combine::Max => "largest",
                },
                metric.label()
            ),
            Objective::FlightTime => "flight time (s)".into(),
        }
    }

    /// A population-weighted exposure `E` (no threshold) as its population-weighted energy
    /// mean level `10 lg(E / Σ P_i)`, dB(A); `None` for any other objective.
    pub fn population_mean_level_db(&self, exposure: f64) -> Option<f64> {
        match self {
            Objective::Population {
                raster,
                threshold_db: None,
                ..
            } => Some(10.0 * (exposure / raster.total_persons()).log10()),
            _ => None,
        }
    }

    /// The noise metric, `None` for the flight time.
    pub fn metric(&self) -> Option<Metric> {
        match self {
            Objective::Area { metric, .. }
            | Objective::Population { metric, .. }
            | Objective::Points { metric, .. } => Some(*metric),
            Objective::FlightTime => None,
        }
    }
}

/// A minimum height over a circular area.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct HeightFloor {
    /// Centre east, m.
    pub x_m: f64,
    /// Centre north, m.
    pub y_m: f64,
    /// Radius, m (0: over the point only, within the check step).
    pub radius_m: f64,
    /// The least height above ground over the area, m.
    pub height_m: f64,
}

/// A window of the final glide slope.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct GlideWindow {
    /// Shallowest descent angle, deg (positive downwards).
    pub lo_deg: f64,
    /// Steepest descent angle, deg.
    pub hi_deg: f64,
    /// Horizontal length of the final segment it is measured over, m.
    pub length_m: f64,
}

/// The constraints beyond flyability and comfort (which always hold).
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct Constraints {
    /// Longest flight, s.
    pub max_flight_time_s: Option<f64>,
    /// The final glide slope's window.
    pub final_glide: Option<GlideWindow>,
    /// Minimum heights over points or areas.
    pub min_height: Vec<HeightFloor>,
    /// Largest main-rotor power required `P = P_i + P_0 + P_p + P_c` (THEORY.md section 5,
    /// "Power"), kW: the climb and acceleration capability of the installed power.
    pub max_power_kw: Option<f64>,
}

/// The whole `[optimise]` table, checked against its procedure.
#[derive(Debug, Clone, PartialEq)]
pub struct OptimiseSpec {
    /// Objective evaluations.
    pub budget: usize,
    /// Seed of the search.
    pub seed: u64,
    /// CMA-ES population λ (`None`: `4 + ⌊3 ln n⌋`, at least 8).
    pub population: Option<usize>,
    /// Largest share of the objective's exposure from extrapolated keys or directions.
    pub max_extrapolation_share: f64,
    /// The search carpet of an area objective (nx, ny).
    pub search_grid: (usize, usize),
    /// What moves.
    pub free: Vec<FreeCoordinate>,
    /// What to minimise.
    pub objective: Objective,
    /// A second objective: the result is a Pareto front.
    pub second_objective: Option<Objective>,
    /// The constraints.
    pub constraints: Constraints,
}

#[derive(Deserialize)]
struct RawFile {
    optimise: Option<Spanned<RawOptimise>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawOptimise {
    budget: Option<Spanned<i64>>,
    seed: Option<Spanned<i64>>,
    population: Option<Spanned<i64>>,
    max_extrapolation_share: Option<Spanned<f64>>,
    search_grid: Option<Spanned<RawGrid>>,
    free: Spanned<Vec<Spanned<RawFree>>>,
    objective: Spanned<RawObjective>,
    second_objective: Option<Spanned<RawObjective>>,
    constraints: Option<RawConstraints>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawGrid {
    nx: Spanned<i64>,
    ny: Spanned<i64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawFree {
    point: Spanned<i64>,
    x_m: Option<Spanned<Vec<f64>>>,
    y_m: Option<Spanned<Vec<f64>>>,
    z_m: Option<Spanned<Vec<f64>>>,
    v_m_s: Option<Spanned<Vec<f64>>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawObjective {
    quantity: Spanned<String>,
    metric: Option<Spanned<String>>,
    threshold_db: Option<Spanned<f64>>,
    raster: Option<Spanned<String>>,
    points: Option<Spanned<Vec<RawPoint>>>,
    combine: Option<Spanned<String>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawPoint {
    name: String,
    x_m: Spanned<f64>,
    y_m: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawConstraints {
    max_flight_time_s: Option<Spanned<f64>>,
    final_glide_slope_deg: Option<Spanned<Vec<f64>>>,
    final_glide_length_m: Option<Spanned<f64>>,
    #[serde(default)]
    min_height: Vec<Spanned<RawHeight>>,
    max_power_kw: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawHeight {
    x_m: Spanned<f64>,
    y_m: Spanned<f64>,
    radius_m: Spanned<f64>,
    height_m: Spanned<f64>,
}

fn integer(
    check: &Checker<'_>,
    v: &Spanned<i64>,
    key: &str,
    lo: i64,
    hi: i64,
) -> Result<i64, ProcedureError> {
    let n = *v.get_ref();
    if (lo..=hi).contains(&n) {
        Ok(n)
    } else {
        Err(check.error(
            v.span(),
            key,
            format!("{n} is not an integer in [{lo}, {hi}]"),
        ))
    }
}

/// Bounds `[lo, hi]` of a free coordinate: two finite numbers, `lo < hi`, within the
/// procedure file's own range of the coordinate and around its present value.
fn bounds(
    check: &Checker<'_>,
    v: &Spanned<Vec<f64>>,
    key: &str,
    range: (f64, f64),
    present: f64,
) -> Result<(f64, f64), ProcedureError> {
    let b = v.get_ref();
    let fail = |message: String| Err(check.error(v.span(), key, message));
    if b.len() != 2 {
        return fail(format!("{} values; expected two bounds [lo, hi]", b.len()));
    }
    let (lo, hi) = (b[0], b[1]);
    if !(lo.is_finite() && hi.is_finite() && lo < hi) {
        return fail(format!("[{lo}, {hi}] is not a range lo < hi"));
    }
    if lo < range.0 || hi > range.1 {
        return fail(format!(
            "[{lo}, {hi}] leaves the coordinate's range [{}, {}]",
            range.0, range.1
        ));
    }
    if present < lo || present > hi {
        return fail(format!(
            "the procedure's value {present} lies outside [{lo}, {hi}]; the search starts from it"
        ));
    }
    Ok((lo, hi))
}

fn metric(check: &Checker<'_>, o: &RawObjective, key: &str) -> Result<Metric, ProcedureError> {
    match &o.metric {
        None => Ok(Metric::Sel),
        Some(m) => match m.get_ref().as_str() {
            "sel" => Ok(Metric::Sel),
            "lamax" => Ok(Metric::Lamax),
            other => Err(check.error(
                m.span(),
                &format!("{key}.metric"),
                format!("`{other}` is not \"sel\" or \"lamax\""),
            )),
        },
    }
}

fn level(check: &Checker<'_>, v: &Spanned<f64>, key: &str) -> Result<f64, ProcedureError> {
    check.number(v, key, 0.0, 200.0, "a level in [0, 200] dB(A)")
}

fn objective(
    check: &Checker<'_>,
    o: &Spanned<RawObjective>,
    key: &str,
    base: &Path,
    procedure: &Procedure,
) -> Result<Objective, SpecError> {
    let span = o.span();
    let o = o.get_ref();
    let unused = |name: &str, present: bool| -> Result<(), ProcedureError> {
        if present {
            Err(check.error(
                span.clone(),
                &format!("{key}.{name}"),
                format!("`{}` does not use it", o.quantity.get_ref()),
            ))
        } else {
            Ok(())
        }
    };
    let quantity = o.quantity.get_ref().as_str();
    let parsed = match quantity {
        "area" => {
            unused("raster", o.raster.is_some())?;
            unused("points", o.points.is_some())?;
            unused("combine", o.combine.is_some())?;
            let t = o.threshold_db.as_ref().ok_or_else(|| {
                check.error(
                    span.clone(),
                    &format!("{key}.threshold_db"),
                    "missing: an area objective needs its threshold".into(),
                )
            })?;
            Objective::Area {
                metric: metric(check, o, key)?,
                threshold_db: level(check, t, &format!("{key}.threshold_db"))?,
            }
        }
        "population" => {
            unused("points", o.points.is_some())?;
            unused("combine", o.combine.is_some())?;
            let r = o.raster.as_ref().ok_or_else(|| {
                check.error(
                    span.clone(),
                    &format!("{key}.raster"),
                    "missing: a population objective needs an ESRI ASCII grid of persons".into(),
                )
            })?;
            let raster =
                PopulationRaster::from_file(&base.join(r.get_ref())).map_err(|e| match e {
                    // A file that cannot be read is named where the procedure names it.
                    RasterError::Io { source, .. } => SpecError::Procedure(check.error(
                        r.span(),
                        &format!("{key}.raster"),
                        format!("cannot read `{}`: {source}", r.get_ref()),
                    )),
                    bad => SpecError::Raster(bad),
                })?;
            if raster.total_persons() <= 0.0 {
                return Err(check
                    .error(
                        r.span(),
                        &format!("{key}.raster"),
                        "the raster holds nobody".into(),
                    )
                    .into());
            }
            Objective::Population {
                metric: metric(check, o, key)?,
                raster,
                threshold_db: o
                    .threshold_db
                    .as_ref()
                    .map(|t| level(check, t, &format!("{key}.threshold_db")))
                    .transpose()?,
            }
        }
        "points" => {
            unused("raster", o.raster.is_some())?;
            unused("threshold_db", o.threshold_db.is_some())?;
            let p = o.points.as_ref().ok_or_else(|| {
                check.error(
                    span.clone(),
                    &format!("{key}.points"),
                    "missing: a points objective needs [{ name, x_m, y_m }, ...]".into(),
                )
            })?;
            if p.get_ref().is_empty() {
                return Err(check
                    .error(p.span(), &format!("{key}.points"), "no points".into())
                    .into());
            }
            let mut points = Vec::new();
            for (i, q) in p.get_ref().iter().enumerate() {
                let k = |c: &str| format!("{key}.points[{i}].{c}");
                points.push(NamedPoint {
                    name: q.name.clone(),
                    x_m: check.number(
                        &q.x_m,
                        &k("x_m"),
                        -1e7,
                        1e7,
                        "a coordinate within ±1e7 m",
                    )?,
                    y_m: check.number(
                        &q.y_m,
                        &k("y_m"),
                        -1e7,
                        1e7,
                        "a coordinate within ±1e7 m",
                    )?,
                });
            }
            let combine = match &o.combine {
                None => Combine::EnergyMean,
                Some(c) => match c.get_ref().as_str() {
                    "energy-mean" => Combine::EnergyMean,
                    "max" => Combine::Max,
                    other => {
                        return Err(check
                            .error(
                                c.span(),
                                &format!("{key}.combine"),
                                format!("`{other}` is not \"energy-mean\" or \"max\""),
                            )
                            .into());
                    }
                },
            };
            Objective::Points {
                metric: metric(check, o, key)?,
                points,
                combine,
            }
        }
        "flight-time" => {
            for (name, present) in [
                ("metric", o.metric.is_some()),
                ("threshold_db", o.threshold_db.is_some()),
                ("raster", o.raster.is_some()),
                ("points", o.points.is_some()),
                ("combine", o.combine.is_some()),
            ] {
                unused(name, present)?;
            }
            Objective::FlightTime
        }
        other => {
            return Err(check
                .error(
                    o.quantity.span(),
                    &format!("{key}.quantity"),
                    format!(
                        "`{other}` is not \"area\", \"population\", \"points\" or \"flight-time\""
                    ),
                )
                .into());
        }
    };
    if matches!(parsed, Objective::Area { .. }) && !matches!(procedure.carpet, Carpet::Grid(_)) {
        return Err(check
            .error(
                span,
                &format!("{key}.quantity"),
                "an area objective needs a grid carpet".into(),
            )
            .into());
    }
    Ok(parsed)
}

impl OptimiseSpec {
    /// The objective and, if given, the second one, in that order.
    pub fn objectives(&self) -> Vec<&Objective> {
        std::iter::once(&self.objective)
            .chain(self.second_objective.as_ref())
            .collect()
    }

    /// Reads the `[optimise]` table of the procedure file `file` (its text `text`, already
    /// parsed into `procedure`).
    pub fn from_toml_str(
        text: &str,
        file: &Path,
        procedure: &Procedure,
    ) -> Result<OptimiseSpec, SpecError> {
        let raw: RawFile = parse_toml(text, file)?;
        let Some(table) = raw.optimise else {
            return Err(SpecError::Missing {
                file: file.to_path_buf(),
            });
        };
        let check = Checker { text, file };
        let base = file.parent().unwrap_or(Path::new("."));
        let table_span = table.span();
        let t = table.into_inner();
        if !matches!(procedure.carpet, Carpet::Grid(_)) {
            return Err(check
                .error(
                    table_span,
                    "optimise",
                    "the optimiser maps the footprints before and after: the procedure's carpet must be a grid".into(),
                )
                .into());
        }

        let budget = match &t.budget {
            Some(b) => integer(&check, b, "optimise.budget", 10, 1_000_000)? as usize,
            None => DEFAULT_BUDGET,
        };
        let seed = match &t.seed {
            Some(s) => integer(&check, s, "optimise.seed", 0, i64::MAX)? as u64,
            None => 1,
        };
        let population = t
            .population
            .as_ref()
            .map(|p| integer(&check, p, "optimise.population", 4, 10_000).map(|n| n as usize))
            .transpose()?;
        let max_extrapolation_share = match &t.max_extrapolation_share {
            Some(v) => check.number(
                v,
                "optimise.max_extrapolation_share",
                0.0,
                1.0,
                "a share in [0, 1]",
            )?,
            None => DEFAULT_MAX_EXTRAPOLATION_SHARE,
        };
        let search_grid = match &t.search_grid {
            Some(g) => {
                let g = g.get_ref();
                (
                    integer(&check, &g.nx, "optimise.search_grid.nx", 2, 2000)? as usize,
                    integer(&check, &g.ny, "optimise.search_grid.ny", 2, 2000)? as usize,
                )
            }
            None => default_search_grid(procedure),
        };

        let n = procedure.control_points.len();
        let mut free: Vec<FreeCoordinate> = Vec::new();
        for (i, entry) in t.free.get_ref().iter().enumerate() {
            let f = entry.get_ref();
            let key = |c: &str| format!("optimise.free[{i}].{c}");
            let point = integer(&check, &f.point, &key("point"), 0, n as i64 - 1)? as usize;
            if point == 0 || point == n - 1 {
                return Err(check
                    .error(
                        f.point.span(),
                        &key("point"),
                        format!(
                            "control point {point} is the {}: it fixes the {} position and speed",
                            if point == 0 { "first" } else { "last" },
                            if point == 0 { "start" } else { "end" }
                        ),
                    )
                    .into());
            }
            if free.iter().any(|c| c.point == point) {
                return Err(check
                    .error(
                        f.point.span(),
                        &key("point"),
                        format!("control point {point} is listed twice"),
                    )
                    .into());
            }
            let cp = procedure.control_points[point];
            let heading_point = point == 1 || point == n - 2;
            let coordinates = [
                (Coordinate::X, &f.x_m, (-1e7, 1e7), cp.x_m),
                (Coordinate::Y, &f.y_m, (-1e7, 1e7), cp.y_m),
                (Coordinate::Z, &f.z_m, (0.0, 1e4), cp.z_m),
                (Coordinate::V, &f.v_m_s, (0.1, 150.0), cp.v_m_s),
            ];
            let before = free.len();
            for (coordinate, v, range, present) in coordinates {
                let Some(v) = v else { continue };
                if heading_point && matches!(coordinate, Coordinate::X | Coordinate::Y) {
                    return Err(check
                        .error(
                            v.span(),
                            &key(coordinate.key()),
                            format!(
                                "control point {point}'s horizontal position fixes the {} heading (the path {} control point {} along it); only z_m and v_m_s of it may move",
                                if point == 1 { "start" } else { "end" },
                                if point == 1 { "leaves" } else { "arrives at" },
                                if point == 1 { 0 } else { n - 1 }
                            ),
                        )
                        .into());
                }
                let (lo, hi) = bounds(&check, v, &key(coordinate.key()), range, present)?;
                free.push(FreeCoordinate {
                    point,
                    coordinate,
                    lo,
                    hi,
                });
            }
            if free.len() == before {
                return Err(check
                    .error(
                        entry.span(),
                        &format!("optimise.free[{i}]"),
                        "no coordinate with bounds: give x_m, y_m, z_m or v_m_s = [lo, hi]".into(),
                    )
                    .into());
            }
        }
        if free.is_empty() {
            return Err(check
                .error(
                    t.free.span(),
                    "optimise.free",
                    "nothing may move: add [[optimise.free]] tables".into(),
                )
                .into());
        }

        let objective = objective(&check, &t.objective, "optimise.objective", base, procedure)?;
        let second_objective = t
            .second_objective
            .as_ref()
            .map(|o| objective_checked(&check, o, base, procedure, &objective))
            .transpose()?;

        let constraints = match &t.constraints {
            None => Constraints::default(),
            Some(c) => parse_constraints(&check, c)?,
        };
        Ok(OptimiseSpec {
            budget,
            seed,
            population,
            max_extrapolation_share,
            search_grid,
            free,
            objective,
            second_objective,
            constraints,
        })
    }
}

fn objective_checked(
    check: &Checker<'_>,
    o: &Spanned<RawObjective>,
    base: &Path,
    procedure: &Procedure,
    first: &Objective,
) -> Result<Objective, SpecError> {
    let second = objective(check, o, "optimise.second_objective", base, procedure)?;
    if &second == first {
        return Err(check
            .error(
                o.span(),
                "optimise.second_objective",
                "the same as the objective".into(),
            )
            .into());
    }
    Ok(second)
}

fn parse_constraints(check: &Checker<'_>, c: &RawConstraints) -> Result<Constraints, SpecError> {
    let max_flight_time_s = c
        .max_flight_time_s
        .as_ref()
        .map(|v| {
            check.number(
                v,
                "optimise.constraints.max_flight_time_s",
                1.0,
                1e6,
                "a time in [1, 1e6] s",
            )
        })
        .transpose()?;
    let final_glide = match (&c.final_glide_slope_deg, &c.final_glide_length_m) {
        (None, None) => None,
        (None, Some(l)) => {
            return Err(check
                .error(
                    l.span(),
                    "optimise.constraints.final_glide_length_m",
                    "no final_glide_slope_deg = [lo, hi] to measure over it".into(),
                )
                .into());
        }
        (Some(w), length) => {
            let b = w.get_ref();
            let key = "optimise.constraints.final_glide_slope_deg";
            if b.len() != 2 || !(b[0].is_finite() && b[1].is_finite() && b[0] < b[1]) {
                return Err(check
                    .error(
                        w.span(),
                        key,
                        format!("{b:?} is not a window [lo, hi] with lo < hi (deg, positive down)"),
                    )
                    .into());
            }
            if b[0] < -30.0 || b[1] > 30.0 {
                return Err(check
                    .error(w.span(), key, format!("{b:?} leaves [-30, 30] deg"))
                    .into());
            }
            Some(GlideWindow {
                lo_deg: b[0],
                hi_deg: b[1],
                length_m: match length {
                    Some(l) => check.number(
                        l,
                        "optimise.constraints.final_glide_length_m",
                        10.0,
                        1e5,
                        "a length in [10, 1e5] m",
                    )?,
                    None => 500.0,
                },
            })
        }
    };
    let mut min_height = Vec::new();
    for (i, h) in c.min_height.iter().enumerate() {
        let k = |s: &str| format!("optimise.constraints.min_height[{i}].{s}");
        let h = h.get_ref();
        min_height.push(HeightFloor {
            x_m: check.number(&h.x_m, &k("x_m"), -1e7, 1e7, "a coordinate within ±1e7 m")?,
            y_m: check.number(&h.y_m, &k("y_m"), -1e7, 1e7, "a coordinate within ±1e7 m")?,
            radius_m: check.number(
                &h.radius_m,
                &k("radius_m"),
                0.0,
                1e6,
                "a radius in [0, 1e6] m",
            )?,
            height_m: check.number(
                &h.height_m,
                &k("height_m"),
                0.0,
                1e4,
                "a height in [0, 1e4] m",
            )?,
        });
    }
    let max_power_kw = c
        .max_power_kw
        .as_ref()
        .map(|v| {
            check.number(
                v,
                "optimise.constraints.max_power_kw",
                1.0,
                1e5,
                "a power in [1, 1e5] kW",
            )
        })
        .transpose()?;
    Ok(Constraints {
        max_flight_time_s,
        final_glide,
        min_height,
        max_power_kw,
    })
}

/// The procedure's grid thinned to at most [`DEFAULT_SEARCH_POINTS`] points with the same
/// extent and aspect.
fn default_search_grid(procedure: &Procedure) -> (usize, usize) {
    match &procedure.carpet {
        Carpet::Grid(g) => {
            let n = (g.nx * g.ny) as f64;
            let f = (DEFAULT_SEARCH_POINTS as f64 / n).sqrt().min(1.0);
            (
                ((g.nx as f64 * f).round() as usize).max(2),
                ((g.ny as f64 * f).round() as usize).max(2),
            )
        }
        Carpet::Microphones { .. } => (2, 2),
    }
}
