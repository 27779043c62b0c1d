//! The diagnosis on synthetic residual tables of all three verdict grains (SEL, LAmax, LA
//! frames around the peak): a planted 0.6-0.8 dB physical effect under a per-flyover
//! support error twice as large is found, support is told apart, collinear proxies are
//! grouped, and pure noise yields no significant variable.

use super::synthetic::Rng;
use hemiprint::effects::Variable;
use hemiprint::validation::{
    DiagnosisOptions, FlyoverInfo, Grain, MicrophoneInfo, ResidualSample, ResidualTable, Role,
    VariableKind, diagnose, diagnose_with_in_sample, role_of, share_values, standard_columns,
};

const FLYOVERS: usize = 40;
const MICS: usize = 12;
const FRAMES: usize = 21;

/// Flight-level variables of the synthetic tables (constant within a flyover).
const FLIGHT_LEVEL: [Variable; 6] = [
    Variable::Mass,
    Variable::Temperature,
    Variable::Humidity,
    Variable::Pressure,
    Variable::LapseRate,
    Variable::WindSpeed,
];

/// A table with SEL, LAmax and LA samples. Variables are independent uniform noise in
/// [-10, 10] (flight-level ones drawn once per flyover, the others per frame); the measured
/// LA peaks at the middle frame (70 dB, 1.5 dB per frame down); the residual of a frame is
/// `residual(rng, flyover, mic, values)`, SEL and LAmax take the residual and variables of
/// the middle frame plus half a dB of their own noise.
fn table(
    seed: u64,
    mut residual: impl FnMut(&mut Rng, usize, usize, &dyn Fn(Variable) -> f64) -> f64,
) -> ResidualTable {
    let mut rng = Rng(seed);
    let mut columns = standard_columns();
    for c in &mut columns {
        match c.variable {
            Variable::Microphone => c.labels = (0..MICS).map(|m| format!("M{m:02}")).collect(),
            Variable::GroundType => c.labels = vec!["grass".into(), "concrete".into()],
            _ => {}
        }
    }
    let col = |v: Variable| columns.iter().position(|c| c.variable == v).unwrap();
    let mut t = ResidualTable {
        flyovers: (0..FLYOVERS)
            .map(|f| FlyoverInfo {
                id: format!("F{f:03}"),
                description: "level".into(),
                flight_type: "level".into(),
                t0_s: 0.0,
            })
            .collect(),
        microphones: (0..MICS)
            .map(|m| MicrophoneInfo {
                id: format!("M{m:02}"),
                ground: if m % 2 == 0 { "grass" } else { "concrete" }.into(),
                x_m: 0.0,
                y_m: m as f64,
            })
            .collect(),
        bands: vec![],
        variables: columns.clone(),
        samples: Vec::new(),
        effects: Vec::new(),
    };
    for f in 0..FLYOVERS {
        let flight: Vec<(usize, f64)> = FLIGHT_LEVEL
            .iter()
            .map(|&v| (col(v), 20.0 * rng.uniform() - 10.0))
            .collect();
        for m in 0..MICS {
            for i in 0..FRAMES {
                let mut values: Vec<f64> = columns
                    .iter()
                    .map(|c| match (c.variable, c.kind) {
                        (Variable::Microphone, _) => m as f64,
                        (Variable::GroundType, _) => (m % 2) as f64,
                        (Variable::MicrophoneHeight, _) => 1.2 * (m % 2) as f64,
                        (Variable::Band | Variable::AtmosphericAttenuation, _) => f64::NAN,
                        (_, VariableKind::Categorical) => (rng.next_u64() % 2) as f64,
                        (_, VariableKind::Continuous) => 20.0 * rng.uniform() - 10.0,
                    })
                    .collect();
                for &(c, v) in &flight {
                    values[c] = v;
                }
                let value = |v: Variable| values[col(v)];
                let e = residual(&mut rng, f, m, &value);
                let measured = 70.0 - 1.5 * (i as f64 - (FRAMES / 2) as f64).abs();
                let sample = |grain, measured: f64, e: f64| {
                    ResidualSample::new(
                        grain,
                        f as u16,
                        m as u16,
                        i as f64 * 0.5,
                        measured,
                        measured + e,
                        share_values(&values),
                    )
                };
                t.samples.push(sample(Grain::La, measured, e));
                if i == FRAMES / 2 {
                    for g in [Grain::Sel, Grain::Lamax] {
                        let n = 0.5 * rng.normal();
                        t.samples.push(sample(g, measured, e + n));
                    }
                }
            }
        }
    }
    t
}

