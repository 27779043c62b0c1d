//! Smoothing differentiators for sampled signals: local polynomial regression
//! (Savitzky-Golay on possibly non-uniform times), with a fixed half-window or a half-window
//! chosen at each sample by the intersection-of-confidence-intervals rule.
//!
//! **Local polynomial slope.** At each sample `t_i` a polynomial of degree `p`,
//! `y ≈ Σ_k c_k τ^k`, `τ = t - t_i`, is fitted by least squares to the samples within
//! `|τ| ≤ h` (the half-window); its slope `c_1` is the derivative estimate (Savitzky & Golay,
//! *Anal. Chem.* 36(8), 1964, 1627-1639, doi:10.1021/ac60214a047; on arbitrary abscissae the
//! same normal-equation solve). With the design matrix `X_jk = τ_j^k`:
//!
//! - the estimate is linear, `ŷ'_i = Σ_j w_j y_j`, `w = e_1ᵀ (XᵀX)⁻¹ Xᵀ`, and a polynomial
//!   of degree ≤ `p` is differentiated exactly;
//! - **noise gain**: for white noise of standard deviation `σ`, `sd(ŷ') = σ G`,
//!   `G = sqrt([(XᵀX)⁻¹]_11) = sqrt(Σ w_j²)` ([`local_fit`]). On a uniform grid of step
//!   `Δt` with `M` samples each side and `p = 2`, `G = 1/(Δt sqrt(Σ k²))`,
//!   `Σ k² = M(M+1)(2M+1)/3` (`M = 10`, `Δt = 0.1 s`: 0.36 per s; `M = 2`: 3.16 per s,
//!   against 7.1 per s for a central difference);
//! - **bias** (continuous-window limit, uniform samples, symmetric window): for `p = 2`
//!   (and 1) `E ŷ' - y' = y‴ h²/10 + O(h⁴)`; for `p = 4` (and 3) `-y⁽⁵⁾ h⁴/504 + O(h⁶)`
//!   (the projection of `τ³/6`, resp. `τ⁵/120`, on the fitted basis). In frequency, `p = 2`
//!   passes `sin ωt` with the factor `3 (sin x - x cos x)/x³`, `x = ωh` (Schafer, "What is a
//!   Savitzky-Golay filter?", *IEEE Signal Processing Magazine* 28(4), 2011, 111-117,
//!   doi:10.1109/MSP.2011.941097): a ±1 s window keeps 0.99 of a 20 s period, 0.37 of a
//!   1.5 s one;
//! - near the ends the window is one-sided (more noise, still exact for degree ≤ `p`).
//!
//! **Adaptive half-window** ([`adaptive_derivatives`]). A fixed window is either too wide for
//! a 1-2 s manoeuvre (the bias `y‴ h²/10` flattens it) or too noisy in steady flight. The
//! intersection-of-confidence-intervals (ICI) rule (Goldenshluger & Nemirovski, *Math.
//! Methods Statist.* 6(2), 1997, 135-170; Katkovnik, *IEEE Trans. Signal Process.* 47(9),
//! 1999, 2567-2571, doi:10.1109/78.782208) takes, at each sample, the slopes `D_j` of
//! increasing half-windows `h_1 < … < h_J` with intervals `D_j ± Γ σ̂ G_j`, and keeps the
//! largest `j` whose interval still meets all the smaller ones: where the signal is a
//! polynomial of degree ≤ `p` over `h_J` the estimates agree within their noise and the
//! widest (least noisy) window is kept; where the bias of a wide window exceeds `Γ σ̂ G_j`
//! the window shrinks. The noise level `σ̂` is the signal's own, estimated from
//! Gasser-Sroka-Jennen-Steinmetz pseudo-residuals ([`noise_sigma`]).
//!
//! ```
//! use hemiprint::flight::{adaptive_derivatives, smoothed_derivatives, AdaptiveWindow};
//! let t: Vec<f64> = (0..50).map(|i| 0.1 * i as f64).collect();
//! let y: Vec<f64> = t.iter().map(|&t| 3.0 * t * t - t).collect();
//! let d = smoothed_derivatives(&t, &y, 0.5);
//! assert!((d[20] - (6.0 * t[20] - 1.0)).abs() < 1e-9);
//! let d = adaptive_derivatives(&t, &y, &AdaptiveWindow::default());
//! assert!((d[20] - (6.0 * t[20] - 1.0)).abs() < 1e-9);
//! ```

