//! Interpolation of band levels in dB with missing data.
//!
//! The seed tool interpolates spectra linearly in dB: "the final spectrum is obtained by
//! interpolating the four spectra using the tetrahedron barycentric coordinates as weighting
//! coefficient" (DLR seed paper), and likewise with the triangle weights over directions.
//! Measured hemispheres have holes: a band below the background floor at some microphone
//! has no data (FORMAT.md: an empty field, or a level at or below the campaign's
//! `background_db`); hemiprint carries such a level as NaN. The rule here, per band `b`:
//!
//! ```text
//!     L_b = Σ_{i ∈ D_b} w_i L_{i,b} / Σ_{i ∈ D_b} w_i,     D_b = { i : w_i > 0, L_{i,b} finite }
//! ```
//!
//! i.e. the weights are renormalised over the vertices that have data for that band; `L_b` is
//! NaN only when no vertex with a positive weight has data. A missing level is never read as
//! 0 dB. Any non-finite level (NaN, ±∞) counts as missing.
//!
//! Nested use (key weights over hemispheres, direction weights within each hemisphere): apply
//! the rule within each hemisphere first, then across hemispheres with the key weights; a
//! hemisphere whose band came out NaN drops out of that band and the others share its weight.
//!
//! ```
//! use hemiprint::interpolation::interpolate_levels_db;
//! let a = [60.0, f64::NAN];
//! let b = [70.0, 50.0];
//! let l = interpolate_levels_db(&[(0.5, &a[..]), (0.5, &b[..])], 2).unwrap();
//! assert_eq!(l, vec![65.0, 50.0]); // the second band only has b's data
//! ```

use std::ops::{Add, AddAssign, Div, Mul};
use thiserror::Error;

/// Errors of the level interpolation.
#[derive(Debug, Clone, PartialEq, Error)]
pub enum BlendError {
    /// Term `term` has `found` bands where `expected` were asked for: the spectra come from
    /// databases with different band grids.
    #[error("term {term} has {found} bands, expected {expected}")]
    BandCountMismatch {
        /// Index of the offending term.
        term: usize,
        /// Band count asked for.
        expected: usize,
        /// Band count of the term.
        found: usize,
    },
    /// Term `term` has a negative or non-finite weight: weights come from a locate and are
    /// non-negative.
    #[error("term {term} has an invalid weight {weight}")]
    InvalidWeight {
        /// Index of the offending term.
        term: usize,
        /// The weight.
        weight: f64,
    },
}

/// Interpolated band levels `L_b` in dB from `(weight, levels_db)` terms (see the module
/// documentation for the missing-data rule); `band_count` bands.
pub fn interpolate_levels_db(
    terms: &[(f64, &[f64])],
    band_count: usize,
) -> Result<Vec<f64>, BlendError> {
    let mut out = vec![0.0; band_count];
    interpolate_levels_db_into(terms, &mut out)?;
    Ok(out)
}

/// As [`interpolate_levels_db`], writing into `out` (its length is the band count); `out` is
/// unchanged on error.
pub fn interpolate_levels_db_into(
    terms: &[(f64, &[f64])],
    out: &mut [f64],
) -> Result<(), BlendError> {
    for (term, &(weight, levels)) in terms.iter().enumerate() {
        if !weight.is_finite() || weight < 0.0 {
            return Err(BlendError::InvalidWeight { term, weight });
        }
        if levels.len() != out.len() {
            return Err(BlendError::BandCountMismatch {
                term,
                expected: out.len(),
                found: levels.len(),
            });
        }
    }
    let mut blend = LevelBlend::new(out.len());
    for &(w, levels) in terms {
        blend.add(w, levels);
    }
    blend.finish_into(out);
    Ok(())
}

/// The floating-point types the blend runs in: `f64` in the exact prediction, `f32` in
/// the carpet's per-instant emission grid.
pub trait BlendFloat:
    Copy + PartialOrd + Add<Output = Self> + Mul<Output = Self> + Div<Output = Self> + AddAssign
{
    /// 0.
    const ZERO: Self;
    /// Not a number: the level of a band without data.
    const NAN: Self;
    /// Neither NaN nor infinite.
    fn is_finite(self) -> bool;
    /// `10^{x/10}`.
    fn energy_of_db(self) -> Self;
    /// `10 lg x`.
    fn db_of_energy(self) -> Self;
}

