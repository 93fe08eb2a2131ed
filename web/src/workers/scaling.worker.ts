// The w14.3 measurement, off the main thread: for N = 10, 14, 20, … (factors of about √2)
// build a realistic filter with N landmarks in Rust and time one observation update with
// this browser's clock; stop once an update takes `maxMs` or the next Σ would pass `maxMb`.
import { initWasm } from '../wasm';
import { scalingPoint } from '../labs';

export interface ScalingRequest {
  id: number;
  seed: number;
  maxMs: number;
  maxMb: number;
  maxN: number;
}

/** Bytes of Σ at N landmarks as this filter stores it: the packed lower triangle of f64. */
const packedBytes = (n: number) => {
  const d = 3 + 2 * n;
  return ((d * (d + 1)) / 2) * 8;
};

self.onmessage = async (ev: MessageEvent<ScalingRequest>) => {
  const req = ev.data;
  try {
    const ekf = await initWasm();
    let reason = '';
    for (let i = 0; ; i++) {
      const n = Math.round(10 * Math.SQRT2 ** i);
      if (n > req.maxN) {
        reason = `reached N = ${req.maxN}`;
        break;
      }
      if (packedBytes(n) > req.maxMb * 1e6) {
        reason = `Σ at N = ${n} would pass ${req.maxMb} MB`;
        break;
      }
      self.postMessage({ type: 'measuring', id: req.id, n });
      const p = scalingPoint(ekf, n, req.seed, Math.max(30, 3 * Math.min(req.maxMs, 30)));
      self.postMessage({ type: 'point', id: req.id, point: p });
      if (p.seconds * 1000 >= req.maxMs) {
        reason = `one update took ${(p.seconds * 1000).toFixed(0)} ms ≥ ${req.maxMs} ms`;
        break;
      }
    }
    self.postMessage({ type: 'done', id: req.id, reason });
  } catch (e) {
    self.postMessage({ type: 'error', id: req.id, message: e instanceof Error ? e.message : String(e) });
  }
};
