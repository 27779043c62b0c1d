//! `hemiprint validate` and `hemiprint diagnose`: argument parsing and printing around
//! [`hemiprint::validation`].

use crate::cli::ingest::{ConditionBlendChoice, KeyMetricChoice};
use anyhow::Context;
use clap::Args;
use hemiprint::app::{ValidateOptions, validate};
use hemiprint::database::IngestOptions;
use hemiprint::footprint::ConditionPooling;
use hemiprint::validation::{Grain, LooOptions, SCHEMA};
use std::path::PathBuf;

/// Arguments of `hemiprint validate`.
#[derive(Args, Debug)]
pub struct ValidateArgs {
    /// The campaign folder (hemiprint-campaign/1, FORMAT.md).
    pub campaign: PathBuf,
    /// Output folder (created if missing): summary.json, report.html, figures/.
    #[arg(long)]
    pub out: PathBuf,
    /// Effects of the model validated (names and presets, comma-separated; a leading '-'
    /// removes one, e.g. seed,-ground-reflection).
    #[arg(long, default_value = "seed", allow_hyphen_values = true)]
    pub effects: String,
    /// A second effect list, validated on the same flyovers: the before/after table.
    #[arg(long, allow_hyphen_values = true)]
    pub versus: Option<String>,
    /// The emission method: seed (hemispheres at 1 m keyed by alpha_TPP, C_T, mu) or doc32
    /// (ECAC Doc 32 / NORAH2 hemispheres at 60 m keyed by airspeed and path angle, built
    /// from the other flyovers of each fold; docs/doc32.md).
    #[arg(long, default_value = "seed")]
    pub method: hemiprint::app::ValidationMethod,
    /// A second method validated on the same folds with the same effects: the two methods
    /// side by side in the before/after table.
    #[arg(long)]
    pub versus_method: Option<hemiprint::app::ValidationMethod>,
    /// Flyover ids to validate, comma-separated (default: all).
    #[arg(long, value_delimiter = ',')]
    pub flights: Vec<String>,
    /// Emission-instant step, s.
    #[arg(long, default_value_t = 0.5)]
    pub emission_step: f64,
    /// Grain of the attribution ranking: sel, lamax, la or band.
    #[arg(long, default_value = "la")]
    pub attribution_grain: String,
    /// Cell sizes pooling the database's hemispheres into emission conditions, in physical
    /// key units `ALPHA_DEG,CT,MU` (THEORY.md section 8 §1), or `0` for bit-identical keys
    /// only.
    #[arg(long, default_value = "1,2e-4,0.01")]
    pub pool_cell: String,
    /// Scope of the pooling: `flight` (the instants of one flyover; bit-identical keys of
    /// different flyovers still pool) or `campaign` (across flyovers).
    #[arg(long, default_value = "flight")]
    pub pool_scope: String,
    /// Skip the in-sample run (every flyover also predicted from the database holding it,
    /// reported beside leave-one-out: database support shows as the difference, and the
    /// diagnosis measures support with it).
    #[arg(long)]
    pub no_in_sample: bool,
    /// The space the key index triangulates the emission keys in (as `ingest
    /// --key-metric`): `auto` chooses it by leave-one-flyover-out at the emission before
    /// the leave-one-out run.
    #[arg(long, default_value = "auto")]
    pub key_metric: KeyMetricChoice,
    /// How predictions blend an instant's conditions across key space (as `ingest
    /// --condition-blend`): `auto` chooses it with the key metric (or, the metric given, at
    /// it) by the same cross-validation.
    #[arg(long, default_value = "auto")]
    pub condition_blend: ConditionBlendChoice,
    /// No progress bar.
    #[arg(long)]
    pub quiet: bool,
    /// The track plausibility limits (a flyover breaking one is excluded).
    #[command(flatten)]
    pub track: super::ingest::TrackLimitArgs,
}

