//! A database's emission as ECAC Doc 32 hemispheres: for a steady flight condition `(V, γ)`,
//! the levels a Doc 32 tool needs at 60 m on the 10° grid of azimuth and polar angle.
//!
//! For each condition: the steady straight flight at airspeed `V` and path angle `γ` (no
//! wind, heading north, 150 m above the ground of the reference atmosphere) is trimmed with
//! the database's helicopter at the stated mass, its keys located in the database, and each
//! grid bin's direction — given in the hemisphere frame of the track (Doc 32 Eq. 3: x along
//! the track, no pitch) — turned into the helicopter frame of the trimmed attitude, where the
//! database's emission is interpolated as in every prediction (the direction fill across
//! conditions included). The emission is then re-mapped by the Doppler factor of that
//! direction for the steady flight when the database's effects include `doppler` (a Doc 32
//! hemisphere holds the spectrum as heard: the method applies no Doppler shift), and taken
//! from 1 m to the reference distance `r_h` with the reference atmosphere's absorption:
//! `L_h = L_1m − 20 lg r_h − α_b r_h` (guidance Eq. 24-27 read backwards). A bin whose
//! direction is extrapolated beyond the database's coverage
//! ([`super::emission::DirectionFill::EXTRAPOLATED_SHARE`]) is written missing.

use super::FootprintError;
use super::emission::DirectionFill;
use super::predictor::Predictor;
use crate::acoustics::absorption::band_absorption_db_per_m;
use crate::acoustics::doppler::{doppler_frequency_factor, remap_levels_db};
use crate::database::{DOC32_REFERENCE_DISTANCE_M, Doc32Hemisphere, icao_reference_atmosphere};
use crate::domain::atmosphere::Wind;
use crate::flight::state::FlightState;
use crate::flight::{fuselage_attitude, trim};
use crate::geometry::frames::directivity_of_body_vector;
use crate::interpolation::hemisphere_direction;
use nalgebra::Vector3;

/// Height of the steady flight a hemisphere is exported for, m (its density and the
/// speed of sound of the Doppler factor; the hemisphere itself is at `r_h`).
pub const EXPORT_HEIGHT_M: f64 = 150.0;

/// One exported hemisphere and how well the database supports it.
#[derive(Debug, Clone, PartialEq)]
pub struct ExportedHemisphere {
    /// The hemisphere.
    pub hemisphere: Doc32Hemisphere,
    /// The condition's keys lie outside the database's hull (projected onto it).
    pub outside_hull: bool,
    /// Share of the grid's bins written (the rest are extrapolated, written missing).
    pub covered_share: f64,
}

