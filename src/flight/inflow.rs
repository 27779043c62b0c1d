//! Rotor inflow from Glauert's momentum theory, with an empirical vortex-ring-state branch.
//!
//! The inflow ratio `λ = λ_∞ + λ_i` is the velocity through the tip-path plane (downward
//! positive) over the tip speed `Ω R`. `λ_∞ = (n · V_a) / (Ω R)` is the free-stream part
//! (positive when the free stream passes down through the disk, as in climb or in forward
//! flight with the disk tilted forward; `λ_∞ = μ tan α` in Leishman's sign, `α = -α_TPP`),
//! and `λ_i` the induced part. Glauert's hypothesis (Leishman 2006, Eq. 2.126 for the
//! general case):
//!
//! `λ = λ_∞ + C_T / (2 sqrt(μ² + λ²))`.
//!
//! Normalised by the hover inflow `λ_h = sqrt(C_T / 2)` (Leishman 2006, Ch. 2, hover momentum theory), with
//! `x = λ/λ_h`, `c = λ_∞/λ_h`, `m = μ/λ_h`, it reads `x = c + 1/sqrt(m² + x²)` and the
//! induced part is `u = λ_i/λ_h = x - c`. The solution used here:
//!
//! 1. **Normal working state and forward flight** (`c ≥ 0`, or `m ≥ m_b`): the unique root of
//!    `g(x) = x - c - (m² + x²)^(-1/2)` on the bracket `[c, c + min(1, 1/m)]` (for `c ≥ 0`,
//!    `u ≤ 1`; always `u ≤ 1/m`). For `m ≥ m* = sqrt(2/(3√3)) = 0.620`, `g' > 0` on the whole
//!    line, so the root is unique everywhere.
//! 2. **Windmill-brake state** (`c ≤ -2`, `m < m_b`): the root of the same equation on
//!    `[c, -1]`, where `g` is monotone; in axial flight it is Leishman's
//!    `x = c/2 - sqrt(c²/4 - 1)` (the book's form `v_i/v_h = -V_c/2v_h - sqrt((V_c/2v_h)² - 1)`).
//! 3. **Vortex-ring and turbulent-wake states** (`-2 < c < 0`, `m < m_b`), where momentum
//!    theory has no valid solution: in axial flight the empirical curve
//!    `u = 1 + k1 c + k2 c² + k3 c³ + k4 c⁴` with `k1..k4 = -1.125, -1.372, -1.718, -0.655`
//!    (Leishman 2006, Ch. 2 "vortex ring state", empirical fit to the measured induced
//!    velocity of rotors in axial descent; the `κ` of that fit is set to 1 here because `κ`
//!    is applied in the power, see [`crate::flight::power`]).
//!    *Departures*: the fit gives `u(-2) = 1.026` where the windmill branch gives 1; a linear
//!    term `(c/2)(u(-2) - 1)` (at most 0.026) is added so the two meet. Off the axis the
//!    region is filled by a Coons (bilinearly blended) patch over the rectangle
//!    `c ∈ [-2, 0]`, `m ∈ [0, m_b]` between the empirical curve (`m = 0`), the unique
//!    Glauert root (`m = m_b`), the windmill root (`c = -2`) and the normal-state root
//!    (`c = 0`), so the induced velocity is continuous everywhere and the vortex-ring
//!    bulge fades with edgewise speed. `m_b` = [`VRS_BLEND_EDGEWISE_RATIO`] = 1 (the
//!    edgewise speed `μ = λ_h` beyond which measured rotors no longer show the vortex-ring
//!    rise; Johnson 2005, NASA/TP-2005-213477, gives the same order). This patch is this
//!    project's construction, not a published model.
//!
//! Each root is found by Newton's method safeguarded by bisection inside its bracket: it
//! cannot diverge and never returns NaN for finite input.
//!
//! ```
//! use hemiprint::flight::inflow;
//! // Hover: λ = λ_h = sqrt(C_T / 2).
//! let s = inflow(0.006, 0.0, 0.0);
//! assert!((s.inflow_ratio - (0.003f64).sqrt()).abs() < 1e-12);
//! ```
//!
//! References: J. G. Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed., Cambridge
//! University Press, 2006, Ch. 2 . W. Johnson, *Helicopter Theory*, Princeton,
//! 1980, Ch. 4 (momentum theory in forward flight). (Only Eq. 2.126 is cited by number; the book was not at hand to check
//! the others, so sections are named instead. The formulas are the standard ones.)

