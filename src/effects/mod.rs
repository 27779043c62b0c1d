//! The model is a list of physical effects (DESIGN.md "Effects").
//!
//! Every physical ingredient is a named [`Effect`]: a value with a name, a version, a
//! one-paragraph description of its physics and reference, the stages it acts at, and the
//! diagnosis [`Variable`]s it acts through. An [`EffectList`] is what a database is built
//! with and what every prediction from it applies. Adding a built-in effect touches its own
//! file and [`catalog`], nothing else; an effect written outside the crate goes into a
//! [`Registry`] ([`registry`]) or straight into [`EffectList::new`].
//!
//! Stages:
//! - **key derivation** ([`Effect::configure_trim`]): how a flight state becomes the
//!   emission keys (for example `wind-trim` hands the flight's wind to the trim);
//! - **propagation** ([`Effect::prepare_propagation`]): a per-band change of level, frequency
//!   or arrival between the 1 m sphere and the microphone, applied with opposite sign when
//!   back-propagating (see [`crate::propagation`]);
//! - **source** ([`Effect::prepare_source`]): a per-band change of the emission with the
//!   emission state and direction, normalised out at ingest and applied in every prediction
//!   ([`source`]).
//!
//! ```
//! use hemiprint::effects::EffectList;
//! let seed = EffectList::parse("seed").unwrap();
//! assert!(seed.contains("ground-reflection"));
//! let custom = EffectList::parse("spherical-spreading,doppler").unwrap();
//! assert_eq!(custom.names(), vec!["spherical-spreading", "doppler"]);
//! ```

pub mod ambient_scaling;
pub mod atmospheric_absorption;
pub mod doc32_absorption;
pub mod doc32_ground;
pub mod doppler;
pub mod fitted;
pub mod ground_reflection;
pub mod registry;
pub mod rotor_speed;
pub mod sideslip;
pub mod source;
pub mod spherical_spreading;
pub mod transient_wake;
pub mod wind_refraction;
pub mod wind_trim;

use crate::campaign::{Campaign, Flight};
use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::domain::helicopter::{Helicopter, RotorSpeedSchedule, ScheduleVariable};
use crate::flight::state::FlightState;
use crate::flight::trajectory::Trajectory;
use crate::flight::trim::{EmissionKeys, Trim, trim, trim_at_rotor_speed};
use crate::propagation::Propagator;
pub use crate::propagation::{PreparedPropagation, PropagationSetup};
pub use registry::{EffectFactory, Registry};
use serde::{Deserialize, Serialize};
pub use source::{PreparedSource, SourceCorrection};
use std::fmt;
use std::sync::Arc;

/// Where in the pipeline an effect acts.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
pub enum Stage {
    /// How a flight state becomes (alpha_TPP, C_T, mu).
    KeyDerivation,
    /// Between the 1 m sphere and the microphone.
    Propagation,
    /// A change of the emission with the emission state and direction (the source stage,
    /// [`Effect::prepare_source`]).
    SourceCorrection,
    /// The frame the hemispheres are stored in, turned about H3 per emission instant
    /// ([`Effect::emission_azimuth_offset_deg`]).
    EmissionFrame,
}

