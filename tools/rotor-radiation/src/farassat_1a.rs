//! Farassat's Formulation 1A for compact blade elements: thickness and loading noise in the
//! time domain, at an observer that may move with the hub.
//!
//! **Loading** (Farassat 1A loading term, as written by Greenwood et al. Eq. (21) and used in
//! WOPWOP, Brentner 1986, NASA TM-87721), for a compact element whose force on the fluid is
//! `l` (N, the chordwise integral of `P_ij n_j dS`):
//!
//! `4π p_L = [ l̇_r / (c r (1−M_r)²) + (l_r − l_M) / (r² (1−M_r)²)
//!            + l_r (r Ṁ_r + c (M_r − M²)) / (c r² (1−M_r)³) ]_ret`
//!
//! with `r = x − y(τ)`, `l_r = l·r̂`, `l_M = l·M`, `M_r = M·r̂`, dots the source-time
//! derivatives at fixed `r̂`.
//!
//! **Thickness, compact.** For a chordwise-compact rigid section the thickness surface
//! integral `∂/∂t ∫ ρ_0 v_n / (4π r |1−M_r|) dS` vanishes at leading order (a closed surface
//! displaces no net volume); the FW-H thickness source `∂/∂t [ρ_0 v_n δ(f)]` equals
//! `ρ_0 ∂²χ/∂t²` (`χ` the indicator of the body), and for a body of volume `V` small against
//! the wavelength `χ ≈ V δ(y − y_c(τ))`, so
//!
//! `p_T = ρ_0 V ∂²/∂t² [ 1 / (4π r (1−M_r)) ]_ret`,
//!
//! the moving-monopole form of a displaced volume (the compact limit that underlies the
//! Gutin/Deming thickness result). Both time derivatives are taken analytically with
//! `∂/∂t [·]_ret = [(1−M_r)^{-1} ∂/∂τ ·]` at fixed observer position:
//!
//! `p_T = ρ_0 V / (4π (1−M_r)) [ Ṅ/(r²(1−M_r)³) + 3 N Ṁ_r*/(r²(1−M_r)⁴) + 2 c N M_r/(r³(1−M_r)³) ]`
//!
//! with `N = r Ṁ_r + c (M_r − M²)`, `Ṁ_r* = Ṁ_r + c (M_r² − M²)/r` (the full derivative of
//! `M_r`) and `Ṅ = r M̈_r − 3 c M·Ṁ + c Ṁ_r + c² (M_r² − M²)/r`. This departs from WOPWOP,
//! which integrates the thickness term over the blade surface: the compact form misses
//! chordwise non-compactness, which matters above a few kHz or for transonic tips.
//!
//! **Moving observer.** Both expressions are pointwise in `(x, t)` once the time
//! derivatives have been taken, so the pressure at an observer moving with the hub,
//! `x(t) = x_0 + V t`, is the field evaluated there. Its retarded time solves
//! `|x_0 − s(τ) + V Δ| = c Δ`, `Δ = t − τ`, in closed form ([`comoving_emission_delay_s`]).
//! In the frame moving with the hub the signal is periodic with the rotor: **the returned
//! spectrum has no Doppler frequency shift** (the convective amplification of the field is
//! included); a ground observer's shift `1/(1 − M_r)` is applied by propagation.
//!
//! The time history is computed source-time dominant: each element is sampled at uniform
//! source times over one revolution, each sample's observer time is found in closed form, and
//! the pressures are interpolated (4-point Lagrange) onto a uniform observer-time grid.

use crate::blade_loads::LoadTable;
use crate::blade_motion::{BladeElement, BladeMotion, unit_radius_kinematics};
use nalgebra::Vector3;
use std::f64::consts::{PI, TAU};

/// Loading pressure `p_L` of one compact element, Pa (Formulation 1A loading term).
///
/// `r_vec` from source to observer (m), `mach` `M`, `mach_dot` `Ṁ` (1/s), `force` `l` (N)
/// and `force_dot` `l̇` (N/s) on the fluid.
pub fn loading_pressure_pa(
    r_vec: &Vector3<f64>,
    speed_of_sound_m_s: f64,
    mach: &Vector3<f64>,
    mach_dot: &Vector3<f64>,
    force: &Vector3<f64>,
    force_dot: &Vector3<f64>,
) -> f64 {
    let c = speed_of_sound_m_s;
    let r = r_vec.norm();
    let rh = r_vec / r;
    let mr = mach.dot(&rh);
    let om = 1.0 - mr;
    let mdr = mach_dot.dot(&rh);
    let lr = force.dot(&rh);
    let ldr = force_dot.dot(&rh);
    let lm = force.dot(mach);
    let m2 = mach.norm_squared();
    let near = (lr - lm) / (r * r * om * om);
    let far = ldr / (c * r * om * om);
    let accel = lr * (r * mdr + c * (mr - m2)) / (c * r * r * om * om * om);
    (far + near + accel) / (4.0 * PI)
}

/// Coefficients `(g, h)` with `p_L = g·l + h·l̇` (the loading term rearranged), 1/m².
pub fn loading_coefficients(
    r_vec: &Vector3<f64>,
    speed_of_sound_m_s: f64,
    mach: &Vector3<f64>,
    mach_dot: &Vector3<f64>,
) -> (Vector3<f64>, Vector3<f64>) {
    let c = speed_of_sound_m_s;
    let r = r_vec.norm();
    let rh = r_vec / r;
    let mr = mach.dot(&rh);
    let om = 1.0 - mr;
    let mdr = mach_dot.dot(&rh);
    let m2 = mach.norm_squared();
    let q = 1.0 / (4.0 * PI * r * r * om * om);
    let g = rh * (q * (1.0 + (r * mdr + c * (mr - m2)) / (c * om))) - mach * q;
    let h = rh * (q * r / c);
    (g, h)
}

