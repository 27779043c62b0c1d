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
//! 4. Where that simplex (or facet) is not local, a sliver whose vertices lie far beyond
//!    the nearest keys, the weights are blended with inverse-distance weights of the
//!    nearest keys ([`LOCAL_REACH_RATIO`], `local_weights`; THEORY.md section 6, "Where
//!    the simplex is not local"), continuously; [`KeyWeights::local_share`] says how much.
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

use rstar::primitives::GeomWithData;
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
    /// [`KeyIndex::build`]: non-negative, summing to 1, each index once; the four keys of
    /// the enclosing tetrahedron (three outside the hull), and with `local_share > 0` also
    /// up to [`LOCAL_NEIGHBOURS`] nearest keys; a duplicated key's weight split equally
    /// among its hemispheres. Empty only for a non-finite query.
    pub weights: Vec<(usize, f64)>,
    /// The key lies outside the hull of the database's keys; the weights are those of its
    /// projection onto the hull surface.
    pub outside_hull: bool,
    /// Distance from the query to the hull in the index's space (normalised units times
    /// the scale, [`KeyIndex::index_point`]; 0 inside; +∞ for a non-finite or absurdly
    /// large query).
    pub projection_distance: f64,
    /// The share `g` of the weight taken by the local rule where the simplex (or the hull
    /// facet projected on) reaches far beyond the nearest keys ([`LOCAL_REACH_RATIO`]);
    /// 0 where the weights are the barycentric ones.
    pub local_share: f64,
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
        /// The vertices (distinct keys) in the index space, for the local rule's nearest
        /// keys ([`local_weights`]).
        vertices: RTree<GeomWithData<[f64; 3], usize>>,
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
                let vertices = RTree::bulk_load(
                    v.iter()
                        .enumerate()
                        .map(|(i, &p)| GeomWithData::new(p, i))
                        .collect(),
                );
                Support::Volume {
                    tri: Box::new(tri),
                    groups,
                    facets: RTree::bulk_load(facets),
                    vertices,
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
        out.local_share = 0.0;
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
                vertices: vertices_tree,
            } => match tri.locate(q) {
                PointLocation::Inside { vertices, weights } => {
                    let v = tri.vertices();
                    let simplex = vertices.map(|i| v[i]);
                    out.local_share =
                        blend_local(groups, vertices_tree, q, &vertices, &simplex, &weights, out);
                    (false, 0.0)
                }
                PointLocation::OutsideHull => match facets.nearest_neighbor(q) {
                    Some(f) => {
                        let (foot, w) = nearest_point_on_triangle(q, f.corners);
                        out.local_share =
                            blend_local(groups, vertices_tree, q, &f.vertices, &f.corners, &w, out);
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

/// Neighbours of the local rule ([`local_weights`]).
pub const LOCAL_NEIGHBOURS: usize = 4;

/// The reach ratio `ρ = r_f / d_1` up to which a key keeps the barycentric weights of its
/// simplex (or projection), and from which it takes the local rule's only
/// ([`local_weights`]).
pub const LOCAL_REACH_RATIO: [f64; 2] = [2.0, 4.0];

/// Pushes the weights `(1 − g) λ + g u` of the simplex (or facet) `vertices` at `corners`
/// with barycentric weights `lambda`, and the local rule's `u` ([`local_weights`]), into
/// `out` (each hemisphere once, in the order first met); returns `g`.
fn blend_local(
    groups: &Groups,
    tree: &RTree<GeomWithData<[f64; 3], usize>>,
    q: [f64; 3],
    vertices: &[usize],
    corners: &[[f64; 3]],
    lambda: &[f64],
    out: &mut KeyWeights,
) -> f64 {
    let reach: f64 = lambda
        .iter()
        .zip(corners)
        .map(|(w, c)| w * distance(q, *c))
        .sum();
    let local = local_weights(tree, q, reach);
    let g = local.as_ref().map_or(0.0, |l| l.0);
    for (&v, &w) in vertices.iter().zip(lambda) {
        groups.push_split(v, (1.0 - g) * w, &mut out.weights);
    }
    if let Some((g, near)) = local {
        for (v, w) in near {
            groups.push_split(v, g * w, &mut out.weights);
        }
        // A key of the simplex that is also among the nearest: one entry.
        let mut merged: Vec<(usize, f64)> = Vec::with_capacity(out.weights.len());
        for &(i, w) in &out.weights {
            match merged.iter_mut().find(|p| p.0 == i) {
                Some(p) => p.1 += w,
                None => merged.push((i, w)),
            }
        }
        out.weights = merged;
    }
    g
}

/// The local rule: `(g, u)`, `None` where the simplex's own weights stand (`g = 0`).
///
/// Barycentric weights are local only where the simplex is: a Delaunay tetrahedron of
/// flight-test keys (lines of instants along each flyover, repeats of a condition a small
/// offset apart, a metric that stretches one axis eightfold) is often a sliver whose far
/// vertices are conditions of other kinds of flight (a steep descent, an acceleration, a
/// pitch-up), and a key in it, or just outside a large hull facet, next to a repeat of its
/// own condition, takes little or nothing of that repeat. With `r_f = Σ λ_i |q − v_i|`
/// the mean reach of the barycentric weights `λ_i` of the enclosing simplex (or of the
/// projection onto the nearest hull facet) and `d_1` the distance to the nearest key, the
/// reach ratio `ρ = r_f / d_1` is about 1 in a well-shaped simplex (1 at the centre of a
/// cubic grid's cell) and large in a sliver (in 9 % of the queries among uniformly random
/// keys, tested, it exceeds 2). The weights are blended,
///
/// `w = (1 − g) λ + g u`,  `g = s((ρ − ρ_0) / (ρ_1 − ρ_0))`,  `s(x) = 3x² − 2x³` on [0, 1],
///
/// `(ρ_0, ρ_1)` = [`LOCAL_REACH_RATIO`], `u` the inverse-distance weights of the
/// [`LOCAL_NEIGHBOURS`] nearest keys in Franke and Little's form,
/// `u_i ∝ ((R − d_i)₊ / (R d_i))²` with `R` the distance of the next key (the modified
/// Shepard method's weights: Franke & Nielson, Int. J. Numer. Methods Eng. 15, 1980; Renka,
/// ACM Trans. Math. Softw. 14, 1988, its `W_k` with radius `R_w`): weight 1 on a key the query sits on,
/// and zero on the farthest of them as another key comes nearer, so that the weights are
/// continuous in the query as neighbours change.
fn local_weights(
    vertices: &RTree<GeomWithData<[f64; 3], usize>>,
    q: [f64; 3],
    reach: f64,
) -> Option<(f64, Vec<(usize, f64)>)> {
    let near: Vec<(usize, f64)> = vertices
        .nearest_neighbor_iter(q)
        .take(LOCAL_NEIGHBOURS + 1)
        .map(|p| (p.data, distance(q, *p.geom())))
        .collect();
    let &(_, d1) = near.first()?;
    let [r0, r1] = LOCAL_REACH_RATIO;
    let g = if d1 > 0.0 {
        let x = ((reach / d1 - r0) / (r1 - r0)).clamp(0.0, 1.0);
        x * x * (3.0 - 2.0 * x)
    } else {
        1.0
    };
    if g <= 0.0 {
        return None;
    }
    if d1 <= 0.0 {
        return Some((g, vec![(near[0].0, 1.0)]));
    }
    let (used, r) = if near.len() > LOCAL_NEIGHBOURS {
        (&near[..LOCAL_NEIGHBOURS], near[LOCAL_NEIGHBOURS].1)
    } else {
        // Fewer keys than neighbours: all of them, R beyond the farthest.
        (&near[..], 2.0 * near[near.len() - 1].1)
    };
    let mut u: Vec<(usize, f64)> = used
        .iter()
        .map(|&(v, d)| {
            let x = ((r - d).max(0.0) / (r * d)).powi(2);
            (v, x)
        })
        .collect();
    let sum: f64 = u.iter().map(|p| p.1).sum();
    if !(sum > 0.0 && sum.is_finite()) {
        return Some((g, vec![(near[0].0, 1.0)]));
    }
    for p in &mut u {
        p.1 /= sum;
    }
    Some((g, u))
}

fn c3(p: [f64; 3]) -> robust::Coord3D<f64> {
    robust::Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}
