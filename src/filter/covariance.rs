//! Σ's storage: the lower triangle of the symmetric (3+2N)×(3+2N) matrix, packed row
//! by row.
//!
//! Row `i` holds Σ[i][0..=i] and starts at offset `i(i+1)/2`, so
//!
//! ```text
//! index(i, j) = i(i+1)/2 + j        for i ≥ j   (and index(j, i) for i < j)
//! ```
//!
//! Why this layout: the observation update is a symmetric downdate, so one triangle is
//! all it needs to read and write — half the bytes of a dense matrix, which is what an
//! update at the memory-bandwidth limit is paid in. The upper triangle is never stored,
//! so every read returns an exactly symmetric Σ by construction. And a landmark's birth
//! appends two rows at the end of the buffer: the existing entries never move, and
//! geometric growth of the buffer (by half, capped at `max_landmarks`; see
//! [`PackedSymmetric::try_reserve_rows_capped`]) makes births amortised O(N) instead of an
//! O(N²) copy each.
//!
//! The kernels: [`PackedSymmetric::downdate`] (the correction, one sweep for any number of
//! stacked observations), [`PackedSymmetric::transform_pose_columns`] (the prediction's
//! Σxm ← G Σxm) and [`PackedSymmetric::remove_pair`] (retirement, compacted in place).
//! All are plain element-wise f64 loops with a fixed order of operations, so native and
//! wasm builds give the same bits.

use nalgebra::DMatrix;

/// Runs `kernel::<P>(…, c)` over the component pairs of a downdate in blocks of up to
/// four pairs (`P` = 4, 3, 2 or 1), `c` the block's first component: the pair count is a
/// constant inside each kernel, so its pair loop unrolls and its j loop vectorises.
macro_rules! by_pair_blocks {
    ($components:expr, $c:ident, $kernel:ident($($arg:expr),*)) => {{
        let mut $c = 0;
        while $c < $components {
            let pairs = (($components - $c) / 2).min(4);
            match pairs {
                4 => $kernel::<4>($($arg),*),
                3 => $kernel::<3>($($arg),*),
                2 => $kernel::<2>($($arg),*),
                _ => $kernel::<1>($($arg),*),
            }
            $c += 2 * pairs;
        }
    }};
}

/// Offset of row `i` in the packed buffer.
#[inline(always)]
pub const fn row_offset(i: usize) -> usize {
    i * (i + 1) / 2
}

/// Number of stored entries of an n×n symmetric matrix.
#[inline(always)]
pub const fn packed_len(n: usize) -> usize {
    n * (n + 1) / 2
}

/// A symmetric n×n matrix stored as its packed lower triangle, row by row.
///
/// Layout: entry (i, j) with i ≥ j lives at `row_offset(i) + j = i(i+1)/2 + j` of
/// [`as_packed`](Self::as_packed); (i, j) with i < j is the same entry as (j, i), so the
/// matrix is exactly symmetric by construction. Invariant, kept by every method: the
/// buffer holds exactly `packed_len(dim)` entries (its capacity may be larger). Indices
/// are checked: a read or write at i ≥ dim or j ≥ dim panics, in every build.
///
/// The filter owns one (Σ); it is public for the tests and the benchmark that measure
/// its kernels ([`downdate`](Self::downdate), [`transform_pose_columns`](Self::transform_pose_columns)).
/// The operations that change its size are the filter's own and crate-private.
#[derive(Debug, Clone, PartialEq, Default)]
pub struct PackedSymmetric {
    dim: usize,
    data: Vec<f64>,
}

impl PackedSymmetric {
    /// The `dim`×`dim` zero matrix.
    pub fn zeros(dim: usize) -> Self {
        PackedSymmetric { dim, data: vec![0.0; packed_len(dim)] }
    }

