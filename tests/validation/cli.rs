//! `hemiprint validate` and `hemiprint diagnose` end to end with the footprint prediction
//! core, and the seed tool's back-then-forward check through the whole runner: a flyover
//! predicted from a database that holds its own hemispheres reproduces its measurements.

use crate::util;
use hemiprint::campaign::read_campaign;
use hemiprint::database::{Database, IngestOptions, assemble, ingest_flights};
use hemiprint::effects::EffectList;
use hemiprint::validation::{
    FlyoverPredictor, FlyoverRequest, FootprintCore, Grain, LooOptions, PredictedFlyover,
    error_statistics, run_loo, standard_columns,
};

/// The footprint core on the full database (the held-out flyover put back).
struct WithItself(Database);

impl FlyoverPredictor for WithItself {
    fn predict_flyover(
        &self,
        _: &Database,
        r: &FlyoverRequest,
    ) -> Result<PredictedFlyover, String> {
        FootprintCore.predict_flyover(&self.0, r)
    }
}

#[test]
fn seed_back_then_forward_a_flyover_in_its_own_database_is_reproduced() {
    let c = read_campaign(&util::data("foreign-campaign"))
        .unwrap()
        .campaign;
    let effects = EffectList::seed();
    // Every instant stored (no elevation rule): the check is of the runtime path.
    let options = IngestOptions {
        min_elevation_deg: 0.0,
        ..IngestOptions::default()
    };
    let parts = ingest_flights(&c, &effects, &options).unwrap();
    let full = assemble(&c, &effects, &options, &parts, &[]).unwrap();
    let loo = LooOptions {
        flights: vec!["S001".into(), "S004".into()],
        ..LooOptions::default()
    };
    let r = run_loo(&c, &effects, &WithItself(full), &loo).unwrap();
    // The ideal is 0 dB at every grain; what remains is the interpolation between
    // neighbouring emission instants and directions (0.5 s apart).
    let la: Vec<f64> = r.table.grain(Grain::La).map(|s| s.error_db()).collect();
    let sel: Vec<f64> = r.table.grain(Grain::Sel).map(|s| s.error_db()).collect();
    let (la, sel) = (error_statistics(&la), error_statistics(&sel));
    assert!(
        la.count > 5000 && sel.count == 58,
        "{} {}",
        la.count,
        sel.count
    );
    assert!(la.rms_db < 0.5 && la.mean_db.abs() < 0.2, "LA {la:?}");
    assert!(sel.rms_db < 0.3 && sel.mean_db.abs() < 0.2, "SEL {sel:?}");
}

#[test]
fn validate_writes_summary_and_report_and_diagnose_reads_them() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("v");
    let campaign = util::data("foreign-campaign");
    let o = util::hemiprint(
        dir.path(),
        &[
            "validate",
            campaign.to_str().unwrap(),
            "--out",
            "v",
            "--flights",
            "S002,S005",
            "--quiet",
        ],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["schema"], "hemiprint-validation/1");
    assert_eq!(s["flyovers_validated"], 2);
    // The default pooling of the run is recorded (1 deg, 2e-4, 0.01, within each flyover).
    assert_eq!(s["condition_pooling"]["alpha_deg"], 1.0);
    assert_eq!(s["condition_pooling"]["advance_ratio"], 0.01);
    assert_eq!(s["condition_pooling"]["per_flight"], true);
    let a = s["attribution"].as_array().unwrap();
    // Every variable but the band and the band's atmospheric attenuation, which the LA
    // grain does not have.
    assert_eq!(a.len(), s["attribution"].as_array().unwrap().len());
    assert_eq!(a.len(), standard_columns().len() - 2);
    // The in-sample run beside leave-one-out: each flyover predicted from a database holding
    // it is closer to its measurement (the support error is gone).
    let rows = s["in_sample"]["overall"].as_array().unwrap();
    // SEL, LAmax and LA: the in-sample run keeps no band samples.
    assert_eq!(rows.len(), 3);
    assert_eq!(rows[0]["group"], "sel");
    assert!(
        rows[0]["in_sample"]["rms_db"].as_f64().unwrap()
            < rows[0]["leave_one_out"]["rms_db"].as_f64().unwrap()
    );
    // Two flyovers are too few for the diagnosis (it needs three for its folds).
    assert!(s["diagnosis"].is_null());
    assert!(a.iter().all(|e| e["variable"] != "band"));
    assert!(a.iter().all(|e| e["variable"] != "atmospheric-attenuation"));
    // Best first; the only inversions are the parsimony rule's (a finer variable after the
    // coarser one nested in it, marked as its refinement).
    for w in a.windows(2) {
        assert!(
            w[0]["explained_fraction"].as_f64() >= w[1]["explained_fraction"].as_f64()
                || !w[1]["refinement_of"].is_null()
                || !w[0]["nested_in"].as_array().unwrap().is_empty()
        );
    }
    // SEL per (flyover, microphone): 2 flyovers x 29 microphones.
    assert_eq!(s["statistics"][0]["grain"], "sel");
    assert_eq!(s["statistics"][0]["overall"]["count"], 58);
    assert!(out.join("report.html").is_file() && out.join("figures/sel_maps.png").is_file());
    // The key metric chosen on the whole campaign (11 candidates, the seed first) and the
    // support map of the whole campaign's database (all six flyovers, 16 direction cells),
    // in the summary and the report.
    let selection = s["key_metric"]["selection"].as_array().unwrap();
    assert_eq!(selection.len(), 11);
    assert_eq!(selection[0]["metric"]["coordinate"], "TppAngle");
    assert_eq!(s["support_map"]["flights"].as_array().unwrap().len(), 6);
    assert_eq!(s["support_map"]["directions"].as_array().unwrap().len(), 16);
    assert!(out.join("figures/support.png").is_file());
    let html = std::fs::read_to_string(out.join("report.html")).unwrap();
    assert!(html.contains("Support map: suggested flights") && html.contains("Key metric "));
    let d = util::hemiprint(dir.path(), &["diagnose", "v", "--top", "3"]);
    assert!(d.status.success());
    let text = String::from_utf8_lossy(&d.stdout);
    assert_eq!(
        text.lines()
            .filter(|l| l.trim_start().starts_with(|c: char| c.is_ascii_digit()))
            .count(),
        3
    );
}

