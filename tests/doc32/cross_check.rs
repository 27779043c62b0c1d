//! hemiprint's Doc 32 pieces give phonometry's numbers.

use super::{numbers, reference};
use hemiprint::interpolation::{FlightConditionIndex, HemisphereGrid};

#[test]
fn flight_condition_weights_match_phonometry() {
    let r = reference();
    let conditions: Vec<[f64; 2]> = r["conditions"]
        .as_array()
        .unwrap()
        .iter()
        .map(|c| {
            let c = numbers(c);
            [c[0], c[1]]
        })
        .collect();
    let index = FlightConditionIndex::new(&conditions, 2.0).unwrap();
    for case in r["condition_weights"].as_array().unwrap() {
        let q = numbers(&case["query"]);
        let expected: Vec<(usize, f64)> = case["weights"]
            .as_array()
            .unwrap()
            .iter()
            .map(|w| (w[0].as_u64().unwrap() as usize, w[1].as_f64().unwrap()))
            .collect();
        let got = index.locate(q[0], q[1]);
        assert_eq!(got.weights.len(), expected.len(), "query {q:?}: {got:?}");
        for (g, e) in got.weights.iter().zip(&expected) {
            assert_eq!(g.0, e.0, "query {q:?}: {got:?} vs {expected:?}");
            assert!(
                (g.1 - e.1).abs() < 1e-12,
                "query {q:?}: {got:?} vs {expected:?}"
            );
        }
    }
}

/// The reference values' atmosphere (24.916 °C, where hemiprint's speed of sound is Doc
/// 32's 346.1 m/s).
fn reference_atmosphere() -> hemiprint::domain::Atmosphere {
    let atm = &reference()["atmosphere"];
    hemiprint::domain::Atmosphere {
        temperature_c: atm["temperature_c"].as_f64().unwrap(),
        relative_humidity_pct: atm["relative_humidity_pct"].as_f64().unwrap(),
        pressure_kpa: atm["pressure_kpa"].as_f64().unwrap(),
        temperature_lapse_k_per_m: 0.0,
    }
}

/// The reference hemisphere as a [`HemisphereGrid`].
pub(crate) fn reference_grid() -> HemisphereGrid {
    let h = &reference()["hemisphere"];
    let bands = reference()["band_indices"].as_array().unwrap().len();
    let levels: Vec<f32> = numbers(&h["levels_db"]).iter().map(|&x| x as f32).collect();
    HemisphereGrid::new(
        numbers(&h["azimuth_deg"]),
        numbers(&h["polar_deg"]),
        levels,
        bands,
    )
    .unwrap()
}

#[test]
fn hemisphere_gap_fill_and_lookup_match_phonometry() {
    let grid = reference_grid();
    let mut out = vec![0.0; grid.bands()];
    for case in reference()["lookups"].as_array().unwrap() {
        let (a, p) = (
            case["azimuth_deg"].as_f64().unwrap(),
            case["polar_deg"].as_f64().unwrap(),
        );
        grid.lookup_db(a, p, &mut out);
        for (b, (g, e)) in out.iter().zip(numbers(&case["levels_db"])).enumerate() {
            // The grid holds f32 levels: 1e-5 dB.
            assert!(
                (g - e).abs() < 2e-5 || (g.is_nan() && e.is_nan()),
                "({a}, {p}) band {b}: {g} vs {e}"
            );
        }
    }
}

