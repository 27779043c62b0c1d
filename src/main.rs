//! The `hemiprint` command line: a thin front over the library.
//!
//! Exit codes: 0 success, 1 an error (printed on stderr), 2 a usage error (clap),
//! 3 a procedure that fails the flyability or comfort checks (`fly` or `footprint` without
//! `--allow-unflyable`; the violations are printed on stderr, nothing is written).

mod cli;

use cli::{
    doc32 as doc32_cli, ingest as ingest_cli, inject as inject_cli, propagate,
    validate as validate_cli,
};

use clap::{Parser, Subcommand};
use hemiprint::acoustics::bands::{Band, FIRST_INDEX, LAST_INDEX};
use std::path::PathBuf;
use std::process::ExitCode;

/// Helicopter ground-noise footprints from a database of measured emission hemispheres.
#[derive(Parser)]
#[command(name = "hemiprint", version, about)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List the IEC 61260-1 one-third-octave bands: nominal, exact mid-band and edge
    /// frequencies in Hz, and the levels.csv column name.
    Bands,
    /// Propagation calculator: the per-band terms (spreading, absorption, ground, Doppler)
    /// between a source at 1 m and one microphone, and the received spectrum.
    Propagate(Box<propagate::PropagateArgs>),
    /// Build an emission database from a campaign: back-propagate every emission instant of
    /// every flyover onto a 1 m hemisphere keyed by (alpha_TPP, C_T, mu).
    Ingest(Box<ingest_cli::IngestArgs>),
    /// Summarise a database: counts, key ranges, effects, hemispheres per flyover.
    Inspect(ingest_cli::InspectArgs),
    /// Build a database from hemispheres of another tool: ECAC Doc 32 / NORAH2 hemispheres
    /// keyed by airspeed and path angle (docs/doc32.md); footprints then use the Doc 32
    /// condition interpolation and gap fill.
    Import(Box<doc32_cli::ImportArgs>),
    /// Write a database's emission as hemispheres for another tool: Doc 32 hemispheres at
    /// 60 m on the 10 deg grid for steady conditions (docs/doc32.md).
    Export(Box<doc32_cli::ExportArgs>),
    /// Footprint of a procedure: interpolate the database's emission along the procedure's
    /// trajectory, propagate it to every carpet point, write footprint.csv, ESRI ASCII
    /// grids, SEL contours (GeoJSON), SEL/LAmax maps and summary.json (docs/footprint.md).
    Footprint {
        /// The procedure file (TOML, see docs/procedure.md).
        procedure: PathBuf,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// The database (default: $HEMIPRINT_DATABASE, else database/default.hemi in the
        /// current folder, else the one shipped with this hemiprint's source tree).
        #[arg(long)]
        db: Option<PathBuf>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
        /// The exact per-path predictor instead of the tabulated carpet kernel (slow;
        /// docs/footprint.md).
        #[arg(long)]
        exact: bool,
        /// Compute the footprint even if the procedure fails a flyability or comfort check
        /// (as `fly`; the violations are recorded in summary.json).
        #[arg(long)]
        allow_unflyable: bool,
    },
    /// Leave-one-out validation: predict every flyover of a campaign from a database built
    /// without it, compare with its measurements, attribute the residuals; writes
    /// summary.json (docs/validation.md) and report.html with its figures.
    Validate(Box<validate_cli::ValidateArgs>),
    /// Print the attribution ranking of a validation: which variables explain the
    /// residuals and which effects of the catalog act through them.
    Diagnose(validate_cli::DiagnoseArgs),
    /// Copy a campaign with a known level change added to its measured levels (a driver
    /// such as the temperature or the microphone, a size in dB, a shape), to see what the
    /// diagnosis finds of an effect of that size and kind on this campaign
    /// (docs/validation.md).
    Inject(Box<inject_cli::InjectArgs>),
    /// Optimise a procedure: move the control points its [optimise] table frees, within
    /// their bounds and under flyability, comfort and the table's constraints, to lower its
    /// noise objective; writes optimised.toml, maps and figures before and after, and
    /// summary.json (docs/optimise.md).
    Optimise {
        /// The procedure file with an [optimise] table.
        procedure: PathBuf,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// The database (default as for `footprint`).
        #[arg(long)]
        db: Option<PathBuf>,
        /// Objective evaluations (default: the table's `budget`, else 600).
        #[arg(long)]
        budget: Option<usize>,
        /// Seed of the search (default: the table's `seed`, else 1).
        #[arg(long)]
        seed: Option<u64>,
        /// No progress bar.
        #[arg(long)]
        quiet: bool,
    },
    /// Fly a procedure: build its trajectory, trim it into emission parameters, check
    /// flyability and comfort, write emission.csv and the trajectory, emission-parameter and
    /// vortex-ring-state figures.
    Fly {
        /// The procedure file (TOML, see docs/procedure.md).
        procedure: PathBuf,
        /// Output folder (created if missing).
        #[arg(long)]
        out: PathBuf,
        /// Also write emission.json.
        #[arg(long)]
        json: bool,
        /// Write the outputs even if the procedure fails a flyability or comfort check.
        #[arg(long)]
        allow_unflyable: bool,
    },
}

/// Exit code of an unflyable procedure.
const EXIT_UNFLYABLE: u8 = 3;

