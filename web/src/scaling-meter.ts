// <ekf-scaling-meter>: w14.3. Times real observation updates of the Rust filter in a Web
// Worker, in this browser, for N from 10 upward until one update takes max-ms or Σ would
// pass max-mb; plots time against N on log axes with the quadratic the Rust meter fits
// (ms ≈ c0 + c1 N + c2 N², and its log-log exponent) and fills in the chapter's
// extrapolation table from that fit's coefficients.
//
// Attributes: SCALING_METER in attributes.ts.
import uPlot from 'uplot';
import { SCALING_METER } from './attributes';
import type { ScalingFit, ScalingPoint } from './labs';
import { initWasm, type Ekf } from './wasm';
import { h, bytes, seconds, sci, chartWidth, fitChart, reducedMotion, swatch } from './ui';
import { axis, chartCss, logTicks } from './chart';

import { Widget, defineElement } from './widget';
import { WorkerJob } from './worker-job';
import type { ScalingMeterRuns, ScalingMeterSettings } from './api-types';
import { css, sizeCss, type ColourName } from './theme';

const MEASURED: ColourName = 'est';
const FIT: ColourName = 'corr';

export class EkfScalingMeter extends Widget<ScalingMeterRuns> {
  static spec = SCALING_METER;

  private readonly job = new WorkerJob('scaling', { name: 'The measurement', retry: 'Press Measure to try again.' });
  private points: ScalingPoint[] = [];
  /** The Rust fit over `points`, sent by the worker with each point (null under three). */
  private fit: ScalingFit | null = null;
  private chart: uPlot | null = null;
  private ekf!: Ekf;

  private ui = {
    run: h('button', { type: 'button' }, 'Measure'),
    stop: h('button', { type: 'button', disabled: true }, 'Stop'),
    status: this.status(h('span', { class: 'note' })),
    note: h('p', { class: 'note' }),
    chart: h('div', { class: 'chart', role: 'img', 'aria-label': 'time per observation update against N, log axes' }),
    readouts: h('div', { class: 'readouts' }),
    table: h('div', { class: 'scroll' }),
  };

  protected css(): string {
    // Six columns do not fit a phone: below 520 px the table drops dim Σ (it is 3 + 2N)
    // and tightens, so every column stays readable without scrolling sideways.
    // A readout longer than a phone's line wraps rather than running past the edge.
    return `${chartCss}
      ${sizeCss('chart')}
      .readouts div { white-space: normal; }
      .scroll { container-type: inline-size; }
      @container (max-width: 520px) {
        th:nth-child(2), td:nth-child(2) { display: none; }
        th, td { padding: 3px 3px; font-size: 12px; }
        td { white-space: nowrap; }
      }`;
  }

  protected async start(): Promise<void> {
    const u = this.ui;
    this.describe();
    this.box.append(
      this.heading('Scaling meter — the cost of one observation'),
      u.note,
      h('div', { class: 'controls' }, u.run, u.stop, u.status),
      this.stage(u.chart),
      h(
        'div',
        { class: 'legend' },
        h('span', {}, h('span', { class: 'sw', style: `background:${css(MEASURED)};border-radius:50%` }), 'measured: one update’s time in this browser'),
        swatch(css(FIT), 'line', 'fit: ms ≈ c₀ + c₁N + c₂N² (the Rust meter’s least squares)'),
      ),
      u.readouts,
      u.table,
    );
    // The fitted curve and the projections are the Rust fit's own quadratic, evaluated
    // by the package (the same module instance every widget of the page shares).
    this.ekf = await initWasm();
    u.run.addEventListener('click', () => this.run());
    u.stop.addEventListener('click', () => this.stop('stopped'));
    this.onResize(() => fitChart(this.chart, this.ui.chart, this.chartHeight(260)));
    this.table();
    this.startAutorun();
  }

  private startAutorun(): void {
    if (!this.flag('autorun')) return;
    // Under reduced motion the page's autorun waits for the reader, who is told so.
    if (reducedMotion()) this.ui.status.textContent = 'Not started by itself: your system asks for reduced motion. Press Measure.';
    else if (!this.job.running) this.run();
  }

  /** The note above the controls, with the limits the next measurement stops at. */
  private describe(): void {
    this.ui.note.textContent = `Each point builds a filter with N landmarks by running it (so Σ is genuinely dense) and times single
         observation updates in this browser. It stops when one update takes ${this.limitMs} ms or Σ would pass
         ${this.limitMb} MB.`;
    this.setData({ 'max-ms': this.limitMs, 'max-mb': this.limitMb, 'max-n': this.num('max-n') });
  }

