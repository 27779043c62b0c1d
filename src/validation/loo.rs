//! Leave-one-out: each flyover predicted from a database built without it, compared with
//! what it measured.
//!
//! [`run_loo`] ingests the campaign once per effect list ([`ingest_flights`], one part per
//! flyover: every back-propagation is done once), lets the prediction core prepare what
//! all folds share ([`FlyoverPredictor::prepare`]; the footprint core builds the
//! directivity indices of the whole campaign once, [`super::core`]), then for each
//! validated flyover, in parallel (rayon; results in campaign order, bit-identical for any
//! thread count):
//!
//! 1. takes the database without it: its keys and their normalisation
//!    ([`assembled_keys`]) for the support variables, and its predictor from the core
//!    (by default the database assembled with `exclude = [id]`, [`assemble`]; no
//!    re-reading, no re-ingest);
//! 2. builds its trajectory from its measured track ([`Trajectory::from_track`]), takes the
//!    emission instants every `emission_step_s`, cut finer where the state changes fast
//!    ([`Trajectory::emission_times_refined`], as footprints), and derives their keys with
//!    the same effect
//!    list ([`EffectList::derive_keys`], as ingest did);
//! 3. hands the states to the prediction core ([`FlyoverPredictor`]; in the program, the
//!    footprint predictor) for its own microphones: reception time and received band
//!    levels of every instant;
//! 4. compares on the measured frames (below) and writes residual samples with their
//!    candidate variables ([`super::residuals`]).
//!
//! [`run_loo_and_in_sample_on_parts`] runs leave-one-out and the in-sample run in one pass:
//! steps 2 and the path terms of step 3 (which do not depend on the database) are done
//! once per flyover for both ([`PathMemo`]); the results are those of two separate runs.
//!
//! **Comparison rule.** A measured frame at reception time `t` (frame centre) of
//! microphone `m` is compared when the predicted reception times of `m` bracket `t`; the
//! predicted band levels at `t` are interpolated in energy between the two bracketing
//! instants (the same rule ingest uses to read measured levels at a reception time). A band
//! is compared when the measured level is finite and above `background_db` and the
//! prediction has data. The frame's LA is the A-weighted energy sum over the bands compared
//! in that frame, for measurement and prediction alike (so a band below the background
//! counts on neither side). Per (flyover, microphone), over the frames where both LA exist
//! (at least [`MIN_FRAMES`]): `LAmax` is the largest frame LA and
//! `SEL = 10 lg(Σ 10^{LA_i/10} Δt / T0)`, `Δt = frame_s`, `T0 = 1 s` (ISO 1996-1:2016,
//! 3.9, with the frames' Leq as the integrand). The SEL and LAmax samples carry the
//! variables of the frame of the measured LAmax.
//!
//! **Variables of a frame** (DESIGN.md "Diagnosis"): those of the emission instant whose
//! predicted reception time at that microphone is nearest to the frame centre. Geometry is
//! the straight line of sight at emission: distance `r`, elevation `asin(Δz / r)`,
//! `(θ3, φ3)` of the line in the measured attitude, Doppler factor `1/(1 − v·e/c)`; the
//! wind along the path is the wind at mid-height projected on the emission-to-microphone
//! unit vector (positive downwind), the crosswind the wind at the source height projected
//! on the horizontal unit vector to the right of the ground track. The support variables
//! are the distance of the normalised key to the nearest stored hemisphere of the
//! leave-one-out database (normalised key units, [`crate::interpolation::key_index::KeyNormalisation`]) and the predictor's
//! outside-hull flag. A band sample's atmospheric attenuation is the flight's ISO 9613-1
//! band coefficient averaged over the heights of that straight line times its length
//! ([`AbsorptionTable::mean_alpha`]); the sideslip towards the microphone is the sideslip
//! times the H2 component of the line's unit vector in the measured attitude.

use super::ValidationError;
pub use super::frames::sel_of_frames_db;
use super::frames::{bracket, frame_leq_energy};
use super::residuals::{
    FlyoverInfo, Grain, MAX_TABLE_INDEX, MicrophoneInfo, NO_BAND, ResidualSample, ResidualTable,
    error_statistics, flight_type_of, share_values, standard_columns,
};
use super::support::KeySupport;
pub use super::support::{KEY_DENSITY_RADIUS, MISS_DISTANCE_CELL};
use crate::acoustics::doppler::doppler_frequency_factor;
use crate::acoustics::levels::{db_from_energy, energy_from_db};
use crate::acoustics::weighting::band_a_weighting_db;
use crate::campaign::model::{Campaign, Flight};
use crate::constants::density_altitude_m;
use crate::database::Database;
use crate::database::ingest::{
    FlightHemispheres, IngestOptions, assemble, assembled_keys, ingest_flights,
};
use crate::effects::atmospheric_absorption::AbsorptionTable;
use crate::effects::{EffectList, KeyContext, KeyedInstant, Variable};
use crate::flight::state::FlightState;
use crate::flight::trajectory::EmissionRefinement;
use crate::flight::trajectory::Trajectory;
use crate::footprint::PathMemo;
use crate::geometry::frames::directivity_of_ground_vector;
use crate::interpolation::KeyNormalisation;
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// Fewest common frames for a (flyover, microphone) SEL and LAmax comparison.
pub const MIN_FRAMES: usize = 3;

/// What the runner asks the prediction core for one flyover.
#[derive(Debug, Clone, Copy)]
pub struct FlyoverRequest<'a> {
    /// The campaign.
    pub campaign: &'a Campaign,
    /// The held-out flyover.
    pub flight: &'a Flight,
    /// Its emission instants (states, trims and keys from [`EffectList::derive_keys`]).
    pub instants: &'a [KeyedInstant],
    /// The states of those instants (the predictor's input).
    pub states: &'a [FlightState],
    /// The effect list the database was built with (it may hold effects written outside
    /// the crate, which the database's stored names alone cannot rebuild).
    pub effects: &'a EffectList,
    /// Where the flyover's path terms at the campaign's microphones are shared between
    /// the runs that predict it (leave-one-out and in-sample; `None`: not shared). A core
    /// that computes paths its own way may ignore it.
    pub paths: Option<&'a PathMemo>,
}

/// The prediction core's support of one emission instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InstantSupport {
    /// The key lies outside the database hull.
    pub outside_hull: bool,
    /// Effective number of distinct flyovers the key interpolation draws on,
    /// `1 / Σ_f w_f²` ([`Variable::SupportFlyovers`]); `NaN` when the core does not say.
    #[serde(default = "nan")]
    pub support_flyovers: f64,
    /// The keys `(α_TPP deg, C_T, μ)` the interpolation drew on, with their weights (for
    /// [`Variable::KeySpan`]); empty when the core does not say.
    #[serde(default)]
    pub support_keys: Vec<([f64; 3], f64)>,
    /// The weighted mean emission state of the hemispheres the key interpolation drew on
    /// (for the `*-vs-support` variables); `None` when the core does not say.
    #[serde(default)]
    pub support_state: Option<SupportState>,
}

