//! A carpet's ground map: each point takes the ground of its cell, so a carpet half over
//! concrete predicts, point for point, what an all-concrete carpet predicts there, and the
//! other half what an all-grass one does.

use crate::util;
use hemiprint::domain::Ground;
use hemiprint::flight::{Carpet, Procedure};
use std::path::Path;

fn procedure(dir: &Path, carpet_extra: &str) -> Procedure {
    Procedure::from_file(&procedure_file(dir, carpet_extra)).unwrap()
}

fn procedure_file(dir: &Path, carpet_extra: &str) -> std::path::PathBuf {
    let text = format!(
        "helicopter = \"{}\"\nmass_kg = 2500.0\n\n\
         [[control_points]]\nx_m = -1500.0\ny_m = 0.0\nz_m = 150.0\nv_m_s = 40.0\n\n\
         [[control_points]]\nx_m = 1500.0\ny_m = 0.0\nz_m = 150.0\nv_m_s = 40.0\n\n\
         [carpet]\nkind = \"grid\"\nx_min_m = -600.0\nx_max_m = 600.0\nnx = 5\n\
         y_min_m = -600.0\ny_max_m = 600.0\nny = 5\nheight_m = 1.2\n{carpet_extra}",
        util::root().join("examples/ec135.toml").display()
    );
    let file = dir.join("p.toml");
    std::fs::write(&file, text).unwrap();
    file
}

#[test]
fn each_point_takes_its_cells_ground() {
    let tmp = tempfile::tempdir().unwrap();
    // North half (y > 0) concrete-like (CNOSSOS G, 20 000), south half NODATA (grass).
    std::fs::write(
        tmp.path().join("ground.asc"),
        "ncols 2\nnrows 2\nxllcorner -1000\nyllcorner -1000\ncellsize 1000\nNODATA_value -1\n20000 20000\n-1 -1\n",
    )
    .unwrap();
    let mapped = procedure(
        tmp.path(),
        "ground = \"grass\"\nground_map = \"ground.asc\"\n",
    );
    let Carpet::Grid(g) = &mapped.carpet else {
        panic!("a grid")
    };
    assert_eq!(g.ground_at(0.0, 300.0), Ground::FlowResistivity(20000.0));
    assert_eq!(g.ground_at(0.0, -300.0), Ground::Grass);
    assert_eq!(g.ground_at(0.0, 5000.0), Ground::Grass, "outside the map");

    let db = util::foreign_database(false);
    let predictor = hemiprint::footprint::Predictor::new(&db).unwrap();
    let metrics = |p: &Procedure| -> Vec<f64> {
        let trajectory = p.trajectory().unwrap();
        let receivers: Vec<_> = p
            .carpet
            .receivers()
            .iter()
            .map(hemiprint::footprint::Receiver::from_microphone)
            .collect();
        hemiprint::footprint::predict_procedure(
            &predictor,
            p,
            &trajectory,
            &receivers,
            &hemiprint::footprint::CarpetOptions::default(),
            &|_| {},
        )
        .unwrap()
        .carpet
        .points
        .iter()
        .map(|q| q.metrics.sel_db)
        .collect()
    };
    let m = metrics(&mapped);
    let hard = metrics(&procedure(tmp.path(), "ground = 20000.0\n"));
    let grass = metrics(&procedure(tmp.path(), "ground = \"grass\"\n"));
    let receivers = mapped.carpet.receivers();
    let mut differs = false;
    for (k, r) in receivers.iter().enumerate() {
        let expected = if r.y_m >= 0.0 { hard[k] } else { grass[k] };
        assert!(
            (m[k] - expected).abs() < 1e-9,
            "point ({}, {}): {} against {}",
            r.x_m,
            r.y_m,
            m[k],
            expected
        );
        differs |= (hard[k] - grass[k]).abs() > 0.1;
    }
    assert!(
        differs,
        "the two grounds must differ for the test to mean anything"
    );
}

#[test]
fn a_bad_ground_map_is_named_by_line_and_column() {
    let tmp = tempfile::tempdir().unwrap();
    std::fs::write(
        tmp.path().join("ground.asc"),
        "ncols 2\nnrows 1\nxllcorner 0\nyllcorner 0\ncellsize 10\n200 -5\n",
    )
    .unwrap();
    let file = procedure_file(tmp.path(), "ground_map = \"ground.asc\"\n");
    let e = Procedure::from_file(&file).unwrap_err().to_string();
    assert!(
        e.contains("ground.asc:6:2: -5 is not a flow resistivity"),
        "{e}"
    );
    // A microphone carpet states each microphone's ground itself.
    let text = std::fs::read_to_string(util::root().join("examples/level_flyover.toml"))
        .unwrap()
        .replace("[carpet]\n", "[carpet]\nground_map = \"ground.asc\"\n");
    let e = Procedure::from_toml_str(&text, &util::root().join("examples/x.toml"))
        .unwrap_err()
        .to_string();
    assert!(e.contains("a ground map is for grid carpets"), "{e}");
}
