//! The prediction core: interpolated emission of a database propagated to receivers.
//!
//! [`Predictor::new`] builds, once per database, the 3-D key index over the hemispheres'
//! keys and one 2-D directivity index per hemisphere, converts the stored `f32` spectra to
//! `f64`, and rebuilds the database's effect list. Hemispheres of one flyover whose keys
//! fall in the same cell of a grid in physical key units ([`ConditionPooling`]: by default
//! α_TPP 1°, C_T 2·10⁻⁴, μ 0.01), and hemispheres with bit-identical keys whatever their
//! flyover, form one *emission condition*: its key is
//! the mean of its members' keys and its samples share one directivity index, so a
//! direction is interpolated among all measured directions of the condition (the ~40
//! directions of one instant become the directions of a whole steady pass) rather than
//! the condition's hemispheres being averaged in dB. The cost is key resolution below the
//! cell size (THEORY.md section 8 §1). Leave-one-out builds one predictor per
//! held-out flyover: [`PredictorParts`] prepares every condition of the whole database
//! once, and [`PredictorParts::without_flights`] gives, bit for bit, the predictor
//! `Predictor::new` would build on the database without those flights, at the cost of its
//! key index (and of the conditions the held-out flights shared with others).
//! [`Predictor::predict`] then takes the
//! emission instants of a flight (its [`FlightState`]s), trims each into keys with the same
//! [`trim`] and the same trim options as ingest, and for every receiver computes the
//! reception time and the received band levels of every instant:
//!
//! 1. **Per instant (observer-independent):** trim → keys `(α_TPP, C_T, μ)`; locate the key
//!    once in the key index (up to four hemispheres and their weights `w_k`, outside-hull
//!    flag and projection distance); the ground → body rotation of the state's attitude.
//! 2. **Per instant × receiver:** the path terms of the path kernel (`kernel.rs`: the
//!    exact `Propagator::terms` that ingest back-propagated with, or its tabulated form
//!    when every effect has one); the directivity `(θ3, φ3)` of the ray's launch direction
//!    in the state's attitude; for each hemisphere `k` with `w_k > 0` the direction's
//!    weights `v_{k,s}` on its samples, a direction outside the condition's coverage taken
//!    from the conditions of other flights nearest in key space that cover it
//!    ([`super::emission`]'s direction fill, THEORY.md section 8 §2); then the blend
//!    (below), the Doppler re-mapping and the level terms. Reception time `t_r = τ + T`.
//!
//! **Blend (documented rule, [`crate::interpolation::blend`]):** per band, within each
//! hemisphere first (weights `v_{k,s}` renormalised over the samples that have data for
//! that band), then across hemispheres (weights `w_k` renormalised over the hemispheres
//! whose band came out with data). A band with no data anywhere stays `NaN` and carries
//! no energy.
//!
//! **Doppler (cheaper equivalent of `forward_from_sample`):** each stored sample carries its
//! own path's Doppler factor `D_s` (THEORY.md 3.4). Instead of re-mapping every vertex
//! sample by `D/D_s` before blending (up to 12 re-mappings), the blend also interpolates
//! `ln D_s` with the same nested weights (without the per-band renormalisation), giving
//! `D̄`, and the blended spectrum is re-mapped once by `D/D̄`. At a sample's own path
//! (weight 1 on that sample) `D̄ = D_s` and the result is exactly
//! [`crate::propagation::Propagator::forward_from_sample`]; elsewhere the two differ by the
//! non-commutation of a dB blend with a band re-mapping of ratio `D_a/D_b` between
//! neighbouring samples, a second-order term (THEORY.md section 8 §2).
//!
//! Determinism: the receiver loop is a rayon `par_iter().map().collect()`, each receiver
//! computed by the same sequential code whatever the thread, so the result is bit-identical
//! for any thread count.
//!
//! The example is in the [module above](super).

use super::FootprintError;
pub use super::emission::ConditionPooling;
use super::emission::{
    DirectionFill, FILL_NEIGHBOURS, FillNeighbours, PreparedHemisphere, condition_index,
    emission_conditions, prepare_condition,
};
use super::kernel::{
    ChosenKernel, PathKernel, PathMemo, PathSample, ReceiverPaths, choose_path_kernel,
};
pub use super::parts::PredictorParts;
use crate::acoustics::bands::BandGrid;
use crate::acoustics::doppler::{RemapGrid, RemapScratch, remap_energies_into};
use crate::acoustics::levels::energy_from_db_exp as energy;
use crate::acoustics::levels::{db_from_energy, energy_from_db};
use crate::acoustics::weighting::band_a_weighting_db;
use crate::database::{Database, DatabaseKind, Doc32Set, KeyMetric};
use crate::domain::Microphone;
use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::effects::{EffectList, KeyContext, KeyedInstant, Registry, SourceCorrection};
use crate::flight::state::FlightState;
use crate::geometry::frames::{Directivity, directivity_of_body_vector};
use crate::interpolation::blend::{BlendDomain, LevelBlend};
use crate::interpolation::directivity_index::DirectionWeights;
use crate::interpolation::key_index::{KeyIndex, KeyWeights};
use crate::interpolation::{FlightConditionIndex, HemisphereGrid, hemisphere_angles};
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// A receiver: membrane position, height above its own ground plane, ground.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Receiver {
    /// Membrane position in G, m.
    pub position_m: [f64; 3],
    /// Membrane height above its ground plane, m.
    pub height_m: f64,
    /// Effective flow resistivity of its ground, kPa s m^-2 (`inf` = rigid).
    pub flow_resistivity_kpa_s_m2: f64,
}

impl Receiver {
    /// The receiver of a microphone (or carpet point).
    pub fn from_microphone(m: &Microphone) -> Receiver {
        let p = m.position_m();
        Receiver {
            position_m: [p.x, p.y, p.z],
            height_m: m.height_m,
            flow_resistivity_kpa_s_m2: m.ground.flow_resistivity_kpa_s_m2(),
        }
    }
}

/// Options of a prediction.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct PredictOptions {
    /// Keep the received band levels of every instant (instants × bands per receiver);
    /// without it only LA and OASPL per instant are kept.
    pub band_levels: bool,
    /// Tabulate the ground effect per (ground, receiver height) on (image-path length,
    /// incidence) instead of evaluating it per path (THEORY.md section 8 §4: the footprint
    /// job's default; validation keeps the exact form).
    pub tabulated_ground: bool,
}

/// The observer-independent part of one emission instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct InstantKey {
    /// Emission time τ, s.
    pub t_s: f64,
    /// Keys (α_TPP in degrees, C_T, μ) from the trim.
    pub keys: [f64; 3],
    /// `(condition index, weight)` of the key (up to 4; 3 when projected; up to 4 more
    /// nearest keys where the local rule takes part, [`crate::interpolation::KeyWeights`]):
    /// indices into the predictor's emission conditions, each one or more database
    /// hemispheres whose keys share a pooling cell ([`Predictor::condition_hemispheres`],
    /// [`ConditionPooling`]).
    pub weights: Vec<(usize, f64)>,
    /// The key lies outside the database's hull.
    pub outside_hull: bool,
    /// Projection distance onto the hull, normalised key units (0 inside).
    pub projection_distance: f64,
    /// The share of the weights from the key index's local rule, where the simplex is a
    /// sliver (`KeyWeights::local_share`; 0 for a Doc 32 database).
    #[serde(default)]
    pub local_share: f64,
}

