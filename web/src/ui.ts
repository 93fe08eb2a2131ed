// Shared pieces of the widgets: the styles, small DOM builders, number formats and the
// animation ticker (the custom-element base class is widget.ts).
import type uPlot from 'uplot';
import uplotCss from 'uplot/dist/uPlot.min.css?inline';
import { paletteCss } from './theme';

export const reducedMotion = (): boolean =>
  typeof matchMedia === 'function' && matchMedia('(prefers-reduced-motion: reduce)').matches;

/** Styles shared by every widget; each element adopts them inside its own shadow root,
 * so a course page's CSS cannot break a widget and a widget cannot leak into the page.
 * Every colour is a custom property of the theme (theme.ts). Printed, a widget keeps its
 * drawings, readouts and legends at the page's width and drops its controls. */
export const baseCss = `
${paletteCss()}
:host { display: block; margin: 1em 0; font: 14px/1.4 system-ui, -apple-system, "Segoe UI", Roboto, sans-serif;
  color: var(--_fg); max-width: 100%; box-sizing: border-box; contain: content; }
.frame { border: 1px solid var(--_border); border-radius: 8px; padding: 12px; background: var(--_bg); color: var(--_fg); }
* { box-sizing: border-box; }
.title { margin: 0 0 8px; font-size: 15px; font-weight: 700; }
.sub { font-weight: 600; }
a { color: var(--_anti); }
.controls { display: flex; flex-wrap: wrap; gap: 6px 12px; align-items: center; margin: 6px 0 10px; }
.controls label { display: inline-flex; gap: 6px; align-items: center; white-space: nowrap; max-width: 100%; }
/* A select with long options must shrink inside its label on a phone, not stick out. */
.controls select { min-width: 0; max-width: 100%; }
button { font: inherit; padding: 4px 10px; border: 1px solid var(--_control-border); border-radius: 4px;
  background: var(--_control-bg); color: var(--_control-fg); cursor: pointer; min-height: 32px; }
button:hover { background: var(--_control-hover); }
button:disabled { opacity: 0.55; cursor: not-allowed; background: var(--_control-bg); }
input, select { color: var(--_fg); accent-color: var(--_est); }
input[type=number], select { background: var(--_bg); border: 1px solid var(--_control-border); border-radius: 3px; }
button:focus-visible, input:focus-visible, select:focus-visible, [tabindex]:focus-visible { outline: 2px solid var(--_focus); outline-offset: 2px; }
input[type=number] { width: 5.5em; font: inherit; }
input[type=range] { width: 120px; }
.panes { display: flex; flex-wrap: wrap; gap: 12px; }
.pane { flex: 1 1 300px; min-width: 0; }
canvas.view { width: 100%; display: block; background: var(--_surface); border: 1px solid var(--_rule); border-radius: 4px; }
.readouts { display: flex; flex-wrap: wrap; gap: 4px 18px; margin: 8px 0; font-variant-numeric: tabular-nums; }
.readouts div { white-space: nowrap; }
.readouts b { font-weight: 600; }
.legend { display: flex; flex-wrap: wrap; gap: 4px 12px; font-size: 12px; color: var(--_muted); margin-top: 4px; }
.sw { display: inline-block; width: 10px; height: 10px; border-radius: 2px; margin-right: 4px; vertical-align: -1px; }
.note { font-size: 12px; color: var(--_muted); }
progress { width: 160px; accent-color: var(--_est); }
table { border-collapse: collapse; font-variant-numeric: tabular-nums; font-size: 13px; width: 100%; }
th, td { border-bottom: 1px solid var(--_rule); padding: 3px 6px; text-align: right; }
th { font-weight: 600; }
.scroll { overflow-x: auto; }
.log { height: 140px; overflow-y: auto; font: 12px/1.35 ui-monospace, Menlo, Consolas, monospace;
  background: var(--_surface); color: var(--_fg); border: 1px solid var(--_rule); border-radius: 4px; padding: 4px 6px; margin: 0; }
${uplotCss}
.u-legend { font-size: 12px; }
.uplot { color: var(--_muted); }
@media print {
  :host, :host * { print-color-adjust: exact; -webkit-print-color-adjust: exact; }
  :host { break-inside: avoid; }
  .controls, button, progress, .hover, .sr-only { display: none !important; }
  .uplot, .u-wrap { width: 100% !important; height: auto !important; }
  .uplot canvas { width: 100% !important; height: auto !important; position: static !important; }
  .u-over, .u-under, .u-cursor-x, .u-cursor-y, .u-select { display: none !important; }
  .scroll { overflow: visible; }
  .log { height: auto; overflow: visible; white-space: pre-wrap; }
  tr { break-inside: avoid; }
  /* The section of a run never run has nothing to print but its heading. */
  .pool:not(:has(.uplot)), .sweep:not(:has(.uplot)) { display: none !important; }
}
@media (prefers-reduced-motion: reduce) {
  *, *::before, *::after { transition: none !important; animation: none !important; scroll-behavior: auto !important; }
}
`;

