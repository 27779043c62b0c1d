//! Effective perceived noise level (EPNL), ICAO Annex 16 Vol. I, Appendix 2.
//!
//! From one-third-octave spectra `SPL(i, k)` of the 24 bands 50 Hz … 10 kHz at 0.5 s
//! intervals `k`:
//!
//! 1. perceived noisiness `n(i, k)` in noy from the mathematical formulation of the noy
//!    tables (App. 2 §4.7, constants of Table A2-3) — [`noy`];
//! 2. total noisiness `N(k) = 0.85 n_max + 0.15 Σ n` and
//!    `PNL(k) = 40 + (10 / lg 2) lg N(k)` (§4.2) — [`perceived_noise_level_pndb`];
//! 3. tone correction `C(k)` by the ten-step slope procedure (§4.3, Table A2-2), started at
//!    the 50 Hz band for helicopters (§4.3.1, note for helicopters) or at 80 Hz for
//!    aeroplanes — [`tone_correction`];
//! 4. `PNLT(k) = PNL(k) + C_max(k)`; `PNLTM` its maximum, with the band-sharing adjustment
//!    (§4.4.2: if the mean `C` of the five records centred on PNLTM exceeds `C(k_M)`, that
//!    mean replaces it);
//! 5. duration correction `D = 10 lg[(Δt/T) Σ 10^{PNLT(k)/10}] − PNLTM` over the 10 dB-down
//!    period, `T = 10 s`, `Δt = 0.5 s` (§4.5) — [`duration_correction_db`];
//! 6. `EPNL = PNLTM + D`.
//!
//! Missing bands (`NaN`, no data) count as 0 dB: 0 noy, and in the tone correction they
//! take the place the standard gives to bands below the start band (ICAO Doc 9501 Table 3.7
//! lists them as 0 dB). Departure: the standard takes measured 0.5 s records; a prediction
//! has its own reception times, so [`epnl_from_history`] resamples the spectra onto a
//! 0.5 s reception-time grid by linear interpolation in dB (stated in THEORY.md section 8).
//!
//! ```
//! use hemiprint::footprint::epnl::{noy, NOY_TABLE};
//! // Table A2-3 band 14 (1 kHz): 40 dB is SPL(b), so n = 10^(M(b)·0) = 1 noy.
//! assert!((noy(13, 40.0) - 1.0).abs() < 1e-12);
//! assert_eq!(NOY_TABLE.len(), 24);
//! ```
//!
//! References: ICAO Annex 16, Vol. I, 8th ed. (2017), Appendix 2, §§4.2-4.7 and Tables
//! A2-2, A2-3 (identical to 14 CFR Part 36 App. A36.4, Tables A36-2, A36-3); ICAO Doc 9501
//! Environmental Technical Manual Vol. I, 2nd ed. (2015), Table 3.7 (worked tone correction).

/// Nominal centre frequencies (Hz) of the 24 EPNL bands, band number `i = 1..24` at index
/// `i − 1`.
pub const EPNL_BANDS_HZ: [f64; 24] = [
    50.0, 63.0, 80.0, 100.0, 125.0, 160.0, 200.0, 250.0, 315.0, 400.0, 500.0, 630.0, 800.0, 1000.0,
    1250.0, 1600.0, 2000.0, 2500.0, 3150.0, 4000.0, 5000.0, 6300.0, 8000.0, 10000.0,
];

/// One row of Table A2-3: `SPL(a), SPL(b), SPL(c), SPL(d), SPL(e)` in dB and
/// `M(b), M(c), M(d), M(e)` in 1/dB (`SPL(a) = ∞` where the table has no value).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct NoyConstants {
    /// SPL(a), dB.
    pub spl_a: f64,
    /// SPL(b), dB.
    pub spl_b: f64,
    /// SPL(c), dB.
    pub spl_c: f64,
    /// SPL(d), dB.
    pub spl_d: f64,
    /// SPL(e), dB.
    pub spl_e: f64,
    /// M(b).
    pub m_b: f64,
    /// M(c).
    pub m_c: f64,
    /// M(d).
    pub m_d: f64,
    /// M(e).
    pub m_e: f64,
}

