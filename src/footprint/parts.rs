//! Leave-one-out's predictors: the emission conditions of a whole database prepared once
//! ([`PredictorParts`]), and per fold the predictor of the database without the held-out
//! flights, bit for bit the one [`Predictor::new`] would build, at the cost of its key
//! index and of the conditions the held-out flights shared with others.

use super::FootprintError;
use super::emission::{
    ConditionPooling, PreparedHemisphere, condition_index, emission_conditions, prepare_condition,
    push_prepared_levels,
};
use super::predictor::Predictor;
use crate::database::{Database, KeyMetric};
use crate::effects::EffectList;
use rayon::prelude::*;
use std::sync::Arc;

/// The emission conditions of one database prepared once, from which the predictor of
/// that database without some of its flights is built without re-triangulating the
/// directions (leave-one-out: one fold per held-out flyover).
///
/// [`PredictorParts::without_flights`] returns, bit for bit, the predictor that
/// [`Predictor::new`] builds on the database with those flights' hemispheres removed: the
/// hemispheres left are grouped afresh with the same pooling (the cells are fixed in
/// physical key units, so only a join of bit-identical keys through a removed hemisphere
/// can differ), the conditions taken in the order of their first hemisphere, a condition
/// whose members are exactly those of a whole-database condition reuses its prepared
/// directivity index, any other is rebuilt from its samples with the mean key of its
/// members, and the key index is built over the keys left (its normalisation depends on
/// them). What a fold then costs is the key index and the conditions it shared with the
/// held-out flights (none when pooling within flyovers, unless a key is bit-identical).
///
/// ```
/// # use hemiprint::footprint::{Predictor, PredictorParts};
/// # fn fold(db: hemiprint::database::Database) -> Result<(), hemiprint::footprint::FootprintError> {
/// let parts = PredictorParts::new(db);
/// let without_first = parts.without_flights(&[0])?;
/// # Ok(()) }
/// ```
#[derive(Debug)]
pub struct PredictorParts {
    database: Database,
    pooling: ConditionPooling,
    /// `Err` when the pooling is invalid (every fold then reports it).
    conditions: Result<Vec<PartCondition>, String>,
    /// The effect list given for the database (`None`: rebuilt from the built-in catalog).
    effects: Option<EffectList>,
}

/// One emission condition of the whole database.
#[derive(Debug)]
struct PartCondition {
    /// Indices into the whole database's hemispheres.
    members: Vec<usize>,
    /// `None` when preparing it failed: a fold holding it rebuilds it, so that the fold
    /// reports the error `Predictor::new` would.
    prepared: Option<Arc<PreparedHemisphere>>,
}

/// The conditions a fold keeps ([`PredictorParts::without_flights_in_each`]).
struct ConditionsLeft {
    /// Members of each condition, as whole-database hemisphere indices.
    present: Vec<Vec<usize>>,
    /// Each condition's prepared directivity (`Err`: one could not be prepared; every
    /// metric's predictor then reports it, after its key index).
    hemispheres: Result<Vec<Arc<PreparedHemisphere>>, FootprintError>,
    /// Members of each condition, as indices into the reduced database.
    members: Vec<Vec<usize>>,
}

impl PredictorParts {
    /// Prepares every emission condition of `database` (directivity indices, levels;
    /// parallel over conditions, deterministic). Never fails: a condition that cannot be
    /// prepared makes the predictors of the folds holding it fail instead.
    pub fn new(database: Database) -> PredictorParts {
        PredictorParts::with_pooling(database, ConditionPooling::default())
    }

    /// As [`PredictorParts::new`] with the emission conditions formed by `pooling`: the
    /// folds are then [`Predictor::with_pooling`] on the fold's database (an invalid
    /// pooling makes every fold fail with its error).
    pub fn with_pooling(database: Database, pooling: ConditionPooling) -> PredictorParts {
        PredictorParts::with_effects(database, pooling, None)
    }

