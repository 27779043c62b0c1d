//! The 2-D rule shared by the directivity index and the key index's planar fallback.
//!
//! A Delaunay triangulation (spade) of the sample positions, kept as its triangles over a
//! grid of cells, its vertex positions and its hull; a query inside the hull gets the
//! barycentric weights of its triangle (two on an edge, one on a vertex); a query outside gets
//! the weights of its nearest point on the hull, found by walking every hull edge and clamping
//! the projection into the edge (spade's `OutsideOfConvexHull` edge is not the nearest one,
//! CRATES.md). With fewer than three distinct positions, or all on a line, the 1-D rule of
//! [`super::line`] applies along the line (one position: weight 1 on it).

use robust::{Coord, orient2d};
use spade::handles::FixedVertexHandle;
use spade::{DelaunayTriangulation, HasPosition, HintGenerator, Point2, Triangulation};

use super::line::{Groups, LineIndex};

/// Coordinates below this magnitude are flushed to 0 (spade rejects magnitudes below about
/// 1e-43; such values are zero for every purpose here).
const FLUSH_TO_ZERO: f64 = 1e-40;

/// Largest accepted coordinate magnitude (spade accepts up to about 3e60).
pub(crate) const MAX_PLANAR_COORDINATE: f64 = 1e30;

pub(crate) fn flush(p: [f64; 2]) -> [f64; 2] {
    p.map(|x| if x.abs() < FLUSH_TO_ZERO { 0.0 } else { x })
}

/// A hint generator that keeps no state: every insertion's walk starts from the vertex we
/// pass (the one inserted before), so that the build depends on the points' order only.
#[derive(Debug, Default, Clone, Copy)]
struct NoHint;

impl HintGenerator<f64> for NoHint {
    fn get_hint(&self, _: Point2<f64>) -> FixedVertexHandle {
        FixedVertexHandle::from_index(0)
    }
    fn notify_vertex_lookup(&self, _: FixedVertexHandle) {}
    fn notify_vertex_inserted(&mut self, _: FixedVertexHandle, _: Point2<f64>) {}
    fn notify_vertex_removed(
        &mut self,
        _: Option<Point2<f64>>,
        _: FixedVertexHandle,
        _: Point2<f64>,
    ) {
    }
    fn initialize_from_triangulation<TR, V>(_: &TR) -> Self
    where
        TR: Triangulation<Vertex = V>,
        V: HasPosition<Scalar = f64>,
    {
        NoHint
    }
}

type Tri = DelaunayTriangulation<Point2<f64>, (), (), (), NoHint>;

#[derive(Debug, Clone)]
enum Kind {
    Triangulated {
        /// The triangulation's vertex positions, by spade's vertex index (the distinct
        /// input positions in insertion order). Only these, the triangles of `grid` and
        /// the hull are kept of the triangulation: every location is decided on them with
        /// the exact predicate of spade's own walk, and spade's edge structure (about as
        /// large again as the grid) is dropped once built.
        positions: Vec<[f64; 2]>,
        groups: Groups,
        /// Hull edges as (vertex a, vertex b), indices into `positions`.
        hull: Vec<(usize, usize)>,
        grid: Box<TriangleGrid>,
    },
    Line {
        origin: [f64; 2],
        far: [f64; 2],
        direction: [f64; 2],
        line: LineIndex,
    },
    Point {
        position: [f64; 2],
        count: usize,
    },
}

/// Result of [`PlanarIndex::locate`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct PlanarHit {
    /// Whether the query lies in the closed support (triangulated hull, segment or point).
    pub(crate) inside: bool,
    /// Distance from the query to the support (0 inside).
    pub(crate) distance: f64,
}

/// 2-D interpolation support over sample positions (see the module documentation).
#[derive(Debug, Clone)]
pub(crate) struct PlanarIndex {
    kind: Kind,
}

fn c2(p: [f64; 2]) -> Coord<f64> {
    Coord { x: p[0], y: p[1] }
}

fn dist2(a: [f64; 2], b: [f64; 2]) -> f64 {
    (a[0] - b[0]).hypot(a[1] - b[1])
}

