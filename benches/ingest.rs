//! Ingest: back-propagating a 200-flyover x 40-microphone campaign (the synthetic
//! benchmark campaign of `benches/common`, in memory) into a database with the seed
//! effects; and loading the resulting `.hemi` file. Targets: ingest <= 10 s, load <= 50 ms
//! on the project's 2-core machine. Results: `benches/README.md`.
//!
//! Run: `cargo bench --bench ingest` (`HEMIPRINT_BENCH_FLIGHTS` for a smaller campaign).

mod common;

use common::synthetic_campaign;
use criterion::{Criterion, criterion_group, criterion_main};
use hemiprint::database::{IngestOptions, ingest, read_database, write_database};
use hemiprint::effects::EffectList;
use std::time::Duration;

fn bench(c: &mut Criterion) {
    let flights = std::env::var("HEMIPRINT_BENCH_FLIGHTS")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(200);
    let campaign = synthetic_campaign(flights);
    let effects = EffectList::seed();
    let options = IngestOptions::default();
    let mut group = c.benchmark_group("ingest");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(60));
    group.bench_function(format!("ingest_{flights}_flyovers_seed"), |b| {
        b.iter(|| ingest(&campaign, &effects, &options).unwrap())
    });
    let (db, _) = ingest(&campaign, &effects, &options).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let path = dir.path().join("bench.hemi");
    write_database(&db, &path).unwrap();
    let size = std::fs::metadata(&path).unwrap().len();
    eprintln!(
        "database: {} hemispheres, {} samples, {:.1} MB",
        db.hemispheres.len(),
        db.hemispheres
            .iter()
            .map(|h| h.samples.len())
            .sum::<usize>(),
        size as f64 / 1e6
    );
    group.measurement_time(Duration::from_secs(10));
    group.bench_function("load_database", |b| {
        b.iter(|| read_database(&path).unwrap())
    });
    // The shipped default database (the load target is about this file).
    let shipped = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("database/default.hemi");
    if shipped.exists() {
        group.bench_function("load_shipped_default_database", |b| {
            b.iter(|| read_database(&shipped).unwrap())
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
