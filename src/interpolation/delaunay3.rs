//! 3-D Delaunay tetrahedralization by Bowyer-Watson insertion on exact predicates.
//!
//! [`Tetrahedralization::new`] triangulates a point set in 3-D. Every geometric decision
//! (which side of a face a point lies, whether it lies inside a circumsphere) is taken by
//! Shewchuk's adaptive exact `orient3d` and `insphere` (the `robust` crate), so regular grids,
//! co-planar and co-spherical subsets, which flight-test keys are full of, are triangulated
//! correctly; exact duplicates are merged first and every input keeps a map to its vertex.
//!
//! The algorithm (Bowyer 1981; Watson 1981), as the design note in CRATES.md outlines:
//! - the triangulation is closed by a symbolic *infinite vertex*: every hull facet carries an
//!   infinite tetrahedron, so the complex is a triangulation of the 3-sphere, every face has
//!   two tetrahedra, and a point outside the hull "lies in" the infinite tetrahedron of a facet
//!   it sees;
//! - points are inserted in a biased randomised order (BRIO, Amenta, Choi & Rote 2003): a
//!   seeded shuffle (deterministic) cut into rounds of doubling size, each round sorted along
//!   a Morton (Z-order) curve so that consecutive points are close;
//! - each point is located by a visibility walk from the last tetrahedron created;
//! - the cavity is grown breadth-first from there over every tetrahedron whose open
//!   circumsphere contains the point (`insphere > 0`, strictly: co-spherical points do not
//!   conflict). An infinite tetrahedron conflicts when the point lies strictly beyond its hull
//!   facet, or in the facet's plane strictly inside the facet's circumcircle (the limit of the
//!   circumsphere as one vertex goes to infinity);
//! - every boundary face of the cavity is checked to be visible from the point (the new
//!   tetrahedron has positive volume). With exact predicates this always holds for a Delaunay
//!   triangulation; should it fail, the tetrahedron beyond the face joins the cavity, so the
//!   result is still a valid triangulation ([`Tetrahedralization::repairs`] counts these
//!   events; the tests require zero);
//! - the new tetrahedra join the point to the boundary faces; their links to each other are
//!   rebuilt through a map keyed by the face's vertices.
//!
//! When all points are co-planar, co-linear or a single point there is no tetrahedron:
//! [`Tetrahedralization::new`] returns [`Delaunay3Error::Degenerate`] with the dimension of
//! the points' affine hull, and the key index falls back to a 2-D or 1-D rule
//! (see [`crate::interpolation::key_index`]).
//!
//! ```
//! use hemiprint::interpolation::{Tetrahedralization, PointLocation};
//! let cube: Vec<[f64; 3]> = (0..8)
//!     .map(|i| [(i & 1) as f64, ((i >> 1) & 1) as f64, ((i >> 2) & 1) as f64])
//!     .collect();
//! let t = Tetrahedralization::new(&cube).unwrap();
//! let volume: f64 = t.tetrahedra().map(|tet| t.volume(tet)).sum();
//! assert!((volume - 1.0).abs() < 1e-12);
//! assert!(matches!(t.locate([0.5, 0.5, 0.5]), PointLocation::Inside { .. }));
//! assert!(matches!(t.locate([2.0, 0.5, 0.5]), PointLocation::OutsideHull));
//! ```
//!
//! References:
//! - A. Bowyer, "Computing Dirichlet tessellations", The Computer Journal 24(2), 162-166,
//!   1981, doi:10.1093/comjnl/24.2.162.
//! - D. F. Watson, "Computing the n-dimensional Delaunay tessellation with application to
//!   Voronoi polytopes", The Computer Journal 24(2), 167-172, 1981,
//!   doi:10.1093/comjnl/24.2.167.
//! - J. R. Shewchuk, "Adaptive precision floating-point arithmetic and fast robust geometric
//!   predicates", Discrete & Computational Geometry 18, 305-363, 1997,
//!   doi:10.1007/PL00009321.
//! - N. Amenta, S. Choi, G. Rote, "Incremental constructions con BRIO", Proc. 19th ACM
//!   Symposium on Computational Geometry, 211-219, 2003, doi:10.1145/777792.777824.
//! - O. Devillers, S. Pion, M. Teillaud, "Walking in a triangulation", Int. J. Found. Comput.
//!   Sci. 13(2), 181-199, 2002 (visibility walk).

use std::collections::HashMap;

use robust::{Coord, Coord3D, insphere, orient2d, orient3d};
use thiserror::Error;

/// Index of the symbolic infinite vertex in a tetrahedron's vertex list.
const INFINITE: u32 = u32::MAX;

/// Largest accepted coordinate magnitude: `insphere` forms degree-5 products, which must not
/// overflow for the predicates to stay exact.
pub const MAX_COORDINATE: f64 = 1e50;

