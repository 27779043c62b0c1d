//! The campaign spec (TOML): helicopter, microphones, flyover families, atmospheres,
//! winds, realism, truth effects and the random seed. See `README.md` for every key.

use crate::field::NodeTolerances;
use crate::kinematics::{Manoeuvre, PathSpec};
use crate::layout::LayoutSpec;
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::domain::Helicopter;
use rotor_radiation::emission::SourceOptions;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// The whole spec.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct CampaignSpec {
    /// Campaign name.
    pub name: String,
    /// Seed of the random generator.
    pub seed: u64,
    /// Nominal band frequencies (default 50 Hz to 10 kHz).
    #[serde(default = "default_bands")]
    pub bands_hz: Vec<f64>,
    /// Frame length of the levels, s.
    #[serde(default = "default_frame")]
    pub frame_s: f64,
    /// Background level written to campaign.toml, dB.
    #[serde(default = "default_background")]
    pub background_db: f64,
    /// The helicopter (EC135-like when absent).
    #[serde(default)]
    pub helicopter: Option<HelicopterSpec>,
    /// Microphones.
    pub microphones: LayoutSpec,
    /// Measurement realism.
    #[serde(default)]
    pub realism: Realism,
    /// Truth effects.
    #[serde(default)]
    pub truth: Truth,
    /// Ranges the flights' masses, atmospheres and winds are drawn from.
    #[serde(default)]
    pub conditions: Conditions,
    /// Test days (`[[days]]`): when present, every flyover of the families is flown on
    /// each day, with the day's overrides of `[conditions]` (for example its wind). Empty
    /// (the default): one set of flyovers drawn from `[conditions]`.
    #[serde(default)]
    pub days: Vec<Day>,
    /// Speed/accuracy trade-off of the emission field (README "Speed").
    #[serde(default)]
    pub speed: NodeTolerances,
    /// Flyover families; every combination of a family's lists is one flyover.
    pub families: Vec<Family>,
}

fn default_bands() -> Vec<f64> {
    BandGrid::standard_50_to_10k().nominal_hz()
}
fn default_frame() -> f64 {
    0.5
}
fn default_background() -> f64 {
    30.0
}

/// Helicopter overrides of the EC135-like default.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct HelicopterSpec {
    /// Rotor radius, m.
    pub rotor_radius_m: Option<f64>,
    /// Rotor speed, rad/s.
    pub rotor_speed_rad_s: Option<f64>,
    /// Blades.
    pub blades: Option<u32>,
    /// Chord, m.
    pub blade_chord_m: Option<f64>,
    /// `γ_0` of the tip-vortex circulation, the BVI strength (default: the EC135
    /// calibration, `rotor_radiation::emission::CALIBRATED_VORTEX_STRENGTH_GAMMA_0`; 1 is
    /// the seed's uncalibrated value, 16.5 dB more BVI).
    pub vortex_strength_gamma_0: Option<f64>,
    /// Level added to Schlegel's broadband, dB (default: the EC135 calibration,
    /// `rotor_radiation::emission::CALIBRATED_BROADBAND_DB`; 0 is the published correlation).
    pub broadband_calibration_db: Option<f64>,
}

impl HelicopterSpec {
    /// The helicopter with these overrides.
    pub fn helicopter(&self) -> Helicopter {
        let mut h = Helicopter::ec135_like();
        if let Some(v) = self.rotor_radius_m {
            h.rotor_radius_m = v;
        }
        if let Some(v) = self.rotor_speed_rad_s {
            h.rotor_speed_rad_s = v;
        }
        if let Some(v) = self.blades {
            h.blades = v;
        }
        if let Some(v) = self.blade_chord_m {
            h.blade_chord_m = v;
        }
        h
    }

    /// The source options with these overrides (the default: the calibrated EC135's).
    pub fn source_options(&self) -> SourceOptions {
        let mut options = SourceOptions::default();
        if let Some(v) = self.vortex_strength_gamma_0 {
            options.wake.gamma_0 = v;
        }
        if let Some(v) = self.broadband_calibration_db {
            options.broadband_calibration_db = v;
        }
        options
    }
}

