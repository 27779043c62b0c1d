//! The diagnosis: how much of the leave-one-out error is database support, and which
//! physical variable explains what support does not (docs/validation.md, "Diagnosis").
//!
//! **Samples that matter.** The verdict is made on the samples of the metrics users
//! compute: every SEL and LAmax sample (one per flyover and microphone) and the LA frames
//! whose measured level is within [`DiagnosisOptions::peak_window_db`] of that microphone's
//! measured LAmax. Each of the three grains carries the same total weight (a SEL and a
//! LAmax sample weigh 1, a frame `n_SEL / n_frames`), so that neither the many frames nor
//! a pattern far down the tail of a recording decide the ranking.
//!
//! **A joint additive model** of the residual `e = predicted − measured` over every
//! candidate variable at once,
//!
//! `ê_i = c_{g(i)} + Σ_v f_v(x_{i,v})`,
//!
//! with one intercept per grain `g` and one term per variable:
//! - a continuous variable that changes within flyovers: a piecewise-linear smooth term,
//!   hat functions on [`DiagnosisOptions::knots`] knots at the variable's weighted
//!   quantiles (a linear B-spline, de Boor, *A Practical Guide to Splines*, 2001, ch. IX);
//! - a flight-level variable (constant within each flyover, as mass or temperature): a
//!   line, hat functions on two knots (its minimum and maximum; one degree of freedom),
//!   since a flight-level variable has only as many independent values as flyovers, each
//!   carrying the flyover's support error (1-2 dB of SEL against the 0.5-1 dB effects
//!   sought): a curve through a median knot as well fitted the chance pattern of a few
//!   flyovers (subtle-clean: humidity 0.15 dB rms out of fold with the curve, under
//!   0.05 dB with the line), and the atmospheric effects it stands for (absorption,
//!   refraction, rotor speed and source scaling with temperature, density or humidity)
//!   are monotone over a campaign's range. Stated departure: an effect that peaks inside
//!   a campaign's range of a flight-level variable shows only as its linear part;
//! - a flight-level quantity of the atmospheric state ([`slope_varies_with_rotor_state`]:
//!   temperature, humidity, pressure, lapse rate, density altitude): that line with a slope
//!   that varies linearly with the rotor state, the tensor product of its two hat
//!   functions with two in `α_TPP` (knots at the weighted 10th and 90th percentiles),
//!   `f(x, α) = Σ_{j,k} β_{jk} h_j(x) g_k(α)` (a tensor-product linear spline, de Boor,
//!   *A Practical Guide to Splines*, 2001, ch. XVII). An emission change driven by the weather
//!   that no file states (the tip vortices' core growth with turbulence, a rotor-speed
//!   schedule) acts through the blade-vortex interaction, which the descents radiate and
//!   the climbs do not, so its slope differs between them; averaged into one line it is
//!   diluted by the flight types it spares. The mass and the wind keep a single line:
//!   their dependence on the rotor state is in the keys (`C_T`, and `μ`, `α_TPP` with the
//!   wind in the trim), so a slope varying with the state would fit the key interpolation's
//!   error, support;
//! - a categorical variable (microphone, ground type, outside-hull flag): one level per
//!   category;
//! - every term has one more feature for the samples where the variable is undefined.
//!
//! The coefficients minimise `Σ_i w_i (e_i − ê_i)² + λ Σ_j β_j²` (ridge regression,
//! Hoerl and Kennard, *Technometrics* 12, 1970; the intercepts are not penalised), solved by
//! Cholesky factorisation of the normal equations; the cross-products of each fold are
//! summed once, so a fit on any subset of folds and terms is a sub-matrix of them.
//!
//! **Grouped cross-validation and conditional importance.** The flyovers are dealt into
//! `K` folds; every prediction of a sample comes from a fit on the other folds only. The
//! importance of a variable is what the out-of-fold error loses when that variable's term
//! is dropped while every other term stays (conditional importance, the "leave-one-
//! covariate-out" of Lei et al., *J. Am. Stat. Assoc.* 113, 2018, Sect. 6):
//!
//! `Δ_v = Σ_f Δ_{v,f} / W`, `Δ_{v,f} = SSE_f(without v) − SSE_f(all)`,
//!
//! summed per flyover `f` (`W` the total weight), reported as the rms it explains,
//! `sqrt(max(Δ_v, 0))` dB. Its significance comes from a flyover-level sign-flip test
//! (a permutation test of the paired differences, Good, *Permutation, Parametric and
//! Bootstrap Tests of Hypotheses*, 3rd ed., 2005, Sect. 3.6.2): under "the variable
//! carries nothing that transfers to unseen flyovers" each `Δ_{v,f}` is as likely
//! negative as positive; `p` is the share of [`DiagnosisOptions::flips`] random sign
//! assignments whose sum reaches the observed one. The p-values of the ranked physical
//! units are adjusted by Holm's step-down rule (*Scand. J. Statist.* 6, 1979).
//!
//! **Support first.** The support variables are the key region (α_TPP, C_T, μ, the flight
//! condition they stand for, airspeed and flight-path angle, and the steady miss distance,
//! a function of the keys alone), the direction region (θ3, φ3) and the database's own
//! support (key distance, outside-hull,
//! direction outside the coverage of the hemispheres used, the flyovers supporting the
//! key, the key-space density, the time within the recording): a pattern in them that
//! holds across held-out flyovers is what the database's interpolation cannot reproduce.
//! Their joint importance (all dropped at once) is the support verdict, located by key
//! and direction region with what to fly to reduce it. The physical variables are then
//! ranked on what support does not explain: support's terms stay in every model.
//!
//! **Collinear proxies** among the physical variables (one predicts the other with a
//! correlation ratio `η² >=` [`DiagnosisOptions::collinearity`], e.g. ground type and
//! microphone height are functions of the microphone) are ranked as one group: the group
//! is dropped as a whole, and the member that carries it is the one that recovers most
//! of the group's importance on its own (a coarser member within
//! [`DiagnosisOptions::parsimony`] of the best is preferred).

use super::ValidationError;
use super::attribution::{CurvePoint, SplitMix64};
use super::between_flights::{
    BetweenFlights, between_flights, sentence as between_flights_sentence,
};
use super::residuals::{Grain, ResidualSample, ResidualTable, VariableKind};
use crate::effects::Variable;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// Options of the diagnosis.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct DiagnosisOptions {
    /// Folds over flyovers (capped at the number of flyovers; default 10).
    pub folds: usize,
    /// Knots of a smooth term (default 8).
    pub knots: usize,
    /// Ridge penalty `λ`, in weights of one SEL sample (default 50).
    pub ridge: f64,
    /// LA frames within this many dB of the microphone's measured LAmax are used (default
    /// 15 dB).
    pub peak_window_db: f64,
    /// At most this many LA frames (a deterministic stride subsample beyond; default
    /// 60 000).
    pub max_frames: usize,
    /// Random sign flips of the flyover-level test (default 4999).
    pub flips: usize,
    /// Seed of the sign flips.
    pub seed: u64,
    /// Family-wise level of the Holm-adjusted test (default 0.05).
    pub alpha: f64,
    /// A significant unit explains at least this rms, dB (default 0.2 dB).
    pub min_explained_rms_db: f64,
    /// Correlation ratio above which two physical variables form one group (default 0.9).
    pub collinearity: f64,
    /// A coarser member carries a group when it recovers at least this share of what the
    /// best member recovers (default 0.8).
    pub parsimony: f64,
}

impl Default for DiagnosisOptions {
    fn default() -> Self {
        DiagnosisOptions {
            folds: 10,
            knots: 8,
            ridge: 50.0,
            peak_window_db: 15.0,
            max_frames: 60_000,
            flips: 4999,
            seed: 0x5eed_0014,
            alpha: 0.05,
            min_explained_rms_db: 0.2,
            collinearity: 0.9,
            parsimony: 0.8,
        }
    }
}

/// Whether a variable describes the database's support or the physics.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Role {
    /// Where the database is (key region, direction region) and how well it covers it.
    Support,
    /// A physical quantity of the flight, the atmosphere or the geometry.
    Physical,
}

/// The role of `variable` in the diagnosis (module documentation).
pub fn role_of(variable: Variable) -> Role {
    use Variable::*;
    match variable {
        AlphaTpp | ThrustCoefficient | AdvanceRatio | Airspeed | FlightPathAngle | MissDistance
        | Theta3 | Phi3 | KeyDistance | OutsideHull | DirectionOutside | SupportFlyovers
        | KeyDensity | KeySpan | KeyOffsetAlpha | KeyOffsetThrust | KeyOffsetAdvance
        | TimeInRecording => Role::Support,
        _ => Role::Physical,
    }
}

/// The importance of one variable's term given every other term.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TermImportance {
    /// Variable name.
    pub variable: String,
    /// The variable.
    pub variable_id: Variable,
    /// Out-of-fold mean squared error lost without it, dB² (can be negative).
    pub importance_db2: f64,
    /// `sqrt(max(importance, 0))`, dB.
    pub explained_rms_db: f64,
    /// Sign-flip p-value over flyovers (unadjusted).
    pub p_value: f64,
}

/// One unit of the physical ranking: a variable, or a group of collinear proxies.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RankedUnit {
    /// The unit's name: its carrier, followed by the other members in brackets.
    pub name: String,
    /// The member that carries it.
    pub carrier: String,
    /// The carrier.
    pub carrier_id: Variable,
    /// Every member (the carrier first).
    pub members: Vec<String>,
    /// Out-of-fold mean squared error lost when the unit is dropped, dB².
    pub importance_db2: f64,
    /// `sqrt(max(importance, 0))`, dB.
    pub explained_rms_db: f64,
    /// Share of the out-of-fold residual variance (intercepts only) it explains.
    pub share: f64,
    /// Sign-flip p-value over flyovers.
    pub p_value: f64,
    /// Holm-adjusted p-value over the ranked units.
    pub p_adjusted: f64,
    /// Adjusted p-value at most [`DiagnosisOptions::alpha`] and explained rms at least
    /// [`DiagnosisOptions::min_explained_rms_db`].
    pub significant: bool,
    /// What each member recovers of the unit's importance on its own, dB² (groups).
    pub member_importance_db2: Vec<(String, f64)>,
    /// Effects of the catalog acting through the carrier (or any member), but not those of
    /// the validated model ([`Diagnosis::against_model`]).
    pub effects: Vec<String>,
    /// Effects acting through it that the validated model holds already: what is left is
    /// not what they model.
    #[serde(default)]
    pub effects_in_model: Vec<String>,
    /// The report's sentence.
    pub note: String,
    /// The carrier's partial residual (error minus every other fitted term), binned, with
    /// standard errors over flyovers.
    pub curve: Vec<CurvePoint>,
    /// The flyovers whose out-of-fold error the unit reduces most, with the reduction
    /// (dB² of that flyover's weight; at most five).
    pub flyover_gains: Vec<(String, f64)>,
    /// For a carrier whose slope varies with the rotor state, how it varies.
    #[serde(default)]
    pub rotor_state_slope: Option<RotorStateSlope>,
}

