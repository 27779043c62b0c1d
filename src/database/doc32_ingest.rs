//! Doc 32 hemispheres from measured flyovers: the NORAH2 way of building a hemisphere set,
//! as the baseline the seed method is measured against (`validate --method doc32`).
//!
//! Each steady flyover is one flight condition: its median air-relative speed over its
//! emission instants (to 1 m/s) and median air-relative path angle (to 0.5°)
//! ([`flight_condition`]); accelerating passes and manoeuvres make no hemisphere (they are
//! predicted from the steady ones at their instantaneous `(V, γ)`, as Doc 32 does).
//! Every directivity sample of its instants (already back-propagated to 1 m by ingest, with
//! the path's own spreading, absorption, ground and Doppler factor removed) is turned into
//! the hemisphere frame of the track (heading of the ground velocity, bank of the roll
//! attitude, no pitch: Doc 32 Eq. 3, guidance §A.3.4), re-mapped back to the frequencies it
//! was heard at (a Doc 32 hemisphere carries the Doppler shift of its flight), taken to the
//! 60 m sphere with the ICAO reference atmosphere's absorption (`L_h = L_1m − 20 lg 60 −
//! α_b 60`), and averaged in energy into the 10° bin of azimuth and polar angle it falls in
//! (nearest bin). Flyovers of one condition (repeats) pool into one hemisphere; a bin no
//! sample fell in is missing, for the gap fill of the prediction (Eq. 14/15).

use super::Database;
use super::doc32::{
    DOC32_REFERENCE_DISTANCE_M, Doc32Hemisphere, Doc32Set, icao_reference_atmosphere,
};
use crate::acoustics::absorption::band_absorption_db_per_m;
use crate::acoustics::doppler::remap_levels_db;
use crate::geometry::frames::{Attitude, Directivity};
use crate::interpolation::{DEFAULT_SCALING_FACTOR, hemisphere_angles};
use nalgebra::Vector3;

/// Bin step of the hemispheres built from flyovers, degrees (Doc 32's grid).
pub const DOC32_BIN_STEP_DEG: f64 = 10.0;

/// Largest median acceleration along the path of a steady flyover, m/s² (0.03 g: the
/// generator's and the flight-test cards' accelerating passes are 0.05 g and more).
pub const STEADY_MAX_ACCELERATION_M_S2: f64 = 0.3;
/// Largest interquartile range of airspeed over a steady flyover's instants, m/s.
pub const STEADY_MAX_AIRSPEED_IQR_M_S: f64 = 4.0;
/// Largest interquartile range of path angle over a steady flyover's instants, degrees.
pub const STEADY_MAX_PATH_ANGLE_IQR_DEG: f64 = 2.0;

/// The steady flight condition `(V m/s, γ deg)` of flyover `flight` of a database of the
/// seed kind: the median air-relative speed over its hemispheres to 1 m/s and the median
/// air-relative path angle to 0.5°. `None` without hemispheres, and for a flyover that is
/// not steady (median acceleration along the path above
/// [`STEADY_MAX_ACCELERATION_M_S2`], or airspeed or path angle varying by more than
/// [`STEADY_MAX_AIRSPEED_IQR_M_S`] or [`STEADY_MAX_PATH_ANGLE_IQR_DEG`] between its
/// quartiles): Doc 32 hemispheres are of steady flight conditions (NORAH2 guidance §A.2),
/// and an accelerating pass has no `(V, γ)` of its own.
pub fn flight_condition(db: &Database, flight: u32) -> Option<[f64; 2]> {
    let quantile = |v: &mut Vec<f64>, q: f64| {
        v.sort_by(f64::total_cmp);
        v[((v.len() - 1) as f64 * q).round() as usize]
    };
    let states: Vec<_> = db
        .hemispheres
        .iter()
        .filter(|h| h.flight == flight)
        .map(|h| h.state)
        .collect();
    if states.is_empty() {
        return None;
    }
    let mut v: Vec<f64> = states.iter().map(|s| s.airspeed_m_s).collect();
    let mut g: Vec<f64> = states.iter().map(|s| s.flight_path_angle_deg).collect();
    let mut a: Vec<f64> = states.iter().map(|s| s.acceleration_along_m_s2).collect();
    let iqr = |x: &mut Vec<f64>| quantile(x, 0.75) - quantile(x, 0.25);
    let steady = quantile(&mut a, 0.5).abs() <= STEADY_MAX_ACCELERATION_M_S2
        && iqr(&mut v) <= STEADY_MAX_AIRSPEED_IQR_M_S
        && iqr(&mut g) <= STEADY_MAX_PATH_ANGLE_IQR_DEG;
    if !steady {
        return None;
    }
    let speed = quantile(&mut v, 0.5).round();
    let angle = (quantile(&mut g, 0.5) * 2.0).round() / 2.0;
    Some([speed, angle + 0.0])
}

