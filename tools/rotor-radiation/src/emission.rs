//! The whole helicopter's emission towards directions of the helicopter frame: main-rotor
//! thickness, loading and BVI harmonics, main-rotor broadband and tail-rotor harmonics, as
//! one-third-octave band levels at a stated distance in free field (no absorption, no
//! ground), for an observer moving with the hub (no Doppler shift).
//!
//! Per emission instant, everything that does not depend on the direction is computed once:
//! blade kinematics and loads on the azimuth grid, the wake and the BVI loads. Each direction
//! then costs one pass of the 1A kernels over (elements × samples) per rotor and two FFTs.
//!
//! **Distance.** The harmonic pressure is evaluated at `max(distance, 10 R)` from the hub
//! (an observer nearer than that would sit in the rotor's near field, where a 1 m sphere
//! cannot be evaluated) and scaled to `distance` by spherical spreading, `20 lg(r_eval/r)`: the
//! levels at 1 m are the far field extrapolated back, as the emission database defines them.
//! The direction is the emission-to-reception direction of FORMAT.md: the observer sits at
//! `e r_eval − V r_eval / c` relative to the hub at the common time, so that the ray leaving the
//! hub reaches it along `e`.
//!
//! ```
//! use hemiprint::acoustics::bands::BandGrid;
//! use hemiprint::domain::Helicopter;
//! use rotor_radiation::emission::{HelicopterSources, SourceOptions, emission_band_levels, quasi_steady_flight_state};
//! use hemiprint::source::StateHistory;
//! use nalgebra::Vector3;
//! let sources = HelicopterSources::of(&Helicopter::ec135_like());
//! let state = quasi_steady_flight_state(&sources.main_rotor, 2700.0, 60.0, 0.0, 1.1, 1.225, 340.3);
//! let history = StateHistory::steady(state).unwrap();
//! let mut options = SourceOptions::default();
//! options.samples_per_revolution = 512; // quick example
//! let grid = BandGrid::standard_50_to_10k();
//! let below = [Vector3::new(0.0, 0.0, 1.0)];
//! let out = emission_band_levels(&sources, &history, 0.0, &below, 150.0, &grid, &options).unwrap();
//! assert_eq!(out.total_db[0].len(), 24);
//! assert!(out.total_db[0].iter().all(|l| l.is_finite()));
//! ```

use crate::blade_loads::{LoadInputs, LoadTable, rotor_torque_n_m, steady_load_table};
use crate::blade_motion::{BladeElement, BladeMotion, blade_elements};
use crate::broadband::broadband_band_levels_db;
use crate::bvi::{BviInputs, bvi_load_table};
use crate::farassat_1a::{
    BladeSignals, CompactRadiator, KinematicsTable, RadiationInputs, kinematics_table,
};
use crate::spectrum::{harmonic_coefficients_pair, level_db, mean_square_pa2};
use crate::tail_rotor::TailRotor;
use hemiprint::acoustics::bands::BandGrid;
use hemiprint::constants::STANDARD_GRAVITY_M_S2;
use hemiprint::domain::Helicopter;
use hemiprint::source::{
    RotorFrame, RotorGeometry, RotorOperatingState, SourceError, StateHistory, WakeDrivers,
    WakeGrid, WakeParameters, coning_angle_rad, glauert_inflow_ratio,
};
use nalgebra::Vector3;
use rayon::prelude::*;
use serde::{Deserialize, Serialize};
use std::f64::consts::TAU;

/// `γ_0` of the Beddoes/FRAME-D tip-vortex circulation (Eq. 15) that the generator's
/// EC135-like helicopter uses: **a calibration**, not a measurement of roll-up. Fitted so
/// that the emission 60 m straight below a −6° approach at 30-40 m/s matches NORAH2's
/// measured EC135 approach hemisphere at azimuth 0°, polar 90° (EASA.2020.FC.06, octave
/// bands 63 Hz-8 kHz, 77.8 dB(A)) within 1 dB(A) (`examples/approach_level_breakdown.rs`;
/// THEORY.md section 7). With `γ_0 = 1` the strip-theory BVI loads of [`crate::bvi`] were
/// 12-17 dB(A) too loud there; the factor lumps what the model leaves out: incomplete roll-up
/// of the bound circulation into the tip vortex (measured 0.6-0.8 of it), the 3-D relief of
/// the blade response near the tip, and the wake distortion that raises the miss distance.
pub const CALIBRATED_VORTEX_STRENGTH_GAMMA_0: f64 = 0.15;

/// [`SourceOptions::broadband_calibration_db`] of the generator's EC135-like helicopter, dB:
/// Schlegel's 1966 correlation, fitted on rotors of that time, is 4-5 dB above NORAH2's
/// measured EC135 in the 4 and 8 kHz octaves, which only broadband reaches (the harmonics
/// stop at half the sampling rate, 3.4 kHz); calibrated on the same reference as
/// [`CALIBRATED_VORTEX_STRENGTH_GAMMA_0`].
pub const CALIBRATED_BROADBAND_DB: f64 = -4.0;

