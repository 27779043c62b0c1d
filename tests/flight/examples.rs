//! `hemiprint fly` on every example procedure, asserting its result.

use crate::util::{hemiprint, root};
use std::collections::HashMap;
use std::path::Path;

/// Reads emission.csv into columns.
fn columns(file: &Path) -> HashMap<String, Vec<f64>> {
    let text = std::fs::read_to_string(file).unwrap();
    let mut lines = text.lines();
    let header: Vec<&str> = lines.next().unwrap().split(',').collect();
    let mut out: HashMap<String, Vec<f64>> =
        header.iter().map(|h| (h.to_string(), Vec::new())).collect();
    for line in lines {
        for (h, v) in header.iter().zip(line.split(',')) {
            if let Ok(x) = v.parse::<f64>() {
                out.get_mut(*h).unwrap().push(x);
            }
        }
    }
    out
}

fn run(example: &str, extra: &[&str]) -> (std::process::Output, tempfile::TempDir) {
    let dir = tempfile::tempdir().unwrap();
    (run_in(dir.path(), example, extra), dir)
}

/// `hemiprint fly examples/<example> --out <dir>/out` with `extra` arguments.
fn run_in(dir: &Path, example: &str, extra: &[&str]) -> std::process::Output {
    let procedure = root().join("examples").join(example);
    let out = dir.join("out");
    let mut args = vec![
        "fly",
        procedure.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ];
    args.extend_from_slice(extra);
    hemiprint(dir, &args)
}

fn is_png(file: &Path) -> bool {
    std::fs::read(file).is_ok_and(|b| b.len() > 10_000 && b.starts_with(b"\x89PNG"))
}

#[test]
fn six_degree_decelerating_approach_flies_and_writes_everything() {
    let (out, dir) = run("approach_6deg_decel.toml", &["--json"]);
    let stdout = String::from_utf8_lossy(&out.stdout);
    assert!(
        out.status.success(),
        "{stdout}\n{}",
        String::from_utf8_lossy(&out.stderr)
    );
    assert!(stdout.contains("flyability and comfort: OK"), "{stdout}");
    let o = dir.path().join("out");
    for f in ["trajectory.png", "emission_parameters.png", "vrs.png"] {
        assert!(is_png(&o.join(f)), "{f}");
    }
    let json: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(o.join("emission.json")).unwrap()).unwrap();
    assert_eq!(json["flyable"], serde_json::Value::Bool(true));
    let c = columns(&o.join("emission.csv"));
    let alpha = &c["alpha_tpp_deg"];
    let n = alpha.len();
    // 0.5 s steps over the whole approach.
    assert_eq!(n, c["t_s"].len());
    assert!((c["t_s"][1] - c["t_s"][0] - 0.5).abs() < 1e-12);
    // Level start at 41 m/s into a 3 m/s headwind: α ≈ -atan(D/W) at 44 m/s ≈ -3°.
    assert!(alpha[0] < -2.0 && alpha[0] > -3.5, "{}", alpha[0]);
    // Descending and decelerating: α turns positive (seed Fig. 10), within the seed's ranges.
    let max_alpha = alpha.iter().cloned().fold(f64::MIN, f64::max);
    assert!(max_alpha > 3.0 && max_alpha < 36.0, "{max_alpha}");
    for (k, (lo, hi)) in [
        ("advance_ratio", (0.07, 0.31)),
        ("thrust_coefficient", (0.0033, 0.008)),
    ] {
        assert!(c[k].iter().all(|v| (lo..=hi).contains(v)), "{k}");
    }
    // μ falls with the deceleration from ≈ 44/210.9 = 0.208 to ≈ 24/210.9 = 0.114.
    assert!((c["advance_ratio"][0] - 0.208).abs() < 0.005);
    assert!(
        (c["advance_ratio"][n - 1] - 0.114).abs() < 0.01,
        "{}",
        c["advance_ratio"][n - 1]
    );
    // Temporary files are gone.
    let leftovers: Vec<_> = std::fs::read_dir(&o)
        .unwrap()
        .filter_map(|e| e.ok())
        .filter(|e| e.file_name().to_string_lossy().starts_with('.'))
        .collect();
    assert!(leftovers.is_empty());
}

