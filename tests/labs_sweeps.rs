//! The exercises' long computations: the seed pool (exercise 4) and the loop lab's
//! default seed, the NEES band arithmetic and readouts (exercise 5) and the loop-length
//! sweep, the gate sweep (exercise 6) and the clutter sweep (exercise 7) — their
//! acceptance numbers at the defaults, their agreement with the labs they run, and that
//! stepping them in chunks changes no bit. Run in release mode:
//! `cargo test --release --test labs_sweeps`.

use ekf_slam::filter::consistency::mean_chi2_band;
use ekf_slam::labs::{
    self, chapter, default_loop_seed, first_seed_showing_the_chapter, lap_shows_the_chapter, nees_band,
    runs_for_band_fraction, ClaimAndError, ClutterSweep, ClutterSweepConfig, GateSweep, GateSweepConfig, LoopConfig,
    LoopLab, LoopLengthSweep, LoopLengthSweepConfig, LoopSweep, NeesConfig, NeesLab, NeesStats, PoisonedConfig,
    PoisonedWeb, SeedLap, SeedPool, SeedPoolConfig, Spread, SweepStop, LIST_HELPS_FACTOR,
};
use ekf_slam::sim::WorldConfig;
use ekf_slam::SlamError;

fn is_invalid<T>(r: Result<T, SlamError>, field: &str) -> bool {
    matches!(r, Err(SlamError::InvalidConfig { field: f, .. }) if f == field)
}

/// Runs `advance` with budget `budget` until it reports progress 1, checking the progress
/// never falls; returns the number of calls. (The callers check `is_done` after.)
fn drive(mut advance: impl FnMut(usize) -> f64, budget: usize) -> usize {
    let mut last = 0.0;
    let mut calls = 0;
    while last < 1.0 {
        let p = advance(budget);
        assert!(p >= last, "progress fell from {last} to {p}");
        last = p;
        calls += 1;
        assert!(calls < 10_000_000, "no progress");
    }
    calls
}

/// One seed's lap, straight from the loop lab: (claimed σ, RMSE) after `frames` frames.
fn loop_lap(seed: u64, diagonal_only: bool, frames: usize) -> (f64, f64) {
    let mut lab = LoopLab::new(LoopConfig { seed, diagonal_only, ..LoopConfig::default() }).unwrap();
    let s = lab.step(frames);
    (s.claimed_map_sigma_m, s.map_rmse_m)
}

// ------------------------------------------------------------------ exercise 4

#[test]
fn the_seed_pool_shows_the_chapters_lesson_pooled_over_twenty_seeds() {
    let pool = SeedPool::run(SeedPoolConfig::default()).unwrap();
    assert_eq!((pool.seeds_total, pool.per_seed.len(), pool.laps), (20, 20, 2));
    let lap1 = pool.pooled[0];
    assert_eq!((lap1.lap, lap1.seeds), (1, 20));
    // The chapter's numbers after one lap, pooled: the honest filter on the wrong side of
    // honest, the diagonal-only one far surer than it should be (each in the chapter's
    // range or, where the world misses it, on its lesson's floor).
    assert!(chapter::HONEST.ratio.meets_floor(lap1.honest.ratio), "{lap1:?}");
    assert!(chapter::ABLATED.ratio.meets_floor(lap1.ablated.ratio), "{lap1:?}");
    // The ablation shrinks the claim and grows the error, at both laps.
    for p in &pool.pooled {
        assert!(p.ablated.claimed_sigma_m < p.honest.claimed_sigma_m / 5.0, "{p:?}");
        assert!(p.ablated.map_rmse_m > p.honest.map_rmse_m, "{p:?}");
    }
    // F1 is this pool's first lap, bit for bit.
    let f1 = ekf_slam::labs::figures::f1(&WorldConfig::default(), 20).unwrap();
    assert_eq!(f1.honest_claim_m, lap1.honest.claimed_sigma_m);
    assert_eq!(f1.ablated_rmse_m, lap1.ablated.map_rmse_m);
    assert_eq!(f1.honest_ratio(), lap1.honest.ratio);
    // Each seed's numbers are its loop lab's, at the lap ends, and the pool is their RMS.
    let lap = pool.steps_per_lap;
    for r in [&pool.per_seed[0], &pool.per_seed[13]] {
        for (k, l) in r.laps.iter().enumerate() {
            assert_eq!(l.step, (k + 1) * lap);
            assert_eq!((l.honest.claimed_sigma_m, l.honest.map_rmse_m), loop_lap(r.seed, false, l.step));
            assert_eq!((l.ablated.claimed_sigma_m, l.ablated.map_rmse_m), loop_lap(r.seed, true, l.step));
        }
    }
    let rms =
        |f: fn(&labs::SeedLap) -> f64| (pool.per_seed.iter().map(|r| f(&r.laps[1]).powi(2)).sum::<f64>() / 20.0).sqrt();
    assert!((pool.pooled[1].honest.map_rmse_m - rms(|l| l.honest.map_rmse_m)).abs() < 1e-15);
}

