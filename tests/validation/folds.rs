//! The leave-one-out folds built from shared parts are the folds built from scratch:
//! [`PredictorParts::without_flights`] against [`Predictor::new`] on the fold's assembled
//! database, bit for bit, including emission conditions shared by two flyovers (a repeated
//! flyover trims into bit-identical keys); the whole runner with the shared parts against
//! the runner assembling each fold's database; and `summary.json` byte for byte at one
//! and two threads.

use crate::util;
use hemiprint::campaign::Campaign;
use hemiprint::campaign::reader::read_campaign;
use hemiprint::database::Database;
use hemiprint::database::ingest::{IngestOptions, assemble, ingest_flights};
use hemiprint::effects::EffectList;
use hemiprint::flight::trajectory::Trajectory;
use hemiprint::footprint::predictor::{
    PredictOptions, Prediction, Predictor, PredictorParts, Receiver,
};
use hemiprint::validation::core::FootprintCore;
use hemiprint::validation::loo::{
    FlyoverPredictor, FlyoverRequest, LooOptions, PredictedFlyover, run_loo,
};
use hemiprint::validation::run::{ValidateOptions, validate};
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
    let context = hemiprint::effects::KeyContext {
        helicopter: &c.helicopter,
        mass_kg: f.mass_kg,
        atmosphere: &f.atmosphere,
        wind: &f.wind,
    };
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

#[test]
fn a_fold_from_shared_parts_is_predictor_new_on_the_fold_database_bit_for_bit() {
    let c = campaign_with_a_repeat();
    let effects = EffectList::seed();
    let options = IngestOptions::default();
    let parts = ingest_flights(c, &effects, &options).unwrap();
    let whole = assemble(c, &effects, &options, &parts, &[]).unwrap();
    let shared = PredictorParts::new(whole.clone());
    // The repeat makes conditions with hemispheres of two flyovers: those a fold without
    // either one must rebuild.
    let full = Predictor::new(&whole).unwrap();
    let mixed = (0..full.condition_count())
        .filter(|&k| {
            let m = full.condition_hemispheres(k);
            m.iter()
                .any(|&h| whole.hemispheres[h].flight != whole.hemispheres[m[0]].flight)
        })
        .count();
    assert!(
        mixed >= 10,
        "only {mixed} conditions shared by two flyovers"
    );
    for (f, flight) in whole.flights.iter().enumerate() {
        let fold: Database = assemble(
            c,
            &effects,
            &options,
            &parts,
            std::slice::from_ref(&flight.id),
        )
        .unwrap();
        let reference = Predictor::new(&fold).unwrap();
        let from_parts = shared.without_flights(&[f as u32]).unwrap();
        assert_eq!(from_parts.condition_count(), reference.condition_count());
        for k in 0..reference.condition_count() {
            assert_eq!(
                from_parts.condition_hemispheres(k),
                reference.condition_hemispheres(k),
                "fold without {}: condition {k}",
                flight.id
            );
        }
        let a = bits(&predict_held_out(c, &effects, &reference, &flight.id));
        let b = bits(&predict_held_out(c, &effects, &from_parts, &flight.id));
        assert!(a.len() > 1000);
        assert!(a == b, "fold without {}: predictions differ", flight.id);
    }
    // Leaving out nothing is Predictor::new on the whole database; leaving out all is
    // the empty database's error.
    let all = shared.without_flights(&[]).unwrap();
    assert_eq!(
        bits(&predict_held_out(c, &effects, &all, "S001")),
        bits(&predict_held_out(c, &effects, &full, "S001"))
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
    let expected = hemiprint::validation::compare::compare(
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
