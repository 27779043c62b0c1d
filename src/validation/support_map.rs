//! The support map of a database: where in key space and in direction it is thin, and the
//! flights that would fill it (`hemiprint inspect DB --support`).
//!
//! Support is measured as leave-one-out measures it, without the propagation: each flyover
//! is held out of the database (in the database's own key metric) and its directivity
//! samples are interpolated from the others at their keys and directions
//! ([`super::key_metric`], the same evaluation that chooses the metric). Per flyover this
//! gives the rms over microphones of the SEL-proxy error (`10 lg Σ E` over the samples
//! within 10 dB of each microphone's peak, `E` the A-weighted received energy under
//! spherical spreading); per direction cell (θ3 bands 0-30-60-80-90° × φ3 quadrants
//! centred ahead, left, behind, right, as in the diagnosis) the rms of the sample errors
//! `10 lg(E_interpolated / E_measured)` and the number of flyovers that measured it.
//!
//! The plan follows stated rules:
//!
//! - a flyover is **thin** when its SEL-proxy rms exceeds both [`THIN_FLOOR_DB`] and
//!   [`THIN_RATIO`] times the median over flyovers; for each (worst first, at most
//!   [`MAX_SUGGESTIONS`]) the plan repeats its condition (airspeed, flight-path angle,
//!   mass, its mean over the flyover's hemispheres) on another day, and adds one between it
//!   and its nearest other flyover in key space (the midpoint of the two conditions), so
//!   that neighbouring keys bracket it;
//! - a direction cell is **thin** when fewer than [`MIN_COVERING_FLYOVERS`] flyovers
//!   measured it or its error rms exceeds both floors as above; the plan gives the
//!   microphone placement that sees it from the campaign's median hub height `h`: lateral
//!   offsets `h tan θ3` for the left and right quadrants, recordings that start (ahead) or
//!   end (behind) `h tan θ3` from the overhead point for the others (θ3 capped at 85°).

use super::ValidationError;
use super::diagnosis::{SIDES, THETA_EDGES, direction_cell};
use super::key_metric::for_each_held_out_sample;
use super::residuals::error_statistics;
use crate::acoustics::levels::db_from_energy;
use crate::database::{Database, KeyMetric};
use crate::footprint::PredictorParts;
use crate::interpolation::KeyNormalisation;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};

/// A flyover is thin above this SEL-proxy rms, dB (and [`THIN_RATIO`] × the median).
pub const THIN_FLOOR_DB: f64 = 1.0;
/// A flyover or direction cell is thin above this multiple of the median rms.
pub const THIN_RATIO: f64 = 1.5;
/// A direction cell measured by fewer flyovers is thin.
pub const MIN_COVERING_FLYOVERS: usize = 3;
/// At most this many flights are suggested for key space, and as many for directions.
pub const MAX_SUGGESTIONS: usize = 8;

/// Number of θ3 bands below 90° (the diagnosis's bands: 0-30-60-80-90°).
const BANDS: usize = THETA_EDGES.len();

/// The support of one flyover.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlightSupport {
    /// Flyover id.
    pub id: String,
    /// Its description.
    pub description: String,
    /// Mean airspeed over its hemispheres, m/s.
    pub airspeed_m_s: f64,
    /// Mean air-relative flight-path angle, degrees.
    pub flight_path_angle_deg: f64,
    /// Mass, kg.
    pub mass_kg: f64,
    /// Mean hub height over its hemispheres, m.
    pub height_m: f64,
    /// Mean key (α_TPP deg, C_T, μ).
    pub key: [f64; 3],
    /// The nearest other flyover in the key index's space and the distance (index units).
    pub nearest: Option<(String, f64)>,
    /// RMS over microphones of the held-out SEL-proxy error, dB (NaN without any).
    pub sel_rms_db: f64,
    /// Mean of the same, dB.
    pub sel_mean_db: f64,
    /// Microphones compared.
    pub pairs: usize,
}

