//! Attribution: which candidate variable explains the residuals, estimated across flyovers.
//!
//! For every variable of a [`ResidualTable`], a one-variable model of the residual is fitted
//! and scored by **grouped cross-validation over flyovers**: the flyovers present are put in
//! `K` folds (round robin in flyover order); the model used on the samples of fold `k` is
//! fitted on the other folds only, so a fit is never scored on the flyover it was made from.
//!
//! - **Continuous** variables: binned means over `B` quantile bins of the variable (edges
//!   from the variable's own distribution, which holds no residual information; samples
//!   where the variable is not defined form one more bin);
//! - **categorical** variables (microphone, ground type, band, outside-hull flag): group
//!   means.
//!
//! Each bin or group mean is shrunk towards the training mean as if it held
//! `shrinkage` more samples at that mean: `r̂_b = m + (S_b − n_b m)/(n_b + λ)`. The statistic
//! is the **cross-validated explained fraction of residual variance**
//!
//! `EF = 1 − Σ (r − r̂_b)² / Σ (r − m)²`
//!
//! with both sums over out-of-fold predictions (`m` = the training-fold mean, so a constant
//! bias is never attributed to a variable). `EF` is near 0 for a variable that carries no
//! information and can be slightly negative. A high-cardinality categorical variable
//! (microphone id) cannot explain per-flyover noise, because its group means are fitted on
//! other flyovers; what it explains is a per-microphone offset that repeats from flyover to
//! flyover. As a second guard each variable is also scored with its values permuted among
//! the samples (seeded, [`AttributionOptions::permutations`] times; a flight-level variable,
//! constant within each flyover, is permuted among the flyovers instead, so that the
//! baseline keeps the flyover clustering): the permutation baseline, which a real
//! dependence must clearly exceed. Last, what a variable explains must be **material**:
//! `sqrt(EF · var)`, the rms in dB of the residual it accounts for, must reach
//! [`AttributionOptions::min_explained_rms_db`] (default [`MATERIALITY_FLOOR_DB`], 0.5 dB,
//! the order of a flyover level's repeatability in flight tests): a 0.3 dB pattern that
//! thousands of samples make detectable is not a missing effect (`significant` needs all
//! three).
//!
//! ```
//! use hemiprint::effects::Variable;
//! use hemiprint::validation::{
//!     AttributionOptions, FlyoverInfo, Grain, ResidualSample, ResidualTable, VariableColumn,
//!     attribute, share_values,
//! };
//! // 20 flyovers x 50 frames; residual = 2 dB * sign(pitch rate).
//! let mut t = ResidualTable::default();
//! t.variables = vec![VariableColumn::continuous(Variable::PitchRate, "deg/s"),
//!                    VariableColumn::continuous(Variable::Mass, "kg")];
//! for f in 0..20u16 {
//!     t.flyovers.push(FlyoverInfo { id: format!("F{f}"), description: "level".into(),
//!                                   flight_type: "level".into(), t0_s: 0.0 });
//!     for i in 0..50 {
//!         let q = ((f * 50 + i) as f64 * 0.7).sin() * 10.0;
//!         t.samples.push(ResidualSample::new(Grain::La, f, 0, i as f64, 0.0,
//!             2.0 * q.signum(), share_values(&[q, 2000.0 + f as f64])));
//!     }
//! }
//! let a = attribute(&t, Grain::La, &AttributionOptions::default()).unwrap();
//! assert_eq!(a.ranking[0].variable_id, Variable::PitchRate);
//! assert!(a.ranking[0].explained_fraction > 0.9);
//! ```

use super::ValidationError;
use super::residuals::{Grain, ResidualTable, VariableKind};
use crate::effects::Variable;
use serde::{Deserialize, Serialize};

