//! How a model effect's shift of the predicted levels compares with the shift of the
//! truth effect it stands for: the same campaign generated with the truth effect on and
//! off (same seed, same microphones, same frames), validated with and without the model
//! effect. On the frames of interest the truth's shift is `measured(on) − measured(off)`
//! and the model's `predicted(with) − predicted(without)` (both on the truth-on campaign);
//! a model effect that carries the truth's physics gives a positive correlation and a
//! least-squares slope near 1. Used for `transient-wake` on the frames emitted during a
//! manoeuvre (docs/decisions.md, hidden-transient-wake), where the SEL hides the transient.

use hemiprint::effects::Variable;
use hemiprint::validation::{Grain, LooResult, ResidualSample};
use std::collections::HashMap;

/// A frame: (flyover id, microphone index, frame centre in ms).
pub type FrameKey = (String, u32, i64);

/// Whether an LA sample was emitted at a body pitch rate of at least `rate_deg_s` (the
/// `pitch-rate` variable of its emission instant).
pub fn in_pulse(r: &LooResult, s: &ResidualSample, rate_deg_s: f64) -> bool {
    r.table
        .column(Variable::PitchRate)
        .is_some_and(|c| s.value(c).abs() >= rate_deg_s)
}

fn key(r: &LooResult, s: &ResidualSample) -> FrameKey {
    (
        r.table.flyovers[s.flyover as usize].id.clone(),
        s.mic.into(),
        (r.table.reception_s(s) * 1000.0).round() as i64,
    )
}

/// The LA samples of `r` emitted at a pitch rate of at least `rate_deg_s`, by frame:
/// (measured, predicted) dB.
pub fn pulse_frames(r: &LooResult, rate_deg_s: f64) -> HashMap<FrameKey, (f64, f64)> {
    r.table
        .grain(Grain::La)
        .filter(|s| in_pulse(r, s, rate_deg_s))
        .map(|s| (key(r, s), (s.measured(), s.predicted())))
        .collect()
}

/// The comparison of the two shifts over the frames all three results share.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ShiftAgreement {
    /// Frames compared.
    pub frames: usize,
    /// rms of the truth's shift, dB.
    pub truth_rms_db: f64,
    /// Mean of the truth's shift, dB.
    pub truth_mean_db: f64,
    /// rms of the model's shift, dB.
    pub model_rms_db: f64,
    /// Mean of the model's shift, dB.
    pub model_mean_db: f64,
    /// Pearson correlation of the two shifts.
    pub correlation: f64,
    /// Least-squares slope of the model's shift on the truth's.
    pub slope: f64,
    /// rms of the model's shift minus the truth's, dB.
    pub difference_rms_db: f64,
}

/// The agreement of the model's shift (`with` minus `without`, both validated on the
/// truth-on campaign) with the truth's (`without` on the truth-on campaign minus `off`,
/// the same model on the truth-off campaign) over the frames emitted at a pitch rate of at
/// least `rate_deg_s` (in `without`).
pub fn shift_agreement(
    without: &LooResult,
    with: &LooResult,
    off: &LooResult,
    rate_deg_s: f64,
) -> ShiftAgreement {
    let base = pulse_frames(without, rate_deg_s);
    let added: HashMap<FrameKey, f64> = with
        .table
        .grain(Grain::La)
        .map(|s| (key(with, s), s.predicted()))
        .collect();
    let truth_off: HashMap<FrameKey, f64> = off
        .table
        .grain(Grain::La)
        .map(|s| (key(off, s), s.measured()))
        .collect();
    let mut pairs: Vec<(FrameKey, f64, f64)> = base
        .iter()
        .filter_map(|(k, &(measured, predicted))| {
            Some((
                k.clone(),
                measured - truth_off.get(k)?,
                added.get(k)? - predicted,
            ))
        })
        .collect();
    // The map's order is not deterministic; the sums below must be.
    pairs.sort_by(|a, b| a.0.cmp(&b.0));
    let n = pairs.len().max(1) as f64;
    let mean = |f: &dyn Fn(&(FrameKey, f64, f64)) -> f64| pairs.iter().map(f).sum::<f64>() / n;
    let (mt, mm) = (mean(&|p| p.1), mean(&|p| p.2));
    let (ctt, cmm, ctm) = (
        mean(&|p| (p.1 - mt) * (p.1 - mt)),
        mean(&|p| (p.2 - mm) * (p.2 - mm)),
        mean(&|p| (p.1 - mt) * (p.2 - mm)),
    );
    ShiftAgreement {
        frames: pairs.len(),
        truth_rms_db: mean(&|p| p.1 * p.1).sqrt(),
        truth_mean_db: mt,
        model_rms_db: mean(&|p| p.2 * p.2).sqrt(),
        model_mean_db: mm,
        correlation: if ctt > 0.0 && cmm > 0.0 {
            ctm / (ctt * cmm).sqrt()
        } else {
            f64::NAN
        },
        slope: if ctt > 0.0 { ctm / ctt } else { f64::NAN },
        difference_rms_db: mean(&|p| (p.2 - p.1) * (p.2 - p.1)).sqrt(),
    }
}
