//! The composite candidate variables of the residual table against analytic cases
//! (THEORY.md section 12): the path's atmospheric attenuation against ISO 9613-1:1993
//! Table 1, the sign of the sideslip towards the microphone (windward positive) in a
//! crosswind, and the fuselage tilt's difference from the support times the direction's
//! forward component. The campaign is the constant-spectrum foreign campaign of `loo.rs` with its
//! atmosphere and wind replaced; the variables do not depend on the predictor.

use super::loo::{OffsetPredictor, constant_campaign};
use crate::util;
use hemiprint::database::Database;
use hemiprint::domain::Wind;
use hemiprint::effects::{EffectList, Variable};
use hemiprint::validation::{
    FlyoverPredictor, FlyoverRequest, Grain, LooOptions, PredictedFlyover, SupportState, run_loo,
};

/// ISO 9613-1:1993 Table 1 at (`t_c`, `rh`, `f_hz`), dB/km, from the transcription in
/// `tests/data`.
fn table_1_db_per_km(t_c: &str, rh: &str, f_hz: &str) -> f64 {
    let (_, rows) = util::read_reference_csv("iso_9613_1_1993_table1.csv");
    rows.iter()
        .find(|r| r[0] == t_c && r[1] == rh && r[2] == f_hz)
        .map(|r| r[3].parse().unwrap())
        .unwrap()
}

#[test]
fn atmospheric_attenuation_is_the_iso_9613_1_coefficient_times_the_path() {
    // 25 degC, 80 %, 101.325 kPa, no lapse: Table 1 gives 6.35 dB/km at 1 kHz.
    let mut campaign = constant_campaign().clone();
    for f in &mut campaign.flights {
        f.atmosphere.temperature_c = 25.0;
        f.atmosphere.relative_humidity_pct = 80.0;
        f.atmosphere.pressure_kpa = 101.325;
        f.atmosphere.temperature_lapse_k_per_m = 0.0;
    }
    let options = LooOptions {
        flights: vec!["S002".into()],
        ..LooOptions::default()
    };
    let r = run_loo(&campaign, &EffectList::seed(), &OffsetPredictor, &options).unwrap();
    let t = &r.table;
    let att = t.column(Variable::AtmosphericAttenuation).unwrap();
    let dist = t.column(Variable::Distance).unwrap();
    let band_1k = campaign
        .bands
        .bands()
        .iter()
        .position(|b| (b.exact_mid_hz() - 1000.0).abs() < 1e-6)
        .unwrap();
    let expected = table_1_db_per_km("25", "80", "1000");
    assert!((expected - 6.35).abs() < 1e-9);
    let mut checked = 0;
    for s in &t.samples {
        match s.grain {
            Grain::Band => {
                let a = s.value(att);
                assert!(a.is_finite() && a > 0.0, "{s:?}");
                if s.band_index() == Some(band_1k) {
                    let per_km = a / s.value(dist) * 1000.0;
                    // The path climbs to ~80 m, where the pressure is ~1 % lower: the
                    // coefficient moves by well under 2 %.
                    assert!(
                        (per_km / expected - 1.0).abs() < 0.02,
                        "{per_km} vs {expected} dB/km"
                    );
                    checked += 1;
                }
            }
            _ => assert!(s.value(att).is_nan(), "{s:?}"),
        }
    }
    assert!(checked > 50, "{checked}");
}

