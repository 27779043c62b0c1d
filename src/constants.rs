//! Physical constants and reference values, one home for each (STYLE.md).
//!
//! Every other module takes these from here; none defines its own speed of sound or
//! reference pressure.
//!
//! References:
//! - ISO 9613-1:1993, Acoustics — Attenuation of sound during propagation outdoors —
//!   Part 1: Calculation of the absorption of sound by the atmosphere, clauses 6.2 and 6.3.
//! - ISO 2533:1975, Standard atmosphere (sea-level values, gas constant of dry air).
//! - CGPM 1901 / ISO 80000-3 (standard acceleration of gravity).

/// Reference sound pressure `p_ref` = 20 µPa, in pascal (ISO 1683:2015, Table 1, for air).
pub const REFERENCE_PRESSURE_PA: f64 = 20e-6;

/// Standard acceleration of gravity `g_n` = 9.80665 m s^-2 (CGPM 1901).
pub const STANDARD_GRAVITY_M_S2: f64 = 9.80665;

/// Reference ambient atmospheric pressure `p_r` = 101.325 kPa (ISO 9613-1:1993, 6.2).
pub const REFERENCE_PRESSURE_KPA: f64 = 101.325;

/// Reference air temperature `T_0` = 293.15 K (20 °C) (ISO 9613-1:1993, 6.2).
pub const REFERENCE_TEMPERATURE_K: f64 = 293.15;

/// Triple-point isotherm temperature `T_01` = 273.16 K (ISO 9613-1:1993, Annex B, Eq. B.3).
pub const TRIPLE_POINT_TEMPERATURE_K: f64 = 273.16;

/// Offset between the Celsius and Kelvin scales, 273.15 K.
pub const CELSIUS_TO_KELVIN_K: f64 = 273.15;

/// Specific gas constant of dry air `R` = 287.053 J kg^-1 K^-1 (ISO 2533:1975, Table 1).
pub const GAS_CONSTANT_DRY_AIR_J_KG_K: f64 = 287.053;

/// Ratio of specific heats of air `γ` = 1.4 (ISO 2533:1975, Table 1).
pub const HEAT_CAPACITY_RATIO_AIR: f64 = 1.4;

/// Speed of sound `c` in m/s of dry air at `temperature_k`, `c = sqrt(γ R T)`
/// (ISO 2533:1975, Eq. 15; gives 343.2 m/s at 20 °C, the value ISO 9613-1:1993 uses).
///
/// The small humidity correction (< 0.4 % at 30 °C, 100 %) is neglected: propagation times
/// over a few kilometres change by less than a frame.
pub fn speed_of_sound_m_s(temperature_k: f64) -> f64 {
    (HEAT_CAPACITY_RATIO_AIR * GAS_CONSTANT_DRY_AIR_J_KG_K * temperature_k).sqrt()
}

/// Air density `ρ` in kg m^-3 from the ideal-gas law `ρ = p / (R T)` (ISO 2533:1975, Eq. 3),
/// for pressure in kPa and temperature in K (dry air).
pub fn air_density_kg_m3(pressure_kpa: f64, temperature_k: f64) -> f64 {
    pressure_kpa * 1e3 / (GAS_CONSTANT_DRY_AIR_J_KG_K * temperature_k)
}

/// Characteristic acoustic impedance of air `ρ c` in Pa s m^-1 (rayl).
pub fn characteristic_impedance_air_pa_s_m(pressure_kpa: f64, temperature_k: f64) -> f64 {
    air_density_kg_m3(pressure_kpa, temperature_k) * speed_of_sound_m_s(temperature_k)
}

/// Sea-level air density of the standard atmosphere `ρ_0` = 1.225 kg m^-3 (ISO 2533:1975,
/// Table 1).
pub const SEA_LEVEL_DENSITY_KG_M3: f64 = 1.225;

/// Sea-level temperature of the standard atmosphere `T_0` = 288.15 K (ISO 2533:1975,
/// Table 1).
pub const SEA_LEVEL_TEMPERATURE_K: f64 = 288.15;

/// Temperature gradient of the standard troposphere `L` = 0.0065 K m^-1 (ISO 2533:1975,
/// Table 4, 0-11 km).
pub const TROPOSPHERE_LAPSE_K_M: f64 = 0.0065;

/// Density altitude `h_ρ` in m: the geopotential height of the standard troposphere
/// whose density is `density_kg_m3`, the inverse of ISO 2533:1975 Eq. 12 with Eq. 3,
/// `ρ/ρ_0 = (1 − L h / T_0)^{g/(R L) − 1}`:
///
/// `h_ρ = (T_0 / L) [1 − (ρ/ρ_0)^{1/(g/(R L) − 1)}]`.
///
/// Negative below sea-level density; `NaN` for a non-positive density.
pub fn density_altitude_m(density_kg_m3: f64) -> f64 {
    if density_kg_m3.is_nan() || density_kg_m3 <= 0.0 {
        return f64::NAN;
    }
    let exponent =
        STANDARD_GRAVITY_M_S2 / (GAS_CONSTANT_DRY_AIR_J_KG_K * TROPOSPHERE_LAPSE_K_M) - 1.0;
    SEA_LEVEL_TEMPERATURE_K / TROPOSPHERE_LAPSE_K_M
        * (1.0 - (density_kg_m3 / SEA_LEVEL_DENSITY_KG_M3).powf(1.0 / exponent))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn density_altitude_of_iso_2533_table_densities() {
        // ISO 2533:1975 Table 5 (geopotential height): ρ = 1.1117 kg/m³ at 1000 m, 1.0066 at
        // 2000 m, 0.90925 at 3000 m (given to 5 significant figures: ±5 m).
        for (rho, h) in [
            (1.225, 0.0),
            (1.1117, 1000.0),
            (1.0066, 2000.0),
            (0.90925, 3000.0),
        ] {
            assert!(
                (density_altitude_m(rho) - h).abs() < 5.0,
                "{rho}: {}",
                density_altitude_m(rho)
            );
        }
        assert!(density_altitude_m(0.0).is_nan());
        assert!(density_altitude_m(1.3) < 0.0);
    }

    #[test]
    fn iso_2533_sea_level_values() {
        // ISO 2533:1975 Table 4 at sea level: c = 340.294 m/s at 15 °C, ρ = 1.2250 kg/m³.
        let t = 288.15;
        assert!((speed_of_sound_m_s(t) - 340.294).abs() < 0.01);
        assert!((air_density_kg_m3(101.325, t) - 1.2250).abs() < 1e-4);
        // ISO 9613-1 uses 343.2 m/s at 20 °C.
        assert!((speed_of_sound_m_s(293.15) - 343.2).abs() < 0.1);
    }
}
