//! `wind-refraction`: rays through the flight's wind and temperature profile instead of
//! straight lines (the seed tool's stated future work).
//!
//! The effect replaces the path's straight [`crate::propagation::Ray`] (it runs at order 0, before the level
//! terms): travel time, ray length (for absorption), ray-tube spreading (for
//! `spherical-spreading`), launch direction at the source (for theta3/phi3 at ingest and
//! in footprints) and the grazing angle at the ground all come from the eigenray between
//! source and microphone in the effective sound-speed profile
//! `c_eff(z) = c(T(z)) + u(z) cos ψ` ([`crate::propagation::Eigenray`]). Where no eigenray
//! exists (upward refraction: upwind, or a temperature lapse) the microphone is in an
//! acoustic shadow: the ray is continued from the limiting ray, flagged with
//! `ray.shadow = true`, and a per-band shadow attenuation ([`shadow_attenuation_db`]) is
//! added, with the rays' radius of curvature taken from the effective-sound-speed gradient
//! next to the ground where the first creeping mode lives ([`shadow_curvature_radius_m`]).
//!
//! Speed: rays are tabulated once per flight and receiver height, over
//! source height (161 nodes, 0-6.8 km), horizontal range (241 nodes, 0-30 km) and azimuth
//! relative to the wind (17 nodes uniform in `cos ψ`), each node built lazily on first use from one
//! fan of rays; [`PreparedPropagation::apply`] interpolates the table trilinearly. The
//! table stores every quantity relative to the straight ray of the same geometry (time
//! and length ratios, spreading excess, angle offsets), so that a uniform atmosphere gives
//! the straight ray exactly and interpolation errors are second order in the refraction.
//!
//! ```
//! use hemiprint::acoustics::bands::BandGrid;
//! use hemiprint::domain::{Atmosphere, Wind};
//! use hemiprint::effects::{EffectList, PropagationSetup};
//! use hemiprint::propagation::{PathGeometry, Propagator};
//! use nalgebra::Vector3;
//! let bands = BandGrid::standard_50_to_10k();
//! let atmosphere = Atmosphere::default();
//! let wind = Wind { speed_m_s: 5.0, from_deg: 270.0, reference_height_m: 10.0, shear_exponent: 0.2 };
//! let setup = PropagationSetup { bands: &bands, atmosphere: &atmosphere, wind: &wind, flow_resistivities_kpa_s_m2: &[200.0] };
//! let p = EffectList::parse("wind-refraction,spherical-spreading").unwrap().propagator(&setup).unwrap();
//! // Wind from the west blows east: a microphone 1.5 km east is downwind, one west upwind.
//! let level = |x: f64| {
//!     let path = PathGeometry::new(Vector3::new(0.0, 0.0, 150.0), Vector3::zeros(), Vector3::new(x, 0.0, 1.2), 1.2, 200.0);
//!     p.terms(&path).level_db[10]
//! };
//! assert!(level(1500.0) > level(-1500.0));
//! ```
//!
//! References: E. M. Salomons, *Computational Atmospheric Acoustics* (Kluwer, 2001)
//! (effective sound speed, ray model, ray-tube amplitude); A. D. Pierce, *Acoustics*
//! (ASA, 1989), ch. 8 (ray acoustics in stratified media) and ch. 9 (diffraction, creeping
//! waves); A. Berry & G. A. Daigle, J. Acoust. Soc. Am. 83 (1988) 2047-2058 (residue
//! series in the shadow of an upward-refracting atmosphere). See `THEORY.md section 10`.

use super::{
    Effect, EffectError, EffectInfo, PreparedPropagation, PropagationSetup, Stage, Variable,
};
use crate::domain::atmosphere::{Atmosphere, Wind};
use crate::propagation::rays::{Arrival, Endpoints, Profile, launch_angles};
use crate::propagation::{PathGeometry, PathTerms};
use std::sync::{Arc, OnceLock, RwLock};

/// The wind-refraction effect.
#[derive(Debug, Clone, Copy, Default)]
pub struct WindRefraction;

/// Top of the traced profile, m.
pub const PROFILE_TOP_M: f64 = 10_000.0;
/// Number of source-height nodes ([`node_height_m`]).
pub const HEIGHT_NODES: usize = 161;
/// Number of horizontal-range nodes ([`node_range_m`]).
pub const RANGE_NODES: usize = 241;
/// Largest tabulated horizontal range, m; farther paths use the last node.
pub const MAX_RANGE_M: f64 = 30_000.0;
/// Number of azimuth nodes of the table: `cos ψ` (the wind component along the path per
/// unit wind speed) uniform from 1 (downwind) to −1 (upwind), step 0.125.
pub const AZIMUTH_NODES: usize = 17;

