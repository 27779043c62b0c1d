//! The `fly` job: read a procedure, build its trajectory, trim it at every emission instant,
//! check flyability and comfort, and write the emission-parameter history and its figures.
//!
//! Outputs in the output folder, each written atomically (temporary file, then rename):
//!
//! - `emission.csv`: one row per emission instant ([`EMISSION_COLUMNS`]);
//! - `emission.json` (with `--json`): summary, violations and the same rows;
//! - `trajectory.png`, `emission_parameters.png`, `vrs.png` (seed Figs. 7, 10, 9).
//!
//! Flyability is checked at [`Procedure::check_times`]. An
//! unflyable procedure writes nothing and returns [`FlyError::Unflyable`] unless
//! `allow_unflyable` is set.
//!
//! The trim uses the procedure's wind (the seed's flyability checks "take the wind into
//! account"; the footprint job decides separately whether its keys use the `wind-trim`
//! effect).

use crate::flight::flyability::{FlyabilityReport, check_flyability, vrs_plane_speeds_m_s};
use crate::flight::procedure::{Procedure, ProcedureError};
use crate::flight::state::FlightState;
use crate::flight::trajectory::{ControlPoint, Trajectory, TrajectoryError};
use crate::flight::trim::{Trim, trim};
use crate::report::ReportError;
use crate::report::flight::{
    KeyPoint, PathPoint, VrsPoint, emission_parameters_figure, trajectory_figure, vrs_figure,
};
use serde::Serialize;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

/// Columns of `emission.csv`, in order (units in the names; angles in degrees, body rates in
/// deg/s, power in W).
pub const EMISSION_COLUMNS: [&str; 41] = [
    "t_s",
    "x_m",
    "y_m",
    "z_m",
    "vx_m_s",
    "vy_m_s",
    "vz_m_s",
    "air_vx_m_s",
    "air_vy_m_s",
    "air_vz_m_s",
    "ax_m_s2",
    "ay_m_s2",
    "az_m_s2",
    "roll_deg",
    "pitch_deg",
    "heading_deg",
    "p_deg_s",
    "q_deg_s",
    "r_deg_s",
    "alpha_tpp_deg",
    "thrust_coefficient",
    "advance_ratio",
    "inflow_ratio",
    "induced_inflow_ratio",
    "thrust_n",
    "power_induced_w",
    "power_profile_w",
    "power_parasite_w",
    "power_climb_w",
    "power_total_w",
    "load_factor",
    "flight_path_angle_air_deg",
    "flight_path_angle_ground_deg",
    "sideslip_deg",
    "density_kg_m3",
    "airspeed_m_s",
    "ground_speed_m_s",
    "distance_along_track_m",
    "vrs_horizontal_speed_m_s",
    "vrs_descent_speed_m_s",
    "inflow_regime",
];

/// Options of the job.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct FlyOptions {
    /// Also write `emission.json`.
    pub json: bool,
    /// Write the outputs even when the procedure fails a check.
    pub allow_unflyable: bool,
}

