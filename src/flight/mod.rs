//! Flight mechanics: the helicopter, the quasi-steady trim to emission keys, trajectories
//! from control points and from measured tracks, flyability and comfort, the procedure file
//! and the `fly` job.
//!
//! Data flow: a [`Procedure`] (or a measured track) becomes a [`Trajectory`]; its
//! [`FlightState`]s are trimmed by [`trim()`] into [`EmissionKeys`] and the rest of
//! [`Trim`]; [`check_flyability`] checks them; the `fly` job (`app::fly`) writes the
//! emission-parameter history and its plots.

mod bezier;
pub mod density;
pub(crate) mod flyability;
mod helicopter_file;
pub(crate) mod inflow;
mod power;
pub(crate) mod procedure;
mod smoothing;
pub(crate) mod state;
mod toml_input;
pub(crate) mod trajectory;
pub(crate) mod trim;

pub use bezier::BSpline;
pub use density::{MIN_DENSITY_KG_M3, air_density_at_height_kg_m3, pressure_at_height_kpa};
pub use flyability::{
    FlyabilityLimits, FlyabilityReport, MAX_BLADE_LOADING, MAX_DISK_LOADING_N_M2, Measure,
    Violation, ViolationInterval, ViolationKind, check_flyability, vrs_plane_speeds_m_s,
};
pub use helicopter_file::{DEFAULT_SHAFT_TILT_DEG, HelicopterFileError};
pub use inflow::{InflowRegime, InflowSolution, inflow};
pub use power::{Power, profile_power_w};
pub use procedure::{CHECK_STEP_S, Carpet, GridCarpet, Outputs, Procedure, ProcedureError};
pub use smoothing::{
    AdaptiveWindow, DEFAULT_HALF_WINDOW_S, Differentiator, adaptive_derivatives, noise_sigma,
    polynomial_derivatives, smoothed_derivatives,
};
pub use state::FlightState;
pub use trajectory::{
    ControlPoint, EmissionRefinement, MAX_EMISSION_INSTANTS, Trajectory, TrajectoryError,
    TrimContext, body_rates_rad_s,
};
pub use trim::{EmissionKeys, Trim, fuselage_attitude, trim};
