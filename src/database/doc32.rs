//! ECAC Doc 32 / NORAH2 hemispheres: the database kind that holds them and the open file
//! layout they are read from and written to (docs/doc32.md).
//!
//! A Doc 32 hemisphere is the one-third-octave emission of one flight condition (airspeed
//! `V`, path angle `γ`) at a reference distance (60 m) on a regular grid of azimuth and
//! polar angle (NORAH2 modelling guidance §A.3.2; ECAC Doc 32, 1st ed.); see
//! [`crate::interpolation::HemisphereGrid`] for the angles and the gap fill. One file per
//! condition, plain text, comma-separated:
//!
//! ```text
//! doc32-hemisphere,1
//! airspeed_m_s,35
//! path_angle_deg,-6
//! reference_distance_m,60
//! azimuth_deg,polar_deg,50,63,80,...,10000
//! -90,0,71.20,72.05,,...
//! ```
//!
//! Header keys after the first line (any order, each once): `airspeed_m_s` and
//! `path_angle_deg` (required), `reference_distance_m` (default 60), `mass_kg` and
//! `rotor_speed_rpm` (optional), and the reference atmosphere the levels hold their
//! absorption out to the reference distance in, `temperature_c`, `relative_humidity_pct`,
//! `pressure_kpa` (default the ICAO reference 25 °C, 70 %, 101.325 kPa). Then the column
//! line (nominal band centre frequencies in Hz) and one row per `(φ, θ)` bin, the full
//! product of the azimuths and polar angles each once; an empty level is a missing bin.
//! Lines starting with `#` and blank lines are skipped.

use crate::acoustics::bands::BandGrid;
use crate::domain::atmosphere::Atmosphere;
use crate::interpolation::{
    DEFAULT_SCALING_FACTOR, FlightConditionError, FlightConditionIndex, HemisphereGrid,
    HemisphereGridError,
};
use serde::{Deserialize, Serialize};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// The first line of a hemisphere file.
pub const DOC32_MAGIC: &str = "doc32-hemisphere";
/// The layout version this hemiprint reads and writes.
pub const DOC32_LAYOUT_VERSION: u32 = 1;
/// The reference distance of the standard Doc 32 / NORAH database, m (guidance Eq. 24).
pub const DOC32_REFERENCE_DISTANCE_M: f64 = 60.0;

/// NORAH2's measured EC135 approach hemisphere at azimuth 0°, polar 90° (straight below),
/// at 60 m in the ICAO reference atmosphere: `(octave centre Hz, level dB)`, 63 Hz-8 kHz
/// (EASA.2020.FC.06, as quoted in phonometry's tests), 77.8 dB(A). The virtual flight
/// test's source is calibrated on it and the shipped database is checked against it
/// (THEORY.md section 7, "Calibration against a measured reference").
pub const NORAH2_EC135_APPROACH_BELOW: [(f64, f64); 8] = [
    (63.0, 68.7),
    (125.0, 79.4),
    (250.0, 76.7),
    (500.0, 75.2),
    (1000.0, 72.9),
    (2000.0, 68.9),
    (4000.0, 65.5),
    (8000.0, 62.9),
];

/// The A-weighted level of [`NORAH2_EC135_APPROACH_BELOW`], dB(A): its octaves weighted by
/// the IEC 61672-1 A-weighting at their nominal centres and summed in energy (77.8 dB(A)).
pub fn norah2_ec135_approach_below_dba() -> f64 {
    let weighted: Vec<f64> = NORAH2_EC135_APPROACH_BELOW
        .iter()
        .map(|(f, l)| l + crate::acoustics::weighting::a_weighting_db(*f))
        .collect();
    crate::acoustics::levels::energy_sum_db(&weighted)
}

