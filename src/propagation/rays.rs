//! Rays through a horizontally stratified atmosphere: tracing, eigenray search, travel
//! time and ray-tube spreading (used by the `wind-refraction` effect).
//!
//! The medium is described by an **effective sound speed** `c_eff(z) = c(z) + u(z) cos ψ`,
//! where `c(z)` is the adiabatic speed of sound of the lapsed temperature, `u(z)` the
//! power-law wind speed and `ψ` the angle between the wind and the horizontal direction
//! from source to receiver (the effective-sound-speed approximation: Salomons 2001;
//! Ostashev 1997, ch. 3, where its limits are discussed). The profile is piecewise linear
//! in height: within a layer of constant gradient the rays are arcs of circles, so every
//! layer adds closed-form increments of range, travel time and path length (Pierce 1989,
//! ch. 8; Jensen et al., *Computational Ocean Acoustics*, 2nd ed. 2011, ch. 3, rays in
//! layers of constant gradient). A linear profile is therefore traced exactly, and a uniform one
//! gives straight rays to rounding.
//!
//! Rays are in the vertical plane through source and receiver, labelled by their launch
//! elevation `θ0` (positive upward). Snell's invariant `p = cos θ / c_eff(z)` holds along
//! a ray. A ray is followed until it first reaches the receiver height (after at most two
//! turning points); a ray that meets the ground (z = 0) before that, or leaves the profile
//! at its top, does not arrive (its ground reflection is the business of the ground
//! effect).
//!
//! ```
//! use hemiprint::propagation::{Endpoints, Profile, Search};
//! // Uniform medium: the eigenray is the straight line.
//! let profile = Profile::linear(340.0, 0.0, 1000.0).unwrap();
//! let ends = Endpoints::new(&profile, 100.0, 0.0).unwrap();
//! let Search::Found(ray) = ends.eigenray(100.0) else { panic!() };
//! assert!((ray.arrival.travel_time_s - 2f64.sqrt() * 100.0 / 340.0).abs() < 1e-12);
//! assert!((ray.arrival.launch_angle_rad + std::f64::consts::FRAC_PI_4).abs() < 1e-12);
//! ```
//!
//! References: A. D. Pierce, *Acoustics* (ASA, 1989), ch. 8; E. M. Salomons,
//! *Computational Atmospheric Acoustics* (Kluwer, 2001), ch. 4 and App. K; V. E. Ostashev,
//! *Acoustics in Moving Inhomogeneous Media* (E & FN Spon, 1997).

use crate::domain::atmosphere::{Atmosphere, Wind};

/// Why a profile or a ray geometry cannot be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum RayError {
    /// Heights must start at 0, increase strictly, and come with as many finite positive
    /// sound speeds; at least two levels are needed. Fix the profile's construction.
    #[error("invalid sound-speed profile: {0}")]
    InvalidProfile(String),
    /// A source or receiver height outside `[0, top]` of the profile, or not finite.
    #[error("height {height_m} m outside the profile [0, {top_m}] m")]
    HeightOutside {
        /// The height asked for, m.
        height_m: f64,
        /// The top of the profile, m.
        top_m: f64,
    },
}

/// A piecewise-linear effective sound-speed profile `c_eff(z)`, z above the ground.
#[derive(Debug, Clone, PartialEq)]
pub struct Profile {
    heights_m: Vec<f64>,
    speeds_m_s: Vec<f64>,
}

impl Profile {
    /// A profile from its levels (heights from 0, strictly increasing; speeds > 0).
    pub fn new(heights_m: Vec<f64>, speeds_m_s: Vec<f64>) -> Result<Profile, RayError> {
        if heights_m.len() < 2 || heights_m.len() != speeds_m_s.len() {
            return Err(RayError::InvalidProfile(format!(
                "{} heights, {} speeds",
                heights_m.len(),
                speeds_m_s.len()
            )));
        }
        if heights_m[0] != 0.0 {
            return Err(RayError::InvalidProfile("first height is not 0".into()));
        }
        if heights_m.windows(2).any(|w| {
            w[1].partial_cmp(&w[0]) != Some(std::cmp::Ordering::Greater) || !w[1].is_finite()
        }) {
            return Err(RayError::InvalidProfile(
                "heights not strictly increasing".into(),
            ));
        }
        if speeds_m_s.iter().any(|c| !(c.is_finite() && *c > 0.0)) {
            return Err(RayError::InvalidProfile(
                "speeds must be finite and > 0".into(),
            ));
        }
        Ok(Profile {
            heights_m,
            speeds_m_s,
        })
    }

