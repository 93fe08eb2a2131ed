// Cells of a long run, in a pool worker: the package's share class of the run built over
// those cells (`new Share(config, { cells: indices }, ...rest)`), advanced to its
// end in chunks of about 40 ms with the work units done posted after each, and its
// partial result handed back as the package gave it, for the page's merge.
import type { PoolCell } from '../worker-protocol';
import { runInChunks } from './chunks';

/** What every package share class offers. */
interface ShareLike {
  advance(budget: number): number;
  readonly isDone: boolean;
  readonly unitsDone: number;
  result(): unknown;
  free(): void;
}

type ShareClass = new (config: unknown, share: { cells: number[] }, ...rest: unknown[]) => ShareLike;

/** Runs the cells of `c` with the module's exports; `progress(units)` gets the work units
 * done, 0 first. Returns their partial result. */
export function runCell(exports: Record<string, unknown>, c: PoolCell, progress: (units: number) => void): unknown {
  const Share = exports[c.share] as ShareClass | undefined;
  if (typeof Share !== 'function') throw new Error(`the package has no share class ${c.share}`);
  const [config, ...rest] = c.args;
  const share = new Share(config, { cells: c.indices }, ...rest);
  try {
    progress(0);
    runInChunks(share, () => progress(share.unitsDone));
    return share.result();
  } finally {
    share.free();
  }
}
