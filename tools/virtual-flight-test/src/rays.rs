//! Curved rays in a stratified moving atmosphere: the `wind-refraction` truth effect.
//!
//! This is the generator's own ray integration, written independently of any model code.
//! The medium has a sound speed `c(z)` (from the temperature profile, `c = c(T(z))`) and a
//! horizontal wind `w(z)` (the flight's power-law profile). With the slowness vector
//! `s = ∇τ` (ground frame) and `Ω = 1 − w·s`, the ray equations of geometrical acoustics in
//! a moving medium are (Pierce, *Acoustics*, 1989, Eqs. 8-1.10 and 8-1.11; Ostashev &
//! Wilson, *Acoustics in Moving Inhomogeneous Media*, 2nd ed. 2015, Eq. 6.12):
//!
//! `dx/dt = c² s / Ω + w`,  `ds/dt = −(Ω/c) ∇c − (s·∇) w × ...` (only `∂/∂z` terms here),
//!
//! with the eikonal `|s|² = Ω² / c²`. In a stratified medium the horizontal slowness
//! `s_h` is constant along the ray (Snell's law), and `s_z(z)² = (1 − w(z)·s_h)² / c(z)² −
//! |s_h|²`. The ray can therefore be integrated in height instead of time, per metre of
//! descent:
//!
//! - `dx_h/dz = (s_h + w_h Ω / c²) / s_z` (horizontal position),
//! - `dt/dz = Ω / (c² s_z)` (travel time),
//! - `dl/dz = |c² s/Ω + w| Ω / (c² |s_z|)` (arc length, for the absorption integral).
//!
//! A ray launched upwards climbs to its turning height `z_t` (`s_z = 0`, found by
//! bisection) and comes back down: two legs of the same integrals. Because the right-hand
//! sides depend on `z` only, integrating this ODE system (RK4 or any other scheme) is a
//! quadrature; it is done with 3-point Gauss-Legendre on [`HEIGHT_STEPS`] sub-intervals,
//! after the substitution `z = z_b + H (3t² − 2t³)` on every leg, which removes the
//! `1/√|z − z_t|` singularity of `1/s_z` at a turning point at either end (the apex, or the
//! bottom of a ray grazing the receiver height at the shadow boundary). The eigenray joining
//! a source and a microphone is found by shooting: Newton's method on the launch elevation
//! and azimuth of the wave normal for the landing point, with a finite-difference Jacobian,
//! started from the straight ray (or from the previous instant's eigenray), and kept on
//! landing rays by bracketing: a step whose ray does not land is halved, and a start that
//! does not land is replaced by bisection towards a steep launch (see [`eigenray`]).
//!
//! **Spreading** follows the ray tube: rays launched in a solid angle `dΩ = cos ε dε dχ` of
//! wave-normal directions around the eigenray (elevation ε, azimuth χ) land on a horizontal
//! area `|det ∂x_h/∂(ε, χ)| dε dχ`, whose cross-section normal to the arriving ray is that area times `|ĝ_z|` (`ĝ` the
//! unit group-velocity direction at arrival). The loss re 1 m is `10 lg(dA_⊥ / dΩ)`, which is
//! `20 lg r` for a homogeneous medium at rest (tested). *Departure*: the Blokhintsev
//! invariant's O(M) impedance and flux corrections of a moving medium are neglected.
//!
//! **Shadow**: when no ray reaches the microphone (every ray turns up before the ground,
//! upwind at long range: the bracket closes on the limiting ray short of the microphone),
//! [`eigenray`] returns `None`; the simulation then uses the straight ray with the
//! excess attenuation of the diffracted field below ([`shadow_attenuation_db`]).
//!
//! **The shadow's field** (the truth's own rule, independent of the model's): the receiver
//! is `Δ = r − r_lim` past the limiting ray along the ground at that azimuth
//! ([`limiting_range_m`], found in this medium by bisecting the landing boundary of the
//! launch elevation), the local radius of curvature of the effective sound speed near the
//! ground `R = c_eff(0)/|ḡ|`, `ḡ` the mean gradient over the first mode's height
//! ([`shadow_radius_m`], per frequency), and the field is the residue (creeping-wave)
//! series of a rigid surface, five modes ([`shadow_diffraction_loss_db`]), below the
//! classical half amplitude at the boundary and saturating by turbulent scattering
//! ([`SHADOW_SATURATION_DB`]). THEORY.md section 10 §5, "The truth's shadow".
//!
//! ```
//! use virtual_flight_test::rays::shadow_attenuation_db;
//! let at_boundary = shadow_attenuation_db(0.0);
//! assert!(at_boundary > 5.9 && at_boundary < 6.1); // half amplitude, -6 dB
//! assert!(shadow_attenuation_db(1.0) > at_boundary);
//! assert!(shadow_attenuation_db(50.0) < 25.0 + 1e-9); // turbulent saturation
//! ```

