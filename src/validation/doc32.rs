//! The ECAC Doc 32 / NORAH2 method as a leave-one-out prediction core: the baseline the seed
//! method is measured against (`validate --method doc32`, `--versus-method`).
//!
//! The same folds, the same flyovers, the same residuals at every grain as the seed core;
//! what differs is the emission model. Each fold's database is the Doc 32 hemisphere set of
//! the other flyovers ([`FlyoverBins`]: one hemisphere per `(V, γ)` condition, the
//! back-propagated samples binned in energy on the 10° grid at 60 m, repeats pooled), and
//! the held-out flyover is predicted through the Doc 32 chain of the footprint core
//! ([`crate::footprint::Predictor`] on a Doc 32 database: flight-condition interpolation,
//! gap fill, bilinear lookup in the track's frame) with the Doc 32 propagation (spreading,
//! absorption, ground; no Doppler: [`DOC32_DEFAULT_EFFECTS`]). The binning is done once per
//! run; a fold regroups the other flyovers' bins.

use super::core::predict_with;
use super::loo::{FlyoverPredictor, FlyoverRequest, FoldPredictor, Folds, PredictedFlyover};
use crate::database::{DOC32_DEFAULT_EFFECTS, Database, FlyoverBins};
use crate::effects::EffectList;
use crate::footprint::Predictor;

/// The Doc 32 prediction core (module documentation).
#[derive(Debug, Clone, Copy, Default)]
pub struct Doc32Core;

/// The Doc 32 chain's effect list.
fn doc32_effects() -> EffectList {
    EffectList::parse(DOC32_DEFAULT_EFFECTS).expect("built-in effects")
}

fn predict_from_bins(
    bins: &FlyoverBins,
    without: &[u32],
    request: &FlyoverRequest,
) -> Result<PredictedFlyover, String> {
    let effects = doc32_effects();
    let db = bins
        .database_without(without, &effects)
        .map_err(|e| format!("Doc 32 hemispheres without it: {e}"))?;
    let predictor = Predictor::new(&db).map_err(|e| e.to_string())?;
    predict_with(&predictor, &[], request)
}

impl FlyoverPredictor for Doc32Core {
    fn predict_flyover(
        &self,
        database: &Database,
        request: &FlyoverRequest,
    ) -> Result<PredictedFlyover, String> {
        predict_from_bins(&FlyoverBins::new(database), &[], request)
    }

    fn prepare<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        let whole = folds.database_without_none().map(|db| {
            (
                FlyoverBins::new(&db),
                db.flights.iter().map(|f| f.id.clone()).collect(),
            )
        });
        Box::new(Doc32Folds { whole })
    }

    fn prepare_in_sample<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        let whole = folds
            .database_without_none()
            .map(|db| (FlyoverBins::new(&db), Vec::new()));
        Box::new(Doc32Folds { whole })
    }
}

/// The binned flyovers of the whole campaign and their ids (empty: in-sample, nothing held
/// out).
struct Doc32Folds {
    whole: Result<(FlyoverBins, Vec<String>), String>,
}

impl FoldPredictor for Doc32Folds {
    fn predict_held_out(&self, request: &FlyoverRequest) -> Result<PredictedFlyover, String> {
        let (bins, ids) = self.whole.as_ref().map_err(Clone::clone)?;
        let without: Vec<u32> = ids
            .iter()
            .enumerate()
            .filter(|(_, id)| **id == request.flight.id)
            .map(|(i, _)| i as u32)
            .collect();
        predict_from_bins(bins, &without, request)
    }
}