/// Why the job failed.
#[derive(Debug, thiserror::Error)]
pub enum FlyError {
    /// The procedure file is bad (the message names file, line and key).
    #[error(transparent)]
    Procedure(#[from] ProcedureError),
    /// The control points do not make a trajectory.
    #[error("{}: {source}", file.display())]
    Trajectory {
        /// The procedure file.
        file: PathBuf,
        /// Why.
        source: TrajectoryError,
    },
    /// The procedure fails flyability or comfort checks (and `allow_unflyable` was not set);
    /// nothing was written. `listing` lists every violation interval.
    #[error("procedure `{name}` is not flyable:\n{listing}")]
    Unflyable {
        /// The procedure's name.
        name: String,
        /// The violations, one interval a line.
        listing: String,
        /// The full report.
        report: Box<FlyabilityReport>,
    },
    /// An output could not be written: check the folder exists and is writable.
    #[error("{}: cannot write: {source}", file.display())]
    Write {
        /// The file.
        file: PathBuf,
        /// The I/O error.
        source: std::io::Error,
    },
    /// A figure could not be drawn.
    #[error(transparent)]
    Figure(#[from] ReportError),
}

/// One emission instant of the history.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct EmissionRow {
    /// The flight state.
    pub state: FlightState,
    /// Its trim.
    pub trim: Trim,
    /// Horizontal distance flown since the start, m.
    pub distance_along_track_m: f64,
    /// Air-relative speed in H1-H2, m/s (VRS diagram abscissa).
    pub vrs_horizontal_speed_m_s: f64,
    /// Air-relative descent speed along H3, m/s (VRS diagram ordinate).
    pub vrs_descent_speed_m_s: f64,
}

/// The flown, trimmed and checked procedure.
#[derive(Debug, Clone)]
pub struct FlightHistory {
    /// The procedure.
    pub procedure: Procedure,
    /// The trajectory.
    pub trajectory: Trajectory,
    /// One row per emission instant.
    pub emission: Vec<EmissionRow>,
    /// Rows on the finer check grid (used for the checks and the figures).
    pub checked: Vec<EmissionRow>,
    /// The flyability and comfort report (on the check grid).
    pub report: FlyabilityReport,
}

/// What the job produced.
#[derive(Debug, Clone)]
pub struct FlyOutcome {
    /// The history.
    pub history: FlightHistory,
    /// The summary printed by the command line.
    pub summary: String,
    /// The files written.
    pub files: Vec<PathBuf>,
}

/// Rows at `times`, with the distance along track integrated by the trapezoidal rule.
fn rows_at(procedure: &Procedure, trajectory: &Trajectory, times: &[f64]) -> Vec<EmissionRow> {
    let mut rows: Vec<EmissionRow> = Vec::with_capacity(times.len());
    for &t in times {
        let state = trajectory.state_at(t);
        let trimmed = trim(
            &procedure.helicopter,
            procedure.mass_kg,
            &procedure.atmosphere,
            Some(&procedure.wind),
            &state,
        );
        let distance = match rows.last() {
            None => 0.0,
            Some(prev) => {
                prev.distance_along_track_m
                    + 0.5
                        * (prev.state.horizontal_ground_speed_m_s()
                            + state.horizontal_ground_speed_m_s())
                        * (state.t_s - prev.state.t_s)
            }
        };
        let (h, d) = vrs_plane_speeds_m_s(&state.attitude, &trimmed.air_velocity_m_s);
        rows.push(EmissionRow {
            state,
            trim: trimmed,
            distance_along_track_m: distance,
            vrs_horizontal_speed_m_s: h,
            vrs_descent_speed_m_s: d,
        });
    }
    rows
}

/// Builds, trims and checks a procedure (no output written).
pub fn simulate(procedure: &Procedure) -> Result<FlightHistory, FlyError> {
    let trajectory = procedure
        .trajectory()
        .map_err(|source| FlyError::Trajectory {
            file: procedure.file.clone(),
            source,
        })?;
    let emission = rows_at(
        procedure,
        &trajectory,
        &trajectory.emission_times(procedure.emission_step_s),
    );
    let checked = rows_at(procedure, &trajectory, &procedure.check_times(&trajectory));
    let states: Vec<FlightState> = checked.iter().map(|r| r.state).collect();
    let trims: Vec<Trim> = checked.iter().map(|r| r.trim).collect();
    let report = check_flyability(&procedure.helicopter, &states, &trims);
    Ok(FlightHistory {
        procedure: procedure.clone(),
        trajectory,
        emission,
        checked,
        report,
    })
}

/// The violations of a report, one interval a line with its worst values.
pub fn violation_listing(report: &FlyabilityReport) -> String {
    let mut out = String::new();
    for interval in report.intervals() {
        let worst = report
            .violations
            .iter()
            .filter(|v| {
                v.kind == interval.kind && v.t_s >= interval.start_s && v.t_s <= interval.end_s
            })
            .max_by(|a, b| {
                let excess = |v: &crate::flight::flyability::Violation| {
                    v.values.first().map_or(0.0, |m| (m.value - m.limit).abs())
                };
                excess(a).total_cmp(&excess(b))
            });
        let _ = write!(
            out,
            "  {} from t = {:.1} s to {:.1} s ({} instants)",
            interval.kind.label(),
            interval.start_s,
            interval.end_s,
            interval.count
        );
        if let Some(w) = worst {
            let _ = write!(
                out,
                ", worst at t = {:.1} s, position ({:.0}, {:.0}, {:.0}) m:",
                w.t_s, w.position_m[0], w.position_m[1], w.position_m[2]
            );
            for m in &w.values {
                let _ = write!(
                    out,
                    " {} {:.3} {} (limit {:.3});",
                    m.name, m.value, m.unit, m.limit
                );
            }
        }
        out.push('\n');
    }
    out
}

fn range_of(rows: &[EmissionRow], f: impl Fn(&EmissionRow) -> f64) -> (f64, f64) {
    rows.iter()
        .map(f)
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(lo, hi), v| {
            (lo.min(v), hi.max(v))
        })
}

