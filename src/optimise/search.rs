//! The search: CMA-ES (Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772,
//! 2016) from the `cmaes` crate, in the unit cube of the free coordinates' bounds.
//!
//! - The variables are `u = (x − lo)/(hi − lo)`; the search starts at the procedure's own
//!   `u₀` with step `σ₀` ([`INITIAL_STEP`]) and the default population
//!   `λ = 4 + ⌊3 ln n⌋` (at least [`MIN_POPULATION`]).
//! - Bounds: a sample outside the cube is evaluated at its projection onto the cube and its
//!   fitness gets `BOUND_PENALTY · |u − Π(u)|²` (Hansen's tutorial, appendix B, "boundary
//!   handling by penalisation"), so the distribution does not drift beyond a bound.
//! - Each generation's λ candidates are evaluated in parallel (rayon); the sampling is one
//!   seeded ChaCha stream and the ranking is a stable sort, so a seed gives the same search at
//!   any thread count.
//!
//! Why this crate: tried here beside `argmin`'s particle swarm on the 8-D Rosenbrock
//! function, `cmaes` 0.2 reached 1e-8 in 3770 evaluations; the swarm (40 particles) was at
//! 0.17 after 20 000 (docs/optimise.md).

use cmaes::{CMAESOptions, DVector, TerminationReason};
use serde::Serialize;
use std::sync::Mutex;

/// Initial step in the unit cube.
pub const INITIAL_STEP: f64 = 0.25;

/// Smallest population.
pub const MIN_POPULATION: usize = 8;

/// Penalty per squared unit-cube distance outside the bounds.
pub const BOUND_PENALTY: f64 = 1e3;

/// The default population `4 + ⌊3 ln n⌋`, at least [`MIN_POPULATION`].
pub fn default_population(dimension: usize) -> usize {
    (4 + (3.0 * (dimension.max(1) as f64).ln()).floor() as usize).max(MIN_POPULATION)
}

/// After each generation.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Generation {
    /// Generation number, from 1.
    pub generation: usize,
    /// Evaluations so far.
    pub evaluations: usize,
    /// The best fitness so far.
    pub best_fitness: f64,
    /// The step size σ.
    pub sigma: f64,
}

/// The outcome of a search.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct SearchOutcome {
    /// The best point, in the unit cube.
    pub best_u: Vec<f64>,
    /// Its fitness.
    pub best_fitness: f64,
    /// Evaluations made.
    pub evaluations: usize,
    /// One entry per generation.
    pub generations: Vec<Generation>,
    /// Why the search stopped.
    pub stopped_because: String,
}

/// Projection of `u` onto the unit cube and the squared distance it moved.
pub fn project_to_cube(u: &[f64]) -> (Vec<f64>, f64) {
    let p: Vec<f64> = u.iter().map(|v| v.clamp(0.0, 1.0)).collect();
    let d2 = u.iter().zip(&p).map(|(a, b)| (a - b) * (a - b)).sum();
    (p, d2)
}

