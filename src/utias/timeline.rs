//! The run as the filter consumes it: command changes and camera frames on one clock,
//! relative to the first odometry row, quantized to the recording's millisecond grid.
//!
//! This is also exactly what the compact export stores, so a replay from the export
//! and a replay from the CSV files feed the filter bit-identical inputs.

use nalgebra::Vector3;

use super::data::{interpolate_truth, Dataset, Legend, Result, TruthPose};

/// From `t` on, the robot is commanded (v, ω).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Command {
    /// Seconds since the run's start.
    pub t: f64,
    /// Commanded forward velocity (m/s).
    pub v: f64,
    /// Commanded turn rate (rad/s).
    pub omega: f64,
}

/// One camera reading: the barcode read (hidden from the filter in the unknown mode),
/// range and bearing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Reading {
    /// The barcode read.
    pub barcode: u32,
    /// Range (m), positive.
    pub range: f64,
    /// Bearing from the robot's heading (rad).
    pub bearing: f64,
}

/// The readings whose timestamps lie within [`Timeline::FRAME_WINDOW`] of the first:
/// one call of `EkfSlam::observe`.
#[derive(Debug, Clone, PartialEq)]
pub struct Frame {
    /// The first reading's time (s since the run's start).
    pub t: f64,
    /// The readings, in file order.
    pub readings: Vec<Reading>,
}

/// The run on one relative clock.
#[derive(Debug, Clone, PartialEq)]
pub struct Timeline {
    /// Unix time (s) of the first odometry row, the origin of every `t` below.
    pub t0: f64,
    /// The true pose at t = 0, interpolated: the filter's μx,0.
    pub initial_pose: Vector3<f64>,
    /// The commanded velocities, keeping only the rows where (v, ω) changes: a row that
    /// repeats the command in force changes nothing about the motion.
    pub commands: Vec<Command>,
    /// The camera frames inside [0, `end`], in time order.
    pub frames: Vec<Frame>,
    /// Ground truth (relative times), at full rate or decimated for the export.
    pub truth: Vec<TruthPose>,
    /// What the barcodes stand for, and the landmarks' truth.
    pub legend: Legend,
    /// The last odometry time: the end of the run.
    pub end: f64,
}

/// Seconds since `t0` on the millisecond grid the files are recorded on, so that times
/// written as integer milliseconds read back bit-identical.
pub fn quantize(t: f64, t0: f64) -> f64 {
    ((t - t0) * 1000.0).round() / 1000.0
}

impl Timeline {
    /// Readings this close (s) to a frame's first reading belong to that frame. The
    /// camera runs at about 4 Hz (0.236 s apart); readings of one image are stamped
    /// 0–1 ms apart.
    pub const FRAME_WINDOW: f64 = 0.05;

    /// Builds the timeline of a dataset. `truth_spacing` keeps one ground-truth sample per
    /// that many seconds (0 keeps all).
    ///
    /// # Errors
    /// Returns an error if the dataset has no odometry or its ground truth does not cover
    /// the first odometry time.
    pub fn from_dataset(data: &Dataset, truth_spacing: f64) -> Result<Timeline> {
        let Some(first) = data.odometry.first() else {
            return super::data::err("Odometry.csv", 0, "no rows");
        };
        let t0 = first.t;
        let Some(initial_pose) = data.truth_at(t0) else {
            return super::data::err("Groundtruth.csv", 0, "the ground truth does not cover the first odometry time");
        };
        let mut commands: Vec<Command> = Vec::new();
        for o in &data.odometry {
            let (v, omega) = commands.last().map_or((f64::NAN, f64::NAN), |c| (c.v, c.omega));
            if o.v != v || o.omega != omega {
                commands.push(Command { t: quantize(o.t, t0), v: o.v, omega: o.omega });
            }
        }
        let end = quantize(data.odometry.last().map_or(t0, |o| o.t), t0);
        let mut frames: Vec<Frame> = Vec::new();
        for m in &data.measurements {
            let t = quantize(m.t, t0);
            if !(0.0..=end).contains(&t) {
                continue;
            }
            let r = Reading { barcode: m.barcode, range: m.range, bearing: m.bearing };
            match frames.last_mut() {
                Some(f) if t - f.t <= Self::FRAME_WINDOW => f.readings.push(r),
                _ => frames.push(Frame { t, readings: vec![r] }),
            }
        }
        let mut truth: Vec<TruthPose> = Vec::new();
        for p in &data.ground_truth {
            let t = quantize(p.t, t0);
            if truth.last().is_none_or(|q| t - q.t >= truth_spacing && t > q.t) {
                truth.push(TruthPose { t, ..*p });
            }
        }
        Ok(Timeline { t0, initial_pose, commands, frames, truth, legend: data.legend.clone(), end })
    }

    /// The true pose at relative time `t`, interpolated; `None` outside the truth's span.
    pub fn truth_at(&self, t: f64) -> Option<Vector3<f64>> {
        interpolate_truth(&self.truth, t)
    }

