//! The `footprint` command's files: written and parseable (ESRI header, GeoJSON that
//! serde_json parses, summary naming database, effects, procedure and version), and nothing
//! written on bad input.

use crate::util;
use hemiprint::footprint::{GridGeometry, esri_ascii_grid, geojson_contours};
use std::path::Path;

const PROCEDURE: &str = r#"
name = "level flyover 36 m/s at 80 m"
helicopter = "ec135.toml"
mass_kg = 2500.0
emission_step_s = 0.5

[atmosphere]
temperature_c = 10.0
relative_humidity_pct = 70.0
pressure_kpa = 101.325

[[control_points]]
x_m = 0.0
y_m = 1200.0
z_m = 80.0
v_m_s = 36.0

[[control_points]]
x_m = 0.0
y_m = -1200.0
z_m = 80.0
v_m_s = 36.0

[carpet]
kind = "grid"
x_min_m = -500.0
x_max_m = 500.0
nx = 11
y_min_m = -400.0
y_max_m = 400.0
ny = 9
height_m = 1.2
ground = "grass"
"#;

fn setup(dir: &Path) -> std::path::PathBuf {
    std::fs::copy(
        util::root().join("examples/ec135.toml"),
        dir.join("ec135.toml"),
    )
    .unwrap();
    let p = dir.join("flyover.toml");
    std::fs::write(&p, PROCEDURE).unwrap();
    p
}