/// `cos ψ` of azimuth node `k` (1 downwind, −1 upwind).
pub fn node_along_wind(k: usize) -> f64 {
    1.0 - 2.0 * k as f64 / (AZIMUTH_NODES - 1) as f64
}
/// Cap of the shadow attenuation, dB: turbulent scattering into the shadow limits the
/// measured excess attenuation to about 20-30 dB (Wiener & Keast, J. Acoust. Soc. Am. 31
/// (1959) 724-733); the lower end is taken.
pub const SHADOW_CAP_DB: f64 = 20.0;
/// `|a1'|`, magnitude of the first zero of the derivative of the Airy function
/// (Abramowitz & Stegun 1964, Table 10.13): the least-attenuated creeping mode over a
/// rigid ground.
pub const AIRY_DERIVATIVE_FIRST_ZERO: f64 = 1.018_792_971_647_471;

/// Passes of adaptive fan refinement per node.
const MAX_REFINEMENTS: usize = 10;
/// Ceiling on the rays of one node's fan.
const MAX_FAN_RAYS: usize = 4000;

/// Height of source node `j`, m: `z_j = 2.5 j + 0.25 j²` (2.75 m steps near the ground,
/// 82.5 m at the top, 6.8 km).
pub fn node_height_m(j: usize) -> f64 {
    let j = j as f64;
    2.5 * j + 0.25 * j * j
}

/// Fractional node index of a source height (inverse of [`node_height_m`]).
fn height_position(z_m: f64) -> f64 {
    2.0 * ((6.25 + z_m.max(0.0)).sqrt() - 2.5)
}

/// Horizontal range of node `m`, m: `r_m = 30 km (m / 240)²` (0.5 m steps near the
/// source, 250 m at 30 km).
pub fn node_range_m(m: usize) -> f64 {
    let f = m as f64 / (RANGE_NODES - 1) as f64;
    MAX_RANGE_M * f * f
}

fn range_position(r_m: f64) -> f64 {
    (RANGE_NODES - 1) as f64 * (r_m.max(0.0) / MAX_RANGE_M).sqrt()
}

/// Shadow-zone excess attenuation, dB (positive = loss), of a receiver `distance_m`
/// beyond the limiting ray in an upward-refracting atmosphere whose rays have radius of
/// curvature `curvature_radius_m`, at frequency `frequency_hz`:
/// `A = min(A_cap, 20 log10(e) Im κ1 Δ)`, `Im κ1 = (√3/2) |a1'| (k / (2 R²))^{1/3}`,
/// `k = 2π f / c`. This is the decay of the first (least attenuated) term of the
/// residue series of the field in the shadow over a rigid ground (Pierce 1989, ch. 9;
/// Berry & Daigle 1988), the analogue of the creeping wave on a convex surface
/// of radius `R`. Departures: the first mode only, rigid ground, no step at the shadow
/// boundary itself (0 dB at `Δ = 0`), capped at [`SHADOW_CAP_DB`].
pub fn shadow_attenuation_db(
    frequency_hz: f64,
    speed_of_sound_m_s: f64,
    curvature_radius_m: f64,
    distance_m: f64,
) -> f64 {
    let depth = distance_m.max(0.0) / (2.0 * curvature_radius_m * curvature_radius_m).cbrt();
    shadow_rate_coefficient(frequency_hz, speed_of_sound_m_s) * depth
}

/// Airy scaling height of the creeping wave, m: `ℓ = (R / (2 k²))^{1/3}`, `k = 2π f / c`,
/// for rays of radius of curvature `curvature_radius_m`. In the residue series of the
/// shadow field over the ground the height dependence of mode `n` is `Ai(z/ℓ − a_n')`, so
/// the first mode's energy lies within about `ℓ` of the ground (Pierce 1989, ch. 9, the
/// creeping wave on a convex surface; Berry & Daigle 1988, the same series for an
/// upward-refracting atmosphere, whose effective ground curvature is `1/R`).
pub fn shadow_mode_height_m(
    curvature_radius_m: f64,
    frequency_hz: f64,
    speed_of_sound_m_s: f64,
) -> f64 {
    let k = 2.0 * std::f64::consts::PI * frequency_hz / speed_of_sound_m_s;
    (curvature_radius_m / (2.0 * k * k)).cbrt()
}

