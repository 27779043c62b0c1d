//! The directivity index on analytic fields in the directivity plane.

use hemiprint::geometry::Directivity;
use hemiprint::interpolation::{DirectionWeights, DirectivityIndex, DirectivityIndexError};
use proptest::prelude::*;

use super::Rng;

/// About 40 microphone directions of one hemisphere: theta3 up to about 80 deg, all azimuths.
fn microphone_directions(seed: u64) -> Vec<Directivity> {
    let mut rng = Rng(seed);
    let mut d = vec![Directivity {
        theta3_deg: 0.0,
        phi3_deg: 0.0,
    }];
    for ring in 1..=5 {
        for k in 0..(2 + 2 * ring) {
            d.push(Directivity {
                theta3_deg: 16.0 * ring as f64 + rng.range(-3.0, 3.0),
                phi3_deg: -180.0 + 360.0 * (k as f64 + rng.uniform()) / (2 + 2 * ring) as f64,
            });
        }
    }
    d
}

fn linear(p: [f64; 2]) -> f64 {
    80.0 + 0.05 * p[0] - 0.03 * p[1]
}

fn interpolate(w: &DirectionWeights, values: &[f64]) -> f64 {
    w.weights.iter().map(|&(i, wi)| wi * values[i]).sum()
}

fn assert_weights_valid(w: &DirectionWeights, n: usize) {
    assert!(w.weights.iter().all(|&(i, wi)| i < n && wi >= 0.0));
    let sum: f64 = w.weights.iter().map(|p| p.1).sum();
    assert!((sum - 1.0).abs() < 1e-14, "sum {sum}");
}

#[test]
fn constant_and_linear_fields_are_reproduced_inside() {
    let dirs = microphone_directions(1);
    assert_eq!(dirs.len(), 41);
    let index = DirectivityIndex::from_directions(&dirs).unwrap();
    assert_eq!(index.dimension(), 2);
    let pts: Vec<[f64; 2]> = dirs.iter().map(Directivity::plane_point).collect();
    let lin: Vec<f64> = pts.iter().map(|&p| linear(p)).collect();
    let constant = vec![64.5; pts.len()];
    let mut rng = Rng(2);
    let mut inside = 0;
    for _ in 0..5000 {
        let d = Directivity {
            theta3_deg: rng.range(0.0, 90.0),
            phi3_deg: rng.range(-180.0, 180.0),
        };
        let w = index.locate_direction(&d);
        assert_weights_valid(&w, pts.len());
        assert!((interpolate(&w, &constant) - 64.5).abs() < 1e-12);
        if !w.outside {
            inside += 1;
            assert!(w.weights.len() <= 3);
            assert_eq!(w.distance_deg, 0.0);
            assert!((interpolate(&w, &lin) - linear(d.plane_point())).abs() < 1e-12);
        }
    }
    assert!(inside > 3000, "{inside}");
}

#[test]
fn query_at_a_sample_returns_it() {
    let dirs = microphone_directions(3);
    let index = DirectivityIndex::from_directions(&dirs).unwrap();
    for (i, d) in dirs.iter().enumerate() {
        let w = index.locate_direction(d);
        assert!(!w.outside);
        assert_eq!(w.weights, vec![(i, 1.0)]);
    }
}

/// Samples on a 7 x 7 lattice over [0, 60]^2 degrees: the nearest hull point of a query is its
/// componentwise clamp.
#[test]
fn outside_projection_onto_the_square_hull() {
    let mut pts = Vec::new();
    for i in 0..7 {
        for j in 0..7 {
            pts.push([10.0 * i as f64, 10.0 * j as f64]);
        }
    }
    let index = DirectivityIndex::build(&pts).unwrap();
    let w = index.locate([90.0, 30.0]);
    assert!(w.outside && (w.distance_deg - 30.0).abs() < 1e-12);
    assert_eq!(w.weights.len(), 1); // (60, 30) is a sample
    let w = index.locate([90.0, 95.0]);
    assert!((w.distance_deg - 30f64.hypot(35.0)).abs() < 1e-12);
    let mut rng = Rng(4);
    for _ in 0..3000 {
        let q = [rng.range(-50.0, 110.0), rng.range(-50.0, 110.0)];
        let foot = q.map(|x| x.clamp(0.0, 60.0));
        let expected = (q[0] - foot[0]).hypot(q[1] - foot[1]);
        let w = index.locate(q);
        assert_weights_valid(&w, pts.len());
        assert_eq!(w.outside, expected > 0.0);
        assert!((w.distance_deg - expected).abs() < 1e-12);
        if w.outside {
            assert!(w.weights.len() <= 2);
        }
        for k in 0..2 {
            let x: f64 = w.weights.iter().map(|&(i, wi)| wi * pts[i][k]).sum();
            assert!((x - foot[k]).abs() < 1e-11, "{x} vs {}", foot[k]);
        }
    }
}