/// Measurement realism.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Realism {
    /// Standard deviation of the random level scatter per frame and band, dB.
    pub level_scatter_db: f64,
    /// Standard deviation of a per-flight level offset, dB.
    pub flight_scatter_db: f64,
    /// Background noise band level added in energy at every microphone, dB.
    pub background_noise_db: f64,
    /// Standard deviation of the tracking position noise written to track.csv, m.
    pub tracking_noise_m: f64,
    /// Standard deviation of the attitude noise written to track.csv, degrees.
    pub attitude_noise_deg: f64,
    /// Probability that a levels value is a drop-out (empty field).
    pub dropout_probability: f64,
    /// Track sample rate, Hz.
    pub track_rate_hz: f64,
}

impl Default for Realism {
    fn default() -> Self {
        Realism {
            level_scatter_db: 0.5,
            flight_scatter_db: 0.3,
            background_noise_db: 26.0,
            tracking_noise_m: 0.3,
            attitude_noise_deg: 0.1,
            dropout_probability: 0.001,
            track_rate_hz: 10.0,
        }
    }
}

/// Truth effects: the physics of the virtual world. Base physics (spreading, ISO 9613-1
/// absorption, ground reflection, Doppler, wind in the trim) is always on unless switched
/// off here, so that tests can hide an effect from the model.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default, rename_all = "kebab-case")]
pub struct Truth {
    /// Ground reflection at the microphones.
    pub ground_reflection: bool,
    /// The flight's wind enters the rotor's operating state.
    pub wind_trim: bool,
    /// FRAME-D dynamic wake (off = quasi-steady wake).
    pub transient_wake: bool,
    /// Refraction by the wind and temperature profile.
    pub wind_refraction: bool,
    /// Sideslip in crosswind changes the tail-rotor and fuselage directivity.
    pub sideslip: bool,
    /// Per-microphone calibration offsets, standard deviation in dB (0 = off).
    pub mic_calibration_db: f64,
    /// Humidity of the real atmosphere differs from the one written, percentage points
    /// standard deviation (0 = off).
    pub humidity_drift_pct: f64,
    /// The main-rotor speed follows a density-altitude schedule: relative change of the
    /// rotor speed per km of density altitude (0 = off: the nominal speed the campaign
    /// states; [`crate::simulate::scheduled_rotor_speed_rad_s`]).
    pub rotor_speed_per_km: f64,
    /// The campaign's `helicopter.toml` states the `rotor-speed-per-km` schedule as
    /// FORMAT.md's `[rotor_speed_schedule]` (a flight-manual datum a user would know; a
    /// model without the `rotor-speed` effect ignores it). Off: the files state only the
    /// nominal speed.
    pub rotor_speed_schedule_stated: bool,
    /// Memory of the wake: the main rotor's emission changes by this many dB per degree
    /// of the lag of α_TPP behind its recent history (0 = off;
    /// [`crate::simulate::wake_memory_delta_db`]).
    pub wake_memory_db_per_deg: f64,
    /// The pilot's own sideslip: each flight's nose is turned from the air-relative
    /// velocity by a normal deviate of this standard deviation, degrees (0 = off; the tail
    /// rotor and the body-frame directivity then react as with `sideslip`).
    pub sideslip_scatter_deg: f64,
    /// Soil moisture: each flight's grass has the flow resistivity of the campaign's
    /// `grass` times `exp(s N(0, 1))`, `s` this value (0 = off;
    /// [`crate::simulate::flight_grass_resistivity_kpa_s_m2`]).
    pub grass_resistivity_scatter: f64,
    /// Centre-of-gravity scatter: each flight's fuselage is pitched from its trim attitude
    /// by a normal deviate of this standard deviation, degrees, at the same rotor state
    /// (the TPP keeps its orientation; the written pitch is the real one), and the
    /// fuselage's shielding of the main rotor changes with it (0 = off;
    /// [`crate::simulate::cg_pitch_offset_rad`],
    /// [`crate::simulate::fuselage_shielding_delta_db`]).
    pub cg_pitch_scatter_deg: f64,
    /// Meteorological lateral attenuation: low-elevation paths lose
    /// `s Λ(β, ℓ) clamp((−0.0065 − L)/0.01, −1, 1)` dB more, `Λ` the SAE AIR 5662 lateral
    /// attenuation, `L` the flight's (written) lapse rate, K/m, `s` this value (0 = off;
    /// [`crate::simulate::lapse_excess_attenuation_db`]).
    pub lapse_lateral_attenuation: f64,
    /// Ambient turbulence diffuses the tip vortices: the main rotor's core growth `C_v`
    /// (Beddoes Eq. 14) is multiplied by `exp(s w)`, `w` the flight's convective weather
    /// index `clamp((−0.0065 − L)/0.01, −1, 1)` of its (written) lapse rate `L`, K/m, `s`
    /// this value (0 = off; [`crate::simulate::turbulent_core_growth_factor`]).
    pub turbulent_core_growth: f64,
}