/// Radius of curvature of the rays that the shadow's creeping wave follows, m, for a
/// receiver at `receiver_height_m` and frequency `frequency_hz`:
///
/// `R_c = c_eff(z_r) / |ḡ|`,  `ḡ = (c_eff(H) − c_eff(0)) / H`,  `H = max(z_r, ℓ(R_c))`,
///
/// `ℓ` the Airy height of [`shadow_mode_height_m`] (with `k = 2πf/c`, `c` =
/// `speed_of_sound_m_s`): the mean effective-sound-speed gradient over the layer in which
/// the first mode lives, next to the ground. The shadow attenuation is governed by the
/// near-ground gradient (Berry & Daigle 1988; Embleton, J. Acoust. Soc. Am. 100 (1996)
/// 31-48, §V; Pierce 1989, ch. 9); for a linear profile `ḡ` is its gradient at every
/// height. `ℓ` depends on `R_c`: solved by fixed-point iteration from the gradient over
/// `[0, max(z_r, 1 m)]` (a contraction, `ℓ ∝ R^{1/3}`), stopped at 1e-9 relative or after
/// 20 steps. `|ḡ|` is floored at 1e-6 1/s. Departure: one radius per frequency and
/// azimuth for the whole shadow (the mode's local radius along the path is not followed).
pub fn shadow_curvature_radius_m(
    profile: &Profile,
    receiver_height_m: f64,
    frequency_hz: f64,
    speed_of_sound_m_s: f64,
) -> f64 {
    let z_r = receiver_height_m.max(0.0);
    let c_ground = profile.speed_at_m_s(0.0);
    let c_r = profile.speed_at_m_s(z_r);
    let radius_over = |h: f64| {
        let h = h.max(1e-3);
        let gradient = (profile.speed_at_m_s(h) - c_ground) / h;
        c_r / gradient.abs().max(1e-6)
    };
    let mut radius = radius_over(z_r.max(1.0));
    for _ in 0..20 {
        let ell = shadow_mode_height_m(radius, frequency_hz, speed_of_sound_m_s);
        let next = radius_over(z_r.max(ell));
        let converged = (next - radius).abs() <= 1e-9 * radius;
        radius = next;
        if converged {
            break;
        }
    }
    radius
}

/// Spreading loss re 1 m, dB, of a receiver in the shadow at slant distance
/// `slant_distance_m` (straight source-receiver distance `R`), continued from the limiting
/// ray of spreading `edge_spreading_db` and straight distance `edge_slant_distance_m`:
///
/// `L = max(L_edge + 20 log10(R / R_edge), 20 log10 R)`.
///
/// The first term continues the limiting ray's ray tube spherically (THEORY.md section 10
/// §5); the second is the free-field spherical spreading of the straight ray. Near the
/// grazing limit the limiting ray's tube can be narrower than a sphere's (its `L_edge` up to
/// 7.4 dB below `20 log10 R_edge` upwind of a 150 m source in the sheared wind of the
/// wind-refraction test campaign), a ray-theory result that loses its meaning in the
/// shadow, where the field is diffracted: the shadow never inherits a gain over the straight
/// ray. With the shadow attenuation added, a shadow level is therefore at most the straight
/// ray's free-field level and at most the limiting ray's continued level, and is
/// non-increasing with range. Departure: a step down at the boundary by the limiting ray's
/// gain over spherical (continuity across the boundary is given up for this bound).
pub fn shadow_spreading_loss_db(
    edge_spreading_db: f64,
    edge_slant_distance_m: f64,
    slant_distance_m: f64,
) -> f64 {
    let r = slant_distance_m.max(1e-3);
    let continued = edge_spreading_db + 20.0 * (r / edge_slant_distance_m.max(1e-3)).log10();
    continued.max(20.0 * r.log10())
}

/// `20 log10(e) (√3/2) |a1'| k^{1/3}`, dB per m^{1/3} of shadow depth
/// `Δ (2 R²)^{-1/3}` (see [`shadow_attenuation_db`]); the cap is applied by the caller.
fn shadow_rate_coefficient(frequency_hz: f64, speed_of_sound_m_s: f64) -> f64 {
    let k = 2.0 * std::f64::consts::PI * frequency_hz / speed_of_sound_m_s;
    20.0 * std::f64::consts::LOG10_E * 0.5 * 3f64.sqrt() * AIRY_DERIVATIVE_FIRST_ZERO * k.cbrt()
}

