//! Effects written outside the crate: the registry, the stored names and versions, and the
//! `custom_effect` example.

use crate::util;
use hemiprint::database::{
    DatabaseFileError, ingest, read_database, read_database_with, write_database,
};
use hemiprint::effects::{
    Effect, EffectError, EffectInfo, EffectList, PathTabulation, Registry, Stage, Variable,
};
use hemiprint::footprint::{ConditionPooling, Predictor};
use std::sync::OnceLock;

/// A key-only user effect (it changes nothing): what the registry must carry through.
#[derive(Debug)]
struct Marker {
    version: u32,
    gain: &'static str,
}

impl Effect for Marker {
    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "marker".into(),
            version: self.version,
            stages: vec![Stage::KeyDerivation],
            description: "changes nothing".into(),
            reference: "none".into(),
            acts_through: vec![Variable::Mass],
            parameters: vec![("gain".into(), self.gain.into())],
        }
    }
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::NotOnPath
    }
}

fn registry(version: u32, gain: &'static str) -> Registry {
    Registry::builtin()
        .with(move || Box::new(Marker { version, gain }))
        .unwrap()
}

/// The foreign campaign's database built with `seed,marker`, written once.
fn database_file() -> &'static std::path::Path {
    static FILE: OnceLock<(tempfile::TempDir, std::path::PathBuf)> = OnceLock::new();
    &FILE
        .get_or_init(|| {
            let campaign = hemiprint::campaign::read_campaign(&util::data("foreign-campaign"))
                .unwrap()
                .campaign;
            let effects = registry(1, "0").parse("seed,marker").unwrap();
            let (db, _) = ingest(&campaign, &effects, &Default::default()).unwrap();
            let dir = tempfile::tempdir().unwrap();
            let path = dir.path().join("marker.hemi");
            write_database(&db, &path).unwrap();
            (dir, path)
        })
        .1
}

#[test]
fn a_database_built_with_a_user_effect_needs_it_to_load() {
    let path = database_file();
    // Without the effect: refused, naming it and what to do.
    let e = read_database(path).unwrap_err();
    assert!(matches!(
        &e,
        DatabaseFileError::Effects {
            source: EffectError::NotRegistered { name, version: 1, .. },
            ..
        } if name == "marker"
    ));
    let text = e.to_string();
    assert!(
        text.contains("marker.hemi")
            && text.contains("`marker`")
            && text.contains("Registry::with"),
        "{text}"
    );
    // With it: loads, and the effect list comes back in order.
    let db = read_database_with(path, &registry(1, "0")).unwrap();
    let list = registry(1, "0").effects_for(&db.effects).unwrap();
    assert_eq!(list.names().last().map(String::as_str), Some("marker"));
    // Another version or other parameters: refused.
    assert!(matches!(
        read_database_with(path, &registry(2, "0")),
        Err(DatabaseFileError::Effects {
            source: EffectError::VersionMismatch {
                stored: 1,
                registered: 2,
                ..
            },
            ..
        })
    ));
    assert!(matches!(
        read_database_with(path, &registry(1, "3")),
        Err(DatabaseFileError::Effects {
            source: EffectError::ParametersMismatch { .. },
            ..
        })
    ));
}

#[test]
fn a_predictor_takes_the_user_effect_list_and_refuses_another() {
    let db = read_database_with(database_file(), &registry(1, "0")).unwrap();
    // The built-in catalog cannot rebuild it.
    assert!(Predictor::new(&db).is_err());
    let list = registry(1, "0").effects_for(&db.effects).unwrap();
    let p = Predictor::with_effects(&db, ConditionPooling::default(), Some(&list)).unwrap();
    assert!(p.effects().contains("marker"));
    // A list that is not the database's is refused.
    let seed = EffectList::seed();
    assert!(Predictor::with_effects(&db, ConditionPooling::default(), Some(&seed)).is_err());
}

