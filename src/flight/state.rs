//! The flight state the trim works on: where the rotor hub is, how it moves, how it is
//! oriented, at one instant.
//!
//! Positions and velocities are in the ground frame G of FORMAT.md (`x` east, `y` north,
//! `z` up, metres); velocities and accelerations are ground-relative. Body rates are in the
//! helicopter frame H (H1 nose, H2 starboard, H3 down).
//!
//! ```
//! use hemiprint::flight::FlightState;
//! use nalgebra::Vector3;
//! let s = FlightState::steady(Vector3::new(0.0, 0.0, 150.0), Vector3::new(40.0, 0.0, 0.0));
//! assert_eq!(s.acceleration_m_s2, Vector3::zeros());
//! assert!((s.ground_speed_m_s() - 40.0).abs() < 1e-12);
//! ```

use crate::geometry::frames::Attitude;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// The state of the helicopter at one instant.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlightState {
    /// Time, s.
    pub t_s: f64,
    /// Rotor-hub position in G (east, north, up), m.
    pub position_m: Vector3<f64>,
    /// Ground-relative velocity in G, m/s.
    pub velocity_m_s: Vector3<f64>,
    /// Ground-relative acceleration in G, m/s².
    pub acceleration_m_s2: Vector3<f64>,
    /// Attitude of the helicopter frame H (measured, or from the trim for procedures).
    pub attitude: Attitude,
    /// Body rates `(p, q, r)` about H1, H2, H3, rad/s (may be zero when unknown).
    pub angular_rate_rad_s: Vector3<f64>,
}

impl FlightState {
    /// A steady, unaccelerated state at `t = 0` with level attitude, heading north and no
    /// rotation (a convenience for tests and benchmarks).
    pub fn steady(position_m: Vector3<f64>, velocity_m_s: Vector3<f64>) -> FlightState {
        FlightState {
            t_s: 0.0,
            position_m,
            velocity_m_s,
            acceleration_m_s2: Vector3::zeros(),
            attitude: Attitude::default(),
            angular_rate_rad_s: Vector3::zeros(),
        }
    }

    /// The attitude of the ECAC Doc 32 hemisphere frame (x forward, y starboard, z down) of
    /// this state: heading `Θ = atan2(v_x, v_y)` of the ground track, bank `Φ = atan(K V_g² /
    /// g)` of the coordinated turn with the track's curvature `K = (dΘ/dt) / V_g`, and no
    /// pitch (NORAH2 modelling guidance Eq. 18-20 and §A.3.4; Doc 32 Eq. 8-9: the pitch
    /// attitude is implicit in the hemispheres). Without horizontal speed: heading north,
    /// no bank.
    pub fn track_frame_attitude(&self) -> Attitude {
        let (v, a) = (&self.velocity_m_s, &self.acceleration_m_s2);
        let v_g = v.x.hypot(v.y);
        if v_g.is_nan() || v_g <= 1e-9 {
            return Attitude::default();
        }
        let heading = v.x.atan2(v.y).rem_euclid(std::f64::consts::TAU);
        // dΘ/dt with Θ clockwise from north: (v_y a_x − v_x a_y) / V_g²; K V_g² = (dΘ/dt) V_g.
        let turn_rate = (v.y * a.x - v.x * a.y) / (v_g * v_g);
        let bank = (turn_rate * v_g / crate::constants::STANDARD_GRAVITY_M_S2).atan();
        Attitude {
            roll_rad: if bank.is_finite() { bank } else { 0.0 },
            pitch_rad: 0.0,
            heading_rad: heading,
        }
    }

    /// Ground speed `|V_g|`, m/s.
    pub fn ground_speed_m_s(&self) -> f64 {
        self.velocity_m_s.norm()
    }

    /// Horizontal ground speed `sqrt(V_x² + V_y²)`, m/s.
    pub fn horizontal_ground_speed_m_s(&self) -> f64 {
        self.velocity_m_s.x.hypot(self.velocity_m_s.y)
    }

    /// Acceleration along the ground velocity, `a · V_g / |V_g|`, m/s² (0 at rest).
    pub fn acceleration_along_m_s2(&self) -> f64 {
        let v = self.velocity_m_s;
        let speed = v.norm();
        if speed > 0.0 {
            self.acceleration_m_s2.dot(&v) / speed
        } else {
            0.0
        }
    }
}

#[cfg(test)]
mod track_frame_tests {
    use super::*;
    use crate::geometry::frames::directivity_of_ground_vector;

    #[test]
    fn the_track_frame_heads_along_the_track_and_banks_into_the_turn() {
        // Flying east, turning right (towards south) at 0.1 g: heading 90°, bank atan(0.1).
        let g = crate::constants::STANDARD_GRAVITY_M_S2;
        let mut s = FlightState::steady(Vector3::zeros(), Vector3::new(40.0, 0.0, -3.0));
        s.acceleration_m_s2 = Vector3::new(0.0, -0.1 * g, 0.0);
        let a = s.track_frame_attitude();
        assert!((a.heading_rad.to_degrees() - 90.0).abs() < 1e-12);
        assert!((a.roll_rad - 0.1f64.atan()).abs() < 1e-12);
        assert_eq!(a.pitch_rad, 0.0);
        // A descent keeps no pitch: straight below is theta3 0.
        let level = FlightState::steady(Vector3::zeros(), Vector3::new(0.0, 30.0, -5.0))
            .track_frame_attitude();
        let d = directivity_of_ground_vector(&level, &Vector3::new(0.0, 0.0, -1.0));
        assert!(d.theta3_deg.abs() < 1e-9);
        let hover = FlightState::steady(Vector3::zeros(), Vector3::zeros());
        assert_eq!(hover.track_frame_attitude(), Attitude::default());
    }
}
