//! One test per bad-input case of FORMAT.md ("What a reader must do with bad input") and per
//! further malformed input the reader must reject (non-finite and overflowing numbers, wrong
//! TOML types, ids that disagree with their folder): each asserts the error variant and the
//! file:line:column or key that the message names.

use super::{error_after, fixture_copy, replace_once};
use hemiprint::campaign::{CampaignError, read_campaign};

/// Asserts the message contains every one of `parts`.
fn assert_message(e: &CampaignError, parts: &[&str]) {
    let msg = e.to_string();
    for part in parts {
        assert!(msg.contains(part), "`{part}` not in: {msg}");
    }
}

#[test]
fn missing_microphones_file() {
    let (_tmp, dir) = fixture_copy();
    std::fs::remove_file(dir.join("microphones.csv")).unwrap();
    let e = read_campaign(&dir).unwrap_err();
    assert!(matches!(e, CampaignError::Io { .. }), "{e:?}");
    assert_message(&e, &["c/microphones.csv", "the microphone list"]);
}

#[test]
fn missing_track_file() {
    let (_tmp, dir) = fixture_copy();
    std::fs::remove_file(dir.join("flights/F002/track.csv")).unwrap();
    let e = read_campaign(&dir).unwrap_err();
    assert!(matches!(e, CampaignError::Io { .. }), "{e:?}");
    assert_message(&e, &["flights/F002/track.csv", "the track"]);
}

#[test]
fn missing_campaign_folder() {
    let tmp = tempfile::tempdir().unwrap();
    let e = read_campaign(&tmp.path().join("nowhere")).unwrap_err();
    assert!(matches!(e, CampaignError::Io { .. }), "{e:?}");
    assert_message(&e, &["nowhere/campaign.toml"]);
}

#[test]
fn helicopter_path_is_relative_to_campaign_toml() {
    let e = error_after("campaign.toml", |t| {
        replace_once(
            &t,
            "helicopter = \"helicopter.toml\"",
            "helicopter = \"heli/h.toml\"",
        )
    });
    assert!(matches!(e, CampaignError::Io { .. }), "{e:?}");
    assert_message(&e, &["c/heli/h.toml"]);
}

#[test]
fn wrong_format_string() {
    let e = error_after("campaign.toml", |t| {
        replace_once(&t, "hemiprint-campaign/1", "hemiprint-campaign/2")
    });
    assert!(matches!(e, CampaignError::BadValue { .. }), "{e:?}");
    assert_message(
        &e,
        &[
            "campaign.toml:2:10 [format]",
            "\"hemiprint-campaign/2\"",
            "exactly \"hemiprint-campaign/1\"",
        ],
    );
}

#[test]
fn unknown_band_in_campaign_toml() {
    let e = error_after("campaign.toml", |t| {
        replace_once(&t, "[12.5, 50,", "[12.5, 55,")
    });
    assert!(matches!(e, CampaignError::UnknownBand { .. }), "{e:?}");
    assert_message(
        &e,
        &[
            "campaign.toml:9:21 [bands.nominal_hz[1]]",
            "`55`",
            "IEC 61260-1",
        ],
    );
}

#[test]
fn bands_not_ascending_in_campaign_toml() {
    let e = error_after("campaign.toml", |t| {
        replace_once(&t, "50, 63, 80]", "63, 50, 80]")
    });
    assert!(matches!(e, CampaignError::BadValue { .. }), "{e:?}");
    assert_message(
        &e,
        &["campaign.toml:9:25 [bands.nominal_hz[2]]", "ascending"],
    );
}

#[test]
fn unknown_band_column_in_levels() {
    let e = error_after("flights/F001/levels.csv", |t| {
        replace_once(&t, ",L50,", ",L55,")
    });
    assert!(matches!(e, CampaignError::UnknownBand { .. }), "{e:?}");
    assert_message(&e, &["F001/levels.csv:1:4 [L50]", "`L55`"]);
}

