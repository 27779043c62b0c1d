//! The campaign reader and writer (FORMAT.md `hemiprint-campaign/1`).
//!
//! Fixtures: `tests/data/campaigns/clean/` (hand-written, 2 flights, 3 microphones, bands
//! 12.5, 50, 63, 80 Hz) and `tests/data/foreign-campaign/` (written by an independent
//! program, see its README). Bad-input tests copy the clean fixture into a temporary folder
//! and change one thing.

mod errors;
mod mutation;
mod roundtrip;
mod sanity;

use crate::util;
use hemiprint::campaign::{CampaignError, CampaignRead, CampaignWarning, read_campaign};
use hemiprint::domain::Ground;
use std::path::{Path, PathBuf};

/// The clean fixture folder.
pub fn clean_fixture() -> PathBuf {
    util::data("campaigns/clean")
}

/// Copies folder `from` into `to` (created).
pub fn copy_dir(from: &Path, to: &Path) {
    std::fs::create_dir_all(to).unwrap();
    for entry in std::fs::read_dir(from).unwrap() {
        let entry = entry.unwrap();
        let target = to.join(entry.file_name());
        if entry.file_type().unwrap().is_dir() {
            copy_dir(&entry.path(), &target);
        } else {
            std::fs::copy(entry.path(), &target).unwrap();
        }
    }
}

/// A temporary copy of the clean fixture; the campaign is at `.path().join("c")`.
pub fn fixture_copy() -> (tempfile::TempDir, PathBuf) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("c");
    copy_dir(&clean_fixture(), &dir);
    (tmp, dir)
}

/// A temporary copy of the foreign campaign of `tests/data`, with the text of its file
/// `rel`: (the folder's guard, the campaign folder, the file's path, its text).
pub fn foreign_copy_with(rel: &str) -> (tempfile::TempDir, PathBuf, PathBuf, String) {
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("foreign");
    copy_dir(&util::data("foreign-campaign"), &dir);
    let path = dir.join(rel);
    let text = std::fs::read_to_string(&path).unwrap();
    (tmp, dir, path, text)
}

/// The clean fixture with file `rel` changed by `edit`; returns the read's error.
pub fn error_after(rel: &str, edit: impl FnOnce(String) -> String) -> CampaignError {
    let (_tmp, dir) = fixture_copy();
    let path = dir.join(rel);
    let text = std::fs::read_to_string(&path).unwrap();
    std::fs::write(&path, edit(text)).unwrap();
    match read_campaign(&dir) {
        Ok(_) => panic!("{rel}: the edited campaign was accepted"),
        Err(e) => e,
    }
}

/// Replaces exactly one occurrence of `from` (it must be present once).
pub fn replace_once(text: &str, from: &str, to: &str) -> String {
    assert_eq!(text.matches(from).count(), 1, "`{from}` must occur once");
    text.replacen(from, to, 1)
}

fn read_clean() -> CampaignRead {
    read_campaign(&clean_fixture()).expect("the clean fixture reads")
}

