//! The emission database: hemispheres of band spectra on the 1 m sphere around the rotor
//! hub, in the helicopter frame, keyed by (alpha_TPP, C_T, mu) (DESIGN.md).
//!
//! [`write_database`] and [`read_database`] write and read the `.hemi` file (bincode with a
//! checked header); [`ingest`] builds a database from a campaign; [`summarise`] describes one.

mod doc32;
mod doc32_ingest;
pub(crate) mod file;
pub(crate) mod ingest;
mod inspect;
mod key_metric;

pub use doc32::{
    DEFAULT_DOC32_SCALING_FACTOR, DOC32_DEFAULT_EFFECTS, DOC32_LAYOUT_VERSION, DOC32_MAGIC,
    DOC32_REFERENCE_DISTANCE_M, DatabaseKind, Doc32Error, Doc32Hemisphere, Doc32Set,
    NORAH2_EC135_APPROACH_BELOW, hemisphere_text, icao_reference_atmosphere,
    norah2_ec135_approach_below_dba, parse_hemisphere, read_doc32_folder, write_doc32_folder,
};
pub use doc32_ingest::{
    DOC32_BIN_STEP_DEG, FlyoverBins, STEADY_MAX_ACCELERATION_M_S2, STEADY_MAX_AIRSPEED_IQR_M_S,
    STEADY_MAX_PATH_ANGLE_IQR_DEG, flight_condition,
};
pub use file::{
    DatabaseFileError, FORMAT_VERSION, LEGACY_FORMAT_VERSION, MAGIC, decode, encode, read_database,
    read_database_with, write_database,
};
pub use ingest::{
    FlightHemispheres, IngestError, IngestOptions, UncoveredRow, assemble,
    campaign_flow_resistivities, ingest, ingest_flights,
};
pub use inspect::{DatabaseSummary, Doc32Condition, FlightCount, KeyRange, summarise};
pub use key_metric::{
    ConditionBlendRecord, ConditionBlendScore, KeyCoordinate, KeyMetric, KeyMetricParseError,
    KeyMetricRecord, KeyMetricScore,
};

use crate::acoustics::bands::BandGrid;
use crate::domain::Microphone;
use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::domain::helicopter::Helicopter;
use crate::effects::EffectInfo;
use crate::interpolation::key_index::KeyNormalisation;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Provenance of a database.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DatabaseMeta {
    /// Name of the campaign it was built from.
    pub campaign_name: String,
    /// hemiprint version that built it.
    pub program_version: String,
    /// Emission-instant step used at ingest, s.
    pub emission_step_s: f64,
    /// Frame length of the campaign's levels, s.
    pub frame_s: f64,
    /// Background level of the campaign, dB.
    pub background_db: f64,
    /// Flyovers left out at ingest: an `--exclude` id as given, or `ID (track check:
    /// REASON)` for a flyover whose track failed a plausibility check
    /// ([`crate::campaign::sanity`]; the reason names file, line, column, value and limit).
    pub excluded_flights: Vec<String>,
}

/// The flight conditions of one ingested flyover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlightRecord {
    /// Flyover id.
    pub id: String,
    /// Description.
    pub description: String,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Atmosphere.
    pub atmosphere: Atmosphere,
    /// Wind.
    pub wind: Wind,
}

/// The flight state of an emission instant, kept for diagnosis and for re-propagation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct EmissionState {
    /// Rotor-hub position, G, m.
    pub position_m: [f64; 3],
    /// Ground-relative velocity, m/s.
    pub velocity_m_s: [f64; 3],
    /// Roll, pitch, heading, degrees.
    pub attitude_deg: [f64; 3],
    /// Air-relative speed, m/s.
    pub airspeed_m_s: f64,
    /// Air-relative flight-path angle, degrees (negative in descent).
    pub flight_path_angle_deg: f64,
    /// Acceleration along the ground velocity, m/s².
    pub acceleration_along_m_s2: f64,
    /// Load factor, g.
    pub load_factor: f64,
    /// Body rates (p roll, q pitch, r yaw) about H1, H2, H3, degrees/s.
    pub body_rate_deg_s: [f64; 3],
    /// Rate of change of alpha_TPP, degrees/s.
    pub alpha_tpp_rate_deg_s: f64,
    /// Sideslip, degrees.
    pub sideslip_deg: f64,
}