#[test]
fn the_seed_pool_in_chunks_and_seed_by_seed_gives_the_same_bits() {
    let config = SeedPoolConfig { first_seed: 5, seeds: 3, laps: 2, ..SeedPoolConfig::default() };
    let whole = SeedPool::run(config.clone()).unwrap();
    let mut chunked = SeedPool::new(config.clone()).unwrap();
    let calls = drive(|b| chunked.advance(b).unwrap(), 137);
    assert!(chunked.is_done());
    assert!(calls > 20);
    assert_eq!(chunked.result(), whole);
    let mut by_seed = SeedPool::new(config).unwrap();
    for k in 1..=3 {
        by_seed.step_seed().unwrap();
        assert_eq!(by_seed.seeds_done(), k, "one seed per call");
        assert_eq!(by_seed.result().pooled[0].seeds, k);
    }
    assert!(by_seed.is_done());
    assert_eq!(by_seed.result(), whole);
    assert_eq!(whole.per_seed.iter().map(|r| r.seed).collect::<Vec<_>>(), [5, 6, 7]);
}

#[test]
fn the_loop_labs_default_seed_is_the_smallest_that_shows_the_chapters_numbers() {
    let seed = default_loop_seed();
    assert_eq!(LoopConfig::default().seed, seed);
    let lap = WorldConfig::default().steps_per_lap();
    let seed_lap = |s| {
        let (hc, he) = loop_lap(s, false, lap);
        let (ac, ae) = loop_lap(s, true, lap);
        SeedLap { lap: 1, step: lap, honest: ClaimAndError::new(hc, he), ablated: ClaimAndError::new(ac, ae) }
    };
    // Its one lap, straight from the loop lab, lands every number the chapter prints in
    // its range or, where the world misses the range, on its lesson's floor.
    let l = seed_lap(seed);
    for (printed, ours) in [(chapter::HONEST, l.honest), (chapter::ABLATED, l.ablated)] {
        assert!(printed.claimed_sigma_m.meets_floor(ours.claimed_sigma_m), "seed {seed}: {ours:?}");
        assert!(printed.map_rmse_m.meets_floor(ours.map_rmse_m), "seed {seed}: {ours:?}");
        assert!(printed.ratio.meets_floor(ours.ratio), "seed {seed}: {ours:?}");
    }
    // No smaller seed does.
    for s in 1..seed {
        assert!(!lap_shows_the_chapter(&seed_lap(s)), "seed {s} shows the chapter's numbers too");
    }
    assert_eq!(first_seed_showing_the_chapter(&WorldConfig::default(), seed).unwrap(), Some(seed));
    assert_eq!(first_seed_showing_the_chapter(&WorldConfig::default(), seed - 1).unwrap(), None);
    // A lap just outside one floor fails the rule: below the honest claim's, above the
    // diagonal-only RMSE's (whose floor is its range).
    for (k, nudge) in [0.999, 1.001].iter().enumerate() {
        let mut off = l;
        let c = if k == 0 { chapter::HONEST.claimed_sigma_m.floor_lo } else { chapter::ABLATED.map_rmse_m.floor_hi };
        if k == 0 {
            off.honest = ClaimAndError::new(c * nudge, off.honest.map_rmse_m);
        } else {
            off.ablated = ClaimAndError::new(off.ablated.claimed_sigma_m, c * nudge);
        }
        assert!(!lap_shows_the_chapter(&off), "{off:?}");
    }
}