    /// The linear profile `c(z) = c0 + g z` from 0 to `top_m` (one layer): rays are
    /// circles of radius `1 / (p |g|) = c_s / (|g| cos θ0)` for a launch at elevation `θ0`
    /// from a level of speed `c_s`, centred on the level `z = −c0/g` where `c` would vanish
    /// (Pierce 1989, ch. 8).
    pub fn linear(c0_m_s: f64, gradient_per_s: f64, top_m: f64) -> Result<Profile, RayError> {
        Profile::new(
            vec![0.0, top_m],
            vec![c0_m_s, c0_m_s + gradient_per_s * top_m],
        )
    }

    /// The effective sound-speed profile `c_eff(z) = c(z) + u(z) along_wind` of a flight's
    /// atmosphere and wind, for a horizontal propagation direction whose cosine with the
    /// wind's direction is `along_wind` (1 downwind, −1 upwind), sampled at
    /// [`effective_levels_m`] up to `top_m`. The power law is sampled on levels growing
    /// geometrically (ratio 1.25 above 0.25 m), so the linear interpolation of `u(z)`
    /// errs by less than `p(1-p)/8 (ln 1.25)^2 ≈ 1e-3` relative.
    pub fn effective(
        atmosphere: &Atmosphere,
        wind: &Wind,
        along_wind: f64,
        top_m: f64,
    ) -> Result<Profile, RayError> {
        let heights = effective_levels_m(top_m);
        let speeds = heights
            .iter()
            .map(|&z| effective_sound_speed_m_s(atmosphere, wind, along_wind, z))
            .collect();
        Profile::new(heights, speeds)
    }

    /// `c_eff` at height `z_m` (linear within layers, clamped outside), m/s.
    pub fn speed_at_m_s(&self, z_m: f64) -> f64 {
        let z = &self.heights_m;
        let c = &self.speeds_m_s;
        if z_m <= 0.0 {
            return c[0];
        }
        let n = z.len();
        if z_m >= z[n - 1] {
            return c[n - 1];
        }
        let k = z.partition_point(|&h| h <= z_m) - 1;
        c[k] + (c[k + 1] - c[k]) * (z_m - z[k]) / (z[k + 1] - z[k])
    }

    /// Top of the profile, m.
    pub fn top_m(&self) -> f64 {
        self.heights_m[self.heights_m.len() - 1]
    }

    /// Levels of the profile, m.
    pub fn heights_m(&self) -> &[f64] {
        &self.heights_m
    }

    /// The index of a level at `z_m`, inserted if absent (within 1e-9 m of an existing
    /// level that level is used).
    fn insert_level(&mut self, z_m: f64) -> usize {
        let k = self.heights_m.partition_point(|&h| h < z_m - 1e-9);
        if k < self.heights_m.len() && (self.heights_m[k] - z_m).abs() <= 1e-9 {
            return k;
        }
        let c = self.speed_at_m_s(z_m);
        self.heights_m.insert(k, z_m);
        self.speeds_m_s.insert(k, c);
        k
    }
}

/// Effective sound speed `c_eff(z) = c(T(z)) + u(z) cos ψ`, m/s (Salomons 2001;
/// Ostashev 1997, ch. 3): the adiabatic speed of sound of the lapsed temperature plus the
/// component `u(z) cos ψ` of the power-law wind along the horizontal propagation
/// direction; `along_wind = cos ψ`.
pub fn effective_sound_speed_m_s(
    atmosphere: &Atmosphere,
    wind: &Wind,
    along_wind: f64,
    z_m: f64,
) -> f64 {
    atmosphere.speed_of_sound_m_s_at(z_m) + wind.speed_at_m_s(z_m) * along_wind
}

/// The sampling levels of [`Profile::effective`]: 0, then 0.25 m growing by 1.25 per
/// level, then `top_m`.
pub fn effective_levels_m(top_m: f64) -> Vec<f64> {
    let mut levels = vec![0.0];
    let mut z = 0.25;
    while z < top_m {
        levels.push(z);
        z *= 1.25;
    }
    levels.push(top_m.max(0.25 * 1.25));
    levels
}