/// Resolution and switches of the source computation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct SourceOptions {
    /// Radial stations per main-rotor blade (at least 10).
    pub radial_stations: usize,
    /// Source-time samples per main-rotor revolution (a power of two, at least 256): the
    /// harmonics reach `samples/2` times the shaft frequency.
    pub samples_per_revolution: usize,
    /// Radial stations per tail-rotor blade.
    pub tail_radial_stations: usize,
    /// Samples per tail-rotor revolution (a power of two).
    pub tail_samples_per_revolution: usize,
    /// Compute BVI.
    pub include_bvi: bool,
    /// Use the FRAME-D dynamic wake (false: the quasi-steady wake of the instantaneous state).
    pub dynamic_wake: bool,
    /// Wake parameters. Default: the seed's ([`WakeParameters::default`]) with
    /// [`CALIBRATED_VORTEX_STRENGTH_GAMMA_0`].
    pub wake: WakeParameters,
    /// Wake release-azimuth samples (dynamic wake), a power of two dividing
    /// `samples_per_revolution`.
    pub wake_release_samples: usize,
    /// Wake age samples per revolution (the age step is `2π / this`); must divide
    /// `samples_per_revolution`.
    pub wake_age_samples_per_revolution: usize,
    /// Oldest wake age, revolutions.
    pub wake_max_age_revolutions: f64,
    /// Smallest evaluation distance, rotor radii (see the module documentation).
    pub min_evaluation_distance_radii: f64,
    /// Level added to Schlegel's broadband (dB): the rotor's departure from the 1966
    /// correlation ([`crate::broadband`]). Default [`CALIBRATED_BROADBAND_DB`].
    pub broadband_calibration_db: f64,
}

impl Default for SourceOptions {
    fn default() -> Self {
        SourceOptions {
            radial_stations: 12,
            samples_per_revolution: 1024,
            tail_radial_stations: 10,
            tail_samples_per_revolution: 512,
            include_bvi: true,
            dynamic_wake: true,
            wake: WakeParameters {
                gamma_0: CALIBRATED_VORTEX_STRENGTH_GAMMA_0,
                ..WakeParameters::default()
            },
            wake_release_samples: 64,
            wake_age_samples_per_revolution: 64,
            wake_max_age_revolutions: 2.0,
            min_evaluation_distance_radii: 10.0,
            broadband_calibration_db: CALIBRATED_BROADBAND_DB,
        }
    }
}

impl SourceOptions {
    fn validate(&self) -> Result<(), SourceError> {
        let pow2 = |n: usize| n >= 64 && n.is_power_of_two();
        let bad = |name, value: usize, expected| {
            Err(SourceError::InvalidParameter {
                name,
                value: value as f64,
                expected,
            })
        };
        if self.radial_stations < 10 {
            return bad(
                "radial_stations",
                self.radial_stations,
                "at least 10 stations",
            );
        }
        if !(pow2(self.samples_per_revolution) && self.samples_per_revolution >= 256) {
            return bad(
                "samples_per_revolution",
                self.samples_per_revolution,
                "a power of two >= 256",
            );
        }
        if !pow2(self.tail_samples_per_revolution) || self.tail_radial_stations < 1 {
            return bad(
                "tail_samples_per_revolution",
                self.tail_samples_per_revolution,
                "a power of two >= 64 and at least one station",
            );
        }
        for (name, v) in [
            ("wake_release_samples", self.wake_release_samples),
            (
                "wake_age_samples_per_revolution",
                self.wake_age_samples_per_revolution,
            ),
        ] {
            if !(v.is_power_of_two() && v >= 8 && v <= self.samples_per_revolution) {
                return bad(
                    name,
                    v,
                    "a power of two >= 8 not above samples_per_revolution",
                );
            }
        }
        if !(self.wake_max_age_revolutions > 0.0 && self.wake_max_age_revolutions <= 6.0) {
            return Err(SourceError::InvalidParameter {
                name: "wake_max_age_revolutions",
                value: self.wake_max_age_revolutions,
                expected: "an age in (0, 6] revolutions",
            });
        }
        if !(self.min_evaluation_distance_radii >= 2.0
            && self.min_evaluation_distance_radii.is_finite())
        {
            return Err(SourceError::InvalidParameter {
                name: "min_evaluation_distance_radii",
                value: self.min_evaluation_distance_radii,
                expected: "at least 2 radii",
            });
        }
        Ok(())
    }
}

/// The helicopter's noise sources.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct HelicopterSources {
    /// The main rotor.
    pub main_rotor: RotorGeometry,
    /// The tail rotor, if modelled.
    pub tail_rotor: Option<TailRotor>,
}