use serde::{Deserialize, Serialize};

/// Edgewise ratio `m_b = μ/λ_h` above which the Glauert root is used in descent (see the
/// module documentation). Must exceed `m* = 0.620` for uniqueness.
pub const VRS_BLEND_EDGEWISE_RATIO: f64 = 1.0;

/// Coefficients `k1..k4` of the empirical axial-descent induced-velocity curve
/// (Leishman 2006, Ch. 2).
pub const VRS_FIT_COEFFICIENTS: [f64; 4] = [-1.125, -1.372, -1.718, -0.655];

/// The Glauert roots at the patch's top corners `(c, m) = (-2, m_b)` and `(0, m_b)`:
/// constants, computed once.
static COONS_TOP_CORNERS: std::sync::OnceLock<[f64; 2]> = std::sync::OnceLock::new();

/// Which branch of the inflow model produced a solution.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum InflowRegime {
    /// No thrust: the induced velocity is zero, `λ = λ_∞`.
    NoThrust,
    /// Glauert momentum theory, normal working state or forward flight.
    Momentum,
    /// Glauert momentum theory, windmill-brake state (`λ_∞ ≤ -2 λ_h`, low edgewise speed).
    WindmillBrake,
    /// Empirical vortex-ring / turbulent-wake branch (`-2 λ_h < λ_∞ < 0`, low edgewise speed).
    VortexRing,
}

/// The inflow solution at one rotor condition.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct InflowSolution {
    /// Total inflow ratio `λ = λ_∞ + λ_i` (downward through the disk positive).
    pub inflow_ratio: f64,
    /// Induced inflow ratio `λ_i = v_i / (Ω R)`.
    pub induced_inflow_ratio: f64,
    /// Hover inflow ratio `λ_h = sqrt(C_T / 2)`.
    pub hover_inflow_ratio: f64,
    /// The branch used.
    pub regime: InflowRegime,
}

/// Hover inflow ratio `λ_h = sqrt(C_T / 2)` (Leishman 2006, Ch. 2, hover momentum theory, in coefficient form);
/// 0 for `C_T ≤ 0`.
pub fn hover_inflow_ratio(thrust_coefficient: f64) -> f64 {
    if thrust_coefficient > 0.0 {
        (0.5 * thrust_coefficient).sqrt()
    } else {
        0.0
    }
}

/// Residual `g(x) = x - c - (m² + x²)^(-1/2)` of Glauert's normalised equation and its
/// slope `g'(x) = 1 + x (m² + x²)^(-3/2)`, with one square root.
fn glauert_residual_and_slope(x: f64, c: f64, m: f64) -> (f64, f64) {
    let q = m * m + x * x;
    if q == 0.0 {
        return (f64::NEG_INFINITY, 1.0);
    }
    let inv = 1.0 / q.sqrt();
    (x - c - inv, 1.0 + x * inv * inv * inv)
}

/// Root of `g(x) = 0` in `[lo, hi]` with `g(lo) ≤ 0 ≤ g(hi)`, by Newton's method safeguarded
/// with bisection (Press et al., *Numerical Recipes*, 3rd ed., 2007, §9.4 `rtsafe`).
fn safeguarded_root(c: f64, m: f64, mut lo: f64, mut hi: f64, start: f64) -> f64 {
    let mut x = start.clamp(lo, hi);
    for _ in 0..100 {
        let (g, slope) = glauert_residual_and_slope(x, c, m);
        if g == 0.0 {
            return x;
        }
        if g < 0.0 {
            lo = x;
        } else {
            hi = x;
        }
        let newton = x - g / slope;
        let next = if slope > 0.0 && newton > lo && newton < hi && g.is_finite() {
            newton
        } else {
            0.5 * (lo + hi)
        };
        if (next - x).abs() <= 1e-15 * (1.0 + x.abs()) || hi - lo <= 1e-15 * (1.0 + x.abs()) {
            return next;
        }
        x = next;
    }
    x
}

