//! Footprints: the prediction core through the whole runtime path, metrics, EPNL, outputs.
//!
//! Assertions are against analytic fields (a database whose samples are a linear field in
//! key and direction must give that field back at the receivers, with independently
//! computed spreading), against the measurement (a flyover repeated from its own track
//! reproduces its measured SEL), against ICAO's own tables and worked example (EPNL), and
//! against file-format rules (ESRI header, GeoJSON that parses, nothing written on error).

mod analytic;
mod carpet;
mod carpet_compare;
mod determinism;
mod epnl;
mod flyability;
mod ground_map;
mod outputs;
mod repeat;
mod tabulated;