impl Effect for WindRefraction {
    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "wind-refraction".into(),
            version: 2,
            stages: vec![Stage::Propagation],
            description: "Rays through the flight's horizontally stratified atmosphere: \
                          effective sound speed c(T(z)) + u(z) cos(psi) of the lapsed \
                          temperature and the power-law wind along the horizontal \
                          propagation direction, piecewise linear in height (circular arcs \
                          per layer); eigenray by shooting on the launch angle; travel time, \
                          ray length, ray-tube spreading re 1 m instead of spherical, launch \
                          direction at the source (theta3, phi3) and grazing angle at the \
                          ground from the eigenray. No eigenray: acoustic shadow, the \
                          limiting ray continued and a first-creeping-mode attenuation \
                          growing with the distance into the shadow at the rate of the \
                          ray radius from the near-ground mean gradient over the mode's \
                          Airy height (per band), capped at 20 dB. \
                          Tabulated per flight over source height, range and azimuth."
                .into(),
            reference: "Salomons, Computational Atmospheric Acoustics (2001), ray model; \
                        Pierce, Acoustics (1989), ch. 8 and 9; Ostashev, Acoustics in Moving \
                        Inhomogeneous Media (1997), ch. 3; Berry & Daigle, J. Acoust. Soc. \
                        Am. 83 (1988) 2047-2058"
                .into(),
            acts_through: vec![
                Variable::WindAlongPath,
                Variable::Crosswind,
                Variable::WindSpeed,
                Variable::Distance,
                Variable::ElevationAngle,
                Variable::Temperature,
                Variable::LapseRate,
                Variable::RaySag,
            ],
            parameters: vec![
                ("approximation".into(), "effective sound speed".into()),
                ("profile_top_m".into(), PROFILE_TOP_M.to_string()),
                ("shadow_cap_db".into(), SHADOW_CAP_DB.to_string()),
                ("azimuth_nodes_cos_psi".into(), AZIMUTH_NODES.to_string()),
            ],
        }
    }

    fn prepare_propagation(
        &self,
        setup: &PropagationSetup,
    ) -> Result<Option<Box<dyn PreparedPropagation>>, EffectError> {
        Ok(Some(Box::new(PreparedRefraction::new(
            setup.atmosphere,
            setup.wind,
            &setup.bands.exact_mid_hz(),
        )?)))
    }
}

/// One table node's quantities, relative to the straight ray of the same geometry.
#[derive(Debug, Clone, Copy, Default, PartialEq)]
struct Entry {
    /// `T / (R / c(z_mean))`.
    time_ratio: f64,
    /// `L / R`.
    length_ratio: f64,
    /// Spreading loss minus `20 log10 R`, dB.
    spreading_excess_db: f64,
    /// Launch elevation minus the straight one, rad.
    launch_offset_rad: f64,
    /// Ground grazing angle minus the straight elevation, rad.
    grazing_offset_rad: f64,
    /// 1 in the shadow, 0 lit.
    shadow: f64,
    /// Distance `Δ` into the shadow beyond the limiting ray, m (0 lit).
    shadow_distance_m: f64,
}

impl Entry {
    const STRAIGHT: Entry = Entry {
        time_ratio: 1.0,
        length_ratio: 1.0,
        spreading_excess_db: 0.0,
        launch_offset_rad: 0.0,
        grazing_offset_rad: 0.0,
        shadow: 0.0,
        shadow_distance_m: 0.0,
    };

    fn add_scaled(&mut self, o: &Entry, w: f64) {
        self.time_ratio += w * o.time_ratio;
        self.length_ratio += w * o.length_ratio;
        self.spreading_excess_db += w * o.spreading_excess_db;
        self.launch_offset_rad += w * o.launch_offset_rad;
        self.grazing_offset_rad += w * o.grazing_offset_rad;
        self.shadow += w * o.shadow;
        self.shadow_distance_m += w * o.shadow_distance_m;
    }

    fn lerp(a: &Entry, b: &Entry, f: f64) -> Entry {
        let mut e = Entry {
            time_ratio: 0.0,
            length_ratio: 0.0,
            ..Entry::default()
        };
        e.add_scaled(a, 1.0 - f);
        e.add_scaled(b, f);
        e
    }
}

