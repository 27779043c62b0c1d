//! Criterion benchmark `approach-40k` of the footprint core (results in benches/README.md,
//! "## footprint"): a 3-minute approach (361 emission instants at 0.5 s) onto a 201 x 201
//! carpet over 6 km x 4 km with 24 bands: 361 x 40401 x 24 = 3.5e8 band evaluations.
//!
//! The database is ingested from the foreign test campaign (level flyovers only: every
//! approach key lies outside its hull and is projected onto the hull, three conditions per
//! instant instead of four). The measured iteration is `footprint::carpet::predict_carpet`
//! with its default options (the footprint job's default kernel: the tabulated carpet
//! kernel) and the per-receiver metrics (LA(t), LAmax, SEL, SEL 10 dB-down, OASPL,
//! coverage); EPNL is not included (see the README).
//!
//! `approach-40k-source` is the same run with a source-stage effect in the list (a change
//! `1.5 cos θ3` dB with the direction, evaluated at every node of every instant's emission
//! grid: the most the source stage can cost the tabulated kernel).
//!
//! `approach-40k-doc32` is the same run from a database of the Doc 32 kind of the same
//! campaign: its emission at the conditions the campaign flew, exported as Doc 32 hemispheres
//! (`hemiprint export`) and read back (`hemiprint import`): the Doc 32 condition
//! interpolation, gap fill and bilinear lookup through the same carpet kernel.
//!
//! `HEMIPRINT_BENCH_NX` shrinks the carpet (nx = ny) for a quick look,
//! `HEMIPRINT_BENCH_STEP_S` changes the emission step (same 3-minute approach),
//! `HEMIPRINT_BENCH_EXACT=1` times the exact per-path predictor instead,
//! `HEMIPRINT_BENCH_ONCE=1` times one run only (with `RAYON_NUM_THREADS=1`: the work per
//! iteration as CPU time, which the process's user time is not: rayon's idle workers spin).

use criterion::{Criterion, criterion_group, criterion_main};
use hemiprint::campaign::read_campaign;
use hemiprint::database::{DOC32_DEFAULT_EFFECTS, Database, Doc32Set, IngestOptions, ingest};
use hemiprint::effects::{
    Effect, EffectError, EffectInfo, EffectList, KeyContext, KeyedInstant, PathTabulation,
    PreparedSource, Registry, Stage,
};
use hemiprint::flight::Procedure;
use hemiprint::footprint::{CarpetOptions, Predictor, Receiver, doc32_hemispheres, predict_carpet};
use hemiprint::geometry::Directivity;
use std::path::{Path, PathBuf};

fn procedure(nx: usize) -> Procedure {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let text = format!(
        r#"
name = "approach-40k"
helicopter = "ec135.toml"
mass_kg = 2500.0
emission_step_s = 0.5

[atmosphere]
temperature_c = 15.0
relative_humidity_pct = 70.0
pressure_kpa = 101.325

[[control_points]]
x_m = -3100.0
y_m = 0.0
z_m = 340.0
v_m_s = 36.0

[[control_points]]
x_m = -1000.0
y_m = 0.0
z_m = 150.0
v_m_s = 34.0

[[control_points]]
x_m = 1200.0
y_m = 0.0
z_m = 60.0
v_m_s = 32.0

[[control_points]]
x_m = 2900.0
y_m = 0.0
z_m = 30.0
v_m_s = 30.0

[carpet]
kind = "grid"
x_min_m = -3000.0
x_max_m = 3000.0
nx = {nx}
y_min_m = -2000.0
y_max_m = 2000.0
ny = {nx}
height_m = 1.2
ground = "grass"
"#
    );
    Procedure::from_toml_str(&text, &root.join("examples").join("approach-40k.toml")).unwrap()
}

/// A direction-dependent source change, `1.5 cos θ3` dB in every band.
#[derive(Debug)]
struct DirectionalSource;

impl Effect for DirectionalSource {
    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "bench-directional-source".into(),
            version: 1,
            stages: vec![Stage::SourceCorrection],
            description: "1.5 cos(theta3) dB".into(),
            reference: "benchmark".into(),
            acts_through: vec![],
            parameters: vec![],
        }
    }
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::NotOnPath
    }
    fn prepare_source(
        &self,
        _context: &KeyContext,
        _bands: &hemiprint::acoustics::bands::BandGrid,
    ) -> Result<Option<Box<dyn PreparedSource>>, EffectError> {
        Ok(Some(Box::new(DirectionalSource)))
    }
}

