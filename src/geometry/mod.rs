//! Frames, directivity angles and retarded time.

pub(crate) mod frames;
pub(crate) mod retarded;

pub use frames::{
    Attitude, Directivity, directivity_of_body_vector, directivity_of_ground_vector,
    heading_unit_vector,
};
pub use retarded::{RetardedTimeError, SampledPath, SourcePath, emission_time_s, reception_time_s};
