//! The key index on analytic fields, outside-hull projections and degenerate databases.

use hemiprint::interpolation::{
    KeyIndex, KeyIndexError, KeyNormalisation, KeyWeights, LOCAL_NEIGHBOURS,
};
use proptest::prelude::*;
use rayon::prelude::*;

use super::Rng;

/// Raw keys (alpha_TPP deg, C_T, mu) of a PAVE-like box, random inside plus the 8 corners.
fn random_keys(n: usize, seed: u64) -> Vec<[f64; 3]> {
    let mut rng = Rng(seed);
    let mut keys: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            [
                if i & 1 == 0 { -10.0 } else { 10.0 },
                if i & 2 == 0 { 0.003 } else { 0.008 },
                if i & 4 == 0 { 0.0 } else { 0.4 },
            ]
        })
        .collect();
    keys.extend((0..n).map(|_| {
        [
            rng.range(-10.0, 10.0),
            rng.range(0.003, 0.008),
            rng.range(0.0, 0.4),
        ]
    }));
    keys
}

fn linear(k: [f64; 3]) -> f64 {
    3.0 + 0.2 * k[0] + 400.0 * k[1] - 5.0 * k[2]
}

fn interpolate(w: &KeyWeights, values: &[f64]) -> f64 {
    w.weights.iter().map(|&(i, wi)| wi * values[i]).sum()
}

fn assert_weights_valid(w: &KeyWeights, n: usize) {
    assert!(!w.weights.is_empty());
    assert!(w.weights.iter().all(|&(i, wi)| i < n && wi >= 0.0));
    let sum: f64 = w.weights.iter().map(|p| p.1).sum();
    assert!((sum - 1.0).abs() < 1e-14, "sum {sum}");
}

#[test]
fn normalisation_maps_range_to_unit_interval_and_round_trips() {
    let n = KeyNormalisation::from_keys(&[[-10.0, 0.003, 0.2], [10.0, 0.008, 0.2]]).unwrap();
    assert_eq!(n.normalised_key([-10.0, 0.003, 0.2]), [-1.0, -1.0, 0.0]);
    assert_eq!(n.normalised_key([10.0, 0.008, 0.2]), [1.0, 1.0, 0.0]);
    assert_eq!(n.normalised_key([0.0, 0.0055, 0.5])[0], 0.0);
    // Zero range: the data at 0, a query keeps its raw offset.
    assert!((n.normalised_key([0.0, 0.0055, 0.5])[2] - 0.3).abs() < 1e-15);
    let raw = n.raw_key(n.normalised_key([3.0, 0.004, 0.25]));
    assert!((raw[0] - 3.0).abs() < 1e-14 && (raw[1] - 0.004).abs() < 1e-17);
    let json = serde_json::to_string(&n).unwrap();
    assert_eq!(serde_json::from_str::<KeyNormalisation>(&json).unwrap(), n);
}

#[test]
fn constant_and_linear_fields_are_reproduced_inside() {
    let keys = random_keys(3000, 2);
    let index = KeyIndex::build(&keys).unwrap();
    assert_eq!(index.dimension(), 3);
    let lin: Vec<f64> = keys.iter().map(|&k| linear(k)).collect();
    let constant = vec![7.25; keys.len()];
    let mut rng = Rng(3);
    let mut local = 0;
    for _ in 0..5000 {
        let q = [
            rng.range(-10.0, 10.0),
            rng.range(0.003, 0.008),
            rng.range(0.0, 0.4),
        ];
        let w = index.locate(q);
        assert!(!w.outside_hull && w.projection_distance == 0.0);
        assert_weights_valid(&w, keys.len());
        assert!((interpolate(&w, &constant) - 7.25).abs() < 1e-12);
        // Barycentric where the tetrahedron is local: at most four keys, linear fields exact.
        if w.local_share == 0.0 {
            assert!(w.weights.len() <= 4);
            assert!((interpolate(&w, &lin) - linear(q)).abs() < 1e-12);
        } else {
            local += 1;
            assert!(w.local_share <= 1.0 && w.weights.len() <= 4 + LOCAL_NEIGHBOURS);
        }
    }
    // Uniformly random keys make slivers too: the local rule takes part in about one
    // query in ten (469 of 5000).
    eprintln!("local rule in {local} of 5000 queries");
    assert!(local > 0 && local < 600, "{local}");
}