/// spade's Delaunay triangulation of `points` (flushed, validated by the caller), each
/// inserted from the vertex of the one before, and the vertex index each point went to
/// (equal positions share one vertex).
fn triangulate(points: &[[f64; 2]]) -> (Tri, Vec<usize>) {
    let mut tri = Tri::new();
    let mut assignment = Vec::with_capacity(points.len());
    let mut hint = None;
    for p in points {
        let point = Point2::new(p[0], p[1]);
        let handle = match hint {
            Some(h) => tri.insert_with_hint(point, h),
            None => tri.insert(point),
        }
        .expect("coordinates validated by the caller");
        hint = Some(handle);
        assignment.push(handle.index());
    }
    (tri, assignment)
}

impl PlanarIndex {
    /// Builds the index. `points` must be non-empty, finite, with magnitudes at most
    /// [`MAX_PLANAR_COORDINATE`] (the callers validate and report errors).
    pub(crate) fn new(points: &[[f64; 2]]) -> PlanarIndex {
        let points: Vec<[f64; 2]> = points.iter().map(|&p| flush(p)).collect();
        let (tri, assignment) = triangulate(&points);
        if tri.num_vertices() >= 3 && !tri.all_vertices_on_line() {
            let groups = Groups::from_assignment(&assignment, tri.num_vertices());
            let hull = tri
                .convex_hull()
                .map(|e| (e.from().fix().index(), e.to().fix().index()))
                .collect();
            let positions: Vec<[f64; 2]> = (0..tri.num_vertices())
                .map(|i| {
                    let q = tri.vertex(FixedVertexHandle::from_index(i)).position();
                    [q.x, q.y]
                })
                .collect();
            let grid = Box::new(TriangleGrid::new(&tri));
            return PlanarIndex {
                kind: Kind::Triangulated {
                    positions,
                    groups,
                    hull,
                    grid,
                },
            };
        }
        // Co-linear or a single position: the line through the two extreme positions along
        // the coordinate of largest range.
        let axis = {
            let range = |k: usize| {
                let lo = points.iter().map(|p| p[k]).fold(f64::INFINITY, f64::min);
                let hi = points
                    .iter()
                    .map(|p| p[k])
                    .fold(f64::NEG_INFINITY, f64::max);
                hi - lo
            };
            if range(0) >= range(1) { 0 } else { 1 }
        };
        let lo = points
            .iter()
            .copied()
            .min_by(|a, b| a[axis].total_cmp(&b[axis]))
            .unwrap_or([0.0; 2]);
        let hi = points
            .iter()
            .copied()
            .max_by(|a, b| a[axis].total_cmp(&b[axis]))
            .unwrap_or([0.0; 2]);
        let length = dist2(lo, hi);
        if length == 0.0 {
            return PlanarIndex {
                kind: Kind::Point {
                    position: lo,
                    count: points.len(),
                },
            };
        }
        let direction = [(hi[0] - lo[0]) / length, (hi[1] - lo[1]) / length];
        let params: Vec<f64> = points
            .iter()
            .map(|p| (p[0] - lo[0]) * direction[0] + (p[1] - lo[1]) * direction[1])
            .collect();
        PlanarIndex {
            kind: Kind::Line {
                origin: lo,
                far: hi,
                direction,
                line: LineIndex::new(&params),
            },
        }
    }

    /// Dimension of the support: 2 (triangulated), 1 (co-linear samples) or 0 (one position).
    pub(crate) fn dimension(&self) -> usize {
        match self.kind {
            Kind::Triangulated { .. } => 2,
            Kind::Line { .. } => 1,
            Kind::Point { .. } => 0,
        }
    }