impl Default for Truth {
    fn default() -> Self {
        Truth {
            ground_reflection: true,
            wind_trim: true,
            transient_wake: true,
            wind_refraction: false,
            sideslip: false,
            mic_calibration_db: 0.0,
            humidity_drift_pct: 0.0,
            rotor_speed_per_km: 0.0,
            rotor_speed_schedule_stated: false,
            wake_memory_db_per_deg: 0.0,
            sideslip_scatter_deg: 0.0,
            grass_resistivity_scatter: 0.0,
            cg_pitch_scatter_deg: 0.0,
            lapse_lateral_attenuation: 0.0,
            turbulent_core_growth: 0.0,
        }
    }
}

/// Ranges of the flight conditions, drawn uniformly per flight.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields, default)]
pub struct Conditions {
    /// Mass range, kg.
    pub mass_kg: [f64; 2],
    /// Ground temperature range, °C.
    pub temperature_c: [f64; 2],
    /// Relative humidity range, %.
    pub humidity_pct: [f64; 2],
    /// Temperature lapse range, K/m.
    pub lapse_k_per_m: [f64; 2],
    /// Wind speed range at the reference height, m/s.
    pub wind_speed_m_s: [f64; 2],
    /// Range of the direction the wind blows from, degrees clockwise from north.
    pub wind_from_deg: [f64; 2],
    /// Wind reference height, m.
    pub wind_reference_height_m: f64,
    /// Wind shear exponent range.
    pub shear_exponent: [f64; 2],
    /// Station pressure range, kPa; absent (the default): drawn per flight as
    /// `101.325 + 1.0 N(0, 1)` kPa. A test day's weather has one pressure (`[v, v]`).
    pub pressure_kpa: Option<[f64; 2]>,
}

impl Default for Conditions {
    fn default() -> Self {
        Conditions {
            mass_kg: [2500.0, 2900.0],
            temperature_c: [5.0, 25.0],
            humidity_pct: [50.0, 90.0],
            lapse_k_per_m: [-0.0065, 0.0],
            wind_speed_m_s: [0.0, 6.0],
            wind_from_deg: [0.0, 360.0],
            wind_reference_height_m: 10.0,
            shear_exponent: [0.1, 0.2],
            pressure_kpa: None,
        }
    }
}

