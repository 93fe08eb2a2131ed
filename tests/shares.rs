//! Every long runner split across workers: built for shard k of K of its candidate cells
//! (K = 1 … 8), each share run in chunks on its own, and the partial results merged by the
//! runner's one merge give the one-worker run's result bit for bit (compared as serde
//! JSON, which prints every f64 in its shortest round-trip form). The configs are small,
//! but each reaches the rules that decide as they go — the clutter sweep's stop, a
//! loop-length sweep's skipped batches and early stops, F7's loop from F4 — so the shards
//! compute cells the one-worker run never needs, and the merge drops them. Run in release
//! mode: `cargo test --release --test shares`.

use ekf_slam::filter::Linearization;
use ekf_slam::labs::figures::{F4Setup, FigureSetup, FigureTable, FigureTableMerge, LoopSweep};
use ekf_slam::labs::{
    ClutterSweep, ClutterSweepConfig, GateSweep, GateSweepConfig, LoopLengthSweep, LoopLengthSweepConfig, NeesConfig,
    NeesLab, NeesMonteCarlo, NeesMonteCarloMerge, SeedPool, SeedPoolConfig, SeedPoolMerge, Share, SweepStop,
    WorldConfig,
};
use ekf_slam::SlamError;

/// An odd budget, so that chunks end inside cells and across them.
const BUDGET: usize = 777;

fn json<T: serde::Serialize>(v: &T) -> String {
    serde_json::to_string(v).expect("results serialize")
}

fn is_invalid<T>(r: Result<T, SlamError>, field: &str) -> bool {
    matches!(r, Err(SlamError::InvalidConfig { field: f, .. }) if f == field)
}

/// For every K in 1..=8: runs the K shards of `$runner`'s cells, merges their results in
/// reverse order (each shard's result halfway through merged first, then in full), and
/// compares with the one-worker run. Evaluates to the one-worker result.
macro_rules! shards_give_the_one_worker_bits {
    ($runner:ident, $config:expr) => {{
        let config = $config;
        let one = $runner::run(config.clone()).unwrap();
        let cells = $runner::cells(config.clone()).unwrap();
        for of in 1..=8 {
            let mut halfway = Vec::new();
            let mut whole = Vec::new();
            for k in 0..of {
                let mut share = $runner::share(config.clone(), &Share::Shard { k, of }).unwrap();
                assert_eq!(share.indices(), (k..cells).step_by(of).collect::<Vec<_>>());
                let mut last = 0.0;
                while !share.is_done() {
                    let p = share.advance(BUDGET).unwrap();
                    assert!(p >= last && (p < 1.0 || share.is_done()), "share progress {last} → {p}");
                    last = p;
                    if halfway.len() == k && p >= 0.5 {
                        halfway.push(share.result());
                    }
                }
                if halfway.len() == k {
                    halfway.push(share.result());
                }
                assert_eq!(share.result().cells.len(), share.indices().len(), "every cell of the share ran");
                whole.push(share.result());
            }
            let partials: Vec<_> = halfway.into_iter().rev().chain(whole.into_iter().rev()).collect();
            let merged = $runner::merge(config.clone(), &partials).unwrap();
            assert_eq!(json(&merged), json(&one), "{} in {of} shards", stringify!($runner));
        }
        one
    }};
}

#[test]
fn seed_pool_shards_merge_to_the_one_worker_pool() {
    let config = SeedPoolConfig { seeds: 3, laps: 2, first_seed: 5, ..SeedPoolConfig::default() };
    let one = shards_give_the_one_worker_bits!(SeedPool, config);
    assert_eq!(one.per_seed.len(), 3);
}

/// A loop-length sweep small enough to run eight times over, long enough that one batch
/// stays out before the last length (10, 18, 26, 34 m; 3 batches of 5 runs of 2 laps).
fn small_sweep(stop: SweepStop) -> LoopLengthSweepConfig {
    LoopLengthSweepConfig {
        sweep: LoopSweep { from_m: 10.0, to_m: 34.0, step_m: 8.0 },
        runs: 5,
        laps: 2.0,
        batches: 3,
        stop,
        ..LoopLengthSweepConfig::default()
    }
}

#[test]
fn loop_length_sweep_shards_merge_to_the_one_worker_sweep_under_every_stop_rule() {
    let never = shards_give_the_one_worker_bits!(LoopLengthSweep, small_sweep(SweepStop::Never));
    assert_eq!(never.points.len(), 4);
    // The merge applied the rules: a batch that stayed out is not run again…
    let per_batch = shards_give_the_one_worker_bits!(LoopLengthSweep, small_sweep(SweepStop::PerBatch));
    let out = per_batch.shortest_by_batch.iter().filter(|s| s.is_some()).count();
    assert!(out > 0 && per_batch.points.last().unwrap().seeds.len() < 3, "{:?}", per_batch.points);
    // …and the sweep ends after the first length whose median is above the band.
    let median = shards_give_the_one_worker_bits!(LoopLengthSweep, small_sweep(SweepStop::MedianAbove));
    assert!(median.points.len() < 4, "{} lengths", median.points.len());
}

