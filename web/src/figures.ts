// <ekf-figures>: the chapter's figure table (F1–F7) computed in the reader's browser by the
// Rust FigureTable — the same code as `cargo run --example chapter_figures`, whose output
// is the README's table — on a pool of Web Workers, each figure's runs shared among them and
// merged by the package in the table's order. The rows appear figure by figure with the
// chapter's value beside ours, the target and whether it is met, and the workers' time on
// the figure's runs; the table ends with the README's pass count. The quick setting runs a
// smaller Monte Carlo, and its rows say so.
//
// Attributes: FIGURES in attributes.ts.
import type { FigureRow } from '../../pkg/runs/ekf_slam_runs.js';
import { FIGURES, type AttributeValue } from './attributes';
import { h, checkbox, reducedMotion, seconds, progressText } from './ui';
import { initWasm } from './wasm';
import { Widget, defineElement } from './widget';
import type { FiguresRuns, FiguresSettings } from './api-types';
import { CellPool, onWorkers, redrawClock } from './pool';
import type { FigureTableMerge } from '../../pkg/runs/ekf_slam_runs.js';

/** Where the table stands. */
interface FigureProgress {
  /** Work in over the estimate of all of it, in [0, 1]. */
  fraction: number;
  /** The figure the table waits for ("F4"); absent once every figure is done. */
  current?: string;
  /** The share of that figure in, in [0, 1]. */
  figureFraction: number;
  /** Every row filled so far, in the table's order. */
  rows: FigureRow[];
  rowsPassed: number;
  rowsTotal: number;
  quick: boolean;
  /** Seconds the workers spent on each figure's runs, by figure ("F1": 0.08). */
  figureSeconds: Record<string, number>;
}

/** Below this width the table's rows become stacked cards (six columns do not fit a phone). */
const NARROW_PX = 600;

const COLUMNS: [key: keyof FigureRow | 'result' | 'time', title: string][] = [
  ['figure', 'fig'],
  ['quantity', 'quantity'],
  ['chapter', 'chapter'],
  ['ours', 'ours'],
  ['target', 'target'],
  ['result', 'result'],
  ['time', 'time'],
];

export class EkfFigures extends Widget<FiguresRuns> {
  static spec = FIGURES;

  private readonly job = new CellPool({ name: 'The figure table', retry: 'Press Compute the table to try again.' });

  private ui = {
    run: h('button', { type: 'button' }, 'Compute the table'),
    stop: h('button', { type: 'button', disabled: true }, 'Stop'),
    quick: checkbox('Quick (fewer batches)', false),
    progress: h('progress', { max: 1, value: 0, 'aria-label': 'figure table progress' }),
    status: this.status(h('span', { class: 'note' })),
    verdict: h('p', { class: 'verdict' }),
    // Before the first run nothing is computed: the table starts only when asked.
    idle: h(
      'p',
      { class: 'note idle' },
      'Nothing is computed until you press Compute the table. The full table runs every figure’s Monte Carlo and takes a while; ' +
        'Quick (fewer batches) is much faster. The time the workers spent on each figure’s runs appears in its row.',
    ),
    passRule: h(
      'p',
      { class: 'note pass-rule', hidden: true },
      'A row passes when our value shows the chapter’s lesson — it meets the row’s target column — not when it ' +
        'reproduces the chapter’s number, which is an illustration from its own simulation.',
    ),
    body: h('tbody'),
    note: h('p', { class: 'note compare' }),
  };

  protected css(): string {
    return `.verdict { font-weight: 600; margin: 6px 0 2px; min-height: 1.4em; }
      .pass-rule { margin: 0 0 6px; }
      .idle[hidden], .pass-rule[hidden] { display: none; }
      .verdict.fail { color: var(--_warn); }
      table.figures { margin-top: 4px; }
      .figures th, .figures td { vertical-align: top; }
      .figures td:nth-child(-n+2), .figures th:nth-child(-n+2) { text-align: left; }
      .figures td.time { white-space: nowrap; }
      .figures td.pass { color: var(--_ok); font-weight: 600; }
      .figures td.fail { color: var(--_warn); font-weight: 600; }
      .figures tr.pending td { color: var(--_muted); font-style: italic; }
      .quicktag { display: inline-block; margin-left: 4px; padding: 0 4px; border-radius: 3px; background: var(--_tag-bg);
        color: var(--_tag-fg); font-size: 11px; font-style: normal; }
      :host(.narrow) .figures thead { display: none; }
      :host(.narrow) .figures tr { display: block; padding: 6px 0; border-bottom: 1px solid var(--_rule); }
      :host(.narrow) .figures td { display: block; border: 0; padding: 1px 0; text-align: left; }
      :host(.narrow) .figures td[data-label]::before { content: attr(data-label) ": "; color: var(--_muted); }
      :host(.narrow) .figures td:first-child { font-weight: 600; }
      :host(.narrow) .figures td:empty { display: none; }`;
  }