/// A candidate explanatory variable of a residual (DESIGN.md "Diagnosis"). Effects declare
/// the variables they act through, so that diagnosis can name the effects behind a variable.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum Variable {
    /// Tip-path-plane angle of attack.
    AlphaTpp,
    /// Thrust coefficient.
    ThrustCoefficient,
    /// Advance ratio.
    AdvanceRatio,
    /// Air-relative speed.
    Airspeed,
    /// Flight-path angle.
    FlightPathAngle,
    /// Acceleration along the path.
    Acceleration,
    /// Load factor.
    LoadFactor,
    /// Pitch rate.
    PitchRate,
    /// Roll rate.
    RollRate,
    /// Yaw rate.
    YawRate,
    /// Rate of change of alpha_TPP.
    AlphaTppRate,
    /// Sideslip angle.
    Sideslip,
    /// Helicopter mass.
    Mass,
    /// Air temperature.
    Temperature,
    /// Relative humidity.
    Humidity,
    /// Wind speed.
    WindSpeed,
    /// Wind component along the propagation path (positive downwind).
    WindAlongPath,
    /// Wind component across the flight path.
    Crosswind,
    /// Source-microphone distance.
    Distance,
    /// Elevation angle of the source seen from the microphone.
    ElevationAngle,
    /// Directivity angle theta3.
    Theta3,
    /// Directivity angle phi3.
    Phi3,
    /// Doppler factor 1/(1 - M_r).
    DopplerFactor,
    /// Microphone identity.
    Microphone,
    /// Ground type under the microphone.
    GroundType,
    /// Microphone height.
    MicrophoneHeight,
    /// Frequency band.
    Band,
    /// Distance of the key to the nearest stored hemisphere.
    KeyDistance,
    /// Key outside the database hull.
    OutsideHull,
    /// Wind component against the direction of flight at the source height (positive =
    /// headwind), m/s: the natural pair of [`Variable::Crosswind`]; the air-relative speed
    /// of the rotor is the ground speed plus it.
    Headwind,
    /// ISO 9613-1 atmospheric attenuation of the sample's band along its path, dB: the
    /// band's pure-tone coefficient at the exact mid-band frequency, averaged over the
    /// heights of the straight path in the flight's measured atmosphere (lapse rate and
    /// pressure with height, as the `atmospheric-absorption` effect computes it), times the
    /// path length. Band grain only (undefined for SEL, LAmax and LA samples). The quantity
    /// absorption acts through: a product of band, atmosphere and distance, none of which
    /// alone orders its residual.
    AtmosphericAttenuation,
    /// Sideslip towards the microphone, deg: `β · e_H2`, the sideslip times the lateral (H2)
    /// component of the unit emission direction in the measured attitude; positive for a
    /// microphone on the side the air comes from (windward), negative on the lee side. The
    /// lateral asymmetry a sideslip gives a body-frame directivity (the flow turns the rotor
    /// pattern, the fuselage shields one side), which `β` alone does not order: `β` changes
    /// sign with the heading, the windward side of the array does not.
    SideslipToMicrophone,
    /// Position of the frame within its microphone's recording, 0 (first frame) to 1
    /// (last): a support variable (the ends of a recording see directions and keys the
    /// database holds least of).
    TimeInRecording,
    /// Angular distance of the emission direction outside the directivity coverage of the
    /// hemispheres the prediction used, deg (0 inside every one): the largest projection
    /// distance in the directivity plane over the contributing hemispheres.
    DirectionOutside,
    /// Effective number of distinct flyovers the key interpolation draws on,
    /// `1 / Σ_f w_f²` with `w_f` the summed key weight of flyover `f`'s hemispheres (Kish's
    /// effective sample size, computed by the validation layer).
    SupportFlyovers,
    /// Local density of the database in key space: the number of distinct flyovers with a
    /// hemisphere within 0.1 normalised key units of the key.
    KeyDensity,
    /// Span of the key interpolation: the weighted rms distance of the emission
    /// conditions it drew on from the key, normalised key units. Barycentric interpolation
    /// of a smooth level errs by `O(h²)` in the simplex size `h` (the linear-interpolation
    /// bound, Ciarlet, *The Finite Element Method for Elliptic Problems*, 1978, Thm. 3.1.6),
    /// so a ridge interpolated across a wide simplex is cut.
    KeySpan,
    /// Signed offset of the key from the nearest stored key along α_TPP, normalised key
    /// units: which side of its nearest support a key lies on (with
    /// [`Variable::KeyOffsetThrust`], [`Variable::KeyOffsetAdvance`]); the level a
    /// nearest-support interpolation misses is the level's gradient times this offset.
    KeyOffsetAlpha,
    /// Signed offset of the key from the nearest stored key along C_T, normalised key units.
    KeyOffsetThrust,
    /// Signed offset of the key from the nearest stored key along μ, normalised key units.
    KeyOffsetAdvance,
    /// Temperature lapse rate `dT/dz` of the flight's atmosphere, K/m.
    LapseRate,
    /// Station pressure of the flight's atmosphere, kPa.
    Pressure,
    /// Density altitude at the hub: the ISA altitude of the same air density, m
    /// (ISO 2533:1975 Eq. 12 inverted; [`crate::constants::density_altitude_m`]).
    DensityAltitude,
    /// Pitch attitude of the fuselage, deg (nose up positive).
    PitchAttitude,
    /// Roll attitude of the fuselage, deg (right side down positive).
    RollAttitude,
    /// Advancing-blade tip Mach number `M_at = Ω R (1 + μ) / c` at the hub's sound speed:
    /// the tip's air speed at azimuth 90°, `Ω R + |V_a| cos α_TPP`, which is `Ω R (1 + μ)` by
    /// the trim's definition of `μ` (DESIGN.md, "Trim"; Leishman, *Principles of Helicopter
    /// Aerodynamics*, 2nd ed., 2006, the blade-element velocity `Ω r + V cos α sin ψ`).
    TipMach,
    /// Mean steady Beddoes miss distance of the tip vortices under the blade in the
    /// advancing-side rear quadrant at the instant's keys, units of R (Beddoes Eq. 5, the
    /// elements of the `transient-wake` effect): BVI is strongest where it crosses zero.
    MissDistance,
    /// ISO 9613-1 attenuation of the 2 kHz band along the straight path, dB (as
    /// [`Variable::AtmosphericAttenuation`] for that band): the absorption an A-weighted
    /// level feels, defined at every grain.
    HighBandAttenuation,
    /// The fuselage's tilt relative to the tip-path plane, `τ = θ − (γ + α_TPP)` (pitch
    /// attitude minus the TPP's pitch, the air-relative flight-path angle plus α_TPP), minus
    /// that of the supporting hemispheres, times the forward component `e_H1` of the unit
    /// emission direction in H, deg. At a given rotor state the fuselage's tilt (a
    /// centre-of-gravity offset, a different load) moves the body-fixed shielding and
    /// reflection of the rotor's sound by the cabin and the tail boom, and the tail rotor's
    /// position, in the fore-aft plane, and turns the rotor's pattern in the body frame the
    /// hemispheres are stored in; to first order the level changes with the tilt difference
    /// in opposite senses ahead of and behind the helicopter, which neither the difference
    /// nor the direction alone orders. In leave-one-out a missing change `a (v − v_ref)`
    /// with a quantity `v` shows as `a (v_f − Σ_g w_g v_g)`, the held-out value minus the
    /// weighted value of the hemispheres that predicted it (they carry their own change),
    /// hence the difference. Relative to the TPP, not the horizon: a support flown on
    /// another flight path at the same keys has its whole airframe turned with the path,
    /// which changes no direction in H.
    TiltVsSupportForeAft,
    /// Sagitta of the ray from the hub to the microphone under the flight's linear
    /// effective sound-speed gradient, relative to the hub's height above the microphone,
    /// `δ/h = r_h² g / (8 c₀ h)` (dimensionless; [`ray_sag`]): refraction changes a level
    /// where the sag is comparable to the path's height (grazing paths, long ranges);
    /// positive for downward refraction (an inversion, downwind).
    RaySag,
}

