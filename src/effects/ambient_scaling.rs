//! `ambient-scaling`: the emission of a rotor at equal non-dimensional operating state
//! scales with the ambient pressure and the speed of sound at the hub, which the keys
//! `(α_TPP, C_T, μ)` do not carry.
//!
//! The far-field loading noise of the Ffowcs Williams - Hawkings equation, non-dimensionalised
//! after Schmitz (seed 000_e569a4c142be40c8.txt, Greenwood, Schmitz & Sickenberger, Eq. 22:
//! `4π C p'/p_0 = ∬ M² M_H C*_P n̂·r̂ / (r̄ (1 − M_r)²) dS̄ + …`, the section Mach number
//! `M = M_H (r̄ + μ sin ψ)`, `M_H = Ω R / c`) gives, at equal `C_T`, `μ`, `α_TPP` (equal
//! blade pressure coefficients) and a fixed scaled distance, `p' ∝ p_0 M_H³`. With the
//! rotor at its nominal speed `Ω_nom`, against the reference state (ISA sea level,
//! `p_ref` = 101.325 kPa, `T_ref` = 288.15 K):
//!
//! `ΔL = 20 lg(p_0 / p_ref) + 60 lg(M_H / M_H,ref) = 20 lg(p_0 / p_ref) − 30 lg(T / T_ref)` dB,
//!
//! `p_0` and `T` at the hub (the flight's atmosphere at the hub's height: the lapsed
//! temperature and the hydrostatic pressure, ISO 2533:1975 Eqs. 8-9), in every band. A
//! flight at 30 °C is 1.36 dB quieter than one at 0 °C at the same `C_T`, `μ` and `α_TPP`
//! (`p_0` fixed): the hot day's thinner air needs a larger `C_T`, which the keys hold, but
//! the pressure the blades radiate is `p_0 M_H³ ∝ ρ (Ω R)³ / c` times the non-dimensional
//! field, which they do not. Normalised out at ingest (the hemispheres hold the emission of
//! the reference atmosphere) and applied in every prediction.
//!
//! With `rotor-speed` in the list, that effect adds `60 lg(Ω / Ω_nom)`, and the two together
//! are the whole `p_0 M_H³` law (this one holds the nominal `Ω`, so neither counts the other).
//!
//! Stated departures: the Doppler factors `1/(1 − M_r)` and the near-field terms are held at
//! the reference Mach number, and the thickness and broadband noise are scaled as the
//! far-field loading noise (one change in every band).

use super::{
    Effect, EffectError, EffectInfo, KeyContext, KeyedInstant, PathTabulation, PreparedSource,
    Stage, Variable,
};
use crate::acoustics::bands::BandGrid;
use crate::constants::{REFERENCE_PRESSURE_KPA, SEA_LEVEL_TEMPERATURE_K};
use crate::domain::atmosphere::Atmosphere;
use crate::flight::density::{pressure_at_height_kpa, temperature_at_height_k};
use crate::geometry::frames::Directivity;

/// Level change of a rotor's emission with the ambient state at equal non-dimensional
/// operating state and rotor speed, `ΔL = 20 lg(p_0 / p_ref) − 30 lg(T / T_ref)`, dB
/// (`p' ∝ p_0 M_H³`, `M_H = Ω R / c ∝ T^{-1/2}`; seed 000_e569a4c142be40c8.txt, Eq. 22;
/// module documentation), with `p_ref` = 101.325 kPa and `T_ref` = 288.15 K (ISO 2533:1975,
/// Table 1). `NaN` for a non-positive pressure or temperature.
pub fn ambient_level_change_db(pressure_kpa: f64, temperature_k: f64) -> f64 {
    if !(pressure_kpa > 0.0 && temperature_k > 0.0) {
        return f64::NAN;
    }
    20.0 * (pressure_kpa / REFERENCE_PRESSURE_KPA).log10()
        - 30.0 * (temperature_k / SEA_LEVEL_TEMPERATURE_K).log10()
}

