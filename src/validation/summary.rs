//! The `summary.json` document of a validation run (schema `hemiprint-validation/1`,
//! documented field by field in `docs/validation.md`).
//!
//! [`summarise`] turns a [`LooResult`] into a [`Summary`]: statistics at every grain
//! (overall, per flyover, per flight type, per microphone, per ground, per band), the
//! "where it fails" views (mean error in (mu, alpha_TPP), (mu, C_T) and (theta3, phi3)
//! cells, per band, over time within flyovers, inside versus outside the hull), and the
//! attribution ranking (`attribution`, best first). [`super::compare`] adds the
//! before/after of a second effect list.

use super::ValidationError;
use super::attribution::{Attribution, AttributionOptions, CurvePoint, PairAttribution, attribute};
use super::compare::Comparison;
use super::diagnosis::{Diagnosis, DiagnosisOptions, diagnose, diagnose_with_in_sample};
use super::loo::{LooResult, SkippedFlyover};
use super::residuals::{
    ErrorStatistics, Grain, Grouping, ResidualTable, cell_means, error_statistics,
    grouped_statistics,
};
use crate::effects::Variable;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// The schema identifier written in every summary.
pub const SCHEMA: &str = "hemiprint-validation/1";

/// Statistics of one group of residuals.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GroupStatistics {
    /// Group name (flyover id, flight type, microphone id, ground label, band, `all`).
    pub group: String,
    /// Number of residuals.
    pub count: usize,
    /// Mean error (predicted − measured), dB.
    pub mean_db: f64,
    /// Root-mean-square error, dB.
    pub rms_db: f64,
    /// 95th percentile of |error|, dB.
    pub p95_abs_db: f64,
}

impl GroupStatistics {
    /// The row of `group` from its statistics.
    pub fn from_statistics(group: String, s: ErrorStatistics) -> GroupStatistics {
        GroupStatistics {
            group,
            count: s.count,
            mean_db: s.mean_db,
            rms_db: s.rms_db,
            p95_abs_db: s.p95_abs_db,
        }
    }
}

/// The statistics of one grain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GrainStatistics {
    /// Grain name (`sel`, `lamax`, `la`, `band`).
    pub grain: Grain,
    /// Every residual of the grain.
    pub overall: GroupStatistics,
    /// Per flyover id.
    pub per_flyover: Vec<GroupStatistics>,
    /// Per flight type (the description's first word).
    pub per_flight_type: Vec<GroupStatistics>,
    /// Per microphone id.
    pub per_microphone: Vec<GroupStatistics>,
    /// Per ground type.
    pub per_ground: Vec<GroupStatistics>,
    /// Per band (band grain only; empty otherwise).
    pub per_band: Vec<GroupStatistics>,
}

/// One cell of a 2-D residual map.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Cell {
    /// Cell centre, first variable.
    pub x: f64,
    /// Cell centre, second variable.
    pub y: f64,
    /// Mean error in the cell, dB.
    pub mean_db: f64,
    /// Residuals in the cell.
    pub count: usize,
}

/// A 2-D residual map over two variables.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct CellMap {
    /// First variable (x).
    pub x: String,
    /// Second variable (y).
    pub y: String,
    /// Grain of the residuals.
    pub grain: Grain,
    /// The non-empty cells.
    pub cells: Vec<Cell>,
}

/// Where the model fails.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct WhereItFails {
    /// Mean LA error over (mu, alpha_TPP) cells.
    pub mu_alpha_tpp: CellMap,
    /// Mean LA error over (mu, C_T) cells.
    pub mu_thrust_coefficient: CellMap,
    /// Mean LA error over directivity (theta3, phi3) cells.
    pub theta3_phi3: CellMap,
    /// Mean LA error over time within flyovers (ten bins of the position of the frame
    /// between the first and last frame of its microphone, 0 to 1).
    pub over_time: Vec<CurvePoint>,
    /// LA error statistics of frames whose key was inside the hull.
    pub inside_hull: GroupStatistics,
    /// LA error statistics of frames whose key was outside the hull.
    pub outside_hull: GroupStatistics,
    /// Mean LA error over the key's distance to the nearest stored hemisphere.
    pub key_distance: Vec<CurvePoint>,
}

