//! The flight-condition interpolation of ECAC Doc 32 / NORAH2: which hemispheres of a set
//! keyed by airspeed and path angle `(V, γ)` an emission draws on, and with what weights.
//!
//! NORAH2 modelling guidance (EASA.2020.FC.06 SC01.D1.5d) §A.3.1, Eq. 3-10, the
//! interpolation on which ECAC Doc 32 (1st ed.) databases operate:
//!
//! ```text
//!     V̄ = V / (V_max − V_min),     γ̄ = F_fc γ / (γ_max − γ_min),     F_fc = 2      (Eq. 3-6)
//!     δ_j = √((V̄ − V̄_j)² + (γ̄ − γ̄_j)²)                                           (Eq. 7)
//!     w_j = (1/δ_j) / Σ_{k ∈ T} (1/δ_k),   j ∈ T                                   (Eq. 8)
//! ```
//!
//! where `T` is the Delaunay triangle of the normalised database conditions that envelops
//! the query. Outside the hull of the conditions (and when they are all on one line, so
//! that there is no triangle) the nearest condition is taken alone (Eq. 9/10); a query on
//! a condition takes that condition alone. The weights blend the hemispheres' *energies*
//! (Eq. 8 is applied to `10^{L/10}`).
//!
//! Departures, stated: on a triangle edge shared by two triangles the enveloping triangle
//! is the one to the left of spade's edge (the rule is discontinuous there: the opposite
//! vertex of either triangle gets a weight); for co-circular conditions (a rectangular test
//! matrix) the Delaunay diagonal is spade's choice, which need not be Qhull's, so two
//! implementations may differ inside such quadrilaterals by the choice of diagonal.
//!
//! ```
//! use hemiprint::interpolation::FlightConditionIndex;
//! let index = FlightConditionIndex::new(&[[30.0, 0.0], [50.0, 0.0], [40.0, -6.0]], 2.0).unwrap();
//! let w = index.locate(30.0, 0.0);
//! assert_eq!(w.weights, vec![(0, 1.0)]); // on a condition: that hemisphere alone
//! let w = index.locate(80.0, 0.0);
//! assert!(w.outside_hull && w.weights == vec![(1, 1.0)]); // outside: the nearest
//! ```

use spade::handles::FixedVertexHandle;
use spade::{DelaunayTriangulation, Point2, PositionInTriangulation, Triangulation};
use thiserror::Error;

/// The flight-condition scaling factor `F_fc` of the normalised path angle, the
/// guidance's empirical value (NORAH2 guidance §A.3.1, Eq. 6).
pub const DEFAULT_SCALING_FACTOR: f64 = 2.0;

/// A query at a normalised distance below this from a condition takes that condition alone
/// (NORAH2 guidance §A.3.1: "a query on a database condition returns that hemisphere").
const ON_CONDITION: f64 = 1e-12;

/// Errors building a [`FlightConditionIndex`].
#[derive(Debug, Clone, PartialEq, Error)]
pub enum FlightConditionError {
    /// No condition.
    #[error("no flight condition to index")]
    Empty,
    /// A condition's airspeed or path angle is not a finite number.
    #[error(
        "condition {index}: airspeed {airspeed_m_s} m/s, path angle {path_angle_deg} deg: expected finite numbers"
    )]
    NonFinite {
        /// Index of the condition.
        index: usize,
        /// Its airspeed, m/s.
        airspeed_m_s: f64,
        /// Its path angle, degrees.
        path_angle_deg: f64,
    },
    /// Two conditions are the same: one hemisphere per condition.
    #[error(
        "conditions {first} and {second} are the same (V, gamma) = ({airspeed_m_s} m/s, {path_angle_deg} deg): one hemisphere per flight condition"
    )]
    Duplicate {
        /// The first.
        first: usize,
        /// The second.
        second: usize,
        /// Airspeed, m/s.
        airspeed_m_s: f64,
        /// Path angle, degrees.
        path_angle_deg: f64,
    },
    /// The scaling factor is not a positive finite number.
    #[error("flight-condition scaling factor {0}: expected a positive finite number")]
    ScalingFactor(f64),
}

/// Where a query falls among the conditions.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct ConditionWeights {
    /// `(condition, weight)`, weights summing to 1, in increasing condition order.
    pub weights: Vec<(usize, f64)>,
    /// The query is outside the hull of the conditions (or they have no triangle): the
    /// nearest condition alone (Eq. 9/10).
    pub outside_hull: bool,
    /// Normalised distance `δ` to the nearest condition (0 on one).
    pub nearest_distance: f64,
}