#[test]
fn the_seed_pool_refuses_a_bad_config() {
    let c = SeedPoolConfig::default();
    assert!(is_invalid(SeedPool::new(SeedPoolConfig { seeds: 0, ..c.clone() }), "seeds"));
    assert!(is_invalid(SeedPool::new(SeedPoolConfig { laps: 11, ..c.clone() }), "laps"));
    assert!(is_invalid(SeedPool::new(SeedPoolConfig { first_seed: u64::MAX, ..c.clone() }), "first_seed"));
    let world = WorldConfig { speed: -1.0, ..WorldConfig::default() };
    assert!(is_invalid(SeedPool::new(SeedPoolConfig { world, ..c }), "speed"));
}

// ------------------------------------------------------------------ exercise 5

#[test]
fn runs_for_half_the_band_come_from_the_chi2_quantiles() {
    let width = |m: usize| {
        let (lo, hi) = nees_band(m, 0.95).unwrap();
        hi - lo
    };
    assert_eq!(nees_band(40, 0.95).unwrap(), mean_chi2_band(40, 3, 0.95));
    for (runs, p, fraction) in [(40, 0.95, 0.5), (40, 0.99, 0.5), (10, 0.95, 0.25), (160, 0.95, 0.5)] {
        let m = runs_for_band_fraction(runs, p, fraction).unwrap();
        let w = |m: usize| {
            let (lo, hi) = mean_chi2_band(m, 3, p);
            hi - lo
        };
        assert!(w(m) <= fraction * w(runs), "{runs} → {m}");
        assert!(w(m - 1) > fraction * w(runs), "{runs} → {m}: one fewer would do");
        // Close to the 1/√M law, which the χ² skew shifts a little.
        let law = runs as f64 / (fraction * fraction);
        assert!((m as f64 - law).abs() < 0.05 * law, "{runs} → {m} vs {law}");
    }
    assert_eq!(runs_for_band_fraction(40, 0.95, 1.0).unwrap(), 40);
    assert!(width(160) < width(40) / 1.9);
    assert!(is_invalid(runs_for_band_fraction(0, 0.95, 0.5), "runs"));
    assert!(is_invalid(runs_for_band_fraction(40, 1.0, 0.5), "probability"));
    assert!(is_invalid(runs_for_band_fraction(40, 0.95, 0.01), "fraction"));
    assert!(is_invalid(nees_band(labs::MAX_RUNS + 1, 0.95), "runs"));
}

#[test]
fn nees_stats_read_a_curve_by_one_rule() {
    let band = (2.0, 4.0);
    // Nine steps: inside at steps 1, 2 and 5; the last third (steps 7–9) all outside.
    let mean = [3.0, 3.5, 5.0, 6.0, 2.5, 9.0, 8.0, 1.0, 7.0];
    let single = [1.0, 3.0, 10.0];
    let s = NeesStats::of(&mean, &single, band, (0.5, 9.5));
    assert_eq!(s.last_inside_step, Some(5));
    assert!(s.stays_out);
    assert_eq!(s.inside_fraction, 3.0 / 9.0);
    assert_eq!(s.last_third_mean, (8.0 + 1.0 + 7.0) / 3.0);
    assert_eq!(s.overall_mean, mean.iter().sum::<f64>() / 9.0);
    assert_eq!((s.single_inside_fraction, s.single_inside_mean_band), (2.0 / 3.0, 1.0 / 3.0));
    // One step of the last third inside: not out to stay.
    let mut back = mean;
    back[7] = 3.0;
    let s = NeesStats::of(&back, &single, band, (0.5, 9.5));
    assert!(!s.stays_out);
    assert_eq!(s.last_inside_step, Some(8));
    // Under three steps there is no last third to stay out in.
    let s = NeesStats::of(&[9.0, 9.0], &[], band, band);
    assert!(!s.stays_out && s.last_third_mean.is_nan() && s.last_inside_step.is_none());
}

