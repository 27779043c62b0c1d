//! The key metric chosen by cross-validation over the campaign's flyovers.
//!
//! A database's [`KeyMetric`] (the space its key index triangulates the emission keys
//! in; `database::KeyMetric`) is chosen among candidates by leave-one-flyover-out at the
//! emission: for each flyover `f`, the predictor of the database without `f` (built from
//! shared parts, [`PredictorParts::without_flights_in`]) interpolates, at the key and
//! in the direction of every directivity sample of `f`, the band levels at 1 m that `f`
//! measured there. No propagation is run: each sample's A-weighted band energy
//! `E = Σ_b 10^{(L_b + A_b)/10} / d²` (over the bands where both the measurement and the
//! interpolation have data; `d` the sample's emission distance, so that spherical spreading
//! weights the directions as they weigh at the microphone) is summed and maximised over
//! the flyover's instants at each microphone, which gives per (flyover, microphone) an
//! SEL proxy `10 lg Σ E` and an LAmax proxy `10 lg max E` (the emission instants are a
//! uniform step apart, so the sum is SEL's up to a constant, which cancels in the error).
//! The error of a pair is the interpolated proxy minus the measured one; each candidate
//! scores the rms over pairs, and the candidate with the smallest mean of the SEL and
//! LAmax mean squares is chosen (ties: the earlier candidate, the seed first), in two
//! stages: the first coordinate and its factor (`α_TPP` or `ε_w`, × 1, 2, 4, 8), then the
//! factor on C_T around the best (× 0.25, 0.5, 2): 11 candidates.
//!
//! This is leave-one-out itself without the propagation, which every candidate shares:
//! it ranks the candidates by the database-support error that leave-one-out measures, at
//! a cost of one key index per (candidate, flyover) and one blend per sample.
//!
//! Stated departure: `validate` chooses the metric once on the whole campaign and then
//! holds each flyover out of the database in that metric, so the held-out flyover took
//! part in choosing three numbers (the coordinate and two factors among 11 candidates); nested cross-validation would choose per fold at 40-200 times the cost.

use super::ValidationError;
use super::residuals::error_statistics;
use crate::acoustics::levels::{db_from_energy, energy_from_db};
use crate::database::{DirectivitySample, KeyMetric, KeyMetricRecord, KeyMetricScore};
use crate::footprint::PredictorParts;
use rayon::prelude::*;

/// Per microphone of one held-out flyover: `(Σ E measured, Σ E interpolated, max E
/// measured, max E interpolated)`.
type PairSums = Vec<[f64; 4]>;

/// Scores `metric` on `parts` (module documentation).
pub fn key_metric_score(parts: &PredictorParts, metric: &KeyMetric) -> KeyMetricScore {
    key_metric_scores(parts, std::slice::from_ref(metric))
        .pop()
        .unwrap_or(KeyMetricScore {
            metric: *metric,
            sel_rms_db: f64::NAN,
            lamax_rms_db: f64::NAN,
            pairs: 0,
        })
}

/// Scores every one of `metrics` on `parts`, one score each in order: as
/// [`key_metric_score`] of each, with each held-out flyover's predictors in all of them
/// built together, so that a condition located at a sample's direction for one metric is
/// reused by the others (the predictors of one fold hold the same conditions; only the
/// key weights and the fill neighbours differ between metrics).
pub fn key_metric_scores(parts: &PredictorParts, metrics: &[KeyMetric]) -> Vec<KeyMetricScore> {
    scores_with_progress(parts, metrics, &|| {})
}

/// [`key_metric_scores`], calling `held_out` after each held-out flyover.
fn scores_with_progress(
    parts: &PredictorParts,
    metrics: &[KeyMetric],
    held_out: &(dyn Fn() + Sync),
) -> Vec<KeyMetricScore> {
    let db = parts.database();
    let mics = db.microphones.len();
    let folds: Vec<Vec<PairSums>> = (0..db.flights.len() as u32)
        .into_par_iter()
        .map(|f| {
            let sums = held_out_sums(parts, metrics, f, mics);
            held_out();
            sums
        })
        .collect();
    metrics
        .iter()
        .enumerate()
        .map(|(m, metric)| {
            let mut sel = Vec::new();
            let mut lamax = Vec::new();
            for sums in folds.iter().map(|fold| &fold[m]) {
                for s in sums {
                    if s.iter().all(|&v| v > 0.0 && v.is_finite()) {
                        sel.push(db_from_energy(s[1] / s[0]));
                        lamax.push(db_from_energy(s[3] / s[2]));
                    }
                }
            }
            KeyMetricScore {
                metric: *metric,
                sel_rms_db: error_statistics(&sel).rms_db,
                lamax_rms_db: error_statistics(&lamax).rms_db,
                pairs: sel.len(),
            }
        })
        .collect()
}

