//! The fast carpet kernel: per emission instant, everything that does not depend on the
//! observer is tabulated once; per path only two table look-ups and a dot product remain.
//!
//! For effect lists the tabulated kernel carries (each effect declares it,
//! [`crate::effects::PathTabulation`]: straight rays, flat ground per receiver class) the received A-weighted energy of instant `i` at receiver
//! `x_r` factorises into a function of the launch direction and a function of the distance
//! (THEORY.md section 8 §6):
//!
//! ```text
//! E_b(i, x_r) = G_{i,b}(p) · T_{i,c,b}(r),    LA = 10 lg Σ_b A_b E_b,   t_r = τ_i + r / c_{i,c}
//! ```
//!
//! - `G_{i,b}(p)`: the emission of instant `i` in directivity-plane direction
//!   `p = (θ3 cos φ3, θ3 sin φ3)` of the instant's body frame: the key blend of the
//!   instant's conditions (the predictor's own nested dB rule), re-mapped by the Doppler
//!   ratio `D(e)/D̄` where `D(e) = 1/(1 − v_i·e/c)` is fixed by the direction `e` for a
//!   straight ray, in energy units. Tabulated on a regular grid of spacing
//!   [`DEFAULT_GRID_STEP_DEG`] over the bounding box of the directions under which the
//!   instant sees the receivers, bilinear between nodes. Each node also carries the
//!   extrapolated share `e` of its value and the remaining extrapolation distance (the
//!   predictor's direction fill across conditions); a path is flagged outside the coverage
//!   when its bilinear `e` exceeds ½ and takes the distance of its nearest node.
//! - `T_{i,c,b}(r)`: spherical spreading `r⁻²`, the absorption `10^{−ᾱ_b r/10}` with the
//!   mean coefficients of the instant's source height and the class's receiver height,
//!   and the ground effect of the class (the ground table of [`super::tabulated`]) at the
//!   horizontal distance `√(r² − Δz²)`, in energy units: a 1-D table in `r` per receiver
//!   class `c` (ground, receiver height, ground elevation), with nodes at the `f32`
//!   numbers whose mantissa ends in [`23 - DISTANCE_TABLE_BITS`] zero bits (a
//!   logarithmically spaced lattice with `2^7 = 128` nodes per octave, cell widths
//!   0.4-0.8 % of `r`), linear between nodes; the index is the bit pattern of `r as f32`.
//!   `c_{i,c}` is the speed of sound at the mean path height, as [`super::tabulated`].
//!
//! Storage is `f32` (measured error in THEORY.md section 8 §6); the band loops run over
//! whole groups of eight bands (records padded with zeros) and paths go in batches of
//! eight (geometry first, then the look-ups), THEORY.md section 8 §4. Loop order: all instants'
//! tables are built first (in parallel over instants), then receivers in chunks of
//! [`RECEIVER_CHUNK`] in parallel, each chunk running instant by instant over its
//! receivers (the instant's tables stay in cache) into a chunk-local history; each
//! receiver's metrics come from its own history in instant order
//! ([`super::metrics::receiver_metrics_from_energies`]). Every value is a function of its
//! path alone, so the result is bit-identical for any thread count.
//!
//! Outside that scope — an effect list with other effects (`wind-refraction` bends the
//! rays and depends on azimuth, `transient-wake` is key-only but is not in the fast list),
//! more than [`MAX_CARPET_CLASSES`] receiver classes, or [`CarpetOptions::exact`] — the
//! carpet falls back to the exact per-path [`Predictor`] and reports
//! [`Kernel::Exact`].
//!
//! ```no_run
//! use hemiprint::database::read_database;
//! use hemiprint::effects::KeyContext;
//! use hemiprint::flight::Procedure;
//! use hemiprint::footprint::{CarpetOptions, predict_carpet};
//! use hemiprint::footprint::{Predictor, Receiver};
//! let db = read_database(std::path::Path::new("database/default.hemi")).unwrap();
//! let predictor = Predictor::new(&db).unwrap();
//! let p = Procedure::from_file(std::path::Path::new("examples/approach_6deg_decel.toml")).unwrap();
//! let trajectory = p.trajectory().unwrap();
//! let context = KeyContext { helicopter: &db.helicopter, mass_kg: p.mass_kg,
//!                            atmosphere: &p.atmosphere, wind: &p.wind };
//! let keyed = predictor.effects().derive_keys(&context, &trajectory,
//!                                             &trajectory.emission_times(p.emission_step_s));
//! let receivers: Vec<Receiver> = p.carpet.receivers().iter().map(Receiver::from_microphone).collect();
//! let carpet = predict_carpet(&predictor, &keyed, p.mass_kg, &p.atmosphere, &p.wind,
//!                             &receivers, &CarpetOptions::default(), &|_| {}).unwrap();
//! println!("max SEL {:.1}", carpet.points.iter().map(|q| q.metrics.sel_db).fold(f64::NAN, f64::max));
//! ```
//!
//! References: THEORY.md section 8; ISO 9613-1:1993 (absorption), ISO 9613-2:1996 Eq. 7
//! (spreading), Morse & Ingard 1968 Eq. 11.2.6 (Doppler factor).

