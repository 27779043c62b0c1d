//! Plausibility of a campaign's tracks and levels: the sanity rule applied when a campaign
//! is read, so that `ingest` and `validate` (and anything else that reads a campaign) see
//! the same flyovers.
//!
//! A campaign can be well formed (FORMAT.md) and still carry values no flight test
//! produces: a tracking glitch that moves the hub 1000 km between two rows, a height datum
//! error that puts it 50 m under the ground, a level of 1e30 dB. Accepted, such values
//! stretch the database's key ranges (and so hide later coverage warnings) or put
//! absurd spectra on the hemispheres. The rule, per file:
//!
//! **`track.csv`: the flyover is excluded** with the first failing row as the reason
//! ([`ExcludedFlight`]: file, line, column, value and limit). A failed tracking is a fault
//! of one flyover, and the campaign's other flyovers stand; the exclusion is printed by
//! `ingest` and `validate`, stored in the database (`hemiprint inspect` lists it with its
//! reason) and in `summary.json`'s skipped flyovers. A campaign whose every flyover is
//! excluded is refused ([`CampaignError::AllExcluded`]). The checks, with the limits of
//! [`TrackLimits`] (options of `ingest` and `validate`):
//!
//! - height: `z_m` at least [`DEFAULT_MIN_HEIGHT_M`] (−25 m) relative to the lowest
//!   microphone ground and at most [`DEFAULT_MAX_HEIGHT_M`] (10 km) above the highest;
//! - speed: the ground speed of the velocity columns at most [`DEFAULT_MAX_SPEED_M_S`]
//!   (150 m/s);
//! - position jumps: between consecutive rows the displacement must agree with the
//!   trapezoidal integral of the velocity columns, `|Δx − (v₀ + v₁) Δt / 2|`, within
//!   [`DEFAULT_MAX_JUMP_M`] (25 m) plus [`JUMP_RELATIVE_TOLERANCE`] of the integral;
//! - attitude: `|roll|` and `|pitch|` at most [`MAX_ROLL_PITCH_DEG`] (180°), `|heading|` at
//!   most [`MAX_HEADING_DEG`] (3600°).
//!
//! **Attitude glitches are repaired** ([`repair_attitude_glitches`]): a run of rows that the
//! attitude enters and leaves by rotations faster than [`MAX_ATTITUDE_RATE_DEG_S`], while the
//! rows on either side of it agree with each other, is replaced by the spherical linear
//! interpolation between those two rows, with a [`CampaignWarning::AttitudeGlitch`] naming
//! the file, the lines and the rate. Such a run cannot be flown (the independent campaign of
//! `shared/data` writes 1.4 s of two pitch-ups' recoveries turned 180° about a body axis and
//! back); taken as written it puts the samples of those seconds on the wrong side of the
//! hemispheres and gives roll and pitch rates of 1800°/s to every rate-driven effect and
//! diagnosis variable. A glitch longer than [`MAX_ATTITUDE_GLITCH_S`], or one the track does
//! not leave, excludes the flyover.
//!
//! **`levels.csv`: the campaign is refused** ([`CampaignError::Implausible`],
//! [`CampaignError::ConflictingRow`]): a level is the measured quantity itself, and a file
//! holding impossible values or two different spectra for one frame is inconsistent as a
//! whole (an export error, a missing-value code such as −99, a unit mix-up); no choice
//! among its rows would be right. Fix the file, or leave the flyover out with `--exclude`.
//!
//! - a band level must lie in [`LEVEL_MIN_DB`]..=[`LEVEL_MAX_DB`] (−20..=160 dB); the
//!   format's only missing-value marker is the empty field;
//! - two rows with the same `t_s` and `mic`: identical ones are a harmless duplicate (a
//!   concatenated export), dropped with a [`CampaignWarning::DuplicateRow`]; different
//!   ones are refused.
//!
//! The level checks are made by [`crate::campaign::parse_levels`], the track checks by
//! [`screen_track`] after [`crate::campaign::parse_track`].
//!
//! ```
//! use hemiprint::campaign::{TrackLimits, screen_track};
//! use hemiprint::domain::TrackSample;
//! use std::path::Path;
//! let row = |t_s: f64, x_m: f64| TrackSample { t_s, position_m: [x_m, 0.0, 100.0],
//!     velocity_m_s: [40.0, 0.0, 0.0], roll_deg: 0.0, pitch_deg: 2.0, heading_deg: 90.0,
//!     rotor_speed_rad_s: None };
//! let limits = TrackLimits::default();
//! let path = Path::new("flights/F001/track.csv");
//! assert!(screen_track("F001", &[row(0.0, 0.0), row(0.1, 4.0)], path, (0.0, 0.0), &limits).is_none());
//! // A 1000 km jump between two rows 0.1 s apart excludes the flyover, naming the row.
//! let why = screen_track("F001", &[row(0.0, 0.0), row(0.1, 1e6)], path, (0.0, 0.0), &limits).unwrap();
//! assert_eq!(why.at.line, Some(3));
//! ```

