//! Main-rotor broadband ("vortex") noise from the semi-empirical scaling of Schlegel, King &
//! Mull (1966), *Helicopter Rotor Noise Generation and Propagation*, USAAVLABS TR 66-4, as
//! reproduced by Marte & Kurtz (1970), JPL TR 32-1462, and by Pegg (1979), NASA TM-80200.
//!
//! Overall level at 300 ft (91.44 m), imperial units as in the source:
//!
//! `OASPL_300 = 10 lg(k A_b V_0.7⁶ / 10⁻¹⁶) + 20 lg(C̄_L / 0.4)`, `k = 3.8 × 10⁻²⁷ s⁶ ft⁻⁴`,
//!
//! with `A_b = N_b c R` the blade area (ft²), `V_0.7 = 0.7 Ω R` (ft/s) and
//! `C̄_L = 6 C_T/σ` the mean blade lift coefficient. The level falls as spherical spreading,
//! `−20 lg(r / 300 ft)`. Peak frequency `f_p = St V_0.7 / h` with `St = 0.28` and the projected
//! thickness `h = t cos α + c sin α` (`t` section thickness at 0.7 R, `α = C̄_L / 2π`).
//! Octave-band levels relative to the OASPL at `f/f_p = 1/2, 1, 2, 4, 8, 16`:
//! `−7.92, −4.17, −8.33, −8.75, −12.92, −13.33` dB (Schlegel et al.'s spectrum shape).
//!
//! Departures, stated: a one-third-octave band gets the octave level interpolated linearly in
//! `log f` at its mid frequency minus `10 lg 3`; below `f_p/2` the level falls 3.75 dB per octave
//! (the slope between `f_p/2` and `f_p`), above `16 f_p` by 6 dB per octave (an assumption: the
//! source tabulates nothing there); the radiation is taken as omnidirectional, as the scaling
//! carries no directivity. The constant `k` and the shape are quoted from the secondary sources
//! above, not re-derived.

use hemiprint::acoustics::bands::BandGrid;
use hemiprint::source::RotorGeometry;

/// `k` of Schlegel et al. in s⁶ ft⁻⁴ (imperial).
pub const SCHLEGEL_K: f64 = 3.8e-27;
/// Strouhal number of the peak frequency.
pub const SCHLEGEL_STROUHAL: f64 = 0.28;
/// Reference distance of the scaling, m (300 ft).
pub const SCHLEGEL_REFERENCE_DISTANCE_M: f64 = 91.44;
/// Octave-band shape: `(f/f_p, level relative to OASPL in dB)`.
pub const SCHLEGEL_OCTAVE_SHAPE: [(f64, f64); 6] = [
    (0.5, -7.92),
    (1.0, -4.17),
    (2.0, -8.33),
    (4.0, -8.75),
    (8.0, -12.92),
    (16.0, -13.33),
];

const FT_PER_M: f64 = 1.0 / 0.3048;

/// Overall vortex-noise level at 300 ft, dB (Schlegel et al. 1966).
pub fn schlegel_oaspl_300ft_db(rotor: &RotorGeometry, thrust_coefficient: f64) -> f64 {
    let blade_area_ft2 = rotor.blades as f64 * rotor.chord_m * rotor.radius_m * FT_PER_M * FT_PER_M;
    let v07_ft_s = 0.7 * rotor.tip_speed_m_s() * FT_PER_M;
    let cl = mean_lift_coefficient(rotor, thrust_coefficient).max(1e-6);
    10.0 * (SCHLEGEL_K * blade_area_ft2 * v07_ft_s.powi(6) / 1e-16).log10()
        + 20.0 * (cl / 0.4).log10()
}

/// Mean blade lift coefficient `C̄_L = 6 C_T / σ` (the classical blade-loading relation for
/// uniform inflow and constant chord, e.g. Leishman 2006, Ch. 3).
pub fn mean_lift_coefficient(rotor: &RotorGeometry, thrust_coefficient: f64) -> f64 {
    6.0 * thrust_coefficient / rotor.solidity()
}

