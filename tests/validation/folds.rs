//! The leave-one-out folds built from shared parts are the folds built from scratch:
//! [`PredictorParts::without_flights`] against [`Predictor::new`] on the fold's assembled
//! database, bit for bit, including emission conditions shared by two flyovers (a repeated
//! flyover trims into bit-identical keys); the whole runner with the shared parts against
//! the runner assembling each fold's database; and `summary.json` byte for byte at one
//! and two threads.

use crate::util;
use hemiprint::app::{ValidateOptions, validate};
use hemiprint::campaign::{Campaign, read_campaign};
use hemiprint::database::{Database, IngestOptions, assemble, ingest_flights};
use hemiprint::effects::EffectList;
use hemiprint::flight::Trajectory;
use hemiprint::footprint::{
    ConditionPooling, PredictOptions, Prediction, Predictor, PredictorParts, Receiver,
};
use hemiprint::validation::{
    FlyoverPredictor, FlyoverRequest, FootprintCore, LooOptions, PredictedFlyover, run_loo,
};
use std::sync::OnceLock;

/// The foreign campaign with flyover S002 flown twice (the copy `S002R` is the same
/// flyover: its instants trim into the same keys, bit for bit).
fn campaign_with_a_repeat() -> &'static Campaign {
    static C: OnceLock<Campaign> = OnceLock::new();
    C.get_or_init(|| {
        let mut c = read_campaign(&util::data("foreign-campaign"))
            .unwrap()
            .campaign;
        let mut repeat = c.flight("S002").unwrap().clone();
        repeat.id = "S002R".into();
        c.flights.push(repeat);
        c
    })
}

/// Every number of a prediction, as bits (NaN compared as a bit pattern too).
fn bits(p: &Prediction) -> Vec<u64> {
    let mut out = vec![p.band_count as u64];
    for k in &p.instants {
        out.push(k.t_s.to_bits());
        out.extend(k.keys.map(f64::to_bits));
        for &(c, w) in &k.weights {
            out.push(c as u64);
            out.push(w.to_bits());
        }
        out.push(u64::from(k.outside_hull));
        out.push(k.projection_distance.to_bits());
    }
    for r in &p.receivers {
        for v in [
            &r.reception_s,
            &r.la_db,
            &r.oaspl_db,
            &r.levels_db,
            &r.direction_distance_deg,
            &r.doppler_factor,
        ] {
            out.push(v.len() as u64);
            out.extend(v.iter().map(|x| x.to_bits()));
        }
        out.extend(r.direction_outside.iter().map(|&b| u64::from(b)));
    }
    out
}

/// The held-out flyover `id` predicted at the campaign's microphones.
fn predict_held_out(c: &Campaign, effects: &EffectList, p: &Predictor, id: &str) -> Prediction {
    let f = c.flight(id).unwrap();
    let trajectory = Trajectory::from_track(&f.track).unwrap();
    let times = trajectory.emission_times(0.5);
    let context = hemiprint::effects::KeyContext::of_flight(c, f);
    let keyed = effects.derive_keys(&context, &trajectory, &times);
    let receivers: Vec<Receiver> = c
        .microphones
        .iter()
        .map(Receiver::from_microphone)
        .collect();
    p.predict_keyed(
        &keyed,
        f.mass_kg,
        &f.atmosphere,
        &f.wind,
        &receivers,
        &PredictOptions {
            band_levels: true,
            tabulated_ground: false,
        },
    )
    .unwrap()
}

/// Poolings checked: none (bit-identical keys), the default (per flyover), a coarse one
/// across flyovers, and the default's cells across flyovers.
const POOLINGS: [ConditionPooling; 4] = [
    ConditionPooling::NONE,
    ConditionPooling::DEFAULT,
    ConditionPooling {
        alpha_deg: 2.0,
        thrust_coefficient: 4e-4,
        advance_ratio: 0.02,
        per_flight: false,
    },
    ConditionPooling {
        per_flight: false,
        ..ConditionPooling::DEFAULT
    },
];