/// Thickness pressure `p_T` of one compact element of volume `volume_m3`, Pa (compact
/// monopole form of the module documentation). `mach_ddot` is `M̈` (1/s²).
pub fn thickness_pressure_pa(
    r_vec: &Vector3<f64>,
    speed_of_sound_m_s: f64,
    density_kg_m3: f64,
    volume_m3: f64,
    mach: &Vector3<f64>,
    mach_dot: &Vector3<f64>,
    mach_ddot: &Vector3<f64>,
) -> f64 {
    let c = speed_of_sound_m_s;
    let r = r_vec.norm();
    let rh = r_vec / r;
    let mr = mach.dot(&rh);
    let om = 1.0 - mr;
    let mdr = mach_dot.dot(&rh);
    let mddr = mach_ddot.dot(&rh);
    let m2 = mach.norm_squared();
    let mmd = mach.dot(mach_dot);
    let n = r * mdr + c * (mr - m2);
    let dn = r * mddr - 3.0 * c * mmd + c * mdr + c * c * (mr * mr - m2) / r;
    let dmr = mdr + c * (mr * mr - m2) / r;
    let om3 = om * om * om;
    let bracket = dn / (r * r * om3)
        + 3.0 * n * dmr / (r * r * om3 * om)
        + 2.0 * c * n * mr / (r * r * r * om3);
    density_kg_m3 * volume_m3 / (4.0 * PI) * bracket / om
}

/// Emission delay `Δ = t − τ` for an observer moving with the hub: the positive root of
/// `|d + V Δ| = c Δ`, where `d = x_0 − s(τ)` is the observer position minus the source
/// position relative to the hub and `V` the hub velocity, s. `None` when `|V| ≥ c`.
pub fn comoving_emission_delay_s(
    d: &Vector3<f64>,
    hub_velocity_m_s: &Vector3<f64>,
    speed_of_sound_m_s: f64,
) -> Option<f64> {
    let c2 = speed_of_sound_m_s * speed_of_sound_m_s;
    let a = c2 - hub_velocity_m_s.norm_squared();
    if a <= 0.0 {
        return None;
    }
    let dv = d.dot(hub_velocity_m_s);
    let disc = dv * dv + a * d.norm_squared();
    Some((dv + disc.sqrt()) / a)
}

/// Source kinematics of every element of blade 0 at `samples` uniform source times over one
/// revolution (`ψ_k = 2πk/N`), in the medium frame A.
#[derive(Debug, Clone, PartialEq)]
pub struct KinematicsTable {
    /// Samples per revolution.
    pub samples: usize,
    /// Element position relative to the hub `s`, m: `[i][k]`.
    pub position_m: Vec<Vec<Vector3<f64>>>,
    /// Mach vector `M = (V + Ω s')/c`.
    pub mach: Vec<Vec<Vector3<f64>>>,
    /// `Ṁ = Ω² s''/c`, 1/s.
    pub mach_dot: Vec<Vec<Vector3<f64>>>,
    /// `M̈ = Ω³ s'''/c`, 1/s².
    pub mach_ddot: Vec<Vec<Vector3<f64>>>,
}

/// Builds the [`KinematicsTable`] of blade 0 for a hub moving at `hub_velocity_a_m_s`.
pub fn kinematics_table(
    elements: &[BladeElement],
    motion: &BladeMotion,
    rotor_speed_rad_s: f64,
    hub_velocity_a_m_s: &Vector3<f64>,
    speed_of_sound_m_s: f64,
    samples: usize,
) -> KinematicsTable {
    let om = rotor_speed_rad_s;
    let c = speed_of_sound_m_s;
    let mut t = KinematicsTable {
        samples,
        position_m: Vec::with_capacity(elements.len()),
        mach: Vec::with_capacity(elements.len()),
        mach_dot: Vec::with_capacity(elements.len()),
        mach_ddot: Vec::with_capacity(elements.len()),
    };
    let units: Vec<_> = (0..samples)
        .map(|k| unit_radius_kinematics(motion, TAU * k as f64 / samples as f64))
        .collect();
    for e in elements {
        let mut p = Vec::with_capacity(samples);
        let mut m = Vec::with_capacity(samples);
        let mut md = Vec::with_capacity(samples);
        let mut mdd = Vec::with_capacity(samples);
        for unit in &units {
            let q = unit.at_radius(e.radius_m);
            p.push(q.position_m);
            m.push((hub_velocity_a_m_s + q.d1 * om) / c);
            md.push(q.d2 * (om * om / c));
            mdd.push(q.d3 * (om * om * om / c));
        }
        t.position_m.push(p);
        t.mach.push(m);
        t.mach_dot.push(md);
        t.mach_ddot.push(mdd);
    }
    t
}

/// Pressure histories of blade 0 over one revolution at an observer moving with the hub,
/// on the uniform observer-time grid `t_j = t_ref + j T/N` (`T = 2π/Ω`, `t_ref = |x_0|/c`),
/// Pa.
#[derive(Debug, Clone, PartialEq)]
pub struct BladeSignals {
    /// Thickness noise `p_T`.
    pub thickness_pa: Vec<f64>,
    /// Loading noise of the steady-periodic loads `p_L`.
    pub loading_pa: Vec<f64>,
    /// Loading noise of the BVI load increment (zero when no BVI table is given).
    pub bvi_pa: Vec<f64>,
}

