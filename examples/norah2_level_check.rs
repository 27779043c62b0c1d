//! The shipped database's level against a measured reference: NORAH2's EC135 approach
//! hemisphere at azimuth 0°, polar 90° (straight below, in the plane normal to the flight
//! path), 60 m, octave bands 63 Hz-8 kHz (EASA.2020.FC.06, as quoted in phonometry's tests;
//! ICAO reference atmosphere 25 °C, 70 %).
//!
//! For a range of steady descents the database's emission is predicted at a receiver 60 m
//! straight below the hub (seed effects, grass, 1.2 m) and the ground term of the same path
//! (`hemiprint propagate`'s) is taken out, so that the level is the free field's, as a
//! Doc 32 hemisphere's is. Run: `cargo run --release --example norah2_level_check`.

use hemiprint::acoustics::levels::{a_weighted_level_db, octave_level_db};
use hemiprint::app::{PropagationInput, calculate};
use hemiprint::database::read_database;
use hemiprint::database::{NORAH2_EC135_APPROACH_BELOW, norah2_ec135_approach_below_dba};
use hemiprint::domain::{Atmosphere, Ground, Wind};
use hemiprint::effects::EffectList;
use hemiprint::flight::FlightState;
use hemiprint::footprint::{PredictOptions, Predictor, Receiver};
use nalgebra::Vector3;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let db = read_database(&hemiprint::app::default_database())?;
    let predictor = Predictor::new(&db)?;
    let seed = EffectList::parse("seed")?;
    let atmosphere = Atmosphere {
        temperature_c: 25.0,
        relative_humidity_pct: 70.0,
        pressure_kpa: 101.325,
        temperature_lapse_k_per_m: 0.0,
    };
    let reference_a = norah2_ec135_approach_below_dba();
    println!("NORAH2 EC135 approach, 60 m straight below: {reference_a:.1} dB(A)");
    println!(
        "speed  path angle  database (free field)  difference  octaves 63 Hz-8 kHz, database minus NORAH2 (dB)"
    );
    let receiver = Receiver {
        position_m: [0.0, 0.0, 1.2],
        height_m: 1.2,
        flow_resistivity_kpa_s_m2: Ground::Grass.flow_resistivity_kpa_s_m2(),
    };
    for v in [25.0f64, 30.0, 35.0, 40.0] {
        for gamma in [-3.0f64, -6.0, -9.0] {
            let g = gamma.to_radians();
            let velocity = Vector3::new(v * g.cos(), 0.0, v * g.sin());
            let hub = Vector3::new(0.0, 0.0, 61.2);
            let state = FlightState::steady(hub, velocity);
            let out = predictor.predict(
                &[state],
                2550.0,
                &atmosphere,
                &Wind::default(),
                &[receiver],
                &PredictOptions {
                    band_levels: true,
                    tabulated_ground: false,
                },
            )?;
            let report = calculate(
                &PropagationInput {
                    source_m: hub,
                    source_velocity_m_s: velocity,
                    observer_xy_m: [0.0, 0.0],
                    observer_ground_z_m: 0.0,
                    observer_height_m: 1.2,
                    ground: Ground::Grass,
                    atmosphere,
                    wind: Wind::default(),
                    bands: db.bands.clone(),
                    emitted_db: vec![100.0; db.bands.len()],
                },
                &seed,
            )?;
            let free: Vec<f64> = out.receivers[0]
                .levels_db
                .iter()
                .zip(&report.bands)
                .map(|(l, row)| {
                    l - row
                        .terms_db
                        .iter()
                        .find(|(name, _)| name == "ground-reflection")
                        .map_or(0.0, |(_, t)| *t)
                })
                .collect();
            let la = a_weighted_level_db(&free, &db.bands);
            let octaves: Vec<String> = NORAH2_EC135_APPROACH_BELOW
                .iter()
                .map(|&(c, reference)| {
                    let level = octave_level_db(&free, &db.bands, c);
                    if level.is_finite() {
                        format!("{:+5.1}", level - reference)
                    } else {
                        "  -  ".into()
                    }
                })
                .collect();
            println!(
                "{v:4.0} m/s  {gamma:5.1} deg    {la:6.1} dB(A)          {:+5.1}      {}{}",
                la - reference_a,
                octaves.join(" "),
                if out.instants[0].outside_hull {
                    "  (key outside the hull)"
                } else {
                    ""
                }
            );
        }
    }
    Ok(())
}
