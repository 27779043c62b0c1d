//! The procedure file (TOML): what to fly and where to listen. Documented for users in
//! `docs/procedure.md`.
//!
//! ```toml
//! name = "6 deg approach with deceleration"   # optional
//! helicopter = "ec135.toml"     # a helicopter.toml (FORMAT.md), relative to this file,
//!                               # or an inline [helicopter] table with the same keys
//! mass_kg = 2550.0
//! emission_step_s = 0.5         # optional, default 0.5
//!
//! [atmosphere]                  # optional (default 15 °C, 80 %, 101.325 kPa, no lapse)
//! temperature_c = 15.0
//! relative_humidity_pct = 80.0
//! pressure_kpa = 101.325
//! temperature_lapse_k_per_m = 0.0   # optional
//!
//! [wind]                        # optional (default calm); keys as FORMAT.md flight.toml
//! speed_m_s = 3.0
//! from_deg = 270.0
//! reference_height_m = 10.0     # optional, 10
//! shear_exponent = 0.0          # optional, 0
//!
//! [[control_points]]            # at least 2; x east, y north, z up (m), v ground speed
//! x_m = -6000.0
//! y_m = 0.0
//! z_m = 500.0
//! v_m_s = 40.0
//!
//! [carpet]
//! kind = "grid"                 # or "microphones" with path = "microphones.csv"
//! x_min_m = -6000.0
//! x_max_m = 0.0
//! nx = 61
//! y_min_m = -2000.0
//! y_max_m = 2000.0
//! ny = 41
//! height_m = 1.2
//! ground = "grass"              # grass, concrete, or a flow resistivity in kPa s m^-2
//!
//! [outputs]                     # flags; unknown flags are kept in `extra`
//! sel = true
//! ```
//!
//! Every problem is reported with the file, the 1-based line and the key.

use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::domain::helicopter::Helicopter;
use crate::domain::{Ground, Microphone, Raster, RasterError};
use crate::flight::flyability::{FlyabilityReport, check_flyability};
use crate::flight::helicopter_file::HelicopterFileError;
use crate::flight::state::FlightState;
use crate::flight::toml_input::span_start;
use crate::flight::trajectory::{ControlPoint, Trajectory, TrajectoryError, TrimContext};
use crate::flight::trim::{Trim, trim};
use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;
use std::ops::Range;
use std::path::{Path, PathBuf};
use toml::Spanned;

/// Default emission step, s (the seed used 1 s; DESIGN.md's reference case 0.5 s).
pub const DEFAULT_EMISSION_STEP_S: f64 = 0.5;

/// Largest step of the flyability and comfort checks, s.
pub const CHECK_STEP_S: f64 = 0.1;

/// Largest carpet accepted, points (a guard against typos such as `nx = 100000`).
pub const MAX_CARPET_POINTS: usize = 25_000_000;

