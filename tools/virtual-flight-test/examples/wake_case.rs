//! The transient-wake criterion on a transient-wake spec, by flyover: leave-one-out SEL rms of the
//! manoeuvre flyovers (`pitch-up`, `roll`) and of the steady ones for `seed` and
//! `seed,transient-wake`, the same with the truth's transient wake switched off (the
//! wake-free floor), and the size of the truth's transient per manoeuvre flyover (measured
//! SEL with the truth's wake minus without, same seed, same microphones: mean and rms over
//! the microphones). With `--no-twin`, each manoeuvre flyover is also predicted from a
//! database without its reciprocal run (the flyover of the same family and parameters on
//! the other heading), the test of whether the base model learns the transient from the
//! twin. docs/decisions.md, hidden-transient-wake tabulates its output.
//!
//! `cargo run --release -p virtual-flight-test --example wake_case -- [SPEC.toml] [SEED] [--no-twin]`
use hemiprint::campaign::{Campaign, read_campaign, write_campaign};
use hemiprint::database::ingest_flights;
use hemiprint::effects::EffectList;
use hemiprint::footprint::ConditionPooling;
use hemiprint::validation::{
    AttributionOptions, Grain, LooOptions, LooResult, PooledCore, attribute, error_statistics,
    flight_type_of, run_loo_on_parts,
};
use std::collections::HashMap;
use virtual_flight_test::truth_shift::{
    FrameKey, ShiftAgreement, in_pulse, pulse_frames, shift_agreement,
};
use virtual_flight_test::{generate, spec::CampaignSpec};

/// SEL rms of a result over the flyovers whose id passes `keep`, dB.
fn sel_rms(r: &LooResult, keep: &dyn Fn(&str) -> bool) -> f64 {
    r.rms_db(Grain::Sel, keep)
}

/// Measured SEL per (flyover id, microphone index) of a result.
fn measured_sel(r: &LooResult) -> HashMap<(String, u16), f64> {
    r.table
        .grain(Grain::Sel)
        .map(|s| {
            (
                (r.table.flyovers[s.flyover as usize].id.clone(), s.mic),
                s.measured(),
            )
        })
        .collect()
}

/// Body pitch rate (deg/s) above which an LA frame counts as emitted during a manoeuvre.
const PULSE_RATE_DEG_S: f64 = 2.0;

/// LA rms over the frames of the kept flyovers emitted during a pulse, and their number.
fn pulse_la_rms(r: &LooResult, keep: &dyn Fn(&str) -> bool) -> (f64, usize) {
    let e: Vec<f64> = r
        .table
        .grain(Grain::La)
        .filter(|s| {
            keep(&r.table.flyovers[s.flyover as usize].id) && in_pulse(r, s, PULSE_RATE_DEG_S)
        })
        .map(|s| s.error_db())
        .collect();
    (error_statistics(&e).rms_db, e.len())
}

/// Measured LA of the frames emitted during a pulse, per frame.
fn measured_pulse_la(r: &LooResult) -> HashMap<FrameKey, f64> {
    pulse_frames(r, PULSE_RATE_DEG_S)
        .into_iter()
        .map(|(k, (measured, _))| (k, measured))
        .collect()
}

/// Prints how the model's shift of the pulse frames' LA (`+transient-wake` minus `seed`)
/// compares with the truth's (with its wake minus without).
fn print_agreement(a: &ShiftAgreement) {
    println!(
        "  pulse frames ({}): truth's shift {:.2} dB rms (mean {:+.2}), model's {:.2} dB rms \
         (mean {:+.2}); correlation {:.2}, slope of the model's on the truth's {:.2}; \
         model's minus truth's {:.2} dB rms",
        a.frames,
        a.truth_rms_db,
        a.truth_mean_db,
        a.model_rms_db,
        a.model_mean_db,
        a.correlation,
        a.slope,
        a.difference_rms_db
    );
}