/// A test day: the families are flown again under the day's conditions. Every key of
/// `[conditions]` may be overridden (a range `[lo, hi]`; `[v, v]` fixes it); keys left out
/// keep the `[conditions]` value. A campaign flown on several days with different winds
/// lets each microphone be upwind on some flyovers and downwind on others, as flight
/// tests repeat their runs on days of different weather.
#[derive(Debug, Clone, PartialEq, Default, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Day {
    /// Day name, appended to each flyover's description (`day <name>`).
    pub name: String,
    /// Mass range, kg.
    pub mass_kg: Option<[f64; 2]>,
    /// Ground temperature range, °C.
    pub temperature_c: Option<[f64; 2]>,
    /// Relative humidity range, %.
    pub humidity_pct: Option<[f64; 2]>,
    /// Temperature lapse range, K/m.
    pub lapse_k_per_m: Option<[f64; 2]>,
    /// Wind speed range at the reference height, m/s.
    pub wind_speed_m_s: Option<[f64; 2]>,
    /// Range of the direction the wind blows from, degrees clockwise from north.
    pub wind_from_deg: Option<[f64; 2]>,
    /// Wind reference height, m.
    pub wind_reference_height_m: Option<f64>,
    /// Wind shear exponent range.
    pub shear_exponent: Option<[f64; 2]>,
    /// Station pressure range, kPa.
    pub pressure_kpa: Option<[f64; 2]>,
}

impl Day {
    /// `base` with this day's overrides.
    pub fn conditions(&self, base: &Conditions) -> Conditions {
        Conditions {
            mass_kg: self.mass_kg.unwrap_or(base.mass_kg),
            temperature_c: self.temperature_c.unwrap_or(base.temperature_c),
            humidity_pct: self.humidity_pct.unwrap_or(base.humidity_pct),
            lapse_k_per_m: self.lapse_k_per_m.unwrap_or(base.lapse_k_per_m),
            wind_speed_m_s: self.wind_speed_m_s.unwrap_or(base.wind_speed_m_s),
            wind_from_deg: self.wind_from_deg.unwrap_or(base.wind_from_deg),
            wind_reference_height_m: self
                .wind_reference_height_m
                .unwrap_or(base.wind_reference_height_m),
            shear_exponent: self.shear_exponent.unwrap_or(base.shear_exponent),
            pressure_kpa: self.pressure_kpa.or(base.pressure_kpa),
        }
    }
}

/// A family of flyovers: the cartesian product of its lists.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Family {
    /// Name used in descriptions (`level`, `descent`, `climb`, `decel`, `pitch-up`, ...).
    pub name: String,
    /// Ground speeds abeam the array centre, m/s.
    pub speeds_m_s: Vec<f64>,
    /// Ground flight-path angles, degrees (negative = descent).
    #[serde(default = "zero_list")]
    pub path_angles_deg: Vec<f64>,
    /// Along-track accelerations, g.
    #[serde(default = "zero_list")]
    pub accelerations_g: Vec<f64>,
    /// Heights abeam the centre, m.
    #[serde(default = "default_heights")]
    pub heights_m: Vec<f64>,
    /// Headings, degrees.
    #[serde(default = "default_headings")]
    pub headings_deg: Vec<f64>,
    /// Lateral offsets, m.
    #[serde(default = "zero_list")]
    pub lateral_offsets_m: Vec<f64>,
    /// Manoeuvres (each is combined with every other list); none when empty.
    #[serde(default)]
    pub manoeuvres: Vec<Manoeuvre>,
    /// Along-track half length of the recorded path, m.
    #[serde(default = "default_half_length")]
    pub half_length_m: f64,
    /// Mass range of this family's flyovers, kg, overriding `[conditions]` and the test
    /// day's `mass_kg` (a flight test loads ballast for some runs so that steady flight
    /// reaches the thrust coefficients a manoeuvre's load factor gives). `None` keeps
    /// them.
    #[serde(default)]
    pub mass_kg: Option<[f64; 2]>,
}

fn zero_list() -> Vec<f64> {
    vec![0.0]
}
fn default_heights() -> Vec<f64> {
    vec![150.0]
}
fn default_headings() -> Vec<f64> {
    vec![90.0]
}
fn default_half_length() -> f64 {
    1200.0
}

/// One flyover to simulate.
#[derive(Debug, Clone, PartialEq)]
pub struct FlyoverPlan {
    /// Id (`F001`...).
    pub id: String,
    /// Description written to flight.toml.
    pub description: String,
    /// Kinematics.
    pub path: PathSpec,
    /// The ranges its conditions are drawn from: `[conditions]`, or its test day's.
    pub conditions: Conditions,
}