#[test]
fn query_at_a_stored_key_returns_it() {
    let keys = random_keys(500, 4);
    let index = KeyIndex::build(&keys).unwrap();
    for (i, &k) in keys.iter().enumerate() {
        let w = index.locate(k);
        assert!(!w.outside_hull);
        assert_eq!(w.weights, vec![(i, 1.0)], "key {i}");
    }
}

#[test]
fn duplicated_keys_share_the_weight() {
    let mut keys = random_keys(200, 5);
    keys.push(keys[20]);
    keys.push(keys[20]);
    let n = keys.len();
    let index = KeyIndex::build(&keys).unwrap();
    let w = index.locate(keys[20]);
    let mut got = w.weights.clone();
    got.sort_by_key(|p| p.0);
    assert_eq!(
        got.iter().map(|p| p.0).collect::<Vec<_>>(),
        vec![20, n - 2, n - 1]
    );
    assert!(got.iter().all(|p| (p.1 - 1.0 / 3.0).abs() < 1e-15));
    // Levels of duplicates differing: the interpolated value there is their mean.
    let mut values: Vec<f64> = keys.iter().map(|&k| linear(k)).collect();
    values[n - 1] += 3.0;
    assert!((interpolate(&w, &values) - (linear(keys[20]) + 1.0)).abs() < 1e-12);
}

/// Unit-cube keys: normalised to [-1, 1]^3, so the hull is that cube and the nearest hull
/// point of a normalised query is its componentwise clamp.
#[test]
fn outside_projection_lands_on_the_cube_hull_at_the_right_distance() {
    let mut keys = Vec::new();
    for i in 0..3 {
        for j in 0..3 {
            for k in 0..3 {
                keys.push([i as f64 * 0.5, j as f64 * 0.5, k as f64 * 0.5]);
            }
        }
    }
    let mut rng = Rng(8);
    for _ in 0..100 {
        keys.push([rng.uniform(), rng.uniform(), rng.uniform()]);
    }
    let index = KeyIndex::build(&keys).unwrap();
    let norm = *index.normalisation();
    let nk: Vec<[f64; 3]> = keys.iter().map(|&k| norm.normalised_key(k)).collect();
    // The brief's example: raw (2, 0.5, 0.5) is normalised (3, 0, 0), 2 units beyond x' = 1.
    let w = index.locate([2.0, 0.5, 0.5]);
    assert!(w.outside_hull);
    assert!((w.projection_distance - 2.0).abs() < 1e-12);
    let w = index.locate([2.0, 2.0, 0.5]);
    assert!((w.projection_distance - 8f64.sqrt()).abs() < 1e-12);
    let mut local = 0;
    for _ in 0..3000 {
        let q = [
            rng.range(-2.0, 3.0),
            rng.range(-2.0, 3.0),
            rng.range(-2.0, 3.0),
        ];
        let qn = norm.normalised_key(q);
        let foot = qn.map(|x| x.clamp(-1.0, 1.0));
        let expected: f64 = (0..3)
            .map(|k| (qn[k] - foot[k]).powi(2))
            .sum::<f64>()
            .sqrt();
        let w = index.locate(q);
        assert_weights_valid(&w, keys.len());
        assert_eq!(w.outside_hull, expected > 0.0, "{q:?}");
        assert!((w.projection_distance - expected).abs() < 1e-12);
        if w.local_share > 0.0 {
            local += 1;
            continue;
        }
        assert!(w.weights.len() <= 4);
        if w.outside_hull {
            assert!(w.weights.len() <= 3);
        }
        // The weights reconstruct the projected point (a linear field of the coordinates).
        for k in 0..3 {
            let x: f64 = w.weights.iter().map(|&(i, wi)| wi * nk[i][k]).sum();
            assert!((x - foot[k]).abs() < 1e-12, "{x} vs {}", foot[k]);
        }
    }
    eprintln!("local rule in {local} of 3000 queries");
    assert!(local < 300, "{local}");
}

