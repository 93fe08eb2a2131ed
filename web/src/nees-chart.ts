// <ekf-nees-chart>: w14.2. A Monte Carlo of M runs (40 by default) of the loop at a
// chosen length, computed by the Rust NeesLab in a Web Worker; the chart shows the mean
// pose NEES per step against its M-run 95% band, or one run against both bands, on a
// y-range that stays put across loop lengths. The lab's own summary says whether the
// mean leaves the band and stays out (one rule, stated in the widget), where it was last
// inside, and how many runs a band of half the width needs. With "compare
// linearizations" ticked (the chapter's first exit) the same M runs are driven by the
// standard, first-estimates and right-invariant filters, and their three mean curves
// share the chart and the band. "Sweep loop lengths" runs the package's LoopLengthSweep
// (batches of M runs at every length) and plots the last-third mean against loop length
// with its spread, so exercise 5's shortest leaving length is read off a curve.
//
// Attributes: NEES_CHART in attributes.ts.
import uPlot from 'uplot';
import type { LoopLengthSweepResult } from '../../pkg/runs/ekf_slam_runs.js';
import { NEES_CHART, definitionOf, rangeOf, type AttributeValue } from './attributes';
import { LINEARIZATIONS, neesResult, type Linearization, type NeesResult } from './labs';
import { h, slider, checkbox, choice, swatch, chartWidth, fitChart, reducedMotion, named } from './ui';
import { axis, chartCss, edgeLabels, linearTicks, logTicks, withLogMarks } from './chart';
import { initWasm, type Ekf } from './wasm';
import { Widget, defineElement } from './widget';
import type { NeesChartRuns, NeesChartSettings } from './api-types';
import { CellPool, onWorkers, redrawClock } from './pool';
import { css, sizeCss, type ColourName } from './theme';

const MEAN: ColourName = 'est';
const SINGLE: ColourName = 'corr';
// The band of half the width: a colour of its own, apart from every filter's curve.
const HALF: ColourName = 'half';

/** How each filter is named and drawn; the standard filter keeps the single chart's colour. */
const VARIANT: Record<Linearization, { name: string; short: string; colour: ColourName; attr: string }> = {
  standard: { name: 'standard EKF', short: 'standard', colour: MEAN, attr: 'standard' },
  firstEstimates: { name: 'first estimates (FEJ)', short: 'FEJ', colour: 'cand', attr: 'first-estimates' },
  rightInvariant: { name: 'right-invariant EKF', short: 'invariant', colour: 'anti', attr: 'right-invariant' },
};

/** The chart's y-range per view, the same at every loop length so two lengths compare at
 * a glance (log axis; a curve beyond it is cut at the edge). The mean's covers the
 * 40-run mean up to the slider's longest loop; one run's spreads wider. */
const Y_RANGE = { mean: [1, 300], single: [0.05, 2000] } as const;

/** Batches a sweep may run: a quick look, and the package's own default (read from it). */
const QUICK_BATCHES = [3, 5];

const pct = (f: number) => `${(100 * f).toFixed(0)}%`;

/** The widget's default M: with other runs chosen, its band is drawn beside theirs. */
const DEFAULT_RUNS = definitionOf(NEES_CHART, 'runs')!.default as number;
const REFERENCE: ColourName = 'line-soft';

export class EkfNeesChart extends Widget<NeesChartRuns> {
  static spec = NEES_CHART;

  private ekf: Ekf | null = null;
  private readonly job = new CellPool({ name: 'The Monte Carlo', retry: 'Press Run Monte Carlo to try again.' });
  private readonly sweepJob = new CellPool({ name: 'The loop-length sweep', retry: 'Press Sweep loop lengths to try again.' });
  /** One result per filter run; the first is the standard filter's. */
  private results: NeesResult[] = [];
  /** M, loop length and seed of the results drawn. */
  private shown = { runs: 0, loopLength: 0, seed: 0 };
  /** The data-* readouts of the last plot, removed before the next one writes its own. */
  private readoutAttrs: string[] = [];
  private chart: uPlot | null = null;
  private sweep: LoopLengthSweepResult | null = null;
  private sweepCharts: [uPlot | null, uPlot | null] = [null, null];

