//! The per-instant tables of the carpet kernel: the emission grid over the directivity
//! plane (the blend across the instant's conditions and the Doppler re-mapping per node),
//! the distance tables per receiver class, and the geometry they are built over.

use super::*;
use crate::effects::SourceCorrection;
use crate::geometry::frames::directivity_of_body_vector;
use crate::interpolation::BlendDomain;

/// The emission of one instant on a regular grid of the directivity plane.
pub(super) struct EmissionGrid {
    pub(super) u0: f64,
    pub(super) v0: f64,
    pub(super) inv_step: f64,
    pub(super) nu: usize,
    pub(super) nv: usize,
    /// Node records of `padded + 2` values, node `iv * nu + iu`: the received-frame band
    /// energies before the path terms (0 where a band has no data, and in the padding up
    /// to [`padded_bands`]), then the largest remaining extrapolation distance in deg,
    /// then the data word ([`data_word`]: whether some band has data, and `e`, the largest
    /// extrapolated share of a contributing condition, [`DirectionFill`]). One record per node keeps a
    /// path's look-ups in few cache lines.
    pub(super) records: Vec<f32>,
    /// Record length, `padded + 2`.
    pub(super) stride: usize,
}

/// Lanes of the per-path band sums: the band loop runs over whole groups of `LANES`
/// bands (two SSE vectors of `f32`), so that it vectorises without a remainder loop.
pub(super) const LANES: usize = 8;

/// Bands rounded up to whole groups of [`LANES`]: the length of the band part of every
/// table record (the padding holds zeros and adds nothing).
pub(super) fn padded_bands(bands: usize) -> usize {
    bands.div_ceil(LANES) * LANES
}

/// The data word of a node record: `1 + e` when some band has data (> 0), `−e` otherwise
/// (≤ 0), with `e ∈ [0, 1]` the extrapolated share.
pub(super) fn data_word(any: bool, extrapolated: f32) -> f32 {
    if any {
        1.0 + extrapolated
    } else {
        -extrapolated
    }
}

/// The extrapolated share `e` of a data word ([`data_word`]).
#[inline]
pub(super) fn extrapolated_share(word: f32) -> f32 {
    if word > 0.0 { word - 1.0 } else { -word }
}

/// The coverage word of a path's slot.
pub(super) fn coverage_word(outside: bool, distance_deg: f64) -> f32 {
    if outside {
        -(distance_deg as f32) - 1.0
    } else {
        distance_deg as f32
    }
}

/// `(outside, distance)` of a coverage word.
#[inline]
pub(super) fn coverage_of(word: f32) -> (bool, f64) {
    if word < 0.0 {
        (true, (-word - 1.0) as f64)
    } else {
        (false, word as f64)
    }
}

/// A box of the global directivity-plane lattice (nodes at integer multiples of the grid
/// step): `i0..i0 + ni` in `u`, `j0..j0 + nj` in `v`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) struct LatticeBox {
    pub(super) i0: i64,
    pub(super) j0: i64,
    pub(super) ni: usize,
    pub(super) nj: usize,
}

impl LatticeBox {
    /// The smallest box holding both.
    pub(super) fn union(self, o: LatticeBox) -> LatticeBox {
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
pub(super) struct ConditionGrid {
    pub(super) lattice: LatticeBox,
    /// `node * bands + b`, dB, NaN = no data.
    pub(super) levels_db: Vec<f32>,
    /// Blended `ln D_s` of the node.
    pub(super) ln_doppler: Vec<f32>,
    /// Extrapolated share `e` of the node's value ([`DirectionFill`]).
    pub(super) extrapolated: Vec<f32>,
    pub(super) distance_deg: Vec<f32>,
}

impl ConditionGrid {
    pub(super) fn build(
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
            extrapolated: vec![0.0; nodes],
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
                let (levels, ln_d, extrapolated, dist) =
                    predictor.blend_direction(&weights, p, &mut scratch);
                for (o, &l) in g.levels_db[node * n..(node + 1) * n].iter_mut().zip(levels) {
                    *o = l as f32;
                }
                g.ln_doppler[node] = ln_d as f32;
                g.extrapolated[node] = extrapolated as f32;
                g.distance_deg[node] = dist as f32;
            }
        }
        g
    }

