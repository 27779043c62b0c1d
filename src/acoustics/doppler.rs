//! Doppler frequency shift of a moving source and the energy-preserving re-mapping of a
//! one-third-octave band energy spectrum onto shifted bands.
//!
//! **Convention.** `M_r = (v_s · e) / c`, the source velocity `v_s` projected on the unit
//! vector `e` from the source (at emission) to the observer, over the speed of sound: `M_r > 0`
//! when the source approaches the observer. A stationary observer then hears
//! `f_obs = f_src / (1 - M_r)`, the classical Doppler factor of a source moving through
//! still air (e.g. A. P. Dowling, J. E. Ffowcs Williams, *Sound and Sources of Sound*,
//! Ellis Horwood 1983, chapter on moving sources), removed from the measured spectra and
//! re-applied in prediction by the seed tool.
//!
//! **Re-mapping.** Each band's energy (mean-square pressure) is assumed uniform per Hz over
//! its band `[f1, f2]`; it moves to `[D f1, D f2]` and is split over the grid bands by
//! overlap. Only the spectrum's shape moves: the band energies are not scaled, so the total
//! is conserved when nothing leaves the grid. Any change of amplitude with Mach number
//! (convective amplification) is not this function's business.
//! - Energy shifted outside the grid (below the first band, above the last, or into a gap of
//!   a non-contiguous grid) is lost; a band fed only from outside the grid receives 0.
//! - **Missing values:** a NaN source energy makes NaN every target band that receives a
//!   non-zero share of it (unknown is not silently zero); other targets are unaffected.
//! - **Inverse (back-propagation):** the mapping from received bands back to emitted bands
//!   is `remap_band_energies(received, grid, 1.0 / factor)`. It is an exact inverse only of
//!   the support, not of the values: each re-mapping smears energy over adjacent bands
//!   (by the fraction `|lg D| / (1/3 octave)`), so `D` then `1/D` returns a smooth spectrum
//!   within the error stated in `tests/acoustics/doppler.rs` and blurs sharp peaks.
//!
//! ```
//! use hemiprint::acoustics::bands::BandGrid;
//! use hemiprint::acoustics::doppler::{doppler_frequency_factor, remap_band_energies};
//! let grid = BandGrid::standard_50_to_10k();
//! let d = doppler_frequency_factor(0.0);
//! let e = vec![1.0; grid.len()];
//! assert_eq!(remap_band_energies(&e, &grid, d), e);
//! ```

use super::bands::{Band, BandGrid, FIRST_INDEX, LAST_INDEX};
use super::levels::{db_from_energy, energies_from_db_f32, energy_from_db, energy_from_db_exp};

/// Doppler frequency factor `D = f_obs / f_src = 1 / (1 - M_r)` for radial Mach number `M_r`
/// (positive approaching, see module docs). Returns NaN for `M_r >= 1` (supersonic
/// approach: no single reception) and for NaN input.
pub fn doppler_frequency_factor(radial_mach: f64) -> f64 {
    if radial_mach.is_nan() || radial_mach >= 1.0 {
        return f64::NAN;
    }
    1.0 / (1.0 - radial_mach)
}

/// Re-maps band energies (linear, e.g. mean-square pressure, one per band of `grid`) of a
/// spectrum shifted in frequency by `factor` (`f → factor · f`) onto the bands of `grid`,
/// conserving energy by overlap (see module docs for edge and NaN rules). `energies` longer
/// than the grid are truncated, shorter ones treated as zero beyond their end; a non-finite
/// or non-positive `factor` gives all NaN.
pub fn remap_band_energies(energies: &[f64], grid: &BandGrid, factor: f64) -> Vec<f64> {
    let n = grid.len();
    if !(factor.is_finite() && factor > 0.0) {
        return vec![f64::NAN; n];
    }
    let edges: Vec<(f64, f64)> = grid
        .bands()
        .iter()
        .map(|b| (b.lower_edge_hz(), b.upper_edge_hz()))
        .collect();
    if factor == 1.0 {
        let mut out: Vec<f64> = energies.iter().take(n).copied().collect();
        out.resize(n, 0.0);
        return out;
    }
    let mut out = vec![0.0; n];
    overlap_into(&energies[..energies.len().min(n)], &edges, factor, &mut out);
    out
}