#[test]
fn sideslip_towards_the_microphone_is_positive_on_the_windward_side() {
    // Wind of 10 m/s blowing from the right of each flyover's track: the air comes from the
    // right (sideslip > 0), so microphones right of the track are windward (positive),
    // those left of it leeward (negative).
    let mut campaign = constant_campaign().clone();
    let mut right_of_track = Vec::new();
    for f in &mut campaign.flights {
        let p = f.track[0].position_m;
        let v = f.track[0].velocity_m_s;
        let track_deg = v[0].atan2(v[1]).to_degrees();
        f.wind = Wind {
            speed_m_s: 10.0,
            from_deg: (track_deg + 90.0).rem_euclid(360.0),
            reference_height_m: 10.0,
            shear_exponent: 0.0,
        };
        // Right of the track (x east, y north): (v_y, -v_x).
        let (rx, ry) = (v[1], -v[0]);
        let norm = (rx * rx + ry * ry).sqrt();
        right_of_track.push(
            campaign_mics(&f.id)
                .iter()
                .map(|&(x, y)| ((x - p[0]) * rx + (y - p[1]) * ry) / norm)
                .collect::<Vec<f64>>(),
        );
    }
    let options = LooOptions {
        flights: vec!["S001".into(), "S002".into()],
        ..LooOptions::default()
    };
    let r = run_loo(&campaign, &EffectList::seed(), &OffsetPredictor, &options).unwrap();
    let t = &r.table;
    let col = t.column(Variable::SideslipToMicrophone).unwrap();
    let beta = t.column(Variable::Sideslip).unwrap();
    let elevation = t.column(Variable::ElevationAngle).unwrap();
    let (mut windward, mut leeward) = (0, 0);
    for s in t.grain(Grain::La) {
        let f = campaign
            .flights
            .iter()
            .position(|f| f.id == t.flyovers[s.flyover as usize].id)
            .unwrap();
        let side_m = right_of_track[f][s.mic as usize];
        let (value, b) = (s.value(col), s.value(beta));
        // asin(10 / 36) = 16 deg, less the crab the written headings already carry (up to
        // 7 deg in this campaign): the air comes from the right on every frame.
        assert!(b > 5.0 && b < 20.0, "sideslip {b} deg");
        assert!(value.abs() <= b + 1e-9, "{value} vs {b}");
        // Near abeam (elevation above 30 deg), where the crab of the written heading does
        // not move the microphone to the other side of the body.
        if s.value(elevation) < 30.0 {
            continue;
        }
        if side_m > 30.0 {
            assert!(value > 0.0, "windward microphone {}: {value}", s.mic);
            windward += 1;
        } else if side_m < -30.0 {
            assert!(value < 0.0, "leeward microphone {}: {value}", s.mic);
            leeward += 1;
        }
    }
    assert!(windward > 10 && leeward > 10, "{windward} {leeward}");
}

/// Microphone positions (x, y) of the constant campaign, in microphone order.
fn campaign_mics(_flight: &str) -> Vec<(f64, f64)> {
    constant_campaign()
        .microphones
        .iter()
        .map(|m| (m.x_m, m.y_m))
        .collect()
}

/// The offset predictor with every instant's support flown at a fuselage tilt from the
/// tip-path plane of `SUPPORT_TILT_DEG`.
struct SupportPitched;

const SUPPORT_TILT_DEG: f64 = -30.0;

impl FlyoverPredictor for SupportPitched {
    fn predict_flyover(
        &self,
        database: &Database,
        request: &FlyoverRequest,
    ) -> Result<PredictedFlyover, String> {
        let mut p = OffsetPredictor.predict_flyover(database, request)?;
        for s in &mut p.instants {
            s.support_state = Some(SupportState {
                tilt_deg: SUPPORT_TILT_DEG,
            });
        }
        Ok(p)
    }
}

#[test]
fn tilt_versus_support_changes_sign_between_ahead_and_behind() {
    // Every flyover's fuselage tilted above its support's (tilt > -30 deg): the variable is
    // the tilt difference times the forward component of the direction, positive towards
    // microphones ahead of the nose, negative behind. The tilt is the pitch attitude minus
    // the tip-path plane's pitch, flight-path angle plus alpha_TPP.
    let campaign = constant_campaign();
    let options = LooOptions {
        flights: vec!["S001".into(), "S002".into()],
        ..LooOptions::default()
    };
    let r = run_loo(campaign, &EffectList::seed(), &SupportPitched, &options).unwrap();
    let t = &r.table;
    let col = t.column(Variable::TiltVsSupportForeAft).unwrap();
    let pitch = t.column(Variable::PitchAttitude).unwrap();
    let gamma = t.column(Variable::FlightPathAngle).unwrap();
    let alpha = t.column(Variable::AlphaTpp).unwrap();
    let phi3 = t.column(Variable::Phi3).unwrap();
    let theta3 = t.column(Variable::Theta3).unwrap();
    let (mut ahead, mut behind) = (0, 0);
    for s in t.grain(Grain::La) {
        let tilt = s.value(pitch) - (s.value(gamma) + s.value(alpha));
        let difference = tilt - SUPPORT_TILT_DEG;
        assert!(difference > 0.0, "{difference}");
        let value = s.value(col);
        // e_H1 = sin(theta3) cos(phi3) (frames.rs).
        let e1 = s.value(theta3).to_radians().sin() * s.value(phi3).to_radians().cos();
        assert!(
            (value - difference * e1).abs() < 1e-6 * difference,
            "{value} vs {difference} x {e1}"
        );
        if e1 > 0.3 {
            assert!(value > 0.0);
            ahead += 1;
        } else if e1 < -0.3 {
            assert!(value < 0.0);
            behind += 1;
        }
    }
    assert!(ahead > 10 && behind > 10, "{ahead} {behind}");
    // Without a stated support the variable is undefined.
    let plain = run_loo(campaign, &EffectList::seed(), &OffsetPredictor, &options).unwrap();
    let c = plain.table.column(Variable::TiltVsSupportForeAft).unwrap();
    assert!(plain.table.samples.iter().all(|s| s.value(c).is_nan()));
}
