//! Independent references used by the source tests (not the code under test).

use std::f64::consts::PI;

/// Bessel function of the first kind `J_n(z)` from Bessel's integral
/// `J_n(z) = (1/2π) ∫_0^{2π} cos(nτ − z sin τ) dτ`, trapezoid rule on the periodic integrand
/// (spectrally accurate; DLMF 10.9.2).
pub fn bessel_j(n: i32, z: f64) -> f64 {
    let m = 4096;
    let h = 2.0 * PI / m as f64;
    (0..m)
        .map(|k| {
            let t = k as f64 * h;
            (n as f64 * t - z * t.sin()).cos()
        })
        .sum::<f64>()
        / m as f64
}

/// A-weighting of IEC 61672-1:2013, Annex E closed form (E.6): `A(f) = 20 lg(R_A(f)) + 2.00`.
pub fn a_weighting_db(f: f64) -> f64 {
    let f2 = f * f;
    let (f1, f2c, f3, f4) = (20.598997, 107.65265, 737.86223, 12194.217);
    let ra = f4 * f4 * f2 * f2
        / ((f2 + f1 * f1) * ((f2 + f2c * f2c) * (f2 + f3 * f3)).sqrt() * (f2 + f4 * f4));
    20.0 * ra.log10() + 2.0
}

#[test]
fn bessel_and_a_weighting_reference_values() {
    // DLMF / Abramowitz & Stegun Table 9.1: J_0(1) = 0.7651976866, J_1(2) = 0.5767248078,
    // J_4(5) = 0.3912323605.
    assert!((bessel_j(0, 1.0) - 0.765_197_686_6).abs() < 1e-9);
    assert!((bessel_j(1, 2.0) - 0.576_724_807_8).abs() < 1e-9);
    assert!((bessel_j(4, 5.0) - 0.391_232_360_5).abs() < 1e-9);
    // IEC 61672-1:2013 Table 3: A(1 kHz) = 0.0 dB, A(100 Hz) = -19.1 dB, A(63 Hz) = -26.2 dB.
    assert!(a_weighting_db(1000.0).abs() < 0.01);
    assert!((a_weighting_db(100.0) + 19.1).abs() < 0.06);
    assert!((a_weighting_db(63.0957) + 26.2).abs() < 0.06);
}
