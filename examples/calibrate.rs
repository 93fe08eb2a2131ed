//! Calibrates the apartment to the numbers the chapter prints.
//!
//! ```sh
//! cargo run --release --example calibrate              # the search, then the best candidates' whole tables
//! cargo run --release --example calibrate -- --write   # the same, then writes the chosen world to src/sim/apartment.rs
//! cargo run --release --example calibrate -- --quick   # a much smaller search, for a look at the output
//! cargo run --release --example calibrate -- --point 0.08,0.02,…   # one grid point's world and numbers
//! cargo run --release --example calibrate -- --rewrite # src/sim/apartment.rs again from the committed world
//! cargo run --release --example calibrate -- --floor-weight 1000   # the search with the diagonal-only floor weighted as the lessons
//! ```
//!
//! **What is free, and what is fixed.** The chapter fixes eight beacons in a west and an
//! east cluster about ten metres apart across a blind corridor; σ₀ = 0.05 m and σθ,₀ = 0.02
//! rad (the true start is drawn from that prior); σ_r = 0.1 m and σ_φ = 0.05 rad; and a
//! filter that assumes exactly the simulator's noise. The loop length (each straight, 14 m)
//! is the page's: the widgets' `straight-length-m` and exercise 5's slider start there, so
//! it stays. Free, each on a grid so that the world reads in round numbers ([`KNOBS`]): the
//! four odometry noise levels, the turn radius, the detector's range and field of view,
//! and where the two clusters sit (the west cluster's two rows of two and its shift along
//! the corridor; the east cluster's two pairs, 0.54 m apart within a pair, each pair's
//! height and the first one's x). The speed follows from the lap: the slowest speed, to
//! four significant digits, at which a lap takes exactly
//! [`LAP_STEPS`](ekf_slam::labs::chapter::LAP_STEPS)' 400 frames of dt = 0.1 s (dt and the
//! speed enter the simulation only through their product, the distance per frame).
//!
//! **Constraints** ([`geometry`], [`lessons`]): no beacon within 0.5 m of the path; every
//! beacon in view over at least 1 m of the lap; the clusters' centres 9 to 12 m apart
//! along the corridor; on each straight a stretch of at least 3 m from which no beacon is
//! in range (the blind corridor); every number finite (every seed of F3 closes the loop by
//! its rule); and the lessons the figure table's F4, F5 and F7 rows teach, checked on
//! fewer batches and seeds than the table runs (the finalists run the whole table).
//!
//! **Each candidate's numbers** come from the labs' own runners: F1's seed pool
//! (`SeedPool`, one lap, honest and diagonal-only) on the table's seeds 1–20 and again on
//! seeds 21–80 ([`HELD_SEEDS`]), F2 (`figures::f2`, 20 seeds, two laps) and F3
//! (`figures::f3`, 20 seeds) — the table's rows computed the table's way.
//!
//! **The objective** ([`Score`]), per printed number i with the chapter's value cᵢ, its
//! range (`ekf_slam::labs::chapter`) and a weight wᵢ by the issue's order of lessons (4:
//! the lap's length and the honest filter's claim, error and ratio; 2: the diagonal-only
//! filter's claim, error and ratio; 1: F2's two floors and F3's collapse), F1's numbers
//! counted on both seed sets:
//!
//! J = Σ wᵢ · ln(xᵢ / cᵢ)² + 100 · Σ wᵢ · mᵢ² + 10 · [no seed of 1–20 meets the default seed's rule]
//!
//! where ln(x/c) is the relative error on a log scale (twice and half count alike) and mᵢ
//! how far xᵢ lies outside its range, relative to the bound it passes. T₁ is the tier-1
//! misses Σ mᵢ² (the lap and the honest filter, both seed sets), T₂ the diagonal-only
//! filter's misses against its floor (a claim ≤ 10 mm and a ratio ≥ 40: "a hundredfold
//! lie" read as well over an order of magnitude). The search descends J + 10³ T₁ + w₂ T₂ (w₂ = 10², or `--floor-weight`);
//! the finalists are ranked lessons first: by T₁, then T₂, then J.
//!
//! **The search**, seeded (ChaCha8 from `ekf_slam::sim::Rng`, seed [`SEARCH_SEED`]): a
//! uniform random sample of the grid inside the layout constraints, then a pattern search
//! from the best few distinct starts that keep the lessons (each knob in turn tries ±1, ±2
//! and ±4 grid steps; a move is kept when it ranks better and keeps the lessons; a pass
//! that finds none tries random moves of one to three knobs, and the start ends when those
//! fail too or its budget is spent). The best few then run the whole figure table
//! (`figures::compute`: every row of F4–F7 must pass) and F1 again on 100 seeds the search
//! never saw (101–200), to show how much of the numbers is the seeds' luck. The chosen
//! world is the best ranked finalist whose table passes F4–F7. About half an hour on one
//! core of a shared machine.
//!
//! **`--write`** writes the chosen world as Rust constants into `src/sim/apartment.rs`
//! (generated, marked so), which `WorldConfig::default()` reads; nothing is typed by hand.
//! `tests/figures_chapter.rs` then checks, through the figure table's rows, that the
//! committed default meets the targets.

use std::path::Path;
use std::time::Instant;

