//! w14.3, the scaling meter: the cost of one observation update against N, measured.
//!
//! The filter measured is built by running the filter, not by filling a random matrix:
//! a robot drives a circle inside a ring of N beacons; each frame it predicts (so the
//! pose's uncertainty grows and rotates into every pose–map block), gives birth to the
//! next batch of beacons by D2 (each newborn row is Gx Σx•, dense), and re-observes one
//! landmark it already has (a full Θ(N²) update that correlates everything with
//! everything). After about 32 frames all N are in the state and Σ is dense.
//!
//! Timings come from a clock the caller supplies, in milliseconds (the browser's
//! `performance.now()`, or `Instant` natively), so the same code measures in both places.

use core::f64::consts::PI;

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use crate::filter::{models, Config, Feature, SlamError};
use crate::math::{cos, sin};
use crate::sim::Rng;
use crate::EkfSlam;

/// Largest N the meter builds: a dense Σ would then pass 512 MB (the packed one
/// holds 8003·8004/2 f64 ≈ 256 MB).
pub const MAX_SCALING_LANDMARKS: usize = 4000;

/// The scaling meter's setup. `Default`: N = 8, 16, …, 512, 20 timed updates each.
#[derive(Debug, Clone, PartialEq)]
pub struct ScalingConfig {
    /// The schedule of N that [`ScalingMeter::step`] walks through.
    pub landmark_counts: Vec<usize>,
    /// Observation updates timed per point (their mean is reported).
    pub updates_per_point: usize,
    /// Seed of the dense filters' measurement noise (point N uses `run_seed(seed, N)`).
    pub seed: u64,
}

impl Default for ScalingConfig {
    fn default() -> Self {
        ScalingConfig { landmark_counts: vec![8, 16, 32, 64, 128, 256, 512], updates_per_point: 20, seed: 1 }
    }
}

/// One measured N. Serialized camelCase. Deserializing (what [`fit_points`] reads back
/// from JS) needs only `landmarks` and `msPerUpdate`; the other fields default to 0.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct ScalingPoint {
    /// N, the landmarks of the measured filter.
    pub landmarks: usize,
    /// 3 + 2N.
    #[serde(default)]
    pub dim: usize,
    /// Σ entries one observation update wrote (the filter's counter): dim².
    #[serde(default)]
    pub entries_per_update: u64,
    /// Σ entries one prediction wrote.
    #[serde(default)]
    pub entries_per_prediction: u64,
    /// Mean wall time of one observation update (ms), by the caller's clock.
    pub ms_per_update: f64,
    /// Observation updates timed.
    #[serde(default)]
    pub updates: usize,
    /// Bytes of Σ's packed storage.
    #[serde(default)]
    pub covariance_bytes: usize,
}

/// The fit the meter projects from: ms ≈ c0 + c1 N + c2 N² (see
/// [`ScalingFit::predict_ms`]), its log-log slope, and which points it rests on.
///
/// When the cost per Σ entry steps up within the points — Σ has left a cache — the fit
/// rests on the points past the last such knee only, as c (3 + 2N)², c the cost per
/// entry there (so c0 = 9c, c1 = 12c, c2 = 4c): those are the points whose memory
/// behaviour the larger maps of a projection share. Otherwise it is the least-squares
/// quadratic of every point. See [`fit_points`]. Serialized camelCase; deserializing (what
/// `predictMs` reads back from JS) needs only `c0`, `c1`, `c2` and `exponent`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct ScalingFit {
    /// The constant term (ms).
    pub c0: f64,
    /// The linear coefficient (ms per landmark).
    pub c1: f64,
    /// The quadratic coefficient (ms per landmark²).
    pub c2: f64,
    /// The slope of log(ms) against log(N) over the points the fit rests on.
    pub exponent: f64,
    /// How many points the fit rests on.
    #[serde(default)]
    pub points: usize,
    /// The smallest N among them: the fit rests on every point with N ≥ this.
    #[serde(default)]
    pub from_landmarks: usize,
    /// The N at which the cost per Σ entry stepped up for the last time (the first point
    /// past the knee, equal to `from_landmarks`), or `None` when it did not.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    pub knee: Option<usize>,
}