impl HelicopterSources {
    /// The main rotor of `helicopter` ([`RotorGeometry::main_rotor`]) and the
    /// EC135-fenestron-like tail rotor.
    pub fn of(helicopter: &Helicopter) -> HelicopterSources {
        HelicopterSources {
            main_rotor: RotorGeometry::main_rotor(helicopter),
            tail_rotor: Some(TailRotor::ec135_fenestron_like()),
        }
    }
}

/// Band levels per direction (`[direction][band]`, dB re 20 µPa) of each component and of
/// their energetic sum.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EmissionSpectra {
    /// Main-rotor thickness harmonics.
    pub thickness_db: Vec<Vec<f64>>,
    /// Main-rotor loading harmonics of the steady-periodic loads.
    pub loading_db: Vec<Vec<f64>>,
    /// Main-rotor BVI harmonics (loading noise of the BVI load increment).
    pub bvi_db: Vec<Vec<f64>>,
    /// Main-rotor broadband.
    pub broadband_db: Vec<Vec<f64>>,
    /// Tail-rotor harmonics (thickness + loading).
    pub tail_rotor_db: Vec<Vec<f64>>,
    /// Everything. The main-rotor components are summed coherently (same harmonics), the
    /// others by energy.
    pub total_db: Vec<Vec<f64>>,
    /// Main-rotor torque of the blade loads, N m (drives the tail-rotor thrust).
    pub main_rotor_torque_n_m: f64,
    /// Tail-rotor thrust used, N.
    pub tail_rotor_thrust_n: f64,
}

/// One rotor prepared for radiation at one instant.
struct PreparedRotor {
    elements: Vec<BladeElement>,
    frame: RotorFrame,
    kinematics: KinematicsTable,
    loads: LoadTable,
    bvi: Option<LoadTable>,
    hub_position_body_m: Vector3<f64>,
    rotor_speed_rad_s: f64,
    blade_offsets_rad: Vec<f64>,
    torque_n_m: f64,
}

#[allow(clippy::too_many_arguments)]
fn prepare_rotor(
    rotor: &RotorGeometry,
    normal_body: &Vector3<f64>,
    air_velocity_body: &Vector3<f64>,
    thrust_n: f64,
    induced_inflow: f64,
    motion: BladeMotion,
    density: f64,
    c: f64,
    stations: usize,
    samples: usize,
) -> PreparedRotor {
    let frame = RotorFrame::new(
        normal_body,
        air_velocity_body,
        rotor.counter_clockwise_about_thrust,
        &Vector3::x(),
    );
    let elements = blade_elements(
        rotor.radius_m,
        rotor.root_cutout_fraction,
        rotor.chord_m,
        rotor.thickness_ratio_root,
        rotor.thickness_ratio_tip,
        stations,
    );
    let load_inputs = LoadInputs {
        rotor_speed_rad_s: rotor.rotor_speed_rad_s,
        radius_m: rotor.radius_m,
        blades: rotor.blades,
        thrust_n,
        induced_inflow_ratio: induced_inflow,
        hub_velocity_a_m_s: frame.hub_velocity_a_m_s,
        density_kg_m3: density,
        profile_drag_coefficient: rotor.profile_drag_coefficient,
    };
    let loads = steady_load_table(&load_inputs, &elements, &motion, samples);
    let torque_n_m = rotor_torque_n_m(&loads, &elements, &motion, rotor.blades);
    let kinematics = kinematics_table(
        &elements,
        &motion,
        rotor.rotor_speed_rad_s,
        &frame.hub_velocity_a_m_s,
        c,
        samples,
    );
    PreparedRotor {
        elements,
        frame,
        kinematics,
        loads,
        bvi: None,
        hub_position_body_m: rotor.hub_position_body_m,
        rotor_speed_rad_s: rotor.rotor_speed_rad_s,
        blade_offsets_rad: rotor.blade_azimuth_offsets_rad.clone(),
        torque_n_m,
    }
}

