//! `doc32-absorption`: the atmospheric absorption of ECAC Doc 32 / the NORAH2 guidance
//! (Eq. 26/27): the ISO 9613-1 pure-tone coefficient at each band's exact mid-band frequency
//! for the ground's atmosphere, uniform along the path, `−α_b r`. The convention a user
//! selects to reproduce a Doc 32 tool's numbers; hemiprint's physics is
//! `atmospheric-absorption`, which follows the stratified atmosphere (THEORY.md section 3.2).
//! Only the exact path kernel carries it.

use super::{
    Effect, EffectError, EffectInfo, PathTabulation, PreparedPropagation, PropagationSetup, Stage,
    Variable,
};
use crate::acoustics::absorption::band_absorption_db_per_m;
use crate::propagation::{PathGeometry, PathTerms};

/// The Doc 32 absorption.
#[derive(Debug, Clone, Copy, Default)]
pub struct Doc32Absorption;

impl Effect for Doc32Absorption {
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::ExactOnly
    }

    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "doc32-absorption".into(),
            version: 1,
            stages: vec![Stage::Propagation],
            description: "The absorption of ECAC Doc 32 / NORAH2: ISO 9613-1 pure-tone \
                          coefficient at each band's exact mid-band frequency for the \
                          ground's temperature, humidity and pressure, uniform along the \
                          path."
                .into(),
            reference: "ISO 9613-1:1993; NORAH2 modelling guidance EASA.2020.FC.06 \
                        SC01.D1.5d, Eq. 26-27"
                .into(),
            acts_through: vec![
                Variable::Distance,
                Variable::Band,
                Variable::Temperature,
                Variable::Humidity,
            ],
            parameters: vec![],
        }
    }

    fn prepare_propagation(
        &self,
        setup: &PropagationSetup,
    ) -> Result<Option<Box<dyn PreparedPropagation>>, EffectError> {
        Ok(Some(Box::new(PreparedDoc32Absorption {
            alpha_db_per_m: band_absorption_db_per_m(setup.bands, setup.atmosphere),
        })))
    }
}

struct PreparedDoc32Absorption {
    alpha_db_per_m: Vec<f64>,
}

impl PreparedPropagation for PreparedDoc32Absorption {
    fn name(&self) -> &'static str {
        "doc32-absorption"
    }
    fn apply(&self, _path: &PathGeometry, terms: &mut PathTerms, band_terms_db: &mut [f64]) {
        let r = terms.ray.path_length_m;
        for (out, a) in band_terms_db.iter_mut().zip(&self.alpha_db_per_m) {
            *out = -a * r;
        }
    }
}
