// <ekf-poisoned-web>: w14.4. Unknown correspondences: the filter sees bare (r, φ) and
// associates by maximum likelihood with χ² gates; clutter, a mis-sized gate or no
// provisional list poison the map with duplicates and false landmarks.
//
// Attributes: POISONED_WEB in attributes.ts.
import type { Bounds, RunDefaults, Spread, World } from '../../pkg/ekf_slam.js';
import type { ClutterSweepResult, GateSweepResult } from '../../pkg/runs/ekf_slam_runs.js';
import type { Ekf } from './wasm';
import { POISONED_WEB, rangeOf, type AttributeValue } from './attributes';
import { PoisonedView, type PoisonedCounters, type PoisonedFrame, type PoisonedSettings, type WebEventLine } from './labs';
import { h, slider, checkbox, choice, legend, beaconNumber, progressText } from './ui';
import { SteppedLabWidget } from './stepped';
import { ellipsePath, strokeTrail, poseMarks, ELLIPSE_PROBABILITY } from './draw';
import { SweepChart, type Curve } from './sweep-chart';
import { CellPool, onWorkers, redrawClock, type PoolStats } from './pool';
import { explain } from './faults';
import type { PoisonedCounters as LapCounters, PoisonedWebRuns, PoisonedWebSettings } from './api-types';
import { defineElement } from './widget';
import { css, sizeCss, type ColourName } from './theme';

/** A gate's P(χ²(2) ≤ γ) (the package's `gateProbability`) as a percentage with the
 * digits that tell gates apart (99.995% is not 100.0%). */
/** P as a percentage with the fewest decimals (at least one) that keep it short of 100 %. */
const percent = (ekf: Ekf, g: number) => {
  const p = 100 * ekf.gateProbability(g);
  let d = 1;
  while (d < 6 && p < 100 && p.toFixed(d) === (100).toFixed(d)) d++;
  return `${p.toFixed(d)}%`;
};

const DUPLICATE_COLOUR: ColourName = 'warn';
const WRONG_COLOUR: ColourName = 'anti';
const UNMAPPED_COLOUR: ColourName = 'cand';
const WITH_COLOUR: ColourName = 'est';
const WITHOUT_COLOUR: ColourName = 'corr';

/** What the counters mean, as the package defines them (`PoisonedSnapshot`). */
const DEFINITIONS =
  'A false landmark was born from clutter; a duplicate is a second (or third) live landmark born from the same ' +
  'beacon: a beacon mapped twice. An unmapped beacon has been detected, yet no live landmark was born from it: ' +
  'still on the provisional list, or taken for a neighbour’s landmark. All three count the map as it is now, so a ' +
  'duplicate the filter has since retired no longer counts (births beyond the beacons tell of those). A duplicate beside ' +
  'an unmapped beacon is a swap: the beacon was taken for its neighbour, and the neighbour mapped twice. A wrong association is a detection matched to a ' +
  'landmark born from another beacon or from clutter, counted once per detection: one beacon absorbed into its ' +
  'neighbour’s landmark adds one at every sighting after. All of these are judged by the detections’ true labels, ' +
  'which the filter never sees, not by where the landmarks sit: this filter’s map errors run at about twice the σ ' +
  'it claims, so a test against its own ellipses would call most of a correct map false.';

/** The log's newest lines on screen: a frame's worth of events many times over (the box
 * scrolls a dozen), few enough that redrawing them after a long replay lays out quickly. */
const LOG_LINES = 80;

type Association = NonNullable<PoisonedSettings['association']>;
const ASSOCIATIONS: readonly Association[] = ['individual', 'jcbb'];
const ASSOCIATION_NAME: Record<Association, string> = { individual: 'individual ML', jcbb: 'JCBB' };

/** A frame of the association the map shows, with the counters of the other one. */
interface PairedFrame extends PoisonedFrame {
  association: Association;
  /** Each association's counters after the same frames of the same world. */
  byAssociation: Record<Association, PoisonedCounters>;
}

/** The same world (seed, clutter, gate, list) under both associations, stepped together:
 * the map draws one, the counters show both side by side. */
class PairedView {
  private readonly labs: Record<Association, PoisonedView>;
  readonly world: World;

  constructor(
    ekf: Ekf,
    settings: PoisonedSettings,
    private readonly shown: Association,
  ) {
    const made: Partial<Record<Association, PoisonedView>> = {};
    try {
      for (const a of ASSOCIATIONS) made[a] = new PoisonedView(ekf, { ...settings, association: a });
    } catch (e) {
      for (const v of Object.values(made)) v.free();
      throw e;
    }
    this.labs = made as Record<Association, PoisonedView>;
    this.world = this.labs[shown].world;
  }

  /** Advances both k frames; only the shown one reads its map (`full`). */
  step(k: number, full: boolean): PairedFrame {
    const other = ASSOCIATIONS.find((a) => a !== this.shown)!;
    const f = this.labs[this.shown].step(k, full);
    const o = this.labs[other].step(k, false);
    return { ...f, association: this.shown, byAssociation: { [this.shown]: f.counters, [other]: o.counters } as Record<Association, PoisonedCounters> };
  }

  free(): void {
    for (const v of Object.values(this.labs)) v.free();
  }
}

export class EkfPoisonedWeb extends SteppedLabWidget<PairedView, PairedFrame, PoisonedWebRuns> {
  static spec = POISONED_WEB;
  private trail: { x: number[]; y: number[] } = { x: [], y: [] };
  /** The box, in half metres, of the estimated trail so far: the map keeps it in view (a
   * small gate lets the estimate drift off the lap). */
  private extent: Bounds | null = null;
  private log: WebEventLine[] = [];
  private candidateEvents = 0;