/// The ICAO reference atmosphere of Doc 32 hemispheres (25 °C, 70 %, 101.325 kPa; ICAO
/// Annex 16 Vol. I reference conditions), uniform.
pub fn icao_reference_atmosphere() -> Atmosphere {
    Atmosphere {
        temperature_c: 25.0,
        relative_humidity_pct: 70.0,
        pressure_kpa: 101.325,
        temperature_lapse_k_per_m: 0.0,
    }
}

/// One Doc 32 hemisphere: the emission of one flight condition on a `(φ, θ)` grid.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Doc32Hemisphere {
    /// Name (the file stem it was read from, or the condition it was written for).
    pub name: String,
    /// Airspeed `V`, m/s.
    pub airspeed_m_s: f64,
    /// Path angle `γ`, degrees (negative in descent).
    pub path_angle_deg: f64,
    /// Reference mass, kg, if stated.
    pub mass_kg: Option<f64>,
    /// Main-rotor speed, rpm, if stated.
    pub rotor_speed_rpm: Option<f64>,
    /// Reference distance of the levels, m.
    pub reference_distance_m: f64,
    /// The atmosphere whose absorption out to the reference distance the levels include.
    pub reference_atmosphere: Atmosphere,
    /// Azimuth axis `φ`, degrees (−90 port … +90 starboard).
    pub azimuth_deg: Vec<f64>,
    /// Polar axis `θ`, degrees (0 forward … 180 rearward).
    pub polar_deg: Vec<f64>,
    /// Levels at the reference distance, `(a * polars + p) * bands + b`, dB; NaN = missing.
    pub levels_db: Vec<f32>,
}

impl Doc32Hemisphere {
    /// The file name of condition `(V, γ)`: `V40.0_G-6.0`.
    pub fn condition_name(airspeed_m_s: f64, path_angle_deg: f64) -> String {
        format!("V{airspeed_m_s:.1}_G{path_angle_deg:.1}")
    }

    /// How many bins hold data in at least one of the `bands` bands.
    pub fn measured_bins(&self, bands: usize) -> usize {
        self.levels_db
            .chunks(bands.max(1))
            .filter(|bin| bin.iter().any(|l| l.is_finite()))
            .count()
    }

    /// Checks its grid without filling the gaps ([`HemisphereGrid::check`]).
    pub fn check_grid(&self, bands: usize) -> Result<(), HemisphereGridError> {
        HemisphereGrid::check(&self.azimuth_deg, &self.polar_deg, &self.levels_db, bands)
    }

    /// Its grid, gap-filled (Eq. 14/15).
    pub fn grid(&self, bands: usize) -> Result<HemisphereGrid, HemisphereGridError> {
        HemisphereGrid::new(
            self.azimuth_deg.clone(),
            self.polar_deg.clone(),
            self.levels_db.clone(),
            bands,
        )
    }
}

/// A set of Doc 32 hemispheres, one per flight condition, and how they are interpolated.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Doc32Set {
    /// The hemispheres.
    pub hemispheres: Vec<Doc32Hemisphere>,
    /// Flight-condition scaling factor `F_fc` (guidance Eq. 6; 2 by default).
    pub scaling_factor: f64,
}

impl Doc32Set {
    /// The flight-condition index of the set (guidance Eq. 3-10).
    pub fn condition_index(&self) -> Result<FlightConditionIndex, FlightConditionError> {
        let conditions: Vec<[f64; 2]> = self
            .hemispheres
            .iter()
            .map(|h| [h.airspeed_m_s, h.path_angle_deg])
            .collect();
        FlightConditionIndex::new(&conditions, self.scaling_factor)
    }
}

/// What kind of emission a database holds.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub enum DatabaseKind {
    /// Hemispheres at 1 m from measured flyovers, keyed by `(α_TPP, C_T, μ)` (the seed
    /// method; [`crate::database::Database::hemispheres`]).
    #[default]
    Seed,
    /// ECAC Doc 32 / NORAH2 hemispheres keyed by `(V, γ)`.
    Doc32(Doc32Set),
}