/// What one receiver receives from every emission instant.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
pub struct ReceiverPrediction {
    /// Reception time `t_r = τ + T` of each instant, s.
    pub reception_s: Vec<f64>,
    /// A-weighted level of each instant, dB (NaN when no band has data).
    pub la_db: Vec<f64>,
    /// Unweighted overall level of each instant, dB.
    pub oaspl_db: Vec<f64>,
    /// Received band levels, instant-major (`instant * bands + band`), dB; empty unless
    /// [`PredictOptions::band_levels`].
    pub levels_db: Vec<f64>,
    /// The direction fell outside the coverage of at least one contributing hemisphere.
    pub direction_outside: Vec<bool>,
    /// Largest directivity-plane projection distance over the contributing hemispheres, deg.
    pub direction_distance_deg: Vec<f64>,
    /// Doppler factor of each path.
    pub doppler_factor: Vec<f64>,
}

/// A prediction: the instants' keys and every receiver's histories.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Prediction {
    /// Band count of `levels_db`.
    pub band_count: usize,
    /// One per emission instant.
    pub instants: Vec<InstantKey>,
    /// One per receiver, in input order.
    pub receivers: Vec<ReceiverPrediction>,
}

/// The prediction core of one database (module documentation).
#[derive(Debug)]
pub struct Predictor {
    bands: BandGrid,
    /// A-weighting of each band as an energy factor `10^{A_b/10}`.
    a_weighting_db: Vec<f64>,
    remap_grid: RemapGrid,
    /// Where an instant's emission conditions are found: the key index, or the Doc 32
    /// flight-condition index and hemispheres.
    space: ConditionSpace,
    /// The space of the key index (the database's [`KeyMetric`]).
    metric: KeyMetric,
    /// The blend across an instant's conditions (the database's
    /// [`crate::database::ConditionBlendRecord`]; energy for a Doc 32 database).
    blend: BlendDomain,
    /// One per emission condition; shared with the [`PredictorParts`] it was built from.
    hemispheres: Vec<Arc<PreparedHemisphere>>,
    /// The database hemispheres merged into each condition (one pooling cell).
    members: Vec<Vec<usize>>,
    /// The key of each condition (mean of its members' keys).
    keys: Vec<[f64; 3]>,
    /// The mean wake angle below the tip-path plane of each condition's key, degrees,
    /// computed on the first blend that needs it ([`Predictor::query_wake_angle_deg`]:
    /// a Glauert inflow iteration per condition, once per predictor rather than per path).
    wake_angles_deg: std::sync::OnceLock<Vec<f64>>,
    /// The pooling the conditions were formed with.
    pooling: ConditionPooling,
    /// Each condition's direction-fill neighbours `(condition, g)` ([`DirectionFill`]).
    fill: FillNeighbours,
    effects: EffectList,
    helicopter: crate::domain::helicopter::Helicopter,
}

/// Where the emission conditions of an instant are found.
#[derive(Debug)]
enum ConditionSpace {
    /// The seed method: the 3-D Delaunay index over the conditions' keys.
    Keys(Box<KeyIndex>),
    /// A Doc 32 database: its hemispheres keyed by `(V, γ)`.
    Doc32(Box<Doc32Emission>),
}

/// The emission of a Doc 32 database, prepared (THEORY.md section 14).
#[derive(Debug)]
struct Doc32Emission {
    /// The flight-condition index (guidance Eq. 3-10).
    index: FlightConditionIndex,
    /// One gap-filled grid per hemisphere (Eq. 13-15).
    grids: Vec<HemisphereGrid>,
    /// Per hemisphere and band, the level change from the reference distance `r_h` back to
    /// 1 m as an energy factor, `10^{ΔL/10}` with `ΔL = 20 lg (r_h / 1 m) + α_b r_h` dB and
    /// `α_b` of the hemisphere's reference
    /// atmosphere: the hemisphere's levels as 1 m levels for hemiprint's path terms, so that
    /// `L_1m − 20 lg r − α_b r` is Doc 32's `L_h − 20 lg (r / r_h) − α_b (r − r_h)` (guidance
    /// Eq. 24-27) when the flight's atmosphere is the reference one.
    to_one_metre_energy: Vec<Vec<f64>>,
}

/// The per-instant context shared by all receivers.
struct PreparedInstant {
    key: InstantKey,
    /// The attitude's rotation G → H, computed once for the instant's paths.
    ground_to_body: Matrix3<f64>,
    /// The instant's state (position, velocity), trim and keys (the source stage's input).
    instant: KeyedInstant,
    /// The source stage's change when it does not depend on the direction, dB per band.
    source_db: Option<Vec<f64>>,
    /// Azimuth of the emission frame from H, deg (the emission-frame stage; 0 for H).
    frame_offset_deg: f64,
}

/// Scratch buffers of one receiver's loop and of the crate-internal
/// [`Predictor::blend_direction`] ([`Predictor::blend_scratch`]).
pub(crate) struct Scratch {
    hemi_db: Vec<f64>,
    /// A fill neighbour's change carried onto the own edge value, and the blend of the fill.
    neighbour_db: Vec<f64>,
    fill: LevelBlend<f64>,
    /// The fill neighbours' fades.
    fades: Vec<f64>,
    within: LevelBlend<f64>,
    across: LevelBlend<f64>,
    blended: Vec<f64>,
    /// More blends across conditions, each in its own domain, beside `across` (the key
    /// metric's cross-validation scores several domains from one pass), and their results.
    also: Vec<LevelBlend<f64>>,
    also_blended: Vec<Vec<f64>>,
    /// Band energies of the term being added ([`LevelBlend::add_with`]).
    energies: Vec<f64>,
    /// The conditions located at a plane point in this blend, with their own blend there
    /// ([`Located`]; the first `located_len` are in use, the rest keep their buffers): the
    /// key's conditions share most of their fill neighbours, so each (condition, point) is
    /// located and blended once per blend.
    located: Vec<Located>,
    located_len: usize,
    /// Per fill neighbour, its entries in `located` at p and at q.
    slots: Vec<(usize, usize)>,
}

impl Scratch {
    /// Blends across conditions in each of `domains` from now on (at least one), the
    /// first into the blend's result, the others into [`Scratch::also_blended`] (the
    /// conditions located so far stay valid: each condition's own levels do not depend on
    /// the domain).
    pub(crate) fn set_condition_blends(&mut self, domains: &[BlendDomain]) {
        let n = self.blended.len();
        let (first, more) = domains
            .split_first()
            .unwrap_or((&BlendDomain::Decibel, &[]));
        self.across.set_domain(*first);
        self.also.truncate(more.len());
        self.also_blended.resize(more.len(), vec![0.0; n]);
        for (i, &d) in more.iter().enumerate() {
            match self.also.get_mut(i) {
                Some(b) => b.set_domain(d),
                None => self.also.push(LevelBlend::in_domain(n, d)),
            }
        }
    }

