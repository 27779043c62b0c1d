//! Reports: numbers into pictures. Physics modules return numbers; this module draws them
//! (PNG via plotters with the embedded DejaVu font, so no system font library is needed).
//!
//! - `style.rs`: font registration and the shared look;
//! - `flight.rs`: the three figures of the `fly` job (seed tool Figs. 7, 9 and 10);
//! - `database.rs`: key coverage and hemisphere directivity of `inspect --plots`;
//! - `footprint.rs`: SEL and LAmax maps of the `footprint` job (and the optimiser's
//!   before, after and difference maps);
//! - `optimise.rs`: the optimiser's procedure (before and after), convergence and Pareto
//!   figures (its emission parameters before and after are `flight`'s series figure);
//! - `validation.rs`: the figures of a validation run (seed Figs. 14-17, residual views) and
//!   [`write_validation_report`];
//! - `html.rs`: the self-contained HTML report ([`write_html`]).

/// `?` for a drawing call: maps the backend's error into a [`ReportError`] with `$f`.
macro_rules! tryd {
    ($e:expr, $f:expr) => {
        $e.map_err(|e| $f(e.to_string()))?
    };
}

pub(crate) mod database;
pub(crate) mod flight;
pub(crate) mod footprint;
mod html;
pub(crate) mod optimise;
mod style;
pub(crate) mod validation;

pub use html::{HtmlFigure, HtmlTable, base64, escape, write_html};
pub use validation::write_validation_report;

/// A figure could not be drawn or written.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{}: cannot draw the figure: {message}", file.display())]
pub struct ReportError {
    /// The file being written.
    pub file: std::path::PathBuf,
    /// What went wrong.
    pub message: String,
}

/// A closure turning a drawing error message into a [`ReportError`] for `file`.
pub(crate) fn fail(file: &std::path::Path) -> impl Fn(String) -> ReportError + '_ {
    move |message| ReportError {
        file: file.to_path_buf(),
        message,
    }
}
