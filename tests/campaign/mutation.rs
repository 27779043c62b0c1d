//! Seeded mutation testing of the reader: thousands of mutated campaign files (byte flips,
//! truncations, inserted junk, swapped, deleted and duplicated lines, numbers replaced by
//! special values) over the clean fixture. No input may panic, and every error must name a file
//! of the campaign. The seed is fixed: a failure is reproducible, and is frozen as a named test
//! in `regressions`.
//!
//! `mutation_millions` (ignored; run with
//! `cargo test --release --test tests mutation_millions -- --ignored`) feeds the per-file
//! parsers in memory for `HEMIPRINT_MUTATIONS` iterations (default 1 000 000), the same
//! harness as the cargo-fuzz target `fuzz/fuzz_targets/read_campaign.rs`.

use super::{clean_fixture, fixture_copy};
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::campaign::{
    CampaignError, MicrophoneIndex, TrackLimits, parse_campaign_toml, parse_flight_toml,
    parse_helicopter_toml, parse_levels, parse_microphones, parse_track, read_campaign,
    screen_track,
};
use std::panic::{AssertUnwindSafe, catch_unwind};
use std::path::Path;

/// SplitMix64 (Steele, Lea and Flood 2014): a small deterministic generator.
pub struct Rng(u64);

impl Rng {
    pub fn new(seed: u64) -> Rng {
        Rng(seed)
    }
    pub fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in `0..n` (`n` > 0).
    pub fn below(&mut self, n: usize) -> usize {
        (self.next() % n as u64) as usize
    }
}

const JUNK: &[&[u8]] = &[
    b",",
    b"\n",
    b"\r\n",
    b"\"",
    b"'",
    b"\0",
    b"\xff",
    b"\xc3",
    b".",
    b"-",
    b"e9",
    b"[",
    b"]",
    b"=",
    b" ",
    b"#",
    b"nan",
    b"inf",
    b"1e400",
    b"-0",
    b"[bands]",
    b"L50",
    b"M01",
    b"\t",
    b"\"\"\"",
    b"{",
    b"}",
    b"0x10",
    b"99999999999999999999",
];

const SPECIAL: &[&[u8]] = &[
    b"",
    b"nan",
    b"inf",
    b"-inf",
    b"NaN",
    b"1e400",
    b"-1e400",
    b"0",
    b"-0",
    b"abc",
    b"1e39",
    b"4294967296",
    b"-1",
    b"\"x\"",
    b"true",
    b"[]",
    b"1979-05-27",
];

/// Lines of `b` with their terminators.
fn lines(b: &[u8]) -> Vec<Vec<u8>> {
    b.split_inclusive(|&c| c == b'\n')
        .map(<[u8]>::to_vec)
        .collect()
}

/// One to three random mutations of `bytes`.
pub fn mutate(bytes: &[u8], rng: &mut Rng) -> Vec<u8> {
    let mut b = bytes.to_vec();
    for _ in 0..1 + rng.below(3) {
        match rng.below(8) {
            0 if !b.is_empty() => {
                let i = rng.below(b.len());
                b[i] ^= 1 + rng.below(255) as u8;
            }
            1 if !b.is_empty() => b.truncate(rng.below(b.len())),
            2 => {
                let i = rng.below(b.len() + 1);
                let junk = JUNK[rng.below(JUNK.len())];
                b.splice(i..i, junk.iter().copied());
            }
            3 => {
                let mut l = lines(&b);
                if l.len() > 1 {
                    let (i, j) = (rng.below(l.len()), rng.below(l.len()));
                    l.swap(i, j);
                    b = l.concat();
                }
            }
            4 => {
                let mut l = lines(&b);
                if !l.is_empty() {
                    l.remove(rng.below(l.len()));
                    b = l.concat();
                }
            }
            5 => {
                let mut l = lines(&b);
                if !l.is_empty() {
                    let i = rng.below(l.len());
                    let dup = l[i].clone();
                    l.insert(rng.below(l.len() + 1), dup);
                    b = l.concat();
                }
            }
            6 => {
                // Replace a run of number characters by a special value.
                let starts: Vec<usize> = (0..b.len())
                    .filter(|&i| b[i].is_ascii_digit() && (i == 0 || !b[i - 1].is_ascii_digit()))
                    .collect();
                if !starts.is_empty() {
                    let s = starts[rng.below(starts.len())];
                    let mut e = s;
                    while e < b.len() && (b[e].is_ascii_digit() || b[e] == b'.') {
                        e += 1;
                    }
                    let special = SPECIAL[rng.below(SPECIAL.len())];
                    b.splice(s..e, special.iter().copied());
                }
            }
            _ if !b.is_empty() => {
                let i = rng.below(b.len());
                let j = (i + 1 + rng.below(16)).min(b.len());
                b.drain(i..j);
            }
            _ => {}
        }
    }
    b
}

