//! Criterion benchmark of the `transient-wake` key derivation: the cost per emission
//! instant of the `full` effect list over `seed` on a 3 km approach procedure (300 m to
//! 60 m, 60 to 30 m/s, 0.5 s emission steps), one thread. Target: below 1 ms per instant
//! on one core (the wake's budget, THEORY.md section 9 §6). Results: `benches/README.md`,
//! "transient-wake".

use criterion::{Criterion, criterion_group, criterion_main};
use hemiprint::domain::{Atmosphere, Helicopter, Wind};
use hemiprint::effects::{EffectList, KeyContext};
use hemiprint::flight::{ControlPoint, Trajectory, TrimContext};
use std::hint::black_box;

fn bench(c: &mut Criterion) {
    let helicopter = Helicopter::ec135_like();
    let points: Vec<ControlPoint> = (0..5)
        .map(|k| ControlPoint {
            x_m: 0.0,
            y_m: 750.0 * k as f64,
            z_m: 300.0 - 60.0 * k as f64,
            v_m_s: 60.0 - 7.5 * k as f64,
        })
        .collect();
    let procedure = Trajectory::from_control_points(
        &points,
        &TrimContext::new(helicopter.clone(), 2600.0, Atmosphere::default(), None),
    )
    .expect("procedure");
    let atmosphere = Atmosphere::default();
    let wind = Wind::default();
    let context = KeyContext {
        helicopter: &helicopter,
        mass_kg: 2600.0,
        atmosphere: &atmosphere,
        wind: &wind,
    };
    let times = procedure.emission_times(0.5);
    eprintln!("{} emission instants per iteration", times.len());
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .expect("pool");
    let mut group = c.benchmark_group("transient_wake");
    group.sample_size(10);
    for spec in ["seed", "full"] {
        let list = EffectList::parse(spec).expect("effects");
        group.bench_function(format!("derive_keys_{spec}_one_thread"), |b| {
            b.iter(|| pool.install(|| black_box(list.derive_keys(&context, &procedure, &times))))
        });
    }
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
