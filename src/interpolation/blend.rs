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

use serde::{Deserialize, Serialize};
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
    /// `10^{x/10}`, as `exp(x ln10 / 10)` (the same value as `10^{x/10}` to a few ulps;
    /// `exp` is about twice as fast as `powf`, and the blends of the key metric's
    /// cross-validation spend a tenth of their time here).
    fn energy_of_db(self) -> Self;
    /// `10 lg x`.
    fn db_of_energy(self) -> Self;
    /// `√x`.
    fn sqrt(self) -> Self;
    /// `x` in this type.
    fn from_f64(x: f64) -> Self;
}

impl BlendFloat for f64 {
    const ZERO: f64 = 0.0;
    const NAN: f64 = f64::NAN;
    fn is_finite(self) -> bool {
        f64::is_finite(self)
    }
    fn energy_of_db(self) -> f64 {
        (self * (std::f64::consts::LN_10 / 10.0)).exp()
    }
    fn db_of_energy(self) -> f64 {
        10.0 * self.log10()
    }
    fn sqrt(self) -> f64 {
        f64::sqrt(self)
    }
    fn from_f64(x: f64) -> f64 {
        x
    }
}

impl BlendFloat for f32 {
    const ZERO: f32 = 0.0;
    const NAN: f32 = f32::NAN;
    fn is_finite(self) -> bool {
        f32::is_finite(self)
    }
    fn energy_of_db(self) -> f32 {
        (self * (std::f32::consts::LN_10 / 10.0)).exp()
    }
    fn db_of_energy(self) -> f32 {
        10.0 * self.log10()
    }
    fn sqrt(self) -> f32 {
        f32::sqrt(self)
    }
    fn from_f64(x: f64) -> f32 {
        x as f32
    }
}

/// What a blend averages: the levels in dB (the seed method's rule), the pressure
/// amplitudes `10^{L/20}` (between the two: the power mean of the energies with exponent
/// 1/2), or the energies `10^{L/10}` (the ECAC Doc 32 / NORAH2 blend of hemispheres across
/// flight conditions, guidance Eq. 8), with the same missing-data rule. The three are the
/// power means `M_p = (Σ w E_i^p / Σ w)^{1/p}` of the band energies for `p → 0` (the
/// geometric mean), `p = 1/2` and `p = 1`; `M_p` rises with `p` (the power-mean inequality,
/// Hardy, Littlewood & Pólya, *Inequalities*, 1934, theorem 16), so of neighbours that
/// differ a dB blend is the lowest and an energy blend the highest. `Ridge` varies the
/// exponent with the blade-vortex interaction ridge of key space (THEORY.md section 6).
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum BlendDomain {
    /// `L = Σ w L_i / Σ w`.
    #[default]
    #[serde(rename = "db")]
    Decibel,
    /// `L = 20 lg (Σ w 10^{L_i/20} / Σ w)`.
    Amplitude,
    /// `L = 10 lg (Σ w 10^{L_i/10} / Σ w)`.
    Energy,
    /// The power mean with the exponent `p = exp(−(ε_w / w)²)` of the query's mean wake
    /// angle below the tip-path plane `ε_w` (degrees; the key weights' mean of the
    /// conditions' `ε_w`, which the predictor computes with `source::tpp_wake_angle_rad`):
    /// energy on the BVI ridge `ε_w = 0`, where the emission peaks in key space, and dB away
    /// from it (below [`MIN_POWER`] the exponent is taken as 0).
    Ridge {
        /// The width `w` of the ridge, degrees of wake angle (finite, positive).
        width_deg: f64,
    },
}

/// Smallest power-mean exponent summed as such; below it the blend is in dB. For levels
/// normally distributed with standard deviation `σ` dB, `10 lg M_p` exceeds the dB mean by
/// exactly `p σ² ln10 / 20` dB (the lognormal's moments: `E[E^p] = exp(p m + p² s²/2)` with
/// `m, s` the mean and deviation of `ln E`, e.g. Aitchison & Brown, *The Lognormal
/// Distribution*, 1957, Eq. 2.7): at `p = 10⁻³`, under 0.002 dB for `σ` = 6 dB.
pub const MIN_POWER: f64 = 1e-3;