/// How the fitted term of a flight-level atmospheric quantity whose slope varies with the
/// rotor state ([`slope_varies_with_rotor_state`]) changes the residual across the
/// campaign's range of the quantity, at each end of the rotor state.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RotorStateSlope {
    /// The quantity's range: its minimum and maximum over the samples (the term's knots).
    pub range: [f64; 2],
    /// The two `α_TPP` knots, deg (the weighted 10th and 90th percentiles).
    pub alpha_tpp_deg: [f64; 2],
    /// The fitted change of the residual (predicted − measured) from the quantity's minimum
    /// to its maximum, at each `α_TPP` knot, dB.
    pub change_db: [f64; 2],
}

impl RotorStateSlope {
    /// The slope of term `t` in the coefficients `beta` (`None` for another kind of term).
    fn of(t: &Term, beta: &[f64]) -> Option<RotorStateSlope> {
        let Basis::FlightLevelByRotorState {
            knots, by_knots, ..
        } = &t.basis
        else {
            return None;
        };
        let (&lo, &hi) = (knots.first()?, knots.last()?);
        let b = |j: usize, k: usize| beta.get(t.offset + 2 * j + k).copied();
        let change = |k: usize| Some(b(knots.len() - 1, k)? - b(0, k)?);
        Some(RotorStateSlope {
            range: [lo, hi],
            alpha_tpp_deg: *by_knots,
            change_db: [change(0)?, change(1)?],
        })
    }

    /// The verdict's clause: "across 2.0 .. 30.0 the residual changes by ...".
    fn clause(&self) -> String {
        format!(
            "across its range {:.4} .. {:.4} the residual changes by {:+.2} dB at alpha_TPP \
             <= {:.1} deg and by {:+.2} dB at alpha_TPP >= {:.1} deg",
            self.range[0],
            self.range[1],
            self.change_db[0],
            self.alpha_tpp_deg[0],
            self.change_db[1],
            self.alpha_tpp_deg[1]
        )
    }
}

/// A region of key or direction space and what support error the model places there.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SupportRegion {
    /// Where, in words (ranges of the coordinates).
    pub label: String,
    /// Weighted rms of the fitted support term in the region, dB.
    pub rms_db: f64,
    /// Mean fitted support term in the region, dB (negative: under-predicted).
    pub mean_db: f64,
    /// Its share of the whole support error (weighted squares).
    pub share: f64,
    /// Samples in the region.
    pub samples: usize,
    /// Flyovers the samples come from.
    pub flyovers: usize,
    /// What to fly to reduce it.
    pub advice: String,
}

/// The support verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SupportVerdict {
    /// Out-of-fold mean squared error the support terms remove on their own (intercepts
    /// only minus support terms only), dB².
    pub importance_db2: f64,
    /// `sqrt(max(importance, 0))`, dB.
    pub explained_rms_db: f64,
    /// Share of the out-of-fold residual variance it explains.
    pub share: f64,
    /// Sign-flip p-value over flyovers.
    pub p_value: f64,
    /// Each support variable's own conditional importance.
    pub terms: Vec<TermImportance>,
    /// Key regions holding most of it, worst first.
    pub key_regions: Vec<SupportRegion>,
    /// Direction regions holding most of it, worst first.
    pub direction_regions: Vec<SupportRegion>,
    /// The summary sentence.
    pub sentence: String,
    /// Support measured directly: the same campaign predicted in-sample (`None` when no
    /// in-sample run was made).
    #[serde(default)]
    pub in_sample: Option<InSampleSupport>,
}

/// Support measured by the in-sample run: what leave-one-out loses against predicting each
/// flyover from a database that holds it, `MSE_LOO − MSE_in`, on the samples of the verdict.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InSampleSupport {
    /// Weighted rms of the leave-one-out residuals, dB.
    pub leave_one_out_rms_db: f64,
    /// Weighted rms of the in-sample residuals (the propagation and interpolation floor), dB.
    pub in_sample_rms_db: f64,
    /// `sqrt(max(MSE_LOO − MSE_in, 0))`, dB.
    pub support_rms_db: f64,
    /// `(MSE_LOO − MSE_in) / MSE_LOO`.
    pub share: f64,
    /// Key regions (tertiles of α_TPP, C_T, μ) holding most of it, worst first; `rms_db` is
    /// the region's support rms, `mean_db` its mean leave-one-out error.
    pub key_regions: Vec<SupportRegion>,
    /// Direction regions (θ3 bands × φ3 quadrants) holding most of it, worst first.
    pub direction_regions: Vec<SupportRegion>,
}

/// Adds the in-sample measure of support to `d` (the verdict's samples of the
/// leave-one-out residuals and of the in-sample residuals of the same campaign and effects,
/// unweighted) and rewrites its sentences.
fn add_in_sample(
    d: &mut Diagnosis,
    (a, loo): (&Data, &ResidualTable),
    (b, in_sample): (&Data, &ResidualTable),
    options: &DiagnosisOptions,
) {
    let (ma, mb) = (weighted_mse(a, None), weighted_mse(b, None));
    let cells = Cells::new(loo, a);
    let total_w: f64 = a.weight.iter().sum();
    let total = (ma - mb).max(f64::MIN_POSITIVE) * total_w;
    let region = |key: bool| {
        // The in-sample floor of each cell (cells cut on the leave-one-out samples).
        let floor: std::collections::BTreeMap<Vec<usize>, f64> = cells
            .group(in_sample, b, key)
            .into_iter()
            .map(|(k, m)| (k, weighted_mse(b, Some(&m))))
            .collect();
        let excess = |cell: &[usize], m: &[usize]| {
            let floor = floor.get(cell).copied().unwrap_or(0.0);
            let w: f64 = m.iter().map(|&i| a.weight[i]).sum();
            let excess = (weighted_mse(a, Some(m)) - floor).max(0.0);
            (excess.sqrt(), excess * w / total)
        };
        cells.regions(loo, a, key, &a.error, &excess)
    };
    d.support.in_sample = Some(InSampleSupport {
        leave_one_out_rms_db: ma.sqrt(),
        in_sample_rms_db: mb.sqrt(),
        support_rms_db: (ma - mb).max(0.0).sqrt(),
        share: if ma > 0.0 { (ma - mb) / ma } else { 0.0 },
        key_regions: region(true),
        direction_regions: region(false),
    });
    d.support.sentence = support_sentence(d);
    d.verdict = verdict(d, options, &[]);
}

/// The weight and count of one grain in the diagnosis.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GrainShare {
    /// Grain.
    pub grain: Grain,
    /// Samples used.
    pub samples: usize,
    /// Weight of each.
    pub weight: f64,
}

/// The diagnosis of one leave-one-out run.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Diagnosis {
    /// The grains combined.
    pub grains: Vec<GrainShare>,
    /// Flyovers.
    pub flyovers: usize,
    /// Folds.
    pub folds: usize,
    /// LA frames within this many dB of their LAmax were used.
    pub peak_window_db: f64,
    /// Weighted rms of the residuals used, dB.
    pub residual_rms_db: f64,
    /// Out-of-fold rms of the intercepts-only model, dB.
    pub baseline_rms_db: f64,
    /// Out-of-fold rms of the joint model, dB.
    pub joint_rms_db: f64,
    /// How much is support, and where.
    pub support: SupportVerdict,
    /// The physical units, best first.
    pub ranking: Vec<RankedUnit>,
    /// A change between flights at one class of microphones (the flyover × ground-type
    /// interaction of the SEL residual; `None` when the campaign has one ground class).
    #[serde(default)]
    pub between_flights: Option<BetweenFlights>,
    /// The verdict in one paragraph.
    pub verdict: String,
    /// What the statistic is.
    pub statistic: String,
}

/// Diagnoses the residuals of `table` (module documentation).
pub fn diagnose(
    table: &ResidualTable,
    options: &DiagnosisOptions,
) -> Result<Diagnosis, ValidationError> {
    diagnose_weighted(table, options, &[])
}

/// Diagnoses the leave-one-out residuals `table` with the in-sample residuals `in_sample`
/// of the same campaign (module documentation, "Support outliers"): support is measured by
/// the difference of the two ([`add_in_sample`]), and each flyover's samples weigh
/// `1 / (1 + (s_f / c)²)` in the joint model, with `s_f² = max(MSE_LOO,f − MSE_in,f, 0)`
/// its own support error and `c` twice the median `s_f` over the flyovers (at least
/// [`MIN_SUPPORT_SCALE_DB`]).
pub fn diagnose_with_in_sample(
    table: &ResidualTable,
    in_sample: &ResidualTable,
    options: &DiagnosisOptions,
) -> Result<Diagnosis, ValidationError> {
    check(options)?;
    let loo = Data::new(table, options, &[])?;
    let inside = Data::new(in_sample, options, &[])?;
    let weights = support_weights(table, (&loo, table), (&inside, in_sample));
    let mut d = diagnose_weighted(table, options, &weights)?;
    add_in_sample(&mut d, (&loo, table), (&inside, in_sample), options);
    Ok(d)
}

/// The weighted mean squared error of `x`'s samples, dB² (`weighted` by `w` too: `None`
/// for every sample).
fn weighted_mse(x: &Data, members: Option<&[usize]>) -> f64 {
    let (mut sq, mut w) = (0.0, 0.0);
    let mut add = |i: usize| {
        sq += x.weight[i] * x.error[i] * x.error[i];
        w += x.weight[i];
    };
    match members {
        Some(m) => m.iter().for_each(|&i| add(i)),
        None => (0..x.samples.len()).for_each(add),
    }
    sq / w
}