#[test]
fn a_registry_refuses_a_second_effect_of_one_name_and_a_preset_name() {
    assert!(matches!(
        registry(1, "0").with(|| Box::new(Marker {
            version: 1,
            gain: "0"
        })),
        Err(EffectError::Duplicate(_))
    ));
    #[derive(Debug)]
    struct Seed;
    impl Effect for Seed {
        fn info(&self) -> EffectInfo {
            EffectInfo {
                name: "seed".into(),
                version: 1,
                stages: vec![],
                description: String::new(),
                reference: String::new(),
                acts_through: vec![],
                parameters: vec![],
            }
        }
    }
    assert!(Registry::builtin().with(|| Box::new(Seed)).is_err());
    // EffectList::new refuses two effects of one name.
    assert!(matches!(
        EffectList::new(vec![
            Box::new(Marker {
                version: 1,
                gain: "0"
            }),
            Box::new(Marker {
                version: 1,
                gain: "0"
            }),
        ]),
        Err(EffectError::Duplicate(_))
    ));
    // The built-in presets parse the same through the registry.
    assert_eq!(
        registry(1, "0").parse("seed").unwrap().names(),
        EffectList::seed().names()
    );
}

/// `examples/custom_effect.rs` (built by `cargo test` with the other examples) runs, its
/// propagation effect lowers the leave-one-out error of the foreign campaign to the built-in
/// spreading's, its source-side correction removes the error of its hidden truth, and the
/// database it writes is refused without the effect.
#[test]
fn the_custom_effect_example_lowers_the_leave_one_out_error() {
    let exe = std::env::current_exe().unwrap();
    let example = exe
        .parent()
        .and_then(|deps| deps.parent())
        .map(|profile| profile.join("examples").join("custom_effect"))
        .unwrap();
    assert!(example.exists(), "{} not built", example.display());
    let run = std::process::Command::new(&example).output().unwrap();
    let out = String::from_utf8_lossy(&run.stdout);
    assert!(
        run.status.success(),
        "{out}\n{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let line = out
        .lines()
        .find(|l| l.starts_with("straight-spreading: SEL rms"))
        .unwrap_or_else(|| panic!("{out}"));
    let numbers: Vec<f64> = line
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter_map(|w| w.parse().ok())
        .collect();
    let (without, with, builtin) = (numbers[0], numbers[1], numbers[2]);
    assert!(with < 0.5 * without, "{line}");
    assert!((with - builtin).abs() < 0.05, "{line}");
    // The source-side correction removes its hidden truth's error.
    let line = out
        .lines()
        .find(|l| l.starts_with("temperature-level: SEL rms"))
        .unwrap_or_else(|| panic!("{out}"));
    let n: Vec<f64> = line
        .split(|c: char| !(c.is_ascii_digit() || c == '.'))
        .filter_map(|w| w.parse().ok())
        .collect();
    assert!(n[1] < 0.5 * n[0] && (n[1] - n[2]).abs() < 0.05, "{line}");
    assert!(out.contains("read with the registry: ok"), "{out}");
    assert!(out.contains("read without it: refused"), "{out}");
}

/// A source-stage effect written by a user: `ΔL = slope (T − 15 °C)` dB in every band (a
/// per-flyover change through the flight's temperature), or `amplitude cos θ3` dB (a change
/// with the direction only).
#[derive(Debug, Clone, Copy)]
enum SourceLevel {
    PerKelvin(f64),
    Constant(f64),
    CosTheta3(f64),
}

impl Effect for SourceLevel {
    fn info(&self) -> EffectInfo {
        let (name, value) = match self {
            SourceLevel::PerKelvin(x) => ("temperature-level", x),
            SourceLevel::Constant(x) => ("constant-level", x),
            SourceLevel::CosTheta3(x) => ("cos-theta3-level", x),
        };
        EffectInfo {
            name: name.into(),
            version: 1,
            stages: vec![Stage::SourceCorrection],
            description: "a test source change".into(),
            reference: "none".into(),
            acts_through: vec![Variable::Temperature],
            parameters: vec![("value".into(), value.to_string())],
        }
    }
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::NotOnPath
    }
    fn prepare_source(
        &self,
        context: &hemiprint::effects::KeyContext,
        _bands: &hemiprint::acoustics::bands::BandGrid,
    ) -> Result<Option<Box<dyn hemiprint::effects::PreparedSource>>, EffectError> {
        Ok(Some(Box::new(PreparedLevel {
            level: *self,
            temperature_c: context.atmosphere.temperature_c,
        })))
    }
}

struct PreparedLevel {
    level: SourceLevel,
    temperature_c: f64,
}

