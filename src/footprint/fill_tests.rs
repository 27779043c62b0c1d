//! The direction fill across conditions ([`super::emission::DirectionFill`]) on two
//! conditions of constant level whose coverages differ: the rule's closed-form values inside,
//! on the boundary, in the fade zone, beyond, and its continuity.

use super::emission::DirectionFill;
use super::predictor::Predictor;
use crate::acoustics::bands::BandGrid;
use crate::database::{
    Database, DatabaseMeta, DirectivitySample, EmissionState, FlightRecord, Hemisphere,
};
use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::domain::helicopter::Helicopter;
use crate::domain::{Ground, Microphone};
use crate::effects::EffectList;
use crate::interpolation::key_index::KeyNormalisation;

/// A hemisphere of `flight` at `keys`, `level_db + slope · u` in every band (`u` = θ3 cos φ3,
/// degrees: a field linear in the directivity plane, which the triangulation reproduces),
/// sampled on θ3 = 0..=`theta_max` in 10° steps and φ3 every 15° (φ3 = 0 included).
fn hemisphere(
    flight: u32,
    keys: [f64; 3],
    theta_max: u32,
    (level_db, slope): (f32, f32),
    bands: usize,
) -> Hemisphere {
    let mut samples = Vec::new();
    for theta in (0..=theta_max).step_by(10) {
        for ip in 0..24 {
            if theta == 0 && ip > 0 {
                continue;
            }
            let phi = -180.0 + ip as f32 * 15.0;
            let u = theta as f32 * phi.to_radians().cos();
            samples.push(DirectivitySample {
                theta3_deg: theta as f32,
                phi3_deg: phi,
                mic: 0,
                reception_s: 0.0,
                distance_m: 100.0,
                doppler_factor: 1.0,
                levels_db: vec![level_db + slope * u; bands],
            });
        }
    }
    Hemisphere {
        flight,
        t_s: 0.0,
        keys,
        state: EmissionState {
            position_m: [0.0; 3],
            velocity_m_s: [0.0; 3],
            attitude_deg: [0.0; 3],
            airspeed_m_s: 0.0,
            flight_path_angle_deg: 0.0,
            acceleration_along_m_s2: 0.0,
            load_factor: 1.0,
            body_rate_deg_s: [0.0; 3],
            alpha_tpp_rate_deg_s: 0.0,
            sideslip_deg: 0.0,
        },
        samples: samples.into(),
    }
}

fn database(hemispheres: Vec<Hemisphere>) -> Database {
    let flights = hemispheres.iter().map(|h| h.flight).max().unwrap_or(0) as usize + 1;
    let keys: Vec<[f64; 3]> = hemispheres.iter().map(|h| h.keys).collect();
    Database {
        meta: DatabaseMeta {
            campaign_name: "direction fill".into(),
            program_version: "test".into(),
            emission_step_s: 0.5,
            frame_s: 0.5,
            background_db: 0.0,
            excluded_flights: vec![],
        },
        bands: BandGrid::standard_50_to_10k(),
        helicopter: Helicopter::ec135_like(),
        effects: EffectList::parse("none").unwrap().infos(),
        normalisation: KeyNormalisation::from_keys(&keys).unwrap(),
        key_metric: Default::default(),
        microphones: vec![Microphone {
            id: "M".into(),
            x_m: 0.0,
            y_m: 0.0,
            ground_z_m: 0.0,
            height_m: 1.2,
            ground: Ground::Grass,
        }],
        flights: (0..flights)
            .map(|i| FlightRecord {
                id: format!("F{i}"),
                description: String::new(),
                mass_kg: 2500.0,
                atmosphere: Atmosphere::default(),
                wind: Wind::default(),
            })
            .collect(),
        hemispheres,
        kind: Default::default(),
        condition_blend: Default::default(),
    }
}

/// Condition A (flight 0) covers θ3 <= 40° at 80 dB; condition B (flight 1, another key)
/// covers θ3 <= 80° at 70 − 0.2 u dB.
fn two_conditions() -> Predictor {
    let n = BandGrid::standard_50_to_10k().len();
    let db = database(vec![
        hemisphere(0, [2.0, 0.006, 0.20], 40, (80.0, 0.0), n),
        hemisphere(1, [4.0, 0.007, 0.25], 80, (70.0, -0.2), n),
    ]);
    Predictor::new(&db).unwrap()
}

