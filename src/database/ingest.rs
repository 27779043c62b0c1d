//! Ingest: back-propagate a campaign onto 1 m hemispheres keyed by (alpha_TPP, C_T, mu).
//!
//! For each flyover (in parallel, deterministic), the measured track becomes a trajectory
//! ([`Trajectory::from_track`], smoothed derivatives); emission instants are taken every
//! `emission_step_s` over the track; at each instant the state is trimmed into keys with the
//! model's trim options, and for each microphone:
//!
//! 1. the path terms of the model's effects give the travel time and the reception time
//!    `t_r = τ + T(τ)` (straight rays: `|x − y(τ)|/c`);
//! 2. the measured band levels at `t_r` are interpolated between the two frames of that
//!    microphone whose centres bracket `t_r` (both must exist, be finite and above the
//!    background, and lie at most 1.5 frames apart): each frame is an Leq, so the
//!    instantaneous energy is that of the quadratic whose frame means are the frame and its
//!    two neighbours' ([`frame_mean_quadratic_energy`]), the two frames' quadratics blended
//!    linearly; where a neighbour is missing the two frames' energies are interpolated
//!    linearly. A band at or below `background_db`, or missing, is no data (`NaN`), never a
//!    number;
//! 3. the directivity `(θ3, φ3)` is that of the launch direction in the track's attitude;
//! 4. the level terms of the effects are removed ([`crate::propagation::Propagator::backward_levels`]); the
//!    sample keeps its own Doppler factor, so that a prediction at the same path is exact
//!    and a prediction at another path re-maps by the ratio of factors only (THEORY.md 3.4).
//!
//! **Shadow rule.** A sample whose path the model flags as an acoustic shadow
//! (`ray.shadow`: no eigenray, set only by `wind-refraction`) is not used. In the shadow the
//! field is diffracted and scattered, not a ray's: the model's shadow attenuation is a
//! stated rough rule (THEORY.md section 10 §5), good to several dB at best, and a level
//! back-propagated through it carries no reliable emission information, while every
//! prediction made from the hemisphere would inherit its error. Such samples are counted
//! ([`FlightHemispheres::shadow_samples`]), not stored; a forward prediction into a shadow
//! keeps its flag and its attenuation. Without `wind-refraction` no path is a shadow and
//! ingest is unchanged. Measured on the hidden wind-refraction campaign (THEORY.md section
//! 10 §5): of the 27 214 samples stored without the rule, 3 995 were in the model's shadow,
//! 3 969 of them in the truth's shadow too, where the model's 1 kHz spreading and shadow
//! loss differed from the truth's by −7.0 dB on average (rms 9.9 dB); with it 4 174 samples
//! are left out (also at instants not stored) and 23 204 stored.
//!
//! Coverage rule (documented thresholds, [`IngestOptions`]): a sample needs at least
//! `min_bands` bands with data; a hemisphere needs at least `min_samples` samples seen from
//! at least `min_elevation_deg` above their microphone's horizon (far instants, whose
//! samples all graze the ground, are not stored). Instants
//! that fail are not stored (the array does not see them well enough).