  private ui = {
    length: slider('Loop length', { ...rangeOf(NEES_CHART, 'straight-length-m'), step: 1, value: 14, format: (v) => `${v} m` }),
    runs: h('input', { type: 'number', ...rangeOf(NEES_CHART, 'runs'), step: 1, 'aria-label': 'Runs M' }),
    seed: h('input', { type: 'number', ...rangeOf(NEES_CHART, 'seed'), step: 1, 'aria-label': 'Seed' }),
    run: h('button', { type: 'button' }, 'Run Monte Carlo'),
    compare: checkbox('Compare linearizations', false),
    mode: choice(['mean', 'mean of all runs'], ['single', 'a single run']),
    progress: h('progress', { max: 1, value: 0, 'aria-label': 'Monte Carlo progress' }),
    status: this.status(h('span', { class: 'note' })),
    chart: h('div', { class: 'chart', role: 'img', 'aria-label': 'NEES over time with acceptance band' }),
    hover: h('div', { class: 'hover', 'aria-hidden': 'true' }),
    legend: h('div', { class: 'legend' }),
    rule: h('div', { class: 'rule' }),
    readouts: h('div', { class: 'readouts' }),
    halve: h('button', { type: 'button', hidden: true }),
    note: h('p', { class: 'note' }),
    variants: h('div', { class: 'scroll variants' }),
    sweepRun: h('button', { type: 'button' }, 'Sweep loop lengths'),
    sweepBatches: named(choice(...QUICK_BATCHES.map((b): [string, string] => [String(b), String(b)])), 'Batches'),
    sweepProgress: h('progress', { max: 1, value: 0, 'aria-label': 'sweep progress' }),
    sweepStatus: this.status(h('span', { class: 'note' })),
    sweepChart: h('div', { class: 'sweep-plot', role: 'img', 'aria-label': 'last-third mean NEES against loop length, with the spread over batches and the band' }),
    sweepLegend: h('div', { class: 'legend' }),
    outChart: h('div', { class: 'sweep-plot', role: 'img', 'aria-label': 'share of batches whose mean leaves the band and stays out, against loop length' }),
    outLegend: h('div', { class: 'legend' }),
    sweepReadouts: h('div', { class: 'readouts sweep-readouts' }),
  };

  protected css(): string {
    return `${chartCss}
      ${sizeCss('chart')}
      .variants table { max-width: 560px; margin: 4px 0 8px; }
      .variants th:first-child, .variants td:first-child { text-align: left; white-space: nowrap; }
      .rule { font-size: 13px; margin: 6px 0; padding: 4px 8px; border-left: 3px solid ${css(MEAN)}; background: var(--_tint); }
      .rule:empty { display: none; }
      .sweep { margin-top: 14px; border-top: 1px solid var(--_rule); padding-top: 4px; }
      .sweep-readouts div { white-space: normal; }
      .readouts button { min-height: 26px; padding: 1px 8px; margin-left: 6px; }`;
  }

  protected async start(): Promise<void> {
    const u = this.ui;
    this.readSettings();
    this.box.append(
      this.heading('NEES — is the filter as sure as it claims?'),
      h(
        'div',
        { class: 'controls' },
        u.length.wrap,
        h('label', {}, 'Runs M', u.runs),
        h('label', {}, 'Seed', u.seed),
        h('label', {}, 'Show', u.mode),
        u.compare.wrap,
        u.run,
        u.progress,
        u.status,
      ),
      this.stage(u.chart),
      u.hover,
      u.legend,
      u.rule,
      u.readouts,
      u.variants,
      u.note,
      h(
        'div',
        { class: 'sweep' },
        this.heading('Sweep loop lengths: where does the mean leave the band and stay out?', 'chart-title'),
        h('div', { class: 'controls' }, u.sweepRun, h('label', {}, 'Batches', u.sweepBatches), u.sweepProgress, u.sweepStatus),
        u.sweepChart,
        u.sweepLegend,
        u.outChart,
        u.outLegend,
        u.sweepReadouts,
        h(
          'div',
          { class: 'note' },
          'Each batch is one Monte Carlo of M runs, as above, at every loop length; batch b starts from seed s + b, so batch 0 is the chart’s own. ' +
            'Each batch’s mean is read by the rule above. The standard EKF only.',
        ),
      ),
    );
    this.describe();
    // The workers instantiate the page's compiled module: a module that does not load
    // shows here, before anything is asked of the widget.
    const ekf = await initWasm();
    this.ekf = ekf;
    // The package's default batches (its runs module is fetched only when a sweep runs).
    const b = ekf.runDefaults().loopLengthSweep.batches;
    if (!QUICK_BATCHES.includes(b)) u.sweepBatches.append(h('option', { value: b }, `${b} (the figure table’s)`));
    u.sweepBatches.value = String(b);
    u.run.addEventListener('click', () => this.run());
    u.length.input.addEventListener('change', () => {
      this.setData({ 'straight-length-m': this.lengthValue });
      this.run();
    });
    for (const field of [u.runs, u.seed]) field.addEventListener('change', () => this.fieldChanged(field));
    u.compare.input.addEventListener('change', () => this.run());
    u.mode.addEventListener('change', () => this.plot());
    u.halve.addEventListener('click', () => {
      u.runs.value = u.halve.dataset.runs ?? u.runs.value;
      this.fieldChanged(u.runs);
    });
    u.sweepRun.addEventListener('click', () => this.runSweep());
    this.onResize(() => {
      fitChart(this.chart, u.chart, this.chartHeight(280));
      fitChart(this.sweepCharts[0], u.sweepChart, this.chartHeight(240));
      fitChart(this.sweepCharts[1], u.outChart, this.chartHeight(170));
    });
    this.setData({ 'straight-length-m': this.lengthValue });
    // A Monte Carlo is not an animation, but it is work the reader did not ask for:
    // it starts by itself only when the page asks (autorun) and motion is welcome.
    this.startAutorun();
  }