/// Peak frequency `f_p = 0.28 V_0.7 / (t cos α + c sin α)`, Hz.
pub fn schlegel_peak_frequency_hz(rotor: &RotorGeometry, thrust_coefficient: f64) -> f64 {
    let r = rotor.root_cutout_fraction;
    let f07 = ((0.7 - r) / (1.0 - r)).clamp(0.0, 1.0);
    let tc =
        rotor.thickness_ratio_root + (rotor.thickness_ratio_tip - rotor.thickness_ratio_root) * f07;
    let alpha = mean_lift_coefficient(rotor, thrust_coefficient) / std::f64::consts::TAU;
    let h = tc * rotor.chord_m * alpha.cos() + rotor.chord_m * alpha.sin().abs();
    SCHLEGEL_STROUHAL * 0.7 * rotor.tip_speed_m_s() / h
}

/// Octave-band level relative to the OASPL at frequency ratio `f/f_p`, dB (shape of the
/// module documentation with its stated extrapolations).
pub fn relative_octave_level_db(frequency_ratio: f64) -> f64 {
    let x = frequency_ratio.max(1e-12).log2();
    let pts: Vec<(f64, f64)> = SCHLEGEL_OCTAVE_SHAPE
        .iter()
        .map(|&(f, l)| (f.log2(), l))
        .collect();
    let (x0, l0) = pts[0];
    let (xn, ln) = pts[pts.len() - 1];
    if x <= x0 {
        let slope = pts[1].1 - pts[0].1; // dB per octave between f_p/2 and f_p
        return l0 - slope * (x0 - x);
    }
    if x >= xn {
        return ln - 6.0 * (x - xn);
    }
    for w in pts.windows(2) {
        if x <= w[1].0 {
            let f = (x - w[0].0) / (w[1].0 - w[0].0);
            return w[0].1 + f * (w[1].1 - w[0].1);
        }
    }
    ln
}

/// One-third-octave band levels of the main-rotor broadband noise at `distance_m`, dB re
/// 20 µPa (omnidirectional).
pub fn broadband_band_levels_db(
    rotor: &RotorGeometry,
    thrust_coefficient: f64,
    distance_m: f64,
    grid: &BandGrid,
) -> Vec<f64> {
    let oaspl = schlegel_oaspl_300ft_db(rotor, thrust_coefficient)
        - 20.0 * (distance_m / SCHLEGEL_REFERENCE_DISTANCE_M).log10();
    let fp = schlegel_peak_frequency_hz(rotor, thrust_coefficient);
    grid.bands()
        .iter()
        .map(|b| oaspl + relative_octave_level_db(b.exact_mid_hz() / fp) - 10.0 * 3f64.log10())
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use hemiprint::domain::Helicopter;

    #[test]
    fn schlegel_by_hand_for_the_ec135() {
        // A_b = 4 · 0.288 · 5.1 = 5.875 m² = 63.24 ft²; V_0.7 = 147.66 m/s = 484.4 ft/s;
        // 10 lg(3.8e-27 · 63.24 · 484.4⁶ / 1e-16) = 74.9 dB; C_T = 0.006 → C̄_L = 0.5007,
        // +1.95 dB.
        let rotor = RotorGeometry::main_rotor(&Helicopter::ec135_like());
        let l = schlegel_oaspl_300ft_db(&rotor, 0.006);
        let v: f64 = 0.7 * 41.36 * 5.1 / 0.3048;
        let a: f64 = 4.0 * 0.288 * 5.1 / (0.3048 * 0.3048);
        let by_hand = 10.0 * (3.8e-27 * a * v.powi(6) / 1e-16).log10()
            + 20.0 * ((6.0 * 0.006 / rotor.solidity()) / 0.4).log10();
        assert!((l - by_hand).abs() < 1e-9);
        assert!((l - 76.9).abs() < 0.3, "{l}");
        // Octave shape reproduced at its table points.
        for &(f, rel) in &SCHLEGEL_OCTAVE_SHAPE {
            assert!((relative_octave_level_db(f) - rel).abs() < 1e-12);
        }
    }
}
