//! The chapter's world: a seeded simulator of the apartment, the lap and the sensor.
//!
//! Everything here is *truth*; the filter never reads it. The setup is the chapter's,
//! "deliberately rigged in the filter's favour":
//!
//! - **Motion.** The true robot moves along the exact arc of the commanded (v, ω)
//!   ([`models::motion`]) and then receives body-frame noise (along track, cross track,
//!   heading) drawn from exactly the variances of [`models::process_noise_body`], the
//!   function the filter's R_t is built from. The filter receives the commanded (v, ω).
//! - **Prior.** The true initial pose is drawn from N(0, diag(σ₀²)) with the filter's
//!   σ₀ = (0.05 m, 0.05 m, 0.02 rad); the filter starts at 0, which defines the frame.
//! - **Sensor.** Every beacon inside the detector's range and field of view is detected
//!   with range and bearing noise of exactly the filter's Q; clutter arrives as a
//!   Poisson number of detections per frame, uniform over the sensor's footprint.
//!   Every detection carries its true beacon label (`None` for clutter), for
//!   bookkeeping only.
//!
//! **Geometry.** The world frame is the start pose's nominal frame. The lap is a
//! stadium driven counter-clockwise: an outbound straight along y = 0 from x = 0 to
//! x = L (L = `straight_length_m`, "the loop length"), a half turn of radius r about
//! (L, r), the return straight along y = 2r, and a half turn about (0, r) back to the
//! start. The apartment's 8 beacons form a west cluster (x ≈ −1.4…1.2, y = ±2, around
//! the start) and an east cluster (x ≈ 10…12.4, y ≈ −2.0…−2.5, south of the outbound
//! lane); see [`CHAPTER_BEACONS`]. The corridor between the clusters holds no beacon,
//! and the 3 m detector cannot see across it: the east turn and the return straight
//! are the blind stretch that the loop closure ends.
//!
//! **Randomness.** [`Rng`] is ChaCha8 (the same stream on every platform) with
//! Box–Muller normals and Knuth's Poisson sampler written with [`crate::math`]'s libm
//! functions, so the wasm build reproduces native runs bit for bit. Motion, sensor
//! noise, clutter and the detections' order use four independent streams of one seed,
//! so turning the clutter up does not change the trajectory.

use core::f64::consts::PI;

use nalgebra::Vector3;
use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};
use serde::Serialize;

use crate::filter::{models, NoiseConfig, SensorConfig, SlamError};
use crate::math::{atan2, cos, exp, ln, sin, wrap_angle};

// ------------------------------------------------------------------------------ RNG

/// A seeded, portable random source: ChaCha8 with Box–Muller normals.
#[derive(Debug, Clone)]
pub struct Rng {
    inner: ChaCha8Rng,
    /// Box–Muller makes normals in pairs; the second waits here.
    spare: Option<f64>,
}

impl Rng {
    /// Stream 0 of `seed`.
    pub fn new(seed: u64) -> Self {
        Rng::with_stream(seed, 0)
    }

    /// An independent stream of the same seed (ChaCha's 64-bit stream id).
    pub fn with_stream(seed: u64, stream: u64) -> Self {
        let mut inner = ChaCha8Rng::seed_from_u64(seed);
        inner.set_stream(stream);
        Rng { inner, spare: None }
    }

    /// The next 64 uniformly random bits of the stream.
    pub fn next_u64(&mut self) -> u64 {
        self.inner.next_u64()
    }

    /// Uniform on [0, 1) with 53 random bits.
    pub fn uniform(&mut self) -> f64 {
        (self.inner.next_u64() >> 11) as f64 * (1.0 / (1u64 << 53) as f64)
    }

    /// A standard normal, by Box–Muller with libm's ln, sin and cos.
    pub fn normal(&mut self) -> f64 {
        if let Some(z) = self.spare.take() {
            return z;
        }
        // 1 − U lies in (0, 1], so the logarithm is finite.
        let u1 = 1.0 - self.uniform();
        let u2 = self.uniform();
        let radius = (-2.0 * ln(u1)).sqrt();
        let angle = 2.0 * PI * u2;
        self.spare = Some(radius * sin(angle));
        radius * cos(angle)
    }