/// A problem with a procedure file.
#[derive(Debug, thiserror::Error)]
pub enum ProcedureError {
    /// A file could not be read: check the path (relative to the procedure file).
    #[error("{}: cannot read: {source}", file.display())]
    Io {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// Not valid TOML, an unknown or missing key, or a value of the wrong type.
    #[error("{}:{line}:{column}: {message}", file.display())]
    Syntax {
        /// The file.
        file: PathBuf,
        /// 1-based line (0 when unknown).
        line: usize,
        /// 1-based column (0 when unknown).
        column: usize,
        /// The parser's message (it names the key).
        message: String,
    },
    /// A key with an impossible value.
    #[error("{}:{line}: key `{key}`: {message}", file.display())]
    Value {
        /// The file.
        file: PathBuf,
        /// 1-based line of the value.
        line: usize,
        /// The key (with its table, e.g. `control_points[2].v_m_s`).
        key: String,
        /// What is wrong and what was expected.
        message: String,
    },
    /// The helicopter file the procedure names is missing or bad.
    #[error("{}:{line}: helicopter = \"{named}\": {source}", file.display())]
    Helicopter {
        /// The procedure file.
        file: PathBuf,
        /// 1-based line of its `helicopter` key.
        line: usize,
        /// The path as written in the procedure.
        named: String,
        /// What is wrong with the helicopter file.
        source: Box<HelicopterFileError>,
    },
    /// The inline `[helicopter]` table is bad.
    #[error("{}:{line}: in the [helicopter] table: {message}", file.display())]
    InlineHelicopter {
        /// The procedure file.
        file: PathBuf,
        /// 1-based line of the table.
        line: usize,
        /// What is wrong (names the key).
        message: String,
    },
    /// A row of the carpet's microphones.csv is bad.
    #[error("{}:{line}: {message}", file.display())]
    Microphones {
        /// The microphones file.
        file: PathBuf,
        /// 1-based line.
        line: usize,
        /// What is wrong.
        message: String,
    },
}

/// A regular receiver grid at a constant height above flat ground.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GridCarpet {
    /// Westmost x, m.
    pub x_min_m: f64,
    /// Eastmost x, m.
    pub x_max_m: f64,
    /// Points along x (≥ 1).
    pub nx: usize,
    /// Southmost y, m.
    pub y_min_m: f64,
    /// Northmost y, m.
    pub y_max_m: f64,
    /// Points along y (≥ 1).
    pub ny: usize,
    /// Receiver height above the ground, m.
    pub height_m: f64,
    /// Ground surface (where the ground map, if any, has no value).
    pub ground: Ground,
    /// Flow resistivity per cell, kPa s m⁻² (`[carpet] ground_map`): each point takes the
    /// ground of the cell it stands in.
    #[serde(default)]
    pub ground_map: Option<Raster>,
}

impl GridCarpet {
    /// The ground at `(x, y)`: the ground map's cell there, else the carpet's ground.
    pub fn ground_at(&self, x_m: f64, y_m: f64) -> Ground {
        self.ground_map
            .as_ref()
            .and_then(|m| m.value_at(x_m, y_m))
            .map_or(self.ground, Ground::FlowResistivity)
    }

    /// x of column `i`, m.
    pub fn x_m(&self, i: usize) -> f64 {
        grid_coordinate(self.x_min_m, self.x_max_m, self.nx, i)
    }
    /// y of row `j`, m.
    pub fn y_m(&self, j: usize) -> f64 {
        grid_coordinate(self.y_min_m, self.y_max_m, self.ny, j)
    }
    /// The receivers, row-major (y outer, x inner), ids `G<j>_<i>`.
    pub fn receivers(&self) -> Vec<Microphone> {
        let mut out = Vec::with_capacity(self.nx * self.ny);
        for j in 0..self.ny {
            for i in 0..self.nx {
                let (x_m, y_m) = (self.x_m(i), self.y_m(j));
                out.push(Microphone {
                    id: format!("G{j}_{i}"),
                    x_m,
                    y_m,
                    ground_z_m: 0.0,
                    height_m: self.height_m,
                    ground: self.ground_at(x_m, y_m),
                });
            }
        }
        out
    }
}

fn grid_coordinate(min: f64, max: f64, n: usize, i: usize) -> f64 {
    if n <= 1 {
        min
    } else {
        min + (max - min) * i as f64 / (n - 1) as f64
    }
}

/// Where the footprint is computed.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub enum Carpet {
    /// A regular grid.
    Grid(GridCarpet),
    /// The microphones of a microphones.csv (FORMAT.md).
    Microphones {
        /// The file they came from.
        file: PathBuf,
        /// The microphones, in file order.
        microphones: Vec<Microphone>,
    },
}

impl Carpet {
    /// Every receiver of the carpet.
    pub fn receivers(&self) -> Vec<Microphone> {
        match self {
            Carpet::Grid(g) => g.receivers(),
            Carpet::Microphones { microphones, .. } => microphones.clone(),
        }
    }
    /// How many receivers [`Carpet::receivers`] gives, without building them.
    pub fn receiver_count(&self) -> usize {
        match self {
            Carpet::Grid(g) => g.nx * g.ny,
            Carpet::Microphones { microphones, .. } => microphones.len(),
        }
    }
}

fn yes() -> bool {
    true
}

