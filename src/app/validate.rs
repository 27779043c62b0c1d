//! `hemiprint validate`: read a campaign, run leave-one-out with one effect list (and a
//! second with `--versus`), write `summary.json` and `report.html` with its figures.

use crate::campaign::Campaign;
use crate::database::ingest::{assemble, ingest_flights};
use crate::effects::EffectList;
use crate::footprint::PredictorParts;
use crate::footprint::predictor::ConditionPooling;
use crate::validation::ValidationError;
use crate::validation::attribution::AttributionOptions;
use crate::validation::compare::compare;
use crate::validation::core::PooledCore;
use crate::validation::diagnosis::DiagnosisOptions;
use crate::validation::loo::{
    FlyoverPredictor, LooOptions, LooResult, SkippedFlyover, check_options, run_loo,
    run_loo_and_in_sample_on_parts, run_loo_on_parts,
};
use crate::validation::residuals::Grain;
use crate::validation::summary::{Summary, summarise};
use crate::validation::{Doc32Core, InterpolationChoice, choose_interpolation, support_map};
use std::path::{Path, PathBuf};

/// Options of a validation job.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidateOptions {
    /// The effect list validated (`--effects`, default `seed`).
    pub effects: String,
    /// A second list to compare with (`--versus`).
    pub versus: Option<String>,
    /// The emission method validated (`--method`, default the seed method).
    pub method: ValidationMethod,
    /// A second method validated on the same folds with the same effect list
    /// (`--versus-method`): the two methods side by side (the before/after table).
    pub versus_method: Option<ValidationMethod>,
    /// Leave-one-out options (flyovers, ingest, progress).
    pub loo: LooOptions,
    /// Grain of the `attribution` ranking (default LA per frame).
    pub attribution_grain: Grain,
    /// Attribution options.
    pub attribution: AttributionOptions,
    /// Top variables tabulated before/after.
    pub top: usize,
    /// Pooling of the database's hemispheres into emission conditions (`--pool-cell`).
    pub pooling: ConditionPooling,
    /// Options of the diagnosis (the verdict of `summary.json`).
    pub diagnosis: DiagnosisOptions,
    /// Also predict every flyover in-sample and report it beside leave-one-out (default;
    /// `--no-in-sample` skips it).
    pub in_sample: bool,
    /// Choose the key metric by cross-validation ([`crate::validation::choose_key_metric`]) before
    /// leave-one-out (default); `false` keeps `loo.ingest.key_metric`.
    pub choose_key_metric: bool,
    /// Choose the blend across conditions by cross-validation with the key metric (or, the
    /// metric given, [`crate::validation::choose_condition_blend`]) (default); `false` keeps
    /// `loo.ingest.condition_blend`.
    pub choose_condition_blend: bool,
    /// Flyovers left out before validation (the campaign reader's track checks), as
    /// (id, reason): listed among the summary's skipped flyovers.
    pub excluded: Vec<(String, String)>,
}

impl Default for ValidateOptions {
    fn default() -> Self {
        ValidateOptions {
            effects: "seed".into(),
            versus: None,
            method: ValidationMethod::Seed,
            versus_method: None,
            loo: LooOptions::default(),
            attribution_grain: Grain::La,
            attribution: AttributionOptions::default(),
            top: 5,
            pooling: ConditionPooling::default(),
            diagnosis: DiagnosisOptions::default(),
            in_sample: true,
            choose_key_metric: true,
            choose_condition_blend: true,
            excluded: Vec::new(),
        }
    }
}

/// What a validation job produced.
#[derive(Debug, Clone, PartialEq)]
pub struct ValidateOutcome {
    /// The summary written to `summary.json`.
    pub summary: Summary,
    /// Files written.
    pub files: Vec<PathBuf>,
}

/// The emission method a validation predicts with.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ValidationMethod {
    /// The seed method: hemispheres at 1 m keyed by `(α_TPP, C_T, μ)`, the footprint core.
    #[default]
    Seed,
    /// The ECAC Doc 32 / NORAH2 method: hemispheres at 60 m keyed by `(V, γ)`
    /// ([`Doc32Core`]).
    Doc32,
}

