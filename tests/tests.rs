//! The integration-test binary: one harness, modules by topic (STYLE.md).

mod acoustics;
mod architecture;
mod campaign;
mod database;
mod doc32;
mod effects;
mod flight;
mod footprint;
mod interpolation;
mod optimise;
mod propagation;
mod refraction;
mod util;
mod validation;
mod wake;