/// Fixed seed of the insertion-order shuffle: results are deterministic.
const ORDER_SEED: u64 = 0x5eed_0fde_1a0a_1e00;

/// Errors of the 3-D triangulation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum Delaunay3Error {
    /// No points were given. Give at least one point (four non-co-planar for a volume).
    #[error("no points to triangulate")]
    Empty,
    /// A coordinate is NaN, infinite, or larger in magnitude than [`MAX_COORDINATE`]
    /// (exact predicates would overflow). Normalise the points first.
    #[error("point {index} has an invalid coordinate {value} (finite, |x| <= 1e50 required)")]
    InvalidCoordinate {
        /// Index of the offending point in the input.
        index: usize,
        /// The offending coordinate value.
        value: f64,
    },
    /// More points than the 32-bit vertex indices can address.
    #[error("{count} points exceed the supported maximum of 2^31")]
    TooManyPoints {
        /// Number of points given.
        count: usize,
    },
    /// All (distinct) points lie in an affine subspace of `dimension` < 3 (a plane, a line or
    /// a single point): there is no tetrahedron. Use a lower-dimensional rule (the key index
    /// does).
    #[error("all points lie in an affine subspace of dimension {dimension}: no tetrahedron")]
    Degenerate {
        /// Dimension of the points' affine hull: 0, 1 or 2.
        dimension: usize,
    },
    /// The insertion of a point could not produce a valid cavity even after repair. This
    /// indicates a defect in this module; please report the input.
    #[error("internal error inserting point {index}: {reason}")]
    Internal {
        /// Index of the point (in the input) being inserted.
        index: usize,
        /// What went wrong.
        reason: &'static str,
    },
}

/// A tetrahedron: four vertex indices (or [`INFINITE`]) and, for each `i`, the neighbour
/// across the face opposite vertex `i`.
///
/// Orientation convention: a finite tetrahedron has `orient3d(v0, v1, v2, v3) > 0`. For an
/// infinite one with the infinite vertex at `k`, replacing it by any point strictly outside the
/// hull beyond its facet gives a positive `orient3d`. So for every tetrahedron and face `i`
/// whose other three vertices are finite, "`orient3d` with vertex `i` replaced by `p`" is
/// positive iff `p` is on the same side of face `i` as vertex `i` (or the infinite side).
#[derive(Debug, Clone, Copy)]
struct Tet {
    v: [u32; 4],
    n: [u32; 4],
}

impl Tet {
    fn infinite_position(&self) -> Option<usize> {
        self.v.iter().position(|&v| v == INFINITE)
    }
}

/// Where a query point lies relative to a [`Tetrahedralization`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum PointLocation {
    /// In the closed tetrahedron `vertices` (indices into [`Tetrahedralization::vertices`]),
    /// with barycentric `weights` (non-negative, summing to 1; a point on a face has a zero
    /// weight).
    Inside {
        /// The tetrahedron's vertices, positively oriented.
        vertices: [usize; 4],
        /// Barycentric coordinates of the query, in the order of `vertices`.
        weights: [f64; 4],
    },
    /// Strictly outside the convex hull.
    OutsideHull,
}

/// A 3-D Delaunay tetrahedralization of a point set (see the module documentation).
///
/// Immutable once built; `Send + Sync`; [`Tetrahedralization::locate`] takes `&self` and is
/// deterministic (its walk starts from a fixed tetrahedron chosen by the query's position).
#[derive(Debug, Clone)]
pub struct Tetrahedralization {
    vertices: Vec<[f64; 3]>,
    input_to_vertex: Vec<usize>,
    tets: Vec<Tet>,
    repairs: usize,
    /// Bounding box of the vertices, and a coarse grid of walk start tetrahedra over it.
    bbox_min: [f64; 3],
    bbox_max: [f64; 3],
    start_grid_n: usize,
    start_grid: Vec<u32>,
}

