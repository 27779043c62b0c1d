//! Flyover kinematics: the rotor-hub path of one virtual flyover, from its speed, path
//! angle, acceleration and manoeuvre, integrated on a fine time grid; attitude from the
//! quasi-steady trim (thrust direction, fuselage shaft tilt, zero sideslip).
//!
//! The path is defined around the instant `t_c` when the helicopter passes abeam the array
//! centre: ground speed `V(t) = V_c + a (t − t_c)` along the heading (clamped to
//! [`MIN_SPEED_M_S`, `MAX_SPEED_M_S`]), vertical speed `V tan γ`, plus the velocity change of
//! a manoeuvre. Manoeuvres are acceleration pulses `A sin²(π s)`, `s = (t − t_0)/T`:
//! - a **pitch-up** (flare) decelerates along the track and accelerates upwards
//!   (`a_along = −A sin²`, `a_up = +A/2 sin²`): the thrust tilts aft and the TPP pitches up
//!   at a rate set by `T` — fast pitch-ups are what the transient wake reacts to;
//! - a **roll** is a lateral acceleration doublet `A sin(2π s)` (roll one way then back):
//!   an S-turn with bank angle ≈ atan(a_lat / g).

use hemiprint::constants::STANDARD_GRAVITY_M_S2;
use hemiprint::domain::{Atmosphere, Helicopter, Wind};
use hemiprint::flight::{FlightState, fuselage_attitude, trim};
use hemiprint::geometry::{Attitude, heading_unit_vector};
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Lowest ground speed of a path, m/s (below it the trim leaves the seed's key range).
pub const MIN_SPEED_M_S: f64 = 15.0;
/// Highest ground speed of a path, m/s.
pub const MAX_SPEED_M_S: f64 = 85.0;
/// Integration step, s.
pub const STEP_S: f64 = 0.01;

/// A manoeuvre superimposed on the base path.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case", deny_unknown_fields)]
pub enum Manoeuvre {
    /// Flare: deceleration and climb pulse of peak `peak_g` over `duration_s`.
    PitchUp {
        /// Peak acceleration, g.
        peak_g: f64,
        /// Duration, s.
        duration_s: f64,
        /// Start relative to the centre passage, s.
        start_s: f64,
    },
    /// Lateral doublet of peak `peak_g` over `duration_s`.
    Roll {
        /// Peak lateral acceleration, g.
        peak_g: f64,
        /// Duration, s.
        duration_s: f64,
        /// Start relative to the centre passage, s.
        start_s: f64,
    },
}

/// The kinematic definition of one flyover.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct PathSpec {
    /// Ground speed abeam the array centre, m/s.
    pub speed_m_s: f64,
    /// Ground flight-path angle, degrees (negative = descent).
    pub path_angle_deg: f64,
    /// Along-track acceleration, g (negative = deceleration).
    pub acceleration_g: f64,
    /// Height of the hub abeam the array centre, m.
    pub height_m: f64,
    /// Heading (track), degrees clockwise from north.
    pub heading_deg: f64,
    /// Lateral offset of the track from the array centre, m (positive to the right).
    pub lateral_offset_m: f64,
    /// Along-track half length of the recorded path, m.
    pub half_length_m: f64,
    /// Optional manoeuvre.
    pub manoeuvre: Option<Manoeuvre>,
}

/// A sampled hub path: ground-frame states with trim attitudes.
#[derive(Debug, Clone)]
pub struct HubPath {
    /// States on the fine grid ([`STEP_S`]), times from 0.
    pub states: Vec<FlightState>,
    /// Time of the centre passage, s.
    pub centre_s: f64,
}

fn pulse(t: f64, start: f64, duration: f64) -> f64 {
    if duration <= 0.0 || t < start || t > start + duration {
        return 0.0;
    }
    let s = (t - start) / duration;
    (std::f64::consts::PI * s).sin().powi(2)
}

fn doublet(t: f64, start: f64, duration: f64) -> f64 {
    if duration <= 0.0 || t < start || t > start + duration {
        return 0.0;
    }
    let s = (t - start) / duration;
    (std::f64::consts::TAU * s).sin()
}

/// Manoeuvre acceleration (along, lateral, up) in m/s² at time `t` relative to the centre.
fn manoeuvre_acceleration(m: &Option<Manoeuvre>, t_rel: f64) -> [f64; 3] {
    let g = STANDARD_GRAVITY_M_S2;
    match m {
        None => [0.0; 3],
        Some(Manoeuvre::PitchUp {
            peak_g,
            duration_s,
            start_s,
        }) => {
            let p = pulse(t_rel, *start_s, *duration_s) * peak_g * g;
            [-p, 0.0, 0.5 * p]
        }
        Some(Manoeuvre::Roll {
            peak_g,
            duration_s,
            start_s,
        }) => [0.0, doublet(t_rel, *start_s, *duration_s) * peak_g * g, 0.0],
    }
}