#[test]
fn level_flyover_has_the_hand_derived_keys() {
    // 60 m/s at 120 m, 2600 kg, 20 °C, 101.0 kPa: ρ(120 m) = 1.18358 kg/m³, D = ½ ρ f V²,
    // α = -atan(D/W) = -5.2514°, C_T = 0.0059502, μ = 0.28325 (hand-derived).
    let (out, dir) = run("level_flyover.toml", &[]);
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let c = columns(&dir.path().join("out").join("emission.csv"));
    for i in [0, c["t_s"].len() / 2, c["t_s"].len() - 1] {
        assert!((c["alpha_tpp_deg"][i] + 5.251_35).abs() < 1e-4);
        assert!((c["thrust_coefficient"][i] - 0.005_950_22).abs() < 1e-8);
        assert!((c["advance_ratio"][i] - 0.283_253).abs() < 1e-5);
        assert!((c["density_kg_m3"][i] - 1.183_575).abs() < 1e-5);
        assert!((c["load_factor"][i] - 1.0).abs() < 1e-9);
    }
    assert!(!dir.path().join("out").join("emission.json").exists());
}

#[test]
fn steep_approach_fails_the_vrs_check_and_writes_nothing() {
    let (out, dir) = run("steep_approach_vrs.toml", &[]);
    assert_eq!(out.status.code(), Some(3));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("vortex-ring state from t ="), "{stderr}");
    assert!(stderr.contains("climb angle"), "{stderr}");
    assert!(!dir.path().join("out").join("emission.csv").exists());
    // --allow-unflyable computes anyway and says so.
    let (out, dir) = run("steep_approach_vrs.toml", &["--allow-unflyable"]);
    assert!(out.status.success());
    assert!(String::from_utf8_lossy(&out.stdout).contains("NOT FLYABLE"));
    assert!(is_png(&dir.path().join("out").join("vrs.png")));
    let c = columns(&dir.path().join("out").join("emission.csv"));
    let n = c["t_s"].len();
    assert!(c["vrs_horizontal_speed_m_s"][n - 1] < 9.5 && c["vrs_descent_speed_m_s"][n - 1] > 4.0);
}

#[test]
fn a_bad_procedure_reports_file_line_and_key() {
    let dir = tempfile::tempdir().unwrap();
    let text = std::fs::read_to_string(root().join("examples").join("level_flyover.toml"))
        .unwrap()
        .replace("mass_kg = 2600.0", "mass_kg = 0.0")
        .replace(
            "\"ec135.toml\"",
            &format!(
                "\"{}\"",
                root().join("examples").join("ec135.toml").display()
            ),
        )
        .replace(
            "\"microphones.csv\"",
            &format!(
                "\"{}\"",
                root().join("examples").join("microphones.csv").display()
            ),
        );
    let file = dir.path().join("bad.toml");
    std::fs::write(&file, text).unwrap();
    let out = hemiprint(dir.path(), &["fly", file.to_str().unwrap(), "--out", "o"]);
    assert_eq!(out.status.code(), Some(1));
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(stderr.contains("bad.toml:5: key `mass_kg`"), "{stderr}");
    assert!(!dir.path().join("o").exists());
}

