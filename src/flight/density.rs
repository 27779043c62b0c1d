//! Air density at the helicopter's height, from the flight's ground atmosphere.
//!
//! The flight files give the atmosphere at the ground (FORMAT.md `[atmosphere]`) with an
//! optional linear temperature lapse `dT/dz`. Above the ground the pressure follows the
//! hydrostatic equation `dp/dz = -ρ g` with the ideal gas `ρ = p / (R T)`, which integrates
//! in closed form (ISO 2533:1975, Eqs. 8 and 9 for a layer of constant gradient; the same
//! law as the ISA troposphere when `dT/dz = -0.0065 K/m`):
//!
//! - `dT/dz = L ≠ 0`: `p(z) = p_g (T(z) / T_g)^(-g / (R L))`;
//! - `L = 0`: `p(z) = p_g exp(-g z / (R T_g))`.
//!
//! Humidity is neglected (moist air is lighter by < 1 % at 30 °C, 100 %).
//!
//! ```
//! use hemiprint::domain::Atmosphere;
//! use hemiprint::flight::air_density_at_height_kg_m3;
//! let isa = Atmosphere { temperature_lapse_k_per_m: -0.0065, ..Atmosphere::default() };
//! // ISO 2533:1975 Table: 1.1117 kg/m³ at 1000 m.
//! assert!((air_density_at_height_kg_m3(&isa, 1000.0) - 1.1117).abs() < 2e-4);
//! ```

use crate::constants::{GAS_CONSTANT_DRY_AIR_J_KG_K, STANDARD_GRAVITY_M_S2, air_density_kg_m3};
use crate::domain::atmosphere::Atmosphere;

/// Lowest temperature the lapse may reach, K; the lapsed temperature is clamped to it so
/// that an extreme height never gives a non-positive temperature (a guard, not physics).
pub const MIN_TEMPERATURE_K: f64 = 1.0;

/// Lowest density returned, kg/m³ (guard against underflow at absurd heights, so that the
/// trim never divides by zero).
pub const MIN_DENSITY_KG_M3: f64 = 1e-9;

/// Static pressure `p(z)` in kPa at height `z_m` above the ground, from the hydrostatic
/// equation with a constant temperature gradient (ISO 2533:1975, Eqs. 8-9).
pub fn pressure_at_height_kpa(atmosphere: &Atmosphere, z_m: f64) -> f64 {
    let t_g = atmosphere.temperature_k().max(MIN_TEMPERATURE_K);
    let lapse = atmosphere.temperature_lapse_k_per_m;
    let g_over_r = STANDARD_GRAVITY_M_S2 / GAS_CONSTANT_DRY_AIR_J_KG_K;
    if lapse.abs() < 1e-12 {
        atmosphere.pressure_kpa * (-g_over_r * z_m / t_g).exp()
    } else {
        let t_z = temperature_at_height_k(atmosphere, z_m);
        atmosphere.pressure_kpa * (t_z / t_g).powf(-g_over_r / lapse)
    }
}

/// Temperature `T(z) = T_g + (dT/dz) z` in K, clamped to at least [`MIN_TEMPERATURE_K`].
pub fn temperature_at_height_k(atmosphere: &Atmosphere, z_m: f64) -> f64 {
    atmosphere.temperature_k_at(z_m).max(MIN_TEMPERATURE_K)
}

/// Air density `ρ(z) = p(z) / (R T(z))` in kg/m³ at height `z_m` above the ground
/// (ISO 2533:1975, Eq. 3 with the pressure of [`pressure_at_height_kpa`]); never below
/// [`MIN_DENSITY_KG_M3`] and never NaN for finite input.
pub fn air_density_at_height_kg_m3(atmosphere: &Atmosphere, z_m: f64) -> f64 {
    let rho = air_density_kg_m3(
        pressure_at_height_kpa(atmosphere, z_m),
        temperature_at_height_k(atmosphere, z_m),
    );
    if rho.is_finite() {
        rho.max(MIN_DENSITY_KG_M3)
    } else if rho.is_nan() {
        MIN_DENSITY_KG_M3
    } else {
        f64::MAX.sqrt()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn iso_2533_isa_densities() {
        // ISO 2533:1975 Table 4 (geopotential altitude): ρ = 1.2250, 1.1117, 1.0066 kg/m³
        // at 0, 1000, 2000 m. Geometric and geopotential heights differ by 0.03 % at 2 km.
        let isa = Atmosphere {
            temperature_c: 15.0,
            relative_humidity_pct: 0.0,
            pressure_kpa: 101.325,
            temperature_lapse_k_per_m: -0.0065,
        };
        assert!((air_density_at_height_kg_m3(&isa, 0.0) - 1.2250).abs() < 1e-4);
        assert!((air_density_at_height_kg_m3(&isa, 1000.0) - 1.1117).abs() < 2e-4);
        assert!((air_density_at_height_kg_m3(&isa, 2000.0) - 1.0066).abs() < 2e-4);
    }

    #[test]
    fn isothermal_scale_height() {
        // Isothermal: ρ falls by e over H = R T / g = 287.053 · 288.15 / 9.80665 = 8434.5 m.
        let a = Atmosphere::default();
        let h = 287.053 * 288.15 / 9.80665;
        let ratio = air_density_at_height_kg_m3(&a, h) / air_density_at_height_kg_m3(&a, 0.0);
        assert!((ratio - (-1.0f64).exp()).abs() < 1e-12);
    }

    #[test]
    fn extreme_heights_stay_finite() {
        let isa = Atmosphere {
            temperature_lapse_k_per_m: -0.0065,
            ..Atmosphere::default()
        };
        for z in [-1e9, -1e5, 1e5, 1e9, 1e300] {
            let rho = air_density_at_height_kg_m3(&isa, z);
            assert!(rho.is_finite() && rho > 0.0, "z = {z}: {rho}");
        }
    }
}