/// One variable of the ranking.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct AttributionEntry {
    /// Variable name (kebab case, DESIGN.md "Diagnosis").
    pub variable: String,
    /// Cross-validated explained fraction of residual variance.
    pub explained_fraction: f64,
    /// Mean permutation-baseline fraction.
    pub permutation_fraction: f64,
    /// What the variable explains, dB rms: `sqrt(max(EF, 0) · residual variance)`; `null`
    /// in summaries written before it was recorded.
    #[serde(default)]
    pub explained_rms_db: Option<f64>,
    /// Clearly above the permutation baseline and the thresholds, and material (explained
    /// rms at least the materiality floor, 0.5 dB by default).
    pub significant: bool,
    /// Effects of the catalog that act through the variable (may be empty).
    pub effects: Vec<String>,
    /// The report's sentence (which effects, or that none acts through it).
    pub note: String,
    /// Finer categorical variables this one is a function of (e.g. `["microphone"]`).
    pub nested_in: Vec<String>,
    /// When the parsimony rule ranked a coarser variable nested in this one before it: that
    /// variable (this one is its refinement); `null` otherwise.
    pub refinement_of: Option<String>,
    /// What the variable explains beyond the top one (joint cells minus the top alone);
    /// `null` for the top variable.
    pub conditional_fraction: Option<f64>,
    /// Residual curve: mean error per bin or group.
    pub curve: Vec<CurvePoint>,
}

/// The whole summary.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Summary {
    /// Always [`SCHEMA`].
    pub schema: String,
    /// hemiprint version.
    pub program_version: String,
    /// Campaign name.
    pub campaign: String,
    /// The effect list validated.
    pub effects: Vec<String>,
    /// The emission method validated: `seed` (hemispheres at 1 m keyed by α_TPP, C_T, μ) or
    /// `doc32` (ECAC Doc 32 hemispheres keyed by V, γ).
    #[serde(default = "seed_method")]
    pub method: String,
    /// Flyovers validated.
    pub flyovers_validated: usize,
    /// Flyovers that could not be validated, and why.
    pub skipped: Vec<SkippedFlyover>,
    /// Statistics per grain, coarsest first (`sel`, `lamax`, `la`, `band`).
    pub statistics: Vec<GrainStatistics>,
    /// Where the model fails.
    pub where_it_fails: WhereItFails,
    /// Grain of the `attribution` ranking.
    pub attribution_grain: Grain,
    /// What `explained_fraction` is.
    pub attribution_statistic: String,
    /// The ranking, best first.
    pub attribution: Vec<AttributionEntry>,
    /// The best interaction (joint cells) of the top variable of `attribution`.
    pub attribution_top_pair: Option<PairAttribution>,
    /// The ranking at every other grain with at least two flyovers.
    pub attribution_by_grain: Vec<GrainAttribution>,
    /// The before/after of `--versus`, if asked.
    pub comparison: Option<Comparison>,
    /// The pooling of hemispheres into emission conditions the run's prediction core was
    /// given (`validate --pool-cell`, `--pool-scope`; THEORY.md section 8 §1); absent in
    /// summaries written before it was recorded.
    #[serde(default)]
    pub condition_pooling: Option<crate::footprint::predictor::ConditionPooling>,
    /// The diagnosis: the support verdict, then the physical variables ranked jointly on
    /// what support does not explain ([`crate::validation::Diagnosis`]); the verdict of
    /// `hemiprint diagnose`. Absent in summaries written before it existed, or when it could
    /// not be made (fewer than three flyovers).
    #[serde(default)]
    pub diagnosis: Option<Diagnosis>,
    /// The same campaign predicted in-sample (every flyover from the database holding it),
    /// beside the leave-one-out statistics (`validate --in-sample`).
    #[serde(default)]
    pub in_sample: Option<InSample>,
    /// The key metric of the run's databases and, when chosen by cross-validation, its
    /// table of candidates (`validate --key-metric`); absent in summaries written before it
    /// was recorded.
    #[serde(default)]
    pub key_metric: Option<crate::database::KeyMetricRecord>,
    /// The blend across conditions of the run's databases and, when chosen by
    /// cross-validation, its candidates in the other domains (`validate --condition-blend`);
    /// absent in summaries written before it was recorded.
    #[serde(default)]
    pub condition_blend: Option<crate::database::ConditionBlendRecord>,
    /// Where the campaign's database is thin and the flights that would fill it
    /// ([`crate::validation::support_map`], the database of every flyover in the run's
    /// key metric); absent in summaries written before it existed.
    #[serde(default)]
    pub support_map: Option<crate::validation::SupportMap>,
}

/// The method of a summary that does not name one: the seed method.
pub(crate) fn seed_method() -> String {
    "seed".into()
}

/// The in-sample comparison: the statistics of every grain with the flyover's own
/// hemispheres in the database, beside leave-one-out's.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InSample {
    /// Per grain the in-sample run kept: (grain, leave-one-out, in-sample); `validate`'s
    /// in-sample run keeps SEL, LAmax and LA.
    pub overall: Vec<InSampleRow>,
    /// SEL per flight type: (type, leave-one-out, in-sample).
    pub sel_per_flight_type: Vec<InSampleRow>,
}

