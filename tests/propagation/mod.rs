//! The propagation path and the effect catalog: analytic cases and the standards' tables.

use crate::util;
use hemiprint::acoustics::bands::{Band, BandGrid};
use hemiprint::domain::{
    Atmosphere, CONCRETE_FLOW_RESISTIVITY_KPA_S_M2, GRASS_FLOW_RESISTIVITY_KPA_S_M2, Wind,
};
use hemiprint::effects::{EffectList, PropagationSetup};
use hemiprint::propagation::{PathGeometry, Propagator};
use nalgebra::Vector3;

const GROUNDS: [f64; 2] = [
    GRASS_FLOW_RESISTIVITY_KPA_S_M2,
    CONCRETE_FLOW_RESISTIVITY_KPA_S_M2,
];

fn propagator(effects: &str, atmosphere: &Atmosphere, bands: &BandGrid) -> Propagator {
    let wind = Wind::default();
    let setup = PropagationSetup {
        bands,
        atmosphere,
        wind: &wind,
        flow_resistivities_kpa_s_m2: &GROUNDS,
    };
    EffectList::parse(effects)
        .unwrap()
        .propagator(&setup)
        .unwrap()
}

fn path(
    source: [f64; 3],
    velocity: [f64; 3],
    observer: [f64; 3],
    height: f64,
    sigma: f64,
) -> PathGeometry {
    PathGeometry::new(
        Vector3::from(source),
        Vector3::from(velocity),
        Vector3::from(observer),
        height,
        sigma,
    )
}

#[test]
fn spherical_spreading_is_20_log_r() {
    let bands = BandGrid::standard_50_to_10k();
    let p = propagator("spherical-spreading", &Atmosphere::default(), &bands);
    for r in [10.0, 150.0, 1234.5] {
        let t = p.terms(&path([0.0, 0.0, r], [0.0; 3], [0.0; 3], 0.0, 200.0));
        for l in &t.level_db {
            assert!((l + 20.0 * r.log10()).abs() < 1e-9);
        }
    }
}

#[test]
fn absorption_over_1_km_matches_iso_9613_1_table_1() {
    // ISO 9613-1:1993 Table 1 at 20 °C, 70 % RH: 1 kHz 4.98 dB/km, 125 Hz 0.339 dB/km;
    // at 10 °C, 70 %: 4 kHz 32.8 dB/km (tests/data/iso_9613_1_1993_table1.csv). A
    // horizontal 1 km path 1.2 m above the ground; the table's 3 significant figures.
    let bands = BandGrid::standard_50_to_10k();
    for (t_c, nominal, expected_db) in [
        (20.0, 1000.0, 4.98),
        (20.0, 125.0, 0.339),
        (10.0, 4000.0, 32.8),
    ] {
        let atm = Atmosphere {
            temperature_c: t_c,
            relative_humidity_pct: 70.0,
            pressure_kpa: 101.325,
            temperature_lapse_k_per_m: 0.0,
        };
        let p = propagator("atmospheric-absorption", &atm, &bands);
        let t = p.terms(&path(
            [0.0, 0.0, 1.2],
            [0.0; 3],
            [1000.0, 0.0, 1.2],
            1.2,
            200.0,
        ));
        let b = bands
            .position(Band::from_nominal_hz(nominal).unwrap())
            .unwrap();
        let loss = -t.level_db[b];
        assert!(
            (loss - expected_db).abs() <= 0.006 * expected_db,
            "{t_c} C {nominal} Hz: {loss} vs {expected_db}"
        );
    }
}

#[test]
fn ground_board_over_concrete_doubles_pressure_at_low_frequency() {
    // A ground-board microphone (1 cm) under a source 150 m up over rigid-like concrete:
    // direct and reflected waves add in phase, +6.02 dB, at low frequency.
    let bands = BandGrid::standard_50_to_10k();
    let p = propagator("ground-reflection", &Atmosphere::default(), &bands);
    let t = p.terms(&path(
        [30.0, 0.0, 150.0],
        [0.0; 3],
        [0.0, 0.0, 0.01],
        0.01,
        CONCRETE_FLOW_RESISTIVITY_KPA_S_M2,
    ));
    for l in &t.level_db[..8] {
        assert!((l - 6.02).abs() < 0.1, "{l}");
    }
}

