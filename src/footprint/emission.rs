//! The emission side of a prediction: the database's hemispheres pooled into emission
//! conditions by cell of (α_TPP, C_T, μ) ([`ConditionPooling`]), each condition's key and
//! the 3-D key index over them, and each condition's directivity index with its levels
//! ready for the hot loop (with the directions beyond its coverage that its flyover measured
//! within half a cell of its key, [`prepare_condition`]). The blend over them is [`crate::interpolation::blend`]'s one
//! rule, applied by the predictor and the carpet.

use super::FootprintError;
use crate::database::{Database, KeyMetric};
use crate::interpolation::directivity_index::DirectivityIndex;
use crate::interpolation::key_index::KeyIndex;
use serde::{Deserialize, Serialize};
use std::sync::Arc;

/// A hemisphere ready for the hot loop.
#[derive(Debug, Clone)]
pub(crate) struct PreparedHemisphere {
    /// Shared by the conditions of databases that differ in their levels only
    /// (`PredictorParts::with_levels_of`).
    pub(crate) index: Arc<DirectivityIndex>,
    /// Each sample's `(hemisphere, sample)` in the database it was prepared from.
    pub(crate) origin: Vec<(u32, u32)>,
    /// Sample-major levels, NaN = no data: the database's `f32` levels as they are (every
    /// use widens them to `f64`, exactly), half the memory of a widened copy.
    pub(crate) levels_db: Vec<f32>,
    /// `ln D_s` per sample.
    pub(crate) ln_doppler: Vec<f64>,
    /// Directivity-plane point of each sample, degrees.
    pub(crate) points: Vec<[f64; 2]>,
    /// The database flight of the condition's first member (whole-database index): the
    /// direction fill takes its directions from other flights' conditions.
    pub(crate) flight: u32,
}

/// Cell sizes, in physical key units, of the grid that pools database hemispheres into
/// emission conditions (module documentation; THEORY.md section 8 §1).
///
/// Hemispheres whose keys `(α_TPP, C_T, μ)` fall in the same cell `⌊α/Δα⌋, ⌊C_T/ΔC_T⌋,
/// ⌊μ/Δμ⌋` (of the same flyover, with [`ConditionPooling::per_flight`]) form one condition
/// whose key is the mean of its members' keys; hemispheres with bit-identical keys always
/// pool; a size of 0 on an axis pools only bit-identical values of that key, so
/// [`ConditionPooling::NONE`] pools only bit-identical keys. The cells are fixed in physical units (not in the key index's
/// normalised units) so that they do not move when a leave-one-out fold drops a flyover.
///
/// ```
/// use hemiprint::footprint::ConditionPooling;
/// let p = ConditionPooling::default();
/// assert_eq!(p.alpha_deg, 1.0);
/// assert!(p.per_flight);
/// assert!(ConditionPooling::NONE.check().is_ok());
/// assert!(ConditionPooling { alpha_deg: -1.0, ..p }.check().is_err());
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ConditionPooling {
    /// Cell size on α_TPP, degrees (0: bit-identical values only).
    pub alpha_deg: f64,
    /// Cell size on C_T, dimensionless (0: bit-identical values only).
    pub thrust_coefficient: f64,
    /// Cell size on μ, dimensionless (0: bit-identical values only).
    pub advance_ratio: f64,
    /// Pool only the instants of one flyover (the seed's "several instants … during a
    /// flyover"); hemispheres of different flyovers still pool when their keys are
    /// bit-identical (a repeated flyover).
    pub per_flight: bool,
}

impl ConditionPooling {
    /// Bit-identical keys only (the predictor before pooling).
    pub const NONE: ConditionPooling = ConditionPooling {
        alpha_deg: 0.0,
        thrust_coefficient: 0.0,
        advance_ratio: 0.0,
        per_flight: false,
    };

    /// The default, chosen by measurement on virtual campaigns (THEORY.md section 8 §1):
    /// α_TPP 1°, C_T 2·10⁻⁴, μ 0.01, within each flyover.
    pub const DEFAULT: ConditionPooling = ConditionPooling {
        alpha_deg: 1.0,
        thrust_coefficient: 2e-4,
        advance_ratio: 0.01,
        per_flight: true,
    };

