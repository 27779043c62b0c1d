//! Prescribed blade motion: rotation, coning and first-harmonic flapping, and the compact
//! blade elements (radial stations) that carry the loads and the section volume.
//!
//! A blade element at radius `r` and azimuth `ψ` with flap angle
//! `β(ψ) = β_0 + β_1c cos ψ + β_1s sin ψ` (Coffen & George 1990, Appendix B, with their
//! `a_0 = β_0`, `a_1s = −β_1c`, `b_1s = −β_1s`) sits in the rotor frame A at
//! `s(ψ) = r [cos β (cos ψ, sin ψ, 0) + sin β (0, 0, 1)]` relative to the hub (flap hinge at
//! the hub). The hub translates at the flight velocity `V_A` through air at rest, so the
//! element velocity in the medium is `v = V_A + Ω ds/dψ`, its acceleration `Ω² d²s/dψ²`
//! and its jerk `Ω³ d³s/dψ³`; all derivatives are analytic.
//!
//! Section volume of a compact element: `V = 0.6851 (t/c) c² Δr`, the area of the NACA
//! four-digit thickness form, `2 ∫_0^1 y_t dx = 0.68505 t` (the four-digit thickness
//! polynomial of Abbott & von Doenhoff, *Theory of Wing Sections*, 1959, §6.4, integrated).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Area of the NACA four-digit thickness form per unit `t c`: `2 ∫ y_t dx / t`.
pub const NACA_4_DIGIT_AREA_FACTOR: f64 = 0.685_05;

/// Prescribed flap motion of every blade relative to the reference plane of frame A.
#[derive(Debug, Clone, Copy, PartialEq, Default, Serialize, Deserialize)]
pub struct BladeMotion {
    /// Coning `β_0`, rad.
    pub coning_rad: f64,
    /// Longitudinal flapping `β_1c`, rad (zero when frame A is the tip-path plane).
    pub beta_1c_rad: f64,
    /// Lateral flapping `β_1s`, rad (zero when frame A is the tip-path plane).
    pub beta_1s_rad: f64,
}

impl BladeMotion {
    /// `β` and its first three derivatives with respect to azimuth `ψ`.
    pub fn flap_angle_and_derivatives_rad(&self, psi_rad: f64) -> [f64; 4] {
        let (s, c) = psi_rad.sin_cos();
        let (b1c, b1s) = (self.beta_1c_rad, self.beta_1s_rad);
        [
            self.coning_rad + b1c * c + b1s * s,
            -b1c * s + b1s * c,
            -b1c * c - b1s * s,
            b1c * s - b1s * c,
        ]
    }

    /// Height of a blade point at radius fraction `r_frac` above the tip-path plane, in
    /// units of R: `r sin β(ψ) − sin β_0` (the TPP contains the tips when the cyclic flapping
    /// is zero).
    pub fn height_above_tpp_r(&self, r_frac: f64, psi_rad: f64) -> f64 {
        let beta = self.flap_angle_and_derivatives_rad(psi_rad)[0];
        r_frac * beta.sin() - self.coning_rad.sin()
    }
}

/// Position of a blade element relative to the hub and its first three derivatives with
/// respect to azimuth, in frame A, m (per rad^k).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ElementKinematics {
    /// `s(ψ)`, m.
    pub position_m: Vector3<f64>,
    /// `ds/dψ`, m/rad.
    pub d1: Vector3<f64>,
    /// `d²s/dψ²`, m/rad².
    pub d2: Vector3<f64>,
    /// `d³s/dψ³`, m/rad³.
    pub d3: Vector3<f64>,
    /// Unit vector along the span, `cos β u + sin β k`.
    pub span_unit: Vector3<f64>,
    /// Unit blade normal (lift direction at zero inflow angle), `−sin β u + cos β k`.
    pub normal_unit: Vector3<f64>,
    /// Unit tangential direction of rotation, `u' = (−sin ψ, cos ψ, 0)`.
    pub tangent_unit: Vector3<f64>,
}

/// Kinematics of the element at radius `radius_m`, azimuth `psi_rad` (analytic derivatives
/// of `s = r [cos β u + sin β k]`, `u = (cos ψ, sin ψ, 0)`).
pub fn element_kinematics(motion: &BladeMotion, radius_m: f64, psi_rad: f64) -> ElementKinematics {
    unit_radius_kinematics(motion, psi_rad).at_radius(radius_m)
}

