//! Measures what the speed scheme of README "Speed" costs in accuracy and time: the source
//! evaluated directly at random lower-hemisphere directions against the bilinear
//! interpolation of the direction grid of `field.rs` (cell sizes 6, 10, 12 and 14 degrees), for
//! EC135-like level flight and a 6 degree descent at 60 m/s, A-weighted and per band.
//!
//! `cargo run --release -p virtual-flight-test --example field_accuracy`
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::acoustics::levels::energy_sum_db;
use hemiprint::acoustics::weighting::band_a_weighting_db;
use hemiprint::domain::Helicopter;
use hemiprint::geometry::Directivity;
use hemiprint::source::StateHistory;
use nalgebra::Vector3;
use rotor_radiation::emission::{
    HelicopterSources, SourceOptions, emission_band_levels, quasi_steady_flight_state,
};
use std::time::Instant;

fn la(levels: &[f64], aw: &[f64]) -> f64 {
    energy_sum_db(
        &levels
            .iter()
            .zip(aw)
            .map(|(a, b)| a + b)
            .collect::<Vec<_>>(),
    )
}

fn main() {
    let sources = HelicopterSources::of(&Helicopter::ec135_like());
    let grid = BandGrid::standard_50_to_10k();
    let aw = band_a_weighting_db(&grid);
    let options = SourceOptions::default();
    // Deterministic quasi-random directions, theta3 in [0, 80] deg.
    let probes: Vec<(f64, f64)> = (0..60)
        .map(|k| {
            let a = (k as f64 * 0.618_033_988_75).fract();
            let b = (k as f64 * 0.754_877_666_2).fract();
            (80.0 * a.sqrt(), 360.0 * b - 180.0)
        })
        .collect();
    for (gamma, name) in [(0.0f64, "level 60 m/s"), (-6.0, "descent 6 deg 60 m/s")] {
        let state = quasi_steady_flight_state(
            &sources.main_rotor,
            2700.0,
            60.0,
            gamma.to_radians(),
            1.1,
            1.225,
            340.3,
        );
        let history = StateHistory::steady(state).unwrap();
        let dirs: Vec<Vector3<f64>> = probes
            .iter()
            .map(|&(t, p)| {
                Directivity {
                    theta3_deg: t,
                    phi3_deg: p,
                }
                .unit_vector_body()
            })
            .collect();
        let t0 = Instant::now();
        let direct =
            emission_band_levels(&sources, &history, 0.0, &dirs, 1.0, &grid, &options).unwrap();
        let per_dir = t0.elapsed().as_secs_f64() / dirs.len() as f64;
        println!(
            "{name}: {:.2} ms per direction ({} directions, all threads)",
            per_dir * 1e3,
            dirs.len()
        );
        for cell in [6.0f64, 10.0, 12.0, 14.0] {
            let mut la_err: Vec<f64> = Vec::new();
            let mut band_err: Vec<f64> = Vec::new();
            for (n, &(t, p)) in probes.iter().enumerate() {
                let [u, v] = Directivity {
                    theta3_deg: t,
                    phi3_deg: p,
                }
                .plane_point();
                let (i, j) = ((u / cell).floor(), (v / cell).floor());
                let (fx, fy) = (u / cell - i, v / cell - j);
                let corners: Vec<Vector3<f64>> = [(0.0, 0.0), (1.0, 0.0), (0.0, 1.0), (1.0, 1.0)]
                    .iter()
                    .map(|(a, b)| {
                        Directivity::from_plane_point((i + a) * cell, (j + b) * cell)
                            .unit_vector_body()
                    })
                    .collect();
                let c =
                    emission_band_levels(&sources, &history, 0.0, &corners, 1.0, &grid, &options)
                        .unwrap();
                let w = [
                    (1.0 - fx) * (1.0 - fy),
                    fx * (1.0 - fy),
                    (1.0 - fx) * fy,
                    fx * fy,
                ];
                let interp: Vec<f64> = (0..grid.len())
                    .map(|b| (0..4).map(|k| w[k] * c.total_db[k][b]).sum())
                    .collect();
                la_err.push(la(&interp, &aw) - la(&direct.total_db[n], &aw));
                for (x, d) in interp.iter().zip(&direct.total_db[n]) {
                    if *d > 20.0 {
                        band_err.push(x - d);
                    }
                }
            }
            let rms = |x: &[f64]| (x.iter().map(|e| e * e).sum::<f64>() / x.len() as f64).sqrt();
            let max = |x: &[f64]| x.iter().fold(0.0f64, |m, e| m.max(e.abs()));
            println!(
                "  cell {cell:>4} deg: LA error rms {:.2} dB, max {:.2} dB; band error rms {:.2} dB, max {:.2} dB",
                rms(&la_err),
                max(&la_err),
                rms(&band_err),
                max(&band_err)
            );
        }
    }
}
