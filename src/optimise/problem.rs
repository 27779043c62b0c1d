//! One candidate procedure: its control points from the free coordinates, its constraints
//! and its objectives.
//!
//! A candidate is built from the procedure by replacing its free coordinates, flown
//! ([`Procedure::trajectory`]), checked ([`Procedure::flyability`] and the table's own
//! constraints) and, only when all of those hold, predicted at the objective's receivers
//! with a predictor built once ([`predict_procedure`]). Its *violation* is 0 when every
//! constraint holds and grows with how far it is from holding (the ranking of Deb 2000,
//! "An efficient constraint handling method for genetic algorithms", Comput. Methods Appl.
//! Mech. Eng. 186: a feasible candidate beats any infeasible one, two infeasible ones rank by
//! violation), so the search is led back into the feasible region instead of being stopped
//! at its edge.

use super::spec::{
    Combine, Coordinate, FreeCoordinate, GlideWindow, Metric, Objective, OptimiseSpec,
};
use crate::flight::flyability::check_flyability;
use crate::flight::procedure::{Carpet, GridCarpet, Procedure};
use crate::flight::state::FlightState;
use crate::flight::trajectory::Trajectory;
use crate::footprint::carpet::CarpetOptions;
use crate::footprint::metrics::ReceiverMetrics;
use crate::footprint::predictor::{Predictor, Receiver};
use crate::footprint::{FootprintError, predict_procedure};
use serde::Serialize;

/// Width of the smoothed threshold step of area and person counts in the search, dB: a
/// receiver at `L` counts `clamp(1/2 + (L − T)/Δ, 0, 1)`, so that moving a contour by less
/// than a grid cell changes the objective (the exact count is a staircase the search cannot
/// descend). The final figures count exactly, `L ≥ T`.
pub const THRESHOLD_SMOOTHING_DB: f64 = 1.0;

/// Violation given to a candidate whose control points do not make a trajectory.
const TRAJECTORY_VIOLATION: f64 = 1e3;

/// Which receivers an objective is evaluated at.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "snake_case")]
pub enum Resolution {
    /// The coarse search carpet (an area objective's `search_grid`).
    Search,
    /// The procedure's own carpet: the final answer.
    Final,
}

/// How far a candidate is from each constraint (positive: violated by that much).
#[derive(Debug, Clone, Default, PartialEq, Serialize)]
pub struct ConstraintMargins {
    /// The control points do not make a trajectory: why.
    pub trajectory_error: Option<String>,
    /// Checked instants that fail a flyability or comfort check.
    pub flyability_violations: usize,
    /// The kinds of flyability violation.
    pub flyability_kinds: Vec<String>,
    /// Flight time, s.
    pub flight_time_s: f64,
    /// Flight time over the limit, s (negative: under it).
    pub flight_time_excess_s: Option<f64>,
    /// The final glide slope, deg (positive down).
    pub final_glide_deg: Option<f64>,
    /// Degrees outside the glide window (negative: inside, by the nearer edge).
    pub final_glide_excess_deg: Option<f64>,
    /// For each minimum height, how far below it the path flies, m (negative: above it;
    /// `None`: the path does not pass over the area).
    pub height_shortfall_m: Vec<Option<f64>>,
    /// Largest main-rotor power required along the flight, kW.
    pub max_power_kw: f64,
    /// Power over the limit, kW (negative: under it).
    pub power_excess_kw: Option<f64>,
    /// Share of the objective's exposure from keys outside the database's hull.
    pub key_extrapolation_share: Option<f64>,
    /// Share of the objective's exposure from directions outside hemisphere coverage.
    pub direction_extrapolation_share: Option<f64>,
    /// Objective receivers without a predicted level.
    pub receivers_without_level: usize,
}