use ekf_slam::labs::chapter::{self, Printed};
use ekf_slam::labs::figures::{self, f1_pool, FigureSetup, F1, F2, F3};
use ekf_slam::labs::{lap_shows_the_chapter, SeedPool, SeedPoolConfig, SeedPoolResult, SeedRecord};
use ekf_slam::sim::{Rng, Stadium, WorldConfig};

/// The search's own seed.
const SEARCH_SEED: u64 = 25;
/// dt of every frame (s).
const DT: f64 = 0.1;
/// Seeds of F1 and F2, as in the figure table.
const POOL_SEEDS: usize = 20;
/// Seeds of F3 (the table's).
const F3_SEEDS: usize = 20;
/// The search also holds F1 to its targets on these seeds (first, count), so that a
/// candidate is not chosen for the 20 table seeds' luck.
const HELD_SEEDS: (u64, usize) = (21, 60);
/// Seeds the search never sees (first, count), for the best candidates' report.
const FRESH_SEEDS: (u64, usize) = (101, 100);

/// One free parameter on its grid: value = lo + k · step, k = 0 … (hi − lo) / step.
struct Knob {
    name: &'static str,
    lo: f64,
    hi: f64,
    step: f64,
}

impl Knob {
    fn count(&self) -> i32 {
        libm::round((self.hi - self.lo) / self.step) as i32 + 1
    }
    fn value(&self, k: i32) -> f64 {
        // Rounded to the grid's decimals, so that the world prints as it was chosen.
        let v = self.lo + k as f64 * self.step;
        libm::round(v * 1e6) / 1e6
    }
    fn index(&self, v: f64) -> i32 {
        (libm::round((v - self.lo) / self.step) as i32).clamp(0, self.count() - 1)
    }
}

/// The free parameters (see the module docs).
const KNOBS: [Knob; 13] = [
    Knob { name: "heading_per_metre (rad/m)", lo: 0.02, hi: 0.40, step: 0.005 },
    Knob { name: "heading_per_radian (rad/rad)", lo: 0.0, hi: 0.10, step: 0.005 },
    Knob { name: "along_track (m/m)", lo: 0.005, hi: 0.05, step: 0.005 },
    Knob { name: "cross_track (m/m)", lo: 0.005, hi: 0.05, step: 0.005 },
    Knob { name: "turn_radius_m", lo: 1.0, hi: 3.0, step: 0.05 },
    Knob { name: "max_range (m)", lo: 2.0, hi: 5.0, step: 0.1 },
    Knob { name: "field_of_view (°)", lo: 180.0, hi: 360.0, step: 15.0 },
    Knob { name: "west row 1 y (m)", lo: -3.0, hi: 4.5, step: 0.1 },
    Knob { name: "west row 2 y (m)", lo: -3.0, hi: 4.5, step: 0.1 },
    Knob { name: "west shift x (m)", lo: -1.0, hi: 1.0, step: 0.1 },
    Knob { name: "east x (m)", lo: 8.0, hi: 12.0, step: 0.1 },
    Knob { name: "east pair 1 y (m)", lo: -3.0, hi: 4.5, step: 0.1 },
    Knob { name: "east pair 2 y (m)", lo: -3.0, hi: 4.5, step: 0.1 },
];

/// The west cluster's beacons: x of row 1's two, then row 2's two.
const WEST_X: [[f64; 2]; 2] = [[-0.8, 0.5], [-1.4, 1.2]];
/// The east cluster: two pairs 0.54 m apart, which a wide gate confuses, from each
/// pair's first beacon, and the second pair's x from the first's.
const EAST_PAIR: [f64; 2] = [0.5, -0.2];
const EAST_PAIR_GAP_X: f64 = 1.9;

type Point = [i32; KNOBS.len()];

/// The world of a grid point.
fn world(p: &Point) -> WorldConfig {
    let v = |i: usize| KNOBS[i].value(p[i]);
    let mut w = WorldConfig::default();
    w.noise.heading_per_metre = v(0);
    w.noise.heading_per_radian = v(1);
    w.noise.along_track = v(2);
    w.noise.cross_track = v(3);
    w.turn_radius_m = v(4);
    w.sensor.max_range = v(5);
    w.sensor.field_of_view = v(6).to_radians();
    let (row1, row2, shift, ex, pair1, pair2) = (v(7), v(8), v(9), v(10), v(11), v(12));
    let mut beacons = Vec::new();
    for (row, y) in [(0, row1), (1, row2)] {
        for x in WEST_X[row] {
            beacons.push([round_cm(x + shift), y]);
        }
    }
    for (x, y) in [(ex, pair1), (ex + EAST_PAIR_GAP_X, pair2)] {
        beacons.push([round_cm(x), round_cm(y)]);
        beacons.push([round_cm(x + EAST_PAIR[0]), round_cm(y + EAST_PAIR[1])]);
    }
    // The chapter's order: the west rows alternating, then east.
    w.beacons = vec![beacons[0], beacons[2], beacons[1], beacons[3], beacons[4], beacons[5], beacons[6], beacons[7]];
    w.dt = DT;
    w.speed = lap_speed(&w);
    w
}

fn round_cm(v: f64) -> f64 {
    libm::round(v * 100.0) / 100.0
}