type Attrs = Record<string, string | number | boolean | undefined>;

/** Builds an element: `h('button', { type: 'button' }, 'Play')`. */
export function h<K extends keyof HTMLElementTagNameMap>(
  tag: K,
  attrs: Attrs = {},
  ...children: (Node | string)[]
): HTMLElementTagNameMap[K] {
  const e = document.createElement(tag);
  for (const [k, v] of Object.entries(attrs)) {
    if (v === undefined || v === false) continue;
    // Inline styles through the CSSOM, which a page's Content-Security-Policy allows
    // where it forbids style attributes (no 'unsafe-inline').
    if (k === 'style') e.style.cssText = String(v);
    else e.setAttribute(k, v === true ? '' : String(v));
  }
  e.append(...children);
  return e;
}

/** A labelled range slider with its value printed beside it. */
export function slider(
  label: string,
  opts: { min: number; max: number; step: number; value: number; format?: (v: number) => string },
): { wrap: HTMLLabelElement; input: HTMLInputElement; out: HTMLOutputElement } {
  const input = h('input', { type: 'range', min: opts.min, max: opts.max, step: opts.step, value: opts.value });
  const out = h('output');
  const fmt = opts.format ?? ((v: number) => String(v));
  const show = () => (out.textContent = fmt(Number(input.value)));
  input.addEventListener('input', show);
  show();
  return { wrap: h('label', {}, label, input, out), input, out };
}

/** A slider over a few values (`stops`), labelled with the one it is set to; `value`
 * reads and writes the stop itself, not its index. */
export function stopsSlider(
  label: string,
  opts: { stops: readonly number[]; value: number; format: (v: number) => string },
): { wrap: HTMLLabelElement; input: HTMLInputElement; out: HTMLOutputElement; value: number } {
  const { stops, format } = opts;
  const input = h('input', { type: 'range', min: 0, max: stops.length - 1, step: 1, value: Math.max(0, stops.indexOf(opts.value)) });
  const out = h('output');
  const show = () => {
    const text = format(stops[Number(input.value)]);
    out.textContent = text;
    input.setAttribute('aria-valuetext', text);
  };
  input.addEventListener('input', show);
  show();
  return {
    wrap: h('label', {}, label, input, out),
    input,
    out,
    get value() {
      return stops[Number(input.value)];
    },
    set value(v: number) {
      input.value = String(Math.max(0, stops.indexOf(v)));
      show();
    },
  };
}

export function checkbox(label: string, checked: boolean): { wrap: HTMLLabelElement; input: HTMLInputElement } {
  const input = h('input', { type: 'checkbox', checked });
  return { wrap: h('label', {}, input, label), input };
}

/** A drop-down of `[value, label]` options; the first is selected. */
export function choice(...options: [value: string, text: string][]): HTMLSelectElement {
  return h('select', {}, ...options.map(([value, text]) => h('option', { value }, text)));
}

/** `e` with the accessible name `name` (its label shows less, or more, than its name). */
export function named<E extends HTMLElement>(e: E, name: string): E {
  e.setAttribute('aria-label', name);
  return e;
}

/** A colour key: a short line (a curve) or a small box (a filled mark) before its label. */
/** A beacon's number as every widget shows it: counted from 1, as a reader counts (the
 * package indexes beacons, and the known-correspondence landmarks named after them, from 0). */
export const beaconNumber = (index: number): string => String(index + 1);

export function swatch(colour: string, kind: 'line' | 'box', text: string): HTMLElement {
  const style = kind === 'line' ? `background:${colour};height:3px;width:16px` : `background:${colour}`;
  return h('span', {}, h('span', { class: 'sw', style }), text);
}

/** The legend under a map: one box swatch per `[colour, label]`. */
export function legend(...items: [colour: string, text: string][]): HTMLElement {
  return h('div', { class: 'legend' }, ...items.map(([colour, text]) => swatch(colour, 'box', text)));
}

/** Something that may run only while its widget is on a page: `disconnect` when the
 * element leaves the page, `connect` when it is back. */
export interface PageBound {
  connect(): void;
  disconnect(): void;
}

/** Steps a lab one frame at a time up to frame `end`, so trails and charts get every
 * step; only the last frame asks the lab for the map's blocks (`withMap`). `at` reads the
 * step of the last recorded frame. Errors from the lab propagate to the caller. */
export function stepTo<F>(at: () => number, end: number, step: (withMap: boolean) => F, record: (f: F) => void): void {
  while (at() < end) record(step(at() + 1 >= end));
}

/** requestAnimationFrame loop that runs only while playing, while the host is on the page
 * (between `connect` and `disconnect`) and while it is on screen (an off-screen widget
 * costs nothing). It starts connected. */
export class Ticker {
  private playing = false;
  private visible = true;
  private connected = false;
  private raf = 0;
  private observer: IntersectionObserver | null = null;