/// The effect list a Doc 32 database predicts with unless told otherwise: the Doc 32
/// propagation, spherical spreading, atmospheric absorption and the ground effect (guidance
/// §A.4, Eq. 23-35), without Doppler (the hemispheres carry none).
pub const DOC32_DEFAULT_EFFECTS: &str =
    "spherical-spreading,atmospheric-absorption,ground-reflection";

impl super::Database {
    /// A database of the Doc 32 kind: the hemisphere set `set` on band grid `bands`, for
    /// `helicopter` (which trims a procedure's flight states for the emission parameters
    /// shown beside the footprint), predicting with `effects`; `name` is its provenance.
    pub fn from_doc32(
        name: &str,
        set: Doc32Set,
        bands: BandGrid,
        helicopter: crate::domain::helicopter::Helicopter,
        effects: &crate::effects::EffectList,
    ) -> Result<super::Database, super::InvariantError> {
        let db = super::Database {
            meta: super::DatabaseMeta {
                campaign_name: name.to_string(),
                program_version: env!("CARGO_PKG_VERSION").into(),
                emission_step_s: f64::NAN,
                frame_s: f64::NAN,
                background_db: f64::NAN,
                excluded_flights: Vec::new(),
            },
            bands,
            helicopter,
            effects: effects.infos(),
            normalisation: crate::interpolation::KeyNormalisation {
                min: [0.0; 3],
                max: [1.0; 3],
            },
            key_metric: super::KeyMetricRecord::default(),
            microphones: Vec::new(),
            flights: Vec::new(),
            hemispheres: Vec::new(),
            kind: DatabaseKind::Doc32(set),
            condition_blend: super::ConditionBlendRecord {
                domain: crate::interpolation::BlendDomain::Energy,
                selection: Vec::new(),
            },
        };
        db.check()?;
        Ok(db)
    }
}

/// Why a Doc 32 hemisphere folder or file cannot be read or written.
#[derive(Debug, thiserror::Error)]
pub enum Doc32Error {
    /// A file or folder could not be read or written.
    #[error("{path}: {source}")]
    Io {
        /// The file or folder.
        path: PathBuf,
        /// The OS error.
        source: std::io::Error,
    },
    /// A line of a hemisphere file is not what the layout says.
    #[error("{path}:{line}:{column}: {what} (found {value:?})")]
    Format {
        /// The file.
        path: PathBuf,
        /// Line, from 1.
        line: usize,
        /// Column (field), from 1.
        column: usize,
        /// The field as found.
        value: String,
        /// What was expected.
        what: String,
    },
    /// The folder holds no hemisphere file.
    #[error("{folder}: no hemisphere file (*.csv) in the folder")]
    Empty {
        /// The folder.
        folder: PathBuf,
    },
    /// A file's bands differ from the first file's.
    #[error(
        "{path}: bands {found:?} Hz differ from {first}'s {expected:?} Hz: one band grid per set"
    )]
    Bands {
        /// The file.
        path: PathBuf,
        /// Its bands (nominal Hz).
        found: Vec<f64>,
        /// The first file.
        first: PathBuf,
        /// The first file's bands.
        expected: Vec<f64>,
    },
    /// A hemisphere's grid is not usable.
    #[error("{path}: {source}")]
    Grid {
        /// The file.
        path: PathBuf,
        /// Why.
        source: HemisphereGridError,
    },
    /// The set's flight conditions cannot be indexed (two files of one condition).
    #[error("{folder}: {source} ({names})")]
    Conditions {
        /// The folder.
        folder: PathBuf,
        /// Why.
        source: FlightConditionError,
        /// The files concerned.
        names: String,
    },
}