/// The outputs wanted (`[outputs]`); the `fly` job always writes its emission CSV and plots,
/// the footprint job reads the rest.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Outputs {
    /// Footprint table (x, y, metrics, flags) as CSV (default true).
    #[serde(default = "yes")]
    pub footprint_csv: bool,
    /// ESRI ASCII grid per metric (default true).
    #[serde(default = "yes")]
    pub ascii_grid: bool,
    /// GeoJSON iso-contours (default true).
    #[serde(default = "yes")]
    pub geojson: bool,
    /// PNG maps (default true).
    #[serde(default = "yes")]
    pub maps_png: bool,
    /// JSON summary (default true).
    #[serde(default = "yes")]
    pub summary_json: bool,
    /// LA(t) time histories per receiver (default false).
    #[serde(default)]
    pub time_histories: bool,
    /// Band spectra per receiver (default false).
    #[serde(default)]
    pub spectra: bool,
    /// Any other flag, kept for later jobs.
    #[serde(flatten)]
    pub extra: BTreeMap<String, bool>,
}

impl Default for Outputs {
    fn default() -> Self {
        Outputs {
            footprint_csv: true,
            ascii_grid: true,
            geojson: true,
            maps_png: true,
            summary_json: true,
            time_histories: false,
            spectra: false,
            extra: BTreeMap::new(),
        }
    }
}

/// A procedure: helicopter, mass, atmosphere, wind, control points, emission step, carpet,
/// outputs.
#[derive(Debug, Clone, PartialEq)]
pub struct Procedure {
    /// Free-text name (the file stem when absent).
    pub name: String,
    /// The procedure file.
    pub file: PathBuf,
    /// The helicopter.
    pub helicopter: Helicopter,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Atmosphere at the ground.
    pub atmosphere: Atmosphere,
    /// Wind profile (calm when absent).
    pub wind: Wind,
    /// The control points.
    pub control_points: Vec<ControlPoint>,
    /// Emission step, s.
    pub emission_step_s: f64,
    /// The carpet.
    pub carpet: Carpet,
    /// The outputs wanted.
    pub outputs: Outputs,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawProcedure {
    name: Option<String>,
    helicopter: Spanned<toml::Value>,
    mass_kg: Spanned<f64>,
    emission_step_s: Option<Spanned<f64>>,
    atmosphere: Option<RawAtmosphere>,
    wind: Option<RawWind>,
    control_points: Spanned<Vec<RawControlPoint>>,
    carpet: RawCarpet,
    #[serde(default)]
    outputs: Option<Outputs>,
    /// The optimiser's table, read by `optimise::OptimiseSpec`; `fly` and `footprint`
    /// accept a file that has one.
    #[serde(rename = "optimise")]
    _optimise: Option<serde::de::IgnoredAny>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawAtmosphere {
    temperature_c: Spanned<f64>,
    relative_humidity_pct: Spanned<f64>,
    pressure_kpa: Spanned<f64>,
    temperature_lapse_k_per_m: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawWind {
    speed_m_s: Spanned<f64>,
    from_deg: Spanned<f64>,
    reference_height_m: Option<Spanned<f64>>,
    shear_exponent: Option<Spanned<f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawControlPoint {
    x_m: Spanned<f64>,
    y_m: Spanned<f64>,
    z_m: Spanned<f64>,
    v_m_s: Spanned<f64>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct RawCarpet {
    kind: Spanned<String>,
    x_min_m: Option<Spanned<f64>>,
    x_max_m: Option<Spanned<f64>>,
    nx: Option<Spanned<i64>>,
    y_min_m: Option<Spanned<f64>>,
    y_max_m: Option<Spanned<f64>>,
    ny: Option<Spanned<i64>>,
    height_m: Option<Spanned<f64>>,
    ground: Option<Spanned<toml::Value>>,
    ground_map: Option<Spanned<String>>,
    path: Option<Spanned<String>>,
}

/// Validation context: the text and the file, to turn spans into lines.
pub(crate) struct Checker<'a> {
    pub(crate) text: &'a str,
    pub(crate) file: &'a Path,
}

impl Checker<'_> {
    pub(crate) fn line(&self, span: Range<usize>) -> usize {
        span_start(self.text, Some(span)).0
    }

    pub(crate) fn error(&self, span: Range<usize>, key: &str, message: String) -> ProcedureError {
        ProcedureError::Value {
            file: self.file.to_path_buf(),
            line: self.line(span),
            key: key.into(),
            message,
        }
    }

    /// The value if finite and within `[lo, hi]`.
    pub(crate) fn number(
        &self,
        v: &Spanned<f64>,
        key: &str,
        lo: f64,
        hi: f64,
        what: &str,
    ) -> Result<f64, ProcedureError> {
        let x = *v.get_ref();
        if x.is_finite() && x >= lo && x <= hi {
            Ok(x)
        } else {
            Err(self.error(v.span(), key, format!("{x} is not {what}")))
        }
    }

    fn required<'v, T>(
        &self,
        v: &'v Option<Spanned<T>>,
        table_span: Range<usize>,
        key: &str,
    ) -> Result<&'v Spanned<T>, ProcedureError> {
        v.as_ref()
            .ok_or_else(|| self.error(table_span, key, "missing: this carpet kind needs it".into()))
    }
}

impl Procedure {
    /// Reads and validates a procedure file.
    pub fn from_file(path: &Path) -> Result<Procedure, ProcedureError> {
        let text = crate::io::read_text_capped(path, crate::io::MAX_TEXT_FILE_BYTES).map_err(
            |source| ProcedureError::Io {
                file: path.to_path_buf(),
                source,
            },
        )?;
        Procedure::from_toml_str(&text, path)
    }

