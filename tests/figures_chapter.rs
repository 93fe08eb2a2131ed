//! The chapter's figures as tests, on the chapter's apartment (`WorldConfig::default()`)
//! at the Monte-Carlo sizes the README reports (`FigureSetup::default()`), computed
//! once for every test here. Run them in release mode:
//! `cargo test --release --test figures_chapter`.
//!
//! Every row of the figure table must meet its target: the targets are the table's
//! own data (`ekf_slam::labs::figures::table`), so the README and this test cannot
//! disagree. The README's section must be what these figures render to. The other
//! tests check the mechanisms behind the numbers, which the table does not show.

use std::sync::OnceLock;

use ekf_slam::filter::Linearization;
use ekf_slam::labs::figures::{self, readme, FigureSetup, FigureTable, Figures};
use ekf_slam::labs::{self, ClutterSweep, ClutterSweepConfig, GateSweep, GateSweepConfig};
use ekf_slam::sim::WorldConfig;

/// The figures of the README, with F6 timed by a clock that ticks 1 ms per read.
fn figs() -> &'static Figures {
    static F: OnceLock<Figures> = OnceLock::new();
    F.get_or_init(|| {
        let mut ticks = 0.0;
        let mut clock = move || {
            ticks += 1.0;
            ticks
        };
        figures::compute(&WorldConfig::default(), &FigureSetup::default(), &mut clock).unwrap()
    })
}

#[test]
fn every_row_of_the_table_meets_its_target() {
    let rows = figs().rows();
    for f in ["F1", "F2", "F3", "F4", "F5", "F6", "F7"] {
        assert!(rows.iter().any(|r| r.figure == f), "{f} has no row");
    }
    let failed: Vec<String> = rows
        .iter()
        .filter(|r| !r.pass())
        .map(|r| format!("{} {}: ours {} ({:?}), target {}", r.figure, r.quantity, r.ours, r.measured, r.target_text()))
        .collect();
    assert!(failed.is_empty(), "rows that miss their target:\n{}", failed.join("\n"));
    assert!(figs().all_pass());
}

#[test]
fn the_readme_section_is_what_the_figures_give() {
    let path = std::path::Path::new(env!("CARGO_MANIFEST_DIR")).join("README.md");
    let text = std::fs::read_to_string(&path).unwrap();
    let current = readme::current_section(&text)
        .unwrap_or_else(|| panic!("README.md lacks the {} … {} markers", readme::BEGIN, readme::END));
    let fresh = figs().readme_section();
    if current != fresh {
        let (line, (was, now)) = current
            .lines()
            .zip(fresh.lines())
            .enumerate()
            .find(|(_, (a, b))| a != b)
            .unwrap_or((current.lines().count().min(fresh.lines().count()), ("(end)", "(end)")));
        panic!(
            "README.md's figures section is out of date; regenerate it with `{}`.\n\
             First difference, line {} of the section:\n  README:  {was}\n  figures: {now}",
            readme::REGENERATE,
            line + 1
        );
    }
}

#[test]
fn f1_cutting_the_threads_shrinks_the_claim_and_grows_the_error() {
    let f = &figs().f1;
    assert_eq!(f.steps, WorldConfig::default().steps_per_lap(), "F1 is read after exactly one lap");
    assert!(f.ablated_claim_m < f.honest_claim_m / 5.0, "{f:?}");
    assert!(f.ablated_rmse_m > f.honest_rmse_m, "{f:?}");
}

