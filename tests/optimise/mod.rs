//! The procedure optimiser: the search finds known optima, never returns an unflyable
//! procedure, repeats itself at any thread count, and the job writes a procedure file that
//! `fly` and `footprint` accept and that reproduces the reported footprint.

use crate::util;
use hemiprint::database::read_database;
use hemiprint::flight::Procedure;
use hemiprint::footprint::Predictor;
use hemiprint::optimise::{OptimiseSpec, Problem, Resolution, optimise};
use std::path::{Path, PathBuf};
use std::sync::OnceLock;

/// The shipped database's predictor, built once for the tests of this module.
fn predictor() -> &'static Predictor {
    static P: OnceLock<Predictor> = OnceLock::new();
    P.get_or_init(|| {
        let db = read_database(&util::root().join("database/default.hemi")).expect("database");
        Predictor::new(&db).expect("predictor")
    })
}

fn helicopter() -> String {
    util::root()
        .join("examples/ec135.toml")
        .display()
        .to_string()
}

/// A level flight east at 300 m through `points` (x, y), speeds `v`, with `table` as its
/// `[optimise]` table, written into `dir`.
fn procedure_file(dir: &Path, points: &[(f64, f64, f64)], table: &str) -> PathBuf {
    let mut text = format!(
        "name = \"test\"\nhelicopter = \"{}\"\nmass_kg = 2500.0\n\n",
        helicopter()
    );
    for (x, y, v) in points {
        text.push_str(&format!(
            "[[control_points]]\nx_m = {x:?}\ny_m = {y:?}\nz_m = 300.0\nv_m_s = {v:?}\n\n"
        ));
    }
    text.push_str(
        "[carpet]\nkind = \"grid\"\nx_min_m = -3000.0\nx_max_m = 3000.0\nnx = 13\ny_min_m = -1500.0\ny_max_m = 1500.0\nny = 7\nheight_m = 1.2\n\n",
    );
    text.push_str(table);
    let file = dir.join("procedure.toml");
    std::fs::write(&file, text).unwrap();
    file
}

fn read(file: &Path) -> (Procedure, OptimiseSpec) {
    let text = std::fs::read_to_string(file).unwrap();
    let p = Procedure::from_toml_str(&text, file).unwrap();
    let s = OptimiseSpec::from_toml_str(&text, file, &p).unwrap();
    (p, s)
}

const STRAIGHT: [(f64, f64, f64); 5] = [
    (-3000.0, 0.0, 35.0),
    (-1500.0, 0.0, 35.0),
    (0.0, 0.0, 35.0),
    (1500.0, 0.0, 35.0),
    (3000.0, 0.0, 35.0),
];

/// Minimising the flight time of a straight level flight over the speeds of its three inner
/// control points: the optimum is every speed at its upper bound (the time falls with
/// each), and the search finds it.
#[test]
fn the_search_finds_the_known_fastest_flight() {
    let tmp = tempfile::tempdir().unwrap();
    let table = "[optimise]\nbudget = 240\nseed = 4\n\n\
        [[optimise.free]]\npoint = 1\nv_m_s = [25.0, 50.0]\n\n\
        [[optimise.free]]\npoint = 2\nv_m_s = [25.0, 50.0]\n\n\
        [[optimise.free]]\npoint = 3\nv_m_s = [25.0, 50.0]\n\n\
        [optimise.objective]\nquantity = \"flight-time\"\n";
    let (p, spec) = read(&procedure_file(tmp.path(), &STRAIGHT, table));
    let problem = Problem::new(p, spec, predictor());
    let run = optimise(&problem, 240, 4, &|_, _, _| {}).unwrap();
    for v in &run.best_final.x {
        assert!((v - 50.0).abs() < 0.05, "speeds {:?}", run.best_final.x);
    }
    // The known optimum's own time, and the start's.
    let best = problem
        .evaluate(&[50.0, 50.0, 50.0], Resolution::Final)
        .unwrap();
    assert!(
        (run.best_final.objectives[0] - best.objectives[0]).abs() < 0.05,
        "{} s against {} s",
        run.best_final.objectives[0],
        best.objectives[0]
    );
    assert!(best.objectives[0] < run.start_final.objectives[0] - 20.0);
}

