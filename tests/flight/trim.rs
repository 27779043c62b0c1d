//! The trim against hand-derived cases.
//!
//! Hand derivations (EC135-like: R = 5.1 m, Ω = 41.36 rad/s so Ω R = 210.936 m/s,
//! A = π R² = 81.7128 m², f = 1.1 m², σ = 0.07190; ISA sea level ρ = 101325 / (287.053 ·
//! 288.15) = 1.22500 kg/m³; m = 2550 kg, W = m g = 25007.0 N). For flight along x at
//! speed V and path angle γ with ground acceleration a along the path:
//! `T = (m a cos γ + D cos γ, m g + m a sin γ + D sin γ)` with `D = ½ ρ f V²`,
//! `α = -asin(n · V̂)`, `μ = V cos α / (Ω R)`, `C_T = |T| / (ρ A (Ω R)²)`.
//! The numbers below were evaluated from these closed forms by hand calculator (Python),
//! independently of the crate.

use super::{sea_level, trim_at, velocity_east};
use hemiprint::constants::STANDARD_GRAVITY_M_S2 as G;
use hemiprint::domain::{Atmosphere, Helicopter, Wind};
use hemiprint::flight::{FlightState, InflowRegime, trim};
use nalgebra::Vector3;
use proptest::prelude::*;

const M: f64 = 2550.0;

#[test]
fn hover_gives_zero_mu_momentum_inflow_and_the_alpha_convention() {
    let t = trim_at(M, Vector3::zeros(), Vector3::zeros());
    // C_T = W / (ρ A (ΩR)²) = 25007.0 / (1.225 · 81.7128 · 210.936²) = 0.0056148
    assert!(
        (t.keys.thrust_coefficient - 0.005_614_79).abs() < 1e-8,
        "{}",
        t.keys.thrust_coefficient
    );
    assert_eq!(t.keys.advance_ratio, 0.0);
    // Momentum theory in hover: λ = sqrt(C_T / 2) = 0.052985.
    let lambda_h = (t.keys.thrust_coefficient / 2.0).sqrt();
    assert!((t.inflow_ratio - lambda_h).abs() < 1e-12);
    assert!((t.inflow_ratio - 0.052_985).abs() < 1e-6);
    assert_eq!(t.inflow_regime, InflowRegime::Momentum);
    // Documented convention: α_TPP = 0 at zero airspeed (not NaN), disk level.
    assert_eq!(t.keys.alpha_tpp_deg, 0.0);
    assert!((t.tpp_normal - Vector3::z()).norm() < 1e-15);
    // Power: P_i = κ W v_h = 1.15 · 25007 · 11.1764 = 321.4 kW; P_0 = σ C_d0/8 ρ A (ΩR)³ = 67.55 kW.
    assert!(
        (t.power.induced_w - 321_411.0).abs() < 50.0,
        "{}",
        t.power.induced_w
    );
    assert!(
        (t.power.profile_w - 67_548.0).abs() < 10.0,
        "{}",
        t.power.profile_w
    );
    assert_eq!(t.power.parasite_w, 0.0);
    assert_eq!(t.power.climb_w, 0.0);
    assert!((t.load_factor - 1.0).abs() < 1e-15);
    assert_eq!(t.flight_path_angle_ground_deg, 0.0);
}

