//! One virtual flyover, from its plan to its `flight.toml`, `track.csv` and `levels.csv`
//! content: conditions, hub path, rotor state history, emission field, propagation with the
//! truth physics, frames in reception time, realism.
//!
//! Propagation per (microphone, fine emission instant), with the foundation's physics:
//! spherical spreading `20 lg r` (or the ray tube of [`crate::rays`]), ISO 9613-1 absorption
//! integrated over the height profile ([`AbsorptionTable`], the same tables as the
//! `atmospheric-absorption` effect), ground reflection of the microphone's ground and height
//! ([`GroundBandModel`], the `ground-reflection` physics), Doppler `D = 1/(1 − V·s)` with the
//! energy-preserving band re-mapping ([`remap_levels_db`]), and the reception time
//! `t = τ + travel time`. Each `levels.csv` row is the Leq over `[t − frame_s/2, t +
//! frame_s/2)` of the received energy history, which is integrated piecewise-linearly in
//! reception time.

use crate::field::{EmissionField, select_nodes};
use crate::kinematics::hub_path;
use crate::rays::{Medium, eigenray, shadow_band_attenuation_db, straight_guess};
use crate::spec::{CampaignSpec, FlyoverPlan};
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::acoustics::doppler::remap_levels_db;
use hemiprint::acoustics::ground::{GroundBandModel, GroundGeometry};
use hemiprint::campaign::{Flight, Levels};
use hemiprint::domain::{Atmosphere, Helicopter, Microphone, TrackSample, Wind};
use hemiprint::effects::atmospheric_absorption::AbsorptionTable;
use hemiprint::flight::trim;
use hemiprint::source::{RotorOperatingState, StateHistory, StateSample};
use nalgebra::{Vector2, Vector3};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rotor_radiation::emission::{HelicopterSources, SourceOptions};

/// Fine emission step of the propagation and the state history, s.
pub const EMISSION_STEP_S: f64 = 0.1;
/// The ground term is computed every this many fine instants and interpolated in between.
pub const GROUND_EVERY: usize = 5;
/// Frames kept on each side of the audible part, beyond the first and last audible frame.
pub const MARGIN_FRAMES: usize = 2;

/// Why a flyover cannot be simulated.
#[derive(Debug, thiserror::Error)]
pub enum SimulationError {
    /// The source physics refused an input (for example a near-sonic direction).
    #[error("flyover {flight}: source physics: {source}")]
    Source {
        /// Flyover id.
        flight: String,
        /// The error.
        source: hemiprint::source::SourceError,
    },
    /// A microphone's ground cannot be modelled.
    #[error("flyover {flight}: ground model: {reason}")]
    Ground {
        /// Flyover id.
        flight: String,
        /// Why.
        reason: String,
    },
    /// The path is too short to simulate.
    #[error("flyover {flight}: path has {samples} samples, need at least 20")]
    ShortPath {
        /// Flyover id.
        flight: String,
        /// Samples.
        samples: usize,
    },
}

/// Everything shared by all flyovers of a campaign.
pub struct Context {
    /// The spec.
    pub spec: CampaignSpec,
    /// The helicopter written to the campaign.
    pub helicopter: Helicopter,
    /// Its noise sources.
    pub sources: HelicopterSources,
    /// The band grid.
    pub bands: BandGrid,
    /// The microphones.
    pub microphones: Vec<Microphone>,
    /// Per-microphone calibration offsets (the `mic-calibration` truth), dB.
    pub calibration_db: Vec<f64>,
    /// Source resolution.
    pub source_options: SourceOptions,
    /// Forward shaft tilt, rad.
    pub shaft_tilt_rad: f64,
    /// Do not call the source (all emitted levels 0 dB): counts the work of a spec.
    pub count_only: bool,
}

/// Standard normal deviate (Box-Muller), deterministic from `rng`.
pub fn normal(rng: &mut ChaCha8Rng) -> f64 {
    let u1: f64 = rng.random::<f64>().max(1e-300);
    let u2: f64 = rng.random::<f64>();
    (-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()
}

fn uniform(rng: &mut ChaCha8Rng, range: [f64; 2]) -> f64 {
    range[0] + (range[1] - range[0]) * rng.random::<f64>()
}

/// The random stream of flyover `index` (0-based) for `seed`: identical whatever the thread
/// count or the order flyovers are simulated in.
pub fn flyover_rng(seed: u64, index: u64) -> ChaCha8Rng {
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    rng.set_stream(index + 1);
    rng
}

/// The conditions of one flyover.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Conditions {
    /// Mass, kg.
    pub mass_kg: f64,
    /// The atmosphere written to flight.toml.
    pub written: Atmosphere,
    /// The atmosphere the sound really travelled through (`humidity-drift`).
    pub truth: Atmosphere,
    /// The wind.
    pub wind: Wind,
    /// Per-flight level offset, dB.
    pub flight_offset_db: f64,
}

/// Draws the conditions of a flyover from the spec's `[conditions]` ranges.
pub fn draw_conditions(spec: &CampaignSpec, rng: &mut ChaCha8Rng) -> Conditions {
    draw_conditions_from(spec, &spec.conditions, rng)
}

