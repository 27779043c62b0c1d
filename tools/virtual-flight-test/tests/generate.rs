//! The generator's integration tests: format conformance, determinism, sanity against the
//! real aircraft, and one test per truth effect asserting the direction its physics says.
//! Run with `cargo test --release -p virtual-flight-test` (the source physics is slow
//! without optimisation).

use hemiprint::acoustics::levels::{energy_sum_db, sel_db};
use hemiprint::acoustics::weighting::band_a_weighting_db;
use hemiprint::campaign::{Campaign, Flight, read_campaign, write_campaign};
use std::path::{Path, PathBuf};
use virtual_flight_test::kinematics::Manoeuvre;
use virtual_flight_test::layout::{LayoutSpec, MicrophoneSpec};
use virtual_flight_test::spec::{CampaignSpec, Family};
use virtual_flight_test::{generate, spec::Realism};

fn specs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("specs")
}

fn small() -> CampaignSpec {
    CampaignSpec::read(&specs_dir().join("small.toml")).unwrap()
}

fn files_under(dir: &Path) -> Vec<(PathBuf, Vec<u8>)> {
    let mut out = Vec::new();
    let mut stack = vec![dir.to_path_buf()];
    while let Some(d) = stack.pop() {
        for e in std::fs::read_dir(&d).unwrap() {
            let p = e.unwrap().path();
            if p.is_dir() {
                stack.push(p);
            } else {
                out.push((
                    p.strip_prefix(dir).unwrap().to_path_buf(),
                    std::fs::read(&p).unwrap(),
                ));
            }
        }
    }
    out.sort();
    out
}

/// A quiet spec: no scatter, no drop-outs, no tracking noise, still air unless changed.
fn quiet(mics: Vec<MicrophoneSpec>, families: Vec<Family>) -> CampaignSpec {
    let mut s = small();
    s.microphones = LayoutSpec::List { microphones: mics };
    s.realism = Realism {
        level_scatter_db: 0.0,
        flight_scatter_db: 0.0,
        tracking_noise_m: 0.0,
        attitude_noise_deg: 0.0,
        dropout_probability: 0.0,
        ..Realism::default()
    };
    s.conditions.wind_speed_m_s = [0.0, 0.0];
    s.conditions.mass_kg = [2700.0, 2700.0];
    s.conditions.temperature_c = [15.0, 15.0];
    s.conditions.humidity_pct = [70.0, 70.0];
    s.conditions.lapse_k_per_m = [0.0, 0.0];
    s.families = families;
    s
}

fn mic(id: &str, x: f64, y: f64, height: f64, ground: &str) -> MicrophoneSpec {
    MicrophoneSpec {
        id: id.into(),
        x_m: x,
        y_m: y,
        height_m: height,
        ground: ground.into(),
    }
}

fn family(name: &str, speed: f64, gamma: f64, heading: f64, half: f64) -> Family {
    Family {
        name: name.into(),
        speeds_m_s: vec![speed],
        path_angles_deg: vec![gamma],
        accelerations_g: vec![0.0],
        heights_m: vec![150.0],
        headings_deg: vec![heading],
        lateral_offsets_m: vec![0.0],
        manoeuvres: vec![],
        half_length_m: half,
        mass_kg: None,
    }
}

/// (t, LA) of microphone `m` in flight `f`.
fn la_history(c: &Campaign, f: &Flight, m: usize) -> (Vec<f64>, Vec<f64>) {
    let aw = band_a_weighting_db(&c.bands);
    let (mut t, mut la) = (Vec::new(), Vec::new());
    for i in 0..f.levels.len() {
        if f.levels.mic[i] as usize != m {
            continue;
        }
        let row: Vec<f64> = f
            .levels
            .row(i)
            .iter()
            .zip(&aw)
            .filter(|(v, _)| v.is_finite())
            .map(|(v, a)| *v as f64 + a)
            .collect();
        t.push(f.levels.t_s[i]);
        la.push(energy_sum_db(&row));
    }
    (t, la)
}

/// Energy-mean band levels of microphone `m` over its rows, per band.
fn mean_bands(f: &Flight, m: usize) -> Vec<f64> {
    let nb = f.levels.band_count;
    let mut acc = vec![0.0; nb];
    let mut n = 0.0;
    for i in 0..f.levels.len() {
        if f.levels.mic[i] as usize == m {
            for (a, v) in acc.iter_mut().zip(f.levels.row(i)) {
                *a += 10f64.powf(*v as f64 / 10.0);
            }
            n += 1.0;
        }
    }
    acc.iter().map(|a| 10.0 * (a / n).log10()).collect()
}