use super::{Database, DatabaseMeta, DirectivitySample, EmissionState, FlightRecord, Hemisphere};
use super::{KeyMetric, KeyMetricRecord};
use crate::campaign::model::{Campaign, Flight};
use crate::effects::{EffectError, EffectList, KeyContext, PropagationSetup};
use crate::flight::trajectory::{Trajectory, TrajectoryError};
use crate::geometry::frames::directivity_of_ground_vector;
use crate::geometry::retarded::{RetardedTimeError, SampledPath, emission_time_s};
use crate::interpolation::BlendDomain;
use crate::interpolation::key_index::KeyNormalisation;
use crate::propagation::PathGeometry;
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Ingest options.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct IngestOptions {
    /// Emission-instant step, s (default 0.5).
    pub emission_step_s: f64,
    /// Minimum number of bands with data for a sample to be kept (default 3).
    pub min_bands: usize,
    /// Minimum number of samples for a hemisphere to be kept (default 6).
    pub min_samples: usize,
    /// Elevation of the source seen from a microphone, degrees, that at least
    /// `min_samples` samples of a hemisphere must reach (default 15: the seed tool's ground
    /// calibration starts at 15° incidence). It keeps the instants the array sees from
    /// below and drops far instants whose samples all lie near the horizon; lower samples
    /// of a kept hemisphere stay (they cover the far field's directions).
    pub min_elevation_deg: f64,
    /// Flyover ids to leave out.
    pub exclude: Vec<String>,
    /// The key metric stored in the database (default the seed's; `hemiprint ingest`
    /// replaces it by the one its cross-validation chooses unless `--key-metric` is given).
    pub key_metric: KeyMetric,
    /// The blend across conditions stored in the database (default dB, the seed's;
    /// `hemiprint ingest` chooses it with the key metric unless `--condition-blend` is
    /// given).
    pub condition_blend: BlendDomain,
}

impl Default for IngestOptions {
    fn default() -> Self {
        IngestOptions {
            emission_step_s: 0.5,
            min_bands: 3,
            min_samples: 6,
            min_elevation_deg: 15.0,
            exclude: Vec::new(),
            key_metric: KeyMetric::SEED,
            condition_blend: BlendDomain::Decibel,
        }
    }
}

/// Why ingest fails.
#[derive(Debug, thiserror::Error)]
pub enum IngestError {
    /// The effect list cannot be prepared.
    #[error(transparent)]
    Effect(#[from] EffectError),
    /// A flyover's track is not usable.
    #[error("flight {flight}: track: {source}")]
    Track {
        /// Flyover id.
        flight: String,
        /// Why.
        source: TrajectoryError,
    },
    /// A flyover's track is not usable for retarded time.
    #[error("flight {flight}: {source}")]
    Path {
        /// Flyover id.
        flight: String,
        /// Why.
        source: RetardedTimeError,
    },
    /// An option is out of range.
    #[error("ingest option: {0}")]
    Option(String),
    /// `--exclude` names a flyover that is not in the campaign.
    #[error("--exclude {0}: no such flyover in the campaign")]
    UnknownExclude(String),
    /// No hemisphere met the coverage rule.
    #[error(
        "no emission instant met the coverage rule (>= {min_samples} microphones with >= {min_bands} bands above the background)"
    )]
    Empty {
        /// Threshold.
        min_samples: usize,
        /// Threshold.
        min_bands: usize,
    },
    /// The keys cannot be normalised.
    #[error("key normalisation: {0}")]
    Normalisation(String),
}

/// A level row that no emission instant of the track can explain (FORMAT.md: reported as a
/// warning per row skipped, with a count at the end).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct UncoveredRow {
    /// Flyover id.
    pub flight: String,
    /// Line in its levels.csv (1-based, header on line 1).
    pub line: usize,
    /// Reception time of the row, s.
    pub t_s: f64,
}

/// The hemispheres of one flyover, before assembly into a database.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlightHemispheres {
    /// The flyover's conditions.
    pub record: FlightRecord,
    /// Its hemispheres (`flight` index is patched at assembly).
    pub hemispheres: Vec<Hemisphere>,
    /// Level rows whose emission time lies outside the track.
    pub uncovered_rows: Vec<UncoveredRow>,
    /// Samples with data that were not used because the model's path to their microphone
    /// is an acoustic shadow (module documentation, "Shadow rule").
    #[serde(default)]
    pub shadow_samples: usize,
}

/// The distinct ground flow resistivities of a campaign's microphones.
pub fn campaign_flow_resistivities(campaign: &Campaign) -> Vec<f64> {
    let mut out: Vec<f64> = Vec::new();
    for m in &campaign.microphones {
        let s = m.ground.flow_resistivity_kpa_s_m2();
        if !out.contains(&s) {
            out.push(s);
        }
    }
    out
}

