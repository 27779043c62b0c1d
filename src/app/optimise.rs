//! The optimise job: `hemiprint optimise PROCEDURE --out DIR [--db DB.hemi] [--budget N]
//! [--seed S] [--quiet]` (docs/optimise.md).
//!
//! Reads the procedure and its `[optimise]` table, builds the database's predictor once,
//! searches ([`crate::optimise::optimise`]), and writes into `DIR`:
//!
//! - `optimised.toml`: the procedure with the optimum's control points, which `fly` and
//!   `footprint` accept as it is;
//! - `sel_before.png`, `sel_after.png`, `sel_difference.png` (the objective's metric, SEL
//!   for a flight-time objective) and the same three as ESRI ASCII grids (`*.asc`);
//! - `procedure.png`: plan view (with the population or the named points), height and ground
//!   speed before and after (seed Fig. 7 style);
//! - `emission_parameters.png`: α_TPP, C_T and μ before and after (seed Fig. 10 style);
//! - `convergence.png`: the best objective against evaluations;
//! - with two objectives, `pareto.png` and `pareto.csv` with one procedure file per front
//!   point (`pareto_<k>.toml`);
//! - `summary.json`: objective values before and after, constraint margins, extrapolation
//!   shares, evaluations, seed and why the search stopped.
//!
//! Nothing is written on error: every output goes into a staging folder inside `DIR` and is
//! moved into place when all succeeded.

use crate::app::footprint::{grid_geometry, remove_stale_staging};
use crate::database::file::{DatabaseFileError, read_database};
use crate::flight::procedure::{Procedure, ProcedureError};
use crate::footprint::FootprintError;
use crate::footprint::carpet::CarpetOptions;
use crate::footprint::outputs::esri_ascii_grid;
use crate::footprint::predictor::{Predictor, Receiver};
use crate::footprint::{ProcedureCarpet, predict_procedure};
use crate::optimise::{
    ConstraintMargins, Metric, Objective, OptimiseError, OptimiseRun, OptimiseSpec, Problem,
    SpecError, optimise, optimised_procedure_text,
};
use crate::report::ReportError;
use crate::report::flight::{KeyPoint, KeySeries, emission_series_figure};
use crate::report::footprint::{FootprintMap, MapScale, footprint_map};
use crate::report::optimise::{
    FlownPoint, FlownProcedure, convergence_figure, pareto_figure, procedure_comparison_figure,
};
use serde::Serialize;
use std::path::{Path, PathBuf};

const STAGING_PREFIX: &str = ".optimise-staging-";

/// Options of the job.
#[derive(Debug, Clone)]
pub struct OptimiseOptions {
    /// The database.
    pub database: PathBuf,
    /// Objective evaluations (overrides the table's `budget`).
    pub budget: Option<usize>,
    /// Seed (overrides the table's `seed`).
    pub seed: Option<u64>,
    /// No progress bar.
    pub quiet: bool,
}