    /// Appends the weights of `p` (finite) on the input samples to `out` and says whether `p`
    /// is inside the support and how far from it.
    pub(crate) fn locate(&self, p: [f64; 2], out: &mut Vec<(usize, f64)>) -> PlanarHit {
        let p = flush(p);
        match &self.kind {
            Kind::Point { position, count } => {
                let share = 1.0 / *count as f64;
                out.extend((0..*count).map(|i| (i, share)));
                let distance = dist2(p, *position);
                PlanarHit {
                    inside: distance == 0.0,
                    distance,
                }
            }
            Kind::Line {
                origin,
                far,
                direction,
                line,
            } => {
                let t = (p[0] - origin[0]) * direction[0] + (p[1] - origin[1]) * direction[1];
                let hit = line.locate(t, out);
                let on_line = orient2d(c2(*origin), c2(*far), c2(p)) == 0.0;
                let foot = [
                    origin[0] + hit.clamped * direction[0],
                    origin[1] + hit.clamped * direction[1],
                ];
                let inside = on_line && hit.inside;
                PlanarHit {
                    inside,
                    distance: if inside { 0.0 } else { dist2(p, foot) },
                }
            }
            Kind::Triangulated {
                positions,
                groups,
                hull,
                grid,
            } => {
                let position = match grid.candidates(p) {
                    // Outside the grid's box: outside the hull.
                    None => Located::Outside,
                    Some(cands) => {
                        if let Some((v, l)) = cands
                            .iter()
                            .find_map(|&t| grid.triangles[t as usize].interior(p))
                        {
                            for (vi, li) in v.into_iter().zip(l) {
                                groups.push_split(vi, li, out);
                            }
                            return PlanarHit {
                                inside: true,
                                distance: 0.0,
                            };
                        }
                        // Near an edge or vertex, or in a cell the hull covers only in part
                        // (an empty cell: outside).
                        exact_among_candidates(positions, grid, cands, p)
                    }
                };
                match position {
                    Located::OnVertex(v) => {
                        groups.push_split(v, 1.0, out);
                    }
                    Located::OnEdge(a, b) => {
                        // Canonical order (lower vertex index first) so the weights do not
                        // depend on which triangle of the edge found it.
                        let (a, b) = (a.min(b), a.max(b));
                        let w = edge_weight(positions[a], positions[b], p);
                        groups.push_split(a, 1.0 - w, out);
                        groups.push_split(b, w, out);
                    }
                    Located::OnFace(t) => {
                        let vs = grid.triangles[t as usize].vertices.map(|v| v as usize);
                        let mut l = barycentric(vs.map(|v| positions[v]), p);
                        for li in &mut l {
                            *li = li.max(0.0);
                        }
                        let sum: f64 = l.iter().sum();
                        for (v, li) in vs.into_iter().zip(l) {
                            groups.push_split(v, li / sum, out);
                        }
                    }
                    Located::Outside => {
                        let mut best = (f64::INFINITY, 0usize, 0usize, 0.0);
                        for &(a, b) in hull {
                            let (pa, pb) = (positions[a], positions[b]);
                            let w = edge_weight(pa, pb, p);
                            let dx = p[0] - (pa[0] + w * (pb[0] - pa[0]));
                            let dy = p[1] - (pa[1] + w * (pb[1] - pa[1]));
                            let d2 = dx * dx + dy * dy;
                            if d2 < best.0 {
                                best = (d2, a, b, w);
                            }
                        }
                        let (d2, a, b, w) = best;
                        let d = d2.sqrt();
                        groups.push_split(a, 1.0 - w, out);
                        groups.push_split(b, w, out);
                        return PlanarHit {
                            inside: false,
                            distance: d,
                        };
                    }
                }
                PlanarHit {
                    inside: true,
                    distance: 0.0,
                }
            }
        }
    }
}

/// Relative position of the projection of `p` onto the segment `a -> b`, clamped to [0, 1]
/// (the weight of `b`): `((p - a) . (b - a)) / |b - a|^2`, the formula of spade's
/// `project_point().relative_position()`, evaluated on the kept vertex positions (spade's
/// structure is not kept, [`Kind::Triangulated`]).
fn edge_weight(a: [f64; 2], b: [f64; 2], p: [f64; 2]) -> f64 {
    let d = [b[0] - a[0], b[1] - a[1]];
    let len2 = d[0] * d[0] + d[1] * d[1];
    if len2 <= 0.0 || len2.is_nan() {
        return 0.0;
    }
    (((p[0] - a[0]) * d[0] + (p[1] - a[1]) * d[1]) / len2).clamp(0.0, 1.0)
}

