//! The materiality floor of the attribution (THEORY.md section 12; the reading of "no variable
//! explains a significant share" in a clean campaign): a variable is significant only when the
//! residual it explains, `sqrt(EF · var)`, reaches [`MATERIALITY_FLOOR_DB`] (0.5 dB rms), on
//! top of the fraction and permutation tests. Planted cases on both sides of the floor, with
//! the same explained fraction, so that only the absolute size decides.

use super::synthetic::{Shape, table, value};
use hemiprint::effects::Variable;
use hemiprint::validation::{
    AttributionOptions, Grain, MATERIALITY_FLOOR_DB, attribute, explained_rms_db,
};

const SHAPE: Shape = Shape {
    flyovers: 30,
    mics: 8,
    frames: 40,
    bands: 6,
};

/// `r = a · sign(pitch rate) + s · N(0, 1)`: the planted term's variance share is
/// `a² / (a² + s²)` and its rms is `a`.
fn planted(amplitude_db: f64, noise_db: f64, seed: u64) -> hemiprint::validation::Attribution {
    let t = table(&SHAPE, Grain::La, seed, |rng, _, _, v, t| {
        amplitude_db * value(t, v, Variable::PitchRate).signum() + noise_db * rng.normal()
    });
    attribute(&t, Grain::La, &AttributionOptions::default()).unwrap()
}

#[test]
fn explained_rms_is_the_square_root_of_the_explained_variance() {
    assert!((explained_rms_db(0.25, 4.0) - 1.0).abs() < 1e-12);
    assert_eq!(explained_rms_db(-0.01, 4.0), 0.0);
    assert_eq!(MATERIALITY_FLOOR_DB, 0.5);
}

#[test]
fn a_pattern_above_the_floor_is_significant() {
    // 0.8 dB rms planted on 0.4 dB noise: EF = 0.64 / 0.80 = 0.8, explained 0.8 dB.
    let a = planted(0.8, 0.4, 21);
    let top = &a.ranking[0];
    assert_eq!(top.variable_id, Variable::PitchRate);
    assert!((top.explained_fraction - 0.8).abs() < 0.03, "{top:?}");
    assert!(
        (top.explained_rms_db - 0.8).abs() < 0.03,
        "{}",
        top.explained_rms_db
    );
    assert!(top.significant, "{top:?}");
}

#[test]
fn a_pattern_below_the_floor_is_not_significant_however_large_its_share() {
    // The same shares scaled down to 0.3 dB on 0.15 dB noise: EF 0.8 again, far above the
    // fraction and permutation tests, but it explains only 0.3 dB rms.
    let a = planted(0.3, 0.15, 21);
    let top = &a.ranking[0];
    assert_eq!(top.variable_id, Variable::PitchRate);
    assert!((top.explained_fraction - 0.8).abs() < 0.03, "{top:?}");
    assert!(top.explained_fraction > top.permutation_max_fraction + 0.5);
    assert!(
        (top.explained_rms_db - 0.3).abs() < 0.02,
        "{}",
        top.explained_rms_db
    );
    assert!(!top.significant, "{top:?}");
    assert!(a.ranking.iter().all(|v| !v.significant));
    // Without the floor the same pattern is significant: the floor alone decides.
    let t = table(&SHAPE, Grain::La, 21, |rng, _, _, v, t| {
        0.3 * value(t, v, Variable::PitchRate).signum() + 0.15 * rng.normal()
    });
    let options = AttributionOptions {
        min_explained_rms_db: 0.0,
        ..AttributionOptions::default()
    };
    let b = attribute(&t, Grain::La, &options).unwrap();
    assert!(b.ranking[0].significant, "{:?}", b.ranking[0]);
}

#[test]
fn a_small_share_of_a_large_error_is_material() {
    // 0.6 dB planted on 2.4 dB noise: EF = 0.36 / 6.12 = 0.059, a small share, but it
    // explains 0.6 dB rms, above the floor.
    let a = planted(0.6, 2.4, 22);
    let top = &a.ranking[0];
    assert_eq!(top.variable_id, Variable::PitchRate);
    assert!((top.explained_fraction - 0.059).abs() < 0.02, "{top:?}");
    assert!(
        top.explained_rms_db > MATERIALITY_FLOOR_DB,
        "{}",
        top.explained_rms_db
    );
    assert!(top.significant, "{top:?}");
}
