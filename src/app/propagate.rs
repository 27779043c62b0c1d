//! The propagation calculator behind `hemiprint propagate`: one source state, one
//! observer, one atmosphere, a band spectrum at 1 m; every per-band term and the received
//! spectrum. This is how a user checks what the model does to sound between two points.
//!
//! The JSON form of [`PropagationReport`] is stable (schema `hemiprint-propagate/1`,
//! documented in `docs/propagate.md`).

use crate::acoustics::bands::BandGrid;
use crate::acoustics::levels::a_weighted_level_db;
use crate::domain::Ground;
use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::effects::{EffectError, EffectList, PropagationSetup};
use crate::propagation::PathGeometry;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Schema name of the JSON report.
pub const REPORT_SCHEMA: &str = "hemiprint-propagate/1";

/// Shortest source-microphone distance, m. The emitted spectrum is given on the 1 m sphere
/// around the hub: a microphone inside it would receive more than the emission (the
/// spreading term 20 log10(r / 1 m) turns into a gain, infinite at the hub).
pub const MIN_DISTANCE_M: f64 = 1.0;

/// Highest source speed, as a Mach number of the ground's speed of sound. The Doppler
/// factor 1/(1 − M_r) and the retarded-time solution hold for a subsonic source only, and
/// no rotorcraft flies at M 0.5: its advancing blade tip, at least M 0.5 in hover, would be
/// supersonic.
pub const MAX_SOURCE_MACH: f64 = 0.5;

/// Why a propagation cannot be calculated.
#[derive(Debug, thiserror::Error)]
pub enum PropagateError {
    /// The effect list cannot be prepared for this atmosphere and band grid.
    #[error(transparent)]
    Effect(#[from] EffectError),
    /// An input is not a finite number (or, for a height or wind speed, negative).
    #[error("{what} {value}: expected {expected}")]
    Input {
        /// The input (`--flat-db`, `source`, ...).
        what: String,
        /// The value given.
        value: String,
        /// What it must be.
        expected: String,
    },
    /// The microphone is within 1 m of the source: inside the sphere on which the
    /// emission is given. Move the source or the microphone.
    #[error(
        "the source is {distance_m:.3} m from the microphone: expected at least {min} m (the emitted spectrum is given at 1 m from the hub)",
        min = MIN_DISTANCE_M
    )]
    TooClose {
        /// Source-microphone distance, m.
        distance_m: f64,
    },
    /// The source speed is at or beyond [`MAX_SOURCE_MACH`] of the speed of sound: the
    /// Doppler factor diverges at M_r = 1 and no helicopter flies this fast.
    #[error(
        "source speed {speed_m_s:.1} m/s is Mach {mach:.3} (speed of sound {c_m_s:.1} m/s): expected below Mach {max} (a helicopter's speed; the Doppler factor 1/(1 - M_r) diverges at Mach 1)",
        max = MAX_SOURCE_MACH
    )]
    TooFast {
        /// Source speed, m/s.
        speed_m_s: f64,
        /// Its Mach number.
        mach: f64,
        /// Speed of sound at the ground, m/s.
        c_m_s: f64,
    },
}