/// Options of the attribution.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AttributionOptions {
    /// Number of cross-validation folds over flyovers (capped at the number of flyovers;
    /// default 10).
    pub folds: usize,
    /// Quantile bins of a continuous variable (default 10).
    pub bins: usize,
    /// Shrinkage `λ` of a bin mean towards the training mean, in samples (default 5).
    pub shrinkage: f64,
    /// Permutations for the baseline (default 3).
    pub permutations: usize,
    /// Seed of the permutations.
    pub seed: u64,
    /// At most this many samples are used (a deterministic stride subsample beyond;
    /// default 200 000).
    pub max_samples: usize,
    /// A variable is `significant` when its explained fraction is at least this (default
    /// 0.02) ...
    pub min_fraction: f64,
    /// ... and exceeds the largest permutation fraction by at least this (default 0.01)
    /// ...
    pub min_margin: f64,
    /// ... and what it explains, `sqrt(EF · var)` in dB rms
    /// ([`VariableAttribution::explained_rms_db`]), is at least this **materiality floor**
    /// (default [`MATERIALITY_FLOOR_DB`] = 0.5 dB): a pattern smaller than the measurement's
    /// own repeatability is not a missing effect a user could act on, however many samples
    /// make it statistically detectable.
    pub min_explained_rms_db: f64,
    /// Parsimony between nested variables (default 0.8): a significant variable that is a
    /// function of a finer categorical one (ground type and microphone height are functions
    /// of the microphone id) is ranked before it when it explains at least this fraction of
    /// the finer one's share; the finer one is then reported as its refinement.
    pub parsimony: f64,
}

/// Default materiality floor of a significant variable: the rms of the residual it
/// explains, `sqrt(EF · var)`, must be at least this, dB.
///
/// The figure is the order of the repeatability of one flyover's level in a flight test:
/// - the noise certification of helicopters (ICAO Annex 16 Vol. I, Chapter 8/11 and their
///   appendices; the Environmental Technical Manual, Doc 9501 Vol. I; 14 CFR Part 36
///   Appendices H and J) accepts a certified level when the 90 % confidence interval of the
///   mean of at least six valid flyovers is within ±1.5 dB. With `n = 6`, the interval's
///   half-width `t(0.95, 5) s / sqrt(6) = 0.82 s <= 1.5 dB` admits a flyover-to-flyover
///   standard deviation `s` up to 1.8 dB, and the standard error of the mean it certifies is
///   up to `1.5 / 2.015 = 0.74 dB`;
/// - the measurement chain alone (a class 1 sound calibrator, IEC 60942, is allowed
///   ±0.4 dB; a class 1 sound level meter, IEC 61672-1:2013, ±0.7 dB at 1 kHz) differs by
///   a few tenths of a dB from microphone to microphone and day to day.
///
/// 0.5 dB is a stated choice below both: a pattern explaining less than that (e.g. a
/// 0.25 dB rms Doppler-factor pattern left by the interpolation in the clean hidden-effect
/// campaign, THEORY.md section 12) is within what repeated measurements of the same
/// flyover would differ by, while every missing effect of the hidden-effect tests explains
/// 1.2-4.3 dB rms. It is a floor on an absolute level, not a fraction: with a small total
/// error a large fraction can still be immaterial.
pub const MATERIALITY_FLOOR_DB: f64 = 0.5;

impl Default for AttributionOptions {
    fn default() -> Self {
        AttributionOptions {
            folds: 10,
            bins: 10,
            shrinkage: 5.0,
            permutations: 3,
            seed: 0x5eed_0007,
            max_samples: 200_000,
            min_fraction: 0.02,
            min_margin: 0.01,
            min_explained_rms_db: MATERIALITY_FLOOR_DB,
            parsimony: 0.8,
        }
    }
}

/// One point of a residual curve: the mean residual in one bin or group (fitted on every
/// sample; the curve is for reading, the ranking is cross-validated).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CurvePoint {
    /// Bin or group label (`"12.3 .. 15.0"`, a microphone id, `"undefined"`).
    pub label: String,
    /// Mean of the variable in the bin (continuous) or the category index (categorical);
    /// `NaN` for the undefined bin.
    pub x: f64,
    /// Mean residual, dB.
    pub mean_db: f64,
    /// Standard error of that mean, dB (`NaN` for one sample).
    pub stderr_db: f64,
    /// Samples in the bin.
    pub count: usize,
}

