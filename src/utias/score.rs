//! Scoring a replay against the truth: each filter landmark's identity (the majority
//! subject of the readings behind it), the matches and their correctness, and the pose
//! errors and NEES at every instant. None of it reaches the filter.

use nalgebra::Vector3;

use super::data::Subject;
use super::mode::Mode;
use super::timeline::Timeline;
use crate::filter::consistency::mean_chi2_band;
use crate::filter::{EkfSlam, Event};

/// How many of a filter landmark's features came from one subject.
#[derive(Debug, Clone, Copy, PartialEq)]
struct SubjectCount {
    subject: Subject,
    count: u32,
}

/// Association bookkeeping of one filter landmark: how many of the features that
/// created or updated it came from each subject.
#[derive(Debug, Clone, PartialEq)]
struct Tally {
    landmark: u32,
    counts: Vec<SubjectCount>,
}

impl Tally {
    fn add(&mut self, s: Subject) {
        match self.counts.iter_mut().find(|c| c.subject == s) {
            Some(c) => c.count += 1,
            None => self.counts.push(SubjectCount { subject: s, count: 1 }),
        }
    }
    /// The majority subject (ties to the first seen).
    fn identity(&self) -> Option<Subject> {
        let mut best: Option<SubjectCount> = None;
        for &c in &self.counts {
            if best.is_none_or(|b| c.count > b.count) {
                best = Some(c);
            }
        }
        best.map(|b| b.subject)
    }
    fn count_of(&self, s: Subject) -> u32 {
        self.counts.iter().find(|c| c.subject == s).map_or(0, |c| c.count)
    }
}

/// One `Matched` event: the filter landmark matched and the reading's true subject.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Match {
    landmark: u32,
    subject: Subject,
}

/// A true landmark's owner in the filter (see [`Scorer::owners`]).
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub struct Owner {
    /// The filter landmark's id.
    pub landmark: u32,
    /// The true landmark's subject number.
    pub subject: u32,
}

/// Running error sums at the filter's instants.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
struct Sums {
    instants: usize,
    pose_se: f64,
    dr_se: f64,
    nees: f64,
    nees_inside: usize,
    /// Position error at the last scored instant.
    last_error: f64,
}

/// The scores of a replay, as the report prints them.
#[derive(Debug, Clone, PartialEq)]
pub struct Summary {
    /// Which correspondences the filter was given.
    pub mode: Mode,
    /// Instants scored: every event (command change and frame) inside the ground truth.
    pub instants: usize,
    /// Frames consumed.
    pub frames: usize,
    /// RMS over instants of the filter's position error (m).
    pub pose_rmse_m: f64,
    /// RMS over instants of the dead-reckoning position error (m).
    pub dead_reckoning_rmse_m: f64,
    /// RMS position error of the filter landmarks that own a true landmark (see
    /// [`Scorer::owners`]); NaN if none does (m).
    pub landmark_rmse_m: f64,
    /// True landmarks with an owner.
    pub landmarks_mapped: usize,
    /// Filter landmarks alive at the end.
    pub landmarks_in_filter: usize,
    /// Mean over instants of the pose NEES.
    pub mean_nees: f64,
    /// Fraction of instants whose pose NEES lies inside the single-run 95 % band.
    pub nees_inside_fraction: f64,
    /// At the last instant inside the ground truth (m); NaN if none was.
    pub final_position_error_m: f64,
    /// Correct matches / all matches (a match is correct when the reading's true subject
    /// is the matched landmark's identity).
    pub precision: f64,
    /// As `precision`, but every match of a robot reading counts as wrong.
    pub strict_precision: f64,
    /// Correct matches of landmark readings / readings of landmarks.
    pub recall: f64,
    /// `Matched` events.
    pub matches: usize,
    /// Of those, the correct ones.
    pub correct_matches: usize,
    /// Readings of true landmarks given to the filter or dropped as outliers.
    pub landmark_readings: usize,
    /// Readings of other robots (dropped with known correspondences).
    pub robot_readings: usize,
    /// Robot readings matched to a landmark whose identity is a true landmark.
    pub robot_readings_matched_to_landmarks: usize,
    /// Filter landmarks alive at the end whose majority subject is a robot.
    pub robot_landmarks_surviving: usize,
    /// Filter landmarks ever born whose majority subject is a robot.
    pub robot_landmarks_born: usize,
    /// Filter landmarks alive at the end whose majority subject is a landmark another
    /// filter landmark owns.
    pub duplicates: usize,
    /// `Born` events of readings.
    pub born: usize,
    /// `Retired` events.
    pub retired: usize,
    /// `Rejected` events.
    pub rejected: usize,
    /// Known correspondences: readings dropped by the NIS outlier gate.
    pub outliers_dropped: usize,
}