#[test]
fn band_column_of_another_grid_is_unknown() {
    // 100 Hz is a nominal band but not one of this campaign's.
    let e = error_after("flights/F001/levels.csv", |t| {
        replace_once(&t, ",L80\n", ",L100\n")
    });
    assert!(matches!(e, CampaignError::UnknownBand { .. }), "{e:?}");
    assert_message(&e, &["F001/levels.csv:1:6 [L80]", "`L100`"]);
}

#[test]
fn band_column_out_of_order() {
    let e = error_after("flights/F002/levels.csv", |t| {
        replace_once(&t, "L50,L63", "L63,L50")
    });
    assert!(matches!(e, CampaignError::Header { .. }), "{e:?}");
    assert_message(&e, &["F002/levels.csv:1:4 [L50]", "`L63`", "out of order"]);
}

#[test]
fn band_column_misspelt() {
    // `L50.0` names the right band but not as FORMAT.md spells it ({:g}: `L50`).
    let e = error_after("flights/F002/levels.csv", |t| {
        replace_once(&t, "L50,", "L50.0,")
    });
    assert!(matches!(e, CampaignError::Header { .. }), "{e:?}");
    assert_message(&e, &["F002/levels.csv:1:4 [L50]", "`L50.0`", "spelt"]);
}

#[test]
fn band_column_missing() {
    let e = error_after("flights/F002/levels.csv", |t| {
        replace_once(&t, ",L80\n", "\n")
    });
    assert!(matches!(e, CampaignError::Header { .. }), "{e:?}");
    assert_message(&e, &["F002/levels.csv:1:6 [L80]", "missing"]);
}

#[test]
fn band_column_extra() {
    let e = error_after("flights/F002/levels.csv", |t| {
        replace_once(&t, ",L80\n", ",L80,L100\n")
    });
    assert!(matches!(e, CampaignError::Header { .. }), "{e:?}");
    assert_message(&e, &["F002/levels.csv:1:7 [L100]", "no more columns"]);
}

#[test]
fn track_header_wrong() {
    let e = error_after("flights/F002/track.csv", |t| {
        replace_once(&t, "vy_m_s", "vy")
    });
    assert!(matches!(e, CampaignError::Header { .. }), "{e:?}");
    assert_message(&e, &["F002/track.csv:1:6 [vy_m_s]", "`vy`"]);
}

#[test]
fn microphone_not_in_microphones_csv() {
    let e = error_after("flights/F002/levels.csv", |t| {
        replace_once(&t, "M02", "M09")
    });
    assert!(
        matches!(e, CampaignError::UnknownMicrophone { .. }),
        "{e:?}"
    );
    assert_message(
        &e,
        &["F002/levels.csv:3:2 [mic]", "`M09`", "microphones.csv"],
    );
}

#[test]
fn duplicate_microphone_ids() {
    let e = error_after("microphones.csv", |t| replace_once(&t, "M02,", "M01,"));
    assert!(
        matches!(e, CampaignError::DuplicateMicrophone { first_line: 2, .. }),
        "{e:?}"
    );
    assert_message(
        &e,
        &["microphones.csv:3:1 [id]", "`M01`", "first on line 2"],
    );
}

#[test]
fn non_numeric_track_value() {
    let e = error_after("flights/F002/track.csv", |t| {
        replace_once(&t, "-1479.5", "-14x9.5")
    });
    assert!(matches!(e, CampaignError::Number { .. }), "{e:?}");
    assert_message(
        &e,
        &["F002/track.csv:3:3 [y_m]", "`-14x9.5`", "a finite number"],
    );
}

#[test]
fn non_finite_level() {
    let e = error_after("flights/F002/levels.csv", |t| {
        replace_once(&t, "57.9", "inf")
    });
    assert!(matches!(e, CampaignError::Number { .. }), "{e:?}");
    assert_message(
        &e,
        &["F002/levels.csv:3:4 [L50]", "`inf`", "finite band level"],
    );
}

#[test]
fn level_overflowing_f32_is_non_finite() {
    let e = error_after("flights/F002/levels.csv", |t| {
        replace_once(&t, "57.9", "1e39")
    });
    assert!(matches!(e, CampaignError::Number { .. }), "{e:?}");
    assert_message(&e, &["F002/levels.csv:3:4 [L50]", "`1e39`"]);
}

