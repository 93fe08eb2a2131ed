//! The figure table: one [`Row`] per quantity, each holding what we measured and the
//! [`Target`] it must meet. A row's target is data, written once in its figure's
//! `rows()`: the README's table renders it ([`Target`]'s `Display`) and
//! `tests/figures_chapter.rs` asserts [`Row::pass`], which checks the same data.
//!
//! Adding a row is one place: push a [`Row`] in the figure's `rows()`.

use core::fmt;

use serde::Serialize;

use super::Figures;

/// A bound as the table prints it: its value, and the decimals shown.
#[derive(Debug, Clone, Copy, PartialEq, Serialize)]
pub struct Num {
    /// The bound itself; checks compare against it exactly.
    pub value: f64,
    /// Decimals printed; `None` prints the shortest form that reads back as `value`.
    pub digits: Option<usize>,
}

/// A bound printed with `digits` decimals.
pub const fn fixed(value: f64, digits: usize) -> Num {
    Num { value, digits: Some(digits) }
}

/// A bound printed in its shortest form.
pub const fn num(value: f64) -> Num {
    Num { value, digits: None }
}

impl fmt::Display for Num {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self.digits {
            Some(d) => write!(f, "{:.*}", d, self.value),
            None => write!(f, "{}", self.value),
        }
    }
}

/// `x` with `digits` decimals, or more where `digits` would round it onto the other side
/// of `bound`: a row that misses its target never prints a value that seems to meet it
/// (0.8997 against ≥ 0.90 prints 0.8997, not 0.900).
pub fn decimals_against(x: f64, bound: f64, digits: usize) -> String {
    // Rounding is monotonic, so once x and the bound print differently, x prints on its
    // own side (no parsing back: that would link a float parser into the wasm).
    (digits..=15)
        .find(|&d| x == bound || format!("{x:.d$}") != format!("{bound:.d$}"))
        .map_or_else(|| format!("{x}"), |d| format!("{x:.d$}"))
}

/// What a row measured, in the shape its target reads.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(untagged)]
pub enum Measured {
    /// One number.
    Value(f64),
    /// A list (per landmark, per gate, per map size, …).
    Values(Vec<f64>),
    /// (x, y) points, e.g. (N, entries).
    Points(Vec<[f64; 2]>),
}

/// A row's pass criterion. [`Target::check`] decides it; `Display` prints it for the
/// table. A target given the wrong [`Measured`] shape fails.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[serde(tag = "kind", content = "bounds", rename_all = "snake_case")]
pub enum Target {
    /// lo ≤ x ≤ hi.
    Range(Num, Num),
    /// Every value of a non-empty list in [lo, hi].
    EachIn(Num, Num),
    /// Every value of a non-empty list above the bound.
    EachAbove(Num),
    /// lo < x ≤ hi.
    Between(Num, Num),
    /// x > bound.
    Above(Num),
    /// x ≥ bound.
    AtLeast(Num),
    /// x < bound.
    Below(Num),
    /// x ≤ bound.
    AtMost(Num),
    /// A list as long as `expected`, each value strictly within `tolerance` of its
    /// expected one.
    Near {
        /// The values expected.
        expected: Vec<Num>,
        /// The largest difference allowed (exclusive).
        tolerance: Num,
    },
    /// The largest value of a list sits at `index` (the last of equal maxima counts).
    MaximumAt {
        /// Where the maximum must be.
        index: usize,
        /// How the table names that position (e.g. "γ = 3.00").
        label: String,
    },
    /// A list exactly equal to `expected`.
    Equal {
        /// The values expected, one per measured value.
        expected: Vec<f64>,
        /// The formula they follow, as the table prints it.
        formula: &'static str,
    },
    /// At least three (x, y) points with equal slopes between consecutive points.
    Linear {
        /// The name of x, as the table prints it.
        variable: &'static str,
    },
    /// A number the chapter prints: its `range` met, or failing that its lesson's weaker
    /// `floor` (see [`Printed`](crate::labs::chapter::Printed)); the row's `ours` says by
    /// how much a missed range is missed.
    OrFloor {
        /// The chapter's number reproduced.
        range: Box<Target>,
        /// The weaker reading that must hold when the range does not.
        floor: Box<Target>,
        /// What the floor keeps of the chapter's sentence.
        lesson: &'static str,
    },
}

