//! The 3-D Delaunay tetrahedralization on random, grid, duplicate-laden and degenerate sets.

use hemiprint::interpolation::{Delaunay3Error, PointLocation, Tetrahedralization};
use proptest::prelude::*;

use super::checks::{
    brute_force_hull_volume, check_delaunay, check_structure, orient, total_volume,
};
use super::{Rng, grid, random_in_unit_cube};

#[test]
fn random_3400_in_cube_has_cube_volume_and_is_delaunay() {
    let pts = random_in_unit_cube(3392, 1);
    let t = Tetrahedralization::new(&pts).unwrap();
    check_structure(&pts, &t);
    check_delaunay(&t, false);
    assert!(
        (total_volume(&t) - 1.0).abs() < 1e-12,
        "{}",
        total_volume(&t)
    );
}

#[test]
fn grid_15_cubed_has_volume_14_cubed_and_is_delaunay() {
    let pts = grid(15);
    let t = Tetrahedralization::new(&pts).unwrap();
    check_structure(&pts, &t);
    check_delaunay(&t, false);
    assert_eq!(t.vertices().len(), 3375);
    assert!((total_volume(&t) - 2744.0).abs() < 1e-9);
    // Every tetrahedron of a cubic grid's Delaunay triangulation lies in one cell: its
    // circumradius is at most that of the cell (sqrt(3)/2).
    for tet in t.tetrahedra() {
        let v = tet.map(|i| t.vertices()[i]);
        for a in &v {
            for b in &v {
                assert!((0..3).all(|k| (a[k] - b[k]).abs() <= 1.0));
            }
        }
    }
}

#[test]
fn small_grid_is_checked_against_every_vertex() {
    let pts = grid(5);
    let t = Tetrahedralization::new(&pts).unwrap();
    check_structure(&pts, &t);
    check_delaunay(&t, true);
    assert!((total_volume(&t) - 64.0).abs() < 1e-12);
}

#[test]
fn duplicates_are_merged_and_mapped() {
    let base = random_in_unit_cube(400, 7);
    let mut pts = base.clone();
    let mut rng = Rng(99);
    for _ in 0..600 {
        let i = (rng.next_u64() % base.len() as u64) as usize;
        pts.push(base[i]);
    }
    // Signed zero is the same coordinate.
    pts.push([-0.0, 0.0, -0.0]);
    let t = Tetrahedralization::new(&pts).unwrap();
    assert_eq!(t.vertices().len(), base.len());
    assert_eq!(t.input_to_vertex()[pts.len() - 1], t.input_to_vertex()[0]);
    for (i, p) in pts.iter().enumerate() {
        assert_eq!(&t.vertices()[t.input_to_vertex()[i]], p);
    }
    check_delaunay(&t, false);
    assert!((total_volume(&t) - 1.0).abs() < 1e-12);
}

#[test]
fn grid_with_duplicates_and_shuffled_order() {
    let mut pts = grid(8);
    let extra = pts.clone();
    pts.extend(extra.iter().step_by(3));
    let mut rng = Rng(5);
    for i in (1..pts.len()).rev() {
        let j = (rng.next_u64() % (i as u64 + 1)) as usize;
        pts.swap(i, j);
    }
    let t = Tetrahedralization::new(&pts).unwrap();
    check_structure(&pts, &t);
    check_delaunay(&t, false);
    assert_eq!(t.vertices().len(), 512);
    assert!((total_volume(&t) - 343.0).abs() < 1e-9);
}

