//! A known level change injected into a campaign's measurements: how well the diagnosis
//! finds an effect of a given size and kind on *this* campaign, with its own database
//! support, scatter and coverage (`hemiprint inject`, docs/validation.md "The diagnosis's
//! power on your campaign").
//!
//! An injection is synthetic, not a physical model: a level change of a stated shape
//!
//! `ΔL(f, m, t) = s · z(f, m, t) · g(f, m, t)`  (dB, every band alike),
//!
//! with `s` the size in dB, `z` a **driver** standardised over the campaign (mean 0,
//! standard deviation 1) and `g` a **shape** (1, or a weight on low-elevation paths). It is
//! added to every measured band level above the campaign's background; levels at or below
//! it (no data) are left alone. Drivers:
//!
//! - a flight-level quantity the files record, one value per flyover: `temperature`,
//!   `humidity`, `pressure`, `lapse-rate`, `mass`, `wind-speed`, `density-altitude`
//!   (standardised over the flyovers, each counted once) — a per-flyover change of the
//!   source or of the propagation through something the campaign states;
//! - `microphone`: a standard normal deviate per microphone from `seed` (a calibration or a
//!   local ground error);
//! - `ground-flight`: a standard normal deviate per flyover from `seed` at the microphones
//!   of the campaign's most populated ground label, none at the others (the ground's state
//!   under them changing between flights: moisture, cover, frost);
//! - per-frame quantities of the path, standardised over every measured row:
//!   `wind-along-path` (the wind at mid-path height along the unit vector from the hub to
//!   the microphone, as the diagnosis's variable of that name), and `pitch-lag` (the body
//!   pitch minus its first-order history with a 2 s time constant: a change through the
//!   manoeuvre's history).
//!
//! Shapes: `all` (`g = 1`) and `low-elevation` (`g = max(0, 1 − β / 25°)`, `β` the elevation
//! of the hub above the microphone at the emission time: a propagation change that acts on
//! grazing paths only).
//!
//! The geometry of a row is that of its emission time, the root of `t = t_e + r(t_e) / c`
//! (straight rays, `c` the speed of sound at the ground; [`emission_time_s`] on the hub's
//! track as a cubic Hermite path, the solver ingest uses for the same frames).
//!
//! The size in SEL that results is measured, not assumed: [`InjectionReport`] gives the rms
//! over (flyover, microphone) pairs of the A-weighted SEL change (bands above the
//! background), the figure to compare with the diagnosis's explained rms.

use super::attribution::SplitMix64;
use super::frames::{bracket, sel_of_frames_db};
use crate::acoustics::levels::{db_from_energy, energy_from_db};
use crate::acoustics::weighting::band_a_weighting_db;
use crate::campaign::{Campaign, Flight};
use crate::constants::density_altitude_m;
use crate::domain::track::TrackSample;
use crate::geometry::{SampledPath, SourcePath, emission_time_s, reception_time_s};
use serde::Serialize;
use std::fmt;
use std::str::FromStr;

/// Time constant of the first-order pitch history of the `pitch-lag` driver, s.
pub const PITCH_HISTORY_S: f64 = 2.0;

/// Elevation at which the `low-elevation` shape falls to zero, degrees.
pub const LOW_ELEVATION_DEG: f64 = 25.0;

/// What drives an injected level change.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Driver {
    /// Air temperature at the ground, per flyover.
    Temperature,
    /// Relative humidity, per flyover.
    Humidity,
    /// Static pressure at the ground, per flyover.
    Pressure,
    /// Temperature lapse rate, per flyover.
    LapseRate,
    /// Mass, per flyover.
    Mass,
    /// Wind speed at the reference height, per flyover.
    WindSpeed,
    /// Density altitude of the ground atmosphere, per flyover.
    DensityAltitude,
    /// A seeded standard normal deviate per microphone.
    Microphone,
    /// The wind along the path, per frame.
    WindAlongPath,
    /// The body pitch minus its first-order history, per frame.
    PitchLag,
    /// A seeded standard normal deviate per flyover at the microphones of the campaign's
    /// most populated ground label, 0 at the others.
    GroundFlight,
}