/// One directivity sample: the spectrum at 1 m in one direction of one hemisphere.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DirectivitySample {
    /// theta3, degrees.
    pub theta3_deg: f32,
    /// phi3, degrees, (-180, 180].
    pub phi3_deg: f32,
    /// Microphone index into [`Database::microphones`].
    pub mic: u32,
    /// Reception time at that microphone, s.
    pub reception_s: f64,
    /// Distance hub → microphone at emission, m.
    pub distance_m: f32,
    /// Doppler factor of the path.
    pub doppler_factor: f32,
    /// Band levels at 1 m, dB re 20 µPa; `NaN` = no data (missing or below background).
    pub levels_db: Vec<f32>,
}

impl DirectivitySample {
    /// The sample's emission direction `(θ3, φ3)`.
    pub fn direction(&self) -> crate::geometry::frames::Directivity {
        crate::geometry::frames::Directivity {
            theta3_deg: self.theta3_deg as f64,
            phi3_deg: self.phi3_deg as f64,
        }
    }
}

/// One hemisphere: the emission of one instant of one flyover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Hemisphere {
    /// Index into [`Database::flights`].
    pub flight: u32,
    /// Emission time on the flyover's clock, s.
    pub t_s: f64,
    /// Keys (alpha_TPP in degrees, C_T, mu).
    pub keys: [f64; 3],
    /// Flight state of the instant.
    pub state: EmissionState,
    /// Directivity samples, shared between the copies of a hemisphere (leave-one-out's
    /// fold databases and the assembled database hold the ingested samples, not copies);
    /// [`Hemisphere::samples_mut`] changes one hemisphere's own.
    pub samples: Arc<Vec<DirectivitySample>>,
}

/// The whole database.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Database {
    /// Provenance.
    pub meta: DatabaseMeta,
    /// The band grid of every spectrum.
    pub bands: BandGrid,
    /// The helicopter.
    pub helicopter: Helicopter,
    /// The effect list the database was built with; predictions apply the same list.
    pub effects: Vec<EffectInfo>,
    /// Normalisation of the keys to [-1, 1].
    pub normalisation: KeyNormalisation,
    /// The space the key index triangulates the keys in, and how it was chosen.
    pub key_metric: KeyMetricRecord,
    /// The microphones of the campaign.
    pub microphones: Vec<Microphone>,
    /// The ingested flyovers.
    pub flights: Vec<FlightRecord>,
    /// The hemispheres (of the seed kind; empty for a Doc 32 database).
    pub hemispheres: Vec<Hemisphere>,
    /// What kind of emission the database holds: the seed method's hemispheres above, or a
    /// set of ECAC Doc 32 hemispheres keyed by `(V, γ)` (stored last: a version-2 file is
    /// one of the seed kind).
    pub kind: DatabaseKind,
    /// How predictions blend an instant's conditions across key space, and how it was
    /// chosen (stored after `kind`: a version-3 file blends in dB).
    pub condition_blend: ConditionBlendRecord,
}

/// A violated database invariant.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("database invariant violated{}: {what}", place(*hemisphere, *sample))]
pub struct InvariantError {
    /// Hemisphere index, if the violation is in one.
    pub hemisphere: Option<usize>,
    /// Sample index within it, if any.
    pub sample: Option<usize>,
    /// What is wrong.
    pub what: String,
}

/// Where an invariant is violated, for the message: ` at hemisphere 3, sample 12`.
fn place(hemisphere: Option<usize>, sample: Option<usize>) -> String {
    match (hemisphere, sample) {
        (Some(h), Some(s)) => format!(" at hemisphere {h}, sample {s}"),
        (Some(h), None) => format!(" at hemisphere {h}"),
        _ => String::new(),
    }
}

impl Hemisphere {
    /// The directivity samples of this hemisphere, for changing (copied first when another
    /// hemisphere shares them).
    pub fn samples_mut(&mut self) -> &mut Vec<DirectivitySample> {
        Arc::make_mut(&mut self.samples)
    }