impl BlendDomain {
    /// The candidates of the cross-validation that chooses a database's domain, dB first:
    /// dB, amplitude, energy, and the ridge rule of widths 4 and 8 degrees of wake angle
    /// (the spacing of the wake angle between a level flight's keys, 2-4 degrees, and a
    /// climb's).
    pub const CANDIDATES: [BlendDomain; 5] = [
        BlendDomain::Decibel,
        BlendDomain::Amplitude,
        BlendDomain::Energy,
        BlendDomain::Ridge { width_deg: 4.0 },
        BlendDomain::Ridge { width_deg: 8.0 },
    ];

    /// The power-mean exponent `p` of the domain at a query of mean wake angle
    /// `wake_angle_deg` (only `Ridge` depends on it): 0 (dB), 1/2, 1, or
    /// `exp(−(ε_w / w)²)`, 0 below [`MIN_POWER`].
    pub fn power(self, wake_angle_deg: f64) -> f64 {
        match self {
            BlendDomain::Decibel => 0.0,
            BlendDomain::Amplitude => 0.5,
            BlendDomain::Energy => 1.0,
            BlendDomain::Ridge { width_deg } => {
                let p = (-(wake_angle_deg / width_deg).powi(2)).exp();
                if p >= MIN_POWER { p } else { 0.0 }
            }
        }
    }

    /// Whether the exponent depends on the query ([`BlendDomain::Ridge`]).
    pub fn depends_on_query(self) -> bool {
        matches!(self, BlendDomain::Ridge { .. })
    }
}

impl std::fmt::Display for BlendDomain {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            BlendDomain::Decibel => f.write_str("db"),
            BlendDomain::Amplitude => f.write_str("amplitude"),
            BlendDomain::Energy => f.write_str("energy"),
            BlendDomain::Ridge { width_deg } => write!(f, "ridge:{width_deg}"),
        }
    }
}

/// A blend domain's name that is none of `db`, `amplitude`, `energy`, `ridge:W`.
#[derive(Debug, Clone, PartialEq, Error)]
#[error(
    "blend domain `{0}`: write `db`, `amplitude`, `energy` or `ridge:W` (W the ridge's width, degrees of wake angle, e.g. `ridge:4`)"
)]
pub struct BlendDomainParseError(pub String);

impl std::str::FromStr for BlendDomain {
    type Err = BlendDomainParseError;
    fn from_str(text: &str) -> Result<Self, Self::Err> {
        let t = text.trim();
        let fail = || BlendDomainParseError(text.to_string());
        match t {
            "db" => Ok(BlendDomain::Decibel),
            "amplitude" => Ok(BlendDomain::Amplitude),
            "energy" => Ok(BlendDomain::Energy),
            _ => {
                let w = t.strip_prefix("ridge:").ok_or_else(fail)?;
                let width_deg: f64 = w.trim().parse().map_err(|_| fail())?;
                if width_deg.is_finite() && width_deg > 0.0 {
                    Ok(BlendDomain::Ridge { width_deg })
                } else {
                    Err(fail())
                }
            }
        }
    }
}

/// The exponent a [`LevelBlend`] sums in: the three fixed domains each by its own
/// arithmetic (bit-identical whatever else is blended), any other `p` as `E^p`.
#[derive(Debug, Clone, Copy, PartialEq)]
enum Exponent<T> {
    Zero,
    Half,
    One,
    Other(T),
}

impl<T: BlendFloat> Exponent<T> {
    fn of(p: f64) -> Exponent<T> {
        if p < MIN_POWER {
            Exponent::Zero
        } else if p == 0.5 {
            Exponent::Half
        } else if p >= 1.0 {
            Exponent::One
        } else {
            Exponent::Other(T::from_f64(p))
        }
    }

    /// The term of level `l` alone.
    #[inline]
    fn term_of_level(self, l: T) -> T {
        match self {
            Exponent::Zero => l,
            Exponent::Other(p) => (p * l).energy_of_db(),
            _ => self.term(l, l.energy_of_db()),
        }
    }

    /// The term of level `l` and band energy `e = 10^{l/10}` (unused for `Zero`).
    #[inline]
    fn term(self, l: T, e: T) -> T {
        match self {
            Exponent::Zero => l,
            Exponent::Half => e.sqrt(),
            Exponent::One => e,
            Exponent::Other(p) => (p * l).energy_of_db(),
        }
    }