impl PreparedSource for DirectionalSource {
    fn name(&self) -> &'static str {
        "bench-directional-source"
    }
    fn add_level_change_db(&self, _: &KeyedInstant, d: &Directivity, band_db: &mut [f64]) {
        let dl = 1.5 * d.theta3_deg.to_radians().cos();
        band_db.iter_mut().for_each(|x| *x += dl);
    }
}

fn bench(c: &mut Criterion) {
    let nx: usize = std::env::var("HEMIPRINT_BENCH_NX")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(201);
    let campaign =
        read_campaign(&Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/foreign-campaign"))
            .unwrap()
            .campaign;
    let (db, _) = ingest(&campaign, &EffectList::seed(), &IngestOptions::default()).unwrap();
    let with_source = Registry::builtin()
        .with(|| Box::new(DirectionalSource))
        .unwrap()
        .parse("seed,bench-directional-source")
        .unwrap();
    let (db_source, _) = ingest(&campaign, &with_source, &IngestOptions::default()).unwrap();
    let step: f64 = std::env::var("HEMIPRINT_BENCH_STEP_S")
        .ok()
        .and_then(|v| v.parse().ok())
        .unwrap_or(0.5);
    let p = procedure(nx);
    let trajectory = p.trajectory().unwrap();
    let mut times = trajectory.emission_times(step);
    times.truncate((180.0 / step).round() as usize + 1);
    let receivers: Vec<Receiver> = p
        .carpet
        .receivers()
        .iter()
        .map(Receiver::from_microphone)
        .collect();
    let predictor = Predictor::new(&db).unwrap();
    let predictor_source = Predictor::with_effects(
        &db_source,
        hemiprint::footprint::ConditionPooling::default(),
        Some(&with_source),
    )
    .unwrap();
    let conditions = hemiprint::app::flown_conditions(&db);
    let exported = doc32_hemispheres(&predictor, &conditions, 2500.0, 10.0).unwrap();
    let doc32_db = Database::from_doc32(
        "approach-40k Doc 32",
        Doc32Set {
            hemispheres: exported.into_iter().map(|e| e.hemisphere).collect(),
            scaling_factor: 2.0,
        },
        db.bands.clone(),
        db.helicopter.clone(),
        &EffectList::parse(DOC32_DEFAULT_EFFECTS).unwrap(),
    )
    .unwrap();
    let predictor_doc32 = Predictor::new(&doc32_db).unwrap();
    eprintln!(
        "approach-40k-doc32: {} Doc 32 hemispheres from {} flyovers",
        conditions.len(),
        db.flights.len()
    );
    let context = KeyContext {
        helicopter: &db.helicopter,
        mass_kg: p.mass_kg,
        atmosphere: &p.atmosphere,
        wind: &p.wind,
    };
    let keyed = predictor
        .effects()
        .derive_keys(&context, &trajectory, &times);
    let options = CarpetOptions {
        exact: std::env::var("HEMIPRINT_BENCH_EXACT").is_ok(),
        ..CarpetOptions::default()
    };
    eprintln!(
        "approach-40k: {} instants ({:.1} s of flight), {} receivers, {} bands",
        keyed.len(),
        trajectory.duration_s(),
        receivers.len(),
        db.bands.len()
    );
    let run_with = |predictor: &Predictor| {
        predict_carpet(
            predictor,
            &keyed,
            p.mass_kg,
            &p.atmosphere,
            &p.wind,
            &receivers,
            &options,
            &|_| {},
        )
        .unwrap()
        .points
        .iter()
        .map(|q| q.metrics.sel_db)
        .collect::<Vec<f64>>()
    };
    let run = || run_with(&predictor);
    let run_source = || run_with(&predictor_source);
    let run_doc32 = || run_with(&predictor_doc32);
    let t0 = std::time::Instant::now();
    let sel = run();
    eprintln!(
        "approach-40k: one run {:.3} s; SEL {:.1}..{:.1} dB(A)",
        t0.elapsed().as_secs_f64(),
        sel.iter().copied().fold(f64::INFINITY, f64::min),
        sel.iter().copied().fold(f64::NEG_INFINITY, f64::max)
    );
    if std::env::var("HEMIPRINT_BENCH_ONCE").is_ok() {
        return;
    }
    let mut group = c.benchmark_group("footprint");
    group.sample_size(10);
    group.measurement_time(std::time::Duration::from_secs(20));
    group.bench_function("approach-40k", |b| b.iter(&run));
    group.bench_function("approach-40k-source", |b| b.iter(&run_source));
    group.bench_function("approach-40k-doc32", |b| b.iter(&run_doc32));
    group.finish();
}

criterion_group!(benches, bench);
criterion_main!(benches);