#[test]
fn small_spec_reads_back_and_round_trips_byte_for_byte() {
    let t0 = std::time::Instant::now();
    let campaign = generate(&small(), |_| {}).unwrap();
    eprintln!(
        "small spec generated in {:.1} s",
        t0.elapsed().as_secs_f64()
    );
    assert_eq!(campaign.flights.len(), 12);
    assert_eq!(campaign.microphones.len(), 12);
    let tmp = tempfile::tempdir().unwrap();
    let a = tmp.path().join("a");
    write_campaign(&campaign, &a).unwrap();
    let read = read_campaign(&a).unwrap();
    assert!(read.warnings.is_empty(), "{:?}", read.warnings);
    assert_eq!(read.campaign.flights.len(), 12);
    for f in &read.campaign.flights {
        assert!(f.levels.len() > 100, "{} has {} rows", f.id, f.levels.len());
    }
    let b = tmp.path().join("b");
    write_campaign(&read.campaign, &b).unwrap();
    let (fa, fb) = (files_under(&a), files_under(&b));
    assert_eq!(fa.len(), fb.len());
    for ((pa, da), (pb, db)) in fa.iter().zip(&fb) {
        assert_eq!(pa, pb);
        assert!(da == db, "{} differs after the round trip", pa.display());
    }
    // The independent format checker (the shared one, copied with its provenance into
    // hemiprint's test data); skipped only where python3 is missing.
    let checker = Path::new(env!("CARGO_MANIFEST_DIR"))
        .join("../../tests/data/campaigns/check-campaign-format");
    let python = std::process::Command::new("python3")
        .arg("--version")
        .output();
    if checker.exists() && python.is_ok() {
        let out = std::process::Command::new("python3")
            .arg(&checker)
            .arg(&a)
            .output()
            .unwrap();
        assert!(
            out.status.success(),
            "{}",
            String::from_utf8_lossy(&out.stdout)
        );
    }
}

#[test]
fn same_seed_gives_identical_bytes_at_one_and_two_threads() {
    let mut spec = small();
    spec.families.truncate(2);
    spec.families[0].speeds_m_s.truncate(1);
    spec.families[1].speeds_m_s.truncate(1);
    let run = |threads: usize| {
        let pool = rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap();
        let c = pool.install(|| generate(&spec, |_| {}).unwrap());
        let tmp = tempfile::tempdir().unwrap();
        let d = tmp.path().join("c");
        write_campaign(&c, &d).unwrap();
        (files_under(&d), tmp)
    };
    let (one, _t1) = run(1);
    let (two, _t2) = run(2);
    assert_eq!(one.len(), two.len());
    for ((pa, da), (_, db)) in one.iter().zip(&two) {
        assert!(da == db, "{} differs between 1 and 2 threads", pa.display());
    }
}

/// ICAO Annex 16 Vol. I Chapter 11 overflight: 150 m, 1.2 m microphone over grass. The
/// SEL stays below the Chapter 11 limit at the flight's mass (11.4.2: 82 dB SEL up to
/// 1 417 kg, plus 3 dB per doubling of mass). No measured level flyover of the EC135 is at
/// hand to bound it from below: with the wake and broadband calibrated on NORAH2's measured
/// EC135 approach (rotor-radiation, `CALIBRATED_VORTEX_STRENGTH_GAMMA_0`) the level flight
/// is carried by broadband below the track (THEORY.md section 7).
#[test]
fn ec135_like_level_flyover_sel_is_below_the_chapter_11_limit() {
    let spec = quiet(
        vec![
            mic("POLE", 0.0, 0.0, 1.2, "grass"),
            mic("BOARD", 0.0, 0.0, 0.01, "grass"),
        ],
        vec![family("level", 60.0, 0.0, 90.0, 1000.0)],
    );
    let c = generate(&spec, |_| {}).unwrap();
    let f = &c.flights[0];
    let (t, la) = la_history(&c, f, 0);
    let sel = sel_db(&t, &la);
    let (tb, lab) = la_history(&c, f, 1);
    let sel_board = sel_db(&tb, &lab);
    let lamax = la.iter().cloned().fold(f64::MIN, f64::max);
    eprintln!(
        "level 60 m/s at 150 m: SEL {sel:.1} dB(A) (1.2 m pole), {sel_board:.1} (ground board), LAmax {lamax:.1}"
    );
    let limit = 82.0 + 3.0 * (f.mass_kg / 1417.0).log2();
    assert!(
        sel < limit,
        "SEL {sel:.1} dB(A), Chapter 11 limit {limit:.1}"
    );
}