impl PreparedRotor {
    /// Everything the per-direction radiation needs that does not depend on the direction:
    /// the [`CompactRadiator`] tables (kinematics, loads, BVI loads and their derivatives)
    /// and the harmonic-to-band map with the blade-sum weights.
    /// With `summed`, the BVI loads are merged into the steady ones
    /// ([`CompactRadiator::new_summed`]): for the total alone.
    fn radiation(&self, density: f64, c: f64, grid: &BandGrid, summed: bool) -> Option<Radiation> {
        let inputs = RadiationInputs {
            elements: &self.elements,
            kinematics: &self.kinematics,
            loads: &self.loads,
            bvi_loads: self.bvi.as_ref(),
            rotor_speed_rad_s: self.rotor_speed_rad_s,
            hub_velocity_a_m_s: self.frame.hub_velocity_a_m_s,
            speed_of_sound_m_s: c,
            density_kg_m3: density,
        };
        let radiator = if summed {
            CompactRadiator::new_summed(&inputs)?
        } else {
            CompactRadiator::new(&inputs)?
        };
        let harmonics = radiator.samples() / 2 + 1;
        let shaft_hz = self.rotor_speed_rad_s / TAU;
        let edges: Vec<(f64, f64)> = grid
            .bands()
            .iter()
            .map(|b| (b.lower_edge_hz(), b.upper_edge_hz()))
            .collect();
        // Harmonic n of the rotor is blade 0's times Σ_k e^{i n δ_k} (rotor_coefficients);
        // its mean square is 2|c_n|² |Σ_k e^{i n δ_k}|² (band_mean_square_pa2).
        let harmonic_bands = (1..harmonics)
            .filter_map(|n| {
                let f = n as f64 * shaft_hz;
                let band = edges.iter().position(|&(lo, hi)| f >= lo && f < hi)?;
                let s: num_complex::Complex64 = self
                    .blade_offsets_rad
                    .iter()
                    .map(|d| num_complex::Complex64::from_polar(1.0, n as f64 * d))
                    .sum();
                Some((n, band, 2.0 * s.norm_sqr()))
            })
            .collect();
        Some(Radiation {
            radiator,
            harmonic_bands,
            bands: grid.len(),
        })
    }
}

/// The direction-independent part of a rotor's radiation (see [`PreparedRotor::radiation`]).
struct Radiation {
    radiator: CompactRadiator,
    /// `(harmonic n, band index, 2 |Σ_k e^{i n δ_k}|²)` of every harmonic inside the grid.
    harmonic_bands: Vec<(usize, usize, f64)>,
    bands: usize,
}

impl Radiation {
    /// Band mean squares of harmonic coefficients of blade 0, Pa².
    fn band_ms(&self, blade0: &[num_complex::Complex64]) -> Vec<f64> {
        let mut out = vec![0.0; self.bands];
        for &(n, band, weight) in &self.harmonic_bands {
            out[band] += weight * blade0[n].norm_sqr();
        }
        out
    }
}

/// Band mean squares of a prepared rotor at the observer `x0_body` (relative to the main hub,
/// in H), Pa²: thickness, loading, BVI, and the coherent sum of the three (with
/// `components == false` only the sum; the others are empty). `None` if near sonic.
fn rotor_band_ms(
    p: &PreparedRotor,
    r: &Radiation,
    x0_body: &Vector3<f64>,
    components: bool,
) -> Option<[Vec<f64>; 4]> {
    let x0_a = p.frame.body_to_a(&(x0_body - p.hub_position_body_m));
    if components {
        let BladeSignals {
            thickness_pa,
            loading_pa,
            bvi_pa,
        } = r.radiator.signals(&x0_a)?;
        let total: Vec<f64> = (0..thickness_pa.len())
            .map(|j| thickness_pa[j] + loading_pa[j] + bvi_pa[j])
            .collect();
        let (ct, cl) = harmonic_coefficients_pair(&thickness_pa, &loading_pa);
        let (cb, ctot) = harmonic_coefficients_pair(&bvi_pa, &total);
        Some([
            r.band_ms(&ct),
            r.band_ms(&cl),
            r.band_ms(&cb),
            r.band_ms(&ctot),
        ])
    } else {
        let total = r.radiator.total_pa(&x0_a)?;
        let (ctot, _) = harmonic_coefficients_pair(&total, &vec![0.0; total.len()]);
        Some([vec![], vec![], vec![], r.band_ms(&ctot)])
    }
}

/// Band levels of the whole helicopter towards each direction of `directions_body` (H frame,
/// need not be unit vectors) at `distance_m`, at time `time_s` of `history` (see the module
/// documentation). Deterministic, whatever the number of threads.
pub fn emission_band_levels(
    sources: &HelicopterSources,
    history: &StateHistory,
    time_s: f64,
    directions_body: &[Vector3<f64>],
    distance_m: f64,
    grid: &BandGrid,
    options: &SourceOptions,
) -> Result<EmissionSpectra, SourceError> {
    emission_levels(
        sources,
        history,
        time_s,
        directions_body,
        distance_m,
        grid,
        options,
        true,
    )
}

/// The total and tail-rotor band levels of the whole helicopter (`[direction][band]`, dB re
/// 20 µPa), as in [`EmissionSpectra`].
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct EmissionTotals {
    /// Tail-rotor harmonics (thickness + loading).
    pub tail_rotor_db: Vec<Vec<f64>>,
    /// Everything (see [`EmissionSpectra::total_db`]).
    pub total_db: Vec<Vec<f64>>,
    /// Main-rotor torque of the blade loads, N m.
    pub main_rotor_torque_n_m: f64,
    /// Tail-rotor thrust used, N.
    pub tail_rotor_thrust_n: f64,
}

