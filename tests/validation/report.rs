//! The report: summary.json fields, report.html with every figure, and the figures
//! decoding in headless Chromium. Without /usr/bin/chromium the browser checks are skipped
//! with a note naming the test, unless HEMIPRINT_REQUIRE_CHROMIUM is set: then they fail
//! (`.ci/run` installs Chromium and sets the variable).

use super::loo::{OffsetPredictor, constant_campaign};
use hemiprint::effects::EffectList;
use hemiprint::report::{HtmlFigure, write_html, write_validation_report};
use hemiprint::validation::{
    AttributionOptions, Grain, LooOptions, LooResult, Summary, compare, run_loo, summarise,
};
use std::path::Path;
use std::process::Command;

const CHROMIUM: &str = "/usr/bin/chromium";

/// Whether the browser checks of `test` can run: true when Chromium is installed. When it
/// is not, `test` fails if HEMIPRINT_REQUIRE_CHROMIUM is set, and is otherwise reported as
/// skipped on stderr.
fn chromium_available(test: &str) -> bool {
    if Path::new(CHROMIUM).exists() {
        return true;
    }
    assert!(
        std::env::var_os("HEMIPRINT_REQUIRE_CHROMIUM").is_none(),
        "{test}: HEMIPRINT_REQUIRE_CHROMIUM is set but {CHROMIUM} is absent"
    );
    eprintln!(
        "SKIPPED {test}: {CHROMIUM} is absent, the browser check did not run \
         (set HEMIPRINT_REQUIRE_CHROMIUM to make this a failure; .ci/run installs it)"
    );
    false
}

/// The DOM of `file` after load, from headless Chromium (call after `chromium_available`).
fn dump_dom(file: &Path) -> String {
    let profile = tempfile::tempdir().unwrap();
    let out = Command::new(CHROMIUM)
        .args([
            "--headless",
            "--no-sandbox",
            "--disable-gpu",
            "--disable-quic",
            "--no-first-run",
            "--disable-background-networking",
            "--disable-component-update",
            "--disable-sync",
            "--virtual-time-budget=10000",
        ])
        .arg(format!("--user-data-dir={}", profile.path().display()))
        .arg("--dump-dom")
        .arg(format!("file://{}", file.display()))
        .output()
        .expect("run chromium");
    assert!(
        out.status.success(),
        "chromium: {}",
        String::from_utf8_lossy(&out.stderr)
    );
    String::from_utf8_lossy(&out.stdout).to_string()
}

/// The three validated flyovers of the constant campaign (their options), leave-one-out
/// with the seed effects, and its summary.
fn three_flyovers() -> (LooOptions, LooResult, Summary) {
    let campaign = constant_campaign();
    let options = LooOptions {
        flights: vec!["S001".into(), "S003".into(), "S004".into()],
        ..LooOptions::default()
    };
    let a = run_loo(campaign, &EffectList::seed(), &OffsetPredictor, &options).unwrap();
    let summary = summarise(
        &a,
        &campaign.name,
        Grain::La,
        &AttributionOptions::default(),
        &hemiprint::validation::DiagnosisOptions::default(),
        None,
    )
    .unwrap();
    (options, a, summary)
}

