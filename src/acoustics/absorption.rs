//! Atmospheric absorption of sound per ISO 9613-1:1993.
//!
//! The pure-tone attenuation coefficient `α` (dB/m) follows from the relaxation frequencies
//! of oxygen and nitrogen (Eqs. 3–4) and Eq. (5); the molar concentration of water vapour
//! `h` from relative humidity through the saturation vapour pressure (Annex B, Eqs. B.1–B.3).
//!
//! **Band value.** [`band_absorption_db_per_m`] gives, per one-third-octave band, the
//! pure-tone coefficient at the band's *exact* mid-band frequency (IEC 61260-1 base-10
//! `f_m`), the approximation that ISO 9613-1:1993 8.2.1 allows for one-third-octave bands
//! within its stated limits (band attenuation small enough that the spectral slope within
//! the band does not matter). The error of this choice against the energy average of a
//! spectrum flat in energy per Hz over the band, [`band_attenuation_flat_spectrum_db`],
//! is quantified in `tests/acoustics/absorption.rs` at band attenuations of exactly 5, 10 and
//! 20 dB in every band from 50 Hz to 10 kHz, −10..35 °C and 10..100 % relative humidity
//! (where the attenuation is reached within 10 km): at most 0.04 dB up to 10 dB of band
//! attenuation and 0.37 dB at 20 dB (10 kHz, 15 °C / 100 %). The error grows with the
//! attenuation and with the variation of `α(f)` across the band: at large attenuation the
//! least-attenuated lower part of the band dominates the energy and the mid-band value
//! overestimates the attenuation, so a band 20 dB down is predicted up to 0.37 dB too low.
//! Such a band is 20 dB below its own source level while the bands that carry LA are not. The Annex D
//! spectrum-integrated form is not implemented.
//!
//! ```
//! use hemiprint::acoustics::absorption::absorption_coefficient_db_per_m;
//! // ISO 9613-1:1993 Table 1: 20 °C, 70 %, 1 kHz: 4.98 dB/km.
//! let a = absorption_coefficient_db_per_m(1000.0, 293.15, 70.0, 101.325);
//! assert!((a * 1e3 - 4.98).abs() < 0.005);
//! ```
//!
//! Reference: ISO 9613-1:1993, *Acoustics — Attenuation of sound during propagation
//! outdoors — Part 1: Calculation of the absorption of sound by the atmosphere*, clauses 6
//! and 8, Annex B.

use super::bands::{Band, BandGrid};
use crate::constants::{
    REFERENCE_PRESSURE_KPA, REFERENCE_TEMPERATURE_K, TRIPLE_POINT_TEMPERATURE_K,
};
use crate::domain::atmosphere::Atmosphere;

/// Ratio `p_sat / p_r` of the saturation vapour pressure over water to the reference
/// pressure at temperature `T` (K): `p_sat/p_r = 10^C`,
/// `C = -6.8346 (T01/T)^1.261 + 4.6151` (ISO 9613-1:1993, Annex B, Eqs. B.2–B.3).
pub fn saturation_vapour_pressure_ratio(temperature_k: f64) -> f64 {
    let c = -6.8346 * (TRIPLE_POINT_TEMPERATURE_K / temperature_k).powf(1.261) + 4.6151;
    10f64.powf(c)
}

/// Molar concentration of water vapour `h` in percent from relative humidity `h_r` (%):
/// `h = h_r (p_sat/p_r) / (p_a/p_r)` (ISO 9613-1:1993, Annex B, Eq. B.1).
pub fn molar_concentration_water_vapour_pct(
    temperature_k: f64,
    relative_humidity_pct: f64,
    pressure_kpa: f64,
) -> f64 {
    relative_humidity_pct * saturation_vapour_pressure_ratio(temperature_k)
        / (pressure_kpa / REFERENCE_PRESSURE_KPA)
}

/// Oxygen relaxation frequency `f_rO` in Hz:
/// `f_rO = (p_a/p_r) [24 + 4.04e4 h (0.02 + h) / (0.391 + h)]`, `h` in % (ISO 9613-1:1993,
/// Eq. 3).
pub fn relaxation_frequency_oxygen_hz(pressure_kpa: f64, water_vapour_pct: f64) -> f64 {
    let h = water_vapour_pct;
    pressure_kpa / REFERENCE_PRESSURE_KPA * (24.0 + 4.04e4 * h * (0.02 + h) / (0.391 + h))
}

