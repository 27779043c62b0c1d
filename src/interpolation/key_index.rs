//! Key index: where an emission key falls among the database's hemispheres.
//!
//! Every hemisphere is keyed by its main-rotor noise-emission parameters
//! `(α_TPP, C_T, μ)`. The seed tool (DLR paper, section on the selection of noise emission
//! spheres) "adimensionalizes" the parameters to [-1, 1], tetrahedralizes them (Delaunay), and
//! weights the four hemispheres of the enclosing tetrahedron by the query's barycentric
//! coordinates; a key outside the database is projected onto the hull and three hemispheres
//! are used. [`KeyIndex`] does exactly that:
//!
//! 1. [`KeyNormalisation`] maps each coordinate linearly onto [-1, 1] over the data's range,
//!    `x' = 2 (x - min) / (max - min) - 1`, so that α_TPP in degrees and C_T near 0.005 weigh
//!    alike. A coordinate with zero range maps the data to 0, and a query to `x - min` in the
//!    coordinate's own unit, so a query off the data's plane is still seen as outside.
//! 2. The normalised keys are tetrahedralized ([`super::delaunay3`]). Exact duplicates
//!    (flight tests repeat conditions) are one vertex; its weight is split equally among the
//!    duplicated hemispheres, so the level there is their mean in dB.
//! 3. [`KeyIndex::locate`] returns the barycentric weights of the enclosing tetrahedron;
//!    outside the hull, the weights of the nearest point of the hull surface (the nearest
//!    hull facet, found with an R*-tree of the facets, the projection clamped into the facet's
//!    triangle), with `outside_hull = true` and `projection_distance`, the Euclidean distance
//!    from the normalised query to that point.
//!
//! Lower-dimensional databases (all keys co-planar, e.g. one C_T only; co-linear; or a single
//! key) have no tetrahedron. The index then interpolates in the keys' affine hull: a 2-D
//! Delaunay triangulation (spade) in the plane, with projection onto its hull edges, or
//! piecewise-linear interpolation along the line, or weight 1 on the single key. A query off
//! that plane or line is outside the hull; its distance includes the off-plane component
//! ([`KeyIndex::dimension`] tells which rule applies).
//!
//! The index is `Send + Sync` and deterministic. It is not serialised: it is rebuilt from the
//! keys (the [`KeyNormalisation`] is what the database stores; it is serde-serialisable),
//! which takes a few tens of milliseconds for 3000 keys (benches/README.md).
//!
//! ```
//! use hemiprint::interpolation::KeyIndex;
//! // Eight hemispheres at the corners of a box in (alpha_TPP deg, C_T, mu).
//! let keys: Vec<[f64; 3]> = (0..8)
//!     .map(|i| [-4.0 + 8.0 * (i & 1) as f64, 0.004 + 0.002 * ((i >> 1) & 1) as f64,
//!               0.1 + 0.1 * ((i >> 2) & 1) as f64])
//!     .collect();
//! let index = KeyIndex::build(&keys).unwrap();
//! let w = index.locate([0.0, 0.005, 0.15]); // the centre
//! assert!(!w.outside_hull);
//! assert!((w.weights.iter().map(|p| p.1).sum::<f64>() - 1.0).abs() < 1e-12);
//! let out = index.locate([12.0, 0.005, 0.15]); // alpha beyond the range: 2 normalised units out
//! assert!(out.outside_hull && (out.projection_distance - 2.0).abs() < 1e-12);
//! ```
//!
//! References: DLR seed paper (see `/work/shared/seeds/README.md`); the algorithms of
//! [`super::delaunay3`] and [`super::directivity_index`].

use rstar::{AABB, PointDistance, RTree, RTreeObject};
use serde::{Deserialize, Serialize};
use thiserror::Error;

use super::delaunay3::{
    Delaunay3Error, MAX_COORDINATE, PointLocation, Tetrahedralization, affine_hull, collinear,
};
use super::line::{Groups, LineIndex};
use super::planar::PlanarIndex;
use super::projection::{distance, nearest_point_on_triangle};

