//! The search: CMA-ES (Hansen, "The CMA Evolution Strategy: A Tutorial", arXiv:1604.00772,
//! 2016) from the `cmaes` crate, in the unit cube of the free coordinates' bounds.
//!
//! - The variables are `u = (x − lo)/(hi − lo)`; the search starts at the procedure's own
//!   `u₀` with step `σ₀` ([`INITIAL_STEP`]) and the default population
//!   `λ = 4 + ⌊3 ln n⌋` (at least [`MIN_POPULATION`]).
//! - Bounds: a sample outside the cube is evaluated at its projection onto the cube and its
//!   fitness gets `BOUND_PENALTY · |u − Π(u)|²` (Hansen's tutorial, appendix B, "boundary
//!   handling by penalisation"), so the distribution does not drift beyond a bound.
//! - Restarts (IPOP-CMA-ES, Auger and Hansen, "A restart CMA evolution strategy with
//!   increasing population size", CEC 2005): when a run converges (its own stopping
//!   criteria: flat fitness, step below tolerance, stagnation) with budget left, the search
//!   starts again from a seeded uniform point of the cube with twice the population, until
//!   the budget is spent. The best over all runs is the answer.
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
    /// Restarts made (IPOP: after a run converged with budget left).
    pub restarts: usize,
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
    let mut generations: Vec<Generation> = Vec::new();
    let mut reasons: Vec<String> = Vec::new();
    let mut evaluations = 0;
    let mut restarts = 0;
    let mut stream = seed ^ 0x5851_F42D_4C95_7F2D;
    let cap = budget.max(lambda);
    loop {
        // IPOP: each restart doubles the population and starts from a seeded uniform point.
        let lambda_k = lambda.saturating_mul(1 << restarts.min(20));
        if restarts > 0 && evaluations + lambda_k > cap {
            break;
        }
        let start_k: Vec<f64> = if restarts == 0 {
            start.clone()
        } else {
            (0..n).map(|_| unit_uniform(&mut stream)).collect()
        };
        let built = CMAESOptions::new(start_k, INITIAL_STEP)
            .population_size(lambda_k)
            .max_function_evals(cap - evaluations)
            .seed(seed.wrapping_add(restarts as u64))
            .build(&objective);
        let mut state = match built {
            Ok(state) => state,
            Err(e) => {
                reasons.push(format!("the search could not start: {e:?}"));
                break;
            }
        };
        let (reason, budget_spent) = loop {
            let done = state.next_parallel();
            evaluations += lambda_k;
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
                let spent = data
                    .reasons
                    .iter()
                    .any(|r| matches!(r, TerminationReason::MaxFunctionEvals));
                let text = data
                    .reasons
                    .iter()
                    .map(|r| match r {
                        TerminationReason::MaxFunctionEvals => {
                            "the evaluation budget is spent".to_string()
                        }
                        other => format!("converged ({other:?})"),
                    })
                    .collect::<Vec<_>>()
                    .join(", ");
                break (text, spent);
            }
            if evaluations + lambda_k > cap {
                break ("the evaluation budget is spent".to_string(), true);
            }
        };
        reasons.push(if restarts == 0 {
            reason
        } else {
            format!("restart {restarts} (population {lambda_k}): {reason}")
        });
        if budget_spent {
            break;
        }
        restarts += 1;
    }
    let stopped_because = reasons.join("; ");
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
        restarts,
        stopped_because,
    }
}

/// A uniform number in [0, 1) from a SplitMix64 stream (Steele, Lea and Flood 2014,
/// "Fast splittable pseudorandom number generators", OOPSLA): the restart points, seeded.
fn unit_uniform(state: &mut u64) -> f64 {
    *state = state.wrapping_add(0x9E37_79B9_7F4A_7C15);
    let mut z = *state;
    z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
    z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
    z ^= z >> 31;
    (z >> 11) as f64 / (1u64 << 53) as f64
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

    /// Rastrigin's function (local minima a unit of `x` apart in each coordinate, the
    /// global one 0 at `c`) from a start several basins away: the first run converges in a
    /// neighbouring basin (0.995), the restarts with growing populations find the global
    /// minimum.
    #[test]
    fn restarts_find_the_global_minimum_of_a_multimodal_function() {
        let c = [0.31, 0.64];
        let f = |u: &[f64]| -> f64 {
            u.iter()
                .zip(&c)
                .map(|(a, b)| {
                    let x = 10.0 * (a - b);
                    x * x - 10.0 * (2.0 * std::f64::consts::PI * x).cos() + 10.0
                })
                .sum()
        };
        let out = minimise(&f, &[0.9, 0.05], 20_000, None, 5, &mut |_| {});
        assert!(
            out.best_fitness < 1e-6,
            "{} at {:?}",
            out.best_fitness,
            out.best_u
        );
        for (a, b) in out.best_u.iter().zip(&c) {
            assert!((a - b).abs() < 1e-4, "{:?}", out.best_u);
        }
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