    /// The level of the mean term `x`.
    #[inline]
    fn level(self, x: T) -> T {
        match self {
            Exponent::Zero => x,
            Exponent::Half => {
                let l = x.db_of_energy();
                l + l
            }
            Exponent::One => x.db_of_energy(),
            Exponent::Other(p) => x.db_of_energy() / p,
        }
    }
}

/// The blend rule of this module as running sums: per band `Σ w_i` and `Σ w_i t_{i,b}`
/// over the terms with a positive weight and data in the band, then the level of their
/// quotient (NaN where no term had data), with `t = L` in dB and `t = E^p` for a power
/// mean ([`BlendDomain`]). Every blend of the prediction — within a hemisphere over
/// directions, across hemispheres or conditions with the key weights, in `f64` or `f32` —
/// is this one. Terms may be added in any number; the sums are in the order they come.
#[derive(Debug, Clone)]
pub struct LevelBlend<T> {
    sum_w: Vec<T>,
    sum_wl: Vec<T>,
    domain: BlendDomain,
    exponent: Exponent<T>,
}

impl<T: BlendFloat> LevelBlend<T> {
    /// Empty sums over `bands` bands, blending in dB.
    pub fn new(bands: usize) -> LevelBlend<T> {
        LevelBlend::in_domain(bands, BlendDomain::Decibel)
    }

    /// Empty sums over `bands` bands, blending in `domain` (a [`BlendDomain::Ridge`] at
    /// the ridge, `p` = 1, until [`LevelBlend::set_wake_angle`]).
    pub fn in_domain(bands: usize, domain: BlendDomain) -> LevelBlend<T> {
        LevelBlend {
            sum_w: vec![T::ZERO; bands],
            sum_wl: vec![T::ZERO; bands],
            domain,
            exponent: Exponent::of(domain.power(0.0)),
        }
    }

    /// Empty sums in `domain` (the band count kept).
    pub fn set_domain(&mut self, domain: BlendDomain) {
        self.clear();
        self.domain = domain;
        self.exponent = Exponent::of(domain.power(0.0));
    }

    /// The domain.
    pub fn domain(&self) -> BlendDomain {
        self.domain
    }

    /// Empty sums with the exponent of the domain at a query of mean wake angle
    /// `wake_angle_deg` (degrees; only a [`BlendDomain::Ridge`] changes).
    pub fn set_wake_angle(&mut self, wake_angle_deg: f64) {
        self.clear();
        self.exponent = Exponent::of(self.domain.power(wake_angle_deg));
    }

    /// Back to empty sums (the band count kept).
    pub fn clear(&mut self) {
        self.sum_w.iter_mut().for_each(|x| *x = T::ZERO);
        self.sum_wl.iter_mut().for_each(|x| *x = T::ZERO);
    }