    /// The result of the last blend (in the first domain of
    /// [`Scratch::set_condition_blends`]).
    pub(crate) fn blended(&self) -> &[f64] {
        &self.blended
    }

    /// The results of the blends in the second and later domains of
    /// [`Scratch::set_condition_blends`], in order.
    pub(crate) fn also_blended(&self) -> &[Vec<f64>] {
        &self.also_blended
    }

    /// Forgets the conditions located so far ([`Predictor::blend_direction_shared`]).
    pub(crate) fn forget_located(&mut self) {
        self.located_len = 0;
    }
}

/// One condition located at one plane point in a blend ([`Scratch::located`]).
#[derive(Debug, Clone, Default)]
struct Located {
    condition: usize,
    point: [u64; 2],
    direction: DirectionWeights,
    /// The condition's own blend there (valid when `blended`), and `(Σ v ln D_s, Σ v)`.
    levels_db: Vec<f64>,
    blended: bool,
    ln_d: (f64, f64),
}

impl Predictor {
    /// Builds the key index and one directivity index per emission condition (once per
    /// database), with the default [`ConditionPooling`].
    pub fn new(db: &Database) -> Result<Predictor, FootprintError> {
        Predictor::with_pooling(db, ConditionPooling::default())
    }

    /// As [`Predictor::new`] with the emission conditions formed by `pooling`
    /// ([`ConditionPooling::NONE`]: bit-identical keys only).
    pub fn with_pooling(
        db: &Database,
        pooling: ConditionPooling,
    ) -> Result<Predictor, FootprintError> {
        Predictor::with_effects(db, pooling, None)
    }

    /// As [`Predictor::with_pooling`] with the effect list the database was built with given
    /// (an effect written outside the crate: [`crate::effects::Registry::effects_for`]) instead
    /// of rebuilt from the built-in catalog (`None`); a list that is not the database's is
    /// refused.
    pub fn with_effects(
        db: &Database,
        pooling: ConditionPooling,
        effects: Option<&EffectList>,
    ) -> Result<Predictor, FootprintError> {
        pooling.check()?;
        if let DatabaseKind::Doc32(set) = &db.kind {
            return Predictor::doc32(db, set, pooling, effects);
        }
        if db.hemispheres.is_empty() {
            return Err(FootprintError::EmptyDatabase);
        }
        let conditions =
            emission_conditions(db.hemispheres.iter().map(|h| (h.keys, h.flight)), &pooling);
        let metric = db.key_metric.metric;
        let (key_index, keys) = condition_index(db, &conditions, &metric)?;
        let hemispheres = conditions
            .iter()
            .map(|members| {
                prepare_condition(db, members, members[0], &pooling, &|_| true).map(Arc::new)
            })
            .collect::<Result<Vec<_>, FootprintError>>()?;
        Predictor::assemble(
            db,
            (key_index, keys, metric),
            hemispheres,
            conditions,
            pooling,
            effects,
        )
    }

    /// The predictor of a Doc 32 database: its hemispheres' grids and flight-condition index.
    fn doc32(
        db: &Database,
        set: &Doc32Set,
        pooling: ConditionPooling,
        effects: Option<&EffectList>,
    ) -> Result<Predictor, FootprintError> {
        if set.hemispheres.is_empty() {
            return Err(FootprintError::EmptyDatabase);
        }
        let n = db.bands.len();
        let index = set
            .condition_index()
            .map_err(|e| FootprintError::Input(format!("Doc 32 flight conditions: {e}")))?;
        let mut grids = Vec::with_capacity(set.hemispheres.len());
        let mut to_one_metre_energy = Vec::with_capacity(set.hemispheres.len());
        for h in &set.hemispheres {
            grids.push(h.grid(n).map_err(|e| {
                FootprintError::Input(format!("Doc 32 hemisphere {}: {e}", h.name))
            })?);
            let alpha = crate::acoustics::absorption::band_absorption_db_per_m(
                &db.bands,
                &h.reference_atmosphere,
            );
            let r = h.reference_distance_m;
            to_one_metre_energy.push(
                alpha
                    .iter()
                    .map(|a| energy_from_db(20.0 * r.log10() + a * r))
                    .collect(),
            );
        }
        let effects = resolve_effects(db, effects)?;
        Ok(Predictor {
            fill: FillNeighbours::none(),
            a_weighting_db: a_weighting_energy(&db.bands),
            remap_grid: RemapGrid::new(&db.bands),
            bands: db.bands.clone(),
            space: ConditionSpace::Doc32(Box::new(Doc32Emission {
                index,
                grids,
                to_one_metre_energy,
            })),
            metric: db.key_metric.metric,
            blend: BlendDomain::Energy,
            hemispheres: Vec::new(),
            members: Vec::new(),
            keys: Vec::new(),
            wake_angles_deg: std::sync::OnceLock::new(),
            pooling,
            effects,
            helicopter: db.helicopter.clone(),
        })
    }

    /// The predictor from its built indices. The effect list is the one given, checked
    /// against the database's, or rebuilt from the built-in catalog; last, as
    /// [`Predictor::new`] always did, so that the first error is the same.
    pub(super) fn assemble(
        db: &Database,
        (key_index, keys, metric): (KeyIndex, Vec<[f64; 3]>, KeyMetric),
        hemispheres: Vec<Arc<PreparedHemisphere>>,
        members: Vec<Vec<usize>>,
        pooling: ConditionPooling,
        effects: Option<&EffectList>,
    ) -> Result<Predictor, FootprintError> {
        let effects = resolve_effects(db, effects)?;
        let normalised: Vec<[f64; 3]> = keys
            .iter()
            .map(|&k| key_index.index_point(metric.coordinates(k)))
            .collect();
        let flights: Vec<u32> = hemispheres.iter().map(|h| h.flight).collect();
        let fill = FillNeighbours::new(normalised, flights);
        Ok(Predictor {
            fill,
            a_weighting_db: a_weighting_energy(&db.bands),
            remap_grid: RemapGrid::new(&db.bands),
            bands: db.bands.clone(),
            space: ConditionSpace::Keys(Box::new(key_index)),
            metric,
            blend: db.condition_blend.domain,
            hemispheres,
            members,
            keys,
            wake_angles_deg: std::sync::OnceLock::new(),
            pooling,
            effects,
            helicopter: db.helicopter.clone(),
        })
    }

