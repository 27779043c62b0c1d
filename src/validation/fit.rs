//! Fitting the `fit:VARIABLE` source corrections (`effects::fitted`) on a campaign.
//!
//! The data are leave-one-flyover-out residuals at the emission, as the key metric's
//! cross-validation computes them (`key_metric::visit_held_out`): for each flyover `f`, every
//! directivity sample within 10 dB of its microphone's peak, interpolated by the database
//! without `f`, gives a residual per band `r_b = L_b^{measured} − L_b^{interpolated}` at
//! 1 m, and the key weights give the flyovers `g` the interpolation drew on, with weights
//! `w_g` (a condition's weight shared among its member hemispheres, normalised to 1).
//!
//! If the emission holds `ΔL_b(v) = a_b (v − v_ref)` that the database does not, the
//! residual is `r_b = a_b (v_f − Σ_g w_g v_g)` plus noise: the slope is the least-squares
//! line through the origin of `r_b` against `x = v_f − v̄_f`,
//!
//! `a_b = Σ ω x r_b / Σ ω x²`,
//!
//! each flyover weighing one in total (`ω = 1 / rows of f`). `v_ref` is the mean of `v` over
//! the fitted flyovers (it cancels in every prediction).
//!
//! **Never on the flyover it predicts.** In leave-one-out, the fold of flyover `h` fits on the
//! flyovers `f ≠ h` whose held-out interpolation did not draw on `h` either (`h` not in
//! `f`'s support): neither `h`'s levels nor its hemispheres enter its own fold's slopes.

use super::core::member_shares;
use super::key_metric::visit_held_out;
use crate::campaign::Campaign;
use crate::database::{KeyMetric, ingest::FlightHemispheres};
use crate::effects::fitted::{
    EmissionAttitude, FittedSource, depends_on_direction, depends_on_instant, emission_value,
    flight_value, part_of, parts_of, side_of,
};
use crate::effects::{EffectList, KeyContext, Variable};
use crate::footprint::PredictorParts;
use crate::geometry::frames::Directivity;
use rayon::prelude::*;

/// One held-out directivity sample's residual.
#[derive(Debug, Clone)]
struct Row {
    /// The hemispheres the interpolation drew on: `(flyover, weight, attitude)`, the
    /// weights summing to 1.
    support: Vec<(u32, f64, EmissionAttitude)>,
    /// The held-out instant's attitude.
    attitude: EmissionAttitude,
    /// The sample's direction (as the database stores it).
    direction: Directivity,
    /// `r_b`, dB; `NaN` where either level is missing.
    residual_db: Vec<f32>,
    /// The A-weighted residual `10 lg(E_measured / E_interpolated)`, dB.
    a_weighted_db: f32,
}

/// The emission residuals of one flyover held out of the database.
#[derive(Debug, Clone)]
struct HeldOut {
    /// Every flyover any of its rows drew on, sorted.
    support: Vec<u32>,
    rows: Vec<Row>,
}

/// Leave-one-flyover-out residuals at the emission of every flyover of a database (module
/// documentation), with the flight-level value of each fittable variable per flyover.
#[derive(Debug, Clone)]
pub struct EmissionResiduals {
    held_out: Vec<HeldOut>,
    /// Per database flyover, the contexts' variable values are computed on demand from
    /// these (campaign flight index of each database flyover).
    campaign_flight: Vec<Option<usize>>,
    bands: usize,
}