impl hemiprint::effects::PreparedSource for PreparedLevel {
    fn name(&self) -> &'static str {
        "test-level"
    }
    fn depends_on_direction(&self) -> bool {
        matches!(self.level, SourceLevel::CosTheta3(_))
    }
    fn add_level_change_db(
        &self,
        _instant: &hemiprint::effects::KeyedInstant,
        direction: &hemiprint::geometry::Directivity,
        band_db: &mut [f64],
    ) {
        let dl = match self.level {
            SourceLevel::PerKelvin(k) => k * (self.temperature_c - 15.0),
            SourceLevel::Constant(c) => c,
            SourceLevel::CosTheta3(a) => a * direction.theta3_deg.to_radians().cos(),
        };
        band_db.iter_mut().for_each(|x| *x += dl);
    }
}

fn with_source(level: SourceLevel) -> EffectList {
    Registry::builtin()
        .with(move || Box::new(level))
        .unwrap()
        .parse(&format!("seed,{}", level.info().name))
        .unwrap()
}

/// `campaign` with a hidden source change of `db_per_k (T − 15 °C)` dB added to every level
/// of each flight (`T` its temperature).
fn with_hidden_temperature_change(
    campaign: &hemiprint::campaign::Campaign,
    db_per_k: f64,
) -> hemiprint::campaign::Campaign {
    let mut hidden = campaign.clone();
    for f in &mut hidden.flights {
        let dl = (db_per_k * (f.atmosphere.temperature_c - 15.0)) as f32;
        f.levels.values.iter_mut().for_each(|v| *v += dl);
    }
    hidden
}

fn foreign_campaign() -> hemiprint::campaign::Campaign {
    hemiprint::campaign::read_campaign(&util::data("foreign-campaign"))
        .unwrap()
        .campaign
}

fn loo(
    campaign: &hemiprint::campaign::Campaign,
    effects: &EffectList,
) -> hemiprint::validation::LooResult {
    hemiprint::validation::run_loo(
        campaign,
        effects,
        &hemiprint::validation::FootprintCore,
        &hemiprint::validation::LooOptions::default(),
    )
    .unwrap()
}

/// A source change that is the same for every state and direction is normalised out at
/// ingest and added back in every prediction: leave-one-out is unchanged.
#[test]
fn a_constant_source_change_cancels_between_ingest_and_prediction() {
    use hemiprint::validation::Grain;
    let campaign = foreign_campaign();
    let seed = loo(&campaign, &EffectList::seed());
    let shifted = loo(&campaign, &with_source(SourceLevel::Constant(3.0)));
    for g in [Grain::Sel, Grain::Lamax, Grain::La] {
        let (a, b) = (seed.rms_db(g, &|_| true), shifted.rms_db(g, &|_| true));
        assert!((a - b).abs() < 1e-3, "{g:?}: {a} vs {b}");
    }
}

/// The foreign campaign with a hidden source change of 0.15 dB per kelvin from 15 °C (its
/// flights span 3.5-29 °C: −1.7 to +2.1 dB): without the effect leave-one-out carries the
/// other flights' temperatures; with it, the error is the clean campaign's.
#[test]
fn a_source_effect_removes_the_error_of_its_hidden_truth() {
    use hemiprint::validation::Grain;
    let clean = foreign_campaign();
    let hidden = with_hidden_temperature_change(&clean, 0.15);
    let all = |_: &str| true;
    let base = loo(&clean, &EffectList::seed()).rms_db(Grain::Sel, &all);
    let missing = loo(&hidden, &EffectList::seed()).rms_db(Grain::Sel, &all);
    let with_effect = loo(&hidden, &with_source(SourceLevel::PerKelvin(0.15)));
    let added = with_effect.rms_db(Grain::Sel, &all);
    // The diagnosis of that run names the user's effect beside the catalog's.
    assert!(
        with_effect
            .table
            .effects_acting_through(Variable::Temperature)
            .contains(&"temperature-level".to_string())
    );
    eprintln!("SEL rms: clean {base:.3}, hidden {missing:.3}, with the effect {added:.3} dB");
    assert!(missing > base + 0.5, "{missing} vs {base}");
    assert!((added - base).abs() < 0.05, "{added} vs {base}");
}