use super::FootprintError;
use super::epnl::epnl_from_history;
use super::metrics::{
    EnergyHistory, ReceiverMetrics, increasing_samples, receiver_metrics,
    receiver_metrics_from_energies,
};
use super::predictor::{InstantKey, PredictOptions, Predictor, Receiver, check_inputs};
use super::tabulated::FastTerms;
use crate::acoustics::doppler::doppler_frequency_factor;
use crate::acoustics::doppler::{
    RemapGrid, RemapScratch, RemapScratchF32, remap_energies_f32_into, remap_energies_into,
    two_tap_remap_f32,
};
use crate::acoustics::levels::db_from_energy;
use crate::acoustics::levels::{energies_from_db_f32, energy_from_db_exp as energy};
use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::effects::KeyedInstant;
use crate::geometry::frames::Directivity;
use crate::interpolation::blend::LevelBlend;
use nalgebra::{Matrix3, Vector3};
use rayon::prelude::*;

/// Node spacing of the emission grid in the directivity plane, deg (accuracy measured in
/// `tests/footprint/carpet.rs`, stated in THEORY.md section 8 §6).
pub const DEFAULT_GRID_STEP_DEG: f64 = 2.0;

/// Mantissa bits of `r as f32` that index the distance table: `2^bits` nodes per octave.
pub const DISTANCE_TABLE_BITS: u32 = 7;

/// Receiver classes (ground, receiver height, ground elevation) beyond this many fall back
/// to the exact predictor (one distance table per class and instant).
pub const MAX_CARPET_CLASSES: usize = 8;

/// Most bands the tabulated kernel takes (more fall back to the exact predictor).
pub const MAX_BANDS: usize = 64;

/// Receivers per parallel work item (at least).
pub const RECEIVER_CHUNK: usize = 256;

/// Receivers per parallel work item at most: a chunk's history of one instant block
/// (16-byte slots, [`INSTANT_BLOCK`] per receiver: 256 KiB) stays in the core's cache
/// with the instant's tables.
const MAX_RECEIVER_CHUNK: usize = 1024;

/// Margin of the emission grid around the directions it must cover, cells.
const GRID_MARGIN_CELLS: f64 = 2.0;

/// Largest angle between two boundary samples when the grid's extent is traced, rad.
const TRACE_STEP_RAD: f64 = 0.01;

/// Options of [`predict_carpet`].
#[derive(Debug, Clone, PartialEq)]
pub struct CarpetOptions {
    /// Node spacing of the emission grid, deg.
    pub grid_step_deg: f64,
    /// Use the exact per-path predictor (`hemiprint footprint --exact`).
    pub exact: bool,
    /// Keep each point's LA(t) at its reception times ([`CarpetPoint::reception_s`],
    /// [`CarpetPoint::la_db`]).
    pub time_histories: bool,
    /// Keep each point's received band levels at its LAmax instant
    /// ([`CarpetPoint::spectrum_db`]).
    pub spectra: bool,
    /// Compute EPNL with the EPNL bands at these positions of the band grid
    /// ([`super::epnl::epnl_band_positions`]); `None`: no EPNL.
    pub epnl_positions: Option<Vec<usize>>,
}

impl Default for CarpetOptions {
    fn default() -> Self {
        CarpetOptions {
            grid_step_deg: DEFAULT_GRID_STEP_DEG,
            exact: false,
            time_histories: false,
            spectra: false,
            epnl_positions: None,
        }
    }
}

/// Which kernel computed a carpet.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kernel {
    /// The tabulated kernel (module documentation).
    Tabulated,
    /// The exact per-path [`Predictor`].
    Exact,
}

