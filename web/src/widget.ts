// The custom-element base class of every widget: a shadow root with the shared styles;
// the element's attributes read, validated and observed from its definitions
// (attributes.ts), with a visible warning and a console warning for a refused value, and
// mirrored by properties of the same names; its state (`state`, `data-state`) in one
// vocabulary; its runs, with their events, states and results; one live region that
// announces state changes; one fault overlay over the drawing; and the element's life
// cycle on the page.
//
// The module loads anywhere: on a server (a site generator rendering pages in Node) there
// is no `HTMLElement`, and the classes extend a stand-in that is never instantiated;
// `defineElement` defines an element only where there is a `customElements` registry.
import {
  attributeProperties,
  definitionOf,
  observedNames,
  parse,
  resultProperty,
  RUN_STATES,
  STATES,
  type AttributeDef,
  type AttributeValue,
  type ElementDef,
  type RunDef,
} from './attributes';
import type { FaultDetail, PoolStats, RunState, WidgetState } from './api-types';
import { explain, type Fault } from './faults';
import { baseCss, h, type PageBound } from './ui';
import { sizeOf, themeOf, watchTheme, type Theme } from './theme';

/** `HTMLElement` where there is a DOM; on a server a stand-in, so that the element classes
 * can be declared there (they are only ever constructed in a browser). */
const ElementBase: typeof HTMLElement =
  typeof HTMLElement === 'undefined' ? (class {} as unknown as typeof HTMLElement) : HTMLElement;

// The states the definitions document are the states the types name, and back.
type StateName = (typeof STATES)[number]['name'];
type RunStateName = (typeof RUN_STATES)[number]['name'];
const sameStates: [StateName, WidgetState, RunStateName, RunState] = [null! as WidgetState, null! as StateName, null! as RunState, null! as RunStateName];
void sameStates;

/** The shadow parts, by the structure that carries them (the definitions list each
 * element's). */
const PARTS: [selector: string, part: string][] = [
  ['.title', 'title'],
  ['.controls', 'controls'],
  ['.readouts', 'readouts'],
  ['.legend', 'legend'],
  ['canvas.view', 'map'],
  ['.chart, .sweep-plot, .pool-plot, .sweep-chart', 'chart'],
];

/** The level of the last heading before `el` in its document's order (light DOM: h1–h6
 * or role="heading"), or 1 when there is none (the page's own title). */
function levelBefore(el: Element): number {
  let level = 1;
  for (const hd of el.ownerDocument.querySelectorAll('h1, h2, h3, h4, h5, h6, [role=heading]')) {
    if (!(hd.compareDocumentPosition(el) & Node.DOCUMENT_POSITION_FOLLOWING)) break;
    level = Number(hd.getAttribute('aria-level')) || Number(hd.localName.slice(1)) || level;
  }
  return level;
}

/** A subscription that lasts while the element is on a page. */
class PageWatch implements PageBound {
  private stop: (() => void) | null = null;
  constructor(private readonly start: () => () => void) {
    this.connect();
  }
  connect(): void {
    this.stop ??= this.start();
  }
  disconnect(): void {
    this.stop?.();
    this.stop = null;
  }
}

/** The shortest time between two `ekf-run-progress` events of one run, ms. */
const PROGRESS_EVENT_MS = 100;

/** Styles of the parts every widget has: warnings, the live region, the stage and its
 * fault overlay. */
const widgetCss = `
.warnings { margin: 0 0 8px; padding: 6px 10px; border-left: 3px solid var(--_warn); background: var(--_warn-bg);
  font-size: 13px; color: var(--_warn-fg); }
.warnings p { margin: 2px 0; }
.warnings[hidden] { display: none; }
.sr-only { position: absolute; width: 1px; height: 1px; margin: -1px; padding: 0; overflow: hidden;
  clip: rect(0 0 0 0); white-space: nowrap; border: 0; }
.stage { position: relative; }
.stage.faulted { min-height: 220px; }
.stage.placeholder { border: 1px dashed var(--_border); border-radius: 4px; }
.fault { position: absolute; inset: 0; display: flex; align-items: center; justify-content: center; padding: 16px;
  background: color-mix(in srgb, var(--_bg) 90%, transparent); z-index: 2; }
.fault[hidden] { display: none; }
.fault > div { max-width: 34em; padding: 12px 16px; border: 1px solid var(--_border); border-left: 4px solid var(--_warn);
  border-radius: 6px; background: var(--_bg); box-shadow: 0 1px 4px rgba(0,0,0,0.08); }
.fault strong { display: block; color: var(--_warn); margin-bottom: 4px; }
.fault p { margin: 4px 0; }
.fault code, .fault .detail { font: 12px/1.35 ui-monospace, Menlo, Consolas, monospace; }
.fault .detail { color: var(--_muted); word-break: break-all; }
`;