/// The foreign campaign with the ambient law of `ambient-scaling` hidden in its levels (each
/// flight's change `20 lg(p_0/p_ref) − 30 lg(T/T_ref)` at its mean hub height; its flights
/// span 3.5-29 °C): the built-in effect undoes it, leave-one-out returns to the clean
/// campaign's, and the diagnosis names it through the temperature.
#[test]
fn the_ambient_scaling_effect_removes_its_hidden_law() {
    use hemiprint::effects::ambient_scaling::ambient_level_change_db;
    use hemiprint::flight::density::{pressure_at_height_kpa, temperature_at_height_k};
    use hemiprint::validation::Grain;
    let clean = foreign_campaign();
    let mut hidden = clean.clone();
    let mut changes = Vec::new();
    for f in &mut hidden.flights {
        let z = f.track.iter().map(|s| s.position_m[2]).sum::<f64>() / f.track.len() as f64;
        let dl = ambient_level_change_db(
            pressure_at_height_kpa(&f.atmosphere, z),
            temperature_at_height_k(&f.atmosphere, z),
        );
        changes.push(dl);
        f.levels.values.iter_mut().for_each(|v| *v += dl as f32);
    }
    let all = |_: &str| true;
    let base = loo(&clean, &EffectList::seed()).rms_db(Grain::Sel, &all);
    let missing = loo(&hidden, &EffectList::seed()).rms_db(Grain::Sel, &all);
    let list = EffectList::parse("seed,ambient-scaling").unwrap();
    let with_effect = loo(&hidden, &list);
    let added = with_effect.rms_db(Grain::Sel, &all);
    assert!(
        with_effect
            .table
            .effects_acting_through(Variable::Temperature)
            .contains(&"ambient-scaling".to_string())
    );
    eprintln!(
        "hidden changes {changes:.2?} dB; SEL rms: clean {base:.3}, hidden {missing:.3}, \
         with ambient-scaling {added:.3} dB"
    );
    let spread = changes.iter().cloned().fold(f64::MIN, f64::max)
        - changes.iter().cloned().fold(f64::MAX, f64::min);
    assert!(spread > 0.8, "{changes:?}");
    assert!(missing > base + 0.1, "{missing} vs {base}");
    assert!((added - base).abs() < 0.05, "{added} vs {base}");
}

/// A change with the direction only (1.5 dB cos θ3) is normalised at ingest and added back
/// at the predicted direction, in the exact path kernel and in the tabulated carpet kernel's
/// emission grid: both footprints stay within 0.1 dB SEL of the footprint without it (only
/// the interpolation of the normalised directivity differs).
#[test]
fn a_direction_dependent_source_change_is_applied_in_both_carpet_kernels() {
    use hemiprint::footprint::{CarpetOptions, Receiver, predict_carpet};
    let campaign = foreign_campaign();
    let procedure =
        hemiprint::flight::Procedure::from_file(&util::root().join("examples/level_flyover.toml"))
            .unwrap();
    let trajectory = procedure.trajectory().unwrap();
    let mut receivers = Vec::new();
    for j in 0..7 {
        for i in 0..9 {
            receivers.push(Receiver {
                position_m: [-800.0 + 200.0 * i as f64, -600.0 + 200.0 * j as f64, 1.2],
                height_m: 1.2,
                flow_resistivity_kpa_s_m2: 200.0,
            });
        }
    }
    let sel = |effects: &EffectList, exact: bool| -> Vec<f64> {
        let (db, _) = ingest(&campaign, effects, &Default::default()).unwrap();
        let p = Predictor::with_effects(&db, ConditionPooling::default(), Some(effects)).unwrap();
        let context = hemiprint::effects::KeyContext {
            helicopter: &db.helicopter,
            mass_kg: procedure.mass_kg,
            atmosphere: &procedure.atmosphere,
            wind: &procedure.wind,
        };
        let keyed = effects.derive_keys(&context, &trajectory, &trajectory.emission_times(0.5));
        predict_carpet(
            &p,
            &keyed,
            procedure.mass_kg,
            &procedure.atmosphere,
            &procedure.wind,
            &receivers,
            &CarpetOptions {
                exact,
                ..CarpetOptions::default()
            },
            &|_| {},
        )
        .unwrap()
        .points
        .iter()
        .map(|q| q.metrics.sel_db)
        .collect()
    };
    let directional = with_source(SourceLevel::CosTheta3(1.5));
    for exact in [false, true] {
        let (a, b) = (sel(&EffectList::seed(), exact), sel(&directional, exact));
        let worst = a
            .iter()
            .zip(&b)
            .filter(|(x, y)| x.is_finite() && y.is_finite())
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        eprintln!("exact {exact}: worst SEL change {worst:.3} dB");
        assert!(worst < 0.1, "exact {exact}: {worst}");
    }
}