#[test]
fn clean_fixture_reads_every_value_as_written() {
    let r = read_clean();
    let c = &r.campaign;
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    assert_eq!(c.name, "clean fixture");
    assert_eq!(c.bands.nominal_hz(), vec![12.5, 50.0, 63.0, 80.0]);
    assert_eq!(c.frame_s, 0.5);
    assert_eq!(c.background_db, 30.0);

    let h = &c.helicopter;
    assert_eq!(h.name, "EC135-like");
    assert_eq!(h.rotor_radius_m, 5.1);
    assert_eq!(h.blades, 4);
    assert_eq!(h.induced_power_factor, 1.15);
    // Absent optional keys take helicopter.rs's defaults (seed tool: 9.5 and 4 m/s).
    assert_eq!(h.vrs_horizontal_speed_m_s, 9.5);
    assert_eq!(h.vrs_descent_speed_m_s, 4.0);
    // Unknown keys are kept verbatim.
    assert_eq!(h.extra.len(), 1);
    assert_eq!(h.extra["tail_rotor_blades"], "10");

    assert_eq!(c.microphones.len(), 3);
    assert_eq!(c.microphones[0].id, "M01");
    assert_eq!(c.microphones[0].ground, Ground::Grass);
    assert_eq!(c.microphones[1].ground, Ground::Concrete);
    assert_eq!(c.microphones[2].ground, Ground::FlowResistivity(350.0));
    assert_eq!(c.microphones[1].y_m, -74.0);
    assert_eq!(c.microphones[2].ground_z_m, 2.5);
    assert_eq!(c.microphones[2].height_m, 1.2);

    let ids: Vec<&str> = c.flights.iter().map(|f| f.id.as_str()).collect();
    assert_eq!(ids, ["F001", "F002"]);
    let f = &c.flights[0];
    assert_eq!(f.description, "descent 6 deg at 65 kt");
    assert_eq!(f.mass_kg, 2550.0);
    assert_eq!(f.atmosphere.temperature_c, 15.0);
    assert_eq!(f.atmosphere.relative_humidity_pct, 80.0);
    assert_eq!(f.atmosphere.pressure_kpa, 101.325);
    assert_eq!(f.atmosphere.temperature_lapse_k_per_m, -0.0065);
    assert_eq!(f.wind.speed_m_s, 3.0);
    assert_eq!(f.wind.from_deg, 270.0);
    assert_eq!(f.wind.reference_height_m, 100.0);
    assert_eq!(f.wind.shear_exponent, 0.14);

    // Track: 4 samples, the extra `rotor_rpm` column ignored.
    assert_eq!(f.track.len(), 4);
    let s = f.track[1];
    assert_eq!(s.t_s, 0.1);
    assert_eq!(s.position_m, [-1996.4, 0.0, 151.62]);
    assert_eq!(s.velocity_m_s, [36.0, 0.0, -3.8]);
    assert_eq!((s.roll_deg, s.pitch_deg, s.heading_deg), (0.3, 2.1, 90.0));

    // Levels: file order kept (12.50 after 12.75), empty field = NaN, values below the
    // background kept as read.
    let l = &f.levels;
    assert_eq!(l.band_count, 4);
    assert_eq!(l.len(), 6);
    assert_eq!(l.t_s, vec![12.25, 12.25, 12.25, 12.75, 12.75, 12.5]);
    assert_eq!(l.mic, vec![0, 1, 2, 0, 2, 1]);
    assert_eq!(l.row(0), &[55.5f32, 61.3, 63.0, 58.9]);
    assert_eq!(l.row(1)[0], 54.0);
    assert!(l.row(1)[1].is_nan());
    assert_eq!(l.row(4)[3], 29.5);
}

#[test]
fn absent_optional_flight_keys_take_format_defaults() {
    let r = read_clean();
    let f = &r.campaign.flights[1];
    // FORMAT.md: temperature_lapse_k_per_m 0, reference_height_m 10, shear_exponent 0.
    assert_eq!(f.atmosphere.temperature_lapse_k_per_m, 0.0);
    assert_eq!(f.wind.reference_height_m, 10.0);
    assert_eq!(f.wind.shear_exponent, 0.0);
    assert_eq!(f.mass_kg, 2400.0); // an integer is accepted for a real number
    assert_eq!(f.track[0].t_s, 5.0);
    assert_eq!(f.levels.len(), 2);
}

#[test]
fn flights_are_sorted_by_id_as_text() {
    let (_tmp, dir) = fixture_copy();
    // "F010" < "F002"? No: as text "F002" < "F010" < "F1"; folders made in another order.
    for (from, to) in [("F001", "F1"), ("F002", "F010")] {
        std::fs::rename(dir.join("flights").join(from), dir.join("flights").join(to)).unwrap();
        let toml = dir.join("flights").join(to).join("flight.toml");
        let text = std::fs::read_to_string(&toml).unwrap();
        std::fs::write(
            &toml,
            text.replace(&format!("\"{from}\""), &format!("\"{to}\"")),
        )
        .unwrap();
    }
    let copy = dir.join("flights").join("F010");
    copy_dir(&copy, &dir.join("flights").join("E9"));
    let toml = dir.join("flights/E9/flight.toml");
    let text = std::fs::read_to_string(&toml).unwrap();
    std::fs::write(&toml, text.replace("\"F010\"", "\"E9\"")).unwrap();
    let r = read_campaign(&dir).unwrap();
    let ids: Vec<&str> = r.campaign.flights.iter().map(|f| f.id.as_str()).collect();
    assert_eq!(ids, ["E9", "F010", "F1"]);
}

