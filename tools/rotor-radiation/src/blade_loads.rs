//! Blade-element loads from the operating state: thrust distributed along the span with the
//! first-harmonic azimuthal variation of a trimmed rotor, and the in-plane forces of the
//! inflow angle and the profile drag.
//!
//! **Lift.** The bound circulation is taken uniform along the span, `Γ(ψ)`, so that the lift
//! per span is `L' = ρ U_T Γ(ψ)` (Kutta-Joukowski). In hover this is the linear
//! ("triangular") lift distribution `dT/dr ∝ r` of an ideally twisted blade in uniform inflow
//! (Leishman 2006, Ch. 3, ideal twist), whose tip-vortex strength is Greenwood et al. Eq. (16),
//! `Γ_0 = 2π C_T Ω R² / N_b`. In forward flight `U_T = Ω r + V cos α sin ψ` grows on the
//! advancing side; a trimmed, freely flapping rotor carries no first-harmonic hub moment in
//! its tip-path plane (Coffen & George 1990, Appendix B: the moment balance that sets the
//! cyclic), so `Γ(ψ)` is chosen to keep the flap moment `Σ r L' Δr` constant around the
//! azimuth: `Γ(ψ) = K / Σ_i r_i U_T,i(ψ) Δr_i`. Thrust per blade then varies as
//! `(1 + 2μ sin ψ)/(1 + 1.5μ sin ψ)` (no root cut-out): the first-harmonic variation comes
//! from the advance ratio. `K` is set so that the revolution-mean force along the TPP normal
//! of all blades equals the rotor thrust.
//!
//! **Direction.** The relative wind at the element is `w = −v − λ_i Ω R k` (element velocity
//! `v` in the medium, induced inflow `λ_i` uniform over the disk, the free-stream part being in
//! `v`). Lift is normal to `w` and to the span, drag along `w`, with
//! `D' = ½ ρ |w_⊥|² c C_d0` (`w_⊥`: `w` without its spanwise part). The force on the fluid is
//! minus the force on the blade. This departs from a full blade-element trim: the inflow is
//! uniform, stall and compressibility are ignored, and the collective and cyclic pitch are not
//! solved for (the circulation is prescribed instead).

use crate::blade_motion::{BladeElement, BladeMotion, unit_radius_kinematics};
use nalgebra::Vector3;
use std::f64::consts::TAU;

/// Forces on the fluid of every element of one blade over one revolution, on a uniform
/// azimuth grid `ψ_k = 2πk/N`, in frame A.
#[derive(Debug, Clone, PartialEq)]
pub struct LoadTable {
    /// Number of azimuth samples `N`.
    pub samples: usize,
    /// `force_n[i][k]`: force exerted on the fluid by element `i` at `ψ_k`, N.
    pub force_n: Vec<Vec<Vector3<f64>>>,
}

impl LoadTable {
    /// A table of zero forces.
    pub fn zeros(elements: usize, samples: usize) -> LoadTable {
        LoadTable {
            samples,
            force_n: vec![vec![Vector3::zeros(); samples]; elements],
        }
    }

    /// `dF/dψ` of element `i` at sample `k` by periodic central differences, N/rad.
    pub fn derivative_n_per_rad(&self, i: usize, k: usize) -> Vector3<f64> {
        let n = self.samples;
        let f = &self.force_n[i];
        (f[(k + 1) % n] - f[(k + n - 1) % n]) * (n as f64 / (2.0 * TAU))
    }

    /// Revolution-mean force of one blade along `axis`, N.
    pub fn mean_force_along(&self, axis: &Vector3<f64>) -> f64 {
        let total: f64 = self
            .force_n
            .iter()
            .map(|row| row.iter().map(|f| f.dot(axis)).sum::<f64>())
            .sum();
        total / self.samples as f64
    }
}

/// Everything the loads depend on for one rotor at one instant.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct LoadInputs {
    /// Rotor angular speed `Ω`, rad/s.
    pub rotor_speed_rad_s: f64,
    /// Rotor radius `R`, m.
    pub radius_m: f64,
    /// Number of blades.
    pub blades: u32,
    /// Rotor thrust along `+z_A`, N.
    pub thrust_n: f64,
    /// Induced inflow ratio `λ_i` (uniform, down positive).
    pub induced_inflow_ratio: f64,
    /// Hub velocity relative to the air, frame A, m/s.
    pub hub_velocity_a_m_s: Vector3<f64>,
    /// Air density, kg/m³.
    pub density_kg_m3: f64,
    /// Profile drag coefficient `C_d0`.
    pub profile_drag_coefficient: f64,
}

/// Relative wind `w = −v − λ_i Ω R k` at an element, m/s.
fn relative_wind(inputs: &LoadInputs, d1: &Vector3<f64>) -> Vector3<f64> {
    let v = inputs.hub_velocity_a_m_s + d1 * inputs.rotor_speed_rad_s;
    -v - Vector3::z() * (inputs.induced_inflow_ratio * inputs.rotor_speed_rad_s * inputs.radius_m)
}

