//! Fuzz target for the campaign reader's per-file parsers.
//!
//! The input is split at `\0` bytes into up to six files of one campaign, in this order:
//! `campaign.toml`, `helicopter.toml`, `microphones.csv`, `flight.toml`, `track.csv`,
//! `levels.csv`; missing parts are taken from the clean test fixture. The parsers run in
//! the reader's order, each later one with what the earlier ones produced (the bands of
//! `campaign.toml`, the microphone ids of `microphones.csv`), falling back to the fixture's
//! when those are rejected. Nothing may panic.
//!
//! Run: `cargo +nightly fuzz run read_campaign -- -runs=2000000` from the crate root
//! (`fuzz/corpus/read_campaign/` is seeded with the fixture).
#![no_main]

use hemiprint::acoustics::bands::BandGrid;
use hemiprint::campaign::{
    MicrophoneIndex, parse_campaign_toml, parse_flight_toml, parse_helicopter_toml,
    TrackLimits, parse_levels, parse_microphones, parse_track, screen_track,
};
use libfuzzer_sys::fuzz_target;
use std::path::Path;

const FIXTURE: [&[u8]; 6] = [
    include_bytes!("../../tests/data/campaigns/clean/campaign.toml"),
    include_bytes!("../../tests/data/campaigns/clean/helicopter.toml"),
    include_bytes!("../../tests/data/campaigns/clean/microphones.csv"),
    include_bytes!("../../tests/data/campaigns/clean/flights/F001/flight.toml"),
    include_bytes!("../../tests/data/campaigns/clean/flights/F001/track.csv"),
    include_bytes!("../../tests/data/campaigns/clean/flights/F001/levels.csv"),
];

fuzz_target!(|data: &[u8]| {
    let mut files: Vec<&[u8]> = data.splitn(6, |&b| b == 0).collect();
    files.extend(FIXTURE[files.len()..].iter().copied());
    let p = Path::new;
    let mut warnings = Vec::new();
    let text = |b: &[u8]| std::str::from_utf8(b).map(str::to_owned);

    let fixture_bands = BandGrid::from_nominal_hz(&[12.5, 50.0, 63.0, 80.0]).unwrap();
    let bands = text(files[0])
        .ok()
        .and_then(|t| parse_campaign_toml(&t, p("campaign.toml"), &mut warnings).ok())
        .map_or(fixture_bands, |c| c.bands);
    if let Ok(t) = text(files[1]) {
        let _ = parse_helicopter_toml(&t, p("helicopter.toml"));
    }
    let mics = parse_microphones(files[2], p("microphones.csv"))
        .or_else(|_| parse_microphones(FIXTURE[2], p("microphones.csv")))
        .unwrap();
    let index = MicrophoneIndex::new(&mics, p("microphones.csv"));
    if let Ok(t) = text(files[3]) {
        let _ = parse_flight_toml(&t, p("flight.toml"), Some("F001"), &mut warnings);
    }
    let _ = parse_levels(files[5], p("levels.csv"), &bands, &index, &mut warnings);
    if let Ok(track) = parse_track(files[4], p("track.csv")) {
        let _ = screen_track("F001", &track, p("track.csv"), (0.0, 0.0), &TrackLimits::default());
    }
});
