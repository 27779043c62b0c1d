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
//!   coverage flag (outside a contributing hemisphere) and its projection distance; a path
//!   takes those of its nearest node.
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
//! use hemiprint::database::file::read_database;
//! use hemiprint::effects::KeyContext;
//! use hemiprint::flight::procedure::Procedure;
//! use hemiprint::footprint::carpet::{CarpetOptions, predict_carpet};
//! use hemiprint::footprint::predictor::{Predictor, Receiver};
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

/// The emission of one instant on a regular grid of the directivity plane.
struct EmissionGrid {
    u0: f64,
    v0: f64,
    inv_step: f64,
    nu: usize,
    nv: usize,
    /// Node records of `padded + 2` values, node `iv * nu + iu`: the received-frame band
    /// energies before the path terms (0 where a band has no data, and in the padding up
    /// to [`padded_bands`]), then the coverage word (the largest projection distance in
    /// deg, negated minus one when the direction lies outside a contributing hemisphere's
    /// coverage: `−(d + 1)`), then 1 when some band has data, 0 otherwise. One record per
    /// node keeps a path's look-ups in few cache lines.
    records: Vec<f32>,
    /// Record length, `padded + 2`.
    stride: usize,
}

/// Lanes of the per-path band sums: the band loop runs over whole groups of `LANES`
/// bands (two SSE vectors of `f32`), so that it vectorises without a remainder loop.
const LANES: usize = 8;

/// Bands rounded up to whole groups of [`LANES`]: the length of the band part of every
/// table record (the padding holds zeros and adds nothing).
fn padded_bands(bands: usize) -> usize {
    bands.div_ceil(LANES) * LANES
}

/// The coverage word of a node record.
fn coverage_word(outside: bool, distance_deg: f64) -> f32 {
    if outside {
        -(distance_deg as f32) - 1.0
    } else {
        distance_deg as f32
    }
}

/// `(outside, distance)` of a coverage word.
#[inline]
fn coverage_of(word: f32) -> (bool, f64) {
    if word < 0.0 {
        (true, (-word - 1.0) as f64)
    } else {
        (false, word as f64)
    }
}

/// A box of the global directivity-plane lattice (nodes at integer multiples of the grid
/// step): `i0..i0 + ni` in `u`, `j0..j0 + nj` in `v`.
#[derive(Debug, Clone, Copy, PartialEq)]
struct LatticeBox {
    i0: i64,
    j0: i64,
    ni: usize,
    nj: usize,
}

impl LatticeBox {
    /// The smallest box holding both.
    fn union(self, o: LatticeBox) -> LatticeBox {
        let i0 = self.i0.min(o.i0);
        let j0 = self.j0.min(o.j0);
        let i1 = (self.i0 + self.ni as i64).max(o.i0 + o.ni as i64);
        let j1 = (self.j0 + self.nj as i64).max(o.j0 + o.nj as i64);
        LatticeBox {
            i0,
            j0,
            ni: (i1 - i0) as usize,
            nj: (j1 - j0) as usize,
        }
    }
}

/// One emission condition's own blend (within its merged hemispheres) at the lattice nodes
/// of a box: the observer- and instant-independent part of the emission grid.
struct ConditionGrid {
    lattice: LatticeBox,
    /// `node * bands + b`, dB, NaN = no data.
    levels_db: Vec<f32>,
    /// Blended `ln D_s` of the node.
    ln_doppler: Vec<f32>,
    outside: Vec<bool>,
    distance_deg: Vec<f32>,
}

impl ConditionGrid {
    fn build(
        predictor: &Predictor,
        condition: usize,
        lattice: LatticeBox,
        step_deg: f64,
    ) -> ConditionGrid {
        let n = predictor.bands().len();
        let nodes = lattice.ni * lattice.nj;
        let mut g = ConditionGrid {
            lattice,
            levels_db: vec![f32::NAN; nodes * n],
            ln_doppler: vec![0.0; nodes],
            outside: vec![false; nodes],
            distance_deg: vec![0.0; nodes],
        };
        let mut scratch = predictor.blend_scratch();
        let weights = [(condition, 1.0)];
        for jj in 0..lattice.nj {
            for ii in 0..lattice.ni {
                let node = jj * lattice.ni + ii;
                let p = [
                    (lattice.i0 + ii as i64) as f64 * step_deg,
                    (lattice.j0 + jj as i64) as f64 * step_deg,
                ];
                if (p[0] * p[0] + p[1] * p[1]).sqrt() > 180.0 + GRID_MARGIN_CELLS * step_deg {
                    continue;
                }
                let (levels, ln_d, outside, dist) =
                    predictor.blend_direction(&weights, p, &mut scratch);
                for (o, &l) in g.levels_db[node * n..(node + 1) * n].iter_mut().zip(levels) {
                    *o = l as f32;
                }
                g.ln_doppler[node] = ln_d as f32;
                g.outside[node] = outside;
                g.distance_deg[node] = dist as f32;
            }
        }
        g
    }

