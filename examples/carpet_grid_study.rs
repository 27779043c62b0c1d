//! The grid-spacing study behind `footprint::carpet::DEFAULT_GRID_STEP_DEG` (THEORY.md
//! section 8 §4, "Measured accuracy against the per-path form"): the tabulated carpet
//! kernel against the exact per-path predictor for the example approach
//! (`examples/approach_6deg_decel.toml`) on the shipped default database, 0.5 s emission
//! step, 31 x 15 points over its carpet, at emission-grid steps of 1°, 2° and 3°. Prints
//! the LA differences per path (inside the directivity coverage and all paths within 40 dB
//! of the point's LAmax), the SEL and LAmax differences per point, and the largest
//! difference of a point's outside-direction fraction; then the EPNL of the tabulated kernel
//! against the exact kernel's.
//!
//! `cargo run --release --example carpet_grid_study` (a few minutes on 2 cores). The
//! comparison is the one the test
//! `tabulated_carpet_matches_the_exact_predictor_on_the_default_database` asserts on a
//! coarser case (`tests/footprint/carpet_compare.rs`).

#[path = "../tests/footprint/carpet_compare.rs"]
mod carpet_compare;

fn main() {
    for step in [1.0, 2.0, 3.0] {
        let t0 = std::time::Instant::now();
        let c = carpet_compare::compare(0.5, 31, 15, step);
        println!(
            "grid {step} deg: {} interior paths, LA worst {:.3} rms {:.4} dB; all {} paths: \
             worst {:.3} rms {:.4}; SEL worst {:.3} mean {:.4}; LAmax worst {:.3} mean {:.4} \
             (points mostly from measured directions: {:.3}); outside-direction fraction worst difference {:.3} ({:.1} s)",
            c.paths,
            c.worst_la_db,
            c.rms_la_db,
            c.all_paths,
            c.all_worst_la_db,
            c.all_rms_la_db,
            c.worst_sel_db,
            c.mean_sel_db,
            c.worst_lamax_db,
            c.mean_lamax_db,
            c.worst_lamax_covered_db,
            c.worst_outside_fraction,
            t0.elapsed().as_secs_f64()
        );
    }
    let (differences, mean) = carpet_compare::compare_epnl(0.5, 31, 15);
    let (points, worst) = (
        differences.len(),
        differences.last().copied().unwrap_or(f64::NAN),
    );
    let median = differences.get(points / 2).copied().unwrap_or(f64::NAN);
    println!(
        "EPNL from the tabulated band histories against the exact kernel: {points} points, \
         median {median:.3} dB, worst {worst:.3} dB, mean {mean:+.4} dB"
    );
}
