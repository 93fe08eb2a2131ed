//! The numbers the chapter prints about the loop lab's apartment, each with the range a
//! reproduction must land in: one place for the figure table's F1–F3 rows, the loop
//! lab's default seed ([`default_loop_seed`](crate::labs::default_loop_seed)), the page
//! (the package's `chapterNumbers()`) and `examples/calibrate.rs`, which chose the world
//! (`WorldConfig::default()`) whose pooled numbers come closest to them.
//!
//! What the chapter says, and where:
//!
//! - "After 400 steps the ablated filter claims a map good to about 6 mm while its
//!   landmarks sit, on average, 0.6 m from the truth — a hundredfold lie. The honest
//!   filter claims 0.15 m and is wrong by 0.36 m, which is the wrong side of honest"
//!   (the map as a web); exercise 4 reads the same numbers after "a full lap", so a lap
//!   is about 400 steps ([`LAP_STEPS`], [`HONEST`], [`ABLATED`]).
//! - "The west cluster's landmarks settle at about σ = 0.053 m in each coordinate. The
//!   east cluster's cross-corridor uncertainty stalls between 0.25 and 0.3 m", after two
//!   laps ([`WEST_SIGMA_M`], [`EAST_CROSS_SIGMA_M`]).
//! - Rusty "sees a west beacon it has not measured in a hundred steps, and the pose
//!   uncertainty collapses by a factor of about five in a handful of frames"
//!   ([`COLLAPSE_FACTOR`]).

use serde::Serialize;

/// A number the chapter prints, the range ours should land in, and the floor of its
/// lesson: `lo ≤ x ≤ hi` is the chapter's number reproduced; where the calibrated world
/// cannot reach that range, `floor_lo ≤ x ≤ floor_hi` is the weaker reading of the same
/// sentence that must still hold (`lesson` says which), and the figure table's row shows
/// by how much the range is missed. A number without a weaker reading has its floor equal
/// to its range. `hi` and `floor_hi` infinite mean "at least".
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "PrintedNumber"))]
#[serde(rename_all = "camelCase")]
pub struct Printed {
    /// The chapter's value (the middle of a range it prints as one).
    pub chapter: f64,
    /// The smallest value accepted as the chapter's number.
    pub lo: f64,
    /// The largest value accepted as the chapter's number (`f64::INFINITY`, `Infinity` in
    /// JS: no upper bound).
    pub hi: f64,
    /// The smallest value that still reads the lesson (`lo` or below).
    pub floor_lo: f64,
    /// The largest value that still reads the lesson (`hi` or above).
    pub floor_hi: f64,
    /// What the floor keeps of the chapter's sentence (empty when the floor is the range).
    pub lesson: &'static str,
    /// Decimals the figure table prints the bounds with.
    pub digits: usize,
}

impl Printed {
    /// A number whose floor is its range.
    const fn range(chapter: f64, lo: f64, hi: f64, digits: usize) -> Printed {
        Printed { chapter, lo, hi, floor_lo: lo, floor_hi: hi, lesson: "", digits }
    }

    /// The same number with a weaker floor `[floor_lo, floor_hi]` that keeps `lesson`.
    const fn or_floor(self, floor_lo: f64, floor_hi: f64, lesson: &'static str) -> Printed {
        Printed { floor_lo, floor_hi, lesson, ..self }
    }

    /// Whether the number has a floor weaker than its range.
    pub fn has_floor(&self) -> bool {
        self.floor_lo != self.lo || self.floor_hi != self.hi
    }

    /// Whether `x` lies in `[lo, hi]`, the chapter's range (NaN never does).
    pub fn contains(&self, x: f64) -> bool {
        self.lo <= x && x <= self.hi
    }

    /// Whether `x` reads the lesson: inside `[floor_lo, floor_hi]`, which holds the range
    /// (NaN never does).
    pub fn meets_floor(&self, x: f64) -> bool {
        self.floor_lo <= x && x <= self.floor_hi
    }

    /// How far `x` lies outside the range, relative to the bound it passes: 0 inside,
    /// `lo / x − 1` below it, `x / hi − 1` above it (infinite for NaN or x ≤ 0 below a
    /// positive `lo`).
    pub fn miss(&self, x: f64) -> f64 {
        if self.contains(x) {
            0.0
        } else if x > self.hi {
            x / self.hi - 1.0
        } else if x > 0.0 {
            self.lo / x - 1.0
        } else {
            f64::INFINITY
        }
    }
}

/// A filter's claim about its map and its error, as the chapter prints them. Serialized
/// camelCase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
#[serde(rename_all = "camelCase")]
pub struct PrintedClaim {
    /// Claimed map σ (m).
    pub claimed_sigma_m: Printed,
    /// Actual map RMSE (m).
    pub map_rmse_m: Printed,
    /// RMSE over claim.
    pub ratio: Printed,
}

/// One lap, in frames: "after 400 steps", read off after "a full lap".
pub const LAP_STEPS: Printed = Printed::range(400.0, 380.0, 420.0, 0);