/// Reads every `*.csv` hemisphere file of `folder` (in file-name order) into a set with
/// scaling factor `scaling_factor`, and the band grid they share.
pub fn read_doc32_folder(
    folder: &Path,
    scaling_factor: f64,
) -> Result<(Doc32Set, BandGrid), Doc32Error> {
    let io = |path: &Path| {
        let path = path.to_path_buf();
        move |source| Doc32Error::Io { path, source }
    };
    let mut files: Vec<PathBuf> = std::fs::read_dir(folder)
        .map_err(io(folder))?
        .map(|e| e.map(|e| e.path()))
        .collect::<Result<Vec<_>, _>>()
        .map_err(io(folder))?
        .into_iter()
        .filter(|p| p.is_file() && p.extension().is_some_and(|x| x == "csv"))
        .collect();
    files.sort();
    let Some(first) = files.first().cloned() else {
        return Err(Doc32Error::Empty {
            folder: folder.to_path_buf(),
        });
    };
    let mut hemispheres = Vec::with_capacity(files.len());
    let mut grid: Option<BandGrid> = None;
    for path in &files {
        let text = std::fs::read_to_string(path).map_err(io(path))?;
        let (h, bands) = parse_hemisphere(&text, path)?;
        match &grid {
            None => grid = Some(bands),
            Some(g) if *g != bands => {
                return Err(Doc32Error::Bands {
                    path: path.clone(),
                    found: bands.nominal_hz(),
                    first: first.clone(),
                    expected: g.nominal_hz(),
                });
            }
            Some(_) => {}
        }
        hemispheres.push(h);
    }
    let bands = grid.expect("at least one file");
    let set = Doc32Set {
        hemispheres,
        scaling_factor,
    };
    set.condition_index()
        .map_err(|source| conditions_error(folder, &set, &files, source))?;
    Ok((set, bands))
}

fn conditions_error(
    folder: &Path,
    set: &Doc32Set,
    files: &[PathBuf],
    source: FlightConditionError,
) -> Doc32Error {
    let names = match &source {
        FlightConditionError::Duplicate { first, second, .. } => format!(
            "{} and {}",
            files[*first].display(),
            files[*second].display()
        ),
        FlightConditionError::NonFinite { index, .. } => files[*index].display().to_string(),
        _ => format!("{} files", set.hemispheres.len()),
    };
    Doc32Error::Conditions {
        folder: folder.to_path_buf(),
        source,
        names,
    }
}