impl Driver {
    /// Every driver, in the order of the documentation.
    pub const ALL: [Driver; 11] = [
        Driver::Temperature,
        Driver::Humidity,
        Driver::Pressure,
        Driver::LapseRate,
        Driver::Mass,
        Driver::WindSpeed,
        Driver::DensityAltitude,
        Driver::Microphone,
        Driver::WindAlongPath,
        Driver::PitchLag,
        Driver::GroundFlight,
    ];

    /// The name written on the command line.
    pub fn name(self) -> &'static str {
        match self {
            Driver::Temperature => "temperature",
            Driver::Humidity => "humidity",
            Driver::Pressure => "pressure",
            Driver::LapseRate => "lapse-rate",
            Driver::Mass => "mass",
            Driver::WindSpeed => "wind-speed",
            Driver::DensityAltitude => "density-altitude",
            Driver::Microphone => "microphone",
            Driver::WindAlongPath => "wind-along-path",
            Driver::PitchLag => "pitch-lag",
            Driver::GroundFlight => "ground-flight",
        }
    }

    /// The flight-level value of a flight-level driver (`None` for the others).
    fn flight_value(self, flight: &Flight) -> Option<f64> {
        let a = &flight.atmosphere;
        Some(match self {
            Driver::Temperature => a.temperature_c,
            Driver::Humidity => a.relative_humidity_pct,
            Driver::Pressure => a.pressure_kpa,
            Driver::LapseRate => a.temperature_lapse_k_per_m,
            Driver::Mass => flight.mass_kg,
            Driver::WindSpeed => flight.wind.speed_m_s,
            Driver::DensityAltitude => density_altitude_m(a.density_kg_m3()),
            Driver::Microphone
            | Driver::WindAlongPath
            | Driver::PitchLag
            | Driver::GroundFlight => return None,
        })
    }
}

/// Where the change acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum Shape {
    /// On every path.
    All,
    /// On low-elevation paths: `max(0, 1 − β / 25°)`.
    LowElevation,
}

impl Shape {
    fn name(self) -> &'static str {
        match self {
            Shape::All => "all",
            Shape::LowElevation => "low-elevation",
        }
    }

    /// The weight `g` of a path of elevation `elevation_deg`.
    pub fn weight(self, elevation_deg: f64) -> f64 {
        match self {
            Shape::All => 1.0,
            Shape::LowElevation => (1.0 - elevation_deg / LOW_ELEVATION_DEG).clamp(0.0, 1.0),
        }
    }
}

/// One injection: `DRIVER=SIZE_DB[@SHAPE]`, e.g. `temperature=0.6`,
/// `lapse-rate=0.8@low-elevation`, `microphone=0.5`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Injection {
    /// The driver `z`.
    pub driver: Driver,
    /// `s`, dB per standard deviation of the driver.
    pub size_db: f64,
    /// The shape `g`.
    pub shape: Shape,
    /// Seed of the `microphone` driver's deviates.
    pub seed: u64,
}

impl fmt::Display for Injection {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(f, "{}={}", self.driver.name(), self.size_db)?;
        if self.shape != Shape::All {
            write!(f, "@{}", self.shape.name())?;
        }
        Ok(())
    }
}

impl FromStr for Injection {
    type Err = InjectionError;

    fn from_str(text: &str) -> Result<Injection, InjectionError> {
        let bad = |expected: String| InjectionError::Spec {
            value: text.to_string(),
            expected,
        };
        let (driver, rest) = text
            .split_once('=')
            .ok_or_else(|| bad("DRIVER=SIZE_DB[@SHAPE], e.g. temperature=0.6".into()))?;
        let driver = Driver::ALL
            .into_iter()
            .find(|d| d.name() == driver.trim())
            .ok_or_else(|| {
                bad(format!(
                    "a driver: {}",
                    Driver::ALL.map(Driver::name).join(", ")
                ))
            })?;
        let (size, shape) = match rest.split_once('@') {
            Some((s, shape)) => (s, Some(shape.trim())),
            None => (rest, None),
        };
        let size_db: f64 = size
            .trim()
            .parse()
            .ok()
            .filter(|s: &f64| s.is_finite() && s.abs() <= 20.0)
            .ok_or_else(|| bad("a size in dB, finite, at most 20 in magnitude".into()))?;
        let shape = match shape {
            None | Some("all") => Shape::All,
            Some("low-elevation") => Shape::LowElevation,
            Some(_) => return Err(bad("a shape: all, low-elevation".into())),
        };
        Ok(Injection {
            driver,
            size_db,
            shape,
            seed: 1,
        })
    }
}

