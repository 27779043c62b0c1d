//! `hemiprint inject`: known level changes on the hand-written fixture (2 flyovers,
//! 3 microphones), each checked against the change its definition gives by hand.

use crate::util;
use hemiprint::campaign::{Campaign, read_campaign};
use hemiprint::validation::injection::{LOW_ELEVATION_DEG, Shape};
use hemiprint::validation::{Injection, InjectionError, inject};

fn fixture() -> Campaign {
    read_campaign(&util::data("campaigns/clean"))
        .unwrap()
        .campaign
}

fn injection(text: &str) -> Injection {
    text.parse().unwrap()
}

/// `(flight, row, band, before, after)` for every band level of the two campaigns.
fn changes(a: &Campaign, b: &Campaign) -> Vec<(usize, usize, usize, f64, f64)> {
    let mut out = Vec::new();
    for (f, (fa, fb)) in a.flights.iter().zip(&b.flights).enumerate() {
        let nb = fa.levels.band_count;
        for (i, (va, vb)) in fa.levels.values.iter().zip(&fb.levels.values).enumerate() {
            out.push((f, i / nb, i % nb, f64::from(*va), f64::from(*vb)));
        }
    }
    out
}

#[test]
fn a_flight_level_driver_shifts_each_flyover_by_size_times_its_standard_score() {
    // Two flyovers at 15.0 and 8.5 degC: standard scores +1 and -1 (population deviation).
    let c = fixture();
    let (out, report) = inject(&c, &injection("temperature=0.5")).unwrap();
    assert!((report.driver_mean - 11.75).abs() < 1e-12);
    assert!((report.driver_sd - 3.25).abs() < 1e-12);
    let mut seen = 0;
    for (f, _, _, before, after) in changes(&c, &out) {
        if before.is_nan() {
            assert!(after.is_nan(), "a missing level stays missing");
        } else if before <= c.background_db {
            assert_eq!(after, before, "no data stays no data");
        } else {
            let expected = if c.flights[f].atmosphere.temperature_c > 11.75 {
                0.5
            } else {
                -0.5
            };
            assert!(
                (after - before - expected).abs() < 1e-4,
                "{before} -> {after}"
            );
            seen += 1;
        }
    }
    assert!(seen > 20 && seen == report.levels_changed);
    // Every band of a flyover moves alike: each SEL moves by exactly the shift.
    assert!((report.sel_shift_rms_db - 0.5).abs() < 1e-4, "{report:?}");
    assert!(report.sel_shift_mean_db.abs() < 0.5);
    assert_eq!(out.flights[0].track, c.flights[0].track);
}

#[test]
fn the_microphone_driver_gives_each_microphone_one_seeded_offset() {
    let c = fixture();
    let a = inject(&c, &injection("microphone=0.7")).unwrap().0;
    let b = inject(&c, &injection("microphone=0.7")).unwrap().0;
    // (Debug text: the fixture's missing level is a NaN, which `==` never matches.)
    assert_eq!(format!("{a:?}"), format!("{b:?}"), "deterministic");
    let other = inject(
        &c,
        &Injection {
            seed: 2,
            ..injection("microphone=0.7")
        },
    )
    .unwrap()
    .0;
    assert_ne!(
        format!("{a:?}"),
        format!("{other:?}"),
        "the seed draws other offsets"
    );
    // One offset per microphone, the same in both flyovers.
    let mut offset: Vec<Option<f64>> = vec![None; c.microphones.len()];
    for (f, row, _, before, after) in changes(&c, &a) {
        if before.is_finite() && before > c.background_db {
            let m = c.flights[f].levels.mic[row] as usize;
            let d = after - before;
            match offset[m] {
                None => offset[m] = Some(d),
                Some(o) => assert!((o - d).abs() < 1e-4, "microphone {m}: {o} and {d}"),
            }
        }
    }
    assert!(offset.iter().all(|o| o.is_some_and(|o| o != 0.0)));
}

#[test]
fn the_low_elevation_shape_weights_each_path_by_its_elevation() {
    // The fixture's recordings start after its tracks end: the hub is held at the last
    // track sample, so each microphone's elevation is fixed and computed here by hand.
    let c = fixture();
    let (out, _) = inject(&c, &injection("temperature=0.5@low-elevation")).unwrap();
    for (f, row, _, before, after) in changes(&c, &out) {
        if !(before.is_finite() && before > c.background_db) {
            continue;
        }
        let flight = &c.flights[f];
        let hub = flight.track.last().unwrap().position_m;
        let mic = &c.microphones[flight.levels.mic[row] as usize];
        let (dx, dy) = (mic.x_m - hub[0], mic.y_m - hub[1]);
        let dz = hub[2] - (mic.ground_z_m + mic.height_m);
        let elevation = dz.atan2(dx.hypot(dy)).to_degrees();
        let sign = if flight.atmosphere.temperature_c > 11.75 {
            1.0
        } else {
            -1.0
        };
        let expected = 0.5 * sign * (1.0 - elevation / LOW_ELEVATION_DEG).clamp(0.0, 1.0);
        assert!(
            (after - before - expected).abs() < 1e-4,
            "flight {f} row {row}: elevation {elevation:.2} deg, {before} -> {after}, expected {expected:+.4}"
        );
    }
    assert_eq!(Shape::LowElevation.weight(LOW_ELEVATION_DEG), 0.0);
}

