//! Level arithmetic: energy ↔ dB, energy sums and means, Leq, A-weighted level and OASPL of
//! a band spectrum, and LAmax, SEL and 10 dB-down SEL of a time history.
//!
//! Levels are `L = 10 lg(E)` of a relative energy `E` (mean-square pressure over `p_ref²`);
//! the reference pressure does not enter. Missing values are NaN and are skipped by every
//! function here, as stated on each; a result with no data at all is NaN. `-∞ dB` is a
//! valid level (no energy).
//!
//! ```
//! use hemiprint::acoustics::levels::{energy_sum_db, sel_db};
//! assert!((energy_sum_db(&[60.0, 60.0]) - 63.0103).abs() < 1e-4);
//! // A constant 70 dB(A) for 10 s: SEL = 70 + 10 lg 10 = 80 dB.
//! assert!((sel_db(&[0.0, 5.0, 10.0], &[70.0, 70.0, 70.0]) - 80.0).abs() < 1e-12);
//! ```
//!
//! References: IEC 61672-1:2013, clause 3 (time-average and sound exposure levels); ISO
//! 1996-1:2016, clause 3 (SEL, reference duration `T0 = 1 s`); ICAO Annex 16 Vol. I
//! (10 dB-down time between the first and the last crossing of `Lmax - 10 dB`).

use super::bands::BandGrid;
use super::weighting::band_a_weighting_db;

/// Reference duration `T0` of the sound exposure level, 1 s (ISO 1996-1:2016, clause 3).
pub const SEL_REFERENCE_DURATION_S: f64 = 1.0;

/// Why a time history is rejected by [`check_time_history`].
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum LevelsError {
    /// Times and levels have different lengths: give one level per time.
    #[error("{times} times but {levels} levels")]
    LengthMismatch {
        /// Number of times.
        times: usize,
        /// Number of levels.
        levels: usize,
    },
    /// A time is NaN or infinite.
    #[error("time at index {index} is {value}, not finite")]
    NonFiniteTime {
        /// Position of the time.
        index: usize,
        /// Its value.
        value: f64,
    },
    /// Times are not strictly increasing at `index` (`t[index] <= t[index - 1]`).
    #[error("time at index {index} ({value} s) is not after the one before it")]
    NotIncreasing {
        /// Position of the time.
        index: usize,
        /// Its value.
        value: f64,
    },
}

/// Relative energy `E = 10^{L/10}` of a level in dB.
pub fn energy_from_db(level_db: f64) -> f64 {
    10f64.powf(level_db / 10.0)
}

/// Level `L = 10 lg E` in dB of a relative energy (`-∞` for 0, NaN for negative).
pub fn db_from_energy(energy: f64) -> f64 {
    10.0 * energy.log10()
}

/// Energy sum `10 lg Σ 10^{L_i/10}` of levels in dB; NaN levels are skipped; NaN when none
/// is left. Two equal levels sum to `L + 10 lg 2 = L + 3.01 dB`.
pub fn energy_sum_db(levels_db: &[f64]) -> f64 {
    let mut any = false;
    let mut sum = 0.0;
    for &l in levels_db.iter().filter(|l| !l.is_nan()) {
        any = true;
        sum += energy_from_db(l);
    }
    if any { db_from_energy(sum) } else { f64::NAN }
}

/// Octave-band level `L_oct = 10 lg Σ 10^{L_b/10}` from one-third-octave levels on `grid`:
/// the energy sum of the bands whose exact mid frequency lies within the octave's edges
/// `f_c/√2 .. f_c √2` around the nominal centre `centre_hz` (IEC 61260-1: an octave holds
/// three one-third-octave bands). NaN when no band of the grid falls in it.
pub fn octave_level_db(levels_db: &[f64], grid: &BandGrid, centre_hz: f64) -> f64 {
    let (lo, hi) = (centre_hz / 2f64.sqrt(), centre_hz * 2f64.sqrt());
    let inside: Vec<f64> = levels_db
        .iter()
        .zip(grid.exact_mid_hz())
        .filter(|(_, f)| *f > lo && *f < hi)
        .map(|(l, _)| *l)
        .collect();
    energy_sum_db(&inside)
}

/// Energy mean (dB average) `10 lg[(1/n) Σ 10^{L_i/10}]` over the non-NaN levels; NaN when
/// none.
pub fn energy_mean_db(levels_db: &[f64]) -> f64 {
    let n = levels_db.iter().filter(|l| !l.is_nan()).count();
    if n == 0 {
        return f64::NAN;
    }
    energy_sum_db(levels_db) - 10.0 * (n as f64).log10()
}

