//! The chapter's figures as tests, each with the issue's tolerance, on the chapter's
//! apartment (`WorldConfig::default()`) and at the Monte-Carlo sizes `chapter_figures`
//! reports (`FigureSetup::default()`), except where a test says otherwise. Run them in
//! release mode: `cargo test --release --test figures_chapter`.

#![cfg(not(target_arch = "wasm32"))] // native only: `wasm-pack test` builds every test target for wasm32

use ekf_slam::filter::consistency::mean_chi2_band;
use ekf_slam::filter::Linearization;
use ekf_slam::labs::figures::{self, F4Setup, FigureSetup, F5_GATES, F6_COUNTS};
use ekf_slam::sim::WorldConfig;

fn world() -> WorldConfig {
    WorldConfig::default()
}

#[test]
fn f1_the_ablation_claims_millimetres_and_misses_by_decimetres() {
    let setup = FigureSetup::default();
    let f = figures::f1(&world(), setup.f1_seeds).unwrap();
    assert!(f.seeds >= 20);
    assert_eq!(f.steps, world().steps_per_lap(), "F1 is read after exactly one lap");
    assert!((0.10..=0.22).contains(&f.honest_claim_m), "honest claim {}", f.honest_claim_m);
    assert!((0.8..=3.0).contains(&f.honest_ratio()), "honest RMSE/claim {}", f.honest_ratio());
    assert!(f.ablated_claim_m < 0.02, "ablated claim {}", f.ablated_claim_m);
    assert!(f.ablated_ratio() > 15.0, "ablated RMSE/claim {}", f.ablated_ratio());
    // The mechanism: cutting the threads shrinks the claim and grows the error.
    assert!(f.ablated_claim_m < f.honest_claim_m / 5.0 && f.ablated_rmse_m > f.honest_rmse_m);
}

#[test]
fn f2_the_map_floors_after_two_laps() {
    let f = figures::f2(&world(), FigureSetup::default().f2_seeds).unwrap();
    assert_eq!(f.west.len(), 4);
    assert_eq!(f.east.len(), 4);
    for &(b, sx, sy) in &f.west {
        assert!((0.050..=0.070).contains(&sx) && (0.050..=0.070).contains(&sy), "west beacon {b}: σ = ({sx}, {sy})");
    }
    assert!((0.20..=0.32).contains(&f.east_cross_sigma_m), "east cross σ {}", f.east_cross_sigma_m);
    // D4: no landmark beats the prior σ₀ = 0.05 m of the frame it is expressed in.
    assert!(f.west_sigma_min_m >= 0.05);
}

#[test]
fn f3_the_loop_closure_collapses_the_pose_sigma() {
    let f = figures::f3(&world(), 10).unwrap();
    assert_eq!(f.factors.len(), 10);
    assert!(f.factors.iter().all(|x| x.is_finite()), "every seed closes the loop: {:?}", f.factors);
    assert!(f.collapse_factor >= 3.5, "collapse {} ({:?})", f.collapse_factor, f.factors);
    // The closure happens on the first lap's return straight, not at the start.
    let lap = world().steps_per_lap();
    assert!(f.closure_steps.iter().all(|&s| s > lap / 2 && s < lap), "{:?}", f.closure_steps);
}

#[test]
fn f4_short_loops_stay_inside_the_band_and_long_loops_leave_it() {
    let setup = F4Setup::default();
    let f = figures::f4(&world(), setup).unwrap();
    assert_eq!(f.band, mean_chi2_band(40, 3, 0.95));
    assert!((f.band.0 - 2.289).abs() < 1e-3 && (f.band.1 - 3.805).abs() < 1e-3, "{:?}", f.band);
    assert!(f.short_loop_inside_fraction >= 0.95, "4 m loop inside {:?}", f.short_inside_by_batch);
    assert!(f.long_loop_last_third_mean > 3.805, "30 m loop last third {:?}", f.long_last_third_by_batch);
    assert!(
        f.shortest_leaving_loop_m > setup.short_loop_m && f.shortest_leaving_loop_m <= setup.long_loop_m,
        "shortest leaving loop {} ({:?})",
        f.shortest_leaving_loop_m,
        f.shortest_by_batch
    );
    // A single run's band is far wider than the 40-run band (exercise 5).
    assert!(f.single_band.1 - f.single_band.0 > 5.0 * (f.band.1 - f.band.0));
}

#[test]
fn f5_gates_fail_in_a_u_and_the_provisional_list_stops_clutter() {
    let setup = FigureSetup::default();
    let f = figures::f5(&world(), setup.f5_seeds, &F5_GATES, setup.f5_clutter_rate, setup.f5_clutter_steps).unwrap();
    assert!(f.seeds >= 20);
    let d = &f.duplicates_by_gate;
    let w = &f.wrong_associations_by_gate;
    assert!(d[0] > d[1] && d[0] > d[2] && d[0] > d[3], "duplicates by gate {d:?}");
    assert!(w[3] > w[0] && w[3] > w[1] && w[3] > w[2], "wrong associations by gate {w:?}");
    assert!(
        f.false_landmarks_with_provisional * 5.0 <= f.false_landmarks_without_provisional,
        "false landmarks with {} / without {}",
        f.false_landmarks_with_provisional,
        f.false_landmarks_without_provisional
    );
    assert!(f.false_landmarks_without_provisional > 1.0, "clutter must actually make false landmarks");
}