#[test]
fn gate_sweep_shards_merge_to_the_one_worker_sweep() {
    let config = GateSweepConfig { gates: vec![3.0, 20.0], seeds: 3, laps: 1, ..GateSweepConfig::default() };
    let one = shards_give_the_one_worker_bits!(GateSweep, config);
    assert_eq!(one.points.len(), 2);
}

#[test]
fn clutter_sweep_shards_merge_to_the_one_worker_sweep_stopped_where_the_list_stops_helping() {
    let config = ClutterSweepConfig { rates: vec![0.5, 6.0, 12.0, 16.0], seeds: 2, steps: 150, ..Default::default() };
    let one = shards_give_the_one_worker_bits!(ClutterSweep, config);
    // The shards ran 16 per frame too; the merge stopped at 12, as the one worker did.
    assert_eq!(one.list_stops_helping_at, Some(12.0));
    assert_eq!(one.points.len(), 3);
}

#[test]
fn nees_monte_carlo_shards_merge_to_the_nees_labs_curves_and_summary() {
    for linearization in [Linearization::Standard, Linearization::RightInvariant] {
        let config = NeesConfig { runs: 7, laps: 1.0, seed: 3, linearization, ..NeesConfig::default() };
        let one = shards_give_the_one_worker_bits!(NeesMonteCarlo, config.clone());
        // The lab that runs the M runs in lockstep, as the chart's Monte Carlo did.
        let mut lab = NeesLab::new(config).unwrap();
        lab.step(usize::MAX);
        assert_eq!(json(&one.mean_nees), json(&lab.mean_nees()));
        assert_eq!(json(&one.single_run_nees), json(&lab.single_run_nees()));
        assert_eq!(json(&one.snapshot), json(&lab.snapshot()));
        assert_eq!(one.runs_done, 7);
    }
}

#[test]
fn a_merge_refuses_what_it_cannot_use_and_names_what_it_lacks() {
    let config = SeedPoolConfig { seeds: 2, laps: 1, ..SeedPoolConfig::default() };
    let run = |share: Share| {
        let mut s = SeedPool::share(config.clone(), &share).unwrap();
        while !s.is_done() {
            s.advance(BUDGET).unwrap();
        }
        s.result()
    };
    let first = run(Share::Cells(vec![3, 0]));
    let rest = run(Share::Cells(vec![1, 2]));
    // A cell missing: named.
    let e = SeedPool::merge(config.clone(), std::slice::from_ref(&first));
    assert!(matches!(e, Err(SlamError::InvalidConfig { field: "partial", ref reason }) if reason.contains("cell 1")));
    // Another config's cells, another runner's, a tampered output: refused, nothing taken.
    let mut m = SeedPoolMerge::new(config.clone()).unwrap();
    m.add(&first).unwrap();
    let before = json(&m.result());
    assert_eq!(m.waiting_for(), Some(1));
    let other =
        SeedPool::share(SeedPoolConfig { seeds: 3, ..config.clone() }, &Share::Cells(vec![1])).unwrap().result();
    let mut renamed = rest.clone();
    renamed.runner = "gateSweep".into();
    let mut tampered = rest.clone();
    tampered.cells[0].output.marks[0].map_rmse_m += 1e-12;
    let mut shifted = rest.clone();
    shifted.cells[0].output.marks[0].step += 1;
    for bad in [other, renamed, shifted] {
        assert!(is_invalid(m.add(&bad), "partial"));
        assert_eq!(json(&m.result()), before);
    }
    m.add(&rest).unwrap();
    assert!(is_invalid(m.add(&tampered), "partial"), "a cell given twice must give the same output");
    assert!(m.is_done());
    assert_eq!(json(&m.result()), json(&SeedPool::run(config.clone()).unwrap()));
    // A share of no cell, of a cell twice, or shard k ≥ K: refused when built.
    for bad in [Share::Cells(vec![4]), Share::Cells(vec![0, 0]), Share::Shard { k: 2, of: 2 }] {
        assert!(is_invalid(SeedPool::share(config.clone(), &bad), "share"));
    }
}