/// Errors building a [`KeyIndex`] or a [`KeyNormalisation`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum KeyIndexError {
    /// No keys were given: a database needs at least one hemisphere.
    #[error("no keys to index")]
    Empty,
    /// A key coordinate is NaN or infinite (a failed trim upstream); fix or drop that
    /// hemisphere.
    #[error("key {index} has a non-finite coordinate {value}")]
    InvalidKey {
        /// Index of the offending key.
        index: usize,
        /// The offending value.
        value: f64,
    },
    /// A coordinate scale of [`KeyIndex::build_scaled`] is not a finite positive number.
    #[error("key scale {value} is not a finite positive number")]
    InvalidScale {
        /// The offending factor.
        value: f64,
    },
    /// The tetrahedralization failed (never expected; see [`Delaunay3Error::Internal`]).
    #[error("triangulating the keys: {0}")]
    Triangulation(#[from] Delaunay3Error),
}

/// The affine map of each key coordinate onto [-1, 1] over the data's range (stored in the
/// database so that prediction normalises queries exactly as the build did).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct KeyNormalisation {
    /// Smallest value of each coordinate over the keys.
    pub min: [f64; 3],
    /// Largest value of each coordinate over the keys.
    pub max: [f64; 3],
}

impl KeyNormalisation {
    /// The range of `keys` (non-empty, finite).
    pub fn from_keys(keys: &[[f64; 3]]) -> Result<KeyNormalisation, KeyIndexError> {
        if keys.is_empty() {
            return Err(KeyIndexError::Empty);
        }
        let mut min = [f64::INFINITY; 3];
        let mut max = [f64::NEG_INFINITY; 3];
        for (index, key) in keys.iter().enumerate() {
            for k in 0..3 {
                let value = key[k];
                if !value.is_finite() {
                    return Err(KeyIndexError::InvalidKey { index, value });
                }
                min[k] = min[k].min(value);
                max[k] = max[k].max(value);
            }
        }
        Ok(KeyNormalisation { min, max })
    }

    /// Normalised key `x'_k = 2 (x_k - min_k) / (max_k - min_k) - 1` (dimensionless, the data
    /// in [-1, 1]; seed tool: "all noise emission parameters are adimensionalized so that their
    /// values vary between -1 and +1"). For a coordinate with zero range,
    /// `x'_k = x_k - min_k` (the data at 0; a query keeps its offset in the raw unit).
    pub fn normalised_key(&self, key: [f64; 3]) -> [f64; 3] {
        let mut out = [0.0; 3];
        for k in 0..3 {
            let range = self.max[k] - self.min[k];
            out[k] = if range > 0.0 {
                2.0 * (key[k] - self.min[k]) / range - 1.0
            } else {
                key[k] - self.min[k]
            };
        }
        out
    }

    /// Inverse of [`KeyNormalisation::normalised_key`]: the raw key of a normalised one.
    pub fn raw_key(&self, normalised: [f64; 3]) -> [f64; 3] {
        let mut out = [0.0; 3];
        for k in 0..3 {
            let range = self.max[k] - self.min[k];
            out[k] = if range > 0.0 {
                self.min[k] + 0.5 * (normalised[k] + 1.0) * range
            } else {
                self.min[k] + normalised[k]
            };
        }
        out
    }
}

/// Weights of a queried key on the database's hemispheres.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct KeyWeights {
    /// `(hemisphere index, weight)` with indices into the key list given to
    /// [`KeyIndex::build`]: non-negative, summing to 1; at most four distinct keys (three
    /// outside the hull), a duplicated key's weight split equally among its hemispheres. Empty
    /// only for a non-finite query.
    pub weights: Vec<(usize, f64)>,
    /// The key lies outside the hull of the database's keys; the weights are those of its
    /// projection onto the hull surface.
    pub outside_hull: bool,
    /// Distance from the query to the hull in the index's space (normalised units times
    /// the scale, [`KeyIndex::index_point`]; 0 inside; +∞ for a non-finite or absurdly
    /// large query).
    pub projection_distance: f64,
}

/// A hull facet in the R*-tree used for the nearest-facet search.
#[derive(Debug, Clone)]
struct HullFacet {
    vertices: [usize; 3],
    corners: [[f64; 3]; 3],
    /// Cached: rstar asks for leaf envelopes during every search.
    envelope: AABB<[f64; 3]>,
}

