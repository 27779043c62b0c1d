//! EPNL (ICAO Annex 16 Vol. I App. 2): the tone correction against the worked example of
//! ICAO Doc 9501 Table 3.7 step by step, the noy formulation against Table A2-3's own
//! break points, PNL and the duration correction against analytic cases.
//!
//! No published end-to-end EPNL worked example with its spectra was found (the SQAT authors
//! say the same); each step is tested against the standard's tables instead.

use crate::util;
use hemiprint::footprint::epnl::{
    EPNL_BANDS_HZ, NOY_TABLE, duration_correction_db, epnl, epnl_of_records, noy,
    perceived_noise_level_pndb, tone_correction, tone_correction_factor_db,
};

fn value(s: &str) -> Option<f64> {
    if s.is_empty() {
        None
    } else {
        Some(s.parse().unwrap())
    }
}

#[test]
fn icao_doc9501_table_3_7_tone_correction_every_step() {
    let (header, rows) = util::read_reference_csv("icao_doc9501_table_3_7_tone_correction.csv");
    assert_eq!(header.len(), 11);
    let spl: Vec<f64> = rows.iter().map(|r| value(&r[2]).unwrap()).collect();
    // The example is an aeroplane: the procedure starts at 80 Hz (band 3, index 2).
    let tc = tone_correction(&spl, 2).unwrap();
    let columns: [(&str, usize, &Vec<f64>); 7] = [
        ("S", 3, &tc.slope),
        ("|dS|", 4, &tc.slope_change),
        ("SPL'", 5, &tc.spl_prime),
        ("S'", 6, &tc.slope_prime),
        ("S bar", 7, &tc.slope_bar),
        ("SPL''", 8, &tc.spl_double_prime),
        ("F", 9, &tc.f),
    ];
    for (name, col, got) in columns {
        for (i, r) in rows.iter().enumerate() {
            if let Some(want) = value(&r[col]) {
                if i < 2 && col != 9 {
                    continue;
                }
                // The table prints 4 to 6 digits: 0.01 dB.
                assert!(
                    (got[i] - want).abs() < 0.01,
                    "{name} band {}: {} vs {want}",
                    i + 1,
                    got[i]
                );
            }
        }
    }
    // Step 9 against Table A2-2 on the table's own F, and step 10: C_max = 2 (2500 Hz, F = 6).
    for (i, r) in rows.iter().enumerate() {
        let f = value(&r[9]).unwrap();
        let mid = (500.0..=5000.0).contains(&EPNL_BANDS_HZ[i]);
        let want = match f {
            f if f < 1.5 => 0.0,
            f if f < 3.0 => {
                if mid {
                    2.0 * f / 3.0 - 1.0
                } else {
                    f / 3.0 - 0.5
                }
            }
            f if f < 20.0 => {
                if mid {
                    f / 3.0
                } else {
                    f / 6.0
                }
            }
            _ => {
                if mid {
                    20.0 / 3.0
                } else {
                    10.0 / 3.0
                }
            }
        };
        assert!(
            (tc.c[i] - want).abs() < 0.01,
            "C band {}: {} vs {want}",
            i + 1,
            tc.c[i]
        );
    }
    assert!((tc.c_max - 2.0).abs() < 1e-9);
}

#[test]
fn table_a2_2_tone_correction_factor_break_points() {
    // 50 <= f < 500 Hz and 5 kHz < f <= 10 kHz: F/3 - 1/2, F/6, 3 1/3; 500-5000 Hz:
    // 2F/3 - 1, F/3, 6 2/3.
    assert_eq!(tone_correction_factor_db(100.0, 1.4), 0.0);
    assert!((tone_correction_factor_db(100.0, 1.5) - 0.0).abs() < 1e-12);
    assert!((tone_correction_factor_db(1000.0, 1.5) - 0.0).abs() < 1e-12);
    assert!((tone_correction_factor_db(100.0, 3.0) - 0.5).abs() < 1e-12);
    assert!((tone_correction_factor_db(1000.0, 3.0) - 1.0).abs() < 1e-12);
    assert!((tone_correction_factor_db(8000.0, 12.0) - 2.0).abs() < 1e-12);
    assert!((tone_correction_factor_db(1000.0, 25.0) - 20.0 / 3.0).abs() < 1e-12);
    assert!((tone_correction_factor_db(63.0, 25.0) - 10.0 / 3.0).abs() < 1e-12);
}

#[test]
fn table_a2_3_noy_break_points() {
    for (i, c) in NOY_TABLE.iter().enumerate() {
        // At SPL(b): 1 noy; just below SPL(b): 0.3 antilog(M(e)(SPL(b) - SPL(e))), which
        // the table's constants make continuous with 1 noy within 1 %.
        assert!((noy(i, c.spl_b) - 1.0).abs() < 1e-12, "band {i}");
        let below = noy(i, c.spl_b - 1e-9);
        assert!((below - 1.0).abs() < 0.01, "band {i}: {below}");
        // At SPL(e): 0.3 noy; at SPL(d): 0.1 noy; below it: 0.
        assert!((noy(i, c.spl_e) - 0.3).abs() < 1e-12);
        assert!((noy(i, c.spl_d) - 0.1).abs() < 1e-12);
        assert_eq!(noy(i, c.spl_d - 0.01), 0.0);
        // Continuity at SPL(e) (0.1 antilog(M(d)(SPL(e) - SPL(d))) = 0.3) within 2 %.
        assert!((noy(i, c.spl_e - 1e-9) - 0.3).abs() < 0.006, "band {i}");
        // Doubling of noisiness every 10 dB above SPL(b) in the mid bands (M = 0.030103).
        if c.spl_a.is_infinite() && c.m_b == 0.030103 {
            assert!((noy(i, c.spl_b + 10.0) / noy(i, c.spl_b) - 2.0).abs() < 1e-4);
        }
    }
}