/// Default half-window of the fixed track differentiator, s (10 samples each side at the
/// 10 Hz of FORMAT.md's typical track). It is also the widest half-window of
/// [`AdaptiveWindow::default`].
pub const DEFAULT_HALF_WINDOW_S: f64 = 1.0;

/// Half-windows of the default adaptive differentiator, s (ratio about 1.5; the narrowest
/// holds 2 samples each side at 10 Hz, the widest is [`DEFAULT_HALF_WINDOW_S`]).
pub const DEFAULT_ADAPTIVE_HALF_WINDOWS_S: [f64; 5] = [0.2, 0.3, 0.45, 0.7, 1.0];

/// Default ICI threshold `Γ` (intervals of ±Γ standard deviations). Measured on the
/// hidden-transient-wake campaign with white velocity noise of 0-0.1 m/s added
/// (`examples/track_keys.rs` of the virtual flight test, THEORY.md section 5): Γ = 3.5 is the
/// smallest tried (2, 2.5, 3, 3.5, 4, 5) that leaves the steady-flight key noise of the ±1 s
/// window unchanged at every noise level; smaller ones shrink the window on noise alone.
pub const DEFAULT_ICI_THRESHOLD: f64 = 3.5;

/// The adaptive differentiator's settings ([`adaptive_derivatives`]).
#[derive(Debug, Clone, PartialEq)]
pub struct AdaptiveWindow {
    /// Candidate half-windows, s, increasing.
    pub half_windows_s: Vec<f64>,
    /// Polynomial degree of the local fits (1-4).
    pub degree: usize,
    /// ICI threshold `Γ`.
    pub threshold: f64,
}

impl Default for AdaptiveWindow {
    fn default() -> Self {
        AdaptiveWindow {
            half_windows_s: DEFAULT_ADAPTIVE_HALF_WINDOWS_S.to_vec(),
            degree: 2,
            threshold: DEFAULT_ICI_THRESHOLD,
        }
    }
}

/// How a measured track is differentiated ([`crate::flight::trajectory::Trajectory`]).
#[derive(Debug, Clone, PartialEq)]
pub enum Differentiator {
    /// Local polynomial of `degree` over a fixed `±half_window_s`.
    Fixed {
        /// Half-window, s.
        half_window_s: f64,
        /// Polynomial degree (1-4).
        degree: usize,
    },
    /// Local quadratic (or other degree) with the ICI half-window ([`adaptive_derivatives`]).
    Adaptive(AdaptiveWindow),
}

impl Default for Differentiator {
    /// The adaptive differentiator with [`AdaptiveWindow::default`].
    fn default() -> Self {
        Differentiator::Adaptive(AdaptiveWindow::default())
    }
}

impl Differentiator {
    /// Slopes of `y(t)` at every sample.
    pub fn derivatives(&self, t: &[f64], y: &[f64]) -> Vec<f64> {
        match self {
            Differentiator::Fixed {
                half_window_s,
                degree,
            } => polynomial_derivatives(t, y, *half_window_s, *degree),
            Differentiator::Adaptive(w) => adaptive_derivatives(t, y, w),
        }
    }
}

/// Slope at every sample of `y(t)` by local quadratic regression over `|t_j - t_i| ≤
/// half_window_s` (module documentation). `t` must be strictly increasing and as long as
/// `y`. Windows with fewer than three samples are widened to the three nearest samples;
/// with fewer than two samples in all the result is zero.
pub fn smoothed_derivatives(t: &[f64], y: &[f64], half_window_s: f64) -> Vec<f64> {
    polynomial_derivatives(t, y, half_window_s, 2)
}

/// Slope at every sample of `y(t)` by local polynomial regression of `degree` (clamped to
/// 1-4) over `|t_j - t_i| ≤ half_window_s`. Windows with fewer than `degree + 1` samples
/// are widened to the nearest samples; with fewer than two samples in all the result is
/// zero.
pub fn polynomial_derivatives(t: &[f64], y: &[f64], half_window_s: f64, degree: usize) -> Vec<f64> {
    let n = t.len().min(y.len());
    if n < 2 {
        return vec![0.0; n];
    }
    let degree = degree.clamp(1, 4);
    let windows = WindowWalker::new(&t[..n], half_window_s, degree + 1);
    windows
        .enumerate()
        .map(|(i, (a, b))| local_fit(&t[a..b], t[i], degree).slope(&y[a..b]))
        .collect()
}

