//! `wind-trim`: the trim uses the air-relative velocity `V_a = V_g − w(z)` of the flight's
//! wind profile instead of the ground velocity (seed tool: "we take into account the effect
//! of wind on emission, mainly via its effect on the angle of attack of the main rotor tip
//! path plane and the advance velocity").

use super::{Effect, EffectInfo, PathTabulation, Stage, TrimOptions, Variable};

/// The wind-trim effect.
#[derive(Debug, Clone, Copy, Default)]
pub struct WindTrim;

impl Effect for WindTrim {
    fn path_tabulation(&self) -> PathTabulation {
        PathTabulation::NotOnPath
    }

    fn info(&self) -> EffectInfo {
        EffectInfo {
            name: "wind-trim".into(),
            version: 1,
            stages: vec![Stage::KeyDerivation],
            description: "Emission keys from the air-relative velocity: the flight's wind \
                          profile u(z) = u_ref (z/z_ref)^p is subtracted from the ground \
                          velocity before the force balance, so a headwind raises mu and \
                          a tailwind in descent raises alpha_TPP at the same ground track."
                .into(),
            reference: "DLR seed tool (Modelling of helicopter noise in arbitrary maneuver \
                        flight using aeroacoustic database), section 'Influence and \
                        evaluation of wind'; DESIGN.md 'Trim'"
                .into(),
            acts_through: vec![
                Variable::WindSpeed,
                Variable::Crosswind,
                // The air-relative speed is the ground speed plus the headwind, so mu (and
                // in descent alpha_TPP) move with the headwind component first.
                Variable::Headwind,
                Variable::AlphaTpp,
                Variable::AdvanceRatio,
                Variable::Airspeed,
                // A trim with the ground velocity puts the tip-path plane where the measured
                // attitude (which follows the air) says it is not: the fuselage's tilt from
                // the model's TPP, `θ − (γ + α_TPP)`, moves with the headwind difference.
                Variable::TiltVsSupportForeAft,
            ],
            parameters: vec![],
        }
    }

    fn configure_trim(&self, options: &mut TrimOptions) {
        options.use_wind = true;
    }
}