/// A triangle with its barycentric map precomputed (spade's `barycentric_interpolation`
/// formula, with the divisions done once).
#[derive(Debug, Clone)]
struct FastTriangle {
    /// Vertex indices (`u32`: a condition's directivity samples number in the thousands;
    /// a footprint's whole database holds 10⁶ triangles, so 4 bytes less each count).
    vertices: [u32; 3],
    p3: [f64; 2],
    /// `λ1 = a1 (x - x3) + b1 (y - y3)`, `λ2 = a2 (x - x3) + b2 (y - y3)`, `λ3 = 1 - λ1 - λ2`.
    coefficients: [f64; 4],
}

/// Margin below which a barycentric coordinate is not trusted to decide containment: such
/// queries (on or within rounding of an edge) go to the exact predicates
/// ([`exact_among_candidates`]).
const INTERIOR_MARGIN: f64 = 1e-12;

impl FastTriangle {
    /// The weights of `p` if it lies in the triangle's interior by more than the margin.
    fn interior(&self, p: [f64; 2]) -> Option<([usize; 3], [f64; 3])> {
        let [a1, b1, a2, b2] = self.coefficients;
        let (dx, dy) = (p[0] - self.p3[0], p[1] - self.p3[1]);
        let l1 = a1 * dx + b1 * dy;
        let l2 = a2 * dx + b2 * dy;
        let l3 = 1.0 - l1 - l2;
        (l1 > INTERIOR_MARGIN && l2 > INTERIOR_MARGIN && l3 > INTERIOR_MARGIN)
            .then_some((self.vertices.map(|v| v as usize), [l1, l2, l3]))
    }
}

/// Where a query lies in a triangulation ([`exact_among_candidates`]), by vertex index
/// into [`Kind::Triangulated`]'s positions and triangle index into its grid.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Located {
    /// On a vertex.
    OnVertex(usize),
    /// On the edge between two vertices (in no particular order).
    OnEdge(usize, usize),
    /// Strictly inside a triangle.
    OnFace(u32),
    /// Outside the hull.
    Outside,
}

/// The barycentric coordinates `(λ1, λ2, λ3)` of `p` in the triangle `v`: the solution of
/// `p = λ1 v1 + λ2 v2 + λ3 v3`, `λ1 + λ2 + λ3 = 1` by Cramer's rule (C. Ericson,
/// *Real-Time Collision Detection*, 2005, Sect. 3.4), written as spade's
/// `FaceHandle::barycentric_interpolation` writes it, term for term, so that a query decided
/// here weighs exactly as spade's face would weigh it:
/// `λ1 = ((y2 − y3)(x − x3) + (x3 − x2)(y − y3)) / D`,
/// `λ2 = ((y3 − y1)(x − x3) + (x1 − x3)(y − y3)) / D`, `λ3 = 1 − λ1 − λ2`,
/// `D = (y2 − y3)(x1 − x3) + (x3 − x2)(y1 − y3)`.
fn barycentric(v: [[f64; 2]; 3], p: [f64; 2]) -> [f64; 3] {
    let [[x1, y1], [x2, y2], [x3, y3]] = v;
    let [x, y] = p;
    let det = (y2 - y3) * (x1 - x3) + (x3 - x2) * (y1 - y3);
    let lambda1 = ((y2 - y3) * (x - x3) + (x3 - x2) * (y - y3)) / det;
    let lambda2 = ((y3 - y1) * (x - x3) + (x1 - x3) * (y - y3)) / det;
    [lambda1, lambda2, 1.0 - lambda1 - lambda2]
}

