//! A procedure that exactly repeats one flyover (its own measured track, the database including
//! it) reproduces its measured SEL at its microphones: back- then forward-propagation through
//! the whole runtime path.

use crate::util;
use hemiprint::acoustics::levels::{a_weighted_level_db, sel_db};
use hemiprint::campaign::read_campaign;
use hemiprint::database::{IngestOptions, ingest};
use hemiprint::effects::EffectList;
use hemiprint::flight::Trajectory;
use hemiprint::footprint::{PredictOptions, Predictor, Receiver, receiver_metrics};

/// Measured SEL of microphone `m` of `flight` from its own frames whose centres lie in
/// `[t0, t1]` (bands at or below the background are no data, as at ingest).
fn measured_sel(
    campaign: &hemiprint::campaign::Campaign,
    flight: &hemiprint::campaign::Flight,
    m: usize,
    t0: f64,
    t1: f64,
) -> f64 {
    let mut frames: Vec<(f64, f64)> = Vec::new();
    for row in 0..flight.levels.len() {
        if flight.levels.mic[row] as usize != m {
            continue;
        }
        let t = flight.levels.t_s[row];
        if t < t0 - 1e-9 || t > t1 + 1e-9 {
            continue;
        }
        let levels: Vec<f64> = flight
            .levels
            .row(row)
            .iter()
            .map(|&l| {
                let l = l as f64;
                if l.is_finite() && l > campaign.background_db {
                    l
                } else {
                    f64::NAN
                }
            })
            .collect();
        frames.push((t, a_weighted_level_db(&levels, &campaign.bands)));
    }
    frames.sort_by(|a, b| a.0.total_cmp(&b.0));
    let t: Vec<f64> = frames.iter().map(|f| f.0).collect();
    let la: Vec<f64> = frames.iter().map(|f| f.1).collect();
    sel_db(&t, &la)
}

#[test]
fn repeated_flyover_reproduces_its_measured_sel_within_1_db() {
    let campaign = read_campaign(&util::data("foreign-campaign"))
        .unwrap()
        .campaign;
    let effects = EffectList::seed();
    // Every instant of the flyover is stored (no elevation rule), so that its far frames
    // are predicted from its own far hemispheres: the check is of the runtime path, not of
    // the coverage rule.
    let options = IngestOptions {
        min_elevation_deg: 0.0,
        ..IngestOptions::default()
    };
    let (db, _) = ingest(&campaign, &effects, &options).unwrap();
    let predictor = Predictor::new(&db).unwrap();
    let receivers: Vec<Receiver> = campaign
        .microphones
        .iter()
        .map(Receiver::from_microphone)
        .collect();
    let mut worst: f64 = 0.0;
    let mut compared = 0;
    for flight in &campaign.flights {
        let trajectory = Trajectory::from_track(&flight.track).unwrap();
        let states: Vec<_> = trajectory
            .emission_times(IngestOptions::default().emission_step_s)
            .iter()
            .map(|&t| trajectory.state_at(t))
            .collect();
        let p = predictor
            .predict(
                &states,
                flight.mass_kg,
                &flight.atmosphere,
                &flight.wind,
                &receivers,
                &PredictOptions::default(),
            )
            .unwrap();
        for (m, r) in p.receivers.iter().enumerate() {
            let metrics = receiver_metrics(&p.instants, r);
            let (t0, t1) = (r.reception_s[0], r.reception_s[r.reception_s.len() - 1]);
            let measured = measured_sel(&campaign, flight, m, t0, t1);
            if !measured.is_finite() {
                continue;
            }
            let d = metrics.sel_db - measured;
            assert!(
                d.abs() < 1.0,
                "{} mic {}: predicted {:.2} measured {:.2}",
                flight.id,
                campaign.microphones[m].id,
                metrics.sel_db,
                measured
            );
            worst = worst.max(d.abs());
            compared += 1;
        }
    }
    assert!(compared >= 120, "only {compared} microphones compared");
    // Measured when written: worst 0.10 dB over 58 pairs of S001-S002 (the residual is the
    // energy-vs-trapezoid sampling of the frames, and f32 storage); a guard well inside the
    // 1 dB requirement catches a runtime path that stops being the exact inverse.
    assert!(worst < 0.3, "worst {worst:.3} dB");
    eprintln!("repeat: {compared} (flight, microphone) SEL pairs, worst |error| {worst:.3} dB");
}