/// What one carpet point receives.
#[derive(Debug, Clone, PartialEq)]
pub struct CarpetPoint {
    /// The point's metrics (EPNL NaN unless requested).
    pub metrics: ReceiverMetrics,
    /// Reception times of LA(t), strictly increasing, s (empty unless
    /// [`CarpetOptions::time_histories`]).
    pub reception_s: Vec<f64>,
    /// LA(t) at those times, dB(A) (NaN: no band with data).
    pub la_db: Vec<f64>,
    /// Received band levels at the LAmax instant, dB (empty unless
    /// [`CarpetOptions::spectra`]; NaN: no data in that band).
    pub spectrum_db: Vec<f64>,
}

/// A carpet prediction.
#[derive(Debug, Clone, PartialEq)]
pub struct CarpetPrediction {
    /// The kernel that computed it.
    pub kernel: Kernel,
    /// Bands of [`CarpetPoint::spectrum_db`].
    pub band_count: usize,
    /// The emission instants' keys.
    pub instants: Vec<InstantKey>,
    /// One per receiver, in input order.
    pub points: Vec<CarpetPoint>,
}

mod paths;
mod tables;

use paths::*;
use tables::*;

/// Predicts a carpet (module documentation): every receiver's metrics and, on request, its
/// LA(t), its band spectrum at LAmax and its EPNL. `progress` is called with the number of
/// receivers finished, chunk by chunk.
#[allow(clippy::too_many_arguments)]
pub fn predict_carpet(
    predictor: &Predictor,
    keyed: &[KeyedInstant],
    mass_kg: f64,
    atmosphere: &Atmosphere,
    wind: &Wind,
    receivers: &[Receiver],
    options: &CarpetOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<CarpetPrediction, FootprintError> {
    let states: Vec<_> = keyed.iter().map(|k| k.state).collect();
    check_inputs(&states, mass_kg, receivers)?;
    if !(options.grid_step_deg.is_finite() && options.grid_step_deg > 0.0) {
        return Err(FootprintError::Input(format!(
            "emission grid step {} deg: expected a positive number",
            options.grid_step_deg
        )));
    }
    let n = predictor.bands().len();
    let classes = receiver_classes(receivers);
    let bbox = bounding_box(receivers);
    let terms = if options.exact
        || classes.len() > MAX_CARPET_CLASSES
        || receivers.is_empty()
        || n > MAX_BANDS
    {
        None
    } else {
        let ground_classes: Vec<(f64, f64)> = classes.iter().map(|c| (c.0, c.1)).collect();
        let (range, height_sums) = ground_table_range(&states, &bbox, &classes);
        FastTerms::with_height_band(
            predictor.effects(),
            predictor.bands(),
            atmosphere,
            &ground_classes,
            Some(range),
            height_sums,
        )
    };
    let Some(terms) = terms else {
        return exact_carpet(
            predictor, keyed, mass_kg, atmosphere, wind, receivers, options, progress,
        );
    };
    let keys = predictor.locate_keys(keyed);
    let source = predictor.source_correction(mass_kg, atmosphere, wind)?;
    let step = options.grid_step_deg;
    let lattices: Vec<(LatticeBox, f64)> = states
        .par_iter()
        .map(|s| instant_lattice(s, &predictor.emission_rotation(s), &bbox, step))
        .collect();
    // Each condition's lattice grid over the union of the boxes of the instants it feeds.
    let mut needed: Vec<Option<LatticeBox>> = vec![None; predictor.condition_count()];
    let mut all: Option<LatticeBox> = None;
    for (key, &(l, _)) in keys.iter().zip(&lattices) {
        all = Some(all.map_or(l, |b| b.union(l)));
        for &(c, w) in &key.weights {
            if w > 0.0
                && let Some(slot) = needed.get_mut(c)
            {
                *slot = Some(slot.map_or(l, |b| b.union(l)));
            }
        }
    }
    let condition_grids: Vec<Option<ConditionGrid>> = needed
        .par_iter()
        .enumerate()
        .map(|(c, l)| l.map(|l| ConditionGrid::build(predictor, c, l, step)))
        .collect();
    let directions = LatticeDirections::new(
        all.unwrap_or(LatticeBox {
            i0: 0,
            j0: 0,
            ni: 2,
            nj: 2,
        }),
        step,
    );
    let build = |i: usize, recycle: Option<InstantTables>| {
        instant_tables(
            predictor,
            &terms,
            atmosphere,
            &keys[i],
            (&keyed[i], &source),
            &classes,
            &bbox,
            lattices[i],
            &condition_grids,
            &directions,
            step,
            recycle,
        )
    };
    let mut a_weighting: Vec<f32> = predictor
        .a_weighting_energy()
        .iter()
        .map(|&a| a as f32)
        .collect();
    a_weighting.resize(padded_bands(n), 0.0);
    let m = keys.len();
    let order = spatial_order(receivers, &bbox);
    let class_of: Vec<usize> = receivers
        .iter()
        .map(|r| {
            let k = class_key(r);
            classes.iter().position(|&x| x == k).unwrap_or(0)
        })
        .collect();
    let mut points: Vec<Option<CarpetPoint>> = vec![None; receivers.len()];
    // Receivers in super-chunks whose histories fit the memory budget; per super-chunk the
    // instants in blocks: the block's tables are built (in parallel over its instants),
    // then every receiver chunk runs the block instant by instant over its receivers, so
    // one instant's tables serve a whole chunk from cache.
    // EPNL keeps every path's band energies too (n floats beside the 4-float slot).
    let epnl = options.epnl_positions.is_some();
    let slot_floats = if epnl { 4 + n } else { 4 };
    let super_chunk = (HISTORY_BUDGET_SLOTS * 4 / (m.max(1) * slot_floats)).max(RECEIVER_CHUNK);
    let threads = rayon::current_num_threads().max(1);
    for group in order.chunks(super_chunk) {
        let count = group.len();
        let chunk = (count / (4 * threads)).clamp(RECEIVER_CHUNK.min(count), MAX_RECEIVER_CHUNK);
        // The group's receivers in its (spatial) order, read sequentially by the chunks.
        let positions: Vec<[f64; 3]> = group.iter().map(|&r| receivers[r].position_m).collect();
        let group_class: Vec<usize> = group.iter().map(|&r| class_of[r]).collect();
        // History by instant block: `[block][receiver][instant within the block]`, so that
        // a block's writes stay within one contiguous stretch per receiver chunk.
        let blocks = m.div_ceil(INSTANT_BLOCK).max(1);
        let per_block = count * INSTANT_BLOCK;
        // Zeroed words (a fresh zeroed allocation: its pages are first touched by the
        // parallel writers, not by a serial fill).
        let mut history = vec![[0.0f32; 4]; blocks * per_block];
        // Per receiver: the A-weighted energy of the largest instant so far and its bands.
        let stride = n + 1;
        let keep_bands = options.spectra || epnl;
        let mut running = if keep_bands {
            vec![f32::NEG_INFINITY; count * stride]
        } else {
            Vec::new()
        };
        // With EPNL, every path's band energies by instant block, `[block][receiver]
        // [instant within the block][band]`; otherwise one unused float per receiver chunk.
        let chunks = count.div_ceil(chunk);
        let (band_block, band_chunk) = if epnl {
            (per_block * n, chunk * INSTANT_BLOCK * n)
        } else {
            (chunks, 1)
        };
        let mut band_history = vec![0.0f32; blocks * band_block];
        // One block's tables, rebuilt in place block after block.
        let mut pool: Vec<Option<InstantTables>> = (0..INSTANT_BLOCK).map(|_| None).collect();
        for (block, (block_history, block_bands)) in history
            .chunks_mut(per_block)
            .zip(band_history.chunks_mut(band_block))
            .enumerate()
        {
            let first = block * INSTANT_BLOCK;
            let last = (first + INSTANT_BLOCK).min(m);
            pool[..last - first]
                .par_iter_mut()
                .enumerate()
                .for_each(|(t, slot)| *slot = Some(build(first + t, slot.take())));
            let tables: Vec<&InstantTables> = pool[..last - first].iter().flatten().collect();
            let run = |(k0, (h, spec, eb)): (usize, ChunkViews)| {
                let mut bands = vec![0.0f32; padded_bands(n)];
                for (ti, tab) in tables.iter().enumerate() {
                    if !keep_bands {
                        // Receivers in batches: first every path's geometry, then every
                        // path's look-ups, so that the independent chains of a batch
                        // overlap instead of running one path's latency after another's.
                        let receivers_here = h.len() / INSTANT_BLOCK;
                        let mut start = 0;
                        while start < receivers_here {
                            let end = (start + PATH_BATCH).min(receivers_here);
                            let mut lookups = [PathLookup::default(); PATH_BATCH];
                            for (l, kk) in lookups.iter_mut().zip(start..end) {
                                let at = k0 * chunk + kk;
                                *l = path_lookup(tab, group_class[at], &positions[at]);
                            }
                            for (l, kk) in lookups.iter().zip(start..end) {
                                let at = k0 * chunk + kk;
                                h[kk * INSTANT_BLOCK + ti] =
                                    path_energies(tab, group_class[at], l, &a_weighting, None)
                                        .words();
                            }
                            start = end;
                        }
                        continue;
                    }
                    for (kk, slots) in h.chunks_exact_mut(INSTANT_BLOCK).enumerate() {
                        let at = k0 * chunk + kk;
                        let (position, class) = (&positions[at], group_class[at]);
                        bands.iter_mut().for_each(|b| *b = 0.0);
                        let slot =
                            path_sample(tab, class, position, &a_weighting, Some(&mut bands));
                        let best = &mut spec[kk * stride..(kk + 1) * stride];
                        if slot.la_energy > best[0] {
                            best[0] = slot.la_energy;
                            best[1..].copy_from_slice(&bands[..n]);
                        }
                        if epnl {
                            let at = (kk * INSTANT_BLOCK + ti) * n;
                            eb[at..at + n].copy_from_slice(&bands[..n]);
                        }
                        slots[ti] = slot.words();
                    }
                }
            };
            if keep_bands {
                block_history
                    .par_chunks_mut(chunk * INSTANT_BLOCK)
                    .zip(running.par_chunks_mut(chunk * stride))
                    .zip(block_bands.par_chunks_mut(band_chunk))
                    .enumerate()
                    .for_each(|(k0, ((h, spec), eb))| run((k0, (h, spec, eb))));
            } else {
                block_history
                    .par_chunks_mut(chunk * INSTANT_BLOCK)
                    .enumerate()
                    .for_each(|(k0, h)| run((k0, (h, &mut [], &mut []))));
            }
        }
        let history = &history;
        let band_history = &band_history;
        let done: Vec<CarpetPoint> = (0..count)
            .into_par_iter()
            .map_init(PointScratch::default, |scratch, k| {
                scratch.slots.clear();
                scratch.slots.extend((0..m).map(|i| {
                    let (block, ti) = (i / INSTANT_BLOCK, i % INSTANT_BLOCK);
                    Slot::from_words(history[block * per_block + k * INSTANT_BLOCK + ti])
                }));
                if epnl {
                    scratch.bands.clear();
                    for i in 0..m {
                        let (block, ti) = (i / INSTANT_BLOCK, i % INSTANT_BLOCK);
                        let at = block * band_block + (k * INSTANT_BLOCK + ti) * n;
                        scratch.bands.extend_from_slice(&band_history[at..at + n]);
                    }
                }
                let point = carpet_point(
                    &keys,
                    scratch,
                    options,
                    n,
                    running.get(k * stride..(k + 1) * stride),
                );
                progress(1);
                point
            })
            .collect();
        for (&r, point) in group.iter().zip(done) {
            points[r] = Some(point);
        }
    }
    let points: Vec<CarpetPoint> = points.into_iter().flatten().collect();
    Ok(CarpetPrediction {
        kernel: Kernel::Tabulated,
        band_count: n,
        instants: keys,
        points,
    })
}

/// One receiver chunk's share of a block: its slots, its running loudest spectra, and (with
/// EPNL) its band energies.
type ChunkViews<'a> = (&'a mut [[f32; 4]], &'a mut [f32], &'a mut [f32]);