/// Why a spec cannot be used.
#[derive(Debug, thiserror::Error)]
pub enum SpecError {
    /// The file cannot be read.
    #[error("{path}: {source}")]
    Io {
        /// File.
        path: String,
        /// OS error.
        source: std::io::Error,
    },
    /// The TOML is invalid.
    #[error("{path}: {source}")]
    Toml {
        /// File.
        path: String,
        /// Parser error with line and column.
        source: toml::de::Error,
    },
    /// A value is out of range.
    #[error("{path}: {what}")]
    Value {
        /// File.
        path: String,
        /// What is wrong.
        what: String,
    },
}

impl CampaignSpec {
    /// Reads and checks a spec file.
    pub fn read(path: &Path) -> Result<CampaignSpec, SpecError> {
        let label = path.display().to_string();
        let text = std::fs::read_to_string(path).map_err(|source| SpecError::Io {
            path: label.clone(),
            source,
        })?;
        let spec: CampaignSpec = toml::from_str(&text).map_err(|source| SpecError::Toml {
            path: label.clone(),
            source,
        })?;
        spec.check()
            .map_err(|what| SpecError::Value { path: label, what })?;
        Ok(spec)
    }

    /// Checks ranges.
    pub fn check(&self) -> Result<(), String> {
        BandGrid::from_nominal_hz(&self.bands_hz).map_err(|e| format!("bands_hz: {e}"))?;
        if !(self.frame_s > 0.0 && self.frame_s <= 5.0) {
            return Err(format!(
                "frame_s = {}: expected 0 < frame_s <= 5",
                self.frame_s
            ));
        }
        let r = &self.realism;
        if !(r.track_rate_hz > 0.0 && r.track_rate_hz <= 100.0) {
            return Err(format!(
                "realism.track_rate_hz = {}: expected (0, 100]",
                r.track_rate_hz
            ));
        }
        if !(0.0..=1.0).contains(&r.dropout_probability) {
            return Err("realism.dropout_probability must be in [0, 1]".into());
        }
        if !(self.speed.cell_deg >= 1.0 && self.speed.cell_deg <= 30.0) {
            return Err("speed.cell_deg must be in [1, 30]".into());
        }
        if self.families.is_empty() {
            return Err("no [[families]]".into());
        }
        let t = &self.truth;
        if !(-0.1..=0.1).contains(&t.rotor_speed_per_km) {
            return Err("truth.rotor-speed-per-km must be in [-0.1, 0.1]".into());
        }
        if !(0.0..=5.0).contains(&t.wake_memory_db_per_deg) {
            return Err("truth.wake-memory-db-per-deg must be in [0, 5]".into());
        }
        if !(0.0..=20.0).contains(&t.sideslip_scatter_deg) {
            return Err("truth.sideslip-scatter-deg must be in [0, 20]".into());
        }
        if !(0.0..=2.0).contains(&t.grass_resistivity_scatter) {
            return Err("truth.grass-resistivity-scatter must be in [0, 2]".into());
        }
        if !(0.0..=6.0).contains(&t.cg_pitch_scatter_deg) {
            return Err("truth.cg-pitch-scatter-deg must be in [0, 6]".into());
        }
        if !(0.0..=2.0).contains(&t.lapse_lateral_attenuation) {
            return Err("truth.lapse-lateral-attenuation must be in [0, 2]".into());
        }
        if !(0.0..=3.0).contains(&t.turbulent_core_growth) {
            return Err("truth.turbulent-core-growth must be in [0, 3]".into());
        }
        let pressure_ok = |p: Option<[f64; 2]>| {
            p.is_none_or(|[lo, hi]| (50.0..=110.0).contains(&lo) && (lo..=110.0).contains(&hi))
        };
        if !pressure_ok(self.conditions.pressure_kpa) {
            return Err(
                "conditions.pressure_kpa must be [lo, hi] with 50 <= lo <= hi <= 110".into(),
            );
        }
        for (i, d) in self.days.iter().enumerate() {
            if !pressure_ok(d.pressure_kpa) {
                return Err(format!(
                    "days[{i}].pressure_kpa must be [lo, hi] with 50 <= lo <= hi <= 110"
                ));
            }
            if d.name.trim().is_empty() {
                return Err(format!("days[{i}]: empty name"));
            }
            if self.days[..i].iter().any(|e| e.name == d.name) {
                return Err(format!("days[{i}]: name {:?} used twice", d.name));
            }
        }
        for f in &self.families {
            if f.speeds_m_s.iter().any(|v| !(*v >= 15.0 && *v <= 85.0)) {
                return Err(format!("family {}: speeds must be 15..85 m/s", f.name));
            }
            if let Some([lo, hi]) = f.mass_kg
                && !((500.0..=10_000.0).contains(&lo) && (lo..=10_000.0).contains(&hi))
            {
                return Err(format!(
                    "family {}: mass_kg = [{lo}, {hi}]: expected [lo, hi] with \
                     500 <= lo <= hi <= 10000 kg",
                    f.name
                ));
            }
            if f.heights_m.iter().any(|h| h.is_nan() || *h < 30.0) {
                return Err(format!("family {}: heights must be >= 30 m", f.name));
            }
            for h in &f.heights_m {
                for g in &f.path_angles_deg {
                    let lowest = h - f.half_length_m * g.abs().to_radians().tan();
                    if lowest.is_nan() || lowest < 30.0 {
                        return Err(format!(
                            "family {}: height {h} m with path angle {g} deg over ±{} m \
                             comes down to {lowest:.0} m; keep the path above 30 m",
                            f.name, f.half_length_m
                        ));
                    }
                }
            }
        }
        let helicopter = self.helicopter.clone().unwrap_or_default();
        helicopter
            .helicopter()
            .validate()
            .map_err(|e| e.to_string())?;
        if let Some(g) = helicopter.vortex_strength_gamma_0
            && !(g.is_finite() && (0.0..=2.0).contains(&g))
        {
            return Err(format!(
                "helicopter: vortex_strength_gamma_0 = {g}: expected a factor in [0, 2]"
            ));
        }
        if let Some(b) = helicopter.broadband_calibration_db
            && !(b.is_finite() && b.abs() <= 20.0)
        {
            return Err(format!(
                "helicopter: broadband_calibration_db = {b}: expected a level within ±20 dB"
            ));
        }
        Ok(())
    }