/// Why the job failed.
#[derive(Debug, thiserror::Error)]
pub enum OptimiseJobError {
    /// The procedure file is wrong.
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// The `[optimise]` table is wrong.
    #[error(transparent)]
    Spec(#[from] SpecError),
    /// The database file does not exist.
    #[error("database {} not found: pass --db FILE.hemi (or set HEMIPRINT_DATABASE)", .0.display())]
    MissingDatabase(PathBuf),
    /// The database cannot be read.
    #[error(transparent)]
    Database(#[from] DatabaseFileError),
    /// The database cannot predict.
    #[error(transparent)]
    Prediction(#[from] FootprintError),
    /// The search found nothing feasible.
    #[error(transparent)]
    Search(#[from] OptimiseError),
    /// A figure cannot be drawn.
    #[error(transparent)]
    Report(#[from] ReportError),
    /// An output cannot be written.
    #[error("{}: {source}", file.display())]
    Write {
        /// The file or folder.
        file: PathBuf,
        /// Why.
        source: std::io::Error,
    },
}

/// One objective's values.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct ObjectiveSummary {
    /// What it is, with its unit.
    pub description: String,
    /// The procedure as given, on its own carpet.
    pub before: f64,
    /// The optimum, on the procedure's carpet.
    pub after: f64,
    /// `after / before − 1` (negative: lower).
    pub relative_change: f64,
    /// The values the search ranked by (smoothed counts on the search carpet).
    pub search_before: f64,
    /// The optimum's search value.
    pub search_after: f64,
    /// A population-weighted exposure as its population-weighted energy mean level
    /// `10 lg(Σ P_i 10^(L_i/10) / Σ P_i)`, dB(A), before and after.
    pub mean_level_db: Option<[f64; 2]>,
}

/// The area of the procedure's grid at or above a level, before and after.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct AreaAbove {
    /// The metric (SEL or LAmax).
    pub metric: String,
    /// The threshold, dB(A).
    pub threshold_db: f64,
    /// Area as given, km².
    pub before_km2: f64,
    /// Area optimised, km².
    pub after_km2: f64,
}

/// `summary.json`.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct OptimiseSummary {
    /// hemiprint's version.
    pub program_version: String,
    /// The procedure's name.
    pub procedure: String,
    /// The procedure file.
    pub procedure_file: String,
    /// The database.
    pub database: String,
    /// Seed of the search.
    pub seed: u64,
    /// The evaluation budget.
    pub budget: usize,
    /// Evaluations made.
    pub evaluations: usize,
    /// Feasible ones among them.
    pub feasible_evaluations: usize,
    /// Why each search stopped.
    pub stopped_because: Vec<String>,
    /// The free coordinates: `(point, coordinate, lo, hi, before, after)`.
    pub free: Vec<FreeSummary>,
    /// The objectives.
    pub objectives: Vec<ObjectiveSummary>,
    /// Areas of the procedure's grid at or above 70-95 dB(A) of the objective's metric,
    /// before and after (whatever the objective).
    pub areas_above: Vec<AreaAbove>,
    /// Limit of the extrapolation shares.
    pub max_extrapolation_share: f64,
    /// Whether the procedure as given meets every constraint (if not, the optimum may score
    /// worse than it: it is the best that does).
    pub feasible_before: bool,
    /// Constraint margins of the procedure as given.
    pub margins_before: ConstraintMargins,
    /// Constraint margins of the optimum (on the procedure's carpet).
    pub margins_after: ConstraintMargins,
    /// Start and end states (position m, ground speed m/s, heading deg) before and after:
    /// the same by construction, stated.
    pub end_states: EndStates,
    /// The Pareto front (two objectives): the values per point, by the first objective.
    pub pareto_front: Vec<[f64; 2]>,
    /// The files written.
    pub files: Vec<String>,
}

/// A free coordinate before and after.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct FreeSummary {
    /// Control point.
    pub point: usize,
    /// Key in the procedure file.
    pub coordinate: String,
    /// Bounds.
    pub bounds: [f64; 2],
    /// As given.
    pub before: f64,
    /// Optimised.
    pub after: f64,
}

/// The start and end states of the two procedures.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct EndStates {
    /// `[x, y, z, ground speed, heading]` at the start, as given and optimised.
    pub start: [[f64; 5]; 2],
    /// The same at the end.
    pub end: [[f64; 5]; 2],
}

/// What the job did.
#[derive(Debug, Clone)]
pub struct OptimiseOutcome {
    /// `summary.json`'s content.
    pub summary: OptimiseSummary,
    /// The files written.
    pub files: Vec<PathBuf>,
    /// The search itself.
    pub run: OptimiseRun,
}

fn write_err(file: &Path) -> impl Fn(std::io::Error) -> OptimiseJobError + '_ {
    move |source| OptimiseJobError::Write {
        file: file.to_path_buf(),
        source,
    }
}

/// A flown procedure's samples for the figures and its emission parameters.
struct Flown {
    path: Vec<FlownPoint>,
    keys: Vec<KeyPoint>,
    control_points: Vec<[f64; 4]>,
    sel_grid: Vec<f64>,
    metric_grid: Vec<f64>,
    states: [[f64; 5]; 2],
}

