//! The diagnosis rules beyond one-variable ranking, on synthetic residual tables with a planted
//! dependence: parsimony between nested variables, conditional fractions from joint cells with
//! the top variable, and the flight-level permutation baseline of a variable that is nearly
//! constant within each flyover. Each rule has a case where it must fire and one where it must
//! not.

use super::synthetic::{Shape, table, value};
use hemiprint::effects::Variable;
use hemiprint::validation::{AttributionOptions, Grain, attribute};

const SHAPE: Shape = Shape {
    flyovers: 30,
    mics: 8,
    frames: 40,
    bands: 6,
};

fn find(
    a: &hemiprint::validation::Attribution,
    v: Variable,
) -> &hemiprint::validation::VariableAttribution {
    a.ranking.iter().find(|x| x.variable_id == v).unwrap()
}

/// Sets microphone height to a per-microphone constant (a function of the microphone id, as
/// in a real campaign): 0.01 m on even microphones, 1.2 m on odd ones, like the ground.
fn heights_per_microphone(t: &mut hemiprint::validation::ResidualTable) {
    let c = t.column(Variable::MicrophoneHeight).unwrap();
    for s in &mut t.samples {
        s.set_value(c, if s.mic % 2 == 0 { 0.01 } else { 1.2 });
    }
}

#[test]
fn parsimony_prefers_the_ground_over_the_microphone_id_that_contains_it() {
    // r = 1.5 dB s(ground) + 0.3 dB x(mic) + N(0, 1): the microphone id explains the ground
    // pattern and a little more, so its explained fraction is the largest; the ground
    // (a function of the microphone) explains ~ 2.25 / (2.25 + 0.09) of that share, above
    // the 0.8 parsimony fraction, so it ranks first and the microphone is its refinement.
    let extra = [0.5, -1.0, 1.0, 0.5, -0.5, 1.0, -1.0, -0.5];
    let mut t = table(&SHAPE, Grain::Sel, 21, |rng, _, m, _, _| {
        let s = if m % 2 == 0 { -1.0 } else { 1.0 };
        1.5 * s + 0.3 * extra[m] + rng.normal()
    });
    heights_per_microphone(&mut t);
    let a = attribute(&t, Grain::Sel, &AttributionOptions::default()).unwrap();
    let mic = find(&a, Variable::Microphone);
    let ground = find(&a, Variable::GroundType);
    // The premise: one-variable ranking alone would put the microphone first.
    assert!(
        mic.explained_fraction > ground.explained_fraction,
        "{} vs {}",
        mic.explained_fraction,
        ground.explained_fraction
    );
    assert!(ground.explained_fraction >= 0.8 * mic.explained_fraction);
    assert!(ground.nested_in.contains(&"microphone".to_string()));
    // Ground and height are equivalent here (both mic parity): either may lead, the
    // microphone id must not.
    assert!(
        matches!(
            a.ranking[0].variable_id,
            Variable::GroundType | Variable::MicrophoneHeight
        ),
        "{}",
        a.ranking[0].variable
    );
    assert_ne!(a.ranking[1].variable_id, Variable::Microphone);
    assert_eq!(a.ranking[2].variable_id, Variable::Microphone);
    assert!(mic.refinement_of.is_some());
    assert!(
        a.ranking[0]
            .effects
            .contains(&"ground-reflection".to_string())
    );
}

#[test]
fn parsimony_does_not_fire_when_the_coarse_variable_explains_too_little() {
    // Per-microphone offsets with a weaker ground component: the ground explains a
    // significant part, but well under 0.8 of the microphone's share; the microphone stays
    // first and is nobody's refinement. With the offsets' own parity means (+0.25 dB on
    // even microphones) the ground pattern is ±0.75 dB: material (above the 0.5 dB floor of
    // `AttributionOptions::min_explained_rms_db`), and 0.56 / 2.38 = 0.24 of the
    // microphone's variance.
    let offsets = [-2.0, 1.5, 0.5, -1.0, 2.5, -0.5, 0.0, -1.0];
    let mut t = table(&SHAPE, Grain::Sel, 22, |rng, _, m, _, _| {
        let s = if m % 2 == 0 { -1.0 } else { 1.0 };
        offsets[m] + 1.0 * s + rng.normal()
    });
    heights_per_microphone(&mut t);
    let a = attribute(&t, Grain::Sel, &AttributionOptions::default()).unwrap();
    let ground = find(&a, Variable::GroundType);
    assert!(ground.significant, "{ground:?}");
    assert_eq!(a.ranking[0].variable_id, Variable::Microphone);
    assert!(ground.explained_fraction < 0.8 * a.ranking[0].explained_fraction);
    assert!(a.ranking[0].refinement_of.is_none());
    // A variable that is not a function of the microphone is never nested in it.
    assert!(find(&a, Variable::Distance).nested_in.is_empty());
}