/// The fixture's files, relative to the campaign folder.
pub const FILES: [&str; 11] = [
    "campaign.toml",
    "helicopter.toml",
    "microphones.csv",
    "flights/F001/flight.toml",
    "flights/F001/track.csv",
    "flights/F001/levels.csv",
    "flights/F002/flight.toml",
    "flights/F002/track.csv",
    "flights/F002/levels.csv",
    "flights/F001/flight.toml",
    "flights/F001/levels.csv",
];

/// Checks an error names a file inside `dir`, with a message that shows it.
fn check_error_names_a_file(e: &CampaignError, dir: &Path, what: &str) {
    let path = e.path();
    assert!(
        path.starts_with(dir),
        "{what}: error path {} outside the campaign: {e}",
        path.display()
    );
    assert!(
        path != dir,
        "{what}: error names the campaign folder only: {e}"
    );
    let msg = e.to_string();
    assert!(
        msg.starts_with(&path.display().to_string()),
        "{what}: message does not start with the file: {msg}"
    );
    if let Some(line) = e.location().line {
        assert!(line >= 1, "{what}: line 0 in {msg}");
    }
}

#[test]
fn seeded_mutations_never_panic_and_errors_name_a_file() {
    let (_tmp, dir) = fixture_copy();
    let originals: Vec<Vec<u8>> = FILES
        .iter()
        .map(|f| std::fs::read(dir.join(f)).unwrap())
        .collect();
    let mut rng = Rng::new(0x4845_4D49_5052_494E); // "HEMIPRIN"
    let iterations = 3000;
    let (mut rejected, mut accepted) = (0, 0);
    for iteration in 0..iterations {
        let k = rng.below(FILES.len());
        let path = dir.join(FILES[k]);
        let mutated = mutate(&originals[k], &mut rng);
        std::fs::write(&path, &mutated).unwrap();
        let what = format!("iteration {iteration}, {}", FILES[k]);
        match catch_unwind(AssertUnwindSafe(|| read_campaign(&dir))) {
            Err(_) => {
                let keep = std::env::temp_dir().join(format!("hemiprint-mutation-{iteration}"));
                std::fs::write(&keep, &mutated).unwrap();
                panic!(
                    "{what}: the reader panicked; input kept in {}",
                    keep.display()
                );
            }
            Ok(Ok(_)) => accepted += 1,
            Ok(Err(e)) => {
                check_error_names_a_file(&e, &dir, &what);
                rejected += 1;
            }
        }
        std::fs::write(&path, &originals[k]).unwrap();
    }
    eprintln!("mutations: {rejected} rejected, {accepted} accepted of {iterations}");
    // The mutations must bite: most are errors, some (comments, swapped rows of levels,
    // a digit changed in a value) are legitimately accepted.
    assert!(
        rejected > iterations / 2,
        "{rejected} of {iterations} rejected"
    );
    assert!(accepted > 0);
}

/// The in-memory parse chain of one flight, as the fuzz target runs it.
pub fn parse_in_memory(files: &[Vec<u8>; 6], bands: &BandGrid, index: &MicrophoneIndex) {
    let p = Path::new;
    let mut warnings = Vec::new();
    let text = |b: &[u8]| String::from_utf8_lossy(b).into_owned();
    let grid = parse_campaign_toml(&text(&files[0]), p("campaign.toml"), &mut warnings)
        .map(|c| c.bands)
        .unwrap_or_else(|_| bands.clone());
    let _ = parse_helicopter_toml(&text(&files[1]), p("helicopter.toml"));
    let mics = parse_microphones(&files[2], p("microphones.csv"))
        .map(|m| MicrophoneIndex::new(&m, p("microphones.csv")))
        .unwrap_or_else(|_| index.clone());
    let _ = parse_flight_toml(
        &text(&files[3]),
        p("flight.toml"),
        Some("F001"),
        &mut warnings,
    );
    let _ = parse_levels(&files[5], p("levels.csv"), &grid, &mics, &mut warnings);
    if let Ok(track) = parse_track(&files[4], p("track.csv")) {
        let _ = screen_track(
            "F001",
            &track,
            p("track.csv"),
            (0.0, 0.0),
            &TrackLimits::default(),
        );
    }
}

#[test]
#[ignore = "long: millions of in-memory mutations; run in release"]
fn mutation_millions() {
    let dir = clean_fixture();
    let originals: [Vec<u8>; 6] =
        [0, 1, 2, 3, 4, 5].map(|i| std::fs::read(dir.join(FILES[i])).unwrap());
    let clean = read_campaign(&dir).unwrap().campaign;
    let index = MicrophoneIndex::new(&clean.microphones, Path::new("microphones.csv"));
    let n: usize = std::env::var("HEMIPRINT_MUTATIONS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(1_000_000);
    let mut rng = Rng::new(0x4D55_5441_5445); // "MUTATE"
    let start = std::time::Instant::now();
    for _ in 0..n {
        let mut files = originals.clone();
        let k = rng.below(6);
        files[k] = mutate(&files[k], &mut rng);
        parse_in_memory(&files, &clean.bands, &index);
    }
    eprintln!(
        "{n} in-memory mutations in {:.1} s, no panic",
        start.elapsed().as_secs_f64()
    );
}