/// Floor of the scale `c` of the support-outlier weights, dB.
pub const MIN_SUPPORT_SCALE_DB: f64 = 0.5;

/// The support-outlier weight of each flyover of `table` (by flyover index; module
/// documentation).
fn support_weights(
    table: &ResidualTable,
    loo: (&Data, &ResidualTable),
    in_sample: (&Data, &ResidualTable),
) -> Vec<f64> {
    let mse_by_id = |(x, t): (&Data, &ResidualTable)| {
        let mut members: std::collections::HashMap<String, Vec<usize>> = Default::default();
        for (i, s) in x.samples.iter().enumerate() {
            members
                .entry(t.flyovers[s.flyover as usize].id.clone())
                .or_default()
                .push(i);
        }
        members
            .into_iter()
            .map(|(k, m)| (k, weighted_mse(x, Some(&m))))
            .collect::<std::collections::HashMap<String, f64>>()
    };
    let a = mse_by_id(loo);
    let b = mse_by_id(in_sample);
    let excess: Vec<f64> = table
        .flyovers
        .iter()
        .map(|f| match (a.get(&f.id), b.get(&f.id)) {
            (Some(x), Some(y)) => (x - y).max(0.0).sqrt(),
            (Some(x), None) => x.sqrt(),
            _ => f64::NAN,
        })
        .collect();
    let mut finite: Vec<f64> = excess.iter().copied().filter(|x| x.is_finite()).collect();
    finite.sort_by(f64::total_cmp);
    let median = finite.get(finite.len() / 2).copied().unwrap_or(0.0);
    let c = (2.0 * median).max(MIN_SUPPORT_SCALE_DB);
    // The Cauchy weight function of iteratively reweighted least squares (Holland and
    // Welsch, Commun. Statist. A6, 1977, Table 1), on the flyover's support error.
    excess
        .iter()
        .map(|&x| {
            if x.is_finite() {
                1.0 / (1.0 + (x / c).powi(2))
            } else {
                1.0
            }
        })
        .collect()
}

/// [`diagnose`] with a weight per flyover of `table` (empty: all 1).
fn diagnose_weighted(
    table: &ResidualTable,
    options: &DiagnosisOptions,
    flyover_weight: &[f64],
) -> Result<Diagnosis, ValidationError> {
    check(options)?;
    let data = Data::new(table, options, flyover_weight)?;
    let design = Design::new(table, &data, options);
    let folds = options.folds.min(data.flyovers).max(2);
    let stats = design.cross_products(&data, folds);

    // The models: every unit to drop, each as a set of terms.
    let support_terms: Vec<usize> = (0..design.terms.len())
        .filter(|&t| role_of(design.terms[t].variable) == Role::Support)
        .collect();
    let physical_terms: Vec<usize> = (0..design.terms.len())
        .filter(|&t| role_of(design.terms[t].variable) == Role::Physical)
        .collect();
    let groups = collinear_groups(&design, &data, &physical_terms, options.collinearity);
    let mut models: Vec<Vec<usize>> = vec![Vec::new(), (0..design.terms.len()).collect()];
    models.push(support_terms.clone());
    models.push(physical_terms.clone());
    let single_at = models.len();
    models.extend((0..design.terms.len()).map(|t| vec![t]));
    let mut group_at = Vec::new();
    for g in &groups {
        if g.len() > 1 {
            group_at.push(models.len());
            models.push(g.clone());
            for &m in g {
                models.push(g.iter().copied().filter(|&x| x != m).collect());
            }
        } else {
            group_at.push(usize::MAX);
        }
    }
    let fits = design.fold_inverses(&stats, folds, options.ridge);
    let sse: Vec<Vec<f64>> = models
        .par_iter()
        .map(|drop| {
            let fit = design.out_of_fold_fit(&data, &stats, &fits, drop, options.ridge);
            let mut sse = vec![0.0; data.flyovers];
            for (i, y) in fit.iter().enumerate() {
                sse[data.flyover[i]] += data.weight[i] * (data.error[i] - y).powi(2);
            }
            sse
        })
        .collect();
    let full = &sse[0];
    let baseline = &sse[1];
    let w_total: f64 = data.weight.iter().sum();
    let sum = |v: &[f64]| v.iter().sum::<f64>();
    let baseline_mse = sum(baseline) / w_total;
    let delta = |m: usize| -> Vec<f64> { sse[m].iter().zip(full).map(|(a, b)| a - b).collect() };
    let mut rng = SplitMix64(options.seed);
    let signs: Vec<Vec<bool>> = (0..options.flips)
        .map(|_| (0..data.flyovers).map(|_| rng.next() & 1 == 1).collect())
        .collect();
    // The test of a model `m` against the full one: the sign flips of its per-flyover
    // gains `Δ_f`. (The cross-fitted score `Σ w r δ`, which drops the `−Σ w δ²` of the
    // gain, was tried and rejected: on pure noise its smallest p-value over the variables
    // was 0.0002-0.006 in 12 of 12 synthetic tables, against 0.0002-0.13 for the gain.)
    let test = |m: usize| sign_flip_p_value(&delta(m), &signs);

    // Support: what the support terms explain alone (intercepts-only minus support-only).
    let support_delta: Vec<f64> = baseline.iter().zip(&sse[3]).map(|(a, b)| a - b).collect();
    let support_importance = sum(&support_delta) / w_total;
    let support_p = sign_flip_p_value(&support_delta, &signs);
    let term_importance = |t: usize| {
        let d = delta(single_at + t);
        let imp = sum(&d) / w_total;
        TermImportance {
            variable: design.terms[t].variable.name(),
            variable_id: design.terms[t].variable,
            importance_db2: imp,
            explained_rms_db: imp.max(0.0).sqrt(),
            p_value: test(single_at + t),
        }
    };
    let mut support_list: Vec<TermImportance> =
        support_terms.iter().map(|&t| term_importance(t)).collect();
    support_list.sort_by(|a, b| b.importance_db2.total_cmp(&a.importance_db2));
    let fit_all = design.fit_all(&stats, &[], options.ridge);
    let support_fit = design.contribution(&data, &fit_all, &support_terms);
    // The fit of every sample, once for all the partial curves.
    let fitted: Vec<f64> = design
        .rows
        .iter()
        .map(|row| row.iter().map(|&(j, x)| fit_all[j as usize] * x).sum())
        .collect();
    let (key_regions, direction_regions) = support_regions(table, &data, &support_fit);

    // Physical units.
    let mut ranking: Vec<RankedUnit> = Vec::new();
    for (gi, g) in groups.iter().enumerate() {
        let (d, member_importance, carrier, model) = if g.len() > 1 {
            let at = group_at[gi];
            let d = delta(at);
            let whole = sum(&sse[at]);
            let recovered: Vec<(usize, f64)> = g
                .iter()
                .enumerate()
                .map(|(k, &t)| (t, (whole - sum(&sse[at + 1 + k])) / w_total))
                .collect();
            let carrier = carrier_of(&design, &recovered, options.parsimony);
            let mi = recovered
                .iter()
                .map(|&(t, r)| (design.terms[t].variable.name(), r))
                .collect();
            (d, mi, carrier, at)
        } else {
            (delta(single_at + g[0]), Vec::new(), g[0], single_at + g[0])
        };
        let imp = sum(&d) / w_total;
        let variable = design.terms[carrier].variable;
        let mut members = vec![variable.name()];
        members.extend(
            g.iter()
                .filter(|&&t| t != carrier)
                .map(|&t| design.terms[t].variable.name()),
        );
        let mut effects = table.effects_acting_through(variable);
        for &t in g {
            for e in table.effects_acting_through(design.terms[t].variable) {
                if !effects.contains(&e) {
                    effects.push(e);
                }
            }
        }
        let name = if members.len() > 1 {
            format!("{} [{}]", members[0], members[1..].join(", "))
        } else {
            members[0].clone()
        };
        ranking.push(RankedUnit {
            name,
            carrier: variable.name(),
            carrier_id: variable,
            members,
            importance_db2: imp,
            explained_rms_db: imp.max(0.0).sqrt(),
            share: if baseline_mse > 0.0 {
                imp / baseline_mse
            } else {
                0.0
            },
            p_value: test(model),
            p_adjusted: f64::NAN,
            significant: false,
            member_importance_db2: member_importance,
            note: String::new(),
            effects,
            effects_in_model: Vec::new(),
            curve: partial_curve(&design, &data, &fit_all, &fitted, carrier, options.knots),
            flyover_gains: top_gains(table, &data, &d),
            rotor_state_slope: RotorStateSlope::of(&design.terms[carrier], &fit_all),
        });
    }
    ranking.sort_by(|a, b| {
        b.importance_db2
            .total_cmp(&a.importance_db2)
            .then(a.carrier_id.cmp(&b.carrier_id))
    });
    holm(&mut ranking);
    for u in &mut ranking {
        u.significant = u.p_adjusted <= options.alpha
            && u.importance_db2 > 0.0
            && u.explained_rms_db >= options.min_explained_rms_db;
        u.note = unit_note(u);
    }
    // What is established first: the significant units by importance, then the others.
    ranking.sort_by(|a, b| {
        b.significant
            .cmp(&a.significant)
            .then(b.importance_db2.total_cmp(&a.importance_db2))
            .then(a.carrier_id.cmp(&b.carrier_id))
    });
    let residual_rms = (data
        .error
        .iter()
        .zip(&data.weight)
        .map(|(e, w)| w * e * e)
        .sum::<f64>()
        / w_total)
        .sqrt();
    let support = SupportVerdict {
        importance_db2: support_importance,
        explained_rms_db: support_importance.max(0.0).sqrt(),
        share: if baseline_mse > 0.0 {
            support_importance / baseline_mse
        } else {
            0.0
        },
        p_value: support_p,
        sentence: String::new(),
        in_sample: None,
        terms: support_list,
        key_regions,
        direction_regions,
    };
    let mut d = Diagnosis {
        grains: data.grains.clone(),
        flyovers: data.flyovers,
        folds,
        peak_window_db: options.peak_window_db,
        residual_rms_db: residual_rms,
        baseline_rms_db: baseline_mse.max(0.0).sqrt(),
        joint_rms_db: (sum(full) / w_total).max(0.0).sqrt(),
        support,
        ranking,
        between_flights: between_flights(table, options.alpha, options.min_explained_rms_db),
        verdict: String::new(),
        statistic: format!(
            "joint additive model of the residual (smooth terms on {} knots, flight-level \
             terms of 2 degrees of freedom, group terms), ridge {}; conditional importance \
             = out-of-fold error lost when a term is dropped, {folds} folds grouped by \
             flyover; sign-flip test over flyovers ({} flips), Holm-adjusted; SEL, LAmax \
             and the LA frames within {} dB of each microphone's LAmax, equal weight per \
             grain",
            options.knots, options.ridge, options.flips, options.peak_window_db
        ),
    };
    d.support.sentence = support_sentence(&d);
    d.verdict = verdict(&d, options, &[]);
    Ok(d)
}

