//! FRAME-D: the dynamic extension of the Beddoes wake for manoeuvring flight (Greenwood,
//! Schmitz & Sickenberger, Appendix Eqs. 1 and 13).
//!
//! Each tip-vortex element is convected from its release by the time-varying free stream,
//! the rotation of the tip-path plane and the induced inflow, integrated over its age with
//! the operating state that held at each past instant:
//!
//! `∂x_v/∂ψ = ω × x_v + μ(ψ) − [(1−D) λ_1 e^{−λ_1 φ} x_0, (1−D) λ_1 e^{−λ_1 φ} y_0, λ_i(x_v, ψ)]`
//! (Eq. 13, with `λ_i` from Eq. 9 and `(x_0, y_0)` the release point of Eq. 10).
//!
//! The rotation term is the velocity of air at rest seen from the rotating TPP,
//! `−Ω_TPP × x` (Greenwood et al. write `ω × x` with `ω` the rotation of the medium relative to
//! the TPP); only its component normal to the TPP is kept (Eq. 1), from the TPP pitch and roll
//! rates. Departures: the in-plane free stream keeps the current direction (`μ_y = 0`), the
//! in-plane rotation terms and yaw are neglected, and the wake seen during one revolution is
//! the one existing at the emission instant (it changes on the manoeuvre's time scale, seconds,
//! not within a revolution, 0.15 s). The integration is explicit midpoint in age, with the state
//! of each step taken at the step's mid time. For a constant state the result tends to the
//! closed form of [`super::beddoes_wake::steady_vortex_position_r`] (tested).

use super::SourceError;
use super::beddoes_wake::{WakeDrivers, WakeParameters, steady_vortex_position_r};
use super::rotor::{RotorGeometry, RotorOperatingState};
use nalgebra::{Matrix3, Vector3};
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// One sample of an operating-state history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct StateSample {
    /// Time, s.
    pub time_s: f64,
    /// The state at that time.
    pub state: RotorOperatingState,
}

/// A time history of operating states (strictly increasing times), linearly interpolated and
/// held constant outside its span.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct StateHistory {
    samples: Vec<StateSample>,
}

impl StateHistory {
    /// A history from samples; errors if empty, not strictly increasing or a state is invalid.
    pub fn new(samples: Vec<StateSample>) -> Result<StateHistory, SourceError> {
        if samples.is_empty() {
            return Err(SourceError::BadHistory {
                reason: "no samples",
            });
        }
        for w in samples.windows(2) {
            if w[1].time_s.partial_cmp(&w[0].time_s) != Some(std::cmp::Ordering::Greater) {
                return Err(SourceError::BadHistory {
                    reason: "times not strictly increasing",
                });
            }
        }
        for s in &samples {
            if !s.time_s.is_finite() {
                return Err(SourceError::BadHistory {
                    reason: "non-finite time",
                });
            }
            s.state.validate()?;
        }
        Ok(StateHistory { samples })
    }

    /// A history holding one state forever (steady flight).
    pub fn steady(state: RotorOperatingState) -> Result<StateHistory, SourceError> {
        StateHistory::new(vec![StateSample { time_s: 0.0, state }])
    }

    /// The samples.
    pub fn samples(&self) -> &[StateSample] {
        &self.samples
    }

    /// The state at `time_s` (linear interpolation of every field; the TPP normal is
    /// interpolated and renormalised).
    pub fn state_at(&self, time_s: f64) -> RotorOperatingState {
        let s = &self.samples;
        if time_s <= s[0].time_s || s.len() == 1 {
            return s[0].state;
        }
        if time_s >= s[s.len() - 1].time_s {
            return s[s.len() - 1].state;
        }
        let i = s.partition_point(|x| x.time_s <= time_s) - 1;
        let (a, b) = (&s[i], &s[i + 1]);
        let f = (time_s - a.time_s) / (b.time_s - a.time_s);
        let l = |x: f64, y: f64| x + (y - x) * f;
        let (p, q) = (&a.state, &b.state);
        RotorOperatingState {
            thrust_n: l(p.thrust_n, q.thrust_n),
            advance_ratio: l(p.advance_ratio, q.advance_ratio),
            tpp_angle_of_attack_rad: l(p.tpp_angle_of_attack_rad, q.tpp_angle_of_attack_rad),
            inflow_ratio: l(p.inflow_ratio, q.inflow_ratio),
            density_kg_m3: l(p.density_kg_m3, q.density_kg_m3),
            speed_of_sound_m_s: l(p.speed_of_sound_m_s, q.speed_of_sound_m_s),
            tpp_pitch_rate_rad_s: l(p.tpp_pitch_rate_rad_s, q.tpp_pitch_rate_rad_s),
            tpp_roll_rate_rad_s: l(p.tpp_roll_rate_rad_s, q.tpp_roll_rate_rad_s),
            tpp_normal_body: (p.tpp_normal_body.normalize() * (1.0 - f)
                + q.tpp_normal_body.normalize() * f)
                .normalize(),
            sideslip_rad: l(p.sideslip_rad, q.sideslip_rad),
        }
    }
}