/// One row of the in-sample comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InSampleRow {
    /// Grain or group.
    pub group: String,
    /// Leave-one-out statistics.
    pub leave_one_out: ErrorStatistics,
    /// In-sample statistics.
    pub in_sample: ErrorStatistics,
}

/// The in-sample comparison of a leave-one-out result and an in-sample one.
pub fn in_sample_comparison(loo: &LooResult, in_sample: &LooResult) -> InSample {
    let overall = Grain::ALL
        .iter()
        .map(|&g| {
            let stat = |r: &LooResult| {
                error_statistics(&r.table.grain(g).map(|s| s.error_db()).collect::<Vec<_>>())
            };
            InSampleRow {
                group: g.name().into(),
                leave_one_out: stat(loo),
                in_sample: stat(in_sample),
            }
        })
        // A grain the in-sample run did not keep (validate's leaves out the band grain).
        .filter(|r| r.in_sample.count > 0)
        .collect();
    let per_type = |r: &LooResult| grouped_statistics(&r.table, Grain::Sel, Grouping::FlightType);
    let a = per_type(loo);
    let b = per_type(in_sample);
    let sel_per_flight_type = a
        .into_iter()
        .map(|(k, s)| InSampleRow {
            in_sample: b
                .iter()
                .find(|(g, _)| *g == k)
                .map_or_else(|| error_statistics(&[]), |(_, s)| *s),
            group: k,
            leave_one_out: s,
        })
        .collect();
    InSample {
        overall,
        sel_per_flight_type,
    }
}

/// The ranking of one grain.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct GrainAttribution {
    /// Grain.
    pub grain: Grain,
    /// Samples used.
    pub samples: usize,
    /// Ranking, best first.
    pub attribution: Vec<AttributionEntry>,
}

/// The entries of an attribution.
pub fn entries(a: &Attribution) -> Vec<AttributionEntry> {
    a.ranking
        .iter()
        .map(|v| AttributionEntry {
            variable: v.variable.clone(),
            explained_fraction: v.explained_fraction,
            permutation_fraction: v.permutation_fraction,
            explained_rms_db: Some(v.explained_rms_db),
            significant: v.significant,
            effects: v.effects.clone(),
            note: v.note.clone(),
            nested_in: v.nested_in.clone(),
            refinement_of: v.refinement_of.clone(),
            conditional_fraction: v.conditional_fraction,
            curve: v.curve.clone(),
        })
        .collect()
}

/// The statistics of one grain of a table.
pub fn grain_statistics(table: &ResidualTable, grain: Grain) -> GrainStatistics {
    let g = |grouping| {
        grouped_statistics(table, grain, grouping)
            .into_iter()
            .map(|(k, s)| GroupStatistics::from_statistics(k, s))
            .collect::<Vec<_>>()
    };
    let overall = g(Grouping::Overall)
        .into_iter()
        .next()
        .unwrap_or_else(|| GroupStatistics::from_statistics("all".into(), error_statistics(&[])));
    GrainStatistics {
        grain,
        overall,
        per_flyover: g(Grouping::Flyover),
        per_flight_type: g(Grouping::FlightType),
        per_microphone: g(Grouping::Microphone),
        per_ground: g(Grouping::Ground),
        per_band: if grain == Grain::Band {
            g(Grouping::Band)
        } else {
            Vec::new()
        },
    }
}

fn cell_map(table: &ResidualTable, x: Variable, y: Variable) -> CellMap {
    CellMap {
        x: x.name(),
        y: y.name(),
        grain: Grain::La,
        cells: cell_means(table, Grain::La, x, y, 12, 12)
            .into_iter()
            .map(|(x, y, mean_db, count)| Cell {
                x,
                y,
                mean_db,
                count,
            })
            .collect(),
    }
}

/// Mean error over ten equal bins of `value` in [lo, hi] (empty bins left out).
fn binned_curve(points: &[(f64, f64)], lo: f64, hi: f64, bins: usize) -> Vec<CurvePoint> {
    let width = if hi > lo {
        (hi - lo) / bins as f64
    } else {
        1.0
    };
    let mut out = Vec::new();
    for b in 0..bins {
        let (a, z) = (lo + b as f64 * width, lo + (b + 1) as f64 * width);
        let e: Vec<f64> = points
            .iter()
            .filter(|(v, _)| *v >= a && (*v < z || (b + 1 == bins && *v <= z)))
            .map(|p| p.1)
            .collect();
        if e.is_empty() {
            continue;
        }
        let n = e.len() as f64;
        let m = e.iter().sum::<f64>() / n;
        let var = if e.len() > 1 {
            e.iter().map(|x| (x - m).powi(2)).sum::<f64>() / (n - 1.0)
        } else {
            f64::NAN
        };
        out.push(CurvePoint {
            label: format!("{a:.3} .. {z:.3}"),
            x: 0.5 * (a + z),
            mean_db: m,
            stderr_db: (var / n).sqrt(),
            count: e.len(),
        });
    }
    out
}

