//! `wind-refraction` cost against straight rays (target: within 5x), criterion.
//!
//! - `carpet/*`: one emission instant to a 101 x 101 carpet (100 m spacing, 10 km
//!   square, microphones at 1.2 m) from three source heights (60, 150, 400 m): 30 603
//!   paths per iteration through `Propagator::terms`, with the `seed` list and with
//!   `seed,wind-refraction`, and with spreading alone versus refraction and spreading
//!   (geometry only). The refraction table is built during warm-up (once per flight).
//! - `table/build_0_to_500_m`: the cold cost of one flight's table for one receiver
//!   height over source heights 0-500 m, all 17 azimuth nodes and every range (what a footprint of a
//!   procedure below 500 m touches at most).

use criterion::{Criterion, criterion_group, criterion_main};
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::domain::{Atmosphere, Wind};
use hemiprint::effects::wind_refraction::{AZIMUTH_NODES, node_along_wind};
use hemiprint::effects::{EffectList, PropagationSetup};
use hemiprint::propagation::{PathGeometry, Propagator};
use nalgebra::Vector3;
use std::hint::black_box;
use std::time::Duration;

fn flight() -> (BandGrid, Atmosphere, Wind) {
    let atmosphere = Atmosphere {
        temperature_lapse_k_per_m: -0.0065,
        ..Atmosphere::default()
    };
    let wind = Wind {
        speed_m_s: 5.0,
        from_deg: 250.0,
        reference_height_m: 10.0,
        shear_exponent: 0.2,
    };
    (BandGrid::standard_50_to_10k(), atmosphere, wind)
}

fn propagator(effects: &str) -> Propagator {
    let (bands, atmosphere, wind) = flight();
    let setup = PropagationSetup {
        bands: &bands,
        atmosphere: &atmosphere,
        wind: &wind,
        flow_resistivities_kpa_s_m2: &[200.0],
    };
    EffectList::parse(effects)
        .unwrap()
        .propagator(&setup)
        .unwrap()
}

fn carpet_paths() -> Vec<PathGeometry> {
    let mut paths = Vec::new();
    for z in [60.0, 150.0, 400.0] {
        for i in 0..101 {
            for j in 0..101 {
                let observer =
                    Vector3::new(-5000.0 + 100.0 * i as f64, -5000.0 + 100.0 * j as f64, 1.2);
                paths.push(PathGeometry::new(
                    Vector3::new(13.0, -7.0, z),
                    Vector3::new(40.0, 0.0, -2.0),
                    observer,
                    1.2,
                    200.0,
                ));
            }
        }
    }
    paths
}

fn carpet(c: &mut Criterion) {
    let paths = carpet_paths();
    let mut group = c.benchmark_group("carpet");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(8));
    for effects in [
        "seed",
        "seed,wind-refraction",
        "spherical-spreading",
        "wind-refraction,spherical-spreading",
    ] {
        let p = propagator(effects);
        group.bench_function(effects, |b| {
            b.iter(|| {
                let mut sum = 0.0;
                for path in &paths {
                    sum += p.terms(black_box(path)).level_db[10];
                }
                black_box(sum)
            })
        });
    }
    group.finish();
}

fn table(c: &mut Criterion) {
    let mut group = c.benchmark_group("table");
    group
        .sample_size(10)
        .measurement_time(Duration::from_secs(20));
    // One path per (height node, azimuth node) touches every node once.
    let mut paths = Vec::new();
    for z in (0..=500).step_by(5) {
        for k in 0..AZIMUTH_NODES {
            // Compass azimuth of the path: the wind (from 250°) blows towards 70°.
            let az = (70.0f64.to_radians()) + node_along_wind(k).acos();
            paths.push(PathGeometry::new(
                Vector3::new(0.0, 0.0, z as f64 + 0.5),
                Vector3::zeros(),
                Vector3::new(1000.0 * az.sin(), 1000.0 * az.cos(), 1.2),
                1.2,
                200.0,
            ));
        }
    }
    group.bench_function("build_0_to_500_m", |b| {
        b.iter(|| {
            let p = propagator("wind-refraction");
            let mut sum = 0.0;
            for path in &paths {
                sum += p.terms(path).ray.travel_time_s;
            }
            black_box(sum)
        })
    });
    group.finish();
}

criterion_group!(benches, carpet, table);
criterion_main!(benches);