/// The steady-periodic blade loads of the module documentation, on `samples` azimuths.
pub fn steady_load_table(
    inputs: &LoadInputs,
    elements: &[BladeElement],
    motion: &BladeMotion,
    samples: usize,
) -> LoadTable {
    let rho = inputs.density_kg_m3;
    let mut table = LoadTable::zeros(elements.len(), samples);
    let mut lift_unit_force = vec![vec![Vector3::zeros(); samples]; elements.len()];
    // Mean of Σ r U_T Δr over the revolution, to bound the circulation where it would blow
    // up (μ above about 0.6 only).
    let mut moment_arm = vec![0.0; samples];
    let mut psi_data = Vec::with_capacity(samples);
    for (k, arm) in moment_arm.iter_mut().enumerate() {
        let psi = TAU * k as f64 / samples as f64;
        let unit = unit_radius_kinematics(motion, psi);
        let kin: Vec<_> = elements
            .iter()
            .map(|e| unit.at_radius(e.radius_m))
            .collect();
        *arm = elements
            .iter()
            .zip(&kin)
            .map(|(e, q)| {
                let w = relative_wind(inputs, &q.d1);
                e.radius_m * (-w.dot(&q.tangent_unit)) * e.span_m
            })
            .sum();
        psi_data.push(kin);
    }
    let mean_arm = moment_arm.iter().sum::<f64>() / samples as f64;
    for k in 0..samples {
        let gamma_shape = 1.0 / moment_arm[k].max(0.2 * mean_arm);
        for (i, e) in elements.iter().enumerate() {
            let q = &psi_data[k][i];
            let w = relative_wind(inputs, &q.d1);
            let w_perp = w - q.span_unit * w.dot(&q.span_unit);
            let speed = w_perp.norm().max(1e-9);
            let u_t = -w.dot(&q.tangent_unit);
            // Lift normal to the relative wind and the span, pointing to +normal for U_T > 0.
            let mut lift_dir = q.span_unit.cross(&w_perp) / speed;
            if lift_dir.dot(&q.normal_unit) < 0.0 {
                lift_dir = -lift_dir;
            }
            // L' = ρ U_T Γ: force on the blade per unit K.
            lift_unit_force[i][k] = lift_dir * (rho * u_t * gamma_shape * e.span_m);
            let drag = 0.5 * rho * speed * speed * e.chord_m * inputs.profile_drag_coefficient;
            // Force on the fluid from drag: the blade pushes the air against the wind.
            table.force_n[i][k] = -(w_perp / speed) * (drag * e.span_m);
        }
    }
    // K from the thrust: revolution-mean blade force on the fluid along -z sums to T.
    let z = Vector3::z();
    let lift_mean: f64 = lift_unit_force
        .iter()
        .map(|row| row.iter().map(|f| f.dot(&z)).sum::<f64>())
        .sum::<f64>()
        / samples as f64;
    let drag_mean = table.mean_force_along(&z); // force on fluid
    let blades = inputs.blades as f64;
    let k_gamma = if lift_mean.abs() > 0.0 {
        (inputs.thrust_n / blades + drag_mean) / lift_mean
    } else {
        0.0
    };
    for (row, lift_row) in table.force_n.iter_mut().zip(&lift_unit_force) {
        for (f, l) in row.iter_mut().zip(lift_row) {
            *f -= l * k_gamma;
        }
    }
    table
}

/// Rotor torque `Q = N_b Σ r F·t` (mean over a revolution), N m, from a load table: the
/// moment about the shaft of the in-plane forces on the fluid.
pub fn rotor_torque_n_m(
    table: &LoadTable,
    elements: &[BladeElement],
    motion: &BladeMotion,
    blades: u32,
) -> f64 {
    let n = table.samples;
    let mut q = 0.0;
    let units: Vec<_> = (0..n)
        .map(|k| unit_radius_kinematics(motion, TAU * k as f64 / n as f64))
        .collect();
    for (i, e) in elements.iter().enumerate() {
        for (k, unit) in units.iter().enumerate() {
            let kin = unit.at_radius(e.radius_m);
            let arm = kin.position_m.x.hypot(kin.position_m.y);
            q += arm * table.force_n[i][k].dot(&kin.tangent_unit);
        }
    }
    q * blades as f64 / n as f64
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::blade_motion::blade_elements;

    fn inputs(mu: f64) -> LoadInputs {
        LoadInputs {
            rotor_speed_rad_s: 40.0,
            radius_m: 5.0,
            blades: 4,
            thrust_n: 25000.0,
            induced_inflow_ratio: 0.0,
            hub_velocity_a_m_s: Vector3::new(-mu * 200.0, 0.0, 0.0),
            density_kg_m3: 1.2,
            profile_drag_coefficient: 0.0,
        }
    }

    #[test]
    fn thrust_and_zero_hub_moment() {
        let el = blade_elements(5.0, 0.0, 0.3, 0.1, 0.1, 40);
        let m = BladeMotion::default();
        let t = steady_load_table(&inputs(0.3), &el, &m, 256);
        // Mean thrust: force on the fluid is -T along z.
        assert!((t.mean_force_along(&Vector3::z()) * 4.0 + 25000.0).abs() < 1e-6);
        // Flap moment Σ r F_z is the same at every azimuth.
        let moments: Vec<f64> = (0..256)
            .map(|k| (0..40).map(|i| el[i].radius_m * t.force_n[i][k].z).sum())
            .collect();
        let mean = moments.iter().sum::<f64>() / 256.0;
        assert!(moments.iter().all(|m| (m - mean).abs() < 1e-9 * mean.abs()));
        // Blade thrust ∝ (1 + 2μ sin ψ)/(1 + 1.5μ sin ψ) for a blade from the hub.
        let thrust = |k: usize| -(0..40).map(|i| t.force_n[i][k].z).sum::<f64>();
        let (t90, t270) = (thrust(64), thrust(192));
        let ratio = (1.6 / 1.45) / (0.4 / 0.55);
        assert!((t90 / t270 - ratio).abs() < 2e-3 * ratio, "{}", t90 / t270);
    }
}