/// Position at `time_s` (units of R, frame A of that instant, z relative to the TPP) of the
/// tip-vortex element released at azimuth `psi_v_rad` that has age `age_rad` then, integrated
/// with Eq. (13) over the history in `steps` midpoint steps. `a_to_body` maps frame A to H (for
/// the rotation term).
#[allow(clippy::too_many_arguments)]
pub fn dynamic_vortex_position_r(
    rotor: &RotorGeometry,
    history: &StateHistory,
    params: &WakeParameters,
    a_to_body: &Matrix3<f64>,
    time_s: f64,
    psi_v_rad: f64,
    age_rad: f64,
    steps: usize,
) -> Vector3<f64> {
    let omega = rotor.rotor_speed_rad_s;
    let h = age_rad / steps.max(1) as f64;
    // Most recent step first.
    let drivers: Vec<WakeDrivers> = (0..steps)
        .map(|q| {
            let t = time_s - (q as f64 + 0.5) * h / omega;
            WakeDrivers::of_state(rotor, &history.state_at(t))
        })
        .collect();
    integrate_element(params, a_to_body, psi_v_rad, h, &drivers)
}

/// Integrates one element over `recent_first.len()` steps of size `h` (drivers at the step
/// mid times, the most recent first, so the element's first step uses the last one).
fn integrate_element(
    params: &WakeParameters,
    a_to_body: &Matrix3<f64>,
    psi_v_rad: f64,
    h: f64,
    recent_first: &[WakeDrivers],
) -> Vector3<f64> {
    let (s, c) = psi_v_rad.sin_cos();
    let rr = params.release_radius_fraction;
    let x0 = Vector3::new(rr * c, rr * s, 0.0);
    let mut x = x0;
    let n_a = a_to_body.column(2).into_owned();
    for (j, w) in recent_first.iter().rev().enumerate() {
        let mid_age = (j as f64 + 0.5) * h;
        let lam1 = w.contraction_rate();
        let contraction = (1.0 - params.contraction_d) * lam1 * (-lam1 * mid_age).exp();
        let inplane_rate = Vector3::new(w.mu_x - contraction * x0.x, -contraction * x0.y, 0.0);
        let x_mid = x + inplane_rate * (0.5 * h);
        // Velocity of air at rest relative to the rotating TPP, normal component (per rad).
        let x_body = a_to_body * x_mid;
        let rot_up = -(w.tpp_rate_body_per_rad.cross(&x_body)).dot(&n_a);
        let z_rate = rot_up + w.mu_z - w.induced_inflow(params, x_mid.x, x_mid.y);
        x += Vector3::new(inplane_rate.x, inplane_rate.y, z_rate) * h;
    }
    x
}

/// The per-step quantities of [`integrate_element`] that do not depend on the element:
/// for driver `q` (the `q`-th most recent age step) the Drees coefficients of
/// [`WakeDrivers::induced_inflow`] with the wake skew evaluated once, and the contraction
/// term `(1−D) λ_1 e^{−λ_1 φ_j}` at every step mid-age `φ_j = (j + ½) h` it can be used at.
/// [`DriverSteps::integrate_all`] performs the same operations in the same order as
/// [`integrate_element`] (identical results, tested); it only avoids re-evaluating the
/// `atan2` and the exponential for every element.
struct DriverSteps<'a> {
    drivers: &'a [WakeDrivers],
    /// `(p_x κ_x, p_y κ_y)` per driver.
    inflow: Vec<(f64, f64)>,
    /// `contraction[q][j]`, defined for `q + j < drivers.len()`.
    contraction: Vec<Vec<f64>>,
    h: f64,
}