  private ui = {
    clutter: slider('Clutter', { ...rangeOf(POISONED_WEB, 'clutter-rate'), step: 0.01, value: 0.5, format: (v) => `${v.toFixed(2)} / step` }),
    gate: h('input', { type: 'number', ...rangeOf(POISONED_WEB, 'gate'), step: 'any' }),
    gateP: h('output'),
    // The package's gates (exercise 6's and the chapter's), filled in once it is loaded.
    presets: [] as HTMLButtonElement[],
    presetGroup: h('span', { role: 'group', 'aria-label': 'gate presets', class: 'gate' }),
    gateSweepSeeds: h('span'),
    chapterGate: h('span'),
    provisional: checkbox('Provisional list', true),
    association: choice(['individual', 'individual ML (the chapter’s)'], ['jcbb', 'JCBB (joint compatibility)']),
    counts: h('div', { class: 'counts' }),
    map: h('canvas', { class: 'view', role: 'img', 'aria-label': 'map: beacons, landmarks, candidates' }),
    counters: h('div', { class: 'readouts' }),
    log: h('pre', { class: 'log', tabindex: 0, role: 'log', 'aria-label': 'event log: what each feature became' }),
    gateSweep: {
      error: h('p', { class: 'sweep-error', role: 'alert', hidden: true }),
      run: h('button', { type: 'button' }, 'Sweep gates'),
      progress: h('progress', { max: 1, value: 0, 'aria-label': 'exercise 6 sweep progress' }),
      status: this.status(h('span', { class: 'note' })),
      chart: new SweepChart('duplicates and wrong associations against the gate: press Sweep gates to draw it'),
      summary: h('p', { class: 'summary' }),
      numbers: h('div', { class: 'scroll' }),
    },
    clutterSweep: {
      error: h('p', { class: 'sweep-error', role: 'alert', hidden: true }),
      run: h('button', { type: 'button' }, 'Sweep clutter'),
      progress: h('progress', { max: 1, value: 0, 'aria-label': 'exercise 7 sweep progress' }),
      status: this.status(h('span', { class: 'note' })),
      chart: new SweepChart('false landmarks against the clutter rate: press Sweep clutter to draw it'),
      summary: h('p', { class: 'summary' }),
      numbers: h('div', { class: 'scroll' }),
    },
  };

  private readonly gateJob = new CellPool({ name: 'The gate sweep', retry: 'Press Sweep gates to try again.' });
  private readonly clutterJob = new CellPool({ name: 'The clutter sweep', retry: 'Press Sweep clutter to try again.' });
  /** The gate the lab was built with (the field may hold a value being typed). */
  private labGate = NaN;
  /** The `gate` setting: its value, or null for the package's chapter gate. */
  private gateSetting: number | null = null;
  /** The package's chapter gate, gate presets and sweep seeds (`runDefaults()`), read when
   * the first lab is built; the controls that name them are filled then. */
  private defaults: RunDefaults | null = null;

  protected css(): string {
    return `${sizeCss('map', 'chart')}
      .wrong { color: var(--_warn); font-weight: 600; } .ev-born { color: var(--_est); } .ev-candidate { color: var(--_cand); }
      .ev-rejected { color: var(--_muted); } .ev-retired { color: var(--_half); }
      .gate { display: inline-flex; flex-wrap: wrap; gap: 4px 6px; align-items: center; }
      .gate input { width: 5em; }
      .gate input[aria-invalid=true] { outline: 2px solid var(--_warn); }
      .gate output { color: var(--_muted); font-size: 12px; min-width: 5.5em; }
      button.preset { min-height: 28px; padding: 2px 7px; font-variant-numeric: tabular-nums; }
      button.preset[aria-pressed=true] { background: var(--_tint); border-color: var(--_est); }
      .sweep > .sub { margin: 14px 0 4px; font-size: 14px; }
      .sweep { margin-top: 10px; padding-top: 6px; border-top: 1px solid var(--_rule); }
      .sweep .controls { margin: 4px 0 6px; }
      .summary { margin: 6px 0; max-width: 44em; }
      .sweep details { font-size: 13px; margin: 4px 0; }
      .sweep table { max-width: 640px; }
      .sweep th:first-child, .sweep td:first-child { text-align: left; }
      .readout { min-height: 2.8em; margin: 2px 0; }
      .defs { max-width: 46em; }
      .sweep-error { margin: 4px 0; padding: 6px 10px; border-left: 4px solid var(--_warn); background: var(--_alert-bg); }
      .sweep-error[hidden] { display: none; }
      .sweep-error strong { color: var(--_warn); }
      .sweep-error .detail { display: block; color: var(--_muted); font: 12px ui-monospace, Menlo, Consolas, monospace; }
      .counts table { width: auto; margin: 0 0 8px; }
      .counts th, .counts td { padding: 2px 8px; }
      .counts tbody th { text-align: left; font-weight: normal; }
      .counts .shown { background: var(--_tint); }`;
  }

  protected layout(transport: HTMLElement[]): Node[] {
    const u = this.ui;
    return [
      this.heading('Poisoned web — earning the correspondences'),
      h('div', { class: 'controls' }, ...transport),
      h(
        'div',
        { class: 'controls' },
        u.clutter.wrap,
        h(
          'span',
          { class: 'gate' },
          h('label', {}, 'Gate γ', u.gate),
          u.gateP,
          u.presetGroup,
        ),
        u.provisional.wrap,
        h('label', {}, 'Association', u.association),
      ),
      h(
        'div',
        { class: 'panes' },
        h('div', { class: 'pane' }, this.stage(u.map), mapLegend()),
        h('div', { class: 'pane', style: 'flex-basis: 260px' }, u.counters, u.counts, u.log),
      ),
      h(
        'p',
        { class: 'note' },
        'Changing a setting replays the same seed to the current step, so you compare one world under two settings.',
      ),
      h('p', { class: 'note defs' }, DEFINITIONS),
      this.sweepBlock(
        'Exercise 6: duplicates and wrong associations against the gate',
        u.gateSweep,
        'One seed is one draw of these counts, and seeds differ widely (the charts shade the quartiles over seeds around the mean). This sweep runs ',
        u.gateSweepSeeds,
        ' seeds at each of a range of gates, without clutter (as the exercise asks), under both associations: individual ML (solid) and JCBB (dashed).',
      ),
      this.sweepBlock(
        'Exercise 7: false landmarks against clutter, with and without the provisional list',
        u.clutterSweep,
        'Runs seeds at rising clutter rates, each with and without the provisional list, at the chapter’s gate γ = ',
        u.chapterGate,
        ' (whatever the field above says) and the association selected above, until the list stops helping — past the slider’s range if need be.',
      ),
    ];
  }

  private sweepBlock(title: string, s: (typeof this.ui)['gateSweep'], ...what: (Node | string)[]): HTMLElement {
    return h(
      'section',
      { class: 'sweep' },
      this.heading(title, 'sub'),
      h('div', { class: 'controls' }, s.run, s.progress, s.status),
      s.error,
      h('p', { class: 'note' }, ...what),
      s.chart.el,
      s.summary,
      s.numbers,
    );
  }

  protected readSettings(): void {
    const u = this.ui;
    u.clutter.input.value = String(this.num('clutter-rate'));
    u.clutter.input.dispatchEvent(new Event('input'));
    this.gateSetting = this.setting('gate') as number | null;
    if (this.defaults) this.showGate(this.gateSetting ?? this.defaults.chapterGate);
    u.provisional.input.checked = this.flag('provisional');
    u.association.value = this.text('association');
  }