/// Per-flyover support error: `N(0, sd)` for each flyover, drawn once.
fn flyover_offsets(seed: u64, sd: f64) -> Vec<f64> {
    let mut rng = Rng(seed);
    (0..FLYOVERS).map(|_| sd * rng.normal()).collect()
}

#[test]
fn roles_split_support_from_physics() {
    for v in [
        Variable::AlphaTpp,
        Variable::Phi3,
        Variable::KeyDistance,
        Variable::DirectionOutside,
        Variable::TimeInRecording,
        Variable::KeySpan,
    ] {
        assert_eq!(role_of(v), Role::Support, "{v:?}");
    }
    for v in [
        Variable::DopplerFactor,
        Variable::Temperature,
        Variable::Microphone,
        Variable::PitchRate,
    ] {
        assert_eq!(role_of(v), Role::Physical, "{v:?}");
    }
}

#[test]
fn a_frame_level_effect_under_a_larger_support_error_is_found_first() {
    // 0.8 dB sign(pitch rate) under a 1.5 dB per-flyover support error and 1 dB noise.
    let offsets = flyover_offsets(3, 1.5);
    let t = table(21, |rng, f, _, v| {
        offsets[f] + 0.8 * v(Variable::PitchRate).signum() + rng.normal()
    });
    let d = diagnose(&t, &DiagnosisOptions::default()).unwrap();
    let top = &d.ranking[0];
    assert_eq!(top.carrier_id, Variable::PitchRate, "{}", d.verdict);
    assert!(top.significant, "{}", d.verdict);
    assert!(
        (top.explained_rms_db - 0.8).abs() < 0.25,
        "{}",
        top.explained_rms_db
    );
    for u in &d.ranking[1..] {
        assert!(!u.significant, "{} significant: {}", u.name, d.verdict);
    }
}

#[test]
fn a_flight_level_effect_is_found_among_per_flyover_errors() {
    // 0.9 dB rms linear in temperature (uniform in [-10, 10]: sd 5.77) under a 0.8 dB
    // per-flyover error that no variable explains: a flight-level variable has 40 values,
    // one per flyover, and the flyover-level test needs its effect near the per-flyover
    // scatter to reach p < 0.05 / 40.
    let offsets = flyover_offsets(5, 0.8);
    let t = table(22, |rng, f, _, v| {
        offsets[f] + 0.9 / 5.77 * v(Variable::Temperature) + 0.7 * rng.normal()
    });
    let d = diagnose(&t, &DiagnosisOptions::default()).unwrap();
    let top = &d.ranking[0];
    assert_eq!(top.carrier_id, Variable::Temperature, "{}", d.verdict);
    assert!(top.significant, "{}", d.verdict);
    assert!(top.effects.contains(&"atmospheric-absorption".to_string()));
    // The verdict suggests the fitted correction in the ranked variable, in one sentence.
    assert!(
        d.verdict.contains("--versus seed,fit:temperature") && !d.verdict.contains("  "),
        "{}",
        d.verdict
    );
    // And the catalog's effects acting through it, each to try added to the model.
    assert!(
        d.verdict
            .contains(&format!("--effects seed --versus seed,{}", top.effects[0])),
        "{}",
        d.verdict
    );
    // Against the validated model: its own effects are not offered, and the commands add
    // to its list.
    let model: Vec<String> = hemiprint::effects::EffectList::seed()
        .infos()
        .into_iter()
        .map(|e| e.name)
        .collect();
    let mut d = d;
    d.against_model(&model, &DiagnosisOptions::default());
    let top = &d.ranking[0];
    assert!(
        !top.effects.iter().any(|e| model.contains(e)),
        "{:?}",
        top.effects
    );
    assert!(
        top.effects_in_model
            .contains(&"atmospheric-absorption".to_string())
    );
    let list = "seed";
    assert!(
        d.verdict.contains(&format!(
            "--effects {list} --versus {list},{}",
            top.effects[0]
        )) && d
            .verdict
            .contains(&format!("--versus {list},fit:temperature")),
        "{}",
        d.verdict
    );
}