/// `Predictor::predict` takes bare states: with an effect that derives keys from the
/// flight's history (`transient-wake`) it refuses, naming the path that carries it, instead
/// of trimming without the effect.
#[test]
fn predict_from_bare_states_refuses_a_history_effect() {
    use hemiprint::footprint::{PredictOptions, Receiver};
    let campaign = foreign_campaign();
    let full = EffectList::parse("full").unwrap();
    assert_eq!(full.history_effects(), vec!["transient-wake".to_string()]);
    assert!(EffectList::seed().history_effects().is_empty());
    let (db, _) = ingest(&campaign, &full, &Default::default()).unwrap();
    let p = Predictor::new(&db).unwrap();
    let flight = &campaign.flights[0];
    let trajectory =
        hemiprint::flight::Procedure::from_file(&util::root().join("examples/level_flyover.toml"))
            .unwrap()
            .trajectory()
            .unwrap();
    let states: Vec<_> = trajectory
        .emission_times(1.0)
        .iter()
        .map(|&t| trajectory.state_at(t))
        .collect();
    let receivers = [Receiver::from_microphone(&campaign.microphones[0])];
    let e = p
        .predict(
            &states,
            flight.mass_kg,
            &flight.atmosphere,
            &flight.wind,
            &receivers,
            &PredictOptions::default(),
        )
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("transient-wake") && e.contains("predict_keyed"),
        "{e}"
    );
}

// ------------------------------------------------------------------------- rotor-speed

/// `helicopter` with a `[rotor_speed_schedule]` of `variable` (FORMAT.md).
fn scheduled(
    mut helicopter: hemiprint::domain::Helicopter,
    variable: &str,
    at: [f64; 2],
    speeds: [f64; 2],
) -> hemiprint::domain::Helicopter {
    helicopter.extra.insert(
        "rotor_speed_schedule".into(),
        format!(
            "{{ variable = \"{variable}\", at = [{:?}, {:?}], rotor_speed_rad_s = [{:?}, {:?}] }}",
            at[0], at[1], speeds[0], speeds[1]
        ),
    );
    helicopter
}

/// The keys of every flyover of `campaign` at its track times, with `effects`.
fn keys_of(
    campaign: &hemiprint::campaign::Campaign,
    effects: &EffectList,
) -> Vec<hemiprint::effects::KeyedInstant> {
    let mut out = Vec::new();
    for f in &campaign.flights {
        let context = hemiprint::effects::KeyContext::of_flight(campaign, f);
        let trajectory = hemiprint::flight::Trajectory::from_track(&f.track).unwrap();
        let times: Vec<f64> = f.track.iter().step_by(25).map(|s| s.t_s).collect();
        out.extend(effects.derive_keys(&context, &trajectory, &times));
    }
    out
}