#[test]
fn non_finite_microphone_coordinate() {
    let e = error_after("microphones.csv", |t| replace_once(&t, "-129.0", "NaN"));
    assert!(matches!(e, CampaignError::Number { .. }), "{e:?}");
    assert_message(&e, &["microphones.csv:3:2 [x_m]", "`NaN`"]);
}

#[test]
fn non_finite_toml_number() {
    let e = error_after("flights/F001/flight.toml", |t| {
        replace_once(&t, "temperature_c = 15.0", "temperature_c = nan")
    });
    assert!(matches!(e, CampaignError::BadValue { .. }), "{e:?}");
    assert_message(
        &e,
        &[
            "flight.toml:6:17 [atmosphere.temperature_c]",
            "nan",
            "a finite number",
        ],
    );
}

#[test]
fn track_times_not_increasing() {
    let e = error_after("flights/F002/track.csv", |t| {
        replace_once(&t, "\n6.0,", "\n5.5,")
    });
    assert!(
        matches!(e, CampaignError::TimeNotIncreasing { .. }),
        "{e:?}"
    );
    assert_message(
        &e,
        &[
            "F002/track.csv:4:1 [t_s]",
            "time 5.5 s",
            "previous sample's 5.5 s",
        ],
    );
}

#[test]
fn flight_id_differs_from_folder() {
    let e = error_after("flights/F002/flight.toml", |t| {
        replace_once(&t, "\"F002\"", "\"F003\"")
    });
    assert!(matches!(e, CampaignError::FlightIdMismatch { .. }), "{e:?}");
    assert_message(
        &e,
        &["F002/flight.toml:1:6 [id]", "`F003`", "expected `F002`"],
    );
}

#[test]
fn wrong_toml_type_string_for_number() {
    let e = error_after("flights/F001/flight.toml", |t| {
        replace_once(&t, "mass_kg = 2550.0", "mass_kg = \"heavy\"")
    });
    assert!(matches!(e, CampaignError::WrongType { .. }), "{e:?}");
    assert_message(
        &e,
        &["F001/flight.toml:3:11 [mass_kg]", "string", "a number"],
    );
}

#[test]
fn wrong_toml_type_float_blades() {
    let e = error_after("helicopter.toml", |t| {
        replace_once(&t, "blades = 4", "blades = 4.0")
    });
    assert!(matches!(e, CampaignError::WrongType { .. }), "{e:?}");
    assert_message(
        &e,
        &["helicopter.toml:4:10 [blades]", "float `4.0`", "integer"],
    );
}

#[test]
fn wrong_toml_type_table() {
    let e = error_after("flights/F002/flight.toml", |t| {
        let t = replace_once(&t, "[wind]\nspeed_m_s = 0.0\nfrom_deg = 0.0\n", "");
        replace_once(&t, "mass_kg = 2400\n", "mass_kg = 2400\nwind = 3.0\n")
    });
    assert!(matches!(e, CampaignError::WrongType { .. }), "{e:?}");
    assert_message(&e, &["F002/flight.toml:4:8 [wind]", "a [wind] table"]);
}

#[test]
fn impossible_rotor_radius() {
    let e = error_after("helicopter.toml", |t| {
        replace_once(&t, "rotor_radius_m = 5.1", "rotor_radius_m = 0.0")
    });
    assert!(matches!(e, CampaignError::BadValue { .. }), "{e:?}");
    assert_message(
        &e,
        &[
            "helicopter.toml:2:18 [rotor_radius_m]",
            "0.0",
            "a radius > 0 m",
        ],
    );
}

#[test]
fn impossible_blade_count() {
    let e = error_after("helicopter.toml", |t| {
        replace_once(&t, "blades = 4", "blades = 0")
    });
    assert!(matches!(e, CampaignError::BadValue { .. }), "{e:?}");
    assert_message(&e, &["helicopter.toml:4:10 [blades]", "at least 1 blade"]);
}