/// Parses one hemisphere file's text; `path` names it in errors (and gives the name).
pub fn parse_hemisphere(
    text: &str,
    path: &Path,
) -> Result<(Doc32Hemisphere, BandGrid), Doc32Error> {
    let fail = |line: usize, column: usize, value: &str, what: &str| Doc32Error::Format {
        path: path.to_path_buf(),
        line,
        column,
        value: value.to_string(),
        what: what.to_string(),
    };
    let number = |line: usize, column: usize, field: &str| -> Result<f64, Doc32Error> {
        field
            .trim()
            .parse::<f64>()
            .ok()
            .filter(|x| x.is_finite())
            .ok_or_else(|| fail(line, column, field, "expected a finite number"))
    };
    let mut lines = text
        .lines()
        .enumerate()
        .map(|(i, l)| (i + 1, l.trim_end_matches('\r')))
        .filter(|(_, l)| !l.trim().is_empty() && !l.trim_start().starts_with('#'));
    let (n0, magic) = lines
        .next()
        .ok_or_else(|| fail(1, 1, "", "an empty file: expected `doc32-hemisphere,1`"))?;
    let fields: Vec<&str> = magic.split(',').map(str::trim).collect();
    if fields.first() != Some(&DOC32_MAGIC) {
        return Err(fail(
            n0,
            1,
            fields[0],
            "expected `doc32-hemisphere,1` on the first line",
        ));
    }
    if fields.get(1).map(|v| v.parse::<u32>()) != Some(Ok(DOC32_LAYOUT_VERSION)) {
        return Err(fail(
            n0,
            2,
            fields.get(1).copied().unwrap_or(""),
            "layout version 1 (the one this hemiprint reads)",
        ));
    }
    let reference = icao_reference_atmosphere();
    let mut header: Vec<(&str, f64)> = Vec::new();
    let columns = loop {
        let (n, line) = lines
            .next()
            .ok_or_else(|| fail(n0, 1, "", "no `azimuth_deg,polar_deg,...` column line"))?;
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields[0] == "azimuth_deg" {
            break (n, fields);
        }
        const KEYS: [&str; 8] = [
            "airspeed_m_s",
            "path_angle_deg",
            "reference_distance_m",
            "mass_kg",
            "rotor_speed_rpm",
            "temperature_c",
            "relative_humidity_pct",
            "pressure_kpa",
        ];
        let Some(&key) = KEYS.iter().find(|k| **k == fields[0]) else {
            return Err(fail(
                n,
                1,
                fields[0],
                &format!("a header key ({}) or the column line", KEYS.join(", ")),
            ));
        };
        if header.iter().any(|(k, _)| *k == key) {
            return Err(fail(n, 1, key, "each header key once"));
        }
        if fields.len() != 2 {
            return Err(fail(n, 3, line, "`key,value`: two fields"));
        }
        let value = number(n, 2, fields[1])?;
        let positive = !matches!(key, "path_angle_deg" | "temperature_c");
        if positive && value <= 0.0 || key == "airspeed_m_s" && value < 0.0 {
            return Err(fail(n, 2, fields[1], "a positive number"));
        }
        header.push((key, value));
    };
    let get = |key: &str| header.iter().find(|(k, _)| *k == key).map(|&(_, v)| v);
    let required = |key: &str| {
        get(key).ok_or_else(|| {
            fail(
                columns.0,
                1,
                "",
                &format!("header key `{key}` before the column line"),
            )
        })
    };
    let airspeed_m_s = required("airspeed_m_s")?;
    let path_angle_deg = required("path_angle_deg")?;
    let (n_cols, cols) = columns;
    if cols.get(1) != Some(&"polar_deg") {
        return Err(fail(
            n_cols,
            2,
            cols.get(1).copied().unwrap_or(""),
            "`polar_deg`",
        ));
    }
    let mut nominal = Vec::with_capacity(cols.len().saturating_sub(2));
    for (c, field) in cols.iter().enumerate().skip(2) {
        nominal.push(number(n_cols, c + 1, field)?);
    }
    let bands = BandGrid::from_nominal_hz(&nominal).map_err(|e| {
        fail(
            n_cols,
            3,
            &cols[2..].join(","),
            &format!(
                "nominal one-third-octave band centre frequencies, increasing and contiguous: {e}"
            ),
        )
    })?;
    let nb = bands.len();
    let mut rows: Vec<(usize, f64, f64, Vec<f32>)> = Vec::new();
    for (n, line) in lines {
        let fields: Vec<&str> = line.split(',').collect();
        if fields.len() != nb + 2 {
            return Err(fail(
                n,
                fields.len().min(nb + 2).max(1),
                line,
                &format!("{} fields (azimuth, polar angle, {nb} levels)", nb + 2),
            ));
        }
        let azimuth = number(n, 1, fields[0])?;
        let polar = number(n, 2, fields[1])?;
        let mut levels = Vec::with_capacity(nb);
        for (c, field) in fields.iter().enumerate().skip(2) {
            levels.push(if field.trim().is_empty() {
                f32::NAN
            } else {
                number(n, c + 1, field)? as f32
            });
        }
        rows.push((n, azimuth, polar, levels));
    }
    let axis = |k: usize| {
        let mut v: Vec<f64> = rows
            .iter()
            .map(|r| if k == 0 { r.1 } else { r.2 })
            .collect();
        v.sort_by(f64::total_cmp);
        v.dedup();
        v
    };
    let (azimuth_deg, polar_deg) = (axis(0), axis(1));
    let np = polar_deg.len();
    let mut levels_db = vec![f32::NAN; azimuth_deg.len() * np * nb];
    let mut seen = vec![false; azimuth_deg.len() * np];
    for (n, a, p, levels) in &rows {
        let ia = azimuth_deg.partition_point(|x| x < a);
        let ip = polar_deg.partition_point(|x| x < p);
        let bin = ia * np + ip;
        if seen[bin] {
            return Err(fail(
                *n,
                1,
                &format!("{a},{p}"),
                "each (azimuth, polar) bin once",
            ));
        }
        seen[bin] = true;
        levels_db[bin * nb..(bin + 1) * nb].copy_from_slice(levels);
    }
    if let Some(missing) = seen.iter().position(|s| !s) {
        let last = rows.last().map_or(n_cols, |r| r.0);
        return Err(fail(
            last,
            1,
            &format!("{},{}", azimuth_deg[missing / np], polar_deg[missing % np]),
            "a row for every (azimuth, polar) bin of the grid (a missing bin is a row of empty levels)",
        ));
    }
    let name = path
        .file_stem()
        .map_or_else(String::new, |s| s.to_string_lossy().into_owned());
    let h = Doc32Hemisphere {
        name,
        airspeed_m_s,
        path_angle_deg,
        mass_kg: get("mass_kg"),
        rotor_speed_rpm: get("rotor_speed_rpm"),
        reference_distance_m: get("reference_distance_m").unwrap_or(DOC32_REFERENCE_DISTANCE_M),
        reference_atmosphere: Atmosphere {
            temperature_c: get("temperature_c").unwrap_or(reference.temperature_c),
            relative_humidity_pct: get("relative_humidity_pct")
                .unwrap_or(reference.relative_humidity_pct),
            pressure_kpa: get("pressure_kpa").unwrap_or(reference.pressure_kpa),
            temperature_lapse_k_per_m: 0.0,
        },
        azimuth_deg,
        polar_deg,
        levels_db,
    };
    h.check_grid(nb).map_err(|source| Doc32Error::Grid {
        path: path.to_path_buf(),
        source,
    })?;
    Ok((h, bands))
}