/// With the rotor at `Ω` instead of `Ω_nom`, `C_T = T / (ρ A (Ω R)²)` and `μ = V cos α /
/// (Ω R)`: `C_T Ω²` and `μ Ω` are those of the nominal trim, `α_TPP` (a force balance) is
/// unchanged, and the source stage adds `60 lg(Ω / Ω_nom)` in every band. The schedule is
/// evaluated at the hub: by density altitude, and by the temperature at the hub height.
#[test]
fn a_scheduled_rotor_speed_rescales_the_keys_and_the_emission() {
    let mut campaign = foreign_campaign();
    let nominal = campaign.helicopter.rotor_speed_rad_s;
    let seed = keys_of(&campaign, &EffectList::seed());
    let with = EffectList::parse("seed,rotor-speed").unwrap();
    // Without a schedule the effect changes nothing.
    assert_eq!(keys_of(&campaign, &with), seed);
    // A schedule linear in temperature, wide enough that every flight is inside it.
    campaign.helicopter = scheduled(
        campaign.helicopter,
        "temperature_c",
        [-50.0, 50.0],
        [0.9 * nominal, 1.1 * nominal],
    );
    let keyed = keys_of(&campaign, &with);
    let bands = hemiprint::acoustics::bands::BandGrid::standard_50_to_10k();
    let mut i = 0;
    for f in &campaign.flights {
        let context = hemiprint::effects::KeyContext::of_flight(&campaign, f);
        let correction = with.source_correction(&context, &bands).unwrap();
        let n = f.track.iter().step_by(25).count();
        for (a, b) in seed[i..i + n].iter().zip(&keyed[i..i + n]) {
            let t_c = f.atmosphere.temperature_k_at(a.state.position_m.z) - 273.15;
            let omega = nominal * (1.0 + 0.1 * t_c / 50.0);
            assert!((b.trim.rotor_speed_rad_s - omega).abs() < 1e-9 * omega);
            let r = omega / nominal;
            let (ka, kb) = (a.keys, b.keys);
            assert!((ka.alpha_tpp_deg - kb.alpha_tpp_deg).abs() < 1e-9);
            assert!((kb.thrust_coefficient * r * r / ka.thrust_coefficient - 1.0).abs() < 1e-9);
            assert!((kb.advance_ratio * r / ka.advance_ratio - 1.0).abs() < 1e-9);
            let change = correction.instant_level_change_db(b);
            assert!(change.iter().all(|&d| (d - 60.0 * r.log10()).abs() < 1e-9));
        }
        i += n;
    }
    // By density altitude: a flat schedule is the nominal speed's keys, bit for bit.
    campaign.helicopter.extra.clear();
    campaign.helicopter = scheduled(
        campaign.helicopter,
        "density_altitude_m",
        [0.0, 1000.0],
        [nominal, nominal],
    );
    assert_eq!(keys_of(&campaign, &with), seed);
    // A measured speed in the track takes precedence over the schedule (FORMAT.md).
    for f in &mut campaign.flights {
        f.track
            .iter_mut()
            .for_each(|s| s.rotor_speed_rad_s = Some(1.05 * nominal));
    }
    for (a, b) in seed.iter().zip(keys_of(&campaign, &with)) {
        assert_eq!(b.trim.rotor_speed_rad_s, 1.05 * nominal);
        let ratio = b.keys.thrust_coefficient * 1.05 * 1.05 / a.keys.thrust_coefficient;
        assert!((ratio - 1.0).abs() < 1e-9);
    }
    // Without the effect the column is not used.
    assert_eq!(keys_of(&campaign, &EffectList::seed()), seed);
}

/// A schedule the effect cannot read is an error naming the effect, not a silent nominal
/// speed.
#[test]
fn an_unreadable_schedule_is_an_error_of_the_rotor_speed_effect() {
    let mut campaign = foreign_campaign();
    campaign.helicopter.extra.insert(
        "rotor_speed_schedule".into(),
        "{ variable = \"altitude\", at = [0.0], rotor_speed_rad_s = [41.0] }".into(),
    );
    let with = EffectList::parse("seed,rotor-speed").unwrap();
    let context = hemiprint::effects::KeyContext::of_flight(&campaign, &campaign.flights[0]);
    let e = with
        .source_correction(
            &context,
            &hemiprint::acoustics::bands::BandGrid::standard_50_to_10k(),
        )
        .unwrap_err()
        .to_string();
    assert!(e.contains("rotor-speed") && e.contains("altitude"), "{e}");
}

/// A rotor 5 % faster on every flight changes every key by the same factor and every
/// level by the same 1.27 dB: the range-normalised key index and the normalisation at
/// ingest undo both, and leave-one-out is the nominal rotor's to within rounding.
#[test]
fn a_uniformly_faster_rotor_leaves_leave_one_out_unchanged() {
    use hemiprint::validation::Grain;
    let mut campaign = foreign_campaign();
    let seed = loo(&campaign, &EffectList::seed());
    let fast = 1.05 * campaign.helicopter.rotor_speed_rad_s;
    campaign.helicopter = scheduled(
        campaign.helicopter,
        "density_altitude_m",
        [0.0, 1000.0],
        [fast, fast],
    );
    let with = loo(&campaign, &EffectList::parse("seed,rotor-speed").unwrap());
    for g in [Grain::Sel, Grain::Lamax, Grain::La] {
        let (a, b) = (seed.rms_db(g, &|_| true), with.rms_db(g, &|_| true));
        assert!((a - b).abs() < 1e-3, "{g:?}: {a} vs {b}");
    }
}

