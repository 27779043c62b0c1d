//! Noise metrics of one receiver from its predicted histories, and its coverage flags.
//!
//! Each receiver has its own reception times `t_r = τ + T`: LA(t) is sampled there, and
//! SEL is integrated between that receiver's first and last own reception time by the
//! trapezoid rule in energy ([`sel_db`], as the seed tool does per microphone); the
//! 10 dB-down SEL uses the ICAO 10 dB-down period ([`sel_10db_down_db`]).
//!
//! Coverage: each instant's share of the exposure is its energy `10^{LA/10}` times its
//! trapezoid weight (half the span to its neighbours), so the shares sum to the SEL
//! integral. The fraction from extrapolated instants (key outside the database hull, or
//! direction outside the coverage of a contributing hemisphere) is reported per receiver.
//!
//! ```
//! use hemiprint::footprint::sel_weights_s;
//! assert_eq!(sel_weights_s(&[0.0, 1.0, 3.0]), vec![0.5, 1.5, 1.0]);
//! ```

use super::predictor::{InstantKey, ReceiverPrediction};
use crate::acoustics::levels::{energy_from_db, lamax_db, sel_10db_down_db, sel_db};
use serde::{Deserialize, Serialize};

/// The metrics of one receiver.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct ReceiverMetrics {
    /// Maximum A-weighted level over the reception times, dB(A).
    pub lamax_db: f64,
    /// Sound exposure level, dB(A) re 1 s.
    pub sel_db: f64,
    /// Sound exposure level over the 10 dB-down period, dB(A).
    pub sel_10db_down_db: f64,
    /// Maximum overall (unweighted) level, dB.
    pub oaspl_max_db: f64,
    /// Reception time of LAmax, s.
    pub t_lamax_s: f64,
    /// Share of the exposure energy from instants whose key lies outside the hull, 0..1.
    pub outside_hull_fraction: f64,
    /// Share of the exposure energy from instants whose direction lies outside a
    /// contributing hemisphere's coverage, 0..1.
    pub outside_direction_fraction: f64,
    /// Largest key projection distance among the instants that carry exposure (normalised
    /// key units).
    pub max_key_distance: f64,
    /// Largest directivity projection distance among the instants that carry exposure, deg.
    pub max_direction_distance_deg: f64,
    /// EPNL (ICAO Annex 16 App. 2), EPNdB; NaN when not computed.
    pub epnl_db: f64,
}

/// Trapezoid weights `w_i` (s) of sample times `t_i` such that `Σ w_i E_i` is the trapezoid
/// integral of `E(t)`: `w_0 = (t_1 − t_0)/2`, `w_i = (t_{i+1} − t_{i−1})/2`,
/// `w_{n−1} = (t_{n−1} − t_{n−2})/2`; `[0]` for a single sample.
pub fn sel_weights_s(times_s: &[f64]) -> Vec<f64> {
    let n = times_s.len();
    (0..n)
        .map(|i| {
            let lo = if i > 0 { times_s[i - 1] } else { times_s[i] };
            let hi = if i + 1 < n {
                times_s[i + 1]
            } else {
                times_s[i]
            };
            0.5 * (hi - lo)
        })
        .collect()
}

/// Indices of the samples kept for integration: reception times strictly increasing (a
/// subsonic source never reorders them; a repeated time, which only a degenerate state
/// could produce, keeps its first sample).
pub fn increasing_samples(times_s: &[f64]) -> Vec<usize> {
    let mut keep = Vec::with_capacity(times_s.len());
    let mut last = f64::NEG_INFINITY;
    for (i, &t) in times_s.iter().enumerate() {
        if t.is_finite() && t > last {
            keep.push(i);
            last = t;
        }
    }
    keep
}

