//! The source stage: a change of the emission's level, per band, as a function of the
//! emission state (keys, trim, attitude, rates, the flight's atmosphere and mass, the
//! helicopter) and of the emission direction in the helicopter frame.
//!
//! Ingest applies it inversely: every directivity sample back-propagated to the 1 m sphere
//! is normalised by `−ΔL_b(s, d)`, so that the hemispheres hold the emission of a reference
//! state where the effect is zero. Every prediction applies it forward: the interpolated
//! emission of an instant towards direction `d` gets `+ΔL_b(s, d)` before the Doppler
//! re-mapping (the exact path kernel) or on the received bands (the tabulated carpet
//! kernel's per-instant emission grid, where it is evaluated once per grid node). An effect
//! whose change does not depend on the direction says so
//! ([`PreparedSource::depends_on_direction`]) and is evaluated once per instant.
//!
//! ```
//! use hemiprint::effects::EffectList;
//! // No built-in effect acts at the source stage: the seed list's correction is empty.
//! assert!(EffectList::seed().source_correction(
//!     &hemiprint::effects::KeyContext {
//!         helicopter: &hemiprint::domain::Helicopter::ec135_like(),
//!         mass_kg: 2500.0,
//!         atmosphere: &Default::default(),
//!         wind: &Default::default(),
//!     },
//!     &hemiprint::acoustics::bands::BandGrid::standard_50_to_10k(),
//! ).unwrap().is_empty());
//! ```

use super::KeyedInstant;
use crate::geometry::frames::Directivity;

/// A source-stage effect prepared for one flight (its atmosphere, mass, helicopter and
/// bands).
pub trait PreparedSource: Send + Sync {
    /// The effect's name.
    fn name(&self) -> &'static str;

    /// Whether the change depends on the emission direction (default: yes). A change that
    /// does not is evaluated once per emission instant.
    fn depends_on_direction(&self) -> bool {
        true
    }

    /// Adds this effect's level change of the emission, dB per band (positive: louder), at
    /// `instant` towards `direction` (helicopter frame), to `band_db`.
    fn add_level_change_db(
        &self,
        instant: &KeyedInstant,
        direction: &Directivity,
        band_db: &mut [f64],
    );
}

/// The source-stage effects of a list, prepared for one flight
/// ([`super::EffectList::source_correction`]).
pub struct SourceCorrection {
    prepared: Vec<Box<dyn PreparedSource>>,
    bands: usize,
}

impl std::fmt::Debug for SourceCorrection {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("SourceCorrection")
            .field(
                "effects",
                &self.prepared.iter().map(|p| p.name()).collect::<Vec<_>>(),
            )
            .finish()
    }
}

impl SourceCorrection {
    /// The correction of `prepared` over `bands` bands.
    pub fn new(prepared: Vec<Box<dyn PreparedSource>>, bands: usize) -> SourceCorrection {
        SourceCorrection { prepared, bands }
    }

    /// True when no effect acts at the source stage (every path then skips it).
    pub fn is_empty(&self) -> bool {
        self.prepared.is_empty()
    }

    /// Whether any effect's change depends on the direction.
    pub fn depends_on_direction(&self) -> bool {
        self.prepared.iter().any(|p| p.depends_on_direction())
    }

    /// `ΔL_b(s, d)`, dB per band, summed over the effects, into `out` (resized to the
    /// bands).
    pub fn level_change_db(
        &self,
        instant: &KeyedInstant,
        direction: &Directivity,
        out: &mut Vec<f64>,
    ) {
        out.clear();
        out.resize(self.bands, 0.0);
        for p in &self.prepared {
            p.add_level_change_db(instant, direction, out);
        }
    }

    /// The direction-independent change of `instant` (any direction: only valid when
    /// [`SourceCorrection::depends_on_direction`] is false).
    pub fn instant_level_change_db(&self, instant: &KeyedInstant) -> Vec<f64> {
        let mut out = Vec::new();
        self.level_change_db(
            instant,
            &Directivity {
                theta3_deg: 0.0,
                phi3_deg: 0.0,
            },
            &mut out,
        );
        out
    }
}