const fn row(v: [f64; 9]) -> NoyConstants {
    NoyConstants {
        spl_a: v[0],
        spl_b: v[1],
        spl_c: v[2],
        spl_d: v[3],
        spl_e: v[4],
        m_b: v[5],
        m_c: v[6],
        m_d: v[7],
        m_e: v[8],
    }
}

const INF: f64 = f64::INFINITY;

/// ICAO Annex 16 Vol. I App. 2 Table A2-3 (= 14 CFR 36 Table A36-3), bands 1..24.
pub const NOY_TABLE: [NoyConstants; 24] = [
    row([
        91.0, 64.0, 52.0, 49.0, 55.0, 0.043478, 0.030103, 0.07952, 0.058098,
    ]),
    row([
        85.9, 60.0, 51.0, 44.0, 51.0, 0.040570, 0.030103, 0.06816, 0.058098,
    ]),
    row([
        87.3, 56.0, 49.0, 39.0, 46.0, 0.036831, 0.030103, 0.06816, 0.052288,
    ]),
    row([
        79.9, 53.0, 47.0, 34.0, 42.0, 0.036831, 0.030103, 0.05964, 0.047534,
    ]),
    row([
        79.8, 51.0, 46.0, 30.0, 39.0, 0.035336, 0.030103, 0.053013, 0.043573,
    ]),
    row([
        76.0, 48.0, 45.0, 27.0, 36.0, 0.033333, 0.030103, 0.053013, 0.043573,
    ]),
    row([
        74.0, 46.0, 43.0, 24.0, 33.0, 0.033333, 0.030103, 0.053013, 0.040221,
    ]),
    row([
        74.9, 44.0, 42.0, 21.0, 30.0, 0.032051, 0.030103, 0.053013, 0.037349,
    ]),
    row([
        94.6, 42.0, 41.0, 18.0, 27.0, 0.030675, 0.030103, 0.053013, 0.034859,
    ]),
    row([
        INF, 40.0, 40.0, 16.0, 25.0, 0.030103, 0.0, 0.053013, 0.034859,
    ]),
    row([
        INF, 40.0, 40.0, 16.0, 25.0, 0.030103, 0.0, 0.053013, 0.034859,
    ]),
    row([
        INF, 40.0, 40.0, 16.0, 25.0, 0.030103, 0.0, 0.053013, 0.034859,
    ]),
    row([
        INF, 40.0, 40.0, 16.0, 25.0, 0.030103, 0.0, 0.053013, 0.034859,
    ]),
    row([
        INF, 40.0, 40.0, 16.0, 25.0, 0.030103, 0.0, 0.053013, 0.034859,
    ]),
    row([
        INF, 38.0, 38.0, 15.0, 23.0, 0.030103, 0.0, 0.05964, 0.034859,
    ]),
    row([
        INF, 34.0, 34.0, 12.0, 21.0, 0.02996, 0.0, 0.053013, 0.040221,
    ]),
    row([INF, 32.0, 32.0, 9.0, 18.0, 0.02996, 0.0, 0.053013, 0.037349]),
    row([INF, 30.0, 30.0, 5.0, 15.0, 0.02996, 0.0, 0.047712, 0.034859]),
    row([INF, 29.0, 29.0, 4.0, 14.0, 0.02996, 0.0, 0.047712, 0.034859]),
    row([INF, 29.0, 29.0, 5.0, 14.0, 0.02996, 0.0, 0.053013, 0.034859]),
    row([INF, 30.0, 30.0, 6.0, 15.0, 0.02996, 0.0, 0.053013, 0.034859]),
    row([INF, 31.0, 31.0, 10.0, 17.0, 0.02996, 0.0, 0.06816, 0.037349]),
    row([
        44.3, 37.0, 34.0, 17.0, 23.0, 0.042285, 0.02996, 0.07952, 0.037349,
    ]),
    row([
        50.7, 41.0, 37.0, 21.0, 29.0, 0.042285, 0.02996, 0.05964, 0.043573,
    ]),
];