impl BlendFloat for f64 {
    const ZERO: f64 = 0.0;
    const NAN: f64 = f64::NAN;
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    fn energy_of_db(self) -> f64 {
        10f64.powf(0.1 * self)
    }
    fn db_of_energy(self) -> f64 {
        10.0 * self.log10()
    }
}

impl BlendFloat for f32 {
    const ZERO: f32 = 0.0;
    const NAN: f32 = f32::NAN;
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    fn energy_of_db(self) -> f32 {
        10f32.powf(0.1 * self)
    }
    fn db_of_energy(self) -> f32 {
        10.0 * self.log10()
    }
}

/// What a blend averages: the levels in dB (the seed method's rule), or the energies
/// `10^{L/10}` (the ECAC Doc 32 / NORAH2 blend of hemispheres across flight conditions,
/// guidance Eq. 8), with the same missing-data rule.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum BlendDomain {
    /// `L = Σ w L_i / Σ w`.
    #[default]
    Decibel,
    /// `L = 10 lg (Σ w 10^{L_i/10} / Σ w)`.
    Energy,
}

/// The blend rule of this module as running sums: per band `Σ w_i` and `Σ w_i L_{i,b}`
/// over the terms with a positive weight and data in the band, then their quotient (NaN
/// where no term had data). Every dB blend of the prediction — within a hemisphere over
/// directions, across hemispheres or conditions with the key weights, in `f64` or `f32` —
/// is this one. Terms may be added in any number; the sums are in the order they come.
#[derive(Debug, Clone, Default)]
pub struct LevelBlend<T> {
    sum_w: Vec<T>,
    sum_wl: Vec<T>,
    domain: BlendDomain,
}

impl<T: BlendFloat> LevelBlend<T> {
    /// Empty sums over `bands` bands, blending in dB.
    pub fn new(bands: usize) -> LevelBlend<T> {
        LevelBlend::in_domain(bands, BlendDomain::Decibel)
    }

    /// Empty sums over `bands` bands, blending in `domain`.
    pub fn in_domain(bands: usize, domain: BlendDomain) -> LevelBlend<T> {
        LevelBlend {
            sum_w: vec![T::ZERO; bands],
            sum_wl: vec![T::ZERO; bands],
            domain,
        }
    }

    /// Back to empty sums (the band count kept).
    pub fn clear(&mut self) {
        self.sum_w.iter_mut().for_each(|x| *x = T::ZERO);
        self.sum_wl.iter_mut().for_each(|x| *x = T::ZERO);
    }

    /// Adds the term `(weight, levels)`: each band whose level is finite, when `weight`
    /// is positive (no branch per band, so that the loop vectorises; adding 0 leaves a
    /// sum as it was).
    #[inline]
    pub fn add<L: Copy + Into<T>>(&mut self, weight: T, levels: &[L]) {
        let positive = weight > T::ZERO;
        if self.domain == BlendDomain::Energy {
            for ((sw, swl), &l) in self
                .sum_w
                .iter_mut()
                .zip(self.sum_wl.iter_mut())
                .zip(levels)
            {
                let l: T = l.into();
                if positive && l.is_finite() {
                    *swl += weight * l.energy_of_db();
                    *sw += weight;
                }
            }
            return;
        }
        for ((sw, swl), &l) in self
            .sum_w
            .iter_mut()
            .zip(self.sum_wl.iter_mut())
            .zip(levels)
        {
            let l: T = l.into();
            let has = positive && l.is_finite();
            *swl += if has { weight * l } else { T::ZERO };
            *sw += if has { weight } else { T::ZERO };
        }
    }

