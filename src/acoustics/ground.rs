//! Ground reflection: Delany–Bazley impedance, plane- and spherical-wave reflection
//! coefficients over a locally reacting impedance plane, and the one-third-octave
//! band-averaged excess attenuation of a point source above that plane.
//!
//! Time convention `e^{-iωt}` throughout (outgoing waves `e^{ikR}`), as in Chien & Soroka
//! (1975) and Attenborough, Li & Horoshenkov (2007): a porous ground then has a normalised
//! impedance `Z = R + iX` with `X > 0`. (Papers in the `e^{+jωt}` convention write
//! `Z = R - jX`; every result here is the complex conjugate of theirs, and every level is the
//! same.)
//!
//! The field of a unit point source at height `h_s` heard at height `h_r` and horizontal
//! distance `d` is
//! `p = e^{ikR1}/R1 + Q e^{ikR2}/R2`, `R1 = √(d² + (h_s-h_r)²)`, `R2 = √(d² + (h_s+h_r)²)`,
//! with the spherical-wave reflection coefficient `Q = R_p + (1 - R_p) F(w)`
//! (Weyl–Van der Pol form; Chien & Soroka 1975; Attenborough et al. 2007, ch. 2), so the
//! level relative to free field (the *excess attenuation*, here signed so that positive means
//! louder than free field) is `ΔL = 10 lg |1 + Q (R1/R2) e^{ik(R2-R1)}|²`.
//!
//! ```
//! use hemiprint::acoustics::bands::Band;
//! use hemiprint::acoustics::ground::{GroundGeometry, ground_effect_band_db};
//! // A ground-board microphone (1 cm) over rigid ground: pressure doubling, +6 dB.
//! let g = GroundGeometry { source_height_m: 100.0, receiver_height_m: 0.01, horizontal_distance_m: 200.0 };
//! let db = ground_effect_band_db(Band::from_nominal_hz(100.0).unwrap(), &g, f64::INFINITY, 340.0);
//! assert!((db - 6.02).abs() < 0.05);
//! ```
//!
//! References:
//! - M. E. Delany, E. N. Bazley, "Acoustical properties of fibrous absorbent materials",
//!   Applied Acoustics 3 (1970) 105–116, doi:10.1016/0003-682X(70)90031-9; in the form with
//!   the flow resistivity in cgs units (1 cgs rayl cm⁻¹ = 1 kPa s m⁻²) of C. I. Chessell,
//!   "Propagation of noise along a finite impedance boundary", J. Acoust. Soc. Am. 62 (1977)
//!   825–834, doi:10.1121/1.381603, Eqs. (15)–(16).
//! - C. F. Chien, W. W. Soroka, "Acoustic wave propagation over an impedance plane",
//!   J. Sound Vib. 43 (1975) 9–20, doi:10.1016/0022-460X(75)90200-X.
//! - K. Attenborough, K. M. Li, K. Horoshenkov, *Predicting Outdoor Sound*, Taylor & Francis
//!   2007, ch. 2 (point source above a locally reacting impedance plane). Equation numbers of
//!   the book were not available to this author; the formulas are the standard ones of that
//!   chapter.

use super::bands::Band;
use super::faddeeva::{ASYMPTOTIC_RADIUS, boundary_loss_factor, boundary_loss_factor_derivatives};
use num_complex::Complex64;
use std::f64::consts::PI;

/// Why a ground-effect input is rejected.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum GroundError {
    /// A height or distance is NaN or infinite: give finite metres.
    #[error("{name} = {value} is not a finite number of metres")]
    NonFinite {
        /// Which input (`source_height_m`, `receiver_height_m`, `horizontal_distance_m`).
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// A height or the horizontal distance is negative: the source and receiver must be on
    /// or above the ground plane.
    #[error("{name} = {value} m is negative; heights and distance must be >= 0")]
    Negative {
        /// Which input.
        name: &'static str,
        /// The offending value.
        value: f64,
    },
    /// Source and receiver coincide (`R1 = 0`): the free field is singular there.
    #[error("source and receiver coincide; the direct path length is zero")]
    Coincident,
    /// The flow resistivity is not positive (or NaN): give kPa s m⁻² > 0 (`f64::INFINITY`
    /// for a rigid ground).
    #[error("flow resistivity {value} kPa s m^-2 is not > 0")]
    FlowResistivity {
        /// The offending value.
        value: f64,
    },
}

