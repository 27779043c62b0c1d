//! The sanity rule of `campaign::sanity`: implausible levels and conflicting rows refuse
//! the campaign with file, line, column and value; an identical duplicate row is dropped
//! with a warning; a flyover with an implausible track is excluded with its reason, and
//! `ingest`, `inspect` and `validate` report it; an attitude glitch is repaired with a
//! warning.

use super::{copy_dir, error_after, fixture_copy, foreign_copy_with, replace_once};
use crate::util;
use hemiprint::campaign::{CampaignError, CampaignWarning, read_campaign};
use std::path::Path;

const F001_LEVELS: &str = "flights/F001/levels.csv";
const F001_TRACK: &str = "flights/F001/track.csv";

#[test]
fn a_band_level_of_200_db_is_refused_naming_its_cell() {
    let e = error_after(F001_LEVELS, |t| {
        replace_once(&t, "12.25,M03,53.2,60.0,", "12.25,M03,53.2,200,")
    });
    assert!(matches!(e, CampaignError::Implausible { .. }), "{e:?}");
    let msg = e.to_string();
    assert!(
        msg.contains("flights/F001/levels.csv:4:4 [L50]: 200 dB is not plausible"),
        "{msg}"
    );
    assert!(msg.contains("-20..=160 dB"), "{msg}");
}

#[test]
fn a_band_level_of_1e30_db_is_refused() {
    // 1e30 is a finite f32, so the number check alone let it through.
    let e = error_after(F001_LEVELS, |t| {
        replace_once(&t, "12.75,M01,55.9,", "12.75,M01,1e30,")
    });
    assert!(matches!(e, CampaignError::Implausible { .. }), "{e:?}");
    assert!(e.to_string().contains(":5:3 [L12.5]: 1e30 dB"), "{e}");
}

#[test]
fn a_missing_value_code_below_minus_20_db_is_refused() {
    let e = error_after(F001_LEVELS, |t| replace_once(&t, ",29.5\n", ",-99\n"));
    assert!(matches!(e, CampaignError::Implausible { .. }), "{e:?}");
    assert!(e.to_string().contains("an empty field for a missing value"));
}

#[test]
fn levels_at_the_limits_are_accepted() {
    let (_tmp, dir) = fixture_copy();
    let path = dir.join(F001_LEVELS);
    let text = std::fs::read_to_string(&path).unwrap();
    let text = replace_once(&text, ",29.5\n", ",-20\n");
    let text = replace_once(&text, "12.25,M01,55.5,", "12.25,M01,160,");
    std::fs::write(&path, text).unwrap();
    let r = read_campaign(&dir).unwrap();
    assert_eq!(r.campaign.flights[0].levels.row(0)[0], 160.0);
    assert_eq!(r.campaign.flights[0].levels.row(4)[3], -20.0);
}

#[test]
fn a_conflicting_duplicate_row_is_refused_naming_both_lines() {
    let e = error_after(F001_LEVELS, |t| format!("{t}12.25,M02,54.0,,62.1,57.8\n"));
    match &e {
        CampaignError::ConflictingRow { at, first_line, .. } => {
            assert_eq!(*first_line, 3);
            assert_eq!((at.line, at.column), (Some(8), Some(6)));
            assert_eq!(at.key.as_deref(), Some("L80"));
        }
        _ => panic!("{e:?}"),
    }
    assert!(e.to_string().contains("`57.8` differs"), "{e}");
}

#[test]
fn an_identical_duplicate_row_is_dropped_with_a_warning() {
    let (_tmp, dir) = fixture_copy();
    let path = dir.join(F001_LEVELS);
    let text = std::fs::read_to_string(&path).unwrap();
    // The same time written another way is the same frame.
    std::fs::write(&path, format!("{text}12.250,M02,54.0,,62.1,57.7\n")).unwrap();
    let r = read_campaign(&dir).unwrap();
    assert_eq!(
        r.campaign.flights[0].levels.len(),
        6,
        "the duplicate dropped"
    );
    assert_eq!(r.warnings.len(), 1, "{:?}", r.warnings);
    match &r.warnings[0] {
        CampaignWarning::DuplicateRow { at, first_line } => {
            assert_eq!((at.line, *first_line), (Some(8), 3));
        }
        w => panic!("{w:?}"),
    }
}