/// Slope at every sample by local polynomial regression with the half-window chosen per
/// sample by the intersection-of-confidence-intervals rule (module documentation): the
/// candidate estimates `D_j ± Γ σ̂ G_j` of increasing half-windows are intersected and the
/// widest one whose interval meets all narrower ones is returned. `σ̂` is
/// [`noise_sigma`] of `y`. Invalid settings (no positive finite half-window, a threshold
/// that is not positive) fall back to [`DEFAULT_HALF_WINDOW_S`] with a fixed quadratic.
pub fn adaptive_derivatives(t: &[f64], y: &[f64], window: &AdaptiveWindow) -> Vec<f64> {
    let n = t.len().min(y.len());
    if n < 2 {
        return vec![0.0; n];
    }
    let mut h: Vec<f64> = window
        .half_windows_s
        .iter()
        .copied()
        .filter(|h| h.is_finite() && *h > 0.0)
        .collect();
    h.sort_by(f64::total_cmp);
    h.dedup();
    let gamma = window.threshold;
    if h.is_empty() || !(gamma.is_finite() && gamma > 0.0) {
        return smoothed_derivatives(t, y, DEFAULT_HALF_WINDOW_S);
    }
    let degree = window.degree.clamp(1, 4);
    let (t, y) = (&t[..n], &y[..n]);
    let sigma = noise_sigma(t, y);
    let walkers: Vec<Vec<(usize, usize)>> = h
        .iter()
        .map(|&hj| WindowWalker::new(t, hj, degree + 1).collect())
        .collect();
    (0..n)
        .map(|i| {
            let mut lower = f64::NEG_INFINITY;
            let mut upper = f64::INFINITY;
            let mut chosen = None;
            for w in &walkers {
                let (a, b) = w[i];
                let fit = local_fit(&t[a..b], t[i], degree);
                let d = fit.slope(&y[a..b]);
                let half = gamma * sigma * fit.noise_gain;
                lower = lower.max(d - half);
                upper = upper.min(d + half);
                if lower > upper && chosen.is_some() {
                    break;
                }
                chosen = Some(d);
            }
            chosen.unwrap_or(0.0)
        })
        .collect()
}

/// Standard deviation of the white noise on `y(t)`, estimated from the pseudo-residuals
/// of Gasser, Sroka & Jennen-Steinmetz (*Biometrika* 73(3), 1986, 625-633,
/// doi:10.1093/biomet/73.3.625): `ε̃_i = (a_i y_{i-1} + b_i y_{i+1} - y_i)/sqrt(a_i² + b_i² + 1)`,
/// `a_i = (t_{i+1} - t_i)/(t_{i+1} - t_{i-1})`, `b_i = 1 - a_i` (zero for a straight line,
/// variance σ² for white noise). **Departure**: the scale is the robust
/// `1.4826 median|ε̃|` (a manoeuvre's curvature on a minority of samples does not inflate it);
/// when more than half the pseudo-residuals vanish (a signal quantised more coarsely than its
/// noise) their rms is used. Floored at `1e-12 (1 + max|y|)`; fewer than three samples give
/// the floor.
pub fn noise_sigma(t: &[f64], y: &[f64]) -> f64 {
    let n = t.len().min(y.len());
    let floor = 1e-12 * (1.0 + y[..n].iter().fold(0.0f64, |m, v| m.max(v.abs())));
    if n < 3 {
        return floor;
    }
    let mut e: Vec<f64> = (1..n - 1)
        .filter_map(|i| {
            let span = t[i + 1] - t[i - 1];
            if span.is_nan() || span <= 0.0 {
                return None;
            }
            let a = (t[i + 1] - t[i]) / span;
            let b = 1.0 - a;
            let r = (a * y[i - 1] + b * y[i + 1] - y[i]) / (a * a + b * b + 1.0).sqrt();
            r.is_finite().then_some(r.abs())
        })
        .collect();
    if e.is_empty() {
        return floor;
    }
    e.sort_by(f64::total_cmp);
    let median = if e.len() % 2 == 1 {
        e[e.len() / 2]
    } else {
        0.5 * (e[e.len() / 2 - 1] + e[e.len() / 2])
    };
    let sigma = if median > 0.0 {
        1.4826 * median
    } else {
        (e.iter().map(|r| r * r).sum::<f64>() / e.len() as f64).sqrt()
    };
    sigma.max(floor)
}