/// Draws the conditions of a flyover from the ranges `c` (`[conditions]`, or a test day's
/// overrides of them, [`crate::spec::Day`]); the draws are the same, in the same order,
/// whichever ranges are given. The pressure is `101.325 + 1.0 N(0, 1)` kPa unless
/// `c.pressure_kpa` gives a range; then it is drawn from that range with one more uniform
/// deviate taken after all the others, so every other condition is still the same draw.
pub fn draw_conditions_from(
    spec: &CampaignSpec,
    c: &crate::spec::Conditions,
    rng: &mut ChaCha8Rng,
) -> Conditions {
    let round = |x: f64, step: f64| (x / step).round() * step;
    let mut written = Atmosphere {
        temperature_c: round(uniform(rng, c.temperature_c), 0.1),
        relative_humidity_pct: round(uniform(rng, c.humidity_pct), 0.1),
        pressure_kpa: round(101.325 + 1.0 * normal(rng), 0.001),
        temperature_lapse_k_per_m: round(uniform(rng, c.lapse_k_per_m), 0.0001),
    };
    let drift = spec.truth.humidity_drift_pct * normal(rng);
    let mut truth = Atmosphere {
        relative_humidity_pct: (written.relative_humidity_pct + drift).clamp(5.0, 100.0),
        ..written
    };
    let wind = Wind {
        speed_m_s: round(uniform(rng, c.wind_speed_m_s), 0.1),
        from_deg: round(uniform(rng, c.wind_from_deg), 1.0).rem_euclid(360.0),
        reference_height_m: c.wind_reference_height_m,
        shear_exponent: round(uniform(rng, c.shear_exponent), 0.01),
    };
    let mass_kg = round(uniform(rng, c.mass_kg), 1.0);
    let flight_offset_db = spec.realism.flight_scatter_db * normal(rng);
    if let Some(range) = c.pressure_kpa {
        written.pressure_kpa = round(uniform(rng, range), 0.001);
        truth.pressure_kpa = written.pressure_kpa;
    }
    Conditions {
        mass_kg,
        written,
        truth,
        wind,
        flight_offset_db,
    }
}

/// In-plane sideslip of the air-relative velocity in the TPP (source convention: angle from
/// the projection of H1 to the in-plane velocity, positive towards H2), rad.
fn tpp_sideslip_rad(n_body: &Vector3<f64>, v_air_body: &Vector3<f64>) -> f64 {
    let n = n_body.normalize();
    let p = v_air_body - n * v_air_body.dot(&n);
    let f = Vector3::x() - n * n.x;
    if p.norm() < 1e-6 || f.norm() < 1e-9 {
        return 0.0;
    }
    let f = f.normalize();
    let side = -n.cross(&f);
    p.dot(&side).atan2(p.dot(&f))
}

/// Extra tail-rotor level in sideslip (the `sideslip` truth), dB: the fenestron ingests the
/// fuselage's and tail boom's separated wake when the air comes from the side, modelled as
/// `10 lg(1 + (β/β0)²)` with `β0` = 10° (a documented simple model, not a fit), and the
/// fuselage shields the fan from the windward side by up to 3 dB (`−3 |sin β| max(0, −e·ĥ)`
/// with `ĥ` the unit H2 direction towards the side the air comes from).
pub fn sideslip_tail_delta_db(sideslip_rad: f64, e_body: &Vector3<f64>) -> f64 {
    let beta0 = 10f64.to_radians();
    let ingest = 10.0 * (1.0 + (sideslip_rad / beta0).powi(2)).log10();
    // Air from the right (β > 0 in the source's convention means the in-plane velocity has
    // a +H2 component, i.e. the air arrives from +H2... the hub moves towards +H2).
    let windward = Vector3::new(0.0, sideslip_rad.signum(), 0.0);
    let shield = -3.0 * sideslip_rad.sin().abs() * (-e_body.normalize().dot(&windward)).max(0.0);
    ingest + shield
}

/// Density altitude `h_ρ` of air of density `ρ` (kg m⁻³), m: the height in the ISA
/// troposphere (ISO 2533:1975: `T0` = 288.15 K, `ρ0` = 1.225 kg m⁻³, lapse `L` = 0.0065
/// K/m) whose standard density is `ρ`, `h_ρ = (T0/L) (1 − (ρ/ρ0)^(1/(g/(R L) − 1)))`.
pub fn density_altitude_m(density_kg_m3: f64) -> f64 {
    use hemiprint::constants::{GAS_CONSTANT_DRY_AIR_J_KG_K, STANDARD_GRAVITY_M_S2};
    let (t0, l, rho0) = (288.15, 0.0065, 1.225);
    let exponent = STANDARD_GRAVITY_M_S2 / (GAS_CONSTANT_DRY_AIR_J_KG_K * l) - 1.0;
    (t0 / l) * (1.0 - (density_kg_m3 / rho0).powf(1.0 / exponent))
}

/// Main-rotor speed `Ω` of the `rotor-speed-per-km` truth, rad/s: the nominal speed
/// `Ω_nom` (the one the campaign states) scheduled linearly with the density altitude,
/// `Ω = Ω_nom (1 + k h_ρ / 1000 m)`, clamped to ±10 % of nominal. Light helicopters'
/// engine controls (the EC135's among them) schedule the rotor speed with density altitude
/// (and airspeed) to keep the blade loading and the tip Mach number in bounds; this is a
/// simple documented model of that schedule, not a fit to a flight manual. Through `Ω`
/// the truth's thrust coefficient, advance ratio, inflow, tip Mach number and blade
/// passage frequency all change, while the campaign files state the nominal speed.
pub fn scheduled_rotor_speed_rad_s(nominal_rad_s: f64, density_kg_m3: f64, per_km: f64) -> f64 {
    let factor = (1.0 + per_km * density_altitude_m(density_kg_m3) / 1000.0).clamp(0.9, 1.1);
    nominal_rad_s * factor
}

/// Time constant of the `wake-memory` truth's lag, s.
pub const WAKE_MEMORY_TIME_S: f64 = 2.0;

/// First-order lag `ᾱ` of the α_TPP history `alpha` (any unit) sampled at `times_s`, with
/// time constant `tau_s`: `dᾱ/dt = (α − ᾱ)/τ`, `ᾱ(t0) = α(t0)` (the flight was steady
/// before its record), integrated exactly for a piecewise-constant input,
/// `ᾱ_i = ᾱ_{i−1} + (1 − e^{−Δt/τ}) (α_i − ᾱ_{i−1})`.
pub fn lagged_history(times_s: &[f64], alpha: &[f64], tau_s: f64) -> Vec<f64> {
    let mut out = Vec::with_capacity(alpha.len());
    for (i, &a) in alpha.iter().enumerate() {
        let prev = match out.last() {
            None => a,
            Some(&p) => p + (1.0 - (-(times_s[i] - times_s[i - 1]) / tau_s).exp()) * (a - p),
        };
        out.push(prev);
    }
    out
}