#[test]
fn a_driver_that_does_not_vary_is_refused() {
    let mut c = fixture();
    for f in &mut c.flights {
        f.mass_kg = 2500.0;
    }
    match inject(&c, &injection("mass=0.5")) {
        Err(e @ InjectionError::Constant { .. }) => assert!(e.to_string().contains("mass"), "{e}"),
        other => panic!("expected a refusal, got {other:?}"),
    }
    // Another driver of the same campaign still works.
    assert!(inject(&c, &injection("humidity=0.5")).is_ok());
}

#[test]
fn the_command_writes_a_new_campaign_that_reads_back_and_never_overwrites() {
    let tmp = tempfile::tempdir().unwrap();
    let out = tmp.path().join("injected");
    let campaign = util::data("campaigns/clean");
    let run = |effect: &str, out: &std::path::Path| {
        util::hemiprint(
            tmp.path(),
            &[
                "inject",
                campaign.to_str().unwrap(),
                "--effect",
                effect,
                "--out",
                out.to_str().unwrap(),
            ],
        )
    };
    let o = run("humidity=0.4", &out);
    assert!(o.status.success(), "{}", String::from_utf8_lossy(&o.stderr));
    let text = String::from_utf8_lossy(&o.stdout);
    assert!(
        text.contains("SEL change over 5 (flyover, microphone) pairs: rms 0.40 dB"),
        "{text}"
    );
    let back = read_campaign(&out).unwrap().campaign;
    let (expected, _) = inject(&fixture(), &injection("humidity=0.4")).unwrap();
    assert_eq!(back.name, "clean fixture + injected humidity=0.4");
    for (a, b) in back.flights.iter().zip(&expected.flights) {
        for (x, y) in a.levels.values.iter().zip(&b.levels.values) {
            assert!(
                x.is_nan() && y.is_nan() || (x - y).abs() <= 0.0051,
                "{x} vs {y}"
            );
        }
    }
    // A second run into the same folder is refused and leaves it as it was.
    let before = std::fs::read_to_string(out.join("campaign.toml")).unwrap();
    let o = run("humidity=0.9", &out);
    assert!(!o.status.success());
    assert_eq!(
        std::fs::read_to_string(out.join("campaign.toml")).unwrap(),
        before
    );
    // A bad injection names itself and writes nothing.
    let other = tmp.path().join("never");
    let o = run("colour=1", &other);
    assert!(!o.status.success());
    assert!(String::from_utf8_lossy(&o.stderr).contains("colour=1"));
    assert!(!other.exists());
}

#[test]
fn the_ground_flight_driver_moves_one_ground_label_by_one_deviate_per_flyover() {
    // The fixture's three microphones stand on three labels, one each: the most populated
    // label is then the first met, the first microphone's.
    let c = fixture();
    let target = c.microphones[0].ground.label();
    let (a, report) = inject(&c, &injection("ground-flight=0.6")).unwrap();
    let again = inject(&c, &injection("ground-flight=0.6")).unwrap().0;
    assert_eq!(format!("{a:?}"), format!("{again:?}"), "deterministic");
    // One offset per flyover at the target's microphones, none at the others.
    let mut offset: Vec<Option<f64>> = vec![None; c.flights.len()];
    for (f, row, _, before, after) in changes(&c, &a) {
        if !(before.is_finite() && before > c.background_db) {
            continue;
        }
        let m = c.flights[f].levels.mic[row] as usize;
        let d = after - before;
        if c.microphones[m].ground.label() != target {
            assert_eq!(d, 0.0, "microphone {m} is not on {target}");
            continue;
        }
        match offset[f] {
            None => offset[f] = Some(d),
            Some(o) => assert!((o - d).abs() < 1e-4, "flyover {f}: {o} and {d}"),
        }
    }
    let [Some(o0), Some(o1)] = [offset[0], offset[1]] else {
        panic!("both flyovers move: {offset:?}");
    };
    assert!(o0 != 0.0 && o1 != 0.0 && o0 != o1, "{o0} {o1}");
    assert!(report.levels_changed > 0);
}