impl ConstraintMargins {
    /// The constraints this candidate breaks, one phrase each, with `max_share` the
    /// blind-spot limit; empty when it breaks none.
    pub fn broken(&self, max_share: f64) -> Vec<String> {
        let mut out = Vec::new();
        if let Some(e) = &self.trajectory_error {
            out.push(format!("no trajectory: {e}"));
        }
        if self.flyability_violations > 0 {
            out.push(format!(
                "{} checked instants not flyable ({})",
                self.flyability_violations,
                self.flyability_kinds.join(", ")
            ));
        }
        if let Some(e) = self.flight_time_excess_s.filter(|e| *e > 0.0) {
            out.push(format!(
                "flight time {:.1} s, {e:.1} s over the limit",
                self.flight_time_s
            ));
        }
        if let (Some(g), Some(e)) = (self.final_glide_deg, self.final_glide_excess_deg)
            && e > 0.0
        {
            out.push(format!(
                "final glide {g:.2} deg, {e:.2} deg outside the window"
            ));
        }
        for (i, s) in self.height_shortfall_m.iter().enumerate() {
            if let Some(s) = s.filter(|s| *s > 0.0) {
                out.push(format!("{s:.1} m below minimum height {i}"));
            }
        }
        if let Some(e) = self.power_excess_kw.filter(|e| *e > 0.0) {
            out.push(format!(
                "power required {:.0} kW, {e:.0} kW over the limit",
                self.max_power_kw
            ));
        }
        for (what, share) in [
            (
                "keys outside the database's hull",
                self.key_extrapolation_share,
            ),
            (
                "directions outside hemisphere coverage",
                self.direction_extrapolation_share,
            ),
        ] {
            if let Some(s) = share.filter(|s| *s > max_share) {
                out.push(format!(
                    "{:.0} % of the objective's exposure from {what} (limit {:.0} %)",
                    100.0 * s,
                    100.0 * max_share
                ));
            }
        }
        if self.receivers_without_level > 0 {
            out.push(format!(
                "{} objective receivers without a predicted level",
                self.receivers_without_level
            ));
        }
        out
    }
}

/// A candidate, evaluated.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct Evaluation {
    /// The free coordinates' values, in the order of the spec.
    pub x: Vec<f64>,
    /// The objective values (one or two); NaN when a flight constraint fails (then nothing
    /// is predicted). A candidate that only leans too much on extrapolation has them.
    pub objectives: Vec<f64>,
    /// 0 when every constraint holds; otherwise how far from holding.
    pub violation: f64,
    /// The margins of every constraint.
    pub margins: ConstraintMargins,
}

impl Evaluation {
    /// Every constraint holds.
    pub fn feasible(&self) -> bool {
        self.violation == 0.0
    }
}

/// Receivers and weights of one objective (none for the flight time).
#[derive(Debug, Clone, Default)]
struct Targets {
    receivers: Vec<Receiver>,
    /// Persons (population), or 1.
    weights: Vec<f64>,
    /// Area of a grid cell, km² (area objective).
    cell_km2: f64,
}

/// The optimisation problem: the procedure, its table and the predictor.
pub struct Problem<'a> {
    /// The procedure as given.
    pub procedure: Procedure,
    /// Its `[optimise]` table.
    pub spec: OptimiseSpec,
    predictor: &'a Predictor,
    search: Vec<Option<Targets>>,
    fine: Vec<Option<Targets>>,
}

fn grid_targets(g: &GridCarpet) -> Targets {
    let step = |min: f64, max: f64, n: usize| {
        if n > 1 {
            (max - min) / (n - 1) as f64
        } else {
            0.0
        }
    };
    let cell_km2 = step(g.x_min_m, g.x_max_m, g.nx) * step(g.y_min_m, g.y_max_m, g.ny) * 1e-6;
    let receivers: Vec<Receiver> = g
        .receivers()
        .iter()
        .map(Receiver::from_microphone)
        .collect();
    Targets {
        weights: vec![1.0; receivers.len()],
        receivers,
        cell_km2,
    }
}

fn receiver_at(g: &GridCarpet, x_m: f64, y_m: f64) -> Receiver {
    let p = |x_m, y_m| crate::domain::Microphone {
        id: String::new(),
        x_m,
        y_m,
        ground_z_m: 0.0,
        height_m: g.height_m,
        ground: g.ground_at(x_m, y_m),
    };
    Receiver::from_microphone(&p(x_m, y_m))
}

fn targets(
    objective: &Objective,
    grid: &GridCarpet,
    resolution: Resolution,
    search: (usize, usize),
) -> Option<Targets> {
    match objective {
        Objective::Area { .. } => Some(match resolution {
            Resolution::Final => grid_targets(grid),
            Resolution::Search => grid_targets(&GridCarpet {
                nx: search.0,
                ny: search.1,
                ..grid.clone()
            }),
        }),
        Objective::Population { raster, .. } => {
            let cells = raster.populated_cells();
            Some(Targets {
                receivers: cells
                    .iter()
                    .map(|c| receiver_at(grid, c.x_m, c.y_m))
                    .collect(),
                weights: cells.iter().map(|c| c.persons).collect(),
                cell_km2: 0.0,
            })
        }
        Objective::Points { points, .. } => Some(Targets {
            receivers: points
                .iter()
                .map(|p| receiver_at(grid, p.x_m, p.y_m))
                .collect(),
            weights: vec![1.0; points.len()],
            cell_km2: 0.0,
        }),
        Objective::FlightTime => None,
    }
}