#[test]
fn an_atmospheric_effect_that_acts_at_one_end_of_the_rotor_state_is_found() {
    // A change with the temperature only where alpha_TPP is high (BVI): 1.2 dB per sd of
    // the temperature times max(alpha, 0) / 10, about 0.5 dB rms, under a 0.8 dB
    // per-flyover error. Its line through every sample is a quarter of its slope there;
    // the slope that varies with alpha_TPP carries it (with one line for the temperature it
    // is first as well, 0.42 dB, but Holm's p is 0.92).
    let offsets = flyover_offsets(9, 0.8);
    let t = table(31, |rng, f, _, v| {
        let bvi = v(Variable::AlphaTpp).max(0.0) / 10.0;
        offsets[f] + 1.2 / 5.77 * v(Variable::Temperature) * bvi + 0.7 * rng.normal()
    });
    let d = diagnose(&t, &DiagnosisOptions::default()).unwrap();
    let top = &d.ranking[0];
    assert_eq!(top.carrier_id, Variable::Temperature, "{}", d.verdict);
    assert!(
        top.significant && top.explained_rms_db >= 0.3,
        "{}",
        d.verdict
    );
    // How it varies: across the temperature's range (about 20 K) the change is
    // 20 x 1.2 / 5.77 x max(alpha, 0) / 10: none at the 10th percentile of alpha (about
    // -8 deg), 3.3 dB at the 90th (about +8 deg), where the best line in alpha through the
    // hinge gives 2.2 dB, less the ridge's shrinkage.
    let r = top.rotor_state_slope.as_ref().expect("a slope that varies");
    assert!(
        r.alpha_tpp_deg[0] < -6.0 && r.alpha_tpp_deg[1] > 6.0,
        "{r:?}"
    );
    assert!(
        (1.0..2.5).contains(&r.change_db[1]) && r.change_db[0].abs() < 0.3,
        "{r:?}"
    );
    assert!(d.verdict.contains("dB at alpha_TPP >="), "{}", d.verdict);
}

#[test]
fn microphone_offsets_rank_the_microphone_group_first() {
    let mut rng = Rng(9);
    let mic: Vec<f64> = (0..MICS).map(|_| 0.7 * rng.normal()).collect();
    let offsets = flyover_offsets(7, 1.5);
    let t = table(23, |rng, f, m, _| offsets[f] + mic[m] + rng.normal());
    let d = diagnose(&t, &DiagnosisOptions::default()).unwrap();
    let top = &d.ranking[0];
    assert_eq!(top.carrier_id, Variable::Microphone, "{}", d.verdict);
    assert!(top.significant);
    // Ground type and height are functions of the microphone: one group.
    for v in ["ground-type", "microphone-height"] {
        assert!(top.members.iter().any(|m| m == v), "{:?}", top.members);
    }
}

