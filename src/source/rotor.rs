//! Rotor description, operating state and the tip-path-plane frame used by every source model.
//!
//! The source models work in the **rotor frame A** of Greenwood, Schmitz & Sickenberger
//! (Appendix): origin at the hub, `x` aft along the in-plane free stream, `y` towards the
//! advancing side, `z` up along the thrust (normal to the tip-path plane, TPP). Blade azimuth
//! `ψ` is 0 aft and 90° on the advancing side. For a rotor turning clockwise seen from the
//! thrust side (the EC135 main rotor, seen from above) frame A is the mirror image of a
//! right-handed frame; the models compute the mirror-image (counter-clockwise) rotor, which is
//! an exact solution of the mirrored problem, and only the observer positions and the
//! tip-path-plane rotation rates are mirrored on the way in (see [`RotorFrame`]).
//!
//! References: Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed. (2006), §2.14
//! (momentum theory in forward flight, Glauert's inflow equation, Eq. 2.123);
//! Coffen & George, FDA-90-10 (1990), Appendix B (coning from the hinge moment balance).

use super::SourceError;
use crate::constants::STANDARD_GRAVITY_M_S2;
use crate::domain::helicopter::Helicopter;
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::{PI, TAU};

/// Geometry of one rotor as the source models need it.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct RotorGeometry {
    /// Rotor radius `R`, m.
    pub radius_m: f64,
    /// Rotor angular speed `Ω`, rad/s.
    pub rotor_speed_rad_s: f64,
    /// Number of blades `N_b`.
    pub blades: u32,
    /// Blade chord `c` (constant along the span), m.
    pub chord_m: f64,
    /// Root cut-out `r_0 / R`: the blade carries no load and no volume inboard of it.
    pub root_cutout_fraction: f64,
    /// Section thickness ratio `t/c` at the root cut-out (varies linearly to the tip).
    pub thickness_ratio_root: f64,
    /// Section thickness ratio `t/c` at the tip.
    pub thickness_ratio_tip: f64,
    /// Section profile drag coefficient `C_d0`.
    pub profile_drag_coefficient: f64,
    /// Blade Lock number `γ` (for the coning angle, Coffen & George Appendix B).
    pub lock_number: f64,
    /// Section lift-curve slope `a`, per radian (for the coning angle).
    pub lift_curve_slope_per_rad: f64,
    /// True when the rotor turns counter-clockwise seen from the side its thrust points to
    /// (a main rotor seen from above). The EC135 main rotor turns clockwise: `false`.
    pub counter_clockwise_about_thrust: bool,
    /// Azimuth offset of each blade from blade 0, rad (`len == blades`; blade `k` leads blade
    /// 0 by this angle). Evenly spaced rotors have `2πk/N_b`.
    pub blade_azimuth_offsets_rad: Vec<f64>,
    /// Hub position in the helicopter frame H relative to the main-rotor hub, m
    /// (zero for the main rotor).
    pub hub_position_body_m: Vector3<f64>,
}

/// Evenly spaced blade offsets `2πk/N_b`.
pub fn even_blade_offsets_rad(blades: u32) -> Vec<f64> {
    (0..blades)
        .map(|k| TAU * k as f64 / blades as f64)
        .collect()
}

impl RotorGeometry {
    /// The main rotor of `helicopter`, with the section data `helicopter.toml` does not carry
    /// set to documented EC135-like assumptions (not manufacturer data): root cut-out 0.2 R,
    /// thickness ratio 12 % at the root to 9 % at the tip, Lock number 8, lift slope 5.73/rad,
    /// clockwise rotation seen from above (Airbus Helicopters convention). The rotor sense can
    /// be overridden with the `main_rotor_counter_clockwise = true` extra key.
    pub fn main_rotor(helicopter: &Helicopter) -> RotorGeometry {
        let ccw = helicopter
            .extra
            .get("main_rotor_counter_clockwise")
            .map(|v| v.trim() == "true")
            .unwrap_or(false);
        RotorGeometry {
            radius_m: helicopter.rotor_radius_m,
            rotor_speed_rad_s: helicopter.rotor_speed_rad_s,
            blades: helicopter.blades,
            chord_m: helicopter.blade_chord_m,
            root_cutout_fraction: 0.2,
            thickness_ratio_root: 0.12,
            thickness_ratio_tip: 0.09,
            profile_drag_coefficient: helicopter.profile_drag_coefficient,
            lock_number: 8.0,
            lift_curve_slope_per_rad: 5.73,
            counter_clockwise_about_thrust: ccw,
            blade_azimuth_offsets_rad: even_blade_offsets_rad(helicopter.blades),
            hub_position_body_m: Vector3::zeros(),
        }
    }