#[test]
fn a_fold_from_shared_parts_is_predictor_new_on_the_fold_database_bit_for_bit() {
    let c = campaign_with_a_repeat();
    let effects = EffectList::seed();
    let options = IngestOptions::default();
    let parts = ingest_flights(c, &effects, &options).unwrap();
    let whole = assemble(c, &effects, &options, &parts, &[]).unwrap();
    // The default pooling is what Predictor::new and PredictorParts::new use.
    let by_new = bits(&predict_held_out(
        c,
        &effects,
        &Predictor::new(&whole).unwrap(),
        "S001",
    ));
    let by_default = Predictor::with_pooling(&whole, ConditionPooling::DEFAULT).unwrap();
    assert!(by_new == bits(&predict_held_out(c, &effects, &by_default, "S001")));
    let from_new_parts = PredictorParts::new(whole.clone())
        .without_flights(&[])
        .unwrap();
    assert!(by_new == bits(&predict_held_out(c, &effects, &from_new_parts, "S001")));
    // (The coarse pooling is left to the conditions test: each pooling costs a full
    // set of folds in a debug build.)
    for pooling in [POOLINGS[0], POOLINGS[1], POOLINGS[3]] {
        folds_are_bit_identical(c, &effects, &options, &parts, &whole, pooling);
    }
}

/// The check of one pooling: every fold from shared parts is `Predictor::with_pooling` on
/// the fold's database, bit for bit.
fn folds_are_bit_identical(
    c: &Campaign,
    effects: &EffectList,
    options: &IngestOptions,
    parts: &[hemiprint::database::FlightHemispheres],
    whole: &Database,
    pooling: ConditionPooling,
) {
    let shared = PredictorParts::with_pooling(whole.clone(), pooling);
    // The repeat makes conditions with hemispheres of two flyovers: those a fold without
    // either one must rebuild.
    let full = Predictor::with_pooling(whole, pooling).unwrap();
    let mixed = (0..full.condition_count())
        .filter(|&k| {
            let m = full.condition_hemispheres(k);
            m.iter()
                .any(|&h| whole.hemispheres[h].flight != whole.hemispheres[m[0]].flight)
        })
        .count();
    // Without pooling only the repeat's bit-identical keys are shared (one condition per
    // instant); pooled, a steady flyover's instants fall in few cells.
    let least = if pooling == ConditionPooling::NONE {
        10
    } else {
        1
    };
    assert!(
        mixed >= least,
        "{pooling:?}: only {mixed} conditions shared by two flyovers"
    );
    for (f, flight) in whole.flights.iter().enumerate() {
        let fold: Database =
            assemble(c, effects, options, parts, std::slice::from_ref(&flight.id)).unwrap();
        let reference = Predictor::with_pooling(&fold, pooling).unwrap();
        let from_parts = shared.without_flights(&[f as u32]).unwrap();
        assert_eq!(from_parts.condition_count(), reference.condition_count());
        for k in 0..reference.condition_count() {
            assert_eq!(
                from_parts.condition_hemispheres(k),
                reference.condition_hemispheres(k),
                "fold without {}: condition {k}",
                flight.id
            );
            assert_eq!(
                from_parts.condition_key(k).map(|k| k.map(f64::to_bits)),
                reference.condition_key(k).map(|k| k.map(f64::to_bits)),
                "fold without {}: key of condition {k}",
                flight.id
            );
        }
        let a = bits(&predict_held_out(c, effects, &reference, &flight.id));
        let b = bits(&predict_held_out(c, effects, &from_parts, &flight.id));
        assert!(a.len() > 1000);
        assert!(a == b, "fold without {}: predictions differ", flight.id);
    }
    // Leaving out nothing is Predictor::new on the whole database; leaving out all is
    // the empty database's error.
    let all = shared.without_flights(&[]).unwrap();
    assert_eq!(
        bits(&predict_held_out(c, effects, &all, "S001")),
        bits(&predict_held_out(c, effects, &full, "S001"))
    );
    let every: Vec<u32> = (0..whole.flights.len() as u32).collect();
    assert!(matches!(
        shared.without_flights(&every),
        Err(hemiprint::footprint::FootprintError::EmptyDatabase)
    ));
}

/// The footprint core without its shared parts: the runner assembles each fold's
/// database and the core builds `Predictor::new` on it (the pre-parts path).
struct FromScratch;

impl FlyoverPredictor for FromScratch {
    fn predict_flyover(
        &self,
        database: &Database,
        request: &FlyoverRequest,
    ) -> Result<PredictedFlyover, String> {
        FootprintCore.predict_flyover(database, request)
    }
}

#[test]
fn the_runner_with_shared_parts_gives_the_residuals_of_rebuilding_each_fold() {
    let c = campaign_with_a_repeat();
    let effects = EffectList::seed();
    let options = LooOptions::default();
    let shared = run_loo(c, &effects, &FootprintCore, &options).unwrap();
    let scratch = run_loo(c, &effects, &FromScratch, &options).unwrap();
    assert_eq!(shared.table.flyovers.len(), 7);
    assert!(shared.skipped.is_empty(), "{:?}", shared.skipped);
    assert!(shared.table.samples.len() > 10_000);
    let encode = |r| bincode::serde::encode_to_vec(r, bincode::config::standard()).unwrap();
    assert!(
        encode(&shared) == encode(&scratch),
        "the residuals differ from rebuilding each fold"
    );
}

