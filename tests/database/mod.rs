//! The emission database: ingest by back-propagation, the `.hemi` file, `check()`.

use crate::util;
use hemiprint::campaign::read_campaign;
use hemiprint::database::{
    Database, DatabaseFileError, DirectivitySample, FORMAT_VERSION, IngestOptions, MAGIC, assemble,
    decode, encode, ingest, ingest_flights, read_database, write_database,
};
use hemiprint::effects::{EffectList, PropagationSetup};
use hemiprint::propagation::{PathGeometry, Propagator};
use nalgebra::Vector3;
use std::path::Path;
use std::sync::OnceLock;

fn foreign() -> &'static hemiprint::campaign::Campaign {
    static C: OnceLock<hemiprint::campaign::Campaign> = OnceLock::new();
    C.get_or_init(|| {
        read_campaign(&util::data("foreign-campaign"))
            .unwrap()
            .campaign
    })
}

fn foreign_db() -> &'static Database {
    static D: OnceLock<Database> = OnceLock::new();
    D.get_or_init(|| {
        ingest(foreign(), &EffectList::seed(), &IngestOptions::default())
            .unwrap()
            .0
    })
}

/// Measured band levels of a microphone at a reception time, written out independently of
/// the ingest code: the instantaneous energy of the quadratic whose means over a frame and
/// its two neighbours are their Leqs (`e(τ) = E_k − c T²/12 + bτ + cτ²`, `c = Δ²E / 2h²`,
/// `b = (E_{k+1} − E_{k−1}) / 2h`), the quadratics of the two bracketing frames blended
/// linearly; the two frames' energies interpolated linearly where a neighbour is missing
/// (or the quadratic not positive).
fn measured(campaign: &hemiprint::campaign::Campaign, flight: usize, mic: u32, t: f64) -> Vec<f64> {
    let f = &campaign.flights[flight];
    let mut rows: Vec<(f64, usize)> = (0..f.levels.len())
        .filter(|&r| f.levels.mic[r] == mic)
        .map(|r| (f.levels.t_s[r], r))
        .collect();
    rows.sort_by(|a, b| a.0.total_cmp(&b.0));
    let k = rows.iter().position(|(tr, _)| *tr > t).unwrap();
    let ((t0, _), (t1, _)) = (rows[k - 1], rows[k]);
    let w = (t - t0) / (t1 - t0);
    let bg = campaign.background_db;
    let frame = campaign.frame_s;
    let energy = |j: usize, b: usize| -> Option<f64> {
        let l = f.levels.row(rows[j].1)[b] as f64;
        (l > bg).then(|| 10f64.powf(l / 10.0))
    };
    let quadratic = |j: usize, b: usize| -> Option<f64> {
        if j == 0 || j + 1 >= rows.len() {
            return None;
        }
        let h = rows[j].0 - rows[j - 1].0;
        if (rows[j + 1].0 - rows[j].0 - h).abs() > 1e-6 * h || h > 1.5 * frame {
            return None;
        }
        let (em, ec, ep) = (energy(j - 1, b)?, energy(j, b)?, energy(j + 1, b)?);
        let c = (ep - 2.0 * ec + em) / (2.0 * h * h);
        let tau = t - rows[j].0;
        let e = ec - c * frame * frame / 12.0 + (ep - em) / (2.0 * h) * tau + c * tau * tau;
        (e > 0.0).then_some(e)
    };
    (0..campaign.bands.len())
        .map(|b| {
            let (Some(e0), Some(e1)) = (energy(k - 1, b), energy(k, b)) else {
                return f64::NAN;
            };
            let e = match (quadratic(k - 1, b), quadratic(k, b)) {
                (Some(q0), Some(q1)) => (1.0 - w) * q0 + w * q1,
                _ => (1.0 - w) * e0 + w * e1,
            };
            10.0 * e.log10()
        })
        .collect()
}