use hemiprint::domain::{Atmosphere, Wind};
use nalgebra::{Vector2, Vector3};

/// Gauss-Legendre sub-intervals in height per ray leg.
pub const HEIGHT_STEPS: usize = 24;

/// A stratified moving medium: sound speed and wind as functions of height.
#[derive(Debug, Clone, Copy)]
pub struct Medium {
    /// The atmosphere (temperature profile).
    pub atmosphere: Atmosphere,
    /// The wind profile.
    pub wind: Wind,
}

impl Medium {
    /// Still air (no wind) over the default atmosphere with temperature lapse rate
    /// `lapse_k_per_m`, K/m (negative: temperature falling with height).
    pub fn still_air(lapse_k_per_m: f64) -> Medium {
        Medium {
            atmosphere: Atmosphere {
                temperature_lapse_k_per_m: lapse_k_per_m,
                ..Atmosphere::default()
            },
            wind: Wind::default(),
        }
    }

    /// Sound speed `c(z)`, m/s.
    pub fn sound_speed_m_s(&self, z_m: f64) -> f64 {
        self.atmosphere.speed_of_sound_m_s_at(z_m.max(0.0))
    }

    /// Horizontal wind `w(z)` (east, north), m/s.
    pub fn wind_m_s(&self, z_m: f64) -> Vector2<f64> {
        let w = self.wind.velocity_at_m_s(z_m.max(0.0));
        Vector2::new(w.x, w.y)
    }
}

/// What the integration of one ray from the source height down to the receiver height gives.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RayIntegral {
    /// Horizontal displacement source → landing point, m.
    pub displacement_m: Vector2<f64>,
    /// Travel time, s.
    pub travel_time_s: f64,
    /// Arc length, m.
    pub path_length_m: f64,
    /// Unit group-velocity direction at arrival (ground frame).
    pub arrival_direction: Vector3<f64>,
    /// Horizontal slowness of the ray (constant along it), s/m.
    pub slowness_h: Vector2<f64>,
}

/// Vertical slowness `s_z` (negative: descending) at height `z` for horizontal slowness
/// `s_h`, or `None` at or beyond a turning point.
fn vertical_slowness(medium: &Medium, s_h: &Vector2<f64>, z_m: f64) -> Option<f64> {
    let c = medium.sound_speed_m_s(z_m);
    let omega = 1.0 - medium.wind_m_s(z_m).dot(s_h);
    let sz2 = omega * omega / (c * c) - s_h.norm_squared();
    (sz2 > 0.0).then(|| -sz2.sqrt())
}

/// Right-hand side `d/dz (x, y, t, l)` of a descending ray (module documentation), with
/// `dz < 0` along the ray so every quantity is returned per metre of descent.
fn descent_rates(medium: &Medium, s_h: &Vector2<f64>, z_m: f64) -> Option<[f64; 4]> {
    let sz = vertical_slowness(medium, s_h, z_m)?;
    let c = medium.sound_speed_m_s(z_m);
    let w = medium.wind_m_s(z_m);
    let omega = 1.0 - w.dot(s_h);
    let c2 = c * c;
    // Group velocity c² s / Ω + w.
    let g = Vector3::new(
        c2 * s_h.x / omega + w.x,
        c2 * s_h.y / omega + w.y,
        c2 * sz / omega,
    );
    let dz_dt = g.z; // < 0
    let per_m_descent = 1.0 / (-dz_dt);
    Some([
        g.x * per_m_descent,
        g.y * per_m_descent,
        per_m_descent,
        g.norm() * per_m_descent,
    ])
}

/// Gauss-Legendre 3-point nodes and weights on [0, 1].
const GAUSS3: [(f64, f64); 3] = [
    (0.112_701_665_379_258_3, 5.0 / 18.0),
    (0.5, 8.0 / 18.0),
    (0.887_298_334_620_741_7, 5.0 / 18.0),
];

/// Integrates the rates of one monotonic leg from `z_top` down to `z_bottom`. Either end
/// may be a turning point (the apex of an upward launch, or the bottom of a ray grazing the
/// receiver height near the shadow boundary), where `1/s_z` has an inverse-square-root
/// singularity; the substitution `z = z_bottom + H (3t² − 2t³)`, `dz = 6H t(1 − t) dt`
/// (`H = z_top − z_bottom`), whose derivative vanishes linearly at both ends, removes it at
/// both ends and leaves smooth integrands smooth.
fn leg(medium: &Medium, s_h: &Vector2<f64>, z_top: f64, z_bottom: f64) -> Option<[f64; 4]> {
    let mut acc = [0.0f64; 4];
    let span = z_top - z_bottom;
    if span <= 0.0 {
        return Some(acc);
    }
    let n = HEIGHT_STEPS;
    let h = 1.0 / n as f64;
    for k in 0..n {
        for (x, w) in GAUSS3 {
            let t = (k as f64 + x) * h;
            let z = z_bottom + span * t * t * (3.0 - 2.0 * t);
            let jac = 6.0 * span * t * (1.0 - t);
            let r = descent_rates(medium, s_h, z)?;
            for j in 0..4 {
                acc[j] += w * h * jac * r[j];
            }
        }
    }
    Some(acc)
}