use super::error::{CampaignError, CampaignWarning, Location};
use crate::domain::TrackSample;
use crate::geometry::frames::Attitude;
use nalgebra::UnitQuaternion;
use std::fmt;
use std::path::Path;

/// Lowest plausible one-third-octave band level, dB re 20 µPa. A measurement microphone's
/// self-noise is about 15-20 dB(A) over the audio band, so its one-third-octave bands sit
/// near 0-10 dB at best; a level 20 dB below 0 dB re 20 µPa is not a measurement but a
/// code (−99, −999 for "missing") or a unit error.
pub const LEVEL_MIN_DB: f64 = -20.0;

/// Highest plausible one-third-octave band level, dB re 20 µPa. A helicopter's loudest
/// band at a ground microphone is about 100-110 dB (EC135 at 30 m); 160 dB is the level of
/// a jet engine's exhaust at a few metres and beyond what field microphones are ranged for.
pub const LEVEL_MAX_DB: f64 = 160.0;

/// Default of [`TrackLimits::min_height_m`]: the lowest hub height relative to the lowest
/// microphone ground, m. A hub is never below the ground; an uncorrected GNSS height is off
/// by up to about 15 m (95 %), and a writer may continue a descent's track past its
/// touchdown point (the independent campaign of `shared/data` reaches −18.5 m); deeper is
/// a datum error (geoid and ellipsoid heights differ by up to 100 m).
pub const DEFAULT_MIN_HEIGHT_M: f64 = -25.0;

/// Default of [`TrackLimits::max_height_m`]: the highest hub height above the highest
/// microphone ground, m. Far above any noise-certification or flight-test height (under
/// 1 km) and above helicopters' service ceilings (about 6 km): a height beyond it is a
/// unit (feet for metres twice over) or datum error.
pub const DEFAULT_MAX_HEIGHT_M: f64 = 10_000.0;

/// Default of [`TrackLimits::max_speed_m_s`]: the highest ground speed, m/s. The fastest
/// rotorcraft flown (Eurocopter X3, 255 kt; Sikorsky X2, 250 kt) reached about 130 m/s;
/// 20 m/s more allows a strong tailwind.
pub const DEFAULT_MAX_SPEED_M_S: f64 = 150.0;

/// Default of [`TrackLimits::max_jump_m`]: the tolerated mismatch between a step's
/// displacement and the integral of its velocity columns, m. Measured tracks (GNSS
/// position and velocity filtered separately) disagree by about 2 m per 0.1 s step (the
/// independent campaigns of `shared/data`); a tracking glitch or a concatenated track
/// jumps by far more.
pub const DEFAULT_MAX_JUMP_M: f64 = 25.0;

/// The share of a step's integrated displacement added to [`TrackLimits::max_jump_m`], so
/// that sparse tracks (one row every few seconds) whose velocity changes within a step are
/// not taken for jumps: the trapezoid's error stays under a tenth of the step for any
/// manoeuvre a helicopter flies.
pub const JUMP_RELATIVE_TOLERANCE: f64 = 0.1;

/// Largest `|roll|` and `|pitch|`, degrees. Every attitude is written within ±180°
/// (writers put pitch-ups past 90° as pitch beyond ±90° with the roll near 180°, as the
/// independent campaign of `shared/data` does); beyond it an angle is a unit error.
pub const MAX_ROLL_PITCH_DEG: f64 = 180.0;

/// Largest `|heading|`, degrees: ten turns. A recorder that unwraps the heading writes
/// more than 360° after a turn, but a flyover over an array lasts a few minutes, a turn at
/// the standard rate two.
pub const MAX_HEADING_DEG: f64 = 3600.0;