/// The slowest speed with four significant digits at which one lap takes exactly
/// `LAP_STEPS` frames.
fn lap_speed(w: &WorldConfig) -> f64 {
    let frames = chapter::LAP_STEPS.chapter;
    let exact = w.lap_length_m() / (frames * w.dt);
    let scale = libm::pow(10.0, 3.0 - libm::floor(libm::log10(exact)));
    let mut v = libm::ceil(exact * scale) / scale;
    while (WorldConfig { speed: v, ..w.clone() }).steps_per_lap() > frames as usize {
        v += 1.0 / scale;
    }
    v
}

/// The grid point nearest a world (the current default's, for the "before" row).
fn point_of(w: &WorldConfig) -> Point {
    let b = &w.beacons;
    let vals = [
        w.noise.heading_per_metre,
        w.noise.heading_per_radian,
        w.noise.along_track,
        w.noise.cross_track,
        w.turn_radius_m,
        w.sensor.max_range,
        w.sensor.field_of_view.to_degrees(),
        b[0][1],
        b[1][1],
        b[0][0] - WEST_X[0][0],
        b[4][0],
        b[4][1],
        b[6][1],
    ];
    let mut p = [0; KNOBS.len()];
    for (i, v) in vals.iter().enumerate() {
        p[i] = KNOBS[i].index(*v);
    }
    p
}

/// The constraints on a world's layout (see the module docs); the first one broken.
fn geometry(w: &WorldConfig) -> Result<(), String> {
    let path = w.stadium();
    for b in &w.beacons {
        let q = path.point(path.project(b[0], b[1]));
        if (q[0] - b[0]).hypot(q[1] - b[1]) < 0.5 {
            return Err(format!("beacon {b:?} within 0.5 m of the path"));
        }
    }
    let centre = |bs: &[[f64; 2]]| bs.iter().map(|b| b[0]).sum::<f64>() / bs.len() as f64;
    let apart = centre(&w.beacons[4..]) - centre(&w.beacons[..4]);
    if !(9.0..=12.0).contains(&apart) {
        return Err(format!("clusters {apart:.1} m apart"));
    }
    for b in &w.beacons {
        let seen = in_view_m(w, &path, *b);
        if seen < 1.0 {
            return Err(format!("beacon {b:?} in view over {seen:.1} m of the lap only"));
        }
    }
    for lane in [0.0, 2.0 * w.turn_radius_m] {
        let blind = longest_blind(w, &path, lane);
        if blind < 3.0 {
            return Err(format!("the lane y = {lane} has a blind stretch of {blind:.1} m only"));
        }
    }
    Ok(())
}

/// How much of the nominal lap (m) sees `beacon` (in range and in the field of view,
/// the heading along the path).
fn in_view_m(w: &WorldConfig, path: &Stadium, beacon: [f64; 2]) -> f64 {
    let ds = 0.05;
    let n = libm::ceil(path.perimeter() / ds) as usize;
    let mut seen = 0usize;
    for i in 0..n {
        let s = i as f64 * ds;
        let (p, q) = (path.point(s), path.point(s + ds));
        let heading = libm::atan2(q[1] - p[1], q[0] - p[0]);
        let (dx, dy) = (beacon[0] - p[0], beacon[1] - p[1]);
        let mut bearing = libm::atan2(dy, dx) - heading;
        bearing = libm::atan2(libm::sin(bearing), libm::cos(bearing));
        if dx.hypot(dy) <= w.sensor.max_range && bearing.abs() <= 0.5 * w.sensor.field_of_view {
            seen += 1;
        }
    }
    seen as f64 * ds
}

/// The longest stretch of the straight at height `lane` from which no beacon is in range.
fn longest_blind(w: &WorldConfig, path: &Stadium, lane: f64) -> f64 {
    let step = 0.05;
    let n = libm::round(path.straight / step) as usize;
    let (mut run, mut best) = (0usize, 0usize);
    for i in 0..=n {
        let x = i as f64 * step;
        let seen = w.beacons.iter().any(|b| (b[0] - x).hypot(b[1] - lane) <= w.sensor.max_range);
        run = if seen { 0 } else { run + 1 };
        best = best.max(run);
    }
    best as f64 * step
}

/// F1 over seeds `first_seed …`, one lap: the figure's seed pool, elsewhere.
fn f1_over(w: &WorldConfig, first_seed: u64, seeds: usize) -> (F1, SeedPoolResult) {
    let pool = SeedPool::run(SeedPoolConfig { first_seed, ..f1_pool(w, seeds) }).expect("a valid world");
    (F1::from_pool(&pool).expect("seeds were run"), pool)
}

/// A candidate's numbers, from the labs' runners.
struct Numbers {
    steps: usize,
    f1: F1,
    f2: F2,
    f3: F3,
    pool: SeedPoolResult,
    /// F1 on the search's other seeds ([`HELD_SEEDS`]), which the score also holds to the targets.
    held: F1,
}

impl Numbers {
    fn of(w: &WorldConfig) -> Numbers {
        let (f1, pool) = f1_over(w, 1, POOL_SEEDS);
        let (held, _) = f1_over(w, HELD_SEEDS.0, HELD_SEEDS.1);
        let f2 = figures::f2(w, POOL_SEEDS).expect("a valid world");
        let f3 = figures::f3(w, F3_SEEDS).expect("a valid world");
        Numbers { steps: w.steps_per_lap(), f1, f2, f3, pool, held }
    }

