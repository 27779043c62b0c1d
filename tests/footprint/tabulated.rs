//! The hot-loop propagation terms against the general path: the same numbers (exact
//! ground), the tabulated ground within its stated accuracy, the allocation-free Doppler
//! re-mapping identical to `remap_levels_db`.

// Bands and axes are indexed by number throughout, as in the formulas.
#![allow(clippy::needless_range_loop)]

use super::analytic::{state, synthetic_database};
use crate::interpolation::Rng;
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::acoustics::doppler::{
    RemapGrid, RemapScratch, remap_levels_db, remap_levels_db_into,
};
use hemiprint::acoustics::ground::{GroundBandModel, GroundGeometry};
use hemiprint::domain::{Atmosphere, Wind};
use hemiprint::effects::{EffectList, PropagationSetup};
use hemiprint::footprint::{
    FastTerms, GroundTable, PredictOptions, Predictor, Receiver, receiver_metrics,
};
use hemiprint::propagation::PathGeometry;
use nalgebra::Vector3;

fn uniform(rng: &mut Rng, lo: f64, hi: f64) -> f64 {
    lo + (hi - lo) * rng.uniform()
}

#[test]
fn fast_terms_equal_the_general_path_terms() {
    let bands = BandGrid::standard_50_to_10k();
    let atmosphere = Atmosphere {
        temperature_lapse_k_per_m: -0.0065,
        ..Atmosphere::default()
    };
    let wind = Wind::default();
    let effects = EffectList::seed();
    let grounds = [200.0, 200_000.0];
    let propagator = effects
        .propagator(&PropagationSetup {
            bands: &bands,
            atmosphere: &atmosphere,
            wind: &wind,
            flow_resistivities_kpa_s_m2: &grounds,
        })
        .unwrap();
    let classes = [(200.0, 1.2), (200_000.0, 0.01)];
    let fast = FastTerms::new(&effects, &bands, &atmosphere, &classes, None).unwrap();
    let mut rng = Rng(7);
    let mut alpha = vec![0.0; 24];
    let mut level = vec![0.0; 24];
    for _ in 0..300 {
        let c = (rng.uniform() * 2.0) as usize % 2;
        let (sigma, h) = classes[c];
        let gz = uniform(&mut rng, -5.0, 20.0);
        let src = [
            uniform(&mut rng, -3000.0, 3000.0),
            uniform(&mut rng, -2000.0, 2000.0),
            gz + uniform(&mut rng, 5.0, 600.0),
        ];
        let vel = [
            uniform(&mut rng, -60.0, 60.0),
            uniform(&mut rng, -60.0, 60.0),
            uniform(&mut rng, -8.0, 8.0),
        ];
        let obs = [
            uniform(&mut rng, -3000.0, 3000.0),
            uniform(&mut rng, -2000.0, 2000.0),
            gz + h,
        ];
        let path = PathGeometry::new(
            Vector3::from(src),
            Vector3::from(vel),
            Vector3::from(obs),
            h,
            sigma,
        );
        let terms = propagator.terms(&path);
        fast.mean_absorption_db_per_m(h, src[2] - gz, &mut alpha);
        let p = fast.path(
            src,
            vel,
            obs,
            h,
            fast.class_of(sigma, h),
            &alpha,
            &mut level,
        );
        for b in 0..24 {
            assert!(
                (level[b] - terms.level_db[b]).abs() < 1e-9,
                "band {b}: {} vs {}",
                level[b],
                terms.level_db[b]
            );
        }
        assert!((p.travel_time_s - terms.ray.travel_time_s).abs() < 1e-12);
        assert!((p.doppler_factor - terms.doppler_factor).abs() < 1e-12);
        for k in 0..3 {
            assert!((p.launch[k] - terms.ray.launch_direction[k]).abs() < 1e-12);
        }
    }
}