/// Fastest plausible change of attitude between two track rows, deg/s: the angle of the
/// rotation from one row's attitude to the next (independent of how the Euler angles are
/// written) over their time step. A helicopter's body rates stay far below it (an
/// aerobatic roll is flown at the order of 100 deg/s); a step beyond it is an attitude
/// glitch (an Euler-angle wrap written at the wrong place, a tracking reset).
pub const MAX_ATTITUDE_RATE_DEG_S: f64 = 360.0;

/// Longest attitude glitch that is repaired, s ([`repair_attitude_glitches`]); a longer
/// one excludes the flyover.
pub const MAX_ATTITUDE_GLITCH_S: f64 = 3.0;

/// The limits of the track checks (module documentation); options of `ingest` and
/// `validate`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct TrackLimits {
    /// Lowest `z_m` relative to the lowest microphone ground, m (negative: below it).
    pub min_height_m: f64,
    /// Highest `z_m` above the highest microphone ground, m.
    pub max_height_m: f64,
    /// Highest ground speed of the velocity columns, m/s.
    pub max_speed_m_s: f64,
    /// Tolerated mismatch between a step's displacement and its integrated velocity, m.
    pub max_jump_m: f64,
}

impl Default for TrackLimits {
    fn default() -> Self {
        TrackLimits {
            min_height_m: DEFAULT_MIN_HEIGHT_M,
            max_height_m: DEFAULT_MAX_HEIGHT_M,
            max_speed_m_s: DEFAULT_MAX_SPEED_M_S,
            max_jump_m: DEFAULT_MAX_JUMP_M,
        }
    }
}

impl TrackLimits {
    /// The first limit that is not usable (non-finite, a ceiling at or below the floor, a
    /// speed or jump tolerance not > 0), as a sentence.
    pub fn check(&self) -> Result<(), String> {
        let finite = [
            self.min_height_m,
            self.max_height_m,
            self.max_speed_m_s,
            self.max_jump_m,
        ]
        .iter()
        .all(|v| v.is_finite());
        if !finite {
            return Err(format!("track limits {self:?}: expected finite numbers"));
        }
        if self.max_height_m <= self.min_height_m {
            return Err(format!(
                "track height limits {} .. {} m: expected the highest above the lowest",
                self.min_height_m, self.max_height_m
            ));
        }
        if self.max_speed_m_s <= 0.0 || self.max_jump_m <= 0.0 {
            return Err(format!(
                "track speed limit {} m/s and jump tolerance {} m: expected both > 0",
                self.max_speed_m_s, self.max_jump_m
            ));
        }
        Ok(())
    }
}

/// A flyover left out because its track failed a check: where, the value and the limit.
#[derive(Debug, Clone, PartialEq)]
pub struct ExcludedFlight {
    /// Flyover id.
    pub id: String,
    /// The `track.csv` row and column.
    pub at: Location,
    /// The offending value, with its unit.
    pub value: String,
    /// The limit it breaks.
    pub expected: String,
}

impl ExcludedFlight {
    /// The reason, without the flyover id: `FILE:LINE:COLUMN [KEY]: VALUE: expected LIMIT`.
    pub fn reason(&self) -> String {
        format!("{}: {}: expected {}", self.at, self.value, self.expected)
    }
}

impl fmt::Display for ExcludedFlight {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "flyover {} excluded by the track checks: {}",
            self.id,
            self.reason()
        )
    }
}

/// Column numbers of `track.csv` (FORMAT.md), 1-based, for messages.
const COLUMN_Z: (usize, &str) = (4, "z_m");
const COLUMN_X: (usize, &str) = (2, "x_m");
const COLUMN_VX: (usize, &str) = (5, "vx_m_s");
const COLUMN_ROLL: (usize, &str) = (8, "roll_deg");
const COLUMN_PITCH: (usize, &str) = (9, "pitch_deg");
const COLUMN_HEADING: (usize, &str) = (10, "heading_deg");

/// The first row of `track` (read from `path`, rows on lines 2, 3, ...) that fails a track
/// check, as the reason to exclude flyover `id`; `None` when the track is plausible.
/// `ground_z_m` is the lowest and highest microphone ground elevation.
pub fn screen_track(
    id: &str,
    track: &[TrackSample],
    path: &Path,
    ground_z_m: (f64, f64),
    limits: &TrackLimits,
) -> Option<ExcludedFlight> {
    screen_track_at(id, track, &[], path, ground_z_m, limits)
}

