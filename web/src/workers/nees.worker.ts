// The w14.2 Monte Carlo, off the main thread: builds the Rust NeesLab (one per requested
// linearization, in turn) and advances it in chunks, posting the progress fraction after
// each, so the page stays responsive and shows a live progress bar. A new request simply
// replaces the worker (the page terminates the old one), so there is no cancellation
// protocol to get wrong.
import { initWasm } from '../wasm';
import { neesRuns, type NeesRequest } from '../labs';

self.onmessage = async (ev: MessageEvent<NeesRequest>) => {
  const req = ev.data;
  try {
    const ekf = await initWasm();
    const t0 = performance.now();
    const results = neesRuns(ekf, req, (fraction) => self.postMessage({ type: 'progress', id: req.id, fraction }));
    self.postMessage({ type: 'done', id: req.id, ms: performance.now() - t0, results });
  } catch (e) {
    self.postMessage({ type: 'error', id: req.id, message: e instanceof Error ? e.message : String(e) });
  }
};