#[test]
fn back_then_forward_reproduces_every_measured_sample_within_0_05_db() {
    let campaign = foreign();
    let db = foreign_db();
    db.check().unwrap();
    let effects = EffectList::seed();
    let grounds = [200.0, 200_000.0];
    let mut checked = 0usize;
    let mut worst = 0.0f64;
    let propagators: Vec<Propagator> = db
        .flights
        .iter()
        .map(|fl| {
            let setup = PropagationSetup {
                bands: &db.bands,
                atmosphere: &fl.atmosphere,
                wind: &fl.wind,
                flow_resistivities_kpa_s_m2: &grounds,
            };
            effects.propagator(&setup).unwrap()
        })
        .collect();
    for h in &db.hemispheres {
        let fl = &db.flights[h.flight as usize];
        let fi = campaign.flights.iter().position(|f| f.id == fl.id).unwrap();
        let p = &propagators[h.flight as usize];
        for s in h.samples.iter() {
            let mic = &db.microphones[s.mic as usize];
            let path = PathGeometry::new(
                Vector3::from(h.state.position_m),
                Vector3::from(h.state.velocity_m_s),
                mic.position_m(),
                mic.height_m,
                mic.ground.flow_resistivity_kpa_s_m2(),
            );
            let terms = p.terms(&path);
            let stored: Vec<f64> = s.levels_db.iter().map(|&l| l as f64).collect();
            let predicted = p.forward_from_sample(&stored, s.doppler_factor as f64, &terms);
            let meas = measured(campaign, fi, s.mic, s.reception_s);
            for (a, b) in predicted.iter().zip(&meas) {
                assert_eq!(a.is_nan(), b.is_nan(), "no-data must stay no-data");
                if b.is_finite() {
                    worst = worst.max((a - b).abs());
                    checked += 1;
                }
            }
        }
    }
    eprintln!("back-then-forward: {checked} band values, worst {worst:.2e} dB");
    assert!(checked > 100_000, "{checked}");
    assert!(worst < 0.05, "worst back-then-forward error {worst} dB");
}

#[test]
fn background_and_missing_values_are_no_data_never_numbers() {
    let db = foreign_db();
    // Levels at or below the 30 dB background never appear as stored numbers: every stored
    // value is finite or NaN, and NaN occurs (the campaign has values below background).
    let all: Vec<f32> = db
        .hemispheres
        .iter()
        .flat_map(|h| h.samples.iter().flat_map(|s| s.levels_db.iter().copied()))
        .collect();
    assert!(all.iter().any(|l| l.is_nan()));
    assert!(all.iter().all(|l| l.is_nan() || l.is_finite()));
}

#[test]
fn keys_of_level_flights_are_in_the_seed_ranges() {
    let db = foreign_db();
    for h in &db.hemispheres {
        let [alpha, ct, mu] = h.keys;
        assert!((-24.0..=36.0).contains(&alpha), "alpha {alpha}");
        assert!((0.0033..=0.008).contains(&ct), "C_T {ct}");
        assert!((0.07..=0.31).contains(&mu), "mu {mu}");
        // Level flight: the disk tilts into the air, alpha < 0.
        assert!(alpha < 0.0);
        for s in h.samples.iter() {
            assert!(s.theta3_deg >= 0.0 && s.theta3_deg <= 180.0);
        }
    }
}

#[test]
fn leave_one_out_assembly_needs_no_re_reading() {
    let campaign = foreign();
    let effects = EffectList::seed();
    let options = IngestOptions::default();
    let parts = ingest_flights(campaign, &effects, &options).unwrap();
    let full = assemble(campaign, &effects, &options, &parts, &[]).unwrap();
    let without = assemble(campaign, &effects, &options, &parts, &["S003".to_string()]).unwrap();
    let s003 = parts
        .iter()
        .find(|p| p.record.id == "S003")
        .unwrap()
        .hemispheres
        .len();
    assert_eq!(without.hemispheres.len() + s003, full.hemispheres.len());
    assert!(without.flights.iter().all(|f| f.id != "S003"));
    without.check().unwrap();
    // The same as ingesting with --exclude.
    let excluded = ingest(
        campaign,
        &effects,
        &IngestOptions {
            exclude: vec!["S003".into()],
            ..IngestOptions::default()
        },
    )
    .unwrap()
    .0;
    // NaN (no data) is not equal to itself: compare the printed forms.
    assert_eq!(
        format!("{:?}", excluded.hemispheres),
        format!("{:?}", without.hemispheres)
    );
}