    /// Adds the term `(weight, energies)` given as band energies `E = 10^{L/10}` instead of
    /// levels (NaN: no data in the band), under the rule of [`LevelBlend::add`]: a band
    /// enters where its level `10 lg E` is finite; in the energy domain as `E`, in the dB
    /// domain as `10 lg E`.
    #[inline]
    pub fn add_energies(&mut self, weight: T, energies: &[T]) {
        let positive = weight > T::ZERO;
        let energy = self.domain == BlendDomain::Energy;
        for ((sw, swl), &e) in self
            .sum_w
            .iter_mut()
            .zip(self.sum_wl.iter_mut())
            .zip(energies)
        {
            let l = e.db_of_energy();
            if positive && l.is_finite() {
                *swl += weight * if energy { e } else { l };
                *sw += weight;
            }
        }
    }

    /// The blended levels `Σ w L / Σ w` per band into `out` (NaN where no term had data;
    /// in the energy domain `10 lg (Σ w E / Σ w)`).
    #[inline]
    pub fn finish_into(&self, out: &mut [T]) {
        let energy = self.domain == BlendDomain::Energy;
        for ((o, &sw), &swl) in out.iter_mut().zip(&self.sum_w).zip(&self.sum_wl) {
            *o = if sw > T::ZERO {
                if energy {
                    (swl / sw).db_of_energy()
                } else {
                    swl / sw
                }
            } else {
                T::NAN
            };
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn energies_blend_as_their_levels_do() {
        // 60 and 70 dB with weights 1 and 3: energy blend 10 lg((1e6 + 3e7)/4), dB blend 67.5;
        // a band missing in one term takes the other's level alone.
        let a = [60.0, f64::NAN];
        let b = [70.0, 50.0];
        for domain in [BlendDomain::Energy, BlendDomain::Decibel] {
            let mut by_level = LevelBlend::<f64>::in_domain(2, domain);
            let mut by_energy = LevelBlend::<f64>::in_domain(2, domain);
            for (w, l) in [(1.0, &a), (3.0, &b)] {
                by_level.add(w, l);
                let e: Vec<f64> = l.iter().map(|x| 10f64.powf(x / 10.0)).collect();
                by_energy.add_energies(w, &e);
            }
            let (mut x, mut y) = ([0.0; 2], [0.0; 2]);
            by_level.finish_into(&mut x);
            by_energy.finish_into(&mut y);
            let expected = match domain {
                BlendDomain::Energy => 10.0 * ((1e6 + 3e7) / 4.0f64).log10(),
                BlendDomain::Decibel => 67.5,
            };
            assert!((x[0] - expected).abs() < 1e-12 && (y[0] - expected).abs() < 1e-12);
            assert!((x[1] - 50.0).abs() < 1e-12 && (y[1] - 50.0).abs() < 1e-12);
        }
    }

    #[test]
    fn all_missing_is_nan_and_zero_weight_carries_nothing() {
        let a = [f64::NAN, 40.0];
        let b = [f64::NAN, 90.0];
        let l = interpolate_levels_db(&[(1.0, &a[..]), (0.0, &b[..])], 2).unwrap();
        assert!(l[0].is_nan());
        assert_eq!(l[1], 40.0);
    }

    #[test]
    fn missing_is_not_zero_db() {
        let a = [80.0];
        let b = [f64::NAN];
        let l = interpolate_levels_db(&[(0.25, &a[..]), (0.75, &b[..])], 1).unwrap();
        assert_eq!(l, vec![80.0]); // 0 dB would have given 20 dB
    }

    #[test]
    fn energy_domain_averages_energies_with_the_same_missing_data_rule() {
        let mut b = LevelBlend::<f64>::in_domain(2, BlendDomain::Energy);
        b.add(0.5, &[60.0, f64::NAN]);
        b.add(0.5, &[70.0, 50.0]);
        let mut out = [0.0; 2];
        b.finish_into(&mut out);
        assert!((out[0] - 10.0 * (0.5 * (1e6 + 1e7f64)).log10()).abs() < 1e-12);
        assert!((out[1] - 50.0).abs() < 1e-12);
    }

    #[test]
    fn errors() {
        let a = [1.0, 2.0];
        assert!(matches!(
            interpolate_levels_db(&[(1.0, &a[..])], 3),
            Err(BlendError::BandCountMismatch { term: 0, .. })
        ));
        assert!(matches!(
            interpolate_levels_db(&[(-0.1, &a[..])], 2),
            Err(BlendError::InvalidWeight { .. })
        ));
    }
}