fn nan() -> f64 {
    f64::NAN
}

/// The emission state of a hemisphere (or the weighted mean of several) that the diagnosis
/// compares a held-out flyover's with: in leave-one-out, a missing change `a (v − v_ref)`
/// of the level with a quantity `v` shows as `a (v_f − Σ_g w_g v_g)`, the held-out value
/// minus the weighted value of the hemispheres that predicted it, not as a function of
/// `v_f` alone (the supporting flyovers carry their own change).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct SupportState {
    /// The fuselage's tilt relative to the tip-path plane, `θ − (γ + α_TPP)`, deg (pitch
    /// attitude minus the TPP's pitch: `γ` the air-relative flight-path angle).
    pub tilt_deg: f64,
}

impl SupportState {
    /// Every quantity zero (the start of a weighted sum).
    pub const ZERO: SupportState = SupportState { tilt_deg: 0.0 };

    /// The state of hemisphere `h`.
    pub fn of_hemisphere(h: &crate::database::Hemisphere) -> SupportState {
        SupportState {
            tilt_deg: h.fuselage_tilt_deg(),
        }
    }

    /// Adds `w` times `other`.
    pub fn add_scaled(&mut self, other: &SupportState, w: f64) {
        self.tilt_deg += w * other.tilt_deg;
    }

    /// Every quantity times `k`.
    pub fn scaled(mut self, k: f64) -> SupportState {
        self.tilt_deg *= k;
        self
    }
}

/// What one microphone receives from every emission instant.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ReceivedHistory {
    /// Reception time of each instant, s.
    pub reception_s: Vec<f64>,
    /// Received band levels, instant-major (`instant * bands + band`), dB; `NaN` = no data.
    pub levels_db: Vec<f64>,
    /// Angular distance of each instant's direction outside the directivity coverage of the
    /// hemispheres used, deg ([`Variable::DirectionOutside`]); empty when the core does not
    /// say.
    #[serde(default)]
    pub direction_outside_deg: Vec<f64>,
}

/// A prediction of one flyover at the campaign's microphones.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct PredictedFlyover {
    /// One per emission instant.
    pub instants: Vec<InstantSupport>,
    /// One per campaign microphone, in campaign order.
    pub microphones: Vec<ReceivedHistory>,
}

/// A prediction core: predicts a held-out flyover from a database built without it.
pub trait FlyoverPredictor: Sync {
    /// Predicts `request.flight` at every campaign microphone from `database`.
    fn predict_flyover(
        &self,
        database: &Database,
        request: &FlyoverRequest,
    ) -> Result<PredictedFlyover, String>;

    /// Prepares the work every fold of one run shares (called once per run, before the
    /// folds). The default shares nothing: each fold's database is assembled
    /// ([`Folds::database_without`]) and handed to [`FlyoverPredictor::predict_flyover`].
    /// A core overrides it when it can build a fold's predictor from shared parts (the
    /// footprint core: [`crate::footprint::predictor::PredictorParts`]); its results must
    /// be those of `predict_flyover` on the fold's database.
    fn prepare<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        Box::new(AssembledFolds { core: self, folds })
    }

    /// The pooling of the conditions when this core's folds are those of
    /// [`crate::footprint::PredictorParts`] of the assembled database (the footprint
    /// cores), so that leave-one-out with fitted corrections may hand it parts whose levels
    /// alone differ (`core::GivenParts`); `None` otherwise.
    fn shared_parts_pooling(&self) -> Option<crate::footprint::ConditionPooling> {
        None
    }

    /// Prepares the in-sample run: every flyover predicted from the database of the whole
    /// campaign, its own hemispheres included ([`LooOptions::in_sample`]). The default
    /// assembles that database once and hands it to
    /// [`FlyoverPredictor::predict_flyover`] for each flyover.
    fn prepare_in_sample<'a>(&'a self, folds: Folds<'a>) -> Box<dyn FoldPredictor + 'a> {
        let whole = folds.database_without_none();
        Box::new(WholeDatabase { core: self, whole })
    }

    /// Prepares a leave-one-out run and the in-sample run of one pass
    /// ([`run_loo_and_in_sample_on_parts`]), in that order. The default prepares each by
    /// itself; a core that builds its fold predictors from shared parts builds them once
    /// for both. The results must be those of the two separate preparations.
    fn prepare_with_in_sample<'a>(
        &'a self,
        folds: Folds<'a>,
    ) -> (Box<dyn FoldPredictor + 'a>, Box<dyn FoldPredictor + 'a>) {
        (self.prepare(folds), self.prepare_in_sample(folds))
    }
}

/// The in-sample fold predictor: the whole campaign's database for every flyover.
struct WholeDatabase<'a, P: ?Sized> {
    core: &'a P,
    whole: Result<Database, String>,
}

impl<P: FlyoverPredictor + ?Sized> FoldPredictor for WholeDatabase<'_, P> {
    fn predict_held_out(&self, request: &FlyoverRequest) -> Result<PredictedFlyover, String> {
        let db = self.whole.as_ref().map_err(Clone::clone)?;
        self.core.predict_flyover(db, request)
    }
}

/// The ingested campaign a leave-one-out run folds over: one fold per held-out flyover,
/// whose database is every other part.
#[derive(Debug, Clone, Copy)]
pub struct Folds<'a> {
    /// The campaign.
    pub campaign: &'a Campaign,
    /// The effect list the parts were ingested with.
    pub effects: &'a EffectList,
    /// The ingest options (`exclude` empty).
    pub options: &'a IngestOptions,
    /// Every flyover's hemispheres, in campaign order.
    pub parts: &'a [FlightHemispheres],
}

impl Folds<'_> {
    /// The database without flyover `id` ([`assemble`]: no re-reading, no re-ingest).
    pub fn database_without(&self, id: &str) -> Result<Database, String> {
        assemble(
            self.campaign,
            self.effects,
            self.options,
            self.parts,
            &[id.to_string()],
        )
        .map_err(|e| format!("database without it: {e}"))
    }

    /// The database of every part (the in-sample run's).
    pub fn database_without_none(&self) -> Result<Database, String> {
        assemble(self.campaign, self.effects, self.options, self.parts, &[])
            .map_err(|e| format!("database of the whole campaign: {e}"))
    }
}

/// The prediction core of one run, prepared by [`FlyoverPredictor::prepare`].
pub trait FoldPredictor: Sync {
    /// Predicts `request.flight` at every campaign microphone from the database without
    /// it.
    fn predict_held_out(&self, request: &FlyoverRequest) -> Result<PredictedFlyover, String>;
}

/// The default fold predictor: the fold's database assembled for each flyover.
struct AssembledFolds<'a, P: ?Sized> {
    core: &'a P,
    folds: Folds<'a>,
}