/** Renders `text` with its `backticked` spans as <code>. */
function withCode(text: string): (Node | string)[] {
  return text.split('`').map((part, i) => (i % 2 ? h('code', {}, part) : part));
}

/** The base of every widget. `Runs` maps each of its runs' names to its result type. */
export abstract class Widget<Runs extends object = Record<string, unknown>> extends ElementBase {
  /** The element's definition: its tag and attributes. */
  static spec: ElementDef;

  static get observedAttributes(): string[] {
    return observedNames(this.spec);
  }

  protected root: ShadowRoot;
  /** The widget's box in its shadow root (part `frame`): what the widget lays out goes in here. */
  protected readonly box: HTMLElement;
  /** The colours the widget draws with now (theme.ts). */
  protected theme!: Theme;
  private themeKey = '';
  private started = false;
  private ready = false;
  private readonly bound: PageBound[] = [];
  private readonly values = new Map<string, AttributeValue | null>();
  private readonly warnings = new Map<string, string>();
  private readonly warningBox = h('div', { class: 'warnings', hidden: true });
  private readonly live = h('div', { class: 'sr-only', 'aria-live': 'polite', 'aria-atomic': 'true' });
  private readonly overlay = h('div', { class: 'fault', role: 'alert', hidden: true });
  private stageEl: HTMLElement | null = null;
  private readonly statuses: HTMLElement[] = [];
  /** Controls disabled by the fault on show, re-enabled when it clears. */
  private faultDisabled: (HTMLButtonElement | HTMLInputElement | HTMLSelectElement)[] = [];
  private shownFault: Fault | null = null;

  /** Where loading stands: the element is `ready` once its `start` has finished (an element
   * that loads on demand says when, `managesLoading`). */
  private phase: 'deferred' | 'loading' | 'ready' = 'loading';
  private stateNow: WidgetState = 'loading';
  private playingNow = false;
  /** Each run under way, with the time it started and its last progress event. */
  private readonly underWay = new Map<string, { t0: number; lastEvent: number }>();
  private readonly runResults = new Map<string, unknown>();
  /** Set by an element that fetches what it needs later than `start` (it calls `loaded`). */
  protected managesLoading = false;

  constructor() {
    super();
    this.root = this.attachShadow({ mode: 'open' });
    this.box = h('div', { class: 'frame', part: 'frame' }, this.warningBox, this.live);
    const css = baseCss + widgetCss + this.css();
    // One constructed stylesheet per element class, shared by its instances and allowed by
    // a Content-Security-Policy without 'unsafe-inline' (a <style> element is not).
    if ('adoptedStyleSheets' in ShadowRoot.prototype) {
      const cls = this.constructor as typeof Widget;
      if (!Object.prototype.hasOwnProperty.call(cls, 'sheet')) {
        cls.sheet = new CSSStyleSheet();
        cls.sheet.replaceSync(css);
      }
      this.root.adoptedStyleSheets = [cls.sheet!];
      this.root.append(this.box);
    } else {
      const style = h('style');
      style.textContent = css;
      this.root.append(style, this.box);
    }
  }

  protected get spec(): ElementDef {
    return (this.constructor as typeof Widget).spec;
  }

  /** The element's state: `deferred`, `loading`, `ready`, `running` or `error` (also its
   * `data-state` attribute). */
  get state(): WidgetState {
    return this.stateNow;
  }

  /** The settings the element runs with now, as the package's config takes them. */
  get config(): object {
    return this.settings();
  }

  /** The settings the element runs with now (its `config`). */
  protected abstract settings(): object;

  /** The value of attribute `name` (canonical) the package gives when its definition's
   * default is null: known once the package is loaded, null before. */
  protected packageDefault(_name: string): AttributeValue | null {
    return null;
  }

  protected css(): string {
    return '';
  }

  // ---------------------------------------------------------------- attributes

  /** The attribute's value as the widget uses it: the attribute's own when it is valid,
   * otherwise its default (null: the package's, which the widget asks for). `name` is
   * the canonical name. */
  protected setting(name: string): AttributeValue | null {
    if (!this.values.has(name)) this.readAttribute(name);
    return this.values.get(name)!;
  }

