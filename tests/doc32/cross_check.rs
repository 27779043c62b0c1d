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
    use hemiprint::domain::{Atmosphere, Wind};
    use hemiprint::effects::EffectList;
    use nalgebra::Vector3;
    let r = reference();
    let atm = &r["atmosphere"];
    let atmosphere = Atmosphere {
        temperature_c: atm["temperature_c"].as_f64().unwrap(),
        relative_humidity_pct: atm["relative_humidity_pct"].as_f64().unwrap(),
        pressure_kpa: atm["pressure_kpa"].as_f64().unwrap(),
        temperature_lapse_k_per_m: 0.0,
    };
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
            free.push(term("spherical-spreading") + term("atmospheric-absorption") - doc32);
            reflected.push(term("ground-reflection") - ground[b]);
        }
        out.push((
            format!("hs {hs} dp {dp} hr {hr} sigma {sigma}"),
            free,
            reflected,
        ));
    }
    out
}

#[test]
fn propagation_terms_beside_phonometry() {
    let d = propagation_differences("spherical-spreading,atmospheric-absorption,ground-reflection");
    for (what, free, ground) in &d {
        let mf = free.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        let mg = ground.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        println!(
            "{what}: free {mf:.4} ground {mg:.4} {:?}",
            ground
                .iter()
                .map(|x| (x * 100.0).round() / 100.0)
                .collect::<Vec<_>>()
        );
    }
}