fn tiny_db() -> Database {
    let mut db = foreign_db().clone();
    db.hemispheres.truncate(3);
    db
}

#[test]
fn file_round_trips_and_refuses_bad_files() {
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("t.hemi");
    let db = tiny_db();
    write_database(&db, &path).unwrap();
    // NaN (no data) is not equal to itself: compare the encodings.
    assert_eq!(
        encode(&read_database(&path).unwrap()).unwrap(),
        encode(&db).unwrap()
    );
    let bytes = std::fs::read(&path).unwrap();
    let p = Path::new("x.hemi");
    // Truncated.
    assert!(matches!(
        decode(&bytes[..bytes.len() - 10], p),
        Err(DatabaseFileError::Truncated { .. })
    ));
    assert!(matches!(
        decode(&bytes[..15], p),
        Err(DatabaseFileError::Truncated { .. })
    ));
    // Foreign.
    assert!(matches!(
        decode(b"PK\x03\x04 not a database", p),
        Err(DatabaseFileError::Foreign { .. })
    ));
    assert!(matches!(
        decode(b"", p),
        Err(DatabaseFileError::Foreign { .. })
    ));
    // Wrong version.
    let mut v = bytes.clone();
    v[8..12].copy_from_slice(&(FORMAT_VERSION + 1).to_le_bytes());
    assert!(matches!(
        decode(&v, p),
        Err(DatabaseFileError::WrongVersion { found, .. }) if found == FORMAT_VERSION + 1
    ));
    // Corrupted payload byte.
    let mut c = bytes.clone();
    let mid = c.len() / 2;
    c[mid] ^= 0x40;
    assert!(matches!(
        decode(&c, p),
        Err(DatabaseFileError::Corrupted { .. })
    ));
    assert_eq!(&bytes[..8], MAGIC);
    // Errors name the file.
    let e = decode(&c, p).unwrap_err().to_string();
    assert!(e.contains("x.hemi"), "{e}");
}

/// `bytes` (a current file) rewritten as format `version` with its last `drop` payload
/// bytes removed, which must be `dropped`.
fn older_file(bytes: &[u8], version: u32, dropped: &[u8]) -> Vec<u8> {
    let payload = &bytes[24..];
    let (kept, tail) = payload.split_at(payload.len() - dropped.len());
    assert_eq!(tail, dropped, "the appended fields' encoding");
    let mut out = MAGIC.to_vec();
    out.extend_from_slice(&version.to_le_bytes());
    out.extend_from_slice(&(kept.len() as u64).to_le_bytes());
    out.extend_from_slice(&crc32fast::hash(kept).to_le_bytes());
    out.extend_from_slice(kept);
    out
}

#[test]
fn files_of_formats_2_and_3_are_read_as_blending_in_db() {
    // Version 3 lacked the blend record (a dB blend, no candidates), version 2 also the
    // database kind (the seed's): the current encoding of such a database ends with their
    // variant indices and the empty table's length, each the varint 0.
    let db = tiny_db();
    assert_eq!(db.condition_blend, Default::default());
    let bytes = encode(&db).unwrap();
    let p = std::path::Path::new("old.hemi");
    for (version, dropped) in [(3u32, &[0u8, 0][..]), (2, &[0, 0, 0][..])] {
        let back = decode(&older_file(&bytes, version, dropped), p).unwrap();
        // NaN (no data) is not equal to itself: compare the printed forms.
        assert!(
            format!("{back:?}") == format!("{db:?}"),
            "version {version}"
        );
    }
    // A newer blend record is not mistaken for an old file's absence of one.
    let mut energy = db.clone();
    energy.condition_blend.domain = hemiprint::interpolation::BlendDomain::Energy;
    let back = decode(&encode(&energy).unwrap(), p).unwrap();
    assert_eq!(
        back.condition_blend.domain,
        hemiprint::interpolation::BlendDomain::Energy
    );
}