    /// (name, ours, printed, weight) for every number the chapter prints.
    fn rows(&self) -> Vec<(&'static str, f64, Printed, f64)> {
        let mut rows = vec![("lap (frames)", self.steps as f64, chapter::LAP_STEPS, 4.0)];
        rows.extend(f1_rows(&self.f1));
        rows.extend([
            ("west σ (m)", self.f2.west_sigma_mean_m, chapter::WEST_SIGMA_M, 1.0),
            ("east cross σ (m)", self.f2.east_cross_sigma_m, chapter::EAST_CROSS_SIGMA_M, 1.0),
            ("F3 collapse", self.f3.collapse_factor, chapter::COLLAPSE_FACTOR, 1.0),
        ]);
        rows
    }

    /// Seeds of the pool whose lap meets the default seed's rule (`lap_shows_the_chapter`).
    fn seeds_meeting_the_rule(&self) -> Vec<u64> {
        let shows = |s: &&SeedRecord| s.laps.first().is_some_and(lap_shows_the_chapter);
        self.pool.per_seed.iter().filter(shows).map(|s| s.seed).collect()
    }

    fn score(&self) -> Score {
        let rows = self.rows();
        let held = f1_rows(&self.held);
        let tier1: f64 = rows[..4].iter().chain(&held[..3]).map(|r| r.2.miss(r.1).powi(2)).sum();
        let mut tier2 = 0.0;
        let a = chapter::ABLATED;
        for f in [&self.f1, &self.held] {
            tier2 += a.claimed_sigma_m.miss(f.ablated_claim_m).powi(2) + a.ratio.miss(f.ablated_ratio()).powi(2);
        }
        let mut j = 0.0;
        for (_, x, p, w) in rows.iter().chain(&held) {
            j += w * libm::log(x / p.chapter).powi(2) + 100.0 * w * p.miss(*x).powi(2);
        }
        if self.seeds_meeting_the_rule().is_empty() {
            j += 10.0;
        }
        let finite = |v: f64| if v.is_finite() { v } else { f64::MAX };
        Score { tier1: finite(tier1), tier2: finite(tier2), objective: finite(j) }
    }
}

/// F1's six numbers: (name, ours, printed, weight).
fn f1_rows(f1: &F1) -> [(&'static str, f64, Printed, f64); 6] {
    [
        ("honest claim (m)", f1.honest_claim_m, chapter::HONEST.claimed_sigma_m, 4.0),
        ("honest RMSE (m)", f1.honest_rmse_m, chapter::HONEST.map_rmse_m, 4.0),
        ("honest ratio", f1.honest_ratio(), chapter::HONEST.ratio, 4.0),
        ("diag claim (m)", f1.ablated_claim_m, chapter::ABLATED.claimed_sigma_m, 2.0),
        ("diag RMSE (m)", f1.ablated_rmse_m, chapter::ABLATED.map_rmse_m, 2.0),
        ("diag ratio", f1.ablated_ratio(), chapter::ABLATED.ratio, 2.0),
    ]
}

/// A candidate's rank: lessons first (see the module docs). Smaller is better.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Score {
    tier1: f64,
    tier2: f64,
    objective: f64,
}

impl Score {
    const WORST: Score = Score { tier1: f64::MAX, tier2: f64::MAX, objective: f64::MAX };
    /// What the search descends: J + 10³ T₁ + 10² T₂, so that it may trade a sliver of a
    /// tier-1 miss for a large tier-2 gain on its way (the final choice is lessons first).
    /// The key with the tier-2 misses weighted by `tier2_weight` (10² in the main search).
    fn key_with(&self, tier2_weight: f64) -> f64 {
        if *self == Score::WORST {
            f64::MAX
        } else {
            self.objective + 1e3 * self.tier1 + tier2_weight * self.tier2
        }
    }
}

struct Search {
    rng: Rng,
    evaluated: usize,
    /// Every point evaluated, so that none is run twice.
    seen: std::collections::HashMap<Point, Score>,
    /// Every point whose lesson rows were checked, and whether they hold.
    taught: std::collections::HashMap<Point, bool>,
    lesson_checks: usize,
    /// The weight of the tier-2 misses in the key the pattern search descends.
    tier2_weight: f64,
}

impl Search {
    fn better(&self, t: &Score, s: &Score) -> bool {
        t.key_with(self.tier2_weight) < s.key_with(self.tier2_weight)
    }

    /// The point's rank, from its numbers; [`Score::WORST`] outside the constraints.
    fn evaluate(&mut self, p: &Point) -> Score {
        if let Some(s) = self.seen.get(p) {
            return *s;
        }
        self.evaluated += 1;
        let s = score_of(&world(p));
        self.seen.insert(*p, s);
        s
    }

    /// Whether the point's world keeps F4, F5 and F7's lessons ([`lessons`]), checked once.
    fn teaches(&mut self, p: &Point) -> bool {
        if let Some(t) = self.taught.get(p) {
            return *t;
        }
        self.lesson_checks += 1;
        let t = lessons(&world(p)).is_ok();
        self.taught.insert(*p, t);
        t
    }