/// Quadratic field `f = |x'|^2` on the 15^3 grid (normalised spacing h = 2/14). For linear
/// interpolation in a simplex, `Σ w_i f(v_i) - f(q) = Σ w_i |v_i - q|^2 = R^2 - |q - c|^2`
/// (c, R the circumsphere), and the grid's Delaunay tetrahedra lie in its cubic cells, so the
/// error is in [0, 3h²/4].
#[test]
fn quadratic_field_error_is_within_the_circumradius_bound() {
    let mut keys = Vec::new();
    for i in 0..15 {
        for j in 0..15 {
            for k in 0..15 {
                keys.push([-8.0 + i as f64, 0.003 + 0.0005 * j as f64, 0.03 * k as f64]);
            }
        }
    }
    let index = KeyIndex::build(&keys).unwrap();
    let norm = *index.normalisation();
    let f: Vec<f64> = keys
        .iter()
        .map(|&k| norm.normalised_key(k).iter().map(|x| x * x).sum())
        .collect();
    let h = 2.0 / 14.0;
    let bound = 0.75 * h * h;
    let mut rng = Rng(9);
    let mut max_err: f64 = 0.0;
    for _ in 0..5000 {
        let q = [
            rng.range(-8.0, 6.0),
            rng.range(0.003, 0.010),
            rng.range(0.0, 0.42),
        ];
        let exact: f64 = norm.normalised_key(q).iter().map(|x| x * x).sum();
        let w = index.locate(q);
        assert!(!w.outside_hull);
        let err = interpolate(&w, &f) - exact;
        assert!(
            err >= -1e-12 && err <= bound + 1e-12,
            "error {err} beyond [0, {bound}]"
        );
        max_err = max_err.max(err);
    }
    // The bound is approached (the test can fail if interpolation were exact or nearest-key).
    assert!(max_err > 0.5 * bound, "max error {max_err}");
}

#[test]
fn coplanar_database_interpolates_in_its_plane() {
    // One C_T only: the keys are co-planar (axis-aligned after normalisation).
    let mut rng = Rng(12);
    let mut keys: Vec<[f64; 3]> = vec![
        [-10.0, 0.005, 0.0],
        [10.0, 0.005, 0.0],
        [-10.0, 0.005, 0.4],
        [10.0, 0.005, 0.4],
    ];
    keys.extend((0..200).map(|_| [rng.range(-10.0, 10.0), 0.005, rng.range(0.0, 0.4)]));
    let index = KeyIndex::build(&keys).unwrap();
    assert_eq!(index.dimension(), 2);
    let lin: Vec<f64> = keys.iter().map(|&k| linear(k)).collect();
    for _ in 0..1000 {
        let q = [rng.range(-10.0, 10.0), 0.005, rng.range(0.0, 0.4)];
        let w = index.locate(q);
        assert!(!w.outside_hull);
        assert_weights_valid(&w, keys.len());
        assert!(w.weights.len() <= 3);
        assert!((interpolate(&w, &lin) - linear(q)).abs() < 1e-12);
    }
    // Off the plane by 0.001 in C_T (zero range: raw offset), and beyond mu = 0.4 by 0.1
    // (normalised 0.5).
    let w = index.locate([0.0, 0.006, 0.5]);
    assert!(w.outside_hull);
    assert!((w.projection_distance - (0.001f64).hypot(0.5)).abs() < 1e-12);
    assert!((interpolate(&w, &lin) - linear([0.0, 0.005, 0.4])).abs() < 1e-12);
}