  private startAutorun(): void {
    if (!this.flag('autorun')) return;
    // Under reduced motion the page's autorun waits for the reader, who is told so.
    if (reducedMotion()) this.ui.status.textContent = 'Not started by itself: your system asks for reduced motion. Press Run Monte Carlo.';
    else this.run();
  }

  /** The settings into their controls. */
  private readSettings(): void {
    const u = this.ui;
    u.length.input.value = String(this.num('straight-length-m'));
    u.length.input.dispatchEvent(new Event('input'));
    u.runs.value = String(this.num('runs'));
    u.seed.value = String(this.num('seed'));
    u.mode.value = this.text('mode');
    u.compare.input.checked = this.flag('compare');
  }

  /** A runs or seed field the reader changed: a value the attribute would refuse goes
   * back to the one before; a valid one reruns, as the slider does. */
  private fieldChanged(field: HTMLInputElement): void {
    const name = field === this.ui.runs ? 'runs' : 'seed';
    const { min, max } = rangeOf(NEES_CHART, name);
    const v = Number(field.value);
    if (field.value.trim() === '' || !Number.isInteger(v) || v < min || v > max) {
      field.value = String(name === 'runs' ? this.shown.runs || this.num('runs') : this.shown.seed || this.num('seed'));
      return;
    }
    this.describe();
    this.run();
  }

  private describe(): void {
    this.ui.note.textContent = `Each run draws its own true start pose from the filter's prior and its own motion and sensor noise; the filter
         assumes exactly that noise. A consistent filter's NEES is χ²(3): its mean over ${this.runCount} runs should stay
         inside the narrow band. “Compare linearizations” drives the same runs (same seeds, so the same
         trajectories and noise) with first-estimates Jacobians and with the right-invariant EKF as well.`;
  }

  protected settingChanged(name: string): void {
    // The next run reads it.
    if (name === 'workers') return;
    this.readSettings();
    if (name === 'straight-length-m') this.setData({ 'straight-length-m': this.lengthValue });
    if (name === 'runs') this.describe();
    if (name === 'mode') this.plot();
    else if (name === 'autorun') this.startAutorun();
    // A Monte Carlo already drawn (or running) is redone with the new setting.
    else if (this.results.length || this.job.running) this.run();
  }

  private get runCount(): number {
    return Number(this.ui.runs.value);
  }

  private get seedValue(): number {
    return Number(this.ui.seed.value);
  }

  private get lengthValue(): number {
    return Number(this.ui.length.input.value);
  }

  protected inUse(name: string): AttributeValue | undefined {
    const u = this.ui;
    const values: Record<string, AttributeValue> = {
      'straight-length-m': this.lengthValue,
      runs: this.runCount,
      seed: this.seedValue,
      mode: u.mode.value,
      compare: u.compare.input.checked,
    };
    return values[name];
  }

  protected settings(): NeesChartSettings {
    return { seed: this.seedValue, straightLengthM: this.lengthValue, runs: this.runCount, linearizations: this.linearizations() };
  }

  /** The filters a Monte Carlo drives: the standard one, or all three to compare. */
  private linearizations(): Linearization[] {
    return this.ui.compare.input.checked ? [...LINEARIZATIONS] : ['standard'];
  }

  protected suspend(): void {
    if (this.job.running) {
      this.job.stop();
      this.ui.status.textContent = 'stopped: the chart left the page';
      this.runStop('monteCarlo', 'the element left the page');
    }
    if (this.sweepJob.running) {
      this.sweepJob.stop();
      this.ui.sweepRun.disabled = false;
      this.ui.sweepStatus.textContent = 'stopped: the chart left the page';
      this.runStop('loopSweep', 'the element left the page');
    }
  }

  protected halt(): void {
    this.job.stop();
    this.sweepJob.stop();
  }

  protected themeChanged(): void {
    this.plot();
    this.plotSweep();
  }