#[test]
fn doppler_moves_a_tone_one_band_up_for_an_approaching_source() {
    // D = G^(1/3) (one band) when 1 - 1/D = M_r: a source approaching head-on at that Mach
    // number moves all of the 1 kHz band's energy into the 1.25 kHz band.
    let bands = BandGrid::standard_50_to_10k();
    let atm = Atmosphere::default();
    let p = propagator("doppler", &atm, &bands);
    let one_band = 10f64.powf(0.1);
    let c = atm.speed_of_sound_m_s_at(0.5 * 100.0);
    let mach = 1.0 - 1.0 / one_band;
    let t = p.terms(&path(
        [-100.0, 0.0, 0.0],
        [mach * c, 0.0, 0.0],
        [0.0, 0.0, 0.0],
        0.0,
        200.0,
    ));
    assert!(
        (t.doppler_factor - one_band).abs() < 1e-6,
        "{}",
        t.doppler_factor
    );
    let k = bands
        .position(Band::from_nominal_hz(1000.0).unwrap())
        .unwrap();
    let mut emitted = vec![f64::NAN; bands.len()];
    emitted.iter_mut().for_each(|l| *l = 0.0);
    emitted[k] = 90.0;
    let received = p.forward(&emitted, &t);
    assert!(
        (received[k + 1] - 90.0).abs() < 0.01,
        "{:?}",
        &received[k - 1..k + 3]
    );
    assert!(received[k] < 10.0);
}

#[test]
fn back_then_forward_reproduces_the_measurement_without_doppler() {
    let bands = BandGrid::standard_50_to_10k();
    let atm = Atmosphere {
        temperature_lapse_k_per_m: -0.0065,
        ..Atmosphere::default()
    };
    let p = propagator("seed,-doppler", &atm, &bands);
    let measured: Vec<f64> = (0..bands.len())
        .map(|i| 60.0 + 3.0 * (i as f64 * 0.7).sin())
        .collect();
    for (src, h, sigma) in [
        ([-400.0, 50.0, 120.0], 0.01, 200.0),
        ([100.0, -20.0, 300.0], 1.2, 200000.0),
    ] {
        let t = p.terms(&path(src, [50.0, 0.0, -5.0], [0.0, 0.0, h], h, sigma));
        let back = p.backward(&measured, &t);
        let again = p.forward(&back, &t);
        for (a, b) in again.iter().zip(&measured) {
            assert!((a - b).abs() < 1e-9);
        }
        // The 1 m level is far above the received one (spreading alone is > 40 dB).
        assert!(back.iter().zip(&measured).all(|(b, m)| b - m > 40.0));
    }
}

#[test]
fn back_then_forward_through_doppler_keeps_sloped_spectra_within_0_15_db() {
    // Band re-mapping smooths (THEORY.md 3.4): it assumes each band's energy uniform per Hz,
    // so a band spectrum falling 0.8 dB per band (1.8 dB per band in energy per Hz) comes
    // back from D = 1.19 and 1/D with errors of up to 0.11 dB (measured); the bound is 0.15.
    // Absorption is left out: removing it first bends the 1 m spectrum up steeply at high
    // frequency, and the re-mapping of a curved spectrum errs more (0.19 dB at 4 kHz here),
    // which is why the database keeps each sample's own Doppler factor (THEORY.md 3.4).
    let bands = BandGrid::standard_50_to_10k();
    let p = propagator(
        "seed,-atmospheric-absorption",
        &Atmosphere::default(),
        &bands,
    );
    let measured: Vec<f64> = (0..bands.len())
        .map(|i| 75.0 - 0.8 * i as f64 + 0.02 * (i as f64 - 10.0).powi(2))
        .collect();
    let t = p.terms(&path(
        [-300.0, 0.0, 150.0],
        [60.0, 0.0, 0.0],
        [0.0, 0.0, 0.01],
        0.01,
        200.0,
    ));
    assert!(t.doppler_factor > 1.15);
    let again = p.forward(&p.backward(&measured, &t), &t);
    for (a, b) in again.iter().zip(&measured) {
        assert!((a - b).abs() < 0.15, "{a} vs {b}");
    }
}

#[test]
fn no_effects_is_the_identity() {
    let bands = BandGrid::standard_50_to_10k();
    let p = propagator("none", &Atmosphere::default(), &bands);
    let t = p.terms(&path(
        [0.0, 0.0, 100.0],
        [50.0, 0.0, 0.0],
        [100.0, 0.0, 0.0],
        0.0,
        200.0,
    ));
    let levels: Vec<f64> = (0..bands.len()).map(|i| 50.0 + i as f64).collect();
    assert_eq!(p.forward(&levels, &t), levels);
    assert_eq!(t.doppler_factor, 1.0);
}