#[test]
fn unknown_keys_and_stray_files_are_warnings() {
    let (_tmp, dir) = fixture_copy();
    let path = dir.join("flights/F002/flight.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = text.replace(
        "from_deg = 0.0",
        "from_deg = 0.0\nreference_heigth_m = 50.0",
    );
    std::fs::write(&path, text).unwrap();
    std::fs::write(dir.join("flights/notes.txt"), "stray").unwrap();
    let r = read_campaign(&dir).unwrap();
    assert_eq!(r.warnings.len(), 2, "{:?}", r.warnings);
    assert!(
        matches!(&r.warnings[0], CampaignWarning::IgnoredEntry { at } if at.path.ends_with("notes.txt"))
    );
    match &r.warnings[1] {
        CampaignWarning::UnknownKey { at } => {
            assert_eq!(at.key.as_deref(), Some("wind.reference_heigth_m"));
            assert_eq!(at.line, Some(13));
            let msg = r.warnings[1].to_string();
            assert!(msg.contains("flight.toml:13:1"), "{msg}");
        }
        w => panic!("{w:?}"),
    }
    // The misspelt key did not set the reference height: the default stays.
    assert_eq!(r.campaign.flights[1].wind.reference_height_m, 10.0);
}

#[test]
fn bom_crlf_and_spaces_around_numbers_are_accepted() {
    let (_tmp, dir) = fixture_copy();
    let path = dir.join("flights/F002/levels.csv");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = format!(
        "\u{feff}{}",
        text.replace('\n', "\r\n").replace(",58.2,", ", 58.2 ,")
    );
    std::fs::write(&path, text).unwrap();
    let r = read_campaign(&dir).unwrap();
    let l = &r.campaign.flights[1].levels;
    assert_eq!(l.len(), 2);
    assert_eq!(l.row(0), &[50.1f32, 58.2, 60.3, 55.4]);
}

#[test]
fn foreign_campaign_reads() {
    let dir = util::data("foreign-campaign");
    let r = read_campaign(&dir).expect("the foreign campaign reads");
    assert!(r.warnings.is_empty(), "{:?}", r.warnings);
    let c = &r.campaign;
    assert_eq!(c.name, "independent six-flyover campaign");
    assert_eq!(c.bands.len(), 24);
    assert_eq!(c.microphones.len(), 29);
    assert_eq!(c.flights.len(), 6);
    // Row counts are the files' line counts minus the header.
    for f in &c.flights {
        let lines = |name: &str| {
            std::fs::read_to_string(dir.join("flights").join(&f.id).join(name))
                .unwrap()
                .lines()
                .count()
                - 1
        };
        assert_eq!(f.track.len(), lines("track.csv"), "{}", f.id);
        assert_eq!(f.levels.len(), lines("levels.csv"), "{}", f.id);
    }
    // Values from the files' first lines.
    let f = &c.flights[0];
    assert_eq!(f.id, "S001");
    assert_eq!(f.mass_kg, 2492.9);
    assert_eq!(f.atmosphere.temperature_lapse_k_per_m, 0.03);
    assert_eq!(f.wind.shear_exponent, 0.012);
    assert_eq!(f.track[1].position_m, [10.19, 1677.85, 79.22]);
    assert_eq!(f.track[1].heading_deg, 179.038);
    assert_eq!(f.levels.t_s[0], 8.0);
    assert_eq!(c.microphones[f.levels.mic[1] as usize].id, "A02");
    assert_eq!(f.levels.row(0)[0], 37.94);
    assert_eq!(f.levels.row(0)[23], 24.50);
}

