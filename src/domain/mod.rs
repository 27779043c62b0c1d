//! Shared domain types: the rotorcraft, the atmosphere and wind, a ground microphone, the
//! rotor-hub track and rasters over the ground (ESRI ASCII grids). Every layer above uses
//! them; they depend only on [`crate::constants`], [`crate::geometry`] and [`crate::io`]
//! (to read files).

pub(crate) mod atmosphere;
pub(crate) mod helicopter;
pub(crate) mod microphone;
pub(crate) mod raster;
pub(crate) mod track;

pub use atmosphere::{Atmosphere, Wind};
pub use helicopter::{
    Helicopter, HelicopterValueError, MAX_BLADES, MAX_SOLIDITY, RotorSpeedSchedule,
    ScheduleVariable, piecewise_linear,
};
pub use microphone::{
    CONCRETE_FLOW_RESISTIVITY_KPA_S_M2, GRASS_FLOW_RESISTIVITY_KPA_S_M2, Ground, Microphone,
};
pub use raster::{MAX_RASTER_CELLS, Raster, RasterError};
pub use track::TrackSample;
