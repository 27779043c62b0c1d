//! An effect written outside the crate, used through the library: registered, ingested
//! with, validated leave-one-out, stored in a database and refused by a program that does not
//! know it.
//!
//! The effect, `straight-spreading`, is the point source's spherical spreading computed by
//! the user along the straight line of sight, `ΔL = −20 lg(r / 1 m)` (Pierce, *Acoustics*,
//! 1989, Eq. 1-7.3), standing in for any propagation-stage effect a user writes. The campaign
//! (default `tests/data/foreign-campaign`, six flyovers written by another program; any
//! campaign folder as the first argument) is validated with the seed's effects without the
//! built-in spreading, then with the user's effect in its place: since every real campaign's
//! truth spreads, the leave-one-out error falls, to what the built-in `spherical-spreading`
//! gives.
//!
//! A second user effect, `temperature-level`, is a source-side correction (the source stage,
//! THEORY.md section 3.5): `ΔL = 0.15 dB/K (T − 15 °C)` in every band, through the flight's
//! temperature. The campaign's levels get that change as a hidden truth (in memory), and the
//! effect that models it brings the leave-one-out error back to the clean campaign's.
//!
//! `cargo run --release --example custom_effect [CAMPAIGN_DIR]`

use hemiprint::campaign::read_campaign;
use hemiprint::database::{ingest, read_database, read_database_with, write_database};
use hemiprint::effects::{
    Effect, EffectError, EffectInfo, KeyContext, KeyedInstant, PathTabulation, PreparedPropagation,
    PreparedSource, PropagationSetup, Registry, Stage, Variable,
};
use hemiprint::geometry::Directivity;
use hemiprint::propagation::{PathGeometry, PathTerms};
use hemiprint::validation::{FootprintCore, Grain, LooOptions, run_loo};
use std::error::Error;
use std::path::PathBuf;

/// Spherical spreading along the straight line of sight, written by a user.
#[derive(Debug)]
struct StraightSpreading;

impl Effect for StraightSpreading {
    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "straight-spreading".into(),
            version: 1,
            stages: vec![Stage::Propagation],
            description: "Spherical spreading of a point source along the straight line of \
                          sight: -20 lg(r / 1 m) dB in every band."
                .into(),
            reference: "Pierce, Acoustics (1989), Eq. 1-7.3".into(),
            acts_through: vec![Variable::Distance],
            parameters: vec![("reference_distance_m".into(), "1".into())],
        }
    }

    fn path_tabulation(&self) -> PathTabulation {
        // The tabulated carpet kernel knows this term; declaring it keeps footprints fast.
        PathTabulation::SphericalSpreading
    }

    fn prepare_propagation(
        &self,
        _setup: &PropagationSetup,
    ) -> Result<Option<Box<dyn PreparedPropagation>>, EffectError> {
        Ok(Some(Box::new(Prepared)))
    }
}

struct Prepared;

impl PreparedPropagation for Prepared {
    fn name(&self) -> &'static str {
        "straight-spreading"
    }

    fn apply(&self, path: &PathGeometry, _terms: &mut PathTerms, band_terms_db: &mut [f64]) {
        let loss_db = 20.0 * path.distance_m().max(1.0).log10();
        band_terms_db.iter_mut().for_each(|x| *x = -loss_db);
    }
}

/// A source-side correction written by a user: the emission changes by
/// `0.15 dB/K (T − 15 °C)` in every band with the flight's air temperature.
#[derive(Debug)]
struct TemperatureLevel;

/// The correction's slope, dB/K.
const DB_PER_K: f64 = 0.15;

impl Effect for TemperatureLevel {
    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "temperature-level".into(),
            version: 1,
            stages: vec![Stage::SourceCorrection],
            description: "The emission changes by 0.15 dB/K (T - 15 C) in every band.".into(),
            reference: "an empirical correction (this example)".into(),
            acts_through: vec![Variable::Temperature],
            parameters: vec![("db_per_k".into(), DB_PER_K.to_string())],
        }
    }

    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::NotOnPath
    }

    fn prepare_source(
        &self,
        context: &KeyContext,
        _bands: &hemiprint::acoustics::bands::BandGrid,
    ) -> Result<Option<Box<dyn PreparedSource>>, EffectError> {
        Ok(Some(Box::new(PreparedTemperature(
            DB_PER_K * (context.atmosphere.temperature_c - 15.0),
        ))))
    }
}