/// Parses `--pool-cell`: `0`, or three comma-separated cell sizes (pooling across flyovers;
/// the caller sets the scope).
pub fn pool_cell(text: &str) -> anyhow::Result<ConditionPooling> {
    let sizes: Vec<f64> = text
        .split(',')
        .map(|x| x.trim().parse::<f64>())
        .collect::<Result<_, _>>()
        .with_context(|| format!("--pool-cell {text}: expected numbers"))?;
    let pooling = match sizes[..] {
        [0.0] => ConditionPooling::NONE,
        [alpha_deg, thrust_coefficient, advance_ratio] => ConditionPooling {
            alpha_deg,
            thrust_coefficient,
            advance_ratio,
            per_flight: false,
        },
        _ => anyhow::bail!("--pool-cell {text}: expected 0 or ALPHA_DEG,CT,MU"),
    };
    pooling
        .check()
        .with_context(|| format!("--pool-cell {text}"))?;
    Ok(pooling)
}

/// Arguments of `hemiprint diagnose`.
#[derive(Args, Debug)]
pub struct DiagnoseArgs {
    /// A summary.json written by `hemiprint validate`, or the folder holding it.
    pub summary: PathBuf,
    /// How many variables to print.
    #[arg(long, default_value_t = 10)]
    pub top: usize,
}

fn grain(name: &str) -> anyhow::Result<Grain> {
    Grain::ALL
        .into_iter()
        .find(|g| g.name() == name)
        .with_context(|| format!("--attribution-grain {name}: expected sel, lamax, la or band"))
}

/// Runs `hemiprint validate`.
pub fn run_validate(args: &ValidateArgs) -> anyhow::Result<()> {
    let read = super::ingest::read_checked(&args.campaign, &args.track)?;
    // Flyovers the track checks excluded are reported among the skipped ones.
    let excluded = |id: &String| read.excluded.iter().any(|e| &e.id == id);
    let flights: Vec<String> = args
        .flights
        .iter()
        .filter(|id| !excluded(id))
        .cloned()
        .collect();
    if flights.is_empty() && !args.flights.is_empty() {
        for e in &read.excluded {
            eprintln!("warning: {e}");
        }
        anyhow::bail!(
            "--flights {}: every flyover named was excluded by the track checks (above)",
            args.flights.join(",")
        );
    }
    let options = ValidateOptions {
        effects: args.effects.clone(),
        versus: args.versus.clone(),
        method: args.method,
        versus_method: args.versus_method,
        loo: LooOptions {
            ingest: IngestOptions {
                emission_step_s: args.emission_step,
                key_metric: args.key_metric.ingest_metric(),
                condition_blend: args.condition_blend.ingest_domain(),
                ..IngestOptions::default()
            },
            flights,
            progress: !args.quiet,
            ..LooOptions::default()
        },
        attribution_grain: grain(&args.attribution_grain)?,
        pooling: ConditionPooling {
            per_flight: match args.pool_scope.as_str() {
                "flight" => true,
                "campaign" => false,
                other => anyhow::bail!("--pool-scope {other}: expected flight or campaign"),
            },
            ..pool_cell(&args.pool_cell)?
        },
        in_sample: !args.no_in_sample,
        choose_key_metric: args.key_metric == KeyMetricChoice::Auto,
        choose_condition_blend: args.condition_blend == ConditionBlendChoice::Auto,
        excluded: read
            .excluded
            .iter()
            .map(|e| (e.id.clone(), format!("track check: {}", e.reason())))
            .collect(),
        ..ValidateOptions::default()
    };
    let outcome = validate(&read.campaign, &args.out, &options)?;
    let s = &outcome.summary;
    for g in &s.statistics {
        println!(
            "{:>5}: n = {:>8}  mean {:+.2} dB  rms {:.2} dB  p95 |e| {:.2} dB",
            g.grain.name(),
            g.overall.count,
            g.overall.mean_db,
            g.overall.rms_db,
            g.overall.p95_abs_db
        );
    }
    if let Some(c) = &s.comparison {
        let label = if c.before_method != c.after_method {
            format!("{} -> {}", c.before_method, c.after_method)
        } else {
            c.after_effects.join(",")
        };
        for r in c.overall.iter().chain(&c.per_flight_type) {
            println!(
                "{:>14}: rms {:.2} dB -> {:.2} dB ({label})",
                r.group, r.before.rms_db, r.after.rms_db,
            );
        }
    }
    if let Some(i) = &s.in_sample {
        println!("in-sample (the flyover's own hemispheres in the database) beside leave-one-out:");
        for r in &i.overall {
            println!(
                "{:>5}: rms {:.2} dB leave-one-out, {:.2} dB in-sample",
                r.group, r.leave_one_out.rms_db, r.in_sample.rms_db
            );
        }
    }
    if let Some(d) = s
        .diagnosis
        .as_ref()
        .and_then(|d| serde_json::to_value(d).ok())
    {
        print_diagnosis(&d, 5);
    }
    let entries: Vec<serde_json::Value> = s
        .attribution
        .iter()
        .filter_map(|a| serde_json::to_value(a).ok())
        .collect();
    print_ranking(s.attribution_grain.name(), &entries, 5);
    if let Some(k) = &s.key_metric {
        println!("key metric: {}", k.metric);
    }
    if let Some(b) = &s.condition_blend {
        println!("blend across conditions: {}", b.domain);
    }
    if let Some(map) = &s.support_map {
        println!(
            "support map: median held-out SEL-proxy rms {:.2} dB; {} suggested flights (report.html; `hemiprint inspect --support` on the database)",
            map.median_sel_rms_db,
            map.plan.len()
        );
        for (i, p) in map.plan.iter().take(3).enumerate() {
            println!("  {}. {}", i + 1, p.fly);
        }
    }
    for k in &s.skipped {
        eprintln!("warning: flyover {} not validated: {}", k.id, k.reason);
    }
    for f in &outcome.files {
        println!("wrote {}", f.display());
    }
    Ok(())
}

