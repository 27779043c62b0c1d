//! The tabulated carpet kernel (`footprint::carpet`) against the exact per-path predictor
//! on the shipped default database, against a closed-form free field, and across thread
//! counts.

use hemiprint::database::file::read_database;
use hemiprint::effects::{KeyContext, KeyedInstant};
use hemiprint::flight::procedure::Procedure;
use hemiprint::footprint::carpet::{CarpetOptions, CarpetPrediction, Kernel, predict_carpet};
use hemiprint::footprint::predictor::{PredictOptions, Predictor, Receiver};

/// The example approach on the default database, every `step_s` seconds, onto an
/// `nx` x `ny` carpet over the example's own carpet extent.
fn approach(
    step_s: f64,
    nx: usize,
    ny: usize,
) -> (Predictor, Vec<KeyedInstant>, Procedure, Vec<Receiver>) {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let db = read_database(&root.join("database/default.hemi")).unwrap();
    let procedure = Procedure::from_file(&root.join("examples/approach_6deg_decel.toml")).unwrap();
    let trajectory = procedure.trajectory().unwrap();
    let predictor = Predictor::new(&db).unwrap();
    let context = KeyContext {
        helicopter: &db.helicopter,
        mass_kg: procedure.mass_kg,
        atmosphere: &procedure.atmosphere,
        wind: &procedure.wind,
    };
    let keyed =
        predictor
            .effects()
            .derive_keys(&context, &trajectory, &trajectory.emission_times(step_s));
    let mut receivers = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let x = -8000.0 + 9000.0 * i as f64 / (nx - 1) as f64;
            let y = -2000.0 + 4000.0 * j as f64 / (ny - 1) as f64;
            receivers.push(Receiver {
                position_m: [x, y, 1.2],
                height_m: 1.2,
                flow_resistivity_kpa_s_m2: 200.0,
            });
        }
    }
    (predictor, keyed, procedure, receivers)
}

fn carpet(
    predictor: &Predictor,
    keyed: &[KeyedInstant],
    p: &Procedure,
    receivers: &[Receiver],
    options: &CarpetOptions,
) -> CarpetPrediction {
    predict_carpet(
        predictor,
        keyed,
        p.mass_kg,
        &p.atmosphere,
        &p.wind,
        receivers,
        options,
        &|_| {},
    )
    .unwrap()
}

/// Statistics of the tabulated kernel against the exact one: per-path LA on interior
/// directions (within 40 dB of the point's LAmax), SEL and LAmax per point.
struct Comparison {
    paths: usize,
    worst_la_db: f64,
    rms_la_db: f64,
    all_paths: usize,
    all_worst_la_db: f64,
    all_rms_la_db: f64,
    worst_sel_db: f64,
    mean_sel_db: f64,
    worst_lamax_db: f64,
    mean_lamax_db: f64,
    /// Largest difference of a point's `outside_direction_fraction`.
    worst_outside_fraction: f64,
}