/// Nitrogen relaxation frequency `f_rN` in Hz:
/// `f_rN = (p_a/p_r) (T/T0)^{-1/2} [9 + 280 h exp{-4.170 [(T/T0)^{-1/3} - 1]}]`
/// (ISO 9613-1:1993, Eq. 4).
pub fn relaxation_frequency_nitrogen_hz(
    temperature_k: f64,
    pressure_kpa: f64,
    water_vapour_pct: f64,
) -> f64 {
    let tr = temperature_k / REFERENCE_TEMPERATURE_K;
    pressure_kpa / REFERENCE_PRESSURE_KPA
        * tr.powf(-0.5)
        * (9.0 + 280.0 * water_vapour_pct * (-4.170 * (tr.powf(-1.0 / 3.0) - 1.0)).exp())
}

/// Pure-tone atmospheric-absorption attenuation coefficient `α` in dB/m (ISO 9613-1:1993,
/// Eq. 5):
///
/// `α = 8.686 f² { 1.84e-11 (p_a/p_r)^{-1} (T/T0)^{1/2} + (T/T0)^{-5/2} [0.01275 e^{-2239.1/T}
/// / (f_rO + f²/f_rO) + 0.1068 e^{-3352.0/T} / (f_rN + f²/f_rN)] }`
///
/// for frequency `f` (Hz), temperature `T` (K), relative humidity (%) and pressure `p_a`
/// (kPa). The standard states its accuracy (±10 %) for 50 Hz–10 kHz, −20 °C to +50 °C,
/// 10 %–100 % relative humidity and pressures below 200 kPa; outside that range the
/// formula is evaluated all the same. Non-physical inputs (NaN, non-positive temperature or
/// pressure) give NaN.
pub fn absorption_coefficient_db_per_m(
    frequency_hz: f64,
    temperature_k: f64,
    relative_humidity_pct: f64,
    pressure_kpa: f64,
) -> f64 {
    if !(temperature_k > 0.0 && pressure_kpa > 0.0 && relative_humidity_pct >= 0.0) {
        return f64::NAN;
    }
    let h =
        molar_concentration_water_vapour_pct(temperature_k, relative_humidity_pct, pressure_kpa);
    let fro = relaxation_frequency_oxygen_hz(pressure_kpa, h);
    let frn = relaxation_frequency_nitrogen_hz(temperature_k, pressure_kpa, h);
    let tr = temperature_k / REFERENCE_TEMPERATURE_K;
    let f2 = frequency_hz * frequency_hz;
    let classical = 1.84e-11 * (REFERENCE_PRESSURE_KPA / pressure_kpa) * tr.sqrt();
    let vibrational = tr.powf(-2.5)
        * (0.01275 * (-2239.1 / temperature_k).exp() / (fro + f2 / fro)
            + 0.1068 * (-3352.0 / temperature_k).exp() / (frn + f2 / frn));
    8.686 * f2 * (classical + vibrational)
}

/// One absorption coefficient (dB/m) per band of `grid`: the pure-tone coefficient at the
/// band's exact mid-band frequency for the ground atmosphere `atmosphere` (ISO 9613-1:1993,
/// 8.2.1 approximation; see module docs for its error). Computed once per flight; the
/// attenuation of a path of length `r` is `α_b r`.
pub fn band_absorption_db_per_m(grid: &BandGrid, atmosphere: &Atmosphere) -> Vec<f64> {
    grid.bands()
        .iter()
        .map(|b| {
            absorption_coefficient_db_per_m(
                b.exact_mid_hz(),
                atmosphere.temperature_k(),
                atmosphere.relative_humidity_pct,
                atmosphere.pressure_kpa,
            )
        })
        .collect()
}

/// Attenuation in dB over `distance_m` of a one-third-octave band whose spectrum is flat in
/// energy per Hz: `-10 lg [ (1/Δf) ∫_{f1}^{f2} 10^{-α(f) r / 10} df ]`, by the midpoint rule
/// with 64 sub-frequencies. A reference for the error of the mid-band approximation, not
/// the hot-loop form.
pub fn band_attenuation_flat_spectrum_db(
    band: Band,
    atmosphere: &Atmosphere,
    distance_m: f64,
) -> f64 {
    const N: usize = 64;
    let f1 = band.lower_edge_hz();
    let df = band.bandwidth_hz() / N as f64;
    let mean: f64 = (0..N)
        .map(|j| {
            let f = f1 + (j as f64 + 0.5) * df;
            let a = absorption_coefficient_db_per_m(
                f,
                atmosphere.temperature_k(),
                atmosphere.relative_humidity_pct,
                atmosphere.pressure_kpa,
            );
            10f64.powf(-a * distance_m / 10.0)
        })
        .sum::<f64>()
        / N as f64;
    -10.0 * mean.log10()
}