/// The ambient-scaling effect.
#[derive(Debug, Clone, Copy, Default)]
pub struct AmbientScaling;

impl Effect for AmbientScaling {
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::NotOnPath
    }

    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "ambient-scaling".into(),
            version: 1,
            stages: vec![Stage::SourceCorrection],
            description: "The emission scaled with the ambient pressure and speed of sound at \
                          the hub at equal C_T, mu, alpha_TPP and rotor speed: far-field \
                          loading noise ~ p0 M_H^3, M_H = Omega R / c, so \
                          20 lg(p0 / 101.325 kPa) - 30 lg(T / 288.15 K) dB in every band \
                          (-1.36 dB from 0 to 30 degC at one pressure)."
                .into(),
            reference: "seed 000_e569a4c142be40c8.txt (Greenwood, Schmitz & Sickenberger, \
                        FRAME-D), Eq. 22: 4 pi C p'/p0 = integral of M^2 M_H C*_P ...; \
                        ISO 2533:1975 Table 1 (reference state)"
                .into(),
            acts_through: vec![
                Variable::Temperature,
                Variable::DensityAltitude,
                Variable::Pressure,
                Variable::TipMach,
            ],
            parameters: vec![
                ("pressure-exponent".into(), "20".into()),
                ("temperature-exponent".into(), "-30".into()),
                ("reference".into(), "101.325 kPa, 288.15 K".into()),
            ],
        }
    }

    fn prepare_source(
        &self,
        context: &KeyContext,
        _bands: &BandGrid,
    ) -> Result<Option<Box<dyn PreparedSource>>, EffectError> {
        Ok(Some(Box::new(Prepared {
            atmosphere: *context.atmosphere,
        })))
    }
}

/// The source stage for one flight: its atmosphere at each instant's hub.
struct Prepared {
    atmosphere: Atmosphere,
}

impl PreparedSource for Prepared {
    fn name(&self) -> &'static str {
        "ambient-scaling"
    }

    fn depends_on_direction(&self) -> bool {
        false
    }

    fn add_level_change_db(&self, instant: &KeyedInstant, _: &Directivity, band_db: &mut [f64]) {
        let z_m = instant.state.position_m.z.max(0.0);
        let change = ambient_level_change_db(
            pressure_at_height_kpa(&self.atmosphere, z_m),
            temperature_at_height_k(&self.atmosphere, z_m),
        );
        if change.is_finite() && change != 0.0 {
            band_db.iter_mut().for_each(|x| *x += change);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_level_follows_the_pressure_and_the_cube_of_the_tip_mach_number() {
        // The reference state itself: no change.
        assert_eq!(ambient_level_change_db(101.325, 288.15), 0.0);
        // p' ∝ p_0: half the pressure is −6.02 dB.
        let half = ambient_level_change_db(0.5 * 101.325, 288.15);
        assert!((half - 20.0 * 0.5f64.log10()).abs() < 1e-12);
        // p' ∝ M_H³ ∝ c⁻³ ∝ T^{-3/2}: at one pressure the flight at 30 °C is
        // 30 lg(303.15 / 273.15) = 1.358 dB quieter than the one at 0 °C, which is
        // 60 lg of the ratio of the speeds of sound (331.3 and 349.0 m/s).
        use crate::constants::speed_of_sound_m_s;
        let cold = ambient_level_change_db(101.325, 273.15);
        let hot = ambient_level_change_db(101.325, 303.15);
        let mach = 60.0 * (speed_of_sound_m_s(303.15) / speed_of_sound_m_s(273.15)).log10();
        assert!((cold - hot - mach).abs() < 1e-12);
        assert!((cold - hot - 1.3577).abs() < 1e-4, "{}", cold - hot);
        assert!(ambient_level_change_db(0.0, 288.15).is_nan());
        assert!(ambient_level_change_db(101.325, -1.0).is_nan());
    }
}
