//! `footprint` runs the flyability and comfort checks of `fly`: an unflyable procedure is
//! refused with fly's exit code before the database is read, and with `--allow-unflyable`
//! the footprint is computed and the violations recorded in summary.json.

use crate::util;

fn steep_approach() -> std::path::PathBuf {
    util::root().join("examples/steep_approach_vrs.toml")
}

#[test]
fn an_unflyable_procedure_fails_footprint_as_it_fails_fly() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("out");
    let procedure = steep_approach();
    // Run where no database/default.hemi is: the check comes first.
    let run = util::hemiprint(
        tmp.path(),
        &[
            "footprint",
            procedure.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("is not flyable"), "{stderr}");
    assert!(stderr.contains("vortex-ring state from t ="), "{stderr}");
    assert!(stderr.contains("--allow-unflyable"), "{stderr}");
    assert!(!out.exists(), "nothing written");
    let fly = util::hemiprint(
        tmp.path(),
        &[
            "fly",
            procedure.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(fly.status.code(), run.status.code());
}

#[test]
fn allow_unflyable_computes_the_footprint_and_records_the_violations() {
    let tmp = tempfile::tempdir().unwrap();
    let db = tmp.path().join("foreign.hemi");
    let ingest = util::hemiprint(
        tmp.path(),
        &[
            "ingest",
            util::data("foreign-campaign").to_str().unwrap(),
            "--out",
            db.to_str().unwrap(),
        ],
    );
    assert!(ingest.status.success());
    let out = tmp.path().join("out");
    let run = util::hemiprint(
        tmp.path(),
        &[
            "footprint",
            steep_approach().to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--db",
            db.to_str().unwrap(),
            "--quiet",
            "--allow-unflyable",
        ],
    );
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(
        stdout.contains("flyability and comfort: NOT FLYABLE"),
        "{stdout}"
    );
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let f = &s["flyability"];
    assert_eq!(f["flyable"], false);
    assert_eq!(f["allowed_unflyable"], true);
    let kinds: Vec<&str> = f["violations"]
        .as_array()
        .unwrap()
        .iter()
        .map(|v| v["kind"].as_str().unwrap())
        .collect();
    assert!(kinds.contains(&"VortexRingState"), "{kinds:?}");
    assert!(
        s["warnings"]
            .as_array()
            .unwrap()
            .iter()
            .any(|w| w.as_str().unwrap().contains("not flyable")),
        "{s}"
    );
}
