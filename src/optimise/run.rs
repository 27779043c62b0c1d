//! The whole search of a [`Problem`]: the start evaluated, one CMA-ES run (or, with two
//! objectives, one per Chebyshev weight), the best feasible candidate re-evaluated on the
//! procedure's own carpet, and the Pareto front.
//!
//! Fitness, for the ranking of CMA-ES (Deb's rule, `problem` module): a feasible candidate
//! scores its objective divided by the start's (1 = no better than the procedure given;
//! two objectives are scalarised, `pareto`), an infeasible one
//! [`INFEASIBLE_FITNESS`] plus its violation, so that every feasible candidate ranks ahead of
//! every infeasible one.

use super::pareto::{ParetoPoint, chebyshev_weights, non_dominated, scalarised};
use super::problem::{Evaluation, Problem, Resolution};
use super::search::{Generation, SearchOutcome, minimise};
use crate::footprint::FootprintError;
use serde::Serialize;
use std::sync::Mutex;

/// Fitness floor of an infeasible candidate.
pub const INFEASIBLE_FITNESS: f64 = 1e6;

/// Searches with two objectives: one per Chebyshev weight.
pub const PARETO_RUNS: usize = 5;

/// Largest number of front points re-evaluated on the procedure's carpet.
pub const MAX_FRONT_POINTS: usize = 9;

/// How many of the best search candidates are tried on the procedure's carpet before the
/// search is declared to have found nothing feasible there.
const FINAL_CANDIDATES: usize = 12;

/// A problem the search cannot get past.
#[derive(Debug, thiserror::Error)]
pub enum OptimiseError {
    /// No candidate, the procedure as given included, meets every constraint.
    #[error(
        "no candidate of {evaluations} meets every constraint, the procedure as given included; the least violating one: {least}"
    )]
    NoFeasible {
        /// Evaluations made.
        evaluations: usize,
        /// The least violating candidate's margins, as text.
        least: String,
    },
    /// A prediction failed.
    #[error(transparent)]
    Footprint(#[from] FootprintError),
}

/// What the search did, generation by generation, for the convergence plot.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ConvergencePoint {
    /// Which search (0 for a single objective; the Chebyshev weight's index otherwise).
    pub run: usize,
    /// The weight of the first objective in that search.
    pub weight: f64,
    /// Evaluations so far over all searches.
    pub evaluations: usize,
    /// The best fitness of this search so far (`< 1e6`: a feasible candidate).
    pub best_fitness: f64,
    /// The first objective of the best feasible candidate of every search so far (NaN:
    /// none yet).
    pub best_objective: f64,
}

/// The outcome of [`optimise`].
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimiseRun {
    /// The procedure as given, on the search receivers.
    pub start_search: Evaluation,
    /// The procedure as given, on its own carpet.
    pub start_final: Evaluation,
    /// The optimum, on the search receivers.
    pub best_search: Evaluation,
    /// The optimum, on the procedure's own carpet.
    pub best_final: Evaluation,
    /// Evaluations made by the searches (the final re-evaluations not counted).
    pub evaluations: usize,
    /// Feasible candidates among them.
    pub feasible_evaluations: usize,
    /// Why each search stopped.
    pub stopped_because: Vec<String>,
    /// The convergence history.
    pub convergence: Vec<ConvergencePoint>,
    /// With two objectives: the front, re-evaluated on the procedure's carpet, by the first
    /// objective.
    pub pareto_front: Vec<ParetoPoint>,
}

/// Progress of a search: evaluations so far, the budget, and the best first objective of a
/// feasible candidate so far (NaN: none yet).
pub type Progress<'p> = dyn Fn(usize, usize, f64) + Sync + 'p;

fn sort_key(e: &Evaluation) -> Vec<u64> {
    e.x.iter().map(|v| v.to_bits()).collect()
}