/// Change of the main rotor's emission by the `wake-memory` truth, dB:
/// `ΔL = G (ᾱ − α)` with `α`, `ᾱ` the present α_TPP and its lag over the last
/// [`WAKE_MEMORY_TIME_S`] ([`lagged_history`]), in degrees, and `G` in dB per degree. The
/// tip vortices a blade meets were shed over the preceding revolutions, where the disk's
/// inflow put them then, so the impulsive loading answers an α_TPP between the present
/// one and the recent past; the quasi-steady wake (and the model's quasi-steady key)
/// answers the present one. A simple documented model, not a fit (it stands in for a
/// longer wake memory than FRAME-D's convection of the last few revolutions): zero in
/// steady flight, negative while α_TPP rises (a pitch-up, a deceleration), positive while
/// it falls. Applied to all of the main rotor's emission (the field does not separate BVI).
pub fn wake_memory_delta_db(alpha_deg: f64, lagged_deg: f64, db_per_deg: f64) -> f64 {
    db_per_deg * (lagged_deg - alpha_deg)
}

/// The pilot's sideslip of flyover `index` (the `sideslip-scatter` truth), rad: a normal
/// deviate of standard deviation `scatter_deg` from a stream of its own (so the flyover's
/// other random draws stay the same), 0 when off.
pub fn pilot_sideslip_rad(seed: u64, index: usize, scatter_deg: f64) -> f64 {
    if scatter_deg <= 0.0 {
        return 0.0;
    }
    let mut rng = flyover_rng(seed, (1u64 << 62) + index as u64);
    (scatter_deg * normal(&mut rng)).to_radians()
}

/// The fuselage pitch offset of flyover `index` (the `cg-pitch-scatter-deg` truth), rad,
/// positive nose up: a normal deviate of standard deviation `scatter_deg` from a stream of
/// its own (the flyover's other draws stay the same), 0 when off. A centre-of-gravity
/// offset `Δx` (fuel, crew, ballast) pitches the fuselage by about `atan(Δx / h)`, `h` the
/// hub height above the CG, at the same rotor state: the thrust and the TPP are set by the
/// force balance, the hingeless hub's moment and the flapping relative to the shaft take
/// up the difference (the seed tool notes that a wrong CG offsets θ by about 3°). The
/// campaign writes the real pitch and states no CG.
pub fn cg_pitch_offset_rad(seed: u64, index: usize, scatter_deg: f64) -> f64 {
    if scatter_deg <= 0.0 {
        return 0.0;
    }
    let mut rng = flyover_rng(seed, (1u64 << 60) + index as u64);
    (scatter_deg * normal(&mut rng)).to_radians()
}

/// Change of the main rotor's level by the fuselage's shielding when the fuselage is
/// pitched by `pitch_offset_rad` (nose up) from its trim attitude relative to the TPP (the
/// `cg-pitch-scatter-deg` truth), dB, towards the body-frame emission direction `e_body`
/// (x forward, y right, z down).
///
/// The cabin and the tail boom below the disk shadow part of the rotor's sources from the
/// directions below them: the boom the rear of the disk for directions down and aft, the
/// cabin the front for directions down and forward. Nose down (Δθ < 0, forward CG) the
/// boom rises towards the rear blades and the cabin nose drops away from the front ones,
/// so the aft shadow deepens and the forward one weakens; nose up the reverse. Per degree
/// of offset the change is [`SHIELDING_AFT_DB_PER_DEG`] in the aft lobe
/// `w_a = 2 max(0, −e_x) max(0, e_z) exp(−(e_y/0.5)²)` and [`SHIELDING_FORWARD_DB_PER_DEG`]
/// in the forward lobe `w_f = 2 max(0, e_x) max(0, e_z) exp(−(e_y/0.7)²)` (both 1 at 45°
/// below the fuselage in its plane of symmetry, 0 above it and sideways), at most
/// [`SHIELDING_MAX_DB`] either way:
/// `ΔL = clamp(Δθ° (K_a w_a − K_f w_f), ±L_max)`. The shielding at the trim attitude is
/// taken as part of the source's directivity (zero here: this generator's source has no
/// fuselage), so the effect is zero at zero offset. A simple documented model, not a fit:
/// the shadow of a body under a distributed source, sized to change the level below the
/// fuselage by a few dB for a few degrees of offset (the magnitude is not measured here).
pub fn fuselage_shielding_delta_db(e_body: &Vector3<f64>, pitch_offset_rad: f64) -> f64 {
    if pitch_offset_rad == 0.0 {
        return 0.0;
    }
    let e = e_body.normalize();
    let below = e.z.max(0.0);
    let aft = 2.0 * (-e.x).max(0.0) * below * (-(e.y / 0.5).powi(2)).exp();
    let fwd = 2.0 * e.x.max(0.0) * below * (-(e.y / 0.7).powi(2)).exp();
    let deg = pitch_offset_rad.to_degrees();
    (deg * (SHIELDING_AFT_DB_PER_DEG * aft - SHIELDING_FORWARD_DB_PER_DEG * fwd))
        .clamp(-SHIELDING_MAX_DB, SHIELDING_MAX_DB)
}

/// Change of the aft shadow per degree of fuselage pitch offset (nose up: less shadow),
/// dB/deg ([`fuselage_shielding_delta_db`]).
pub const SHIELDING_AFT_DB_PER_DEG: f64 = 1.0;
/// Change of the forward shadow per degree of fuselage pitch offset (nose up: more
/// shadow), dB/deg ([`fuselage_shielding_delta_db`]).
pub const SHIELDING_FORWARD_DB_PER_DEG: f64 = 0.5;
/// Largest change of the fuselage shielding, dB ([`fuselage_shielding_delta_db`]).
pub const SHIELDING_MAX_DB: f64 = 6.0;

