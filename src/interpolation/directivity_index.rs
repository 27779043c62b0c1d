//! Directivity index: where a direction falls among one hemisphere's measured directions.
//!
//! A hemisphere is known only in the directions of the microphones that measured it. The
//! index is a 2-D Delaunay triangulation (spade) of those directions in the directivity plane
//! `(θ3 cos φ3, θ3 sin φ3)` in degrees (FORMAT.md; [`Directivity::plane_point`]; azimuth does
//! not wrap there, unlike in `(θ3, φ3)`). A direction inside the coverage gets the barycentric
//! weights of its enclosing triangle (seed tool, DLR paper §"interpolation": "the triangle
//! including the current θ3 cos φ3, θ3 sin φ3 is found and its barycentric coordinates used as
//! weighting"); outside the coverage it is projected onto the nearest hull edge (two weights)
//! and the distance in the plane, in degrees, is returned with `outside = true`.
//!
//! Degenerate coverage: one sample (or several at one direction) gives weight 1 on it; samples
//! on one line give linear interpolation along the line, clamped at its ends, with the
//! distance to the segment. Duplicate directions (two microphones seeing the hemisphere in the
//! same direction) share their position's weight equally, so the interpolated level there is
//! the mean in dB of the duplicates; every weight refers to a real sample index.
//!
//! ```
//! use hemiprint::interpolation::DirectivityIndex;
//! let idx = DirectivityIndex::build(&[[0.0, 0.0], [60.0, 0.0], [0.0, 60.0]]).unwrap();
//! let w = idx.locate([15.0, 15.0]);
//! assert!(!w.outside);
//! let level: f64 = w.weights.iter().map(|&(i, wi)| wi * [80.0, 86.0, 74.0][i]).sum();
//! assert!((level - 80.0).abs() < 1e-12); // linear field 80 + 0.1 u - 0.1 v
//! ```
//!
//! References: DLR seed paper (see `/work/shared/seeds/README.md`), section on noise emission
//! spheres; spade 2 documentation (`DelaunayTriangulation`, `FloatTriangulation`).

use thiserror::Error;

use super::planar::{MAX_PLANAR_COORDINATE, PlanarIndex};
use crate::geometry::frames::Directivity;

/// Errors building a [`DirectivityIndex`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum DirectivityIndexError {
    /// The hemisphere has no sample. A hemisphere needs at least one measured direction.
    #[error("no directions to index")]
    Empty,
    /// A directivity-plane coordinate is NaN, infinite or larger than 1e30 degrees (plane
    /// coordinates are within ±180°: the input is corrupt).
    #[error("direction {index} has an invalid plane coordinate {value}")]
    InvalidCoordinate {
        /// Index of the offending sample.
        index: usize,
        /// The offending value, degrees.
        value: f64,
    },
}

/// Weights of a queried direction on a hemisphere's samples.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct DirectionWeights {
    /// `(sample index, weight)`: non-negative, summing to 1; at most three distinct
    /// directions, each duplicated direction's weight split equally among its samples.
    /// Empty only for a non-finite query.
    pub weights: Vec<(usize, f64)>,
    /// The direction lies outside the hull of the measured directions (the weights are those
    /// of its projection onto the hull boundary).
    pub outside: bool,
    /// Distance in the directivity plane from the query to the coverage, degrees (0 inside;
    /// +∞ for a non-finite query).
    pub distance_deg: f64,
}

/// 2-D interpolation index over one hemisphere's directions (see the module documentation).
/// Immutable, `Send + Sync`, deterministic; rebuild it from the samples (tens of µs for 40,
/// benches/README.md).
#[derive(Debug, Clone)]
pub struct DirectivityIndex {
    planar: PlanarIndex,
    count: usize,
}

impl DirectivityIndex {
    /// Builds the index over directivity-plane points `(θ3 cos φ3, θ3 sin φ3)`, degrees, one
    /// per sample (see [`Directivity::plane_point`]).
    pub fn build(points: &[[f64; 2]]) -> Result<DirectivityIndex, DirectivityIndexError> {
        if points.is_empty() {
            return Err(DirectivityIndexError::Empty);
        }
        for (index, p) in points.iter().enumerate() {
            for &value in p {
                if !value.is_finite() || value.abs() > MAX_PLANAR_COORDINATE {
                    return Err(DirectivityIndexError::InvalidCoordinate { index, value });
                }
            }
        }
        Ok(DirectivityIndex {
            planar: PlanarIndex::new(points),
            count: points.len(),
        })
    }

    /// Builds the index from directivity angles (each mapped by [`Directivity::plane_point`]).
    pub fn from_directions(
        directions: &[Directivity],
    ) -> Result<DirectivityIndex, DirectivityIndexError> {
        let points: Vec<[f64; 2]> = directions.iter().map(Directivity::plane_point).collect();
        DirectivityIndex::build(&points)
    }

    /// Number of samples indexed.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Always false: an index has at least one sample.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Dimension of the coverage: 2 (triangulated), 1 (co-linear samples), 0 (one direction).
    pub fn dimension(&self) -> usize {
        self.planar.dimension()
    }

    /// Weights of the direction with plane point `p` (degrees) on the samples.
    pub fn locate(&self, p: [f64; 2]) -> DirectionWeights {
        let mut out = DirectionWeights::default();
        self.locate_into(p, &mut out);
        out
    }

    /// Weights of direction `d` (mapped by [`Directivity::plane_point`]).
    pub fn locate_direction(&self, d: &Directivity) -> DirectionWeights {
        self.locate(d.plane_point())
    }

    /// As [`DirectivityIndex::locate`], reusing `out`'s allocation (for hot loops).
    pub fn locate_into(&self, p: [f64; 2], out: &mut DirectionWeights) {
        out.weights.clear();
        if p.iter()
            .any(|x| !x.is_finite() || x.abs() > MAX_PLANAR_COORDINATE)
        {
            out.outside = true;
            out.distance_deg = f64::INFINITY;
            return;
        }
        let hit = self.planar.locate(p, &mut out.weights);
        out.outside = !hit.inside;
        out.distance_deg = hit.distance;
    }
}
