// The downdate Σ ← Σ − (k₀p₀ᵀ + k₁p₁ᵀ) over Σ's packed lower triangle (entry (i, j), i ≥ j,
// at i(i+1)/2 + j), written several ways in plain JavaScript to find the fastest one for
// `js_packed` (bench/js/packed.mjs). Every variant does, per entry, exactly
// `s − (k₀[i] p₀[j] + k₁[i] p₁[j])`, the Rust kernel's operation, so all give the same bits;
// they differ in loop order, loads shared between rows and the views they index.
// `node bench/js/packed-variants.mjs` times them.

/** Rows i0 … n − 1 one at a time, row i0 starting at offset `o`: the tail the blocked
 * variants leave, and with i0 = 0 the whole triangle. */
function rowsFrom(s, i0, o, n, k0, k1, p0, p1) {
  for (let i = i0; i < n; i++) {
    const a = k0[i];
    const b = k1[i];
    for (let j = 0; j <= i; j++) s[o + j] -= a * p0[j] + b * p1[j];
    o += i + 1;
  }
}

/** The corner a block of `m` rows starting at row i leaves to itself: rows i + 1 … i + m − 1,
 * columns i + 1 … the diagonal, row i + 1 starting at offset `o1`. */
function corner(s, i, m, o1, k0, k1, p0, p1) {
  let o = o1;
  for (let r = 1; r < m; r++) {
    const a = k0[i + r];
    const b = k1[i + r];
    for (let j = i + 1; j <= i + r; j++) s[o + j] -= a * p0[j] + b * p1[j];
    o += i + r + 1;
  }
}

/** One row at a time. */
export function rows(s, n, k0, k1, p0, p1) {
  rowsFrom(s, 0, 0, n, k0, k1, p0, p1);
}

/** Rows i and i + 1 together: each load of p serves both rows (the Rust kernel's order). */
export function rowPairs(s, n, k0, k1, p0, p1) {
  let i = 0;
  for (; i + 1 < n; i += 2) {
    const o0 = (i * (i + 1)) / 2;
    const o1 = o0 + i + 1;
    const ka0 = k0[i];
    const kb0 = k1[i];
    const ka1 = k0[i + 1];
    const kb1 = k1[i + 1];
    for (let j = 0; j <= i; j++) {
      const x = p0[j];
      const y = p1[j];
      s[o0 + j] -= ka0 * x + kb0 * y;
      s[o1 + j] -= ka1 * x + kb1 * y;
    }
    s[o1 + i + 1] -= ka1 * p0[i + 1] + kb1 * p1[i + 1];
  }
  rowsFrom(s, i, (i * (i + 1)) / 2, n, k0, k1, p0, p1);
}

/** Row pairs over one interleaved p (p[2j] = p₀[j], p[2j + 1] = p₁[j]): one stream of p. */
export function rowPairsInterleaved(s, n, k0, k1, p0, p1, p) {
  let i = 0;
  for (; i + 1 < n; i += 2) {
    const o0 = (i * (i + 1)) / 2;
    const o1 = o0 + i + 1;
    const ka0 = k0[i];
    const kb0 = k1[i];
    const ka1 = k0[i + 1];
    const kb1 = k1[i + 1];
    for (let j = 0; j <= i; j++) {
      const x = p[2 * j];
      const y = p[2 * j + 1];
      s[o0 + j] -= ka0 * x + kb0 * y;
      s[o1 + j] -= ka1 * x + kb1 * y;
    }
    s[o1 + i + 1] -= ka1 * p[2 * i + 2] + kb1 * p[2 * i + 3];
  }
  if (i < n) {
    const o = (i * (i + 1)) / 2;
    for (let j = 0; j <= i; j++) s[o + j] -= k0[i] * p[2 * j] + k1[i] * p[2 * j + 1];
  }
}