    /// Errors unless every cell size is finite and non-negative.
    pub fn check(&self) -> Result<(), FootprintError> {
        let sizes = [self.alpha_deg, self.thrust_coefficient, self.advance_ratio];
        if sizes.iter().all(|x| x.is_finite() && *x >= 0.0) {
            Ok(())
        } else {
            Err(FootprintError::Input(format!(
                "condition pooling cells {sizes:?}: expected finite sizes >= 0"
            )))
        }
    }

    /// The cell of `keys`: per axis `(true, ⌊x/Δ⌋)` when the size is positive and the
    /// quotient representable, `(false, bits of x)` otherwise (bit-identical values).
    fn cell(&self, keys: [f64; 3]) -> [(bool, u64); 3] {
        let sizes = [self.alpha_deg, self.thrust_coefficient, self.advance_ratio];
        let mut out = [(false, 0u64); 3];
        for a in 0..3 {
            let q = (keys[a] / sizes[a]).floor();
            out[a] = if sizes[a] > 0.0 && q.is_finite() && q.abs() < 9.0e15 {
                (true, (q as i64) as u64)
            } else {
                (false, keys[a].to_bits())
            };
        }
        out
    }
}

impl Default for ConditionPooling {
    fn default() -> Self {
        ConditionPooling::DEFAULT
    }
}

/// Groups hemispheres `(keys, flight)` (indexed by their position) into emission
/// conditions: one per occupied pooling cell (per flyover with
/// [`ConditionPooling::per_flight`]), cells sharing a bit-identical key joined; conditions
/// in order of their first member, members in index order. A flight test repeating a condition, or a steady flyover whose instants trim
/// alike, gives one condition whose samples are merged into one directivity index, so that
/// a direction is interpolated among all the measured directions of that condition instead
/// of the condition's hemispheres being averaged in dB (THEORY.md section 8 §1).
pub(crate) fn emission_conditions(
    hemispheres: impl Iterator<Item = ([f64; 3], u32)>,
    pooling: &ConditionPooling,
) -> Vec<Vec<usize>> {
    use std::collections::HashMap;
    // Groups by (cell, flight if per flight), then bit-identical keys of different groups
    // joined (union-find, the root the group met first), so that they always pool.
    let mut parent: Vec<usize> = Vec::new();
    let mut members: Vec<Vec<usize>> = Vec::new();
    let mut by_cell: HashMap<([(bool, u64); 3], u32), usize> = HashMap::new();
    let mut by_bits: HashMap<[u64; 3], usize> = HashMap::new();
    fn root(parent: &mut [usize], mut g: usize) -> usize {
        while parent[g] != g {
            parent[g] = parent[parent[g]];
            g = parent[g];
        }
        g
    }
    for (h, (keys, flight)) in hemispheres.enumerate() {
        let f = if pooling.per_flight { flight } else { u32::MAX };
        let g = *by_cell.entry((pooling.cell(keys), f)).or_insert_with(|| {
            parent.push(members.len());
            members.push(Vec::new());
            members.len() - 1
        });
        members[g].push(h);
        match by_bits.entry(keys.map(f64::to_bits)) {
            std::collections::hash_map::Entry::Occupied(o) => {
                let (a, b) = (root(&mut parent, *o.get()), root(&mut parent, g));
                let (lo, hi) = (a.min(b), a.max(b));
                parent[hi] = lo;
            }
            std::collections::hash_map::Entry::Vacant(v) => {
                v.insert(g);
            }
        }
    }
    // Groups are created in order of their first member, so a root precedes the groups
    // joined to it; members merged in index order.
    let mut out: Vec<Vec<usize>> = Vec::new();
    let mut slot: Vec<Option<usize>> = vec![None; members.len()];
    for (g, group) in members.iter().enumerate() {
        let r = root(&mut parent, g);
        let k = *slot[r].get_or_insert_with(|| {
            out.push(Vec::new());
            out.len() - 1
        });
        out[k].extend_from_slice(group);
    }
    for m in &mut out {
        m.sort_unstable();
    }
    out
}

/// The key of each condition (its members' mean key) and the 3-D index over them, in the
/// space of `metric` (the index holds `metric.coordinates` of the keys, scaled).
pub(crate) fn condition_index(
    db: &Database,
    conditions: &[Vec<usize>],
    metric: &KeyMetric,
) -> Result<(KeyIndex, Vec<[f64; 3]>), FootprintError> {
    let keys: Vec<[f64; 3]> = conditions
        .iter()
        .map(|members| condition_key(members.iter().map(|&h| db.hemispheres[h].keys)))
        .collect();
    let coordinates: Vec<[f64; 3]> = keys.iter().map(|&k| metric.coordinates(k)).collect();
    Ok((KeyIndex::build_scaled(&coordinates, metric.scale)?, keys))
}

