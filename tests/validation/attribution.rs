//! Attribution on synthetic residual tables with a planted dependence: the planted variable
//! ranks first with the explained fraction its variance share predicts, noise variables explain
//! ~0, and a microphone id cannot explain noise that does not repeat across flyovers.

use super::synthetic::{Shape, table, value};
use hemiprint::effects::Variable;
use hemiprint::validation::{AttributionOptions, Grain, NO_EFFECT_NOTE, attribute};

const SHAPE: Shape = Shape {
    flyovers: 30,
    mics: 8,
    frames: 40,
    bands: 6,
};

#[test]
fn planted_sign_of_pitch_rate_ranks_first() {
    // r = 2 dB sign(q) + N(0, 1): the variance share of the planted term is 4 / (4 + 1).
    let t = table(&SHAPE, Grain::La, 11, |rng, _, _, v, t| {
        2.0 * value(t, v, Variable::PitchRate).signum() + rng.normal()
    });
    let a = attribute(&t, Grain::La, &AttributionOptions::default()).unwrap();
    let top = &a.ranking[0];
    assert_eq!(
        top.variable_id,
        Variable::PitchRate,
        "ranking: {:?}",
        a.ranking[0].variable
    );
    assert!(
        (top.explained_fraction - 0.8).abs() < 0.03,
        "{}",
        top.explained_fraction
    );
    assert!(top.significant);
    assert!(top.permutation_max_fraction.abs() < 0.01);
    // Its curve is the step: about -2 dB below zero pitch rate, +2 dB above.
    let first = top.curve.first().unwrap();
    let last = top.curve.iter().rfind(|p| p.x.is_finite()).unwrap();
    assert!((first.mean_db + 2.0).abs() < 0.2 && (last.mean_db - 2.0).abs() < 0.2);
    for v in &a.ranking[1..] {
        assert!(
            v.explained_fraction.abs() < 0.01,
            "{} explains {}",
            v.variable,
            v.explained_fraction
        );
        assert!(!v.significant, "{}", v.variable);
    }
    // No catalog effect declares pitch rate: the report must say so.
    if top.effects.is_empty() {
        assert_eq!(top.note, NO_EFFECT_NOTE);
    }
}

#[test]
fn planted_microphone_offsets_rank_microphone_first() {
    // r = offset(mic) + N(0, 1), offsets fixed over flyovers: they repeat, so a fit made on
    // other flyovers predicts them. Expected fraction = var(offset) / (var(offset) + 1).
    let offsets = [-2.0, 1.5, 0.5, -1.0, 2.5, -0.5, 0.0, -1.0];
    let mean = offsets.iter().sum::<f64>() / 8.0;
    let var = offsets.iter().map(|o| (o - mean) * (o - mean)).sum::<f64>() / 8.0;
    let expected = var / (var + 1.0);
    let t = table(&SHAPE, Grain::Sel, 12, |rng, _, m, _, _| {
        offsets[m] + rng.normal()
    });
    let a = attribute(&t, Grain::Sel, &AttributionOptions::default()).unwrap();
    assert_eq!(a.ranking[0].variable_id, Variable::Microphone);
    assert!(
        (a.ranking[0].explained_fraction - expected).abs() < 0.03,
        "{} vs {expected}",
        a.ranking[0].explained_fraction
    );
    assert_eq!(a.ranking[0].curve.len(), 8);
    assert_eq!(a.ranking[0].curve[4].label, "M04");
    assert!((a.ranking[0].curve[4].mean_db - 2.5).abs() < 0.3);
    // Ground type (mic parity) picks up part of it, but less.
    let ground = a
        .ranking
        .iter()
        .find(|v| v.variable_id == Variable::GroundType)
        .unwrap();
    assert!(ground.explained_fraction < a.ranking[0].explained_fraction);
}

