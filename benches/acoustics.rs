//! Micro-benchmarks of the acoustics hot paths (criterion): the band-averaged ground effect
//! (the footprint's inner loop), the Faddeeva function, and the per-flight absorption table.

use criterion::{Criterion, criterion_group, criterion_main};
use hemiprint::acoustics::absorption::band_absorption_db_per_m;
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::acoustics::faddeeva::faddeeva;
use hemiprint::acoustics::ground::{GroundBandModel, GroundGeometry, ground_effect_band_db};
use hemiprint::domain::Atmosphere;
use num_complex::Complex64;
use std::hint::black_box;

fn ground(c: &mut Criterion) {
    let grid = BandGrid::standard_50_to_10k();
    let grass = GroundBandModel::new(grid.bands(), 200.0, 340.0).unwrap();
    let rigid = GroundBandModel::new(grid.bands(), f64::INFINITY, 340.0).unwrap();
    let geometries: Vec<GroundGeometry> = (0..64)
        .map(|i| GroundGeometry {
            source_height_m: 30.0 + 2.0 * i as f64,
            receiver_height_m: if i % 2 == 0 { 1.2 } else { 0.01 },
            horizontal_distance_m: 25.0 * i as f64,
        })
        .collect();
    let mut out = vec![0.0; grid.len()];
    c.bench_function("ground spectrum 24 bands grass (per geometry)", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % geometries.len();
            grass.spectrum_db(black_box(&geometries[k]), &mut out);
            black_box(out[0])
        })
    });
    c.bench_function("ground spectrum 24 bands rigid (per geometry)", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % geometries.len();
            rigid.spectrum_db(black_box(&geometries[k]), &mut out);
            black_box(out[0])
        })
    });
    let band = grid.bands()[12];
    c.bench_function("ground_effect_band_db one band, no precompute", |b| {
        b.iter(|| ground_effect_band_db(black_box(band), black_box(&geometries[7]), 200.0, 340.0))
    });
}

fn special(c: &mut Criterion) {
    let zs: Vec<Complex64> = (0..64)
        .map(|i| Complex64::new(0.2 * i as f64, 0.1 * (i % 9) as f64 - 0.3))
        .collect();
    c.bench_function("faddeeva (mixed regions)", |b| {
        let mut k = 0;
        b.iter(|| {
            k = (k + 1) % zs.len();
            faddeeva(black_box(zs[k]))
        })
    });
    let grid = BandGrid::standard_50_to_10k();
    let atm = Atmosphere::default();
    c.bench_function("band_absorption_db_per_m 24 bands", |b| {
        b.iter(|| band_absorption_db_per_m(black_box(&grid), black_box(&atm)))
    });
}

criterion_group!(benches, ground, special);
criterion_main!(benches);