    /// From a dense square matrix, reading its lower triangle (the upper one is ignored:
    /// the caller checks symmetry).
    ///
    /// # Panics
    /// If `m` is not square.
    pub fn from_lower(m: &DMatrix<f64>) -> Self {
        assert_eq!(m.nrows(), m.ncols(), "PackedSymmetric::from_lower needs a square matrix");
        let n = m.nrows();
        let mut data = Vec::with_capacity(packed_len(n));
        for i in 0..n {
            for j in 0..=i {
                data.push(m[(i, j)]);
            }
        }
        PackedSymmetric { dim: n, data }
    }

    /// From a packed buffer in this layout (see the type's docs); `None` if its length is
    /// not `packed_len(dim)`.
    pub fn from_packed(dim: usize, data: Vec<f64>) -> Option<Self> {
        (data.len() == packed_len(dim)).then_some(PackedSymmetric { dim, data })
    }

    /// n, the number of rows (and columns).
    #[inline]
    pub fn dim(&self) -> usize {
        self.dim
    }

    /// The packed lower triangle, row by row (see the module docs for the layout).
    #[inline]
    pub fn as_packed(&self) -> &[f64] {
        &self.data
    }

    /// Bytes reserved by the buffer (its capacity, not its length).
    pub fn capacity_bytes(&self) -> usize {
        self.data.capacity() * core::mem::size_of::<f64>()
    }

    /// Entry (i, j), equal to (j, i).
    ///
    /// # Panics
    /// If i ≥ dim or j ≥ dim (the buffer holds exactly `packed_len(dim)` entries, so the
    /// slice index catches every such call).
    #[inline(always)]
    pub fn get(&self, i: usize, j: usize) -> f64 {
        let (a, b) = if i >= j { (i, j) } else { (j, i) };
        self.data[row_offset(a) + b]
    }

    /// Sets entry (i, j) — which is entry (j, i) too — to `v`.
    ///
    /// # Panics
    /// If i ≥ dim or j ≥ dim, as [`get`](Self::get).
    #[inline(always)]
    pub fn set(&mut self, i: usize, j: usize, v: f64) {
        let (a, b) = if i >= j { (i, j) } else { (j, i) };
        self.data[row_offset(a) + b] = v;
    }

    /// Row `i` of the lower triangle: `Σ[i][0..=i]`.
    ///
    /// # Panics
    /// If i ≥ dim.
    #[inline(always)]
    pub fn row(&self, i: usize) -> &[f64] {
        let o = row_offset(i);
        &self.data[o..o + i + 1]
    }

    /// Row `i` of the lower triangle, writable. Panics if i ≥ dim.
    #[inline(always)]
    pub(crate) fn row_mut(&mut self, i: usize) -> &mut [f64] {
        let o = row_offset(i);
        &mut self.data[o..o + i + 1]
    }

    /// The full symmetric matrix (allocates n²).
    pub fn to_dense(&self) -> DMatrix<f64> {
        let n = self.dim;
        let mut m = DMatrix::zeros(n, n);
        for i in 0..n {
            for (j, &v) in self.row(i).iter().enumerate() {
                m[(i, j)] = v;
                m[(j, i)] = v;
            }
        }
        m
    }

    /// Appends one row and column: `row` holds `Σ[n][0..=n]` for the new last index
    /// n = dim (its cross terms, then its diagonal).
    ///
    /// # Panics
    /// If `row` does not yield exactly dim + 1 entries, in every build; the matrix is
    /// restored to its previous size first.
    pub(crate) fn push_row(&mut self, row: impl IntoIterator<Item = f64>) {
        let before = self.data.len();
        self.data.extend(row);
        let pushed = self.data.len() - before;
        if pushed != self.dim + 1 {
            self.data.truncate(before);
            panic!(
                "PackedSymmetric::push_row: a row of a {0}×{0} matrix needs {1} entries, got {pushed}",
                self.dim + 1,
                self.dim + 1
            );
        }
        self.dim += 1;
    }

