//! Impulsive blade-vortex-interaction loads from the prescribed (Beddoes / FRAME-D) wake
//! (Greenwood, Schmitz & Sickenberger, Appendix Eqs. 15-20), for radiation with the 1A
//! loading term.
//!
//! For every azimuth of the reference blade, the tip-vortex filaments of all blades (the wake
//! grid of [`hemiprint::source::WakeGrid`], sampled along the age) are straight segments. The upwash they
//! induce at each blade element follows from the Biot-Savart law of a straight segment with the
//! Vatistas `n = 2` core of Eq. (17) (`1/d → d/(r_c⁴ + d⁴)^{1/2}`), circulation from Eqs.
//! (15-16) at the release azimuth and core radius from Eq. (14) at the segment's age. Only the
//! segments near the blade carry the impulsive part: the far wake's smooth induced velocity is
//! already the prescribed inflow, so each segment's contribution is tapered by
//! `exp(−(d/h_w)²)` with `d` its distance to the element and `h_w` two chords (a departure
//! from the seed, which integrates the whole wake and leaves the smooth part to the inflow
//! model). The reference blade's own vortex younger than 90° of age is faded out (it sits at the
//! blade's own tip and is part of its steady loading).
//!
//! The upwash `w` gives an angle-of-attack perturbation `α = w / U_T`; the 2-D incompressible
//! indicial response (Eqs. 18-20) `α_e = α − X − Y`,
//! `X_k = X_{k−1} e^{−b_1 Δs} + A_1 Δα e^{−b_1 Δs/2}` (same for `Y` with `A_2, b_2`) and
//! `Δs = 2 U_T Δt / c`, uses the Beddoes-Leishman coefficients `A_1 = 0.3, b_1 = 0.14,
//! A_2 = 0.7, b_2 = 0.53` (Leishman 2006, Ch. 8). The lift increment
//! `ΔL' = ½ ρ U_T² c 2π α_e` acts along the blade normal; the force on the fluid is its
//! opposite. The recursion runs twice around the revolution so that the periodic solution is
//! reached.

use crate::blade_loads::LoadTable;
use crate::blade_motion::{BladeElement, BladeMotion, unit_radius_kinematics};
use hemiprint::source::{
    RotorGeometry, WakeGrid, WakeParameters, core_radius_r, vortex_circulation_m2_s,
};
use nalgebra::Vector3;
use std::f64::consts::{PI, TAU};

/// Beddoes-Leishman indicial coefficients `(A_1, b_1, A_2, b_2)` (Leishman 2006, Ch. 8).
pub const INDICIAL_COEFFICIENTS: (f64, f64, f64, f64) = (0.3, 0.14, 0.7, 0.53);

/// Taper width of the near-blade vortex influence, in chords.
pub const TAPER_WIDTH_CHORDS: f64 = 2.0;

/// Vertical (z) velocity induced at `x` by the straight vortex segment `a → b` of circulation
/// `gamma` with a Vatistas n = 2 core of radius `core`, m/s.
pub fn segment_upwash_m_s(
    x: &Vector3<f64>,
    a: &Vector3<f64>,
    b: &Vector3<f64>,
    gamma: f64,
    core: f64,
) -> f64 {
    let r0 = b - a;
    let r1 = x - a;
    let r2 = x - b;
    let cross = r1.cross(&r2);
    let l2 = r0.norm_squared();
    if l2 <= 0.0 {
        return 0.0;
    }
    let d2 = cross.norm_squared() / l2;
    let n1 = r1.norm();
    let n2 = r2.norm();
    if n1 <= 0.0 || n2 <= 0.0 {
        return 0.0;
    }
    let k = r0.dot(&(r1 / n1 - r2 / n2));
    gamma / (4.0 * PI) * k * cross.z / (l2 * (core.powi(4) + d2 * d2).sqrt())
}

