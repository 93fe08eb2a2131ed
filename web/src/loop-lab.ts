// <ekf-loop-lab>: w14.1. The robot drives laps of the apartment with known
// correspondences; the map view shows truth and estimate with 95% ellipses, the heatmap
// shows Σ's correlations, and the "diagonal only" ablation cuts every off-diagonal block
// after every update so the reader can watch the filter start to lie. Play can stop at
// the end of lap 1 and of lap 2 (exercise 4 reads its numbers there), and "pool seeds"
// runs the same lap for many seeds, honest and ablated, in a worker (the package's
// SeedPool), and plots each seed's claimed map σ against its actual map error. Beside the
// lap's numbers sit the chapter's (the package's chapterNumbers(), the figure table's F1
// targets), so a reader holding the text sees where ours agree with it.
//
// Attributes: LOOP_LAB in attributes.ts.
import uPlot from 'uplot';
import type { Bounds, ChapterNumbers, PrintedClaim } from '../../pkg/ekf_slam.js';
import type { ClaimAndError, SeedPoolResult } from '../../pkg/runs/ekf_slam_runs.js';
import type { LoopLabRuns, LoopLabSettings, LoopLapReadouts } from './api-types';
import { initWasm, type Ekf } from './wasm';
import { LOOP_LAB, type AttributeValue } from './attributes';
import { LoopLabView, type LoopFrame } from './labs';
import { h, legend, metres, inUnitOf, lengthUnit, chartWidth, fitChart, swatch, choice, named, beaconNumber } from './ui';
import { SteppedLabWidget } from './stepped';
import { ellipsePath, strokeTrail, poseMarks, heatmap, colourBar, HEATMAP_GUTTER, ELLIPSE_PROBABILITY, type Viewport } from './draw';
import { axis, chartCss, linearTicks, logTicks, snap125 } from './chart';
import { CellPool, onWorkers, redrawClock } from './pool';
import { css, sizeCss, type ColourName } from './theme';
import { defineElement } from './widget';

/** The honest filter's colour and the diagonal-only one's (theme.ts). */
const HONEST: ColourName = 'est';
const ABLATED: ColourName = 'corr';
/** The most laps whose ends play offers to stop at (the run's `laps` may be more). */
const MAX_STOP_LAPS = 6;

type Trail = { x: number[]; y: number[] };

export class EkfLoopLab extends SteppedLabWidget<LoopLabView, LoopFrame, LoopLabRuns> {
  static spec = LOOP_LAB;
  private trueTrail: Trail = { x: [], y: [] };
  /** The estimate's trail, cut where one step moved it further than driving can: a
   * re-sighting's correction (the loop closing) is drawn as a dashed jump, not a path. */
  private estTrails: Trail[] = [];
  private jumps: [number, number, number, number][] = [];
  /** The box around everything the estimate has drawn (trail and landmarks), grown in
   * half metres: the map keeps it in view. */
  private extent: Bounds | null = null;
  private sigmaSeries: [number[], number[]] = [[], []];
  private chart: uPlot | null = null;
  private lastCorrDraw = 0;

  /** The pool's words for a fault; the retry names the button once it shows the count. */
  private readonly poolWords = { name: 'The seed pool', retry: 'Press Pool seeds to try again.' };
  private readonly poolJob = new CellPool(this.poolWords);
  private pool: SeedPoolResult | null = null;
  private poolChart: uPlot | null = null;
  /** Seeds and laps the package's SeedPool runs by default (read from an empty pool). */
  private poolPlan = { seeds: 0, laps: 0 };
  /** What the chapter prints about one lap (the package's), once the module is loaded. */
  private chapter: ChapterNumbers | null = null;

  private ui = {
    ablate: this.flagBox('Diagonal only (cut the correlations)'),
    /** A checkbox per lap end play can stop at, one per lap of the run (`laps`). */
    stops: [] as { wrap: HTMLLabelElement; input: HTMLInputElement; lap: number }[],
    stopGroup: h('div', { class: 'controls stops', role: 'group', 'aria-label': 'Stop at the end of a lap' }),
    map: h('canvas', { class: 'view', role: 'img', 'aria-label': 'map: true and estimated robot and beacons' }),
    heat: h('canvas', { class: 'view', role: 'img', 'aria-label': 'heatmap of the correlation matrix of Σ, blocks labelled pose and landmark numbers' }),
    bar: h('canvas', { class: 'view bar', 'aria-hidden': 'true' }),
    readouts: h('div', { class: 'readouts' }),
    chart: h('div', { class: 'chart', role: 'img', 'aria-label': 'pose σ over time' }),
    poolRun: h('button', { type: 'button' }, 'Pool seeds'),
    poolLap: named(choice(['1', 'lap 1']), 'Pool at the end of lap'),
    poolProgress: h('progress', { max: 1, value: 0, 'aria-label': 'pool progress' }),
    poolStatus: this.status(h('span', { class: 'note' })),
    poolChart: h('div', { class: 'pool-plot', role: 'img', 'aria-label': 'claimed map σ against actual map RMSE, a point per world, honest and diagonal-only' }),
    poolLegend: h('div', { class: 'legend' }),
    poolHover: h('div', { class: 'hover' }),
    poolReadouts: h('div', { class: 'readouts pool-readouts' }),
  };