#[test]
fn non_positive_mass() {
    let e = error_after("flights/F002/flight.toml", |t| {
        replace_once(&t, "mass_kg = 2400", "mass_kg = -2400")
    });
    assert!(matches!(e, CampaignError::BadValue { .. }), "{e:?}");
    assert_message(
        &e,
        &["F002/flight.toml:3:11 [mass_kg]", "-2400", "a mass > 0 kg"],
    );
}

#[test]
fn humidity_outside_0_to_100() {
    let e = error_after("flights/F001/flight.toml", |t| {
        replace_once(
            &t,
            "relative_humidity_pct = 80.0",
            "relative_humidity_pct = 100.5",
        )
    });
    assert!(matches!(e, CampaignError::BadValue { .. }), "{e:?}");
    assert_message(
        &e,
        &[
            "F001/flight.toml:7:25 [atmosphere.relative_humidity_pct]",
            "100.5",
            "0..100 %",
        ],
    );
}

#[test]
fn bad_ground_value() {
    let e = error_after("microphones.csv", |t| replace_once(&t, "grass", "gravel"));
    assert!(matches!(e, CampaignError::BadGround { .. }), "{e:?}");
    assert_message(
        &e,
        &[
            "microphones.csv:2:6 [ground]",
            "`gravel`",
            "flow resistivity",
        ],
    );
}

#[test]
fn negative_flow_resistivity_is_a_bad_ground() {
    let e = error_after("microphones.csv", |t| replace_once(&t, ",350\n", ",-350\n"));
    assert!(matches!(e, CampaignError::BadGround { .. }), "{e:?}");
    assert_message(&e, &["microphones.csv:4:6 [ground]", "`-350`"]);
}

#[test]
fn row_with_wrong_number_of_fields() {
    let e = error_after("flights/F001/levels.csv", |t| {
        replace_once(
            &t,
            "12.75,M03,53.8,60.5,62.3,29.5",
            "12.75,M03,53.8,60.5,62.3",
        )
    });
    assert!(
        matches!(e, CampaignError::FieldCount { found: 5, .. }),
        "{e:?}"
    );
    assert_message(&e, &["F001/levels.csv:6", "5 fields", "6 fields"]);
}

#[test]
fn empty_track_file() {
    let e = error_after("flights/F002/track.csv", |t| {
        t.lines().next().unwrap().to_string() + "\n"
    });
    assert!(matches!(e, CampaignError::Empty { .. }), "{e:?}");
    assert_message(&e, &["F002/track.csv", "at least one track sample"]);
}

#[test]
fn empty_levels_file() {
    let e = error_after("flights/F001/levels.csv", |_| String::new());
    assert!(matches!(e, CampaignError::Empty { .. }), "{e:?}");
    assert_message(
        &e,
        &[
            "F001/levels.csv",
            "a header line `t_s,mic,L12.5,L50,L63,L80`",
        ],
    );
}

#[test]
fn missing_required_key() {
    let e = error_after("flights/F002/flight.toml", |t| {
        replace_once(&t, "pressure_kpa = 100.9\n", "")
    });
    assert!(matches!(e, CampaignError::MissingKey { .. }), "{e:?}");
    assert_message(
        &e,
        &[
            "F002/flight.toml:5:1 [atmosphere.pressure_kpa]",
            "a pressure > 0 kPa",
        ],
    );
}

#[test]
fn toml_syntax_error() {
    let e = error_after("flights/F001/flight.toml", |t| {
        replace_once(&t, "mass_kg = 2550.0", "mass_kg = 2550.0.0")
    });
    assert!(matches!(e, CampaignError::Toml { .. }), "{e:?}");
    assert_message(&e, &["F001/flight.toml:3:"]);
}

#[test]
fn toml_duplicate_key() {
    let e = error_after("campaign.toml", |t| {
        replace_once(
            &t,
            "name = \"clean fixture\"\n",
            "name = \"a\"\nname = \"b\"\n",
        )
    });
    assert!(matches!(e, CampaignError::Toml { .. }), "{e:?}");
    assert_message(&e, &["campaign.toml:4:"]);
}

