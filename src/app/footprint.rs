//! The footprint job: `hemiprint footprint PROCEDURE --out DIR [--db FILE.hemi] [--quiet]`.
//!
//! Reads the procedure and the database, flies the procedure's trajectory, predicts every
//! carpet point with the tabulated carpet kernel ([`crate::footprint::carpet`]; `--exact`: the exact
//! per-path [`Predictor`]), computes the metrics, and writes (docs/footprint.md):
//! `footprint.csv`, one ESRI ASCII grid per metric (`<metric>.asc`), `sel_contours.geojson`
//! (SEL every 5 dB), `sel_map.png` and `lamax_map.png`, and `summary.json` naming the
//! database, its effects, the procedure, the kernel and the program version; on request
//! (`[outputs]`) `time_histories.csv` (LA(t) of every point) and `spectra_at_lamax.csv`
//! (band levels at LAmax). EPNL needs every instant's band spectrum and is computed on
//! request (`epnl = true`; the default for a microphone carpet, not for a grid), with the
//! exact per-path predictor. Grid outputs need a grid carpet; a microphone carpet gets the
//! CSVs and the summary.
//!
//! The procedure is first flown as `fly` flies it ([`super::fly::simulate`]: trim and the
//! flyability and comfort checks); an unflyable procedure is refused before the database is
//! read ([`FootprintJobError::Unflyable`], exit code 3 like `fly`) unless
//! `allow_unflyable`, and the checks' outcome is recorded in `summary.json`
//! (`flyability`).
//!
//! Nothing is written on error: every output is computed and drawn into a staging folder
//! inside `DIR`, and moved into place only when all succeeded.

use crate::app::fly::{FlyError, simulate, violation_listing};
use crate::database::Database;
use crate::database::file::{DatabaseFileError, read_database};
use crate::flight::flyability::{FlyabilityReport, ViolationInterval};
use crate::flight::procedure::{Carpet, Procedure, ProcedureError};
use crate::flight::trajectory::TrajectoryError;
use crate::footprint::FootprintError;
use crate::footprint::carpet::{CarpetOptions, CarpetPoint, Kernel};
use crate::footprint::epnl::epnl_band_positions;
use crate::footprint::metrics::ReceiverMetrics;
use crate::footprint::outputs::{
    GridGeometry, Metric, esri_ascii_grid, footprint_csv, geojson_contours, spectra_csv,
    time_histories_csv,
};
use crate::footprint::predictor::{ConditionPooling, InstantKey, Predictor, Receiver};
use crate::footprint::{ProcedureCarpet, predict_procedure};
use crate::report::ReportError;
use crate::report::footprint::{FootprintMap, MapScale, footprint_map};
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Default database path.
pub const DEFAULT_DATABASE: &str = "database/default.hemi";

/// The database `footprint` uses without `--db`: the file `$HEMIPRINT_DATABASE` names;
/// else [`DEFAULT_DATABASE`] in the current folder; else the one in the source tree this
/// hemiprint was built from (so that the binary finds the shipped database from any
/// folder). The first that exists; the current folder's when none does (the error then
/// names it).
pub fn default_database() -> PathBuf {
    let local = PathBuf::from(DEFAULT_DATABASE);
    let candidates = [
        std::env::var_os("HEMIPRINT_DATABASE").map(PathBuf::from),
        Some(local.clone()),
        Some(Path::new(env!("CARGO_MANIFEST_DIR")).join(DEFAULT_DATABASE)),
    ];
    candidates
        .into_iter()
        .flatten()
        .find(|p| p.is_file())
        .unwrap_or(local)
}

/// SEL contour interval of the GeoJSON, dB.
pub const CONTOUR_STEP_DB: f64 = 5.0;

/// A carpet point whose exposure leans on extrapolation above this share is counted in the
/// summary's warning.
pub const EXTRAPOLATION_WARNING_FRACTION: f64 = 0.1;

/// Options of the job.
#[derive(Debug, Clone, PartialEq)]
pub struct FootprintOptions {
    /// The database file.
    pub database: PathBuf,
    /// No progress bar.
    pub quiet: bool,
    /// The exact per-path predictor instead of the tabulated carpet kernel.
    pub exact: bool,
    /// Compute the footprint even when the procedure fails a flyability or comfort check
    /// (the violations are recorded in the summary).
    pub allow_unflyable: bool,
}