/// Source and receiver above a flat ground plane.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct GroundGeometry {
    /// Source height `h_s` above the ground, m.
    pub source_height_m: f64,
    /// Receiver (microphone membrane) height `h_r` above the ground, m.
    pub receiver_height_m: f64,
    /// Horizontal distance `d` between source and receiver, m.
    pub horizontal_distance_m: f64,
}

impl GroundGeometry {
    /// Checks that the geometry is finite, on or above the ground, and not coincident.
    pub fn validate(&self) -> Result<(), GroundError> {
        for (name, value) in [
            ("source_height_m", self.source_height_m),
            ("receiver_height_m", self.receiver_height_m),
            ("horizontal_distance_m", self.horizontal_distance_m),
        ] {
            if !value.is_finite() {
                return Err(GroundError::NonFinite { name, value });
            }
            if value < 0.0 {
                return Err(GroundError::Negative { name, value });
            }
        }
        if self.direct_path_m() <= 0.0 {
            return Err(GroundError::Coincident);
        }
        Ok(())
    }

    /// Direct path length `R1 = √(d² + (h_s - h_r)²)`, m.
    pub fn direct_path_m(&self) -> f64 {
        self.horizontal_distance_m
            .hypot(self.source_height_m - self.receiver_height_m)
    }

    /// Reflected (image-source) path length `R2 = √(d² + (h_s + h_r)²)`, m.
    pub fn reflected_path_m(&self) -> f64 {
        self.horizontal_distance_m
            .hypot(self.source_height_m + self.receiver_height_m)
    }

    /// Path-length difference `R2 - R1`, m, computed without cancellation as
    /// `4 h_s h_r / (R1 + R2)`.
    pub fn path_difference_m(&self) -> f64 {
        let r1 = self.direct_path_m();
        let r2 = self.reflected_path_m();
        4.0 * self.source_height_m * self.receiver_height_m / (r1 + r2)
    }

    /// Cosine of the angle of incidence of the reflected ray, measured from the ground
    /// normal: `cos θ = (h_s + h_r) / R2` (= sine of the grazing angle).
    pub fn cos_incidence(&self) -> f64 {
        let r2 = self.reflected_path_m();
        if r2 > 0.0 {
            (self.source_height_m + self.receiver_height_m) / r2
        } else {
            1.0
        }
    }
}

/// Normalised surface impedance `Z / (ρc)` of a ground of effective flow resistivity `σ`
/// (kPa s m⁻², i.e. cgs rayl cm⁻¹), Delany & Bazley (1970) in Chessell's (1977) form,
/// Eqs. (15)–(16), for the `e^{-iωt}` convention:
/// `Z/ρc = 1 + 9.08 (f/σ)^{-0.75} + i 11.9 (f/σ)^{-0.73}`, `f` in Hz, `σ` in kPa s m⁻².
///
/// The original Delany–Bazley fit, `1 + 0.0571 X^{-0.754} - j 0.087 X^{-0.732}` with
/// `X = ρ₀ f / σ` and `σ` in Pa s m⁻² (`e^{+jωt}`), becomes this form with `ρ₀ ≈ 1.2 kg m⁻³`
/// (difference in the coefficients < 0.5 %). The fit was made for `0.01 < X < 1`; outdoor
/// models use it beyond that range (as here), where it is an extrapolation.
/// `σ = ∞` (rigid ground) gives an infinite impedance.
pub fn delany_bazley_normalised_impedance(
    frequency_hz: f64,
    flow_resistivity_kpa_s_m2: f64,
) -> Complex64 {
    if flow_resistivity_kpa_s_m2 == f64::INFINITY {
        return Complex64::new(f64::INFINITY, f64::INFINITY);
    }
    let x = frequency_hz / flow_resistivity_kpa_s_m2;
    Complex64::new(1.0 + 9.08 * x.powf(-0.75), 11.9 * x.powf(-0.73))
}