/// The attribution of one variable.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariableAttribution {
    /// Variable name (kebab case).
    pub variable: String,
    /// The variable.
    pub variable_id: Variable,
    /// Continuous or categorical.
    pub kind: VariableKind,
    /// Cross-validated explained fraction of residual variance (module documentation).
    pub explained_fraction: f64,
    /// Mean explained fraction with the variable's values permuted.
    pub permutation_fraction: f64,
    /// Largest explained fraction over the permutations.
    pub permutation_max_fraction: f64,
    /// What the variable explains in dB rms: `sqrt(max(EF, 0) · var)` with `var` the
    /// residual variance ([`Attribution::residual_variance_db2`]).
    pub explained_rms_db: f64,
    /// Clearly above noise and material (see [`AttributionOptions::min_fraction`],
    /// [`AttributionOptions::min_margin`], [`AttributionOptions::min_explained_rms_db`]).
    pub significant: bool,
    /// Effects of the catalog that act through this variable.
    pub effects: Vec<String>,
    /// A sentence for the report (which effects, or that none acts through it).
    pub note: String,
    /// The finer categorical variables this one is a function of on the samples used
    /// (ground type and microphone height: `["microphone"]`).
    pub nested_in: Vec<String>,
    /// Set on a finer variable when the parsimony rule ranked a coarser variable nested in
    /// it before it: that variable's name (this one is then its refinement).
    pub refinement_of: Option<String>,
    /// Cross-validated fraction explained beyond the top variable: joint cells (top x this)
    /// minus the top alone (`None` for the top variable itself).
    pub conditional_fraction: Option<f64>,
    /// The residual curve.
    pub curve: Vec<CurvePoint>,
}

/// The best two-variable interaction with the top variable (joint cells).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct PairAttribution {
    /// The top variable and its best partner.
    pub variables: [String; 2],
    /// Cross-validated explained fraction of the joint cells.
    pub explained_fraction: f64,
    /// What the partner adds to the top variable alone.
    pub gain_over_top: f64,
    /// The gain is at least [`AttributionOptions::min_fraction`].
    pub significant: bool,
}

/// The ranking of every variable on one grain, best first.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Attribution {
    /// The grain attributed.
    pub grain: Grain,
    /// Samples used.
    pub samples: usize,
    /// Flyovers they come from.
    pub flyovers: usize,
    /// Folds used.
    pub folds: usize,
    /// Variance of the residuals used, dB².
    pub residual_variance_db2: f64,
    /// What the explained fraction is, in words.
    pub statistic: String,
    /// Variables, best first (after the parsimony rule).
    pub ranking: Vec<VariableAttribution>,
    /// The best interaction of the top variable with another one.
    pub top_pair: Option<PairAttribution>,
}

/// The sentence said of a variable with no effect in the catalog acting through it.
pub const NO_EFFECT_NOTE: &str = "no effect in the catalog acts through this variable";

/// Splits the effects acting through a variable against the validated model's effect
/// names `model`: those a user could add, and those the model holds already. An effect that
/// is another convention of one in the model ([`crate::effects::alternative_conventions`]:
/// Doc 32's absorption beside the seed's) is neither: it models nothing the model lacks.
pub(crate) fn split_against_model(
    effects: Vec<String>,
    model: &[String],
) -> (Vec<String>, Vec<String>) {
    let (in_model, outside): (Vec<String>, Vec<String>) =
        effects.into_iter().partition(|e| model.contains(e));
    let offered = outside
        .into_iter()
        .filter(|e| {
            !model
                .iter()
                .any(|m| crate::effects::alternative_conventions(e, m))
        })
        .collect();
    (offered, in_model)
}

/// The sentence said of a variable or group: the effects that act through it and could be
/// added (`offered`), and those the validated model holds already (`in_model`).
pub(crate) fn effects_note(offered: &[String], in_model: &[String]) -> String {
    match (offered.is_empty(), in_model.is_empty()) {
        (true, true) => NO_EFFECT_NOTE.to_string(),
        (false, true) => format!("acting through it: {}", offered.join(", ")),
        (false, false) => format!(
            "acting through it: {}; in the validated model already: {}",
            offered.join(", "),
            in_model.join(", ")
        ),
        (true, false) => format!(
            "no effect outside the validated model acts through this variable ({} in it \
             already)",
            in_model.join(", ")
        ),
    }
}