/// Condition A's filled value at plane point `(u, 0)`: (level of band 0, e, distance).
fn at(predictor: &Predictor, u: f64) -> (f64, f64, f64) {
    let mut scratch = predictor.blend_scratch();
    let a = (0..predictor.condition_count())
        .find(|&c| predictor.condition_key(c) == Some([2.0, 0.006, 0.20]))
        .unwrap();
    let (levels, _, e, d) = predictor.blend_direction(&[(a, 1.0)], [u, 0.0], &mut scratch);
    (levels[0], e, d)
}

#[test]
fn inside_its_coverage_a_condition_keeps_its_own_value() {
    let (l, e, d) = at(&two_conditions(), 20.0);
    assert!(
        (l - 80.0).abs() < 1e-9 && e == 0.0 && d == 0.0,
        "{l} {e} {d}"
    );
}

#[test]
fn a_direction_on_the_coverage_boundary_is_inside() {
    let (l, e, d) = at(&two_conditions(), 40.0);
    assert!((l - 80.0).abs() < 1e-9, "{l}");
    assert!(
        e <= DirectionFill::EXTRAPOLATED_SHARE && d < 1e-9,
        "{e} {d}"
    );
}

#[test]
fn beyond_a_fade_width_a_covering_neighbour_gives_the_directivity() {
    // d_A = 20° > δ: b_A = 0, C = b_B = 1, so ω_A = 0 and ω_B = 1: A's edge value at
    // q = (40, 0) plus B's change from q to p, 80 − 0.2 (60 − 40) = 76 dB (B's own level,
    // 58 dB there, does not enter).
    let (l, e, d) = at(&two_conditions(), 60.0);
    assert!(
        (l - 76.0).abs() < 1e-4 && e.abs() < 1e-12 && d.abs() < 1e-12,
        "{l} {e} {d}"
    );
}

#[test]
fn in_the_fade_zone_the_value_is_the_weighted_blend() {
    // d_A = 5° = δ/2: b_A = ½, C = 1, ω_A = ω_B = ½: ½ 80 + ½ (80 − 0.2 · 5) = 79.5 dB;
    // e = ½ · ½.
    let u = 40.0 + 0.5 * DirectionFill::FADE_DEG;
    let (l, e, d) = at(&two_conditions(), u);
    assert!((l - 79.5).abs() < 1e-4, "{l}");
    assert!((e - 0.25).abs() < 1e-9 && (d - 2.5).abs() < 1e-9, "{e} {d}");
}

#[test]
fn beyond_every_coverage_the_own_projection_stays_and_is_flagged() {
    // d_A = 60°, d_B = 20°: no neighbour covers (C = 0), A's projection onto its edge.
    let (l, e, d) = at(&two_conditions(), 100.0);
    assert!((l - 80.0).abs() < 1e-9, "{l}");
    assert!(
        e > DirectionFill::EXTRAPOLATED_SHARE && (d - 60.0).abs() < 1e-9,
        "{e} {d}"
    );
}

#[test]
fn the_filled_value_is_continuous_in_the_direction() {
    let p = two_conditions();
    let mut last = at(&p, 0.0).0;
    let mut u = 0.0;
    while u < 120.0 {
        u += 0.05;
        let l = at(&p, u).0;
        // The steepest part: beyond B's edge (u > 80°) the fill's 8 dB of B's change fades
        // out over one fade width, 0.8 dB/°, 0.04 dB per 0.05° step.
        assert!((l - last).abs() <= 0.041, "jump {last} -> {l} at u = {u}");
        last = l;
    }
}

