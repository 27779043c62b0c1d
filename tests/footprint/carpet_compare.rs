//! The tabulated carpet kernel against the exact per-path predictor on the shipped default
//! database, for the example approach: the comparison that
//! `carpet::tabulated_carpet_matches_the_exact_predictor_on_the_default_database` asserts
//! and that `examples/carpet_grid_study.rs` (the grid-spacing study behind
//! `DEFAULT_GRID_STEP_DEG`, THEORY.md section 8 §4) prints, one code for both.

use hemiprint::database::read_database;
use hemiprint::effects::{KeyContext, KeyedInstant};
use hemiprint::flight::Procedure;
use hemiprint::footprint::{
    CarpetOptions, CarpetPrediction, Kernel, PredictOptions, Predictor, Receiver, predict_carpet,
};
use hemiprint::interpolation::BlendDomain;

/// The example approach on the default database, every `step_s` seconds, onto an
/// `nx` x `ny` carpet over the example's own carpet extent.
fn approach(
    step_s: f64,
    nx: usize,
    ny: usize,
    domain: Option<BlendDomain>,
) -> (Predictor, Vec<KeyedInstant>, Procedure, Vec<Receiver>) {
    let root = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let mut db = read_database(&root.join("database/default.hemi")).unwrap();
    if let Some(domain) = domain {
        db.condition_blend.domain = domain;
    }
    let procedure = Procedure::from_file(&root.join("examples/approach_6deg_decel.toml")).unwrap();
    let trajectory = procedure.trajectory().unwrap();
    let predictor = Predictor::new(&db).unwrap();
    let context = KeyContext {
        helicopter: &db.helicopter,
        mass_kg: procedure.mass_kg,
        atmosphere: &procedure.atmosphere,
        wind: &procedure.wind,
    };
    let keyed =
        predictor
            .effects()
            .derive_keys(&context, &trajectory, &trajectory.emission_times(step_s));
    let mut receivers = Vec::new();
    for j in 0..ny {
        for i in 0..nx {
            let x = -8000.0 + 9000.0 * i as f64 / (nx - 1) as f64;
            let y = -2000.0 + 4000.0 * j as f64 / (ny - 1) as f64;
            receivers.push(Receiver {
                position_m: [x, y, 1.2],
                height_m: 1.2,
                flow_resistivity_kpa_s_m2: 200.0,
            });
        }
    }
    (predictor, keyed, procedure, receivers)
}

fn carpet(
    predictor: &Predictor,
    keyed: &[KeyedInstant],
    p: &Procedure,
    receivers: &[Receiver],
    options: &CarpetOptions,
) -> CarpetPrediction {
    predict_carpet(
        predictor,
        keyed,
        p.mass_kg,
        &p.atmosphere,
        &p.wind,
        receivers,
        options,
        &|_| {},
    )
    .unwrap()
}

/// Statistics of the tabulated kernel against the exact one: per-path LA on interior
/// directions (within 40 dB of the point's LAmax), SEL and LAmax per point.
pub struct Comparison {
    pub paths: usize,
    pub worst_la_db: f64,
    pub rms_la_db: f64,
    pub all_paths: usize,
    pub all_worst_la_db: f64,
    pub all_rms_la_db: f64,
    pub worst_sel_db: f64,
    pub mean_sel_db: f64,
    pub worst_lamax_db: f64,
    /// Largest |ΔLAmax| over the points that take less than half their exposure from
    /// extrapolated directions (in the exact run), dB.
    pub worst_lamax_covered_db: f64,
    pub mean_lamax_db: f64,
    /// Largest difference of a point's `outside_direction_fraction`.
    pub worst_outside_fraction: f64,
}

pub fn compare(step_s: f64, nx: usize, ny: usize, grid_step_deg: f64) -> Comparison {
    compare_in(step_s, nx, ny, grid_step_deg, None)
}

