//! Independent checkers for a tetrahedralization (they use only the public output and the
//! exact predicates, never the construction's internals).

use std::collections::HashSet;

use hemiprint::interpolation::Tetrahedralization;
use robust::{Coord, Coord3D, insphere, orient2d, orient3d};

fn c3(p: &[f64; 3]) -> Coord3D<f64> {
    Coord3D {
        x: p[0],
        y: p[1],
        z: p[2],
    }
}

pub fn orient(a: &[f64; 3], b: &[f64; 3], c: &[f64; 3], d: &[f64; 3]) -> f64 {
    orient3d(c3(a), c3(b), c3(c), c3(d))
}

/// Structure: every input is a vertex with its own coordinates, every vertex is used by a
/// tetrahedron, every tetrahedron has positive volume, no cavity needed a repair.
pub fn check_structure(points: &[[f64; 3]], t: &Tetrahedralization) {
    assert_eq!(t.input_to_vertex().len(), points.len());
    for (i, p) in points.iter().enumerate() {
        let v = t.vertices()[t.input_to_vertex()[i]];
        assert_eq!(&v, p, "input {i} is not at its vertex");
    }
    let mut used = vec![false; t.vertices().len()];
    for tet in t.tetrahedra() {
        let [a, b, c, d] = tet.map(|v| &t.vertices()[v]);
        assert!(
            orient(a, b, c, d) > 0.0,
            "tetrahedron {tet:?} is not positive"
        );
        for v in tet {
            used[v] = true;
        }
    }
    assert!(
        used.iter().all(|&u| u),
        "a vertex belongs to no tetrahedron"
    );
    assert_eq!(t.repairs(), 0, "a cavity needed repair");
}

/// Circumcentre and squared circumradius (floating point; used only to pick candidates).
fn circumsphere(p: [&[f64; 3]; 4]) -> ([f64; 3], f64) {
    let a = p[0];
    let rows: Vec<[f64; 3]> = (1..4)
        .map(|i| [p[i][0] - a[0], p[i][1] - a[1], p[i][2] - a[2]])
        .collect();
    let rhs: Vec<f64> = rows
        .iter()
        .map(|r| 0.5 * (r[0] * r[0] + r[1] * r[1] + r[2] * r[2]))
        .collect();
    let det = |m: [[f64; 3]; 3]| {
        m[0][0] * (m[1][1] * m[2][2] - m[1][2] * m[2][1])
            - m[0][1] * (m[1][0] * m[2][2] - m[1][2] * m[2][0])
            + m[0][2] * (m[1][0] * m[2][1] - m[1][1] * m[2][0])
    };
    let m = [rows[0], rows[1], rows[2]];
    let d = det(m);
    let mut x = [0.0; 3];
    for (k, xk) in x.iter_mut().enumerate() {
        let mut mk = m;
        for r in 0..3 {
            mk[r][k] = rhs[r];
        }
        *xk = det(mk) / d;
    }
    let r2 = x[0] * x[0] + x[1] * x[1] + x[2] * x[2];
    ([a[0] + x[0], a[1] + x[1], a[2] + x[2]], r2)
}

/// Empty circumsphere: no vertex strictly inside any tetrahedron's circumsphere (exact
/// `insphere`). Candidates are the vertices within the floating-point circumradius
/// (+1e-6 relative), found by a sweep over x; `brute` checks every vertex instead.
pub fn check_delaunay(t: &Tetrahedralization, brute: bool) {
    let v = t.vertices();
    let mut by_x: Vec<usize> = (0..v.len()).collect();
    by_x.sort_by(|&a, &b| v[a][0].total_cmp(&v[b][0]));
    let xs: Vec<f64> = by_x.iter().map(|&i| v[i][0]).collect();
    for tet in t.tetrahedra() {
        let p = tet.map(|i| &v[i]);
        let candidates: Vec<usize> = if brute {
            (0..v.len()).collect()
        } else {
            let (c, r2) = circumsphere(p);
            let r = (r2 * (1.0 + 1e-6)).sqrt() + 1e-12;
            let lo = xs.partition_point(|&x| x < c[0] - r);
            let hi = xs.partition_point(|&x| x <= c[0] + r);
            by_x[lo..hi]
                .iter()
                .copied()
                .filter(|&i| {
                    let d2: f64 = (0..3).map(|k| (v[i][k] - c[k]).powi(2)).sum();
                    d2 <= r * r
                })
                .collect()
        };
        for i in candidates {
            if tet.contains(&i) {
                continue;
            }
            let s = insphere(c3(p[0]), c3(p[1]), c3(p[2]), c3(p[3]), c3(&v[i]));
            assert!(
                s <= 0.0,
                "vertex {i} lies inside the circumsphere of {tet:?}"
            );
        }
    }
}