impl Default for FootprintOptions {
    fn default() -> Self {
        FootprintOptions {
            database: PathBuf::from(DEFAULT_DATABASE),
            quiet: false,
            exact: false,
            allow_unflyable: false,
        }
    }
}

/// Whether EPNL is computed: the procedure's `[outputs] epnl` flag, by default on for a
/// microphone carpet and off for a grid (EPNL needs every instant's band spectrum, which
/// only the exact per-path predictor keeps).
pub fn epnl_requested(procedure: &Procedure) -> bool {
    procedure
        .outputs
        .extra
        .get("epnl")
        .copied()
        .unwrap_or(matches!(procedure.carpet, Carpet::Microphones { .. }))
}

/// Why the job fails (nothing is written).
#[derive(Debug, thiserror::Error)]
pub enum FootprintJobError {
    /// The procedure file is invalid.
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// The procedure's trajectory cannot be built.
    #[error("procedure trajectory: {0}")]
    Trajectory(#[from] TrajectoryError),
    /// The procedure fails the flyability or comfort checks of `fly` (and
    /// `allow_unflyable` was not set); nothing was computed or written.
    #[error("procedure `{name}` is not flyable:\n{listing}")]
    Unflyable {
        /// The procedure's name.
        name: String,
        /// The violations, one interval a line.
        listing: String,
    },
    /// The procedure could not be flown for the flyability checks.
    #[error("{0}")]
    Flight(String),
    /// The run would need more memory than the machine has available; nothing was
    /// computed.
    #[error(
        "the carpet of {points} points over {instants} emission instants needs about {:.1} GB of memory and {:.1} GB are available: use fewer points (nx, ny), a larger emission step{}",
        *needed_bytes as f64 / 1e9,
        *available_bytes as f64 / 1e9,
        if *time_histories { ", or set time_histories = false in [outputs] (LA(t) of every point is most of it)" } else { "" }
    )]
    OutOfMemory {
        /// Receivers.
        points: usize,
        /// Emission instants.
        instants: usize,
        /// The estimate, bytes ([`footprint_memory_bytes`]).
        needed_bytes: u64,
        /// Available memory, bytes.
        available_bytes: u64,
        /// Whether LA(t) of every point was requested.
        time_histories: bool,
    },
    /// The database file does not exist.
    #[error(
        "database {0} not found: build one with `hemiprint ingest CAMPAIGN_DIR --out {0}` (the default database/default.hemi comes from the virtual flight test campaign), or pass --db FILE.hemi (or set HEMIPRINT_DATABASE)"
    )]
    MissingDatabase(PathBuf),
    /// The database file cannot be read.
    #[error(transparent)]
    Database(#[from] DatabaseFileError),
    /// The prediction failed.
    #[error(transparent)]
    Prediction(#[from] FootprintError),
    /// A figure cannot be drawn.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// An output cannot be written.
    #[error("{}: {source}", file.display())]
    Write {
        /// The file or folder.
        file: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// Extrapolation statistics of a footprint.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct CoverageSummary {
    /// Emission instants whose key lies outside the database hull.
    pub instants_outside_hull: usize,
    /// Largest key projection distance over the instants (normalised units).
    pub max_key_distance: f64,
    /// Emission instants whose key weights the key index's local rule took part in (a
    /// sliver simplex or facet: THEORY.md section 6, "Where the simplex is not local").
    pub instants_on_local_rule: usize,
    /// Carpet points whose exposure has more than the warning share from outside the hull.
    pub points_leaning_on_key_extrapolation: usize,
    /// Carpet points whose exposure has more than the warning share from directions outside
    /// hemisphere coverage.
    pub points_leaning_on_direction_extrapolation: usize,
    /// The share above which a point counts.
    pub warning_fraction: f64,
}

/// The outcome of the flyability and comfort checks of `fly` on the procedure
/// (docs/procedure.md), as recorded in the summary.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FlyabilityNote {
    /// True when no check failed.
    pub flyable: bool,
    /// Instants checked.
    pub checked: usize,
    /// Whether the footprint was computed although the procedure is not flyable
    /// (`--allow-unflyable`).
    pub allowed_unflyable: bool,
    /// The violations as runs of consecutive instants.
    pub violations: Vec<ViolationInterval>,
    /// The violations, one interval a line with its worst values (as `fly` prints them).
    pub listing: String,
}

impl FlyabilityNote {
    /// The note of a flyability report.
    pub fn of(report: &FlyabilityReport, allowed_unflyable: bool) -> FlyabilityNote {
        FlyabilityNote {
            flyable: report.is_flyable(),
            checked: report.checked,
            allowed_unflyable: allowed_unflyable && !report.is_flyable(),
            violations: report.intervals(),
            listing: violation_listing(report),
        }
    }

    /// One line (then the listing) as `fly` prints it.
    pub fn to_text(&self) -> String {
        if self.flyable {
            format!(
                "flyability and comfort: OK ({} instants checked)\n",
                self.checked
            )
        } else {
            format!(
                "flyability and comfort: NOT FLYABLE ({} violation intervals in {} instants checked)\n{}",
                self.violations.len(),
                self.checked,
                self.listing
            )
        }
    }
}

/// The JSON summary (docs/footprint.md).
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FootprintSummary {
    /// hemiprint version.
    pub program_version: String,
    /// The procedure's name.
    pub procedure: String,
    /// The procedure file.
    pub procedure_file: String,
    /// The database file.
    pub database: String,
    /// Campaign the database was built from.
    pub database_campaign: String,
    /// hemiprint version that built the database.
    pub database_program_version: String,
    /// Hemispheres in the database.
    pub database_hemispheres: usize,
    /// The effects applied (name, version).
    pub effects: Vec<(String, u32)>,
    /// Emission instants.
    pub emission_instants: usize,
    /// Emission step, s.
    pub emission_step_s: f64,
    /// Carpet points.
    pub receivers: usize,
    /// Bands.
    pub bands: usize,
    /// Largest SEL, dB(A).
    pub max_sel_db: f64,
    /// Largest LAmax, dB(A).
    pub max_lamax_db: f64,
    /// Largest EPNL, EPNdB (null when not requested or the band grid lacks the 24 EPNL
    /// bands).
    pub max_epnl_db: Option<f64>,
    /// The kernel that computed the carpet: `tabulated` or `exact`.
    pub kernel: String,
    /// How the database's hemispheres were pooled into emission conditions (cell sizes in
    /// α_TPP deg, C_T, μ; within each flyover or across flyovers; THEORY.md section 8 §1).
    pub condition_pooling: ConditionPooling,
    /// Number of emission conditions (the key index's points).
    pub emission_conditions: usize,
    /// Extrapolation statistics.
    pub coverage: CoverageSummary,
    /// The flyability and comfort checks of the procedure.
    pub flyability: FlyabilityNote,
    /// Human-readable warnings.
    pub warnings: Vec<String>,
    /// Files written (names within the output folder).
    pub files: Vec<String>,
}

/// What the job returns.
#[derive(Debug, Clone)]
pub struct FootprintOutcome {
    /// The summary (also written as summary.json).
    pub summary: FootprintSummary,
    /// The per-receiver metrics, carpet order.
    pub metrics: Vec<ReceiverMetrics>,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// The in-memory footprint of a procedure on a database (no file written).
#[derive(Debug, Clone)]
pub struct Footprint {
    /// Emission instants' keys.
    pub instants: Vec<InstantKey>,
    /// Per-receiver metrics, carpet order.
    pub metrics: Vec<ReceiverMetrics>,
    /// The ground track (x, y) at the emission instants.
    pub track: Vec<(f64, f64)>,
    /// Per-receiver LA(t) and spectra at LAmax, carpet order (empty vectors unless the
    /// procedure asks for `time_histories` / `spectra`).
    pub points: Vec<CarpetPoint>,
    /// The kernel that computed the carpet.
    pub kernel: Kernel,
    /// The pooling of the database's hemispheres into emission conditions.
    pub pooling: ConditionPooling,
    /// Number of emission conditions the key index was built on.
    pub emission_conditions: usize,
}

/// Computes the footprint of `procedure` on `db` (metrics per carpet point; EPNL when
/// [`epnl_requested`] and the band grid has the 24 EPNL bands; LA(t) and spectra at LAmax
/// when the procedure's outputs ask for them) with the tabulated carpet kernel, or the exact
/// per-path predictor when `exact`; `progress` is ticked once per receiver.
pub fn compute_footprint(
    procedure: &Procedure,
    db: &Database,
    exact: bool,
    progress: &indicatif::ProgressBar,
) -> Result<Footprint, FootprintJobError> {
    let trajectory = procedure.trajectory()?;
    let predictor = Predictor::new(db)?;
    let receivers: Vec<Receiver> = procedure
        .carpet
        .receivers()
        .iter()
        .map(Receiver::from_microphone)
        .collect();
    let options = CarpetOptions {
        exact,
        time_histories: procedure.outputs.time_histories,
        spectra: procedure.outputs.spectra,
        epnl_positions: if epnl_requested(procedure) {
            epnl_band_positions(&db.bands)
        } else {
            None
        },
        ..CarpetOptions::default()
    };
    let ProcedureCarpet { keyed, carpet } = predict_procedure(
        &predictor,
        procedure,
        &trajectory,
        &receivers,
        &options,
        &|k| progress.inc(k),
    )?;
    let track = keyed
        .iter()
        .map(|k| (k.state.position_m.x, k.state.position_m.y))
        .collect();
    Ok(Footprint {
        instants: carpet.instants,
        metrics: carpet.points.iter().map(|p| p.metrics).collect(),
        track,
        points: carpet.points,
        kernel: carpet.kernel,
        pooling: predictor.pooling(),
        emission_conditions: predictor.condition_count(),
    })
}

fn write_err(file: &Path) -> impl Fn(std::io::Error) -> FootprintJobError + '_ {
    move |source| FootprintJobError::Write {
        file: file.to_path_buf(),
        source,
    }
}

/// Runs the job (module documentation).
pub fn run_footprint(
    procedure_file: &Path,
    out_dir: &Path,
    options: &FootprintOptions,
) -> Result<FootprintOutcome, FootprintJobError> {
    let procedure = Procedure::from_file(procedure_file)?;
    let history = simulate(&procedure).map_err(|e| match e {
        FlyError::Trajectory { source, .. } => FootprintJobError::Trajectory(source),
        other => FootprintJobError::Flight(other.to_string()),
    })?;
    let flyability = FlyabilityNote::of(&history.report, options.allow_unflyable);
    if !flyability.flyable && !options.allow_unflyable {
        return Err(FootprintJobError::Unflyable {
            name: procedure.name.clone(),
            listing: flyability.listing,
        });
    }
    let instants = history.emission.len();
    drop(history);
    // A folder or an unreadable file is read_database's error, which says so.
    if !options.database.exists() {
        return Err(FootprintJobError::MissingDatabase(options.database.clone()));
    }
    let db = read_database(&options.database)?;
    let receivers_count = procedure.carpet.receiver_count();
    let needed_bytes = footprint_memory_bytes(
        receivers_count,
        instants,
        db.bands.len(),
        std::fs::metadata(&options.database).map_or(0, |m| m.len()),
        &procedure.outputs,
    );
    if let Some(available_bytes) = crate::io::available_memory_bytes()
        && needed_bytes > available_bytes
    {
        return Err(FootprintJobError::OutOfMemory {
            points: receivers_count,
            instants,
            needed_bytes,
            available_bytes,
            time_histories: procedure.outputs.time_histories,
        });
    }
    let receivers = procedure.carpet.receivers();
    // The output folder and the staging folder are made before the computation, so that an
    // unusable --out is reported at once; they are removed again on any error.
    let created = !out_dir.exists();
    std::fs::create_dir_all(out_dir).map_err(write_err(out_dir))?;
    remove_stale_staging(out_dir, STAGING_PREFIX);
    let staging = out_dir.join(format!("{STAGING_PREFIX}{}", std::process::id()));
    let clean_up = || {
        let _ = std::fs::remove_dir_all(&staging);
        if created {
            // Only removes the folder if it is still empty.
            let _ = std::fs::remove_dir(out_dir);
        }
    };
    if let Err(source) = std::fs::create_dir_all(&staging) {
        clean_up();
        return Err(write_err(&staging)(source));
    }
    let progress = if options.quiet {
        indicatif::ProgressBar::hidden()
    } else {
        let bar = indicatif::ProgressBar::with_draw_target(
            Some(receivers.len() as u64),
            indicatif::ProgressDrawTarget::stderr(),
        );
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "footprint {bar:40} {pos}/{len} receivers ({elapsed}, eta {eta})",
        ) {
            bar.set_style(style);
        }
        bar
    };
    let result = compute_footprint(&procedure, &db, options.exact, &progress).and_then(|fp| {
        // Every output into the staging folder, then moved into place.
        write_outputs(
            &procedure,
            &db,
            options,
            &fp,
            &receivers,
            &flyability,
            &staging,
        )
        .map(|names| (fp, names))
    });
    progress.finish_and_clear();
    let (fp, names) = match result {
        Ok(done) => done,
        Err(e) => {
            clean_up();
            return Err(e);
        }
    };
    let mut files = Vec::new();
    for name in &names.0 {
        let from = staging.join(name);
        let to = out_dir.join(name);
        std::fs::rename(&from, &to).map_err(write_err(&to))?;
        files.push(to);
    }
    let _ = std::fs::remove_dir_all(&staging);
    // The outputs of an earlier run that this one did not write would be stale beside the
    // new set (a GeoJSON of another carpet): they go.
    for stale in possible_output_names() {
        if !names.0.contains(&stale) {
            let _ = std::fs::remove_file(out_dir.join(&stale));
        }
    }
    Ok(FootprintOutcome {
        summary: names.1,
        metrics: fp.metrics,
        files,
    })
}