#[test]
fn level_flight_alpha_is_negative_and_grows_with_speed() {
    // Hand values: α = -atan(D / W): 20 m/s -0.6175°, 40 m/s -2.4684°, 60 m/s -5.5400°,
    // 75 m/s -8.6177°; μ = 0.09481, 0.18946, 0.28312, 0.35154.
    let expected = [
        (20.0, -0.617_45, 0.094_810),
        (40.0, -2.468_38, 0.189_455),
        (60.0, -5.539_96, 0.283_118),
        (75.0, -8.617_68, 0.351_544),
    ];
    let mut previous = 0.0;
    for (v, alpha, mu) in expected {
        let t = trim_at(M, velocity_east(v, 0.0), Vector3::zeros());
        assert!(
            (t.keys.alpha_tpp_deg - alpha).abs() < 1e-4,
            "{v}: {}",
            t.keys.alpha_tpp_deg
        );
        assert!(
            (t.keys.advance_ratio - mu).abs() < 1e-5,
            "{v}: {}",
            t.keys.advance_ratio
        );
        assert!(t.keys.alpha_tpp_deg < previous);
        previous = t.keys.alpha_tpp_deg;
        // Parasite power ½ ρ f V³ and no climb power in level flight.
        assert!((t.power.parasite_w - 0.5 * 1.225 * 1.1 * v * v * v).abs() < 0.01 * v);
        assert!(t.power.climb_w.abs() < 1e-9);
        // Glauert: λ_i = C_T / (2 sqrt(μ² + λ²)) holds.
        let l = t.inflow_ratio;
        let residual = t.induced_inflow_ratio
            - t.keys.thrust_coefficient / (2.0 * (t.keys.advance_ratio.powi(2) + l * l).sqrt());
        assert!(residual.abs() < 1e-12);
    }
}

#[test]
fn six_degree_descent_gives_positive_alpha() {
    // 35 m/s at γ = -6°: n·V̂ = (D + W sin γ)/|T| → α = +4.1135°, μ = 0.16550, C_T = 0.0055985.
    let t = trim_at(M, velocity_east(35.0, -6.0), Vector3::zeros());
    assert!(
        (t.keys.alpha_tpp_deg - 4.113_51).abs() < 1e-4,
        "{}",
        t.keys.alpha_tpp_deg
    );
    assert!((t.keys.advance_ratio - 0.165_500).abs() < 1e-5);
    assert!((t.keys.thrust_coefficient - 0.005_598_45).abs() < 1e-8);
    assert!((t.flight_path_angle_air_deg + 6.0).abs() < 1e-12);
    // Climb power W V_z = 25007 · (-35 sin 6°) = -91.49 kW.
    assert!((t.power.climb_w + 25_007.0 * 35.0 * 6f64.to_radians().sin()).abs() < 5.0);
}

#[test]
fn a_tenth_g_deceleration_raises_alpha() {
    // Level at 40 m/s: α = -2.4684°. Decelerating at 0.1 g: T_x = D - 0.1 W, so
    // α = asin((0.1 W - D) / |T|) = +3.2562°: the seed's noise-abatement lever.
    let steady = trim_at(M, velocity_east(40.0, 0.0), Vector3::zeros());
    let decel = trim_at(
        M,
        velocity_east(40.0, 0.0),
        Vector3::new(-0.1 * G, 0.0, 0.0),
    );
    assert!(
        (decel.keys.alpha_tpp_deg - 3.256_16).abs() < 1e-4,
        "{}",
        decel.keys.alpha_tpp_deg
    );
    assert!(decel.keys.alpha_tpp_deg - steady.keys.alpha_tpp_deg > 5.7);
    // The load factor of a horizontal 0.1 g deceleration is sqrt(1 + 0.01) = 1.00499.
    assert!((decel.load_factor - 1.01f64.sqrt()).abs() < 1e-12);
    // Kinetic energy given back to the rotor: P_c = m a V = -2550 · 0.98 · 40 = -100.0 kW.
    assert!((decel.power.climb_w + M * 0.1 * G * 40.0).abs() < 1e-6);
}

