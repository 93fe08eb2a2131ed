//! Running the filter over a [`Timeline`] in time order; [`super::score`] scores it
//! against the ground truth.
//!
//! Between two events (a command change or a camera frame) the pose is predicted with
//! the command in force, in equal sub-steps of at most [`ReplayConfig::step`] seconds;
//! at a frame the filter then observes once. The sub-steps make the process noise
//! independent of how densely the odometry happens to be logged: R_t's standard
//! deviations grow with the distance of one step, so the variance over a stretch is a
//! sum over steps and would otherwise depend on the logging rate.

use nalgebra::Vector3;
use serde::{Deserialize, Serialize};

use super::data::{Legend, Result, Subject, UtiasError};
use super::fit::SensorBias;
pub use super::mode::Mode;
use super::score::{Owner, Scorer, Summary};
use super::timeline::{Frame, Reading, Timeline};
use crate::filter::models::motion;
use crate::filter::{Config, EkfSlam, Event, Feature};

/// Everything a replay is configured by.
///
/// Serde form (the compact export's `config`): `filter` as [`Config`]'s flat object of
/// camelCase keys, the other fields under their own names, `bias` as
/// `{ range, bearing }`, and `known_outlier_nis` as a number or `null` for ∞ (which JSON
/// cannot spell). Reading does not validate: [`super::read_compact`] does.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReplayConfig {
    /// The filter's configuration; `initial_pose` is overwritten by the timeline's.
    pub filter: Config,
    /// Longest prediction sub-step (s).
    pub step: f64,
    /// k_v, the driven velocity per commanded (identified): v = k_v v_cmd.
    pub velocity_scale: f64,
    /// k_ω, the driven turn rate per commanded (identified): ω = k_ω ω_cmd.
    pub omega_scale: f64,
    /// A command logged at t takes effect at t + `command_delay` (identified).
    pub command_delay: f64,
    /// Subtracted from every reading before the filter sees it (the identified bias).
    pub bias: SensorBias,
    /// A frame stamped t is folded in at t + `time_offset` (the identified clock offset).
    pub time_offset: f64,
    /// Known correspondences only: a reading whose NIS against its named landmark
    /// exceeds this is dropped as an outlier (∞ keeps all).
    #[serde(with = "infinity_as_null")]
    pub known_outlier_nis: f64,
}

/// A threshold that may be +∞, as a number or `null`.
mod infinity_as_null {
    use serde::{Deserialize, Deserializer, Serializer};

    pub fn serialize<S: Serializer>(v: &f64, s: S) -> Result<S::Ok, S::Error> {
        if v.is_finite() {
            s.serialize_f64(*v)
        } else {
            s.serialize_none()
        }
    }

    pub fn deserialize<'de, D: Deserializer<'de>>(d: D) -> Result<f64, D::Error> {
        Ok(Option::<f64>::deserialize(d)?.unwrap_or(f64::INFINITY))
    }
}

/// What one call of [`Replayer::advance`] did.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum StepKind {
    /// A command change took effect.
    Command,
    /// The filter observed frame `index` of the timeline.
    Frame {
        /// The frame's index in [`Timeline::frames`].
        index: usize,
    },
}

/// One feature's fate, with the truth behind it (for scoring).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Outcome {
    /// The reading's true subject.
    pub subject: Subject,
    /// What the filter did with it.
    pub event: Event,
}

/// The filter, the dead-reckoning integrator and the scoring, stepping through a
/// timeline one event at a time. It borrows the timeline per call, so an owner can hold
/// both (see [`super::UtiasReplay`]).
#[derive(Debug, Clone)]
pub struct Replayer {
    mode: Mode,
    config: ReplayConfig,
    filter: EkfSlam,
    dead_reckoning: Vector3<f64>,
    t: f64,
    v: f64,
    omega: f64,
    next_command: usize,
    next_frame: usize,
    scorer: Scorer,
    last_outcomes: Vec<Outcome>,
    confirmation: Option<Confirmation>,
    /// Unknown correspondences with a confirmation lifecycle: the landmarks not yet
    /// confirmed.
    tentative: Vec<Tentative>,
}