/// Paths a super-chunk's history holds at most (16 bytes each: 256 MiB).
const HISTORY_BUDGET_SLOTS: usize = 1 << 24;

/// Paths whose geometry is computed before their look-ups (software pipelining).
const PATH_BATCH: usize = 8;

/// Emission instants whose tables are built and used together.
const INSTANT_BLOCK: usize = 16;

/// Buffers of [`carpet_point`], reused from receiver to receiver.
#[derive(Default)]
struct PointScratch {
    /// The receiver's history in instant order (the input).
    slots: Vec<Slot>,
    reception_s: Vec<f64>,
    la: Vec<f64>,
    oa: Vec<f64>,
    outside: Vec<bool>,
    dist: Vec<f64>,
    /// With EPNL: the receiver's band energies, instant-major (the input).
    bands: Vec<f32>,
}

/// A receiver's point from its history (`spectrum`: `[LA energy, bands...]` of its loudest
/// instant, when kept).
fn carpet_point(
    keys: &[InstantKey],
    scratch: &mut PointScratch,
    options: &CarpetOptions,
    n: usize,
    spectrum: Option<&[f32]>,
) -> CarpetPoint {
    let PointScratch {
        slots: h,
        reception_s,
        la,
        oa,
        outside,
        dist,
        bands,
    } = scratch;
    let f = |x: f32| x as f64;
    reception_s.clear();
    reception_s.extend(
        keys.iter()
            .zip(h.iter())
            .map(|(k, s)| k.t_s + s.travel_s as f64),
    );
    la.clear();
    la.extend(h.iter().map(|s| f(s.la_energy)));
    oa.clear();
    oa.extend(h.iter().map(|s| f(s.oaspl_energy)));
    outside.clear();
    dist.clear();
    for s in h.iter() {
        let (o, d) = coverage_of(s.coverage);
        outside.push(o);
        dist.push(d);
    }
    let (reception_s, la) = (&reception_s[..], &la[..]);
    let history = EnergyHistory {
        reception_s,
        la_energy: la,
        oaspl_energy: oa,
        direction_outside: outside,
        direction_distance_deg: dist,
    };
    let mut metrics = receiver_metrics_from_energies(keys, &history);
    if let Some(pos) = &options.epnl_positions {
        // EPNL from the tabulated band history (ICAO Annex 16 App. 2, resampled at 0.5 s).
        let keep = increasing_samples(reception_s);
        let t: Vec<f64> = keep.iter().map(|&i| reception_s[i]).collect();
        let levels: Vec<f64> = keep
            .iter()
            .flat_map(|&i| bands[i * n..(i + 1) * n].iter().map(|&x| band_db(x)))
            .collect();
        if let Some(e) = epnl_from_history(&t, &levels, n, pos) {
            metrics.epnl_db = e.epnl_db;
        }
    }
    let (times, la_db) = if options.time_histories {
        let keep = increasing_samples(reception_s);
        (
            keep.iter().map(|&i| reception_s[i]).collect(),
            keep.iter()
                .map(|&i| {
                    if la[i].is_nan() {
                        f64::NAN
                    } else {
                        db_from_energy(la[i])
                    }
                })
                .collect(),
        )
    } else {
        (Vec::new(), Vec::new())
    };
    let spectrum_db = match spectrum {
        Some(s) if options.spectra && s[0].is_finite() => {
            s[1..].iter().map(|&x| band_db(x)).collect()
        }
        _ if options.spectra => vec![f64::NAN; n],
        _ => Vec::new(),
    };
    CarpetPoint {
        metrics,
        reception_s: times,
        la_db,
        spectrum_db,
    }
}

