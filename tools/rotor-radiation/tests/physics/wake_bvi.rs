//! Beddoes wake (Greenwood et al. Eq. 5), FRAME-D dynamics (Fig. 9 behaviour) and the BVI
//! trend with the tip-path-plane angle.

use super::sanity::a_weighted;
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::domain::Helicopter;
use hemiprint::source::{
    RotorFrame, RotorGeometry, RotorOperatingState, StateHistory, StateSample, WakeDrivers,
    WakeParameters, beddoes_eq5_height_r, dynamic_vortex_position_r, steady_vortex_position_r,
};
use nalgebra::Vector3;
use rotor_radiation::emission::{HelicopterSources, SourceOptions, emission_band_levels};
use std::f64::consts::PI;

fn rotor() -> RotorGeometry {
    RotorGeometry::main_rotor(&Helicopter::ec135_like())
}

#[test]
fn greenwood_eq5_steady_miss_distance_from_the_frame_d_integration() {
    // Constant state: integrating Eq. (13) reproduces Beddoes' algebraic Eq. (5).
    let rotor = rotor();
    let p = WakeParameters::beddoes_original();
    for (speed, alpha_deg) in [(40.0, 2.0), (60.0, -4.0), (30.0, 6.0)] {
        let st = RotorOperatingState::with_glauert_inflow(
            &rotor,
            26000.0,
            speed,
            f64::to_radians(alpha_deg),
            0.0,
            1.225,
            340.0,
        );
        let hist = StateHistory::steady(st).unwrap();
        let w = WakeDrivers::of_state(&rotor, &st);
        let frame = RotorFrame::new(
            &st.tpp_normal_body,
            &st.air_velocity_body_m_s(&rotor),
            false,
            &Vector3::x(),
        );
        for (psi_v, age) in [(2.1, PI), (0.7, 2.0 * PI), (4.0, 1.5 * PI)] {
            let z = dynamic_vortex_position_r(
                &rotor,
                &hist,
                &p,
                &frame.a_to_body,
                5.0,
                psi_v,
                age,
                400,
            )
            .z;
            let e5 = beddoes_eq5_height_r(
                w.mu_z,
                w.mu_x,
                w.lambda_0,
                w.lambda_0 * w.kappa_x(&p),
                psi_v,
                age,
            );
            assert!(
                (z - e5).abs() < 1e-4 * e5.abs().max(0.01),
                "V {speed}, α {alpha_deg}: {z} vs Eq. 5 {e5}"
            );
        }
    }
}

/// A cyclic pitch-up from level flight: α_TPP rises by 12° and returns, following
/// `sin²(π t / duration)`, with the load factor (thrust) rising to 1.5 g; pitch rate dα/dt.
fn pitch_up(duration_s: f64) -> StateHistory {
    let rotor = rotor();
    let base = RotorOperatingState::with_glauert_inflow(
        &rotor,
        26500.0,
        60.0,
        f64::to_radians(-4.0),
        0.0,
        1.225,
        340.0,
    );
    let mut samples = Vec::new();
    let n = 400;
    for k in 0..=n {
        let t = -1.0 + (duration_s + 2.0) * k as f64 / n as f64;
        let u = (t / duration_s).clamp(0.0, 1.0);
        let bump = (PI * u).sin().powi(2);
        let dbump = if (0.0..=1.0).contains(&(t / duration_s)) {
            PI / duration_s * (2.0 * PI * u).sin()
        } else {
            0.0
        };
        let alpha = f64::to_radians(-4.0 + 12.0 * bump);
        let thrust = 26500.0 * (1.0 + 0.5 * bump);
        let mut s = RotorOperatingState::with_glauert_inflow(
            &rotor,
            thrust,
            60.0,
            alpha,
            alpha - base.tpp_angle_of_attack_rad,
            1.225,
            340.0,
        );
        s.tpp_pitch_rate_rad_s = f64::to_radians(12.0) * dbump;
        samples.push(StateSample {
            time_s: t,
            state: s,
        });
    }
    StateHistory::new(samples).unwrap()
}