impl<P: FlyoverPredictor + ?Sized> FoldPredictor for AssembledFolds<'_, P> {
    fn predict_held_out(&self, request: &FlyoverRequest) -> Result<PredictedFlyover, String> {
        let db = self.folds.database_without(&request.flight.id)?;
        self.core.predict_flyover(&db, request)
    }
}

/// Options of a leave-one-out run.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct LooOptions {
    /// Ingest options (emission step, coverage rule; `exclude` must be empty).
    pub ingest: IngestOptions,
    /// Flyovers to validate (all if empty); the database always holds all the others.
    pub flights: Vec<String>,
    /// Show a progress bar on stderr.
    pub progress: bool,
    /// Where the held-out flyover's emission grid (`ingest.emission_step_s`) is cut finer
    /// for its prediction, as footprints do (default [`EmissionRefinement::DEFAULT`]; the
    /// database is ingested on the uniform grid).
    #[serde(default)]
    pub refinement: EmissionRefinement,
    /// Predict each flyover from the database of the whole campaign, its own hemispheres
    /// included (the in-sample run: what is left is the propagation and interpolation floor,
    /// not database support).
    #[serde(default)]
    pub in_sample: bool,
    /// Leave out the band-grain samples (SEL, LAmax and LA only): the in-sample run of
    /// `validate` needs no band samples, which are most of a table's memory (24 per frame).
    #[serde(default)]
    pub without_band_samples: bool,
}

/// A flyover that could not be validated, and why.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SkippedFlyover {
    /// Flyover id.
    pub id: String,
    /// Why.
    pub reason: String,
}

/// The result of a leave-one-out run with one effect list.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct LooResult {
    /// The effect list (names in order).
    pub effects: Vec<String>,
    /// Residual samples of every grain.
    pub table: ResidualTable,
    /// Flyovers that could not be validated.
    pub skipped: Vec<SkippedFlyover>,
}

impl LooResult {
    /// The rms error (dB) at `grain` over the samples of the flyovers whose id passes
    /// `keep` (NaN when there is none).
    pub fn rms_db(&self, grain: Grain, keep: &dyn Fn(&str) -> bool) -> f64 {
        let e: Vec<f64> = self
            .table
            .grain(grain)
            .filter(|s| keep(&self.table.flyovers[s.flyover as usize].id))
            .map(|s| s.error_db())
            .collect();
        error_statistics(&e).rms_db
    }
}

/// Runs leave-one-out over `campaign` with `effects` (module documentation). The parts
/// are ingested here; use [`run_loo_on_parts`] to reuse them.
pub fn run_loo(
    campaign: &Campaign,
    effects: &EffectList,
    predictor: &dyn FlyoverPredictor,
    options: &LooOptions,
) -> Result<LooResult, ValidationError> {
    check_options(campaign, options)?;
    let parts = ingest_flights(campaign, effects, &options.ingest)?;
    run_loo_on_parts(campaign, effects, predictor, options, &parts)
}

/// A progress bar over `len` flyovers on stderr with `template` (hidden unless `show`).
fn flyover_bar(show: bool, len: usize, template: &str) -> indicatif::ProgressBar {
    let bar = if show {
        indicatif::ProgressBar::new(len as u64)
    } else {
        indicatif::ProgressBar::hidden()
    };
    bar.set_style(
        indicatif::ProgressStyle::with_template(template)
            .unwrap_or_else(|_| indicatif::ProgressStyle::default_bar())
            .progress_chars("=> "),
    );
    bar
}

/// Leave-one-out with `fit:` effects (`validation::fit`): `parts` hold the emission without
/// them; each fold fits its own slopes on the flyovers that neither are the held-out one nor
/// drew on it, normalises the training flyovers with them and predicts the held-out flyover
/// with them (the in-sample run fits once on every flyover).
fn run_fitted_loo(
    campaign: &Campaign,
    effects: &EffectList,
    predictor: &dyn FlyoverPredictor,
    options: &LooOptions,
    parts: &[FlightHemispheres],
) -> Result<LooResult, ValidationError> {
    use super::fit::{EmissionResiduals, normalised_parts};
    let db = crate::database::ingest::assemble(campaign, effects, &options.ingest, parts, &[])?;
    let metric = db.key_metric.metric;
    let whole = crate::footprint::PredictorParts::with_effects(
        db,
        crate::footprint::ConditionPooling::default(),
        Some(effects.clone()),
    );
    let residuals = EmissionResiduals::of(&whole, &metric, campaign);
    let names = effects.infos();
    if options.in_sample {
        drop(whole);
        let fitted = residuals.fitted_list(campaign, effects, None);
        let normalised = normalised_parts(campaign, &fitted, parts);
        let mut r = run_loo_on_parts(campaign, &fitted, predictor, options, &normalised)?;
        r.table.effects = names;
        return Ok(r);
    }
    // A footprint core's folds start from the whole campaign's prepared conditions: a
    // fold's normalisation changes levels only, so its parts are these with each sample's
    // levels read from the fold's database (`PredictorParts::with_levels_of`), not
    // prepared again.
    let template = match predictor.shared_parts_pooling() {
        Some(p) if p == whole.pooling() => Some(whole),
        Some(p) => Some(crate::footprint::PredictorParts::with_effects(
            whole.database().clone(),
            p,
            Some(effects.clone()),
        )),
        None => None,
    };
    let chosen: Vec<&Flight> = campaign
        .flights
        .iter()
        .filter(|f| options.flights.is_empty() || options.flights.contains(&f.id))
        .collect();
    let bar = flyover_bar(
        options.progress,
        chosen.len(),
        "validate, fitting per fold [{bar:30}] {pos}/{len} flyovers {elapsed} (eta {eta})",
    );
    // One fold at a time (each holds a copy of the parts); the fold itself is parallel.
    let mut results = Vec::with_capacity(chosen.len());
    for f in &chosen {
        let fitted = residuals.fitted_list(campaign, effects, Some(&f.id));
        let normalised = normalised_parts(campaign, &fitted, parts);
        let fold = LooOptions {
            flights: vec![f.id.clone()],
            progress: false,
            ..options.clone()
        };
        let given = template.as_ref().and_then(|t| {
            let db = crate::database::ingest::assemble(
                campaign,
                &fitted,
                &options.ingest,
                &normalised,
                &[],
            )
            .ok()?;
            t.with_levels_of(db, fitted.clone())
        });
        results.push(match given {
            Some(p) => run_loo_on_parts(
                campaign,
                &fitted,
                &super::core::GivenParts::new(p),
                &fold,
                &normalised,
            )?,
            None => run_loo_on_parts(campaign, &fitted, predictor, &fold, &normalised)?,
        });
        bar.inc(1);
    }
    bar.finish_and_clear();
    let mut out = LooResult {
        effects: effects.names(),
        table: ResidualTable::default(),
        skipped: Vec::new(),
    };
    for r in results {
        if out.table.flyovers.is_empty() && out.table.variables.is_empty() {
            out.table = ResidualTable {
                samples: Vec::new(),
                flyovers: Vec::new(),
                ..r.table.clone()
            };
        }
        let offset = out.table.flyovers.len() as u16;
        out.table.flyovers.extend(r.table.flyovers);
        out.table
            .samples
            .extend(r.table.samples.into_iter().map(|mut s| {
                s.flyover += offset;
                s
            }));
        out.skipped.extend(r.skipped);
    }
    out.table.effects = names;
    Ok(out)
}