impl<'a> DriverSteps<'a> {
    fn new(params: &WakeParameters, drivers: &'a [WakeDrivers], h: f64) -> DriverSteps<'a> {
        let n = drivers.len();
        let inflow = drivers
            .iter()
            .map(|w| {
                (
                    params.longitudinal_scale * w.kappa_x(params),
                    params.lateral_scale * w.kappa_y(),
                )
            })
            .collect();
        let contraction = drivers
            .iter()
            .enumerate()
            .map(|(q, w)| {
                let lam1 = w.contraction_rate();
                (0..n - q)
                    .map(|j| {
                        let mid_age = (j as f64 + 0.5) * h;
                        (1.0 - params.contraction_d) * lam1 * (-lam1 * mid_age).exp()
                    })
                    .collect()
            })
            .collect();
        DriverSteps {
            drivers,
            inflow,
            contraction,
            h,
        }
    }

    /// `integrate_element(params, a_to_body, ψ, h, &drivers[..m])` for every release
    /// azimuth `ψ` of `psi_v_rad` (the elements are independent; stepping them together
    /// hides the latency of each one's dependency chain).
    fn integrate_all(
        &self,
        params: &WakeParameters,
        a_to_body: &Matrix3<f64>,
        psi_v_rad: &[f64],
        m: usize,
    ) -> Vec<Vector3<f64>> {
        let h = self.h;
        let rr = params.release_radius_fraction;
        let x0: Vec<Vector3<f64>> = psi_v_rad
            .iter()
            .map(|p| {
                let (s, c) = p.sin_cos();
                Vector3::new(rr * c, rr * s, 0.0)
            })
            .collect();
        let mut x = x0.clone();
        let n_a = a_to_body.column(2).into_owned();
        for j in 0..m {
            let q = m - 1 - j;
            let w = &self.drivers[q];
            let contraction = self.contraction[q][j];
            let (lx, ly) = self.inflow[q];
            for (x, x0) in x.iter_mut().zip(&x0) {
                let inplane_rate =
                    Vector3::new(w.mu_x - contraction * x0.x, -contraction * x0.y, 0.0);
                let x_mid = *x + inplane_rate * (0.5 * h);
                let x_body = a_to_body * x_mid;
                let rot_up = -(w.tpp_rate_body_per_rad.cross(&x_body)).dot(&n_a);
                let induced = w.lambda_0
                    * (params.mean_inflow_scale
                        + lx * (x_mid.x - x_mid.y.abs().powi(3))
                        + ly * x_mid.y);
                let z_rate = rot_up + w.mu_z - induced;
                *x += Vector3::new(inplane_rate.x, inplane_rate.y, z_rate) * h;
            }
        }
        x
    }
}

/// Tip-vortex positions at one instant on a grid of release azimuths and ages, for every
/// shedding blade (the wake of identical blades is one function of `(ψ_v, φ)`).
#[derive(Debug, Clone, PartialEq)]
pub struct WakeGrid {
    /// Release azimuths `ψ_v,a = 2πa/N_v`.
    pub release_samples: usize,
    /// Age step `Δφ`, rad; ages are `m Δφ`, `m = 0..=ages`.
    pub age_step_rad: f64,
    /// Number of age steps.
    pub ages: usize,
    /// `position_r[a][m]`, units of R, frame A, z relative to the TPP.
    pub position_r: Vec<Vec<Vector3<f64>>>,
}

impl WakeGrid {
    /// The steady (quasi-steady) wake of one state, closed form.
    pub fn steady(
        params: &WakeParameters,
        drivers: &WakeDrivers,
        release_samples: usize,
        age_step_rad: f64,
        ages: usize,
    ) -> WakeGrid {
        let position_r = (0..release_samples)
            .map(|a| {
                let psi = TAU * a as f64 / release_samples as f64;
                (0..=ages)
                    .map(|m| {
                        steady_vortex_position_r(params, drivers, psi, m as f64 * age_step_rad)
                    })
                    .collect()
            })
            .collect();
        WakeGrid {
            release_samples,
            age_step_rad,
            ages,
            position_r,
        }
    }

