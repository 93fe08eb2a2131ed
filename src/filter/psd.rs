//! The covariance invariant: Σ is symmetric positive semi-definite within a stated
//! tolerance, checked in a scale-free way.
//!
//! Σ is symmetric by construction (only its lower triangle is stored, see
//! [`PackedSymmetric`](super::PackedSymmetric)). What can fail is definiteness, and
//! "how negative is too negative" only has an answer on a common scale: Σ mixes metres,
//! radians and, after a long dead-reckoning stretch, variances twelve orders of magnitude
//! apart. So the check works on the **correlation matrix**
//!
//! ```text
//! R = D^(-1/2) Σ D^(-1/2),   D = diag(Σ),   R_ii = 1,
//! ```
//!
//! which is unchanged by any rescaling of the state's units. [`check`] accepts Σ when
//!
//! 1. every entry is finite;
//! 2. every variance Σ_ii is ≥ 0;
//! 3. a row with Σ_ii = 0 is zero (a variable without variance covaries with nothing);
//! 4. λ_min(R) ≥ −τ over the rows with positive variance, decided by a Cholesky
//!    factorization of R + τI: every pivot must be positive.
//!
//! The factorization runs over one packed copy of the triangle (n(n+1)/2 entries, no
//! dense n×n matrix), row by row, in a fixed order of operations, so native and wasm
//! builds decide alike. It costs n³/6 multiply–adds: a check, not something an update
//! can afford (the benchmark reports its time at N = 2000).
//!
//! ## The tolerance τ = [`TOLERANCE`] = 10⁻⁹
//!
//! Far above rounding: the Cholesky factorization of an n×n correlation matrix is
//! backward stable with an error of order n·ε in R's scale (ε = 2.2 × 10⁻¹⁶), which is
//! 9 × 10⁻¹³ at the largest map the project runs (N = 2000, n = 4003). The chapter's labs
//! keep λ_min(R) ≥ 1.6 × 10⁻⁴ (positive definite); the hostile fuzz of
//! `tests/core_invariant.rs` — absurd but accepted configs, limits, snapshots — has seen
//! λ_min(R) ≥ −1.2 × 10⁻¹¹ over half a million calls. Far below a real violation: the
//! textbook update on an ill-conditioned Σ (the issue's 10⁸ rad turn) leaves
//! λ_min(R) ≈ −1 to −5, and a variance below zero is outside every tolerance.

use core::fmt;

use super::{packed_len, row_offset, EkfSlam};

/// τ, the tolerance of the invariant: λ_min of the correlation matrix must be ≥ −τ.
/// See the module docs for why this value.
pub const TOLERANCE: f64 = 1e-9;

/// Why a packed Σ failed [`check`]: the first failing row (and column) of the first
/// failing condition, in the order the module docs list them.
#[derive(Debug, Clone, Copy, PartialEq)]
#[non_exhaustive]
pub enum Defect {
    /// The buffer does not hold `packed_len(dim)` entries.
    Length {
        /// Entries given.
        len: usize,
        /// `packed_len(dim)`.
        expected: usize,
    },
    /// `Σ[row][col]` (row ≥ col) is NaN or ±∞.
    NonFinite {
        /// The row.
        row: usize,
        /// The column.
        col: usize,
        /// The entry.
        value: f64,
    },
    /// `Σ[row][row]` < 0.
    NegativeVariance {
        /// The row.
        row: usize,
        /// Its variance.
        value: f64,
    },
    /// `Σ[row][row]` = 0 but `Σ[row][col]` ≠ 0.
    ZeroVarianceCovaries {
        /// The row without variance.
        row: usize,
        /// A column it covaries with.
        col: usize,
        /// `Σ[row][col]`.
        value: f64,
    },
    /// The Cholesky factorization of R + τI broke down at `row`: its pivot (the squared
    /// diagonal of the factor) is ≤ 0, so the leading block of R up to that row — and R
    /// itself — has an eigenvalue below −τ.
    Indefinite {
        /// The row whose pivot failed.
        row: usize,
        /// That pivot (NaN if the entries overflowed).
        pivot: f64,
        /// The τ used.
        tolerance: f64,
    },
}

impl Defect {
    /// The first failing row (0 for a buffer of the wrong length).
    pub fn row(&self) -> usize {
        match *self {
            Defect::Length { .. } => 0,
            Defect::NonFinite { row, .. }
            | Defect::NegativeVariance { row, .. }
            | Defect::ZeroVarianceCovaries { row, .. }
            | Defect::Indefinite { row, .. } => row,
        }
    }

