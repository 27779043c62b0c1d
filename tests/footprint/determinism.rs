//! Results are bit-identical for any thread count (rayon pools of 1 and 2 threads).

use super::analytic::{state, synthetic_database};
use hemiprint::domain::{Atmosphere, Wind};
use hemiprint::footprint::{PredictOptions, Prediction, Predictor, Receiver};

fn bits(p: &Prediction) -> Vec<u64> {
    let mut out = Vec::new();
    for r in &p.receivers {
        for v in [
            &r.reception_s,
            &r.la_db,
            &r.oaspl_db,
            &r.levels_db,
            &r.direction_distance_deg,
        ] {
            out.extend(v.iter().map(|x| x.to_bits()));
        }
    }
    out
}

#[test]
fn prediction_is_bit_identical_on_one_and_two_threads() {
    let db = synthetic_database("seed");
    let predictor = Predictor::new(&db).unwrap();
    let states: Vec<_> = (0..12).map(|i| state(i as f64 * 0.5)).collect();
    let receivers: Vec<Receiver> = (0..60)
        .map(|i| Receiver {
            position_m: [-600.0 + 20.0 * i as f64, 37.0 * (i % 7) as f64 - 100.0, 1.2],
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
                predictor
                    .predict(
                        &states,
                        2500.0,
                        &Atmosphere::default(),
                        &Wind::default(),
                        &receivers,
                        &PredictOptions {
                            band_levels: true,
                            tabulated_ground: false,
                        },
                    )
                    .unwrap()
            })
    };
    let one = bits(&run(1));
    let two = bits(&run(2));
    assert!(!one.is_empty());
    assert_eq!(one, two);
}