#[test]
fn toml_number_forms_are_read_as_toml_defines_them() {
    let (_tmp, dir) = fixture_copy();
    let path = dir.join("flights/F002/flight.toml");
    let text = std::fs::read_to_string(&path).unwrap();
    let text = replace_once(&text, "mass_kg = 2400", "mass_kg = 2_400");
    let text = replace_once(&text, "pressure_kpa = 100.9", "pressure_kpa = 1.009e2");
    let text = replace_once(&text, "speed_m_s = 0.0", "speed_m_s = 0x10");
    std::fs::write(&path, text).unwrap();
    let f = read_campaign(&dir).unwrap().campaign.flights.remove(1);
    assert_eq!(f.mass_kg, 2400.0);
    assert_eq!(f.atmosphere.pressure_kpa, 100.9);
    assert_eq!(f.wind.speed_m_s, 16.0);
}

/// FORMAT.md's optional `rotor_speed_rad_s` column after `heading_deg`: read where present
/// (an empty field is no measurement), refused at its cell when not a positive speed,
/// written back, and the trajectory interpolates it between the samples that state it.
#[test]
fn the_measured_rotor_speed_column_is_read_written_and_interpolated() {
    use hemiprint::campaign::parse_track;
    use hemiprint::flight::Trajectory;
    let path = Path::new("flights/F001/track.csv");
    let header =
        "t_s,x_m,y_m,z_m,vx_m_s,vy_m_s,vz_m_s,roll_deg,pitch_deg,heading_deg,rotor_speed_rad_s";
    let row = |t: f64, w: &str| format!("{t},{},0,150,40,0,0,0,2,90,{w}", -2000.0 + 40.0 * t);
    let text = [
        header.to_string(),
        row(0.0, "41.0"),
        row(0.1, ""),
        row(0.2, "42.0"),
    ]
    .join("\n");
    let track = parse_track(text.as_bytes(), path).unwrap();
    let speeds: Vec<_> = track.iter().map(|s| s.rotor_speed_rad_s).collect();
    assert_eq!(speeds, [Some(41.0), None, Some(42.0)]);
    let trajectory = Trajectory::from_track(&track).unwrap();
    let w = trajectory.measured_rotor_speed_rad_s(0.05).unwrap();
    assert!((w - 41.25).abs() < 1e-12, "{w}");
    assert_eq!(trajectory.measured_rotor_speed_rad_s(9.0), Some(42.0));
    // Another further column is still ignored.
    let other = text.replace("rotor_speed_rad_s", "rotor_rpm");
    let plain = parse_track(other.as_bytes(), path).unwrap();
    assert!(plain.iter().all(|s| s.rotor_speed_rad_s.is_none()));
    assert_eq!(
        Trajectory::from_track(&plain)
            .unwrap()
            .measured_rotor_speed_rad_s(0.0),
        None
    );
    let bad = [header.to_string(), row(0.0, "41.0"), row(0.1, "-3")].join("\n");
    let e = parse_track(bad.as_bytes(), path).unwrap_err().to_string();
    assert!(
        e.contains("track.csv:3") && e.contains("rotor_speed_rad_s") && e.contains("-3"),
        "{e}"
    );
    // Written back with the column, read back equal.
    let (_tmp, dir) = fixture_copy();
    let mut campaign = read_campaign(&dir).unwrap().campaign;
    for (i, s) in campaign.flights[0].track.iter_mut().enumerate() {
        s.rotor_speed_rad_s = (i % 2 == 0).then_some(41.0 + 0.25 * i as f64);
    }
    let out = dir.parent().unwrap().join("written");
    hemiprint::campaign::write_campaign(&campaign, &out).unwrap();
    let again = read_campaign(&out).unwrap().campaign;
    assert_eq!(again.flights[0].track, campaign.flights[0].track);
    assert!(
        again.flights[1]
            .track
            .iter()
            .all(|s| s.rotor_speed_rad_s.is_none())
    );
}