#[test]
fn tilted_plane_database() {
    // z = x + y on a lattice whose normalisation is exact: the plane z' = (x' + y') / 2.
    let mut keys = Vec::new();
    for i in 0..5 {
        for j in 0..5 {
            keys.push([i as f64, j as f64, (i + j) as f64]);
        }
    }
    let index = KeyIndex::build(&keys).unwrap();
    assert_eq!(index.dimension(), 2);
    let lin = |k: [f64; 3]| 1.0 + 0.5 * k[0] - 0.25 * k[1] + 0.125 * k[2];
    let values: Vec<f64> = keys.iter().map(|&k| lin(k)).collect();
    let w = index.locate([1.5, 2.25, 3.75]);
    assert!(!w.outside_hull);
    assert!((interpolate(&w, &values) - lin([1.5, 2.25, 3.75])).abs() < 1e-12);
    // Off the plane: normalised (0, 0, 0.5) has distance 0.5 * 2/sqrt(6) to z' = (x'+y')/2.
    let w = index.locate([2.0, 2.0, 6.0]);
    assert!(w.outside_hull);
    assert!((w.projection_distance - 1.0 / 6f64.sqrt()).abs() < 1e-12);
}

#[test]
fn colinear_and_single_key_databases() {
    let keys: Vec<[f64; 3]> = (0..5)
        .map(|i| [i as f64, 2.0 * i as f64, 3.0 * i as f64])
        .collect();
    let index = KeyIndex::build(&keys).unwrap();
    assert_eq!(index.dimension(), 1);
    let w = index.locate([1.5, 3.0, 4.5]);
    assert!(!w.outside_hull);
    let mut got = w.weights.clone();
    got.sort_by_key(|p| p.0);
    assert_eq!(got.len(), 2);
    assert!((got[0].1 - 0.5).abs() < 1e-12 && got[0].0 == 1 && got[1].0 == 2);
    // Beyond the end: normalised (1.5, 1.5, 1.5) vs end (1, 1, 1).
    let w = index.locate([5.0, 10.0, 15.0]);
    assert!(w.outside_hull && w.weights == vec![(4, 1.0)]);
    assert!((w.projection_distance - 0.5 * 3f64.sqrt()).abs() < 1e-12);

    let single = KeyIndex::build(&[[1.0, 0.005, 0.1], [1.0, 0.005, 0.1]]).unwrap();
    assert_eq!(single.dimension(), 0);
    let w = single.locate([1.0, 0.005, 0.1]);
    assert!(!w.outside_hull && w.weights == vec![(0, 0.5), (1, 0.5)]);
    let w = single.locate([4.0, 0.005, 0.1]);
    assert!(w.outside_hull && (w.projection_distance - 3.0).abs() < 1e-12);
    // Within rounding of the single key (a trim's last bits): on it, not outside.
    let w = single.locate([1.0 + 1e-14, 0.005 + 1e-17, 0.1 - 1e-15]);
    assert!(!w.outside_hull && w.projection_distance == 0.0, "{w:?}");
    let w = single.locate([1.0 + 1e-6, 0.005, 0.1]);
    assert!(w.outside_hull && (w.projection_distance - 1e-6).abs() < 1e-15);
}

#[test]
fn a_key_within_rounding_of_the_hull_is_inside() {
    let keys: Vec<[f64; 3]> = (0..8)
        .map(|i| {
            [
                -4.0 + 8.0 * (i & 1) as f64,
                0.004 + 0.002 * ((i >> 1) & 1) as f64,
                0.1 + 0.1 * ((i >> 2) & 1) as f64,
            ]
        })
        .collect();
    let index = KeyIndex::build(&keys).unwrap();
    // 1e-12 beyond the alpha = 4 face: normalised 2.5e-13 out.
    let w = index.locate([4.0 + 1e-12, 0.005, 0.15]);
    assert!(!w.outside_hull && w.projection_distance == 0.0);
    let w = index.locate([4.0 + 1e-6, 0.005, 0.15]);
    assert!(w.outside_hull && (w.projection_distance - 2.5e-7).abs() < 1e-12);
}