impl Target {
    /// Whether `m` meets the target. NaN meets no bound.
    pub fn check(&self, m: &Measured) -> bool {
        match (self, m) {
            (Target::Range(lo, hi), Measured::Value(x)) => lo.value <= *x && *x <= hi.value,
            (Target::EachIn(lo, hi), Measured::Values(v)) => {
                !v.is_empty() && v.iter().all(|x| lo.value <= *x && *x <= hi.value)
            }
            (Target::EachAbove(b), Measured::Values(v)) => !v.is_empty() && v.iter().all(|x| *x > b.value),
            (Target::Between(lo, hi), Measured::Value(x)) => lo.value < *x && *x <= hi.value,
            (Target::Above(b), Measured::Value(x)) => *x > b.value,
            (Target::AtLeast(b), Measured::Value(x)) => *x >= b.value,
            (Target::Below(b), Measured::Value(x)) => *x < b.value,
            (Target::AtMost(b), Measured::Value(x)) => *x <= b.value,
            (Target::Near { expected, tolerance }, Measured::Values(v)) => {
                v.len() == expected.len() && v.iter().zip(expected).all(|(x, e)| (x - e.value).abs() < tolerance.value)
            }
            (Target::MaximumAt { index, .. }, Measured::Values(v)) => {
                (0..v.len()).max_by(|&a, &b| v[a].total_cmp(&v[b])) == Some(*index)
            }
            (Target::Equal { expected, .. }, Measured::Values(v)) => v == expected,
            (Target::Linear { .. }, Measured::Points(p)) => {
                let slope = |a: &[f64; 2], b: &[f64; 2]| (b[1] - a[1]) / (b[0] - a[0]);
                p.len() >= 3 && p.windows(3).all(|w| slope(&w[0], &w[1]) == slope(&w[1], &w[2]))
            }
            (Target::OrFloor { range, floor, .. }, m) => range.check(m) || floor.check(m),
            _ => false,
        }
    }
}

impl fmt::Display for Target {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            Target::Range(lo, hi) => write!(f, "[{lo}, {hi}]"),
            Target::EachIn(lo, hi) => write!(f, "each in [{lo}, {hi}]"),
            Target::EachAbove(b) => write!(f, "each > {b}"),
            Target::Between(lo, hi) => write!(f, "in ({lo}, {hi}]"),
            Target::Above(b) => write!(f, "> {b}"),
            Target::AtLeast(b) => write!(f, "≥ {b}"),
            Target::Below(b) => write!(f, "< {b}"),
            Target::AtMost(b) => write!(f, "≤ {b}"),
            Target::Near { expected, tolerance } => {
                let listed: Vec<String> = expected.iter().map(Num::to_string).collect();
                write!(f, "[{}] ± {tolerance}", listed.join(", "))
            }
            Target::MaximumAt { label, .. } => write!(f, "maximum at {label}"),
            Target::Equal { formula, .. } => write!(f, "= {formula}"),
            Target::Linear { variable } => write!(f, "linear in {variable}"),
            Target::OrFloor { range, floor, lesson } => {
                write!(f, "{range}, else the lesson's floor {floor} ({lesson})")
            }
        }
    }
}

/// One line of the figure table.
#[derive(Debug, Clone, PartialEq)]
pub struct Row {
    /// The figure, "F1" … "F7".
    pub figure: &'static str,
    /// What is measured, with its unit.
    pub quantity: String,
    /// The chapter's value or claim.
    pub chapter: String,
    /// Our value, as the table prints it.
    pub ours: String,
    /// What [`Row::target`] checks.
    pub measured: Measured,
    /// The criterion.
    pub target: Target,
    /// Which of the values in `ours` the target constrains, when `ours` shows several
    /// (printed before the target).
    pub subject: Option<&'static str>,
}

impl Row {
    /// A row whose target constrains the whole of `ours`.
    pub fn new(
        figure: &'static str,
        quantity: &str,
        chapter: &str,
        ours: String,
        measured: Measured,
        target: Target,
    ) -> Row {
        Row {
            figure,
            quantity: quantity.to_string(),
            chapter: chapter.to_string(),
            ours,
            measured,
            target,
            subject: None,
        }
    }

    /// The same row, its target printed as a constraint on `subject`.
    pub fn named(self, subject: &'static str) -> Row {
        Row { subject: Some(subject), ..self }
    }

    /// Whether the measured value meets the target.
    pub fn pass(&self) -> bool {
        self.target.check(&self.measured)
    }

    /// The target as the table prints it.
    pub fn target_text(&self) -> String {
        match self.subject {
            Some(s) => format!("{s} {}", self.target),
            None => self.target.to_string(),
        }
    }

    /// The row as the table prints it, and whether it passes.
    pub fn printed(&self) -> PrintedRow<'_> {
        PrintedRow {
            figure: self.figure,
            quantity: &self.quantity,
            chapter: &self.chapter,
            ours: &self.ours,
            target: self.target_text(),
            pass: self.pass(),
        }
    }
}

/// A row as the table prints it: its columns and whether it passes. Serialized, it opens
/// every row of `chapter_figures --json` and of the package's `FigureTable.rows()`.
#[derive(Debug, Clone, PartialEq, Serialize)]
#[cfg_attr(feature = "typescript", derive(ts_rs::TS))]
pub struct PrintedRow<'a> {
    /// The figure, "F1" … "F7".
    pub figure: &'a str,
    /// What is measured, with its unit.
    pub quantity: &'a str,
    /// The chapter's value or claim.
    pub chapter: &'a str,
    /// Our value, as the table prints it.
    pub ours: &'a str,
    /// The target, as the table prints it ([`Row::target_text`]).
    pub target: String,
    /// The row meets its target ([`Row::pass`]).
    pub pass: bool,
}

