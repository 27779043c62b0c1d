//! Test harness: temporary directories, paths to shared test data, the CLI wrapper.
#![allow(dead_code)]

use std::path::{Path, PathBuf};
use std::process::{Command, Output};

/// The crate root.
pub fn root() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// A file under `tests/data/`.
pub fn data(name: &str) -> PathBuf {
    root().join("tests").join("data").join(name)
}

/// Runs the `hemiprint` binary with `args` in `dir`.
pub fn hemiprint(dir: &Path, args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_hemiprint"))
        .args(args)
        .current_dir(dir)
        .output()
        .expect("run hemiprint")
}

/// [`hemiprint`], which must succeed (its stderr in the failure message).
pub fn hemiprint_ok(dir: &Path, args: &[&str]) -> Output {
    let o = hemiprint(dir, args);
    assert!(
        o.status.success(),
        "hemiprint {args:?}: {}",
        String::from_utf8_lossy(&o.stderr)
    );
    o
}

/// Runs `hemiprint ingest` of the foreign test campaign into `out`, in `dir`, with `extra`
/// arguments after `--out`.
pub fn ingest_foreign(dir: &Path, out: &Path, extra: &[&str]) -> Output {
    let campaign = data("foreign-campaign");
    let mut args = vec![
        "ingest",
        campaign.to_str().expect("utf-8 path"),
        "--out",
        out.to_str().expect("utf-8 path"),
    ];
    args.extend_from_slice(extra);
    hemiprint(dir, &args)
}

/// The foreign test campaign ingested with the seed effects (in memory); with `twins`,
/// every flyover is flown twice (a copy `ID-twin` of each, bit for bit the same).
pub fn foreign_database(twins: bool) -> hemiprint::database::Database {
    let mut c = hemiprint::campaign::read_campaign(&data("foreign-campaign"))
        .expect("foreign campaign")
        .campaign;
    if twins {
        let copies: Vec<_> = c
            .flights
            .iter()
            .map(|f| {
                let mut twin = f.clone();
                twin.id = format!("{}-twin", f.id);
                twin
            })
            .collect();
        c.flights.extend(copies);
    }
    let effects = hemiprint::effects::EffectList::parse("seed").expect("seed effects");
    hemiprint::database::ingest(&c, &effects, &hemiprint::database::IngestOptions::default())
        .expect("ingest")
        .0
}

/// Reads a CSV file under `tests/data/` whose first lines starting with `#` are provenance
/// comments; returns the header and rows as strings.
pub fn read_reference_csv(name: &str) -> (Vec<String>, Vec<Vec<String>>) {
    let text = std::fs::read_to_string(data(name)).expect("reference data file");
    let mut lines = text
        .lines()
        .filter(|l| !l.starts_with('#') && !l.trim().is_empty());
    let header: Vec<String> = lines
        .next()
        .expect("header")
        .split(',')
        .map(|s| s.trim().to_string())
        .collect();
    let rows = lines
        .map(|l| l.split(',').map(|s| s.trim().to_string()).collect())
        .collect();
    (header, rows)
}