/// Where `p` lies among `cands`, the triangles of its grid cell, decided with exact
/// orientations (Shewchuk's `orient2d`, the predicate of spade's own walk): strictly inside
/// a triangle, on a vertex, on an edge, or outside the triangulation. The cell lists every
/// triangle whose bounding box overlaps it (the cell index is monotone in the coordinate),
/// so a point in none of the closed candidates is outside the hull; a point strictly
/// inside a triangle is in no other, so this is the triangle spade's walk finds.
fn exact_among_candidates(
    positions: &[[f64; 2]],
    grid: &TriangleGrid,
    cands: &[u32],
    p: [f64; 2],
) -> Located {
    let q = c2(p);
    for &t in cands {
        let v = grid.triangles[t as usize].vertices.map(|i| i as usize);
        let at = v.map(|i| c2(positions[i]));
        // Side of the edge opposite each vertex (positive inside: spade's faces run
        // counterclockwise).
        let side = [
            orient2d(at[1], at[2], q),
            orient2d(at[2], at[0], q),
            orient2d(at[0], at[1], q),
        ];
        if side.iter().any(|&s| s < 0.0) {
            continue;
        }
        return match side.map(|s| s == 0.0) {
            [false, false, false] => Located::OnFace(t),
            [true, false, false] => Located::OnEdge(v[1], v[2]),
            [false, true, false] => Located::OnEdge(v[2], v[0]),
            [false, false, true] => Located::OnEdge(v[0], v[1]),
            [true, true, _] => Located::OnVertex(v[2]),
            [true, _, true] => Located::OnVertex(v[1]),
            [_, true, true] => Located::OnVertex(v[0]),
        };
    }
    Located::Outside
}

/// A uniform grid over the triangulation's bounding box listing, per cell, the triangles whose
/// bounding boxes overlap it: the hot-path point location (a few triangle tests) for the
/// millions of direction look-ups of a footprint. It only accelerates: a point within the
/// fast test's margin of an edge, or in no candidate, is decided with exact predicates
/// ([`exact_among_candidates`]).
#[derive(Debug, Clone)]
struct TriangleGrid {
    triangles: Vec<FastTriangle>,
    lo: [f64; 2],
    inverse_cell: [f64; 2],
    n: usize,
    offsets: Vec<u32>,
    items: Vec<u32>,
}

impl TriangleGrid {
    fn new(tri: &Tri) -> TriangleGrid {
        // Exact capacities: a leave-one-out holds the grids of every emission condition of a
        // campaign at once (10⁶ triangles), where doubling growth would leave up to half unused.
        let mut triangles = Vec::with_capacity(tri.num_inner_faces());
        let mut lo = [f64::INFINITY; 2];
        let mut hi = [f64::NEG_INFINITY; 2];
        for face in tri.inner_faces() {
            let vs = face.vertices();
            let p = vs.map(|v| [v.position().x, v.position().y]);
            for q in &p {
                for k in 0..2 {
                    lo[k] = lo[k].min(q[k]);
                    hi[k] = hi[k].max(q[k]);
                }
            }
            let [[x1, y1], [x2, y2], [x3, y3]] = p;
            let det = (y2 - y3) * (x1 - x3) + (x3 - x2) * (y1 - y3);
            triangles.push(FastTriangle {
                vertices: vs.map(|v| v.fix().index() as u32),
                p3: [x3, y3],
                coefficients: [
                    (y2 - y3) / det,
                    (x3 - x2) / det,
                    (y3 - y1) / det,
                    (x1 - x3) / det,
                ],
            });
        }
        let n = ((2.0 * (triangles.len() as f64).sqrt()).ceil() as usize).clamp(1, 128);
        let inverse_cell = [0, 1].map(|k| {
            let range = hi[k] - lo[k];
            if range > 0.0 { n as f64 / range } else { 0.0 }
        });
        let cell_of =
            |x: f64, k: usize| -> usize { (((x - lo[k]) * inverse_cell[k]) as usize).min(n - 1) };
        let mut cells: Vec<Vec<u32>> = vec![Vec::new(); n * n];
        for (t, face) in tri.inner_faces().enumerate() {
            let p = face.vertices().map(|v| [v.position().x, v.position().y]);
            let (mut i0, mut i1, mut j0, mut j1) = (n, 0, n, 0);
            for q in &p {
                let (i, j) = (cell_of(q[0], 0), cell_of(q[1], 1));
                i0 = i0.min(i);
                i1 = i1.max(i);
                j0 = j0.min(j);
                j1 = j1.max(j);
            }
            for j in j0..=j1 {
                for i in i0..=i1 {
                    cells[i + n * j].push(t as u32);
                }
            }
        }
        let mut offsets = Vec::with_capacity(cells.len() + 1);
        offsets.push(0u32);
        let mut items = Vec::with_capacity(cells.iter().map(Vec::len).sum());
        for c in &cells {
            items.extend_from_slice(c);
            offsets.push(items.len() as u32);
        }
        TriangleGrid {
            triangles,
            lo,
            inverse_cell,
            n,
            offsets,
            items,
        }
    }