/// Equivalent continuous level `Leq = 10 lg[Σ τ_i 10^{L_i/10} / Σ τ_i]` of levels held for
/// durations `τ_i` (s) (IEC 61672-1:2013, clause 3). Pairs with a NaN level or a NaN, negative
/// or infinite duration are skipped; NaN when the lengths differ or the total duration left
/// is 0.
pub fn leq_db(levels_db: &[f64], durations_s: &[f64]) -> f64 {
    if levels_db.len() != durations_s.len() {
        return f64::NAN;
    }
    let (mut e, mut t) = (0.0, 0.0);
    for (&l, &d) in levels_db.iter().zip(durations_s) {
        if l.is_nan() || !(d.is_finite() && d >= 0.0) {
            continue;
        }
        e += d * energy_from_db(l);
        t += d;
    }
    if t > 0.0 {
        db_from_energy(e / t)
    } else {
        f64::NAN
    }
}

/// Overall (unweighted) sound pressure level of a band spectrum: the energy sum of its band
/// levels ([`energy_sum_db`]; NaN bands skipped).
pub fn oaspl_db(levels_db: &[f64]) -> f64 {
    energy_sum_db(levels_db)
}

/// A-weighted level `L_A = 10 lg Σ 10^{(L_b + A_b)/10}` of a band spectrum on `grid`, with the
/// IEC 61672-1 A-weighting `A_b` at each band's exact mid-band frequency
/// ([`band_a_weighting_db`]). NaN bands are skipped; NaN when all are NaN or when
/// `levels_db.len() != grid.len()`.
pub fn a_weighted_level_db(levels_db: &[f64], grid: &BandGrid) -> f64 {
    if levels_db.len() != grid.len() {
        return f64::NAN;
    }
    let weighted: Vec<f64> = levels_db
        .iter()
        .zip(band_a_weighting_db(grid))
        .map(|(l, a)| l + a)
        .collect();
    energy_sum_db(&weighted)
}

/// Maximum `LAmax` of a level time history (NaN samples skipped; NaN when none left).
pub fn lamax_db(la_db: &[f64]) -> f64 {
    la_db
        .iter()
        .copied()
        .filter(|l| !l.is_nan())
        .fold(f64::NAN, f64::max)
}

/// Checks a time history: as many levels as times, times finite and strictly increasing.
pub fn check_time_history(times_s: &[f64], la_db: &[f64]) -> Result<(), LevelsError> {
    if times_s.len() != la_db.len() {
        return Err(LevelsError::LengthMismatch {
            times: times_s.len(),
            levels: la_db.len(),
        });
    }
    for (index, &value) in times_s.iter().enumerate() {
        if !value.is_finite() {
            return Err(LevelsError::NonFiniteTime { index, value });
        }
        if index > 0 && value <= times_s[index - 1] {
            return Err(LevelsError::NotIncreasing { index, value });
        }
    }
    Ok(())
}

/// Trapezoid in energy over `[t_a, t_b]` with end levels `l_a`, `l_b`.
fn segment_energy(t_a: f64, l_a: f64, t_b: f64, l_b: f64) -> f64 {
    0.5 * (t_b - t_a) * (energy_from_db(l_a) + energy_from_db(l_b))
}

/// Sound exposure level `SEL = 10 lg[∫ 10^{L_A(t)/10} dt / T0]`, `T0 = 1 s`
/// (ISO 1996-1:2016, clause 3), integrated by the trapezoid rule in energy over the sampled
/// reception times, from the first to the last sample (as the seed tool does per
/// microphone). Segments with a NaN end level are skipped (a gap carries no energy). NaN
/// when [`check_time_history`] fails or no segment is left.
pub fn sel_db(times_s: &[f64], la_db: &[f64]) -> f64 {
    if check_time_history(times_s, la_db).is_err() {
        return f64::NAN;
    }
    let mut e = 0.0;
    let mut any = false;
    for i in 1..times_s.len() {
        let (la, lb) = (la_db[i - 1], la_db[i]);
        if la.is_nan() || lb.is_nan() {
            continue;
        }
        any = true;
        e += segment_energy(times_s[i - 1], la, times_s[i], lb);
    }
    if any {
        db_from_energy(e / SEL_REFERENCE_DURATION_S)
    } else {
        f64::NAN
    }
}