/// The text summary of a history.
pub fn summary(history: &FlightHistory) -> String {
    let p = &history.procedure;
    let rows = &history.emission;
    let mut s = String::new();
    let _ = writeln!(s, "procedure: {} ({})", p.name, p.file.display());
    let _ = writeln!(
        s,
        "helicopter: {}, mass {:.0} kg",
        p.helicopter.name, p.mass_kg
    );
    let distance = history
        .checked
        .last()
        .map_or(0.0, |r| r.distance_along_track_m);
    let _ = writeln!(
        s,
        "duration {:.1} s, {} emission instants every {} s, horizontal distance {:.0} m",
        history.trajectory.duration_s(),
        rows.len(),
        p.emission_step_s,
        distance
    );
    let (a0, a1) = range_of(rows, |r| r.trim.keys.alpha_tpp_deg);
    let (c0, c1) = range_of(rows, |r| r.trim.keys.thrust_coefficient);
    let (m0, m1) = range_of(rows, |r| r.trim.keys.advance_ratio);
    let (p0, p1) = range_of(rows, |r| r.trim.power.total_w() / 1e3);
    let (n0, n1) = range_of(rows, |r| r.trim.load_factor);
    let _ = writeln!(
        s,
        "alpha_TPP {a0:.2} .. {a1:.2} deg, C_T {c0:.5} .. {c1:.5}, mu {m0:.3} .. {m1:.3}"
    );
    let _ = writeln!(
        s,
        "main-rotor power {p0:.0} .. {p1:.0} kW, load factor {n0:.3} .. {n1:.3} g"
    );
    if history.report.is_flyable() {
        let _ = writeln!(
            s,
            "flyability and comfort: OK ({} instants checked)",
            history.report.checked
        );
    } else {
        let _ = writeln!(
            s,
            "flyability and comfort: NOT FLYABLE ({} violations in {} instants checked)",
            history.report.violations.len(),
            history.report.checked
        );
        s.push_str(&violation_listing(&history.report));
    }
    s
}

/// Writes `bytes` to `path` atomically ([`crate::io::write_atomically`]).
pub fn write_atomically(path: &Path, bytes: &[u8]) -> Result<(), FlyError> {
    crate::io::write_atomically(path, bytes).map_err(|source| FlyError::Write {
        file: path.to_path_buf(),
        source,
    })
}

/// Draws a figure into a temporary PNG and renames it onto `path`.
fn figure_atomically(
    path: &Path,
    draw: impl FnOnce(&Path) -> Result<(), ReportError>,
) -> Result<(), FlyError> {
    let tmp = crate::io::temporary_sibling(path);
    if let Err(e) = draw(&tmp) {
        let _ = std::fs::remove_file(&tmp);
        return Err(ReportError {
            file: path.to_path_buf(),
            message: e.message,
        }
        .into());
    }
    std::fs::rename(&tmp, path).map_err(|source| {
        let _ = std::fs::remove_file(&tmp);
        FlyError::Write {
            file: path.to_path_buf(),
            source,
        }
    })
}

