//! Nearest points on segments and triangles, with their barycentric coordinates.
//!
//! These give the projection of a query that lies outside an interpolation support onto the
//! support's boundary: the nearest point of a hull edge (2-D) or hull facet (3-D), and the
//! weights of that point in the edge's or facet's vertices.
//!
//! ```
//! use hemiprint::interpolation::nearest_point_on_triangle;
//! let (q, w) = nearest_point_on_triangle(
//!     [2.0, 0.25, 0.25],
//!     [[1.0, 0.0, 0.0], [1.0, 1.0, 0.0], [1.0, 0.0, 1.0]],
//! );
//! assert_eq!(q, [1.0, 0.25, 0.25]);
//! assert!((w[0] - 0.5).abs() < 1e-15 && (w[1] - 0.25).abs() < 1e-15);
//! ```
//!
//! Reference: C. Ericson, *Real-Time Collision Detection*, Morgan Kaufmann 2005, §5.1.2
//! (closest point on a segment) and §5.1.5 (closest point on a triangle, by Voronoi regions).

fn sub(a: [f64; 3], b: [f64; 3]) -> [f64; 3] {
    [a[0] - b[0], a[1] - b[1], a[2] - b[2]]
}

fn dot(a: [f64; 3], b: [f64; 3]) -> f64 {
    a[0] * b[0] + a[1] * b[1] + a[2] * b[2]
}

/// Euclidean distance between two 3-D points.
pub fn distance(a: [f64; 3], b: [f64; 3]) -> f64 {
    let d = sub(a, b);
    dot(d, d).sqrt()
}

/// Nearest point to `p` on the segment `[a, b]` and its weights `(1 - t, t)` on `a` and `b`
/// (Ericson 2005, §5.1.2). A degenerate segment gives `a` with weights `(1, 0)`.
pub fn nearest_point_on_segment(p: [f64; 3], a: [f64; 3], b: [f64; 3]) -> ([f64; 3], [f64; 2]) {
    let ab = sub(b, a);
    let len2 = dot(ab, ab);
    if len2 <= 0.0 {
        return (a, [1.0, 0.0]);
    }
    let t = (dot(sub(p, a), ab) / len2).clamp(0.0, 1.0);
    let q = [a[0] + t * ab[0], a[1] + t * ab[1], a[2] + t * ab[2]];
    (q, [1.0 - t, t])
}

/// Nearest point to `p` on the closed triangle `abc` and its barycentric weights on
/// `(a, b, c)`, non-negative and summing to 1 (Ericson 2005, §5.1.5, `ClosestPtPointTriangle`:
/// the Voronoi region of the query among the triangle's vertices, edges and face decides).
pub fn nearest_point_on_triangle(p: [f64; 3], tri: [[f64; 3]; 3]) -> ([f64; 3], [f64; 3]) {
    let [a, b, c] = tri;
    let ab = sub(b, a);
    let ac = sub(c, a);
    let ap = sub(p, a);
    let d1 = dot(ab, ap);
    let d2 = dot(ac, ap);
    if d1 <= 0.0 && d2 <= 0.0 {
        return (a, [1.0, 0.0, 0.0]);
    }
    let bp = sub(p, b);
    let d3 = dot(ab, bp);
    let d4 = dot(ac, bp);
    if d3 >= 0.0 && d4 <= d3 {
        return (b, [0.0, 1.0, 0.0]);
    }
    let vc = d1 * d4 - d3 * d2;
    if vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0 {
        let v = d1 / (d1 - d3);
        return (
            [a[0] + v * ab[0], a[1] + v * ab[1], a[2] + v * ab[2]],
            [1.0 - v, v, 0.0],
        );
    }
    let cp = sub(p, c);
    let d5 = dot(ab, cp);
    let d6 = dot(ac, cp);
    if d6 >= 0.0 && d5 <= d6 {
        return (c, [0.0, 0.0, 1.0]);
    }
    let vb = d5 * d2 - d1 * d6;
    if vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0 {
        let w = d2 / (d2 - d6);
        return (
            [a[0] + w * ac[0], a[1] + w * ac[1], a[2] + w * ac[2]],
            [1.0 - w, 0.0, w],
        );
    }
    let va = d3 * d6 - d5 * d4;
    if va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0 {
        let w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
        let bc = sub(c, b);
        return (
            [b[0] + w * bc[0], b[1] + w * bc[1], b[2] + w * bc[2]],
            [0.0, 1.0 - w, w],
        );
    }
    let denom = va + vb + vc;
    if denom <= 0.0 || denom.is_nan() {
        // Degenerate (zero-area) triangle: the nearest of its three edges.
        let candidates = [
            (nearest_point_on_segment(p, a, b), [0usize, 1]),
            (nearest_point_on_segment(p, b, c), [1, 2]),
            (nearest_point_on_segment(p, a, c), [0, 2]),
        ];
        let mut best = ([0.0; 3], [1.0, 0.0, 0.0]);
        let mut best_d = f64::INFINITY;
        for ((q, w2), [i, j]) in candidates {
            let d = distance(p, q);
            if d < best_d {
                best_d = d;
                let mut w = [0.0; 3];
                w[i] = w2[0];
                w[j] = w2[1];
                best = (q, w);
            }
        }
        return best;
    }
    let v = vb / denom;
    let w = vc / denom;
    let u = 1.0 - v - w;
    (
        [
            a[0] + ab[0] * v + ac[0] * w,
            a[1] + ab[1] * v + ac[1] * w,
            a[2] + ab[2] * v + ac[2] * w,
        ],
        [u, v, w],
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    const T: [[f64; 3]; 3] = [[0.0, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]];

    #[test]
    fn regions_of_a_right_triangle() {
        // Above the face: straight down.
        let (q, w) = nearest_point_on_triangle([0.25, 0.25, 3.0], T);
        assert_eq!(q, [0.25, 0.25, 0.0]);
        assert!((w[0] - 0.5).abs() < 1e-15);
        // Beyond vertex b.
        assert_eq!(
            nearest_point_on_triangle([2.0, -1.0, 1.0], T).1,
            [0.0, 1.0, 0.0]
        );
        // Beyond the hypotenuse: its midpoint.
        let (q, w) = nearest_point_on_triangle([1.0, 1.0, 0.0], T);
        assert!((q[0] - 0.5).abs() < 1e-15 && (q[1] - 0.5).abs() < 1e-15);
        assert!((w[1] - 0.5).abs() < 1e-15 && (w[2] - 0.5).abs() < 1e-15);
        // Beyond edge ab.
        let (q, _) = nearest_point_on_triangle([0.3, -2.0, 0.0], T);
        assert_eq!(q, [0.3, 0.0, 0.0]);
    }

    #[test]
    fn segment_clamps_to_its_ends() {
        let (q, w) = nearest_point_on_segment([-1.0, 1.0, 0.0], [0.0; 3], [2.0, 0.0, 0.0]);
        assert_eq!((q, w), ([0.0; 3], [1.0, 0.0]));
        let (q, w) = nearest_point_on_segment([1.5, 1.0, 0.0], [0.0; 3], [2.0, 0.0, 0.0]);
        assert_eq!((q, w), ([1.5, 0.0, 0.0], [0.25, 0.75]));
    }
}