/// Where and how a traced ray reaches the receiver height.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Arrival {
    /// Launch elevation `θ0` at the source, rad (positive upward).
    pub launch_angle_rad: f64,
    /// Horizontal range at which the ray reaches the receiver height, m.
    pub range_m: f64,
    /// Travel time `T = ∫ ds / c_eff`, s.
    pub travel_time_s: f64,
    /// Arc length of the ray, m.
    pub path_length_m: f64,
    /// Elevation of the ray direction at the receiver, rad (negative when descending).
    pub arrival_angle_rad: f64,
    /// Snell invariant `p = cos θ / c_eff`, s/m.
    pub invariant_s_per_m: f64,
    /// Turning points passed before arriving (0, 1 or 2).
    pub turns: u8,
    /// Ray-tube area per unit solid angle at the receiver, m² ([`ray_tube_area_m2`]).
    pub ray_tube_area_m2: f64,
}

/// An eigenray with its ray-tube spreading.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eigenray {
    /// The ray.
    pub arrival: Arrival,
    /// Geometric spreading loss re 1 m, dB ([`ray_tube_spreading_loss_db`]).
    pub spreading_loss_db: f64,
}

/// The outcome of an eigenray search.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Search {
    /// An eigenray (the earliest if several).
    Found(Eigenray),
    /// No ray reaches the receiver: acoustic shadow. `edge` is the lit ray reaching the
    /// farthest range below the receiver's, `distance_m` how far beyond it the receiver is.
    Shadow {
        /// The limiting ray.
        edge: Eigenray,
        /// Horizontal distance into the shadow, m.
        distance_m: f64,
    },
    /// No ray at all reaches the receiver height (for example a receiver above a source
    /// in a strong duct).
    Unreachable,
}

/// Ray-tube area per unit solid angle at the receiver, `dA/dΩ` in m² (equal to `R²` for
/// a straight ray of length `R`).
///
/// Rays launched into `dΩ = cos θ0 dθ0 dφ` cross the receiver's horizontal plane over
/// `r dφ |∂r/∂θ0| dθ0`, whose section normal to the ray is that times `|sin θr|`, so
/// `dA/dΩ = r |∂r/∂θ0| |sin θr| / cos θ0` (ray-tube energy conservation, Pierce 1989,
/// ch. 8; Salomons 2001, ray model).
/// With `p = cos θ0 / c_s`, `|∂r/∂θ0| = |dr/dp| σs / c_s` (`σ = |sin θ|`), hence
/// `dA/dΩ = (r / cos θ0) |S| / c_s` with `S = σs σr dr/dp`, which the tracer sums layer by
/// layer with the `1/σ` singularities of the endpoint layers cancelled analytically, so
/// the area stays finite for horizontal launches and grazing arrivals. `range_m` is `r`,
/// `scaled_derivative_m2_per_s` is `S`, `sin_receiver` is `σr`, `source_speed_m_s` is
/// `c_s`. At a vertical launch the limit `r / cos θ0 → |∂r/∂θ0|` gives
/// `S² / (σr c_s²)`.
pub fn ray_tube_area_m2(
    range_m: f64,
    scaled_derivative_m2_per_s: f64,
    launch_angle_rad: f64,
    sin_receiver: f64,
    source_speed_m_s: f64,
) -> f64 {
    let cos0 = launch_angle_rad.cos().abs();
    let s = scaled_derivative_m2_per_s.abs();
    if cos0 < 1e-7 || range_m <= 0.0 {
        if sin_receiver <= 0.0 {
            return f64::INFINITY;
        }
        return s * s / (sin_receiver * source_speed_m_s * source_speed_m_s);
    }
    range_m / cos0 * s / source_speed_m_s
}

/// Geometric spreading loss re 1 m of a ray tube, dB (positive = loss):
/// `L = 10 log10((dA/dΩ) / 1 m²)` ([`ray_tube_area_m2`]); `20 log10 R` for a straight ray.
/// Departure: the slowly varying factor `ρ c` of the ray-tube intensity law (below 0.05 dB
/// for 1 % changes of `c`) is left out, so that a uniform medium gives exactly
/// `20 log10 R`. Areas below 1e-6 m² (a source on the receiver) are floored.
pub fn ray_tube_spreading_loss_db(area_m2: f64) -> f64 {
    10.0 * area_m2.max(1e-6).log10()
}