#[test]
fn coplanar_and_colinear_subsets() {
    // Points on the six faces of a box (a 9 x 9 lattice on each), on its 12 edges, on two
    // interior planes and on a diagonal line, plus a few random interior points.
    let mut pts = Vec::new();
    for i in 0..9 {
        for j in 0..9 {
            let (a, b) = (i as f64 / 8.0, j as f64 / 8.0);
            for f in [0.0, 1.0] {
                pts.push([f, a * 2.0, b * 3.0]);
                pts.push([a, f * 2.0, b * 3.0]);
                pts.push([a, b * 2.0, f * 3.0]);
            }
            pts.push([0.5, a * 2.0, b * 3.0]);
            pts.push([a, b * 2.0, 1.5]);
        }
        let s = i as f64 / 8.0;
        pts.push([s, 2.0 * s, 3.0 * s]);
    }
    let mut rng = Rng(11);
    for _ in 0..50 {
        pts.push([rng.uniform(), 2.0 * rng.uniform(), 3.0 * rng.uniform()]);
    }
    let t = Tetrahedralization::new(&pts).unwrap();
    check_structure(&pts, &t);
    check_delaunay(&t, false);
    assert!((total_volume(&t) - 6.0).abs() < 1e-12);
}

#[test]
fn cospherical_points() {
    // All integer points on the sphere x^2 + y^2 + z^2 = 25, and its centre.
    let mut pts = vec![[0.0, 0.0, 0.0]];
    for x in -5i32..=5 {
        for y in -5i32..=5 {
            for z in -5i32..=5 {
                if x * x + y * y + z * z == 25 {
                    pts.push([x as f64, y as f64, z as f64]);
                }
            }
        }
    }
    let t = Tetrahedralization::new(&pts).unwrap();
    check_structure(&pts, &t);
    check_delaunay(&t, true);
    let v = brute_force_hull_volume(&pts);
    assert!(
        (total_volume(&t) - v).abs() < 1e-9 * v,
        "{} vs {v}",
        total_volume(&t)
    );
}

#[test]
fn all_coplanar_colinear_or_single_are_reported() {
    let mut plane = Vec::new();
    for i in 0..10 {
        for j in 0..10 {
            // The tilted plane x + y + z = 3, exactly representable.
            let (x, y) = (i as f64 * 0.25, j as f64 * 0.25);
            plane.push([x, y, 3.0 - x - y]);
        }
    }
    assert_eq!(
        Tetrahedralization::new(&plane).unwrap_err(),
        Delaunay3Error::Degenerate { dimension: 2 }
    );
    let line: Vec<[f64; 3]> = (0..20).map(|i| [i as f64, -2.0 * i as f64, 0.5]).collect();
    assert_eq!(
        Tetrahedralization::new(&line).unwrap_err(),
        Delaunay3Error::Degenerate { dimension: 1 }
    );
    assert_eq!(
        Tetrahedralization::new(&[[1.0, 2.0, 3.0]; 5]).unwrap_err(),
        Delaunay3Error::Degenerate { dimension: 0 }
    );
    assert!(matches!(
        Tetrahedralization::new(&[[0.0, 0.0, 0.0], [1.0, f64::INFINITY, 0.0]]),
        Err(Delaunay3Error::InvalidCoordinate { index: 1, .. })
    ));
}

#[test]
fn locate_reproduces_position_and_flags_outside() {
    let pts = random_in_unit_cube(1000, 3);
    let t = Tetrahedralization::new(&pts).unwrap();
    let mut rng = Rng(17);
    for _ in 0..2000 {
        let q = [
            rng.range(-0.5, 1.5),
            rng.range(-0.5, 1.5),
            rng.range(-0.5, 1.5),
        ];
        let in_cube = q.iter().all(|&x| (0.0..=1.0).contains(&x));
        match t.locate(q) {
            PointLocation::Inside { vertices, weights } => {
                assert!(in_cube, "{q:?} located inside");
                assert!(weights.iter().all(|&w| w >= 0.0));
                assert!((weights.iter().sum::<f64>() - 1.0).abs() < 1e-14);
                for k in 0..3 {
                    let x: f64 = (0..4)
                        .map(|i| weights[i] * t.vertices()[vertices[i]][k])
                        .sum();
                    assert!((x - q[k]).abs() < 1e-12, "{x} vs {}", q[k]);
                }
                let [a, b, c, d] = vertices.map(|i| &t.vertices()[i]);
                assert!(orient(a, b, c, d) > 0.0);
            }
            PointLocation::OutsideHull => assert!(!in_cube, "{q:?} reported outside"),
        }
    }
    assert!(matches!(
        t.locate([f64::NAN, 0.5, 0.5]),
        PointLocation::OutsideHull
    ));
}