#[test]
fn six_degree_descent_is_louder_forward_down_than_level_flight_by_bvi() {
    // Eastbound: the advancing side of the clockwise (seen from above) main rotor is port,
    // north of the track, where BVI radiates forward-down (THEORY-source.md).
    let spec = quiet(
        vec![
            mic("C", 0.0, 0.0, 1.2, "grass"),
            mic("PORT", 0.0, 150.0, 1.2, "grass"),
            mic("STBD", 0.0, -150.0, 1.2, "grass"),
        ],
        vec![
            family("level", 55.0, 0.0, 90.0, 800.0),
            family("descent", 55.0, -6.0, 90.0, 800.0),
        ],
    );
    let c = generate(&spec, |_| {}).unwrap();
    // Approach side: the helicopter 100-300 m before the microphone (forward-down
    // directions: theta3 about 45-65 deg, phi3 -55 to -25 deg at the port microphone).
    let approach = |f: &Flight, m: usize| {
        let (t, la) = la_history(&c, f, m);
        let t_over = f
            .track
            .iter()
            .min_by(|a, b| a.position_m[0].abs().total_cmp(&b.position_m[0].abs()))
            .unwrap()
            .t_s;
        let sel: Vec<f64> = t
            .iter()
            .zip(&la)
            .filter(|(t, _)| **t > t_over - 300.0 / 55.0 && **t < t_over - 100.0 / 55.0)
            .map(|(_, l)| *l)
            .collect();
        hemiprint::acoustics::levels::energy_mean_db(&sel)
    };
    for (m, name) in [(0, "centre"), (1, "port"), (2, "starboard")] {
        let (level, descent) = (approach(&c.flights[0], m), approach(&c.flights[1], m));
        eprintln!("forward-down LA at {name}: level {level:.1}, 6 deg descent {descent:.1}");
    }
    let (level, descent) = (approach(&c.flights[0], 1), approach(&c.flights[1], 1));
    assert!(
        descent > level + 3.0,
        "level {level:.1} vs descent {descent:.1}"
    );
}

fn two_runs(mut spec: CampaignSpec, change: impl Fn(&mut CampaignSpec)) -> (Campaign, Campaign) {
    let a = generate(&spec, |_| {}).unwrap();
    change(&mut spec);
    let b = generate(&spec, |_| {}).unwrap();
    (a, b)
}

#[test]
fn mic_calibration_shifts_only_each_microphone_by_its_offset() {
    let spec = quiet(
        vec![
            mic("A", 0.0, 0.0, 0.01, "grass"),
            mic("B", 0.0, 100.0, 0.01, "grass"),
        ],
        vec![family("level", 60.0, 0.0, 90.0, 500.0)],
    );
    let (a, b) = two_runs(spec, |s| s.truth.mic_calibration_db = 1.0);
    let (fa, fb) = (&a.flights[0], &b.flights[0]);
    assert_eq!(fa.levels.len(), fb.levels.len());
    let mut offsets = [Vec::new(), Vec::new()];
    for i in 0..fa.levels.len() {
        for (x, y) in fa.levels.row(i).iter().zip(fb.levels.row(i)) {
            if *x > 60.0 {
                offsets[fa.levels.mic[i] as usize].push((y - x) as f64);
            }
        }
    }
    let spread = |v: &[f64]| {
        let m = v.iter().sum::<f64>() / v.len() as f64;
        (m, v.iter().map(|x| (x - m).abs()).fold(0.0, f64::max))
    };
    let (ma, sa) = spread(&offsets[0]);
    let (mb, sb) = spread(&offsets[1]);
    eprintln!("calibration offsets: A {ma:.2} dB (spread {sa:.3}), B {mb:.2} dB (spread {sb:.3})");
    assert!(sa < 0.03 && sb < 0.03, "offset not constant per microphone");
    assert!((ma - mb).abs() > 0.05, "both microphones shifted alike");
    assert!(ma.abs() > 0.01 || mb.abs() > 0.01);
}

#[test]
fn ground_reflection_adds_about_6_db_at_a_ground_board_at_low_frequency() {
    let spec = quiet(
        vec![mic("A", 0.0, 0.0, 0.01, "concrete")],
        vec![family("level", 60.0, 0.0, 90.0, 500.0)],
    );
    let (on, off) = two_runs(spec, |s| s.truth.ground_reflection = false);
    let (a, b) = (
        mean_bands(&on.flights[0], 0),
        mean_bands(&off.flights[0], 0),
    );
    // Bands 100-500 Hz (indices 3-10 of 50 Hz..10 kHz).
    for k in 3..=10 {
        let d = a[k] - b[k];
        assert!((d - 6.02).abs() < 0.3, "band {k}: ground gain {d:.2} dB");
    }
}

