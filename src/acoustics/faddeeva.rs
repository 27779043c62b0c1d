//! The Faddeeva function `w(z) = e^{-z²} erfc(-iz)` and the boundary-loss factor
//! `F(w) = 1 + i √π w w(w)` of the spherical-wave reflection coefficient.
//!
//! Three regions:
//! - `|z| <= 12`, `Im z >= 0`: Weideman's rational approximation with `N = 40` terms
//!   (J. A. C. Weideman, "Computation of the complex error function", SIAM J. Numer. Anal.
//!   31 (1994) 1497–1518, doi:10.1137/0731077, Eqs. (38)–(39) and his Matlab listing `cef`):
//!   `w(z) = 2 p(Z) / (L - iz)² + 1 / (√π (L - iz))`, `Z = (L + iz)/(L - iz)`,
//!   `L = 2^{-1/4} N^{1/2}`, `p` a polynomial of degree `N - 1` whose coefficients are the
//!   discrete Fourier coefficients of `e^{-t²}(L² + t²)` at `t = L tan(θ/2)`. The
//!   coefficients are computed once, at first use, by a direct cosine sum (no FFT needed for
//!   4N = 128 points), so the results are deterministic.
//! - `|z| > 12`, `Im z >= 0`: the asymptotic series
//!   `w(z) ~ i/(√π z) Σ_{n≥0} (2n-1)!! / (2z²)^n` (Abramowitz & Stegun 7.1.23, with
//!   `w(z) = e^{-z²} erfc(-iz)`, A&S 7.1.3), summed to 1e-17 relative (about 10 terms at
//!   `|z| = 12`, fewer beyond).
//! - `Im z < 0`: the reflection `w(z) = 2 e^{-z²} - w(-z)` (A&S 7.1.11). In this half-plane
//!   `w` grows like `2 e^{-z²}`; it overflows to infinity where `(Im z)² - (Re z)² > ~709`.
//!
//! Accuracy measured against mpmath 1.3.0 at 30 digits (`tests/data/faddeeva_mpmath.csv`,
//! 148 points, all quadrants, `|z|` up to 70): worst relative error 1.3e-15 with `N = 40`
//! (Weideman's `N = 32` gave 3e-13 near the real axis at `x ≈ 5`; `N = 48` gains nothing).
//! The rational approximation alone met the same 1.3e-15 on every test point up to
//! `|z| = 70`; the switch to the series at 12 is for speed.
//!
//! The boundary-loss factor is computed from the same pieces but, for `|w| > 12`, directly
//! from the asymptotic series `F = -Σ_{n≥1} (2n-1)!!/(2w²)^n` (+ `2 i √π w e^{-w²}` when
//! `Im w < 0`), which avoids the cancellation of `1 + i√π w w(w)` at large numerical
//! distance (where `F ≈ -1/(2w²)` is small).
//!
//! ```
//! use hemiprint::acoustics::faddeeva::faddeeva;
//! use num_complex::Complex64;
//! let w0 = faddeeva(Complex64::new(0.0, 0.0));
//! assert!((w0 - Complex64::new(1.0, 0.0)).norm() < 1e-14);
//! // w(iy) = e^{y²} erfc(y) is real: erfc(1) = 0.157299207050285...
//! let w1 = faddeeva(Complex64::new(0.0, 1.0));
//! assert!((w1.re - std::f64::consts::E * 0.157_299_207_050_285_13).abs() < 1e-13);
//! ```

use num_complex::Complex64;
use std::f64::consts::PI;
use std::sync::OnceLock;

/// Number of terms `N` of Weideman's rational approximation.
pub const WEIDEMAN_TERMS: usize = 40;

/// Modulus of `z` above which the asymptotic series is used instead of the rational
/// approximation.
pub const ASYMPTOTIC_RADIUS: f64 = 12.0;

/// `1/√π`.
const FRAC_1_SQRT_PI: f64 = 0.564_189_583_547_756_3;
/// `√π`.
const SQRT_PI: f64 = 1.772_453_850_905_516;

/// Weideman's constant `L = 2^{-1/4} N^{1/2}` and polynomial coefficients
/// `a_1..a_N` (lowest degree first: `p(Z) = Σ a_{n+1} Z^n`).
struct Weideman {
    l: f64,
    a: [f64; WEIDEMAN_TERMS],
}

