// The chapter's figure table (F1–F7), off the main thread: the Rust FigureTable, the same
// code as `cargo run --example chapter_figures`, advanced in chunks; after each chunk the
// page gets the rows filled so far, the figure under way and its progress.
import type { FigureRow } from '../../../pkg/runs/ekf_slam_runs.js';
import type { Job } from '../worker-protocol';
import { runInChunks } from './chunks';

/** Where the table stands. */
export interface FigureProgress {
  /** Work done over the estimate of all of it, in [0, 1]. */
  fraction: number;
  /** The figure under way ("F4"); absent once every figure is done. */
  current?: string;
  /** The progress of the figure under way alone, in [0, 1]. */
  figureFraction: number;
  /** Every row filled so far, in the table's order. */
  rows: FigureRow[];
  rowsPassed: number;
  rowsTotal: number;
  quick: boolean;
  /** Seconds of this worker's time each finished figure took, by figure ("F1": 0.08). A
   * chunk can finish several quick figures: the first is given the chunk, the others 0. */
  figureSeconds: Record<string, number>;
}

export interface FiguresJob {
  module: 'runs';
  request: { quick: boolean };
  progress: FigureProgress;
  done: FigureProgress;
}

export const figuresJob: Job<FiguresJob> = (ekf, req, progress) => {
  const table = new ekf.FigureTable({ quick: req.quick });
  try {
    const figureSeconds: Record<string, number> = {};
    let since = performance.now();
    const timeFigures = () => {
      const t = performance.now();
      for (const f of table.figuresDone()) {
        if (f in figureSeconds) continue;
        figureSeconds[f] = (t - since) / 1000;
        since = t;
      }
    };
    const now = (fraction: number): FigureProgress => ({
      fraction,
      current: table.currentFigure,
      figureFraction: table.figureProgress,
      rows: table.rows(),
      rowsPassed: table.rowsPassed,
      rowsTotal: table.rowsTotal,
      quick: table.isQuick,
      figureSeconds: { ...figureSeconds },
    });
    runInChunks(
      table,
      (f) => {
        timeFigures();
        progress(now(f));
      },
      100,
    );
    return now(1);
  } finally {
    table.free();
  }
};