fn c3(p: &[f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

fn orient(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> f64 {
    orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Whether three points are exactly co-linear: all three coordinate-plane projections of the
/// cross product `(b - a) x (c - a)` vanish, decided by exact `orient2d`.
pub(crate) fn collinear(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3]) -> bool {
    let proj = |p: &[f64; 3], i: usize, j: usize| Coord { x: p[i], y: p[j] };
    [(0, 1), (1, 2), (2, 0)]
        .iter()
        .all(|&(i, j)| orient2d(proj(a, i, j), proj(b, i, j), proj(c, i, j)) == 0.0)
}

/// Dimension of the affine hull of `points` (0 to 3, exact) and the indices of up to four
/// points spanning it, searched in the given order. `None` for an empty set.
pub(crate) fn affine_hull(points: &[[f64; 3]], order: &[usize]) -> Option<(usize, Vec<usize>)> {
    let &a = order.first()?;
    let Some(&b) = order.iter().find(|&&i| points[i] != points[a]) else {
        return Some((0, vec![a]));
    };
    let Some(&c) = order
        .iter()
        .find(|&&i| !collinear(&points[a], &points[b], &points[i]))
    else {
        return Some((1, vec![a, b]));
    };
    let Some(&d) = order
        .iter()
        .find(|&&i| orient(&points[a], &points[b], &points[c], &points[i]) != 0.0)
    else {
        return Some((2, vec![a, b, c]));
    };
    Some((3, vec![a, b, c, d]))
}

/// SplitMix64 step (Steele, Lea & Flood 2014): a tiny deterministic generator for the shuffle.
fn splitmix64(state: &mut u64) -> u64 {
    *state = state.wrapping_add(0x9e37_79b9_7f4a_7c15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
    z ^ (z >> 31)
}

/// Morton (Z-order) code of a point quantised to 2^10 cells per axis of the bounding box.
fn morton_code(p: &[f64; 3], lo: &[f64; 3], hi: &[f64; 3]) -> u32 {
    let mut code = 0u32;
    let q: Vec<u32> = (0..3)
        .map(|k| {
            let range = hi[k] - lo[k];
            if range > 0.0 {
                (((p[k] - lo[k]) / range) * 1023.0).clamp(0.0, 1023.0) as u32
            } else {
                0
            }
        })
        .collect();
    for bit in (0..10).rev() {
        for qk in &q {
            code = (code << 1) | ((qk >> bit) & 1);
        }
    }
    code
}

/// BRIO insertion order (Amenta, Choi & Rote 2003): seeded shuffle, rounds of doubling size,
/// each round sorted along the Morton curve.
fn insertion_order(points: &[[f64; 3]]) -> Vec<usize> {
    let n = points.len();
    let mut order: Vec<usize> = (0..n).collect();
    let mut state = ORDER_SEED;
    for i in (1..n).rev() {
        let j = (splitmix64(&mut state) % (i as u64 + 1)) as usize;
        order.swap(i, j);
    }
    let mut lo = [f64::INFINITY; 3];
    let mut hi = [f64::NEG_INFINITY; 3];
    for p in points {
        for k in 0..3 {
            lo[k] = lo[k].min(p[k]);
            hi[k] = hi[k].max(p[k]);
        }
    }
    let codes: Vec<u32> = points.iter().map(|p| morton_code(p, &lo, &hi)).collect();
    let mut end = n;
    while end > 0 {
        let start = if end <= 64 { 0 } else { end / 2 };
        order[start..end].sort_by_key(|&i| (codes[i], i));
        end = start;
    }
    order
}

/// Open-addressing table pairing the new tetrahedra's faces around the inserted point by
/// their edge: each edge of the cavity boundary is met exactly twice. Entries of earlier
/// insertions are invalidated by a stamp, not cleared. Slots by Fibonacci hashing (the
/// golden-ratio multiplier, Knuth, *The Art of Computer Programming* vol. 3, 2nd ed., 1998,
/// Sect. 6.4) with linear probing.
#[derive(Default)]
struct EdgeTable {
    /// Per slot: the stamp of the insertion that wrote it, the edge, and the waiting face
    /// (`u32::MAX` once paired).
    slots: Vec<(u32, u64, u32, usize)>,
    stamp: u32,
    bits: u32,
}

impl EdgeTable {
    /// Prepares the table for `entries` faces (load at most one half).
    fn start(&mut self, entries: usize) {
        let bits = (2 * entries).max(16).next_power_of_two().trailing_zeros();
        if bits > self.bits || self.stamp == u32::MAX {
            self.bits = bits.max(self.bits);
            self.slots = vec![(0, 0, 0, 0); 1 << self.bits];
            self.stamp = 0;
        }
        self.stamp += 1;
    }

    /// Registers face `m` of tetrahedron `t` on `edge`; returns the face waiting on the
    /// same edge (which is then paired), or `None` if `t`'s face now waits.
    fn pair(&mut self, edge: u64, t: u32, m: usize) -> Option<(u32, usize)> {
        let mask = (1usize << self.bits) - 1;
        let mut h = (edge.wrapping_mul(0x9e37_79b9_7f4a_7c15) >> (64 - self.bits)) as usize;
        loop {
            let slot = &mut self.slots[h];
            if slot.0 != self.stamp {
                *slot = (self.stamp, edge, t, m);
                return None;
            }
            if slot.1 == edge && slot.2 != u32::MAX {
                let waiting = (slot.2, slot.3);
                slot.2 = u32::MAX;
                return Some(waiting);
            }
            h = (h + 1) & mask;
        }
    }
}

/// Scratch state of the incremental construction.
struct Builder<'a> {
    pts: &'a [[f64; 3]],
    tets: Vec<Tet>,
    alive: Vec<bool>,
    free: Vec<u32>,
    tested: Vec<u32>,
    cavity_mark: Vec<u32>,
    stamp: u32,
    last: u32,
    rng: u64,
    repairs: usize,
    // Reused buffers.
    stack: Vec<u32>,
    cavity: Vec<u32>,
    boundary: Vec<([u32; 4], usize, u32, usize)>,
    edges: EdgeTable,
    created: Vec<u32>,
}

impl<'a> Builder<'a> {
    fn p(&self, v: u32) -> &[f64; 3] {
        &self.pts[v as usize]
    }

    /// `orient3d` of tetrahedron `t` with vertex `i` replaced by `q`; the other three vertices
    /// must be finite.
    fn orient_replaced(&self, t: &Tet, i: usize, q: &[f64; 3]) -> f64 {
        let mut c = [q; 4];
        for (k, ck) in c.iter_mut().enumerate() {
            if k != i {
                *ck = self.p(t.v[k]);
            }
        }
        orient(c[0], c[1], c[2], c[3])
    }

    fn alloc(&mut self, t: Tet) -> u32 {
        if let Some(id) = self.free.pop() {
            self.tets[id as usize] = t;
            self.alive[id as usize] = true;
            id
        } else {
            self.tets.push(t);
            self.alive.push(true);
            self.tested.push(0);
            self.cavity_mark.push(0);
            (self.tets.len() - 1) as u32
        }
    }

    /// Builds the first tetrahedron and its four infinite neighbours.
    fn init(&mut self, simplex: [usize; 4]) {
        let [a, b, mut c, mut d] = simplex.map(|i| i as u32);
        if orient(self.p(a), self.p(b), self.p(c), self.p(d)) < 0.0 {
            std::mem::swap(&mut c, &mut d);
        }
        let finite = [a, b, c, d];
        let mut all = vec![finite];
        for i in 0..4 {
            let mut v = finite;
            v[i] = INFINITE;
            // Flip the orientation: the infinite tetrahedron lies on the other side of face i.
            v.swap((i + 1) % 4, (i + 2) % 4);
            all.push(v);
        }
        let mut faces: HashMap<[u32; 3], (u32, usize)> = HashMap::new();
        for (t, v) in all.iter().enumerate() {
            let id = self.alloc(Tet {
                v: *v,
                n: [INFINITE; 4],
            });
            debug_assert_eq!(id as usize, t);
            for i in 0..4 {
                let mut key = [0u32; 3];
                let mut m = 0;
                for (k, &vk) in v.iter().enumerate() {
                    if k != i {
                        key[m] = vk;
                        m += 1;
                    }
                }
                key.sort_unstable();
                if let Some((other, j)) = faces.remove(&key) {
                    self.tets[id as usize].n[i] = other;
                    self.tets[other as usize].n[j] = id;
                } else {
                    faces.insert(key, (id, i));
                }
            }
        }
        self.last = 0;
    }

    /// Whether point `q` lies inside the open circumcircle of the (finite, non-co-linear)
    /// triangle `abc`, `q` being exactly co-planar with it. Exact: the sphere through `a, b, c`
    /// and any point `s` off their plane meets the plane in that circle, so the test is an
    /// `insphere` with a lifted fourth point.
    fn coplanar_in_circle(&self, a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], q: &[f64; 3]) -> bool {
        for k in 0..3 {
            for step in [1.0, -1.0, 2.0] {
                let mut s = *a;
                s[k] += step;
                let o = orient(a, b, c, &s);
                if o > 0.0 {
                    return insphere(c3(a), c3(b), c3(c), c3(&s), c3(q)) > 0.0;
                } else if o < 0.0 {
                    return insphere(c3(b), c3(a), c3(c), c3(&s), c3(q)) > 0.0;
                }
            }
        }
        false
    }

    fn in_conflict(&self, t: u32, q: &[f64; 3]) -> bool {
        let tet = &self.tets[t as usize];
        match tet.infinite_position() {
            None => {
                let [a, b, c, d] = tet.v.map(|v| c3(self.p(v)));
                insphere(a, b, c, d, c3(q)) > 0.0
            }
            Some(k) => {
                let o = self.orient_replaced(tet, k, q);
                if o > 0.0 {
                    true
                } else if o < 0.0 {
                    false
                } else {
                    let f: Vec<&[f64; 3]> = (0..4)
                        .filter(|&i| i != k)
                        .map(|i| self.p(tet.v[i]))
                        .collect();
                    self.coplanar_in_circle(f[0], f[1], f[2], q)
                }
            }
        }
    }

    /// Visibility walk from `self.last` towards `q`: returns a finite tetrahedron whose
    /// closure contains `q`, or an infinite tetrahedron whose facet `q` lies strictly beyond.
    fn walk(&mut self, q: &[f64; 3]) -> u32 {
        let mut t = self.last;
        if let Some(k) = self.tets[t as usize].infinite_position() {
            t = self.tets[t as usize].n[k];
        }
        let limit = 4 * self.tets.len() + 64;
        for _ in 0..limit {
            let tet = self.tets[t as usize];
            let offset = (splitmix64(&mut self.rng) & 3) as usize;
            let mut next = None;
            for f0 in 0..4 {
                let f = (f0 + offset) & 3;
                if self.orient_replaced(&tet, f, q) < 0.0 {
                    next = Some(tet.n[f]);
                    break;
                }
            }
            match next {
                None => return t,
                Some(nt) => {
                    if self.tets[nt as usize].infinite_position().is_some() {
                        return nt;
                    }
                    t = nt;
                }
            }
        }
        self.brute_force_conflict(q).unwrap_or(t)
    }

    /// Fallback of the walk: any live tetrahedron in conflict with `q`.
    fn brute_force_conflict(&self, q: &[f64; 3]) -> Option<u32> {
        (0..self.tets.len() as u32).find(|&t| self.alive[t as usize] && self.in_conflict(t, q))
    }

    /// Inserts vertex `vq` (not a duplicate of an existing vertex).
    fn insert(&mut self, vq: u32) -> Result<(), Delaunay3Error> {
        let q = *self.p(vq);
        let mut start = self.walk(&q);
        if !self.in_conflict(start, &q) {
            start = self
                .brute_force_conflict(&q)
                .ok_or(Delaunay3Error::Internal {
                    index: vq as usize,
                    reason: "no tetrahedron in conflict with the point",
                })?;
        }
        self.stamp += 1;
        let stamp = self.stamp;
        self.cavity.clear();
        self.stack.clear();
        self.stack.push(start);
        self.tested[start as usize] = stamp;
        self.cavity_mark[start as usize] = stamp;
        while let Some(t) = self.stack.pop() {
            self.cavity.push(t);
            for i in 0..4 {
                let nb = self.tets[t as usize].n[i];
                if self.tested[nb as usize] != stamp {
                    self.tested[nb as usize] = stamp;
                    if self.in_conflict(nb, &q) {
                        self.cavity_mark[nb as usize] = stamp;
                        self.stack.push(nb);
                    }
                }
            }
        }

        // Boundary faces, with the visibility check (and repair) for the finite new tets.
        let mut rounds = 0;
        loop {
            self.boundary.clear();
            let mut grow = None;
            'faces: for ci in 0..self.cavity.len() {
                let t = self.cavity[ci];
                let tet = self.tets[t as usize];
                for i in 0..4 {
                    let o = tet.n[i];
                    if self.cavity_mark[o as usize] == stamp {
                        continue;
                    }
                    let mut nv = tet.v;
                    nv[i] = vq;
                    if !nv.contains(&INFINITE) {
                        let [a, b, c, d] = nv.map(|v| *self.p(v));
                        if orient(&a, &b, &c, &d) <= 0.0 {
                            grow = Some(o);
                            break 'faces;
                        }
                    }
                    let j = self.tets[o as usize].n.iter().position(|&x| x == t).ok_or(
                        Delaunay3Error::Internal {
                            index: vq as usize,
                            reason: "neighbour links are not symmetric",
                        },
                    )?;
                    self.boundary.push((nv, i, o, j));
                }
            }
            match grow {
                None => break,
                Some(o) => {
                    rounds += 1;
                    self.repairs += 1;
                    if rounds > 64 {
                        return Err(Delaunay3Error::Internal {
                            index: vq as usize,
                            reason: "cavity not star-shaped after repair",
                        });
                    }
                    self.cavity_mark[o as usize] = stamp;
                    self.tested[o as usize] = stamp;
                    self.cavity.push(o);
                }
            }
        }

        if self.boundary.is_empty() {
            return Err(Delaunay3Error::Internal {
                index: vq as usize,
                reason: "empty cavity boundary",
            });
        }
        for ci in 0..self.cavity.len() {
            let t = self.cavity[ci];
            self.alive[t as usize] = false;
            self.free.push(t);
        }
        // Links between the new tetrahedra: face m (m != i) of a new tetrahedron holds q and
        // the two boundary vertices at the positions other than i and m; each such edge is
        // shared by exactly two new faces, paired through a hash table keyed by the edge.
        self.edges.start(3 * self.boundary.len());
        self.created.clear();
        let mut open = 0usize;
        for bi in 0..self.boundary.len() {
            let (nv, i, o, j) = self.boundary[bi];
            let mut n = [INFINITE; 4];
            n[i] = o;
            let id = self.alloc(Tet { v: nv, n });
            self.tets[o as usize].n[j] = id;
            self.created.push(id);
            for m in 0..4 {
                if m == i {
                    continue;
                }
                let mut pair = [0u32; 2];
                let mut c = 0;
                for (k, &vk) in nv.iter().enumerate() {
                    if k != i && k != m {
                        pair[c] = vk;
                        c += 1;
                    }
                }
                let edge =
                    (u64::from(pair[0].min(pair[1])) << 32) | u64::from(pair[0].max(pair[1]));
                match self.edges.pair(edge, id, m) {
                    Some((other, om)) => {
                        self.tets[id as usize].n[m] = other;
                        self.tets[other as usize].n[om] = id;
                        open -= 1;
                    }
                    None => open += 1,
                }
            }
        }
        if open != 0 {
            return Err(Delaunay3Error::Internal {
                index: vq as usize,
                reason: "cavity boundary is not a closed surface",
            });
        }
        self.last = self
            .created
            .iter()
            .copied()
            .find(|&t| !self.tets[t as usize].v.contains(&INFINITE))
            .unwrap_or(self.created[0]); // non-empty: one new tet per boundary face
        Ok(())
    }
}

impl Tetrahedralization {
    /// Triangulates `points` (any number ≥ 4 with a non-co-planar subset; duplicates are
    /// merged, see [`Tetrahedralization::input_to_vertex`]).
    ///
    /// Errors: [`Delaunay3Error::Empty`], [`Delaunay3Error::InvalidCoordinate`],
    /// [`Delaunay3Error::TooManyPoints`], [`Delaunay3Error::Degenerate`] when all points are
    /// co-planar, co-linear or equal, [`Delaunay3Error::Internal`] never expected.
    pub fn new(points: &[[f64; 3]]) -> Result<Tetrahedralization, Delaunay3Error> {
        let (vertices, input_to_vertex) = merge_duplicates(points)?;
        let order = insertion_order(&vertices);
        let (dimension, simplex) = affine_hull(&vertices, &order).ok_or(Delaunay3Error::Empty)?;
        if dimension < 3 {
            return Err(Delaunay3Error::Degenerate { dimension });
        }
        let mut b = Builder {
            pts: &vertices,
            tets: Vec::with_capacity(8 * vertices.len()),
            alive: Vec::new(),
            free: Vec::new(),
            tested: Vec::new(),
            cavity_mark: Vec::new(),
            stamp: 0,
            last: 0,
            rng: ORDER_SEED ^ 0xa5a5,
            repairs: 0,
            stack: Vec::new(),
            cavity: Vec::new(),
            boundary: Vec::new(),
            edges: EdgeTable::default(),
            created: Vec::new(),
        };
        b.init([simplex[0], simplex[1], simplex[2], simplex[3]]);
        for &v in &order {
            if !simplex.contains(&v) {
                b.insert(v as u32)?;
            }
        }
        // Compact: drop dead slots and renumber the links.
        let mut new_id = vec![INFINITE; b.tets.len()];
        let mut tets = Vec::with_capacity(b.tets.len());
        for (t, tet) in b.tets.iter().enumerate() {
            if b.alive[t] {
                new_id[t] = tets.len() as u32;
                tets.push(*tet);
            }
        }
        for tet in &mut tets {
            for n in &mut tet.n {
                *n = new_id[*n as usize];
            }
        }
        let repairs = b.repairs;
        let mut bbox_min = [f64::INFINITY; 3];
        let mut bbox_max = [f64::NEG_INFINITY; 3];
        for p in &vertices {
            for k in 0..3 {
                bbox_min[k] = bbox_min[k].min(p[k]);
                bbox_max[k] = bbox_max[k].max(p[k]);
            }
        }
        let mut t = Tetrahedralization {
            vertices,
            input_to_vertex,
            tets,
            repairs,
            bbox_min,
            bbox_max,
            start_grid_n: 0,
            start_grid: Vec::new(),
        };
        t.build_start_grid();
        Ok(t)
    }

    /// Fills the coarse grid of walk starts: each cell keeps a finite tetrahedron near its
    /// centre, so that a query's walk is short and depends only on the query.
    fn build_start_grid(&mut self) {
        let finite = self.tetrahedra().count();
        let n = ((finite as f64 / 16.0).cbrt().floor() as usize).clamp(1, 16);
        let mut grid = Vec::with_capacity(n * n * n);
        let mut start = self.first_finite();
        for cell in 0..n * n * n {
            let idx = [cell % n, (cell / n) % n, cell / (n * n)];
            let mut c = [0.0; 3];
            for k in 0..3 {
                let f = (idx[k] as f64 + 0.5) / n as f64;
                c[k] = self.bbox_min[k] + f * (self.bbox_max[k] - self.bbox_min[k]);
            }
            let (t, _) = self.walk_from(start, &c);
            let t = self.finite_near(t);
            grid.push(t);
            start = t;
        }
        self.start_grid_n = n;
        self.start_grid = grid;
    }

    fn first_finite(&self) -> u32 {
        self.tets
            .iter()
            .position(|t| t.infinite_position().is_none())
            .unwrap_or(0) as u32
    }

    /// A finite tetrahedron at or next to `t`.
    fn finite_near(&self, t: u32) -> u32 {
        match self.tets[t as usize].infinite_position() {
            Some(k) => self.tets[t as usize].n[k],
            None => t,
        }
    }

    fn p(&self, v: u32) -> &[f64; 3] {
        &self.vertices[v as usize]
    }

    fn orient_replaced(&self, t: &Tet, i: usize, q: &[f64; 3]) -> f64 {
        let mut c = [q; 4];
        for (k, ck) in c.iter_mut().enumerate() {
            if k != i {
                *ck = self.p(t.v[k]);
            }
        }
        orient(c[0], c[1], c[2], c[3])
    }

    /// Deterministic visibility walk: returns the tetrahedron reached and whether it is finite
    /// (the query lies in its closure) or infinite (the query is strictly beyond its facet).
    fn walk_from(&self, start: u32, q: &[f64; 3]) -> (u32, bool) {
        let mut t = self.finite_near(start);
        let limit = 4 * self.tets.len() + 64;
        for step in 0..limit {
            let tet = &self.tets[t as usize];
            // Rotating the first face tried avoids the (non-Delaunay) cycling of a fixed order.
            let offset = step & 3;
            let mut next = None;
            for f0 in 0..4 {
                let f = (f0 + offset) & 3;
                if self.orient_replaced(tet, f, q) < 0.0 {
                    next = Some(tet.n[f]);
                    break;
                }
            }
            match next {
                None => return (t, true),
                Some(nt) => {
                    if self.tets[nt as usize].infinite_position().is_some() {
                        return (nt, false);
                    }
                    t = nt;
                }
            }
        }
        // Safety net, never expected for a Delaunay triangulation: exhaustive search.
        for (i, tet) in self.tets.iter().enumerate() {
            if tet.infinite_position().is_none()
                && (0..4).all(|f| self.orient_replaced(tet, f, q) >= 0.0)
            {
                return (i as u32, true);
            }
        }
        (t, false)
    }

    fn start_for(&self, q: &[f64; 3]) -> u32 {
        let n = self.start_grid_n;
        let mut cell = [0usize; 3];
        for k in 0..3 {
            let range = self.bbox_max[k] - self.bbox_min[k];
            let f = if range > 0.0 {
                (q[k] - self.bbox_min[k]) / range
            } else {
                0.5
            };
            cell[k] = ((f * n as f64).floor().max(0.0) as usize).min(n - 1);
        }
        self.start_grid[cell[0] + n * (cell[1] + n * cell[2])]
    }

    /// Locates `q`: the enclosing tetrahedron with barycentric weights, or outside the hull.
    ///
    /// The inside/outside decision is exact (`orient3d`); the weights are
    /// `λ_i = V_i / V` with `V` the tetrahedron's signed volume and `V_i` that with vertex `i`
    /// replaced by `q` (the standard barycentric coordinates), negative rounding residues
    /// clamped to 0 and the four renormalised to sum 1. A non-finite `q` is reported as
    /// outside the hull.
    pub fn locate(&self, q: [f64; 3]) -> PointLocation {
        if q.iter().any(|x| !x.is_finite() || x.abs() > MAX_COORDINATE) {
            return PointLocation::OutsideHull;
        }
        let (t, inside) = self.walk_from(self.start_for(&q), &q);
        if !inside {
            return PointLocation::OutsideHull;
        }
        let tet = &self.tets[t as usize];
        let [a, b, c, d] = tet.v.map(|v| self.p(v));
        let volume = orient(a, b, c, d);
        let mut w = [0.0; 4];
        for (i, wi) in w.iter_mut().enumerate() {
            *wi = (self.orient_replaced(tet, i, &q) / volume).max(0.0);
        }
        let sum: f64 = w.iter().sum();
        for wi in &mut w {
            *wi /= sum;
        }
        PointLocation::Inside {
            vertices: tet.v.map(|v| v as usize),
            weights: w,
        }
    }

    /// The distinct vertices, in first-appearance order of the input.
    pub fn vertices(&self) -> &[[f64; 3]] {
        &self.vertices
    }

    /// For each input point, the index of its vertex in [`Tetrahedralization::vertices`]
    /// (exact duplicates share one vertex; `-0.0` and `0.0` are the same coordinate).
    pub fn input_to_vertex(&self) -> &[usize] {
        &self.input_to_vertex
    }

    /// The finite tetrahedra, as vertex indices with `orient3d(v0, v1, v2, v3) > 0`.
    pub fn tetrahedra(&self) -> impl Iterator<Item = [usize; 4]> + '_ {
        self.tets
            .iter()
            .filter(|t| t.infinite_position().is_none())
            .map(|t| t.v.map(|v| v as usize))
    }

    /// The hull facets, as vertex triples counter-clockwise seen from outside (an interior
    /// point `d` gives `orient3d(a, b, c, d) > 0`).
    pub fn hull_facets(&self) -> Vec<[usize; 3]> {
        let mut out = Vec::new();
        for t in &self.tets {
            if let Some(k) = t.infinite_position() {
                let mut f = [0usize; 3];
                let mut m = 0;
                for (i, &v) in t.v.iter().enumerate() {
                    if i != k {
                        f[m] = v as usize;
                        m += 1;
                    }
                }
                // orient3d(f, X) = (-1)^(3-k) * orient3d(t with X at k); the latter is positive
                // for X outside, and we want orient3d(f, outside) < 0.
                if (3 - k) % 2 == 0 {
                    f.swap(0, 1);
                }
                out.push(f);
            }
        }
        out
    }

    /// Volume of the tetrahedron with the given vertices (`orient3d / 6`).
    pub fn volume(&self, tet: [usize; 4]) -> f64 {
        let [a, b, c, d] = tet.map(|v| &self.vertices[v]);
        orient(a, b, c, d) / 6.0
    }

    /// How many times an insertion cavity had to be repaired because a boundary face was not
    /// visible from the new point (0 for every input tried; see the module documentation).
    pub fn repairs(&self) -> usize {
        self.repairs
    }
}