/// Everything the BVI loads depend on.
#[derive(Debug, Clone, Copy)]
pub struct BviInputs<'a> {
    /// The rotor.
    pub rotor: &'a RotorGeometry,
    /// Its blade elements.
    pub elements: &'a [BladeElement],
    /// Prescribed blade motion.
    pub motion: &'a BladeMotion,
    /// Hub velocity relative to the air, frame A, m/s.
    pub hub_velocity_a_m_s: Vector3<f64>,
    /// Air density, kg/m³.
    pub density_kg_m3: f64,
    /// Thrust coefficient `C_T` (vortex strength, Eq. 16).
    pub thrust_coefficient: f64,
    /// Wake parameters (strength and core).
    pub params: &'a WakeParameters,
    /// The wake at this instant.
    pub wake: &'a WakeGrid,
}

/// BVI load increments of blade 0 on `samples` azimuths (a multiple of the wake's
/// release-azimuth grid, so that filament points fall on grid azimuths).
pub fn bvi_load_table(inputs: &BviInputs, samples: usize) -> LoadTable {
    let rotor = inputs.rotor;
    let rad = rotor.radius_m;
    let omega = rotor.rotor_speed_rad_s;
    let wake = inputs.wake;
    let ne = inputs.elements.len();
    let step = (wake.age_step_rad / TAU * samples as f64).round() as usize;
    if step == 0 {
        return LoadTable::zeros(ne, samples);
    }
    // Filament points on the sample grid of release azimuth, in metres, age-major
    // (`fine[m][a]`): the segment loop below walks the release azimuth at fixed age.
    let fine = wake.positions_on_grid_m(samples, rad);
    let gamma: Vec<f64> = (0..samples)
        .map(|a| {
            let psi = TAU * a as f64 / samples as f64;
            vortex_circulation_m2_s(inputs.params, rotor, inputs.thrust_coefficient, psi)
        })
        .collect();
    let core: Vec<f64> = (0..wake.ages)
        .map(|m| core_radius_r(inputs.params, (m as f64 + 0.5) * wake.age_step_rad) * rad)
        .collect();
    let offsets: Vec<usize> = rotor
        .blade_azimuth_offsets_rad
        .iter()
        .map(|d| ((d.rem_euclid(TAU) / TAU) * samples as f64).round() as usize % samples)
        .collect();
    let hw = TAPER_WIDTH_CHORDS * rotor.chord_m;
    let lim = 2.0 * hw;
    let r_in = rotor.root_cutout_fraction * rad - lim;
    let r_out = rad + lim;
    let mut upwash = vec![vec![0.0; samples]; ne];
    let mut u_t = vec![vec![0.0; samples]; ne];
    let mut normals = vec![vec![Vector3::zeros(); samples]; ne];
    // Blade-element points and the blade direction at every azimuth.
    let mut pts = vec![vec![Vector3::zeros(); ne]; samples];
    let mut blade_dir = Vec::with_capacity(samples);
    for (b, row) in pts.iter_mut().enumerate() {
        let psi = TAU * b as f64 / samples as f64;
        let (sp, cp) = psi.sin_cos();
        blade_dir.push((sp, cp));
        let unit = unit_radius_kinematics(inputs.motion, psi);
        for (i, e) in inputs.elements.iter().enumerate() {
            let kin = unit.at_radius(e.radius_m);
            let v = inputs.hub_velocity_a_m_s + kin.d1 * omega;
            u_t[i][b] = v.dot(&kin.tangent_unit);
            normals[i][b] = kin.normal_unit;
            let z = inputs.motion.height_above_tpp_r(e.radius_m / rad, psi) * rad;
            row[i] = Vector3::new(e.radius_m * cp, e.radius_m * sp, z);
        }
    }
    // Each (element, azimuth) sums its segments in (blade, age) order, whatever the loop
    // nesting; the azimuth is innermost so that the filament rows are read in sequence.
    for (j, &off) in offsets.iter().enumerate() {
        for m in 0..wake.ages {
            let age_mid = (m as f64 + 0.5) * wake.age_step_rad;
            let fade = if j == 0 {
                smoothstep((age_mid - PI / 4.0) / (PI / 4.0))
            } else {
                1.0
            };
            if fade <= 0.0 {
                continue;
            }
            let rc = core[m];
            // Release azimuth index (b + off − q) mod N.
            let (qa, qb) = ((m * step) % samples, ((m + 1) * step) % samples);
            let wrap = |b: usize, q: usize| {
                let mut x = b + off + samples - q; // in (0, 3N) for b, off, q < N
                while x >= samples {
                    x -= samples;
                }
                x
            };
            let (row_a, row_b) = (&fine[m], &fine[m + 1]);
            for (b, &(sp, cp)) in blade_dir.iter().enumerate() {
                let (ia, ib) = (wrap(b, qa), wrap(b, qb));
                let pa = row_a[ia];
                let pb = row_b[ib];
                // Reject segments far from the blade line.
                let (xa, ea) = (pa.x * cp + pa.y * sp, -pa.x * sp + pa.y * cp);
                let (xb, eb) = (pb.x * cp + pb.y * sp, -pb.x * sp + pb.y * cp);
                if (ea > lim && eb > lim) || (ea < -lim && eb < -lim) {
                    continue;
                }
                if (xa < r_in && xb < r_in) || (xa > r_out && xb > r_out) {
                    continue;
                }
                let g = gamma[ia] * fade;
                let seg = pb - pa;
                let l2 = seg.norm_squared();
                let (smin, smax) = (xa.min(xb) - lim, xa.max(xb) + lim);
                for (i, x) in pts[b].iter().enumerate() {
                    let ri = inputs.elements[i].radius_m;
                    if ri < smin || ri > smax {
                        continue;
                    }
                    let r1 = x - pa;
                    let t = if l2 > 0.0 {
                        (r1.dot(&seg) / l2).clamp(0.0, 1.0)
                    } else {
                        0.0
                    };
                    let dist = (r1 - seg * t).norm();
                    if dist > lim {
                        continue;
                    }
                    let taper = (-(dist / hw).powi(2)).exp();
                    upwash[i][b] += taper * segment_upwash_m_s(x, &pa, &pb, g, rc);
                }
            }
        }
    }
    indicial_load_table(inputs, samples, &upwash, &u_t, &normals)
}