/// The bookkeeping of one replay against the truth, fed by the replayer event by event.
#[derive(Debug, Clone)]
pub struct Scorer {
    tallies: Vec<Tally>,
    matches: Vec<Match>,
    landmark_readings: usize,
    robot_readings: usize,
    born: usize,
    retired: usize,
    rejected: usize,
    outliers: usize,
    sums: Sums,
    band: (f64, f64),
}

impl Default for Scorer {
    fn default() -> Self {
        Scorer::new()
    }
}

impl Scorer {
    /// Nothing scored yet.
    pub fn new() -> Scorer {
        Scorer {
            tallies: Vec::new(),
            matches: Vec::new(),
            landmark_readings: 0,
            robot_readings: 0,
            born: 0,
            retired: 0,
            rejected: 0,
            outliers: 0,
            sums: Sums::default(),
            band: mean_chi2_band(1, 3, 0.95),
        }
    }

    /// Counts a reading of `subject` that reached the replay (after the bias correction).
    pub fn reading(&mut self, subject: Subject) {
        match subject {
            Subject::Robot(_) => self.robot_readings += 1,
            Subject::Landmark(_) => self.landmark_readings += 1,
        }
    }

    /// Counts a reading dropped by the outlier gate.
    pub fn outlier(&mut self) {
        self.outliers += 1;
    }

    /// Books one frame's events: event i belongs to the feature of true subject
    /// `subjects[i]` (events past the features — retirements — have none).
    pub fn frame(&mut self, events: &[Event], subjects: &[Subject]) {
        for (i, ev) in events.iter().enumerate() {
            match *ev {
                Event::Matched { landmark, .. } | Event::Born { landmark } if i < subjects.len() => {
                    let s = subjects[i];
                    match self.tallies.iter_mut().find(|t| t.landmark == landmark) {
                        Some(t) => t.add(s),
                        None => {
                            self.tallies.push(Tally { landmark, counts: vec![SubjectCount { subject: s, count: 1 }] })
                        }
                    }
                    if matches!(ev, Event::Matched { .. }) {
                        self.matches.push(Match { landmark, subject: s });
                    } else {
                        self.born += 1;
                    }
                }
                Event::Rejected { .. } => self.rejected += 1,
                Event::Retired { .. } => self.retired += 1,
                _ => {}
            }
        }
    }

    /// Scores one instant: the filter's and the dead reckoning's position against
    /// `truth`, and the filter's pose NEES.
    pub fn instant(&mut self, filter: &EkfSlam, dead_reckoning: &Vector3<f64>, truth: &Vector3<f64>) {
        let p = filter.pose();
        let dr = dead_reckoning;
        self.sums.instants += 1;
        self.sums.pose_se += (p[0] - truth[0]).powi(2) + (p[1] - truth[1]).powi(2);
        self.sums.dr_se += (dr[0] - truth[0]).powi(2) + (dr[1] - truth[1]).powi(2);
        self.sums.last_error = ((p[0] - truth[0]).powi(2) + (p[1] - truth[1]).powi(2)).sqrt();
        if let Ok(e) = filter.nees(truth) {
            self.sums.nees += e;
            if e >= self.band.0 && e <= self.band.1 {
                self.sums.nees_inside += 1;
            }
        }
    }

    /// The majority subject of filter landmark `id`'s features so far.
    pub fn identity(&self, id: u32) -> Option<Subject> {
        self.tallies.iter().find(|t| t.landmark == id).and_then(Tally::identity)
    }

    /// Each true landmark's owner: among the filter landmarks in `alive` whose identity
    /// it is, the one holding the most of its features (the first of equals). Sorted by
    /// subject.
    pub fn owners(&self, alive: &[u32]) -> Vec<Owner> {
        /// The best candidate so far for one subject.
        struct Best {
            subject: u32,
            landmark: u32,
            count: u32,
        }
        let mut best: Vec<Best> = Vec::new();
        for t in self.tallies.iter().filter(|t| alive.contains(&t.landmark)) {
            let Some(Subject::Landmark(s)) = t.identity() else { continue };
            let c = t.count_of(Subject::Landmark(s));
            match best.iter_mut().find(|b| b.subject == s) {
                Some(b) if c > b.count => *b = Best { subject: s, landmark: t.landmark, count: c },
                Some(_) => {}
                None => best.push(Best { subject: s, landmark: t.landmark, count: c }),
            }
        }
        // Subjects are unique, so sorting by subject alone orders them fully.
        best.sort_unstable_by_key(|b| b.subject);
        best.into_iter().map(|b| Owner { landmark: b.landmark, subject: b.subject }).collect()
    }