    /// Scratch buffers of the blend (the receiver loop's, and the tabulated carpet
    /// kernel's for [`Predictor::blend_direction`]).
    pub(crate) fn blend_scratch(&self) -> Scratch {
        let n = self.bands.len();
        Scratch {
            hemi_db: vec![0.0; n],
            neighbour_db: vec![0.0; n],
            fill: LevelBlend::new(n),
            fades: vec![0.0; FILL_NEIGHBOURS],
            within: LevelBlend::new(n),
            across: LevelBlend::in_domain(n, self.condition_blend()),
            blended: vec![0.0; n],
            also: Vec::new(),
            also_blended: Vec::new(),
            energies: Vec::with_capacity(n),
            located: Vec::new(),
            located_len: 0,
            slots: vec![(0, 0); FILL_NEIGHBOURS],
        }
    }

    /// The nested dB blend of the emission in plane direction `p` for key weights
    /// `key_weights` (the hot loop's own rule, module documentation): the blended band
    /// levels (NaN = no data), `ln D̄`, the largest extrapolated share `e` of a
    /// contributing condition ([`DirectionFill`]; the direction counts as outside the
    /// coverage when `e >` [`DirectionFill::EXTRAPOLATED_SHARE`]) and the largest remaining
    /// extrapolation distance (deg). Crate-internal, for the tabulated carpet kernel.
    pub(crate) fn blend_direction<'s>(
        &self,
        key_weights: &[(usize, f64)],
        p: [f64; 2],
        scratch: &'s mut Scratch,
    ) -> (&'s [f64], f64, f64, f64) {
        scratch.forget_located();
        self.blend_direction_shared(key_weights, p, scratch)
    }

    /// As [`Predictor::blend_direction`], keeping the conditions `scratch` has located at
    /// `p` since [`Scratch::forget_located`]: for predictors whose conditions are the same
    /// (the same members in the same order, each prepared from them alone: the
    /// predictors of one fold in different key metrics, [`Predictor::same_conditions`]),
    /// which differ in their key weights and fill neighbours only. Crate-internal, for the
    /// key metric's cross-validation.
    pub(crate) fn blend_direction_shared<'s>(
        &self,
        key_weights: &[(usize, f64)],
        p: [f64; 2],
        scratch: &'s mut Scratch,
    ) -> (&'s [f64], f64, f64, f64) {
        let (ln_d, extrapolated, distance) = self.blend_keeping(key_weights, p, scratch);
        (&scratch.blended, ln_d, extrapolated, distance)
    }

    /// Whether `other` has the conditions of `self`: the same members in the same order
    /// (each condition is prepared from its members alone, whatever the key metric).
    pub(crate) fn same_conditions(&self, other: &Predictor) -> bool {
        matches!(
            (&self.space, &other.space),
            (ConditionSpace::Keys(_), ConditionSpace::Keys(_))
        ) && self.members == other.members
    }

    /// The padded band grid of the Doppler re-mapping (crate-internal).
    pub(crate) fn remap_grid(&self) -> &RemapGrid {
        &self.remap_grid
    }

    /// A-weighting of each band as an energy factor `10^{A_b/10}` (crate-internal).
    pub(crate) fn a_weighting_energy(&self) -> &[f64] {
        &self.a_weighting_db
    }

    /// Number of emission conditions (occupied pooling cells) of the database.
    pub fn condition_count(&self) -> usize {
        match &self.space {
            ConditionSpace::Keys(_) => self.hemispheres.len(),
            ConditionSpace::Doc32(d) => d.grids.len(),
        }
    }

    /// The mean wake angle below the tip-path plane of a query with the key weights
    /// `key_weights`, degrees: `Σ w_k ε_w(k) / Σ w_k` over its conditions
    /// ([`crate::source::tpp_wake_angle_rad`] of each condition's key; 90, hover's, with no
    /// positive weight). The exponent of a [`BlendDomain::Ridge`] blend follows it.
    pub(crate) fn query_wake_angle_deg(&self, key_weights: &[(usize, f64)]) -> f64 {
        let angles = self.wake_angles_deg.get_or_init(|| {
            self.keys
                .iter()
                .map(|k| {
                    crate::source::tpp_wake_angle_rad(k[1], k[2], k[0].to_radians()).to_degrees()
                })
                .collect()
        });
        let (mut sum, mut weight) = (0.0, 0.0);
        for &(h, w) in key_weights {
            if let (true, Some(&eps)) = (w > 0.0, angles.get(h)) {
                sum += w * eps;
                weight += w;
            }
        }
        if weight > 0.0 { sum / weight } else { 90.0 }
    }

    /// How the emissions of an instant's conditions are blended: as the database states
    /// (in dB, the seed method's rule, unless its cross-validation chose the amplitude or
    /// energy domain), in energy for a Doc 32 database (guidance Eq. 8).
    pub fn condition_blend(&self) -> BlendDomain {
        self.blend
    }

    /// Whether the database is of the Doc 32 kind (conditions keyed by `(V, γ)`).
    pub fn is_doc32(&self) -> bool {
        matches!(self.space, ConditionSpace::Doc32(_))
    }

    /// The rotation G → emission frame of a flight state: the helicopter frame H of its
    /// attitude, or for a Doc 32 database the hemisphere frame of its track (heading and
    /// bank, no pitch: [`FlightState::track_frame_attitude`]).
    pub fn emission_rotation(&self, state: &FlightState) -> Matrix3<f64> {
        match &self.space {
            ConditionSpace::Keys(_) => state.attitude.ground_to_body(),
            ConditionSpace::Doc32(_) => state.track_frame_attitude().ground_to_body(),
        }
    }

    /// The key `(α_TPP in degrees, C_T, μ)` of emission condition `condition`: the mean of
    /// its members' keys (`None` out of range).
    pub fn condition_key(&self, condition: usize) -> Option<[f64; 3]> {
        self.keys.get(condition).copied()
    }

    /// The space the key index works in.
    pub fn key_metric(&self) -> KeyMetric {
        self.metric
    }

    /// The pooling the emission conditions were formed with.
    pub fn pooling(&self) -> ConditionPooling {
        self.pooling
    }

    /// The database hemispheres (indices into `Database::hemispheres`) merged into emission
    /// condition `condition` (empty for an index out of range).
    pub fn condition_hemispheres(&self, condition: usize) -> &[usize] {
        self.members.get(condition).map_or(&[], Vec::as_slice)
    }

    /// The database's band grid.
    pub fn bands(&self) -> &BandGrid {
        &self.bands
    }

    /// The effect list every prediction applies (the database's).
    pub fn effects(&self) -> &EffectList {
        &self.effects
    }

    /// The effect list's source stage prepared for a flight of `mass_kg` in `atmosphere` and
    /// `wind` (empty when no effect acts there).
    pub(crate) fn source_correction(
        &self,
        mass_kg: f64,
        atmosphere: &Atmosphere,
        wind: &Wind,
    ) -> Result<SourceCorrection, FootprintError> {
        Ok(self
            .effects
            .source_correction(&self.key_context(mass_kg, atmosphere, wind), &self.bands)?)
    }

    /// What key derivation and the source stage know of a flight of `mass_kg` in
    /// `atmosphere` and `wind` with the database's helicopter.
    pub(crate) fn key_context<'a>(
        &'a self,
        mass_kg: f64,
        atmosphere: &'a Atmosphere,
        wind: &'a Wind,
    ) -> KeyContext<'a> {
        KeyContext {
            helicopter: &self.helicopter,
            mass_kg,
            atmosphere,
            wind,
        }
    }

    /// The database's helicopter.
    pub fn helicopter(&self) -> &crate::domain::helicopter::Helicopter {
        &self.helicopter
    }

    /// The quasi-steady keys of `states`: the trim with the effect list's trim options
    /// (crate-internal also for the Doc 32 export's steady conditions).
    pub(crate) fn quasi_steady(
        &self,
        states: &[FlightState],
        mass_kg: f64,
        atmosphere: &Atmosphere,
        wind: &Wind,
    ) -> Vec<KeyedInstant> {
        let options = self.effects.trim_options();
        let context = self.key_context(mass_kg, atmosphere, wind);
        let schedule = context.schedule_for(&options);
        states
            .iter()
            .map(|state| {
                let t = context.trim_with(state, &options, schedule.as_ref());
                KeyedInstant {
                    state: *state,
                    trim: t,
                    keys: t.keys,
                }
            })
            .collect()
    }

    /// Locates keys already derived with the database's effect list
    /// ([`EffectList::derive_keys`]) in the database's hull.
    pub fn locate_keys(&self, keyed: &[KeyedInstant]) -> Vec<InstantKey> {
        if let ConditionSpace::Doc32(d) = &self.space {
            // The air-relative speed and path angle select the hemispheres (guidance
            // §A.3.3); with no wind they are the track's (Doc 32 Eq. 10, guidance Eq. 17).
            return keyed
                .iter()
                .map(|k| {
                    let w = d
                        .index
                        .locate(k.trim.airspeed_m_s, k.trim.flight_path_angle_air_deg);
                    InstantKey {
                        t_s: k.state.t_s,
                        keys: [
                            k.keys.alpha_tpp_deg,
                            k.keys.thrust_coefficient,
                            k.keys.advance_ratio,
                        ],
                        projection_distance: if w.outside_hull {
                            w.nearest_distance
                        } else {
                            0.0
                        },
                        outside_hull: w.outside_hull,
                        weights: w.weights,
                        local_share: 0.0,
                    }
                })
                .collect();
        }
        keyed
            .iter()
            .map(|k| {
                self.locate_key(
                    k.state.t_s,
                    [
                        k.keys.alpha_tpp_deg,
                        k.keys.thrust_coefficient,
                        k.keys.advance_ratio,
                    ],
                )
            })
            .collect()
    }

    /// The key weights of raw key `keys` (crate-internal: the key metric's
    /// cross-validation).
    pub(crate) fn locate(&self, keys: [f64; 3]) -> InstantKey {
        self.locate_key(0.0, keys)
    }

    fn locate_key(&self, t_s: f64, keys: [f64; 3]) -> InstantKey {
        let mut w = KeyWeights::default();
        match &self.space {
            ConditionSpace::Keys(index) => {
                index.locate_into(self.metric.coordinates(keys), &mut w);
            }
            // A Doc 32 database has no key index: its instants are located by airspeed
            // and path angle (`locate_keys`); a bare key is outside every condition.
            ConditionSpace::Doc32(_) => {
                w.weights = vec![(0, 1.0)];
                w.outside_hull = true;
                w.projection_distance = f64::INFINITY;
            }
        }
        InstantKey {
            t_s,
            keys,
            weights: w.weights,
            outside_hull: w.outside_hull,
            projection_distance: w.projection_distance,
            local_share: w.local_share,
        }
    }

    /// Predicts what every receiver receives from every emission instant (module
    /// documentation), with the quasi-steady keys of `states` (the trim). A list with an
    /// effect that derives keys from the flight's history (such as `transient-wake`) is
    /// refused rather than silently trimmed without it: that needs the trajectory, through
    /// [`EffectList::derive_keys`] and [`Predictor::predict_keyed`].
    pub fn predict(
        &self,
        states: &[FlightState],
        mass_kg: f64,
        atmosphere: &Atmosphere,
        wind: &Wind,
        receivers: &[Receiver],
        options: &PredictOptions,
    ) -> Result<Prediction, FootprintError> {
        let history = self.effects.history_effects();
        if !history.is_empty() {
            return Err(FootprintError::Input(format!(
                "effect {} derives the keys from the flight's history, which bare states do not carry: derive them with EffectList::derive_keys on the trajectory and call Predictor::predict_keyed",
                history.join(", ")
            )));
        }
        self.predict_keyed(
            &self.quasi_steady(states, mass_kg, atmosphere, wind),
            mass_kg,
            atmosphere,
            wind,
            receivers,
            options,
        )
    }

    /// As [`Predictor::predict`] for keys derived with the flight's history
    /// ([`EffectList::derive_keys`]: `keyed[i].state` is instant `i`).
    pub fn predict_keyed(
        &self,
        keyed: &[KeyedInstant],
        mass_kg: f64,
        atmosphere: &Atmosphere,
        wind: &Wind,
        receivers: &[Receiver],
        options: &PredictOptions,
    ) -> Result<Prediction, FootprintError> {
        self.predict_keyed_sharing(keyed, mass_kg, atmosphere, wind, receivers, options, None)
    }

    /// As [`Predictor::predict_keyed`], taking the path terms from `paths` where an earlier
    /// prediction of the same flyover at the same receivers (with the same effect list, from
    /// any database) left them, and leaving there those it computes ([`PathMemo`]). The
    /// results are those of `predict_keyed`, bit for bit.
    #[allow(clippy::too_many_arguments)]
    pub fn predict_keyed_sharing(
        &self,
        keyed: &[KeyedInstant],
        mass_kg: f64,
        atmosphere: &Atmosphere,
        wind: &Wind,
        receivers: &[Receiver],
        options: &PredictOptions,
        paths: Option<&PathMemo>,
    ) -> Result<Prediction, FootprintError> {
        let mut instants = Vec::new();
        let receivers = self.predict_map_keyed_sharing(
            keyed,
            mass_kg,
            atmosphere,
            wind,
            receivers,
            options,
            &mut instants,
            paths,
            |_, r| r,
        )?;
        Ok(Prediction {
            band_count: self.bands.len(),
            instants,
            receivers,
        })
    }

    /// As [`Predictor::predict_keyed`], handing each receiver's prediction to `reduce` inside
    /// the parallel loop (so that a carpet's band histories need not all be held at once);
    /// the instants' keys are written to `instants`. Results in receiver order.
    #[allow(clippy::too_many_arguments)]
    pub fn predict_map_keyed<T, F>(
        &self,
        keyed: &[KeyedInstant],
        mass_kg: f64,
        atmosphere: &Atmosphere,
        wind: &Wind,
        receivers: &[Receiver],
        options: &PredictOptions,
        instants: &mut Vec<InstantKey>,
        reduce: F,
    ) -> Result<Vec<T>, FootprintError>
    where
        T: Send,
        F: Fn(usize, ReceiverPrediction) -> T + Sync + Send,
    {
        self.predict_map_keyed_sharing(
            keyed, mass_kg, atmosphere, wind, receivers, options, instants, None, reduce,
        )
    }

    /// [`Predictor::predict_map_keyed`] with the path terms shared through `paths`
    /// ([`Predictor::predict_keyed_sharing`]).
    #[allow(clippy::too_many_arguments)]
    fn predict_map_keyed_sharing<T, F>(
        &self,
        keyed: &[KeyedInstant],
        mass_kg: f64,
        atmosphere: &Atmosphere,
        wind: &Wind,
        receivers: &[Receiver],
        options: &PredictOptions,
        instants: &mut Vec<InstantKey>,
        paths: Option<&PathMemo>,
        reduce: F,
    ) -> Result<Vec<T>, FootprintError>
    where
        T: Send,
        F: Fn(usize, ReceiverPrediction) -> T + Sync + Send,
    {
        let states: Vec<FlightState> = keyed.iter().map(|k| k.state).collect();
        check_inputs(&states, mass_kg, receivers)?;
        let keys = self.locate_keys(keyed);
        let source = self.source_correction(mass_kg, atmosphere, wind)?;
        let per_instant = !source.is_empty() && !source.depends_on_direction();
        let prepared: Vec<PreparedInstant> = keyed
            .iter()
            .zip(&keys)
            .map(|(ki, k)| PreparedInstant {
                key: k.clone(),
                ground_to_body: self.emission_rotation(&ki.state),
                instant: *ki,
                source_db: per_instant.then(|| source.instant_level_change_db(ki)),
                frame_offset_deg: self.effects.emission_azimuth_offset_deg(ki),
            })
            .collect();
        let positions: Vec<Vector3<f64>> = keyed.iter().map(|k| k.state.position_m).collect();
        let kernel = choose_path_kernel(
            &self.effects,
            &self.bands,
            &positions,
            atmosphere,
            wind,
            receivers,
            options.tabulated_ground,
        )?;
        let out = match &kernel {
            ChosenKernel::Exact(kernel) => self.predict_receivers(
                &prepared, kernel, &source, receivers, options, paths, &reduce,
            ),
            ChosenKernel::Tabulated(kernel) => self.predict_receivers(
                &prepared, kernel, &source, receivers, options, paths, &reduce,
            ),
        };
        *instants = keys;
        Ok(out)
    }

    /// Every receiver's histories through `reduce`, in receiver order (a rayon
    /// `par_iter().map().collect()`: bit-identical for any thread count).
    #[allow(clippy::too_many_arguments)]
    fn predict_receivers<K: PathKernel, T, F>(
        &self,
        instants: &[PreparedInstant],
        paths: &K,
        source: &SourceCorrection,
        receivers: &[Receiver],
        options: &PredictOptions,
        memo: Option<&PathMemo>,
        reduce: &F,
    ) -> Vec<T>
    where
        T: Send,
        F: Fn(usize, ReceiverPrediction) -> T + Sync + Send,
    {
        receivers
            .par_iter()
            .enumerate()
            .map(|(i, r)| {
                let shared = memo.and_then(|m| m.receiver(i));
                reduce(
                    i,
                    self.predict_receiver(instants, paths, source, r, options, shared),
                )
            })
            .collect()
    }

    /// One receiver's histories (sequential; the same code for any thread).
    fn predict_receiver<K: PathKernel>(
        &self,
        instants: &[PreparedInstant],
        paths: &K,
        source: &SourceCorrection,
        receiver: &Receiver,
        options: &PredictOptions,
        shared: Option<&std::sync::OnceLock<ReceiverPaths>>,
    ) -> ReceiverPrediction {
        let n = self.bands.len();
        let m = instants.len();
        let mut out = ReceiverPrediction {
            reception_s: Vec::with_capacity(m),
            la_db: Vec::with_capacity(m),
            oaspl_db: Vec::with_capacity(m),
            levels_db: Vec::with_capacity(if options.band_levels { m * n } else { 0 }),
            direction_outside: Vec::with_capacity(m),
            direction_distance_deg: Vec::with_capacity(m),
            doppler_factor: Vec::with_capacity(m),
        };
        let mut scratch = self.blend_scratch();
        let mut level_db = vec![0.0; n];
        let mut received = vec![0.0; n];
        let mut remap = RemapScratch::default();
        let mut source_db = Vec::new();
        let class = paths.receiver_class(receiver);
        let path_of = |k: usize, inst: &PreparedInstant, level_db: &mut [f64]| {
            paths.path(
                k,
                &inst.instant.state.position_m,
                &inst.instant.state.velocity_m_s,
                receiver,
                class,
                level_db,
            )
        };
        // Every instant's path terms, once per flyover and receiver when they are shared.
        let memo = shared.map(|cell| {
            cell.get_or_init(|| {
                let mut level = vec![0.0; n];
                let mut all = ReceiverPaths {
                    samples: Vec::with_capacity(m),
                    level_db: Vec::with_capacity(m * n),
                };
                for (k, inst) in instants.iter().enumerate() {
                    all.samples.push(path_of(k, inst, &mut level));
                    all.level_db.extend_from_slice(&level);
                }
                all
            })
        });
        for (k, inst) in instants.iter().enumerate() {
            let PathSample {
                travel_time_s,
                launch,
                doppler_factor,
            } = match memo {
                Some(all) if all.samples.len() == m && all.level_db.len() == m * n => {
                    level_db.copy_from_slice(&all.level_db[k * n..(k + 1) * n]);
                    all.samples[k]
                }
                _ => path_of(k, inst, &mut level_db),
            };
            let d = directivity_of_body_vector(&(inst.ground_to_body * launch));
            // The hemispheres hold the emission in the emission frame.
            let stored = d.with_azimuth_offset(inst.frame_offset_deg);
            let (ln_d, extrapolated, distance) =
                self.blend(&inst.key.weights, stored.plane_point(), &mut scratch);
            let outside = extrapolated > DirectionFill::EXTRAPOLATED_SHARE;
            // The source stage, at the emission's bands (before the Doppler re-mapping).
            if !source.is_empty() {
                let change = match &inst.source_db {
                    Some(per_instant) => per_instant,
                    None => {
                        source.level_change_db(&inst.instant, &d, &mut source_db);
                        &source_db
                    }
                };
                for (l, dl) in scratch.blended.iter_mut().zip(change) {
                    *l += dl;
                }
            }
            let ratio = doppler_factor / ln_d.exp();
            // Band energies of the Doppler-re-mapped emission (NaN = no data), then the
            // level terms as energy factors.
            let shift = if (ratio - 1.0).abs() < 1e-12 {
                1.0
            } else {
                ratio
            };
            remap_energies_into(
                &scratch.blended,
                &self.remap_grid,
                shift,
                &mut remap,
                &mut received,
            );
            let mut e_a = 0.0;
            let mut e = 0.0;
            let mut any = false;
            for ((x, t), a) in received.iter_mut().zip(&level_db).zip(&self.a_weighting_db) {
                *x *= energy(*t);
                if x.is_finite() {
                    any = true;
                    e += *x;
                    e_a += *x * a;
                }
            }
            out.reception_s.push(inst.key.t_s + travel_time_s);
            out.la_db
                .push(if any { db_from_energy(e_a) } else { f64::NAN });
            out.oaspl_db
                .push(if any { db_from_energy(e) } else { f64::NAN });
            out.direction_outside.push(outside);
            out.direction_distance_deg.push(distance);
            out.doppler_factor.push(doppler_factor);
            if options.band_levels {
                out.levels_db.extend(received.iter().map(|&x| {
                    if x.is_finite() && x > 0.0 {
                        db_from_energy(x)
                    } else {
                        f64::NAN
                    }
                }));
            }
        }
        out
    }

    /// Nested dB blend of the emission in plane direction `p` over the key's hemispheres
    /// into `scratch.blended`, each hemisphere's directions filled across conditions
    /// ([`DirectionFill`]); returns the blended `ln D̄`, the largest extrapolated share `e`
    /// of a contributing condition, and the largest remaining extrapolation distance
    /// (degrees).
    fn blend(&self, key_weights: &[(usize, f64)], p: [f64; 2], s: &mut Scratch) -> (f64, f64, f64) {
        s.forget_located();
        self.blend_keeping(key_weights, p, s)
    }

    /// As [`Predictor::blend`], reusing the conditions `s` located since it last forgot
    /// them ([`Predictor::blend_direction_shared`]).
    fn blend_keeping(
        &self,
        key_weights: &[(usize, f64)],
        p: [f64; 2],
        s: &mut Scratch,
    ) -> (f64, f64, f64) {
        if let ConditionSpace::Doc32(d) = &self.space {
            return doc32_blend(d, key_weights, p, s);
        }
        // A blend whose exponent follows the query's place in key space (the ridge rule)
        // takes it from the key weights; the others only clear.
        if s.across.domain().depends_on_query()
            || s.also.iter().any(|b| b.domain().depends_on_query())
        {
            let eps = self.query_wake_angle_deg(key_weights);
            s.across.set_wake_angle(eps);
            s.also.iter_mut().for_each(|b| b.set_wake_angle(eps));
        } else {
            s.across.clear();
            s.also.iter_mut().for_each(LevelBlend::clear);
        }
        let mut ln_d_sum = 0.0;
        let mut ln_w = 0.0;
        let mut distance: f64 = 0.0;
        let mut extrapolated: f64 = 0.0;
        for &(h, wk) in key_weights {
            if wk <= 0.0 {
                continue;
            }
            let (ln_d_h, w_h, d_h, e_h) = self.filled_condition(h, p, s);
            distance = distance.max(d_h);
            extrapolated = extrapolated.max(e_h);
            if w_h > 0.0 {
                ln_d_sum += wk * ln_d_h / w_h;
                ln_w += wk;
            }
            // Across hemispheres: the one blend rule (interpolation::blend), each band's
            // weights renormalised over data.
            s.across
                .add_with(&mut s.also, wk, &s.hemi_db, &mut s.energies);
        }
        s.across.finish_into(&mut s.blended);
        for (b, out) in s.also.iter().zip(s.also_blended.iter_mut()) {
            b.finish_into(out);
        }
        let ln_d = if ln_w > 0.0 { ln_d_sum / ln_w } else { 0.0 };
        (ln_d, extrapolated, distance)
    }

    /// Condition `h`'s emission at plane direction `p`, its directions filled across
    /// conditions ([`DirectionFill`]), into `s.hemi_db`: `(Σ ω ln D, Σ ω` over the weights
    /// that carry `ln D`, remaining extrapolation distance `Σ ω d` in degrees, extrapolated
    /// share `e = Σ ω (1 − b)`).
    fn filled_condition(&self, h: usize, p: [f64; 2], s: &mut Scratch) -> (f64, f64, f64, f64) {
        let own = self.located(h, p, s);
        let d_h = {
            let d = &s.located[own].direction;
            if d.outside { d.distance_deg } else { 0.0 }
        };
        let e_h = 1.0 - DirectionFill::fade(d_h);
        let (ln_d_h, w_h) = self.located_blend(own, s);
        s.hemi_db.copy_from_slice(&s.located[own].levels_db);
        if d_h <= 0.0 || self.fill.of(h).is_empty() {
            return (ln_d_h, w_h, d_h, e_h);
        }
        // The own value there is the projection onto the coverage edge, at q.
        let hemi = &self.hemispheres[h];
        let q = s.located[own]
            .direction
            .weights
            .iter()
            .fold([0.0, 0.0], |acc, &(i, w)| {
                [
                    acc[0] + w * hemi.points[i][0],
                    acc[1] + w * hemi.points[i][1],
                ]
            });
        // The neighbours' fades at p and at q (b_j the smaller): their coverage
        // C = max b_j, and Σ g_j b_j.
        let fill = self.fill.of(h);
        let (mut coverage, mut g_sum) = (0.0f64, 0.0);
        let fade = |w: &DirectionWeights| {
            if w.outside {
                DirectionFill::fade(w.distance_deg)
            } else {
                1.0
            }
        };
        for (k, &(j, g)) in fill.iter().enumerate() {
            let j = j as usize;
            s.fades[k] = 0.0;
            let at_p = self.located(j, p, s);
            let b_p = fade(&s.located[at_p].direction);
            if b_p <= 0.0 {
                continue;
            }
            let at_q = self.located(j, q, s);
            let b = b_p.min(fade(&s.located[at_q].direction));
            s.slots[k] = (at_p, at_q);
            s.fades[k] = b;
            coverage = coverage.max(b);
            g_sum += g * b;
        }
        if coverage <= 0.0 {
            return (ln_d_h, w_h, d_h, e_h);
        }
        let b_h = DirectionFill::fade(d_h);
        let own_weight = b_h + (1.0 - b_h) * (1.0 - coverage);
        s.fill.clear();
        s.fill.add(own_weight, &s.hemi_db);
        let ln_own = if w_h > 0.0 { ln_d_h / w_h } else { 0.0 };
        let (mut ln_sum, mut ln_weight) = (0.0, 0.0);
        if w_h > 0.0 {
            ln_sum += own_weight * ln_own;
            ln_weight += own_weight;
        }
        let mut d_sum = own_weight * d_h;
        let mut extrapolated = own_weight * (1.0 - b_h);
        for (k, &(_, g)) in fill.iter().enumerate() {
            let b = s.fades[k];
            if b <= 0.0 {
                continue;
            }
            let w = (1.0 - b_h) * coverage * g * b / g_sum;
            let (at_p, at_q) = s.slots[k];
            let (ln_p, w_p) = self.located_blend(at_p, s);
            let (ln_q, w_q) = self.located_blend(at_q, s);
            // The neighbour's change from q to p on the own edge value (NaN where a band
            // has no data at either: the term then carries nothing in that band).
            for (((x, &l_p), &l_q), &own_q) in s
                .neighbour_db
                .iter_mut()
                .zip(&s.located[at_p].levels_db)
                .zip(&s.located[at_q].levels_db)
                .zip(&s.hemi_db)
            {
                *x = own_q + (l_p - l_q);
            }
            s.fill.add(w, &s.neighbour_db);
            if w_h > 0.0 && w_p > 0.0 && w_q > 0.0 {
                ln_sum += w * (ln_own + ln_p / w_p - ln_q / w_q);
                ln_weight += w;
            }
            let d_j = |l: &DirectionWeights| if l.outside { l.distance_deg } else { 0.0 };
            d_sum += w * d_j(&s.located[at_p].direction).max(d_j(&s.located[at_q].direction));
            extrapolated += w * (1.0 - b);
        }
        s.fill.finish_into(&mut s.hemi_db);
        (ln_sum, ln_weight, d_sum, extrapolated)
    }

    /// The entry of `s.located` of condition `c` at plane point `p`, located now if this
    /// blend has not located it yet.
    fn located(&self, c: usize, p: [f64; 2], s: &mut Scratch) -> usize {
        let point = [p[0].to_bits(), p[1].to_bits()];
        if let Some(i) = s.located[..s.located_len]
            .iter()
            .position(|l| l.condition == c && l.point == point)
        {
            return i;
        }
        if s.located_len == s.located.len() {
            s.located.push(Located::default());
        }
        let i = s.located_len;
        s.located_len += 1;
        let l = &mut s.located[i];
        l.condition = c;
        l.point = point;
        l.blended = false;
        self.hemispheres[c].index.locate_into(p, &mut l.direction);
        i
    }

    /// The own blend of entry `i` of `s.located` (computed once), `(Σ v ln D_s, Σ v)`.
    fn located_blend(&self, i: usize, s: &mut Scratch) -> (f64, f64) {
        let n = self.bands.len();
        let l = &mut s.located[i];
        if !l.blended {
            l.levels_db.resize(n, 0.0);
            l.ln_d = self.own_condition(l.condition, &l.direction, &mut s.within, &mut l.levels_db);
            l.blended = true;
        }
        l.ln_d
    }

    /// Condition `h`'s own blend over its samples with the located direction weights
    /// `direction` (the one blend rule, each band renormalised over the samples with data)
    /// into `out`: `(Σ v ln D_s, Σ v)`.
    fn own_condition(
        &self,
        h: usize,
        direction: &DirectionWeights,
        within: &mut LevelBlend<f64>,
        out: &mut [f64],
    ) -> (f64, f64) {
        let n = self.bands.len();
        let hemi = &self.hemispheres[h];
        within.clear();
        let mut ln_d = 0.0;
        let mut w_sum = 0.0;
        for &(i, w) in &direction.weights {
            within.add(w, &hemi.levels_db[i * n..(i + 1) * n]);
            ln_d += w * hemi.ln_doppler[i];
            w_sum += w;
        }
        within.finish_into(out);
        (ln_d, w_sum)
    }
}