fn database(dir: &Path) -> std::path::PathBuf {
    let db = dir.join("foreign.hemi");
    let campaign = util::data("foreign-campaign");
    let out = util::hemiprint(
        dir,
        &[
            "ingest",
            campaign.to_str().unwrap(),
            "--out",
            db.to_str().unwrap(),
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    db
}

#[test]
fn footprint_writes_every_output_and_they_parse() {
    let tmp = tempfile::tempdir().unwrap();
    let procedure = setup(tmp.path());
    let db = database(tmp.path());
    let out = tmp.path().join("out");
    let run = footprint(tmp.path(), &procedure, &db, &out);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(
        run.stderr.is_empty() || !String::from_utf8_lossy(&run.stderr).contains("receivers ("),
        "--quiet shows no progress bar"
    );
    for f in [
        "footprint.csv",
        "sel_db.asc",
        "lamax_db.asc",
        "sel_contours.geojson",
        "sel_map.png",
        "lamax_map.png",
        "summary.json",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    // No staging folder left behind.
    assert_eq!(
        std::fs::read_dir(&out)
            .unwrap()
            .filter(|e| {
                e.as_ref()
                    .unwrap()
                    .file_name()
                    .to_string_lossy()
                    .starts_with('.')
            })
            .count(),
        0
    );
    // ESRI ASCII grid: six header lines, then ny rows of nx numbers.
    let asc = std::fs::read_to_string(out.join("sel_db.asc")).unwrap();
    let lines: Vec<&str> = asc.lines().collect();
    let keys: Vec<&str> = lines[..6]
        .iter()
        .map(|l| l.split_whitespace().next().unwrap())
        .collect();
    assert_eq!(
        keys,
        [
            "ncols",
            "nrows",
            "xllcenter",
            "yllcenter",
            "cellsize",
            "NODATA_value"
        ]
    );
    assert_eq!(lines[0], "ncols 11");
    assert_eq!(lines[1], "nrows 9");
    assert_eq!(lines[2], "xllcenter -500");
    assert_eq!(lines[3], "yllcenter -400");
    assert_eq!(lines[4], "cellsize 100");
    assert_eq!(lines.len(), 6 + 9);
    let rows: Vec<Vec<f64>> = lines[6..]
        .iter()
        .map(|l| l.split_whitespace().map(|v| v.parse().unwrap()).collect())
        .collect();
    assert!(rows.iter().all(|r| r.len() == 11));
    // The track runs along x = 0 (column 5): the loudest column of the middle row; the
    // carpet's edges (500 m to the side) are quieter by several dB.
    let mid = &rows[4];
    assert!(mid[5] > mid[0] + 3.0 && mid[5] > mid[10] + 3.0, "{mid:?}");
    // GeoJSON parses, features have levels that are multiples of 5 dB.
    let gj: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("sel_contours.geojson")).unwrap())
            .unwrap();
    assert_eq!(gj["type"], "FeatureCollection");
    let features = gj["features"].as_array().unwrap();
    assert!(!features.is_empty());
    for f in features {
        let level = f["properties"]["level_db"].as_f64().unwrap();
        assert!((level / 5.0 - (level / 5.0).round()).abs() < 1e-12);
        assert_eq!(f["geometry"]["type"], "MultiPolygon");
    }
    // Summary names database, effects, procedure and version.
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(s["procedure"], "level flyover 36 m/s at 80 m");
    // The flyability checks of `fly` ran and passed.
    assert_eq!(s["flyability"]["flyable"], true);
    assert!(s["flyability"]["checked"].as_u64().unwrap() > 100);
    assert!(String::from_utf8_lossy(&run.stdout).contains("flyability and comfort: OK"));
    assert_eq!(s["program_version"], env!("CARGO_PKG_VERSION"));
    assert_eq!(s["database_campaign"], "independent six-flyover campaign");
    assert!(s["database"].as_str().unwrap().ends_with("foreign.hemi"));
    let effects: Vec<&str> = s["effects"]
        .as_array()
        .unwrap()
        .iter()
        .map(|e| e[0].as_str().unwrap())
        .collect();
    assert_eq!(
        effects,
        [
            "spherical-spreading",
            "atmospheric-absorption",
            "ground-reflection",
            "doppler",
            "wind-trim"
        ]
    );
    assert_eq!(s["receivers"], 99);
    // The pooling of hemispheres into emission conditions is recorded: the default cells,
    // and at least one and at most as many conditions as hemispheres.
    assert_eq!(s["condition_pooling"]["alpha_deg"], 1.0);
    assert_eq!(s["condition_pooling"]["per_flight"], true);
    let conditions = s["emission_conditions"].as_u64().unwrap();
    assert!(conditions >= 1 && conditions <= s["database_hemispheres"].as_u64().unwrap());
    // CSV: header + 99 rows, SEL matches the grid's value at the same point.
    let csv = std::fs::read_to_string(out.join("footprint.csv")).unwrap();
    let mut it = csv.lines();
    let header: Vec<&str> = it.next().unwrap().split(',').collect();
    let sel_col = header.iter().position(|h| *h == "sel_db").unwrap();
    let body: Vec<Vec<&str>> = it.map(|l| l.split(',').collect()).collect();
    assert_eq!(body.len(), 99);
    // Row-major from the south: the first row of the CSV is the grid's last text row.
    let first: f64 = body[0][sel_col].parse().unwrap();
    assert!((first - rows[8][0]).abs() < 0.011);
    // The PNG files are PNGs.
    let png = std::fs::read(out.join("sel_map.png")).unwrap();
    assert_eq!(&png[..8], b"\x89PNG\r\n\x1a\n");
}

#[test]
fn missing_database_writes_nothing_and_says_how_to_build_it() {
    let tmp = tempfile::tempdir().unwrap();
    let procedure = setup(tmp.path());
    let out = tmp.path().join("out");
    let run = util::hemiprint(
        tmp.path(),
        &[
            "footprint",
            procedure.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--db",
            "database/default.hemi",
        ],
    );
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("database/default.hemi") && err.contains("hemiprint ingest"),
        "{err}"
    );
    assert!(!out.exists());
}

/// Without `--db`, run from a folder with no database/, the shipped database is found
/// (the source tree's).
#[test]
fn the_shipped_database_is_found_from_any_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let procedure = setup(tmp.path());
    let out = tmp.path().join("out");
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
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(summary.contains("default.hemi"), "the database is recorded");
    assert_eq!(
        hemiprint::app::default_database().canonicalize().unwrap(),
        util::root()
            .join("database/default.hemi")
            .canonicalize()
            .unwrap()
    );
}