/// Sum of the tetrahedra's volumes.
pub fn total_volume(t: &Tetrahedralization) -> f64 {
    t.tetrahedra().map(|tet| t.volume(tet)).sum()
}

/// Convex hull volume by brute force, independent of the triangulation: every plane through
/// three points with all points on one side is a supporting plane; its facet is the 2-D hull of
/// the points on it (monotone chain, exact orient2d); the volume is the sum of the pyramids
/// from the centroid. Handles co-planar and duplicate points. O(n^4): small sets only.
pub fn brute_force_hull_volume(points: &[[f64; 3]]) -> f64 {
    let mut pts: Vec<[f64; 3]> = Vec::new();
    for p in points {
        if !pts.contains(p) {
            pts.push(*p);
        }
    }
    let n = pts.len();
    let mut centroid = [0.0; 3];
    for p in &pts {
        for k in 0..3 {
            centroid[k] += p[k] / n as f64;
        }
    }
    let mut seen: HashSet<Vec<usize>> = HashSet::new();
    let mut volume = 0.0;
    for i in 0..n {
        for j in i + 1..n {
            for k in j + 1..n {
                let (a, b, c) = (&pts[i], &pts[j], &pts[k]);
                let proj = |p: &[f64; 3], x: usize, y: usize| Coord { x: p[x], y: p[y] };
                let axes = [(0, 1), (1, 2), (2, 0)]
                    .into_iter()
                    .find(|&(x, y)| orient2d(proj(a, x, y), proj(b, x, y), proj(c, x, y)) != 0.0);
                let Some((x, y)) = axes else { continue };
                let mut pos = false;
                let mut neg = false;
                let mut on = Vec::new();
                for (m, p) in pts.iter().enumerate() {
                    let s = orient(a, b, c, p);
                    if s > 0.0 {
                        pos = true;
                    } else if s < 0.0 {
                        neg = true;
                    } else {
                        on.push(m);
                    }
                }
                if pos && neg || !seen.insert(on.clone()) {
                    continue;
                }
                // 2-D hull of the co-planar points, projected onto axes (x, y).
                let mut q = on.clone();
                q.sort_by(|&u, &w| {
                    pts[u][x]
                        .total_cmp(&pts[w][x])
                        .then(pts[u][y].total_cmp(&pts[w][y]))
                });
                let turn = |o: usize, u: usize, w: usize| {
                    orient2d(
                        proj(&pts[o], x, y),
                        proj(&pts[u], x, y),
                        proj(&pts[w], x, y),
                    )
                };
                let mut hull: Vec<usize> = Vec::new();
                for pass in 0..2 {
                    let start = hull.len();
                    let seq: Vec<usize> = if pass == 0 {
                        q.clone()
                    } else {
                        q.iter().rev().copied().collect()
                    };
                    for &m in &seq {
                        while hull.len() >= start + 2
                            && turn(hull[hull.len() - 2], hull[hull.len() - 1], m) <= 0.0
                        {
                            hull.pop();
                        }
                        hull.push(m);
                    }
                    hull.pop();
                }
                for w in 1..hull.len().saturating_sub(1) {
                    let s = orient(&pts[hull[0]], &pts[hull[w]], &pts[hull[w + 1]], &centroid);
                    volume += s.abs() / 6.0;
                }
            }
        }
    }
    volume
}
