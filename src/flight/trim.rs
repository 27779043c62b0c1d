//! Quasi-steady trim of a flight state to the main-rotor noise-emission keys
//! `(α_TPP, C_T, μ)`, with inflow, power, load factor, flight-path angles and sideslip.
//!
//! The model is DESIGN.md's documented force balance (it replaces the seed tool's
//! proprietary HOST inverse simulation):
//!
//! 1. air-relative velocity `V_a = V_g - W(z)` ([`air_velocity_m_s`]); with `wind: None`
//!    the ground velocity is used (the model without the `wind-trim` effect);
//! 2. thrust `T = m (a + g e_z) + ½ ρ f |V_a| V_a` ([`thrust_vector_n`]): the rotor carries
//!    the weight, the inertial force and the fuselage drag (no fuselage lift, no tail-rotor
//!    or empennage forces);
//! 3. the tip-path plane (TPP) is normal to the thrust, `n = T / |T|` ([`tpp_normal`]);
//! 4. `α_TPP = -asin(n · V_a / |V_a|)`, positive when the air comes from below the disk
//!    ([`tpp_angle_of_attack_deg`]);
//! 5. `C_T = |T| / (ρ π R² (Ω R)²)`, `μ = |V_a| cos α_TPP / (Ω R)`;
//! 6. inflow by Glauert's momentum theory ([`crate::flight::inflow`]) with
//!    `λ_∞ = n · V_a / (Ω R)`; power by the energy method ([`crate::flight::power`]);
//! 7. density at the hub height from the ground atmosphere with its lapse and the
//!    hydrostatic equation ([`crate::flight::density`]).
//!
//! Conventions where a quantity is undefined (all documented, none NaN):
//! - zero airspeed (hover in still air, `|V_a| < 1e-9 m/s`): `α_TPP = 0`, `μ = 0`,
//!   air-relative flight-path angle 0, sideslip 0;
//! - zero thrust (free fall, `|a + g e_z| = 0` and no airspeed): `n = e_z` (disk level),
//!   `C_T = 0`, no induced velocity;
//! - zero ground speed: ground flight-path angle 0; pure vertical motion gives ±90°.
//!
//! ```
//! use hemiprint::domain::{Atmosphere, Helicopter};
//! use hemiprint::flight::{FlightState, trim};
//! use nalgebra::Vector3;
//! let h = Helicopter::ec135_like();
//! let level = FlightState::steady(Vector3::new(0.0, 0.0, 0.0), Vector3::new(0.0, 60.0, 0.0));
//! let t = trim(&h, 2550.0, &Atmosphere::default(), None, &level);
//! // Level flight: the disk tilts forward against the drag, the air comes from above.
//! assert!(t.keys.alpha_tpp_deg < -5.0 && t.keys.alpha_tpp_deg > -6.0);
//! ```
//!
//! References: Leishman 2006 (Ch. 2 inflow, Ch. 5 power); Prouty 1986 (Ch. 3, forward
//! flight performance); Johnson, *Helicopter Theory*, 1980 (Ch. 4). The seed tool paper
//! (DLR, EC135 / PAVE) for the keys and their ranges.

use crate::constants::STANDARD_GRAVITY_M_S2;
use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::domain::helicopter::Helicopter;
use crate::flight::density::air_density_at_height_kg_m3;
use crate::flight::inflow::{InflowRegime, inflow};
use crate::flight::power::{
    Power, climb_power_w, induced_power_w, parasite_power_w, profile_power_w,
};
use crate::flight::state::FlightState;
use crate::geometry::frames::Attitude;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Airspeed below which the free-stream direction is taken as undefined, m/s.
pub const ZERO_AIRSPEED_M_S: f64 = 1e-9;

/// The main-rotor noise-emission keys of the database (seed tool).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EmissionKeys {
    /// Tip-path-plane angle of attack `α_TPP`, degrees, positive when the air comes from
    /// below the disk (descent).
    pub alpha_tpp_deg: f64,
    /// Thrust coefficient `C_T = T / (ρ π R² (Ω R)²)`.
    pub thrust_coefficient: f64,
    /// Advance ratio `μ = |V_a| cos α_TPP / (Ω R)`.
    pub advance_ratio: f64,
}

