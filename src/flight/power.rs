//! Main-rotor power required, by the energy method: induced, profile, parasite and climb
//! (with acceleration) terms, each its own function.
//!
//! The total `P = P_i + P_0 + P_p + P_c` is Leishman's energy-method power in forward
//! flight (Leishman 2006, Ch. 5, "forward flight performance"; Prouty, *Helicopter
//! Performance, Stability, and Control*, 1986, Ch. 3), written with vectors so that it holds
//! in any direction of flight and with acceleration:
//!
//! - induced `P_i = κ T v_i` (`κ` the induced power factor, `v_i = λ_i Ω R`);
//! - profile `P_0 = ρ A (Ω R)³ (σ C_d0 / 8)(1 + K μ²)`, `K = 4.65` (Stepniewski & Keys, as
//!   quoted by Leishman 2006, Ch. 5);
//! - parasite `P_p = ½ ρ f |V_a|³` (flat-plate drag times airspeed);
//! - climb and acceleration `P_c = m (a + g e_z) · V_a`: the rate of work against gravity
//!   plus the rate of change of kinetic energy relative to the air. Since
//!   `T = m (a + g e_z) + ½ ρ f |V_a| V_a`, `P_p + P_c = T · V_a = |T| (n · V_a)`, which is
//!   the `C_T μ tan α` term of the energy method (Leishman 2006, Ch. 5).
//!
//! Tail-rotor, transmission and accessory power are not modelled: autorotation is judged on
//! the main rotor alone (the seed tool uses the engine torque of both rotors).
//!
//! ```
//! use hemiprint::flight::profile_power_w;
//! // σ C_d0 / 8 · ρ A V_tip³ in hover.
//! let p0 = profile_power_w(1.225, 81.713, 210.936, 0.0719, 0.008, 0.0);
//! assert!((p0 - 0.0719 * 0.008 / 8.0 * 1.225 * 81.713 * 210.936f64.powi(3)).abs() < 1e-6);
//! ```

use serde::{Deserialize, Serialize};

/// Profile-power coefficient `K` of `(1 + K μ²)` (Stepniewski & Keys 1984, as given in
/// Leishman 2006, Ch. 5).
pub const PROFILE_POWER_ADVANCE_FACTOR: f64 = 4.65;

/// The four terms of the main-rotor power required, W.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct Power {
    /// Induced power `P_i`, W.
    pub induced_w: f64,
    /// Profile power `P_0`, W.
    pub profile_w: f64,
    /// Parasite (fuselage) power `P_p`, W.
    pub parasite_w: f64,
    /// Climb and acceleration power `P_c`, W (negative in descent and deceleration).
    pub climb_w: f64,
}

impl Power {
    /// Total power required `P = P_i + P_0 + P_p + P_c`, W. Not positive means the rotor
    /// would autorotate.
    pub fn total_w(&self) -> f64 {
        self.induced_w + self.profile_w + self.parasite_w + self.climb_w
    }
}

/// Induced power `P_i = κ T v_i` in W, for thrust `|T|` in N, induced velocity `v_i` in m/s
/// and induced power factor `κ` (Leishman 2006, Ch. 5, `C_Pi = κ C_T λ_i`).
pub fn induced_power_w(induced_power_factor: f64, thrust_n: f64, induced_velocity_m_s: f64) -> f64 {
    induced_power_factor * thrust_n * induced_velocity_m_s
}

/// Profile power `P_0 = ρ A V_tip³ (σ C_d0 / 8)(1 + K μ²)` in W (Leishman 2006, Ch. 5,
/// `C_P0 = (σ C_d0 / 8)(1 + 4.65 μ²)`), for density in kg/m³, disk area in m², tip speed in
/// m/s.
pub fn profile_power_w(
    density_kg_m3: f64,
    disk_area_m2: f64,
    tip_speed_m_s: f64,
    solidity: f64,
    profile_drag_coefficient: f64,
    advance_ratio: f64,
) -> f64 {
    density_kg_m3 * disk_area_m2 * tip_speed_m_s.powi(3) * solidity * profile_drag_coefficient / 8.0
        * (1.0 + PROFILE_POWER_ADVANCE_FACTOR * advance_ratio * advance_ratio)
}

/// Parasite power `P_p = ½ ρ f |V_a|³` in W, for the fuselage equivalent flat-plate area `f`
/// in m² and airspeed in m/s (Leishman 2006, Ch. 5, `C_Pp = ½ (f/A) μ³`).
pub fn parasite_power_w(density_kg_m3: f64, drag_area_m2: f64, airspeed_m_s: f64) -> f64 {
    0.5 * density_kg_m3 * drag_area_m2 * airspeed_m_s.abs().powi(3)
}

/// Climb and acceleration power `P_c = m (a + g e_z) · V_a` in W, for mass in kg, the
/// ground acceleration and the gravity-compensating specific force `a + g e_z` in m/s², and
/// the air-relative velocity in m/s (module documentation; in steady climb it is Leishman's
/// `W V_c`).
pub fn climb_power_w(
    mass_kg: f64,
    specific_force_m_s2: [f64; 3],
    air_velocity_m_s: [f64; 3],
) -> f64 {
    mass_kg
        * (specific_force_m_s2[0] * air_velocity_m_s[0]
            + specific_force_m_s2[1] * air_velocity_m_s[1]
            + specific_force_m_s2[2] * air_velocity_m_s[2])
}
