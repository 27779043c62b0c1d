//! From a periodic pressure time history to rotor harmonics and one-third-octave band levels.
//!
//! For one revolution sampled at `N` uniform times, the complex Fourier coefficients of the
//! shaft harmonics are `c_n = (1/N) Σ_j p_j e^{−2πi jn/N}` (radix-2 FFT, Cooley & Tukey 1965).
//! Blade `k` of a rotor with identical blades leads blade 0 by `δ_k` in azimuth, so its
//! signal is blade 0's advanced by `δ_k/Ω` and `c_n^{rotor} = c_n^{(0)} Σ_k e^{i n δ_k}`
//! (evenly spaced blades keep only the multiples of the blade passage frequency).
//! Harmonic `n ≥ 1` has mean-square pressure `2 |c_n|²` at `f_n = n Ω/2π`; a band's level is
//! `10 lg(Σ 2|c_n|² / p_ref²)` over the harmonics inside its IEC 61260-1 edges
//! `[f_1, f_2)` (ideal band filters).

use hemiprint::acoustics::bands::BandGrid;
use hemiprint::constants::REFERENCE_PRESSURE_PA;
use num_complex::Complex64;
use std::f64::consts::PI;

/// Level assigned to a band with no energy, dB (a floor far below any audible level).
pub const EMPTY_BAND_LEVEL_DB: f64 = -100.0;

/// In-place iterative radix-2 FFT, `X_n = Σ_j x_j e^{−2πi jn/N}`. `data.len()` must be a
/// power of two (callers guarantee it).
pub fn fft_in_place(data: &mut [Complex64]) {
    let n = data.len();
    if n <= 1 {
        return;
    }
    let mut j = 0usize;
    for i in 1..n {
        let mut bit = n >> 1;
        while j & bit != 0 {
            j ^= bit;
            bit >>= 1;
        }
        j |= bit;
        if i < j {
            data.swap(i, j);
        }
    }
    let mut len = 2;
    while len <= n {
        let ang = -2.0 * PI / len as f64;
        let wl = Complex64::new(ang.cos(), ang.sin());
        for start in (0..n).step_by(len) {
            let mut w = Complex64::new(1.0, 0.0);
            for k in 0..len / 2 {
                let u = data[start + k];
                let v = data[start + k + len / 2] * w;
                data[start + k] = u + v;
                data[start + k + len / 2] = u - v;
                w *= wl;
            }
        }
        len <<= 1;
    }
}

/// Fourier coefficients `c_n`, `n = 0..N/2`, of two real periodic signals of equal length
/// (one complex FFT for both).
pub fn harmonic_coefficients_pair(a: &[f64], b: &[f64]) -> (Vec<Complex64>, Vec<Complex64>) {
    let n = a.len();
    let mut z: Vec<Complex64> = a
        .iter()
        .zip(b)
        .map(|(&x, &y)| Complex64::new(x, y))
        .collect();
    fft_in_place(&mut z);
    let half = n / 2;
    let mut ca = Vec::with_capacity(half + 1);
    let mut cb = Vec::with_capacity(half + 1);
    for k in 0..=half {
        let zk = z[k % n];
        let zc = z[(n - k) % n].conj();
        ca.push((zk + zc) * (0.5 / n as f64));
        cb.push((zk - zc) * Complex64::new(0.0, -0.5 / n as f64));
    }
    (ca, cb)
}

/// Rotor coefficients from blade-0 coefficients: `c_n Σ_k e^{i n δ_k}`.
pub fn rotor_coefficients(blade0: &[Complex64], blade_offsets_rad: &[f64]) -> Vec<Complex64> {
    blade0
        .iter()
        .enumerate()
        .map(|(n, c)| {
            let s: Complex64 = blade_offsets_rad
                .iter()
                .map(|d| Complex64::from_polar(1.0, n as f64 * d))
                .sum();
            c * s
        })
        .collect()
}

/// Mean-square pressure of harmonic `n ≥ 1`, `2|c_n|²`, Pa².
pub fn harmonic_mean_square_pa2(c: Complex64) -> f64 {
    2.0 * c.norm_sqr()
}

