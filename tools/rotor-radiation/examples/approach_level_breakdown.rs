//! The generator's EC135-like emission 60 m straight below a steady approach, by source
//! component and octave band, beside NORAH2's measured EC135 approach hemisphere at
//! azimuth 0°, polar 90° (EASA.2020.FC.06, as quoted in phonometry's tests): the check that
//! calibrates the wake parameters (THEORY.md section 7, "Against a measured reference").
//!
//! Run: `cargo run --release -p rotor-radiation --example approach_level_breakdown
//! [gamma_0 r_0/R C_v broadband_dB]` (defaults: `SourceOptions::default()`, the calibration).

use hemiprint::acoustics::bands::BandGrid;
use hemiprint::acoustics::levels::{a_weighted_level_db, octave_level_db};
use hemiprint::database::{NORAH2_EC135_APPROACH_BELOW, norah2_ec135_approach_below_dba};
use hemiprint::domain::Helicopter;
use hemiprint::source::StateHistory;
use nalgebra::Vector3;
use rotor_radiation::emission::{
    HelicopterSources, SourceOptions, emission_band_levels, quasi_steady_flight_state,
};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<f64> = std::env::args()
        .skip(1)
        .map(|a| a.parse::<f64>())
        .collect::<Result<_, _>>()?;
    let mut options = SourceOptions::default();
    if let [g0, r0, cv, broadband] = args[..] {
        options.wake.gamma_0 = g0;
        options.wake.initial_core_radius_r = r0;
        options.wake.core_growth = cv;
        options.broadband_calibration_db = broadband;
    }
    println!(
        "wake: gamma_0 {} r_0 {} R, C_v {:e}; broadband {:+} dB",
        options.wake.gamma_0,
        options.wake.initial_core_radius_r,
        options.wake.core_growth,
        options.broadband_calibration_db
    );
    let helicopter = Helicopter::ec135_like();
    let sources = HelicopterSources::of(&helicopter);
    let grid = BandGrid::standard_50_to_10k();
    let reference_a = norah2_ec135_approach_below_dba();
    println!("NORAH2 EC135 approach, 60 m below: {reference_a:.1} dB(A)");
    println!(
        "{:>5} {:>5}  {:>9} {:>6}  component dB(A): thick  load   BVI  broad  tail | octaves 63 Hz-8 kHz minus NORAH2",
        "V", "gamma", "total", "diff"
    );
    // ICAO reference atmosphere of Doc 32 (25 °C): density and speed of sound.
    let (density, c) = (1.184, 346.1);
    let below = [Vector3::new(0.0, 0.0, 1.0)];
    for v in [30.0f64, 35.0, 40.0, 50.0, 60.0] {
        for gamma in [0.0f64, -3.0, -6.0, -9.0] {
            let state = quasi_steady_flight_state(
                &sources.main_rotor,
                2550.0,
                v,
                gamma.to_radians(),
                helicopter.fuselage_drag_area_m2,
                density,
                c,
            );
            let history = StateHistory::steady(state)?;
            let out = emission_band_levels(&sources, &history, 0.0, &below, 60.0, &grid, &options)?;
            let total = a_weighted_level_db(&out.total_db[0], &grid);
            let parts: Vec<String> = [
                &out.thickness_db[0],
                &out.loading_db[0],
                &out.bvi_db[0],
                &out.broadband_db[0],
                &out.tail_rotor_db[0],
            ]
            .iter()
            .map(|l| format!("{:5.1}", a_weighted_level_db(l, &grid)))
            .collect();
            let diff: Vec<String> = NORAH2_EC135_APPROACH_BELOW
                .iter()
                .map(|(c, r)| format!("{:+5.1}", octave_level_db(&out.total_db[0], &grid, *c) - r))
                .collect();
            println!(
                "{v:5.0} {gamma:5.0}  {total:9.1} {:+6.1}  {}  | {}",
                total - reference_a,
                parts.join(" "),
                diff.join(" ")
            );
        }
    }
    Ok(())
}