/// Key of an emission condition: the mean of its members' keys, in member order, as
/// `k₀ + Σ (k_i − k₀) / n` so that bit-identical members give exactly their key.
pub(crate) fn condition_key(mut members: impl Iterator<Item = [f64; 3]>) -> [f64; 3] {
    let Some(first) = members.next() else {
        return [f64::NAN; 3];
    };
    let mut sum = [0.0; 3];
    let mut n = 1.0;
    for k in members {
        for a in 0..3 {
            sum[a] += k[a] - first[a];
        }
        n += 1.0;
    }
    [0, 1, 2].map(|a| first[a] + sum[a] / n)
}

/// The other instants of a condition's flyovers whose directions it may borrow
/// ([`prepare_condition`]): with [`ConditionPooling::per_flight`], every present
/// hemisphere of the members' flyovers, not a member, whose key lies within half a cell of
/// the condition's key on every axis (bit-identical on an axis of size 0), in index order.
pub(crate) fn neighbouring_instants(
    db: &Database,
    members: &[usize],
    pooling: &ConditionPooling,
    present: &(dyn Fn(usize) -> bool + Sync),
) -> Vec<usize> {
    if !pooling.per_flight || members.is_empty() {
        return Vec::new();
    }
    let key = condition_key(members.iter().map(|&h| db.hemispheres[h].keys));
    let sizes = [
        pooling.alpha_deg,
        pooling.thrust_coefficient,
        pooling.advance_ratio,
    ];
    let mut flights: Vec<u32> = members.iter().map(|&h| db.hemispheres[h].flight).collect();
    flights.sort_unstable();
    flights.dedup();
    db.hemispheres
        .iter()
        .enumerate()
        .filter(|&(h, hemi)| {
            flights.binary_search(&hemi.flight).is_ok()
                && members.binary_search(&h).is_err()
                && present(h)
                && (0..3).all(|a| {
                    if sizes[a] > 0.0 {
                        (hemi.keys[a] - key[a]).abs() <= 0.5 * sizes[a]
                    } else {
                        hemi.keys[a].to_bits() == key[a].to_bits()
                    }
                })
        })
        .map(|(h, _)| h)
        .collect()
}

/// The directivity index, `f64` levels and `ln D_s` of the condition made of the database
/// hemispheres `members` (their samples in member order), with the samples of
/// [`neighbouring_instants`] whose directions lie outside the members' coverage after them
/// (`present` says which database hemispheres a leave-one-out fold holds). A pass whose
/// keys cross a cell boundary is two conditions that saw complementary directions (ahead of
/// the array, behind it); each then interpolates among the other's directions where it has
/// none instead of projecting onto its own coverage edge (THEORY.md section 8 §1, "A pass
/// cut by a cell boundary"). Errors name hemisphere `label`.
pub(crate) fn prepare_condition(
    db: &Database,
    members: &[usize],
    label: usize,
    pooling: &ConditionPooling,
    present: &(dyn Fn(usize) -> bool + Sync),
) -> Result<PreparedHemisphere, FootprintError> {
    let n = db.bands.len();
    let build = |points: &[[f64; 2]]| {
        DirectivityIndex::build(points).map_err(|source| FootprintError::DirectivityIndex {
            hemisphere: label,
            source,
        })
    };
    let mut samples: Vec<&crate::database::DirectivitySample> = members
        .iter()
        .flat_map(|&h| db.hemispheres[h].samples.iter())
        .collect();
    let mut origin: Vec<(u32, u32)> = members
        .iter()
        .flat_map(|&h| (0..db.hemispheres[h].samples.len()).map(move |k| (h as u32, k as u32)))
        .collect();
    let mut points: Vec<[f64; 2]> = samples
        .iter()
        .map(|s| s.direction().plane_point())
        .collect();
    let mut index = build(&points)?;
    // The directions beyond the members' coverage that the flyover measured at instants
    // within half a cell of the condition's key (a pass whose keys cross a cell boundary
    // is two conditions that saw complementary directions).
    let mut located = crate::interpolation::directivity_index::DirectionWeights::default();
    let before = samples.len();
    for h in neighbouring_instants(db, members, pooling, present) {
        for (k, s) in db.hemispheres[h].samples.iter().enumerate() {
            let p = s.direction().plane_point();
            index.locate_into(p, &mut located);
            if located.outside && located.distance_deg > 0.0 {
                samples.push(s);
                points.push(p);
                origin.push((h as u32, k as u32));
            }
        }
    }
    if samples.len() > before {
        index = build(&points)?;
    }
    let mut levels_db = Vec::with_capacity(samples.len() * n);
    for s in &samples {
        if s.levels_db.len() != n {
            return Err(FootprintError::Input(format!(
                "hemisphere {label}: a sample has {} levels for {n} bands",
                s.levels_db.len()
            )));
        }
        push_prepared_levels(&mut levels_db, &s.levels_db);
    }
    let ln_doppler = samples
        .iter()
        .map(|s| {
            let d = s.doppler_factor as f64;
            if d.is_finite() && d > 0.0 {
                d.ln()
            } else {
                0.0
            }
        })
        .collect();
    Ok(PreparedHemisphere {
        index: Arc::new(index),
        origin,
        levels_db,
        ln_doppler,
        points,
        flight: db.hemispheres[members[0]].flight,
    })
}