/// Sagitta of a ray relative to the height it descends, `δ/h = r_h² g / (8 c₀ h)`.
///
/// In a sound-speed profile linear in height, `c(z) = c₀ + g z`, rays are arcs of circles
/// of radius `R = c₀ / g` (Pierce, *Acoustics*, 1989, ch. 8, rays in a stratified medium; Salomons,
/// *Computational Atmospheric Acoustics*, 2001, ch. 3). A chord of length `r_h` departs from
/// its arc by the sagitta `r_h² / (8 R)` to first order in `r_h / R`; divided by the
/// height `h` of the path's upper end above its lower one it says whether refraction
/// matters (`|δ/h| ≪ 1`: straight rays). `g` is the effective gradient along the path:
/// `g = (c₀ / 2T) dT/dz + d(u·ê_h)/dz`, the first term from `c ∝ √T`, the second the
/// wind shear along the horizontal direction `ê_h` of propagation.
///
/// `horizontal_range_m` `r_h` ≥ 0, `height_m` `h` > 0 (NaN otherwise), `c0_m_s` the
/// ground sound speed, `gradient_per_s` `g` in s⁻¹
/// ([`effective_sound_speed_gradient_per_s`]).
pub fn ray_sag(horizontal_range_m: f64, height_m: f64, c0_m_s: f64, gradient_per_s: f64) -> f64 {
    let valid = height_m > 0.0 && horizontal_range_m >= 0.0 && c0_m_s > 0.0;
    if !valid {
        return f64::NAN;
    }
    horizontal_range_m * horizontal_range_m * gradient_per_s / (8.0 * c0_m_s * height_m)
}

/// Gradient `g = dc_eff/dz` of the effective sound speed `c_eff = c + u·ê_h` along the
/// horizontal direction of propagation `ê_h`, s⁻¹, at height `z_m`:
/// `g = (c / 2T) dT/dz + p (u·ê_h) / z`.
///
/// The first term is `dc/dz` of `c = √(γ R T)` (ISO 2533:1975 Eq. 15,
/// [`crate::constants::speed_of_sound_m_s`]: `dc/dT = c / 2T`); the second the shear of the power-law wind profile
/// `u(z) = u_ref (z/z_ref)^p` (FORMAT.md `[wind]`), `du/dz = p u(z) / z`, taken along
/// `ê_h` (the effective-sound-speed approximation, Salomons, *Computational Atmospheric
/// Acoustics*, 2001, ch. 3). `sound_speed_m_s` `c` and `temperature_k` `T` at the ground,
/// `lapse_k_per_m` `dT/dz`, `wind_along_m_s` `u(z)·ê_h`; the shear term is 0 at or below
/// the ground (`z_m <= 0`).
pub fn effective_sound_speed_gradient_per_s(
    sound_speed_m_s: f64,
    temperature_k: f64,
    lapse_k_per_m: f64,
    shear_exponent: f64,
    wind_along_m_s: f64,
    z_m: f64,
) -> f64 {
    let thermal = sound_speed_m_s / (2.0 * temperature_k) * lapse_k_per_m;
    let shear = if z_m > 0.0 {
        shear_exponent * wind_along_m_s / z_m
    } else {
        0.0
    };
    thermal + shear
}

impl Variable {
    /// The variable's name as reports print it (kebab case).
    pub fn name(self) -> String {
        serde_json::to_value(self)
            .ok()
            .and_then(|v| v.as_str().map(str::to_string))
            .unwrap_or_default()
    }
}

/// Static description of an effect: what is stored in a database and printed by `inspect`.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EffectInfo {
    /// Catalog name, kebab case.
    pub name: String,
    /// Version of the implementation; bumped when its numbers change.
    pub version: u32,
    /// Stages it acts at.
    pub stages: Vec<Stage>,
    /// One paragraph of physics.
    pub description: String,
    /// The source of the model (standard clause, paper and equation).
    pub reference: String,
    /// Variables it acts through, for diagnosis.
    pub acts_through: Vec<Variable>,
    /// Parameters as (name, value) text pairs.
    pub parameters: Vec<(String, String)>,
}

/// Options of the trim that key-derivation effects set.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct TrimOptions {
    /// Trim with the air-relative velocity (flight's wind) instead of the ground velocity.
    pub use_wind: bool,
    /// Trim at the main-rotor speed measured in the track (FORMAT.md's `rotor_speed_rad_s`
    /// column) or else of the helicopter's `[rotor_speed_schedule]` at each state, instead
    /// of the nominal speed (the `rotor-speed` effect; nominal without either).
    pub scheduled_rotor_speed: bool,
}