  protected num(name: string): number {
    return this.setting(name) as number;
  }

  protected flag(name: string): boolean {
    return this.setting(name) as boolean;
  }

  protected text(name: string): string {
    return this.setting(name) as string;
  }

  /** Re-reads attribute `name` (canonical) from the element: the canonical name, else its
   * first alias present. A refused value warns, visibly and on the console. */
  private readAttribute(name: string): void {
    const def = definitionOf(this.spec, name);
    if (!def) throw new Error(`<${this.localName}> has no attribute ${name}`);
    const given = [def.name, ...(def.aliases ?? [])].find((n) => this.hasAttribute(n)) ?? def.name;
    const { value, warning } = parse(def, this.getAttribute(given), given);
    this.values.set(def.name, value);
    const had = this.warnings.get(def.name);
    if (warning) {
      this.warnings.set(def.name, warning);
      if (warning !== had) console.warn(`<${this.localName}> ${warning}`);
    } else this.warnings.delete(def.name);
    if (warning !== had) this.showWarnings();
  }

  private showWarnings(): void {
    const list = [...this.warnings.values()];
    this.warningBox.replaceChildren(...list.map((w) => h('p', {}, '⚠ ', ...withCode(w))));
    this.warningBox.hidden = list.length === 0;
    if (list.length) this.setAttribute('data-warnings', [...this.warnings.keys()].join(','));
    else this.removeAttribute('data-warnings');
  }

  attributeChangedCallback(name: string, old: string | null, val: string | null): void {
    if (old === val) return;
    const def = definitionOf(this.spec, name);
    if (!def) return;
    const before = this.values.get(def.name);
    this.readAttribute(def.name);
    // Before the widget is built its `start` reads every setting itself.
    if (this.ready && this.values.get(def.name) !== before) this.settingChanged(def.name);
  }

  /** Setting `name` (canonical) changed after the widget was built: apply it as a
   * reader would expect (also while a fault is shown, when it can be a way out). */
  protected abstract settingChanged(name: string): void;

  /** Installs on the class the properties its definition names, once: one per attribute
   * and alias (getter: the value in use; setter: reflected to the attribute; an alias
   * writes the canonical attribute) and a read-only `<run>Result` per run. */
  static install(): void {
    if (Object.prototype.hasOwnProperty.call(this, 'installed')) return;
    const names: string[] = [];
    for (const { attribute, property, def } of attributeProperties(this.spec)) {
      Object.defineProperty(this.prototype, property, {
        configurable: true,
        enumerable: true,
        get(this: Widget) {
          return this.attributeValue(def.name);
        },
        set(this: Widget, v: unknown) {
          if (attribute !== def.name) this.removeAttribute(attribute);
          reflect(this, def.name, def, v);
        },
      });
      names.push(property);
    }
    for (const run of this.spec.runs) {
      Object.defineProperty(this.prototype, resultProperty(run), {
        configurable: true,
        enumerable: true,
        get(this: Widget) {
          return this.runResults.get(run.name) ?? null;
        },
      });
      names.push(resultProperty(run));
    }
    this.installed = names;
  }

  /** Attribute `name`'s value in use: what the widget's control for it holds (a reader may
   * have moved it), else the attribute's own value when valid, else its default (the
   * package's once loaded, for a default the package gives). */
  private attributeValue(name: string): AttributeValue | null {
    return (this.ready ? this.inUse(name) : undefined) ?? this.setting(name) ?? this.packageDefault(name);
  }

  /** The value the widget's own control for attribute `name` (canonical) holds, if it has
   * one: the seed field, a slider, a checkbox. */
  protected inUse(_name: string): AttributeValue | undefined {
    return undefined;
  }

  // ---------------------------------------------------------------- life cycle

  connectedCallback(): void {
    if (this.started) {
      for (const b of this.bound) b.connect();
      return;
    }
    this.started = true;
    this.titleLevel = Math.min(6, levelBefore(this) + 1);
    this.upgradeProperties();
    this.theme = themeOf(this);
    this.themeKey = this.theme.key;
    // The page's theme can change under the widget (a class on <html>, the system's
    // preference): its colours follow, and what it drew is drawn again in them.
    this.bind(new PageWatch(() => watchTheme(() => this.followTheme())));
    for (const def of this.spec.attributes) this.readAttribute(def.name);
    for (const run of this.spec.runs) this.setAttribute(`data-${run.attribute}-state`, 'idle');
    this.showState();
    this.start().then(
      () => {
        this.ready = true;
        this.nameParts();
        if (!this.managesLoading) this.loaded('ready');
        // Removed while it was still loading: what `start` set up rests until it is back.
        if (!this.isConnected) this.disconnectedCallback();
      },
      (err: unknown) => this.fail(err),
    );
  }