impl RTreeObject for HullFacet {
    type Envelope = AABB<[f64; 3]>;
    fn envelope(&self) -> Self::Envelope {
        self.envelope
    }
}

impl PointDistance for HullFacet {
    fn distance_2(&self, point: &[f64; 3]) -> f64 {
        let (q, _) = nearest_point_on_triangle(*point, self.corners);
        let d = distance(*point, q);
        d * d
    }
}

#[derive(Debug, Clone)]
enum PlaneCoordinates {
    /// The plane is `x_k = value`: coordinates `(x_i, x_j)` directly (exact).
    Axes {
        i: usize,
        j: usize,
        k: usize,
        value: f64,
    },
    /// General plane: orthonormal frame `(e1, e2)` and unit normal at `origin`.
    Frame {
        origin: [f64; 3],
        e1: [f64; 3],
        e2: [f64; 3],
        normal: [f64; 3],
    },
}

#[derive(Debug, Clone)]
enum Support {
    Volume {
        tri: Box<Tetrahedralization>,
        groups: Groups,
        facets: RTree<HullFacet>,
    },
    Plane {
        coordinates: PlaneCoordinates,
        spanning: [[f64; 3]; 3],
        planar: PlanarIndex,
    },
    Line {
        origin: [f64; 3],
        far: [f64; 3],
        direction: [f64; 3],
        line: LineIndex,
    },
    Point {
        position: [f64; 3],
        count: usize,
    },
}

/// Interpolation index over the database's emission keys (see the module documentation).
#[derive(Debug, Clone)]
pub struct KeyIndex {
    normalisation: KeyNormalisation,
    /// Factor on each normalised coordinate ([`KeyIndex::build_scaled`]).
    scale: [f64; 3],
    support: Support,
    count: usize,
}

fn scaled(a: [f64; 3], scale: [f64; 3]) -> [f64; 3] {
    [a[0] * scale[0], a[1] * scale[1], a[2] * scale[2]]
}

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

fn cross(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [
        a[1] * b[2] - a[2] * b[1],
        a[2] * b[0] - a[0] * b[2],
        a[0] * b[1] - a[1] * b[0],
    ]
}

fn unit(a: [f64; 3]) -> [f64; 3] {
    let n = dot(a, a).sqrt();
    [a[0] / n, a[1] / n, a[2] / n]
}

impl KeyIndex {
    /// Builds the index over raw keys `(α_TPP, C_T, μ)` (any consistent units), one per
    /// hemisphere.
    pub fn build(keys: &[[f64; 3]]) -> Result<KeyIndex, KeyIndexError> {
        KeyIndex::build_scaled(keys, [1.0; 3])
    }

    /// As [`KeyIndex::build`] with each normalised coordinate multiplied by `scale_k`
    /// before the triangulation: the index works in the coordinates
    /// `s_k (2 (x_k − min_k)/(max_k − min_k) − 1)`, so that the Delaunay tetrahedra, the
    /// projection onto the hull and its distance follow the metric `Σ (s_k Δx'_k)²`
    /// (`scale = [1, 1, 1]`: the seed's [-1, 1] normalisation). A non-finite or
    /// non-positive factor is refused as [`KeyIndexError::InvalidScale`].
    pub fn build_scaled(keys: &[[f64; 3]], scale: [f64; 3]) -> Result<KeyIndex, KeyIndexError> {
        if let Some(&value) = scale.iter().find(|s| !(s.is_finite() && **s > 0.0)) {
            return Err(KeyIndexError::InvalidScale { value });
        }
        let normalisation = KeyNormalisation::from_keys(keys)?;
        let points: Vec<[f64; 3]> = keys
            .iter()
            .map(|&k| scaled(normalisation.normalised_key(k), scale))
            .collect();
        let support = match Tetrahedralization::new(&points) {
            Ok(tri) => {
                let groups = Groups::from_assignment(tri.input_to_vertex(), tri.vertices().len());
                let v = tri.vertices();
                let facets = tri
                    .hull_facets()
                    .into_iter()
                    .map(|f| {
                        let corners = f.map(|i| v[i]);
                        HullFacet {
                            vertices: f,
                            corners,
                            envelope: AABB::from_points(corners.iter()),
                        }
                    })
                    .collect();
                Support::Volume {
                    tri: Box::new(tri),
                    groups,
                    facets: RTree::bulk_load(facets),
                }
            }
            Err(Delaunay3Error::Degenerate { .. }) => Self::lower_dimensional(&points),
            Err(e) => return Err(e.into()),
        };
        Ok(KeyIndex {
            normalisation,
            scale,
            support,
            count: keys.len(),
        })
    }