  /** Puts γ in the field, its probability beside it, and marks the preset it equals. */
  private showGate(g: number): void {
    const u = this.ui;
    this.labGate = g;
    u.gate.value = String(g);
    u.gate.removeAttribute('aria-invalid');
    u.gateP.textContent = `P = ${percent(this.ekf, g)}`;
    u.presets.forEach((b, i) => b.setAttribute('aria-pressed', String(this.defaults?.gatePresets[i] === g)));
  }

  /** Reads the package's defaults once, fills the controls that name them, and shows the
   * gate setting (the chapter's when it leaves it to the package). */
  private useDefaults(ekf: Ekf): void {
    const d = (this.defaults = ekf.runDefaults());
    const u = this.ui;
    u.presets = d.gatePresets.map((g) => h('button', { type: 'button', class: 'preset', title: `γ = ${g}: P = ${percent(ekf, g)}` }, String(g)));
    u.presetGroup.append(...u.presets);
    u.gateSweepSeeds.textContent = String(d.gateSweep.seeds);
    u.chapterGate.textContent = String(d.chapterGate);
    this.showGate(this.gateSetting ?? d.chapterGate);
  }

  /** The gate field's value when it is one the lab takes, else null (and the field says so). */
  private typedGate(): number | null {
    const u = this.ui;
    const { min, max } = rangeOf(POISONED_WEB, 'gate');
    const g = u.gate.value.trim() === '' ? NaN : Number(u.gate.value);
    const ok = Number.isFinite(g) && g >= min && g <= max;
    u.gate.setAttribute('aria-invalid', String(!ok));
    u.gateP.textContent = ok ? `P = ${percent(this.ekf, g)}` : `γ takes ${min} … ${max}`;
    return ok ? g : null;
  }

  protected settingControls(): HTMLInputElement[] {
    const u = this.ui;
    return [u.clutter.input, u.provisional.input];
  }

  protected async start(): Promise<void> {
    await super.start();
    const u = this.ui;
    // A gate typed or picked replays the lab to the current step, like the other settings;
    // one the lab would refuse stays in the field, marked, and changes nothing.
    u.gate.addEventListener('input', () => this.typedGate());
    u.gate.addEventListener('change', () => {
      const g = this.typedGate();
      if (g !== null && g !== this.labGate) this.pickGate(g);
    });
    u.presets.forEach((b, i) => b.addEventListener('click', () => this.pickGate(this.defaults!.gatePresets[i])));
    u.association.addEventListener('change', () => this.reset(this.at));
    u.gateSweep.run.addEventListener('click', () => this.sweepGates());
    u.clutterSweep.run.addEventListener('click', () => this.sweepClutter());
  }

  private pickGate(g: number): void {
    this.showGate(g);
    this.reset(this.at);
  }

  protected halt(): void {
    super.halt();
    this.gateJob.stop();
    this.clutterJob.stop();
  }

  protected themeChanged(): void {
    this.draw(true);
    this.ui.gateSweep.chart.retheme(this.theme);
    this.ui.clutterSweep.chart.retheme(this.theme);
  }

  /** Off the page the sweeps stop where they are (the button starts them again). */
  protected suspend(): void {
    super.suspend();
    for (const [job, s, run] of [
      [this.gateJob, this.ui.gateSweep, 'gateSweep'],
      [this.clutterJob, this.ui.clutterSweep, 'clutterSweep'],
    ] as const) {
      if (!job.running) continue;
      job.stop();
      s.status.textContent = 'stopped: the widget left the page';
      this.runStop(run, 'the element left the page');
    }
  }

  // ---------------------------------------------------------------- exercise 6

  private sweepGates(): void {
    const s = this.ui.gateSweep;
    const base = { straightLengthM: this.straightLength, clutterRate: 0, provisional: true };
    this.sweepStarted('gateSweep', s);
    // Both associations on the same seeds and gates: individual ML first (the chapter's),
    // each its own merge; the pool hands out its cells first.
    const configs = ASSOCIATIONS.map((association) => ({ base: { ...base, association }, seeds: this.defaults!.gateSweep.seeds }));
    const gates = [0, 0];
    const clock = redrawClock(true);
    this.gateJob.start(
      'runs',
      configs.map((config) => ({ merge: (runs) => new runs.GateSweepMerge(config), share: 'GateSweepShare', args: () => [config] })),
      this.num('workers'),
      {
        progress: (fraction) => this.sweepProgress('gateSweep', s, fraction),
        merged: (_, merges) => {
          // Drawn when a gate more is in, JCBB's over the gates individual ML has.
          if (!clock.due()) return;
          const results = merges.map((m) => m.result());
          const n = results.map((r) => r.points.length);
          if (n.every((k, i) => k === gates[i])) return;
          n.forEach((k, i) => (gates[i] = k));
          if (results[0].points.length) this.drawGateSweep(results, false);
        },
        done: (merges, pool) => {
          const results = merges.map((m) => m.result());
          this.drawGateSweep(results, true);
          this.sweepDone('gateSweep', s, results, pool);
          const json = (r: GateSweepResult) =>
            JSON.stringify(
              Object.fromEntries(r.points.map((p) => [p.gate, { duplicates: p.duplicates.mean, unmapped: p.unmappedBeacons.mean, wrong: p.wrong.mean }])),
            );
          this.setData({
            'gate-sweep': json(results[0]),
            'gate-sweep-jcbb': json(results[1]),
            'gate-sweep-seeds': results[0].seeds,
            'gate-sweep-laps': results[0].laps,
          });
          this.announce(`Gate sweep done. ${s.summary.textContent}`);
        },
        error: (e) => this.sweepFailed('gateSweep', s, e),
      },
    );
  }