#[test]
fn bad_procedure_writes_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    setup(tmp.path());
    let bad = tmp.path().join("bad.toml");
    std::fs::write(
        &bad,
        PROCEDURE.replace("mass_kg = 2500.0", "mass_kg = -5.0"),
    )
    .unwrap();
    let db = tmp.path().join("fake.hemi");
    std::fs::write(&db, b"not a database").unwrap();
    let out = tmp.path().join("out");
    let run = util::hemiprint(
        tmp.path(),
        &[
            "footprint",
            bad.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--db",
            db.to_str().unwrap(),
        ],
    );
    assert!(!run.status.success());
    assert!(!out.exists());
    // A good procedure with a corrupt database also writes nothing.
    let good = tmp.path().join("flyover.toml");
    let run = util::hemiprint(
        tmp.path(),
        &[
            "footprint",
            good.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--db",
            db.to_str().unwrap(),
        ],
    );
    assert!(!run.status.success());
    assert!(!out.exists());
}

#[test]
fn esri_grid_rows_run_north_to_south() {
    let g = GridGeometry {
        x_min_m: 10.0,
        y_min_m: 20.0,
        dx_m: 5.0,
        dy_m: 5.0,
        nx: 3,
        ny: 2,
    };
    let t = esri_ascii_grid(&g, &[1.0, 2.0, 3.0, 4.0, 5.0, f64::NAN]);
    assert_eq!(
        t,
        "ncols 3\nnrows 2\nxllcenter 10\nyllcenter 20\ncellsize 5\nNODATA_value -9999\n4.00 5.00 -9999\n1.00 2.00 3.00\n"
    );
}

#[test]
fn contours_of_a_linear_field_lie_on_its_level_lines() {
    // f(x, y) = x / 10 on x = 0..200 m every 10 m: the 5 dB contour is the line x = 50 m.
    let g = GridGeometry {
        x_min_m: 0.0,
        y_min_m: -50.0,
        dx_m: 10.0,
        dy_m: 10.0,
        nx: 21,
        ny: 11,
    };
    let values: Vec<f64> = (0..g.ny)
        .flat_map(|_| (0..g.nx).map(|i| i as f64))
        .collect();
    let gj = geojson_contours(&g, &values, 5.0, "f").unwrap();
    let f = gj["features"]
        .as_array()
        .unwrap()
        .iter()
        .find(|f| f["properties"]["level_db"] == 5.0)
        .unwrap();
    let ring = f["geometry"]["coordinates"][0][0].as_array().unwrap();
    // Points strictly inside the grid that lie on the low side of the region: x = 50 m.
    let on_line: Vec<f64> = ring
        .iter()
        .map(|p| (p[0].as_f64().unwrap(), p[1].as_f64().unwrap()))
        .filter(|&(x, y)| x < 150.0 && y > -45.0 && y < 45.0)
        .map(|(x, _)| x)
        .collect();
    assert!(!on_line.is_empty());
    for x in on_line {
        assert!((x - 50.0).abs() < 1e-6, "{x}");
    }
}