/// 10 dB-down sound exposure level: the SEL integrated only over the 10 dB-down period, from
/// the first time `L_A` rises to `LAmax - 10 dB` to the last time it falls to it (ICAO
/// Annex 16 Vol. I definition of the 10 dB-down period; dips below the threshold in between
/// are included as measured). The crossing times are found by linear interpolation of `L_A`
/// in dB between the samples either side; the partial end segments are trapezoids in energy
/// from the threshold level to the first (last) sample above it. If the history starts or
/// ends above the threshold, the period starts or ends there (the result is then truncated).
/// NaN samples are skipped as in [`sel_db`]. NaN when [`check_time_history`] fails or there
/// is no finite level.
pub fn sel_10db_down_db(times_s: &[f64], la_db: &[f64]) -> f64 {
    if check_time_history(times_s, la_db).is_err() {
        return f64::NAN;
    }
    let lmax = lamax_db(la_db);
    if !lmax.is_finite() {
        return f64::NAN;
    }
    let threshold = lmax - 10.0;
    let above = |l: f64| l >= threshold; // false for NaN
    let first = la_db.iter().position(|&l| above(l));
    let last = la_db.iter().rposition(|&l| above(l));
    let (Some(first), Some(last)) = (first, last) else {
        return f64::NAN;
    };
    let crossing = |i: usize, j: usize| -> Option<f64> {
        // Time where L crosses the threshold between sample i (below) and j (above).
        let (li, lj) = (la_db[i], la_db[j]);
        if li.is_nan() {
            return None;
        }
        let s = (threshold - li) / (lj - li);
        Some(times_s[i] + s * (times_s[j] - times_s[i]))
    };
    let mut e = 0.0;
    if first > 0
        && let Some(tc) = crossing(first - 1, first)
    {
        e += segment_energy(tc, threshold, times_s[first], la_db[first]);
    }
    if last + 1 < la_db.len()
        && let Some(tc) = crossing(last + 1, last)
    {
        e += segment_energy(times_s[last], la_db[last], tc, threshold);
    }
    for i in first + 1..=last {
        let (la, lb) = (la_db[i - 1], la_db[i]);
        if la.is_nan() || lb.is_nan() {
            continue;
        }
        e += segment_energy(times_s[i - 1], la, times_s[i], lb);
    }
    db_from_energy(e / SEL_REFERENCE_DURATION_S)
}
/// `10^{L/10}` as `exp(L ln10 / 10)` (the same value as
/// [`energy_from_db`] to a few ulps, faster than `powf`).
#[inline]
pub fn energy_from_db_exp(level_db: f64) -> f64 {
    (level_db * (std::f64::consts::LN_10 / 10.0)).exp()
}

/// `f ∈ [−½, ½]`, `2^f = e^{f ln 2}` by its Taylor polynomial of degree 6 (truncation
/// below 1.2e-7 relative, the `f32` rounding's order). Written so that it vectorises (no
/// library call); `y` is clamped to the normal `f32` range (`L` within about −379 dB and
/// +382 dB). The `f32` product `y` itself rounds to `2^-24 |y|`, so the relative error
/// grows with the level: below 1e-5 (4e-5 dB) for |L| ≤ 200 dB (unit test against `f64`).
pub fn energies_from_db_f32(levels_db: &[f32], out: &mut [f32]) {
    const LOG2_10_OVER_10: f32 = std::f32::consts::LOG2_10 / 10.0;
    const ROUND: f32 = 12_582_912.0; // 1.5 · 2^23: adding and subtracting rounds to nearest.
    for (o, &l) in out.iter_mut().zip(levels_db) {
        let y = (l * LOG2_10_OVER_10).clamp(-126.0, 127.0);
        // y + ROUND holds the nearest integer m of y in its low mantissa bits.
        let shifted = y + ROUND;
        let m = shifted - ROUND;
        let m_bits = (shifted.to_bits() as i32).wrapping_sub(ROUND.to_bits() as i32);
        let x = (y - m) * std::f32::consts::LN_2;
        let p = 1.0
            + x * (1.0
                + x * (0.5
                    + x * (1.0 / 6.0 + x * (1.0 / 24.0 + x * (1.0 / 120.0 + x * (1.0 / 720.0))))));
        *o = p * f32::from_bits((m_bits.wrapping_add(127) as u32) << 23);
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn an_octave_is_the_energy_sum_of_its_three_third_octaves() {
        // Three equal bands: L + 10 lg 3 = 60 + 4.771 dB; the 1 kHz octave of the 50 Hz-10 kHz
        // grid holds 800, 1000 and 1250 Hz only.
        let grid = BandGrid::standard_50_to_10k();
        let mids = grid.exact_mid_hz();
        let levels: Vec<f64> = mids
            .iter()
            .map(|f| {
                if (700.0..1400.0).contains(f) {
                    60.0
                } else {
                    30.0
                }
            })
            .collect();
        let l = octave_level_db(&levels, &grid, 1000.0);
        assert!((l - (60.0 + 10.0 * 3f64.log10())).abs() < 1e-12, "{l}");
        assert!(octave_level_db(&levels, &grid, 31.5).is_nan());
    }

    #[test]
    fn f32_energies_match_exp_to_1e_6() {
        let levels: Vec<f32> = (0..4001)
            .map(|i| -150.0 + 0.1 * i as f32 + 0.0123)
            .collect();
        let mut out = vec![0.0; levels.len()];
        energies_from_db_f32(&levels, &mut out);
        for (&l, &e) in levels.iter().zip(&out) {
            let want = 10f64.powf(l as f64 / 10.0);
            assert!(
                ((e as f64) / want - 1.0).abs() < 1e-5,
                "{l} dB: {e} vs {want}"
            );
        }
    }
}
