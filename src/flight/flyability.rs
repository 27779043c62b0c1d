//! Flyability and comfort checks of the seed tool ("Flyability and comfort", Fig. 9): every
//! violation with its time, position, values and limits.
//!
//! - **Vortex-ring state**: the air-relative velocity projected on the helicopter floor
//!   plane H1-H2 is below `vrs_horizontal_speed_m_s` (9.5 m/s for the EC135) while its
//!   component along H3 (downwards) exceeds `vrs_descent_speed_m_s` (4 m/s). The limits
//!   come from the helicopter file. The seed expresses the criterion in H "so that it
//!   applies to quasi-steady manoeuvres"; so does this check.
//! - **Autorotation**: the main-rotor power required is not positive
//!   ([`crate::flight::power::Power::total_w`]; the seed uses the engine torque of main and
//!   tail rotor, which this model does not have).
//! - **Climb angle** below -15° (pilot visibility): the ground flight-path angle.
//! - **Load factor** outside 0.7 g .. 1.3 g (comfort): `|a + g e_z| / g`.
//! - **Blade loading** `C_T / σ` above [`MAX_BLADE_LOADING`] (the rotor stalls) and **disk
//!   loading** `T / A` above [`MAX_DISK_LOADING_N_M2`] (no helicopter is that heavy for its
//!   rotor): hemiprint's own checks, not the seed's, so that an absurd mass (1e6 kg for an
//!   EC135) is not reported as flyable.
//!
//! ```
//! use hemiprint::flight::vrs_plane_speeds_m_s;
//! use hemiprint::geometry::Attitude;
//! use nalgebra::Vector3;
//! // Level attitude heading north, sinking at 5 m/s while drifting north at 3 m/s.
//! let (horizontal, descent) = vrs_plane_speeds_m_s(&Attitude::default(), &Vector3::new(0.0, 3.0, -5.0));
//! assert!((horizontal - 3.0).abs() < 1e-12 && (descent - 5.0).abs() < 1e-12);
//! ```

use crate::domain::helicopter::Helicopter;
use crate::flight::state::FlightState;
use crate::flight::trim::Trim;
use crate::geometry::frames::Attitude;
use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Largest blade loading coefficient `C_T / σ`. The mean blade lift coefficient is
/// `6 C_T / σ` (Leishman, *Principles of Helicopter Aerodynamics*, 2nd ed., §2.14.3);
/// at 0.2 it is 1.2, the maximum lift of rotor aerofoils at the blades' Mach numbers, so
/// the rotor stalls. Helicopters fly below about 0.12 in steady flight and 0.15 in
/// manoeuvres (an EC135 at 2500 kg: 0.08).
pub const MAX_BLADE_LOADING: f64 = 0.2;

/// Largest disk loading `|T| / (π R²)`, N/m². The heaviest helicopters for their rotor
/// load it with about 900 N/m² (CH-53K at its maximum mass; an EC135 350 N/m²); 1500 N/m²
/// allows that at the 1.3 g load factor limit with margin. Beyond it a rotor is a
/// tilt-rotor's or a lift fan, outside the trim's helicopter model.
pub const MAX_DISK_LOADING_N_M2: f64 = 1500.0;

/// The limits applied.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct FlyabilityLimits {
    /// VRS: air-relative speed in H1-H2 below which VRS may occur, m/s.
    pub vrs_horizontal_speed_m_s: f64,
    /// VRS: air-relative descent speed along H3 above which VRS may occur, m/s.
    pub vrs_descent_speed_m_s: f64,
    /// Lowest ground flight-path angle allowed, degrees (seed: -15).
    pub min_climb_angle_deg: f64,
    /// Lowest load factor allowed, g (seed: 0.7).
    pub min_load_factor: f64,
    /// Highest load factor allowed, g (seed: 1.3).
    pub max_load_factor: f64,
    /// Highest thrust coefficient `C_T`: [`MAX_BLADE_LOADING`] times the solidity.
    pub max_thrust_coefficient: f64,
    /// Highest rotor thrust, N: [`MAX_DISK_LOADING_N_M2`] times the disk area.
    pub max_thrust_n: f64,
}