    /// The FRAME-D wake at `time_s`: every element integrated over its own history (Eq. 13),
    /// one midpoint step per age step.
    #[allow(clippy::too_many_arguments)]
    pub fn dynamic(
        rotor: &RotorGeometry,
        history: &StateHistory,
        params: &WakeParameters,
        a_to_body: &Matrix3<f64>,
        time_s: f64,
        release_samples: usize,
        age_step_rad: f64,
        ages: usize,
    ) -> WakeGrid {
        let omega = rotor.rotor_speed_rad_s;
        // Drivers at the mid times of the age steps going back from now: q = 0 is the most
        // recent step. An element of age m uses q = m-1 (its first step) .. 0 (its last).
        let drivers: Vec<WakeDrivers> = (0..ages)
            .map(|q| {
                let t = time_s - (q as f64 + 0.5) * age_step_rad / omega;
                WakeDrivers::of_state(rotor, &history.state_at(t))
            })
            .collect();
        let steps = DriverSteps::new(params, &drivers, age_step_rad);
        let psi: Vec<f64> = (0..release_samples)
            .map(|a| TAU * a as f64 / release_samples as f64)
            .collect();
        let mut position_r = vec![Vec::with_capacity(ages + 1); release_samples];
        for m in 0..=ages {
            for (row, x) in position_r
                .iter_mut()
                .zip(steps.integrate_all(params, a_to_body, &psi, m))
            {
                row.push(x);
            }
        }
        WakeGrid {
            release_samples,
            age_step_rad,
            ages,
            position_r,
        }
    }

    /// [`WakeGrid::position_r`] at the release azimuths `2πa/samples`, `a < samples`, for
    /// every age index `m ≤ ages`, times `scale` (e.g. the radius, for metres), age-major:
    /// `[m][a]`. The same arithmetic as `position_r` (identical values), with the azimuth
    /// interpolation set up once per azimuth.
    pub fn positions_on_grid_m(&self, samples: usize, scale: f64) -> Vec<Vec<Vector3<f64>>> {
        let n = self.release_samples;
        let mut out = vec![vec![Vector3::zeros(); samples]; self.ages + 1];
        for a in 0..samples {
            let psi_v_rad = TAU * a as f64 / samples as f64;
            let u = psi_v_rad.rem_euclid(TAU) / TAU * n as f64;
            let i = u.floor() as isize;
            let t = u - i as f64;
            let rows = [i - 1, i, i + 1, i + 2]
                .map(|k| &self.position_r[k.rem_euclid(n as isize) as usize]);
            let t2 = t * t;
            let t3 = t2 * t;
            for (m, column) in out.iter_mut().enumerate() {
                let (p0, p1, p2, p3) = (rows[0][m], rows[1][m], rows[2][m], rows[3][m]);
                let p = (p1 * 2.0
                    + (p2 - p0) * t
                    + (p0 * 2.0 - p1 * 5.0 + p2 * 4.0 - p3) * t2
                    + (p1 * 3.0 - p0 - p2 * 3.0 + p3) * t3)
                    * 0.5;
                column[a] = p * scale;
            }
        }
        out
    }