#[test]
fn a_merge_asks_for_the_slow_cells_first_and_for_cells_past_a_stop_last() {
    // Every length is run: the longest loops first.
    let never = small_sweep(SweepStop::Never);
    let m = ekf_slam::labs::LoopLengthSweepMerge::new(never).unwrap();
    let w = m.wanted();
    assert_eq!(w.len(), 12);
    assert!(w[..3].iter().all(|i| i / 3 == 3), "{w:?}: the 34 m batches first");
    // Whether the sweep reaches a rate is decided at the one before: rate by rate.
    let m = ekf_slam::labs::ClutterSweepMerge::new(ClutterSweepConfig::default()).unwrap();
    let w = m.wanted();
    let seeds = ClutterSweepConfig::default().seeds;
    assert!(w.windows(2).all(|p| p[0] / (2 * seeds) <= p[1] / (2 * seeds)), "{w:?}");
    // A Monte Carlo's runs cost alike: in order; progress moves with cells under way.
    let mut m = NeesMonteCarloMerge::new(NeesConfig { runs: 4, ..NeesConfig::default() }).unwrap();
    assert_eq!(m.wanted(), [0, 1, 2, 3]);
    assert_eq!(m.progress(), 0.0);
    m.set_running(2, Some(500));
    assert!(m.progress() > 0.0 && m.progress() < 1.0);
}

/// A figure table small enough to run eight times over, reaching every rule that decides
/// as it goes: the clutter sweep stops before its last rates, a batch of F4's sweep stays
/// out before its last length, and exercise 8's sweep stops after its first length.
fn tiny_table() -> FigureSetup {
    FigureSetup {
        f1_seeds: 2,
        f2_seeds: 2,
        f3_seeds: 2,
        f4: F4Setup {
            runs: 5,
            laps: 2.0,
            batches: 2,
            short_loop_m: 4.0,
            long_loop_m: 30.0,
            sweep: LoopSweep { from_m: 10.0, to_m: 34.0, step_m: 8.0 },
            sweep_batches: 3,
        },
        f5_seeds: 2,
        f5_clutter_rate: 0.5,
        f5_clutter_steps: 60,
        f5_clutter_sweep_seeds: 1,
        f7_batches: 2,
        f7_sweep_to_m: 54.0,
        f7_sweep_step_m: 8.0,
    }
}

/// A clock that ticks 1 ms per read (F6's times, the same in every share).
fn ticks() -> impl FnMut() -> f64 {
    let mut t = 0.0;
    move || {
        t += 1.0;
        t
    }
}

fn run_table_share(
    world: &WorldConfig,
    f7_loop: Option<f64>,
    cells: Vec<usize>,
) -> ekf_slam::labs::figures::FigureTablePartial {
    let mut s = FigureTable::share(world, tiny_table(), f7_loop, &Share::Cells(cells)).unwrap();
    let mut clock = ticks();
    while !s.is_done() {
        s.advance(BUDGET, &mut clock).unwrap();
    }
    s.result()
}

#[test]
fn figure_table_shards_merge_to_the_one_worker_table_in_two_rounds() {
    let world = WorldConfig::default();
    let one = FigureTable::new(&world, tiny_table()).unwrap().run_to_end(&mut ticks()).unwrap();
    // What decides as it goes did decide early: the merge must drop what the shards ran past it.
    assert!(one.f5.clutter_sweep_rates.len() < ekf_slam::labs::CLUTTER_SWEEP_RATES.len());
    assert!(one.f7.invariant_sweep_nees.len() < 3);
    assert!(one.f4.shortest_by_batch.iter().any(|s| s.is_finite()));
    let first_round = FigureTable::cells(&world, tiny_table()).unwrap();
    for of in 1..=8 {
        let mut merge = FigureTableMerge::new(&world, tiny_table()).unwrap();
        assert_eq!(merge.cells(), first_round);
        // F1–F6: every candidate, sharded.
        for k in 0..of {
            merge.add(&run_table_share(&world, None, (k..first_round).step_by(of).collect())).unwrap();
        }
        assert!(!merge.is_done());
        assert_eq!(merge.current_figure(), Some("F7"));
        let at = merge.f7_loop_m().expect("F4 is merged: F7's loop is known");
        assert_eq!(at, one.f7.loop_length_m);
        // F7: its candidates, at the loop F4 gave, sharded.
        let all = merge.cells();
        assert!(all > first_round);
        for k in 0..of {
            merge.add(&run_table_share(&world, Some(at), (first_round + k..all).step_by(of).collect())).unwrap();
        }
        assert!(merge.is_done(), "{of} shards");
        assert_eq!(merge.figures().unwrap().to_json(), one.to_json(), "{of} shards");
        assert_eq!(merge.rows(), one.rows().as_slice());
    }
    // F7's cells computed at another loop are refused.
    let mut merge = FigureTableMerge::new(&world, tiny_table()).unwrap();
    merge.add(&run_table_share(&world, None, (0..first_round).collect())).unwrap();
    let wrong = run_table_share(&world, Some(one.f7.loop_length_m + 2.0), vec![first_round]);
    assert!(is_invalid(merge.add(&wrong), "partial"));
}

