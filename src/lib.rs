//! # hemiprint
//!
//! Ground noise footprints of helicopter procedures from a database of emission
//! hemispheres measured in flight tests, after the DLR PAVE / EC135 aeroacoustic-database
//! tool (see `ARCHITECTURE.md` and `THEORY.md`).
//!
//! The modules follow the pipeline and its layers (ARCHITECTURE.md "Layers"): [`domain`]
//! types; [`acoustics`] holds the standards; [`campaign`] files are read; [`flight`]
//! mechanics trims tracks and procedures into emission keys; [`propagation`] and
//! [`effects`] move spectra between the 1 m sphere and the microphones; [`database`] is
//! built by ingest; [`footprint`] predicts; [`validation`] compares; [`optimise`] moves a procedure's control points towards less noise; [`report`] draws;
//! [`app`] runs the jobs. The types and functions most programs start from are re-exported
//! here.

#![forbid(unsafe_code)]
#![warn(missing_docs)]
#![warn(unnameable_types)]

pub mod acoustics;
pub mod app;
pub mod campaign;
pub mod constants;
pub mod database;
pub mod domain;
pub mod effects;
pub mod flight;
pub mod footprint;
pub mod geometry;
pub mod interpolation;
pub mod io;
pub mod optimise;
pub mod propagation;
pub mod report;
pub mod source;
pub mod validation;

pub use app::{run_footprint, validate};
pub use campaign::{Campaign, CampaignError, read_campaign, write_campaign};
pub use database::{Database, IngestOptions, ingest, read_database, write_database};
pub use domain::{Atmosphere, Ground, Helicopter, Microphone, TrackSample, Wind};
pub use effects::{Effect, EffectList, PathTabulation};
pub use flight::{Procedure, Trajectory};
pub use footprint::{CarpetOptions, Predictor, Receiver, predict_carpet};
pub use validation::{LooOptions, run_loo};