  /** A checkbox in a label; `name` is its accessible name when the label shows less. */
  private flagBox(text: string, name?: string, checked = false): { wrap: HTMLLabelElement; input: HTMLInputElement } {
    const input = h('input', { type: 'checkbox', checked, 'aria-label': name });
    return { wrap: h('label', {}, input, text), input };
  }

  protected css(): string {
    return `${chartCss}
      ${sizeCss('map', 'chart')}
      .heatwrap { flex: 0 1 260px; min-width: 180px; }
      .heatwrap .bar, .heatwrap .scale { margin-left: ${HEATMAP_GUTTER}px; width: calc(100% - ${HEATMAP_GUTTER}px); }
      .scale { display: flex; justify-content: space-between; font-size: 11px; color: var(--_muted); }
      .chart { margin-top: 2px; }
      .stops { display: inline-flex; flex-wrap: wrap; gap: 4px 10px; align-items: center; }
      .pool { margin-top: 14px; border-top: 1px solid var(--_rule); padding-top: 4px; }
      .pool-readouts div { white-space: normal; }
      .sw.ring { border: 1.5px solid var(--_truth); border-radius: 50%; background: transparent; }
      .chapter { color: var(--_muted); }`;
  }

  protected layout(transport: HTMLElement[]): Node[] {
    const u = this.ui;
    return [
      this.heading('Loop lab — one Gaussian over robot and map'),
      h('div', { class: 'controls' }, ...transport, u.ablate.wrap),
      u.stopGroup,
      h(
        'div',
        { class: 'panes' },
        h('div', { class: 'pane' }, this.stage(u.map), mapLegend()),
        h(
          'div',
          { class: 'pane heatwrap' },
          u.heat,
          u.bar,
          h('div', { class: 'scale' }, h('span', {}, '−1'), h('span', {}, 'correlation'), h('span', {}, '+1')),
          h('p', { class: 'note' }, 'Rows and columns: the pose (x, y, θ), then each landmark (x, y) in order of birth, numbered as the beacons on the map.'),
        ),
      ),
      u.readouts,
      this.heading('Pose σ over time', 'chart-title'),
      u.chart,
      h('div', { class: 'legend' }, swatch(css(HONEST), 'line', 'pose σ = √((σx² + σy²)/2)'), swatch(css('line-soft'), 'line', 'dashed: a lap’s end')),
      h(
        'div',
        { class: 'pool' },
        this.heading('Many seeds: claimed σ against actual error', 'chart-title'),
        h('div', { class: 'controls' }, u.poolRun, h('label', {}, 'at the end of', u.poolLap), u.poolProgress, u.poolStatus),
        u.poolChart,
        u.poolLegend,
        u.poolHover,
        u.poolReadouts,
        h(
          'p',
          { class: 'note' },
          'Each seed is another world: its own true start and its own noise, driven once with the full Σ and once with the ablation. ' +
            'Pooled as the figure table’s F1: the claimed σ and the error are each the root mean square over the seeds. ' +
            'A point on y = x is a filter whose error is what it claims; above it, a filter surer than it should be.',
        ),
      ),
    ];
  }

  protected readSettings(): void {
    this.ui.ablate.input.checked = this.flag('diagonal-only');
  }

  /** The ablated run is replayed to the current step, so the two readouts compare one
   * world with and without the threads. */
  protected settingControls(): HTMLInputElement[] {
    return [this.ui.ablate.input];
  }

  protected newWorld(name: string): boolean {
    return name !== 'diagonal-only';
  }

  protected packageSeed(ekf: Ekf): number {
    return ekf.defaultLoopSeed();
  }