#[test]
fn joint_cells_find_the_partner_of_an_interaction_with_the_top_variable() {
    // r = 1.5 s(ground) (1 + sign(elevation)) + N(0, 0.5): the ground alone explains about
    // half, ground x elevation all of the planted variance (a ground effect that exists
    // only at high elevation). Expected: planted variance 4.5, so
    // EF(ground) ~ 2.25 / (4.5 + 0.25) = 0.47 and EF(joint) ~ 4.5 / 4.75 = 0.95
    // (less the binning loss of sign(elevation) at the median bin).
    let mut t = table(&SHAPE, Grain::La, 23, |rng, _, m, v, t| {
        let s = if m % 2 == 0 { -1.0 } else { 1.0 };
        1.5 * s * (1.0 + value(t, v, Variable::ElevationAngle).signum()) + 0.5 * rng.normal()
    });
    heights_per_microphone(&mut t);
    let a = attribute(&t, Grain::La, &AttributionOptions::default()).unwrap();
    let top = &a.ranking[0];
    assert!(matches!(
        top.variable_id,
        Variable::GroundType | Variable::MicrophoneHeight
    ));
    assert!(
        (top.explained_fraction - 0.47).abs() < 0.05,
        "{}",
        top.explained_fraction
    );
    let pair = a.top_pair.as_ref().unwrap();
    assert_eq!(pair.variables[1], "elevation-angle", "{pair:?}");
    assert!(
        pair.explained_fraction > 0.9 && pair.significant,
        "{pair:?}"
    );
    let elev = find(&a, Variable::ElevationAngle);
    assert!((elev.conditional_fraction.unwrap() - pair.gain_over_top).abs() < 1e-12);
    // Must not fire: a noise variable adds nothing beyond the top one.
    let mass = find(&a, Variable::Mass);
    assert!(mass.conditional_fraction.unwrap().abs() < 0.01, "{mass:?}");
    assert!(top.conditional_fraction.is_none());
}

#[test]
fn no_interaction_is_claimed_when_the_top_variable_explains_everything() {
    let mut t = table(&SHAPE, Grain::La, 24, |rng, _, m, _, _| {
        let s = if m % 2 == 0 { -1.0 } else { 1.0 };
        2.0 * s + 0.5 * rng.normal()
    });
    heights_per_microphone(&mut t);
    let a = attribute(&t, Grain::La, &AttributionOptions::default()).unwrap();
    let pair = a.top_pair.as_ref().unwrap();
    assert!(!pair.significant && pair.gain_over_top < 0.01, "{pair:?}");
}

#[test]
fn a_nearly_flight_level_variable_gets_the_flyover_permutation_baseline() {
    // Per-flyover errors; the headwind takes one value per flyover except on 2 % of the
    // samples (the wind shear along a descent): it still counts as flight-level, so the
    // baseline permutes it among flyovers and is far from 0, as for the mass.
    let shape = Shape {
        flyovers: 12,
        mics: 8,
        frames: 20,
        bands: 4,
    };
    let mut u = std::collections::HashMap::new();
    let mut t = table(&shape, Grain::La, 25, |rng, f, _, _, _| {
        *u.entry(f).or_insert_with(|| 3.0 * rng.normal()) + 0.2 * rng.normal()
    });
    let c = t.column(Variable::Headwind).unwrap();
    let p = t.column(Variable::PitchRate).unwrap();
    for (i, s) in t.samples.iter_mut().enumerate() {
        let base = if s.flyover % 2 == 0 { -5.0 } else { 5.0 };
        s.set_value(c, if i % 50 == 0 { 0.0 } else { base });
        // A variable varying within flyovers on 30 % of the samples is sample-level.
        if i % 10 < 3 {
            s.set_value(p, s.value(p) * 0.5);
        }
    }
    let options = AttributionOptions {
        permutations: 20,
        ..AttributionOptions::default()
    };
    let a = attribute(&t, Grain::La, &options).unwrap();
    let head = find(&a, Variable::Headwind);
    assert!(head.permutation_max_fraction > 0.05, "{head:?}");
    let pitch = find(&a, Variable::PitchRate);
    assert!(pitch.permutation_max_fraction.abs() < 0.02, "{pitch:?}");
}
