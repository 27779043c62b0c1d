//! `transient-wake`: the equivalent quasi-steady alpha_TPP from the FRAME-D dynamic wake
//! (Greenwood, Schmitz & Sickenberger, Appendix Eqs. 1-13, Fig. 9).
//!
//! - `steady`: steady flight keeps its quasi-steady key (to 1e-6 deg), through the
//!   catalog's key derivation, for procedures and tracks;
//! - `pitch_up`: the seed's Fig. 9 case (a 1 s cyclic pull-up from level flight) and a slow
//!   (8 s) one, on a rotor-state history and on a measured-track trajectory;
//! - `robustness`: no NaN for any finite history, and the per-instant cost.

mod pitch_up;
mod robustness;
mod steady;