    /// As [`PredictorParts::with_pooling`] with the effect list the database was built with
    /// given (an effect written outside the crate) instead of rebuilt from the built-in
    /// catalog: every fold's predictor is then [`Predictor::with_effects`] with it.
    pub fn with_effects(
        database: Database,
        pooling: ConditionPooling,
        effects: Option<EffectList>,
    ) -> PredictorParts {
        let conditions = pooling.check().map_err(|e| e.to_string()).map(|()| {
            emission_conditions(
                database.hemispheres.iter().map(|h| (h.keys, h.flight)),
                &pooling,
            )
            .into_par_iter()
            .map(|members| {
                let prepared =
                    prepare_condition(&database, &members, members[0], &pooling, &|_| true)
                        .ok()
                        .map(Arc::new);
                PartCondition { members, prepared }
            })
            .collect()
        });
        PredictorParts {
            database,
            pooling,
            conditions,
            effects,
        }
    }

    /// The parts of `database`, whose hemispheres are those of `self`'s database with other
    /// levels (the same hemispheres, keys, flights and sample directions in the same order:
    /// a campaign normalised by source corrections), with `effects`: what
    /// [`PredictorParts::with_effects`] prepares from `database`, bit for bit, without
    /// triangulating any direction again (the conditions, their directions and Doppler
    /// factors are `self`'s; each sample's levels are read from `database`). `None` when
    /// `database` does not have `self`'s hemispheres and samples: prepare it anew then.
    pub(crate) fn with_levels_of(
        &self,
        database: Database,
        effects: EffectList,
    ) -> Option<PredictorParts> {
        let same = database.hemispheres.len() == self.database.hemispheres.len()
            && database.bands.len() == self.database.bands.len()
            && database
                .hemispheres
                .iter()
                .zip(&self.database.hemispheres)
                .all(|(a, b)| {
                    a.flight == b.flight
                        && a.keys == b.keys
                        && a.samples.len() == b.samples.len()
                        && a.samples
                            .iter()
                            .zip(b.samples.iter())
                            .all(|(x, y)| x.direction() == y.direction())
                });
        if !same {
            return None;
        }
        let n = database.bands.len();
        let conditions = match &self.conditions {
            Err(e) => Err(e.clone()),
            Ok(conditions) => {
                let mut out = Vec::with_capacity(conditions.len());
                for c in conditions {
                    let prepared = match &c.prepared {
                        None => None,
                        Some(p) => {
                            let mut levels_db = Vec::with_capacity(p.levels_db.len());
                            for &(h, k) in &p.origin {
                                let s = database
                                    .hemispheres
                                    .get(h as usize)?
                                    .samples
                                    .get(k as usize)?;
                                if s.levels_db.len() != n {
                                    return None;
                                }
                                push_prepared_levels(&mut levels_db, &s.levels_db);
                            }
                            Some(Arc::new(PreparedHemisphere {
                                index: Arc::clone(&p.index),
                                origin: p.origin.clone(),
                                levels_db,
                                ln_doppler: p.ln_doppler.clone(),
                                points: p.points.clone(),
                                flight: p.flight,
                            }))
                        }
                    };
                    out.push(PartCondition {
                        members: c.members.clone(),
                        prepared,
                    });
                }
                Ok(out)
            }
        };
        Some(PredictorParts {
            database,
            pooling: self.pooling,
            conditions,
            effects: Some(effects),
        })
    }

    /// The pooling of the conditions.
    pub(crate) fn pooling(&self) -> ConditionPooling {
        self.pooling
    }

    /// The whole database.
    pub fn database(&self) -> &Database {
        &self.database
    }

    /// Sets the blend across conditions of the database and of every predictor built from
    /// now on (the prepared conditions do not depend on it: each is its own members' blend
    /// over directions).
    pub fn set_condition_blend(&mut self, record: crate::database::ConditionBlendRecord) {
        self.database.condition_blend = record;
    }

    /// The whole database, given back.
    pub fn into_database(self) -> Database {
        self.database
    }

    /// The predictor of the database without the hemispheres of `flights` (indices into
    /// `database().flights`), identical to [`Predictor::new`] on that database; its
    /// [`Predictor::condition_hemispheres`] index the hemispheres left, in order.
    pub fn without_flights(&self, flights: &[u32]) -> Result<Predictor, FootprintError> {
        self.without_flights_in(flights, &self.database.key_metric.metric)
    }

