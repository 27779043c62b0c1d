//! The leave-one-out comparison rule against an analytic case: the foreign campaign with
//! every measured spectrum replaced by a constant one (so energy interpolation in time is
//! exact), and a predictor that returns that spectrum plus a known per-microphone offset.
//! Every residual must then equal the offset, at every grain; the SEL must equal the
//! spectrum's LA plus 10 lg(frames x frame length); bands below the background and bands
//! without a prediction must not be compared.

use crate::util;
use hemiprint::acoustics::weighting::band_a_weighting_db;
use hemiprint::campaign::{Campaign, read_campaign};
use hemiprint::database::Database;
use hemiprint::effects::{EffectList, Variable};
use hemiprint::validation::{
    AttributionOptions, FlyoverPredictor, FlyoverRequest, Grain, InstantSupport, LooOptions,
    PredictedFlyover, ReceivedHistory, SCHEMA, ValidationError, run_loo, summarise,
};
use std::sync::OnceLock;

/// The measured constant spectrum of microphone `m`, band `b`; band 23 (10 kHz) is below
/// the 30 dB background everywhere.
fn level_db(m: usize, b: usize) -> f64 {
    if b == 23 {
        25.0
    } else {
        60.0 + b as f64 * 0.5 - m as f64 * 0.25
    }
}

/// The planted error of microphone `m`, dB.
fn offset_db(m: usize) -> f64 {
    (m as f64 - 14.0) * 0.2
}

/// Band 0 (50 Hz) has no prediction at microphone 3.
const NO_PREDICTION: (usize, usize) = (3, 0);

pub fn constant_campaign() -> &'static Campaign {
    static C: OnceLock<Campaign> = OnceLock::new();
    C.get_or_init(|| {
        let mut c = read_campaign(&util::data("foreign-campaign"))
            .unwrap()
            .campaign;
        let nb = c.bands.len();
        for f in &mut c.flights {
            for row in 0..f.levels.len() {
                let m = f.levels.mic[row] as usize;
                for b in 0..nb {
                    f.levels.values[row * nb + b] = level_db(m, b) as f32;
                }
            }
        }
        c
    })
}

/// Straight-ray reception times and the constant spectrum plus the offset.
pub struct OffsetPredictor;

impl FlyoverPredictor for OffsetPredictor {
    fn predict_flyover(
        &self,
        _database: &Database,
        request: &FlyoverRequest,
    ) -> Result<PredictedFlyover, String> {
        let c = request.flight.atmosphere.speed_of_sound_m_s();
        let nb = request.campaign.bands.len();
        let microphones = request
            .campaign
            .microphones
            .iter()
            .enumerate()
            .map(|(m, mic)| {
                let mut h = ReceivedHistory::default();
                for s in request.states {
                    h.reception_s
                        .push(s.t_s + (mic.position_m() - s.position_m).norm() / c);
                    for b in 0..nb {
                        h.levels_db.push(if (m, b) == NO_PREDICTION {
                            f64::NAN
                        } else {
                            level_db(m, b) + offset_db(m)
                        });
                    }
                }
                h
            })
            .collect();
        Ok(PredictedFlyover {
            instants: vec![
                InstantSupport {
                    outside_hull: false,
                    support_flyovers: f64::NAN,
                    support_keys: Vec::new(),
                    support_state: None,
                };
                request.states.len()
            ],
            microphones,
        })
    }
}

fn la_db(m: usize, skip_first_band: bool) -> f64 {
    let grid = &constant_campaign().bands;
    let a = band_a_weighting_db(grid);
    let e: f64 = (0..grid.len())
        .filter(|&b| b != 23 && !(skip_first_band && b == 0))
        .map(|b| 10f64.powf((level_db(m, b) + a[b]) / 10.0))
        .sum();
    10.0 * e.log10()
}

