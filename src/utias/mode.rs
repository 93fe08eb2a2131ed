//! The replay's correspondence mode, read by the replay (what the filter is given) and by
//! the scoring (what it is judged on): its own module, below both.

/// Correspondences known (the barcode names the landmark; robots dropped) or unknown
/// (every reading bare, the robots left in as clutter).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Mode {
    /// Every reading names its landmark; robot readings are dropped.
    Known,
    /// Every reading is bare; robot readings stay in, as clutter.
    Unknown,
}

impl Mode {
    /// `"known"` or `"unknown"`.
    pub fn name(&self) -> &'static str {
        match self {
            Mode::Known => "known",
            Mode::Unknown => "unknown",
        }
    }
}