#[test]
fn a_ground_type_offset_is_carried_by_the_coarser_member() {
    let offsets = flyover_offsets(8, 1.0);
    let t = table(24, |rng, f, m, _| {
        offsets[f] + if m % 2 == 0 { 0.7 } else { -0.7 } + rng.normal()
    });
    let d = diagnose(&t, &DiagnosisOptions::default()).unwrap();
    let top = &d.ranking[0];
    assert!(top.significant);
    assert!(
        top.carrier_id == Variable::GroundType || top.carrier_id == Variable::MicrophoneHeight,
        "{}: {:?}",
        top.carrier,
        top.member_importance_db2
    );
}

#[test]
fn support_error_is_support_and_no_physical_variable_is_significant() {
    // 2 dB sign(alpha_TPP) + 1 dB over time within the recording + per-flyover error:
    // every pattern is support.
    let offsets = flyover_offsets(4, 1.0);
    let t = table(25, |rng, f, _, v| {
        offsets[f]
            + 2.0 * v(Variable::AlphaTpp).signum()
            + 0.1 * v(Variable::KeyDistance)
            + rng.normal()
    });
    let d = diagnose(&t, &DiagnosisOptions::default()).unwrap();
    assert!(
        d.support.explained_rms_db > 1.7,
        "support {}",
        d.support.explained_rms_db
    );
    assert!(d.support.p_value < 0.01);
    assert_eq!(d.support.terms[0].variable_id, Variable::AlphaTpp);
    for u in &d.ranking {
        assert!(!u.significant, "{} significant: {}", u.name, d.verdict);
    }
    assert!(d.verdict.contains("No physical variable"), "{}", d.verdict);
}

/// Pure noise under a per-flyover support error: the family-wise level holds. Any one
/// campaign of noise has a chance `alpha` = 0.05 of a significant unit; over 16 campaigns a
/// calibrated test gives three or more in 4.3 % of cases (binomial), an anti-conservative
/// one (a raw p-value that does not hold its level) more. The first is also diagnosed twice,
/// bit-identically.
#[test]
fn pure_noise_holds_the_family_wise_level_and_is_deterministic() {
    let mut campaigns_with_a_finding = Vec::new();
    for seed in 26..42u64 {
        let offsets = flyover_offsets(seed - 20, 1.5);
        let t = table(seed, |rng, f, _, _| offsets[f] + rng.normal());
        let d = diagnose(&t, &DiagnosisOptions::default()).unwrap();
        if let Some(u) = d.ranking.iter().find(|u| u.significant) {
            campaigns_with_a_finding.push(format!("seed {seed}: {}", u.name));
        }
        if seed == 26 {
            let again = diagnose(&t, &DiagnosisOptions::default()).unwrap();
            assert_eq!(d, again);
        }
    }
    assert!(
        campaigns_with_a_finding.len() <= 2,
        "{campaigns_with_a_finding:?}"
    );
}

#[test]
fn bad_options_and_too_few_flyovers_are_errors() {
    let t = table(27, |rng, _, _, _| rng.normal());
    for o in [
        DiagnosisOptions {
            folds: 1,
            ..DiagnosisOptions::default()
        },
        DiagnosisOptions {
            ridge: f64::NAN,
            ..DiagnosisOptions::default()
        },
        DiagnosisOptions {
            alpha: 1.5,
            ..DiagnosisOptions::default()
        },
    ] {
        assert!(diagnose(&t, &o).is_err());
    }
    let mut few = t.clone();
    few.samples.retain(|s| s.flyover < 2);
    assert!(diagnose(&few, &DiagnosisOptions::default()).is_err());
}