  private run(): void {
    const loopLength = this.lengthValue;
    const runs = this.runCount;
    const seed = this.seedValue;
    this.clearFault();
    const linearizations = this.linearizations();
    const k = linearizations.length;
    const what = k > 1 ? `${runs} runs × ${k} filters` : `${runs} runs`;
    this.runStop('monteCarlo', 'a new Monte Carlo started');
    this.runStart('monteCarlo');
    this.ui.progress.value = 0;
    this.ui.status.textContent = `running ${what}…`;
    const configs = linearizations.map((linearization) => ({ seed, straightLengthM: loopLength, runs, linearization }));
    this.job.start(
      'runs',
      configs.map((config) => ({ merge: (runs) => new runs.NeesMonteCarloMerge(config), share: 'NeesMonteCarloShare', args: () => [config] })),
      this.num('workers'),
      {
        progress: (fraction) => {
          this.ui.progress.value = fraction;
          this.runProgress('monteCarlo', fraction);
        },
        merged: (task, merges) => {
          if (k > 1 && merges[task].isDone) this.ui.status.textContent = `running ${what}: ${VARIANT[linearizations[task]].name} done…`;
        },
        done: (merges, pool) => {
          const results = merges.map((m, i) => neesResult(m.result(), linearizations[i]));
          this.results = results;
          this.shown = { runs, loopLength, seed };
          this.ui.progress.value = 1;
          this.setData({ 'loop-length': loopLength, runs, seed });
          const secs = this.runDone('monteCarlo', results, pool);
          this.ui.status.textContent = `${what} of a ${loopLength} m loop in ${secs.toFixed(1)} s ${onWorkers(pool.workers)}`;
          this.plot();
          const r = results[0];
          const whose = k > 1 ? `The ${VARIANT[r.linearization].name}’s mean NEES` : 'The mean NEES';
          this.announce(
            `Monte Carlo done: ${what} of a ${loopLength} m loop. ${whose} stays inside its band on ${pct(r.insideFraction)} of the steps; ` +
              `it ${r.staysOut ? 'leaves the band and stays out' : 'does not stay out of the band'}.`,
          );
        },
        // The controls stay: another run is the way out.
        error: (e) => {
          this.ui.progress.value = 0;
          const u = this.ui;
          this.fail(e, { keep: [u.run, u.length.input, u.runs, u.seed, u.compare.input, u.mode, u.sweepRun, u.sweepBatches], run: 'monteCarlo' });
        },
      },
    );
  }