/// The metrics of one receiver (module documentation); `epnl_db` is left NaN.
pub fn receiver_metrics(instants: &[InstantKey], p: &ReceiverPrediction) -> ReceiverMetrics {
    let keep = increasing_samples(&p.reception_s);
    let t: Vec<f64> = keep.iter().map(|&i| p.reception_s[i]).collect();
    let la: Vec<f64> = keep.iter().map(|&i| p.la_db[i]).collect();
    let lamax = lamax_db(&la);
    let t_lamax = la
        .iter()
        .position(|&l| l == lamax)
        .map_or(f64::NAN, |i| t[i]);
    let oaspl_max = keep
        .iter()
        .map(|&i| p.oaspl_db[i])
        .filter(|l| !l.is_nan())
        .fold(f64::NAN, f64::max);
    let energies: Vec<f64> = la
        .iter()
        .map(|&l| {
            if l.is_finite() {
                energy_from_db(l)
            } else {
                f64::NAN
            }
        })
        .collect();
    let c = coverage(
        instants,
        &keep,
        &energies,
        &t,
        p.direction_outside.as_slice(),
        p.direction_distance_deg.as_slice(),
    );
    ReceiverMetrics {
        lamax_db: lamax,
        sel_db: sel_db(&t, &la),
        sel_10db_down_db: sel_10db_down_db(&t, &la),
        oaspl_max_db: oaspl_max,
        t_lamax_s: t_lamax,
        outside_hull_fraction: c.outside_hull_fraction,
        outside_direction_fraction: c.outside_direction_fraction,
        max_key_distance: c.max_key_distance,
        max_direction_distance_deg: c.max_direction_distance_deg,
        epnl_db: f64::NAN,
    }
}

/// The coverage shares of one receiver (module documentation: instant `k` carries the
/// exposure `E_k w_k` with the trapezoid weights [`sel_weights_s`] of the kept reception
/// times `t_s`): the flagged instants' fractions of the exposure and the largest projection
/// distances among the instants that carry energy. `energies[k]` is the A-weighted energy
/// of kept sample `k` (non-finite: skipped); `keep[k]` its instant.
struct Coverage {
    outside_hull_fraction: f64,
    outside_direction_fraction: f64,
    max_key_distance: f64,
    max_direction_distance_deg: f64,
}

fn coverage(
    instants: &[InstantKey],
    keep: &[usize],
    energies: &[f64],
    t_s: &[f64],
    direction_outside: &[bool],
    direction_distance_deg: &[f64],
) -> Coverage {
    let w = sel_weights_s(t_s);
    let (mut exposure, mut hull, mut dir) = (0.0, 0.0, 0.0);
    let (mut max_key, mut max_dir) = (0.0f64, 0.0f64);
    for (k, &i) in keep.iter().enumerate() {
        if !energies[k].is_finite() {
            continue;
        }
        let x = energies[k] * w[k];
        exposure += x;
        if instants[i].outside_hull {
            hull += x;
        }
        if direction_outside[i] {
            dir += x;
        }
        if x > 0.0 {
            max_key = max_key.max(instants[i].projection_distance);
            max_dir = max_dir.max(direction_distance_deg[i]);
        }
    }
    let frac = |x: f64| if exposure > 0.0 { x / exposure } else { 0.0 };
    Coverage {
        outside_hull_fraction: frac(hull),
        outside_direction_fraction: frac(dir),
        max_key_distance: max_key,
        max_direction_distance_deg: max_dir,
    }
}

/// One receiver's history in energy units, as the tabulated carpet kernel keeps it
/// ([`receiver_metrics_from_energies`]); every slice has one entry per emission instant.
#[derive(Debug, Clone, Copy)]
pub struct EnergyHistory<'a> {
    /// Reception time `t_r = τ + T` of each instant, s.
    pub reception_s: &'a [f64],
    /// A-weighted energy `10^{LA/10}` of each instant (NaN when no band has data).
    pub la_energy: &'a [f64],
    /// Unweighted energy `10^{OASPL/10}` of each instant (NaN when no band has data).
    pub oaspl_energy: &'a [f64],
    /// The direction fell outside a contributing hemisphere's coverage.
    pub direction_outside: &'a [bool],
    /// Largest directivity-plane projection distance, deg.
    pub direction_distance_deg: &'a [f64],
}