#[test]
fn summary_json_is_the_same_at_one_and_two_threads() {
    let c = read_campaign(&util::data("foreign-campaign"))
        .unwrap()
        .campaign;
    // Three flyovers validated (each against the database of all the others): enough
    // for the folds to run on both threads and for the attribution's cross-validation.
    let options = ValidateOptions {
        loo: LooOptions {
            flights: vec!["S001".into(), "S003".into(), "S005".into()],
            ..LooOptions::default()
        },
        ..ValidateOptions::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let run = |threads: usize| {
        let out = dir.path().join(format!("t{threads}"));
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| validate(&c, &out, &options))
            .unwrap();
        std::fs::read(out.join("summary.json")).unwrap()
    };
    let (one, two) = (run(1), run(2));
    assert!(one.len() > 10_000);
    assert!(one == two, "summary.json differs between 1 and 2 threads");
}

#[test]
fn versus_puts_the_before_after_of_both_lists_in_the_summary() {
    let c = read_campaign(&util::data("foreign-campaign"))
        .unwrap()
        .campaign;
    let loo = LooOptions {
        flights: vec!["S001".into(), "S003".into(), "S005".into()],
        ..LooOptions::default()
    };
    let options = ValidateOptions {
        effects: "seed,-ground-reflection".into(),
        versus: Some("seed".into()),
        loo: loo.clone(),
        // The runs below hold the seed's key metric and the dB blend (the ones `loo`
        // ingests with).
        choose_key_metric: false,
        choose_condition_blend: false,
        ..ValidateOptions::default()
    };
    let dir = tempfile::tempdir().unwrap();
    let outcome = validate(&c, dir.path(), &options).unwrap();
    let a = run_loo(
        &c,
        &EffectList::parse("seed,-ground-reflection").unwrap(),
        &FootprintCore,
        &loo,
    )
    .unwrap();
    let b = run_loo(&c, &EffectList::seed(), &FootprintCore, &loo).unwrap();
    let expected = hemiprint::validation::compare(
        &a,
        &b,
        options.attribution_grain,
        options.top,
        &options.attribution,
    )
    .unwrap();
    let got = outcome.summary.comparison.expect("a before/after");
    assert_eq!(got.common_flyovers, 3);
    assert!(got.after_effects.contains(&"ground-reflection".to_string()));
    assert!(
        !got.before_effects
            .contains(&"ground-reflection".to_string())
    );
    assert_eq!(
        serde_json::to_string(&got).unwrap(),
        serde_json::to_string(&expected).unwrap()
    );
}