/// Record interval of the EPNL procedure, s (App. 2 §4.5).
pub const EPNL_STEP_S: f64 = 0.5;
/// Normalising time constant `T` of the duration correction, s (App. 2 §4.5.1).
pub const EPNL_NORMALISING_TIME_S: f64 = 10.0;

/// Perceived noisiness `n` (noy) of band `band` (0-based, 0 = 50 Hz) at level `spl_db`,
/// App. 2 §4.7.1 with Table A2-3; 0 below SPL(d), for a NaN level or a band out of range.
pub fn noy(band: usize, spl_db: f64) -> f64 {
    let Some(c) = NOY_TABLE.get(band) else {
        return 0.0;
    };
    let l = spl_db;
    if l.is_nan() {
        0.0
    } else if l >= c.spl_a {
        10f64.powf(c.m_c * (l - c.spl_c))
    } else if l >= c.spl_b {
        10f64.powf(c.m_b * (l - c.spl_b))
    } else if l >= c.spl_e {
        0.3 * 10f64.powf(c.m_e * (l - c.spl_e))
    } else if l >= c.spl_d {
        0.1 * 10f64.powf(c.m_d * (l - c.spl_d))
    } else {
        0.0
    }
}

/// Perceived noise level `PNL = 40 + (10/lg 2) lg N`, `N = 0.85 n_max + 0.15 Σ n`, PNdB,
/// of a 24-band spectrum (App. 2 §4.2.1 Steps 2-3); NaN when `N = 0` or the spectrum does
/// not have 24 bands.
pub fn perceived_noise_level_pndb(spl_db: &[f64]) -> f64 {
    if spl_db.len() != 24 {
        return f64::NAN;
    }
    let n: Vec<f64> = spl_db.iter().enumerate().map(|(i, &l)| noy(i, l)).collect();
    let max = n.iter().copied().fold(0.0, f64::max);
    let total = 0.85 * max + 0.15 * n.iter().sum::<f64>();
    if total > 0.0 {
        40.0 + 10.0 / 2f64.log10() * total.log10()
    } else {
        f64::NAN
    }
}

/// Intermediate and final values of the tone correction of one spectrum (App. 2 §4.3),
/// each 24 long (NaN where a step does not define a value).
#[derive(Debug, Clone, PartialEq)]
pub struct ToneCorrection {
    /// Step 1: slopes `S(i)`.
    pub slope: Vec<f64>,
    /// Step 2: `|S(i) − S(i−1)|`.
    pub slope_change: Vec<f64>,
    /// Step 4: `SPL'(i)`.
    pub spl_prime: Vec<f64>,
    /// Step 5: `S'(i)`.
    pub slope_prime: Vec<f64>,
    /// Step 6: `S̄(i)`.
    pub slope_bar: Vec<f64>,
    /// Step 7: `SPL''(i)`.
    pub spl_double_prime: Vec<f64>,
    /// Step 8: `F(i)` (0 below 1.5 dB).
    pub f: Vec<f64>,
    /// Step 9: `C(i)` (Table A2-2).
    pub c: Vec<f64>,
    /// Step 10: `C_max`.
    pub c_max: f64,
}

/// Tone correction factor `C` (dB) of level difference `f_db` in a band of nominal
/// frequency `frequency_hz` (App. 2 Table A2-2).
pub fn tone_correction_factor_db(frequency_hz: f64, f_db: f64) -> f64 {
    let mid = (500.0..=5000.0).contains(&frequency_hz);
    if f_db.is_nan() || f_db < 1.5 {
        0.0
    } else if f_db < 3.0 {
        if mid {
            2.0 * f_db / 3.0 - 1.0
        } else {
            f_db / 3.0 - 0.5
        }
    } else if f_db < 20.0 {
        if mid { f_db / 3.0 } else { f_db / 6.0 }
    } else if mid {
        20.0 / 3.0
    } else {
        10.0 / 3.0
    }
}