impl FlyabilityLimits {
    /// The seed tool's limits with the helicopter's VRS thresholds.
    pub fn for_helicopter(helicopter: &Helicopter) -> FlyabilityLimits {
        FlyabilityLimits {
            vrs_horizontal_speed_m_s: helicopter.vrs_horizontal_speed_m_s,
            vrs_descent_speed_m_s: helicopter.vrs_descent_speed_m_s,
            min_climb_angle_deg: -15.0,
            min_load_factor: 0.7,
            max_load_factor: 1.3,
            max_thrust_coefficient: MAX_BLADE_LOADING * helicopter.solidity(),
            max_thrust_n: MAX_DISK_LOADING_N_M2 * helicopter.disk_area_m2(),
        }
    }
}

/// The kind of a violation.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord, Serialize, Deserialize)]
pub enum ViolationKind {
    /// Inside the vortex-ring-state region.
    VortexRingState,
    /// Power required not positive.
    Autorotation,
    /// Ground flight-path angle below the limit.
    ClimbAngle,
    /// Load factor below the limit.
    LoadFactorLow,
    /// Load factor above the limit.
    LoadFactorHigh,
    /// Blade loading `C_T / σ` above [`MAX_BLADE_LOADING`]: the rotor stalls.
    BladeLoading,
    /// Disk loading above [`MAX_DISK_LOADING_N_M2`].
    DiskLoading,
}

impl ViolationKind {
    /// Short name for reports.
    pub fn label(&self) -> &'static str {
        match self {
            ViolationKind::VortexRingState => "vortex-ring state",
            ViolationKind::Autorotation => "autorotation",
            ViolationKind::ClimbAngle => "climb angle",
            ViolationKind::LoadFactorLow => "load factor low",
            ViolationKind::LoadFactorHigh => "load factor high",
            ViolationKind::BladeLoading => "blade loading (rotor stall)",
            ViolationKind::DiskLoading => "disk loading",
        }
    }
}

/// One checked quantity of a violation: its value and the limit it broke.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Measure {
    /// What was measured.
    pub name: String,
    /// Its value.
    pub value: f64,
    /// The limit.
    pub limit: f64,
    /// The unit of both.
    pub unit: String,
}

/// One violation at one checked instant.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Violation {
    /// Which check failed.
    pub kind: ViolationKind,
    /// Index of the checked instant (0-based, in the order given to the check).
    pub instant: usize,
    /// Time, s.
    pub t_s: f64,
    /// Position in G, m.
    pub position_m: [f64; 3],
    /// The quantities and their limits.
    pub values: Vec<Measure>,
}

/// A run of consecutive checked instants with the same violation.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct ViolationInterval {
    /// Which check failed.
    pub kind: ViolationKind,
    /// First violating instant, s.
    pub start_s: f64,
    /// Last violating instant, s.
    pub end_s: f64,
    /// Number of violating instants.
    pub count: usize,
}

/// The result of the checks.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FlyabilityReport {
    /// The limits applied.
    pub limits: FlyabilityLimits,
    /// Number of instants checked.
    pub checked: usize,
    /// Every violation, in time order, then by kind.
    pub violations: Vec<Violation>,
}

impl FlyabilityReport {
    /// True when nothing was violated.
    pub fn is_flyable(&self) -> bool {
        self.violations.is_empty()
    }

    /// True when some instant violates `kind`.
    pub fn has(&self, kind: ViolationKind) -> bool {
        self.violations.iter().any(|v| v.kind == kind)
    }

    /// The violations grouped into runs of consecutive checked instants, per kind.
    pub fn intervals(&self) -> Vec<ViolationInterval> {
        let mut out: Vec<ViolationInterval> = Vec::new();
        let mut open: std::collections::BTreeMap<ViolationKind, (usize, usize)> =
            std::collections::BTreeMap::new();
        for v in &self.violations {
            let index = v.instant;
            match open.get_mut(&v.kind) {
                Some((last, k)) if *last + 1 == index => {
                    *last = index;
                    out[*k].end_s = v.t_s;
                    out[*k].count += 1;
                }
                _ => {
                    out.push(ViolationInterval {
                        kind: v.kind,
                        start_s: v.t_s,
                        end_s: v.t_s,
                        count: 1,
                    });
                    open.insert(v.kind, (index, out.len() - 1));
                }
            }
        }
        out
    }
}