/// The checks of [`run_loo`]: `ingest.exclude` empty, every flyover of `flights` in the
/// campaign, the campaign within a residual table's indices.
pub fn check_options(campaign: &Campaign, options: &LooOptions) -> Result<(), ValidationError> {
    check_table_limits(campaign)?;
    if !options.ingest.exclude.is_empty() {
        return Err(ValidationError::Option(
            "leave-one-out builds its own exclusions; ingest.exclude must be empty".into(),
        ));
    }
    match campaign.unknown_flight(&options.flights) {
        Some(id) => Err(ValidationError::UnknownFlight(id.clone())),
        None => Ok(()),
    }
}

/// As [`run_loo`], with the flyovers already ingested with `effects`.
pub fn run_loo_on_parts(
    campaign: &Campaign,
    effects: &EffectList,
    predictor: &dyn FlyoverPredictor,
    options: &LooOptions,
    parts: &[FlightHemispheres],
) -> Result<LooResult, ValidationError> {
    if !effects.unfitted().is_empty() {
        return run_fitted_loo(campaign, effects, predictor, options, parts);
    }
    let mut results = run_pass(
        campaign,
        effects,
        predictor,
        std::slice::from_ref(options),
        parts,
    )?;
    results.pop().ok_or_else(|| {
        ValidationError::Nothing("the pass returned no run (an internal error)".into())
    })
}

/// Leave-one-out (`options`) and the in-sample run of the same flyovers (`options` with
/// [`LooOptions::in_sample`] and [`LooOptions::without_band_samples`]) in one pass: each
/// flyover's trajectory, keys and path terms at the microphones are computed once and
/// serve both predictions ([`PathMemo`]). The two results are those of two
/// [`run_loo_on_parts`] calls, bit for bit. With `fit:` effects the two runs fit
/// differently and are run one after the other.
pub fn run_loo_and_in_sample_on_parts(
    campaign: &Campaign,
    effects: &EffectList,
    predictor: &dyn FlyoverPredictor,
    options: &LooOptions,
    parts: &[FlightHemispheres],
) -> Result<(LooResult, LooResult), ValidationError> {
    let in_sample = LooOptions {
        in_sample: true,
        without_band_samples: true,
        ..options.clone()
    };
    if !effects.unfitted().is_empty() {
        return Ok((
            run_fitted_loo(campaign, effects, predictor, options, parts)?,
            run_fitted_loo(campaign, effects, predictor, &in_sample, parts)?,
        ));
    }
    let mut results = run_pass(
        campaign,
        effects,
        predictor,
        &[options.clone(), in_sample],
        parts,
    )?;
    match (results.pop(), results.pop()) {
        (Some(in_sample), Some(loo)) => Ok((loo, in_sample)),
        _ => Err(ValidationError::Nothing(
            "the pass returned fewer than two runs (an internal error)".into(),
        )),
    }
}

/// One run of a pass: its options, its fold predictor and what it gathers.
struct Run<'a> {
    options: &'a LooOptions,
    predictor: Box<dyn FoldPredictor + 'a>,
    table: ResidualTable,
    skipped: Vec<SkippedFlyover>,
}

/// Whether the campaign's flyovers, microphones and bands fit a residual table's indices.
fn check_table_limits(campaign: &Campaign) -> Result<(), ValidationError> {
    for (what, count, max) in [
        ("flyovers", campaign.flights.len(), MAX_TABLE_INDEX),
        ("microphones", campaign.microphones.len(), MAX_TABLE_INDEX),
        ("bands", campaign.bands.len(), NO_BAND as usize - 1),
    ] {
        if count > max {
            return Err(ValidationError::TooLarge { what, count, max });
        }
    }
    Ok(())
}