fn check(o: &DiagnosisOptions) -> Result<(), ValidationError> {
    let ok = o.folds >= 2
        && o.knots >= 2
        && o.knots <= 64
        && o.ridge.is_finite()
        && o.ridge > 0.0
        && o.peak_window_db.is_finite()
        && o.peak_window_db > 0.0
        && o.max_frames > 0
        && o.flips >= 19
        && o.alpha > 0.0
        && o.alpha < 1.0
        && o.min_explained_rms_db >= 0.0
        && o.collinearity > 0.0
        && o.collinearity <= 1.0
        && o.parsimony > 0.0
        && o.parsimony <= 1.0;
    if ok {
        Ok(())
    } else {
        Err(ValidationError::Option(format!(
            "diagnosis: folds {} (>= 2), knots {} (2-64), ridge {} (> 0), peak window {} dB \
             (> 0), flips {} (>= 19), alpha {} (0-1), floor {} dB (>= 0), collinearity {} and \
             parsimony {} (0-1]",
            o.folds,
            o.knots,
            o.ridge,
            o.peak_window_db,
            o.flips,
            o.alpha,
            o.min_explained_rms_db,
            o.collinearity,
            o.parsimony
        )))
    }
}

/// The samples used, their weights, flyovers and folds.
struct Data<'a> {
    samples: Vec<&'a ResidualSample>,
    error: Vec<f64>,
    weight: Vec<f64>,
    /// Grain index (0 SEL, 1 LAmax, 2 LA).
    grain: Vec<usize>,
    /// Flyover rank among those present.
    flyover: Vec<usize>,
    flyovers: usize,
    grains: Vec<GrainShare>,
}

impl<'a> Data<'a> {
    fn new(
        table: &'a ResidualTable,
        o: &DiagnosisOptions,
        flyover_weight: &[f64],
    ) -> Result<Data<'a>, ValidationError> {
        let finite = |s: &&ResidualSample| s.error_db().is_finite();
        let sel: Vec<&ResidualSample> = table.grain(Grain::Sel).filter(finite).collect();
        let lamax: Vec<&ResidualSample> = table.grain(Grain::Lamax).filter(finite).collect();
        let mut peak = std::collections::HashMap::new();
        for s in &lamax {
            peak.insert((s.flyover, s.mic), s.measured());
        }
        let frames: Vec<&ResidualSample> = table
            .grain(Grain::La)
            .filter(finite)
            .filter(|s| {
                peak.get(&(s.flyover, s.mic))
                    .is_some_and(|&p| s.measured() >= p - o.peak_window_db)
            })
            .collect();
        let stride = frames.len().div_ceil(o.max_frames).max(1);
        let frames: Vec<&ResidualSample> = frames.into_iter().step_by(stride).collect();
        let reference = sel.len().max(lamax.len()).max(1) as f64;
        let mut grains = Vec::new();
        let mut samples = Vec::new();
        let mut weight = Vec::new();
        let mut grain = Vec::new();
        for (g, (id, set)) in [
            (Grain::Sel, &sel),
            (Grain::Lamax, &lamax),
            (Grain::La, &frames),
        ]
        .into_iter()
        .enumerate()
        {
            if set.is_empty() {
                continue;
            }
            let w = reference / set.len() as f64;
            grains.push(GrainShare {
                grain: id,
                samples: set.len(),
                weight: w,
            });
            for s in set.iter() {
                samples.push(*s);
                weight.push(
                    w * flyover_weight
                        .get(s.flyover as usize)
                        .copied()
                        .unwrap_or(1.0),
                );
                grain.push(g);
            }
        }
        let mut present: Vec<u16> = samples.iter().map(|s| s.flyover).collect();
        present.sort_unstable();
        present.dedup();
        if present.len() < 3 {
            return Err(ValidationError::TooFewFlyovers {
                grain: "diagnosis (sel, lamax, la)".into(),
                flyovers: present.len(),
            });
        }
        let flyover = samples
            .iter()
            .map(|s| present.binary_search(&s.flyover).unwrap_or(0))
            .collect();
        Ok(Data {
            error: samples.iter().map(|s| s.error_db()).collect(),
            samples,
            weight,
            grain,
            flyover,
            flyovers: present.len(),
            grains,
        })
    }
}

/// How one variable enters the model.
#[derive(Debug, Clone)]
enum Basis {
    /// Hat functions on knots.
    Smooth { knots: Vec<f64> },
    /// Hat functions on [`FLIGHT_LEVEL_KNOTS`] knots (a line: one degree of freedom beyond
    /// the intercept, bounded beyond the end knots).
    FlightLevel { knots: Vec<f64> },
    /// The flight-level line of an atmospheric quantity with a slope that varies with the
    /// rotor state (module documentation): the tensor product of [`FLIGHT_LEVEL_KNOTS`]
    /// hat functions in the value and two in `α_TPP` (column `by`, knots `by_knots`).
    FlightLevelByRotorState {
        knots: Vec<f64>,
        by: usize,
        by_knots: [f64; 2],
    },
    /// One level per category.
    Categorical { levels: usize },
}

/// One term of the model.
#[derive(Debug, Clone)]
struct Term {
    variable: Variable,
    column: usize,
    basis: Basis,
    /// First feature.
    offset: usize,
    /// Features, the undefined one last.
    width: usize,
}

/// Number of intercepts (one per grain).
const INTERCEPTS: usize = 3;

/// Knots of a flight-level term: its minimum and maximum (module documentation).
pub const FLIGHT_LEVEL_KNOTS: usize = 2;

/// Features of every sample, as sparse rows.
struct Design {
    terms: Vec<Term>,
    features: usize,
    /// Per sample: `(feature, value)` pairs, the intercept first.
    rows: Vec<Vec<(u32, f64)>>,
}

/// The full model of one fold: the inverse of its regularised normal matrix and its
/// coefficients.
struct FullFit {
    inverse: nalgebra::DMatrix<f64>,
    beta: Vec<f64>,
}

/// Per-fold sums of the normal equations.
struct FoldStats {
    /// `X'WX`, dense row-major, per fold.
    xtx: Vec<Vec<f64>>,
    /// `X'We`, per fold.
    xte: Vec<Vec<f64>>,
}