/// The description without the generator's node count and without the heading.
fn plan_of(description: &str) -> String {
    let d = &description[..description.find(" (").unwrap_or(description.len())];
    match d.find(" heading ") {
        Some(i) => {
            let rest = &d[i + 9..];
            let after = rest.find(' ').map_or("", |j| &rest[j..]);
            format!("{}{}", &d[..i], after)
        }
        None => d.to_string(),
    }
}

/// The affected flyovers of the criterion: families `pitch-up` and `roll` (as the test).
fn is_manoeuvre(description: &str) -> bool {
    let t = flight_type_of(description);
    t == "pitch-up" || t == "roll"
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let no_twin = args.iter().any(|a| a == "--no-twin");
    let pos: Vec<&String> = args.iter().filter(|a| !a.starts_with("--")).collect();
    let path = pos
        .first()
        .map(|s| s.to_string())
        .unwrap_or_else(|| "tools/virtual-flight-test/specs/hidden-transient-wake.toml".into());
    let mut spec = CampaignSpec::read(std::path::Path::new(&path)).unwrap();
    if let Some(seed) = pos.get(1) {
        spec.seed = seed.parse().unwrap();
    }
    let pooling = PooledCore(ConditionPooling::DEFAULT);
    let mut with_wake: Option<(LooResult, LooResult)> = None;
    for wake in [true, false] {
        spec.truth.transient_wake = wake;
        let t0 = std::time::Instant::now();
        let generated = generate(&spec, |_| {}).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("campaign");
        write_campaign(&generated, &dir).unwrap();
        let campaign = read_campaign(&dir).unwrap().campaign;
        let lists = if wake {
            vec!["seed", "seed,transient-wake"]
        } else {
            vec!["seed"]
        };
        let options = LooOptions::default();
        let mut results = Vec::new();
        let mut twinless: Vec<Vec<(String, f64)>> = Vec::new();
        for l in &lists {
            let effects = EffectList::parse(l).unwrap();
            let parts = ingest_flights(&campaign, &effects, &options.ingest).unwrap();
            results
                .push(run_loo_on_parts(&campaign, &effects, &pooling, &options, &parts).unwrap());
            if no_twin && wake {
                twinless.push(twinless_errors(&campaign, &effects, &pooling, &parts));
            }
        }
        let manoeuvre = |id: &str| {
            campaign
                .flights
                .iter()
                .find(|f| f.id == id)
                .is_some_and(|f| is_manoeuvre(&f.description))
        };
        let steady = |id: &str| !manoeuvre(id);
        println!(
            "seed {} truth transient-wake {wake} ({} flyovers, {:.0} s)",
            spec.seed,
            campaign.flights.len(),
            t0.elapsed().as_secs_f64()
        );
        for (l, r) in lists.iter().zip(&results) {
            let (pulse, frames) = pulse_la_rms(r, &manoeuvre);
            println!(
                "  [{l}] manoeuvres {:.2} dB, steady {:.2} dB, all {:.2} dB; LA of the \
                 manoeuvres' pulse frames (|q| >= {PULSE_RATE_DEG_S} deg/s) {pulse:.2} dB \
                 ({frames} frames)",
                sel_rms(r, &manoeuvre),
                sel_rms(r, &steady),
                sel_rms(r, &|_| true)
            );
        }
        if wake {
            for grain in [Grain::La, Grain::Sel] {
                let a =
                    attribute(&results[0].table, grain, &AttributionOptions::default()).unwrap();
                let top: Vec<String> = a
                    .ranking
                    .iter()
                    .take(4)
                    .map(|v| {
                        format!(
                            "{} {:.3} ({:.2} dB{})",
                            v.variable,
                            v.explained_fraction,
                            v.explained_rms_db,
                            if v.significant { ", significant" } else { "" }
                        )
                    })
                    .collect();
                println!("  [seed] {} ranking: {}", grain.name(), top.join(", "));
            }
        }
        for (l, t) in lists.iter().zip(&twinless) {
            let e: Vec<f64> = t.iter().map(|(_, e)| *e).collect();
            println!(
                "  [{l}, database without the twin] manoeuvres {:.2} dB",
                (e.iter().map(|x| x * x).sum::<f64>() / e.len().max(1) as f64).sqrt()
            );
        }
        let truth_on = with_wake.as_ref().map(|(on, _)| measured_sel(on));
        let truth_off = measured_sel(&results[0]);
        let pulse_on = with_wake.as_ref().map(|(on, _)| measured_pulse_la(on));
        let pulse_off = measured_pulse_la(&results[0]);
        for f in &campaign.flights {
            if !manoeuvre(&f.id) {
                continue;
            }
            let per: Vec<String> = results
                .iter()
                .map(|r| format!("{:.2}", sel_rms(r, &|id| id == f.id)))
                .collect();
            let mut line = format!(
                "    {} {}: {}",
                f.id,
                plan_of(&f.description),
                per.join(" -> ")
            );
            if let Some(h) = f.description.find(" heading ") {
                let hd = &f.description[h + 9..];
                line.push_str(&format!(
                    " (heading {})",
                    &hd[..hd.find(' ').unwrap_or(hd.len())]
                ));
            }
            if !twinless.is_empty() {
                let tw: Vec<String> = twinless
                    .iter()
                    .map(|t| {
                        t.iter()
                            .find(|(id, _)| *id == f.id)
                            .map_or("-".into(), |(_, e)| format!("{e:.2}"))
                    })
                    .collect();
                line.push_str(&format!("; without twin {}", tw.join(" -> ")));
            }
            if let Some(on) = &truth_on {
                let d: Vec<f64> = truth_off
                    .iter()
                    .filter(|((id, _), _)| *id == f.id)
                    .filter_map(|(k, off)| on.get(k).map(|v| v - off))
                    .collect();
                let n = d.len().max(1) as f64;
                let mean = d.iter().sum::<f64>() / n;
                let rms = (d.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
                line.push_str(&format!(
                    "; truth transient SEL {mean:+.2} dB mean, {rms:.2} rms ({} mics)",
                    d.len()
                ));
            }
            if let Some(on) = &pulse_on {
                let d: Vec<f64> = pulse_off
                    .iter()
                    .filter(|((id, _, _), _)| *id == f.id)
                    .filter_map(|(k, off)| on.get(k).map(|v| v - off))
                    .collect();
                let n = d.len().max(1) as f64;
                let rms = (d.iter().map(|x| x * x).sum::<f64>() / n).sqrt();
                let max = d.iter().fold(0.0f64, |m, x| m.max(x.abs()));
                line.push_str(&format!(
                    ", LA of its pulse frames {rms:.2} rms, {max:.2} largest ({} frames)",
                    d.len()
                ));
            }
            println!("{line}");
        }
        if let (false, Some((on, added))) = (wake, &with_wake) {
            print_agreement(&shift_agreement(on, added, &results[0], PULSE_RATE_DEG_S));
        }
        if wake {
            let mut r = results.into_iter();
            with_wake = r.next().zip(r.next());
        }
    }
}

/// SEL rms of each manoeuvre flyover predicted from a database without its twin (and
/// without itself): the campaign without the twin, leave-one-out on that flyover only.
fn twinless_errors(
    campaign: &Campaign,
    effects: &EffectList,
    pooling: &PooledCore,
    parts: &[hemiprint::database::FlightHemispheres],
) -> Vec<(String, f64)> {
    let mut out = Vec::new();
    for f in &campaign.flights {
        if !is_manoeuvre(&f.description) {
            continue;
        }
        let plan = plan_of(&f.description);
        let keep: Vec<usize> = (0..campaign.flights.len())
            .filter(|&i| {
                let g = &campaign.flights[i];
                g.id == f.id || plan_of(&g.description) != plan
            })
            .collect();
        let mut sub = campaign.clone();
        sub.flights = keep.iter().map(|&i| campaign.flights[i].clone()).collect();
        let sub_parts: Vec<_> = keep.iter().map(|&i| parts[i].clone()).collect();
        let options = LooOptions {
            flights: vec![f.id.clone()],
            ..LooOptions::default()
        };
        let r = run_loo_on_parts(&sub, effects, pooling, &options, &sub_parts).unwrap();
        out.push((f.id.clone(), sel_rms(&r, &|_| true)));
    }
    out
}