  /** One stop per lap of the run (up to MAX_STOP_LAPS), each on by default: exercise 4
   * reads its numbers at the end of lap 1 and of lap 2. A box kept keeps its state. */
  private layoutStops(): void {
    const u = this.ui;
    const laps = Math.min(MAX_STOP_LAPS, Math.max(1, Math.floor(this.num('laps'))));
    const was = new Map(u.stops.map((s) => [s.lap, s.input.checked]));
    u.stops = Array.from({ length: laps }, (_, i) => {
      const lap = i + 1;
      const box = this.flagBox(`lap ${lap}`, `Stop at the end of lap ${lap}`, was.get(lap) ?? true);
      box.input.addEventListener('change', () => this.setData({ 'pause-steps': this.pauseSteps().join(',') }));
      return { ...box, lap };
    });
    u.stopGroup.replaceChildren('Stop at the end of', ...u.stops.map((s) => s.wrap));
    this.setData({ 'pause-steps': this.pauseSteps().join(',') });
  }

  protected lapsChanged(): void {
    this.layoutStops();
  }

  protected pauseSteps(): number[] {
    return this.ui.stops.filter((s) => s.input.checked).map((s) => s.lap * this.stepsPerLap);
  }

  protected async start(): Promise<void> {
    const u = this.ui;
    u.poolRun.disabled = true;
    u.poolRun.addEventListener('click', () => this.runPool());
    u.poolLap.addEventListener('change', () => this.plotPool());
    this.layoutStops();
    await super.start();
    const ekf = await initWasm();
    this.chapter = ekf.chapterNumbers();
    // What the package's pool runs by default (its runs module is fetched only when a
    // pool is run).
    this.poolPlan = ekf.runDefaults().seedPool;
    u.poolRun.textContent = `Pool ${this.poolPlan.seeds} seeds`;
    this.poolWords.retry = `Press ${u.poolRun.textContent} to try again.`;
    u.poolLap.replaceChildren(...Array.from({ length: this.poolPlan.laps }, (_, i) => h('option', { value: i + 1 }, `lap ${i + 1}`)));
    u.poolRun.disabled = false;
    this.setData({ 'default-seed': ekf.defaultLoopSeed() });
  }

  protected createLab(ekf: Ekf): LoopLabView {
    return new LoopLabView(ekf, { seed: this.worldSeed, loopLength: this.straightLength, diagonalOnly: this.ui.ablate.input.checked });
  }

  protected inUse(name: string): AttributeValue | undefined {
    return name === 'diagonal-only' ? this.ui.ablate.input.checked : super.inUse(name);
  }

  protected settings(): LoopLabSettings {
    return { seed: this.worldSeed, straightLengthM: this.straightLength, diagonalOnly: this.ui.ablate.input.checked };
  }

  protected lapReadouts(f: LoopFrame): LoopLapReadouts {
    return { claimedSigmaM: f.claimedSigma, mapRmseM: f.mapRmse, ratio: f.mapRmse / f.claimedSigma, poseSigmaM: f.poseSigma, landmarkCount: f.landmarkCount };
  }

  protected settled(): void {
    this.setData({ 'diagonal-only': this.ui.ablate.input.checked, 'pause-steps': this.pauseSteps().join(',') });
    // The pool drawn belongs to the world of the lab's loop length, and rings its seed.
    if (this.pool && this.pool.perSeed.length && this.poolWorld !== this.straightLength && !this.poolJob.running) this.runPool();
    else this.plotPool();
  }

  /** The chapter's numbers for the filter on show (honest or diagonal-only). */
  private printed(): PrintedClaim | null {
    return this.chapter && (this.ui.ablate.input.checked ? this.chapter.ablated : this.chapter.honest);
  }

  /** " (the chapter: …)" after one of the lap's numbers, at the end of lap 1, where the
   * chapter reads its numbers off; nothing elsewhere. */
  private besideChapter(f: LoopFrame, pick: (c: PrintedClaim) => number, show: (v: number) => string): string {
    const c = this.printed();
    return c && f.step === this.stepsPerLap ? ` (the chapter: ${show(pick(c))})` : '';
  }

  /** The lap's claim and error, each with the chapter's beside it at the end of lap 1. */
  private claimAndError(f: LoopFrame): string {
    return (
      `claimed map σ ${metres(f.claimedSigma)}${this.besideChapter(f, (c) => c.claimedSigmaM.chapter, metres)}, ` +
      `actual map error ${metres(f.mapRmse)}${this.besideChapter(f, (c) => c.mapRmseM.chapter, metres)}`
    );
  }

  protected lapSummary(f: LoopFrame, lap: number): string {
    return `Lap ${lap} done at step ${f.step}: ${this.claimAndError(f)}, pose σ ${metres(f.poseSigma)}.`;
  }