/// Why an injection cannot be made.
#[derive(Debug, thiserror::Error)]
pub enum InjectionError {
    /// The injection text does not parse.
    #[error("injection `{value}`: expected {expected}")]
    Spec {
        /// The text given.
        value: String,
        /// What was expected.
        expected: String,
    },
    /// The driver does not vary over the campaign.
    #[error(
        "the campaign's {driver} does not vary (standard deviation {sd:.1e}): an injection driven by it would be a constant offset, which no diagnosis can order"
    )]
    Constant {
        /// The driver's name.
        driver: &'static str,
        /// Its standard deviation over the campaign.
        sd: f64,
    },
    /// Nothing above the background to change.
    #[error("the campaign has no measured level above its background {background_db} dB")]
    NoData {
        /// The campaign's background, dB.
        background_db: f64,
    },
}

/// What an injection did.
#[derive(Debug, Clone, PartialEq, Serialize)]
pub struct InjectionReport {
    /// The injection, as given.
    pub injection: String,
    /// Mean of the driver before standardisation, in its own units.
    pub driver_mean: f64,
    /// Its standard deviation (the `1` of `z`).
    pub driver_sd: f64,
    /// Band levels changed.
    pub levels_changed: usize,
    /// (Flyover, microphone) pairs with an SEL before and after.
    pub pairs: usize,
    /// RMS over the pairs of the A-weighted SEL change, dB.
    pub sel_shift_rms_db: f64,
    /// Mean of the same, dB.
    pub sel_shift_mean_db: f64,
    /// Largest absolute SEL change, dB.
    pub sel_shift_max_db: f64,
}

/// The campaign with `injection` added to its measured levels, and what it did.
pub fn inject(
    campaign: &Campaign,
    injection: &Injection,
) -> Result<(Campaign, InjectionReport), InjectionError> {
    // Each row's geometry once: the shape and the per-frame drivers both read it.
    let geometry: Vec<Vec<RowGeometry>> = campaign
        .flights
        .iter()
        .map(|f| flight_geometry(campaign, f))
        .collect();
    let raw: Vec<Vec<f64>> = campaign
        .flights
        .iter()
        .zip(&geometry)
        .enumerate()
        .map(|(i, (f, g))| raw_driver(campaign, i, f, g, injection))
        .collect();
    let (mean, sd) = driver_moments(campaign, injection.driver, &raw);
    // A spread at rounding level (a pressure written once for every flyover) is none.
    if sd.is_nan() || sd <= 1e-9 * mean.abs().max(1.0) {
        return Err(InjectionError::Constant {
            driver: injection.driver.name(),
            sd,
        });
    }
    let weights = band_a_weighting_db(&campaign.bands);
    let background = campaign.background_db;
    let mut out = campaign.clone();
    let mut changed = 0usize;
    let mut shifts = Vec::new();
    for (f, flight) in out.flights.iter_mut().enumerate() {
        let before = sel_per_microphone(campaign, &flight.levels, &weights);
        let nb = flight.levels.band_count;
        for (row, (&value, g)) in raw[f].iter().zip(&geometry[f]).enumerate() {
            let z = (value - mean) / sd;
            let delta = injection.size_db * z * injection.shape.weight(g.elevation_deg);
            if !delta.is_finite() || delta == 0.0 {
                continue;
            }
            for v in &mut flight.levels.values[row * nb..(row + 1) * nb] {
                if v.is_finite() && f64::from(*v) > background {
                    *v = (f64::from(*v) + delta) as f32;
                    changed += 1;
                }
            }
        }
        let after = sel_per_microphone(campaign, &flight.levels, &weights);
        shifts.extend(
            before
                .iter()
                .zip(&after)
                .filter(|(b, a)| b.is_finite() && a.is_finite())
                .map(|(b, a)| a - b),
        );
    }
    if shifts.is_empty() {
        return Err(InjectionError::NoData {
            background_db: background,
        });
    }
    let n = shifts.len() as f64;
    let report = InjectionReport {
        injection: injection.to_string(),
        driver_mean: mean,
        driver_sd: sd,
        levels_changed: changed,
        pairs: shifts.len(),
        sel_shift_rms_db: (shifts.iter().map(|s| s * s).sum::<f64>() / n).sqrt(),
        sel_shift_mean_db: shifts.iter().sum::<f64>() / n,
        sel_shift_max_db: shifts.iter().fold(0.0, |m: f64, s| m.max(s.abs())),
    };
    Ok((out, report))
}

