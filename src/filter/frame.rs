//! A sensor frame's vocabulary: the [`Feature`] per detection that
//! [`EkfSlam::observe`](super::EkfSlam::observe) takes and the [`Event`] per feature (and
//! per retired landmark) it returns. Their own module, below the association, the
//! correction, JCBB and the fold (`observe.rs`), which all name them.

use nalgebra::Vector2;
use serde::{Deserialize, Serialize};

#[cfg(doc)]
use super::{Association, EkfSlam};

/// One detected feature: range and bearing in the robot frame, and — for known
/// correspondences — the landmark's external id. Serde form: `{ r, phi, id? }`.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(deny_unknown_fields)]
pub struct Feature {
    /// Range r (m); [`EkfSlam::observe`] requires it finite and positive.
    #[serde(rename = "r")]
    pub range: f64,
    /// Bearing φ (rad) from the robot's heading, counter-clockwise positive; finite (any
    /// value: innovations wrap it).
    #[serde(rename = "phi")]
    pub bearing: f64,
    /// `Some(id)`: a known correspondence (update that landmark, or give birth to it the
    /// first time it is seen). `None`: the filter associates.
    #[serde(default, skip_serializing_if = "Option::is_none")]
    #[cfg_attr(feature = "typescript", ts(optional))]
    pub id: Option<u32>,
}

impl Feature {
    /// A feature with a known correspondence: landmark `id`.
    pub fn known(range: f64, bearing: f64, id: u32) -> Self {
        Feature { range, bearing, id: Some(id) }
    }
    /// A feature without an id: the filter associates it (D5).
    pub fn bare(range: f64, bearing: f64) -> Self {
        Feature { range, bearing, id: None }
    }
    pub(super) fn z(&self) -> Vector2<f64> {
        Vector2::new(self.range, self.bearing)
    }
}

/// What became of one feature, or of one landmark at the end of a frame. Serde form:
/// `{ kind, …fields }` with the variant's name camelCase in `kind` (`"mapFull"`).
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "SlamEvent"))]
#[serde(tag = "kind", rename_all = "camelCase")]
#[non_exhaustive]
pub enum Event {
    /// The feature updated a landmark.
    Matched {
        /// The landmark's id.
        landmark: u32,
        /// νᵀS⁻¹ν against the state its update was linearized at: the `nis` of
        /// [`EkfSlam::innovation`] for that landmark and z just before it was folded in.
        nis: f64,
    },
    /// The feature created a landmark.
    Born {
        /// The new landmark's id.
        landmark: u32,
    },
    /// The feature went to (or re-sighted) a provisional candidate.
    Candidate {
        /// The candidate's id ([`Candidate::id`](super::Candidate::id)).
        candidate: u32,
    },
    /// The feature was discarded: it fell between γ_gate and χ²_new, or its update could
    /// not be made, and then `nis` is ∞: S stopped being positive definite within the
    /// frame, Σ is too ill-conditioned for the correction to keep it a covariance (see
    /// [`psd`](super::psd)), or the correction would move a position beyond `max_position`. Such a
    /// feature changes nothing: no correction, no existence credit.
    Rejected {
        /// Its smallest Mahalanobis distance to the map.
        nis: f64,
    },
    /// A landmark's existence log-odds sank below the floor; it was deleted.
    Retired {
        /// The deleted landmark's id.
        landmark: u32,
    },
    /// The feature gated to nothing and would have created a landmark, but the map
    /// already holds `max_landmarks`: it was discarded and the rest of the frame folded
    /// in as usual. (A provisional candidate it would have promoted stays on the list.)
    MapFull,
    /// Not a feature's event: with [`Association::Jcbb`], the frame's search reached
    /// `jcbb_max_nodes` before it had examined every hypothesis. The best jointly
    /// compatible hypothesis found by then was kept; the frame's other bare features
    /// were associated individually, as [`Association::Individual`] would. It follows
    /// the features' events and precedes the frame's `Retired` events.
    AssociationCapped {
        /// Search nodes explored (the cap).
        nodes: u32,
        /// Pairings of the kept hypothesis.
        kept: u32,
    },
}