/// Runs every run of `runs` (the same flyovers, ingest and refinement; each its own
/// `in_sample` and `without_band_samples`) over the chosen flyovers in one loop, sharing
/// each flyover's trajectory, keys and, between two or more runs, its path terms.
fn run_pass(
    campaign: &Campaign,
    effects: &EffectList,
    predictor: &dyn FlyoverPredictor,
    runs: &[LooOptions],
    parts: &[FlightHemispheres],
) -> Result<Vec<LooResult>, ValidationError> {
    let Some(first) = runs.first() else {
        return Ok(Vec::new());
    };
    check_table_limits(campaign)?;
    let chosen: Vec<(usize, &Flight)> = campaign
        .flights
        .iter()
        .enumerate()
        .filter(|(_, f)| first.flights.is_empty() || first.flights.contains(&f.id))
        .collect();
    let bar = flyover_bar(
        first.progress,
        chosen.len(),
        "validate [{bar:30}] {pos}/{len} flyovers {elapsed} (eta {eta})",
    );
    let folds = Folds {
        campaign,
        effects,
        options: &first.ingest,
        parts,
    };
    let empty_table = ResidualTable {
        flyovers: chosen
            .iter()
            .map(|(_, f)| FlyoverInfo {
                id: f.id.clone(),
                description: f.description.clone(),
                flight_type: flight_type_of(&f.description),
                t0_s: recording_origin_s(f),
            })
            .collect(),
        microphones: campaign
            .microphones
            .iter()
            .map(|m| MicrophoneInfo {
                id: m.id.clone(),
                ground: m.ground.label(),
                x_m: m.x_m,
                y_m: m.y_m,
            })
            .collect(),
        bands: campaign
            .bands
            .bands()
            .iter()
            .map(|b| b.nominal_label())
            .collect(),
        variables: columns(campaign),
        samples: Vec::new(),
        effects: effects.infos(),
    };
    // A leave-one-out run and its in-sample run share their prepared parts.
    let predictors: Vec<Box<dyn FoldPredictor + '_>> = match runs {
        [a, b] if !a.in_sample && b.in_sample => {
            let (loo, own) = predictor.prepare_with_in_sample(folds);
            vec![loo, own]
        }
        _ => runs
            .iter()
            .map(|options| {
                if options.in_sample {
                    predictor.prepare_in_sample(folds)
                } else {
                    predictor.prepare(folds)
                }
            })
            .collect(),
    };
    let mut runs: Vec<Run> = runs
        .iter()
        .zip(predictors)
        .map(|(options, predictor)| {
            let mut table = empty_table.clone();
            // The table is reserved once at an upper bound of its samples (every measured
            // row of every chosen flyover with each of its bands, and two per microphone):
            // pages that are never written are never resident. The flyovers are validated
            // in parallel a chunk at a time and appended in order, so that only one chunk's
            // own tables are held beside it (10^7 samples on the default campaign: joining
            // all flyovers' tables at the end held the whole of it twice).
            table.samples.reserve_exact(
                chosen
                    .iter()
                    .map(|(_, f)| sample_bound(campaign, f, options))
                    .sum(),
            );
            Run {
                options,
                predictor,
                table,
                skipped: Vec::new(),
            }
        })
        .collect();
    drop(empty_table);
    let shared_paths = runs.len() > 1;
    let chunk = 4 * rayon::current_num_threads().max(1);
    for (c, flights) in chosen.chunks(chunk).enumerate() {
        let results: Vec<Vec<Result<Vec<ResidualSample>, String>>> = flights
            .par_iter()
            .enumerate()
            .map(|(k, (_, flight))| {
                let index = c * chunk + k;
                let instants = FlyoverInstants::of(campaign, effects, first, flight);
                let memo = shared_paths.then(|| PathMemo::new(campaign.microphones.len()));
                let r = runs
                    .iter()
                    .map(|run| {
                        validate_flyover(
                            campaign,
                            effects,
                            &*run.predictor,
                            run.options,
                            parts,
                            flight,
                            index,
                            &instants,
                            memo.as_ref(),
                        )
                    })
                    .collect();
                bar.inc(1);
                r
            })
            .collect();
        for ((_, flight), per_run) in flights.iter().zip(results) {
            for (run, r) in runs.iter_mut().zip(per_run) {
                match r {
                    Ok(samples) if !samples.is_empty() => run.table.samples.extend(samples),
                    Ok(_) => run.skipped.push(SkippedFlyover {
                        id: flight.id.clone(),
                        reason: "no measured frame could be compared".into(),
                    }),
                    Err(reason) => run.skipped.push(SkippedFlyover {
                        id: flight.id.clone(),
                        reason,
                    }),
                }
            }
        }
    }
    bar.finish_and_clear();
    runs.into_iter()
        .map(|mut run| {
            run.table.samples.shrink_to_fit();
            if run.table.samples.is_empty() {
                let reasons: Vec<String> = run
                    .skipped
                    .iter()
                    .map(|s| format!("{}: {}", s.id, s.reason))
                    .collect();
                return Err(ValidationError::Nothing(reasons.join("; ")));
            }
            Ok(LooResult {
                effects: effects.names(),
                table: run.table,
                skipped: run.skipped,
            })
        })
        .collect()
}

/// The table's columns with the campaign's categories.
fn columns(campaign: &Campaign) -> Vec<crate::validation::residuals::VariableColumn> {
    let grounds = ground_labels(campaign);
    standard_columns()
        .into_iter()
        .map(|mut c| {
            match c.variable {
                Variable::Microphone => {
                    c.labels = campaign.microphones.iter().map(|m| m.id.clone()).collect()
                }
                Variable::GroundType => c.labels = grounds.clone(),
                Variable::Band => {
                    c.labels = campaign
                        .bands
                        .bands()
                        .iter()
                        .map(|b| b.nominal_label())
                        .collect()
                }
                _ => {}
            }
            c
        })
        .collect()
}

fn ground_labels(campaign: &Campaign) -> Vec<String> {
    let mut out: Vec<String> = Vec::new();
    for m in &campaign.microphones {
        let l = m.ground.label();
        if !out.contains(&l) {
            out.push(l);
        }
    }
    out
}

/// A flyover's emission instants: its trajectory from the measured track
/// ([`Trajectory::from_track`]), the instants every `emission_step_s` cut finer where the
/// state changes fast, their keys by the effect list. The same for every run of a pass.
struct FlyoverInstants {
    instants: Vec<KeyedInstant>,
    states: Vec<FlightState>,
}

impl FlyoverInstants {
    fn of(
        campaign: &Campaign,
        effects: &EffectList,
        options: &LooOptions,
        flight: &Flight,
    ) -> Result<FlyoverInstants, String> {
        let trajectory =
            Trajectory::from_track(&flight.track).map_err(|e| format!("track: {e}"))?;
        let times =
            trajectory.emission_times_refined(options.ingest.emission_step_s, &options.refinement);
        if times.len() < 2 {
            return Err("track shorter than two emission steps".into());
        }
        let context = KeyContext::of_flight(campaign, flight);
        let instants = effects.derive_keys(&context, &trajectory, &times);
        let states = instants.iter().map(|i| i.state).collect();
        Ok(FlyoverInstants { instants, states })
    }
}

/// The keys of the database a run predicts `flight` from, and their normalisation.
fn fold_keys_of(
    options: &LooOptions,
    parts: &[FlightHemispheres],
    flight: &Flight,
) -> Result<(Vec<[f64; 3]>, KeyNormalisation), String> {
    let held_out: &[String] = if options.in_sample {
        &[]
    } else {
        std::slice::from_ref(&flight.id)
    };
    assembled_keys(&options.ingest, parts, held_out)
        .map_err(|e| format!("database without it: {e}"))
}

