//! The flight's atmosphere and wind profile (FORMAT.md `flight.toml`), as the trim and the
//! propagation effects use them.
//!
//! Temperature varies linearly with height, `T(z) = T_g + (dT/dz) z`; wind follows the power
//! law `u(z) = u_ref (z / z_ref)^p` and blows towards `from_deg + 180°` (meteorological
//! convention, FORMAT.md).

use crate::constants::{CELSIUS_TO_KELVIN_K, air_density_kg_m3, speed_of_sound_m_s};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Atmosphere at the ground, with an optional linear temperature lapse.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Atmosphere {
    /// Air temperature at the ground, °C.
    pub temperature_c: f64,
    /// Relative humidity at the ground, %.
    pub relative_humidity_pct: f64,
    /// Static pressure at the ground, kPa.
    pub pressure_kpa: f64,
    /// Temperature gradient `dT/dz`, K/m (0 when absent from the file).
    pub temperature_lapse_k_per_m: f64,
}

impl Default for Atmosphere {
    /// ISA sea level with the seed tool's back-propagation humidity (80 %).
    fn default() -> Self {
        Atmosphere {
            temperature_c: 15.0,
            relative_humidity_pct: 80.0,
            pressure_kpa: 101.325,
            temperature_lapse_k_per_m: 0.0,
        }
    }
}

impl Atmosphere {
    /// Temperature at the ground in K.
    pub fn temperature_k(&self) -> f64 {
        self.temperature_c + CELSIUS_TO_KELVIN_K
    }

    /// Temperature `T(z) = T_g + (dT/dz) z` in K at height `z_m` above the ground.
    pub fn temperature_k_at(&self, z_m: f64) -> f64 {
        self.temperature_k() + self.temperature_lapse_k_per_m * z_m
    }

    /// Air density at the ground in kg/m³ (ideal gas, [`air_density_kg_m3`]).
    pub fn density_kg_m3(&self) -> f64 {
        air_density_kg_m3(self.pressure_kpa, self.temperature_k())
    }

    /// Speed of sound at the ground in m/s ([`speed_of_sound_m_s`]).
    pub fn speed_of_sound_m_s(&self) -> f64 {
        speed_of_sound_m_s(self.temperature_k())
    }

    /// Speed of sound at height `z_m` in m/s, from the lapsed temperature.
    pub fn speed_of_sound_m_s_at(&self, z_m: f64) -> f64 {
        speed_of_sound_m_s(self.temperature_k_at(z_m))
    }
}

/// Wind profile of a flyover (FORMAT.md `[wind]`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Wind {
    /// Wind speed at the reference height, m/s.
    pub speed_m_s: f64,
    /// Direction the wind blows FROM, degrees clockwise from north.
    pub from_deg: f64,
    /// Reference height `z_ref` of `speed_m_s`, m (10 when absent from the file).
    pub reference_height_m: f64,
    /// Power-law shear exponent `p` (0 = uniform).
    pub shear_exponent: f64,
}

impl Default for Wind {
    /// Calm air.
    fn default() -> Self {
        Wind {
            speed_m_s: 0.0,
            from_deg: 0.0,
            reference_height_m: 10.0,
            shear_exponent: 0.0,
        }
    }
}

impl Wind {
    /// Horizontal wind speed `u(z) = u_ref (z / z_ref)^p` in m/s at height `z_m` above
    /// ground (power law, FORMAT.md). Below the ground the speed is 0 for `p > 0`.
    pub fn speed_at_m_s(&self, z_m: f64) -> f64 {
        if self.shear_exponent == 0.0 {
            return self.speed_m_s;
        }
        if z_m <= 0.0 {
            return 0.0;
        }
        self.speed_m_s * (z_m / self.reference_height_m).powf(self.shear_exponent)
    }

    /// Unit vector in G along which the wind blows (towards `from_deg + 180°`).
    pub fn direction_to_ground(&self) -> Vector3<f64> {
        let (s, c) = self.from_deg.to_radians().sin_cos();
        Vector3::new(-s, -c, 0.0)
    }

    /// Wind velocity vector in G (east, north, up) at height `z_m`, m/s.
    pub fn velocity_at_m_s(&self, z_m: f64) -> Vector3<f64> {
        self.direction_to_ground() * self.speed_at_m_s(z_m)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn wind_from_west_blows_east() {
        let w = Wind {
            speed_m_s: 5.0,
            from_deg: 270.0,
            reference_height_m: 100.0,
            shear_exponent: 0.0,
        };
        let v = w.velocity_at_m_s(50.0);
        assert!((v.x - 5.0).abs() < 1e-12 && v.y.abs() < 1e-12);
    }

    #[test]
    fn power_law_profile() {
        let w = Wind {
            speed_m_s: 8.0,
            from_deg: 0.0,
            reference_height_m: 100.0,
            shear_exponent: 0.2,
        };
        assert!((w.speed_at_m_s(100.0) - 8.0).abs() < 1e-12);
        assert!((w.speed_at_m_s(10.0) - 8.0 * 0.1f64.powf(0.2)).abs() < 1e-12);
        assert_eq!(w.speed_at_m_s(0.0), 0.0);
        // From north blows south.
        assert!((w.velocity_at_m_s(100.0).y + 8.0).abs() < 1e-12);
    }
}
