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
    ReceivedHistory, SupportState,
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

    fn shared_parts_pooling(&self) -> Option<ConditionPooling> {
        Some(ConditionPooling::default())
    }

    fn prepare<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        prepare_pooled(ConditionPooling::default(), folds)
    }

    fn prepare_in_sample<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        in_sample_pooled(ConditionPooling::default(), folds)
    }

    fn prepare_with_in_sample<'a>(
        &'a self,
        folds: Folds<'a>,
    ) -> (Box<dyn FoldPredictor + 'a>, Box<dyn FoldPredictor + 'a>) {
        prepare_pooled_with_in_sample(ConditionPooling::default(), folds)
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
        let predictor = Predictor::with_effects(database, self.0, Some(request.effects))
            .map_err(|e| e.to_string())?;
        predict_with(&predictor, &origins(database, |_| true), request)
    }

    fn shared_parts_pooling(&self) -> Option<ConditionPooling> {
        Some(self.0)
    }

    fn prepare<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        prepare_pooled(self.0, folds)
    }

    fn prepare_in_sample<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        in_sample_pooled(self.0, folds)
    }

    fn prepare_with_in_sample<'a>(
        &'a self,
        folds: Folds<'a>,
    ) -> (Box<dyn FoldPredictor + 'a>, Box<dyn FoldPredictor + 'a>) {
        prepare_pooled_with_in_sample(self.0, folds)
    }
}

/// The in-sample run's predictor: the whole campaign's database under `pooling`, built once.
fn in_sample_pooled<'a>(
    pooling: ConditionPooling,
    folds: Folds<'a>,
) -> Box<dyn FoldPredictor + 'a> {
    let whole = folds.database_without_none().and_then(|db| {
        let origin = origins(&db, |_| true);
        Predictor::with_effects(&db, pooling, Some(folds.effects))
            .map(|p| (p, origin))
            .map_err(|e| e.to_string())
    });
    Box::new(InSample { whole })
}

/// The in-sample predictor: the whole campaign's, built once.
struct InSample {
    whole: Result<(Predictor, Vec<HemisphereOrigin>), String>,
}

impl FoldPredictor for InSample {
    fn predict_held_out(&self, request: &FlyoverRequest) -> Result<PredictedFlyover, String> {
        let (predictor, origin) = self.whole.as_ref().map_err(Clone::clone)?;
        predict_with(predictor, origin, request)
    }
}

/// The shared parts of one run: the whole campaign's conditions under `pooling`.
fn prepare_pooled<'a>(pooling: ConditionPooling, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
    Box::new(SharedParts {
        whole: pooled_parts(pooling, folds),
    })
}

/// Leave-one-out and in-sample from one set of parts: the in-sample predictor is the
/// parts' predictor without any flyover, sharing every prepared condition with the folds
/// (a rebuild's result, bit for bit; [`PredictorParts::without_flights`]).
fn prepare_pooled_with_in_sample<'a>(
    pooling: ConditionPooling,
    folds: Folds<'a>,
) -> (Box<dyn FoldPredictor + 'a>, Box<dyn FoldPredictor + 'a>) {
    let whole = pooled_parts(pooling, folds);
    let in_sample: Box<dyn FoldPredictor + 'a> = match &whole {
        Ok((parts, origin)) => Box::new(InSample {
            whole: parts
                .without_flights(&[])
                .map(|p| (p, origin.clone()))
                .map_err(|e| format!("database of the whole campaign: {e}")),
        }),
        // The in-sample run's own message for a campaign that assembles into nothing.
        Err(_) => in_sample_pooled(pooling, folds),
    };
    (Box::new(SharedParts { whole }), in_sample)
}

/// A pooled core whose first leave-one-out preparation takes parts already built (a
/// fitted fold's, `PredictorParts::with_levels_of`) instead of assembling and preparing
/// them; every other call is [`PooledCore`]'s. The parts must be those [`PooledCore`] would
/// prepare from the run's [`Folds`].
pub(crate) struct GivenParts {
    pooling: ConditionPooling,
    parts: std::sync::Mutex<Option<PredictorParts>>,
}

