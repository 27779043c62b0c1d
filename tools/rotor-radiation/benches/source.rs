//! Cost of one emission instant: the full spectrum of the EC135-like helicopter towards 40
//! directions (the virtual flight test calls this for every emission instant).

use criterion::{Criterion, criterion_group, criterion_main};
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::domain::Helicopter;
use hemiprint::source::{StateHistory, StateSample};
use nalgebra::Vector3;
use rotor_radiation::emission::{
    HelicopterSources, SourceOptions, emission_band_levels, emission_total_band_levels,
    quasi_steady_flight_state,
};
use std::hint::black_box;

fn directions(n: usize) -> Vec<Vector3<f64>> {
    (0..n)
        .map(|k| {
            let th = (5.0 + 80.0 * k as f64 / n as f64).to_radians();
            let ph = (k as f64 * 137.5).to_radians();
            Vector3::new(th.sin() * ph.cos(), th.sin() * ph.sin(), th.cos())
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let h = Helicopter::ec135_like();
    let sources = HelicopterSources::of(&h);
    let state = quasi_steady_flight_state(
        &sources.main_rotor,
        2700.0,
        60.0,
        (-6f64).to_radians(),
        1.1,
        1.225,
        340.3,
    );
    let hist = StateHistory::steady(state).unwrap();
    let grid = BandGrid::standard_50_to_10k();
    let dirs = directions(40);
    let one = directions(1);
    let mut group = c.benchmark_group("emission_instant_40_directions");
    group.sample_size(10);
    for (name, spr, bvi) in [
        ("1024_bvi", 1024, true),
        ("1024_no_bvi", 1024, false),
        ("2048_bvi", 2048, true),
    ] {
        let options = SourceOptions {
            samples_per_revolution: spr,
            include_bvi: bvi,
            ..SourceOptions::default()
        };
        group.bench_function(name, |b| {
            b.iter(|| {
                emission_band_levels(
                    &sources,
                    &hist,
                    0.0,
                    black_box(&dirs),
                    150.0,
                    &grid,
                    &options,
                )
                .unwrap()
            })
        });
    }
    // One direction: the per-instant (direction-independent) cost plus one direction.
    let options = SourceOptions::default();
    // The totals alone (what the virtual flight test calls).
    group.bench_function("1024_bvi_totals", |b| {
        b.iter(|| {
            emission_total_band_levels(
                &sources,
                &hist,
                0.0,
                black_box(&dirs),
                150.0,
                &grid,
                &options,
            )
            .unwrap()
        })
    });
    group.bench_function("1024_bvi_1_direction", |b| {
        b.iter(|| {
            emission_band_levels(
                &sources,
                &hist,
                0.0,
                black_box(&one),
                150.0,
                &grid,
                &options,
            )
            .unwrap()
        })
    });
    // A pitch-up history (the FRAME-D dynamic wake, as the generator's manoeuvres use).
    let pitch_up = StateHistory::new(
        (0..=40)
            .map(|k| {
                let t = -2.0 + 0.05 * k as f64;
                let mut s = state;
                s.tpp_pitch_rate_rad_s = (20f64.to_radians() * (1.0 + t)).max(0.0);
                s.thrust_n *= 1.0 + 0.1 * (1.0 + t).max(0.0);
                StateSample {
                    time_s: t,
                    state: s,
                }
            })
            .collect(),
    )
    .unwrap();
    group.bench_function("1024_bvi_dynamic_wake_1_direction", |b| {
        b.iter(|| {
            emission_band_levels(
                &sources,
                &pitch_up,
                0.0,
                black_box(&one),
                150.0,
                &grid,
                &options,
            )
            .unwrap()
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
