//! Rotor source physics for the virtual flight test.
//!
//! What the module computes, for one emission instant of a helicopter, is the one-third-octave
//! band spectrum radiated towards directions given in the helicopter frame H, at a stated
//! distance in free field, with the breakdown by source:
//!
//! - main-rotor **thickness and loading** harmonics: Farassat Formulation 1A for compact blade
//!   elements with prescribed motion and blade-element loads ([`farassat_1a`],
//!   [`blade_motion`], [`blade_loads`]), harmonics and bands in [`spectrum`];
//! - **blade-vortex interaction**: the Beddoes prescribed wake ([`beddoes_wake`]) with the
//!   FRAME-D dynamic extension ([`frame_d`]), impulsive loads from the vortex-induced upwash
//!   with the indicial response ([`bvi`]), radiated by the 1A loading term;
//! - **broadband** vortex noise from the Schlegel, King & Mull (1966) scaling ([`broadband`]);
//! - **tail-rotor** harmonics with the same compact 1A machinery ([`tail_rotor`]);
//! - all combined by [`emission::emission_band_levels`].
//!
//! The spectra are those of an observer moving with the hub (no Doppler frequency shift; see
//! [`farassat_1a`]).
//!
//! References: Greenwood, Schmitz & Sickenberger, "A Semi-Empirical Noise Modeling Method
//! for Helicopter Maneuvering Flight Operations" (seed paper, Appendix Eqs. 1-22); Coffen &
//! George, FDA-90-10 (1990), WOPWOP and Appendix B; Brentner, NASA TM-87721 (1986);
//! Farassat, NASA TM-2007-214853 (2007) for Formulation 1A; see `THEORY.md section 7`.

pub mod beddoes_wake;
pub mod blade_loads;
pub mod blade_motion;
pub mod broadband;
pub mod bvi;
pub mod emission;
pub mod farassat_1a;
pub mod frame_d;
pub mod rotor;
pub mod spectrum;
pub mod tail_rotor;

/// Errors of the source models.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
pub enum SourceError {
    /// An input value is outside what the models accept; fix the named field.
    #[error("source input `{name}` = {value}: expected {expected}")]
    InvalidParameter {
        /// The field.
        name: &'static str,
        /// The value found.
        value: f64,
        /// What was expected.
        expected: &'static str,
    },
    /// A blade element or the hub moves at or near the speed of sound towards the observer
    /// (`1 − M_r ≤ 0.02`): the compact subsonic model does not apply. Reduce the tip or
    /// flight speed.
    #[error("the compact source is (near) sonic towards direction {direction_index}")]
    NearSonic {
        /// Index of the direction in the caller's list.
        direction_index: usize,
    },
    /// A state history is empty or its times are not strictly increasing.
    #[error("state history: {reason}")]
    BadHistory {
        /// What is wrong.
        reason: &'static str,
    },
}