#[test]
fn a_single_condition_has_no_fill_and_projects() {
    let n = BandGrid::standard_50_to_10k().len();
    let p = Predictor::new(&database(vec![hemisphere(
        0,
        [2.0, 0.006, 0.20],
        40,
        (80.0, 0.0),
        n,
    )]))
    .unwrap();
    let (l, e, d) = at(&p, 60.0);
    assert!(
        (l - 80.0).abs() < 1e-9 && e == 1.0 && (d - 20.0).abs() < 1e-9,
        "{l} {e} {d}"
    );
    let (l, e, _) = at(&p, 40.0);
    assert!((l - 80.0).abs() < 1e-9 && e == 0.0);
}

#[test]
fn conditions_of_the_same_flight_are_not_fill_neighbours() {
    // B of flight 0 as well: A keeps its projection at 60°.
    let n = BandGrid::standard_50_to_10k().len();
    let p = Predictor::new(&database(vec![
        hemisphere(0, [2.0, 0.006, 0.20], 40, (80.0, 0.0), n),
        hemisphere(0, [4.0, 0.007, 0.25], 80, (70.0, -0.2), n),
    ]))
    .unwrap();
    let (l, _, d) = at(&p, 60.0);
    assert!(
        (l - 80.0).abs() < 1e-9 && (d - 20.0).abs() < 1e-9,
        "{l} {d}"
    );
}

/// Condition `key`'s own value at plane point `(u, 0)` (level of band 0, e, distance).
fn own_at(predictor: &Predictor, key: [f64; 3], u: f64) -> (f64, f64, f64) {
    let mut scratch = predictor.blend_scratch();
    let c = (0..predictor.condition_count())
        .find(|&c| predictor.condition_key(c) == Some(key))
        .unwrap();
    let (levels, _, e, d) = predictor.blend_direction(&[(c, 1.0)], [u, 0.0], &mut scratch);
    (levels[0], e, d)
}

#[test]
fn a_pass_cut_by_a_cell_boundary_lends_each_half_the_directions_of_the_other() {
    // One flyover, its thrust coefficient drifting across the grid line C_T = 0.0056 of the
    // default 2e-4 cells: the early half (A, 0.00561) saw θ3 <= 40° at 80 dB, the late half
    // (B, 0.00559, within half a cell of A) saw θ3 <= 80° at 70 − 0.2 u dB.
    let n = BandGrid::standard_50_to_10k().len();
    let (a, b) = ([1.4, 0.00561, 0.17], [1.4, 0.00559, 0.17]);
    let pass = Predictor::new(&database(vec![
        hemisphere(0, a, 40, (80.0, 0.0), n),
        hemisphere(0, b, 80, (70.0, -0.2), n),
    ]))
    .unwrap();
    assert_eq!(pass.condition_count(), 2, "two cells, two conditions");
    // A, 20° beyond its own coverage, interpolates among B's directions there, measured:
    // inside, no extrapolation, B's level (70 − 0.2 · 60); B inside A's coverage keeps its own.
    let (l, e, d) = own_at(&pass, a, 60.0);
    assert!(
        (l - 58.0).abs() < 1e-9 && e == 0.0 && d == 0.0,
        "{l} {e} {d}"
    );
    let (l, e, _) = own_at(&pass, b, 20.0);
    assert!((l - 66.0).abs() < 1e-9 && e == 0.0, "{l} {e}");
    // Another flyover at B's key lends no directions, only its directivity's change from A's
    // coverage edge (the fill: 80 + 58 − 62); an instant of the pass more than half a cell
    // away lends nothing (A keeps its projection).
    let two = Predictor::new(&database(vec![
        hemisphere(0, a, 40, (80.0, 0.0), n),
        hemisphere(1, b, 80, (70.0, -0.2), n),
    ]))
    .unwrap();
    assert!((own_at(&two, a, 60.0).0 - 76.0).abs() < 1e-9);
    let far = [1.4, 0.00549, 0.17];
    let apart = Predictor::new(&database(vec![
        hemisphere(0, a, 40, (80.0, 0.0), n),
        hemisphere(0, far, 80, (70.0, -0.2), n),
    ]))
    .unwrap();
    let (l, _, d) = own_at(&apart, a, 60.0);
    assert!(
        (l - 80.0).abs() < 1e-9 && (d - 20.0).abs() < 1e-9,
        "{l} {d}"
    );
}
