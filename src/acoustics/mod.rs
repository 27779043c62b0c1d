//! Acoustics standards and models, one module per standard or effect.
//!
//! - [`bands`]: one-third-octave bands (IEC 61260-1:2014).
//! - [`weighting`]: A- and C-weighting (IEC 61672-1:2013, Annex E).
//! - [`absorption`]: atmospheric absorption (ISO 9613-1:1993).
//! - [`spreading`]: spherical spreading.
//! - [`ground`]: Delany–Bazley impedance and spherical-wave ground reflection, band-averaged
//!   excess attenuation; [`faddeeva`]: the Faddeeva function it needs; [`doc32_ground`]:
//!   the ground term of ECAC Doc 32 / NORAH2 (centre-frequency reflection, analytic in-band
//!   interference, 346.1 m/s).
//! - [`doppler`]: Doppler factor and energy-preserving band re-mapping.
//! - [`levels`]: level arithmetic, LA, OASPL, LAmax, SEL.

pub mod absorption;
pub mod bands;
pub mod doc32_ground;
pub mod doppler;
pub mod faddeeva;
pub mod ground;
pub mod levels;
pub mod spreading;
pub mod weighting;