/// On request the job writes LA(t) of every point and its band spectrum at LAmax; the
/// largest written LA(t) of a point is its LAmax column, and the A-weighted energy sum of
/// its written spectrum is its LAmax (both to the files' 0.01 dB rounding).
#[test]
fn time_histories_and_spectra_are_written_and_agree_with_lamax() {
    use hemiprint::acoustics::bands::{Band, BandGrid};
    use hemiprint::acoustics::weighting::band_a_weighting_db;
    use std::collections::BTreeMap;
    let tmp = tempfile::tempdir().unwrap();
    let procedure = setup(tmp.path());
    let text = std::fs::read_to_string(&procedure).unwrap()
        + "\n[outputs]\nmaps_png = false\ngeojson = false\nascii_grid = false\ntime_histories = true\nspectra = true\n";
    std::fs::write(&procedure, text).unwrap();
    let db = database(tmp.path());
    let out = tmp.path().join("out");
    let run = footprint(tmp.path(), &procedure, &db, &out);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["kernel"], "tabulated");
    let files: Vec<&str> = summary["files"]
        .as_array()
        .unwrap()
        .iter()
        .map(|f| f.as_str().unwrap())
        .collect();
    assert!(files.contains(&"time_histories.csv") && files.contains(&"spectra_at_lamax.csv"));
    let table = |name: &str| -> (Vec<String>, Vec<Vec<String>>) {
        let text = std::fs::read_to_string(out.join(name)).unwrap();
        let mut lines = text.lines();
        let header = lines.next().unwrap().split(',').map(String::from).collect();
        let rows = lines
            .map(|l| l.split(',').map(String::from).collect())
            .collect();
        (header, rows)
    };
    let (fh, footprint) = table("footprint.csv");
    let lamax_col = fh.iter().position(|h| h == "lamax_db").unwrap();
    let lamax: BTreeMap<String, f64> = footprint
        .iter()
        .map(|r| (r[0].clone(), r[lamax_col].parse().unwrap()))
        .collect();
    assert_eq!(lamax.len(), 99);
    // LA(t): every point, times increasing, maximum = LAmax.
    let (th, histories) = table("time_histories.csv");
    assert_eq!(th, ["id", "t_reception_s", "la_db"]);
    let mut by_id: BTreeMap<String, Vec<(f64, f64)>> = BTreeMap::new();
    for r in &histories {
        by_id
            .entry(r[0].clone())
            .or_default()
            .push((r[1].parse().unwrap(), r[2].parse().unwrap_or(f64::NAN)));
    }
    assert_eq!(by_id.len(), 99);
    for (id, h) in &by_id {
        assert!(h.len() > 50, "{id}: {} samples", h.len());
        assert!(
            h.windows(2).all(|w| w[1].0 > w[0].0),
            "{id}: times not increasing"
        );
        let max = h.iter().map(|x| x.1).fold(f64::NAN, f64::max);
        assert!(
            (max - lamax[id]).abs() <= 0.011,
            "{id}: {max} vs {}",
            lamax[id]
        );
    }
    // Spectra at LAmax: LAmax again, and the A-weighted sum of the bands.
    let (sh, spectra) = table("spectra_at_lamax.csv");
    let bands: Vec<Band> = sh[5..]
        .iter()
        .map(|c| {
            let grid = BandGrid::standard_50_to_10k();
            *grid
                .bands()
                .iter()
                .find(|b| b.column_name() == *c)
                .unwrap_or_else(|| panic!("band column {c}"))
        })
        .collect();
    assert_eq!(bands.len(), 24);
    let a = band_a_weighting_db(&BandGrid::standard_50_to_10k());
    assert_eq!(spectra.len(), 99);
    for r in &spectra {
        let l: f64 = r[4].parse().unwrap();
        assert!((l - lamax[&r[0]]).abs() <= 0.011);
        let e: f64 = r[5..]
            .iter()
            .zip(&a)
            .filter_map(|(v, a)| v.parse::<f64>().ok().map(|v| 10f64.powf((v + a) / 10.0)))
            .sum();
        let la = 10.0 * e.log10();
        assert!(
            (la - l).abs() < 0.02,
            "{}: spectrum sums to {la}, LAmax {l}",
            r[0]
        );
    }
}

/// Runs `footprint` of `procedure` on `db` into `out`.
fn footprint(dir: &Path, procedure: &Path, db: &Path, out: &Path) -> std::process::Output {
    util::hemiprint(
        dir,
        &[
            "footprint",
            procedure.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--db",
            db.to_str().unwrap(),
            "--quiet",
        ],
    )
}

