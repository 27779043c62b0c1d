//! `hemiprint import` and `hemiprint export`: argument parsing around
//! [`hemiprint::app::import_doc32`] and [`hemiprint::app::export_doc32`].

use clap::{Args, ValueEnum};
use hemiprint::app::{ExportOptions, ImportOptions, export_doc32, import_doc32};
use hemiprint::database::{DEFAULT_DOC32_SCALING_FACTOR, DOC32_DEFAULT_EFFECTS};
use std::path::PathBuf;

/// The hemisphere formats hemiprint reads and writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum HemisphereFormat {
    /// ECAC Doc 32 / NORAH2 hemispheres, one file per flight condition (docs/doc32.md).
    Doc32,
}

/// Arguments of `hemiprint import`.
#[derive(Args, Debug)]
pub struct ImportArgs {
    /// The folder of hemisphere files (*.csv, one per flight condition).
    pub folder: PathBuf,
    /// Their format.
    #[arg(long, value_enum)]
    pub format: HemisphereFormat,
    /// The database file to write (.hemi); written atomically, nothing is written on error.
    #[arg(long)]
    pub out: PathBuf,
    /// The helicopter (helicopter.toml of FORMAT.md) whose trim gives the emission
    /// parameters reported beside a footprint and the flyability checks (default: the
    /// EC135-like one); the Doc 32 chain needs only airspeed and path angle.
    #[arg(long)]
    pub helicopter: Option<PathBuf>,
    /// The effects the database predicts with (default: Doc 32's propagation, spreading,
    /// absorption and ground, without Doppler).
    #[arg(long, default_value = DOC32_DEFAULT_EFFECTS, allow_hyphen_values = true)]
    pub effects: String,
    /// Flight-condition scaling factor F_fc of the normalised path angle (NORAH2 guidance
    /// Eq. 6).
    #[arg(long, default_value_t = DEFAULT_DOC32_SCALING_FACTOR)]
    pub scaling_factor: f64,
}

/// Arguments of `hemiprint export`.
#[derive(Args, Debug)]
pub struct ExportArgs {
    /// The database (.hemi).
    pub db: PathBuf,
    /// The format to write.
    #[arg(long, value_enum)]
    pub format: HemisphereFormat,
    /// Output folder (created if missing): one file per condition and export.json.
    #[arg(long)]
    pub out: PathBuf,
    /// Steady conditions to export, V:GAMMA in m/s and degrees, comma-separated (e.g.
    /// 40:0,35:-6); default: the conditions the campaign flew.
    #[arg(long, value_delimiter = ',', allow_hyphen_values = true)]
    pub conditions: Option<Vec<String>>,
    /// Mass the conditions are trimmed at, kg (default: the median of the flyovers').
    #[arg(long)]
    pub mass: Option<f64>,
    /// Grid step of azimuth and polar angle, degrees: a divisor of 90 (Doc 32: 10).
    #[arg(long, default_value_t = 10.0)]
    pub step_deg: f64,
}

/// Runs `hemiprint import`.
pub fn import(args: &ImportArgs) -> anyhow::Result<()> {
    let HemisphereFormat::Doc32 = args.format;
    let options = ImportOptions {
        helicopter: args.helicopter.clone(),
        effects: args.effects.clone(),
        scaling_factor: args.scaling_factor,
    };
    print!("{}", import_doc32(&args.folder, &args.out, &options)?);
    Ok(())
}

/// Runs `hemiprint export`.
pub fn export(args: &ExportArgs) -> anyhow::Result<()> {
    let HemisphereFormat::Doc32 = args.format;
    let conditions = match &args.conditions {
        Some(list) => Some(
            list.iter()
                .map(|c| parse_condition(c))
                .collect::<anyhow::Result<Vec<_>>>()?,
        ),
        None => None,
    };
    let options = ExportOptions {
        conditions,
        mass_kg: args.mass,
        step_deg: args.step_deg,
    };
    print!("{}", export_doc32(&args.db, &args.out, &options)?);
    Ok(())
}

/// `V:GAMMA` → `[V, γ]`.
fn parse_condition(text: &str) -> anyhow::Result<[f64; 2]> {
    let parsed = text
        .split_once(':')
        .and_then(|(v, g)| Some([v.trim().parse::<f64>().ok()?, g.trim().parse::<f64>().ok()?]));
    match parsed {
        Some(c) if c.iter().all(|x| x.is_finite()) => Ok(c),
        _ => anyhow::bail!(
            "--conditions: {text:?} is not V:GAMMA (airspeed in m/s, path angle in degrees, e.g. 40:-6)"
        ),
    }
}