/// Height above `z_from_m` (up to [`MAX_APEX_M`]) where a ray of horizontal slowness `s_h`
/// turns (`s_z = 0`), by bisection; `None` if it never turns below that height.
fn turning_height_m(medium: &Medium, s_h: &Vector2<f64>, z_from_m: f64) -> Option<f64> {
    let sz2 = |z: f64| {
        let c = medium.sound_speed_m_s(z);
        let omega = 1.0 - medium.wind_m_s(z).dot(s_h);
        omega * omega / (c * c) - s_h.norm_squared()
    };
    let (mut lo, mut hi) = (z_from_m, MAX_APEX_M);
    if sz2(hi) > 0.0 {
        return None;
    }
    for _ in 0..60 {
        let mid = 0.5 * (lo + hi);
        if sz2(mid) > 0.0 { lo = mid } else { hi = mid }
    }
    Some(lo)
}

/// Highest turning point considered, m (rays turning higher count as escaping).
pub const MAX_APEX_M: f64 = 5000.0;

/// Horizontal slowness of the wave normal launched at elevation `elevation_rad` (negative
/// down) and azimuth `azimuth_rad` (counter-clockwise from east) at height `z_m`:
/// `s = n / (c + w·n)`.
pub fn launch_slowness(
    medium: &Medium,
    elevation_rad: f64,
    azimuth_rad: f64,
    z_m: f64,
) -> Vector2<f64> {
    let (se, ce) = elevation_rad.sin_cos();
    let _ = se;
    let nh = Vector2::new(ce * azimuth_rad.cos(), ce * azimuth_rad.sin());
    let c = medium.sound_speed_m_s(z_m);
    nh / (c + medium.wind_m_s(z_m).dot(&nh))
}

/// Integrates the ray launched at (`elevation_rad`, `azimuth_rad`) from `z_source_m` to
/// `z_receiver_m`: straight down for a downward launch, up to its turning point and back
/// down for an upward one; `None` if it turns before the receiver height or escapes.
pub fn integrate_ray(
    medium: &Medium,
    elevation_rad: f64,
    azimuth_rad: f64,
    z_source_m: f64,
    z_receiver_m: f64,
) -> Option<RayIntegral> {
    if z_source_m.is_nan() || z_source_m <= z_receiver_m {
        return None;
    }
    let s_h = launch_slowness(medium, elevation_rad, azimuth_rad, z_source_m);
    let acc = if elevation_rad < 0.0 {
        leg(medium, &s_h, z_source_m, z_receiver_m)?
    } else {
        let zt = turning_height_m(medium, &s_h, z_source_m)?;
        let up = leg(medium, &s_h, zt, z_source_m)?;
        let down = leg(medium, &s_h, zt, z_receiver_m)?;
        [
            up[0] + down[0],
            up[1] + down[1],
            up[2] + down[2],
            up[3] + down[3],
        ]
    };
    let z = z_receiver_m;
    let sz = vertical_slowness(medium, &s_h, z)?;
    let c = medium.sound_speed_m_s(z);
    let w = medium.wind_m_s(z);
    let omega = 1.0 - w.dot(&s_h);
    let arrival = Vector3::new(
        c * c * s_h.x / omega + w.x,
        c * c * s_h.y / omega + w.y,
        c * c * sz / omega,
    )
    .normalize();
    Some(RayIntegral {
        displacement_m: Vector2::new(acc[0], acc[1]),
        travel_time_s: acc[2],
        path_length_m: acc[3],
        arrival_direction: arrival,
        slowness_h: s_h,
    })
}

/// The eigenray from a source to a receiver.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Eigenray {
    /// Launch elevation and azimuth of the wave normal, rad (the shooting parameters).
    pub launch_rad: Vector2<f64>,
    /// Full slowness vector at the source (ground frame), s/m: the Doppler factor of a
    /// source moving at `V` is `1 / (1 − V·s)`.
    pub slowness_source: Vector3<f64>,
    /// Unit wave-normal direction at the source (the emission direction in the air).
    pub launch_wave_normal: Vector3<f64>,
    /// Travel time, s.
    pub travel_time_s: f64,
    /// Arc length, m.
    pub path_length_m: f64,
    /// Ray-tube spreading loss re 1 m, dB (positive = loss).
    pub spreading_loss_db: f64,
}

/// Straight-ray starting guess (launch elevation, azimuth) along the geometric direction.
pub fn straight_guess(source_m: &Vector3<f64>, receiver_m: &Vector3<f64>) -> Vector2<f64> {
    let d = receiver_m - source_m;
    Vector2::new(d.z.atan2(d.x.hypot(d.y)), d.y.atan2(d.x))
}