impl ScalingFit {
    /// The fitted quadratic at N: c0 + c1 N + c2 N² (ms).
    pub fn predict_ms(&self, n: f64) -> f64 {
        self.c0 + self.c1 * n + self.c2 * n * n
    }
}

fn check_count(n: usize) -> Result<(), SlamError> {
    if n == 0 || n > MAX_SCALING_LANDMARKS {
        return Err(SlamError::InvalidConfig {
            field: "landmark_counts",
            reason: format!("every N must be in 1..={MAX_SCALING_LANDMARKS}, got {n}"),
        });
    }
    Ok(())
}

fn check_updates(updates: usize) -> Result<(), SlamError> {
    if updates == 0 || updates > 100_000 {
        return Err(SlamError::InvalidConfig {
            field: "updates_per_point",
            reason: format!("must be in 1..=100000, got {updates}"),
        });
    }
    Ok(())
}

/// A filter with `n` landmarks and a dense Σ, built by running it (see the module docs).
///
/// # Errors
/// [`SlamError::InvalidConfig`] for `n` outside 1..=[`MAX_SCALING_LANDMARKS`].
pub fn build_dense_filter(n: usize, seed: u64) -> Result<EkfSlam, SlamError> {
    check_count(n)?;
    let config = Config { max_landmarks: n, ..Config::default() };
    let noise = config.noise;
    let mut filter = EkfSlam::new(config)?;
    let mut rng = Rng::new(seed);
    let (v, omega, dt) = (0.5, 0.5, 0.1);
    let mut truth = Vector3::zeros();
    // Beacons on a ring of radius 3 m around the circle's centre (0, 1).
    let beacon = |k: usize| {
        let a = 2.0 * PI * k as f64 / n as f64;
        [3.0 * cos(a), 1.0 + 3.0 * sin(a)]
    };
    let measure = |truth: &Vector3<f64>, b: [f64; 2], rng: &mut Rng| {
        let lm = nalgebra::Vector2::new(b[0], b[1]);
        // The ring never passes within 1 m of the circle, so the measurement exists.
        let z = models::expected_measurement(truth, &lm).map(|e| e.z_hat).unwrap_or_default();
        (z[0] + noise.sigma_r * rng.normal(), z[1] + noise.sigma_phi * rng.normal())
    };
    let batch = n.div_ceil(32);
    let mut born = 0usize;
    let mut features = Vec::with_capacity(batch + 1);
    while born < n {
        truth = models::motion(&truth, v, omega, dt);
        filter.predict(v, omega, dt)?;
        features.clear();
        if born > 0 {
            let k = (rng.next_u64() % born as u64) as usize;
            let (r, phi) = measure(&truth, beacon(k), &mut rng);
            features.push(Feature::known(r, phi, k as u32));
        }
        for k in born..(born + batch).min(n) {
            let (r, phi) = measure(&truth, beacon(k), &mut rng);
            features.push(Feature::known(r, phi, k as u32));
        }
        born = (born + batch).min(n);
        filter.observe(&features)?;
    }
    Ok(filter)
}

/// w14.3, the scaling meter: dense filters of N landmarks, the wall time of one
/// observation update against N by the caller's clock, and a quadratic fit.
#[derive(Debug, Clone)]
pub struct ScalingMeter {
    config: ScalingConfig,
    points: Vec<ScalingPoint>,
    next: usize,
    filter: Option<EkfSlam>,
}

impl ScalingMeter {
    /// A meter with nothing measured yet.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] for an N of the schedule outside
    /// 1..=[`MAX_SCALING_LANDMARKS`] or `updates_per_point` outside 1..=100000.
    pub fn new(config: ScalingConfig) -> Result<Self, SlamError> {
        for &n in &config.landmark_counts {
            check_count(n)?;
        }
        check_updates(config.updates_per_point)?;
        Ok(ScalingMeter { config, points: Vec::new(), next: 0, filter: None })
    }