/// The rays of one (source height, azimuth) node at every range node.
#[derive(Debug)]
struct Node {
    entries: Vec<Entry>,
}

/// The lazily built table of one receiver height.
#[derive(Debug)]
struct HeightTable {
    receiver_height_m: f64,
    /// Shadow attenuation rate per metre of shadow distance, dB/m, per azimuth node and
    /// band: `20 lg(e) Im κ1` with the band's near-ground radius
    /// ([`shadow_curvature_radius_m`]).
    shadow_rates_db_per_m: Vec<Vec<f64>>,
    nodes: Vec<OnceLock<Node>>,
}

/// A ray of a node's fan with its straight-relative quantities.
#[derive(Debug, Clone, Copy)]
struct FanRay {
    arrival: Arrival,
    entry: Entry,
    grazing_rad: f64,
    spreading_db: f64,
}

/// The effect prepared for one flight.
pub struct PreparedRefraction {
    atmosphere: Atmosphere,
    wind: Wind,
    wind_direction: [f64; 2],
    profiles: Vec<Profile>,
    band_mid_hz: Vec<f64>,
    speed_of_sound_m_s: f64,
    tables: RwLock<Vec<Arc<HeightTable>>>,
}

impl std::fmt::Debug for PreparedRefraction {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("PreparedRefraction")
            .field("azimuths", &self.profiles.len())
            .finish()
    }
}

impl PreparedRefraction {
    /// Prepares the profiles of a flight (one per azimuth node; one when calm) for bands
    /// of exact mid frequencies `band_mid_hz`.
    pub fn new(
        atmosphere: &Atmosphere,
        wind: &Wind,
        band_mid_hz: &[f64],
    ) -> Result<PreparedRefraction, EffectError> {
        let calm = wind.speed_m_s == 0.0;
        let azimuths = if calm { 1 } else { AZIMUTH_NODES };
        let mut profiles = Vec::with_capacity(azimuths);
        for k in 0..azimuths {
            let along = node_along_wind(k);
            let along = if calm { 0.0 } else { along };
            let profile =
                Profile::effective(atmosphere, wind, along, PROFILE_TOP_M).map_err(|e| {
                    EffectError::Unsupported {
                        effect: "wind-refraction".into(),
                        reason: e.to_string(),
                    }
                })?;
            profiles.push(profile);
        }
        let d = wind.direction_to_ground();
        let c0 = atmosphere.speed_of_sound_m_s();
        Ok(PreparedRefraction {
            atmosphere: *atmosphere,
            wind: *wind,
            wind_direction: [d.x, d.y],
            profiles,
            band_mid_hz: band_mid_hz.to_vec(),
            speed_of_sound_m_s: c0,
            tables: RwLock::new(Vec::new()),
        })
    }

    fn table_for(&self, receiver_height_m: f64) -> Arc<HeightTable> {
        if let Ok(tables) = self.tables.read()
            && let Some(t) = tables
                .iter()
                .find(|t| t.receiver_height_m == receiver_height_m)
        {
            return t.clone();
        }
        let mut tables = match self.tables.write() {
            Ok(t) => t,
            Err(poisoned) => poisoned.into_inner(),
        };
        if let Some(t) = tables
            .iter()
            .find(|t| t.receiver_height_m == receiver_height_m)
        {
            return t.clone();
        }
        let c0 = self.speed_of_sound_m_s;
        let table = Arc::new(HeightTable {
            receiver_height_m,
            shadow_rates_db_per_m: self
                .profiles
                .iter()
                .map(|profile| {
                    self.band_mid_hz
                        .iter()
                        .map(|&f| {
                            let radius =
                                shadow_curvature_radius_m(profile, receiver_height_m, f, c0);
                            shadow_rate_coefficient(f, c0) / (2.0 * radius * radius).cbrt()
                        })
                        .collect()
                })
                .collect(),
            nodes: (0..HEIGHT_NODES * self.profiles.len())
                .map(|_| OnceLock::new())
                .collect(),
        });
        tables.push(table.clone());
        table
    }

