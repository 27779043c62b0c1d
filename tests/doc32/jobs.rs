//! `hemiprint import`, `hemiprint export` and `validate --method doc32` as a user runs them.

use crate::util;
use hemiprint::database::{DatabaseKind, read_database};

#[test]
fn export_then_import_reads_the_hemispheres_back() {
    let dir = tempfile::tempdir().unwrap();
    let db = util::root().join("database/default.hemi");
    let out = dir.path().join("hemispheres");
    util::hemiprint_ok(
        dir.path(),
        &[
            "export",
            db.to_str().unwrap(),
            "--format",
            "doc32",
            "--out",
            out.to_str().unwrap(),
            "--conditions",
            "60:0,40:-6",
            "--mass",
            "2600",
        ],
    );
    assert!(out.join("V60.0_G0.0.csv").is_file() && out.join("V40.0_G-6.0.csv").is_file());
    let report: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("export.json")).unwrap()).unwrap();
    assert_eq!(report["hemispheres"].as_array().unwrap().len(), 2);
    let hemi = dir.path().join("doc32.hemi");
    util::hemiprint_ok(
        dir.path(),
        &[
            "import",
            out.to_str().unwrap(),
            "--format",
            "doc32",
            "--out",
            hemi.to_str().unwrap(),
        ],
    );
    let back = read_database(&hemi).unwrap();
    let DatabaseKind::Doc32(set) = &back.kind else {
        panic!("not a Doc 32 database");
    };
    // File order: names sorted.
    let names: Vec<&str> = set.hemispheres.iter().map(|h| h.name.as_str()).collect();
    assert_eq!(names, ["V40.0_G-6.0", "V60.0_G0.0"]);
    assert_eq!(set.hemispheres[1].airspeed_m_s, 60.0);
    assert_eq!(set.hemispheres[0].path_angle_deg, -6.0);
    assert_eq!(set.hemispheres[0].azimuth_deg.len(), 19);
    assert!(set.hemispheres[1].levels_db.iter().any(|l| l.is_finite()));
    // A footprint from it: the level flyover over its microphones, every point predicted.
    let procedure = util::root().join("examples/level_flyover.toml");
    let fp = dir.path().join("footprint");
    util::hemiprint_ok(
        dir.path(),
        &[
            "footprint",
            procedure.to_str().unwrap(),
            "--db",
            hemi.to_str().unwrap(),
            "--out",
            fp.to_str().unwrap(),
            "--quiet",
        ],
    );
    let csv = std::fs::read_to_string(fp.join("footprint.csv")).unwrap();
    let sel: Vec<f64> = csv
        .lines()
        .skip(1)
        .map(|l| l.split(',').nth(3).unwrap().parse().unwrap())
        .collect();
    assert!(
        !sel.is_empty() && sel.iter().all(|x| (40.0..120.0).contains(x)),
        "{sel:?}"
    );
    // A Doc 32 database exports its own hemispheres again, to the written precision.
    let again = dir.path().join("again");
    util::hemiprint_ok(
        dir.path(),
        &[
            "export",
            hemi.to_str().unwrap(),
            "--format",
            "doc32",
            "--out",
            again.to_str().unwrap(),
        ],
    );
    assert_eq!(
        std::fs::read_to_string(again.join("V60.0_G0.0.csv")).unwrap(),
        std::fs::read_to_string(out.join("V60.0_G0.0.csv")).unwrap()
    );
}

/// Runs `hemiprint import FOLDER --format doc32 --out HEMI` in `dir`, which must fail; its
/// stderr.
fn import_error(dir: &std::path::Path, folder: &std::path::Path, hemi: &std::path::Path) -> String {
    let o = util::hemiprint(
        dir,
        &[
            "import",
            folder.to_str().unwrap(),
            "--format",
            "doc32",
            "--out",
            hemi.to_str().unwrap(),
        ],
    );
    assert!(!o.status.success());
    String::from_utf8_lossy(&o.stderr).into_owned()
}

#[test]
fn a_bad_hemisphere_file_is_named_and_nothing_is_written() {
    let dir = tempfile::tempdir().unwrap();
    let folder = dir.path().join("h");
    std::fs::create_dir(&folder).unwrap();
    std::fs::write(
        folder.join("a.csv"),
        "doc32-hemisphere,1\nairspeed_m_s,40\npath_angle_deg,0\nazimuth_deg,polar_deg,100,125\n0,90,70,71\n0,100,70,x1\n",
    )
    .unwrap();
    let hemi = dir.path().join("out.hemi");
    let err = import_error(dir.path(), &folder, &hemi);
    assert!(err.contains("a.csv:6:4") && err.contains("x1"), "{err}");
    assert!(!hemi.exists());
    // Two files of one condition.
    std::fs::write(
        folder.join("a.csv"),
        "doc32-hemisphere,1\nairspeed_m_s,40\npath_angle_deg,0\nazimuth_deg,polar_deg,100,125\n0,90,70,71\n",
    )
    .unwrap();
    std::fs::copy(folder.join("a.csv"), folder.join("b.csv")).unwrap();
    let err = import_error(dir.path(), &folder, &hemi);
    assert!(err.contains("a.csv and") && err.contains("b.csv"), "{err}");
    assert!(!hemi.exists());
}