/// [`compare`] with the database's blend across conditions set to `domain` (`None`: as
/// it is stored).
pub fn compare_in(
    step_s: f64,
    nx: usize,
    ny: usize,
    grid_step_deg: f64,
    domain: Option<BlendDomain>,
) -> Comparison {
    let (predictor, keyed, p, receivers) = approach(step_s, nx, ny, domain);
    assert_eq!(predictor.condition_blend(), domain.unwrap_or_default());
    let fast = carpet(
        &predictor,
        &keyed,
        &p,
        &receivers,
        &CarpetOptions {
            grid_step_deg,
            time_histories: true,
            ..CarpetOptions::default()
        },
    );
    assert_eq!(fast.kernel, Kernel::Tabulated);
    let exact = predictor
        .predict_keyed(
            &keyed,
            p.mass_kg,
            &p.atmosphere,
            &p.wind,
            &receivers,
            &PredictOptions {
                band_levels: false,
                tabulated_ground: true,
            },
        )
        .unwrap();
    let exact_metrics = carpet(
        &predictor,
        &keyed,
        &p,
        &receivers,
        &CarpetOptions {
            exact: true,
            ..CarpetOptions::default()
        },
    );
    assert_eq!(exact_metrics.kernel, Kernel::Exact);
    let (mut paths, mut worst_la, mut sum2) = (0usize, 0.0f64, 0.0);
    let (mut all, mut all_worst, mut all_sum2) = (0usize, 0.0f64, 0.0);
    for (f, e) in fast.points.iter().zip(&exact.receivers) {
        assert_eq!(f.reception_s.len(), e.reception_s.len());
        let lamax = e.la_db.iter().copied().fold(f64::NAN, f64::max);
        for i in 0..e.la_db.len() {
            assert!((f.reception_s[i] - e.reception_s[i]).abs() < 1e-5);
            if e.la_db[i].is_nan() || e.la_db[i] <= lamax - 40.0 {
                continue;
            }
            let d = f.la_db[i] - e.la_db[i];
            all += 1;
            all_worst = all_worst.max(d.abs());
            all_sum2 += d * d;
            if e.direction_outside[i] {
                continue;
            }
            paths += 1;
            worst_la = worst_la.max(d.abs());
            sum2 += d * d;
        }
    }
    let (mut worst_sel, mut sum_sel, mut worst_lamax, mut sum_lamax) = (0.0f64, 0.0, 0.0f64, 0.0);
    let mut worst_outside = 0.0f64;
    let mut worst_lamax_covered = 0.0f64;
    for (f, e) in fast.points.iter().zip(&exact_metrics.points) {
        let ds = (f.metrics.sel_db - e.metrics.sel_db).abs();
        let dl = (f.metrics.lamax_db - e.metrics.lamax_db).abs();
        assert!(
            ds.is_finite() && dl.is_finite(),
            "{:?} vs {:?}",
            f.metrics,
            e.metrics
        );
        worst_sel = worst_sel.max(ds);
        worst_lamax = worst_lamax.max(dl);
        if e.metrics.outside_direction_fraction < 0.5 {
            worst_lamax_covered = worst_lamax_covered.max(dl);
        }
        sum_sel += ds;
        sum_lamax += dl;
        worst_outside = worst_outside.max(
            (f.metrics.outside_direction_fraction - e.metrics.outside_direction_fraction).abs(),
        );
        assert_eq!(
            f.metrics.outside_hull_fraction > 0.0,
            e.metrics.outside_hull_fraction > 0.0
        );
    }
    let count = fast.points.len() as f64;
    Comparison {
        paths,
        worst_la_db: worst_la,
        rms_la_db: (sum2 / paths.max(1) as f64).sqrt(),
        all_paths: all,
        all_worst_la_db: all_worst,
        all_rms_la_db: (all_sum2 / all.max(1) as f64).sqrt(),
        worst_sel_db: worst_sel,
        mean_sel_db: sum_sel / count,
        worst_lamax_db: worst_lamax,
        worst_lamax_covered_db: worst_lamax_covered,
        mean_lamax_db: sum_lamax / count,
        worst_outside_fraction: worst_outside,
    }
}

/// EPNL of the tabulated kernel (from its band histories) against the exact kernel's, on
/// an `nx` x `ny` carpet: the |differences| sorted, dB, and the mean difference dB, over
/// the points with an EPNL in both.
pub fn compare_epnl(step_s: f64, nx: usize, ny: usize) -> (Vec<f64>, f64) {
    let (predictor, keyed, p, receivers) = approach(step_s, nx, ny, None);
    let positions = hemiprint::footprint::epnl::epnl_band_positions(predictor.bands());
    assert!(positions.is_some(), "the default grid holds the EPNL bands");
    let options = CarpetOptions {
        epnl_positions: positions,
        ..CarpetOptions::default()
    };
    let fast = carpet(&predictor, &keyed, &p, &receivers, &options);
    assert_eq!(fast.kernel, Kernel::Tabulated);
    let exact = carpet(
        &predictor,
        &keyed,
        &p,
        &receivers,
        &CarpetOptions {
            exact: true,
            ..options
        },
    );
    let (mut differences, mut sum) = (Vec::new(), 0.0);
    for (f, e) in fast.points.iter().zip(&exact.points) {
        let (a, b) = (f.metrics.epnl_db, e.metrics.epnl_db);
        assert_eq!(
            a.is_finite(),
            b.is_finite(),
            "EPNL defined in one kernel only"
        );
        if a.is_finite() {
            differences.push((a - b).abs());
            sum += a - b;
        }
    }
    differences.sort_by(f64::total_cmp);
    let mean = sum / differences.len().max(1) as f64;
    (differences, mean)
}