    /// The failing condition's name, camelCase: `"length"`, `"nonFinite"`,
    /// `"negativeVariance"`, `"zeroVarianceCovaries"` or `"indefinite"` (the `kind` of
    /// the JS `checkCovariance()`).
    pub fn kind(&self) -> &'static str {
        match self {
            Defect::Length { .. } => "length",
            Defect::NonFinite { .. } => "nonFinite",
            Defect::NegativeVariance { .. } => "negativeVariance",
            Defect::ZeroVarianceCovaries { .. } => "zeroVarianceCovaries",
            Defect::Indefinite { .. } => "indefinite",
        }
    }
}

impl fmt::Display for Defect {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match *self {
            Defect::Length { len, expected } => {
                write!(f, "Σ's packed triangle has {len} entries, its dimension needs {expected}")
            }
            Defect::NonFinite { row, col, value } => write!(f, "Σ[{row}][{col}] is not finite ({value})"),
            Defect::NegativeVariance { row, value } => write!(f, "row {row}: the variance Σ[{row}][{row}] is negative ({value:e})"),
            Defect::ZeroVarianceCovaries { row, col, value } => write!(
                f,
                "row {row}: its variance is 0 but it covaries with row {col} (Σ[{}][{}] = {value:e})",
                row.max(col),
                row.min(col)
            ),
            Defect::Indefinite { row, pivot, tolerance } => write!(
                f,
                "row {row}: the correlation matrix has an eigenvalue below −{tolerance:e} (the Cholesky pivot of R + τI at that row is {pivot:e})"
            ),
        }
    }
}

impl std::error::Error for Defect {}

/// Checks that the packed lower triangle `packed` of a `dim`×`dim` symmetric matrix is
/// positive semi-definite within `tolerance` in the scale-free sense of the module docs.
///
/// `tolerance` is τ ≥ 0 ([`TOLERANCE`] for the filter's invariant); with τ = 0 the check
/// asks for R positive definite over the rows with positive variance.
///
/// Cost: n³/6 multiply–adds and one allocation of `packed_len(dim)` f64.
///
/// # Errors
/// the first [`Defect`] found, naming its row.
pub fn check(packed: &[f64], dim: usize, tolerance: f64) -> Result<(), Defect> {
    let expected = packed_len(dim);
    if packed.len() != expected {
        return Err(Defect::Length { len: packed.len(), expected });
    }
    for i in 0..dim {
        let row = &packed[row_offset(i)..row_offset(i) + i + 1];
        if let Some((col, &value)) = row.iter().enumerate().find(|(_, v)| !v.is_finite()) {
            return Err(Defect::NonFinite { row: i, col, value });
        }
        if row[i] < 0.0 {
            return Err(Defect::NegativeVariance { row: i, value: row[i] });
        }
    }
    let diag: Vec<f64> = (0..dim).map(|i| packed[row_offset(i) + i]).collect();
    for i in 0..dim {
        let row = &packed[row_offset(i)..row_offset(i) + i];
        for (j, &v) in row.iter().enumerate() {
            if v != 0.0 && (diag[i] == 0.0 || diag[j] == 0.0) {
                let row = if diag[i] == 0.0 { i } else { j };
                return Err(Defect::ZeroVarianceCovaries { row, col: i + j - row, value: v });
            }
        }
    }
    // R + τI over the packed layout; a row without variance becomes a unit row (it is
    // zero, so it is its own block and factors trivially).
    let scale: Vec<f64> = diag.iter().map(|&d| if d > 0.0 { 1.0 / d.sqrt() } else { 0.0 }).collect();
    let mut a = Vec::with_capacity(expected);
    for i in 0..dim {
        let row = &packed[row_offset(i)..row_offset(i) + i + 1];
        let si = scale[i];
        a.extend(row[..i].iter().zip(&scale).map(|(&v, &sj)| v * si * sj));
        a.push(if diag[i] > 0.0 { 1.0 + tolerance } else { 1.0 });
    }
    cholesky_in_place(&mut a, dim).map_err(|(row, pivot)| Defect::Indefinite { row, pivot, tolerance })
}

impl EkfSlam {
    /// Checks the covariance invariant on Σ as stored (see the [module docs](self)):
    /// finite, non-negative variances, rows without variance zero, and λ_min of the
    /// correlation matrix ≥ −[`TOLERANCE`]. Every call that succeeds leaves a Σ that
    /// passes. For [`Linearization::RightInvariant`](super::Linearization::RightInvariant)
    /// the storage holds Cov(ζ), which is positive semi-definite exactly when the
    /// ordinary Σ = T Cov(ζ) Tᵀ is (T is invertible).
    ///
    /// Cost: n³/6 multiply–adds and one packed copy of Σ (n = 3 + 2N); reads only.
    ///
    /// # Errors
    /// the first [`Defect`], naming its row.
    pub fn check_covariance(&self) -> Result<(), Defect> {
        check(self.sigma.as_packed(), self.dim(), TOLERANCE)
    }
}

