// One job at a time in a Web Worker, typed on both sides by one protocol
// (worker-protocol.ts). The worker's script is bundled into the widgets as text (loaded
// with the first job) and started from a Blob URL, and it gets the page's compiled wasm
// module in its first message, so the worker itself loads nothing over the network: the same code works from a bundler's
// output, from a CDN on another origin, and from `web/dist/`. An exception in the job, a
// worker that dies or fails to start and a message that cannot be cloned all reach the
// page as one `FaultError` whose words the widget chose; a finished, failed, stopped or
// replaced job terminates its worker, so a stale job can never report.
import { FaultError, errorMessage } from './faults';
import { wasmModule } from './wasm';
import { JOB_MODULES, type Envelope, type Jobs, type Start } from './worker-protocol';

/** The page's handlers of one job; exactly one of `done` and `error` is called, last. */
export interface JobHandlers<P extends Jobs[keyof Jobs]> {
  progress(m: P['progress']): void;
  done(result: P['done']): void;
  error(e: FaultError): void;
}

let scriptUrl: Promise<string> | null = null;

/** The last time the page's Content-Security-Policy refused a worker from a Blob URL (the
 * widgets' workers start from one): such a worker dies as it starts, and the reader is
 * told why rather than to try again. */
let refusedAt = -Infinity;
let listening = false;
/** Starts listening for the page's refusals of Blob-URL workers (once per page). */
export function listenForRefusals(): void {
  if (listening || typeof document === 'undefined') return;
  listening = true;
  document.addEventListener('securitypolicyviolation', (e) => {
    if (e.blockedURI.startsWith('blob') && /^(worker-src|script-src|child-src|default-src)/.test(e.effectiveDirective)) refusedAt = performance.now();
  });
}

/** Whether the page's Content-Security-Policy refused a Blob-URL worker since `t`
 * (`performance.now()`). */
export function refusedSince(t: number): boolean {
  return refusedAt >= t;
}

/** The Blob URL of the worker's script: loaded with the first job, then kept, and every
 * worker of the page starts from it. */
export function workerScript(): Promise<string> {
  scriptUrl ??= import('./worker-source').then((m) => URL.createObjectURL(new Blob([m.default], { type: 'text/javascript' })));
  // A failed load is tried again with the next job.
  scriptUrl.catch(() => (scriptUrl = null));
  return scriptUrl;
}

/** How a widget names its job to the reader, and what the reader can do when it fails. */
export interface JobWords {
  /** "The Monte Carlo". */
  name: string;
  /** "Press Run Monte Carlo to try again." */
  retry: string;
}

/** The page side: runs jobs `K`, each on a fresh worker. */
export class WorkerJob<K extends keyof Jobs> {
  private worker: Worker | null = null;
  /** The job started last; a job that is no longer it never reports. */
  private current: object | null = null;

  constructor(
    private readonly job: K,
    private readonly words: JobWords,
  ) {}

  /** Whether a job is running. */
  get running(): boolean {
    return this.current !== null;
  }

  /** Starts a job, ending the one still running (whose handlers are never called again). */
  start(request: Jobs[K]['request'], on: JobHandlers<Jobs[K]>): void {
    this.stop();
    const token = {};
    this.current = token;
    listenForRefusals();
    const started = performance.now();
    const fail = (what: string, detail: string) => {
      if (this.current !== token) return;
      this.stop();
      if (refusedSince(started))
        on.error(
          new FaultError({
            kind: 'worker',
            what: `${this.words.name} cannot run: this page’s Content-Security-Policy does not allow its background worker.`,
            todo: 'Tell the page’s author to allow `worker-src blob:` in the page’s Content-Security-Policy.',
            detail: `${detail} (Content-Security-Policy: a worker from a blob: URL was refused)`,
          }),
        );
      else on.error(new FaultError({ kind: 'worker', what, todo: this.words.retry, detail }));
    };
    wasmModule(JOB_MODULES[this.job]).then(
      async (module) => {
        if (this.current !== token) return;
        let worker: Worker;
        try {
          const url = await workerScript();
          if (this.current !== token) return;
          worker = new Worker(url, { type: 'module', name: String(this.job) });
        } catch (e) {
          fail(`${this.words.name} could not start its background worker.`, errorMessage(e));
          return;
        }
        this.worker = worker;
        worker.onmessage = (ev: MessageEvent<Envelope<Jobs[K]>>) => {
          if (this.current !== token) return;
          const m = ev.data;
          if (m.kind === 'progress') on.progress(m.progress);
          else if (m.kind === 'done') {
            this.stop();
            on.done(m.done);
          } else fail(`${this.words.name} stopped on an error.`, m.message);
        };
        worker.onerror = (ev: ErrorEvent) => {
          ev.preventDefault();
          fail(`${this.words.name} stopped: its background worker failed.`, ev.message || 'the worker died');
        };
        worker.onmessageerror = () =>
          fail(`${this.words.name} stopped: its background worker sent a message that could not be read.`, 'messageerror');
        const start: Start<K> = { module, job: this.job, request };
        worker.postMessage(start);
      },
      (e: unknown) => {
        if (this.current !== token) return;
        this.current = null;
        // The wasm module did not load: that fault, as it is.
        on.error(e instanceof FaultError ? e : new FaultError({ kind: 'wasm', what: 'The filter could not be loaded.', todo: 'Reload the page.', detail: String(e) }));
      },
    );
  }

  /** Ends the running job, if any, and terminates its worker. */
  stop(): void {
    this.worker?.terminate();
    this.worker = null;
    this.current = null;
  }
}