  protected replaySummary(f: LoopFrame): string {
    const which = this.ui.ablate.input.checked ? 'Diagonal only (the ablation)' : 'Full Σ';
    return `${which}: ${this.claimAndError(f)}, pose σ ${metres(f.poseSigma)}.`;
  }

  protected clear(): void {
    this.trueTrail = { x: [], y: [] };
    this.estTrails = [];
    this.jumps = [];
    this.extent = null;
    this.sigmaSeries = [[], []];
  }

  protected record(f: LoopFrame): void {
    this.trueTrail.x.push(f.truth.x);
    this.trueTrail.y.push(f.truth.y);
    const world = this.lab!.world;
    // One step drives perimeter / stepsPerLap metres; five of them is no driving.
    const jump = (5 * world.perimeterM) / world.stepsPerLap;
    const trail = this.estTrails[this.estTrails.length - 1];
    const n = trail?.x.length ?? 0;
    if (!trail || Math.hypot(f.pose.x - trail.x[n - 1], f.pose.y - trail.y[n - 1]) > jump) {
      if (trail) this.jumps.push([trail.x[n - 1], trail.y[n - 1], f.pose.x, f.pose.y]);
      this.estTrails.push({ x: [f.pose.x], y: [f.pose.y] });
    } else {
      trail.x.push(f.pose.x);
      trail.y.push(f.pose.y);
    }
    this.grow(f.pose.x, f.pose.y);
    this.sigmaSeries[0].push(f.step);
    this.sigmaSeries[1].push(100 * f.poseSigma);
  }

  /** Grows the estimate's box to hold (x, y), in steps of half a metre. */
  private grow(x: number, y: number): void {
    const lo = (v: number) => Math.floor(v * 2) / 2;
    const hi = (v: number) => Math.ceil(v * 2) / 2;
    const e = this.extent;
    if (!e) this.extent = { xmin: lo(x), xmax: hi(x), ymin: lo(y), ymax: hi(y) };
    else {
      e.xmin = Math.min(e.xmin, lo(x));
      e.xmax = Math.max(e.xmax, hi(x));
      e.ymin = Math.min(e.ymin, lo(y));
      e.ymax = Math.max(e.ymax, hi(y));
    }
  }

  protected draw(full: boolean): void {
    const f = this.frame;
    if (!f || !this.lab) return;
    this.drawMap(f);
    // The heatmap is the only O(N²) read per frame; while playing it refreshes at 10 Hz.
    const now = performance.now();
    if (full || now - this.lastCorrDraw > 100) {
      const c = this.lab.correlation();
      heatmap(this.ui.heat, c.data, c.dim, this.theme, Array.from(c.ids, beaconNumber));
      colourBar(this.ui.bar, this.theme);
      this.lastCorrDraw = now;
    }
    this.readouts(f);
    this.drawChart();
    // The base redraws in full when the element's size changes.
    if (full) fitChart(this.poolChart, this.ui.poolChart, this.chartHeight(280));
  }

  private drawMap(f: LoopFrame): void {
    for (const m of f.landmarks) this.grow(m.x, m.y);
    const { ctx, v, world } = this.lapMap(this.ui.map, 0.8, this.extent ?? undefined);
    const th = this.theme;
    strokeTrail(ctx, v, this.trueTrail, th.c('truth', 0.35));
    for (const t of this.estTrails) strokeTrail(ctx, v, t, th.c(HONEST, 0.45));
    for (const [x0, y0, x1, y1] of this.jumps) strokeTrail(ctx, v, { x: [x0, x1], y: [y0, y1] }, th.c(HONEST, 0.7), 1, [3, 3]);

    // True beacons: black squares, numbered as the heatmap's landmark blocks.
    ctx.fillStyle = th.c('truth');
    ctx.font = '10px system-ui, sans-serif';
    ctx.textAlign = 'left';
    ctx.textBaseline = 'bottom';
    world.beacons.forEach(([bx, by], j) => {
      ctx.fillRect(v.x(bx) - 3.5, v.y(by) - 3.5, 7, 7);
      beaconLabel(ctx, v, bx, by, beaconNumber(j));
    });
    // Estimated landmarks with their 95% ellipses; measured this step in orange.
    const k = this.ekf.chi2Quantile(2, ELLIPSE_PROBABILITY);
    const seen = new Set(f.seen);
    for (const m of f.landmarks) {
      const hot = seen.has(m.id);
      ellipsePath(ctx, v, m.x, m.y, m.cxx, m.cxy, m.cyy, k);
      ctx.fillStyle = hot ? th.c(ABLATED, 0.12) : th.c(HONEST, 0.1);
      ctx.fill();
      ctx.strokeStyle = hot ? th.c('corr') : th.c('est');
      ctx.lineWidth = 1.2;
      ctx.stroke();
      ctx.beginPath();
      ctx.arc(v.x(m.x), v.y(m.y), 2.5, 0, 2 * Math.PI);
      ctx.fillStyle = ctx.strokeStyle;
      ctx.fill();
      if (hot) {
        ctx.beginPath();
        ctx.moveTo(v.x(f.pose.x), v.y(f.pose.y));
        ctx.lineTo(v.x(m.x), v.y(m.y));
        ctx.strokeStyle = th.c('corr', 0.5);
        ctx.lineWidth = 1;
        ctx.stroke();
      }
    }
    poseMarks(ctx, v, f, k, th, th.c(HONEST, 0.18));
  }