  constructor(
    private readonly host: Element,
    private readonly frame: () => boolean,
    private readonly onChange: (playing: boolean) => void,
  ) {
    this.connect();
  }

  /** Watches the host's visibility (again): the host is on a page. */
  connect(): void {
    if (this.connected) return;
    this.connected = true;
    if (typeof IntersectionObserver === 'function') {
      this.observer = new IntersectionObserver((entries) => {
        this.visible = entries.some((e) => e.isIntersecting);
        this.schedule();
      });
      this.observer.observe(this.host);
    }
  }

  get isPlaying(): boolean {
    return this.playing;
  }

  set(playing: boolean): void {
    if (this.playing === playing) return;
    this.playing = playing;
    this.onChange(playing);
    this.schedule();
  }

  private schedule(): void {
    if (this.playing && this.visible && this.connected && this.raf === 0) {
      this.raf = requestAnimationFrame(() => {
        this.raf = 0;
        if (!this.playing) return;
        // `frame` returns false when the run has ended.
        if (!this.frame()) this.set(false);
        else this.schedule();
      });
    }
  }

  stop(): void {
    this.set(false);
    if (this.raf) cancelAnimationFrame(this.raf);
    this.raf = 0;
  }

  /** Pauses and lets go of the host: no frame and no observer outlive it. */
  disconnect(): void {
    this.stop();
    this.connected = false;
    this.observer?.disconnect();
    this.observer = null;
  }
}

/** The width a chart gets: its container's CSS width, at least `min` (`fallback` while the
 * container has no layout yet). */
export const chartWidth = (container: HTMLElement, min = 240, fallback = 320): number =>
  Math.max(min, container.clientWidth || fallback);

/** Follows the container's width with a chart of fixed height (changes of 2 px or less
 * are ignored). */
export function fitChart(chart: uPlot | null, container: HTMLElement, height: number, min = 240, fallback = 320): void {
  const width = chartWidth(container, min, fallback);
  if (chart && Math.abs(chart.width - width) > 2) chart.setSize({ width, height });
}

/** Formats a length in metres with a sensible unit. */
export function metres(v: number): string {
  return inUnitOf(v, v);
}

/** The unit [`metres`] shows a length like `like` (m) in: its scale from metres and its name. */
export function lengthUnit(like: number): [number, string] {
  const a = Math.abs(like);
  return a < 0.01 ? [1000, 'mm'] : a < 1 ? [100, 'cm'] : [1, 'm'];
}

/** Formats length `v` (m) in the unit [`metres`] would choose for `like`, so two lengths
 * side by side share a unit. */
export function inUnitOf(v: number, like: number): string {
  if (!Number.isFinite(v)) return '—';
  const [scale, unit] = lengthUnit(like);
  return `${(v * scale).toFixed(scale === 1 ? 2 : 1)} ${unit}`;
}

export function bytes(b: number): string {
  const units = ['B', 'kB', 'MB', 'GB', 'TB', 'PB'];
  let i = 0;
  while (b >= 1000 && i < units.length - 1) {
    b /= 1000;
    i++;
  }
  return `${b >= 100 ? b.toFixed(0) : b >= 10 ? b.toFixed(1) : b.toFixed(2)} ${units[i]}`;
}

export function seconds(s: number): string {
  if (!Number.isFinite(s)) return '—';
  if (s < 1e-3) return `${(s * 1e6).toFixed(1)} µs`;
  if (s < 1) return `${(s * 1e3).toFixed(s < 0.01 ? 2 : 1)} ms`;
  if (s < 120) return `${s.toFixed(1)} s`;
  if (s < 7200) return `${(s / 60).toFixed(1)} min`;
  return `${(s / 3600).toFixed(1)} h`;
}

/** A duration as a reader takes it in at a glance: whole seconds (at least 1) under
 * 90 s, whole minutes above. */
export function roughSeconds(s: number): string {
  return s < 90 ? `${Math.max(1, Math.round(s))} s` : `${Math.round(s / 60)} min`;
}

/** A long run's status line while it runs: "21% in 3 s, about 11 s left" — the time
 * left once 5 % is in, as the time so far scaled by what is left. */
export function progressText(fraction: number, secs: number): string {
  const left = fraction > 0.05 ? `, about ${roughSeconds((secs * (1 - fraction)) / fraction)} left` : '';
  return `${(100 * fraction).toFixed(0)}% in ${roughSeconds(secs)}${left}`;
}

/** 1.2×10⁴ style scientific notation. */
export function sci(v: number, digits = 1): string {
  if (!Number.isFinite(v) || v === 0) return String(v);
  const e = Math.floor(Math.log10(Math.abs(v)));
  const m = v / 10 ** e;
  const sup = String(e).replace(/[-0-9]/g, (c) => '⁻⁰¹²³⁴⁵⁶⁷⁸⁹'['-0123456789'.indexOf(c)]);
  return `${m.toFixed(digits)}×10${sup}`;
}