    /// The flyovers in order, with ids `F001`, `F002`, ...: the families' flyovers, once
    /// without `[[days]]`, else once per day (day by day, in the order of the spec).
    pub fn plans(&self) -> Vec<FlyoverPlan> {
        let mut plans = Vec::new();
        if self.days.is_empty() {
            self.push_plans(&mut plans, None);
        } else {
            for day in &self.days {
                self.push_plans(&mut plans, Some(day));
            }
        }
        plans
    }

    /// The families' flyovers under `[conditions]`, ignoring `[[days]]` (tests).
    #[cfg(test)]
    fn plans_without_days(&self) -> Vec<FlyoverPlan> {
        let mut plans = Vec::new();
        self.push_plans(&mut plans, None);
        plans
    }

    /// Appends the families' flyovers under `day`'s conditions (`[conditions]` if none).
    fn push_plans(&self, plans: &mut Vec<FlyoverPlan>, day: Option<&Day>) {
        let conditions = day.map_or_else(
            || self.conditions.clone(),
            |d| d.conditions(&self.conditions),
        );
        for f in &self.families {
            let conditions = Conditions {
                mass_kg: f.mass_kg.unwrap_or(conditions.mass_kg),
                ..conditions.clone()
            };
            let manoeuvres: Vec<Option<Manoeuvre>> = if f.manoeuvres.is_empty() {
                vec![None]
            } else {
                f.manoeuvres.iter().copied().map(Some).collect()
            };
            for &speed in &f.speeds_m_s {
                for &gamma in &f.path_angles_deg {
                    for &accel in &f.accelerations_g {
                        for &height in &f.heights_m {
                            for &heading in &f.headings_deg {
                                for &offset in &f.lateral_offsets_m {
                                    for m in &manoeuvres {
                                        let id = format!("F{:03}", plans.len() + 1);
                                        let mut description = describe(
                                            &f.name, speed, gamma, accel, height, heading, m,
                                        );
                                        if let Some(d) = day {
                                            description.push_str(&format!(" day {}", d.name));
                                        }
                                        plans.push(FlyoverPlan {
                                            id,
                                            description,
                                            path: PathSpec {
                                                speed_m_s: speed,
                                                path_angle_deg: gamma,
                                                acceleration_g: accel,
                                                height_m: height,
                                                heading_deg: heading,
                                                lateral_offset_m: offset,
                                                half_length_m: f.half_length_m,
                                                manoeuvre: *m,
                                            },
                                            conditions: conditions.clone(),
                                        });
                                    }
                                }
                            }
                        }
                    }
                }
            }
        }
    }
}