    /// The meter's setup.
    pub fn config(&self) -> &ScalingConfig {
        &self.config
    }
    /// Every point measured so far, in order.
    pub fn points(&self) -> &[ScalingPoint] {
        &self.points
    }
    /// The last filter measured.
    pub fn filter(&self) -> Option<&EkfSlam> {
        self.filter.as_ref()
    }
    /// Points of the schedule still to measure.
    pub fn remaining(&self) -> usize {
        self.config.landmark_counts.len() - self.next
    }

    /// Measures the next N of the schedule; `None` once the schedule is done (and for an
    /// N that fails to measure, which [`ScalingMeter::new`]'s checks rule out).
    pub fn step(&mut self, clock: &mut dyn FnMut() -> f64) -> Option<ScalingPoint> {
        let n = *self.config.landmark_counts.get(self.next)?;
        self.next += 1;
        self.measure(n, clock).ok()
    }

    /// Builds a dense filter with N landmarks, then times `updates_per_point` single
    /// observation updates (one known landmark each, cycling over the map).
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] for `n` outside 1..=[`MAX_SCALING_LANDMARKS`]; no
    /// point is added.
    pub fn measure(&mut self, n: usize, clock: &mut dyn FnMut() -> f64) -> Result<ScalingPoint, SlamError> {
        self.measure_with(n, self.config.updates_per_point, clock)
    }

    /// [`measure`](Self::measure) timing `updates` updates instead of the config's
    /// `updates_per_point`: a caller whose clock is coarse (a browser's ticks in 0.1 ms)
    /// times many cheap small-N updates and few costly large-N ones, so every point's
    /// timed span stays far above one tick.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] for `n` outside 1..=[`MAX_SCALING_LANDMARKS`] or
    /// `updates` outside 1..=100000 (the bounds of `updates_per_point`); no point is
    /// added.
    pub fn measure_with(
        &mut self,
        n: usize,
        updates: usize,
        clock: &mut dyn FnMut() -> f64,
    ) -> Result<ScalingPoint, SlamError> {
        check_updates(updates)?;
        let seed = crate::labs::run_seed(self.config.seed, n);
        let mut filter = build_dense_filter(n, seed)?;
        let mut rng = Rng::new(seed ^ 0x5ca1e);
        let noise = filter.config().noise;

        let before = filter.entries_touched();
        filter.predict(0.5, 0.5, 0.1)?;
        let entries_per_prediction = filter.entries_touched() - before;

        // The features are made before the clock starts: each is the landmark's
        // predicted measurement plus sensor noise, a typical innovation.
        let mut frames = Vec::with_capacity(updates);
        for u in 0..updates {
            let j = (u * 37) % n;
            let pose = filter.pose();
            let lm = filter.landmark_mean(j)?;
            let z = models::expected_measurement(&pose, &lm)
                .ok_or(SlamError::NotPositiveDefinite { what: "a landmark on the robot" })?
                .z_hat;
            let id = filter.landmark_ids()[j];
            frames.push([Feature::known(
                z[0] + noise.sigma_r * rng.normal(),
                z[1] + noise.sigma_phi * rng.normal(),
                id,
            )]);
        }
        let before = filter.entries_touched();
        let t0 = clock();
        for f in &frames {
            filter.observe(f)?;
        }
        let t1 = clock();
        let updates = frames.len();
        let point = ScalingPoint {
            landmarks: n,
            dim: filter.dim(),
            entries_per_update: (filter.entries_touched() - before) / updates as u64,
            entries_per_prediction,
            ms_per_update: (t1 - t0) / updates as f64,
            updates,
            covariance_bytes: core::mem::size_of_val(filter.packed_covariance()),
        };
        self.points.push(point);
        self.filter = Some(filter);
        Ok(point)
    }

    /// Least-squares quadratic and log-log slope over the points measured (needs 3
    /// points with positive times for the quadratic).
    pub fn fit(&self) -> Option<ScalingFit> {
        fit_points(&self.points)
    }
}