impl GivenParts {
    pub(crate) fn new(parts: PredictorParts) -> GivenParts {
        GivenParts {
            pooling: parts.pooling(),
            parts: std::sync::Mutex::new(Some(parts)),
        }
    }
}

impl FlyoverPredictor for GivenParts {
    fn predict_flyover(
        &self,
        database: &Database,
        request: &FlyoverRequest,
    ) -> Result<PredictedFlyover, String> {
        PooledCore(self.pooling).predict_flyover(database, request)
    }

    fn prepare<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        let given = self.parts.lock().ok().and_then(|mut p| p.take());
        match given {
            Some(parts) => {
                let origin = origins(parts.database(), |_| true);
                Box::new(SharedParts {
                    whole: Ok((parts, origin)),
                })
            }
            None => prepare_pooled(self.pooling, folds),
        }
    }

    fn prepare_in_sample<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        in_sample_pooled(self.pooling, folds)
    }

    fn prepare_with_in_sample<'a>(
        &'a self,
        folds: Folds<'a>,
    ) -> (Box<dyn FoldPredictor + 'a>, Box<dyn FoldPredictor + 'a>) {
        prepare_pooled_with_in_sample(self.pooling, folds)
    }

    fn shared_parts_pooling(&self) -> Option<ConditionPooling> {
        Some(self.pooling)
    }
}

/// The whole campaign's conditions under `pooling`, with the origin of each hemisphere.
fn pooled_parts(
    pooling: ConditionPooling,
    folds: Folds<'_>,
) -> Result<(PredictorParts, Vec<HemisphereOrigin>), String> {
    assemble(
        folds.campaign,
        folds.effects,
        folds.options,
        folds.parts,
        &[],
    )
    .map(|db| {
        let origin = origins(&db, |_| true);
        (
            PredictorParts::with_effects(db, pooling, Some(folds.effects.clone())),
            origin,
        )
    })
    .map_err(|e| format!("database without it: {e}"))
}

/// The emission conditions of the whole campaign, shared by every fold, with the origin of
/// each of its hemispheres.
struct SharedParts {
    /// `Err` when the whole campaign assembles into no database (then no fold does).
    whole: Result<(PredictorParts, Vec<HemisphereOrigin>), String>,
}

impl FoldPredictor for SharedParts {
    fn predict_held_out(&self, request: &FlyoverRequest) -> Result<PredictedFlyover, String> {
        let (parts, whole_origin) = self.whole.as_ref().map_err(Clone::clone)?;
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
        // The origin of each hemisphere left, in order (the predictor's indices).
        let origin: Vec<HemisphereOrigin> = whole_origin
            .iter()
            .filter(|o| !held_out.contains(&o.flight))
            .copied()
            .collect();
        predict_with(&predictor, &origin, request)
    }
}

/// Where one of a predictor's hemispheres came from: its flyover (index into the database's
/// flights) and the emission state the diagnosis compares the held-out flyover's with.
#[derive(Debug, Clone, Copy)]
pub(crate) struct HemisphereOrigin {
    /// The flyover.
    pub flight: u32,
    /// Its emission state.
    pub state: SupportState,
}

/// The origin of every hemisphere of `db` whose flyover `keep` accepts, in database order
/// (the indices of a predictor built from those hemispheres).
pub(crate) fn origins(db: &Database, keep: impl Fn(u32) -> bool) -> Vec<HemisphereOrigin> {
    db.hemispheres
        .iter()
        .filter(|h| keep(h.flight))
        .map(|h| HemisphereOrigin {
            flight: h.flight,
            state: SupportState::of_hemisphere(h),
        })
        .collect()
}

/// The hemispheres behind key weights `(condition, weight)`, each with its share: a
/// condition's weight shared equally among its member hemispheres (the predictor's
/// indices); conditions without weight or members give none.
pub(crate) fn member_shares<'a>(
    predictor: &'a Predictor,
    weights: &'a [(usize, f64)],
) -> impl Iterator<Item = (usize, f64)> + 'a {
    weights.iter().flat_map(move |&(c, w)| {
        let members = predictor.condition_hemispheres(c);
        let share = if w > 0.0 && !members.is_empty() {
            w / members.len() as f64
        } else {
            0.0
        };
        members
            .iter()
            .filter(move |_| share > 0.0)
            .map(move |&h| (h, share))
    })
}

