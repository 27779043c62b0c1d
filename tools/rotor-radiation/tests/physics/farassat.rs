//! Formulation 1A against closed forms: Gutin's rotating point force (Gutin 1936; Garrick &
//! Watkins 1953, hover) and the corresponding rotating compact volume; spherical spreading;
//! linearity in thrust.

use super::helpers::bessel_j;
use nalgebra::Vector3;
use rotor_radiation::blade_loads::LoadTable;
use rotor_radiation::blade_motion::{BladeElement, BladeMotion, blade_elements};
use rotor_radiation::farassat_1a::{RadiationInputs, blade_signals, kinematics_table};
use rotor_radiation::spectrum::{harmonic_coefficients_pair, rotor_coefficients};
use std::f64::consts::{PI, TAU};

const OMEGA: f64 = 41.36;
const C: f64 = 340.0;
const RHO: f64 = 1.225;
const BLADES: usize = 4;
const N: usize = 2048;

/// Harmonic amplitudes |c_{mB}| (m = 1..=8) of a hovering rotor whose blades each carry one
/// compact element at `re` with force on the fluid `(thrust down, drag along the motion)` and
/// volume `volume`, at distance `r` and angle `theta` from the thrust axis (+z).
fn harmonics(
    re: f64,
    thrust_per_blade: f64,
    drag_per_blade: f64,
    volume: f64,
    r: f64,
    theta: f64,
) -> (Vec<f64>, Vec<f64>) {
    let el = [BladeElement {
        radius_m: re,
        span_m: 0.1,
        chord_m: 0.2,
        volume_m3: volume,
    }];
    let motion = BladeMotion::default();
    let v = Vector3::zeros();
    let kin = kinematics_table(&el, &motion, OMEGA, &v, C, N);
    let mut loads = LoadTable::zeros(1, N);
    for k in 0..N {
        let psi = TAU * k as f64 / N as f64;
        let t = Vector3::new(-psi.sin(), psi.cos(), 0.0);
        loads.force_n[0][k] = Vector3::new(0.0, 0.0, -thrust_per_blade) + t * drag_per_blade;
    }
    let inputs = RadiationInputs {
        elements: &el,
        kinematics: &kin,
        loads: &loads,
        bvi_loads: None,
        rotor_speed_rad_s: OMEGA,
        hub_velocity_a_m_s: v,
        speed_of_sound_m_s: C,
        density_kg_m3: RHO,
    };
    let x0 = Vector3::new(theta.sin(), 0.0, theta.cos()) * r;
    let s = blade_signals(&inputs, &x0).unwrap();
    let (ct, cl) = harmonic_coefficients_pair(&s.thickness_pa, &s.loading_pa);
    let offs: Vec<f64> = (0..BLADES)
        .map(|k| TAU * k as f64 / BLADES as f64)
        .collect();
    let (rt, rl) = (
        rotor_coefficients(&ct, &offs),
        rotor_coefficients(&cl, &offs),
    );
    (
        (1..=8).map(|m| rt[m * BLADES].norm()).collect(),
        (1..=8).map(|m| rl[m * BLADES].norm()).collect(),
    )
}

fn db(a: f64, b: f64) -> f64 {
    20.0 * (a / b).log10()
}

#[test]
fn gutin_1936_rotating_force_harmonics_within_0_1_db() {
    // |c_m| = m B Ω / (4π c r) |−T cos θ + B D c / (Ω R_e)| J_{mB}(m B Ω R_e sin θ / c)
    // (Gutin 1936; the rms is √2 |c_m|, Garrick & Watkins 1953 Eq. for hover).
    let (re, tb, d, r) = (0.8 * 5.1, 6500.0, 400.0, 3000.0);
    for theta_deg in [60.0f64, 120.0, 150.0] {
        let theta = theta_deg.to_radians();
        let (_, loading) = harmonics(re, tb, d, 0.0, r, theta);
        for m in 1..=8usize {
            let mb = (m * BLADES) as f64;
            let z = mb * OMEGA * re * theta.sin() / C;
            let t = BLADES as f64 * tb;
            let expect = mb * OMEGA / (4.0 * PI * C * r)
                * (-t * theta.cos() + BLADES as f64 * d * C / (OMEGA * re)).abs()
                * bessel_j(mb as i32, z).abs();
            if expect < 1e-6 {
                continue; // below the double-precision floor of the time history
            }
            let err = db(loading[m - 1], expect);
            assert!(
                err.abs() < 0.1,
                "θ = {theta_deg}°, m = {m}: {err:.3} dB ({} vs {expect})",
                loading[m - 1]
            );
        }
    }
}