    /// Checks that every value is physically possible.
    pub fn validate(&self) -> Result<(), SourceError> {
        let bad = |name: &'static str, value: f64, expected: &'static str| {
            Err(SourceError::InvalidParameter {
                name,
                value,
                expected,
            })
        };
        if !(self.radius_m.is_finite() && self.radius_m > 0.0) {
            return bad("radius_m", self.radius_m, "a radius > 0 m");
        }
        if !(self.rotor_speed_rad_s.is_finite() && self.rotor_speed_rad_s > 0.0) {
            return bad(
                "rotor_speed_rad_s",
                self.rotor_speed_rad_s,
                "an angular speed > 0",
            );
        }
        if self.blades == 0 || self.blade_azimuth_offsets_rad.len() != self.blades as usize {
            return bad(
                "blades",
                self.blades as f64,
                "at least one blade and one azimuth offset per blade",
            );
        }
        if !(self.chord_m.is_finite() && self.chord_m > 0.0 && self.chord_m < self.radius_m) {
            return bad("chord_m", self.chord_m, "0 < chord < radius");
        }
        if !(0.0..0.9).contains(&self.root_cutout_fraction) {
            return bad(
                "root_cutout_fraction",
                self.root_cutout_fraction,
                "a fraction in [0, 0.9)",
            );
        }
        for (name, v) in [
            ("thickness_ratio_root", self.thickness_ratio_root),
            ("thickness_ratio_tip", self.thickness_ratio_tip),
        ] {
            if !(0.0..0.5).contains(&v) {
                return bad(name, v, "a thickness ratio in [0, 0.5)");
            }
        }
        if !(0.0..1.0).contains(&self.profile_drag_coefficient) {
            return bad(
                "profile_drag_coefficient",
                self.profile_drag_coefficient,
                "a drag coefficient in [0, 1)",
            );
        }
        if !(self.lock_number.is_finite() && self.lock_number >= 0.0) {
            return bad("lock_number", self.lock_number, "a Lock number >= 0");
        }
        if !(self.lift_curve_slope_per_rad.is_finite() && self.lift_curve_slope_per_rad > 0.0) {
            return bad(
                "lift_curve_slope_per_rad",
                self.lift_curve_slope_per_rad,
                "a lift slope > 0",
            );
        }
        if self
            .blade_azimuth_offsets_rad
            .iter()
            .chain(self.hub_position_body_m.iter())
            .any(|v| !v.is_finite())
        {
            return bad("blade_azimuth_offsets_rad", f64::NAN, "finite offsets");
        }
        Ok(())
    }

    /// Tip speed `Ω R`, m/s.
    pub fn tip_speed_m_s(&self) -> f64 {
        self.rotor_speed_rad_s * self.radius_m
    }

    /// Disk area `π R²`, m².
    pub fn disk_area_m2(&self) -> f64 {
        PI * self.radius_m * self.radius_m
    }

    /// Solidity `σ = N_b c / (π R)`.
    pub fn solidity(&self) -> f64 {
        self.blades as f64 * self.chord_m / (PI * self.radius_m)
    }

    /// Thrust coefficient `C_T = T / (ρ π R² (Ω R)²)` (Leishman 2006, Eq. 2.9).
    pub fn thrust_coefficient(&self, thrust_n: f64, density_kg_m3: f64) -> f64 {
        thrust_n / (density_kg_m3 * self.disk_area_m2() * self.tip_speed_m_s().powi(2))
    }

    /// Shaft rotation frequency `Ω / 2π`, Hz.
    pub fn shaft_frequency_hz(&self) -> f64 {
        self.rotor_speed_rad_s / TAU
    }
}

