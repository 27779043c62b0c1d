//! The `inject` job: a copy of a campaign with a known level change added to its measured
//! levels ([`crate::validation::injection`]), written atomically as a new campaign folder,
//! so that `hemiprint validate` on the copy shows what the diagnosis finds of an effect of
//! that size and kind on this campaign.

use crate::campaign::{Campaign, CampaignError, write_campaign};
use crate::validation::{Injection, InjectionError, InjectionReport, inject};
use std::path::Path;

/// Why the job failed; nothing is written.
#[derive(Debug, thiserror::Error)]
pub enum InjectJobError {
    /// The injection cannot be made on this campaign.
    #[error(transparent)]
    Injection(#[from] InjectionError),
    /// The copy cannot be written.
    #[error(transparent)]
    Write(#[from] CampaignError),
}

/// Writes `campaign` with `injection` added into the new folder `out` (which must not exist
/// or be empty); the copy's name records the injection. Returns what the injection did.
pub fn run_inject(
    campaign: &Campaign,
    injection: &Injection,
    out: &Path,
) -> Result<InjectionReport, InjectJobError> {
    let (mut copy, report) = inject(campaign, injection)?;
    copy.name = format!("{} + injected {}", campaign.name, injection);
    write_campaign(&copy, out)?;
    Ok(report)
}