  private drawGateSweep(results: GateSweepResult[], done: boolean): void {
    const s = this.ui.gateSweep;
    const r = results[0];
    const pts = r.points;
    const jcbb = results[1]?.points ?? [];
    const x = pts.map((p) => p.gate);
    type P = (typeof pts)[number];
    // A JCBB curve is drawn over the gates individual ML has finished (null where it has not yet).
    const at = (i: number) => jcbb[i] ?? null;
    const band = (f: (p: P) => Spread, from: (i: number) => P | null) => ({
      lo: x.map((_, i) => (from(i) ? f(from(i)!).q1 : null)),
      hi: x.map((_, i) => (from(i) ? f(from(i)!).q3 : null)),
    });
    const mean = (f: (p: P) => Spread, from: (i: number) => P | null) => x.map((_, i) => (from(i) ? f(from(i)!).mean : null));
    const ind = (i: number) => pts[i];
    const curves: Curve[] = [
      { label: 'duplicates, individual ML (left axis)', colour: DUPLICATE_COLOUR, axis: 'left', y: mean((p) => p.duplicates, ind), band: band((p) => p.duplicates, ind) },
      { label: 'beacons unmapped, individual ML (left axis)', colour: UNMAPPED_COLOUR, axis: 'left', y: mean((p) => p.unmappedBeacons, ind) },
      { label: 'wrong associations, individual ML (right axis)', colour: WRONG_COLOUR, axis: 'right', y: mean((p) => p.wrong, ind), band: band((p) => p.wrong, ind) },
    ];
    if (jcbb.length)
      curves.push(
        { label: 'duplicates, JCBB', colour: DUPLICATE_COLOUR, axis: 'left', dashed: true, y: mean((p) => p.duplicates, at) },
        { label: 'wrong associations, JCBB', colour: WRONG_COLOUR, axis: 'right', dashed: true, y: mean((p) => p.wrong, at) },
      );
    const laps = `${r.laps} lap${r.laps === 1 ? '' : 's'}`;
    s.chart.draw({
      aria: `duplicates, unmapped beacons and wrong associations after ${laps} against the gate, mean of ${r.seeds} seeds`,
      x,
      xTitle: 'gate γ (χ²(2) value)',
      leftTitle: `duplicates, unmapped (${laps})`,
      rightTitle: `wrong associations in ${laps}`,
      curves,
      // The presets inside the swept range (exercise 6's 95 % gate and the chapter's).
      markers: this.defaults!.gatePresets.filter((g) => g > x[0] && g < x[x.length - 1]).map((g) => ({ x: g, label: percent(this.ekf, g).replace('.0%', '%') })),
      bandNote: `shaded: quartiles over the ${r.seeds} seeds`,
      idle: `Points are means over ${r.seeds} seeds. Point at one for its numbers.`,
      readout: (i) => {
        const p = pts[i];
        const j = jcbb[i];
        const one = (name: string, q: P) =>
          `${name}: duplicates ${spreadText(q.duplicates)}; beacons unmapped ${spreadText(q.unmappedBeacons)}; landmarks ${spreadText(q.landmarks)}; wrong associations ${spreadText(q.wrong)}`;
        return `γ = ${p.gate} (P = ${percent(this.ekf, p.gate)}). ${one('Individual ML', p)}.${j ? ` ${one('JCBB', j)}.` : ''}`;
      },
    }, this.theme, this.chartHeight(250));
    const cells = (q: P | undefined) =>
      q
        ? [q.duplicates.mean.toFixed(2), fmt(q.duplicates.median), q.unmappedBeacons.mean.toFixed(2), q.landmarks.mean.toFixed(2), q.wrong.mean.toFixed(1), fmt(q.wrong.median)]
        : ['', '', '', '', '', ''];
    const columns = ['duplicates: mean', 'median', 'unmapped: mean', 'landmarks: mean', 'wrong: mean', 'median'];
    s.numbers.replaceChildren(
      numbersTable(
        ['γ', 'P', ...columns, ...columns.map((c) => `JCBB ${c}`)],
        pts.map((p, i) => [String(p.gate), percent(this.ekf, p.gate), ...cells(p), ...cells(jcbb[i])]),
      ),
    );
    s.summary.textContent = done ? gateSummary(r, this.defaults?.gatePresets ?? [], results[1]) : '';
  }

  // ---------------------------------------------------------------- exercise 7

  private sweepClutter(): void {
    const s = this.ui.clutterSweep;
    const association = this.shownAssociation;
    const gate = this.defaults!.chapterGate;
    const base = { straightLengthM: this.straightLength, gate, association };
    const promotion = this.promotion(base);
    this.sweepStarted('clutterSweep', s);
    const config = { base };
    let rates = 0;
    const clock = redrawClock(true);
    this.clutterJob.start(
      'runs',
      [{ merge: (runs) => new runs.ClutterSweepMerge(config), share: 'ClutterSweepShare', args: () => [config] }],
      this.num('workers'),
      {
        progress: (fraction) => this.sweepProgress('clutterSweep', s, fraction),
        merged: (_, [merge]) => {
          if (!clock.due()) return;
          const r = merge.result();
          if (r.points.length === rates) return;
          rates = r.points.length;
          this.drawClutterSweep(r, association, promotion, false);
        },
        done: ([merge], pool) => {
          const r = merge.result();
          this.drawClutterSweep(r, association, promotion, true);
          this.sweepDone('clutterSweep', s, r, pool);
          this.setData({
            'clutter-sweep': JSON.stringify(
              Object.fromEntries(r.points.map((p) => [p.clutterRate, { with: p.with.mean, without: p.without.mean }])),
            ),
            'clutter-sweep-seeds': r.seeds,
            'clutter-sweep-steps': r.steps,
            'clutter-sweep-association': association,
            'clutter-sweep-gate': gate,
            'list-stops-helping-at': r.listStopsHelpingAt ?? 'none',
            'with-below-without': r.withBelowWithout,
          });
          this.announce(`Clutter sweep done. ${s.summary.textContent}`);
        },
        error: (e) => this.sweepFailed('clutterSweep', s, e),
      },
    );
  }

  /** How the sweep's filter promotes a candidate, read from a lab built with the sweep's
   * base config (every run of the sweep with the list on has this filter's association). */
  private promotion(base: { straightLengthM: number; gate: number; association: Association }): Promotion {
    const lab = new this.ekf.PoisonedWeb(base);
    try {
      const f = lab.filterCopy();
      try {
        const c = f.config();
        return { promoteAfter: c.promoteAfter, candidateWindow: c.candidateWindow };
      } finally {
        f.free();
      }
    } finally {
      lab.free();
    }
  }

