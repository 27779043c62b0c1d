//! A synthetic database whose samples are an analytic field in key and direction: the
//! runtime must reproduce it at every receiver (barycentric weights reproduce linear
//! fields exactly, STYLE.md "Interpolation tested on analytic fields").

use hemiprint::acoustics::bands::BandGrid;
use hemiprint::database::{
    Database, DatabaseMeta, DirectivitySample, EmissionState, FlightRecord, Hemisphere,
};
use hemiprint::domain::{Atmosphere, Ground, Helicopter, Microphone, Wind};
use hemiprint::effects::EffectList;
use hemiprint::flight::{FlightState, trim};
use hemiprint::footprint::{PredictOptions, Predictor, Receiver};
use hemiprint::geometry::{Directivity, directivity_of_ground_vector};
use hemiprint::interpolation::KeyNormalisation;
use nalgebra::Vector3;

/// The field: band `b` level in dB at key `k` (raw) and plane point `(u, v)` (degrees).
pub fn field_db(b: usize, k: [f64; 3], u: f64, v: f64) -> f64 {
    60.0 + 0.5 * b as f64 + 1.5 * k[0] + 2000.0 * k[1] - 20.0 * k[2] + 0.05 * u - 0.03 * v
}

/// A level flight state at 100 m, 40 m/s eastbound.
pub fn state(t: f64) -> FlightState {
    FlightState::steady(
        Vector3::new(-400.0 + 40.0 * t, 0.0, 100.0),
        Vector3::new(40.0, 0.0, 0.0),
    )
}

/// A database with 8 hemispheres on the corners of a box around the key of [`state`],
/// each sampled on a direction grid covering the whole sphere, levels from [`field_db`].
pub fn synthetic_database(effects: &str) -> Database {
    let helicopter = Helicopter::ec135_like();
    let atmosphere = Atmosphere::default();
    let effects = EffectList::parse(effects).unwrap();
    let wind = Wind::default();
    let use_wind = effects.trim_options().use_wind;
    let t = trim(
        &helicopter,
        2500.0,
        &atmosphere,
        use_wind.then_some(&wind),
        &state(0.0),
    );
    let k0 = [
        t.keys.alpha_tpp_deg,
        t.keys.thrust_coefficient,
        t.keys.advance_ratio,
    ];
    let d = [1.0, 0.0005, 0.03];
    let bands = BandGrid::standard_50_to_10k();
    let mut hemispheres = Vec::new();
    for corner in 0..8 {
        let keys: [f64; 3] =
            std::array::from_fn(|i| k0[i] + if corner >> i & 1 == 1 { d[i] } else { -d[i] });
        let mut samples = Vec::new();
        for it in 0..=18 {
            for ip in 0..24 {
                let theta = it as f32 * 10.0;
                let phi = -165.0 + ip as f32 * 15.0;
                if it == 0 && ip > 0 {
                    continue;
                }
                let p = Directivity {
                    theta3_deg: theta as f64,
                    phi3_deg: phi as f64,
                }
                .plane_point();
                samples.push(DirectivitySample {
                    theta3_deg: theta,
                    phi3_deg: phi,
                    mic: 0,
                    reception_s: 0.0,
                    distance_m: 100.0,
                    doppler_factor: 1.0,
                    levels_db: (0..bands.len())
                        .map(|b| field_db(b, keys, p[0], p[1]) as f32)
                        .collect(),
                });
            }
        }
        hemispheres.push(Hemisphere {
            flight: 0,
            t_s: 0.0,
            keys,
            state: EmissionState {
                position_m: [0.0; 3],
                velocity_m_s: [0.0; 3],
                attitude_deg: [0.0; 3],
                airspeed_m_s: 0.0,
                flight_path_angle_deg: 0.0,
                acceleration_along_m_s2: 0.0,
                load_factor: 1.0,
                body_rate_deg_s: [0.0; 3],
                alpha_tpp_rate_deg_s: 0.0,
                sideslip_deg: 0.0,
            },
            samples: samples.into(),
        });
    }
    let keys: Vec<[f64; 3]> = hemispheres.iter().map(|h| h.keys).collect();
    Database {
        meta: DatabaseMeta {
            campaign_name: "synthetic linear field".into(),
            program_version: "test".into(),
            emission_step_s: 0.5,
            frame_s: 0.5,
            background_db: 0.0,
            excluded_flights: vec![],
        },
        bands,
        helicopter,
        effects: effects.infos(),
        normalisation: KeyNormalisation::from_keys(&keys).unwrap(),
        key_metric: Default::default(),
        microphones: vec![Microphone {
            id: "M".into(),
            x_m: 0.0,
            y_m: 0.0,
            ground_z_m: 0.0,
            height_m: 1.2,
            ground: Ground::Grass,
        }],
        flights: vec![FlightRecord {
            id: "F".into(),
            description: String::new(),
            mass_kg: 2500.0,
            atmosphere,
            wind,
        }],
        hemispheres,
        kind: Default::default(),
        condition_blend: Default::default(),
    }
}

