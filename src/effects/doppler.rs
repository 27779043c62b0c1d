//! `doppler`: the frequency shift `D = 1/(1 − M_r)` of a moving source heard by a fixed
//! observer, applied to band spectra by the energy-preserving band re-mapping of
//! [`crate::acoustics::doppler`].
//!
//! `M_r = V_s · e / c` is the radial Mach number of the ground-relative source velocity
//! towards the observer at emission, with `c` at the path's mean height (straight rays,
//! medium at rest, as in the seed tool). The level change of the shift is only the
//! re-distribution of energy over bands: the convective amplification of the source is
//! part of the measured emission hemisphere, not of propagation.
//!
//! Band re-mapping smooths: re-mapping by `D` then by `1/D` is not the identity for a
//! spectrum with structure finer than a band. THEORY.md states the resulting error.

use super::{
    Effect, EffectError, EffectInfo, PathTabulation, PreparedPropagation, PropagationSetup, Stage,
    Variable,
};
use crate::acoustics::doppler::doppler_frequency_factor;
use crate::propagation::{PathGeometry, PathTerms};

/// The Doppler effect.
#[derive(Debug, Clone, Copy, Default)]
pub struct Doppler;

impl Effect for Doppler {
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::Doppler
    }

    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "doppler".into(),
            version: 1,
            stages: vec![Stage::Propagation],
            description: "Frequency shift of a moving source, f_received = f_emitted / \
                          (1 - M_r), with M_r the radial Mach number towards the observer \
                          at emission; band energies are re-mapped onto the shifted bands \
                          conserving energy."
                .into(),
            reference: "Pierce, Acoustics (1989), Eq. 11-2.13; Morse & Ingard, Theoretical \
                        Acoustics (1968), Eq. 11.2.6"
                .into(),
            acts_through: vec![Variable::DopplerFactor, Variable::Phi3, Variable::Airspeed],
            parameters: vec![],
        }
    }

    fn prepare_propagation(
        &self,
        setup: &PropagationSetup,
    ) -> Result<Option<Box<dyn PreparedPropagation>>, EffectError> {
        let bands = setup.bands.bands();
        if bands.windows(2).any(|w| w[1].index != w[0].index + 1) {
            return Err(EffectError::Unsupported {
                effect: "doppler".into(),
                reason: "the band re-mapping needs contiguous one-third-octave bands".into(),
            });
        }
        Ok(Some(Box::new(PreparedDoppler)))
    }
}

struct PreparedDoppler;

impl PreparedPropagation for PreparedDoppler {
    fn name(&self) -> &'static str {
        "doppler"
    }
    fn order(&self) -> i32 {
        20
    }
    fn apply(&self, path: &PathGeometry, terms: &mut PathTerms, _band_terms_db: &mut [f64]) {
        let mach = path.radial_mach(terms.speed_of_sound_m_s);
        // Subsonic helicopters: |M_r| < 0.5; clamp keeps D finite on any input.
        terms.doppler_factor = doppler_frequency_factor(mach.clamp(-0.95, 0.95));
    }
}
