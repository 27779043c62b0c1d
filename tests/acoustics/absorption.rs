//! ISO 9613-1:1993 atmospheric absorption against the standard's Table 1.

use crate::util::read_reference_csv;
use hemiprint::acoustics::absorption::{
    absorption_coefficient_db_per_m, band_absorption_db_per_m, band_attenuation_flat_spectrum_db,
};
use hemiprint::acoustics::bands::{Band, BandGrid};
use hemiprint::constants::CELSIUS_TO_KELVIN_K;
use hemiprint::domain::Atmosphere;

struct Row {
    t_c: f64,
    rh: f64,
    f: f64,
    alpha_db_km: f64,
}

fn table1() -> Vec<Row> {
    let (header, rows) = read_reference_csv("iso_9613_1_1993_table1.csv");
    assert_eq!(
        header,
        [
            "temperature_c",
            "relative_humidity_pct",
            "frequency_hz",
            "alpha_db_per_km",
            "source"
        ]
    );
    rows.iter()
        .map(|r| Row {
            t_c: r[0].parse().unwrap(),
            rh: r[1].parse().unwrap(),
            f: r[2].parse().unwrap(),
            alpha_db_km: r[3].parse().unwrap(),
        })
        .collect()
}

/// True if `value` rounds to `table` at 3 significant figures (half a unit of the third
/// digit, plus a hair for the binary representation).
fn agrees_3_sig(value: f64, table: f64) -> bool {
    let unit = 10f64.powf(table.abs().log10().floor() - 2.0);
    (value - table).abs() <= 0.5 * unit * (1.0 + 1e-9)
}

fn alpha_db_km(row: &Row, f: f64) -> f64 {
    1e3 * absorption_coefficient_db_per_m(f, row.t_c + CELSIUS_TO_KELVIN_K, row.rh, 101.325)
}

fn nominal_to_exact(f: f64) -> f64 {
    Band::from_nominal_hz(f).unwrap().exact_mid_hz()
}

#[test]
fn iso_9613_1_table_1_at_exact_mid_band_frequencies() {
    // Tolerance: the table's 3 significant figures. The table names its rows by preferred
    // (nominal) frequency, but its values were computed at the exact base-10 mid-band
    // frequencies f = 1000 x 10^(k/10) Hz: at the exact frequencies 183 of the 185
    // transcribed values agree to 3 significant figures, at the nominal ones only 87 (next
    // test). The two that do not are listed here, so that a change in code or data shows.
    let rows = table1();
    assert!(rows.len() >= 180);
    let mut misses = Vec::new();
    for r in &rows {
        let got = alpha_db_km(r, nominal_to_exact(r.f));
        if !agrees_3_sig(got, r.alpha_db_km) {
            misses.push((r.t_c, r.rh, r.f, got, r.alpha_db_km));
        }
    }
    let listed: Vec<String> = misses
        .iter()
        .map(|m| format!("{} C {} % {} Hz: {:.4} vs {}", m.0, m.1, m.2, m.3, m.4))
        .collect();
    assert!(
        misses.len() <= 2,
        "{} misses:\n{}",
        misses.len(),
        listed.join("\n")
    );
    eprintln!("ISO 9613-1 Table 1 misses at exact frequencies: {listed:?}");
    // Each miss is within 1.5 % (a rounding or transcription slip, not a formula error:
    // -10 C 70 % 1 kHz is 9.189 vs 9.18; 20 C 50 % 50 Hz is 0.0784 vs 0.0794, a likely
    // misread digit in the PT transcription).
    for m in &misses {
        assert!((m.3 - m.4).abs() <= 0.015 * m.4, "{m:?}");
    }
}

#[test]
fn iso_9613_1_table_1_is_not_at_nominal_frequencies() {
    // Guards the choice of frequency: at the nominal frequencies about half the values miss.
    let rows = table1();
    let misses = rows
        .iter()
        .filter(|r| !agrees_3_sig(alpha_db_km(r, r.f), r.alpha_db_km))
        .count();
    assert!(misses > rows.len() / 3, "{misses} of {}", rows.len());
}