/// A local fit's slope weights and noise gain.
struct LocalFit {
    weights: Vec<f64>,
    noise_gain: f64,
}

impl LocalFit {
    fn slope(&self, y: &[f64]) -> f64 {
        self.weights.iter().zip(y).map(|(w, v)| w * v).sum()
    }
}

/// The chord through the first and last sample (fallback of degenerate windows).
fn chord_fit(t: &[f64]) -> LocalFit {
    let m = t.len();
    let mut weights = vec![0.0; m];
    if m >= 2 {
        let dt = t[m - 1] - t[0];
        if dt != 0.0 && dt.is_finite() {
            weights[0] = -1.0 / dt;
            weights[m - 1] = 1.0 / dt;
        }
    }
    let noise_gain = weights.iter().map(|w| w * w).sum::<f64>().sqrt();
    LocalFit {
        weights,
        noise_gain,
    }
}

/// Slope weights of the least-squares polynomial of `degree` (1-4) through the samples at
/// `t`, at `t0`.
fn local_fit(t: &[f64], t0: f64, degree: usize) -> LocalFit {
    let m = t.len();
    if m <= degree {
        return chord_fit(t);
    }
    // Scale τ to O(1) for conditioning.
    let scale = t
        .iter()
        .map(|&ti| (ti - t0).abs())
        .fold(0.0f64, f64::max)
        .max(1e-12);
    let q = degree + 1;
    let mut moments = [0.0f64; 9];
    for &ti in t {
        let x = (ti - t0) / scale;
        let mut p = 1.0;
        for mk in moments.iter_mut().take(2 * degree + 1) {
            *mk += p;
            p *= x;
        }
    }
    let normal = nalgebra::DMatrix::from_fn(q, q, |r, c| moments[r + c]);
    let mut e1 = nalgebra::DVector::zeros(q);
    e1[1] = 1.0;
    // Row 1 of (XᵀX)⁻¹ (symmetric): z = (XᵀX)⁻¹ e_1.
    let Some(z) = normal.lu().solve(&e1) else {
        return chord_fit(t);
    };
    if !z.iter().all(|v| v.is_finite()) || z[1] <= 0.0 {
        return chord_fit(t);
    }
    let weights: Vec<f64> = t
        .iter()
        .map(|&ti| {
            let x = (ti - t0) / scale;
            let mut p = 1.0;
            let mut w = 0.0;
            for zk in z.iter() {
                w += zk * p;
                p *= x;
            }
            w / scale
        })
        .collect();
    LocalFit {
        weights,
        noise_gain: z[1].sqrt() / scale,
    }
}

/// The index range `[a, b)` of the samples within `±h` (relative tolerance 1e-9) of each
/// sample, widened to at least
/// `min_samples` (towards the nearer neighbour) where the data allow.
struct WindowWalker<'a> {
    t: &'a [f64],
    h: f64,
    min_samples: usize,
    i: usize,
    lo: usize,
    hi: usize,
}

impl<'a> WindowWalker<'a> {
    fn new(t: &'a [f64], half_window_s: f64, min_samples: usize) -> Self {
        // A relative tolerance keeps a sample at exactly ±h (10 Hz times are not exact
        // binary fractions: 0.1·3 > 0.3) inside the window.
        let h = if half_window_s.is_finite() && half_window_s > 0.0 {
            half_window_s * (1.0 + 1e-9)
        } else {
            0.0
        };
        WindowWalker {
            t,
            h,
            min_samples,
            i: 0,
            lo: 0,
            hi: 0,
        }
    }
}