/// The ten-step tone correction of a 24-band spectrum (App. 2 §4.3.1), starting at band
/// `start` (0-based: 0 = 50 Hz for helicopters, 2 = 80 Hz for aeroplanes); bands below
/// `start` take no part. `None` unless the spectrum has 24 bands and `start <= 21`.
///
/// The procedure runs over the bands with data: from the first to the last band above 0 dB
/// at or after `start` (a band missing at an edge, as 10 kHz far from the track, is not a
/// 0 dB cliff beside a tone).
///
/// *Departure*: inside that range, a band without data, or below 0 dB re 20 µPa, enters as 0 dB. The procedure
/// is written for measured spectra, whose bands never fall below the measurement's floor; a
/// predicted spectrum's high bands far from the track fall to −100 dB or less under
/// absorption, and the slopes between such bands would be read as tones (up to 6.7 dB of
/// correction from bands that carry no noy). 0 dB is below every band's noy threshold
/// (Table A2-3), so the floor changes no audible band.
pub fn tone_correction(spl_db: &[f64], start: usize) -> Option<ToneCorrection> {
    const N: usize = 24;
    if spl_db.len() != N || start > N - 3 {
        return None;
    }
    let spl: Vec<f64> = spl_db
        .iter()
        .map(|&l| if l.is_finite() { l.max(0.0) } else { 0.0 })
        .collect();
    let nan = f64::NAN;
    // The procedure runs over the bands with data: from the first to the last band above
    // 0 dB at or after `start` (a band missing at an edge of the spectrum would otherwise
    // be a 0 dB cliff read as a tone next to it).
    let has_data = |l: f64| l.is_finite() && l > 0.0;
    let first = (start..N).find(|&i| has_data(spl_db[i]));
    let last = (start..N).rev().find(|&i| has_data(spl_db[i]));
    let (start, n_top) = match (first, last) {
        (Some(a), Some(b)) if b >= a + 2 => (a, b + 1),
        _ => {
            // Fewer than three bands with data: no tone can be identified.
            return Some(ToneCorrection {
                slope: vec![nan; N],
                slope_change: vec![nan; N],
                spl_prime: spl.clone(),
                slope_prime: vec![nan; N],
                slope_bar: vec![nan; N],
                spl_double_prime: vec![nan; N],
                f: vec![0.0; N],
                c: vec![0.0; N],
                c_max: 0.0,
            });
        }
    };
    tone_procedure(&spl, start, n_top)
}

