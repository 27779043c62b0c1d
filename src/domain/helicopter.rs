//! The rotorcraft as far as the flight-mechanics trim needs it (FORMAT.md `helicopter.toml`).
//!
//! Derived quantities follow Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed.
//! (Cambridge, 2006), §2.2 and §2.14: disk area `A = π R²`, tip speed `Ω R`,
//! solidity `σ = N_b c / (π R)`.

use serde::{Deserialize, Serialize};
use std::collections::BTreeMap;

/// Default vortex-ring-state limit on the air-relative speed in the H1-H2 plane, m/s
/// (seed tool, EC135: 9.5 m/s).
pub const DEFAULT_VRS_HORIZONTAL_SPEED_M_S: f64 = 9.5;
/// Default vortex-ring-state limit on the descent speed along H3, m/s (seed tool: 4 m/s).
pub const DEFAULT_VRS_DESCENT_SPEED_M_S: f64 = 4.0;

/// Most main-rotor blades accepted. No main rotor has flown with more than eight (Mi-26);
/// twelve leaves room for new designs, and a count beyond it is a typing or unit error
/// whose solidity and blade-passage frequency would be meaningless.
pub const MAX_BLADES: u32 = 12;

/// Largest main-rotor solidity `σ = N_b c / (π R)` accepted. Rotors fly with σ from about
/// 0.05 to 0.13 (EC135 0.07, CH-53E 0.115); at 0.3 the blades would cover almost a third
/// of the disk and shadow each other's wakes, outside the blade-element momentum theory of
/// the trim (Leishman §3.3).
pub const MAX_SOLIDITY: f64 = 0.3;

/// A helicopter described by `helicopter.toml`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Helicopter {
    /// Free-text name.
    pub name: String,
    /// Main-rotor radius `R`, m.
    pub rotor_radius_m: f64,
    /// Main-rotor angular speed `Ω`, rad/s.
    pub rotor_speed_rad_s: f64,
    /// Number of main-rotor blades `N_b`.
    pub blades: u32,
    /// Mean blade chord `c`, m.
    pub blade_chord_m: f64,
    /// Fuselage equivalent flat-plate drag area `f`, m².
    pub fuselage_drag_area_m2: f64,
    /// Mean blade-section profile drag coefficient `C_d0`.
    pub profile_drag_coefficient: f64,
    /// Induced power factor `κ` (≥ 1).
    pub induced_power_factor: f64,
    /// Vortex-ring-state limit on the air-relative speed in H1-H2, m/s (optional key
    /// `vrs_horizontal_speed_m_s`, default 9.5).
    pub vrs_horizontal_speed_m_s: f64,
    /// Vortex-ring-state limit on the descent speed along H3, m/s (optional key
    /// `vrs_descent_speed_m_s`, default 4.0).
    pub vrs_descent_speed_m_s: f64,
    /// Any other key of the file, kept verbatim (as TOML text) and reported by `inspect`.
    pub extra: BTreeMap<String, String>,
}

/// A key of `helicopter.toml` with an impossible value.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("helicopter key `{key}` = {value}: expected {expected}")]
pub struct HelicopterValueError {
    /// The key.
    pub key: &'static str,
    /// The value found.
    pub value: f64,
    /// What was expected.
    pub expected: &'static str,
}

impl Helicopter {
    /// The EC135-like helicopter of FORMAT.md's example.
    pub fn ec135_like() -> Helicopter {
        Helicopter {
            name: "EC135-like".into(),
            rotor_radius_m: 5.1,
            rotor_speed_rad_s: 41.36,
            blades: 4,
            blade_chord_m: 0.288,
            fuselage_drag_area_m2: 1.1,
            profile_drag_coefficient: 0.008,
            induced_power_factor: 1.15,
            vrs_horizontal_speed_m_s: DEFAULT_VRS_HORIZONTAL_SPEED_M_S,
            vrs_descent_speed_m_s: DEFAULT_VRS_DESCENT_SPEED_M_S,
            extra: BTreeMap::new(),
        }
    }

