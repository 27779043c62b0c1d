//! The support map: a flyover whose twin is in the database is fully supported; a
//! direction only one flyover measured is thin and gets the placement rule's flight; the
//! key-space plan lists exactly the flyovers above the stated threshold, worst first.

use crate::util;
use hemiprint::database::Database;
use hemiprint::footprint::PredictorParts;
use hemiprint::validation::{
    MAX_SUGGESTIONS, MIN_COVERING_FLYOVERS, THIN_FLOOR_DB, THIN_RATIO, support_map,
};

/// The support map of `db` in its own key metric.
fn support_of(db: Database) -> hemiprint::validation::SupportMap {
    let metric = db.key_metric.metric;
    support_map(&PredictorParts::new(db), &metric).unwrap()
}

#[test]
fn a_flyover_with_its_twin_in_the_database_is_supported() {
    let map = support_of(util::foreign_database(true));
    for f in &map.flights {
        let (nearest, d) = f.nearest.as_ref().unwrap();
        let twin = if let Some(base) = f.id.strip_suffix("-twin") {
            base.to_string()
        } else {
            format!("{}-twin", f.id)
        };
        assert_eq!(nearest, &twin, "{f:?}");
        assert_eq!(*d, 0.0);
        // Pooled instants share a mean key, so the twin's interpolation is not bit-exact.
        assert!(f.pairs > 0 && f.sel_rms_db < 0.01, "{f:?}");
    }
    assert!(
        map.plan.iter().all(|p| !p.fly.starts_with("repeat")),
        "{:?}",
        map.plan
    );
}

#[test]
fn the_key_space_plan_lists_the_flyovers_above_the_threshold() {
    // Flyover S004 measured 5 dB louder than its neighbours would have it: held out, it is
    // under-predicted by about 5 dB, far above the threshold.
    let mut db = util::foreign_database(false);
    let loud = db.flights.iter().position(|f| f.id == "S004").unwrap() as u32;
    for h in db.hemispheres.iter_mut().filter(|h| h.flight == loud) {
        for s in h.samples_mut() {
            s.levels_db.iter_mut().for_each(|l| *l += 5.0);
        }
    }
    let map = support_of(db);
    let s004 = map.flights.iter().find(|f| f.id == "S004").unwrap();
    assert!(s004.sel_mean_db < -4.0, "{s004:?}");
    let threshold = THIN_FLOOR_DB.max(THIN_RATIO * map.median_sel_rms_db);
    let mut thin: Vec<_> = map
        .flights
        .iter()
        .filter(|f| f.sel_rms_db > threshold)
        .collect();
    thin.sort_by(|a, b| b.sel_rms_db.total_cmp(&a.sel_rms_db));
    thin.truncate(MAX_SUGGESTIONS);
    let repeats: Vec<_> = map
        .plan
        .iter()
        .filter(|p| p.fly.starts_with("repeat"))
        .collect();
    assert!(!thin.is_empty() && thin[0].id == "S004");
    assert_eq!(repeats.len(), thin.len());
    for (p, f) in repeats.iter().zip(thin) {
        assert!(p.fly.contains(&format!("(as {})", f.id)), "{p:?}");
        assert!(p.because.contains(&format!("{:.2} dB rms", f.sel_rms_db)));
    }
    for f in &map.flights {
        assert!(f.sel_rms_db.is_finite() && f.pairs > 0, "{f:?}");
    }
}

#[test]
fn a_direction_one_flyover_measured_is_thin_and_gets_the_placement_rule() {
    // Leave the samples at theta3 30-60 deg on the left (phi3 45-135 deg) to flyover 0
    // only.
    let mut db = util::foreign_database(false);
    for h in &mut db.hemispheres {
        if h.flight != 0 {
            h.samples_mut().retain(|s| {
                let (t, p) = (s.theta3_deg as f64, (s.phi3_deg as f64).rem_euclid(360.0));
                !((30.0..60.0).contains(&t) && (45.0..135.0).contains(&p))
            });
        }
    }
    let mut heights: Vec<f64> = db
        .hemispheres
        .iter()
        .map(|h| h.state.position_m[2])
        .collect();
    heights.sort_by(f64::total_cmp);
    let n = heights.len();
    let h = if n % 2 == 1 {
        heights[n / 2]
    } else {
        0.5 * (heights[n / 2 - 1] + heights[n / 2])
    };
    let map = support_of(db);
    let cell = map
        .directions
        .iter()
        .find(|d| d.theta3_deg == [30.0, 60.0] && d.side == "left")
        .unwrap();
    assert_eq!(cell.flyovers, 1);
    assert!(cell.flyovers < MIN_COVERING_FLYOVERS);
    let near = h * 30f64.to_radians().tan();
    let far = h * 60f64.to_radians().tan();
    let expected = format!(
        "passes at {h:.0} m with microphones {near:.0} to {far:.0} m to the left of the track"
    );
    assert!(
        map.plan.iter().any(|p| p.fly == expected),
        "{expected}\n{:#?}",
        map.plan
    );
}