#[test]
fn invalid_utf8() {
    let (_tmp, dir) = fixture_copy();
    let path = dir.join("flights/F001/flight.toml");
    let mut bytes = std::fs::read(&path).unwrap();
    bytes.splice(20..20, [0xff, 0xfe]); // inside line 2
    std::fs::write(&path, bytes).unwrap();
    let e = read_campaign(&dir).unwrap_err();
    assert!(matches!(e, CampaignError::Encoding { .. }), "{e:?}");
    assert_message(&e, &["F001/flight.toml:2:9", "UTF-8"]);
}

#[test]
fn no_flight_folders() {
    let (_tmp, dir) = fixture_copy();
    std::fs::remove_dir_all(dir.join("flights")).unwrap();
    std::fs::create_dir(dir.join("flights")).unwrap();
    let e = read_campaign(&dir).unwrap_err();
    assert!(matches!(e, CampaignError::Empty { .. }), "{e:?}");
    assert_message(&e, &["c/flights", "at least one flight folder"]);
}

#[test]
fn negative_microphone_height() {
    let e = error_after("microphones.csv", |t| replace_once(&t, ",1.2,", ",-1.2,"));
    assert!(matches!(e, CampaignError::BadValue { .. }), "{e:?}");
    assert_message(&e, &["microphones.csv:4:5 [height_m]", ">= 0 m"]);
}

#[test]
fn first_bad_flight_in_id_order_is_reported() {
    // Both flights are bad; the error must be F001's whatever the thread timing.
    let (_tmp, dir) = fixture_copy();
    for f in ["F001", "F002"] {
        let path = dir.join("flights").join(f).join("track.csv");
        let text = std::fs::read_to_string(&path).unwrap();
        std::fs::write(&path, text.replace("36.0", "x").replace("41.0", "x")).unwrap();
    }
    for _ in 0..20 {
        let e = read_campaign(&dir).unwrap_err();
        assert_message(&e, &["F001/track.csv:2:5"]);
    }
}

/// FORMAT.md's optional `[rotor_speed_schedule]` of `helicopter.toml`: a valid one is kept
/// (and written back as read); each malformed one is refused at its key and line.
#[test]
fn rotor_speed_schedule_is_checked() {
    let schedule = |body: &str| {
        let body = body.to_string();
        move |t: String| format!("{t}\n[rotor_speed_schedule]\n{body}\n")
    };
    let ok = "variable = \"density_altitude_m\"\nat = [0.0, 1000.0, 2000.0]\nrotor_speed_rad_s = [41.36, 41.90, 42.40]";
    let (_tmp, dir) = fixture_copy();
    let h = dir.join("helicopter.toml");
    let text = std::fs::read_to_string(&h).unwrap();
    std::fs::write(&h, schedule(ok)(text)).unwrap();
    let c = read_campaign(&dir).unwrap().campaign;
    assert!(c.helicopter.extra["rotor_speed_schedule"].contains("41.9"));
    for (body, key, expected) in [
        (
            "variable = \"altitude\"\nat = [0.0]\nrotor_speed_rad_s = [41.0]",
            "rotor_speed_schedule.variable",
            "density_altitude_m",
        ),
        (
            "variable = \"temperature_c\"\nat = [0.0, 0.0]\nrotor_speed_rad_s = [41.0, 42.0]",
            "rotor_speed_schedule.at[1]",
            "strictly increasing",
        ),
        (
            "variable = \"temperature_c\"\nat = [0.0, 10.0]\nrotor_speed_rad_s = [41.0]",
            "rotor_speed_schedule.rotor_speed_rad_s",
            "as many speeds",
        ),
        (
            "variable = \"temperature_c\"\nat = [0.0, 10.0]\nrotor_speed_rad_s = [41.0, -1.0]",
            "rotor_speed_schedule.rotor_speed_rad_s[1]",
            "positive",
        ),
        (
            "variable = \"temperature_c\"\nat = [0.0]",
            "rotor_speed_rad_s",
            "rotor angular speeds",
        ),
    ] {
        let e = error_after("helicopter.toml", schedule(body));
        assert!(
            matches!(
                e,
                CampaignError::BadValue { .. } | CampaignError::MissingKey { .. }
            ),
            "{e:?}"
        );
        assert_message(&e, &["helicopter.toml:", key, expected]);
    }
}