/// Normalised surface admittance `β = ρc / Z` of a Delany–Bazley ground (0 for a rigid
/// ground, `σ = ∞`); see [`delany_bazley_normalised_impedance`].
pub fn delany_bazley_normalised_admittance(
    frequency_hz: f64,
    flow_resistivity_kpa_s_m2: f64,
) -> Complex64 {
    if flow_resistivity_kpa_s_m2 == f64::INFINITY {
        return Complex64::new(0.0, 0.0);
    }
    delany_bazley_normalised_impedance(frequency_hz, flow_resistivity_kpa_s_m2).inv()
}

/// Plane-wave reflection coefficient of a locally reacting surface of normalised admittance
/// `β`, for a wave incident at angle `θ` from the normal:
/// `R_p = (cos θ - β) / (cos θ + β)` (Attenborough et al. 2007, ch. 2).
pub fn plane_wave_reflection_coefficient(cos_incidence: f64, admittance: Complex64) -> Complex64 {
    (cos_incidence - admittance) / (cos_incidence + admittance)
}

/// Numerical distance `w = ½ (1 + i) √(k R2) (cos θ + β)` (Chien & Soroka 1975;
/// Attenborough et al. 2007, ch. 2; `e^{-iωt}`), with wavenumber `k` in m⁻¹ and reflected
/// path `R2` in m. This is the leading-order form for `|β|² ≪ 1` that both references use
/// for outdoor grounds.
pub fn numerical_distance(
    wavenumber_per_m: f64,
    reflected_path_m: f64,
    cos_incidence: f64,
    admittance: Complex64,
) -> Complex64 {
    Complex64::new(0.5, 0.5)
        * (wavenumber_per_m * reflected_path_m).sqrt()
        * (cos_incidence + admittance)
}

/// Spherical-wave reflection coefficient `Q = R_p + (1 - R_p) F(w)` at one frequency
/// (Chien & Soroka 1975; Attenborough et al. 2007, ch. 2), `F` the boundary-loss factor
/// ([`boundary_loss_factor`]). For a rigid ground (`β = 0`) `Q = 1` exactly.
pub fn spherical_wave_reflection_coefficient(
    wavenumber_per_m: f64,
    reflected_path_m: f64,
    cos_incidence: f64,
    admittance: Complex64,
) -> Complex64 {
    if admittance == Complex64::new(0.0, 0.0) {
        return Complex64::new(1.0, 0.0);
    }
    let rp = plane_wave_reflection_coefficient(cos_incidence, admittance);
    let w = numerical_distance(
        wavenumber_per_m,
        reflected_path_m,
        cos_incidence,
        admittance,
    );
    rp + (1.0 - rp) * boundary_loss_factor(w)
}

/// Pure-tone ground effect `ΔL = 10 lg |1 + Q (R1/R2) e^{ik(R2-R1)}|²` in dB (positive =
/// louder than free field) at `frequency_hz`, for a Delany–Bazley ground of flow
/// resistivity `σ` (kPa s m⁻², `∞` = rigid) and speed of sound `c` (m/s).
/// Returns NaN if the geometry or `σ` is invalid (see [`GroundGeometry::validate`]).
pub fn ground_effect_pure_tone_db(
    frequency_hz: f64,
    geometry: &GroundGeometry,
    flow_resistivity_kpa_s_m2: f64,
    speed_of_sound_m_s: f64,
) -> f64 {
    if geometry.validate().is_err() || !valid_sigma(flow_resistivity_kpa_s_m2) {
        return f64::NAN;
    }
    let k = 2.0 * PI * frequency_hz / speed_of_sound_m_s;
    let r1 = geometry.direct_path_m();
    let r2 = geometry.reflected_path_m();
    let beta = delany_bazley_normalised_admittance(frequency_hz, flow_resistivity_kpa_s_m2);
    let q = spherical_wave_reflection_coefficient(k, r2, geometry.cos_incidence(), beta);
    let phase = Complex64::from_polar(1.0, k * geometry.path_difference_m());
    10.0 * (Complex64::new(1.0, 0.0) + q * (r1 / r2) * phase)
        .norm_sqr()
        .log10()
}