/// `clamp(1/2 + (L − T)/Δ, 0, 1)` in the search, `L ≥ T` in the final count.
fn counted(level_db: f64, threshold_db: f64, resolution: Resolution) -> f64 {
    match resolution {
        Resolution::Final => f64::from(level_db >= threshold_db),
        Resolution::Search => {
            (0.5 + (level_db - threshold_db) / THRESHOLD_SMOOTHING_DB).clamp(0.0, 1.0)
        }
    }
}

fn level_of(m: &ReceiverMetrics, metric: Metric) -> f64 {
    match metric {
        Metric::Sel => m.sel_db,
        Metric::Lamax => m.lamax_db,
    }
}

/// The value of `objective` from the metrics at its receivers.
fn objective_value(
    objective: &Objective,
    targets: &Targets,
    metrics: &[ReceiverMetrics],
    flight_time_s: f64,
    resolution: Resolution,
) -> f64 {
    let levels = || {
        metrics
            .iter()
            .map(|m| level_of(m, objective.metric().unwrap_or(Metric::Sel)))
    };
    match objective {
        Objective::Area { threshold_db, .. } => {
            levels()
                .map(|l| counted(l, *threshold_db, resolution))
                .sum::<f64>()
                * targets.cell_km2
        }
        Objective::Population {
            threshold_db: Some(t),
            ..
        } => levels()
            .zip(&targets.weights)
            .map(|(l, p)| p * counted(l, *t, resolution))
            .sum(),
        Objective::Population { .. } => levels()
            .zip(&targets.weights)
            .map(|(l, p)| p * 10f64.powf(l / 10.0))
            .sum(),
        Objective::Points { combine, .. } => match combine {
            Combine::EnergyMean => {
                let n = metrics.len().max(1) as f64;
                10.0 * (levels().map(|l| 10f64.powf(l / 10.0)).sum::<f64>() / n).log10()
            }
            Combine::Max => levels().fold(f64::NEG_INFINITY, f64::max),
        },
        Objective::FlightTime => flight_time_s,
    }
}

/// The mean descent angle over the last `window.length_m` of horizontal path, deg (positive
/// down), from states in time order.
pub fn final_glide_deg(states: &[FlightState], window: &GlideWindow) -> Option<f64> {
    let last = states.last()?;
    let mut run = 0.0;
    let mut prev = last;
    for s in states.iter().rev().skip(1) {
        run += (prev.position_m.x - s.position_m.x).hypot(prev.position_m.y - s.position_m.y);
        prev = s;
        if run >= window.length_m {
            break;
        }
    }
    (run > 0.0).then(|| {
        ((prev.position_m.z - last.position_m.z) / run)
            .atan()
            .to_degrees()
    })
}

