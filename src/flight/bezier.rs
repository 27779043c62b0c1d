//! Smooth curves through (not necessarily on) control points: clamped uniform cubic
//! B-splines, i.e. chains of cubic Bézier segments joined with continuous first and second
//! derivatives.
//!
//! The seed tool builds its trajectories from cubic Bézier curves between control points
//! that the path "does not go necessarily through" (seed Fig. 7), then re-interpolates them
//! with cubic splines to obtain the derivatives. A clamped cubic B-spline with the control
//! points as its control polygon is such a Bézier chain, C² by construction, so position,
//! velocity and acceleration come out analytically without the seed's spline-on-spline step.
//! It starts at the first control point tangent to the first leg and ends at the last one
//! tangent to the last leg. With fewer than four points the degree drops to `n - 1` (one
//! Bézier segment).
//!
//! Evaluation by de Boor's algorithm; derivatives from the derivative control polygon
//! (Piegl & Tiller, *The NURBS Book*, 2nd ed., Springer 1997, Algorithm A2.2 / Eq. 3.8).
//!
//! ```
//! use hemiprint::flight::BSpline;
//! let s = BSpline::clamped_uniform(vec![vec![0.0], vec![1.0], vec![2.0], vec![3.0]]).unwrap();
//! // Control points on a line at equal spacing give a curve linear in the parameter.
//! let (u0, u1) = s.domain();
//! assert!((s.evaluate(0.5 * (u0 + u1))[0] - 1.5).abs() < 1e-12);
//! ```

/// A clamped B-spline curve in `D` dimensions (dimension given by the points).
#[derive(Debug, Clone, PartialEq)]
pub struct BSpline {
    degree: usize,
    knots: Vec<f64>,
    points: Vec<Vec<f64>>,
}

impl BSpline {
    /// The clamped uniform B-spline of degree `min(3, n - 1)` on `points` (`n ≥ 2`, all of
    /// the same dimension ≥ 1), parameter domain `[0, n - degree]`. `None` for fewer than two
    /// points or ragged dimensions.
    pub fn clamped_uniform(points: Vec<Vec<f64>>) -> Option<BSpline> {
        let n = points.len();
        if n < 2 || points[0].is_empty() || points.iter().any(|p| p.len() != points[0].len()) {
            return None;
        }
        let degree = 3.min(n - 1);
        let spans = n - degree;
        let mut knots = Vec::with_capacity(n + degree + 1);
        knots.extend(std::iter::repeat_n(0.0, degree + 1));
        knots.extend((1..spans).map(|k| k as f64));
        knots.extend(std::iter::repeat_n(spans as f64, degree + 1));
        Some(BSpline {
            degree,
            knots,
            points,
        })
    }

    /// Degree of the curve.
    pub fn degree(&self) -> usize {
        self.degree
    }

    /// Number of polynomial spans (Bézier segments).
    pub fn span_count(&self) -> usize {
        self.points.len() - self.degree
    }

    /// Parameter domain `(u_min, u_max)`.
    pub fn domain(&self) -> (f64, f64) {
        (self.knots[self.degree], self.knots[self.points.len()])
    }

    /// Index `k` of the knot span `[u_k, u_{k+1})` holding `u` (clamped to the domain).
    fn span(&self, u: f64) -> usize {
        let n = self.points.len();
        if u >= self.knots[n] {
            return n - 1;
        }
        if u <= self.knots[self.degree] {
            return self.degree;
        }
        // Uniform interior knots: the span index follows from the parameter directly.
        ((u.floor() as usize) + self.degree).clamp(self.degree, n - 1)
    }

    /// Point of the curve at parameter `u` (clamped to the domain), de Boor's algorithm.
    pub fn evaluate(&self, u: f64) -> Vec<f64> {
        let (lo, hi) = self.domain();
        let u = if u.is_nan() { lo } else { u.clamp(lo, hi) };
        let p = self.degree;
        let k = self.span(u);
        let mut d: Vec<Vec<f64>> = (0..=p).map(|j| self.points[j + k - p].clone()).collect();
        for r in 1..=p {
            for j in (r..=p).rev() {
                let i = j + k - p;
                let denom = self.knots[i + p + 1 - r] - self.knots[i];
                let alpha = if denom > 0.0 {
                    (u - self.knots[i]) / denom
                } else {
                    0.0
                };
                let (before, after) = d.split_at_mut(j);
                for (out, prev) in after[0].iter_mut().zip(&before[j - 1]) {
                    *out = (1.0 - alpha) * prev + alpha * *out;
                }
            }
        }
        d.swap_remove(p)
    }