/// A 90 deg turn: the fastest speeds through it would pull more than the 1.3 g comfort limit
/// (the test checks that they do); the optimum returned is as fast as the limit allows and
/// flyable.
#[test]
fn an_unflyable_optimum_is_never_returned() {
    let tmp = tempfile::tempdir().unwrap();
    let turn = [
        (-3000.0, 0.0, 35.0),
        (-1500.0, 0.0, 35.0),
        (-300.0, 0.0, 35.0),
        (0.0, 300.0, 35.0),
        (0.0, 1500.0, 35.0),
        (0.0, 3000.0, 35.0),
    ];
    let table = "[optimise]\nbudget = 240\nseed = 2\n\n\
        [[optimise.free]]\npoint = 2\nv_m_s = [20.0, 75.0]\n\n\
        [[optimise.free]]\npoint = 3\nv_m_s = [20.0, 75.0]\n\n\
        [optimise.objective]\nquantity = \"flight-time\"\n";
    let (p, spec) = read(&procedure_file(tmp.path(), &turn, table));
    let problem = Problem::new(p, spec, predictor());
    let fastest = problem.candidate(&[75.0, 75.0]);
    let report = fastest.flyability(&fastest.trajectory().unwrap());
    assert!(
        !report.is_flyable(),
        "the unconstrained optimum must be unflyable for this test to mean anything"
    );
    let run = optimise(&problem, 240, 2, &|_, _, _| {}).unwrap();
    let best = problem.candidate(&run.best_final.x);
    let report = best.flyability(&best.trajectory().unwrap());
    assert!(report.is_flyable(), "{:?}", report.violations.first());
    assert!(run.best_final.feasible());
    assert!(
        run.best_final.objectives[0] < run.start_final.objectives[0],
        "faster than the start"
    );
    assert!(
        run.best_final.x.iter().any(|v| *v < 74.0),
        "{:?}",
        run.best_final.x
    );
}

/// The same seed gives the same search, candidate for candidate, on one thread and on two
/// (an area objective, so that the footprint kernel is in the loop).
#[test]
fn a_seed_gives_the_same_optimum_at_any_thread_count() {
    let tmp = tempfile::tempdir().unwrap();
    let table = "[optimise]\nsearch_grid = { nx = 7, ny = 5 }\n\n\
        [[optimise.free]]\npoint = 2\ny_m = [-800.0, 800.0]\nz_m = [150.0, 450.0]\n\n\
        [optimise.objective]\nquantity = \"area\"\nthreshold_db = 80.0\n";
    let file = procedure_file(tmp.path(), &STRAIGHT, table);
    let runs: Vec<_> = [1, 2]
        .iter()
        .map(|&threads| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| {
                let (p, spec) = read(&file);
                let problem = Problem::new(p, spec, predictor());
                optimise(&problem, 24, 7, &|_, _, _| {}).unwrap()
            })
        })
        .collect();
    assert_eq!(runs[0], runs[1]);
    assert!(runs[0].best_final.objectives[0].is_finite());
}

fn run_example(dir: &Path, budget: &str) -> std::process::Output {
    let example = util::root().join("examples/village_approach.toml");
    util::hemiprint(
        dir,
        &[
            "optimise",
            example.to_str().unwrap(),
            "--out",
            dir.join("out").to_str().unwrap(),
            "--budget",
            budget,
            "--quiet",
        ],
    )
}

fn grid_values(file: &Path) -> Vec<f64> {
    std::fs::read_to_string(file)
        .unwrap()
        .lines()
        .skip(6)
        .flat_map(|l| {
            l.split_whitespace()
                .map(|v| v.parse::<f64>().unwrap())
                .collect::<Vec<_>>()
        })
        .collect()
}