/// Everything [`blade_signals`] needs besides the observer.
#[derive(Debug, Clone, Copy)]
pub struct RadiationInputs<'a> {
    /// The elements of one blade.
    pub elements: &'a [BladeElement],
    /// Source kinematics of blade 0.
    pub kinematics: &'a KinematicsTable,
    /// Steady-periodic loads of blade 0 (same sampling).
    pub loads: &'a LoadTable,
    /// BVI load increment of blade 0 (same sampling), if any.
    pub bvi_loads: Option<&'a LoadTable>,
    /// Rotor angular speed `Ω`, rad/s.
    pub rotor_speed_rad_s: f64,
    /// Hub velocity relative to the air, frame A, m/s.
    pub hub_velocity_a_m_s: Vector3<f64>,
    /// Speed of sound, m/s.
    pub speed_of_sound_m_s: f64,
    /// Air density, kg/m³.
    pub density_kg_m3: f64,
}

/// Pressure histories of blade 0 at the observer `x0_a` (frame A, relative to the hub, the
/// observer moving with the hub). `None` if the hub is supersonic or a sample has
/// `1 − M_r ≤ 0.02` (the compact model is not valid near sonic tips).
pub fn blade_signals(inputs: &RadiationInputs, x0_a: &Vector3<f64>) -> Option<BladeSignals> {
    let n = inputs.kinematics.samples;
    let c = inputs.speed_of_sound_m_s;
    let period = TAU / inputs.rotor_speed_rad_s;
    let dt = period / n as f64;
    let t_ref = x0_a.norm() / c;
    let om = inputs.rotor_speed_rad_s;
    let mut out = BladeSignals {
        thickness_pa: vec![0.0; n],
        loading_pa: vec![0.0; n],
        bvi_pa: vec![0.0; n],
    };
    let mut times = vec![0.0; n];
    let mut pt = vec![0.0; n];
    let mut pl = vec![0.0; n];
    let mut pb = vec![0.0; n];
    let v = inputs.hub_velocity_a_m_s;
    for (i, e) in inputs.elements.iter().enumerate() {
        let kin = inputs.kinematics;
        for k in 0..n {
            let d = x0_a - kin.position_m[i][k];
            let delay = comoving_emission_delay_s(&d, &v, c)?;
            let r_vec = d + v * delay;
            let m = &kin.mach[i][k];
            if 1.0 - m.dot(&r_vec) / r_vec.norm() <= 0.02 {
                return None;
            }
            times[k] = k as f64 * dt + delay;
            pt[k] = thickness_pressure_pa(
                &r_vec,
                c,
                inputs.density_kg_m3,
                e.volume_m3,
                m,
                &kin.mach_dot[i][k],
                &kin.mach_ddot[i][k],
            );
            // p_L is linear in (l, l̇): p_L = g·l + h·l̇ with the geometry shared by the steady
            // and the BVI loads (same terms as loading_pressure_pa).
            let (g, hdot) = loading_coefficients(&r_vec, c, m, &kin.mach_dot[i][k]);
            let f = inputs.loads.force_n[i][k];
            let fd = inputs.loads.derivative_n_per_rad(i, k) * om;
            pl[k] = g.dot(&f) + hdot.dot(&fd);
            pb[k] = match inputs.bvi_loads {
                Some(b) => {
                    let f = b.force_n[i][k];
                    let fd = b.derivative_n_per_rad(i, k) * om;
                    g.dot(&f) + hdot.dot(&fd)
                }
                None => 0.0,
            };
        }
        resample_periodic_add(
            &times,
            period,
            t_ref,
            &[&pt, &pl, &pb],
            &mut [&mut out.thickness_pa, &mut out.loading_pa, &mut out.bvi_pa],
        );
    }
    Some(out)
}

/// Adds signals sampled at increasing, periodic times `times[k]` (period `period`) onto the
/// uniform grid `t_ref + j period/N`, by 4-point Lagrange interpolation.
fn resample_periodic_add(
    times: &[f64],
    period: f64,
    t_ref: f64,
    values: &[&[f64]],
    outputs: &mut [&mut Vec<f64>],
) {
    let n = times.len();
    let dt = period / n as f64;
    // Extended node k (any integer): time times[k mod n] + period * floor(k / n).
    let node_t = |k: isize| {
        let q = k.div_euclid(n as isize);
        let r = k.rem_euclid(n as isize) as usize;
        times[r] + period * q as f64
    };
    let t0 = times[0];
    let j_start = ((t0 - t_ref) / dt).ceil() as isize;
    let mut k: isize = 0;
    for m in 0..n as isize {
        let j = j_start + m;
        let target = t_ref + j as f64 * dt;
        while node_t(k + 1) <= target {
            k += 1;
        }
        let ts = [node_t(k - 1), node_t(k), node_t(k + 1), node_t(k + 2)];
        let mut w = [0.0; 4];
        for a in 0..4 {
            let mut l = 1.0;
            for b in 0..4 {
                if a != b {
                    l *= (target - ts[b]) / (ts[a] - ts[b]);
                }
            }
            w[a] = l;
        }
        let idx = [k - 1, k, k + 1, k + 2].map(|q| q.rem_euclid(n as isize) as usize);
        let jj = j.rem_euclid(n as isize) as usize;
        for (vals, out) in values.iter().zip(outputs.iter_mut()) {
            out[jj] += w[0] * vals[idx[0]]
                + w[1] * vals[idx[1]]
                + w[2] * vals[idx[2]]
                + w[3] * vals[idx[3]];
        }
    }
}