#[test]
fn rows_after_a_dropped_duplicate_keep_their_file_lines() {
    let (_tmp, dir) = fixture_copy();
    let path = dir.join(F001_LEVELS);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    // Line 2 written twice: the copy on line 3 is dropped, the next row is on line 4.
    lines.insert(2, lines[1]);
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let r = read_campaign(&dir).unwrap();
    let levels = &r.campaign.flights[0].levels;
    assert_eq!(levels.len(), lines.len() - 2);
    assert_eq!(levels.line_of_row(0), 2);
    for row in 1..levels.len() {
        assert_eq!(levels.line_of_row(row), row + 3);
    }
}

/// The clean fixture with `F001`'s track line `line` (1-based) changed by `edit`; returns
/// the exclusion reason, checking F001 is gone and F002 stays.
fn excluded_after(line: usize, edit: impl Fn(&mut Vec<String>)) -> String {
    let (_tmp, dir) = fixture_copy();
    let path = dir.join(F001_TRACK);
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[line - 1].split(',').map(String::from).collect();
    edit(&mut fields);
    lines[line - 1] = fields.join(",");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let r = read_campaign(&dir).unwrap();
    let ids: Vec<&str> = r.campaign.flights.iter().map(|f| f.id.as_str()).collect();
    assert_eq!(ids, ["F002"], "F001 excluded");
    assert_eq!(r.excluded.len(), 1);
    assert_eq!(r.excluded[0].id, "F001");
    assert_eq!(r.excluded[0].at.line, Some(line));
    r.excluded[0].to_string()
}

#[test]
fn a_hub_50_m_under_the_ground_excludes_the_flyover() {
    let why = excluded_after(3, |f| f[3] = "-50".into());
    assert!(
        why.contains("flyover F001 excluded by the track checks: "),
        "{why}"
    );
    assert!(why.contains("track.csv:3:4 [z_m]: height -50 m"), "{why}");
}

#[test]
fn a_hub_100_km_up_excludes_the_flyover() {
    // Every row: no jump, only the height is wrong.
    let (_tmp, dir) = fixture_copy();
    let path = dir.join(F001_TRACK);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, text.replace(",15", ",10000")).unwrap();
    let r = read_campaign(&dir).unwrap();
    let why = r.excluded[0].to_string();
    assert!(
        why.contains("track.csv:2:4 [z_m]: height 100002 m"),
        "{why}"
    );
}

#[test]
fn a_speed_of_1e6_m_s_excludes_the_flyover() {
    let why = excluded_after(2, |f| f[4] = "1e6".into());
    assert!(
        why.contains(":2:5 [vx_m_s]: ground speed 1000000.0 m/s"),
        "{why}"
    );
}

#[test]
fn a_roll_of_1e6_deg_excludes_the_flyover() {
    let why = excluded_after(4, |f| f[7] = "1e6".into());
    assert!(why.contains(":4:8 [roll_deg]: angle 1000000 deg"), "{why}");
}

#[test]
fn a_1000_km_jump_excludes_the_flyover() {
    let why = excluded_after(4, |f| f[1] = "998000".into());
    assert!(why.contains(":4:2 [x_m]: a move of"), "{why}");
}