/// The Doc 32 emission in plane direction `p` (directivity plane of the hemisphere frame)
/// for condition weights `key_weights` into `s.blended`: each hemisphere's gap-filled grid
/// read bilinearly in energy at the direction's `(φ, θ)` (Eq. 13-15), brought to 1 m, then
/// blended across conditions in energy with the weights (Eq. 8). Returns `ln D̄ = 0` (the
/// hemispheres carry no Doppler shift), the share of the weight whose hemisphere does not
/// cover the direction with measured bins (filled or clamped onto the grid's edge), and 0 for
/// the remaining distance.
fn doc32_blend(
    d: &Doc32Emission,
    key_weights: &[(usize, f64)],
    p: [f64; 2],
    s: &mut Scratch,
) -> (f64, f64, f64) {
    let u = Directivity::from_plane_point(p[0], p[1]).unit_vector_body();
    let (phi, theta) = hemisphere_angles([u.x, u.y, u.z]);
    s.across.clear();
    let (mut uncovered, mut total) = (0.0, 0.0);
    for &(c, w) in key_weights {
        if w <= 0.0 {
            continue;
        }
        if !d.grids[c].lookup_energy(phi, theta, &mut s.hemi_db) {
            uncovered += w;
        }
        total += w;
        for (e, &f) in s.hemi_db.iter_mut().zip(&d.to_one_metre_energy[c]) {
            *e *= f;
        }
        s.across.add_energies(w, &s.hemi_db);
    }
    s.across.finish_into(&mut s.blended);
    let extrapolated = if total > 0.0 { uncovered / total } else { 0.0 };
    (0.0, extrapolated, 0.0)
}