#[test]
fn f6_an_update_writes_every_entry_and_a_prediction_a_strip() {
    let mut ticks = 0.0;
    let mut clock = move || {
        ticks += 1.0;
        ticks
    };
    let f = figures::f6(&F6_COUNTS, &mut clock).unwrap();
    for p in &f.points {
        let n = p.landmarks as u64;
        assert_eq!(p.dim as u64, 3 + 2 * n);
        assert_eq!(p.entries_per_update, (3 + 2 * n).pow(2), "N = {n}");
        assert_eq!(p.entries_per_prediction, 9 + 12 * n, "N = {n}");
        // The caller's clock is what times the updates: one tick before, one after.
        assert_eq!(p.ms_per_update, 1.0 / p.updates as f64);
    }
}

#[test]
fn f7_better_linearization_keeps_the_filter_inside_the_band() {
    // On the loop where the standard filter leaves the band (F4's exercise 5), the same
    // 20 batches of 40 runs with first-estimates and right-invariant filters.
    let setup = FigureSetup::default();
    let f = figures::f7(
        &world(),
        F4Setup { batches: setup.f7_batches, sweep_batches: 9, ..setup.f4 },
        20.0,
        (24.0, 60.0, setup.f7_sweep_step_m),
    )
    .unwrap();
    let std = f.variant(Linearization::Standard).unwrap();
    let fej = f.variant(Linearization::FirstEstimates).unwrap();
    let inv = f.variant(Linearization::RightInvariant).unwrap();
    assert!(std.last_third_mean_nees > f.band.1, "standard {:?}", std.last_third_by_batch);
    assert!(inv.inside_fraction >= 0.90, "invariant inside {:?}", inv.inside_by_batch);
    assert!(fej.excess() <= 0.5 * std.excess(), "FEJ {} vs standard {}", fej.excess(), std.excess());
    // Both exits beat the standard filter batch by batch, on the same seeds.
    for b in 0..f.batches {
        assert!(inv.last_third_by_batch[b] < std.last_third_by_batch[b], "batch {b}");
        assert!(fej.last_third_by_batch[b] < std.last_third_by_batch[b], "batch {b}");
    }
    // Exercise 8: the invariant filter's residue — it too leaves on a longer loop.
    assert!(f.invariant_leaving_loop_m > 20.0 && f.invariant_leaving_loop_m <= 60.0, "{:?}", f.invariant_sweep_nees);
    let last = f.invariant_sweep_nees.last().unwrap();
    assert_eq!(last.0, f.invariant_leaving_loop_m);
    assert!(
        last.1 > f.band.1 && f.invariant_sweep_nees[..f.invariant_sweep_nees.len() - 1].iter().all(|p| p.1 <= f.band.1)
    );
}

#[test]
fn every_row_of_the_table_passes_and_the_json_has_the_issue_keys() {
    // The table's pass flags are computed from the same numbers as the tests above;
    // this checks that the table (what the README shows) agrees with them.
    let mut clock = || 0.0;
    let small = FigureSetup {
        f1_seeds: 20,
        f2_seeds: 20,
        f3_seeds: 10,
        // F7 drives the loop F4's sweep finds, so the sweep keeps its full batch count.
        f4: F4Setup { batches: 5, ..F4Setup::default() },
        f5_seeds: 20,
        ..FigureSetup::default()
    };
    let figs = figures::compute(&world(), &small, &mut clock).unwrap();
    let json = figs.to_json();
    for key in [
        "\"F1\":{",
        "\"F2\":{",
        "\"F3\":{",
        "\"F4\":{",
        "\"F5\":{",
        "\"F6\":{",
        "\"F7\":{",
        "\"rightInvariant\":{",
        "\"firstEstimates\":{",
        "\"last_third_mean_nees\":",
        "\"inside_fraction\":",
        "\"invariant_leaving_loop_m\":",
        "\"honest_claim_m\":",
        "\"honest_rmse_m\":",
        "\"ablated_claim_m\":",
        "\"ablated_rmse_m\":",
        "\"west_sigma_m\":",
        "\"east_cross_sigma_m\":",
        "\"collapse_factor\":",
        "\"band\":[",
        "\"short_loop_inside_fraction\":",
        "\"long_loop_last_third_mean\":",
        "\"shortest_leaving_loop_m\":",
        "\"duplicates_by_gate\":[",
        "\"wrong_associations_by_gate\":[",
        "\"false_landmarks_with_provisional\":",
        "\"false_landmarks_without_provisional\":",
        "\"entries_per_update\":[361,17161,265225]",
        "\"entries_per_prediction\":[105,777,3081]",
        "\"rows\":[",
    ] {
        assert!(json.contains(key), "missing {key} in {json}");
    }
    let failed: Vec<_> = figs.rows().into_iter().filter(|r| !r.pass).collect();
    assert!(failed.is_empty(), "{failed:#?}");
}
