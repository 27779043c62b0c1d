//! The truth's acoustic shadow (`rays::shadow_*`, THEORY.md section 10 §5, "The truth's
//! shadow"): the residue-series field past the limiting ray, against the Airy-zero table,
//! analytic decay rates and closed-form limiting rays and radii.
//!
//! Run with `cargo test --release -p virtual-flight-test --test shadow`.

use hemiprint::constants::{GAS_CONSTANT_DRY_AIR_J_KG_K, HEAT_CAPACITY_RATIO_AIR};
use hemiprint::domain::{Atmosphere, Wind};
use nalgebra::{Vector2, Vector3};
use virtual_flight_test::rays::{
    AIRY_AI_PRIME_ZEROS, Medium, SHADOW_BOUNDARY_LOSS_DB, SHADOW_SATURATION_DB, airy_ai_prime,
    first_mode_decay_db_per_xi, limiting_range_m, shadow_attenuation_db,
    shadow_band_attenuation_db, shadow_diffraction_loss_db, shadow_radius_m,
};

/// Zeros `a_s'` of Ai'(−x): Abramowitz & Stegun (1964) Table 10.13, transcribed to 9
/// decimals (the first three agree with the 8 decimals printed in the SciPy
/// `special.ai_zeros` documentation: 1.01879297, 3.24819758, 4.82009921).
const TABLE_10_13: [f64; 5] = [
    1.018_792_972,
    3.248_197_582,
    4.820_099_211,
    6.163_307_356,
    7.372_177_255,
];

#[test]
fn airy_derivative_series_matches_tabulated_values() {
    // A&S Table 10.11: Ai'(0) = -0.25881 94038, Ai'(1) = -0.15914 74413.
    assert!((airy_ai_prime(0.0) + 0.258_819_403_8).abs() < 1e-10);
    assert!((airy_ai_prime(1.0) + 0.159_147_441_3).abs() < 1e-9);
}

#[test]
fn zeros_of_the_airy_derivative_match_abramowitz_stegun_table_10_13() {
    for (n, &a) in TABLE_10_13.iter().enumerate() {
        // Bisect Ai'(−x) on a bracket of ±0.05 around the table value.
        let (mut lo, mut hi) = (a - 0.05, a + 0.05);
        let f = |x: f64| airy_ai_prime(-x);
        assert!(f(lo) * f(hi) < 0.0, "zero {} not bracketed", n + 1);
        for _ in 0..60 {
            let mid = 0.5 * (lo + hi);
            if f(lo) * f(mid) <= 0.0 {
                hi = mid
            } else {
                lo = mid
            }
        }
        let zero = 0.5 * (lo + hi);
        assert!(
            (zero - a).abs() < 2e-9,
            "a'_{}: series {zero}, table {a}",
            n + 1
        );
        assert!((AIRY_AI_PRIME_ZEROS[n] - a).abs() < 1e-12);
    }
}

#[test]
fn attenuation_at_the_boundary_is_the_half_amplitude_with_scattering() {
    // A(0) = −10 lg(1/4 + 10^(−A_sat/10)): 6.02 dB diffraction, less the scattered floor.
    let expected = -10.0 * (0.25 + 10f64.powf(-SHADOW_SATURATION_DB / 10.0)).log10();
    let a0 = shadow_attenuation_db(0.0);
    assert!((a0 - expected).abs() < 1e-12, "{a0} vs {expected}");
    assert!(a0 > 0.0 && a0 <= 6.03, "{a0}");
    assert!((SHADOW_BOUNDARY_LOSS_DB - 20.0 * 2f64.log10()).abs() < 1e-12);
    assert!(shadow_diffraction_loss_db(0.0).abs() < 1e-12);
    // Lit side (negative depth) is clamped to the boundary.
    assert_eq!(shadow_attenuation_db(-1.0), a0);
}

#[test]
fn attenuation_is_non_decreasing_and_saturates() {
    let mut prev = f64::NEG_INFINITY;
    for i in 0..=40_000 {
        let xi = i as f64 * 1e-3;
        let a = shadow_attenuation_db(xi);
        assert!(a >= prev - 1e-12, "decreases at xi = {xi}: {prev} -> {a}");
        assert!(a <= SHADOW_SATURATION_DB + 1e-12);
        prev = a;
    }
    assert!((shadow_attenuation_db(40.0) - SHADOW_SATURATION_DB).abs() < 1e-6);
    assert_eq!(shadow_attenuation_db(f64::NAN), SHADOW_SATURATION_DB);
}

#[test]
fn deep_in_the_shadow_the_first_mode_decay_rate_holds() {
    // Im τ_1 = (√3/2) a_1', in nepers per unit ξ, times 20 lg e.
    let analytic = 20.0 / std::f64::consts::LN_10 * 3f64.sqrt() / 2.0 * TABLE_10_13[0];
    assert!((first_mode_decay_db_per_xi() - analytic).abs() < 1e-12);
    let (x1, x2) = (8.0, 10.0);
    let rate = (shadow_diffraction_loss_db(x2) - shadow_diffraction_loss_db(x1)) / (x2 - x1);
    assert!(
        (rate - analytic).abs() < 1e-4,
        "{rate} vs {analytic} dB per unit xi"
    );
    // Near the boundary the higher modes make it steeper.
    let early = shadow_diffraction_loss_db(0.1) / 0.1;
    assert!(early > 1.2 * analytic, "{early}");
}