#[test]
fn the_seed_beside_the_pooled_numbers_is_the_loop_labs_default() {
    // F1 names the first seed of its pool whose lap shows the chapter's numbers: the loop
    // lab's default seed, whose own numbers F2 and F3 show beside theirs.
    let f = figs();
    let seed = f.f1.default_seed.expect("a seed of F1's pool shows the chapter's lap");
    assert_eq!(seed, labs::default_loop_seed());
    let lap = f.f1.default_seed_lap.unwrap();
    assert!(labs::lap_shows_the_chapter(&lap));
    let ours = |figure: &str| f.rows().into_iter().filter(|r| r.figure == figure).map(|r| r.ours).collect::<Vec<_>>();
    assert!(ours("F1")[1..].iter().all(|o| o.contains(&format!("(seed {seed}: "))), "{:?}", ours("F1"));
    let i = seed as usize - 1;
    assert!(
        ours("F2")[0].contains(&format!("seed {seed}: {:.3}", f.f2.west_sigma_mean_by_seed[i])),
        "{:?}",
        ours("F2")
    );
    assert!(ours("F2")[1].contains(&format!("seed {seed}: {:.3}", f.f2.east_cross_sigma_by_seed[i])));
    assert!(ours("F3")[0].contains(&format!("seed {seed}: {:.2}", f.f3.factors[i])), "{:?}", ours("F3"));
    // F2's per-seed means average to its pooled one (up to rounding).
    let west: f64 = f.f2.west_sigma_mean_by_seed.iter().sum::<f64>() / f.f2.seeds as f64;
    assert!((west - f.f2.west_sigma_mean_m).abs() < 1e-12, "{west} vs {}", f.f2.west_sigma_mean_m);
}

#[test]
fn f2_every_beacon_is_mapped_in_its_cluster() {
    let f = &figs().f2;
    assert_eq!(f.west.len(), 4, "{:?}", f.west);
    assert_eq!(f.east.len(), 4, "{:?}", f.east);
    let beacons = &WorldConfig::default().beacons;
    assert!(f.west.iter().all(|w| beacons[w.beacon][0] < figures::CLUSTER_SPLIT_X));
    assert!(f.east.iter().all(|e| beacons[e.beacon][0] >= figures::CLUSTER_SPLIT_X));
}

#[test]
fn f3_every_seed_closes_the_loop_in_its_first_lap_after_a_long_blind_stretch() {
    let f = &figs().f3;
    assert_eq!(f.factors.len(), f.seeds);
    assert!(f.factors.iter().all(|x| x.is_finite()), "every seed closes the loop: {:?}", f.factors);
    let lap = WorldConfig::default().steps_per_lap();
    assert!(f.closure_steps.iter().all(|&s| s > lap / 2 && s <= lap), "{:?}", f.closure_steps);
    // The re-sighted landmark had gone unmeasured for at least F3_BLIND_STEPS frames, and
    // no re-sighting can have waited longer than the frames since the lap began.
    for (&blind, &at) in f.frames_without_west.iter().zip(&f.closure_steps) {
        assert!(blind >= figures::F3_BLIND_STEPS && blind < at, "{blind} frames before frame {at}");
    }
}

#[test]
fn f4_a_single_run_band_is_far_wider_than_the_m_run_band() {
    // Exercise 5: one run cannot tell a consistent filter from an inconsistent one.
    let f = &figs().f4;
    assert!(f.single_band.1 - f.single_band.0 > 5.0 * (f.band.1 - f.band.0), "{:?} vs {:?}", f.single_band, f.band);
    assert_eq!(f.short_inside_by_batch.len(), f.setup.batches);
    assert_eq!(f.shortest_by_batch.len(), f.setup.sweep_batches);
}

#[test]
fn f5_clutter_makes_false_landmarks_without_the_list() {
    let f = &figs().f5;
    assert!(f.false_landmarks_without_provisional > 1.0, "{f:?}");
    assert_eq!(f.duplicates_by_gate.len(), figures::F5_GATES.len());
}