fn weideman() -> &'static Weideman {
    static W: OnceLock<Weideman> = OnceLock::new();
    W.get_or_init(|| {
        let n = WEIDEMAN_TERMS;
        let m = 2 * n;
        let m2 = 2 * m;
        let l = (n as f64 / 2f64.sqrt()).sqrt();
        // Samples f(θ_k) = e^{-t²}(L² + t²), t = L tan(θ_k / 2), θ_k = kπ/M, k = -M+1..M-1;
        // the k = -M sample (t = ∞) is 0. The transform of the (even) sequence is real:
        // a_j = (1/M2) Σ_k f_k cos(2π j k / M2).
        let samples: Vec<(f64, f64)> = (-(m as i64) + 1..m as i64)
            .map(|k| {
                let theta = k as f64 * PI / m as f64;
                let t = l * (theta / 2.0).tan();
                (k as f64, (-t * t).exp() * (l * l + t * t))
            })
            .collect();
        let mut a = [0.0; WEIDEMAN_TERMS];
        for (j, aj) in a.iter_mut().enumerate() {
            let jj = (j + 1) as f64;
            let s: f64 = samples
                .iter()
                .map(|&(k, f)| f * (2.0 * PI * jj * k / m2 as f64).cos())
                .sum();
            *aj = s / m2 as f64;
        }
        Weideman { l, a }
    })
}

/// Weideman's approximation, valid for `Im z >= 0`.
fn faddeeva_weideman(z: Complex64) -> Complex64 {
    let c = weideman();
    let iz = Complex64::new(-z.im, z.re);
    let denom = Complex64::new(c.l, 0.0) - iz;
    let zz = (Complex64::new(c.l, 0.0) + iz) / denom;
    // Horner, highest degree first.
    let mut p = Complex64::new(0.0, 0.0);
    for &a in c.a.iter().rev() {
        p = p * zz + a;
    }
    let inv = denom.inv();
    2.0 * p * inv * inv + FRAC_1_SQRT_PI * inv
}

/// The even asymptotic sum `S(z) = Σ_{n≥0} (2n-1)!! / (2z²)^n` and the same sum without its
/// first term, `S(z) - 1`, summed until the terms stop decreasing (A&S 7.1.23).
fn asymptotic_sum_minus_one(z: Complex64) -> Complex64 {
    let x = (2.0 * z * z).inv();
    let mut term = Complex64::new(1.0, 0.0);
    let mut sum = Complex64::new(0.0, 0.0);
    let mut last = f64::INFINITY;
    // Squared moduli: no square roots in the loop.
    for n in 1..200 {
        term *= x * (2 * n - 1) as f64;
        let size = term.norm_sqr();
        if size >= last {
            break;
        }
        sum += term;
        if size <= 1e-34 * sum.norm_sqr() {
            break;
        }
        last = size;
    }
    sum
}

/// `w(z)` in the upper half-plane (`Im z >= 0`).
fn faddeeva_upper(z: Complex64) -> Complex64 {
    if z.norm_sqr() <= ASYMPTOTIC_RADIUS * ASYMPTOTIC_RADIUS {
        faddeeva_weideman(z)
    } else {
        let s = Complex64::new(1.0, 0.0) + asymptotic_sum_minus_one(z);
        Complex64::new(0.0, FRAC_1_SQRT_PI) * s / z
    }
}

/// The Faddeeva function `w(z) = e^{-z²} erfc(-iz)` (A&S 7.1.3), for any complex `z`.
///
/// Relative accuracy about 1e-15 (measured against mpmath; see module docs). NaN input gives NaN; in the lower half-plane the result may be
/// infinite where `e^{-z²}` overflows (`(Im z)² - (Re z)² > ~709`).
pub fn faddeeva(z: Complex64) -> Complex64 {
    if !(z.re.is_finite() && z.im.is_finite()) {
        return Complex64::new(f64::NAN, f64::NAN);
    }
    if z.im >= 0.0 {
        faddeeva_upper(z)
    } else {
        2.0 * (-z * z).exp() - faddeeva_upper(-z)
    }
}

/// Boundary-loss factor `F(w) = 1 + i √π w e^{-w²} erfc(-iw) = 1 + i √π w w(w)` of the
/// spherical-wave reflection coefficient `Q = R_p + (1 - R_p) F(w)` (Chien & Soroka,
/// J. Sound Vib. 43 (1975) 9–20, doi:10.1016/0022-460X(75)90200-X; Attenborough, Li &
/// Horoshenkov, *Predicting Outdoor Sound*, Taylor & Francis 2007, ch. 2), for the time
/// convention `e^{-iωt}`, with `w` the numerical distance.
///
/// `F → 1` as `w → 0` (plane-wave reflection becomes spherical-wave, `Q → 1`), and
/// `F ≈ -1/(2w²)` for large `|w|` in the upper half-plane. For `|w| > 12` the asymptotic series
/// is summed directly (no cancellation); in the lower half-plane the surface-wave term
/// `2 i √π w e^{-w²}` is added.
pub fn boundary_loss_factor(w: Complex64) -> Complex64 {
    if !(w.re.is_finite() && w.im.is_finite()) {
        return Complex64::new(f64::NAN, f64::NAN);
    }
    if w.norm_sqr() <= ASYMPTOTIC_RADIUS * ASYMPTOTIC_RADIUS {
        let i_sqrt_pi_w = Complex64::new(0.0, SQRT_PI) * w;
        return Complex64::new(1.0, 0.0) + i_sqrt_pi_w * faddeeva(w);
    }
    let mut f = -asymptotic_sum_minus_one(w);
    if w.im < 0.0 {
        f += Complex64::new(0.0, 2.0 * SQRT_PI) * w * (-w * w).exp();
    }
    f
}