/// Height (units of R, above the TPP) of the vortex of age 180° released at ψ_v = 120°, which
/// lies in the advancing-side rear quadrant (Greenwood et al. Fig. 9's upper row): dynamic
/// (FRAME-D) and quasi-steady, over the manoeuvre.
fn miss_history(duration_s: f64) -> Vec<(f64, f64, f64)> {
    let rotor = rotor();
    let hist = pitch_up(duration_s);
    let p = WakeParameters::default();
    (0..=120)
        .map(|k| {
            let t = -0.5 + (duration_s + 1.5) * k as f64 / 120.0;
            let st = hist.state_at(t);
            let frame = RotorFrame::new(
                &st.tpp_normal_body,
                &st.air_velocity_body_m_s(&rotor),
                false,
                &Vector3::x(),
            );
            let psi_v = f64::to_radians(120.0);
            let dynamic =
                dynamic_vortex_position_r(&rotor, &hist, &p, &frame.a_to_body, t, psi_v, PI, 64).z;
            let qs = steady_vortex_position_r(&p, &WakeDrivers::of_state(&rotor, &st), psi_v, PI).z;
            (t, dynamic, qs)
        })
        .collect()
}

fn zero_crossings(v: &[f64]) -> usize {
    v.windows(2)
        .filter(|w| w[0].signum() != w[1].signum())
        .count()
}

#[test]
fn greenwood_fig9_fast_pitch_up_crosses_the_disk_twice_slow_one_stays_quasi_steady() {
    let fast = miss_history(1.0);
    let dyn_fast: Vec<f64> = fast.iter().map(|x| x.1).collect();
    assert!(
        dyn_fast[0] < 0.0,
        "starts below the disk in level flight: {}",
        dyn_fast[0]
    );
    assert_eq!(
        zero_crossings(&dyn_fast),
        2,
        "fast pitch-up: up through the disk and back down"
    );
    let dev_fast = fast.iter().map(|x| (x.1 - x.2).abs()).fold(0.0, f64::max);
    let slow = miss_history(8.0);
    let dev_slow = slow.iter().map(|x| (x.1 - x.2).abs()).fold(0.0, f64::max);
    let span = slow.iter().map(|x| x.2).fold(f64::MIN, f64::max)
        - slow.iter().map(|x| x.2).fold(f64::MAX, f64::min);
    println!(
        "max |dynamic - quasi-steady|: fast {dev_fast:.4} R, slow {dev_slow:.4} R, quasi-steady swing {span:.4} R"
    );
    assert!(
        dev_slow < 0.1 * span,
        "slow manoeuvre stays near quasi-steady"
    );
    assert!(
        dev_fast > 3.0 * dev_slow,
        "fast manoeuvre departs from quasi-steady"
    );
}

#[test]
fn bvi_peaks_near_the_wake_in_plane_condition() {
    // Forward-down on the advancing side (port for the clockwise EC135 rotor), 50 m/s.
    let sources = HelicopterSources::of(&Helicopter::ec135_like());
    let grid = BandGrid::standard_50_to_10k();
    let dir = [Vector3::new(1.0, -0.5, 1.0)];
    let level = |alpha_deg: f64| {
        let st = RotorOperatingState::with_glauert_inflow(
            &sources.main_rotor,
            26500.0,
            50.0,
            alpha_deg.to_radians(),
            0.0,
            1.225,
            340.3,
        );
        let hist = StateHistory::steady(st).unwrap();
        let out = emission_band_levels(
            &sources,
            &hist,
            0.0,
            &dir,
            150.0,
            &grid,
            &SourceOptions::default(),
        )
        .unwrap();
        a_weighted(&out.bvi_db[0], &grid)
    };
    let alphas = [-6.0, -3.0, 0.0, 3.0, 6.0, 9.0, 12.0];
    let levels: Vec<f64> = alphas.iter().map(|&a| level(a)).collect();
    println!("BVI dB(A) vs alpha_TPP {alphas:?}: {levels:?}");
    let (imax, lmax) = levels
        .iter()
        .enumerate()
        .fold((0, f64::MIN), |b, (i, &l)| if l > b.1 { (i, l) } else { b });
    assert!((1..alphas.len() - 1).contains(&imax), "interior peak");
    assert!(
        alphas[imax] >= -3.0 && alphas[imax] <= 3.0,
        "peak near the wake-in-plane condition"
    );
    assert!(lmax - levels[0] > 10.0 && lmax - levels[alphas.len() - 1] > 20.0);
    // Rises monotonically to the peak and falls beyond it.
    assert!(levels[..=imax].windows(2).all(|w| w[1] > w[0]));
    assert!(levels[imax..].windows(2).all(|w| w[1] < w[0]));
}