#[test]
fn f5_is_the_exercises_sweeps() {
    // The gate rows are exercise 6's sweep at F5's gates and seeds, and the clutter
    // sweep row is exercise 7's default sweep: the numbers a page's sweeps show.
    let f = &figs().f5;
    let gates =
        GateSweep::run(GateSweepConfig { gates: figures::F5_GATES.to_vec(), seeds: f.seeds, ..Default::default() })
            .unwrap();
    assert_eq!(gates.points.iter().map(|p| p.duplicates.mean).collect::<Vec<_>>(), f.duplicates_by_gate);
    assert_eq!(gates.points.iter().map(|p| p.wrong.mean).collect::<Vec<_>>(), f.wrong_associations_by_gate);
    assert_eq!(gates.points.iter().map(|p| p.landmarks.mean).collect::<Vec<_>>(), f.landmarks_by_gate);
    assert_eq!(gates.points.iter().map(|p| p.unmapped_beacons.mean).collect::<Vec<_>>(), f.unmapped_beacons_by_gate);
    // Without clutter every landmark is a beacon's first or a duplicate, run by run:
    // landmarks = beacons − unmapped + duplicates (every beacon is seen in three laps).
    for p in &gates.points {
        for ((n, u), d) in p.landmarks.values.iter().zip(&p.unmapped_beacons.values).zip(&p.duplicates.values) {
            assert_eq!(*n, f.beacons as f64 - u + d, "γ = {}", p.gate);
        }
    }
    let sweep = ClutterSweep::run(ClutterSweepConfig::default()).unwrap();
    assert_eq!(f.clutter_sweep_seeds, sweep.seeds);
    assert_eq!(sweep.points.iter().map(|p| p.clutter_rate).collect::<Vec<_>>(), f.clutter_sweep_rates);
    assert_eq!(sweep.points.iter().map(|p| p.with.mean).collect::<Vec<_>>(), f.false_landmarks_with_by_rate);
    assert_eq!(sweep.points.iter().map(|p| p.without.mean).collect::<Vec<_>>(), f.false_landmarks_without_by_rate);
    assert_eq!(sweep.list_stops_helping_at, Some(f.list_stops_helping_at));
    // With the list below without at every clutter rate above 0.
    assert!(sweep.with_below_without);
}