/// Steps 1-10 of the tone correction on bands `start..n_top` of `spl` (24 levels, dB).
fn tone_procedure(spl: &[f64], start: usize, n_top: usize) -> Option<ToneCorrection> {
    const N: usize = 24;
    let nan = f64::NAN;
    // Step 1: slopes from the band above the start band.
    let mut s = vec![nan; N];
    for i in start + 1..n_top {
        s[i] = spl[i] - spl[i - 1];
    }
    // Steps 2-3: encircle slope changes > 5 dB and the SPL they point at.
    let mut ds = vec![nan; N];
    let mut encircled = [false; N];
    for i in start + 2..n_top {
        ds[i] = (s[i] - s[i - 1]).abs();
        if ds[i] > 5.0 {
            if s[i] > 0.0 && s[i] > s[i - 1] {
                encircled[i] = true;
            } else if s[i] <= 0.0 && s[i - 1] > 0.0 {
                encircled[i - 1] = true;
            }
        }
    }
    // Step 4: new levels SPL'.
    let mut sp = spl.to_vec();
    for i in start..n_top {
        if encircled[i] {
            sp[i] = if i + 1 < n_top {
                0.5 * (spl[i - 1] + spl[i + 1])
            } else {
                spl[n_top - 2] + s[n_top - 2]
            };
        }
    }
    // Step 5: new slopes S', with S'(start) = S'(start+1) and an imaginary 25th band.
    let mut s_prime = [nan; N + 1];
    for i in start + 1..n_top {
        s_prime[i] = sp[i] - sp[i - 1];
    }
    s_prime[start] = s_prime[start + 1];
    s_prime[n_top] = s_prime[n_top - 1];
    // Step 6: mean of three adjacent slopes, bands start..23.
    let mut s_bar = vec![nan; N];
    for i in start..n_top - 1 {
        s_bar[i] = (s_prime[i] + s_prime[i + 1] + s_prime[i + 2]) / 3.0;
    }
    // Step 7: final background levels SPL''.
    let mut spp = vec![nan; N];
    spp[start] = spl[start];
    for i in start + 1..n_top {
        spp[i] = spp[i - 1] + s_bar[i - 1];
    }
    // Steps 8-10.
    let mut f = vec![0.0; N];
    let mut c = vec![0.0; N];
    let mut c_max: f64 = 0.0;
    for i in start..n_top {
        let d = spl[i] - spp[i];
        f[i] = if d >= 1.5 { d } else { 0.0 };
        c[i] = tone_correction_factor_db(EPNL_BANDS_HZ[i], f[i]);
        c_max = c_max.max(c[i]);
    }
    Some(ToneCorrection {
        slope: s,
        slope_change: ds,
        spl_prime: sp,
        slope_prime: s_prime[..N].to_vec(),
        slope_bar: s_bar,
        spl_double_prime: spp,
        f,
        c,
        c_max,
    })
}

/// Duration correction `D = 10 lg[(Δt/T) Σ_{k_F}^{k_L} 10^{PNLT(k)/10}] − PNLTM`, dB, over
/// the 10 dB-down period (first to last record within 10 dB of PNLTM, inclusive), with
/// `Δt = 0.5 s`, `T = 10 s` (App. 2 §4.5.1); NaN for an empty or all-NaN history.
pub fn duration_correction_db(pnlt_db: &[f64], pnltm_db: f64) -> f64 {
    let threshold = pnltm_db - 10.0;
    let first = pnlt_db.iter().position(|&l| l >= threshold);
    let last = pnlt_db.iter().rposition(|&l| l >= threshold);
    let (Some(a), Some(b)) = (first, last) else {
        return f64::NAN;
    };
    let sum: f64 = pnlt_db[a..=b]
        .iter()
        .filter(|l| l.is_finite())
        .map(|&l| 10f64.powf(l / 10.0))
        .sum();
    10.0 * (EPNL_STEP_S / EPNL_NORMALISING_TIME_S * sum).log10() - pnltm_db
}

/// The EPNL and its parts.
#[derive(Debug, Clone, PartialEq)]
pub struct Epnl {
    /// Effective perceived noise level, EPNdB.
    pub epnl_db: f64,
    /// Maximum tone-corrected perceived noise level (band-sharing adjusted), TPNdB.
    pub pnltm_db: f64,
    /// Duration correction, dB.
    pub duration_correction_db: f64,
    /// Band-sharing adjustment added to PNLTM, dB.
    pub band_sharing_db: f64,
    /// PNLT of every record, TPNdB.
    pub pnlt_db: Vec<f64>,
}

/// EPNL of 24-band spectra `spectra[k]` at 0.5 s records (App. 2 §§4.2-4.5; module
/// documentation); `start` as in [`tone_correction`]. `None` for no record or a record
/// without 24 bands.
pub fn epnl(spectra: &[Vec<f64>], start: usize) -> Option<Epnl> {
    if spectra.is_empty() {
        return None;
    }
    let mut pnl = Vec::with_capacity(spectra.len());
    let mut c = Vec::with_capacity(spectra.len());
    for s in spectra {
        pnl.push(perceived_noise_level_pndb(s));
        c.push(tone_correction(s, start)?.c_max);
    }
    epnl_of_records(&pnl, &c)
}