/// Merges exact duplicates (bitwise equal after mapping `-0.0` to `0.0`), validating the
/// coordinates. Returns the distinct vertices and the input-to-vertex map.
fn merge_duplicates(points: &[[f64; 3]]) -> Result<(Vec<[f64; 3]>, Vec<usize>), Delaunay3Error> {
    if points.is_empty() {
        return Err(Delaunay3Error::Empty);
    }
    if points.len() > (1usize << 31) {
        return Err(Delaunay3Error::TooManyPoints {
            count: points.len(),
        });
    }
    let mut map: HashMap<[u64; 3], usize> = HashMap::with_capacity(points.len());
    let mut vertices = Vec::with_capacity(points.len());
    let mut input_to_vertex = Vec::with_capacity(points.len());
    for (index, p) in points.iter().enumerate() {
        for &value in p {
            if !value.is_finite() || value.abs() > MAX_COORDINATE {
                return Err(Delaunay3Error::InvalidCoordinate { index, value });
            }
        }
        let canon = p.map(|x| x + 0.0);
        let key = canon.map(f64::to_bits);
        let v = *map.entry(key).or_insert_with(|| {
            vertices.push(canon);
            vertices.len() - 1
        });
        input_to_vertex.push(v);
    }
    Ok((vertices, input_to_vertex))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn single_tetrahedron_and_outside() {
        let pts = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [0.0, 0.0, 1.0],
        ];
        let t = Tetrahedralization::new(&pts).unwrap();
        assert_eq!(t.tetrahedra().count(), 1);
        assert_eq!(t.hull_facets().len(), 4);
        assert!((t.tetrahedra().map(|x| t.volume(x)).sum::<f64>() - 1.0 / 6.0).abs() < 1e-15);
        assert_eq!(t.locate([1.0, 1.0, 1.0]), PointLocation::OutsideHull);
    }

    #[test]
    fn degenerate_sets_report_their_dimension() {
        let plane = [
            [0.0, 0.0, 0.0],
            [1.0, 0.0, 0.0],
            [0.0, 1.0, 0.0],
            [1.0, 1.0, 0.0],
        ];
        assert_eq!(
            Tetrahedralization::new(&plane).unwrap_err(),
            Delaunay3Error::Degenerate { dimension: 2 }
        );
        let line = [[0.0, 0.0, 0.0], [1.0, 1.0, 1.0], [2.0, 2.0, 2.0]];
        assert_eq!(
            Tetrahedralization::new(&line).unwrap_err(),
            Delaunay3Error::Degenerate { dimension: 1 }
        );
        let point = [[0.5, 0.5, 0.5], [0.5, 0.5, 0.5]];
        assert_eq!(
            Tetrahedralization::new(&point).unwrap_err(),
            Delaunay3Error::Degenerate { dimension: 0 }
        );
        assert_eq!(
            Tetrahedralization::new(&[]).unwrap_err(),
            Delaunay3Error::Empty
        );
        assert!(matches!(
            Tetrahedralization::new(&[[f64::NAN, 0.0, 0.0]]),
            Err(Delaunay3Error::InvalidCoordinate { index: 0, .. })
        ));
    }

    #[test]
    fn hull_facets_face_outwards() {
        let pts: Vec<[f64; 3]> = (0..27)
            .map(|i| [(i % 3) as f64, ((i / 3) % 3) as f64, (i / 9) as f64])
            .collect();
        let t = Tetrahedralization::new(&pts).unwrap();
        let centre = [1.0, 1.0, 1.0];
        for [a, b, c] in t.hull_facets() {
            let v = t.vertices();
            assert!(orient(&v[a], &v[b], &v[c], &centre) > 0.0);
        }
    }
}