/// Normalised induced velocity `u = λ_i/λ_h` of Glauert's equation on the normal-state
/// branch (`c ≥ 0` or `m ≥` [`VRS_BLEND_EDGEWISE_RATIO`]): the unique root in
/// `[c, c + min(1, 1/m)]`. Leishman 2006, Eq. 2.126 (normalised).
pub fn glauert_normal_state_induced_ratio(c: f64, m: f64) -> f64 {
    let bound = if m > 0.0 { (1.0 / m).min(1.0) } else { 1.0 };
    let bound = if c >= 0.0 { bound } else { 1.0 / m.max(1e-300) };
    let lo = c;
    let hi = c + bound;
    // Start from the axial solution for small m, from the high-speed limit otherwise.
    let axial = 0.5 * c + (0.25 * c * c + 1.0).sqrt();
    let start = if m < 1.0 {
        axial
    } else {
        // One fixed-point step from the high-speed estimate x ≈ c + 1/sqrt(m² + c²).
        let x0 = c + 1.0 / (m * m + c * c).sqrt();
        c + 1.0 / (m * m + x0 * x0).sqrt()
    };
    safeguarded_root(c, m, lo, hi, start) - c
}

/// Normalised induced velocity `u` on the windmill-brake branch (`c ≤ -2`): the root of
/// Glauert's equation in `[c, -1]` (Leishman 2006, Ch. 2, windmill-brake state; axial form
/// `x = c/2 - sqrt(c²/4 - 1)`).
pub fn glauert_windmill_induced_ratio(c: f64, m: f64) -> f64 {
    let c = c.min(-2.0);
    let start = 0.5 * c - (0.25 * c * c - 1.0).max(0.0).sqrt();
    safeguarded_root(c, m, c, -1.0, start) - c
}

/// The empirical axial-descent induced-velocity ratio `u(c) = 1 + Σ k_i c^i` of Leishman
/// 2006 Ch. 2 (with `κ = 1`), corrected by `(c/2)(u_fit(-2) - 1)` so it meets the windmill
/// branch at `c = -2` (departure documented in the module). Valid for `-2 ≤ c ≤ 0`.
pub fn vortex_ring_axial_induced_ratio(c: f64) -> f64 {
    let fit = |c: f64| {
        let [k1, k2, k3, k4] = VRS_FIT_COEFFICIENTS;
        1.0 + c * (k1 + c * (k2 + c * (k3 + c * k4)))
    };
    let c = c.clamp(-2.0, 0.0);
    fit(c) + 0.5 * c * (fit(-2.0) - 1.0)
}

/// Normalised induced velocity `u = λ_i / λ_h` for axial parameter `c = λ_∞/λ_h` and
/// edgewise parameter `m = μ/λ_h ≥ 0`, over all flight states (module documentation).
pub fn induced_velocity_ratio(c: f64, m: f64) -> (f64, InflowRegime) {
    let m = m.abs();
    let mb = VRS_BLEND_EDGEWISE_RATIO;
    if c >= 0.0 || m >= mb {
        return (
            glauert_normal_state_induced_ratio(c, m),
            InflowRegime::Momentum,
        );
    }
    if c <= -2.0 {
        return (
            glauert_windmill_induced_ratio(c, m),
            InflowRegime::WindmillBrake,
        );
    }
    // Coons patch over c ∈ [-2, 0] (s), m ∈ [0, mb] (t).
    let s = (c + 2.0) / 2.0;
    let t = m / mb;
    let left = glauert_windmill_induced_ratio(-2.0, m);
    let right = glauert_normal_state_induced_ratio(0.0, m);
    let bottom = vortex_ring_axial_induced_ratio(c);
    let top = glauert_normal_state_induced_ratio(c, mb);
    let [top_left, top_right] = *COONS_TOP_CORNERS.get_or_init(|| {
        [
            glauert_normal_state_induced_ratio(-2.0, VRS_BLEND_EDGEWISE_RATIO),
            glauert_normal_state_induced_ratio(0.0, VRS_BLEND_EDGEWISE_RATIO),
        ]
    });
    // Bottom corners are 1 on both adjoining edges by construction.
    let u = (1.0 - s) * left + s * right + (1.0 - t) * bottom + t * top
        - ((1.0 - t) + (1.0 - s) * t * top_left + s * t * top_right);
    (u.max(0.0), InflowRegime::VortexRing)
}

