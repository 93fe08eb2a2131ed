//! F6, counting (D1, D3): an observation update writes every entry of Σ, (3+2N)² of
//! them; a prediction writes a strip, Θ(N).

use serde::{Deserialize, Serialize};

use super::table::{Measured, Row, Target};
use crate::labs::{ScalingConfig, ScalingMeter, ScalingPoint};
use crate::SlamError;

/// The map sizes F6 counts at.
pub const F6_COUNTS: [usize; 3] = [8, 64, 256];

/// F6: the scaling meter's counts (and times) at each map size.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
pub struct F6 {
    /// One point per map size of [`F6_COUNTS`], in order (the meter's own serde form:
    /// `landmarks`, `dim`, `entriesPerUpdate`, `entriesPerPrediction`, `msPerUpdate`,
    /// `updates`, `covarianceBytes`).
    pub points: Vec<ScalingPoint>,
}

impl F6 {
    /// F6's rows of the figure table.
    pub fn rows(&self) -> Vec<Row> {
        let listed = |value: fn(&ScalingPoint) -> u64| {
            self.points.iter().map(|p| format!("N={}: {}", p.landmarks, value(p))).collect::<Vec<_>>().join(", ")
        };
        vec![
            Row::new(
                "F6",
                "Σ entries per observation update",
                "(3+2N)²",
                listed(|p| p.entries_per_update),
                Measured::Values(self.points.iter().map(|p| p.entries_per_update as f64).collect()),
                Target::Equal {
                    expected: self.points.iter().map(|p| ((3 + 2 * p.landmarks) as u64).pow(2) as f64).collect(),
                    formula: "(3+2N)²",
                },
            ),
            Row::new(
                "F6",
                "Σ entries per prediction",
                "Θ(N)",
                listed(|p| p.entries_per_prediction),
                Measured::Points(
                    self.points.iter().map(|p| [p.landmarks as f64, p.entries_per_prediction as f64]).collect(),
                ),
                Target::Linear { variable: "N" },
            ),
        ]
    }
}

/// F6 at the map sizes `counts`, five timed updates each; `clock` (ms) times them.
///
/// # Errors
/// Returns the scaling meter's [`SlamError`] for a count it refuses.
pub fn f6(counts: &[usize], clock: &mut dyn FnMut() -> f64) -> Result<F6, SlamError> {
    let mut meter =
        ScalingMeter::new(ScalingConfig { landmark_counts: counts.to_vec(), updates_per_point: 5, seed: 1 })?;
    let mut points = Vec::new();
    for &n in counts {
        points.push(meter.measure(n, clock)?);
    }
    Ok(F6 { points })
}