    fn lower_dimensional(points: &[[f64; 3]]) -> Support {
        let order: Vec<usize> = (0..points.len()).collect();
        let (dimension, span) = affine_hull(points, &order).unwrap_or((0, vec![0]));
        match dimension {
            0 => Support::Point {
                position: points[0],
                count: points.len(),
            },
            1 => {
                // The line through the two extreme keys along the coordinate of largest range.
                let a = points[span[0]];
                let b = points[span[1]];
                let d = unit(sub(b, a));
                let t: Vec<f64> = points.iter().map(|&p| dot(sub(p, a), d)).collect();
                let (imin, imax) = (0..points.len()).fold((0, 0), |(lo, hi), i| {
                    (
                        if t[i] < t[lo] { i } else { lo },
                        if t[i] > t[hi] { i } else { hi },
                    )
                });
                let origin = points[imin];
                let far = points[imax];
                let direction = unit(sub(far, origin));
                let params: Vec<f64> = points
                    .iter()
                    .map(|&p| dot(sub(p, origin), direction))
                    .collect();
                Support::Line {
                    origin,
                    far,
                    direction,
                    line: LineIndex::new(&params),
                }
            }
            _ => {
                let spanning = [points[span[0]], points[span[1]], points[span[2]]];
                let constant_axis = (0..3).find(|&k| points.iter().all(|p| p[k] == points[0][k]));
                let coordinates = match constant_axis {
                    Some(k) => PlaneCoordinates::Axes {
                        i: (k + 1) % 3,
                        j: (k + 2) % 3,
                        k,
                        value: points[0][k],
                    },
                    None => {
                        let [a, b, c] = spanning;
                        let e1 = unit(sub(b, a));
                        let normal = unit(cross(sub(b, a), sub(c, a)));
                        let e2 = unit(cross(normal, e1));
                        PlaneCoordinates::Frame {
                            origin: a,
                            e1,
                            e2,
                            normal,
                        }
                    }
                };
                let uv: Vec<[f64; 2]> = points
                    .iter()
                    .map(|&p| Self::plane_uv(&coordinates, p).0)
                    .collect();
                Support::Plane {
                    coordinates,
                    spanning,
                    planar: PlanarIndex::new(&uv),
                }
            }
        }
    }

    /// In-plane coordinates of `p` and its distance from the plane.
    fn plane_uv(c: &PlaneCoordinates, p: [f64; 3]) -> ([f64; 2], f64) {
        match *c {
            PlaneCoordinates::Axes { i, j, k, value } => ([p[i], p[j]], (p[k] - value).abs()),
            PlaneCoordinates::Frame {
                origin,
                e1,
                e2,
                normal,
            } => {
                let d = sub(p, origin);
                ([dot(d, e1), dot(d, e2)], dot(d, normal).abs())
            }
        }
    }

    /// The normalisation the index applies to keys (store it with the database).
    pub fn normalisation(&self) -> &KeyNormalisation {
        &self.normalisation
    }

    /// The factor on each normalised coordinate ([`KeyIndex::build_scaled`]).
    pub fn scale(&self) -> [f64; 3] {
        self.scale
    }

    /// The point of the raw key `key` in the index's space: its normalised key times the
    /// scale (the space of [`KeyWeights::projection_distance`]).
    pub fn index_point(&self, key: [f64; 3]) -> [f64; 3] {
        scaled(self.normalisation.normalised_key(key), self.scale)
    }

    /// Number of keys (hemispheres) indexed.
    pub fn len(&self) -> usize {
        self.count
    }

