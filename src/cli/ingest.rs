//! `hemiprint ingest` and `hemiprint inspect`: argument parsing and printing around
//! [`hemiprint::database`].

use anyhow::Context;
use clap::Args;
use hemiprint::campaign::sanity::{
    DEFAULT_MAX_HEIGHT_M, DEFAULT_MAX_JUMP_M, DEFAULT_MAX_SPEED_M_S, DEFAULT_MIN_HEIGHT_M,
};
use hemiprint::campaign::{CampaignRead, TrackLimits, read_campaign_with};
use hemiprint::database::{
    ConditionBlendRecord, Database, IngestOptions, KeyMetric, ingest, read_database, summarise,
    write_database,
};
use hemiprint::effects::EffectList;
use hemiprint::footprint::PredictorParts;
use hemiprint::interpolation::BlendDomain;
use hemiprint::validation::choose_interpolation;
use std::path::PathBuf;

/// Arguments of `hemiprint ingest`.
#[derive(Args, Debug)]
pub struct IngestArgs {
    /// The campaign folder (hemiprint-campaign/1, FORMAT.md).
    pub campaign: PathBuf,
    /// The database file to write (.hemi); written atomically, nothing is written on error.
    #[arg(long)]
    pub out: PathBuf,
    /// Effects of the model: names and presets, comma-separated (default: the seed tool's
    /// physics, `seed`); a leading '-' removes one, e.g. seed,-ground-reflection.
    #[arg(long, default_value = "seed", allow_hyphen_values = true)]
    pub effects: String,
    /// Emission-instant step, s.
    #[arg(long, default_value_t = 0.5)]
    pub emission_step: f64,
    /// Flyover ids to leave out, comma-separated.
    #[arg(long, value_delimiter = ',')]
    pub exclude: Vec<String>,
    /// Minimum number of microphones with data for an emission instant to become a hemisphere.
    #[arg(long, default_value_t = 6)]
    pub min_samples: usize,
    /// Minimum number of bands above the background for a microphone to give a sample.
    #[arg(long, default_value_t = 3)]
    pub min_bands: usize,
    /// Elevation above a microphone's horizon, degrees, that at least --min-samples samples
    /// of an emission instant must reach for it to become a hemisphere.
    #[arg(long, default_value_t = 15.0)]
    pub min_elevation: f64,
    /// The space the key index triangulates the emission keys in: `auto` (chosen by
    /// leave-one-flyover-out at the emission among 11 candidates, THEORY.md section 8 §1),
    /// `seed` (alpha_TPP, C_T, mu each on [-1, 1]), or `alpha-tpp:S1,S2,S3` /
    /// `wake-angle:S1,S2,S3` (first coordinate, factors on the normalised coordinates).
    #[arg(long, default_value = "auto")]
    pub key_metric: KeyMetricChoice,
    /// How predictions blend the emissions of an instant's conditions across key space:
    /// `auto` (chosen with the key metric by the same cross-validation, THEORY.md section 6),
    /// `db` (the seed's), `amplitude`, `energy`, or `ridge:W` (energy on the BVI ridge of
    /// key space, dB `W` degrees of wake angle away from it).
    #[arg(long, default_value = "auto")]
    pub condition_blend: ConditionBlendChoice,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// The track plausibility limits (a flyover breaking one is excluded).
    #[command(flatten)]
    pub track: TrackLimitArgs,
}

/// The `--key-metric` of `ingest` and `validate`: chosen by cross-validation, or given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum KeyMetricChoice {
    /// Chosen by cross-validation ([`choose_key_metric`]).
    Auto,
    /// Given on the command line.
    Given(KeyMetric),
}

impl std::str::FromStr for KeyMetricChoice {
    type Err = hemiprint::database::KeyMetricParseError;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        if text.trim() == "auto" {
            Ok(KeyMetricChoice::Auto)
        } else {
            text.parse().map(KeyMetricChoice::Given)
        }
    }
}

/// The `--condition-blend` of `ingest` and `validate`: chosen by cross-validation, or
/// given.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum ConditionBlendChoice {
    /// Chosen by cross-validation with the key metric.
    Auto,
    /// Given on the command line.
    Given(BlendDomain),
}

impl std::str::FromStr for ConditionBlendChoice {
    type Err = hemiprint::interpolation::BlendDomainParseError;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        if text.trim() == "auto" {
            Ok(ConditionBlendChoice::Auto)
        } else {
            text.parse().map(ConditionBlendChoice::Given)
        }
    }
}

impl ConditionBlendChoice {
    /// The domain to ingest with (dB until `auto` has chosen).
    pub fn ingest_domain(self) -> BlendDomain {
        match self {
            ConditionBlendChoice::Auto => BlendDomain::Decibel,
            ConditionBlendChoice::Given(d) => d,
        }
    }
}

impl KeyMetricChoice {
    /// The metric to ingest with (the seed's until `auto` has chosen).
    pub fn ingest_metric(self) -> KeyMetric {
        match self {
            KeyMetricChoice::Auto => KeyMetric::SEED,
            KeyMetricChoice::Given(m) => m,
        }
    }
}