#[test]
fn bad_input_is_an_error_and_bad_queries_are_flagged() {
    assert!(KeyIndex::build(&[]).is_err());
    assert!(KeyIndex::build(&[[0.0, f64::NAN, 0.0]]).is_err());
    let index = KeyIndex::build(&random_keys(50, 13)).unwrap();
    let w = index.locate([f64::NAN, 0.005, 0.1]);
    assert!(w.weights.is_empty() && w.outside_hull && w.projection_distance.is_infinite());
    let w = index.locate([1e300, 0.005, 0.1]);
    assert!(w.weights.is_empty() && w.outside_hull);
}

#[test]
fn send_sync_and_bit_identical_in_parallel() {
    fn assert_send_sync<T: Send + Sync>() {}
    assert_send_sync::<KeyIndex>();
    let keys = random_keys(1000, 14);
    let index = KeyIndex::build(&keys).unwrap();
    let mut rng = Rng(15);
    let queries: Vec<[f64; 3]> = (0..4000)
        .map(|_| {
            [
                rng.range(-15.0, 15.0),
                rng.range(0.002, 0.009),
                rng.range(-0.1, 0.5),
            ]
        })
        .collect();
    let serial: Vec<KeyWeights> = queries.iter().map(|&q| index.locate(q)).collect();
    let parallel: Vec<KeyWeights> = queries.par_iter().map(|&q| index.locate(q)).collect();
    assert_eq!(serial, parallel);
}

proptest! {
    #![proptest_config(ProptestConfig::with_cases(200))]

    #[test]
    fn weights_are_non_negative_and_sum_to_one(
        x in -30.0f64..30.0, y in 0.0f64..0.012, z in -0.5f64..1.0,
    ) {
        let keys = random_keys(300, 16);
        let index = KeyIndex::build(&keys).unwrap();
        let w = index.locate([x, y, z]);
        prop_assert!(w.weights.iter().all(|&(i, wi)| i < keys.len() && wi >= 0.0));
        let sum: f64 = w.weights.iter().map(|p| p.1).sum();
        prop_assert!((sum - 1.0).abs() < 1e-14);
        prop_assert!(w.projection_distance >= 0.0);
        prop_assert_eq!(w.outside_hull, w.projection_distance > 0.0);
    }
}

/// A scaled index works in `s_k x'_k`: distances outside the hull scale with the factor of
/// each coordinate, a linear field of the keys is still reproduced exactly inside, and a
/// factor that is not finite and positive is refused.
#[test]
fn a_scaled_index_measures_in_the_scaled_space() {
    let mut keys = Vec::new();
    let mut rng = Rng(21);
    for i in 0..2 {
        for j in 0..2 {
            for k in 0..2 {
                keys.push([i as f64, j as f64, k as f64]);
            }
        }
    }
    for _ in 0..60 {
        keys.push([rng.uniform(), rng.uniform(), rng.uniform()]);
    }
    let scale = [8.0, 0.25, 1.0];
    let index = KeyIndex::build_scaled(&keys, scale).unwrap();
    assert_eq!(index.scale(), scale);
    // Raw x = 2 is normalised 3: 2 units beyond the hull, 16 in the scaled space; y = 2 is
    // 2 units beyond on a coordinate scaled by 0.25.
    let w = index.locate([2.0, 0.5, 0.5]);
    assert!(w.outside_hull && (w.projection_distance - 16.0).abs() < 1e-12);
    let w = index.locate([0.5, 2.0, 0.5]);
    assert!(w.outside_hull && (w.projection_distance - 0.5).abs() < 1e-12);
    for _ in 0..2000 {
        let q = [rng.uniform(), rng.uniform(), rng.uniform()];
        let w = index.locate(q);
        assert_weights_valid(&w, keys.len());
        assert!(!w.outside_hull, "{q:?}");
        if w.local_share > 0.0 {
            continue;
        }
        for k in 0..3 {
            let x: f64 = w.weights.iter().map(|&(i, wi)| wi * keys[i][k]).sum();
            assert!((x - q[k]).abs() < 1e-12, "{x} vs {}", q[k]);
        }
    }
    for bad in [0.0, -1.0, f64::NAN, f64::INFINITY] {
        assert!(matches!(
            KeyIndex::build_scaled(&keys, [1.0, bad, 1.0]),
            Err(KeyIndexError::InvalidScale { .. })
        ));
    }
}

