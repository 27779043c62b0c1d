//! The propagation path between the 1 m sphere around the rotor hub and a microphone.
//!
//! One function, [`Propagator::terms`], computes the per-band change of level and frequency
//! along a path from the model's effect list; [`Propagator::forward`] applies it to an
//! emitted spectrum (1 m → microphone) and [`Propagator::backward`] removes it from a
//! measured one (microphone → 1 m). Because both use the same terms, back- then
//! forward-propagating reproduces the measurement (DESIGN.md "Propagation"), up to the
//! Doppler re-mapping's band smoothing (see the `doppler` effect).
//!
//! Conventions: level terms are gains in dB (negative = loss) evaluated at the received
//! one-third-octave bands; the Doppler factor `D = 1/(1 − M_r)` maps emitted frequency `f`
//! to received `D f`. Forward: emitted band energies → re-mapped by `D` → plus level terms.
//! Backward: measured minus level terms → re-mapped by `1/D`.
//!
//! ```
//! use hemiprint::acoustics::bands::BandGrid;
//! use hemiprint::domain::{Atmosphere, Wind};
//! use hemiprint::effects::{EffectList, PropagationSetup};
//! use hemiprint::propagation::{PathGeometry, Propagator};
//! use nalgebra::Vector3;
//! let bands = BandGrid::standard_50_to_10k();
//! let (atmosphere, wind) = (Atmosphere::default(), Wind::default());
//! let effects = EffectList::parse("spherical-spreading").unwrap();
//! let setup = PropagationSetup { bands: &bands, atmosphere: &atmosphere, wind: &wind, flow_resistivities_kpa_s_m2: &[200.0] };
//! let propagator = effects.propagator(&setup).unwrap();
//! let path = PathGeometry::new(
//!     Vector3::new(0.0, 0.0, 100.0), Vector3::zeros(), Vector3::new(0.0, 0.0, 0.0), 0.0, 200.0);
//! let terms = propagator.terms(&path);
//! assert!((terms.level_db[0] + 40.0).abs() < 1e-12); // 20 log10(100 m / 1 m)
//! ```

pub(crate) mod rays;

pub use rays::{
    Arrival, Eigenray, Endpoints, Profile, RayError, Search, effective_levels_m, ray_tube_area_m2,
    ray_tube_spreading_loss_db,
};

use crate::acoustics::bands::BandGrid;
use crate::acoustics::doppler::remap_levels_db;

use crate::domain::atmosphere::Atmosphere;
use crate::domain::atmosphere::Wind;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Geometry of one emission-to-reception path.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PathGeometry {
    /// Rotor-hub position at emission, G, m.
    pub source_m: Vector3<f64>,
    /// Ground-relative source velocity at emission, m/s.
    pub source_velocity_m_s: Vector3<f64>,
    /// Microphone membrane position, G, m.
    pub observer_m: Vector3<f64>,
    /// Membrane height above the microphone's own ground plane, m.
    pub observer_height_m: f64,
    /// Effective flow resistivity of that ground, kPa s m^-2.
    pub flow_resistivity_kpa_s_m2: f64,
}

impl PathGeometry {
    /// A path from its parts.
    pub fn new(
        source_m: Vector3<f64>,
        source_velocity_m_s: Vector3<f64>,
        observer_m: Vector3<f64>,
        observer_height_m: f64,
        flow_resistivity_kpa_s_m2: f64,
    ) -> PathGeometry {
        PathGeometry {
            source_m,
            source_velocity_m_s,
            observer_m,
            observer_height_m,
            flow_resistivity_kpa_s_m2,
        }
    }

    /// Straight-line distance source → observer, m.
    pub fn distance_m(&self) -> f64 {
        (self.observer_m - self.source_m).norm()
    }

    /// Unit vector from source to observer (G); zero when they coincide.
    pub fn direction(&self) -> Vector3<f64> {
        let d = self.observer_m - self.source_m;
        let n = d.norm();
        if n > 0.0 { d / n } else { Vector3::zeros() }
    }

    /// Elevation of the microphone's ground plane, m.
    pub fn ground_z_m(&self) -> f64 {
        self.observer_m.z - self.observer_height_m
    }

    /// Source height above the microphone's ground plane, m.
    pub fn source_height_m(&self) -> f64 {
        self.source_m.z - self.ground_z_m()
    }

    /// Horizontal source-observer distance, m.
    pub fn horizontal_distance_m(&self) -> f64 {
        (self.observer_m.x - self.source_m.x).hypot(self.observer_m.y - self.source_m.y)
    }