impl EmissionResiduals {
    /// The residuals of every flyover of `parts`' database, interpolated in `metric`.
    pub fn of(parts: &PredictorParts, metric: &KeyMetric, campaign: &Campaign) -> Self {
        let db = parts.database();
        let n = db.flights.len() as u32;
        let held_out = (0..n)
            .into_par_iter()
            .map(|f| {
                // The database index of each hemisphere the fold's predictor holds.
                let db_index: Vec<usize> = (0..db.hemispheres.len())
                    .filter(|&i| db.hemispheres[i].flight != f)
                    .collect();
                let mut rows = Vec::new();
                let mut all: Vec<u32> = Vec::new();
                visit_held_out(parts, metric, f, |s| {
                    let mut support: Vec<(u32, f64, EmissionAttitude)> =
                        member_shares(s.predictor, s.key_weights)
                            .filter_map(|(m, share)| {
                                let h = &db.hemispheres[*db_index.get(m)?];
                                Some((h.flight, share, attitude_of(h)))
                            })
                            .collect();
                    let total: f64 = support.iter().map(|p| p.1).sum();
                    if total <= 0.0 {
                        return;
                    }
                    support.iter_mut().for_each(|p| p.1 /= total);
                    for &(g, ..) in &support {
                        if !all.contains(&g) {
                            all.push(g);
                        }
                    }
                    let residual_db = s
                        .sample
                        .levels_db
                        .iter()
                        .zip(s.blended)
                        .map(|(&m, &i)| (m as f64 - i) as f32)
                        .collect();
                    let a_weighted_db = (10.0 * (s.measured / s.interpolated).log10()) as f32;
                    rows.push(Row {
                        support,
                        attitude: attitude_of(s.hemisphere),
                        direction: s.sample.direction(),
                        residual_db,
                        a_weighted_db,
                    });
                });
                all.sort_unstable();
                HeldOut { support: all, rows }
            })
            .collect();
        let campaign_flight = db
            .flights
            .iter()
            .map(|r| campaign.flights.iter().position(|f| f.id == r.id))
            .collect();
        EmissionResiduals {
            held_out,
            campaign_flight,
            bands: db.bands.len(),
        }
    }

    /// Index of the database flyover of campaign flight `id`.
    fn flyover_of(&self, campaign: &Campaign, id: &str) -> Option<u32> {
        self.campaign_flight
            .iter()
            .position(|c| c.is_some_and(|i| campaign.flights[i].id == id))
            .map(|i| i as u32)
    }

    /// The ids of the flyovers a fold that predicts campaign flight `held_out` fits on:
    /// every other flyover whose own held-out interpolation did not draw on it (all of them
    /// with `None`).
    pub fn training_flyovers(&self, campaign: &Campaign, held_out: Option<&str>) -> Vec<String> {
        self.training(campaign, held_out)
            .into_iter()
            .filter_map(|f| self.campaign_flight.get(f as usize).copied().flatten())
            .map(|i| campaign.flights[i].id.clone())
            .collect()
    }

    /// Whether the held-out interpolation of campaign flight `id` drew on flight `other`.
    pub fn drew_on(&self, campaign: &Campaign, id: &str, other: &str) -> bool {
        match (
            self.flyover_of(campaign, id),
            self.flyover_of(campaign, other),
        ) {
            (Some(f), Some(g)) => self.held_out[f as usize].support.binary_search(&g).is_ok(),
            _ => false,
        }
    }

    fn training(&self, campaign: &Campaign, held_out: Option<&str>) -> Vec<u32> {
        let h = held_out.and_then(|id| self.flyover_of(campaign, id));
        (0..self.held_out.len() as u32)
            .filter(|&f| match h {
                None => true,
                Some(h) => f != h && self.held_out[f as usize].support.binary_search(&h).is_err(),
            })
            .collect()
    }