    fn node<'t>(&self, table: &'t HeightTable, j: usize, k: usize) -> &'t Node {
        table.nodes[j * self.profiles.len() + k].get_or_init(|| {
            build_node(
                &self.profiles[k],
                &self.atmosphere,
                node_height_m(j),
                table.receiver_height_m,
            )
        })
    }

    /// The azimuth nodes of a path whose direction has cosine `along` with the wind:
    /// first node, weight of the second, number of nodes (1 when calm). Weights linear in
    /// cos ψ: the effective profile is linear in cos ψ, so first-order refraction terms
    /// interpolate exactly.
    fn azimuth_weights(&self, along: f64) -> (usize, f64, usize) {
        if self.profiles.len() == 1 {
            return (0, 0.0, 1);
        }
        let last = self.profiles.len() - 1;
        let pk = ((1.0 - along.clamp(-1.0, 1.0)) * 0.5 * last as f64).clamp(0.0, last as f64);
        let k0 = (pk.floor() as usize).min(last - 1);
        (k0, pk - k0 as f64, 2)
    }

    /// The interpolated table entry of a path: source height, receiver height, range and
    /// cosine of the angle between the wind and the horizontal propagation direction.
    fn entry(&self, table: &HeightTable, source_height_m: f64, range_m: f64, along: f64) -> Entry {
        let pj = height_position(source_height_m).clamp(0.0, (HEIGHT_NODES - 1) as f64);
        let j0 = (pj.floor() as usize).min(HEIGHT_NODES - 2);
        let fj = pj - j0 as f64;
        let pm = range_position(range_m).clamp(0.0, (RANGE_NODES - 1) as f64);
        let m0 = (pm.floor() as usize).min(RANGE_NODES - 2);
        let fm = pm - m0 as f64;
        let (k0, fk, nk) = self.azimuth_weights(along);
        let mut e = Entry {
            time_ratio: 0.0,
            length_ratio: 0.0,
            ..Entry::default()
        };
        for (dj, wj) in [(0, 1.0 - fj), (1, fj)] {
            if wj == 0.0 {
                continue;
            }
            for dk in 0..nk {
                let wk = if nk == 1 {
                    1.0
                } else if dk == 0 {
                    1.0 - fk
                } else {
                    fk
                };
                if wk == 0.0 {
                    continue;
                }
                let node = self.node(table, j0 + dj, k0 + dk);
                for (dm, wm) in [(0, 1.0 - fm), (1, fm)] {
                    if wm != 0.0 {
                        e.add_scaled(&node.entries[m0 + dm], wj * wk * wm);
                    }
                }
            }
        }
        e
    }

    /// The wind speed of the flight, for diagnostics.
    pub fn wind(&self) -> &Wind {
        &self.wind
    }
}