  private plot(): void {
    const rs = this.results;
    const ekf = this.ekf;
    if (!rs.length || !ekf) return;
    // The standard filter's run: the band, the single-run view and the one-filter readouts.
    const r = rs[0];
    const u = this.ui;
    const single = u.mode.value === 'single';
    const compared = rs.length > 1;
    const n = r.steps.length;
    const th = this.theme;
    const flat = (v: number) => new Float64Array(n).fill(v);
    const [lo, hi] = r.band;
    const [slo, shi] = r.singleBand;
    const runs = this.shown.runs;
    // The band a reader would get with the runs that halve its width, from the same χ² quantiles.
    const halfRuns = r.runsForHalfBand;
    const [hlo, hhi] = Array.from(ekf.NeesLab.meanBand(halfRuns));
    const series: uPlot.Series[] = [{ label: 'step' }];
    const data: uPlot.AlignedData = [r.steps];
    const bands: uPlot.Band[] = [];
    if (single) {
      series.push(
        { label: `single-run band`, stroke: th.c(SINGLE, 0.5), width: 1, dash: [4, 3] },
        { label: 'single hi', stroke: th.c(SINGLE, 0.5), width: 1, dash: [4, 3] },
      );
      data.push(flat(slo), flat(shi));
      bands.push({ series: [2, 1], fill: th.c(SINGLE, 0.1) });
    }
    series.push(
      { label: `${runs}-run band`, stroke: th.c(MEAN, 0.6), width: 1 },
      { label: 'band hi', stroke: th.c(MEAN, 0.6), width: 1 },
    );
    data.push(flat(lo), flat(hi));
    const b0 = data.length - 2;
    bands.push({ series: [b0 + 1, b0], fill: th.c(MEAN, 0.16) });
    if (!single) {
      series.push(
        { label: `${halfRuns}-run band`, stroke: th.c(HALF), width: 2, dash: [6, 4] },
        { label: 'half hi', stroke: th.c(HALF), width: 2, dash: [6, 4] },
      );
      data.push(flat(hlo), flat(hhi));
    }
    // Other runs than the default: the default's band beside theirs, to compare widths.
    const reference = runs !== DEFAULT_RUNS ? (Array.from(ekf.NeesLab.meanBand(DEFAULT_RUNS)) as [number, number]) : null;
    if (reference) {
      series.push(
        { label: `${DEFAULT_RUNS}-run band`, stroke: th.c(REFERENCE), width: 1, dash: [1, 3] },
        { label: 'reference hi', stroke: th.c(REFERENCE), width: 1, dash: [1, 3] },
      );
      data.push(flat(reference[0]), flat(reference[1]));
    }
    // Mean curves: every filter's, the standard one drawn last so it stays on top where
    // the curves coincide (early on, before the linearization error has built up).
    const curves = single ? [] : [...rs.slice(1), r];
    if (single) {
      series.push({ label: 'NEES, run 1', stroke: th.c(SINGLE), width: 1.5 });
      data.push(r.single);
    } else {
      for (const v of curves) {
        series.push({ label: `mean NEES, ${VARIANT[v.linearization].name}`, stroke: th.c(VARIANT[v.linearization].colour), width: 2 });
        data.push(v.mean);
      }
    }
    // The first step of the rule's last third (the package's: the last ⌊n/3⌋ steps).
    const third = ekf.lastThirdStart(n);
    const range = single ? Y_RANGE.single : Y_RANGE.mean;
    const marks = single ? [slo, shi] : [lo, hi];
    const mantissas = single ? [1] : [1, 3];
    const edges = edgeLabels(th, marks);
    // The rule's last third, shaded behind the curves, and the mean's last step inside.
    const behind = (p: uPlot) => {
      if (single) return;
      const ctx = p.ctx;
      const { top, height, left, width } = p.bbox;
      const x0 = p.valToPos(third, 'x', true);
      ctx.save();
      ctx.fillStyle = th.c('fg', 0.05);
      ctx.fillRect(x0, top, left + width - x0, height);
      ctx.fillStyle = th.c('line');
      ctx.font = `${11 * devicePixelRatio}px system-ui, sans-serif`;
      ctx.textAlign = 'right';
      ctx.textBaseline = 'top';
      ctx.fillText('last third', left + width - 4 * devicePixelRatio, top + 3 * devicePixelRatio);
      ctx.restore();
    };
    const over = (p: uPlot) => {
      if (single || r.lastInsideStep === undefined) return;
      const ctx = p.ctx;
      const { top, height } = p.bbox;
      const x = Math.round(p.valToPos(r.lastInsideStep, 'x', true));
      ctx.save();
      ctx.strokeStyle = th.c('fg');
      ctx.setLineDash([2 * devicePixelRatio, 2 * devicePixelRatio]);
      ctx.lineWidth = devicePixelRatio;
      ctx.beginPath();
      ctx.moveTo(x, top);
      ctx.lineTo(x, top + height);
      ctx.stroke();
      ctx.restore();
    };
    const hover = (p: uPlot) => {
      const i = p.cursor.idx;
      if (i === null || i === undefined) {
        u.hover.textContent = '';
        for (const a of ['data-hover-step', 'data-hover-nees', 'data-hover-inside']) this.removeAttribute(a);
        return;
      }
      const where = (v: number, [a, b]: readonly number[]) => (v >= a && v <= b ? 'inside' : 'outside');
      const step = r.steps[i];
      let text: string;
      if (single) {
        const v = r.single[i];
        text = `step ${step}: run 1’s NEES ${v.toFixed(2)}, ${where(v, r.singleBand)} the single-run band, ${where(v, r.band)} the ${runs}-run band`;
        this.setData({ 'hover-step': step, 'hover-nees': v, 'hover-inside': where(v, r.singleBand) === 'inside' });
      } else {
        const v = r.mean[i];
        const others = compared ? rs.slice(1).map((o) => `; ${VARIANT[o.linearization].short} ${o.mean[i].toFixed(2)} (${where(o.mean[i], o.band)})`).join('') : '';
        text = `step ${step}: mean NEES ${v.toFixed(2)}${compared ? ' (standard)' : ''}, ${where(v, r.band)} the ${runs}-run band${others}`;
        this.setData({ 'hover-step': step, 'hover-nees': v, 'hover-inside': where(v, r.band) === 'inside' });
      }
      u.hover.textContent = text;
    };
    this.chart?.destroy();
    this.chart = new uPlot(
      {
        width: chartWidth(u.chart),
        height: this.chartHeight(280),
        scales: { x: { time: false }, y: { distr: 3, range: [range[0], range[1]] } },
        axes: [
          axis(th, `step (${this.shown.loopLength} m loop)`, { splits: (a, b) => linearTicks(a, b, 6) }),
          axis(th, 'pose NEES', { size: 46, splits: (a, b) => withLogMarks(logTicks(a, b, mantissas), marks, 1.3), values: edges.label }),
        ],
        series,
        bands,
        legend: { show: false },
        cursor: { drag: { x: false, y: false }, points: { show: false } },
        hooks: { drawClear: [behind], draw: [over, edges.draw], setCursor: [hover] },
      },
      data,
      u.chart,
    );
    const meanName = (l: Linearization) => (compared ? `mean NEES, ${VARIANT[l].name}` : `mean NEES of ${runs} runs`);
    u.legend.replaceChildren(
      ...(single
        ? [
            swatch(css(SINGLE), 'line', 'NEES of run 1'),
            swatch(css(SINGLE, 0.25), 'box', `single-run 95% band [${slo.toFixed(2)}, ${shi.toFixed(2)}]`),
          ]
        : rs.map((v) => swatch(css(VARIANT[v.linearization].colour), 'line', meanName(v.linearization)))),
      swatch(css(MEAN, 0.3), 'box', `${runs}-run 95% band [${lo.toFixed(2)}, ${hi.toFixed(2)}]`),
      ...(reference ? [swatch(css(REFERENCE), 'line', `dotted: the ${DEFAULT_RUNS}-run band [${reference[0].toFixed(2)}, ${reference[1].toFixed(2)}]`)] : []),
      ...(single
        ? []
        : [
            swatch(css(HALF), 'line', `dashed: the ${halfRuns}-run band [${hlo.toFixed(2)}, ${hhi.toFixed(2)}], half as wide`),
            swatch(css('fg', 0.15), 'box', `shaded: the last third, steps ${third}–${n}`),
            ...(r.lastInsideStep !== undefined ? [swatch(css('fg'), 'line', `dotted: the ${compared ? `${VARIANT[r.linearization].name}’s ` : ''}mean’s last step inside, ${r.lastInsideStep}`)] : []),
          ]),
    );
    for (const a of this.readoutAttrs) this.removeAttribute(a);
    const attrs: Record<string, string> = {
      'data-mode': single ? 'single' : 'mean',
      'data-steps': String(n),
      'data-band': `${lo},${hi}`,
      'data-single-band': `${slo},${shi}`,
      'data-y-range': range.join(','),
      'data-mean-nees': String(r.overallMean),
      'data-inside-fraction': String(r.insideFraction),
      'data-last-third-mean': String(r.lastThirdMean),
      'data-last-third-start': String(third),
      'data-stays-out': String(r.staysOut),
      'data-last-inside-step': r.lastInsideStep === undefined ? 'none' : String(r.lastInsideStep),
      'data-single-inside-fraction': String(r.singleInsideFraction),
      'data-single-inside-mean-band': String(r.singleInsideMeanBand),
      'data-runs-for-half-band': String(halfRuns),
      'data-half-band': `${hlo},${hhi}`,
      'data-reference-band': reference ? reference.join(',') : 'none',
      'data-variants': rs.map((v) => v.linearization).join(','),
      'data-curves': String(single ? 1 : curves.length),
    };
    for (const v of rs) {
      attrs[`data-inside-${VARIANT[v.linearization].attr}`] = String(v.insideFraction);
      attrs[`data-last-third-${VARIANT[v.linearization].attr}`] = String(v.lastThirdMean);
    }
    for (const [k, v] of Object.entries(attrs)) this.setAttribute(k, v);
    this.readoutAttrs = Object.keys(attrs);
    // The rule, in words, with what this Monte Carlo gives by it. The verdict and the
    // dotted line are the standard filter's; with other filters drawn they say so.
    const last = r.lastInsideStep;
    const whose = compared ? `The ${VARIANT[r.linearization].name}’s mean` : 'The mean';
    u.rule.replaceChildren(
      h('b', {}, 'Leaves the band and stays out'),
      ` means here: every step of the last third (steps ${third}–${n}) lies outside the ${runs}-run band — the rule the figure table’s F4 applies to exercise 5. `,
      last === undefined
        ? `${whose} is never inside the band: `
        : `${whose} is last inside at step ${last}${last >= third ? ', inside the last third' : ', before the last third'}: `,
      h('b', {}, r.staysOut ? 'it stays out.' : 'it does not stay out.'),
      ...(compared ? [' The table below gives each filter’s verdict.'] : []),
    );
    u.halve.dataset.runs = String(halfRuns);
    u.halve.textContent = `Run ${halfRuns}`;
    // The button only offers runs the runs setting accepts.
    u.halve.hidden = runs === halfRuns || halfRuns > rangeOf(NEES_CHART, 'runs').max;
    const common = [
      h('div', {}, `${runs}-run band `, h('b', {}, `[${lo.toFixed(2)}, ${hi.toFixed(2)}]`)),
      h('div', {}, 'single-run band ', h('b', {}, `[${slo.toFixed(2)}, ${shi.toFixed(2)}]`)),
      h('div', {}, 'run 1 inside the mean’s band ', h('b', {}, pct(r.singleInsideMeanBand))),
      h('div', {}, 'run 1 inside its band ', h('b', {}, pct(r.singleInsideFraction))),
      h('div', {}, 'runs for a band half as wide ', h('b', {}, String(halfRuns)), u.halve),
    ];
    if (!compared) {
      u.readouts.replaceChildren(
        common[0],
        common[1],
        h('div', {}, 'mean inside its band ', h('b', {}, pct(r.insideFraction))),
        h('div', {}, 'mean NEES, all steps ', h('b', {}, r.overallMean.toFixed(2))),
        h('div', {}, 'mean NEES, last third ', h('b', {}, r.lastThirdMean.toFixed(2))),
        common[2],
        common[3],
        common[4],
      );
      u.variants.replaceChildren();
      return;
    }
    u.readouts.replaceChildren(...common);
    u.variants.replaceChildren(
      h(
        'table',
        {},
        h(
          'thead',
          {},
          h('tr', {}, h('th', {}, 'filter'), h('th', {}, 'mean inside the band'), h('th', {}, 'last-third mean NEES'), h('th', {}, 'stays out')),
        ),
        h(
          'tbody',
          {},
          ...rs.map((v) =>
            h(
              'tr',
              {},
              h('td', {}, swatch(css(VARIANT[v.linearization].colour), 'line', VARIANT[v.linearization].name)),
              h('td', {}, pct(v.insideFraction)),
              h('td', {}, v.lastThirdMean.toFixed(2)),
              h('td', {}, v.staysOut ? 'yes' : 'no'),
            ),
          ),
        ),
      ),
    );
  }