impl ValidationMethod {
    /// Its name (`seed`, `doc32`).
    pub fn name(self) -> &'static str {
        match self {
            ValidationMethod::Seed => "seed",
            ValidationMethod::Doc32 => "doc32",
        }
    }
}

impl std::str::FromStr for ValidationMethod {
    type Err = String;
    fn from_str(text: &str) -> Result<Self, String> {
        match text.trim() {
            "seed" => Ok(ValidationMethod::Seed),
            "doc32" => Ok(ValidationMethod::Doc32),
            other => Err(format!("method {other:?}: expected seed or doc32")),
        }
    }
}

/// Validates `campaign` with the core of `options.method` (the footprint core, its
/// conditions pooled with `options.pooling`, or the Doc 32 core) and writes the outputs into
/// `out` (created if missing). Nothing is written when the validation itself fails.
pub fn validate(
    campaign: &Campaign,
    out: &Path,
    options: &ValidateOptions,
) -> Result<ValidateOutcome, ValidationError> {
    let pooled = PooledCore(options.pooling);
    validate_with(campaign, out, options, core_of(options.method, &pooled))
}

/// The prediction core of a method.
fn core_of(method: ValidationMethod, pooled: &PooledCore) -> &dyn FlyoverPredictor {
    match method {
        ValidationMethod::Seed => pooled,
        ValidationMethod::Doc32 => &Doc32Core,
    }
}

/// As [`validate`], with any prediction core. The output folder is made (or checked to be
/// a folder) before the computation, so that a wrong `out` fails at once; a folder made
/// here is removed again when the validation fails.
pub fn validate_with(
    campaign: &Campaign,
    out: &Path,
    options: &ValidateOptions,
    predictor: &dyn FlyoverPredictor,
) -> Result<ValidateOutcome, ValidationError> {
    let write_err = |e: String| ValidationError::Write {
        path: out.to_path_buf(),
        message: e,
    };
    let existed = out.exists();
    if existed && !out.is_dir() {
        return Err(write_err(
            "the output folder is a file; give a folder (it is created if missing)".into(),
        ));
    }
    std::fs::create_dir_all(out)
        .map_err(|e| write_err(format!("cannot make the output folder: {e}")))?;
    let result = validate_in(campaign, out, options, predictor);
    if result.is_err() && !existed {
        let _ = std::fs::remove_dir_all(out);
    }
    result
}