/// What key derivation knows about a flight (the trim's inputs).
#[derive(Debug, Clone, Copy)]
pub struct KeyContext<'a> {
    /// The helicopter.
    pub helicopter: &'a Helicopter,
    /// Mass, kg.
    pub mass_kg: f64,
    /// The flight's atmosphere.
    pub atmosphere: &'a Atmosphere,
    /// The flight's wind (whether the trim uses it is up to the effects).
    pub wind: &'a Wind,
}

impl<'a> KeyContext<'a> {
    /// The context of the measured flyover `flight` of `campaign`.
    pub fn of_flight(campaign: &'a Campaign, flight: &'a Flight) -> KeyContext<'a> {
        KeyContext {
            helicopter: &campaign.helicopter,
            mass_kg: flight.mass_kg,
            atmosphere: &flight.atmosphere,
            wind: &flight.wind,
        }
    }

    /// The quasi-steady trim of `state` in this flight at the nominal rotor speed, with its
    /// wind when `use_wind` ([`TrimOptions::use_wind`]).
    pub fn trim(&self, state: &FlightState, use_wind: bool) -> Trim {
        trim(
            self.helicopter,
            self.mass_kg,
            self.atmosphere,
            use_wind.then_some(self.wind),
            state,
        )
    }

    /// As [`KeyContext::trim`] with the main rotor at `rotor_speed_rad_s`.
    pub fn trim_at_rotor_speed(
        &self,
        state: &FlightState,
        use_wind: bool,
        rotor_speed_rad_s: f64,
    ) -> Trim {
        trim_at_rotor_speed(
            self.helicopter,
            rotor_speed_rad_s,
            self.mass_kg,
            self.atmosphere,
            use_wind.then_some(self.wind),
            state,
        )
    }

    /// The main-rotor speed at `state`, rad/s: `schedule` evaluated at the rotor's density
    /// altitude ([`crate::constants::density_altitude_m`] of the density at the hub height)
    /// or outside air temperature, the nominal speed without a schedule.
    pub fn rotor_speed_rad_s(
        &self,
        state: &FlightState,
        schedule: Option<&RotorSpeedSchedule>,
    ) -> f64 {
        let Some(s) = schedule else {
            return self.helicopter.rotor_speed_rad_s;
        };
        let z = state.position_m.z;
        let x = match s.variable {
            ScheduleVariable::DensityAltitude => crate::constants::density_altitude_m(
                crate::flight::air_density_at_height_kg_m3(self.atmosphere, z),
            ),
            ScheduleVariable::Temperature => {
                self.atmosphere.temperature_k_at(z) - crate::constants::CELSIUS_TO_KELVIN_K
            }
        };
        s.rotor_speed_at_rad_s(x)
    }

    /// The quasi-steady trim of `state` with `options`: its wind when
    /// [`TrimOptions::use_wind`], at the rotor speed of `schedule` (the flight's
    /// [`KeyContext::schedule_for`], `None` unless [`TrimOptions::scheduled_rotor_speed`]).
    pub fn trim_with(
        &self,
        state: &FlightState,
        options: &TrimOptions,
        schedule: Option<&RotorSpeedSchedule>,
    ) -> Trim {
        self.trim_at_rotor_speed(
            state,
            options.use_wind,
            self.rotor_speed_rad_s(state, schedule),
        )
    }

    /// The helicopter's rotor-speed schedule when `options` ask for it and it has one (an
    /// unreadable schedule counts as none here; the `rotor-speed` effect's source stage
    /// reports it).
    pub fn schedule_for(&self, options: &TrimOptions) -> Option<RotorSpeedSchedule> {
        if !options.scheduled_rotor_speed {
            return None;
        }
        self.helicopter.rotor_speed_schedule().ok().flatten()
    }
}

/// The flight state, trim and keys of one emission instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct KeyedInstant {
    /// State at the instant.
    pub state: FlightState,
    /// Its quasi-steady trim.
    pub trim: Trim,
    /// The emission keys after every key-derivation effect (equal to `trim.keys` unless an
    /// effect such as `transient-wake` replaced them).
    pub keys: EmissionKeys,
}

impl KeyedInstant {
    /// The fuselage's tilt from the tip-path plane at this instant, deg
    /// ([`crate::flight::trim::fuselage_tilt_deg`] of the measured pitch, the trim's
    /// air-relative flight-path angle and the instant's α_TPP).
    pub fn fuselage_tilt_deg(&self) -> f64 {
        crate::flight::trim::fuselage_tilt_deg(
            self.state.attitude.pitch_rad.to_degrees(),
            self.trim.flight_path_angle_air_deg,
            self.keys.alpha_tpp_deg,
        )
    }
}

