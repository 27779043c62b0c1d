//! Ground reflection: analytic limits, interference dips, soft-ground grazing behaviour and
//! the convergence of the band average.

use hemiprint::acoustics::bands::{Band, BandGrid};
use hemiprint::acoustics::ground::{
    GroundBandModel, GroundGeometry, SUB_BANDS, delany_bazley_normalised_impedance,
    ground_effect_band_db, ground_effect_pure_tone_db,
};

const C: f64 = 340.0;
const GRASS: f64 = 200.0;
const CONCRETE: f64 = 200_000.0;
const RIGID: f64 = f64::INFINITY;

fn geom(hs: f64, hr: f64, d: f64) -> GroundGeometry {
    GroundGeometry {
        source_height_m: hs,
        receiver_height_m: hr,
        horizontal_distance_m: d,
    }
}

fn band(nominal: f64) -> Band {
    Band::from_nominal_hz(nominal).unwrap()
}

/// Reference band average: the pure-tone energy ratio averaged over `n` equally spaced
/// frequencies across the band (midpoint rule, uniform in Hz).
fn brute_force_band_db(b: Band, g: &GroundGeometry, sigma: f64, n: usize) -> f64 {
    let df = b.bandwidth_hz() / n as f64;
    let mean = (0..n)
        .map(|j| {
            let f = b.lower_edge_hz() + (j as f64 + 0.5) * df;
            10f64.powf(ground_effect_pure_tone_db(f, g, sigma, C) / 10.0)
        })
        .sum::<f64>()
        / n as f64;
    10.0 * mean.log10()
}

#[test]
fn rigid_ground_doubles_pressure_at_a_ground_board_microphone() {
    // h_r = 1 cm: R2 - R1 <= 2 h_r = 2 cm << lambda at low frequency, Q = 1:
    // |1 + R1/R2|^2 -> 4, +6.02 dB. Tolerance 0.1 dB (the brief), bands 50..250 Hz
    // (k (R2 - R1) <= 0.1 rad), source overhead, at 63 deg and at 3 deg elevation.
    for (hs, d) in [(150.0, 0.0), (100.0, 50.0), (50.0, 1000.0)] {
        let g = geom(hs, 0.01, d);
        for f in [50.0, 100.0, 160.0, 250.0] {
            let db = ground_effect_band_db(band(f), &g, RIGID, C);
            assert!((db - 6.02).abs() < 0.1, "hs {hs} d {d} f {f}: {db}");
        }
    }
    // Concrete (200 000 kPa s m^-2) behaves as rigid at low frequency.
    let db = ground_effect_band_db(band(100.0), &geom(100.0, 0.01, 200.0), CONCRETE, C);
    assert!((db - 6.02).abs() < 0.1, "{db}");
}