impl Design {
    fn new(table: &ResidualTable, data: &Data, o: &DiagnosisOptions) -> Design {
        let mut terms = Vec::new();
        let rotor_state = rotor_state_knots(table, data);
        let mut offset = INTERCEPTS;
        for (c, column) in table.variables.iter().enumerate() {
            let values: Vec<f64> = data.samples.iter().map(|s| s.value(c)).collect();
            let finite: Vec<(f64, f64)> = values
                .iter()
                .zip(&data.weight)
                .filter(|(v, _)| v.is_finite())
                .map(|(&v, &w)| (v, w))
                .collect();
            if finite.is_empty() {
                continue;
            }
            let (lo, hi) = finite
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |(a, b), &(v, _)| {
                    (a.min(v), b.max(v))
                });
            if hi <= lo {
                continue;
            }
            let basis = match column.kind {
                VariableKind::Categorical => Basis::Categorical {
                    levels: column.labels.len().max(hi as usize + 1),
                },
                VariableKind::Continuous if flight_level(&values, data) => {
                    let knots = weighted_quantile_knots(finite, FLIGHT_LEVEL_KNOTS);
                    match rotor_state {
                        Some((by, by_knots)) if slope_varies_with_rotor_state(column.variable) => {
                            Basis::FlightLevelByRotorState {
                                knots,
                                by,
                                by_knots,
                            }
                        }
                        _ => Basis::FlightLevel { knots },
                    }
                }
                VariableKind::Continuous => Basis::Smooth {
                    knots: weighted_quantile_knots(finite, o.knots),
                },
            };
            let width = match &basis {
                Basis::Smooth { knots } => knots.len(),
                Basis::FlightLevel { knots } => knots.len(),
                Basis::FlightLevelByRotorState { knots, .. } => 2 * knots.len(),
                Basis::Categorical { levels } => *levels,
            } + 1;
            terms.push(Term {
                variable: column.variable,
                column: c,
                basis,
                offset,
                width,
            });
            offset += width;
        }
        let rows = data
            .samples
            .par_iter()
            .zip(&data.grain)
            .map(|(s, &g)| {
                let mut row = vec![(g as u32, 1.0)];
                for t in &terms {
                    let v = s.value(t.column);
                    let undefined = (t.offset + t.width - 1) as u32;
                    if !v.is_finite() {
                        row.push((undefined, 1.0));
                        continue;
                    }
                    match &t.basis {
                        Basis::Smooth { knots } | Basis::FlightLevel { knots } => {
                            for (j, h) in hat_weights(knots, v) {
                                if h != 0.0 {
                                    row.push(((t.offset + j) as u32, h));
                                }
                            }
                        }
                        Basis::FlightLevelByRotorState {
                            knots,
                            by,
                            by_knots,
                        } => {
                            let alpha = s.value(*by);
                            // Without α_TPP the mean of the two slopes.
                            let g = if alpha.is_finite() {
                                hat_weights(by_knots, alpha)
                            } else {
                                [(0, 0.5), (1, 0.5)]
                            };
                            for (j, h) in hat_weights(knots, v) {
                                for &(k, gk) in &g {
                                    if h * gk != 0.0 {
                                        row.push(((t.offset + 2 * j + k) as u32, h * gk));
                                    }
                                }
                            }
                        }
                        Basis::Categorical { levels } => {
                            let k = v as usize;
                            if v >= 0.0 && k < *levels {
                                row.push(((t.offset + k) as u32, 1.0));
                            } else {
                                row.push((undefined, 1.0));
                            }
                        }
                    }
                }
                row
            })
            .collect();
        Design {
            terms,
            features: offset,
            rows,
        }
    }

    /// The normal equations of each fold (parallel over folds, each summed in sample
    /// order: deterministic).
    fn cross_products(&self, data: &Data, folds: usize) -> FoldStats {
        let p = self.features;
        let per: Vec<(Vec<f64>, Vec<f64>)> = (0..folds)
            .into_par_iter()
            .map(|k| {
                let mut a = vec![0.0; p * p];
                let mut b = vec![0.0; p];
                for (i, row) in self.rows.iter().enumerate() {
                    if data.flyover[i] % folds != k {
                        continue;
                    }
                    let w = data.weight[i];
                    for &(j, x) in row {
                        let wx = w * x;
                        b[j as usize] += wx * data.error[i];
                        let r = j as usize * p;
                        for &(l, y) in row {
                            a[r + l as usize] += wx * y;
                        }
                    }
                }
                (a, b)
            })
            .collect();
        let (xtx, xte) = per.into_iter().unzip();
        FoldStats { xtx, xte }
    }

    /// The features kept when the terms `drop` are left out.
    fn kept(&self, drop: &[usize]) -> Vec<usize> {
        let mut keep: Vec<usize> = (0..INTERCEPTS).collect();
        for (t, term) in self.terms.iter().enumerate() {
            if !drop.contains(&t) {
                keep.extend(term.offset..term.offset + term.width);
            }
        }
        keep
    }

    /// Ridge coefficients on the features `keep` from the folds other than `skip`
    /// (`None`: every fold); full-length, zero for the features left out.
    fn solve(
        &self,
        stats: &FoldStats,
        skip: Option<usize>,
        keep: &[usize],
        ridge: f64,
    ) -> Vec<f64> {
        let (a, b) = self.normal_equations(stats, skip, keep, ridge);
        let mut beta = vec![0.0; self.features];
        if let Some(ch) = a.cholesky() {
            let x = ch.solve(&b);
            for (r, &i) in keep.iter().enumerate() {
                beta[i] = x[r];
            }
        }
        beta
    }

    /// The regularised normal equations on the features `keep` from the folds other than
    /// `skip` (`None`: every fold).
    fn normal_equations(
        &self,
        stats: &FoldStats,
        skip: Option<usize>,
        keep: &[usize],
        ridge: f64,
    ) -> (nalgebra::DMatrix<f64>, nalgebra::DVector<f64>) {
        let p = self.features;
        let q = keep.len();
        let mut a = nalgebra::DMatrix::<f64>::zeros(q, q);
        let mut b = nalgebra::DVector::<f64>::zeros(q);
        for (k, (xtx, xte)) in stats.xtx.iter().zip(&stats.xte).enumerate() {
            if Some(k) == skip {
                continue;
            }
            for (r, &i) in keep.iter().enumerate() {
                b[r] += xte[i];
                let row = &xtx[i * p..(i + 1) * p];
                for (c, &j) in keep.iter().enumerate() {
                    a[(r, c)] += row[j];
                }
            }
        }
        for (r, &i) in keep.iter().enumerate() {
            // Intercepts unpenalised; a tiny jitter keeps an empty grain solvable.
            a[(r, r)] += if i < INTERCEPTS { 1e-9 } else { ridge };
        }
        (a, b)
    }

    /// The fit on every sample without the terms `drop`.
    fn fit_all(&self, stats: &FoldStats, drop: &[usize], ridge: f64) -> Vec<f64> {
        self.solve(stats, None, &self.kept(drop), ridge)
    }

    /// Per fold, the inverse of the full model's regularised normal matrix and its
    /// coefficients (fitted without that fold): what every reduced model is derived from.
    fn fold_inverses(&self, stats: &FoldStats, folds: usize, ridge: f64) -> Vec<FullFit> {
        let all: Vec<usize> = (0..self.features).collect();
        (0..folds)
            .into_par_iter()
            .map(|k| {
                let (a, b) = self.normal_equations(stats, Some(k), &all, ridge);
                let inverse = a
                    .cholesky()
                    .map(|c| c.inverse())
                    .unwrap_or_else(|| nalgebra::DMatrix::zeros(all.len(), all.len()));
                let beta = (&inverse * b).iter().copied().collect();
                FullFit { inverse, beta }
            })
            .collect()
    }

    /// The out-of-fold prediction of every sample by the model without `drop`.
    ///
    /// The reduced fit comes from the full one without a new factorisation: for a symmetric
    /// positive-definite system `A β = b` with inverse `M`, the solution with the features
    /// `T` removed is `β_R − M_RT M_TT⁻¹ β_T` on the features `R` kept (the inverse of a
    /// partitioned matrix through its Schur complement, Golub and Van Loan, *Matrix
    /// Computations*, 4th ed., 2013, Sect. 3.2.11); when more features are dropped than
    /// kept, the kept system is solved directly.
    fn out_of_fold_fit(
        &self,
        data: &Data,
        stats: &FoldStats,
        fits: &[FullFit],
        drop: &[usize],
        ridge: f64,
    ) -> Vec<f64> {
        let folds = fits.len();
        let keep = self.kept(drop);
        let removed: Vec<usize> = {
            let mut is_kept = vec![false; self.features];
            keep.iter().for_each(|&j| is_kept[j] = true);
            (0..self.features).filter(|&j| !is_kept[j]).collect()
        };
        let betas: Vec<Vec<f64>> = (0..folds)
            .map(|k| {
                if removed.is_empty() {
                    return fits[k].beta.clone();
                }
                if removed.len() > keep.len() {
                    return self.solve(stats, Some(k), &keep, ridge);
                }
                let m = &fits[k].inverse;
                let t = removed.len();
                let mtt = nalgebra::DMatrix::from_fn(t, t, |r, c| m[(removed[r], removed[c])]);
                let bt = nalgebra::DVector::from_fn(t, |r, _| fits[k].beta[removed[r]]);
                let Some(z) = mtt.cholesky().map(|c| c.solve(&bt)) else {
                    return self.solve(stats, Some(k), &keep, ridge);
                };
                let mut beta = fits[k].beta.clone();
                for &i in &keep {
                    let correction: f64 = (0..t).map(|c| m[(i, removed[c])] * z[c]).sum();
                    beta[i] -= correction;
                }
                for &j in &removed {
                    beta[j] = 0.0;
                }
                beta
            })
            .collect();
        self.rows
            .iter()
            .enumerate()
            .map(|(i, row)| {
                let beta = &betas[data.flyover[i] % folds];
                row.iter().map(|&(j, x)| beta[j as usize] * x).sum()
            })
            .collect()
    }

    /// The fitted contribution of `terms` to each sample under `beta`.
    fn contribution(&self, data: &Data, beta: &[f64], terms: &[usize]) -> Vec<f64> {
        let ranges: Vec<(u32, u32)> = terms
            .iter()
            .map(|&t| {
                let term = &self.terms[t];
                (term.offset as u32, (term.offset + term.width) as u32)
            })
            .collect();
        (0..data.samples.len())
            .map(|i| {
                self.rows[i]
                    .iter()
                    .filter(|(j, _)| ranges.iter().any(|&(a, b)| *j >= a && *j < b))
                    .map(|&(j, x)| beta[j as usize] * x)
                    .sum()
            })
            .collect()
    }
}

/// Whether a continuous variable is constant within flyovers: its within-flyover variance
/// is at most 1 % of its total variance.
fn flight_level(values: &[f64], data: &Data) -> bool {
    let n = data.flyovers;
    let (mut s, mut s2, mut c) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let (mut ts, mut ts2, mut tc) = (0.0, 0.0, 0.0);
    for (&v, &f) in values.iter().zip(&data.flyover) {
        if v.is_finite() {
            s[f] += v;
            s2[f] += v * v;
            c[f] += 1.0;
            ts += v;
            ts2 += v * v;
            tc += 1.0;
        }
    }
    if tc < 2.0 {
        return false;
    }
    let total = ts2 - ts * ts / tc;
    let within: f64 = (0..n)
        .filter(|&f| c[f] > 0.0)
        .map(|f| s2[f] - s[f] * s[f] / c[f])
        .sum();
    total > 0.0 && within <= 0.01 * total
}

/// Whether the flight-level term of `variable` has a slope that varies with the rotor state
/// (module documentation): the quantities of the atmospheric state.
pub fn slope_varies_with_rotor_state(variable: Variable) -> bool {
    matches!(
        variable,
        Variable::Temperature
            | Variable::Humidity
            | Variable::Pressure
            | Variable::LapseRate
            | Variable::DensityAltitude
    )
}

/// The `α_TPP` column and its two knots for [`Basis::FlightLevelByRotorState`]: its
/// weighted 10th and 90th percentiles over the samples (`None` without the column, or when
/// any two of its eleven decile knots coincide: a campaign with few distinct `α_TPP`
/// values keeps one line per quantity).
fn rotor_state_knots(table: &ResidualTable, data: &Data) -> Option<(usize, [f64; 2])> {
    let c = table.column(Variable::AlphaTpp)?;
    let finite: Vec<(f64, f64)> = data
        .samples
        .iter()
        .zip(&data.weight)
        .map(|(s, &w)| (s.value(c), w))
        .filter(|(v, _)| v.is_finite())
        .collect();
    if finite.is_empty() {
        return None;
    }
    // Knots at 0, 0.1, ..., 1: the second and the tenth are the 10th and 90th percentiles.
    let k = weighted_quantile_knots(finite, 11);
    (k.len() == 11 && k[9] > k[1]).then_some((c, [k[1], k[9]]))
}