/// Why an effect list or an effect cannot be used.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum EffectError {
    /// A name that is neither an effect of the catalog nor a preset.
    #[error("unknown effect or preset `{name}`; known: {known}")]
    Unknown {
        /// The name given.
        name: String,
        /// The known names, comma-separated.
        known: String,
    },
    /// The same effect listed (or registered) twice.
    #[error("effect `{0}` is listed twice")]
    Duplicate(String),
    /// A database names an effect the registry does not hold.
    #[error(
        "the database was built with effect `{name}` (version {version}), which this program does not know (it knows {known}): a program that defines `{name}` must register it (effects::Registry::with) and read the database with that registry"
    )]
    NotRegistered {
        /// The stored effect's name.
        name: String,
        /// Its stored version.
        version: u32,
        /// The registered names, comma-separated.
        known: String,
    },
    /// A database was built with another version of an effect.
    #[error(
        "the database was built with effect `{name}` version {stored}, this program has version {registered}: rebuild the database with `hemiprint ingest` (its numbers would differ)"
    )]
    VersionMismatch {
        /// The effect.
        name: String,
        /// The stored version.
        stored: u32,
        /// The registered version.
        registered: u32,
    },
    /// A database was built with other parameters of an effect.
    #[error(
        "the database was built with effect `{name}` at parameters {stored}, the registered effect has {registered}: register it with the database's parameters or rebuild the database"
    )]
    ParametersMismatch {
        /// The effect.
        name: String,
        /// The stored parameters.
        stored: String,
        /// The registered effect's parameters.
        registered: String,
    },
    /// An effect list given for a database is not the one it was built with.
    #[error("the database was built with effects {stored}, the list given is {given}")]
    ListMismatch {
        /// The stored list.
        stored: String,
        /// The given list.
        given: String,
    },
    /// An effect cannot work on this input (for example a non-contiguous band grid).
    #[error("effect `{effect}`: {reason}")]
    Unsupported {
        /// The effect.
        effect: String,
        /// Why.
        reason: String,
    },
}

/// What the tabulated path kernel (the footprint carpet's straight-ray tables, THEORY.md
/// section 8 §4) does with an effect's propagation stage. An effect declares it; no kernel
/// keeps a list of effect names.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum PathTabulation {
    /// The effect does not act on the path (key derivation or trim only): every kernel
    /// carries it.
    NotOnPath,
    /// Spherical spreading `−20 lg(r / 1 m)` along the straight ray.
    SphericalSpreading,
    /// ISO 9613-1 absorption with the coefficients averaged over the straight ray's heights.
    Absorption,
    /// The band-averaged ground effect of the straight ray and its image.
    GroundReflection,
    /// The Doppler factor `1 / (1 − M_r)` of the straight ray.
    Doppler,
    /// Only the exact kernel ([`crate::propagation::Propagator`]) evaluates it.
    ExactOnly,
}

/// The straight-ray terms the tabulated kernel evaluates for an effect list
/// ([`EffectList::tabulated_terms`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct TabulatedTerms {
    /// Spherical spreading.
    pub spreading: bool,
    /// Atmospheric absorption.
    pub absorption: bool,
    /// Ground reflection.
    pub ground: bool,
    /// Doppler factor.
    pub doppler: bool,
}

/// A physical effect of the model.
pub trait Effect: Send + Sync + fmt::Debug {
    /// The effect's description.
    fn info(&self) -> EffectInfo;

    /// How the tabulated path kernel carries the effect (default: it cannot, the footprint
    /// then runs the exact kernel). A key-derivation or trim-only effect returns
    /// [`PathTabulation::NotOnPath`].
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::ExactOnly
    }

    /// Key-derivation stage: adjusts the trim options (default: nothing).
    fn configure_trim(&self, _options: &mut TrimOptions) {}

    /// Whether [`Effect::adjust_keys`] changes keys (from the flight's history): such an
    /// effect needs the trajectory ([`EffectList::derive_keys`]), which a prediction from
    /// bare states does not have (default: no).
    fn adjusts_keys(&self) -> bool {
        false
    }

    /// Key-derivation stage, after the quasi-steady trim of every instant: adjusts the keys
    /// from the flight's history (default: nothing). `trajectory` gives the state at any
    /// time, for effects that integrate over the last rotor revolutions.
    fn adjust_keys(
        &self,
        _context: &KeyContext,
        _trajectory: &Trajectory,
        _instants: &mut [KeyedInstant],
    ) {
    }

    /// Propagation stage: prepares the effect for one flight's atmosphere and bands
    /// (default: the effect does not act on propagation).
    fn prepare_propagation(
        &self,
        _setup: &PropagationSetup,
    ) -> Result<Option<Box<dyn PreparedPropagation>>, EffectError> {
        Ok(None)
    }

    /// Emission-frame stage: the azimuth, deg (towards H2), by which the frame the
    /// hemispheres are stored in is turned about H3 from the helicopter frame at `instant`
    /// (default 0: the helicopter frame H). Ingest stores each sample at `φ3 − offset` and
    /// every prediction looks the emission up there, so the stored directivity follows the
    /// quantity the offset tracks (the `sideslip` effect: the air-relative velocity).
    fn emission_azimuth_offset_deg(&self, _instant: &KeyedInstant) -> f64 {
        0.0
    }

    /// Source stage ([`source`]): prepares the effect's change of the emission for one
    /// flight (default: the effect does not act on the source).
    fn prepare_source(
        &self,
        _context: &KeyContext,
        _bands: &crate::acoustics::bands::BandGrid,
    ) -> Result<Option<Box<dyn PreparedSource>>, EffectError> {
        Ok(None)
    }
}

