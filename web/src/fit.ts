// Least-squares fits for the scaling meter's timings (curve fitting of measured times,
// not estimation; the times themselves come from running the Rust update).

/** t(N) ≈ a + c·(3+2N)²: a fixed per-call overhead plus a cost per Σ entry written.
 * Fitted by least squares on the relative error, so the small-N points (microseconds)
 * weigh as much as the large ones (tens of milliseconds). Returns a ≥ 0, c ≥ 0. */
export function fitQuadratic(ns: number[], ts: number[]): { a: number; c: number; eval: (n: number) => number } {
  let s11 = 0, s12 = 0, s22 = 0, r1 = 0, r2 = 0;
  for (let i = 0; i < ns.length; i++) {
    const d = 3 + 2 * ns[i];
    const x1 = 1 / ts[i];
    const x2 = (d * d) / ts[i];
    s11 += x1 * x1; s12 += x1 * x2; s22 += x2 * x2; r1 += x1; r2 += x2;
  }
  const det = s11 * s22 - s12 * s12;
  let a = (r1 * s22 - r2 * s12) / det;
  let c = (s11 * r2 - s12 * r1) / det;
  if (!(a >= 0) || !(c >= 0)) {
    // No overhead term: c alone.
    a = 0;
    c = r2 / s22;
  }
  return { a, c, eval: (n: number) => a + c * (3 + 2 * n) ** 2 };
}

/** Slope of ln t against ln N over the points where one update costs at least ten times
 * the cheapest one measured: there the fixed per-call overhead (which the cheapest point
 * is nearly all of) is under a tenth, and what is left is the work that grows with N.
 * Falls back to the largest three points when fewer qualify. */
export function fitExponent(ns: number[], ts: number[]): number {
  const floor = 10 * Math.min(...ts);
  let idx = ns.map((_, i) => i).filter((i) => ts[i] >= floor);
  if (idx.length < 3) idx = ns.map((_, i) => i).sort((i, j) => ns[i] - ns[j]).slice(-3);
  const xs = idx.map((i) => Math.log(ns[i]));
  const ys = idx.map((i) => Math.log(ts[i]));
  const mx = xs.reduce((s, v) => s + v, 0) / xs.length;
  const my = ys.reduce((s, v) => s + v, 0) / ys.length;
  let sxy = 0, sxx = 0;
  for (let i = 0; i < xs.length; i++) {
    sxy += (xs[i] - mx) * (ys[i] - my);
    sxx += (xs[i] - mx) ** 2;
  }
  return sxy / sxx;
}