/// Newton steps of the eigenray search.
pub const MAX_NEWTON_STEPS: usize = 100;
/// Landing tolerance of the eigenray search, m.
pub const LANDING_TOLERANCE_M: f64 = 0.01;
/// Width of a launch-angle bracket (one landing, one non-landing ray) below which the
/// bracket counts as resolved, rad: the search then sits on the limiting ray.
pub const BRACKET_TOLERANCE_RAD: f64 = 1e-11;

/// Shoots for the eigenray from `source_m` to `receiver_m`, starting from `guess`
/// (launch elevation, azimuth): Newton's method with a finite-difference Jacobian on the
/// landing point, kept on landing rays by bracketing.
///
/// - If the guess does not land, the launch elevation is bisected between it and a steep
///   downward launch (which lands) to the landing side of the boundary, which becomes the
///   start.
/// - A Newton step whose ray does not land is halved until it does: the current (landing)
///   ray and the trial (non-landing) one bracket the boundary, so the search can walk up to
///   the limiting ray (grazing the receiver height) however steep `r(ε)` is there.
/// - The finite differences of the Jacobian are taken backwards when the forward ray does
///   not land.
///
/// `None` in a shadow: the step towards the receiver had to be halved below
/// [`BRACKET_TOLERANCE_RAD`] without landing (the limiting ray falls short of the receiver),
/// or no launch lands at all, or no convergence within [`MAX_NEWTON_STEPS`].
pub fn eigenray(
    medium: &Medium,
    source_m: &Vector3<f64>,
    receiver_m: &Vector3<f64>,
    guess: Vector2<f64>,
) -> Option<Eigenray> {
    let target = Vector2::new(receiver_m.x - source_m.x, receiver_m.y - source_m.y);
    let (zs, zr) = (source_m.z, receiver_m.z);
    let dp = 1e-6;
    let shoot = |q: &Vector2<f64>| integrate_ray(medium, q.x, q.y, zs, zr);
    let clamp = |mut q: Vector2<f64>| {
        q.x = q.x.clamp(-1.5, 1.2);
        q
    };
    let mut p = clamp(guess);
    let mut r0 = match shoot(&p) {
        Some(r) => r,
        None => {
            // Bracket the boundary between a steep (landing) launch and the guess.
            let mut lo = Vector2::new(-1.5, p.y);
            let mut r_lo = shoot(&lo)?;
            let mut hi = p;
            while (hi.x - lo.x).abs() > BRACKET_TOLERANCE_RAD {
                let mid = 0.5 * (lo + hi);
                match shoot(&mid) {
                    Some(r) => {
                        lo = mid;
                        r_lo = r;
                    }
                    None => hi = mid,
                }
            }
            p = lo;
            r_lo
        }
    };
    for _ in 0..MAX_NEWTON_STEPS {
        let miss = target - r0.displacement_m;
        let column = |e: Vector2<f64>| -> Option<Vector2<f64>> {
            match shoot(&(p + e * dp)) {
                Some(r) => Some((r.displacement_m - r0.displacement_m) / dp),
                None => shoot(&(p - e * dp)).map(|r| (r0.displacement_m - r.displacement_m) / dp),
            }
        };
        let j = nalgebra::Matrix2::from_columns(&[
            column(Vector2::new(1.0, 0.0))?,
            column(Vector2::new(0.0, 1.0))?,
        ]);
        if miss.norm() < LANDING_TOLERANCE_M {
            // Ray tube: dΩ = cos ε dε dχ of wave normals, landing area |det J| dε dχ.
            let d_omega = p.x.cos();
            let area_perp = j.determinant().abs() * r0.arrival_direction.z.abs();
            if !(d_omega > 0.0 && area_perp > 0.0) {
                return None;
            }
            let sz = vertical_slowness(medium, &r0.slowness_h, zs).unwrap_or(0.0);
            let sz = if p.x < 0.0 { sz } else { -sz };
            let (se, ce) = p.x.sin_cos();
            return Some(Eigenray {
                launch_rad: p,
                slowness_source: Vector3::new(r0.slowness_h.x, r0.slowness_h.y, sz),
                launch_wave_normal: Vector3::new(ce * p.y.cos(), ce * p.y.sin(), se),
                travel_time_s: r0.travel_time_s,
                path_length_m: r0.path_length_m,
                spreading_loss_db: 10.0 * (area_perp / d_omega).log10(),
            });
        }
        let mut step = j.try_inverse()? * miss;
        // At most 5 degrees per step, and never to a vertical launch.
        let limit = 5f64.to_radians();
        if step.norm() > limit {
            step *= limit / step.norm();
        }
        // Halve the step until its ray lands (bracket: p lands, p + step does not).
        let landed = loop {
            let q = clamp(p + step);
            if let Some(r) = shoot(&q) {
                break Some((q, r));
            }
            step *= 0.5;
            if step.norm() < BRACKET_TOLERANCE_RAD {
                break None;
            }
        };
        (p, r0) = landed?;
    }
    None
}