    /// Node index of lattice node `(i, j)` (inside the box by construction).
    #[inline]
    pub(super) fn node(&self, i: i64, j: i64) -> usize {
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
pub(super) fn instant_lattice(
    state: &crate::flight::state::FlightState,
    rot: &Matrix3<f64>,
    bbox: &[[f64; 2]; 3],
    step_deg: f64,
) -> (LatticeBox, f64) {
    let rot = *rot;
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
pub(super) struct LatticeDirections {
    pub(super) lattice: LatticeBox,
    pub(super) unit: Vec<Vector3<f64>>,
}

impl LatticeDirections {
    pub(super) fn new(lattice: LatticeBox, step_deg: f64) -> LatticeDirections {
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
    pub(super) fn at(&self, i: i64, j: i64) -> Vector3<f64> {
        self.unit[(j - self.lattice.j0) as usize * self.lattice.ni + (i - self.lattice.i0) as usize]
    }
}

/// The path terms of one (instant, receiver class) as a 1-D table in distance.
pub(super) struct DistanceTable {
    /// Inverse of the speed of sound at the mean path height, s/m.
    pub(super) inverse_speed_s_m: f64,
    /// Index (`bits >> shift`) of the first node.
    pub(super) first: u32,
    /// Node count (≥ 2).
    pub(super) nodes: usize,
    /// `node * padded + b` ([`padded_bands`]): transmission `10^{ΔL_b/10}` (0 in the
    /// padding); all zero when the class has no ground model (no data).
    pub(super) energy: Vec<f32>,
    /// The class has its path terms (false: no data at any distance).
    pub(super) valid: bool,
}

/// Everything of one instant the receiver loop needs.
pub(super) struct InstantTables {
    pub(super) source: [f64; 3],
    pub(super) ground_to_body: Matrix3<f64>,
    pub(super) grid: EmissionGrid,
    /// One per receiver class.
    pub(super) distance: Vec<DistanceTable>,
}

/// One path's result, as the history keeps it (16 bytes).
#[derive(Debug, Clone, Copy, Default)]
pub(super) struct Slot {
    /// Travel time `r / c`, s.
    pub(super) travel_s: f32,
    /// A-weighted energy (NaN: no band with data).
    pub(super) la_energy: f32,
    /// Unweighted energy (NaN: no band with data).
    pub(super) oaspl_energy: f32,
    /// Coverage word of the nearest grid node ([`coverage_word`]).
    pub(super) coverage: f32,
}

impl Slot {
    /// The slot as the history stores it.
    #[inline]
    pub(super) fn words(self) -> [f32; 4] {
        [
            self.travel_s,
            self.la_energy,
            self.oaspl_energy,
            self.coverage,
        ]
    }

    #[inline]
    pub(super) fn from_words(w: [f32; 4]) -> Slot {
        Slot {
            travel_s: w[0],
            la_energy: w[1],
            oaspl_energy: w[2],
            coverage: w[3],
        }
    }
}

pub(super) const SHIFT: u32 = 23 - DISTANCE_TABLE_BITS;

/// Index and fraction of `r` in the distance lattice.
#[inline]
pub(super) fn distance_node(r: f64) -> (u32, f32) {
    let bits = (r as f32).to_bits();
    let frac = (bits & ((1 << SHIFT) - 1)) as f32 * (1.0 / (1u32 << SHIFT) as f32);
    (bits >> SHIFT, frac)
}

/// The distance of lattice node `index`.
#[inline]
pub(super) fn lattice_node_m(index: u32) -> f64 {
    f32::from_bits(index << SHIFT) as f64
}

/// The receivers' classes `(flow resistivity, membrane height, ground elevation)`.
pub(super) fn receiver_classes(receivers: &[Receiver]) -> Vec<(f64, f64, f64)> {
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

pub(super) fn class_key(r: &Receiver) -> (f64, f64, f64) {
    (
        r.flow_resistivity_kpa_s_m2,
        r.height_m,
        r.position_m[2] - r.height_m,
    )
}

/// Bounding box of the receivers' membranes: `[min, max]` per axis.
pub(super) fn bounding_box(receivers: &[Receiver]) -> [[f64; 2]; 3] {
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
pub(super) fn plane_point(
    rot: &Matrix3<f64>,
    source: &Vector3<f64>,
    target: &Vector3<f64>,
) -> [f64; 2] {
    crate::geometry::frames::directivity_of_body_vector(&(rot * (target - source))).plane_point()
}

/// Bounding box `[u_min, u_max, v_min, v_max]` of the directivity-plane points under which
/// `source` sees the box `b`: the image of the box is bounded by the image of its twelve
/// edges (the ray map is continuous and one-to-one on each face), each traced with angular
/// steps below [`TRACE_STEP_RAD`].
pub(super) fn plane_extent(
    rot: &Matrix3<f64>,
    source: &Vector3<f64>,
    b: &[[f64; 2]; 3],
) -> ([f64; 4], f64) {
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
pub(super) struct FastNode {
    pub(super) ratio: Option<f64>,
    pub(super) below: usize,
    pub(super) above: usize,
    pub(super) bands: usize,
    /// Bandwidths of the padded grid, Hz.
    pub(super) widths: Vec<f32>,
    pub(super) blend: LevelBlend<f32>,
    pub(super) padded: Vec<f32>,
    pub(super) energies: Vec<f32>,
    /// Bandwidth of the padded bands without data, 0 for those with.
    pub(super) missing: Vec<f32>,
}

impl FastNode {
    pub(super) fn new(grid: &RemapGrid, bands: usize, domain: BlendDomain) -> FastNode {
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
            blend: LevelBlend::in_domain(bands, domain),
            padded: vec![0.0; len],
            energies: vec![0.0; len],
            missing: vec![0.0; len],
        }
    }

    /// Band energies into `out` (0 where a band has no data) from `(levels_db, weight)`
    /// per condition (NaN = no data) re-mapped by `shift`; `false` (and `out` untouched)
    /// outside the common case (no geometric grid, no padding band on either side, fewer
    /// than two bands, a shift by a band or more).
    pub(super) fn emission<'a>(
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
pub(super) fn instant_tables(
    predictor: &Predictor,
    terms: &FastTerms,
    atmosphere: &Atmosphere,
    key: &InstantKey,
    (instant, correction): (&KeyedInstant, &SourceCorrection),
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
    let state = &instant.state;
    // The source stage as energy factors: once for the instant when it does not depend on
    // the direction, else per node.
    let per_node = !correction.is_empty() && correction.depends_on_direction();
    let energy_factor = |dl: &f64| energy(*dl) as f32;
    let mut source_change = Vec::new();
    let mut source_change_f32: Vec<f32> = Vec::new();
    let mut source_energy: Vec<f32> = if correction.is_empty() || per_node {
        Vec::new()
    } else {
        correction
            .instant_level_change_db(instant)
            .iter()
            .map(energy_factor)
            .collect()
    };
    let source = state.position_m;
    let velocity = state.velocity_m_s;
    let rot = predictor.emission_rotation(state);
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
    // One contributing condition: its levels, whatever the blend's domain (the energy
    // domain's 10 lg 10^{L/10} is L to rounding, at a power and a logarithm per band).
    let domain = if contributing.len() > 1 {
        predictor.condition_blend()
    } else {
        BlendDomain::Decibel
    };
    let mut across = LevelBlend::<f64>::in_domain(n, domain);
    let mut node_fast = FastNode::new(predictor.remap_grid(), n, domain);
    if domain.depends_on_query() {
        // The exponent of the instant's key (the exact predictor's, from the same weights).
        let eps = predictor.query_wake_angle_deg(&key.weights);
        across.set_wake_angle(eps);
        node_fast.blend.set_wake_angle(eps);
    }
    for jj in 0..nv {
        for ii in 0..nu {
            let node = jj * nu + ii;
            let (i, j) = (lattice.i0 + ii as i64, lattice.j0 + jj as i64);
            let p = [i as f64 * step_deg, j as f64 * step_deg];
            if (p[0] * p[0] + p[1] * p[1]).sqrt() > radius_deg {
                continue;
            }
            let (mut ln_d_sum, mut ln_w) = (0.0, 0.0);
            let (mut extrapolated, mut dist) = (0.0f32, 0.0f64);
            for &(cg, wk) in &contributing {
                let at = cg.node(i, j);
                extrapolated = extrapolated.max(cg.extrapolated[at]);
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
            if per_node {
                let d = directivity_of_body_vector(&directions.at(i, j));
                correction.level_change_db(instant, &d, &mut source_change);
                // Every node's factors at once by the vectorised `10^{ΔL/10}` (a band
                // count of library `exp` calls per node was a tenth of the kernel's time;
                // its relative error is below 1e-6 for changes within ±20 dB).
                source_change_f32.clear();
                source_change_f32.extend(source_change.iter().map(|&x| x as f32));
                source_energy.resize(source_change_f32.len(), 0.0);
                energies_from_db_f32(&source_change_f32, &mut source_energy);
            }
            // Applied to the received bands: the emission's band b re-mapped by the Doppler
            // factor lands within one band of b, and the change is taken at b.
            for (o, &f) in out.iter_mut().zip(&source_energy) {
                *o *= f;
            }
            meta[0] = dist as f32;
            meta[1] = data_word(any, extrapolated);
        }
    }
    InstantTables {
        source: [source.x, source.y, source.z],
        ground_to_body: rot,
        grid,
        distance,
    }
}
