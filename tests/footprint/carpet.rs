//! The tabulated carpet kernel (`footprint::carpet`) against the exact per-path predictor
//! on the shipped default database, against a closed-form free field, and across thread
//! counts.

use super::carpet_compare::{compare, compare_epnl, compare_in};
use hemiprint::effects::KeyedInstant;
use hemiprint::footprint::{
    CarpetOptions, CarpetPrediction, Kernel, PredictOptions, Predictor, Receiver, predict_carpet,
};
use hemiprint::interpolation::BlendDomain;

/// `count` instants of the analytic level flight every `step_s`, with their times.
fn timed_states(count: usize, step_s: f64) -> Vec<hemiprint::flight::FlightState> {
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
    states: &[hemiprint::flight::FlightState],
) -> Vec<KeyedInstant> {
    states
        .iter()
        .map(|s| {
            let t = hemiprint::flight::trim(
                &db.helicopter,
                2500.0,
                &hemiprint::domain::Atmosphere::default(),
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
/// `examples/carpet_grid_study.rs` (0.5 s step, 31 x 15 points, 2° grid: SEL worst 0.11 dB;
/// LAmax worst 0.10 dB; LA RMS 0.05 dB over all paths; THEORY.md section 8 §4) with a margin;
/// with the direction fill across conditions the far points, every direction extrapolated,
/// differ in LAmax by up to 0.25 dB (this test's 9 x 5 points), and have their own bound.
#[test]
fn tabulated_carpet_matches_the_exact_predictor_on_the_default_database() {
    let c = compare(2.0, 9, 5, hemiprint::footprint::DEFAULT_GRID_STEP_DEG);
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
    assert_within_the_kernel_bounds(&c, "db");
}

/// The bounds of the tabulated kernel against the exact predictor (the test above),
/// `label` naming the run in a failure.
fn assert_within_the_kernel_bounds(c: &super::carpet_compare::Comparison, label: &str) {
    assert!(c.all_paths > 3000, "{label}");
    assert!(
        c.worst_sel_db <= 0.2,
        "{label}: SEL worst {}",
        c.worst_sel_db
    );
    assert!(c.mean_sel_db <= 0.02, "{label}: SEL mean {}", c.mean_sel_db);
    // LAmax within 0.2 dB where the exposure is mostly from measured directions; at the
    // far points, whose every direction is extrapolated (LAmax 30-45 dB below the peak),
    // the grid's bilinear form of the directivity taken across conditions: 0.3 dB.
    assert!(
        c.worst_lamax_covered_db <= 0.2,
        "{label}: LAmax worst (covered) {}",
        c.worst_lamax_covered_db
    );
    assert!(
        c.worst_lamax_db <= 0.3,
        "{label}: LAmax worst {}",
        c.worst_lamax_db
    );
    assert!(
        c.all_rms_la_db <= 0.1,
        "{label}: LA rms {}",
        c.all_rms_la_db
    );
    assert!(
        c.worst_outside_fraction < 0.05,
        "{label}: outside-direction fraction {}",
        c.worst_outside_fraction
    );
}

#[test]
fn tabulated_carpet_follows_the_amplitude_energy_and_ridge_blends() {
    // The carpet's per-instant emission grid blends the instant's conditions in the
    // database's domain, as the exact predictor does (the ridge rule's exponent from the
    // same key weights): the same bounds as in dB.
    for domain in [
        BlendDomain::Amplitude,
        BlendDomain::Energy,
        BlendDomain::Ridge { width_deg: 4.0 },
    ] {
        let c = compare_in(
            2.0,
            9,
            5,
            hemiprint::footprint::DEFAULT_GRID_STEP_DEG,
            Some(domain),
        );
        assert_within_the_kernel_bounds(&c, &domain.to_string());
    }
}

/// A database whose emission is the same in every direction and at every key, propagated
/// with spreading and absorption only: every received band is the closed form
/// `L0 − 20 lg r − ᾱ_b r` (ᾱ_b the ISO 9613-1 coefficient averaged over the ray's heights,
/// `AbsorptionTable::mean_alpha`), LA its A-weighted sum, and the reception time `τ + r/c`.
#[test]
fn constant_emission_gives_the_closed_form_free_field_level() {
    use hemiprint::acoustics::weighting::band_a_weighting_db;
    use hemiprint::domain::{Atmosphere, Wind};
    use hemiprint::effects::atmospheric_absorption::AbsorptionTable;
    let mut db = super::analytic::synthetic_database("spherical-spreading,atmospheric-absorption");
    let l0 = |b: usize| 95.0 - 0.5 * b as f64;
    for h in &mut db.hemispheres {
        for s in h.samples_mut() {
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
    use hemiprint::domain::{Atmosphere, Wind};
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

/// A key-derivation effect (`transient-wake`) declares that it is not on the path, so the
/// carpet keeps the tabulated kernel.
#[test]
fn a_key_only_effect_keeps_the_tabulated_kernel() {
    use hemiprint::domain::{Atmosphere, Wind};
    let db = super::analytic::synthetic_database("spherical-spreading,transient-wake");
    let predictor = Predictor::new(&db).unwrap();
    let keyed = quasi_steady(&db, &timed_states(6, 1.0));
    let receivers = [Receiver {
        position_m: [0.0, 0.0, 1.2],
        height_m: 1.2,
        flow_resistivity_kpa_s_m2: 200.0,
    }];
    let c = predict_carpet(
        &predictor,
        &keyed,
        2500.0,
        &Atmosphere::default(),
        &Wind::default(),
        &receivers,
        &CarpetOptions::default(),
        &|_| {},
    )
    .unwrap();
    assert_eq!(c.kernel, Kernel::Tabulated);
}

/// An effect list beyond the seed effects (here `wind-refraction`, whose rays bend and whose
/// terms depend on azimuth) is not tabulated: the carpet falls back to the exact per-path
/// predictor, says so, and gives its metrics.
#[test]
fn effects_beyond_the_seed_set_fall_back_to_the_exact_predictor() {
    use hemiprint::domain::{Atmosphere, Wind};
    use hemiprint::footprint::receiver_metrics;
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

/// EPNL comes from the tabulated kernel's own band histories (no second, exact run) and
/// agrees with the exact kernel's within the tabulated kernel's accuracy (THEORY.md section
/// 8 §5) at 95 % of the points. The tone correction is a step function of the band slopes
/// (ICAO Annex 16 Vol. I Appendix 2 §4.3: a slope change of 5 dB flags a tone), so band
/// levels that differ by hundredths of a dB can switch a correction of a few tenths at a
/// point whose SEL and LAmax agree: such points are bounded, not excluded.
#[test]
fn tabulated_epnl_matches_the_exact_kernel() {
    let (differences, mean) = compare_epnl(1.0, 9, 5);
    let count = differences.len();
    let at = |q: f64| differences[((q * count as f64).ceil() as usize).clamp(1, count) - 1];
    eprintln!(
        "EPNL tabulated - exact over {count} points: median {:.3} dB, 95 % {:.3} dB, worst {:.3} dB, mean {mean:+.4} dB",
        at(0.5),
        at(0.95),
        at(1.0)
    );
    assert!(count >= 40, "{count} points with an EPNL");
    assert!(
        at(0.95) < 0.2,
        "95 % of the EPNL differences within {:.3} dB",
        at(0.95)
    );
    assert!(at(1.0) < 0.5, "worst EPNL difference {:.3} dB", at(1.0));
    assert!(mean.abs() < 0.02, "mean EPNL difference {mean:+.4} dB");
}