/// One flyover of one run: predict from the run's database, compare. Errors are the
/// reason it is skipped (the run's database first, then the flyover's instants).
#[allow(clippy::too_many_arguments)]
fn validate_flyover(
    campaign: &Campaign,
    effects: &EffectList,
    predictor: &dyn FoldPredictor,
    options: &LooOptions,
    parts: &[FlightHemispheres],
    flight: &Flight,
    flyover_index: usize,
    flyover: &Result<FlyoverInstants, String>,
    paths: Option<&PathMemo>,
) -> Result<Vec<ResidualSample>, String> {
    let (fold_keys, normalisation) = fold_keys_of(options, parts, flight)?;
    let FlyoverInstants { instants, states } = flyover.as_ref().map_err(Clone::clone)?;
    let instants = instants.as_slice();
    let request = FlyoverRequest {
        campaign,
        flight,
        instants,
        states,
        effects,
        paths,
    };
    let predicted = predictor.predict_held_out(&request)?;
    if predicted.microphones.len() != campaign.microphones.len() {
        return Err(format!(
            "the predictor returned {} microphones for {}",
            predicted.microphones.len(),
            campaign.microphones.len()
        ));
    }
    let nb = campaign.bands.len();
    if let Some((m, h)) = predicted.microphones.iter().enumerate().find(|(_, h)| {
        h.reception_s.len() != instants.len() || h.levels_db.len() != instants.len() * nb
    }) {
        return Err(format!(
            "the predictor returned {} reception times and {} levels at microphone {} for {} \
             instants and {nb} bands",
            h.reception_s.len(),
            h.levels_db.len(),
            campaign.microphones[m].id,
            instants.len()
        ));
    }
    // The flyover of each fold key, in the order `assembled_keys` gathers them.
    let fold_flights: Vec<u32> = parts
        .iter()
        .enumerate()
        .filter(|(_, p)| options.in_sample || p.record.id != flight.id)
        .flat_map(|(f, p)| std::iter::repeat_n(f as u32, p.hemispheres.len()))
        .collect();
    let support = KeySupport::new(&fold_keys, &fold_flights, normalisation);
    let key_distance: Vec<f64> = instants
        .iter()
        .map(|i| {
            support.distance([
                i.keys.alpha_tpp_deg,
                i.keys.thrust_coefficient,
                i.keys.advance_ratio,
            ])
        })
        .collect();
    let key_offset: Vec<[f64; 3]> = instants
        .iter()
        .map(|i| {
            support
                .nearest([
                    i.keys.alpha_tpp_deg,
                    i.keys.thrust_coefficient,
                    i.keys.advance_ratio,
                ])
                .map_or([f64::NAN; 3], |n| n.1)
        })
        .collect();
    let key_density: Vec<f64> = instants
        .iter()
        .map(|i| {
            support.flyovers_within(
                [
                    i.keys.alpha_tpp_deg,
                    i.keys.thrust_coefficient,
                    i.keys.advance_ratio,
                ],
                KEY_DENSITY_RADIUS,
            )
        })
        .collect();
    let key_span: Vec<f64> = (0..instants.len())
        .map(|i| match predicted.instants.get(i) {
            Some(s) => support.span(
                [
                    instants[i].keys.alpha_tpp_deg,
                    instants[i].keys.thrust_coefficient,
                    instants[i].keys.advance_ratio,
                ],
                &s.support_keys,
            ),
            None => f64::NAN,
        })
        .collect();
    let support_flyovers: Vec<f64> = (0..instants.len())
        .map(|i| {
            predicted
                .instants
                .get(i)
                .map_or(f64::NAN, |s| s.support_flyovers)
        })
        .collect();
    // The tilt difference from the support, once per instant (NaN without a stated support).
    let tilt_vs_support: Vec<f64> = (0..instants.len())
        .map(|i| {
            predicted
                .instants
                .get(i)
                .and_then(|s| s.support_state)
                .map_or(f64::NAN, |s| instants[i].fuselage_tilt_deg() - s.tilt_deg)
        })
        .collect();
    let rotor = crate::source::rotor::RotorGeometry::main_rotor(&campaign.helicopter);
    let wake = crate::effects::transient_wake::TransientWakeConfig::default();
    // The miss distance at the key rounded to the cells of MISS_DISTANCE_CELL (one wake
    // search per cell a flyover visits, not per instant: a steady flyover visits a few).
    let mut by_cell: std::collections::HashMap<[i64; 3], f64> = Default::default();
    let miss_distance: Vec<f64> = instants
        .iter()
        .map(|i| {
            let k = [
                i.keys.alpha_tpp_deg,
                i.keys.thrust_coefficient,
                i.keys.advance_ratio,
            ];
            if !k.iter().all(|x| x.is_finite()) {
                return f64::NAN;
            }
            let cell: [i64; 3] =
                std::array::from_fn(|d| (k[d] / MISS_DISTANCE_CELL[d]).round() as i64);
            *by_cell.entry(cell).or_insert_with(|| {
                let c: [f64; 3] = std::array::from_fn(|d| cell[d] as f64 * MISS_DISTANCE_CELL[d]);
                crate::effects::transient_wake::steady_miss_distance_r(
                    &wake, &rotor, c[0], c[1], c[2],
                )
            })
        })
        .collect();
    let outside: Vec<f64> = (0..instants.len())
        .map(|i| match predicted.instants.get(i) {
            Some(s) => f64::from(u8::from(s.outside_hull)),
            None => f64::NAN,
        })
        .collect();
    let alpha_rate = alpha_rates(instants);
    let compare = Comparer {
        campaign,
        flight,
        instants,
        key_distance: &key_distance,
        key_density: &key_density,
        key_offset: &key_offset,
        key_span: &key_span,
        support_flyovers: &support_flyovers,
        tilt_vs_support: &tilt_vs_support,
        miss_distance: &miss_distance,
        outside: &outside,
        alpha_rate: &alpha_rate,
        a_weights: band_a_weighting_db(&campaign.bands),
        grounds: ground_labels(campaign),
        absorption: AbsorptionTable::new(&campaign.bands, &flight.atmosphere),
        high_band: campaign
            .bands
            .bands()
            .iter()
            .position(|b| b.nominal_hz() == 2000.0),
        flyover: flyover_index as u16,
        t0_s: recording_origin_s(flight),
        band_samples: !options.without_band_samples,
        frame_columns: [Variable::TimeInRecording, Variable::DirectionOutside]
            .map(|v| standard_columns().iter().position(|c| c.variable == v)),
        variables: standard_columns().iter().map(|c| c.variable).collect(),
    };
    // Reserved once (growth by doubling would hold up to twice the samples).
    let mut samples = Vec::with_capacity(sample_bound(campaign, flight, options));
    for (m, history) in predicted.microphones.iter().enumerate() {
        compare.microphone(m, history, &mut samples);
    }
    Ok(samples)
}

/// An upper bound of the residual samples of `flight`: one per measured row and band (none
/// with [`LooOptions::without_band_samples`]), one per row, and a SEL and a LAmax per
/// microphone.
fn sample_bound(campaign: &Campaign, flight: &Flight, options: &LooOptions) -> usize {
    let bands = if options.without_band_samples {
        0
    } else {
        campaign.bands.len()
    };
    flight.levels.t_s.len() * (bands + 1) + 2 * campaign.microphones.len()
}

/// Rate of change of alpha_TPP by central differences over the instants, deg/s.
fn alpha_rates(instants: &[KeyedInstant]) -> Vec<f64> {
    let n = instants.len();
    (0..n)
        .map(|i| {
            let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
            let dt = instants[b].state.t_s - instants[a].state.t_s;
            if dt > 0.0 {
                (instants[b].keys.alpha_tpp_deg - instants[a].keys.alpha_tpp_deg) / dt
            } else {
                0.0
            }
        })
        .collect()
}

/// The origin of a flight's sample times in a residual table
/// ([`FlyoverInfo::t0_s`]): its first frame (0 for no frames).
fn recording_origin_s(flight: &Flight) -> f64 {
    let first = flight
        .levels
        .t_s
        .iter()
        .copied()
        .fold(f64::INFINITY, f64::min);
    if first.is_finite() { first } else { 0.0 }
}

/// A compared frame: (t, measured LA, predicted LA, nearest instant, time fraction).
type LaFrame = (f64, f64, f64, usize, f64);

