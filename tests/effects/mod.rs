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
/// effect lowers the leave-one-out error of the foreign campaign to the built-in spreading's,
/// and the database it writes is refused without the effect.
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
    assert!(out.contains("read with the registry: ok"), "{out}");
    assert!(out.contains("read without it: refused"), "{out}");
}