/// The first five zeros `a_n'` of the derivative of the Airy function, `Ai'(−a_n') = 0`
/// (Abramowitz & Stegun 1964, Table 10.13, column `a'_s`; the first three also in the SciPy
/// `special.ai_zeros` documentation to 8 decimals). Tested against the zeros of
/// [`airy_ai_prime`].
pub const AIRY_AI_PRIME_ZEROS: [f64; 5] = [
    1.018_792_972,
    3.248_197_582,
    4.820_099_211,
    6.163_307_356,
    7.372_177_255,
];

/// Excess attenuation at the geometrical shadow boundary, dB: `20 lg 2`, the field there
/// being half the lit amplitude (Sommerfeld's half-plane, the Fresnel integral at zero
/// argument; Pierce 1989, ch. 9, the transition function at the shadow boundary; Keller's
/// geometrical theory of diffraction).
pub const SHADOW_BOUNDARY_LOSS_DB: f64 = 6.020_599_913_279_624;

/// Saturation of the shadow's excess attenuation by turbulent scattering into the shadow,
/// dB. Measured upwind shadows level off at about 20-30 dB (Wiener & Keast 1959, JASA 31;
/// Embleton 1996, JASA 100, the shadow-zone section); the middle of that range is taken.
/// (The model caps at the lower end, 20 dB: the truth need not agree.)
pub const SHADOW_SATURATION_DB: f64 = 25.0;

/// Tolerance of the limiting ray's launch elevation in [`limiting_range_m`], rad (at the
/// ranges here, below a millimetre of range away from the grazing fold).
pub const LIMITING_RAY_TOLERANCE_RAD: f64 = 1e-10;

/// `Ai'(x)`, the derivative of the Airy function of the first kind, from its Maclaurin
/// series: `Ai(x) = Σ c_n xⁿ` with `c_0 = Ai(0) = 0.355028053887817`, `c_1 = Ai'(0) =
/// −0.258819403792807`, `c_2 = 0` and `c_{n+3} = c_n / ((n+3)(n+2))` from `Ai'' = x Ai`
/// (Abramowitz & Stegun 10.4.1-10.4.5). Accurate to about 1e-10 for `|x| ≤ 8` (the
/// terms reach ~1e6 there), which is where it is used; not for large `|x|`.
pub fn airy_ai_prime(x: f64) -> f64 {
    // c[m % 3] holds c_m as m advances.
    let mut c = [0.355_028_053_887_817_2, -0.258_819_403_792_806_8, 0.0];
    let mut sum = c[1]; // m = 1: 1 · c_1 · x⁰
    let mut power = 1.0; // x^(m−1)
    for m in 2..AIRY_SERIES_TERMS {
        if m >= 3 {
            c[m % 3] /= (m * (m - 1)) as f64;
        }
        power *= x;
        sum += m as f64 * c[m % 3] * power;
    }
    sum
}

/// Terms of the Maclaurin series of [`airy_ai_prime`] (the last one is below 1e-40 of the
/// largest for `|x| ≤ 8`).
const AIRY_SERIES_TERMS: usize = 150;

/// Horizontal range of the limiting ray, m: the farthest landing point, on the receiver
/// height, of the rays launched from `source_m` with the wave-normal azimuth of the
/// receiver. The landing boundary in launch elevation (between a steep downward launch,
/// which lands, and the first of 0, 0.6, 1.2 rad that does not) is bisected to
/// [`LIMITING_RAY_TOLERANCE_RAD`] and the largest landing range met is kept (the range of
/// `r(ε)` may fold just short of the boundary). `None` when every launch lands (no
/// shadow boundary at this azimuth) or none does.
///
/// Departure: the range is measured to the landing point, which a crosswind drifts a
/// little off the receiver's azimuth (by about `u/c`); the receiver's depth into the shadow
/// is `r − r_lim` with `r` its horizontal distance.
pub fn limiting_range_m(
    medium: &Medium,
    source_m: &Vector3<f64>,
    receiver_m: &Vector3<f64>,
) -> Option<f64> {
    let (zs, zr) = (source_m.z, receiver_m.z);
    let azimuth = (receiver_m.y - source_m.y).atan2(receiver_m.x - source_m.x);
    let shoot = |e: f64| integrate_ray(medium, e, azimuth, zs, zr);
    let mut lo = -1.5;
    let mut best = shoot(lo)?.displacement_m.norm();
    let mut hi = [0.0, 0.6, 1.2].into_iter().find(|&e| shoot(e).is_none())?;
    while hi - lo > LIMITING_RAY_TOLERANCE_RAD {
        let mid = 0.5 * (lo + hi);
        match shoot(mid) {
            Some(r) => {
                lo = mid;
                best = best.max(r.displacement_m.norm());
            }
            None => hi = mid,
        }
    }
    Some(best)
}