/// Knots at the weighted quantiles `0, 1/(K−1), ..., 1` of `values` (deduplicated).
fn weighted_quantile_knots(mut values: Vec<(f64, f64)>, knots: usize) -> Vec<f64> {
    values.sort_by(|a, b| a.0.total_cmp(&b.0));
    let total: f64 = values.iter().map(|p| p.1).sum();
    let mut out: Vec<f64> = Vec::with_capacity(knots);
    let mut acc = 0.0;
    let mut next = 0;
    for &(v, w) in &values {
        acc += w;
        while next < knots && acc >= total * next as f64 / (knots - 1) as f64 {
            out.push(v);
            next += 1;
        }
    }
    while out.len() < knots {
        out.push(values.last().map_or(0.0, |p| p.0));
    }
    out[0] = values[0].0;
    out.dedup();
    out
}

/// The hat-function weights of `v` on `knots` (clamped to the end knots).
fn hat_weights(knots: &[f64], v: f64) -> [(usize, f64); 2] {
    let n = knots.len();
    if n == 1 || v <= knots[0] {
        return [(0, 1.0), (0, 0.0)];
    }
    if v >= knots[n - 1] {
        return [(n - 1, 1.0), (0, 0.0)];
    }
    let j = knots.partition_point(|&k| k <= v).clamp(1, n - 1) - 1;
    let t = (v - knots[j]) / (knots[j + 1] - knots[j]);
    [(j, 1.0 - t), (j + 1, t)]
}

/// Groups of collinear physical terms (union of pairs with `η² >= threshold` either way);
/// every physical term is in exactly one group, in term order.
fn collinear_groups(
    design: &Design,
    data: &Data,
    physical: &[usize],
    threshold: f64,
) -> Vec<Vec<usize>> {
    let n = physical.len();
    let stride = data.samples.len().div_ceil(20_000).max(1);
    let idx: Vec<usize> = (0..data.samples.len()).step_by(stride).collect();
    let value = |t: usize, i: usize| data.samples[i].value(design.terms[t].column);
    // A discrete label per sample for each term: its category, or one of
    // [`COLLINEARITY_BINS`] equal-count bins of its values.
    let labels: Vec<Vec<usize>> = physical
        .iter()
        .map(|&t| {
            let values: Vec<f64> = idx.iter().map(|&i| value(t, i)).collect();
            let mut sorted: Vec<f64> = values.iter().copied().filter(|v| v.is_finite()).collect();
            sorted.sort_by(f64::total_cmp);
            let edges: Vec<f64> = (1..COLLINEARITY_BINS)
                .filter_map(|k| sorted.get(k * sorted.len() / COLLINEARITY_BINS).copied())
                .collect();
            values
                .iter()
                .map(|&v| {
                    if !v.is_finite() {
                        return usize::MAX;
                    }
                    match &design.terms[t].basis {
                        Basis::Categorical { .. } => v as usize,
                        _ => edges.partition_point(|&e| e <= v),
                    }
                })
                .collect()
        })
        .collect();
    let mut parent: Vec<usize> = (0..n).collect();
    fn root(p: &mut [usize], mut a: usize) -> usize {
        while p[a] != a {
            p[a] = p[p[a]];
            a = p[a];
        }
        a
    }
    for a in 0..n {
        for b in 0..n {
            if a == b {
                continue;
            }
            let ta = physical[a];
            let eta = match design.terms[ta].basis {
                // A categorical target: nested in `b` (a function of it).
                Basis::Categorical { .. } => {
                    if is_function_of(&labels[a], &labels[b]) {
                        1.0
                    } else {
                        0.0
                    }
                }
                _ => {
                    let x: Vec<f64> = idx.iter().map(|&i| value(ta, i)).collect();
                    correlation_ratio(&x, &labels[b])
                }
            };
            if eta >= threshold {
                let (ra, rb) = (root(&mut parent, a), root(&mut parent, b));
                if ra != rb {
                    parent[ra.max(rb)] = ra.min(rb);
                }
            }
        }
    }
    let mut groups: Vec<Vec<usize>> = Vec::new();
    let mut of_root: Vec<Option<usize>> = vec![None; n];
    for (a, &term) in physical.iter().enumerate() {
        let r = root(&mut parent, a);
        match of_root[r] {
            Some(g) => groups[g].push(term),
            None => {
                of_root[r] = Some(groups.len());
                groups.push(vec![term]);
            }
        }
    }
    groups
}

/// Equal-count bins of a continuous variable in the collinearity test.
pub const COLLINEARITY_BINS: usize = 20;

/// Whether `coarse` is a function of `fine` (every label of `fine` holds one of `coarse`).
fn is_function_of(coarse: &[usize], fine: &[usize]) -> bool {
    let mut seen = std::collections::HashMap::new();
    coarse
        .iter()
        .zip(fine)
        .all(|(&c, &f)| *seen.entry(f).or_insert(c) == c)
}

/// Correlation ratio `η² = 1 − SS_within / SS_total` of `x` over the groups `labels`
/// (Pearson 1903; undefined values left out).
fn correlation_ratio(x: &[f64], labels: &[usize]) -> f64 {
    let mut groups: std::collections::HashMap<usize, (f64, f64, f64)> = Default::default();
    let (mut s, mut s2, mut c) = (0.0f64, 0.0f64, 0.0f64);
    for (&v, &l) in x.iter().zip(labels) {
        if !v.is_finite() || l == usize::MAX {
            continue;
        }
        let g = groups.entry(l).or_insert((0.0, 0.0, 0.0));
        g.0 += v;
        g.1 += v * v;
        g.2 += 1.0;
        s += v;
        s2 += v * v;
        c += 1.0;
    }
    let total = s2 - s * s / c.max(1.0);
    if total.is_nan() || total <= 0.0 {
        return 0.0;
    }
    let within: f64 = groups.values().map(|g| g.1 - g.0 * g.0 / g.2).sum();
    (1.0 - within / total).clamp(0.0, 1.0)
}

/// The member that carries a group: the best recovery, or a coarser member (fewer
/// features) within `parsimony` of it.
fn carrier_of(design: &Design, recovered: &[(usize, f64)], parsimony: f64) -> usize {
    let best = recovered
        .iter()
        .max_by(|a, b| a.1.total_cmp(&b.1).then(b.0.cmp(&a.0)))
        .map_or((0, 0.0), |&p| p);
    recovered
        .iter()
        .filter(|&&(_, r)| best.1 > 0.0 && r >= parsimony * best.1)
        .min_by_key(|&&(t, _)| (design.terms[t].width, t))
        .map_or(best.0, |&(t, _)| t)
}

/// The five flyovers with the largest gains `d_f`, per unit weight of the flyover.
fn top_gains(table: &ResidualTable, data: &Data, d: &[f64]) -> Vec<(String, f64)> {
    let mut weight = vec![0.0; data.flyovers];
    let mut id = vec![String::new(); data.flyovers];
    for (i, s) in data.samples.iter().enumerate() {
        weight[data.flyover[i]] += data.weight[i];
        id[data.flyover[i]] = table.flyovers[s.flyover as usize].id.clone();
    }
    let mut g: Vec<(String, f64)> = (0..data.flyovers)
        .filter(|&f| weight[f] > 0.0)
        .map(|f| (id[f].clone(), d[f] / weight[f]))
        .collect();
    g.sort_by(|a, b| b.1.total_cmp(&a.1).then(a.0.cmp(&b.0)));
    g.truncate(5);
    g
}

/// One-sided sign-flip p-value of `Σ d_f > 0` (module documentation). (A signed-rank
/// version, robust to large gains, was tried: it lost the lapse-rate case of the path test
/// in docs/validation.md, p 0.0012 -> 0.0042, and gained nothing elsewhere.)
fn sign_flip_p_value(d: &[f64], signs: &[Vec<bool>]) -> f64 {
    let observed: f64 = d.iter().sum();
    let reached = signs
        .iter()
        .filter(|s| {
            let t: f64 = d
                .iter()
                .zip(s.iter())
                .map(|(&x, &flip)| if flip { -x } else { x })
                .sum();
            t >= observed - 1e-12 * observed.abs()
        })
        .count();
    (1 + reached) as f64 / (1 + signs.len()) as f64
}

/// Holm's step-down adjustment of the units' p-values, in place.
fn holm(units: &mut [RankedUnit]) {
    let m = units.len();
    let mut order: Vec<usize> = (0..m).collect();
    order.sort_by(|&a, &b| {
        units[a]
            .p_value
            .total_cmp(&units[b].p_value)
            .then(a.cmp(&b))
    });
    let mut running: f64 = 0.0;
    for (rank, &u) in order.iter().enumerate() {
        running = running.max(((m - rank) as f64 * units[u].p_value).min(1.0));
        units[u].p_adjusted = running;
    }
}