/// Receiver indices in Z-order (Morton order of their positions quantised on a 2^16 grid
/// over the box), ties by index: consecutive receivers are close on the ground, so a chunk
/// of them sees each instant under a compact set of directions and distances (the tables'
/// cache lines are reused). Deterministic; the results do not depend on it.
fn spatial_order(receivers: &[Receiver], bbox: &[[f64; 2]; 3]) -> Vec<usize> {
    let quantise = |x: f64, axis: &[f64; 2]| -> u32 {
        let span = axis[1] - axis[0];
        if span > 0.0 && x.is_finite() {
            (((x - axis[0]) / span) * 65535.0).clamp(0.0, 65535.0) as u32
        } else {
            0
        }
    };
    let spread = |mut v: u32| -> u64 {
        // Bits of v in the even positions.
        let mut out = 0u64;
        for bit in 0..16 {
            out |= u64::from(v & 1) << (2 * bit);
            v >>= 1;
        }
        out
    };
    let mut keyed: Vec<(u64, usize)> = receivers
        .iter()
        .enumerate()
        .map(|(i, r)| {
            let x = quantise(r.position_m[0], &bbox[0]);
            let y = quantise(r.position_m[1], &bbox[1]);
            (spread(x) | (spread(y) << 1), i)
        })
        .collect();
    keyed.sort_unstable();
    keyed.into_iter().map(|(_, i)| i).collect()
}