/// The example with a small budget: every output, an optimised.toml that `fly` and
/// `footprint` accept as it is and whose footprint is the map reported, the same start and
/// end states, and the extrapolation shares below the stated limit.
#[test]
fn the_example_writes_a_procedure_that_fly_and_footprint_accept() {
    let tmp = tempfile::tempdir().unwrap();
    let run = run_example(tmp.path(), "24");
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let out = tmp.path().join("out");
    for name in [
        "optimised.toml",
        "sel_before.png",
        "sel_after.png",
        "sel_difference.png",
        "sel_before.asc",
        "sel_after.asc",
        "sel_difference.asc",
        "procedure.png",
        "emission_parameters.png",
        "convergence.png",
        "summary.json",
    ] {
        assert!(out.join(name).is_file(), "{name} missing");
    }
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    let o = &summary["objectives"][0];
    let limit = summary["max_extrapolation_share"].as_f64().unwrap();
    // The example as given leans on directions outside coverage beyond the limit: the
    // optimum is the best candidate that does not, better or not.
    let before = &summary["margins_before"];
    assert_eq!(summary["feasible_before"].as_bool(), Some(false));
    assert!(before["direction_extrapolation_share"].as_f64().unwrap() > limit);
    assert!(o["after"].as_f64().unwrap().is_finite());
    let m = &summary["margins_after"];
    assert!(m["key_extrapolation_share"].as_f64().unwrap() <= limit);
    assert!(m["direction_extrapolation_share"].as_f64().unwrap() <= limit);
    assert_eq!(m["flyability_violations"].as_u64(), Some(0));
    let states = &summary["end_states"];
    for which in ["start", "end"] {
        let (a, b) = (&states[which][0], &states[which][1]);
        for k in 0..5 {
            let (a, b) = (a[k].as_f64().unwrap(), b[k].as_f64().unwrap());
            assert!((a - b).abs() < 1e-6, "{which} state {k}: {a} vs {b}");
        }
    }
    // The file is an ordinary procedure whose control points are the reported optimum.
    let optimised = Procedure::from_file(&out.join("optimised.toml")).unwrap();
    for f in summary["free"].as_array().unwrap() {
        let cp = optimised.control_points[f["point"].as_u64().unwrap() as usize];
        let value = match f["coordinate"].as_str().unwrap() {
            "x_m" => cp.x_m,
            "y_m" => cp.y_m,
            "z_m" => cp.z_m,
            _ => cp.v_m_s,
        };
        assert_eq!(value, f["after"].as_f64().unwrap());
    }
    let fp = util::hemiprint(
        tmp.path(),
        &[
            "footprint",
            out.join("optimised.toml").to_str().unwrap(),
            "--out",
            tmp.path().join("fp").to_str().unwrap(),
            "--quiet",
        ],
    );
    assert!(
        fp.status.success(),
        "{}",
        String::from_utf8_lossy(&fp.stderr)
    );
    assert_eq!(
        grid_values(&out.join("sel_after.asc")),
        grid_values(&tmp.path().join("fp/sel_db.asc")),
        "the optimised file's footprint is the map reported"
    );
    let fly = util::hemiprint(
        tmp.path(),
        &[
            "fly",
            out.join("optimised.toml").to_str().unwrap(),
            "--out",
            tmp.path().join("fly").to_str().unwrap(),
        ],
    );
    assert!(
        fly.status.success(),
        "{}",
        String::from_utf8_lossy(&fly.stderr)
    );
}

/// Two objectives give a front of non-dominated candidates, each with its procedure file.
#[test]
fn two_objectives_give_a_pareto_front() {
    let tmp = tempfile::tempdir().unwrap();
    let table = "[optimise]\nbudget = 40\n\n\
        [[optimise.free]]\npoint = 2\ny_m = [-800.0, 800.0]\nv_m_s = [25.0, 50.0]\n\n\
        [optimise.objective]\nquantity = \"points\"\npoints = [{ name = \"school\", x_m = 0.0, y_m = 300.0 }]\n\n\
        [optimise.second_objective]\nquantity = \"flight-time\"\n";
    let file = procedure_file(tmp.path(), &STRAIGHT, table);
    let out = tmp.path().join("out");
    let run = util::hemiprint(
        tmp.path(),
        &[
            "optimise",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
        ],
    );
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    assert!(out.join("pareto.png").is_file());
    let csv = std::fs::read_to_string(out.join("pareto.csv")).unwrap();
    let front: Vec<(f64, f64)> = csv
        .lines()
        .skip(1)
        .map(|l| {
            let f: Vec<&str> = l.split(',').collect();
            assert!(out.join(f[3]).is_file(), "{}", f[3]);
            (f[1].parse().unwrap(), f[2].parse().unwrap())
        })
        .collect();
    assert!(!front.is_empty());
    for w in front.windows(2) {
        assert!(w[0].0 <= w[1].0 && w[0].1 > w[1].1, "dominated: {front:?}");
    }
}