    /// Radial Mach number `M_r = V_s · e / c` of the source towards the observer
    /// (positive when approaching), for speed of sound `c` in m/s.
    pub fn radial_mach(&self, speed_of_sound_m_s: f64) -> f64 {
        self.source_velocity_m_s.dot(&self.direction()) / speed_of_sound_m_s
    }

    /// Mean height of the straight path above the microphone's ground, m.
    pub fn mean_height_m(&self) -> f64 {
        0.5 * (self.source_height_m() + self.observer_height_m)
    }
}

/// The ray joining emission and reception: straight by default; a refraction effect may
/// replace it.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Ray {
    /// Length of the ray, m.
    pub path_length_m: f64,
    /// Travel time, s.
    pub travel_time_s: f64,
    /// Unit launch direction at the source, G (emission → reception).
    pub launch_direction: [f64; 3],
    /// Geometric spreading loss of the ray re 1 m, dB (positive = loss); spherical for a
    /// straight ray.
    pub spreading_loss_db: f64,
    /// True when no eigenray exists (acoustic shadow) and a shadow rule was applied.
    pub shadow: bool,
    /// Grazing angle at the microphone's ground plane, rad: the angle above the horizontal
    /// at which the ray, continued down with its own direction (Snell invariant), meets the
    /// ground; for a straight ray the elevation of the source seen from the microphone
    /// (negative when the source is below the microphone). Ground models may use it.
    #[serde(default)]
    pub ground_grazing_angle_rad: f64,
}

/// The terms of one path: per-band level change, Doppler factor, ray.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PathTerms {
    /// Total per-band level change received − emitted-at-1-m, dB (gain positive), at the
    /// received bands, excluding the Doppler re-mapping.
    pub level_db: Vec<f64>,
    /// Each effect's own per-band terms, in application order.
    pub breakdown: Vec<(String, Vec<f64>)>,
    /// Doppler frequency factor `D` (received / emitted); 1 without the `doppler` effect.
    pub doppler_factor: f64,
    /// The ray.
    pub ray: Ray,
    /// Speed of sound used along the path, m/s.
    pub speed_of_sound_m_s: f64,
}

/// What the propagation effects of a flight are prepared with (once per flight).
#[derive(Debug, Clone, Copy)]
pub struct PropagationSetup<'a> {
    /// Spectral grid.
    pub bands: &'a BandGrid,
    /// The flight's atmosphere.
    pub atmosphere: &'a Atmosphere,
    /// The flight's wind.
    pub wind: &'a Wind,
    /// The effective flow resistivities (kPa s m^-2) of the grounds the paths will end on,
    /// so that ground models are built once per flight.
    pub flow_resistivities_kpa_s_m2: &'a [f64],
}

/// A propagation effect prepared for one flight: evaluated for every path.
pub trait PreparedPropagation: Send + Sync {
    /// The effect's catalog name.
    fn name(&self) -> &'static str;
    /// Order of application: ray geometry (0) before level terms (10) before frequency (20).
    fn order(&self) -> i32 {
        10
    }
    /// Adds this effect's terms for `path` to `terms`. `band_terms_db` is this effect's
    /// own per-band level change (gain positive, loss negative), zeroed by the caller and
    /// summed into `terms.level_db` by the caller.
    fn apply(&self, path: &PathGeometry, terms: &mut PathTerms, band_terms_db: &mut [f64]);
}

/// The effects of a model prepared for one flight's atmosphere and bands.
pub struct Propagator {
    prepared: Vec<Box<dyn PreparedPropagation>>,
    bands: BandGrid,
    atmosphere: Atmosphere,
}

impl std::fmt::Debug for Propagator {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Propagator")
            .field(
                "effects",
                &self.prepared.iter().map(|p| p.name()).collect::<Vec<_>>(),
            )
            .field("bands", &self.bands.len())
            .finish()
    }
}

impl Propagator {
    /// A propagator running `prepared` (applied in their [`PreparedPropagation::order`]) for
    /// the flight of `setup`.
    pub fn new(
        mut prepared: Vec<Box<dyn PreparedPropagation>>,
        setup: &PropagationSetup,
    ) -> Propagator {
        prepared.sort_by_key(|p| p.order());
        Propagator {
            prepared,
            bands: setup.bands.clone(),
            atmosphere: *setup.atmosphere,
        }
    }

    /// The band grid.
    pub fn bands(&self) -> &BandGrid {
        &self.bands
    }

