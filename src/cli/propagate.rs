//! `hemiprint propagate`: argument parsing and printing around
//! [`hemiprint::app::calculate`].

use anyhow::{Context, bail};
use clap::Args;
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::app::{PropagationInput, calculate};
use hemiprint::domain::{Atmosphere, Ground, Wind};
use hemiprint::effects::EffectList;
use nalgebra::Vector3;
use std::path::PathBuf;

/// Arguments of `hemiprint propagate`. Frames: ground frame G, x east, y north, z up (m).
#[derive(Args, Debug)]
pub struct PropagateArgs {
    /// Rotor-hub (source) position x,y,z in m, ground frame (x east, y north, z up).
    #[arg(long, value_parser = parse_vec3, default_value = "0,0,150", allow_hyphen_values = true)]
    pub source: [f64; 3],
    /// Ground-relative source velocity vx,vy,vz in m/s (sets the Doppler shift).
    #[arg(long, value_parser = parse_vec3, default_value = "0,0,0", allow_hyphen_values = true)]
    pub velocity: [f64; 3],
    /// Microphone horizontal position x,y in m.
    #[arg(long, value_parser = parse_vec2, default_value = "0,0", allow_hyphen_values = true)]
    pub observer: [f64; 2],
    /// Ground elevation at the microphone, m.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub ground_z: f64,
    /// Microphone membrane height above its ground, m (0.01 ground board, 1.2 pole).
    #[arg(long, default_value_t = 0.01)]
    pub height: f64,
    /// Ground under the microphone: grass, concrete, or an effective flow resistivity in
    /// kPa s m^-2 (Delany-Bazley parameter; grass ~200, concrete 200000).
    #[arg(long, default_value = "grass")]
    pub ground: String,
    /// Air temperature at the ground, degrees Celsius.
    #[arg(long, default_value_t = 15.0, allow_hyphen_values = true)]
    pub temperature_c: f64,
    /// Relative humidity, percent.
    #[arg(long, default_value_t = 80.0)]
    pub humidity_pct: f64,
    /// Static pressure at the ground, kPa.
    #[arg(long, default_value_t = 101.325)]
    pub pressure_kpa: f64,
    /// Temperature gradient dT/dz, K/m.
    #[arg(long, default_value_t = 0.0, allow_hyphen_values = true)]
    pub lapse_k_per_m: f64,
    /// Wind speed at the reference height, m/s.
    #[arg(long, default_value_t = 0.0)]
    pub wind_speed: f64,
    /// Direction the wind blows FROM, degrees clockwise from north.
    #[arg(long, default_value_t = 0.0)]
    pub wind_from_deg: f64,
    /// Effects to apply: names and presets, comma-separated (seed, free-field, none;
    /// spherical-spreading, atmospheric-absorption, ground-reflection, doppler, wind-trim;
    /// a leading '-' removes one, e.g. seed,-doppler).
    #[arg(long, default_value = "seed", allow_hyphen_values = true)]
    pub effects: String,
    /// Flat emitted spectrum at 1 m: this level in dB re 20 uPa in every band (used when
    /// --spectrum is not given).
    #[arg(long, default_value_t = 100.0)]
    pub flat_db: f64,
    /// Emitted spectrum at 1 m: a CSV file with columns nominal_hz,level_db (header line
    /// first); its bands set the grid.
    #[arg(long)]
    pub spectrum: Option<PathBuf>,
    /// Print the report as JSON (schema hemiprint-propagate/1, docs/propagate.md).
    #[arg(long)]
    pub json: bool,
}

fn parse_numbers<const N: usize>(text: &str) -> Result<[f64; N], String> {
    let parts: Vec<&str> = text.split(',').map(str::trim).collect();
    if parts.len() != N {
        return Err(format!(
            "expected {N} comma-separated numbers, got `{text}`"
        ));
    }
    let mut out = [0.0; N];
    for (o, p) in out.iter_mut().zip(&parts) {
        *o = p
            .parse::<f64>()
            .ok()
            .filter(|v| v.is_finite())
            .ok_or_else(|| format!("`{p}` is not a finite number"))?;
    }
    Ok(out)
}

