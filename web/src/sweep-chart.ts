// A chart of a sweep over seeds: one or two y-axes, each curve the mean over the seeds
// with the quartiles shaded around it, vertical markers at the values worth naming (a χ²
// quantile, the rate at which something changes), a legend under it, and a readout of
// the point under the pointer. Everything drawn is a number the caller got from the
// package; the chart only places it.
import uPlot from 'uplot';
import { h, chartWidth } from './ui';
import { css, type ColourName, type Theme } from './theme';

export interface Curve {
  label: string;
  /** The line's colour; its quartile band is the same colour, faint. */
  colour: ColourName;
  axis: 'left' | 'right';
  /** A dashed line (another mode of the same quantity). */
  dashed?: boolean;
  /** The mean at each x (null: not computed yet). */
  y: (number | null)[];
  /** The first and third quartiles at each x, shaded. */
  band?: { lo: (number | null)[]; hi: (number | null)[] };
}

export interface Marker {
  x: number;
  /** Written beside the line, at the top of the plot. */
  label: string;
}

export interface ChartSpec {
  /** What the chart shows, for a screen reader. */
  aria: string;
  x: number[];
  /** The x axis's title, with its unit. */
  xTitle: string;
  leftTitle: string;
  rightTitle?: string;
  curves: Curve[];
  markers?: Marker[];
  /** The legend's entry for the shaded bands ("shaded: quartiles over 40 seeds"). */
  bandNote?: string;
  /** The readout for data index `i` (the point under the pointer). */
  readout(i: number): string;
  /** The readout while the pointer is elsewhere. */
  idle: string;
}

const HEIGHT = 250;

/** A legend key: a short line, solid or dashed, or a faint box (a band). */
function key(colour: string, kind: 'line' | 'dashed' | 'box', text: string): HTMLElement {
  const style =
    kind === 'box'
      ? `background:${colour}`
      : kind === 'dashed'
        ? `width:18px;height:0;border-top:2px dashed ${colour};border-radius:0;vertical-align:3px`
        : `width:18px;height:3px;background:${colour};vertical-align:2px`;
  return h('span', {}, h('span', { class: 'sw', style }), text);
}

/** The axis range from 0 to a little above the largest value. */
const fromZero = (_u: uPlot, _min: number, max: number): uPlot.Range.MinMax => [0, max > 0 ? max * 1.08 : 1];

export class SweepChart {
  /** The chart, its legend and its readout, in that order. */
  readonly el: HTMLElement;
  private readonly plot: HTMLElement;
  private readonly legend = h('div', { class: 'legend' });
  private readonly readout = h('p', { class: 'readout note' });
  private chart: uPlot | null = null;
  /** What was drawn last, to draw again in another theme. */
  private last: ChartSpec | null = null;
  private height = HEIGHT;

  /** `empty` names the chart before it has anything to show. */
  constructor(private readonly empty: string) {
    this.plot = h('div', { class: 'chart', role: 'img', 'aria-label': empty });
    this.el = h('div', { class: 'sweep-chart' }, this.plot, this.legend, this.readout);
  }