/// The effect list a predictor of `db` applies: the one given, checked against the
/// database's, or rebuilt from the built-in catalog.
fn resolve_effects(
    db: &Database,
    effects: Option<&EffectList>,
) -> Result<EffectList, FootprintError> {
    Ok(match effects {
        Some(list) => {
            list.check_against(&db.effects)?;
            list.clone()
        }
        None => Registry::builtin().effects_for(&db.effects)?,
    })
}

/// The A-weighting of each band of `bands` as an energy factor `10^{A_b/10}`.
fn a_weighting_energy(bands: &BandGrid) -> Vec<f64> {
    band_a_weighting_db(bands)
        .iter()
        .map(|&a| energy_from_db(a))
        .collect()
}

/// Checks the inputs of a prediction (mass, states, receivers); crate-internal.
pub(crate) fn check_inputs(
    states: &[FlightState],
    mass_kg: f64,
    receivers: &[Receiver],
) -> Result<(), FootprintError> {
    if !(mass_kg.is_finite() && mass_kg > 0.0) {
        return Err(FootprintError::Input(format!(
            "mass {mass_kg} kg: expected a positive finite number"
        )));
    }
    for (i, s) in states.iter().enumerate() {
        let finite = s.t_s.is_finite()
            && s.position_m.iter().all(|x| x.is_finite())
            && s.velocity_m_s.iter().all(|x| x.is_finite())
            && s.acceleration_m_s2.iter().all(|x| x.is_finite());
        if !finite {
            return Err(FootprintError::Input(format!(
                "emission instant {i}: non-finite flight state"
            )));
        }
    }
    for (i, r) in receivers.iter().enumerate() {
        let ok = r.position_m.iter().all(|x| x.is_finite())
            && r.height_m.is_finite()
            && r.height_m >= 0.0
            && r.flow_resistivity_kpa_s_m2 > 0.0
            && !r.flow_resistivity_kpa_s_m2.is_nan();
        if !ok {
            return Err(FootprintError::Input(format!(
                "receiver {i}: position, height >= 0 and flow resistivity > 0 must be finite numbers"
            )));
        }
    }
    Ok(())
}