    /// A Poisson(λ) count by Knuth's product of uniforms, in chunks of λ ≤ 16 so that
    /// e^(−λ) never underflows (a sum of independent Poissons is Poisson).
    pub fn poisson(&mut self, lambda: f64) -> u32 {
        // NaN and non-positive rates give no events (validation keeps them out anyway).
        if lambda.is_nan() || lambda <= 0.0 {
            return 0;
        }
        let mut left = lambda;
        let mut count = 0u32;
        while left > 0.0 {
            let chunk = left.min(16.0);
            left -= chunk;
            let limit = exp(-chunk);
            let mut product = self.uniform();
            while product > limit {
                count += 1;
                product *= self.uniform();
            }
        }
        count
    }
}

// ------------------------------------------------------------------------------ config

/// Largest clutter rate the simulator accepts (false detections per frame).
pub const MAX_CLUTTER_RATE: f64 = 100.0;

/// Every parameter of the world. `WorldConfig::default()` is the chapter's apartment.
#[derive(Debug, Clone, PartialEq)]
pub struct WorldConfig {
    /// Beacon positions (m), world frame.
    pub beacons: Vec<[f64; 2]>,
    /// Length of each of the stadium's two straights (m): the loop length.
    pub straight_length_m: f64,
    /// Radius of the two half turns (m).
    pub turn_radius_m: f64,
    /// Commanded forward speed (m/s).
    pub speed: f64,
    /// Time step (s).
    pub dt: f64,
    /// Pure-pursuit look-ahead distance along the path (m).
    pub lookahead_m: f64,
    /// Odometry and sensor noise: the simulator draws it, the filter assumes it.
    pub noise: NoiseConfig,
    /// The detector's range and field of view (shared with the filter).
    pub sensor: SensorConfig,
    /// Expected false detections per frame (Poisson), uniform over the footprint.
    pub clutter_rate: f64,
    /// Probability that a beacon in view is detected.
    pub detection_probability: f64,
    /// σ₀ = (σx, σy, σθ) of the prior the true start pose is drawn from.
    pub initial_sigma: [f64; 3],
    /// Report each frame's detections in a random order (a detector's output order
    /// carries no identity); `false` lists beacons by index, then clutter.
    pub shuffle_detections: bool,
}

/// The apartment's beacons: a west cluster around the start and an east cluster
/// across the blind corridor.
///
/// The west beacons sit 2 m either side of the outbound lane, so the start sees all
/// four and the return lane (y = 3) sees the two between the lanes, 1 m away: that is
/// where the loop closes. No beacon lies within 0.5 m of the path. The east beacons all sit south of the outbound lane, 2–2.5 m
/// from it and 4–4.5 m from the return lane, beyond the detector's 3 m: the robot maps
/// them once per lap and then drives the east turn and the whole return straight
/// blind, so its ellipse swells until a west beacon comes back into view. The east
/// beacons come in two pairs 0.54 m apart, close enough that a wide association gate
/// (γ = 20) confuses them once the pose has drifted (exercise 6's right-hand branch).
pub const CHAPTER_BEACONS: [[f64; 2]; 8] = [
    // west
    [-0.8, 2.0],
    [-1.4, -2.0],
    [0.5, 2.0],
    [1.2, -2.0],
    // east: two pairs, each 0.54 m apart, which a wide gate confuses
    [10.0, -2.0],
    [10.5, -2.2],
    [11.9, -2.3],
    [12.4, -2.5],
];

/// The detector's field of view: 270°, so beacons abeam and somewhat behind stay in
/// view (and the start pose sees every west beacon).
pub const CHAPTER_FIELD_OF_VIEW: f64 = 1.5 * PI;

/// The detector's range (m): it cannot see across the 8.8 m corridor between the
/// clusters, nor from the return lane to the east beacons.
pub const CHAPTER_MAX_RANGE: f64 = 3.0;

