//! EC135-like levels against a measured reference (NORAH2's EC135 approach hemisphere) and a
//! 6° descent louder forward-down by BVI (THEORY.md section 7, "Calibration against a
//! measured reference").

use super::helpers::a_weighting_db;
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::database::{NORAH2_EC135_APPROACH_BELOW, norah2_ec135_approach_below_dba};
use hemiprint::domain::Helicopter;
use hemiprint::source::StateHistory;
use nalgebra::Vector3;
use rotor_radiation::emission::{
    EmissionSpectra, HelicopterSources, SourceOptions, emission_band_levels,
    quasi_steady_flight_state,
};
use rotor_radiation::spectrum::sum_levels_db;

pub fn a_weighted(levels: &[f64], grid: &BandGrid) -> f64 {
    let w: Vec<f64> = levels
        .iter()
        .zip(grid.exact_mid_hz())
        .map(|(l, f)| l + a_weighting_db(f))
        .collect();
    sum_levels_db(&w)
}

pub fn run(
    mass: f64,
    speed: f64,
    gamma_deg: f64,
    dirs: &[Vector3<f64>],
    dist: f64,
) -> EmissionSpectra {
    run_in(mass, speed, gamma_deg, dirs, dist, 1.225, 340.3)
}

/// [`run`] in air of density `rho` (kg/m³) and speed of sound `c` (m/s).
pub fn run_in(
    mass: f64,
    speed: f64,
    gamma_deg: f64,
    dirs: &[Vector3<f64>],
    dist: f64,
    rho: f64,
    c: f64,
) -> EmissionSpectra {
    let h = Helicopter::ec135_like();
    let sources = HelicopterSources::of(&h);
    let state = quasi_steady_flight_state(
        &sources.main_rotor,
        mass,
        speed,
        gamma_deg.to_radians(),
        h.fuselage_drag_area_m2,
        rho,
        c,
    );
    let hist = StateHistory::steady(state).unwrap();
    emission_band_levels(
        &sources,
        &hist,
        0.0,
        dirs,
        dist,
        &BandGrid::standard_50_to_10k(),
        &SourceOptions::default(),
    )
    .unwrap()
}

#[test]
fn ec135_approach_straight_below_matches_norah2_within_2_dba() {
    // The reference's A-weighted level from its own octaves (IEC 61672-1 weighting).
    let reference: Vec<f64> = NORAH2_EC135_APPROACH_BELOW
        .iter()
        .map(|(f, l)| l + a_weighting_db(*f))
        .collect();
    let reference = sum_levels_db(&reference);
    assert!((reference - 77.8).abs() < 0.05, "{reference}");
    assert!((norah2_ec135_approach_below_dba() - reference).abs() < 0.01);
    // A −6° approach (the ICAO Annex 16 Chapter 8 path angle) at 30-40 m/s, 2550 kg, ICAO
    // reference air (25 °C: 1.184 kg/m³, 346.1 m/s), free field 60 m straight below.
    let grid = BandGrid::standard_50_to_10k();
    let below = [Vector3::new(0.0, 0.0, 1.0)];
    for speed in [30.0, 35.0, 40.0] {
        let out = run_in(2550.0, speed, -6.0, &below, 60.0, 1.184, 346.1);
        let la = a_weighted(&out.total_db[0], &grid);
        println!("{speed} m/s -6 deg: {la:.1} dB(A), NORAH2 {reference:.1}");
        assert!(
            (la - reference).abs() < 2.0,
            "{speed} m/s: {la:.1} dB(A) against {reference:.1}"
        );
    }
}

#[test]
fn ec135_descent_louder_forward_down_by_bvi() {
    // Level flight, 2700 kg, 60 m/s, 150 m; 6° descent at the same speed, towards
    // forward-down on the advancing (port) side and straight below.
    let grid = BandGrid::standard_50_to_10k();
    let dirs = [Vector3::new(0.0, 0.0, 1.0), Vector3::new(1.0, -0.6, 1.0)];
    let level = run(2700.0, 60.0, 0.0, &dirs, 150.0);
    let descent = run(2700.0, 60.0, -6.0, &dirs, 150.0);
    let la = |o: &EmissionSpectra, d: usize| a_weighted(&o.total_db[d], &grid);
    println!(
        "level: below {:.1} dB(A), fwd-down {:.1}; descent: below {:.1}, fwd-down {:.1} (BVI {:.1}); torque {:.0} N m, tail thrust {:.0} N",
        la(&level, 0),
        la(&level, 1),
        la(&descent, 0),
        la(&descent, 1),
        a_weighted(&descent.bvi_db[1], &grid),
        level.main_rotor_torque_n_m,
        level.tail_rotor_thrust_n
    );
    assert!(
        la(&descent, 1) > la(&level, 1) + 5.0,
        "descent louder forward-down"
    );
    // ... and by BVI: the BVI component carries the total there.
    assert!(la(&descent, 1) - a_weighted(&descent.bvi_db[1], &grid) < 0.5);
}