/// The total weight on key `i`.
fn weight_of(w: &KeyWeights, i: usize) -> f64 {
    w.weights.iter().filter(|x| x.0 == i).map(|x| x.1).sum()
}

/// A repeat of the queried condition next to a large hull facet: four corners far apart
/// (a steep descent, a climb, two accelerations) and one key `P` just inside the facet
/// `z = 0`. A key just outside that facet, or between `P` and it, is a condition's repeat
/// a small offset from `P`: the barycentric weights (the projection onto the facet, or the
/// sliver between `P` and the facet) give `P` nothing or little and the far corners the
/// rest; the local rule gives it nearly all, on both sides of the facet alike.
#[test]
fn a_key_next_to_a_repeat_beside_a_large_facet_takes_the_repeat() {
    let keys = vec![
        [0.0, 0.0, 0.0],
        [10.0, 0.0, 0.0],
        [0.0, 10.0, 0.0],
        [0.0, 0.0, 10.0],
        [3.0, 3.0, 0.05],
    ];
    let index = KeyIndex::build(&keys).unwrap();
    let weight_of_p = |w: &KeyWeights| weight_of(w, 4);
    let outside = index.locate([3.0, 3.0, -0.05]);
    assert!(outside.outside_hull, "{outside:?}");
    assert_weights_valid(&outside, keys.len());
    assert_eq!(outside.local_share, 1.0);
    assert!(weight_of_p(&outside) > 0.95, "{outside:?}");
    let between = index.locate([3.0, 3.0, 0.01]);
    assert!(!between.outside_hull);
    assert!(weight_of_p(&between) > 0.95, "{between:?}");
    // Across the facet the weights do not jump.
    let below = index.locate([3.0, 3.0, -1e-7]);
    let above = index.locate([3.0, 3.0, 1e-7]);
    assert!(!above.outside_hull && below.outside_hull);
    for i in 0..keys.len() {
        assert!(
            (weight_of(&below, i) - weight_of(&above, i)).abs() < 1e-4,
            "key {i}: {below:?} {above:?}"
        );
    }
    // Far from every key the projection stands: the reach is about the distance itself.
    let far = index.locate([3.0, 3.0, -40.0]);
    assert_eq!(far.local_share, 0.0, "{far:?}");
    assert!(far.weights.len() <= 3);
}

/// The interpolant is continuous: along a fine path through random keys (barycentric,
/// blended and local parts alike) a random field moves by at most a bounded multiple of
/// the step.
#[test]
fn weights_are_continuous_along_a_path() {
    let keys = random_keys(300, 31);
    let index = KeyIndex::build(&keys).unwrap();
    let mut rng = Rng(32);
    let field: Vec<f64> = keys.iter().map(|_| rng.uniform()).collect();
    let steps = 200_000;
    let (a, b) = ([-9.0, 0.0031, 0.01], [9.0, 0.0079, 0.39]);
    let at = |t: f64| -> [f64; 3] { std::array::from_fn(|k| a[k] + t * (b[k] - a[k])) };
    let mut previous = interpolate(&index.locate(at(0.0)), &field);
    let mut largest: f64 = 0.0;
    let mut local = 0;
    for s in 1..=steps {
        let w = index.locate(at(s as f64 / steps as f64));
        if w.local_share > 0.0 {
            local += 1;
        }
        let v = interpolate(&w, &field);
        largest = largest.max((v - previous).abs());
        previous = v;
    }
    eprintln!("largest step {largest:.2e}, local rule on {local} of {steps} points");
    assert!(local > 0);
    assert!(largest < 2e-3, "a jump of {largest}");
}