#[test]
fn wind_refraction_makes_downwind_louder_than_upwind_at_long_range() {
    // Flight northbound over x = 0; wind from the west (blowing east, +x) with shear.
    let mut spec = quiet(
        vec![
            mic("DOWN", 1200.0, 0.0, 1.2, "grass"),
            mic("UP", -1200.0, 0.0, 1.2, "grass"),
        ],
        vec![family("level", 60.0, 0.0, 0.0, 600.0)],
    );
    spec.conditions.wind_speed_m_s = [8.0, 8.0];
    spec.conditions.wind_from_deg = [270.0, 270.0];
    spec.conditions.shear_exponent = [0.2, 0.2];
    spec.truth.wind_trim = false; // keep the source identical on both sides
    let (straight, curved) = two_runs(spec, |s| s.truth.wind_refraction = true);
    let peak = |c: &Campaign, m: usize| {
        let (_, la) = la_history(c, &c.flights[0], m);
        la.iter().cloned().fold(f64::MIN, f64::max)
    };
    let d_down = peak(&curved, 0) - peak(&straight, 0);
    let d_up = peak(&curved, 1) - peak(&straight, 1);
    eprintln!("refraction: downwind {d_down:+.2} dB, upwind {d_up:+.2} dB (LAmax change)");
    assert!(d_down > d_up + 1.0, "down {d_down:.2} up {d_up:.2}");
}

#[test]
fn humidity_drift_changes_high_bands_not_low_bands() {
    let mut spec = quiet(
        vec![mic("FAR", 0.0, 400.0, 1.2, "grass")],
        vec![family("level", 60.0, 0.0, 90.0, 500.0)],
    );
    spec.conditions.humidity_pct = [20.0, 20.0];
    spec.conditions.temperature_c = [25.0, 25.0];
    let (a, b) = two_runs(spec, |s| s.truth.humidity_drift_pct = 30.0);
    let (la, lb) = (mean_bands(&a.flights[0], 0), mean_bands(&b.flights[0], 0));
    let diffs: Vec<String> = la
        .iter()
        .zip(&lb)
        .map(|(x, y)| format!("{:.2}", y - x))
        .collect();
    eprintln!("humidity drift, per band change: {}", diffs.join(" "));
    let low = (la[3] - lb[3]).abs(); // 100 Hz
    let high = (la[16] - lb[16]).abs(); // 2 kHz
    assert!(low < 0.05, "{low}");
    assert!(high > 0.3, "{high}");
}

#[test]
fn transient_wake_changes_levels_only_during_the_manoeuvre() {
    let mut fam = family("pitch-up", 60.0, 0.0, 90.0, 700.0);
    fam.manoeuvres = vec![Manoeuvre::PitchUp {
        peak_g: 0.25,
        duration_s: 1.5,
        start_s: -2.0,
    }];
    let spec = quiet(vec![mic("C", 0.0, 0.0, 1.2, "grass")], vec![fam]);
    let (dynamic, steady) = two_runs(spec, |s| s.truth.transient_wake = false);
    let (t, a) = la_history(&dynamic, &dynamic.flights[0], 0);
    let (_, b) = la_history(&steady, &steady.flights[0], 0);
    let t_over = dynamic.flights[0]
        .track
        .iter()
        .min_by(|p, q| p.position_m[0].abs().total_cmp(&q.position_m[0].abs()))
        .unwrap()
        .t_s;
    let (mut inside, mut outside) = (0.0f64, 0.0f64);
    for ((t, x), y) in t.iter().zip(&a).zip(&b) {
        let d = (x - y).abs();
        // Emission during the manoeuvre reaches the microphone within about 1 s.
        if *t > t_over - 2.5 && *t < t_over + 1.5 {
            inside = inside.max(d);
        } else if *t < t_over - 6.0 || *t > t_over + 6.0 {
            outside = outside.max(d);
        }
    }
    eprintln!(
        "transient wake: max |dLA| {inside:.2} dB during, {outside:.3} dB away from the manoeuvre"
    );
    // Away from the manoeuvre both runs have the same (steady) physics; what remains is
    // the emission field's interpolation between differently placed state nodes (the TPP
    // rates open nodes only with the transient wake), about 0.3 dB (README "Speed").
    // During it the BVI moves by more than 1 dB in LA (1.3 dB with the calibrated wake).
    assert!(inside > 1.0, "{inside}");
    assert!(outside < 0.5, "{outside}");
}