/// Runs `hemiprint validate` of the foreign test campaign into `DIR/v`, with `extra`
/// arguments.
fn validate_foreign(dir: &std::path::Path, extra: &[&str]) -> std::process::Output {
    let campaign = util::data("foreign-campaign");
    let mut args = vec!["validate", campaign.to_str().unwrap(), "--out", "v"];
    args.extend_from_slice(extra);
    util::hemiprint(dir, &args)
}

#[test]
fn validate_of_a_bad_campaign_writes_nothing() {
    let dir = tempfile::tempdir().unwrap();
    let o = util::hemiprint(dir.path(), &["validate", "no-such-campaign", "--out", "v"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(!dir.path().join("v").exists());
    let o = validate_foreign(dir.path(), &["--effects", "seed,warp-drive"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("warp-drive"));
    assert!(!dir.path().join("v").exists());
    // A flyover unknown to the campaign fails after the output folder was made: it is
    // removed again.
    let o = validate_foreign(dir.path(), &["--flights", "NOPE"]);
    assert_eq!(o.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&o.stderr).contains("NOPE"));
    assert!(!dir.path().join("v").exists());
}

#[test]
fn a_second_validation_into_the_folder_replaces_the_first_set_of_figures() {
    let dir = tempfile::tempdir().unwrap();
    let figures = dir.path().join("v/figures");
    std::fs::create_dir_all(&figures).unwrap();
    // A figure of an earlier run (another worst flyover), and a file that is not a figure.
    std::fs::write(figures.join("worst_01_OLD.png"), "old").unwrap();
    std::fs::write(figures.join("notes.txt"), "mine").unwrap();
    let o = validate_foreign(
        dir.path(),
        &["--flights", "S002,S005", "--no-in-sample", "--quiet"],
    );
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    assert!(!figures.join("worst_01_OLD.png").exists());
    assert!(figures.join("notes.txt").exists());
    assert!(figures.join("sel_maps.png").exists());
}

#[test]
fn validate_refuses_an_output_folder_that_is_a_file_before_computing() {
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(dir.path().join("v"), "keep").unwrap();
    let o = validate_foreign(dir.path(), &["--quiet"]);
    assert_eq!(o.status.code(), Some(1));
    let err = String::from_utf8_lossy(&o.stderr);
    assert!(err.contains("the output folder is a file"), "{err}");
    // Refused before the leave-one-out run: nothing of it was printed.
    assert!(!String::from_utf8_lossy(&o.stdout).contains("rms"));
    assert_eq!(
        std::fs::read_to_string(dir.path().join("v")).unwrap(),
        "keep"
    );
}