/// The Delaunay triangulation of a hemisphere set's normalised flight conditions (module
/// documentation).
#[derive(Debug, Clone)]
pub struct FlightConditionIndex {
    /// Normalised conditions `(V̄, γ̄)`.
    points: Vec<[f64; 2]>,
    /// `1 / (V_max − V_min)` (0 for a single airspeed).
    airspeed_scale: f64,
    /// `F_fc / (γ_max − γ_min)` (0 for a single path angle).
    path_angle_scale: f64,
    scaling_factor: f64,
    /// The triangulation when the conditions span a plane; vertex `i` is condition `i`.
    triangulation: Option<DelaunayTriangulation<Point2<f64>>>,
}

impl FlightConditionIndex {
    /// Indexes `conditions` (airspeed V in m/s, path angle γ in degrees, negative in
    /// descent) with the scaling factor `F_fc` of the normalised path angle.
    pub fn new(
        conditions: &[[f64; 2]],
        scaling_factor: f64,
    ) -> Result<FlightConditionIndex, FlightConditionError> {
        if conditions.is_empty() {
            return Err(FlightConditionError::Empty);
        }
        if !(scaling_factor.is_finite() && scaling_factor > 0.0) {
            return Err(FlightConditionError::ScalingFactor(scaling_factor));
        }
        for (index, c) in conditions.iter().enumerate() {
            if !(c[0].is_finite() && c[1].is_finite()) {
                return Err(FlightConditionError::NonFinite {
                    index,
                    airspeed_m_s: c[0],
                    path_angle_deg: c[1],
                });
            }
            if let Some(first) = conditions[..index].iter().position(|d| d == c) {
                return Err(FlightConditionError::Duplicate {
                    first,
                    second: index,
                    airspeed_m_s: c[0],
                    path_angle_deg: c[1],
                });
            }
        }
        let span = |k: usize| {
            let lo = conditions
                .iter()
                .map(|c| c[k])
                .fold(f64::INFINITY, f64::min);
            let hi = conditions
                .iter()
                .map(|c| c[k])
                .fold(f64::NEG_INFINITY, f64::max);
            hi - lo
        };
        let (v_span, g_span) = (span(0), span(1));
        let airspeed_scale = if v_span > 0.0 { 1.0 / v_span } else { 0.0 };
        let path_angle_scale = if g_span > 0.0 {
            scaling_factor / g_span
        } else {
            0.0
        };
        let points: Vec<[f64; 2]> = conditions
            .iter()
            .map(|c| [c[0] * airspeed_scale, c[1] * path_angle_scale])
            .collect();
        let triangulation = if v_span > 0.0 && g_span > 0.0 && points.len() >= 3 {
            let mut tri = DelaunayTriangulation::<Point2<f64>>::new();
            for p in &points {
                tri.insert(Point2::new(p[0], p[1])).map_err(|_| {
                    FlightConditionError::NonFinite {
                        index: 0,
                        airspeed_m_s: p[0],
                        path_angle_deg: p[1],
                    }
                })?;
            }
            (tri.num_vertices() == points.len() && !tri.all_vertices_on_line()).then_some(tri)
        } else {
            None
        };
        Ok(FlightConditionIndex {
            points,
            airspeed_scale,
            path_angle_scale,
            scaling_factor,
            triangulation,
        })
    }

    /// Number of conditions.
    pub fn len(&self) -> usize {
        self.points.len()
    }

    /// Whether there is no condition (never: [`FlightConditionIndex::new`] refuses that).
    pub fn is_empty(&self) -> bool {
        self.points.is_empty()
    }

    /// The scaling factor `F_fc` it was built with.
    pub fn scaling_factor(&self) -> f64 {
        self.scaling_factor
    }

    /// The normalised coordinates `(V̄, γ̄)` of airspeed `airspeed_m_s` and path angle
    /// `path_angle_deg` (Eq. 3-6).
    pub fn normalised(&self, airspeed_m_s: f64, path_angle_deg: f64) -> [f64; 2] {
        [
            airspeed_m_s * self.airspeed_scale,
            path_angle_deg * self.path_angle_scale,
        ]
    }