#[test]
fn microphone_id_cannot_explain_noise_that_does_not_repeat_across_flyovers() {
    // r = u(flyover, mic) + N(0, 0.3), u ~ N(0, 2) drawn afresh for each (flyover, mic):
    // in-sample group means by microphone would explain a share of the variance; a fit
    // made on other flyovers explains nothing.
    let shape = Shape {
        flyovers: 12,
        mics: 40,
        frames: 5,
        bands: 4,
    };
    let mut offsets = std::collections::HashMap::new();
    let t = table(&shape, Grain::La, 13, |rng, f, m, _, _| {
        let u = *offsets.entry((f, m)).or_insert_with(|| 2.0 * rng.normal());
        u + 0.3 * rng.normal()
    });
    // The naive in-sample statistic, to show this test could fail: group means by mic.
    let e: Vec<f64> = t.samples.iter().map(|s| s.error_db()).collect();
    let grand = e.iter().sum::<f64>() / e.len() as f64;
    let sst: f64 = e.iter().map(|x| (x - grand).powi(2)).sum();
    let mut sum = vec![0.0; 40];
    let mut n = vec![0.0; 40];
    for s in &t.samples {
        sum[s.mic as usize] += s.error_db();
        n[s.mic as usize] += 1.0;
    }
    let ssb: f64 = (0..40)
        .map(|m| n[m] * (sum[m] / n[m] - grand).powi(2))
        .sum();
    assert!(ssb / sst > 0.05, "in-sample share {}", ssb / sst);
    let a = attribute(&t, Grain::La, &AttributionOptions::default()).unwrap();
    let mic = a
        .ranking
        .iter()
        .find(|v| v.variable_id == Variable::Microphone)
        .unwrap();
    assert!(mic.explained_fraction < 0.01, "{}", mic.explained_fraction);
    assert!(!mic.significant);
    assert!(a.ranking.iter().all(|v| !v.significant));
}

#[test]
fn pure_noise_explains_nothing_and_a_constant_bias_is_not_attributed() {
    let t = table(&SHAPE, Grain::La, 14, |rng, _, _, _, _| 3.0 + rng.normal());
    let a = attribute(&t, Grain::La, &AttributionOptions::default()).unwrap();
    assert!((a.residual_variance_db2 - 1.0).abs() < 0.1);
    for v in &a.ranking {
        assert!(
            v.explained_fraction.abs() < 0.01 && !v.significant,
            "{}",
            v.variable
        );
    }
}

#[test]
fn a_smooth_dependence_on_distance_names_the_distance_effects() {
    // r = 0.3 dB/m * (distance - mean) in a [-10, 10] "distance" (any continuous shape).
    let t = table(&SHAPE, Grain::La, 15, |rng, _, _, v, t| {
        0.3 * value(t, v, Variable::Distance) + 0.5 * rng.normal()
    });
    let a = attribute(&t, Grain::La, &AttributionOptions::default()).unwrap();
    assert_eq!(a.ranking[0].variable_id, Variable::Distance);
    // Linear ramp, variance 0.09 * 400/12 = 3; binned means over 10 bins keep 99 % of it.
    assert!((a.ranking[0].explained_fraction - 3.0 * 0.99 / 3.25).abs() < 0.03);
    assert!(
        a.ranking[0]
            .effects
            .contains(&"spherical-spreading".to_string())
    );
    assert!(a.ranking[0].note.contains("spherical-spreading"));
}

#[test]
fn a_flight_level_variable_is_held_to_a_flyover_level_permutation_baseline() {
    // 12 flyovers, r = u(flyover) + N(0, 0.2), u ~ N(0, 3): per-flyover errors; the mass
    // takes two values (6 flyovers each), as in a campaign flown at two weights. A
    // sample-level shuffle would break the flyover clustering and give a baseline near 0;
    // permuting the mass among the flyovers shows how much two groups of 6 flyovers
    // "explain" by chance, which is far from 0.
    let shape = Shape {
        flyovers: 12,
        mics: 8,
        frames: 20,
        bands: 4,
    };
    let mut u = std::collections::HashMap::new();
    let mut t = table(&shape, Grain::La, 17, |rng, f, _, _, _| {
        *u.entry(f).or_insert_with(|| 3.0 * rng.normal()) + 0.2 * rng.normal()
    });
    let c = t.column(Variable::Mass).unwrap();
    for s in &mut t.samples {
        s.set_value(c, if s.flyover % 2 == 0 { 2500.0 } else { 2900.0 });
    }
    let options = AttributionOptions {
        permutations: 20,
        ..AttributionOptions::default()
    };
    let a = attribute(&t, Grain::La, &options).unwrap();
    let mass = a
        .ranking
        .iter()
        .find(|v| v.variable_id == Variable::Mass)
        .unwrap();
    assert!(mass.permutation_max_fraction > 0.05, "{mass:?}");
    // A sample-level variable keeps the sample-level baseline (near 0).
    let pitch = a
        .ranking
        .iter()
        .find(|v| v.variable_id == Variable::PitchRate)
        .unwrap();
    assert!(pitch.permutation_max_fraction.abs() < 0.02, "{pitch:?}");
}