    /// Node index of lattice node `(i, j)` (inside the box by construction).
    #[inline]
    fn node(&self, i: i64, j: i64) -> usize {
        (j - self.lattice.j0) as usize * self.lattice.ni + (i - self.lattice.i0) as usize
    }
}

/// The lattice box an instant's emission grid needs: the directions under which it sees
/// the receivers' box, with a margin.
///
/// Also the largest plane radius `θ3` a node needs: for a flat carpet (one membrane
/// height) seen with the body's down axis towards the ground, `θ3` grows monotonically
/// along every ground ray from the axis' ground point, so its maximum over the carpet lies
/// on the carpet's boundary, where it is traced; otherwise 180° (every node).
fn instant_lattice(
    state: &crate::flight::state::FlightState,
    bbox: &[[f64; 2]; 3],
    step_deg: f64,
) -> (LatticeBox, f64) {
    let rot = state.attitude.ground_to_body();
    let (ext, max_theta_deg) = plane_extent(&rot, &state.position_m, bbox);
    let margin = GRID_MARGIN_CELLS * step_deg;
    let down_axis_to_ground = (rot.transpose() * Vector3::new(0.0, 0.0, 1.0)).z < 0.0;
    let flat = bbox[2][0] == bbox[2][1] && state.position_m.z > bbox[2][1];
    let radius_deg = if flat && down_axis_to_ground {
        (max_theta_deg + margin).min(180.0)
    } else {
        180.0
    };
    let limit = 180.0 + margin;
    let lo = |x: f64| ((x - margin).max(-limit) / step_deg).floor() as i64;
    let hi = |x: f64| ((x + margin).min(limit) / step_deg).ceil() as i64;
    let (i0, i1) = (lo(ext[0]), hi(ext[1]));
    let (j0, j1) = (lo(ext[2]), hi(ext[3]));
    (
        LatticeBox {
            i0,
            j0,
            ni: ((i1 - i0 + 1).max(2)) as usize,
            nj: ((j1 - j0 + 1).max(2)) as usize,
        },
        radius_deg,
    )
}

/// Body-frame unit vectors of the lattice nodes of a box (instant-independent).
struct LatticeDirections {
    lattice: LatticeBox,
    unit: Vec<Vector3<f64>>,
}

impl LatticeDirections {
    fn new(lattice: LatticeBox, step_deg: f64) -> LatticeDirections {
        let mut unit = Vec::with_capacity(lattice.ni * lattice.nj);
        for jj in 0..lattice.nj {
            for ii in 0..lattice.ni {
                let u = (lattice.i0 + ii as i64) as f64 * step_deg;
                let v = (lattice.j0 + jj as i64) as f64 * step_deg;
                unit.push(Directivity::from_plane_point(u, v).unit_vector_body());
            }
        }
        LatticeDirections { lattice, unit }
    }

    #[inline]
    fn at(&self, i: i64, j: i64) -> Vector3<f64> {
        self.unit[(j - self.lattice.j0) as usize * self.lattice.ni + (i - self.lattice.i0) as usize]
    }
}

/// The path terms of one (instant, receiver class) as a 1-D table in distance.
struct DistanceTable {
    /// Inverse of the speed of sound at the mean path height, s/m.
    inverse_speed_s_m: f64,
    /// Index (`bits >> shift`) of the first node.
    first: u32,
    /// Node count (≥ 2).
    nodes: usize,
    /// `node * padded + b` ([`padded_bands`]): transmission `10^{ΔL_b/10}` (0 in the
    /// padding); all zero when the class has no ground model (no data).
    energy: Vec<f32>,
    /// The class has its path terms (false: no data at any distance).
    valid: bool,
}