fn receivers() -> Vec<Receiver> {
    [(0.0, 0.0), (150.0, -300.0), (-250.0, 500.0), (600.0, 80.0)]
        .iter()
        .map(|&(x, y)| Receiver {
            position_m: [x, y, 1.2],
            height_m: 1.2,
            flow_resistivity_kpa_s_m2: 200.0,
        })
        .collect()
}

fn check(effects: &str, spreading: bool) {
    let db = synthetic_database(effects);
    db.check().unwrap();
    let predictor = Predictor::new(&db).unwrap();
    let states: Vec<FlightState> = (0..5).map(|i| state(i as f64 * 0.5)).collect();
    let rx = receivers();
    let p = predictor
        .predict(
            &states,
            2500.0,
            &Atmosphere::default(),
            &Wind::default(),
            &rx,
            &PredictOptions {
                band_levels: true,
                tabulated_ground: false,
            },
        )
        .unwrap();
    let n = db.bands.len();
    let c = Atmosphere::default().speed_of_sound_m_s_at(0.0);
    for (r, pr) in rx.iter().zip(&p.receivers) {
        for (i, s) in states.iter().enumerate() {
            let key = p.instants[i].keys;
            assert!(!p.instants[i].outside_hull);
            let e = Vector3::from(r.position_m) - s.position_m;
            let dist = e.norm();
            let dir = directivity_of_ground_vector(&s.attitude, &(e / dist));
            let [u, v] = dir.plane_point();
            for b in 0..n {
                let mut want = field_db(b, key, u, v);
                if spreading {
                    want -= 20.0 * dist.log10();
                }
                let got = pr.levels_db[i * n + b];
                // f32 storage of levels and angles: 1e-3 dB.
                assert!(
                    (got - want).abs() < 2e-3,
                    "receiver {r:?} instant {i} band {b}: {got} vs {want}"
                );
            }
            // Reception time τ + r/c (straight ray; c at the mean height of the path).
            let c_path = Atmosphere::default().speed_of_sound_m_s_at(0.5 * (s.position_m.z + 1.2));
            assert!((pr.reception_s[i] - (s.t_s + dist / c_path)).abs() < 1e-9);
            assert!(c_path <= c);
        }
    }
}

#[test]
fn linear_field_is_reproduced_without_propagation_effects() {
    check("none", false);
}

#[test]
fn linear_field_is_reproduced_with_spherical_spreading() {
    check("spherical-spreading", true);
}

#[test]
fn constant_field_gives_constant_la_with_its_a_weighted_sum() {
    let mut db = synthetic_database("none");
    for h in &mut db.hemispheres {
        for s in h.samples_mut() {
            s.levels_db.iter_mut().for_each(|l| *l = 70.0);
            // A hole in one band of some samples must not change a constant field.
            if s.theta3_deg > 90.0 {
                s.levels_db[5] = f32::NAN;
            }
        }
    }
    let predictor = Predictor::new(&db).unwrap();
    let states: Vec<FlightState> = (0..3).map(|i| state(i as f64)).collect();
    let p = predictor
        .predict(
            &states,
            2500.0,
            &Atmosphere::default(),
            &Wind::default(),
            &receivers(),
            &PredictOptions {
                band_levels: true,
                tabulated_ground: false,
            },
        )
        .unwrap();
    // LA of 24 bands at 70 dB: 10 lg Σ 10^{(70 + A_b)/10}, A_b from IEC 61672-1 closed form.
    let a = hemiprint::acoustics::weighting::band_a_weighting_db(&db.bands);
    let want = 10.0
        * a.iter()
            .map(|ab| 10f64.powf((70.0 + ab) / 10.0))
            .sum::<f64>()
            .log10();
    for r in &p.receivers {
        for (&la, l) in r.la_db.iter().zip(r.levels_db.chunks(24)) {
            assert!((la - want).abs() < 1e-9, "{la} vs {want}");
            assert!(l.iter().all(|x| (x - 70.0).abs() < 1e-9));
        }
    }
}