#[test]
fn check_finds_broken_invariants() {
    let mut db = tiny_db();
    db.hemispheres[1].keys[0] = f64::NAN;
    assert_eq!(db.check().unwrap_err().hemisphere, Some(1));
    let mut db = tiny_db();
    db.hemispheres[0].samples_mut()[2].theta3_deg = 190.0;
    assert_eq!(db.check().unwrap_err().sample, Some(2));
    let mut db = tiny_db();
    db.hemispheres[2].samples_mut()[0].levels_db.pop();
    assert!(db.check().is_err());
    let mut db = tiny_db();
    let stray = DirectivitySample {
        mic: 999,
        ..db.hemispheres[0].samples_mut()[0].clone()
    };
    db.hemispheres[0].samples_mut().push(stray);
    assert!(db.check().is_err());
    // A database breaking an invariant is refused when written and when read.
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bad.hemi");
    assert!(write_database(&db, &path).is_err());
    assert!(!path.exists());
    let bytes = encode(&db).unwrap();
    assert!(matches!(
        decode(&bytes, &path),
        Err(DatabaseFileError::Invalid { .. })
    ));
}

#[test]
fn ingest_cli_writes_nothing_for_a_bad_campaign() {
    let dir = tempfile::tempdir().unwrap();
    let campaign = dir.path().join("c");
    copy_dir(&util::data("foreign-campaign"), &campaign);
    let toml = campaign.join("campaign.toml");
    let text = std::fs::read_to_string(&toml).unwrap();
    std::fs::write(
        &toml,
        text.replace("hemiprint-campaign/1", "hemiprint-campaign/9"),
    )
    .unwrap();
    let out = dir.path().join("db.hemi");
    let run = util::hemiprint(
        dir.path(),
        &[
            "ingest",
            campaign.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("campaign.toml"));
    assert!(!out.exists());
    assert_eq!(
        std::fs::read_dir(dir.path()).unwrap().count(),
        1,
        "only the campaign folder"
    );
    // And a good one writes the file, which inspect reads.
    std::fs::write(&toml, text).unwrap();
    let run = util::hemiprint(
        dir.path(),
        &[
            "ingest",
            campaign.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--exclude",
            "S001",
        ],
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let inspect = util::hemiprint(dir.path(), &["inspect", out.to_str().unwrap(), "--json"]);
    let v: serde_json::Value = serde_json::from_slice(&inspect.stdout).unwrap();
    assert_eq!(v["flights"].as_array().unwrap().len(), 5);
    assert_eq!(v["excluded"][0], "S001");
    let bad = util::hemiprint(
        dir.path(),
        &[
            "ingest",
            campaign.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--exclude",
            "NOPE",
        ],
    );
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("NOPE"));
}

/// `ingest` chooses the key metric by cross-validation (the table in `inspect`), keeps a
/// given one, and refuses a bad one with the fix before reading anything.
#[test]
fn ingest_chooses_or_keeps_the_key_metric_and_inspect_shows_it() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("db.hemi");
    let ingest =
        |metric: &str| util::ingest_foreign(dir.path(), &out, &["--quiet", "--key-metric", metric]);
    let inspect = || {
        let run = util::hemiprint(dir.path(), &["inspect", out.to_str().unwrap()]);
        String::from_utf8_lossy(&run.stdout).into_owned()
    };
    let run = ingest("auto");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(String::from_utf8_lossy(&run.stderr).contains("key metric "));
    let text = inspect();
    assert!(text.contains("chosen by leave-one-flyover-out"), "{text}");
    // 11 candidates of the key metric in dB, 16 in the four other domains (the first
    // stage's best and the second stage); one (metric, domain) chosen.
    assert_eq!(text.matches(" pairs)").count(), 27, "{text}");
    assert_eq!(text.matches("<- chosen").count(), 1, "{text}");
    assert!(text.contains("blend across conditions: "), "{text}");
    let run = ingest("wake-angle:2,0.5,1");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = inspect();
    assert!(
        text.contains("key metric: wake-angle:2,0.5,1 (given at ingest)"),
        "{text}"
    );
    std::fs::remove_file(&out).unwrap();
    let bad = ingest("tilt:1,1,1");
    assert!(!bad.status.success());
    let err = String::from_utf8_lossy(&bad.stderr);
    assert!(
        err.contains("tilt:1,1,1") && err.contains("wake-angle:S1,S2,S3"),
        "{err}"
    );
    assert!(!out.exists());
}