/// The error of reading `table` as the optimise table of the straight test flight.
fn spec_error(dir: &Path, table: &str) -> (PathBuf, String) {
    let file = procedure_file(dir, &STRAIGHT, table);
    let text = std::fs::read_to_string(&file).unwrap();
    let p = Procedure::from_toml_str(&text, &file).unwrap();
    let e = OptimiseSpec::from_toml_str(&text, &file, &p)
        .unwrap_err()
        .to_string();
    (file, e)
}

/// A wrong `[optimise]` table is refused with its line and key, and nothing is written.
#[test]
fn bad_tables_name_the_line_and_key_and_write_nothing() {
    let tmp = tempfile::tempdir().unwrap();
    let good = "[optimise]\n\n[[optimise.free]]\npoint = 2\nz_m = [150.0, 450.0]\n\n[optimise.objective]\nquantity = \"flight-time\"\n";
    let cases = [
        (
            good.replace("point = 2", "point = 0"),
            "optimise.free[0].point",
            "fixes the start position and speed",
        ),
        (
            good.replace("point = 2", "point = 4"),
            "optimise.free[0].point",
            "fixes the end position and speed",
        ),
        (
            good.replace("point = 2\n", "point = 1\n")
                .replace("z_m = [150.0, 450.0]", "y_m = [-10.0, 10.0]"),
            "optimise.free[0].y_m",
            "fixes the start heading",
        ),
        (
            good.replace("[150.0, 450.0]", "[350.0, 450.0]"),
            "optimise.free[0].z_m",
            "the procedure's value 300 lies outside [350, 450]",
        ),
        (
            good.replace("[150.0, 450.0]", "[450.0, 150.0]"),
            "optimise.free[0].z_m",
            "is not a range lo < hi",
        ),
        (
            good.replace("flight-time", "loudness"),
            "optimise.objective.quantity",
            "`loudness` is not",
        ),
        (
            good.replace("flight-time", "population"),
            "optimise.objective.raster",
            "missing",
        ),
        (
            good.replace("flight-time\"", "area\"\nthreshold_db = 300.0"),
            "optimise.objective.threshold_db",
            "not a level",
        ),
    ];
    for (table, key, message) in cases {
        let (file, e) = spec_error(tmp.path(), &table);
        assert!(e.contains(key) && e.contains(message), "{e}");
        assert!(e.contains("procedure.toml:"), "{e}");
        let out = tmp.path().join("out");
        let run = util::hemiprint(
            tmp.path(),
            &[
                "optimise",
                file.to_str().unwrap(),
                "--out",
                out.to_str().unwrap(),
                "--quiet",
            ],
        );
        assert_eq!(run.status.code(), Some(1));
        assert!(!out.exists(), "nothing written for {key}");
    }
    // Unknown keys are refused too, and a procedure without a table says what to add.
    let (_, e) = spec_error(
        tmp.path(),
        &good.replace("[optimise]\n", "[optimise]\nbudjet = 3\n"),
    );
    assert!(e.contains("budjet"), "{e}");
    let (_, e) = spec_error(tmp.path(), "");
    assert!(e.contains("no [optimise] table"), "{e}");
    // A raster that cannot be read is named where the procedure names it.
    let (_, e) = spec_error(
        tmp.path(),
        &good.replace("flight-time\"", "population\"\nraster = \"nope.asc\""),
    );
    assert!(
        e.contains("procedure.toml:")
            && e.contains("optimise.objective.raster")
            && e.contains("cannot read `nope.asc`"),
        "{e}"
    );
    // An unusable --out is refused before the search (one of 100 000 evaluations would keep
    // this test running for hours).
    let file = procedure_file(tmp.path(), &STRAIGHT, good);
    std::fs::write(tmp.path().join("a-file"), "").unwrap();
    let out = tmp.path().join("a-file").join("out");
    let run = util::hemiprint(
        tmp.path(),
        &[
            "optimise",
            file.to_str().unwrap(),
            "--out",
            out.to_str().unwrap(),
            "--quiet",
            "--budget",
            "100000",
        ],
    );
    assert_eq!(run.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&run.stderr).contains("a-file"));
}