  /** Draws `spec` in `theme`'s colours, `height` px high, replacing what was drawn. */
  draw(spec: ChartSpec, theme: Theme, height = HEIGHT): void {
    this.last = spec;
    this.height = height;
    this.plot.setAttribute('aria-label', spec.aria);
    const series: uPlot.Series[] = [{ label: spec.xTitle }];
    const data: (number | null)[][] = [spec.x];
    const bands: uPlot.Band[] = [];
    const scale = (c: Curve) => (c.axis === 'left' ? 'left' : 'right');
    for (const c of spec.curves) {
      if (c.band) {
        const lo = series.length;
        const faint = { scale: scale(c), stroke: theme.c(c.colour, 0), width: 0, points: { show: false } };
        series.push({ ...faint, label: `${c.label} q1` }, { ...faint, label: `${c.label} q3` });
        data.push(c.band.lo, c.band.hi);
        bands.push({ series: [lo + 1, lo], fill: theme.c(c.colour, c.dashed ? 0.08 : 0.14) });
      }
      series.push({
        label: c.label,
        scale: scale(c),
        stroke: theme.c(c.colour),
        width: 2,
        dash: c.dashed ? [6, 4] : undefined,
        points: { show: true, size: 5, fill: c.dashed ? theme.c('surface') : theme.c(c.colour) },
      });
      data.push(c.y);
    }
    const font = '11px system-ui, sans-serif';
    const labelFont = '12px system-ui, sans-serif';
    const ink = { stroke: theme.c('fg'), grid: { stroke: theme.c('rule'), width: 1 }, ticks: { stroke: theme.c('rule'), width: 1 } };
    const axes: uPlot.Axis[] = [
      { label: spec.xTitle, labelSize: 18, labelFont, font, size: 30, ...ink },
      { scale: 'left', label: spec.leftTitle, labelSize: 18, labelFont, font, size: 44, side: 3, ...ink },
    ];
    const scales: uPlot.Scales = { x: { time: false }, left: { range: fromZero } };
    if (spec.rightTitle) {
      axes.push({ scale: 'right', label: spec.rightTitle, labelSize: 18, labelFont, font, size: 44, side: 1, ...ink, grid: { show: false } });
      scales.right = { range: fromZero };
    }
    const markers = spec.markers ?? [];
    const readout = (i: number | null | undefined) => (this.readout.textContent = i == null ? spec.idle : spec.readout(i));
    this.chart?.destroy();
    this.chart = new uPlot(
      {
        width: chartWidth(this.plot),
        height,
        scales,
        axes,
        series,
        bands,
        legend: { show: false },
        cursor: { drag: { x: false, y: false }, points: { size: 7 } },
        hooks: {
          draw: [(u) => drawMarkers(u, markers, theme)],
          setCursor: [(u) => readout(u.cursor.idx)],
        },
      },
      data as uPlot.AlignedData,
      this.plot,
    );
    readout(null);
    const keys = spec.curves.map((c) => key(css(c.colour), c.dashed ? 'dashed' : 'line', c.label));
    if (spec.bandNote && spec.curves.some((c) => c.band)) keys.push(key(css('line', 0.25), 'box', spec.bandNote));
    this.legend.replaceChildren(...keys);
  }

  /** Follows the container's width. */
  resize(): void {
    const width = chartWidth(this.plot);
    if (this.chart && Math.abs(this.chart.width - width) > 2) this.chart.setSize({ width, height: this.height });
  }

  /** Draws what was drawn again, in `theme`'s colours. */
  retheme(theme: Theme): void {
    if (this.last) this.draw(this.last, theme, this.height);
  }

  /** Removes the drawing (a new sweep is starting). */
  clear(): void {
    this.chart?.destroy();
    this.chart = null;
    this.last = null;
    this.plot.setAttribute('aria-label', this.empty);
    this.legend.replaceChildren();
    this.readout.textContent = '';
  }
}

/** Dashed vertical lines at the markers, each labelled at the top of the plot; labels of
 * markers close together go on rows of their own, and a label near the right edge is
 * written to the left of its line, so none is clipped. */
function drawMarkers(u: uPlot, markers: Marker[], theme: Theme): void {
  if (!markers.length) return;
  const ctx = u.ctx;
  const r = uPlot.pxRatio;
  const { left, top, width, height } = u.bbox;
  ctx.save();
  ctx.font = `${11 * r}px system-ui, sans-serif`;
  ctx.textBaseline = 'top';
  let lastEnd = -Infinity;
  let row = 0;
  for (const m of [...markers].sort((a, b) => a.x - b.x)) {
    const x = Math.round(u.valToPos(m.x, 'x', true));
    if (x < left || x > left + width) continue;
    ctx.strokeStyle = theme.c('line', 0.8);
    ctx.lineWidth = r;
    ctx.setLineDash([3 * r, 3 * r]);
    ctx.beginPath();
    ctx.moveTo(x, top);
    ctx.lineTo(x, top + height);
    ctx.stroke();
    const w = ctx.measureText(m.label).width;
    const pad = 3 * r;
    const toLeft = x + pad + w > left + width;
    const start = toLeft ? x - pad - w : x + pad;
    row = start < lastEnd + pad ? row + 1 : 0;
    lastEnd = start + w;
    const y = top + pad + row * 13 * r;
    ctx.fillStyle = theme.c('surface', 0.85);
    ctx.fillRect(start - r, y - r, w + 2 * r, 12 * r);
    ctx.fillStyle = theme.c('fg');
    ctx.textAlign = 'left';
    ctx.fillText(m.label, start, y);
  }
  ctx.restore();
}