/// Makers of the built-in effects, in catalog order.
const CATALOG: [fn() -> Box<dyn Effect>; 12] = [
    || Box::new(spherical_spreading::SphericalSpreading),
    || Box::new(atmospheric_absorption::AtmosphericAbsorption),
    || Box::new(ground_reflection::GroundReflection),
    || Box::new(doppler::Doppler),
    || Box::new(wind_trim::WindTrim),
    || Box::new(transient_wake::TransientWake::default()),
    || Box::new(wind_refraction::WindRefraction),
    || Box::new(rotor_speed::RotorSpeed),
    || Box::new(ambient_scaling::AmbientScaling),
    || Box::new(sideslip::Sideslip),
    || Box::new(doc32_absorption::Doc32Absorption),
    || Box::new(doc32_ground::Doc32Ground),
];

/// Every effect built into hemiprint (a [`Registry`] adds a user's own).
pub fn catalog() -> Vec<Box<dyn Effect>> {
    CATALOG.iter().map(|make| make()).collect()
}

/// An effect list as a user writes it (the inverse of the registry's parse): the names
/// joined by commas, a leading run of the first preset whose members open the list in
/// order written as the preset's name (`seed,ambient-scaling`).
pub fn written_with_presets(names: &[String]) -> String {
    for (preset, members) in PRESETS {
        if !members.is_empty()
            && names.len() >= members.len()
            && names.iter().zip(members.iter()).all(|(a, b)| a == b)
        {
            return std::iter::once(preset.to_string())
                .chain(names[members.len()..].iter().cloned())
                .collect::<Vec<_>>()
                .join(",");
        }
    }
    names.join(",")
}

/// Built-in effects that model one physical term by another convention (ECAC Doc 32's,
/// to reproduce a Doc 32 tool, against the seed model's): a model holding one of a pair is
/// not offered the other as a missing effect.
pub const ALTERNATIVE_CONVENTIONS: [(&str, &str); 2] = [
    ("doc32-absorption", "atmospheric-absorption"),
    ("doc32-ground", "ground-reflection"),
];

/// Whether effects `a` and `b` are two conventions of one physical term
/// ([`ALTERNATIVE_CONVENTIONS`], either order).
pub fn alternative_conventions(a: &str, b: &str) -> bool {
    ALTERNATIVE_CONVENTIONS
        .iter()
        .any(|&(x, y)| (x == a && y == b) || (x == b && y == a))
}

/// Named presets of effect lists.
pub const PRESETS: [(&str, &[&str]); 5] = [
    (
        "seed",
        &[
            "spherical-spreading",
            "atmospheric-absorption",
            "ground-reflection",
            "doppler",
            "wind-trim",
        ],
    ),
    (
        "free-field",
        &[
            "spherical-spreading",
            "atmospheric-absorption",
            "doppler",
            "wind-trim",
        ],
    ),
    ("none", &[]),
    (
        "full",
        &[
            "spherical-spreading",
            "atmospheric-absorption",
            "ground-reflection",
            "doppler",
            "wind-trim",
            "transient-wake",
        ],
    ),
    // The propagation conventions of ECAC Doc 32 / NORAH2 (uniform absorption of the
    // ground's air, the guidance's ground term at 346.1 m/s, no Doppler): to reproduce a Doc
    // 32 tool's numbers.
    (
        "doc32",
        &["spherical-spreading", "doc32-absorption", "doc32-ground"],
    ),
];

/// An ordered list of effects: a model. Cloning shares the effects.
#[derive(Debug, Clone)]
pub struct EffectList {
    effects: Vec<Arc<dyn Effect>>,
}

impl EffectList {
    /// A list of the given effects, in order (for example an effect written outside the
    /// crate beside built-in ones); two effects of one name are refused.
    pub fn new(effects: Vec<Box<dyn Effect>>) -> Result<EffectList, EffectError> {
        let names: Vec<String> = effects.iter().map(|e| e.info().name).collect();
        for (i, n) in names.iter().enumerate() {
            if names[i + 1..].contains(n) {
                return Err(EffectError::Duplicate(n.clone()));
            }
        }
        Ok(EffectList {
            effects: effects.into_iter().map(Arc::from).collect(),
        })
    }

    /// Parses a comma-separated list of built-in effect names and presets (`seed`,
    /// `free-field`, `none`, `full` = `seed` + `transient-wake`), e.g. `seed`,
    /// `seed,-ground-reflection` (a leading `-` removes an effect),
    /// `spherical-spreading,doppler`; [`Registry::parse`] does the same over a registry
    /// with a user's effects.
    pub fn parse(spec: &str) -> Result<EffectList, EffectError> {
        Registry::builtin().parse(spec)
    }

    /// Whether this list is the one a database was built with: the same effects in the
    /// same order, at the stored versions and parameters.
    pub fn check_against(&self, stored: &[EffectInfo]) -> Result<(), EffectError> {
        let have = self.infos();
        let same = have.len() == stored.len()
            && have.iter().zip(stored).all(|(a, b)| {
                a.name == b.name && a.version == b.version && a.parameters == b.parameters
            });
        if same {
            return Ok(());
        }
        let list = |infos: &[EffectInfo]| {
            infos
                .iter()
                .map(|i| format!("{} v{}", i.name, i.version))
                .collect::<Vec<_>>()
                .join(",")
        };
        Err(EffectError::ListMismatch {
            stored: list(stored),
            given: list(&have),
        })
    }

    /// The seed tool's physics (preset `seed`).
    pub fn seed() -> EffectList {
        EffectList::parse("seed").expect("preset")
    }