impl Default for WorldConfig {
    fn default() -> Self {
        WorldConfig {
            beacons: CHAPTER_BEACONS.to_vec(),
            straight_length_m: 14.0,
            turn_radius_m: 1.5,
            speed: 0.75,
            dt: 0.1,
            lookahead_m: 0.5,
            noise: NoiseConfig::default(),
            sensor: SensorConfig { max_range: CHAPTER_MAX_RANGE, field_of_view: CHAPTER_FIELD_OF_VIEW },
            clutter_rate: 0.0,
            detection_probability: 1.0,
            initial_sigma: [0.05, 0.05, 0.02],
            shuffle_detections: true,
        }
    }
}

fn invalid(field: &'static str, reason: String) -> SlamError {
    SlamError::InvalidConfig { field, reason }
}

fn check_positive(field: &'static str, v: f64) -> Result<(), SlamError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(invalid(field, format!("must be a positive finite number, got {v}")))
    }
}

impl WorldConfig {
    /// The chapter's apartment with another loop length.
    pub fn with_loop_length(straight_length_m: f64) -> Self {
        WorldConfig { straight_length_m, ..WorldConfig::default() }
    }

    /// Checks every field; a simulator is never built from an invalid config.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] naming the first field out of its domain (the
    /// field names are the Rust ones; the wasm layer reports them camelCase).
    pub fn validate(&self) -> Result<(), SlamError> {
        check_positive("straight_length_m", self.straight_length_m)?;
        check_positive("turn_radius_m", self.turn_radius_m)?;
        check_positive("speed", self.speed)?;
        check_positive("dt", self.dt)?;
        check_positive("lookahead_m", self.lookahead_m)?;
        check_positive("max_range", self.sensor.max_range)?;
        let fov = self.sensor.field_of_view;
        if !(fov.is_finite() && fov > 0.0 && fov <= 2.0 * PI) {
            return Err(invalid("field_of_view", format!("must be in (0, 2π], got {fov}")));
        }
        let n = &self.noise;
        for (field, v) in [
            ("along_track", n.along_track),
            ("cross_track", n.cross_track),
            ("heading_per_metre", n.heading_per_metre),
            ("heading_per_radian", n.heading_per_radian),
        ] {
            if !(v.is_finite() && v >= 0.0) {
                return Err(invalid(field, format!("must be a non-negative finite number, got {v}")));
            }
        }
        check_positive("sigma_r", n.sigma_r)?;
        check_positive("sigma_phi", n.sigma_phi)?;
        if !(self.clutter_rate.is_finite() && (0.0..=MAX_CLUTTER_RATE).contains(&self.clutter_rate)) {
            return Err(invalid(
                "clutter_rate",
                format!("must be in [0, {MAX_CLUTTER_RATE}] detections per frame, got {}", self.clutter_rate),
            ));
        }
        let p = self.detection_probability;
        if !(p.is_finite() && (0.0..=1.0).contains(&p)) {
            return Err(invalid("detection_probability", format!("must be in [0, 1], got {p}")));
        }
        for s in self.initial_sigma {
            if !(s.is_finite() && s >= 0.0) {
                return Err(invalid("initial_sigma", format!("must be non-negative and finite, got {s}")));
            }
        }
        if self.beacons.iter().flatten().any(|v| !v.is_finite()) {
            return Err(invalid("beacons", "every coordinate must be finite".into()));
        }
        if self.beacons.len() > u32::MAX as usize {
            return Err(invalid("beacons", "too many beacons".into()));
        }
        Ok(())
    }

    /// Length of one lap: 2L + 2πr.
    pub fn lap_length_m(&self) -> f64 {
        2.0 * self.straight_length_m + 2.0 * PI * self.turn_radius_m
    }

    /// Frames one lap takes at the commanded speed (rounded up).
    pub fn steps_per_lap(&self) -> usize {
        libm::ceil(self.lap_length_m() / (self.speed * self.dt)) as usize
    }