/// Everything of one instant the receiver loop needs.
struct InstantTables {
    source: [f64; 3],
    ground_to_body: Matrix3<f64>,
    grid: EmissionGrid,
    /// One per receiver class.
    distance: Vec<DistanceTable>,
}

/// One path's result, as the history keeps it (16 bytes).
#[derive(Debug, Clone, Copy, Default)]
struct Slot {
    /// Travel time `r / c`, s.
    travel_s: f32,
    /// A-weighted energy (NaN: no band with data).
    la_energy: f32,
    /// Unweighted energy (NaN: no band with data).
    oaspl_energy: f32,
    /// Coverage word of the nearest grid node ([`coverage_word`]).
    coverage: f32,
}

impl Slot {
    /// The slot as the history stores it.
    #[inline]
    fn words(self) -> [f32; 4] {
        [
            self.travel_s,
            self.la_energy,
            self.oaspl_energy,
            self.coverage,
        ]
    }

    #[inline]
    fn from_words(w: [f32; 4]) -> Slot {
        Slot {
            travel_s: w[0],
            la_energy: w[1],
            oaspl_energy: w[2],
            coverage: w[3],
        }
    }
}

const SHIFT: u32 = 23 - DISTANCE_TABLE_BITS;

/// Index and fraction of `r` in the distance lattice.
#[inline]
fn distance_node(r: f64) -> (u32, f32) {
    let bits = (r as f32).to_bits();
    let frac = (bits & ((1 << SHIFT) - 1)) as f32 * (1.0 / (1u32 << SHIFT) as f32);
    (bits >> SHIFT, frac)
}

/// The distance of lattice node `index`.
#[inline]
fn lattice_node_m(index: u32) -> f64 {
    f32::from_bits(index << SHIFT) as f64
}

/// The receivers' classes `(flow resistivity, membrane height, ground elevation)`.
fn receiver_classes(receivers: &[Receiver]) -> Vec<(f64, f64, f64)> {
    let mut classes: Vec<(f64, f64, f64)> = Vec::new();
    for r in receivers {
        let c = class_key(r);
        if !classes.contains(&c) {
            classes.push(c);
            if classes.len() > MAX_CARPET_CLASSES {
                break;
            }
        }
    }
    classes
}

fn class_key(r: &Receiver) -> (f64, f64, f64) {
    (
        r.flow_resistivity_kpa_s_m2,
        r.height_m,
        r.position_m[2] - r.height_m,
    )
}

/// Bounding box of the receivers' membranes: `[min, max]` per axis.
fn bounding_box(receivers: &[Receiver]) -> [[f64; 2]; 3] {
    let mut b = [[f64::INFINITY, f64::NEG_INFINITY]; 3];
    for r in receivers {
        for (k, axis) in b.iter_mut().enumerate() {
            axis[0] = axis[0].min(r.position_m[k]);
            axis[1] = axis[1].max(r.position_m[k]);
        }
    }
    b
}

/// Plane point of the direction from `source` to `target` in the body frame `rot`.
fn plane_point(rot: &Matrix3<f64>, source: &Vector3<f64>, target: &Vector3<f64>) -> [f64; 2] {
    crate::geometry::frames::directivity_of_body_vector(&(rot * (target - source))).plane_point()
}

/// Bounding box `[u_min, u_max, v_min, v_max]` of the directivity-plane points under which
/// `source` sees the box `b`: the image of the box is bounded by the image of its twelve
/// edges (the ray map is continuous and one-to-one on each face), each traced with angular
/// steps below [`TRACE_STEP_RAD`].
fn plane_extent(rot: &Matrix3<f64>, source: &Vector3<f64>, b: &[[f64; 2]; 3]) -> ([f64; 4], f64) {
    let mut radius: f64 = 0.0;
    let mut ext = [
        f64::INFINITY,
        f64::NEG_INFINITY,
        f64::INFINITY,
        f64::NEG_INFINITY,
    ];
    let mut add = |p: [f64; 2]| {
        ext[0] = ext[0].min(p[0]);
        ext[1] = ext[1].max(p[0]);
        ext[2] = ext[2].min(p[1]);
        ext[3] = ext[3].max(p[1]);
        radius = radius.max(p[0].hypot(p[1]));
    };
    let corner = |i: usize| Vector3::new(b[0][i & 1], b[1][(i >> 1) & 1], b[2][(i >> 2) & 1]);
    for i in 0..8usize {
        for axis in 0..3 {
            if i & (1 << axis) != 0 {
                continue;
            }
            let (a, z) = (corner(i), corner(i | (1 << axis)));
            let length = (z - a).norm();
            let mut s = 0.0;
            loop {
                let x = a + (z - a) * (s / length.max(1e-300));
                add(plane_point(rot, source, &x));
                if s >= length {
                    break;
                }
                let range = (x - source).norm().max(1e-3);
                s = (s + TRACE_STEP_RAD * range).min(length);
            }
        }
    }
    (ext, radius)
}