/// The support of one direction cell.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct DirectionSupport {
    /// θ3 band, degrees.
    pub theta3_deg: [f64; 2],
    /// φ3 quadrant: ahead, left, behind or right.
    pub side: String,
    /// Flyovers with a sample in the cell.
    pub flyovers: usize,
    /// Samples in the cell.
    pub samples: usize,
    /// RMS of the held-out sample errors in the cell, dB (NaN without any).
    pub error_rms_db: f64,
    /// Mean of the same, dB.
    pub error_mean_db: f64,
}

/// One flight of the suggested test matrix.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SuggestedFlight {
    /// What to fly.
    pub fly: String,
    /// Why.
    pub because: String,
    /// (airspeed m/s, flight-path angle deg) of the in-between flight of a key-space
    /// suggestion.
    pub between: Option<[f64; 2]>,
    /// The flyover a key-space suggestion repeats.
    #[serde(default)]
    pub repeats: Option<String>,
}

/// The support map (module documentation).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SupportMap {
    /// The key metric the support was measured in (the database's).
    pub metric: KeyMetric,
    /// Median over flyovers of the SEL-proxy rms, dB.
    pub median_sel_rms_db: f64,
    /// Per flyover, in database order.
    pub flights: Vec<FlightSupport>,
    /// Per direction cell.
    pub directions: Vec<DirectionSupport>,
    /// The suggested flights: key space first, then directions.
    pub plan: Vec<SuggestedFlight>,
}

/// The direction cell of a sample below 90° ([`direction_cell`]: θ3 band, φ3 quadrant).
fn cell_below_horizon(theta3_deg: f64, phi3_deg: f64) -> Option<(usize, usize)> {
    let [band, side] = direction_cell(theta3_deg, phi3_deg);
    (band < BANDS).then_some((band, side))
}

/// The lower edge of θ3 band `band`, deg.
fn band_floor_deg(band: usize) -> f64 {
    if band == 0 {
        0.0
    } else {
        THETA_EDGES[band - 1]
    }
}

/// The median of the finite values of `v` (NaN when none).
pub(super) fn median(mut v: Vec<f64>) -> f64 {
    v.retain(|x| x.is_finite());
    if v.is_empty() {
        return f64::NAN;
    }
    v.sort_by(f64::total_cmp);
    let n = v.len();
    if n % 2 == 1 {
        v[n / 2]
    } else {
        0.5 * (v[n / 2 - 1] + v[n / 2])
    }
}

/// Per held-out flyover: per microphone (Σ E measured, Σ E interpolated) and the sample
/// errors per direction cell.
struct FoldResult {
    pairs: Vec<[f64; 2]>,
    cells: Vec<(usize, usize, f64)>,
}

