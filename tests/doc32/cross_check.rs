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
