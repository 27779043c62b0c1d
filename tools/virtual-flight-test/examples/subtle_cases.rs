//! The subtle hidden-effect specs (`specs/subtle-*.toml`, README "Subtle hidden effects"),
//! measured: for each spec, the campaign is generated, written to a temporary folder and
//! read back (as `tests/hidden_effects.rs` does); the size of its hidden truth effect is
//! the difference of SEL per (flyover, microphone) between the campaign and its twin with
//! the truth of `subtle-clean.toml` (the same spec and seed with the hidden effect off);
//! then leave-one-out with the `seed` model (`PooledCore`, default pooling) gives the SEL,
//! LAmax and LA rms errors, and the current attribution its top 5 variables at the SEL and
//! LA grains. Every step is timed (wall clock).
//!
//! SEL of a (flyover, microphone) here is `10 lg(Σ 10^{LA_i/10} Δt / 1 s)` over all its
//! written rows, `LA_i` the A-weighted energy sum of the row's finite bands (background
//! included: 30 dB(A) against 80-100 dB(A) of helicopter).
//!
//! `cargo run --release -p virtual-flight-test --example subtle_cases -- [NAMES...] [--no-loo] [--flyovers]`
//! with NAMES the part after `subtle-` (default: every `specs/subtle-*.toml`, clean
//! first); `--no-loo` measures only the truth effect (for tuning an amplitude); `--flyovers` prints
//! the leave-one-out SEL rms of every flyover.

use hemiprint::acoustics::levels::energy_sum_db;
use hemiprint::acoustics::weighting::band_a_weighting_db;
use hemiprint::campaign::{Campaign, read_campaign, write_campaign};
use hemiprint::effects::{EffectList, Variable};
use hemiprint::footprint::ConditionPooling;
use hemiprint::validation::{
    AttributionOptions, Grain, LooOptions, LooResult, PooledCore, attribute, error_statistics,
    run_loo,
};
use std::collections::HashMap;
use std::path::{Path, PathBuf};
use std::time::Instant;
use virtual_flight_test::{generate, spec::CampaignSpec};

fn specs_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("specs")
}

/// The campaign of `spec`, generated, written and read back as a user's would be, and the
/// wall time of generation and of the write and read back, s.
fn campaign_of(spec: &CampaignSpec) -> (Campaign, f64, f64) {
    let t0 = Instant::now();
    let generated = generate(spec, |_| {}).unwrap();
    let t_gen = t0.elapsed().as_secs_f64();
    let tmp = tempfile::tempdir().unwrap();
    let dir = tmp.path().join("campaign");
    write_campaign(&generated, &dir).unwrap();
    let campaign = read_campaign(&dir).unwrap().campaign;
    (campaign, t_gen, t0.elapsed().as_secs_f64() - t_gen)
}

/// SEL (dB(A), re 1 s) of every (flyover id, microphone index) with rows.
fn sel_by_pair(c: &Campaign) -> HashMap<(String, u32), f64> {
    let aw = band_a_weighting_db(&c.bands);
    let mut energy: HashMap<(String, u32), f64> = HashMap::new();
    for f in &c.flights {
        for i in 0..f.levels.len() {
            let row: Vec<f64> = f
                .levels
                .row(i)
                .iter()
                .zip(&aw)
                .filter(|(v, _)| v.is_finite())
                .map(|(v, a)| *v as f64 + a)
                .collect();
            if row.is_empty() {
                continue;
            }
            let e = 10f64.powf(energy_sum_db(&row) / 10.0) * c.frame_s;
            *energy.entry((f.id.clone(), f.levels.mic[i])).or_default() += e;
        }
    }
    energy
        .into_iter()
        .map(|(k, e)| (k, 10.0 * e.log10()))
        .collect()
}

/// Truth effect: SEL(campaign) − SEL(twin) over the pairs both have.
struct Effect {
    pairs: usize,
    mean_db: f64,
    rms_db: f64,
    max_abs_db: f64,
    /// Largest per-flyover rms (flyover id, dB).
    worst_flyover: (String, f64),
}

fn truth_effect(on: &Campaign, off: &Campaign) -> Effect {
    let (a, b) = (sel_by_pair(on), sel_by_pair(off));
    let mut d: Vec<(String, f64)> = a
        .iter()
        .filter_map(|(k, v)| b.get(k).map(|w| (k.0.clone(), v - w)))
        .collect();
    d.sort_by(|x, y| x.0.cmp(&y.0));
    let n = d.len().max(1) as f64;
    let mut per: HashMap<&str, (f64, usize)> = HashMap::new();
    for (id, x) in &d {
        let e = per.entry(id.as_str()).or_default();
        e.0 += x * x;
        e.1 += 1;
    }
    let worst = per
        .iter()
        .map(|(id, (s, k))| (id.to_string(), (s / *k as f64).sqrt()))
        .max_by(|x, y| x.1.total_cmp(&y.1))
        .unwrap_or_default();
    Effect {
        pairs: d.len(),
        mean_db: d.iter().map(|x| x.1).sum::<f64>() / n,
        rms_db: (d.iter().map(|x| x.1 * x.1).sum::<f64>() / n).sqrt(),
        max_abs_db: d.iter().map(|x| x.1.abs()).fold(0.0, f64::max),
        worst_flyover: worst,
    }
}

fn all(_: &str) -> bool {
    true
}

