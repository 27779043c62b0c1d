//! The rotor and its wake as the `transient-wake` effect needs them: the rotor geometry and
//! operating state in the rotor frame (`rotor.rs`: [`RotorGeometry`], [`RotorOperatingState`]),
//! the Beddoes prescribed wake (`beddoes_wake.rs`: [`WakeParameters`],
//! [`steady_vortex_position_r`]) and its FRAME-D dynamic extension (`frame_d.rs`:
//! [`StateHistory`], [`dynamic_vortex_position_r`]).
//!
//! The rotor's noise radiation (Farassat 1A, blade loads, BVI, broadband, tail rotor) that
//! the virtual flight test writes its campaigns with lives in its own crate,
//! `tools/rotor-radiation`.
//!
//! References: Beddoes, "A Wake Model for High Resolution Airloads" (1985); the seed paper's
//! FRAME-D (Greenwood, Schmitz & Sickenberger, Appendix); see `THEORY.md section 7`.

pub(crate) mod beddoes_wake;
pub(crate) mod frame_d;
pub(crate) mod rotor;

pub use beddoes_wake::{
    LongitudinalInflow, WakeDrivers, WakeParameters, beddoes_eq5_height_r, core_radius_r,
    steady_vortex_position_r, vatistas_swirl_velocity_m_s, vortex_circulation_m2_s,
};
pub use frame_d::{StateHistory, StateSample, WakeGrid, dynamic_vortex_position_r};
pub use rotor::{
    RotorFrame, RotorGeometry, RotorOperatingState, coning_angle_rad, even_blade_offsets_rad,
    glauert_inflow_ratio, tpp_wake_angle_rad,
};

/// Errors of the source models.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SourceError {
    /// An input value is outside what the models accept; fix the named field.
    #[error("source input `{name}` = {value}: expected {expected}")]
    InvalidParameter {
        /// The field.
        name: &'static str,
        /// The value found.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A blade element or the hub moves at or near the speed of sound towards the observer
    /// (`1 − M_r ≤ 0.02`): the compact subsonic model does not apply. Reduce the tip or
    /// flight speed.
    #[error("the compact source is (near) sonic towards direction {direction_index}")]
    NearSonic {
        /// Index of the direction in the caller's list.
        direction_index: usize,
    },
    /// A state history is empty or its times are not strictly increasing.
    #[error("state history: {reason}")]
    BadHistory {
        /// What is wrong.
        reason: &'static str,
    },
}