/// Peak memory of a footprint run, bytes: a conservative fit to peak resident sizes measured
/// with the example approach (399 instants, 24 bands) on the shipped 18 MB database: 207 MB at
/// 2 000 points, 555 MB at 2.5·10⁵, 628 MB at 5·10⁵ and 778 MB at 10⁶ points (≈ 300 B a point
/// beyond 2.5·10⁵: receivers, metrics, the carpet's results and the text of `footprint.csv`;
/// the steps below that are the carpet kernel's per-thread buffers and the allocator's
/// arenas), 1.74 GB at 10⁵ points with LA(t) and spectra (≈ 37 B a point and instant: two
/// `f64` histories and ≈ 21 B of `time_histories.csv` text).
///
/// `database_file_bytes` is the size of the database file (the loaded predictor's tables are
/// about ten times its size).
pub fn footprint_memory_bytes(
    points: usize,
    instants: usize,
    bands: usize,
    database_file_bytes: u64,
    outputs: &crate::flight::Outputs,
) -> u64 {
    const BASE_BYTES: u64 = 300_000_000;
    const PER_POINT_BYTES: u64 = 400;
    const PER_POINT_INSTANT_BYTES: u64 = 40;
    const PER_POINT_BAND_BYTES: u64 = 20;
    let points = points as u64;
    let mut bytes = BASE_BYTES + 12 * database_file_bytes + PER_POINT_BYTES * points;
    if outputs.time_histories {
        bytes += PER_POINT_INSTANT_BYTES * points * instants as u64;
    }
    if outputs.spectra {
        bytes += PER_POINT_BAND_BYTES * points * bands as u64;
    }
    bytes
}