/// Ranks the variables of `table` on `grain` (module documentation).
pub fn attribute(
    table: &ResidualTable,
    grain: Grain,
    options: &AttributionOptions,
) -> Result<Attribution, ValidationError> {
    if options.folds < 2
        || options.bins < 1
        || options.shrinkage.is_nan()
        || options.shrinkage < 0.0
    {
        return Err(ValidationError::Option(format!(
            "attribution: folds {} (>= 2), bins {} (>= 1), shrinkage {} (>= 0)",
            options.folds, options.bins, options.shrinkage
        )));
    }
    let all: Vec<usize> = table
        .samples
        .iter()
        .enumerate()
        .filter(|(_, s)| s.grain == grain && s.error_db().is_finite())
        .map(|(i, _)| i)
        .collect();
    let stride = all.len().div_ceil(options.max_samples.max(1)).max(1);
    let used: Vec<usize> = all.into_iter().step_by(stride).collect();
    let errors: Vec<f64> = used.iter().map(|&i| table.samples[i].error_db()).collect();
    // The validated model's effects: the notes offer only what it lacks.
    let model: Vec<String> = table.effects.iter().map(|e| e.name.clone()).collect();
    // Folds: flyovers present, in flyover order, round robin.
    let mut present: Vec<u16> = used.iter().map(|&i| table.samples[i].flyover).collect();
    present.sort_unstable();
    present.dedup();
    if present.len() < 2 {
        return Err(ValidationError::TooFewFlyovers {
            grain: grain.name().into(),
            flyovers: present.len(),
        });
    }
    let folds = options.folds.min(present.len());
    let fold_of: Vec<usize> = used
        .iter()
        .map(|&i| {
            let f = table.samples[i].flyover;
            present.binary_search(&f).unwrap_or(0) % folds
        })
        .collect();
    let n = errors.len() as f64;
    let mean = errors.iter().sum::<f64>() / n;
    let variance = errors.iter().map(|e| (e - mean).powi(2)).sum::<f64>() / n;

    let mut rng = SplitMix64(options.seed);
    let flyover_of: Vec<usize> = used
        .iter()
        .map(|&i| {
            present
                .binary_search(&table.samples[i].flyover)
                .unwrap_or(0)
        })
        .collect();
    let mut ranking = Vec::new();
    // Bins of every ranked variable, for the nesting and conditional rules.
    let mut binned: Vec<(Vec<usize>, usize)> = Vec::new();
    for (c, column) in table.variables.iter().enumerate() {
        let values: Vec<f64> = used.iter().map(|&i| table.samples[i].value(c)).collect();
        if values.iter().all(|v| !v.is_finite()) {
            continue;
        }
        let binning = Binning::new(column.kind, &values, options.bins, column.labels.len());
        let bins: Vec<usize> = values.iter().map(|&v| binning.bin(v)).collect();
        let ef =
            cross_validated_fraction(&errors, &fold_of, folds, &bins, binning.count(), options);
        let mut perm = Vec::with_capacity(options.permutations);
        let per_flyover = flyover_level_bins(&bins, &flyover_of, present.len());
        let mut shuffled = bins.clone();
        for _ in 0..options.permutations {
            match &per_flyover {
                // A flight-level variable (mass, atmosphere, wind): its flyover values are
                // permuted among the flyovers, so the baseline keeps the flyover clustering
                // (with few flyovers, chance alignments of a flight-level variable with
                // per-flyover errors are large, and a sample-level shuffle would hide that).
                Some(values) => {
                    let mut v = values.clone();
                    rng.shuffle(&mut v);
                    for (s, &f) in shuffled.iter_mut().zip(&flyover_of) {
                        *s = v[f];
                    }
                }
                None => rng.shuffle(&mut shuffled),
            }
            perm.push(cross_validated_fraction(
                &errors,
                &fold_of,
                folds,
                &shuffled,
                binning.count(),
                options,
            ));
        }
        let perm_mean = if perm.is_empty() {
            0.0
        } else {
            perm.iter().sum::<f64>() / perm.len() as f64
        };
        let perm_max = perm.iter().copied().fold(f64::NEG_INFINITY, f64::max);
        let perm_max = if perm_max.is_finite() { perm_max } else { 0.0 };
        let effects = table.effects_acting_through(column.variable);
        let (offered, in_model) = split_against_model(effects.clone(), &model);
        let note = effects_note(&offered, &in_model);
        let explained_rms_db = explained_rms_db(ef, variance);
        ranking.push(VariableAttribution {
            variable: column.variable.name(),
            variable_id: column.variable,
            kind: column.kind,
            explained_fraction: ef,
            permutation_fraction: perm_mean,
            permutation_max_fraction: perm_max,
            explained_rms_db,
            significant: ef >= options.min_fraction
                && ef >= perm_max.max(0.0) + options.min_margin
                && explained_rms_db >= options.min_explained_rms_db,
            effects,
            note,
            nested_in: Vec::new(),
            refinement_of: None,
            conditional_fraction: None,
            curve: curve(&errors, &values, &bins, &binning, &column.labels),
        });
        binned.push((bins, binning.count()));
    }
    // Nesting: which ranked variables are functions of which finer categorical ones.
    let distinct: Vec<usize> = binned.iter().map(|(b, n)| distinct_bins(b, *n)).collect();
    let mut nested: Vec<Vec<usize>> = vec![Vec::new(); ranking.len()];
    for fine in 0..ranking.len() {
        if ranking[fine].kind != VariableKind::Categorical {
            continue;
        }
        for coarse in 0..ranking.len() {
            if coarse != fine
                && distinct[coarse] < distinct[fine]
                && is_function_of(&binned[coarse].0, &binned[fine].0, binned[fine].1)
            {
                nested[coarse].push(fine);
            }
        }
    }
    for (v, fines) in nested.iter().enumerate() {
        ranking[v].nested_in = fines.iter().map(|&f| ranking[f].variable.clone()).collect();
    }
    let mut order: Vec<usize> = (0..ranking.len()).collect();
    order.sort_by(|&a, &b| {
        ranking[b]
            .explained_fraction
            .total_cmp(&ranking[a].explained_fraction)
            .then(ranking[a].variable_id.cmp(&ranking[b].variable_id))
    });
    parsimony_order(&mut order, &mut ranking, &nested, options.parsimony);
    // Conditional fractions: what each variable explains beyond the top one (joint cells).
    let mut top_pair = None;
    if let Some(&top) = order.first() {
        let (tb, tn) = (&binned[top].0, binned[top].1);
        let ef_top = ranking[top].explained_fraction;
        let mut best: Option<(usize, f64, f64)> = None;
        for v in 0..ranking.len() {
            if v == top {
                continue;
            }
            let (vb, vn) = (&binned[v].0, binned[v].1);
            let joint =
                joint_cross_validated_fraction(&errors, &fold_of, folds, tb, tn, vb, vn, options);
            let gain = joint - ef_top;
            ranking[v].conditional_fraction = Some(gain);
            if best.is_none_or(|(_, g, _)| gain > g) {
                best = Some((v, gain, joint));
            }
        }
        if let Some((v, gain, joint)) = best {
            top_pair = Some(PairAttribution {
                variables: [ranking[top].variable.clone(), ranking[v].variable.clone()],
                explained_fraction: joint,
                gain_over_top: gain,
                significant: gain >= options.min_fraction,
            });
        }
    }
    let mut slots: Vec<Option<VariableAttribution>> = ranking.into_iter().map(Some).collect();
    let ranking: Vec<VariableAttribution> = order.iter().filter_map(|&i| slots[i].take()).collect();
    Ok(Attribution {
        grain,
        samples: errors.len(),
        flyovers: present.len(),
        folds,
        residual_variance_db2: variance,
        statistic: format!(
            "cross-validated explained fraction of residual variance, 1 - SSE/SST over \
             out-of-fold predictions, {folds} folds grouped by flyover; binned means over {} \
             quantile bins (continuous) or group means (categorical), shrunk by {} samples \
             towards the training mean; a variable that is a function of a finer categorical \
             one ranks before it when it explains at least {} of its share; conditional \
             fractions from joint cells with the top variable, shrunk towards its cell means",
            options.bins, options.shrinkage, options.parsimony
        ),
        ranking,
        top_pair,
    })
}