/// The body of [`validate_with`], `out` existing.
fn validate_in(
    campaign: &Campaign,
    out: &Path,
    options: &ValidateOptions,
    predictor: &dyn FlyoverPredictor,
) -> Result<ValidateOutcome, ValidationError> {
    let a_list = EffectList::parse(&options.effects)?;
    let b_list = options
        .versus
        .as_deref()
        .map(EffectList::parse)
        .transpose()?;
    // One ingest for the leave-one-out and the in-sample runs of the first list.
    check_options(campaign, &options.loo)?;
    let parts = ingest_flights(campaign, &a_list, &options.loo.ingest)?;
    let mut loo_options = options.loo.clone();
    // The whole campaign's conditions, prepared once for the metric's choice and the
    // support map.
    let mut whole = PredictorParts::with_effects(
        assemble(campaign, &a_list, &options.loo.ingest, &parts, &[])?,
        options.pooling,
        Some(a_list.clone()),
    );
    let choice = choose_interpolation(
        &whole,
        (!options.choose_key_metric).then_some(options.loo.ingest.key_metric),
        (!options.choose_condition_blend).then_some(options.loo.ingest.condition_blend),
        options.loo.progress,
    )?;
    loo_options.ingest.key_metric = choice.key_metric.metric;
    loo_options.ingest.condition_blend = choice.condition_blend.domain;
    whole.set_condition_blend(choice.condition_blend.clone());
    let InterpolationChoice {
        key_metric,
        condition_blend,
    } = choice;
    // Where the whole campaign's database is thin (none with fewer than two flyovers).
    let support = support_map(&whole, &key_metric.metric).ok();
    drop(whole);
    let options = &ValidateOptions {
        loo: loo_options,
        ..options.clone()
    };
    // Leave-one-out and, in the same pass (each flyover's paths once), the in-sample run.
    let (a, in_sample) = if options.in_sample {
        let (a, in_sample) =
            run_loo_and_in_sample_on_parts(campaign, &a_list, predictor, &options.loo, &parts)?;
        (a, Some(in_sample))
    } else {
        (
            run_loo_on_parts(campaign, &a_list, predictor, &options.loo, &parts)?,
            None,
        )
    };
    let pooled = PooledCore(options.pooling);
    let b: Option<LooResult> = match (options.versus_method, &b_list) {
        (Some(_), Some(_)) => {
            return Err(ValidationError::Nothing(
                "--versus and --versus-method: give one (a second effect list, or a second method with the same list)".into(),
            ));
        }
        (Some(m), None) => Some(run_loo_on_parts(
            campaign,
            &a_list,
            core_of(m, &pooled),
            &options.loo,
            &parts,
        )?),
        (None, Some(l)) => Some(run_loo(campaign, l, predictor, &options.loo)?),
        (None, None) => None,
    };
    drop(parts);
    // The summary and the before/after are independent (both serial): side by side.
    let (summary, comparison) = rayon::join(
        || {
            summarise(
                &a,
                &campaign.name,
                options.attribution_grain,
                &options.attribution,
                &options.diagnosis,
                in_sample.as_ref(),
            )
        },
        || {
            b.as_ref()
                .map(|b| {
                    compare(
                        &a,
                        b,
                        options.attribution_grain,
                        options.top,
                        &options.attribution,
                    )
                })
                .transpose()
        },
    );
    let mut summary = summary?;
    summary.comparison = comparison?.map(|mut c| {
        c.before_method = options.method.name().into();
        c.after_method = options
            .versus_method
            .unwrap_or(options.method)
            .name()
            .into();
        c
    });
    summary.method = options.method.name().into();
    summary.condition_pooling = Some(options.pooling);
    summary.key_metric = Some(key_metric);
    summary.condition_blend = Some(condition_blend);
    summary.support_map = support;
    summary
        .skipped
        .extend(options.excluded.iter().map(|(id, reason)| SkippedFlyover {
            id: id.clone(),
            reason: reason.clone(),
        }));

    let write_err = |path: &Path, e: String| ValidationError::Write {
        path: path.to_path_buf(),
        message: e,
    };
    std::fs::create_dir_all(out).map_err(|e| write_err(out, e.to_string()))?;
    let json_path = out.join("summary.json");
    let json =
        serde_json::to_string_pretty(&summary).map_err(|e| write_err(&json_path, e.to_string()))?;
    crate::io::write_atomically(&json_path, json.as_bytes())
        .map_err(|e| write_err(&json_path, e.to_string()))?;
    let mut files = vec![json_path];
    files.extend(
        crate::report::validation::write_validation_report(out, &summary, &a, b.as_ref())
            .map_err(|e| write_err(&e.file, e.message))?,
    );
    remove_stale_figures(&out.join("figures"), &files);
    Ok(ValidateOutcome { summary, files })
}

/// Removes the figures (`*.png` in `figures`) an earlier run into the same folder wrote and
/// this one did not (its worst flyovers, diagnosis curves and maps have other names), so
/// that the folder holds one run's set.
fn remove_stale_figures(figures: &Path, written: &[PathBuf]) {
    let Ok(entries) = std::fs::read_dir(figures) else {
        return;
    };
    for e in entries.flatten() {
        let path = e.path();
        if path.extension().is_some_and(|x| x == "png") && !written.contains(&path) {
            let _ = std::fs::remove_file(&path);
        }
    }
}