/// Adds to `out` (one value per band of `edges`) the energies `input` (one per band of
/// `edges`, in order) shifted by `factor`, each split over the bands it overlaps in
/// proportion to the overlap: the re-mapping of [`remap_band_energies`].
fn overlap_into(input: &[f64], edges: &[(f64, f64)], factor: f64, out: &mut [f64]) {
    for (i, &e) in input.iter().enumerate() {
        let (lo, hi) = (edges[i].0 * factor, edges[i].1 * factor);
        let width = hi - lo;
        // Targets overlapping [lo, hi]: edges ascending, so scan from the first band whose
        // upper edge exceeds lo.
        let start = edges.partition_point(|&(_, up)| up <= lo);
        for (j, &(f1, f2)) in edges.iter().enumerate().skip(start) {
            if f1 >= hi {
                break;
            }
            let overlap = hi.min(f2) - lo.max(f1);
            if overlap > 0.0 {
                out[j] += e * overlap / width;
            }
        }
    }
}
/// Bands added on each side of the grid before a Doppler re-mapping (two bands cover
/// |M_r| up to 0.37).
pub const DOPPLER_PAD_BANDS: i32 = 2;

/// The grid a Doppler re-mapping works on: `bands` extended by up to
/// [`DOPPLER_PAD_BANDS`] bands on each side when it is contiguous (within the named bands
/// 10 Hz..20 kHz), with the number of bands added below and above.
pub fn doppler_padded_grid(bands: &BandGrid) -> (BandGrid, i32, i32) {
    let contiguous = bands
        .bands()
        .windows(2)
        .all(|w| w[1].index == w[0].index + 1);
    let (Some(first), Some(last)) = (bands.bands().first(), bands.bands().last()) else {
        return (bands.clone(), 0, 0);
    };
    let (first, last) = (first.index, last.index);
    let below = if contiguous {
        (first - FIRST_INDEX).clamp(0, DOPPLER_PAD_BANDS)
    } else {
        0
    };
    let above = if contiguous {
        (LAST_INDEX - last).clamp(0, DOPPLER_PAD_BANDS)
    } else {
        0
    };
    let grid = if below + above > 0 {
        BandGrid::contiguous(
            Band {
                index: first - below,
            },
            Band {
                index: last + above,
            },
        )
    } else {
        bands.clone()
    };
    (grid, below, above)
}

/// The Doppler re-mapping's padded spectrum: `below` bands under the first band and
/// `above` bands over the last, their levels extrapolated linearly in dB from the two edge
/// bands (slope `L_edge − L_inner` limited to ±6 dB per band; flat when a neighbour is
/// missing or the spectrum has one band), around `levels_db` itself. The padding rule of
/// [`remap_levels_db`] (THEORY.md section 3.4), shared by the prediction's fast re-mappings.
/// Empty for an empty spectrum.
pub(crate) fn padded_levels_db(
    levels_db: &[f64],
    below: usize,
    above: usize,
) -> impl Iterator<Item = f64> + '_ {
    let n = levels_db.len();
    let slope = |inner: f64, edge: f64| {
        let s = edge - inner;
        if s.is_finite() {
            s.clamp(-6.0, 6.0)
        } else {
            0.0
        }
    };
    let (low, high) = if n > 1 {
        (
            slope(levels_db[1], levels_db[0]),
            slope(levels_db[n - 2], levels_db[n - 1]),
        )
    } else {
        (0.0, 0.0)
    };
    let (first, last) = match (levels_db.first(), levels_db.last()) {
        (Some(&f), Some(&l)) => (f, l),
        _ => (f64::NAN, f64::NAN),
    };
    let (below, above) = if n == 0 { (0, 0) } else { (below, above) };
    (0..below)
        .rev()
        .map(move |k| first + low * (k + 1) as f64)
        .chain(levels_db.iter().copied())
        .chain((0..above).map(move |k| last + high * (k + 1) as f64))
}