  /** Reads the theme again and, when a colour changed, redraws in it. */
  private followTheme(): void {
    const t = themeOf(this);
    if (t.key === this.themeKey) return;
    this.theme = t;
    this.themeKey = t.key;
    if (this.ready) this.themeChanged();
  }

  /** The theme changed: draw again what was drawn (the styles follow by themselves). */
  protected themeChanged(): void {}

  /** A chart's height: the page's `--ekf-chart-height` when it sets one, else `dflt` px. */
  protected chartHeight(dflt: number): number {
    return sizeOf(this, 'chart') ?? dflt;
  }

  /** The heading level of the widget's title: one below the last heading before the
   * element on its page (a widget under an h2 titles itself at level 3, one right under a
   * page's h1 at level 2), so that it fits any page's outline. */
  private titleLevel = 3;

  /** A heading of the widget: its title, or (`kind` given: `chart-title`, `sub`) one
   * level below it, as the page's outline needs (see `titleLevel`). */
  protected heading(text: string, kind?: 'chart-title' | 'sub'): HTMLElement {
    const level = Math.min(6, this.titleLevel + (kind ? 1 : 0));
    return h('div', { role: 'heading', 'aria-level': level, class: kind ? `sub ${kind}` : 'title' }, text);
  }

  /** The parts of the widget's own structure (`ekf-…::part(name)`), named once it is laid
   * out: its heading, its rows of controls and readouts, its legends, drawings and charts. */
  private nameParts(): void {
    for (const [selector, part] of PARTS) for (const e of this.box.querySelectorAll(selector)) e.part.add(part);
  }

  /** A property set on the element before its class was defined (a framework that rendered
   * first) is an own property hiding the accessor: take it away and set it again, through
   * the accessor. */
  private upgradeProperties(): void {
    for (const name of (this.constructor as typeof Widget).installed) {
      if (!Object.prototype.hasOwnProperty.call(this, name)) continue;
      const value = (this as unknown as Record<string, unknown>)[name];
      delete (this as unknown as Record<string, unknown>)[name];
      (this as unknown as Record<string, unknown>)[name] = value;
    }
  }

  /** The element class's stylesheet, once its first instance is made. */
  static sheet: CSSStyleSheet | undefined;

  /** The names of the properties `defineElement` installed on the class. */
  static installed: readonly string[] = [];

  /** Where loading stands, for an element that loads on demand (`managesLoading`). */
  protected loaded(phase: 'deferred' | 'loading' | 'ready'): void {
    this.phase = phase;
    this.showState();
  }

  disconnectedCallback(): void {
    for (const b of this.bound) b.disconnect();
    this.suspend();
  }

  /** Whether `start` has finished. */
  protected get isReady(): boolean {
    return this.ready;
  }

  /** Ties `b` to the element's life on the page (it starts connected); returns `b`. */
  protected bind<B extends PageBound>(b: B): B {
    this.bound.push(b);
    return b;
  }

  /** Calls `f` when the element's size changes (and once when observing starts), only
   * while the element is on a page. */
  protected onResize(f: () => void): void {
    const observer = new ResizeObserver(() => f());
    this.bind({ connect: () => observer.observe(this), disconnect: () => observer.disconnect() });
    if (this.isConnected) observer.observe(this);
  }

  /** Builds the widget; runs once, on the first insertion. */
  protected abstract start(): Promise<void>;
  /** The element left the page (what it binds is already disconnected): stop any other
   * work that runs without it. */
  protected suspend(): void {}

  /** Writes readouts as `data-*` attributes: `{ step: 3 }` sets `data-step="3"`. */
  protected setData(values: Record<string, string | number | boolean>): void {
    for (const [k, v] of Object.entries(values)) this.setAttribute(`data-${k}`, String(v));
  }

  // ---------------------------------------------------------------- state, runs, events

  /** Dispatches `name` from the element: bubbling, composed (it leaves the shadow roots
   * the element sits in), with `detail`. */
  protected emit(name: string, detail: unknown): void {
    this.dispatchEvent(new CustomEvent(name, { detail, bubbles: true, composed: true }));
  }

