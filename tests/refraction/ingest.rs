//! Ingest with `wind-refraction`: samples whose path the model flags as an acoustic shadow
//! are not back-propagated into the hemispheres (`src/database/ingest.rs`, "Shadow rule").

use crate::util;
use hemiprint::campaign::read_campaign;
use hemiprint::database::{IngestOptions, campaign_flow_resistivities, ingest_flights};
use hemiprint::domain::Wind;
use hemiprint::effects::{EffectList, PropagationSetup};
use hemiprint::flight::Trajectory;
use hemiprint::propagation::PathGeometry;

/// The foreign fixture campaign (tracks from 1.7 km out, microphones 60-400 m off the
/// overflight point) with every flight put in a strong sheared wind and an ISA lapse, so
/// that the model's rays leave the far upwind microphones in a shadow. The measured levels
/// are unchanged: the test is about which samples ingest uses, not about their values.
fn windy_campaign() -> hemiprint::campaign::Campaign {
    let mut c = read_campaign(&util::data("foreign-campaign"))
        .unwrap()
        .campaign;
    for f in &mut c.flights {
        f.wind = Wind {
            speed_m_s: 12.0,
            from_deg: 90.0,
            reference_height_m: 10.0,
            shear_exponent: 0.35,
        };
        f.atmosphere.temperature_lapse_k_per_m = -0.0065;
    }
    c
}

#[test]
fn ingest_leaves_out_the_samples_in_the_model_shadow_and_counts_them() {
    let campaign = windy_campaign();
    let options = IngestOptions::default();
    // Straight rays never flag a shadow: nothing is left out.
    let straight = ingest_flights(&campaign, &EffectList::seed(), &options).unwrap();
    assert!(straight.iter().all(|p| p.shadow_samples == 0));
    let effects = EffectList::parse("seed,wind-refraction").unwrap();
    let parts = ingest_flights(&campaign, &effects, &options).unwrap();
    let dropped: usize = parts.iter().map(|p| p.shadow_samples).sum();
    let stored: usize = parts
        .iter()
        .flat_map(|p| &p.hemispheres)
        .map(|h| h.samples.len())
        .sum();
    assert!(
        dropped > 0 && stored > 0,
        "dropped {dropped}, stored {stored}"
    );
    // Every stored sample's path, recomputed independently of ingest's loop, is lit; and
    // the stored instants do hold shadowed microphones (the rule had something to do).
    let grounds = campaign_flow_resistivities(&campaign);
    let mut shadowed_at_stored_instants = 0usize;
    for part in &parts {
        let flight = campaign.flight(&part.record.id).unwrap();
        let setup = PropagationSetup {
            bands: &campaign.bands,
            atmosphere: &flight.atmosphere,
            wind: &flight.wind,
            flow_resistivities_kpa_s_m2: &grounds,
        };
        let propagator = effects.propagator(&setup).unwrap();
        let trajectory = Trajectory::from_track(&flight.track).unwrap();
        for h in &part.hemispheres {
            let state = trajectory.state_at(h.t_s);
            for (m, mic) in campaign.microphones.iter().enumerate() {
                let path = PathGeometry::new(
                    state.position_m,
                    state.velocity_m_s,
                    mic.position_m(),
                    mic.height_m,
                    mic.ground.flow_resistivity_kpa_s_m2(),
                );
                let shadow = propagator.terms(&path).ray.shadow;
                let stored = h.samples.iter().any(|s| s.mic as usize == m);
                assert!(
                    !(shadow && stored),
                    "flight {} t {:.2} s microphone {}: a shadowed sample was stored",
                    part.record.id,
                    h.t_s,
                    mic.id
                );
                shadowed_at_stored_instants += shadow as usize;
            }
        }
    }
    assert!(shadowed_at_stored_instants > 0);
}