struct PreparedTemperature(f64);

impl PreparedSource for PreparedTemperature {
    fn name(&self) -> &'static str {
        "temperature-level"
    }

    fn depends_on_direction(&self) -> bool {
        false
    }

    fn add_level_change_db(&self, _: &KeyedInstant, _: &Directivity, band_db: &mut [f64]) {
        band_db.iter_mut().for_each(|x| *x += self.0);
    }
}

fn main() -> Result<(), Box<dyn Error>> {
    let dir = std::env::args_os().nth(1).map_or_else(
        || PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("tests/data/foreign-campaign"),
        PathBuf::from,
    );
    let campaign = read_campaign(&dir)?.campaign;
    let registry = Registry::builtin().with(|| Box::new(StraightSpreading))?;

    println!(
        "leave-one-out on {} ({} flyovers)",
        dir.display(),
        campaign.flights.len()
    );
    println!("| effects | SEL rms (dB) | LAmax rms (dB) | LA(t) rms (dB) |");
    println!("|---|---|---|---|");
    let all = |_: &str| true;
    let mut sel = Vec::new();
    for spec in [
        "seed,-spherical-spreading",
        "seed,-spherical-spreading,straight-spreading",
        "seed",
    ] {
        let effects = registry.parse(spec)?;
        let loo = run_loo(&campaign, &effects, &FootprintCore, &LooOptions::default())?;
        let rms = |g| loo.rms_db(g, &all);
        println!(
            "| {spec} | {:.2} | {:.2} | {:.2} |",
            rms(Grain::Sel),
            rms(Grain::Lamax),
            rms(Grain::La)
        );
        sel.push(rms(Grain::Sel));
    }
    println!(
        "straight-spreading: SEL rms {:.2} -> {:.2} dB (built-in spherical-spreading: {:.2} dB)",
        sel[0], sel[1], sel[2]
    );

    // A source-side truth hidden in the levels, and the effect that models it.
    let mut hidden = campaign.clone();
    for f in &mut hidden.flights {
        let dl = (DB_PER_K * (f.atmosphere.temperature_c - 15.0)) as f32;
        f.levels.values.iter_mut().for_each(|v| *v += dl);
    }
    let registry = registry.with(|| Box::new(TemperatureLevel))?;
    let sel_of = |c: &hemiprint::campaign::Campaign, spec: &str| -> Result<f64, Box<dyn Error>> {
        let loo = run_loo(
            c,
            &registry.parse(spec)?,
            &FootprintCore,
            &LooOptions::default(),
        )?;
        Ok(loo.rms_db(Grain::Sel, &all))
    };
    let without = sel_of(&hidden, "seed")?;
    let with = sel_of(&hidden, "seed,temperature-level")?;
    println!(
        "temperature-level: SEL rms {without:.2} -> {with:.2} dB (the campaign without the hidden change: {:.2} dB)",
        sel[2]
    );

    // The database remembers the effect: a program without it refuses the file.
    let effects = registry.parse("seed,-spherical-spreading,straight-spreading")?;
    let (database, _) = ingest(&campaign, &effects, &Default::default())?;
    let tmp = std::env::temp_dir().join(format!("custom-effect-{}.hemi", std::process::id()));
    write_database(&database, &tmp)?;
    let with = read_database_with(&tmp, &registry);
    let without = read_database(&tmp);
    let _ = std::fs::remove_file(&tmp);
    println!(
        "read with the registry: {}",
        if with.is_ok() { "ok" } else { "refused" }
    );
    match without {
        Ok(_) => println!("read without it: loaded (unexpected)"),
        Err(e) => println!("read without it: refused: {e}"),
    }
    Ok(())
}