/** Row pairs, the inner loop unrolled by two. */
export function rowPairsUnrolled(s, n, k0, k1, p0, p1) {
  let i = 0;
  for (; i + 1 < n; i += 2) {
    const o0 = (i * (i + 1)) / 2;
    const o1 = o0 + i + 1;
    const ka0 = k0[i];
    const kb0 = k1[i];
    const ka1 = k0[i + 1];
    const kb1 = k1[i + 1];
    let j = 0;
    for (; j + 1 <= i; j += 2) {
      const x0 = p0[j];
      const y0 = p1[j];
      const x1 = p0[j + 1];
      const y1 = p1[j + 1];
      s[o0 + j] -= ka0 * x0 + kb0 * y0;
      s[o0 + j + 1] -= ka0 * x1 + kb0 * y1;
      s[o1 + j] -= ka1 * x0 + kb1 * y0;
      s[o1 + j + 1] -= ka1 * x1 + kb1 * y1;
    }
    for (; j <= i; j++) {
      const x = p0[j];
      const y = p1[j];
      s[o0 + j] -= ka0 * x + kb0 * y;
      s[o1 + j] -= ka1 * x + kb1 * y;
    }
    s[o1 + i + 1] -= ka1 * p0[i + 1] + kb1 * p1[i + 1];
  }
  rowsFrom(s, i, (i * (i + 1)) / 2, n, k0, k1, p0, p1);
}

/** Four rows at a time: each load of p serves four rows; the triangle's corner on its own. */
export function rowQuads(s, n, k0, k1, p0, p1) {
  let i = 0;
  for (; i + 3 < n; i += 4) {
    const o0 = (i * (i + 1)) / 2;
    const o1 = o0 + i + 1;
    const o2 = o1 + i + 2;
    const o3 = o2 + i + 3;
    const a0 = k0[i], b0 = k1[i], a1 = k0[i + 1], b1 = k1[i + 1];
    const a2 = k0[i + 2], b2 = k1[i + 2], a3 = k0[i + 3], b3 = k1[i + 3];
    for (let j = 0; j <= i; j++) {
      const x = p0[j];
      const y = p1[j];
      s[o0 + j] -= a0 * x + b0 * y;
      s[o1 + j] -= a1 * x + b1 * y;
      s[o2 + j] -= a2 * x + b2 * y;
      s[o3 + j] -= a3 * x + b3 * y;
    }
    corner(s, i, 4, o1, k0, k1, p0, p1);
  }
  rowsFrom(s, i, (i * (i + 1)) / 2, n, k0, k1, p0, p1);
}

/** Row pairs over per-row views made once (`views[i]` = row i), indexed from 0. */
export function rowPairsViews(views, n, k0, k1, p0, p1) {
  let i = 0;
  for (; i + 1 < n; i += 2) {
    const r0 = views[i];
    const r1 = views[i + 1];
    const ka0 = k0[i];
    const kb0 = k1[i];
    const ka1 = k0[i + 1];
    const kb1 = k1[i + 1];
    for (let j = 0; j <= i; j++) {
      const x = p0[j];
      const y = p1[j];
      r0[j] -= ka0 * x + kb0 * y;
      r1[j] -= ka1 * x + kb1 * y;
    }
    r1[i + 1] -= ka1 * p0[i + 1] + kb1 * p1[i + 1];
  }
  if (i < n) {
    const r = views[i];
    for (let j = 0; j <= i; j++) r[j] -= k0[i] * p0[j] + k1[i] * p1[j];
  }
}

/** The per-row views `rowPairsViews` indexes. */
export function rowViews(s, n) {
  const views = new Array(n);
  for (let i = 0; i < n; i++) views[i] = s.subarray((i * (i + 1)) / 2, ((i + 1) * (i + 2)) / 2);
  return views;
}

/** `rowQuads` with integer offsets kept by addition (no division per row). */
export function rowQuadsInt(s, n, k0, k1, p0, p1) {
  let i = 0;
  let o0 = 0;
  for (; i + 3 < n; i += 4) {
    const o1 = o0 + i + 1;
    const o2 = o1 + i + 2;
    const o3 = o2 + i + 3;
    const a0 = k0[i], b0 = k1[i], a1 = k0[i + 1], b1 = k1[i + 1];
    const a2 = k0[i + 2], b2 = k1[i + 2], a3 = k0[i + 3], b3 = k1[i + 3];
    for (let j = 0; j <= i; j++) {
      const x = p0[j];
      const y = p1[j];
      s[o0 + j] -= a0 * x + b0 * y;
      s[o1 + j] -= a1 * x + b1 * y;
      s[o2 + j] -= a2 * x + b2 * y;
      s[o3 + j] -= a3 * x + b3 * y;
    }
    corner(s, i, 4, o1, k0, k1, p0, p1);
    o0 = o3 + i + 4;
  }
  rowsFrom(s, i, o0, n, k0, k1, p0, p1);
}