/// The main rotor's operating state at one instant, as the trim will provide it.
///
/// The TPP is placed in the helicopter frame H by its normal and by the sideslip of the
/// in-plane flight velocity, so that a trim that knows the thrust vector and the attitude can
/// fill it directly.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct RotorOperatingState {
    /// Rotor thrust `T` along the TPP normal, N.
    pub thrust_n: f64,
    /// Advance ratio `μ = V cos α_TPP / (Ω R)`, with `V` the hub speed relative to the air.
    pub advance_ratio: f64,
    /// TPP angle of attack `α_TPP`, rad, positive when the air comes from below the disk
    /// (descent), as in DESIGN.md.
    pub tpp_angle_of_attack_rad: f64,
    /// Total inflow ratio through the TPP, positive downwards:
    /// `λ = λ_i − μ tan α_TPP` (induced inflow minus the free-stream component coming up
    /// through the disk). See [`glauert_inflow_ratio`] for a source-side estimate.
    pub inflow_ratio: f64,
    /// Air density `ρ`, kg/m³.
    pub density_kg_m3: f64,
    /// Speed of sound `c`, m/s.
    pub speed_of_sound_m_s: f64,
    /// TPP pitch rate (nose up positive, about H2), rad/s: drives the FRAME-D wake.
    pub tpp_pitch_rate_rad_s: f64,
    /// TPP roll rate (right side down positive, about H1), rad/s: drives the FRAME-D wake.
    pub tpp_roll_rate_rad_s: f64,
    /// TPP normal in H, pointing to the thrust side (about `-H3` for a main rotor). Need not
    /// be normalised.
    pub tpp_normal_body: Vector3<f64>,
    /// Sideslip of the in-plane flight velocity: angle in the TPP from the projection of H1
    /// to the in-plane velocity, positive towards H2, rad.
    pub sideslip_rad: f64,
}

impl RotorOperatingState {
    /// A state for a TPP tilted nose-down by `tpp_pitch_in_body_rad` about H2 relative to
    /// the H1-H2 plane (normal `(-sin, 0, -cos)` in H), no sideslip, no rotation, with the
    /// inflow from [`glauert_inflow_ratio`]. A convenience for tests and examples.
    #[allow(clippy::too_many_arguments)]
    pub fn with_glauert_inflow(
        rotor: &RotorGeometry,
        thrust_n: f64,
        airspeed_m_s: f64,
        tpp_angle_of_attack_rad: f64,
        tpp_pitch_in_body_rad: f64,
        density_kg_m3: f64,
        speed_of_sound_m_s: f64,
    ) -> RotorOperatingState {
        let mu = airspeed_m_s * tpp_angle_of_attack_rad.cos() / rotor.tip_speed_m_s();
        let ct = rotor.thrust_coefficient(thrust_n, density_kg_m3);
        let lambda = glauert_inflow_ratio(ct, mu, tpp_angle_of_attack_rad);
        let (s, c) = tpp_pitch_in_body_rad.sin_cos();
        RotorOperatingState {
            thrust_n,
            advance_ratio: mu,
            tpp_angle_of_attack_rad,
            inflow_ratio: lambda,
            density_kg_m3,
            speed_of_sound_m_s,
            tpp_pitch_rate_rad_s: 0.0,
            tpp_roll_rate_rad_s: 0.0,
            tpp_normal_body: Vector3::new(-s, 0.0, -c),
            sideslip_rad: 0.0,
        }
    }

