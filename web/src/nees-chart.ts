// <ekf-nees-chart>: w14.2. A Monte Carlo of M runs (40 by default) of the loop at a
// chosen length, computed by the Rust NeesLab in a Web Worker; the chart shows the mean
// pose NEES per step against its M-run 95% band, or one run against both bands.
//
// Attributes: loop-length (m, 14), runs (40), seed (1), mode ("mean" | "single"), autorun.
import uPlot from 'uplot';
import type { NeesResult } from './labs';
import { Widget, h, slider, reducedMotion } from './ui';

const MEAN = '#7b3fb3';
const SINGLE = '#e66101';

export class EkfNeesChart extends Widget {
  private worker: Worker | null = null;
  private reqId = 0;
  private result: NeesResult | null = null;
  private chart: uPlot | null = null;

  private ui = {
    length: slider('Loop length', { min: 2, max: 40, step: 2, value: 14, format: (v) => `${v} m` }),
    run: h('button', { type: 'button' }, 'Run Monte Carlo'),
    mode: h(
      'select',
      {},
      h('option', { value: 'mean' }, 'mean of all runs'),
      h('option', { value: 'single' }, 'a single run'),
    ),
    progress: h('progress', { max: 1, value: 0, 'aria-label': 'Monte Carlo progress' }),
    status: h('span', { class: 'note', 'aria-live': 'polite' }),
    chart: h('div', { class: 'chart', role: 'img', 'aria-label': 'NEES over time with acceptance band' }),
    legend: h('div', { class: 'legend' }),
    readouts: h('div', { class: 'readouts', 'aria-live': 'polite' }),
  };

  protected async start(): Promise<void> {
    const u = this.ui;
    u.length.input.value = String(this.num('loop-length', 14, 2, 40));
    u.length.input.dispatchEvent(new Event('input'));
    if (this.getAttribute('mode') === 'single') u.mode.value = 'single';
    this.root.append(
      h('h3', {}, `NEES — is the filter as sure as it claims?`),
      h(
        'div',
        { class: 'controls' },
        u.length.wrap,
        h('label', {}, 'Show', u.mode),
        u.run,
        u.progress,
        u.status,
      ),
      u.chart,
      u.legend,
      u.readouts,
      h(
        'p',
        { class: 'note' },
        `Each run draws its own true start pose from the filter's prior and its own motion and sensor noise; the filter
         assumes exactly that noise. A consistent filter's NEES is χ²(3): its mean over ${this.runs} runs should stay
         inside the narrow band.`,
      ),
    );
    u.run.addEventListener('click', () => this.run());
    u.length.input.addEventListener('change', () => this.run());
    u.mode.addEventListener('change', () => this.plot());
    new ResizeObserver(() => this.resize()).observe(this);
    this.setAttribute('data-state', 'idle');
    // A Monte Carlo is not an animation, but it is work the reader did not ask for:
    // it starts by itself only when the page asks (autorun) and motion is welcome.
    if (this.hasAttribute('autorun') && !reducedMotion()) this.run();
  }

  private get runs(): number {
    return Math.round(this.num('runs', 40, 1, 400));
  }

  protected suspend(): void {
    this.worker?.terminate();
    this.worker = null;
  }

  private run(): void {
    this.worker?.terminate();
    this.worker = new Worker(new URL('./workers/nees.worker.ts', import.meta.url), { type: 'module' });
    const id = ++this.reqId;
    const loopLength = Number(this.ui.length.input.value);
    const runs = this.runs;
    this.setAttribute('data-state', 'running');
    this.setAttribute('data-progress', '0');
    this.ui.progress.value = 0;
    this.ui.status.textContent = `running ${runs} runs…`;
    const t0 = performance.now();
    this.worker.onmessage = (ev: MessageEvent) => {
      const m = ev.data;
      if (m.id !== id) return;
      if (m.type === 'progress') {
        this.ui.progress.value = m.fraction;
        this.setAttribute('data-progress', String(m.fraction));
      } else if (m.type === 'done') {
        this.result = m as NeesResult;
        this.ui.progress.value = 1;
        this.ui.status.textContent = `${runs} runs of a ${loopLength} m loop in ${((performance.now() - t0) / 1000).toFixed(1)} s`;
        this.plot();
        this.setAttribute('data-state', 'done');
      } else if (m.type === 'error') {
        this.fail(new Error(m.message));
      }
    };
    this.worker.onerror = (e) => this.fail(new Error(e.message || 'NEES worker failed'));
    this.worker.postMessage({ id, seed: this.num('seed', 1, 0, 4294967295) >>> 0, loopLength, runs });
  }