/// Observer-independent tables of one blade, laid out for the per-observer loop: the fast
/// formulation of [`blade_signals`] used by the emission computation.
///
/// [`blade_signals`] is the straightforward transcription of the equations above; it is
/// kept as the reference. This evaluates the same expressions, rearranged so that each
/// (element, sample) costs one square root and one division:
///
/// - everything that does not depend on the observer is tabulated once per emission instant
///   in structure-of-arrays form: `s`, `M`, `Ṁ`, `M̈`, `M²`, `M·Ṁ`, the loads `l`, their
///   source-time derivatives `l̇ = Ω dl/dψ` (periodic central differences, as
///   [`LoadTable::derivative_n_per_rad`]) and `l_M = l·M`;
/// - the radiation distance is `r = c Δ` (the retarded-time equation itself) instead of
///   `|d + V Δ|`, and `1/r`, `1/(1 − M_r)` come from the single reciprocal `1/(r (1 − M_r))`;
/// - the loading term is evaluated as `p_L = q [(1 + N/(c (1 − M_r))) l_r − l_M + (r/c) l̇_r]`,
///   `q = 1/(4π r² (1 − M_r)²)`, `N = r Ṁ_r + c (M_r − M²)`: [`loading_coefficients`]
///   dotted with `l` and `l̇`;
/// - the 4-point Lagrange resampling onto the observer-time grid reads padded copies of the
///   periodic arrays (no modular index arithmetic) and uses four divisions per output
///   sample instead of twelve.
///
/// The results equal [`blade_signals`] to rounding (relative differences of order 1e-13;
/// tested in this module and, as band levels, in `emission`).
#[derive(Debug, Clone, PartialEq)]
pub struct CompactRadiator {
    elements: usize,
    samples: usize,
    period_s: f64,
    speed_of_sound_m_s: f64,
    hub_velocity_m_s: [f64; 3],
    /// `c² − |V|²`, m²/s².
    a_m2_s2: f64,
    /// `ρ V_i / 4π` per element, kg.
    thickness_factor_kg: Vec<f64>,
    position_m: [Vec<f64>; 3],
    mach: [Vec<f64>; 3],
    mach_dot: [Vec<f64>; 3],
    mach_ddot: [Vec<f64>; 3],
    mach_squared: Vec<f64>,
    mach_dot_mach: Vec<f64>,
    loads: LoadColumns,
    bvi: Option<LoadColumns>,
}

/// Loads of one blade in structure-of-arrays form, index `i N + k`.
#[derive(Debug, Clone, PartialEq)]
struct LoadColumns {
    force_n: [Vec<f64>; 3],
    /// `l̇ = Ω dl/dψ`, N/s.
    force_dot_n_s: [Vec<f64>; 3],
    /// `l·M`, N.
    force_dot_mach_n: Vec<f64>,
}

fn columns(rows: &[Vec<Vector3<f64>>], component: usize) -> Vec<f64> {
    rows.iter()
        .flat_map(|row| row.iter().map(move |v| v[component]))
        .collect()
}

impl LoadColumns {
    fn new(table: &LoadTable, mach: &[Vec<Vector3<f64>>], om: f64) -> LoadColumns {
        let derivative: Vec<Vec<Vector3<f64>>> = (0..table.force_n.len())
            .map(|i| {
                (0..table.samples)
                    .map(|k| table.derivative_n_per_rad(i, k) * om)
                    .collect()
            })
            .collect();
        let lm = table
            .force_n
            .iter()
            .zip(mach)
            .flat_map(|(f, m)| f.iter().zip(m).map(|(f, m)| f.dot(m)))
            .collect();
        LoadColumns {
            force_n: [0, 1, 2].map(|c| columns(&table.force_n, c)),
            force_dot_n_s: [0, 1, 2].map(|c| columns(&derivative, c)),
            force_dot_mach_n: lm,
        }
    }
}

/// Per-element work arrays of [`CompactRadiator::signals`], padded for the resampling:
/// slot `p` holds sample `p − 1` (slot 0 the last sample one period earlier, slots `N + 1`
/// and `N + 2` the first two one period later).
struct PaddedSamples {
    times_s: Vec<f64>,
    values: [Vec<f64>; 3],
    /// Scratch of the resampling: `(bracket start slot, target time)` per output.
    brackets: Vec<(usize, f64)>,
}

impl CompactRadiator {
    /// Tabulates `inputs` (element count and sampling of the kinematics table; the load
    /// tables must have the same shape). `None` if the shapes differ or there are fewer
    /// than four samples.
    pub fn new(inputs: &RadiationInputs) -> Option<CompactRadiator> {
        let kin = inputs.kinematics;
        let n = kin.samples;
        let e = inputs.elements.len();
        let shape_ok = |t: &LoadTable| {
            t.samples == n && t.force_n.len() == e && t.force_n.iter().all(|r| r.len() == n)
        };
        if n < 4
            || kin.position_m.len() != e
            || kin.position_m.iter().any(|r| r.len() != n)
            || !shape_ok(inputs.loads)
            || !inputs.bvi_loads.is_none_or(shape_ok)
        {
            return None;
        }
        let c = inputs.speed_of_sound_m_s;
        let v = inputs.hub_velocity_a_m_s;
        let om = inputs.rotor_speed_rad_s;
        let pairs = |f: fn(&Vector3<f64>, &Vector3<f64>) -> f64,
                     a: &[Vec<Vector3<f64>>],
                     b: &[Vec<Vector3<f64>>]| {
            a.iter()
                .zip(b)
                .flat_map(|(x, y)| x.iter().zip(y).map(move |(p, q)| f(p, q)))
                .collect::<Vec<f64>>()
        };
        Some(CompactRadiator {
            elements: e,
            samples: n,
            period_s: TAU / om,
            speed_of_sound_m_s: c,
            hub_velocity_m_s: [v.x, v.y, v.z],
            a_m2_s2: c * c - v.norm_squared(),
            thickness_factor_kg: inputs
                .elements
                .iter()
                .map(|el| inputs.density_kg_m3 * el.volume_m3 / (4.0 * PI))
                .collect(),
            position_m: [0, 1, 2].map(|i| columns(&kin.position_m, i)),
            mach: [0, 1, 2].map(|i| columns(&kin.mach, i)),
            mach_dot: [0, 1, 2].map(|i| columns(&kin.mach_dot, i)),
            mach_ddot: [0, 1, 2].map(|i| columns(&kin.mach_ddot, i)),
            mach_squared: pairs(|a, b| a.dot(b), &kin.mach, &kin.mach),
            mach_dot_mach: pairs(|a, b| a.dot(b), &kin.mach, &kin.mach_dot),
            loads: LoadColumns::new(inputs.loads, &kin.mach, om),
            bvi: inputs.bvi_loads.map(|b| LoadColumns::new(b, &kin.mach, om)),
        })
    }