/// Mean and standard deviation of the driver: over the flyovers (each once) for a
/// flight-level driver, over every row for a per-frame one, 0 and 1 for the microphone's
/// (already standard) deviates.
fn driver_moments(campaign: &Campaign, driver: Driver, raw: &[Vec<f64>]) -> (f64, f64) {
    let values: Vec<f64> = match driver {
        Driver::Microphone | Driver::GroundFlight => return (0.0, 1.0),
        Driver::WindAlongPath | Driver::PitchLag => raw
            .iter()
            .flatten()
            .copied()
            .filter(|v| v.is_finite())
            .collect(),
        _ => campaign
            .flights
            .iter()
            .filter_map(|f| driver.flight_value(f))
            .filter(|v| v.is_finite())
            .collect(),
    };
    if values.is_empty() {
        return (f64::NAN, f64::NAN);
    }
    let n = values.len() as f64;
    let mean = values.iter().sum::<f64>() / n;
    let var = values.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n;
    (mean, var.sqrt())
}

/// The driver's raw value at every row of `flight` (the campaign's flight `index`)'s levels
/// (`geometry`: the rows').
fn raw_driver(
    campaign: &Campaign,
    index: usize,
    flight: &Flight,
    geometry: &[RowGeometry],
    injection: &Injection,
) -> Vec<f64> {
    match injection.driver {
        Driver::Microphone => {
            let deviates: Vec<f64> = (0..campaign.microphones.len())
                .map(|m| standard_normal(injection.seed, m as u64))
                .collect();
            flight
                .levels
                .mic
                .iter()
                .map(|&m| deviates.get(m as usize).copied().unwrap_or(f64::NAN))
                .collect()
        }
        Driver::GroundFlight => {
            let label = most_populated_ground(campaign);
            let deviate = standard_normal(injection.seed ^ GROUND_FLIGHT_STREAM, index as u64);
            let at: Vec<f64> = campaign
                .microphones
                .iter()
                .map(|m| {
                    if Some(m.ground.label()) == label {
                        deviate
                    } else {
                        0.0
                    }
                })
                .collect();
            flight
                .levels
                .mic
                .iter()
                .map(|&m| at.get(m as usize).copied().unwrap_or(0.0))
                .collect()
        }
        Driver::WindAlongPath => geometry.iter().map(|g| g.wind_along_path_m_s).collect(),
        Driver::PitchLag => {
            let times: Vec<f64> = flight.track.iter().map(|s| s.t_s).collect();
            let pitch: Vec<f64> = flight.track.iter().map(|s| s.pitch_deg).collect();
            let history = pitch_history_deg(&flight.track, PITCH_HISTORY_S);
            geometry
                .iter()
                .map(|g| match bracket(&times, g.emission_s) {
                    Some((i, u)) => {
                        let at = |v: &[f64]| v[i] + u * (v[i + 1] - v[i]);
                        at(&pitch) - at(&history)
                    }
                    None => f64::NAN,
                })
                .collect()
        }
        d => vec![d.flight_value(flight).unwrap_or(f64::NAN); flight.levels.t_s.len()],
    }
}

/// The straight-ray geometry of one levels row at its emission time.
struct RowGeometry {
    emission_s: f64,
    elevation_deg: f64,
    wind_along_path_m_s: f64,
}

impl RowGeometry {
    const UNKNOWN: RowGeometry = RowGeometry {
        emission_s: f64::NAN,
        elevation_deg: f64::NAN,
        wind_along_path_m_s: f64::NAN,
    };
}