/// The bracket of [`element_kinematics`] at azimuth `psi_rad`, before the scaling by the
/// radius (the blade is rigid in flap, so `s` and its derivatives are the radius times the
/// same vectors): computed once per azimuth and shared by all elements.
pub fn unit_radius_kinematics(motion: &BladeMotion, psi_rad: f64) -> ElementKinematics {
    let [b, b1, b2, b3] = motion.flap_angle_and_derivatives_rad(psi_rad);
    let (sb, cb) = b.sin_cos();
    let (sp, cp) = psi_rad.sin_cos();
    let u = Vector3::new(cp, sp, 0.0);
    let up = Vector3::new(-sp, cp, 0.0);
    let k = Vector3::z();
    // Derivatives of C = cos β and S = sin β with respect to ψ.
    let c1 = -sb * b1;
    let s1 = cb * b1;
    let c2 = -cb * b1 * b1 - sb * b2;
    let s2 = -sb * b1 * b1 + cb * b2;
    let c3 = sb * b1.powi(3) - 3.0 * cb * b1 * b2 - sb * b3;
    let s3 = -cb * b1.powi(3) - 3.0 * sb * b1 * b2 + cb * b3;
    // u'' = -u, u''' = -u'.
    ElementKinematics {
        position_m: u * cb + k * sb,
        d1: u * c1 + up * cb + k * s1,
        d2: u * c2 + up * (2.0 * c1) - u * cb + k * s2,
        d3: u * c3 + up * (3.0 * c2) - u * (3.0 * c1) - up * cb + k * s3,
        span_unit: u * cb + k * sb,
        normal_unit: -u * sb + k * cb,
        tangent_unit: up,
    }
}

impl ElementKinematics {
    /// These kinematics (of [`unit_radius_kinematics`]) for the element at `radius_m`:
    /// position and derivatives times the radius, unit vectors unchanged.
    pub fn at_radius(&self, radius_m: f64) -> ElementKinematics {
        ElementKinematics {
            position_m: self.position_m * radius_m,
            d1: self.d1 * radius_m,
            d2: self.d2 * radius_m,
            d3: self.d3 * radius_m,
            ..*self
        }
    }
}

/// One compact blade element (radial station).
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct BladeElement {
    /// Radius of the station centre, m.
    pub radius_m: f64,
    /// Span `Δr` the station represents, m.
    pub span_m: f64,
    /// Chord, m.
    pub chord_m: f64,
    /// Section volume `0.685 (t/c) c² Δr`, m³.
    pub volume_m3: f64,
}

/// `count` equal-span stations from `root_fraction R` to `R` (midpoint rule), with the
/// thickness ratio varying linearly from `tc_root` to `tc_tip`.
pub fn blade_elements(
    radius_m: f64,
    root_fraction: f64,
    chord_m: f64,
    tc_root: f64,
    tc_tip: f64,
    count: usize,
) -> Vec<BladeElement> {
    let r0 = root_fraction * radius_m;
    let dr = (radius_m - r0) / count as f64;
    (0..count)
        .map(|i| {
            let r = r0 + (i as f64 + 0.5) * dr;
            let f = (r - r0) / (radius_m - r0);
            let tc = tc_root + (tc_tip - tc_root) * f;
            BladeElement {
                radius_m: r,
                span_m: dr,
                chord_m,
                volume_m3: NACA_4_DIGIT_AREA_FACTOR * tc * chord_m * chord_m * dr,
            }
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn naca_area_factor_from_the_thickness_polynomial() {
        // 2 ∫_0^1 5 (0.2969 √x − 0.1260 x − 0.3516 x² + 0.2843 x³ − 0.1015 x⁴) dx
        let a =
            10.0 * (0.2969 * 2.0 / 3.0 - 0.1260 / 2.0 - 0.3516 / 3.0 + 0.2843 / 4.0 - 0.1015 / 5.0);
        assert!((a - NACA_4_DIGIT_AREA_FACTOR).abs() < 1e-4);
    }

    #[test]
    fn derivatives_match_finite_differences() {
        let m = BladeMotion {
            coning_rad: 0.05,
            beta_1c_rad: 0.03,
            beta_1s_rad: -0.02,
        };
        let h = 1e-4;
        for &psi in &[0.0, 1.0, 2.5, 4.0] {
            let k0 = element_kinematics(&m, 4.0, psi);
            let kp = element_kinematics(&m, 4.0, psi + h);
            let km = element_kinematics(&m, 4.0, psi - h);
            let fd1 = (kp.position_m - km.position_m) / (2.0 * h);
            let fd2 = (kp.d1 - km.d1) / (2.0 * h);
            let fd3 = (kp.d2 - km.d2) / (2.0 * h);
            assert!((fd1 - k0.d1).norm() < 1e-6);
            assert!((fd2 - k0.d2).norm() < 1e-6);
            assert!((fd3 - k0.d3).norm() < 1e-6);
        }
    }
}
