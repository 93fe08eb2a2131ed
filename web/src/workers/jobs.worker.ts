// The widgets' worker: one script for every job, bundled whole (the package's two modules'
// JavaScript included) and inlined into the widgets as text (see worker-job.ts), so it
// starts from a Blob URL on any origin and needs no file of its own.
import { errorMessage } from '../faults';
import { GLUE } from '../glue';
import { JOB_MODULES, type Envelope, type Jobs, type Job, type Protocol, type Start } from '../worker-protocol';
import { neesJob } from './nees';
import { scalingJob } from './scaling';
import { seedPoolJob } from './pool';
import { loopSweepJob } from './loop-sweep';
import { clutterSweepJob, gateSweepJob } from './sweeps';
import { figuresJob } from './figures';

const JOBS: { [K in keyof Jobs]: Job<Jobs[K]> } = {
  nees: neesJob,
  scaling: scalingJob,
  seedPool: seedPoolJob,
  loopSweep: loopSweepJob,
  gateSweep: gateSweepJob,
  clutterSweep: clutterSweepJob,
  figures: figuresJob,
};

const scope = self as unknown as DedicatedWorkerGlobalScope;
const post = <P extends Protocol>(m: Envelope<P>) => scope.postMessage(m);

scope.onmessage = async <K extends keyof Jobs>(ev: MessageEvent<Start<K>>) => {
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