/// Mean-square pressure per band of harmonics `c_n` at `f_n = n f_shaft` (n ≥ 1), Pa².
pub fn band_mean_square_pa2(
    coefficients: &[Complex64],
    shaft_hz: f64,
    grid: &BandGrid,
) -> Vec<f64> {
    let mut out = vec![0.0; grid.len()];
    let edges: Vec<(f64, f64)> = grid
        .bands()
        .iter()
        .map(|b| (b.lower_edge_hz(), b.upper_edge_hz()))
        .collect();
    for (n, c) in coefficients.iter().enumerate().skip(1) {
        let f = n as f64 * shaft_hz;
        if let Some(pos) = edges.iter().position(|&(lo, hi)| f >= lo && f < hi) {
            out[pos] += harmonic_mean_square_pa2(*c);
        }
    }
    out
}

/// Level `10 lg(p²/p_ref²)` of a mean-square pressure, dB re 20 µPa
/// ([`EMPTY_BAND_LEVEL_DB`] for zero).
pub fn level_db(mean_square_pa2: f64) -> f64 {
    if mean_square_pa2 > 0.0 && mean_square_pa2.is_finite() {
        (10.0 * (mean_square_pa2 / (REFERENCE_PRESSURE_PA * REFERENCE_PRESSURE_PA)).log10())
            .max(EMPTY_BAND_LEVEL_DB)
    } else {
        EMPTY_BAND_LEVEL_DB
    }
}

/// Mean-square pressure of a level, Pa² (0 at or below [`EMPTY_BAND_LEVEL_DB`]).
pub fn mean_square_pa2(level_db: f64) -> f64 {
    if level_db <= EMPTY_BAND_LEVEL_DB {
        0.0
    } else {
        REFERENCE_PRESSURE_PA * REFERENCE_PRESSURE_PA * 10f64.powf(level_db / 10.0)
    }
}

/// Energetic sum of levels, dB.
pub fn sum_levels_db(levels_db: &[f64]) -> f64 {
    level_db(levels_db.iter().map(|&l| mean_square_pa2(l)).sum())
}

#[cfg(test)]
mod tests {
    use super::*;
    use hemiprint::acoustics::bands::Band;

    #[test]
    fn fft_recovers_a_cosine_and_parseval() {
        let n = 64;
        let a: Vec<f64> = (0..n)
            .map(|j| 3.0 * (2.0 * PI * 5.0 * j as f64 / n as f64 + 0.3).cos())
            .collect();
        let b: Vec<f64> = (0..n)
            .map(|j| (2.0 * PI * 7.0 * j as f64 / n as f64).sin())
            .collect();
        let (ca, cb) = harmonic_coefficients_pair(&a, &b);
        assert!((ca[5].norm() - 1.5).abs() < 1e-12 && (ca[5].arg() - 0.3).abs() < 1e-12);
        assert!((cb[7].norm() - 0.5).abs() < 1e-12);
        // Parseval: mean square 4.5 = 2|c_5|².
        assert!((harmonic_mean_square_pa2(ca[5]) - 4.5).abs() < 1e-12);
        assert!(
            ca.iter()
                .enumerate()
                .all(|(k, c)| k == 5 || c.norm() < 1e-12)
        );
    }

    #[test]
    fn even_blades_keep_bpf_multiples() {
        let c = vec![Complex64::new(1.0, 0.0); 9];
        let offs: Vec<f64> = (0..4).map(|k| 2.0 * PI * k as f64 / 4.0).collect();
        let r = rotor_coefficients(&c, &offs);
        for (n, v) in r.iter().enumerate() {
            let expect = if n % 4 == 0 { 4.0 } else { 0.0 };
            assert!((v.norm() - expect).abs() < 1e-12);
        }
    }

    #[test]
    fn a_94_db_tone_in_its_band() {
        // 1 Pa rms = 93.98 dB re 20 µPa, at 1000 Hz (shaft 10 Hz, n = 100).
        let mut c = vec![Complex64::new(0.0, 0.0); 200];
        c[100] = Complex64::new(1.0 / 2f64.sqrt(), 0.0);
        let grid = BandGrid::contiguous(
            Band::from_nominal_hz(800.0).unwrap(),
            Band::from_nominal_hz(1250.0).unwrap(),
        );
        let ms = band_mean_square_pa2(&c, 10.0, &grid);
        assert!((level_db(ms[1]) - 93.979).abs() < 1e-3);
        assert_eq!(level_db(ms[0]), EMPTY_BAND_LEVEL_DB);
    }
}