struct Comparer<'a> {
    campaign: &'a Campaign,
    flight: &'a Flight,
    instants: &'a [KeyedInstant],
    key_distance: &'a [f64],
    key_density: &'a [f64],
    /// Offset of each instant's key from the nearest stored key, normalised units.
    key_offset: &'a [[f64; 3]],
    key_span: &'a [f64],
    support_flyovers: &'a [f64],
    /// Each instant's fuselage tilt minus its support's, deg (NaN without a stated support):
    /// [`Variable::TiltVsSupportForeAft`] is this times the direction's forward component.
    tilt_vs_support: &'a [f64],
    miss_distance: &'a [f64],
    outside: &'a [f64],
    alpha_rate: &'a [f64],
    a_weights: Vec<f64>,
    grounds: Vec<String>,
    /// The flight's band absorption with height (the `atmospheric-absorption` table), for
    /// the atmospheric-attenuation variable of band samples.
    absorption: AbsorptionTable,
    /// The 2 kHz band's index, for [`Variable::HighBandAttenuation`].
    high_band: Option<usize>,
    flyover: u16,
    /// The origin of the flyover's sample times ([`FlyoverInfo::t0_s`]).
    t0_s: f64,
    /// Whether band-grain samples are kept ([`LooOptions::without_band_samples`]).
    band_samples: bool,
    /// The columns of the time within the recording and of the direction outside the
    /// coverage, set per frame by `fill_frame` (looked up once, not per frame).
    frame_columns: [Option<usize>; 2],
    /// The variable of each column ([`standard_columns`], listed once: building the
    /// columns allocates, and a flyover has ~10^5 samples).
    variables: Vec<Variable>,
}