    /// The slopes of `variable` fitted on the flyovers `training` (module documentation).
    fn fit(&self, campaign: &Campaign, variable: Variable, training: &[u32]) -> FittedSource {
        let value = |g: u32| -> f64 {
            self.campaign_flight
                .get(g as usize)
                .copied()
                .flatten()
                .and_then(|i| {
                    let f = &campaign.flights[i];
                    flight_value(variable, &KeyContext::of_flight(campaign, f))
                })
                .unwrap_or(f64::NAN)
        };
        let values: Vec<f64> = (0..self.held_out.len() as u32).map(value).collect();
        // The value at an emission: the flyover's, or the instant's (module documentation).
        let at = |g: u32, attitude: EmissionAttitude, d: &Directivity| -> f64 {
            emission_value(variable, values.get(g as usize).copied(), attitude, d)
                .unwrap_or(f64::NAN)
        };
        // Per training flyover and band: the means of x, r, x² and x r over its rows (the
        // rows of one flyover share its errors: the flyover is the unit of the fit), with
        // the part of the directions each unit belongs to (`parts_of`).
        let parts = parts_of(variable);
        let mut means: Vec<(usize, Vec<[f64; 4]>)> = Vec::new();
        let (mut lo, mut hi, mut sum, mut count) = (f64::INFINITY, f64::NEG_INFINITY, 0.0, 0);
        for &f in training {
            let rows = &self.held_out[f as usize].rows;
            let v_f = if depends_on_instant(variable) {
                rows.iter()
                    .map(|r| at(f, r.attitude, &r.direction))
                    .sum::<f64>()
                    / rows.len().max(1) as f64
            } else {
                values[f as usize]
            };
            if !v_f.is_finite() || rows.is_empty() {
                continue;
            }
            for r in rows {
                let v = at(f, r.attitude, &r.direction);
                lo = lo.min(v);
                hi = hi.max(v);
            }
            sum += v_f;
            count += 1;
            // Band b's sums in acc[side][b], the A-weighted residual's in acc[side][bands];
            // a direction-dependent variable keeps the two sides of the helicopter where its
            // value has opposite signs apart ([`side_of`]).
            let sides = if depends_on_direction(variable) { 2 } else { 1 };
            let mut acc = vec![vec![[0.0f64; 5]; self.bands + 1]; sides * parts];
            for row in rows {
                let mean: f64 = row
                    .support
                    .iter()
                    .map(|&(g, w, attitude)| w * at(g, attitude, &row.direction))
                    .sum();
                let x = at(f, row.attitude, &row.direction) - mean;
                if !x.is_finite() {
                    continue;
                }
                let side = part_of(variable, &row.direction) * sides
                    + usize::from(sides == 2 && side_of(variable, &row.direction));
                let all = row
                    .residual_db
                    .iter()
                    .chain(std::iter::once(&row.a_weighted_db));
                for (b, &r) in all.enumerate() {
                    if r.is_finite() && b < acc[side].len() {
                        let r = r as f64;
                        let a = &mut acc[side][b];
                        a[0] += 1.0;
                        a[1] += x;
                        a[2] += r;
                        a[3] += x * x;
                        a[4] += x * r;
                    }
                }
            }
            for (u, unit) in acc.iter().enumerate() {
                means.push((
                    u / sides,
                    unit.iter()
                        .map(|&[n, x, r, xx, xr]| {
                            if n > 0.0 {
                                [x / n, r / n, xx / n, xr / n]
                            } else {
                                [f64::NAN; 4]
                            }
                        })
                        .collect(),
                ));
            }
        }
        // A flight-level variable's offset changes within a flyover only with the support
        // (another supporting flyover per direction), not with the flight: its unit is the
        // point of the means `(x̄, r̄)` ([`slope`]). An emission variable (attitude,
        // sideslip, direction) changes with the rows themselves, which then enter one by
        // one ([`slope_of_rows`]).
        let rows_enter = depends_on_instant(variable) || depends_on_direction(variable);
        let kept = |b: usize, part: usize| {
            means
                .iter()
                .filter(move |(p, _)| *p == part)
                .map(move |(_, m)| m[b])
                .filter(|m| m.iter().all(|v| v.is_finite()))
        };
        // `(â, σ̂_a²)` of band `b` (`self.bands`: the A-weighted residual) in `part`.
        let fitted = |b: usize, part: usize| -> (f64, f64) {
            if rows_enter {
                let units: Vec<UnitMoments> = kept(b, part)
                    .map(|m| UnitMoments { xx: m[2], xr: m[3] })
                    .collect();
                slope_of_rows(&units)
            } else {
                let points: Vec<(f64, f64)> = kept(b, part).map(|m| (m[0], m[1])).collect();
                slope(&points)
            }
        };
        // Per part of the directions: the shape per band, its significance from the
        // A-weighted level (module documentation), one gate for the part's whole spectrum,
        // decided where the residual is least noisy.
        let mut slope_db = Vec::with_capacity(parts * self.bands);
        for part in 0..parts {
            let gate = gate(fitted(self.bands, part), kept(self.bands, part).count());
            let raw: Vec<f64> = (0..self.bands).map(|b| fitted(b, part).0).collect();
            slope_db.extend(smoothed_across_bands(&raw).into_iter().map(|a| a * gate));
        }
        FittedSource {
            variable,
            reference: if count > 0 { sum / count as f64 } else { 0.0 },
            range: if count > 0 { (lo, hi) } else { (0.0, 0.0) },
            slope_db,
            parts,
            flyovers: count,
        }
    }