/// Band energies `E = 10^{L/10}` of `levels_db` in `f32`, as `2^y` with
/// `y = L log2(10)/10` split into its nearest integer `m` (the exponent bits) and
/// The emission of one grid node when the Doppler ratio lies within one band of no shift
/// (the common case), in `f32` and without branches per band: the across-condition blend
/// with the key weights over the conditions that have data in the band (the predictor's
/// rule, NaN where none has), the padding of [`crate::propagation::padded_levels_db`],
/// [`energies_f32`], and the two-tap filter and missing-data rule of [`remap_fast`]. The
/// same numbers as the general path up to `f32` rounding (the blend in `f32`: ≈ 1e-5 dB).
struct FastNode {
    ratio: Option<f64>,
    below: usize,
    above: usize,
    bands: usize,
    /// Bandwidths of the padded grid, Hz.
    widths: Vec<f32>,
    blend: LevelBlend<f32>,
    padded: Vec<f32>,
    energies: Vec<f32>,
    /// Bandwidth of the padded bands without data, 0 for those with.
    missing: Vec<f32>,
}

impl FastNode {
    fn new(grid: &RemapGrid, bands: usize) -> FastNode {
        let (below, above) = (grid.padding_below(), grid.padding_above());
        let len = below + bands + above;
        let widths: Vec<f32> = grid.padded_widths_hz().iter().map(|&w| w as f32).collect();
        FastNode {
            ratio: grid
                .geometric_ratio()
                .filter(|_| widths.len() == len && widths.iter().all(|&w| w > 0.0)),
            below,
            above,
            bands,
            widths,
            blend: LevelBlend::new(bands),
            padded: vec![0.0; len],
            energies: vec![0.0; len],
            missing: vec![0.0; len],
        }
    }

    /// Band energies into `out` (0 where a band has no data) from `(levels_db, weight)`
    /// per condition (NaN = no data) re-mapped by `shift`; `false` (and `out` untouched)
    /// outside the common case (no geometric grid, no padding band on either side, fewer
    /// than two bands, a shift by a band or more).
    fn emission<'a>(
        &mut self,
        conditions: impl Iterator<Item = (&'a [f32], f32)>,
        shift: f64,
        out: &mut [f32],
    ) -> bool {
        let (n, below) = (self.bands, self.below);
        let Some(q) = self.ratio else {
            return false;
        };
        if n < 2 || below < 1 || self.above < 1 || out.len() < n {
            return false;
        }
        let (k, a) = if shift == 1.0 {
            (0usize, 1.0)
        } else if (1.0..q).contains(&shift) {
            (0, (q - shift) / (shift * (q - 1.0)))
        } else if (1.0 / q..1.0).contains(&shift) {
            (1, (1.0 - shift) / (shift * (q - 1.0)))
        } else {
            return false;
        };
        let mid = &mut self.padded[below..below + n];
        self.blend.clear();
        for (levels, w) in conditions {
            self.blend.add(w, levels);
        }
        self.blend.finish_into(mid);
        // Linear extrapolation from the edge bands, slope clamped (a non-finite slope
        // extrapolates flat; a missing edge band pads missing bands).
        let slope = |inner: f32, edge: f32| {
            let s = edge - inner;
            if s.is_finite() {
                s.clamp(-6.0, 6.0)
            } else {
                0.0
            }
        };
        let (first, low) = (mid[0], slope(mid[1], mid[0]));
        let (last, high) = (mid[n - 1], slope(mid[n - 2], mid[n - 1]));
        for idx in 0..below {
            self.padded[idx] = first + low * (below - idx) as f32;
        }
        for kk in 0..self.above {
            self.padded[below + n + kk] = last + high * (kk + 1) as f32;
        }
        energies_from_db_f32(&self.padded, &mut self.energies);
        for ((e, m), (&l, &w)) in self
            .energies
            .iter_mut()
            .zip(self.missing.iter_mut())
            .zip(self.padded.iter().zip(&self.widths))
        {
            let has = !l.is_nan();
            *e = if has { *e } else { 0.0 };
            *m = if has { 0.0 } else { w };
        }
        // Output band j of the padded grid takes a of source band j − k' and 1 − a of
        // band j − k' − 1, with k' = 0 (k = 0) or −1 (k = 1 here); it is missing when more
        // than half of its flat-spectrum weight comes from bands without data.
        let a = a.clamp(0.0, 1.0) as f32;
        two_tap_remap_f32(
            &self.energies,
            &self.widths,
            &self.missing,
            below,
            -(k as i64),
            a,
            &mut out[..n],
        );
        true
    }
}