fn fly_and_map(
    procedure: &Procedure,
    predictor: &Predictor,
    metric: Metric,
) -> Result<Flown, OptimiseJobError> {
    let trajectory = procedure
        .trajectory()
        .map_err(|e| OptimiseJobError::Prediction(FootprintError::Input(e.to_string())))?;
    let receivers: Vec<Receiver> = procedure
        .carpet
        .receivers()
        .iter()
        .map(Receiver::from_microphone)
        .collect();
    let ProcedureCarpet { keyed, carpet } = predict_procedure(
        predictor,
        procedure,
        &trajectory,
        &receivers,
        &CarpetOptions::default(),
        &|_| {},
    )?;
    let mut distance = 0.0;
    let mut path: Vec<FlownPoint> = Vec::with_capacity(keyed.len());
    for (i, k) in keyed.iter().enumerate() {
        if i > 0 {
            let p = &keyed[i - 1].state.position_m;
            distance += (k.state.position_m.x - p.x).hypot(k.state.position_m.y - p.y);
        }
        path.push(FlownPoint {
            x_m: k.state.position_m.x,
            y_m: k.state.position_m.y,
            z_m: k.state.position_m.z,
            speed_m_s: k.state.velocity_m_s.norm(),
            distance_m: distance,
        });
    }
    for p in &mut path {
        p.distance_m -= distance;
    }
    let keys = keyed
        .iter()
        .map(|k| KeyPoint {
            t_s: k.state.t_s,
            alpha_tpp_deg: k.keys.alpha_tpp_deg,
            thrust_coefficient: k.keys.thrust_coefficient,
            advance_ratio: k.keys.advance_ratio,
        })
        .collect();
    let state_of = |t: f64| {
        let s = trajectory.state_at(t);
        [
            s.position_m.x,
            s.position_m.y,
            s.position_m.z,
            s.velocity_m_s.norm(),
            s.velocity_m_s
                .x
                .atan2(s.velocity_m_s.y)
                .to_degrees()
                .rem_euclid(360.0),
        ]
    };
    let level = |m: &crate::footprint::metrics::ReceiverMetrics| match metric {
        Metric::Sel => m.sel_db,
        Metric::Lamax => m.lamax_db,
    };
    Ok(Flown {
        path,
        keys,
        control_points: procedure
            .control_points
            .iter()
            .map(|c| [c.x_m, c.y_m, c.z_m, c.v_m_s])
            .collect(),
        sel_grid: carpet.points.iter().map(|p| p.metrics.sel_db).collect(),
        metric_grid: carpet.points.iter().map(|p| level(&p.metrics)).collect(),
        states: [state_of(trajectory.start_s()), state_of(trajectory.end_s())],
    })
}

/// Thresholds of [`OptimiseSummary::areas_above`], dB(A).
const AREA_THRESHOLDS_DB: [f64; 6] = [70.0, 75.0, 80.0, 85.0, 90.0, 95.0];

fn areas_above(
    procedure: &Procedure,
    metric: Metric,
    before: &Flown,
    after: &Flown,
) -> Vec<AreaAbove> {
    let Some((g, _, _)) = grid_geometry(&procedure.carpet) else {
        return Vec::new();
    };
    let cell_km2 = g.dx_m * g.dy_m * 1e-6;
    let area =
        |levels: &[f64], t: f64| levels.iter().filter(|&&l| l >= t).count() as f64 * cell_km2;
    AREA_THRESHOLDS_DB
        .iter()
        .map(|&t| AreaAbove {
            metric: metric.label().into(),
            threshold_db: t,
            before_km2: area(&before.metric_grid, t),
            after_km2: area(&after.metric_grid, t),
        })
        .collect()
}

/// How an objective is shown in the progress bar and the convergence plot: a
/// population-weighted exposure as its mean level (dB), which reads; others as they are.
fn shown_objective(objective: &Objective) -> (Box<dyn Fn(f64) -> f64 + Sync + '_>, String) {
    match objective.metric() {
        Some(metric) if objective.population_mean_level_db(1.0).is_some() => (
            Box::new(move |e: f64| objective.population_mean_level_db(e).unwrap_or(e)),
            format!("population-weighted mean {} (dB(A))", metric.label()),
        ),
        _ => (Box::new(|v| v), objective.describe()),
    }
}