    /// Triangles that may contain `p`; `None` when `p` is clearly outside the grid's box (so
    /// outside the hull). Points within rounding of the box are clamped into it.
    fn candidates(&self, p: [f64; 2]) -> Option<&[u32]> {
        let mut c = [0usize; 2];
        let n = self.n as f64;
        for k in 0..2 {
            let f = (p[k] - self.lo[k]) * self.inverse_cell[k];
            if !(-1e-9 * n..=n * (1.0 + 1e-9)).contains(&f) {
                return None;
            }
            // `as usize` truncates towards zero and saturates at 0: the floor for f >= 0.
            c[k] = (f as usize).min(self.n - 1);
        }
        let cell = c[0] + self.n * c[1];
        Some(&self.items[self.offsets[cell] as usize..self.offsets[cell + 1] as usize])
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use spade::PositionInTriangulation;

    /// The triangulated index of `pts` with spade's own triangulation of them (the same
    /// insertions, so the same vertex indices).
    fn with_spade(pts: &[[f64; 2]]) -> (PlanarIndex, Tri) {
        let index = PlanarIndex::new(pts);
        let flushed: Vec<[f64; 2]> = pts.iter().map(|&p| flush(p)).collect();
        (index, triangulate(&flushed).0)
    }

    /// spade's location of `p` as a [`Located`] (a face by its sorted vertices).
    fn spade_located(tri: &Tri, p: [f64; 2]) -> (u8, Vec<usize>) {
        let sorted = |mut v: Vec<usize>| {
            v.sort_unstable();
            v
        };
        match tri.locate(Point2::new(p[0], p[1])) {
            PositionInTriangulation::OnVertex(v) => (0, vec![v.index()]),
            PositionInTriangulation::OnEdge(e) => (
                1,
                sorted(
                    tri.directed_edge(e)
                        .vertices()
                        .map(|x| x.fix().index())
                        .to_vec(),
                ),
            ),
            PositionInTriangulation::OnFace(f) => (
                2,
                sorted(tri.face(f).vertices().map(|x| x.fix().index()).to_vec()),
            ),
            _ => (3, Vec::new()),
        }
    }

    fn kind_of(grid: &TriangleGrid, l: Located) -> (u8, Vec<usize>) {
        let mut v = match l {
            Located::OnVertex(a) => vec![a],
            Located::OnEdge(a, b) => vec![a, b],
            Located::OnFace(t) => grid.triangles[t as usize]
                .vertices
                .iter()
                .map(|&i| i as usize)
                .collect(),
            Located::Outside => Vec::new(),
        };
        v.sort_unstable();
        let k = match l {
            Located::OnVertex(_) => 0,
            Located::OnEdge(..) => 1,
            Located::OnFace(_) => 2,
            Located::Outside => 3,
        };
        (k, v)
    }

    /// Vertices, edge points, interior points and points outside the hull but inside the
    /// grid's box are classified as spade's exact walk classifies them, and the kept
    /// positions are spade's vertices.
    #[test]
    fn exact_candidate_decisions_agree_with_spade() {
        // A lattice (exact midpoints) with a corner cut off, so that some grid cells hold
        // both triangles and points outside the hull.
        let mut pts = Vec::new();
        for i in 0..6 {
            for j in 0..6 {
                if i + j <= 8 {
                    pts.push([4.0 * i as f64, 4.0 * j as f64 + 0.5 * (i % 2) as f64]);
                }
            }
        }
        let (index, tri) = with_spade(&pts);
        let Kind::Triangulated {
            positions, grid, ..
        } = &index.kind
        else {
            panic!("not triangulated")
        };
        assert_eq!(positions.len(), tri.num_vertices());
        for v in tri.vertices() {
            let q = v.position();
            assert_eq!(positions[v.fix().index()], [q.x, q.y]);
        }
        let mut queries: Vec<[f64; 2]> = pts.clone();
        for e in tri.undirected_edges() {
            let [a, b] = e.positions();
            queries.push([0.5 * (a.x + b.x), 0.5 * (a.y + b.y)]);
        }
        for i in 0..=40 {
            for j in 0..=40 {
                queries.push([0.5 * i as f64, 0.5 * j as f64]);
            }
        }
        let mut counts = [0usize; 4];
        for p in queries {
            let Some(cands) = grid.candidates(p) else {
                continue;
            };
            let got = kind_of(grid, exact_among_candidates(positions, grid, cands, p));
            assert_eq!(got, spade_located(&tri, p), "at {p:?}");
            counts[got.0 as usize] += 1;
        }
        let [vertex, edge, face, outside] = counts;
        assert!(
            vertex + edge > 50 && face > 100 && outside > 10,
            "{counts:?}"
        );
    }

    /// A query on an edge or strictly inside a triangle gets spade's weights: the edge's
    /// projection, the face's barycentric coordinates.
    #[test]
    fn exact_locations_weigh_as_spade_does() {
        let pts = [[0.0, 0.0], [4.0, 0.0], [0.0, 4.0], [4.0, 4.0], [2.0, 7.0]];
        let (index, tri) = with_spade(&pts);
        // On the diagonal edge (1, 2) at a quarter; near a vertex inside a triangle, by less
        // than the fast test's margin from an edge.
        for p in [[3.0, 1.0], [1e-13, 2.0], [2.0, 5.5]] {
            let mut out = Vec::new();
            assert!(index.locate(p, &mut out).inside);
            let q = Point2::new(p[0], p[1]);
            let want: Vec<(usize, f64)> = match tri.locate(q) {
                PositionInTriangulation::OnEdge(e) => {
                    let e = tri.directed_edge(e);
                    let [a, b] = e.vertices();
                    let (a, b) = if a.fix().index() <= b.fix().index() {
                        (a, b)
                    } else {
                        (b, a)
                    };
                    let (pa, pb) = (a.position(), b.position());
                    let w = edge_weight([pa.x, pa.y], [pb.x, pb.y], p);
                    vec![(a.fix().index(), 1.0 - w), (b.fix().index(), w)]
                }
                PositionInTriangulation::OnFace(f) => {
                    let face = tri.face(f);
                    let l = face.barycentric_interpolation(q).map(|x| x.max(0.0));
                    let sum: f64 = l.iter().sum();
                    face.vertices()
                        .iter()
                        .zip(l)
                        .map(|(v, li)| (v.fix().index(), li / sum))
                        .collect()
                }
                other => panic!("{other:?} at {p:?}"),
            };
            let mut got = out.clone();
            got.sort_by_key(|w| w.0);
            let mut want = want;
            want.sort_by_key(|w| w.0);
            assert_eq!(got, want, "at {p:?}");
        }
    }

    /// The grid settles interior queries itself and agrees with spade's exact location.
    #[test]
    fn grid_fast_path_settles_interior_queries() {
        let mut pts = vec![[0.0, 0.0]];
        for ring in 1..=4 {
            let count = 2 + 3 * ring;
            for k in 0..count {
                let phi = std::f64::consts::TAU * (k as f64 + 0.37 * ring as f64) / count as f64;
                pts.push([
                    20.0 * ring as f64 * phi.cos(),
                    20.0 * ring as f64 * phi.sin(),
                ]);
            }
        }
        let (index, tri) = with_spade(&pts);
        let Kind::Triangulated { grid, .. } = &index.kind else {
            panic!("not triangulated")
        };
        let mut fast = 0;
        let total = 2000;
        for i in 0..total {
            let r = 50.0 * ((i as f64 * 0.618034) % 1.0).sqrt();
            let phi = i as f64 * 2.399963;
            let p = [r * phi.cos(), r * phi.sin()];
            let hit = grid.candidates(p).and_then(|c| {
                c.iter()
                    .find_map(|&t| grid.triangles[t as usize].interior(p))
            });
            if let Some((v, _)) = hit {
                fast += 1;
                let mut b = v.to_vec();
                b.sort_unstable();
                assert_eq!(spade_located(&tri, p), (2, b), "at {p:?}");
            }
        }
        assert!(fast as f64 > 0.99 * total as f64, "{fast} of {total}");
    }
}