/// EPNL of 0.5 s records from their perceived noise levels `pnl_pndb` and tone corrections
/// `c_db` (`C_max` per record): `PNLT = PNL + C`, PNLTM with the band-sharing adjustment,
/// the duration correction over the 10 dB-down period of the unadjusted records (App. 2
/// §4.4-4.6). `None` for mismatched lengths or no finite record.
pub fn epnl_of_records(pnl_pndb: &[f64], c_db: &[f64]) -> Option<Epnl> {
    if pnl_pndb.len() != c_db.len() {
        return None;
    }
    let c = c_db;
    let pnlt: Vec<f64> = pnl_pndb.iter().zip(c).map(|(p, c)| p + c).collect();
    let (km, &peak) = pnlt
        .iter()
        .enumerate()
        .filter(|(_, l)| l.is_finite())
        .max_by(|a, b| a.1.total_cmp(b.1))?;
    let band_sharing = if km >= 2 && km + 2 < c.len() {
        let mean = c[km - 2..=km + 2].iter().sum::<f64>() / 5.0;
        (mean - c[km]).max(0.0)
    } else {
        0.0
    };
    let pnltm = peak + band_sharing;
    // The 10 dB-down period and the duration sum come from the unadjusted records and
    // their unadjusted peak; the band-sharing adjustment is then added through PNLTM.
    // (With D taken against the adjusted PNLTM, `PNLTM + D` would cancel the adjustment
    // and the higher threshold could shorten the period: the adjustment would lower EPNL.)
    let d = duration_correction_db(&pnlt, peak);
    Some(Epnl {
        epnl_db: pnltm + d,
        pnltm_db: pnltm,
        duration_correction_db: d,
        band_sharing_db: band_sharing,
        pnlt_db: pnlt,
    })
}

/// The 24 EPNL bands' positions in a band grid (by nominal frequency), `None` if any is
/// absent.
pub fn epnl_band_positions(grid: &crate::acoustics::bands::BandGrid) -> Option<Vec<usize>> {
    EPNL_BANDS_HZ
        .iter()
        .map(|&f| crate::acoustics::bands::Band::from_nominal_hz(f).and_then(|b| grid.position(b)))
        .collect()
}

/// EPNL of a predicted history: band levels `levels_db` (instant-major, `band_count` per
/// instant, on a grid whose EPNL bands sit at `positions`) at increasing reception times
/// `times_s`, resampled every 0.5 s from the first reception time by linear interpolation
/// in dB (module documentation), helicopter tone rule (start at 50 Hz).
pub fn epnl_from_history(
    times_s: &[f64],
    levels_db: &[f64],
    band_count: usize,
    positions: &[usize],
) -> Option<Epnl> {
    if times_s.len() < 2 || levels_db.len() != times_s.len() * band_count {
        return None;
    }
    let (t0, t1) = (times_s[0], times_s[times_s.len() - 1]);
    if t1.partial_cmp(&t0) != Some(std::cmp::Ordering::Greater) {
        return None;
    }
    let records = ((t1 - t0) / EPNL_STEP_S).floor() as usize + 1;
    let mut spectra = Vec::with_capacity(records);
    let mut j = 0;
    for k in 0..records {
        let t = t0 + k as f64 * EPNL_STEP_S;
        while j + 2 < times_s.len() && times_s[j + 1] < t {
            j += 1;
        }
        let (ta, tb) = (times_s[j], times_s[j + 1]);
        let w = ((t - ta) / (tb - ta)).clamp(0.0, 1.0);
        let s: Vec<f64> = positions
            .iter()
            .map(|&p| {
                let a = levels_db[j * band_count + p];
                let b = levels_db[(j + 1) * band_count + p];
                match (a.is_finite(), b.is_finite()) {
                    (true, true) => a + w * (b - a),
                    (true, false) => a,
                    (false, true) => b,
                    _ => f64::NAN,
                }
            })
            .collect();
        spectra.push(s);
    }
    epnl(&spectra, 0)
}