/// Blade-element BVI loads from the induced upwash `w(ψ)` at each element and azimuth:
/// the effective angle of attack `α_e = α − X − Y` of the Beddoes-Leishman indicial
/// response to `α = w / U_T` (two exponential deficiency functions with
/// [`INDICIAL_COEFFICIENTS`], recurrence in the reduced time `Δs = 2 U_T Δt / c`;
/// Leishman 2006, Ch. 8; two passes round the periodic azimuth so that the second starts
/// from the converged state), then the thin-aerofoil lift `ΔL' = ½ ρ U_T² c 2π α_e`
/// along the element's normal, times its span, N.
fn indicial_load_table(
    inputs: &BviInputs,
    samples: usize,
    upwash: &[Vec<f64>],
    u_t: &[Vec<f64>],
    normals: &[Vec<Vector3<f64>>],
) -> LoadTable {
    let rotor = inputs.rotor;
    let omega = rotor.rotor_speed_rad_s;
    let mut table = LoadTable::zeros(inputs.elements.len(), samples);
    let (a1, b1, a2, b2) = INDICIAL_COEFFICIENTS;
    let dt = TAU / omega / samples as f64;
    let tip_speed = rotor.tip_speed_m_s();
    for (i, e) in inputs.elements.iter().enumerate() {
        let alpha = |k: usize| {
            let u = u_t[i][k];
            if u > 0.1 * tip_speed {
                upwash[i][k] / u
            } else {
                0.0
            }
        };
        let (mut x, mut y) = (0.0, 0.0);
        let mut prev = alpha(samples - 1);
        for pass in 0..2 {
            for k in 0..samples {
                let a = alpha(k);
                let ds = 2.0 * u_t[i][k].max(0.0) * dt / e.chord_m;
                let da = a - prev;
                x = x * (-b1 * ds).exp() + a1 * da * (-b1 * ds / 2.0).exp();
                y = y * (-b2 * ds).exp() + a2 * da * (-b2 * ds / 2.0).exp();
                prev = a;
                if pass == 1 {
                    let ae = a - x - y;
                    let u = u_t[i][k].max(0.0);
                    let dl = 0.5 * inputs.density_kg_m3 * u * u * e.chord_m * TAU * ae;
                    table.force_n[i][k] = -normals[i][k] * (dl * e.span_m);
                }
            }
        }
    }
    table
}