#[test]
fn headwind_and_tailwind_at_the_same_ground_speed() {
    // 40 m/s east over the ground; 10 m/s wind from the east (headwind, V_a = 50) or from
    // the west (tailwind, V_a = 30). Hand values: head α = -3.8534°, μ = 0.23650;
    // tail α = -1.3890°, μ = 0.14218.
    let h = Helicopter::ec135_like();
    let state = FlightState::steady(Vector3::new(0.0, 0.0, 0.0), velocity_east(40.0, 0.0));
    let wind = |from_deg| Wind {
        speed_m_s: 10.0,
        from_deg,
        reference_height_m: 10.0,
        shear_exponent: 0.0,
    };
    let head = trim(&h, M, &sea_level(), Some(&wind(90.0)), &state);
    let tail = trim(&h, M, &sea_level(), Some(&wind(270.0)), &state);
    let calm = trim(&h, M, &sea_level(), None, &state);
    assert!((head.airspeed_m_s - 50.0).abs() < 1e-9 && (tail.airspeed_m_s - 30.0).abs() < 1e-9);
    assert!((head.keys.alpha_tpp_deg + 3.853_41).abs() < 1e-4);
    assert!((tail.keys.alpha_tpp_deg + 1.389_05).abs() < 1e-4);
    assert!((head.keys.advance_ratio - 0.236_503).abs() < 1e-5);
    assert!((tail.keys.advance_ratio - 0.142_181).abs() < 1e-5);
    assert!(head.keys.advance_ratio > calm.keys.advance_ratio);
    assert!(calm.keys.advance_ratio > tail.keys.advance_ratio);
    assert!(head.keys.alpha_tpp_deg < calm.keys.alpha_tpp_deg);
    assert!(calm.keys.alpha_tpp_deg < tail.keys.alpha_tpp_deg);
    // `wind: None` is the model without the wind-trim effect: keys from the ground speed.
    assert!((calm.airspeed_m_s - 40.0).abs() < 1e-12);
}

#[test]
fn ec135_like_conditions_land_in_the_seed_ranges() {
    // Seed tool (PAVE 2004 database): α_TPP -24..+36°, μ 0.07..0.31, C_T 0.0033..0.008.
    // Representative PAVE-like conditions: level 15..65 m/s, descents 3..12° at 25..60 m/s,
    // climbs 3..6°, decelerations and accelerations up to 0.15 g, masses 2200..2900 kg.
    let mut n = 0;
    for mass in [2200.0, 2550.0, 2900.0] {
        for v in [20.0, 30.0, 40.0, 50.0, 60.0, 65.0] {
            for gamma in [-12.0, -9.0, -6.0, -3.0, 0.0, 3.0, 6.0] {
                for a_g in [-0.15, 0.0, 0.15] {
                    if gamma < -6.0 && v > 50.0 {
                        continue; // beyond the flown envelope (autorotative descents)
                    }
                    let dir = velocity_east(1.0, gamma);
                    let t = trim_at(mass, velocity_east(v, gamma), dir * a_g * G);
                    let k = t.keys;
                    assert!(
                        (-24.0..=36.0).contains(&k.alpha_tpp_deg)
                            && (0.07..=0.31).contains(&k.advance_ratio)
                            && (0.0033..=0.008).contains(&k.thrust_coefficient),
                        "m {mass} v {v} γ {gamma} a {a_g}: {k:?}"
                    );
                    n += 1;
                }
            }
        }
    }
    assert!(n > 300);
}

#[test]
fn vertical_descent_and_steep_descent_are_finite_with_the_right_branch() {
    let v_h = 11.176; // sqrt(W / (2 ρ A)) at 2550 kg
    // Slow vertical descent V = -0.5 v_h: vortex-ring branch; fast V = -3 v_h: windmill.
    let slow = trim_at(M, Vector3::new(0.0, 0.0, -0.5 * v_h), Vector3::zeros());
    let fast = trim_at(M, Vector3::new(0.0, 0.0, -3.0 * v_h), Vector3::zeros());
    assert_eq!(slow.inflow_regime, InflowRegime::VortexRing);
    assert_eq!(fast.inflow_regime, InflowRegime::WindmillBrake);
    assert!((slow.keys.alpha_tpp_deg - 90.0).abs() < 1e-9);
    assert_eq!(slow.keys.advance_ratio, 0.0);
    // Windmill-brake closed form: v_i/v_h = -c/2 - sqrt(c²/4 - 1) at c ≈ -3 (the fuselage
    // drag carries part of the weight, so c is evaluated from the trim's own λ_h).
    let lambda_h = (fast.keys.thrust_coefficient / 2.0).sqrt();
    let c = -(fast.airspeed_m_s / 210.936) / lambda_h;
    let u = -0.5 * c - (0.25 * c * c - 1.0).sqrt();
    assert!((fast.induced_inflow_ratio / lambda_h - u).abs() < 1e-9);
    // Fast vertical descent at 33 m/s: the climb power -W·33 = -825 kW exceeds the rest.
    assert!(fast.power.total_w() < 0.0);
}