    /// The hemisphere weights of a flight at airspeed `airspeed_m_s` and path angle
    /// `path_angle_deg` (Eq. 7-10; a non-finite query takes the first condition, flagged
    /// outside).
    pub fn locate(&self, airspeed_m_s: f64, path_angle_deg: f64) -> ConditionWeights {
        let q = self.normalised(airspeed_m_s, path_angle_deg);
        if !(q[0].is_finite() && q[1].is_finite()) {
            return ConditionWeights {
                weights: vec![(0, 1.0)],
                outside_hull: true,
                nearest_distance: f64::INFINITY,
            };
        }
        let delta = |j: usize| (self.points[j][0] - q[0]).hypot(self.points[j][1] - q[1]);
        let (nearest, nearest_distance) =
            (0..self.points.len())
                .map(|j| (j, delta(j)))
                .fold(
                    (0, f64::INFINITY),
                    |best, c| if c.1 < best.1 { c } else { best },
                );
        let alone = |outside_hull: bool| ConditionWeights {
            weights: vec![(nearest, 1.0)],
            outside_hull,
            nearest_distance,
        };
        if nearest_distance < ON_CONDITION {
            return alone(false);
        }
        let Some(tri) = &self.triangulation else {
            return alone(true);
        };
        let face = match tri.locate(Point2::new(q[0], q[1])) {
            PositionInTriangulation::OnFace(f) => Some(f),
            PositionInTriangulation::OnEdge(e) => {
                let e = tri.directed_edge(e);
                e.face()
                    .as_inner()
                    .or_else(|| e.rev().face().as_inner())
                    .map(|f| f.fix())
            }
            PositionInTriangulation::OnVertex(_) => return alone(false),
            _ => None,
        };
        let Some(face) = face else {
            return alone(true);
        };
        let vertices: [FixedVertexHandle; 3] = tri.face(face).vertices().map(|v| v.fix());
        let mut simplex: Vec<(usize, f64)> = vertices
            .iter()
            .map(|v| {
                let j = v.index();
                (j, 1.0 / delta(j))
            })
            .collect();
        let total: f64 = simplex.iter().map(|&(_, w)| w).sum();
        for s in &mut simplex {
            s.1 /= total;
        }
        simplex.sort_by_key(|&(j, _)| j);
        ConditionWeights {
            weights: simplex,
            outside_hull: false,
            nearest_distance,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn inverse_distance_weights_inside_a_triangle() {
        // Spans: V 20 m/s, γ 6° (F_fc = 2: γ̄ = γ / 3).
        let index =
            FlightConditionIndex::new(&[[30.0, 0.0], [50.0, 0.0], [40.0, -6.0]], 2.0).unwrap();
        let w = index.locate(40.0, -2.0);
        let q: [f64; 2] = [2.0, -2.0 / 3.0];
        let p: [[f64; 2]; 3] = [[1.5, 0.0], [2.5, 0.0], [2.0, -2.0]];
        let inv: Vec<f64> = p
            .iter()
            .map(|c| 1.0 / (c[0] - q[0]).hypot(c[1] - q[1]))
            .collect();
        let s: f64 = inv.iter().sum();
        assert!(!w.outside_hull);
        for (k, &(j, wj)) in w.weights.iter().enumerate() {
            assert_eq!(j, k);
            assert!((wj - inv[k] / s).abs() < 1e-14, "{wj}");
        }
    }

    #[test]
    fn collinear_single_and_duplicate_conditions() {
        let line =
            FlightConditionIndex::new(&[[30.0, 0.0], [40.0, 0.0], [50.0, 0.0]], 2.0).unwrap();
        let w = line.locate(38.0, 0.0);
        assert!(w.outside_hull && w.weights == vec![(1, 1.0)]);
        let one = FlightConditionIndex::new(&[[30.0, 0.0]], 2.0).unwrap();
        assert_eq!(one.locate(60.0, -9.0).weights, vec![(0, 1.0)]);
        assert!(matches!(
            FlightConditionIndex::new(&[[30.0, 0.0], [30.0, 0.0]], 2.0),
            Err(FlightConditionError::Duplicate {
                first: 0,
                second: 1,
                ..
            })
        ));
        assert!(FlightConditionIndex::new(&[], 2.0).is_err());
        assert!(FlightConditionIndex::new(&[[f64::NAN, 0.0]], 2.0).is_err());
        assert!(FlightConditionIndex::new(&[[30.0, 0.0]], 0.0).is_err());
    }

    #[test]
    fn on_an_edge_the_weights_still_sum_to_one() {
        let index =
            FlightConditionIndex::new(&[[30.0, 0.0], [50.0, 0.0], [40.0, -6.0], [40.0, 6.0]], 2.0)
                .unwrap();
        let w = index.locate(40.0, 0.0);
        assert!(!w.outside_hull);
        assert_eq!(w.weights.len(), 3);
        let s: f64 = w.weights.iter().map(|x| x.1).sum();
        assert!((s - 1.0).abs() < 1e-14);
    }
}
