//! In-memory form of a `hemiprint-campaign/1` campaign (FORMAT.md).
//!
//! The reader fills these types, the writer writes them, and every later stage (trim,
//! ingest, validation, the virtual flight test) works on them.

use crate::acoustics::bands::BandGrid;
use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::domain::helicopter::Helicopter;
use crate::domain::microphone::Microphone;
use crate::domain::track::TrackSample;
use serde::{Deserialize, Serialize};

/// The exact `format` string of FORMAT.md.
pub const FORMAT_NAME: &str = "hemiprint-campaign/1";

/// A whole campaign.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Campaign {
    /// Free-text name (`campaign.toml` `name`).
    pub name: String,
    /// The one-third-octave bands present in every `levels.csv`.
    pub bands: BandGrid,
    /// Frame length of a levels row, s (`[measurement] frame_s`).
    pub frame_s: f64,
    /// Background level, dB: a band level at or below it carries no information.
    pub background_db: f64,
    /// The rotorcraft.
    pub helicopter: Helicopter,
    /// The ground array, in file order.
    pub microphones: Vec<Microphone>,
    /// The flyovers, ordered by id as text.
    pub flights: Vec<Flight>,
}

impl Campaign {
    /// Index of the microphone with `id`.
    pub fn microphone_index(&self, id: &str) -> Option<usize> {
        self.microphones.iter().position(|m| m.id == id)
    }

    /// The flyover with `id`.
    pub fn flight(&self, id: &str) -> Option<&Flight> {
        self.flights.iter().find(|f| f.id == id)
    }

    /// The first of `ids` that names no flyover of the campaign.
    pub fn unknown_flight<'a>(&self, ids: &'a [String]) -> Option<&'a String> {
        ids.iter().find(|id| self.flight(id).is_none())
    }
}

/// One flyover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Flight {
    /// Id, equal to its folder name.
    pub id: String,
    /// Free-text description.
    pub description: String,
    /// Mass, kg, constant over the flyover.
    pub mass_kg: f64,
    /// Atmosphere at the ground.
    pub atmosphere: Atmosphere,
    /// Wind profile.
    pub wind: Wind,
    /// Rotor-hub track.
    pub track: Vec<TrackSample>,
    /// Measured band levels.
    pub levels: Levels,
}

/// The `levels.csv` of a flyover: one row per (reception time, microphone), band levels in
/// dB re 20 µPa, unweighted. Stored flat, row-major, as `f32` (the files carry 0.01 dB);
/// a missing value (empty field) is `NaN`. Values at or below the background are kept as
/// read; later stages treat them as no data.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct Levels {
    /// Number of bands per row.
    pub band_count: usize,
    /// Reception time of each row (frame centre), s.
    pub t_s: Vec<f64>,
    /// Microphone of each row, as an index into [`Campaign::microphones`].
    pub mic: Vec<u32>,
    /// Levels, `values[row * band_count + band]`, dB; `NaN` = missing.
    pub values: Vec<f32>,
    /// File line of each row as read (a dropped duplicate or a blank line shifts them);
    /// empty for levels built in memory, whose row `i` is taken to be on line `i + 2`.
    #[serde(default)]
    pub lines: Vec<u32>,
}

impl Levels {
    /// Empty levels for `band_count` bands.
    pub fn new(band_count: usize) -> Levels {
        Levels {
            band_count,
            ..Default::default()
        }
    }

    /// Number of rows.
    pub fn len(&self) -> usize {
        self.t_s.len()
    }

    /// True when there are no rows.
    pub fn is_empty(&self) -> bool {
        self.t_s.is_empty()
    }

    /// Appends one row; `levels_db.len()` must equal `band_count`.
    pub fn push(&mut self, t_s: f64, mic: u32, levels_db: &[f32]) {
        debug_assert_eq!(levels_db.len(), self.band_count);
        self.t_s.push(t_s);
        self.mic.push(mic);
        self.values.extend_from_slice(levels_db);
    }

    /// Band levels of row `i`.
    pub fn row(&self, i: usize) -> &[f32] {
        &self.values[i * self.band_count..(i + 1) * self.band_count]
    }

    /// File line number (1-based, header on line 1) of row `i`, for messages: the line it
    /// was read from, or `i + 2` for levels built in memory.
    pub fn line_of_row(&self, i: usize) -> usize {
        self.lines.get(i).map_or(i + 2, |&l| l as usize)
    }
}