/// Runs the search of `problem` with `budget` evaluations from `seed`.
pub fn optimise(
    problem: &Problem<'_>,
    budget: usize,
    seed: u64,
    progress: &Progress<'_>,
) -> Result<OptimiseRun, OptimiseError> {
    let spec = &problem.spec;
    let two = spec.second_objective.is_some();
    let start_x = problem.start();
    let start_search = problem.evaluate(&start_x, Resolution::Search)?;
    // Objectives are divided by the start's, so that the fitness of "as given" is 1.
    let scale: Vec<f64> = start_search
        .objectives
        .iter()
        .map(|v| {
            if v.is_finite() && v.abs() > 0.0 {
                v.abs()
            } else {
                1.0
            }
        })
        .collect();
    let to_x = |u: &[f64]| -> Vec<f64> {
        spec.free
            .iter()
            .zip(u)
            .map(|(f, t)| f.lo + t * (f.hi - f.lo))
            .collect()
    };
    let to_u: Vec<f64> = spec
        .free
        .iter()
        .zip(&start_x)
        .map(|(f, x)| (x - f.lo) / (f.hi - f.lo))
        .collect();
    let weights = if two {
        chebyshev_weights(PARETO_RUNS)
    } else {
        vec![1.0]
    };
    let per_run = (budget / weights.len()).max(1);
    let evaluated: Mutex<Vec<Evaluation>> = Mutex::new(vec![start_search.clone()]);
    let best_objective: Mutex<f64> = Mutex::new(if start_search.feasible() {
        start_search.objectives[0]
    } else {
        f64::NAN
    });
    let mut convergence = Vec::new();
    let mut stopped_because = Vec::new();
    let mut done_before = 0;
    let mut outcomes: Vec<SearchOutcome> = Vec::new();
    for (run, &w) in weights.iter().enumerate() {
        let fitness = |u: &[f64]| -> f64 {
            let Ok(e) = problem.evaluate(&to_x(u), Resolution::Search) else {
                return INFEASIBLE_FITNESS * 10.0;
            };
            let f = if e.feasible() {
                let normalised: Vec<f64> = e
                    .objectives
                    .iter()
                    .zip(&scale)
                    .map(|(v, s)| v / s)
                    .collect();
                if let Ok(mut b) = best_objective.lock()
                    && (b.is_nan() || e.objectives[0] < *b)
                {
                    *b = e.objectives[0];
                }
                if two {
                    scalarised([normalised[0], normalised[1]], w)
                } else {
                    normalised[0]
                }
            } else {
                INFEASIBLE_FITNESS + e.violation
            };
            if let Ok(mut all) = evaluated.lock() {
                all.push(e);
            }
            f
        };
        let outcome = minimise(
            &fitness,
            &to_u,
            per_run,
            spec.population,
            seed.wrapping_add(run as u64),
            &mut |g: &Generation| {
                let best = best_objective.lock().map_or(f64::NAN, |b| *b);
                progress(done_before + g.evaluations, budget, best);
                convergence.push(ConvergencePoint {
                    run,
                    weight: w,
                    evaluations: done_before + g.evaluations,
                    best_fitness: g.best_fitness,
                    best_objective: best,
                });
            },
        );
        done_before += outcome.evaluations;
        stopped_because.push(outcome.stopped_because.clone());
        outcomes.push(outcome);
    }
    let mut all = evaluated.into_inner().unwrap_or_default();
    // Candidates arrive in the order the threads finish: sort them so that what follows
    // does not depend on it.
    all.sort_by_key(sort_key);
    all.dedup_by(|a, b| a.x == b.x);
    let mut feasible: Vec<&Evaluation> = all.iter().filter(|e| e.feasible()).collect();
    let feasible_evaluations = feasible.len();
    if feasible.is_empty() {
        let least = all
            .iter()
            .min_by(|a, b| a.violation.total_cmp(&b.violation))
            .map_or_else(String::new, |e| {
                e.margins.broken(spec.max_extrapolation_share).join("; ")
            });
        return Err(OptimiseError::NoFeasible {
            evaluations: done_before,
            least,
        });
    }
    feasible.sort_by(|a, b| a.objectives[0].total_cmp(&b.objectives[0]));
    // The best that stays feasible on the procedure's own carpet (the extrapolation share
    // and the receivers with a level are the only constraints that depend on it).
    let mut chosen = None;
    for e in feasible.iter().take(FINAL_CANDIDATES) {
        let fine = problem.evaluate(&problem.rounded(&e.x), Resolution::Final)?;
        if fine.feasible() {
            chosen = Some(((*e).clone(), fine));
            break;
        }
    }
    let start_final = problem.evaluate(&start_x, Resolution::Final)?;
    let (best_search, best_final) = match chosen {
        Some(c) => c,
        None if start_final.feasible() => (start_search.clone(), start_final.clone()),
        None => {
            return Err(OptimiseError::NoFeasible {
                evaluations: done_before,
                least: format!(
                    "the {FINAL_CANDIDATES} best candidates of the search fail on the procedure's carpet; the procedure as given there: {}",
                    start_final
                        .margins
                        .broken(spec.max_extrapolation_share)
                        .join("; ")
                ),
            });
        }
    };
    let mut pareto_front = Vec::new();
    if two {
        let pairs: Vec<[f64; 2]> = feasible
            .iter()
            .map(|e| [e.objectives[0], e.objectives[1]])
            .collect();
        let front = non_dominated(&pairs);
        let picks: Vec<usize> = if front.len() <= MAX_FRONT_POINTS {
            front
        } else {
            (0..MAX_FRONT_POINTS)
                .map(|i| front[i * (front.len() - 1) / (MAX_FRONT_POINTS - 1)])
                .collect()
        };
        for i in picks {
            let fine = problem.evaluate(&problem.rounded(&feasible[i].x), Resolution::Final)?;
            if fine.feasible() {
                pareto_front.push(ParetoPoint {
                    x: fine.x.clone(),
                    objectives: [fine.objectives[0], fine.objectives[1]],
                });
            }
        }
        let fine_pairs: Vec<[f64; 2]> = pareto_front.iter().map(|p| p.objectives).collect();
        let keep = non_dominated(&fine_pairs);
        pareto_front = keep.into_iter().map(|i| pareto_front[i].clone()).collect();
    }
    Ok(OptimiseRun {
        start_search,
        start_final,
        best_search,
        best_final,
        evaluations: done_before,
        feasible_evaluations,
        stopped_because,
        convergence,
        pareto_front,
    })
}