#[test]
fn report_html_opens_in_chromium_with_every_figure_loaded() {
    let campaign = constant_campaign();
    let (options, a, mut summary) = three_flyovers();
    let b_effects = EffectList::parse("seed,-ground-reflection").unwrap();
    let b = run_loo(campaign, &b_effects, &OffsetPredictor, &options).unwrap();
    let attribution = AttributionOptions::default();
    summary.comparison = Some(compare(&a, &b, Grain::La, 5, &attribution).unwrap());
    let dir = tempfile::tempdir().unwrap();
    let files = write_validation_report(dir.path(), &summary, &a, Some(&b)).unwrap();
    let html = dir.path().join("report.html");
    assert!(files.contains(&html));
    let figures: Vec<_> = files
        .iter()
        .filter(|f| f.extension().is_some_and(|e| e == "png"))
        .collect();
    // The diagnosis's three partial-residual curves, the LA(t) of the three worst flyovers,
    // LA(t), SEL maps, three cell maps, bands, over time, key distance, 5 curves,
    // before/after.
    assert_eq!(figures.len(), 20, "{figures:?}");
    let name = |f: &std::path::PathBuf| f.file_name().unwrap().to_string_lossy().to_string();
    assert!(name(figures[0]).starts_with("diagnosis_01_"));
    assert_eq!(
        figures
            .iter()
            .filter(|f| name(f).starts_with("worst_"))
            .count(),
        3
    );
    for f in &figures {
        let bytes = std::fs::read(f).unwrap();
        assert_eq!(&bytes[..8], b"\x89PNG\r\n\x1a\n", "{}", f.display());
    }
    let text = std::fs::read_to_string(&html).unwrap();
    assert_eq!(text.matches("<img class=\"figure\"").count(), figures.len());
    assert!(
        !text.contains("src=\"figures/"),
        "the report must embed its figures"
    );
    // The same list on both sides of the comparison: the ratio is exactly 1.
    let c = summary.comparison.as_ref().unwrap();
    assert_eq!(c.common_flyovers, 3);
    assert!(c.overall.iter().all(|r| (r.rms_ratio - 1.0).abs() < 1e-12));
    if chromium_available("report_html_opens_in_chromium_with_every_figure_loaded") {
        let dom = dump_dom(&html);
        assert_eq!(
            dom.matches("data-loaded=\"yes\"").count(),
            figures.len(),
            "{}",
            &dom[..dom.len().min(2000)]
        );
        assert!(!dom.contains("data-loaded=\"no\""));
        assert!(dom.contains(&format!("data-figures-loaded=\"{}\"", figures.len())));
    }
}

#[test]
fn chromium_check_sees_a_figure_that_does_not_decode() {
    if !chromium_available("chromium_check_sees_a_figure_that_does_not_decode") {
        return;
    }
    let dir = tempfile::tempdir().unwrap();
    let bad = dir.path().join("bad.png");
    std::fs::write(&bad, b"\x89PNG\r\n\x1a\nnot a png at all").unwrap();
    let html = dir.path().join("bad.html");
    write_html(
        &html,
        "t",
        "i",
        &[],
        &[HtmlFigure {
            file: bad,
            caption: "broken".into(),
        }],
    )
    .unwrap();
    let dom = dump_dom(&html);
    assert!(dom.contains("data-loaded=\"no\""), "{dom}");
    assert!(dom.contains("data-figures-loaded=\"0\""));
}

#[test]
fn the_between_flights_contrast_is_drawn_per_flight_when_the_test_ran() {
    let (_, a, mut summary) = three_flyovers();
    let d = summary.diagnosis.as_mut().expect("a diagnosis");
    // Three flyovers are too few for the test (at least four): nothing is drawn.
    assert!(d.between_flights.is_none());
    d.between_flights = Some(hemiprint::validation::BetweenFlights {
        attribute: "ground-type".into(),
        classes: vec![("grass".into(), 20), ("concrete".into(), 15)],
        flights: 3,
        interaction_rms_db: 0.5,
        random_split_rms_db: 0.1,
        contrast_sd_db: 1.0,
        random_contrast_sd_db: 0.2,
        excess_db: 0.98,
        p_value: 0.001,
        significant: true,
        per_flight: vec![
            ("S001".into(), 1.0),
            ("S003".into(), -1.0),
            ("S004".into(), 0.0),
        ],
    });
    let dir = tempfile::tempdir().unwrap();
    let files = write_validation_report(dir.path(), &summary, &a, None).unwrap();
    let figure = dir.path().join("figures/between_flights.png");
    assert!(files.contains(&figure), "{files:?}");
    assert_eq!(&std::fs::read(&figure).unwrap()[..4], b"\x89PNG");
    let html = std::fs::read_to_string(dir.path().join("report.html")).unwrap();
    assert!(html.contains("A change between flights at one class of microphones"));
}