fn still(lapse: f64) -> Medium {
    Medium::still_air(lapse)
}

/// Still air with a constant lapse rate: `c² = γ R T(z)` is linear in `z`, and the
/// limiting ray (grazing the receiver height, `p = 1/c_r`) lands at
/// `x_lim = c_r² (π/2 − F(c_s/c_r)) / |m|`, `F(u) = asin u − u √(1 − u²)`, `m = γ R dT/dz`.
#[test]
fn limiting_range_matches_the_closed_form_of_a_linear_c_squared_profile() {
    let m = still(-0.0065);
    let (zs, zr) = (150.0, 1.2);
    let (cs, cr) = (m.sound_speed_m_s(zs), m.sound_speed_m_s(zr));
    let slope = HEAT_CAPACITY_RATIO_AIR * GAS_CONSTANT_DRY_AIR_J_KG_K * -0.0065;
    let f = |u: f64| u.asin() - u * (1.0 - u * u).sqrt();
    let x_lim = cr * cr * (std::f64::consts::FRAC_PI_2 - f(cs / cr)) / slope.abs();
    let src = Vector3::new(0.0, 0.0, zs);
    let rcv = Vector3::new(-0.6 * 9000.0, -0.8 * 9000.0, zr);
    let got = limiting_range_m(&m, &src, &rcv).expect("a limiting ray");
    assert!((got - x_lim).abs() < 0.5, "{got} vs {x_lim}");
}

/// Still air, constant lapse: `c = √(γ R T)`, `dc/dz = γ R (dT/dz) / (2c)`, so the radius is
/// `R = c_0 / |dc/dz| = 2 c_0² / (γ R |dT/dz|)` (≈ 88 km), whatever the frequency.
#[test]
fn shadow_radius_of_a_still_lapse_atmosphere_is_its_sound_speed_curvature() {
    let m = still(-0.0065);
    let c0 = m.sound_speed_m_s(0.0);
    let expected = 2.0 * c0 * c0 / (HEAT_CAPACITY_RATIO_AIR * GAS_CONSTANT_DRY_AIR_J_KG_K * 0.0065);
    for f in [50.0, 1000.0, 10_000.0] {
        let r = shadow_radius_m(&m, &Vector2::new(1.0, 0.0), 1.2, f).unwrap();
        assert!(
            (r / expected - 1.0).abs() < 1e-3,
            "{f} Hz: {r} vs {expected}"
        );
    }
    // Warming with height (inversion): no upward refraction, no radius.
    assert!(shadow_radius_m(&still(0.01), &Vector2::new(1.0, 0.0), 1.2, 1000.0).is_none());
}

/// The hidden wind-refraction campaign's wind (12 m/s at 10 m from the north, shear 0.35,
/// ISA lapse), 150 m source, receiver upwind: the attenuation grows with frequency and with
/// depth, from the boundary value, and the radius is local (smaller at high frequency,
/// whose mode hugs the ground where the power-law shear is strongest).
#[test]
fn upwind_shadow_attenuation_grows_with_frequency_and_depth() {
    let m = Medium {
        atmosphere: Atmosphere::default(),
        wind: Wind {
            speed_m_s: 12.0,
            from_deg: 0.0,
            reference_height_m: 10.0,
            shear_exponent: 0.35,
        },
    };
    let src = Vector3::new(0.0, 0.0, 150.0);
    let north = Vector2::new(0.0, 1.0);
    let up_at = |y: f64| Vector3::new(0.0, y, 1.2);
    let r_lim = limiting_range_m(&m, &src, &up_at(2000.0)).expect("upwind boundary");
    assert!(r_lim > 300.0 && r_lim < 700.0, "{r_lim}");
    let (r50, r1k) = (
        shadow_radius_m(&m, &north, 1.2, 50.0).unwrap(),
        shadow_radius_m(&m, &north, 1.2, 1000.0).unwrap(),
    );
    eprintln!("radius 50 Hz {r50:.1} m, 1 kHz {r1k:.1} m; limiting range {r_lim:.1} m");
    assert!(r1k < r50, "{r1k} vs {r50}");
    let freqs: Vec<f64> = (0..=23)
        .map(|i| 50.0 * 10f64.powf(i as f64 / 10.0))
        .collect();
    let mut prev_depth = vec![0.0; freqs.len()];
    for depth in [0.0, 10.0, 50.0, 120.0, 400.0] {
        let a = shadow_band_attenuation_db(&m, &src, &up_at(r_lim + depth), &freqs);
        eprintln!(
            "depth {depth:5.0} m: 50 Hz {:.2}, 1 kHz {:.2}, 10 kHz {:.2} dB",
            a[0], a[13], a[23]
        );
        for w in a.windows(2) {
            assert!(w[1] >= w[0] - 1e-9, "not growing with frequency: {a:?}");
        }
        for (x, p) in a.iter().zip(&prev_depth) {
            assert!(*x >= p - 1e-9 && *x <= SHADOW_SATURATION_DB + 1e-9);
        }
        if depth == 0.0 {
            assert!(
                a.iter()
                    .all(|x| (x - shadow_attenuation_db(0.0)).abs() < 0.05)
            );
        }
        prev_depth = a;
    }
}