  // ---------------------------------------------------------------- the sweep

  private runSweep(): void {
    const u = this.ui;
    const runs = this.runCount;
    const seed = this.seedValue;
    const batches = Number(u.sweepBatches.value);
    this.clearFault();
    u.sweepRun.disabled = true;
    u.sweepProgress.value = 0;
    this.sweep = null;
    this.runStart('loopSweep');
    const t0 = performance.now();
    const elapsed = () => `${((performance.now() - t0) / 1000).toFixed(1)} s`;
    u.sweepStatus.textContent = `running ${batches} batches of ${runs} runs at every loop length…`;
    const config = { runs, batches, firstSeed: seed };
    let lengths = 0;
    const clock = redrawClock(true);
    this.sweepJob.start(
      'runs',
      [{ merge: (runs) => new runs.LoopLengthSweepMerge(config), share: 'LoopLengthSweepShare', args: () => [config] }],
      this.num('workers'),
      {
        progress: (fraction) => {
          u.sweepProgress.value = fraction;
          this.runProgress('loopSweep', fraction);
          // The longest loops run first (they take longest), so the curve, which grows from
          // the shortest loop, fills in late: until then the status counts the work alone.
          const done = this.sweep?.points.length ?? 0;
          const lengths = done ? `${done} loop length${done === 1 ? '' : 's'} drawn, ` : '';
          u.sweepStatus.textContent = `running: ${lengths}${pct(fraction)}, ${elapsed()}…`;
        },
        merged: (_, [merge]) => {
          // The curve grows as the merge takes loop lengths in order.
          if (!clock.due()) return;
          const r = merge.result();
          if (r.points.length > lengths) {
            lengths = r.points.length;
            this.sweep = r;
            this.plotSweep();
          }
        },
        done: ([merge], pool) => {
          const result = merge.result();
          this.sweep = result;
          u.sweepRun.disabled = false;
          u.sweepProgress.value = 1;
          this.runDone('loopSweep', result, pool);
          u.sweepStatus.textContent = `${result.points.length} loop lengths × ${result.batches} batches of ${result.runs} runs in ${elapsed()} ${onWorkers(pool.workers)}`;
          this.plotSweep();
          this.announce(
            `Sweep done. ${result.shortestLeavingLoopM === undefined ? 'The median batch never leaves the band and stays out.' : `The median batch leaves the band and stays out from ${result.shortestLeavingLoopM} m.`}`,
          );
        },
        error: (e) => {
          u.sweepRun.disabled = false;
          u.sweepProgress.value = 0;
          this.fail(e, { keep: [u.run, u.length.input, u.runs, u.seed, u.compare.input, u.mode, u.sweepRun, u.sweepBatches], run: 'loopSweep' });
        },
      },
    );
  }

