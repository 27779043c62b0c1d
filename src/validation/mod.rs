//! Validation and diagnosis (DESIGN.md "Validate", "Improve the model", "Diagnosis"):
//! leave-one-out against held-out flyovers, residual statistics at every grain,
//! where the model fails, how much of it is database support, which variable explains the
//! rest and which effects act through it, and the before/after of two effect lists.
//!
//! - `loo.rs` ([`run_loo`]): the leave-one-out runner (ingest once, assemble without each
//!   flyover, predict it at its own microphones from its measured track, compare on the
//!   measured frames);
//! - `residuals.rs` ([`ResidualTable`]): residual samples at every grain with their
//!   candidate variables, and their statistics;
//! - `diagnosis.rs` ([`diagnose_with_in_sample`]): the verdict: how much of the error is
//!   database support (against the in-sample run) and where, then the physical variables
//!   ranked jointly on what support does not explain;
//! - `between_flights.rs` ([`BetweenFlights`]): a change between flights at one class of
//!   microphones (the flyover × ground-type interaction), which no variable carries;
//! - `attribution.rs` ([`attribute`]): the one-variable view, each variable's cross-flyover
//!   explained variance alone;
//! - `summary.rs` ([`summarise`]): the `summary.json` document (schema in
//!   `docs/validation.md`);
//! - `key_metric.rs` ([`choose_key_metric`]): the key index's metric chosen by
//!   leave-one-flyover-out at the emission;
//! - `support_map.rs` ([`support_map`]): where a database is thin in key space and in
//!   direction, and the flights that would fill it (`inspect --support`);
//! - `compare.rs` ([`compare()`]): `--effects A --versus B`;
//! - `injection.rs` ([`inject`]): a known level change added to a campaign's measurements,
//!   to measure what the diagnosis finds on that campaign (`hemiprint inject`);
//! - `core.rs` ([`FootprintCore`], [`PooledCore`]): the footprint predictor as the runner's
//!   prediction core;
//! - the `validate` job (read, validate, write `summary.json` and `report.html`) is `app::validate`.
//!
//! Figures and the HTML report are drawn by `report::validation` and
//! `report::html`; this module only returns numbers.
//!
//! References: the seed tool's validation figures (DLR EC135 paper, Figs. 14-17);
//! Hastie, Tibshirani and Friedman, *The Elements of Statistical Learning*, 2nd ed.,
//! Sect. 7.10 (cross-validation; grouped folds keep a fit from being scored on its own
//! flyover).

pub(crate) mod attribution;
mod between_flights;
pub(crate) mod compare;
pub(crate) mod core;
pub(crate) mod diagnosis;
mod doc32;
pub mod fit;
mod frames;
pub mod injection;
mod key_metric;
pub(crate) mod loo;
pub(crate) mod residuals;
pub(crate) mod summary;
mod support;
mod support_map;

pub use self::core::{FootprintCore, PooledCore};
pub use attribution::{
    Attribution, AttributionOptions, CurvePoint, MATERIALITY_FLOOR_DB, NO_EFFECT_NOTE,
    PairAttribution, VariableAttribution, attribute, explained_rms_db,
};
pub use between_flights::BetweenFlights;
pub use compare::{BeforeAfter, Comparison, VariableBeforeAfter, compare};
pub use diagnosis::{
    Diagnosis, DiagnosisOptions, GrainShare, InSampleSupport, MIN_SUPPORT_SCALE_DB, RankedUnit,
    Role, RotorStateSlope, SupportRegion, SupportVerdict, TermImportance, diagnose,
    diagnose_with_in_sample, role_of, slope_varies_with_rotor_state,
};
pub use doc32::Doc32Core;
pub use injection::{Injection, InjectionError, InjectionReport, inject};
pub use key_metric::{
    InterpolationChoice, choose_condition_blend, choose_interpolation, choose_key_metric,
    key_metric_score,
};
pub use loo::{
    FlyoverPredictor, FlyoverRequest, FoldPredictor, Folds, InstantSupport, LooOptions, LooResult,
    PredictedFlyover, ReceivedHistory, SkippedFlyover, SupportState, run_loo,
    run_loo_and_in_sample_on_parts, run_loo_on_parts,
};
pub use residuals::{
    ErrorStatistics, FlyoverInfo, Grain, MAX_TABLE_INDEX, MicrophoneInfo, NO_BAND, ResidualSample,
    ResidualTable, SharedValues, VariableColumn, VariableKind, error_statistics, flight_type_of,
    share_values, standard_columns,
};
pub use summary::{
    AttributionEntry, Cell, CellMap, GrainAttribution, GrainStatistics, GroupStatistics, InSample,
    InSampleRow, SCHEMA, Summary, WhereItFails, summarise,
};
pub use support_map::{
    DirectionSupport, FlightSupport, MAX_SUGGESTIONS, MIN_COVERING_FLYOVERS, SuggestedFlight,
    SupportMap, THIN_FLOOR_DB, THIN_RATIO, support_map,
};

/// Why validation fails.
#[derive(Debug, thiserror::Error)]
pub enum ValidationError {
    /// Ingest of the campaign failed (the campaign or an option is unusable).
    #[error("ingest: {0}")]
    Ingest(#[from] crate::database::ingest::IngestError),
    /// The effect list cannot be parsed or prepared.
    #[error(transparent)]
    Effect(#[from] crate::effects::EffectError),
    /// `--flights` names a flyover that is not in the campaign.
    #[error("--flights {0}: no such flyover in the campaign")]
    UnknownFlight(String),
    /// An option is out of range.
    #[error("validation option: {0}")]
    Option(String),
    /// Attribution needs residuals from at least two flyovers (cross-validation).
    #[error("attribution of the {grain} grain needs residuals from >= 2 flyovers, got {flyovers}")]
    TooFewFlyovers {
        /// Grain.
        grain: String,
        /// Flyovers with residuals.
        flyovers: usize,
    },
    /// The campaign has more flyovers, microphones or bands than a residual table indexes
    /// ([`MAX_TABLE_INDEX`]; bands: the 34 nominal one-third-octave bands).
    #[error("validation indexes at most {max} {what}; the campaign has {count}")]
    TooLarge {
        /// What is counted (flyovers, microphones, bands).
        what: &'static str,
        /// How many the campaign has.
        count: usize,
        /// The most a residual table indexes.
        max: usize,
    },
    /// No flyover could be compared (every one was skipped; the reasons are listed).
    #[error("no flyover could be validated: {0}")]
    Nothing(String),
    /// The prediction core failed on a flyover.
    #[error("flight {flight}: prediction: {message}")]
    Prediction {
        /// Flyover id.
        flight: String,
        /// What the predictor said.
        message: String,
    },
    /// Writing an output failed.
    #[error("{}: {message}", path.display())]
    Write {
        /// File.
        path: std::path::PathBuf,
        /// Why.
        message: String,
    },
}