/// [`emission_band_levels`] without the breakdown by source: the total and the tail rotor
/// only, which is what the virtual flight test needs. Each direction costs less: the main
/// rotor's thickness, loading and BVI pressures are summed per sample and resampled as one
/// signal ([`CompactRadiator::total_pa`], with the BVI loads merged into the steady ones),
/// and one FFT replaces two. Equal to [`emission_band_levels`]'s `total_db` and
/// `tail_rotor_db` to rounding (tested to 1e-6 dB).
pub fn emission_total_band_levels(
    sources: &HelicopterSources,
    history: &StateHistory,
    time_s: f64,
    directions_body: &[Vector3<f64>],
    distance_m: f64,
    grid: &BandGrid,
    options: &SourceOptions,
) -> Result<EmissionTotals, SourceError> {
    let s = emission_levels(
        sources,
        history,
        time_s,
        directions_body,
        distance_m,
        grid,
        options,
        false,
    )?;
    Ok(EmissionTotals {
        tail_rotor_db: s.tail_rotor_db,
        total_db: s.total_db,
        main_rotor_torque_n_m: s.main_rotor_torque_n_m,
        tail_rotor_thrust_n: s.tail_rotor_thrust_n,
    })
}

/// [`emission_band_levels`]; with `components == false` the thickness, loading, BVI and
/// broadband lists hold empty spectra.
#[allow(clippy::too_many_arguments)]
fn emission_levels(
    sources: &HelicopterSources,
    history: &StateHistory,
    time_s: f64,
    directions_body: &[Vector3<f64>],
    distance_m: f64,
    grid: &BandGrid,
    options: &SourceOptions,
    components: bool,
) -> Result<EmissionSpectra, SourceError> {
    options.validate()?;
    let main = &sources.main_rotor;
    main.validate()?;
    if !(distance_m.is_finite() && distance_m > 0.0) {
        return Err(SourceError::InvalidParameter {
            name: "distance_m",
            value: distance_m,
            expected: "a distance > 0 m",
        });
    }
    if !time_s.is_finite() {
        return Err(SourceError::InvalidParameter {
            name: "time_s",
            value: time_s,
            expected: "a finite time",
        });
    }
    for d in directions_body {
        if !(d.iter().all(|v| v.is_finite()) && d.norm() > 0.0) {
            return Err(SourceError::InvalidParameter {
                name: "directions_body",
                value: d.norm(),
                expected: "finite non-zero direction vectors",
            });
        }
    }
    let state = history.state_at(time_s);
    state.validate()?;
    let rho = state.density_kg_m3;
    let c = state.speed_of_sound_m_s;
    let v_body = state.air_velocity_body_m_s(main);
    if v_body.norm() >= 0.95 * c {
        return Err(SourceError::InvalidParameter {
            name: "advance_ratio",
            value: state.advance_ratio,
            expected: "a flight Mach number below 0.95",
        });
    }
    let ct = state.thrust_coefficient(main);
    let motion = BladeMotion {
        coning_rad: coning_angle_rad(main, ct),
        beta_1c_rad: 0.0,
        beta_1s_rad: 0.0,
    };
    let n = options.samples_per_revolution;
    let mut prepared = prepare_rotor(
        main,
        &state.tpp_normal_body,
        &v_body,
        state.thrust_n,
        state.induced_inflow_ratio(),
        motion,
        rho,
        c,
        options.radial_stations,
        n,
    );
    if options.include_bvi {
        let age_step = TAU / options.wake_age_samples_per_revolution as f64;
        let ages = (options.wake_max_age_revolutions
            * options.wake_age_samples_per_revolution as f64)
            .round()
            .max(1.0) as usize;
        let wake = if options.dynamic_wake && history.samples().len() > 1 {
            WakeGrid::dynamic(
                main,
                history,
                &options.wake,
                &prepared.frame.a_to_body,
                time_s,
                options.wake_release_samples,
                age_step,
                ages,
            )
        } else {
            WakeGrid::steady(
                &options.wake,
                &WakeDrivers::of_state(main, &state),
                options.wake_release_samples,
                age_step,
                ages,
            )
        };
        let bvi = bvi_load_table(
            &BviInputs {
                rotor: main,
                elements: &prepared.elements,
                motion: &motion,
                hub_velocity_a_m_s: prepared.frame.hub_velocity_a_m_s,
                density_kg_m3: rho,
                thrust_coefficient: ct,
                params: &options.wake,
                wake: &wake,
            },
            n,
        );
        prepared.bvi = Some(bvi);
    }
    let torque = prepared.torque_n_m;
    // Tail rotor.
    let mut tail_thrust = 0.0;
    let tail = match &sources.tail_rotor {
        Some(tr) => {
            tr.geometry.validate()?;
            let g = &tr.geometry;
            tail_thrust = tr.thrust_n(torque);
            let normal = TailRotor::thrust_direction_body(main.counter_clockwise_about_thrust);
            let speed = v_body.norm();
            let alpha = if speed > 0.0 {
                -(normal.dot(&v_body) / speed).clamp(-1.0, 1.0).asin()
            } else {
                0.0
            };
            let mu = speed * alpha.cos() / g.tip_speed_m_s();
            let ct_tr = g.thrust_coefficient(tail_thrust, rho);
            let lambda = glauert_inflow_ratio(ct_tr, mu, alpha);
            let induced = lambda + mu * alpha.tan();
            Some(prepare_rotor(
                g,
                &normal,
                &v_body,
                tail_thrust,
                induced,
                BladeMotion::default(),
                rho,
                c,
                options.tail_radial_stations,
                options.tail_samples_per_revolution,
            ))
        }
        None => None,
    };
    let r_eval = distance_m.max(options.min_evaluation_distance_radii * main.radius_m);
    let spread = (r_eval / distance_m).powi(2);
    let broadband: Vec<f64> = broadband_band_levels_db(main, ct, distance_m, grid)
        .into_iter()
        .map(|l| l + options.broadband_calibration_db)
        .collect();
    let invalid = SourceError::InvalidParameter {
        name: "samples_per_revolution",
        value: n as f64,
        expected: "load and kinematics tables of the same shape",
    };
    let main_radiation = prepared
        .radiation(rho, c, grid, !components)
        .ok_or(invalid.clone())?;
    let tail_radiation = match &tail {
        Some(tp) => Some(tp.radiation(rho, c, grid, true).ok_or(invalid)?),
        None => None,
    };
    let per_direction: Vec<Result<[Vec<f64>; 6], SourceError>> = directions_body
        .par_iter()
        .enumerate()
        .map(|(idx, dir)| {
            let e = dir.normalize() * r_eval;
            let x0 = e - v_body * (r_eval / c);
            let near = SourceError::NearSonic {
                direction_index: idx,
            };
            let [t, l, b, coherent] =
                rotor_band_ms(&prepared, &main_radiation, &x0, components).ok_or(near.clone())?;
            let tail_ms = match (&tail, &tail_radiation) {
                (Some(tp), Some(tr)) => {
                    let [_, _, _, total] = rotor_band_ms(tp, tr, &x0, false).ok_or(near)?;
                    total
                }
                _ => vec![0.0; grid.len()],
            };
            let to_db = |ms: &[f64]| {
                ms.iter()
                    .map(|&m| level_db(m * spread))
                    .collect::<Vec<f64>>()
            };
            let tail_db = to_db(&tail_ms);
            let broadband_db = if components {
                broadband.clone()
            } else {
                vec![]
            };
            let total: Vec<f64> = (0..grid.len())
                .map(|k| {
                    level_db(
                        coherent[k] * spread + tail_ms[k] * spread + mean_square_pa2(broadband[k]),
                    )
                })
                .collect();
            Ok([
                to_db(&t),
                to_db(&l),
                to_db(&b),
                broadband_db,
                tail_db,
                total,
            ])
        })
        .collect();
    let mut out = EmissionSpectra {
        thickness_db: Vec::with_capacity(directions_body.len()),
        loading_db: Vec::with_capacity(directions_body.len()),
        bvi_db: Vec::with_capacity(directions_body.len()),
        broadband_db: Vec::with_capacity(directions_body.len()),
        tail_rotor_db: Vec::with_capacity(directions_body.len()),
        total_db: Vec::with_capacity(directions_body.len()),
        main_rotor_torque_n_m: torque,
        tail_rotor_thrust_n: tail_thrust,
    };
    for r in per_direction {
        let [t, l, b, bb, tr, tot] = r?;
        out.thickness_db.push(t);
        out.loading_db.push(l);
        out.bvi_db.push(b);
        out.broadband_db.push(bb);
        out.tail_rotor_db.push(tr);
        out.total_db.push(tot);
    }
    Ok(out)
}