#[test]
fn the_nees_snapshot_carries_the_pages_readouts() {
    let mut lab = NeesLab::new(NeesConfig { runs: 6, laps: 0.5, seed: 3, ..NeesConfig::default() }).unwrap();
    lab.advance(usize::MAX);
    let s = lab.snapshot();
    let m = lab.mean_nees();
    let n = m.len();
    let band = (s.band[0], s.band[1]);
    let third = &m[n - n / 3..];
    assert_eq!(s.stats.last_third_mean, third.iter().sum::<f64>() / third.len() as f64);
    assert_eq!(s.stats.overall_mean, m.iter().sum::<f64>() / n as f64);
    let inside = |v: f64, b: (f64, f64)| v >= b.0 && v <= b.1;
    assert_eq!(s.stats.last_inside_step, m.iter().rposition(|&v| inside(v, band)).map(|i| i + 1));
    assert_eq!(s.stats.stays_out, third.iter().all(|&v| !inside(v, band)));
    let single = lab.single_run_nees();
    let frac = |b| single.iter().filter(|&&v| inside(v, b)).count() as f64 / single.len() as f64;
    assert_eq!(s.stats.single_inside_fraction, frac((s.single_band[0], s.single_band[1])));
    assert_eq!(s.stats.single_inside_mean_band, frac(band));
    assert_eq!(s.runs_for_half_band, runs_for_band_fraction(6, 0.95, 0.5).unwrap());
    // MAX_RUNS admits the 160 runs of a band half as wide as 40's.
    assert!(labs::MAX_RUNS >= runs_for_band_fraction(40, 0.95, 0.5).unwrap());
}

fn small_sweep(stop: SweepStop) -> LoopLengthSweepConfig {
    LoopLengthSweepConfig {
        sweep: LoopSweep { from_m: 4.0, to_m: 28.0, step_m: 12.0 },
        runs: 8,
        laps: 1.5,
        batches: 3,
        stop,
        ..LoopLengthSweepConfig::default()
    }
}

#[test]
fn the_loop_length_sweep_is_its_batches_read_by_the_nees_rule() {
    let r = LoopLengthSweep::run(small_sweep(SweepStop::Never)).unwrap();
    assert_eq!(r.points.iter().map(|p| p.loop_length_m).collect::<Vec<_>>(), [4.0, 16.0, 28.0]);
    assert_eq!(r.band, [mean_chi2_band(8, 3, 0.95).0, mean_chi2_band(8, 3, 0.95).1]);
    for p in &r.points {
        assert_eq!(p.seeds, [1, 2, 3]);
        for (b, &seed) in p.seeds.iter().enumerate() {
            // Each batch is the NEES lab run straight through.
            let world = WorldConfig { straight_length_m: p.loop_length_m, ..WorldConfig::default() };
            let mut lab =
                NeesLab::new(NeesConfig { world, runs: 8, laps: 1.5, seed, ..NeesConfig::default() }).unwrap();
            lab.advance(usize::MAX);
            let s = lab.stats();
            assert_eq!(p.last_third_mean.values[b], s.last_third_mean);
            assert_eq!(p.inside_fraction.values[b], s.inside_fraction);
            if s.stays_out
                && r.points.iter().take_while(|q| q.loop_length_m < p.loop_length_m).all(|q| q.stays_out == 0)
            {
                assert_eq!(r.shortest_by_batch[b].map(|l| l <= p.loop_length_m), Some(true));
            }
        }
        assert_eq!(p.stays_out_fraction, p.stays_out as f64 / 3.0);
    }
    // The answer is the median of the batches' shortest (a batch that never left counts
    // as longest), and the curve's reading the first median above the band.
    let mut shortest: Vec<f64> = r.shortest_by_batch.iter().map(|s| s.unwrap_or(f64::INFINITY)).collect();
    shortest.sort_by(f64::total_cmp);
    assert_eq!(r.shortest_leaving_loop_m, Some(shortest[1]).filter(|s| s.is_finite()));
    assert_eq!(
        r.median_leaving_loop_m,
        r.points.iter().find(|p| p.last_third_mean.median > r.band[1]).map(|p| p.loop_length_m)
    );
    // The short loop stays inside in every batch; the long one leaves in some.
    assert_eq!(r.points[0].stays_out, 0, "{:?}", r.points);
    assert!(r.points[2].stays_out > 0 && r.points[2].last_third_mean.median > r.points[0].last_third_mean.median);
    // Stopped per batch (F4's way) the answer is the same, and each batch runs up to its
    // first leaving loop only.
    let per_batch = LoopLengthSweep::run(small_sweep(SweepStop::PerBatch)).unwrap();
    assert_eq!(per_batch.shortest_by_batch, r.shortest_by_batch);
    assert_eq!(per_batch.shortest_leaving_loop_m, r.shortest_leaving_loop_m);
    let cells = |x: &labs::LoopLengthSweepResult| x.points.iter().map(|p| p.seeds.len()).sum::<usize>();
    let lengths = [4.0, 16.0, 28.0];
    let expected: usize = r
        .shortest_by_batch
        .iter()
        .map(|s| s.map_or(lengths.len(), |l| lengths.iter().position(|&x| x == l).unwrap() + 1))
        .sum();
    assert_eq!(cells(&per_batch), expected);
    // Stopped at the first median above the band (F7's way), it ends there.
    let median = LoopLengthSweep::run(small_sweep(SweepStop::MedianAbove)).unwrap();
    assert_eq!(median.points.last().map(|p| p.loop_length_m), r.median_leaving_loop_m);
}