impl Iterator for WindowWalker<'_> {
    type Item = (usize, usize);
    fn next(&mut self) -> Option<(usize, usize)> {
        let (t, n, i) = (self.t, self.t.len(), self.i);
        if i >= n {
            return None;
        }
        while t[i] - t[self.lo] > self.h {
            self.lo += 1;
        }
        if self.hi < i + 1 {
            self.hi = i + 1;
        }
        while self.hi < n && t[self.hi] - t[i] <= self.h {
            self.hi += 1;
        }
        let (mut a, mut b) = (self.lo, self.hi);
        while b - a < self.min_samples && (a > 0 || b < n) {
            let left = if a > 0 {
                t[i] - t[a - 1]
            } else {
                f64::INFINITY
            };
            let right = if b < n { t[b] - t[i] } else { f64::INFINITY };
            if left <= right {
                a -= 1;
            } else {
                b += 1;
            }
        }
        self.i += 1;
        Some((a, b))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn quadratic_is_exact_on_non_uniform_times() {
        let t: Vec<f64> = (0..40)
            .map(|i| 0.1 * i as f64 + 0.03 * ((i * 7) % 3) as f64)
            .collect();
        let y: Vec<f64> = t.iter().map(|&t| 2.0 - 0.5 * t + 0.7 * t * t).collect();
        let d = smoothed_derivatives(&t, &y, 0.45);
        for (ti, di) in t.iter().zip(&d) {
            assert!((di - (-0.5 + 1.4 * ti)).abs() < 1e-8, "{ti}: {di}");
        }
    }

    #[test]
    fn quartic_fit_is_exact_for_a_quartic() {
        let t: Vec<f64> = (0..60)
            .map(|i| 0.1 * i as f64 + 0.02 * ((i * 5) % 4) as f64)
            .collect();
        let y: Vec<f64> = t
            .iter()
            .map(|&t| 1.0 + t - 0.3 * t * t + 0.2 * t.powi(3) - 0.05 * t.powi(4))
            .collect();
        let d = polynomial_derivatives(&t, &y, 0.6, 4);
        for (ti, di) in t.iter().zip(&d) {
            let exact = 1.0 - 0.6 * ti + 0.6 * ti * ti - 0.2 * ti.powi(3);
            assert!((di - exact).abs() < 1e-7, "{ti}: {di} vs {exact}");
        }
        // The quadratic is not: its bias is y‴ h²/10 = 1.2 h²/10 minus the quartic term.
        let d2 = polynomial_derivatives(&t, &y, 0.6, 2);
        assert!((d2[30] - d[30]).abs() > 1e-3);
    }

    #[test]
    fn uniform_quadratic_noise_gain_is_the_closed_form() {
        let t: Vec<f64> = (0..21).map(|i| 0.1 * i as f64).collect();
        let LocalFit {
            weights: w,
            noise_gain: g,
        } = local_fit(&t, 1.0, 2);
        let sum_k2 = 10.0 * 11.0 * 21.0 / 3.0;
        let closed = 1.0 / (0.1 * f64::sqrt(sum_k2));
        assert!((g - closed).abs() < 1e-9 * closed, "{g} vs {closed}");
        let from_weights = w.iter().map(|w| w * w).sum::<f64>().sqrt();
        assert!((g - from_weights).abs() < 1e-9 * closed);
    }

    #[test]
    fn short_inputs() {
        assert!(smoothed_derivatives(&[], &[], 1.0).is_empty());
        assert_eq!(smoothed_derivatives(&[0.0], &[1.0], 1.0), vec![0.0]);
        assert_eq!(
            smoothed_derivatives(&[0.0, 2.0], &[1.0, 5.0], 0.1),
            vec![2.0, 2.0]
        );
        let w = AdaptiveWindow::default();
        assert!(adaptive_derivatives(&[], &[], &w).is_empty());
        assert_eq!(
            adaptive_derivatives(&[0.0, 2.0], &[1.0, 5.0], &w),
            vec![2.0, 2.0]
        );
        let bad = AdaptiveWindow {
            half_windows_s: vec![f64::NAN, -1.0],
            degree: 2,
            threshold: 2.5,
        };
        let t: Vec<f64> = (0..30).map(|i| 0.1 * i as f64).collect();
        let y: Vec<f64> = t.iter().map(|t| t * t).collect();
        assert_eq!(
            adaptive_derivatives(&t, &y, &bad),
            smoothed_derivatives(&t, &y, 1.0)
        );
        assert!(noise_sigma(&[0.0], &[1.0]) > 0.0);
    }
}