fn compare(step_s: f64, nx: usize, ny: usize, grid_step_deg: f64) -> Comparison {
    let (predictor, keyed, p, receivers) = approach(step_s, nx, ny);
    let fast = carpet(
        &predictor,
        &keyed,
        &p,
        &receivers,
        &CarpetOptions {
            grid_step_deg,
            time_histories: true,
            ..CarpetOptions::default()
        },
    );
    assert_eq!(fast.kernel, Kernel::Tabulated);
    let exact = predictor
        .predict_keyed(
            &keyed,
            p.mass_kg,
            &p.atmosphere,
            &p.wind,
            &receivers,
            &PredictOptions {
                band_levels: false,
                tabulated_ground: true,
            },
        )
        .unwrap();
    let exact_metrics = carpet(
        &predictor,
        &keyed,
        &p,
        &receivers,
        &CarpetOptions {
            exact: true,
            ..CarpetOptions::default()
        },
    );
    assert_eq!(exact_metrics.kernel, Kernel::Exact);
    let (mut paths, mut worst_la, mut sum2) = (0usize, 0.0f64, 0.0);
    let (mut all, mut all_worst, mut all_sum2) = (0usize, 0.0f64, 0.0);
    for (f, e) in fast.points.iter().zip(&exact.receivers) {
        assert_eq!(f.reception_s.len(), e.reception_s.len());
        let lamax = e.la_db.iter().copied().fold(f64::NAN, f64::max);
        for i in 0..e.la_db.len() {
            assert!((f.reception_s[i] - e.reception_s[i]).abs() < 1e-5);
            if e.la_db[i].is_nan() || e.la_db[i] <= lamax - 40.0 {
                continue;
            }
            let d = f.la_db[i] - e.la_db[i];
            all += 1;
            all_worst = all_worst.max(d.abs());
            all_sum2 += d * d;
            if e.direction_outside[i] {
                continue;
            }
            paths += 1;
            worst_la = worst_la.max(d.abs());
            sum2 += d * d;
        }
    }
    let (mut worst_sel, mut sum_sel, mut worst_lamax, mut sum_lamax) = (0.0f64, 0.0, 0.0f64, 0.0);
    let mut worst_outside = 0.0f64;
    for (f, e) in fast.points.iter().zip(&exact_metrics.points) {
        let ds = (f.metrics.sel_db - e.metrics.sel_db).abs();
        let dl = (f.metrics.lamax_db - e.metrics.lamax_db).abs();
        assert!(
            ds.is_finite() && dl.is_finite(),
            "{:?} vs {:?}",
            f.metrics,
            e.metrics
        );
        worst_sel = worst_sel.max(ds);
        worst_lamax = worst_lamax.max(dl);
        sum_sel += ds;
        sum_lamax += dl;
        worst_outside = worst_outside.max(
            (f.metrics.outside_direction_fraction - e.metrics.outside_direction_fraction).abs(),
        );
        assert_eq!(
            f.metrics.outside_hull_fraction > 0.0,
            e.metrics.outside_hull_fraction > 0.0
        );
    }
    let count = fast.points.len() as f64;
    Comparison {
        paths,
        worst_la_db: worst_la,
        rms_la_db: (sum2 / paths.max(1) as f64).sqrt(),
        all_paths: all,
        all_worst_la_db: all_worst,
        all_rms_la_db: (all_sum2 / all.max(1) as f64).sqrt(),
        worst_sel_db: worst_sel,
        mean_sel_db: sum_sel / count,
        worst_lamax_db: worst_lamax,
        mean_lamax_db: sum_lamax / count,
        worst_outside_fraction: worst_outside,
    }
}

/// The grid-spacing study behind DEFAULT_GRID_STEP_DEG (run in release:
/// `cargo test --release --test tests carpet_accuracy_study -- --ignored --nocapture`).
#[test]
#[ignore]
fn carpet_accuracy_study() {
    for step in [1.0, 2.0, 3.0] {
        let t0 = std::time::Instant::now();
        let c = compare(0.5, 31, 15, step);
        eprintln!(
            "grid {step} deg: {} interior paths, LA worst {:.3} rms {:.4} dB; all {} paths: worst {:.3} rms {:.4}; SEL worst {:.3} mean {:.4}; LAmax worst {:.3} mean {:.4}; outside-direction fraction worst difference {:.3} ({:.1} s)",
            c.paths,
            c.worst_la_db,
            c.rms_la_db,
            c.all_paths,
            c.all_worst_la_db,
            c.all_rms_la_db,
            c.worst_sel_db,
            c.mean_sel_db,
            c.worst_lamax_db,
            c.mean_lamax_db,
            c.worst_outside_fraction,
            t0.elapsed().as_secs_f64()
        );
    }
}

/// `count` instants of the analytic level flight every `step_s`, with their times.
fn timed_states(count: usize, step_s: f64) -> Vec<hemiprint::flight::state::FlightState> {
    (0..count)
        .map(|i| {
            let t = i as f64 * step_s;
            let mut s = super::analytic::state(t);
            s.t_s = t;
            s
        })
        .collect()
}

/// Quasi-steady keyed instants of `states` (the trim ingest uses, no wind).
fn quasi_steady(
    db: &hemiprint::database::Database,
    states: &[hemiprint::flight::state::FlightState],
) -> Vec<KeyedInstant> {
    states
        .iter()
        .map(|s| {
            let t = hemiprint::flight::trim::trim(
                &db.helicopter,
                2500.0,
                &hemiprint::domain::atmosphere::Atmosphere::default(),
                None,
                s,
            );
            KeyedInstant {
                state: *s,
                trim: t,
                keys: t.keys,
            }
        })
        .collect()
}