  private drawClutterSweep(r: ClutterSweepResult, association: Association, promotion: Promotion, done: boolean): void {
    const s = this.ui.clutterSweep;
    const pts = r.points;
    const band = (f: (p: (typeof pts)[number]) => Spread) => ({ lo: pts.map((p) => f(p).q1), hi: pts.map((p) => f(p).q3) });
    const stop = r.listStopsHelpingAt;
    s.chart.draw({
      aria: `false landmarks after ${r.steps} steps against the clutter rate, with and without the provisional list, ${ASSOCIATION_NAME[association]}, mean of ${r.seeds} seeds`,
      x: pts.map((p) => p.clutterRate),
      xTitle: 'clutter rate (false detections per frame)',
      leftTitle: `false landmarks after ${r.steps} steps`,
      curves: [
        { label: 'without the provisional list', colour: WITHOUT_COLOUR, axis: 'left', y: pts.map((p) => p.without.mean), band: band((p) => p.without) },
        { label: 'with the provisional list', colour: WITH_COLOUR, axis: 'left', y: pts.map((p) => p.with.mean), band: band((p) => p.with) },
      ],
      markers: stop === undefined ? [] : [{ x: stop, label: `list stops helping: ${stop}` }],
      bandNote: `shaded: quartiles over the ${r.seeds} seeds`,
      idle: `Points are means over ${r.seeds} seeds. Point at one for its numbers.`,
      readout: (i) => {
        const p = pts[i];
        return `clutter ${p.clutterRate} per frame: with the list ${spreadText(p.with)}; without ${spreadText(p.without)}; ${ratioText(p.reduction)}.`;
      },
    }, this.theme, this.chartHeight(250));
    s.numbers.replaceChildren(
      numbersTable(
        ['clutter / frame', 'with: mean', 'median', 'without: mean', 'median', 'without ÷ with'],
        pts.map((p) => [
          String(p.clutterRate),
          p.with.mean.toFixed(1),
          fmt(p.with.median),
          p.without.mean.toFixed(1),
          fmt(p.without.median),
          Number.isFinite(p.reduction) ? p.reduction.toFixed(2) : p.reduction > 0 ? '∞' : '—',
        ]),
      ),
    );
    s.summary.textContent = done ? clutterSummary(r, `γ = ${this.defaults!.chapterGate}, ${ASSOCIATION_NAME[association]}`, promotion) : '';
  }

  // ---------------------------------------------------------------- a sweep's life

  private sweepStarted(run: keyof PoisonedWebRuns, s: (typeof this.ui)['gateSweep']): void {
    const attr = run === 'gateSweep' ? 'gate-sweep' : 'clutter-sweep';
    s.error.hidden = true;
    s.error.replaceChildren();
    this.removeAttribute(`data-${attr}-error`);
    s.progress.value = 0;
    s.status.textContent = 'starting…';
    s.summary.textContent = '';
    s.chart.clear();
    s.numbers.replaceChildren();
    this.removeAttribute(`data-${attr}`);
    this.runStop(run, 'a new sweep started');
    this.runStart(run);
    this.sweepT0[run] = performance.now();
  }

  /** When each sweep started (performance.now()), for its status line. */
  private readonly sweepT0: Record<keyof PoisonedWebRuns, number> = { gateSweep: 0, clutterSweep: 0 };

  private sweepProgress(run: keyof PoisonedWebRuns, s: (typeof this.ui)['gateSweep'], fraction: number): void {
    s.progress.value = fraction;
    const secs = (performance.now() - this.sweepT0[run]) / 1000;
    s.status.textContent = progressText(fraction, secs);
    this.runProgress(run, fraction);
  }

  private sweepDone<R extends keyof PoisonedWebRuns>(run: R, s: (typeof this.ui)['gateSweep'], result: PoisonedWebRuns[R], pool: PoolStats): void {
    const secs = this.runDone(run, result, pool);
    s.progress.value = 1;
    s.status.textContent = `done in ${secs.toFixed(1)} s ${onWorkers(pool.workers)}`;
  }

  /** A sweep that failed says so in its own section: the lab above it still works, so
   * nothing covers the map and no control is disabled; the sweep's button retries. */
  private sweepFailed(run: keyof PoisonedWebRuns, s: (typeof this.ui)['gateSweep'], e: unknown): void {
    const f = explain(e, run === 'gateSweep' ? 'Press Sweep gates to try again.' : 'Press Sweep clutter to try again.');
    s.progress.value = 0;
    s.status.textContent = '';
    s.error.replaceChildren(h('strong', {}, f.what), ' ', f.todo, h('span', { class: 'detail' }, f.detail));
    s.error.hidden = false;
    this.setData({ [`${run === 'gateSweep' ? 'gate-sweep' : 'clutter-sweep'}-error`]: f.detail });
    this.runFault(run, f);
  }

  /** Every setting, the seed too, replays to the current step. */
  protected newWorld(): boolean {
    return false;
  }

  protected createLab(ekf: Ekf): PairedView {
    if (!this.defaults) this.useDefaults(ekf);
    const u = this.ui;
    const settings = {
      seed: this.worldSeed,
      loopLength: this.straightLength,
      clutterRate: Number(u.clutter.input.value),
      gate: this.labGate,
      provisional: u.provisional.input.checked,
    };
    return new PairedView(ekf, settings, this.shownAssociation);
  }

  private get shownAssociation(): Association {
    return this.ui.association.value as Association;
  }

  protected inUse(name: string): AttributeValue | undefined {
    const u = this.ui;
    const values: Record<string, AttributeValue> = {
      'clutter-rate': Number(u.clutter.input.value),
      provisional: u.provisional.input.checked,
      association: this.shownAssociation,
    };
    // The gate is known once the package has given the chapter's (NaN before).
    if (Number.isFinite(this.labGate)) values.gate = this.labGate;
    return values[name] ?? super.inUse(name);
  }

  protected settings(): PoisonedWebSettings {
    const u = this.ui;
    return {
      seed: this.worldSeed,
      straightLengthM: this.straightLength,
      clutterRate: Number(u.clutter.input.value),
      gate: this.labGate,
      provisional: u.provisional.input.checked,
      association: this.shownAssociation,
    };
  }

  protected packageDefault(name: string): number | null {
    return name === 'gate' ? (this.defaults?.chapterGate ?? null) : super.packageDefault(name);
  }

  protected lapReadouts(f: PairedFrame): LapCounters {
    return f.counters;
  }

  protected settled(): void {
    const u = this.ui;
    this.setData({ clutter: u.clutter.input.value, gate: this.labGate, provisional: u.provisional.input.checked, association: this.shownAssociation });
  }

  protected lapSummary(f: PairedFrame, lap: number): string {
    return `Lap ${lap} done at step ${f.step}. ${countsSummary(f)}`;
  }

  protected replaySummary(f: PairedFrame): string {
    const u = this.ui;
    const list = u.provisional.input.checked ? 'provisional list on' : 'provisional list off';
    return `γ = ${this.labGate}, clutter ${u.clutter.input.value} per step, ${list}. ${countsSummary(f)}`;
  }