#[test]
fn the_loop_length_sweep_in_chunks_gives_the_same_bits() {
    let whole = LoopLengthSweep::run(small_sweep(SweepStop::Never)).unwrap();
    let mut s = LoopLengthSweep::new(small_sweep(SweepStop::Never)).unwrap();
    drive(|b| s.advance(b).unwrap(), 5003);
    assert!(s.is_done());
    assert_eq!(s.result(), whole);
    let bad = |c: LoopLengthSweepConfig| LoopLengthSweep::new(c);
    assert!(is_invalid(bad(LoopLengthSweepConfig { batches: 0, ..small_sweep(SweepStop::Never) }), "batches"));
    let empty = LoopSweep { from_m: 10.0, to_m: 4.0, step_m: 2.0 };
    assert!(is_invalid(bad(LoopLengthSweepConfig { sweep: empty, ..small_sweep(SweepStop::Never) }), "sweep"));
    let negative = LoopSweep { from_m: -2.0, to_m: 4.0, step_m: 2.0 };
    assert!(bad(LoopLengthSweepConfig { sweep: negative, ..small_sweep(SweepStop::Never) }).is_err());
}

// ------------------------------------------------------------------ exercises 6 and 7

#[test]
fn the_gate_sweep_draws_the_u_duplicates_left_wrong_associations_right() {
    let r = GateSweep::run(GateSweepConfig::default()).unwrap();
    assert!(r.seeds >= 10);
    let gates: Vec<f64> = r.points.iter().map(|p| p.gate).collect();
    for g in [3.0, 5.99, 9.21, 20.0] {
        assert!(gates.contains(&g), "{gates:?}");
    }
    let argmax = |f: fn(&labs::GatePoint) -> f64| {
        (0..r.points.len()).max_by(|&a, &b| f(&r.points[a]).total_cmp(&f(&r.points[b]))).unwrap()
    };
    // The acceptance: duplicates highest at the smallest gate, wrong associations
    // at the largest.
    assert_eq!(
        argmax(|p| p.duplicates.mean),
        0,
        "{:?}",
        r.points.iter().map(|p| p.duplicates.mean).collect::<Vec<_>>()
    );
    assert_eq!(argmax(|p| p.wrong.mean), r.points.len() - 1);
    // Each seed's counts are its poisoned web's after three laps without clutter.
    let p = &r.points[3];
    let mut web =
        PoisonedWeb::new(PoisonedConfig { seed: 4, gate: p.gate, ..GateSweepConfig::exercise_base() }).unwrap();
    let s = web.step(r.steps);
    assert_eq!(r.steps, 3 * WorldConfig::default().steps_per_lap());
    assert_eq!(
        (p.duplicates.values[3], p.wrong.values[3], p.false_landmarks.values[3]),
        (s.duplicates as f64, s.wrong_associations as f64, s.false_landmarks as f64)
    );
    assert_eq!(p.duplicates, Spread::of(p.duplicates.values.clone()));
}