/// The rms of the residual a variable explains, dB: `σ_e = sqrt(max(EF, 0) · var)`, with
/// `EF` its cross-validated explained fraction and `var` the residual variance, dB² (the
/// standard deviation of the fitted part when the fit is unbiased; a negative `EF` explains
/// nothing).
pub fn explained_rms_db(explained_fraction: f64, variance_db2: f64) -> f64 {
    (explained_fraction.max(0.0) * variance_db2.max(0.0)).sqrt()
}

/// Parsimony between nested variables (module documentation): in rank order, a variable
/// `F` is preceded by the best significant variable `C` nested in it (a function of `F`
/// with fewer categories) whose explained fraction is at least `parsimony` times `F`'s;
/// `F` is marked as the refinement of `C`. Each variable moves at most once, so the rule
/// terminates.
fn parsimony_order(
    order: &mut Vec<usize>,
    ranking: &mut [VariableAttribution],
    nested: &[Vec<usize>],
    parsimony: f64,
) {
    if !(parsimony > 0.0 && parsimony <= 1.0) {
        return;
    }
    let mut moved = vec![false; ranking.len()];
    let mut pos = 0;
    while pos < order.len() {
        let fine = order[pos];
        let ef_fine = ranking[fine].explained_fraction;
        // Coarser variables nested in `fine`, ranked after it, qualifying.
        let candidate = order[pos + 1..]
            .iter()
            .copied()
            .filter(|&c| !moved[c] && nested[c].contains(&fine))
            .filter(|&c| {
                ranking[c].significant && ranking[c].explained_fraction >= parsimony * ef_fine
            })
            .max_by(|&a, &b| {
                ranking[a]
                    .explained_fraction
                    .total_cmp(&ranking[b].explained_fraction)
                    .then(ranking[b].variable_id.cmp(&ranking[a].variable_id))
            });
        match candidate {
            Some(c) if ef_fine > 0.0 => {
                let at = order.iter().position(|&x| x == c).unwrap_or(pos);
                order.remove(at);
                order.insert(pos, c);
                moved[c] = true;
                if ranking[fine].refinement_of.is_none() {
                    ranking[fine].refinement_of = Some(ranking[c].variable.clone());
                }
                // Re-examine the moved variable at `pos` (it may itself have a coarser one).
            }
            _ => pos += 1,
        }
    }
}