/// Band energy to level; nothing received is no data (NaN), as the exact predictor has it.
fn band_db(x: f32) -> f64 {
    if x > 0.0 {
        db_from_energy(x as f64)
    } else {
        f64::NAN
    }
}

/// `((R2 min, R2 max), min cos θ)` and `(h_s + h_r)` range of [`ground_table_range`].
type GroundRange = (((f64, f64), f64), Option<(f64, f64)>);

/// Image-path lengths and incidence cosines the carpet's paths can take, for the ground
/// table (as the predictor bounds them from the receivers' box), and the range of their
/// height sums `h_s + h_r` (the band of the table that is computed).
fn ground_table_range(
    states: &[crate::flight::state::FlightState],
    bbox: &[[f64; 2]; 3],
    classes: &[(f64, f64, f64)],
) -> GroundRange {
    let (mut g0, mut g1, mut h0, mut h1) = (
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    );
    for c in classes {
        g0 = g0.min(c.2);
        g1 = g1.max(c.2);
        h0 = h0.min(c.1);
        h1 = h1.max(c.1);
    }
    let range = super::tabulated::image_path_range(
        states.iter().map(|s| s.position_m),
        (bbox[0][0], bbox[0][1]),
        (bbox[1][0], bbox[1][1]),
        (g0, g1),
        (h0, h1),
    );
    // Height sums h_s + h_r of the paths (as image_path_range bounds them).
    let (mut lo, mut hi) = (f64::INFINITY, f64::NEG_INFINITY);
    for s in states {
        lo = lo.min((s.position_m.z - g1).max(0.0) + h0);
        hi = hi.max((s.position_m.z - g0).max(0.0) + h1);
    }
    (range, (lo.is_finite() && hi >= lo).then_some((lo, hi)))
}