    /// The fuselage's tilt from the tip-path plane at its emission instant, deg
    /// ([`crate::flight::trim::fuselage_tilt_deg`] of the stored pitch, air-relative
    /// flight-path angle and α_TPP key).
    pub fn fuselage_tilt_deg(&self) -> f64 {
        crate::flight::trim::fuselage_tilt_deg(
            self.state.attitude_deg[1],
            self.state.flight_path_angle_deg,
            self.keys[0],
        )
    }
}

impl Database {
    /// Verifies the invariants: finite keys inside the normalisation range, directions on
    /// the sphere (theta3 in [0, 180], phi3 in (-180, 180]), one level per band (finite or
    /// `NaN`), valid microphone and flight indices, unique effect names.
    pub fn check(&self) -> Result<(), InvariantError> {
        let fail = |h: Option<usize>, s: Option<usize>, what: String| InvariantError {
            hemisphere: h,
            sample: s,
            what,
        };
        if self.bands.is_empty() {
            return Err(fail(None, None, "empty band grid".into()));
        }
        for (i, a) in self.effects.iter().enumerate() {
            if self.effects[i + 1..].iter().any(|b| b.name == a.name) {
                return Err(fail(None, None, format!("effect {} listed twice", a.name)));
            }
        }
        let n = self.bands.len();
        if let DatabaseKind::Doc32(set) = &self.kind {
            if !self.hemispheres.is_empty() {
                return Err(fail(
                    None,
                    None,
                    "a Doc 32 database holds no seed hemispheres".into(),
                ));
            }
            for (h, hemi) in set.hemispheres.iter().enumerate() {
                hemi.check_grid(n).map_err(|e| {
                    fail(
                        Some(h),
                        None,
                        format!("Doc 32 hemisphere {}: {e}", hemi.name),
                    )
                })?;
                let distance = hemi.reference_distance_m;
                if !(distance.is_finite() && distance > 0.0) {
                    return Err(fail(
                        Some(h),
                        None,
                        format!("reference distance {distance} m"),
                    ));
                }
            }
            set.condition_index()
                .map_err(|e| fail(None, None, format!("Doc 32 conditions: {e}")))?;
        }
        for (h, hemi) in self.hemispheres.iter().enumerate() {
            if !hemi.keys.iter().all(|k| k.is_finite()) {
                return Err(fail(
                    Some(h),
                    None,
                    format!("non-finite key {:?}", hemi.keys),
                ));
            }
            let q = self.normalisation.normalised_key(hemi.keys);
            if q.iter().any(|x| !(-1.0 - 1e-9..=1.0 + 1e-9).contains(x)) {
                return Err(fail(
                    Some(h),
                    None,
                    format!("key {:?} outside the normalisation range", hemi.keys),
                ));
            }
            if hemi.flight as usize >= self.flights.len() {
                return Err(fail(Some(h), None, format!("flight index {}", hemi.flight)));
            }
            for (s, sample) in hemi.samples.iter().enumerate() {
                let on_sphere = (0.0..=180.0).contains(&sample.theta3_deg)
                    && sample.phi3_deg > -180.0
                    && sample.phi3_deg <= 180.0;
                if !on_sphere {
                    return Err(fail(
                        Some(h),
                        Some(s),
                        format!(
                            "direction ({}, {}) outside the sphere",
                            sample.theta3_deg, sample.phi3_deg
                        ),
                    ));
                }
                if sample.mic as usize >= self.microphones.len() {
                    return Err(fail(
                        Some(h),
                        Some(s),
                        format!("microphone index {}", sample.mic),
                    ));
                }
                if sample.levels_db.len() != n {
                    return Err(fail(
                        Some(h),
                        Some(s),
                        format!("{} levels for {} bands", sample.levels_db.len(), n),
                    ));
                }
                if sample.levels_db.iter().any(|l| l.is_infinite()) {
                    return Err(fail(Some(h), Some(s), "infinite level".into()));
                }
            }
        }
        Ok(())
    }
}
