//! `spherical-spreading`: the geometric spreading of a point source, `20 log10(r / 1 m)`.
//!
//! The loss is taken from the path's ray ([`crate::propagation::Ray::spreading_loss_db`]),
//! which is spherical for a straight ray and the ray-tube loss when a refraction effect
//! replaces the ray.

use super::{
    Effect, EffectError, EffectInfo, PathTabulation, PreparedPropagation, PropagationSetup, Stage,
    Variable,
};
use crate::propagation::{PathGeometry, PathTerms};

/// The spherical-spreading effect.
#[derive(Debug, Clone, Copy, Default)]
pub struct SphericalSpreading;

impl Effect for SphericalSpreading {
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::SphericalSpreading
    }

    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "spherical-spreading".into(),
            version: 1,
            stages: vec![Stage::Propagation],
            description: "Free-field spreading of a point source: the intensity falls as \
                          1/r^2, a loss of 20 log10(r / 1 m) dB between the 1 m sphere and \
                          the microphone at distance r along the ray."
                .into(),
            reference: "Pierce, Acoustics (1989), Eq. 1-7.3; ISO 9613-2:1996, Eq. 7 (A_div)".into(),
            acts_through: vec![Variable::Distance],
            parameters: vec![("reference_distance_m".into(), "1".into())],
        }
    }

    fn prepare_propagation(
        &self,
        _setup: &PropagationSetup,
    ) -> Result<Option<Box<dyn PreparedPropagation>>, EffectError> {
        Ok(Some(Box::new(PreparedSpreading)))
    }
}

struct PreparedSpreading;

impl PreparedPropagation for PreparedSpreading {
    fn name(&self) -> &'static str {
        "spherical-spreading"
    }
    fn apply(&self, _path: &PathGeometry, terms: &mut PathTerms, band_terms_db: &mut [f64]) {
        let loss = terms.ray.spreading_loss_db;
        band_terms_db.iter_mut().for_each(|x| *x = -loss);
    }
}
