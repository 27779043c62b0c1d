//! Shared domain types: the rotorcraft, the atmosphere and wind, a ground microphone and
//! the rotor-hub track. Every layer above uses them; they depend only on
//! [`crate::constants`] and [`crate::geometry`].

pub mod atmosphere;
pub mod helicopter;
pub mod microphone;
pub mod track;

pub use atmosphere::{Atmosphere, Wind};
pub use helicopter::Helicopter;
pub use microphone::{
    CONCRETE_FLOW_RESISTIVITY_KPA_S_M2, GRASS_FLOW_RESISTIVITY_KPA_S_M2, Ground, Microphone,
};
pub use track::TrackSample;