  protected clear(): void {
    this.trail = { x: [], y: [] };
    this.extent = null;
    this.log = [];
    this.candidateEvents = 0;
  }

  protected record(f: PairedFrame): void {
    this.trail.x.push(f.pose.x);
    this.trail.y.push(f.pose.y);
    this.extent = grow(this.extent, f.pose.x, f.pose.y);
    for (const e of f.events) {
      if (e.kind === 'candidate') this.candidateEvents++;
      this.log.push(e);
    }
    if (this.log.length > 2 * LOG_LINES) this.log.splice(0, this.log.length - LOG_LINES);
  }

  /** The map is cheap to redraw, so `full` changes nothing there. */
  protected draw(full: boolean): void {
    // A full redraw follows a resize too (the base's one observer): the sweeps' charts
    // follow the width (a no-op when it has not changed).
    if (full) {
      this.ui.gateSweep.chart.resize();
      this.ui.clutterSweep.chart.resize();
    }
    const f = this.frame;
    if (!f || !this.lab) return;
    this.drawMap(f);
    this.drawCounters(f);
    this.drawLog();
  }

  private drawMap(f: PairedFrame): void {
    // The trail and every live landmark stay in view, wherever a poisoned map puts them.
    let include = this.extent;
    for (const m of f.landmarks) include = grow(include, m.x, m.y);
    const { ctx, v, world } = this.lapMap(this.ui.map, 1.2, include ?? undefined);
    const th = this.theme;
    strokeTrail(ctx, v, this.trail, th.c('est', 0.35));

    // This step's detections, drawn from the estimated pose: beacons solid, clutter dashed.
    for (const d of f.detections) {
      const a = f.pose.theta + d.phi;
      ctx.beginPath();
      ctx.moveTo(v.x(f.pose.x), v.y(f.pose.y));
      ctx.lineTo(v.x(f.pose.x + d.r * Math.cos(a)), v.y(f.pose.y + d.r * Math.sin(a)));
      ctx.setLineDash(d.beacon === null ? [3, 3] : []);
      ctx.strokeStyle = d.beacon === null ? th.c('line-soft', 0.8) : th.c('corr', 0.55);
      ctx.stroke();
    }
    ctx.setLineDash([]);

    ctx.fillStyle = th.c('truth');
    ctx.font = '10px system-ui, sans-serif';
    world.beacons.forEach(([bx, by], i) => {
      ctx.fillRect(v.x(bx) - 3.5, v.y(by) - 3.5, 7, 7);
      ctx.fillText(beaconNumber(i), v.x(bx) + 5, v.y(by) - 5);
    });
    // A beacon detected but unmapped: a dashed teal square around it (taken for a
    // neighbour's landmark, or still a candidate).
    ctx.strokeStyle = th.c(UNMAPPED_COLOUR);
    ctx.lineWidth = 1.5;
    ctx.setLineDash([2, 2]);
    for (const b of f.unmapped) {
      const [bx, by] = world.beacons[b];
      ctx.strokeRect(v.x(bx) - 7, v.y(by) - 7, 14, 14);
    }
    ctx.setLineDash([]);

    // Candidates: hollow teal diamonds, the shadow map no update touches.
    ctx.strokeStyle = th.c('cand');
    ctx.lineWidth = 1.3;
    for (const cd of f.candidates) {
      const x = v.x(cd.x);
      const y = v.y(cd.y);
      ctx.beginPath();
      ctx.moveTo(x, y - 5);
      ctx.lineTo(x + 5, y);
      ctx.lineTo(x, y + 5);
      ctx.lineTo(x - 5, y);
      ctx.closePath();
      ctx.stroke();
    }

    // Live landmarks shaded by existence probability 1/(1 + e^−o).
    const k = this.ekf.chi2Quantile(2, ELLIPSE_PROBABILITY);
    for (const m of f.landmarks) {
      const p = 1 / (1 + Math.exp(-m.existence));
      ellipsePath(ctx, v, m.x, m.y, m.cxx, m.cxy, m.cyy, k);
      ctx.fillStyle = th.c('est', 0.08 + 0.5 * p);
      ctx.fill();
      ctx.strokeStyle = th.c(m.falseLandmark ? 'false-mark' : m.duplicate ? 'warn' : 'est');
      ctx.lineWidth = m.falseLandmark || m.duplicate ? 2.2 : 1;
      ctx.stroke();
      const x = v.x(m.x);
      const y = v.y(m.y);
      if (m.falseLandmark) {
        ctx.beginPath();
        ctx.moveTo(x - 5, y - 5);
        ctx.lineTo(x + 5, y + 5);
        ctx.moveTo(x + 5, y - 5);
        ctx.lineTo(x - 5, y + 5);
        ctx.stroke();
      } else if (m.duplicate) {
        ctx.beginPath();
        ctx.arc(x, y, 7, 0, 2 * Math.PI);
        ctx.stroke();
      }
    }
    poseMarks(ctx, v, f, k, th);
  }

  private drawCounters(f: PairedFrame): void {
    const c = f.counters;
    const data: Record<string, number> = {
      step: f.step,
      landmarks: c.landmarkCount,
      candidates: c.candidateCount,
      'candidate-events': this.candidateEvents,
      duplicates: c.duplicates,
      'false-landmarks': c.falseLandmarks,
      'unmapped-beacons': c.unmappedBeacons,
      'wrong-associations': c.wrongAssociations,
    };
    for (const a of ASSOCIATIONS) {
      const k = f.byAssociation[a];
      Object.assign(data, {
        [`${a}-landmarks`]: k.landmarkCount,
        [`${a}-duplicates`]: k.duplicates,
        [`${a}-false-landmarks`]: k.falseLandmarks,
        [`${a}-unmapped-beacons`]: k.unmappedBeacons,
        [`${a}-wrong-associations`]: k.wrongAssociations,
      });
    }
    this.setData(data);
    const item = (label: string, v: number | string) => h('div', {}, `${label} `, h('b', {}, String(v)));
    this.ui.counters.replaceChildren(
      item('step', `${f.step} (lap ${Math.max(0, f.laps).toFixed(2)})`),
      item('γ_gate / χ²_new', `${f.gate.toFixed(2)} / ${f.newThreshold.toFixed(2)}`),
      h('div', {}, `χ²_new = ${(f.newThreshold / f.gate).toFixed(2)} × γ_gate`),
      item('candidate sightings', this.candidateEvents),
    );
    // Both associations on the same world, side by side; the map shows the highlighted one.
    const rows: [string, keyof PoisonedCounters, boolean][] = [
      ['live landmarks', 'landmarkCount', false],
      ['candidates', 'candidateCount', false],
      ['duplicates', 'duplicates', true],
      ['false landmarks', 'falseLandmarks', true],
      ['beacons unmapped', 'unmappedBeacons', true],
      ['wrong associations', 'wrongAssociations', true],
      ['births', 'births', false],
      ['retired', 'retirements', false],
      ['matches', 'matches', false],
      ['rejected', 'rejections', false],
    ];
    const shown = (a: Association) => (a === f.association ? 'shown' : '');
    this.ui.counts.replaceChildren(
      h(
        'table',
        {},
        h(
          'thead',
          {},
          h('tr', {}, h('th', { scope: 'col' }, 'counter'), ...ASSOCIATIONS.map((a) => h('th', { class: shown(a), scope: 'col' }, ASSOCIATION_NAME[a], a === f.association ? ' (map)' : ''))),
        ),
        h(
          'tbody',
          {},
          ...rows.map(([label, key, bad]) =>
            h(
              'tr',
              {},
              h('th', { scope: 'row' }, label),
              ...ASSOCIATIONS.map((a) => {
                const v = f.byAssociation[a][key];
                return h('td', { class: `${shown(a)} ${bad && v ? 'wrong' : ''}` }, String(v));
              }),
            ),
          ),
        ),
      ),
    );
  }