/// The 24 reference geometries' terms from hemiprint (spreading + absorption re the 60 m
/// sphere, ground), minus phonometry's: `(spreading_absorption, ground)` differences per
/// geometry and band, dB.
fn propagation_differences(effects: &str) -> Vec<(String, Vec<f64>, Vec<f64>)> {
    use hemiprint::acoustics::bands::BandGrid;
    use hemiprint::app::{PropagationInput, calculate};
    use hemiprint::domain::Ground;
    use hemiprint::domain::Wind;
    use hemiprint::effects::EffectList;
    use nalgebra::Vector3;
    let r = reference();
    let atmosphere = reference_atmosphere();
    let bands = BandGrid::standard_50_to_10k();
    assert_eq!(numbers(&r["band_indices"]).len(), bands.len());
    let list = EffectList::parse(effects).unwrap();
    let mut out = Vec::new();
    for g in r["propagation"].as_array().unwrap() {
        let hs = g["source_height_m"].as_f64().unwrap();
        let dp = g["horizontal_distance_m"].as_f64().unwrap();
        let hr = g["receiver_height_m"].as_f64().unwrap();
        let sigma = g["flow_resistivity_pa_s_m2"].as_f64().unwrap() / 1e3;
        let input = PropagationInput {
            source_m: Vector3::new(dp, 0.0, hs),
            source_velocity_m_s: Vector3::zeros(),
            observer_xy_m: [0.0, 0.0],
            observer_ground_z_m: 0.0,
            observer_height_m: hr,
            ground: Ground::FlowResistivity(sigma),
            atmosphere,
            wind: Wind::default(),
            bands: bands.clone(),
            emitted_db: vec![0.0; bands.len()],
        };
        let report = calculate(&input, &list).unwrap();
        let distance = g["distance_m"].as_f64().unwrap();
        let absorption = numbers(&g["absorption_db"]);
        let ground = numbers(&g["ground_db"]);
        let spreading = g["spreading_db"].as_f64().unwrap();
        let (mut free, mut reflected) = (Vec::new(), Vec::new());
        for (b, row) in report.bands.iter().enumerate() {
            let term = |name: &str| {
                row.terms_db
                    .iter()
                    .find(|(n, _)| n == name)
                    .map_or(0.0, |(_, v)| *v)
            };
            // Doc 32's terms are re the 60 m sphere, whose absorption the hemisphere
            // includes: hemiprint's 1 m terms + 20 lg 60 + alpha 60.
            let alpha = -absorption[b] / (distance - 60.0);
            let doc32 = spreading + absorption[b] - 20.0 * 60f64.log10() - alpha * 60.0;
            let absorption = term("atmospheric-absorption") + term("doc32-absorption");
            free.push(term("spherical-spreading") + absorption - doc32);
            reflected.push(term("ground-reflection") + term("doc32-ground") - ground[b]);
        }
        out.push((
            format!("hs {hs} dp {dp} hr {hr} sigma {sigma}"),
            free,
            reflected,
        ));
    }
    out
}

/// Per band, hemiprint's path terms beside Doc 32's (at the atmosphere where both have
/// the speed of sound 346.1 m/s). Two differences remain, both hemiprint's physics, stated
/// in THEORY.md section 14: the absorption of a stratified atmosphere (the pressure falls
/// with height, hydrostatic; Doc 32 holds the ground's), which grows with source height and
/// path length (0.25 dB in the 10 kHz band over 1.8 km from 400 m, where that band is 180 dB
/// down; below 0.02 dB from 30 m); and the one-third-octave average of the ground
/// interference, integrated over the band where Doc 32 takes the analytic in-band factor
/// with the reflection coefficient at the centre frequency (up to 0.25 dB in interference
/// dips, 0.02 dB rms).
#[test]
fn propagation_terms_beside_phonometry() {
    let d = propagation_differences("spherical-spreading,atmospheric-absorption,ground-reflection");
    assert_eq!(d.len(), 24);
    let (mut sum2, mut count) = (0.0, 0);
    for (what, free, ground) in &d {
        let low = what.starts_with("hs 30 ");
        for (b, (f, g)) in free.iter().zip(ground).enumerate() {
            let free_limit = if low { 0.02 } else { 0.3 };
            assert!(
                f.abs() < free_limit,
                "{what} band {b}: spreading + absorption {f} dB"
            );
            assert!(g.abs() < 0.3, "{what} band {b}: ground {g} dB");
            sum2 += g * g;
            count += 1;
        }
    }
    let rms = (sum2 / count as f64).sqrt();
    assert!(rms < 0.05, "ground term rms difference {rms} dB");
}

/// With the Doc 32 conventions selected (the `doc32` preset: uniform absorption of the
/// ground's air, the guidance's ground term at 346.1 m/s, no Doppler), every per-band term
/// at the 24 geometries is phonometry's within 0.05 dB.
#[test]
fn propagation_terms_with_the_doc32_conventions_match_phonometry() {
    let d = propagation_differences("doc32");
    assert_eq!(d.len(), 24);
    let mut worst: f64 = 0.0;
    for (what, free, ground) in &d {
        for (b, (f, g)) in free.iter().zip(ground).enumerate() {
            assert!(
                f.abs() < 0.05,
                "{what} band {b}: spreading + absorption {f} dB"
            );
            assert!(g.abs() < 0.05, "{what} band {b}: ground {g} dB");
            worst = worst.max(f.abs()).max(g.abs());
        }
    }
    println!("worst per-band difference with the Doc 32 conventions: {worst:.2e} dB");
}