/// Everything the trim of one flight state yields.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Trim {
    /// The emission keys.
    pub keys: EmissionKeys,
    /// Air-relative velocity `V_a` in G, m/s.
    pub air_velocity_m_s: Vector3<f64>,
    /// Airspeed `|V_a|`, m/s.
    pub airspeed_m_s: f64,
    /// Rotor thrust vector `T` in G, N.
    pub thrust_n: Vector3<f64>,
    /// Unit normal of the tip-path plane in G (along the thrust, "up" through the disk).
    pub tpp_normal: Vector3<f64>,
    /// Total inflow ratio `λ = λ_∞ + λ_i`.
    pub inflow_ratio: f64,
    /// Induced inflow ratio `λ_i`.
    pub induced_inflow_ratio: f64,
    /// Which branch of the inflow model applied.
    pub inflow_regime: InflowRegime,
    /// Power terms, W.
    pub power: Power,
    /// Load factor `n = |a + g e_z| / g` (the specific force felt in the cabin, in g).
    pub load_factor: f64,
    /// Air-relative flight-path angle `γ_a = asin(V_a,z / |V_a|)`, degrees.
    pub flight_path_angle_air_deg: f64,
    /// Ground flight-path angle `γ_g = atan2(V_g,z, |V_g,horizontal|)`, degrees.
    pub flight_path_angle_ground_deg: f64,
    /// Sideslip `β = asin(V_a,H2 / |V_a|)` in the state's attitude, degrees (positive when
    /// the air comes from the right).
    pub sideslip_deg: f64,
    /// Air density at the hub, kg/m³.
    pub density_kg_m3: f64,
    /// Main-rotor speed `Ω` the trim used, rad/s (the helicopter's nominal speed unless a
    /// schedule or a measurement gave another, [`trim_at_rotor_speed`]).
    pub rotor_speed_rad_s: f64,
}

/// Air-relative velocity `V_a = V_g - W(z)` in m/s; `wind: None` returns the ground velocity
/// (DESIGN.md, `wind-trim` effect off).
pub fn air_velocity_m_s(
    ground_velocity_m_s: &Vector3<f64>,
    height_m: f64,
    wind: Option<&Wind>,
) -> Vector3<f64> {
    match wind {
        Some(w) => ground_velocity_m_s - w.velocity_at_m_s(height_m),
        None => *ground_velocity_m_s,
    }
}

/// Specific force `a + g e_z` in m/s² (what an accelerometer on the helicopter reads, in G).
pub fn specific_force_m_s2(acceleration_m_s2: &Vector3<f64>) -> Vector3<f64> {
    acceleration_m_s2 + Vector3::new(0.0, 0.0, STANDARD_GRAVITY_M_S2)
}

/// Rotor thrust `T = m (a + g e_z) + ½ ρ f |V_a| V_a` in N (DESIGN.md "The pipeline";
/// Prouty 1986, Ch. 3, the force balance of the quasi-steady "point-mass" helicopter).
pub fn thrust_vector_n(
    mass_kg: f64,
    acceleration_m_s2: &Vector3<f64>,
    density_kg_m3: f64,
    drag_area_m2: f64,
    air_velocity_m_s: &Vector3<f64>,
) -> Vector3<f64> {
    mass_kg * specific_force_m_s2(acceleration_m_s2)
        + 0.5 * density_kg_m3 * drag_area_m2 * air_velocity_m_s.norm() * air_velocity_m_s
}

/// Unit normal of the tip-path plane `n = T / |T|`; `e_z` when the thrust vanishes.
pub fn tpp_normal(thrust_n: &Vector3<f64>) -> Vector3<f64> {
    let t = thrust_n.norm();
    if t > 0.0 && t.is_finite() {
        thrust_n / t
    } else {
        Vector3::z()
    }
}

/// Tip-path-plane angle of attack `α_TPP = -asin(n · V_a / |V_a|)` in degrees, positive when
/// the air comes from below the disk (DESIGN.md; the seed tool's `α_pm`); 0 at zero
/// airspeed (convention).
pub fn tpp_angle_of_attack_deg(tpp_normal: &Vector3<f64>, air_velocity_m_s: &Vector3<f64>) -> f64 {
    let v = air_velocity_m_s.norm();
    if v.is_nan() || v <= ZERO_AIRSPEED_M_S || !v.is_finite() {
        return 0.0;
    }
    -(tpp_normal.dot(air_velocity_m_s) / v)
        .clamp(-1.0, 1.0)
        .asin()
        .to_degrees()
}

/// Thrust coefficient `C_T = |T| / (ρ A V_tip²)` (Leishman 2006, Ch. 2).
pub fn thrust_coefficient(
    thrust_n: f64,
    density_kg_m3: f64,
    disk_area_m2: f64,
    tip_speed_m_s: f64,
) -> f64 {
    thrust_n / (density_kg_m3 * disk_area_m2 * tip_speed_m_s * tip_speed_m_s)
}

