//! `virtual-flight-test SPEC.toml --out DIR [--threads N]`: writes a campaign.
//!
//! Exit codes: 0 success, 1 any error (bad spec, simulation failure, unwritable output).

use anyhow::Context as _;
use clap::Parser;
use indicatif::{ProgressBar, ProgressStyle};
use std::path::PathBuf;
use std::process::ExitCode;
use virtual_flight_test::spec::CampaignSpec;

/// Generate a hemiprint-campaign/1 campaign from a spec.
#[derive(Parser)]
#[command(version, about)]
struct Args {
    /// The campaign spec (TOML).
    spec: PathBuf,
    /// The output folder (must not exist, or be empty).
    #[arg(long)]
    out: PathBuf,
    /// Worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
}

fn run(args: Args) -> anyhow::Result<()> {
    if let Some(n) = args.threads {
        rayon::ThreadPoolBuilder::new()
            .num_threads(n.max(1))
            .build_global()
            .context("thread pool")?;
    }
    let spec = CampaignSpec::read(&args.spec)?;
    let count = spec.plans().len();
    let bar = ProgressBar::new(count as u64);
    bar.set_style(
        ProgressStyle::with_template(
            "{elapsed_precise} [{bar:40}] {pos}/{len} flyovers, eta {eta}",
        )
        .expect("template")
        .progress_chars("=> "),
    );
    let start = std::time::Instant::now();
    let campaign = virtual_flight_test::generate(&spec, |_| bar.inc(1))?;
    bar.finish();
    let simulated = start.elapsed();
    hemiprint::campaign::write_campaign(&campaign, &args.out)
        .with_context(|| format!("writing {}", args.out.display()))?;
    let rows: usize = campaign.flights.iter().map(|f| f.levels.len()).sum();
    eprintln!(
        "{} flyovers, {} microphones, {} level rows: simulated in {:.1} s, written in {:.1} s",
        campaign.flights.len(),
        campaign.microphones.len(),
        rows,
        simulated.as_secs_f64(),
        (start.elapsed() - simulated).as_secs_f64()
    );
    Ok(())
}

fn main() -> ExitCode {
    match run(Args::parse()) {
        Ok(()) => ExitCode::SUCCESS,
        Err(e) => {
            eprintln!("error: {e:#}");
            ExitCode::FAILURE
        }
    }
}