/// A Doc 32 database of the reference hemisphere alone, flown at `(40 m/s, 0°)`, with its
/// absorption out to 60 m in the reference atmosphere.
pub(crate) fn reference_database(effects: &str) -> hemiprint::database::Database {
    use hemiprint::acoustics::bands::BandGrid;
    use hemiprint::database::{Database, Doc32Hemisphere, Doc32Set};
    use hemiprint::domain::Helicopter;
    use hemiprint::effects::EffectList;
    let r = reference();
    let h = &r["hemisphere"];
    let hemisphere = Doc32Hemisphere {
        name: "V40_G0".into(),
        airspeed_m_s: 40.0,
        path_angle_deg: 0.0,
        mass_kg: None,
        rotor_speed_rpm: None,
        reference_distance_m: 60.0,
        reference_atmosphere: reference_atmosphere(),
        azimuth_deg: numbers(&h["azimuth_deg"]),
        polar_deg: numbers(&h["polar_deg"]),
        levels_db: numbers(&h["levels_db"]).iter().map(|&x| x as f32).collect(),
    };
    let set = Doc32Set {
        hemispheres: vec![hemisphere],
        scaling_factor: 2.0,
    };
    Database::from_doc32(
        "phonometry reference hemisphere",
        set,
        BandGrid::standard_50_to_10k(),
        Helicopter::ec135_like(),
        &EffectList::parse(effects).unwrap(),
    )
    .unwrap()
}

/// One event, the whole Doc 32 chain: a straight level flyover at 40 m/s, 150 m high, of
/// the reference hemisphere, heard 100 m beside the track over class D ground; hemiprint
/// predicts it through a Doc 32 database (emission frame of the track, gap fill, bilinear
/// lookup, its own path terms) within 0.05 dB of phonometry at every instant.
#[test]
fn a_flyover_event_beside_phonometry() {
    // Measured: 0.021 dB at worst, SEL -0.011 dB, LAmax -0.018 dB.
    event_difference(hemiprint::database::DOC32_DEFAULT_EFFECTS, 0.05);
    // With the Doc 32 conventions: 3.5e-4 dB at worst (the hemisphere's f32 levels and
    // the A-weighting's rounding).
    event_difference("doc32", 1e-3);
}

/// Predicts the reference event with a Doc 32 database of `effects` and checks LA(t), SEL
/// and LAmax against phonometry's within `tolerance_db`.
fn event_difference(effects: &str, tolerance_db: f64) {
    use hemiprint::domain::Wind;
    use hemiprint::flight::FlightState;
    use hemiprint::footprint::{PredictOptions, Predictor, Receiver, receiver_metrics};
    use nalgebra::Vector3;
    let r = reference();
    let e = &r["event"];
    let db = reference_database(effects);
    let predictor = Predictor::new(&db).unwrap();
    let speed = e["airspeed_m_s"].as_f64().unwrap();
    let height = e["height_m"].as_f64().unwrap();
    let x0 = e["start_x_m"].as_f64().unwrap();
    let states: Vec<FlightState> = numbers(&e["emission_times_s"])
        .iter()
        .map(|&t| {
            let mut s = FlightState::steady(
                Vector3::new(x0 + speed * t, 0.0, height),
                Vector3::new(speed, 0.0, 0.0),
            );
            s.t_s = t;
            s
        })
        .collect();
    let xy = numbers(&e["receiver_xy_m"]);
    let hr = e["receiver_height_m"].as_f64().unwrap();
    let receiver = Receiver {
        position_m: [xy[0], xy[1], hr],
        height_m: hr,
        flow_resistivity_kpa_s_m2: 200.0,
    };
    let atmosphere = reference_atmosphere();
    let p = predictor
        .predict(
            &states,
            2500.0,
            &atmosphere,
            &Wind::default(),
            &[receiver],
            &PredictOptions::default(),
        )
        .unwrap();
    let got = &p.receivers[0];
    let la = numbers(&e["la_db"]);
    let reception = numbers(&e["reception_times_s"]);
    let mut worst: f64 = 0.0;
    for k in 0..la.len() {
        worst = worst.max((got.la_db[k] - la[k]).abs());
        assert!(
            (got.reception_s[k] - reception[k]).abs() < 1e-6,
            "instant {k}"
        );
    }
    println!("{effects}: LA(t) worst {worst:.2e} dB");
    assert!(
        worst < tolerance_db,
        "{effects}: LA(t) differs by {worst} dB"
    );
    let m = receiver_metrics(&p.instants, got);
    let sel = e["sel_db"].as_f64().unwrap();
    let lamax = e["la_max_db"].as_f64().unwrap();
    println!(
        "{effects}: SEL {:+.4} dB, LAmax {:+.2e} dB",
        m.sel_db - sel,
        m.lamax_db - lamax
    );
    // hemiprint's SEL integrates LA(t) linearly in dB between instants, phonometry's
    // trapezoidally in energy.
    assert!(
        (m.sel_db - sel).abs() < tolerance_db.max(0.02),
        "{effects}: SEL {} vs {sel}",
        m.sel_db
    );
    assert!(
        (m.lamax_db - lamax).abs() < tolerance_db,
        "{effects}: LAmax {} vs {lamax}",
        m.lamax_db
    );
}