/// Number of distinct bins taken by a variable.
fn distinct_bins(bins: &[usize], count: usize) -> usize {
    let mut seen = vec![false; count];
    for &b in bins {
        seen[b] = true;
    }
    seen.iter().filter(|&&s| s).count()
}

/// Whether `coarse` is a function of `fine` on the samples: every bin of `fine` holds a
/// single bin of `coarse`.
fn is_function_of(coarse: &[usize], fine: &[usize], fine_count: usize) -> bool {
    let mut value: Vec<Option<usize>> = vec![None; fine_count];
    for (&c, &f) in coarse.iter().zip(fine) {
        match value[f] {
            None => value[f] = Some(c),
            Some(v) if v != c => return false,
            Some(_) => {}
        }
    }
    true
}

/// Share of a flyover's samples that must lie in its modal bin for the variable to count
/// as flight-level in the permutation baseline (a wind component varies a little with
/// height along a descent, yet is a property of the flyover).
pub const FLIGHT_LEVEL_SHARE: f64 = 0.95;

/// The modal bin of each flyover when at least [`FLIGHT_LEVEL_SHARE`] of the samples lie
/// in their flyover's modal bin (a flight-level variable); `None` otherwise.
fn flyover_level_bins(bins: &[usize], flyover_of: &[usize], flyovers: usize) -> Option<Vec<usize>> {
    let mut per: Vec<std::collections::BTreeMap<usize, usize>> = vec![Default::default(); flyovers];
    for (&b, &f) in bins.iter().zip(flyover_of) {
        *per[f].entry(b).or_insert(0) += 1;
    }
    let mut modal = Vec::with_capacity(flyovers);
    let mut in_modal = 0usize;
    for counts in &per {
        let best = counts
            .iter()
            .max_by(|a, b| a.1.cmp(b.1).then(b.0.cmp(a.0)))
            .map(|(&b, &n)| (b, n));
        let (b, n) = best.unwrap_or((0, 0));
        modal.push(b);
        in_modal += n;
    }
    (in_modal as f64 >= FLIGHT_LEVEL_SHARE * bins.len() as f64).then_some(modal)
}

/// Assignment of values to bins: quantile edges or category indices, plus one bin for
/// undefined values.
struct Binning {
    kind: VariableKind,
    /// Inner edges (continuous).
    edges: Vec<f64>,
    /// Number of defined bins.
    defined: usize,
}

impl Binning {
    fn new(kind: VariableKind, values: &[f64], bins: usize, labels: usize) -> Binning {
        match kind {
            VariableKind::Categorical => {
                let max = values
                    .iter()
                    .filter(|v| v.is_finite() && **v >= 0.0)
                    .fold(0.0f64, |a, &b| a.max(b));
                Binning {
                    kind,
                    edges: Vec::new(),
                    defined: labels.max(max as usize + 1),
                }
            }
            VariableKind::Continuous => {
                let mut v: Vec<f64> = values.iter().copied().filter(|x| x.is_finite()).collect();
                v.sort_by(f64::total_cmp);
                let mut edges: Vec<f64> = (1..bins)
                    .map(|k| v[(k * v.len() / bins).min(v.len() - 1)])
                    .collect();
                edges.dedup();
                // An edge equal to the minimum would leave an empty first bin.
                edges.retain(|&e| e > v[0]);
                Binning {
                    kind,
                    defined: edges.len() + 1,
                    edges,
                }
            }
        }
    }