/// The tabulated kernel against the exact per-path predictor (ground tabulated in both, as
/// the job has it) for the example approach on the shipped default database, 2 s emission
/// step, 9 x 5 carpet points over the example's carpet. Bounds from the release-mode study
/// above (0.5 s step, 31 x 15 points, 2° grid: SEL worst 0.10 dB, mean 0.0014 dB; LAmax
/// worst 0.09 dB; interior-direction LA worst 0.25 dB, RMS 0.03 dB) with a margin.
#[test]
fn tabulated_carpet_matches_the_exact_predictor_on_the_default_database() {
    let c = compare(
        2.0,
        9,
        5,
        hemiprint::footprint::carpet::DEFAULT_GRID_STEP_DEG,
    );
    eprintln!(
        "{} interior paths: LA worst {:.3} rms {:.4}; {} paths: worst {:.3} rms {:.4}; SEL worst {:.3} mean {:.4}; LAmax worst {:.3} mean {:.4}",
        c.paths,
        c.worst_la_db,
        c.rms_la_db,
        c.all_paths,
        c.all_worst_la_db,
        c.all_rms_la_db,
        c.worst_sel_db,
        c.mean_sel_db,
        c.worst_lamax_db,
        c.mean_lamax_db
    );
    assert!(c.all_paths > 3000);
    assert!(c.worst_sel_db <= 0.2, "SEL worst {}", c.worst_sel_db);
    assert!(c.mean_sel_db <= 0.02, "SEL mean {}", c.mean_sel_db);
    assert!(c.worst_lamax_db <= 0.2, "LAmax worst {}", c.worst_lamax_db);
    assert!(c.all_rms_la_db <= 0.1, "LA rms {}", c.all_rms_la_db);
    assert!(
        c.worst_outside_fraction < 0.05,
        "outside-direction fraction {}",
        c.worst_outside_fraction
    );
}

/// A database whose emission is the same in every direction and at every key, propagated
/// with spreading and absorption only: every received band is the closed form
/// `L0 − 20 lg r − ᾱ_b r` (ᾱ_b the ISO 9613-1 coefficient averaged over the ray's heights,
/// `AbsorptionTable::mean_alpha`), LA its A-weighted sum, and the reception time `τ + r/c`.
#[test]
fn constant_emission_gives_the_closed_form_free_field_level() {
    use hemiprint::acoustics::weighting::band_a_weighting_db;
    use hemiprint::domain::atmosphere::{Atmosphere, Wind};
    use hemiprint::effects::atmospheric_absorption::AbsorptionTable;
    let mut db = super::analytic::synthetic_database("spherical-spreading,atmospheric-absorption");
    let l0 = |b: usize| 95.0 - 0.5 * b as f64;
    for h in &mut db.hemispheres {
        for s in &mut h.samples {
            for (b, l) in s.levels_db.iter_mut().enumerate() {
                *l = l0(b) as f32;
            }
        }
    }
    let predictor = Predictor::new(&db).unwrap();
    let states = timed_states(9, 2.0);
    let keyed = quasi_steady(&db, &states);
    let receivers: Vec<Receiver> = [(0.0, 0.0), (350.0, -420.0), (-900.0, 1300.0)]
        .iter()
        .map(|&(x, y)| Receiver {
            position_m: [x, y, 1.2],
            height_m: 1.2,
            flow_resistivity_kpa_s_m2: 200.0,
        })
        .collect();
    let c = predict_carpet(
        &predictor,
        &keyed,
        2500.0,
        &Atmosphere::default(),
        &Wind::default(),
        &receivers,
        &CarpetOptions {
            time_histories: true,
            ..CarpetOptions::default()
        },
        &|_| {},
    )
    .unwrap();
    assert_eq!(c.kernel, Kernel::Tabulated);
    let atmosphere = Atmosphere::default();
    let absorption = AbsorptionTable::new(&db.bands, &atmosphere);
    let a = band_a_weighting_db(&db.bands);
    for (r, point) in receivers.iter().zip(&c.points) {
        assert_eq!(point.la_db.len(), states.len());
        for (i, s) in states.iter().enumerate() {
            let d = nalgebra::Vector3::from(r.position_m) - s.position_m;
            let dist = d.norm();
            let energy: f64 = (0..db.bands.len())
                .map(|b| {
                    let alpha = absorption.mean_alpha(b, 1.2, s.position_m.z);
                    10f64.powf((l0(b) - 20.0 * dist.log10() - alpha * dist + a[b]) / 10.0)
                })
                .sum();
            let want = 10.0 * energy.log10();
            let got = point.la_db[i];
            assert!(
                (got - want).abs() < 0.005,
                "{r:?} instant {i}: {got} vs {want}"
            );
            let c_path = atmosphere.speed_of_sound_m_s_at(0.5 * (s.position_m.z + 1.2));
            assert!((point.reception_s[i] - (s.t_s + dist / c_path)).abs() < 1e-4);
        }
        let lamax = point.la_db.iter().copied().fold(f64::NAN, f64::max);
        assert!((point.metrics.lamax_db - lamax).abs() < 1e-9);
        assert_eq!(point.metrics.outside_direction_fraction, 0.0);
    }
}