/// A landmark under the confirmation lifecycle, not yet confirmed.
#[derive(Debug, Clone, Copy, PartialEq)]
struct Tentative {
    /// The filter landmark's id.
    id: u32,
    /// The frame it was born in.
    born_frame: usize,
    /// `Matched` events since.
    matches: u32,
}

/// A track-confirmation lifecycle the replay can run on top of the filter, for the
/// report's sweep (it is off in the results; docs/utias.md says why): a landmark born
/// by association is *tentative* until it has been matched `confirm_after` times and is
/// at least `confirm_span` frames old; a tentative landmark still unconfirmed
/// `confirm_window` frames after its birth is retired (`EkfSlam::retire_landmark`: its
/// rows and columns deleted). The rule sees only the filter's events, never a barcode.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Confirmation {
    /// Matches a tentative landmark needs to be confirmed.
    pub confirm_after: u32,
    /// Frames since its birth it needs too.
    pub confirm_span: u32,
    /// Frames after its birth at which an unconfirmed landmark is retired.
    pub confirm_window: u32,
}

/// A reading as the filter is given it.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct CorrectedReading {
    /// The reading's true subject (for scoring only).
    pub subject: Subject,
    /// The range with the identified bias subtracted (m), positive.
    pub range: f64,
    /// The bearing with the identified bias subtracted (rad).
    pub bearing: f64,
}

/// A reading as the filter is given it; `None` for a reading the replay drops before
/// the filter (an unknown barcode, or a corrected range ≤ 0).
pub fn corrected_reading(legend: &Legend, bias: &SensorBias, r: &Reading) -> Option<CorrectedReading> {
    // The loader guarantees every barcode is in the legend.
    let subject = legend.subject_of(r.barcode)?;
    let (range, bearing) = (r.range - bias.range_error(r.range, r.bearing), r.bearing - bias.bearing_error(r.bearing));
    if range.is_nan() || range <= 0.0 {
        return None;
    }
    Some(CorrectedReading { subject, range, bearing })
}

fn filter_error(e: crate::filter::SlamError, t: f64) -> UtiasError {
    UtiasError { file: "replay", line: 0, reason: format!("the filter refused the input at t = {t} s: {e}") }
}

impl Replayer {
    /// A filter at the timeline's initial pose, before the first event.
    ///
    /// # Errors
    /// Returns an error for a prediction step that is not positive, or the filter's refusal
    /// of the configuration.
    pub fn new(timeline: &Timeline, mode: Mode, config: &ReplayConfig) -> Result<Replayer> {
        if !(config.step.is_finite() && config.step > 0.0) {
            return Err(UtiasError {
                file: "replay",
                line: 0,
                reason: format!("the prediction step must be positive, got {}", config.step),
            });
        }
        let mut fc = config.filter.clone();
        fc.initial_pose = timeline.initial_pose;
        let filter = EkfSlam::new(fc).map_err(|e| filter_error(e, 0.0))?;
        Ok(Replayer {
            mode,
            config: config.clone(),
            filter,
            dead_reckoning: timeline.initial_pose,
            t: 0.0,
            v: 0.0,
            omega: 0.0,
            next_command: 0,
            next_frame: 0,
            scorer: Scorer::new(),
            last_outcomes: Vec::new(),
            confirmation: None,
            tentative: Vec::new(),
        })
    }

    /// The same replayer with a confirmation lifecycle (unknown correspondences only: with
    /// known correspondences the caller names every landmark).
    ///
    /// # Errors
    /// Returns an error if `confirm_window` does not exceed `confirm_span` (no landmark
    /// could be confirmed).
    pub fn with_confirmation(mut self, c: Confirmation) -> Result<Replayer> {
        if c.confirm_window <= c.confirm_span {
            return Err(UtiasError {
                file: "replay",
                line: 0,
                reason: format!(
                    "confirm_window ({}) must exceed confirm_span ({}): no landmark could be confirmed",
                    c.confirm_window, c.confirm_span
                ),
            });
        }
        self.confirmation = Some(c);
        Ok(self)
    }

