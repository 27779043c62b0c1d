//! Reading a large campaign: 200 flyovers x 40 microphones x 240 frames (1.92 M levels
//! rows, 24 bands, 10 Hz tracks), generated deterministically with [`write_campaign`] into
//! a temporary folder, then read with [`read_campaign`].
//! Target: under 10 s on the project's 2-core machine. Results: `benches/README.md`.
//!
//! Run: `cargo bench --bench campaign_read` (set `HEMIPRINT_BENCH_FLIGHTS` for a smaller
//! campaign).

use criterion::{Criterion, criterion_group, criterion_main};
use hemiprint::campaign::{MicrophoneIndex, parse_levels, read_campaign, write_campaign};
use std::path::Path;
use std::time::{Duration, Instant};

mod common;

use common::{FRAMES, MICROPHONES, synthetic_campaign};

fn bench(c: &mut Criterion) {
    let flights: usize = std::env::var("HEMIPRINT_BENCH_FLIGHTS")
        .ok()
        .and_then(|s| s.parse().ok())
        .unwrap_or(200);
    let campaign = synthetic_campaign(flights);
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("campaign");
    let start = Instant::now();
    write_campaign(&campaign, &dir).unwrap();
    eprintln!(
        "wrote {flights} flights, {} levels rows, in {:.2} s (including the writer's read-back)",
        flights * FRAMES * MICROPHONES,
        start.elapsed().as_secs_f64()
    );
    let rows = flights * FRAMES * MICROPHONES;

    let mut group = c.benchmark_group("campaign_read");
    group.sample_size(10);
    group.measurement_time(Duration::from_secs(30));
    group.warm_up_time(Duration::from_secs(1));
    group.bench_function(
        format!("read_campaign_{flights}x{MICROPHONES}x{FRAMES}"),
        |b| {
            b.iter(|| {
                let read = read_campaign(&dir).unwrap();
                assert_eq!(read.campaign.flights.len(), flights);
                assert_eq!(
                    read.campaign
                        .flights
                        .iter()
                        .map(|f| f.levels.len())
                        .sum::<usize>(),
                    rows
                );
                read
            })
        },
    );

    // One flight's levels.csv (9600 rows), parsed from memory: the per-file parser alone.
    let levels_path = dir.join("flights/F000/levels.csv");
    let bytes = std::fs::read(&levels_path).unwrap();
    let index = MicrophoneIndex::new(&campaign.microphones, Path::new("microphones.csv"));
    group.measurement_time(Duration::from_secs(5));
    group.sample_size(20);
    group.bench_function("parse_levels_9600_rows", |b| {
        b.iter(|| {
            parse_levels(
                &bytes,
                &levels_path,
                &campaign.bands,
                &index,
                &mut Vec::new(),
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