#[test]
fn propagate_cli_json_is_stable_and_help_names_units() {
    let dir = std::env::temp_dir();
    let out = util::hemiprint(
        &dir,
        &[
            "propagate",
            "--source",
            "-300,0,150",
            "--velocity",
            "60,0,0",
            "--json",
        ],
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    assert_eq!(v["schema"], "hemiprint-propagate/1");
    assert_eq!(v["bands"].as_array().unwrap().len(), 24);
    let d = v["distance_m"].as_f64().unwrap();
    assert!((d - (300.0f64.powi(2) + 149.99f64.powi(2)).sqrt()).abs() < 1e-6);
    assert!(v["doppler_factor"].as_f64().unwrap() > 1.1);
    let help = util::hemiprint(&dir, &["propagate", "--help"]);
    let text = String::from_utf8_lossy(&help.stdout);
    for unit in ["in m", "m/s", "kPa", "Celsius", "percent", "dB"] {
        assert!(text.contains(unit), "help lacks `{unit}`");
    }
    let bad = util::hemiprint(&dir, &["propagate", "--ground", "sand"]);
    assert!(!bad.status.success());
    assert!(String::from_utf8_lossy(&bad.stderr).contains("sand"));
}

/// A default calculator input: source 150 m above a microphone on grass, flat 100 dB.
fn calculator_input() -> hemiprint::app::PropagationInput {
    let bands = hemiprint::acoustics::bands::BandGrid::standard_50_to_10k();
    let n = bands.len();
    hemiprint::app::PropagationInput {
        source_m: nalgebra::Vector3::new(0.0, 0.0, 150.0),
        source_velocity_m_s: nalgebra::Vector3::zeros(),
        observer_xy_m: [0.0, 0.0],
        observer_ground_z_m: 0.0,
        observer_height_m: 1.2,
        ground: hemiprint::domain::Ground::Grass,
        atmosphere: hemiprint::domain::Atmosphere::default(),
        wind: hemiprint::domain::Wind::default(),
        bands,
        emitted_db: vec![100.0; n],
    }
}

#[test]
fn the_calculator_refuses_inputs_that_printed_nan() {
    use hemiprint::app::{PropagateError, calculate};
    let effects = EffectList::parse("seed").unwrap();
    assert!(calculate(&calculator_input(), &effects).is_ok());
    // A source on the microphone.
    let mut on_mic = calculator_input();
    on_mic.source_m = nalgebra::Vector3::new(0.0, 0.0, 1.2);
    let e = calculate(&on_mic, &effects).unwrap_err();
    assert!(
        matches!(e, PropagateError::TooClose { distance_m } if distance_m == 0.0),
        "{e}"
    );
    // A NaN level.
    let mut nan = calculator_input();
    nan.emitted_db[3] = f64::NAN;
    let e = calculate(&nan, &effects).unwrap_err();
    assert!(matches!(e, PropagateError::Input { .. }), "{e}");
    assert!(e.to_string().starts_with("emitted level NaN"), "{e}");
    // The speed of sound, and half of it; just below half is a result with finite levels.
    let c = calculator_input().atmosphere.speed_of_sound_m_s();
    for speed in [c, 0.5 * c] {
        let mut fast = calculator_input();
        fast.source_velocity_m_s = nalgebra::Vector3::new(speed, 0.0, 0.0);
        let e = calculate(&fast, &effects).unwrap_err();
        assert!(matches!(e, PropagateError::TooFast { .. }), "{e}");
    }
    let mut fast = calculator_input();
    fast.source_m = nalgebra::Vector3::new(-300.0, 0.0, 150.0);
    fast.source_velocity_m_s = nalgebra::Vector3::new(0.49 * c, 0.0, 0.0);
    let r = calculate(&fast, &effects).unwrap();
    assert!(r.bands.iter().all(|b| b.received_db.is_finite()));
}

#[test]
fn propagate_cli_says_what_is_wrong_instead_of_printing_nan() {
    let dir = std::env::temp_dir();
    for (args, says) in [
        (
            &["--source", "0,0,0.01", "--observer", "0,0"][..],
            "from the microphone: expected at least 1 m",
        ),
        (&["--flat-db", "nan"][..], "emitted level NaN"),
        (&["--velocity", "340.3,0,0"][..], "expected below Mach 0.5"),
        (&["--wind-speed", "nan"][..], "wind NaN m/s"),
    ] {
        let out = util::hemiprint(&dir, &[&["propagate"][..], args].concat());
        let stderr = String::from_utf8_lossy(&out.stderr);
        let stdout = String::from_utf8_lossy(&out.stdout);
        assert!(!out.status.success(), "{args:?} accepted: {stdout}");
        assert!(stderr.contains(says), "{args:?}: {stderr}");
        assert!(!stdout.contains("NaN"), "{stdout}");
    }
}