/// The fit of [`ScalingMeter::fit`] over any set of points (in any order; points with a
/// time ≤ 0 are ignored). `None` with fewer than three usable points.
///
/// First the knee. With d = 3 + 2N, an update costs a fixed overhead and d² entries of Σ
/// at a cost per entry that stays level while Σ fits a cache and steps up where it stops
/// fitting. So the points (in N order) are split in two, at least two on each side, where
/// `a + c₁ d²` before and `a + c₂ d²` after fit the times best
/// (least squares on the relative residuals); the split is a knee when c₂ exceeds c₁ by
/// at least [`KNEE_T`] standard errors. The search repeats on the points past it, so the
/// last knee of several (one cache level after another) wins. No N is given in advance.
///
/// Past a knee the fit rests on the points from it on: c d² with the c that minimises
/// the squared relative residuals, Σ (d²/t) / Σ (d⁴/t²), and their log-log slope. Without
/// one, on every point: the quadratic c0 + c1 N + c2 N² by least squares on the relative
/// residuals (the times span decades, and in absolute ones the largest N alone sets the
/// fit) and the slope of ln ms against ln N.
pub fn fit_points(points: &[ScalingPoint]) -> Option<ScalingFit> {
    let mut usable: Vec<(f64, f64)> =
        points.iter().filter(|p| p.ms_per_update > 0.0).map(|p| (p.landmarks as f64, p.ms_per_update)).collect();
    if usable.len() < 3 {
        return None;
    }
    usable.sort_by(|a, b| a.0.total_cmp(&b.0));
    let slope_of = |pts: &[(f64, f64)]| {
        let logs: Vec<(f64, f64)> = pts.iter().map(|&(n, t)| (crate::math::ln(n), crate::math::ln(t))).collect();
        crate::stats::slope(&logs)
    };
    if let Some(k) = cache_knee(&usable) {
        let past = &usable[k..];
        let dim2 = |n: f64| (3.0 + 2.0 * n) * (3.0 + 2.0 * n);
        let c = past.iter().map(|&(n, t)| dim2(n) / t).sum::<f64>()
            / past.iter().map(|&(n, t)| dim2(n) * dim2(n) / (t * t)).sum::<f64>();
        let from = past[0].0 as usize;
        return Some(ScalingFit {
            c0: 9.0 * c,
            c1: 12.0 * c,
            c2: 4.0 * c,
            exponent: slope_of(past),
            points: past.len(),
            from_landmarks: from,
            knee: Some(from),
        });
    }
    // Normal equations of ms = c0 + c1 N + c2 N², scaled by the largest N for conditioning,
    // in relative residuals (each row divided by its t).
    let scale = usable.iter().map(|p| p.0).fold(1.0, f64::max);
    let (a, b) = crate::stats::normal_equations(usable.iter().map(|&(n, t)| {
        let x = n / scale;
        ([1.0 / t, x / t, x * x / t], 1.0)
    }));
    let c = a.lu().solve(&b)?;
    Some(ScalingFit {
        c0: c[0],
        c1: c[1] / scale,
        c2: c[2] / (scale * scale),
        exponent: slope_of(&usable),
        points: usable.len(),
        from_landmarks: usable[0].0 as usize,
        knee: None,
    })
}

/// How many standard errors the cost per Σ entry must step up by for [`fit_points`] to
/// call it a knee: a one-sided test at about the 99.9 % level for normal noise, which the
/// jitter of a few timed points does not pass.
pub const KNEE_T: f64 = 3.0;

/// The index of the first point past the last knee of `points` (sorted by N, times > 0),
/// or `None`: [`cache_step`] on the points, then again on the points past each knee found.
fn cache_knee(points: &[(f64, f64)]) -> Option<usize> {
    let mut knee = None;
    let mut start = 0;
    while let Some(k) = cache_step(&points[start..]) {
        start += k;
        knee = Some(start);
    }
    knee
}

