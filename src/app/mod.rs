//! The application layer: the jobs behind the commands (`fly`, `footprint`, `import`,
//! `export`, `inject`, `inspect`, `optimise`, `propagate`, `validate`). Each job reads its inputs, calls the physics modules (which
//! return numbers), and is the only caller of [`crate::report`] and of the output writers.

mod doc32;
mod fly;
mod footprint;
mod inject;
mod inspect;
mod optimise;
mod propagate;
mod validate;

pub use doc32::{
    Doc32JobError, ExportOptions, ImportOptions, export_doc32, flown_conditions, import_doc32,
};
pub use fly::{EmissionRow, FlightHistory, FlyError, FlyOptions, FlyOutcome, fly};
pub use footprint::{
    CoverageSummary, DEFAULT_DATABASE, FlyabilityNote, FootprintJobError, FootprintOptions,
    FootprintOutcome, FootprintSummary, default_database, footprint_memory_bytes, run_footprint,
};
pub use inject::{InjectJobError, run_inject};
pub use inspect::{InspectPlotError, write_plots, write_support_plot};
pub use optimise::{
    AreaAbove, EndStates, FreeSummary, ObjectiveSummary, OptimiseJobError, OptimiseOptions,
    OptimiseOutcome, OptimiseSummary, run_optimise,
};
pub use propagate::{
    BandRow, MAX_SOURCE_MACH, MIN_DISTANCE_M, PropagateError, PropagationInput, PropagationReport,
    calculate,
};
pub use validate::{ValidateOptions, ValidateOutcome, ValidationMethod, validate};