    /// Parses and validates the text of a procedure; `file` names it in errors and anchors
    /// relative paths.
    pub fn from_toml_str(text: &str, file: &Path) -> Result<Procedure, ProcedureError> {
        let raw: RawProcedure = parse_toml(text, file)?;
        let check = Checker { text, file };
        let base = file.parent().unwrap_or(Path::new("."));

        let helicopter = match raw.helicopter.get_ref() {
            toml::Value::String(rel) => {
                Helicopter::from_toml_file(&base.join(rel)).map_err(|source| {
                    ProcedureError::Helicopter {
                        file: file.to_path_buf(),
                        line: check.line(raw.helicopter.span()),
                        named: rel.clone(),
                        source: Box::new(source),
                    }
                })?
            }
            toml::Value::Table(table) => {
                let inline =
                    toml::to_string(table).map_err(|e| ProcedureError::InlineHelicopter {
                        file: file.to_path_buf(),
                        line: check.line(raw.helicopter.span()),
                        message: e.to_string(),
                    })?;
                Helicopter::from_toml_str(&inline, Path::new("[helicopter]")).map_err(|e| {
                    ProcedureError::InlineHelicopter {
                        file: file.to_path_buf(),
                        line: check.line(raw.helicopter.span()),
                        message: match e {
                            HelicopterFileError::Value {
                                key,
                                value,
                                expected,
                                ..
                            } => {
                                format!("key `{key}` = {value}: expected {expected}")
                            }
                            HelicopterFileError::Syntax { message, .. } => message,
                            other => other.to_string(),
                        },
                    }
                })?
            }
            other => {
                return Err(check.error(
                    raw.helicopter.span(),
                    "helicopter",
                    format!(
                        "expected a file path or a table, found a {}",
                        other.type_str()
                    ),
                ));
            }
        };

        let mass_kg = check.number(&raw.mass_kg, "mass_kg", 1e-3, 1e6, "a mass in (0, 1e6] kg")?;
        let emission_step_s = match &raw.emission_step_s {
            Some(v) => check.number(v, "emission_step_s", 1e-3, 60.0, "a step in [0.001, 60] s")?,
            None => DEFAULT_EMISSION_STEP_S,
        };

        let atmosphere = match &raw.atmosphere {
            None => Atmosphere::default(),
            Some(a) => Atmosphere {
                temperature_c: check.number(
                    &a.temperature_c,
                    "atmosphere.temperature_c",
                    -90.0,
                    60.0,
                    "a temperature in [-90, 60] °C",
                )?,
                relative_humidity_pct: check.number(
                    &a.relative_humidity_pct,
                    "atmosphere.relative_humidity_pct",
                    0.0,
                    100.0,
                    "a humidity in [0, 100] %",
                )?,
                pressure_kpa: check.number(
                    &a.pressure_kpa,
                    "atmosphere.pressure_kpa",
                    30.0,
                    120.0,
                    "a pressure in [30, 120] kPa",
                )?,
                temperature_lapse_k_per_m: match &a.temperature_lapse_k_per_m {
                    Some(v) => check.number(
                        v,
                        "atmosphere.temperature_lapse_k_per_m",
                        -0.1,
                        0.1,
                        "a gradient in [-0.1, 0.1] K/m",
                    )?,
                    None => 0.0,
                },
            },
        };

        let wind = match &raw.wind {
            None => Wind::default(),
            Some(w) => Wind {
                speed_m_s: check.number(
                    &w.speed_m_s,
                    "wind.speed_m_s",
                    0.0,
                    100.0,
                    "a speed in [0, 100] m/s",
                )?,
                from_deg: check.number(
                    &w.from_deg,
                    "wind.from_deg",
                    -360.0,
                    360.0,
                    "a direction in [-360, 360] degrees",
                )?,
                reference_height_m: match &w.reference_height_m {
                    Some(v) => check.number(
                        v,
                        "wind.reference_height_m",
                        1e-3,
                        1e4,
                        "a height in (0, 1e4] m",
                    )?,
                    None => 10.0,
                },
                shear_exponent: match &w.shear_exponent {
                    Some(v) => {
                        check.number(v, "wind.shear_exponent", 0.0, 1.0, "an exponent in [0, 1]")?
                    }
                    None => 0.0,
                },
            },
        };

        let points = raw.control_points.get_ref();
        if points.len() < 2 {
            return Err(check.error(
                raw.control_points.span(),
                "control_points",
                format!(
                    "{} control point(s); a procedure needs at least 2",
                    points.len()
                ),
            ));
        }
        let mut control_points = Vec::with_capacity(points.len());
        for (i, p) in points.iter().enumerate() {
            let key = |k: &str| format!("control_points[{i}].{k}");
            let cp = ControlPoint {
                x_m: check.number(&p.x_m, &key("x_m"), -1e7, 1e7, "a coordinate within ±1e7 m")?,
                y_m: check.number(&p.y_m, &key("y_m"), -1e7, 1e7, "a coordinate within ±1e7 m")?,
                z_m: check.number(&p.z_m, &key("z_m"), 0.0, 1e4, "a height in [0, 1e4] m")?,
                v_m_s: check.number(
                    &p.v_m_s,
                    &key("v_m_s"),
                    0.1,
                    150.0,
                    // The hint that fits the side the value is on.
                    if *p.v_m_s.get_ref() > 150.0 {
                        "a ground speed in [0.1, 150] m/s (faster than any helicopter flies)"
                    } else {
                        "a ground speed in [0.1, 150] m/s (approximate a hover with a small speed)"
                    },
                )?,
            };
            if let Some(prev) = control_points.last() {
                let prev: &ControlPoint = prev;
                let d = (cp.x_m - prev.x_m)
                    .hypot(cp.y_m - prev.y_m)
                    .hypot(cp.z_m - prev.z_m);
                if d < 1e-3 {
                    return Err(check.error(
                        p.x_m.span(),
                        &format!("control_points[{i}]"),
                        format!(
                            "at the same position as control point {}; move or remove it",
                            i - 1
                        ),
                    ));
                }
            }
            control_points.push(cp);
        }

        let carpet = parse_carpet(&raw.carpet, &check, base)?;
        let name = raw.name.clone().unwrap_or_else(|| {
            file.file_stem()
                .map_or_else(|| "procedure".into(), |s| s.to_string_lossy().into_owned())
        });
        Ok(Procedure {
            name,
            file: file.to_path_buf(),
            helicopter,
            mass_kg,
            atmosphere,
            wind,
            control_points,
            emission_step_s,
            carpet,
            outputs: raw.outputs.unwrap_or_default(),
        })
    }