/// Runs the job (module documentation).
pub fn run_optimise(
    procedure_file: &Path,
    out_dir: &Path,
    options: &OptimiseOptions,
) -> Result<OptimiseOutcome, OptimiseJobError> {
    let text = crate::io::read_text_capped(procedure_file, crate::io::MAX_TEXT_FILE_BYTES)
        .map_err(|source| ProcedureError::Io {
            file: procedure_file.to_path_buf(),
            source,
        })?;
    let procedure = Procedure::from_toml_str(&text, procedure_file)?;
    let mut spec = OptimiseSpec::from_toml_str(&text, procedure_file, &procedure)?;
    if let Some(b) = options.budget {
        spec.budget = b.max(1);
    }
    if let Some(s) = options.seed {
        spec.seed = s;
    }
    if !options.database.exists() {
        return Err(OptimiseJobError::MissingDatabase(options.database.clone()));
    }
    let db = read_database(&options.database)?;
    let predictor = Predictor::new(&db)?;
    let metric = spec
        .objective
        .metric()
        .or(spec.second_objective.as_ref().and_then(Objective::metric))
        .unwrap_or(Metric::Sel);
    let (budget, seed) = (spec.budget, spec.seed);
    let problem = Problem::new(procedure.clone(), spec.clone(), &predictor);

    // The output and staging folders first, so that an unusable --out is reported before
    // a search of minutes; both are removed again on any error.
    let created = !out_dir.exists();
    std::fs::create_dir_all(out_dir).map_err(write_err(out_dir))?;
    remove_stale_staging(out_dir, STAGING_PREFIX);
    let staging = out_dir.join(format!("{STAGING_PREFIX}{}", std::process::id()));
    let clean_up = || {
        let _ = std::fs::remove_dir_all(&staging);
        if created {
            let _ = std::fs::remove_dir(out_dir);
        }
    };
    if let Err(source) = std::fs::create_dir_all(&staging) {
        clean_up();
        return Err(write_err(&staging)(source));
    }
    let searched = (|| {
        let bar = if options.quiet {
            indicatif::ProgressBar::hidden()
        } else {
            let bar = indicatif::ProgressBar::with_draw_target(
                Some(budget as u64),
                indicatif::ProgressDrawTarget::stderr(),
            );
            if let Ok(style) = indicatif::ProgressStyle::with_template(
                "optimise {bar:40} {pos}/{len} evaluations, best {msg} ({elapsed}, eta {eta})",
            ) {
                bar.set_style(style);
            }
            bar
        };
        let (shown, unit) = shown_objective(&problem.spec.objective);
        let run = optimise(&problem, budget, seed, &|done, _, best| {
            bar.set_position(done as u64);
            bar.set_message(if best.is_finite() {
                format!("{:.4} {unit}", shown(best))
            } else {
                "none feasible yet".into()
            });
        });
        bar.finish_and_clear();
        let run = run?;
        let optimised = problem.candidate(&run.best_final.x);
        let before = fly_and_map(&procedure, &predictor, metric)?;
        let after = fly_and_map(&optimised, &predictor, metric)?;
        // Every output into the staging folder, then moved into place.
        let (names, summary) = write_outputs(
            &text,
            procedure_file,
            options,
            &problem,
            &run,
            &before,
            &after,
            metric,
            &staging,
        )?;
        Ok::<_, OptimiseJobError>((run, names, summary))
    })();
    let (run, names, mut summary) = match searched {
        Ok(done) => done,
        Err(e) => {
            clean_up();
            return Err(e);
        }
    };
    let mut files = Vec::new();
    for name in &names {
        let to = out_dir.join(name);
        std::fs::rename(staging.join(name), &to).map_err(write_err(&to))?;
        files.push(to);
    }
    let _ = std::fs::remove_dir_all(&staging);
    summary.files = names;
    Ok(OptimiseOutcome {
        summary,
        files,
        run,
    })
}

