//! Levels in dB with missing data, combined with the indices' weights.

use hemiprint::interpolation::{
    DirectivityIndex, interpolate_levels_db, interpolate_levels_db_into,
};

/// A linear field in the directivity plane with one vertex missing a band: the band is
/// interpolated from the remaining vertices with renormalised weights, here an explicit
/// two-point formula; never as if the missing level were 0 dB.
#[test]
fn missing_band_renormalises_over_vertices_with_data() {
    let pts = [[0.0, 0.0], [40.0, 0.0], [0.0, 40.0]];
    let index = DirectivityIndex::build(&pts).unwrap();
    let w = index.locate([10.0, 20.0]); // barycentric (0.25, 0.25, 0.5)
    let levels = [[70.0, 50.0], [74.0, f64::NAN], [66.0, 58.0]];
    let terms: Vec<(f64, &[f64])> = w
        .weights
        .iter()
        .map(|&(i, wi)| (wi, &levels[i][..]))
        .collect();
    let l = interpolate_levels_db(&terms, 2).unwrap();
    assert!((l[0] - (0.25 * 70.0 + 0.25 * 74.0 + 0.5 * 66.0)).abs() < 1e-12);
    assert!((l[1] - (0.25 * 50.0 + 0.5 * 58.0) / 0.75).abs() < 1e-12);
}

#[test]
fn no_data_anywhere_is_nan_and_into_reuses_the_buffer() {
    let a = [f64::NAN, 61.0, f64::INFINITY];
    let b = [f64::NAN, 63.0, 40.0];
    let mut out = [0.0; 3];
    interpolate_levels_db_into(&[(0.5, &a[..]), (0.5, &b[..])], &mut out).unwrap();
    assert!(out[0].is_nan());
    assert_eq!(out[1], 62.0);
    assert_eq!(out[2], 40.0); // +inf is not data either
    assert!(
        interpolate_levels_db(&[], 2)
            .unwrap()
            .iter()
            .all(|x| x.is_nan())
    );
}