/// Per-microphone frame index of a flyover's levels: for each microphone, (time, row)
/// sorted by time.
fn frames_by_microphone(flight: &Flight, microphones: usize) -> Vec<Vec<(f64, usize)>> {
    let mut by_mic = vec![Vec::new(); microphones];
    for (row, (&t, &mic)) in flight.levels.t_s.iter().zip(&flight.levels.mic).enumerate() {
        if let Some(v) = by_mic.get_mut(mic as usize) {
            v.push((t, row));
        }
    }
    for v in &mut by_mic {
        v.sort_by(|a, b| a.0.total_cmp(&b.0));
    }
    by_mic
}

/// Measured band levels at reception time `t_r`, the instantaneous level that the frames'
/// Leqs imply (module docs, step 2): per band, the blend `(1 − w) Q_k(t_r) + w Q_{k+1}(t_r)`
/// of the frame-mean-matching quadratics ([`frame_mean_quadratic_energy`]) of the two
/// frames `k`, `k + 1` whose centres bracket `t_r` (`w` the position between them), or the
/// linear interpolation of the two frames' energies where a quadratic is not defined (a
/// recording's first or last frame, a gap, a band missing or at the background in a
/// neighbour) or not positive. `None` when no bracketing pair exists.
fn measured_at(
    flight: &Flight,
    frames: &[(f64, usize)],
    t_r: f64,
    frame_s: f64,
    background_db: f64,
) -> Option<Vec<f64>> {
    let i = frames.partition_point(|(t, _)| *t <= t_r);
    if i == 0 || i >= frames.len() {
        // Exactly on the last frame centre.
        if i == frames.len() && i > 0 && (frames[i - 1].0 - t_r).abs() < 1e-9 {
            let row = flight.levels.row(frames[i - 1].1);
            return Some(row.iter().map(|&l| clean(l, background_db)).collect());
        }
        return None;
    }
    let (t0, r0) = frames[i - 1];
    let t1 = frames[i].0;
    if t1 - t0 > 1.5 * frame_s || t1 <= t0 {
        return None;
    }
    let w = (t_r - t0) / (t1 - t0);
    // Frame k's quadratic needs its two neighbours on the frame grid (the same for every
    // band): the grid step `h`, or `None`.
    let grid_step = |k: usize| -> Option<f64> {
        let (tm, tc, tp) = (
            frames.get(k.checked_sub(1)?)?.0,
            frames[k].0,
            frames.get(k + 1)?.0,
        );
        let h = 0.5 * (tp - tm);
        ((tc - tm - h).abs() <= 1e-6 * h && h <= 1.5 * frame_s).then_some(h)
    };
    let (h0, h1) = (grid_step(i - 1), grid_step(i));
    let rows: [Option<&[f32]>; 4] = [
        i.checked_sub(2).map(|j| flight.levels.row(frames[j].1)),
        Some(flight.levels.row(frames[i - 1].1)),
        Some(flight.levels.row(frames[i].1)),
        frames.get(i + 1).map(|f| flight.levels.row(f.1)),
    ];
    let bands = flight.levels.row(r0).len();
    Some(
        (0..bands)
            .map(|b| {
                // The energies of frames i − 2 ..= i + 1 in this band (`None`: no data).
                let e: [Option<f64>; 4] = rows.map(|r| {
                    let l = clean(r?[b], background_db);
                    l.is_finite().then(|| 10f64.powf(l / 10.0))
                });
                let (Some(e0), Some(e1)) = (e[1], e[2]) else {
                    return f64::NAN;
                };
                let quadratic = |h: Option<f64>, three: [Option<f64>; 3], tc: f64| {
                    let q = frame_mean_quadratic_energy(
                        [three[0]?, three[1]?, three[2]?],
                        h?,
                        frame_s,
                        t_r - tc,
                    );
                    (q.is_finite() && q > 0.0).then_some(q)
                };
                let q0 = quadratic(h0, [e[0], e[1], e[2]], t0);
                let q1 = quadratic(h1, [e[1], e[2], e[3]], t1);
                let energy = match (q0, q1) {
                    (Some(q0), Some(q1)) => (1.0 - w) * q0 + w * q1,
                    _ => (1.0 - w) * e0 + w * e1,
                };
                10.0 * energy.log10()
            })
            .collect(),
    )
}

