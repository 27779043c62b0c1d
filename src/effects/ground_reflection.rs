//! `ground-reflection`: the excess attenuation of a flat impedance ground under each
//! microphone — Delany-Bazley impedance from the microphone's flow resistivity, the
//! spherical-wave reflection coefficient, band-averaged over each one-third-octave band
//! ([`crate::acoustics::ground::ground_effect_band_db`]).

use super::{
    Effect, EffectError, EffectInfo, PathTabulation, PreparedPropagation, PropagationSetup, Stage,
    Variable,
};
use crate::acoustics::bands::Band;
use crate::acoustics::ground::{GroundBandModel, GroundGeometry};
use crate::propagation::{PathGeometry, PathTerms};

/// The variables a ground term of a flat impedance plane acts through (this effect's and
/// `doc32-ground`'s).
pub(super) fn ground_variables() -> Vec<Variable> {
    vec![
        Variable::GroundType,
        Variable::MicrophoneHeight,
        Variable::ElevationAngle,
        Variable::Band,
        Variable::Distance,
    ]
}

/// The ground-reflection effect.
#[derive(Debug, Clone, Copy, Default)]
pub struct GroundReflection;

impl Effect for GroundReflection {
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::GroundReflection
    }

    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "ground-reflection".into(),
            version: 1,
            stages: vec![Stage::Propagation],
            description: "Direct and ground-reflected waves over a locally reacting \
                          impedance plane: Delany-Bazley impedance from the microphone's \
                          effective flow resistivity, spherical-wave reflection coefficient \
                          with the boundary-loss factor, energy-averaged over each band; \
                          +6 dB for a ground-board microphone at low frequency."
                .into(),
            reference: "Delany & Bazley, Appl. Acoust. 3 (1970) 105-116; Chien & Soroka, \
                        J. Sound Vib. 43 (1975) 9-20; Attenborough, Li & Horoshenkov, \
                        Predicting Outdoor Sound (2007), ch. 2"
                .into(),
            acts_through: ground_variables(),
            parameters: vec![],
        }
    }

    fn prepare_propagation(
        &self,
        setup: &PropagationSetup,
    ) -> Result<Option<Box<dyn PreparedPropagation>>, EffectError> {
        let bands = setup.bands.bands().to_vec();
        let c = setup.atmosphere.speed_of_sound_m_s();
        let mut models = Vec::new();
        for &sigma in setup.flow_resistivities_kpa_s_m2 {
            if models.iter().any(|(s, _)| *s == sigma) {
                continue;
            }
            let model =
                GroundBandModel::new(&bands, sigma, c).map_err(|e| EffectError::Unsupported {
                    effect: "ground-reflection".into(),
                    reason: e.to_string(),
                })?;
            models.push((sigma, model));
        }
        Ok(Some(Box::new(PreparedGround {
            bands,
            speed_of_sound_m_s: c,
            models,
        })))
    }
}

/// The ground models of one flight, one per flow resistivity announced in the setup;
/// a path over any other ground builds its model on the spot (slower, same numbers).
struct PreparedGround {
    bands: Vec<Band>,
    speed_of_sound_m_s: f64,
    models: Vec<(f64, GroundBandModel)>,
}

impl PreparedPropagation for PreparedGround {
    fn name(&self) -> &'static str {
        "ground-reflection"
    }
    fn apply(&self, path: &PathGeometry, _terms: &mut PathTerms, band_terms_db: &mut [f64]) {
        let geometry = GroundGeometry {
            source_height_m: path.source_height_m().max(0.0),
            receiver_height_m: path.observer_height_m.max(0.0),
            horizontal_distance_m: path.horizontal_distance_m(),
        };
        let sigma = path.flow_resistivity_kpa_s_m2;
        match self.models.iter().find(|(s, _)| *s == sigma) {
            Some((_, model)) => model.spectrum_db(&geometry, band_terms_db),
            None => match GroundBandModel::new(&self.bands, sigma, self.speed_of_sound_m_s) {
                Ok(model) => model.spectrum_db(&geometry, band_terms_db),
                Err(_) => band_terms_db.iter_mut().for_each(|x| *x = f64::NAN),
            },
        }
    }
}