/// The honest (full-Σ) filter after one lap: claims 0.15 m, is wrong by 0.36 m, "the
/// wrong side of honest but the right order of magnitude" (2.4×). The floors: a claim of
/// decimetres, within a third of the chapter's 0.15 m; a ratio plainly on the wrong side of
/// honest (at least 1.5) and of the right order of magnitude (at most 10).
pub const HONEST: PrintedClaim = PrintedClaim {
    claimed_sigma_m: Printed::range(0.15, 0.12, 0.18, 2).or_floor(0.10, 0.20, "within a third of 0.15 m"),
    map_rmse_m: Printed::range(0.36, 0.29, 0.43, 2),
    ratio: Printed::range(0.36 / 0.15, 2.0, 2.9, 1).or_floor(
        1.5,
        10.0,
        "the wrong side of honest, the right order of magnitude",
    ),
};

/// The diagonal-only filter after one lap: claims 6 mm, is wrong by 0.6 m, "a
/// hundredfold lie". Its error's range is the chapter's; its claim's and ratio's are the
/// floor [`ABLATED_CLAIM_AS_PRINTED`] and [`ABLATED_RATIO_AS_PRINTED`] fall back to, out
/// of the apartment's reach as they are: a claim of at most 10 mm and a ratio of at least
/// 40, "a hundredfold lie" read as well over an order of magnitude. The claim's own floor
/// is what the sentence sets it against: an order of magnitude under the honest filter's
/// 0.15 m (the chapter's 6 mm is 25 times under it), at most 15 mm.
pub const ABLATED: PrintedClaim = PrintedClaim {
    claimed_sigma_m: Printed::range(0.006, 0.0, 0.010, 3).or_floor(0.0, 0.15 / 10.0, "a tenth of the honest 0.15 m"),
    map_rmse_m: Printed::range(0.6, 0.45, 0.75, 2),
    ratio: Printed::range(0.6 / 0.006, 40.0, f64::INFINITY, 0),
};

/// The range the chapter's 6 mm stands for, [4, 8] mm, which no world of
/// `examples/calibrate.rs`'s search reaches with every beacon mapped: a diagonal-only
/// landmark's σ falls like 1/√k over its k sightings of σ_r = 0.1 m, and a 400-frame lap
/// of a blind corridor does not see every beacon often enough.
pub const ABLATED_CLAIM_AS_PRINTED: Printed = Printed::range(0.006, 0.004, 0.008, 3);

/// The range "a hundredfold lie" stands for, at least 60, out of reach with the claim.
pub const ABLATED_RATIO_AS_PRINTED: Printed = Printed::range(0.6 / 0.006, 60.0, f64::INFINITY, 0);

/// The west landmarks' σ per coordinate after two laps, the mean over them (m). The
/// floor is the chapter's explanation of the number: σ₀ = 0.05 m "plus a little
/// measurement noise" (at least σ₀, at most 1.5 σ₀), since "the map cannot be located
/// better than the frame it is expressed in".
pub const WEST_SIGMA_M: Printed =
    Printed::range(0.053, 0.050, 0.065, 3).or_floor(0.050, 0.075, "σ₀ = 0.05 m plus a little");

/// The east landmarks' cross-corridor σ after two laps (m): "between 0.25 and 0.3". The
/// floor is the chapter's explanation: the heading prior's lever, σθ,₀ · 10 m = 0.2 m
/// "of unremovable cross-corridor error", at least.
pub const EAST_CROSS_SIGMA_M: Printed =
    Printed::range(0.275, 0.25, 0.30, 2).or_floor(0.02 * 10.0, 0.30, "at least σθ,₀ · 10 m = 0.2 m");

/// The pose σ's collapse at the loop closure: "a factor of about five". The floor: the
/// pose uncertainty collapses, by a factor of at least four.
pub const COLLAPSE_FACTOR: Printed =
    Printed::range(5.0, 4.0, 6.0, 0).or_floor(4.0, f64::INFINITY, "a collapse by at least four");

/// What the chapter prints about one lap of the loop lab, in one value: what the page's
/// readouts set beside ours (the package's `chapterNumbers()`). Serialized camelCase.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS), ts(rename = "ChapterNumbers"))]
#[serde(rename_all = "camelCase")]
pub struct LapNumbers {
    /// [`LAP_STEPS`].
    pub lap_steps: Printed,
    /// [`HONEST`].
    pub honest: PrintedClaim,
    /// [`ABLATED`].
    pub ablated: PrintedClaim,
    /// The diagonal-only numbers with the ranges the chapter's own words stand for
    /// ([`ABLATED_CLAIM_AS_PRINTED`], [`ABLATED_RATIO_AS_PRINTED`]; the error's is
    /// [`ABLATED`]'s), which the apartment does not reach: for a page to say so beside them.
    pub ablated_as_printed: PrintedClaim,
}

/// [`LAP_STEPS`], [`HONEST`] and [`ABLATED`] together.
pub const LAP: LapNumbers = LapNumbers {
    lap_steps: LAP_STEPS,
    honest: HONEST,
    ablated: ABLATED,
    ablated_as_printed: PrintedClaim {
        claimed_sigma_m: ABLATED_CLAIM_AS_PRINTED,
        map_rmse_m: ABLATED.map_rmse_m,
        ratio: ABLATED_RATIO_AS_PRINTED,
    },
};