/// The binned energies of each flyover of a database, from which the hemisphere set of any
/// subset of its flyovers is made without reading the samples again (leave-one-out).
#[derive(Debug, Clone)]
pub struct FlyoverBins {
    azimuth_deg: Vec<f64>,
    polar_deg: Vec<f64>,
    /// Per flyover: its condition (`None`: no hemisphere) and per bin and band the energy
    /// sum and the sample count.
    flights: Vec<Option<FlightBins>>,
    /// The distinct conditions in increasing order of `(V, γ)`, with the sums over all
    /// their flyovers (a fold subtracts the held-out ones).
    conditions: Vec<([f64; 2], FlightBins)>,
    helicopter: crate::domain::helicopter::Helicopter,
    bands_grid: crate::acoustics::bands::BandGrid,
    campaign: String,
}

#[derive(Debug, Clone)]
struct FlightBins {
    condition: [f64; 2],
    /// Its mass (for a condition's sums: the sum of its flyovers' masses).
    mass_kg: f64,
    energy: Vec<f64>,
    count: Vec<u32>,
}

impl FlightBins {
    /// Adds (`sign` 1) or removes (`sign` −1) a flyover's bins.
    fn add(&mut self, other: &FlightBins, sign: f64) {
        self.mass_kg += sign * other.mass_kg;
        for (e, x) in self.energy.iter_mut().zip(&other.energy) {
            *e += sign * x;
        }
        for (k, x) in self.count.iter_mut().zip(&other.count) {
            *k = if sign > 0.0 { *k + x } else { *k - x };
        }
    }
}

impl FlyoverBins {
    /// Bins every sample of `db` (a database of the seed kind, module documentation); the
    /// samples were re-mapped to the emission by their Doppler factor when `doppler` (the
    /// database's effects include `doppler`).
    pub fn new(db: &Database) -> FlyoverBins {
        let n = db.bands.len();
        let steps = (180.0 / DOC32_BIN_STEP_DEG).round() as usize;
        let azimuth_deg: Vec<f64> = (0..=steps)
            .map(|i| -90.0 + i as f64 * DOC32_BIN_STEP_DEG)
            .collect();
        let polar_deg: Vec<f64> = (0..=steps).map(|i| i as f64 * DOC32_BIN_STEP_DEG).collect();
        let np = polar_deg.len();
        let cells = azimuth_deg.len() * np * n;
        let doppler = db.effects.iter().any(|e| e.name == "doppler");
        let alpha = band_absorption_db_per_m(&db.bands, &icao_reference_atmosphere());
        let r_h = DOC32_REFERENCE_DISTANCE_M;
        let to_reference: Vec<f64> = alpha
            .iter()
            .map(|a| -20.0 * r_h.log10() - a * r_h)
            .collect();
        let mut flights: Vec<Option<FlightBins>> = (0..db.flights.len() as u32)
            .map(|f| {
                flight_condition(db, f).map(|condition| FlightBins {
                    condition,
                    mass_kg: db.flights[f as usize].mass_kg,
                    energy: vec![0.0; cells],
                    count: vec![0; cells],
                })
            })
            .collect();
        let mut levels = vec![0.0; n];
        for h in &db.hemispheres {
            let Some(Some(bins)) = flights.get_mut(h.flight as usize) else {
                continue;
            };
            let s = &h.state;
            let [roll, pitch, heading] = s.attitude_deg;
            let body_to_ground = Attitude::from_degrees(roll, pitch, heading).body_to_ground();
            let v = Vector3::from(s.velocity_m_s);
            let track_heading = if v.x.hypot(v.y) > 1e-9 {
                v.x.atan2(v.y).to_degrees()
            } else {
                heading
            };
            let ground_to_track = Attitude::from_degrees(roll, 0.0, track_heading).ground_to_body();
            for sample in h.samples.iter() {
                let d = Directivity {
                    theta3_deg: f64::from(sample.theta3_deg),
                    phi3_deg: f64::from(sample.phi3_deg),
                };
                let e = ground_to_track * (body_to_ground * d.unit_vector_body());
                if e.z < -1e-9 {
                    continue; // above the track frame's horizon: outside the hemisphere
                }
                let (phi, theta) = hemisphere_angles([e.x, e.y, e.z]);
                let ia = ((phi + 90.0) / DOC32_BIN_STEP_DEG).round();
                let ip = (theta / DOC32_BIN_STEP_DEG).round();
                if !(0.0..=steps as f64).contains(&ia) || !(0.0..=steps as f64).contains(&ip) {
                    continue;
                }
                let bin = (ia as usize * np + ip as usize) * n;
                for (l, &x) in levels.iter_mut().zip(&sample.levels_db) {
                    *l = f64::from(x);
                }
                let heard = if doppler && sample.doppler_factor != 1.0 {
                    remap_levels_db(&levels, &db.bands, f64::from(sample.doppler_factor))
                } else {
                    levels.clone()
                };
                for (b, &l) in heard.iter().enumerate() {
                    if l.is_finite() {
                        bins.energy[bin + b] += 10f64.powf((l + to_reference[b]) / 10.0);
                        bins.count[bin + b] += 1;
                    }
                }
            }
        }
        let mut keys: Vec<[f64; 2]> = flights.iter().flatten().map(|b| b.condition).collect();
        keys.sort_by(|a, b| a[0].total_cmp(&b[0]).then(a[1].total_cmp(&b[1])));
        keys.dedup();
        let conditions = keys
            .into_iter()
            .map(|c| {
                let mut sum = FlightBins {
                    condition: c,
                    mass_kg: 0.0,
                    energy: vec![0.0; cells],
                    count: vec![0; cells],
                };
                for b in flights.iter().flatten().filter(|b| b.condition == c) {
                    sum.add(b, 1.0);
                }
                (c, sum)
            })
            .collect();
        FlyoverBins {
            azimuth_deg,
            polar_deg,
            flights,
            conditions,
            helicopter: db.helicopter.clone(),
            bands_grid: db.bands.clone(),
            campaign: db.meta.campaign_name.clone(),
        }
    }