    /// Runs the confirmation lifecycle after a frame's update (see [`Confirmation`]):
    /// counts births and matches, confirms, and retires the tentative landmarks whose
    /// window has passed, appending their `Retired` events.
    fn confirm(&mut self, mut events: Vec<Event>) -> Vec<Event> {
        let Some(c) = self.confirmation.filter(|_| self.mode == Mode::Unknown) else { return events };
        let frame = self.next_frame;
        for ev in &events {
            match *ev {
                Event::Born { landmark } => {
                    self.tentative.push(Tentative { id: landmark, born_frame: frame, matches: 0 })
                }
                Event::Matched { landmark, .. } => {
                    if let Some(t) = self.tentative.iter_mut().find(|t| t.id == landmark) {
                        t.matches += 1;
                    }
                }
                _ => {}
            }
        }
        let alive = self.filter.landmark_ids();
        let filter = &mut self.filter;
        self.tentative.retain(|&Tentative { id, born_frame: born, matches }| {
            if !alive.contains(&id) {
                return false; // retired by its existence log-odds
            }
            let age = (frame - born) as u32;
            if matches >= c.confirm_after && age >= c.confirm_span {
                return false; // confirmed: from now on only existence can retire it
            }
            if age >= c.confirm_window {
                if filter.retire_landmark(id).is_ok() {
                    events.push(Event::Retired { landmark: id });
                }
                return false;
            }
            true
        });
        events
    }

    /// The filter.
    pub fn filter(&self) -> &EkfSlam {
        &self.filter
    }
    /// The configuration replayed.
    pub fn config(&self) -> &ReplayConfig {
        &self.config
    }
    /// The correspondences given.
    pub fn mode(&self) -> Mode {
        self.mode
    }
    /// The current time (s since the run's start).
    pub fn time(&self) -> f64 {
        self.t
    }
    /// The dead-reckoning pose: the same (scaled, delayed) commands integrated without
    /// any reading.
    pub fn dead_reckoning(&self) -> Vector3<f64> {
        self.dead_reckoning
    }
    /// Index of the next command change to consume.
    pub fn next_command(&self) -> usize {
        self.next_command
    }
    /// Index of the next frame to consume.
    pub fn next_frame(&self) -> usize {
        self.next_frame
    }
    /// Events consumed so far.
    pub fn events_done(&self) -> usize {
        self.next_command + self.next_frame
    }
    /// Every event of `timeline` consumed.
    pub fn done(&self, timeline: &Timeline) -> bool {
        self.next_command >= timeline.commands.len() && self.next_frame >= timeline.frames.len()
    }
    /// The fates of the last frame's readings.
    pub fn last_outcomes(&self) -> &[Outcome] {
        &self.last_outcomes
    }
    /// The majority subject of filter landmark `id`'s features so far.
    pub fn identity(&self, id: u32) -> Option<Subject> {
        self.scorer.identity(id)
    }

    /// Predicts the filter and the dead reckoning from the current time to `t`.
    fn predict_to(&mut self, t: f64) -> Result<()> {
        let dt = t - self.t;
        if dt <= 0.0 {
            return Ok(());
        }
        let n = (dt / self.config.step).ceil().max(1.0) as usize;
        let h = dt / n as f64;
        for _ in 0..n {
            self.filter.predict(self.v, self.omega, h).map_err(|e| filter_error(e, t))?;
            self.dead_reckoning = motion(&self.dead_reckoning, self.v, self.omega, h);
        }
        self.t = t;
        Ok(())
    }