    /// A uniformly random grid point inside the layout constraints.
    fn random_point(&mut self) -> Point {
        loop {
            let mut p = [0; KNOBS.len()];
            for (i, k) in KNOBS.iter().enumerate() {
                p[i] = (self.rng.uniform() * k.count() as f64) as i32;
            }
            if geometry(&world(&p)).is_ok() {
                return p;
            }
        }
    }

    /// One to three knobs moved by up to four grid steps each.
    fn neighbour(&mut self, p: &Point) -> Point {
        let mut q = *p;
        let moves = 1 + (self.rng.uniform() * 3.0) as usize;
        for _ in 0..moves {
            let i = (self.rng.uniform() * KNOBS.len() as f64) as usize;
            let mut d = 1 + (self.rng.uniform() * 4.0) as i32;
            if self.rng.uniform() < 0.5 {
                d = -d;
            }
            q[i] = (q[i] + d).clamp(0, KNOBS[i].count() - 1);
        }
        q
    }

    /// Pattern search from `p`: each knob in turn (in a random order) tries ±1, ±2 and ±4
    /// grid steps and keeps the first that ranks better and keeps the lessons ([`lessons`]);
    /// a pass that improves nothing
    /// tries `kicks` random neighbours; it stops when those do not help either, or after
    /// `budget` evaluations.
    fn refine(&mut self, mut p: Point, mut s: Score, budget: usize, kicks: usize) -> (Point, Score) {
        let stop = self.evaluated + budget;
        'passes: while self.evaluated < stop {
            let mut order: Vec<usize> = (0..KNOBS.len()).collect();
            for i in (1..order.len()).rev() {
                order.swap(i, (self.rng.uniform() * (i + 1) as f64) as usize);
            }
            let mut improved = false;
            for &i in &order {
                for d in [1, -1, 2, -2, 4, -4] {
                    let mut q = p;
                    q[i] = (q[i] + d).clamp(0, KNOBS[i].count() - 1);
                    let t = self.evaluate(&q);
                    if self.better(&t, &s) && self.teaches(&q) {
                        (p, s, improved) = (q, t, true);
                        break;
                    }
                }
            }
            if !improved {
                for _ in 0..kicks {
                    let q = self.neighbour(&p);
                    let t = self.evaluate(&q);
                    if self.better(&t, &s) && self.teaches(&q) {
                        (p, s) = (q, t);
                        continue 'passes;
                    }
                }
                break;
            }
        }
        (p, s)
    }
}

/// A world's rank ([`Score::WORST`] outside the constraints). F1 on the table's seeds
/// comes first: a world whose lap or honest filter misses badly there is ranked on that
/// alone, without its other numbers.
fn score_of(w: &WorldConfig) -> Score {
    if geometry(w).is_err() {
        return Score::WORST;
    }
    let (f1, _) = f1_over(w, 1, POOL_SEEDS);
    let steps = [("lap (frames)", w.steps_per_lap() as f64, chapter::LAP_STEPS, 4.0)];
    let tier1: f64 = steps.iter().chain(&f1_rows(&f1)[..3]).map(|r| r.2.miss(r.1).powi(2)).sum();
    if !tier1.is_finite() {
        return Score::WORST;
    }
    if tier1 > PRESCREEN {
        return Score { tier1: 2.0 * tier1, tier2: 1e6, objective: 1e6 };
    }
    // F4's short loop must stay inside the band: its row, on the table's first batches.
    let f4 = FigureSetup::default().f4;
    let inside: Vec<f64> = (1..=SHORT_LOOP_BATCHES)
        .map(|b| figures::nees_run(w, f4.short_loop_m, f4.runs, f4.laps, b).expect("a valid world").inside_fraction)
        .collect();
    if ekf_slam::stats::median(&inside) < 0.95 {
        return Score::WORST;
    }
    let n = Numbers::of(w);
    if n.rows().iter().chain(&f1_rows(&n.held)).any(|r| !r.1.is_finite()) {
        return Score::WORST;
    }
    n.score()
}