fn parse_vec3(text: &str) -> Result<[f64; 3], String> {
    parse_numbers::<3>(text)
}

fn parse_vec2(text: &str) -> Result<[f64; 2], String> {
    parse_numbers::<2>(text)
}

/// Parses the `ground` column / option value (FORMAT.md).
pub fn parse_ground(text: &str) -> anyhow::Result<Ground> {
    match Ground::from_label(text) {
        Some(g) => Ok(g),
        None => bail!(
            "--ground `{text}`: expected grass, concrete or a flow resistivity > 0 in kPa s m^-2"
        ),
    }
}

fn read_spectrum(path: &std::path::Path) -> anyhow::Result<(BandGrid, Vec<f64>)> {
    let text = hemiprint::io::read_text_capped(path, hemiprint::io::MAX_TEXT_FILE_BYTES)
        .with_context(|| format!("cannot read spectrum file {}", path.display()))?;
    let mut nominal = Vec::new();
    let mut levels = Vec::new();
    for (i, line) in text.lines().enumerate().skip(1) {
        if line.trim().is_empty() {
            continue;
        }
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() < 2 {
            bail!(
                "{}:{}: expected nominal_hz,level_db, got `{line}`",
                path.display(),
                i + 1
            );
        }
        for (col, f) in fields.iter().take(2).enumerate() {
            match f.parse::<f64>() {
                Ok(v) if v.is_finite() => {
                    if col == 0 {
                        nominal.push(v)
                    } else {
                        levels.push(v)
                    }
                }
                _ => bail!(
                    "{}:{}:{}: `{f}` is not a finite number",
                    path.display(),
                    i + 1,
                    col + 1
                ),
            }
        }
    }
    let grid = BandGrid::from_nominal_hz(&nominal)
        .with_context(|| format!("{}: bad band list", path.display()))?;
    Ok((grid, levels))
}

/// Runs `hemiprint propagate`.
pub fn run(args: &PropagateArgs) -> anyhow::Result<()> {
    if args.height.is_nan() || args.height < 0.0 {
        bail!("--height {}: expected a height >= 0 m", args.height);
    }
    if !(0.0..=100.0).contains(&args.humidity_pct) {
        bail!("--humidity-pct {}: expected 0 to 100 %", args.humidity_pct);
    }
    if args.pressure_kpa.is_nan()
        || args.pressure_kpa <= 0.0
        || args.temperature_c.is_nan()
        || args.temperature_c <= -100.0
    {
        bail!("pressure must be > 0 kPa and temperature above -100 C");
    }
    let effects = EffectList::parse(&args.effects)?;
    let (bands, emitted_db) = match &args.spectrum {
        Some(path) => read_spectrum(path)?,
        None => {
            let grid = BandGrid::standard_50_to_10k();
            let n = grid.len();
            (grid, vec![args.flat_db; n])
        }
    };
    let input = PropagationInput {
        source_m: Vector3::from(args.source),
        source_velocity_m_s: Vector3::from(args.velocity),
        observer_xy_m: args.observer,
        observer_ground_z_m: args.ground_z,
        observer_height_m: args.height,
        ground: parse_ground(&args.ground)?,
        atmosphere: Atmosphere {
            temperature_c: args.temperature_c,
            relative_humidity_pct: args.humidity_pct,
            pressure_kpa: args.pressure_kpa,
            temperature_lapse_k_per_m: args.lapse_k_per_m,
        },
        wind: Wind {
            speed_m_s: args.wind_speed,
            from_deg: args.wind_from_deg,
            ..Wind::default()
        },
        bands,
        emitted_db,
    };
    let report = calculate(&input, &effects)?;
    if args.json {
        println!("{}", serde_json::to_string_pretty(&report)?);
    } else {
        print!("{}", report.to_table());
    }
    Ok(())
}