    /// Deletes rows and columns `k` and `k + 1`, compacting in place: every later entry
    /// moves towards the front, so one forward sweep with no second buffer suffices.
    ///
    /// # Panics
    /// Unless k + 1 < dim (checked in every build, before anything moves).
    pub(crate) fn remove_pair(&mut self, k: usize) {
        let n = self.dim;
        assert!(k + 1 < n, "PackedSymmetric::remove_pair({k}) needs k + 1 < dim = {n}");
        let mut write = row_offset(k);
        for i in k + 2..n {
            let o = row_offset(i);
            // Row i loses its entries in columns k and k+1.
            self.data.copy_within(o..o + k, write);
            write += k;
            self.data.copy_within(o + k + 2..o + i + 1, write);
            write += i - 1 - k;
        }
        self.data.truncate(write);
        self.dim = n - 2;
        debug_assert_eq!(self.data.len(), packed_len(self.dim));
    }

    /// Makes room for `rows` more rows. Growth is geometric — the capacity grows by at
    /// least half — so a run of births costs amortised O(n) each, and it never reserves
    /// past `max_dim` rows: at the configured landmark cap the buffer is exactly Σ's size.
    ///
    /// Why 1.5 and not the usual 2: with a factor below the golden ratio the blocks freed
    /// by earlier growth add up to more than the next request, so an allocator that
    /// coalesces (dlmalloc in wasm, whose memory never shrinks) can reuse them. Measured at
    /// N = 2000: wasm memory after the benchmark's filter phase 126 MB with 1.5 against
    /// 192 MB with 2 (Σ itself is 64 MB).
    ///
    /// # Errors
    /// the allocator's [`TryReserveError`](std::collections::TryReserveError); the
    /// matrix is unchanged (only its capacity is reserved on success).
    pub(crate) fn try_reserve_rows_capped(
        &mut self,
        rows: usize,
        max_dim: usize,
    ) -> Result<(), std::collections::TryReserveError> {
        let need = packed_len(self.dim + rows);
        let cap = self.data.capacity();
        if need <= cap {
            return Ok(());
        }
        let target = (cap + cap / 2).min(packed_len(max_dim)).max(need);
        self.data.try_reserve_exact(target - self.data.len())
    }

    /// `Σ[i][0..3] ← G Σ[i][0..3]` for every row i ≥ 3: the pose–map block Σxm ← G Σxm of a
    /// prediction, and nothing else. One short write per row; O(n), no allocation.
    ///
    /// Each row's head sits on a page of its own once rows are longer than 512 entries,
    /// so at large N this loop is paid in TLB misses more than in arithmetic. Every output
    /// is `(g_r0 s0 + g_r1 s1) + g_r2 s2`, the association of nalgebra's 3×3 product, so
    /// the result is bit-identical to `g * s` (tested). A wasm `f64x2` version of the head
    /// was tried; on this shared machine its effect was lost in the noise, so it was not kept.
    pub fn transform_pose_columns(&mut self, g: &nalgebra::Matrix3<f64>) {
        let g =
            [[g[(0, 0)], g[(0, 1)], g[(0, 2)]], [g[(1, 0)], g[(1, 1)], g[(1, 2)]], [g[(2, 0)], g[(2, 1)], g[(2, 2)]]];
        let start = row_offset(3.min(self.dim));
        let mut rest = &mut self.data[start..];
        for i in 3..self.dim {
            // Splitting row by row costs one length check per row and none per entry.
            let (row, tail) = core::mem::take(&mut rest).split_at_mut(i + 1);
            rest = tail;
            transform_head(&mut row[..3], &g);
        }
    }