    fn count(&self) -> usize {
        self.defined + 1
    }

    fn bin(&self, v: f64) -> usize {
        if !v.is_finite() {
            return self.defined;
        }
        match self.kind {
            VariableKind::Categorical => {
                if v >= 0.0 && (v as usize) < self.defined {
                    v as usize
                } else {
                    self.defined
                }
            }
            // Bin k holds edges[k-1] <= v < edges[k].
            VariableKind::Continuous => self.edges.partition_point(|&e| e <= v),
        }
    }
}

/// `1 − SSE/SST` of out-of-fold shrunk bin means (module documentation).
fn cross_validated_fraction(
    errors: &[f64],
    fold_of: &[usize],
    folds: usize,
    bins: &[usize],
    bin_count: usize,
    options: &AttributionOptions,
) -> f64 {
    let mut sum = vec![0.0; folds * bin_count];
    let mut count = vec![0.0; folds * bin_count];
    let mut total_sum = vec![0.0; bin_count];
    let mut total_count = vec![0.0; bin_count];
    for ((&e, &k), &b) in errors.iter().zip(fold_of).zip(bins) {
        sum[k * bin_count + b] += e;
        count[k * bin_count + b] += 1.0;
        total_sum[b] += e;
        total_count[b] += 1.0;
    }
    let grand_sum: f64 = total_sum.iter().sum();
    let grand_count: f64 = total_count.iter().sum();
    // Per fold: training mean and the shrunk bin means.
    let mut prediction = vec![0.0; folds * bin_count];
    let mut fold_mean = vec![0.0; folds];
    for k in 0..folds {
        let fs: f64 = sum[k * bin_count..(k + 1) * bin_count].iter().sum();
        let fc: f64 = count[k * bin_count..(k + 1) * bin_count].iter().sum();
        let m = if grand_count - fc > 0.0 {
            (grand_sum - fs) / (grand_count - fc)
        } else {
            0.0
        };
        fold_mean[k] = m;
        for b in 0..bin_count {
            let s = total_sum[b] - sum[k * bin_count + b];
            let c = total_count[b] - count[k * bin_count + b];
            prediction[k * bin_count + b] = if c + options.shrinkage > 0.0 {
                m + (s - c * m) / (c + options.shrinkage)
            } else {
                m
            };
        }
    }
    let (mut sse, mut sst) = (0.0, 0.0);
    for ((&e, &k), &b) in errors.iter().zip(fold_of).zip(bins) {
        sse += (e - prediction[k * bin_count + b]).powi(2);
        sst += (e - fold_mean[k]).powi(2);
    }
    if sst > 0.0 { 1.0 - sse / sst } else { 0.0 }
}

