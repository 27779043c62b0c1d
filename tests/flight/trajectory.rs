//! Trajectories from control points.

use hemiprint::constants::STANDARD_GRAVITY_M_S2 as G;
use hemiprint::domain::{Atmosphere, Helicopter, Wind};
use hemiprint::flight::{ControlPoint, Trajectory, TrajectoryError, TrimContext, trim};
use nalgebra::Vector3;

fn cp(x: f64, z: f64, v: f64) -> ControlPoint {
    ControlPoint {
        x_m: x,
        y_m: 0.0,
        z_m: z,
        v_m_s: v,
    }
}

fn context(wind: Option<Wind>) -> TrimContext {
    TrimContext::new(
        Helicopter::ec135_like(),
        2550.0,
        Atmosphere::default(),
        wind,
    )
}

#[test]
fn straight_constant_speed_path_is_timed_by_ds_dt_equals_v() {
    // Collinear, equally spaced control points at 50 m/s: a straight line at constant speed,
    // 4000 m in 80 s; zero acceleration.
    let pts: Vec<ControlPoint> = (0..5).map(|i| cp(1000.0 * i as f64, 150.0, 50.0)).collect();
    let path = Trajectory::from_control_points(&pts, &context(None)).unwrap();
    assert!(
        (path.duration_s() - 80.0).abs() < 1e-9,
        "{}",
        path.duration_s()
    );
    for t in [0.0, 13.7, 40.0, 79.9] {
        let s = path.state_at(t);
        assert!(
            (s.position_m.x - 50.0 * t).abs() < 1e-6,
            "{t}: {}",
            s.position_m.x
        );
        assert!((s.velocity_m_s - Vector3::new(50.0, 0.0, 0.0)).norm() < 1e-9);
        assert!(s.acceleration_m_s2.norm() < 1e-9);
        // Heading east (90°) along the air-relative velocity, zero sideslip.
        assert!((s.attitude.heading_rad.to_degrees() - 90.0).abs() < 1e-9);
    }
    assert_eq!(path.emission_times(0.5).len(), 161);
    assert!(path.emission_times(0.0).is_empty());
    assert!(path.emission_times(f64::NAN).is_empty());
}

#[test]
fn linear_speed_change_gives_the_analytic_deceleration() {
    // Two control points: straight line of length L = 1000 m with V linear in s from 40 to
    // 20 m/s, so V dV/ds = a(s) = V (20 - 40)/1000; time T = ∫ ds / V = (L / ΔV) ln(40/20)
    // = 50 ln 2 = 34.657 s.
    let path = Trajectory::from_control_points(
        &[cp(0.0, 100.0, 40.0), cp(1000.0, 100.0, 20.0)],
        &context(None),
    )
    .unwrap();
    assert!(
        (path.duration_s() - 50.0 * 2f64.ln()).abs() < 1e-9,
        "{}",
        path.duration_s()
    );
    for t in [1.0, 10.0, 30.0] {
        let s = path.state_at(t);
        let v = s.velocity_m_s.x;
        // V(t) = 40 exp(-t / 50), a = -V / 50.
        assert!((v - 40.0 * (-t / 50.0f64).exp()).abs() < 1e-8, "{t}: {v}");
        assert!((s.acceleration_m_s2.x + v / 50.0).abs() < 1e-8);
    }
}

#[test]
fn the_path_need_not_pass_through_interior_control_points_and_has_continuous_acceleration() {
    let pts = [
        cp(-6000.0, 500.0, 40.0),
        cp(-4000.0, 500.0, 40.0),
        cp(-2500.0, 300.0, 35.0),
        cp(-1000.0, 140.0, 25.0),
        cp(0.0, 60.0, 20.0),
    ];
    let path = Trajectory::from_control_points(&pts, &context(None)).unwrap();
    let start = path.state_at(0.0);
    let end = path.state_at(path.duration_s());
    assert!((start.position_m - Vector3::new(-6000.0, 0.0, 500.0)).norm() < 1e-9);
    assert!((end.position_m - Vector3::new(0.0, 0.0, 60.0)).norm() < 1e-6);
    assert!((start.ground_speed_m_s() - 40.0).abs() < 1e-9);
    assert!((end.ground_speed_m_s() - 20.0).abs() < 1e-9);
    // The closest approach to an interior control point is not zero (seed Fig. 7).
    let times = path.emission_times(0.1);
    let closest = times
        .iter()
        .map(|&t| (path.state_at(t).position_m - Vector3::new(-2500.0, 0.0, 300.0)).norm())
        .fold(f64::INFINITY, f64::min);
    assert!(closest > 5.0, "{closest}");
    // Acceleration continuous: no jump larger than the local change over a small step.
    let mut max_jump: f64 = 0.0;
    for w in times.windows(2) {
        let a = path.state_at(w[0]).acceleration_m_s2;
        let b = path.state_at(w[1]).acceleration_m_s2;
        max_jump = max_jump.max((a - b).norm());
    }
    assert!(
        max_jump < 0.01,
        "max acceleration change over 0.1 s: {max_jump}"
    );
    // Velocity is the time derivative of position (central difference, 1e-3 s).
    for &t in &[10.0, 55.5, 120.0] {
        let h = 1e-3;
        let d = (path.state_at(t + h).position_m - path.state_at(t - h).position_m) / (2.0 * h);
        assert!((d - path.state_at(t).velocity_m_s).norm() < 1e-5);
        let dv =
            (path.state_at(t + h).velocity_m_s - path.state_at(t - h).velocity_m_s) / (2.0 * h);
        assert!((dv - path.state_at(t).acceleration_m_s2).norm() < 1e-5);
    }
}

