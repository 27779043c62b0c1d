//! Flight mechanics: the helicopter, the quasi-steady trim to emission keys, trajectories
//! from control points and from measured tracks, flyability and comfort, the procedure file
//! and the `fly` job.
//!
//! Data flow: a [`procedure::Procedure`] (or a measured track) becomes a
//! [`trajectory::Trajectory`]; its [`state::FlightState`]s are trimmed by [`trim::trim`]
//! into [`trim::EmissionKeys`] and the rest of [`trim::Trim`]; [`flyability`] checks them;
//! the `fly` job (`app::fly`) writes the emission-parameter history and its plots.

pub mod bezier;
pub mod density;
pub mod flyability;

pub mod helicopter_file;
pub mod inflow;
pub mod power;
pub mod procedure;
pub mod smoothing;
pub mod state;
pub mod toml_input;
pub mod trajectory;
pub mod trim;