#[test]
fn f6_an_update_writes_every_entry_and_a_prediction_a_strip() {
    let f = &figs().f6;
    assert_eq!(f.points.iter().map(|p| p.landmarks).collect::<Vec<_>>(), figures::F6_COUNTS);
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
fn f7_both_exits_beat_the_standard_filter_batch_by_batch() {
    let f = &figs().f7;
    let std = f.variant(Linearization::Standard).unwrap();
    let fej = f.variant(Linearization::FirstEstimates).unwrap();
    let inv = f.variant(Linearization::RightInvariant).unwrap();
    // F7 drives the loop F4's exercise 5 found.
    assert_eq!(f.loop_length_m, figs().f4.shortest_leaving_loop_m);
    assert_eq!(std.last_third_by_batch.len(), f.batches);
    // The same seeds per batch: the invariant filter wins on each of them, not only in the
    // median. First estimates win on at least nine batches in ten: they fix each Jacobian
    // at a landmark's first estimate, and a batch whose first estimates are poor (the
    // calibrated honest filter is "the wrong side of honest", its error twice its claim)
    // can linearize worse than the standard filter does.
    let mut fej_wins = 0;
    for b in 0..f.batches {
        assert!(inv.last_third_by_batch[b] < std.last_third_by_batch[b], "batch {b}");
        fej_wins += usize::from(fej.last_third_by_batch[b] < std.last_third_by_batch[b]);
    }
    assert!(10 * fej_wins >= 9 * f.batches, "first estimates win on {fej_wins} of {} batches", f.batches);
    // Exercise 8: the sweep stops at the first loop whose median leaves the band.
    let (last, before) = f.invariant_sweep_nees.split_last().unwrap();
    assert!(f.invariant_leaving_loop_m <= f.invariant_sweep.to_m, "{:?}", f.invariant_sweep_nees);
    assert_eq!(last.loop_length_m, f.invariant_leaving_loop_m);
    assert!(last.last_third_mean_nees > f.band.1);
    assert!(before.iter().all(|p| p.last_third_mean_nees <= f.band.1), "{:?}", f.invariant_sweep_nees);
}

#[test]
fn the_json_holds_every_figure_and_the_table() {
    let figs = figs();
    let json: serde_json::Value = serde_json::from_str(&figs.to_json()).unwrap();
    for key in ["world", "F1", "F2", "F3", "F4", "F5", "F6", "F7"] {
        assert!(json[key].is_object(), "missing {key}");
    }
    assert_eq!(json["F1"]["honest_claim_m"].as_f64(), Some(figs.f1.honest_claim_m));
    assert_eq!(json["F4"]["band"][1].as_f64(), Some(figs.f4.band.1));
    assert_eq!(json["F7"]["variants"][2]["linearization"], "rightInvariant");
    let updates: Vec<u64> =
        json["F6"]["points"].as_array().unwrap().iter().map(|p| p["entriesPerUpdate"].as_u64().unwrap()).collect();
    assert_eq!(updates, [361, 17161, 265225]);
    let rows = json["rows"].as_array().unwrap();
    assert_eq!(rows.len(), figs.rows().len());
    for (j, r) in rows.iter().zip(figs.rows()) {
        assert_eq!(j["target"], r.target_text().as_str());
        assert_eq!(j["pass"], r.pass());
    }
    assert_eq!(json["all_pass"], true);
}

/// A clock that ticks 1 ms per read.
fn ticks() -> impl FnMut() -> f64 {
    let mut t = 0.0;
    move || {
        t += 1.0;
        t
    }
}

#[test]
fn the_figure_table_in_chunks_fills_its_rows_figure_by_figure_and_ends_as_one_run_does() {
    // At the quick sizes (the full ones are what the other tests run through `compute`).
    let world = WorldConfig::default();
    let whole = FigureTable::new(&world, FigureSetup::quick()).unwrap().run_to_end(&mut ticks()).unwrap();
    let mut table = FigureTable::new(&world, FigureSetup::quick()).unwrap();
    assert!(table.is_quick());
    let mut clock = ticks();
    let (mut last, mut calls, mut seen) = (0.0, 0, Vec::new());
    while !table.is_done() {
        let p = table.advance(40_000, &mut clock).unwrap();
        assert!(p >= last && (p < 1.0 || table.is_done()), "{last} → {p}");
        last = p;
        calls += 1;
        let done = table.figures_done();
        if done.len() > seen.len() {
            // Rows appear with their figure, in the table's order.
            let figures: Vec<&str> = table.rows().iter().map(|r| r.figure).collect();
            assert!(figures.iter().all(|f| done.contains(f)), "{figures:?} vs {done:?}");
            assert!(figures.windows(2).all(|w| w[0] <= w[1]));
            seen = done;
        }
    }
    assert_eq!(last, 1.0);
    assert!(calls > 50, "{calls} calls: the table advanced in chunks");
    assert_eq!(seen, figures::FIGURE_NAMES);
    let stepped = table.figures().unwrap();
    assert_eq!(stepped.rows(), whole.rows(), "chunking changed a figure");
    // The quick table has the full table's rows, at other sizes (and numbers).
    let full = figs().rows();
    assert_eq!(stepped.rows().len(), full.len());
    assert!(stepped.rows().iter().zip(&full).all(|(q, f)| q.figure == f.figure));
    assert_ne!(stepped.f4.long_last_third_by_batch.len(), figs().f4.long_last_third_by_batch.len());
    assert!(!FigureTable::new(&world, FigureSetup::default()).unwrap().is_quick());
}

#[test]
fn a_printed_number_passes_in_its_range_or_on_its_lessons_floor_and_fails_below_both() {
    use ekf_slam::labs::chapter;
    use ekf_slam::labs::figures::table::{Measured, Row};
    // The honest claim: range [0.12, 0.18], floor [0.10, 0.20].
    let p = chapter::HONEST.claimed_sigma_m;
    assert!(p.has_floor() && p.floor_lo < p.lo && p.hi < p.floor_hi, "{p:?}");
    let target = f1_target(&p);
    let row = |x: f64| Row::new("F1", "q", "c", String::new(), Measured::Value(x), target.clone());
    for (x, pass) in [(0.15, true), (0.19, true), (0.105, true), (0.21, false), (0.09, false), (f64::NAN, false)] {
        assert_eq!(row(x).pass(), pass, "{x}: {}", row(x).target_text());
        assert_eq!(p.meets_floor(x), pass, "{x}");
    }
    assert!(!p.contains(0.19), "0.19 is outside the chapter's range, on the floor only");
    // A number without a floor is its range alone.
    let rmse = chapter::HONEST.map_rmse_m;
    assert!(!rmse.has_floor());
    assert_eq!(f1_target(&rmse).to_string(), "[0.29, 0.43]");
}

/// F1's target of a printed number, as its rows build it.
fn f1_target(p: &ekf_slam::labs::chapter::Printed) -> ekf_slam::labs::figures::table::Target {
    ekf_slam::labs::figures::printed_target(p)
}