#[test]
fn iso_9613_1_annex_b_saturation_pressure_matches_steam_tables() {
    // Independent check of Annex B: saturation vapour pressure over water 2.3392 kPa at
    // 20 C and 4.2467 kPa at 30 C (IAPWS-95 via the NIST Chemistry WebBook), to 0.5 %.
    use hemiprint::acoustics::absorption::saturation_vapour_pressure_ratio;
    for (t_c, psat_kpa) in [(20.0, 2.3392), (30.0, 4.2467)] {
        let got = saturation_vapour_pressure_ratio(t_c + CELSIUS_TO_KELVIN_K) * 101.325;
        assert!((got - psat_kpa).abs() < 0.005 * psat_kpa, "{t_c} C: {got}");
    }
}

#[test]
fn band_coefficients_are_the_pure_tone_values_at_exact_mid_band() {
    let grid = BandGrid::standard_50_to_10k();
    let atm = Atmosphere {
        temperature_c: 10.0,
        relative_humidity_pct: 70.0,
        pressure_kpa: 101.325,
        temperature_lapse_k_per_m: 0.0,
    };
    let bands = band_absorption_db_per_m(&grid, &atm);
    assert_eq!(bands.len(), 24);
    // Table 1, 10 C, 70 %: 1 kHz 3.66 dB/km, 4 kHz 32.8 dB/km (exact 3981 Hz).
    let k1 = grid
        .position(Band::from_nominal_hz(1000.0).unwrap())
        .unwrap();
    let k4 = grid
        .position(Band::from_nominal_hz(4000.0).unwrap())
        .unwrap();
    assert!(agrees_3_sig(bands[k1] * 1e3, 3.66), "{}", bands[k1] * 1e3);
    assert!(agrees_3_sig(bands[k4] * 1e3, 32.8), "{}", bands[k4] * 1e3);
}

#[test]
fn mid_band_approximation_error_against_flat_spectrum_band_average() {
    // The error of using alpha(f_m) r for the whole band, against the energy average over a
    // spectrum flat per Hz, at band attenuations of exactly 5, 10 and 20 dB in every band of
    // the seed grid (where that attenuation is reached within 10 km) and over -10..35 C,
    // 10..100 % relative humidity. The module docs state the bounds asserted here.
    const MAX_DISTANCE_M: f64 = 10_000.0;
    let grid = BandGrid::standard_50_to_10k();
    let mut worst = [0.0f64; 3];
    let mut worst_at = [(0.0, 0.0, 0.0); 3];
    for t in [-10.0, 0.0, 15.0, 25.0, 35.0] {
        for rh in [10.0, 20.0, 50.0, 80.0, 100.0] {
            let atm = Atmosphere {
                temperature_c: t,
                relative_humidity_pct: rh,
                ..Atmosphere::default()
            };
            let alpha = band_absorption_db_per_m(&grid, &atm);
            for (b, a) in grid.bands().iter().zip(&alpha) {
                for (k, mid) in [5.0, 10.0, 20.0].into_iter().enumerate() {
                    let r = mid / a;
                    if r > MAX_DISTANCE_M {
                        continue;
                    }
                    let err = (mid - band_attenuation_flat_spectrum_db(*b, &atm, r)).abs();
                    if err > worst[k] {
                        worst[k] = err;
                        worst_at[k] = (b.nominal_hz(), t, rh);
                    }
                }
            }
        }
    }
    eprintln!("mid-band approximation: worst error at 5/10/20 dB: {worst:?} at {worst_at:?}");
    assert!(worst[0] < 0.05, "{worst:?}");
    assert!(worst[1] < 0.05, "{worst:?}");
    assert!(worst[2] < 0.40, "{worst:?}");
}