/// Appends a sample's band levels to a prepared condition's sample-major levels, every
/// level that is not finite as NaN (no data).
pub(crate) fn push_prepared_levels(levels_db: &mut Vec<f32>, sample_levels: &[f32]) {
    levels_db.extend(
        sample_levels
            .iter()
            .map(|&l| if l.is_finite() { l } else { f32::NAN }),
    );
}

/// The rule that fills a condition's directions outside its own coverage from the
/// conditions nearest to it in key space (THEORY.md section 8 §2, "Directions across
/// hemispheres"). hemiprint's own rule: the seed tool (DLR paper, section on the
/// interpolation) projects a direction outside a sphere's triangulation onto it; the
/// fade, the weights and the shape transfer below are stated here, not taken from a source.
///
/// A hemisphere is measured only in the directions its microphones saw; a direction
/// beyond that coverage (late in a recording, θ3 towards the horizon) would otherwise be
/// projected onto the coverage edge, although other flights of nearby keys, flown at
/// other heights or lateral offsets, did measure it. For condition `c` and plane direction
/// `p` at distance `d_c(p)` (degrees) outside its coverage, with fades
/// `b = clamp(1 − d/δ, 0, 1)` (1 inside a coverage):
///
/// - `q`: the point of `c`'s coverage edge its projection takes (the own value there,
///   `E_c(q)`, is what the projection alone would give);
/// - each neighbour's term `E_c(q) + E_j(p) − E_j(q)`: the neighbour supplies the change of
///   the directivity from the edge to `p`, the level stays `c`'s own (a neighbour at
///   another key, or flown on another day, differs in level more than in shape);
/// - fades `b_j = min(b_j(p), b_j(q))`, the neighbours' coverage `C = max_j b_j`, their
///   weights `g_j b_j / Σ g_k b_k` (`g_j` the key-distance weights below);
/// - the value: weights `ω_c = b_c + (1 − b_c)(1 − C)` on `E_c` (own, possibly projected)
///   and `ω_j = (1 − b_c) C g_j b_j / Σ g_k b_k` on each neighbour's term (they sum to 1),
///   blended by the one rule of [`crate::interpolation::blend`]; `ln D_s` likewise; the
///   remaining extrapolation distance `Σ ω d`, the extrapolated share `e = Σ ω (1 − b)`.
///
/// Every weight is continuous in `p` (where the neighbours' blend changes its members
/// their weight is 0, and where `C` falls to 0 the neighbours' total weight does), inside
/// the own coverage the value is `c`'s own, a direction covered by a neighbour takes its
/// directivity over one fade width, and a direction no neighbour covers keeps `c`'s
/// projection.
///
/// The fill neighbours of `c` are the [`FILL_NEIGHBOURS`] conditions of other flights
/// nearest to `c` in the key index's normalised space, with inverse-square weights
/// `g_j ∝ 1/(r_j² + r₀²)` summing to 1. A direction whose extrapolated share
/// `e = Σ ω (1 − b)` exceeds [`DirectionFill::EXTRAPOLATED_SHARE`] is flagged as outside
/// the coverage (without neighbours: more than half a fade width outside its own).
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct DirectionFill;