// ------------------------------------------------------------------------------ fit:

/// `fit:temperature` on the foreign campaign with the hidden `0.15 dB/K (T − 15 °C)` source
/// change of the test above. Fitted on all six flyovers (what ingest stores) the slopes are
/// near the hidden 0.15 dB/K in the bands that carry the A-weighted level. In leave-one-out
/// each fold fits on the flyovers that neither are the held-out one nor drew on it (two or
/// three here): it lowers the error without reaching the clean campaign's, and on the
/// clean campaign it changes the error by little (THEORY.md section 3.7 states the figures).
#[test]
fn a_fitted_correction_follows_a_hidden_source_change_and_never_sees_its_flyover() {
    use hemiprint::validation::Grain;
    use hemiprint::validation::fit::{EmissionResiduals, fit_for_database};
    let clean = foreign_campaign();
    let hidden = with_hidden_temperature_change(&clean, 0.15);
    let fit = EffectList::parse("seed,fit:temperature").unwrap();
    assert_eq!(fit.unfitted(), vec![Variable::Temperature]);
    let options = hemiprint::database::IngestOptions::default();
    let fitted = fit_for_database(&hidden, &fit, &options).unwrap();
    assert!(fitted.unfitted().is_empty());
    let info = fitted
        .infos()
        .into_iter()
        .find(|i| i.name == "fit:temperature")
        .unwrap();
    let slopes = hemiprint::effects::fitted::FittedSource::from_info(&info)
        .unwrap()
        .slope_db;
    // 250 Hz to 2 kHz (bands 7 to 16 of 50 Hz - 10 kHz).
    let mid = &slopes[7..=16];
    eprintln!("fitted slopes, 250 Hz - 2 kHz: {mid:.3?} dB/K");
    assert!(mid.iter().all(|a| (a - 0.15).abs() <= 0.06), "{mid:?}");

    // A database built with the fitted list stores the slopes and loads with them.
    let (stored, _) = ingest(&hidden, &fitted, &options).unwrap();
    let dir = tempfile::tempdir().unwrap();
    let file = dir.path().join("fit.hemi");
    write_database(&stored, &file).unwrap();
    let back = read_database(&file).unwrap();
    assert!(back.effects.contains(&info));
    assert!(Predictor::new(&back).is_ok());
    let text = hemiprint::database::summarise(&back).to_text();
    assert!(
        text.contains("fit:temperature: reference") && text.contains("fitted on 6 flyovers"),
        "{text}"
    );

    // The folds: the held-out flyover and every flyover that drew on it are left out.
    let (db, _) = ingest(&hidden, &fit, &options).unwrap();
    let metric = db.key_metric.metric;
    let parts = hemiprint::footprint::PredictorParts::new(db);
    let residuals = EmissionResiduals::of(&parts, &metric, &hidden);
    for h in &hidden.flights {
        let training = residuals.training_flyovers(&hidden, Some(&h.id));
        assert!(!training.contains(&h.id));
        assert!(
            training
                .iter()
                .all(|f| !residuals.drew_on(&hidden, f, &h.id))
        );
    }

    let all = |_: &str| true;
    let base = loo(&clean, &EffectList::seed()).rms_db(Grain::Sel, &all);
    let missing = loo(&hidden, &EffectList::seed()).rms_db(Grain::Sel, &all);
    let with_fit = loo(&hidden, &fit);
    let added = with_fit.rms_db(Grain::Sel, &all);
    let clean_fitted = loo(&clean, &fit).rms_db(Grain::Sel, &all);
    eprintln!(
        "SEL rms: clean {base:.3}, hidden {missing:.3}, with fit:temperature {added:.3}; clean with it {clean_fitted:.3} dB"
    );
    assert!(added < missing - 0.2, "{added} vs {missing}");
    assert!(clean_fitted <= base + 0.1, "{clean_fitted} vs {base}");
    assert!(
        with_fit
            .table
            .effects_acting_through(Variable::Temperature)
            .contains(&"fit:temperature".to_string())
    );
}