    /// The symmetric downdate Σ ← Σ − Σ_c k_c p_cᵀ over the lower triangle, for pairs of
    /// component vectors `k = [k_0 k_1 …]`, `p = [p_0 p_1 …]` each of length n, stored
    /// component-major (`k[c * n + i]`).
    ///
    /// One sweep over the packed buffer: each row is loaded from memory once, and up to
    /// four component pairs (a joint update of four observations) are applied to each
    /// entry while it sits in a register, so a stacked update costs one pass however many
    /// observations it holds. With p = ΣHᵀ and k = p S⁻¹ the subtracted matrix is K S Kᵀ,
    /// symmetric, so the lower triangle is the whole update.
    ///
    /// Every entry sees exactly the operations of [`downdate_reference`](Self::downdate_reference)
    /// in the same order — `s ← s − (k_a p_a + k_b p_b)` pair after pair — so the result is
    /// bit-identical to it on every target. The inner loops are plain element-wise f64
    /// arithmetic, which LLVM vectorises (SSE2 on x86_64, SIMD128 on wasm32) without
    /// reassociating or contracting into FMA, so vectorisation cannot change a bit either.
    ///
    /// # Panics
    /// Unless `components` is even and `k` and `p` each hold at least `components · dim`
    /// entries (checked before anything is written).
    pub fn downdate(&mut self, k: &[f64], p: &[f64], components: usize) {
        let n = self.dim;
        assert!(components % 2 == 0 && k.len() >= components * n && p.len() >= components * n);
        // Rows four at a time: rows i..i + 4 share the loads of p[0..=i] (see
        // `downdate_row_quad` for what that was measured to save); the last n mod 4 rows
        // one by one (a kernel for two rows would only add code for at most three rows).
        let mut i = 0;
        while i + 3 < n {
            let (r0, rest) = self.data[row_offset(i)..row_offset(i + 4)].split_at_mut(i + 1);
            let (r1, rest) = rest.split_at_mut(i + 2);
            let (r2, r3) = rest.split_at_mut(i + 3);
            by_pair_blocks!(components, c, downdate_row_quad(r0, r1, r2, r3, k, p, n, i, c));
            i += 4;
        }
        while i < n {
            let row = &mut self.data[row_offset(i)..row_offset(i + 1)];
            by_pair_blocks!(components, c, downdate_row(row, k, p, n, i, c));
            i += 1;
        }
    }

    /// Diagonal entry (i, i) as [`downdate`](Self::downdate) would leave it, without
    /// writing anything: `Σ_ii − (k_a[i] p_a[i] + k_b[i] p_b[i])` pair after pair, the
    /// kernel's own operations in the kernel's order, so the value is bit for bit the one
    /// the sweep would store. O(components); the update checks the new variances with it
    /// before it commits to a sweep.
    ///
    /// # Panics
    /// If i ≥ dim, or `k`, `p` hold fewer than `components · dim` entries.
    #[inline]
    pub fn downdate_diagonal(&self, i: usize, k: &[f64], p: &[f64], components: usize) -> f64 {
        let n = self.dim;
        let mut s = self.get(i, i);
        let mut c = 0;
        while c + 1 < components {
            s -= k[c * n + i] * p[c * n + i] + k[(c + 1) * n + i] * p[(c + 1) * n + i];
            c += 2;
        }
        s
    }

    /// The portable reference of [`downdate`](Self::downdate): the plain triple loop, one
    /// component pair at a time. Kept for the tests that pin the fast path to it bit for bit.
    /// Same layout of `k` and `p`, and the same panics, as `downdate`.
    #[doc(hidden)]
    pub fn downdate_reference(&mut self, k: &[f64], p: &[f64], components: usize) {
        let n = self.dim;
        assert!(components % 2 == 0 && k.len() >= components * n && p.len() >= components * n);
        for i in 0..n {
            for j in 0..=i {
                let mut s = self.data[row_offset(i) + j];
                let mut c = 0;
                while c < components {
                    s -= k[c * n + i] * p[c * n + j] + k[(c + 1) * n + i] * p[(c + 1) * n + j];
                    c += 2;
                }
                self.data[row_offset(i) + j] = s;
            }
        }
    }
}