/// Re-maps band levels in dB by the frequency factor `factor` with the energy-preserving
/// band re-mapping ([`remap_band_energies`]).
///
/// Edges: the grid is first extended by [`DOPPLER_PAD_BANDS`] bands on each side, their
/// levels extrapolated linearly in dB from the two edge bands, so that the edge bands
/// receive the energy the shift brings in instead of losing it; the extension is cropped
/// after the re-mapping. Missing data: a received band is missing (`NaN`) when more
/// than half of its flat-spectrum weight comes from missing input bands.
pub fn remap_levels_db(levels_db: &[f64], bands: &BandGrid, factor: f64) -> Vec<f64> {
    if factor == 1.0 || levels_db.is_empty() {
        return levels_db.to_vec();
    }
    let (grid, below, above) = doppler_padded_grid(bands);
    let mut padded = Vec::with_capacity(grid.len());
    padded.extend(padded_levels_db(
        levels_db,
        below.max(0) as usize,
        above.max(0) as usize,
    ));
    let energies: Vec<f64> = padded
        .iter()
        .map(|&l| if l.is_nan() { 0.0 } else { energy_from_db(l) })
        .collect();
    let shifted = remap_band_energies(&energies, &grid, factor);
    let any_missing = padded.iter().any(|l| l.is_nan());
    let missing_share = any_missing.then(|| {
        let widths: Vec<f64> = grid.bands().iter().map(|b| b.bandwidth_hz()).collect();
        let mask: Vec<f64> = padded
            .iter()
            .zip(&widths)
            .map(|(l, w)| if l.is_nan() { *w } else { 0.0 })
            .collect();
        let all = remap_band_energies(&widths, &grid, factor);
        let missing = remap_band_energies(&mask, &grid, factor);
        missing
            .iter()
            .zip(&all)
            .map(|(m, a)| if *a > 0.0 { m / a } else { 1.0 })
            .collect::<Vec<f64>>()
    });
    (below as usize..below as usize + levels_db.len())
        .map(|i| match &missing_share {
            Some(share) if share[i] > 0.5 => f64::NAN,
            _ if shifted[i] > 0.0 => db_from_energy(shifted[i]),
            _ => f64::NAN,
        })
        .collect()
}

/// Precomputed band edges of the padded grid of [`remap_levels_db_into`].
#[derive(Debug, Clone)]
pub struct RemapGrid {
    below: usize,
    above: usize,
    /// (lower, upper) edge of every padded band, Hz.
    edges: Vec<(f64, f64)>,
    widths: Vec<f64>,
    /// The same bandwidths in `f32`, for the single-precision re-mapping.
    widths_f32: Vec<f32>,
    /// Edge ratio `q` when the padded grid is geometric and contiguous (base-ten
    /// one-third-octave bands: `q = 10^{1/10}`): the re-mapping is then a two-tap filter.
    geometric_ratio: Option<f64>,
}

impl RemapGrid {
    /// The padded grid of `bands` (as [`remap_levels_db`] builds it).
    pub fn new(bands: &BandGrid) -> RemapGrid {
        let (grid, below, above) = doppler_padded_grid(bands);
        let edges: Vec<(f64, f64)> = grid
            .bands()
            .iter()
            .map(|b| (b.lower_edge_hz(), b.upper_edge_hz()))
            .collect();
        let q = edges[0].1 / edges[0].0;
        let geometric = edges
            .iter()
            .all(|&(lo, hi)| ((hi / lo) / q - 1.0).abs() < 1e-12)
            && edges
                .windows(2)
                .all(|w| (w[1].0 / w[0].1 - 1.0).abs() < 1e-12);
        RemapGrid {
            below: below as usize,
            above: above as usize,
            geometric_ratio: geometric.then_some(q),
            edges: grid
                .bands()
                .iter()
                .map(|b| (b.lower_edge_hz(), b.upper_edge_hz()))
                .collect(),
            widths: grid.bands().iter().map(|b| b.bandwidth_hz()).collect(),
            widths_f32: grid
                .bands()
                .iter()
                .map(|b| b.bandwidth_hz() as f32)
                .collect(),
        }
    }
}

impl RemapGrid {
    /// Bands padded below the grid before a re-mapping.
    pub(crate) fn padding_below(&self) -> usize {
        self.below
    }

    /// Bands padded above the grid.
    pub(crate) fn padding_above(&self) -> usize {
        self.above
    }

    /// Bandwidths of the padded grid, Hz.
    pub(crate) fn padded_widths_hz(&self) -> &[f64] {
        &self.widths
    }

    /// Bandwidths of the padded grid in `f32`, Hz.
    pub(crate) fn padded_widths_hz_f32(&self) -> &[f32] {
        &self.widths_f32
    }

    /// Edge ratio `q` of a geometric contiguous padded grid (the two-tap case).
    pub(crate) fn geometric_ratio(&self) -> Option<f64> {
        self.geometric_ratio
    }
}