/// Free-stream inflow ratio `λ_∞ = n · V_a / (Ω R)` (downward through the disk positive;
/// `μ tan α` in Leishman's sign, Ch. 2).
pub fn freestream_inflow_ratio(
    tpp_normal: &Vector3<f64>,
    air_velocity_m_s: &Vector3<f64>,
    tip_speed_m_s: f64,
) -> f64 {
    tpp_normal.dot(air_velocity_m_s) / tip_speed_m_s
}

/// Flight-path angle of a velocity, `atan2(V_z, |V_horizontal|)` in degrees; 0 for a zero
/// vector.
pub fn flight_path_angle_deg(velocity_m_s: &Vector3<f64>) -> f64 {
    let h = velocity_m_s.x.hypot(velocity_m_s.y);
    if h == 0.0 && velocity_m_s.z == 0.0 {
        0.0
    } else {
        velocity_m_s.z.atan2(h).to_degrees()
    }
}

/// Sideslip `β = asin(V_a,H2 / |V_a|)` in degrees of the air-relative velocity in the
/// helicopter frame of `attitude` (positive when the air comes from the right, Stevens,
/// Lewis & Johnson 2016, Eq. 2.3-6); 0 at zero airspeed.
pub fn sideslip_deg(attitude: &Attitude, air_velocity_m_s: &Vector3<f64>) -> f64 {
    let v = air_velocity_m_s.norm();
    if v.is_nan() || v <= ZERO_AIRSPEED_M_S || !v.is_finite() {
        return 0.0;
    }
    let body = attitude.ground_to_body() * air_velocity_m_s;
    (body.y / v).clamp(-1.0, 1.0).asin().to_degrees()
}

/// Trims one flight state (module documentation) at the helicopter's nominal rotor speed.
/// `wind: None` trims with the ground velocity. Never NaN for finite input.
pub fn trim(
    helicopter: &Helicopter,
    mass_kg: f64,
    atmosphere: &Atmosphere,
    wind: Option<&Wind>,
    state: &FlightState,
) -> Trim {
    trim_at_rotor_speed(
        helicopter,
        helicopter.rotor_speed_rad_s,
        mass_kg,
        atmosphere,
        wind,
        state,
    )
}

/// As [`trim`] with the main rotor turning at `rotor_speed_rad_s` instead of the
/// helicopter's nominal speed (a scheduled or measured speed): the tip speed `Ω R` of
/// `C_T`, `μ`, the inflow and the profile power is the actual one.
pub fn trim_at_rotor_speed(
    helicopter: &Helicopter,
    rotor_speed_rad_s: f64,
    mass_kg: f64,
    atmosphere: &Atmosphere,
    wind: Option<&Wind>,
    state: &FlightState,
) -> Trim {
    let rho = air_density_at_height_kg_m3(atmosphere, state.position_m.z);
    let v_air = air_velocity_m_s(&state.velocity_m_s, state.position_m.z, wind);
    let airspeed = v_air.norm();
    let thrust = thrust_vector_n(
        mass_kg,
        &state.acceleration_m_s2,
        rho,
        helicopter.fuselage_drag_area_m2,
        &v_air,
    );
    let thrust_magnitude = thrust.norm();
    let n = tpp_normal(&thrust);
    let tip_speed = rotor_speed_rad_s * helicopter.rotor_radius_m;
    let disk_area = helicopter.disk_area_m2();
    let alpha = tpp_angle_of_attack_deg(&n, &v_air);
    let ct = thrust_coefficient(thrust_magnitude, rho, disk_area, tip_speed);
    let mu = if airspeed > ZERO_AIRSPEED_M_S {
        // |V_a - (n·V_a) n| equals |V_a| cos α_TPP without the round trip through asin.
        (v_air - n.dot(&v_air) * n).norm() / tip_speed
    } else {
        0.0
    };
    let lambda_inf = freestream_inflow_ratio(&n, &v_air, tip_speed);
    let inflow = inflow(ct, mu, lambda_inf);
    let specific_force = specific_force_m_s2(&state.acceleration_m_s2);
    let power = Power {
        induced_w: induced_power_w(
            helicopter.induced_power_factor,
            thrust_magnitude,
            inflow.induced_inflow_ratio * tip_speed,
        ),
        profile_w: profile_power_w(
            rho,
            disk_area,
            tip_speed,
            helicopter.solidity(),
            helicopter.profile_drag_coefficient,
            mu,
        ),
        parasite_w: parasite_power_w(rho, helicopter.fuselage_drag_area_m2, airspeed),
        climb_w: climb_power_w(mass_kg, specific_force.into(), v_air.into()),
    };
    let gamma_air = if airspeed > ZERO_AIRSPEED_M_S {
        (v_air.z / airspeed).clamp(-1.0, 1.0).asin().to_degrees()
    } else {
        0.0
    };
    Trim {
        keys: EmissionKeys {
            alpha_tpp_deg: alpha,
            thrust_coefficient: ct,
            advance_ratio: mu,
        },
        air_velocity_m_s: v_air,
        airspeed_m_s: airspeed,
        thrust_n: thrust,
        tpp_normal: n,
        inflow_ratio: inflow.inflow_ratio,
        induced_inflow_ratio: inflow.induced_inflow_ratio,
        inflow_regime: inflow.regime,
        power,
        load_factor: specific_force.norm() / STANDARD_GRAVITY_M_S2,
        flight_path_angle_air_deg: gamma_air,
        flight_path_angle_ground_deg: flight_path_angle_deg(&state.velocity_m_s),
        sideslip_deg: sideslip_deg(&state.attitude, &v_air),
        density_kg_m3: rho,
        rotor_speed_rad_s,
    }
}