/// Rows i..i + 4 (`r0`…`r3`, of i + 1 … i + 4 entries) of the downdate for `P` component
/// pairs from `c0`: the same operations per entry as [`downdate_row`], with each load of
/// p[j] serving four rows; the six entries of rows i + 1..i + 4 past column i (the
/// triangle the four rows end in) are done one by one.
///
/// Why four rows: the loop is mostly issue-bound — with two rows it ran at about
/// 2.8 G entries/s at N = 250 and 2.4 G at N = 1000 under Node, Σ's 16 MB at N = 1000
/// being in this machine's L3. Per `f64x2` of one row it does the fixed arithmetic (two
/// `mul`, one `add`, one `sub`), a load and a store of Σ, and its share of what the rows
/// processed together have in common: the two loads of p and the loop's address
/// arithmetic. Four rows instead of two halve that share. Measured in wasm, two rows
/// against four, same session, interleaved:
///
/// - the kernel alone, rank 2, n = 2003 (N = 1000): 0.84–0.90 → 0.70–0.75 ms under
///   Node 20, 0.80–0.85 → 0.72 ms in Chromium 156; n = 503 (N = 250): 0.046–0.048 →
///   0.040–0.042 ms and 0.039 → 0.034 ms; rank 4 (n = 2001) 1.37 → 1.23 ms and
///   1.09 → 1.07 ms, rank 8 (n = 1002) 0.60 → 0.57 ms and 0.54 → 0.54 ms;
/// - the benchmark's `update`, 6 runs of `bench/run.mjs` and of `bench/browser.mjs` per
///   build, alternating, on a loaded machine: median over the runs of each run's median
///   (and of its minimum over rounds) at N = 1000 0.98 → 0.92 ms (0.86 → 0.76) under
///   Node, 0.95 → 0.81 ms (0.87 → 0.71) in Chromium; at N = 250 0.063 → 0.050 ms
///   (0.048 → 0.044) and 0.052 → 0.053 ms (0.048 → 0.042). Against `js_packed` timed in
///   the same rounds, wasm went from 2.8× to 3.0× faster at N = 1000 under Node and
///   from 2.1× to 2.5× in Chromium.
///
/// Six rows was within 3 % of four at rank 2 and N = 1000, 9 % slower at N = 250 in
/// Chromium and 5 % slower at rank 8; eight rows no better at rank 2 and slower at rank 8
/// (by a third under Node: its 32 gains cannot all stay in registers); a hand-written
/// `core::arch::wasm32` form (two, three, four or six rows, one or two `f64x2` per row
/// and step, the same operations) was slower than this auto-vectorised loop in both
/// engines. The wasm loop has no bounds checks (checked in the module: the slices are
/// cut to `len` before it).
///
/// At rank 8 (four pairs, a joint step of four observations) on an AMD EPYC the sweep
/// runs at about 2.3 × the benchmark's arithmetic floor under Node (1.5 × natively), and
/// this is what bounds it: TurboFan's code for one iteration (four rows, one `f64x2`
/// each: 8 entries) is the 64 arithmetic operations, 32 reloads of gains (4 rows × 4
/// pairs × 2 gains, hoisted by LLVM, cannot all stay in x86-64's 16 vector registers,
/// and V8 does not fold a reload into the multiply), 8 loads of p with their address
/// arithmetic, and 4 loads and 4 stores of Σ — about 125 instructions where the floor
/// has 64, with the loads at two per cycle setting the pace. Timed against it in wasm
/// under Node 20 at rank 8 and n = 2003, same session, same bits: one row at a time
/// (gains in registers, no sharing of p) 1.14 ×, two rows 1.13 ×, the auto-vectorised
/// loop over 2, 4 or 8 entries per row and step 2.8 ×, 1.6 ×, 1.4 ×, and
/// `core::arch::wasm32` with four rows × two `f64x2` (gains held as splats, or re-read
/// as splat loads) 1.7 × and 1.9 × its time. On an Intel Xeon, whose cores issue more
/// loads per cycle, the same joint step ran at 1.38 × the floor.
#[allow(clippy::too_many_arguments)]
#[inline(always)]
fn downdate_row_quad<const P: usize>(
    r0: &mut [f64],
    r1: &mut [f64],
    r2: &mut [f64],
    r3: &mut [f64],
    k: &[f64],
    p: &[f64],
    n: usize,
    i: usize,
    c0: usize,
) {
    let len = r0.len();
    let (r1, t1) = r1.split_at_mut(len);
    let (r2, t2) = r2.split_at_mut(len);
    let (r3, t3) = r3.split_at_mut(len);
    // ka[r][q], kb[r][q]: row i + r's gains of pair q.
    let mut ka = [[0.0; P]; 4];
    let mut kb = [[0.0; P]; 4];
    let mut pa: [&[f64]; P] = [&[]; P];
    let mut pb: [&[f64]; P] = [&[]; P];
    for q in 0..P {
        let (a, b) = (c0 + 2 * q, c0 + 2 * q + 1);
        for r in 0..4 {
            ka[r][q] = k[a * n + i + r];
            kb[r][q] = k[b * n + i + r];
        }
        pa[q] = &p[a * n..a * n + len];
        pb[q] = &p[b * n..b * n + len];
    }
    for j in 0..len {
        let (mut s0, mut s1, mut s2, mut s3) = (r0[j], r1[j], r2[j], r3[j]);
        for q in 0..P {
            let (x, y) = (pa[q][j], pb[q][j]);
            s0 -= ka[0][q] * x + kb[0][q] * y;
            s1 -= ka[1][q] * x + kb[1][q] * y;
            s2 -= ka[2][q] * x + kb[2][q] * y;
            s3 -= ka[3][q] * x + kb[3][q] * y;
        }
        r0[j] = s0;
        r1[j] = s1;
        r2[j] = s2;
        r3[j] = s3;
    }
    // Entries (i + 1, i + 1), (i + 2, i + 1..=i + 2), (i + 3, i + 1..=i + 3).
    downdate_entries::<P>(t1, &ka[1], &kb[1], p, n, len, c0);
    downdate_entries::<P>(t2, &ka[2], &kb[2], p, n, len, c0);
    downdate_entries::<P>(t3, &ka[3], &kb[3], p, n, len, c0);
}