/// Name prefix of the staging folder, followed by the process id.
const STAGING_PREFIX: &str = ".footprint-staging-";

/// Every file name the job can write into its output folder.
fn possible_output_names() -> Vec<String> {
    let mut names: Vec<String> = [
        "footprint.csv",
        "time_histories.csv",
        "spectra_at_lamax.csv",
        "sel_contours.geojson",
        "sel_map.png",
        "lamax_map.png",
        "summary.json",
    ]
    .map(String::from)
    .to_vec();
    names.extend(Metric::ALL.iter().map(|m| format!("{}.asc", m.name())));
    names
}

/// Removes the staging folders that interrupted runs left in `out_dir`: those of processes
/// that no longer run (on Linux, where `/proc` tells; elsewhere none is removed).
pub(crate) fn remove_stale_staging(out_dir: &Path, prefix: &str) {
    let Ok(entries) = std::fs::read_dir(out_dir) else {
        return;
    };
    for entry in entries.flatten() {
        let name = entry.file_name();
        let Some(pid) = name
            .to_str()
            .and_then(|n| n.strip_prefix(prefix))
            .and_then(|p| p.parse::<u32>().ok())
        else {
            continue;
        };
        let alive = !cfg!(target_os = "linux") || Path::new("/proc").join(pid.to_string()).exists();
        if pid != std::process::id() && !alive {
            let _ = std::fs::remove_dir_all(entry.path());
        }
    }
}