impl Comparer<'_> {
    /// Appends the band, LA, SEL and LAmax samples of microphone `m`.
    fn microphone(&self, m: usize, history: &ReceivedHistory, out: &mut Vec<ResidualSample>) {
        let nb = self.campaign.bands.len();
        let ni = history.reception_s.len();
        if ni < 2 || history.levels_db.len() != ni * nb {
            return;
        }
        let mut frames: Vec<(f64, usize)> = self
            .flight
            .levels
            .t_s
            .iter()
            .zip(&self.flight.levels.mic)
            .enumerate()
            .filter(|(_, (_, mic))| **mic as usize == m)
            .map(|(row, (&t, _))| (t, row))
            .collect();
        frames.sort_by(|a, b| a.0.total_cmp(&b.0));
        let (t_first, t_last) = match (frames.first(), frames.last()) {
            (Some(a), Some(b)) => (a.0, b.0),
            _ => return,
        };
        let span = (t_last - t_first).max(f64::MIN_POSITIVE);
        // Sample times are held after the flyover's origin (`ResidualSample::t_rel_s`).
        let t0 = self.t0_s;
        let background = self.campaign.background_db;
        let band_column = self.column(Variable::Band);
        let attenuation_column = self.column(Variable::AtmosphericAttenuation);
        let frame_s = self.campaign.frame_s;
        let mut la_frames: Vec<LaFrame> = Vec::new();
        // The predicted band energies, once per reception instant (each frame's Leq reads
        // those of two to four instants around it, and neighbouring frames share them).
        let predicted_energy: Vec<f64> = history
            .levels_db
            .iter()
            .map(|&l| energy_from_db(l))
            .collect();
        for &(t, row) in &frames {
            let Some((i, fraction)) = bracket(&history.reception_s, t) else {
                continue;
            };
            let nearest = if fraction < 0.5 { i } else { i + 1 };
            let mut values = self.values(m, nearest);
            self.fill_frame(&mut values, history, nearest, (t - t_first) / span);
            // Shared by the frame's LA sample and its band samples.
            let values = share_values(&values);
            let path = self.straight_path(m, nearest);
            let measured = self.flight.levels.row(row);
            let (mut em, mut ep, mut any) = (0.0, 0.0, false);
            for (b, &level) in measured.iter().enumerate().take(nb) {
                let lm = level as f64;
                if !(lm.is_finite() && lm > background) {
                    continue;
                }
                let Some(e) = frame_leq_energy(
                    &history.reception_s,
                    &|k| predicted_energy[k * nb + b],
                    t - 0.5 * frame_s,
                    t + 0.5 * frame_s,
                ) else {
                    continue;
                };
                let lp = db_from_energy(e);
                em += energy_from_db(lm + self.a_weights[b]);
                ep += energy_from_db(lp + self.a_weights[b]);
                any = true;
                if !self.band_samples {
                    continue;
                }
                let (length, z_s, z_r) = path;
                out.push(
                    ResidualSample::new(
                        Grain::Band,
                        self.flyover,
                        m as u16,
                        t - t0,
                        lm,
                        lp,
                        Arc::clone(&values),
                    )
                    .with_band(
                        b as u8,
                        band_column,
                        (
                            attenuation_column,
                            self.absorption.mean_alpha(b, z_r, z_s) * length,
                        ),
                    ),
                );
            }
            if any {
                let (la_m, la_p) = (db_from_energy(em), db_from_energy(ep));
                la_frames.push((t, la_m, la_p, nearest, (t - t_first) / span));
                out.push(ResidualSample::new(
                    Grain::La,
                    self.flyover,
                    m as u16,
                    t - t0,
                    la_m,
                    la_p,
                    values,
                ));
            }
        }
        if la_frames.len() < MIN_FRAMES {
            return;
        }
        let sel = |f: &dyn Fn(&LaFrame) -> f64| {
            sel_of_frames_db(&la_frames.iter().map(f).collect::<Vec<_>>(), frame_s)
        };
        let peak = la_frames
            .iter()
            .max_by(|a, b| a.1.total_cmp(&b.1))
            .copied()
            .unwrap_or(la_frames[0]);
        let lamax_p = la_frames
            .iter()
            .map(|f| f.2)
            .fold(f64::NEG_INFINITY, f64::max);
        let mut values = self.values(m, peak.3);
        self.fill_frame(&mut values, history, peak.3, peak.4);
        let values = share_values(&values);
        for (grain, measured, predicted) in [
            (Grain::Sel, sel(&|f| f.1), sel(&|f| f.2)),
            (Grain::Lamax, peak.1, lamax_p),
        ] {
            out.push(ResidualSample::new(
                grain,
                self.flyover,
                m as u16,
                peak.0 - t0,
                measured,
                predicted,
                Arc::clone(&values),
            ));
        }
    }

    /// The straight line of sight of instant `i` to microphone `m`: (length m, source
    /// height m, microphone height m above the ground datum).
    fn straight_path(&self, m: usize, i: usize) -> (f64, f64, f64) {
        let source = self.instants[i].state.position_m;
        let mic = self.campaign.microphones[m].position_m();
        ((mic - source).norm(), source.z.max(0.0), mic.z.max(0.0))
    }

    /// Sets the variables of a frame that depend on the microphone's history: the time
    /// within the recording and the direction's distance outside the coverage of the
    /// hemispheres used at instant `i`.
    fn fill_frame(&self, values: &mut [f64], history: &ReceivedHistory, i: usize, t_fraction: f64) {
        let [time, outside] = self.frame_columns;
        if let Some(c) = time {
            values[c] = t_fraction;
        }
        if let Some(c) = outside {
            values[c] = history
                .direction_outside_deg
                .get(i)
                .copied()
                .unwrap_or(f64::NAN);
        }
    }

    fn column(&self, v: Variable) -> Option<usize> {
        self.variables.iter().position(|&c| c == v)
    }

    /// The candidate variables of instant `i` seen from microphone `m` (module docs).
    fn values(&self, m: usize, i: usize) -> Vec<f64> {
        let instant = &self.instants[i];
        let state = &instant.state;
        let trim = &instant.trim;
        let mic = &self.campaign.microphones[m];
        let atmosphere = &self.flight.atmosphere;
        let wind = &self.flight.wind;
        let to_mic: Vector3<f64> = mic.position_m() - state.position_m;
        let r = to_mic.norm();
        let e = if r > 0.0 { to_mic / r } else { Vector3::z() };
        let c = atmosphere.speed_of_sound_m_s();
        let v = state.velocity_m_s;
        let mid_z = 0.5 * (state.position_m.z + mic.position_m().z).max(0.0);
        let wind_mid = wind.velocity_at_m_s(mid_z);
        let wind_src = wind.velocity_at_m_s(state.position_m.z.max(0.0));
        let horizontal = Vector3::new(v.x, v.y, 0.0);
        let headwind = if horizontal.norm() > 1e-6 {
            -wind_src.dot(&(horizontal / horizontal.norm()))
        } else {
            f64::NAN
        };
        let crosswind = if horizontal.norm() > 1e-6 {
            let track = horizontal / horizontal.norm();
            // Right of the track (x east, y north, z up): track x up.
            let right = Vector3::new(track.y, -track.x, 0.0);
            wind_src.dot(&right)
        } else {
            f64::NAN
        };
        let d = directivity_of_ground_vector(&state.attitude, &e);
        let rates = state.angular_rate_rad_s;
        let ground = self
            .grounds
            .iter()
            .position(|g| *g == mic.ground.label())
            .map_or(f64::NAN, |g| g as f64);
        self.variables
            .iter()
            .map(|variable| match variable {
                Variable::AlphaTpp => instant.keys.alpha_tpp_deg,
                Variable::ThrustCoefficient => instant.keys.thrust_coefficient,
                Variable::AdvanceRatio => instant.keys.advance_ratio,
                Variable::Airspeed => trim.airspeed_m_s,
                Variable::FlightPathAngle => trim.flight_path_angle_air_deg,
                Variable::Acceleration => state.acceleration_along_m_s2(),
                Variable::LoadFactor => trim.load_factor,
                Variable::PitchRate => rates.y.to_degrees(),
                Variable::RollRate => rates.x.to_degrees(),
                Variable::YawRate => rates.z.to_degrees(),
                Variable::AlphaTppRate => self.alpha_rate[i],
                Variable::Sideslip => trim.sideslip_deg,
                Variable::Mass => self.flight.mass_kg,
                Variable::Temperature => atmosphere.temperature_c,
                Variable::Humidity => atmosphere.relative_humidity_pct,
                Variable::WindSpeed => wind.speed_m_s,
                Variable::WindAlongPath => wind_mid.dot(&e),
                Variable::Crosswind => crosswind,
                Variable::Headwind => headwind,
                Variable::Distance => r,
                Variable::ElevationAngle => {
                    if r > 0.0 {
                        (-to_mic.z / r).clamp(-1.0, 1.0).asin().to_degrees()
                    } else {
                        f64::NAN
                    }
                }
                Variable::Theta3 => d.theta3_deg,
                Variable::Phi3 => d.phi3_deg,
                Variable::DopplerFactor => doppler_frequency_factor(v.dot(&e) / c),
                Variable::Microphone => m as f64,
                Variable::GroundType => ground,
                Variable::MicrophoneHeight => mic.height_m,
                Variable::Band => f64::NAN,
                Variable::KeyDistance => self.key_distance[i],
                Variable::OutsideHull => self.outside[i],
                // Per band: filled by `microphone` for the band samples.
                Variable::AtmosphericAttenuation => f64::NAN,
                Variable::SideslipToMicrophone => trim.sideslip_deg * d.unit_vector_body().y,
                // Per frame: filled by `fill_frame`.
                Variable::TimeInRecording | Variable::DirectionOutside => f64::NAN,
                Variable::SupportFlyovers => self.support_flyovers[i],
                Variable::KeyDensity => self.key_density[i],
                Variable::KeySpan => self.key_span[i],
                Variable::KeyOffsetAlpha => self.key_offset[i][0],
                Variable::KeyOffsetThrust => self.key_offset[i][1],
                Variable::KeyOffsetAdvance => self.key_offset[i][2],
                Variable::LapseRate => atmosphere.temperature_lapse_k_per_m,
                Variable::Pressure => atmosphere.pressure_kpa,
                Variable::DensityAltitude => density_altitude_m(trim.density_kg_m3),
                Variable::PitchAttitude => state.attitude.pitch_rad.to_degrees(),
                Variable::RollAttitude => state.attitude.roll_rad.to_degrees(),
                Variable::TipMach => {
                    let c_hub = atmosphere.speed_of_sound_m_s_at(state.position_m.z.max(0.0));
                    // The rotor speed the trim used (scheduled with `rotor-speed`).
                    trim.rotor_speed_rad_s
                        * self.campaign.helicopter.rotor_radius_m
                        * (1.0 + instant.keys.advance_ratio)
                        / c_hub
                }
                Variable::MissDistance => self.miss_distance[i],
                Variable::TiltVsSupportForeAft => self.tilt_vs_support[i] * d.unit_vector_body().x,
                Variable::RaySag => {
                    let horizontal = Vector3::new(to_mic.x, to_mic.y, 0.0);
                    let range = horizontal.norm();
                    let along = if range > 0.0 {
                        horizontal / range
                    } else {
                        Vector3::zeros()
                    };
                    // At mid-path, the wind taken along the path.
                    let g = crate::effects::effective_sound_speed_gradient_per_s(
                        c,
                        atmosphere.temperature_k(),
                        atmosphere.temperature_lapse_k_per_m,
                        wind.shear_exponent,
                        wind_mid.dot(&along),
                        mid_z,
                    );
                    crate::effects::ray_sag(range, -to_mic.z, c, g)
                }
                Variable::HighBandAttenuation => match self.high_band {
                    Some(b) => {
                        let (length, z_s, z_r) = self.straight_path(m, i);
                        self.absorption.mean_alpha(b, z_r, z_s) * length
                    }
                    None => f64::NAN,
                },
            })
            .collect()
    }
}