/// A row as the JSON lists it: the printed row, then the data behind it.
#[derive(Serialize)]
pub(super) struct RowJson<'a> {
    #[serde(flatten)]
    printed: PrintedRow<'a>,
    measured: &'a Measured,
    check: &'a Target,
}

impl<'a> From<&'a Row> for RowJson<'a> {
    fn from(r: &'a Row) -> Self {
        RowJson { printed: r.printed(), measured: &r.measured, check: &r.target }
    }
}

impl Figures {
    /// The table, in the chapter's order: each figure's rows (its chapter value, ours,
    /// the target and whether we meet it).
    pub fn rows(&self) -> Vec<Row> {
        let seed = self.f1.default_seed;
        [
            self.f1.rows(),
            self.f2.rows(seed),
            self.f3.rows(seed),
            self.f4.rows(),
            self.f5.rows(),
            self.f6.rows(),
            self.f7.rows(),
        ]
        .concat()
    }

    /// Every row passes.
    pub fn all_pass(&self) -> bool {
        self.rows().iter().all(Row::pass)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_value_is_printed_on_its_own_side_of_the_bound() {
        assert_eq!(decimals_against(0.912, 0.90, 3), "0.912");
        assert_eq!(decimals_against(0.8997, 0.90, 3), "0.8997");
        assert_eq!(decimals_against(0.9, 0.90, 3), "0.900");
        assert_eq!(decimals_against(0.90004, 0.90, 3), "0.90004");
        assert_eq!(decimals_against(f64::NAN, 0.90, 3), "NaN");
    }

    #[test]
    fn each_target_passes_inside_fails_outside_and_prints_its_bounds() {
        use Measured::{Points, Value, Values};
        let cases: Vec<(Target, Measured, Measured, &str)> = vec![
            (Target::Range(fixed(0.10, 2), fixed(0.22, 2)), Value(0.22), Value(0.23), "[0.10, 0.22]"),
            (
                Target::EachIn(fixed(0.05, 3), fixed(0.07, 3)),
                Values(vec![0.05, 0.07]),
                Values(vec![]),
                "each in [0.050, 0.070]",
            ),
            (Target::EachAbove(num(0.0)), Values(vec![0.5, 3.0]), Values(vec![0.5, 0.0]), "each > 0"),
            (Target::Between(num(4.0), num(30.0)), Value(30.0), Value(4.0), "in (4, 30]"),
            (Target::Above(fixed(3.80459, 3)), Value(3.81), Value(3.80459), "> 3.805"),
            (Target::AtLeast(num(3.5)), Value(3.5), Value(f64::NAN), "≥ 3.5"),
            (Target::Below(num(0.02)), Value(0.019), Value(0.02), "< 0.02"),
            (Target::AtMost(num(0.5)), Value(0.5), Value(0.51), "≤ 0.5"),
            (
                Target::Near { expected: vec![fixed(2.289, 3), fixed(3.805, 3)], tolerance: num(1e-3) },
                Values(vec![2.2894, 3.8046]),
                Values(vec![2.2894]),
                "[2.289, 3.805] ± 0.001",
            ),
            (
                Target::MaximumAt { index: 0, label: "γ = 3.00".into() },
                Values(vec![3.0, 1.0]),
                Values(vec![1.0, 3.0]),
                "maximum at γ = 3.00",
            ),
            (
                Target::Equal { expected: vec![361.0, 17161.0], formula: "(3+2N)²" },
                Values(vec![361.0, 17161.0]),
                Values(vec![361.0, 17160.0]),
                "= (3+2N)²",
            ),
            (
                Target::Linear { variable: "N" },
                Points(vec![[8.0, 105.0], [64.0, 777.0], [256.0, 3081.0]]),
                Points(vec![[8.0, 105.0], [64.0, 777.0], [256.0, 3082.0]]),
                "linear in N",
            ),
        ];
        for (target, good, bad, text) in cases {
            assert!(target.check(&good), "{target:?} should pass {good:?}");
            assert!(!target.check(&bad), "{target:?} should fail {bad:?}");
            assert_eq!(target.to_string(), text);
        }
        // A target handed the wrong shape fails rather than guessing.
        assert!(!Target::AtLeast(num(0.0)).check(&Values(vec![1.0])));
        let row = Row::new("F7", "q", "c", "4.68".into(), Value(4.68), Target::Above(num(3.8))).named("standard");
        assert_eq!(row.target_text(), "standard > 3.8");
        assert!(row.pass());
    }
}