/// The geometry of every row of `flight`'s levels: the emission time of the row's
/// reception time on the hub's track ([`emission_time_s`] on the track as a
/// [`SampledPath`]; a reception whose emission lies beyond the track, as in a recording
/// longer than it, takes the track's nearer end), the hub's elevation seen from the
/// microphone and the wind along the path at mid-path height. Unknown for a track the
/// path cannot be built from.
fn flight_geometry(campaign: &Campaign, flight: &Flight) -> Vec<RowGeometry> {
    let rows = flight.levels.t_s.len();
    let Ok(path) = SampledPath::new(
        flight.track.iter().map(|s| s.t_s).collect(),
        flight.track.iter().map(|s| s.position()).collect(),
        flight.track.iter().map(|s| s.velocity()).collect(),
    ) else {
        return (0..rows).map(|_| RowGeometry::UNKNOWN).collect();
    };
    let c = flight.atmosphere.speed_of_sound_m_s();
    let (start, end) = path.time_range_s();
    (0..rows)
        .map(|row| {
            let t = flight.levels.t_s[row];
            let Some(microphone) = campaign.microphones.get(flight.levels.mic[row] as usize) else {
                return RowGeometry::UNKNOWN;
            };
            let mic = microphone.position_m();
            let te = emission_time_s(&path, t, &mic, c).unwrap_or_else(|_| {
                if reception_time_s(&path, start, &mic, c) > t {
                    start
                } else {
                    end
                }
            });
            let source = path.position_at(te);
            let to_mic = mic - source;
            let r = to_mic.norm();
            if r.is_nan() || r <= 0.0 {
                return RowGeometry {
                    emission_s: te,
                    elevation_deg: 90.0,
                    wind_along_path_m_s: f64::NAN,
                };
            }
            // The wind at the path's mid-point, its height above the microphone's ground.
            let mid_height = 0.5 * (source.z + mic.z) - microphone.ground_z_m;
            let wind = flight.wind.velocity_at_m_s(mid_height.max(0.0));
            RowGeometry {
                emission_s: te,
                elevation_deg: (-to_mic.z / r).clamp(-1.0, 1.0).asin().to_degrees(),
                wind_along_path_m_s: wind.dot(&(to_mic / r)),
            }
        })
        .collect()
}

/// The first-order history `θ̄` of the body pitch along the track, time constant `tau_s`:
/// `dθ̄/dt = (θ − θ̄) / τ`, integrated exactly for a pitch linear between samples
/// (`θ̄` starts at the first sample's pitch).
pub fn pitch_history_deg(track: &[TrackSample], tau_s: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(track.len());
    let mut smooth = track.first().map_or(f64::NAN, |s| s.pitch_deg);
    for (i, s) in track.iter().enumerate() {
        if i > 0 {
            let a = &track[i - 1];
            let dt = s.t_s - a.t_s;
            if dt > 0.0 {
                // Exact step of the linear ODE over a ramp from a.pitch to s.pitch.
                let e = (-dt / tau_s).exp();
                let slope = (s.pitch_deg - a.pitch_deg) / dt;
                smooth = s.pitch_deg - slope * tau_s + (smooth - a.pitch_deg + slope * tau_s) * e;
            }
        }
        out.push(smooth);
    }
    out
}

/// Stream of the `ground-flight` deviates (apart from the `microphone` driver's).
const GROUND_FLIGHT_STREAM: u64 = 0x6772_6f75_6e64_2d66;

/// The ground label most microphones of `campaign` stand on (ties: the first met).
fn most_populated_ground(campaign: &Campaign) -> Option<String> {
    let mut counts: Vec<(String, usize)> = Vec::new();
    for m in &campaign.microphones {
        let l = m.ground.label();
        match counts.iter_mut().find(|(x, _)| *x == l) {
            Some(c) => c.1 += 1,
            None => counts.push((l, 1)),
        }
    }
    counts
        .into_iter()
        .fold(None, |best: Option<(String, usize)>, c| match best {
            Some(b) if b.1 >= c.1 => Some(b),
            _ => Some(c),
        })
        .map(|(l, _)| l)
}

/// A standard normal deviate for `(seed, index)`: the Box–Muller transform
/// `√(−2 ln u₁) cos(2π u₂)` (Box and Muller, *Ann. Math. Statist.* 29, 1958, 610-611) of
/// two uniform draws of [`SplitMix64`].
fn standard_normal(seed: u64, index: u64) -> f64 {
    let mut rng = SplitMix64(seed ^ index.wrapping_mul(0x9E37_79B9_7F4A_7C15));
    let u1 = ((rng.next() >> 11) as f64 + 0.5) / (1u64 << 53) as f64;
    let u2 = ((rng.next() >> 11) as f64) / (1u64 << 53) as f64;
    (-2.0 * u1.ln()).sqrt() * (2.0 * std::f64::consts::PI * u2).cos()
}