impl PropagationInput {
    /// Checks the inputs the calculation cannot take: non-finite numbers, a negative
    /// height or wind speed, a source within [`MIN_DISTANCE_M`] of the microphone or at
    /// [`MAX_SOURCE_MACH`] or faster, an emitted spectrum of the wrong length.
    pub fn check(&self) -> Result<(), PropagateError> {
        let bad = |what: &str, value: String, expected: &str| PropagateError::Input {
            what: what.into(),
            value,
            expected: expected.into(),
        };
        let finite = |v: &[f64]| v.iter().all(|x| x.is_finite());
        let vector = |v: &[f64]| {
            v.iter()
                .map(|x| x.to_string())
                .collect::<Vec<_>>()
                .join(",")
        };
        if !finite(self.source_m.as_slice()) {
            return Err(bad(
                "source",
                vector(self.source_m.as_slice()),
                "finite x,y,z in m",
            ));
        }
        if !finite(self.source_velocity_m_s.as_slice()) {
            return Err(bad(
                "velocity",
                vector(self.source_velocity_m_s.as_slice()),
                "finite vx,vy,vz in m/s",
            ));
        }
        if !finite(&self.observer_xy_m) || !self.observer_ground_z_m.is_finite() {
            return Err(bad(
                "observer",
                format!(
                    "{},{} at ground elevation {}",
                    self.observer_xy_m[0], self.observer_xy_m[1], self.observer_ground_z_m
                ),
                "finite x,y and ground elevation in m",
            ));
        }
        if !(self.observer_height_m >= 0.0 && self.observer_height_m.is_finite()) {
            return Err(bad(
                "height",
                self.observer_height_m.to_string(),
                "a finite height >= 0 m",
            ));
        }
        let a = &self.atmosphere;
        if !finite(&[a.temperature_c, a.relative_humidity_pct, a.pressure_kpa]) {
            return Err(bad(
                "atmosphere",
                format!(
                    "{} C, {} %, {} kPa",
                    a.temperature_c, a.relative_humidity_pct, a.pressure_kpa
                ),
                "finite temperature, humidity and pressure",
            ));
        }
        if !a.temperature_lapse_k_per_m.is_finite() {
            return Err(bad(
                "lapse",
                a.temperature_lapse_k_per_m.to_string(),
                "a finite temperature gradient in K/m",
            ));
        }
        let w = &self.wind;
        if !(w.speed_m_s >= 0.0 && w.speed_m_s.is_finite() && w.from_deg.is_finite()) {
            return Err(bad(
                "wind",
                format!("{} m/s from {} deg", w.speed_m_s, w.from_deg),
                "a finite speed >= 0 m/s and a finite direction",
            ));
        }
        if self.emitted_db.len() != self.bands.len() {
            return Err(bad(
                "emitted spectrum",
                format!("{} levels", self.emitted_db.len()),
                &format!("one level per band ({})", self.bands.len()),
            ));
        }
        if let Some(l) = self.emitted_db.iter().find(|l| !l.is_finite()) {
            return Err(bad(
                "emitted level",
                l.to_string(),
                "a finite level in dB re 20 uPa in every band",
            ));
        }
        let distance_m = (self.source_m - self.observer_m()).norm();
        if distance_m < MIN_DISTANCE_M {
            return Err(PropagateError::TooClose { distance_m });
        }
        let c_m_s = a.speed_of_sound_m_s();
        let speed_m_s = self.source_velocity_m_s.norm();
        let mach = speed_m_s / c_m_s;
        // Finite: the inputs were checked above and the speed of sound is > 0.
        if mach >= MAX_SOURCE_MACH {
            return Err(PropagateError::TooFast {
                speed_m_s,
                mach,
                c_m_s,
            });
        }
        Ok(())
    }

    /// The microphone membrane's position, G, m.
    fn observer_m(&self) -> Vector3<f64> {
        Vector3::new(
            self.observer_xy_m[0],
            self.observer_xy_m[1],
            self.observer_ground_z_m + self.observer_height_m,
        )
    }
}

/// Inputs of one calculation.
#[derive(Debug, Clone)]
pub struct PropagationInput {
    /// Rotor-hub position, G, m.
    pub source_m: Vector3<f64>,
    /// Ground-relative source velocity, m/s.
    pub source_velocity_m_s: Vector3<f64>,
    /// Microphone horizontal position (x, y), m.
    pub observer_xy_m: [f64; 2],
    /// Ground elevation at the microphone, m.
    pub observer_ground_z_m: f64,
    /// Membrane height above that ground, m.
    pub observer_height_m: f64,
    /// Ground under the microphone.
    pub ground: Ground,
    /// Atmosphere.
    pub atmosphere: Atmosphere,
    /// Wind (used by wind-dependent effects).
    pub wind: Wind,
    /// Band grid.
    pub bands: BandGrid,
    /// Emitted band levels at 1 m, dB, one per band.
    pub emitted_db: Vec<f64>,
}

/// One band's row of the report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BandRow {
    /// Nominal mid-band frequency, Hz.
    pub nominal_hz: f64,
    /// Exact mid-band frequency, Hz.
    pub exact_mid_hz: f64,
    /// Emitted level at 1 m, dB.
    pub emitted_db: f64,
    /// Emitted spectrum after the Doppler re-mapping onto the received bands, dB.
    pub doppler_shifted_db: f64,
    /// Per-effect level terms, dB (gain positive), keyed by effect name.
    pub terms_db: Vec<(String, f64)>,
    /// Received level, dB.
    pub received_db: f64,
}

/// The whole report.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PropagationReport {
    /// `hemiprint-propagate/1`.
    pub schema: String,
    /// Program version.
    pub version: String,
    /// Effects applied, in order.
    pub effects: Vec<String>,
    /// Straight-line distance, m.
    pub distance_m: f64,
    /// Ray length, m.
    pub path_length_m: f64,
    /// Travel time, s.
    pub travel_time_s: f64,
    /// Elevation of the source seen from the microphone, degrees.
    pub elevation_deg: f64,
    /// Radial Mach number towards the observer.
    pub radial_mach: f64,
    /// Doppler frequency factor (1 without the `doppler` effect).
    pub doppler_factor: f64,
    /// Speed of sound used, m/s.
    pub speed_of_sound_m_s: f64,
    /// A-weighted level emitted at 1 m, dB(A).
    pub emitted_dba: f64,
    /// A-weighted received level, dB(A).
    pub received_dba: f64,
    /// One row per band.
    pub bands: Vec<BandRow>,
}