/// Builds one node: a fan of rays from the source at `z_s`, resampled onto the range
/// nodes (earliest arrival), with shadow entries beyond the lit rays.
fn build_node(profile: &Profile, atmosphere: &Atmosphere, z_s: f64, z_r: f64) -> Node {
    // A source exactly at the receiver height has no arriving ray in a uniform medium
    // (the horizontal ray never comes back): the node is lifted by 1 cm.
    let z_s = if (z_s - z_r).abs() < 0.01 {
        z_r + 0.01
    } else {
        z_s
    };
    let Ok(ends) = Endpoints::new(profile, z_s, z_r) else {
        return Node {
            entries: vec![Entry::STRAIGHT; RANGE_NODES],
        };
    };
    let dz = z_s - z_r;
    let sign = if dz > 0.0 { -1.0 } else { 1.0 };
    let half_pi = std::f64::consts::FRAC_PI_2;
    let mut angles = vec![sign * half_pi];
    for m in (1..RANGE_NODES).step_by(2) {
        angles.push(sign * dz.abs().atan2(node_range_m(m)));
    }
    angles.push(sign * dz.abs().atan2(MAX_RANGE_M));
    angles.push(sign * dz.abs().atan2(1.05 * MAX_RANGE_M));
    angles.extend(launch_angles(96));
    angles.sort_by(f64::total_cmp);
    angles.dedup();
    let fan = ends.fan(&angles);

    let c_ref = atmosphere.speed_of_sound_m_s_at(0.5 * (z_s + z_r));
    let c_ground = ends.ground_speed_m_s();
    let grazing_sign = if dz >= 0.0 { 1.0 } else { -1.0 };
    let relative = |a: &Arrival| -> FanRay {
        let x = if a.range_m < 1e-9 { 0.0 } else { a.range_m };
        let r = x.hypot(dz);
        let spreading_db = ends.with_spreading(*a).spreading_loss_db;
        let grazing = grazing_sign * (a.invariant_s_per_m * c_ground).min(1.0).acos();
        FanRay {
            arrival: Arrival { range_m: x, ..*a },
            entry: Entry {
                time_ratio: if r > 0.0 {
                    a.travel_time_s * c_ref / r
                } else {
                    1.0
                },
                length_ratio: if r > 0.0 { a.path_length_m / r } else { 1.0 },
                spreading_excess_db: spreading_db - 20.0 * r.max(1e-3).log10(),
                launch_offset_rad: a.launch_angle_rad - (-dz).atan2(x),
                grazing_offset_rad: grazing - dz.atan2(x),
                shadow: 0.0,
                shadow_distance_m: 0.0,
            },
            grazing_rad: grazing,
            spreading_db,
        }
    };
    let mut rays: Vec<(f64, Option<FanRay>)> = fan
        .iter()
        .map(|(th, a)| (*th, a.as_ref().map(relative)))
        .collect();
    // Adaptive refinement: halve every fan interval of one branch whose ranges are more
    // than two range nodes apart or whose spreading excess differs by more than 0.1 dB,
    // so that linear interpolation in the fan stays below the table's own resolution.
    for _ in 0..MAX_REFINEMENTS {
        let mut refined = Vec::with_capacity(rays.len() * 2);
        let mut changed = false;
        for (i, ray) in rays.iter().enumerate() {
            refined.push(*ray);
            let Some(next) = rays.get(i + 1) else {
                continue;
            };
            let (Some(a), Some(b)) = (&ray.1, &next.1) else {
                continue;
            };
            if a.arrival.turns != b.arrival.turns || next.0 - ray.0 < 1e-9 {
                continue;
            }
            let (xa, xb) = (a.arrival.range_m, b.arrival.range_m);
            let far = xa.max(xb).min(MAX_RANGE_M);
            let spacing = 2.0 * (far.max(1.0) * MAX_RANGE_M).sqrt() / (RANGE_NODES - 1) as f64;
            let coarse = (xb - xa).abs() > 2.0 * spacing
                || (a.entry.spreading_excess_db - b.entry.spreading_excess_db).abs() > 0.1;
            if coarse && xa.min(xb) < MAX_RANGE_M && refined.len() < MAX_FAN_RAYS {
                let mid = 0.5 * (ray.0 + next.0);
                refined.push((mid, ends.trace(mid).as_ref().map(relative)));
                changed = true;
            }
        }
        rays = refined;
        if !changed {
            break;
        }
    }
    let rays: Vec<Option<FanRay>> = rays.into_iter().map(|(_, r)| r).collect();

    // Earliest arrival at every range node from the segments between consecutive lit
    // rays of the same turn count.
    let mut best: Vec<Option<(f64, Entry)>> = vec![None; RANGE_NODES];
    for w in rays.windows(2) {
        let (Some(a), Some(b)) = (&w[0], &w[1]) else {
            continue;
        };
        if a.arrival.turns != b.arrival.turns {
            continue;
        }
        let (xa, xb) = (a.arrival.range_m, b.arrival.range_m);
        let (lo, hi) = (xa.min(xb), xa.max(xb));
        let m_lo = range_position(lo).ceil() as usize;
        let m_hi = (range_position(hi).floor() as usize).min(RANGE_NODES - 1);
        for (m, slot) in best.iter_mut().enumerate().take(m_hi + 1).skip(m_lo) {
            let r = node_range_m(m);
            if r < lo || r > hi {
                continue;
            }
            let f = if xb != xa { (r - xa) / (xb - xa) } else { 0.0 };
            let e = Entry::lerp(&a.entry, &b.entry, f);
            let t = e.time_ratio * r.hypot(dz) / c_ref;
            if slot.is_none_or(|(t0, _)| t < t0) {
                *slot = Some((t, e));
            }
        }
    }

    // Shadow: the lit ray reaching farthest short of the node, continued along the
    // receiver height.
    let mut lit: Vec<&FanRay> = rays.iter().flatten().collect();
    lit.sort_by(|a, b| a.arrival.range_m.total_cmp(&b.arrival.range_m));
    let c_r = profile.speed_at_m_s(z_r);
    let entries = best
        .iter()
        .enumerate()
        .map(|(m, slot)| {
            if let Some((_, e)) = slot {
                return *e;
            }
            let r = node_range_m(m);
            let n = lit.partition_point(|a| a.arrival.range_m < r);
            let Some(edge) = n.checked_sub(1).map(|i| lit[i]) else {
                // Unreachable: straight geometry, full shadow attenuation.
                return Entry {
                    shadow: 1.0,
                    shadow_distance_m: 1e9,
                    ..Entry::STRAIGHT
                };
            };
            let a = edge.arrival;
            let distance = r - a.range_m;
            let big_r = r.hypot(dz);
            let edge_r = a.range_m.hypot(dz);
            let t = a.travel_time_s + distance / c_r;
            let l = a.path_length_m + distance;
            let spreading_db = shadow_spreading_loss_db(edge.spreading_db, edge_r, big_r);
            Entry {
                time_ratio: t * c_ref / big_r,
                length_ratio: l / big_r,
                spreading_excess_db: spreading_db - 20.0 * big_r.max(1e-3).log10(),
                launch_offset_rad: a.launch_angle_rad - (-dz).atan2(r),
                grazing_offset_rad: edge.grazing_rad - dz.atan2(r),
                shadow: 1.0,
                shadow_distance_m: distance,
            }
        })
        .collect();
    Node { entries }
}

