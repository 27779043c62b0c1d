//! The carpet of a procedure: its trajectory keyed with the database's own effect list (over
//! the whole history, so that key-derivation effects such as `transient-wake` see it) at the
//! procedure's refined emission instants, then [`predict_carpet`] at the receivers. The
//! `footprint` job and the procedure optimiser both predict through it, with a predictor
//! built once.

use super::FootprintError;
use super::carpet::{CarpetOptions, CarpetPrediction, predict_carpet};
use super::predictor::{Predictor, Receiver};
use crate::effects::KeyedInstant;
use crate::flight::procedure::Procedure;
use crate::flight::trajectory::{EmissionRefinement, Trajectory};

/// A procedure's carpet with the keyed emission instants it came from.
#[derive(Debug, Clone)]
pub struct ProcedureCarpet {
    /// The emission instants with their keys, in time order.
    pub keyed: Vec<KeyedInstant>,
    /// The carpet at the receivers.
    pub carpet: CarpetPrediction,
}

/// Predicts `procedure` (flown along `trajectory`, its own) at `receivers`; `progress` is
/// called with the number of receivers finished.
pub fn predict_procedure(
    predictor: &Predictor,
    procedure: &Procedure,
    trajectory: &Trajectory,
    receivers: &[Receiver],
    options: &CarpetOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<ProcedureCarpet, FootprintError> {
    let context = predictor.key_context(procedure.mass_kg, &procedure.atmosphere, &procedure.wind);
    let keyed = predictor.effects().derive_keys(
        &context,
        trajectory,
        &trajectory.emission_times_refined(procedure.emission_step_s, &EmissionRefinement::DEFAULT),
    );
    let carpet = predict_carpet(
        predictor,
        &keyed,
        procedure.mass_kg,
        &procedure.atmosphere,
        &procedure.wind,
        receivers,
        options,
        progress,
    )?;
    Ok(ProcedureCarpet { keyed, carpet })
}