#[test]
fn the_in_sample_run_measures_support_and_tames_support_outliers() {
    // Five flyovers with a 6 dB support error, the others 0.5 dB; a 0.7 dB effect of
    // sign(pitch rate) everywhere. In-sample: 0.3 dB noise only.
    let outlier = |f: usize| f % 8 == 3;
    let offsets = flyover_offsets(11, 0.5);
    let loo = table(31, |rng, f, _, v| {
        offsets[f]
            + if outlier(f) { -6.0 } else { 0.0 }
            + 0.7 * v(Variable::PitchRate).signum()
            + rng.normal()
    });
    let in_sample = table(32, |rng, _, _, _| 0.3 * rng.normal());
    let d = diagnose_with_in_sample(&loo, &in_sample, &DiagnosisOptions::default()).unwrap();
    let i = d.support.in_sample.as_ref().unwrap();
    // Support: 5 of 40 flyovers at 6 dB, the rest 0.5 dB: sqrt(5/40 * 36 + 0.25) = 2.17 dB,
    // plus the effect and the noise against the in-sample floor.
    assert!(
        i.support_rms_db > 2.0 && i.support_rms_db < 2.8,
        "{}",
        i.support_rms_db
    );
    // 0.3 dB per frame, plus the 0.5 dB of their own that SEL and LAmax samples carry.
    assert!(i.in_sample_rms_db < 0.6, "{}", i.in_sample_rms_db);
    assert_eq!(
        d.ranking[0].carrier_id,
        Variable::PitchRate,
        "{}",
        d.verdict
    );
    assert!(d.ranking[0].significant, "{}", d.verdict);
    assert!(d.verdict.contains("in-sample"), "{}", d.verdict);
}

#[test]
fn a_change_between_flights_at_one_ground_class_is_found() {
    // Every flight, the grass microphones (even indices) move together by a deviate of
    // 0.7 dB sd that no variable records, under a 1.5 dB per-flyover support error and
    // 0.3 dB noise: the flyover x ground-type interaction, which no ranked variable can
    // carry out of fold.
    let offsets = flyover_offsets(7, 1.5);
    let ground = flyover_offsets(8, 0.7);
    let t = table(31, |rng, f, m, _| {
        offsets[f] + if m % 2 == 0 { ground[f] } else { 0.0 } + 0.3 * rng.normal()
    });
    let d = diagnose(&t, &DiagnosisOptions::default()).unwrap();
    let b = d.between_flights.as_ref().expect("two ground classes");
    assert!(b.significant, "{b:?}");
    assert!(b.p_value <= 0.002, "{b:?}");
    // The microphones stand on a line, the classes alternating: each one's three nearest
    // are two of the other class and one of its own, so its departure from them carries
    // 2/3 of the deviate with its class's sign, and the contrast 4/3 of it: 0.93 dB sd.
    // Each SEL sample has 0.58 dB of noise (the frame's 0.3 dB and 0.5 dB of its own),
    // which random groups of the microphones show too.
    assert!(
        (b.excess_db - 0.93).abs() < 0.3 && b.random_contrast_sd_db < 0.6,
        "{b:?}"
    );
    assert!(d.verdict.contains("Between flights"), "{}", d.verdict);
}

#[test]
fn constant_microphone_offsets_and_noise_are_not_a_change_between_flights() {
    // A constant offset per microphone (a calibration error, 0.6 dB sd) and per ground
    // class, a per-flyover support error and noise: nothing changes between flights at
    // one class, so the test holds its level over ten tables (at most two significant at
    // 0.05; the chance of three or more is 1.2 %).
    let mut significant = 0;
    for seed in 0..10u64 {
        let offsets = flyover_offsets(100 + seed, 1.5);
        let mut rng = Rng(200 + seed);
        let mics: Vec<f64> = (0..MICS)
            .map(|m| 0.6 * rng.normal() + if m % 2 == 0 { 0.5 } else { 0.0 })
            .collect();
        let t = table(300 + seed, |rng, f, m, _| {
            offsets[f] + mics[m] + 0.5 * rng.normal()
        });
        let d = diagnose(&t, &DiagnosisOptions::default()).unwrap();
        let b = d.between_flights.as_ref().expect("two ground classes");
        if b.significant {
            significant += 1;
        }
        assert_eq!(b.significant, d.verdict.contains("Between flights"));
    }
    assert!(significant <= 2, "{significant} of 10 significant");
}