/// As [`screen_track`], with the file line of each row (`lines[i]` for row `i`, as
/// [`crate::campaign::parse_track_with_lines`] returns them: a blank line shifts them);
/// rows beyond `lines` are taken to be on line `i + 2`.
pub fn screen_track_at(
    id: &str,
    track: &[TrackSample],
    lines: &[usize],
    path: &Path,
    ground_z_m: (f64, f64),
    limits: &TrackLimits,
) -> Option<ExcludedFlight> {
    let fail = |row: usize, (column, name): (usize, &str), value: String, expected: String| {
        Some(ExcludedFlight {
            id: id.to_string(),
            at: Location::cell(
                path,
                lines.get(row).copied().unwrap_or(row + 2),
                column,
                name,
            ),
            value,
            expected,
        })
    };
    let floor = ground_z_m.0 + limits.min_height_m;
    let ceiling = ground_z_m.1 + limits.max_height_m;
    for (row, s) in track.iter().enumerate() {
        let z = s.position_m[2];
        if z < floor || z > ceiling {
            return fail(
                row,
                COLUMN_Z,
                format!("height {z} m"),
                format!(
                    "a hub height within {floor} .. {ceiling} m ({} m below the lowest and {} m above the highest microphone ground)",
                    -limits.min_height_m, limits.max_height_m
                ),
            );
        }
        let speed = s.velocity().norm();
        if speed > limits.max_speed_m_s {
            return fail(
                row,
                COLUMN_VX,
                format!("ground speed {speed:.1} m/s"),
                format!(
                    "at most {} m/s (the fastest rotorcraft flown, with a tailwind)",
                    limits.max_speed_m_s
                ),
            );
        }
        for (angle, column, limit) in [
            (s.roll_deg, COLUMN_ROLL, MAX_ROLL_PITCH_DEG),
            (s.pitch_deg, COLUMN_PITCH, MAX_ROLL_PITCH_DEG),
            (s.heading_deg, COLUMN_HEADING, MAX_HEADING_DEG),
        ] {
            if angle.abs() > limit {
                return fail(
                    row,
                    column,
                    format!("angle {angle} deg"),
                    format!("an angle within ±{limit} deg"),
                );
            }
        }
        if row > 0 {
            let p = &track[row - 1];
            let dt = s.t_s - p.t_s;
            let moved = s.position() - p.position();
            let integrated = (s.velocity() + p.velocity()) * (0.5 * dt);
            let mismatch = (moved - integrated).norm();
            let tolerance = limits.max_jump_m + JUMP_RELATIVE_TOLERANCE * integrated.norm();
            if mismatch > tolerance {
                return fail(
                    row,
                    COLUMN_X,
                    format!(
                        "a move of {:.1} m in {dt} s where the velocity columns give {:.1} m ({mismatch:.1} m apart)",
                        moved.norm(),
                        integrated.norm()
                    ),
                    format!(
                        "a position within {tolerance:.1} m of the integrated velocity (a jump tolerance of {} m)",
                        limits.max_jump_m
                    ),
                );
            }
        }
    }
    None
}

/// The angle of the rotation between two attitudes, deg (the geodesic distance on SO(3):
/// `acos((tr(C_a C_bᵀ) − 1) / 2)`).
pub fn attitude_change_deg(a: &TrackSample, b: &TrackSample) -> f64 {
    let c = a.attitude().ned_to_body() * b.attitude().ned_to_body().transpose();
    ((c.trace() - 1.0) / 2.0)
        .clamp(-1.0, 1.0)
        .acos()
        .to_degrees()
}

/// The rate of the attitude change from row `a` to row `b`, deg/s.
fn attitude_rate_deg_s(a: &TrackSample, b: &TrackSample) -> f64 {
    attitude_change_deg(a, b) / (b.t_s - a.t_s).max(f64::MIN_POSITIVE)
}

