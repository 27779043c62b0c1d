//! The footprint prediction core as the leave-one-out runner's [`FlyoverPredictor`]: the
//! same [`Predictor`] and the same runtime path as footprints, with band levels kept and
//! the exact (not tabulated) ground effect.
//!
//! A leave-one-out run prepares the emission conditions of the whole campaign once
//! ([`PredictorParts`]: one directivity triangulation per condition) and builds each fold's
//! predictor from them ([`PredictorParts::without_flights`]: the key index over the keys
//! left, and the conditions shared with the held-out flyover rebuilt without its samples).
//! That predictor is bit-identical to [`Predictor::new`] on the fold's assembled database,
//! so the residuals are those of rebuilding everything per fold, at the cost of one key
//! index per fold (THEORY.md section 11, "Cost").

use super::loo::{
    FlyoverPredictor, FlyoverRequest, FoldPredictor, Folds, InstantSupport, PredictedFlyover,
    ReceivedHistory,
};
use crate::database::Database;
use crate::database::ingest::assemble;
use crate::footprint::predictor::{
    ConditionPooling, PredictOptions, Predictor, PredictorParts, Receiver,
};

/// The footprint predictor: per fold, the predictor of the database without the held-out
/// flyover, its emission conditions pooled with the default [`ConditionPooling`].
#[derive(Debug, Clone, Copy, Default)]
pub struct FootprintCore;

impl FlyoverPredictor for FootprintCore {
    fn predict_flyover(
        &self,
        database: &Database,
        request: &FlyoverRequest,
    ) -> Result<PredictedFlyover, String> {
        PooledCore::default().predict_flyover(database, request)
    }

    fn prepare<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        prepare_pooled(ConditionPooling::default(), folds)
    }
}

/// The footprint predictor with an explicit pooling of the database's hemispheres into
/// emission conditions ([`Predictor::with_pooling`]); `PooledCore::default()` is
/// [`FootprintCore`].
#[derive(Debug, Clone, Copy, Default, PartialEq)]
pub struct PooledCore(pub ConditionPooling);

impl FlyoverPredictor for PooledCore {
    fn predict_flyover(
        &self,
        database: &Database,
        request: &FlyoverRequest,
    ) -> Result<PredictedFlyover, String> {
        let predictor = Predictor::with_pooling(database, self.0).map_err(|e| e.to_string())?;
        predict_with(&predictor, request)
    }

    fn prepare<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        prepare_pooled(self.0, folds)
    }
}

/// The shared parts of one run: the whole campaign's conditions under `pooling`.
fn prepare_pooled<'a>(pooling: ConditionPooling, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
    let whole = assemble(
        folds.campaign,
        folds.effects,
        folds.options,
        folds.parts,
        &[],
    )
    .map(|db| PredictorParts::with_pooling(db, pooling))
    .map_err(|e| format!("database without it: {e}"));
    Box::new(SharedParts { whole })
}

/// The emission conditions of the whole campaign, shared by every fold.
struct SharedParts {
    /// `Err` when the whole campaign assembles into no database (then no fold does).
    whole: Result<PredictorParts, String>,
}

impl FoldPredictor for SharedParts {
    fn predict_held_out(&self, request: &FlyoverRequest) -> Result<PredictedFlyover, String> {
        let parts = self.whole.as_ref().map_err(Clone::clone)?;
        let held_out: Vec<u32> = parts
            .database()
            .flights
            .iter()
            .enumerate()
            .filter(|(_, f)| f.id == request.flight.id)
            .map(|(i, _)| i as u32)
            .collect();
        let predictor = parts
            .without_flights(&held_out)
            .map_err(|e| e.to_string())?;
        predict_with(&predictor, request)
    }
}

/// Predicts the request's flyover at every campaign microphone with `predictor`.
fn predict_with(
    predictor: &Predictor,
    request: &FlyoverRequest,
) -> Result<PredictedFlyover, String> {
    let receivers: Vec<Receiver> = request
        .campaign
        .microphones
        .iter()
        .map(Receiver::from_microphone)
        .collect();
    let options = PredictOptions {
        band_levels: true,
        tabulated_ground: false,
    };
    let p = predictor
        .predict_keyed(
            request.instants,
            request.flight.mass_kg,
            &request.flight.atmosphere,
            &request.flight.wind,
            &receivers,
            &options,
        )
        .map_err(|e| e.to_string())?;
    Ok(PredictedFlyover {
        instants: p
            .instants
            .iter()
            .map(|k| InstantSupport {
                outside_hull: k.outside_hull,
            })
            .collect(),
        microphones: p
            .receivers
            .into_iter()
            .map(|r| ReceivedHistory {
                reception_s: r.reception_s,
                levels_db: r.levels_db,
            })
            .collect(),
    })
}
