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

/// Runs the calculation.
pub fn calculate(
    input: &PropagationInput,
    effects: &EffectList,
) -> Result<PropagationReport, EffectError> {
    let sigma = [input.ground.flow_resistivity_kpa_s_m2()];
    let setup = PropagationSetup {
        bands: &input.bands,
        atmosphere: &input.atmosphere,
        wind: &input.wind,
        flow_resistivities_kpa_s_m2: &sigma,
    };
    let propagator = effects.propagator(&setup)?;
    let observer = Vector3::new(
        input.observer_xy_m[0],
        input.observer_xy_m[1],
        input.observer_ground_z_m + input.observer_height_m,
    );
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