#[test]
fn every_residual_equals_the_planted_offset_at_every_grain() {
    let campaign = constant_campaign();
    let options = LooOptions {
        flights: vec!["S002".into(), "S005".into()],
        ..LooOptions::default()
    };
    let r = run_loo(campaign, &EffectList::seed(), &OffsetPredictor, &options).unwrap();
    assert!(r.skipped.is_empty(), "{:?}", r.skipped);
    assert_eq!(r.table.flyovers.len(), 2);
    assert_eq!(r.effects, EffectList::seed().names());
    let mut counts = [0usize; 4];
    for s in &r.table.samples {
        let m = s.mic as usize;
        // Levels are held as f32 (ResidualSample): at 100 dB their rounding is 4e-6 dB.
        assert!(
            (s.error_db() - offset_db(m)).abs() < 1e-5,
            "{:?} mic {m}: {} vs {}",
            s.grain,
            s.error_db(),
            offset_db(m)
        );
        let mic_col = r.table.column(Variable::Microphone).unwrap();
        assert_eq!(s.value(mic_col), m as f64);
        let time_col = r.table.column(Variable::TimeInRecording).unwrap();
        assert!((0.0..=1.0).contains(&s.value(time_col)));
        match s.grain {
            Grain::Band => {
                let b = s.band_index().unwrap();
                assert_ne!(b, 23, "a band below the background was compared");
                assert_ne!(
                    (m, b),
                    NO_PREDICTION,
                    "a band without prediction was compared"
                );
                assert!((s.measured() - level_db(m, b)).abs() < 1e-4);
                let band_col = r.table.column(Variable::Band).unwrap();
                assert_eq!(s.value(band_col), b as f64);
                counts[3] += 1;
            }
            Grain::La => {
                let expected = la_db(m, m == NO_PREDICTION.0);
                assert!(
                    (s.measured() - expected).abs() < 1e-4,
                    "{} {}",
                    s.measured(),
                    expected
                );
                counts[2] += 1;
            }
            Grain::Sel => {
                let frames = r
                    .table
                    .samples
                    .iter()
                    .filter(|x| x.grain == Grain::La && x.flyover == s.flyover && x.mic == s.mic)
                    .count();
                assert!(frames >= 3);
                let expected =
                    la_db(m, m == NO_PREDICTION.0) + 10.0 * (frames as f64 * 0.5).log10();
                assert!((s.measured() - expected).abs() < 1e-4);
                counts[0] += 1;
            }
            Grain::Lamax => counts[1] += 1,
        }
        // Geometry of the line of sight: a microphone on the ground below a flyover.
        let elev = s.value(r.table.column(Variable::ElevationAngle).unwrap());
        let theta3 = s.value(r.table.column(Variable::Theta3).unwrap());
        let distance = s.value(r.table.column(Variable::Distance).unwrap());
        assert!(elev > 0.0 && elev <= 90.0 && (0.0..=180.0).contains(&theta3) && distance > 0.0);
    }
    assert_eq!(counts[0], counts[1]);
    assert!(counts[0] >= 2 * 20, "SEL samples {}", counts[0]);
    // 23 bands above the background per frame, 22 at the microphone missing one.
    let la_at_3 = r.table.grain(Grain::La).filter(|s| s.mic == 3).count();
    assert_eq!(counts[3], 23 * counts[2] - la_at_3);
    let summary = summarise(
        &r,
        &campaign.name,
        Grain::La,
        &AttributionOptions::default(),
        &hemiprint::validation::DiagnosisOptions::default(),
        None,
    )
    .unwrap();
    assert_eq!(summary.schema, SCHEMA);
    let sel = &summary.statistics[0];
    assert_eq!(sel.grain, Grain::Sel);
    // Mean and rms of the offsets over the SEL samples, computed independently.
    let e: Vec<f64> = r
        .table
        .grain(Grain::Sel)
        .map(|s| offset_db(s.mic as usize))
        .collect();
    let mean = e.iter().sum::<f64>() / e.len() as f64;
    assert!((sel.overall.mean_db - mean).abs() < 1e-5);
    // The microphone offsets repeat over both flyovers: the microphone explains them.
    let v = serde_json::to_value(&summary).unwrap();
    let first = &v["attribution"][0];
    assert!(
        first["explained_fraction"].as_f64().unwrap() > 0.9,
        "{first}"
    );
    assert!(first["effects"].is_array() && first["variable"].is_string());
}

#[test]
fn an_unknown_flight_is_refused() {
    let options = LooOptions {
        flights: vec!["NOPE".into()],
        ..LooOptions::default()
    };
    let r = run_loo(
        constant_campaign(),
        &EffectList::seed(),
        &OffsetPredictor,
        &options,
    );
    assert!(matches!(r, Err(ValidationError::UnknownFlight(id)) if id == "NOPE"));
}

#[test]
fn a_campaign_beyond_the_residual_tables_indices_is_refused_before_any_work() {
    use hemiprint::validation::MAX_TABLE_INDEX;
    let mut c = constant_campaign().clone();
    let first = c.microphones[0].clone();
    c.microphones.resize(MAX_TABLE_INDEX + 1, first);
    let r = run_loo(
        &c,
        &EffectList::seed(),
        &OffsetPredictor,
        &LooOptions::default(),
    );
    assert!(matches!(
        r,
        Err(ValidationError::TooLarge { what: "microphones", count, max })
            if count == MAX_TABLE_INDEX + 1 && max == MAX_TABLE_INDEX
    ));
}

/// Leave-one-out and the in-sample run in one pass (each flyover's trajectory, keys and
/// path terms shared) give the two separate runs' residual tables exactly.
#[test]
fn the_paired_pass_equals_two_separate_runs() {
    use hemiprint::database::ingest_flights;
    use hemiprint::validation::{FootprintCore, run_loo_and_in_sample_on_parts, run_loo_on_parts};
    let campaign = read_campaign(&util::data("foreign-campaign"))
        .unwrap()
        .campaign;
    let effects = EffectList::seed();
    let options = LooOptions::default();
    let parts = ingest_flights(&campaign, &effects, &options.ingest).unwrap();
    let in_sample = LooOptions {
        in_sample: true,
        without_band_samples: true,
        ..options.clone()
    };
    let loo = run_loo_on_parts(&campaign, &effects, &FootprintCore, &options, &parts).unwrap();
    let own = run_loo_on_parts(&campaign, &effects, &FootprintCore, &in_sample, &parts).unwrap();
    let (loo2, own2) =
        run_loo_and_in_sample_on_parts(&campaign, &effects, &FootprintCore, &options, &parts)
            .unwrap();
    assert!(!loo.table.samples.is_empty() && !own.table.samples.is_empty());
    // The in-sample run has its own errors (its own hemispheres are in its database).
    let key = |r: &hemiprint::validation::LooResult| serde_json::to_string(r).unwrap();
    assert_ne!(key(&loo), key(&own));
    assert_eq!(key(&loo), key(&loo2));
    assert_eq!(key(&own), key(&own2));
}
