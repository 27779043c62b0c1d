//! `doc32-ground`: the ground term of ECAC Doc 32 / the NORAH2 guidance (Eq. 28-35,
//! [`crate::acoustics::doc32_ground`]): the spherical reflection coefficient at each band's
//! centre frequency with the guidance's Delany-Bazley impedance, the analytic in-band
//! interference factor, and the speed of sound fixed at 346.1 m/s. The convention a user
//! selects to reproduce a Doc 32 tool's numbers; hemiprint's physics is `ground-reflection`.
//! Only the exact path kernel carries it (a footprint with it falls back to the exact
//! predictor).

use super::{
    Effect, EffectError, EffectInfo, PathTabulation, PreparedPropagation, PropagationSetup, Stage,
};
use crate::acoustics::doc32_ground::{DOC32_SPEED_OF_SOUND_M_S, doc32_ground_effect_db};
use crate::propagation::{PathGeometry, PathTerms};

/// The Doc 32 ground effect.
#[derive(Debug, Clone, Copy, Default)]
pub struct Doc32Ground;

impl Effect for Doc32Ground {
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::ExactOnly
    }

    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "doc32-ground".into(),
            version: 1,
            stages: vec![Stage::Propagation],
            description: "The ground term of ECAC Doc 32 / NORAH2: point source over a \
                          locally reacting plane, spherical reflection coefficient at the \
                          band centre (guidance Delany-Bazley impedance), analytic in-band \
                          interference factor, speed of sound fixed at 346.1 m/s; heights \
                          below 0.1 m taken as 0.1 m."
                .into(),
            reference: "ECAC Doc 32 (1st ed.); NORAH2 modelling guidance EASA.2020.FC.06 \
                        SC01.D1.5d, Eq. 28-35"
                .into(),
            acts_through: super::ground_reflection::ground_variables(),
            parameters: vec![(
                "speed_of_sound_m_s".into(),
                format!("{DOC32_SPEED_OF_SOUND_M_S}"),
            )],
        }
    }

    fn prepare_propagation(
        &self,
        setup: &PropagationSetup,
    ) -> Result<Option<Box<dyn PreparedPropagation>>, EffectError> {
        Ok(Some(Box::new(PreparedDoc32Ground {
            centres_hz: setup.bands.exact_mid_hz(),
        })))
    }
}

struct PreparedDoc32Ground {
    centres_hz: Vec<f64>,
}

impl PreparedPropagation for PreparedDoc32Ground {
    fn name(&self) -> &'static str {
        "doc32-ground"
    }
    fn apply(&self, path: &PathGeometry, _terms: &mut PathTerms, band_terms_db: &mut [f64]) {
        let sigma_pa = path.flow_resistivity_kpa_s_m2 * 1e3;
        let (hs, hr, dp) = (
            path.source_height_m(),
            path.observer_height_m,
            path.horizontal_distance_m(),
        );
        for (out, &f) in band_terms_db.iter_mut().zip(&self.centres_hz) {
            *out = doc32_ground_effect_db(f, hs, hr, dp, sigma_pa, DOC32_SPEED_OF_SOUND_M_S);
        }
    }
}