  /** Works out the element's state and, when it changed, says so (`data-state`,
   * `ekf-state-change`). */
  private showState(): void {
    const state: WidgetState = this.shownFault
      ? 'error'
      : this.phase !== 'ready'
        ? this.phase
        : this.underWay.size || this.playingNow
          ? 'running'
          : 'ready';
    this.setAttribute('data-state', state);
    if (state === this.stateNow) return;
    const previous = this.stateNow;
    this.stateNow = state;
    this.emit('ekf-state-change', { state, previous });
  }

  /** Play started or stopped: a playing element is `running`. */
  protected playing(p: boolean): void {
    this.playingNow = p;
    this.showState();
  }

  private runDef(run: string): RunDef {
    const def = this.spec.runs.find((r) => r.name === run);
    if (!def) throw new Error(`<${this.localName}> has no run ${run}`);
    return def;
  }

  private setRunState(run: RunDef, state: RunState): void {
    this.setAttribute(`data-${run.attribute}-state`, state);
  }

  /** Run `run` started (one still under way was stopped first: `runStop`). */
  protected runStart(run: keyof Runs & string): void {
    const def = this.runDef(run);
    this.underWay.set(run, { t0: performance.now(), lastEvent: -Infinity });
    this.setRunState(def, 'running');
    this.setAttribute(`data-${def.attribute}-progress`, '0');
    this.emit('ekf-run-start', { run });
    this.showState();
  }

  /** How far run `run` is, in [0, 1). */
  protected runProgress(run: keyof Runs & string, fraction: number): void {
    const w = this.underWay.get(run);
    if (!w) return;
    this.setAttribute(`data-${this.runDef(run).attribute}-progress`, String(fraction));
    const now = performance.now();
    // A run's last progress is its done event.
    if (fraction >= 1 || now - w.lastEvent < PROGRESS_EVENT_MS) return;
    w.lastEvent = now;
    this.emit('ekf-run-progress', { run, fraction });
  }

  /** Run `run` finished with `result` (on a pool of workers, which `pool` describes);
   * returns its wall time in seconds. */
  protected runDone<R extends keyof Runs & string>(run: R, result: Runs[R], pool?: PoolStats): number {
    const def = this.runDef(run);
    const seconds = (performance.now() - (this.underWay.get(run)?.t0 ?? performance.now())) / 1000;
    this.underWay.delete(run);
    this.runResults.set(run, result);
    this.setRunState(def, 'done');
    this.setData({ [`${def.attribute}-progress`]: 1, [`${def.attribute}-seconds`]: seconds.toFixed(2) });
    if (pool) this.setData({ [`${def.attribute}-workers`]: pool.workers });
    this.emit('ekf-run-done', pool ? { run, result, seconds, pool } : { run, result, seconds });
    this.showState();
    return seconds;
  }

  /** Run `run` ended before it finished (a no-op when it is not under way). */
  protected runStop(run: keyof Runs & string, reason: string): void {
    if (!this.underWay.delete(run)) return;
    this.setRunState(this.runDef(run), 'stopped');
    this.emit('ekf-run-stop', { run, reason });
    this.showState();
  }

  /** Run `run` failed (its fault is shown by `fail` or `runFault`). */
  private runFailed(run: string): void {
    this.underWay.delete(run);
    this.setRunState(this.runDef(run), 'error');
  }

  /** Whether run `run` is under way. */
  protected isRunning(run: keyof Runs & string): boolean {
    return this.underWay.has(run);
  }

  /** The last result of run `run`, if one finished. */
  protected resultOf<R extends keyof Runs & string>(run: R): Runs[R] | null {
    return (this.runResults.get(run) as Runs[R] | undefined) ?? null;
  }

  /** Run `run` failed with `f`, which its own section shows (the rest of the widget works
   * on): says so to the page (`ekf-fault` with `run`, the console). */
  protected runFault(run: keyof Runs & string, f: Fault): void {
    this.runFailed(run);
    this.emit('ekf-fault', { ...f, run } satisfies FaultDetail);
    console.error(`<${this.localName}> ${f.what} ${f.detail}`);
    this.showState();
  }

  // ---------------------------------------------------------------- announcements

  /** Says `text` to a screen reader (polite): for state changes — a lap ends, a run
   * completes — never for every frame. */
  protected announce(text: string): void {
    this.live.textContent = text;
  }

  // ---------------------------------------------------------------- faults

  /** Wraps the widget's drawing (`children`) in the stage a fault is shown over. */
  protected stage(...children: Node[]): HTMLElement {
    this.stageEl = h('div', { class: 'stage' }, ...children, this.overlay);
    return this.stageEl;
  }