/// The profile with levels at the source and receiver heights: what rays are traced in.
#[derive(Debug, Clone, PartialEq)]
pub struct Endpoints {
    profile: Profile,
    source: usize,
    receiver: usize,
}

/// `|sin θ| = sqrt(1 − (p c)²)` at a level of speed `c`, 0 at or beyond a turning point.
fn sine_abs(p: f64, c: f64) -> f64 {
    let pc = p * c;
    ((1.0 - pc) * (1.0 + pc)).max(0.0).sqrt()
}

/// `atanh(q) / q`, accurate near 0.
fn atanh_ratio(q: f64) -> f64 {
    if q.abs() < 1e-4 {
        let q2 = q * q;
        1.0 + q2 / 3.0 + q2 * q2 / 5.0
    } else {
        q.atanh() / q
    }
}

/// Range, travel time and path length increments of a circular-arc segment through a
/// layer of thickness `h_m` between speeds `ca` and `cb` with no turning point inside,
/// for invariant `p`; `sa`, `sb` are `|sin θ|` at both ends.
///
/// With `g` the layer's gradient and `θ` the ray elevation, `Δx = (sin θa − sin θb)/(p g)`,
/// `Δt = (atanh sin θa − atanh sin θb)/g`, `Δs = (θa − θb)/(p g)` (integrals of
/// `dx = cot θ dz`, `dt = dz/(c sin θ)`, `ds = dz/sin θ` with `c = cos θ / p`; derived in
/// `THEORY.md section 10`, as in Jensen et al. 2011, ch. 3). They are rewritten without the division by `g`
/// (using `sin²θa − sin²θb = p²(cb² − ca²)`), so that `g → 0` gives the straight
/// segment without cancellation, and `p → 0` the vertical one.
fn segment(p: f64, h_m: f64, ca: f64, cb: f64, sa: f64, sb: f64) -> (f64, f64, f64) {
    let ssum = sa + sb;
    if h_m <= 0.0 || ssum <= 0.0 {
        return (0.0, 0.0, 0.0);
    }
    let dx = p * h_m * (ca + cb) / ssum;
    let den = ca * ca + cb * cb - p * p * ca * ca * cb * cb;
    let common = (1.0 + sa * sb) / (ssum * den);
    let q = (cb * cb - ca * ca) * common;
    let dt = h_m * (ca + cb) * common * atanh_ratio(q);
    // Elevation magnitudes in [0, π/2]; Δs = h (u/2)/sin(u/2) / sin m = Δx (u/2)/sin(u/2)
    // / cos m, u = ϑa − ϑb, m = (ϑa + ϑb)/2; the better-conditioned form is used.
    let ta = sa.atan2(p * ca);
    let tb = sb.atan2(p * cb);
    let half = 0.5 * (ta - tb);
    let arc = if half.abs() < 1e-8 {
        1.0
    } else {
        half / half.sin()
    };
    let m = 0.5 * (ta + tb);
    let (sm, cm) = m.sin_cos();
    let ds = if sm >= cm {
        h_m * arc / sm
    } else {
        dx * arc / cm
    };
    (dx, dt, ds)
}

impl Endpoints {
    /// The geometry of a source at `source_height_m` and a receiver at
    /// `receiver_height_m` above the ground in `profile`.
    pub fn new(
        profile: &Profile,
        source_height_m: f64,
        receiver_height_m: f64,
    ) -> Result<Endpoints, RayError> {
        let top = profile.top_m();
        for h in [source_height_m, receiver_height_m] {
            if !(h.is_finite() && (0.0..=top).contains(&h)) {
                return Err(RayError::HeightOutside {
                    height_m: h,
                    top_m: top,
                });
            }
        }
        let mut p = profile.clone();
        p.insert_level(source_height_m);
        p.insert_level(receiver_height_m);
        let source = p.insert_level(source_height_m);
        let receiver = p.insert_level(receiver_height_m);
        Ok(Endpoints {
            profile: p,
            source,
            receiver,
        })
    }