/// Minimises `fitness` over the unit cube from `start` (clamped into it) with at most
/// `budget` evaluations, `population` candidates a generation (`None`: the default) and the
/// seed `seed`; `on_generation` is called after each generation. `fitness` must be a pure
/// function of its point for the search to be reproducible.
pub fn minimise(
    fitness: &(dyn Fn(&[f64]) -> f64 + Sync),
    start: &[f64],
    budget: usize,
    population: Option<usize>,
    seed: u64,
    on_generation: &mut dyn FnMut(&Generation),
) -> SearchOutcome {
    let n = start.len();
    let lambda = population.unwrap_or_else(|| default_population(n));
    let (start, _) = project_to_cube(start);
    // The best seen, fed from the (parallel) evaluations and read after each generation; ties
    // go to the smaller point, so the choice does not depend on the evaluation order.
    let best: Mutex<Option<(f64, Vec<f64>)>> = Mutex::new(None);
    let objective = |x: &DVector<f64>| -> f64 {
        let (p, d2) = project_to_cube(x.as_slice());
        let f = fitness(&p);
        let f = if f.is_finite() { f } else { f64::MAX / 4.0 };
        // The projection is a point evaluated like any other: it competes for the best with
        // its own fitness; the penalty only steers the distribution.
        if let Ok(mut b) = best.lock() {
            let better = match &*b {
                None => true,
                Some((v, q)) => {
                    f < *v || (f == *v && p.partial_cmp(q) == Some(std::cmp::Ordering::Less))
                }
            };
            if better {
                *b = Some((f, p));
            }
        }
        f + BOUND_PENALTY * d2
    };
    let built = CMAESOptions::new(start.clone(), INITIAL_STEP)
        .population_size(lambda)
        .max_function_evals(budget.max(lambda))
        .seed(seed)
        .build(&objective);
    let mut generations = Vec::new();
    let stopped_because = match built {
        Err(e) => format!("the search could not start: {e:?}"),
        Ok(mut state) => {
            let mut evaluations = 0;
            loop {
                let done = state.next_parallel();
                evaluations += lambda;
                let best_fitness = best
                    .lock()
                    .ok()
                    .and_then(|b| b.as_ref().map(|(v, _)| *v))
                    .unwrap_or(f64::INFINITY);
                let g = Generation {
                    generation: generations.len() + 1,
                    evaluations,
                    best_fitness,
                    sigma: state.sigma(),
                };
                on_generation(&g);
                generations.push(g);
                if let Some(data) = done {
                    break data
                        .reasons
                        .iter()
                        .map(|r| match r {
                            TerminationReason::MaxFunctionEvals => {
                                "the evaluation budget is spent".to_string()
                            }
                            other => format!("{other:?}"),
                        })
                        .collect::<Vec<_>>()
                        .join(", ");
                }
                if evaluations + lambda > budget.max(lambda) {
                    break "the evaluation budget is spent".to_string();
                }
            }
        }
    };
    let (best_fitness, best_u) = best
        .into_inner()
        .ok()
        .flatten()
        .unwrap_or((f64::INFINITY, start));
    SearchOutcome {
        best_u,
        best_fitness,
        evaluations: generations.last().map_or(0, |g| g.evaluations),
        generations,
        stopped_because,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn finds_the_minimum_of_a_shifted_ellipsoid() {
        // f(u) = Σ 10^(i) (u_i − c_i)², minimum 0 at c (inside the cube).
        let c = [0.3, 0.8, 0.55, 0.1];
        let f = |u: &[f64]| -> f64 {
            u.iter()
                .zip(&c)
                .enumerate()
                .map(|(i, (a, b))| 10f64.powi(i as i32) * (a - b) * (a - b))
                .sum()
        };
        let out = minimise(&f, &[0.5; 4], 3000, None, 3, &mut |_| {});
        for (a, b) in out.best_u.iter().zip(&c) {
            assert!((a - b).abs() < 1e-3, "{:?}", out.best_u);
        }
        assert!(out.best_fitness < 1e-6);
    }

    #[test]
    fn an_optimum_beyond_a_bound_is_found_on_the_bound() {
        // Minimum of (u0 − 1.4)² + (u1 − 0.2)² in the cube: u = (1, 0.2).
        let f = |u: &[f64]| (u[0] - 1.4).powi(2) + (u[1] - 0.2).powi(2);
        let out = minimise(&f, &[0.5, 0.5], 2000, None, 1, &mut |_| {});
        assert!((out.best_u[0] - 1.0).abs() < 1e-6, "{:?}", out.best_u);
        assert!((out.best_u[1] - 0.2).abs() < 1e-3, "{:?}", out.best_u);
    }

    #[test]
    fn a_seed_repeats_its_search_and_another_seed_does_not() {
        let f = |u: &[f64]| (u[0] - 0.7).powi(2) + 3.0 * (u[1] - 0.4).powi(2) + (u[0] * u[1]).sin();
        let a = minimise(&f, &[0.5, 0.5], 200, None, 9, &mut |_| {});
        let b = minimise(&f, &[0.5, 0.5], 200, None, 9, &mut |_| {});
        let c = minimise(&f, &[0.5, 0.5], 200, None, 10, &mut |_| {});
        assert_eq!(a, b);
        assert_ne!(a.best_u, c.best_u);
    }
}