#[test]
fn the_two_methods_side_by_side_on_the_same_folds() {
    use hemiprint::app::{ValidateOptions, ValidationMethod, validate};
    use hemiprint::campaign::read_campaign;
    use hemiprint::validation::LooOptions;
    let c = read_campaign(&util::data("foreign-campaign"))
        .unwrap()
        .campaign;
    let options = ValidateOptions {
        versus_method: Some(ValidationMethod::Doc32),
        loo: LooOptions {
            flights: vec!["S001".into(), "S003".into(), "S005".into()],
            ..LooOptions::default()
        },
        choose_key_metric: false,
        in_sample: false,
        ..ValidateOptions::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let outcome = validate(&c, dir.path(), &options).unwrap();
    let comparison = outcome.summary.comparison.expect("a comparison");
    assert_eq!(comparison.before_method, "seed");
    assert_eq!(comparison.after_method, "doc32");
    assert_eq!(comparison.common_flyovers, 3);
    assert_eq!(outcome.summary.method, "seed");
    let sel = comparison
        .overall
        .iter()
        .find(|r| r.group == "sel")
        .unwrap();
    // Both methods predict these level flyovers from the others: finite, different errors.
    assert!(sel.before.rms_db.is_finite() && sel.after.rms_db.is_finite());
    assert!(sel.before.rms_db != sel.after.rms_db);
    assert!(!comparison.per_flight_type_lamax.is_empty());
    // The Doc 32 method alone.
    let alone = ValidateOptions {
        method: ValidationMethod::Doc32,
        versus_method: None,
        ..options
    };
    let outcome = validate(&c, &dir.path().join("alone"), &alone).unwrap();
    assert_eq!(outcome.summary.method, "doc32");
    let sel_alone = &outcome.summary.statistics[0].overall;
    assert!((sel_alone.rms_db - sel.after.rms_db).abs() < 1e-9);
}

/// Export then import reproduces a footprint within the grid's interpolation error: the
/// shipped database's level flyover at 60 m/s, 150 m, ICAO atmosphere (the export's own
/// flight state), exported on a 2° grid; at the points whose exposure is covered (less than
/// 10 % from extrapolated directions) the SEL is the same within 0.05 dB (measured 0.004 dB
/// rms on a 61 x 41 grid, THEORY.md section 14 §4).
#[test]
fn a_footprint_survives_export_and_import() {
    let dir = tempfile::tempdir().unwrap();
    let helicopter = util::root().join("examples/ec135.toml");
    let procedure = dir.path().join("level.toml");
    std::fs::write(
        &procedure,
        format!(
            r#"name = "level 60 m/s at 150 m"
helicopter = "{}"
mass_kg = 2600.0
emission_step_s = 0.5

[atmosphere]
temperature_c = 25.0
relative_humidity_pct = 70.0
pressure_kpa = 101.325

[[control_points]]
x_m = -2000.0
y_m = 0.0
z_m = 150.0
v_m_s = 60.0

[[control_points]]
x_m = 2000.0
y_m = 0.0
z_m = 150.0
v_m_s = 60.0

[carpet]
kind = "grid"
x_min_m = -600.0
x_max_m = 600.0
nx = 7
y_min_m = -300.0
y_max_m = 0.0
ny = 4
height_m = 1.2
ground = "grass"

[outputs]
maps_png = false
geojson = false
"#,
            helicopter.display()
        ),
    )
    .unwrap();
    let db = util::root().join("database/default.hemi");
    let run = |args: &[&str]| {
        util::hemiprint_ok(dir.path(), args);
    };
    let p = |x: &std::path::Path| x.to_str().unwrap().to_string();
    let (folder, hemi) = (dir.path().join("h"), dir.path().join("h.hemi"));
    run(&[
        "export",
        &p(&db),
        "--format",
        "doc32",
        "--out",
        &p(&folder),
        "--conditions",
        "60:0",
        "--mass",
        "2600",
        "--step-deg",
        "2",
    ]);
    run(&[
        "import",
        &p(&folder),
        "--format",
        "doc32",
        "--out",
        &p(&hemi),
    ]);
    let (a, b) = (dir.path().join("a"), dir.path().join("b"));
    run(&[
        "footprint",
        &p(&procedure),
        "--db",
        &p(&db),
        "--out",
        &p(&a),
        "--quiet",
    ]);
    run(&[
        "footprint",
        &p(&procedure),
        "--db",
        &p(&hemi),
        "--out",
        &p(&b),
        "--quiet",
    ]);
    let rows = |dir: &std::path::Path| -> Vec<Vec<String>> {
        std::fs::read_to_string(dir.join("footprint.csv"))
            .unwrap()
            .lines()
            .skip(1)
            .map(|l| l.split(',').map(str::to_string).collect())
            .collect()
    };
    let (ra, rb) = (rows(&a), rows(&b));
    assert_eq!(ra.len(), 28);
    let mut compared = 0;
    for (x, y) in ra.iter().zip(&rb) {
        let outside = |r: &Vec<String>| r[10].parse::<f64>().unwrap();
        if outside(x) >= 0.1 || outside(y) >= 0.1 {
            continue;
        }
        let (sa, sb) = (x[3].parse::<f64>().unwrap(), y[3].parse::<f64>().unwrap());
        assert!((sa - sb).abs() <= 0.05, "{}: SEL {sa} vs {sb}", x[0]);
        compared += 1;
    }
    assert!(compared >= 10, "{compared} covered points");
}