pub(crate) fn grid_geometry(carpet: &Carpet) -> Option<(GridGeometry, Vec<f64>, Vec<f64>)> {
    match carpet {
        Carpet::Grid(g) => {
            let step = |min: f64, max: f64, n: usize| {
                if n > 1 {
                    (max - min) / (n - 1) as f64
                } else {
                    0.0
                }
            };
            let geometry = GridGeometry {
                x_min_m: g.x_m(0),
                y_min_m: g.y_m(0),
                dx_m: step(g.x_min_m, g.x_max_m, g.nx),
                dy_m: step(g.y_min_m, g.y_max_m, g.ny),
                nx: g.nx,
                ny: g.ny,
            };
            let xs = (0..g.nx).map(|i| g.x_m(i)).collect();
            let ys = (0..g.ny).map(|j| g.y_m(j)).collect();
            Some((geometry, xs, ys))
        }
        Carpet::Microphones { .. } => None,
    }
}

/// The summary of a computed footprint.
pub fn footprint_summary(
    procedure: &Procedure,
    db: &Database,
    database_file: &Path,
    fp: &Footprint,
    flyability: &FlyabilityNote,
    files: Vec<String>,
) -> FootprintSummary {
    let max = |f: &dyn Fn(&ReceiverMetrics) -> f64| {
        fp.metrics
            .iter()
            .map(f)
            .filter(|v| v.is_finite())
            .fold(f64::NAN, f64::max)
    };
    let outside: Vec<&InstantKey> = fp.instants.iter().filter(|k| k.outside_hull).collect();
    let max_key = fp
        .instants
        .iter()
        .map(|k| k.projection_distance)
        .filter(|d| d.is_finite())
        .fold(0.0, f64::max);
    let w = EXTRAPOLATION_WARNING_FRACTION;
    let lean_key = fp
        .metrics
        .iter()
        .filter(|m| m.outside_hull_fraction > w)
        .count();
    let lean_dir = fp
        .metrics
        .iter()
        .filter(|m| m.outside_direction_fraction > w)
        .count();
    let total = fp.metrics.len().max(1);
    let mut warnings = Vec::new();
    if !flyability.flyable {
        warnings.push(format!(
            "the procedure is not flyable ({} violation intervals; computed with --allow-unflyable): see flyability",
            flyability.violations.len()
        ));
    }
    if !outside.is_empty() {
        warnings.push(format!(
            "{} of {} emission instants have keys outside the database hull (largest projection distance {:.3} normalised units)",
            outside.len(),
            fp.instants.len(),
            max_key
        ));
    }
    if lean_key > 0 {
        warnings.push(format!(
            "{lean_key} of {total} carpet points take more than {:.0} % of their exposure from keys outside the database hull",
            100.0 * w
        ));
    }
    if lean_dir > 0 {
        warnings.push(format!(
            "{lean_dir} of {total} carpet points take more than {:.0} % of their exposure from directions outside hemisphere coverage",
            100.0 * w
        ));
    }
    let epnl = max(&|m| m.epnl_db);
    FootprintSummary {
        program_version: env!("CARGO_PKG_VERSION").into(),
        procedure: procedure.name.clone(),
        procedure_file: procedure.file.display().to_string(),
        database: database_file.display().to_string(),
        database_campaign: db.meta.campaign_name.clone(),
        database_program_version: db.meta.program_version.clone(),
        database_hemispheres: db.hemispheres.len(),
        effects: db
            .effects
            .iter()
            .map(|e| (e.name.clone(), e.version))
            .collect(),
        emission_instants: fp.instants.len(),
        emission_step_s: procedure.emission_step_s,
        receivers: fp.metrics.len(),
        bands: db.bands.len(),
        max_sel_db: max(&|m| m.sel_db),
        max_lamax_db: max(&|m| m.lamax_db),
        max_epnl_db: epnl.is_finite().then_some(epnl),
        kernel: match fp.kernel {
            Kernel::Tabulated => "tabulated".into(),
            Kernel::Exact => "exact".into(),
        },
        condition_pooling: fp.pooling,
        emission_conditions: fp.emission_conditions,
        coverage: CoverageSummary {
            instants_outside_hull: outside.len(),
            max_key_distance: max_key,
            instants_on_local_rule: fp.instants.iter().filter(|k| k.local_share > 0.0).count(),
            points_leaning_on_key_extrapolation: lean_key,
            points_leaning_on_direction_extrapolation: lean_dir,
            warning_fraction: w,
        },
        flyability: flyability.clone(),
        warnings,
        files,
    }
}

