// The widgets' worker: one script for every job and for the pools' cells, bundled whole
// (the package's two modules' JavaScript included) and inlined into the widgets as text
// (see worker-job.ts), so it starts from a Blob URL on any origin and needs no file of
// its own. A single job is one message, answered with progress and its result; a pool
// worker gets its module in a first message and then one cell per message (pool.ts).
import { errorMessage } from '../faults';
import { GLUE } from '../glue';
import { JOB_MODULES, type Envelope, type Jobs, type Job, type PoolCell, type PoolEnvelope, type PoolInit, type Protocol, type Start } from '../worker-protocol';
import { runCell } from './cells';
import { scalingJob } from './scaling';

const JOBS: { [K in keyof Jobs]: Job<Jobs[K]> } = {
  scaling: scalingJob,
};

const scope = self as unknown as DedicatedWorkerGlobalScope;
const post = <P extends Protocol>(m: Envelope<P>) => scope.postMessage(m);

/** A pool worker's module, once instantiated. */
let poolExports: Promise<Record<string, unknown>> | null = null;

const onPool = async (m: PoolInit | PoolCell) => {
  const postPool = (e: PoolEnvelope) => scope.postMessage(e);
  try {
    if (m.kind === 'init') {
      const glue = GLUE[m.job];
      poolExports = glue.init({ module_or_path: m.module }).then(() => glue.exports as unknown as Record<string, unknown>);
      await poolExports;
      postPool({ kind: 'ready' });
      return;
    }
    if (!poolExports) throw new Error('the pool worker got a cell before its module');
    const exports = await poolExports;
    const t = performance.now();
    const partial = runCell(exports, m, (units) => postPool({ kind: 'progress', task: m.task, index: m.indices[0], units }));
    postPool({ kind: 'cell', task: m.task, indices: m.indices, partial, ms: performance.now() - t });
  } catch (e) {
    postPool({ kind: 'error', message: errorMessage(e) });
  }
};

scope.onmessage = async <K extends keyof Jobs>(ev: MessageEvent<Start<K> | PoolInit | PoolCell>) => {
  if ('kind' in ev.data) return onPool(ev.data);
  const { module, job, request } = ev.data;
  try {
    const run = JOBS[job] as Job<Jobs[K]>;
    if (!run) throw new Error(`the worker has no job "${String(job)}"`);
    const glue = GLUE[JOB_MODULES[job]];
    await glue.init({ module_or_path: module });
    const wasm = glue.exports as Parameters<typeof run>[0];
    const done = await run(wasm, request, (progress) => post<Jobs[K]>({ kind: 'progress', progress }));
    post<Jobs[K]>({ kind: 'done', done });
  } catch (e) {
    post({ kind: 'error', message: errorMessage(e) });
  }
};