/// Pitch and roll of the tip-path plane for a given heading: the attitude whose `-H3` axis is
/// the TPP normal `n` (Z-Y-X Euler angles of FORMAT.md, Stevens, Lewis & Johnson 2016,
/// Eq. 1.3-20 solved for `θ`, `φ` with `ψ` given).
pub fn tpp_attitude(tpp_normal: &Vector3<f64>, heading_rad: f64) -> Attitude {
    // H3 in north-east-down is -n; its components along the heading, to the right of it,
    // and down are (cos φ sin θ, -sin φ, cos φ cos θ).
    let h3_ned = Vector3::new(-tpp_normal.y, -tpp_normal.x, tpp_normal.z);
    let (s, c) = heading_rad.sin_cos();
    let forward = h3_ned.x * c + h3_ned.y * s;
    let right = -h3_ned.x * s + h3_ned.y * c;
    let down = h3_ned.z;
    let roll = (-right).clamp(-1.0, 1.0).asin();
    let pitch = forward.atan2(down);
    Attitude {
        roll_rad: roll,
        pitch_rad: pitch,
        heading_rad,
    }
}

/// Fuselage attitude of a procedure from the TPP normal and the heading: the fuselage is
/// pitched nose-up relative to the TPP by the constant forward shaft tilt `i_s`
/// (`θ = θ_TPP + i_s`), and rolled with it (`φ = φ_TPP`).
///
/// *Departure*: a simple documented model. It ignores the flapping of the
/// TPP relative to the shaft (which would grow with μ and with the fuselage pitching moment),
/// the centre-of-gravity position and the tail-rotor side force; the seed tool notes that a
/// wrong CG alone offsets θ and φ by about 3°. Keys do not depend on it; directivity does.
pub fn fuselage_attitude(
    tpp_normal: &Vector3<f64>,
    heading_rad: f64,
    shaft_tilt_rad: f64,
) -> Attitude {
    let mut a = tpp_attitude(tpp_normal, heading_rad);
    a.pitch_rad += shaft_tilt_rad;
    a
}

/// The fuselage's tilt relative to the tip-path plane, deg: the pitch attitude `θ` minus the
/// TPP's pitch `γ + α_TPP` (`γ` the air-relative flight-path angle, `α_TPP` positive with the
/// air from below the disk, DESIGN.md "Keys"), nose up positive.
pub fn fuselage_tilt_deg(pitch_deg: f64, flight_path_angle_deg: f64, alpha_tpp_deg: f64) -> f64 {
    pitch_deg - (flight_path_angle_deg + alpha_tpp_deg)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tpp_attitude_round_trips_the_normal() {
        for &(roll, pitch, heading) in &[(0.0, 0.0, 0.0), (10.0, -5.0, 90.0), (-20.0, 12.0, 250.0)]
        {
            let a = Attitude::from_degrees(roll, pitch, heading);
            let n = a.body_to_ground() * Vector3::new(0.0, 0.0, -1.0);
            let b = tpp_attitude(&n, a.heading_rad);
            assert!((a.roll_rad - b.roll_rad).abs() < 1e-12);
            assert!((a.pitch_rad - b.pitch_rad).abs() < 1e-12);
        }
    }
}