    /// Checks every value is physically possible; the first bad key is returned.
    pub fn validate(&self) -> Result<(), HelicopterValueError> {
        let checks: [(&'static str, f64, bool, &'static str); 10] = [
            (
                "rotor_radius_m",
                self.rotor_radius_m,
                self.rotor_radius_m > 0.0,
                "a radius > 0 m",
            ),
            (
                "rotor_speed_rad_s",
                self.rotor_speed_rad_s,
                self.rotor_speed_rad_s > 0.0,
                "an angular speed > 0 rad/s",
            ),
            (
                "blades",
                self.blades as f64,
                (1..=MAX_BLADES).contains(&self.blades),
                "1 to 12 blades (MAX_BLADES)",
            ),
            (
                "blade_chord_m",
                self.blade_chord_m,
                self.blade_chord_m > 0.0 && self.blade_chord_m < self.rotor_radius_m,
                "a chord > 0 m and smaller than the radius",
            ),
            (
                "blade_chord_m",
                self.blade_chord_m,
                self.solidity() <= MAX_SOLIDITY,
                "a chord giving a solidity blades * chord / (pi * radius) of at most 0.3 (MAX_SOLIDITY)",
            ),
            (
                "fuselage_drag_area_m2",
                self.fuselage_drag_area_m2,
                self.fuselage_drag_area_m2 >= 0.0,
                "a drag area >= 0 m^2",
            ),
            (
                "profile_drag_coefficient",
                self.profile_drag_coefficient,
                self.profile_drag_coefficient >= 0.0 && self.profile_drag_coefficient < 1.0,
                "a section drag coefficient in [0, 1)",
            ),
            (
                "induced_power_factor",
                self.induced_power_factor,
                self.induced_power_factor >= 1.0 && self.induced_power_factor < 3.0,
                "an induced power factor in [1, 3)",
            ),
            (
                "vrs_horizontal_speed_m_s",
                self.vrs_horizontal_speed_m_s,
                self.vrs_horizontal_speed_m_s >= 0.0,
                "a speed >= 0 m/s",
            ),
            (
                "vrs_descent_speed_m_s",
                self.vrs_descent_speed_m_s,
                self.vrs_descent_speed_m_s >= 0.0,
                "a speed >= 0 m/s",
            ),
        ];
        for (key, value, ok, expected) in checks {
            if !value.is_finite() || !ok {
                return Err(HelicopterValueError {
                    key,
                    value,
                    expected,
                });
            }
        }
        Ok(())
    }

    /// Rotor disk area `A = π R²`, m² (Leishman 2006, §2.2).
    pub fn disk_area_m2(&self) -> f64 {
        std::f64::consts::PI * self.rotor_radius_m * self.rotor_radius_m
    }

    /// Blade tip speed `V_tip = Ω R`, m/s.
    pub fn tip_speed_m_s(&self) -> f64 {
        self.rotor_speed_rad_s * self.rotor_radius_m
    }

    /// Rotor solidity `σ = N_b c / (π R)` (Leishman 2006, Eq. 2.122).
    pub fn solidity(&self) -> f64 {
        self.blades as f64 * self.blade_chord_m / (std::f64::consts::PI * self.rotor_radius_m)
    }

    /// Blade passage frequency `N_b Ω / (2π)`, Hz.
    pub fn blade_passage_frequency_hz(&self) -> f64 {
        self.blades as f64 * self.rotor_speed_rad_s / std::f64::consts::TAU
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ec135_derived_values() {
        let h = Helicopter::ec135_like();
        h.validate().unwrap();
        assert!((h.tip_speed_m_s() - 210.936).abs() < 1e-3);
        // σ = 4 · 0.288 / (π · 5.1) = 0.0719
        assert!((h.solidity() - 0.071_90).abs() < 1e-4);
        // BPF = 4 · 41.36 / 2π = 26.33 Hz
        assert!((h.blade_passage_frequency_hz() - 26.33).abs() < 0.01);
    }

    #[test]
    fn impossible_values_name_their_key() {
        let mut h = Helicopter::ec135_like();
        h.rotor_radius_m = 0.0;
        assert_eq!(h.validate().unwrap_err().key, "rotor_radius_m");
        let mut h = Helicopter::ec135_like();
        h.blades = 0;
        assert_eq!(h.validate().unwrap_err().key, "blades");
        let mut h = Helicopter::ec135_like();
        h.induced_power_factor = f64::NAN;
        assert_eq!(h.validate().unwrap_err().key, "induced_power_factor");
    }
}