/// The partial residual of `term` (error minus every other fitted term), binned over its
/// knots or categories, with standard errors of the mean over flyovers (`beta` the fit on
/// every sample, `fit` its value at each sample).
fn partial_curve(
    design: &Design,
    data: &Data,
    beta: &[f64],
    fit: &[f64],
    term: usize,
    knots: usize,
) -> Vec<CurvePoint> {
    let t = &design.terms[term];
    let own = design.contribution(data, beta, &[term]);
    let values: Vec<f64> = data.samples.iter().map(|s| s.value(t.column)).collect();
    // Bins: categories, or equal-count bins of the values.
    let edges: Vec<f64> = match &t.basis {
        Basis::Categorical { .. } => Vec::new(),
        _ => {
            let finite: Vec<(f64, f64)> = values
                .iter()
                .zip(&data.weight)
                .filter(|(v, _)| v.is_finite())
                .map(|(&v, &w)| (v, w))
                .collect();
            let mut k = weighted_quantile_knots(finite, knots.max(2) + 1);
            k.pop();
            k.remove(0);
            k
        }
    };
    let bin_of = |v: f64| -> usize {
        if !v.is_finite() {
            return usize::MAX;
        }
        match &t.basis {
            Basis::Categorical { .. } => v as usize,
            _ => edges.partition_point(|&e| e <= v),
        }
    };
    let mut bins: std::collections::BTreeMap<usize, Vec<usize>> = Default::default();
    for (i, &v) in values.iter().enumerate() {
        bins.entry(bin_of(v)).or_default().push(i);
    }
    bins.into_iter()
        .filter(|(b, _)| *b != usize::MAX)
        .map(|(b, members)| {
            let w: f64 = members.iter().map(|&i| data.weight[i]).sum();
            let partial = |i: usize| data.error[i] - fit[i] + own[i];
            let mean = members
                .iter()
                .map(|&i| data.weight[i] * partial(i))
                .sum::<f64>()
                / w;
            // Standard error over the flyovers' means in the bin.
            let mut per: std::collections::BTreeMap<usize, (f64, f64)> = Default::default();
            for &i in &members {
                let e = per.entry(data.flyover[i]).or_insert((0.0, 0.0));
                e.0 += data.weight[i] * partial(i);
                e.1 += data.weight[i];
            }
            let means: Vec<f64> = per.values().map(|(s, w)| s / w).collect();
            let nf = means.len() as f64;
            let m = means.iter().sum::<f64>() / nf;
            let stderr = if means.len() > 1 {
                (means.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (nf - 1.0) / nf).sqrt()
            } else {
                f64::NAN
            };
            let x = members
                .iter()
                .map(|&i| data.weight[i] * values[i])
                .sum::<f64>()
                / w;
            let (lo, hi) = members
                .iter()
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, &i| {
                    (a.0.min(values[i]), a.1.max(values[i]))
                });
            let label = match &t.basis {
                Basis::Categorical { .. } => b.to_string(),
                _ => format!("{lo:.4} .. {hi:.4}"),
            };
            CurvePoint {
                label,
                x: if matches!(t.basis, Basis::Categorical { .. }) {
                    b as f64
                } else {
                    x
                },
                mean_db: mean,
                stderr_db: stderr,
                count: members.len(),
            }
        })
        .collect()
}

/// The key-region and direction-region cells of the samples: tertiles of α_TPP, C_T and μ
/// (cut on the leave-one-out samples), θ3 bands (0-30-60-80-90 deg and beyond) × φ3
/// quadrants centred ahead, left, behind and right.
struct Cells {
    columns: [Option<usize>; 5],
    cuts: [[f64; 2]; 3],
}

/// `(rms_db, share)` of a region from its cell and its members' sample indices.
type RegionMeasure<'a> = dyn Fn(&[usize], &[usize]) -> (f64, f64) + 'a;

/// Edges of the θ3 bands of the direction cells, deg.
pub(crate) const THETA_EDGES: [f64; 4] = [30.0, 60.0, 80.0, 90.0];

/// The φ3 quadrants of the direction cells, centred on 0° (ahead), 90° (left), 180°
/// (behind) and 270° (right).
pub(crate) const SIDES: [&str; 4] = ["ahead", "left", "behind", "right"];

/// The direction cell `[θ3 band, φ3 quadrant]` of a direction: the band is the number of
/// [`THETA_EDGES`] at or below θ3 (0 for 0-30°, ..., 4 beyond 90°), the quadrant indexes
/// [`SIDES`].
pub(crate) fn direction_cell(theta3_deg: f64, phi3_deg: f64) -> [usize; 2] {
    let band = THETA_EDGES.iter().filter(|&&e| theta3_deg >= e).count();
    let side = ((phi3_deg.rem_euclid(360.0) + 45.0) / 90.0).floor() as usize % 4;
    [band, side]
}

impl Cells {
    fn new(table: &ResidualTable, data: &Data) -> Cells {
        let columns = [
            Variable::AlphaTpp,
            Variable::ThrustCoefficient,
            Variable::AdvanceRatio,
            Variable::Theta3,
            Variable::Phi3,
        ]
        .map(|v| table.column(v));
        let cuts = [0, 1, 2].map(|d| {
            let mut v: Vec<f64> = (0..data.samples.len())
                .map(|i| value(data, i, columns[d]))
                .filter(|x| x.is_finite())
                .collect();
            v.sort_by(f64::total_cmp);
            if v.is_empty() {
                [f64::NAN; 2]
            } else {
                [v[v.len() / 3], v[2 * v.len() / 3]]
            }
        });
        Cells { columns, cuts }
    }

    fn key(&self, _table: &ResidualTable, data: &Data, i: usize) -> Option<[usize; 3]> {
        let x = [0, 1, 2].map(|d| value(data, i, self.columns[d]));
        x.iter()
            .all(|v| v.is_finite())
            .then(|| [0, 1, 2].map(|d| self.cuts[d].iter().filter(|&&c| x[d] > c).count()))
    }

    fn direction(&self, _table: &ResidualTable, data: &Data, i: usize) -> Option<[usize; 2]> {
        let (t, p) = (
            value(data, i, self.columns[3]),
            value(data, i, self.columns[4]),
        );
        (t.is_finite() && p.is_finite()).then(|| direction_cell(t, p))
    }

    fn describe_key(&self, table: &ResidualTable, data: &Data, m: &[usize]) -> (String, String) {
        let range = |c: Option<usize>| {
            m.iter()
                .map(|&i| value(data, i, c))
                .filter(|v| v.is_finite())
                .fold((f64::INFINITY, f64::NEG_INFINITY), |a, v| {
                    (a.0.min(v), a.1.max(v))
                })
        };
        let (a, t, u) = (
            range(self.columns[0]),
            range(self.columns[1]),
            range(self.columns[2]),
        );
        let label = format!(
            "alpha_TPP {:.1} .. {:.1} deg, C_T {:.5} .. {:.5}, mu {:.3} .. {:.3}",
            a.0, a.1, t.0, t.1, u.0, u.1
        );
        let mut types: Vec<String> = m
            .iter()
            .map(|&i| {
                table.flyovers[data.samples[i].flyover as usize]
                    .flight_type
                    .clone()
            })
            .collect();
        types.sort();
        types.dedup();
        let advice = format!(
            "fly more conditions in this key region (now from {}): repeat them on other days \
             and at other masses, so that neighbouring keys bracket each condition",
            types.join(", ")
        );
        (label, advice)
    }

    /// The samples of `data` in each key (`key`) or direction cell.
    fn group(
        &self,
        table: &ResidualTable,
        data: &Data,
        key: bool,
    ) -> std::collections::BTreeMap<Vec<usize>, Vec<usize>> {
        let mut by: std::collections::BTreeMap<Vec<usize>, Vec<usize>> = Default::default();
        for i in 0..data.samples.len() {
            let c = if key {
                self.key(table, data, i).map(|k| k.to_vec())
            } else {
                self.direction(table, data, i).map(|k| k.to_vec())
            };
            if let Some(c) = c {
                by.entry(c).or_default().push(i);
            }
        }
        by
    }

    /// The five regions of largest share, worst first: each cell's members, the weighted
    /// mean of `mean_of` over them, and `(rms_db, share)` from `measure(cell, members)`.
    fn regions(
        &self,
        table: &ResidualTable,
        data: &Data,
        key: bool,
        mean_of: &[f64],
        measure: &RegionMeasure,
    ) -> Vec<SupportRegion> {
        let mut out: Vec<SupportRegion> = self
            .group(table, data, key)
            .into_iter()
            .map(|(k, m)| {
                let w: f64 = m.iter().map(|&i| data.weight[i]).sum();
                let mean = m.iter().map(|&i| data.weight[i] * mean_of[i]).sum::<f64>() / w;
                let mut fl: Vec<usize> = m.iter().map(|&i| data.flyover[i]).collect();
                fl.sort_unstable();
                fl.dedup();
                let (label, advice) = if key {
                    self.describe_key(table, data, &m)
                } else {
                    self.describe_direction(&k)
                };
                let (rms_db, share) = measure(&k, &m);
                SupportRegion {
                    label,
                    rms_db,
                    mean_db: mean,
                    share,
                    samples: m.len(),
                    flyovers: fl.len(),
                    advice,
                }
            })
            .collect();
        out.sort_by(|a, b| b.share.total_cmp(&a.share));
        out.truncate(5);
        out
    }

    fn describe_direction(&self, k: &[usize]) -> (String, String) {
        let lo = if k[0] == 0 {
            0.0
        } else {
            THETA_EDGES[k[0] - 1]
        };
        let hi = THETA_EDGES.get(k[0]).copied().unwrap_or(180.0);
        let side = SIDES[k[1] % 4];
        let label = format!("theta3 {lo:.0} .. {hi:.0} deg, {side}");
        let advice = if lo >= 60.0 {
            format!(
                "directions near the rotor plane, {side}: passes at larger lateral offsets or \
                 lower heights, and longer recordings, so that microphones see them from \
                 more conditions"
            )
        } else {
            format!(
                "directions below the helicopter, {side}: more passes over the array in the \
                 conditions that see them"
            )
        };
        (label, advice)
    }
}

/// The value of column `c` of sample `i` (`NaN` when absent).
fn value(data: &Data, i: usize, c: Option<usize>) -> f64 {
    c.map(|c| data.samples[i].value(c)).unwrap_or(f64::NAN)
}

/// Where the fitted support error lies, by key and direction cells ([`Cells`]), worst first
/// (at most five each).
fn support_regions(
    table: &ResidualTable,
    data: &Data,
    fit: &[f64],
) -> (Vec<SupportRegion>, Vec<SupportRegion>) {
    let cells = Cells::new(table, data);
    let total: f64 = fit.iter().zip(&data.weight).map(|(f, w)| w * f * f).sum();
    let regions = |key: bool| {
        let square = |_: &[usize], m: &[usize]| {
            let w: f64 = m.iter().map(|&i| data.weight[i]).sum();
            let sq: f64 = m.iter().map(|&i| data.weight[i] * fit[i] * fit[i]).sum();
            ((sq / w).sqrt(), if total > 0.0 { sq / total } else { 0.0 })
        };
        cells.regions(table, data, key, fit, &square)
    };
    (regions(true), regions(false))
}