/// The `emission.csv` text of a history.
pub fn emission_csv(history: &FlightHistory) -> String {
    let mut s = EMISSION_COLUMNS.join(",");
    s.push('\n');
    for r in &history.emission {
        let st = &r.state;
        let tr = &r.trim;
        let rates = st.angular_rate_rad_s.map(f64::to_degrees);
        let values = [
            st.t_s,
            st.position_m.x,
            st.position_m.y,
            st.position_m.z,
            st.velocity_m_s.x,
            st.velocity_m_s.y,
            st.velocity_m_s.z,
            tr.air_velocity_m_s.x,
            tr.air_velocity_m_s.y,
            tr.air_velocity_m_s.z,
            st.acceleration_m_s2.x,
            st.acceleration_m_s2.y,
            st.acceleration_m_s2.z,
            st.attitude.roll_rad.to_degrees(),
            st.attitude.pitch_rad.to_degrees(),
            st.attitude.heading_rad.to_degrees(),
            rates.x,
            rates.y,
            rates.z,
            tr.keys.alpha_tpp_deg,
            tr.keys.thrust_coefficient,
            tr.keys.advance_ratio,
            tr.inflow_ratio,
            tr.induced_inflow_ratio,
            tr.thrust_n.norm(),
            tr.power.induced_w,
            tr.power.profile_w,
            tr.power.parasite_w,
            tr.power.climb_w,
            tr.power.total_w(),
            tr.load_factor,
            tr.flight_path_angle_air_deg,
            tr.flight_path_angle_ground_deg,
            tr.sideslip_deg,
            tr.density_kg_m3,
            tr.airspeed_m_s,
            st.ground_speed_m_s(),
            r.distance_along_track_m,
            r.vrs_horizontal_speed_m_s,
            r.vrs_descent_speed_m_s,
        ];
        for v in values {
            // Shortest round-trip representation: the CSV reproduces the f64 exactly.
            let _ = write!(s, "{v},");
        }
        let _ = writeln!(s, "{:?}", tr.inflow_regime);
    }
    s
}

#[derive(Serialize)]
struct JsonOutput<'a> {
    procedure: &'a str,
    file: String,
    helicopter: &'a str,
    mass_kg: f64,
    emission_step_s: f64,
    duration_s: f64,
    flyable: bool,
    control_points: &'a [ControlPoint],
    violations: &'a FlyabilityReport,
    emission: &'a [EmissionRow],
    version: &'static str,
}

/// Runs the job (module documentation).
pub fn fly(
    procedure_file: &Path,
    out_dir: &Path,
    options: FlyOptions,
) -> Result<FlyOutcome, FlyError> {
    let procedure = Procedure::from_file(procedure_file)?;
    let history = simulate(&procedure)?;
    if !history.report.is_flyable() && !options.allow_unflyable {
        return Err(FlyError::Unflyable {
            name: procedure.name.clone(),
            listing: violation_listing(&history.report),
            report: Box::new(history.report.clone()),
        });
    }
    std::fs::create_dir_all(out_dir).map_err(|source| FlyError::Write {
        file: out_dir.to_path_buf(),
        source,
    })?;
    let mut files = Vec::new();
    // A failure part-way (a full disk while drawing a figure) removes what this run wrote,
    // so that no half set is left.
    let written = (|| {
        let csv_path = out_dir.join("emission.csv");
        write_atomically(&csv_path, emission_csv(&history).as_bytes())?;
        files.push(csv_path);
        if options.json {
            let json_path = out_dir.join("emission.json");
            let out = JsonOutput {
                procedure: &procedure.name,
                file: procedure.file.display().to_string(),
                helicopter: &procedure.helicopter.name,
                mass_kg: procedure.mass_kg,
                emission_step_s: procedure.emission_step_s,
                duration_s: history.trajectory.duration_s(),
                flyable: history.report.is_flyable(),
                control_points: &procedure.control_points,
                violations: &history.report,
                emission: &history.emission,
                version: env!("CARGO_PKG_VERSION"),
            };
            let text = serde_json::to_string_pretty(&out).map_err(|e| FlyError::Write {
                file: json_path.clone(),
                source: std::io::Error::other(e),
            })?;
            write_atomically(&json_path, text.as_bytes())?;
            files.push(json_path);
        }
        write_figures(&history, out_dir, &mut files)?;
        Ok(())
    })();
    if let Err(e) = written {
        for f in &files {
            let _ = std::fs::remove_file(f);
        }
        return Err(e);
    }
    // An emission.json of an earlier run with --json would be stale beside this run's set.
    if !options.json {
        let _ = std::fs::remove_file(out_dir.join("emission.json"));
    }
    let summary = summary(&history);
    Ok(FlyOutcome {
        history,
        summary,
        files,
    })
}