  protected settingChanged(name: string): void {
    if (name === 'autorun') return this.startAutorun();
    this.describe();
    // A measurement under way restarts with the new limits.
    if (this.job.running) this.run();
  }

  private get limitMs(): number {
    return this.num('max-ms');
  }
  private get limitMb(): number {
    return this.num('max-mb');
  }

  protected settings(): ScalingMeterSettings {
    return { seed: this.num('seed'), maxMs: this.limitMs, maxMb: this.limitMb, maxN: this.num('max-n') };
  }

  protected suspend(): void {
    if (this.job.running) this.stop('stopped: the meter left the page');
  }

  protected halt(): void {
    this.job.stop();
    this.ui.stop.disabled = true;
  }

  protected themeChanged(): void {
    this.chart?.destroy();
    this.chart = null;
    this.plot();
  }

  /** Ends the measurement with the points so far: the schedule's end, the Stop button or
   * the element leaving the page (`reason`). What was measured is its result. */
  private stop(reason: string): void {
    this.job.stop();
    this.ui.run.disabled = false;
    this.ui.stop.disabled = true;
    this.ui.status.textContent = `${this.points.length} points; ${reason}`;
    this.setData({ 'stop-reason': reason });
    if (this.isRunning('scaling')) {
      this.runDone('scaling', { points: [...this.points], fit: this.fit, reason });
      const fit = this.fit;
      const last = this.points[this.points.length - 1];
      this.announce(
        `Measurement done: ${this.points.length} points${last ? ` up to N = ${last.landmarks}` : ''}${fit ? `, fitted exponent ${fit.exponent.toFixed(2)}` : ''}; ${reason}.`,
      );
    }
  }

  private run(): void {
    this.clearFault();
    this.runStop('scaling', 'a new measurement started');
    this.points = [];
    this.fit = null;
    this.runStart('scaling');
    this.removeAttribute('data-stop-reason');
    this.ui.run.disabled = true;
    this.ui.stop.disabled = false;
    const seed = this.num('seed');
    this.setData({ seed });
    this.job.start(
      { seed, maxMs: this.limitMs, maxMb: this.limitMb, maxN: this.num('max-n') },
      {
        progress: (m) => {
          if (m.type === 'measuring') this.ui.status.textContent = `measuring N = ${m.n}…`;
          else {
            this.points.push(m.point);
            this.fit = m.fit;
            this.update();
            // The schedule ends at the first limit it reaches: the nearest one is how far it is.
            const p = m.point;
            const near = Math.max(p.msPerUpdate / this.limitMs, p.covarianceBytes / (this.limitMb * 1e6), p.landmarks / this.num('max-n'));
            this.runProgress('scaling', Math.min(0.99, near));
          }
        },
        done: ({ reason }) => this.stop(reason),
        // Measure stays: another run is the way out.
        error: (e) => {
          this.ui.run.disabled = false;
          this.fail(e, { keep: [this.ui.run], run: 'scaling' });
        },
      },
    );
  }

  private update(): void {
    this.setData({
      points: this.points.length,
      series: JSON.stringify(this.points.map((p) => [p.landmarks, p.msPerUpdate, p.updates])),
    });
    const fit = this.fit;
    if (fit) {
      this.setData({
        exponent: fit.exponent,
        fit: `${fit.c0},${fit.c1},${fit.c2}`,
        'fit-points': fit.points,
        'fit-from': fit.fromLandmarks,
        'fit-knee': fit.knee ?? 'none',
      });
      const last = this.points[this.points.length - 1];
      // dim² = (3 + 2N)² ≈ 4N² entries are written per update, so c2 / 4 is the cost of one.
      this.ui.readouts.replaceChildren(
        h('div', {}, 'fitted exponent ', h('b', {}, fit.exponent.toFixed(2))),
        h('div', {}, 'cost per Σ entry (c₂ / 4) ', h('b', {}, `${((fit.c2 / 4) * 1e6).toFixed(2)} ns`)),
        h('div', {}, 'fit ', h('b', {}, `${ms(fit.c0)} ${signed(fit.c1)}·N ${signed(fit.c2)}·N² ms`)),
        h('div', {}, `Σ entries one update wrote at N = ${last.landmarks} `, h('b', {}, `${last.entriesPerUpdate.toLocaleString('en')}`)),
        h('div', {}, 'Σ storage there ', h('b', {}, bytes(last.covarianceBytes))),
      );
      this.table((n) => this.fittedMs(fit, n) / 1000);
    }
    this.plot();
  }

  /** The Rust fit's quadratic c0 + c1 N + c2 N² at N, in ms. */
  private fittedMs(fit: ScalingFit, n: number): number {
    return this.ekf.ScalingMeter.predictMs(fit, n);
  }