/// The lesson rows of F4, F5 and F7 that a stronger heading noise breaks first, checked on
/// fewer batches than the table runs (the finalists run the whole table): F4's short loop
/// inside the band (median over [`SHORT_LOOP_LESSON_BATCHES`]) and exercise 5's leaving
/// loop in (4, 30] m (median over [`LESSON_BATCHES`] batches of the sweep); at that loop,
/// F7's standard filter outside the band, its right-invariant one inside at least 90 % of
/// the steps and its first-estimates excess at most half the standard one (medians over
/// the same batches); and F5's provisional list keeping at least five times fewer false
/// landmarks (F5's seeds).
/// The first row broken, if any.
fn lessons(w: &WorldConfig) -> Result<(), String> {
    use ekf_slam::filter::Linearization;
    let f4 = FigureSetup::default().f4;
    let (_, hi) = ekf_slam::labs::nees_band(f4.runs, 0.95).expect("the band of 40 runs");
    let median = ekf_slam::stats::median;
    let short: Vec<f64> = (1..=SHORT_LOOP_LESSON_BATCHES)
        .map(|b| figures::nees_run(w, f4.short_loop_m, f4.runs, f4.laps, b).expect("a valid world").inside_fraction)
        .collect();
    if median(&short) < 0.95 {
        return Err(format!("F4: the short loop inside {:.2} of the steps", median(&short)));
    }
    let leaving: Vec<f64> = (1..=LESSON_BATCHES)
        .map(|b| {
            figures::shortest_leaving_loop(w, f4.runs, f4.laps, b, f4.sweep)
                .expect("a valid world")
                .unwrap_or(f64::INFINITY)
        })
        .collect();
    let at = median(&leaving);
    if !(at > f4.short_loop_m && at <= f4.long_loop_m) {
        return Err(format!("F4: the shortest leaving loop is {at} m"));
    }
    let run = |lin, b| figures::nees_run_with(w, at, f4.runs, f4.laps, b, lin).expect("a valid world");
    let of = |lin| (1..=LESSON_BATCHES).map(|b| run(lin, b)).collect::<Vec<_>>();
    let (std, fej, inv) =
        (of(Linearization::Standard), of(Linearization::FirstEstimates), of(Linearization::RightInvariant));
    let last = |v: &[figures::NeesRun]| median(&v.iter().map(|r| r.last_third_mean).collect::<Vec<_>>());
    if last(&std) <= hi {
        return Err(format!("F7: the standard filter inside the band at {at} m"));
    }
    let inside = median(&inv.iter().map(|r| r.inside_fraction).collect::<Vec<_>>());
    if inside < 0.9 {
        return Err(format!("F7: the right-invariant filter inside {inside:.2} of the steps at {at} m"));
    }
    let ratio = (last(&fej) - 3.0) / (last(&std) - 3.0);
    if ratio > 0.5 {
        return Err(format!("F7: first estimates' excess {ratio:.2} of the standard one at {at} m"));
    }
    let base = ekf_slam::labs::PoisonedConfig { world: w.clone(), ..Default::default() };
    let setup = FigureSetup::default();
    let sweep = ekf_slam::labs::ClutterSweep::run(ekf_slam::labs::ClutterSweepConfig {
        base,
        rates: vec![setup.f5_clutter_rate],
        seeds: setup.f5_seeds,
        first_seed: 1,
        steps: setup.f5_clutter_steps,
        stop_when_list_stops_helping: false,
    })
    .expect("a valid world");
    let p = &sweep.points[0];
    if p.without.mean < 5.0 * p.with.mean {
        return Err(format!("F5: the list keeps {:.1}× fewer false landmarks", p.without.mean / p.with.mean));
    }
    Ok(())
}

/// The most candidates of the random sample whose lessons are checked for a start.
const MAX_START_CHECKS: usize = 200;
/// Batches of the lesson checks' F4 short loop.
const SHORT_LOOP_LESSON_BATCHES: u64 = 9;
/// Batches of the lesson checks' other NEES runs.
const LESSON_BATCHES: u64 = 3;