#[test]
fn pnl_of_one_noy_is_40_pndb_and_doubles_per_10_pndb() {
    let mut spl = vec![0.0; 24];
    spl[13] = 40.0; // 1 kHz at SPL(b): n = 1, N = 0.85 + 0.15 = 1 → 40 PNdB.
    assert!((perceived_noise_level_pndb(&spl) - 40.0).abs() < 1e-9);
    spl[13] = 80.0; // 2^4 noy → 80 PNdB
    assert!((perceived_noise_level_pndb(&spl) - 80.0).abs() < 0.01);
}

#[test]
fn duration_correction_of_a_10_s_plateau_is_zero() {
    // 20 records of 0.5 s at 90 TPNdB: (0.5/10)·20·10^9 → D = 0; a 20 s plateau: +3.01 dB.
    assert!(duration_correction_db(&[90.0; 20], 90.0).abs() < 1e-9);
    assert!((duration_correction_db(&[90.0; 40], 90.0) - 10.0 * 2f64.log10()).abs() < 1e-9);
    // Records more than 10 dB down outside the period do not count.
    let mut h = vec![70.0; 5];
    h.extend([90.0; 20]);
    h.extend([70.0; 5]);
    assert!(duration_correction_db(&h, 90.0).abs() < 1e-9);
}

#[test]
fn epnl_of_a_toneless_plateau_is_its_pnl() {
    // A smooth spectrum (no tone: every F < 1.5 dB), constant for 10 s: EPNL = PNL.
    let s: Vec<f64> = (0..24).map(|i| 80.0 - 0.5 * i as f64).collect();
    let records = vec![s.clone(); 20];
    let e = epnl(&records, 0).unwrap();
    let pnl = perceived_noise_level_pndb(&s);
    assert!((e.epnl_db - pnl).abs() < 1e-9, "{} vs {pnl}", e.epnl_db);
    assert_eq!(e.band_sharing_db, 0.0);
    // A tone at 2.5 kHz 10 dB above a flat neighbourhood: C = F/3 with F ≈ 10 dB.
    let mut t = vec![70.0; 24];
    t[17] = 80.0;
    let tc = tone_correction(&t, 0).unwrap();
    assert!((tc.f[17] - 10.0).abs() < 1e-9 && (tc.c_max - 10.0 / 3.0).abs() < 1e-9);
}

/// Bands below 0 dB (a predicted spectrum's absorbed high bands far from the track) enter
/// the tone correction as 0 dB, as missing bands do: their slopes are not read as tones.
#[test]
fn bands_below_0_db_are_not_tones() {
    let mut floor = [70.0; 24];
    floor[19..].copy_from_slice(&[40.0, 0.0, 0.0, 0.0, 0.0]);
    let mut tail = floor;
    tail[20..].copy_from_slice(&[-50.0, -120.0, -200.0, -300.0]);
    let mut missing = floor;
    missing[21..].copy_from_slice(&[f64::NAN; 3]);
    let a = tone_correction(&floor, 0).unwrap();
    let b = tone_correction(&tail, 0).unwrap();
    let c = tone_correction(&missing, 0).unwrap();
    assert_eq!(a.c, b.c);
    assert_eq!(a.c, c.c);
    assert_eq!(a.c_max, b.c_max);
}

/// A band missing at either edge of a smooth spectrum (10 kHz or 50 Hz below background
/// far from the track) is no tone: the procedure runs over the bands with data.
#[test]
fn a_missing_edge_band_is_no_tone() {
    let flat = [70.0; 24];
    assert_eq!(tone_correction(&flat, 0).unwrap().c_max, 0.0);
    let mut top = flat;
    top[23] = f64::NAN;
    assert_eq!(tone_correction(&top, 0).unwrap().c_max, 0.0);
    let mut bottom = flat;
    bottom[0] = f64::NAN;
    assert_eq!(tone_correction(&bottom, 0).unwrap().c_max, 0.0);
    // A real tone is still found with an edge band missing.
    let mut tone = top;
    tone[12] = 80.0;
    assert!(tone_correction(&tone, 0).unwrap().c_max > 1.0);
}

/// The band-sharing adjustment raises EPNL by its own amount (App. 2 §4.4.2): the 10 dB-down
/// period and the duration sum are those of the unadjusted records.
#[test]
fn band_sharing_adds_to_epnl() {
    // 21 records: a PNL peak of 100 PNdB at record 10 over 95 PNdB, no tone at the peak,
    // 3 dB tones on the four records around it: PNLT 98, 98, 100, 98, 98.
    let pnl: Vec<f64> = (0..21)
        .map(|k| if k == 10 { 100.0 } else { 95.0 })
        .collect();
    let c: Vec<f64> = (0..21)
        .map(|k| {
            if (8..=12).contains(&k) && k != 10 {
                3.0
            } else {
                0.0
            }
        })
        .collect();
    let e = epnl_of_records(&pnl, &c).unwrap();
    // Band sharing: the mean C of the five records (2.4 dB) replaces C(k_M) = 0.
    assert!((e.band_sharing_db - 2.4).abs() < 1e-12);
    assert!((e.pnltm_db - 102.4).abs() < 1e-12);
    // Unadjusted: every record is within 10 dB of 100, so D sums all 21.
    let sum: f64 = pnl
        .iter()
        .zip(&c)
        .map(|(p, c)| 10f64.powf((p + c) / 10.0))
        .sum();
    let unadjusted = 10.0 * (0.05 * sum).log10();
    assert!(
        (e.epnl_db - (unadjusted + 2.4)).abs() < 1e-9,
        "EPNL {} against {}",
        e.epnl_db,
        unadjusted + 2.4
    );
}