    /// `effects` with every unfitted `fit:` effect fitted for the fold that predicts
    /// campaign flight `held_out` (`None`: on every flyover, for a database).
    pub fn fitted_list(
        &self,
        campaign: &Campaign,
        effects: &EffectList,
        held_out: Option<&str>,
    ) -> EffectList {
        let training = self.training(campaign, held_out);
        let fits: Vec<FittedSource> = effects
            .unfitted()
            .into_iter()
            .map(|v| self.fit(campaign, v, &training))
            .collect();
        effects.with_fitted(&fits)
    }
}

/// `parts` (ingested without the `fit:` corrections) normalised by the `fit:` effects of
/// `fitted`: every hemisphere sample of flyover `f` gets `−ΔL_b(v_f)`, as ingest with that
/// list would have stored it.
pub fn normalised_parts(
    campaign: &Campaign,
    fitted: &EffectList,
    parts: &[FlightHemispheres],
) -> Vec<FlightHemispheres> {
    let fits: Vec<FittedSource> = fitted
        .infos()
        .iter()
        .filter_map(|i| FittedSource::from_info(i).ok())
        .filter(FittedSource::is_fitted)
        .collect();
    parts
        .iter()
        .map(|p| {
            let mut p = p.clone();
            let Some(flight) = campaign.flights.iter().find(|f| f.id == p.record.id) else {
                return p;
            };
            let context = KeyContext::of_flight(campaign, flight);
            let flight_values: Vec<Option<f64>> = fits
                .iter()
                .map(|f| flight_value(f.variable, &context))
                .collect();
            for h in p.hemispheres.iter_mut() {
                let attitude = attitude_of(h);
                for s in h.samples_mut().iter_mut() {
                    let d = s.direction();
                    for (f, &flight) in fits.iter().zip(&flight_values) {
                        let v = emission_value(f.variable, flight, attitude, &d).unwrap_or(0.0);
                        let part = part_of(f.variable, &d);
                        for (b, l) in s.levels_db.iter_mut().enumerate() {
                            *l -= f.level_change_db(part, b, v) as f32;
                        }
                    }
                }
            }
            p
        })
        .collect()
}

/// The attitude of a hemisphere's emission instant.
fn attitude_of(h: &crate::database::Hemisphere) -> EmissionAttitude {
    EmissionAttitude {
        sideslip_deg: h.state.sideslip_deg,
        tilt_deg: h.fuselage_tilt_deg(),
    }
}

/// The least-squares slope through the origin of points `(x, r)` (one per flyover),
/// `â = Σ x r / Σ x²`, and its variance `σ̂_a² = Σ (r − â x)² / ((n − 1) Σ x²)`; `(0, ∞)`
/// with fewer than three points or no spread.
pub fn slope(points: &[(f64, f64)]) -> (f64, f64) {
    let n = points.len();
    let sxx: f64 = points.iter().map(|(x, _)| x * x).sum();
    if n < 3 || sxx <= 0.0 {
        return (0.0, f64::INFINITY);
    }
    let a = points.iter().map(|(x, r)| x * r).sum::<f64>() / sxx;
    let ss: f64 = points.iter().map(|(x, r)| (r - a * x).powi(2)).sum();
    (a, ss / ((n - 1) as f64 * sxx))
}