/// The two-tap parameters `(k, a)` of a re-mapping by `factor` on a geometric grid of edge
/// ratio `q`: `q^k <= factor < q^{k+1}` and the share `a` of a band that stays in the
/// lower of its two target bands ([`overlap_remap`]).
pub(crate) fn two_tap(q: f64, factor: f64) -> (i64, f64) {
    let k = (factor.ln() / q.ln()).floor();
    let qk = q.powf(k);
    // Guard against rounding at a band ratio: keep q^k <= r < q^{k+1}.
    let (k, qk) = if qk > factor {
        (k - 1.0, qk / q)
    } else if qk * q <= factor {
        (k + 1.0, qk * q)
    } else {
        (k, qk)
    };
    let a = ((qk * q - factor) / (factor * (q - 1.0))).clamp(0.0, 1.0);
    (k as i64, a)
}

/// Scratch buffers of [`remap_levels_db_into`].
#[derive(Debug, Clone, Default)]
pub struct RemapScratch {
    padded: Vec<f64>,
    energies: Vec<f64>,
    shifted: Vec<f64>,
    mask: Vec<f64>,
    all: Vec<f64>,
    missing: Vec<f64>,
}

/// Overlap re-mapping (as [`remap_band_energies`]). On a
/// geometric grid of edge ratio `q`, source band `i` shifted by `factor = r` spans
/// `[q^i r, q^{i+1} r]·e_0`, which with `q^k <= r < q^{k+1}` falls in bands `i+k` and
/// `i+k+1`, split at `q^{i+k+1} e_0`: the share `a = (q^{k+1} − r) / (r (q − 1))` goes to
/// the lower band whatever `i` — a two-tap filter, exact for that grid.
fn overlap_remap(
    input: &[f64],
    edges: &[(f64, f64)],
    geometric_ratio: Option<f64>,
    factor: f64,
    out: &mut Vec<f64>,
) {
    out.clear();
    out.resize(edges.len(), 0.0);
    if let Some(q) = geometric_ratio {
        let (k, a) = two_tap(q, factor);
        let n = edges.len() as i64;
        for (i, &e) in input.iter().enumerate() {
            let lower = i as i64 + k;
            if (0..n).contains(&lower) {
                out[lower as usize] += a * e;
            }
            if (0..n).contains(&(lower + 1)) {
                out[(lower + 1) as usize] += (1.0 - a) * e;
            }
        }
        return;
    }
    overlap_into(input, edges, factor, out);
}

/// [`remap_levels_db`] into `out` without allocation after warm-up
/// (same result up to rounding).
pub fn remap_levels_db_into(
    levels_db: &[f64],
    grid: &RemapGrid,
    factor: f64,
    s: &mut RemapScratch,
    out: &mut [f64],
) {
    remap_energies_into(levels_db, grid, factor, s, out);
    for o in out.iter_mut().take(levels_db.len()) {
        *o = if o.is_nan() {
            f64::NAN
        } else if *o > 0.0 {
            db_from_energy(*o)
        } else {
            f64::NAN
        };
    }
}

/// As [`remap_levels_db_into`] but writing band energies `10^{L/10}` (NaN = missing, 0 =
/// nothing received) instead of levels: the hot loop adds its level terms as energy
/// factors and never takes the logarithm of a band.
pub fn remap_energies_into(
    levels_db: &[f64],
    grid: &RemapGrid,
    factor: f64,
    s: &mut RemapScratch,
    out: &mut [f64],
) {
    let n = levels_db.len();
    if factor == 1.0 || n == 0 {
        for (o, &l) in out.iter_mut().zip(levels_db) {
            *o = if l.is_nan() {
                f64::NAN
            } else {
                energy_from_db_exp(l)
            };
        }
        return;
    }
    if !(factor.is_finite() && factor > 0.0) {
        out[..n].iter_mut().for_each(|o| *o = f64::NAN);
        return;
    }
    s.padded.clear();
    s.padded
        .extend(padded_levels_db(levels_db, grid.below, grid.above));
    s.energies.clear();
    s.energies.extend(s.padded.iter().map(|&l| {
        if l.is_nan() {
            0.0
        } else {
            energy_from_db_exp(l)
        }
    }));
    overlap_remap(
        &s.energies,
        &grid.edges,
        grid.geometric_ratio,
        factor,
        &mut s.shifted,
    );
    let any_missing = s.padded.iter().any(|l| l.is_nan());
    if any_missing {
        s.mask.clear();
        s.mask.extend(
            s.padded
                .iter()
                .zip(&grid.widths)
                .map(|(l, w)| if l.is_nan() { *w } else { 0.0 }),
        );
        overlap_remap(
            &grid.widths,
            &grid.edges,
            grid.geometric_ratio,
            factor,
            &mut s.all,
        );
        overlap_remap(
            &s.mask,
            &grid.edges,
            grid.geometric_ratio,
            factor,
            &mut s.missing,
        );
    }
    for (k, o) in out.iter_mut().enumerate().take(n) {
        let i = grid.below + k;
        let share = if any_missing {
            if s.all[i] > 0.0 {
                s.missing[i] / s.all[i]
            } else {
                1.0
            }
        } else {
            0.0
        };
        // Nothing received (0) is "no data" in dB terms, as remap_levels_db makes it NaN.
        *o = if share > 0.5 || s.shifted[i] <= 0.0 {
            f64::NAN
        } else {
            s.shifted[i]
        };
    }
}

