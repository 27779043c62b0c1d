//! The key metric's cross-validation: exact with every flyover's twin in the database, a
//! real choice on an independent campaign (every candidate scored, the smallest criterion
//! chosen, the seed first), and the metric stored with the database, read back and used.

use crate::util;
use hemiprint::database::{ConditionBlendRecord, KeyCoordinate, KeyMetric, decode, encode};
use hemiprint::footprint::{ConditionPooling, Predictor, PredictorParts};
use hemiprint::interpolation::BlendDomain;
use hemiprint::validation::{choose_condition_blend, choose_key_metric, key_metric_score};

fn in_domain(domain: BlendDomain) -> ConditionBlendRecord {
    ConditionBlendRecord {
        domain,
        selection: Vec::new(),
    }
}

#[test]
fn a_twin_in_the_database_is_interpolated_exactly_in_any_metric() {
    // Each held-out flyover's twin has the same keys and levels bit for bit: without
    // pooling of nearby instants, the fold's condition at that key is the twin's
    // hemisphere, each sample direction is a vertex of its directivity triangulation, so
    // the interpolated proxies equal the measured ones.
    // So in every blend domain: a blend of equal levels is that level.
    let mut parts =
        PredictorParts::with_pooling(util::foreign_database(true), ConditionPooling::NONE);
    for domain in BlendDomain::CANDIDATES {
        parts.set_condition_blend(in_domain(domain));
        for metric in [
            KeyMetric::SEED,
            KeyMetric {
                coordinate: KeyCoordinate::WakeAngle,
                scale: [8.0, 0.25, 1.0],
            },
        ] {
            let score = key_metric_score(&parts, &metric);
            assert!(score.pairs > 50, "{score:?}");
            assert!(score.sel_rms_db < 1e-6, "{metric} {domain}: {score:?}");
            assert!(score.lamax_rms_db < 1e-6, "{metric} {domain}: {score:?}");
        }
    }
}

#[test]
fn the_choice_scores_every_candidate_and_keeps_the_smallest_criterion() {
    let db = util::foreign_database(false);
    let choice = choose_key_metric(&PredictorParts::new(db), None, false).unwrap();
    let record = &choice.key_metric;
    let first = KeyMetric::first_stage();
    assert_eq!(record.selection.len(), first.len() + 3);
    assert_eq!(record.selection[0].metric, KeyMetric::SEED);
    let criterion = |m: &KeyMetric| {
        let s = record.selection.iter().find(|s| s.metric == *m).unwrap();
        assert!(s.sel_rms_db > 0.0 && s.sel_rms_db.is_finite(), "{s:?}");
        0.5 * (s.sel_rms_db.powi(2) + s.lamax_rms_db.powi(2))
    };
    // The blend table: the first stage's best and the second stage, in each domain other
    // than dB; the chosen (metric, domain) has the smallest criterion of all 27.
    let blends = &choice.condition_blend;
    assert_eq!(blends.selection.len(), 16);
    let blend_criterion = |m: &KeyMetric, d: BlendDomain| {
        if d == BlendDomain::Decibel {
            return criterion(m);
        }
        let s = blends
            .selection
            .iter()
            .find(|s| s.metric == *m && s.domain == d)
            .unwrap();
        assert!(s.sel_rms_db > 0.0 && s.sel_rms_db.is_finite(), "{s:?}");
        0.5 * (s.sel_rms_db.powi(2) + s.lamax_rms_db.powi(2))
    };
    let chosen = blend_criterion(&record.metric, blends.domain);
    for s in &record.selection {
        assert!(chosen <= criterion(&s.metric));
    }
    for s in &blends.selection {
        assert!(chosen <= blend_criterion(&s.metric, s.domain));
    }
    // The second stage is around the first stage's best.
    let stage_best = first
        .iter()
        .min_by(|a, b| criterion(a).total_cmp(&criterion(b)))
        .unwrap();
    assert_eq!(
        record.selection[first.len()..]
            .iter()
            .map(|s| s.metric)
            .collect::<Vec<_>>(),
        stage_best.second_stage()
    );
    for domain in &BlendDomain::CANDIDATES[1..] {
        let domain = *domain;
        let metrics: Vec<KeyMetric> = blends
            .selection
            .iter()
            .filter(|s| s.domain == domain)
            .map(|s| s.metric)
            .collect();
        let mut expected = vec![*stage_best];
        expected.extend(stage_best.second_stage());
        assert_eq!(metrics, expected, "{domain}");
    }
}

#[test]
fn a_domain_scored_in_the_shared_pass_is_the_predictors_own_blend() {
    // The choice scores every domain from one pass over each sample's conditions; each
    // score is the one of a database that states that domain, bit for bit.
    let metric: KeyMetric = "wake-angle:8,1,1".parse().unwrap();
    let mut parts = PredictorParts::new(util::foreign_database(false));
    let record = choose_condition_blend(&parts, metric, false).unwrap();
    assert_eq!(
        record
            .selection
            .iter()
            .map(|s| s.domain)
            .collect::<Vec<_>>(),
        BlendDomain::CANDIDATES
    );
    for s in &record.selection {
        parts.set_condition_blend(in_domain(s.domain));
        let own = key_metric_score(&parts, &metric);
        assert_eq!(own.sel_rms_db, s.sel_rms_db, "{}", s.domain);
        assert_eq!(own.lamax_rms_db, s.lamax_rms_db, "{}", s.domain);
        assert_eq!(own.pairs, s.pairs);
    }
}

#[test]
fn a_given_domain_is_kept_by_the_metric_choice() {
    let db = util::foreign_database(false);
    let choice =
        choose_key_metric(&PredictorParts::new(db), Some(BlendDomain::Energy), false).unwrap();
    assert_eq!(choice.condition_blend.domain, BlendDomain::Energy);
    assert!(choice.condition_blend.selection.is_empty());
    assert_eq!(choice.key_metric.selection.len(), 11);
}

#[test]
fn a_single_flyover_cannot_choose() {
    let mut db = util::foreign_database(false);
    db.hemispheres.retain(|h| h.flight == 0);
    db.flights.truncate(1);
    assert!(choose_key_metric(&PredictorParts::new(db), None, false).is_err());
}

#[test]
fn the_database_keeps_its_metric_and_the_predictor_uses_it() {
    let mut db = util::foreign_database(false);
    let metric: KeyMetric = "wake-angle:4,0.5,1".parse().unwrap();
    db.key_metric.metric = metric;
    let back = decode(&encode(&db).unwrap(), std::path::Path::new("mem")).unwrap();
    assert_eq!(back.key_metric, db.key_metric);
    let predictor = Predictor::new(&back).unwrap();
    assert_eq!(predictor.key_metric(), metric);
    let seed = Predictor::new(&util::foreign_database(false)).unwrap();
    assert_eq!(seed.key_metric(), KeyMetric::SEED);
}

#[test]
fn bad_metric_texts_are_refused_with_the_fix() {
    for text in [
        "wake",
        "wake-angle:1,2",
        "tilt:1,1,1",
        "alpha-tpp:1,0,1",
        "alpha-tpp:1,nan,1",
        "alpha-tpp:a,b,c",
    ] {
        let e = text.parse::<KeyMetric>().unwrap_err().to_string();
        assert!(e.contains(text) && e.contains("wake-angle:S1,S2,S3"), "{e}");
    }
}
