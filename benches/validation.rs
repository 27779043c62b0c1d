//! Validation: leave-one-out of the default virtual campaign (200 flyovers x 40
//! microphones), end to end, and where its time goes. Target: `hemiprint validate` <= 30 s
//! on the project's 2-core machine, HTML report included. Results:
//! `benches/README.md`, section "validation".
//!
//! Run: `cargo bench --bench validation`. A timed `main` (`harness = false`), not criterion:
//! one sample takes tens of seconds.
//!
//! 1. The campaign is `HEMIPRINT_VALIDATION_CAMPAIGN`, else `/tmp/default-campaign`; when
//!    that folder has no `campaign.toml` it is generated once with
//!    `target/release/virtual-flight-test tools/virtual-flight-test/specs/default.toml
//!    --out DIR` (build it first: `cargo build --release -p virtual-flight-test`; about
//!    4 minutes).
//! 2. **End to end:** `hemiprint validate DIR --out OUT --quiet` (the release binary this
//!    bench was built with), `HEMIPRINT_VALIDATION_RUNS` times (default 3); wall time of
//!    each run, median, and the load average before and after.
//! 3. **Phases** (one run through the library, each phase timed by itself, all threads):
//!    read, ingest (back-propagation, once), shared parts (whole database assembled and its
//!    directivity indices built, once), folds (per held-out flyover: its predictor from the
//!    parts, its prediction, the comparison), summary (statistics and attribution), report
//!    (figures and HTML). Within the folds, a second single-threaded pass over every
//!    flyover splits the fold's CPU time into key index (`without_flights`) and prediction
//!    (`predict_keyed`).

use hemiprint::campaign::read_campaign;
use hemiprint::database::{IngestOptions, assemble, ingest_flights};
use hemiprint::effects::{EffectList, KeyContext};
use hemiprint::flight::Trajectory;
use hemiprint::footprint::{PredictOptions, PredictorParts, Receiver};
use hemiprint::validation::{
    AttributionOptions, FootprintCore, Grain, LooOptions, run_loo_on_parts, summarise,
};
use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::{Duration, Instant};

fn load_average() -> String {
    std::fs::read_to_string("/proc/loadavg")
        .map(|s| s.split_whitespace().take(3).collect::<Vec<_>>().join(" "))
        .unwrap_or_else(|_| "?".into())
}

/// CPU seconds `(this process, its waited-for children)` from `/proc/self/stat` (user +
/// system; clock ticks of 1/100 s, Linux's `USER_HZ`).
fn cpu_seconds() -> (f64, f64) {
    let stat = std::fs::read_to_string("/proc/self/stat").unwrap_or_default();
    let fields: Vec<f64> = stat
        .rsplit_once(')')
        .map(|(_, rest)| {
            rest.split_whitespace()
                .map(|f| f.parse().unwrap_or(0.0))
                .collect()
        })
        .unwrap_or_default();
    let tick = |i: usize| fields.get(i).copied().unwrap_or(f64::NAN) / 100.0;
    (tick(11) + tick(12), tick(13) + tick(14))
}

fn commit() -> String {
    Command::new("git")
        .args(["rev-parse", "--short", "HEAD"])
        .output()
        .ok()
        .and_then(|o| String::from_utf8(o.stdout).ok())
        .map(|s| s.trim().to_string())
        .unwrap_or_else(|| "?".into())
}

fn campaign_dir() -> PathBuf {
    let dir = std::env::var_os("HEMIPRINT_VALIDATION_CAMPAIGN")
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("/tmp/default-campaign"));
    if !dir.join("campaign.toml").exists() {
        let root = Path::new(env!("CARGO_MANIFEST_DIR"));
        let generator = root.join("target/release/virtual-flight-test");
        let spec = root.join("tools/virtual-flight-test/specs/default.toml");
        eprintln!(
            "generating the default campaign into {} (about 4 minutes)",
            dir.display()
        );
        let status = Command::new(&generator)
            .arg(&spec)
            .arg("--out")
            .arg(&dir)
            .status()
            .unwrap_or_else(|e| {
                panic!(
                    "{}: {e}; build it with `cargo build --release -p virtual-flight-test`",
                    generator.display()
                )
            });
        assert!(status.success(), "virtual-flight-test failed");
    }
    dir
}

fn seconds(d: Duration) -> String {
    format!("{:.2} s", d.as_secs_f64())
}