/// Entries j0.. of one row (`t`, a few entries), whose gains of the `P` pairs from `c0`
/// are `ka`, `kb`: each `s ← s − (ka p_a[j] + kb p_b[j])`, pairs in order.
#[inline(always)]
fn downdate_entries<const P: usize>(
    t: &mut [f64],
    ka: &[f64; P],
    kb: &[f64; P],
    p: &[f64],
    n: usize,
    j0: usize,
    c0: usize,
) {
    for (d, e) in t.iter_mut().enumerate() {
        let j = j0 + d;
        let mut s = *e;
        for q in 0..P {
            let (a, b) = (c0 + 2 * q, c0 + 2 * q + 1);
            s -= ka[q] * p[a * n + j] + kb[q] * p[b * n + j];
        }
        *e = s;
    }
}

/// t = G s for the first three entries of one row: `t_r = (g_r0 s0 + g_r1 s1) + g_r2 s2`.
#[inline(always)]
fn transform_head(r: &mut [f64], g: &[[f64; 3]; 3]) {
    let s = [r[0], r[1], r[2]];
    for (t, gr) in r.iter_mut().zip(g) {
        *t = gr[0] * s[0] + gr[1] * s[1] + gr[2] * s[2];
    }
}

/// Row i of the downdate for `P` component pairs starting at component `c0`:
/// `row[j] ← row[j] − Σ_q (k_{2q}[i] p_{2q}[j] + k_{2q+1}[i] p_{2q+1}[j])`, pairs in order.
///
/// `P` is a constant so the pair loop unrolls and every slice is cut to the row's length
/// up front: the j loop then has no bounds checks and no loop-carried dependence, and
/// LLVM vectorises it (checked in the x86_64 assembly: `mulpd`/`subpd`, and in the wasm
/// module: `f64x2.mul`/`f64x2.sub`). A hand-written `core::arch::wasm32` version (two
/// `f64x2` per step, same operations) was tried and measured slower under Node 20 than
/// this auto-vectorised loop (joint step at N = 1000: 5.0–5.4 ms against 4.3 ms, same
/// session, interleaved), so there is no wasm-specific kernel: one code path, the same
/// bits on every target.
#[inline(always)]
fn downdate_row<const P: usize>(row: &mut [f64], k: &[f64], p: &[f64], n: usize, i: usize, c0: usize) {
    let len = row.len();
    let mut ka = [0.0; P];
    let mut kb = [0.0; P];
    let mut pa: [&[f64]; P] = [&[]; P];
    let mut pb: [&[f64]; P] = [&[]; P];
    for q in 0..P {
        let (a, b) = (c0 + 2 * q, c0 + 2 * q + 1);
        ka[q] = k[a * n + i];
        kb[q] = k[b * n + i];
        pa[q] = &p[a * n..a * n + len];
        pb[q] = &p[b * n..b * n + len];
    }
    for j in 0..len {
        let mut s = row[j];
        for q in 0..P {
            s -= ka[q] * pa[q][j] + kb[q] * pb[q][j];
        }
        row[j] = s;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn sample(n: usize) -> DMatrix<f64> {
        let a = DMatrix::from_fn(n, n, |i, j| ((i * 7 + j * 3) % 11) as f64 - 5.0);
        &a * a.transpose()
    }

    #[test]
    fn round_trips_a_dense_symmetric_matrix() {
        let m = sample(7);
        let p = PackedSymmetric::from_lower(&m);
        assert_eq!(p.as_packed().len(), 28);
        assert_eq!(p.to_dense(), m);
        assert_eq!(p.get(2, 5), m[(2, 5)]);
        assert_eq!(p.get(5, 2), m[(5, 2)]);
    }

    #[test]
    fn remove_pair_deletes_two_rows_and_columns_and_keeps_the_rest() {
        let m = sample(9);
        for k in [3, 5, 7] {
            let mut p = PackedSymmetric::from_lower(&m);
            p.remove_pair(k);
            let keep: Vec<usize> = (0..9).filter(|&i| i != k && i != k + 1).collect();
            let expect = DMatrix::from_fn(7, 7, |i, j| m[(keep[i], keep[j])]);
            assert_eq!(p.to_dense(), expect, "k = {k}");
        }
    }

    #[test]
    fn downdate_diagonal_is_the_sweeps_diagonal_bit_for_bit() {
        for (n, comps) in [(7, 2), (8, 4), (9, 8), (6, 12), (11, 16)] {
            let m = sample(n);
            let mut p = PackedSymmetric::from_lower(&m);
            let kv: Vec<f64> = (0..comps * n).map(|i| (i as f64 * 0.37).sin() * 0.1).collect();
            let pv: Vec<f64> = (0..comps * n).map(|i| (i as f64 * 0.71).cos()).collect();
            let predicted: Vec<u64> = (0..n).map(|i| p.downdate_diagonal(i, &kv, &pv, comps).to_bits()).collect();
            p.downdate(&kv, &pv, comps);
            let stored: Vec<u64> = (0..n).map(|i| p.get(i, i).to_bits()).collect();
            assert_eq!(predicted, stored, "n = {n}, {comps} components");
        }
    }

    #[test]
    fn downdate_matches_the_dense_formula() {
        let n = 6;
        let m = sample(n);
        let mut p = PackedSymmetric::from_lower(&m);
        let kv: Vec<f64> = (0..2 * n).map(|i| (i as f64 * 0.3).sin()).collect();
        let pv: Vec<f64> = (0..2 * n).map(|i| (i as f64 * 0.7).cos()).collect();
        p.downdate(&kv, &pv, 2);
        let k = DMatrix::from_column_slice(n, 2, &kv);
        let pm = DMatrix::from_column_slice(n, 2, &pv);
        let expect = &m - &k * pm.transpose();
        for i in 0..n {
            for j in 0..=i {
                assert!((p.get(i, j) - expect[(i, j)]).abs() < 1e-12);
            }
        }
    }
}
