//! The virtual flight test: a physics-based generator of `hemiprint-campaign/1` campaigns
//! (FORMAT.md) with switchable truth effects, so that hemiprint's ingest, interpolation,
//! validation and diagnosis can be tested on data whose physics is known.
//!
//! A spec ([`spec::CampaignSpec`]) names the helicopter, the microphone array
//! ([`layout`]), flyover families ([`kinematics`]), the ranges of masses, atmospheres and
//! winds, measurement realism and the truth effects. [`generate`] simulates every flyover
//! ([`simulate`]) in parallel (rayon), each with its own random stream derived from
//! (seed, flyover index), so the campaign is identical at any thread count.
//!
//! Emission comes from the rotor source physics of `hemiprint::source` (Farassat 1A
//! thickness/loading, Beddoes/FRAME-D BVI, Schlegel broadband, tail rotor), evaluated on a
//! per-flyover field of state nodes and direction grids ([`field`]); propagation uses the
//! foundation's spreading, ISO 9613-1 absorption, ground reflection and Doppler, or the
//! generator's own curved rays ([`rays`]) with `wind-refraction`. See `README.md`.
//!
//! ```no_run
//! use virtual_flight_test::{generate, spec::CampaignSpec};
//! let spec = CampaignSpec::read(std::path::Path::new("specs/small.toml")).unwrap();
//! let campaign = generate(&spec, |_| {}).unwrap();
//! hemiprint::campaign::write_campaign(&campaign, std::path::Path::new("out")).unwrap();
//! ```
#![forbid(unsafe_code)]
#![warn(missing_docs)]

pub mod field;
pub mod kinematics;
pub mod layout;
pub mod rays;
pub mod simulate;
pub mod spec;
pub mod truth_shift;

use hemiprint::acoustics::bands::BandGrid;
use hemiprint::campaign::Campaign;
use rayon::prelude::*;
use rotor_radiation::emission::HelicopterSources;
use simulate::{Context, SimulationError, normal};

/// Why a campaign cannot be generated.
#[derive(Debug, thiserror::Error)]
pub enum GenerateError {
    /// The spec's bands are not a valid grid.
    #[error("bands: {0}")]
    Bands(String),
    /// The microphone layout is not usable.
    #[error("microphones: {0}")]
    Layout(#[from] layout::LayoutError),
    /// A flyover failed.
    #[error(transparent)]
    Simulation(#[from] SimulationError),
}

/// The shared context of a spec: helicopter, sources, bands, microphones, calibration.
pub fn context(spec: &spec::CampaignSpec) -> Result<Context, GenerateError> {
    let bands = BandGrid::from_nominal_hz(&spec.bands_hz)
        .map_err(|e| GenerateError::Bands(e.to_string()))?;
    let helicopter_spec = spec.helicopter.clone().unwrap_or_default();
    let helicopter = helicopter_spec.helicopter();
    let microphones = layout::microphones(&spec.microphones)?;
    // Calibration offsets: a stream of its own, independent of the flyovers.
    let mut rng = simulate::flyover_rng(spec.seed, u64::MAX - 1);
    let calibration_db = microphones
        .iter()
        .map(|_| {
            let r = (spec.truth.mic_calibration_db * normal(&mut rng) * 100.0).round() / 100.0;
            if spec.truth.mic_calibration_db > 0.0 {
                r
            } else {
                0.0
            }
        })
        .collect();
    Ok(Context {
        sources: HelicopterSources::of(&helicopter),
        shaft_tilt_rad: helicopter.shaft_tilt_deg().to_radians(),
        helicopter,
        bands,
        microphones,
        calibration_db,
        source_options: helicopter_spec.source_options(),
        count_only: false,
        spec: spec.clone(),
    })
}

/// Simulates every flyover of `spec` (parallel; deterministic) and returns the campaign.
/// `progress` is called once per finished flyover (from any thread).
pub fn generate(
    spec: &spec::CampaignSpec,
    progress: impl Fn(&str) + Sync,
) -> Result<Campaign, GenerateError> {
    let ctx = context(spec)?;
    generate_with(&ctx, progress)
}

/// [`generate`] with a prepared context (tests may change its source options).
pub fn generate_with(
    ctx: &Context,
    progress: impl Fn(&str) + Sync,
) -> Result<Campaign, GenerateError> {
    let plans = ctx.spec.plans();
    let flights = plans
        .par_iter()
        .enumerate()
        .map(|(i, plan)| {
            let f = simulate::simulate_flyover(ctx, plan, i);
            progress(&plan.id);
            f
        })
        .collect::<Result<Vec<_>, _>>()?;
    Ok(Campaign {
        name: ctx.spec.name.clone(),
        bands: ctx.bands.clone(),
        frame_s: ctx.spec.frame_s,
        background_db: ctx.spec.background_db,
        helicopter: campaign_helicopter(&ctx.helicopter, &ctx.spec.truth),
        microphones: ctx.microphones.clone(),
        flights,
    })
}

/// The helicopter the campaign states: the spec's, with the truth's rotor-speed schedule as
/// FORMAT.md's `[rotor_speed_schedule]` when `rotor-speed-schedule-stated` (the linear
/// schedule of [`simulate::scheduled_rotor_speed_rad_s`] between the density altitudes
/// where it reaches its ±10 % clamp, constant beyond as the clamp is).
pub fn campaign_helicopter(
    helicopter: &hemiprint::domain::Helicopter,
    truth: &spec::Truth,
) -> hemiprint::domain::Helicopter {
    let mut h = helicopter.clone();
    let k = truth.rotor_speed_per_km;
    if truth.rotor_speed_schedule_stated && k != 0.0 {
        let mut at = [-100.0 / k, 100.0 / k];
        at.sort_by(f64::total_cmp);
        // Ω_nom (1 + k h_ρ / 1000 m) at the two ends: 0.9 and 1.1 Ω_nom.
        let speeds = at.map(|x| h.rotor_speed_rad_s * (1.0 + k * x / 1000.0));
        h.extra.insert(
            "rotor_speed_schedule".into(),
            format!(
                "{{ variable = \"density_altitude_m\", at = [{:?}, {:?}], rotor_speed_rad_s = [{:?}, {:?}] }}",
                at[0], at[1], speeds[0], speeds[1]
            ),
        );
    }
    h
}