  protected async start(): Promise<void> {
    const u = this.ui;
    u.quick.input.checked = this.flag('quick');
    this.box.append(
      this.heading('The chapter’s figures, computed in your browser'),
      h(
        'p',
        { class: 'note' },
        'The filter’s own Rust code, compiled to WebAssembly and run in background workers, one per core: every figure’s Monte Carlo, ' +
          'then each row’s value beside the chapter’s and the target it must meet. The full table runs every batch and ' +
          'seed of each figure, which takes a while, and gives the same numbers on every machine; Quick runs fewer batches ' +
          'and seeds, and its rows say so — their values scatter more than the full table’s.',
      ),
      h('div', { class: 'controls' }, u.run, u.stop, u.quick.wrap, u.progress, u.status),
      this.stage(
        h('div', {}, u.idle, u.verdict, u.passRule, h('div', { class: 'scroll' }, h('table', { class: 'figures' }, this.head(), u.body))),
      ),
      u.note,
    );
    await initWasm();
    u.run.addEventListener('click', () => this.run());
    u.stop.addEventListener('click', () => this.stopRun('stopped'));
    u.quick.input.addEventListener('change', () => {
      if (this.job.running) this.run();
    });
    this.onResize(() => this.classList.toggle('narrow', this.clientWidth < NARROW_PX));
    this.startAutorun();
  }

  private head(): HTMLElement {
    return h('thead', {}, h('tr', {}, ...COLUMNS.map(([, t]) => h('th', {}, t))));
  }

  private startAutorun(): void {
    if (!this.flag('autorun')) return;
    // Under reduced motion the page's autorun waits for the reader, who is told so.
    if (reducedMotion()) this.ui.status.textContent = 'Not started by itself: your system asks for reduced motion. Press Compute the table.';
    else this.run();
  }

  protected settingChanged(name: string): void {
    if (name === 'quick') {
      this.ui.quick.input.checked = this.flag('quick');
      if (this.job.running) this.run();
    } else if (name === 'autorun') this.startAutorun();
  }

  protected inUse(name: string): AttributeValue | undefined {
    return name === 'quick' ? this.ui.quick.input.checked : undefined;
  }

  protected settings(): FiguresSettings {
    return { quick: this.ui.quick.input.checked };
  }

  protected halt(): void {
    this.job.stop();
  }

  protected suspend(): void {
    if (this.job.running) this.stopRun('stopped: the table left the page');
  }

  private stopRun(why: string): void {
    this.job.stop();
    this.ui.stop.disabled = true;
    this.ui.status.textContent = why;
    // The figure that was under way will not come: its row says so instead of computing.
    if (this.pending) this.pending.textContent = `${why} before this figure was done`;
    this.pending = null;
    this.announce(`Figure table ${why}.`);
    this.runStop('figures', why);
  }

  private run(): void {
    const u = this.ui;
    const quick = u.quick.input.checked;
    this.clearFault();
    u.body.replaceChildren();
    u.verdict.textContent = '';
    u.verdict.classList.remove('fail');
    u.idle.hidden = true;
    u.passRule.hidden = false;
    u.progress.value = 0;
    u.stop.disabled = false;
    u.status.textContent = 'starting…';
    for (const a of ['data-rows-passed', 'data-rows-total', 'data-seconds', 'data-figure-seconds']) this.removeAttribute(a);
    this.runStop('figures', 'a new table started');
    this.runStart('figures');
    this.setData({ progress: 0, quick });
    const t0 = performance.now();
    const config = { quick };
    const figureSeconds: Record<string, number> = {};
    const now = (m: FigureTableMerge, fraction: number): FigureProgress => ({
      fraction,
      current: m.currentFigure,
      figureFraction: m.figureProgress,
      rows: m.rows(),
      rowsPassed: m.rowsPassed,
      rowsTotal: m.rowsTotal,
      quick: m.isQuick,
      figureSeconds: { ...figureSeconds },
    });
    let shown = '';
    const clock = redrawClock(true);
    this.job.start(
      'runs',
      // F7's cells are built for the loop F4 gives, which the merge knows once F4 is in.
      [{ merge: (runs) => new runs.FigureTableMerge(config), share: 'FigureTableShare', args: (m) => [config, m.f7LoopM] }],
      this.num('workers'),
      {
        progress: (fraction) => {
          this.showProgress(fraction, t0);
          this.runProgress('figures', fraction);
        },
        merged: (_, [m], cells) => {
          // A hand-out's time, shared evenly among its cells' figures.
          for (const index of cells.indices) {
            const f = m.figureOf(index);
            if (f) figureSeconds[f] = (figureSeconds[f] ?? 0) + cells.ms / cells.indices.length / 1000;
          }
          // At most every POOL_PROGRESS_MS: the table is rebuilt when a figure's rows have
          // come in or the figure waited for has moved on, else only the pending row's
          // progress is rewritten.
          if (!clock.due()) return;
          const key = `${m.rowsTotal}:${m.currentFigure}`;
          if (key === shown && this.pending) {
            this.pending.textContent = pendingText(m.figureProgress);
            return;
          }
          shown = key;
          this.show(now(m, m.progress), t0);
        },
        done: ([m], pool) => {
          const p = now(m, 1);
          this.show(p, t0);
          const { rows, rowsPassed, rowsTotal } = p;
          const secs = this.runDone('figures', { rows, rowsPassed, rowsTotal, quick: p.quick, figureSeconds: p.figureSeconds }, pool);
          u.progress.value = 1;
          u.stop.disabled = true;
          u.status.textContent = `done in ${seconds(secs)} ${onWorkers(pool.workers)}${p.quick ? ' (quick)' : ''}`;
          this.setData({
            progress: 1,
            seconds: secs.toFixed(1),
            'figure-seconds': JSON.stringify(Object.fromEntries(Object.entries(p.figureSeconds).map(([f, s]) => [f, Number(s.toFixed(2))]))),
          });
          this.announce(`Figure table done in ${seconds(secs)}: ${this.verdictText(p)}`);
        },
        error: (e) => {
          u.progress.value = 0;
          u.stop.disabled = true;
          this.fail(e, { keep: [u.run, u.quick.input], run: 'figures' });
        },
      },
    );
  }

