//! Flight mechanics: trim against hand-derived cases, trajectories, the track differentiator,
//! flyability, the procedure file and the examples.

mod differentiator;
mod emission_instants;
mod examples;
mod flyability;
mod procedure;
mod track;
mod trajectory;
mod trim;

use hemiprint::domain::{Atmosphere, Helicopter};
use hemiprint::flight::{FlightState, Trim, trim};
use nalgebra::Vector3;

/// ISA sea level, no lapse: ρ = 1.225 kg/m³.
pub fn sea_level() -> Atmosphere {
    Atmosphere::default()
}

/// Trim of a state at the ground plane (z = 0) in still air, EC135-like at `mass_kg`.
pub fn trim_at(mass_kg: f64, velocity: Vector3<f64>, acceleration: Vector3<f64>) -> Trim {
    let mut s = FlightState::steady(Vector3::zeros(), velocity);
    s.acceleration_m_s2 = acceleration;
    trim(&Helicopter::ec135_like(), mass_kg, &sea_level(), None, &s)
}

/// Ground velocity of speed `v` along +x (east) at flight-path angle `gamma_deg`.
pub fn velocity_east(v: f64, gamma_deg: f64) -> Vector3<f64> {
    let g = gamma_deg.to_radians();
    Vector3::new(v * g.cos(), 0.0, v * g.sin())
}
