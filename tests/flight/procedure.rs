//! The procedure file and its errors.

use hemiprint::domain::Ground;
use hemiprint::flight::{Carpet, Procedure, ProcedureError};
use std::path::PathBuf;

fn examples() -> PathBuf {
    crate::util::root().join("examples")
}

const BASE: &str = r#"name = "test"
helicopter = "ec135.toml"
mass_kg = 2550.0

[[control_points]]
x_m = 0.0
y_m = 0.0
z_m = 100.0
v_m_s = 40.0

[[control_points]]
x_m = 1000.0
y_m = 0.0
z_m = 100.0
v_m_s = 40.0

[carpet]
kind = "grid"
x_min_m = -100.0
x_max_m = 100.0
nx = 3
y_min_m = 0.0
y_max_m = 10.0
ny = 2
height_m = 1.2
ground = "concrete"
"#;

fn parse(text: &str) -> Result<Procedure, ProcedureError> {
    Procedure::from_toml_str(text, &examples().join("test.toml"))
}

#[test]
fn a_minimal_procedure_with_defaults() {
    let p = parse(BASE).unwrap();
    assert_eq!(p.helicopter.name, "EC135-like");
    assert_eq!(p.emission_step_s, 0.5);
    assert_eq!(p.wind.speed_m_s, 0.0);
    assert_eq!(p.atmosphere.temperature_c, 15.0);
    assert_eq!(p.control_points.len(), 2);
    assert!(p.outputs.footprint_csv && !p.outputs.spectra);
    match &p.carpet {
        Carpet::Grid(g) => {
            assert_eq!(g.ground, Ground::Concrete);
            let r = g.receivers();
            assert_eq!(r.len(), 6);
            assert_eq!((r[1].x_m, r[1].y_m), (0.0, 0.0));
            assert_eq!((r[5].x_m, r[5].y_m, r[5].height_m), (100.0, 10.0, 1.2));
        }
        other => panic!("{other:?}"),
    }
    assert!((p.trajectory().unwrap().duration_s() - 25.0).abs() < 1e-9);
}

fn value_error(text: &str) -> (usize, String) {
    match parse(text).unwrap_err() {
        ProcedureError::Value {
            line, key, file, ..
        } => {
            assert!(file.ends_with("test.toml"));
            (line, key)
        }
        other => panic!("expected a value error, got: {other}"),
    }
}

#[test]
fn impossible_values_name_file_line_and_key() {
    assert_eq!(
        value_error(&BASE.replace("mass_kg = 2550.0", "mass_kg = -5.0")),
        (3, "mass_kg".into())
    );
    let text =
        BASE.replacen("v_m_s = 40.0", "v_m_s = 0.0", 2)
            .replacen("v_m_s = 0.0", "v_m_s = 40.0", 1);
    assert_eq!(value_error(&text), (15, "control_points[1].v_m_s".into()));
    assert_eq!(
        value_error(&BASE.replace("nx = 3", "nx = 0")),
        (21, "carpet.nx".into())
    );
    assert_eq!(
        value_error(&BASE.replace("ground = \"concrete\"", "ground = \"lava\"")),
        (26, "carpet.ground".into())
    );
    assert_eq!(
        value_error(&BASE.replace("x_max_m = 100.0", "x_max_m = -200.0")),
        (20, "carpet.x_max_m".into())
    );
    let text = format!("{BASE}\n[wind]\nspeed_m_s = -3.0\nfrom_deg = 0.0\n");
    assert_eq!(value_error(&text), (29, "wind.speed_m_s".into()));
    let text = BASE.replace("x_m = 1000.0", "x_m = 0.0");
    assert_eq!(value_error(&text).1, "control_points[1]");
    let text = BASE.replace("kind = \"grid\"", "kind = \"hexagons\"");
    assert_eq!(value_error(&text), (18, "carpet.kind".into()));
}

#[test]
fn syntax_errors_unknown_keys_and_wrong_types_carry_a_line() {
    let err =
        parse(&BASE.replace("mass_kg = 2550.0", "mass_kg = 2550.0\nmas_kg = 1.0")).unwrap_err();
    let msg = err.to_string();
    assert!(
        matches!(err, ProcedureError::Syntax { line: 4, .. }),
        "{msg}"
    );
    assert!(msg.contains("mas_kg"), "{msg}");
    let err = parse(&BASE.replace("z_m = 100.0", "z_m = \"high\"")).unwrap_err();
    assert!(
        matches!(err, ProcedureError::Syntax { line: 8, .. }),
        "{err}"
    );
    let err = parse(&BASE.replace("mass_kg = 2550.0\n", "")).unwrap_err();
    assert!(err.to_string().contains("mass_kg"), "{err}");
}

#[test]
fn helicopter_by_path_or_inline_and_its_errors() {
    let missing = parse(&BASE.replace("ec135.toml", "nope.toml")).unwrap_err();
    // The procedure file and the line of its `helicopter` key are named first.
    assert!(
        matches!(missing, ProcedureError::Helicopter { line: 2, .. }),
        "{missing}"
    );
    assert!(
        missing
            .to_string()
            .contains(":2: helicopter = \"nope.toml\": "),
        "{missing}"
    );
    assert!(missing.to_string().contains("nope.toml"));
    let inline = BASE.replace("helicopter = \"ec135.toml\"\n", "")
        + "\n[helicopter]\nname = \"inline\"\nrotor_radius_m = 5.1\nrotor_speed_rad_s = 41.36\nblades = 4\nblade_chord_m = 0.288\nfuselage_drag_area_m2 = 1.1\nprofile_drag_coefficient = 0.008\ninduced_power_factor = 1.15\n";
    assert_eq!(parse(&inline).unwrap().helicopter.name, "inline");
    let bad = inline.replace("blades = 4", "blades = 0");
    let e = parse(&bad).unwrap_err();
    assert!(
        matches!(e, ProcedureError::InlineHelicopter { line: 27, .. }),
        "{e}"
    );
    assert!(e.to_string().contains("blades"));
}

#[test]
fn microphone_carpet_reads_microphones_csv() {
    let p = Procedure::from_file(&examples().join("level_flyover.toml")).unwrap();
    match &p.carpet {
        Carpet::Microphones { microphones, .. } => {
            assert_eq!(microphones.len(), 6);
            assert_eq!(microphones[1].ground, Ground::Concrete);
            assert_eq!(microphones[3].ground, Ground::FlowResistivity(200.0));
        }
        other => panic!("{other:?}"),
    }
    let dir = tempfile::tempdir().unwrap();
    std::fs::write(
        dir.path().join("m.csv"),
        "id,x_m,y_m,ground_z_m,height_m,ground\nA,0,0,0,1.2,grass\nA,1,0,0,1.2,grass\n",
    )
    .unwrap();
    let text = BASE.replace(
        "kind = \"grid\"",
        &format!(
            "kind = \"microphones\"\npath = \"{}\"",
            dir.path().join("m.csv").display()
        ),
    );
    // Grid keys with kind = microphones are ignored; the duplicate id is reported with its line.
    match Procedure::from_toml_str(&text, &examples().join("p.toml")).unwrap_err() {
        ProcedureError::Microphones { line, message, .. } => {
            assert_eq!(line, 3);
            assert!(message.contains("duplicate"));
        }
        other => panic!("{other}"),
    }
}
