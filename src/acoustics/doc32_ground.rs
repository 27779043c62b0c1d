//! The ground effect of ECAC Doc 32 / the NORAH2 modelling guidance (EASA.2020.FC.06
//! SC01.D1.5d §A.4.3, Eq. 28-35): a point source over a locally reacting impedance plane,
//! the spherical reflection coefficient at the band's centre frequency and an analytic
//! in-band interference factor, with the speed of sound fixed at 346.1 m/s (Eq. 22).
//!
//! ```text
//!     ΔL_g = 10 lg {1 + (r1/r2)² |Q|² + 2 (r1/r2) |Q| I}                          (Eq. 29)
//!     I    = sinc(0.727 f ΔR / c) cos(6.325 f ΔR / c + ψ),   ψ = arg Q           (Eq. 30)
//!     Q    = R_p + (1 − R_p) F(d),   F(d) = 1 + i d √π w(d)                     (Eq. 31-33)
//!     R_p  = (Z cos ξ − 1)/(Z cos ξ + 1),   d = ½(1 + i) √(k r2) (1/Z + cos ξ)   (Eq. 32, 34)
//!     Z    = 1 + 0.0511 (f/σ)^−0.754 + i 0.0768 (f/σ)^−0.732,   σ in Pa s m⁻²     (Eq. 35)
//! ```
//!
//! `r1`, `r2` the direct and image paths, `ΔR = r2 − r1`, `cos ξ = (h_s + h_r)/r2`, `w` the
//! Faddeeva function; heights below 0.1 m are taken as 0.1 m (guidance §A.4.4). `0.727 f ΔR/c`
//! is `π B ΔR / c` with the one-third-octave bandwidth `B = 0.2316 f`, and `6.325 f` is
//! `2π` times the band's arithmetic centre `1.0067 f`: the interference term averaged over
//! the band for a flat spectrum. hemiprint's own `ground-reflection`
//! ([`super::ground`]) integrates the same field over the band instead, with the flight's
//! speed of sound and Chessell's form of the Delany-Bazley impedance (THEORY.md section 14).
//!
//! ```
//! use hemiprint::acoustics::doc32_ground::{DOC32_SPEED_OF_SOUND_M_S, doc32_ground_effect_db};
//! // Low frequency over hard ground, receiver low: the two waves add, close to +6 dB.
//! let g = doc32_ground_effect_db(50.0, 100.0, 0.1, 50.0, 20e6, DOC32_SPEED_OF_SOUND_M_S);
//! assert!((g - 6.0).abs() < 0.1);
//! ```

use super::faddeeva::faddeeva;
use num_complex::Complex64;
use std::f64::consts::PI;

/// The speed of sound of ECAC Doc 32 / the NORAH2 guidance, m/s (ICAO reference atmosphere,
/// guidance Eq. 22).
pub const DOC32_SPEED_OF_SOUND_M_S: f64 = 346.1;

/// Smallest source or receiver height of the guidance's ground term, m (§A.4.4).
pub const DOC32_MIN_HEIGHT_M: f64 = 0.1;

/// Normalised surface impedance `Z` of the guidance's Delany-Bazley model (Eq. 35), `σ` in
/// Pa s m⁻² (the `e^{-iωt}` sign: `Im Z > 0`).
pub fn doc32_normalised_impedance(frequency_hz: f64, flow_resistivity_pa_s_m2: f64) -> Complex64 {
    let x = frequency_hz / flow_resistivity_pa_s_m2;
    Complex64::new(1.0 + 0.0511 * x.powf(-0.754), 0.0768 * x.powf(-0.732))
}

/// `ΔL_g` in dB (positive louder than free field) at band centre `frequency_hz` for a
/// source `source_height_m` and a receiver `receiver_height_m` above the ground,
/// `horizontal_distance_m` apart, over a ground of flow resistivity `σ` (Pa s m⁻²), with
/// speed of sound `speed_of_sound_m_s` (Doc 32: [`DOC32_SPEED_OF_SOUND_M_S`]); `σ = ∞` is a
/// rigid ground (`Q = 1`); NaN for another non-finite input or `σ <= 0`.
pub fn doc32_ground_effect_db(
    frequency_hz: f64,
    source_height_m: f64,
    receiver_height_m: f64,
    horizontal_distance_m: f64,
    flow_resistivity_pa_s_m2: f64,
    speed_of_sound_m_s: f64,
) -> f64 {
    let inputs = [
        frequency_hz,
        source_height_m,
        receiver_height_m,
        horizontal_distance_m,
        flow_resistivity_pa_s_m2,
        speed_of_sound_m_s,
    ];
    let rigid = flow_resistivity_pa_s_m2 == f64::INFINITY;
    if inputs[..4]
        .iter()
        .chain(&inputs[5..])
        .any(|x| !x.is_finite())
        || flow_resistivity_pa_s_m2.is_nan()
        || flow_resistivity_pa_s_m2 <= 0.0
    {
        return f64::NAN;
    }
    let hs = source_height_m.max(DOC32_MIN_HEIGHT_M);
    let hr = receiver_height_m.max(DOC32_MIN_HEIGHT_M);
    let dp = horizontal_distance_m.abs();
    let r1 = dp.hypot(hs - hr);
    let r2 = dp.hypot(hs + hr);
    let dr = r2 - r1;
    let cos_xi = (hs + hr) / r2;
    let c = speed_of_sound_m_s;
    let k = 2.0 * PI * frequency_hz / c;
    let q = if rigid {
        Complex64::new(1.0, 0.0)
    } else {
        let z = doc32_normalised_impedance(frequency_hz, flow_resistivity_pa_s_m2);
        let rp = (z * cos_xi - 1.0) / (z * cos_xi + 1.0);
        let d = Complex64::new(0.5, 0.5) * (k * r2).sqrt() * (z.inv() + cos_xi);
        let f_loss = 1.0 + Complex64::i() * d * PI.sqrt() * faddeeva(d);
        rp + (1.0 - rp) * f_loss
    };
    let (q_mag, psi) = (q.norm(), q.arg());
    let a = 0.727 * frequency_hz * dr / c;
    let sinc = if a.abs() < 1e-12 { 1.0 } else { a.sin() / a };
    let interference = sinc * (6.325 * frequency_hz * dr / c + psi).cos();
    let ratio = r1 / r2;
    let arg = 1.0 + ratio * ratio * q_mag * q_mag + 2.0 * ratio * q_mag * interference;
    10.0 * arg.max(1e-15).log10()
}