/** Eight rows at a time: each load of p serves eight rows. */
export function rowOctets(s, n, k0, k1, p0, p1) {
  let i = 0;
  let o0 = 0;
  for (; i + 7 < n; i += 8) {
    const o1 = o0 + i + 1;
    const o2 = o1 + i + 2;
    const o3 = o2 + i + 3;
    const o4 = o3 + i + 4;
    const o5 = o4 + i + 5;
    const o6 = o5 + i + 6;
    const o7 = o6 + i + 7;
    const a0 = k0[i], b0 = k1[i], a1 = k0[i + 1], b1 = k1[i + 1];
    const a2 = k0[i + 2], b2 = k1[i + 2], a3 = k0[i + 3], b3 = k1[i + 3];
    const a4 = k0[i + 4], b4 = k1[i + 4], a5 = k0[i + 5], b5 = k1[i + 5];
    const a6 = k0[i + 6], b6 = k1[i + 6], a7 = k0[i + 7], b7 = k1[i + 7];
    for (let j = 0; j <= i; j++) {
      const x = p0[j];
      const y = p1[j];
      s[o0 + j] -= a0 * x + b0 * y;
      s[o1 + j] -= a1 * x + b1 * y;
      s[o2 + j] -= a2 * x + b2 * y;
      s[o3 + j] -= a3 * x + b3 * y;
      s[o4 + j] -= a4 * x + b4 * y;
      s[o5 + j] -= a5 * x + b5 * y;
      s[o6 + j] -= a6 * x + b6 * y;
      s[o7 + j] -= a7 * x + b7 * y;
    }
    corner(s, i, 8, o1, k0, k1, p0, p1);
    o0 = o7 + i + 8;
  }
  rowsFrom(s, i, o0, n, k0, k1, p0, p1);
}

/** Four rows at a time, integer offsets, the inner loop unrolled by two. */
export function rowQuadsUnrolled(s, n, k0, k1, p0, p1) {
  let i = 0;
  let o0 = 0;
  for (; i + 3 < n; i += 4) {
    const o1 = o0 + i + 1;
    const o2 = o1 + i + 2;
    const o3 = o2 + i + 3;
    const a0 = k0[i], b0 = k1[i], a1 = k0[i + 1], b1 = k1[i + 1];
    const a2 = k0[i + 2], b2 = k1[i + 2], a3 = k0[i + 3], b3 = k1[i + 3];
    let j = 0;
    for (; j < i; j += 2) {
      const x = p0[j];
      const y = p1[j];
      const u = p0[j + 1];
      const v = p1[j + 1];
      s[o0 + j] -= a0 * x + b0 * y;
      s[o0 + j + 1] -= a0 * u + b0 * v;
      s[o1 + j] -= a1 * x + b1 * y;
      s[o1 + j + 1] -= a1 * u + b1 * v;
      s[o2 + j] -= a2 * x + b2 * y;
      s[o2 + j + 1] -= a2 * u + b2 * v;
      s[o3 + j] -= a3 * x + b3 * y;
      s[o3 + j + 1] -= a3 * u + b3 * v;
    }
    if (j === i) {
      const x = p0[j];
      const y = p1[j];
      s[o0 + j] -= a0 * x + b0 * y;
      s[o1 + j] -= a1 * x + b1 * y;
      s[o2 + j] -= a2 * x + b2 * y;
      s[o3 + j] -= a3 * x + b3 * y;
    }
    corner(s, i, 4, o1, k0, k1, p0, p1);
    o0 = o3 + i + 4;
  }
  rowsFrom(s, i, o0, n, k0, k1, p0, p1);
}