fn valid_sigma(sigma: f64) -> bool {
    sigma > 0.0 // false for NaN
}

/// Number of equal-width sub-bands (in Hz) of a one-third-octave band used by the band
/// average. Within a sub-band `Q` is taken at the sub-band centre and the interference phase
/// `k(R2-R1)` is integrated exactly (a `sinc` factor). Convergence against a 4000-point
/// reference (`tests/acoustics/ground.rs`, six geometries, grass and rigid, 24 bands, band
/// levels above -20 dB): worst error 0.52 / 0.135 / 0.034 / 0.0085 dB with 1 / 2 / 4 / 8
/// sub-bands (second order); 4 is used.
pub const SUB_BANDS: usize = 4;

/// Order of the Taylor expansion of the boundary-loss factor `F(w)` about the band centre's
/// numerical distance that gives the sub-bands' `F` where `|w| <= 12` (see
/// [`GroundBandModel`]).
pub const TAYLOR_ORDER: usize = 4;

/// One band's sub-frequencies, with what does not depend on the geometry precomputed.
#[derive(Debug, Clone, Copy)]
struct BandTerms {
    /// Wavenumber at the first sub-band's centre, m⁻¹.
    k0: f64,
    /// Wavenumber step between sub-band centres, m⁻¹.
    dk: f64,
    /// `π Δf / c` of the (equal) sub-bands, s m⁻¹ · Hz: the `sinc` argument per metre of
    /// path difference.
    sinc_per_m: f64,
    /// `½ (1 + i) √k` at each sub-band centre: the numerical distance over
    /// `√R2 (cos θ + β)`.
    half_root_k: [Complex64; SUB_BANDS],
    /// Ground admittance at each sub-band centre.
    beta: [Complex64; SUB_BANDS],
    /// `½ (1 + i) √k` at the band's centre frequency (the arithmetic mean of its edges,
    /// the sub-bands' mean frequency).
    half_root_k_centre: Complex64,
    /// Ground admittance at the band's centre frequency.
    beta_centre: Complex64,
}

/// Precomputed band-averaged ground model for one ground (flow resistivity), one speed of
/// sound and a list of bands: the hot-loop form of [`ground_effect_band_db`].
///
/// Per band: the sub-bands' `sinc` is one (equal widths), their phases `e^{i k_j ΔR}` one
/// complex step apart, and where the band centre's numerical distance `w_c` has
/// `|w_c| <= 12` the sub-bands' `F(w_j)` come from the Taylor expansion of order
/// [`TAYLOR_ORDER`] about `w_c` ([`boundary_loss_factor_derivatives`]: one Faddeeva
/// evaluation per band instead of four); beyond, each `F(w_j)` is
/// [`boundary_loss_factor`] itself (its asymptotic series where `|w_j| > 12`). Against `F`
/// at every sub-band (`tests/acoustics/ground.rs`: flow resistivities 20-20 000 kPa s m⁻²,
/// sources 30-600 m, microphones 0.01-10 m, 0-4 km, 24 bands, levels above -20 dB) the
/// band levels differ by less than 0.002 dB (measured 0.0004 dB), a twentieth of the
/// sub-band quadrature's own error.
#[derive(Debug, Clone)]
pub struct GroundBandModel {
    bands: Vec<BandTerms>,
    rigid: bool,
}

