//! The plain objects the modules return that are not a core type's own serde form: the
//! world as a lab draws it, the widgets' defaults, the covariance check, a figure-table
//! row and the real-data replay's snapshot and scores. Each is built from the core's
//! values here, once.

use serde::Serialize;

use ekf_slam::filter::psd::{Defect, TOLERANCE};
use ekf_slam::labs::figures::table::PrintedRow;
use ekf_slam::labs::figures::{FigureSetup, F5_GATES};
use ekf_slam::labs::{LoopLengthSweepConfig, SeedPoolConfig, WorldConfig, CHAPTER_GATE};
use ekf_slam::sim::Bounds;
use ekf_slam::utias::{self, Subject};
use ekf_slam::Event;

/// How finely the world's lap polyline samples each half turn (chords per turn: a chord
/// strays at most r (1 − cos(π/64)) from its arc, 1.2 mm per metre of turn radius).
const LAP_TURN_CHORDS: usize = 32;

/// The world a lab drives in, for drawing (`World`).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "World"))]
#[serde(rename_all = "camelCase")]
pub struct WorldJs {
    /// Beacon positions [[x, y], …], m; beacon j is landmark id j with known
    /// correspondences.
    beacons: Vec<[f64; 2]>,
    /// Length of each straight, m: the loop length.
    straight_length_m: f64,
    /// Radius of the two half turns, m.
    turn_radius_m: f64,
    /// Length of one lap, m.
    perimeter_m: f64,
    /// Frames one lap takes at the commanded speed (rounded up).
    steps_per_lap: usize,
    /// Time step, s.
    dt: f64,
    /// Sensor range limit, m.
    max_range: f64,
    /// Full field of view centred on the heading, rad.
    field_of_view: f64,
    /// The lap as the simulator's controller follows it: a closed polyline [[x, y], …] (m)
    /// from the start point (0, 0), counter-clockwise, back to it. Exact on the straights;
    /// each half turn in 32 chords through points of the path.
    lap_path: Vec<[f64; 2]>,
    /// The smallest box holding the whole lap and every beacon (no margin).
    bounds: Bounds,
}

impl From<&WorldConfig> for WorldJs {
    fn from(w: &WorldConfig) -> Self {
        WorldJs {
            beacons: w.beacons.clone(),
            straight_length_m: w.straight_length_m,
            turn_radius_m: w.turn_radius_m,
            perimeter_m: w.lap_length_m(),
            steps_per_lap: w.steps_per_lap(),
            dt: w.dt,
            max_range: w.sensor.max_range,
            field_of_view: w.sensor.field_of_view,
            lap_path: w.stadium().polyline(LAP_TURN_CHORDS),
            bounds: w.bounds(),
        }
    }
}

/// What the widgets show before they run anything (`RunDefaults`, from `runDefaults()`):
/// the runs module's defaults, without fetching it, and the chapter's gates.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "RunDefaults"))]
#[serde(rename_all = "camelCase")]
pub struct RunDefaultsJs {
    /// `SeedPool`: how many seeds, and the laps each drives.
    #[cfg_attr(feature = "typescript", ts(inline))]
    seed_pool: SeedPoolDefaults,
    /// `LoopLengthSweep`: runs per Monte Carlo, and batches at every loop length.
    #[cfg_attr(feature = "typescript", ts(inline))]
    loop_length_sweep: LoopSweepDefaults,
    /// The figure table's F5 pool: seeds per gate of a gate sweep whose numbers are the
    /// table's.
    #[cfg_attr(feature = "typescript", ts(inline))]
    gate_sweep: GateSweepDefaults,
    /// The chapter's γ_gate as it prints it (the χ²(2) quantile of 0.99 to two decimals):
    /// the gate the poisoned web's widget starts at.
    chapter_gate: f64,
    /// F5's gates, smallest first: exercise 6's and the chapter's.
    gate_presets: Vec<f64>,
}

/// `RunDefaults.seedPool`.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
struct SeedPoolDefaults {
    seeds: usize,
    laps: usize,
}

/// `RunDefaults.loopLengthSweep`.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
struct LoopSweepDefaults {
    runs: usize,
    batches: usize,
}

/// `RunDefaults.gateSweep`.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
struct GateSweepDefaults {
    seeds: usize,
}

