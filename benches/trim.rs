//! Criterion benchmark of the trim: 1 M flight states per iteration (target: < 1 s).

use criterion::{Criterion, criterion_group, criterion_main};
use hemiprint::domain::{Atmosphere, Helicopter, Wind};
use hemiprint::flight::{FlightState, trim};
use nalgebra::Vector3;
use std::hint::black_box;

/// One million varied states: speeds 0..75 m/s, path angles -15..+10°, accelerations
/// ±0.15 g, heights 0..600 m (covering every inflow branch).
fn states() -> Vec<FlightState> {
    (0..1_000_000u32)
        .map(|i| {
            let f = |k: u32, m: u32| ((i.wrapping_mul(k) % m) as f64) / m as f64;
            let v = 75.0 * f(2_654_435_761, 1009);
            let gamma = (-15.0 + 25.0 * f(40_503, 997)).to_radians();
            let mut s = FlightState::steady(
                Vector3::new(0.0, 0.0, 600.0 * f(69_069, 991)),
                Vector3::new(v * gamma.cos(), 0.3 * v * f(7, 13), v * gamma.sin()),
            );
            s.acceleration_m_s2 =
                Vector3::new(1.5 * (f(31, 101) - 0.5), 0.0, 0.5 * (f(17, 89) - 0.5));
            s
        })
        .collect()
}

fn bench(c: &mut Criterion) {
    let h = Helicopter::ec135_like();
    let atmosphere = Atmosphere {
        temperature_lapse_k_per_m: -0.0065,
        ..Atmosphere::default()
    };
    let wind = Wind {
        speed_m_s: 5.0,
        from_deg: 250.0,
        reference_height_m: 10.0,
        shear_exponent: 0.14,
    };
    let states = states();
    let mut group = c.benchmark_group("trim");
    group.sample_size(10);
    group.bench_function("1M states, wind-trim", |b| {
        b.iter(|| {
            let mut acc = 0.0;
            for s in &states {
                let t = trim(&h, 2550.0, &atmosphere, Some(&wind), black_box(s));
                acc += t.keys.alpha_tpp_deg + t.power.total_w();
            }
            black_box(acc)
        })
    });
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