/// The instantaneous energy `e(τ)` at `τ` from the centre of frame `k` (s) of the quadratic
/// `e(τ) = a + bτ + cτ²` whose means over three frames of duration `frame_s` centred at
/// `−h, 0, h` are the frames' Leq energies `[E_{k−1}, E_k, E_{k+1}]` (the frames of
/// `levels.csv` are Leqs, FORMAT.md): the mean of the quadratic over `[τ_j − T/2, τ_j + T/2]`
/// is `a + bτ_j + c(τ_j² + T²/12)`, hence
///
/// `c = (E_{k+1} − 2E_k + E_{k−1}) / (2h²)`, `b = (E_{k+1} − E_{k−1}) / (2h)`,
/// `a = E_k − c T²/12`
///
/// (area-matching, or histopolating, interpolation: the midpoint rule's error term
/// `∫_{−T/2}^{T/2} e = T e(0) + T³ e''/24`, Davis & Rabinowitz, *Methods of Numerical
/// Integration*, 2nd ed., 1984, §2.6). A frame's Leq is not the level at its centre: at a
/// peak of curvature `e''` it is `e'' T²/24` lower; the linear interpolation of frame
/// energies lowers a peak further, by up to `e'' h²/8` halfway between two frames.
pub fn frame_mean_quadratic_energy(e: [f64; 3], h: f64, frame_s: f64, tau: f64) -> f64 {
    let c = (e[2] - 2.0 * e[1] + e[0]) / (2.0 * h * h);
    let b = (e[2] - e[0]) / (2.0 * h);
    let a = e[1] - c * frame_s * frame_s / 12.0;
    a + b * tau + c * tau * tau
}

fn clean(level: f32, background_db: f64) -> f64 {
    let l = level as f64;
    if l.is_finite() && l > background_db {
        l
    } else {
        f64::NAN
    }
}