/// A footprint core that shares nothing between folds: each fold's database is assembled
/// and prepared by itself (the trait's default), the reference for the shared parts.
struct AssembledEachFold;

impl hemiprint::validation::FlyoverPredictor for AssembledEachFold {
    fn predict_flyover(
        &self,
        database: &hemiprint::database::Database,
        request: &hemiprint::validation::FlyoverRequest,
    ) -> Result<hemiprint::validation::PredictedFlyover, String> {
        hemiprint::validation::FootprintCore.predict_flyover(database, request)
    }
}

/// A fold of leave-one-out with a fitted correction starts from the whole campaign's
/// prepared conditions with each sample's levels read from the fold's normalised database,
/// instead of preparing that database again: every prediction is the one of the fold's own
/// database, bit for bit, for a correction in a flight-level variable and for one in an
/// emission variable (different in every sample).
#[test]
fn a_fitted_fold_from_shared_conditions_predicts_as_its_own_database() {
    let hidden = with_hidden_temperature_change(&foreign_campaign(), 0.15);
    for list in ["seed,fit:temperature", "seed,fit:tilt-fore-aft"] {
        let fit = EffectList::parse(list).unwrap();
        let run = |core: &dyn hemiprint::validation::FlyoverPredictor| {
            hemiprint::validation::run_loo(
                &hidden,
                &fit,
                core,
                &hemiprint::validation::LooOptions::default(),
            )
            .unwrap()
        };
        let (shared, own) = (
            run(&hemiprint::validation::FootprintCore),
            run(&AssembledEachFold),
        );
        assert_eq!(shared.table.samples.len(), own.table.samples.len());
        assert!(shared.table.samples.len() > 1000, "{list}");
        for (a, b) in shared.table.samples.iter().zip(&own.table.samples) {
            assert_eq!(a.predicted_db.to_bits(), b.predicted_db.to_bits(), "{list}");
            assert_eq!(a.measured_db.to_bits(), b.measured_db.to_bits(), "{list}");
        }
    }
}

// ---------------------------------------------------------------------------- sideslip

/// With `sideslip` the hemispheres are stored in the frame of the air-relative velocity:
/// turning the noses of alternate flyovers by +12° and −12° (the heading column) while the
/// flight paths and levels stay is a sideslip of ±12° that the effect undoes (to the small
/// roll and pitch, about which a heading turn and a turn about H3 differ), while the seed's
/// helicopter-frame database blends patterns turned by 24° against each other.
#[test]
fn the_sideslip_frame_undoes_a_turn_of_the_nose() {
    use hemiprint::validation::Grain;
    let campaign = foreign_campaign();
    let mut turned = campaign.clone();
    for (i, f) in turned.flights.iter_mut().enumerate() {
        let turn = if i % 2 == 0 { 12.0 } else { -12.0 };
        f.track.iter_mut().for_each(|s| s.heading_deg += turn);
    }
    let all = |_: &str| true;
    let with = EffectList::parse("seed,sideslip").unwrap();
    let (a, b) = (loo(&campaign, &with), loo(&turned, &with));
    let (s, t) = (
        loo(&campaign, &EffectList::seed()),
        loo(&turned, &EffectList::seed()),
    );
    let change = |x: &hemiprint::validation::LooResult, y: &hemiprint::validation::LooResult| {
        let e = |r: &hemiprint::validation::LooResult| -> Vec<f64> {
            r.table.grain(Grain::La).map(|s| s.error_db()).collect()
        };
        let (p, q) = (e(x), e(y));
        assert_eq!(p.len(), q.len());
        (p.iter().zip(&q).map(|(u, v)| (u - v).powi(2)).sum::<f64>() / p.len() as f64).sqrt()
    };
    let (with_sideslip, seed) = (change(&a, &b), change(&s, &t));
    eprintln!(
        "LA(t) error change with the noses turned +-12 deg: seed {seed:.3} dB rms, with sideslip {with_sideslip:.3} dB rms; SEL rms {:.3} / {:.3}",
        a.rms_db(Grain::Sel, &all),
        b.rms_db(Grain::Sel, &all)
    );
    assert!(with_sideslip < 0.25 * seed, "{with_sideslip} vs {seed}");
}