    /// Always false: an index has at least one key.
    pub fn is_empty(&self) -> bool {
        self.count == 0
    }

    /// Dimension of the keys' affine hull and so of the rule used: 3 (tetrahedra), 2 (planar
    /// triangulation), 1 (line), 0 (a single key).
    pub fn dimension(&self) -> usize {
        match &self.support {
            Support::Volume { .. } => 3,
            Support::Plane { planar, .. } => planar.dimension(),
            Support::Line { .. } => 1,
            Support::Point { .. } => 0,
        }
    }

    /// Weights of the raw key `key` on the hemispheres (see [`KeyWeights`]).
    pub fn locate(&self, key: [f64; 3]) -> KeyWeights {
        let mut out = KeyWeights::default();
        self.locate_into(key, &mut out);
        out
    }

    /// As [`KeyIndex::locate`], reusing `out`'s allocation.
    pub fn locate_into(&self, key: [f64; 3], out: &mut KeyWeights) {
        self.locate_normalised_into(self.index_point(key), out);
    }

    /// As [`KeyIndex::locate_into`] for a point already in the index's space
    /// ([`KeyIndex::index_point`]).
    pub fn locate_normalised_into(&self, q: [f64; 3], out: &mut KeyWeights) {
        out.weights.clear();
        if q.iter().any(|x| !x.is_finite() || x.abs() > MAX_COORDINATE) {
            out.outside_hull = true;
            out.projection_distance = f64::INFINITY;
            return;
        }
        let (outside, d) = match &self.support {
            Support::Volume {
                tri,
                groups,
                facets,
            } => match tri.locate(q) {
                PointLocation::Inside { vertices, weights } => {
                    for (v, w) in vertices.into_iter().zip(weights) {
                        groups.push_split(v, w, &mut out.weights);
                    }
                    (false, 0.0)
                }
                PointLocation::OutsideHull => match facets.nearest_neighbor(q) {
                    Some(f) => {
                        let (foot, w) = nearest_point_on_triangle(q, f.corners);
                        for (v, wi) in f.vertices.into_iter().zip(w) {
                            groups.push_split(v, wi, &mut out.weights);
                        }
                        (true, distance(q, foot))
                    }
                    None => (true, f64::INFINITY),
                },
            },
            Support::Plane {
                coordinates,
                spanning,
                planar,
            } => {
                let (uv, off) = Self::plane_uv(coordinates, q);
                let on_plane =
                    robust::orient3d(c3(spanning[0]), c3(spanning[1]), c3(spanning[2]), c3(q))
                        == 0.0;
                let hit = planar.locate(uv, &mut out.weights);
                let inside = on_plane && hit.inside;
                let d = if inside { 0.0 } else { off.hypot(hit.distance) };
                (!inside, d)
            }
            Support::Line {
                origin,
                far,
                direction,
                line,
            } => {
                let t = dot(sub(q, *origin), *direction);
                let hit = line.locate(t, &mut out.weights);
                let foot = [
                    origin[0] + hit.clamped * direction[0],
                    origin[1] + hit.clamped * direction[1],
                    origin[2] + hit.clamped * direction[2],
                ];
                let inside = hit.inside && collinear(origin, far, &q);
                (!inside, if inside { 0.0 } else { distance(q, foot) })
            }
            Support::Point { position, count } => {
                let share = 1.0 / *count as f64;
                out.weights.extend((0..*count).map(|i| (i, share)));
                let d = distance(q, *position);
                (d > 0.0, d)
            }
        };
        // A key within rounding of the hull (a single-condition database queried with its
        // own members' keys, a key on a degenerate support's plane or line) is on it.
        let outside = outside && d > ON_HULL_TOLERANCE;
        out.outside_hull = outside;
        out.projection_distance = if outside { d } else { 0.0 };
    }
}

/// Distance from the hull, in normalised key units, within which a key counts as on the
/// hull (inside): rounding of the trim and of the normalisation, far below any physical key
/// resolution (1e-9 of the [-1, 1] range; in the raw unit of a zero-range coordinate).
pub const ON_HULL_TOLERANCE: f64 = 1e-9;

fn c3(p: [f64; 3]) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}