/// Back-propagates one flyover.
pub fn ingest_flight(
    campaign: &Campaign,
    flight: &Flight,
    effects: &EffectList,
    options: &IngestOptions,
) -> Result<FlightHemispheres, IngestError> {
    let trajectory =
        Trajectory::from_track(&flight.track).map_err(|source| IngestError::Track {
            flight: flight.id.clone(),
            source,
        })?;
    let grounds = campaign_flow_resistivities(campaign);
    let setup = PropagationSetup {
        bands: &campaign.bands,
        atmosphere: &flight.atmosphere,
        wind: &flight.wind,
        flow_resistivities_kpa_s_m2: &grounds,
    };
    let propagator = effects.propagator(&setup)?;
    let frames = frames_by_microphone(flight, campaign.microphones.len());
    let mic_positions: Vec<Vector3<f64>> = campaign
        .microphones
        .iter()
        .map(|m| m.position_m())
        .collect();

    let context = KeyContext::of_flight(campaign, flight);
    let times = trajectory.emission_times(options.emission_step_s);
    let instants = effects.derive_keys(&context, &trajectory, &times);
    // The source stage, normalised out: the hemispheres hold the reference state's emission.
    let source = effects.source_correction(&context, &campaign.bands)?;
    let per_sample = !source.is_empty() && source.depends_on_direction();
    let mut source_db = Vec::new();
    let mut hemispheres = Vec::new();
    let mut shadow_samples = 0usize;
    let mut previous_alpha: Option<(f64, f64)> = None;
    for (&tau, instant) in times.iter().zip(&instants) {
        let state = instant.state;
        let trimmed = instant.trim;
        let keys = [
            instant.keys.alpha_tpp_deg,
            instant.keys.thrust_coefficient,
            instant.keys.advance_ratio,
        ];
        let alpha_rate = match previous_alpha {
            Some((t0, a0)) if tau > t0 => (keys[0] - a0) / (tau - t0),
            _ => 0.0,
        };
        previous_alpha = Some((tau, keys[0]));
        let frame_offset_deg = effects.emission_azimuth_offset_deg(instant);
        // A change that does not depend on the direction, once for the instant.
        if !source.is_empty() && !per_sample {
            source_db = source.instant_level_change_db(instant);
        }
        let mut samples = Vec::new();
        let mut high_samples = 0usize;
        for (m, mic) in campaign.microphones.iter().enumerate() {
            let path = PathGeometry::new(
                state.position_m,
                state.velocity_m_s,
                mic_positions[m],
                mic.height_m,
                mic.ground.flow_resistivity_kpa_s_m2(),
            );
            let distance = path.distance_m();
            let elevation_deg = if distance > 0.0 {
                ((state.position_m.z - mic_positions[m].z) / distance)
                    .clamp(-1.0, 1.0)
                    .asin()
                    .to_degrees()
            } else {
                90.0
            };
            let terms = propagator.terms(&path);
            let t_r = tau + terms.ray.travel_time_s;
            let Some(measured) = measured_at(
                flight,
                &frames[m],
                t_r,
                campaign.frame_s,
                campaign.background_db,
            ) else {
                continue;
            };
            if measured.iter().filter(|l| l.is_finite()).count() < options.min_bands {
                continue;
            }
            if terms.ray.shadow {
                shadow_samples += 1;
                continue;
            }
            if elevation_deg >= options.min_elevation_deg {
                high_samples += 1;
            }
            let mut at_1m = propagator.backward_levels(&measured, &terms);
            let launch = Vector3::from(terms.ray.launch_direction);
            let d = directivity_of_ground_vector(&state.attitude, &launch);
            // Stored in the emission frame (the emission-frame stage; H without one).
            let stored = d.with_azimuth_offset(frame_offset_deg);
            if !source.is_empty() {
                if per_sample {
                    source.level_change_db(instant, &d, &mut source_db);
                }
                for (l, dl) in at_1m.iter_mut().zip(&source_db) {
                    *l -= dl;
                }
            }
            samples.push(DirectivitySample {
                theta3_deg: stored.theta3_deg as f32,
                phi3_deg: stored.phi3_deg as f32,
                mic: m as u32,
                reception_s: t_r,
                distance_m: path.distance_m() as f32,
                doppler_factor: terms.doppler_factor as f32,
                levels_db: at_1m.iter().map(|&l| l as f32).collect(),
            });
        }
        if high_samples < options.min_samples {
            continue;
        }
        let rates = state.angular_rate_rad_s;
        hemispheres.push(Hemisphere {
            flight: 0,
            t_s: tau,
            keys,
            state: EmissionState {
                position_m: state.position_m.into(),
                velocity_m_s: state.velocity_m_s.into(),
                attitude_deg: [
                    state.attitude.roll_rad.to_degrees(),
                    state.attitude.pitch_rad.to_degrees(),
                    state.attitude.heading_rad.to_degrees(),
                ],
                airspeed_m_s: trimmed.airspeed_m_s,
                flight_path_angle_deg: trimmed.flight_path_angle_air_deg,
                acceleration_along_m_s2: state.acceleration_along_m_s2(),
                load_factor: trimmed.load_factor,
                body_rate_deg_s: [
                    rates.x.to_degrees(),
                    rates.y.to_degrees(),
                    rates.z.to_degrees(),
                ],
                alpha_tpp_rate_deg_s: alpha_rate,
                sideslip_deg: trimmed.sideslip_deg,
            },
            samples: samples.into(),
        });
    }
    Ok(FlightHemispheres {
        record: FlightRecord {
            id: flight.id.clone(),
            description: flight.description.clone(),
            mass_kg: flight.mass_kg,
            atmosphere: flight.atmosphere,
            wind: flight.wind,
        },
        hemispheres,
        uncovered_rows: uncovered_rows(campaign, flight)?,
        shadow_samples,
    })
}