    /// Source height, m.
    pub fn source_height_m(&self) -> f64 {
        self.profile.heights_m[self.source]
    }

    /// Receiver height, m.
    pub fn receiver_height_m(&self) -> f64 {
        self.profile.heights_m[self.receiver]
    }

    /// `c_eff` at the source, m/s.
    pub fn source_speed_m_s(&self) -> f64 {
        self.profile.speeds_m_s[self.source]
    }

    /// `c_eff` at the ground, m/s.
    pub fn ground_speed_m_s(&self) -> f64 {
        self.profile.speeds_m_s[0]
    }

    /// The profile with the endpoint levels.
    pub fn profile(&self) -> &Profile {
        &self.profile
    }

    /// Traces the ray launched at elevation `launch_angle_rad` (positive upward) to its
    /// first arrival at the receiver height; `None` when it meets the ground first, leaves
    /// the profile's top, or turns more than twice.
    pub fn trace(&self, launch_angle_rad: f64) -> Option<Arrival> {
        let z = &self.profile.heights_m;
        let c = &self.profile.speeds_m_s;
        let n = z.len() as isize;
        let cs = c[self.source];
        let p = launch_angle_rad.cos().abs() / cs;
        let sin_s = sine_abs(p, cs);
        let sin_r = sine_abs(p, c[self.receiver]);
        // `σs σr / σ` at a level, with the endpoint factors cancelled analytically so
        // that grazing arrivals and horizontal launches stay finite.
        let inv = |idx: usize, sigma: f64| -> f64 {
            if idx == self.source && idx == self.receiver {
                sigma
            } else if idx == self.source {
                sin_r
            } else if idx == self.receiver {
                sin_s
            } else if sigma > 0.0 {
                sin_s * sin_r / sigma
            } else {
                f64::INFINITY
            }
        };
        let mut dir: isize = if launch_angle_rad > 0.0 { 1 } else { -1 };
        let mut k = self.source;
        let (mut x, mut t, mut s) = (0.0, 0.0, 0.0);
        // S = σs σr dX/dp, accumulated layer by layer (see `ray_tube_area_m2`).
        let mut scaled_derivative = 0.0;
        let mut turns = 0u8;
        loop {
            let next = k as isize + dir;
            if next < 0 || next >= n {
                return None;
            }
            let next = next as usize;
            let (ca, cb) = (c[k], c[next]);
            let h = (z[next] - z[k]).abs();
            let sa = sine_abs(p, ca);
            if p * cb >= 1.0 {
                // Turning point inside the layer, at c = 1/p: down and back up.
                if turns == 2 {
                    return None;
                }
                let ct = 1.0 / p;
                let ht = if cb != ca {
                    (h * (ct - ca) / (cb - ca)).clamp(0.0, h)
                } else {
                    0.0
                };
                let (dx, dt, ds) = segment(p, ht, ca, ct, sa, 0.0);
                x += 2.0 * dx;
                t += 2.0 * dt;
                s += 2.0 * ds;
                // Δx = 2 σa / (p |g|)  ⇒  dΔx/dp = −2 / (|g| p² σa).
                if cb != ca {
                    let g = (cb - ca).abs() / h;
                    scaled_derivative -= 2.0 / (g * p * p) * inv(k, sa);
                }
                dir = -dir;
                turns += 1;
            } else {
                let sb = sine_abs(p, cb);
                let (dx, dt, ds) = segment(p, h, ca, cb, sa, sb);
                x += dx;
                t += dt;
                s += ds;
                // Δx = p h (ca + cb)/(σa + σb), dσ/dp = −p c²/σ.
                let ssum = sa + sb;
                if ssum > 0.0 {
                    let base = h * (ca + cb) / ssum;
                    scaled_derivative += base * sin_s * sin_r
                        + p * p * base / ssum * (ca * ca * inv(k, sa) + cb * cb * inv(next, sb));
                }
                k = next;
            }
            // A turn brings the ray back to level `k`, a crossing takes it to the next level:
            // either way it may now be at the receiver.
            if k == self.receiver {
                return Some(self.arrival(
                    launch_angle_rad,
                    p,
                    (x, t, s),
                    scaled_derivative,
                    dir,
                    turns,
                ));
            }
        }
    }

