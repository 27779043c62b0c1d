//! Two objectives: a Pareto front by augmented Chebyshev scalarisation (Miettinen,
//! *Nonlinear Multiobjective Optimization*, Kluwer 1999, §3.4.5), which, unlike a weighted
//! sum, also reaches the non-convex parts of a front, and the non-dominated set of every
//! feasible candidate the searches evaluated.

use serde::Serialize;

/// Weight of the sum term that makes the Chebyshev optimum properly Pareto optimal.
pub const AUGMENTATION: f64 = 0.05;

/// A candidate on the front.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ParetoPoint {
    /// Its free coordinates.
    pub x: Vec<f64>,
    /// Its two objective values.
    pub objectives: [f64; 2],
}

/// `k` weights of the first objective from 1 down to 0, evenly spaced (`[1]` for `k` = 1).
pub fn chebyshev_weights(k: usize) -> Vec<f64> {
    if k <= 1 {
        return vec![1.0];
    }
    (0..k).map(|i| 1.0 - i as f64 / (k - 1) as f64).collect()
}

/// The augmented Chebyshev value of normalised objectives `f` (each divided by its value at
/// the start, so that 1 is "as the procedure was") with weight `w` on the first:
/// `max(w f₁, (1 − w) f₂) + ρ (w f₁ + (1 − w) f₂)`, ρ = [`AUGMENTATION`].
pub fn scalarised(f: [f64; 2], w: f64) -> f64 {
    let (a, b) = (w * f[0], (1.0 - w) * f[1]);
    a.max(b) + AUGMENTATION * (a + b)
}

/// Indices of the points no other point dominates (at most as large in both objectives and
/// smaller in one), sorted by the first objective; of equal points the first is kept.
pub fn non_dominated(points: &[[f64; 2]]) -> Vec<usize> {
    let mut order: Vec<usize> = (0..points.len())
        .filter(|&i| points[i].iter().all(|v| v.is_finite()))
        .collect();
    order.sort_by(|&a, &b| {
        points[a][0]
            .total_cmp(&points[b][0])
            .then(points[a][1].total_cmp(&points[b][1]))
            .then(a.cmp(&b))
    });
    let mut front = Vec::new();
    let mut best_second = f64::INFINITY;
    for i in order {
        if points[i][1] < best_second {
            best_second = points[i][1];
            front.push(i);
        }
    }
    front
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_front_of_a_known_set() {
        let p = [
            [1.0, 5.0],
            [2.0, 3.0],
            [2.5, 3.5],
            [3.0, 1.0],
            [1.0, 6.0],
            [4.0, 1.0],
        ];
        assert_eq!(non_dominated(&p), vec![0, 1, 3]);
    }

    #[test]
    fn weights_span_both_ends() {
        assert_eq!(chebyshev_weights(5), vec![1.0, 0.75, 0.5, 0.25, 0.0]);
        assert_eq!(chebyshev_weights(1), vec![1.0]);
        // w = 1 ranks by the first objective alone (plus the small augmentation).
        assert!(scalarised([0.5, 9.0], 1.0) < scalarised([0.6, 0.1], 1.0));
    }
}