#[allow(clippy::too_many_arguments)]
fn write_outputs(
    text: &str,
    procedure_file: &Path,
    options: &OptimiseOptions,
    problem: &Problem<'_>,
    run: &OptimiseRun,
    before: &Flown,
    after: &Flown,
    metric: Metric,
    staging: &Path,
) -> Result<(Vec<String>, OptimiseSummary), OptimiseJobError> {
    let spec = &problem.spec;
    let procedure = &problem.procedure;
    let mut names: Vec<String> = Vec::new();
    let put = |name: &str, bytes: &[u8], names: &mut Vec<String>| {
        let p = staging.join(name);
        crate::io::write_atomically(&p, bytes).map_err(write_err(&p))?;
        names.push(name.to_string());
        Ok::<(), OptimiseJobError>(())
    };
    let objectives = spec.objectives();
    let objective_summaries: Vec<ObjectiveSummary> = objectives
        .iter()
        .enumerate()
        .map(|(k, o)| {
            let b = run.start_final.objectives[k];
            let a = run.best_final.objectives[k];
            ObjectiveSummary {
                description: o.describe(),
                before: b,
                after: a,
                relative_change: if b != 0.0 { a / b - 1.0 } else { 0.0 },
                search_before: run.start_search.objectives[k],
                search_after: run.best_search.objectives[k],
                mean_level_db: o
                    .population_mean_level_db(b)
                    .zip(o.population_mean_level_db(a))
                    .map(|(b, a)| [b, a]),
            }
        })
        .collect();
    let header = format!(
        "# Optimised by hemiprint {} `optimise` from {} (seed {}, {} evaluations):\n{}# see summary.json beside this file.\n",
        env!("CARGO_PKG_VERSION"),
        procedure_file.display(),
        spec.seed,
        run.evaluations,
        objective_summaries
            .iter()
            .map(|o| format!(
                "#   {}: {:.6} -> {:.6} ({:+.1} %)\n",
                o.description,
                o.before,
                o.after,
                100.0 * o.relative_change
            ))
            .collect::<String>()
    );
    let optimised_text =
        optimised_procedure_text(text, procedure_file, spec, &run.best_final.x, &header)?;
    put("optimised.toml", optimised_text.as_bytes(), &mut names)?;

    // Maps.
    if let Some((g, xs, ys)) = grid_geometry(&procedure.carpet) {
        let difference: Vec<f64> = after
            .metric_grid
            .iter()
            .zip(&before.metric_grid)
            .map(|(a, b)| a - b)
            .collect();
        let track =
            |f: &Flown| -> Vec<(f64, f64)> { f.path.iter().map(|p| (p.x_m, p.y_m)).collect() };
        let (tb, ta) = (track(before), track(after));
        let label = format!("{} (dB(A))", metric.label());
        let diff_label = format!("{} after - before (dB)", metric.label());
        type MapSpec<'m> = (
            &'m str,
            &'m str,
            &'m [f64],
            &'m [(f64, f64)],
            MapScale,
            &'m str,
        );
        let maps: [MapSpec<'_>; 3] = [
            (
                "before",
                "as given",
                &before.metric_grid,
                &tb,
                MapScale::Levels,
                &label,
            ),
            (
                "after",
                "optimised",
                &after.metric_grid,
                &ta,
                MapScale::Levels,
                &label,
            ),
            (
                "difference",
                "optimised minus as given (track: optimised)",
                &difference,
                &ta,
                MapScale::Difference,
                &diff_label,
            ),
        ];
        let stem = match metric {
            Metric::Sel => "sel",
            Metric::Lamax => "lamax",
        };
        for (suffix, what, values, tr, scale, label) in maps {
            let title = format!("{}: {} {what}", procedure.name, metric.label());
            let png = format!("{stem}_{suffix}.png");
            footprint_map(
                &staging.join(&png),
                &FootprintMap {
                    title: &title,
                    label,
                    x_m: &xs,
                    y_m: &ys,
                    values,
                    track: tr,
                    microphones: &[],
                    scale,
                },
            )?;
            names.push(png);
            put(
                &format!("{stem}_{suffix}.asc"),
                esri_ascii_grid(&g, values).as_bytes(),
                &mut names,
            )?;
        }
        if metric != Metric::Sel {
            for (suffix, f) in [("before", before), ("after", after)] {
                put(
                    &format!("sel_{suffix}.asc"),
                    esri_ascii_grid(&g, &f.sel_grid).as_bytes(),
                    &mut names,
                )?;
            }
        }
    }

    // The procedure and its emission parameters.
    type Marks = (Vec<(f64, f64, f64)>, Vec<(f64, f64)>);
    let (persons, points): Marks = match &spec.objective {
        Objective::Population { raster, .. } => (
            raster
                .populated_cells()
                .iter()
                .map(|c| (c.x_m, c.y_m, c.persons))
                .collect(),
            Vec::new(),
        ),
        Objective::Points { points, .. } => {
            (Vec::new(), points.iter().map(|p| (p.x_m, p.y_m)).collect())
        }
        _ => (Vec::new(), Vec::new()),
    };
    let figure = staging.join("procedure.png");
    procedure_comparison_figure(
        &figure,
        &format!("{}: as given and optimised", procedure.name),
        &FlownProcedure {
            label: "as given",
            path: &before.path,
            control_points: &before.control_points,
        },
        &FlownProcedure {
            label: "optimised",
            path: &after.path,
            control_points: &after.control_points,
        },
        &persons,
        &points,
    )?;
    names.push("procedure.png".into());
    emission_series_figure(
        &staging.join("emission_parameters.png"),
        &format!("{}: emission parameters", procedure.name),
        &[
            KeySeries {
                label: Some("as given"),
                keys: &before.keys,
                muted: true,
            },
            KeySeries {
                label: Some("optimised"),
                keys: &after.keys,
                muted: false,
            },
        ],
    )?;
    names.push("emission_parameters.png".into());
    let (shown, y_label) = shown_objective(&spec.objective);
    let history: Vec<(usize, f64, f64)> = run
        .convergence
        .iter()
        .map(|c| (c.run, c.evaluations as f64, shown(c.best_objective)))
        .collect();
    convergence_figure(
        &staging.join("convergence.png"),
        &format!("{}: convergence (search carpet)", procedure.name),
        &y_label,
        &history,
        shown(run.start_search.objectives[0]),
    )?;
    names.push("convergence.png".into());

    // The front.
    if let Some(second) = &spec.second_objective {
        let mut csv = format!(
            "point,{},{},file\n",
            spec.objective.describe().replace(',', ";"),
            second.describe().replace(',', ";")
        );
        for (k, p) in run.pareto_front.iter().enumerate() {
            let name = format!("pareto_{k}.toml");
            let t = optimised_procedure_text(
                text,
                procedure_file,
                spec,
                &p.x,
                &format!(
                    "# Pareto point {k} of hemiprint `optimise` from {}: {:.6}, {:.6}\n",
                    procedure_file.display(),
                    p.objectives[0],
                    p.objectives[1]
                ),
            )?;
            put(&name, t.as_bytes(), &mut names)?;
            csv.push_str(&format!(
                "{k},{},{},{name}\n",
                p.objectives[0], p.objectives[1]
            ));
        }
        put("pareto.csv", csv.as_bytes(), &mut names)?;
        let front: Vec<[f64; 2]> = run.pareto_front.iter().map(|p| p.objectives).collect();
        pareto_figure(
            &staging.join("pareto.png"),
            (&spec.objective.describe(), &second.describe()),
            &front,
            [run.start_final.objectives[0], run.start_final.objectives[1]],
            [run.best_final.objectives[0], run.best_final.objectives[1]],
        )?;
        names.push("pareto.png".into());
    }

    let start = problem.start();
    let mut summary = OptimiseSummary {
        program_version: env!("CARGO_PKG_VERSION").into(),
        procedure: procedure.name.clone(),
        procedure_file: procedure_file.display().to_string(),
        database: options.database.display().to_string(),
        seed: spec.seed,
        budget: spec.budget,
        evaluations: run.evaluations,
        feasible_evaluations: run.feasible_evaluations,
        stopped_because: run.stopped_because.clone(),
        free: spec
            .free
            .iter()
            .zip(start.iter().zip(&run.best_final.x))
            .map(|(f, (b, a))| FreeSummary {
                point: f.point,
                coordinate: f.coordinate.key().into(),
                bounds: [f.lo, f.hi],
                before: *b,
                after: *a,
            })
            .collect(),
        objectives: objective_summaries,
        areas_above: areas_above(procedure, metric, before, after),
        max_extrapolation_share: spec.max_extrapolation_share,
        feasible_before: run.start_final.feasible(),
        margins_before: run.start_final.margins.clone(),
        margins_after: run.best_final.margins.clone(),
        end_states: EndStates {
            start: [before.states[0], after.states[0]],
            end: [before.states[1], after.states[1]],
        },
        pareto_front: run.pareto_front.iter().map(|p| p.objectives).collect(),
        files: Vec::new(),
    };
    names.push("summary.json".into());
    summary.files = names.clone();
    let json = serde_json::to_string_pretty(&summary).unwrap_or_default();
    let p = staging.join("summary.json");
    crate::io::write_atomically(&p, json.as_bytes()).map_err(write_err(&p))?;
    Ok((names, summary))
}