/// Measures the support of the database of `parts` (its conditions pooled as the
/// predictions pool them) in key metric `metric`, and plans the flights that would fill it
/// (module documentation). Errors with fewer than two flyovers.
pub fn support_map(
    parts: &PredictorParts,
    metric: &KeyMetric,
) -> Result<SupportMap, ValidationError> {
    let db = parts.database();
    if db.flights.len() < 2 {
        return Err(ValidationError::TooFewFlyovers {
            grain: "support".into(),
            flyovers: db.flights.len(),
        });
    }
    let metric = *metric;
    let mics = db.microphones.len();
    let folds: Vec<FoldResult> = (0..db.flights.len() as u32)
        .into_par_iter()
        .map(|f| {
            let mut pairs = vec![[0.0; 2]; mics];
            let mut cells = Vec::new();
            for_each_held_out_sample(parts, &metric, f, |s, measured, interpolated| {
                if let Some(p) = pairs.get_mut(s.mic as usize) {
                    p[0] += measured;
                    p[1] += interpolated;
                }
                if interpolated > 0.0
                    && let Some((b, q)) = cell_below_horizon(s.theta3_deg as f64, s.phi3_deg as f64)
                {
                    cells.push((b, q, db_from_energy(interpolated / measured)));
                }
            });
            FoldResult { pairs, cells }
        })
        .collect();

    let nearest = nearest_flights(db, &metric)?;
    let mut flights = Vec::with_capacity(db.flights.len());
    for (f, record) in db.flights.iter().enumerate() {
        let members: Vec<_> = db
            .hemispheres
            .iter()
            .filter(|h| h.flight as usize == f)
            .collect();
        let n = members.len().max(1) as f64;
        let mean = |g: &dyn Fn(&crate::database::Hemisphere) -> f64| {
            members.iter().map(|h| g(h)).sum::<f64>() / n
        };
        let errors: Vec<f64> = folds[f]
            .pairs
            .iter()
            .filter(|p| p[0] > 0.0 && p[1] > 0.0)
            .map(|p| db_from_energy(p[1] / p[0]))
            .collect();
        let stats = error_statistics(&errors);
        flights.push(FlightSupport {
            id: record.id.clone(),
            description: record.description.clone(),
            airspeed_m_s: mean(&|h| h.state.airspeed_m_s),
            flight_path_angle_deg: mean(&|h| h.state.flight_path_angle_deg),
            mass_kg: record.mass_kg,
            height_m: mean(&|h| h.state.position_m[2]),
            key: [0, 1, 2].map(|k| mean(&|h| h.keys[k])),
            nearest: nearest[f].map(|(g, d)| (db.flights[g].id.clone(), d)),
            sel_rms_db: stats.rms_db,
            sel_mean_db: stats.mean_db,
            pairs: errors.len(),
        });
    }

    // Direction cells: the held-out errors, and which flyovers measured each cell.
    let cells = BANDS;
    let mut errors: Vec<Vec<f64>> = vec![Vec::new(); cells * 4];
    let mut covering: Vec<Vec<bool>> = vec![vec![false; db.flights.len()]; cells * 4];
    let mut samples = vec![0usize; cells * 4];
    for h in &db.hemispheres {
        for s in h.samples.iter() {
            if let Some((b, q)) = cell_below_horizon(s.theta3_deg as f64, s.phi3_deg as f64) {
                covering[b * 4 + q][h.flight as usize] = true;
                samples[b * 4 + q] += 1;
            }
        }
    }
    for fold in &folds {
        for &(b, q, e) in &fold.cells {
            errors[b * 4 + q].push(e);
        }
    }
    let directions: Vec<DirectionSupport> = (0..cells * 4)
        .map(|c| {
            let stats = error_statistics(&errors[c]);
            DirectionSupport {
                theta3_deg: [band_floor_deg(c / 4), THETA_EDGES[c / 4]],
                side: SIDES[c % 4].to_string(),
                flyovers: covering[c].iter().filter(|&&x| x).count(),
                samples: samples[c],
                error_rms_db: stats.rms_db,
                error_mean_db: stats.mean_db,
            }
        })
        .collect();

    let median_sel_rms_db = median(flights.iter().map(|f| f.sel_rms_db).collect());
    let height = median(
        db.hemispheres
            .iter()
            .map(|h| h.state.position_m[2])
            .collect(),
    );
    let mut plan = flight_plan(&flights, median_sel_rms_db);
    plan.extend(direction_plan(&directions, height));
    Ok(SupportMap {
        metric,
        median_sel_rms_db,
        flights,
        directions,
        plan,
    })
}