#[test]
fn the_gate_sweep_takes_a_base_config_and_steps_in_chunks() {
    let base = PoisonedConfig { use_log_det: false, ..GateSweepConfig::exercise_base() };
    let config = GateSweepConfig { base: base.clone(), gates: vec![3.0, 20.0], seeds: 2, first_seed: 7, laps: 1 };
    let whole = GateSweep::run(config.clone()).unwrap();
    let mut s = GateSweep::new(config.clone()).unwrap();
    drive(|b| s.advance(b).unwrap(), 211);
    assert!(s.is_done());
    assert_eq!(s.result(), whole);
    // The base reaches every run: the metric here, and the seeds from first_seed.
    let mut web = PoisonedWeb::new(PoisonedConfig { seed: 8, gate: 20.0, ..base }).unwrap();
    assert_eq!(whole.points[1].wrong.values[1], web.step(whole.steps).wrong_associations as f64);
    assert!(is_invalid(GateSweep::new(GateSweepConfig { gates: vec![], ..config.clone() }), "gates"));
    assert!(is_invalid(GateSweep::new(GateSweepConfig { gates: vec![3.0, -1.0], ..config.clone() }), "gate"));
    assert!(is_invalid(GateSweep::new(GateSweepConfig { seeds: 0, ..config }), "seeds"));
}

#[test]
fn the_clutter_sweep_finds_where_the_list_stops_helping() {
    let r = ClutterSweep::run(ClutterSweepConfig::default()).unwrap();
    assert!(r.seeds >= 10);
    // The acceptance: with the list below without at every clutter rate above 0.
    assert!(r.with_below_without);
    for p in r.points.iter().filter(|p| p.clutter_rate > 0.0) {
        assert!(p.with.mean < p.without.mean, "{p:?}");
        assert_eq!(p.reduction, p.without.mean / p.with.mean);
    }
    // The rule: the first rate above 0 where the list no longer halves them; the sweep
    // stops there, and every rate before it is at least halved.
    let at = r.list_stops_helping_at.expect("the default sweep reaches the turn");
    let (last, before) = r.points.split_last().unwrap();
    assert_eq!(last.clutter_rate, at);
    assert!(last.reduction < LIST_HELPS_FACTOR);
    assert!(before.iter().filter(|p| p.clutter_rate > 0.0).all(|p| p.reduction >= LIST_HELPS_FACTOR), "{before:?}");
    // The turn: the list keeps clutter out at low rates (a tenfold cut at 0.5) but not at high ones.
    let half = r.points.iter().find(|p| p.clutter_rate == 0.5).unwrap();
    assert!(half.reduction > 5.0, "{half:?}");
    // A seed's count is its web's.
    let mut web = PoisonedWeb::new(PoisonedConfig {
        seed: 2,
        provisional: false,
        world: WorldConfig { clutter_rate: half.clutter_rate, ..WorldConfig::default() },
        ..PoisonedConfig::default()
    })
    .unwrap();
    assert_eq!(half.without.values[1], web.step(500).false_landmarks as f64);
}

#[test]
fn the_clutter_sweep_steps_in_chunks_and_refuses_a_bad_config() {
    let config = ClutterSweepConfig {
        rates: vec![0.0, 1.0, 3.0],
        seeds: 2,
        steps: 150,
        stop_when_list_stops_helping: false,
        ..ClutterSweepConfig::default()
    };
    let whole = ClutterSweep::run(config.clone()).unwrap();
    assert_eq!(whole.points.len(), 3, "no early stop");
    let mut s = ClutterSweep::new(config.clone()).unwrap();
    drive(|b| s.advance(b).unwrap(), 97);
    assert!(s.is_done());
    // Debug prints the shortest round-trip form of every number (and NaN, which the
    // clutter-free rate's 0 / 0 reduction is, as itself).
    assert_eq!(format!("{:?}", s.result()), format!("{whole:?}"));
    assert!(whole.points[0].reduction.is_nan());
    assert!(is_invalid(ClutterSweep::new(ClutterSweepConfig { rates: vec![-1.0], ..config.clone() }), "clutter_rate"));
    assert!(is_invalid(ClutterSweep::new(ClutterSweepConfig { steps: 0, ..config }), "steps"));
}