/// The SAE AIR 5662 (2006) lateral attenuation `Λ(β, ℓ) = G(ℓ) Λ(β) / 10.86`, dB, at
/// elevation `β` (degrees) and lateral distance `ℓ` (m): `G(ℓ) = 11.83 (1 − e^{−0.00274 ℓ})`
/// up to 914 m and 10.86 beyond, `Λ(β) = 1.137 − 0.0229 β + 9.72 e^{−0.142 β}` up to 50° and
/// 0 above (the empirical attenuation of sideline aircraft noise over grass by ground,
/// refraction and scattering).
pub fn air5662_lateral_attenuation_db(elevation_deg: f64, lateral_m: f64) -> f64 {
    let l = lateral_m.max(0.0);
    let g = if l <= 914.0 {
        11.83 * (1.0 - (-0.00274 * l).exp())
    } else {
        10.86
    };
    let b = elevation_deg.max(0.0);
    let lambda = if b <= 50.0 {
        1.137 - 0.0229 * b + 9.72 * (-0.142 * b).exp()
    } else {
        0.0
    };
    g * lambda.max(0.0) / 10.86
}

/// Extra attenuation of a path by the flight's temperature profile (the
/// `lapse-lateral-attenuation` truth), dB: `s Λ(β, ℓ) clamp((L_std − L)/0.01 K/m, −1, 1)`
/// with `Λ` [`air5662_lateral_attenuation_db`] at the straight path's elevation above the
/// microphone's ground and the horizontal distance, `L` the flight's lapse rate (K/m,
/// written in the campaign), `L_std` = −0.0065 K/m and `s` the truth's scale. A lapse
/// steeper than standard (a sunny afternoon's unstable, upward-refracting air with strong
/// convective turbulence) attenuates low paths more, an inversion (a calm morning's
/// downward refraction) less; the sideline attenuation of AIR 5662 is the mean of such
/// weather. The truth's straight rays and ground reflection stand for the standard lapse,
/// where this is zero. A simple documented model, not a fit.
pub fn lapse_excess_attenuation_db(
    scale: f64,
    lapse_k_per_m: f64,
    elevation_deg: f64,
    lateral_m: f64,
) -> f64 {
    if scale == 0.0 {
        return 0.0;
    }
    scale
        * convective_weather_index(lapse_k_per_m)
        * air5662_lateral_attenuation_db(elevation_deg, lateral_m)
}

/// The convective weather index of a flight's lapse rate `L`, K/m:
/// `w = clamp((L_std − L)/0.01 K/m, −1, 1)`, `L_std` = −0.0065 K/m: +1 for a sunny
/// afternoon's superadiabatic surface layer (strong convective turbulence), −1 for a calm
/// morning's inversion (turbulence suppressed), 0 for the standard atmosphere.
pub fn convective_weather_index(lapse_k_per_m: f64) -> f64 {
    ((STANDARD_LAPSE_K_PER_M - lapse_k_per_m) / 0.01).clamp(-1.0, 1.0)
}

/// Factor on the main rotor's tip-vortex core growth `C_v` (Beddoes Eq. 14, the
/// `turbulent-core-growth` truth): `exp(s w)`, `w` [`convective_weather_index`] of the
/// flight's lapse rate, `s` the truth's scale. The core of a tip vortex grows by an eddy
/// viscosity `δ ν` (Squire 1965; Bhagwat & Leishman, J. AHS 46(2), 2001, fit `δ` to
/// measured cores); ambient turbulence adds to it, so a turbulent day's vortices are
/// fatter where they meet the following blades and their BVI weaker, a calm morning's
/// thinner and their BVI sharper. The files state the lapse rate, not the turbulence.
/// A simple documented model, not a fit; 1 when `s` = 0.
pub fn turbulent_core_growth_factor(scale: f64, lapse_k_per_m: f64) -> f64 {
    (scale * convective_weather_index(lapse_k_per_m)).exp()
}

/// The standard lapse rate (ISO 2533), K/m, where [`lapse_excess_attenuation_db`] is zero.
pub const STANDARD_LAPSE_K_PER_M: f64 = -0.0065;

/// Effective flow resistivity of the grass under flyover `index`, kPa s m⁻² (the
/// `grass-resistivity-scatter` truth): the campaign's `grass` value `σ_g` times
/// `exp(s N(0, 1))`, the deviate from a stream of its own. Soil moisture changes the
/// grass's flow resistivity between test days and hours (after rain, dew, drying; Embleton,
/// Piercy and Daigle 1983 measured grass from 150 to 300 kPa s m⁻² and more), while the
/// campaign files state one `grass`; a simple documented model, not a fit. `σ_g` when
/// `s` = 0.
pub fn flight_grass_resistivity_kpa_s_m2(seed: u64, index: usize, scatter: f64) -> f64 {
    let grass = hemiprint::domain::Ground::Grass.flow_resistivity_kpa_s_m2();
    if scatter <= 0.0 {
        return grass;
    }
    let mut rng = flyover_rng(seed, (1u64 << 61) + index as u64);
    grass * (scatter * normal(&mut rng)).exp()
}

/// The helicopter a flyover really flew: the campaign's with the rotor speed of the
/// `rotor-speed-per-km` schedule at the density of the flight's atmosphere at the height
/// of its centre passage (the campaign's own when the schedule is off).
pub fn flown_helicopter(ctx: &Context, plan: &FlyoverPlan, conditions: &Conditions) -> Helicopter {
    let per_km = ctx.spec.truth.rotor_speed_per_km;
    let mut h = ctx.helicopter.clone();
    if per_km != 0.0 {
        let rho =
            hemiprint::flight::air_density_at_height_kg_m3(&conditions.truth, plan.path.height_m);
        h.rotor_speed_rad_s = scheduled_rotor_speed_rad_s(h.rotor_speed_rad_s, rho, per_km);
    }
    h
}

/// One path's propagation result.
#[derive(Debug, Clone)]
struct Path {
    travel_s: f64,
    length_m: f64,
    spreading_db: f64,
    doppler: f64,
    direction_ground: Vector3<f64>,
    /// Excess attenuation per band of the acoustic shadow (no eigenray), dB; empty when
    /// lit or without the truth's refraction ([`crate::rays::shadow_band_attenuation_db`]).
    shadow_db: Vec<f64>,
}

