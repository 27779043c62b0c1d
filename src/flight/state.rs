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