  private readouts(f: LoopFrame): void {
    // Before the first landmark there is no map to be sure or wrong about: "—", not 0.
    const mapped = f.landmarkCount > 0;
    const map = (v: number) => (mapped ? metres(v) : '—');
    const ratio = mapped ? f.mapRmse / f.claimedSigma : NaN;
    const lapEnd = f.step > 0 && f.step % this.stepsPerLap === 0 ? f.step / this.stepsPerLap : 0;
    // The chapter reads its numbers off after one lap: there, and only there, they sit
    // beside ours.
    const atLap1 = f.step === this.stepsPerLap;
    const shown = this.printed();
    const c = atLap1 ? shown : null;
    const lap = atLap1 ? this.chapter?.lapSteps.chapter : undefined;
    const chapter = (v: string) => h('span', { class: 'chapter' }, ` · chapter ${v}`);
    const times = (v: number) => `${v.toFixed(v < 10 ? 2 : 1)}×`;
    // The chapter's length in the unit ours is shown in, so that the two read side by side.
    const sameUnit = (v: number) => (mapped ? inUnitOf(v, f.claimedSigma) : metres(v));
    this.setData({
      step: f.step,
      'claimed-sigma': f.claimedSigma,
      'map-rmse': f.mapRmse,
      'pose-sigma': f.poseSigma,
      ratio,
      'lap-end': lapEnd,
      ...(this.chapter && shown
        ? {
            'chapter-claimed-sigma': shown.claimedSigmaM.chapter,
            'chapter-map-rmse': shown.mapRmseM.chapter,
            'chapter-ratio': shown.ratio.chapter,
            'chapter-lap-steps': this.chapter.lapSteps.chapter,
          }
        : {}),
    });
    this.ui.readouts.replaceChildren(
      h('div', {}, 'step ', h('b', {}, `${f.step}`), lapEnd ? ` (end of lap ${lapEnd})` : ` (lap ${Math.max(0, f.laps).toFixed(2)})`, ...(lap !== undefined ? [chapter(`${lap}`)] : [])),
      h('div', {}, 'landmarks ', h('b', {}, `${f.landmarkCount}`), ` · dim Σ ${f.dim}`),
      h('div', {}, 'claimed map σ ', h('b', {}, map(f.claimedSigma)), ...(c ? [chapter(sameUnit(c.claimedSigmaM.chapter))] : [])),
      h('div', {}, 'actual map RMSE ', h('b', {}, map(f.mapRmse)), ...(c ? [chapter(metres(c.mapRmseM.chapter))] : [])),
      h('div', {}, 'RMSE / claimed ', h('b', {}, Number.isFinite(ratio) ? times(ratio) : '—'), ...(c ? [chapter(times(c.ratio.chapter))] : [])),
      h('div', {}, 'pose σ ', h('b', {}, metres(f.poseSigma))),
      ...(atLap1 && mapped ? this.outOfReach(f.claimedSigma, ratio) : []),
    );
  }