    /// The same run cut at relative time `until` (commands, frames and truth after it
    /// dropped): the CI-sized slice.
    pub fn truncated(&self, until: f64) -> Timeline {
        Timeline {
            commands: self.commands.iter().copied().filter(|c| c.t <= until).collect(),
            frames: self.frames.iter().filter(|f| f.t <= until).cloned().collect(),
            truth: self.truth.iter().copied().filter(|p| p.t <= until + 1.0).collect(),
            end: self.end.min(until),
            ..self.clone()
        }
    }

    /// The run from relative time `from` on, as a run of its own: every time shifted by
    /// `from` (rounded to the millisecond grid, so the times stay on it), the initial pose
    /// the true pose at `from`, the frames from `from` on and the ground truth from a
    /// second before (for interpolation at the start). The command in force at `from`
    /// and those logged in the second before it are kept, at times ≤ 0: the replay
    /// applies each at its stamp plus the command delay, so one still delayed past
    /// `from` takes effect when it did in the whole run, and the others at once.
    ///
    /// Returns `None` if the ground truth does not cover `from` or `from` is not inside
    /// the run.
    pub fn starting_at(&self, from: f64) -> Option<Timeline> {
        let from = (from * 1000.0).round() / 1000.0;
        if !(from >= 0.0 && from < self.end) {
            return None;
        }
        let initial_pose = self.truth_at(from)?;
        let shift = |t: f64| ((t - from) * 1000.0).round() / 1000.0;
        let in_force = self.commands.iter().rposition(|c| c.t <= from - 1.0);
        let commands = self
            .commands
            .iter()
            .enumerate()
            .filter(|&(i, c)| Some(i) == in_force || c.t > from - 1.0)
            .map(|(_, c)| Command { t: shift(c.t).max(-1.0), ..*c })
            .collect();
        Some(Timeline {
            t0: self.t0 + from,
            initial_pose,
            commands,
            frames: self.frames.iter().filter(|f| f.t >= from).map(|f| Frame { t: shift(f.t), ..f.clone() }).collect(),
            truth: self.truth.iter().filter(|p| p.t >= from - 1.0).map(|p| TruthPose { t: shift(p.t), ..*p }).collect(),
            legend: self.legend.clone(),
            end: shift(self.end),
        })
    }

    /// The same run with every robot reading removed: a diagnostic of what the other
    /// robots cost the unknown-correspondence filter (it uses the barcodes, so it is
    /// not a result of that mode).
    pub fn without_robots(&self) -> Timeline {
        let mut t = self.clone();
        for f in &mut t.frames {
            f.readings.retain(|z| matches!(self.legend.subject_of(z.barcode), Some(super::data::Subject::Landmark(_))));
        }
        t.frames.retain(|f| !f.readings.is_empty());
        t
    }

    /// Events (command changes and frames) in time order.
    pub fn event_count(&self) -> usize {
        self.commands.len() + self.frames.len()
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn run() -> Timeline {
        Timeline {
            t0: 100.0,
            initial_pose: Vector3::zeros(),
            commands: vec![
                Command { t: 0.0, v: 0.1, omega: 0.0 },
                Command { t: 2.0, v: 0.2, omega: 0.1 },
                Command { t: 9.6, v: 0.3, omega: 0.0 },
                Command { t: 12.0, v: 0.0, omega: 0.0 },
            ],
            frames: (0..20)
                .map(|k| Frame { t: k as f64, readings: vec![Reading { barcode: 5, range: 1.0, bearing: 0.1 }] })
                .collect(),
            truth: (0..=40).map(|k| TruthPose { t: 0.5 * k as f64, x: 0.1 * k as f64, y: 0.0, theta: 0.0 }).collect(),
            legend: Legend::default(),
            end: 20.0,
        }
    }

    #[test]
    fn the_held_out_part_is_a_run_of_its_own() {
        let tl = run();
        let h = tl.starting_at(10.0004).unwrap();
        // Rounded to the millisecond grid, then every time shifted by it.
        assert_eq!(h.t0, 110.0);
        assert_eq!(h.end, 10.0);
        assert_eq!(h.initial_pose, tl.truth_at(10.0).unwrap());
        // The command in force a second before (logged at 2 s) at −1 s, the one logged in
        // that second (9.6 s) at its own time, the later ones shifted.
        let c: Vec<(f64, f64)> = h.commands.iter().map(|c| (c.t, c.v)).collect();
        assert_eq!(c, vec![(-1.0, 0.2), (-0.4, 0.3), (2.0, 0.0)]);
        assert_eq!(h.frames.first().map(|f| f.t), Some(0.0));
        assert_eq!(h.frames.len(), 10);
        assert_eq!(h.truth.first().map(|p| p.t), Some(-1.0));
        assert_eq!(h.truth_at(2.5), tl.truth_at(12.5));
        assert!(tl.starting_at(20.0).is_none() && tl.starting_at(-1.0).is_none());
    }
}