/// Air-relative speed in the H1-H2 plane and descent speed along H3 (positive down), m/s:
/// the coordinates of the seed's VRS diagram (Fig. 9).
pub fn vrs_plane_speeds_m_s(attitude: &Attitude, air_velocity_m_s: &Vector3<f64>) -> (f64, f64) {
    let body = attitude.ground_to_body() * air_velocity_m_s;
    (body.x.hypot(body.y), body.z)
}

fn measure(name: &str, value: f64, limit: f64, unit: &str) -> Measure {
    Measure {
        name: name.into(),
        value,
        limit,
        unit: unit.into(),
    }
}

/// Checks every `(state, trim)` pair (same length; extra entries of the longer slice are
/// ignored) against the seed tool's criteria with the helicopter's VRS thresholds.
pub fn check_flyability(
    helicopter: &Helicopter,
    states: &[FlightState],
    trims: &[Trim],
) -> FlyabilityReport {
    check_flyability_with(FlyabilityLimits::for_helicopter(helicopter), states, trims)
}

/// [`check_flyability`] with explicit limits.
pub fn check_flyability_with(
    limits: FlyabilityLimits,
    states: &[FlightState],
    trims: &[Trim],
) -> FlyabilityReport {
    let mut violations = Vec::new();
    let checked = states.len().min(trims.len());
    for (i, (s, t)) in states.iter().zip(trims).enumerate() {
        let position_m = [s.position_m.x, s.position_m.y, s.position_m.z];
        let mut push = |kind, values: Vec<Measure>| {
            violations.push(Violation {
                kind,
                instant: i,
                t_s: s.t_s,
                position_m,
                values,
            });
        };
        let (horizontal, descent) = vrs_plane_speeds_m_s(&s.attitude, &t.air_velocity_m_s);
        if horizontal < limits.vrs_horizontal_speed_m_s && descent > limits.vrs_descent_speed_m_s {
            push(
                ViolationKind::VortexRingState,
                vec![
                    measure(
                        "air speed in H1-H2 (below limit)",
                        horizontal,
                        limits.vrs_horizontal_speed_m_s,
                        "m/s",
                    ),
                    measure(
                        "descent speed along H3 (above limit)",
                        descent,
                        limits.vrs_descent_speed_m_s,
                        "m/s",
                    ),
                ],
            );
        }
        let power = t.power.total_w();
        if power <= 0.0 {
            push(
                ViolationKind::Autorotation,
                vec![measure("main-rotor power required", power, 0.0, "W")],
            );
        }
        if t.flight_path_angle_ground_deg < limits.min_climb_angle_deg {
            push(
                ViolationKind::ClimbAngle,
                vec![measure(
                    "ground flight-path angle",
                    t.flight_path_angle_ground_deg,
                    limits.min_climb_angle_deg,
                    "deg",
                )],
            );
        }
        if t.load_factor < limits.min_load_factor {
            push(
                ViolationKind::LoadFactorLow,
                vec![measure(
                    "load factor",
                    t.load_factor,
                    limits.min_load_factor,
                    "g",
                )],
            );
        }
        if t.load_factor > limits.max_load_factor {
            push(
                ViolationKind::LoadFactorHigh,
                vec![measure(
                    "load factor",
                    t.load_factor,
                    limits.max_load_factor,
                    "g",
                )],
            );
        }
        // NaN-safe: a trim that fails to a non-finite thrust is a violation too.
        let c_t = t.keys.thrust_coefficient;
        if c_t.is_nan() || c_t > limits.max_thrust_coefficient {
            push(
                ViolationKind::BladeLoading,
                vec![measure(
                    "thrust coefficient C_T",
                    c_t,
                    limits.max_thrust_coefficient,
                    "",
                )],
            );
        }
        let thrust_n = t.thrust_n.norm();
        if thrust_n.is_nan() || thrust_n > limits.max_thrust_n {
            push(
                ViolationKind::DiskLoading,
                vec![measure("rotor thrust", thrust_n, limits.max_thrust_n, "N")],
            );
        }
    }
    FlyabilityReport {
        limits,
        checked,
        violations,
    }
}