/// The A-weighted SEL of every microphone from `levels` ([`sel_of_frames_db`] of its rows'
/// A-weighted levels over the bands above the campaign's background; `NaN` for a
/// microphone without any).
fn sel_per_microphone(
    campaign: &Campaign,
    levels: &crate::campaign::Levels,
    a_weights_db: &[f64],
) -> Vec<f64> {
    let nb = levels.band_count;
    let mut la: Vec<Vec<f64>> = vec![Vec::new(); campaign.microphones.len()];
    for (row, &m) in levels.mic.iter().enumerate() {
        let Some(frames) = la.get_mut(m as usize) else {
            continue;
        };
        let e: f64 = levels.values[row * nb..(row + 1) * nb]
            .iter()
            .zip(a_weights_db)
            .map(|(&v, a)| (f64::from(v), a))
            .filter(|(v, _)| v.is_finite() && *v > campaign.background_db)
            .map(|(v, a)| energy_from_db(v + a))
            .sum();
        if e > 0.0 {
            frames.push(db_from_energy(e));
        }
    }
    la.iter()
        .map(|frames| sel_of_frames_db(frames, campaign.frame_s))
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn parses_driver_size_and_shape_and_refuses_the_rest() {
        let i: Injection = "lapse-rate=0.8@low-elevation".parse().unwrap();
        assert_eq!(i.driver, Driver::LapseRate);
        assert_eq!(i.size_db, 0.8);
        assert_eq!(i.shape, Shape::LowElevation);
        assert_eq!(i.to_string(), "lapse-rate=0.8@low-elevation");
        let i: Injection = "temperature=-0.5".parse().unwrap();
        assert_eq!((i.driver, i.shape), (Driver::Temperature, Shape::All));
        for bad in [
            "temperature",
            "colour=1",
            "mass=x",
            "mass=nan",
            "mass=30",
            "mass=1@high",
        ] {
            let e = bad.parse::<Injection>().unwrap_err();
            assert!(e.to_string().contains(bad), "{bad}: {e}");
        }
    }

    #[test]
    fn low_elevation_shape_falls_linearly_to_zero_at_25_degrees() {
        let s = Shape::LowElevation;
        assert_eq!(s.weight(0.0), 1.0);
        assert!((s.weight(12.5) - 0.5).abs() < 1e-15);
        assert_eq!(s.weight(25.0), 0.0);
        assert_eq!(s.weight(80.0), 0.0);
        assert_eq!(s.weight(-5.0), 1.0);
        assert_eq!(Shape::All.weight(80.0), 1.0);
    }

    fn ramp_track(slope_deg_s: f64) -> Vec<TrackSample> {
        (0..=400)
            .map(|i| TrackSample {
                t_s: i as f64 * 0.05,
                position_m: [0.0; 3],
                velocity_m_s: [0.0; 3],
                roll_deg: 0.0,
                pitch_deg: slope_deg_s * i as f64 * 0.05,
                heading_deg: 0.0,
                rotor_speed_rad_s: None,
            })
            .collect()
    }

    #[test]
    fn pitch_history_of_a_ramp_lags_by_slope_times_tau() {
        // θ = k t, θ̄(0) = 0: θ − θ̄ = k τ (1 − e^{−t/τ}) exactly.
        let (k, tau) = (3.0, 2.0);
        let track = ramp_track(k);
        let h = pitch_history_deg(&track, tau);
        for (s, hs) in track.iter().zip(&h) {
            let lag = k * tau * (1.0 - (-s.t_s / tau).exp());
            assert!((s.pitch_deg - hs - lag).abs() < 1e-12, "t {}", s.t_s);
        }
    }

    #[test]
    fn microphone_deviates_are_standard_normal_and_seeded() {
        let n = 20_000;
        let z: Vec<f64> = (0..n).map(|i| standard_normal(7, i)).collect();
        let mean = z.iter().sum::<f64>() / n as f64;
        let var = z.iter().map(|v| (v - mean).powi(2)).sum::<f64>() / n as f64;
        // Standard errors: 1/√n = 0.007 for the mean, √(2/n) = 0.01 for the variance.
        assert!(mean.abs() < 0.03, "mean {mean}");
        assert!((var - 1.0).abs() < 0.04, "variance {var}");
        assert_eq!(standard_normal(7, 3), standard_normal(7, 3));
        assert_ne!(standard_normal(7, 3), standard_normal(8, 3));
    }
}