    /// The hemisphere set of every flyover but those of `without` (indices into the
    /// database's flights): one hemisphere per condition, its repeats pooled in energy, in
    /// increasing order of `(V, γ)`; a condition with no binned sample left is dropped.
    pub fn set_without(&self, without: &[u32]) -> Doc32Set {
        let held_out: Vec<&FlightBins> = without
            .iter()
            .filter_map(|&f| self.flights.get(f as usize).and_then(Option::as_ref))
            .collect();
        let mut hemispheres = Vec::with_capacity(self.conditions.len());
        for (c, whole) in &self.conditions {
            let members = self
                .flights
                .iter()
                .enumerate()
                .filter(|(f, b)| {
                    b.as_ref().is_some_and(|b| b.condition == *c) && !without.contains(&(*f as u32))
                })
                .count();
            if members == 0 {
                continue;
            }
            let mine: Vec<&&FlightBins> = held_out.iter().filter(|b| b.condition == *c).collect();
            let reduced;
            let sums = if mine.is_empty() {
                whole
            } else {
                let mut r = whole.clone();
                for b in mine {
                    r.add(b, -1.0);
                }
                reduced = r;
                &reduced
            };
            let levels_db: Vec<f32> = sums
                .energy
                .iter()
                .zip(&sums.count)
                .map(|(&e, &k)| {
                    if k > 0 && e > 0.0 {
                        (10.0 * (e / f64::from(k)).log10()) as f32
                    } else {
                        f32::NAN
                    }
                })
                .collect();
            if levels_db.iter().all(|l| l.is_nan()) {
                continue;
            }
            hemispheres.push(Doc32Hemisphere {
                name: Doc32Hemisphere::condition_name(c[0], c[1]),
                airspeed_m_s: c[0],
                path_angle_deg: c[1],
                mass_kg: Some(sums.mass_kg / members as f64),
                rotor_speed_rpm: None,
                reference_distance_m: DOC32_REFERENCE_DISTANCE_M,
                reference_atmosphere: icao_reference_atmosphere(),
                azimuth_deg: self.azimuth_deg.clone(),
                polar_deg: self.polar_deg.clone(),
                levels_db,
            });
        }
        Doc32Set {
            hemispheres,
            scaling_factor: DEFAULT_SCALING_FACTOR,
        }
    }

    /// The Doc 32 database of every flyover but those of `without`, predicting with
    /// `effects` (module documentation).
    pub fn database_without(
        &self,
        without: &[u32],
        effects: &crate::effects::EffectList,
    ) -> Result<Database, super::InvariantError> {
        Database::from_doc32(
            &format!("Doc 32 hemispheres of {}", self.campaign),
            self.set_without(without),
            self.bands_grid.clone(),
            self.helicopter.clone(),
            effects,
        )
    }
}