  /** Where the diagonal-only filter's lap-1 numbers fall short of the ranges the chapter's
   * own words stand for (the package's `ablatedAsPrinted`), one sentence that says so:
   * the calibrated apartment reaches the lesson, not the printed numbers. */
  private outOfReach(claim: number, ratio: number): HTMLElement[] {
    const p = this.chapter?.ablatedAsPrinted;
    if (!p || !this.ui.ablate.input.checked) return [];
    const claimOut = claim > p.claimedSigmaM.hi;
    const ratioOut = ratio < p.ratio.lo;
    if (!claimOut && !ratioOut) return [];
    const c = p.claimedSigmaM;
    // In the unit the readout shows our claim in, so that the two read side by side.
    const [scale, unit] = lengthUnit(claim);
    const short = (v: number) => String(Number((v * scale).toFixed(1)));
    const printed = [
      claimOut ? `a claim of about ${short(c.chapter)} ${unit}${chapterOwn(c.chapter, unit)}` : '',
      ratioOut ? `“a hundredfold lie” (${p.ratio.chapter.toFixed(0)}×)` : '',
    ].filter(Boolean);
    return [
      h(
        'p',
        { class: 'note' },
        `The chapter prints ${printed.join(' and ')}. This page’s apartment is calibrated to keep the honest filter’s ` +
          `numbers, and no such apartment takes the diagonal-only filter that far. The lesson is the same: its map is ` +
          `wrong by ${ratio.toFixed(1)}× what it claims.`,
      ),
    ];
  }

  private drawChart(): void {
    if (!this.chart) {
      const lapEnds = (u: uPlot) => {
        const ctx = u.ctx;
        const { top, height } = u.bbox;
        ctx.save();
        ctx.strokeStyle = this.theme.c('line-soft');
        ctx.setLineDash([4, 3]);
        ctx.lineWidth = devicePixelRatio;
        const max = u.scales.x.max ?? 0;
        for (let s = this.stepsPerLap; s <= max; s += this.stepsPerLap) {
          const x = Math.round(u.valToPos(s, 'x', true));
          ctx.beginPath();
          ctx.moveTo(x, top);
          ctx.lineTo(x, top + height);
          ctx.stroke();
        }
        ctx.restore();
      };
      this.chart = new uPlot(
        {
          width: chartWidth(this.ui.chart, 200, 300),
          height: this.chartHeight(160),
          scales: { x: { time: false }, y: { range: (_u, _min, max) => [0, max > 0 ? max * 1.08 : 1] } },
          axes: [
            axis(this.theme, `step (${this.lab?.world.dt ?? 0.1} s each)`, { splits: (min, max) => linearTicks(min, max, 5) }),
            axis(this.theme, 'pose σ (cm)', { size: 44, splits: (min, max) => linearTicks(min, max, 4) }),
          ],
          series: [{ label: 'step' }, { label: 'pose σ', stroke: this.theme.c(HONEST), width: 1.5 }],
          legend: { show: false },
          cursor: { show: false },
          hooks: { draw: [lapEnds] },
        },
        this.sigmaSeries,
        this.ui.chart,
      );
    } else {
      fitChart(this.chart, this.ui.chart, this.chartHeight(160), 200, 300);
      this.chart.setData(this.sigmaSeries);
    }
  }

  // ---------------------------------------------------------------- the seed pool

  /** The loop length the pool on show was run at. */
  private poolWorld = 0;

  private runPool(): void {
    const u = this.ui;
    const straightLengthM = this.straightLength;
    this.clearFault();
    this.runStop('seedPool', 'a new pool started');
    u.poolRun.disabled = true;
    u.poolProgress.value = 0;
    u.poolStatus.textContent = `running ${this.poolPlan.seeds} seeds, honest and diagonal-only…`;
    this.runStart('seedPool');
    const config = { straightLengthM };
    const seeds = this.poolPlan.seeds;
    const clock = redrawClock(true);
    this.poolJob.start(
      'runs',
      [{ merge: (runs) => new runs.SeedPoolMerge(config), share: 'SeedPoolShare', args: () => [config] }],
      this.num('workers'),
      {
        progress: (fraction) => {
          u.poolProgress.value = fraction;
          this.runProgress('seedPool', fraction);
        },
        merged: (_, [merge]) => {
          if (clock.due()) u.poolStatus.textContent = `running: ${merge.result().perSeed.length} of ${seeds} seeds done…`;
        },
        done: ([merge], pool) => {
          const result = merge.result();
          this.pool = result;
          this.poolWorld = straightLengthM;
          u.poolRun.disabled = false;
          u.poolProgress.value = 1;
          const secs = this.runDone('seedPool', result, pool);
          u.poolStatus.textContent = `${result.perSeed.length} seeds of a ${straightLengthM} m loop in ${secs.toFixed(1)} s ${onWorkers(pool.workers)}`;
          this.plotPool();
          this.setData({ 'pool-straight-length-m': straightLengthM });
          const p = result.pooled[Number(u.poolLap.value) - 1];
          if (p)
            this.announce(
              `Seed pool done: over ${p.seeds} seeds at the end of lap ${p.lap}, the honest filter's error is ${p.honest.ratio.toFixed(2)} times its claim, the diagonal-only filter's ${p.ablated.ratio.toFixed(1)} times.`,
            );
        },
        error: (e) => {
          u.poolRun.disabled = false;
          u.poolProgress.value = 0;
          this.fail(e, { keep: [u.poolRun], todo: this.poolWords.retry, run: 'seedPool' });
        },
      },
    );
  }

