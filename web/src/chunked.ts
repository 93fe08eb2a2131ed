// Long main-thread work cut into slices, one per animation frame, so the page keeps
// drawing while it runs (a replay to the end of a recorded run, a lab replayed to its
// current step after a setting changed): no slice runs longer than its budget plus one
// step of the work.
import type { PageBound } from './ui';

/** Milliseconds of work per slice: with the frame's own drawing, well under the 50 ms a
 * reader notices as a stall. */
export const SLICE_MS = 8;

/** One job at a time: `run` replaces the job running. */
export class Chunked implements PageBound {
  private raf = 0;
  private job: { slice: (deadline: number) => boolean; done: () => void } | null = null;

  constructor(private readonly onBusy: (busy: boolean) => void = () => {}) {}

  /** Whether a job is running. */
  get busy(): boolean {
    return this.job !== null;
  }

  /**
   * Runs `slice(deadline)` until it returns true (done), then `done()`. A slice works
   * until `performance.now()` passes `deadline`. The first slice runs at once (so short
   * work finishes before `run` returns), the others one per animation frame, and `done`
   * after a slice that was not the first in a frame of its own. An
   * exception in a slice ends the job and propagates to whoever ran that slice: the
   * caller of `run` for the first, `onError` for the others.
   */
  run(slice: (deadline: number) => boolean, done: () => void, onError: (e: unknown) => void): void {
    this.cancel();
    const job = { slice, done };
    this.job = job;
    const step = (first: boolean) => {
      if (this.job !== job) return;
      let finished: boolean;
      try {
        finished = slice(performance.now() + SLICE_MS);
      } catch (e) {
        this.finish();
        if (first) throw e;
        onError(e);
        return;
      }
      if (finished && first) {
        this.finish();
        done();
      } else if (finished) {
        // This frame has had its slice: `done` (which draws the result) gets a frame of
        // its own, so a slice and the drawing never add up to one long frame.
        this.raf = requestAnimationFrame(() => {
          this.raf = 0;
          if (this.job !== job) return;
          this.finish();
          done();
        });
      } else {
        if (first) this.onBusy(true);
        this.raf = requestAnimationFrame(() => ((this.raf = 0), step(false)));
      }
    };
    step(true);
  }

  private finish(): void {
    const wasBusy = this.raf !== 0 || this.job !== null;
    this.job = null;
    if (this.raf) cancelAnimationFrame(this.raf);
    this.raf = 0;
    if (wasBusy) this.onBusy(false);
  }

  /** Drops the running job (its `done` is never called). */
  cancel(): void {
    if (this.job) this.finish();
  }

  connect(): void {}

  /** The host left the page: the job is dropped. */
  disconnect(): void {
    this.cancel();
  }
}