/// The text of one hemisphere file (levels to 0.01 dB; a missing bin's level empty).
pub fn hemisphere_text(h: &Doc32Hemisphere, bands: &BandGrid) -> String {
    let mut s = String::new();
    let _ = writeln!(s, "{DOC32_MAGIC},{DOC32_LAYOUT_VERSION}");
    let _ = writeln!(s, "airspeed_m_s,{}", h.airspeed_m_s);
    let _ = writeln!(s, "path_angle_deg,{}", h.path_angle_deg);
    let _ = writeln!(s, "reference_distance_m,{}", h.reference_distance_m);
    if let Some(m) = h.mass_kg {
        let _ = writeln!(s, "mass_kg,{m}");
    }
    if let Some(r) = h.rotor_speed_rpm {
        let _ = writeln!(s, "rotor_speed_rpm,{r}");
    }
    let a = &h.reference_atmosphere;
    let _ = writeln!(s, "temperature_c,{}", a.temperature_c);
    let _ = writeln!(s, "relative_humidity_pct,{}", a.relative_humidity_pct);
    let _ = writeln!(s, "pressure_kpa,{}", a.pressure_kpa);
    s.push_str("azimuth_deg,polar_deg");
    for f in bands.nominal_hz() {
        let _ = write!(s, ",{f}");
    }
    s.push('\n');
    let (np, nb) = (h.polar_deg.len(), bands.len());
    for (ia, phi) in h.azimuth_deg.iter().enumerate() {
        for (ip, theta) in h.polar_deg.iter().enumerate() {
            let _ = write!(s, "{phi},{theta}");
            for &l in &h.levels_db[(ia * np + ip) * nb..(ia * np + ip + 1) * nb] {
                if l.is_finite() {
                    let _ = write!(s, ",{l:.2}");
                } else {
                    s.push(',');
                }
            }
            s.push('\n');
        }
    }
    s
}