/// Writes every output into `staging`; returns the file names and the summary.
fn write_outputs(
    procedure: &Procedure,
    db: &Database,
    options: &FootprintOptions,
    fp: &Footprint,
    receivers: &[crate::domain::Microphone],
    flyability: &FlyabilityNote,
    staging: &Path,
) -> Result<(Vec<String>, FootprintSummary), FootprintJobError> {
    std::fs::create_dir_all(staging).map_err(write_err(staging))?;
    let mut names: Vec<String> = Vec::new();
    let put = |name: &str, bytes: &[u8], names: &mut Vec<String>| {
        let p = staging.join(name);
        crate::io::write_atomically(&p, bytes).map_err(write_err(&p))?;
        names.push(name.to_string());
        Ok::<(), FootprintJobError>(())
    };
    let outputs = &procedure.outputs;
    let ids: Vec<(String, f64, f64)> = receivers
        .iter()
        .map(|m| (m.id.clone(), m.x_m, m.y_m))
        .collect();
    if outputs.footprint_csv {
        put(
            "footprint.csv",
            footprint_csv(&ids, &fp.metrics).as_bytes(),
            &mut names,
        )?;
    }
    if outputs.time_histories {
        let histories: Vec<(&[f64], &[f64])> = fp
            .points
            .iter()
            .map(|p| (p.reception_s.as_slice(), p.la_db.as_slice()))
            .collect();
        put(
            "time_histories.csv",
            time_histories_csv(&ids, &histories).as_bytes(),
            &mut names,
        )?;
    }
    if outputs.spectra {
        let spectra: Vec<&[f64]> = fp.points.iter().map(|p| p.spectrum_db.as_slice()).collect();
        put(
            "spectra_at_lamax.csv",
            spectra_csv(&ids, &db.bands, &fp.metrics, &spectra).as_bytes(),
            &mut names,
        )?;
    }
    if let Some((g, xs, ys)) = grid_geometry(&procedure.carpet) {
        let column =
            |metric: Metric| -> Vec<f64> { fp.metrics.iter().map(|m| metric.of(m)).collect() };
        if outputs.ascii_grid {
            for metric in Metric::ALL {
                let values = column(metric);
                if values.iter().any(|v| v.is_finite()) {
                    put(
                        &format!("{}.asc", metric.name()),
                        esri_ascii_grid(&g, &values).as_bytes(),
                        &mut names,
                    )?;
                }
            }
        }
        if outputs.geojson
            && let Some(json) =
                geojson_contours(&g, &column(Metric::Sel), CONTOUR_STEP_DB, "sel_db")
        {
            put(
                "sel_contours.geojson",
                json.to_string().as_bytes(),
                &mut names,
            )?;
        }
        if outputs.maps_png {
            let mics: Vec<(f64, f64)> = db.microphones.iter().map(|m| (m.x_m, m.y_m)).collect();
            for (metric, file, label) in [
                (Metric::Sel, "sel_map.png", "SEL (dB(A))"),
                (Metric::Lamax, "lamax_map.png", "LAmax (dB(A))"),
            ] {
                let values = column(metric);
                let title = format!("{}: {}", procedure.name, label);
                footprint_map(
                    &staging.join(file),
                    &FootprintMap {
                        title: &title,
                        label,
                        x_m: &xs,
                        y_m: &ys,
                        values: &values,
                        track: &fp.track,
                        microphones: &mics,
                        scale: MapScale::Levels,
                    },
                )?;
                names.push(file.to_string());
            }
        }
    }
    let mut all = names.clone();
    if outputs.summary_json {
        all.push("summary.json".into());
    }
    let summary = footprint_summary(procedure, db, &options.database, fp, flyability, all);
    if outputs.summary_json {
        let text = serde_json::to_string_pretty(&summary)
            .map_err(|e| write_err(Path::new("summary.json"))(std::io::Error::other(e)))?;
        put("summary.json", text.as_bytes(), &mut names)?;
    }
    Ok((names, summary))
}