    /// The straight ray of a path, before any effect: length, travel time at the speed of
    /// sound at the path's mean height, launch direction, spherical spreading re 1 m.
    pub fn straight_ray(&self, path: &PathGeometry) -> (Ray, f64) {
        let c = self
            .atmosphere
            .speed_of_sound_m_s_at(path.mean_height_m().max(0.0));
        let r = path.distance_m();
        let e = path.direction();
        (
            Ray {
                path_length_m: r,
                travel_time_s: r / c,
                launch_direction: [e.x, e.y, e.z],
                spreading_loss_db: crate::acoustics::spreading::spherical_spreading_db(r.max(1e-3)),
                shadow: false,
                ground_grazing_angle_rad: (path.source_height_m() - path.observer_height_m)
                    .atan2(path.horizontal_distance_m()),
            },
            c,
        )
    }

    /// The terms of `path` under the model: the one function used in both directions.
    pub fn terms(&self, path: &PathGeometry) -> PathTerms {
        let (ray, c) = self.straight_ray(path);
        let n = self.bands.len();
        let mut terms = PathTerms {
            level_db: vec![0.0; n],
            breakdown: Vec::with_capacity(self.prepared.len()),
            doppler_factor: 1.0,
            ray,
            speed_of_sound_m_s: c,
        };
        let mut own = vec![0.0; n];
        for effect in &self.prepared {
            own.iter_mut().for_each(|x| *x = 0.0);
            effect.apply(path, &mut terms, &mut own);
            for (total, x) in terms.level_db.iter_mut().zip(&own) {
                *total += x;
            }
            terms
                .breakdown
                .push((effect.name().to_string(), own.clone()));
        }
        terms
    }

    /// Received band levels (dB) from band levels emitted at 1 m (dB), along `terms`.
    /// Missing (`NaN`) emitted bands stay missing where they dominate a received band.
    pub fn forward(&self, emitted_db: &[f64], terms: &PathTerms) -> Vec<f64> {
        let mut shifted = remap_levels_db(emitted_db, &self.bands, terms.doppler_factor);
        for (l, t) in shifted.iter_mut().zip(&terms.level_db) {
            *l += t;
        }
        shifted
    }

    /// Band levels at 1 m (dB) from received band levels (dB), removing `terms`.
    pub fn backward(&self, received_db: &[f64], terms: &PathTerms) -> Vec<f64> {
        let unlevelled: Vec<f64> = received_db
            .iter()
            .zip(&terms.level_db)
            .map(|(l, t)| l - t)
            .collect();
        remap_levels_db(&unlevelled, &self.bands, 1.0 / terms.doppler_factor)
    }
}

impl Propagator {
    /// Band levels at 1 m with the level terms removed but the Doppler shift kept: the
    /// form stored in databases, tagged with the path's Doppler factor (THEORY.md 3.4).
    pub fn backward_levels(&self, received_db: &[f64], terms: &PathTerms) -> Vec<f64> {
        received_db
            .iter()
            .zip(&terms.level_db)
            .map(|(l, t)| l - t)
            .collect()
    }

    /// Received band levels from a stored 1 m spectrum that still carries the Doppler
    /// factor `sample_doppler` of its own path: re-mapped by `D / sample_doppler`, then
    /// the level terms added. At the sample's own path this is exactly the inverse of
    /// [`Propagator::backward_levels`].
    pub fn forward_from_sample(
        &self,
        sample_db: &[f64],
        sample_doppler: f64,
        terms: &PathTerms,
    ) -> Vec<f64> {
        let ratio = terms.doppler_factor / sample_doppler;
        let mut out = if (ratio - 1.0).abs() < 1e-12 {
            sample_db.to_vec()
        } else {
            remap_levels_db(sample_db, &self.bands, ratio)
        };
        for (l, t) in out.iter_mut().zip(&terms.level_db) {
            *l += t;
        }
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn flat_per_band_spectrum_stays_flat_including_edges() {
        let bands = BandGrid::standard_50_to_10k();
        let flat = vec![80.0; bands.len()];
        for factor in [0.83, 0.95, 1.1, 1.25] {
            let shifted = remap_levels_db(&flat, &bands, factor);
            for l in &shifted {
                assert!((l - 80.0).abs() < 0.05, "factor {factor}: {l}");
            }
        }
    }

    #[test]
    fn missing_bands_stay_missing() {
        let bands = BandGrid::standard_50_to_10k();
        let mut levels = vec![70.0; bands.len()];
        levels[10] = f64::NAN;
        let shifted = remap_levels_db(&levels, &bands, 1.02);
        assert!(shifted[10].is_nan());
        assert!(shifted[5].is_finite() && shifted[20].is_finite());
    }
}