/// The truth of a flyover before its acoustics ([`flyover_truth`]).
pub struct FlyoverTruth {
    /// Its conditions, drawn from its plan's ranges.
    pub conditions: Conditions,
    /// The wind its trim sees (none without the truth's `wind-trim`).
    pub trim_wind: Wind,
    /// Its exact hub path.
    pub path: crate::kinematics::HubPath,
    /// The flyover's random stream after the condition draws (the simulation goes on
    /// from it).
    pub rng: ChaCha8Rng,
    /// The helicopter it really flew ([`flown_helicopter`]).
    pub helicopter: Helicopter,
}

/// The conditions and exact hub path of flyover `index` with plan `plan`, as
/// [`simulate_flyover`] draws and flies them.
pub fn flyover_truth(ctx: &Context, plan: &FlyoverPlan, index: usize) -> FlyoverTruth {
    let spec = &ctx.spec;
    let mut rng = flyover_rng(spec.seed, index as u64);
    let conditions = draw_conditions_from(spec, &plan.conditions, &mut rng);
    let trim_wind = if spec.truth.wind_trim {
        conditions.wind
    } else {
        Wind::default()
    };
    let helicopter = flown_helicopter(ctx, plan, &conditions);
    let path = hub_path(
        &plan.path,
        &helicopter,
        conditions.mass_kg,
        &conditions.truth,
        &trim_wind,
        ctx.shaft_tilt_rad,
        spec.truth.sideslip,
        pilot_sideslip_rad(spec.seed, index, spec.truth.sideslip_scatter_deg),
        cg_pitch_offset_rad(spec.seed, index, spec.truth.cg_pitch_scatter_deg),
    );
    FlyoverTruth {
        conditions,
        trim_wind,
        path,
        rng,
        helicopter,
    }
}