    fn arrival(
        &self,
        launch_angle_rad: f64,
        p: f64,
        (x, t, s): (f64, f64, f64),
        scaled_derivative: f64,
        dir: isize,
        turns: u8,
    ) -> Arrival {
        let cr = self.profile.speeds_m_s[self.receiver];
        let cs = self.profile.speeds_m_s[self.source];
        let sr = sine_abs(p, cr);
        Arrival {
            launch_angle_rad,
            range_m: x,
            travel_time_s: t,
            path_length_m: s,
            arrival_angle_rad: (dir as f64 * sr).atan2(p * cr),
            invariant_s_per_m: p,
            turns,
            ray_tube_area_m2: ray_tube_area_m2(x, scaled_derivative, launch_angle_rad, sr, cs),
        }
    }

    /// `∂r/∂θ0` of an arrival by central differences (step 1e-6 rad) along rays with the
    /// same number of turns; one-sided where a neighbour does not arrive. m/rad.
    pub fn range_derivative_m(&self, arrival: &Arrival) -> f64 {
        let th = arrival.launch_angle_rad;
        let step = 1e-6;
        let same = |a: Option<Arrival>| a.filter(|a| a.turns == arrival.turns);
        let hi = (th + step).min(std::f64::consts::FRAC_PI_2);
        let lo = (th - step).max(-std::f64::consts::FRAC_PI_2);
        match (same(self.trace(hi)), same(self.trace(lo))) {
            (Some(a), Some(b)) => (a.range_m - b.range_m) / (hi - lo),
            (Some(a), None) => (a.range_m - arrival.range_m) / (hi - th),
            (None, Some(b)) => (arrival.range_m - b.range_m) / (th - lo),
            (None, None) => 0.0,
        }
    }

    /// The eigenray of `arrival` with its ray-tube spreading: the analytic area for rays
    /// without a turning point, the smoothed area ([`Endpoints::smoothed_area_m2`]) for
    /// rays that turn.
    pub fn with_spreading(&self, arrival: Arrival) -> Eigenray {
        let area = if arrival.turns == 0 {
            arrival.ray_tube_area_m2
        } else {
            self.smoothed_area_m2(&arrival)
        };
        Eigenray {
            arrival,
            spreading_loss_db: ray_tube_spreading_loss_db(area),
        }
    }

    /// Ray-tube area (m² per sr) of a turning ray from the secant of `r(θ0)` over launch
    /// angles that move its first turning point by about one layer.
    ///
    /// Why: a piecewise-linear profile has a gradient jump at every level, and `dr/dp` of a
    /// ray turning just beyond a level grows as `(1/g_below − 1/g_above)/σ` (false
    /// caustics of layered profiles, Jensen et al. 2011, ch. 3). The range itself is
    /// continuous and accurate, so its secant over `±δ`, with `δ` chosen so that the
    /// turning height moves by half the layer's thickness either way
    /// (`δ = ½ h g cos²θ0 / (c_s |sin θ0|)` from `c(z_t) = c_s / cos θ0`), is the mean
    /// slope of the smooth profile's `r(θ0)` to second order in the layer thickness.
    pub fn smoothed_area_m2(&self, arrival: &Arrival) -> f64 {
        let z = &self.profile.heights_m;
        let c = &self.profile.speeds_m_s;
        let p = arrival.invariant_s_per_m;
        let th = arrival.launch_angle_rad;
        let up = th > 0.0;
        let mut k = self.source;
        let mut layer = None;
        loop {
            let next = if up { k + 1 } else { k.wrapping_sub(1) };
            if next >= z.len() {
                break;
            }
            if p * c[next] >= 1.0 {
                layer = Some((k, next));
                break;
            }
            k = next;
        }
        let Some((a, b)) = layer else {
            return arrival.ray_tube_area_m2;
        };
        let h = (z[b] - z[a]).abs();
        let g = (c[b] - c[a]).abs() / h;
        // No gradient jump at the level below the turning layer: the analytic area holds.
        let previous = if up {
            a.checked_sub(1)
        } else {
            Some(a + 1).filter(|&i| i < z.len())
        };
        let jump = previous.is_none_or(|q| {
            let g_prev = (c[a] - c[q]).abs() / (z[a] - z[q]).abs();
            (g_prev - g).abs() > 1e-6 * g.max(g_prev)
        });
        if !jump {
            return arrival.ray_tube_area_m2;
        }
        let cs = c[self.source];
        let delta = (0.5 * h * g * th.cos().powi(2) / (cs * th.sin().abs().max(1e-9)))
            .clamp(1e-7, 0.02)
            .min(0.25 * th.abs().max(4e-7));
        let same = |x: Option<Arrival>| x.filter(|x| x.turns == arrival.turns);
        let (hi, lo) = (th + delta, th - delta);
        let slope = match (same(self.trace(hi)), same(self.trace(lo))) {
            (Some(x), Some(y)) => (x.range_m - y.range_m) / (hi - lo),
            (Some(x), None) => (x.range_m - arrival.range_m) / delta,
            (None, Some(y)) => (arrival.range_m - y.range_m) / delta,
            (None, None) => return arrival.ray_tube_area_m2,
        };
        arrival.range_m * slope.abs() * arrival.arrival_angle_rad.sin().abs() / th.cos().abs()
    }