    /// The stadium lap of this world.
    pub fn stadium(&self) -> Stadium {
        Stadium { straight: self.straight_length_m, radius: self.turn_radius_m }
    }

    /// The smallest box holding the whole lap and every beacon: the area worth drawing.
    pub fn bounds(&self) -> Bounds {
        self.beacons.iter().fold(self.stadium().bounds(), |b, &p| b.including(p))
    }
}

// ------------------------------------------------------------------------------ path

/// The closed stadium path, parameterized by arc length s ∈ [0, 2L + 2πr).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Stadium {
    /// L, the length of each straight (m).
    pub straight: f64,
    /// r, the radius of the two half turns (m).
    pub radius: f64,
}

/// An axis-aligned box in the world frame (m): `xmin ≤ x ≤ xmax`, `ymin ≤ y ≤ ymax`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
pub struct Bounds {
    /// Smallest x.
    pub xmin: f64,
    /// Largest x.
    pub xmax: f64,
    /// Smallest y.
    pub ymin: f64,
    /// Largest y.
    pub ymax: f64,
}

impl Bounds {
    /// The smallest box holding `self` and the point `p`.
    pub fn including(self, p: [f64; 2]) -> Bounds {
        Bounds {
            xmin: self.xmin.min(p[0]),
            xmax: self.xmax.max(p[0]),
            ymin: self.ymin.min(p[1]),
            ymax: self.ymax.max(p[1]),
        }
    }
}

impl Stadium {
    /// One lap's length, 2L + 2πr.
    pub fn perimeter(&self) -> f64 {
        2.0 * self.straight + 2.0 * PI * self.radius
    }

    /// The lap as a closed polyline, starting and ending at the start point (0, 0), in
    /// the direction of travel: each straight by its two end points, each half turn by
    /// `turn_chords` equal chords (at least one) through points of [`Stadium::point`].
    /// A chord's greatest distance from its arc is r (1 − cos(π / 2n)).
    pub fn polyline(&self, turn_chords: usize) -> Vec<[f64; 2]> {
        let (l, half) = (self.straight, PI * self.radius);
        let n = turn_chords.max(1);
        let mut out = Vec::with_capacity(2 * n + 3);
        // Outbound straight, east turn, return straight, west turn: each segment's
        // points from its start, the next segment supplying its end.
        for (start, chords, length) in [(0.0, 1, l), (l, n, half), (l + half, 1, l), (2.0 * l + half, n, half)] {
            for k in 0..chords {
                out.push(self.point(start + length * k as f64 / chords as f64));
            }
        }
        out.push(self.point(0.0));
        out
    }

    /// The lap's bounding box: x ∈ [−r, L + r], y ∈ [0, 2r].
    pub fn bounds(&self) -> Bounds {
        let (l, r) = (self.straight, self.radius);
        Bounds { xmin: -r, xmax: l + r, ymin: 0.0, ymax: 2.0 * r }
    }

    /// The path point at arc length s (any real s; the path is periodic).
    pub fn point(&self, s: f64) -> [f64; 2] {
        let (l, r) = (self.straight, self.radius);
        let p = self.perimeter();
        let s = s - p * libm::floor(s / p);
        let half = PI * r;
        if s < l {
            [s, 0.0]
        } else if s < l + half {
            let a = (s - l) / r;
            [l + r * sin(a), r - r * cos(a)]
        } else if s < 2.0 * l + half {
            [l - (s - l - half), 2.0 * r]
        } else {
            let a = (s - 2.0 * l - half) / r;
            [-r * sin(a), r + r * cos(a)]
        }
    }

    /// The arc length of the point of the path nearest (x, y), in [0, perimeter).
    pub fn project(&self, x: f64, y: f64) -> f64 {
        let (l, r) = (self.straight, self.radius);
        let half = PI * r;
        let mut best = (f64::INFINITY, 0.0);
        let mut consider = |s: f64| {
            let q = self.point(s);
            let d = (q[0] - x).powi(2) + (q[1] - y).powi(2);
            if d < best.0 {
                best = (d, s);
            }
        };
        consider(x.clamp(0.0, l));
        consider(l + (l - x.clamp(0.0, l)) + half);
        // East turn: the angle from the centre (l, r), measured from straight down.
        let a_east = atan2(x - l, r - y).clamp(0.0, PI);
        consider(l + a_east * r);
        let a_west = atan2(-x, y - r).clamp(0.0, PI);
        consider(2.0 * l + half + a_west * r);
        best.1
    }
}

