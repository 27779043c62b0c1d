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
//! factor on C_T around the best (× 0.25, 0.5, 2): 11 candidates, blended across
//! conditions in dB. The second stage also chooses the blend's domain
//! ([`crate::interpolation::BlendDomain::CANDIDATES`]: dB, pressure amplitude, energy, and
//! the ridge rule of widths 4 and 8 degrees of wake angle): the first stage's best and the
//! second stage's three candidates are scored in the four domains other than dB too (16
//! more candidates, at the cost of one more key index per flyover; the blends of one sample
//! share the conditions located for it). `--condition-blend`
//! fixes the domain (every candidate in it); with the metric given, the domain alone is
//! chosen among the five ([`choose_condition_blend`]).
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
use crate::acoustics::levels::{db_from_energy, energy_from_db_exp};
use crate::database::{
    ConditionBlendRecord, ConditionBlendScore, DirectivitySample, KeyMetric, KeyMetricRecord,
    KeyMetricScore,
};
use crate::footprint::PredictorParts;
use crate::interpolation::BlendDomain;
use rayon::prelude::*;

/// One candidate of the choice: a key metric, and the domain of the blend across
/// conditions (`None`: the predictor's own, as its database states).
#[derive(Debug, Clone, Copy, PartialEq)]
struct Candidate {
    metric: KeyMetric,
    domain: Option<BlendDomain>,
}

impl Candidate {
    fn in_domain(metric: KeyMetric, domain: BlendDomain) -> Candidate {
        Candidate {
            metric,
            domain: Some(domain),
        }
    }
}

/// A candidate's scores.
#[derive(Debug, Clone, Copy)]
struct Score {
    candidate: Candidate,
    sel_rms_db: f64,
    lamax_rms_db: f64,
    pairs: usize,
}

impl Score {
    /// The choice's criterion: the mean of the SEL and LAmax mean squares, dB².
    fn criterion(&self) -> f64 {
        0.5 * (self.sel_rms_db.powi(2) + self.lamax_rms_db.powi(2))
    }

    fn key_metric_score(&self) -> KeyMetricScore {
        KeyMetricScore {
            metric: self.candidate.metric,
            sel_rms_db: self.sel_rms_db,
            lamax_rms_db: self.lamax_rms_db,
            pairs: self.pairs,
        }
    }

    fn condition_blend_score(&self, domain: BlendDomain) -> ConditionBlendScore {
        ConditionBlendScore {
            metric: self.candidate.metric,
            domain,
            sel_rms_db: self.sel_rms_db,
            lamax_rms_db: self.lamax_rms_db,
            pairs: self.pairs,
        }
    }
}

/// Per microphone of one held-out flyover: `(Σ E measured, Σ E interpolated, max E
/// measured, max E interpolated)`.
type PairSums = Vec<[f64; 4]>;

/// Scores `metric` on `parts` (module documentation).
/// Blended across conditions as the database of `parts` states.
pub fn key_metric_score(parts: &PredictorParts, metric: &KeyMetric) -> KeyMetricScore {
    let candidate = Candidate {
        metric: *metric,
        domain: None,
    };
    scores_with_progress(parts, &[candidate], &|| {})
        .pop()
        .map_or(
            KeyMetricScore {
                metric: *metric,
                sel_rms_db: f64::NAN,
                lamax_rms_db: f64::NAN,
                pairs: 0,
            },
            |s| s.key_metric_score(),
        )
}

/// Scores every one of `candidates` on `parts`, one score each in order, each held-out
/// flyover's predictors in all their metrics built together, so that a condition located
/// at a sample's direction for one candidate is reused by the others (the predictors of
/// one fold hold the same conditions; only the key weights and the fill neighbours differ
/// between metrics, and only the last sum between blend domains); `held_out` is called
/// after each held-out flyover.
fn scores_with_progress(
    parts: &PredictorParts,
    candidates: &[Candidate],
    held_out: &(dyn Fn() + Sync),
) -> Vec<Score> {
    let db = parts.database();
    let mics = db.microphones.len();
    let folds: Vec<Vec<PairSums>> = (0..db.flights.len() as u32)
        .into_par_iter()
        .map(|f| {
            let sums = held_out_sums(parts, candidates, f, mics);
            held_out();
            sums
        })
        .collect();
    candidates
        .iter()
        .enumerate()
        .map(|(m, candidate)| {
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
            Score {
                candidate: *candidate,
                sel_rms_db: error_statistics(&sel).rms_db,
                lamax_rms_db: error_statistics(&lamax).rms_db,
                pairs: sel.len(),
            }
        })
        .collect()
}