impl RunDefaultsJs {
    /// The package's own numbers.
    pub fn new() -> Self {
        let pool = SeedPoolConfig::default();
        let sweep = LoopLengthSweepConfig::default();
        RunDefaultsJs {
            seed_pool: SeedPoolDefaults { seeds: pool.seeds, laps: pool.laps },
            loop_length_sweep: LoopSweepDefaults { runs: sweep.runs, batches: sweep.batches },
            gate_sweep: GateSweepDefaults { seeds: FigureSetup::default().f5_seeds },
            chapter_gate: CHAPTER_GATE,
            gate_presets: F5_GATES.to_vec(),
        }
    }
}

impl Default for RunDefaultsJs {
    fn default() -> Self {
        RunDefaultsJs::new()
    }
}

/// The result of `checkCovariance()` (`CovarianceCheck`): whether Σ (as stored) is a
/// covariance within the stated tolerance — finite, variances ≥ 0, rows without variance
/// zero, and the correlation matrix R = D^(-1/2) Σ D^(-1/2) with λ_min(R) ≥ −tolerance (a
/// Cholesky factorization of R + tolerance·I).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "CovarianceCheck"))]
#[serde(untagged)]
pub enum CovarianceCheckJs {
    /// Σ is a covariance.
    Passed {
        /// `true`.
        #[cfg_attr(feature = "typescript", ts(type = "true"))]
        ok: bool,
        /// τ.
        tolerance: f64,
    },
    /// Σ is not.
    Failed {
        /// `false`.
        #[cfg_attr(feature = "typescript", ts(type = "false"))]
        ok: bool,
        /// τ.
        tolerance: f64,
        /// Which condition failed first.
        #[cfg_attr(
            feature = "typescript",
            ts(type = "'length' | 'nonFinite' | 'negativeVariance' | 'zeroVarianceCovaries' | 'indefinite'")
        )]
        kind: &'static str,
        /// The first failing row of Σ.
        row: usize,
        /// What is wrong, in words ("row 17: the correlation matrix has an eigenvalue below
        /// −1e-9 …").
        message: String,
    },
}

impl From<Result<(), Defect>> for CovarianceCheckJs {
    fn from(check: Result<(), Defect>) -> Self {
        match check {
            Ok(()) => CovarianceCheckJs::Passed { ok: true, tolerance: TOLERANCE },
            Err(d) => CovarianceCheckJs::Failed {
                ok: false,
                tolerance: TOLERANCE,
                kind: d.kind(),
                row: d.row(),
                message: d.to_string(),
            },
        }
    }
}

/// One row of the figure table (`FigureRow`): the row as the table prints it, and whether
/// it was computed at the quick setting.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "FigureRow"))]
pub struct FigureRowJs<'a> {
    #[serde(flatten)]
    #[cfg_attr(feature = "typescript", ts(flatten))]
    row: PrintedRow<'a>,
    /// Computed at the quick setting, not the README's sizes.
    quick: bool,
}

impl<'a> FigureRowJs<'a> {
    /// `row` as JS sees it, computed at the quick setting or not.
    pub fn new(row: PrintedRow<'a>, quick: bool) -> Self {
        FigureRowJs { row, quick }
    }
}

/// What a UTIAS reading's barcode stands for (`UtiasSubject`): a landmark's subject
/// number, or another robot (real clutter).
#[derive(Debug, Clone, Copy, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "UtiasSubject"))]
pub struct SubjectJs {
    /// The subject number.
    subject: u32,
    /// True for another robot (subjects 1–5), false for a landmark (6–20).
    robot: bool,
}

impl From<Subject> for SubjectJs {
    fn from(s: Subject) -> Self {
        match s {
            Subject::Landmark(n) => SubjectJs { subject: n, robot: false },
            Subject::Robot(n) => SubjectJs { subject: n, robot: true },
        }
    }
}

/// One filter landmark of the real-data replay (`UtiasLandmark`).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "UtiasLandmark"))]
pub struct LandmarkJs {
    /// The filter's id (the subject number with known correspondences).
    id: u32,
    /// x, m.
    x: f64,
    /// y, m.
    y: f64,
    /// Σ_jj as [xx, xy, yy].
    covariance: [f64; 3],
    /// The majority subject of the readings that made and updated it; absent before any.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    identity: Option<SubjectJs>,
}