/// Simulates flyover `index` of the spec.
pub fn simulate_flyover(
    ctx: &Context,
    plan: &FlyoverPlan,
    index: usize,
) -> Result<Flight, SimulationError> {
    let spec = &ctx.spec;
    let truth = &spec.truth;
    let FlyoverTruth {
        conditions: cond,
        trim_wind,
        path,
        mut rng,
        helicopter,
    } = flyover_truth(ctx, plan, index);
    let scheduled_sources;
    let sources = if helicopter.rotor_speed_rad_s == ctx.helicopter.rotor_speed_rad_s {
        &ctx.sources
    } else {
        scheduled_sources = HelicopterSources::of(&helicopter);
        &scheduled_sources
    };
    let pitch_offset = cg_pitch_offset_rad(spec.seed, index, truth.cg_pitch_scatter_deg);
    let fine_every = (EMISSION_STEP_S / crate::kinematics::STEP_S).round() as usize;
    let states: Vec<_> = path.states.iter().step_by(fine_every).copied().collect();
    if states.len() < 20 {
        return Err(SimulationError::ShortPath {
            flight: plan.id.clone(),
            samples: states.len(),
        });
    }
    let times: Vec<f64> = states.iter().map(|s| s.t_s).collect();
    // Rotor operating states from the trim.
    let mut rotor: Vec<RotorOperatingState> = states
        .iter()
        .map(|s| {
            let tr = trim(&helicopter, cond.mass_kg, &cond.truth, Some(&trim_wind), s);
            let to_body = s.attitude.ground_to_body();
            let n_body = to_body * tr.tpp_normal;
            let v_body = to_body * tr.air_velocity_m_s;
            let c = cond.truth.speed_of_sound_m_s_at(s.position_m.z.max(0.0));
            RotorOperatingState {
                thrust_n: tr.thrust_n.norm(),
                advance_ratio: tr.keys.advance_ratio.clamp(0.0, 0.59),
                tpp_angle_of_attack_rad: tr.keys.alpha_tpp_deg.to_radians(),
                inflow_ratio: tr.inflow_ratio,
                density_kg_m3: tr.density_kg_m3,
                speed_of_sound_m_s: c,
                tpp_pitch_rate_rad_s: 0.0,
                tpp_roll_rate_rad_s: 0.0,
                tpp_normal_body: n_body,
                sideslip_rad: tpp_sideslip_rad(&n_body, &v_body),
            }
        })
        .collect();
    // TPP rates: the fuselage pitch and roll follow the TPP (constant shaft tilt). They
    // choose the emission nodes whether or not the truth has the transient wake, so that
    // the truths with and without it share their nodes and differ by the wake alone (with
    // the rates only in the wake's truth, a manoeuvre got more nodes there, and the two
    // truths' interpolations differed by up to 1.5 dB rms of SEL; docs/decisions.md, hidden-transient-wake).
    let n = states.len();
    for (i, r) in rotor.iter_mut().enumerate() {
        let (a, b) = (i.saturating_sub(1), (i + 1).min(n - 1));
        let dt = times[b] - times[a];
        r.tpp_pitch_rate_rad_s = (states[b].attitude.pitch_rad - states[a].attitude.pitch_rad) / dt;
        r.tpp_roll_rate_rad_s = (states[b].attitude.roll_rad - states[a].attitude.roll_rad) / dt;
    }
    let tol = spec.speed;
    let nodes = select_nodes(&times, &rotor, &tol);
    if !truth.transient_wake {
        // The quasi-steady truth: its wake does not see the rates.
        for r in &mut rotor {
            r.tpp_pitch_rate_rad_s = 0.0;
            r.tpp_roll_rate_rad_s = 0.0;
        }
    }
    let history = StateHistory::new(
        times
            .iter()
            .zip(&rotor)
            .map(|(&time_s, &state)| StateSample { time_s, state })
            .collect(),
    )
    .map_err(|source| SimulationError::Source {
        flight: plan.id.clone(),
        source,
    })?;
    // The wake-memory truth's change of the main rotor's emission per fine instant, dB.
    let memory_db: Vec<f64> = if truth.wake_memory_db_per_deg > 0.0 {
        let alpha: Vec<f64> = rotor
            .iter()
            .map(|r| r.tpp_angle_of_attack_rad.to_degrees())
            .collect();
        let lagged = lagged_history(&times, &alpha, WAKE_MEMORY_TIME_S);
        alpha
            .iter()
            .zip(&lagged)
            .map(|(a, l)| wake_memory_delta_db(*a, *l, truth.wake_memory_db_per_deg))
            .collect()
    } else {
        vec![0.0; rotor.len()]
    };
    let mut options = ctx.source_options.clone();
    options.dynamic_wake = truth.transient_wake;
    options.wake.core_growth *= turbulent_core_growth_factor(
        truth.turbulent_core_growth,
        cond.truth.temperature_lapse_k_per_m,
    );

    // Propagation geometry per microphone and instant.
    let medium = Medium {
        atmosphere: cond.truth,
        wind: cond.wind,
    };
    let nb = ctx.bands.len();
    let band_mid_hz = ctx.bands.exact_mid_hz();
    let mut paths: Vec<Vec<Path>> = Vec::with_capacity(ctx.microphones.len());
    for mic in &ctx.microphones {
        let x_mic = mic.position_m();
        let mut guess: Option<Vector2<f64>> = None;
        let mut per = Vec::with_capacity(states.len());
        for s in &states {
            let src = s.position_m;
            let d = x_mic - src;
            let r = d.norm().max(1.0);
            let e = d / r;
            let c_mean = cond
                .truth
                .speed_of_sound_m_s_at(0.5 * (src.z + x_mic.z).max(0.0));
            let straight = Path {
                travel_s: r / c_mean,
                length_m: r,
                spreading_db: 20.0 * r.log10(),
                doppler: 1.0 / (1.0 - (s.velocity_m_s.dot(&e) / c_mean).clamp(-0.95, 0.95)),
                direction_ground: e,
                shadow_db: Vec::new(),
            };
            let p = if truth.wind_refraction {
                let g = guess.unwrap_or_else(|| straight_guess(&src, &x_mic));
                match eigenray(&medium, &src, &x_mic, g) {
                    Some(ray) => {
                        guess = Some(ray.launch_rad);
                        Path {
                            travel_s: ray.travel_time_s,
                            length_m: ray.path_length_m,
                            spreading_db: ray.spreading_loss_db,
                            doppler: 1.0
                                / (1.0 - s.velocity_m_s.dot(&ray.slowness_source)).max(0.05),
                            direction_ground: ray.launch_wave_normal,
                            shadow_db: Vec::new(),
                        }
                    }
                    None => {
                        guess = None;
                        // Shadow: the straight path, with the diffracted field's
                        // excess attenuation per band past the limiting ray.
                        Path {
                            shadow_db: shadow_band_attenuation_db(
                                &medium,
                                &src,
                                &x_mic,
                                &band_mid_hz,
                            ),
                            ..straight
                        }
                    }
                }
            } else {
                straight
            };
            per.push(p);
        }
        paths.push(per);
    }

    // Emission field on the directions the microphones need.
    let directions: Vec<Vec<Option<Vector3<f64>>>> = paths
        .iter()
        .map(|per| {
            per.iter()
                .zip(&states)
                .map(|(p, s)| Some(s.attitude.ground_to_body() * p.direction_ground))
                .collect()
        })
        .collect();
    let field = EmissionField::build(
        sources,
        &history,
        &times,
        &nodes,
        &directions,
        &ctx.bands,
        &options,
        tol.cell_deg,
        ctx.count_only,
    )
    .map_err(|source| SimulationError::Source {
        flight: plan.id.clone(),
        source,
    })?;

    // Absorption and ground models of this flight's true atmosphere.
    let absorption = AbsorptionTable::new(&ctx.bands, &cond.truth);
    let c_ground = cond.truth.speed_of_sound_m_s();
    let mut ground_models: Vec<(f64, GroundBandModel)> = Vec::new();
    let grass_sigma =
        flight_grass_resistivity_kpa_s_m2(spec.seed, index, truth.grass_resistivity_scatter);
    let sigma_of = |g: &hemiprint::domain::Ground| match g {
        hemiprint::domain::Ground::Grass => grass_sigma,
        other => other.flow_resistivity_kpa_s_m2(),
    };
    for mic in &ctx.microphones {
        let sigma = sigma_of(&mic.ground);
        if ground_models.iter().all(|(s, _)| *s != sigma) {
            let m = GroundBandModel::new(ctx.bands.bands(), sigma, c_ground).map_err(|e| {
                SimulationError::Ground {
                    flight: plan.id.clone(),
                    reason: e.to_string(),
                }
            })?;
            ground_models.push((sigma, m));
        }
    }

    // Received energies per microphone and instant, then frames.
    let frame = spec.frame_s;
    let background_e = 10f64.powf(spec.realism.background_noise_db / 10.0);
    let mut levels = Levels::new(nb);
    let mut rows: Vec<(f64, u32, Vec<f32>)> = Vec::new();
    for (m, mic) in ctx.microphones.iter().enumerate() {
        let sigma = sigma_of(&mic.ground);
        let gm = &ground_models
            .iter()
            .find(|(s, _)| *s == sigma)
            .expect("built")
            .1;
        let x_mic = mic.position_m();
        // Ground term on a coarser grid, interpolated.
        let ground_at = |i: usize| -> Vec<f64> {
            let mut out = vec![0.0; nb];
            if truth.ground_reflection {
                let s = &states[i].position_m;
                let geometry = GroundGeometry {
                    source_height_m: (s.z - mic.ground_z_m).max(0.0),
                    receiver_height_m: mic.height_m.max(0.0),
                    horizontal_distance_m: (s.x - x_mic.x).hypot(s.y - x_mic.y),
                };
                gm.spectrum_db(&geometry, &mut out);
            }
            out
        };
        let coarse: Vec<usize> = (0..states.len())
            .step_by(GROUND_EVERY)
            .chain(std::iter::once(states.len() - 1))
            .collect();
        let coarse_ground: Vec<Vec<f64>> = coarse.iter().map(|&i| ground_at(i)).collect();
        let mut t_rec = Vec::with_capacity(states.len());
        let mut energy: Vec<Vec<f64>> = Vec::with_capacity(states.len());
        for (i, s) in states.iter().enumerate() {
            let p = &paths[m][i];
            let d_body = s.attitude.ground_to_body() * p.direction_ground;
            let em = field
                .levels(times[i], &d_body, nb)
                .expect("direction announced to the field");
            let tail_delta = if truth.sideslip || truth.sideslip_scatter_deg > 0.0 {
                sideslip_tail_delta_db(rotor[i].sideslip_rad, &d_body)
            } else {
                0.0
            };
            let main_delta = memory_db[i] + fuselage_shielding_delta_db(&d_body, pitch_offset);
            let emitted: Vec<f64> = em
                .rest_db
                .iter()
                .zip(&em.tail_db)
                .map(|(r, t)| {
                    10.0 * (10f64.powf((r + main_delta) / 10.0)
                        + 10f64.powf((t + tail_delta) / 10.0))
                    .log10()
                })
                .collect();
            let shifted = remap_levels_db(&emitted, &ctx.bands, p.doppler);
            let c = coarse
                .partition_point(|&j| j <= i)
                .saturating_sub(1)
                .min(coarse.len() - 1);
            let ground: Vec<f64> = if c + 1 < coarse.len() && coarse[c + 1] > coarse[c] {
                let w = (i - coarse[c]) as f64 / (coarse[c + 1] - coarse[c]) as f64;
                coarse_ground[c]
                    .iter()
                    .zip(&coarse_ground[c + 1])
                    .map(|(a, b)| a * (1.0 - w) + b * w)
                    .collect()
            } else {
                coarse_ground[c].clone()
            };
            let zs = (s.position_m.z - mic.ground_z_m).max(0.0);
            let zr = mic.height_m.max(0.0);
            let lateral_db = if truth.lapse_lateral_attenuation > 0.0 {
                let horizontal = (s.position_m.x - x_mic.x).hypot(s.position_m.y - x_mic.y);
                let elevation = (zs - zr).atan2(horizontal).to_degrees();
                lapse_excess_attenuation_db(
                    truth.lapse_lateral_attenuation,
                    cond.truth.temperature_lapse_k_per_m,
                    elevation,
                    horizontal,
                )
            } else {
                0.0
            };
            let e: Vec<f64> = (0..nb)
                .map(|b| {
                    let alpha = absorption.mean_alpha(b, zr, zs);
                    let mut l = shifted[b] - p.spreading_db - alpha * p.length_m
                        + ground[b]
                        + ctx.calibration_db[m]
                        + cond.flight_offset_db;
                    if let Some(a) = p.shadow_db.get(b) {
                        l -= a;
                    }
                    if lateral_db != 0.0 {
                        l -= lateral_db;
                    }
                    if l.is_finite() {
                        10f64.powf(l / 10.0)
                    } else {
                        0.0
                    }
                })
                .collect();
            t_rec.push(times[i] + p.travel_s);
            energy.push(e);
        }
        // Frames fully inside the reception span.
        let first = ((t_rec[0] + 0.5 * frame) / frame).ceil() as i64;
        let last = ((t_rec[t_rec.len() - 1] - 0.5 * frame) / frame).floor() as i64;
        if last < first {
            continue;
        }
        let mut frames: Vec<(f64, Vec<f64>)> = Vec::new();
        for k in first..=last {
            let tc = k as f64 * frame;
            frames.push((
                tc,
                frame_leq_energy(&t_rec, &energy, tc - 0.5 * frame, tc + 0.5 * frame),
            ));
        }
        let audible: Vec<bool> = frames
            .iter()
            .map(|(_, e)| {
                e.iter()
                    .any(|&x| 10.0 * x.max(1e-30).log10() > spec.background_db)
            })
            .collect();
        let (Some(a), Some(b)) = (
            audible.iter().position(|&x| x),
            audible.iter().rposition(|&x| x),
        ) else {
            continue;
        };
        let lo = a.saturating_sub(MARGIN_FRAMES);
        let hi = (b + MARGIN_FRAMES).min(frames.len() - 1);
        for (tc, e) in &frames[lo..=hi] {
            let row: Vec<f32> = e
                .iter()
                .map(|&x| {
                    let scatter = spec.realism.level_scatter_db * normal(&mut rng);
                    let heli = x * 10f64.powf(scatter / 10.0);
                    let bg = background_e * 10f64.powf(normal(&mut rng) * 0.5 / 10.0);
                    let dropout = rng.random::<f64>() < spec.realism.dropout_probability;
                    if dropout {
                        f32::NAN
                    } else {
                        ((10.0 * (heli + bg).log10() * 100.0).round() / 100.0) as f32
                    }
                })
                .collect();
            rows.push((*tc, m as u32, row));
        }
    }
    rows.sort_by(|a, b| a.0.total_cmp(&b.0).then(a.1.cmp(&b.1)));
    for (t, m, row) in &rows {
        levels.push(*t, *m, row);
    }

    // The written track.
    let track_every = ((1.0 / spec.realism.track_rate_hz) / crate::kinematics::STEP_S)
        .round()
        .max(1.0) as usize;
    let round3 = |x: f64| (x * 1000.0).round() / 1000.0;
    let track: Vec<TrackSample> = path
        .states
        .iter()
        .step_by(track_every)
        .map(|s| {
            let pn = spec.realism.tracking_noise_m;
            let an = spec.realism.attitude_noise_deg;
            let p = s.position_m;
            TrackSample {
                t_s: round3(s.t_s),
                position_m: [
                    round3(p.x + pn * normal(&mut rng)),
                    round3(p.y + pn * normal(&mut rng)),
                    round3(p.z + pn * normal(&mut rng)),
                ],
                velocity_m_s: [
                    round3(s.velocity_m_s.x),
                    round3(s.velocity_m_s.y),
                    round3(s.velocity_m_s.z),
                ],
                roll_deg: round3(s.attitude.roll_rad.to_degrees() + an * normal(&mut rng)),
                pitch_deg: round3(s.attitude.pitch_rad.to_degrees() + an * normal(&mut rng)),
                heading_deg: round3(s.attitude.heading_rad.to_degrees().rem_euclid(360.0)) % 360.0,
                rotor_speed_rad_s: None,
            }
        })
        .collect();
    Ok(Flight {
        id: plan.id.clone(),
        description: format!(
            "{} ({} source nodes, {} directions)",
            plan.description,
            nodes.len(),
            field.evaluations
        ),
        mass_kg: cond.mass_kg,
        atmosphere: cond.written,
        wind: cond.wind,
        track,
        levels,
    })
}