/// The emission sums of held-out flyover `f` at each microphone, per candidate (all zero
/// for a candidate whose database without it has no predictor).
fn held_out_sums(
    parts: &PredictorParts,
    candidates: &[Candidate],
    f: u32,
    mics: usize,
) -> Vec<PairSums> {
    let mut sums = vec![vec![[0.0; 4]; mics]; candidates.len()];
    visit_held_out_in(parts, candidates, f, |m, h| {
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
    let mut band_energy = Vec::new();
    for s in db
        .hemispheres
        .iter()
        .filter(|h| h.flight == f)
        .flat_map(|h| h.samples.iter())
    {
        a_weighted_band_energies(s, a, &mut band_energy);
        let e = received_energy_of(s, &band_energy, |_| true);
        if let Some(p) = peak.get_mut(s.mic as usize) {
            *p = p.max(e);
        }
    }
    peak
}

/// `(E measured, E interpolated)` of sample `s` against the interpolated band levels
/// `blended`, A-weighted with spherical spreading over the bands both have; `band_energy`
/// the sample's A-weighted band energies ([`a_weighted_band_energies`]).
fn compared_energies(
    s: &DirectivitySample,
    band_energy: &[f64],
    a: &[f64],
    blended: &[f64],
) -> (f64, f64) {
    let measured = received_energy_of(s, band_energy, |b| blended[b].is_finite());
    let interpolated: f64 = (0..a.len())
        .filter(|&b| (s.levels_db[b] as f64).is_finite() && blended[b].is_finite())
        .map(|b| energy_from_db_exp(blended[b]) * a[b])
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
    let candidate = Candidate {
        metric: *metric,
        domain: None,
    };
    visit_held_out_in(parts, &[candidate], f, |_, h| visit(h));
}

/// [`visit_held_out`] for every one of `candidates` at once: `visit(m, sample)` for
/// candidate `candidates[m]`, each sample in every candidate before the next. The fold's
/// predictors in all the candidates' metrics are built together (one per distinct metric);
/// when they hold the same conditions ([`crate::footprint::Predictor::same_conditions`]:
/// only the key weights and the fill neighbours differ between metrics) a condition
/// located at a sample's direction for one candidate is reused by the others, and always
/// between candidates of one metric (they differ in the blend domain only).
fn visit_held_out_in(
    parts: &PredictorParts,
    candidates: &[Candidate],
    f: u32,
    mut visit: impl FnMut(usize, &HeldOutSample),
) {
    let db = parts.database();
    // The distinct metrics, and the candidates of each.
    let mut metrics: Vec<KeyMetric> = Vec::new();
    let mut by_metric: Vec<Vec<usize>> = Vec::new();
    for (m, c) in candidates.iter().enumerate() {
        match metrics.iter().position(|x| *x == c.metric) {
            Some(k) => by_metric[k].push(m),
            None => {
                metrics.push(c.metric);
                by_metric.push(vec![m]);
            }
        }
    }
    let predictors: Vec<Option<crate::footprint::Predictor>> = parts
        .without_flights_in_each(&[f], &metrics)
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
    let mut band_energy = Vec::new();
    for h in db.hemispheres.iter().filter(|h| h.flight == f) {
        let weights: Vec<Vec<(usize, f64)>> = predictors
            .iter()
            .map(|p| p.as_ref().map_or(Vec::new(), |p| p.locate(h.keys).weights))
            .collect();
        for s in h.samples.iter() {
            let Some(&peak) = peak.get(s.mic as usize) else {
                continue;
            };
            a_weighted_band_energies(s, a, &mut band_energy);
            if received_energy_of(s, &band_energy, |_| true) < TEN_DB_DOWN * peak {
                continue;
            }
            let p = s.direction().plane_point();
            scratch.forget_located();
            for (k, predictor) in predictors.iter().enumerate() {
                let Some(predictor) = predictor else {
                    continue;
                };
                if !shared && k > 0 {
                    scratch.forget_located();
                }
                // The candidates of this metric, one blend per domain from one pass over
                // the key's conditions.
                let of_k = &by_metric[k];
                let domains: Vec<BlendDomain> = of_k
                    .iter()
                    .map(|&m| {
                        candidates[m]
                            .domain
                            .unwrap_or_else(|| predictor.condition_blend())
                    })
                    .collect();
                scratch.set_condition_blends(&domains);
                predictor.blend_direction_shared(&weights[k], p, &mut scratch);
                for (j, &m) in of_k.iter().enumerate() {
                    let blended = if j == 0 {
                        scratch.blended()
                    } else {
                        &scratch.also_blended()[j - 1][..]
                    };
                    let (measured, interpolated) = compared_energies(s, &band_energy, a, blended);
                    if measured > 0.0 {
                        visit(
                            m,
                            &HeldOutSample {
                                sample: s,
                                hemisphere: h,
                                measured,
                                interpolated,
                                blended,
                                key_weights: &weights[k],
                                predictor,
                            },
                        );
                    }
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

/// The A-weighted band energies `10^{(L_b + A_b)/10}` of sample `s` into `out` (NaN where
/// the band has no data; `a`: the A-weighting energy factors).
fn a_weighted_band_energies(s: &DirectivitySample, a: &[f64], out: &mut Vec<f64>) {
    out.clear();
    out.extend(s.levels_db.iter().zip(a).map(|(&l, &ab)| {
        if l.is_finite() {
            energy_from_db_exp(l as f64) * ab
        } else {
            f64::NAN
        }
    }));
}

/// A-weighted energy received from sample `s` with spherical spreading,
/// `Σ_b 10^{(L_b + A_b)/10} / d²` over the bands with data that `keep` accepts, from the
/// sample's A-weighted band energies ([`a_weighted_band_energies`]); 0 without any.
fn received_energy_of(
    s: &DirectivitySample,
    band_energy: &[f64],
    keep: impl Fn(usize) -> bool,
) -> f64 {
    let e: f64 = band_energy
        .iter()
        .enumerate()
        .filter(|&(b, e)| !e.is_nan() && keep(b))
        .map(|(_, &e)| e)
        .sum();
    let e = e / spreading(s);
    if e.is_finite() { e } else { 0.0 }
}

/// The key metric and the blend across conditions a cross-validation chose (or that
/// were given), each with its table of candidates.
#[derive(Debug, Clone, PartialEq)]
pub struct InterpolationChoice {
    /// The key metric and the candidates scored in the key-metric table's domain.
    pub key_metric: KeyMetricRecord,
    /// The blend domain and the candidates scored in the other domains.
    pub condition_blend: ConditionBlendRecord,
}

/// The key metric and the blend across conditions of the database of `parts`: each the
/// one given (`Some`), or chosen by cross-validation where `None` ([`choose_key_metric`],
/// with the domain given or not; [`choose_condition_blend`] at a given metric). Errors as
/// those.
pub fn choose_interpolation(
    parts: &PredictorParts,
    metric: Option<KeyMetric>,
    domain: Option<BlendDomain>,
    progress: bool,
) -> Result<InterpolationChoice, ValidationError> {
    let Some(metric) = metric else {
        return choose_key_metric(parts, domain, progress);
    };
    let condition_blend = match domain {
        None => choose_condition_blend(parts, metric, progress)?,
        Some(domain) => ConditionBlendRecord {
            domain,
            selection: Vec::new(),
        },
    };
    Ok(InterpolationChoice {
        key_metric: KeyMetricRecord {
            metric,
            selection: Vec::new(),
        },
        condition_blend,
    })
}

/// The domains other than dB in which the second stage also scores its candidates: the
/// amplitude, the energy and the two ridge rules ([`BlendDomain::CANDIDATES`]).
const OTHER_DOMAINS: [BlendDomain; 4] = [
    BlendDomain::CANDIDATES[1],
    BlendDomain::CANDIDATES[2],
    BlendDomain::CANDIDATES[3],
    BlendDomain::CANDIDATES[4],
];

/// Chooses the metric of the database of `parts` and, unless `domain` fixes it, the blend
/// across conditions (module documentation; its conditions pooled as the predictions will
/// pool them): the first stage's candidates ([`KeyMetric::first_stage`]) in dB (or in
/// `domain`), then the second stage around the best of them
/// ([`KeyMetric::second_stage`]), with the first stage's best, in the five domains (or in
/// `domain`), with a progress bar on stderr when `progress`. Errors when fewer than two
/// flyovers can be held out.
pub fn choose_key_metric(
    parts: &PredictorParts,
    domain: Option<BlendDomain>,
    progress: bool,
) -> Result<InterpolationChoice, ValidationError> {
    let bar = choice_bar(parts, 2, "two stages of candidates", progress)?;
    let base = domain.unwrap_or(BlendDomain::Decibel);
    let first: Vec<Candidate> = KeyMetric::first_stage()
        .into_iter()
        .map(|m| Candidate::in_domain(m, base))
        .collect();
    let mut scores = scores_with_progress(parts, &first, &|| bar.inc(1));
    if let Some(best) = best_of(&scores) {
        let best = best.candidate.metric;
        bar.set_message(format!("best {best}"));
        let mut second: Vec<Candidate> = best
            .second_stage()
            .into_iter()
            .map(|m| Candidate::in_domain(m, base))
            .collect();
        if domain.is_none() {
            for d in OTHER_DOMAINS {
                second.extend(
                    std::iter::once(best)
                        .chain(best.second_stage())
                        .map(|m| Candidate::in_domain(m, d)),
                );
            }
        }
        scores.extend(scores_with_progress(parts, &second, &|| bar.inc(1)));
    }
    bar.finish_and_clear();
    let best = best_of(&scores).ok_or_else(nothing_interpolated)?;
    let in_base = |s: &&Score| s.candidate.domain == Some(base);
    Ok(InterpolationChoice {
        key_metric: KeyMetricRecord {
            metric: best.candidate.metric,
            selection: scores
                .iter()
                .filter(in_base)
                .map(Score::key_metric_score)
                .collect(),
        },
        condition_blend: ConditionBlendRecord {
            domain: best.candidate.domain.unwrap_or(base),
            selection: scores
                .iter()
                .filter(|s| !in_base(s))
                .filter_map(|s| s.candidate.domain.map(|d| s.condition_blend_score(d)))
                .collect(),
        },
    })
}

/// Chooses the blend across conditions of the database of `parts` in the given `metric`:
/// the five domains ([`BlendDomain::CANDIDATES`]) scored as the key metric's candidates
/// are (module documentation), the smallest criterion chosen (ties: the earlier in
/// [`BlendDomain::CANDIDATES`]). Errors as
/// [`choose_key_metric`].
pub fn choose_condition_blend(
    parts: &PredictorParts,
    metric: KeyMetric,
    progress: bool,
) -> Result<ConditionBlendRecord, ValidationError> {
    let bar = choice_bar(parts, 1, "five blend domains", progress)?;
    let candidates: Vec<Candidate> = BlendDomain::CANDIDATES
        .into_iter()
        .map(|d| Candidate::in_domain(metric, d))
        .collect();
    let scores = scores_with_progress(parts, &candidates, &|| bar.inc(1));
    bar.finish_and_clear();
    let best = best_of(&scores).ok_or_else(nothing_interpolated)?;
    Ok(ConditionBlendRecord {
        domain: best.candidate.domain.unwrap_or_default(),
        selection: scores
            .iter()
            .filter_map(|s| s.candidate.domain.map(|d| s.condition_blend_score(d)))
            .collect(),
    })
}

/// The candidate of the smallest finite criterion, the earlier of equal ones.
fn best_of(scores: &[Score]) -> Option<&Score> {
    scores
        .iter()
        .filter(|s| s.criterion().is_finite())
        .fold(None, |best: Option<&Score>, s| match best {
            Some(b) if b.criterion() <= s.criterion() => Some(b),
            _ => Some(s),
        })
}

fn nothing_interpolated() -> ValidationError {
    ValidationError::Nothing("no held-out flyover had a sample the others could interpolate".into())
}

/// The choice's progress bar over `passes` passes of the held-out flyovers (hidden unless
/// `progress`); errors when fewer than two flyovers can be held out.
fn choice_bar(
    parts: &PredictorParts,
    passes: u64,
    what: &str,
    progress: bool,
) -> Result<indicatif::ProgressBar, ValidationError> {
    let flyovers = parts.database().flights.len();
    if flyovers < 2 {
        return Err(ValidationError::TooFewFlyovers {
            grain: "key-metric".into(),
            flyovers,
        });
    }
    let bar = if progress {
        indicatif::ProgressBar::new(passes * flyovers as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(&format!(
            "key metric [{{bar:30}}] {{pos}}/{{len}} held-out flyovers ({what}) \
             {{elapsed}} (eta {{eta}}) {{msg}}"
        ))
        .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
        .progress_chars("=> "),
    );
    Ok(bar)
}