/// Batches of F4's short loop whose median the search holds to F4's row.
const SHORT_LOOP_BATCHES: u64 = 3;
/// Tier-1 misses on the table's seeds beyond which the other numbers are not computed.
const PRESCREEN: f64 = 0.25;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let quick = args.iter().any(|a| a == "--quick");
    let write = args.iter().any(|a| a == "--write");
    if args.iter().any(|a| a == "--rewrite") {
        // The committed world again, through the generator (after a change to its format).
        let w = WorldConfig::default();
        let objective = Numbers::of(&w).score().objective;
        let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/sim/apartment.rs");
        std::fs::write(&path, apartment_source(&w, objective)).expect("src/sim/apartment.rs is writable");
        eprintln!("calibrate: rewrote {} from WorldConfig::default()", path.display());
        return;
    }
    if let Some(i) = args.iter().position(|a| a == "--point") {
        // One grid point, the knobs' values in order, comma-separated: its world and numbers.
        let values: Vec<f64> =
            args.get(i + 1).map_or(Vec::new(), |v| v.split(',').filter_map(|x| x.parse().ok()).collect());
        if values.len() != KNOBS.len() {
            eprintln!("calibrate: --point takes {} comma-separated values: {}", KNOBS.len(), knob_names());
            std::process::exit(2);
        }
        let mut p = [0; KNOBS.len()];
        for (k, v) in values.iter().enumerate() {
            p[k] = KNOBS[k].index(*v);
        }
        let w = world(&p);
        print_world(&w);
        if let Err(e) = geometry(&w) {
            println!("  outside the constraints: {e}");
        }
        let n = Numbers::of(&w);
        print_numbers(&n);
        println!("  rank: {:?}; lessons: {:?}", score_of(&w), lessons(&w));
        return;
    }
    let (samples, starts, budget, kicks, finalists) = if quick { (150, 2, 150, 10, 2) } else { (3000, 8, 900, 30, 6) };
    let t0 = Instant::now();
    let mut search = Search {
        rng: Rng::new(SEARCH_SEED),
        evaluated: 0,
        seen: Default::default(),
        taught: Default::default(),
        lesson_checks: 0,
        tier2_weight: 1e2,
    };
    if let Some(i) = args.iter().position(|a| a == "--floor-weight") {
        // The weight of the diagonal-only floor's misses in the search's key (10² by default).
        search.tier2_weight = args.get(i + 1).and_then(|v| v.parse().ok()).unwrap_or(1e2);
    }

    let before = WorldConfig::default();
    println!("The world now (WorldConfig::default()):");
    print_numbers(&Numbers::of(&before));

    // Random sample, inside the layout constraints.
    let mut pool: Vec<(Score, Point)> = Vec::new();
    let start = point_of(&before);
    pool.push((search.evaluate(&start), start));
    for _ in 0..samples {
        let p = search.random_point();
        let s = search.evaluate(&p);
        if s != Score::WORST {
            pool.push((s, p));
        }
    }
    let w2 = search.tier2_weight;
    pool.sort_by(|a, b| a.0.key_with(w2).total_cmp(&b.0.key_with(w2)));
    eprintln!("calibrate: {samples} random points in {:.0} s", t0.elapsed().as_secs_f64());

    // Pattern search from the best starts that differ from each other in at least three knobs.
    // Each start keeps the lessons too.
    let mut starting: Vec<(Score, Point)> = Vec::new();
    for (s, p) in pool.iter().take(MAX_START_CHECKS) {
        if starting.len() < starts
            && starting.iter().all(|(_, q)| p.iter().zip(q).filter(|(a, b)| a != b).count() >= 3)
            && search.teaches(p)
        {
            starting.push((*s, *p));
        }
    }
    let mut bests: Vec<(Score, Point)> = Vec::new();
    for (s0, p0) in starting {
        let (p, s) = search.refine(p0, s0, budget, kicks);
        eprintln!(
            "calibrate: a start refined to {s:?} ({} evaluations, {} lesson checks, {:.0} s)",
            search.evaluated,
            search.lesson_checks,
            t0.elapsed().as_secs_f64()
        );
        bests.push((s, p));
    }
    bests.sort_by(|a, b| rank_cmp(&a.0, &b.0));
    bests.dedup_by(|a, b| a.1 == b.1);

    println!(
        "\nSearch: {} evaluations in {:.0} s (seed {SEARCH_SEED}); the best candidates:",
        search.evaluated,
        t0.elapsed().as_secs_f64()
    );
    let mut chosen = None;
    for (rank, (s, p)) in bests.iter().take(finalists).enumerate() {
        let w = world(p);
        println!(
            "\n## Candidate {} — tier 1 {:.4}, tier 2 {:.4}, objective J = {:.3}",
            rank + 1,
            s.tier1,
            s.tier2,
            s.objective
        );
        print_world(&w);
        let n = Numbers::of(&w);
        print_numbers(&n);
        for (what, f) in
            [("held-in seeds 21–80", n.held), ("fresh seeds 101–200", f1_over(&w, FRESH_SEEDS.0, FRESH_SEEDS.1).0)]
        {
            println!(
                "  {what}: honest {:.3} / {:.3} = {:.2}, diagonal-only {:.4} / {:.3} = {:.1}",
                f.honest_claim_m,
                f.honest_rmse_m,
                f.honest_ratio(),
                f.ablated_claim_m,
                f.ablated_rmse_m,
                f.ablated_ratio(),
            );
        }
        let tf = Instant::now();
        let mut clock = move || tf.elapsed().as_secs_f64() * 1e3;
        let figs = figures::compute(&w, &FigureSetup::default(), &mut clock).expect("a valid world");
        let failed: Vec<String> = figs
            .rows()
            .iter()
            .filter(|r| !r.pass())
            .map(|r| format!("{} {} ({})", r.figure, r.quantity, r.ours))
            .collect();
        println!(
            "  the figure table ({:.0} s): {} of {} rows pass{}",
            tf.elapsed().as_secs_f64(),
            figs.rows().len() - failed.len(),
            figs.rows().len(),
            if failed.is_empty() { String::new() } else { format!("; failing: {}", failed.join("; ")) }
        );
        // F1–F3 are the objective; F4–F7's lessons must hold.
        let lessons_kept = figs.rows().iter().filter(|r| !["F1", "F2", "F3"].contains(&r.figure)).all(|r| r.pass());
        if chosen.is_none() && lessons_kept {
            chosen = Some((w, s.objective));
            println!("  chosen: the best ranked candidate whose F4–F7 rows all pass");
        }
    }
    println!("\ncalibrate: {} evaluations, {:.0} s in all", search.evaluated, t0.elapsed().as_secs_f64());
    if write {
        match chosen {
            Some((w, objective)) => {
                let path = Path::new(env!("CARGO_MANIFEST_DIR")).join("src/sim/apartment.rs");
                std::fs::write(&path, apartment_source(&w, objective)).expect("src/sim/apartment.rs is writable");
                eprintln!("calibrate: wrote {}", path.display());
            }
            None => {
                eprintln!("calibrate: no candidate's table passes every row of F4–F7; nothing written");
                std::process::exit(1);
            }
        }
    }
}

/// The knobs' names, in order.
fn knob_names() -> String {
    KNOBS.iter().map(|k| k.name).collect::<Vec<_>>().join(", ")
}

fn rank_cmp(a: &Score, b: &Score) -> core::cmp::Ordering {
    (a.tier1, a.tier2, a.objective).partial_cmp(&(b.tier1, b.tier2, b.objective)).unwrap_or(core::cmp::Ordering::Equal)
}