fn print_attribution(r: &LooResult, grain: Grain) -> f64 {
    let t0 = Instant::now();
    let a = attribute(&r.table, grain, &AttributionOptions::default()).unwrap();
    let dt = t0.elapsed().as_secs_f64();
    println!(
        "  attribution at {} ({} samples, residual variance {:.2} dB², {dt:.1} s):",
        grain.name(),
        a.samples,
        a.residual_variance_db2
    );
    for v in a.ranking.iter().take(5) {
        println!(
            "    {:<26} EF {:.3} ({:.2} dB rms, perm max {:.3}){} effects {:?}",
            v.variable,
            v.explained_fraction,
            v.explained_rms_db,
            v.permutation_max_fraction,
            if v.significant { " significant" } else { "" },
            v.effects
        );
    }
    dt
}

/// The spec with the key fields blanked that do not change the generated levels.
fn cache_key(spec: &CampaignSpec) -> String {
    let mut s = spec.clone();
    s.name.clear();
    toml::to_string(&s).unwrap()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let no_loo = args.iter().any(|a| a == "--no-loo");
    let per_flyover = args.iter().any(|a| a == "--flyovers");
    let mut names: Vec<String> = args
        .iter()
        .filter(|a| !a.starts_with("--"))
        .cloned()
        .collect();
    if names.is_empty() {
        let mut found: Vec<String> = std::fs::read_dir(specs_dir())
            .unwrap()
            .filter_map(|e| {
                let n = e.ok()?.file_name().into_string().ok()?;
                let stem = n.strip_prefix("subtle-")?.strip_suffix(".toml")?;
                Some(stem.to_string())
            })
            .collect();
        found.sort_by_key(|n| (n != "clean", n.clone()));
        names = found;
    }
    let clean = CampaignSpec::read(&specs_dir().join("subtle-clean.toml")).unwrap();
    let mut cache: HashMap<String, Campaign> = HashMap::new();
    let threads = rayon::current_num_threads();
    println!("{threads} threads");
    for name in &names {
        let path = specs_dir().join(format!("subtle-{name}.toml"));
        let spec = CampaignSpec::read(&path).unwrap();
        let (campaign, t_gen, t_io) = campaign_of(&spec);
        let rows: usize = campaign.flights.iter().map(|f| f.levels.len()).sum();
        println!(
            "subtle-{name}: {} flyovers x {} microphones, {rows} rows; generated in {t_gen:.1} s \
             (write + read back {t_io:.1} s)",
            campaign.flights.len(),
            campaign.microphones.len()
        );
        let mut twin = spec.clone();
        twin.truth = clean.truth.clone();
        if twin.truth != spec.truth {
            let mut same = twin.clone();
            same.name = clean.name.clone();
            if same != clean {
                println!("  note: differs from subtle-clean in more than [truth]");
            }
            let key = cache_key(&twin);
            if !cache.contains_key(&key) {
                let t0 = Instant::now();
                let (c, _, _) = campaign_of(&twin);
                println!(
                    "  twin (truth of subtle-clean) generated in {:.1} s",
                    t0.elapsed().as_secs_f64()
                );
                cache.insert(key.clone(), c);
            }
            let e = truth_effect(&campaign, &cache[&key]);
            println!(
                "  truth effect SEL(on) - SEL(off) over {} pairs: rms {:.2} dB, mean {:+.2} dB, \
                 max |.| {:.2} dB; largest per-flyover rms {:.2} dB ({})",
                e.pairs, e.rms_db, e.mean_db, e.max_abs_db, e.worst_flyover.1, e.worst_flyover.0
            );
        }
        cache.insert(cache_key(&spec), campaign.clone());
        if no_loo {
            continue;
        }
        let t0 = Instant::now();
        let r = run_loo(
            &campaign,
            &EffectList::parse("seed").unwrap(),
            &PooledCore(ConditionPooling::DEFAULT),
            &LooOptions::default(),
        )
        .unwrap();
        let t_loo = t0.elapsed().as_secs_f64();
        println!(
            "  leave-one-out [seed] in {t_loo:.1} s ({} skipped): SEL rms {:.2} dB, LAmax rms \
             {:.2} dB, LA rms {:.2} dB",
            r.skipped.len(),
            r.rms_db(Grain::Sel, &all),
            r.rms_db(Grain::Lamax, &all),
            r.rms_db(Grain::La, &all)
        );
        if per_flyover {
            for f in &r.table.flyovers {
                let this = |id: &str| id == f.id;
                let d = &f.description[..f.description.find(" (").unwrap_or(f.description.len())];
                let e: Vec<f64> = r
                    .table
                    .grain(Grain::Sel)
                    .filter(|s| this(&r.table.flyovers[s.flyover as usize].id))
                    .map(|s| s.error_db())
                    .collect();
                let st = error_statistics(&e);
                let mean_of = |v: Variable| {
                    let Some(c) = r.table.column(v) else {
                        return f64::NAN;
                    };
                    let x: Vec<f64> = r
                        .table
                        .grain(Grain::La)
                        .filter(|s| this(&r.table.flyovers[s.flyover as usize].id))
                        .map(|s| s.value(c))
                        .filter(|x| x.is_finite())
                        .collect();
                    x.iter().sum::<f64>() / x.len().max(1) as f64
                };
                println!(
                    "    {} SEL rms {:5.2} dB mean {:+6.2} dB  alpha {:+5.1} CT {:.5} mu {:.3} \
                     keydist {:.2} outside {:.2}  {d}",
                    f.id,
                    st.rms_db,
                    st.mean_db,
                    mean_of(Variable::AlphaTpp),
                    mean_of(Variable::ThrustCoefficient),
                    mean_of(Variable::AdvanceRatio),
                    mean_of(Variable::KeyDistance),
                    mean_of(Variable::OutsideHull),
                );
            }
        }
        for s in &r.skipped {
            println!("    skipped {}: {}", s.id, s.reason);
        }
        print_attribution(&r, Grain::Sel);
        print_attribution(&r, Grain::La);
    }
}