/// Integrates the path of `spec` and trims every state for its attitude.
///
/// The heading is that of the air-relative velocity (the helicopter crabs into a
/// crosswind, zero sideslip) unless `nose_on_track` is set: then the nose is held on the
/// ground track and the air comes from the side (the `sideslip` truth effect). The nose is
/// then turned by `yaw_offset_rad` more (clockwise seen from above; the `sideslip-scatter`
/// truth effect: the pilot's own sideslip; 0 for none). The fuselage is pitched by
/// `pitch_offset_rad` more (nose up; the `cg-pitch-scatter-deg` truth effect: a
/// centre-of-gravity offset at the same rotor state; 0 for none).
#[allow(clippy::too_many_arguments)]
pub fn hub_path(
    spec: &PathSpec,
    helicopter: &Helicopter,
    mass_kg: f64,
    atmosphere: &Atmosphere,
    wind: &Wind,
    shaft_tilt_rad: f64,
    nose_on_track: bool,
    yaw_offset_rad: f64,
    pitch_offset_rad: f64,
) -> HubPath {
    let g = STANDARD_GRAVITY_M_S2;
    let heading = heading_unit_vector(spec.heading_deg);
    let right = Vector3::new(heading.y, -heading.x, 0.0);
    let up = Vector3::z();
    let tan_gamma = spec.path_angle_deg.to_radians().tan();
    // Base velocity from the speed law; the manoeuvre's velocity change is integrated
    // (trapezoid) outward from the centre passage in both directions.
    let base = |t: f64| -> (Vector3<f64>, Vector3<f64>) {
        let raw = spec.speed_m_s + spec.acceleration_g * g * t;
        let speed = raw.clamp(MIN_SPEED_M_S, MAX_SPEED_M_S);
        let dv = if raw == speed {
            spec.acceleration_g * g
        } else {
            0.0
        };
        (
            (heading + up * tan_gamma) * speed,
            (heading + up * tan_gamma) * dv,
        )
    };
    let manoeuvre = |t: f64| -> Vector3<f64> {
        let m = manoeuvre_acceleration(&spec.manoeuvre, t);
        heading * m[0] + right * m[1] + up * m[2]
    };
    type Sample = (f64, Vector3<f64>, Vector3<f64>, Vector3<f64>);
    let integrate = |direction: f64| -> Vec<Sample> {
        let dt = direction * STEP_S;
        let mut t = 0.0f64;
        let mut pos = right * spec.lateral_offset_m + up * spec.height_m;
        let mut extra = Vector3::zeros();
        let mut out: Vec<Sample> = Vec::new();
        loop {
            let (v_base, a_base) = base(t);
            let v = v_base + extra;
            out.push((t, pos, v, a_base + manoeuvre(t)));
            let along = (pos - right * spec.lateral_offset_m).dot(&heading);
            if along.abs() >= spec.half_length_m || out.len() >= 1_000_000 {
                return out;
            }
            let extra_next = extra + (manoeuvre(t) + manoeuvre(t + dt)) * (0.5 * dt);
            let v_next = base(t + dt).0 + extra_next;
            pos += (v + v_next) * (0.5 * dt);
            extra = extra_next;
            t += dt;
        }
    };
    let backward = integrate(-1.0);
    let forward = integrate(1.0);
    let t0 = backward.last().map(|b| b.0).unwrap_or(0.0);
    let mut raw: Vec<Sample> = backward
        .into_iter()
        .rev()
        .chain(forward.into_iter().skip(1))
        .map(|(t, p, v, a)| (t - t0, p, v, a))
        .collect();
    raw.dedup_by(|a, b| (a.0 - b.0).abs() < 1e-12);
    let mut states: Vec<FlightState> = raw
        .iter()
        .map(|&(t, p, v, a)| {
            let mut s = FlightState::steady(p, v);
            s.t_s = t;
            s.acceleration_m_s2 = a;
            let tr = trim(helicopter, mass_kg, atmosphere, Some(wind), &s);
            let va = if nose_on_track {
                v
            } else {
                tr.air_velocity_m_s
            };
            let heading_rad = if va.x.hypot(va.y) > 1.0 {
                va.x.atan2(va.y)
            } else {
                spec.heading_deg.to_radians()
            } + yaw_offset_rad;
            s.attitude = fuselage_attitude(
                &tr.tpp_normal,
                heading_rad.rem_euclid(std::f64::consts::TAU),
                shaft_tilt_rad,
            );
            if pitch_offset_rad != 0.0 {
                s.attitude.pitch_rad += pitch_offset_rad;
            }
            s
        })
        .collect();
    attitude_rates(&mut states);
    HubPath {
        states,
        centre_s: -t0,
    }
}

/// Euler-angle rates by central differences (roll, pitch, heading), stored in
/// `angular_rate_rad_s` as the body rates of the Z-Y-X sequence.
fn attitude_rates(states: &mut [FlightState]) {
    let n = states.len();
    if n < 3 {
        return;
    }
    let unwrap = |d: f64| {
        let tau = std::f64::consts::TAU;
        (d + std::f64::consts::PI).rem_euclid(tau) - std::f64::consts::PI
    };
    let attitudes: Vec<Attitude> = states.iter().map(|s| s.attitude).collect();
    for i in 0..n {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
        let dt = states[b].t_s - states[a].t_s;
        let euler = Vector3::new(
            unwrap(attitudes[b].roll_rad - attitudes[a].roll_rad) / dt,
            unwrap(attitudes[b].pitch_rad - attitudes[a].pitch_rad) / dt,
            unwrap(attitudes[b].heading_rad - attitudes[a].heading_rad) / dt,
        );
        states[i].angular_rate_rad_s = hemiprint::flight::body_rates_rad_s(
            attitudes[i].roll_rad,
            attitudes[i].pitch_rad,
            &euler,
        );
    }
}