/// The "where it fails" views of a table.
pub fn where_it_fails(table: &ResidualTable) -> WhereItFails {
    let la: Vec<_> = table.grain(Grain::La).collect();
    let over_time: Vec<(f64, f64)> = match table.column(Variable::TimeInRecording) {
        Some(c) => la.iter().map(|s| (s.value(c), s.error_db())).collect(),
        None => Vec::new(),
    };
    let hull = table.column(Variable::OutsideHull);
    let by_hull = |flag: f64| {
        let e: Vec<f64> = la
            .iter()
            .filter(|s| hull.is_some_and(|c| s.value(c) == flag))
            .map(|s| s.error_db())
            .collect();
        error_statistics(&e)
    };
    let kd: Vec<(f64, f64)> = table
        .column(Variable::KeyDistance)
        .map(|c| {
            la.iter()
                .filter(|s| s.value(c).is_finite())
                .map(|s| (s.value(c), s.error_db()))
                .collect()
        })
        .unwrap_or_default();
    let kd_max = kd.iter().map(|p| p.0).fold(0.0f64, f64::max);
    WhereItFails {
        mu_alpha_tpp: cell_map(table, Variable::AdvanceRatio, Variable::AlphaTpp),
        mu_thrust_coefficient: cell_map(table, Variable::AdvanceRatio, Variable::ThrustCoefficient),
        theta3_phi3: cell_map(table, Variable::Theta3, Variable::Phi3),
        over_time: binned_curve(&over_time, 0.0, 1.0, 10),
        inside_hull: GroupStatistics::from_statistics("inside".into(), by_hull(0.0)),
        outside_hull: GroupStatistics::from_statistics("outside".into(), by_hull(1.0)),
        key_distance: binned_curve(&kd, 0.0, kd_max, 10),
    }
}

/// The summary of a run (module documentation); `campaign` is the campaign's name;
/// `in_sample` the same campaign predicted in-sample, if it was (its comparison and the
/// diagnosis's support measure).
pub fn summarise(
    result: &LooResult,
    campaign: &str,
    primary: Grain,
    options: &AttributionOptions,
    diagnosis_options: &DiagnosisOptions,
    in_sample: Option<&LooResult>,
) -> Result<Summary, ValidationError> {
    let table = &result.table;
    // Every grain's attribution is sequential and independent of the others: computed in
    // parallel and collected in grain order, the summary is the same at any thread count.
    let ((primary_attribution, others), diagnosis) = rayon::join(
        || {
            rayon::join(
                || attribute(table, primary, options),
                || {
                    Grain::ALL
                        .par_iter()
                        .filter(|&&g| g != primary)
                        .map(|&g| attribute(table, g, options).ok())
                        .collect::<Vec<_>>()
                },
            )
        },
        || {
            match in_sample {
                Some(i) => diagnose_with_in_sample(table, &i.table, diagnosis_options).ok(),
                None => diagnose(table, diagnosis_options).ok(),
            }
            .map(|mut d| {
                d.against_model(&result.effects, diagnosis_options);
                d
            })
        },
    );
    let primary_attribution = primary_attribution?;
    let by_grain = others
        .into_iter()
        .flatten()
        .map(|a| GrainAttribution {
            grain: a.grain,
            samples: a.samples,
            attribution: entries(&a),
        })
        .collect();
    let validated = {
        let mut f: Vec<u16> = table.samples.iter().map(|s| s.flyover).collect();
        f.sort_unstable();
        f.dedup();
        f.len()
    };
    Ok(Summary {
        schema: SCHEMA.into(),
        program_version: env!("CARGO_PKG_VERSION").into(),
        campaign: campaign.into(),
        effects: result.effects.clone(),
        flyovers_validated: validated,
        skipped: result.skipped.clone(),
        statistics: Grain::ALL
            .iter()
            .map(|&g| grain_statistics(table, g))
            .collect(),
        where_it_fails: where_it_fails(table),
        attribution_grain: primary,
        attribution_statistic: primary_attribution.statistic.clone(),
        attribution: entries(&primary_attribution),
        attribution_top_pair: primary_attribution.top_pair.clone(),
        attribution_by_grain: by_grain,
        comparison: None,
        method: seed_method(),
        condition_pooling: None,
        diagnosis,
        in_sample: in_sample.map(|i| in_sample_comparison(result, i)),
        key_metric: None,
        condition_blend: None,
        support_map: None,
    })
}