    /// Checks the state for values the models cannot use.
    pub fn validate(&self) -> Result<(), SourceError> {
        let checks: [(&'static str, f64, bool, &'static str); 7] = [
            (
                "thrust_n",
                self.thrust_n,
                self.thrust_n >= 0.0,
                "thrust >= 0 N",
            ),
            (
                "advance_ratio",
                self.advance_ratio,
                (0.0..0.6).contains(&self.advance_ratio),
                "advance ratio in [0, 0.6)",
            ),
            (
                "tpp_angle_of_attack_rad",
                self.tpp_angle_of_attack_rad,
                self.tpp_angle_of_attack_rad.abs() < 1.2,
                "|alpha_TPP| < 1.2 rad",
            ),
            (
                "inflow_ratio",
                self.inflow_ratio,
                self.inflow_ratio.abs() < 1.0,
                "|inflow ratio| < 1",
            ),
            (
                "density_kg_m3",
                self.density_kg_m3,
                self.density_kg_m3 > 0.0,
                "density > 0",
            ),
            (
                "speed_of_sound_m_s",
                self.speed_of_sound_m_s,
                self.speed_of_sound_m_s > 0.0,
                "speed of sound > 0",
            ),
            (
                "tpp_normal_body",
                self.tpp_normal_body.norm(),
                self.tpp_normal_body.norm() > 1e-9,
                "a non-zero TPP normal",
            ),
        ];
        for (name, value, ok, expected) in checks {
            if !value.is_finite() || !ok {
                return Err(SourceError::InvalidParameter {
                    name,
                    value,
                    expected,
                });
            }
        }
        for (name, v) in [
            ("tpp_pitch_rate_rad_s", self.tpp_pitch_rate_rad_s),
            ("tpp_roll_rate_rad_s", self.tpp_roll_rate_rad_s),
            ("sideslip_rad", self.sideslip_rad),
        ] {
            if !v.is_finite() {
                return Err(SourceError::InvalidParameter {
                    name,
                    value: v,
                    expected: "a finite value",
                });
            }
        }
        Ok(())
    }

    /// Hub velocity relative to the air in H, m/s:
    /// `V (cos α e_fwd − sin α n)` with `e_fwd` the in-plane flight direction.
    pub fn air_velocity_body_m_s(&self, rotor: &RotorGeometry) -> Vector3<f64> {
        let n = self.tpp_normal_body.normalize();
        let speed = self.advance_ratio * rotor.tip_speed_m_s()
            / self.tpp_angle_of_attack_rad.cos().max(1e-6);
        let fwd0 = in_plane_unit(&Vector3::x(), &n);
        let side0 = n.cross(&fwd0) * -1.0; // towards +H2 when n ≈ -H3
        let (sb, cb) = self.sideslip_rad.sin_cos();
        let fwd = fwd0 * cb + side0 * sb;
        let (sa, ca) = self.tpp_angle_of_attack_rad.sin_cos();
        (fwd * ca - n * sa) * speed
    }

    /// Thrust coefficient `C_T` of this state on `rotor`.
    pub fn thrust_coefficient(&self, rotor: &RotorGeometry) -> f64 {
        rotor.thrust_coefficient(self.thrust_n, self.density_kg_m3)
    }

    /// Free-stream component through the disk, `μ_z = μ tan α_TPP` (positive up through the
    /// disk), as in Greenwood et al. Eq. (1).
    pub fn free_stream_normal_ratio(&self) -> f64 {
        self.advance_ratio * self.tpp_angle_of_attack_rad.tan()
    }

    /// Induced inflow ratio `λ_i = λ + μ tan α_TPP` implied by the total inflow.
    pub fn induced_inflow_ratio(&self) -> f64 {
        self.inflow_ratio + self.free_stream_normal_ratio()
    }
}

/// Unit vector along the projection of `v` on the plane normal to unit `n` (falls back to
/// any in-plane direction when `v` is along `n`).
fn in_plane_unit(v: &Vector3<f64>, n: &Vector3<f64>) -> Vector3<f64> {
    let p = v - n * v.dot(n);
    if p.norm() > 1e-9 {
        p.normalize()
    } else {
        let alt = if n.x.abs() < 0.9 {
            Vector3::x()
        } else {
            Vector3::y()
        };
        (alt - n * alt.dot(n)).normalize()
    }
}