// ------------------------------------------------------------------------------ simulator

/// One detection: range and bearing in the robot frame, and the true beacon label
/// (an index into `WorldConfig::beacons`; `None` for clutter).
///
/// Serialized as `{ r, phi, beacon? }` (the keys of a JS feature), `beacon` absent for
/// clutter.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
pub struct Detection {
    /// Range r (m).
    #[serde(rename = "r")]
    pub range: f64,
    /// Bearing φ (rad) from the heading, in (−π, π].
    #[serde(rename = "phi")]
    pub bearing: f64,
    /// The true beacon's index; `None` for clutter.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    pub beacon: Option<usize>,
}

/// One simulated frame: the control given to the filter, the true pose after it, and
/// the detections taken there.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct Frame {
    /// Frames simulated so far (1 for the first).
    pub step: usize,
    /// The commanded forward speed v (m/s) the filter predicts with.
    pub v: f64,
    /// The commanded turn rate ω (rad/s).
    pub omega: f64,
    /// The frame's time step (s).
    pub dt: f64,
    /// The true pose (x, y, θ) after the frame's motion.
    pub true_pose: [f64; 3],
    /// The detections taken at that pose.
    pub detections: Vec<Detection>,
}

/// The true world: the robot, its controller and its detector.
#[derive(Debug, Clone)]
pub struct Simulator {
    config: WorldConfig,
    path: Stadium,
    motion_rng: Rng,
    sensor_rng: Rng,
    clutter_rng: Rng,
    order_rng: Rng,
    pose: Vector3<f64>,
    /// Unwrapped path progress (m): laps = progress / perimeter.
    progress: f64,
    frame: Frame,
}

impl Simulator {
    /// A world at its seeded true start pose, before the first frame.
    ///
    /// # Errors
    /// [`SlamError::InvalidConfig`] naming the first field of `config` that fails
    /// [`WorldConfig::validate`].
    pub fn new(config: WorldConfig, seed: u64) -> Result<Self, SlamError> {
        config.validate()?;
        let mut motion_rng = Rng::with_stream(seed, 0);
        let s0 = config.initial_sigma;
        let pose = Vector3::new(
            s0[0] * motion_rng.normal(),
            s0[1] * motion_rng.normal(),
            wrap_angle(s0[2] * motion_rng.normal()),
        );
        let path = config.stadium();
        let mut progress = path.project(pose[0], pose[1]);
        if progress > 0.5 * path.perimeter() {
            // Just behind the start point: progress is slightly negative, not a lap.
            progress -= path.perimeter();
        }
        let frame = Frame { dt: config.dt, true_pose: [pose[0], pose[1], pose[2]], ..Frame::default() };
        Ok(Simulator {
            path,
            motion_rng,
            sensor_rng: Rng::with_stream(seed, 1),
            clutter_rng: Rng::with_stream(seed, 2),
            order_rng: Rng::with_stream(seed, 3),
            pose,
            progress,
            frame,
            config,
        })
    }

    /// The world's parameters.
    pub fn config(&self) -> &WorldConfig {
        &self.config
    }
    /// The lap the controller follows.
    pub fn path(&self) -> &Stadium {
        &self.path
    }
    /// The true beacon positions (m); beacon j is landmark id j with known correspondences.
    pub fn beacons(&self) -> &[[f64; 2]] {
        &self.config.beacons
    }
    /// The true pose (x, y, θ).
    pub fn true_pose(&self) -> Vector3<f64> {
        self.pose
    }
    /// Laps completed along the path (fractional).
    pub fn laps(&self) -> f64 {
        self.progress / self.path.perimeter()
    }
    /// The last frame (step 0 before the first `step`).
    pub fn frame(&self) -> &Frame {
        &self.frame
    }