  /** Draws the sweep so far: the last-third mean against loop length (median, quartiles
   * and extremes over the batches, the band), and the share of batches that stay out. */
  private plotSweep(): void {
    const s = this.sweep;
    const u = this.ui;
    if (!s || !s.points.length) return;
    const ls = s.points.map((p) => p.loopLengthM);
    const q = (k: 'min' | 'q1' | 'median' | 'q3' | 'max') => s.points.map((p) => p.lastThirdMean[k]);
    const [lo, hi] = s.band;
    const flat = (v: number) => ls.map(() => v);
    const values = s.points.flatMap((p) => [p.lastThirdMean.min, p.lastThirdMean.max]);
    const yr: [number, number] = [Math.min(1.5, Math.min(...values) / 1.1), Math.max(20, Math.max(...values) * 1.1)];
    const xr = (_u: uPlot, min: number, max: number): uPlot.Range.MinMax => [Math.min(min, ls[0]), Math.max(max, ls[ls.length - 1])];
    const th = this.theme;
    const xAxis = () => axis(th, 'loop length (m)', { splits: (a, b) => linearTicks(a, b, 7) });
    const vline = (x: number | undefined, colour: string) => (p: uPlot) => {
      if (x === undefined) return;
      const ctx = p.ctx;
      const { top, height } = p.bbox;
      const px = Math.round(p.valToPos(x, 'x', true));
      ctx.save();
      ctx.strokeStyle = colour;
      ctx.lineWidth = 1.5 * devicePixelRatio;
      ctx.setLineDash([4 * devicePixelRatio, 3 * devicePixelRatio]);
      ctx.beginPath();
      ctx.moveTo(px, top);
      ctx.lineTo(px, top + height);
      ctx.stroke();
      ctx.restore();
    };
    const median = s.medianLeavingLoopM;
    const shortest = s.shortestLeavingLoopM;
    const edges = edgeLabels(th, [lo, hi]);
    const meanOpts: uPlot.Options = {
      width: chartWidth(u.sweepChart),
      height: this.chartHeight(240),
      scales: { x: { time: false, range: xr }, y: { distr: 3, range: yr } },
      axes: [xAxis(), axis(th, 'last-third mean NEES', { size: 46, splits: (a, b) => withLogMarks(logTicks(a, b, [1, 2, 5]), [lo, hi], 1.3), values: edges.label })],
      series: [
        { label: 'loop length' },
        { label: 'min', stroke: th.c(MEAN, 0.25), width: 1, points: { show: false } },
        { label: 'max', stroke: th.c(MEAN, 0.25), width: 1, points: { show: false } },
        { label: 'q1', stroke: th.c(MEAN, 0.45), width: 1, points: { show: false } },
        { label: 'q3', stroke: th.c(MEAN, 0.45), width: 1, points: { show: false } },
        { label: 'band lo', stroke: th.c('line', 0.6), width: 1, points: { show: false } },
        { label: 'band hi', stroke: th.c('line', 0.6), width: 1, points: { show: false } },
        { label: 'median', stroke: th.c(MEAN), width: 2, points: { show: true, size: 6, fill: th.c(MEAN) } },
      ],
      bands: [
        { series: [2, 1], fill: th.c(MEAN, 0.08) },
        { series: [4, 3], fill: th.c(MEAN, 0.18) },
        { series: [6, 5], fill: th.c('line', 0.1) },
      ],
      legend: { show: false },
      cursor: { show: false },
      hooks: { draw: [vline(median, th.c(MEAN)), edges.draw] },
    };
    const meanData: uPlot.AlignedData = [ls, q('min'), q('max'), q('q1'), q('q3'), flat(lo), flat(hi), q('median')];
    // Per loop length: the share of batches whose mean stays out there, and the share that
    // has stayed out at this length or a shorter one — the rule's answer is where the
    // second passes one half (the median over batches of each one's shortest).
    const batches = s.batches;
    const stayed = ls.map((l) => (100 * s.shortestByBatch.filter((b) => b !== undefined && b !== null && b <= l).length) / batches);
    const here = s.points.map((p) => 100 * p.staysOutFraction);
    const outOpts: uPlot.Options = {
      width: chartWidth(u.outChart),
      height: this.chartHeight(170),
      scales: { x: { time: false, range: xr }, y: { range: [0, 100] } },
      axes: [xAxis(), axis(th, 'batches (%)', { size: 46, splits: () => [0, 25, 50, 75, 100] })],
      series: [
        { label: 'loop length' },
        { label: 'stays out here', stroke: th.c('line-soft'), width: 1, points: { show: true, size: 5, fill: th.c('line-soft') } },
        { label: 'has stayed out by here', stroke: th.c(SINGLE), width: 2, paths: uPlot.paths.stepped?.({ align: 1 }) },
        { label: 'half', stroke: th.c('line'), width: 1, dash: [3, 3], points: { show: false } },
      ],
      legend: { show: false },
      cursor: { show: false },
      hooks: { draw: [vline(shortest, th.c(SINGLE))] },
    };
    const outData: uPlot.AlignedData = [ls, here, stayed, flat(50)];
    this.sweepCharts[0]?.destroy();
    this.sweepCharts[1]?.destroy();
    this.sweepCharts = [new uPlot(meanOpts, meanData, u.sweepChart), new uPlot(outOpts, outData, u.outChart)];
    u.sweepLegend.replaceChildren(
      swatch(css(MEAN), 'line', `median over ${batches} batches`),
      swatch(css(MEAN, 0.35), 'box', 'quartiles'),
      swatch(css(MEAN, 0.12), 'box', 'min–max'),
      swatch(css('line', 0.25), 'box', `${s.runs}-run band [${lo.toFixed(2)}, ${hi.toFixed(2)}]`),
      ...(median !== undefined ? [swatch(css(MEAN), 'line', `dashed: the median first above the band, ${median} m`)] : []),
    );
    u.outLegend.replaceChildren(
      swatch(css(SINGLE), 'line', 'batches that have left and stayed out at this length or a shorter one'),
      swatch(css('line-soft'), 'line', 'batches that stay out at this length'),
      ...(shortest !== undefined ? [swatch(css(SINGLE), 'line', `dashed: half of them, ${shortest} m`)] : []),
    );
    u.sweepReadouts.replaceChildren(
      h(
        'div',
        {},
        'By the rule (every step of the last third outside the band), the median batch leaves and stays out from ',
        h('b', {}, shortest === undefined ? (s.shortestByBatch.some((b) => b === undefined || b === null) ? '— (not yet)' : '—') : `${shortest} m`),
        `; per batch: ${s.shortestByBatch.map((b) => (b === undefined || b === null ? '—' : `${b}`)).join(', ')} m.`,
      ),
      h(
        'div',
        {},
        'The median last-third mean is above the band from ',
        h('b', {}, median === undefined ? '—' : `${median} m`),
        '.',
      ),
    );
    this.setData({
      'sweep-shortest': shortest === undefined ? 'none' : shortest,
      'sweep-median-leaving': median === undefined ? 'none' : median,
      'sweep-batches': batches,
      'sweep-runs': s.runs,
      'sweep-lengths': ls.join(','),
      'sweep-band': `${lo},${hi}`,
      sweep: JSON.stringify(
        Object.fromEntries(
          s.points.map((p) => [
            p.loopLengthM,
            { min: p.lastThirdMean.min, q1: p.lastThirdMean.q1, median: p.lastThirdMean.median, q3: p.lastThirdMean.q3, max: p.lastThirdMean.max, staysOut: p.staysOut },
          ]),
        ),
      ),
    });
  }
}

defineElement(EkfNeesChart);