/// `inspect --support` prints the support table and the plan; with `--plots` it also draws
/// `support.png`; `--json` carries it under `support`.
#[test]
fn inspect_support_prints_the_plan_and_draws_the_map() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("db.hemi");
    let run = util::ingest_foreign(dir.path(), &out, &["--quiet", "--key-metric", "seed"]);
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let plots = dir.path().join("plots");
    let run = util::hemiprint(
        dir.path(),
        &[
            "inspect",
            out.to_str().unwrap(),
            "--support",
            "--plots",
            plots.to_str().unwrap(),
        ],
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let text = String::from_utf8_lossy(&run.stdout);
    assert!(
        text.contains("support (leave-one-flyover-out at the emission, key metric alpha-tpp:1,1,1"),
        "{text}"
    );
    assert!(text.contains("suggested flights"), "{text}");
    assert!(plots.join("support.png").metadata().unwrap().len() > 10_000);
    let run = util::hemiprint(
        dir.path(),
        &["inspect", out.to_str().unwrap(), "--support", "--json"],
    );
    let v: serde_json::Value = serde_json::from_slice(&run.stdout).unwrap();
    assert_eq!(v["support"]["flights"].as_array().unwrap().len(), 6);
    assert_eq!(v["support"]["directions"].as_array().unwrap().len(), 16);
}

fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for e in std::fs::read_dir(from).unwrap() {
        let e = e.unwrap();
        let target = to.join(e.file_name());
        if e.file_type().unwrap().is_dir() {
            copy_dir(&e.path(), &target);
        } else {
            std::fs::copy(e.path(), target).unwrap();
        }
    }
}

#[test]
fn inspect_plots_write_the_key_coverage_and_a_hemisphere() {
    let dir = tempfile::tempdir().unwrap();
    let db_path = dir.path().join("db.hemi");
    write_database(&tiny_db(), &db_path).unwrap();
    let plots = dir.path().join("plots");
    let run = util::hemiprint(
        dir.path(),
        &[
            "inspect",
            db_path.to_str().unwrap(),
            "--plots",
            plots.to_str().unwrap(),
            "--hemisphere",
            "1",
        ],
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    for name in ["key_coverage.png", "hemisphere_1.png"] {
        let bytes = std::fs::read(plots.join(name)).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{name} is a PNG");
        assert!(bytes.len() > 10_000, "{name} has content");
    }
    // No temporary file is left behind; a hemisphere that does not exist is an error.
    assert_eq!(std::fs::read_dir(&plots).unwrap().count(), 2);
    let bad = util::hemiprint(
        dir.path(),
        &[
            "inspect",
            db_path.to_str().unwrap(),
            "--plots",
            plots.to_str().unwrap(),
            "--hemisphere",
            "99",
        ],
    );
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("99"));
}

#[test]
fn inspect_with_a_hemisphere_that_does_not_exist_leaves_no_folder() {
    let dir = tempfile::tempdir().unwrap();
    let db_path = dir.path().join("db.hemi");
    write_database(&tiny_db(), &db_path).unwrap();
    let plots = dir.path().join("d");
    let run = util::hemiprint(
        dir.path(),
        &[
            "inspect",
            db_path.to_str().unwrap(),
            "--plots",
            plots.to_str().unwrap(),
            "--hemisphere",
            "999999",
        ],
    );
    assert!(!run.status.success());
    assert!(String::from_utf8_lossy(&run.stderr).contains("999999"));
    assert!(!plots.exists(), "the plots folder was left behind");
}

