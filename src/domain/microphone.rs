//! A ground microphone and the ground surface under it (FORMAT.md `microphones.csv`).

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

/// Effective flow resistivity of grass used for `ground = grass`, kPa s m^-2 (FORMAT.md).
pub const GRASS_FLOW_RESISTIVITY_KPA_S_M2: f64 = 200.0;
/// Effective flow resistivity of concrete used for `ground = concrete`, kPa s m^-2
/// (FORMAT.md; the seed tool's 200000 kN s m^-4).
pub const CONCRETE_FLOW_RESISTIVITY_KPA_S_M2: f64 = 200_000.0;

/// Ground surface under a microphone.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub enum Ground {
    /// `grass`: 200 kPa s m^-2.
    Grass,
    /// `concrete`: 200000 kPa s m^-2.
    Concrete,
    /// An explicit effective flow resistivity, kPa s m^-2.
    FlowResistivity(f64),
}

impl Ground {
    /// Effective flow resistivity `σ_e` in kPa s m^-2 (the Delany-Bazley parameter).
    pub fn flow_resistivity_kpa_s_m2(&self) -> f64 {
        match self {
            Ground::Grass => GRASS_FLOW_RESISTIVITY_KPA_S_M2,
            Ground::Concrete => CONCRETE_FLOW_RESISTIVITY_KPA_S_M2,
            Ground::FlowResistivity(s) => *s,
        }
    }

    /// Parses the `ground` column of FORMAT.md: `grass`, `concrete`, or an effective flow
    /// resistivity in kPa s m^-2 (a finite number > 0). Surrounding blanks are ignored.
    pub fn from_label(text: &str) -> Option<Ground> {
        match text.trim() {
            "grass" => Some(Ground::Grass),
            "concrete" => Some(Ground::Concrete),
            other => other
                .parse::<f64>()
                .ok()
                .filter(|s| s.is_finite() && *s > 0.0)
                .map(Ground::FlowResistivity),
        }
    }

    /// The text of the `ground` column.
    pub fn label(&self) -> String {
        match self {
            Ground::Grass => "grass".into(),
            Ground::Concrete => "concrete".into(),
            Ground::FlowResistivity(s) => format!("{s}"),
        }
    }
}

/// One ground microphone (a `microphones.csv` row).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Microphone {
    /// Unique id.
    pub id: String,
    /// East coordinate, m.
    pub x_m: f64,
    /// North coordinate, m.
    pub y_m: f64,
    /// Ground elevation at the microphone, m.
    pub ground_z_m: f64,
    /// Membrane height above that ground, m.
    pub height_m: f64,
    /// Ground surface.
    pub ground: Ground,
}

impl Microphone {
    /// Position of the membrane in G, m.
    pub fn position_m(&self) -> Vector3<f64> {
        Vector3::new(self.x_m, self.y_m, self.ground_z_m + self.height_m)
    }
}