/// The factor a slope fitted on `points` is shrunk by, `(1 − c_ν σ̂_a² / â²)₊` ([`slope`];
/// `c_ν` of [`variance_upper_factor`], `ν = n − 1` for `n` points): the parametric
/// empirical-Bayes posterior mean of one coefficient (Morris, J. Am. Stat. Assoc. 78, 1983;
/// the positive-part James-Stein form of Efron & Morris, J. Am. Stat. Assoc. 70, 1975),
/// with the slope's variance at its upper one-standard-error confidence limit. With
/// `â ~ N(a, σ²)` and a normal prior `a ~ N(0, τ²)` the posterior mean is
/// `τ²/(τ² + σ²) â`; `E â² = τ² + σ²` gives `τ̂² = (â² − σ²)₊` and the factor
/// `(1 − σ²/â²)₊`. `σ²` is estimated on `ν` degrees of freedom, `ν σ̂²/σ² ~ χ²_ν`; taking
/// `σ² = c_ν σ̂²` at the χ² distribution's `Φ(−1)` = 15.9 % point keeps a slope that
/// few flyovers leave uncertain from being extrapolated (`c_ν` = 5.8 on three flyovers,
/// 1.6 on fifteen, 1.3 on forty, 1 in the limit): a slope the flyovers do not determine
/// (few flyovers, a support error that happens to correlate with the variable) is
/// dropped, a clear one kept nearly whole.
pub fn shrinkage_factor(points: &[(f64, f64)]) -> f64 {
    gate(slope(points), points.len())
}

/// `(1 − c_ν σ̂_a² / â²)₊` of a slope and its variance fitted on `units` units
/// ([`shrinkage_factor`]).
fn gate((a, var): (f64, f64), units: usize) -> f64 {
    if a == 0.0 || !var.is_finite() || units < 2 {
        return 0.0;
    }
    let c = variance_upper_factor((units - 1) as f64);
    (1.0 - c * var / (a * a)).max(0.0)
}

/// `c_ν = ν / χ²_ν(Φ(−1))`: the factor from a variance estimated on `ν` degrees of freedom
/// to its upper one-standard-error confidence limit, with the χ² quantile of Wilson &
/// Hilferty (Proc. Natl. Acad. Sci. 17, 1931; Abramowitz & Stegun 26.4.17),
/// `χ²_ν(p) ≈ ν (1 − 2/(9ν) + z_p √(2/(9ν)))³`, `z_p = −1` (5.83 at `ν = 2` against the
/// exact 5.79, 34.8 at `ν = 1` against 25.1; `∞` where the cube is not positive, `ν < 0.59`).
pub fn variance_upper_factor(dof: f64) -> f64 {
    let k = 2.0 / (9.0 * dof);
    let root = 1.0 - k - k.sqrt();
    if dof > 0.0 && root > 0.0 {
        1.0 / root.powi(3)
    } else {
        f64::INFINITY
    }
}

/// One unit of a fit row by row (a flyover, or one side of it): the means over its rows
/// of `x²` and `x r`, `x` the offset of the variable from the support, `r` the residual.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct UnitMoments {
    /// `mean x²`.
    pub xx: f64,
    /// `mean x r`.
    pub xr: f64,
}

impl UnitMoments {
    /// A unit whose rows all have offset `x` and mean residual `r`.
    pub fn of_point(x: f64, r: f64) -> UnitMoments {
        UnitMoments {
            xx: x * x,
            xr: x * r,
        }
    }
}

/// The least-squares slope through the origin over the rows of every unit, each unit
/// weighing alike, `â = Σ_u xr_u / Σ_u xx_u`, and its variance with the unit as the
/// cluster of the errors (cluster-robust sandwich, Liang & Zeger, Biometrika 73, 1986,
/// with the small-sample factor `n / (n − 1)`):
/// `σ̂_a² = n / (n − 1) · Σ_u (xr_u − â xx_u)² / (Σ_u xx_u)²`;
/// `(0, ∞)` with fewer than three units or no spread. The rows of a unit share its support
/// error, so a unit counts once however many rows it has; and the offsets within a unit
/// (an acceleration's attitude moves during the run) enter the slope row by row, not
/// averaged away, so a slope that the flyovers' means follow but their rows do not is
/// not taken for one that holds at every emission.
pub fn slope_of_rows(units: &[UnitMoments]) -> (f64, f64) {
    let n = units.len();
    let sxx: f64 = units.iter().map(|u| u.xx).sum();
    if n < 3 || sxx <= 0.0 {
        return (0.0, f64::INFINITY);
    }
    let a = units.iter().map(|u| u.xr).sum::<f64>() / sxx;
    let ss: f64 = units.iter().map(|u| (u.xr - a * u.xx).powi(2)).sum();
    let nf = n as f64;
    (a, nf / (nf - 1.0) * ss / (sxx * sxx))
}