  /** Registers status lines that a fault clears (a "running…" must not outlive its run). */
  protected status<E extends HTMLElement>(el: E): E {
    this.statuses.push(el);
    return el;
  }

  /** Shows the fault for `err` (see `explain`); `todo` is the way out of a lab error;
   * `run` the run that failed, when it was one. */
  protected fail(err: unknown, opts: { todo?: string; keep?: Element[]; run?: keyof Runs & string } = {}): void {
    if (opts.run) this.runFailed(opts.run);
    this.showFault(explain(err, opts.todo), opts.keep, err, opts.run);
  }

  /** Shows `f` over the drawing, replacing any fault shown before; disables every control
   * but `keep` (the ones that can still work, like a retry); clears the status lines;
   * stops the widget's work (`halt`). */
  protected showFault(f: Fault, keep: Element[] = [], cause?: unknown, run?: string): void {
    this.halt();
    // What the fault stopped.
    for (const r of [...this.underWay.keys()]) this.runStop(r as keyof Runs & string, 'a fault stopped it');
    // Failed before the widget laid itself out: the message gets a box of its own.
    const stage = this.stageEl ?? this.stage();
    if (stage.childElementCount <= 1) stage.classList.add('placeholder');
    if (!stage.isConnected) this.box.append(stage);
    stage.classList.add('faulted');
    this.shownFault = f;
    this.overlay.replaceChildren(
      h(
        'div',
        {},
        h('strong', {}, f.what),
        h('p', {}, ...withCode(f.todo)),
        h('p', { class: 'detail' }, f.detail),
      ),
    );
    this.overlay.hidden = false;
    for (const s of this.statuses) s.textContent = '';
    for (const c of this.root.querySelectorAll<HTMLButtonElement | HTMLInputElement | HTMLSelectElement>('button, input, select')) {
      if (keep.includes(c)) {
        if (this.faultDisabled.includes(c)) c.disabled = false;
        this.faultDisabled = this.faultDisabled.filter((d) => d !== c);
      } else if (!c.disabled) {
        c.disabled = true;
        this.faultDisabled.push(c);
      }
    }
    this.setAttribute('data-fault', f.kind);
    this.setAttribute('data-error', f.detail);
    this.showState();
    this.emit('ekf-fault', { ...f, ...(run ? { run } : {}) } satisfies FaultDetail);
    console.error(`<${this.localName}> ${f.what} ${f.detail}`, ...(cause === undefined ? [] : [cause]));
  }

  /** Takes the fault away (the retry started) and re-enables what it disabled. */
  protected clearFault(): void {
    if (!this.shownFault) return;
    this.shownFault = null;
    this.overlay.hidden = true;
    this.overlay.replaceChildren();
    this.stageEl?.classList.remove('faulted');
    for (const c of this.faultDisabled) c.disabled = false;
    this.faultDisabled = [];
    this.removeAttribute('data-fault');
    this.removeAttribute('data-error');
    this.showState();
  }

  /** The fault on show, if any. */
  protected get fault(): Fault | null {
    return this.shownFault;
  }

  /** Stops whatever the widget is doing (playing, replaying): a fault is being shown. */
  protected halt(): void {}
}

// ---------------------------------------------------------------- defining an element

/** Sets an attribute's property to `v` as the platform's reflecting properties do: null
 * or undefined removes the attribute; a boolean sets a flag present or absent (or
 * "false", for a flag whose default is on); anything else becomes the attribute's text,
 * which the element then validates like any attribute (a refused value warns and uses
 * the default). */
function reflect(el: Element, attribute: string, def: AttributeDef, v: unknown): void {
  if (v === null || v === undefined) return el.removeAttribute(attribute);
  if (def.type.kind === 'flag' && typeof v === 'boolean') {
    if (v) el.setAttribute(attribute, '');
    else if (def.default === true) el.setAttribute(attribute, 'false');
    else el.removeAttribute(attribute);
    return;
  }
  el.setAttribute(attribute, String(v));
}

/** Installs the properties of `cls`'s definition (`Widget.install`), then defines the
 * element when there is a registry and it is not defined yet (a second copy of the
 * package on a page leaves the first one's element in place). */
export function defineElement(cls: { spec: ElementDef; install(): void } & CustomElementConstructor): void {
  cls.install();
  if (typeof customElements !== 'undefined' && !customElements.get(cls.spec.tag)) customElements.define(cls.spec.tag, cls);
}