    /// Consumes the next event; `Ok(None)` at the end of the timeline. Returns the
    /// filter's refusal of an input as an error (the filter keeps its state before it).
    pub fn advance(&mut self, timeline: &Timeline) -> Result<Option<StepKind>> {
        let c = timeline.commands.get(self.next_command);
        let f = timeline.frames.get(self.next_frame);
        let kind = match (c, f) {
            (None, None) => return Ok(None),
            // A command stamped at a frame's instant is applied first; both follow the
            // prediction up to that instant, so the order only matters afterwards.
            (Some(c), Some(f)) if c.t + self.config.command_delay <= f.t + self.config.time_offset => StepKind::Command,
            (Some(_), None) => StepKind::Command,
            _ => StepKind::Frame { index: self.next_frame },
        };
        match kind {
            StepKind::Command => {
                let c = *c.expect("chosen above");
                self.predict_to(c.t + self.config.command_delay)?;
                self.v = self.config.velocity_scale * c.v;
                self.omega = self.config.omega_scale * c.omega;
                self.next_command += 1;
            }
            StepKind::Frame { index } => {
                let frame = &timeline.frames[index];
                // Frames keep their order under a common shift; a shift that would
                // move a frame before the current time is folded in now.
                self.predict_to(frame.t + self.config.time_offset)?;
                self.observe(timeline, frame)?;
                self.next_frame += 1;
            }
        }
        self.score(timeline);
        Ok(Some(kind))
    }

    /// Runs to the end of the timeline; stops at the first error [`Replayer::advance`]
    /// returns.
    pub fn run(&mut self, timeline: &Timeline) -> Result<()> {
        while self.advance(timeline)?.is_some() {}
        Ok(())
    }

    fn observe(&mut self, timeline: &Timeline, frame: &Frame) -> Result<()> {
        let legend = &timeline.legend;
        let mut features = Vec::with_capacity(frame.readings.len());
        let mut subjects = Vec::with_capacity(frame.readings.len());
        for r in &frame.readings {
            let Some(CorrectedReading { subject, range, bearing }) = corrected_reading(legend, &self.config.bias, r)
            else {
                continue;
            };
            self.scorer.reading(subject);
            let feature = match (self.mode, subject) {
                (Mode::Known, Subject::Robot(_)) => continue,
                (Mode::Known, Subject::Landmark(s)) => {
                    if self.is_outlier(s, range, bearing) {
                        self.scorer.outlier();
                        continue;
                    }
                    Feature::known(range, bearing, s)
                }
                (Mode::Unknown, _) => Feature::bare(range, bearing),
            };
            features.push(feature);
            subjects.push(subject);
        }
        // Called once per frame, also when every reading was dropped: the existence
        // bookkeeping counts the misses of this frame.
        let events = self.filter.observe(&features).map_err(|e| filter_error(e, frame.t))?;
        self.last_outcomes.clear();
        let events = self.confirm(events);
        self.scorer.frame(&events, &subjects);
        // Events past the features (retirements) belong to no reading.
        self.last_outcomes.extend(events.iter().zip(&subjects).map(|(&event, &subject)| Outcome { subject, event }));
        Ok(())
    }

    /// Is the NIS of a known-correspondence reading against its landmark — the filter's own
    /// νᵀS⁻¹ν at its configured linearization — above `known_outlier_nis`? (The filter
    /// itself never gates a named landmark.)
    fn is_outlier(&self, id: u32, range: f64, bearing: f64) -> bool {
        if !self.config.known_outlier_nis.is_finite() {
            return false;
        }
        let Some(j) = self.filter.index_of(id) else { return false };
        match self.filter.innovation(j, &nalgebra::Vector2::new(range, bearing)) {
            Ok(inn) => inn.nis > self.config.known_outlier_nis,
            Err(_) => false,
        }
    }

    fn score(&mut self, timeline: &Timeline) {
        let Some(truth) = timeline.truth_at(self.t) else { return };
        self.scorer.instant(&self.filter, &self.dead_reckoning, &truth);
    }

    /// Each true landmark's owner: the filter landmark alive now whose identity it is and
    /// which holds the most of its features (see [`Scorer::owners`]).
    pub fn owners(&self) -> Vec<Owner> {
        self.scorer.owners(&self.filter.landmark_ids())
    }

    /// The scores so far (see [`Scorer::summary`] for the definitions).
    pub fn summary(&self, timeline: &Timeline) -> Summary {
        self.scorer.summary(&self.filter, timeline, self.mode, self.next_frame)
    }
}