    /// The derivative curve `dC/du`, a B-spline of degree `p - 1` on the inner knots
    /// (Piegl & Tiller 1997, Eq. 3.8). The derivative of a degree-0 curve is zero.
    pub fn derivative(&self) -> BSpline {
        let p = self.degree;
        let dim = self.points[0].len();
        if p == 0 {
            return BSpline {
                degree: 0,
                knots: self.knots.clone(),
                points: vec![vec![0.0; dim]; self.points.len()],
            };
        }
        let points = (0..self.points.len() - 1)
            .map(|i| {
                let denom = self.knots[i + p + 1] - self.knots[i + 1];
                let scale = if denom > 0.0 { p as f64 / denom } else { 0.0 };
                (0..dim)
                    .map(|c| scale * (self.points[i + 1][c] - self.points[i][c]))
                    .collect()
            })
            .collect();
        BSpline {
            degree: p - 1,
            knots: self.knots[1..self.knots.len() - 1].to_vec(),
            points,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn endpoints_are_interpolated_and_interior_points_are_not() {
        let pts = vec![
            vec![0.0, 0.0],
            vec![1.0, 2.0],
            vec![3.0, 2.0],
            vec![4.0, 0.0],
            vec![6.0, 1.0],
        ];
        let s = BSpline::clamped_uniform(pts.clone()).unwrap();
        let (u0, u1) = s.domain();
        assert_eq!(s.evaluate(u0), pts[0]);
        assert_eq!(s.evaluate(u1), pts[4]);
        // The curve passes inside the control polygon: at the knot u = 1 it is the
        // B-spline combination, not the control point.
        let c = s.evaluate(1.0);
        assert!((c[0] - pts[2][0]).abs() > 0.1 || (c[1] - pts[2][1]).abs() > 0.1);
    }

    #[test]
    fn single_bezier_segment_matches_bernstein_form() {
        // Four points: one cubic Bézier, B(t) = Σ C(3,i) t^i (1-t)^(3-i) P_i.
        let p = [0.0, 1.0, 5.0, 2.0];
        let s = BSpline::clamped_uniform(p.iter().map(|&x| vec![x]).collect()).unwrap();
        for t in [0.0, 0.2, 0.5, 0.9, 1.0] {
            let b = (1.0 - t) * (1.0 - t) * (1.0 - t) * p[0]
                + 3.0 * t * (1.0 - t) * (1.0 - t) * p[1]
                + 3.0 * t * t * (1.0 - t) * p[2]
                + t * t * t * p[3];
            assert!((s.evaluate(t)[0] - b).abs() < 1e-12);
            // Derivative of the Bernstein form.
            let db = 3.0 * (1.0 - t) * (1.0 - t) * (p[1] - p[0])
                + 6.0 * t * (1.0 - t) * (p[2] - p[1])
                + 3.0 * t * t * (p[3] - p[2]);
            assert!((s.derivative().evaluate(t)[0] - db).abs() < 1e-12);
        }
    }

    #[test]
    fn second_derivative_is_continuous_at_knots() {
        let pts: Vec<Vec<f64>> = [0.0, 3.0, -1.0, 4.0, 2.0, 7.0, 0.0]
            .iter()
            .map(|&x| vec![x])
            .collect();
        let s = BSpline::clamped_uniform(pts).unwrap();
        let d2 = s.derivative().derivative();
        for k in 1..s.span_count() {
            let u = k as f64;
            let a = d2.evaluate(u - 1e-9)[0];
            let b = d2.evaluate(u + 1e-9)[0];
            assert!((a - b).abs() < 1e-6, "knot {k}: {a} vs {b}");
        }
    }
}