    /// Pure pursuit: steer the true robot toward the path point one look-ahead ahead
    /// of its own projection. The arc through the target has curvature 2 sin α / d.
    fn control(&mut self) -> (f64, f64) {
        let p = self.path.perimeter();
        let s = self.path.project(self.pose[0], self.pose[1]);
        // Unwrap the projection to the branch nearest the previous progress.
        let k = libm::round((self.progress - s) / p);
        self.progress = s + k * p;
        let target = self.path.point(self.progress + self.config.lookahead_m);
        let dx = target[0] - self.pose[0];
        let dy = target[1] - self.pose[1];
        let d = (dx * dx + dy * dy).sqrt().max(1e-6);
        let alpha = wrap_angle(atan2(dy, dx) - self.pose[2]);
        let v = self.config.speed;
        (v, 2.0 * v * sin(alpha) / d)
    }

    /// Advances the world one frame and returns it.
    pub fn step(&mut self) -> &Frame {
        let (v, omega) = self.control();
        let dt = self.config.dt;
        self.move_robot(v, omega, dt);
        self.detect();
        self.frame.step += 1;
        self.frame.v = v;
        self.frame.omega = omega;
        self.frame.dt = dt;
        self.frame.true_pose = [self.pose[0], self.pose[1], self.pose[2]];
        &self.frame
    }

    /// The exact arc, then body-frame noise with exactly the filter's variances.
    fn move_robot(&mut self, v: f64, omega: f64, dt: f64) {
        let (var, rotation) = models::process_noise_body(&self.config.noise, self.pose[2], v, omega, dt);
        let along = var[0].sqrt() * self.motion_rng.normal();
        let cross = var[1].sqrt() * self.motion_rng.normal();
        let heading = var[2].sqrt() * self.motion_rng.normal();
        let world = rotation * nalgebra::Vector2::new(along, cross);
        let next = models::motion(&self.pose, v, omega, dt);
        self.pose = Vector3::new(next[0] + world[0], next[1] + world[1], wrap_angle(next[2] + heading));
    }