/// Writes one file per hemisphere into `folder` (created if absent; each file atomically),
/// named after the hemisphere; returns the paths written.
pub fn write_doc32_folder(
    set: &Doc32Set,
    bands: &BandGrid,
    folder: &Path,
) -> Result<Vec<PathBuf>, Doc32Error> {
    std::fs::create_dir_all(folder).map_err(|source| Doc32Error::Io {
        path: folder.to_path_buf(),
        source,
    })?;
    let mut written = Vec::with_capacity(set.hemispheres.len());
    for h in &set.hemispheres {
        let path = folder.join(format!("{}.csv", h.name));
        crate::io::write_atomically(&path, hemisphere_text(h, bands).as_bytes()).map_err(
            |source| Doc32Error::Io {
                path: path.clone(),
                source,
            },
        )?;
        written.push(path);
    }
    Ok(written)
}

/// The default scaling factor, re-exported for the CLI.
pub const DEFAULT_DOC32_SCALING_FACTOR: f64 = DEFAULT_SCALING_FACTOR;

#[cfg(test)]
mod tests {
    use super::*;

    fn small() -> Doc32Hemisphere {
        Doc32Hemisphere {
            name: "V35_G-6".into(),
            airspeed_m_s: 35.0,
            path_angle_deg: -6.0,
            mass_kg: Some(2900.0),
            rotor_speed_rpm: None,
            reference_distance_m: 60.0,
            reference_atmosphere: icao_reference_atmosphere(),
            azimuth_deg: vec![-10.0, 0.0, 10.0],
            polar_deg: vec![80.0, 90.0],
            levels_db: vec![
                70.0,
                71.0,
                f32::NAN,
                f32::NAN,
                72.5,
                73.25,
                60.0,
                61.0,
                62.0,
                63.0,
                64.0,
                65.0,
            ],
        }
    }

    #[test]
    fn a_file_reads_back_as_written() {
        let bands = BandGrid::from_nominal_hz(&[100.0, 125.0]).unwrap();
        let h = small();
        let text = hemisphere_text(&h, &bands);
        let (back, b) = parse_hemisphere(&text, Path::new("/x/V35_G-6.csv")).unwrap();
        assert_eq!(b, bands);
        assert_eq!(back.airspeed_m_s, 35.0);
        assert_eq!(back.mass_kg, Some(2900.0));
        assert_eq!(back.azimuth_deg, h.azimuth_deg);
        for (x, y) in back.levels_db.iter().zip(&h.levels_db) {
            assert!(x == y || (x.is_nan() && y.is_nan()));
        }
    }

    #[test]
    fn errors_name_line_column_and_value() {
        let bands = BandGrid::from_nominal_hz(&[100.0, 125.0]).unwrap();
        let good = hemisphere_text(&small(), &bands);
        let cases = [
            (
                good.replace("doc32-hemisphere,1", "doc32-hemisphere,2"),
                1,
                2,
            ),
            (good.replace("airspeed_m_s,35", "airspeed_m_s,fast"), 2, 2),
            (good.replace("airspeed_m_s,35", "airspeed,35"), 2, 1),
            (good.replace("-10,80,70.00", "-10,80,7x"), 10, 3),
            (good.replace("10,90,64.00,65.00\n", ""), 14, 1),
            (good.replace("0,90,60.00,61.00", "0,80,60.00,61.00"), 13, 1),
        ];
        for (text, line, column) in cases {
            match parse_hemisphere(&text, Path::new("h.csv")) {
                Err(Doc32Error::Format {
                    line: l, column: c, ..
                }) => {
                    assert_eq!((l, c), (line, column), "{text}")
                }
                other => panic!("{other:?} for\n{text}"),
            }
        }
        let no_speed = good.replace("airspeed_m_s,35\n", "");
        assert!(matches!(
            parse_hemisphere(&no_speed, Path::new("h.csv")),
            Err(Doc32Error::Format { what, .. }) if what.contains("airspeed_m_s")
        ));
    }
}