  private plot(): void {
    const r = this.result;
    if (!r) return;
    const single = this.ui.mode.value === 'single';
    const n = r.steps.length;
    const flat = (v: number) => new Float64Array(n).fill(v);
    const [lo, hi] = r.band;
    const [slo, shi] = r.singleBand;
    const runs = this.runs;
    const series: uPlot.Series[] = [{ label: 'step' }];
    const data: uPlot.AlignedData = [r.steps];
    const bands: uPlot.Band[] = [];
    if (single) {
      series.push(
        { label: `single-run band`, stroke: 'rgba(230,97,1,0.5)', width: 1, dash: [4, 3] },
        { label: 'single hi', stroke: 'rgba(230,97,1,0.5)', width: 1, dash: [4, 3] },
      );
      data.push(flat(slo), flat(shi));
      bands.push({ series: [2, 1], fill: 'rgba(230,97,1,0.10)' });
    }
    series.push(
      { label: `${runs}-run band`, stroke: 'rgba(123,63,179,0.6)', width: 1 },
      { label: 'band hi', stroke: 'rgba(123,63,179,0.6)', width: 1 },
    );
    data.push(flat(lo), flat(hi));
    const b0 = data.length - 2;
    bands.push({ series: [b0 + 1, b0], fill: 'rgba(123,63,179,0.16)' });
    if (single) {
      series.push({ label: 'NEES, run 1', stroke: SINGLE, width: 1.5 });
      data.push(r.single);
    } else {
      series.push({ label: `mean NEES of ${runs} runs`, stroke: MEAN, width: 2 });
      data.push(r.mean);
    }
    this.chart?.destroy();
    const width = Math.max(240, this.ui.chart.clientWidth || 320);
    this.chart = new uPlot(
      {
        width,
        height: 260,
        scales: { x: { time: false }, y: { distr: 3 } },
        axes: [{ label: 'step' }, { label: 'pose NEES', size: 50 }],
        series,
        bands,
        legend: { show: false },
        cursor: { drag: { x: false, y: false } },
      },
      data,
      this.ui.chart,
    );
    this.ui.legend.replaceChildren(
      ...(single
        ? [
            swatch(SINGLE, 'line', 'NEES of run 1'),
            swatch('rgba(230,97,1,0.25)', 'box', `single-run 95% band [${slo.toFixed(2)}, ${shi.toFixed(2)}]`),
          ]
        : [swatch(MEAN, 'line', `mean NEES of ${runs} runs`)]),
      swatch('rgba(123,63,179,0.3)', 'box', `${runs}-run 95% band [${lo.toFixed(2)}, ${hi.toFixed(2)}]`),
    );
    const mean = (a: Float64Array) => a.reduce((s, v) => s + v, 0) / a.length;
    const inside = (a: Float64Array, [l, u]: [number, number]) => a.filter((v) => v >= l && v <= u).length / a.length;
    // Exercise 5 asks whether the mean leaves the band *and stays out*: its last third.
    const lastThird = r.mean.subarray(Math.floor((2 * n) / 3));
    this.setAttribute('data-mode', single ? 'single' : 'mean');
    this.setAttribute('data-steps', String(n));
    this.setAttribute('data-band', `${lo},${hi}`);
    this.setAttribute('data-mean-nees', String(mean(r.mean)));
    this.setAttribute('data-inside-fraction', String(r.insideFraction));
    const pct = (f: number) => `${(100 * f).toFixed(0)}%`;
    this.ui.readouts.replaceChildren(
      h('div', {}, `${runs}-run band `, h('b', {}, `[${lo.toFixed(2)}, ${hi.toFixed(2)}]`)),
      h('div', {}, 'single-run band ', h('b', {}, `[${slo.toFixed(2)}, ${shi.toFixed(2)}]`)),
      h('div', {}, 'mean inside its band ', h('b', {}, pct(r.insideFraction))),
      h('div', {}, 'run 1 inside the mean’s band ', h('b', {}, pct(inside(r.single, r.band)))),
      h('div', {}, 'run 1 inside its band ', h('b', {}, pct(inside(r.single, r.singleBand)))),
      h('div', {}, 'mean NEES, last third ', h('b', {}, mean(lastThird).toFixed(2))),
    );
  }

  private resize(): void {
    if (!this.chart) return;
    const width = Math.max(240, this.ui.chart.clientWidth || 320);
    if (Math.abs(this.chart.width - width) > 2) this.chart.setSize({ width, height: 260 });
  }
}

function swatch(colour: string, kind: 'line' | 'box', text: string): HTMLElement {
  const style = kind === 'line' ? `background:${colour};height:3px;width:16px` : `background:${colour}`;
  return h('span', {}, h('span', { class: 'sw', style }), text);
}

customElements.get('ekf-nees-chart') ?? customElements.define('ekf-nees-chart', EkfNeesChart);