/// For each flyover, the nearest hemisphere of another flyover in the key index's space
/// (over all pairs of their hemispheres): `(flyover, distance)`.
fn nearest_flights(
    db: &Database,
    metric: &KeyMetric,
) -> Result<Vec<Option<(usize, f64)>>, ValidationError> {
    use rstar::RTree;
    use rstar::primitives::GeomWithData;
    let coordinates: Vec<[f64; 3]> = db
        .hemispheres
        .iter()
        .map(|h| metric.coordinates(h.keys))
        .collect();
    // The key index's space: normalised coordinates times the metric's factors.
    let normalisation = KeyNormalisation::from_keys(&coordinates)
        .map_err(|e| ValidationError::Option(format!("key index: {e}")))?;
    let points: Vec<[f64; 3]> = coordinates
        .iter()
        .map(|&c| {
            let n = normalisation.normalised_key(c);
            [0, 1, 2].map(|k| n[k] * metric.scale[k])
        })
        .collect();
    let tree: RTree<GeomWithData<[f64; 3], u32>> = RTree::bulk_load(
        points
            .iter()
            .zip(&db.hemispheres)
            .map(|(&p, h)| GeomWithData::new(p, h.flight))
            .collect(),
    );
    let mut best: Vec<Option<(usize, f64)>> = vec![None; db.flights.len()];
    for (p, h) in points.iter().zip(&db.hemispheres) {
        let Some(other) = tree.nearest_neighbor_iter(*p).find(|o| o.data != h.flight) else {
            continue;
        };
        let q = other.geom();
        let d = ((p[0] - q[0]).powi(2) + (p[1] - q[1]).powi(2) + (p[2] - q[2]).powi(2)).sqrt();
        let slot = &mut best[h.flight as usize];
        // Ties broken by the lower flyover index, for determinism.
        if slot.is_none_or(|(g, e)| d < e || (d == e && (other.data as usize) < g)) {
            *slot = Some((other.data as usize, d));
        }
    }
    Ok(best)
}

/// The key-space part of the plan (module documentation).
fn flight_plan(flights: &[FlightSupport], median_rms: f64) -> Vec<SuggestedFlight> {
    let threshold = THIN_FLOOR_DB.max(THIN_RATIO * median_rms);
    let mut thin: Vec<&FlightSupport> = flights
        .iter()
        .filter(|f| f.sel_rms_db > threshold)
        .collect();
    thin.sort_by(|a, b| b.sel_rms_db.total_cmp(&a.sel_rms_db));
    thin.truncate(MAX_SUGGESTIONS);
    thin.into_iter()
        .map(|f| {
            let near = f
                .nearest
                .as_ref()
                .and_then(|(id, d)| flights.iter().find(|g| &g.id == id).map(|g| (g, *d)));
            let mut fly = format!(
                "repeat {} at {:.0} m/s, flight-path angle {:+.1} deg, {:.0} kg (as {}) on another day",
                f.description, f.airspeed_m_s, f.flight_path_angle_deg, f.mass_kg, f.id
            );
            if let Some((g, _)) = near {
                fly.push_str(&format!(
                    ", and once between it and {} ({:.0} m/s, {:+.1} deg): {:.0} m/s, {:+.1} deg, {:.0} kg",
                    g.id,
                    g.airspeed_m_s,
                    g.flight_path_angle_deg,
                    0.5 * (f.airspeed_m_s + g.airspeed_m_s),
                    0.5 * (f.flight_path_angle_deg + g.flight_path_angle_deg),
                    0.5 * (f.mass_kg + g.mass_kg)
                ));
            }
            let because = format!(
                "held out, its emission is interpolated from the others to {:.2} dB rms \
                 (SEL proxy, mean {:+.2} dB; median of the flyovers {:.2} dB){}",
                f.sel_rms_db,
                f.sel_mean_db,
                median_rms,
                near.map_or(String::new(), |(g, d)| format!(
                    "; its nearest flyover in key space is {} at {d:.3}",
                    g.id
                ))
            );
            SuggestedFlight {
                fly,
                because,
                repeats: Some(f.id.clone()),
                between: near.map(|(g, _)| {
                    [
                        0.5 * (f.airspeed_m_s + g.airspeed_m_s),
                        0.5 * (f.flight_path_angle_deg + g.flight_path_angle_deg),
                    ]
                }),
            }
        })
        .collect()
}