fn run(cli: Cli) -> anyhow::Result<ExitCode> {
    match cli.command {
        Command::Fly {
            procedure,
            out,
            json,
            allow_unflyable,
        } => {
            let options = hemiprint::app::FlyOptions {
                json,
                allow_unflyable,
            };
            match hemiprint::app::fly(&procedure, &out, options) {
                Ok(outcome) => {
                    print!("{}", outcome.summary);
                    for f in &outcome.files {
                        println!("wrote {}", f.display());
                    }
                    Ok(ExitCode::SUCCESS)
                }
                Err(e @ hemiprint::app::FlyError::Unflyable { .. }) => {
                    eprintln!("error: {e}");
                    eprintln!("nothing written; use --allow-unflyable to compute anyway");
                    Ok(ExitCode::from(EXIT_UNFLYABLE))
                }
                Err(e) => Err(e.into()),
            }
        }
        Command::Footprint {
            procedure,
            out,
            db,
            quiet,
            exact,
            allow_unflyable,
        } => {
            let options = hemiprint::app::FootprintOptions {
                database: db.unwrap_or_else(hemiprint::app::default_database),
                quiet,
                exact,
                allow_unflyable,
            };
            let outcome = match hemiprint::app::run_footprint(&procedure, &out, &options) {
                Ok(outcome) => outcome,
                Err(e @ hemiprint::app::FootprintJobError::Unflyable { .. }) => {
                    eprintln!("error: {e}");
                    eprintln!("nothing written; use --allow-unflyable to compute anyway");
                    return Ok(ExitCode::from(EXIT_UNFLYABLE));
                }
                Err(e) => return Err(e.into()),
            };
            let s = &outcome.summary;
            print!("{}", s.flyability.to_text());
            println!(
                "{}: {} emission instants, {} receivers; max SEL {:.1} dB(A), max LAmax {:.1} dB(A)",
                s.procedure, s.emission_instants, s.receivers, s.max_sel_db, s.max_lamax_db
            );
            for w in &s.warnings {
                eprintln!("warning: {w}");
            }
            for f in &outcome.files {
                println!("wrote {}", f.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Optimise {
            procedure,
            out,
            db,
            budget,
            seed,
            quiet,
        } => {
            let options = hemiprint::app::OptimiseOptions {
                database: db.unwrap_or_else(hemiprint::app::default_database),
                budget,
                seed,
                quiet,
            };
            let outcome = hemiprint::app::run_optimise(&procedure, &out, &options)?;
            let s = &outcome.summary;
            println!(
                "{}: {} evaluations ({} feasible), seed {}; {}",
                s.procedure,
                s.evaluations,
                s.feasible_evaluations,
                s.seed,
                s.stopped_because.join("; ")
            );
            if !s.feasible_before {
                println!(
                    "  the procedure as given breaks a constraint ({}): the optimum is the best candidate that meets them all",
                    s.margins_before
                        .broken(s.max_extrapolation_share)
                        .join("; ")
                );
            }
            for o in &s.objectives {
                println!(
                    "  {}: {:.6} -> {:.6} ({:+.1} %)",
                    o.description,
                    o.before,
                    o.after,
                    100.0 * o.relative_change
                );
                if let Some([b, a]) = o.mean_level_db {
                    println!("    population-weighted mean level {b:.2} -> {a:.2} dB(A)");
                }
            }
            for a in s.areas_above.iter().filter(|a| a.before_km2 > 0.0) {
                println!(
                    "  area at or above {} dB(A) {}: {:.3} -> {:.3} km²",
                    a.threshold_db, a.metric, a.before_km2, a.after_km2
                );
            }
            let m = &s.margins_after;
            println!(
                "  extrapolation share of the objective's exposure: keys {:.3}, directions {:.3} (limit {:.2})",
                m.key_extrapolation_share.unwrap_or(0.0),
                m.direction_extrapolation_share.unwrap_or(0.0),
                s.max_extrapolation_share
            );
            for f in &outcome.files {
                println!("wrote {}", f.display());
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Validate(args) => validate_cli::run_validate(&args).map(|()| ExitCode::SUCCESS),
        Command::Diagnose(args) => validate_cli::run_diagnose(&args).map(|()| ExitCode::SUCCESS),
        Command::Bands => {
            println!("nominal_hz,exact_mid_hz,lower_edge_hz,upper_edge_hz,column");
            for band in (FIRST_INDEX..=LAST_INDEX).filter_map(Band::from_index) {
                println!(
                    "{},{:.4},{:.4},{:.4},{}",
                    band.nominal_label(),
                    band.exact_mid_hz(),
                    band.lower_edge_hz(),
                    band.upper_edge_hz(),
                    band.column_name()
                );
            }
            Ok(ExitCode::SUCCESS)
        }
        Command::Inject(args) => inject_cli::run(&args).map(|()| ExitCode::SUCCESS),
        Command::Propagate(args) => propagate::run(&args).map(|()| ExitCode::SUCCESS),
        Command::Ingest(args) => ingest_cli::run_ingest(&args).map(|()| ExitCode::SUCCESS),
        Command::Inspect(args) => ingest_cli::run_inspect(&args).map(|()| ExitCode::SUCCESS),
        Command::Import(args) => doc32_cli::import(&args).map(|()| ExitCode::SUCCESS),
        Command::Export(args) => doc32_cli::export(&args).map(|()| ExitCode::SUCCESS),
    }
}

/// The error and its causes on one line, each cause once: a library error that already
/// quotes its source (`FILE: cannot read ...: No such file`) is not followed by it again.
fn message(e: &anyhow::Error) -> String {
    let mut text = e.to_string();
    for cause in e.chain().skip(1) {
        let cause = cause.to_string();
        if !text.contains(&cause) {
            text.push_str(": ");
            text.push_str(&cause);
        }
    }
    text
}

fn main() -> ExitCode {
    match run(Cli::parse()) {
        Ok(code) => code,
        Err(e) => {
            eprintln!("error: {}", message(&e));
            ExitCode::FAILURE
        }
    }
}
