//! The application layer: the jobs behind the commands (`fly`, `footprint`, `inspect`,
//! `propagate`, `validate`). Each job reads its inputs, calls the physics modules (which
//! return numbers), and is the only caller of [`crate::report`] and of the output writers.

pub mod fly;
pub mod footprint;
pub mod inspect;
pub mod propagate;
pub mod validate;