    /// The scores so far of a replay in `mode` that has consumed `frames` frames and
    /// holds `filter`.
    ///
    /// * A filter landmark's **identity** is the majority subject of the features that
    ///   created or updated it (its `Born` and `Matched` events).
    /// * A `Matched` event is **correct** when the reading's true subject equals the
    ///   matched filter landmark's identity.
    /// * **precision** = correct matches / all matches; **strict precision** counts every
    ///   match of a robot reading as wrong (a robot tracked as a landmark is not a map
    ///   feature); **recall** = correct matches of landmark readings / landmark readings
    ///   (a reading that gave birth or went to the provisional list is not a match, so
    ///   recall stays a little below 1 by construction).
    /// * Landmark RMSE is taken over the owners (see [`Scorer::owners`]).
    pub fn summary(&self, filter: &EkfSlam, timeline: &Timeline, mode: Mode, frames: usize) -> Summary {
        let alive = filter.landmark_ids();
        let owners = self.owners(&alive);
        let mut se = 0.0;
        for o in &owners {
            let (Some(j), Some(truth)) = (filter.index_of(o.landmark), timeline.legend.landmark(o.subject)) else {
                continue;
            };
            let m = filter.landmark_mean(j).expect("index_of gave a valid slot");
            se += (m[0] - truth.x).powi(2) + (m[1] - truth.y).powi(2);
        }
        let identity_of = |id: u32| self.identity(id);
        let correct = self.matches.iter().filter(|m| identity_of(m.landmark) == Some(m.subject)).count();
        let correct_landmark = self
            .matches
            .iter()
            .filter(|m| matches!(m.subject, Subject::Landmark(_)) && identity_of(m.landmark) == Some(m.subject))
            .count();
        let robot_to_landmark = self
            .matches
            .iter()
            .filter(|m| {
                matches!(m.subject, Subject::Robot(_)) && matches!(identity_of(m.landmark), Some(Subject::Landmark(_)))
            })
            .count();
        let robot_ids: Vec<u32> = self
            .tallies
            .iter()
            .filter(|t| matches!(t.identity(), Some(Subject::Robot(_))))
            .map(|t| t.landmark)
            .collect();
        let duplicates = alive
            .iter()
            .filter(|&&id| {
                matches!(identity_of(id), Some(Subject::Landmark(_))) && !owners.iter().any(|o| o.landmark == id)
            })
            .count();
        let n = self.sums.instants.max(1) as f64;
        let ratio = |a: usize, b: usize| if b == 0 { 0.0 } else { a as f64 / b as f64 };
        Summary {
            mode,
            instants: self.sums.instants,
            frames,
            pose_rmse_m: (self.sums.pose_se / n).sqrt(),
            dead_reckoning_rmse_m: (self.sums.dr_se / n).sqrt(),
            landmark_rmse_m: if owners.is_empty() { f64::NAN } else { (se / owners.len() as f64).sqrt() },
            landmarks_mapped: owners.len(),
            landmarks_in_filter: alive.len(),
            mean_nees: self.sums.nees / n,
            nees_inside_fraction: self.sums.nees_inside as f64 / n,
            final_position_error_m: if self.sums.instants > 0 { self.sums.last_error } else { f64::NAN },
            precision: ratio(correct, self.matches.len()),
            strict_precision: ratio(correct_landmark, self.matches.len()),
            recall: ratio(correct_landmark, self.landmark_readings),
            matches: self.matches.len(),
            correct_matches: correct,
            landmark_readings: self.landmark_readings,
            robot_readings: self.robot_readings,
            robot_readings_matched_to_landmarks: robot_to_landmark,
            robot_landmarks_surviving: alive.iter().filter(|id| robot_ids.contains(id)).count(),
            robot_landmarks_born: robot_ids.len(),
            duplicates,
            born: self.born,
            retired: self.retired,
            rejected: self.rejected,
            outliers_dropped: self.outliers,
        }
    }
}