#[test]
fn attitude_comes_from_the_trim_with_zero_sideslip_in_crosswind() {
    // Flying east over the ground at 40 m/s with 10 m/s wind from the north: the air-relative
    // velocity is (40, 10, 0) so the heading crabs into the wind by atan(10/40) = 14.04°, the
    // sideslip is zero, and the pitch is the TPP pitch plus the 5° shaft tilt.
    let wind = Wind {
        speed_m_s: 10.0,
        from_deg: 0.0,
        reference_height_m: 10.0,
        shear_exponent: 0.0,
    };
    let ctx = context(Some(wind));
    let path =
        Trajectory::from_control_points(&[cp(0.0, 100.0, 40.0), cp(4000.0, 100.0, 40.0)], &ctx)
            .unwrap();
    let s = path.state_at(30.0);
    let heading = s.attitude.heading_rad.to_degrees();
    assert!(
        (heading - (90.0 - (10.0f64 / 40.0).atan().to_degrees())).abs() < 1e-9,
        "{heading}"
    );
    let t = trim(
        &ctx.helicopter,
        ctx.mass_kg,
        &ctx.atmosphere,
        ctx.wind.as_ref(),
        &s,
    );
    assert!(t.sideslip_deg.abs() < 1e-9);
    // Level, unaccelerated: the TPP leans forward by atan(D/W) = |α_TPP| (about the
    // air-relative velocity), so θ = α_TPP + 5°, roll 0.
    assert!((s.attitude.pitch_rad.to_degrees() - (t.keys.alpha_tpp_deg + 5.0)).abs() < 1e-9);
    assert!(s.attitude.roll_rad.abs() < 1e-12);
    assert!(s.angular_rate_rad_s.norm() < 1e-9);
}

#[test]
fn a_coordinated_turn_banks_right_and_yaws_at_v_over_r() {
    // A quarter circle of radius ~1000 m approximated by a control polygon; at constant
    // speed V the bank is atan(V²/(r g)) and the yaw rate V/r (checked to 5 % because the
    // B-spline's curvature is not exactly constant).
    let r = 1000.0;
    let pts: Vec<ControlPoint> = (0..=12)
        .map(|i| {
            let a = std::f64::consts::FRAC_PI_2 * i as f64 / 12.0;
            ControlPoint {
                x_m: r * a.sin(),
                y_m: r * a.cos(),
                z_m: 200.0,
                v_m_s: 40.0,
            }
        })
        .collect();
    let path = Trajectory::from_control_points(&pts, &context(None)).unwrap();
    let s = path.state_at(0.5 * path.duration_s());
    let radius = s.velocity_m_s.norm_squared() / s.acceleration_m_s2.norm();
    let bank = (s.acceleration_m_s2.norm() / G).atan();
    assert!(
        (s.attitude.roll_rad - bank).abs() < 0.02,
        "{} vs {bank}",
        s.attitude.roll_rad
    );
    assert!(s.attitude.roll_rad > 0.0, "clockwise turn banks right");
    let yaw_rate = s.angular_rate_rad_s.z / s.attitude.roll_rad.cos();
    assert!(
        (yaw_rate - 40.0 / radius).abs() / (40.0 / radius) < 0.05,
        "{yaw_rate}"
    );
    assert!((radius - r).abs() / r < 0.05, "{radius}");
}

#[test]
fn bad_control_points_are_refused() {
    let ctx = context(None);
    assert_eq!(
        Trajectory::from_control_points(&[cp(0.0, 1.0, 1.0)], &ctx).unwrap_err(),
        TrajectoryError::TooFewControlPoints { count: 1 }
    );
    assert!(matches!(
        Trajectory::from_control_points(&[cp(0.0, 1.0, 1.0), cp(0.0, 1.0, 2.0)], &ctx),
        Err(TrajectoryError::CoincidentControlPoints { index: 0 })
    ));
    assert!(matches!(
        Trajectory::from_control_points(&[cp(0.0, 1.0, 1.0), cp(10.0, 1.0, 0.0)], &ctx),
        Err(TrajectoryError::NonPositiveSpeed { index: 1, .. })
    ));
    assert!(matches!(
        Trajectory::from_control_points(&[cp(0.0, 1.0, 1.0), cp(f64::NAN, 1.0, 1.0)], &ctx),
        Err(TrajectoryError::NonFiniteControlPoint { index: 1 })
    ));
    // A polygon that folds straight back makes the curve stop: refused, not NaN.
    let fold = [
        cp(0.0, 100.0, 10.0),
        cp(100.0, 100.0, 10.0),
        cp(0.0, 100.0, 10.0),
    ];
    assert!(matches!(
        Trajectory::from_control_points(&fold, &ctx),
        Err(TrajectoryError::PathStops { .. })
    ));
}