  private drawLog(): void {
    const lines = this.log.slice(-LOG_LINES).reverse();
    this.ui.log.replaceChildren(
      ...lines.map((e) => {
        const src = e.beacon === null ? 'clutter' : `beacon ${beaconNumber(e.beacon)}`;
        let text = '';
        if (e.kind === 'matched') text = `matched L${e.landmark} (π ${e.nis?.toFixed(2)}) ← ${src}`;
        else if (e.kind === 'born') text = `born L${e.landmark} ← ${src}`;
        else if (e.kind === 'candidate') text = `candidate C${e.candidate} ← ${src}`;
        else if (e.kind === 'rejected') text = `rejected (π ${e.nis?.toFixed(2)}) ← ${src}`;
        else if (e.kind === 'retired') text = `retired L${e.landmark}`;
        else text = e.kind;
        return h(
          'div',
          { class: e.wrong ? 'wrong' : `ev-${e.kind}` },
          `${String(e.step).padStart(4)}  ${text}${e.wrong ? '  ✗ wrong' : ''}`,
        );
      }),
    );
  }
}

/** `box` grown to hold (x, y), in steps of half a metre (so the view does not creep). */
function grow(box: Bounds | null, x: number, y: number): Bounds {
  const lo = (v: number) => Math.floor(v * 2) / 2;
  const hi = (v: number) => Math.ceil(v * 2) / 2;
  if (!box) return { xmin: lo(x), xmax: hi(x), ymin: lo(y), ymax: hi(y) };
  return { xmin: Math.min(box.xmin, lo(x)), xmax: Math.max(box.xmax, hi(x)), ymin: Math.min(box.ymin, lo(y)), ymax: Math.max(box.ymax, hi(y)) };
}

/** A count over seeds: the mean, and the median and quartiles the mean can hide. */
function spreadText(v: Spread): string {
  return `mean ${v.mean.toFixed(2)}, median ${fmt(v.median)} (quartiles ${fmt(v.q1)}–${fmt(v.q3)}, max ${fmt(v.max)})`;
}

/** Counts and their order statistics, as short as they are exact. */
const fmt = (v: number) => (Number.isInteger(v) ? String(v) : v.toFixed(2));

/** `x` to two decimals, or as many more (up to six) as it takes for a value below `bound`
 * not to print as `bound` itself (1.996 below 2 prints 1.996, not 2.00). */
function belowToDigits(x: number, bound: number): string {
  let digits = 2;
  while (digits < 6 && x < bound && Number(x.toFixed(digits)) >= bound) digits++;
  return x.toFixed(digits);
}

function ratioText(reduction: number): string {
  if (Number.isNaN(reduction)) return 'neither keeps any';
  if (!Number.isFinite(reduction)) return 'only the filter without the list keeps any';
  return `without the list ${reduction.toFixed(2)}× as many`;
}

function numbersTable(head: string[], rows: string[][]): HTMLElement {
  return h(
    'details',
    {},
    h('summary', {}, 'The numbers'),
    h(
      'table',
      {},
      h('thead', {}, h('tr', {}, ...head.map((c) => h('th', {}, c)))),
      h('tbody', {}, ...rows.map((r) => h('tr', {}, ...r.map((c) => h('td', {}, c))))),
    ),
  );
}

/** Exercise 6's reading of the sweep, in words: where each arm of the U is highest, and
 * what joint compatibility does to each arm. */
function gateSummary(r: GateSweepResult, presets: number[], jcbb?: GateSweepResult): string {
  const pts = r.points;
  const most = (f: (p: (typeof pts)[number]) => number) => pts.reduce((a, b) => (f(b) > f(a) ? b : a));
  const least = (f: (p: (typeof pts)[number]) => number) => pts.reduce((a, b) => (f(b) < f(a) ? b : a));
  const dup = most((p) => p.duplicates.mean);
  const dupLeast = least((p) => p.duplicates.mean);
  const wrong = most((p) => p.wrong.mean);
  const fewest = least((p) => p.wrong.mean);
  // The smallest gate from which on no seed leaves a duplicate.
  let clean: number | null = null;
  for (let i = pts.length - 1; i >= 0 && pts[i].duplicates.max === 0; i--) clean = pts[i].gate;
  const dupText =
    dup.duplicates.mean > 0
      ? `duplicates are most at γ = ${dup.gate} (${dup.duplicates.mean.toFixed(2)} on average)` +
        (clean !== null ? ` and no seed has any from γ = ${clean} up` : `, fewest at γ = ${dupLeast.gate} (${dupLeast.duplicates.mean.toFixed(2)})`)
      : 'no seed leaves a duplicate at any gate';
  const individual =
    `Over ${r.seeds} seeds and ${r.laps} laps, individual ML: ${dupText}; wrong associations are fewest at γ = ${fewest.gate} ` +
    `(${fewest.wrong.mean.toFixed(1)} on average) and most at γ = ${wrong.gate} (${wrong.wrong.mean.toFixed(1)}). ${armsText(r, presets)}`;
  if (!jcbb) return individual;
  const first = pts[0];
  const last = pts[pts.length - 1];
  const j = (g: number) => jcbb.points.find((p) => p.gate === g);
  const jFirst = j(first.gate);
  const jLast = j(last.gate);
  if (!jFirst || !jLast) return individual;
  return (
    `${individual} JCBB, same seeds: ${jLast.wrong.mean.toFixed(1)} wrong associations at γ = ${last.gate} ` +
    `(individual ML ${last.wrong.mean.toFixed(1)}), ${jFirst.duplicates.mean.toFixed(2)} duplicates at γ = ${first.gate} ` +
    `(individual ML ${first.duplicates.mean.toFixed(2)}).`
  );
}