/// Rows per block of the factorization: a block's rows (at n = 4003, 16 × 32 KB) stay in
/// cache while every earlier row streams past once.
const BLOCK: usize = 16;

/// Overwrites the packed lower triangle `a` of an n×n symmetric matrix with its Cholesky
/// factor L (A = L Lᵀ), row by row ("up-looking": L_ij = (A_ij − L_i[..j]·L_j[..j]) / L_jj).
/// Rows are taken in blocks of [`BLOCK`]: for each earlier row j, every row of the block
/// takes its dot product with row j while row j is in cache, so the n³/6 operations read
/// the earlier rows n/BLOCK times instead of n times.
///
/// # Errors
/// `(row, pivot)` at the first pivot A_jj − ‖L_j[..j]‖² that is not > 0 (or NaN).
fn cholesky_in_place(a: &mut [f64], n: usize) -> Result<(), (usize, f64)> {
    let mut i0 = 0;
    while i0 < n {
        let i1 = (i0 + BLOCK).min(n);
        let (done, block) = a.split_at_mut(row_offset(i0));
        let base = row_offset(i0);
        // Columns before the block: against the finished rows.
        for j in 0..i0 {
            let lj = &done[row_offset(j)..row_offset(j) + j + 1];
            let (lj, ljj) = (&lj[..j], lj[j]);
            let mut i = i0;
            while i + 1 < i1 {
                let (r0, r1) = block[row_offset(i) - base..row_offset(i + 2) - base].split_at_mut(i + 1);
                let (d0, d1) = dot2(&r0[..j], &r1[..j], lj);
                r0[j] = (r0[j] - d0) / ljj;
                r1[j] = (r1[j] - d1) / ljj;
                i += 2;
            }
            if i < i1 {
                let r = &mut block[row_offset(i) - base..row_offset(i) - base + i + 1];
                let d = dot(&r[..j], lj);
                r[j] = (r[j] - d) / ljj;
            }
        }
        // Columns inside the block.
        for j in i0..i1 {
            let oj = row_offset(j) - base;
            let pivot = {
                let rj = &block[oj..oj + j + 1];
                rj[j] - dot(&rj[..j], &rj[..j])
            };
            if pivot.is_nan() || pivot <= 0.0 {
                return Err((j, pivot));
            }
            let ljj = pivot.sqrt();
            block[oj + j] = ljj;
            for i in j + 1..i1 {
                let oi = row_offset(i) - base;
                let (head, tail) = block.split_at_mut(oi);
                let lj = &head[oj..oj + j];
                let ri = &mut tail[..i + 1];
                let d = dot(&ri[..j], lj);
                ri[j] = (ri[j] - d) / ljj;
            }
        }
        i0 = i1;
    }
    Ok(())
}

/// Partial sums per dot product: eight, so that four two-lane additions are in flight at
/// once (an addition's latency is about four cycles; with fewer chains the loop waits on
/// them rather than on memory or the multipliers).
const LANES: usize = 8;

/// The eight partial sums added pairwise, ((s0 + s1) + (s2 + s3)) + ((s4 + s5) + (s6 + s7)).
#[inline(always)]
fn reduce(s: &[f64; LANES]) -> f64 {
    ((s[0] + s[1]) + (s[2] + s[3])) + ((s[4] + s[5]) + (s[6] + s[7]))
}

/// a·b with [`LANES`] interleaved partial sums, reduced by [`reduce`], then the tail in
/// order: a fixed order of operations (the same bits on every target) that the compiler
/// keeps in two-lane registers.
#[inline(always)]
fn dot(a: &[f64], b: &[f64]) -> f64 {
    let n = a.len();
    let b = &b[..n];
    let m = n - n % LANES;
    let mut s = [0.0f64; LANES];
    for (x, y) in a[..m].chunks_exact(LANES).zip(b[..m].chunks_exact(LANES)) {
        for l in 0..LANES {
            s[l] += x[l] * y[l];
        }
    }
    let mut t = reduce(&s);
    for k in m..n {
        t += a[k] * b[k];
    }
    t
}

/// (a0·b, a1·b) for two rows against one, each with exactly the operations of [`dot`]:
/// one load of b serves both.
#[inline(always)]
fn dot2(a0: &[f64], a1: &[f64], b: &[f64]) -> (f64, f64) {
    let n = a0.len();
    let (a1, b) = (&a1[..n], &b[..n]);
    let m = n - n % LANES;
    let mut s = [0.0f64; LANES];
    let mut u = [0.0f64; LANES];
    for ((x, z), y) in a0[..m].chunks_exact(LANES).zip(a1[..m].chunks_exact(LANES)).zip(b[..m].chunks_exact(LANES)) {
        for l in 0..LANES {
            s[l] += x[l] * y[l];
            u[l] += z[l] * y[l];
        }
    }
    let (mut t0, mut t1) = (reduce(&s), reduce(&u));
    for k in m..n {
        t0 += a0[k] * b[k];
        t1 += a1[k] * b[k];
    }
    (t0, t1)
}