#[test]
fn a_rerun_replaces_the_earlier_set_and_removes_stale_staging_folders() {
    let tmp = tempfile::tempdir().unwrap();
    let procedure = setup(tmp.path());
    let db = database(tmp.path());
    let out = tmp.path().join("out");
    let first = footprint(tmp.path(), &procedure, &db, &out);
    assert!(first.status.success());
    assert!(out.join("sel_contours.geojson").is_file());
    // An interrupted run's staging folder (a process id that no longer runs), and a file
    // of the user's own.
    let stale = out.join(".footprint-staging-4294967");
    std::fs::create_dir_all(&stale).unwrap();
    std::fs::write(stale.join("footprint.csv"), "half").unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    // The second run writes no GeoJSON.
    let text = std::fs::read_to_string(&procedure).unwrap() + "\n[outputs]\ngeojson = false\n";
    std::fs::write(&procedure, text).unwrap();
    let second = footprint(tmp.path(), &procedure, &db, &out);
    assert!(
        second.status.success(),
        "{}",
        String::from_utf8_lossy(&second.stderr)
    );
    assert!(
        !out.join("sel_contours.geojson").exists(),
        "stale GeoJSON kept"
    );
    assert!(!stale.exists(), "stale staging folder kept");
    assert!(out.join("sel_map.png").is_file() && out.join("notes.txt").is_file());
}

#[test]
fn an_unusable_out_is_reported_and_nothing_is_left() {
    let tmp = tempfile::tempdir().unwrap();
    let procedure = setup(tmp.path());
    let db = database(tmp.path());
    let file = tmp.path().join("a-file");
    std::fs::write(&file, "x").unwrap();
    let run = footprint(tmp.path(), &procedure, &db, &file.join("out"));
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("a-file/out"), "{stderr}");
    assert_eq!(std::fs::read(&file).unwrap(), b"x");
}

/// A carpet whose outputs cannot fit in memory (5000 x 5000 points, LA(t) of every point) is
/// refused before anything is computed or written, with the estimate and what to change.
#[test]
fn a_carpet_too_large_for_memory_is_refused_before_the_computation() {
    let tmp = tempfile::tempdir().unwrap();
    setup(tmp.path());
    let big = tmp.path().join("big.toml");
    std::fs::write(
        &big,
        PROCEDURE
            .replace("nx = 11", "nx = 5000")
            .replace("ny = 9", "ny = 5000")
            + "\n[outputs]\ntime_histories = true\n",
    )
    .unwrap();
    let out = tmp.path().join("out");
    let db = util::root().join("database/default.hemi");
    let run = footprint(tmp.path(), &big, &db, &out);
    assert!(!run.status.success());
    let err = String::from_utf8_lossy(&run.stderr);
    assert!(
        err.contains("25000000 points")
            && err.contains("GB of memory")
            && err.contains("time_histories = false"),
        "{err}"
    );
    assert!(!out.exists());
}

/// The memory estimate covers the peak resident sizes measured with the example approach
/// (399 instants, 24 bands, the 18 MB shipped database) and, from 10⁵ points on, is not more
/// than twice them.
#[test]
fn the_memory_estimate_covers_measured_peaks() {
    use hemiprint::app::footprint_memory_bytes;
    use hemiprint::flight::Outputs;
    let plain = Outputs::default();
    let histories = Outputs {
        time_histories: true,
        spectra: true,
        ..Outputs::default()
    };
    for (points, outputs, measured) in [
        (2_000, &plain, 207e6),
        (250_000, &plain, 555e6),
        (1_000_000, &plain, 778e6),
        (100_000, &histories, 1.74e9),
    ] {
        let estimate = footprint_memory_bytes(points, 399, 24, 18_025_541, outputs) as f64;
        assert!(
            estimate >= measured && (points < 100_000 || estimate <= 2.0 * measured),
            "{points}: {estimate} vs {measured}"
        );
    }
}