/// Total inflow ratio `λ` (positive down through the TPP) from Glauert's momentum theory,
/// a **source-side helper** for when no trim is at hand:
/// `λ = λ_i − μ tan α`, `λ_i = C_T / (2 sqrt(μ² + λ²))` (Leishman 2006, Eq. 2.123, with
/// α positive for air from below, so the free-stream term changes sign), solved by
/// fixed-point iteration with under-relaxation. In hover and descent through the vortex-ring
/// region the momentum result is not physical; the iteration still returns a finite value.
pub fn glauert_inflow_ratio(
    thrust_coefficient: f64,
    advance_ratio: f64,
    alpha_tpp_rad: f64,
) -> f64 {
    let mu = advance_ratio.max(0.0);
    let ct = thrust_coefficient.max(0.0);
    let mu_z = mu * alpha_tpp_rad.tan();
    let mut lambda = (ct / 2.0).sqrt().max(1e-6) - mu_z;
    for _ in 0..200 {
        let li = ct / (2.0 * (mu * mu + lambda * lambda).sqrt().max(1e-9));
        let next = li - mu_z;
        let new = 0.5 * lambda + 0.5 * next;
        if (new - lambda).abs() < 1e-12 {
            lambda = new;
            break;
        }
        lambda = new;
    }
    lambda
}

/// Angle of the mean rotor wake below the tip-path plane, `ε_w = atan2(λ, μ)`, rad: the
/// tip vortices leave the disk along it, so `tan ε_w = λ/μ` is the mean height of a tip
/// vortex below the TPP per rotor radius it has travelled downstream: the mean part of
/// the blade-vortex miss distance of Beddoes' prescribed wake (Greenwood, Schmitz &
/// Sickenberger, Appendix Eq. 5: `z = φ (μ_z − λ_0 − …)`, the vortex at wake age `φ` having
/// moved `μ_x φ` downstream). It is the complement of the wake skew angle
/// `χ = atan(μ/λ)` (Leishman 2006, Sec. 3.6; Greenwood et al. Eq. 4): `ε_w = π/2 − χ` for
/// `λ ≥ 0`. `λ` is Glauert's total inflow ([`glauert_inflow_ratio`], positive down through
/// the TPP), so `ε_w` is `π/2` in hover, small and positive in level forward flight
/// (`≈ C_T/(2μ²)` at `α = 0`), near 0 where the wake stays in the disk plane (the BVI
/// condition of a shallow descent) and negative when the wake is blown up through it.
/// Arguments as for [`glauert_inflow_ratio`].
pub fn tpp_wake_angle_rad(thrust_coefficient: f64, advance_ratio: f64, alpha_tpp_rad: f64) -> f64 {
    let lambda = glauert_inflow_ratio(thrust_coefficient, advance_ratio, alpha_tpp_rad);
    lambda.atan2(advance_ratio.max(0.0))
}

/// Coning angle `β_0` from the flap hinge moment balance, rad (Coffen & George 1990,
/// Appendix B): `β_0 = (2/3) γ (C_T/σ)/a − (3/2) g R / (Ω R)²`. For the hingeless EC135
/// rotor this is an equivalent-hinge estimate.
pub fn coning_angle_rad(rotor: &RotorGeometry, thrust_coefficient: f64) -> f64 {
    let ct_sigma = thrust_coefficient / rotor.solidity();
    2.0 / 3.0 * rotor.lock_number * ct_sigma / rotor.lift_curve_slope_per_rad
        - 1.5 * STANDARD_GRAVITY_M_S2 * rotor.radius_m / rotor.tip_speed_m_s().powi(2)
}

/// The rotor frame A of one rotor at one instant, and the hub's air velocity in it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RotorFrame {
    /// Columns: the A axes (x aft, y advancing side, z thrust) expressed in H. Improper
    /// (determinant −1) for a clockwise rotor.
    pub a_to_body: Matrix3<f64>,
    /// Hub velocity relative to the air in A, m/s.
    pub hub_velocity_a_m_s: Vector3<f64>,
}

impl RotorFrame {
    /// The frame of a rotor with thrust normal `normal_body` moving through the air at
    /// `air_velocity_body` (both in H). `x` is aft along the in-plane free stream (the
    /// projection of `fallback_forward_body` when the in-plane speed is zero).
    pub fn new(
        normal_body: &Vector3<f64>,
        air_velocity_body: &Vector3<f64>,
        counter_clockwise: bool,
        fallback_forward_body: &Vector3<f64>,
    ) -> RotorFrame {
        let n = normal_body.normalize();
        let v_perp = air_velocity_body - n * air_velocity_body.dot(&n);
        let x_aft = if v_perp.norm() > 1e-6 {
            -v_perp.normalize()
        } else {
            -in_plane_unit(fallback_forward_body, &n)
        };
        let mut y = n.cross(&x_aft);
        if !counter_clockwise {
            y = -y;
        }
        let a_to_body = Matrix3::from_columns(&[x_aft, y, n]);
        let hub_velocity_a_m_s = a_to_body.transpose() * air_velocity_body;
        RotorFrame {
            a_to_body,
            hub_velocity_a_m_s,
        }
    }

