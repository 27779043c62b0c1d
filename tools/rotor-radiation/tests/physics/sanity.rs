//! EC135-like sanity levels: a level flyover below and a 6° descent louder forward-down by
//! BVI (THEORY.md section 7, "Sanity").

use super::helpers::a_weighting_db;
use hemiprint::acoustics::bands::BandGrid;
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
    let h = Helicopter::ec135_like();
    let sources = HelicopterSources::of(&h);
    let state = quasi_steady_flight_state(
        &sources.main_rotor,
        mass,
        speed,
        gamma_deg.to_radians(),
        h.fuselage_drag_area_m2,
        1.225,
        340.3,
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
fn ec135_level_flyover_below_and_descent_louder_forward_down_by_bvi() {
    // Level flight, 2700 kg, 60 m/s, straight below at 150 m; 6° descent at the same speed
    // towards forward-down on the advancing (port) side and straight below.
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
    let below = la(&level, 0);
    assert!(
        (70.0..90.0).contains(&below),
        "level flyover below: {below:.1} dB(A)"
    );
    assert!(
        la(&descent, 1) > la(&level, 1) + 5.0,
        "descent louder forward-down"
    );
    // ... and by BVI: the BVI component carries the total there.
    assert!(la(&descent, 1) - a_weighted(&descent.bvi_db[1], &grid) < 0.5);
}