    /// Names in order.
    pub fn names(&self) -> Vec<String> {
        self.effects.iter().map(|e| e.info().name).collect()
    }

    /// The straight-ray terms of the tabulated path kernel that carry this list, or `None`
    /// when an effect can only be evaluated by the exact kernel.
    pub fn tabulated_terms(&self) -> Option<TabulatedTerms> {
        let mut t = TabulatedTerms::default();
        for e in &self.effects {
            match e.path_tabulation() {
                PathTabulation::NotOnPath => {}
                PathTabulation::SphericalSpreading => t.spreading = true,
                PathTabulation::Absorption => t.absorption = true,
                PathTabulation::GroundReflection => t.ground = true,
                PathTabulation::Doppler => t.doppler = true,
                PathTabulation::ExactOnly => return None,
            }
        }
        Some(t)
    }

    /// True if the list holds the effect `name`.
    pub fn contains(&self, name: &str) -> bool {
        self.effects.iter().any(|e| e.info().name == name)
    }

    /// The effects.
    pub fn effects(&self) -> &[Arc<dyn Effect>] {
        &self.effects
    }

    /// Descriptions of every effect (stored in databases).
    pub fn infos(&self) -> Vec<EffectInfo> {
        self.effects.iter().map(|e| e.info()).collect()
    }

    /// The azimuth of the emission frame from H at `instant`, deg: the sum of every
    /// effect's [`Effect::emission_azimuth_offset_deg`] (0 for the seed's list).
    pub fn emission_azimuth_offset_deg(&self, instant: &KeyedInstant) -> f64 {
        self.effects
            .iter()
            .map(|e| e.emission_azimuth_offset_deg(instant))
            .sum()
    }

    /// The `fit:` effects of the list that are not fitted yet ([`fitted`]), in list order.
    pub fn unfitted(&self) -> Vec<Variable> {
        self.infos()
            .iter()
            .filter_map(|i| fitted::FittedSource::from_info(i).ok())
            .filter(|f| !f.is_fitted())
            .map(|f| f.variable)
            .collect()
    }

    /// This list with its `fit:` effects replaced by `fits` (same variables; the others
    /// kept in place).
    pub fn with_fitted(&self, fits: &[fitted::FittedSource]) -> EffectList {
        EffectList {
            effects: self
                .effects
                .iter()
                .map(|e| {
                    let name = e.info().name;
                    match fits.iter().find(|f| f.name() == name) {
                        Some(f) => Arc::new(f.clone()) as Arc<dyn Effect>,
                        None => e.clone(),
                    }
                })
                .collect(),
        }
    }

    /// The effects that change keys from the flight's history ([`Effect::adjusts_keys`]).
    pub fn history_effects(&self) -> Vec<String> {
        self.effects
            .iter()
            .filter(|e| e.adjusts_keys())
            .map(|e| e.info().name)
            .collect()
    }

    /// Trim options after every key-derivation effect has set its part.
    pub fn trim_options(&self) -> TrimOptions {
        let mut options = TrimOptions::default();
        for e in &self.effects {
            e.configure_trim(&mut options);
        }
        options
    }

    /// The keys of a flight at `times_s`: the quasi-steady trim with this list's trim
    /// options, then every effect's [`Effect::adjust_keys`] in list order. Ingest,
    /// footprints and validation all derive keys here.
    pub fn derive_keys(
        &self,
        context: &KeyContext,
        trajectory: &Trajectory,
        times_s: &[f64],
    ) -> Vec<KeyedInstant> {
        let options = self.trim_options();
        let schedule = context.schedule_for(&options);
        let mut instants: Vec<KeyedInstant> = times_s
            .iter()
            .map(|&t| {
                let state = trajectory.state_at(t);
                // A measured rotor speed takes precedence over the schedule (FORMAT.md).
                let trim = match trajectory
                    .measured_rotor_speed_rad_s(state.t_s)
                    .filter(|_| options.scheduled_rotor_speed)
                {
                    Some(w) => context.trim_at_rotor_speed(&state, options.use_wind, w),
                    None => context.trim_with(&state, &options, schedule.as_ref()),
                };
                KeyedInstant {
                    state,
                    trim,
                    keys: trim.keys,
                }
            })
            .collect();
        for e in &self.effects {
            e.adjust_keys(context, trajectory, &mut instants);
        }
        instants
    }

    /// The source-stage effects of the list prepared for one flight ([`source`]; empty when
    /// none acts there).
    pub fn source_correction(
        &self,
        context: &KeyContext,
        bands: &crate::acoustics::bands::BandGrid,
    ) -> Result<SourceCorrection, EffectError> {
        let mut prepared = Vec::new();
        for e in &self.effects {
            if let Some(p) = e.prepare_source(context, bands)? {
                prepared.push(p);
            }
        }
        Ok(SourceCorrection::new(prepared, bands.len()))
    }

    /// The propagation effects of the list prepared for one flight, as a [`Propagator`].
    pub fn propagator(&self, setup: &PropagationSetup) -> Result<Propagator, EffectError> {
        Ok(Propagator::new(self.prepare_propagation(setup)?, setup))
    }