    /// The eigenray to a receiver at horizontal range `range_m`: shooting on the launch
    /// angle. Launch angles are sampled (129 values, dense near the horizontal), the
    /// boundaries between arriving and non-arriving rays or between turn counts are
    /// located by bisection and added to the samples, then every bracket of `r(θ0) − range`
    /// on rays of one turn count is refined by bisection to 1e-14 rad; the earliest
    /// arrival wins. No bracket: [`Search::Shadow`] with the farthest lit ray short of the
    /// receiver.
    pub fn eigenray(&self, range_m: f64) -> Search {
        let half_pi = std::f64::consts::FRAC_PI_2;
        let samples = self.fan(&launch_angles(129));
        if range_m <= 1e-9 {
            let vertical = if self.source_height_m() >= self.receiver_height_m() {
                -half_pi
            } else {
                half_pi
            };
            return match self.trace(vertical) {
                Some(a) => Search::Found(self.with_spreading(a)),
                None => Search::Unreachable,
            };
        }
        let mut best: Option<Arrival> = None;
        for w in samples.windows(2) {
            let (Some(a), Some(b)) = (w[0].1, w[1].1) else {
                continue;
            };
            if a.turns != b.turns || (a.range_m - range_m) * (b.range_m - range_m) > 0.0 {
                continue;
            }
            if let Some(root) = self.refine(a, b, range_m)
                && best.is_none_or(|x| root.travel_time_s < x.travel_time_s)
            {
                best = Some(root);
            }
        }
        if let Some(a) = best {
            return Search::Found(self.with_spreading(a));
        }
        let edge = samples
            .iter()
            .filter_map(|s| s.1)
            .filter(|a| a.range_m < range_m)
            .max_by(|a, b| a.range_m.total_cmp(&b.range_m));
        match edge {
            Some(a) => Search::Shadow {
                edge: self.with_spreading(a),
                distance_m: range_m - a.range_m,
            },
            None => Search::Unreachable,
        }
    }

    /// Traces a fan of launch angles (ascending), adding the located boundaries between
    /// arriving and non-arriving rays and between turn counts.
    pub fn fan(&self, angles_rad: &[f64]) -> Vec<(f64, Option<Arrival>)> {
        let traced: Vec<(f64, Option<Arrival>)> =
            angles_rad.iter().map(|&a| (a, self.trace(a))).collect();
        let mut out = Vec::with_capacity(traced.len() + 8);
        for (i, s) in traced.iter().enumerate() {
            out.push(*s);
            if let Some(next) = traced.get(i + 1) {
                let kind = |x: &Option<Arrival>| x.map(|a| a.turns as i32).unwrap_or(-1);
                if kind(&s.1) != kind(&next.1) {
                    let (lo, hi) = self.boundary(s.0, next.0, kind(&s.1));
                    out.push(lo);
                    out.push(hi);
                }
            }
        }
        out
    }

