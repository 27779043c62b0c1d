//! `hemiprint import --format doc32` and `hemiprint export --format doc32`: ECAC Doc 32 /
//! NORAH2 hemispheres in and out (docs/doc32.md).
//!
//! Import reads a folder of hemisphere files ([`crate::database::read_doc32_folder`]) into a
//! database of the Doc 32 kind, which `footprint` then predicts with the Doc 32 condition
//! interpolation and gap fill. Export writes, for each requested steady condition, the
//! database's emission as a Doc 32 hemisphere at 60 m on the 10° grid
//! ([`crate::footprint::doc32_hemispheres`]); a Doc 32 database writes its own hemispheres.
//! Nothing is written on error; every file is written atomically.

use crate::database::{
    DOC32_DEFAULT_EFFECTS, Database, DatabaseFileError, DatabaseKind, Doc32Error, Doc32Set,
    InvariantError, read_database, read_doc32_folder, write_database, write_doc32_folder,
};
use crate::domain::helicopter::Helicopter;
use crate::effects::{EffectError, EffectList};
use crate::flight::HelicopterFileError;
use crate::footprint::{FootprintError, Predictor, doc32_hemispheres};
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Why an import or export cannot be done.
#[derive(Debug, thiserror::Error)]
pub enum Doc32JobError {
    /// The hemisphere folder or a file in it.
    #[error(transparent)]
    Doc32(#[from] Doc32Error),
    /// The database file.
    #[error(transparent)]
    Database(#[from] DatabaseFileError),
    /// The helicopter file.
    #[error(transparent)]
    Helicopter(#[from] HelicopterFileError),
    /// The effect list.
    #[error("--effects: {0}")]
    Effects(#[from] EffectError),
    /// The database built from the hemispheres is not valid.
    #[error(transparent)]
    Invalid(#[from] InvariantError),
    /// The prediction of the exported hemispheres.
    #[error(transparent)]
    Footprint(#[from] FootprintError),
    /// A condition, mass or file could not be used.
    #[error("{0}")]
    Input(String),
}

/// Options of the import.
#[derive(Debug, Clone, PartialEq)]
pub struct ImportOptions {
    /// The helicopter (FORMAT.md helicopter.toml) whose trim gives the emission parameters
    /// reported beside a footprint and the flyability checks; default the EC135-like one.
    /// The Doc 32 chain itself needs only the flight's airspeed and path angle.
    pub helicopter: Option<PathBuf>,
    /// The effect list the database predicts with.
    pub effects: String,
    /// Flight-condition scaling factor `F_fc` (guidance Eq. 6).
    pub scaling_factor: f64,
}

impl Default for ImportOptions {
    fn default() -> Self {
        ImportOptions {
            helicopter: None,
            effects: DOC32_DEFAULT_EFFECTS.into(),
            scaling_factor: crate::database::DEFAULT_DOC32_SCALING_FACTOR,
        }
    }
}

/// Reads the hemisphere files of `folder` and writes a Doc 32 database to `out`; returns
/// the summary lines to print.
pub fn import_doc32(
    folder: &Path,
    out: &Path,
    options: &ImportOptions,
) -> Result<String, Doc32JobError> {
    let (set, bands) = read_doc32_folder(folder, options.scaling_factor)?;
    let helicopter = match &options.helicopter {
        Some(path) => Helicopter::from_toml_file(path)?,
        None => Helicopter::ec135_like(),
    };
    let effects = EffectList::parse(&options.effects)?;
    let name = format!("Doc 32 hemispheres of {}", folder.display());
    let db = Database::from_doc32(&name, set, bands, helicopter, &effects)?;
    write_database(&db, out)?;
    let DatabaseKind::Doc32(set) = &db.kind else {
        unreachable!("built as a Doc 32 database");
    };
    let mut s = String::new();
    let _ = writeln!(
        s,
        "{} Doc 32 hemispheres, {} bands {}..{} Hz; effects {}",
        set.hemispheres.len(),
        db.bands.len(),
        db.bands.nominal_hz().first().copied().unwrap_or(f64::NAN),
        db.bands.nominal_hz().last().copied().unwrap_or(f64::NAN),
        effects.names().join(", ")
    );
    for h in &set.hemispheres {
        let _ = writeln!(
            s,
            "  {}: V {} m/s, gamma {} deg, {} bins measured of {}",
            h.name,
            h.airspeed_m_s,
            h.path_angle_deg,
            h.measured_bins(db.bands.len()),
            h.azimuth_deg.len() * h.polar_deg.len()
        );
    }
    let _ = writeln!(s, "wrote {}", out.display());
    Ok(s)
}

/// Options of the export.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportOptions {
    /// The steady conditions `(V m/s, γ deg)`; default the conditions the campaign flew
    /// ([`flown_conditions`]).
    pub conditions: Option<Vec<[f64; 2]>>,
    /// The mass the conditions are trimmed at, kg; default the median of the flyovers'.
    pub mass_kg: Option<f64>,
    /// Grid step of azimuth and polar angle, degrees (10 in Doc 32).
    pub step_deg: f64,
}

impl Default for ExportOptions {
    fn default() -> Self {
        ExportOptions {
            conditions: None,
            mass_kg: None,
            step_deg: 10.0,
        }
    }
}

/// The steady conditions a database's campaign flew: per flyover, the median air-relative
/// speed (to 1 m/s) and path angle (to 0.5°) over its hemispheres, each distinct pair once,
/// in increasing order.
pub fn flown_conditions(db: &Database) -> Vec<[f64; 2]> {
    let mut out: Vec<[f64; 2]> = (0..db.flights.len() as u32)
        .filter_map(|f| crate::database::flight_condition(db, f))
        .filter(|c| c[0] > 0.0)
        .collect();
    out.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
    out.dedup();
    out
}

/// Writes the Doc 32 hemispheres of database `db_path` into folder `out` (created if
/// absent) and `export.json` beside them; returns the summary lines to print.
pub fn export_doc32(
    db_path: &Path,
    out: &Path,
    options: &ExportOptions,
) -> Result<String, Doc32JobError> {
    let db = read_database(db_path)?;
    let mut s = String::new();
    let (set, rows) = match &db.kind {
        DatabaseKind::Doc32(set) => {
            if options.conditions.is_some() {
                return Err(Doc32JobError::Input(format!(
                    "{}: a Doc 32 database exports its own hemispheres; --conditions applies to a database of measured hemispheres",
                    db_path.display()
                )));
            }
            (set.clone(), Vec::new())
        }
        DatabaseKind::Seed => {
            let conditions = match &options.conditions {
                Some(c) => c.clone(),
                None => flown_conditions(&db),
            };
            if conditions.is_empty() {
                return Err(Doc32JobError::Input(format!(
                    "{}: no condition to export",
                    db_path.display()
                )));
            }
            let mass = match options.mass_kg {
                Some(m) => m,
                None => {
                    let mut m: Vec<f64> = db.flights.iter().map(|f| f.mass_kg).collect();
                    m.sort_by(f64::total_cmp);
                    m.get(m.len() / 2).copied().ok_or_else(|| {
                        Doc32JobError::Input("the database has no flyover: give --mass".into())
                    })?
                }
            };
            let predictor = Predictor::new(&db)?;
            let exported = doc32_hemispheres(&predictor, &conditions, mass, options.step_deg)?;
            let rows: Vec<serde_json::Value> = exported
                .iter()
                .map(|e| {
                    serde_json::json!({
                        "name": e.hemisphere.name,
                        "airspeed_m_s": e.hemisphere.airspeed_m_s,
                        "path_angle_deg": e.hemisphere.path_angle_deg,
                        "mass_kg": mass,
                        "covered_share": e.covered_share,
                        "outside_hull": e.outside_hull,
                    })
                })
                .collect();
            for e in &exported {
                let _ = writeln!(
                    s,
                    "  {}: {:.0} % of the bins covered{}",
                    e.hemisphere.name,
                    100.0 * e.covered_share,
                    if e.outside_hull {
                        ", keys outside the database's hull (projected)"
                    } else {
                        ""
                    }
                );
            }
            let set = Doc32Set {
                hemispheres: exported.into_iter().map(|e| e.hemisphere).collect(),
                scaling_factor: crate::database::DEFAULT_DOC32_SCALING_FACTOR,
            };
            (set, rows)
        }
    };
    let mut names: Vec<&str> = set.hemispheres.iter().map(|h| h.name.as_str()).collect();
    names.sort_unstable();
    if let Some(w) = names.windows(2).find(|w| w[0] == w[1]) {
        return Err(Doc32JobError::Input(format!(
            "two conditions share the file name {}.csv (conditions closer than 0.1 m/s and 0.1 deg)",
            w[0]
        )));
    }
    let written = write_doc32_folder(&set, &db.bands, out)?;
    let summary = serde_json::json!({
        "schema": "hemiprint-doc32-export/1",
        "database": db_path.display().to_string(),
        "hemispheres": rows,
    });
    let json_path = out.join("export.json");
    crate::io::write_atomically(
        &json_path,
        serde_json::to_string_pretty(&summary)
            .unwrap_or_default()
            .as_bytes(),
    )
    .map_err(|e| Doc32JobError::Input(format!("{}: {e}", json_path.display())))?;
    let _ = writeln!(
        s,
        "wrote {} Doc 32 hemispheres and export.json into {}",
        written.len(),
        out.display()
    );
    Ok(s)
}