  protected halt(): void {
    super.halt();
    this.poolJob.stop();
  }

  protected themeChanged(): void {
    this.chart?.destroy();
    this.chart = null;
    this.draw(true);
    this.plotPool();
  }

  protected suspend(): void {
    super.suspend();
    if (this.poolJob.running) {
      this.poolJob.stop();
      this.ui.poolRun.disabled = false;
      this.ui.poolStatus.textContent = 'stopped: the lab left the page';
      this.runStop('seedPool', 'the element left the page');
    }
  }

  /** Draws the pool at the chosen lap's end: a point per seed and filter, claimed σ
   * against actual RMSE (cm, log axes), the lab's own seed ringed, y = x and y = 10x. */
  private plotPool(): void {
    const r = this.pool;
    const u = this.ui;
    if (!r || !r.perSeed.length) return;
    const lap = Number(u.poolLap.value);
    const pooled = r.pooled[lap - 1];
    const rows = r.perSeed.map((s) => ({ seed: s.seed, e: s.laps[lap - 1] })).filter((s) => s.e);
    const cm = (v: number) => 100 * v;
    const all = rows.flatMap(({ e }) => [e.honest.claimedSigmaM, e.honest.mapRmseM, e.ablated.claimedSigmaM, e.ablated.mapRmseM].map(cm));
    const lo = snap125(Math.min(...all) / 1.15, false);
    const hi = snap125(Math.max(...all) * 1.15, true);
    // One x grid for uPlot: every point's claimed σ, and the axis ends for the lines.
    const xs = [...new Set([lo, hi, ...rows.flatMap(({ e }) => [cm(e.honest.claimedSigmaM), cm(e.ablated.claimedSigmaM)])])].sort((a, b) => a - b);
    const at = new Map(xs.map((x, i) => [x, i]));
    const column = () => xs.map((): number | null => null);
    const honest = column();
    const ablated = column();
    const mine = column();
    const who: (string | null)[] = xs.map(() => null);
    const seed = this.worldSeed;
    for (const { seed: s, e } of rows) {
      for (const [filter, c, col] of [
        ['honest', e.honest, honest],
        ['diagonal only', e.ablated, ablated],
      ] as const) {
        const i = at.get(cm(c.claimedSigmaM))!;
        col[i] = cm(c.mapRmseM);
        who[i] = `seed ${s}, ${filter}: claims ${metres(c.claimedSigmaM)}, is off by ${metres(c.mapRmseM)} (${c.ratio.toFixed(2)}×)`;
        if (s === seed) mine[i] = cm(c.mapRmseM);
      }
    }
    const line = (k: number) => xs.map((x) => (x === lo || x === hi ? k * x : null));
    const data: uPlot.AlignedData = [xs, honest, ablated, mine, line(1), line(10)];
    const ticks = (min: number, max: number) => logTicks(min, max);
    const th = this.theme;
    const dot = (colour: string): uPlot.Series => ({ stroke: colour, paths: () => null, points: { show: true, size: 7, fill: colour, stroke: colour } });
    const opts: uPlot.Options = {
      width: chartWidth(u.poolChart),
      height: this.chartHeight(280),
      scales: { x: { time: false, distr: 3, range: [lo, hi] }, y: { distr: 3, range: [lo, hi] } },
      axes: [axis(th, 'claimed map σ (cm)', { splits: ticks }), axis(th, 'actual map RMSE (cm)', { size: 44, splits: ticks })],
      series: [
        { label: 'claimed σ' },
        { label: 'honest', ...dot(th.c(HONEST)) },
        { label: 'diagonal only', ...dot(th.c(ABLATED)) },
        { label: `seed ${seed}`, stroke: th.c('truth'), paths: () => null, points: { show: true, size: 13, width: 1.5, stroke: th.c('truth'), fill: 'transparent' } },
        { label: 'y = x', stroke: th.c('line'), width: 1, spanGaps: true, points: { show: false } },
        { label: 'y = 10x', stroke: th.c('line-soft'), width: 1, dash: [4, 4], spanGaps: true, points: { show: false } },
      ],
      legend: { show: false },
      cursor: { drag: { x: false, y: false }, points: { show: false } },
      hooks: {
        setCursor: [
          (c) => {
            const i = c.cursor.idx;
            u.poolHover.textContent = i === null || i === undefined || !who[i] ? '' : who[i]!;
          },
        ],
      },
    };
    this.poolChart?.destroy();
    this.poolChart = new uPlot(opts, data, u.poolChart);
    const seeds = rows.map((s) => s.seed);
    u.poolLegend.replaceChildren(
      swatch(css(HONEST), 'box', 'honest filter, one seed'),
      swatch(css(ABLATED), 'box', 'diagonal only, the same seed'),
      ...(seeds.includes(seed) ? [h('span', {}, h('span', { class: 'sw ring' }), `ringed: seed ${seed}, the lab’s`)] : []),
      swatch(css('line'), 'line', 'y = x: the error is what it claims'),
      swatch(css('line-soft'), 'line', 'dashed: y = 10x'),
    );
    if (!pooled) return;
    const ratios = (pick: (e: (typeof rows)[number]['e']) => ClaimAndError) => rows.map(({ e }) => pick(e).ratio).sort((a, b) => a - b);
    const spread = (v: number[]) => `per seed ${v[0].toFixed(2)}–${v[v.length - 1].toFixed(2)}×`;
    const claim = (c: ClaimAndError, digits: number) => [
      'claims ',
      h('b', {}, metres(c.claimedSigmaM)),
      ', is off by ',
      h('b', {}, metres(c.mapRmseM)),
      ': RMSE / claimed ',
      h('b', {}, `${c.ratio.toFixed(digits)}×`),
    ];
    // After one lap, the chapter's claim, error and ratio beside the pool's.
    const printed = (p: PrintedClaim | undefined, digits: number) =>
      lap === 1 && p
        ? [h('span', { class: 'chapter' }, `; the chapter: claims ${metres(p.claimedSigmaM.chapter)}, off by ${metres(p.mapRmseM.chapter)}, ${p.ratio.chapter.toFixed(digits)}×`)]
        : [];
    u.poolReadouts.replaceChildren(
      h('div', {}, `Pooled over ${pooled.seeds} seeds at the end of lap ${lap} (step ${lap * r.stepsPerLap}):`),
      h('div', {}, h('span', { class: 'sw', style: `background:${css(HONEST)}` }), 'honest ', ...claim(pooled.honest, 2), ` (${spread(ratios((e) => e.honest))})`, ...printed(this.chapter?.honest, 1)),
      h('div', {}, h('span', { class: 'sw', style: `background:${css(ABLATED)}` }), 'diagonal only ', ...claim(pooled.ablated, 1), ` (${spread(ratios((e) => e.ablated))})`, ...printed(this.chapter?.ablated, 0)),
    );
    this.setData({
      'pool-lap': lap,
      'pool-seeds': pooled.seeds,
      'pool-honest-ratio': pooled.honest.ratio,
      'pool-ablated-ratio': pooled.ablated.ratio,
      'pool-honest-claimed': pooled.honest.claimedSigmaM,
      'pool-honest-rmse': pooled.honest.mapRmseM,
      'pool-ablated-claimed': pooled.ablated.claimedSigmaM,
      'pool-ablated-rmse': pooled.ablated.mapRmseM,
      // Per seed: [seed, honest claimed, honest RMSE, ablated claimed, ablated RMSE], m.
      'pool-per-seed': JSON.stringify(rows.map(({ seed: s, e }) => [s, e.honest.claimedSigmaM, e.honest.mapRmseM, e.ablated.claimedSigmaM, e.ablated.mapRmseM])),
    });
  }
}

/** A beacon's number beside its square, up and to the right. */
function beaconLabel(ctx: CanvasRenderingContext2D, v: Viewport, x: number, y: number, text: string): void {
  ctx.fillText(text, v.x(x) + 5, v.y(y) - 4);
}

function mapLegend(): HTMLElement {
  return legend(
    [css('truth'), 'truth (robot ▲, beacons ■ numbered)'],
    [css('est'), 'estimate with 95% ellipses; dashed: a correction’s jump'],
    [css('corr'), 'measured this step'],
  );
}

/** " (6 mm)": a length in the unit the chapter would print it in, when that is not `unit`. */
function chapterOwn(v: number, unit: string): string {
  const [scale, own] = lengthUnit(v);
  return own === unit ? '' : ` (${Number((v * scale).toFixed(1))} ${own})`;
}

defineElement(EkfLoopLab);
