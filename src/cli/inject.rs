//! `hemiprint inject`: argument parsing and printing around [`hemiprint::app::run_inject`].

use super::ingest::{TrackLimitArgs, read_checked};
use clap::Args;
use hemiprint::app::run_inject;
use hemiprint::validation::Injection;
use std::path::PathBuf;

/// Arguments of `hemiprint inject`.
#[derive(Args, Debug)]
pub struct InjectArgs {
    /// The campaign folder (hemiprint-campaign/1, FORMAT.md).
    pub campaign: PathBuf,
    /// The level change, `DRIVER=SIZE_DB[@SHAPE]`: SIZE_DB dB per standard deviation of the
    /// driver over the campaign, in every band. Drivers: temperature, humidity, pressure,
    /// lapse-rate, mass, wind-speed, density-altitude (per flyover), microphone (a seeded
    /// normal deviate per microphone), ground-flight (a seeded normal deviate per flyover at
    /// the microphones of the most populated ground label), wind-along-path, pitch-lag (per
    /// frame). Shapes: all
    /// (default), low-elevation (weight max(0, 1 - elevation / 25 deg)). Example:
    /// lapse-rate=0.8@low-elevation.
    #[arg(long, allow_hyphen_values = true)]
    pub effect: String,
    /// Seed of the microphone driver's deviates.
    #[arg(long, default_value_t = 1)]
    pub seed: u64,
    /// The new campaign folder (must not exist, or be empty).
    #[arg(long)]
    pub out: PathBuf,
    /// The track plausibility limits (a flyover breaking one is left out of the copy).
    #[command(flatten)]
    pub track: TrackLimitArgs,
}

/// Runs `hemiprint inject`.
pub fn run(args: &InjectArgs) -> anyhow::Result<()> {
    let injection = Injection {
        seed: args.seed,
        ..args.effect.parse::<Injection>()?
    };
    let read = read_checked(&args.campaign, &args.track)?;
    for e in &read.excluded {
        eprintln!("warning: {e} (left out of the copy)");
    }
    let report = run_inject(&read.campaign, &injection, &args.out)?;
    println!(
        "injected {} (the driver's mean {:.4}, standard deviation {:.4}) into {} band levels",
        report.injection, report.driver_mean, report.driver_sd, report.levels_changed
    );
    println!(
        "SEL change over {} (flyover, microphone) pairs: rms {:.2} dB, mean {:+.2} dB, largest {:.2} dB",
        report.pairs, report.sel_shift_rms_db, report.sel_shift_mean_db, report.sel_shift_max_db
    );
    println!("wrote {}", args.out.display());
    Ok(())
}