/// Builds the tables of one instant.
#[allow(clippy::too_many_arguments)]
fn instant_tables(
    predictor: &Predictor,
    terms: &FastTerms,
    atmosphere: &Atmosphere,
    key: &InstantKey,
    state: &crate::flight::state::FlightState,
    classes: &[(f64, f64, f64)],
    bbox: &[[f64; 2]; 3],
    lattice: (LatticeBox, f64),
    condition_grids: &[Option<ConditionGrid>],
    directions: &LatticeDirections,
    step_deg: f64,
    recycle: Option<InstantTables>,
) -> InstantTables {
    let (lattice, radius_deg) = lattice;
    // The buffers of an earlier instant's tables are reused (no fresh pages per instant).
    let (mut records, mut energies) = match recycle {
        Some(t) => (
            t.grid.records,
            t.distance.into_iter().map(|d| d.energy).collect(),
        ),
        None => (Vec::new(), Vec::new()),
    };
    let n = predictor.bands().len();
    let nb = padded_bands(n);
    let source = state.position_m;
    let velocity = state.velocity_m_s;
    let rot = state.attitude.ground_to_body();
    let speed = |class: &(f64, f64, f64)| {
        let mean_height = 0.5 * ((source.z - class.2) + class.1);
        atmosphere.speed_of_sound_m_s_at(mean_height.max(0.0))
    };

    // Distance tables, one per class.
    let horizontal_max = {
        let dx = (source.x - bbox[0][0])
            .abs()
            .max((source.x - bbox[0][1]).abs());
        let dy = (source.y - bbox[1][0])
            .abs()
            .max((source.y - bbox[1][1]).abs());
        dx.hypot(dy)
    };
    let mut alpha = vec![0.0; n];
    let mut ground = vec![0.0; n];
    let mut level = vec![0.0; n];
    let distance = classes
        .iter()
        .enumerate()
        .map(|(ci, class)| {
            let (_, h_r, ground_z) = *class;
            let class_index = terms.class_of(class.0, h_r);
            let source_height = source.z - ground_z;
            let dz = source.z - (ground_z + h_r);
            terms.mean_absorption_db_per_m(h_r, source_height, &mut alpha);
            let r_min = dz.abs().max(1e-3);
            let r_max = horizontal_max.hypot(dz).max(r_min);
            let (first, _) = distance_node(r_min * (1.0 - 1e-6));
            let (last, _) = distance_node(r_max * (1.0 + 1e-6));
            let nodes = (last - first) as usize + 2;
            let mut energy_t: Vec<f32> =
                energies.get_mut(ci).map(std::mem::take).unwrap_or_default();
            energy_t.clear();
            energy_t.resize(nodes * nb, 0.0);
            let mut valid = true;
            for (j, out) in energy_t.chunks_exact_mut(nb).enumerate() {
                let r = lattice_node_m(first + j as u32);
                let horizontal = (r * r - dz * dz).max(0.0).sqrt();
                if !terms.level_terms_db(
                    r,
                    source_height,
                    h_r,
                    horizontal,
                    class_index,
                    &alpha,
                    &mut ground,
                    &mut level,
                ) {
                    valid = false;
                    break;
                }
                for b in 0..n {
                    let t = energy(level[b]);
                    // Below 1e-30 (−300 dB) a term is nothing; keeps f32 out of subnormals.
                    out[b] = if t > 1e-30 { t as f32 } else { 0.0 };
                }
            }
            if !valid {
                energy_t.iter_mut().for_each(|x| *x = 0.0);
            }
            DistanceTable {
                inverse_speed_s_m: 1.0 / speed(class),
                first,
                nodes,
                energy: energy_t,
                valid,
            }
        })
        .collect();

    // Emission grid over the directions the instant sees the receivers under: the
    // predictor's blend across the instant's conditions from their lattice grids, then the
    // Doppler re-mapping of the node's direction.
    let (nu, nv) = (lattice.ni, lattice.nj);
    let doppler_speed = classes
        .first()
        .map_or(atmosphere.speed_of_sound_m_s(), speed);
    let mut remap = RemapScratch::default();
    let mut fast = RemapScratchF32::default();
    let mut received = vec![0.0; n];
    let mut blended = vec![0.0; n];
    let mut across = LevelBlend::<f64>::new(n);
    let nodes = nu * nv;
    let stride = nb + 2;
    let mut grid = EmissionGrid {
        u0: lattice.i0 as f64 * step_deg,
        v0: lattice.j0 as f64 * step_deg,
        inv_step: 1.0 / step_deg,
        nu,
        nv,
        records: {
            records.clear();
            records.resize(nodes * stride, 0.0);
            records
        },
        stride,
    };
    let body_to_ground = rot.transpose();
    let contributing: Vec<(&ConditionGrid, f64)> = key
        .weights
        .iter()
        .filter(|&&(_, w)| w > 0.0)
        .filter_map(|&(c, w)| condition_grids[c].as_ref().map(|g| (g, w)))
        .collect();
    let weight_sum: f64 = contributing.iter().map(|&(_, w)| w).sum();
    let normalised: Vec<f32> = contributing
        .iter()
        .map(|&(_, w)| (w / weight_sum) as f32)
        .collect();
    let mut node_fast = FastNode::new(predictor.remap_grid(), n);
    for jj in 0..nv {
        for ii in 0..nu {
            let node = jj * nu + ii;
            let (i, j) = (lattice.i0 + ii as i64, lattice.j0 + jj as i64);
            let p = [i as f64 * step_deg, j as f64 * step_deg];
            if (p[0] * p[0] + p[1] * p[1]).sqrt() > radius_deg {
                continue;
            }
            let (mut ln_d_sum, mut ln_w) = (0.0, 0.0);
            let (mut outside, mut dist) = (false, 0.0f64);
            for &(cg, wk) in &contributing {
                let at = cg.node(i, j);
                outside |= cg.outside[at];
                dist = dist.max(cg.distance_deg[at] as f64);
                ln_d_sum += wk * cg.ln_doppler[at] as f64;
                ln_w += wk;
            }
            let ln_d = if ln_w > 0.0 { ln_d_sum / ln_w } else { 0.0 };
            let e = body_to_ground * directions.at(i, j);
            let doppler_factor = if terms.has_doppler() {
                doppler_frequency_factor((velocity.dot(&e) / doppler_speed).clamp(-0.95, 0.95))
            } else {
                1.0
            };
            let ratio = doppler_factor / ln_d.exp();
            let shift = if (ratio - 1.0).abs() < 1e-12 {
                1.0
            } else {
                ratio
            };
            let record = &mut grid.records[node * stride..(node + 1) * stride];
            let (out, meta) = record.split_at_mut(nb);
            let out = &mut out[..n];
            let mut any = false;
            if !contributing.is_empty()
                && node_fast.emission(
                    contributing
                        .iter()
                        .zip(&normalised)
                        .map(|(&(cg, _), &w)| (&cg.levels_db[cg.node(i, j) * n..][..n], w)),
                    shift,
                    out,
                )
            {
                any = out.iter().any(|&x| x > 0.0);
            } else {
                // The across-condition half of the predictor's nested blend (its rule),
                // with missing bands.
                across.clear();
                for &(cg, wk) in &contributing {
                    let at = cg.node(i, j);
                    across.add(wk, &cg.levels_db[at * n..(at + 1) * n]);
                }
                across.finish_into(&mut blended);
                if remap_energies_f32_into(&blended, predictor.remap_grid(), shift, &mut fast, out)
                {
                    any = out.iter().any(|&x| x > 0.0);
                } else {
                    remap_energies_into(
                        &blended,
                        predictor.remap_grid(),
                        shift,
                        &mut remap,
                        &mut received,
                    );
                    for (o, &x) in out.iter_mut().zip(&received) {
                        if x.is_finite() {
                            any = true;
                            *o = x as f32;
                        }
                    }
                }
            }
            meta[0] = coverage_word(outside, dist);
            meta[1] = if any { 1.0 } else { 0.0 };
        }
    }
    InstantTables {
        source: [source.x, source.y, source.z],
        ground_to_body: rot,
        grid,
        distance,
    }
}