/// The direction part of the plan (module documentation).
fn direction_plan(directions: &[DirectionSupport], height_m: f64) -> Vec<SuggestedFlight> {
    let median_rms = median(directions.iter().map(|d| d.error_rms_db).collect());
    let threshold = THIN_FLOOR_DB.max(THIN_RATIO * median_rms);
    let mut thin: Vec<&DirectionSupport> = directions
        .iter()
        .filter(|d| d.flyovers < MIN_COVERING_FLYOVERS || d.error_rms_db > threshold)
        .collect();
    thin.sort_by_key(|d| d.flyovers);
    thin.truncate(MAX_SUGGESTIONS);
    let h = if height_m.is_finite() && height_m > 0.0 {
        height_m
    } else {
        150.0
    };
    thin.into_iter()
        .map(|d| {
            let [lo, hi] = d.theta3_deg;
            let near = h * lo.min(85.0).to_radians().tan();
            let far = h * hi.min(85.0).to_radians().tan();
            let fly = match d.side.as_str() {
                "left" | "right" => format!(
                    "passes at {h:.0} m with microphones {near:.0} to {far:.0} m to the {} of the track",
                    d.side
                ),
                "ahead" => format!(
                    "passes at {h:.0} m recorded from {far:.0} m before the microphones (the \
                     helicopter approaching: theta3 {lo:.0} to {hi:.0} deg ahead)"
                ),
                _ => format!(
                    "passes at {h:.0} m recorded until {far:.0} m beyond the microphones (theta3 \
                     {lo:.0} to {hi:.0} deg behind)"
                ),
            };
            let because = format!(
                "directions theta3 {lo:.0} .. {hi:.0} deg, {}: measured by {} flyovers \
                 ({} samples), held-out error {:.2} dB rms (mean {:+.2} dB)",
                d.side, d.flyovers, d.samples, d.error_rms_db, d.error_mean_db
            );
            SuggestedFlight {
                fly,
                because,
                between: None,
                repeats: None,
            }
        })
        .collect()
}

impl SupportMap {
    /// Plain-text form: the flyovers worst first, the direction cells, the plan.
    pub fn to_text(&self) -> String {
        let mut s = format!(
            "support (leave-one-flyover-out at the emission, key metric {}; median SEL-proxy rms {:.2} dB)\n",
            self.metric, self.median_sel_rms_db
        );
        s.push_str(
            "flyover      SEL rms  mean     V m/s  gamma deg  mass kg  nearest (distance)  description\n",
        );
        let mut order: Vec<&FlightSupport> = self.flights.iter().collect();
        order.sort_by(|a, b| b.sel_rms_db.total_cmp(&a.sel_rms_db));
        for f in order {
            s.push_str(&format!(
                "{:<12} {:>7.2} {:>+6.2} {:>8.1} {:>10.1} {:>8.0}  {:<19} {}\n",
                f.id,
                f.sel_rms_db,
                f.sel_mean_db,
                f.airspeed_m_s,
                f.flight_path_angle_deg,
                f.mass_kg,
                f.nearest
                    .as_ref()
                    .map_or("-".to_string(), |(id, d)| format!("{id} ({d:.3})")),
                f.description
            ));
        }
        s.push_str(
            "directions (theta3 band, side): flyovers, samples, held-out error rms / mean dB\n",
        );
        for d in &self.directions {
            s.push_str(&format!(
                "  {:>2.0} .. {:>2.0} deg {:<7} {:>4} {:>8}  {:>6.2} / {:>+6.2}\n",
                d.theta3_deg[0],
                d.theta3_deg[1],
                d.side,
                d.flyovers,
                d.samples,
                d.error_rms_db,
                d.error_mean_db
            ));
        }
        if self.plan.is_empty() {
            s.push_str(
                "suggested flights: none (no flyover or direction is thin by the rules of THEORY.md section 11, \"Support map\")\n",
            );
        } else {
            s.push_str("suggested flights:\n");
            for (i, p) in self.plan.iter().enumerate() {
                s.push_str(&format!(
                    "  {}. {}\n     because {}\n",
                    i + 1,
                    p.fly,
                    p.because
                ));
            }
        }
        s
    }
}
