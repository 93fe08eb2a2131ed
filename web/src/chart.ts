// Small helpers for the widgets' uPlot charts: tick positions a reader can name (1-2-5
// on log axes, round steps on linear ones, a band's own edges labelled), the axis
// options every chart shares (a title with its unit, a font no larger than the widget's
// own), and the chart's heading. Geometry and formatting only: every value drawn comes
// from the Rust code.
import type uPlot from 'uplot';
import type { Theme } from './theme';

/** The axis font of every chart, and its titles' (no larger than the widget's 14 px text). */
export const AXIS_FONT = '11px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';
export const AXIS_TITLE_FONT = '600 12px system-ui, -apple-system, "Segoe UI", Roboto, sans-serif';


/** The 1-2-5 values of the decades spanning [lo, hi] (lo > 0), inside [lo, hi]. */
export function logTicks(lo: number, hi: number, mantissas: readonly number[] = [1, 2, 5]): number[] {
  const out: number[] = [];
  for (let e = Math.floor(Math.log10(lo)); e <= Math.ceil(Math.log10(hi)); e++) {
    for (const m of mantissas) {
      // Rounded so 3 × 10⁻¹ prints as 0.3, not 0.30000000000000004.
      const v = Number((m * 10 ** e).toPrecision(6));
      if (v >= lo * (1 - 1e-9) && v <= hi * (1 + 1e-9)) out.push(v);
    }
  }
  return out;
}

/** The smallest 1-2-5 value ≥ v (`up`) or the largest ≤ v, for v > 0: a log axis's end. */
export function snap125(v: number, up: boolean): number {
  const e = Math.floor(Math.log10(v));
  const steps = [1, 2, 5, 10].map((m) => m * 10 ** e);
  if (up) return Number(steps.find((s) => s >= v * (1 - 1e-9))!.toPrecision(6));
  return Number([...steps].reverse().find((s) => s <= v * (1 + 1e-9))!.toPrecision(6));
}

/** Round ticks over [lo, hi]: a step of 1, 2 or 5 × 10ᵏ giving about `count` of them. */
export function linearTicks(lo: number, hi: number, count = 5): number[] {
  if (!(hi > lo)) return [lo];
  const raw = (hi - lo) / Math.max(1, count);
  const e = Math.floor(Math.log10(raw));
  const step = [1, 2, 5, 10].map((m) => m * 10 ** e).find((s) => s >= raw)!;
  const out: number[] = [];
  for (let v = Math.ceil(lo / step - 1e-9) * step; v <= hi + step * 1e-9; v += step) out.push(Number(v.toPrecision(12)));
  return out;
}

/** `ticks` without those closer than `minRatio` (on a log axis) to one of `keep`, then
 * with `keep` added: a band's edges labelled without a round tick crowding them. */
export function withLogMarks(ticks: number[], keep: number[], minRatio = 1.25): number[] {
  const far = ticks.filter((t) => keep.every((k) => Math.max(t / k, k / t) >= minRatio));
  return [...far, ...keep].sort((a, b) => a - b);
}

/**
 * Labels for a band's edges on a y-axis, pushed apart where they would overlap (a narrow
 * band on a log axis): the axis keeps its ticks at `marks` but leaves their labels to
 * `draw`, a uPlot draw hook that writes them in the axis's gutter, right-aligned where
 * uPlot's own labels end (its default tick size and gap). `label` for the axis's values
 * hides the marks' own.
 */
export function edgeLabels(theme: Theme, marks: readonly number[], fmt: (v: number) => string = tickLabel): { label: (v: number) => string; draw: (u: uPlot) => void } {
  return {
    label: (v) => (marks.includes(v) ? '' : fmt(v)),
    draw: (u) => {
      const pr = devicePixelRatio || 1;
      const ctx = u.ctx;
      const top = [...marks].sort((a, b) => b - a);
      const ys = top.map((m) => u.valToPos(m, 'y', true));
      const gap = 12 * pr;
      for (let i = 0; i + 1 < ys.length; i++) {
        if (ys[i + 1] - ys[i] < gap) {
          const mid = (ys[i] + ys[i + 1]) / 2;
          ys[i] = mid - gap / 2;
          ys[i + 1] = mid + gap / 2;
        }
      }
      ctx.save();
      ctx.font = AXIS_FONT.replace(/^(\d+)px/, (_, n: string) => `${Number(n) * pr}px`);
      ctx.fillStyle = theme.c('fg');
      ctx.textAlign = 'right';
      ctx.textBaseline = 'middle';
      const x = u.bbox.left - 15 * pr;
      top.forEach((m, i) => ctx.fillText(fmt(m), x, ys[i]));
      ctx.restore();
    },
  };
}

/** A tick label: as few digits as the value needs (3 significant at most), with thin
 * grouping for thousands. */
export function tickLabel(v: number): string {
  if (v === 0) return '0';
  const a = Math.abs(v);
  if (a >= 1000) return Math.round(v).toLocaleString('en');
  return String(Number(v.toPrecision(3)));
}

/** An axis with a title (with its unit), the shared fonts, the theme's colours for its
 * labels, ticks and grid, and — when given — its own tick positions and labels. */
export function axis(
  theme: Theme,
  label: string,
  opts: { splits?: (min: number, max: number) => number[]; values?: (v: number) => string; size?: number; side?: 1 | 3 } = {},
): uPlot.Axis {
  const a: uPlot.Axis = {
    label,
    font: AXIS_FONT,
    labelFont: AXIS_TITLE_FONT,
    labelSize: 18,
    labelGap: 0,
    size: 30,
    stroke: theme.c('fg'),
    grid: { stroke: theme.c('rule'), width: 1 },
    ticks: { stroke: theme.c('rule'), width: 1 },
  };
  if (opts.size) a.size = opts.size;
  if (opts.side) a.side = opts.side;
  if (opts.splits) {
    const splits = opts.splits;
    a.splits = (_u, _i, min, max) => splits(min, max);
    // Every tick given is labelled (uPlot's log axes otherwise label only the decades).
    a.filter = (_u, vals) => vals;
  }
  const fmt = opts.values ?? tickLabel;
  a.values = (_u, vals) => vals.map((v) => (v === null || v === undefined ? '' : fmt(v)));
  return a;
}

/** CSS for the charts' headings and the chart hover line. */
export const chartCss = `
.chart-title { margin: 10px 0 2px; font-size: 13px; }
.hover { min-height: 1.4em; font-size: 12px; color: var(--_fg); font-variant-numeric: tabular-nums; }
`;
