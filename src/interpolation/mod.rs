//! Interpolation of the emission database: which hemispheres and which of their samples a
//! prediction draws on, with what weights, and how band levels are blended.
//!
//! The seed tool's double interpolation (DLR paper, section on noise emission spheres): the
//! emission key `(α_TPP, C_T, μ)` is located in a 3-D Delaunay tetrahedralization of the
//! database's normalised keys ([`KeyIndex`], built on [`Tetrahedralization`]), giving up to
//! four hemispheres and their barycentric weights; for each of them, the emission direction
//! is located in a 2-D Delaunay triangulation of its measured directions in the directivity
//! plane ([`DirectivityIndex`]), giving up to three samples; band levels are then
//! interpolated linearly in dB with the missing-data rule of [`interpolate_levels_db`].
//! Outside either hull the query is projected onto the hull and flagged with its distance.
//!
//! ```
//! use hemiprint::interpolation::{DirectivityIndex, interpolate_levels_db};
//! let dirs = DirectivityIndex::build(&[[0.0, 0.0], [40.0, 0.0], [0.0, 40.0]]).unwrap();
//! let spectra = [[70.0, 60.0], [74.0, f64::NAN], [66.0, 62.0]];
//! let w = dirs.locate([10.0, 10.0]);
//! let terms: Vec<(f64, &[f64])> = w.weights.iter().map(|&(i, wi)| (wi, &spectra[i][..])).collect();
//! let levels = interpolate_levels_db(&terms, 2).unwrap();
//! assert!((levels[0] - 70.0).abs() < 1e-12);
//! ```
//!
//! The ECAC Doc 32 / NORAH2 method interpolates otherwise: hemispheres on a regular grid of
//! azimuth and polar angle ([`HemisphereGrid`]: nearest-bin gap fill, bilinear in energy),
//! one per flight condition `(V, γ)`, blended in energy with inverse-distance weights in the
//! enveloping Delaunay triangle of the normalised conditions ([`FlightConditionIndex`]).
//!
//! Files: `delaunay3.rs` (Bowyer-Watson on exact predicates), `key_index.rs`,
//! `directivity_index.rs`, `flight_conditions.rs`, `hemisphere_grid.rs`, `blend.rs`, `projection.rs` (nearest points on edges and facets);
//! `planar.rs` and `line.rs` hold the 2-D and 1-D rules shared by both indices. The theory is in
//! THEORY.md, "Interpolation".

pub(crate) mod blend;
mod delaunay3;
pub(crate) mod directivity_index;
mod flight_conditions;
mod hemisphere_grid;
pub(crate) mod key_index;
mod line;
mod planar;
mod projection;

pub use blend::{
    BlendDomain, BlendDomainParseError, BlendError, interpolate_levels_db,
    interpolate_levels_db_into,
};
pub use delaunay3::{Delaunay3Error, MAX_COORDINATE, PointLocation, Tetrahedralization};
pub use directivity_index::{DirectionWeights, DirectivityIndex, DirectivityIndexError};
pub use flight_conditions::{
    ConditionWeights, DEFAULT_SCALING_FACTOR, FlightConditionError, FlightConditionIndex,
};
pub use hemisphere_grid::{
    HemisphereGrid, HemisphereGridError, hemisphere_angles, hemisphere_direction,
};
pub use key_index::{
    KeyIndex, KeyIndexError, KeyNormalisation, KeyWeights, LOCAL_NEIGHBOURS, LOCAL_REACH_RATIO,
    ON_HULL_TOLERANCE,
};
pub use projection::nearest_point_on_triangle;