impl GroundBandModel {
    /// Precomputes the admittances and wavenumbers of every sub-band of `bands`.
    pub fn new(
        bands: &[Band],
        flow_resistivity_kpa_s_m2: f64,
        speed_of_sound_m_s: f64,
    ) -> Result<GroundBandModel, GroundError> {
        if !valid_sigma(flow_resistivity_kpa_s_m2) {
            return Err(GroundError::FlowResistivity {
                value: flow_resistivity_kpa_s_m2,
            });
        }
        let half = Complex64::new(0.5, 0.5);
        let wavenumber = |f: f64| 2.0 * PI * f / speed_of_sound_m_s;
        let bands = bands
            .iter()
            .map(|b| {
                let f1 = b.lower_edge_hz();
                let width = b.bandwidth_hz() / SUB_BANDS as f64;
                let centre = |j: usize| f1 + (j as f64 + 0.5) * width;
                let f_c = f1 + 0.5 * b.bandwidth_hz();
                BandTerms {
                    k0: wavenumber(centre(0)),
                    dk: wavenumber(width),
                    sinc_per_m: PI * width / speed_of_sound_m_s,
                    half_root_k: std::array::from_fn(|j| half * wavenumber(centre(j)).sqrt()),
                    beta: std::array::from_fn(|j| {
                        delany_bazley_normalised_admittance(centre(j), flow_resistivity_kpa_s_m2)
                    }),
                    half_root_k_centre: half * wavenumber(f_c).sqrt(),
                    beta_centre: delany_bazley_normalised_admittance(
                        f_c,
                        flow_resistivity_kpa_s_m2,
                    ),
                }
            })
            .collect();
        Ok(GroundBandModel {
            bands,
            rigid: flow_resistivity_kpa_s_m2 == f64::INFINITY,
        })
    }

    /// Number of bands.
    pub fn len(&self) -> usize {
        self.bands.len()
    }

    /// True when built for no bands.
    pub fn is_empty(&self) -> bool {
        self.bands.is_empty()
    }

    /// Band-averaged ground effect in dB of band number `band` (position in the list given
    /// to [`GroundBandModel::new`]); NaN for an invalid geometry or a position out of range.
    pub fn band_db(&self, band: usize, geometry: &GroundGeometry) -> f64 {
        match (self.bands.get(band), geometry.validate()) {
            (Some(terms), Ok(())) => {
                let g = PathTerms::new(geometry);
                10.0 * self.band_energy_ratio(terms, &g).log10()
            }
            _ => f64::NAN,
        }
    }

    /// Band-averaged ground effect in dB of every band, written to `out` (which must have
    /// [`GroundBandModel::len`] elements; extra elements are left untouched, missing ones
    /// are not written). All NaN for an invalid geometry.
    pub fn spectrum_db(&self, geometry: &GroundGeometry, out: &mut [f64]) {
        if geometry.validate().is_err() {
            out.iter_mut().for_each(|o| *o = f64::NAN);
            return;
        }
        let g = PathTerms::new(geometry);
        for (o, terms) in out.iter_mut().zip(&self.bands) {
            *o = 10.0 * self.band_energy_ratio(terms, &g).log10();
        }
    }

    /// The sub-bands' reflection coefficients `Q_j = R_p + (1 - R_p) F(w_j)`.
    fn sub_band_q(terms: &BandTerms, g: &PathTerms) -> [Complex64; SUB_BANDS] {
        let w_of = |half_root_k: Complex64, beta: Complex64| {
            half_root_k * g.root_r2 * (g.cos_theta + beta)
        };
        let w_c = w_of(terms.half_root_k_centre, terms.beta_centre);
        let taylor = (w_c.norm_sqr() <= ASYMPTOTIC_RADIUS * ASYMPTOTIC_RADIUS)
            .then(|| boundary_loss_factor_derivatives(w_c));
        std::array::from_fn(|j| {
            let beta = terms.beta[j];
            let w = w_of(terms.half_root_k[j], beta);
            let f = match &taylor {
                // Horner in the offset: Σ F⁽ⁿ⁾(w_c) δⁿ / n!.
                Some(d) => {
                    let delta = w - w_c;
                    (0..=TAYLOR_ORDER)
                        .rev()
                        .fold(Complex64::new(0.0, 0.0), |acc, n| {
                            acc * delta / (n + 1) as f64 + d[n]
                        })
                }
                None => boundary_loss_factor(w),
            };
            let rp = plane_wave_reflection_coefficient(g.cos_theta, beta);
            rp + (1.0 - rp) * f
        })
    }

