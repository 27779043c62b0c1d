//! `--effects A --versus B`: two effect lists validated on the same folds, before and
//! after.
//!
//! Both runs validate the same flyovers (the same `--flights`), and the comparison keeps
//! only the flyovers both could validate, so every statistic and every cross-validation
//! fold (round robin over the same flyover order, [`super::attribution`]) is the same set
//! of flyovers on both sides. The table holds: per grain the overall statistics before and
//! after; per flight type the SEL statistics; for each top variable of the *before* ranking
//! its explained fraction before and after and both residual curves.

use super::ValidationError;
use super::attribution::{AttributionOptions, CurvePoint, attribute};
use super::loo::LooResult;
use super::residuals::{Grain, Grouping, ResidualTable, grouped_statistics};
use super::summary::{GroupStatistics, grain_statistics};
use serde::{Deserialize, Serialize};

/// One row of the before/after table.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct BeforeAfter {
    /// Grain or group the row is about.
    pub group: String,
    /// With the first list (`--effects`).
    pub before: GroupStatistics,
    /// With the second list (`--versus`).
    pub after: GroupStatistics,
    /// `after.rms_db / before.rms_db`.
    pub rms_ratio: f64,
}

/// A top variable before and after.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct VariableBeforeAfter {
    /// Variable name.
    pub variable: String,
    /// Explained fraction with the first list.
    pub before_fraction: f64,
    /// Explained fraction with the second list.
    pub after_fraction: f64,
    /// Residual curve with the first list.
    pub before_curve: Vec<CurvePoint>,
    /// Residual curve with the second list.
    pub after_curve: Vec<CurvePoint>,
}

/// The before/after comparison.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Comparison {
    /// The first effect list.
    pub before_effects: Vec<String>,
    /// The second effect list.
    pub after_effects: Vec<String>,
    /// The method of the first run (`seed` or `doc32`).
    #[serde(default = "super::summary::seed_method")]
    pub before_method: String,
    /// The method of the second run (`--versus-method`; else the first's).
    #[serde(default = "super::summary::seed_method")]
    pub after_method: String,
    /// Flyovers validated by both (the comparison's population).
    pub common_flyovers: usize,
    /// Grain of the per-variable rows.
    pub attribution_grain: Grain,
    /// Overall statistics per grain (`sel`, `lamax`, `la`, `band`).
    pub overall: Vec<BeforeAfter>,
    /// SEL statistics per flight type.
    pub per_flight_type: Vec<BeforeAfter>,
    /// LAmax statistics per flight type.
    #[serde(default)]
    pub per_flight_type_lamax: Vec<BeforeAfter>,
    /// The top variables of the first list's ranking.
    pub per_top_variable: Vec<VariableBeforeAfter>,
}

impl Comparison {
    /// The first run: its method and effect list (`seed: spherical-spreading,...`).
    pub fn before_label(&self) -> String {
        format!("{}: {}", self.before_method, self.before_effects.join(","))
    }

    /// The second run: its method and effect list.
    pub fn after_label(&self) -> String {
        format!("{}: {}", self.after_method, self.after_effects.join(","))
    }
}

/// The table restricted to the flyovers of `keep` (ids).
fn restricted(table: &ResidualTable, keep: &[String]) -> ResidualTable {
    let mut t = table.clone();
    t.samples.retain(|s| {
        table
            .flyovers
            .get(s.flyover as usize)
            .is_some_and(|f| keep.contains(&f.id))
    });
    t
}

fn validated_ids(table: &ResidualTable) -> Vec<String> {
    let mut f: Vec<u16> = table.samples.iter().map(|s| s.flyover).collect();
    f.sort_unstable();
    f.dedup();
    f.into_iter()
        .filter_map(|i| table.flyovers.get(i as usize).map(|x| x.id.clone()))
        .collect()
}

fn row(group: String, before: GroupStatistics, after: GroupStatistics) -> BeforeAfter {
    BeforeAfter {
        group,
        rms_ratio: after.rms_db / before.rms_db,
        before,
        after,
    }
}

/// Compares two runs (module documentation); `top` variables of the first ranking at
/// `grain` are tabulated.
pub fn compare(
    before: &LooResult,
    after: &LooResult,
    grain: Grain,
    top: usize,
    options: &AttributionOptions,
) -> Result<Comparison, ValidationError> {
    let b_ids = validated_ids(&before.table);
    let common: Vec<String> = validated_ids(&after.table)
        .into_iter()
        .filter(|id| b_ids.contains(id))
        .collect();
    if common.is_empty() {
        return Err(ValidationError::Nothing(
            "the two effect lists validated no flyover in common".into(),
        ));
    }
    let tb = restricted(&before.table, &common);
    let ta = restricted(&after.table, &common);
    let overall = Grain::ALL
        .iter()
        .map(|&g| {
            row(
                g.name().into(),
                grain_statistics(&tb, g).overall,
                grain_statistics(&ta, g).overall,
            )
        })
        .collect();
    let per_type = |grain: Grain| -> Vec<BeforeAfter> {
        let types_b = grouped_statistics(&tb, grain, Grouping::FlightType);
        let types_a = grouped_statistics(&ta, grain, Grouping::FlightType);
        types_b
            .iter()
            .filter_map(|(k, sb)| {
                let (_, sa) = types_a.iter().find(|(ka, _)| ka == k)?;
                Some(row(
                    k.clone(),
                    GroupStatistics::from_statistics(k.clone(), *sb),
                    GroupStatistics::from_statistics(k.clone(), *sa),
                ))
            })
            .collect()
    };
    let per_flight_type = per_type(Grain::Sel);
    let per_flight_type_lamax = per_type(Grain::Lamax);
    let (rb, ra) = rayon::join(
        || attribute(&tb, grain, options),
        || attribute(&ta, grain, options),
    );
    let (rb, ra) = (rb?, ra?);
    let per_top_variable = rb
        .ranking
        .iter()
        .take(top)
        .map(|v| {
            let a = ra.ranking.iter().find(|x| x.variable_id == v.variable_id);
            VariableBeforeAfter {
                variable: v.variable.clone(),
                before_fraction: v.explained_fraction,
                after_fraction: a.map_or(f64::NAN, |x| x.explained_fraction),
                before_curve: v.curve.clone(),
                after_curve: a.map(|x| x.curve.clone()).unwrap_or_default(),
            }
        })
        .collect();
    Ok(Comparison {
        before_effects: before.effects.clone(),
        after_effects: after.effects.clone(),
        common_flyovers: common.len(),
        attribution_grain: grain,
        before_method: super::summary::seed_method(),
        after_method: super::summary::seed_method(),
        overall,
        per_flight_type,
        per_flight_type_lamax,
        per_top_variable,
    })
}