/// `3t² − 2t³` clamped to [0, 1].
fn smoothstep(t: f64) -> f64 {
    let t = t.clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blade_motion::blade_elements;
    use crate::blade_motion::element_kinematics;
    use hemiprint::domain::Helicopter;
    use hemiprint::source::{RotorOperatingState, StateHistory, StateSample};
    use nalgebra::Matrix3;

    /// The straightforward formulation (azimuth-major loops, filament points through
    /// `WakeGrid::position_r`), kept to check that the loop reordering of
    /// [`bvi_load_table`] changes no bit.
    fn reference_bvi_load_table(inputs: &BviInputs, samples: usize) -> LoadTable {
        let rotor = inputs.rotor;
        let rad = rotor.radius_m;
        let omega = rotor.rotor_speed_rad_s;
        let wake = inputs.wake;
        let ne = inputs.elements.len();
        let step = (wake.age_step_rad / TAU * samples as f64).round() as usize;
        if step == 0 {
            return LoadTable::zeros(ne, samples);
        }
        // Filament points on the sample grid of release azimuth, in metres.
        let fine: Vec<Vec<Vector3<f64>>> = (0..samples)
            .map(|a| {
                let psi = TAU * a as f64 / samples as f64;
                (0..=wake.ages)
                    .map(|m| wake.position_r(psi, m) * rad)
                    .collect()
            })
            .collect();
        let gamma: Vec<f64> = (0..samples)
            .map(|a| {
                let psi = TAU * a as f64 / samples as f64;
                vortex_circulation_m2_s(inputs.params, rotor, inputs.thrust_coefficient, psi)
            })
            .collect();
        let core: Vec<f64> = (0..wake.ages)
            .map(|m| core_radius_r(inputs.params, (m as f64 + 0.5) * wake.age_step_rad) * rad)
            .collect();
        let offsets: Vec<usize> = rotor
            .blade_azimuth_offsets_rad
            .iter()
            .map(|d| ((d.rem_euclid(TAU) / TAU) * samples as f64).round() as usize % samples)
            .collect();
        let hw = TAPER_WIDTH_CHORDS * rotor.chord_m;
        let lim = 2.0 * hw;
        let r_in = rotor.root_cutout_fraction * rad - lim;
        let r_out = rad + lim;
        let mut upwash = vec![vec![0.0; samples]; ne];
        let mut u_t = vec![vec![0.0; samples]; ne];
        let mut normals = vec![vec![Vector3::zeros(); samples]; ne];
        for b in 0..samples {
            let psi = TAU * b as f64 / samples as f64;
            let (sp, cp) = psi.sin_cos();
            let pts: Vec<Vector3<f64>> = inputs
                .elements
                .iter()
                .enumerate()
                .map(|(i, e)| {
                    let kin = element_kinematics(inputs.motion, e.radius_m, psi);
                    let v = inputs.hub_velocity_a_m_s + kin.d1 * omega;
                    u_t[i][b] = v.dot(&kin.tangent_unit);
                    normals[i][b] = kin.normal_unit;
                    let z = inputs.motion.height_above_tpp_r(e.radius_m / rad, psi) * rad;
                    Vector3::new(e.radius_m * cp, e.radius_m * sp, z)
                })
                .collect();
            for (j, &off) in offsets.iter().enumerate() {
                for m in 0..wake.ages {
                    let age_mid = (m as f64 + 0.5) * wake.age_step_rad;
                    let fade = if j == 0 {
                        smoothstep((age_mid - PI / 4.0) / (PI / 4.0))
                    } else {
                        1.0
                    };
                    if fade <= 0.0 {
                        continue;
                    }
                    let wrap = |q: usize| {
                        ((b + off) as isize - q as isize).rem_euclid(samples as isize) as usize
                    };
                    let (ia, ib) = (wrap(m * step), wrap((m + 1) * step));
                    let pa = fine[ia][m];
                    let pb = fine[ib][m + 1];
                    // Reject segments far from the blade line.
                    let (xa, ea) = (pa.x * cp + pa.y * sp, -pa.x * sp + pa.y * cp);
                    let (xb, eb) = (pb.x * cp + pb.y * sp, -pb.x * sp + pb.y * cp);
                    if (ea > lim && eb > lim) || (ea < -lim && eb < -lim) {
                        continue;
                    }
                    if (xa < r_in && xb < r_in) || (xa > r_out && xb > r_out) {
                        continue;
                    }
                    let g = gamma[ia] * fade;
                    let rc = core[m];
                    let seg = pb - pa;
                    let l2 = seg.norm_squared();
                    let (smin, smax) = (xa.min(xb) - lim, xa.max(xb) + lim);
                    for (i, x) in pts.iter().enumerate() {
                        let ri = inputs.elements[i].radius_m;
                        if ri < smin || ri > smax {
                            continue;
                        }
                        let r1 = x - pa;
                        let t = if l2 > 0.0 {
                            (r1.dot(&seg) / l2).clamp(0.0, 1.0)
                        } else {
                            0.0
                        };
                        let dist = (r1 - seg * t).norm();
                        if dist > lim {
                            continue;
                        }
                        let taper = (-(dist / hw).powi(2)).exp();
                        upwash[i][b] += taper * segment_upwash_m_s(x, &pa, &pb, g, rc);
                    }
                }
            }
        }
        indicial_load_table(inputs, samples, &upwash, &u_t, &normals)
    }

    #[test]
    fn reordered_loops_give_identical_loads() {
        let rotor = RotorGeometry::main_rotor(&Helicopter::ec135_like());
        let base = RotorOperatingState::with_glauert_inflow(
            &rotor, 26000.0, 35.0, 0.06, 0.0, 1.225, 340.0,
        );
        // A descent with a pitch-up, so that vortices pass the blades at small distance.
        let hist = StateHistory::new(
            (0..=20)
                .map(|k| {
                    let t = -2.0 + 0.1 * k as f64;
                    let mut s = base;
                    s.tpp_pitch_rate_rad_s = (15f64.to_radians() * (1.0 + t)).max(0.0);
                    StateSample {
                        time_s: t,
                        state: s,
                    }
                })
                .collect(),
        )
        .unwrap();
        let params = WakeParameters::default();
        let samples = 256;
        let wake = WakeGrid::dynamic(
            &rotor,
            &hist,
            &params,
            &Matrix3::identity(),
            0.0,
            32,
            TAU / 32.0,
            64,
        );
        let elements = blade_elements(
            rotor.radius_m,
            rotor.root_cutout_fraction,
            rotor.chord_m,
            0.12,
            0.08,
            12,
        );
        let motion = BladeMotion {
            coning_rad: 0.04,
            beta_1c_rad: 0.0,
            beta_1s_rad: 0.0,
        };
        let state = hist.state_at(0.0);
        let inputs = BviInputs {
            rotor: &rotor,
            elements: &elements,
            motion: &motion,
            hub_velocity_a_m_s: Vector3::new(
                -state.advance_ratio * rotor.tip_speed_m_s(),
                0.0,
                2.0,
            ),
            density_kg_m3: 1.225,
            thrust_coefficient: state.thrust_coefficient(&rotor),
            params: &params,
            wake: &wake,
        };
        let fast = bvi_load_table(&inputs, samples);
        let reference = reference_bvi_load_table(&inputs, samples);
        assert_eq!(fast, reference);
        // Not a vacuous comparison: some element sees a BVI load.
        let peak = fast
            .force_n
            .iter()
            .flatten()
            .map(|f| f.norm())
            .fold(0.0, f64::max);
        assert!(peak > 1.0, "peak BVI load {peak} N");
    }

    #[test]
    fn long_segment_is_a_line_vortex_with_vatistas_core() {
        // Vortex along +x through the origin; point at y = -d: upwash −Γ d/(2π sqrt(rc⁴+d⁴)).
        let a = Vector3::new(-1e4, 0.0, 0.0);
        let b = Vector3::new(1e4, 0.0, 0.0);
        for &d in &[0.01, 0.05, 0.3] {
            let w = segment_upwash_m_s(&Vector3::new(0.0, -d, 0.0), &a, &b, 10.0, 0.05);
            let expect = -hemiprint::source::vatistas_swirl_velocity_m_s(10.0, d, 0.05);
            assert!((w - expect).abs() < 1e-6 * expect.abs(), "{w} {expect}");
        }
    }
}