/// Level rows whose emission time (straight rays, ground speed of sound) falls outside
/// the track.
fn uncovered_rows(campaign: &Campaign, flight: &Flight) -> Result<Vec<UncoveredRow>, IngestError> {
    let path = SampledPath::from_track(&flight.track).map_err(|source| IngestError::Path {
        flight: flight.id.clone(),
        source,
    })?;
    let c = flight.atmosphere.speed_of_sound_m_s();
    let mics: Vec<Vector3<f64>> = campaign
        .microphones
        .iter()
        .map(|m| m.position_m())
        .collect();
    Ok(flight
        .levels
        .t_s
        .iter()
        .zip(&flight.levels.mic)
        .enumerate()
        .filter_map(|(row, (&t, &mic))| {
            let observer = mics.get(mic as usize)?;
            match emission_time_s(&path, t, observer, c) {
                Ok(_) => None,
                Err(_) => Some(UncoveredRow {
                    flight: flight.id.clone(),
                    line: flight.levels.line_of_row(row),
                    t_s: t,
                }),
            }
        })
        .collect())
}

/// Back-propagates every flyover not excluded (parallel over flyovers, results in campaign
/// order).
pub fn ingest_flights(
    campaign: &Campaign,
    effects: &EffectList,
    options: &IngestOptions,
) -> Result<Vec<FlightHemispheres>, IngestError> {
    check_options(campaign, options)?;
    campaign
        .flights
        .par_iter()
        .filter(|f| !options.exclude.contains(&f.id))
        .map(|f| ingest_flight(campaign, f, effects, options))
        .collect()
}

/// Smallest emission-instant step, s. Tracks are sampled at about 10 Hz and levels in
/// 0.5 s frames: a step below 0.01 s adds no information, and 1e-9 s would ask for 1e11
/// instants a flyover (the allocation aborts the program).
pub const MIN_EMISSION_STEP_S: f64 = 0.01;

fn check_options(campaign: &Campaign, options: &IngestOptions) -> Result<(), IngestError> {
    if !(options.emission_step_s >= MIN_EMISSION_STEP_S && options.emission_step_s <= 60.0) {
        return Err(IngestError::Option(format!(
            "emission step {} s: expected {MIN_EMISSION_STEP_S} <= step <= 60 s",
            options.emission_step_s
        )));
    }
    match campaign.unknown_flight(&options.exclude) {
        Some(id) => Err(IngestError::UnknownExclude(id.clone())),
        None => Ok(()),
    }
}