/// The fate of one reading of the last frame (`UtiasOutcome`).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "UtiasOutcome"))]
pub struct OutcomeJs {
    /// The reading's true subject (the truth, which the unknown-correspondence filter does
    /// not read).
    truth: SubjectJs,
    /// What the filter made of it.
    event: Event,
}

/// The replay after a `step` (`UtiasSnapshot`): everything `<ekf-real-data>` draws.
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "UtiasSnapshot"))]
#[serde(rename_all = "camelCase")]
pub struct SnapshotJs {
    /// Seconds since the run's start.
    t: f64,
    /// Events consumed so far.
    events_done: u32,
    /// Every event has been consumed.
    done: bool,
    /// The motion-capture pose at `t` (interpolated); absent outside its span.
    #[serde(skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    true_pose: Option<[f64; 3]>,
    /// The filter's pose [x, y, θ].
    estimated_pose: [f64; 3],
    /// Σxx as [xx, xy, xθ, yy, yθ, θθ].
    pose_covariance: [f64; 6],
    /// Odometry alone, integrated from the same start.
    dead_reckoning: [f64; 3],
    /// The filter's landmarks.
    landmarks: Vec<LandmarkJs>,
    /// The fates of the last frame's readings (empty after a command step).
    last_frame: Vec<OutcomeJs>,
}

impl From<&utias::Snapshot> for SnapshotJs {
    fn from(s: &utias::Snapshot) -> Self {
        SnapshotJs {
            t: s.t,
            events_done: s.events_done as u32,
            done: s.done,
            true_pose: s.true_pose,
            estimated_pose: s.estimated_pose,
            pose_covariance: s.pose_covariance,
            dead_reckoning: s.dead_reckoning,
            landmarks: s
                .landmarks
                .iter()
                .map(|l| LandmarkJs {
                    id: l.id,
                    x: l.x,
                    y: l.y,
                    covariance: l.covariance,
                    identity: l.identity.map(SubjectJs::from),
                })
                .collect(),
            last_frame: s.last_frame.iter().map(|o| OutcomeJs { truth: o.subject.into(), event: o.event }).collect(),
        }
    }
}

/// The replay's scores so far against the ground truth (`UtiasSummary`).
#[derive(Debug, Clone, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "UtiasSummary"))]
#[serde(rename_all = "camelCase")]
pub struct SummaryJs {
    /// The correspondences: known (barcodes) or unknown.
    #[cfg_attr(feature = "typescript", ts(type = "'known' | 'unknown'"))]
    mode: &'static str,
    /// Instants scored: every event (command change and frame) inside the ground truth.
    instants: u32,
    /// Camera frames.
    frames: u32,
    /// Pose RMSE, m.
    pose_rmse_m: f64,
    /// Odometry's pose RMSE, m.
    dead_reckoning_rmse_m: f64,
    /// Over the filter landmarks that own a true landmark.
    landmark_rmse_m: f64,
    /// True landmarks some filter landmark owns.
    landmarks_mapped: u32,
    /// Filter landmarks alive.
    landmarks_in_filter: u32,
    /// Mean pose NEES.
    mean_nees: f64,
    /// Fraction of instants whose NEES lies inside its band.
    nees_inside_fraction: f64,
    /// Correct matches / all matches (a match is correct when the reading's true subject
    /// is the matched landmark's identity).
    precision: f64,
    /// Correct matches of landmark readings / readings of landmarks.
    recall: f64,
    /// Filter landmarks alive whose majority subject is another robot.
    robot_landmarks_surviving: u32,
    /// Filter landmarks alive whose majority subject is a landmark another filter landmark
    /// owns.
    duplicates: u32,
}

impl From<&utias::Summary> for SummaryJs {
    fn from(s: &utias::Summary) -> Self {
        SummaryJs {
            mode: s.mode.name(),
            instants: s.instants as u32,
            frames: s.frames as u32,
            pose_rmse_m: s.pose_rmse_m,
            dead_reckoning_rmse_m: s.dead_reckoning_rmse_m,
            landmark_rmse_m: s.landmark_rmse_m,
            landmarks_mapped: s.landmarks_mapped as u32,
            landmarks_in_filter: s.landmarks_in_filter as u32,
            mean_nees: s.mean_nees,
            nees_inside_fraction: s.nees_inside_fraction,
            precision: s.precision,
            recall: s.recall,
            robot_landmarks_surviving: s.robot_landmarks_surviving as u32,
            duplicates: s.duplicates as u32,
        }
    }
}