    /// As [`PredictorParts::without_flights`] with the key index in the space of `metric`
    /// instead of the database's (the cross-validation that chooses the metric).
    pub fn without_flights_in(
        &self,
        flights: &[u32],
        metric: &KeyMetric,
    ) -> Result<Predictor, FootprintError> {
        self.without_flights_in_each(flights, std::slice::from_ref(metric))
            .pop()
            .unwrap_or(Err(FootprintError::EmptyDatabase))
    }

    /// [`PredictorParts::without_flights_in`] for each of `metrics` (one result each, in
    /// order): the conditions left, their prepared directivities and members are found once
    /// and only the key index is built per metric.
    pub fn without_flights_in_each(
        &self,
        flights: &[u32],
        metrics: &[KeyMetric],
    ) -> Vec<Result<Predictor, FootprintError>> {
        let shared = self.conditions_without(flights);
        // The error of a failed step, found again for each metric (rare; the errors do not
        // clone).
        let again = || match self.conditions_without(flights) {
            Err(e)
            | Ok(ConditionsLeft {
                hemispheres: Err(e),
                ..
            }) => e,
            Ok(_) => FootprintError::EmptyDatabase,
        };
        let db = &self.database;
        metrics
            .iter()
            .map(|metric| {
                let left = shared.as_ref().map_err(|_| again())?;
                let (key_index, keys) = condition_index(db, &left.present, metric)?;
                let hemispheres = left.hemispheres.as_ref().map_err(|_| again())?;
                Predictor::assemble(
                    db,
                    (key_index, keys, *metric),
                    hemispheres.clone(),
                    left.members.clone(),
                    self.pooling,
                    self.effects.as_ref(),
                )
            })
            .collect()
    }

    /// The emission conditions of the database without `flights`: their members (whole
    /// database indices and reduced ones) and prepared directivities.
    fn conditions_without(&self, flights: &[u32]) -> Result<ConditionsLeft, FootprintError> {
        let db = &self.database;
        let conditions = self
            .conditions
            .as_ref()
            .map_err(|e| FootprintError::Input(e.clone()))?;
        // Index of each hemisphere left in the reduced database (None: removed).
        let mut left = 0usize;
        let reduced: Vec<Option<usize>> = db
            .hemispheres
            .iter()
            .map(|h| {
                (!flights.contains(&h.flight)).then(|| {
                    left += 1;
                    left - 1
                })
            })
            .collect();
        if left == 0 {
            return Err(FootprintError::EmptyDatabase);
        }
        // The conditions of the hemispheres left, grouped afresh (a join of bit-identical
        // keys may have gone with the held-out flights), as whole-database indices; a
        // condition whose members are all left reuses its prepared directivity.
        let whole_of: Vec<usize> = (0..db.hemispheres.len())
            .filter(|&h| reduced[h].is_some())
            .collect();
        let present: Vec<Vec<usize>> = emission_conditions(
            whole_of
                .iter()
                .map(|&h| (db.hemispheres[h].keys, db.hemispheres[h].flight)),
            &self.pooling,
        )
        .into_iter()
        .map(|m| m.into_iter().map(|i| whole_of[i]).collect())
        .collect();
        let by_first: std::collections::HashMap<usize, usize> = conditions
            .iter()
            .enumerate()
            .map(|(c, cond)| (cond.members[0], c))
            .collect();
        let hemispheres = present
            .iter()
            .map(|members| {
                let whole = by_first.get(&members[0]).map(|&c| &conditions[c]);
                match whole {
                    Some(PartCondition {
                        members: m,
                        prepared: Some(p),
                    }) if m == members => Ok(Arc::clone(p)),
                    _ => prepare_condition(
                        db,
                        members,
                        reduced[members[0]].unwrap_or(0),
                        &self.pooling,
                        &|h| reduced[h].is_some(),
                    )
                    .map(Arc::new),
                }
            })
            .collect::<Result<Vec<_>, FootprintError>>();
        let members = present
            .iter()
            .map(|m| m.iter().filter_map(|&h| reduced[h]).collect())
            .collect();
        Ok(ConditionsLeft {
            present,
            hemispheres,
            members,
        })
    }
}
