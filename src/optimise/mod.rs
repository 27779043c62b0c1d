//! Low-noise procedure design: the control points of a procedure moved within bounds, under
//! flyability, comfort and the procedure's own constraints, towards a noise objective
//! (docs/optimise.md; the job is `app::optimise`).
//!
//! - `spec`: the procedure file's `[optimise]` table ([`OptimiseSpec`]).
//! - `raster`: population rasters (ESRI ASCII grids of persons).
//! - `problem`: one candidate: its procedure, constraints and objectives ([`Problem`]).
//! - `procedure_text`: the optimum written back as a procedure file.
//! - `search`: CMA-ES in the unit cube of the bounds ([`minimise`]).
//! - `run`: the whole search, the final re-evaluation and the front ([`optimise`]).
//! - `pareto`: two objectives, by scalarisation, and the non-dominated candidates.
//!
//! The seed tool was built for this ("our final goal is to optimize trajectories to minimize
//! their noise", seed 001, introduction): its procedures are a few control points so that an
//! optimiser can move them.

mod pareto;
mod problem;
mod procedure_text;
mod raster;
mod run;
mod search;
mod spec;

pub use pareto::{ParetoPoint, chebyshev_weights, non_dominated, scalarised};
pub use problem::{
    ConstraintMargins, Evaluation, Problem, Resolution, THRESHOLD_SMOOTHING_DB, final_glide_deg,
};
pub use procedure_text::optimised_procedure_text;
pub use raster::{PopulatedCell, PopulationRaster};
pub use run::{
    ConvergencePoint, INFEASIBLE_FITNESS, MAX_FRONT_POINTS, OptimiseError, OptimiseRun,
    PARETO_RUNS, Progress, optimise,
};
pub use search::{
    BOUND_PENALTY, Generation, INITIAL_STEP, MIN_POPULATION, SearchOutcome, default_population,
    minimise, project_to_cube,
};
pub use spec::{
    Combine, Constraints, Coordinate, DEFAULT_BUDGET, DEFAULT_MAX_EXTRAPOLATION_SHARE,
    DEFAULT_SEARCH_POINTS, FreeCoordinate, GlideWindow, HeightFloor, Metric, NamedPoint, Objective,
    OptimiseSpec, SpecError,
};
