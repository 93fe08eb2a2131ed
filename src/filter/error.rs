use core::fmt;

/// Everything that can go wrong in a filter call. A call that returns an error has left
/// the filter exactly as it was: inputs are validated before anything is written.
#[derive(Debug, Clone, PartialEq)]
pub enum SlamError {
    /// An input that must be a finite number was NaN or ±∞.
    NonFinite { what: &'static str, value: f64 },
    /// dt must be positive and no larger than the configured `max_dt`.
    InvalidTimeStep { dt: f64, max_dt: f64 },
    /// A feature's range must be positive.
    InvalidRange { range: f64 },
    /// No landmark carries this id.
    UnknownLandmark { id: u32 },
    /// A landmark index j with j ≥ N.
    LandmarkIndexOutOfRange { index: usize, count: usize },
    /// An innovation covariance S that is not positive definite, or a landmark so close
    /// to the robot that its bearing is undefined.
    NotPositiveDefinite { what: &'static str },
    /// Adding the landmarks this call could create would pass `max_landmarks`.
    CapacityExceeded { max_landmarks: usize, requested: usize },
    /// A configuration value is out of its domain.
    InvalidConfig { field: &'static str, reason: String },
    /// An imported state is inconsistent (wrong lengths, asymmetric Σ, …).
    InvalidState { reason: String },
}

impl fmt::Display for SlamError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            SlamError::NonFinite { what, value } => write!(f, "{what} must be a finite number, got {value}"),
            SlamError::InvalidTimeStep { dt, max_dt } => {
                write!(f, "dt must be positive and at most {max_dt} s, got {dt}")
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

pub type Result<T> = core::result::Result<T, SlamError>;

pub(crate) fn finite(what: &'static str, value: f64) -> Result<f64> {
    if value.is_finite() {
        Ok(value)
    } else {
        Err(SlamError::NonFinite { what, value })
    }
}