/// The weighted mean emission state of the hemispheres behind key weights
/// `(condition, weight)` ([`member_shares`]), `None` without weight or origins.
fn support_state(
    predictor: &Predictor,
    origin: &[HemisphereOrigin],
    weights: &[(usize, f64)],
) -> Option<SupportState> {
    let mut sum = SupportState::ZERO;
    let mut total = 0.0;
    for (h, share) in member_shares(predictor, weights) {
        if let Some(o) = origin.get(h) {
            sum.add_scaled(&o.state, share);
            total += share;
        }
    }
    (total > 0.0).then(|| sum.scaled(1.0 / total))
}

/// Effective number of distinct flyovers behind key weights `(condition, weight)`:
/// `1 / Σ_f w_f²`, with `w_f` the weight of flyover `f` (a condition's weight shared
/// equally among its member hemispheres; `flight_of` maps the predictor's hemisphere
/// indices to flyovers), after normalising the weights to sum to 1: Kish's effective sample
/// size of unequal weights, `(Σ w)² / Σ w²` (Kish, *Survey Sampling*, Wiley, 1965). `NaN`
/// without weight.
pub fn effective_support_flyovers(
    predictor: &Predictor,
    flight_of: &[u32],
    weights: &[(usize, f64)],
) -> f64 {
    let per = flyover_weights(predictor, flight_of, weights);
    let total: f64 = per.iter().map(|p| p.1).sum();
    let sum_sq: f64 = per.iter().map(|p| (p.1 / total).powi(2)).sum();
    if total > 0.0 && sum_sq > 0.0 {
        1.0 / sum_sq
    } else {
        f64::NAN
    }
}

/// The weight of each flyover behind key weights `(condition, weight)`, `(flyover, w_f)` in
/// order of first appearance (not normalised): a condition's weight shared equally among its
/// member hemispheres, `flight_of` mapping the predictor's hemisphere indices to flyovers
/// (`u32::MAX` for an index beyond it).
pub(crate) fn flyover_weights(
    predictor: &Predictor,
    flight_of: &[u32],
    weights: &[(usize, f64)],
) -> Vec<(u32, f64)> {
    let mut per: Vec<(u32, f64)> = Vec::new();
    for (h, share) in member_shares(predictor, weights) {
        let f = flight_of.get(h).copied().unwrap_or(u32::MAX);
        match per.iter_mut().find(|(g, _)| *g == f) {
            Some(p) => p.1 += share,
            None => per.push((f, share)),
        }
    }
    per
}

/// Predicts the request's flyover at every campaign microphone with `predictor`
/// (`origin`: where each of its hemispheres came from; empty when unknown).
pub(crate) fn predict_with(
    predictor: &Predictor,
    origin: &[HemisphereOrigin],
    request: &FlyoverRequest,
) -> Result<PredictedFlyover, String> {
    let flight_of: Vec<u32> = origin.iter().map(|o| o.flight).collect();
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
        .predict_keyed_sharing(
            request.instants,
            request.flight.mass_kg,
            &request.flight.atmosphere,
            &request.flight.wind,
            &receivers,
            &options,
            request.paths,
        )
        .map_err(|e| e.to_string())?;
    Ok(PredictedFlyover {
        instants: p
            .instants
            .iter()
            .map(|k| InstantSupport {
                outside_hull: k.outside_hull,
                support_flyovers: effective_support_flyovers(predictor, &flight_of, &k.weights),
                support_state: support_state(predictor, origin, &k.weights),
                support_keys: k
                    .weights
                    .iter()
                    .filter_map(|&(c, w)| predictor.condition_key(c).map(|key| (key, w)))
                    .collect(),
            })
            .collect(),
        microphones: p
            .receivers
            .into_iter()
            .map(|r| ReceivedHistory {
                reception_s: r.reception_s,
                levels_db: r.levels_db,
                direction_outside_deg: r.direction_distance_deg,
            })
            .collect(),
    })
}