/// Repairs the attitude glitches of `track` in place (module documentation): each run of
/// rows entered by a step faster than [`MAX_ATTITUDE_RATE_DEG_S`] and left by the first
/// later step as fast that returns to an attitude within that rate of the row before the
/// run is replaced by
/// the spherical linear interpolation (in time) between those two rows; one warning per
/// run goes to `warnings`. Returns the reason to exclude flyover `id` when a run lasts
/// longer than [`MAX_ATTITUDE_GLITCH_S`] or the track ends inside it. `lines` as in
/// [`screen_track_at`].
pub fn repair_attitude_glitches(
    id: &str,
    track: &mut [TrackSample],
    lines: &[usize],
    path: &Path,
    warnings: &mut Vec<CampaignWarning>,
) -> Option<ExcludedFlight> {
    let line = |row: usize| lines.get(row).copied().unwrap_or(row + 2);
    let mut row = 1;
    while row < track.len() {
        let before = row - 1;
        let rate = attitude_rate_deg_s(&track[before], &track[row]);
        if rate <= MAX_ATTITUDE_RATE_DEG_S || !rate.is_finite() {
            row += 1;
            continue;
        }
        let t0 = track[before].t_s;
        let change_deg = attitude_change_deg(&track[before], &track[row]);
        let end = (row + 1..track.len())
            .take_while(|&b| track[b].t_s - t0 <= MAX_ATTITUDE_GLITCH_S)
            .find(|&b| {
                attitude_rate_deg_s(&track[b - 1], &track[b]) > MAX_ATTITUDE_RATE_DEG_S
                    && attitude_rate_deg_s(&track[before], &track[b]) <= MAX_ATTITUDE_RATE_DEG_S
            });
        let Some(after) = end else {
            return Some(ExcludedFlight {
                id: id.to_string(),
                at: Location::cell(path, line(row), COLUMN_ROLL.0, COLUMN_ROLL.1),
                value: format!(
                    "an attitude change of {change_deg:.1} deg in {} s ({rate:.0} deg/s) not undone within {MAX_ATTITUDE_GLITCH_S} s",
                    track[row].t_s - t0
                ),
                expected: format!(
                    "attitude changes of at most {MAX_ATTITUDE_RATE_DEG_S} deg/s between rows"
                ),
            });
        };
        let (a, b) = (track[before], track[after]);
        let qa = UnitQuaternion::from_matrix(&a.attitude().ned_to_body());
        let qb = UnitQuaternion::from_matrix(&b.attitude().ned_to_body());
        let span = b.t_s - a.t_s;
        for s in &mut track[row..after] {
            let f = (s.t_s - a.t_s) / span;
            let q = qa
                .try_slerp(&qb, f, 1e-9)
                .unwrap_or(if f < 0.5 { qa } else { qb });
            let attitude = Attitude::from_ned_to_body(q.to_rotation_matrix().matrix());
            s.roll_deg = attitude.roll_rad.to_degrees();
            s.pitch_deg = attitude.pitch_rad.to_degrees();
            // Keep the heading on the branch of the rows around it (a recorder may unwrap
            // it beyond 360°).
            let h = attitude.heading_rad.to_degrees();
            s.heading_deg = a.heading_deg + (h - a.heading_deg + 180.0).rem_euclid(360.0) - 180.0;
        }
        warnings.push(CampaignWarning::AttitudeGlitch {
            at: Location::cell(path, line(row), COLUMN_ROLL.0, COLUMN_ROLL.1),
            last_line: line(after - 1),
            change_deg,
            rate_deg_s: rate,
            from_line: line(before),
            to_line: line(after),
        });
        row = after + 1;
    }
    None
}