#[test]
fn pole_microphone_first_interference_dip_at_half_wavelength() {
    // Rigid ground, h_s = 10 m, h_r = 1.2 m: choose d so that R2 - R1 = lambda/2 at the
    // exact 1 kHz band centre, i.e. R2 - R1 = c / (2 f). The pure-tone level is a deep
    // minimum there (R1/R2 ~ 1: 1 - R1/R2 only), and the 1 kHz band is the lowest band
    // between 400 Hz and 2.5 kHz.
    let f_dip = band(1000.0).exact_mid_hz();
    let target = C / (2.0 * f_dip);
    let (hs, hr) = (10.0, 1.2);
    // Bisection on d: R2 - R1 decreases with d.
    let (mut lo, mut hi) = (0.0, 1000.0);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if geom(hs, hr, mid).path_difference_m() > target {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    let g = geom(hs, hr, 0.5 * (lo + hi));
    assert!((g.path_difference_m() - target).abs() < 1e-9);
    // Pure tone: minimum of a fine scan within 0.5 % of f_dip, and deep.
    let scan: Vec<(f64, f64)> = (0..2001)
        .map(|i| {
            let f = 500.0 + i as f64;
            (f, ground_effect_pure_tone_db(f, &g, RIGID, C))
        })
        .collect();
    let (f_min, l_min) = scan
        .iter()
        .copied()
        .fold((0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    assert!(
        (f_min - f_dip).abs() < 0.005 * f_dip,
        "dip at {f_min} Hz, expected {f_dip}"
    );
    let r1 = g.direct_path_m();
    let r2 = g.reflected_path_m();
    let analytic = 20.0 * (1.0 - r1 / r2).log10();
    assert!(
        (l_min - analytic).abs() < 0.5,
        "{l_min} vs analytic {analytic}"
    );
    // Bands: the one containing the dip is the minimum, and well below free field.
    let bands = [
        400.0, 500.0, 630.0, 800.0, 1000.0, 1250.0, 1600.0, 2000.0, 2500.0,
    ];
    let levels: Vec<f64> = bands
        .iter()
        .map(|&f| ground_effect_band_db(band(f), &g, RIGID, C))
        .collect();
    let k = levels
        .iter()
        .enumerate()
        .fold(0, |k, (i, l)| if *l < levels[k] { i } else { k });
    assert_eq!(bands[k], 1000.0, "{levels:?}");
    assert!(levels[k] < -10.0, "{levels:?}");
}

#[test]
fn grazing_over_grass_shows_the_ground_dip_and_low_frequency_gain() {
    // h_s = h_r = 1.5 m, d = 100 m over grass (200 kPa s m^-2): the classic ground effect of
    // Embleton, Piercy & Olson (J. Acoust. Soc. Am. 59, 1976, 267-277) and Attenborough et
    // al. (2007, ch. 2): near pressure doubling at low frequency (> +5 dB at 50 Hz), a broad
    // minimum below free field between 300 and 600 Hz (< -10 dB), and interference maxima
    // and minima above. Values computed: 50 Hz +5.8 dB, 400 Hz -14.4 dB, 500 Hz -14.9 dB.
    let g = geom(1.5, 1.5, 100.0);
    let grid = BandGrid::standard_50_to_10k();
    let levels: Vec<(f64, f64)> = grid
        .bands()
        .iter()
        .map(|b| (b.nominal_hz(), ground_effect_band_db(*b, &g, GRASS, C)))
        .collect();
    assert!(levels[0].1 > 5.0, "{levels:?}");
    let low: Vec<&(f64, f64)> = levels.iter().filter(|(f, _)| *f <= 1250.0).collect();
    let min = low
        .iter()
        .fold(&&(0.0, f64::INFINITY), |a, b| if b.1 < a.1 { b } else { a });
    assert!((300.0..=630.0).contains(&min.0), "minimum at {} Hz", min.0);
    assert!(min.1 < -10.0, "{}", min.1);
    // The same geometry over rigid ground has no such dip below 1 kHz (first rigid dip at
    // R2 - R1 = lambda/2, about 3.8 kHz here).
    for b in grid.bands().iter().filter(|b| b.nominal_hz() <= 1000.0) {
        assert!(ground_effect_band_db(*b, &g, RIGID, C) > 4.0);
    }
}

#[test]
fn ground_wave_decays_6_db_per_doubling_at_grazing_incidence() {
    // Source and receiver on an impedance plane (h_s = h_r = 0): Rp = -1, so 1 + Q = 2 F(w),
    // and at large numerical distance F ~ -1/(2 w^2) ∝ 1/R: the field falls as 1/R^2, an
    // extra 6.02 dB per doubling of distance (Attenborough et al. 2007, ch. 2; the
    // Sommerfeld ground wave). 1 kHz over grass, 1 km -> 2 km -> 4 km; tolerance 0.1 dB.
    let at = |d: f64| ground_effect_pure_tone_db(1000.0, &geom(0.0, 0.0, d), GRASS, C);
    for d in [1000.0, 2000.0] {
        let step = at(2.0 * d) - at(d);
        assert!((step + 6.02).abs() < 0.1, "{d}: {step}");
    }
    // Rigid ground, same geometry: Q = 1, exactly +6.02 dB at every distance.
    let rigid = ground_effect_pure_tone_db(1000.0, &geom(0.0, 0.0, 500.0), RIGID, C);
    assert!((rigid - 20.0 * 2f64.log10()).abs() < 1e-12);
}

#[test]
fn delany_bazley_in_cgs_and_si_forms_agree() {
    // Chessell's form (sigma in kPa s m^-2 = cgs) against the original Delany-Bazley fit
    // 1 + 0.0571 X^-0.754 + i 0.087 X^-0.732, X = rho0 f / sigma (sigma in Pa s m^-2),
    // rho0 = 1.2 kg m^-3 (e^{-i omega t}). Tolerance 1 % of each part over f/sigma 0.05..10.
    for (f, sigma) in [
        (50.0, 200.0),
        (500.0, 200.0),
        (1000.0, 100.0),
        (2000.0, 200.0),
    ] {
        let z = delany_bazley_normalised_impedance(f, sigma);
        let x = 1.2 * f / (sigma * 1e3);
        let re = 1.0 + 0.0571 * x.powf(-0.754);
        let im = 0.087 * x.powf(-0.732);
        assert!(
            (z.re - re).abs() < 0.01 * re,
            "{f} {sigma}: {} vs {re}",
            z.re
        );
        assert!(
            (z.im - im).abs() < 0.01 * im,
            "{f} {sigma}: {} vs {im}",
            z.im
        );
    }
}

#[test]
fn band_average_converges_to_the_brute_force_integral() {
    // SUB_BANDS sub-bands with an exact phase integral against a 4000-point midpoint rule
    // of the pure-tone energy ratio, over geometries from grazing to overhead, pole and
    // ground-board microphones, grass and rigid. Stated: < 0.05 dB wherever the band
    // level is above -20 dB (deep nulls are sensitive to any quadrature).
    let grid = BandGrid::standard_50_to_10k();
    let mut worst: f64 = 0.0;
    for &(hs, hr, d) in &[
        (1.5, 1.5, 100.0),
        (10.0, 1.2, 50.0),
        (150.0, 1.2, 0.0),
        (150.0, 1.2, 500.0),
        (50.0, 0.01, 800.0),
        (30.0, 1.2, 2000.0),
    ] {
        let g = geom(hs, hr, d);
        for sigma in [GRASS, RIGID] {
            let model = GroundBandModel::new(grid.bands(), sigma, C).unwrap();
            let mut fast = vec![0.0; grid.len()];
            model.spectrum_db(&g, &mut fast);
            for (b, l) in grid.bands().iter().zip(&fast) {
                let reference = brute_force_band_db(*b, &g, sigma, 4000);
                assert!((l - ground_effect_band_db(*b, &g, sigma, C)).abs() < 1e-12);
                if reference > -20.0 {
                    worst = worst.max((l - reference).abs());
                }
            }
        }
    }
    eprintln!("band average with {SUB_BANDS} sub-bands: worst error {worst:.4} dB");
    assert!(worst < 0.05, "{worst}");
}

/// The band average as defined, `F(w)` evaluated at every sub-band centre: the mean of
/// `1 + |q|² + 2 Re(q e^{ik_j ΔR}) sinc(π Δf ΔR / c)` over the [`SUB_BANDS`] sub-bands.
fn sub_band_definition_db(b: Band, g: &GroundGeometry, sigma: f64) -> f64 {
    use hemiprint::acoustics::ground::{
        delany_bazley_normalised_admittance, spherical_wave_reflection_coefficient,
    };
    use num_complex::Complex64;
    use std::f64::consts::PI;
    let (r1, r2, dr) = (
        g.direct_path_m(),
        g.reflected_path_m(),
        g.path_difference_m(),
    );
    let width = b.bandwidth_hz() / SUB_BANDS as f64;
    let x = PI * width / C * dr;
    let sinc = if x.abs() < 1e-8 { 1.0 } else { x.sin() / x };
    let mean = (0..SUB_BANDS)
        .map(|j| {
            let f = b.lower_edge_hz() + (j as f64 + 0.5) * width;
            let k = 2.0 * PI * f / C;
            let beta = delany_bazley_normalised_admittance(f, sigma);
            let q =
                spherical_wave_reflection_coefficient(k, r2, g.cos_incidence(), beta) * (r1 / r2);
            1.0 + q.norm_sqr() + 2.0 * (q * Complex64::from_polar(1.0, k * dr)).re * sinc
        })
        .sum::<f64>()
        / SUB_BANDS as f64;
    10.0 * mean.log10()
}

#[test]
fn taylor_expanded_boundary_loss_matches_the_sub_band_definition() {
    // The model takes the sub-bands' F(w) from a Taylor expansion about the band centre
    // where |w| <= 12 (module docs of GroundBandModel). Against F at every sub-band, over
    // soft to hard grounds, sources 30-600 m, microphones from ground boards to 10 m, and
    // overhead to 4 km grazing: stated < 0.002 dB wherever the band is above -20 dB.
    let grid = BandGrid::standard_50_to_10k();
    let mut worst: f64 = 0.0;
    for sigma in [20.0, 80.0, 200.0, 500.0, 2000.0, 20_000.0] {
        let model = GroundBandModel::new(grid.bands(), sigma, C).unwrap();
        let mut out = vec![0.0; grid.len()];
        for hs in [30.0, 70.0, 150.0, 300.0, 600.0] {
            for hr in [0.01, 1.2, 4.0, 10.0] {
                for d in [0.0, 50.0, 200.0, 500.0, 1500.0, 4000.0] {
                    let g = geom(hs, hr, d);
                    model.spectrum_db(&g, &mut out);
                    for (b, l) in grid.bands().iter().zip(&out) {
                        let want = sub_band_definition_db(*b, &g, sigma);
                        if want > -20.0 {
                            worst = worst.max((l - want).abs());
                        }
                    }
                }
            }
        }
    }
    eprintln!("Taylor-expanded F against F per sub-band: worst {worst:.5} dB");
    assert!(worst < 0.002, "{worst}");
}