    /// A vector given in H expressed in A.
    pub fn body_to_a(&self, v_body: &Vector3<f64>) -> Vector3<f64> {
        self.a_to_body.transpose() * v_body
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn glauert_limits() {
        // Hover: λ = sqrt(C_T/2) (Leishman 2006, Eq. 2.15).
        let l = glauert_inflow_ratio(0.006, 0.0, 0.0);
        assert!((l - (0.003f64).sqrt()).abs() < 1e-9);
        // High speed, α = 0: λ_i → C_T/(2μ).
        let l = glauert_inflow_ratio(0.006, 0.3, 0.0);
        let li = 0.006 / (2.0 * (0.09 + l * l).sqrt());
        assert!((l - li).abs() < 1e-10 && (l - 0.01).abs() < 2e-4);
    }

    #[test]
    fn wake_angle_limits() {
        // Hover: the wake goes straight down.
        let hover = tpp_wake_angle_rad(0.006, 0.0, 0.0);
        assert!((hover - std::f64::consts::FRAC_PI_2).abs() < 1e-12);
        // Level flight at high speed, α = 0: tan ε = λ/μ with λ → C_T/(2μ), so
        // ε ≈ C_T/(2μ²) = 0.006/0.18 = 0.0333 rad (2 % from the exact momentum root).
        let level = tpp_wake_angle_rad(0.006, 0.3, 0.0);
        assert!((level - 0.006 / 0.18).abs() < 0.02 * 0.0333);
        // The descent in which the free stream through the disk cancels the induced
        // inflow: μ tan α = λ_i, so λ = 0 and ε = 0. With μ = 0.2, C_T = 0.006, λ = 0
        // requires λ_i = C_T/(2μ) = 0.015, tan α = 0.075.
        let bvi = tpp_wake_angle_rad(0.006, 0.2, 0.075f64.atan());
        assert!(bvi.abs() < 1e-6, "{bvi}");
        // A steeper descent blows the wake up through the disk.
        assert!(tpp_wake_angle_rad(0.006, 0.2, 0.15f64.atan()) < 0.0);
    }

    #[test]
    fn frame_axes_for_both_rotation_senses() {
        let n = Vector3::new(0.0, 0.0, -1.0);
        let v = Vector3::new(60.0, 0.0, 0.0);
        let ccw = RotorFrame::new(&n, &v, true, &Vector3::x());
        assert!((ccw.a_to_body.column(0) - Vector3::new(-1.0, 0.0, 0.0)).norm() < 1e-12);
        assert!((ccw.a_to_body.column(1) - Vector3::new(0.0, 1.0, 0.0)).norm() < 1e-12);
        assert!((ccw.hub_velocity_a_m_s - Vector3::new(-60.0, 0.0, 0.0)).norm() < 1e-12);
        let cw = RotorFrame::new(&n, &v, false, &Vector3::x());
        assert!((cw.a_to_body.column(1) - Vector3::new(0.0, -1.0, 0.0)).norm() < 1e-12);
        assert!((cw.a_to_body.determinant() + 1.0).abs() < 1e-12);
    }

    #[test]
    fn air_velocity_reproduces_keys() {
        let rotor = RotorGeometry::main_rotor(&Helicopter::ec135_like());
        let s = RotorOperatingState::with_glauert_inflow(
            &rotor, 26000.0, 60.0, 0.1, 0.05, 1.225, 340.0,
        );
        let v = s.air_velocity_body_m_s(&rotor);
        let n = s.tpp_normal_body.normalize();
        assert!((v.norm() - 60.0).abs() < 1e-9);
        // α_TPP = -asin(n·V/|V|) (DESIGN.md).
        assert!((-(n.dot(&v) / v.norm()).asin() - 0.1).abs() < 1e-12);
    }
}