/// Scratch of [`remap_energies_f32_into`].
#[derive(Default)]
pub struct RemapScratchF32 {
    padded: Vec<f32>,
    energies: Vec<f32>,
    mask: Vec<f32>,
}

/// The two-tap filter of a re-mapping `(k, a)`: output band `j` of the padded grid
/// receives `a` of source band `j − k` and `1 − a` of band `j − k − 1` (source bands
/// outside the padded grid carry nothing).
#[inline]
fn two_tap_at(x: &[f32], j: usize, k: i64, a: f32) -> f32 {
    let len = x.len() as i64;
    let j = j as i64 - k;
    let hi = if (0..len).contains(&j) {
        a * x[j as usize]
    } else {
        0.0
    };
    let lo = if (0..len).contains(&(j - 1)) {
        (1.0 - a) * x[(j - 1) as usize]
    } else {
        0.0
    };
    hi + lo
}

/// [`remap_energies_into`] on a geometric padded grid in `f32`: the same padding
/// (extrapolated linearly in dB from the edge bands, slope clamped to ±6 dB per band), the
/// same two-tap filter, the same missing-data rule (a received band more than half of
/// whose width comes from missing bands is missing); band energies into `out`, 0 where
/// the band has no data. `false` (and `out` untouched) without a geometric grid or for a
/// non-finite or non-positive factor.
pub fn remap_energies_f32_into(
    levels_db: &[f64],
    grid: &RemapGrid,
    factor: f64,
    s: &mut RemapScratchF32,
    out: &mut [f32],
) -> bool {
    let n = levels_db.len();
    let Some(q) = grid.geometric_ratio() else {
        return false;
    };
    if n < 2 || !(factor.is_finite() && factor > 0.0) {
        return false;
    }
    s.padded.clear();
    if factor == 1.0 {
        s.padded.extend(levels_db.iter().map(|&l| l as f32));
        energies_from_db_f32(&s.padded, out);
        for (o, l) in out.iter_mut().zip(levels_db) {
            if l.is_nan() {
                *o = 0.0;
            }
        }
        return true;
    }
    let (below, above) = (grid.padding_below(), grid.padding_above());
    s.padded
        .extend(padded_levels_db(levels_db, below, above).map(|l| l as f32));
    s.energies.clear();
    s.energies.resize(s.padded.len(), 0.0);
    energies_from_db_f32(&s.padded, &mut s.energies);
    let any_missing = s.padded.iter().any(|l| l.is_nan());
    if any_missing {
        for (e, l) in s.energies.iter_mut().zip(&s.padded) {
            if l.is_nan() {
                *e = 0.0;
            }
        }
        s.mask.clear();
        s.mask.extend(
            s.padded
                .iter()
                .zip(grid.padded_widths_hz())
                .map(|(l, &w)| if l.is_nan() { w as f32 } else { 0.0 }),
        );
    }
    // Within a band of no shift (|lg factor| < 0.1 for one-third octaves) the two taps
    // follow without logarithms: q^0 = 1 <= factor < q, or q^-1 <= factor < 1.
    let (k, a) = if (1.0..q).contains(&factor) {
        (0, (q - factor) / (factor * (q - 1.0)))
    } else if (1.0 / q..1.0).contains(&factor) {
        (-1, (1.0 - factor) / (factor * (q - 1.0)))
    } else {
        two_tap(q, factor)
    };
    let a = a.clamp(0.0, 1.0) as f32;
    if !any_missing {
        s.mask.clear();
        s.mask.resize(s.padded.len(), 0.0);
    }
    two_tap_remap_f32(
        &s.energies,
        grid.padded_widths_hz_f32(),
        &s.mask,
        below,
        k,
        a,
        &mut out[..n],
    );
    true
}

