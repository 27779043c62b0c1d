//! The emission field of one flyover: the rotor source physics evaluated at a few *state
//! nodes* in emission time, each on the directions the microphones actually need, and
//! interpolated in between. This is what makes the generator fast enough (README "Speed").
//!
//! **State nodes.** The operating state (thrust, μ, α_TPP, TPP rates) is sampled on the
//! fine emission grid; a new node is opened whenever the state has moved from the last
//! node by more than [`NodeTolerances`] (or after `max_gap_s`), so a steady flyover needs
//! one node and a fast pitch-up one every few tenths of a second. The source is evaluated
//! at each node's time with the whole state history (FRAME-D wake).
//!
//! **Direction grid.** At a node, the source is evaluated on the vertices of a square grid
//! of spacing `cell_deg` in the directivity plane `(θ3 cos φ3, θ3 sin φ3)` of FORMAT.md,
//! but only on the cells that some microphone's emission direction crosses while this node
//! is one of the two that bracket the emission instant. A level at any direction is the
//! bilinear interpolation (in dB) within its cell, and between the two bracketing nodes the
//! linear interpolation in emission time (in dB). This is the generator's own field
//! computation per flyover, not a look-up by (α_TPP, C_T, μ): nodes are never shared between
//! flyovers and carry the full state history.
//!
//! Levels are stored at 1 m (the source's far field extrapolated back), split into the
//! tail-rotor part and the rest, so that the `sideslip` truth can act on the tail rotor.

use hemiprint::acoustics::bands::BandGrid;
use hemiprint::geometry::{Directivity, directivity_of_body_vector};
use hemiprint::source::{RotorOperatingState, SourceError, StateHistory};
use nalgebra::Vector3;
use rotor_radiation::emission::{HelicopterSources, SourceOptions, emission_total_band_levels};
use std::collections::BTreeMap;

/// When a new state node is opened.
#[derive(Debug, Clone, Copy, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct NodeTolerances {
    /// Largest change of α_TPP between nodes, degrees.
    pub alpha_deg: f64,
    /// Largest change of the advance ratio.
    pub advance_ratio: f64,
    /// Largest relative change of the thrust.
    pub thrust_rel: f64,
    /// Largest change of the TPP pitch or roll rate, deg/s.
    pub rate_deg_s: f64,
    /// Largest change of the sideslip, degrees.
    pub sideslip_deg: f64,
    /// Longest time between nodes, s.
    pub max_gap_s: f64,
    /// Direction grid spacing in the directivity plane, degrees.
    pub cell_deg: f64,
}

impl Default for NodeTolerances {
    fn default() -> Self {
        NodeTolerances {
            alpha_deg: 1.5,
            advance_ratio: 0.02,
            thrust_rel: 0.05,
            rate_deg_s: 6.0,
            sideslip_deg: 3.0,
            max_gap_s: 60.0,
            cell_deg: 12.0,
        }
    }
}

/// Largest normalised change between two states: each criterion of `tol` divided by its
/// tolerance (so 1 is "at tolerance").
fn state_distance(
    a: &RotorOperatingState,
    b: &RotorOperatingState,
    dt_s: f64,
    tol: &NodeTolerances,
) -> f64 {
    let deg = |x: f64| x.to_degrees().abs();
    [
        deg(b.tpp_angle_of_attack_rad - a.tpp_angle_of_attack_rad) / tol.alpha_deg,
        (b.advance_ratio - a.advance_ratio).abs() / tol.advance_ratio,
        (b.thrust_n - a.thrust_n).abs() / (tol.thrust_rel * a.thrust_n.max(1.0)),
        deg(b.tpp_pitch_rate_rad_s - a.tpp_pitch_rate_rad_s) / tol.rate_deg_s,
        deg(b.tpp_roll_rate_rad_s - a.tpp_roll_rate_rad_s) / tol.rate_deg_s,
        deg(b.sideslip_rad - a.sideslip_rad) / tol.sideslip_deg,
        dt_s / tol.max_gap_s,
    ]
    .into_iter()
    .fold(0.0, f64::max)
}