    /// As [`CompactRadiator::new`], with the BVI load increment added to the steady loads
    /// (the loading term is linear in `l` and `l̇`): for [`CompactRadiator::total_pa`], which
    /// then evaluates one loading term per sample instead of two. Its
    /// [`CompactRadiator::signals`] carries the BVI part inside `loading_pa`.
    pub fn new_summed(inputs: &RadiationInputs) -> Option<CompactRadiator> {
        let mut r = CompactRadiator::new(inputs)?;
        if let Some(b) = r.bvi.take() {
            let add = |to: &mut Vec<f64>, from: &Vec<f64>| {
                to.iter_mut().zip(from).for_each(|(x, y)| *x += y)
            };
            for c in 0..3 {
                add(&mut r.loads.force_n[c], &b.force_n[c]);
                add(&mut r.loads.force_dot_n_s[c], &b.force_dot_n_s[c]);
            }
            add(&mut r.loads.force_dot_mach_n, &b.force_dot_mach_n);
        }
        Some(r)
    }

    /// Samples per revolution.
    pub fn samples(&self) -> usize {
        self.samples
    }

    /// The same as [`blade_signals`] with the inputs this was built from: the pressure
    /// histories of blade 0 at the observer `x0_a` moving with the hub. `None` if the hub
    /// is supersonic or a sample has `1 − M_r ≤ 0.02`.
    pub fn signals(&self, x0_a: &Vector3<f64>) -> Option<BladeSignals> {
        let n = self.samples;
        let mut out = BladeSignals {
            thickness_pa: vec![0.0; n],
            loading_pa: vec![0.0; n],
            bvi_pa: vec![0.0; n],
        };
        let BladeSignals {
            thickness_pa,
            loading_pa,
            bvi_pa,
        } = &mut out;
        let ok = match &self.bvi {
            Some(b) => self.radiate::<true, false, 3>(x0_a, b, [thickness_pa, loading_pa, bvi_pa]),
            None => self.radiate::<false, false, 2>(x0_a, &self.loads, [thickness_pa, loading_pa]),
        };
        ok.then_some(out)
    }

    /// The sum `p_T + p_L (+ p_BVI)` of [`CompactRadiator::signals`], Pa, computed as one
    /// signal (one resampling per element instead of three; equal to the sum of the three
    /// to rounding, the resampling being linear).
    pub fn total_pa(&self, x0_a: &Vector3<f64>) -> Option<Vec<f64>> {
        let mut total = vec![0.0; self.samples];
        let ok = match &self.bvi {
            Some(b) => self.radiate::<true, true, 1>(x0_a, b, [&mut total]),
            None => self.radiate::<false, true, 1>(x0_a, &self.loads, [&mut total]),
        };
        ok.then_some(total)
    }

    /// Runs [`CompactRadiator::element_pass`] and the resampling for every element into
    /// `outs`; false if the hub is supersonic or a sample near sonic.
    fn radiate<const BVI: bool, const SUM: bool, const S: usize>(
        &self,
        x0_a: &Vector3<f64>,
        bvi: &LoadColumns,
        mut outs: [&mut [f64]; S],
    ) -> bool {
        let n = self.samples;
        if self.a_m2_s2 <= 0.0 {
            return false;
        }
        let t_ref = x0_a.norm() / self.speed_of_sound_m_s;
        let mut work = PaddedSamples {
            times_s: vec![0.0; n + 3],
            values: [vec![0.0; n + 3], vec![0.0; n + 3], vec![0.0; n + 3]],
            brackets: Vec::with_capacity(n),
        };
        for i in 0..self.elements {
            if self.element_pass::<BVI, SUM>(i, x0_a, bvi, &mut work) {
                return false;
            }
            work.pad(n, self.period_s, S);
            work.resample_add(n, self.period_s, t_ref, outs.each_mut().map(|o| &mut **o));
        }
        true
    }