fn print_world(w: &WorldConfig) {
    let n = &w.noise;
    println!(
        "  world: heading {} rad/m, {} rad/rad; along {} m/m, across {} m/m; turn radius {} m; speed {} m/s (dt {} s, {} frames a lap); range {} m, field of view {}°",
        n.heading_per_metre,
        n.heading_per_radian,
        n.along_track,
        n.cross_track,
        w.turn_radius_m,
        w.speed,
        w.dt,
        w.steps_per_lap(),
        w.sensor.max_range,
        libm::round(w.sensor.field_of_view.to_degrees())
    );
    println!("  beacons: {:?}", w.beacons);
}

/// Every number the chapter prints, ours beside it, with the range it must land in and
/// by how much it misses (relative to the bound it passes); then the rank.
fn print_numbers(n: &Numbers) {
    let s = n.score();
    let range = |p: &Printed| {
        if p.hi.is_finite() {
            format!("[{}, {}]", short(p.lo), short(p.hi))
        } else {
            format!("≥ {}", short(p.lo))
        }
    };
    let mut lines = Vec::new();
    let as_printed = [
        ("diag claim, the chapter's own range (m)", n.f1.ablated_claim_m, chapter::ABLATED_CLAIM_AS_PRINTED),
        ("diag ratio, the chapter's own range", n.f1.ablated_ratio(), chapter::ABLATED_RATIO_AS_PRINTED),
    ];
    for (name, x, p) in n.rows().into_iter().map(|(n, x, p, _)| (n, x, p)).chain(as_printed) {
        let verdict = if p.contains(x) { "in".to_string() } else { format!("MISSES by {:.0} %", 100.0 * p.miss(x)) };
        lines.push(format!(
            "    {name:<42} {:>8}  chapter {:>7}  target {:<16} {verdict}",
            short(x),
            short(p.chapter),
            range(&p)
        ));
    }
    println!("{}", lines.join("\n"));
    println!(
        "    seeds of 1–20 meeting the default seed's rule: {:?}; F3's re-sighted landmark unmeasured for a median of {} frames",
        n.seeds_meeting_the_rule(),
        ekf_slam::stats::median(&n.f3.frames_without_west.iter().map(|&b| b as f64).collect::<Vec<_>>()),
    );
    println!("    T₁ = {:.4}, T₂ = {:.4}, J = {:.3}", s.tier1, s.tier2, s.objective);
}

fn short(x: f64) -> String {
    if x.abs() >= 10.0 {
        format!("{x:.1}")
    } else if x.abs() >= 1.0 {
        format!("{x:.2}")
    } else {
        format!("{x:.4}")
    }
}

/// The generated source `WorldConfig::default()` reads (formatted as `cargo fmt` leaves it).
fn apartment_source(w: &WorldConfig, objective: f64) -> String {
    let n = &w.noise;
    let mut s = String::new();
    let mut line = |text: String| {
        s.push_str(&text);
        s.push('\n');
    };
    line("//! The chapter's apartment as `examples/calibrate.rs` chose it. Generated by".into());
    line("//! `cargo run --release --example calibrate -- --write`; do not edit by hand.".into());
    line("//!".into());
    line("//! The search, its objective and the candidates it weighed are that example's (its docs".into());
    line(format!("//! and its output); this world reached J = {objective:.3} there, with search seed {SEARCH_SEED}."));
    line("//! What the world gives is the figure table's (README, \"The chapter's figures, reproduced\").".into());
    line(String::new());
    line("use crate::filter::NoiseConfig;".into());
    line(String::new());
    line("/// Length of each straight (m): the page's loop length, which the search keeps.".into());
    line(format!("pub(super) const STRAIGHT_LENGTH_M: f64 = {:?};", w.straight_length_m));
    line("/// Radius of the two half turns (m).".into());
    line(format!("pub(super) const TURN_RADIUS_M: f64 = {:?};", w.turn_radius_m));
    line(format!("/// Commanded speed (m/s): one lap in {} frames.", w.steps_per_lap()));
    line(format!("pub(super) const SPEED: f64 = {:?};", w.speed));
    line("/// Time step (s).".into());
    line(format!("pub(super) const DT: f64 = {:?};", w.dt));
    line("/// The odometry noise the simulator draws and the filter assumes, with the chapter's".into());
    line("/// σ_r and σ_φ.".into());
    line("pub(super) const NOISE: NoiseConfig = NoiseConfig {".into());
    for (name, v) in [
        ("along_track", n.along_track),
        ("cross_track", n.cross_track),
        ("heading_per_metre", n.heading_per_metre),
        ("heading_per_radian", n.heading_per_radian),
        ("sigma_r", n.sigma_r),
        ("sigma_phi", n.sigma_phi),
    ] {
        line(format!("    {name}: {v:?},"));
    }
    line("};".into());
    line("/// The detector's range (m).".into());
    line(format!("pub(super) const MAX_RANGE: f64 = {:?};", w.sensor.max_range));
    line("/// The detector's field of view (degrees).".into());
    line(format!("pub(super) const FIELD_OF_VIEW_DEG: f64 = {:?};", libm::round(w.sensor.field_of_view.to_degrees())));
    line("/// The beacons (m): the west cluster's four, then the east cluster's two pairs.".into());
    line("pub(super) const BEACONS: [[f64; 2]; 8] = [".into());
    for b in &w.beacons {
        line(format!("    [{:?}, {:?}],", b[0], b[1]));
    }
    line("];".into());
    s
}