#[cfg(test)]
mod tests {
    use super::*;
    use nalgebra::DMatrix;

    fn packed(m: &DMatrix<f64>) -> Vec<f64> {
        (0..m.nrows()).flat_map(|i| (0..=i).map(move |j| (i, j))).map(|(i, j)| m[(i, j)]).collect()
    }

    /// A random-ish SPD matrix with wildly different scales per row.
    fn spd(n: usize) -> DMatrix<f64> {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        let mut next = || {
            state = state.wrapping_mul(6_364_136_223_846_793_005).wrapping_add(1_442_695_040_888_963_407);
            (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5
        };
        let a = DMatrix::from_fn(n, n + 3, |_, _| next());
        let s = &a * a.transpose() + DMatrix::identity(n, n) * 0.1;
        let scale = DMatrix::from_fn(n, n, |i, j| if i == j { 10f64.powi((i % 9) as i32 - 4) } else { 0.0 });
        &scale * s * &scale
    }

    #[test]
    fn the_factor_is_a_cholesky_factor() {
        for n in [1, 2, 5, 16, 17, 33, 40] {
            let m = spd(n);
            let mut a = packed(&m);
            cholesky_in_place(&mut a, n).unwrap();
            let l = DMatrix::from_fn(n, n, |i, j| if j <= i { a[row_offset(i) + j] } else { 0.0 });
            let back = &l * l.transpose();
            let err = (&back - &m).abs().max() / m.abs().max();
            assert!(err < 1e-13, "n = {n}: {err:e}");
        }
    }

    #[test]
    fn accepts_psd_and_names_the_first_failing_row() {
        let n = 40;
        let m = spd(n);
        check(&packed(&m), n, TOLERANCE).unwrap();
        // A singular PSD matrix (rank 1) passes.
        let v = DMatrix::from_fn(n, 1, |i, _| (i as f64 - 7.5) * 10f64.powi((i % 5) as i32));
        check(&packed(&(&v * v.transpose())), n, TOLERANCE).unwrap();
        // Break the correlation between rows 20 and 30: |ρ| = 1.01.
        let mut bad = m.clone();
        let c = 1.01 * (m[(20, 20)] * m[(30, 30)]).sqrt();
        bad[(30, 20)] = c;
        bad[(20, 30)] = c;
        match check(&packed(&bad), n, TOLERANCE) {
            Err(Defect::Indefinite { row, pivot, .. }) => assert!(row == 30 && pivot < 0.0, "{row} {pivot}"),
            other => panic!("{other:?}"),
        }
        let mut neg = m.clone();
        neg[(12, 12)] = -1e-300;
        assert_eq!(check(&packed(&neg), n, TOLERANCE), Err(Defect::NegativeVariance { row: 12, value: -1e-300 }));
        let mut nan = m.clone();
        nan[(9, 3)] = f64::NAN;
        assert!(matches!(check(&packed(&nan), n, TOLERANCE), Err(Defect::NonFinite { row: 9, col: 3, .. })));
        let mut zero = m.clone();
        for j in 0..n {
            zero[(5, j)] = 0.0;
            zero[(j, 5)] = 0.0;
        }
        check(&packed(&zero), n, TOLERANCE).unwrap();
        zero[(5, 2)] = 1e-30;
        assert_eq!(
            check(&packed(&zero), n, TOLERANCE),
            Err(Defect::ZeroVarianceCovaries { row: 5, col: 2, value: 1e-30 })
        );
        assert_eq!(check(&[1.0, 0.0], 2, TOLERANCE), Err(Defect::Length { len: 2, expected: 3 }));
    }

    #[test]
    fn the_tolerance_is_on_the_correlation_scale() {
        // [[1, ρ], [ρ, 1]] scaled by wildly different units has λ_min(R) = 1 − ρ.
        for (da, db) in [(1.0f64, 1.0f64), (1e12, 1e-8), (1e-200, 1e100)] {
            let cov = |rho: f64| vec![da, rho * (da * db).sqrt(), db];
            check(&cov(1.0 + 0.5 * TOLERANCE), 2, TOLERANCE).unwrap();
            assert!(matches!(check(&cov(1.0 + 2.0 * TOLERANCE), 2, TOLERANCE), Err(Defect::Indefinite { row: 1, .. })));
            check(&cov(-1.0), 2, TOLERANCE).unwrap();
        }
    }
}