/// Chooses what `auto` leaves open of `db`'s key metric and blend across conditions (the
/// database holds the given ones) and prints the choice.
pub fn settle_interpolation(
    db: Database,
    metric: KeyMetricChoice,
    blend: ConditionBlendChoice,
    progress: bool,
) -> anyhow::Result<Database> {
    if metric != KeyMetricChoice::Auto && blend != ConditionBlendChoice::Auto {
        return Ok(db);
    }
    let mut parts = PredictorParts::new(db);
    let given_metric = match metric {
        KeyMetricChoice::Auto => None,
        KeyMetricChoice::Given(_) => Some(parts.database().key_metric.metric),
    };
    let given_blend = match blend {
        ConditionBlendChoice::Auto => None,
        ConditionBlendChoice::Given(d) => Some(d),
    };
    let choice = choose_interpolation(&parts, given_metric, given_blend, progress).context(
        if given_metric.is_none() {
            "choosing the key metric"
        } else {
            "choosing the blend across conditions"
        },
    )?;
    let record = &choice.key_metric;
    let score = |m: &KeyMetric| record.selection.iter().find(|s| s.metric == *m);
    if let (Some(chosen), Some(seed)) = (score(&record.metric), score(&KeyMetric::SEED)) {
        eprintln!(
            "key metric {} (leave-one-flyover-out at the emission: SEL {:.2} dB, LAmax {:.2} dB rms; seed {:.2} / {:.2} dB)",
            record.metric,
            chosen.sel_rms_db,
            chosen.lamax_rms_db,
            seed.sel_rms_db,
            seed.lamax_rms_db
        );
    }
    print_blend_choice(&choice.condition_blend, &record.metric);
    parts.set_condition_blend(choice.condition_blend);
    let mut db = parts.into_database();
    db.key_metric = choice.key_metric;
    Ok(db)
}

/// The chosen blend domain and the scores of the other domains in the chosen metric.
fn print_blend_choice(record: &ConditionBlendRecord, metric: &KeyMetric) {
    let scores: Vec<String> = record
        .selection
        .iter()
        .filter(|s| s.metric == *metric)
        .map(|s| {
            format!(
                "{} {:.2} / {:.2} dB",
                s.domain, s.sel_rms_db, s.lamax_rms_db
            )
        })
        .collect();
    if scores.is_empty() {
        return;
    }
    eprintln!(
        "blend across conditions: {} (leave-one-flyover-out at the emission in {metric}, SEL / LAmax rms: {})",
        record.domain,
        scores.join("; ")
    );
}

/// The track plausibility limits of `ingest` and `validate` (docs/ingest.md): a flyover
/// whose track breaks one is excluded, with the reason printed and recorded.
#[derive(Args, Debug, Clone, Copy)]
pub struct TrackLimitArgs {
    /// Lowest rotor-hub height relative to the lowest microphone ground, m.
    #[arg(long, default_value_t = DEFAULT_MIN_HEIGHT_M, allow_hyphen_values = true)]
    pub min_hub_height: f64,
    /// Highest rotor-hub height above the highest microphone ground, m.
    #[arg(long, default_value_t = DEFAULT_MAX_HEIGHT_M)]
    pub max_hub_height: f64,
    /// Highest ground speed in track.csv, m/s.
    #[arg(long, default_value_t = DEFAULT_MAX_SPEED_M_S)]
    pub max_ground_speed: f64,
    /// Tolerated distance between a track step's displacement and the integral of its
    /// velocity columns, m.
    #[arg(long, default_value_t = DEFAULT_MAX_JUMP_M)]
    pub max_jump: f64,
}

impl TrackLimitArgs {
    /// The limits, checked.
    pub fn limits(&self) -> anyhow::Result<TrackLimits> {
        let limits = TrackLimits {
            min_height_m: self.min_hub_height,
            max_height_m: self.max_hub_height,
            max_speed_m_s: self.max_ground_speed,
            max_jump_m: self.max_jump,
        };
        limits.check().map_err(anyhow::Error::msg)?;
        Ok(limits)
    }
}