fn describe(
    name: &str,
    speed: f64,
    gamma: f64,
    accel: f64,
    height: f64,
    heading: f64,
    m: &Option<Manoeuvre>,
) -> String {
    let mut s = format!(
        "{name} {speed:.0} m/s gamma {gamma:.1} deg accel {accel:+.2} g at {height:.0} m heading {heading:.0}"
    );
    match m {
        Some(Manoeuvre::PitchUp {
            peak_g, duration_s, ..
        }) => s.push_str(&format!(" pitch-up {peak_g:.2} g over {duration_s:.1} s")),
        Some(Manoeuvre::Roll {
            peak_g, duration_s, ..
        }) => s.push_str(&format!(" roll {peak_g:.2} g over {duration_s:.1} s")),
        None => {}
    }
    s
}

#[cfg(test)]
mod tests {
    use super::*;

    const BASE: &str = r#"
name = "days"
seed = 1
[microphones]
layout = "pave"
count = 3
[conditions]
mass_kg = [2700.0, 2700.0]
wind_speed_m_s = [4.0, 6.0]
wind_from_deg = [10.0, 20.0]
[[families]]
name = "level"
speeds_m_s = [50.0, 60.0]
headings_deg = [90.0, 270.0]
"#;

    fn parse(extra: &str) -> Result<CampaignSpec, String> {
        let s: CampaignSpec =
            toml::from_str(&format!("{BASE}{extra}")).map_err(|e| e.to_string())?;
        s.check()?;
        Ok(s)
    }

    #[test]
    fn without_days_every_plan_draws_from_the_conditions() {
        let s = parse("").unwrap();
        let p = s.plans();
        assert_eq!(p.len(), 4);
        assert!(p.iter().all(|p| p.conditions == s.conditions));
        assert!(p.iter().all(|p| !p.description.contains(" day ")));
        assert_eq!(p[3].id, "F004");
    }

    #[test]
    fn each_day_flies_every_family_with_its_overrides() {
        let s = parse(
            r#"
[[days]]
name = "north"
wind_from_deg = [0.0, 0.0]
wind_speed_m_s = [12.0, 12.0]
pressure_kpa = [101.0, 101.0]
[[days]]
name = "south"
wind_from_deg = [180.0, 180.0]
"#,
        )
        .unwrap();
        let p = s.plans();
        assert_eq!(p.len(), 8);
        let ids: Vec<&str> = p.iter().map(|p| p.id.as_str()).collect();
        assert_eq!(
            ids,
            [
                "F001", "F002", "F003", "F004", "F005", "F006", "F007", "F008"
            ]
        );
        for (i, plan) in p.iter().enumerate() {
            // Day by day, the families' flyovers in the order they have without days.
            let plain = &s.plans_without_days()[i % 4];
            assert_eq!(plan.path, plain.path);
            assert!(plan.description.starts_with("level "));
            let (day, from, speed, pressure) = if i < 4 {
                ("north", [0.0, 0.0], [12.0, 12.0], Some([101.0, 101.0]))
            } else {
                ("south", [180.0, 180.0], [4.0, 6.0], None)
            };
            assert_eq!(plan.description, format!("{} day {day}", plain.description));
            assert_eq!(plan.conditions.wind_from_deg, from);
            assert_eq!(plan.conditions.wind_speed_m_s, speed);
            assert_eq!(plan.conditions.pressure_kpa, pressure);
            // Keys a day leaves out keep the [conditions] value.
            assert_eq!(plan.conditions.mass_kg, [2700.0, 2700.0]);
            assert_eq!(plan.conditions.shear_exponent, s.conditions.shear_exponent);
        }
    }