/// Energy `10^{L/10}` back to level `10 lg E` (NaN stays NaN).
fn level_of(e: f64) -> f64 {
    if e.is_nan() {
        f64::NAN
    } else {
        crate::acoustics::levels::db_from_energy(e)
    }
}

/// [`receiver_metrics`] from a history kept in energy units: the same definitions (LAmax
/// over the strictly increasing reception times; SEL as [`sel_db`], the energy trapezoid
/// between the first and the last own reception time; the 10 dB-down SEL as
/// [`sel_10db_down_db`], its crossing times interpolated linearly in dB; the coverage
/// shares with the trapezoid weights [`sel_weights_s`]), without converting every instant
/// to dB and back: only the maxima and the two crossing samples take a logarithm. Equal to
/// [`receiver_metrics`] of the same history in dB up to rounding (unit test);
/// `epnl_db` is left NaN.
pub fn receiver_metrics_from_energies(
    instants: &[InstantKey],
    h: &EnergyHistory<'_>,
) -> ReceiverMetrics {
    let keep = increasing_samples(h.reception_s);
    let t: Vec<f64> = keep.iter().map(|&i| h.reception_s[i]).collect();
    let e: Vec<f64> = keep.iter().map(|&i| h.la_energy[i]).collect();
    // LAmax: the first largest finite energy.
    let mut k_max = None;
    for (k, &x) in e.iter().enumerate() {
        if !x.is_nan() && k_max.is_none_or(|m: usize| x > e[m]) {
            k_max = Some(k);
        }
    }
    let oaspl_max = keep
        .iter()
        .map(|&i| h.oaspl_energy[i])
        .filter(|x| !x.is_nan())
        .fold(f64::NAN, f64::max);
    // SEL: trapezoid in energy, segments with a missing end skipped.
    let segment = |a: usize, b: usize| 0.5 * (t[b] - t[a]) * (e[a] + e[b]);
    let mut total = 0.0;
    let mut any = false;
    for k in 1..e.len() {
        if !(e[k - 1].is_nan() || e[k].is_nan()) {
            any = true;
            total += segment(k - 1, k);
        }
    }
    let sel = if any { level_of(total) } else { f64::NAN };
    // 10 dB-down: from the first sample at or above LAmax − 10 dB to the last one.
    let sel10 = match k_max {
        None => f64::NAN,
        Some(m) => {
            let lmax = level_of(e[m]);
            let threshold = lmax - 10.0;
            let above = |x: f64| !x.is_nan() && level_of(x) >= threshold;
            let first = e.iter().position(|&x| above(x));
            let last = e.iter().rposition(|&x| above(x));
            match (first, last) {
                (Some(first), Some(last)) => {
                    let e_th = energy_from_db(threshold);
                    let crossing = |i: usize, j: usize| -> Option<f64> {
                        if e[i].is_nan() {
                            return None;
                        }
                        let (li, lj) = (level_of(e[i]), level_of(e[j]));
                        let s = (threshold - li) / (lj - li);
                        Some(t[i] + s * (t[j] - t[i]))
                    };
                    let mut x = 0.0;
                    if first > 0
                        && let Some(tc) = crossing(first - 1, first)
                    {
                        x += 0.5 * (t[first] - tc) * (e_th + e[first]);
                    }
                    if last + 1 < e.len()
                        && let Some(tc) = crossing(last + 1, last)
                    {
                        x += 0.5 * (tc - t[last]) * (e[last] + e_th);
                    }
                    for k in first + 1..=last {
                        if !(e[k - 1].is_nan() || e[k].is_nan()) {
                            x += segment(k - 1, k);
                        }
                    }
                    level_of(x)
                }
                _ => f64::NAN,
            }
        }
    };
    let c = coverage(
        instants,
        &keep,
        &e,
        &t,
        h.direction_outside,
        h.direction_distance_deg,
    );
    ReceiverMetrics {
        lamax_db: k_max.map_or(f64::NAN, |m| level_of(e[m])),
        sel_db: sel,
        sel_10db_down_db: sel10,
        oaspl_max_db: level_of(oaspl_max),
        t_lamax_s: k_max.map_or(f64::NAN, |m| t[m]),
        outside_hull_fraction: c.outside_hull_fraction,
        outside_direction_fraction: c.outside_direction_fraction,
        max_key_distance: c.max_key_distance,
        max_direction_distance_deg: c.max_direction_distance_deg,
        epnl_db: f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn key(outside: bool, d: f64) -> InstantKey {
        InstantKey {
            t_s: 0.0,
            keys: [0.0; 3],
            weights: vec![],
            outside_hull: outside,
            projection_distance: d,
            local_share: 0.0,
        }
    }

    /// The energy form gives the dB form's metrics on a history with a rise, a dip below
    /// the 10 dB-down threshold, a missing sample and flagged instants.
    #[test]
    fn energy_metrics_equal_the_db_metrics() {
        let la = [
            60.0,
            64.0,
            71.5,
            f64::NAN,
            80.0,
            83.0,
            69.0,
            75.0,
            77.0,
            66.0,
            58.0,
        ];
        let m = la.len();
        let t: Vec<f64> = (0..m)
            .map(|i| 3.0 + 0.5 * i as f64 + 0.01 * (i * i) as f64)
            .collect();
        let oaspl: Vec<f64> = la.iter().map(|l| l + 7.0).collect();
        let outside: Vec<bool> = (0..m).map(|i| i % 3 == 0).collect();
        let dist: Vec<f64> = (0..m)
            .map(|i| if i % 3 == 0 { i as f64 } else { 0.0 })
            .collect();
        let keys: Vec<InstantKey> = (0..m).map(|i| key(i == 5, 0.1 * i as f64)).collect();
        let p = ReceiverPrediction {
            reception_s: t.clone(),
            la_db: la.to_vec(),
            oaspl_db: oaspl.clone(),
            levels_db: vec![],
            direction_outside: outside.clone(),
            direction_distance_deg: dist.clone(),
            doppler_factor: vec![1.0; m],
        };
        let reference = receiver_metrics(&keys, &p);
        let e = |l: &f64| {
            if l.is_nan() {
                f64::NAN
            } else {
                energy_from_db(*l)
            }
        };
        let la_e: Vec<f64> = la.iter().map(e).collect();
        let oa_e: Vec<f64> = oaspl.iter().map(e).collect();
        let got = receiver_metrics_from_energies(
            &keys,
            &EnergyHistory {
                reception_s: &t,
                la_energy: &la_e,
                oaspl_energy: &oa_e,
                direction_outside: &outside,
                direction_distance_deg: &dist,
            },
        );
        let close = |a: f64, b: f64| (a - b).abs() < 1e-9;
        assert!(close(got.lamax_db, 83.0), "{got:?}");
        assert!(close(got.lamax_db, reference.lamax_db));
        assert!(close(got.sel_db, reference.sel_db));
        assert!(close(got.sel_10db_down_db, reference.sel_10db_down_db));
        assert!(got.sel_10db_down_db < got.sel_db - 0.1);
        assert!(close(got.oaspl_max_db, reference.oaspl_max_db));
        assert_eq!(got.t_lamax_s, reference.t_lamax_s);
        assert!(close(
            got.outside_hull_fraction,
            reference.outside_hull_fraction
        ));
        assert!(close(
            got.outside_direction_fraction,
            reference.outside_direction_fraction
        ));
        assert!(got.outside_hull_fraction > 0.1);
        assert_eq!(got.max_key_distance, reference.max_key_distance);
        assert_eq!(
            got.max_direction_distance_deg,
            reference.max_direction_distance_deg
        );
    }
}