#[test]
fn a_campaign_whose_every_track_is_implausible_is_refused() {
    let (_tmp, dir) = fixture_copy();
    for f in ["F001", "F002"] {
        let path = dir.join("flights").join(f).join("track.csv");
        let text = std::fs::read_to_string(&path).unwrap();
        let mut lines: Vec<&str> = text.lines().collect();
        let bad = lines[1].replacen(",0.0,", ",5e6,", 1);
        lines[1] = &bad;
        std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    }
    let e = read_campaign(&dir).unwrap_err();
    assert!(
        matches!(e, CampaignError::AllExcluded { count: 2, .. }),
        "{e:?}"
    );
    assert!(e.to_string().contains("flyover F001 excluded"), "{e}");
}

#[test]
fn the_independent_campaign_passes_every_check() {
    let r = read_campaign(&util::data("foreign-campaign")).unwrap();
    assert!(r.excluded.is_empty(), "{:?}", r.excluded);
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
}

/// A copy of the foreign campaign with S003's track row 10 put 50 m under the ground.
fn foreign_with_bad_s003(dir: &Path) -> std::path::PathBuf {
    let campaign = dir.join("foreign");
    copy_dir(&util::data("foreign-campaign"), &campaign);
    let path = campaign.join("flights/S003/track.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[9].split(',').map(String::from).collect();
    fields[3] = "-50.00".into();
    lines[9] = fields.join(",");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    campaign
}

#[test]
fn a_track_check_names_the_file_line_after_a_blank_line() {
    let tmp = tempfile::tempdir().unwrap();
    let campaign = foreign_with_bad_s003(tmp.path());
    let path = campaign.join("flights/S003/track.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let mut lines: Vec<&str> = text.lines().collect();
    // A blank line before the bad row (line 10) moves it to line 11.
    lines.insert(4, "");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let r = read_campaign(&campaign).unwrap();
    assert_eq!(r.excluded.len(), 1);
    assert_eq!(r.excluded[0].at.line, Some(11), "{:?}", r.excluded[0]);
    assert!(lines[10].contains("-50.00"));
}

#[test]
fn ingest_reports_a_flyover_excluded_and_inspect_shows_why() {
    let tmp = tempfile::tempdir().unwrap();
    let campaign = foreign_with_bad_s003(tmp.path());
    let out = tmp.path().join("db.hemi");
    let run = util::hemiprint(
        tmp.path(),
        &[
            "ingest",
            campaign.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    let stdout = String::from_utf8_lossy(&run.stdout);
    assert!(run.status.success(), "{stderr}");
    assert!(
        stderr.contains("flyover S003 excluded by the track checks"),
        "{stderr}"
    );
    assert!(stdout.contains("from 5 flyovers (1 left out)"), "{stdout}");
    let inspect = util::hemiprint(tmp.path(), &["inspect", out.to_str().unwrap()]);
    let text = String::from_utf8_lossy(&inspect.stdout);
    assert!(
        text.contains("excluded: S003 (track check: ")
            && text.contains("S003/track.csv:10:4 [z_m]: height -50 m"),
        "{text}"
    );
    // Excluding it by hand as well is not an unknown flyover.
    let again = util::hemiprint(
        tmp.path(),
        &[
            "ingest",
            campaign.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--exclude",
            "S003",
        ],
    );
    assert!(
        again.status.success(),
        "{}",
        String::from_utf8_lossy(&again.stderr)
    );
    // A wider floor and jump tolerance take it back (the row 134 m off its neighbours is
    // a jump too).
    let wide = util::hemiprint(
        tmp.path(),
        &[
            "ingest",
            campaign.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--min-hub-height",
            "-60",
            "--max-jump",
            "1000",
        ],
    );
    let stdout = String::from_utf8_lossy(&wide.stdout);
    assert!(stdout.contains("from 6 flyovers;"), "{stdout}");
}

#[test]
fn validate_refuses_a_level_of_1e30_db_and_writes_nothing() {
    let (tmp, campaign, path, text) = foreign_copy_with("flights/S002/levels.csv");
    let mut lines: Vec<String> = text.lines().map(String::from).collect();
    let mut fields: Vec<String> = lines[4].split(',').map(String::from).collect();
    fields[5] = "1e30".into();
    lines[4] = fields.join(",");
    std::fs::write(&path, lines.join("\n") + "\n").unwrap();
    let out = tmp.path().join("val");
    let run = util::hemiprint(
        tmp.path(),
        &[
            "validate",
            campaign.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(!run.status.success());
    assert!(
        stderr.contains("S002/levels.csv:5:6") && stderr.contains("1e30 dB is not plausible"),
        "{stderr}"
    );
    assert!(!out.exists());
}

#[test]
fn validate_lists_a_flyover_excluded_by_the_track_checks_as_skipped() {
    let tmp = tempfile::tempdir().unwrap();
    let campaign = foreign_with_bad_s003(tmp.path());
    let out = tmp.path().join("val");
    let run = util::hemiprint(
        tmp.path(),
        &[
            "validate",
            campaign.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--no-in-sample",
            "--flights",
            "S003,S004,S005",
        ],
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let summary: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("summary.json")).unwrap()).unwrap();
    let skipped = summary["skipped"].as_array().unwrap();
    assert_eq!(skipped.len(), 1, "{skipped:?}");
    assert_eq!(skipped[0]["id"], "S003");
    assert!(
        skipped[0]["reason"]
            .as_str()
            .unwrap()
            .contains("track.csv:10:4 [z_m]"),
        "{skipped:?}"
    );
    assert!(
        stderr.contains("flyover S003 not validated: track check"),
        "{stderr}"
    );
}

#[test]
fn an_attitude_turned_half_a_turn_for_half_a_second_is_repaired_with_a_warning() {
    // The independent writer's fault, put into the foreign campaign's level flight S001:
    // lines 400-404 written with roll 180 deg and pitch theta - 180 deg (the attitude turned
    // half a turn about H3, nose backwards), 1800 deg/s in and out.
    let (_tmp, dir, path, text) = foreign_copy_with("flights/S001/track.csv");
    let edited: Vec<String> = text
        .lines()
        .enumerate()
        .map(|(i, line)| {
            if !(399..=403).contains(&i) {
                return line.to_string();
            }
            let mut cells: Vec<String> = line.split(',').map(str::to_string).collect();
            let pitch: f64 = cells[8].parse().unwrap();
            cells[7] = "180.0".into();
            cells[8] = format!("{}", pitch - 180.0);
            cells.join(",")
        })
        .collect();
    std::fs::write(&path, edited.join("\n") + "\n").unwrap();
    let r = read_campaign(&dir).unwrap();
    let glitches: Vec<&CampaignWarning> = r
        .warnings
        .iter()
        .filter(|w| matches!(w, CampaignWarning::AttitudeGlitch { .. }))
        .collect();
    assert_eq!(glitches.len(), 1, "{:?}", r.warnings);
    let message = glitches[0].to_string();
    assert!(
        message.contains("flights/S001/track.csv:400:8 [roll_deg]")
            && message.contains("lines 400..=404")
            && message.contains("lines 399 and 405"),
        "{message}"
    );
    assert!(r.excluded.is_empty(), "{:?}", r.excluded);
    // The level flight's attitude is constant around the run, so the repair restores it.
    let clean = read_campaign(&util::data("foreign-campaign")).unwrap();
    let (a, b) = (
        &r.campaign.flights[0].track,
        &clean.campaign.flights[0].track,
    );
    for (s, t) in a.iter().zip(b) {
        assert!((s.roll_deg - t.roll_deg).abs() < 1e-9, "{s:?} {t:?}");
        assert!((s.pitch_deg - t.pitch_deg).abs() < 1e-9, "{s:?} {t:?}");
        let dh = (s.heading_deg - t.heading_deg + 180.0).rem_euclid(360.0) - 180.0;
        assert!(dh.abs() < 1e-9, "{s:?} {t:?}");
    }
}