/// Leq energies over `[t0, t1)` of per-band energies sampled at increasing times `t`,
/// piecewise linear in time between samples: `(1/(t1−t0)) ∫ E(t) dt`.
pub fn frame_leq_energy(t: &[f64], e: &[Vec<f64>], t0: f64, t1: f64) -> Vec<f64> {
    let nb = e[0].len();
    let mut acc = vec![0.0; nb];
    let start = t.partition_point(|&x| x <= t0).saturating_sub(1);
    for i in start..t.len() - 1 {
        let (a, b) = (t[i], t[i + 1]);
        if a >= t1 {
            break;
        }
        let lo = a.max(t0);
        let hi = b.min(t1);
        if hi <= lo || b <= a {
            continue;
        }
        // Trapezoid of the linear interpolant on [lo, hi].
        let fa = (lo - a) / (b - a);
        let fb = (hi - a) / (b - a);
        for k in 0..nb {
            let ea = e[i][k] + (e[i + 1][k] - e[i][k]) * fa;
            let eb = e[i][k] + (e[i + 1][k] - e[i][k]) * fb;
            acc[k] += 0.5 * (ea + eb) * (hi - lo);
        }
    }
    acc.iter().map(|x| x / (t1 - t0)).collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn frame_leq_of_a_linear_ramp_is_its_mean() {
        let t: Vec<f64> = (0..11).map(|i| i as f64 * 0.1).collect();
        let e: Vec<Vec<f64>> = t.iter().map(|x| vec![2.0 * x, 1.0]).collect();
        let l = frame_leq_energy(&t, &e, 0.25, 0.75);
        assert!((l[0] - 1.0).abs() < 1e-12);
        assert!((l[1] - 1.0).abs() < 1e-12);
    }

    #[test]
    fn sideslip_model_is_zero_without_sideslip_and_grows_with_it() {
        let e = Vector3::new(0.0, 0.0, 1.0);
        assert_eq!(sideslip_tail_delta_db(0.0, &e), 0.0);
        let d = sideslip_tail_delta_db(10f64.to_radians(), &e);
        assert!((d - 10.0 * 2f64.log10()).abs() < 1e-12);
    }

    /// A test day's ranges are the ones drawn from, with the same random draws: a fixed
    /// day wind comes out as given, and every other condition is the `[conditions]` draw.
    #[test]
    fn a_test_day_draws_its_own_wind_and_the_same_other_conditions() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/small.toml");
        let spec = CampaignSpec::read(&path).unwrap();
        let day = crate::spec::Day {
            name: "south".into(),
            wind_speed_m_s: Some([12.0, 12.0]),
            wind_from_deg: Some([180.0, 180.0]),
            shear_exponent: Some([0.35, 0.35]),
            ..Default::default()
        };
        let base = draw_conditions(&spec, &mut flyover_rng(spec.seed, 3));
        let same = draw_conditions_from(&spec, &spec.conditions, &mut flyover_rng(spec.seed, 3));
        assert_eq!(base, same);
        let c = day.conditions(&spec.conditions);
        let d = draw_conditions_from(&spec, &c, &mut flyover_rng(spec.seed, 3));
        // Rounded to the written resolution (0.1 m/s, 1 deg, 0.01).
        assert!((d.wind.speed_m_s - 12.0).abs() < 1e-9, "{:?}", d.wind);
        assert!((d.wind.from_deg - 180.0).abs() < 1e-9, "{:?}", d.wind);
        assert!((d.wind.shear_exponent - 0.35).abs() < 1e-9, "{:?}", d.wind);
        assert_eq!(d.written, base.written);
        assert_eq!(d.mass_kg, base.mass_kg);
        assert_eq!(d.flight_offset_db, base.flight_offset_db);
    }

    /// A pressure range replaces the per-flight normal draw (101.325 ± 1 kPa) and leaves
    /// every other condition the same draw.
    #[test]
    fn a_pressure_range_fixes_the_pressure_and_keeps_the_other_draws() {
        let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("specs/small.toml");
        let spec = CampaignSpec::read(&path).unwrap();
        let base = draw_conditions(&spec, &mut flyover_rng(spec.seed, 5));
        let c = crate::spec::Conditions {
            pressure_kpa: Some([100.5, 100.5]),
            ..spec.conditions.clone()
        };
        let d = draw_conditions_from(&spec, &c, &mut flyover_rng(spec.seed, 5));
        assert!(
            (d.written.pressure_kpa - 100.5).abs() < 1e-9,
            "{:?}",
            d.written
        );
        assert_eq!(d.truth.pressure_kpa, d.written.pressure_kpa);
        assert_ne!(base.written.pressure_kpa, d.written.pressure_kpa);
        let same = |a: &Atmosphere, b: &Atmosphere| {
            (
                a.temperature_c,
                a.relative_humidity_pct,
                a.temperature_lapse_k_per_m,
            ) == (
                b.temperature_c,
                b.relative_humidity_pct,
                b.temperature_lapse_k_per_m,
            )
        };
        assert!(same(&base.written, &d.written) && same(&base.truth, &d.truth));
        assert_eq!((base.wind, base.mass_kg), (d.wind, d.mass_kg));
        assert_eq!(base.flight_offset_db, d.flight_offset_db);
    }

    #[test]
    fn streams_differ_per_flyover_and_repeat() {
        let mut a = flyover_rng(7, 0);
        let mut b = flyover_rng(7, 1);
        let mut c = flyover_rng(7, 0);
        let (x, y, z) = (a.random::<u64>(), b.random::<u64>(), c.random::<u64>());
        assert_ne!(x, y);
        assert_eq!(x, z);
    }
}
