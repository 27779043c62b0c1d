//! Validation and diagnosis: attribution on synthetic residual tables with a planted
//! dependence, the leave-one-out comparison rule against an analytic predictor, the summary
//! schema, and the HTML report in headless Chromium.

mod attribution;
mod cli;
mod diagnosis;
mod diagnosis_rules;
mod folds;
mod injection;
mod key_metric;
mod loo;
mod materiality;
mod report;
mod support_map;
mod synthetic;
mod variables;