/// The emission sums of held-out flyover `f` at each microphone, per metric (all zero for
/// a metric whose database without it has no predictor).
fn held_out_sums(
    parts: &PredictorParts,
    metrics: &[KeyMetric],
    f: u32,
    mics: usize,
) -> Vec<PairSums> {
    let mut sums = vec![vec![[0.0; 4]; mics]; metrics.len()];
    visit_held_out_in(parts, metrics, f, |m, h| {
        if let Some(pair) = sums[m].get_mut(h.sample.mic as usize) {
            pair[0] += h.measured;
            pair[1] += h.interpolated;
            pair[2] = pair[2].max(h.measured);
            pair[3] = pair[3].max(h.interpolated);
        }
    });
    sums
}

/// The measured peak A-weighted energy at each microphone over flyover `f`'s samples,
/// every band with data counted (the samples more than 10 dB below it are not compared).
fn measured_peaks(db: &crate::database::Database, f: u32, a: &[f64]) -> Vec<f64> {
    let mut peak = vec![0.0f64; db.microphones.len()];
    for s in db
        .hemispheres
        .iter()
        .filter(|h| h.flight == f)
        .flat_map(|h| h.samples.iter())
    {
        let e = received_energy(s, a, |_| true);
        if let Some(p) = peak.get_mut(s.mic as usize) {
            *p = p.max(e);
        }
    }
    peak
}

/// `(E measured, E interpolated)` of sample `s` against the interpolated band levels
/// `blended`, A-weighted with spherical spreading over the bands both have.
fn compared_energies(s: &DirectivitySample, a: &[f64], blended: &[f64]) -> (f64, f64) {
    let measured = received_energy(s, a, |b| blended[b].is_finite());
    let interpolated: f64 = (0..a.len())
        .filter(|&b| (s.levels_db[b] as f64).is_finite() && blended[b].is_finite())
        .map(|b| energy_from_db(blended[b]) * a[b])
        .sum::<f64>()
        / spreading(s);
    (measured, interpolated)
}

/// Calls `visit(sample, E measured, E interpolated)` for each directivity sample of
/// held-out flyover `f` within 10 dB of its microphone's measured peak, interpolated by
/// the database without `f` in `metric` (module documentation; nothing when that database
/// has no predictor). Both energies are A-weighted, with spherical spreading, over the
/// bands both have; samples without such a band are skipped.
pub(crate) fn for_each_held_out_sample(
    parts: &PredictorParts,
    metric: &KeyMetric,
    f: u32,
    mut visit: impl FnMut(&DirectivitySample, f64, f64),
) {
    visit_held_out(parts, metric, f, |h| {
        visit(h.sample, h.measured, h.interpolated)
    });
}

/// One held-out directivity sample ([`visit_held_out`]).
pub(crate) struct HeldOutSample<'a> {
    /// The sample (its band levels at 1 m).
    pub sample: &'a DirectivitySample,
    /// The hemisphere (emission instant) it belongs to.
    pub hemisphere: &'a crate::database::Hemisphere,
    /// A-weighted energy measured (over the bands both have).
    pub measured: f64,
    /// A-weighted energy interpolated.
    pub interpolated: f64,
    /// The interpolated band levels at 1 m, dB (`NaN`: no data).
    pub blended: &'a [f64],
    /// The key weights `(condition, weight)` of the sample's instant.
    pub key_weights: &'a [(usize, f64)],
    /// The predictor of the database without the flyover (its conditions' members index
    /// the hemispheres left, in order).
    pub predictor: &'a crate::footprint::Predictor,
}

/// As [`for_each_held_out_sample`], with the interpolated bands and the key weights.
pub(crate) fn visit_held_out(
    parts: &PredictorParts,
    metric: &KeyMetric,
    f: u32,
    mut visit: impl FnMut(&HeldOutSample),
) {
    visit_held_out_in(parts, std::slice::from_ref(metric), f, |_, h| visit(h));
}