    /// Observer times and pressures of element `i` into slots `1..=N` of `work`
    /// (thickness, loading and, with `BVI`, the loading of `bvi`; with `SUM` their sum
    /// alone, in the first slot). Returns whether a sample is near sonic (`1 − M_r ≤ 0.02`).
    fn element_pass<const BVI: bool, const SUM: bool>(
        &self,
        i: usize,
        x0_a: &Vector3<f64>,
        bvi: &LoadColumns,
        work: &mut PaddedSamples,
    ) -> bool {
        let n = self.samples;
        let a = self.a_m2_s2;
        let inv_a = 1.0 / a;
        let c = self.speed_of_sound_m_s;
        let inv_c = 1.0 / c;
        let inv_4pi = 1.0 / (4.0 * PI);
        let dt = self.period_s / n as f64;
        let [vx, vy, vz] = self.hub_velocity_m_s;
        let (ox, oy, oz) = (x0_a.x, x0_a.y, x0_a.z);
        let tf = self.thickness_factor_kg[i];
        let span = i * n..(i + 1) * n;
        let [px, py, pz] = self.position_m.each_ref().map(|v| &v[span.clone()]);
        let [mx, my, mz] = self.mach.each_ref().map(|v| &v[span.clone()]);
        let [mdx, mdy, mdz] = self.mach_dot.each_ref().map(|v| &v[span.clone()]);
        let [mddx, mddy, mddz] = self.mach_ddot.each_ref().map(|v| &v[span.clone()]);
        let m2s = &self.mach_squared[span.clone()];
        let mmds = &self.mach_dot_mach[span.clone()];
        let [fx, fy, fz] = self.loads.force_n.each_ref().map(|v| &v[span.clone()]);
        let [gx, gy, gz] = self
            .loads
            .force_dot_n_s
            .each_ref()
            .map(|v| &v[span.clone()]);
        let lm = &self.loads.force_dot_mach_n[span.clone()];
        let [bx, by, bz] = bvi.force_n.each_ref().map(|v| &v[span.clone()]);
        let [hx, hy, hz] = bvi.force_dot_n_s.each_ref().map(|v| &v[span.clone()]);
        let blm = &bvi.force_dot_mach_n[span];
        let PaddedSamples {
            times_s, values, ..
        } = work;
        let [vp, vl, vb] = values;
        let (vt, vp, vl, vb) = (
            &mut times_s[1..=n],
            &mut vp[1..=n],
            &mut vl[1..=n],
            &mut vb[1..=n],
        );
        let mut near_sonic = false;
        for k in 0..n {
            let (dx, dy, dz) = (ox - px[k], oy - py[k], oz - pz[k]);
            let dv = dx * vx + dy * vy + dz * vz;
            let dd = dx * dx + dy * dy + dz * dz;
            // Retarded time (comoving_emission_delay_s) and r = |d + V Δ| = c Δ.
            let delay = (dv + (dv * dv + a * dd).sqrt()) * inv_a;
            let (rx, ry, rz) = (dx + vx * delay, dy + vy * delay, dz + vz * delay);
            let r = c * delay;
            let rm = rx * mx[k] + ry * my[k] + rz * mz[k];
            let om_r = r - rm; // r (1 − M_r)
            near_sonic |= om_r <= 0.02 * r;
            let inv = 1.0 / (r * om_r);
            let ir = om_r * inv; // 1/r
            let iom = r * r * inv; // 1/(1 − M_r)
            let mr = rm * ir;
            let mdr = (rx * mdx[k] + ry * mdy[k] + rz * mdz[k]) * ir;
            let mddr = (rx * mddx[k] + ry * mddy[k] + rz * mddz[k]) * ir;
            let m2 = m2s[k];
            // Thickness (thickness_pressure_pa).
            let nn = r * mdr + c * (mr - m2);
            let excess = c * (mr * mr - m2) * ir;
            let dn = r * mddr - 3.0 * c * mmds[k] + c * mdr + c * excess;
            let dmr = mdr + excess;
            let bracket = dn + 3.0 * nn * dmr * iom + 2.0 * c * nn * mr * ir;
            let ir2 = ir * ir;
            let iom2 = iom * iom;
            vt[k] = k as f64 * dt + delay;
            let pt = tf * bracket * ir2 * iom2 * iom2;
            // Loading (loading_coefficients · (l, l̇)).
            let q = ir2 * iom2 * inv_4pi;
            let radial = 1.0 + nn * iom * inv_c;
            let along = r * inv_c;
            let lr = (rx * fx[k] + ry * fy[k] + rz * fz[k]) * ir;
            let ldr = (rx * gx[k] + ry * gy[k] + rz * gz[k]) * ir;
            let pl = q * (radial * lr - lm[k] + along * ldr);
            let pb = if BVI {
                let br = (rx * bx[k] + ry * by[k] + rz * bz[k]) * ir;
                let bdr = (rx * hx[k] + ry * hy[k] + rz * hz[k]) * ir;
                q * (radial * br - blm[k] + along * bdr)
            } else {
                0.0
            };
            if SUM {
                vp[k] = pt + pl + pb;
            } else {
                vp[k] = pt;
                vl[k] = pl;
                if BVI {
                    vb[k] = pb;
                }
            }
        }
        near_sonic
    }
}

impl PaddedSamples {
    /// Fills the padding slots from the periodic samples in slots `1..=N`.
    fn pad(&mut self, n: usize, period: f64, signals: usize) {
        let t = &mut self.times_s;
        t[0] = t[n] - period;
        t[n + 1] = t[1] + period;
        t[n + 2] = t[2] + period;
        for v in self.values.iter_mut().take(signals) {
            v[0] = v[n];
            v[n + 1] = v[1];
            v[n + 2] = v[2];
        }
    }