/// Where the cost per Σ entry steps up in `points` (sorted by N, times > 0), if it does:
/// the split s (at least two points on each side) at which `a + c₁ d²` before it and
/// `a + c₂ d²` from it on (d = 3 + 2N, the overhead a shared) fit the times best in
/// relative residuals, provided c₂ − c₁ is at least [`KNEE_T`] standard errors of that
/// least-squares fit. Needs five points (three coefficients, two degrees of freedom left).
fn cache_step(points: &[(f64, f64)]) -> Option<usize> {
    let n = points.len();
    if n < 5 {
        return None;
    }
    // d scaled by the largest, for the conditioning of the normal equations.
    let dmax = 3.0 + 2.0 * points[n - 1].0;
    let row = |i: usize, s: usize| {
        let (landmarks, t) = points[i];
        let q = ((3.0 + 2.0 * landmarks) / dmax).powi(2);
        ([1.0 / t, if i < s { q / t } else { 0.0 }, if i < s { 0.0 } else { q / t }], 1.0)
    };
    let mut best: Option<(usize, f64, nalgebra::Vector3<f64>, nalgebra::Matrix3<f64>)> = None;
    for s in 2..=n - 2 {
        let (a, b) = crate::stats::normal_equations::<3>((0..n).map(|i| row(i, s)));
        let lu = a.lu();
        let (Some(c), Some(inv)) = (lu.solve(&b), lu.try_inverse()) else { continue };
        let sse: f64 = (0..n)
            .map(|i| {
                let (r, y) = row(i, s);
                let e = r[0] * c[0] + r[1] * c[1] + r[2] * c[2] - y;
                e * e
            })
            .sum();
        if best.as_ref().is_none_or(|b| sse < b.1) {
            best = Some((s, sse, c, inv));
        }
    }
    let (s, sse, c, inv) = best?;
    let variance = sse / (n - 3) as f64 * (inv[(1, 1)] + inv[(2, 2)] - 2.0 * inv[(1, 2)]);
    let step = c[2] - c[1];
    (step > 0.0 && step >= KNEE_T * variance.sqrt()).then_some(s)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn measure_with_times_the_updates_asked_for_and_refuses_bad_counts_untouched() {
        let mut meter = ScalingMeter::new(ScalingConfig { updates_per_point: 20, ..ScalingConfig::default() }).unwrap();
        let mut ticks = 0.0;
        let mut clock = || {
            ticks += 1.0;
            ticks
        };
        let p = meter.measure_with(8, 7, &mut clock).unwrap();
        assert_eq!(p.updates, 7);
        // One clock read before and one after the timed loop: 1 ms over 7 updates.
        assert!((p.ms_per_update - 1.0 / 7.0).abs() < 1e-12, "{}", p.ms_per_update);
        assert_eq!(meter.measure(8, &mut clock).unwrap().updates, 20);
        for bad in [0, 100_001] {
            assert!(matches!(
                meter.measure_with(8, bad, &mut clock),
                Err(SlamError::InvalidConfig { field: "updates_per_point", .. })
            ));
        }
        assert_eq!(meter.points().len(), 2, "a refused call adds no point");
    }

    #[test]
    fn the_quadratic_fits_microseconds_and_milliseconds_alike() {
        // Times over four decades, like a browser's run: 1 µs overhead plus 1 ns per N²,
        // and a largest point twice the curve (Σ no longer in cache). In absolute residuals
        // that one point would set the fit; in relative ones the small N still fit.
        let curve = |n: f64| 1e-3 + 1e-6 * n * n;
        let ns = SCHEDULE;
        let pts: Vec<_> = ns.iter().map(|&n| point(n, if n == 3000 { 2.0 } else { 1.0 } * curve(n as f64))).collect();
        let fit = fit_points(&pts).unwrap();
        for &n in &ns[..ns.len() - 1] {
            let (got, want) = (fit.predict_ms(n as f64), curve(n as f64));
            assert!((got / want - 1.0).abs() < 0.25, "N = {n}: fit {got} ms, curve {want} ms ({fit:?})");
        }
    }

    fn point(n: usize, ms: f64) -> ScalingPoint {
        ScalingPoint {
            landmarks: n,
            dim: 3 + 2 * n,
            entries_per_update: 0,
            entries_per_prediction: 0,
            ms_per_update: ms,
            updates: 1,
            covariance_bytes: 0,
        }
    }

    /// The widget's schedule: N = 10, 14, 20, 30, 50, 70, 100, … 3000.
    const SCHEDULE: [usize; 16] = [10, 14, 20, 30, 50, 70, 100, 140, 200, 300, 500, 700, 1000, 1400, 2000, 3000];

    /// 2 µs of overhead plus `cost(N)` ms per Σ entry, with a deterministic ±3 % jitter.
    fn series(cost: impl Fn(usize) -> f64) -> Vec<ScalingPoint> {
        SCHEDULE
            .iter()
            .enumerate()
            .map(|(i, &n)| {
                let d = (3 + 2 * n) as f64;
                let jitter = 1.0 + 0.03 * [0.0, 1.0, -1.0, 0.5, -0.5][i % 5];
                point(n, (2e-3 + cost(n) * d * d) * jitter)
            })
            .collect()
    }

    #[test]
    fn the_projection_rests_on_the_points_past_the_cache_knee_wherever_it_is() {
        for knee in [300, 500, 1000, 1400] {
            let pts = series(|n| if n < knee { 0.4e-6 } else { 1.2e-6 });
            let fit = fit_points(&pts).unwrap();
            assert_eq!(fit.knee, Some(knee), "{fit:?}");
            assert_eq!(fit.from_landmarks, knee);
            assert_eq!(fit.points, SCHEDULE.iter().filter(|&&n| n >= knee).count());
            // At N = 10⁵ the projection is the out-of-cache cost per entry times d².
            let d = 3.0 + 2.0 * 1e5;
            assert!((fit.predict_ms(1e5) / (1.2e-6 * d * d) - 1.0).abs() < 0.03, "knee {knee}: {fit:?}");
            assert!((fit.exponent - 2.0).abs() < 0.15, "knee {knee}: exponent {}", fit.exponent);
        }
    }

    #[test]
    fn of_two_cache_levels_the_last_knee_counts() {
        let pts = series(|n| {
            if n < 300 {
                0.3e-6
            } else if n < 1400 {
                0.5e-6
            } else {
                1.2e-6
            }
        });
        let fit = fit_points(&pts).unwrap();
        assert_eq!(fit.knee, Some(1400), "{fit:?}");
        assert_eq!(fit.points, 3);
    }

    #[test]
    fn without_a_step_every_point_counts() {
        let pts = series(|_| 0.4e-6);
        let fit = fit_points(&pts).unwrap();
        assert_eq!((fit.knee, fit.points, fit.from_landmarks), (None, SCHEDULE.len(), 10), "{fit:?}");
        // A knee needs two points past it: one high last point is no regime.
        let mut one = series(|_| 0.4e-6);
        one.last_mut().unwrap().ms_per_update *= 2.0;
        assert_eq!(fit_points(&one).unwrap().knee, None);
        // And the order of the points does not matter.
        let mut shuffled = series(|n| if n < 1000 { 0.4e-6 } else { 1.2e-6 });
        shuffled.reverse();
        assert_eq!(fit_points(&shuffled).unwrap().knee, Some(1000));
    }

    #[test]
    fn a_series_measured_under_node_finds_its_knee() {
        // One run of the widget's schedule on the development machine (Node 20, a shared
        // 2-core Xeon, ms per update): the cost per entry is about 0.42 ns up to N = 1000,
        // 0.7 ns at 1400, 1.2–1.4 ns from 2000, and one point (N = 500) is disturbed.
        let measured = [
            (10, 0.003565918),
            (14, 0.003286074),
            (20, 0.001909883),
            (30, 0.004776930),
            (50, 0.008385079),
            (70, 0.011745924),
            (100, 0.021090883),
            (140, 0.032931829),
            (200, 0.068877796),
            (300, 0.153308272),
            (500, 0.656886296),
            (700, 0.788593708),
            (1000, 1.864042105),
            (1400, 5.545428444),
            (2000, 22.11176467),
            (3000, 41.57379367),
        ];
        let pts: Vec<_> = measured.iter().map(|&(n, ms)| point(n, ms)).collect();
        let fit = fit_points(&pts).unwrap();
        assert_eq!(fit.knee, Some(2000), "{fit:?}");
        // The quadratic over every point climbs steeper than N²; past the knee it does not.
        let all = crate::stats::slope(
            &measured.iter().map(|&(n, ms)| (crate::math::ln(n as f64), crate::math::ln(ms))).collect::<Vec<_>>(),
        );
        assert!(fit.exponent < 2.0 && all > fit.exponent, "past the knee {}, over all {all}", fit.exponent);
    }
}