    /// The propagation effects prepared for one flight, in application order.
    pub fn prepare_propagation(
        &self,
        setup: &PropagationSetup,
    ) -> Result<Vec<Box<dyn PreparedPropagation>>, EffectError> {
        let mut prepared = Vec::new();
        for e in &self.effects {
            if let Some(p) = e.prepare_propagation(setup)? {
                prepared.push(p);
            }
        }
        prepared.sort_by_key(|p| p.order());
        Ok(prepared)
    }
}

/// The effects of the catalog that act through `variable` (for diagnosis).
pub fn effects_acting_through(variable: Variable) -> Vec<String> {
    Registry::builtin().acting_through(variable)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ray_sag_is_the_sagitta_of_the_circular_ray_over_the_height() {
        // A linear profile's ray is a circle of radius R = c0 / g; the exact sagitta of a
        // chord r_h is R - sqrt(R^2 - r_h^2 / 4), which the first-order r_h^2 / (8R) meets
        // to O((r_h / R)^2).
        let (c0, h) = (340.0, 100.0);
        for &(g, r_h) in &[(0.02, 500.0), (0.05, 1000.0), (-0.03, 800.0)] {
            let radius = c0 / f64::abs(g);
            let exact = radius - (radius * radius - r_h * r_h / 4.0).sqrt();
            let sag = ray_sag(r_h, h, c0, g);
            assert!(
                sag.signum() == g.signum(),
                "downward refraction is positive"
            );
            let rel = (sag.abs() * h - exact) / exact;
            assert!(
                rel.abs() < 0.5 * (r_h / radius).powi(2),
                "g {g}, r {r_h}: {rel}"
            );
        }
        // Straight rays without a gradient; invalid geometry is NaN.
        assert_eq!(ray_sag(1000.0, h, c0, 0.0), 0.0);
        assert!(ray_sag(1000.0, 0.0, c0, 0.02).is_nan());
        assert!(ray_sag(-1.0, h, c0, 0.02).is_nan());
        assert!(ray_sag(1000.0, h, f64::NAN, 0.02).is_nan());
    }

    #[test]
    fn effective_gradient_is_the_thermal_and_the_power_law_shear_term() {
        // c = sqrt(gamma R T): dc/dz = c/(2T) dT/dz, checked by a finite difference.
        let (t0, lapse) = (288.15, 0.01);
        let c = crate::constants::speed_of_sound_m_s;
        let dz = 1e-3;
        let fd = (c(t0 + lapse * dz) - c(t0 - lapse * dz)) / (2.0 * dz);
        let g = effective_sound_speed_gradient_per_s(c(t0), t0, lapse, 0.0, 0.0, 50.0);
        assert!((g - fd).abs() < 1e-9, "{g} vs {fd}");
        // u(z) = u_ref (z / z_ref)^p: du/dz = p u(z) / z, again by a finite difference.
        let (p, u_ref, z_ref, z) = (0.2, 5.0, 10.0, 60.0);
        let u = |z: f64| u_ref * (z / z_ref).powf(p);
        let fd = (u(z + dz) - u(z - dz)) / (2.0 * dz);
        let g = effective_sound_speed_gradient_per_s(340.0, t0, 0.0, p, u(z), z);
        assert!((g - fd).abs() < 1e-9, "{g} vs {fd}");
        assert_eq!(
            effective_sound_speed_gradient_per_s(340.0, t0, 0.0, p, 5.0, 0.0),
            0.0
        );
    }

    #[test]
    fn the_tabulated_kernel_carries_what_each_effect_declares() {
        let all = TabulatedTerms {
            spreading: true,
            absorption: true,
            ground: true,
            doppler: true,
        };
        assert_eq!(EffectList::seed().tabulated_terms(), Some(all));
        // Key-only effects stay on the tabulated kernel; a refracted ray does not.
        let full = EffectList::parse("seed,transient-wake").unwrap();
        assert_eq!(full.tabulated_terms(), Some(all));
        assert_eq!(
            EffectList::parse("wind-trim").unwrap().tabulated_terms(),
            Some(TabulatedTerms::default())
        );
        let refracted = EffectList::parse("seed,wind-refraction").unwrap();
        assert_eq!(refracted.tabulated_terms(), None);
    }

    #[test]
    fn presets_and_removal() {
        let l = EffectList::parse("seed,-ground-reflection").unwrap();
        assert!(!l.contains("ground-reflection") && l.contains("doppler"));
        assert!(l.trim_options().use_wind);
        assert!(
            !EffectList::parse("spherical-spreading")
                .unwrap()
                .trim_options()
                .use_wind
        );
        assert!(matches!(
            EffectList::parse("seed,fountain"),
            Err(EffectError::Unknown { .. })
        ));
        assert!(matches!(
            EffectList::parse("doppler,doppler"),
            Err(EffectError::Duplicate(_))
        ));
    }

    #[test]
    fn catalog_names_are_unique_and_described() {
        let infos: Vec<_> = catalog().iter().map(|e| e.info()).collect();
        for (i, a) in infos.iter().enumerate() {
            assert!(!a.description.is_empty() && !a.reference.is_empty());
            assert!(infos[i + 1..].iter().all(|b| b.name != a.name));
        }
        assert_eq!(Variable::WindAlongPath.name(), "wind-along-path");
        assert!(
            effects_acting_through(Variable::GroundType).contains(&"ground-reflection".to_string())
        );
    }
}