    #[test]
    fn a_family_mass_range_overrides_the_conditions_and_the_day() {
        let s = parse(
            r#"
[[families]]
name = "heavy"
speeds_m_s = [55.0]
mass_kg = [3100.0, 3200.0]
[[days]]
name = "a"
mass_kg = [2600.0, 2600.0]
"#,
        )
        .unwrap();
        let p = s.plans();
        assert_eq!(p.len(), 5);
        for plan in &p[..4] {
            assert_eq!(plan.conditions.mass_kg, [2600.0, 2600.0]);
        }
        assert!(p[4].description.starts_with("heavy 55 m/s"));
        assert_eq!(p[4].conditions.mass_kg, [3100.0, 3200.0]);
        assert_eq!(p[4].conditions.wind_from_deg, [10.0, 20.0]);
        let bad = "[[families]]\nname = \"x\"\nspeeds_m_s = [55.0]\nmass_kg = [3000.0, 2900.0]\n";
        assert!(parse(bad).unwrap_err().contains("mass_kg = [3000, 2900]"));
    }

    #[test]
    fn days_reject_unknown_keys_and_repeated_or_empty_names() {
        assert!(parse("[[days]]\nname = \"a\"\nwind_direction = [0.0, 0.0]\n").is_err());
        let twice = parse("[[days]]\nname = \"a\"\n[[days]]\nname = \"a\"\n");
        assert!(twice.unwrap_err().contains("used twice"));
        assert!(
            parse("[[days]]\nname = \" \"\n")
                .unwrap_err()
                .contains("empty name")
        );
        assert!(parse("[[days]]\nname = \"a\"\n").is_ok());
        let p = parse("[[days]]\nname = \"a\"\npressure_kpa = [101.0, 100.0]\n");
        assert!(p.unwrap_err().contains("pressure_kpa"));
    }

    #[test]
    fn the_source_calibration_is_the_default_and_a_spec_may_set_it_within_range() {
        use rotor_radiation::emission::{
            CALIBRATED_BROADBAND_DB, CALIBRATED_VORTEX_STRENGTH_GAMMA_0,
        };
        let calibrated = parse("")
            .unwrap()
            .helicopter
            .unwrap_or_default()
            .source_options();
        assert_eq!(calibrated.wake.gamma_0, CALIBRATED_VORTEX_STRENGTH_GAMMA_0);
        assert_eq!(calibrated.broadband_calibration_db, CALIBRATED_BROADBAND_DB);
        let seed =
            parse("[helicopter]\nvortex_strength_gamma_0 = 1.0\nbroadband_calibration_db = 0.0\n")
                .unwrap()
                .helicopter
                .unwrap()
                .source_options();
        assert_eq!(
            (seed.wake.gamma_0, seed.broadband_calibration_db),
            (1.0, 0.0)
        );
        let bad = parse("[helicopter]\nvortex_strength_gamma_0 = -0.5\n").unwrap_err();
        assert!(bad.contains("vortex_strength_gamma_0 = -0.5"), "{bad}");
        let bad = parse("[helicopter]\nbroadband_calibration_db = 40.0\n").unwrap_err();
        assert!(bad.contains("broadband_calibration_db = 40"), "{bad}");
    }
}
