//! Argument parsing and printing of the subcommands: thin wrappers over library jobs.

pub mod doc32;
pub mod ingest;
pub mod inject;
pub mod propagate;
pub mod validate;