/// Slopes smoothed across neighbouring bands with the weights (1, 2, 1) / 4 (the end bands
/// with (2, 1) / 3): one-third-octave bands are narrower than the spectral features a
/// source change follows.
pub fn smoothed_across_bands(slopes: &[f64]) -> Vec<f64> {
    let n = slopes.len();
    (0..n)
        .map(|b| {
            let mut acc = 2.0 * slopes[b];
            let mut w = 2.0;
            if b > 0 {
                acc += slopes[b - 1];
                w += 1.0;
            }
            if b + 1 < n {
                acc += slopes[b + 1];
                w += 1.0;
            }
            acc / w
        })
        .collect()
}

/// `effects` with its `fit:` effects fitted on every flyover of `campaign` (what a database
/// stores: `hemiprint ingest --effects seed,fit:temperature`), with the key metric and the
/// default pooling of the database the list builds; `effects` unchanged without `fit:`.
pub fn fit_for_database(
    campaign: &Campaign,
    effects: &EffectList,
    options: &crate::database::IngestOptions,
) -> Result<EffectList, super::ValidationError> {
    if effects.unfitted().is_empty() {
        return Ok(effects.clone());
    }
    let parts = crate::database::ingest::ingest_flights(campaign, effects, options)?;
    let db = crate::database::ingest::assemble(campaign, effects, options, &parts, &[])?;
    let metric = db.key_metric.metric;
    let whole = PredictorParts::with_effects(
        db,
        crate::footprint::ConditionPooling::default(),
        Some(effects.clone()),
    );
    Ok(EmissionResiduals::of(&whole, &metric, campaign).fitted_list(campaign, effects, None))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_exact_line_keeps_its_slope_and_noise_is_damped() {
        let exact: Vec<(f64, f64)> = (0..6)
            .map(|i| (i as f64 - 2.5, 0.15 * (i as f64 - 2.5)))
            .collect();
        assert!((slope(&exact).0 - 0.15).abs() < 1e-12);
        assert_eq!(shrinkage_factor(&exact), 1.0);
        // Residuals that do not follow x: the slope is dropped.
        let noise = [(-1.0, 0.5), (0.0, -0.7), (1.0, 0.3), (2.0, -0.4)];
        assert_eq!(shrinkage_factor(&noise), 0.0);
        // A clear slope with some noise is shrunk, not dropped: Σxr = 0.98, Σx² = 10,
        // â = 0.098, Σ(r − âx)² = 1.6e-4, σ̂_a² = 1.6e-4 / 30, factor 1 − c₃ σ̂_a² / â².
        let clear = [(-2.0, -0.2), (-1.0, -0.09), (1.0, 0.09), (2.0, 0.2)];
        let (a, var) = slope(&clear);
        assert!(
            (a - 0.098).abs() < 1e-12 && (var - 1.6e-4 / 30.0).abs() < 1e-12,
            "{a} {var}"
        );
        let k = shrinkage_factor(&clear);
        assert!(
            (k - (1.0 - variance_upper_factor(3.0) * var / (a * a))).abs() < 1e-12 && k < 1.0,
            "{k}"
        );
    }

    #[test]
    fn a_slope_fitted_row_by_row_clusters_its_errors_by_unit() {
        let units = |p: &[(f64, f64)]| -> Vec<UnitMoments> {
            p.iter()
                .map(|&(x, r)| UnitMoments::of_point(x, r))
                .collect()
        };
        let exact = units(&[(-1.0, -0.15), (0.5, 0.075), (2.0, 0.3)]);
        assert!((slope_of_rows(&exact).0 - 0.15).abs() < 1e-12);
        assert_eq!(gate(slope_of_rows(&exact), 3), 1.0);
        // Residuals that do not follow x: Σxx = 6, Σxr = −1, â = −1/6, scores
        // x (r − â x) = −1/3, 0, 7/15, −2/15, σ̂_a² = 4/3 · Σ score² / 36:
        // t² = â² / σ̂_a² = 2.16 < c₃ = 3.2, the slope is dropped.
        let noise = units(&[(-1.0, 0.5), (0.0, -0.7), (1.0, 0.3), (2.0, -0.4)]);
        let (a, var) = slope_of_rows(&noise);
        assert!((a + 1.0 / 6.0).abs() < 1e-12, "{a}");
        let scores = 1.0 / 9.0 + (7.0f64 / 15.0).powi(2) + (2.0f64 / 15.0).powi(2);
        assert!((var - 4.0 / 3.0 * scores / 36.0).abs() < 1e-12, "{var}");
        assert_eq!(gate(slope_of_rows(&noise), 4), 0.0);
        // A clear slope: Σxr = 0.98, Σxx = 10, â = 0.098, scores ±0.008,
        // σ̂_a² = 4/3 · 2.56e-4 / 100.
        let clear = units(&[(-2.0, -0.2), (-1.0, -0.09), (1.0, 0.09), (2.0, 0.2)]);
        let (a, var) = slope_of_rows(&clear);
        assert!(
            (a - 0.098).abs() < 1e-12 && (var - 4.0 / 3.0 * 2.56e-4 / 100.0).abs() < 1e-12,
            "{a} {var}"
        );
        // Rows that spread x within a unit weigh in the slope: two units of small offset
        // (x = ±0.1, r = ±1.6: 16 dB per unit on their own) and one whose rows lie at
        // x = ±1 with residuals that do not follow x (xx = 1, xr = 0, a mean offset of 0)
        // give Σxr / Σxx = 0.32 / 1.02.
        let spread = [
            UnitMoments { xx: 1.0, xr: 0.0 },
            UnitMoments::of_point(0.1, 1.6),
            UnitMoments::of_point(-0.1, -1.6),
        ];
        assert!((slope_of_rows(&spread).0 - 0.32 / 1.02).abs() < 1e-12);
        assert_eq!(slope_of_rows(&exact[..2]), (0.0, f64::INFINITY));
    }

    #[test]
    fn the_variance_factor_is_that_of_the_chi_square_quantiles() {
        // χ²_ν at Φ(−1) = 0.158655: at ν = 2 the exponential law, −2 ln(1 − p) = 0.345;
        // the Wilson-Hilferty cube within 1 % there and exact in the limit.
        let p = 0.158_655_253_931_457_f64;
        let exact_two = 2.0 / (-2.0 * (1.0 - p).ln());
        assert!((exact_two - 5.79).abs() < 0.01, "{exact_two}");
        assert!((variance_upper_factor(2.0) - exact_two).abs() < 0.01 * exact_two);
        assert!((variance_upper_factor(1e8) - 1.0).abs() < 1e-3);
        // At ν = 1: χ²₁ at p is the square of the normal quantile at (1 + p)/2 = 0.5793,
        // 0.1996² = 0.0398, a factor of 25.1; the cube overstates it (34.8), in caution.
        assert!((25.0..40.0).contains(&variance_upper_factor(1.0)));
        assert!(variance_upper_factor(0.5).is_infinite());
        assert!(variance_upper_factor(14.0) < variance_upper_factor(5.0));
    }

    #[test]
    fn fewer_than_three_points_fit_nothing_and_bands_are_smoothed() {
        let exact: Vec<(f64, f64)> = (0..6)
            .map(|i| (i as f64 - 2.5, 0.15 * (i as f64 - 2.5)))
            .collect();
        assert_eq!(slope(&exact[..2]), (0.0, f64::INFINITY));
        assert_eq!(
            smoothed_across_bands(&[3.0, 0.0, 0.0]),
            vec![2.0, 0.75, 0.0]
        );
    }
}