    fn detect(&mut self) {
        let sensor = self.config.sensor;
        let noise = self.config.noise;
        let half_fov = 0.5 * sensor.field_of_view;
        self.frame.detections.clear();
        for (b, beacon) in self.config.beacons.iter().enumerate() {
            let dx = beacon[0] - self.pose[0];
            let dy = beacon[1] - self.pose[1];
            let r = (dx * dx + dy * dy).sqrt();
            let phi = wrap_angle(atan2(dy, dx) - self.pose[2]);
            if r > sensor.max_range || phi.abs() > half_fov {
                continue;
            }
            // Every in-view beacon consumes the same draws whether or not it is
            // detected, so the detection probability does not shift later noise.
            let hit = self.sensor_rng.uniform() < self.config.detection_probability;
            let range = r + noise.sigma_r * self.sensor_rng.normal();
            let bearing = wrap_angle(phi + noise.sigma_phi * self.sensor_rng.normal());
            if hit && range > 0.0 {
                self.frame.detections.push(Detection { range, bearing, beacon: Some(b) });
            }
        }
        let count = self.clutter_rng.poisson(self.config.clutter_rate);
        for _ in 0..count {
            // Uniform over the sector of radius R and angle fov: r = R √U.
            let range = sensor.max_range * (1.0 - self.clutter_rng.uniform()).sqrt();
            let bearing = wrap_angle((self.clutter_rng.uniform() - 0.5) * sensor.field_of_view);
            self.frame.detections.push(Detection { range, bearing, beacon: None });
        }
        if self.config.shuffle_detections {
            // Fisher–Yates, from its own stream so the noise draws do not depend on it.
            let d = &mut self.frame.detections;
            for i in (1..d.len()).rev() {
                let j = (self.order_rng.next_u64() % (i as u64 + 1)) as usize;
                d.swap(i, j);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn stadium_projection_inverts_the_parameterization() {
        let path = Stadium { straight: 14.0, radius: 1.5 };
        let p = path.perimeter();
        for i in 0..200 {
            let s = p * i as f64 / 200.0;
            let q = path.point(s);
            let back = path.project(q[0], q[1]);
            let diff = (back - s).abs().min(p - (back - s).abs());
            assert!(diff < 1e-9, "s = {s}, back = {back}");
        }
    }

    #[test]
    fn the_lap_polyline_lies_on_the_path_and_fills_its_bounds() {
        let path = Stadium { straight: 14.0, radius: 1.5 };
        let n = 32;
        let line = path.polyline(n);
        assert_eq!(line.len(), 2 * n + 3);
        assert_eq!(line[0], [0.0, 0.0]);
        assert_eq!(line[line.len() - 1], [0.0, 0.0]);
        // Every vertex is on the path, and consecutive vertices advance along it by a
        // straight's length or by one chord's arc, in the direction of travel.
        let mut travelled = 0.0;
        for w in line.windows(2) {
            let (a, b) = (w[0], w[1]);
            let s = path.project(b[0], b[1]);
            let q = path.point(s);
            assert!((q[0] - b[0]).hypot(q[1] - b[1]) < 1e-12, "{b:?} is off the path");
            let chord = (b[0] - a[0]).hypot(b[1] - a[1]);
            let arc = PI * path.radius / n as f64;
            let want = if (chord - path.straight).abs() < 1e-9 {
                path.straight
            } else {
                2.0 * path.radius * (0.5 * arc / path.radius).sin()
            };
            assert!((chord - want).abs() < 1e-9, "chord {chord} between {a:?} and {b:?}");
            travelled += if want == path.straight { path.straight } else { arc };
        }
        assert!((travelled - path.perimeter()).abs() < 1e-9, "{travelled}");
        let b = path.bounds();
        assert!(line.iter().all(|p| p[0] >= b.xmin && p[0] <= b.xmax && p[1] >= b.ymin && p[1] <= b.ymax));
        let max = |f: &dyn Fn(&[f64; 2]) -> f64| line.iter().map(f).fold(f64::NEG_INFINITY, f64::max);
        assert!((max(&|p| -p[0]) + b.xmin).abs() < 1e-12 && (max(&|p| p[0]) - b.xmax).abs() < 1e-12);
        assert!((max(&|p| -p[1]) + b.ymin).abs() < 1e-12 && (max(&|p| p[1]) - b.ymax).abs() < 1e-12);
        // The world's box adds the beacons.
        let w = WorldConfig::default();
        let wb = w.bounds();
        assert_eq!(wb.ymin, CHAPTER_BEACONS.iter().map(|p| p[1]).fold(f64::INFINITY, f64::min));
        assert_eq!(wb.xmax, w.straight_length_m + w.turn_radius_m);
        assert!(wb.ymin < b.ymin, "the east beacons lie south of the outbound lane");
        assert!(CHAPTER_BEACONS
            .iter()
            .all(|p| p[0] >= wb.xmin && p[0] <= wb.xmax && p[1] >= wb.ymin && p[1] <= wb.ymax));
    }

    #[test]
    fn normals_have_unit_variance_and_poisson_its_mean() {
        let mut rng = Rng::new(7);
        let n = 200_000;
        let (mut s1, mut s2) = (0.0, 0.0);
        for _ in 0..n {
            let z = rng.normal();
            s1 += z;
            s2 += z * z;
        }
        let mean = s1 / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01 && (var - 1.0).abs() < 0.01, "{mean} {var}");
        for lambda in [0.5, 3.0, 40.0] {
            let m = 50_000;
            let total: u64 = (0..m).map(|_| rng.poisson(lambda) as u64).sum();
            let avg = total as f64 / m as f64;
            assert!((avg - lambda).abs() < 4.0 * (lambda / m as f64).sqrt() + 1e-3, "{lambda}: {avg}");
        }
    }
}