fn write_figures(
    history: &FlightHistory,
    out_dir: &Path,
    files: &mut Vec<PathBuf>,
) -> Result<(), FlyError> {
    let name = &history.procedure.name;
    let rows = &history.checked;
    let total = rows.last().map_or(0.0, |r| r.distance_along_track_m);
    let path: Vec<PathPoint> = rows
        .iter()
        .map(|r| PathPoint {
            distance_m: r.distance_along_track_m - total,
            z_m: r.state.position_m.z,
            speed_m_s: r.state.ground_speed_m_s(),
        })
        .collect();
    // Each control point at the distance of the horizontally nearest path point.
    let control: Vec<PathPoint> = history
        .procedure
        .control_points
        .iter()
        .map(|c| {
            let nearest = rows
                .iter()
                .min_by(|a, b| {
                    let d = |r: &EmissionRow| {
                        (r.state.position_m.x - c.x_m).hypot(r.state.position_m.y - c.y_m)
                    };
                    d(a).total_cmp(&d(b))
                })
                .map_or(0.0, |r| r.distance_along_track_m - total);
            PathPoint {
                distance_m: nearest,
                z_m: c.z_m,
                speed_m_s: c.v_m_s,
            }
        })
        .collect();
    let trajectory_path = out_dir.join("trajectory.png");
    figure_atomically(&trajectory_path, |p| {
        trajectory_figure(p, &format!("{name}: trajectory"), &path, &control)
    })?;
    files.push(trajectory_path);

    let keys: Vec<KeyPoint> = history
        .emission
        .iter()
        .map(|r| KeyPoint {
            t_s: r.state.t_s,
            alpha_tpp_deg: r.trim.keys.alpha_tpp_deg,
            thrust_coefficient: r.trim.keys.thrust_coefficient,
            advance_ratio: r.trim.keys.advance_ratio,
        })
        .collect();
    let keys_path = out_dir.join("emission_parameters.png");
    figure_atomically(&keys_path, |p| {
        emission_parameters_figure(p, &format!("{name}: noise-emission parameters"), &keys)
    })?;
    files.push(keys_path);

    let violating: std::collections::BTreeSet<usize> = history
        .report
        .violations
        .iter()
        .filter(|v| v.kind == crate::flight::flyability::ViolationKind::VortexRingState)
        .map(|v| v.instant)
        .collect();
    let vrs: Vec<VrsPoint> = rows
        .iter()
        .enumerate()
        .map(|(i, r)| VrsPoint {
            horizontal_m_s: r.vrs_horizontal_speed_m_s,
            descent_m_s: r.vrs_descent_speed_m_s,
            violating: violating.contains(&i),
        })
        .collect();
    let vrs_path = out_dir.join("vrs.png");
    let limits = history.report.limits;
    figure_atomically(&vrs_path, |p| {
        vrs_figure(
            p,
            &format!("{name}: vortex-ring-state check"),
            &vrs,
            limits.vrs_horizontal_speed_m_s,
            limits.vrs_descent_speed_m_s,
        )
    })?;
    files.push(vrs_path);
    Ok(())
}
