//! Issue 8 item 4 on a transient-wake spec, by flyover: leave-one-out SEL rms of the
//! manoeuvre flyovers (`pitch-up`, `roll`) and of the steady ones for `seed` and
//! `seed,transient-wake`, and the same with the truth's transient wake switched off (the
//! wake-free floor). THEORY.md section 9 §7 tabulates its output.
//!
//! `cargo run --release -p virtual-flight-test --example wake_case -- [SPEC.toml] [SEED]`
use hemiprint::campaign::reader::read_campaign;
use hemiprint::campaign::writer::write_campaign;
use hemiprint::effects::EffectList;
use hemiprint::footprint::predictor::ConditionPooling;
use hemiprint::validation::core::PooledCore;
use hemiprint::validation::loo::{LooOptions, LooResult, run_loo};
use hemiprint::validation::residuals::{Grain, error_statistics};
use virtual_flight_test::{generate, spec::CampaignSpec};

fn sel_rms(r: &LooResult, keep: &dyn Fn(&str) -> bool) -> f64 {
    let e: Vec<f64> = r
        .table
        .grain(Grain::Sel)
        .filter(|s| keep(&r.table.flyovers[s.flyover as usize].id))
        .map(|s| s.error_db())
        .collect();
    error_statistics(&e).rms_db
}

fn main() {
    let path = std::env::args()
        .nth(1)
        .unwrap_or_else(|| "tools/virtual-flight-test/specs/hidden-transient-wake.toml".into());
    let mut spec = CampaignSpec::read(std::path::Path::new(&path)).unwrap();
    if let Some(seed) = std::env::args().nth(2) {
        spec.seed = seed.parse().unwrap();
    }
    for wake in [true, false] {
        spec.truth.transient_wake = wake;
        let generated = generate(&spec, |_| {}).unwrap();
        let tmp = tempfile::tempdir().unwrap();
        let dir = tmp.path().join("campaign");
        write_campaign(&generated, &dir).unwrap();
        let campaign = read_campaign(&dir).unwrap().campaign;
        let loo = |list: &str| {
            run_loo(
                &campaign,
                &EffectList::parse(list).unwrap(),
                &PooledCore(ConditionPooling::DEFAULT),
                &LooOptions::default(),
            )
            .unwrap()
        };
        let lists = if wake {
            vec!["seed", "seed,transient-wake"]
        } else {
            vec!["seed"]
        };
        let results: Vec<LooResult> = lists.iter().map(|l| loo(l)).collect();
        let kind = |id: &str| {
            campaign
                .flights
                .iter()
                .find(|f| f.id == id)
                .map(|f| f.description.clone())
                .unwrap_or_default()
        };
        let manoeuvre = |id: &str| {
            results[0]
                .table
                .flyovers
                .iter()
                .find(|f| f.id == id)
                .is_some_and(|f| f.flight_type == "pitch-up" || f.flight_type == "roll")
        };
        let steady = |id: &str| !manoeuvre(id);
        println!("seed {} truth transient-wake {wake}", spec.seed);
        for (l, r) in lists.iter().zip(&results) {
            println!(
                "  [{l}] manoeuvres {:.2} dB, steady {:.2} dB, all {:.2} dB",
                sel_rms(r, &manoeuvre),
                sel_rms(r, &steady),
                sel_rms(r, &|_| true)
            );
        }
        for f in &results[0].table.flyovers {
            if manoeuvre(&f.id) {
                let per: Vec<String> = results
                    .iter()
                    .map(|r| format!("{:.2}", sel_rms(r, &|id| id == f.id)))
                    .collect();
                let d = kind(&f.id);
                println!(
                    "    {} {}: {}",
                    f.id,
                    &d[..d.find(" (").unwrap_or(d.len())],
                    per.join(" -> ")
                );
            }
        }
    }
}