/// Prints the diagnosis (read as a JSON document, so that `diagnose` reads old and new
/// summaries alike): the support verdict, then the joint ranking of the physical variables.
fn print_diagnosis(d: &serde_json::Value, top: usize) {
    let num = |v: &serde_json::Value| v.as_f64().unwrap_or(f64::NAN);
    println!(
        "diagnosis (SEL, LAmax and LA within {} dB of LAmax; {} flyovers, {} folds):",
        num(&d["peak_window_db"]),
        d["flyovers"],
        d["folds"]
    );
    println!(
        "  support: {}",
        d["support"]["sentence"].as_str().unwrap_or("?")
    );
    // The in-sample regions (support measured directly) when the run made them.
    let regions = if d["support"]["in_sample"].is_object() {
        &d["support"]["in_sample"]
    } else {
        &d["support"]
    };
    for r in regions["key_regions"]
        .as_array()
        .into_iter()
        .flatten()
        .take(2)
    {
        println!(
            "    key region {}: support {:.2} dB rms, mean error {:+.2} dB, {} flyovers -> {}",
            r["label"].as_str().unwrap_or("?"),
            num(&r["rms_db"]),
            num(&r["mean_db"]),
            r["flyovers"],
            r["advice"].as_str().unwrap_or("")
        );
    }
    for r in regions["direction_regions"]
        .as_array()
        .into_iter()
        .flatten()
        .take(2)
    {
        println!(
            "    directions {}: support {:.2} dB rms, mean error {:+.2} dB -> {}",
            r["label"].as_str().unwrap_or("?"),
            num(&r["rms_db"]),
            num(&r["mean_db"]),
            r["advice"].as_str().unwrap_or("")
        );
    }
    println!("  physical variables beyond support (joint model; * significant after Holm):");
    for (k, u) in d["ranking"]
        .as_array()
        .into_iter()
        .flatten()
        .take(top)
        .enumerate()
    {
        println!(
            "  {:>3}. {:<40} {:>5.2} dB rms  p {:.4} (Holm {:.4}){}  {}",
            k + 1,
            u["name"].as_str().unwrap_or("?"),
            num(&u["explained_rms_db"]),
            num(&u["p_value"]),
            num(&u["p_adjusted"]),
            if u["significant"].as_bool() == Some(true) {
                " *"
            } else {
                "  "
            },
            u["note"].as_str().unwrap_or("")
        );
    }
    println!("  verdict: {}", d["verdict"].as_str().unwrap_or("?"));
}