    /// Position of the element released at `psi_v_rad` with age index `m`, periodic
    /// Catmull-Rom interpolation in the release azimuth.
    pub fn position_r(&self, psi_v_rad: f64, m: usize) -> Vector3<f64> {
        let n = self.release_samples;
        let u = psi_v_rad.rem_euclid(TAU) / TAU * n as f64;
        let i = u.floor() as isize;
        let t = u - i as f64;
        let p = |k: isize| self.position_r[k.rem_euclid(n as isize) as usize][m];
        let (p0, p1, p2, p3) = (p(i - 1), p(i), p(i + 1), p(i + 2));
        let t2 = t * t;
        let t3 = t2 * t;
        (p1 * 2.0
            + (p2 - p0) * t
            + (p0 * 2.0 - p1 * 5.0 + p2 * 4.0 - p3) * t2
            + (p1 * 3.0 - p0 - p2 * 3.0 + p3) * t3)
            * 0.5
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::domain::helicopter::Helicopter;

    /// A pitch-up history: pitch rate ramping to 20 deg/s with a 10 % thrust rise.
    fn pitch_up(rotor: &RotorGeometry) -> StateHistory {
        let base =
            RotorOperatingState::with_glauert_inflow(rotor, 26000.0, 50.0, 0.02, 0.0, 1.225, 340.0);
        StateHistory::new(
            (0..=30)
                .map(|k| {
                    let t = -2.0 + 0.07 * k as f64;
                    let mut s = base;
                    s.tpp_pitch_rate_rad_s = (20f64.to_radians() * (1.0 + t)).max(0.0);
                    s.tpp_roll_rate_rad_s = -0.3 * s.tpp_pitch_rate_rad_s;
                    s.thrust_n *= 1.0 + 0.1 * (1.0 + t).max(0.0);
                    StateSample {
                        time_s: t,
                        state: s,
                    }
                })
                .collect(),
        )
        .unwrap()
    }

    #[test]
    fn tabulated_dynamic_grid_equals_the_element_integration() {
        // The grid's per-driver tables must not change a single bit against integrating
        // each element on its own (integrate_element, the transcription of Eq. 13).
        let rotor = RotorGeometry::main_rotor(&Helicopter::ec135_like());
        let hist = pitch_up(&rotor);
        let p = WakeParameters::default();
        let a_to_body = *nalgebra::Rotation3::from_euler_angles(0.05, -0.1, 0.0).matrix();
        let (time, release, step, ages) = (0.1, 16, TAU / 32.0, 48);
        let grid = WakeGrid::dynamic(&rotor, &hist, &p, &a_to_body, time, release, step, ages);
        let omega = rotor.rotor_speed_rad_s;
        let drivers: Vec<WakeDrivers> = (0..ages)
            .map(|q| {
                let t = time - (q as f64 + 0.5) * step / omega;
                WakeDrivers::of_state(&rotor, &hist.state_at(t))
            })
            .collect();
        for a in 0..release {
            let psi = TAU * a as f64 / release as f64;
            for m in 0..=ages {
                let x = integrate_element(&p, &a_to_body, psi, step, &drivers[..m]);
                assert_eq!(grid.position_r[a][m], x, "a {a} m {m}");
            }
        }
        // The rotation and the thrust change moved the old elements.
        let steady = integrate_element(&p, &a_to_body, 0.0, step, &vec![drivers[0]; ages]);
        assert!((grid.position_r[0][ages] - steady).norm() > 1e-3);
    }

    #[test]
    fn grid_positions_equal_position_r() {
        let rotor = RotorGeometry::main_rotor(&Helicopter::ec135_like());
        let hist = pitch_up(&rotor);
        let p = WakeParameters::default();
        let grid = WakeGrid::dynamic(&rotor, &hist, &p, &Matrix3::identity(), 0.0, 16, 0.2, 20);
        let fine = grid.positions_on_grid_m(64, 5.1);
        for (m, row) in fine.iter().enumerate() {
            for (a, x) in row.iter().enumerate() {
                let psi = TAU * a as f64 / 64.0;
                assert_eq!(*x, grid.position_r(psi, m) * 5.1);
            }
        }
    }

    #[test]
    fn constant_history_reproduces_the_closed_form() {
        let rotor = RotorGeometry::main_rotor(&Helicopter::ec135_like());
        let state = RotorOperatingState::with_glauert_inflow(
            &rotor, 26000.0, 40.0, 0.05, 0.0, 1.225, 340.0,
        );
        let hist = StateHistory::steady(state).unwrap();
        let p = WakeParameters::default();
        let w = WakeDrivers::of_state(&rotor, &state);
        for &(psi, age) in &[(2.0, 3.0), (0.5, 6.0)] {
            let dynamic = dynamic_vortex_position_r(
                &rotor,
                &hist,
                &p,
                &Matrix3::identity(),
                10.0,
                psi,
                age,
                2000,
            );
            let exact = steady_vortex_position_r(&p, &w, psi, age);
            assert!((dynamic - exact).norm() < 1e-5, "{dynamic} vs {exact}");
        }
    }

    #[test]
    fn history_interpolates_and_rejects_bad_times() {
        let rotor = RotorGeometry::main_rotor(&Helicopter::ec135_like());
        let a =
            RotorOperatingState::with_glauert_inflow(&rotor, 26000.0, 40.0, 0.0, 0.0, 1.225, 340.0);
        let mut b = a;
        b.thrust_n = 30000.0;
        let h = StateHistory::new(vec![
            StateSample {
                time_s: 0.0,
                state: a,
            },
            StateSample {
                time_s: 2.0,
                state: b,
            },
        ])
        .unwrap();
        assert!((h.state_at(0.5).thrust_n - 27000.0).abs() < 1e-9);
        assert_eq!(h.state_at(5.0).thrust_n, 30000.0);
        assert!(
            StateHistory::new(vec![
                StateSample {
                    time_s: 1.0,
                    state: a
                },
                StateSample {
                    time_s: 1.0,
                    state: b
                },
            ])
            .is_err()
        );
    }
}
