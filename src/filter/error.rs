use core::fmt;

/// Everything that can go wrong in a filter call. A call that returns an error has left
/// the filter exactly as it was: inputs are validated before anything is written.
#[derive(Debug, Clone, PartialEq)]
#[non_exhaustive]
pub enum SlamError {
    /// An input that must be a finite number was NaN or ±∞, or a finite input would make
    /// a result overflow.
    NonFinite {
        /// What was not finite.
        what: &'static str,
        /// The offending value (∞ or NaN; for an overflowing result, its first non-finite entry).
        value: f64,
    },
    /// dt must be positive and no larger than the configured `max_dt`.
    InvalidTimeStep {
        /// The refused time step (s).
        dt: f64,
        /// The configured upper bound (s).
        max_dt: f64,
    },
    /// A finite input beyond the plausibility limit the config sets for it (a speed, a
    /// turn rate, a measured range, or a step that would take the robot beyond
    /// `max_position`): refused before anything changes.
    Implausible {
        /// The input, as the chapter writes it (`v`, `ω`, `r`, `the predicted x`).
        what: &'static str,
        /// Its value.
        value: f64,
        /// The config field holding the limit (`max_speed`, `max_turn_rate`,
        /// `max_measurement_range`).
        field: &'static str,
        /// The limit.
        limit: f64,
        /// The unit of value and limit.
        unit: &'static str,
    },
    /// A feature's range must be positive.
    InvalidRange {
        /// The refused range (m).
        range: f64,
    },
    /// No landmark carries this id.
    UnknownLandmark {
        /// The id asked for (`u32::MAX` when a feature carried no id where one was needed).
        id: u32,
    },
    /// A landmark index j with j ≥ N.
    LandmarkIndexOutOfRange {
        /// The refused slot j.
        index: usize,
        /// N, the number of landmarks.
        count: usize,
    },
    /// An innovation covariance S that is not positive definite, or a landmark so close
    /// to the robot that its bearing is undefined.
    NotPositiveDefinite {
        /// Which matrix.
        what: &'static str,
    },
    /// Adding the landmarks this call could create would pass `max_landmarks`.
    CapacityExceeded {
        /// The configured cap on N.
        max_landmarks: usize,
        /// The N the call would have reached.
        requested: usize,
    },
    /// A configuration value is out of its domain.
    InvalidConfig {
        /// The field's name.
        field: &'static str,
        /// Why it was refused.
        reason: String,
    },
    /// An imported state is inconsistent (wrong lengths, asymmetric Σ, …).
    InvalidState {
        /// What is inconsistent.
        reason: String,
    },
}

impl SlamError {
    /// The message ([`Display`](fmt::Display)) with every config field it names (of
    /// [`SlamError::InvalidConfig`] and [`SlamError::Implausible`]) spelled by `name`: the
    /// wasm layer passes the JS (camelCase) key.
    pub fn message_naming_fields(&self, name: impl Fn(&'static str) -> String) -> String {
        match self {
            SlamError::InvalidConfig { field, reason } => format!("invalid config field `{}`: {reason}", name(field)),
            SlamError::Implausible { what, value, field, limit, unit } => {
                implausible(what, *value, &name(field), *limit, unit)
            }
            other => other.to_string(),
        }
    }
}

fn implausible(what: &str, value: f64, field: &str, limit: f64, unit: &str) -> String {
    format!("{what} = {value} {unit} is implausible: its magnitude must be at most {field} = {limit} {unit}")
}

impl fmt::Display for SlamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SlamError::NonFinite { what, value } => write!(f, "{what} must be a finite number, got {value}"),
            SlamError::InvalidTimeStep { dt, max_dt } => {
                write!(f, "dt must be positive and at most {max_dt} s, got {dt}")
            }
            SlamError::Implausible { what, value, field, limit, unit } => {
                f.write_str(&implausible(what, *value, field, *limit, unit))
            }
            SlamError::InvalidRange { range } => write!(f, "a feature's range must be positive, got {range}"),
            SlamError::UnknownLandmark { id } => write!(f, "no landmark has id {id}"),
            SlamError::LandmarkIndexOutOfRange { index, count } => {
                write!(f, "landmark index {index} is out of range: the map has {count} landmarks")
            }
            SlamError::NotPositiveDefinite { what } => write!(f, "{what} is not positive definite"),
            SlamError::CapacityExceeded { max_landmarks, requested } => write!(
                f,
                "capacity exceeded: this call could raise the map to {requested} landmarks, above max_landmarks = {max_landmarks}"
            ),
            SlamError::InvalidConfig { field, reason } => write!(f, "invalid config field `{field}`: {reason}"),
            SlamError::InvalidState { reason } => write!(f, "invalid state: {reason}"),
        }
    }
}

impl std::error::Error for SlamError {}

/// The result of a fallible filter call.
pub type Result<T> = core::result::Result<T, SlamError>;

pub(crate) fn finite(what: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SlamError::NonFinite { what, value })
    }
}