#[test]
fn remap_into_equals_remap_levels_db() {
    let bands = BandGrid::standard_50_to_10k();
    let grid = RemapGrid::new(&bands);
    let mut scratch = RemapScratch::default();
    let mut rng = Rng(11);
    let mut out = vec![0.0; 24];
    for case in 0..200 {
        let mut l: Vec<f64> = (0..24).map(|_| uniform(&mut rng, 20.0, 90.0)).collect();
        if case % 3 == 0 {
            let k = (rng.uniform() * 24.0) as usize % 24;
            l[k] = f64::NAN;
        }
        let factor = uniform(&mut rng, 0.8, 1.25);
        let want = remap_levels_db(&l, &bands, factor);
        remap_levels_db_into(&l, &grid, factor, &mut scratch, &mut out);
        for b in 0..24 {
            assert!(want[b].is_nan() == out[b].is_nan(), "case {case} band {b}");
            if want[b].is_finite() {
                assert!((want[b] - out[b]).abs() < 1e-9);
            }
        }
    }
}

/// Measured accuracy of the ground table over random flight geometries (stated in
/// THEORY.md section 8 §4).
#[test]
fn ground_table_accuracy_over_flight_geometries() {
    let bands = BandGrid::standard_50_to_10k();
    let c = Atmosphere::default().speed_of_sound_m_s();
    let mut rng = Rng(5);
    for (sigma, h) in [(200.0, 1.2), (200.0, 0.01), (200_000.0, 1.2), (20.0, 4.0)] {
        let model = GroundBandModel::new(bands.bands(), sigma, c).unwrap();
        let table = GroundTable::new(&model, h, (10.0, 9000.0), 0.002);
        let (mut worst, mut sum2, mut count) = (0.0f64, 0.0, 0);
        let mut got = vec![0.0; 24];
        let mut want = vec![0.0; 24];
        for _ in 0..2000 {
            let hs = uniform(&mut rng, 15.0, 600.0);
            let d = uniform(&mut rng, 0.0, 7000.0);
            assert!(table.spectrum_db(hs, d, &mut got));
            model.spectrum_db(
                &GroundGeometry {
                    source_height_m: hs,
                    receiver_height_m: h,
                    horizontal_distance_m: d,
                },
                &mut want,
            );
            for b in 0..24 {
                let e = got[b] - want[b];
                worst = worst.max(e.abs());
                sum2 += e * e;
                count += 1;
            }
        }
        let rms = (sum2 / count as f64).sqrt();
        eprintln!("ground table sigma {sigma} h {h}: worst {worst:.4} dB, rms {rms:.5} dB");
        assert!(
            worst < 0.5 && rms < 0.05,
            "sigma {sigma} h {h}: worst {worst}, rms {rms}"
        );
    }
}

#[test]
fn tabulated_ground_changes_sel_by_less_than_0_05_db() {
    let db = synthetic_database("seed");
    let predictor = Predictor::new(&db).unwrap();
    let states: Vec<_> = (0..40).map(|i| state(i as f64 * 0.5)).collect();
    let receivers: Vec<Receiver> = (0..80)
        .map(|i| Receiver {
            position_m: [-800.0 + 20.0 * i as f64, 53.0 * (i % 9) as f64 - 200.0, 1.2],
            height_m: 1.2,
            flow_resistivity_kpa_s_m2: 200.0,
        })
        .collect();
    let run = |tabulated_ground| {
        predictor
            .predict(
                &states,
                2500.0,
                &Atmosphere::default(),
                &Wind::default(),
                &receivers,
                &PredictOptions {
                    band_levels: false,
                    tabulated_ground,
                },
            )
            .unwrap()
    };
    let (exact, table) = (run(false), run(true));
    let mut worst: f64 = 0.0;
    for (a, b) in exact.receivers.iter().zip(&table.receivers) {
        let sa = receiver_metrics(&exact.instants, a).sel_db;
        let sb = receiver_metrics(&table.instants, b).sel_db;
        worst = worst.max((sa - sb).abs());
    }
    eprintln!("tabulated ground: worst SEL change {worst:.4} dB");
    assert!(worst < 0.05, "{worst}");
}