/// Runs `merge` to its end the way a one-worker pool does, one cell at a time, each taken
/// from `pick(merge)` (its `needed()` or its `wanted()`) and run by `run(index)`; returns
/// how many cells ran.
fn drive<M, P>(
    merge: &mut M,
    pick: impl Fn(&M) -> Vec<usize>,
    done: impl Fn(&M) -> bool,
    run: impl Fn(&M, usize) -> P,
    add: impl Fn(&mut M, &P),
) -> usize {
    let mut ran = 0;
    while !done(merge) {
        let next = pick(merge);
        let &first = next.first().expect("a merge that is not done needs a cell");
        let partial = run(merge, first);
        add(merge, &partial);
        ran += 1;
    }
    ran
}

#[test]
fn a_merge_needs_only_the_cells_the_one_worker_run_takes_and_wants_one_point_ahead() {
    use ekf_slam::labs::ClutterSweepMerge;
    let config = ClutterSweepConfig { seeds: 1, steps: 60, ..ClutterSweepConfig::default() };
    let per_rate = 2 * config.seeds;
    let fresh = ClutterSweepMerge::new(config.clone()).unwrap();
    // At the start: the first rate is needed, the second wanted after it, none beyond.
    assert_eq!(fresh.needed().iter().map(|i| i / per_rate).max(), Some(0));
    let mut wanted = fresh.wanted();
    wanted.sort_unstable();
    assert_eq!(wanted, (0..2 * per_rate).collect::<Vec<_>>());
    let one = ClutterSweep::run(config.clone()).unwrap();
    assert!(one.points.len() < config.rates.len(), "the sweep stops before its last rate");
    let run = |_: &ClutterSweepMerge, i: usize| {
        let mut s = ClutterSweep::share(config.clone(), &Share::Cells(vec![i])).unwrap();
        while !s.is_done() {
            s.advance(BUDGET).unwrap();
        }
        s.result()
    };
    let add = |m: &mut ClutterSweepMerge, p: &_| m.add(p).unwrap();
    let done = |m: &ClutterSweepMerge| m.is_done();
    // Needed cells alone: exactly the rates the one-worker run finishes, its bits.
    let mut m = ClutterSweepMerge::new(config.clone()).unwrap();
    let ran = drive(&mut m, |m| m.needed(), done, run, add);
    assert_eq!(ran, one.points.len() * per_rate);
    assert_eq!(json(&m.result()), json(&one));
    // Wanted cells first (the next rate's before this rate's last one is in): more cells
    // run, the same bits.
    let mut m = ClutterSweepMerge::new(config.clone()).unwrap();
    let ran_wanted = drive(&mut m, |m| m.wanted().into_iter().rev().collect(), done, run, add);
    assert!(ran_wanted > ran, "{ran_wanted} cells wanted-first against {ran} needed");
    assert_eq!(json(&m.result()), json(&one));

    // The figure table: every needed cell is wanted, in the same order, and a pool of
    // needed cells alone ends on the one-worker table with fewer cells than one that
    // takes the wanted cells from the back (the points past a stop first).
    let world = WorldConfig::default();
    let table = FigureTable::new(&world, tiny_table()).unwrap().run_to_end(&mut ticks()).unwrap();
    let run = |m: &FigureTableMerge, i: usize| run_table_share(&world, m.f7_loop_m(), vec![i]);
    let add = |m: &mut FigureTableMerge, p: &_| m.add(p).unwrap();
    let done = |m: &FigureTableMerge| m.is_done();
    let subsequence = |m: &FigureTableMerge| {
        let (needed, wanted) = (m.needed(), m.wanted());
        let mut w = wanted.iter();
        assert!(needed.iter().all(|i| w.any(|j| j == i)), "needed {needed:?} is not in wanted {wanted:?}'s order");
        needed
    };
    let mut m = FigureTableMerge::new(&world, tiny_table()).unwrap();
    let ran = drive(&mut m, subsequence, done, run, add);
    assert_eq!(m.figures().unwrap().to_json(), table.to_json());
    let mut m = FigureTableMerge::new(&world, tiny_table()).unwrap();
    let ran_wanted = drive(&mut m, |m| m.wanted().into_iter().rev().collect(), done, run, add);
    assert_eq!(m.figures().unwrap().to_json(), table.to_json());
    assert!(ran_wanted > ran, "{ran_wanted} cells wanted-first against {ran} needed");
}