/// The error for a campaign whose every flyover was excluded (`excluded` not empty).
pub(crate) fn all_excluded(flights_dir: &Path, excluded: &[ExcludedFlight]) -> CampaignError {
    CampaignError::AllExcluded {
        at: Location::file(flights_dir),
        count: excluded.len(),
        first: excluded.first().map(|e| e.to_string()).unwrap_or_default(),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn row(t_s: f64, x_m: f64) -> TrackSample {
        TrackSample {
            t_s,
            position_m: [x_m, 0.0, 100.0],
            velocity_m_s: [40.0, 0.0, 0.0],
            roll_deg: 0.0,
            pitch_deg: 0.0,
            heading_deg: 90.0,
            rotor_speed_rad_s: None,
        }
    }

    #[test]
    fn default_limits_are_usable_and_bad_ones_are_named() {
        assert!(TrackLimits::default().check().is_ok());
        let bad = TrackLimits {
            max_speed_m_s: f64::NAN,
            ..TrackLimits::default()
        };
        assert!(bad.check().is_err());
        let bad = TrackLimits {
            max_height_m: -30.0,
            ..TrackLimits::default()
        };
        assert!(
            bad.check()
                .unwrap_err()
                .contains("highest above the lowest")
        );
    }

    #[test]
    fn a_sparse_accelerating_track_is_not_a_jump() {
        // 5 s steps, accelerating at 2 m/s² from 20 m/s: the trapezoid is exact for a
        // constant acceleration, so only the velocity columns' rounding could differ.
        let track: Vec<TrackSample> = (0..6)
            .map(|i| {
                let t = 5.0 * i as f64;
                let mut s = row(t, 20.0 * t + t * t);
                s.velocity_m_s[0] = 20.0 + 2.0 * t;
                s
            })
            .collect();
        let p = Path::new("track.csv");
        assert!(screen_track("F", &track, p, (0.0, 0.0), &TrackLimits::default()).is_none());
    }

    /// A level track at 10 Hz whose pitch follows `pitch(t)`, the roll `roll(t)`.
    fn attitude_track(n: usize, attitude: impl Fn(f64) -> (f64, f64)) -> Vec<TrackSample> {
        (0..n)
            .map(|i| {
                let t = 0.1 * i as f64;
                let mut s = row(t, 40.0 * t);
                (s.roll_deg, s.pitch_deg) = attitude(t);
                s
            })
            .collect()
    }

    #[test]
    fn a_run_turned_half_a_turn_and_back_is_interpolated_with_a_warning() {
        // Pitch falls from 0 to -20 deg over 2 s; between 0.95 and 1.45 s the rows are
        // written as roll 180 deg and pitch -180 - theta: the attitude turned half a turn
        // (nose backwards), as the independent campaign's pitch-ups write their recoveries.
        let truth = |t: f64| -10.0 * t;
        let mut track = attitude_track(21, |t| {
            if (0.95..1.45).contains(&t) {
                (180.0, -180.0 - truth(t))
            } else {
                (0.0, truth(t))
            }
        });
        let mut warnings = Vec::new();
        let p = Path::new("track.csv");
        assert!(repair_attitude_glitches("F", &mut track, &[], p, &mut warnings).is_none());
        assert_eq!(warnings.len(), 1);
        let CampaignWarning::AttitudeGlitch {
            at,
            last_line,
            from_line,
            to_line,
            rate_deg_s,
            ..
        } = &warnings[0]
        else {
            panic!("{:?}", warnings[0]);
        };
        // Rows 10..=14 (t = 1.0 .. 1.4 s) are on lines 12..=16.
        assert_eq!(
            (at.line, *last_line, *from_line, *to_line),
            (Some(12), 16, 11, 17)
        );
        assert!(*rate_deg_s > 1000.0, "{rate_deg_s}");
        // The slerp between two attitudes that differ in pitch only is linear in pitch.
        for s in &track {
            assert!(s.roll_deg.abs() < 1e-9, "{s:?}");
            assert!((s.pitch_deg - truth(s.t_s)).abs() < 1e-9, "{s:?}");
            assert!((s.heading_deg - 90.0).abs() < 1e-9, "{s:?}");
        }
        assert!(
            warnings[0].to_string().contains("lines 12..=16"),
            "{}",
            warnings[0]
        );
    }

    #[test]
    fn a_fast_but_flyable_roll_is_left_alone_and_a_flip_not_undone_excludes() {
        // A roll at 120 deg/s, faster than most helicopters fly, is not a glitch.
        let flown = attitude_track(21, |t| (120.0 * t - 120.0, 0.0));
        let mut track = flown.clone();
        let mut warnings = Vec::new();
        let p = Path::new("track.csv");
        assert!(repair_attitude_glitches("F", &mut track, &[], p, &mut warnings).is_none());
        assert!(warnings.is_empty());
        assert_eq!(track, flown);
        // Written upside down from 1 s on and never back: the flyover is excluded there.
        let mut track = attitude_track(41, |t| if t > 0.95 { (180.0, 0.0) } else { (0.0, 0.0) });
        let why = repair_attitude_glitches("F", &mut track, &[], p, &mut warnings).unwrap();
        assert_eq!(why.at.line, Some(12));
        assert!(why.value.contains("180.0 deg"), "{}", why.value);
        // The rotation angle does not depend on how the Euler angles write it.
        let a = row(0.0, 0.0);
        let mut b = a;
        (b.roll_deg, b.pitch_deg, b.heading_deg) = (180.0, 180.0, 270.0);
        assert!(attitude_change_deg(&a, &b) < 1e-6);
    }
}