/** The two arms of the U told apart, at the sweep's two ends: at the smallest gate the map
 * outgrows the world (beacons mapped again); at the largest it has as many landmarks as
 * beacons, but its duplicates come with unmapped beacons — swaps. */
function armsText(r: GateSweepResult, presets: number[]): string {
  const lo = r.points[0];
  const hi = r.points[r.points.length - 1];
  if (!lo || !hi || lo === hi) return '';
  // Landmarks beyond the beacons at the widget's preset gates: where the left arm fades.
  const extra = r.points
    .filter((p) => presets.includes(p.gate))
    .map((p) => `${(p.landmarks.mean - r.beacons).toFixed(2)} at γ = ${p.gate}`);
  const fades = extra.length > 1 ? `Landmarks beyond the ${r.beacons} beacons, where the left arm fades: ${extra.join(', ')}.` : '';
  const at = (p: GateSweepResult['points'][number]) =>
    `${p.landmarks.mean.toFixed(2)} landmarks for ${r.beacons} beacons, ${p.duplicates.mean.toFixed(2)} duplicates, ${p.unmappedBeacons.mean.toFixed(2)} beacons unmapped`;
  const left =
    lo.landmarks.mean > r.beacons ? `At γ = ${lo.gate}: ${at(lo)} — a beacon’s own re-sightings miss its gate, so it is mapped again.` : '';
  const right =
    hi.unmappedBeacons.mean > 0
      ? `At γ = ${hi.gate}: ${at(hi)} — a beacon first seen near a neighbour’s landmark is taken for it and never born; ` +
        `those wrong updates pull the pose, the neighbour’s own detections then miss its landmark, and it is mapped a second time.`
      : '';
  // The first gate from which on every gate's duplicates come with as many unmapped beacons.
  let from: number | null = null;
  for (let i = r.points.length - 1; i >= 0; i--) {
    const p = r.points[i];
    if (p.duplicates.mean === 0 || p.unmappedBeacons.mean !== p.duplicates.mean) break;
    from = p.gate;
  }
  const meet =
    from !== null
      ? `From γ = ${from} up the two left-axis curves coincide: every duplicate there is half of a swap — one beacon ` +
        `mapped twice, another not at all — while the duplicates of the smallest gates are landmarks beyond the beacons.`
      : '';
  return [left, fades, right, meet].filter(Boolean).join(' ');
}

/** How the filter with the list on turns a candidate into a landmark. */
interface Promotion {
  /** Consistent sightings that promote a candidate. */
  promoteAfter: number;
  /** Frames, from its first sighting, within which a candidate must collect them. */
  candidateWindow: number;
}

/** Both associations' counts at frame `f`, the one the map draws first. */
function countsSummary(f: PairedFrame): string {
  const say = (a: Association) => {
    const c = f.byAssociation[a];
    return `${ASSOCIATION_NAME[a]}: ${c.landmarkCount} live landmarks, ${c.duplicates} duplicates, ${c.falseLandmarks} false landmarks, ${c.unmappedBeacons} beacon${c.unmappedBeacons === 1 ? '' : 's'} unmapped, ${c.wrongAssociations} wrong associations so far`;
  };
  return `${say(f.association)}; ${ASSOCIATIONS.filter((a) => a !== f.association).map(say).join('; ')}.`;
}

/** Exercise 7's reading of the sweep, by the package's rule, and what the list does: with
 * it on, every landmark is born by promotion, so the false landmarks it leaves are
 * clutter that repeated near itself often enough, which grows with the rate. */
function clutterSummary(r: ClutterSweepResult, association: string, { promoteAfter, candidateWindow }: Promotion): string {
  const above = r.points.filter((p) => p.clutterRate > 0);
  const below = above.filter((p) => p.with.mean < p.without.mean).length;
  const head = `Over ${r.seeds} seeds, after ${r.steps} steps, ${association}: the list leaves fewer false landmarks at ${below} of the ${above.length} rates above 0.`;
  const why =
    ` With the list on, no landmark is born from a single detection: one beyond χ²_new from every landmark becomes a candidate, ` +
    `and a candidate becomes a landmark only with ${promoteAfter} consistent sightings (each in its own frame, each inside ` +
    `the candidate’s gate) within ${candidateWindow} frames of its first. So the false landmarks the list lets through are ` +
    `clutter returns that happened to fall near one another ${promoteAfter} times in ${candidateWindow} frames.`;
  const at = r.listStopsHelpingAt;
  const first = above[0];
  if (at === undefined) {
    const last = r.points[r.points.length - 1];
    return `${head} It still cuts them at least ${r.helpsFactor}× at every rate swept, up to ${last.clutterRate} per frame.${why}`;
  }
  const p = r.points.find((q) => q.clutterRate === at)!;
  const grows =
    first && first !== p
      ? ` Their number grows with the clutter rate: ${first.with.mean.toFixed(1)} at ${first.clutterRate} per frame, ${p.with.mean.toFixed(1)} at ${at}.`
      : '';
  return (
    `${head} By the sweep’s rule for “helping” it stops at ${at} false detections per frame, the first rate at which ` +
    `the filter without it keeps fewer than ${r.helpsFactor}× as many — the list still keeps fewer there, but not half as many: ${p.without.mean.toFixed(1)} without, ` +
    `${p.with.mean.toFixed(1)} with, ${belowToDigits(p.reduction, r.helpsFactor)}×.${why}${grows} Where the list no longer halves the false ` +
    `landmarks, it has stopped earning its delay: every real beacon, too, waits for ` +
    `${promoteAfter} sightings before it is mapped.`
  );
}

function mapLegend(): HTMLElement {
  return legend(
    [css('truth'), 'true beacons, robot'],
    [css('est'), 'landmarks (shade = existence)'],
    [css('cand'), 'candidates ◇'],
    [css('cand'), 'beacon unmapped ⬚'],
    [css('warn'), 'duplicate ○'],
    [css('false-mark'), 'false ✕'],
    [css('line-soft'), 'clutter ray'],
  );
}

defineElement(EkfPoisonedWeb);