    /// Adds the term `(weight, levels)`: each band whose level is finite, when `weight`
    /// is positive (no branch per band in dB, so that the loop vectorises; adding 0 leaves
    /// a sum as it was).
    #[inline]
    pub fn add<L: Copy + Into<T>>(&mut self, weight: T, levels: &[L]) {
        let positive = weight > T::ZERO;
        let exponent = self.exponent;
        if exponent != Exponent::Zero {
            for ((sw, swl), &l) in self
                .sum_w
                .iter_mut()
                .zip(self.sum_wl.iter_mut())
                .zip(levels)
            {
                let l: T = l.into();
                if positive && l.is_finite() {
                    *swl += weight * exponent.term_of_level(l);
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

    /// Adds the term `(weight, levels)` to `self` and to each of `more` as
    /// [`LevelBlend::add`] does to each alone (bit-identical), the band energies computed
    /// once for all the blends outside the dB domain (`energies`: a buffer, resized).
    pub fn add_with<L: Copy + Into<T>>(
        &mut self,
        more: &mut [LevelBlend<T>],
        weight: T,
        levels: &[L],
        energies: &mut Vec<T>,
    ) {
        if more.is_empty() {
            return self.add(weight, levels);
        }
        let positive = weight > T::ZERO;
        energies.clear();
        energies.extend(levels.iter().map(|&l| {
            let l: T = l.into();
            if positive && l.is_finite() {
                l.energy_of_db()
            } else {
                T::NAN
            }
        }));
        for blend in std::iter::once(&mut *self).chain(more.iter_mut()) {
            let exponent = blend.exponent;
            for (((sw, swl), &l), &e) in blend
                .sum_w
                .iter_mut()
                .zip(blend.sum_wl.iter_mut())
                .zip(levels)
                .zip(energies.iter())
            {
                let l: T = l.into();
                if positive && l.is_finite() {
                    *swl += weight * exponent.term(l, e);
                    *sw += weight;
                }
            }
        }
    }

    /// Adds the term `(weight, energies)` given as band energies `E = 10^{L/10}` instead of
    /// levels (NaN: no data in the band), under the rule of [`LevelBlend::add`]: a band
    /// enters where its level `10 lg E` is finite; in the energy domain as `E`, in the dB
    /// domain as `10 lg E`.
    #[inline]
    pub fn add_energies(&mut self, weight: T, energies: &[T]) {
        let positive = weight > T::ZERO;
        let exponent = self.exponent;
        for ((sw, swl), &e) in self
            .sum_w
            .iter_mut()
            .zip(self.sum_wl.iter_mut())
            .zip(energies)
        {
            let l = e.db_of_energy();
            if positive && l.is_finite() {
                *swl += weight * exponent.term(l, e);
                *sw += weight;
            }
        }
    }

    /// The blended levels per band into `out` (NaN where no term had data): `Σ w L / Σ w`
    /// in dB, `10 lg (Σ w E / Σ w)` in energy, `20 lg (Σ w A / Σ w)` in amplitude,
    /// `(10 / p) lg (Σ w E^p / Σ w)` for another exponent.
    #[inline]
    pub fn finish_into(&self, out: &mut [T]) {
        let exponent = self.exponent;
        for ((o, &sw), &swl) in out.iter_mut().zip(&self.sum_w).zip(&self.sum_wl) {
            *o = if sw > T::ZERO {
                exponent.level(swl / sw)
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
        for domain in [
            BlendDomain::Energy,
            BlendDomain::Amplitude,
            BlendDomain::Decibel,
        ] {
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
                BlendDomain::Amplitude => 20.0 * ((1e3 + 3.0 * 10f64.powf(3.5)) / 4.0).log10(),
                BlendDomain::Decibel | BlendDomain::Ridge { .. } => 67.5,
            };
            assert!((x[0] - expected).abs() < 1e-12 && (y[0] - expected).abs() < 1e-12);
            assert!((x[1] - 50.0).abs() < 1e-12 && (y[1] - 50.0).abs() < 1e-12);
        }
    }

    #[test]
    fn the_domains_are_ordered_power_means_and_agree_on_equal_levels() {
        // Hardy, Littlewood & Pólya theorem 16: M_0 <= M_1/2 <= M_1, equal only when the
        // terms are. Levels 50-90 dB with weights 0.1-0.4; then three equal levels.
        let terms = [
            (0.1, [50.0, 62.0]),
            (0.4, [70.0, 62.0]),
            (0.2, [90.0, 62.0]),
            (0.3, [64.0, 62.0]),
        ];
        let mut out = Vec::new();
        for domain in [
            BlendDomain::Decibel,
            BlendDomain::Amplitude,
            BlendDomain::Energy,
        ] {
            let mut b = LevelBlend::<f64>::in_domain(2, domain);
            for (w, l) in &terms {
                b.add(*w, l);
            }
            let mut o = [0.0; 2];
            b.finish_into(&mut o);
            out.push(o);
        }
        let db = (0.1 * 50.0 + 0.4 * 70.0 + 0.2 * 90.0 + 0.3 * 64.0) / 1.0f64;
        assert!((out[0][0] - db).abs() < 1e-12);
        assert!(out[0][0] < out[1][0] && out[1][0] < out[2][0], "{out:?}");
        // The energy blend is within 10 lg(1/0.2) of the loudest term, above its own share.
        assert!(out[2][0] > 90.0 + 10.0 * 0.2f64.log10() && out[2][0] < 90.0);
        for o in &out {
            assert!((o[1] - 62.0).abs() < 1e-12, "{out:?}");
        }
    }

    #[test]
    fn one_pass_in_several_domains_equals_each_alone() {
        let levels = [
            [61.5, f64::NAN, 40.0],
            [70.25, 55.0, f64::NAN],
            [58.0, 57.5, 41.0],
        ];
        let weights = [0.5, 0.0, 0.25];
        let mut first = LevelBlend::<f64>::in_domain(3, BlendDomain::Decibel);
        let mut more = vec![
            LevelBlend::<f64>::in_domain(3, BlendDomain::Energy),
            LevelBlend::<f64>::in_domain(3, BlendDomain::Amplitude),
        ];
        let mut energies = Vec::new();
        for (w, l) in weights.iter().zip(&levels) {
            first.add_with(&mut more, *w, l, &mut energies);
        }
        for (i, b) in std::iter::once(&first).chain(&more).enumerate() {
            let mut alone = LevelBlend::<f64>::in_domain(
                3,
                [
                    BlendDomain::Decibel,
                    BlendDomain::Energy,
                    BlendDomain::Amplitude,
                ][i],
            );
            for (w, l) in weights.iter().zip(&levels) {
                alone.add(*w, l);
            }
            let (mut x, mut y) = ([0.0; 3], [0.0; 3]);
            b.finish_into(&mut x);
            alone.finish_into(&mut y);
            assert_eq!(x.map(f64::to_bits), y.map(f64::to_bits), "{i}");
        }
    }

    #[test]
    fn domain_names_round_trip_and_a_bad_one_names_the_choices() {
        for d in BlendDomain::CANDIDATES {
            assert_eq!(d.to_string().parse::<BlendDomain>().unwrap(), d);
            let json = serde_json::to_string(&d).unwrap();
            assert_eq!(serde_json::from_str::<BlendDomain>(&json).unwrap(), d);
        }
        assert_eq!(
            serde_json::to_string(&BlendDomain::Decibel).unwrap(),
            "\"db\""
        );
        for bad in ["decibel", "ridge:0", "ridge:-2", "ridge:x", "ridge:inf"] {
            let e = bad.parse::<BlendDomain>().unwrap_err().to_string();
            assert!(
                e.contains(bad) && e.contains("amplitude") && e.contains("ridge:W"),
                "{e}"
            );
        }
    }

    #[test]
    fn a_general_exponent_is_the_power_mean_and_the_ridge_goes_from_energy_to_db() {
        // M_p of 60 and 70 dB with weights 1 and 3, p = 0.3.
        let p: f64 = 0.3;
        let want = 10.0 / p * ((10f64.powf(p * 6.0) + 3.0 * 10f64.powf(p * 7.0)) / 4.0).log10();
        let mut b = LevelBlend::<f64>::in_domain(1, BlendDomain::Ridge { width_deg: 4.0 });
        // exp(-(x/4)^2) = 0.3 at x = 4 sqrt(ln(1/0.3)).
        b.set_wake_angle(4.0 * (1.0 / p).ln().sqrt());
        b.add(1.0, &[60.0]);
        b.add(3.0, &[70.0]);
        let mut o = [0.0];
        b.finish_into(&mut o);
        assert!((o[0] - want).abs() < 1e-9, "{} {}", o[0], want);
        // On the ridge, energy bit for bit; far from it, dB bit for bit.
        let levels = [[61.5, 40.0], [70.25, 55.0]];
        for (angle, fixed) in [(0.0, BlendDomain::Energy), (30.0, BlendDomain::Decibel)] {
            let mut ridge = LevelBlend::<f64>::in_domain(2, BlendDomain::Ridge { width_deg: 4.0 });
            ridge.set_wake_angle(angle);
            let mut other = LevelBlend::<f64>::in_domain(2, fixed);
            for (w, l) in [0.25, 0.75].iter().zip(&levels) {
                ridge.add(*w, l);
                other.add(*w, l);
            }
            let (mut x, mut y) = ([0.0; 2], [0.0; 2]);
            ridge.finish_into(&mut x);
            other.finish_into(&mut y);
            assert_eq!(x.map(f64::to_bits), y.map(f64::to_bits), "{angle}");
        }
        // The exponent falls continuously from 1 to the cut-off.
        let d = BlendDomain::Ridge { width_deg: 8.0 };
        assert_eq!(d.power(0.0), 1.0);
        assert!((d.power(8.0) - (-1.0f64).exp()).abs() < 1e-15);
        assert!(d.power(21.0) >= MIN_POWER && d.power(21.1) == 0.0);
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
