//! Rotor noise radiation for the virtual flight test: the physics that writes the
//! generator's measured spectra. hemiprint's library keeps only the rotor geometry and the
//! Beddoes / FRAME-D wake that its `transient-wake` effect needs ([`hemiprint::source`]).
//!
//! What the module computes, for one emission instant of a helicopter, is the one-third-octave
//! band spectrum radiated towards directions given in the helicopter frame H, at a stated
//! distance in free field, with the breakdown by source:
//!
//! - main-rotor **thickness and loading** harmonics: Farassat Formulation 1A for compact blade
//!   elements with prescribed motion and blade-element loads ([`farassat_1a`],
//!   [`blade_motion`], [`blade_loads`]), harmonics and bands in [`spectrum`];
//! - **blade-vortex interaction**: the Beddoes prescribed wake ([`hemiprint::source::WakeParameters`]) with the
//!   FRAME-D dynamic extension ([`hemiprint::source::dynamic_vortex_position_r`]), impulsive loads from the vortex-induced upwash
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

pub mod blade_loads;
pub mod blade_motion;
pub mod broadband;
pub mod bvi;
pub mod emission;
pub mod farassat_1a;
pub mod spectrum;
pub mod tail_rotor;