fn support_sentence(d: &Diagnosis) -> String {
    let s = &d.support;
    let mut out = match &s.in_sample {
        Some(i) => format!(
            "the in-sample run (each flyover's own hemispheres in the database) has {:.2} dB rms \
             against {:.2} dB rms left one out: database support accounts for {:.2} dB rms \
             ({:.0} % of the squared error)",
            i.in_sample_rms_db,
            i.leave_one_out_rms_db,
            i.support_rms_db,
            100.0 * i.share.max(0.0)
        ),
        None => "no in-sample run (hemiprint validate makes one unless --no-in-sample)".into(),
    };
    if s.in_sample.as_ref().is_some_and(|i| i.share >= 0.5) {
        // What the in-sample run cannot tell from support: a change at the source that
        // differs between flyovers is carried by each flyover's own hemispheres.
        out.push_str(
            " (this part also holds any emission change that differs between flyovers, which \
             each flyover's own hemispheres carry in-sample: the one-variable view's \
             flight-level variables and a fitted correction, `--versus ...,fit:VARIABLE`, \
             test one)",
        );
    }
    out.push_str(&format!(
        "; the support variables predict {:.2} dB rms of it out of fold (p = {:.3})",
        s.explained_rms_db, s.p_value
    ));
    let (keys, directions) = match &s.in_sample {
        Some(i) => (&i.key_regions, &i.direction_regions),
        None => (&s.key_regions, &s.direction_regions),
    };
    if let Some(k) = keys.first() {
        out.push_str(&format!(
            "; most in the key region {} ({:.0} %, mean error {:+.2} dB)",
            k.label,
            100.0 * k.share,
            k.mean_db
        ));
    }
    if let Some(r) = directions.first() {
        out.push_str(&format!(
            " and the directions {} ({:.0} %, mean error {:+.2} dB)",
            r.label,
            100.0 * r.share,
            r.mean_db
        ));
    }
    out
}

/// `"; " + ` the unit's [`RotorStateSlope::clause`], or nothing.
fn rotor_state_clause(u: &RankedUnit) -> String {
    u.rotor_state_slope
        .as_ref()
        .map(|r| format!("; {}", r.clause()))
        .unwrap_or_default()
}

/// The report's sentence of a ranked unit: the effects that act through it, and those of
/// them the validated model holds already.
fn unit_note(u: &RankedUnit) -> String {
    super::attribution::effects_note(&u.effects, &u.effects_in_model)
}

impl Diagnosis {
    /// Separates, for each ranked unit, the effects the validated model holds already
    /// (`model`: its effect names) from those a user could add, and rewrites the notes and
    /// the verdict: an effect already in the model does not model what is left, so a unit
    /// through which only such effects act is one to write an effect (or a fitted
    /// correction) for.
    pub fn against_model(&mut self, model: &[String], options: &DiagnosisOptions) {
        for u in &mut self.ranking {
            split_model_effects(u, model);
        }
        self.verdict = verdict(self, options, model);
    }
}

/// Moves the effects of `u` that `model` holds into [`RankedUnit::effects_in_model`] and
/// rewrites its note.
fn split_model_effects(u: &mut RankedUnit, model: &[String]) {
    let (offered, inside) =
        super::attribution::split_against_model(std::mem::take(&mut u.effects), model);
    u.effects = offered;
    u.effects_in_model.extend(inside);
    u.note = unit_note(u);
}

/// The verdict: support first, then the first significant physical unit with what to try
/// (the catalog's effects acting through it, each added to `model`, the validated model's
/// effect names, "seed" when not known; else a fitted correction).
fn verdict(d: &Diagnosis, o: &DiagnosisOptions, model: &[String]) -> String {
    let model = if model.is_empty() {
        "seed".to_string()
    } else {
        crate::effects::written_with_presets(model)
    };
    let mut out = format!("Support: {}.", d.support.sentence);
    match d.ranking.iter().find(|u| u.significant) {
        Some(u) => {
            out.push_str(&format!(
                " Beyond support, {} explains {:.2} dB rms (p = {:.4} after Holm; {}{}).",
                u.name,
                u.explained_rms_db,
                u.p_adjusted,
                u.note,
                rotor_state_clause(u)
            ));
            if u.effects.is_empty() {
                out.push_str(&format!(
                    " To model it, write an effect that acts through {} (a source-stage \
                     change of the emission with the emission state, THEORY.md section 3.5, \
                     or a propagation term; examples/custom_effect.rs shows one registered \
                     and validated) and validate with it.",
                    u.name
                ));
            } else {
                out.push_str(&format!(
                    " To see whether {} models it, validate with it added: `hemiprint \
                     validate CAMPAIGN --effects {model} --versus {model},{}`{}.",
                    u.effects[0],
                    u.effects[0],
                    if u.effects.len() > 1 {
                        format!(" (likewise {})", u.effects[1..].join(", "))
                    } else {
                        String::new()
                    }
                ));
            }
            if let Some(fit) = crate::effects::fitted::name_of(u.carrier_id) {
                out.push_str(&format!(
                    " A fitted correction measures it before any physics is written: \
                     `hemiprint validate CAMPAIGN --effects {model} --versus {model},{fit}` (a line \
                     per band in {}, fitted in each fold on the other flyovers only, THEORY.md \
                     section 3.7).",
                    u.carrier
                ));
            }
        }
        None => out.push_str(&format!(
            " No physical variable explains a significant share beyond support (family-wise \
             level {}, floor {} dB rms){}.",
            o.alpha,
            o.min_explained_rms_db,
            d.ranking
                .first()
                .map(|u| format!(
                    "; the first is {} ({:.2} dB rms, p = {:.3} after Holm{})",
                    u.name,
                    u.explained_rms_db,
                    u.p_adjusted,
                    rotor_state_clause(u)
                ))
                .unwrap_or_default()
        )),
    }
    if let Some(b) = &d.between_flights {
        out.push_str(&between_flights_sentence(b));
    }
    out
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn hat_weights_interpolate_between_knots_and_clamp() {
        let k = [0.0, 1.0, 3.0];
        assert_eq!(hat_weights(&k, 0.5), [(0, 0.5), (1, 0.5)]);
        assert_eq!(hat_weights(&k, 2.0), [(1, 0.5), (2, 0.5)]);
        assert_eq!(hat_weights(&k, -1.0)[0], (0, 1.0));
        assert_eq!(hat_weights(&k, 9.0)[0], (2, 1.0));
    }

    #[test]
    fn correlation_ratio_of_a_function_is_one_and_of_noise_near_zero() {
        let labels: Vec<usize> = (0..1000).map(|i| i % 10).collect();
        let f: Vec<f64> = labels.iter().map(|&l| (l as f64).sin()).collect();
        assert!((correlation_ratio(&f, &labels) - 1.0).abs() < 1e-12);
        let noise: Vec<f64> = (0..1000).map(|i| ((i * 7919) % 1000) as f64).collect();
        assert!(correlation_ratio(&noise, &labels) < 0.05);
    }

    #[test]
    fn effects_the_model_holds_are_not_offered_as_the_remedy() {
        let mut u = RankedUnit {
            name: "tilt-vs-support-fore-aft".into(),
            carrier: "tilt-vs-support-fore-aft".into(),
            carrier_id: Variable::TiltVsSupportForeAft,
            members: vec![],
            importance_db2: 1.0,
            explained_rms_db: 1.0,
            share: 0.5,
            p_value: 0.001,
            p_adjusted: 0.01,
            significant: true,
            member_importance_db2: vec![],
            effects: vec!["wind-trim".into()],
            effects_in_model: vec![],
            note: String::new(),
            curve: vec![],
            flyover_gains: vec![],
            rotor_state_slope: None,
        };
        let mut v = u.clone();
        split_model_effects(&mut u, &["doppler".into(), "wind-trim".into()]);
        assert!(u.effects.is_empty() && u.effects_in_model == ["wind-trim"]);
        assert!(
            u.note.starts_with("no effect outside the validated model"),
            "{}",
            u.note
        );
        split_model_effects(&mut v, &["doppler".into()]);
        assert_eq!(v.effects, ["wind-trim"]);
        assert_eq!(v.note, "acting through it: wind-trim");
        // Another convention of an effect in the model is not offered: Doc 32's
        // absorption beside the seed's models nothing the model lacks.
        let mut w = RankedUnit {
            effects: vec![
                "wind-refraction".into(),
                "doc32-absorption".into(),
                "atmospheric-absorption".into(),
            ],
            ..v.clone()
        };
        split_model_effects(&mut w, &["atmospheric-absorption".into()]);
        assert_eq!(w.effects, ["wind-refraction"]);
        assert_eq!(w.effects_in_model, ["atmospheric-absorption"]);
        assert_eq!(
            w.note,
            "acting through it: wind-refraction; in the validated model already: \
             atmospheric-absorption"
        );
    }

    #[test]
    fn holm_adjusts_step_down_and_keeps_monotone() {
        let unit = |p: f64| RankedUnit {
            name: String::new(),
            carrier: String::new(),
            carrier_id: Variable::Mass,
            members: vec![],
            importance_db2: 0.0,
            explained_rms_db: 0.0,
            share: 0.0,
            p_value: p,
            p_adjusted: f64::NAN,
            significant: false,
            member_importance_db2: vec![],
            effects: vec![],
            note: String::new(),
            effects_in_model: vec![],
            curve: vec![],
            flyover_gains: vec![],
            rotor_state_slope: None,
        };
        let mut u = vec![unit(0.01), unit(0.04), unit(0.03)];
        holm(&mut u);
        // Sorted 0.01, 0.03, 0.04: 3 x 0.01 = 0.03, 2 x 0.03 = 0.06, max(0.06, 0.04) = 0.06.
        assert!((u[0].p_adjusted - 0.03).abs() < 1e-12);
        assert!((u[2].p_adjusted - 0.06).abs() < 1e-12);
        assert!((u[1].p_adjusted - 0.06).abs() < 1e-12);
    }

    #[test]
    fn sign_flip_p_value_is_small_for_consistent_gains_and_large_for_symmetric_ones() {
        let mut rng = SplitMix64(1);
        let signs: Vec<Vec<bool>> = (0..999)
            .map(|_| (0..20).map(|_| rng.next() & 1 == 1).collect())
            .collect();
        let consistent = vec![1.0; 20];
        assert!(sign_flip_p_value(&consistent, &signs) < 0.005);
        let symmetric: Vec<f64> = (0..20)
            .map(|i| if i % 2 == 0 { 1.0 } else { -1.0 })
            .collect();
        assert!(sign_flip_p_value(&symmetric, &signs) > 0.3);
    }
}