    /// Band average of `|1 + q e^{iφ}|²` over frequency (uniform in Hz), `q = Q R1/R2`:
    /// per sub-band `1 + |q|² + 2 Re(q e^{iφ_c}) sinc(π Δf (R2-R1)/c)` with `q` at the
    /// sub-band centre.
    fn band_energy_ratio(&self, terms: &BandTerms, g: &PathTerms) -> f64 {
        let x = terms.sinc_per_m * g.dr;
        let sinc = if x.abs() < 1e-8 { 1.0 } else { x.sin() / x };
        let step = Complex64::from_polar(1.0, terms.dk * g.dr);
        let mut phase = Complex64::from_polar(1.0, terms.k0 * g.dr);
        let q = if self.rigid {
            [Complex64::new(1.0, 0.0); SUB_BANDS]
        } else {
            Self::sub_band_q(terms, g)
        };
        let mut sum = 0.0;
        for q in q {
            let q = q * g.ratio;
            sum += 1.0 + q.norm_sqr() + 2.0 * (q * phase).re * sinc;
            phase *= step;
        }
        sum / SUB_BANDS as f64
    }
}

/// Geometry terms shared by all bands.
struct PathTerms {
    root_r2: f64,
    ratio: f64,
    dr: f64,
    cos_theta: f64,
}

impl PathTerms {
    fn new(g: &GroundGeometry) -> PathTerms {
        let r1 = g.direct_path_m();
        let r2 = g.reflected_path_m();
        PathTerms {
            root_r2: r2.sqrt(),
            ratio: r1 / r2,
            dr: g.path_difference_m(),
            cos_theta: g.cos_incidence(),
        }
    }
}

/// Band-averaged ground effect in dB (positive = louder than free field) of one
/// one-third-octave `band`: `10 lg ⟨|1 + Q (R1/R2) e^{ik(R2-R1)}|²⟩`, the average taken over
/// the band in frequency with a spectrum flat in energy per Hz (an energy average), with
/// [`SUB_BANDS`] sub-bands (see [`GroundBandModel`]). Delany–Bazley ground of flow
/// resistivity `σ` in kPa s m⁻² (`f64::INFINITY` = rigid), speed of sound `c` in m/s.
/// Returns NaN if the geometry or `σ` is invalid.
///
/// For many evaluations build a [`GroundBandModel`] once instead.
pub fn ground_effect_band_db(
    band: Band,
    geometry: &GroundGeometry,
    flow_resistivity_kpa_s_m2: f64,
    speed_of_sound_m_s: f64,
) -> f64 {
    match GroundBandModel::new(&[band], flow_resistivity_kpa_s_m2, speed_of_sound_m_s) {
        Ok(m) => m.band_db(0, geometry),
        Err(_) => f64::NAN,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn rigid_ground_has_unit_reflection() {
        let beta = delany_bazley_normalised_admittance(1000.0, f64::INFINITY);
        let q = spherical_wave_reflection_coefficient(18.3, 100.0, 0.1, beta);
        assert_eq!(q, Complex64::new(1.0, 0.0));
    }

    #[test]
    fn invalid_inputs_give_nan_not_panic() {
        let b = Band::from_nominal_hz(500.0).unwrap();
        let bad = GroundGeometry {
            source_height_m: -1.0,
            receiver_height_m: 1.2,
            horizontal_distance_m: 10.0,
        };
        assert!(ground_effect_band_db(b, &bad, 200.0, 340.0).is_nan());
        let ok = GroundGeometry {
            source_height_m: 1.0,
            ..bad
        };
        assert!(ground_effect_band_db(b, &ok, 0.0, 340.0).is_nan());
        assert!(ground_effect_band_db(b, &ok, f64::NAN, 340.0).is_nan());
        let same = GroundGeometry {
            source_height_m: 1.2,
            receiver_height_m: 1.2,
            horizontal_distance_m: 0.0,
        };
        assert_eq!(same.validate(), Err(GroundError::Coincident));
        assert!(ground_effect_pure_tone_db(500.0, &same, 200.0, 340.0).is_nan());
    }
}