#[test]
fn deterministic() {
    let pts = random_in_unit_cube(500, 21);
    let a = Tetrahedralization::new(&pts).unwrap();
    let b = Tetrahedralization::new(&pts).unwrap();
    assert_eq!(
        a.tetrahedra().collect::<Vec<_>>(),
        b.tetrahedra().collect::<Vec<_>>()
    );
}

fn general_points() -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec(
        (-10.0f64..10.0, -10.0f64..10.0, -10.0f64..10.0).prop_map(|(x, y, z)| [x, y, z]),
        4..18,
    )
}

fn lattice_points() -> impl Strategy<Value = Vec<[f64; 3]>> {
    prop::collection::vec(
        (0i32..4, 0i32..4, 0i32..3).prop_map(|(x, y, z)| [x as f64, y as f64, z as f64 * 0.5]),
        1..30,
    )
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(64))]

    #[test]
    fn random_sets_are_delaunay_with_hull_volume(pts in general_points()) {
        let expected = brute_force_hull_volume(&pts);
        match Tetrahedralization::new(&pts) {
            Ok(t) => {
                check_structure(&pts, &t);
                check_delaunay(&t, true);
                let v = total_volume(&t);
                prop_assert!((v - expected).abs() <= 1e-9 * expected.max(1.0), "{v} vs {expected}");
            }
            Err(Delaunay3Error::Degenerate { .. }) => prop_assert!(expected.abs() < 1e-12),
            Err(e) => prop_assert!(false, "{e}"),
        }
    }

    #[test]
    fn lattice_sets_with_duplicates_and_degeneracies(pts in lattice_points()) {
        let expected = brute_force_hull_volume(&pts);
        match Tetrahedralization::new(&pts) {
            Ok(t) => {
                check_structure(&pts, &t);
                check_delaunay(&t, true);
                let v = total_volume(&t);
                prop_assert!((v - expected).abs() <= 1e-12 * expected.max(1.0), "{v} vs {expected}");
            }
            Err(Delaunay3Error::Degenerate { .. }) => prop_assert!(expected.abs() < 1e-12),
            Err(e) => prop_assert!(false, "{e}"),
        }
    }
}

/// Grid keys after normalisation to [-1, 1]: the steps are no longer exact, so the cells'
/// corners are only nearly co-spherical — the hardest case for the predicates and the shape
/// real flight-test keys have.
#[test]
fn normalised_grid_keys_nearly_cospherical() {
    use hemiprint::interpolation::KeyNormalisation;
    let mut keys = Vec::new();
    for i in 0..12 {
        for j in 0..12 {
            for k in 0..12 {
                keys.push([
                    -7.3 + 1.1 * i as f64,
                    0.003 + 0.00047 * j as f64,
                    0.031 * k as f64,
                ]);
            }
        }
    }
    let norm = KeyNormalisation::from_keys(&keys).unwrap();
    let pts: Vec<[f64; 3]> = keys.iter().map(|&k| norm.normalised_key(k)).collect();
    let t = Tetrahedralization::new(&pts).unwrap();
    check_structure(&pts, &t);
    check_delaunay(&t, false);
    // The hull is exactly [-1, 1]^3; ~8000 tetrahedra (many slivers between nearly
    // co-spherical corners) summed in floating point: 1e-10 relative.
    assert!(
        (total_volume(&t) - 8.0).abs() < 8e-10,
        "{}",
        total_volume(&t)
    );
}