/// `acos x` in rad by Abramowitz & Stegun (1964) Eq. 4.4.46: `√(1 − x) Σ a_k x^k`
/// (degree 7, |error| ≤ 2e-8 rad on `0 ≤ x ≤ 1`), `π − acos(−x)` below 0; `x` clamped to
/// `[−1, 1]`. A few multiply-adds instead of the library call: the emission grid is
/// spaced 2°, so 2e-8 rad (1e-6°) moves a look-up by 6e-7 of a cell (unit test against
/// `f64::acos`).
#[inline]
pub(crate) fn acos_rad(x: f64) -> f64 {
    const A: [f64; 8] = [
        1.570_796_305_0,
        -0.214_598_801_6,
        0.088_978_987_4,
        -0.050_174_304_6,
        0.030_891_881_0,
        -0.017_088_125_6,
        0.006_670_090_1,
        -0.001_262_491_1,
    ];
    let x = x.clamp(-1.0, 1.0);
    let t = x.abs();
    let poly = A[0]
        + t * (A[1] + t * (A[2] + t * (A[3] + t * (A[4] + t * (A[5] + t * (A[6] + t * A[7]))))));
    let r = (1.0 - t).sqrt() * poly;
    if x < 0.0 { std::f64::consts::PI - r } else { r }
}