/// `fly` on the level flyover example with its text edited by `edit` (the helicopter file
/// copied beside it and edited by `edit_helicopter`).
fn fly_edited(
    edit: impl Fn(String) -> String,
    edit_helicopter: impl Fn(String) -> String,
) -> std::process::Output {
    let dir = tempfile::tempdir().unwrap();
    let examples = root().join("examples");
    let procedure = edit(std::fs::read_to_string(examples.join("level_flyover.toml")).unwrap());
    let helicopter = edit_helicopter(std::fs::read_to_string(examples.join("ec135.toml")).unwrap());
    std::fs::write(dir.path().join("p.toml"), procedure).unwrap();
    std::fs::write(dir.path().join("ec135.toml"), helicopter).unwrap();
    std::fs::copy(
        examples.join("microphones.csv"),
        dir.path().join("microphones.csv"),
    )
    .unwrap();
    let out = dir.path().join("out");
    let run = hemiprint(
        dir.path(),
        &["fly", "p.toml", "--out", out.to_str().unwrap()],
    );
    assert!(!out.join("emission.csv").exists(), "nothing written");
    run
}

#[test]
fn a_mass_of_1e6_kg_is_not_flyable() {
    let run = fly_edited(|t| t.replace("mass_kg = 2600.0", "mass_kg = 1e6"), |h| h);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(3), "{stderr}");
    assert!(stderr.contains("blade loading (rotor stall)"), "{stderr}");
    assert!(stderr.contains("disk loading"), "{stderr}");
}

#[test]
fn a_billion_blades_is_refused_naming_the_key() {
    let run = fly_edited(|t| t, |h| h.replace("blades = 4", "blades = 1000000000"));
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("blades") && stderr.contains("1 to 12 blades"),
        "{stderr}"
    );
}

#[test]
fn a_solidity_beyond_0_3_is_refused() {
    let run = fly_edited(
        |t| t,
        |h| h.replace("blade_chord_m = 0.288", "blade_chord_m = 2.5"),
    );
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("solidity"), "{stderr}");
}

#[test]
fn a_missing_procedure_is_named_once_with_its_cause_once() {
    let dir = tempfile::tempdir().unwrap();
    let run = hemiprint(dir.path(), &["fly", "nope.toml", "--out", "o"]);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1));
    assert_eq!(stderr.matches("nope.toml").count(), 1, "{stderr}");
    assert_eq!(stderr.matches("No such file").count(), 1, "{stderr}");
}

#[test]
fn dev_zero_as_the_helicopter_file_is_refused_not_read_until_memory_runs_out() {
    let run = fly_edited(|t| t.replace("\"ec135.toml\"", "\"/dev/zero\""), |h| h);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("/dev/zero") && stderr.contains("larger than 64 MiB"),
        "{stderr}"
    );
}

#[test]
fn a_figure_that_cannot_be_written_leaves_no_emission_csv() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    // A folder where the first figure goes: its rename fails after emission.csv is written.
    std::fs::create_dir_all(out.join("trajectory.png").join("x")).unwrap();
    let procedure = root().join("examples").join("level_flyover.toml");
    let run = hemiprint(
        dir.path(),
        &[
            "fly",
            procedure.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
        ],
    );
    assert_eq!(run.status.code(), Some(1));
    assert!(
        !out.join("emission.csv").exists(),
        "emission.csv left behind"
    );
}

#[test]
fn a_speed_of_200_m_s_gets_a_hint_that_fits() {
    let run = fly_edited(|t| t.replacen("v_m_s = 60.0", "v_m_s = 200.0", 1), |h| h);
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert_eq!(run.status.code(), Some(1), "{stderr}");
    assert!(
        stderr.contains("faster than any helicopter flies"),
        "{stderr}"
    );
    assert!(!stderr.contains("hover"), "{stderr}");
}

/// A rerun without --json into the folder of a run with it removes the earlier emission.json,
/// which would be stale beside the new emission.csv.
#[test]
fn a_rerun_without_json_removes_the_stale_emission_json() {
    let dir = tempfile::tempdir().unwrap();
    let out = dir.path().join("out");
    let fly = |extra: &[&str]| {
        let run = run_in(dir.path(), "level_flyover.toml", extra);
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    };
    fly(&["--json"]);
    assert!(out.join("emission.json").exists());
    fly(&[]);
    assert!(!out.join("emission.json").exists());
    assert!(out.join("emission.csv").exists());
}
