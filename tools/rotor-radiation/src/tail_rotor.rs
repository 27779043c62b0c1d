//! Tail-rotor harmonics with the main rotor's compact Formulation 1A machinery.
//!
//! The anti-torque rotor is a [`RotorGeometry`] placed in H; its thrust balances the main
//! rotor torque, `T_tr = Q_mr / l_tr` with `l_tr` the distance from the main-rotor shaft
//! (a yaw moment balance about the main shaft), and points to port for a
//! main rotor turning clockwise seen from above (the reaction torque yaws the nose left). Its
//! air velocity is the main hub's (the yaw rate's contribution is neglected), its inflow is
//! Glauert's, its blades do not flap. The loads and radiation are those of
//! [`crate::blade_loads`] and [`crate::farassat_1a`].
//!
//! Default geometry ([`TailRotor::ec135_fenestron_like`]): a ten-bladed, 1.0 m diameter
//! shrouded fan turning at a 185 m/s tip speed, 5.9 m behind and 1.0 m below the main hub,
//! evenly spaced blades. These are round EC135-like numbers, not manufacturer data. The duct
//! (its shielding, its share of the thrust and the rotor-stator interaction tones of a real
//! fenestron) is **not** modelled: the result is the harmonic noise of an open rotor of the
//! same size and loading.

use hemiprint::source::{RotorGeometry, even_blade_offsets_rad};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// A tail rotor: its geometry and its moment arm about the main-rotor shaft.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TailRotor {
    /// The rotor (its `hub_position_body_m` is relative to the main hub, in H).
    pub geometry: RotorGeometry,
    /// Moment arm `l_tr` about the main-rotor shaft, m.
    pub moment_arm_m: f64,
}

impl TailRotor {
    /// The EC135-fenestron-like default of the module documentation.
    pub fn ec135_fenestron_like() -> TailRotor {
        let radius_m = 0.5;
        let tip_speed_m_s = 185.0;
        TailRotor {
            geometry: RotorGeometry {
                radius_m,
                rotor_speed_rad_s: tip_speed_m_s / radius_m,
                blades: 10,
                chord_m: 0.06,
                root_cutout_fraction: 0.4,
                thickness_ratio_root: 0.12,
                thickness_ratio_tip: 0.10,
                profile_drag_coefficient: 0.01,
                lock_number: 0.0,
                lift_curve_slope_per_rad: 5.73,
                counter_clockwise_about_thrust: true,
                blade_azimuth_offsets_rad: even_blade_offsets_rad(10),
                hub_position_body_m: Vector3::new(-5.9, 0.0, 1.0),
            },
            moment_arm_m: 5.9,
        }
    }

    /// Tail-rotor thrust `T_tr = Q_mr / l_tr`, N.
    pub fn thrust_n(&self, main_rotor_torque_n_m: f64) -> f64 {
        main_rotor_torque_n_m.abs() / self.moment_arm_m
    }

    /// Thrust direction in H: port (`−H2`) when the main rotor turns clockwise seen from
    /// above, starboard otherwise.
    pub fn thrust_direction_body(main_rotor_counter_clockwise: bool) -> Vector3<f64> {
        if main_rotor_counter_clockwise {
            Vector3::y()
        } else {
            -Vector3::y()
        }
    }
}