/// Runs the calculation, after [`PropagationInput::check`].
pub fn calculate(
    input: &PropagationInput,
    effects: &EffectList,
) -> Result<PropagationReport, PropagateError> {
    input.check()?;
    let sigma = [input.ground.flow_resistivity_kpa_s_m2()];
    let setup = PropagationSetup {
        bands: &input.bands,
        atmosphere: &input.atmosphere,
        wind: &input.wind,
        flow_resistivities_kpa_s_m2: &sigma,
    };
    let propagator = effects.propagator(&setup)?;
    let observer = input.observer_m();
    let path = PathGeometry::new(
        input.source_m,
        input.source_velocity_m_s,
        observer,
        input.observer_height_m,
        input.ground.flow_resistivity_kpa_s_m2(),
    );
    let terms = propagator.terms(&path);
    let shifted = crate::acoustics::doppler::remap_levels_db(
        &input.emitted_db,
        &input.bands,
        terms.doppler_factor,
    );
    let received = propagator.forward(&input.emitted_db, &terms);
    let rows = input
        .bands
        .bands()
        .iter()
        .enumerate()
        .map(|(i, band)| BandRow {
            nominal_hz: band.nominal_hz(),
            exact_mid_hz: band.exact_mid_hz(),
            emitted_db: input.emitted_db[i],
            doppler_shifted_db: shifted[i],
            terms_db: terms
                .breakdown
                .iter()
                .filter(|(name, _)| name != "doppler")
                .map(|(name, v)| (name.clone(), v[i]))
                .collect(),
            received_db: received[i],
        })
        .collect();
    let d = path.distance_m();
    let elevation_deg = if d > 0.0 {
        ((path.source_m.z - observer.z) / d).asin().to_degrees()
    } else {
        90.0
    };
    Ok(PropagationReport {
        schema: REPORT_SCHEMA.into(),
        version: env!("CARGO_PKG_VERSION").into(),
        effects: effects.names(),
        distance_m: d,
        path_length_m: terms.ray.path_length_m,
        travel_time_s: terms.ray.travel_time_s,
        elevation_deg,
        radial_mach: path.radial_mach(terms.speed_of_sound_m_s),
        doppler_factor: terms.doppler_factor,
        speed_of_sound_m_s: terms.speed_of_sound_m_s,
        emitted_dba: a_weighted_level_db(&input.emitted_db, &input.bands),
        received_dba: a_weighted_level_db(&received, &input.bands),
        bands: rows,
    })
}

impl PropagationReport {
    /// The report as a fixed-width text table.
    pub fn to_table(&self) -> String {
        let mut s = String::new();
        let term_names: Vec<&str> = self
            .bands
            .first()
            .map(|r| r.terms_db.iter().map(|(n, _)| n.as_str()).collect())
            .unwrap_or_default();
        s.push_str(&format!(
            "distance {:.1} m, ray {:.1} m, travel {:.3} s, elevation {:.1} deg, M_r {:+.3}, Doppler x{:.4}, c {:.1} m/s\n",
            self.distance_m,
            self.path_length_m,
            self.travel_time_s,
            self.elevation_deg,
            self.radial_mach,
            self.doppler_factor,
            self.speed_of_sound_m_s
        ));
        s.push_str(&format!("effects: {}\n", self.effects.join(", ")));
        s.push_str(&format!(
            "{:>8} {:>9} {:>9}",
            "band_hz", "emit_dB", "shift_dB"
        ));
        for n in &term_names {
            s.push_str(&format!(" {:>12}", abbreviate(n)));
        }
        s.push_str(&format!(" {:>9}\n", "recv_dB"));
        for r in &self.bands {
            s.push_str(&format!(
                "{:>8} {:>9.2} {:>9.2}",
                r.nominal_hz, r.emitted_db, r.doppler_shifted_db
            ));
            for (_, v) in &r.terms_db {
                s.push_str(&format!(" {:>12.2}", v));
            }
            s.push_str(&format!(" {:>9.2}\n", r.received_db));
        }
        s.push_str(&format!(
            "A-weighted: emitted at 1 m {:.1} dB(A), received {:.1} dB(A)\n",
            self.emitted_dba, self.received_dba
        ));
        s
    }
}

fn abbreviate(name: &str) -> &str {
    match name {
        "spherical-spreading" => "spreading",
        "atmospheric-absorption" => "absorption",
        "ground-reflection" => "ground",
        other => other,
    }
}