impl PreparedPropagation for PreparedRefraction {
    fn name(&self) -> &'static str {
        "wind-refraction"
    }

    fn order(&self) -> i32 {
        0
    }

    fn apply(&self, path: &PathGeometry, terms: &mut PathTerms, band_terms_db: &mut [f64]) {
        let z_s = path.source_height_m();
        let z_r = path.observer_height_m.clamp(0.0, 1000.0);
        if !(z_s.is_finite() && z_r.is_finite()) {
            return;
        }
        let dx = path.observer_m.x - path.source_m.x;
        let dy = path.observer_m.y - path.source_m.y;
        let r = dx.hypot(dy);
        let (nx, ny) = if r > 1e-9 {
            (dx / r, dy / r)
        } else {
            (0.0, 0.0)
        };
        let along = nx * self.wind_direction[0] + ny * self.wind_direction[1];
        let table = self.table_for(z_r);
        let e = self.entry(&table, z_s.max(0.0), r, along);
        let ray = &mut terms.ray;
        let distance = path.distance_m();
        ray.path_length_m = e.length_ratio * distance;
        ray.travel_time_s *= e.time_ratio;
        // In the shadow never less spreading than the straight ray (the shadow nodes hold
        // that; blending with lit nodes at the boundary must not bring the gain back).
        let shadow = e.shadow > 0.5;
        ray.spreading_loss_db += if shadow {
            e.spreading_excess_db.max(0.0)
        } else {
            e.spreading_excess_db
        };
        ray.ground_grazing_angle_rad += e.grazing_offset_rad;
        if r > 1e-9 {
            let elevation = (path.observer_m.z - path.source_m.z).atan2(r) + e.launch_offset_rad;
            let (s, c) = elevation.sin_cos();
            ray.launch_direction = [nx * c, ny * c, s];
        }
        ray.shadow = shadow;
        if e.shadow_distance_m > 0.0 {
            // The rate per metre, linear in cos ψ between the two azimuth nodes like the
            // entry itself.
            let (k0, fk, nk) = self.azimuth_weights(along);
            let rates = &table.shadow_rates_db_per_m;
            for (b, term) in band_terms_db.iter_mut().enumerate() {
                let mut rate = rates[k0].get(b).copied().unwrap_or(0.0);
                if nk == 2 {
                    rate = (1.0 - fk) * rate + fk * rates[k0 + 1].get(b).copied().unwrap_or(0.0);
                }
                *term = -(rate * e.shadow_distance_m).min(SHADOW_CAP_DB);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn node_grids_invert() {
        for j in [0, 1, 7, 160] {
            assert!((height_position(node_height_m(j)) - j as f64).abs() < 1e-9);
        }
        for m in [0, 1, 120, 240] {
            assert!((range_position(node_range_m(m)) - m as f64).abs() < 1e-9);
        }
        assert!((node_height_m(HEIGHT_NODES - 1) - 6800.0).abs() < 1e-9);
    }

    #[test]
    fn shadow_attenuation_grows_with_frequency_and_depth() {
        let a = |f: f64, d: f64| shadow_attenuation_db(f, 340.0, 10_000.0, d);
        assert_eq!(a(500.0, 0.0), 0.0);
        assert!(a(500.0, 100.0) < a(500.0, 200.0));
        assert!(a(125.0, 100.0) < a(1000.0, 100.0));
        // k^{1/3}: a factor 8 in frequency doubles the rate.
        assert!((a(1000.0, 50.0) / a(125.0, 50.0) - 2.0).abs() < 1e-12);
    }
}