/// The two-tap filter `(k, a)` of a re-mapping on a geometric padded grid, in `f32`, with
/// the missing-data rule: output band `b` (padded band `j = below + b`) receives
/// `x = a e_{j−k} + (1 − a) e_{j−k−1}` of the padded band energies `energies` (0 where a
/// band has no data); it is missing (0) when more than half of its flat-spectrum width
/// `a w_{j−k} + (1 − a) w_{j−k−1}` comes from bands without data (`missing` holds a
/// band's width where it has none, 0 where it has), or when `x` is not positive. Source
/// bands outside the padded grid carry nothing. `out` holds one value per output band.
#[inline]
pub fn two_tap_remap_f32(
    energies: &[f32],
    widths: &[f32],
    missing: &[f32],
    below: usize,
    k: i64,
    a: f32,
    out: &mut [f32],
) {
    let (n, len) = (out.len(), energies.len());
    let first = below as i64 - k - 1;
    if first >= 0 && first + (n as i64) < len as i64 && widths.len() == len && missing.len() == len
    {
        // Every tap inside the grid: slices, no bounds per band (the hot case).
        let lo = first as usize;
        let (upper, lower) = (&energies[lo + 1..lo + 1 + n], &energies[lo..lo + n]);
        let (w_upper, w_lower) = (&widths[lo + 1..lo + 1 + n], &widths[lo..lo + n]);
        let (m_upper, m_lower) = (&missing[lo + 1..lo + 1 + n], &missing[lo..lo + n]);
        // Both taps inside the grid: `all` is a mean of two bandwidths, positive.
        for (b, o) in out.iter_mut().enumerate() {
            let x = a * upper[b] + (1.0 - a) * lower[b];
            let all = a * w_upper[b] + (1.0 - a) * w_lower[b];
            let m = a * m_upper[b] + (1.0 - a) * m_lower[b];
            *o = if m / all > 0.5 || x <= 0.0 || x.is_nan() {
                0.0
            } else {
                x
            };
        }
        return;
    }
    for (b, o) in out.iter_mut().enumerate() {
        let j = below + b;
        let x = two_tap_at(energies, j, k, a);
        let all = two_tap_at(widths, j, k, a);
        let m = two_tap_at(missing, j, k, a);
        *o = if m / all > 0.5 || all.is_nan() || all <= 0.0 || x <= 0.0 || x.is_nan() {
            0.0
        } else {
            x
        };
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The fast re-mapping equals the general one (up to f32) for shifts of either sign,
    /// including shifts by more than a band and no shift.
    #[test]
    fn fast_remap_equals_the_general_remap() {
        let bands = BandGrid::standard_50_to_10k();
        let grid = RemapGrid::new(&bands);
        let n = bands.len();
        let levels: Vec<f64> = (0..n)
            .map(|b| 80.0 + 12.0 * ((b as f64) * 0.7).sin() - 0.4 * b as f64)
            .collect();
        let mut s = RemapScratchF32::default();
        let mut general = RemapScratch::default();
        for factor in [0.62, 0.8, 0.95, 1.0, 1.0001, 1.07, 1.3, 1.9] {
            let mut fast = vec![0.0f32; n];
            assert!(remap_energies_f32_into(
                &levels, &grid, factor, &mut s, &mut fast
            ));
            let mut want = vec![0.0; n];
            remap_energies_into(&levels, &grid, factor, &mut general, &mut want);
            for b in 0..n {
                assert!(
                    ((fast[b] as f64) / want[b] - 1.0).abs() < 2e-6,
                    "factor {factor} band {b}: {} vs {}",
                    fast[b],
                    want[b]
                );
            }
        }
        // Missing bands, at the edge and inside: the same missing-data rule.
        let mut missing = levels.clone();
        missing[0] = f64::NAN;
        missing[7] = f64::NAN;
        missing[8] = f64::NAN;
        for factor in [0.8, 0.97, 1.0, 1.05, 1.3] {
            let mut fast = vec![0.0f32; n];
            assert!(remap_energies_f32_into(
                &missing, &grid, factor, &mut s, &mut fast
            ));
            let mut want = vec![0.0; n];
            remap_energies_into(&missing, &grid, factor, &mut general, &mut want);
            for b in 0..n {
                if want[b].is_nan() {
                    assert_eq!(fast[b], 0.0, "factor {factor} band {b}");
                } else {
                    assert!(
                        ((fast[b] as f64) / want[b] - 1.0).abs() < 2e-6,
                        "factor {factor} band {b}"
                    );
                }
            }
            assert!(want.iter().any(|x| x.is_nan()));
        }
    }
}