#[test]
fn rotating_compact_volume_harmonics_within_0_1_db() {
    // Compact thickness: |c_m| = ρ (mBΩ)² B V J_{mB}(mBΩ R_e sin θ / c) / (4π r).
    let (re, vol, r) = (0.9 * 5.1, 0.004, 3000.0);
    for theta_deg in [45.0f64, 80.0, 100.0] {
        let theta = theta_deg.to_radians();
        let (thickness, _) = harmonics(re, 0.0, 0.0, vol, r, theta);
        for m in 1..=6usize {
            let mb = (m * BLADES) as f64;
            let z = mb * OMEGA * re * theta.sin() / C;
            let expect =
                RHO * (mb * OMEGA).powi(2) * BLADES as f64 * vol * bessel_j(mb as i32, z).abs()
                    / (4.0 * PI * r);
            if expect < 1e-6 {
                continue;
            }
            let err = db(thickness[m - 1], expect);
            assert!(err.abs() < 0.1, "θ = {theta_deg}°, m = {m}: {err:.3} dB");
        }
    }
}

/// Loading harmonics of a full EC135-like blade in forward flight (force on the fluid
/// distributed along the span from a steady-load table scaled by `scale`) at distance `r`.
fn forward_flight_loading(r: f64, scale: f64) -> Vec<f64> {
    use rotor_radiation::blade_loads::{LoadInputs, steady_load_table};
    let el = blade_elements(5.1, 0.2, 0.288, 0.12, 0.09, 12);
    let motion = BladeMotion {
        coning_rad: 0.04,
        ..BladeMotion::default()
    };
    let v = Vector3::new(-45.0, 0.0, 0.0);
    let inputs = LoadInputs {
        rotor_speed_rad_s: OMEGA,
        radius_m: 5.1,
        blades: 4,
        thrust_n: 26000.0 * scale,
        induced_inflow_ratio: 0.0,
        hub_velocity_a_m_s: v,
        density_kg_m3: RHO,
        profile_drag_coefficient: 0.0,
    };
    let loads = steady_load_table(&inputs, &el, &motion, N);
    let kin = kinematics_table(&el, &motion, OMEGA, &v, C, N);
    let rad = RadiationInputs {
        elements: &el,
        kinematics: &kin,
        loads: &loads,
        bvi_loads: None,
        rotor_speed_rad_s: OMEGA,
        hub_velocity_a_m_s: v,
        speed_of_sound_m_s: C,
        density_kg_m3: RHO,
    };
    let dir = Vector3::new(-0.5, 0.3, -0.8).normalize();
    let s = blade_signals(&rad, &(dir * r)).unwrap();
    let (_, cl) = harmonic_coefficients_pair(&s.loading_pa, &s.loading_pa);
    let offs: Vec<f64> = (0..4).map(|k| TAU * k as f64 / 4.0).collect();
    let rc = rotor_coefficients(&cl, &offs);
    (1..=6).map(|m| rc[4 * m].norm()).collect()
}

#[test]
fn loading_falls_6_db_per_distance_doubling_in_the_far_field() {
    let near = forward_flight_loading(1000.0, 1.0);
    let far = forward_flight_loading(2000.0, 1.0);
    for (m, (a, b)) in near.iter().zip(&far).enumerate() {
        let drop = db(*a, *b);
        assert!(
            (drop - 6.02).abs() < 0.05,
            "harmonic {}: {drop:.3} dB",
            m + 1
        );
    }
}

#[test]
fn doubling_thrust_raises_loading_harmonics_by_6_db() {
    let one = forward_flight_loading(300.0, 1.0);
    let two = forward_flight_loading(300.0, 2.0);
    for (m, (a, b)) in one.iter().zip(&two).enumerate() {
        let rise = db(*b, *a);
        assert!(
            (rise - 6.02).abs() < 0.01,
            "harmonic {}: {rise:.3} dB",
            m + 1
        );
    }
}