#[test]
fn endless_or_folder_inputs_are_refused_without_reading_them_whole() {
    let dir = tempfile::tempdir().unwrap();
    // /dev/zero as a database: refused after its header.
    let e = read_database(Path::new("/dev/zero")).unwrap_err();
    assert!(e.to_string().contains("not a hemiprint database"), "{e}");
    // A folder as a database says so, not "not found".
    let e = read_database(dir.path()).unwrap_err();
    assert!(e.to_string().contains("is a folder"), "{e}");
    // A header declaring an absurd payload is refused before the payload is read.
    let mut bytes = encode(&tiny_db()).unwrap();
    bytes[12..20].copy_from_slice(&(u64::MAX / 2).to_le_bytes());
    let huge = dir.path().join("huge.hemi");
    std::fs::write(&huge, &bytes).unwrap();
    let e = read_database(&huge).unwrap_err();
    assert!(e.to_string().contains("more than the 4096 MiB"), "{e}");
    // /dev/zero as the summary of `diagnose`.
    let run = util::hemiprint(dir.path(), &["diagnose", "/dev/zero"]);
    assert!(!run.status.success());
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(stderr.contains("larger than 64 MiB"), "{stderr}");
}

#[test]
fn ingest_refuses_a_nan_minimum_elevation_naming_the_option() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("db.hemi");
    let run = util::ingest_foreign(dir.path(), &out, &["--min-elevation", "nan"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(stderr.contains("--min-elevation NaN"), "{stderr}");
    assert!(!stderr.contains("coverage rule"), "{stderr}");
    assert!(!out.exists());
}

#[test]
fn invariant_messages_carry_no_debug_text() {
    let mut db = tiny_db();
    db.hemispheres[1].keys[0] = f64::NAN;
    let msg = db.check().unwrap_err().to_string();
    assert!(msg.contains("at hemisphere 1:"), "{msg}");
    assert!(!msg.contains("Some("), "{msg}");
}

#[test]
fn an_emission_step_of_1e_9_s_is_refused_not_allocated() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("db.hemi");
    let run = util::ingest_foreign(dir.path(), &out, &["--emission-step", "1e-9"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("expected 0.01 <= step <= 60 s"), "{stderr}");
    assert!(!out.exists());
}

/// A database file whose header is right but whose payload claims a string of 7·10¹⁸ bytes
/// (what the `read_database` fuzz target found: patches of the payload's first bytes) is an
/// error naming the file, not an allocation that aborts the process.
#[test]
fn a_corrupted_length_in_a_checksummed_payload_is_an_error_not_an_abort() {
    let bytes = encode(&tiny_db()).unwrap();
    let payload = &bytes[24..];
    let with_header = |payload: &[u8]| {
        let mut out = bytes[..12].to_vec();
        out.extend_from_slice(&(payload.len() as u64).to_le_bytes());
        out.extend_from_slice(&crc32fast::hash(payload).to_le_bytes());
        out.extend_from_slice(payload);
        out
    };
    for patch in [
        &[0x00, 0x00, 0x00, 0x00, 0xfd, 0x00][..],
        &[0x00, 0x00, 0x00, 0x00, 0x00, 0xfd, 0x00],
        &[
            0x00, 0x00, 0x00, 0x00, 0x00, 0xfd, 0x00, 0x00, 0x00, 0x00, 0x30,
        ],
        &[0x00, 0xfd, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0xff, 0x7f],
    ] {
        for at in 0..16 {
            let mut p = payload.to_vec();
            p[at..at + patch.len()].copy_from_slice(patch);
            if let Err(e) = decode(&with_header(&p), Path::new("x.hemi")) {
                assert!(e.to_string().contains("x.hemi"), "{e}");
            }
        }
    }
}