impl DirectionFill {
    /// Fade width `δ` of a coverage edge in the directivity plane, degrees: a direction
    /// this far outside a hemisphere's coverage no longer takes the hemisphere's own
    /// projection when a neighbour covers it (about the spacing of an array's microphones
    /// seen from a flyover at 100-150 m).
    pub(crate) const FADE_DEG: f64 = 10.0;
    /// Extrapolated share `e = Σ ω (1 − b)` of a direction's value (each contribution
    /// counted by how far it lies into its fade, 0 inside a coverage, 1 a fade width out)
    /// above which the direction counts as extrapolated in the coverage flags: more than
    /// half. `e` is continuous in the direction, so the tabulated carpet's nearest-node
    /// flag agrees with the per-path one except within a grid cell of where `e` = ½.
    pub(crate) const EXTRAPOLATED_SHARE: f64 = 0.5;
    /// Distance `r₀` (normalised key units) that keeps the weight of a neighbour at the
    /// same key finite.
    pub(crate) const R0: f64 = 0.02;

    /// Fade `b = clamp(1 − d/δ, 0, 1)` of a direction `d` degrees outside a coverage.
    pub(crate) fn fade(distance_deg: f64) -> f64 {
        (1.0 - distance_deg / Self::FADE_DEG).clamp(0.0, 1.0)
    }
}

/// How many other-flight conditions a condition's directions are filled from.
pub(crate) const FILL_NEIGHBOURS: usize = 8;

/// The fill neighbours of every condition (see [`DirectionFill`]): for condition `c`, up
/// to [`FILL_NEIGHBOURS`] `(condition, g)` of other flights, nearest first in `normalised`
/// key distance (ties by index), `g` summing to 1. Each condition's are found when first
/// asked for ([`FillNeighbours::of`]): a prediction fills the directions of the few
/// conditions its keys and directions reach, and a leave-one-out fold or a key-metric
/// candidate builds a predictor per held-out flyover.
#[derive(Debug)]
pub(crate) struct FillNeighbours {
    tree: rstar::RTree<rstar::primitives::GeomWithData<[f64; 3], usize>>,
    normalised: Vec<[f64; 3]>,
    flights: Vec<u32>,
    found: Vec<std::sync::OnceLock<Vec<(u32, f64)>>>,
}

impl FillNeighbours {
    /// The neighbours of the conditions at `normalised` keys, flown in `flights`.
    pub(crate) fn new(normalised: Vec<[f64; 3]>, flights: Vec<u32>) -> FillNeighbours {
        use rstar::primitives::GeomWithData;
        let tree = rstar::RTree::bulk_load(
            normalised
                .iter()
                .enumerate()
                .map(|(i, &k)| GeomWithData::new(k, i))
                .collect(),
        );
        let found = (0..normalised.len()).map(|_| Default::default()).collect();
        FillNeighbours {
            tree,
            normalised,
            flights,
            found,
        }
    }

    /// No condition has neighbours (a database of another kind).
    pub(crate) fn none() -> FillNeighbours {
        FillNeighbours::new(Vec::new(), Vec::new())
    }

    /// The fill neighbours `(condition, g)` of condition `c` (empty for an unknown one).
    pub(crate) fn of(&self, c: usize) -> &[(u32, f64)] {
        match self.found.get(c) {
            Some(cell) => cell.get_or_init(|| self.find(c)),
            None => &[],
        }
    }

    fn find(&self, c: usize) -> Vec<(u32, f64)> {
        let key = self.normalised[c];
        let mut near: Vec<(f64, usize)> = Vec::with_capacity(FILL_NEIGHBOURS + 1);
        // The tree yields nearest first; read on through the K-th distance so that ties
        // there are broken by index (the sort), not by the tree's order.
        for n in self.tree.nearest_neighbor_iter_with_distance_2(key) {
            let (j, d2) = (n.0.data, n.1);
            if near.len() >= FILL_NEIGHBOURS && d2 > near[FILL_NEIGHBOURS - 1].0 {
                break;
            }
            if self.flights[j] != self.flights[c] {
                near.push((d2, j));
            }
        }
        near.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
        near.truncate(FILL_NEIGHBOURS);
        let w: Vec<f64> = near
            .iter()
            .map(|&(d2, _)| 1.0 / (d2 + DirectionFill::R0 * DirectionFill::R0))
            .collect();
        let total: f64 = w.iter().sum();
        near.iter()
            .zip(&w)
            .map(|(&(_, j), &wj)| (j as u32, wj / total))
            .collect()
    }
}