/// Effective sound speed `c_eff(z) = c(z) + w(z)·n_h` towards the horizontal unit
/// direction `n_h`, m/s (the effective-sound-speed approximation, used only for the
/// shadow's curvature; Salomons 2001, ch. 2; Ostashev 1997, ch. 3).
pub fn effective_sound_speed_m_s(medium: &Medium, direction_h: &Vector2<f64>, z_m: f64) -> f64 {
    medium.sound_speed_m_s(z_m) + medium.wind_m_s(z_m).dot(direction_h)
}

/// Radius of curvature of the upward-refracting medium seen by the shadow's first mode at
/// frequency `frequency_hz`, m: `R = c_eff(0)/|ḡ|` with `ḡ = (c_eff(H) − c_eff(0))/H` the
/// mean gradient of the effective sound speed over the first mode's height `H = a_1' ℓ`,
/// `ℓ = (R/(2k²))^{1/3}`, `k = 2πf/c_eff(0)` (the height below which the first mode's Airy
/// function `Ai(z/ℓ − a_1')` oscillates, i.e. where its energy travels; Pierce 1989, ch. 9,
/// the creeping-wave height scale), solved by fixed-point iteration from `H` = receiver
/// height, `H` kept within [`receiver_height_m`, 1000 m]. This is the LOCAL curvature near
/// the ground (a power-law wind's gradient grows without bound towards the ground, so low
/// frequencies, whose mode is taller, see a larger radius). `None` if the mean gradient is
/// not negative (no upward refraction near the ground).
pub fn shadow_radius_m(
    medium: &Medium,
    direction_h: &Vector2<f64>,
    receiver_height_m: f64,
    frequency_hz: f64,
) -> Option<f64> {
    let c0 = effective_sound_speed_m_s(medium, direction_h, 0.0);
    let k = 2.0 * std::f64::consts::PI * frequency_hz / c0;
    let z_min = receiver_height_m.max(0.25);
    let mut h = z_min;
    let mut radius = f64::NAN;
    for _ in 0..40 {
        let g = (effective_sound_speed_m_s(medium, direction_h, h) - c0) / h;
        if g.is_nan() || g >= 0.0 {
            return None;
        }
        radius = c0 / -g;
        let ell = (radius / (2.0 * k * k)).cbrt();
        let next = (AIRY_AI_PRIME_ZEROS[0] * ell).clamp(z_min, 1000.0);
        let converged = (next - h).abs() < 1e-6 * h;
        h = next;
        if converged {
            break;
        }
    }
    radius.is_finite().then_some(radius)
}

/// Dimensionless depth into the shadow `ξ = Δ (k/(2R²))^{1/3}` (Fock's parameter: the
/// arc `Δ` past the boundary over the creeping-wave length `(2R²/k)^{1/3}`; Pierce 1989,
/// ch. 9), for a depth `Δ = depth_m` m, radius `radius_m` and wavenumber
/// `wavenumber_rad_m`. Negative depths (lit side) give 0.
pub fn shadow_depth(depth_m: f64, radius_m: f64, wavenumber_rad_m: f64) -> f64 {
    depth_m.max(0.0) * (wavenumber_rad_m / (2.0 * radius_m * radius_m)).cbrt()
}

/// Decay rate of the first mode, dB per unit of `ξ`: `20 lg(e) (√3/2) a_1'` (the imaginary
/// part of `τ_1 = a_1' e^{iπ/3}`).
pub fn first_mode_decay_db_per_xi() -> f64 {
    20.0 * std::f64::consts::LOG10_E * 0.75f64.sqrt() * AIRY_AI_PRIME_ZEROS[0]
}

/// Diffraction loss of the shadow field re its boundary value, dB, at dimensionless depth
/// `xi` (≥ 0):
///
/// `D(ξ) = −20 lg |Σ_n e^{iτ_n ξ}/τ_n| / Σ_n 1/|τ_n|`,  `τ_n = a_n' e^{iπ/3}`, n = 1..5,
///
/// the residue series of the field in the shadow of a rigid convex surface (or,
/// equivalently, of an upward-refracting linear profile over rigid ground) with source and
/// receiver near the surface: each pole `τ_n` of `w₁(τ)/w₁'(τ)` (zeros of Ai') contributes
/// `e^{iτ_n ξ}` with residue `1/τ_n` (since `w₁'' = τ w₁`) (Fock 1965, ch. 10; Pierce 1989,
/// ch. 9; Berry & Daigle 1988). The modes are coherent: their relative phases
/// `a_n' ξ/2` are kept. Departures: five modes, normalised to 1 at `ξ = 0` instead of
/// Fock's `√(πξ)` prefactor times the full series (which the truncated series cannot
/// reproduce near the boundary); heights of source and receiver (height-gain functions)
/// ignored. For large `ξ` the first mode dominates and `D` grows at
/// [`first_mode_decay_db_per_xi`].
pub fn shadow_diffraction_loss_db(xi: f64) -> f64 {
    let xi = xi.max(0.0);
    let (half_sqrt3, half) = (0.75f64.sqrt(), 0.5);
    let (mut re, mut im, mut norm) = (0.0, 0.0, 0.0);
    for a in AIRY_AI_PRIME_ZEROS {
        // e^{iτξ}/τ = e^{−(√3/2) a ξ} e^{i a ξ/2} e^{−iπ/3} / a; the common phase drops out.
        let amp = (-half_sqrt3 * a * xi).exp() / a;
        let phase = half * a * xi;
        re += amp * phase.cos();
        im += amp * phase.sin();
        norm += 1.0 / a;
    }
    -20.0 * (re.hypot(im) / norm).log10()
}