    /// Bisects the boundary between launch angles `a < b` whose rays differ in kind
    /// (`kind_a` is the kind at `a`), to 1e-12 rad; returns the last ray on each side.
    fn boundary(
        &self,
        a: f64,
        b: f64,
        kind_a: i32,
    ) -> ((f64, Option<Arrival>), (f64, Option<Arrival>)) {
        let kind = |x: &Option<Arrival>| x.map(|a| a.turns as i32).unwrap_or(-1);
        let (mut lo, mut hi) = (a, b);
        let mut lo_ray = self.trace(a);
        let mut hi_ray = self.trace(b);
        for _ in 0..60 {
            if hi - lo < 1e-12 {
                break;
            }
            let mid = 0.5 * (lo + hi);
            let r = self.trace(mid);
            if kind(&r) == kind_a {
                lo = mid;
                lo_ray = r;
            } else {
                hi = mid;
                hi_ray = r;
            }
        }
        ((lo, lo_ray), (hi, hi_ray))
    }

    /// Bisection of `r(θ0) = range` between two arrivals with the same turn count.
    fn refine(&self, a: Arrival, b: Arrival, range_m: f64) -> Option<Arrival> {
        let (mut lo, mut hi) = (a, b);
        if lo.range_m == range_m {
            return Some(lo);
        }
        if hi.range_m == range_m {
            return Some(hi);
        }
        for _ in 0..200 {
            let width = hi.launch_angle_rad - lo.launch_angle_rad;
            if width.abs() < 1e-14 {
                break;
            }
            // Regula falsi step kept inside the middle 80 % (bisection safeguard).
            let f_lo = lo.range_m - range_m;
            let f_hi = hi.range_m - range_m;
            let frac = (f_lo / (f_lo - f_hi)).clamp(0.1, 0.9);
            let frac = if frac.is_finite() { frac } else { 0.5 };
            let mid = lo.launch_angle_rad + frac * width;
            let m = self.trace(mid).filter(|m| m.turns == a.turns)?;
            let f = m.range_m - range_m;
            if f == 0.0 {
                return Some(m);
            }
            if (f < 0.0) == (f_lo < 0.0) {
                lo = m;
            } else {
                hi = m;
            }
        }
        let f_lo = (lo.range_m - range_m).abs();
        let f_hi = (hi.range_m - range_m).abs();
        Some(if f_lo <= f_hi { lo } else { hi })
    }
}

/// `n` launch angles in (−π/2, π/2), ascending, spaced as `θ = (π/2) u |u|` for `u`
/// uniform in (−1, 1): dense near the horizontal, where the range varies fastest.
pub fn launch_angles(n: usize) -> Vec<f64> {
    let n = n.max(3);
    (0..n)
        .map(|i| {
            let u = -1.0 + 2.0 * (i as f64 + 0.5) / n as f64;
            std::f64::consts::FRAC_PI_2 * u * u.abs()
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn segment_limits_are_straight_and_vertical() {
        // Uniform layer: Δx = h cot θ, Δs = h / sin θ, Δt = Δs / c.
        let (c, h, th) = (340.0, 10.0, 0.3f64);
        let p = th.cos() / c;
        let s = th.sin();
        let (dx, dt, ds) = segment(p, h, c, c, s, s);
        assert!((dx - h / th.tan()).abs() < 1e-12);
        assert!((ds - h / s).abs() < 1e-12);
        assert!((dt - h / s / c).abs() < 1e-15);
        // Vertical ray in a gradient: Δt = h ln(cb/ca) / (cb − ca).
        let (dx, dt, ds) = segment(0.0, h, 340.0, 345.0, 1.0, 1.0);
        assert_eq!(dx, 0.0);
        assert!((ds - h).abs() < 1e-12);
        assert!((dt - h * (345.0f64 / 340.0).ln() / 5.0).abs() < 1e-15);
    }

    #[test]
    fn profile_rejects_bad_levels() {
        assert!(Profile::new(vec![0.0], vec![340.0]).is_err());
        assert!(Profile::new(vec![0.0, 0.0], vec![340.0, 340.0]).is_err());
        assert!(Profile::new(vec![1.0, 2.0], vec![340.0, 340.0]).is_err());
        assert!(Profile::new(vec![0.0, 2.0], vec![340.0, f64::NAN]).is_err());
        let p = Profile::linear(340.0, 0.1, 100.0).unwrap();
        assert!(Endpoints::new(&p, 150.0, 1.0).is_err());
        assert!(Endpoints::new(&p, f64::NAN, 1.0).is_err());
    }
}