/// The Doc 32 hemisphere of each condition `(V m/s, γ deg)` at mass `mass_kg`, on a grid
/// of `step_deg` (10 in Doc 32) from the database of `predictor` (module documentation).
pub fn doc32_hemispheres(
    predictor: &Predictor,
    conditions: &[[f64; 2]],
    mass_kg: f64,
    step_deg: f64,
) -> Result<Vec<ExportedHemisphere>, FootprintError> {
    if !(step_deg.is_finite() && step_deg > 0.0 && (90.0 / step_deg).fract() == 0.0) {
        return Err(FootprintError::Input(format!(
            "grid step {step_deg} deg: expected a divisor of 90"
        )));
    }
    if !(mass_kg.is_finite() && mass_kg > 0.0) {
        return Err(FootprintError::Input(format!(
            "mass {mass_kg} kg: expected a positive finite number"
        )));
    }
    let atmosphere = icao_reference_atmosphere();
    let wind = Wind::default();
    let bands = predictor.bands();
    let n = bands.len();
    let alpha = band_absorption_db_per_m(bands, &atmosphere);
    let r_h = DOC32_REFERENCE_DISTANCE_M;
    let to_reference: Vec<f64> = alpha
        .iter()
        .map(|a| -20.0 * r_h.log10() - a * r_h)
        .collect();
    let steps = (180.0 / step_deg).round() as usize;
    let azimuth: Vec<f64> = (0..=steps).map(|i| -90.0 + i as f64 * step_deg).collect();
    let polar: Vec<f64> = (0..=steps).map(|i| i as f64 * step_deg).collect();
    let doppler = predictor.effects().contains("doppler");
    let c = atmosphere.speed_of_sound_m_s_at(EXPORT_HEIGHT_M);
    let shaft_tilt = predictor.helicopter().shaft_tilt_deg().to_radians();
    let mut scratch = predictor.blend_scratch();
    let mut out = Vec::with_capacity(conditions.len());
    for &[v, gamma] in conditions {
        if !(v.is_finite() && v > 0.0 && gamma.is_finite() && gamma.abs() < 90.0) {
            return Err(FootprintError::Input(format!(
                "condition ({v} m/s, {gamma} deg): expected a positive airspeed and a path angle within +-90 deg"
            )));
        }
        let (sg, cg) = gamma.to_radians().sin_cos();
        let velocity = Vector3::new(0.0, v * cg, v * sg);
        let mut state = FlightState::steady(Vector3::new(0.0, 0.0, EXPORT_HEIGHT_M), velocity);
        let trimmed = trim(
            predictor.helicopter(),
            mass_kg,
            &atmosphere,
            Some(&wind),
            &state,
        );
        state.attitude = fuselage_attitude(&trimmed.tpp_normal, 0.0, shaft_tilt);
        let keyed = predictor.quasi_steady(&[state], mass_kg, &atmosphere, &wind);
        let key = predictor.locate_keys(&keyed).remove(0);
        let offset = predictor.effects().emission_azimuth_offset_deg(&keyed[0]);
        let ground_to_body = predictor.emission_rotation(&state);
        let track_to_ground = state.track_frame_attitude().body_to_ground();
        let mut levels_db = vec![f32::NAN; azimuth.len() * polar.len() * n];
        let mut covered = 0usize;
        for (ia, &phi) in azimuth.iter().enumerate() {
            for (ip, &theta) in polar.iter().enumerate() {
                let d = hemisphere_direction(phi, theta);
                let e_ground = track_to_ground * Vector3::new(d[0], d[1], d[2]);
                let direction = directivity_of_body_vector(&(ground_to_body * e_ground))
                    .with_azimuth_offset(offset);
                let (levels, ln_d, extrapolated, _) =
                    predictor.blend_direction(&key.weights, direction.plane_point(), &mut scratch);
                if extrapolated > DirectionFill::EXTRAPOLATED_SHARE {
                    continue;
                }
                let factor = if doppler {
                    doppler_frequency_factor((velocity.dot(&e_ground) / c).clamp(-0.95, 0.95))
                } else {
                    1.0
                };
                let ratio = factor / ln_d.exp();
                let heard = if (ratio - 1.0).abs() < 1e-12 {
                    levels.to_vec()
                } else {
                    remap_levels_db(levels, bands, ratio)
                };
                let bin = (ia * polar.len() + ip) * n;
                for (b, l) in heard.iter().enumerate() {
                    if l.is_finite() {
                        levels_db[bin + b] = (l + to_reference[b]) as f32;
                    }
                }
                covered += 1;
            }
        }
        out.push(ExportedHemisphere {
            hemisphere: Doc32Hemisphere {
                name: Doc32Hemisphere::condition_name(v, gamma),
                airspeed_m_s: v,
                path_angle_deg: gamma,
                mass_kg: Some(mass_kg),
                rotor_speed_rpm: Some(trimmed.rotor_speed_rad_s * 30.0 / std::f64::consts::PI),
                reference_distance_m: r_h,
                reference_atmosphere: atmosphere,
                azimuth_deg: azimuth.clone(),
                polar_deg: polar.clone(),
                levels_db,
            },
            outside_hull: key.outside_hull,
            covered_share: covered as f64 / (azimuth.len() * polar.len()) as f64,
        });
    }
    Ok(out)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::database::{DOC32_DEFAULT_EFFECTS, Database, Doc32Set, read_database};
    use crate::effects::EffectList;
    use crate::geometry::frames::Attitude;

    /// The shipped database's emission at 60 m/s level, exported and read back as a Doc 32
    /// database, in directions well inside its coverage: what remains is the grid's
    /// interpolation (bilinear in energy between bins of the seed's dB-linear field).
    /// Measured: LA rms 0.057 dB, worst 0.14 dB on the 10° grid; 0.032 / 0.068 dB on 2°.
    #[test]
    fn exported_emission_reads_back_in_covered_directions() {
        let db = read_database(std::path::Path::new(concat!(
            env!("CARGO_MANIFEST_DIR"),
            "/database/default.hemi"
        )))
        .unwrap();
        let seed = Predictor::new(&db).unwrap();
        let a = crate::acoustics::weighting::band_a_weighting_db(&db.bands);
        let la = |l: &[f64]| {
            let e: f64 = l
                .iter()
                .zip(&a)
                .filter(|(x, _)| x.is_finite())
                .map(|(x, w)| 10f64.powf((x + w) / 10.0))
                .sum();
            10.0 * e.log10()
        };
        for (step, rms_limit, worst_limit) in [(10.0, 0.15, 0.4), (2.0, 0.04, 0.1)] {
            let exported = doc32_hemispheres(&seed, &[[60.0, 0.0]], 2600.0, step).unwrap();
            assert!(!exported[0].outside_hull && exported[0].covered_share > 0.5);
            let set = Doc32Set {
                hemispheres: vec![exported[0].hemisphere.clone()],
                scaling_factor: 2.0,
            };
            let effects = EffectList::parse(DOC32_DEFAULT_EFFECTS).unwrap();
            let doc_db =
                Database::from_doc32("t", set, db.bands.clone(), db.helicopter.clone(), &effects)
                    .unwrap();
            let doc = Predictor::new(&doc_db).unwrap();
            let atmosphere = icao_reference_atmosphere();
            let wind = Wind::default();
            let velocity = Vector3::new(0.0, 60.0, 0.0);
            let mut state = FlightState::steady(Vector3::new(0.0, 0.0, EXPORT_HEIGHT_M), velocity);
            let trimmed = trim(&db.helicopter, 2600.0, &atmosphere, Some(&wind), &state);
            let tilt = db.helicopter.shaft_tilt_deg().to_radians();
            state.attitude = fuselage_attitude(&trimmed.tpp_normal, 0.0, tilt);
            let keyed = seed.quasi_steady(&[state], 2600.0, &atmosphere, &wind);
            let key = seed.locate_keys(&keyed).remove(0);
            let body = seed.emission_rotation(&state);
            // The track frame of a level flight north.
            let track = Attitude::default().body_to_ground();
            let c = atmosphere.speed_of_sound_m_s_at(EXPORT_HEIGHT_M);
            let (mut s1, mut s2) = (seed.blend_scratch(), doc.blend_scratch());
            let (mut sum2, mut count, mut worst) = (0.0, 0, 0.0f64);
            for phi in [-60.0, -37.0, -15.0, 0.0, 12.0, 33.0, 55.0] {
                for theta in [40.0, 55.0, 70.0, 85.0, 97.0, 111.0, 126.0, 140.0] {
                    let d = hemisphere_direction(phi, theta);
                    let d = Vector3::new(d[0], d[1], d[2]);
                    let e = track * d;
                    let p_body = directivity_of_body_vector(&(body * e)).plane_point();
                    let (l1, ln_d, extrapolated, _) =
                        seed.blend_direction(&key.weights, p_body, &mut s1);
                    if extrapolated > 0.0 {
                        continue;
                    }
                    let factor = doppler_frequency_factor(velocity.dot(&e) / c);
                    let l1 = remap_levels_db(l1, &db.bands, factor / ln_d.exp());
                    let p_track = directivity_of_body_vector(&d).plane_point();
                    let (l2, _, _, _) = doc.blend_direction(&[(0, 1.0)], p_track, &mut s2);
                    let diff = la(l2) - la(&l1);
                    sum2 += diff * diff;
                    count += 1;
                    worst = worst.max(diff.abs());
                }
            }
            assert!(count >= 30, "{count} covered directions");
            let rms = (sum2 / count as f64).sqrt();
            eprintln!("step {step} deg: {count} directions, LA rms {rms:.3} dB, worst {worst:.3}");
            assert!(
                rms < rms_limit && worst < worst_limit,
                "step {step}: rms {rms}, worst {worst}"
            );
        }
    }
}