    /// Adds the first `S` padded signals onto the uniform grid `t_ref + j period/N` of
    /// `outs` by 4-point Lagrange interpolation: the same as `resample_periodic_add` (node `k`
    /// of the extended sequence is slot `k + 1`; one period of targets starting at the first
    /// one not before sample 0 only needs nodes `−1..=N + 1`).
    fn resample_add<const S: usize>(
        &mut self,
        n: usize,
        period: f64,
        t_ref: f64,
        mut outs: [&mut [f64]; S],
    ) {
        let dt = period / n as f64;
        let ts = &self.times_s;
        let t0 = ts[1];
        let j_start = ((t0 - t_ref) / dt).ceil() as isize;
        let mut jj = j_start.rem_euclid(n as isize) as usize;
        // Slot of node k is k + 1; the bracket is nodes k-1..=k+2, slots k..=k+3. The
        // bracket search (branchy, a loop-carried index) runs first on its own, so that the
        // arithmetic below has no dependency between outputs.
        let mut brackets = std::mem::take(&mut self.brackets);
        brackets.clear();
        let mut k = 0usize;
        for m in 0..n as isize {
            let target = t_ref + (j_start + m) as f64 * dt;
            while k + 1 < n && ts[k + 2] <= target {
                k += 1;
            }
            brackets.push((k, target));
        }
        for &(k, target) in &brackets {
            let (a0, a1, a2, a3) = (ts[k], ts[k + 1], ts[k + 2], ts[k + 3]);
            let (d0, d1, d2, d3) = (target - a0, target - a1, target - a2, target - a3);
            // Lagrange denominators D_a = Π_{b≠a} (t_a − t_b), inverted with one division.
            let (e01, e02, e03) = (a0 - a1, a0 - a2, a0 - a3);
            let (e12, e13, e23) = (a1 - a2, a1 - a3, a2 - a3);
            let dd0 = e01 * e02 * e03;
            let dd1 = -e01 * e12 * e13;
            let dd2 = e02 * e12 * e23;
            let dd3 = -e03 * e13 * e23;
            let (p01, p23) = (dd0 * dd1, dd2 * dd3);
            let inv = 1.0 / (p01 * p23);
            let w0 = d1 * d2 * d3 * (dd1 * p23 * inv);
            let w1 = d0 * d2 * d3 * (dd0 * p23 * inv);
            let w2 = d0 * d1 * d3 * (dd3 * p01 * inv);
            let w3 = d0 * d1 * d2 * (dd2 * p01 * inv);
            for (o, v) in outs.iter_mut().zip(&self.values) {
                o[jj] += w0 * v[k] + w1 * v[k + 1] + w2 * v[k + 2] + w3 * v[k + 3];
            }
            jj += 1;
            if jj == n {
                jj = 0;
            }
        }
        self.brackets = brackets;
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blade_loads::{LoadInputs, steady_load_table};
    use crate::blade_motion::blade_elements;

    /// A 12-station blade in forward flight with coning and flapping, its steady loads and
    /// an impulsive BVI-like load (a 3° wide pulse on the advancing side).
    fn forward_flight_blade(
        tip_mach: f64,
        flight_m_s: f64,
    ) -> (
        Vec<BladeElement>,
        KinematicsTable,
        LoadTable,
        LoadTable,
        f64,
        Vector3<f64>,
    ) {
        let (c, radius, n) = (340.0, 5.1, 1024);
        let om = tip_mach * c / radius;
        let el = blade_elements(radius, 0.2, 0.3, 0.12, 0.08, 12);
        let motion = BladeMotion {
            coning_rad: 0.05,
            beta_1c_rad: 0.02,
            beta_1s_rad: -0.01,
        };
        let v = Vector3::new(-flight_m_s, 0.0, 3.0);
        let kin = kinematics_table(&el, &motion, om, &v, c, n);
        let loads = steady_load_table(
            &LoadInputs {
                rotor_speed_rad_s: om,
                radius_m: radius,
                blades: 4,
                thrust_n: 26000.0,
                induced_inflow_ratio: 0.01,
                hub_velocity_a_m_s: v,
                density_kg_m3: 1.2,
                profile_drag_coefficient: 0.01,
            },
            &el,
            &motion,
            n,
        );
        let mut bvi = LoadTable::zeros(el.len(), n);
        for (i, row) in bvi.force_n.iter_mut().enumerate() {
            for (k, f) in row.iter_mut().enumerate() {
                let psi = TAU * k as f64 / n as f64;
                let x = (psi - 1.2 - 0.05 * i as f64) / 3f64.to_radians();
                *f = Vector3::new(0.0, 0.1, -1.0) * (300.0 * (-x * x).exp());
            }
        }
        (el, kin, loads, bvi, om, v)
    }

    fn max_abs(x: &[f64]) -> f64 {
        x.iter().fold(0.0, |m, v| m.max(v.abs()))
    }

    #[test]
    fn compact_radiator_equals_the_reference_formulation() {
        let (el, kin, loads, bvi, om, v) = forward_flight_blade(0.62, 70.0);
        for with_bvi in [true, false] {
            let inputs = RadiationInputs {
                elements: &el,
                kinematics: &kin,
                loads: &loads,
                bvi_loads: with_bvi.then_some(&bvi),
                rotor_speed_rad_s: om,
                hub_velocity_a_m_s: v,
                speed_of_sound_m_s: 340.0,
                density_kg_m3: 1.2,
            };
            let fast = CompactRadiator::new(&inputs).unwrap();
            // Below, ahead-below, in plane to the advancing side, behind-above; near and far.
            let dirs = [
                Vector3::new(0.0, 0.0, -1.0),
                Vector3::new(-0.8, 0.1, -0.6),
                Vector3::new(0.05, 1.0, -0.02),
                Vector3::new(0.7, -0.3, 0.6),
            ];
            for d in dirs {
                for r in [12.0, 51.0, 500.0] {
                    let x0 = d.normalize() * r;
                    let reference = blade_signals(&inputs, &x0).unwrap();
                    let got = fast.signals(&x0).unwrap();
                    for (a, b) in [
                        (&got.thickness_pa, &reference.thickness_pa),
                        (&got.loading_pa, &reference.loading_pa),
                        (&got.bvi_pa, &reference.bvi_pa),
                    ] {
                        let scale = max_abs(b);
                        let diff: Vec<f64> = a.iter().zip(b).map(|(x, y)| x - y).collect();
                        assert!(
                            max_abs(&diff) <= 1e-10 * scale,
                            "{d:?} at {r} m: {} vs {scale}",
                            max_abs(&diff)
                        );
                    }
                    assert!(max_abs(&got.loading_pa) > 0.0 && max_abs(&got.thickness_pa) > 0.0);
                    assert_eq!(with_bvi, max_abs(&got.bvi_pa) > 0.0);
                }
            }
        }
    }

    #[test]
    fn compact_radiator_refuses_near_sonic_samples_like_the_reference() {
        // Tip Mach 0.75 plus 90 m/s: the advancing tip approaches Mach 1 towards an observer
        // ahead in the rotor plane.
        let (el, kin, loads, _, om, v) = forward_flight_blade(0.75, 90.0);
        let inputs = RadiationInputs {
            elements: &el,
            kinematics: &kin,
            loads: &loads,
            bvi_loads: None,
            rotor_speed_rad_s: om,
            hub_velocity_a_m_s: v,
            speed_of_sound_m_s: 340.0,
            density_kg_m3: 1.2,
        };
        let fast = CompactRadiator::new(&inputs).unwrap();
        let ahead = Vector3::new(-100.0, 0.0, 0.0);
        assert!(blade_signals(&inputs, &ahead).is_none());
        assert!(fast.signals(&ahead).is_none());
        let below = Vector3::new(0.0, 0.0, -100.0);
        assert!(blade_signals(&inputs, &below).is_some() && fast.signals(&below).is_some());
    }

    /// Source on a circle of radius a at angular speed w, plus translation u: position,
    /// velocity, acceleration, jerk at time τ.
    fn circle(tau: f64, a: f64, w: f64, u: &Vector3<f64>) -> [Vector3<f64>; 4] {
        let (s, c) = (w * tau).sin_cos();
        [
            Vector3::new(a * c, a * s, 0.0) + u * tau,
            Vector3::new(-a * w * s, a * w * c, 0.0) + u,
            Vector3::new(-a * w * w * c, -a * w * w * s, 0.0),
            Vector3::new(a * w * w * w * s, -a * w * w * w * c, 0.0),
        ]
    }

    /// Retarded time for a fixed observer by bisection.
    fn retarded(x: &Vector3<f64>, t: f64, c: f64, a: f64, w: f64, u: &Vector3<f64>) -> f64 {
        let (mut lo, mut hi) = (t - 1.0, t);
        for _ in 0..200 {
            let mid = 0.5 * (lo + hi);
            let y = circle(mid, a, w, u)[0];
            if c * (t - mid) - (x - y).norm() > 0.0 {
                lo = mid;
            } else {
                hi = mid;
            }
        }
        0.5 * (lo + hi)
    }

    /// Φ(x, t) = 1 / (4π r (1 − M_r)) at the retarded time.
    fn phi(x: &Vector3<f64>, t: f64, c: f64, a: f64, w: f64, u: &Vector3<f64>) -> f64 {
        let tau = retarded(x, t, c, a, w, u);
        let [y, v, _, _] = circle(tau, a, w, u);
        let r = x - y;
        let mr = v.dot(&r) / (r.norm() * c);
        1.0 / (4.0 * PI * r.norm() * (1.0 - mr))
    }

    #[test]
    fn thickness_equals_second_time_derivative_of_the_moving_monopole() {
        // p_T = ρ V ∂²Φ/∂t² at a fixed point, checked by finite differences in t.
        let (c, a, w) = (340.0, 4.0, 40.0);
        let u = Vector3::new(-50.0, 0.0, 10.0);
        let x = Vector3::new(30.0, -12.0, -20.0);
        let t = 0.123;
        let h = 2e-5;
        let d2 = (phi(&x, t + h, c, a, w, &u) - 2.0 * phi(&x, t, c, a, w, &u)
            + phi(&x, t - h, c, a, w, &u))
            / (h * h);
        let tau = retarded(&x, t, c, a, w, &u);
        let [y, v, acc, jerk] = circle(tau, a, w, &u);
        let p = thickness_pressure_pa(&(x - y), c, 1.2, 1e-3, &(v / c), &(acc / c), &(jerk / c));
        let expected = 1.2 * 1e-3 * d2;
        assert!(
            (p - expected).abs() < 1e-4 * expected.abs(),
            "{p} vs {expected}"
        );
    }

    #[test]
    fn loading_equals_minus_divergence_of_the_moving_dipole() {
        // p_L = −∂/∂x_i [F_i Φ] at fixed t, for a constant force, by central differences.
        let (c, a, w) = (340.0, 4.0, 40.0);
        let u = Vector3::new(-50.0, 0.0, 10.0);
        let x = Vector3::new(30.0, -12.0, -20.0);
        let f = Vector3::new(100.0, -30.0, -2000.0);
        let t = 0.123;
        let h = 1e-4;
        let mut div = 0.0;
        for i in 0..3 {
            let mut e = Vector3::zeros();
            e[i] = h;
            div +=
                f[i] * (phi(&(x + e), t, c, a, w, &u) - phi(&(x - e), t, c, a, w, &u)) / (2.0 * h);
        }
        let tau = retarded(&x, t, c, a, w, &u);
        let [y, v, acc, _] = circle(tau, a, w, &u);
        let p = loading_pressure_pa(&(x - y), c, &(v / c), &(acc / c), &f, &Vector3::zeros());
        assert!((p + div).abs() < 1e-5 * div.abs(), "{p} vs {}", -div);
    }

    #[test]
    fn coefficient_form_equals_the_loading_term() {
        let r = Vector3::new(30.0, -12.0, -20.0);
        let m = Vector3::new(0.3, 0.5, -0.05);
        let md = Vector3::new(-20.0, 12.0, 1.0);
        let f = Vector3::new(100.0, -30.0, -2000.0);
        let fd = Vector3::new(5e3, -1e4, 3e4);
        let (g, h) = loading_coefficients(&r, 340.0, &m, &md);
        let direct = loading_pressure_pa(&r, 340.0, &m, &md, &f, &fd);
        assert!((g.dot(&f) + h.dot(&fd) - direct).abs() < 1e-12 * direct.abs().max(1.0));
    }

    #[test]
    fn comoving_delay_solves_the_retarded_equation() {
        let d = Vector3::new(10.0, 5.0, -100.0);
        let v = Vector3::new(-60.0, 0.0, 5.0);
        let dl = comoving_emission_delay_s(&d, &v, 340.0).unwrap();
        assert!(((d + v * dl).norm() - 340.0 * dl).abs() < 1e-9);
        assert!(comoving_emission_delay_s(&d, &Vector3::new(400.0, 0.0, 0.0), 340.0).is_none());
    }
}