/// `1 − SSE/SST` of out-of-fold joint cells of two variables `(a, b)`: each cell mean is
/// shrunk towards the shrunk mean of its `a` bin, itself shrunk towards the training mean
/// (hierarchical shrinkage, both with `λ` = [`AttributionOptions::shrinkage`]), so a joint
/// cell with few samples falls back on the first variable alone.
#[allow(clippy::too_many_arguments)]
fn joint_cross_validated_fraction(
    errors: &[f64],
    fold_of: &[usize],
    folds: usize,
    a: &[usize],
    a_count: usize,
    b: &[usize],
    b_count: usize,
    options: &AttributionOptions,
) -> f64 {
    let cells = a_count * b_count;
    let lambda = options.shrinkage;
    let mut sum_a = vec![0.0; folds * a_count];
    let mut n_a = vec![0.0; folds * a_count];
    let mut sum_c = vec![0.0; folds * cells];
    let mut n_c = vec![0.0; folds * cells];
    for (((&e, &k), &x), &y) in errors.iter().zip(fold_of).zip(a).zip(b) {
        sum_a[k * a_count + x] += e;
        n_a[k * a_count + x] += 1.0;
        sum_c[k * cells + x * b_count + y] += e;
        n_c[k * cells + x * b_count + y] += 1.0;
    }
    let total =
        |v: &[f64], width: usize, i: usize| -> f64 { (0..folds).map(|k| v[k * width + i]).sum() };
    let tot_sa: Vec<f64> = (0..a_count).map(|i| total(&sum_a, a_count, i)).collect();
    let tot_na: Vec<f64> = (0..a_count).map(|i| total(&n_a, a_count, i)).collect();
    let tot_sc: Vec<f64> = (0..cells).map(|i| total(&sum_c, cells, i)).collect();
    let tot_nc: Vec<f64> = (0..cells).map(|i| total(&n_c, cells, i)).collect();
    let grand_sum: f64 = tot_sa.iter().sum();
    let grand_count: f64 = tot_na.iter().sum();
    let shrunk = |s: f64, c: f64, prior: f64| {
        if c + lambda > 0.0 {
            prior + (s - c * prior) / (c + lambda)
        } else {
            prior
        }
    };
    let mut prediction = vec![0.0; folds * cells];
    let mut fold_mean = vec![0.0; folds];
    for k in 0..folds {
        let fs: f64 = sum_a[k * a_count..(k + 1) * a_count].iter().sum();
        let fc: f64 = n_a[k * a_count..(k + 1) * a_count].iter().sum();
        let m = if grand_count - fc > 0.0 {
            (grand_sum - fs) / (grand_count - fc)
        } else {
            0.0
        };
        fold_mean[k] = m;
        for x in 0..a_count {
            let pa = shrunk(
                tot_sa[x] - sum_a[k * a_count + x],
                tot_na[x] - n_a[k * a_count + x],
                m,
            );
            for y in 0..b_count {
                let i = x * b_count + y;
                prediction[k * cells + i] = shrunk(
                    tot_sc[i] - sum_c[k * cells + i],
                    tot_nc[i] - n_c[k * cells + i],
                    pa,
                );
            }
        }
    }
    let (mut sse, mut sst) = (0.0, 0.0);
    for (((&e, &k), &x), &y) in errors.iter().zip(fold_of).zip(a).zip(b) {
        sse += (e - prediction[k * cells + x * b_count + y]).powi(2);
        sst += (e - fold_mean[k]).powi(2);
    }
    if sst > 0.0 { 1.0 - sse / sst } else { 0.0 }
}

fn curve(
    errors: &[f64],
    values: &[f64],
    bins: &[usize],
    binning: &Binning,
    labels: &[String],
) -> Vec<CurvePoint> {
    let nb = binning.count();
    let mut s = vec![0.0; nb];
    let mut s2 = vec![0.0; nb];
    let mut sx = vec![0.0; nb];
    let mut n = vec![0usize; nb];
    let mut lo = vec![f64::INFINITY; nb];
    let mut hi = vec![f64::NEG_INFINITY; nb];
    for ((&e, &v), &b) in errors.iter().zip(values).zip(bins) {
        s[b] += e;
        s2[b] += e * e;
        n[b] += 1;
        if v.is_finite() {
            sx[b] += v;
            lo[b] = lo[b].min(v);
            hi[b] = hi[b].max(v);
        }
    }
    (0..nb)
        .filter(|&b| n[b] > 0)
        .map(|b| {
            let c = n[b] as f64;
            let m = s[b] / c;
            let var = if n[b] > 1 {
                ((s2[b] - c * m * m) / (c - 1.0)).max(0.0)
            } else {
                f64::NAN
            };
            let undefined = b == binning.defined;
            let (label, x) = if undefined {
                ("undefined".to_string(), f64::NAN)
            } else {
                match binning.kind {
                    VariableKind::Categorical => (
                        labels.get(b).cloned().unwrap_or_else(|| b.to_string()),
                        b as f64,
                    ),
                    VariableKind::Continuous => {
                        (format!("{:.4} .. {:.4}", lo[b], hi[b]), sx[b] / c)
                    }
                }
            };
            CurvePoint {
                label,
                x,
                mean_db: m,
                stderr_db: (var / c).sqrt(),
                count: n[b],
            }
        })
        .collect()
}

/// SplitMix64 (Steele, Lea and Flood, "Fast splittable pseudorandom number generators",
/// OOPSLA 2014): a small deterministic generator for the permutations (and the
/// diagnosis's sign flips).
pub(crate) struct SplitMix64(pub(crate) u64);

impl SplitMix64 {
    pub(crate) fn next(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9e37_79b9_7f4a_7c15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xbf58_476d_1ce4_e5b9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94d0_49bb_1331_11eb);
        z ^ (z >> 31)
    }

    /// Fisher-Yates shuffle.
    pub(crate) fn shuffle<T>(&mut self, v: &mut [T]) {
        for i in (1..v.len()).rev() {
            let j = (self.next() % (i as u64 + 1)) as usize;
            v.swap(i, j);
        }
    }
}