/// Inflow of a rotor at thrust coefficient `C_T`, advance ratio `μ` and free-stream inflow
/// ratio `λ_∞` (module documentation for the model and its branches).
pub fn inflow(
    thrust_coefficient: f64,
    advance_ratio: f64,
    freestream_inflow_ratio: f64,
) -> InflowSolution {
    let lambda_h = hover_inflow_ratio(thrust_coefficient);
    if lambda_h <= 1e-12 || !lambda_h.is_finite() {
        return InflowSolution {
            inflow_ratio: freestream_inflow_ratio,
            induced_inflow_ratio: 0.0,
            hover_inflow_ratio: 0.0,
            regime: InflowRegime::NoThrust,
        };
    }
    let c = freestream_inflow_ratio / lambda_h;
    let m = advance_ratio.abs() / lambda_h;
    let (u, regime) = induced_velocity_ratio(c, m);
    let induced = u * lambda_h;
    InflowSolution {
        inflow_ratio: freestream_inflow_ratio + induced,
        induced_inflow_ratio: induced,
        hover_inflow_ratio: lambda_h,
        regime,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn axial_climb_matches_closed_form() {
        // Leishman 2006, Ch. 2, axial climb (normalised): v_i/v_h = -c/2 + sqrt((c/2)² + 1).
        for c in [0.0, 0.3, 1.0, 5.0, 50.0] {
            let (u, regime) = induced_velocity_ratio(c, 0.0);
            let expected = -0.5 * c + (0.25 * c * c + 1.0f64).sqrt();
            assert!((u - expected).abs() < 1e-12, "c = {c}: {u} vs {expected}");
            assert_eq!(regime, InflowRegime::Momentum);
        }
    }

    #[test]
    fn axial_windmill_matches_closed_form() {
        // Leishman 2006, windmill brake: v_i/v_h = -c/2 - sqrt((c/2)² - 1), c ≤ -2.
        for c in [-2.0, -2.5, -4.0, -20.0] {
            let (u, regime) = induced_velocity_ratio(c, 0.0);
            let expected = -0.5 * c - (0.25 * c * c - 1.0f64).sqrt();
            assert!((u - expected).abs() < 1e-9, "c = {c}: {u} vs {expected}");
            assert_eq!(regime, InflowRegime::WindmillBrake);
        }
    }

    #[test]
    fn vortex_ring_axis_follows_empirical_curve() {
        // c = -1: 1 + 1.125 - 1.372 + 1.718 - 0.655 = 1.816, minus (1/2)(0.026) = 1.803.
        let (u, regime) = induced_velocity_ratio(-1.0, 0.0);
        assert_eq!(regime, InflowRegime::VortexRing);
        assert!((u - 1.803).abs() < 1e-9, "{u}");
        // The bulge: larger than momentum theory's value at both ends of the region.
        let (u15, _) = induced_velocity_ratio(-1.5, 0.0);
        assert!(u15 > 1.9, "{u15}");
    }

    #[test]
    fn high_speed_limit() {
        // For μ ≫ λ: λ_i → C_T / (2 μ) (Glauert's high-speed limit, Leishman 2006, Ch. 2).
        let ct = 0.006;
        let mu = 0.3;
        let s = inflow(ct, mu, 0.0);
        let approx = ct / (2.0 * mu);
        assert!((s.induced_inflow_ratio - approx).abs() / approx < 2e-3);
        // And the residual of Glauert's equation is zero.
        let l = s.inflow_ratio;
        assert!((l - ct / (2.0 * (mu * mu + l * l).sqrt())).abs() < 1e-14);
    }

    #[test]
    fn continuous_across_branch_boundaries() {
        // The windmill root has a square-root branch point at c = -2 (u - 1 ~ sqrt(-2 - c)),
        // so a step of 1e-10 moves it by ~1e-5: continuous, with an infinite slope.
        let eps = 1e-10;
        for m in [0.0, 0.2, 0.5, 0.9] {
            for c in [-2.0, 0.0] {
                let (a, _) = induced_velocity_ratio(c - eps, m);
                let (b, _) = induced_velocity_ratio(c + eps, m);
                assert!((a - b).abs() < 1e-4, "c = {c}, m = {m}: {a} vs {b}");
            }
        }
        for c in [-1.9, -1.0, -0.3] {
            let (a, _) = induced_velocity_ratio(c, VRS_BLEND_EDGEWISE_RATIO - eps);
            let (b, _) = induced_velocity_ratio(c, VRS_BLEND_EDGEWISE_RATIO + eps);
            assert!((a - b).abs() < 1e-5, "c = {c}: {a} vs {b}");
        }
    }

    #[test]
    fn always_finite_and_non_negative() {
        for i in 0..=80 {
            for j in 0..=40 {
                let c = -10.0 + 0.25 * i as f64;
                let m = 0.05 * j as f64;
                let (u, _) = induced_velocity_ratio(c, m);
                assert!(u.is_finite() && u >= 0.0, "c = {c}, m = {m}: {u}");
            }
        }
    }
}