fn main() {
    // `cargo bench` passes `--bench`; nothing to parse.
    let dir = campaign_dir();
    let runs: usize = std::env::var("HEMIPRINT_VALIDATION_RUNS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(3);
    let out = tempfile::tempdir().expect("temporary folder");
    println!(
        "validation bench, commit {}, campaign {}",
        commit(),
        dir.display()
    );

    // End to end.
    let mut walls = Vec::new();
    for run in 0..runs {
        let before = load_average();
        let cpu_before = cpu_seconds().1;
        let t = Instant::now();
        let o = Command::new(env!("CARGO_BIN_EXE_hemiprint"))
            .arg("validate")
            .arg(&dir)
            .arg("--out")
            .arg(out.path().join(format!("run{run}")))
            .arg("--quiet")
            .output()
            .expect("run hemiprint");
        let wall = t.elapsed();
        assert!(
            o.status.success(),
            "hemiprint validate failed: {}",
            String::from_utf8_lossy(&o.stderr)
        );
        let report = out.path().join(format!("run{run}/report.html"));
        assert!(report.exists(), "no report.html");
        println!(
            "end to end, run {run}: {} wall, {:.1} s CPU (load average {before} -> {})",
            seconds(wall),
            cpu_seconds().1 - cpu_before,
            load_average()
        );
        walls.push(wall);
    }
    walls.sort();
    if let Some(median) = walls.get(walls.len() / 2) {
        println!(
            "end to end: median {} of {runs} runs (min {}, max {})",
            seconds(*median),
            seconds(walls[0]),
            seconds(walls[walls.len() - 1])
        );
    }

    // Phases.
    let load = load_average();
    let mut cpu = vec![cpu_seconds().0];
    let t = Instant::now();
    let campaign = read_campaign(&dir).expect("campaign").campaign;
    let read = t.elapsed();
    cpu.push(cpu_seconds().0);
    let effects = EffectList::seed();
    let ingest = IngestOptions::default();
    let t = Instant::now();
    let parts = ingest_flights(&campaign, &effects, &ingest).expect("ingest");
    let ingested = t.elapsed();
    cpu.push(cpu_seconds().0);
    let t = Instant::now();
    let loo = run_loo_on_parts(
        &campaign,
        &effects,
        &FootprintCore,
        &LooOptions::default(),
        &parts,
    )
    .expect("leave-one-out");
    let folds = t.elapsed();
    cpu.push(cpu_seconds().0);
    let t = Instant::now();
    let summary = summarise(
        &loo,
        &campaign.name,
        Grain::La,
        &AttributionOptions::default(),
        &hemiprint::validation::DiagnosisOptions::default(),
        None,
    )
    .expect("summary");
    let summarised = t.elapsed();
    cpu.push(cpu_seconds().0);
    let t = Instant::now();
    let report_dir = out.path().join("phases");
    std::fs::create_dir_all(&report_dir).expect("report folder");
    hemiprint::report::write_validation_report(&report_dir, &summary, &loo, None).expect("report");
    let reported = t.elapsed();
    cpu.push(cpu_seconds().0);
    let total = read + ingested + folds + summarised + reported;
    let share = |d: Duration| 100.0 * d.as_secs_f64() / total.as_secs_f64();
    println!("phases (load average {load} -> {}):", load_average());
    for (k, (name, d)) in [
        ("read campaign", read),
        ("ingest (back-propagation, once)", ingested),
        ("folds (parts, key index, prediction, comparison)", folds),
        ("summary (statistics, attribution)", summarised),
        ("report (figures, HTML)", reported),
    ]
    .into_iter()
    .enumerate()
    {
        println!(
            "  {name:<50} {:>9} wall {:>5.1} %, {:>6.1} s CPU",
            seconds(d),
            share(d),
            cpu[k + 1] - cpu[k]
        );
    }
    let t = Instant::now();
    let whole = assemble(&campaign, &effects, &ingest, &parts, &[]).expect("assemble");
    let shared = PredictorParts::new(whole);
    println!(
        "  (of the folds: whole database assembled and its directivity indices built once, {})",
        seconds(t.elapsed())
    );

    // The folds' CPU split, one thread: key index vs prediction.
    let receivers: Vec<Receiver> = campaign
        .microphones
        .iter()
        .map(Receiver::from_microphone)
        .collect();
    let options = PredictOptions {
        band_levels: true,
        tabulated_ground: false,
    };
    let (mut key_index, mut predict) = (Duration::ZERO, Duration::ZERO);
    for (f, flight) in campaign.flights.iter().enumerate() {
        let t = Instant::now();
        let predictor = shared.without_flights(&[f as u32]).expect("fold");
        key_index += t.elapsed();
        let trajectory = Trajectory::from_track(&flight.track).expect("track");
        let times = trajectory.emission_times(ingest.emission_step_s);
        let context = KeyContext::of_flight(&campaign, flight);
        let keyed = effects.derive_keys(&context, &trajectory, &times);
        let t = Instant::now();
        let p = rayon::ThreadPoolBuilder::new()
            .num_threads(1)
            .build()
            .expect("pool")
            .install(|| {
                predictor.predict_keyed(
                    &keyed,
                    flight.mass_kg,
                    &flight.atmosphere,
                    &flight.wind,
                    &receivers,
                    &options,
                )
            })
            .expect("prediction");
        predict += t.elapsed();
        std::hint::black_box(p);
    }
    println!(
        "folds, one thread, {} flyovers: predictor of the fold (key index) {}, prediction {}",
        campaign.flights.len(),
        seconds(key_index),
        seconds(predict)
    );
}