/// [`visit_held_out`] in every one of `metrics` at once: `visit(m, sample)` for metric
/// `metrics[m]`, each sample in every metric before the next. The fold's predictors in
/// all the metrics are built together; when they hold the same conditions
/// ([`crate::footprint::Predictor::same_conditions`]: only the key weights and the fill
/// neighbours differ between metrics) a condition located at a sample's direction for one
/// metric is reused by the others.
fn visit_held_out_in(
    parts: &PredictorParts,
    metrics: &[KeyMetric],
    f: u32,
    mut visit: impl FnMut(usize, &HeldOutSample),
) {
    let db = parts.database();
    let predictors: Vec<Option<crate::footprint::Predictor>> = parts
        .without_flights_in_each(&[f], metrics)
        .into_iter()
        .map(Result::ok)
        .collect();
    let Some(first) = predictors.iter().flatten().next() else {
        return;
    };
    let shared = predictors
        .iter()
        .flatten()
        .all(|p| first.same_conditions(p));
    let a = first.a_weighting_energy();
    let peak = measured_peaks(db, f, a);
    let mut scratch = first.blend_scratch();
    for h in db.hemispheres.iter().filter(|h| h.flight == f) {
        let weights: Vec<Vec<(usize, f64)>> = predictors
            .iter()
            .map(|p| p.as_ref().map_or(Vec::new(), |p| p.locate(h.keys).weights))
            .collect();
        for s in h.samples.iter() {
            let Some(&peak) = peak.get(s.mic as usize) else {
                continue;
            };
            if received_energy(s, a, |_| true) < TEN_DB_DOWN * peak {
                continue;
            }
            let p = s.direction().plane_point();
            scratch.forget_located();
            for (m, predictor) in predictors.iter().enumerate() {
                let Some(predictor) = predictor else {
                    continue;
                };
                if !shared {
                    scratch.forget_located();
                }
                let (blended, ..) = predictor.blend_direction_shared(&weights[m], p, &mut scratch);
                let (measured, interpolated) = compared_energies(s, a, blended);
                if measured > 0.0 {
                    visit(
                        m,
                        &HeldOutSample {
                            sample: s,
                            hemisphere: h,
                            measured,
                            interpolated,
                            blended,
                            key_weights: &weights[m],
                            predictor,
                        },
                    );
                }
            }
        }
    }
}

/// The energy ratio 10 dB down from the peak: the samples of a microphone that SEL's
/// 10 dB-down integration keeps (ICAO Annex 16 Vol. I App. 2, the duration correction's
/// interval).
const TEN_DB_DOWN: f64 = 0.1;

/// `d²` of a sample, NaN when the distance is not positive: spherical spreading from the
/// 1 m sphere as an energy ratio, `10^{A_div/10}` with `A_div = 20 lg(d / 1 m)`
/// ([`crate::acoustics::spreading::spherical_spreading_db`]).
fn spreading(s: &DirectivitySample) -> f64 {
    let d = s.distance_m as f64;
    if d > 0.0 { d * d } else { f64::NAN }
}

/// A-weighted energy received from sample `s` with spherical spreading,
/// `Σ_b 10^{(L_b + A_b)/10} / d²` over the bands with data that `keep` accepts (`a`: the
/// A-weighting energy factors); 0 without any.
fn received_energy(s: &DirectivitySample, a: &[f64], keep: impl Fn(usize) -> bool) -> f64 {
    let e: f64 = s
        .levels_db
        .iter()
        .zip(a)
        .enumerate()
        .filter(|&(b, (l, _))| l.is_finite() && keep(b))
        .map(|(_, (&l, &ab))| energy_from_db(l as f64) * ab)
        .sum();
    let e = e / spreading(s);
    if e.is_finite() { e } else { 0.0 }
}

/// Chooses the metric of the database of `parts` (module documentation; its conditions
/// pooled as the predictions will pool them): the first stage's candidates
/// ([`KeyMetric::first_stage`]), then the second stage around the best of them
/// ([`KeyMetric::second_stage`]), with a progress bar on stderr when `progress`. Errors
/// when fewer than two flyovers can be held out.
pub fn choose_key_metric(
    parts: &PredictorParts,
    progress: bool,
) -> Result<KeyMetricRecord, ValidationError> {
    let flyovers = parts.database().flights.len();
    if flyovers < 2 {
        return Err(ValidationError::TooFewFlyovers {
            grain: "key-metric".into(),
            flyovers,
        });
    }
    let first = KeyMetric::first_stage();
    let bar = if progress {
        indicatif::ProgressBar::new(2 * flyovers as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(
            "key metric [{bar:30}] {pos}/{len} held-out flyovers (two stages of candidates) \
             {elapsed} (eta {eta}) {msg}",
        )
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    let mut selection: Vec<KeyMetricScore> = Vec::new();
    let mut best: Option<(f64, KeyMetric)> = None;
    let mut evaluate = |candidates: &[KeyMetric], best: &mut Option<(f64, KeyMetric)>| {
        for score in scores_with_progress(parts, candidates, &|| bar.inc(1)) {
            let metric = &score.metric;
            let criterion = 0.5 * (score.sel_rms_db.powi(2) + score.lamax_rms_db.powi(2));
            if criterion.is_finite() && best.is_none_or(|(c, _)| criterion < c) {
                *best = Some((criterion, *metric));
                bar.set_message(format!("best {metric}"));
            }
            selection.push(score);
        }
    };
    evaluate(&first, &mut best);
    if let Some((_, stage_best)) = best {
        evaluate(&stage_best.second_stage(), &mut best);
    }
    bar.finish_and_clear();
    let (_, metric) = best.ok_or_else(|| {
        ValidationError::Nothing(
            "no held-out flyover had a sample the others could interpolate".into(),
        )
    })?;
    Ok(KeyMetricRecord { metric, selection })
}