impl<'a> Problem<'a> {
    /// The problem of `procedure` with its table `spec`, predicted with `predictor`.
    pub fn new(procedure: Procedure, spec: OptimiseSpec, predictor: &'a Predictor) -> Problem<'a> {
        let grid = match &procedure.carpet {
            Carpet::Grid(g) => g.clone(),
            // The spec refuses other carpets; a one-point stand-in keeps this total.
            Carpet::Microphones { .. } => GridCarpet {
                x_min_m: 0.0,
                x_max_m: 0.0,
                nx: 1,
                y_min_m: 0.0,
                y_max_m: 0.0,
                ny: 1,
                height_m: 1.2,
                ground: crate::domain::Ground::Grass,
                ground_map: None,
            },
        };
        let objectives = spec.objectives();
        let search = objectives
            .iter()
            .map(|o| targets(o, &grid, Resolution::Search, spec.search_grid))
            .collect();
        let fine = objectives
            .iter()
            .map(|o| targets(o, &grid, Resolution::Final, spec.search_grid))
            .collect();
        Problem {
            procedure,
            spec,
            predictor,
            search,
            fine,
        }
    }

    /// Number of free coordinates.
    pub fn dimension(&self) -> usize {
        self.spec.free.len()
    }

    /// The free coordinates' values in the procedure as given.
    pub fn start(&self) -> Vec<f64> {
        self.spec
            .free
            .iter()
            .map(|f| coordinate_of(&self.procedure, f))
            .collect()
    }

    /// `x` rounded as a procedure file is written (positions to 0.1 m, speeds to 0.01 m/s)
    /// and kept within the bounds, so that the file written is the candidate evaluated.
    pub fn rounded(&self, x: &[f64]) -> Vec<f64> {
        self.spec
            .free
            .iter()
            .zip(x)
            .map(|(f, &v)| {
                // Divided by the inverse of the step, so that 181.7 is the double nearest
                // 181.7 and the file reads "181.7".
                let per_unit = match f.coordinate {
                    Coordinate::V => 100.0,
                    _ => 10.0,
                };
                ((v * per_unit).round() / per_unit).clamp(f.lo, f.hi)
            })
            .collect()
    }

    /// The procedure with the free coordinates set to `x` (clamped to their bounds).
    pub fn candidate(&self, x: &[f64]) -> Procedure {
        let mut p = self.procedure.clone();
        for (f, &v) in self.spec.free.iter().zip(x) {
            f.coordinate
                .set(&mut p.control_points[f.point], v.clamp(f.lo, f.hi));
        }
        p
    }

    /// Evaluates the candidate `x` at the search or the final receivers.
    pub fn evaluate(
        &self,
        x: &[f64],
        resolution: Resolution,
    ) -> Result<Evaluation, FootprintError> {
        let procedure = self.candidate(x);
        let n_objectives = self.search.len();
        let mut margins = ConstraintMargins::default();
        let infeasible = |margins: ConstraintMargins, violation: f64| Evaluation {
            x: x.to_vec(),
            objectives: vec![f64::NAN; n_objectives],
            violation,
            margins,
        };
        let trajectory = match procedure.trajectory() {
            Ok(t) => t,
            Err(e) => {
                margins.trajectory_error = Some(e.to_string());
                return Ok(infeasible(margins, TRAJECTORY_VIOLATION));
            }
        };
        let mut violation = self.flight_violation(&procedure, &trajectory, &mut margins);
        if violation > 0.0 {
            return Ok(infeasible(margins, violation));
        }
        let targets = match resolution {
            Resolution::Search => &self.search,
            Resolution::Final => &self.fine,
        };
        let receivers: Vec<Receiver> = targets
            .iter()
            .flatten()
            .flat_map(|t| t.receivers.iter().copied())
            .collect();
        let metrics: Vec<ReceiverMetrics> = if receivers.is_empty() {
            Vec::new()
        } else {
            predict_procedure(
                self.predictor,
                &procedure,
                &trajectory,
                &receivers,
                &CarpetOptions::default(),
                &|_| {},
            )?
            .carpet
            .points
            .iter()
            .map(|p| p.metrics)
            .collect()
        };
        let objectives = self.spec.objectives();
        let mut values = Vec::with_capacity(objectives.len());
        let (mut weighted, mut key, mut direction) = (0.0, 0.0, 0.0);
        let mut offset = 0;
        for (objective, t) in objectives.iter().zip(targets) {
            let Some(t) = t else {
                values.push(objective_value(
                    objective,
                    &Targets::default(),
                    &[],
                    margins.flight_time_s,
                    resolution,
                ));
                continue;
            };
            let m = &metrics[offset..offset + t.receivers.len()];
            offset += t.receivers.len();
            for (r, w) in m.iter().zip(&t.weights) {
                let level = level_of(r, objective.metric().unwrap_or(Metric::Sel));
                if !level.is_finite() || !r.sel_db.is_finite() {
                    margins.receivers_without_level += 1;
                    continue;
                }
                let e = w * 10f64.powf(r.sel_db / 10.0);
                weighted += e;
                key += e * r.outside_hull_fraction;
                direction += e * r.outside_direction_fraction;
            }
            values.push(objective_value(
                objective,
                t,
                m,
                margins.flight_time_s,
                resolution,
            ));
        }
        if weighted > 0.0 {
            let (k, d) = (key / weighted, direction / weighted);
            margins.key_extrapolation_share = Some(k);
            margins.direction_extrapolation_share = Some(d);
            violation += 10.0 * (k.max(d) - self.spec.max_extrapolation_share).max(0.0);
        }
        if margins.receivers_without_level > 0 {
            violation += 10.0 * margins.receivers_without_level as f64 / receivers.len() as f64;
        }
        Ok(Evaluation {
            x: x.to_vec(),
            objectives: values,
            violation,
            margins,
        })
    }

    /// The violation of flyability, comfort and the table's flight constraints.
    fn flight_violation(
        &self,
        procedure: &Procedure,
        trajectory: &Trajectory,
        margins: &mut ConstraintMargins,
    ) -> f64 {
        let mut violation = 0.0;
        let (states, trims) = procedure.checked_instants(trajectory);
        let report = check_flyability(&procedure.helicopter, &states, &trims);
        margins.flyability_violations = report.violations.len();
        if !report.violations.is_empty() {
            let mut kinds: Vec<String> = report
                .violations
                .iter()
                .map(|v| v.kind.label().to_string())
                .collect();
            kinds.sort();
            kinds.dedup();
            margins.flyability_kinds = kinds;
            // One for being unflyable, then the seconds spent unflyable.
            violation += 1.0
                + report.violations.len() as f64
                    * crate::flight::CHECK_STEP_S.min(procedure.emission_step_s);
        }
        let c = &self.spec.constraints;
        margins.flight_time_s = trajectory.duration_s();
        if let Some(limit) = c.max_flight_time_s {
            let excess = margins.flight_time_s - limit;
            margins.flight_time_excess_s = Some(excess);
            violation += 10.0 * excess.max(0.0) / limit;
        }
        margins.max_power_kw = trims
            .iter()
            .map(|t| t.power.total_w() * 1e-3)
            .fold(f64::NEG_INFINITY, f64::max);
        if let Some(limit) = c.max_power_kw {
            let excess = margins.max_power_kw - limit;
            margins.power_excess_kw = Some(excess);
            violation += 10.0 * excess.max(0.0) / limit;
        }
        if let Some(window) = &c.final_glide {
            let glide = final_glide_deg(&states, window);
            margins.final_glide_deg = glide;
            if let Some(g) = glide {
                let excess = (window.lo_deg - g).max(g - window.hi_deg);
                margins.final_glide_excess_deg = Some(excess);
                violation += excess.max(0.0);
            }
        }
        for floor in &c.min_height {
            let lowest = states
                .iter()
                .filter(|s| {
                    (s.position_m.x - floor.x_m).hypot(s.position_m.y - floor.y_m)
                        <= floor.radius_m.max(1.0)
                })
                .map(|s| s.position_m.z)
                .fold(f64::INFINITY, f64::min);
            let shortfall = lowest.is_finite().then_some(floor.height_m - lowest);
            margins.height_shortfall_m.push(shortfall);
            if let Some(s) = shortfall {
                violation += s.max(0.0) / 10.0;
            }
        }
        violation
    }
}

fn coordinate_of(p: &Procedure, f: &FreeCoordinate) -> f64 {
    f.coordinate.of(&p.control_points[f.point])
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::Vector3;

    #[test]
    fn the_final_glide_of_a_straight_descent_is_its_angle() {
        // 6 deg descent sampled every 10 m horizontally.
        let states: Vec<FlightState> = (0..200)
            .map(|i| {
                let x = i as f64 * 10.0;
                FlightState::steady(
                    Vector3::new(x, 0.0, 300.0 - x * 6f64.to_radians().tan()),
                    Vector3::new(30.0, 0.0, 0.0),
                )
            })
            .collect();
        let w = GlideWindow {
            lo_deg: 3.0,
            hi_deg: 9.0,
            length_m: 500.0,
        };
        let g = final_glide_deg(&states, &w).unwrap();
        assert!((g - 6.0).abs() < 1e-9, "{g}");
    }

    #[test]
    fn smoothed_counts_meet_the_exact_count_away_from_the_threshold() {
        assert_eq!(counted(86.0, 85.0, Resolution::Search), 1.0);
        assert_eq!(counted(84.0, 85.0, Resolution::Search), 0.0);
        assert_eq!(counted(85.0, 85.0, Resolution::Search), 0.5);
        assert_eq!(counted(85.0, 85.0, Resolution::Final), 1.0);
        assert_eq!(counted(84.99, 85.0, Resolution::Final), 0.0);
    }
}