#[test]
fn sideslip_holds_the_nose_on_the_track_while_the_rotor_pattern_follows_the_air() {
    let mut spec = quiet(
        vec![
            mic("C", 0.0, 0.0, 1.2, "grass"),
            mic("S", 0.0, 150.0, 1.2, "grass"),
        ],
        vec![family("level", 50.0, 0.0, 90.0, 500.0)],
    );
    spec.conditions.wind_speed_m_s = [8.0, 8.0];
    spec.conditions.wind_from_deg = [0.0, 0.0]; // from the north: crosswind from the left
    spec.conditions.shear_exponent = [0.0, 0.0];
    let (crab, slip) = two_runs(spec, |s| s.truth.sideslip = true);
    let h = |c: &Campaign| c.flights[0].track[c.flights[0].track.len() / 2].heading_deg;
    eprintln!("heading: crab {:.1}, sideslip {:.1}", h(&crab), h(&slip));
    assert!((h(&slip) - 90.0).abs() < 0.5);
    assert!((h(&crab) - 90.0).abs() > 5.0);
    let (a, b) = (
        mean_bands(&crab.flights[0], 1),
        mean_bands(&slip.flights[0], 1),
    );
    let diffs: Vec<String> = a
        .iter()
        .zip(&b)
        .map(|(x, y)| format!("{:.2}", y - x))
        .collect();
    eprintln!("sideslip, per band change at S: {}", diffs.join(" "));
    // The main rotor's pattern follows the air, not the fuselage: on the ground the levels
    // hardly change (the tail-rotor terms are small next to the main rotor here), while the
    // body-frame direction the model will attribute them to is turned by the crab angle.
    let max = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (y - x).abs())
        .fold(0.0, f64::max);
    assert!(max < 1.0, "{max}");
}