#[test]
fn duplicate_directions_share_their_weight() {
    let mut pts = vec![[0.0, 0.0], [40.0, 0.0], [0.0, 40.0], [40.0, 40.0]];
    pts.push([40.0, 0.0]);
    let index = DirectivityIndex::build(&pts).unwrap();
    let w = index.locate([40.0, 0.0]);
    let mut got = w.weights.clone();
    got.sort_by_key(|p| p.0);
    assert_eq!(got, vec![(1, 0.5), (4, 0.5)]);
    // Mean of the duplicates' levels in dB.
    let levels = [70.0, 80.0, 60.0, 65.0, 84.0];
    assert!((interpolate(&w, &levels) - 82.0).abs() < 1e-12);
}

#[test]
fn fewer_than_three_or_colinear_samples() {
    let one = DirectivityIndex::build(&[[10.0, 5.0]]).unwrap();
    assert_eq!(one.dimension(), 0);
    let w = one.locate([13.0, 9.0]);
    assert!(w.outside && w.weights == vec![(0, 1.0)] && (w.distance_deg - 5.0).abs() < 1e-12);
    assert!(!one.locate([10.0, 5.0]).outside);

    // Two samples and five co-linear ones: linear along the line, clamped at the ends.
    for pts in [
        vec![[0.0, 0.0], [30.0, 40.0]],
        vec![
            [0.0, 0.0],
            [6.0, 8.0],
            [12.0, 16.0],
            [24.0, 32.0],
            [30.0, 40.0],
        ],
    ] {
        let index = DirectivityIndex::build(&pts).unwrap();
        assert_eq!(index.dimension(), 1);
        let field: Vec<f64> = pts.iter().map(|&p| linear(p)).collect();
        let w = index.locate([15.0, 20.0]);
        assert!(!w.outside);
        assert!((interpolate(&w, &field) - linear([15.0, 20.0])).abs() < 1e-12);
        // Perpendicular offset of 5 deg from (15, 20): outside, distance 5.
        let w = index.locate([15.0 + 4.0, 20.0 - 3.0]);
        assert!(w.outside && (w.distance_deg - 5.0).abs() < 1e-12);
        assert!((interpolate(&w, &field) - linear([15.0, 20.0])).abs() < 1e-12);
        // Beyond the far end.
        let w = index.locate([60.0, 80.0]);
        assert!(w.outside && (w.distance_deg - 50.0).abs() < 1e-12);
        assert!((interpolate(&w, &field) - linear([30.0, 40.0])).abs() < 1e-12);
    }
}

#[test]
fn bad_input() {
    assert_eq!(
        DirectivityIndex::build(&[]).unwrap_err(),
        DirectivityIndexError::Empty
    );
    assert!(matches!(
        DirectivityIndex::build(&[[0.0, 0.0], [f64::NAN, 1.0]]),
        Err(DirectivityIndexError::InvalidCoordinate { index: 1, .. })
    ));
    let index = DirectivityIndex::build(&[[0.0, 0.0], [1.0, 0.0], [0.0, 1.0]]).unwrap();
    let w = index.locate([f64::NAN, 0.0]);
    assert!(w.weights.is_empty() && w.outside && w.distance_deg.is_infinite());
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<DirectivityIndex>();
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn weights_valid_anywhere(theta in 0.0f64..180.0, phi in -180.0f64..180.0, seed in 0u64..20) {
        let dirs = microphone_directions(seed);
        let index = DirectivityIndex::from_directions(&dirs).unwrap();
        let d = Directivity { theta3_deg: theta, phi3_deg: phi };
        let w = index.locate_direction(&d);
        prop_assert!(w.weights.iter().all(|&(i, wi)| i < dirs.len() && wi >= 0.0));
        let sum: f64 = w.weights.iter().map(|p| p.1).sum();
        prop_assert!((sum - 1.0).abs() < 1e-14);
        prop_assert_eq!(w.outside, w.distance_deg > 0.0);
        // The distance never exceeds that to the nearest sample.
        let p = d.plane_point();
        let nearest = dirs.iter().map(|s| {
            let q = s.plane_point();
            (p[0] - q[0]).hypot(p[1] - q[1])
        }).fold(f64::INFINITY, f64::min);
        prop_assert!(w.distance_deg <= nearest + 1e-12);
    }
}