/// A **source-side helper** giving the operating state of steady flight for tests and
/// examples, with the quasi-steady force balance of DESIGN.md ("Trim"): thrust
/// `T = m g ẑ_up + ½ ρ f V² V̂` (weight plus fuselage drag), TPP normal along `T`,
/// `α_TPP = −asin(n·V̂)`, `μ = V cos α_TPP / (Ω R)`, Glauert inflow. The fuselage is taken
/// level (H3 along gravity); `flight_path_angle_rad` is positive in climb.
pub fn quasi_steady_flight_state(
    rotor: &RotorGeometry,
    mass_kg: f64,
    airspeed_m_s: f64,
    flight_path_angle_rad: f64,
    fuselage_drag_area_m2: f64,
    density_kg_m3: f64,
    speed_of_sound_m_s: f64,
) -> RotorOperatingState {
    let (sg, cg) = flight_path_angle_rad.sin_cos();
    let v_hat = Vector3::new(cg, 0.0, -sg);
    let weight = mass_kg * STANDARD_GRAVITY_M_S2;
    let drag = 0.5 * density_kg_m3 * fuselage_drag_area_m2 * airspeed_m_s * airspeed_m_s;
    let thrust = Vector3::new(0.0, 0.0, -weight) + v_hat * drag;
    let n = thrust.normalize();
    let alpha = -(n.dot(&v_hat)).clamp(-1.0, 1.0).asin();
    let mu = airspeed_m_s * alpha.cos() / rotor.tip_speed_m_s();
    let t = thrust.norm();
    let ct = rotor.thrust_coefficient(t, density_kg_m3);
    RotorOperatingState {
        thrust_n: t,
        advance_ratio: mu,
        tpp_angle_of_attack_rad: alpha,
        inflow_ratio: glauert_inflow_ratio(ct, mu, alpha),
        density_kg_m3,
        speed_of_sound_m_s,
        tpp_pitch_rate_rad_s: 0.0,
        tpp_roll_rate_rad_s: 0.0,
        tpp_normal_body: n,
        sideslip_rad: 0.0,
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::farassat_1a::blade_signals;
    use crate::spectrum::{band_mean_square_pa2, rotor_coefficients};

    /// The straightforward formulation of [`rotor_band_ms`]: [`blade_signals`], both FFT
    /// pairs, rotor coefficients and the band search per harmonic.
    fn reference_rotor_band_ms(
        p: &PreparedRotor,
        x0_body: &Vector3<f64>,
        density: f64,
        c: f64,
        grid: &BandGrid,
    ) -> Option<[Vec<f64>; 4]> {
        let x0_a = p.frame.body_to_a(&(x0_body - p.hub_position_body_m));
        let inputs = RadiationInputs {
            elements: &p.elements,
            kinematics: &p.kinematics,
            loads: &p.loads,
            bvi_loads: p.bvi.as_ref(),
            rotor_speed_rad_s: p.rotor_speed_rad_s,
            hub_velocity_a_m_s: p.frame.hub_velocity_a_m_s,
            speed_of_sound_m_s: c,
            density_kg_m3: density,
        };
        let s = blade_signals(&inputs, &x0_a)?;
        let total: Vec<f64> = (0..s.thickness_pa.len())
            .map(|j| s.thickness_pa[j] + s.loading_pa[j] + s.bvi_pa[j])
            .collect();
        let (ct, cl) = harmonic_coefficients_pair(&s.thickness_pa, &s.loading_pa);
        let (cb, ctot) = harmonic_coefficients_pair(&s.bvi_pa, &total);
        let shaft_hz = p.rotor_speed_rad_s / TAU;
        let bands = |c: &[num_complex::Complex64]| {
            band_mean_square_pa2(&rotor_coefficients(c, &p.blade_offsets_rad), shaft_hz, grid)
        };
        Some([bands(&ct), bands(&cl), bands(&cb), bands(&ctot)])
    }

    #[test]
    fn optimised_rotor_bands_equal_the_reference_formulation() {
        // A 6° descent at 35 m/s (strong BVI): main rotor with the steady wake's BVI loads,
        // and the tail rotor, towards directions all around, at 51 m.
        let sources = HelicopterSources::of(&Helicopter::ec135_like());
        let main = &sources.main_rotor;
        let (rho, c) = (1.225, 340.3);
        let state =
            quasi_steady_flight_state(main, 2700.0, 35.0, (-6f64).to_radians(), 1.1, rho, c);
        let v_body = state.air_velocity_body_m_s(main);
        let ct = state.thrust_coefficient(main);
        let motion = BladeMotion {
            coning_rad: coning_angle_rad(main, ct),
            beta_1c_rad: 0.0,
            beta_1s_rad: 0.0,
        };
        let options = SourceOptions::default();
        let n = options.samples_per_revolution;
        let mut rotor = prepare_rotor(
            main,
            &state.tpp_normal_body,
            &v_body,
            state.thrust_n,
            state.induced_inflow_ratio(),
            motion,
            rho,
            c,
            options.radial_stations,
            n,
        );
        let wake = WakeGrid::steady(
            &options.wake,
            &WakeDrivers::of_state(main, &state),
            options.wake_release_samples,
            TAU / options.wake_age_samples_per_revolution as f64,
            128,
        );
        rotor.bvi = Some(bvi_load_table(
            &BviInputs {
                rotor: main,
                elements: &rotor.elements,
                motion: &motion,
                hub_velocity_a_m_s: rotor.frame.hub_velocity_a_m_s,
                density_kg_m3: rho,
                thrust_coefficient: ct,
                params: &options.wake,
                wake: &wake,
            },
            n,
        ));
        let tr = sources.tail_rotor.as_ref().unwrap();
        let tail = prepare_rotor(
            &tr.geometry,
            &TailRotor::thrust_direction_body(main.counter_clockwise_about_thrust),
            &v_body,
            tr.thrust_n(rotor.torque_n_m),
            0.02,
            BladeMotion::default(),
            rho,
            c,
            options.tail_radial_stations,
            options.tail_samples_per_revolution,
        );
        let grid = BandGrid::standard_50_to_10k();
        let main_r = rotor.radiation(rho, c, &grid, false).unwrap();
        let tail_r = tail.radiation(rho, c, &grid, true).unwrap();
        let mut compared = 0;
        for k in 0..24 {
            let theta = (5.0 + 7.0 * k as f64).to_radians();
            let phi = (k as f64 * 137.5).to_radians();
            let dir = Vector3::new(
                theta.sin() * phi.cos(),
                theta.sin() * phi.sin(),
                theta.cos(),
            );
            let x0 = dir * 51.0 - v_body * (51.0 / c);
            let fast = rotor_band_ms(&rotor, &main_r, &x0, true).unwrap();
            let reference = reference_rotor_band_ms(&rotor, &x0, rho, c, &grid).unwrap();
            let fast_tail = rotor_band_ms(&tail, &tail_r, &x0, false).unwrap();
            let reference_tail = reference_rotor_band_ms(&tail, &x0, rho, c, &grid).unwrap();
            let pairs = fast
                .iter()
                .zip(&reference)
                .chain([(&fast_tail[3], &reference_tail[3])]);
            // Bands within 100 dB of the spectrum's loudest agree to 1e-6 dB; quieter ones
            // (harmonics cancelled by the blade sum, rounding noise) to 1e-10 of its energy.
            for (a, b) in pairs {
                let loudest = b.iter().fold(0.0, |m: f64, v| m.max(*v));
                for (x, y) in a.iter().zip(b) {
                    let (lx, ly) = (level_db(*x), level_db(*y));
                    if ly > level_db(loudest) - 100.0 {
                        assert!((lx - ly).abs() < 1e-6, "{lx} vs {ly} dB at direction {k}");
                        compared += 1;
                    } else {
                        assert!((x - y).abs() <= 1e-10 * loudest, "{x} vs {y} Pa² ({k})");
                    }
                }
            }
        }
        // Of the 24 x 5 x 24 band levels, the tones up to N/2 harmonics (3.4 kHz main,
        // 15 kHz tail): about half are compared at 1e-6 dB.
        assert!(compared > 1200, "{compared}");
    }

    #[test]
    fn totals_equal_the_total_of_the_breakdown() {
        // A 6° descent (BVI) steady and with a pitch-up history (dynamic wake), 30 directions.
        let sources = HelicopterSources::of(&Helicopter::ec135_like());
        let grid = BandGrid::standard_50_to_10k();
        let options = SourceOptions::default();
        let dirs: Vec<Vector3<f64>> = (0..30)
            .map(|k| {
                let theta = (3.0 + 5.5 * k as f64).to_radians();
                let phi = (k as f64 * 137.5).to_radians();
                Vector3::new(
                    theta.sin() * phi.cos(),
                    theta.sin() * phi.sin(),
                    theta.cos(),
                )
            })
            .collect();
        let base = quasi_steady_flight_state(
            &sources.main_rotor,
            2700.0,
            35.0,
            (-6f64).to_radians(),
            1.1,
            1.225,
            340.3,
        );
        let pitch_up = StateHistory::new(
            (0..=20)
                .map(|k| {
                    let t = -2.0 + 0.1 * k as f64;
                    let mut s = base;
                    s.tpp_pitch_rate_rad_s = (15f64.to_radians() * (1.0 + t)).max(0.0);
                    hemiprint::source::StateSample {
                        time_s: t,
                        state: s,
                    }
                })
                .collect(),
        )
        .unwrap();
        for history in [StateHistory::steady(base).unwrap(), pitch_up] {
            let full =
                emission_band_levels(&sources, &history, 0.0, &dirs, 1.0, &grid, &options).unwrap();
            let totals =
                emission_total_band_levels(&sources, &history, 0.0, &dirs, 1.0, &grid, &options)
                    .unwrap();
            assert_eq!(totals.main_rotor_torque_n_m, full.main_rotor_torque_n_m);
            for (a, b) in [
                (&totals.total_db, &full.total_db),
                (&totals.tail_rotor_db, &full.tail_rotor_db),
            ] {
                for (x, y) in a.iter().flatten().zip(b.iter().flatten()) {
                    // Empty bands sit at the floor in both.
                    assert!((x - y).abs() < 1e-6, "{x} vs {y} dB");
                }
            }
            // BVI is in the totals: the descent is far above the steady loading somewhere.
            let bvi_excess = full
                .total_db
                .iter()
                .flatten()
                .zip(full.loading_db.iter().flatten())
                .map(|(t, l)| t - l)
                .fold(f64::MIN, f64::max);
            assert!(bvi_excess > 10.0, "{bvi_excess}");
        }
    }
}