/// The conditions of each pooling: every hemisphere in exactly one condition; members of a
/// condition in one cell of the grid (bit-identical keys with no pooling), hemispheres in
/// one cell in one condition; the key the members' mean; the repeated flyover's
/// bit-identical keys pooled whatever the cells; coarser cells give fewer conditions.
#[test]
fn conditions_are_the_occupied_cells_of_the_pooling_grid_keyed_by_their_mean() {
    let c = campaign_with_a_repeat();
    let effects = EffectList::seed();
    let options = IngestOptions::default();
    let parts = ingest_flights(c, &effects, &options).unwrap();
    let whole = assemble(c, &effects, &options, &parts, &[]).unwrap();
    let mut counts = Vec::new();
    for pooling in POOLINGS {
        let p = Predictor::with_pooling(&whole, pooling).unwrap();
        assert_eq!(p.pooling(), pooling);
        let sizes = [
            pooling.alpha_deg,
            pooling.thrust_coefficient,
            pooling.advance_ratio,
        ];
        // The cell of a key, written out independently of the predictor.
        let cell = |k: [f64; 3]| -> [u64; 3] {
            [0, 1, 2].map(|a| {
                if sizes[a] > 0.0 {
                    (k[a] / sizes[a]).floor() as i64 as u64
                } else {
                    k[a].to_bits()
                }
            })
        };
        // A cell, per flyover when pooling per flyover, belongs to one condition.
        let tag = |h: usize| {
            let f = if pooling.per_flight {
                whole.hemispheres[h].flight
            } else {
                u32::MAX
            };
            (cell(whole.hemispheres[h].keys), f)
        };
        let mut seen = vec![0usize; whole.hemispheres.len()];
        let mut owner = std::collections::HashMap::new();
        for k in 0..p.condition_count() {
            let m = p.condition_hemispheres(k);
            assert!(!m.is_empty());
            let first = cell(whole.hemispheres[m[0]].keys);
            let mut mean = [0.0; 3];
            for &h in m {
                seen[h] += 1;
                assert_eq!(
                    *owner.entry(tag(h)).or_insert(k),
                    k,
                    "two conditions in one cell"
                );
                assert_eq!(cell(whole.hemispheres[h].keys), first);
                for (x, k) in mean.iter_mut().zip(whole.hemispheres[h].keys) {
                    *x += k / m.len() as f64;
                }
            }
            let key = p.condition_key(k).unwrap();
            for a in 0..3 {
                assert!(
                    (key[a] - mean[a]).abs() <= 1e-12 * mean[a].abs().max(1e-6),
                    "condition {k} axis {a}: key {} vs mean {}",
                    key[a],
                    mean[a]
                );
                if sizes[a] > 0.0 {
                    let lo = first[a] as i64 as f64 * sizes[a];
                    assert!(
                        key[a] >= lo - 1e-9 * sizes[a] && key[a] <= lo + sizes[a] * (1.0 + 1e-9)
                    );
                }
            }
            if pooling.per_flight {
                // One flyover's instants, or the repeat's with their bit-identical twins.
                let mut flights: Vec<&str> = m
                    .iter()
                    .map(|&h| {
                        whole.flights[whole.hemispheres[h].flight as usize]
                            .id
                            .as_str()
                    })
                    .collect();
                flights.sort_unstable();
                flights.dedup();
                assert!(
                    flights.len() == 1 || flights == ["S002", "S002R"],
                    "condition {k} pools {flights:?}"
                );
            }
            if pooling == ConditionPooling::NONE {
                assert!(
                    m.iter()
                        .all(|&h| whole.hemispheres[h].keys == whole.hemispheres[m[0]].keys)
                );
                assert_eq!(key, whole.hemispheres[m[0]].keys);
            }
        }
        assert!(
            seen.iter().all(|&n| n == 1),
            "a hemisphere not in exactly one condition"
        );
        // The repeat S002R trims into S002's keys bit for bit: its hemispheres always
        // share S002's conditions.
        let s2 = whole.flights.iter().position(|f| f.id == "S002").unwrap() as u32;
        let s2r = whole.flights.iter().position(|f| f.id == "S002R").unwrap() as u32;
        for k in 0..p.condition_count() {
            let flights: Vec<u32> = p
                .condition_hemispheres(k)
                .iter()
                .map(|&h| whole.hemispheres[h].flight)
                .collect();
            assert_eq!(
                flights.contains(&s2),
                flights.contains(&s2r),
                "condition {k}"
            );
        }
        counts.push(p.condition_count());
    }
    assert!(
        counts[0] > counts[1] && counts[1] >= counts[3] && counts[3] > counts[2],
        "condition counts {counts:?}"
    );
    // An invalid pooling is an error, not a panic.
    for bad in [-1.0, f64::NAN, f64::INFINITY] {
        let pooling = ConditionPooling {
            alpha_deg: bad,
            ..ConditionPooling::DEFAULT
        };
        assert!(Predictor::with_pooling(&whole, pooling).is_err());
        assert!(
            PredictorParts::with_pooling(whole.clone(), pooling)
                .without_flights(&[0])
                .is_err()
        );
    }
}

/// The predictors of one fold in several key metrics at once are those built one metric
/// at a time, prediction for prediction.
#[test]
fn one_fold_in_several_metrics_equals_each_metric_alone() {
    use hemiprint::database::KeyMetric;
    let c = campaign_with_a_repeat();
    let effects = EffectList::seed();
    let options = IngestOptions::default();
    let parts = ingest_flights(c, &effects, &options).unwrap();
    let whole = assemble(c, &effects, &options, &parts, &[]).unwrap();
    let shared = PredictorParts::new(whole);
    let metrics: Vec<KeyMetric> = ["seed", "alpha-tpp:4,0.5,1", "wake-angle:8,1,1"]
        .iter()
        .map(|m| m.parse().unwrap())
        .collect();
    let together = shared.without_flights_in_each(&[0], &metrics);
    assert_eq!(together.len(), metrics.len());
    let mut distinct = Vec::new();
    for (metric, p) in metrics.iter().zip(&together) {
        let alone = shared.without_flights_in(&[0], metric).unwrap();
        let p = p.as_ref().unwrap();
        let a = bits(&predict_held_out(c, &effects, &alone, "S001"));
        assert!(
            a == bits(&predict_held_out(c, &effects, p, "S001")),
            "{metric:?}"
        );
        distinct.push(a);
    }
    // The metrics do change the prediction (the test compares different predictors).
    assert!(distinct[0] != distinct[1] || distinct[0] != distinct[2]);
}