/// Assembles a database from ingested flyovers, leaving out `exclude` (leave-one-out
/// builds a database per flyover this way without re-reading or re-ingesting).
pub fn assemble(
    campaign: &Campaign,
    effects: &EffectList,
    options: &IngestOptions,
    parts: &[FlightHemispheres],
    exclude: &[String],
) -> Result<Database, IngestError> {
    let (_, normalisation) = assembled_keys(options, parts, exclude)?;
    let mut flights = Vec::new();
    let mut hemispheres = Vec::new();
    for part in parts.iter().filter(|p| !exclude.contains(&p.record.id)) {
        let index = flights.len() as u32;
        flights.push(part.record.clone());
        hemispheres.extend(part.hemispheres.iter().cloned().map(|mut h| {
            h.flight = index;
            h
        }));
    }
    let mut excluded: Vec<String> = options.exclude.clone();
    excluded.extend(exclude.iter().cloned());
    Ok(Database {
        meta: DatabaseMeta {
            campaign_name: campaign.name.clone(),
            program_version: env!("CARGO_PKG_VERSION").into(),
            emission_step_s: options.emission_step_s,
            frame_s: campaign.frame_s,
            background_db: campaign.background_db,
            excluded_flights: excluded,
        },
        bands: campaign.bands.clone(),
        helicopter: campaign.helicopter.clone(),
        effects: effects.infos(),
        normalisation,
        key_metric: KeyMetricRecord {
            metric: options.key_metric,
            selection: Vec::new(),
        },
        microphones: campaign.microphones.clone(),
        flights,
        hemispheres,
        kind: super::DatabaseKind::Seed,
        condition_blend: super::ConditionBlendRecord {
            domain: options.condition_blend,
            selection: Vec::new(),
        },
    })
}

/// The keys of the hemispheres [`assemble`] gathers from `parts` without `exclude` (in
/// database order) and their normalisation, with the same errors, without copying a
/// sample: what leave-one-out needs of a fold's database besides its predictor.
pub fn assembled_keys(
    options: &IngestOptions,
    parts: &[FlightHemispheres],
    exclude: &[String],
) -> Result<(Vec<[f64; 3]>, KeyNormalisation), IngestError> {
    let keys: Vec<[f64; 3]> = parts
        .iter()
        .filter(|p| !exclude.contains(&p.record.id))
        .flat_map(|p| p.hemispheres.iter().map(|h| h.keys))
        .collect();
    if keys.is_empty() {
        return Err(IngestError::Empty {
            min_samples: options.min_samples,
            min_bands: options.min_bands,
        });
    }
    let normalisation = KeyNormalisation::from_keys(&keys)
        .map_err(|e| IngestError::Normalisation(e.to_string()))?;
    Ok((keys, normalisation))
}

/// Ingests a campaign into a database (all flyovers except `options.exclude`), returning
/// the uncovered level rows as warnings.
pub fn ingest(
    campaign: &Campaign,
    effects: &EffectList,
    options: &IngestOptions,
) -> Result<(Database, Vec<UncoveredRow>), IngestError> {
    let parts = ingest_flights(campaign, effects, options)?;
    let db = assemble(campaign, effects, options, &parts, &[])?;
    let warnings = parts.into_iter().flat_map(|p| p.uncovered_rows).collect();
    Ok((db, warnings))
}

#[cfg(test)]
mod tests {
    use super::frame_mean_quadratic_energy;

    #[test]
    fn the_frame_mean_quadratic_recovers_a_quadratic_from_its_frame_means() {
        // e(t) = 5 + 2t − 3t²: its mean over [t − T/2, t + T/2] is e(t) − 3 T²/12 = e(t) − T²/4.
        let e = |t: f64| 5.0 + 2.0 * t - 3.0 * t * t;
        for (h, frame) in [(0.5, 0.5), (0.5, 0.25), (0.25, 0.5)] {
            let mean = |t: f64| e(t) - 3.0 * frame * frame / 12.0;
            let means = [mean(-h), mean(0.0), mean(h)];
            for tau in [-0.5 * h, -0.1, 0.0, 0.2 * h, 0.5 * h] {
                let got = frame_mean_quadratic_energy(means, h, frame, tau);
                assert!(
                    (got - e(tau)).abs() < 1e-12,
                    "h {h} T {frame} τ {tau}: {got}"
                );
            }
            // The frame's Leq itself is below the peak of a concave history...
            assert!(means[1] < e(0.0));
        }
        // ... and a linear history is its own frame means.
        let got = frame_mean_quadratic_energy([1.0, 2.0, 3.0], 0.5, 0.5, 0.125);
        assert!((got - 2.25).abs() < 1e-12);
    }
}