/// Excess attenuation of the truth's shadow field at dimensionless depth `xi`, dB:
///
/// `A(ξ) = −10 lg(10^{−(A_b + D(ξ))/10} + 10^{−A_sat/10})`,
///
/// the diffracted field ([`shadow_diffraction_loss_db`]) starting at the half amplitude of
/// the boundary (`A_b` = [`SHADOW_BOUNDARY_LOSS_DB`]) plus, incoherently, the field scattered
/// into the shadow by turbulence, which holds the total at most [`SHADOW_SATURATION_DB`]
/// below the lit level (Wiener & Keast 1959; Embleton 1996). At `ξ = 0` it is 5.96 dB; it
/// is non-decreasing in `ξ` and tends to `A_sat`. Not finite input gives `A_sat`.
pub fn shadow_attenuation_db(xi: f64) -> f64 {
    if !xi.is_finite() {
        return SHADOW_SATURATION_DB;
    }
    let diffracted = SHADOW_BOUNDARY_LOSS_DB + shadow_diffraction_loss_db(xi);
    -10.0 * (10f64.powf(-diffracted / 10.0) + 10f64.powf(-SHADOW_SATURATION_DB / 10.0)).log10()
}

/// Excess attenuation per band of a receiver in the shadow, dB: depth `Δ = r − r_lim`
/// ([`limiting_range_m`]), radius per band ([`shadow_radius_m`]), `k = 2πf/c_eff(0)`,
/// [`shadow_attenuation_db`]. Where the limiting range or the radius cannot be found (every
/// launch lands, or no upward refraction near the ground), the saturation value
/// [`SHADOW_SATURATION_DB`] is used in every band (the crude rule, stated).
pub fn shadow_band_attenuation_db(
    medium: &Medium,
    source_m: &Vector3<f64>,
    receiver_m: &Vector3<f64>,
    frequencies_hz: &[f64],
) -> Vec<f64> {
    let d = Vector2::new(receiver_m.x - source_m.x, receiver_m.y - source_m.y);
    let r = d.norm();
    let (Some(r_lim), true) = (limiting_range_m(medium, source_m, receiver_m), r > 0.0) else {
        return vec![SHADOW_SATURATION_DB; frequencies_hz.len()];
    };
    let n_h = d / r;
    let c0 = effective_sound_speed_m_s(medium, &n_h, 0.0);
    frequencies_hz
        .iter()
        .map(|&f| match shadow_radius_m(medium, &n_h, receiver_m.z, f) {
            Some(radius) => {
                let k = 2.0 * std::f64::consts::PI * f / c0;
                shadow_attenuation_db(shadow_depth(r - r_lim, radius, k))
            }
            None => SHADOW_SATURATION_DB,
        })
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;

    fn still(lapse: f64) -> Medium {
        Medium::still_air(lapse)
    }

    #[test]
    fn homogeneous_still_air_gives_the_straight_ray() {
        let m = still(0.0);
        let src = Vector3::new(0.0, 0.0, 150.0);
        let rcv = Vector3::new(300.0, -400.0, 0.01);
        let r = eigenray(&m, &src, &rcv, straight_guess(&src, &rcv)).unwrap();
        let d = (rcv - src).norm();
        let c = m.sound_speed_m_s(0.0);
        assert!(
            (r.path_length_m - d).abs() < 1e-3,
            "{}",
            r.path_length_m - d
        );
        assert!((r.travel_time_s - d / c).abs() < 1e-6);
        assert!((r.spreading_loss_db - 20.0 * d.log10()).abs() < 1e-3);
        assert!((r.launch_wave_normal - (rcv - src) / d).norm() < 1e-6);
    }

    /// Range of the limiting ray (grazing the receiver height) in still air with a
    /// constant lapse rate: `c² = γ R T(z)` is linear in `z` (`dc²/dz = γ R dT/dz = m`), and
    /// Snell's law `p = cos ε / c` gives `x = ∫ p c dz / √(1 − p²c²) = F(p c)/(m p²)`
    /// between the two heights, `F(u) = asin u − u √(1 − u²)`; the limiting ray has
    /// `p = 1/c_r`, hence `x_lim = c_r² (π/2 − F(c_s/c_r)) / |m|`.
    fn limiting_range_m(m: &Medium, zs: f64, zr: f64) -> f64 {
        let (cs, cr) = (m.sound_speed_m_s(zs), m.sound_speed_m_s(zr));
        let slope = hemiprint::constants::HEAT_CAPACITY_RATIO_AIR
            * hemiprint::constants::GAS_CONSTANT_DRY_AIR_J_KG_K
            * m.atmosphere.temperature_lapse_k_per_m;
        let f = |u: f64| u.asin() - u * (1.0 - u * u).sqrt();
        cr * cr * (std::f64::consts::FRAC_PI_2 - f(cs / cr)) / slope.abs()
    }

    #[test]
    fn eigenrays_are_found_up_to_the_limiting_ray_and_none_beyond() {
        let m = still(-0.0065);
        let (zs, zr) = (150.0, 1.2);
        let x_lim = limiting_range_m(&m, zs, zr);
        assert!(x_lim > 4000.0 && x_lim < 6000.0, "{x_lim}");
        let src = Vector3::new(0.0, 0.0, zs);
        let at = |x: f64| Vector3::new(-x * 0.6, -x * 0.8, zr);
        // Guesses that land (straight ray) and that do not (launched upwards: in upward
        // refraction it never comes down), from 1 km to 1 m short of the limiting ray.
        for x in [1000.0, 3000.0, x_lim - 50.0, x_lim - 5.0, x_lim - 1.0] {
            let rcv = at(x);
            for guess in [straight_guess(&src, &rcv), Vector2::new(0.2, 0.0)] {
                let r = eigenray(&m, &src, &rcv, guess)
                    .unwrap_or_else(|| panic!("no eigenray {:.1} m short", x_lim - x));
                let miss = (r.launch_wave_normal.xy().normalize() - rcv.xy().normalize()).norm();
                assert!(
                    miss < 2.0 * LANDING_TOLERANCE_M / x,
                    "azimuth off by {miss}"
                );
                assert!(r.spreading_loss_db.is_finite());
            }
        }
        // Snell invariant of the last one: that of the limiting ray, cos ε_lim = c_s/c_r.
        let rcv = at(x_lim - 1.0);
        let r = eigenray(&m, &src, &rcv, straight_guess(&src, &rcv)).unwrap();
        let cos_lim = m.sound_speed_m_s(zs) / m.sound_speed_m_s(zr);
        assert!(
            (r.launch_rad.x.cos() / cos_lim - 1.0).abs() < 1e-5,
            "{} vs {}",
            r.launch_rad.x.cos(),
            cos_lim
        );
        assert!(r.launch_rad.x < 0.0);
        // Beyond it: shadow, whatever the guess.
        for x in [x_lim + 1.0, x_lim + 10.0, 2.0 * x_lim] {
            let rcv = at(x);
            for guess in [straight_guess(&src, &rcv), Vector2::new(0.2, 0.0)] {
                assert!(
                    eigenray(&m, &src, &rcv, guess).is_none(),
                    "eigenray {:.1} m beyond the limiting ray",
                    x - x_lim
                );
            }
        }
    }

    #[test]
    fn downwind_rays_arrive_earlier_and_launch_higher_than_upwind() {
        // Wind from the west (blowing east), sheared: downwind is +x.
        let m = Medium {
            atmosphere: Atmosphere::default(),
            wind: Wind {
                speed_m_s: 8.0,
                from_deg: 270.0,
                reference_height_m: 10.0,
                shear_exponent: 0.2,
            },
        };
        let src = Vector3::new(0.0, 0.0, 150.0);
        let down = Vector3::new(1500.0, 0.0, 0.01);
        let up = Vector3::new(-1500.0, 0.0, 0.01);
        let rd = eigenray(&m, &src, &down, straight_guess(&src, &down)).unwrap();
        let straight = 20.0 * (down - src).norm().log10();
        let c0 = m.sound_speed_m_s(0.0);
        // Carried by the wind: earlier than in still air.
        assert!(rd.travel_time_s < (down - src).norm() / c0);
        // Downward refraction: launched above the straight line.
        assert!(rd.launch_rad.x > straight_guess(&src, &down).x);
        assert!(
            (rd.spreading_loss_db - straight).abs() < 6.0,
            "{}",
            rd.spreading_loss_db
        );
        match eigenray(&m, &src, &up, straight_guess(&src, &up)) {
            None => {} // shadow: the expected outcome upwind at long range
            Some(ru) => {
                assert!(ru.travel_time_s > rd.travel_time_s);
                assert!(ru.launch_rad.x < straight_guess(&src, &up).x);
            }
        }
    }
}
