//! Footprints of new procedures: the prediction core, the noise metrics, the outputs and
//! the `footprint` job (DESIGN.md "The pipeline").
//!
//! - `predictor`: [`Predictor`] interpolates the database's emission at every
//!   emission instant of a procedure (key in the 3-D Delaunay index, direction in each
//!   hemisphere's 2-D index, dB blending with missing data) and propagates it forward to
//!   every receiver with the database's own effect list. Reused by validation.
//! - `procedure`: [`predict_procedure`], a procedure's keys and carpet with a predictor built
//!   once (the `footprint` job and the optimiser).
//! - `doc32`: [`doc32_hemispheres`], the database's emission at steady flight conditions as
//!   ECAC Doc 32 hemispheres (60 m, 10° grid of azimuth and polar angle).
//! - `metrics`: LA(t) → LAmax, SEL, SEL 10 dB-down, OASPL max, and coverage flags.
//! - [`epnl`]: effective perceived noise level, ICAO Annex 16 Vol. I Appendix 2.
//! - `outputs`: CSV, ESRI ASCII grid, GeoJSON iso-contours, JSON summary.
//! - the job, `hemiprint footprint PROCEDURE --out DIR [--db FILE.hemi]`, is `app::footprint`.
//!
//! ```no_run
//! use hemiprint::database::read_database;
//! use hemiprint::footprint::{Predictor, PredictOptions, Receiver};
//! use hemiprint::flight::Procedure;
//! let db = read_database(std::path::Path::new("database/default.hemi")).unwrap();
//! let predictor = Predictor::new(&db).unwrap();
//! let procedure = Procedure::from_file(std::path::Path::new("examples/level_flyover.toml")).unwrap();
//! let trajectory = procedure.trajectory().unwrap();
//! let states: Vec<_> = trajectory.emission_times(0.5).iter().map(|&t| trajectory.state_at(t)).collect();
//! let receivers: Vec<Receiver> = procedure.carpet.receivers().iter().map(Receiver::from_microphone).collect();
//! let p = predictor.predict(&states, procedure.mass_kg, &procedure.atmosphere, &procedure.wind,
//!                           &receivers, &PredictOptions::default()).unwrap();
//! println!("{} receivers", p.receivers.len());
//! ```
//!
//! References: DLR seed paper (noise emission spheres, interpolation and propagation); ICAO
//! Annex 16 Vol. I (2017), Appendix 2; THEORY.md section 8.

// `epnl` (ICAO Annex 16 Appendix 2) is a namespace of its own, like a standard in
// `acoustics`; users take the rest from the re-exports below.
pub(crate) mod carpet;
mod doc32;
mod emission;
pub mod epnl;
#[cfg(test)]
mod fill_tests;
mod kernel;
pub(crate) mod metrics;
pub(crate) mod outputs;
mod parts;
pub(crate) mod predictor;
mod procedure;
pub(crate) mod tabulated;

pub use carpet::{
    CarpetOptions, CarpetPoint, CarpetPrediction, DEFAULT_GRID_STEP_DEG, Kernel, predict_carpet,
};
pub use doc32::{EXPORT_HEIGHT_M, ExportedHemisphere, doc32_hemispheres};
pub use kernel::PathMemo;
pub use metrics::{ReceiverMetrics, receiver_metrics, sel_weights_s};
pub use outputs::{GridGeometry, esri_ascii_grid, geojson_contours};
pub use predictor::{
    ConditionPooling, InstantKey, PredictOptions, Prediction, Predictor, PredictorParts, Receiver,
    ReceiverPrediction,
};
pub use procedure::{ProcedureCarpet, predict_procedure};
pub use tabulated::{FastPath, FastTerms, GroundTable};

use crate::effects::EffectError;
use crate::interpolation::directivity_index::DirectivityIndexError;
use crate::interpolation::key_index::KeyIndexError;

/// Why a footprint prediction cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum FootprintError {
    /// The database has no hemisphere.
    #[error("the database holds no hemisphere")]
    EmptyDatabase,
    /// The database's keys cannot be indexed (corrupt or degenerate database).
    #[error("database key index: {0}")]
    KeyIndex(#[from] KeyIndexError),
    /// A hemisphere's directions cannot be indexed.
    #[error("hemisphere {hemisphere}: directivity index: {source}")]
    DirectivityIndex {
        /// Hemisphere index.
        hemisphere: usize,
        /// Why.
        source: DirectivityIndexError,
    },
    /// The database's effect list cannot be rebuilt or prepared.
    #[error("database effect list: {0}")]
    Effect(#[from] EffectError),
    /// An input of the prediction is out of range (mass, receiver, state).
    #[error("prediction input: {0}")]
    Input(String),
}
