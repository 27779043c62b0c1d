//! Source physics: Formulation 1A against Gutin's closed form, scaling laws, the
//! Beddoes/FRAME-D wake, BVI trends and the EC135 sanity levels.

mod farassat;
mod helpers;
mod sanity;
mod wake_bvi;
