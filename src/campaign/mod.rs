//! The `hemiprint-campaign/1` measurement format (FORMAT.md): model, reader and writer.
//!
//! [`read_campaign`] reads a campaign folder into a [`Campaign`] (with warnings), checking
//! everything FORMAT.md requires and naming file, line and column or key of any problem
//! ([`CampaignError`]); [`write_campaign`] writes one deterministically and atomically.
//! The per-file parsers (`parse_*`) are public for ingest and the fuzz target.

pub(crate) mod error;
pub(crate) mod model;
pub(crate) mod reader;
pub mod sanity;
mod writer;

pub use error::{CampaignError, CampaignWarning, Location, Place};
pub use model::{Campaign, Flight, Levels};
pub use reader::{
    CampaignRead, CampaignToml, FlightToml, MicrophoneIndex, parse_campaign_toml,
    parse_flight_toml, parse_helicopter_toml, parse_levels, parse_microphones, parse_track,
    parse_track_with_lines, read_campaign, read_campaign_with,
};
pub use sanity::{
    ExcludedFlight, MAX_ATTITUDE_GLITCH_S, MAX_ATTITUDE_RATE_DEG_S, TrackLimits,
    attitude_change_deg, repair_attitude_glitches, screen_track, screen_track_at,
};
pub use writer::write_campaign;