/// Indices (into the fine emission grid) of the state nodes.
///
/// Walking the instants, a node is opened at the last instant still within tolerance of
/// the previous node. So that the linear interpolation between two nodes never spreads a
/// change over a long quiet stretch, the last instant still within a quarter of the
/// tolerance (the onset of the change) becomes a node as well when the quiet stretch is more
/// than twice as long as the change (a manoeuvre starting; not a steady ramp).
pub fn select_nodes(
    times_s: &[f64],
    states: &[RotorOperatingState],
    tol: &NodeTolerances,
) -> Vec<usize> {
    let n = states.len();
    if n == 0 {
        return vec![];
    }
    let mut nodes = vec![0usize];
    let mut last = 0usize;
    let mut quiet = 0usize;
    for i in 1..n {
        let d = state_distance(&states[last], &states[i], times_s[i] - times_s[last], tol);
        if d <= 0.25 {
            quiet = i;
        }
        if d > 1.0 {
            let k = if i - 1 > last { i - 1 } else { i };
            // Only when the change is concentrated after a quiet stretch (not on a ramp).
            if quiet > last && quiet < k && quiet - last > 2 * (k - quiet) {
                nodes.push(quiet);
            }
            nodes.push(k);
            last = k;
            quiet = k;
        }
    }
    // A state that never left the tolerances needs one node for the whole flyover; else the
    // last instant closes the last interval.
    if nodes.len() > 1 && *nodes.last().expect("one node") != n - 1 {
        nodes.push(n - 1);
    }
    nodes
}

/// One node's evaluated directions: grid vertex → (rest, tail) band levels at 1 m, dB.
struct NodeGrid {
    values: BTreeMap<(i32, i32), (Vec<f64>, Vec<f64>)>,
}

/// The field of one flyover.
pub struct EmissionField {
    node_times_s: Vec<f64>,
    nodes: Vec<NodeGrid>,
    cell_deg: f64,
    /// Number of source evaluations (directions × nodes) it took.
    pub evaluations: usize,
}

/// Levels at 1 m towards one direction at one instant.
#[derive(Debug, Clone, PartialEq)]
pub struct EmittedLevels {
    /// Everything but the tail rotor, dB.
    pub rest_db: Vec<f64>,
    /// Tail rotor, dB.
    pub tail_db: Vec<f64>,
}

fn plane_cell(d: &Directivity, cell: f64) -> (i32, i32, f64, f64) {
    let [u, v] = d.plane_point();
    let (x, y) = (u / cell, v / cell);
    let (i, j) = (x.floor(), y.floor());
    (i as i32, j as i32, x - i, y - j)
}