#[test]
fn wind_trim_changes_the_rotor_state_in_a_headwind() {
    let mut spec = quiet(
        vec![mic("C", 0.0, 0.0, 1.2, "grass")],
        vec![family("level", 45.0, 0.0, 90.0, 500.0)],
    );
    spec.conditions.wind_speed_m_s = [10.0, 10.0];
    spec.conditions.wind_from_deg = [90.0, 90.0]; // headwind for an eastbound flight
    spec.conditions.shear_exponent = [0.0, 0.0];
    let (with, without) = two_runs(spec, |s| s.truth.wind_trim = false);
    let (a, b) = (
        mean_bands(&with.flights[0], 0),
        mean_bands(&without.flights[0], 0),
    );
    let max = a
        .iter()
        .zip(&b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    eprintln!("wind-trim: max band change {max:.2} dB");
    assert!(max > 0.5, "{max}");
}

/// The rotor-speed schedule: ISA density altitudes come out of `density_altitude_m`
/// (ISO 2533 densities at 0 and 1000 m), the schedule is linear in them, and a hot,
/// low-pressure day changes the levels while the campaign still states the nominal speed.
#[test]
fn rotor_speed_schedule_follows_the_density_altitude_and_is_not_written() {
    use virtual_flight_test::simulate::{density_altitude_m, scheduled_rotor_speed_rad_s};
    assert!(density_altitude_m(1.225).abs() < 1.0);
    // ISO 2533:1975 Table: 1.1117 kg/m³ at 1000 m.
    let h = density_altitude_m(1.1117);
    assert!((h - 1000.0).abs() < 5.0, "{h}");
    let omega = scheduled_rotor_speed_rad_s(40.0, 1.1117, 0.05);
    assert!((omega - 42.0).abs() < 0.02, "{omega}");
    assert!((scheduled_rotor_speed_rad_s(40.0, 0.6, 0.1) - 44.0).abs() < 1e-12); // clamp
    let mut spec = quiet(
        vec![mic("C", 0.0, 0.0, 0.01, "grass")],
        vec![family("level", 60.0, 0.0, 90.0, 500.0)],
    );
    spec.conditions.temperature_c = [35.0, 35.0];
    spec.conditions.pressure_kpa = Some([97.0, 97.0]);
    let (a, b) = two_runs(spec, |s| s.truth.rotor_speed_per_km = 0.05);
    assert_eq!(
        a.helicopter, b.helicopter,
        "the campaign states the nominal speed"
    );
    let sel = |c: &Campaign| {
        let (t, la) = la_history(c, &c.flights[0], 0);
        sel_db(&t, &la)
    };
    let (sa, sb) = (sel(&a), sel(&b));
    eprintln!(
        "rotor-speed schedule at density altitude {:.0} m: SEL {sa:.2} -> {sb:.2} dB(A)",
        density_altitude_m(hemiprint::constants::air_density_kg_m3(97.0, 308.15))
    );
    assert!((sb - sa).abs() > 0.2, "{sa} {sb}");
}

/// The wake memory: the lag is exact for a step (`1 − e^{−t/τ}`), a steady flyover is
/// unchanged to the bit, and a pitch-up (α_TPP rising) is quieter while it lasts and the
/// same before it.
#[test]
fn wake_memory_leaves_steady_flight_alone_and_lowers_a_pitch_up() {
    use virtual_flight_test::simulate::{WAKE_MEMORY_TIME_S, lagged_history};
    let t: Vec<f64> = (0..50).map(|i| i as f64 * 0.1).collect();
    let step: Vec<f64> = t.iter().map(|&x| if x > 0.0 { 1.0 } else { 0.0 }).collect();
    let lag = lagged_history(&t, &step, 2.0);
    for (x, l) in t.iter().zip(&lag) {
        assert!((l - (1.0 - (-x / 2.0).exp())).abs() < 1e-12, "{x} {l}");
    }
    let steady = quiet(
        vec![mic("C", 0.0, 0.0, 0.01, "grass")],
        vec![family("level", 60.0, 0.0, 90.0, 500.0)],
    );
    let (a, b) = two_runs(steady, |s| s.truth.wake_memory_db_per_deg = 2.0);
    assert_eq!(a.flights[0].levels, b.flights[0].levels);
    let mut fam = family("pitch-up", 60.0, 0.0, 90.0, 700.0);
    fam.manoeuvres = vec![Manoeuvre::PitchUp {
        peak_g: 0.25,
        duration_s: 2.0,
        start_s: -2.0,
    }];
    let spec = quiet(vec![mic("C", 0.0, 0.0, 0.01, "grass")], vec![fam]);
    let (off, on) = two_runs(spec, |s| s.truth.wake_memory_db_per_deg = 2.0);
    let (t, a) = la_history(&off, &off.flights[0], 0);
    let (_, b) = la_history(&on, &on.flights[0], 0);
    let t_over = off.flights[0]
        .track
        .iter()
        .min_by(|p, q| p.position_m[0].abs().total_cmp(&q.position_m[0].abs()))
        .unwrap()
        .t_s;
    let (mut during, mut before) = (0.0f64, 0.0f64);
    for ((t, x), y) in t.iter().zip(&a).zip(&b) {
        if *t > t_over - 1.5 && *t < t_over + 1.0 {
            during = during.min(y - x);
        } else if *t < t_over - 3.0 {
            before = before.max((y - x).abs());
        }
    }
    eprintln!(
        "wake memory ({WAKE_MEMORY_TIME_S} s, 2 dB/deg): min dLA {during:.2} dB during the \
         pitch-up, max |dLA| {before:.3} dB before it"
    );
    assert!(during < -1.0, "{during}");
    assert!(before < 0.05, "{before}");
}

/// The pilot's sideslip: each flyover's written heading is turned from the air-relative
/// velocity (no wind here: the track) by its own draw, and the other conditions keep their
/// draws.
#[test]
fn sideslip_scatter_turns_each_nose_by_its_own_angle() {
    use virtual_flight_test::simulate::pilot_sideslip_rad;
    let mut spec = quiet(
        vec![mic("C", 0.0, 0.0, 0.01, "grass")],
        vec![family("level", 60.0, 0.0, 90.0, 500.0)],
    );
    spec.families[0].speeds_m_s = vec![55.0, 65.0];
    let (a, b) = two_runs(spec.clone(), |s| s.truth.sideslip_scatter_deg = 8.0);
    let mut seen = Vec::new();
    for (i, (fa, fb)) in a.flights.iter().zip(&b.flights).enumerate() {
        let h = |f: &Flight| f.track[f.track.len() / 2].heading_deg;
        let beta = pilot_sideslip_rad(spec.seed, i, 8.0).to_degrees();
        eprintln!(
            "{}: heading {:.2} -> {:.2}, drawn {beta:.2} deg",
            fa.id,
            h(fa),
            h(fb)
        );
        assert!((h(fa) - 90.0).abs() < 0.01);
        assert!((h(fb) - 90.0 - beta).abs() < 0.01, "{} {beta}", h(fb));
        assert_eq!((fa.mass_kg, fa.atmosphere), (fb.mass_kg, fb.atmosphere));
        assert_ne!(fa.levels, fb.levels);
        seen.push(beta);
    }
    assert!((seen[0] - seen[1]).abs() > 0.1 && seen[0].abs() > 0.1);
    assert_eq!(pilot_sideslip_rad(1, 0, 0.0), 0.0);
}

/// Soil moisture: the grass microphone's levels change with the flight's grass flow
/// resistivity, the concrete one's are the same to the bit.
#[test]
fn grass_resistivity_scatter_moves_grass_microphones_only() {
    use virtual_flight_test::simulate::flight_grass_resistivity_kpa_s_m2;
    let grass = hemiprint::domain::Ground::Grass.flow_resistivity_kpa_s_m2();
    assert_eq!(flight_grass_resistivity_kpa_s_m2(5, 0, 0.0), grass);
    let spec = quiet(
        vec![
            mic("G", 0.0, 50.0, 1.2, "grass"),
            mic("K", 0.0, -50.0, 1.2, "concrete"),
        ],
        vec![family("level", 60.0, 0.0, 90.0, 500.0)],
    );
    let sigma = flight_grass_resistivity_kpa_s_m2(spec.seed, 0, 0.7);
    let (a, b) = two_runs(spec, |s| s.truth.grass_resistivity_scatter = 0.7);
    let (fa, fb) = (&a.flights[0], &b.flights[0]);
    assert_eq!(fa.levels.len(), fb.levels.len());
    let (mut grass_max, mut concrete_max) = (0.0f64, 0.0f64);
    for i in 0..fa.levels.len() {
        let d = fa
            .levels
            .row(i)
            .iter()
            .zip(fb.levels.row(i))
            .map(|(x, y)| (x - y).abs() as f64)
            .fold(0.0, f64::max);
        if fa.levels.mic[i] == 0 {
            grass_max = grass_max.max(d);
        } else {
            concrete_max = concrete_max.max(d);
        }
    }
    eprintln!(
        "grass {sigma:.0} instead of {grass:.0} kPa s/m²: max band change {grass_max:.2} dB on \
         grass, {concrete_max:.2} dB on concrete"
    );
    assert!((sigma / grass).ln().abs() > 0.05);
    assert!(grass_max > 0.3, "{grass_max}");
    assert_eq!(concrete_max, 0.0);
}

/// The centre-of-gravity scatter: each flyover's written pitch is its trim pitch plus its
/// own draw (heading, mass and atmosphere unchanged), the fuselage shielding is zero at zero
/// offset and deepens aft and below when the nose goes down, and a microphone under the
/// track hears the change.
#[test]
fn cg_pitch_scatter_pitches_each_fuselage_and_changes_its_shielding() {
    use nalgebra::Vector3;
    use virtual_flight_test::simulate::{cg_pitch_offset_rad, fuselage_shielding_delta_db};
    let aft_below = Vector3::new(-1.0, 0.0, 1.0);
    let fwd_below = Vector3::new(1.0, 0.0, 1.0);
    assert_eq!(fuselage_shielding_delta_db(&aft_below, 0.0), 0.0);
    let nose_down = (-3f64).to_radians();
    assert!((fuselage_shielding_delta_db(&aft_below, nose_down) + 3.0).abs() < 1e-9);
    assert!((fuselage_shielding_delta_db(&fwd_below, nose_down) - 1.5).abs() < 1e-9);
    assert_eq!(
        fuselage_shielding_delta_db(&Vector3::new(0.0, 0.0, -1.0), nose_down),
        0.0
    );
    assert_eq!(
        fuselage_shielding_delta_db(&Vector3::new(0.0, 1.0, 0.0), nose_down),
        0.0
    );
    assert_eq!(cg_pitch_offset_rad(1, 0, 0.0), 0.0);
    let mut spec = quiet(
        vec![mic("C", 0.0, 0.0, 0.01, "grass")],
        vec![family("level", 60.0, 0.0, 90.0, 500.0)],
    );
    spec.families[0].speeds_m_s = vec![55.0, 60.0, 65.0, 70.0];
    let (a, b) = two_runs(spec.clone(), |s| s.truth.cg_pitch_scatter_deg = 3.0);
    let mut seen = Vec::new();
    for (i, (fa, fb)) in a.flights.iter().zip(&b.flights).enumerate() {
        let mid = |f: &Flight| f.track[f.track.len() / 2];
        let d = cg_pitch_offset_rad(spec.seed, i, 3.0).to_degrees();
        let sel = |c: &Campaign, f: &Flight| {
            let (t, la) = la_history(c, f, 0);
            sel_db(&t, &la)
        };
        eprintln!(
            "{}: pitch {:.2} -> {:.2} deg (drawn {d:+.2}), SEL {:.2} -> {:.2} dB(A)",
            fa.id,
            mid(fa).pitch_deg,
            mid(fb).pitch_deg,
            sel(&a, fa),
            sel(&b, fb)
        );
        assert!((mid(fb).pitch_deg - mid(fa).pitch_deg - d).abs() < 0.002);
        assert_eq!(mid(fa).heading_deg, mid(fb).heading_deg);
        assert_eq!((fa.mass_kg, fa.atmosphere), (fb.mass_kg, fb.atmosphere));
        // The offset moves the aft shadow one way and the forward one the other, so the
        // SEL of a nearly omnidirectional source can stay put (F004 of this spec: -4.2 deg,
        // 0.00 dB) while LA(t) changes before and after the overhead.
        if d.abs() > 1.0 {
            let (_, la_a) = la_history(&a, fa, 0);
            let (_, la_b) = la_history(&b, fb, 0);
            let largest = la_a
                .iter()
                .zip(&la_b)
                .map(|(x, y)| (x - y).abs())
                .fold(0.0, f64::max);
            assert!(largest > 1.0, "{}: max |dLA| {largest:.2} dB", fa.id);
        }
        seen.push(d);
    }
    assert!(seen.iter().any(|d| d.abs() > 1.0), "{seen:?}");
    assert!((seen[0] - seen[1]).abs() > 0.01);
}

/// The meteorological lateral attenuation: the AIR 5662 curve's end points, zero at the
/// standard lapse, and with a steep lapse a low sideline microphone loses much more than
/// one under the track.
#[test]
fn lapse_lateral_attenuation_grows_at_low_elevation_with_the_lapse() {
    use virtual_flight_test::simulate::{
        STANDARD_LAPSE_K_PER_M, air5662_lateral_attenuation_db, lapse_excess_attenuation_db,
    };
    assert!((air5662_lateral_attenuation_db(0.0, 2000.0) - 10.857).abs() < 1e-3);
    assert_eq!(air5662_lateral_attenuation_db(60.0, 500.0), 0.0);
    assert_eq!(air5662_lateral_attenuation_db(10.0, 0.0), 0.0);
    assert_eq!(
        lapse_excess_attenuation_db(1.0, STANDARD_LAPSE_K_PER_M, 5.0, 500.0),
        0.0
    );
    let full = air5662_lateral_attenuation_db(5.0, 500.0);
    assert!((lapse_excess_attenuation_db(1.0, -0.03, 5.0, 500.0) - full).abs() < 1e-12);
    assert!((lapse_excess_attenuation_db(1.0, 0.02, 5.0, 500.0) + full).abs() < 1e-12);
    let mut spec = quiet(
        vec![
            mic("U", 0.0, 0.0, 0.01, "grass"),
            mic("S", 0.0, -500.0, 0.01, "grass"),
        ],
        vec![family("level", 60.0, 0.0, 90.0, 600.0)],
    );
    spec.families[0].heights_m = vec![60.0];
    spec.conditions.lapse_k_per_m = [-0.0165, -0.0165];
    let (a, b) = two_runs(spec, |s| s.truth.lapse_lateral_attenuation = 1.0);
    let sel = |c: &Campaign, m: usize| {
        let (t, la) = la_history(c, &c.flights[0], m);
        sel_db(&t, &la)
    };
    let (under, side) = (sel(&b, 0) - sel(&a, 0), sel(&b, 1) - sel(&a, 1));
    eprintln!(
        "lapse -0.0165 K/m, 60 m pass: SEL change {under:.2} dB under the track, {side:.2} dB \
         at 500 m to the side (AIR 5662 there {:.2} dB)",
        air5662_lateral_attenuation_db((60.0f64 / 500.0).atan().to_degrees(), 500.0)
    );
    assert!(side < -3.0, "{side}");
    assert!(under > -1.0 && under < 0.0, "{under}");
}

/// Turbulence's tip-vortex core growth: the factor on `C_v` is 1 in the standard
/// atmosphere and `e^{±s}` at the ends of the convective index; with it on, a descent's
/// forward-down BVI is quieter on a superadiabatic day and louder in an inversion than the
/// same flight's without it, and a level flight (weaker BVI) changes less.
#[test]
fn turbulent_core_growth_weakens_bvi_on_a_convective_day_and_sharpens_it_in_an_inversion() {
    use virtual_flight_test::simulate::turbulent_core_growth_factor;
    assert!((turbulent_core_growth_factor(2.0, -0.0065) - 1.0).abs() < 1e-12);
    assert!((turbulent_core_growth_factor(2.0, -0.0165) - 2f64.exp()).abs() < 1e-12);
    assert!((turbulent_core_growth_factor(2.0, 0.0035) - (-2f64).exp()).abs() < 1e-12);
    assert!((turbulent_core_growth_factor(2.0, -0.04) - 2f64.exp()).abs() < 1e-12);
    assert_eq!(turbulent_core_growth_factor(0.0, -0.0165), 1.0);
    // SEL at the port microphone (the advancing side of the eastbound rotor, where BVI
    // radiates forward-down), truth on minus off, at lapse rate `lapse`.
    let change = |gamma_deg: f64, lapse: f64| {
        let mut spec = quiet(
            vec![mic("PORT", 0.0, 150.0, 1.2, "grass")],
            vec![family("f", 55.0, gamma_deg, 90.0, 800.0)],
        );
        spec.conditions.lapse_k_per_m = [lapse, lapse];
        let (off, on) = two_runs(spec, |s| s.truth.turbulent_core_growth = 2.0);
        let sel = |c: &Campaign| {
            let (_, la) = la_history(c, &c.flights[0], 0);
            hemiprint::acoustics::levels::energy_sum_db(&la)
        };
        sel(&on) - sel(&off)
    };
    let (convective, inversion) = (change(-6.0, -0.0165), change(-6.0, 0.0035));
    let (level_convective, level_inversion) = (change(0.0, -0.0165), change(0.0, 0.0035));
    eprintln!(
        "turbulent core growth, SEL change: 6 deg descent {convective:+.2} dB convective, \
         {inversion:+.2} dB inversion; level flight {level_convective:+.2} / \
         {level_inversion:+.2} dB"
    );
    assert!(convective < -0.5, "{convective}");
    assert!(inversion > 0.3, "{inversion}");
    assert!(
        level_convective.abs() < 0.5 * convective.abs(),
        "{level_convective}"
    );
}