/// The boundary-loss factor and its first four derivatives at `w`,
/// `[F, F′, F″, F‴, F⁗]`, for a Taylor expansion of `F` about `w`.
///
/// With `u = i √π w(w)` (so `F = 1 + w u`) the Faddeeva function's differential equation
/// `w′(z) = -2 z w(z) + 2i/√π` (A&S 7.1.20) gives `u′ = -2 w u - 2`, and every derivative
/// has the form `F⁽ⁿ⁾ = A_n(w) u + B_n(w)` with polynomials from `A_0 = w`, `B_0 = 1` and
/// `A_{n+1} = A_n′ - 2 w A_n`, `B_{n+1} = B_n′ - 2 A_n`:
/// `F′ = (1 - 2w²) u - 2w`, `F″ = (4w³ - 6w) u + 4w² - 4`,
/// `F‴ = (-8w⁴ + 24w² - 6) u - 8w³ + 20w`, `F⁗ = (16w⁵ - 80w³ + 60w) u + 16w⁴ - 72w² + 32`.
/// One Faddeeva evaluation serves all five. For `|w| <= 12` the two parts of each derivative
/// cancel to about `16 |w|⁴` times the rounding of `u` (below 1e-10 absolute); beyond, use
/// [`boundary_loss_factor`] directly.
pub fn boundary_loss_factor_derivatives(w: Complex64) -> [Complex64; 5] {
    let u = Complex64::new(0.0, SQRT_PI) * faddeeva(w);
    let w2 = w * w;
    let w3 = w2 * w;
    let w4 = w2 * w2;
    let one = Complex64::new(1.0, 0.0);
    [
        one + w * u,
        (one - 2.0 * w2) * u - 2.0 * w,
        (4.0 * w3 - 6.0 * w) * u + 4.0 * w2 - 4.0,
        (-8.0 * w4 + 24.0 * w2 - 6.0) * u - 8.0 * w3 + 20.0 * w,
        (16.0 * w4 * w - 80.0 * w3 + 60.0 * w) * u + 16.0 * w4 - 72.0 * w2 + 32.0,
    ]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weideman_coefficients_reproduce_w_at_origin() {
        // w(0) = 1 exactly; a direct check of the transform and its ordering.
        let w0 = faddeeva_weideman(Complex64::new(0.0, 0.0));
        assert!((w0.re - 1.0).abs() < 1e-13 && w0.im.abs() < 1e-13, "{w0}");
    }

    #[test]
    fn derivatives_match_central_differences_of_the_factor() {
        // Each derivative against a central difference of the one below it (h = 1e-4,
        // truncation ~h² times the next derivative), inside the rational region, near the
        // switch radius and in the lower half-plane (the surface-wave side).
        let h = 1e-4;
        for z in [
            Complex64::new(0.3, 0.2),
            Complex64::new(2.0, 1.5),
            Complex64::new(6.0, 4.0),
            Complex64::new(8.0, -1.0),
            Complex64::new(1.0, -0.7),
        ] {
            let d = boundary_loss_factor_derivatives(z);
            let up = boundary_loss_factor_derivatives(z + h);
            let down = boundary_loss_factor_derivatives(z - h);
            assert!((d[0] - boundary_loss_factor(z)).norm() < 1e-14 * (1.0 + d[0].norm()));
            for n in 0..4 {
                let fd = (up[n] - down[n]) / (2.0 * h);
                let scale = 1.0 + d[n + 1].norm() + d[n].norm();
                assert!(
                    (fd - d[n + 1]).norm() < 1e-6 * scale,
                    "{z} order {}: {fd} vs {}",
                    n + 1,
                    d[n + 1]
                );
            }
        }
    }

    #[test]
    fn regions_agree_at_the_switch_radius() {
        // Both methods are accurate at the switch radius: they must agree there.
        for k in 0..=12 {
            let arg = PI * k as f64 / 12.0;
            let z = Complex64::from_polar(ASYMPTOTIC_RADIUS, arg);
            let a = faddeeva_weideman(z);
            let s = Complex64::new(1.0, 0.0) + asymptotic_sum_minus_one(z);
            let b = Complex64::new(0.0, FRAC_1_SQRT_PI) * s / z;
            assert!((a - b).norm() <= 1e-12 * a.norm(), "arg {arg}: {a} vs {b}");
        }
    }
}
