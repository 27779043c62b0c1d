//! # hemiprint
//!
//! Ground noise footprints of helicopter procedures from a database of emission
//! hemispheres measured in flight tests, after the DLR PAVE / EC135 aeroacoustic-database
//! tool (see `ARCHITECTURE.md` and `THEORY.md`).
//!
//! The modules follow the pipeline: [`campaign`] files are read; [`flight`] mechanics trims
//! tracks and procedures into emission keys; [`acoustics`] holds the standards;
//! [`propagation`] and [`effects`] move spectra between the 1 m sphere and the microphones.

#![forbid(unsafe_code)]
#![warn(missing_docs)]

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
pub mod propagation;
pub mod report;
pub mod source;
pub mod validation;