  /** The progress bar and the status line, between redraws of the table. */
  private showProgress(fraction: number, t0: number): void {
    const u = this.ui;
    u.progress.value = fraction;
    const secs = (performance.now() - t0) / 1000;
    this.setData({ progress: fraction.toFixed(4) });
    u.status.textContent = progressText(fraction, secs);
  }

  /** The pending row's progress cell while a figure is computed (null otherwise). */
  private pending: HTMLElement | null = null;

  private verdictText(p: FigureProgress): string {
    const quick = p.quick ? ' at the quick setting (fewer batches: not the full table’s numbers)' : '';
    return `${p.rowsPassed} of ${p.rowsTotal} rows pass${quick}.`;
  }

  /** The rows so far, the figure waited for, and the progress. */
  private show(p: FigureProgress, t0: number): void {
    const u = this.ui;
    this.setData({ 'rows-done': p.rows.length });
    if (p.current) {
      this.setData({ 'current-figure': p.current });
      this.showProgress(p.fraction, t0);
    } else this.removeAttribute('data-current-figure');
    const rows: HTMLElement[] = [];
    let last = '';
    for (const r of p.rows) {
      const first = r.figure !== last;
      last = r.figure;
      const took = p.figureSeconds[r.figure];
      rows.push(
        h(
          'tr',
          { 'data-figure': r.figure, 'data-pass': String(r.pass) },
          h('td', {}, r.figure),
          h('td', { 'data-label': 'quantity' }, r.quantity),
          h('td', { 'data-label': 'chapter' }, r.chapter),
          h('td', { 'data-label': 'ours' }, r.ours, ...(r.quick ? [h('span', { class: 'quicktag' }, 'quick')] : [])),
          h('td', { 'data-label': 'target' }, r.target),
          h('td', { 'data-label': 'result', class: r.pass ? 'pass' : 'fail' }, r.pass ? 'pass' : 'fail'),
          h('td', { 'data-label': 'time', class: 'time' }, first && took !== undefined ? (took < 0.1 ? '< 0.1 s' : `${took.toFixed(1)} s`) : ''),
        ),
      );
    }
    this.pending = null;
    if (p.current) {
      this.pending = h('td', { colspan: COLUMNS.length - 1 }, pendingText(p.figureFraction));
      rows.push(h('tr', { class: 'pending' }, h('td', {}, p.current), this.pending));
    }
    u.body.replaceChildren(...rows);
    const done = p.current === undefined;
    u.verdict.textContent = done
      ? this.verdictText(p)
      : p.rowsTotal
        ? `${p.rowsPassed} of ${p.rowsTotal} rows so far pass.`
        : '';
    u.verdict.classList.toggle('fail', p.rowsPassed < p.rowsTotal);
    this.setData({ 'rows-passed': p.rowsPassed, 'rows-total': p.rowsTotal });
    const compare = 'The full setting is deterministic: every computer that runs it prints these numbers digit for digit.';
    // A quick row is a median or a mean over fewer batches and seeds: one whose value lies
    // close to its target can fall on the other side of it, and only the full table says.
    const quickMiss =
      p.quick && p.rowsPassed < p.rowsTotal
        ? ' A quick row whose value lies close to its target can miss it by chance (fewer batches and seeds, more scatter, ' +
          'and a value is printed rounded): run the full table for the verdict.'
        : '';
    u.note.textContent = done ? compare + quickMiss : '';
  }
}

/** The pending row's words: how far the figure waited for has come. */
function pendingText(fraction: number): string {
  return `computing… ${(100 * fraction).toFixed(0)}% of this figure`;
}

defineElement(EkfFigures);