/// Prints the ranking: explained fraction, the rms it explains (dB), the permutation
/// baseline, `*` when significant (fraction, margin and materiality floor) and the effects.
fn print_ranking(grain: &str, entries: &[serde_json::Value], top: usize) {
    println!("attribution ({grain} grain, cross-validated over flyovers; * significant):");
    for (k, a) in entries.iter().take(top).enumerate() {
        let num = |key: &str| a[key].as_f64().unwrap_or(f64::NAN);
        println!(
            "{:>3}. {:<22} {:>7.4} = {:>5.2} dB rms (permutation {:>7.4}){}  {}",
            k + 1,
            a["variable"].as_str().unwrap_or("?"),
            num("explained_fraction"),
            num("explained_rms_db"),
            num("permutation_fraction"),
            if a["significant"].as_bool() == Some(true) {
                " *"
            } else {
                "  "
            },
            a["note"].as_str().unwrap_or("")
        );
    }
}

/// Runs `hemiprint diagnose` (reads the JSON as a document: undefined numbers are
/// `null` there, docs/validation.md).
pub fn run_diagnose(args: &DiagnoseArgs) -> anyhow::Result<()> {
    let path = if args.summary.is_dir() {
        args.summary.join("summary.json")
    } else {
        args.summary.clone()
    };
    let text = hemiprint::io::read_text_capped(&path, hemiprint::io::MAX_TEXT_FILE_BYTES)
        .with_context(|| format!("{}: cannot read the validation summary", path.display()))?;
    let s: serde_json::Value =
        serde_json::from_str(&text).with_context(|| format!("{}: not JSON", path.display()))?;
    anyhow::ensure!(
        s["schema"] == SCHEMA,
        "{}: schema {} (expected {SCHEMA})",
        path.display(),
        s["schema"]
    );
    let entries = s["attribution"].as_array().cloned().unwrap_or_default();
    println!(
        "{} with {}",
        s["campaign"].as_str().unwrap_or("?"),
        s["effects"]
            .as_array()
            .map(|a| a
                .iter()
                .filter_map(|e| e.as_str())
                .collect::<Vec<_>>()
                .join(","))
            .unwrap_or_default()
    );
    if s["diagnosis"].is_object() {
        print_diagnosis(&s["diagnosis"], args.top);
        println!("secondary view, one variable at a time:");
    }
    print_ranking(
        s["attribution_grain"].as_str().unwrap_or("?"),
        &entries,
        args.top,
    );
    if !entries
        .iter()
        .any(|a| a["significant"].as_bool() == Some(true))
    {
        println!("no variable explains a significant share of the residual variance");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pool_cell_parses_none_three_sizes_and_rejects_the_rest() {
        assert_eq!(pool_cell("0").unwrap(), ConditionPooling::NONE);
        assert_eq!(
            pool_cell("1,2e-4,0.01").unwrap(),
            ConditionPooling {
                per_flight: false,
                ..ConditionPooling::DEFAULT
            }
        );
        assert_eq!(
            pool_cell("0.5, 0, 0.02").unwrap(),
            ConditionPooling {
                alpha_deg: 0.5,
                thrust_coefficient: 0.0,
                advance_ratio: 0.02,
                per_flight: false,
            }
        );
        for bad in [
            "",
            "1",
            "1,2",
            "1,2,3,4",
            "x,1,1",
            "-1,2e-4,0.01",
            "inf,0,0",
            "NaN,0,0",
        ] {
            assert!(pool_cell(bad).is_err(), "{bad:?} accepted");
        }
    }
}