#[test]
fn density_at_altitude_follows_the_lapse() {
    // ISA: ρ(1000 m) = 1.1117 kg/m³ (ISO 2533:1975); C_T scales as 1/ρ.
    let isa = Atmosphere {
        temperature_lapse_k_per_m: -0.0065,
        ..Atmosphere::default()
    };
    let h = Helicopter::ec135_like();
    let low = trim(
        &h,
        M,
        &isa,
        None,
        &FlightState::steady(Vector3::zeros(), Vector3::zeros()),
    );
    let high = trim(
        &h,
        M,
        &isa,
        None,
        &FlightState::steady(Vector3::new(0.0, 0.0, 1000.0), Vector3::zeros()),
    );
    assert!((high.density_kg_m3 - 1.1117).abs() < 2e-4);
    let ratio = high.keys.thrust_coefficient / low.keys.thrust_coefficient;
    assert!((ratio - low.density_kg_m3 / high.density_kg_m3).abs() < 1e-12);
}

#[test]
fn sideslip_is_the_angle_of_the_air_from_the_right() {
    // Heading north, flying north-east at 45° to the nose: β = +45° (air from the right).
    let mut s = FlightState::steady(Vector3::zeros(), Vector3::new(30.0, 30.0, 0.0));
    s.attitude = hemiprint::geometry::Attitude::from_degrees(0.0, 0.0, 0.0);
    let t = trim(&Helicopter::ec135_like(), M, &sea_level(), None, &s);
    assert!((t.sideslip_deg - 45.0).abs() < 1e-9, "{}", t.sideslip_deg);
}

proptest! {
    #[test]
    fn never_nan_for_finite_input(
        vx in -100.0f64..100.0, vy in -100.0f64..100.0, vz in -40.0f64..40.0,
        ax in -30.0f64..30.0, ay in -30.0f64..30.0, az in -30.0f64..30.0,
        z in -100.0f64..5000.0, mass in 1.0f64..10000.0, wind in 0.0f64..30.0,
    ) {
        let mut s = FlightState::steady(Vector3::new(0.0, 0.0, z), Vector3::new(vx, vy, vz));
        s.acceleration_m_s2 = Vector3::new(ax, ay, az);
        let w = Wind { speed_m_s: wind, from_deg: 200.0, reference_height_m: 10.0, shear_exponent: 0.14 };
        let t = trim(&Helicopter::ec135_like(), mass, &Atmosphere { temperature_lapse_k_per_m: -0.0065, ..Atmosphere::default() }, Some(&w), &s);
        let values = [
            t.keys.alpha_tpp_deg, t.keys.thrust_coefficient, t.keys.advance_ratio,
            t.inflow_ratio, t.induced_inflow_ratio, t.power.total_w(), t.load_factor,
            t.flight_path_angle_air_deg, t.flight_path_angle_ground_deg, t.sideslip_deg,
            t.density_kg_m3, t.tpp_normal.norm(),
        ];
        prop_assert!(values.iter().all(|v| v.is_finite()), "{:?}", t);
        prop_assert!((-90.0..=90.0).contains(&t.keys.alpha_tpp_deg));
        prop_assert!(t.induced_inflow_ratio >= 0.0);
    }
}

#[test]
fn free_fall_is_finite() {
    // a = -g, no airspeed: no thrust; documented convention n = e_z, C_T = 0.
    let t = trim_at(M, Vector3::zeros(), Vector3::new(0.0, 0.0, -G));
    assert_eq!(t.keys.thrust_coefficient, 0.0);
    assert_eq!(t.inflow_regime, InflowRegime::NoThrust);
    assert!((t.tpp_normal - Vector3::z()).norm() < 1e-15);
    assert_eq!(t.load_factor, 0.0);
}