/// The geometry of one path: where it looks up the tables (the first stage of
/// [`path_sample`]).
#[derive(Debug, Clone, Copy, Default)]
struct PathLookup {
    travel_s: f32,
    /// Distance, m.
    r: f64,
    /// Emission grid node of the cell's lower corner and the fractions in `u`, `v`.
    base: usize,
    fu: f32,
    fv: f32,
}

/// One path through the tables; `bands` receives the unweighted band energies when given
/// (zeros without data; at least [`padded_bands`] long). `a_weighting` is padded to
/// [`padded_bands`] with zeros.
#[inline]
fn path_sample(
    tables: &InstantTables,
    class: usize,
    observer: &[f64; 3],
    a_weighting: &[f32],
    bands: Option<&mut [f32]>,
) -> Slot {
    let lookup = path_lookup(tables, class, observer);
    path_energies(tables, class, &lookup, a_weighting, bands)
}

/// The first stage of a path: distance, travel time and emission grid cell (no table
/// look-up yet, so that the stages of neighbouring paths overlap).
#[inline]
fn path_lookup(tables: &InstantTables, class: usize, observer: &[f64; 3]) -> PathLookup {
    let d = [
        observer[0] - tables.source[0],
        observer[1] - tables.source[1],
        observer[2] - tables.source[2],
    ];
    let r = (d[0] * d[0] + d[1] * d[1] + d[2] * d[2]).sqrt();
    let dt = &tables.distance[class];
    let travel_s = (r * dt.inverse_speed_s_m) as f32;
    // Direction in the body frame and its directivity-plane point.
    let e = tables.ground_to_body * Vector3::new(d[0], d[1], d[2]);
    let (theta_deg, horizontal) = if r > 0.0 {
        (
            acos_rad(e.z / r).to_degrees(),
            (e.x * e.x + e.y * e.y).sqrt(),
        )
    } else {
        (0.0, 0.0)
    };
    let (pu, pv) = if horizontal <= 1e-15 * r {
        (theta_deg, 0.0)
    } else {
        let s = theta_deg / horizontal;
        (s * e.x, s * e.y)
    };
    let g = &tables.grid;
    let cell = |x: f64, count: usize| -> (usize, f32) {
        if x.is_nan() || x <= 0.0 {
            (0, 0.0)
        } else if x >= (count - 1) as f64 {
            (count - 2, 1.0)
        } else {
            let i = x as usize;
            (i, (x - i as f64) as f32)
        }
    };
    let (iu, fu) = cell((pu - g.u0) * g.inv_step, g.nu);
    let (iv, fv) = cell((pv - g.v0) * g.inv_step, g.nv);
    PathLookup {
        travel_s,
        r,
        base: iv * g.nu + iu,
        fu,
        fv,
    }
}