    /// The trim context of this procedure (with its wind).
    pub fn trim_context(&self) -> TrimContext {
        TrimContext::new(
            self.helicopter.clone(),
            self.mass_kg,
            self.atmosphere,
            Some(self.wind),
        )
    }

    /// The procedure's trajectory.
    pub fn trajectory(&self) -> Result<Trajectory, TrajectoryError> {
        Trajectory::from_control_points(&self.control_points, &self.trim_context())
    }

    /// Times of the flyability and comfort checks along `trajectory`: every
    /// [`CHECK_STEP_S`], or the emission step if that is smaller, so that a short excursion
    /// into the vortex-ring region between emission instants is not missed.
    pub fn check_times(&self, trajectory: &Trajectory) -> Vec<f64> {
        trajectory.emission_times(CHECK_STEP_S.min(self.emission_step_s))
    }

    /// The flyability and comfort checks of the procedure flown along `trajectory` (its
    /// own), trimmed with its wind at [`Procedure::check_times`].
    pub fn flyability(&self, trajectory: &Trajectory) -> FlyabilityReport {
        let (states, trims) = self.checked_instants(trajectory);
        check_flyability(&self.helicopter, &states, &trims)
    }

    /// The states along `trajectory` (its own) at [`Procedure::check_times`] and their
    /// trims with the procedure's wind: what [`Procedure::flyability`] checks.
    pub fn checked_instants(&self, trajectory: &Trajectory) -> (Vec<FlightState>, Vec<Trim>) {
        self.check_times(trajectory)
            .iter()
            .map(|&t| {
                let state = trajectory.state_at(t);
                let trimmed = trim(
                    &self.helicopter,
                    self.mass_kg,
                    &self.atmosphere,
                    Some(&self.wind),
                    &state,
                );
                (state, trimmed)
            })
            .unzip()
    }
}

/// `text` (of `file`) parsed as TOML into `T`; a syntax error, an unknown or a missing key
/// names its line and column.
pub(crate) fn parse_toml<T: serde::de::DeserializeOwned>(
    text: &str,
    file: &Path,
) -> Result<T, ProcedureError> {
    toml::from_str(text).map_err(|e| {
        let (line, column) = span_start(text, e.span());
        ProcedureError::Syntax {
            file: file.to_path_buf(),
            line,
            column,
            message: e.message().trim().to_string(),
        }
    })
}

fn parse_ground(
    v: &Spanned<toml::Value>,
    check: &Checker<'_>,
    key: &str,
) -> Result<Ground, ProcedureError> {
    match v.get_ref() {
        toml::Value::String(s) => Ground::from_label(s).ok_or_else(|| {
            check.error(
                v.span(),
                key,
                format!("`{s}` is not grass, concrete or a flow resistivity"),
            )
        }),
        toml::Value::Float(x) if x.is_finite() && *x > 0.0 => Ok(Ground::FlowResistivity(*x)),
        toml::Value::Integer(x) if *x > 0 => Ok(Ground::FlowResistivity(*x as f64)),
        other => Err(check.error(
            v.span(),
            key,
            format!("{other} is not grass, concrete or a flow resistivity > 0 kPa s m^-2"),
        )),
    }
}

fn parse_carpet(c: &RawCarpet, check: &Checker<'_>, base: &Path) -> Result<Carpet, ProcedureError> {
    let span = c.kind.span();
    match c.kind.get_ref().as_str() {
        "grid" => {
            let num = |v: &Option<Spanned<f64>>, key: &str| -> Result<f64, ProcedureError> {
                let v = check.required(v, span.clone(), key)?;
                check.number(v, key, -1e7, 1e7, "a coordinate within ±1e7 m")
            };
            let count = |v: &Option<Spanned<i64>>, key: &str| -> Result<usize, ProcedureError> {
                let v = check.required(v, span.clone(), key)?;
                let n = *v.get_ref();
                if (1..=100_000).contains(&n) {
                    Ok(n as usize)
                } else {
                    Err(check.error(
                        v.span(),
                        key,
                        format!("{n} is not a point count in [1, 100000]"),
                    ))
                }
            };
            let grid = GridCarpet {
                x_min_m: num(&c.x_min_m, "carpet.x_min_m")?,
                x_max_m: num(&c.x_max_m, "carpet.x_max_m")?,
                nx: count(&c.nx, "carpet.nx")?,
                y_min_m: num(&c.y_min_m, "carpet.y_min_m")?,
                y_max_m: num(&c.y_max_m, "carpet.y_max_m")?,
                ny: count(&c.ny, "carpet.ny")?,
                height_m: {
                    let v = check.required(&c.height_m, span.clone(), "carpet.height_m")?;
                    check.number(v, "carpet.height_m", 0.0, 1e3, "a height in [0, 1000] m")?
                },
                ground: match &c.ground {
                    Some(g) => parse_ground(g, check, "carpet.ground")?,
                    None => Ground::Grass,
                },
                ground_map: c
                    .ground_map
                    .as_ref()
                    .map(|m| read_ground_map(&base.join(m.get_ref())))
                    .transpose()?,
            };
            if grid.x_max_m < grid.x_min_m || (grid.x_max_m == grid.x_min_m && grid.nx > 1) {
                return Err(check.error(
                    c.x_max_m.as_ref().map_or(span.clone(), |v| v.span()),
                    "carpet.x_max_m",
                    format!("must exceed x_min_m = {}", grid.x_min_m),
                ));
            }
            if grid.y_max_m < grid.y_min_m || (grid.y_max_m == grid.y_min_m && grid.ny > 1) {
                return Err(check.error(
                    c.y_max_m.as_ref().map_or(span.clone(), |v| v.span()),
                    "carpet.y_max_m",
                    format!("must exceed y_min_m = {}", grid.y_min_m),
                ));
            }
            if grid.nx * grid.ny > MAX_CARPET_POINTS {
                return Err(check.error(
                    span,
                    "carpet",
                    format!(
                        "{} points exceed the limit of {MAX_CARPET_POINTS}",
                        grid.nx * grid.ny
                    ),
                ));
            }
            Ok(Carpet::Grid(grid))
        }
        "microphones" => {
            if let Some(m) = &c.ground_map {
                return Err(check.error(
                    m.span(),
                    "carpet.ground_map",
                    "a microphones.csv gives each microphone its ground; a ground map is for grid carpets".into(),
                ));
            }
            let path = check.required(&c.path, span, "carpet.path")?;
            let file = base.join(path.get_ref());
            let microphones = read_microphones(&file)?;
            Ok(Carpet::Microphones { file, microphones })
        }
        other => Err(check.error(
            span,
            "carpet.kind",
            format!("`{other}` is not \"grid\" or \"microphones\""),
        )),
    }
}

/// Largest flow resistivity of a ground map, kPa s m⁻² (CNOSSOS-EU's hardest class H, very
/// hard and dense ground or water, is 200 000).
pub const MAX_FLOW_RESISTIVITY_KPA_S_M2: f64 = 1e6;

/// Reads a ground map: an ESRI ASCII grid of flow resistivity, kPa s m⁻² (CNOSSOS-EU classes
/// A-H: 12.5, 31.5, 80, 200, 500, 2000, 20 000, 200 000); NODATA cells take the carpet's
/// ground.
pub fn read_ground_map(file: &Path) -> Result<Raster, ProcedureError> {
    Raster::from_file(file, &|v| {
        if v > 0.0 && v <= MAX_FLOW_RESISTIVITY_KPA_S_M2 {
            Ok(())
        } else {
            Err(format!(
                "a flow resistivity in (0, {MAX_FLOW_RESISTIVITY_KPA_S_M2}] kPa s m^-2"
            ))
        }
    })
    .map_err(|e| match e {
        RasterError::Io { file, source } => ProcedureError::Io { file, source },
        RasterError::Value {
            file,
            line,
            column,
            message,
        } => ProcedureError::Syntax {
            file,
            line,
            column,
            message,
        },
    })
}

/// Reads a FORMAT.md `microphones.csv` with the campaign reader's parser
/// ([`crate::campaign::reader::parse_microphones`]), so a carpet file is checked exactly as a
/// campaign's.
pub fn read_microphones(file: &Path) -> Result<Vec<Microphone>, ProcedureError> {
    let bytes = crate::io::read_capped(file, crate::io::MAX_TEXT_FILE_BYTES).map_err(|source| {
        ProcedureError::Io {
            file: file.to_path_buf(),
            source,
        }
    })?;
    crate::campaign::reader::parse_microphones(&bytes, file).map_err(|e| {
        ProcedureError::Microphones {
            file: file.to_path_buf(),
            line: e.location().line.unwrap_or(0),
            message: e.to_string(),
        }
    })
}