/// Reads a campaign with the track limits and prints its warnings (not the exclusions,
/// which each command reports in its own way).
pub fn read_checked(
    campaign: &std::path::Path,
    track: &TrackLimitArgs,
) -> anyhow::Result<CampaignRead> {
    let read = read_campaign_with(campaign, &track.limits()?)?;
    for w in &read.warnings {
        eprintln!("warning: {w}");
    }
    Ok(read)
}
/// Runs `hemiprint ingest`.
pub fn run_ingest(args: &IngestArgs) -> anyhow::Result<()> {
    let effects = EffectList::parse(&args.effects)?;
    // Checked here, before the campaign is read: a NaN would silently drop every instant.
    anyhow::ensure!(
        (-90.0..=90.0).contains(&args.min_elevation),
        "--min-elevation {}: expected an elevation angle in -90 ..= 90 degrees",
        args.min_elevation
    );
    let read = read_checked(&args.campaign, &args.track)?;
    for e in &read.excluded {
        eprintln!("warning: {e}");
    }
    // A flyover the track checks excluded is left out already.
    let mut exclude = args.exclude.clone();
    exclude.retain(|id| !read.excluded.iter().any(|e| &e.id == id));
    let options = IngestOptions {
        emission_step_s: args.emission_step,
        min_bands: args.min_bands,
        min_samples: args.min_samples,
        min_elevation_deg: args.min_elevation,
        exclude,
        key_metric: args.key_metric.ingest_metric(),
        condition_blend: args.condition_blend.ingest_domain(),
    };
    // `fit:` effects are fitted on every flyover first; the database stores their slopes.
    let effects = hemiprint::validation::fit::fit_for_database(&read.campaign, &effects, &options)?;
    for info in effects
        .infos()
        .iter()
        .filter(|i| i.name.starts_with("fit:"))
    {
        eprintln!("{}: {}", info.name, info.description);
    }
    let (mut db, uncovered) = ingest(&read.campaign, &effects, &options)?;
    record_exclusions(&mut db, &read);
    for row in uncovered.iter().take(20) {
        eprintln!(
            "warning: flight {} levels.csv line {}: reception time {:.3} s has no emission time on the track; row skipped",
            row.flight, row.line, row.t_s
        );
    }
    if uncovered.len() > 20 {
        eprintln!("warning: ... and {} more such rows", uncovered.len() - 20);
    }
    if !uncovered.is_empty() {
        eprintln!("warning: {} level rows skipped in all", uncovered.len());
    }
    let db = settle_interpolation(db, args.key_metric, args.condition_blend, !args.quiet)?;
    write_database(&db, &args.out).with_context(|| format!("writing {}", args.out.display()))?;
    let samples: usize = db.hemispheres.iter().map(|h| h.samples.len()).sum();
    let left_out = if db.meta.excluded_flights.is_empty() {
        String::new()
    } else {
        format!(" ({} left out)", db.meta.excluded_flights.len())
    };
    println!(
        "wrote {}: {} hemispheres, {} directivity samples from {} flyovers{left_out}; effects {}",
        args.out.display(),
        db.hemispheres.len(),
        samples,
        db.flights.len(),
        EffectList::parse(&args.effects)?.names().join(",")
    );
    Ok(())
}

/// Adds the flyovers the track checks excluded to the database's excluded list, with
/// their reason (`inspect` shows it): `ID (track check: REASON)`.
fn record_exclusions(db: &mut hemiprint::database::Database, read: &CampaignRead) {
    db.meta.excluded_flights.extend(
        read.excluded
            .iter()
            .map(|e| format!("{} (track check: {})", e.id, e.reason())),
    );
}

/// Arguments of `hemiprint inspect`.
#[derive(Args, Debug)]
pub struct InspectArgs {
    /// The database file (.hemi).
    pub database: PathBuf,
    /// Print the summary as JSON.
    #[arg(long)]
    pub json: bool,
    /// Write figures into this folder: key_coverage.png (seed Figs. 4-5),
    /// hemisphere_N.png (the directivity coverage of hemisphere N, see --hemisphere) and,
    /// with --support, support.png (the support map in airspeed and flight-path angle).
    #[arg(long)]
    pub plots: Option<PathBuf>,
    /// Index of the hemisphere drawn by --plots (default: the one with most samples).
    #[arg(long)]
    pub hemisphere: Option<usize>,
    /// Also measure where the database is thin (each flyover held out and interpolated
    /// from the others at the emission) and print the flights that would fill it.
    #[arg(long)]
    pub support: bool,
}

/// Runs `hemiprint inspect`.
pub fn run_inspect(args: &InspectArgs) -> anyhow::Result<()> {
    let db = read_database(&args.database)?;
    let summary = summarise(&db);
    if let Some(dir) = &args.plots {
        let files = hemiprint::app::write_plots(&db, dir, args.hemisphere)?;
        for f in files {
            eprintln!("wrote {}", f.display());
        }
    }
    if args.support && !matches!(db.kind, hemiprint::database::DatabaseKind::Seed) {
        anyhow::bail!(
            "{}: --support holds each flyover out of a database of measured flyovers; a Doc 32 database holds hemispheres, no flyovers",
            args.database.display()
        );
    }
    let support = args
        .support
        .then(|| {
            let metric = db.key_metric.metric;
            hemiprint::validation::support_map(&PredictorParts::new(db), &metric)
        })
        .transpose()
        .context("measuring the support")?;
    if let (Some(map), Some(dir)) = (&support, &args.plots) {
        let file = hemiprint::app::write_support_plot(map, &summary.campaign, dir)?;
        eprintln!("wrote {}", file.display());
    }
    if args.json {
        let mut v = serde_json::to_value(&summary)?;
        if let (Some(map), Some(obj)) = (&support, v.as_object_mut()) {
            obj.insert("support".into(), serde_json::to_value(map)?);
        }
        println!("{}", serde_json::to_string_pretty(&v)?);
    } else {
        print!("{}", summary.to_text());
        if let Some(map) = &support {
            print!("{}", map.to_text());
        }
    }
    Ok(())
}