/// The second stage of a path: the table look-ups and the band sums.
#[inline]
fn path_energies(
    tables: &InstantTables,
    class: usize,
    lookup: &PathLookup,
    a_weighting: &[f32],
    bands: Option<&mut [f32]>,
) -> Slot {
    let nb = a_weighting.len();
    let PathLookup {
        travel_s,
        r,
        base,
        fu,
        fv,
    } = *lookup;
    let g = &tables.grid;
    let dt = &tables.distance[class];
    let stride = g.stride;
    let node = |k: usize| &g.records[k * stride..(k + 1) * stride];
    let rec = [
        node(base),
        node(base + 1),
        node(base + g.nu),
        node(base + g.nu + 1),
    ];
    let mut w = [
        (1.0 - fu) * (1.0 - fv),
        fu * (1.0 - fv),
        (1.0 - fu) * fv,
        fu * fv,
    ];
    let nearest = rec[usize::from(fu >= 0.5) + 2 * usize::from(fv >= 0.5)];
    let coverage = nearest[nb];
    let no_data = Slot {
        travel_s,
        la_energy: f32::NAN,
        oaspl_energy: f32::NAN,
        coverage,
    };
    if !dt.valid {
        return no_data;
    }
    // Nodes without data carry no weight (weights renormalised over the others).
    if !rec.iter().all(|x| x[nb + 1] > 0.0) {
        let mut sum = 0.0;
        for (wk, x) in w.iter_mut().zip(&rec) {
            if x[nb + 1] <= 0.0 {
                *wk = 0.0;
            }
            sum += *wk;
        }
        if sum <= 0.0 {
            return no_data;
        }
        w.iter_mut().for_each(|wk| *wk /= sum);
    }
    let (j, ft) = distance_node(r);
    let j = j.saturating_sub(dt.first) as usize;
    let (j, ft) = if j + 1 >= dt.nodes {
        (dt.nodes - 2, 1.0)
    } else {
        (j, ft)
    };
    // Whole groups of LANES bands as fixed-size arrays, so that the loop vectorises.
    let groups = nb / LANES;
    /// The `groups` whole groups of `x` (every slice here is at least that long).
    fn lanes(x: &[f32], groups: usize) -> impl Iterator<Item = &[f32; LANES]> {
        x.chunks_exact(LANES)
            .take(groups)
            .map(|c| <&[f32; LANES]>::try_from(c).unwrap_or(&[0.0; LANES]))
    }
    let t0 = &dt.energy[j * nb..(j + 1) * nb];
    let t1 = &dt.energy[(j + 1) * nb..(j + 2) * nb];
    // Summed in LANES independent lanes that are added in a fixed order at the end.
    let mut la = [0.0f32; LANES];
    let mut oa = [0.0f32; LANES];
    let mut out = bands;
    let parts = lanes(rec[0], groups)
        .zip(lanes(rec[1], groups))
        .zip(lanes(rec[2], groups).zip(lanes(rec[3], groups)))
        .zip(lanes(t0, groups).zip(lanes(t1, groups)))
        .zip(lanes(a_weighting, groups));
    for (c, ((((g00, g10), (g01, g11)), (t0, t1)), aw)) in parts.enumerate() {
        let mut x = [0.0f32; LANES];
        for l in 0..LANES {
            let emission = w[0] * g00[l] + w[1] * g10[l] + w[2] * g01[l] + w[3] * g11[l];
            x[l] = emission * (t0[l] + ft * (t1[l] - t0[l]));
            la[l] += x[l] * aw[l];
            oa[l] += x[l];
        }
        if let Some(o) = out.as_deref_mut()
            && let Some(o) = o.get_mut(c * LANES..(c + 1) * LANES)
        {
            o.copy_from_slice(&x);
        }
    }
    let sum = |a: [f32; LANES]| {
        let h = [a[0] + a[4], a[1] + a[5], a[2] + a[6], a[3] + a[7]];
        (h[0] + h[1]) + (h[2] + h[3])
    };
    Slot {
        travel_s,
        la_energy: sum(la),
        oaspl_energy: sum(oa),
        coverage,
    }
}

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
    let step = options.grid_step_deg;
    let lattices: Vec<(LatticeBox, f64)> = states
        .par_iter()
        .map(|s| instant_lattice(s, &bbox, step))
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
            &states[i],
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
        let mut node = FastNode::new(&grid, n);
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