impl EmissionField {
    /// Builds the field: `directions[m][i]` is the emission direction (H frame) towards
    /// microphone `m` at fine instant `i` (`None` where the microphone is not simulated).
    /// With `count_only` the source is not called (levels 0 dB): for cost estimates.
    #[allow(clippy::too_many_arguments)]
    pub fn build(
        sources: &HelicopterSources,
        history: &StateHistory,
        times_s: &[f64],
        nodes: &[usize],
        directions: &[Vec<Option<Vector3<f64>>>],
        grid: &BandGrid,
        options: &SourceOptions,
        cell_deg: f64,
        count_only: bool,
    ) -> Result<EmissionField, SourceError> {
        let mut grids = Vec::with_capacity(nodes.len());
        let mut evaluations = 0;
        for (k, &node) in nodes.iter().enumerate() {
            // Instants this node brackets (the whole flyover for a single node).
            let lo = if k > 0 { nodes[k - 1] } else { 0 };
            let hi = if k + 1 < nodes.len() {
                nodes[k + 1]
            } else {
                times_s.len() - 1
            };
            let mut needed: BTreeMap<(i32, i32), ()> = BTreeMap::new();
            for per_mic in directions {
                for d in per_mic[lo..=hi].iter().flatten() {
                    let (i, j, _, _) = plane_cell(&directivity_of_body_vector(d), cell_deg);
                    for (di, dj) in [(0, 0), (1, 0), (0, 1), (1, 1)] {
                        needed.insert((i + di, j + dj), ());
                    }
                }
            }
            let keys: Vec<(i32, i32)> = needed.into_keys().collect();
            let dirs: Vec<Vector3<f64>> = keys
                .iter()
                .map(|&(i, j)| {
                    Directivity::from_plane_point(i as f64 * cell_deg, j as f64 * cell_deg)
                        .unit_vector_body()
                })
                .collect();
            let mut values = BTreeMap::new();
            if count_only {
                evaluations += dirs.len();
                let zero = (vec![0.0; grid.len()], vec![0.0; grid.len()]);
                values = keys.into_iter().map(|k| (k, zero.clone())).collect();
            } else if !dirs.is_empty() {
                let out = emission_total_band_levels(
                    sources,
                    history,
                    times_s[node],
                    &dirs,
                    1.0,
                    grid,
                    options,
                )?;
                evaluations += dirs.len();
                for (n, key) in keys.into_iter().enumerate() {
                    let tail = out.tail_rotor_db[n].clone();
                    let rest: Vec<f64> = out.total_db[n]
                        .iter()
                        .zip(&tail)
                        .map(|(t, r)| {
                            let e = 10f64.powf(t / 10.0) - 10f64.powf(r / 10.0);
                            10.0 * e.max(1e-10).log10()
                        })
                        .collect();
                    values.insert(key, (rest, tail));
                }
            }
            grids.push(NodeGrid { values });
        }
        Ok(EmissionField {
            node_times_s: nodes.iter().map(|&i| times_s[i]).collect(),
            nodes: grids,
            cell_deg,
            evaluations,
        })
    }

    fn at_node(&self, k: usize, d: &Directivity, bands: usize) -> Option<EmittedLevels> {
        let (i, j, fx, fy) = plane_cell(d, self.cell_deg);
        let g = &self.nodes[k].values;
        let corners = [
            (g.get(&(i, j))?, (1.0 - fx) * (1.0 - fy)),
            (g.get(&(i + 1, j))?, fx * (1.0 - fy)),
            (g.get(&(i, j + 1))?, (1.0 - fx) * fy),
            (g.get(&(i + 1, j + 1))?, fx * fy),
        ];
        let mut rest = vec![0.0; bands];
        let mut tail = vec![0.0; bands];
        for ((r, t), w) in corners {
            for b in 0..bands {
                rest[b] += w * r[b];
                tail[b] += w * t[b];
            }
        }
        Some(EmittedLevels {
            rest_db: rest,
            tail_db: tail,
        })
    }

    /// Levels at 1 m towards body direction `d` at emission time `t_s`; `None` if the
    /// direction was not prepared (a direction not announced to [`EmissionField::build`]).
    pub fn levels(&self, t_s: f64, d: &Vector3<f64>, bands: usize) -> Option<EmittedLevels> {
        let dir = directivity_of_body_vector(d);
        let n = self.node_times_s.len();
        let k = self
            .node_times_s
            .partition_point(|&t| t <= t_s)
            .saturating_sub(1)
            .min(n.saturating_sub(2));
        if n == 1 {
            return self.at_node(0, &dir, bands);
        }
        let (t0, t1) = (self.node_times_s[k], self.node_times_s[k + 1]);
        let w = ((t_s - t0) / (t1 - t0)).clamp(0.0, 1.0);
        let a = self.at_node(k, &dir, bands)?;
        let b = self.at_node(k + 1, &dir, bands)?;
        let mix = |x: &[f64], y: &[f64]| -> Vec<f64> {
            x.iter()
                .zip(y)
                .map(|(p, q)| p * (1.0 - w) + q * w)
                .collect()
        };
        Some(EmittedLevels {
            rest_db: mix(&a.rest_db, &b.rest_db),
            tail_db: mix(&a.tail_db, &b.tail_db),
        })
    }
}