/// The carpet through the exact per-path predictor (the ground tabulated as in the job).
#[allow(clippy::too_many_arguments)]
fn exact_carpet(
    predictor: &Predictor,
    keyed: &[KeyedInstant],
    mass_kg: f64,
    atmosphere: &Atmosphere,
    wind: &Wind,
    receivers: &[Receiver],
    options: &CarpetOptions,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<CarpetPrediction, FootprintError> {
    let n = predictor.bands().len();
    let predict = PredictOptions {
        band_levels: options.spectra || options.epnl_positions.is_some(),
        tabulated_ground: true,
    };
    let keys = predictor.locate_keys(keyed);
    let mut instants = Vec::new();
    let points = predictor.predict_map_keyed(
        keyed,
        mass_kg,
        atmosphere,
        wind,
        receivers,
        &predict,
        &mut instants,
        |_, p| {
            let mut metrics = receiver_metrics(&keys, &p);
            let keep = increasing_samples(&p.reception_s);
            if let Some(pos) = &options.epnl_positions {
                let t: Vec<f64> = keep.iter().map(|&i| p.reception_s[i]).collect();
                let mut levels = Vec::with_capacity(keep.len() * n);
                for &i in &keep {
                    levels.extend_from_slice(&p.levels_db[i * n..(i + 1) * n]);
                }
                if let Some(e) = epnl_from_history(&t, &levels, n, pos) {
                    metrics.epnl_db = e.epnl_db;
                }
            }
            let (reception_s, la_db) = if options.time_histories {
                (
                    keep.iter().map(|&i| p.reception_s[i]).collect(),
                    keep.iter().map(|&i| p.la_db[i]).collect(),
                )
            } else {
                (Vec::new(), Vec::new())
            };
            let spectrum_db = if options.spectra {
                p.reception_s
                    .iter()
                    .position(|&t| t == metrics.t_lamax_s)
                    .map_or_else(
                        || vec![f64::NAN; n],
                        |i| p.levels_db[i * n..(i + 1) * n].to_vec(),
                    )
            } else {
                Vec::new()
            };
            progress(1);
            CarpetPoint {
                metrics,
                reception_s,
                la_db,
                spectrum_db,
            }
        },
    )?;
    Ok(CarpetPrediction {
        kernel: Kernel::Exact,
        band_count: n,
        instants,
        points,
    })
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::acoustics::bands::BandGrid;

    #[test]
    fn polynomial_acos_is_within_2e_8_rad_of_the_library() {
        for k in 0..=20_000 {
            let x = -1.0 + k as f64 / 10_000.0;
            let err = (acos_rad(x) - x.acos()).abs();
            assert!(err < 2.5e-8, "acos({x}): error {err:e} rad");
        }
        assert_eq!(acos_rad(2.0), acos_rad(1.0));
        assert!(acos_rad(1.0).abs() < 1e-15);
        assert!((acos_rad(-1.0) - std::f64::consts::PI).abs() < 1e-7);
    }

    /// The branch-free node emission equals the general re-mapping of the blend (up to
    /// `f32`) for shifts within a band of no shift on either side, and declines the rest.
    #[test]
    fn fast_node_equals_the_general_remap_of_the_blend() {
        let bands = BandGrid::standard_50_to_10k();
        let grid = RemapGrid::new(&bands);
        let n = bands.len();
        let a: Vec<f32> = (0..n)
            .map(|b| (80.0 + 12.0 * ((b as f64) * 0.7).sin() - 0.4 * b as f64) as f32)
            .collect();
        let c: Vec<f32> = (0..n)
            .map(|b| (70.0 + 5.0 * ((b as f64) * 1.3).cos() + 0.9 * b as f64) as f32)
            .collect();
        let (wa, wc) = (0.3f64, 0.7f64);
        let blend: Vec<f64> = (0..n)
            .map(|b| (wa * a[b] as f64 + wc * c[b] as f64) / (wa + wc))
            .collect();
        let mut node = FastNode::new(&grid, n, crate::interpolation::BlendDomain::Decibel);
        let mut general = RemapScratch::default();
        for factor in [0.8, 0.95, 1.0, 1.0001, 1.07, 1.25] {
            let mut fast = vec![0.0f32; n];
            let conditions = [(&a[..], wa as f32), (&c[..], wc as f32)];
            assert!(node.emission(conditions.into_iter(), factor, &mut fast));
            let mut want = vec![0.0; n];
            remap_energies_into(&blend, &grid, factor, &mut general, &mut want);
            for b in 0..n {
                assert!(
                    ((fast[b] as f64) / want[b] - 1.0).abs() < 2e-5,
                    "factor {factor} band {b}: {} vs {}",
                    fast[b],
                    want[b]
                );
            }
        }
        // Missing bands: in one condition only (the other's level alone), in both (no
        // data, re-mapped by the missing-data rule), at the edge.
        let mut a_missing = a.clone();
        let mut c_missing = c.clone();
        for b in [0, 5, 6, 7, 12] {
            a_missing[b] = f32::NAN;
        }
        for b in [0, 6, 7, 13] {
            c_missing[b] = f32::NAN;
        }
        let blend: Vec<f64> = (0..n)
            .map(|b| {
                let (mut sw, mut swl) = (0.0, 0.0);
                for (l, w) in [(a_missing[b], wa), (c_missing[b], wc)] {
                    if l.is_finite() {
                        sw += w;
                        swl += w * l as f64;
                    }
                }
                if sw > 0.0 { swl / sw } else { f64::NAN }
            })
            .collect();
        for factor in [0.8, 0.95, 1.0, 1.07, 1.25] {
            let mut fast = vec![0.0f32; n];
            let conditions = [(&a_missing[..], wa as f32), (&c_missing[..], wc as f32)];
            assert!(node.emission(conditions.into_iter(), factor, &mut fast));
            let mut want = vec![0.0; n];
            remap_energies_into(&blend, &grid, factor, &mut general, &mut want);
            assert!(want.iter().any(|x| x.is_nan()));
            for b in 0..n {
                if want[b].is_nan() {
                    assert_eq!(fast[b], 0.0, "factor {factor} band {b}");
                } else {
                    assert!(
                        ((fast[b] as f64) / want[b] - 1.0).abs() < 2e-5,
                        "factor {factor} band {b}: {} vs {}",
                        fast[b],
                        want[b]
                    );
                }
            }
        }
        for factor in [0.7, 1.3, f64::NAN, 0.0] {
            let mut fast = vec![-1.0f32; n];
            let conditions = [(&a[..], 1.0f32)];
            assert!(!node.emission(conditions.into_iter(), factor, &mut fast));
            assert!(fast.iter().all(|&x| x == -1.0));
        }
    }

    #[test]
    fn distance_lattice_is_linear_within_a_cell() {
        for r in [1.3, 30.0, 47.1, 999.9, 1024.0, 7321.5] {
            let (j, f) = distance_node(r);
            let (a, b) = (lattice_node_m(j), lattice_node_m(j + 1));
            assert!(a <= r && r < b, "{r}: [{a}, {b})");
            assert!((a + f as f64 * (b - a) - r).abs() < 1e-6 * r);
            assert!((b - a) / a <= 1.0 / 128.0 + 1e-12);
        }
    }
}
