//! Flyability and comfort (seed tool criteria).

use super::{trim_at, velocity_east};
use hemiprint::constants::STANDARD_GRAVITY_M_S2 as G;
use hemiprint::domain::{Atmosphere, Helicopter};
use hemiprint::flight::{
    ControlPoint, FlightState, Trajectory, Trim, TrimContext, ViolationKind, check_flyability, trim,
};
use nalgebra::Vector3;

fn check_one(state: FlightState, t: Trim) -> Vec<ViolationKind> {
    let r = check_flyability(&Helicopter::ec135_like(), &[state], &[t]);
    r.violations.iter().map(|v| v.kind).collect()
}

fn level_state(velocity: Vector3<f64>) -> FlightState {
    FlightState::steady(Vector3::new(0.0, 0.0, 100.0), velocity)
}

#[test]
fn a_steep_slow_descent_enters_vrs() {
    // Level attitude, 6 m/s forward and 6 m/s down through the air: inside 9.5 / 4 m/s.
    let v = Vector3::new(6.0, 0.0, -6.0);
    let kinds = check_one(level_state(v), trim_at(2550.0, v, Vector3::zeros()));
    assert!(kinds.contains(&ViolationKind::VortexRingState), "{kinds:?}");
    // Just outside either limit is not VRS: 10 m/s forward, or 3.9 m/s down.
    for v in [Vector3::new(10.0, 0.0, -6.0), Vector3::new(6.0, 0.0, -3.9)] {
        let kinds = check_one(level_state(v), trim_at(2550.0, v, Vector3::zeros()));
        assert!(
            !kinds.contains(&ViolationKind::VortexRingState),
            "{v:?}: {kinds:?}"
        );
    }
}

#[test]
fn vrs_is_judged_in_the_helicopter_frame() {
    // The same air velocity (8 m/s forward, 3.5 m/s down) is outside the region with a level
    // floor but inside it with the nose 10° up: H3 leans forward and picks up 8 sin 10° =
    // 1.39 m/s of the forward speed (seed: the criterion is expressed in H).
    let v = Vector3::new(0.0, 8.0, -3.5);
    let t = trim_at(2550.0, v, Vector3::zeros());
    let level = level_state(v);
    let mut nose_up = level;
    nose_up.attitude = hemiprint::geometry::Attitude::from_degrees(0.0, 10.0, 0.0);
    assert!(!check_one(level, t).contains(&ViolationKind::VortexRingState));
    assert!(check_one(nose_up, t).contains(&ViolationKind::VortexRingState));
}

#[test]
fn autorotation_climb_angle_and_load_factor_limits() {
    // 25 m/s forward and 10 m/s down: P_c = -W·10 = -250 kW outweighs induced (≈ 4.6 m/s ·
    // 1.15 · W = 132 kW), profile (≈ 72 kW) and parasite (≈ 13 kW) power: autorotation;
    // and γ = -21.8° < -15°.
    let v = Vector3::new(25.0, 0.0, -10.0);
    let t = trim_at(2550.0, v, Vector3::zeros());
    assert!(t.power.total_w() < 0.0, "{:?}", t.power);
    let kinds = check_one(level_state(v), t);
    assert!(kinds.contains(&ViolationKind::Autorotation));
    assert!(kinds.contains(&ViolationKind::ClimbAngle));
    // A -14° glide is allowed, -16° is not.
    for (gamma, bad) in [(-14.0, false), (-16.0, true)] {
        let v = velocity_east(40.0, gamma);
        let kinds = check_one(level_state(v), trim_at(2550.0, v, Vector3::zeros()));
        assert_eq!(kinds.contains(&ViolationKind::ClimbAngle), bad, "{gamma}");
    }
    // Pull-up at +0.35 g vertical: n = 1.35 > 1.3. Push-over at -0.35 g: n = 0.65 < 0.7.
    let v = velocity_east(40.0, 0.0);
    let up = trim_at(2550.0, v, Vector3::new(0.0, 0.0, 0.35 * G));
    let down = trim_at(2550.0, v, Vector3::new(0.0, 0.0, -0.35 * G));
    assert!((up.load_factor - 1.35).abs() < 1e-12 && (down.load_factor - 0.65).abs() < 1e-12);
    assert_eq!(
        check_one(level_state(v), up),
        vec![ViolationKind::LoadFactorHigh]
    );
    assert_eq!(
        check_one(level_state(v), down),
        vec![ViolationKind::LoadFactorLow]
    );
    // Steady level flight at 40 m/s: nothing.
    assert!(check_one(level_state(v), trim_at(2550.0, v, Vector3::zeros())).is_empty());
}

fn fly(points: &[ControlPoint]) -> hemiprint::flight::FlyabilityReport {
    let h = Helicopter::ec135_like();
    let ctx = TrimContext::new(h.clone(), 2550.0, Atmosphere::default(), None);
    let path = Trajectory::from_control_points(points, &ctx).unwrap();
    let states: Vec<FlightState> = path
        .emission_times(0.1)
        .iter()
        .map(|&t| path.state_at(t))
        .collect();
    let trims: Vec<Trim> = states
        .iter()
        .map(|s| trim(&h, 2550.0, &ctx.atmosphere, None, s))
        .collect();
    check_flyability(&h, &states, &trims)
}

fn cp(x: f64, z: f64, v: f64) -> ControlPoint {
    ControlPoint {
        x_m: x,
        y_m: 0.0,
        z_m: z,
        v_m_s: v,
    }
}

#[test]
fn the_seeds_three_segment_decelerating_approach_passes() {
    // Level, 6° descent, deceleration on the slope (seed Fig. 7 kind of procedure).
    let report = fly(&[
        cp(-7000.0, 400.0, 40.0),
        cp(-5500.0, 400.0, 40.0),
        cp(-3500.0, 360.0, 40.0),
        cp(-2000.0, 210.0, 35.0),
        cp(-1000.0, 105.0, 20.0),
        cp(-500.0, 53.0, 20.0),
    ]);
    assert!(report.is_flyable(), "{:?}", report.intervals());
    assert!(report.checked > 1000);
}

#[test]
fn a_steep_slow_procedure_is_rejected_with_where_and_why() {
    let report = fly(&[
        cp(-1500.0, 300.0, 25.0),
        cp(-1000.0, 300.0, 10.0),
        cp(-700.0, 200.0, 8.0),
        cp(-450.0, 20.0, 8.0),
    ]);
    assert!(report.has(ViolationKind::VortexRingState));
    let vrs = report
        .violations
        .iter()
        .find(|v| v.kind == ViolationKind::VortexRingState)
        .unwrap();
    assert!(vrs.values[0].value < 9.5 && vrs.values[1].value > 4.0);
    assert!(
        vrs.position_m[0] > -1000.0,
        "VRS on the steep final leg: {:?}",
        vrs.position_m
    );
    let intervals = report.intervals();
    assert!(
        intervals
            .iter()
            .any(|i| i.kind == ViolationKind::VortexRingState && i.count > 10)
    );
}