/// Bit-identical carpets (metrics, LA(t), spectra) on rayon pools of 1 and 2 threads.
#[test]
fn tabulated_carpet_is_bit_identical_on_one_and_two_threads() {
    use hemiprint::domain::atmosphere::{Atmosphere, Wind};
    let db = super::analytic::synthetic_database("seed");
    let predictor = Predictor::new(&db).unwrap();
    let states = timed_states(20, 0.5);
    let keyed = quasi_steady(&db, &states);
    // More receivers than one chunk, two ground classes.
    let receivers: Vec<Receiver> = (0..700)
        .map(|i| Receiver {
            position_m: [-600.0 + 2.0 * i as f64, 37.0 * (i % 11) as f64 - 200.0, 1.2],
            height_m: 1.2,
            flow_resistivity_kpa_s_m2: if i % 3 == 0 { 200_000.0 } else { 200.0 },
        })
        .collect();
    let run = |threads: usize| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| {
                predict_carpet(
                    &predictor,
                    &keyed,
                    2500.0,
                    &Atmosphere::default(),
                    &Wind::default(),
                    &receivers,
                    &CarpetOptions {
                        time_histories: true,
                        spectra: true,
                        ..CarpetOptions::default()
                    },
                    &|_| {},
                )
                .unwrap()
            })
    };
    let bits = |c: &CarpetPrediction| -> Vec<u64> {
        let mut out = Vec::new();
        for p in &c.points {
            let m = &p.metrics;
            for x in [
                m.lamax_db,
                m.sel_db,
                m.sel_10db_down_db,
                m.oaspl_max_db,
                m.t_lamax_s,
                m.outside_direction_fraction,
                m.max_direction_distance_deg,
            ] {
                out.push(x.to_bits());
            }
            out.extend(p.reception_s.iter().map(|x| x.to_bits()));
            out.extend(p.la_db.iter().map(|x| x.to_bits()));
            out.extend(p.spectrum_db.iter().map(|x| x.to_bits()));
        }
        out
    };
    let one = run(1);
    assert_eq!(one.kernel, Kernel::Tabulated);
    assert!(one.points.iter().all(|p| p.metrics.sel_db.is_finite()));
    assert_eq!(bits(&one), bits(&run(2)));
}

/// An effect list beyond the seed effects (here `wind-refraction`, whose rays bend and whose
/// terms depend on azimuth) is not tabulated: the carpet falls back to the exact per-path
/// predictor, says so, and gives its metrics.
#[test]
fn effects_beyond_the_seed_set_fall_back_to_the_exact_predictor() {
    use hemiprint::domain::atmosphere::{Atmosphere, Wind};
    use hemiprint::footprint::metrics::receiver_metrics;
    let db = super::analytic::synthetic_database("spherical-spreading,wind-refraction");
    let predictor = Predictor::new(&db).unwrap();
    let states = timed_states(6, 1.0);
    let keyed = quasi_steady(&db, &states);
    let receivers: Vec<Receiver> = [(0.0, 0.0), (300.0, -250.0)]
        .iter()
        .map(|&(x, y)| Receiver {
            position_m: [x, y, 1.2],
            height_m: 1.2,
            flow_resistivity_kpa_s_m2: 200.0,
        })
        .collect();
    let (atmosphere, wind) = (Atmosphere::default(), Wind::default());
    let c = predict_carpet(
        &predictor,
        &keyed,
        2500.0,
        &atmosphere,
        &wind,
        &receivers,
        &CarpetOptions::default(),
        &|_| {},
    )
    .unwrap();
    assert_eq!(c.kernel, Kernel::Exact);
    let exact = predictor
        .predict_keyed(
            &keyed,
            2500.0,
            &atmosphere,
            &wind,
            &receivers,
            &PredictOptions {
                band_levels: false,
                tabulated_ground: true,
            },
        )
        .unwrap();
    for (p, e) in c.points.iter().zip(&exact.receivers) {
        let m = receiver_metrics(&exact.instants, e);
        assert!(m.sel_db.is_finite());
        assert_eq!(p.metrics.sel_db.to_bits(), m.sel_db.to_bits());
        assert_eq!(p.metrics.lamax_db.to_bits(), m.lamax_db.to_bits());
    }
}