  private plot(): void {
    const ns = this.points.map((p) => p.landmarks);
    const ts = this.points.map((p) => p.msPerUpdate);
    const fit = this.fit;
    // One x grid: the measured N plus a fine geometric grid for the fitted curve.
    const grid = new Set(ns);
    if (fit) {
      const hiN = Math.max(...ns) * 1.5;
      for (let n = 10; n <= hiN; n *= 1.12) grid.add(Math.round(n));
    }
    const xs = [...grid].sort((a, b) => a - b);
    const measured = xs.map((n) => {
      const i = ns.indexOf(n);
      return i >= 0 ? ts[i] : null;
    });
    // A least-squares quadratic can dip below zero at small N, where the axis is
    // logarithmic: the curve is drawn only where the fit is positive.
    const curve = xs.map((n) => {
      const v = fit ? this.fittedMs(fit, n) : 0;
      return v > 0 ? v : null;
    });
    const data: uPlot.AlignedData = [xs, measured, curve];
    if (!this.chart) {
      this.chart = new uPlot(
        {
          width: chartWidth(this.ui.chart),
          height: this.chartHeight(260),
          scales: { x: { time: false, distr: 3 }, y: { distr: 3 } },
          axes: [
            axis(this.theme, 'N, landmarks in the map', { splits: (a, b) => logTicks(a, b, [1]) }),
            axis(this.theme, 'time per update (ms)', { size: 50, splits: (a, b) => logTicks(a, b, [1]) }),
          ],
          series: [
            { label: 'N' },
            {
              label: 'measured',
              stroke: this.theme.c(MEASURED),
              paths: () => null,
              points: { show: true, size: 8, fill: this.theme.c(MEASURED) },
            },
            { label: 'fit c₀ + c₁N + c₂N²', stroke: this.theme.c(FIT), width: 1.5, spanGaps: false, points: { show: false } },
          ],
          legend: { show: false },
        },
        data,
        this.ui.chart,
      );
    } else this.chart.setData(data);
  }

  private table(model?: (n: number) => number): void {
    const rows = [1e2, 1e3, 1e4, 1e5].map((n) => {
      const dim = 3 + 2 * n;
      // The downdate Σ ← Σ − K(ΣHᵀ)ᵀ adds two products into each of the dim² entries.
      const macs = 2 * dim * dim;
      const measured = this.points.find((p) => p.landmarks === n);
      return h(
        'tr',
        {},
        h('td', {}, sci(n, 0)),
        h('td', {}, dim.toLocaleString('en')),
        h('td', {}, bytes(dim * dim * 8)),
        h('td', {}, sci(macs)),
        h('td', {}, model ? seconds(model(n)) : '—'),
        h('td', {}, measured ? seconds(measured.msPerUpdate / 1000) : ''),
      );
    });
    this.ui.table.replaceChildren(
      h(
        'table',
        {},
        h(
          'thead',
          {},
          h(
            'tr',
            {},
            h('th', {}, 'N'),
            h('th', {}, 'dim Σ'),
            h('th', {}, 'dense Σ (f64)'),
            h('th', {}, 'multiply–adds / obs.'),
            h('th', {}, 'projected time / obs.'),
            h('th', {}, 'measured'),
          ),
        ),
        h('tbody', {}, ...rows),
      ),
      h('p', { class: 'note' }, projectionBasis(this.fit)),
    );
  }

}

/** What the projection rests on, in the Rust fit's own terms: the points past the cache
 * knee it found, or every point. */
function projectionBasis(fit: ScalingFit | null): string {
  if (!fit) return 'Projected times extrapolate the fit to the times measured above, on this machine.';
  const pts = `${fit.points} point${fit.points === 1 ? '' : 's'}`;
  return fit.knee !== undefined
    ? `Projection from the ${pts} with N ≥ ${fit.fromLandmarks}, measured on this machine: there the cost per Σ entry ` +
        `stepped up (Σ left a cache), so the projection is that cost times (3 + 2N)² entries.`
    : `Projection from all ${pts} measured on this machine (N ≥ ${fit.fromLandmarks}), by the quadratic fitted to them: ` +
        `the cost per Σ entry did not step up within them.`;
}

/** A fit coefficient in ms, three significant digits. */
function ms(v: number): string {
  return Math.abs(v) >= 1e-3 && Math.abs(v) < 1e3 ? v.toPrecision(3) : sci(v, 2);
}

/** "+ 1.23" or "− 1.23", for the terms of the fitted polynomial after the first. */
const signed = (v: number): string => `${v < 0 ? '−' : '+'} ${ms(Math.abs(v))}`;

defineElement(EkfScalingMeter);
